//! # tandem-path (docs written at the end)

/// The floating-point type used everywhere in Tandem (re-exported from `tandem-model`).
pub use tandem_model::Real;

mod error;
mod path;
mod piecewise;
mod spline;

pub use error::{PathError, Result};
pub use path::{Path, PathSamples};
pub use piecewise::{CONTINUITY_TOLERANCE, PiecewisePolynomial};
pub use spline::{CubicSpline, EndCondition, uniform_knots};
