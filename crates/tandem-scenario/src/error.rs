//! The error type of `tandem-scenario`: bad input in a scenario file, a system or problem
//! that the crates below refuse to build from it, or (internal) a plan that cannot be checked.

use tandem_coop::CoopError;
use tandem_table::TableError;
use thiserror::Error;

/// What goes wrong. Bad input: the message names the file, the line and column where the
/// field is written (when known), the field path and the value (`scenario.toml:7:16:
/// limits.acceleration has 3 entries, the robot has 7 joints`). serde's "unknown field"
/// messages carry the nearest valid name ([`crate::suggest::improve_serde_message`]).
#[derive(Clone, Debug, PartialEq, Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file cannot be read, does not parse, or a value in it is not admissible.
    #[error("{0}")]
    Input(String),
    /// tandem-coop refused to build the cooperating arms' system (an unreachable grasp, grasps
    /// that cannot balance the object, a model that does not load, ...).
    #[error("{message}")]
    Coop {
        /// The whole message, with the file and (where the error names a field) its position.
        message: String,
        /// tandem-coop's error.
        source: CoopError,
    },
    /// tandem-table refused to build the robot-and-table study (a table that is not two
    /// prismatic axes along x and y, settings out of range, ...).
    #[error("{message}")]
    Table {
        /// The whole message, with the file and (where the error names a field) its position.
        message: String,
        /// tandem-table's error.
        source: TableError,
    },
    /// A plan that cannot be timed, checked or certified: a fault of Tandem, not of the file.
    #[error("{0}")]
    Internal(String),
}

impl ScenarioError {
    /// Bad input with `message` (serde's unknown-field messages get the nearest valid name).
    pub fn input(message: impl Into<String>) -> Self {
        ScenarioError::Input(crate::suggest::improve_serde_message(&message.into()))
    }
}

/// Shorthand result type of this crate.
pub type Result<T> = std::result::Result<T, ScenarioError>;
