//! # tandem-table
//!
//! A robot working with a two-axis positioning table (seed 002: Jouaneh, Dornfeld & Tomizuka,
//! "Trajectory planning for coordinated motion of a robot and a positioning table, Part 2",
//! 1990). The tool must follow a path *relative to the workpiece* on the table; how that
//! motion is shared between the two devices is free (a kinematic redundancy). For each way of
//! sharing it (a *split*), the DP of `tandem-topp` finds the near time- and/or energy-optimal
//! motion under both devices' joint speed and torque limits; a search over splits finds the
//! best one.
//!
//! Work in progress: the design is documented here as the crate grows.

/// The floating-point type (= `tandem_model::Real`).
pub use tandem_model::Real;

mod arm_path;
pub mod corner;
mod error;
pub mod paths;
mod plan;
#[cfg(feature = "plots")]
pub mod plots;
mod run;
pub mod scenario;
mod search;
mod split;
mod system;

pub use arm_path::{ArmJointPath, ArmPoint, BRANCH_JUMP, CHECK_SAMPLES, SINGULAR_TOLERANCE};
pub use corner::{CornerRelativePath, CornerTablePath, SharpCorner};
pub use error::{Result, TableError};
pub use plan::{
    Histories, Plan, PlanSettings, SplitOutcome, SplitStatus, TimeOptimum, histories, motion_grid,
    plan_motion, time_optimum,
};
pub use run::{Best, CrossCheck, ProfileEntry, Report, Timing, VaryingReport, run_scenario};
pub use scenario::{TableScenario, load_table_scenario, parse_table_scenario};
pub use search::{
    CornerEntry, GridSearch, ParetoEntry, Phase, Progress, ProgressFn, RefineSettings, Refinement,
    SplitGrid, Study, VaryingOutcome, VaryingSettings, best_index, no_progress,
};
pub use split::{AtRest, DeviceMotion, FRACTION_BOUND, Split};
pub use system::{
    LimitSettings, RobotKinematics, RobotTable, SystemProblem, TorqueLaw, Unreachable,
    YPP_TOLERANCE, detect_yaw_pitch_pitch, table_axes, tool_frame,
};
