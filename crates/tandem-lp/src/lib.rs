//! # tandem-lp
//!
//! Tiny dense linear programs, solved thousands of times per plan.
//!
//! (Crate documentation is completed below.)

/// The floating-point type of this crate. It equals `tandem_model::Real` (`f64`); it is
/// defined here so that `tandem-lp` depends on no other Tandem crate.
pub type Real = f64;

mod active;
mod dense;
mod error;
mod lp1;
mod lp2;

pub use active::{Active, Side};
pub use dense::{
    Basis, ConstraintState, DenseLp, DenseProblem, DenseSettings, DenseSolution, DenseStatus,
};
pub use error::{LpError, Result};
pub use lp1::{Lp1Solution, Row1, solve_lp1};
pub use lp2::{
    Lp2Settings, Lp2Solution, Lp2Status, Row2, solve_lp2, solve_lp2_fixed, solve_lp2_warm,
};
