//! The joint-space path contract: [`Path`] and batch results [`PathSamples`].

use crate::Real;

/// A geometric path in joint space: `s -> q(s)` with its first and second derivatives.
///
/// Contract (every implementation in this crate follows it, and planners rely on it):
///
/// * `q(s)` has [`Path::dof`] coordinates (rad for revolute joints, m for prismatic ones);
///   `q'(s) = dq/ds` and `q''(s) = d^2q/ds^2` are per unit of the path parameter.
/// * `s` lives in [`Path::domain`] `[s_start, s_end]` (usually `[0, 1]`). A parameter outside
///   the domain is **clamped** to it: the result is the value and the derivatives of the end
///   segment at the end point (derivatives are not set to zero). A NaN parameter gives NaN
///   outputs (no panic).
/// * At a parameter listed in [`Path::breakpoints`], `q'` or `q''` may jump. [`Path::eval`]
///   returns the limit from the right there (the segment that starts at `s`), except at
///   `s_end`, where it returns the limit from the left; [`Path::eval_left`] returns the limit from
///   the left.
/// * `eval` never allocates and never panics on any `s`; output slices must have length `dof`
///   (shorter slices are a programming error and panic).
pub trait Path: Send + Sync {
    /// Number of joint coordinates.
    fn dof(&self) -> usize;

    /// Parameter domain `[s_start, s_end]`, usually `[0, 1]`.
    fn domain(&self) -> (Real, Real);

    /// Writes `q(s)`, `q'(s)`, `q''(s)` into the three slices of length `dof` (no allocation).
    /// `s` outside the domain is clamped to it.
    fn eval(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]);

    /// Like [`Path::eval`] but with the limits from the left at breakpoints (and at `s_end`).
    /// Default: [`Path::eval`] (paths whose derivatives never jump).
    fn eval_left(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.eval(s, q, dq, ddq)
    }

    /// Parameters inside the domain where `q'` or `q''` is discontinuous (sharp corners, segment
    /// joints of a C1 path), increasing. Planners place gridpoints there. Default: none.
    fn breakpoints(&self) -> Vec<Real> {
        Vec::new()
    }

    /// Evaluates the path on an increasing grid into `out` (resized to `grid.len()` points; no
    /// reallocation when its capacity suffices). Splines override it with a monotone segment
    /// walk; the default calls [`Path::eval`] per point.
    fn eval_grid(&self, grid: &[Real], out: &mut PathSamples) {
        let n = self.dof();
        out.resize(n, grid.len());
        out.s.copy_from_slice(grid);
        for (i, &s) in grid.iter().enumerate() {
            let r = i * n..(i + 1) * n;
            self.eval(
                s,
                &mut out.q[r.clone()],
                &mut out.dq[r.clone()],
                &mut out.ddq[r],
            );
        }
    }
}

/// Values of a path on a grid, row-major: gridpoint `i` occupies `[i * dof, (i + 1) * dof)` of
/// `q`, `dq` and `ddq`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PathSamples {
    /// Number of joint coordinates per gridpoint.
    pub dof: usize,
    /// The grid (length = number of gridpoints).
    pub s: Vec<Real>,
    /// `q(s_i)`, length `s.len() * dof` (rad or m).
    pub q: Vec<Real>,
    /// `q'(s_i)`, length `s.len() * dof`.
    pub dq: Vec<Real>,
    /// `q''(s_i)`, length `s.len() * dof`.
    pub ddq: Vec<Real>,
}

impl PathSamples {
    /// Empty samples for paths of `dof` coordinates.
    pub fn new(dof: usize) -> Self {
        Self {
            dof,
            ..Self::default()
        }
    }

    /// Empty samples with room for `points` gridpoints of `dof` coordinates.
    pub fn with_capacity(dof: usize, points: usize) -> Self {
        Self {
            dof,
            s: Vec::with_capacity(points),
            q: Vec::with_capacity(points * dof),
            dq: Vec::with_capacity(points * dof),
            ddq: Vec::with_capacity(points * dof),
        }
    }

    /// Number of gridpoints.
    pub fn len(&self) -> usize {
        self.s.len()
    }

    /// Whether there are no gridpoints.
    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
    }

    /// Sets the shape to `points` gridpoints of `dof` coordinates (contents unspecified, zero
    /// where new). Reuses the buffers: no reallocation when their capacity suffices.
    pub fn resize(&mut self, dof: usize, points: usize) {
        self.dof = dof;
        self.s.resize(points, 0.0);
        self.q.resize(points * dof, 0.0);
        self.dq.resize(points * dof, 0.0);
        self.ddq.resize(points * dof, 0.0);
    }

    /// `q(s_i)` (length dof). Panics if `i >= len()`.
    pub fn q(&self, i: usize) -> &[Real] {
        &self.q[i * self.dof..(i + 1) * self.dof]
    }

    /// `q'(s_i)` (length dof). Panics if `i >= len()`.
    pub fn dq(&self, i: usize) -> &[Real] {
        &self.dq[i * self.dof..(i + 1) * self.dof]
    }

    /// `q''(s_i)` (length dof). Panics if `i >= len()`.
    pub fn ddq(&self, i: usize) -> &[Real] {
        &self.ddq[i * self.dof..(i + 1) * self.dof]
    }

    /// Mutable `(q, q', q'')` of gridpoint `i` (each length dof). Panics if `i >= len()`.
    pub fn point_mut(&mut self, i: usize) -> (&mut [Real], &mut [Real], &mut [Real]) {
        let r = i * self.dof..(i + 1) * self.dof;
        (
            &mut self.q[r.clone()],
            &mut self.dq[r.clone()],
            &mut self.ddq[r],
        )
    }
}

/// Clamps `s` into `[a, b]`; NaN stays NaN.
#[inline]
pub(crate) fn clamp(s: Real, a: Real, b: Real) -> Real {
    if s < a {
        a
    } else if s > b {
        b
    } else {
        s
    }
}
