//! The admissible path acceleration of the load-share model `F_i = alpha_i P + F_Ii` at one
//! phase-plane point `(s, x)`, two ways:
//!
//! * [`line_search_max`]: Moon & Ahmad's optimal load distribution for **two arms**
//!   (Algorithms 4.1 to 4.4). With `alpha = alpha_1`, `alpha_2 = 1 - alpha`, every torque row
//!   `lo <= (d0 + d1 alpha) u + n0 + n1 alpha <= hi` bounds `u` by a linear-fractional function of
//!   `alpha` (equation (31)), monotone between its poles (Lemma 4.2). The bound functions are
//!   split at their discontinuities (poles, where a row stops involving `u`); on each piece the
//!   largest `u` is `max_alpha min_j f_j(alpha)`, found from the candidate points (intersections of
//!   an increasing and a decreasing function, Algorithm 4.3) or by walking the minimum
//!   acceleration curve (Algorithms 4.1 and 4.2). The deceleration case (Algorithm 4.4, maximum
//!   acceleration curve) is the same search on the mirrored rows (`u -> -u`).
//! * [`simplex_max`]: any number of arms, exact on the `(n - 1)`-simplex of shares: at fixed `u`
//!   each row is linear in its arm's share, so feasibility is an LP in `alpha` whose solution is
//!   closed-form (each arm's rows give an interval `[L_i, U_i]` of `alpha_i`; the LP is feasible iff
//!   every interval is non-empty and `sum L_i <= 1 <= sum U_i`). The largest `u` is found by
//!   bracketing from a feasible share vector and a safeguarded regula falsi on the feasibility
//!   margin, to `1e-13` relative. For two arms it returns the line search's result.
//!
//! Both assume that the admissible `u` at a phase-plane point form one interval (the paper's
//! claim for its LPP, Section 3.3); the line search additionally checks that the bound it finds is
//! admissible (`g(alpha*) <= f(alpha*)`) and otherwise searches every breakpoint.

use crate::Real;
use crate::rows::PointRows;

/// A row of the share model at a phase-plane point, as a function of its arm's share `alpha`:
/// `lo <= (d0 + d1 alpha) u + (n0 + n1 alpha) <= hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShareRow {
    /// Coefficient of `u` at `alpha = 0`.
    pub d0: Real,
    /// Change of the coefficient of `u` per unit share.
    pub d1: Real,
    /// Constant at `alpha = 0`.
    pub n0: Real,
    /// Change of the constant per unit share.
    pub n1: Real,
    /// Lower bound.
    pub lo: Real,
    /// Upper bound.
    pub hi: Real,
    /// The arm whose share the row involves.
    pub arm: usize,
    /// Index of the row in [`PointRows::rows`].
    pub index: usize,
}

/// The share-form rows at `x` (squared path speed).
pub fn share_rows_at(rows: &PointRows, x: Real, out: &mut Vec<ShareRow>) {
    out.clear();
    for (k, r) in rows.rows.iter().enumerate() {
        out.push(ShareRow {
            d0: r.a,
            d1: r.p,
            n0: r.b * x + r.c,
            n1: r.q * x + r.r,
            lo: r.lo,
            hi: r.hi,
            arm: r.arm,
            index: k,
        });
    }
}

/// The largest admissible `u` and a share vector that attains it.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ShareBound {
    /// A finite bound: `u`, the shares (length n, in the simplex) and the row that limits it
    /// (index into the rows).
    Bounded {
        /// The bound.
        u: Real,
        /// Shares attaining it.
        alpha: Vec<Real>,
        /// The limiting row.
        row: Option<usize>,
    },
    /// No row bounds `u` in this direction.
    Unbounded,
    /// No `(u, alpha)` satisfies the rows; the most violated row.
    Inadmissible {
        /// The row.
        row: Option<usize>,
    },
}

/// Tolerances of the share searches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShareSettings {
    /// Relative precision of the bound found by [`simplex_max`]. Default 1e-13.
    pub tolerance: Real,
    /// Relative tolerance of the admissibility checks. Default 1e-9.
    pub feasibility: Real,
    /// Divisions per axis of the lattice of shares [`simplex_max`] tries when no simple share
    /// vector (warm start, equal shares, vertices) is admissible. Default 20.
    pub lattice: usize,
}

impl Default for ShareSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-13,
            feasibility: 1e-9,
            lattice: 20,
        }
    }
}

/// Row scale for tolerances.
fn row_scale(r: &ShareRow) -> Real {
    let b = if r.hi.is_finite() { r.hi.abs() } else { 0.0 };
    let a = if r.lo.is_finite() { r.lo.abs() } else { 0.0 };
    a.max(b).max(1e-9)
}

/// The `u` interval of the rows at fixed shares (`sign = -1` mirrors `u`): `(lo, hi, lo_row,
/// hi_row, worst)`, where `worst` is the largest relative violation of a row without `u`.
fn u_interval(
    rows: &[ShareRow],
    alpha: &[Real],
    sign: Real,
    tol: Real,
) -> (
    Real,
    Real,
    Option<usize>,
    Option<usize>,
    Real,
    Option<usize>,
) {
    let (mut lo, mut hi) = (Real::NEG_INFINITY, Real::INFINITY);
    let (mut lo_row, mut hi_row) = (None, None);
    let mut worst = 0.0;
    let mut worst_row = None;
    for (k, r) in rows.iter().enumerate() {
        let al = alpha[r.arm];
        let den = sign * (r.d0 + r.d1 * al);
        let num = r.n0 + r.n1 * al;
        if den == 0.0 || den.abs() <= 1e-13 * (r.d0.abs() + r.d1.abs()) {
            let v = ((r.lo - num).max(num - r.hi)) / row_scale(r);
            if v > worst {
                worst = v;
                worst_row = Some(k);
            }
            continue;
        }
        let inv = 1.0 / den;
        let (a, b) = ((r.lo - num) * inv, (r.hi - num) * inv);
        let (l, h) = if den > 0.0 { (a, b) } else { (b, a) };
        if l > lo {
            lo = l;
            lo_row = Some(k);
        }
        if h < hi {
            hi = h;
            hi_row = Some(k);
        }
    }
    let _ = tol;
    (lo, hi, lo_row, hi_row, worst, worst_row)
}

/// The row to blame when no shares are admissible: at the share vector (on a lattice of the
/// simplex) where the rows come closest to admitting some `u`, the row giving the smallest upper
/// bound (or the violated row without `u`).
pub fn culprit(rows: &[ShareRow], n: usize, sign: Real) -> Option<usize> {
    let mut best: Option<(Real, Option<usize>)> = None;
    let div = if n <= 3 { 20 } else { 6 };
    lattice(n, div, &mut |a| {
        let (lo, hi, _, hi_row, worst, wrow) = u_interval(rows, a, sign, 0.0);
        let scale = lo.abs().max(hi.abs()).max(1.0);
        let (gap, row) = if worst > 0.0 {
            (worst * 1e6, wrow)
        } else {
            ((lo - hi) / scale, hi_row)
        };
        if best.is_none_or(|b| gap < b.0) {
            best = Some((gap, row));
        }
        false
    });
    best.and_then(|b| b.1)
}

/// The `u` interval `[lo, hi]` of the rows at fixed shares `alpha` (length n), and whether the
/// rows without `u` hold there (exactly).
pub fn interval_at(rows: &[ShareRow], alpha: &[Real]) -> (Real, Real, bool) {
    let (lo, hi, _, _, worst, _) = u_interval(rows, alpha, 1.0, 0.0);
    (lo, hi, worst <= 0.0)
}

/// Whether a `u` interval at fixed shares is admissible.
fn admissible(lo: Real, hi: Real, worst: Real, tol: Real) -> bool {
    worst <= tol && lo <= hi + tol * lo.abs().max(hi.abs()).max(1.0)
}

/// Feasibility margin of the share LP at fixed (mirrored) `u`: >= 0 iff some shares satisfy every
/// row. Writes each arm's share interval into `iv`.
fn margin(
    rows: &[ShareRow],
    n: usize,
    u: Real,
    sign: Real,
    iv: &mut [(Real, Real)],
) -> (Real, Option<usize>) {
    for v in iv.iter_mut().take(n) {
        *v = (0.0, 1.0);
    }
    let mut worst: Real = Real::INFINITY;
    let mut worst_row = None;
    let uu = sign * u;
    for (k, r) in rows.iter().enumerate() {
        let m0 = r.d0 * uu + r.n0;
        let m1 = r.d1 * uu + r.n1;
        if m1 == 0.0 {
            let scale = row_scale(r);
            let v = (m0 - r.lo).min(r.hi - m0) / scale;
            if v < worst {
                worst = v;
                worst_row = Some(k);
            }
            continue;
        }
        let inv = 1.0 / m1;
        let (a, b) = ((r.lo - m0) * inv, (r.hi - m0) * inv);
        let (l, h) = if m1 > 0.0 { (a, b) } else { (b, a) };
        let e = &mut iv[r.arm];
        if l > e.0 {
            e.0 = l;
        }
        if h < e.1 {
            e.1 = h;
        }
    }
    let (mut sl, mut su) = (0.0, 0.0);
    for e in iv.iter().take(n) {
        let w = e.1 - e.0;
        if w < worst {
            worst = w;
            worst_row = None;
        }
        sl += e.0;
        su += e.1;
    }
    (worst.min(1.0 - sl).min(su - 1.0), worst_row)
}

/// A point of the simplex inside the boxes `iv` (assumed feasible).
fn shares_in(iv: &[(Real, Real)], n: usize, alpha: &mut [Real]) {
    let sl: Real = iv.iter().take(n).map(|e| e.0.clamp(0.0, 1.0)).sum();
    let width: Real = iv
        .iter()
        .take(n)
        .map(|e| (e.1.min(1.0) - e.0.max(0.0)).max(0.0))
        .sum();
    let t = if width > 0.0 {
        ((1.0 - sl) / width).clamp(0.0, 1.0)
    } else {
        0.0
    };
    for i in 0..n {
        let (l, h) = (iv[i].0.clamp(0.0, 1.0), iv[i].1.clamp(0.0, 1.0));
        alpha[i] = l + t * (h - l).max(0.0);
    }
    let sum: Real = alpha.iter().take(n).sum();
    if sum > 0.0 {
        for a in alpha.iter_mut().take(n) {
            *a /= sum;
        }
    }
}

/// Visits the lattice points of the simplex with `div` divisions per axis.
fn lattice(n: usize, div: usize, f: &mut dyn FnMut(&[Real]) -> bool) {
    let mut idx = vec![0usize; n];
    let mut alpha = vec![0.0; n];
    fn rec(
        k: usize,
        left: usize,
        n: usize,
        div: usize,
        idx: &mut [usize],
        alpha: &mut [Real],
        f: &mut dyn FnMut(&[Real]) -> bool,
    ) -> bool {
        if k == n - 1 {
            idx[k] = left;
            for i in 0..n {
                alpha[i] = idx[i] as Real / div as Real;
            }
            return f(alpha);
        }
        for v in 0..=left {
            idx[k] = v;
            if rec(k + 1, left - v, n, div, idx, alpha, f) {
                return true;
            }
        }
        false
    }
    rec(0, div, n, div, &mut idx, &mut alpha, f);
}

/// The largest admissible `u` (`sign = 1`) or minus the smallest (`sign = -1`: returns the
/// largest `-u`) of the share model for `n` arms, exact on the simplex (see the module docs).
/// `warm` (length n or empty) is a share vector to try first; it is replaced by the optimal one.
pub fn simplex_max(
    rows: &[ShareRow],
    n: usize,
    sign: Real,
    warm: &mut Vec<Real>,
    settings: &ShareSettings,
) -> ShareBound {
    let tol = settings.feasibility;
    // 1. A feasible start: the best of a few share vectors (no allocation per candidate: this
    // runs for every bound the phase-plane passes ask for).
    let mut trial = vec![0.0; n];
    let mut best_alpha = vec![0.0; n];
    let mut best_u: Option<Real> = None;
    let mut most_violated = None;
    let mut try_alpha = |alpha: &[Real], best_u: &mut Option<Real>, best_alpha: &mut [Real]| {
        let (lo, hi, _, _, worst, wrow) = u_interval(rows, alpha, sign, tol);
        if admissible(lo, hi, worst, tol) {
            if hi == Real::INFINITY {
                return true; // unbounded
            }
            let u = hi.max(lo);
            if best_u.is_none_or(|b| u > b) {
                *best_u = Some(u);
                best_alpha.copy_from_slice(alpha);
            }
        } else if most_violated.is_none() {
            most_violated = wrow;
        }
        false
    };
    if warm.len() == n && try_alpha(warm, &mut best_u, &mut best_alpha) {
        return ShareBound::Unbounded;
    }
    trial.fill(1.0 / n as Real);
    if try_alpha(&trial, &mut best_u, &mut best_alpha) {
        return ShareBound::Unbounded;
    }
    for i in 0..n {
        trial.fill(0.0);
        trial[i] = 1.0;
        if try_alpha(&trial, &mut best_u, &mut best_alpha) {
            return ShareBound::Unbounded;
        }
    }
    if best_u.is_none() {
        let mut unbounded = false;
        lattice(n, settings.lattice.max(1), &mut |a| {
            if try_alpha(a, &mut best_u, &mut best_alpha) {
                unbounded = true;
                return true;
            }
            false
        });
        if unbounded {
            return ShareBound::Unbounded;
        }
    }
    let Some(mut u0) = best_u else {
        return ShareBound::Inadmissible {
            row: culprit(rows, n, sign).or(most_violated),
        };
    };
    let mut iv = vec![(0.0, 1.0); n];
    let (mut m0, _) = margin(rows, n, u0, sign, &mut iv);
    if m0 < 0.0 {
        // Rounding at the start point: step back until the margin is non-negative.
        let mut d = 1e-12 * u0.abs().max(1.0);
        for _ in 0..60 {
            u0 -= d;
            m0 = margin(rows, n, u0, sign, &mut iv).0;
            if m0 >= 0.0 {
                break;
            }
            d *= 4.0;
        }
        if m0 < 0.0 {
            warm.clear();
            warm.extend_from_slice(&best_alpha);
            return ShareBound::Bounded {
                u: u0,
                alpha: warm.clone(),
                row: None,
            };
        }
    }
    // 2. Bracket: grow the step until infeasible.
    let mut step = 1e-6 * u0.abs().max(1.0);
    let (mut u1, mut m1);
    loop {
        u1 = u0 + step;
        m1 = margin(rows, n, u1, sign, &mut iv).0;
        if m1 < 0.0 {
            break;
        }
        u0 = u1;
        m0 = m1;
        step *= 8.0;
        if step > 1e15 {
            return ShareBound::Unbounded;
        }
    }
    // 3. Brent's method on the margin.
    let mut g = |u: Real| -> Result<Real, ()> { Ok(margin(rows, n, u, sign, &mut iv).0) };
    let (a, b) = crate::roots::boundary(&mut g, u0, m0, u1, m1, settings.tolerance, 0.0, 200)
        .unwrap_or((u0, u1));
    // 4. Shares at the bound, and the limiting row: the most violated row just above it.
    margin(rows, n, a, sign, &mut iv);
    let mut alpha = trial;
    shares_in(&iv, n, &mut alpha);
    let uu = sign * b;
    let mut row = None;
    let mut worst = 0.0;
    for (k, r) in rows.iter().enumerate() {
        let al = alpha[r.arm];
        let v = (r.d0 + r.d1 * al) * uu + r.n0 + r.n1 * al;
        let viol = (r.lo - v).max(v - r.hi) / row_scale(r);
        if row.is_none() || viol > worst {
            worst = viol;
            row = Some(k);
        }
    }
    warm.clear();
    warm.extend_from_slice(&alpha);
    ShareBound::Bounded { u: a, alpha, row }
}

/// A bound function `f(alpha) = (h - n0 - n1 alpha) / (d0 + d1 alpha)` of the line search
/// (equation (31)), continuous and monotone between poles (Lemma 4.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundFunction {
    /// The torque bound used (`hi` where the coefficient of `u` is positive, `lo` where it is
    /// negative).
    pub h: Real,
    /// See the type docs.
    pub d0: Real,
    /// See the type docs.
    pub d1: Real,
    /// See the type docs.
    pub n0: Real,
    /// See the type docs.
    pub n1: Real,
    /// Index of the row (into the share rows).
    pub row: usize,
}

impl BoundFunction {
    /// Value at `alpha`.
    pub fn at(&self, alpha: Real) -> Real {
        (self.h - self.n0 - self.n1 * alpha) / (self.d0 + self.d1 * alpha)
    }

    /// Sign of the derivative (constant between poles): > 0 increasing, < 0 decreasing.
    pub fn slope(&self) -> Real {
        -self.n1 * self.d0 - self.d1 * (self.h - self.n0)
    }

    /// Parameters in `[lo, hi]` where `self` and `other` are equal (at most two, Lemma 4.2).
    pub fn intersections(&self, other: &BoundFunction, lo: Real, hi: Real) -> [Option<Real>; 2] {
        // (A1 - B1 a)(C2 + D2 a) = (A2 - B2 a)(C1 + D1 a) with A = h - n0, B = n1, C = d0, D = d1.
        let (a1, b1, c1, d1) = (self.h - self.n0, self.n1, self.d0, self.d1);
        let (a2, b2, c2, d2) = (other.h - other.n0, other.n1, other.d0, other.d1);
        let qa = -b1 * d2 + b2 * d1;
        let qb = a1 * d2 - b1 * c2 - a2 * d1 + b2 * c1;
        let qc = a1 * c2 - a2 * c1;
        let mut out = [None, None];
        let inside = |r: Real| r.is_finite() && r >= lo && r <= hi;
        let scale = qa.abs().max(qb.abs()).max(qc.abs());
        if scale == 0.0 {
            return out;
        }
        if qa.abs() <= 1e-14 * scale {
            if qb != 0.0 {
                let r = -qc / qb;
                if inside(r) {
                    out[0] = Some(r);
                }
            }
            return out;
        }
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            return out;
        }
        let sq = disc.sqrt();
        let q = -0.5 * (qb + qb.signum() * sq + if qb == 0.0 { sq } else { 0.0 });
        let r1 = q / qa;
        let r2 = if q != 0.0 { qc / q } else { r1 };
        if inside(r1) {
            out[0] = Some(r1);
        }
        if inside(r2) && (r2 - r1).abs() > 1e-15 {
            out[1] = Some(r2);
        }
        out
    }
}

/// Which line search [`line_search_max`] uses on each continuity interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum OldAlgorithm {
    /// Algorithm 4.3 (acceleration) / 4.4 (deceleration): candidate points, the
    /// intersections of an increasing and a decreasing bound function.
    #[default]
    CandidatePoints,
    /// Algorithm 4.2: walk the minimum acceleration curve built by Algorithm 4.1 until it meets
    /// a decreasing function.
    MinimumCurve,
}

/// A piece of the minimum acceleration curve: `function` is the lowest on `[from, to]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePiece {
    /// Start of the piece.
    pub from: Real,
    /// End of the piece.
    pub to: Real,
    /// The bound function.
    pub function: BoundFunction,
}

/// Algorithm 4.1: the minimum acceleration curve `f(alpha) = min_j f_j(alpha)` on `[a, b]`
/// (the functions continuous there), as pieces.
pub fn minimum_curve(funs: &[BoundFunction], a: Real, b: Real) -> Vec<CurvePiece> {
    let mut out = Vec::new();
    if funs.is_empty() {
        return out;
    }
    let lowest_at = |alpha: Real, probe: Real| -> usize {
        let mut best = 0;
        for (j, f) in funs.iter().enumerate() {
            let (v, w) = (f.at(alpha), funs[best].at(alpha));
            let tie = (v - w).abs() <= 1e-12 * v.abs().max(w.abs()).max(1.0);
            if (!tie && v < w) || (tie && f.at(probe) < funs[best].at(probe)) {
                best = j;
            }
        }
        best
    };
    let eps = 1e-9 * (b - a).max(1e-300);
    let mut cur = lowest_at(a, (a + eps).min(b));
    let mut start = a;
    for _ in 0..=4 * funs.len() * funs.len() {
        let mut next = b;
        let mut next_fun = None;
        for (j, g) in funs.iter().enumerate() {
            if j == cur {
                continue;
            }
            for r in funs[cur].intersections(g, start, b).into_iter().flatten() {
                if r <= start + 1e-14 * (1.0 + start.abs()) || r >= next {
                    continue;
                }
                // It takes over if it is lower just after r.
                let probe = (r + eps).min(b);
                if g.at(probe) < funs[cur].at(probe) {
                    next = r;
                    next_fun = Some(j);
                }
            }
        }
        out.push(CurvePiece {
            from: start,
            to: next,
            function: funs[cur],
        });
        match next_fun {
            Some(j) if next < b => {
                start = next;
                cur = j;
            }
            _ => break,
        }
    }
    out
}

/// `max_alpha min_j f_j(alpha)` on `[a, b]` for functions continuous there: `(alpha*, value)`.
fn max_min(
    funs: &[BoundFunction],
    slopes: &mut Vec<Real>,
    warm: &mut Option<(usize, usize)>,
    a: Real,
    b: Real,
    alg: OldAlgorithm,
) -> (Real, Real) {
    if funs.is_empty() {
        return (a, Real::INFINITY);
    }
    let fmin = |alpha: Real| {
        funs.iter()
            .map(|f| f.at(alpha))
            .fold(Real::INFINITY, Real::min)
    };
    match alg {
        OldAlgorithm::MinimumCurve => {
            let curve = minimum_curve(funs, a, b);
            // Algorithm 4.2: stop at the first decreasing function.
            for (i, p) in curve.iter().enumerate() {
                if p.function.slope() < 0.0 {
                    let alpha = if i == 0 { a } else { p.from };
                    return (alpha, fmin(alpha));
                }
            }
            (b, fmin(b))
        }
        OldAlgorithm::CandidatePoints => {
            slopes.clear();
            slopes.extend(funs.iter().map(BoundFunction::slope));
            // The candidate point of the last query's optimum first: if it is on the minimum
            // curve it is the optimum (the increasing and the decreasing part of the curve meet
            // there), which the full search of step 1 would find as its lowest candidate.
            if let Some((rk, rl)) = *warm {
                let pk = funs.iter().position(|f| f.row == rk);
                let pl = funs.iter().position(|f| f.row == rl);
                if let (Some(i), Some(j)) = (pk, pl)
                    && slopes[i] >= 0.0
                    && slopes[j] < 0.0
                {
                    for r in funs[i].intersections(&funs[j], a, b).into_iter().flatten() {
                        let v = funs[i].at(r);
                        let m = fmin(r);
                        if v <= m + 1e-10 * v.abs().max(1.0) {
                            return (r, m);
                        }
                    }
                }
            }
            // No candidate point can be on the minimum curve when the decreasing part is already
            // lowest at the left end (then it is lowest everywhere: the optimum is the left end)
            // or the increasing part is lowest at the right end (the optimum is the right end).
            let (mut ia, mut da, mut ib, mut db) = (
                Real::INFINITY,
                Real::INFINITY,
                Real::INFINITY,
                Real::INFINITY,
            );
            for (i, f) in funs.iter().enumerate() {
                let (va, vb) = (f.at(a), f.at(b));
                if slopes[i] >= 0.0 {
                    ia = ia.min(va);
                    ib = ib.min(vb);
                } else {
                    da = da.min(va);
                    db = db.min(vb);
                }
            }
            if da <= ia {
                return (a, da.min(ia));
            }
            if ib <= db {
                return (b, ib.min(db));
            }
            // Step 1: candidate points (increasing meets decreasing).
            let mut lowest: Option<(Real, Real)> = None;
            let mut pair = None;
            for (i, f) in funs.iter().enumerate() {
                if slopes[i] < 0.0 {
                    continue;
                }
                for (j, g) in funs.iter().enumerate() {
                    if slopes[j] >= 0.0 {
                        continue;
                    }
                    for r in f.intersections(g, a, b).into_iter().flatten() {
                        let v = f.at(r);
                        if lowest.is_none_or(|l| v < l.1) {
                            lowest = Some((r, v));
                            pair = Some((f.row, g.row));
                        }
                    }
                }
            }
            // Step 2/3: the lowest candidate, if it is on the minimum curve.
            if let Some((r, v)) = lowest {
                let m = fmin(r);
                if v <= m + 1e-10 * v.abs().max(1.0) {
                    *warm = pair;
                    return (r, m);
                }
            }
            // Step 4: the function lowest at the left end decides the end.
            let eps = 1e-9 * (b - a).max(1e-300);
            let probe = (a + eps).min(b);
            let mut best = 0;
            for (i, f) in funs.iter().enumerate() {
                let (v, w) = (f.at(a), funs[best].at(a));
                let tie = (v - w).abs() <= 1e-12 * v.abs().max(w.abs()).max(1.0);
                if (!tie && v < w) || (tie && f.at(probe) < funs[best].at(probe)) {
                    best = i;
                }
            }
            if slopes[best] < 0.0 {
                (a, fmin(a))
            } else {
                (b, fmin(b))
            }
        }
    }
}

/// Two-arm rows as functions of `alpha = alpha_1` (`alpha_2 = 1 - alpha`):
/// `lo <= (D0 + D1 alpha) u + N0 + N1 alpha <= hi`, with `u` mirrored by `sign`.
fn two_arm_form(r: &ShareRow, sign: Real) -> (Real, Real, Real, Real) {
    let (d0, d1, n0, n1) = if r.arm == 0 {
        (r.d0, r.d1, r.n0, r.n1)
    } else {
        (r.d0 + r.d1, -r.d1, r.n0 + r.n1, -r.n1)
    };
    (sign * d0, sign * d1, n0, n1)
}

/// Reusable buffers of [`line_search_max_with`].
#[derive(Clone, Debug, Default)]
pub struct LineScratch {
    forms: Vec<(Real, Real, Real, Real)>,
    poles: Vec<Real>,
    ends: Vec<Real>,
    funs: Vec<BoundFunction>,
    slopes: Vec<Real>,
    warm: [Option<(usize, usize)>; 2],
    alpha: [Real; 2],
}

impl LineScratch {
    /// The shares `(alpha_1, alpha_2)` of the last bound found.
    pub fn alpha(&self) -> [Real; 2] {
        self.alpha
    }
}

/// The largest admissible `u` (`sign = 1`, Algorithm 4.3 / 4.2) or the largest `-u`
/// (`sign = -1`, Algorithm 4.4) of the two-arm share model at one phase-plane point.
pub fn line_search_max(rows: &[ShareRow], sign: Real, alg: OldAlgorithm) -> ShareBound {
    let mut sc = LineScratch::default();
    match line_search_max_with(&mut sc, rows, sign, alg) {
        ShareBound::Bounded { u, row, .. } => ShareBound::Bounded {
            u,
            alpha: sc.alpha.to_vec(),
            row,
        },
        other => other,
    }
}

/// [`line_search_max`] with reusable buffers and without allocation (after the first calls):
/// the shares of a bounded result are left in the scratch ([`LineScratch::alpha`]), its
/// `alpha` field is empty.
pub fn line_search_max_with(
    sc: &mut LineScratch,
    rows: &[ShareRow],
    sign: Real,
    alg: OldAlgorithm,
) -> ShareBound {
    let tol = 1e-9;
    sc.forms.clear();
    sc.forms.extend(rows.iter().map(|r| two_arm_form(r, sign)));
    // Rows that never involve u restrict the domain of alpha.
    let dscale = sc
        .forms
        .iter()
        .map(|f| f.0.abs() + f.1.abs())
        .fold(0.0, Real::max)
        .max(1e-300);
    let (mut dlo, mut dhi) = (0.0, 1.0);
    let mut dom_row = None;
    sc.poles.clear();
    for (k, r) in rows.iter().enumerate() {
        let (d0, d1, n0, n1) = sc.forms[k];
        if d0.abs() + d1.abs() <= 1e-13 * dscale {
            let scale = row_scale(r);
            if n1.abs() <= 1e-15 * (n0.abs() + scale) {
                if n0 < r.lo - tol * scale || n0 > r.hi + tol * scale {
                    return ShareBound::Inadmissible { row: Some(k) };
                }
                continue;
            }
            let (a, b) = ((r.lo - n0) / n1, (r.hi - n0) / n1);
            let (l, h) = if n1 > 0.0 { (a, b) } else { (b, a) };
            if l > dlo {
                dlo = l;
                dom_row = Some(k);
            }
            if h < dhi {
                dhi = h;
                dom_row = Some(k);
            }
            continue;
        }
        if d1 != 0.0 {
            let p = -d0 / d1;
            if p > 0.0 && p < 1.0 {
                sc.poles.push(p);
            }
        }
    }
    if dlo > dhi + tol {
        return ShareBound::Inadmissible {
            row: dom_row.or_else(|| culprit(rows, 2, sign)),
        };
    }
    let dhi = dhi.max(dlo);
    sc.poles.retain(|&p| p > dlo && p < dhi);
    sc.poles.sort_by(|a, b| a.total_cmp(b));
    sc.ends.clear();
    sc.ends.push(dlo);
    sc.ends.extend(sc.poles.iter().copied());
    sc.ends.push(dhi);
    let mut best: Option<(Real, Real)> = None;
    let mut unbounded = false;
    for w in 0..sc.ends.len() - 1 {
        let (w0, w1) = (sc.ends[w], sc.ends[w + 1]);
        let (mut a, mut b) = (w0, w1);
        let eps = 1e-12 * (b - a).max(1e-300);
        let (pole_a, pole_b) = (w > 0, w + 2 < sc.ends.len());
        if pole_a {
            a += eps;
        }
        if pole_b {
            b -= eps;
        }
        if b < a {
            continue;
        }
        let mid = 0.5 * (a + b);
        sc.funs.clear();
        for (k, r) in rows.iter().enumerate() {
            let (d0, d1, n0, n1) = sc.forms[k];
            if d0.abs() + d1.abs() <= 1e-13 * dscale {
                continue;
            }
            let den = d0 + d1 * mid;
            let h = if den > 0.0 { r.hi } else { r.lo };
            if !h.is_finite() {
                continue;
            }
            sc.funs.push(BoundFunction {
                h,
                d0,
                d1,
                n0,
                n1,
                row: k,
            });
        }
        if sc.funs.is_empty() {
            unbounded = true;
            continue;
        }
        let wi = usize::from(sign < 0.0);
        let (alpha, v) = max_min(&sc.funs, &mut sc.slopes, &mut sc.warm[wi], a, b, alg);
        if best.is_none_or(|bst| v > bst.1) {
            best = Some((alpha, v));
        }
        // The poles themselves: evaluate exactly there.
        for (p, is_pole) in [(w0, pole_a), (w1, pole_b)] {
            if !is_pole {
                continue;
            }
            let (lo, hi, _, _, worst, _) = u_interval(rows, &alpha_vec(p), sign, tol);
            if admissible(lo, hi, worst, tol) && best.is_none_or(|bst| hi > bst.1) {
                best = Some((p, hi));
            }
        }
    }
    if unbounded {
        return ShareBound::Unbounded;
    }
    let Some((alpha, _)) = best else {
        return ShareBound::Inadmissible {
            row: dom_row.or_else(|| culprit(rows, 2, sign)),
        };
    };
    let av = alpha_vec(alpha);
    let (lo, hi, _, hi_row, worst, _) = u_interval(rows, &av, sign, tol);
    if admissible(lo, hi, worst, tol) {
        sc.alpha = av;
        return ShareBound::Bounded {
            u: hi,
            alpha: Vec::new(),
            row: hi_row,
        };
    }
    let poles = sc.poles.clone();
    let b = exhaustive(rows, sign, dlo, dhi, &poles, tol);
    if let ShareBound::Bounded { alpha, u, row } = b {
        sc.alpha = [alpha[0], alpha[1]];
        return ShareBound::Bounded {
            u,
            alpha: Vec::new(),
            row,
        };
    }
    b
}

fn alpha_vec(a: Real) -> [Real; 2] {
    [a, 1.0 - a]
}

/// The largest admissible `u` over every breakpoint of the bound functions (used when the
/// maximizer of the minimum acceleration curve is not admissible, near the maximum velocity
/// curve).
fn exhaustive(
    rows: &[ShareRow],
    sign: Real,
    dlo: Real,
    dhi: Real,
    poles: &[Real],
    tol: Real,
) -> ShareBound {
    let mut funs = Vec::with_capacity(2 * rows.len());
    for (k, r) in rows.iter().enumerate() {
        let (d0, d1, n0, n1) = two_arm_form(r, sign);
        for h in [r.lo, r.hi] {
            if h.is_finite() && (d0 != 0.0 || d1 != 0.0) {
                funs.push(BoundFunction {
                    h,
                    d0,
                    d1,
                    n0,
                    n1,
                    row: k,
                });
            }
        }
    }
    let mut cands = vec![dlo, dhi];
    cands.extend_from_slice(poles);
    for (i, f) in funs.iter().enumerate() {
        for g in &funs[i + 1..] {
            cands.extend(f.intersections(g, dlo, dhi).into_iter().flatten());
        }
    }
    let mut best: Option<(Real, Real, Option<usize>)> = None;
    for &c in &cands {
        let (lo, hi, _, hi_row, worst, _) = u_interval(rows, &alpha_vec(c), sign, tol);
        if admissible(lo, hi, worst, tol) && best.is_none_or(|b| hi > b.1) {
            best = Some((c, hi.max(lo), hi_row));
        }
    }
    match best {
        Some((a, u, row)) => ShareBound::Bounded {
            u,
            alpha: alpha_vec(a).to_vec(),
            row,
        },
        None => ShareBound::Inadmissible {
            row: culprit(rows, 2, sign),
        },
    }
}
