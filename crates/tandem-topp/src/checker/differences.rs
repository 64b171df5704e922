//! Finite differences on a non-uniform time grid, for samples without `qdot` or `qddot`.

use crate::Real;

/// First derivative of row-major `f` (`len * n`) on the time grid `t`: three-point
/// second-order differences (one-sided at both ends). Needs `t.len() >= 3`.
pub(super) fn central_differences(t: &[Real], f: &[Real], n: usize) -> Vec<Real> {
    let m = t.len();
    let mut out = vec![0.0; m * n];
    let at = |k: usize, j: usize| f[k * n + j];
    for k in 0..m {
        // Stencil centre c with neighbours c-1, c+1; evaluate the quadratic's slope at t[k].
        let c = k.clamp(1, m - 2);
        let (t0, t1, t2) = (t[c - 1], t[c], t[c + 1]);
        let x = t[k];
        // Derivatives of the Lagrange basis polynomials at x.
        let l0 = ((x - t1) + (x - t2)) / ((t0 - t1) * (t0 - t2));
        let l1 = ((x - t0) + (x - t2)) / ((t1 - t0) * (t1 - t2));
        let l2 = ((x - t0) + (x - t1)) / ((t2 - t0) * (t2 - t1));
        for j in 0..n {
            out[k * n + j] = l0 * at(c - 1, j) + l1 * at(c, j) + l2 * at(c + 1, j);
        }
    }
    out
}

/// Second derivative of row-major `f` by three-point differences (the first and last samples
/// take those of their neighbours' stencils). Needs `t.len() >= 3`.
pub(super) fn second_differences(t: &[Real], f: &[Real], n: usize) -> Vec<Real> {
    let m = t.len();
    let mut out = vec![0.0; m * n];
    for k in 0..m {
        let c = k.clamp(1, m - 2);
        let (h1, h2) = (t[c] - t[c - 1], t[c + 1] - t[c]);
        for j in 0..n {
            let (a, b, d) = (f[(c - 1) * n + j], f[c * n + j], f[(c + 1) * n + j]);
            out[k * n + j] = 2.0 * (a / (h1 * (h1 + h2)) - b / (h1 * h2) + d / (h2 * (h1 + h2)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finite_differences_are_exact_for_quadratics() {
        let t = [0.0, 0.1, 0.25, 0.3, 0.6];
        let f: Vec<Real> = t.iter().map(|t| 3.0 * t * t - t + 2.0).collect();
        let d = central_differences(&t, &f, 1);
        let dd = second_differences(&t, &f, 1);
        for k in 0..t.len() {
            assert!((d[k] - (6.0 * t[k] - 1.0)).abs() < 1e-12, "{k}: {}", d[k]);
            assert!((dd[k] - 6.0).abs() < 1e-9, "{k}: {}", dd[k]);
        }
    }
}
