//! A collocation solver for two-point boundary value problems with unknown parameters,
//! `y' = f(t, y, p)`, `bc(y(a), y(b), p) = 0`, optionally with a singular term `S y / (t - a)`.
//!
//! The method is that of MATLAB's `bvp4c` and scipy's `solve_bvp` (Kierzenka and Shampine, "A
//! BVP solver based on residual control and the MATLAB PSE"): the solution is a C1 cubic
//! Hermite interpolant of the node values that satisfies the ODE at the nodes and interval
//! midpoints (3-stage Lobatto IIIA collocation, 4th order); the collocation equations are solved
//! by damped Newton on their sparse Jacobian (faer's sparse LU); the RMS residual of the
//! interpolant is estimated on each interval and intervals above tolerance get one or two new
//! nodes, up to a node limit (nodes are never removed). Tandem writes its own because no maintained Rust crate solves
//! collocation BVPs with unknown parameters; the optimal-control code supplies exact Jacobians
//! through [`BvpProblem`], otherwise they are taken by finite differences.
//!
//! ```
//! use tandem_ocp::bvp::{solve_bvp, BvpProblem, BvpSettings};
//!
//! /// y'' = -y, y(0) = 0, y(pi/2) = 1: y = sin t.
//! struct Harmonic;
//! impl BvpProblem for Harmonic {
//!     fn n(&self) -> usize { 2 }
//!     fn f(&self, _t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
//!         out[0] = y[1];
//!         out[1] = -y[0];
//!     }
//!     fn bc(&self, ya: &[f64], yb: &[f64], _p: &[f64], out: &mut [f64]) {
//!         out[0] = ya[0];
//!         out[1] = yb[0] - 1.0;
//!     }
//! }
//! let x: Vec<f64> = (0..5).map(|i| i as f64 * std::f64::consts::FRAC_PI_4 / 2.0).collect();
//! let sol = solve_bvp(&Harmonic, &x, &vec![0.0; 10], &[], &BvpSettings::default()).unwrap();
//! assert!(sol.converged());
//! assert!((sol.sol_vec(0.5)[0] - 0.5f64.sin()).abs() < 1e-4);
//! ```

mod collocation;
mod jacobian;
mod mesh;
mod newton;
mod problem;
mod settings;
mod solver;

pub use problem::{BvpProblem, FiniteDifference};
pub use settings::{BvpError, BvpSettings, BvpSolution, BvpStatus};
pub use solver::{collocation_jacobian, solve_bvp};
