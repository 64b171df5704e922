//! Running the planners of tandem-topp on a single arm's problem, with timing, and the rule
//! that a grid plan stalled on a stage is infeasible on that grid (for every kind of system).

use crate::error::{Result, ScenarioError};
use serde::Serialize;
use std::time::Instant;
use tandem_topp::planners::dp::{DpSettings, solve_dp_rows};
use tandem_topp::planners::ni::{NiSettings, solve_ni};
use tandem_topp::planners::{RaSettings, solve_ra_rows};
use tandem_topp::{Grid, GridRows, Infeasibility, Method, Outcome, Problem, ToppError};

/// Timing of the repeated solves (ms): building the constraint rows plus solving (NI evaluates
/// its rows as it integrates), file loading excluded.
#[derive(Serialize, Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Median over the repeats.
    pub solve_ms_median: f64,
    /// Minimum over the repeats.
    pub solve_ms_min: f64,
    /// Number of repeats.
    pub repeats: usize,
}

impl Timing {
    /// From per-repeat durations in seconds.
    pub fn from_seconds(mut t: Vec<f64>) -> Self {
        t.sort_by(f64::total_cmp);
        let n = t.len();
        let median = if n == 0 {
            0.0
        } else if n % 2 == 1 {
            t[n / 2]
        } else {
            0.5 * (t[n / 2 - 1] + t[n / 2])
        };
        Self {
            solve_ms_median: median * 1e3,
            solve_ms_min: t.first().copied().unwrap_or(0.0) * 1e3,
            repeats: n,
        }
    }
}

/// What DP reports beyond the profile.
#[derive(Serialize, Clone, Debug, PartialEq)]
pub struct DpInfo {
    /// `a1 T + a2 E`.
    pub cost: f64,
    /// Energy of the chosen measure (J), when torques are known.
    pub energy: Option<f64>,
    /// Refinement passes run.
    pub passes: usize,
}

/// One planner's run.
#[derive(Clone, Debug)]
pub struct PlanRun {
    /// The planner.
    pub method: Method,
    /// Profile or infeasibility (of the last repeat).
    pub outcome: Outcome,
    /// Rows + solve time.
    pub timing: Timing,
    /// DP's extra figures.
    pub dp: Option<DpInfo>,
}

/// Maps a planner error: unsupported problem types and bad values are the user's input.
fn planner_error(method: Method, e: ToppError) -> ScenarioError {
    ScenarioError::input(format!("planner {}: {e}", method.name()))
}

/// Runs `method` on `problem` over `grid`, `repeats` times (at least once); reports the last
/// outcome and the timing of all runs.
pub fn run_planner(
    problem: &Problem,
    grid: &Grid,
    method: Method,
    dp: &DpSettings,
    repeats: usize,
) -> Result<PlanRun> {
    let once = || -> Result<(Outcome, Option<DpInfo>, f64)> {
        let start = Instant::now();
        let (outcome, info) = match method {
            Method::Ra => (
                solve_ra_rows(
                    problem,
                    &GridRows::build(problem, grid).map_err(|e| planner_error(method, e))?,
                    &RaSettings::default(),
                )
                .map_err(|e| planner_error(method, e))?
                .outcome,
                None,
            ),
            Method::Dp => {
                let rows = GridRows::build(problem, grid).map_err(|e| planner_error(method, e))?;
                let r = solve_dp_rows(problem, &rows, dp).map_err(|e| planner_error(method, e))?;
                let info = DpInfo {
                    cost: r.cost,
                    energy: r.energy,
                    passes: r.passes.len(),
                };
                (r.outcome, Some(info))
            }
            Method::Ni => (
                solve_ni(problem, grid, &NiSettings::default())
                    .map_err(|e| planner_error(method, e))?,
                None,
            ),
        };
        Ok((outcome, info, start.elapsed().as_secs_f64()))
    };
    let (mut outcome, mut dp, first) = once()?;
    let mut times = vec![first];
    for _ in 1..repeats {
        let (o, d, t) = once()?;
        (outcome, dp) = (o, d);
        times.push(t);
    }
    let outcome = match stalled_stage(&outcome) {
        Some(stall) => Outcome::Infeasible(stall),
        None => outcome,
    };
    Ok(PlanRun {
        method,
        outcome,
        timing: Timing::from_seconds(times),
        dp,
    })
}

/// A profile with zero path speed at both ends of a stage never gets across it (an infinite
/// traversal time): on a grid too coarse for the limits (the speed at an inner gridpoint
/// forced to zero) the grid planners can return one. Such an outcome is infeasible on this
/// grid: the infeasibility says which stage and what to try; `None` for any other outcome.
pub fn stalled_stage(outcome: &Outcome) -> Option<Infeasibility> {
    let Outcome::Solved(p) = outcome else {
        return None;
    };
    let stages = p.u.len();
    let i = (0..stages).find(|&i| p.x[i] <= 0.0 && p.x[i + 1] <= 0.0)?;
    let (a, b) = (p.grid[i], p.grid[i + 1]);
    Some(Infeasibility {
        s: a,
        gridpoint: Some(i),
        constraint: None,
        cause: None,
        message: format!(
            "on this grid of {stages} stages the path speed is zero at both ends of stage {i} (s in [{a:.6}, {b:.6}]): the motion would never get across it: the grid is too coarse for the limits there (use more gridpoints), or the limits allow almost no path acceleration at rest (a tiny bound)"
        ),
    })
}
