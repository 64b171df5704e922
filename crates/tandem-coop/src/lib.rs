//! # tandem-coop
//!
//! Several arms carrying one object along a given object path, time-optimally (Moon & Ahmad).

// Numerical kernels index several arrays with one index; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

/// The floating-point type (= `tandem_model::Real`).
pub use tandem_model::Real;

mod arm;
mod error;
pub mod figures;
mod forces;
pub mod grid;
pub mod json;
pub mod lpp;
pub mod ni;
mod object;
pub mod oracle;
pub mod plan;
pub mod ra;
pub mod report;
pub mod roots;
pub mod rows;
pub mod scenario;
pub mod shares;
mod system;

pub use arm::{Arm, ArmIk, Contact, Grasp};
pub use error::{CoopError, Result};
pub use figures::{FigureData, figure_data};
pub use forces::{Component, ForceLimit, ForceModel, WrenchSpace};
pub use json::{Timing, solve_json};
pub use object::{Object, ObjectPath, ObjectPoint, RequiredWrench};
pub use oracle::{Bounder, CoopOracle, Engine, OneBound, PointBounds};
pub use plan::{CoopMethod, CoopPlan, PlanSettings, engine_for, plan, plan_with};
pub use report::{
    CheckReport, CoopReport, GridpointState, ReportSettings, choose_forces, max_velocity_curve,
    report,
};
pub use rows::{CoopRow, ForceMap, LimitId, PointRows, build_rows};
pub use scenario::{CoopScenario, LoadedScenario, load_scenario, parse_scenario};
pub use shares::OldAlgorithm;
pub use system::{ArmPoint, BuildSettings, CoopSystem, CoopSystemBuilder, SystemPoint, Workspace};
