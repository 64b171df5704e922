//! The output profile on the planner's grid.
//!
//! The integrated curve is feasible in continuous `s`, but the output profile has the form of
//! RA's and DP's: `x_i` at the gridpoints and one constant `u_i = (x_(i+1) - x_i) / (2 Delta_i)`
//! per stage, and that is what a trajectory follows and the checker verifies at both ends of
//! every stage. Sampling the curve gives a `u_i` that is the mean of `u` over the stage, which
//! exceeds the bound at one end of the stage wherever the bound changes along it (an error of
//! the order of the stage length: 2.7 % of an acceleration limit at N = 1000 on the Panda).
//!
//! So the samples are lowered, never raised, until every stage satisfies the rows the
//! discretized problem imposes (RA's and DP's, and what the checker verifies at the
//! gridpoints): at its start every row from the right, at its end the first-order bounds and
//! the rows with interpolation discretization from the left. Collocated rows hold at the
//! gridpoints as stage starts only, as in RA and DP.
//!
//! A forward sweep lowers the end of a stage that accelerates too hard (the largest admissible
//! `u` from the fixed start: a one-variable interval). A backward sweep lowers the start of a
//! stage that brakes too hard (the largest start from which some end at or below the current
//! one is admissible: a 2-variable LP in `(u, x)`), then its end if needed. The sweeps repeat
//! until neither changes anything; only the stages next to a changed sample are checked again.
//! Both fixes are exact for rows linear in `(u, x)` and iterated with the speed terms frozen
//! for speed-dependent rows. The boundary values `x_0` and `x_N` are never changed. The lowered
//! profile is within the discretization error of the curve (see [`super::NiCurve::duration`]
//! for the curve's own time).

use crate::Real;
use crate::evaluator::GridRows;
use crate::planners::reach::FitStats;
use crate::rows::{Row, SpeedDependence};
use tandem_lp::{Lp2Settings, Lp2Status, Row2, solve_lp2};

/// Relative tolerance of a row at a stage end (the checker reports violations above 1e-6).
const END_TOLERANCE: Real = 1e-10;
/// Most forward + backward sweep pairs.
const MAX_SWEEPS: usize = 64;
/// Fixed-point iterations with frozen speed terms (speed-dependent rows only).
const SPEED_ITERATIONS: usize = 30;
/// Halvings of the step back to the bound when the frozen-speed fix is still infeasible.
const BACKOFF_STEPS: usize = 60;

/// Rows of one gridpoint as the start (`end = false`) or the end of a stage.
struct Ends<'a> {
    rows: &'a GridRows,
}

/// The tolerance of a value against bounds `[lo, hi]`.
#[inline]
fn tol_of(lo: Real, hi: Real) -> Real {
    let mut scale: Real = 1e-12;
    if lo.is_finite() {
        scale = scale.max(lo.abs());
    }
    if hi.is_finite() {
        scale = scale.max(hi.abs());
    }
    END_TOLERANCE * scale
}

/// `[l, h]` of `v` with `lo <= k v + r <= hi` (everything when `k = 0` and `r` fits, nothing when
/// it does not).
#[inline]
fn solve_linear(k: Real, r: Real, lo: Real, hi: Real) -> (Real, Real) {
    if k > 0.0 {
        ((lo - r) / k, (hi - r) / k)
    } else if k < 0.0 {
        ((hi - r) / k, (lo - r) / k)
    } else {
        let t = tol_of(lo, hi);
        if r >= lo - t && r <= hi + t {
            (Real::NEG_INFINITY, Real::INFINITY)
        } else {
            (Real::INFINITY, Real::NEG_INFINITY)
        }
    }
}

impl Ends<'_> {
    fn row(&self, i: usize, k: usize, end: bool) -> (Row, Option<SpeedDependence>) {
        let r = if end {
            self.rows.row_from_left(i, k)
        } else {
            self.rows.row(i, k)
        };
        let sp = self
            .rows
            .speed
            .as_ref()
            .and_then(|s| s[i * self.rows.m + k]);
        (r, sp)
    }

    /// Middle term's speed part and the bounds of row `(r, sp)` at path speed `sdot`.
    #[inline]
    fn at(r: &Row, sp: &Option<SpeedDependence>, sdot: Real) -> (Real, Real, Real) {
        match sp {
            Some(sp) => sp.at(sdot, r.lo, r.hi),
            None => (0.0, r.lo, r.hi),
        }
    }

    fn x_ok(&self, i: usize, x: Real) -> bool {
        let (lo, hi) = (self.rows.x_lo[i].max(0.0), self.rows.x_hi[i]);
        let t = tol_of(lo, hi);
        x >= lo - t && x <= hi + t
    }

    /// Whether `(x, u)` satisfies the rows of gridpoint `i` (and its first-order bounds): all of
    /// them as a stage start, the interpolated ones as a stage end.
    fn admits(&self, i: usize, end: bool, x: Real, u: Real) -> bool {
        if !self.x_ok(i, x) {
            return false;
        }
        let sdot = x.max(0.0).sqrt();
        (0..self.rows.m).all(|k| {
            if end && !self.rows.interpolated[k] {
                return true;
            }
            let (r, sp) = self.row(i, k, end);
            let (extra, lo, hi) = Self::at(&r, &sp, sdot);
            let v = r.a * u + r.b * x + r.c + extra;
            let t = tol_of(lo, hi);
            v >= lo - t && v <= hi + t
        })
    }

    fn stage_ok(&self, i: usize, delta: Real, x: Real, y: Real) -> bool {
        let u = (y - x) / (2.0 * delta);
        self.admits(i, false, x, u) && self.admits(i + 1, true, y, u)
    }

    /// The interval of `u` admissible for stage `i` from `x`, with the end's speed terms taken
    /// at `sdot_end`.
    fn u_interval(&self, i: usize, delta: Real, x: Real, sdot_end: Real) -> (Real, Real) {
        let two_d = 2.0 * delta;
        let sdot = x.max(0.0).sqrt();
        let (mut l, mut h) = (Real::NEG_INFINITY, Real::INFINITY);
        for k in 0..self.rows.m {
            let (r, sp) = self.row(i, k, false);
            let (extra, lo, hi) = Self::at(&r, &sp, sdot);
            let (a, b) = solve_linear(r.a, r.b * x + r.c + extra, lo, hi);
            l = l.max(a);
            h = h.min(b);
            if !self.rows.interpolated[k] {
                continue;
            }
            // End: a u + b (x + 2 Delta u) + c + extra.
            let (r, sp) = self.row(i + 1, k, true);
            let (extra, lo, hi) = Self::at(&r, &sp, sdot_end);
            let (a, b) = solve_linear(r.a + two_d * r.b, r.b * x + r.c + extra, lo, hi);
            l = l.max(a);
            h = h.min(b);
        }
        let (ylo, yhi) = (self.rows.x_lo[i + 1].max(0.0), self.rows.x_hi[i + 1]);
        l = l.max((ylo - x) / two_d);
        h = h.min((yhi - x) / two_d);
        (l, h)
    }

    /// The largest `y < y0` such that stage `i` from `x` to `y` is admissible at both ends, when
    /// the stage accelerates too hard (`None` when lowering `y` does not help).
    fn lower_end(&self, i: usize, delta: Real, x: Real, y0: Real) -> Option<Real> {
        let two_d = 2.0 * delta;
        let u0 = (y0 - x) / two_d;
        let mut u = u0;
        let mut lower = Real::NEG_INFINITY;
        for _ in 0..SPEED_ITERATIONS {
            let sdot_end = (x + two_d * u).max(0.0).sqrt();
            let (l, h) = self.u_interval(i, delta, x, sdot_end);
            lower = l;
            let next = h.min(u0);
            if next < l - tol_of(l, h) {
                return None;
            }
            let done = (next - u).abs() <= 1e-15 * u.abs().max(1.0);
            u = next;
            if done || self.rows.speed.is_none() {
                break;
            }
        }
        let fits = |u: Real| self.stage_ok(i, delta, x, x + two_d * u);
        if fits(u) {
            return (u < u0).then_some(x + two_d * u);
        }
        let lower = lower.max(-x / two_d);
        (0..BACKOFF_STEPS)
            .rev()
            .map(|j| u - (u - lower) * (0.5 as Real).powi(j as i32))
            .find(|&v| v < u0 && fits(v))
            .map(|v| x + two_d * v)
    }

    /// The largest start `x < x0` of stage `i` from which some end `y' <= y` (`y' = y` when
    /// `y_fixed`) is admissible at both ends: a 2-variable LP in `(u, x)` with the speed terms
    /// frozen (iterated for speed-dependent rows), then the largest admissible end from there.
    /// Returns the new `(x, y')`, or `None` when lowering the start does not help.
    fn lower_start(
        &self,
        i: usize,
        delta: Real,
        x0: Real,
        y: Real,
        y_fixed: bool,
        lp: &mut Vec<Row2>,
    ) -> Option<(Real, Real)> {
        let two_d = 2.0 * delta;
        let (xlo, xhi) = (self.rows.x_lo[i].max(0.0), self.rows.x_hi[i].min(x0));
        let (ylo, yhi) = (self.rows.x_lo[i + 1].max(0.0), self.rows.x_hi[i + 1].min(y));
        let (mut sd_start, mut sd_end) = (x0.max(0.0).sqrt(), y.max(0.0).sqrt());
        let mut best = None;
        for _ in 0..SPEED_ITERATIONS {
            lp.clear();
            for k in 0..self.rows.m {
                let (r, sp) = self.row(i, k, false);
                let (extra, lo, hi) = Self::at(&r, &sp, sd_start);
                lp.push(Row2::new([r.a, r.b], lo - r.c - extra, hi - r.c - extra));
                if !self.rows.interpolated[k] {
                    continue;
                }
                let (r, sp) = self.row(i + 1, k, true);
                let (extra, lo, hi) = Self::at(&r, &sp, sd_end);
                lp.push(Row2::new(
                    [r.a + two_d * r.b, r.b],
                    lo - r.c - extra,
                    hi - r.c - extra,
                ));
            }
            let y_lo = if y_fixed { y } else { ylo };
            lp.push(Row2::new([two_d, 1.0], y_lo, if y_fixed { y } else { yhi }));
            let bounds = [[Real::NEG_INFINITY, Real::INFINITY], [xlo, xhi]];
            let sol = solve_lp2([0.0, -1.0], lp, bounds, &Lp2Settings::default()).ok()?;
            if sol.status != Lp2Status::Optimal {
                return None;
            }
            let [u, x] = sol.y;
            let done = best.is_some_and(|b: Real| (b - x).abs() <= 1e-15 * x.abs().max(1e-300));
            best = Some(x);
            if done || self.rows.speed.is_none() {
                break;
            }
            (sd_start, sd_end) = (x.max(0.0).sqrt(), (x + two_d * u).max(0.0).sqrt());
        }
        let x = best?.min(x0);
        // The end: the largest admissible one from x, at most y.
        let end_from = |x: Real| -> Option<Real> {
            if self.stage_ok(i, delta, x, y) {
                Some(y)
            } else if y_fixed {
                None
            } else {
                self.lower_end(i, delta, x, y)
            }
        };
        if x < x0
            && let Some(e) = end_from(x)
        {
            return Some((x, e));
        }
        (0..BACKOFF_STEPS)
            .rev()
            .map(|j| x - x * (0.5 as Real).powi(j as i32))
            .filter(|&v| v < x0)
            .find_map(|v| end_from(v).map(|e| (v, e)))
    }
}

/// Lowers `x` (the curve sampled at the gridpoints of `rows.grid`, length N + 1) until every
/// stage is admissible at both ends; `x[0]` and `x[N]` stay.
pub(super) fn fit_to_grid(rows: &GridRows, x: &mut [Real]) -> FitStats {
    let ends = Ends { rows };
    let n = x.len() - 1;
    let delta: Vec<Real> = (0..n).map(|i| rows.grid.delta(i)).collect();
    let mut stats = FitStats::default();
    let mut lp = Vec::with_capacity(2 * rows.m + 1);
    let ok_at = |x: &[Real], i: usize| ends.stage_ok(i, delta[i], x[i], x[i + 1]);
    // Only the stages next to a changed value are checked again.
    let mut ok: Vec<bool> = (0..n).map(|i| ok_at(x, i)).collect();
    for _ in 0..MAX_SWEEPS {
        let mut changed = false;
        for i in 0..n.saturating_sub(1) {
            if !ok[i]
                && let Some(y) = ends.lower_end(i, delta[i], x[i], x[i + 1])
            {
                x[i + 1] = y;
                stats.lowered += 1;
                changed = true;
                ok[i] = ok_at(x, i);
                ok[i + 1] = ok_at(x, i + 1);
            }
        }
        for i in (1..n).rev() {
            if !ok[i]
                && let Some((v, y)) =
                    ends.lower_start(i, delta[i], x[i], x[i + 1], i + 1 == n, &mut lp)
            {
                x[i] = v;
                stats.lowered += 1;
                if y < x[i + 1] {
                    x[i + 1] = y;
                    stats.lowered += 1;
                    if i + 1 < n {
                        ok[i + 1] = ok_at(x, i + 1);
                    }
                }
                changed = true;
                ok[i] = ok_at(x, i);
                ok[i - 1] = ok_at(x, i - 1);
            }
        }
        if !changed {
            break;
        }
    }
    stats.unresolved = ok.iter().filter(|o| !**o).count();
    stats
}
