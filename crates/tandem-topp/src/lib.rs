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
//!   tandem-coop's), [`mod@planners::reach`] the two passes of reachability over any
//!   [`planners::ReachStages`].
//! * Planners ([`planners`]) return an [`Outcome`]: a [`Profile`] or an [`Infeasibility`] that
//!   says where and which limit; [`diagnose`] names its cause (limits that cannot hold at
//!   rest, ends that are not admissible) and the remedy.
//! * [`problem_file`] reads the JSON benchmark problems (`bench/problems/`).
//! * [`planners::solve`] runs a planner chosen by [`Method`]; [`trajectory::Trajectory`]
//!   times the profile (and is itself a `tandem_path::Path` in time); [`checker`] re-checks
//!   every limit on it, independently of the planners.
//!
//! Notation and units: `docs/notation.md`. The `tandem` crate wraps this pipeline (limits from
//! a robot model, the grid, the planner, the trajectory, the check) into one call.
//!
//! # Example
//!
//! One joint moves 1 rad along a straight path under `|qdot| <= 1 rad/s` and
//! `|qddot| <= 2 rad/s^2`. The fastest motion accelerates at 2 rad/s^2 until 1 rad/s
//! (0.5 s, 0.25 rad), cruises 0.5 rad at the velocity limit (0.5 s) and brakes (0.5 s):
//! 1.5 s. With constant acceleration per stage, RA's profile is that motion exactly on a grid
//! whose gridpoints include the switching points `s = 0.25` and `s = 0.75`.
//!
//! ```
//! use std::sync::Arc;
//! use tandem_path::{CubicSpline, uniform_knots};
//! use tandem_topp::checker::{CheckSettings, Limits, check_trajectory};
//! use tandem_topp::constraints::{JointAcceleration, JointVelocity};
//! use tandem_topp::planners::{PlannerSettings, solve};
//! use tandem_topp::trajectory::{Trajectory, TrajectoryOptions};
//! use tandem_topp::{Grid, Method, Outcome, Problem};
//!
//! // Two waypoints: a not-a-knot spline through them is the straight line q(s) = s.
//! let path = CubicSpline::not_a_knot(&uniform_knots(2), &[[0.0], [1.0]])?;
//! let joint = vec!["j".to_string()];
//! let problem = Problem::new(Arc::new(path))
//!     .with_constraint(Arc::new(JointVelocity::symmetric(joint.clone(), &[1.0])))
//!     .with_constraint(Arc::new(JointAcceleration::symmetric(joint, &[2.0])));
//! let grid = Grid::uniform((0.0, 1.0), 100)?;
//! let solution = solve(&problem, &grid, Method::Ra, &PlannerSettings::default())?;
//! let Outcome::Solved(profile) = &solution.outcome else {
//!     panic!("the problem is feasible");
//! };
//! assert!((profile.duration() - 1.5).abs() < 1e-12, "{}", profile.duration());
//! // Cruising at 1 rad/s in the middle, at rest at both ends.
//! assert!((profile.x[50] - 1.0).abs() < 1e-12 && profile.x[0] == 0.0 && profile.x[100] == 0.0);
//!
//! // The trajectory in time, checked at its gridpoints and on 10 000 samples between them.
//! let traj = Trajectory::new(&problem, profile, &TrajectoryOptions::default())?;
//! let limits = Limits::from_problem(&problem)?;
//! let report = check_trajectory(&traj, &limits, &CheckSettings::default())?;
//! assert!(report.ok, "{}", report.summary());
//! assert!((report.max_utilization.velocity - 1.0).abs() < 1e-9);
//! assert!((report.max_utilization.acceleration - 1.0).abs() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

/// The floating-point type (= `tandem_model::Real`).
pub use tandem_model::Real;

pub mod certify;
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
pub use evaluator::{CORNER_TOLERANCE, Evaluator, GridRows, derivative_jumps};
pub use grid::{AutoGridSettings, Grid, MAX_UNIFORM_STAGES, check_stage_count};
pub use phase::{BoundSide, PhaseModel, PhasePoint, RowModel};
pub use problem::Problem;
pub use profile::{
    Binding, Infeasibility, Method, Outcome, Profile, SwitchKind, SwitchPoint, stalled_stage,
};
pub use rows::{
    Discretization, Inadmissible, Order, PointRows, Row, RowId, SpeedDependence, UBounds,
};
