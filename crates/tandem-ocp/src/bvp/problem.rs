//! The problem a user hands to the solver.

/// A two-point boundary value problem `y' = f(t, y, p) + S y / (t - a)`, `bc(y(a), y(b), p) = 0`.
///
/// `y` has length [`n`](BvpProblem::n), the unknown parameters `p` have length
/// [`k`](BvpProblem::k), and the boundary conditions have length `n + k`. Matrices are dense and
/// row-major. The Jacobian methods are optional: return `false` (the default) and the solver
/// uses forward differences with step `sqrt(eps) (1 + |v|)` for each variable `v`.
pub trait BvpProblem {
    /// Number of ODE components `n` (at least 1).
    fn n(&self) -> usize;

    /// Number of unknown parameters `k` (default 0).
    fn k(&self) -> usize {
        0
    }

    /// Writes `f(t, y, p)` (length `n`) into `out`; `y` has length `n`, `p` length `k`.
    fn f(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]);

    /// Writes the boundary residuals `bc(ya, yb, p)` (length `n + k`) into `out`.
    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], out: &mut [f64]);

    /// Writes `df/dy` (`n x n`, row-major) and `df/dp` (`n x k`, row-major) of `f` alone (not
    /// of the singular term) and returns `true`; returns `false` to let the solver use finite
    /// differences.
    fn jacobian_f(
        &self,
        _t: f64,
        _y: &[f64],
        _p: &[f64],
        _df_dy: &mut [f64],
        _df_dp: &mut [f64],
    ) -> bool {
        false
    }

    /// Writes `dbc/dya` and `dbc/dyb` (each `(n + k) x n`, row-major) and `dbc/dp`
    /// (`(n + k) x k`, row-major) and returns `true`; returns `false` for finite differences.
    fn jacobian_bc(
        &self,
        _ya: &[f64],
        _yb: &[f64],
        _p: &[f64],
        _dbc_dya: &mut [f64],
        _dbc_dyb: &mut [f64],
        _dbc_dp: &mut [f64],
    ) -> bool {
        false
    }

    /// The matrix `S` (`n x n`, row-major) of a singular term `S y / (t - a)`, or `None`
    /// (default). With `S`, the solution must satisfy `S y(a) = 0` (the solver projects `y(a)`
    /// onto it) and `y'(a) = (I - S)^+ f(a, y(a), p)` (Shampine, "Singular boundary value
    /// problems for ODEs").
    fn singular_term(&self) -> Option<&[f64]> {
        None
    }
}

/// Wraps a problem so that its Jacobians are taken by finite differences even when it supplies
/// exact ones (to check them, or to compare costs).
#[derive(Debug, Clone, Copy)]
pub struct FiniteDifference<P>(pub P);

impl<P: BvpProblem> BvpProblem for FiniteDifference<P> {
    fn n(&self) -> usize {
        self.0.n()
    }
    fn k(&self) -> usize {
        self.0.k()
    }
    fn f(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        self.0.f(t, y, p, out);
    }
    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], out: &mut [f64]) {
        self.0.bc(ya, yb, p, out);
    }
    fn singular_term(&self) -> Option<&[f64]> {
        self.0.singular_term()
    }
}

impl<P: BvpProblem + ?Sized> BvpProblem for &P {
    fn n(&self) -> usize {
        (**self).n()
    }
    fn k(&self) -> usize {
        (**self).k()
    }
    fn f(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        (**self).f(t, y, p, out);
    }
    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], out: &mut [f64]) {
        (**self).bc(ya, yb, p, out);
    }
    fn jacobian_f(
        &self,
        t: f64,
        y: &[f64],
        p: &[f64],
        df_dy: &mut [f64],
        df_dp: &mut [f64],
    ) -> bool {
        (**self).jacobian_f(t, y, p, df_dy, df_dp)
    }
    fn jacobian_bc(
        &self,
        ya: &[f64],
        yb: &[f64],
        p: &[f64],
        dbc_dya: &mut [f64],
        dbc_dyb: &mut [f64],
        dbc_dp: &mut [f64],
    ) -> bool {
        (**self).jacobian_bc(ya, yb, p, dbc_dya, dbc_dyb, dbc_dp)
    }
    fn singular_term(&self) -> Option<&[f64]> {
        (**self).singular_term()
    }
}
