//! # tandem-table
//!
//! A robot working with a two-axis positioning table (Jouaneh, Dornfeld & Tomizuka,
//! "Trajectory planning for coordinated motion of a robot and a positioning table, Part 2",
//! 1990). The tool must follow a path *relative to the workpiece* on the table; how that motion
//! is shared between the two devices is free (a kinematic redundancy). For each way of sharing
//! it (a *split*), the DP of `tandem-topp` finds the near time- and/or energy-optimal motion
//! under both devices' joint speed and torque limits (constant or falling with motor speed); a
//! search over splits finds the best one. User-level docs: `docs/table.md` (the paper's
//! example, figures) and `docs/scenarios.md (section "Scenario files: a robot with a positioning table")` (scenario sections, read by
//! `tandem-scenario`, which builds a [`SearchPlan`] from a file).
//!
//! ## The pieces, in pipeline order
//!
//! * **Devices** ([`RobotTable`]): the robot's model and how its joint path is found
//!   ([`RobotKinematics`]: the closed form of a yaw-pitch-pitch arm, recognized from the model by
//!   [`detect_yaw_pitch_pitch`] and evaluated exactly at every `s` by [`ArmJointPath`], or
//!   `tandem_path::NumericIk` lifted by continuation for any other arm); the table's model
//!   (exactly two prismatic joints moving along the robot base's +x and +y, in either order,
//!   [`table_axes`]); the limits ([`LimitSettings`]: speed, torque, [`TorqueLaw`], friction, how
//!   the torque limits are imposed on a stage).
//! * **Split** ([`Split`], [`DeviceMotion`]): with `P(s)` the relative path and `P0 = P(0)`, the
//!   robot's tool follows `P0 + diag(a, b, 1)(P - P0)` and the table moves by
//!   `-diag(1 - a, 1 - b)(P - P0)` (`tandem_path::SplitMotion`; the readings of docs/table.md), with
//!   constant fractions or not-a-knot splines through values at uniform knots (a split varying
//!   along the path). The sharp-corner strategy ([`SharpCorner`]) is another motion of the two
//!   devices: the robot on a clothoid-smoothed corner, the table along the tangent, so that the
//!   relative path keeps its sharp corner (geometry in [`corner`]).
//! * **System problem** ([`RobotTable::problem`], [`SystemProblem`]): one
//!   `tandem_path::StackedPath` (robot joints first, table axes after, one `s`: both devices
//!   traverse every stage in the same time) and each device's velocity and torque constraints
//!   on its joints (`tandem_topp::constraints::OnJoints`); the DP's energy term takes the drive
//!   torques of both devices (`TorqueSource::Rows`). A robot that cannot follow its share (out
//!   of reach, singular) gives an [`Unreachable`], which the planning turns into an infeasible
//!   split, never an error.
//! * **Planning** ([`plan_motion`], [`PlanSettings`]): the DP (`tandem_topp::planners::dp`) with
//!   cost `a1 T + a2 E` on a uniform grid of `stages` stages plus the motion's breakpoints; the
//!   exact time optimum ([`time_optimum`]: RA when every row is linear in `(sddot, sdot^2)`, else
//!   NI) as a cross-check; joint speed and torque [`Histories`].
//! * **Search** ([`Study`]): the grid of constant splits in parallel on all cores (rayon) with a
//!   progress callback ([`Progress`]); a compass-search refinement around the best grid point
//!   ([`Study::refine`]); a split varying along the path ([`Study::optimize_varying`]: compass
//!   search over the knot values from the best constant split, so never worse than it); the
//!   time-energy trade-off ([`Study::pareto`]); the sharp-corner strategy over sharpness values
//!   ([`Study::sharp_corner`]).
//! * **Searches and reports** ([`SearchPlan`], [`run_searches`], [`Report`]): a study and the
//!   searches to run on it, run into one report, the JSON object `tandem solve --json` prints
//!   (`splits`, `best`, `timing`, ...); plots of a report (feature `plots`, module `plots`).
//!   Scenario files are not read here: `tandem-scenario` reads them into a [`SearchPlan`].
//!
//! ## Why the varying split is a search over smooth profiles
//!
//! The paper's two-variable DP (stage, speed, fraction) is `P` times the work of one split and,
//! in its formulation, changes the devices' positions beyond every stage with each decision.
//! With the readings of docs/table.md (positions depend on the fractions at `s` only) fractions given
//! per gridpoint and interpolated linearly would make the joint velocities jump at every
//! gridpoint (infinite accelerations that rows evaluated at the gridpoints would not see). A smooth profile (a cubic spline through a few knot values)
//! keeps every joint path `C2`, and a compass search over the knot values, started at the best
//! constant split, costs a few hundred DP solves (about a second on two cores) and can only
//! improve on the constant split.
//!
//! ## Example
//!
//! ```
//! use std::sync::Arc;
//! use tandem_model::model_from_toml_file;
//! use tandem_table::*;
//!
//! let robot = Arc::new(model_from_toml_file("../../scenarios/jouaneh_robot.toml")?);
//! let table = Arc::new(model_from_toml_file("../../scenarios/jouaneh_table.toml")?);
//! let system = RobotTable::from_models(robot, None, None, table, LimitSettings::default())?;
//! let study = Study::new(system, Arc::new(paths::paper_line()?), PlanSettings::default())?;
//! let search = study.search(&SplitGrid::uniform(3), &no_progress)?;
//! let best = search.best().expect("a solved split");
//! let robot_alone = search.at(1.0, 1.0).and_then(|o| o.duration).expect("solved");
//! assert!(best.duration.expect("solved") < robot_alone);
//! # Ok::<(), TableError>(())
//! ```

/// The floating-point type (= `tandem_model::Real`).
pub use tandem_model::Real;

mod arm_path;
pub mod corner;
mod error;
pub mod paths;
#[cfg(feature = "plots")]
pub mod plots;
mod report;
mod search;
mod split;
mod split_plan;
mod system;

pub use arm_path::{ArmJointPath, ArmPoint, BRANCH_JUMP, CHECK_SAMPLES, SINGULAR_TOLERANCE};
pub use corner::{CornerRelativePath, CornerTablePath, SharpCorner};
pub use error::{Result, TableError};
pub use report::{
    Best, CrossCheck, ProfileEntry, Report, SearchPlan, Timing, VaryingReport, run_searches,
};
pub use search::{
    CornerEntry, GridSearch, MAX_KNOTS, ParetoEntry, Phase, Progress, ProgressFn, RefineSettings,
    Refinement, SplitGrid, Study, VaryingOutcome, VaryingSettings, best_index, no_progress,
};
pub use split::{AtRest, DeviceMotion, FRACTION_BOUND, Split};
pub use split_plan::{
    CheckedMotion, Histories, Plan, PlanSettings, SplitOutcome, SplitStatus, TimeOptimum,
    histories, motion_grid, plan_motion, time_optimum,
};
pub use system::{
    LimitSettings, RobotKinematics, RobotTable, SystemProblem, TorqueLaw, Unreachable,
    YPP_TOLERANCE, detect_yaw_pitch_pitch, table_axes, tool_frame,
};
