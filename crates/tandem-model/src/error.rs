//! The error type of `tandem-model`.

use crate::Real;
use thiserror::Error;

/// Everything that can go wrong when building a model or evaluating its dynamics.
///
/// Every variant names what it is about (file, link, joint, field or argument) so that the
/// message alone tells a user what to fix.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// A model file could not be read.
    #[error("cannot read model file '{path}': {message}")]
    Io {
        /// Path of the file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A URDF file is not well-formed XML or misses a required element or attribute.
    #[error("malformed URDF '{path}': {message}")]
    UrdfSyntax {
        /// Path of the file (or `<string>`).
        path: String,
        /// What the parser reported, naming the element where it can.
        message: String,
    },
    /// An inline model file (TOML) is malformed.
    #[error("malformed model file {location}: {message}")]
    ModelFileSyntax {
        /// `path:line:column` of the problem.
        location: String,
        /// What is wrong.
        message: String,
    },
    /// A joint kind Tandem cannot represent.
    #[error(
        "joint '{joint}' has unsupported type '{kind}' (supported: revolute, continuous, prismatic, fixed)"
    )]
    UnsupportedJoint {
        /// Joint name.
        joint: String,
        /// Its declared kind.
        kind: String,
    },
    /// A link's inertial parameters are physically impossible.
    #[error("link '{link}' has an invalid inertia: {reason}")]
    BadInertia {
        /// Link name.
        link: String,
        /// Why (negative mass, not positive semi-definite, triangle inequality, NaN).
        reason: String,
    },
    /// A joint's description is invalid (zero axis, bad limits, ...).
    #[error("joint '{joint}': {reason}")]
    BadJoint {
        /// Joint name.
        joint: String,
        /// What is wrong, with the value.
        reason: String,
    },
    /// The kinematic structure is not a tree rooted at one link.
    #[error("invalid kinematic tree: {reason}")]
    BadTree {
        /// What is wrong (names the links or joints involved).
        reason: String,
    },
    /// A vector argument has the wrong length.
    #[error("{what} has length {got}, expected {expected} (the model's number of joints)")]
    DimensionMismatch {
        /// Argument name (`q`, `v`, `a`, ...).
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A vector argument holds NaN or an infinite value.
    #[error("{what}[{index}] (joint '{joint}') is {}, expected a finite number", crate::Number(*.value))]
    NonFinite {
        /// Argument name.
        what: &'static str,
        /// Index into the argument.
        index: usize,
        /// Joint at that index.
        joint: String,
        /// The offending value.
        value: Real,
    },
    /// A frame name or id that the model does not have.
    #[error("unknown frame '{name}'")]
    UnknownFrame {
        /// The name (or id) asked for.
        name: String,
    },
    /// A `Data` built for a different model was passed.
    #[error("Data was built for a model with {data_dof} joints, this model has {model_dof}")]
    DataMismatch {
        /// Joints of the data's model.
        data_dof: usize,
        /// Joints of this model.
        model_dof: usize,
    },
}

/// Shorthand result type of this crate.
pub type Result<T> = std::result::Result<T, ModelError>;
