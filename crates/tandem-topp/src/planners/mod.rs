//! The planners: one problem type, three routes to the same answer.
//!
//! * [`ra`]: reachability analysis (TOPP-RA). Fast; its greedy forward pass is optimal when
//!   starting a stage faster never lowers the best reachable next speed; where that fails
//!   (coarse grids with collocated dynamics, a few stages of fine ones) an interior-point
//!   refinement makes its profile the exact optimum of the discretized problem (off by default
//!   for its cost: [`RaSettings::exact`]).
//! * [`ni`]: phase-plane numerical integration, in continuous `s`; exact for speed-dependent
//!   limits.
//! * [`mod@reach`]: the two passes of reachability, generic over how a stage's sets are computed
//!   (single-arm rows here, cooperating arms in tandem-coop).
//! * [`dp`]: dynamic programming over discretized path speeds, with time and energy costs.
//!
//! [`solve`] runs any of them by [`Method`], with the settings of all three in one
//! [`PlannerSettings`].

pub mod dp;
pub mod ni;
pub mod ra;
pub(crate) mod ra_exact;
pub mod reach;

pub use dp::{
    DpPass, DpResult, DpSettings, DriveRows, EnergyMeasure, ParetoPoint, TorqueSource, solve_dp,
    solve_dp_pareto, solve_dp_rows,
};
pub use ni::{
    ArcKind, NiCurve, NiResult, NiSettings, NiStats, admissible_set, max_velocity_curve, solve_ni,
    solve_ni_detailed,
};
pub use ra::{RaResult, RaSettings, Refinement, solve_ra, solve_ra_rows};
pub use reach::{
    FitStats, Reach, ReachStages, StageAnswer, StageBound, fit_to_stages, reach, switch_points,
};

use crate::Real;
use crate::error::Result;
use crate::grid::Grid;
use crate::problem::Problem;
use crate::profile::{Method, Outcome, stalled_stage};

/// The settings of the three planners, for [`solve`] (each used by its own method only).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlannerSettings {
    /// Reachability analysis ([`Method::Ra`]).
    pub ra: RaSettings,
    /// Numerical integration ([`Method::Ni`]).
    pub ni: NiSettings,
    /// Dynamic programming ([`Method::Dp`]).
    pub dp: DpSettings,
}

/// What DP reports beyond its profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DpFigures {
    /// `a1 T + a2 E` of the optimum (see [`DpSettings`]; infinite when infeasible).
    pub cost: Real,
    /// Energy of the chosen measure (J), when torques are known.
    pub energy: Option<Real>,
    /// Passes run (first pass and refinements).
    pub passes: usize,
}

/// What [`solve`] found.
#[derive(Clone, Debug)]
pub struct Solution {
    /// The planner.
    pub method: Method,
    /// The profile on the grid, or where and why there is none.
    pub outcome: Outcome,
    /// DP's cost figures ([`Method::Dp`] only).
    pub dp: Option<DpFigures>,
}

/// Solves `problem` on `grid` with `method`: RA and DP on the constraint rows evaluated at
/// every gridpoint ([`crate::GridRows`]), NI by integrating in continuous `s` and reporting on the
/// grid. A profile that stops at both ends of a stage (it would never get across) is turned
/// into an [`Outcome::Infeasible`] naming the stage ([`stalled_stage`]), so a solved outcome
/// always has a finite duration.
///
/// Errors: bad input (the problem's sizes and values, a grid outside the path's domain, bad
/// DP settings); an infeasible problem is an `Ok` outcome.
pub fn solve(
    problem: &Problem,
    grid: &Grid,
    method: Method,
    settings: &PlannerSettings,
) -> Result<Solution> {
    let (outcome, dp) = match method {
        Method::Ra => (solve_ra(problem, grid, &settings.ra)?.outcome, None),
        Method::Ni => (solve_ni(problem, grid, &settings.ni)?, None),
        Method::Dp => {
            let r = solve_dp(problem, grid, &settings.dp)?;
            let figures = DpFigures {
                cost: r.cost,
                energy: r.energy,
                passes: r.passes.len(),
            };
            (r.outcome, Some(figures))
        }
    };
    let outcome = match stalled_stage(&outcome) {
        Some(stall) => Outcome::Infeasible(stall),
        None => outcome,
    };
    Ok(Solution {
        method,
        outcome,
        dp,
    })
}
