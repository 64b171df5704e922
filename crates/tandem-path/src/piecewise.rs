//! Piecewise polynomials in scipy's `PPoly` layout, the storage behind every spline here.

use crate::Real;
use crate::error::{PathError, Result, check_finite, check_increasing, check_length};
use crate::path::{Path, PathSamples, clamp};

/// Relative tolerance (on `max(1, |value|)`) below which one-sided derivatives at an interior
/// breakpoint count as equal, so that the breakpoint is not reported by [`Path::breakpoints`].
pub const CONTINUITY_TOLERANCE: Real = 1e-9;

/// A piecewise polynomial path of any degree: on segment `i`, `[x_i, x_(i+1)]`, joint `j` is
/// `sum_k c[k][i][j] (s - x_i)^(degree - k)` (scipy's `PPoly` layout, as in the benchmark
/// problem files' `path.coefficients`).
///
/// Evaluation finds the segment by binary search ([`Path::eval`]) or by a monotone walk
/// ([`Path::eval_grid`]) and runs Horner's scheme for the value and both derivatives at once.
/// The domain is `[x_0, x_m]`; parameters outside are clamped.
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewisePolynomial {
    breakpoints: Vec<Real>,
    degree: usize,
    dof: usize,
    /// Layout `[(segment * (degree + 1) + k) * dof + joint]`, `k = 0` the highest power.
    coef: Vec<Real>,
    /// Interior breakpoints where q' or q'' jumps.
    corners: Vec<Real>,
}

impl PiecewisePolynomial {
    /// Builds from scipy-layout coefficients: `coefficients[k][i][j]` is the coefficient of
    /// `(s - breakpoints[i])^(degree - k)` on segment `i` for joint `j`, with
    /// `degree = coefficients.len() - 1`. `breakpoints` (length m + 1 >= 2) must increase
    /// strictly; every `coefficients[k]` has m rows of the same length `dof >= 1`.
    pub fn from_scipy<R: AsRef<[Real]>>(
        breakpoints: &[Real],
        coefficients: &[Vec<R>],
    ) -> Result<Self> {
        if breakpoints.len() < 2 {
            return Err(PathError::TooFewPoints {
                what: "breakpoints",
                got: breakpoints.len(),
                min: 2,
            });
        }
        check_increasing("breakpoints", breakpoints)?;
        if coefficients.is_empty() {
            return Err(PathError::TooFewPoints {
                what: "coefficients",
                got: 0,
                min: 1,
            });
        }
        let m = breakpoints.len() - 1;
        let degree = coefficients.len() - 1;
        let dof = coefficients[0].first().map_or(0, |r| r.as_ref().len());
        if dof == 0 {
            return Err(PathError::TooFewPoints {
                what: "coefficients[0][0] (joints)",
                got: 0,
                min: 1,
            });
        }
        let mut coef = vec![0.0; m * (degree + 1) * dof];
        for (k, rows) in coefficients.iter().enumerate() {
            check_length("coefficients", k, m, rows.len())?;
            for (i, row) in rows.iter().enumerate() {
                let row = row.as_ref();
                check_length("coefficients[k] rows", i, dof, row.len())?;
                check_finite("coefficients[k] rows", i, row)?;
                let at = (i * (degree + 1) + k) * dof;
                coef[at..at + dof].copy_from_slice(row);
            }
        }
        Ok(Self::from_raw(breakpoints.to_vec(), degree, dof, coef))
    }

    /// Builds from already validated parts (layout as the field `coef`).
    pub(crate) fn from_raw(
        breakpoints: Vec<Real>,
        degree: usize,
        dof: usize,
        coef: Vec<Real>,
    ) -> Self {
        let mut pp = Self {
            breakpoints,
            degree,
            dof,
            coef,
            corners: Vec::new(),
        };
        pp.corners = pp.find_corners();
        pp
    }

    fn find_corners(&self) -> Vec<Real> {
        let n = self.dof;
        let mut out = Vec::new();
        let (mut ql, mut dl, mut al) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut qr, mut dr, mut ar) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let m = self.segments();
        for i in 1..m {
            let x = self.breakpoints[i];
            self.eval_segment(i - 1, x, &mut ql, &mut dl, &mut al);
            self.eval_segment(i, x, &mut qr, &mut dr, &mut ar);
            let jumps = |a: &[Real], b: &[Real]| {
                a.iter().zip(b).any(|(u, v)| {
                    (u - v).abs() > CONTINUITY_TOLERANCE * u.abs().max(v.abs()).max(1.0)
                })
            };
            if jumps(&dl, &dr) || jumps(&al, &ar) {
                out.push(x);
            }
        }
        out
    }

    /// The breakpoints `x_0 < ... < x_m` (length m + 1).
    pub fn breakpoint_values(&self) -> &[Real] {
        &self.breakpoints
    }

    /// Polynomial degree.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Number of segments m.
    pub fn segments(&self) -> usize {
        self.breakpoints.len() - 1
    }

    /// Coefficient of `(s - x_i)^(degree - k)` on segment `i` for joint `j` (scipy layout).
    /// Panics if an index is out of range.
    pub fn coefficient(&self, k: usize, i: usize, j: usize) -> Real {
        assert!(k <= self.degree && i < self.segments() && j < self.dof);
        self.coef[(i * (self.degree + 1) + k) * self.dof + j]
    }

    /// All coefficients in scipy layout `c[k][i][j]`.
    pub fn to_scipy(&self) -> Vec<Vec<Vec<Real>>> {
        (0..=self.degree)
            .map(|k| {
                (0..self.segments())
                    .map(|i| (0..self.dof).map(|j| self.coefficient(k, i, j)).collect())
                    .collect()
            })
            .collect()
    }

    /// Segment containing `s` from the right: `x_i <= s < x_(i+1)`, the last one at `x_m`.
    #[inline]
    pub(crate) fn segment_right(&self, s: Real) -> usize {
        let i = self.breakpoints.partition_point(|&x| x <= s);
        i.saturating_sub(1).min(self.segments() - 1)
    }

    /// Segment containing `s` from the left: `x_i < s <= x_(i+1)`, the first one at `x_0`.
    #[inline]
    pub(crate) fn segment_left(&self, s: Real) -> usize {
        let i = self.breakpoints.partition_point(|&x| x < s);
        i.saturating_sub(1).min(self.segments() - 1)
    }

    /// Evaluates segment `i`'s polynomials at `s` (no clamping).
    #[inline]
    pub(crate) fn eval_segment(
        &self,
        i: usize,
        s: Real,
        q: &mut [Real],
        dq: &mut [Real],
        ddq: &mut [Real],
    ) {
        let n = self.dof;
        let d = self.degree;
        let t = s - self.breakpoints[i];
        let c = &self.coef[i * (d + 1) * n..(i + 1) * (d + 1) * n];
        let (q, dq, ddq) = (&mut q[..n], &mut dq[..n], &mut ddq[..n]);
        if d == 3 {
            let (c0, rest) = c.split_at(n);
            let (c1, rest) = rest.split_at(n);
            let (c2, c3) = rest.split_at(n);
            let outs = q.iter_mut().zip(dq.iter_mut()).zip(ddq.iter_mut());
            let coefs = c0.iter().zip(c1).zip(c2.iter().zip(c3));
            for (((qj, dqj), ddqj), ((&a, &b), (&cc, &e))) in outs.zip(coefs) {
                *qj = ((a * t + b) * t + cc) * t + e;
                *dqj = (3.0 * a * t + 2.0 * b) * t + cc;
                *ddqj = 6.0 * a * t + 2.0 * b;
            }
            return;
        }
        q.copy_from_slice(&c[..n]);
        dq.fill(0.0);
        ddq.fill(0.0);
        for k in 1..=d {
            let ck = &c[k * n..(k + 1) * n];
            for j in 0..n {
                ddq[j] = ddq[j] * t + dq[j];
                dq[j] = dq[j] * t + q[j];
                q[j] = q[j] * t + ck[j];
            }
        }
        for v in ddq.iter_mut() {
            *v *= 2.0;
        }
    }
}

impl Path for PiecewisePolynomial {
    fn dof(&self) -> usize {
        self.dof
    }

    fn domain(&self) -> (Real, Real) {
        (self.breakpoints[0], self.breakpoints[self.segments()])
    }

    fn eval(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        let (a, b) = self.domain();
        let s = clamp(s, a, b);
        self.eval_segment(self.segment_right(s), s, q, dq, ddq);
    }

    fn eval_left(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        let (a, b) = self.domain();
        let s = clamp(s, a, b);
        self.eval_segment(self.segment_left(s), s, q, dq, ddq);
    }

    fn breakpoints(&self) -> Vec<Real> {
        self.corners.clone()
    }

    fn eval_grid(&self, grid: &[Real], out: &mut PathSamples) {
        let n = self.dof;
        out.resize(n, grid.len());
        out.s.copy_from_slice(grid);
        let (a, b) = self.domain();
        let last = self.segments() - 1;
        let mut seg = 0;
        let rows = out
            .q
            .chunks_exact_mut(n)
            .zip(out.dq.chunks_exact_mut(n))
            .zip(out.ddq.chunks_exact_mut(n));
        for (((q, dq), ddq), &s) in rows.zip(grid) {
            let s = clamp(s, a, b);
            if s < self.breakpoints[seg] {
                seg = self.segment_right(s);
            }
            while seg < last && s >= self.breakpoints[seg + 1] {
                seg += 1;
            }
            self.eval_segment(seg, s, q, dq, ddq);
        }
    }
}
