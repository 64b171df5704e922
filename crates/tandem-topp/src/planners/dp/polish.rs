//! The exact finish of a time-optimal DP: coordinate ascent on the gridpoint speeds.
//!
//! A lattice profile lies below the discrete optimum by its rounding: along a stage chain on
//! which a limit is active, each stage's end can only take the highest level at or below what
//! the stage start allows, so the rounding of every stage adds up along the chain (about `m h`
//! over `m` stages of level spacing `h`). On fine grids such chains span hundreds of stages,
//! far more than a band has levels, and the refinement crawls (see the module docs). Here each
//! interior `x_i` is instead raised, with its neighbours fixed, to the largest value at which
//! both of its stages stay feasible (exactly, without the transition test's tolerance), in
//! alternating forward and backward sweeps: a forward sweep carries an acceleration chain
//! through in one go, a backward sweep a braking chain. Every step keeps the profile feasible
//! and lowers the time, so the result is never worse than the lattice's. When the largest
//! `x_(i+1)` reachable from `x_i` grows with `x_i` (and the smallest `x_i` that can brake to
//! `x_(i+1)` with `x_(i+1)`), the feasible profiles are closed under the componentwise maximum
//! and the fixed point of these sweeps is the discrete optimum itself.

use super::tables::{Cursor, Tables};
use crate::Real;

/// Most sweeps (forward and backward count one each).
const MAX_SWEEPS: usize = 200;
/// Stop when a forward and backward sweep together lower the time by less than this fraction.
const STOP: Real = 1e-12;
/// Most steps of the search for one gridpoint's largest feasible `x`.
const STEPS: usize = 100;
/// ... which ends when its bracket is narrower than this fraction of `x`.
const PRECISION: Real = 1e-14;

/// Raises the interior speeds `sd` (length N + 1, a feasible profile) as far as each can go
/// with its neighbours fixed, sweep after sweep, until the time stops falling; `cap` is the
/// largest `x` per gridpoint. With `fixed`, a profile this function returned before, only the
/// gridpoints where `sd` differs from it and their neighbours start out to be raised (the
/// others are at their largest already). Returns the number of sweeps.
pub(super) fn polish(t: &Tables, cap: &[Real], sd: &mut [Real], fixed: Option<&[Real]>) -> usize {
    let n = t.n;
    if n < 2 {
        return 0;
    }
    // A gridpoint is raised again only when a neighbour changed after its last visit.
    let (mut clock, mut changed, mut visited) = (1_u64, vec![1_u64; n + 1], vec![0_u64; n + 1]);
    if let Some(f) = fixed {
        changed.fill(0);
        for i in 0..=n {
            if sd[i] != f[i] {
                changed[i.saturating_sub(1)..=(i + 1).min(n)].fill(1);
            }
        }
        if changed.iter().all(|&c| c == 0) {
            return 0;
        }
    }
    let mut time = duration(t, sd);
    let mut sweeps = 0;
    while sweeps < MAX_SWEEPS {
        let before = time;
        let mut moved = false;
        for forward in [true, false] {
            for k in 1..n {
                let i = if forward { k } else { n - k };
                if changed[i - 1].max(changed[i + 1]) <= visited[i] {
                    continue;
                }
                clock += 1;
                visited[i] = clock;
                if raise(t, cap, sd, i) {
                    changed[i] = clock;
                    moved = true;
                }
            }
            sweeps += 1;
        }
        time = duration(t, sd);
        if !moved || before - time <= STOP * time {
            break;
        }
    }
    sweeps
}

/// Travel time of the profile (s).
pub(super) fn duration(t: &Tables, sd: &[Real]) -> Real {
    (0..t.n)
        .map(|i| 2.0 * t.delta[i] / (sd[i] + sd[i + 1]))
        .sum()
}

/// Raises `sd[i]` (0 < i < N) to the largest speed at which stages `i - 1` and `i` are
/// feasible with `sd[i - 1]` and `sd[i + 1]` (bisection from the current speed, which is kept
/// unless a higher feasible one is found).
fn raise(t: &Tables, cap: &[Real], sd: &mut [Real], i: usize) -> bool {
    let (sa, sb) = (sd[i - 1], sd[i + 1]);
    let (xa, xb, x0) = (sa * sa, sb * sb, sd[i] * sd[i]);
    let (d1, d2) = (2.0 * t.delta[i - 1], 2.0 * t.delta[i]);
    let Some(s1) = t.u_interval_exact(i - 1, false, xa, sa, &mut Cursor::default()) else {
        return false;
    };
    let e2 = if t.me > 0 {
        match t.u_interval_exact(i + 1, true, xb, sb, &mut Cursor::default()) {
            Some(e) => e,
            None => return false,
        }
    } else {
        (Real::NEG_INFINITY, Real::INFINITY)
    };
    let (x_lo, x_hi) = (t.rows.x_lo[i].max(0.0), t.rows.x_hi[i]);
    let ub = x_hi.min(cap[i]).min(xa + d1 * s1.1).min(xb - d2 * e2.0);
    if ub.is_nan() || ub <= x0 {
        return false;
    }
    // How far `x` is inside every condition of both stages, in `x` (negative: outside, -inf:
    // no admissible `u` at all).
    let margin = |x: Real| -> Real {
        if !(x >= x_lo && x <= x_hi) {
            return Real::NEG_INFINITY;
        }
        let s = x.sqrt();
        let (u1, u2) = ((x - xa) / d1, (xb - x) / d2);
        let end = if t.me > 0 {
            match t.u_interval_exact(i, true, x, s, &mut Cursor::default()) {
                Some(b) => b,
                None => return Real::NEG_INFINITY,
            }
        } else {
            (Real::NEG_INFINITY, Real::INFINITY)
        };
        let Some(start) = t.u_interval_exact(i, false, x, s, &mut Cursor::default()) else {
            return Real::NEG_INFINITY;
        };
        let m1 = (u1 - s1.0.max(end.0)).min(s1.1.min(end.1) - u1) * d1;
        let m2 = (u2 - e2.0.max(start.0)).min(e2.1.min(start.1) - u2) * d2;
        m1.min(m2)
    };
    let f_ub = margin(ub);
    let f_x0 = margin(x0);
    let best = if f_ub >= 0.0 {
        ub
    } else {
        // Illinois (regula falsi that halves the value kept twice) on the bracket, bisection
        // where the margin is not finite; only a point found feasible replaces `x0` (which may
        // pass only the transition test's tolerance).
        let (mut a, mut b, mut fa, mut fb) = (x0, ub, f_x0.max(0.0), f_ub);
        let mut side = 0;
        for _ in 0..STEPS {
            if b - a <= PRECISION * b {
                break;
            }
            let mut c = 0.5 * (a + b);
            if fb.is_finite() && fa - fb > 0.0 {
                let secant = a + fa * (b - a) / (fa - fb);
                if secant > a && secant < b {
                    c = secant;
                }
            }
            if c <= a || c >= b {
                break;
            }
            let fc = margin(c);
            if fc >= 0.0 {
                (a, fa) = (c, fc);
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            } else {
                (b, fb) = (c, fc);
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            }
        }
        a
    };
    if best > x0 {
        sd[i] = best.sqrt();
        return true;
    }
    false
}

/// Whether every stage of `sd` passes the DP's transition test (the tolerance included).
pub(super) fn feasible(t: &Tables, sd: &[Real]) -> bool {
    (0..t.n).all(|i| {
        let (sa, sb) = (sd[i], sd[i + 1]);
        let (xa, xb) = (sa * sa, sb * sb);
        if sa + sb <= 0.0 || !t.in_speed_bounds(i, xa) || !t.in_speed_bounds(i + 1, xb) {
            return false;
        }
        let u = (xb - xa) / (2.0 * t.delta[i]);
        let inside = |b: Option<(Real, Real)>| b.is_some_and(|(lo, hi)| u >= lo && u <= hi);
        inside(t.u_interval(i, false, xa, sa, &mut Cursor::default()))
            && (t.me == 0 || inside(t.u_interval(i + 1, true, xb, sb, &mut Cursor::default())))
    })
}
