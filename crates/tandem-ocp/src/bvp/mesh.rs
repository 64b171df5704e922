//! The cubic Hermite interpolant, the residual estimate on each interval, and mesh refinement.

use super::collocation::{Collocation, Rhs};
use super::problem::BvpProblem;

/// Evaluates the cubic Hermite interpolant of node values `y` and slopes `yp` (node-major,
/// `n` per node) on mesh `x` at `t` into `out`, and its derivative into `dout` if given.
pub(crate) fn hermite(
    x: &[f64],
    y: &[f64],
    yp: &[f64],
    n: usize,
    t: f64,
    out: &mut [f64],
    dout: Option<&mut [f64]>,
) {
    let m = x.len();
    // Interval i with x[i] <= t < x[i + 1], clamped to the end intervals.
    let i = x.partition_point(|&v| v <= t).clamp(1, m - 1) - 1;
    hermite_on(x, y, yp, n, i, t, out, dout);
}

/// As [`hermite`] on a known interval `i`.
#[allow(clippy::too_many_arguments)]
fn hermite_on(
    x: &[f64],
    y: &[f64],
    yp: &[f64],
    n: usize,
    i: usize,
    t: f64,
    out: &mut [f64],
    dout: Option<&mut [f64]>,
) {
    let h = x[i + 1] - x[i];
    let s = (t - x[i]) / h;
    let (s2, s3) = (s * s, s * s * s);
    let (h00, h10, h01, h11) = (
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        3.0 * s2 - 2.0 * s3,
        s3 - s2,
    );
    let (y0, y1) = (&y[i * n..(i + 1) * n], &y[(i + 1) * n..(i + 2) * n]);
    let (d0, d1) = (&yp[i * n..(i + 1) * n], &yp[(i + 1) * n..(i + 2) * n]);
    for j in 0..n {
        out[j] = h00 * y0[j] + h * h10 * d0[j] + h01 * y1[j] + h * h11 * d1[j];
    }
    if let Some(dout) = dout {
        let (g00, g10, g11) = (
            6.0 * (s2 - s) / h,
            3.0 * s2 - 4.0 * s + 1.0,
            3.0 * s2 - 2.0 * s,
        );
        for j in 0..n {
            dout[j] = g00 * (y0[j] - y1[j]) + g10 * d0[j] + g11 * d1[j];
        }
    }
}

/// Scratch for [`rms_residuals`].
pub(crate) struct ResidualScratch {
    y: Vec<f64>,
    yp: Vec<f64>,
    f: Vec<f64>,
}

impl ResidualScratch {
    pub fn new(n: usize) -> Self {
        Self {
            y: vec![0.0; n],
            yp: vec![0.0; n],
            f: vec![0.0; n],
        }
    }
}

/// RMS over each interval of the relative residual `(u' - f(t, u)) / (1 + |f|)` of the cubic
/// interpolant `u`, by 5-point Lobatto quadrature (the residual vanishes at the nodes; at the
/// midpoint it is `1.5 r / h` for the collocation residual `r`), as in Kierzenka and Shampine.
pub(crate) fn rms_residuals<P: BvpProblem + ?Sized>(
    rhs: &Rhs<'_, P>,
    x: &[f64],
    y: &[f64],
    p: &[f64],
    col: &Collocation,
    scratch: &mut ResidualScratch,
    out: &mut Vec<f64>,
) {
    let n = rhs.n;
    let m = x.len();
    out.clear();
    let offset = (3.0f64 / 7.0).sqrt() * 0.5;
    for i in 0..m - 1 {
        let h = x[i + 1] - x[i];
        let mut mid = 0.0;
        for j in 0..n {
            let e = i * n + j;
            let r = 1.5 * col.res[e] / h / (1.0 + col.f_mid[e].abs());
            mid += r * r;
        }
        let mut sides = 0.0;
        for sign in [-1.0, 1.0] {
            let t = x[i] + (0.5 + sign * offset) * h;
            hermite_on(x, y, &col.f, n, i, t, &mut scratch.y, Some(&mut scratch.yp));
            rhs.eval(t, &scratch.y, p, &mut scratch.f);
            for j in 0..n {
                let r = (scratch.yp[j] - scratch.f[j]) / (1.0 + scratch.f[j].abs());
                sides += r * r;
            }
        }
        out.push((0.5 * (32.0 / 45.0 * mid + 49.0 / 90.0 * sides)).sqrt());
    }
}

/// Nodes to add: one in the middle of intervals with residual in `(tol, 100 tol)`, two (at the
/// thirds) where it is at least `100 tol`.
pub(crate) fn nodes_to_add(rms: &[f64], tol: f64) -> usize {
    rms.iter()
        .map(|&r| {
            if r >= 100.0 * tol {
                2
            } else if r > tol {
                1
            } else {
                0
            }
        })
        .sum()
}

/// The refined mesh (see [`nodes_to_add`]).
pub(crate) fn refine(x: &[f64], rms: &[f64], tol: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(x.len() + nodes_to_add(rms, tol));
    for i in 0..x.len() - 1 {
        out.push(x[i]);
        let (a, b) = (x[i], x[i + 1]);
        if rms[i] >= 100.0 * tol {
            out.push((2.0 * a + b) / 3.0);
            out.push((a + 2.0 * b) / 3.0);
        } else if rms[i] > tol {
            out.push(0.5 * (a + b));
        }
    }
    out.push(x[x.len() - 1]);
    out
}
