//! The planners: one problem type, three routes to the same answer.
//!
//! * [`ra`]: reachability analysis (TOPP-RA). Fast; its greedy forward pass is optimal when
//!   starting a stage faster never lowers the best reachable next speed, which holds on fine
//!   grids; on coarse grids with collocated dynamics it can be slower than the discretized
//!   optimum (DP finds it).
//! * [`ni`]: phase-plane numerical integration, in continuous `s`; exact for speed-dependent
//!   limits.
//! * [`reach`]: the two passes of reachability, generic over how a stage's sets are computed
//!   (single-arm rows here, cooperating arms in tandem-coop).
//! * [`dp`]: dynamic programming over discretized path speeds, with time and energy costs.

pub mod dp;
pub mod ni;
pub mod ra;
pub mod reach;

pub use dp::{
    DpPass, DpResult, DpSettings, DriveRows, EnergyMeasure, ParetoPoint, TorqueSource, solve_dp,
    solve_dp_pareto, solve_dp_rows,
};
pub use ni::{
    ArcKind, NiCurve, NiResult, NiSettings, NiStats, admissible_set, max_velocity_curve, solve_ni,
    solve_ni_detailed,
};
pub use ra::{RaResult, RaSettings, solve_ra, solve_ra_rows};
pub use reach::{Reach, ReachStages, StageAnswer, StageBound, reach, switch_points};
