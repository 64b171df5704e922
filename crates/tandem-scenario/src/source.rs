//! A scenario file as read: its path, for files named relative to it, and its text, for the
//! line and column of a field in messages found after reading (tandem-model's
//! [`tandem_model::chain::line_col`] and [`tandem_model::chain::field_location`]).

use crate::error::{Result, ScenarioError};
use std::fmt::Display;
use std::path::{Path, PathBuf};
use tandem_coop::CoopError;
use tandem_table::TableError;
use toml::Spanned;

/// A scenario file: where it is and what it says.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SourceFile {
    /// The file (as given: messages show it so).
    pub file: PathBuf,
    /// Its text.
    pub text: String,
}

impl SourceFile {
    /// Reads `file`. Error: it cannot be read (named, with the system's reason).
    pub fn read(file: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(file).map_err(|e| {
            ScenarioError::input(format!("{}: cannot read the scenario: {e}", file.display()))
        })?;
        Ok(Self::new(file, text))
    }

    /// The file read again, for the position of a field in an error found after building
    /// (rare: settings out of range); without positions when it no longer reads.
    pub(crate) fn reread(file: &Path) -> Self {
        Self::read(file).unwrap_or_else(|_| Self::new(file, ""))
    }

    /// A file's text, already read (`file` names it in messages and anchors relative paths).
    pub fn new(file: &Path, text: impl Into<String>) -> Self {
        Self {
            file: file.to_path_buf(),
            text: text.into(),
        }
    }

    /// The scenario's name: `given` (the file's `name`), else the file name without extension.
    pub fn name(&self, given: Option<&str>) -> String {
        given.map(str::to_string).unwrap_or_else(|| {
            self.file
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scenario".into())
        })
    }

    /// A path written in the scenario, resolved relative to the scenario file.
    pub fn resolve(&self, p: &str) -> PathBuf {
        let p = Path::new(p);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.file.parent().unwrap_or(Path::new(".")).join(p)
        }
    }

    /// Parses the text into `T` with tandem-model's TOML reader (file:line:column, field path
    /// and value in every message).
    pub fn parse<T: serde::de::DeserializeOwned>(&self) -> Result<T> {
        tandem_model::chain::from_toml(&self.text, &self.file.display().to_string())
            .map_err(|e| ScenarioError::input(e.to_string()))
    }

    /// `file:line:column` of byte offset `at`.
    pub fn location(&self, at: usize) -> String {
        let (line, col) = tandem_model::chain::line_col(&self.text, at);
        format!("{}:{line}:{col}", self.file.display())
    }

    /// `file:line:column` of the field at `path` (`object.com[0]`, `split.varying.knots`; text
    /// after the path is ignored), or of its nearest enclosing field written in the file, else
    /// `file`.
    pub fn field_location(&self, path: &str) -> String {
        let path = path.split([' ', '(']).next().unwrap_or_default();
        match tandem_model::chain::field_location(&self.text, path) {
            Some((line, col)) => format!("{}:{line}:{col}", self.file.display()),
            None => self.file.display().to_string(),
        }
    }

    /// An input error at the value `span` of the file.
    pub fn error_at<T>(&self, value: &Spanned<T>, message: impl Display) -> ScenarioError {
        ScenarioError::input(format!("{}: {message}", self.location(value.span().start)))
    }

    /// An input error at the field `path` ([`SourceFile::field_location`]).
    pub fn error_at_field(&self, path: &str, message: impl Display) -> ScenarioError {
        ScenarioError::input(format!("{}: {message}", self.field_location(path)))
    }

    /// An input error about the file as a whole (or a field without a position).
    pub fn error(&self, message: impl Display) -> ScenarioError {
        ScenarioError::input(format!("{}: {message}", self.file.display()))
    }

    /// `message` with this file's location in front: the field's when the error names one
    /// (`what`), else the file's; unchanged when it already starts with the file.
    fn located(&self, what: &str, message: String) -> String {
        let shown = self.file.display().to_string();
        let message = if message.starts_with(&shown) {
            message
        } else {
            format!("{}: {message}", self.field_location(what))
        };
        crate::suggest::improve_serde_message(&message)
    }

    /// tandem-coop's error, at the field it names (a value out of range), else at the file.
    pub fn coop_error(&self, e: CoopError) -> ScenarioError {
        let what = match &e {
            CoopError::BadValue { what, .. } => what.clone(),
            _ => String::new(),
        };
        self.coop_error_at(&what, e)
    }

    /// tandem-coop's error about the field at `path` (`arm[1].torque_limits`).
    pub fn coop_error_at(&self, path: &str, e: CoopError) -> ScenarioError {
        ScenarioError::Coop {
            message: self.located(path, e.to_string()),
            source: e,
        }
    }

    /// tandem-table's error, at the field it names (a value out of range), else at the file.
    pub fn table_error(&self, e: TableError) -> ScenarioError {
        let what = match &e {
            TableError::BadValue { what, .. } => what.clone(),
            _ => String::new(),
        };
        self.table_error_at(&what, e)
    }

    /// tandem-table's error about the field at `path` (`table.model`).
    pub fn table_error_at(&self, path: &str, e: TableError) -> ScenarioError {
        ScenarioError::Table {
            message: self.located(path, e.to_string()),
            source: e,
        }
    }
}
