//! # tandem-coop
//!
//! Several arms carrying one object along a given object path, time-optimally (Moon & Ahmad).

// Numerical kernels index several arrays with one index; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

/// The floating-point type (= `tandem_model::Real`).
pub use tandem_model::Real;

mod arm;
mod error;
mod forces;
pub mod grid;
pub mod lpp;
pub mod ni;
mod object;
pub mod oracle;
pub mod plan;
pub mod ra;
pub mod roots;
pub mod rows;
pub mod shares;
mod system;

pub use arm::{Arm, ArmIk, Contact, Grasp};
pub use error::{CoopError, Result};
pub use forces::{Component, ForceLimit, ForceModel, WrenchSpace};
pub use object::{Object, ObjectPath, ObjectPoint, RequiredWrench};
pub use oracle::{Bounder, CoopOracle, Engine, OneBound, PointBounds};
pub use plan::{CoopMethod, CoopPlan, PlanSettings, engine_for, plan, plan_with};
pub use rows::{CoopRow, ForceMap, LimitId, PointRows, build_rows};
pub use shares::OldAlgorithm;
pub use system::{ArmPoint, BuildSettings, CoopSystem, CoopSystemBuilder, SystemPoint, Workspace};
