//! The crate's error type: malformed input (never infeasibility, which is a status).

use crate::Real;

/// Malformed input to one of the solvers. Infeasible or unbounded problems are *not* errors:
/// they are reported through the solution's status.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum LpError {
    /// A number that must be finite (objective or constraint coefficient) is NaN or infinite, or
    /// a bound is NaN.
    #[error("{field}[{index}][{col}] = {value} is not allowed: {reason}")]
    InvalidValue {
        /// Which input: `"c"`, `"rows.coef"`, `"rows.lo"`, `"rows.hi"`, `"bounds"`, `"a"`,
        /// `"row_lo"`, `"row_hi"`, `"var_lo"`, `"var_hi"`, `"var"`, `"value"`.
        field: &'static str,
        /// Row index (for row data) or variable index (for objective and bounds).
        index: usize,
        /// Column (variable) index for matrix entries and 2-vectors, else 0.
        col: usize,
        /// The offending value.
        value: Real,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// A slice has the wrong length.
    #[error("{field} has length {got}, expected {expected}")]
    Dimension {
        /// Which input.
        field: &'static str,
        /// Its length.
        got: usize,
        /// The length implied by the other inputs.
        expected: usize,
    },
    /// The problem does not fit the capacity a [`crate::DenseLp`] workspace was created with.
    #[error("{what} = {got} exceeds the workspace capacity {capacity}")]
    Capacity {
        /// `"variables"` or `"rows"`.
        what: &'static str,
        /// The problem's size.
        got: usize,
        /// The workspace's capacity.
        capacity: usize,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, LpError>;

/// Rejects NaN and infinities.
pub(crate) fn check_finite(
    field: &'static str,
    index: usize,
    col: usize,
    value: Real,
) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(LpError::InvalidValue {
            field,
            index,
            col,
            value,
            reason: "must be finite",
        })
    }
}

/// Rejects NaN (infinite bounds are allowed).
pub(crate) fn check_not_nan(
    field: &'static str,
    index: usize,
    col: usize,
    value: Real,
) -> Result<()> {
    if value.is_nan() {
        Err(LpError::InvalidValue {
            field,
            index,
            col,
            value,
            reason: "must not be NaN",
        })
    } else {
        Ok(())
    }
}
