//! # tandem
//!
//! Tandem as a library: the fastest motion of a robot along a path that respects its joint
//! velocity, acceleration and torque limits, and an independent check that it does. One
//! dependency and one import path for what the crates `tandem-model` (robots and dynamics),
//! `tandem-path` (paths) and `tandem-topp` (planners, trajectories, checker) offer, plus a
//! short way through them: [`Limits`] says where each limit comes from, [`plan`] (or a
//! [`Planner`] with every knob) does the rest and returns a [`Plan`] to sample and check.
//! The command-line program `tandem` (crate `tandem-cli`) is the same pipeline driven by
//! scenario files.
//!
//! # The program
//!
//! The README's "From Rust" program: the quick-start Panda motion, planned, sampled every
//! millisecond and checked. (Run from the repository root: the path of the URDF is relative.)
//!
//! ```
//! use tandem::{CubicSpline, Limits, Method, uniform_knots};
//!
//! fn main() -> Result<(), tandem::Error> {
//! # std::env::set_current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).unwrap();
//!     let model = tandem::load_model("robots/panda.urdf")?;
//!     let waypoints = [
//!         [0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8],
//!         [0.9, -0.2, 0.3, -1.6, -0.4, 1.9, 1.2],
//!         [1.4, 0.4, 0.2, -1.2, 0.3, 2.4, 0.4],
//!         [0.4, 0.1, -0.4, -2.0, 0.6, 1.8, -0.3],
//!     ];
//!     let path = CubicSpline::not_a_knot(&uniform_knots(waypoints.len()), &waypoints)?;
//!     // The URDF's velocity and torque limits; it has no acceleration limits: Franka's (rad/s^2).
//!     let limits = Limits::new()
//!         .velocity_from_model()
//!         .acceleration_symmetric([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])
//!         .torque_from_model();
//!     let plan = tandem::plan(&model, &path, &limits, Method::Ra, 1000)?;
//!     let samples = plan.sample(0.001)?; // t, q, qdot, qddot, tau every millisecond
//!     let report = plan.check()?;
//!     println!("{:.4} s, {} samples\n{}", plan.duration(), samples.len(), report.summary());
//!     assert!(plan.is_solved() && report.ok); // certified: every limit, between gridpoints too
//!     assert!((plan.duration() - 1.501).abs() < 5e-5); // `tandem solve` prints 1.5010 s
//!     Ok(())
//! }
//! ```
//!
//! # The pipeline
//!
//! 1. **Model**: [`load_model`] reads a URDF or a Tandem model file (TOML) into a [`Model`]
//!    (joints, inertias, frames, joint limits, actuators), shared through an `Arc` by the
//!    torque limits, the problem and the trajectory. Dynamics: [`model`].
//! 2. **Path**: any [`Path`] `q(s)` in joint space (length dof, the model's joint order), with
//!    `q'(s)` and `q''(s)`: a [`CubicSpline`] through waypoints on [`uniform_knots`]
//!    (`s` in `[0, 1]`), a [`PiecewisePolynomial`], Cartesian paths lifted by inverse
//!    kinematics ([`path`]), or another plan's [`Trajectory`] (a path in time).
//! 3. **Limits**: [`Limits`] become the constraints [`JointVelocity`], [`JointAcceleration`],
//!    [`JointTorque`] (inverse dynamics, friction, torque-speed laws) and [`CartesianSpeed`].
//! 4. **Problem and grid**: a [`Problem`] (path, constraints, boundary path speeds) and a
//!    [`Grid`] of gridpoints `s_0 < ... < s_N` (by default uniform plus the path's
//!    breakpoints, [`Grid::uniform_with_breakpoints`]).
//! 5. **Planner**: [`solve`] with a [`Method`]: reachability analysis (RA), phase-plane
//!    integration (NI) or dynamic programming (DP, also time-energy costs), settings in
//!    [`PlannerSettings`]. The [`Outcome`] is a [`Profile`] (`x_i = sdot_i^2` and `u_i`) or an
//!    [`Infeasibility`] saying where and which limit.
//! 6. **Trajectory**: [`Trajectory`] times the profile into `s(t)` and evaluates `q`, `qdot`,
//!    `qddot` and the drive torques at any time; [`Trajectory::sample`] at a fixed step.
//! 7. **Check**: [`check_trajectory`] (the [`checker`]) recomputes every limit on the
//!    trajectory at the gridpoints and between them, independently of the planners.
//!
//! 8. **Certify**: [`certify`] repairs what the check finds exceeded between the gridpoints
//!    (the limit tightened there by the measured excess) and replans until every limit holds.
//!
//! [`plan`] does steps 3 to 6 and 8 in one call; [`Plan::sample`] and [`Plan::check`] do 6 and
//! 7.
//!
//! # Units and lengths
//!
//! SI throughout: m, kg, s, rad, N, N m. Revolute joints in rad, rad/s, rad/s^2 and N m;
//! prismatic ones in m, m/s, m/s^2 and N. Vectors over joints have length dof
//! ([`Model::dof`]) in the order of [`Model::joint_names`]; the path's joints are the model's.
//! The path parameter `s` has no unit (`[0, 1]` for splines on [`uniform_knots`]); time is in
//! s, path speeds `sdot` in 1/s, path accelerations `sddot` and `u` in 1/s^2. Symbols and
//! conventions: `docs/notation.md`.
//!
//! # Errors
//!
//! Bad input is an [`Error`] naming the file, field, joint and value; an infeasible problem is
//! a [`Plan`] whose [`Plan::outcome`] says where and why. Nothing here panics on user data.

mod error;
mod limits;
mod plan;

pub use error::{Error, Result};
pub use limits::{Bound, CartesianLimit, Limits};
pub use plan::{DEFAULT_STAGES, Plan, Planner, plan};

/// Robot models and rigid-body dynamics (the `tandem-model` crate).
pub use tandem_model as model;
/// Geometric paths and inverse kinematics (the `tandem-path` crate).
pub use tandem_path as path;
/// Time-optimal path parameterization (the `tandem-topp` crate).
pub use tandem_topp as topp;

// Models.
pub use tandem_model::{
    Data, JointKind, JointLimits, Model, ModelError, Real, model_from_file, model_from_toml_file,
    model_from_toml_str, model_from_urdf_file, model_from_urdf_str,
};
// Paths.
pub use tandem_path::{
    CubicSpline, EndCondition, Path, PathError, PathSamples, PiecewisePolynomial, uniform_knots,
};
// Problems, grids and outcomes.
pub use tandem_topp::{
    AutoGridSettings, Binding, Constraint, Discretization, Grid, Infeasibility, Method, Outcome,
    Problem, Profile, SwitchKind, SwitchPoint, ToppError, stalled_stage,
};
// Constraints.
pub use tandem_topp::constraints::{
    CanonicalConstraint, CartesianSpeed, JointAcceleration, JointTorque, JointVelocity,
    TorqueOptions,
};
// Planners.
pub use tandem_topp::planners::{
    DpFigures, DpSettings, NiSettings, PlannerSettings, RaSettings, Solution, solve, solve_dp,
    solve_ni, solve_ra,
};
// Trajectories and their samples.
pub use tandem_topp::trajectory::{
    Parameterization, Trajectory, TrajectoryOptions, TrajectorySamples, TrajectoryState,
};
// The checker (its own `Limits`, the checker's description of the limits, is
// `checker::Limits`).
pub use tandem_topp::checker::{self, CheckReport, CheckSettings, LimitKind, check_trajectory};
// Certified planning.
pub use tandem_topp::certify::{self, Certification, CertifySettings};

use std::sync::Arc;

/// Loads a robot model from a URDF file (`.urdf` or `.xml`) or a Tandem model file (`.toml`,
/// `docs/models.md`), ready to share (the torque limits, the problem and the trajectory all
/// hold the same `Arc`). A relative `path` is relative to the current directory.
///
/// Errors: a missing or unreadable file, another extension, malformed contents (the message
/// names the file, element or field).
pub fn load_model(path: impl AsRef<std::path::Path>) -> Result<Arc<Model>> {
    Ok(Arc::new(model_from_file(path)?))
}
