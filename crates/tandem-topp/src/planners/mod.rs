//! The planners: one problem type, three routes to the same answer.

pub mod dp;
pub mod ni;
pub mod ra;

pub use ra::{RaResult, RaSettings, solve_ra, solve_ra_rows};
