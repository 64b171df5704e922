//! Running the planners of tandem-topp on a single arm's problem, with timing, and the rule
//! that a grid plan stalled on a stage is infeasible on that grid (for every kind of system).

use crate::error::{Result, ScenarioError};
use serde::Serialize;
use std::time::Instant;
use tandem_topp::planners::dp::DpSettings;
use tandem_topp::planners::{PlannerSettings, solve};
use tandem_topp::{Grid, Method, Outcome, Problem, ToppError};

// Moved to tandem-topp (whose `planners::solve` applies it); the coop solver uses it here.
pub use tandem_topp::stalled_stage;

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

/// Runs `method` on `problem` over `grid` (tandem-topp's [`solve`]), `repeats` times (at
/// least once); reports the last outcome and the timing of all runs.
pub fn run_planner(
    problem: &Problem,
    grid: &Grid,
    method: Method,
    dp: &DpSettings,
    repeats: usize,
) -> Result<PlanRun> {
    let settings = PlannerSettings {
        dp: dp.clone(),
        ..PlannerSettings::default()
    };
    let once = || {
        let start = Instant::now();
        let solution =
            solve(problem, grid, method, &settings).map_err(|e| planner_error(method, e))?;
        Ok::<_, ScenarioError>((solution, start.elapsed().as_secs_f64()))
    };
    let (mut solution, first) = once()?;
    let mut times = vec![first];
    for _ in 1..repeats {
        let (s, t) = once()?;
        solution = s;
        times.push(t);
    }
    Ok(PlanRun {
        method,
        outcome: solution.outcome,
        timing: Timing::from_seconds(times),
        dp: solution.dp.map(|d| DpInfo {
            cost: d.cost,
            energy: d.energy,
            passes: d.passes,
        }),
    })
}
