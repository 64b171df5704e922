//! The error type of `tandem-topp`: bad input. (An infeasible problem is not an error but an
//! [`crate::Outcome`].)

use crate::Real;
use thiserror::Error;

/// Bad input to a planner: wrong sizes, non-finite numbers, inconsistent limits, a path the
/// model cannot evaluate.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ToppError {
    /// A vector has the wrong length.
    #[error("{what} has {got} entries, expected {expected}")]
    Dimension {
        /// What (e.g. `joint_velocity.upper`).
        what: String,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A value is out of its allowed range (NaN, negative limit, lower > upper, ...).
    #[error("{what} = {}: {reason}", tandem_model::Number(*.value))]
    BadValue {
        /// What (field and index, e.g. `joint_torque.upper[3] (panda_joint4)`).
        what: String,
        /// The value.
        value: Real,
        /// What is wrong.
        reason: String,
    },
    /// The grid is unusable.
    #[error("bad grid: {0}")]
    Grid(String),
    /// A planner cannot handle this problem (with what to use instead).
    #[error("{0}")]
    Unsupported(String),
    /// The model failed to evaluate (wrong joint count, NaN path values, ...).
    #[error("dynamics: {0}")]
    Model(#[from] tandem_model::ModelError),
    /// The path failed to evaluate.
    #[error("path: {0}")]
    Path(String),
    /// A problem file is malformed.
    #[error("{location}: {message}")]
    File {
        /// The file (and field) concerned.
        location: String,
        /// What is wrong.
        message: String,
    },
}

/// Shorthand result type.
pub type Result<T> = std::result::Result<T, ToppError>;
