//! The exact optimum of a chain problem: minimize `F(y) = sum_i w_i / (sqrt(y_i) +
//! sqrt(y_(i+1)))` over gridpoint values `y_0 ..= y_N`, some of them fixed, subject to linear
//! inequalities that each couple `y_i` and `y_(i+1)` only (and `y >= 0`). RA's discretized
//! problem is of this kind once `u_i = (x_(i+1) - x_i) / (2 Delta_i)` is substituted (the
//! assembly and the certificate that the greedy profile is already optimal are in
//! [`super::ra`]).
//!
//! `F` is convex (each term is one over a positive concave function) and every constraint is a
//! band of width two, so the Newton systems of an interior-point method are tridiagonal: each
//! iteration costs `O(N)`. The method is Mehrotra's predictor-corrector primal-dual method
//! (Nocedal & Wright, "Numerical Optimization", chapters 14 and 19) with an infeasible start:
//! the slacks `s = h - G y` are started at `max(h - G y, s_min)` from the greedy profile (which
//! lies on the boundary), so the primal residual starts nonzero only at the rows the greedy
//! profile meets with equality and falls with every step. The rows `y_i >= 0` are kept with
//! zero residual, so `y > 0` at every iterate and `F` is always defined.
//!
//! It stops on a bound of the objective's distance to the optimum: with multipliers `lambda
//! >= 0`, dual residual `r_d = grad F + G^T lambda` and primal residual `r_p = G y + s - h`,
//! convexity gives `F(y) - F* <= lambda . s - lambda . r_p + sum_i |r_d,i| R_i`, where `R_i`
//! bounds `|y*_i - y_i|` (from an upper bound on `y*`).

use crate::Real;

/// One inequality `c[0] y_stage + c[1] y_(stage+1) <= h` (a coefficient on a fixed value is
/// folded into `h` by the caller; then it is 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ChainRow {
    /// The stage: the row couples `y_stage` and `y_(stage+1)`.
    pub stage: usize,
    /// Coefficients of `y_stage`, `y_(stage+1)`.
    pub c: [Real; 2],
    /// Right-hand side.
    pub h: Real,
}

/// A chain problem (see the module docs).
#[derive(Clone, Debug)]
pub(crate) struct Chain {
    /// `w_i > 0` per stage (length N).
    pub weights: Vec<Real>,
    /// Per gridpoint (length N + 1): the value when fixed (`>= 0`), `None` when free.
    pub fixed: Vec<Option<Real>>,
    /// Upper bounds of the optimum's values (length N + 1), for the stopping bound.
    pub upper: Vec<Real>,
    /// The inequalities besides `y >= 0` (added here for every free value).
    pub rows: Vec<ChainRow>,
}

/// The starting complementarity `s lambda` of every row, as a fraction of the objective over
/// the number of rows (measured on the fixtures and random problems at N = 10 to 3000: 1e-1
/// took the fewest iterations of 1e-3 .. 1).
const MU0: Real = 1e-1;

/// The smallest starting slack (rows are scaled to coefficients of size 1 and `y` to at most
/// 1); rows the start violates or meets with equality start there.
const S_MIN: Real = 1e-4;

/// The centering parameter after a step shorter than half the Newton step (0.3 of it after
/// one shorter than 0.9). Without it 13 of 215 windows stalled or broke down on the cases
/// above; 0.2 .. 0.5 all converged.
const SIGMA_FLOOR: Real = 0.3;

/// Tolerances of [`solve_chain`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct ChainSettings {
    /// Stop when the bound on `F(y) - F*` is below this fraction of `F(y)`.
    pub gap: Real,
    /// ... and no row is violated by more than this (rows scaled to coefficients of size 1
    /// and `y` of size 1).
    pub feasibility: Real,
    /// Most iterations.
    pub max_iterations: usize,
}

impl Default for ChainSettings {
    fn default() -> Self {
        Self {
            gap: 1e-11,
            feasibility: 1e-12,
            max_iterations: 200,
        }
    }
}

/// What [`solve_chain`] found.
#[derive(Clone, Debug)]
pub(crate) struct ChainSolution {
    /// The values (length N + 1; fixed ones as given).
    pub y: Vec<Real>,
    /// The bound on `F(y) - F*` at the end.
    pub gap: Real,
    /// Iterations taken.
    pub iterations: usize,
}

/// Why [`solve_chain`] gave up.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum ChainFailure {
    /// No convergence within the iteration limit (the last bound on `F - F*` and the largest
    /// row residual).
    NotConverged { gap: Real, residual: Real },
    /// The Newton matrix lost positive definiteness or a value became non-finite.
    Numerical,
}

/// `w / (sqrt a + sqrt b)` and its derivatives `[d/da, d/db]`, `[d2/da2, d2/db2, d2/dadb]`
/// (derivatives in a value at 0 are not finite; callers use only those of free values, which
/// stay positive).
#[inline]
pub(crate) fn term(w: Real, a: Real, b: Real) -> (Real, [Real; 2], [Real; 3]) {
    let (ra, rb) = (a.sqrt(), b.sqrt());
    let s = ra + rb;
    let f = w / s;
    let (s2, s3) = (s * s, s * s * s);
    let ga = -w / (2.0 * s2 * ra);
    let gb = -w / (2.0 * s2 * rb);
    let haa = w * (1.0 / (2.0 * a * s3) + 1.0 / (4.0 * a * ra * s2));
    let hbb = w * (1.0 / (2.0 * b * s3) + 1.0 / (4.0 * b * rb * s2));
    let hab = w / (2.0 * s3 * ra * rb);
    (f, [ga, gb], [haa, hbb, hab])
}

/// `F(y)`, with its gradient and (tridiagonal) Hessian over the free values written into
/// `grad`, `diag`, `off`.
fn derivatives(
    chain: &Chain,
    free: &[bool],
    y: &[Real],
    grad: &mut [Real],
    diag: &mut [Real],
    off: &mut [Real],
) -> Real {
    grad.fill(0.0);
    diag.fill(0.0);
    off.fill(0.0);
    let mut f = 0.0;
    for (i, w) in chain.weights.iter().enumerate() {
        let (fi, g, h) = term(*w, y[i], y[i + 1]);
        f += fi;
        let (fa, fb) = (free[i], free[i + 1]);
        if fa {
            grad[i] += g[0];
            diag[i] += h[0];
        }
        if fb {
            grad[i + 1] += g[1];
            diag[i + 1] += h[1];
        }
        if fa && fb {
            off[i] += h[2];
        }
    }
    f
}

/// `F(y)`.
pub(crate) fn objective(weights: &[Real], y: &[Real]) -> Real {
    weights
        .iter()
        .enumerate()
        .map(|(i, w)| w / (y[i].max(0.0).sqrt() + y[i + 1].max(0.0).sqrt()))
        .sum()
}

/// Minimizes the chain problem from `y0` (length N + 1, any point with free values > 0;
/// the greedy profile). See the module docs.
pub(crate) fn solve_chain(
    chain: &Chain,
    y0: &[Real],
    settings: &ChainSettings,
) -> std::result::Result<ChainSolution, ChainFailure> {
    let np = chain.fixed.len();
    let n = np - 1;
    // All rows: the given ones, then y_i >= 0 for every free value (as -y_i <= 0).
    let mut rows = chain.rows.clone();
    for (i, f) in chain.fixed.iter().enumerate() {
        if f.is_none() {
            let (stage, c) = if i < n {
                (i, [-1.0, 0.0])
            } else {
                (i - 1, [0.0, -1.0])
            };
            rows.push(ChainRow { stage, c, h: 0.0 });
        }
    }
    let m = rows.len();
    let is_free: Vec<bool> = chain.fixed.iter().map(Option::is_none).collect();
    let free = |i: usize| is_free[i];
    let mut y: Vec<Real> = (0..np).map(|i| chain.fixed[i].unwrap_or(y0[i])).collect();
    // Free values strictly positive (a stop in the greedy profile): the rows y >= 0 hold with
    // zero residual from the start.
    let y_scale = y.iter().fold(0.0, |m: Real, v| m.max(v.abs())).max(1e-300);
    for (v, &f) in y.iter_mut().zip(&is_free) {
        if f {
            *v = v.max(1e-6 * y_scale);
        }
    }
    let gy = |y: &[Real], r: &ChainRow| r.c[0] * y[r.stage] + r.c[1] * y[r.stage + 1];
    let f0 = objective(&chain.weights, &y);
    let mu0 = MU0 * f0 / m as Real;
    let mut s: Vec<Real> = rows.iter().map(|r| (r.h - gy(&y, r)).max(S_MIN)).collect();
    for (k, r) in rows.iter().enumerate().skip(chain.rows.len()) {
        s[k] = -gy(&y, r); // = y_i exactly
    }
    let mut lam: Vec<Real> = s.iter().map(|s| mu0 / s).collect();

    // Work vectors.
    let (mut grad, mut diag, mut off) = (vec![0.0; np], vec![0.0; np], vec![0.0; n]);
    let (mut rd, mut rp, mut rhs) = (vec![0.0; np], vec![0.0; m], vec![0.0; np]);
    let (mut dy, mut ds, mut dl) = (vec![0.0; np], vec![0.0; m], vec![0.0; m]);
    let (mut ds_aff, mut dl_aff, mut rc) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    let (mut fac_d, mut fac_l) = (vec![0.0; np], vec![0.0; n]);
    let mut last = (Real::INFINITY, Real::INFINITY);
    // Whether the iterate is strictly feasible: from then on the slacks are h - G y exactly
    // and steps are damped by a line search on the barrier function.
    let mut feasible = false;
    let mut alpha_prev: Real = 1.0;

    for it in 0..settings.max_iterations {
        if !feasible && rows.iter().all(|r| r.h - gy(&y, r) > 0.0) {
            feasible = true;
        }
        if feasible {
            for (k, r) in rows.iter().enumerate() {
                s[k] = r.h - gy(&y, r);
            }
        }
        // Objective, gradient and Hessian (tridiagonal) over the free values.
        let f = derivatives(chain, &is_free, &y, &mut grad, &mut diag, &mut off);
        if !f.is_finite() {
            return Err(ChainFailure::Numerical);
        }
        // Residuals.
        rd.copy_from_slice(&grad);
        let mut gap = 0.0;
        let mut lam_rp = 0.0;
        let mut rp_max: Real = 0.0;
        for (k, r) in rows.iter().enumerate() {
            rd[r.stage] += r.c[0] * lam[k];
            rd[r.stage + 1] += r.c[1] * lam[k];
            rp[k] = if feasible {
                0.0
            } else {
                gy(&y, r) + s[k] - r.h
            };
            gap += s[k] * lam[k];
            lam_rp += lam[k] * rp[k];
            rp_max = rp_max.max(rp[k].abs());
        }
        let mut rd_bound = 0.0;
        for i in 0..np {
            if free(i) {
                rd_bound += rd[i].abs() * chain.upper[i].max(y[i]);
            } else {
                rd[i] = 0.0;
            }
        }
        let bound = gap + lam_rp.abs() + rd_bound;
        last = (bound, rp_max);
        if bound <= settings.gap * f && rp_max <= settings.feasibility {
            return Ok(ChainSolution {
                y,
                gap: bound,
                iterations: it,
            });
        }
        let mu = gap / m as Real;
        // Newton matrix H + G^T (Lambda / S) G.
        for (k, r) in rows.iter().enumerate() {
            let d = lam[k] / s[k];
            let (i, j) = (r.stage, r.stage + 1);
            diag[i] += d * r.c[0] * r.c[0];
            diag[j] += d * r.c[1] * r.c[1];
            off[i] += d * r.c[0] * r.c[1];
        }
        for i in 0..np {
            if !free(i) {
                diag[i] = 1.0;
                if i > 0 {
                    off[i - 1] = 0.0;
                }
                if i < n {
                    off[i] = 0.0;
                }
            }
        }
        if !factor(&diag, &off, &mut fac_d, &mut fac_l) {
            return Err(ChainFailure::Numerical);
        }
        // Predictor (sigma = 0), then corrector.
        for k in 0..m {
            rc[k] = s[k] * lam[k];
        }
        newton(
            &rows,
            &rd,
            &rp,
            &rc,
            &s,
            &lam,
            &free,
            &fac_d,
            &fac_l,
            &mut rhs,
            &mut dy,
            &mut ds_aff,
            &mut dl_aff,
        );
        let a_aff = step_to_boundary(&s, &ds_aff, 1.0).min(step_to_boundary(&lam, &dl_aff, 1.0));
        let mu_aff = (0..m)
            .map(|k| (s[k] + a_aff * ds_aff[k]) * (lam[k] + a_aff * dl_aff[k]))
            .sum::<Real>()
            / m as Real;
        // Mehrotra's centering, kept up after short steps (the objective's curvature, not a
        // constraint, cut the step; without it the iterates lose centrality and stall).
        let floor = if alpha_prev < 0.5 {
            SIGMA_FLOOR
        } else if alpha_prev < 0.9 {
            0.3 * SIGMA_FLOOR
        } else {
            0.0
        };
        let sigma = (mu_aff / mu).clamp(0.0, 1.0).powi(3).max(floor);
        let target = sigma * mu;
        for k in 0..m {
            rc[k] = s[k] * lam[k] + ds_aff[k] * dl_aff[k] - target;
        }
        newton(
            &rows, &rd, &rp, &rc, &s, &lam, &free, &fac_d, &fac_l, &mut rhs, &mut dy, &mut ds,
            &mut dl,
        );
        // The slope of the barrier function F - target sum log s along dy (ds = -G dy once
        // feasible); without the corrector the direction is a descent one.
        let slope = |dy: &[Real], ds: &[Real]| {
            let g: Real = (0..np).map(|i| grad[i] * dy[i]).sum();
            g - target * (0..m).map(|k| ds[k] / s[k]).sum::<Real>()
        };
        if feasible && slope(&dy, &ds) >= 0.0 {
            for k in 0..m {
                rc[k] = s[k] * lam[k] - target;
            }
            newton(
                &rows, &rd, &rp, &rc, &s, &lam, &free, &fac_d, &fac_l, &mut rhs, &mut dy, &mut ds,
                &mut dl,
            );
        }
        let tau = (1.0 - mu / f.max(1e-300)).clamp(0.9, 0.995);
        let mut alpha = step_to_boundary(&s, &ds, tau)
            .min(step_to_boundary(&lam, &dl, tau))
            .min(1.0);
        if feasible {
            let barrier = |y: &[Real]| {
                let mut v = objective(&chain.weights, y);
                for r in &rows {
                    v -= target * (r.h - gy(y, r)).ln();
                }
                v
            };
            let (phi, g) = (barrier(&y), slope(&dy, &ds));
            let mut trial = y.clone();
            loop {
                for i in 0..np {
                    trial[i] = y[i] + alpha * dy[i];
                }
                let v = barrier(&trial);
                if v <= phi + 1e-4 * alpha * g || alpha < 1e-10 || g >= 0.0 {
                    break;
                }
                alpha *= 0.5;
            }
        }
        alpha_prev = alpha;
        for i in 0..np {
            y[i] += alpha * dy[i];
        }
        for k in 0..m {
            s[k] += alpha * ds[k];
            lam[k] += alpha * dl[k];
        }
        if !y.iter().all(|v| v.is_finite()) {
            return Err(ChainFailure::Numerical);
        }
    }
    Err(ChainFailure::NotConverged {
        gap: last.0,
        residual: last.1,
    })
}

/// The Newton direction for complementarity residual `rc` (`S Lambda e` minus the target):
/// `(H + G^T D G) dy = -r_d - G^T (D r_p - rc / s)`, `ds = -r_p - G dy`,
/// `dl = -(rc + lam ds) / s`.
#[allow(clippy::too_many_arguments)]
fn newton(
    rows: &[ChainRow],
    rd: &[Real],
    rp: &[Real],
    rc: &[Real],
    s: &[Real],
    lam: &[Real],
    free: &dyn Fn(usize) -> bool,
    fac_d: &[Real],
    fac_l: &[Real],
    rhs: &mut [Real],
    dy: &mut [Real],
    ds: &mut [Real],
    dl: &mut [Real],
) {
    for (i, v) in rhs.iter_mut().enumerate() {
        *v = -rd[i];
    }
    for (k, r) in rows.iter().enumerate() {
        let t = (lam[k] * rp[k] - rc[k]) / s[k];
        rhs[r.stage] -= r.c[0] * t;
        rhs[r.stage + 1] -= r.c[1] * t;
    }
    for (i, v) in rhs.iter_mut().enumerate() {
        if !free(i) {
            *v = 0.0;
        }
    }
    solve_factored(fac_d, fac_l, rhs, dy);
    for (k, r) in rows.iter().enumerate() {
        ds[k] = -rp[k] - (r.c[0] * dy[r.stage] + r.c[1] * dy[r.stage + 1]);
        dl[k] = -(rc[k] + lam[k] * ds[k]) / s[k];
    }
}

/// The largest `alpha <= 1` with `v + alpha dv >= (1 - tau) v` (the fraction `tau` of the way to
/// the boundary).
fn step_to_boundary(v: &[Real], dv: &[Real], tau: Real) -> Real {
    v.iter().zip(dv).fold(
        1.0,
        |a: Real, (v, d)| {
            if *d < 0.0 { a.min(-tau * v / d) } else { a }
        },
    )
}

/// `L D L^T` of the symmetric tridiagonal matrix with diagonal `diag` and off-diagonal `off`;
/// `false` unless positive definite.
fn factor(diag: &[Real], off: &[Real], d: &mut [Real], l: &mut [Real]) -> bool {
    d[0] = diag[0];
    if !(d[0] > 0.0 && d[0].is_finite()) {
        return false;
    }
    for i in 1..diag.len() {
        l[i - 1] = off[i - 1] / d[i - 1];
        d[i] = diag[i] - l[i - 1] * off[i - 1];
        if !(d[i] > 0.0 && d[i].is_finite()) {
            return false;
        }
    }
    true
}

/// Solves `L D L^T x = b`.
fn solve_factored(d: &[Real], l: &[Real], b: &[Real], x: &mut [Real]) {
    x[0] = b[0];
    for i in 1..b.len() {
        x[i] = b[i] - l[i - 1] * x[i - 1];
    }
    for (xi, di) in x.iter_mut().zip(d) {
        *xi /= di;
    }
    for i in (0..b.len() - 1).rev() {
        x[i] -= l[i] * x[i + 1];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two stages, the middle value free, one row `y_1 <= 2`: the optimum is `y_1 = 2` (the
    /// objective falls as `y_1` grows).
    #[test]
    fn a_single_free_value_goes_to_its_bound() {
        let chain = Chain {
            weights: vec![1.0, 1.0],
            fixed: vec![Some(0.0), None, Some(0.0)],
            upper: vec![0.0, 2.0, 0.0],
            rows: vec![ChainRow {
                stage: 0,
                c: [0.0, 1.0],
                h: 2.0,
            }],
        };
        let sol = solve_chain(&chain, &[0.0, 1.0, 0.0], &ChainSettings::default()).unwrap();
        assert!((sol.y[1] - 2.0).abs() < 1e-9, "{:?}", sol);
        let t = objective(&chain.weights, &sol.y);
        assert!((t - 2.0 / 2.0_f64.sqrt()).abs() < 1e-9);
    }

    /// A row with coefficients of one sign on both ends of a stage (`y_1 + y_2 <= 2`, the
    /// lattice property fails): equal weights make the optimum symmetric, `y_1 = y_2 = 1`,
    /// where the greedy choice `y_1 = 2, y_2 = 0` would stop.
    #[test]
    fn a_coupling_row_is_shared_by_both_ends() {
        let chain = Chain {
            weights: vec![1.0, 1.0, 1.0],
            fixed: vec![Some(1.0), None, None, Some(1.0)],
            upper: vec![1.0, 2.0, 2.0, 1.0],
            rows: vec![
                ChainRow {
                    stage: 1,
                    c: [1.0, 1.0],
                    h: 2.0,
                },
                ChainRow {
                    stage: 0,
                    c: [0.0, 1.0],
                    h: 2.0,
                },
            ],
        };
        let sol = solve_chain(&chain, &[1.0, 2.0, 0.0, 1.0], &ChainSettings::default()).unwrap();
        assert!(
            (sol.y[1] - 1.0).abs() < 1e-8 && (sol.y[2] - 1.0).abs() < 1e-8,
            "{sol:?}"
        );
        assert!(sol.gap <= 1e-10 * objective(&chain.weights, &sol.y));
    }
}
