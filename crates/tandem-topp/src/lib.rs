//! # tandem-topp
//!
//! Time-optimal path parameterization: given a joint path `q(s)` and limits, find the path
//! speed profile `sdot(s)` that traverses the path fastest, and turn it into a trajectory that
//! provably respects every limit.
//!
//! * [`Constraint`]s turn each path point into canonical rows `lo <= a u + b x + c <= hi`
//!   (`x = sdot^2`, `u = sddot`; see [`rows`]): [`constraints::JointVelocity`],
//!   [`constraints::JointAcceleration`], [`constraints::JointTorque`] (RNEA, rotor inertia,
//!   friction, torque-speed laws), [`constraints::CartesianSpeed`],
//!   [`constraints::CanonicalConstraint`].
//! * A [`Problem`] is a path, constraints and boundary speeds; an [`Evaluator`] evaluates them
//!   at any `s` (the admissible-acceleration oracle [`PointRows::u_bounds`] of NI and DP), and
//!   [`GridRows`] on a whole [`Grid`] (what RA reads).
//! * The planners' cores are written once for every system: [`phase`] is what NI integrates
//!   ([`PhaseModel`], [`PhasePoint`]; single-arm rows are [`RowModel`], cooperating arms are
//!   tandem-coop's), [`planners::reach`] the two passes of reachability over any
//!   [`planners::ReachStages`].
//! * Planners ([`planners`]) return an [`Outcome`]: a [`Profile`] or an [`Infeasibility`] that
//!   says where and which limit; [`diagnose`] names its cause (limits that cannot hold at
//!   rest, ends that are not admissible) and the remedy.
//! * [`problem_file`] reads the JSON benchmark problems (`bench/problems/`).
//!
//! Notation and units: `docs/notation.md`.

/// The floating-point type (= `tandem_model::Real`).
pub use tandem_model::Real;

pub mod checker;
mod constraint;
pub mod constraints;
pub mod diagnose;
mod error;
mod evaluator;
mod grid;
pub mod phase;
pub mod planners;
mod problem;
pub mod problem_file;
mod profile;
pub mod rows;
pub mod sample;
pub mod trajectory;

pub use constraint::{AsAny, Constraint, PathPoint, Scratch};
pub use diagnose::{Cause, CauseKind, Remedy, RestViolation};
pub use error::{Result, ToppError};
pub use evaluator::{CORNER_TOLERANCE, Evaluator, GridRows};
pub use grid::{AutoGridSettings, Grid, MAX_UNIFORM_STAGES, check_stage_count};
pub use phase::{BoundSide, PhaseModel, PhasePoint, RowModel};
pub use problem::Problem;
pub use profile::{Binding, Infeasibility, Method, Outcome, Profile, SwitchKind, SwitchPoint};
pub use rows::{
    Discretization, Inadmissible, Order, PointRows, Row, RowId, SpeedDependence, UBounds,
};
