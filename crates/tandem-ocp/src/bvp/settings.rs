//! Settings, outcome and error types.

use super::mesh::hermite;

/// Settings of [`solve_bvp`](super::solve_bvp).
#[derive(Debug, Clone, PartialEq)]
pub struct BvpSettings {
    /// Tolerance on the RMS relative residual `|y' - f| / (1 + |f|)` of each interval
    /// (dimensionless; default `1e-3`, as scipy's `solve_bvp`).
    pub tol: f64,
    /// Tolerance on the absolute boundary residuals; `None` (default) means `tol`.
    pub bc_tol: Option<f64>,
    /// Largest number of mesh nodes (default 1000).
    pub max_nodes: usize,
    /// Newton iterations per mesh, counting those with a reused Jacobian (default 8).
    pub max_newton_iterations: usize,
    /// Jacobian evaluations and factorizations per mesh (default 4).
    pub max_jacobian_evaluations: usize,
    /// Whether to refine the mesh (default `true`); `false` solves the collocation equations on
    /// the given mesh only (for convergence studies).
    pub refine: bool,
}

impl Default for BvpSettings {
    fn default() -> Self {
        Self {
            tol: 1e-3,
            bc_tol: None,
            max_nodes: 1000,
            max_newton_iterations: 8,
            max_jacobian_evaluations: 4,
            refine: true,
        }
    }
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BvpStatus {
    /// Every interval's RMS residual is at most `tol` and the boundary residuals at most
    /// `bc_tol`.
    Converged,
    /// No node was to be added but the boundary residuals stayed above `bc_tol` for the allowed
    /// number of mesh iterations (or, with `refine = false`, residuals above `tol`).
    NotConverged {
        /// Largest RMS relative residual over the intervals.
        max_residual: f64,
        /// Largest absolute boundary residual.
        max_bc_residual: f64,
    },
    /// The collocation Jacobian was singular (its LU failed or gave a non-finite step).
    SingularJacobian,
    /// Refinement would need more than `max_nodes` nodes.
    NodeLimit {
        /// Nodes of the last mesh solved.
        nodes: usize,
        /// Largest RMS relative residual on it.
        max_residual: f64,
    },
}

/// The result of [`solve_bvp`](super::solve_bvp): the status and the last iterate.
#[derive(Debug, Clone)]
pub struct BvpSolution {
    /// How the solve ended.
    pub status: BvpStatus,
    /// ODE dimension `n`.
    pub n: usize,
    /// Mesh nodes (length `m`), strictly increasing.
    pub x: Vec<f64>,
    /// `y` at the nodes, node-major (length `m n`: `y[i n + j]` is component `j` at node `i`).
    pub y: Vec<f64>,
    /// `y'` at the nodes (the right-hand side, singular term included), node-major like `y`.
    pub yp: Vec<f64>,
    /// Unknown parameters (length `k`).
    pub p: Vec<f64>,
    /// RMS relative residual of each interval (length `m - 1`).
    pub rms_residuals: Vec<f64>,
    /// Largest absolute boundary residual.
    pub max_bc_residual: f64,
    /// Mesh iterations (Newton solves followed by a residual estimate).
    pub iterations: usize,
}

impl BvpSolution {
    /// Whether the status is [`BvpStatus::Converged`].
    pub fn converged(&self) -> bool {
        self.status == BvpStatus::Converged
    }

    /// Largest RMS relative residual over the intervals.
    pub fn max_residual(&self) -> f64 {
        self.rms_residuals.iter().copied().fold(0.0, f64::max)
    }

    /// Number of mesh nodes `m`.
    pub fn nodes(&self) -> usize {
        self.x.len()
    }

    /// Writes the cubic Hermite interpolant of the solution at `t` (length `n`) into `out`
    /// (beyond the mesh, the end cubics are extended).
    pub fn sol(&self, t: f64, out: &mut [f64]) {
        hermite(&self.x, &self.y, &self.yp, self.n, t, out, None);
    }

    /// Writes the interpolant at `t` into `y_out` and its derivative into `yp_out` (each of
    /// length `n`).
    pub fn sol_with_derivative(&self, t: f64, y_out: &mut [f64], yp_out: &mut [f64]) {
        hermite(&self.x, &self.y, &self.yp, self.n, t, y_out, Some(yp_out));
    }

    /// The interpolant at `t` as a new vector of length `n`.
    pub fn sol_vec(&self, t: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.n];
        self.sol(t, &mut out);
        out
    }
}

/// Bad input to the solver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BvpError {
    /// The mesh has fewer than two nodes.
    #[error("the mesh needs at least 2 nodes, got {0}")]
    MeshTooShort(usize),
    /// The mesh is not strictly increasing.
    #[error("the mesh must be strictly increasing, but x[{index}] = {next} follows {prev}")]
    MeshNotIncreasing {
        /// Index of the offending node.
        index: usize,
        /// Value before it.
        prev: f64,
        /// Its value.
        next: f64,
    },
    /// An input slice has the wrong length.
    #[error("{what} must have length {expected}, got {got}")]
    WrongLength {
        /// Which input.
        what: &'static str,
        /// Length required.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// An input, or `f` or `bc` at the initial guess, is NaN or infinite.
    #[error("{0} contains a NaN or infinite value")]
    NonFinite(&'static str),
    /// A setting is out of range.
    #[error("invalid setting: {0}")]
    BadSettings(&'static str),
    /// The sparse Jacobian's structure could not be allocated.
    #[error("out of memory building the sparse Jacobian")]
    OutOfMemory,
    /// The problem has `n = 0`.
    #[error("the ODE must have at least one component")]
    EmptySystem,
}
