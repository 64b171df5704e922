//! Errors of the command-line program and their exit codes.

use std::fmt;

/// Exit codes: 0 solved, 1 bad input, 2 infeasible (reported by the planning commands),
/// 3 internal failure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExitKind {
    /// The input files or arguments are wrong (exit code 1).
    Input,
    /// A bug or an unexpected failure (exit code 3).
    Internal,
}

impl ExitKind {
    /// The process exit code.
    pub fn code(self) -> i32 {
        match self {
            ExitKind::Input => 1,
            ExitKind::Internal => 3,
        }
    }
}

/// An error to report to the user, with its exit kind.
#[derive(Debug)]
pub struct CliError {
    /// Which exit code it maps to.
    pub kind: ExitKind,
    /// The message, naming the file, field and value.
    pub message: String,
}

impl CliError {
    /// Bad input (exit code 1).
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            kind: ExitKind::Input,
            message: message.into(),
        }
    }

    /// Internal failure (exit code 3).
    pub fn internal(message: impl Into<String>) -> Self {
        Self {
            kind: ExitKind::Internal,
            message: message.into(),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CliError {}
