//! Errors of the command-line program and their exit codes.

use std::fmt;

/// Exit codes: 0 solved, 1 bad input, 2 infeasible, 3 internal failure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExitKind {
    /// The input files or arguments are wrong (exit code 1).
    Input,
    /// The problem is well-formed but has no solution (exit code 2).
    Infeasible,
    /// A bug or an unexpected failure (exit code 3).
    Internal,
}

impl ExitKind {
    /// The process exit code.
    pub fn code(self) -> i32 {
        match self {
            ExitKind::Input => 1,
            ExitKind::Infeasible => 2,
            ExitKind::Internal => 3,
        }
    }
}

/// An outcome to report to the user instead of a result, with its exit kind.
#[derive(Debug)]
pub struct CliError {
    /// Which exit code it maps to.
    pub kind: ExitKind,
    /// The message, naming the file, field and value.
    pub message: String,
    /// The JSON object to print with `--json` (default: `{"status": "error", "message": ...}`).
    pub json: Option<serde_json::Value>,
}

impl CliError {
    /// Bad input (exit code 1).
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            kind: ExitKind::Input,
            message: message.into(),
            json: None,
        }
    }

    /// An infeasible problem (exit code 2), with the JSON report to print.
    pub fn infeasible(message: impl Into<String>, json: serde_json::Value) -> Self {
        Self {
            kind: ExitKind::Infeasible,
            message: message.into(),
            json: Some(json),
        }
    }

    /// Internal failure (exit code 3).
    pub fn internal(message: impl Into<String>) -> Self {
        Self {
            kind: ExitKind::Internal,
            message: message.into(),
            json: None,
        }
    }

    /// The JSON object printed with `--json`.
    pub fn to_json(&self) -> serde_json::Value {
        self.json
            .clone()
            .unwrap_or_else(|| serde_json::json!({"status": "error", "message": self.message}))
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CliError {}
