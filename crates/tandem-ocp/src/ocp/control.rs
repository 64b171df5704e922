//! The control that minimizes the Hamiltonian: `min 1/2 u' R u + c' u` over a box
//! `lo <= u <= hi` (`c = G' lambda`), and the smooth clip used for continuation.

use nalgebra::{DMatrix, DVector};

/// The box-constrained QP `min 1/2 u' R u + c' u, lo <= u <= hi` for a fixed symmetric
/// positive definite `R` (`nu x nu`).
///
/// With a diagonal `R` the answer is the clipped unconstrained minimizer, computed without
/// allocation. Otherwise a primal active-set method solves it exactly: from a feasible start,
/// minimize over the free controls, stop at the first bound in the way and fix that control,
/// release a fixed control whose multiplier has the wrong sign; strict convexity makes the
/// objective fall at each step, so no set repeats and the loop ends.
#[derive(Clone, Debug)]
pub struct BoxQp {
    r: DMatrix<f64>,
    diagonal: bool,
}

impl BoxQp {
    /// For the weight `R`.
    pub fn new(r: &DMatrix<f64>) -> Self {
        let diagonal = (0..r.nrows()).all(|i| (0..r.ncols()).all(|j| i == j || r[(i, j)] == 0.0));
        Self {
            r: r.clone(),
            diagonal,
        }
    }

    /// The minimizer into `u` (length `nu`); `c`, `lo`, `hi` have length `nu`, `lo < hi`
    /// (infinite bounds allowed).
    pub fn solve(&self, c: &[f64], lo: &[f64], hi: &[f64], u: &mut [f64]) {
        let n = c.len();
        if self.diagonal {
            for i in 0..n {
                u[i] = (-c[i] / self.r[(i, i)]).clamp(lo[i], hi[i]);
            }
            return;
        }
        self.active_set(c, lo, hi, u);
    }

    fn active_set(&self, c: &[f64], lo: &[f64], hi: &[f64], u: &mut [f64]) {
        let n = c.len();
        let r = &self.r;
        // Feasible start: the unconstrained minimizer, clipped.
        let unconstrained = r
            .clone()
            .cholesky()
            .map(|ch| ch.solve(&(-DVector::from_column_slice(c))));
        for i in 0..n {
            let v = unconstrained.as_ref().map_or(0.0, |z| z[i]);
            u[i] = v.clamp(lo[i], hi[i]);
        }
        // -1: on the lower bound, +1: on the upper, 0: free.
        let mut side: Vec<i8> = (0..n)
            .map(|i| {
                if u[i] <= lo[i] {
                    -1
                } else if u[i] >= hi[i] {
                    1
                } else {
                    0
                }
            })
            .collect();
        for _ in 0..(20 * n + 20) {
            let free: Vec<usize> = (0..n).filter(|&i| side[i] == 0).collect();
            if !free.is_empty() {
                let k = free.len();
                let mut a = DMatrix::zeros(k, k);
                let mut b = DVector::zeros(k);
                for (p, &i) in free.iter().enumerate() {
                    b[p] = -c[i]
                        - (0..n)
                            .filter(|&j| side[j] != 0)
                            .map(|j| r[(i, j)] * u[j])
                            .sum::<f64>();
                    for (q, &j) in free.iter().enumerate() {
                        a[(p, q)] = r[(i, j)];
                    }
                }
                let Some(z) = a.cholesky().map(|ch| ch.solve(&b)) else {
                    return;
                };
                // Step from u towards z, stopping at the first bound in the way.
                let mut step = 1.0;
                let mut blocking = None;
                for (p, &i) in free.iter().enumerate() {
                    let d = z[p] - u[i];
                    if d > 0.0 && z[p] > hi[i] {
                        let t = (hi[i] - u[i]) / d;
                        if t < step {
                            step = t;
                            blocking = Some((i, 1));
                        }
                    } else if d < 0.0 && z[p] < lo[i] {
                        let t = (lo[i] - u[i]) / d;
                        if t < step {
                            step = t;
                            blocking = Some((i, -1));
                        }
                    }
                }
                for (p, &i) in free.iter().enumerate() {
                    u[i] += step * (z[p] - u[i]);
                }
                if let Some((i, s)) = blocking {
                    side[i] = s;
                    u[i] = if s > 0 { hi[i] } else { lo[i] };
                    continue;
                }
            }
            // At the minimum over the free controls: release the fixed control whose
            // multiplier has the wrong sign the most.
            let mut release = None;
            let mut worst = 0.0;
            for i in 0..n {
                if side[i] == 0 {
                    continue;
                }
                let g = c[i] + (0..n).map(|j| r[(i, j)] * u[j]).sum::<f64>();
                let wrong = if side[i] < 0 { -g } else { g };
                if wrong > worst {
                    worst = wrong;
                    release = Some(i);
                }
            }
            match release {
                Some(i) => side[i] = 0,
                None => return,
            }
        }
    }
}

/// A smooth clip of `v` to `[lo, hi]` with rounding width `epsilon`:
/// `v - p(v - hi) + p(lo - v)` with `p(z) = (z + sqrt(z^2 + epsilon^2)) / 2`, a smooth
/// `max(0, z)`. Returns the value and its derivatives with respect to `lo` and `hi`. Infinite
/// bounds drop out. As `epsilon -> 0` it tends to the exact clip.
pub fn smooth_clip(v: f64, lo: f64, hi: f64, epsilon: f64) -> (f64, f64, f64) {
    let p = |z: f64| {
        let r = (z * z + epsilon * epsilon).sqrt();
        (0.5 * (z + r), 0.5 * (1.0 + z / r))
    };
    let mut u = v;
    let (mut d_lo, mut d_hi) = (0.0, 0.0);
    if hi.is_finite() {
        let (value, slope) = p(v - hi);
        u -= value;
        d_hi = slope;
    }
    if lo.is_finite() {
        let (value, slope) = p(lo - v);
        u += value;
        d_lo = slope;
    }
    (u, d_lo, d_hi)
}

/// The curvatures of [`smooth_clip`]'s two roundings, `(p''(lo - v), p''(v - hi))` with
/// `p''(z) = epsilon^2 / (2 (z^2 + epsilon^2)^(3/2))` (1 / units of the control), 0 for an
/// infinite bound: the derivatives of its `d_lo` with respect to `lo - v` and of its `d_hi`
/// with respect to `v - hi`.
pub fn smooth_clip_curvature(v: f64, lo: f64, hi: f64, epsilon: f64) -> (f64, f64) {
    let pp = |z: f64| {
        let r2 = z * z + epsilon * epsilon;
        0.5 * epsilon * epsilon / (r2 * r2.sqrt())
    };
    (
        if lo.is_finite() { pp(lo - v) } else { 0.0 },
        if hi.is_finite() { pp(v - hi) } else { 0.0 },
    )
}
