//! Cubic interpolating splines through joint-space waypoints.

use crate::Real;
use crate::error::{PathError, Result, check_finite, check_increasing, check_length};
use crate::path::{Path, PathSamples};
use crate::piecewise::PiecewisePolynomial;

/// The condition a cubic spline satisfies at one end.
#[derive(Clone, Debug, PartialEq)]
pub enum EndCondition {
    /// The third derivative is continuous across the first (last) interior knot: the first two
    /// (last two) segments are one cubic. scipy's and toppra's default. With two waypoints it
    /// means `q'` equals the secant slope at that end; with three waypoints and not-a-knot at
    /// both ends the spline is the interpolating parabola (as in scipy).
    NotAKnot,
    /// `q'' = 0` at the end.
    Natural,
    /// Given `q'` at the end (length dof, per unit of s): "clamped". Zeros give a spline that
    /// starts (ends) at rest in s.
    FirstDerivative(Vec<Real>),
    /// Given `q''` at the end (length dof, per unit of s^2).
    SecondDerivative(Vec<Real>),
}

/// A C2 cubic spline through waypoints `q_k` at knots `s_k`, with an [`EndCondition`] at each
/// end. It reproduces `scipy.interpolate.CubicSpline` (and so toppra's `SplineInterpolator`):
/// the knot slopes solve scipy's tridiagonal system and the coefficients follow scipy's formulas,
/// so the coefficients agree with scipy's to rounding.
///
/// Domain: `[s_0, s_(m-1)]` (use [`uniform_knots`] for `[0, 1]`). The spline is C2, so
/// [`Path::breakpoints`] is empty.
#[derive(Clone, Debug, PartialEq)]
pub struct CubicSpline {
    pp: PiecewisePolynomial,
    knots: Vec<Real>,
}

/// `m` uniform knots on `[0, 1]`, as `numpy.linspace(0, 1, m)` computes them (`i * (1 / (m - 1))`,
/// the last exactly 1). Empty for `m == 0`, `[0]` for `m == 1`.
pub fn uniform_knots(m: usize) -> Vec<Real> {
    match m {
        0 => Vec::new(),
        1 => vec![0.0],
        _ => {
            let step = 1.0 / (m - 1) as Real;
            let mut k: Vec<Real> = (0..m).map(|i| i as Real * step).collect();
            k[m - 1] = 1.0;
            k
        }
    }
}

impl CubicSpline {
    /// Spline through `waypoints[k]` (each of length dof >= 1) at `knots[k]` (strictly
    /// increasing, same count >= 2) with the given end conditions.
    pub fn new<W: AsRef<[Real]>>(
        knots: &[Real],
        waypoints: &[W],
        start: EndCondition,
        end: EndCondition,
    ) -> Result<Self> {
        let m = waypoints.len();
        if m < 2 {
            return Err(PathError::TooFewPoints {
                what: "waypoints",
                got: m,
                min: 2,
            });
        }
        check_length("knots", 0, m, knots.len())?;
        check_increasing("knots", knots)?;
        let n = waypoints[0].as_ref().len();
        if n == 0 {
            return Err(PathError::LengthMismatch {
                what: "waypoints",
                index: 0,
                expected: 1,
                got: 0,
            });
        }
        for (k, w) in waypoints.iter().enumerate() {
            let w = w.as_ref();
            check_length("waypoints", k, n, w.len())?;
            check_finite("waypoints", k, w)?;
        }
        for (what, bc) in [("start condition", &start), ("end condition", &end)] {
            if let EndCondition::FirstDerivative(v) | EndCondition::SecondDerivative(v) = bc {
                check_length(what, 0, n, v.len())?;
                check_finite(what, 0, v)?;
            }
        }
        let y = |k: usize, j: usize| waypoints[k].as_ref()[j];
        let dx: Vec<Real> = knots.windows(2).map(|w| w[1] - w[0]).collect();
        // slope[i * n + j]: secant slope of segment i.
        let mut slope = vec![0.0; (m - 1) * n];
        for i in 0..m - 1 {
            for j in 0..n {
                slope[i * n + j] = (y(i + 1, j) - y(i, j)) / dx[i];
            }
        }
        let mut start = start;
        let mut end = end;
        if m == 2 {
            let secant = slope[..n].to_vec();
            if start == EndCondition::NotAKnot {
                start = EndCondition::FirstDerivative(secant.clone());
            }
            if end == EndCondition::NotAKnot {
                end = EndCondition::FirstDerivative(secant);
            }
        }
        // Knot slopes s[k * n + j].
        let mut s = vec![0.0; m * n];
        if m == 3 && start == EndCondition::NotAKnot && end == EndCondition::NotAKnot {
            // The parabola through three points: s0 + s1 = 2 m0, s1 + s2 = 2 m1.
            for j in 0..n {
                let (m0, m1) = (slope[j], slope[n + j]);
                // scipy's 3 x 3 system, solved by elimination.
                let a = [
                    [1.0, 1.0, 0.0],
                    [dx[1], 2.0 * (dx[0] + dx[1]), dx[0]],
                    [0.0, 1.0, 1.0],
                ];
                let b = [2.0 * m0, 3.0 * (dx[0] * m1 + dx[1] * m0), 2.0 * m1];
                let x = solve3(a, b);
                for k in 0..3 {
                    s[k * n + j] = x[k];
                }
            }
        } else {
            // Tridiagonal system: row k reads lower[k] s_(k-1) + diag[k] s_k + upper[k] s_(k+1).
            let mut lower = vec![0.0; m];
            let mut diag = vec![0.0; m];
            let mut upper = vec![0.0; m];
            let mut rhs = vec![0.0; m * n];
            for k in 1..m - 1 {
                lower[k] = dx[k];
                diag[k] = 2.0 * (dx[k - 1] + dx[k]);
                upper[k] = dx[k - 1];
                for j in 0..n {
                    rhs[k * n + j] =
                        3.0 * (dx[k] * slope[(k - 1) * n + j] + dx[k - 1] * slope[k * n + j]);
                }
            }
            match &start {
                EndCondition::NotAKnot => {
                    let d = knots[2] - knots[0];
                    diag[0] = dx[1];
                    upper[0] = d;
                    for j in 0..n {
                        rhs[j] = ((dx[0] + 2.0 * d) * dx[1] * slope[j]
                            + dx[0] * dx[0] * slope[n + j])
                            / d;
                    }
                }
                EndCondition::FirstDerivative(v) => {
                    diag[0] = 1.0;
                    upper[0] = 0.0;
                    rhs[..n].copy_from_slice(v);
                }
                EndCondition::Natural | EndCondition::SecondDerivative(_) => {
                    diag[0] = 2.0 * dx[0];
                    upper[0] = dx[0];
                    for j in 0..n {
                        let value = match &start {
                            EndCondition::SecondDerivative(v) => v[j],
                            _ => 0.0,
                        };
                        rhs[j] = -0.5 * value * dx[0] * dx[0] + 3.0 * (y(1, j) - y(0, j));
                    }
                }
            }
            let l = m - 1;
            match &end {
                EndCondition::NotAKnot => {
                    let d = knots[l] - knots[l - 2];
                    diag[l] = dx[l - 2];
                    lower[l] = d;
                    for j in 0..n {
                        rhs[l * n + j] = (dx[l - 1] * dx[l - 1] * slope[(l - 2) * n + j]
                            + (2.0 * d + dx[l - 1]) * dx[l - 2] * slope[(l - 1) * n + j])
                            / d;
                    }
                }
                EndCondition::FirstDerivative(v) => {
                    diag[l] = 1.0;
                    lower[l] = 0.0;
                    rhs[l * n..].copy_from_slice(v);
                }
                EndCondition::Natural | EndCondition::SecondDerivative(_) => {
                    diag[l] = 2.0 * dx[l - 1];
                    lower[l] = dx[l - 1];
                    for j in 0..n {
                        let value = match &end {
                            EndCondition::SecondDerivative(v) => v[j],
                            _ => 0.0,
                        };
                        rhs[l * n + j] =
                            0.5 * value * dx[l - 1] * dx[l - 1] + 3.0 * (y(l, j) - y(l - 1, j));
                    }
                }
            }
            solve_tridiagonal(&lower, &mut diag, &upper, &mut rhs, n);
            s = rhs;
        }
        // Hermite coefficients, scipy's CubicHermiteSpline formulas.
        let mut coef = vec![0.0; (m - 1) * 4 * n];
        for i in 0..m - 1 {
            for j in 0..n {
                let (s0, s1, mi) = (s[i * n + j], s[(i + 1) * n + j], slope[i * n + j]);
                let t = (s0 + s1 - 2.0 * mi) / dx[i];
                let base = i * 4 * n + j;
                coef[base] = t / dx[i];
                coef[base + n] = (mi - s0) / dx[i] - t;
                coef[base + 2 * n] = s0;
                coef[base + 3 * n] = y(i, j);
            }
        }
        Ok(Self {
            pp: PiecewisePolynomial::from_raw(knots.to_vec(), 3, n, coef),
            knots: knots.to_vec(),
        })
    }

    /// Not-a-knot spline (scipy's and toppra's default) through `waypoints` at `knots`.
    pub fn not_a_knot<W: AsRef<[Real]>>(knots: &[Real], waypoints: &[W]) -> Result<Self> {
        Self::new(
            knots,
            waypoints,
            EndCondition::NotAKnot,
            EndCondition::NotAKnot,
        )
    }

    /// Natural spline (`q'' = 0` at both ends).
    pub fn natural<W: AsRef<[Real]>>(knots: &[Real], waypoints: &[W]) -> Result<Self> {
        Self::new(
            knots,
            waypoints,
            EndCondition::Natural,
            EndCondition::Natural,
        )
    }

    /// Clamped spline with `q'(s_0) = dq_start` and `q'(s_end) = dq_end` (each length dof).
    pub fn clamped<W: AsRef<[Real]>>(
        knots: &[Real],
        waypoints: &[W],
        dq_start: &[Real],
        dq_end: &[Real],
    ) -> Result<Self> {
        Self::new(
            knots,
            waypoints,
            EndCondition::FirstDerivative(dq_start.to_vec()),
            EndCondition::FirstDerivative(dq_end.to_vec()),
        )
    }

    /// The knots `s_k`.
    pub fn knots(&self) -> &[Real] {
        &self.knots
    }

    /// The underlying piecewise cubic (scipy layout via [`PiecewisePolynomial::to_scipy`]).
    pub fn polynomial(&self) -> &PiecewisePolynomial {
        &self.pp
    }
}

/// Gaussian elimination with partial pivoting on a 3 x 3 system (non-singular by construction).
fn solve3(mut a: [[Real; 3]; 3], mut b: [Real; 3]) -> [Real; 3] {
    for c in 0..3 {
        let p = (c..3)
            .max_by(|&i, &k| a[i][c].abs().total_cmp(&a[k][c].abs()))
            .unwrap_or(c);
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..3 {
            let w = a[r][c] / a[c][c];
            for k in c..3 {
                a[r][k] -= w * a[c][k];
            }
            b[r] -= w * b[c];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        let mut v = b[r];
        for k in r + 1..3 {
            v -= a[r][k] * x[k];
        }
        x[r] = v / a[r][r];
    }
    x
}

/// Thomas algorithm on `n` right-hand sides stored row-major in `rhs` (overwritten by the
/// solution). The systems built above are diagonally dominant after the first row's
/// elimination, so no pivoting is needed.
fn solve_tridiagonal(
    lower: &[Real],
    diag: &mut [Real],
    upper: &[Real],
    rhs: &mut [Real],
    n: usize,
) {
    let m = diag.len();
    for k in 1..m {
        let w = lower[k] / diag[k - 1];
        diag[k] -= w * upper[k - 1];
        for j in 0..n {
            rhs[k * n + j] -= w * rhs[(k - 1) * n + j];
        }
    }
    for j in 0..n {
        rhs[(m - 1) * n + j] /= diag[m - 1];
    }
    for k in (0..m - 1).rev() {
        for j in 0..n {
            rhs[k * n + j] = (rhs[k * n + j] - upper[k] * rhs[(k + 1) * n + j]) / diag[k];
        }
    }
}

impl Path for CubicSpline {
    fn dof(&self) -> usize {
        self.pp.dof()
    }
    fn domain(&self) -> (Real, Real) {
        self.pp.domain()
    }
    fn eval(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.pp.eval(s, q, dq, ddq)
    }
    fn eval_left(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.pp.eval_left(s, q, dq, ddq)
    }
    fn breakpoints(&self) -> Vec<Real> {
        self.pp.breakpoints()
    }
    fn eval_grid(&self, grid: &[Real], out: &mut PathSamples) {
        self.pp.eval_grid(grid, out)
    }
}
