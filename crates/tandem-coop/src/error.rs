//! The error type of `tandem-coop`: bad input. An infeasible plan is not an error but an
//! `tandem_topp::Outcome::Infeasible` that says where and which limit.

use crate::Real;
use thiserror::Error;

/// Bad input to the cooperative planner: a malformed system, a grasp that does not fit the
/// object, a path an arm cannot follow.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum CoopError {
    /// A value out of its admissible range (NaN, negative mass, ...).
    #[error("{what} = {}: {reason}", tandem_model::Number(*.value))]
    BadValue {
        /// The field, with its index (`object.mass`, `arm[1].torque_limits[2]`).
        what: String,
        /// The offending value.
        value: Real,
        /// What it must satisfy.
        reason: String,
    },
    /// A vector with the wrong number of entries.
    #[error("{what} has {got} entries, expected {expected}")]
    Dimension {
        /// The field (`arm[0].torque_limits`).
        what: String,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// Grasps that do not define a cooperative system: a missing or repeated arm, grasp
    /// wrenches that cannot balance the object, specified internal forces that do not cancel,
    /// an arm model that does not match its inverse kinematics.
    #[error("inconsistent grasp {grasp}: {reason}")]
    InconsistentGrasp {
        /// Grasp index (or arm name) concerned.
        grasp: String,
        /// What is wrong.
        reason: String,
    },
    /// An arm cannot follow its grasp point along the object path (out of reach, singular,
    /// joint limit): the path crate's error with the arm's name.
    #[error("arm '{arm}' cannot follow its grasp along the object path: {source}")]
    Ik {
        /// The arm.
        arm: String,
        /// What inverse kinematics reported (it names the path parameter s).
        source: tandem_path::PathError,
    },
    /// A model failed to load or to evaluate.
    #[error("arm '{arm}': {source}")]
    Model {
        /// The arm.
        arm: String,
        /// The model crate's error.
        source: tandem_model::ModelError,
    },
    /// A path could not be built.
    #[error("{what}: {source}")]
    Path {
        /// What was being built (`object.path`).
        what: String,
        /// The path crate's error.
        source: tandem_path::PathError,
    },
    /// A feature this crate does not support yet, with what to do instead.
    #[error("{0}")]
    Unsupported(String),
    /// The LP solver rejected a problem (an internal error: the data were checked before).
    #[error("LP solver: {0}")]
    Lp(#[from] tandem_lp::LpError),
    /// The planner crate rejected an input.
    #[error("planner: {0}")]
    Topp(#[from] tandem_topp::ToppError),
}

/// Shorthand result type of this crate.
pub type Result<T> = std::result::Result<T, CoopError>;

/// Checks that every entry of `values` is finite.
pub(crate) fn check_finite(what: &str, values: &[Real]) -> Result<()> {
    if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(CoopError::BadValue {
            what: if values.len() == 1 {
                what.to_string()
            } else {
                format!("{what}[{i}]")
            },
            value: *v,
            reason: "expected a finite number".into(),
        });
    }
    Ok(())
}
