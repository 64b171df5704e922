//! Errors of the command-line program and their exit codes, and printing to stdout.
//!
//! Printing: this module's `print!` and `println!` replace the standard ones in every module
//! of the program (`#[macro_use] mod exit;` comes first in `lib.rs`). They write through
//! [`write_stdout`], which treats a closed stdout (`tandem solve ... | head -1`) as the reader
//! having had enough: the rest of the output is dropped quietly and the command ends with its
//! usual exit code, where the standard macros would panic.

use std::fmt;
use std::io::Write as _;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once stdout is closed (or fails): later output is dropped.
static STDOUT_GONE: AtomicBool = AtomicBool::new(false);

/// Writes to stdout; a closed pipe (broken pipe) is not an error, and any other write error
/// is reported once on stderr. Used by `print!` and `println!`.
pub fn write_stdout(args: fmt::Arguments) {
    if STDOUT_GONE.load(Ordering::Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args) {
        STDOUT_GONE.store(true, Ordering::Relaxed);
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            eprintln!("tandem: cannot write to stdout: {e}");
        }
    }
}

/// `print!` through [`write_stdout`].
macro_rules! print {
    ($($arg:tt)*) => {
        $crate::exit::write_stdout(format_args!($($arg)*))
    };
}

/// `println!` through [`write_stdout`].
macro_rules! println {
    () => {
        $crate::exit::write_stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::exit::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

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
    /// Bad input (exit code 1). serde's "unknown field `x`, expected one of ..." anywhere in
    /// the message (from any crate's file reader) gets the nearest valid name
    /// ([`tandem_scenario::suggest::improve_serde_message`]).
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            kind: ExitKind::Input,
            message: tandem_scenario::suggest::improve_serde_message(&message.into()),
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

/// A scenario that does not read or build is bad input.
impl From<tandem_scenario::ScenarioError> for CliError {
    fn from(e: tandem_scenario::ScenarioError) -> Self {
        match e {
            tandem_scenario::ScenarioError::Internal(m) => CliError::internal(m),
            e => CliError::input(e.to_string()),
        }
    }
}
