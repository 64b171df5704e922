//! The error type of `tandem-table`: bad input. An unreachable or infeasible split is not an
//! error but a [`crate::SplitStatus`] in the results.

use crate::Real;
use thiserror::Error;

/// Bad input: devices that do not fit the robot-and-table system, settings out of range, or an
/// error of the crates below (a malformed model file, bad geometry).
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum TableError {
    /// A value is out of its allowed range.
    #[error("{what} = {}: {reason}", tandem_model::Number(*.value))]
    BadValue {
        /// The field (and index), e.g. `split.a[3]`.
        what: String,
        /// The value.
        value: Real,
        /// What it must satisfy.
        reason: String,
    },
    /// A device does not fit its role (a table that is not two prismatic axes along x and y,
    /// a robot whose kinematics the crate cannot invert).
    #[error("{device}: {reason}")]
    Device {
        /// Which device (`robot`, `table`) and file.
        device: String,
        /// What is wrong.
        reason: String,
    },
    /// An error of the model crate (a malformed model file).
    #[error(transparent)]
    Model(#[from] tandem_model::ModelError),
    /// An error of the path crate (bad geometry).
    #[error(transparent)]
    Path(#[from] tandem_path::PathError),
    /// An error of the planners (bad settings or sizes).
    #[error(transparent)]
    Topp(#[from] tandem_topp::ToppError),
}

/// Shorthand result type of this crate.
pub type Result<T> = std::result::Result<T, TableError>;

/// `Err(BadValue)` unless `v` is finite and in `[lo, hi]`.
pub(crate) fn in_range(what: &str, v: Real, lo: Real, hi: Real) -> Result<Real> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(TableError::BadValue {
            what: what.to_string(),
            value: v,
            reason: format!("must be in [{lo}, {hi}]"),
        })
    }
}
