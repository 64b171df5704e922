//! What `tandem solve` computes for a scenario before it writes anything: the scenario's
//! planner run (repeated for the timing), its plan certified as the scenario's `certify` says
//! (tandem-topp's and tandem-coop's `certify`; off: the planner's own plan, checked), the dense
//! check in time, and whether that check rejects the plan at its gridpoints. One function per
//! kind ([`ArmScenario::solve`], [`CoopScenario::solve`], [`TableScenario::solve`]) and
//! [`Scenario::plan_with`](crate::Scenario::plan_with) for any kind; the program writes its
//! result files and summary from what they return, so a library user gets the same numbers.

use crate::arm::ArmScenario;
use crate::coop::CoopScenario;
use crate::error::{Result, ScenarioError};
use crate::plan::{PlanRun, Timing, run_planner};
use crate::table::TableScenario;
use serde::Serialize;
use std::borrow::Cow;
use std::time::Instant;
use tandem_coop::certify::CertifiedPlan;
use tandem_coop::{CoopPlan, CoopReport, ReportSettings};
use tandem_topp::Grid;
use tandem_topp::certify::{Certification, CertifySettings, certify};
use tandem_topp::checker::{CheckReport, CheckSettings};
use tandem_topp::planners::{PlannerSettings, solve};
use tandem_topp::trajectory::{Trajectory, TrajectoryOptions};

// A single arm's dense check: tandem-topp's, shared with the library facade.
pub use tandem_topp::checker::{
    DENSE_MAX_SAMPLES as MAX_CHECK_SAMPLES, DENSE_MIN_SAMPLES as MIN_CHECK_SAMPLES,
    DENSE_SAMPLES_PER_STAGE as CHECK_SAMPLES_PER_STAGE,
};
/// Fewest samples of cooperating arms' dense check: every checked state solves a force
/// distribution, so fewer than for one arm.
pub const COOP_MIN_CHECK_SAMPLES: usize = 2000;
/// Samples per stage of cooperating arms' dense check.
pub const COOP_CHECK_SAMPLES_PER_STAGE: usize = 2;

/// What `tandem solve` varies from the command line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanOptions {
    /// Runs of the planner for the timing (at least one; `--repeat`); the last one's plan is
    /// certified. A robot with a table plans once.
    pub repeats: usize,
    /// The checker's tolerance (fraction of a limit; None: its default, 1e-6; `--tolerance`).
    pub check_tolerance: Option<f64>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            repeats: 1,
            check_tolerance: None,
        }
    }
}

/// Samples of a single arm's dense check (and of its energy figures) on `stages` stages.
pub fn check_samples(stages: usize) -> usize {
    tandem_topp::checker::dense_samples(stages)
}

/// The checker's settings for a single arm's plan on `stages` stages
/// ([`CheckSettings::dense`]): at the gridpoints and on a dense uniform time sampling between
/// them. `tolerance`: fraction of a limit (None: the checker's default).
pub fn check_settings(stages: usize, tolerance: Option<f64>) -> CheckSettings {
    let dense = CheckSettings::dense(stages);
    CheckSettings {
        tolerance: tolerance.unwrap_or(dense.tolerance),
        ..dense
    }
}

/// The checker's settings for cooperating arms' plans ([`COOP_MIN_CHECK_SAMPLES`],
/// [`COOP_CHECK_SAMPLES_PER_STAGE`]). `tolerance`: fraction of a limit (None: the checker's
/// default).
pub fn coop_check_settings(tolerance: Option<f64>) -> CheckSettings {
    let default = CheckSettings::default();
    CheckSettings {
        min_samples: COOP_MIN_CHECK_SAMPLES,
        samples_per_stage: COOP_CHECK_SAMPLES_PER_STAGE,
        tolerance: tolerance.unwrap_or(default.tolerance),
        ..default
    }
}

/// Certification on or off, as a scenario says; the planner's own plan is checked too, for
/// the report's uncertified violation.
fn certify_settings(on: bool) -> CertifySettings {
    if on {
        CertifySettings::reporting_uncertified()
    } else {
        CertifySettings::off()
    }
}

/// Milliseconds since `start`.
fn ms_since(start: Instant) -> f64 {
    start.elapsed().as_secs_f64() * 1e3
}

/// A single arm's plan as `tandem solve` reports it ([`ArmScenario::solve`]).
#[derive(Clone)]
pub struct CertifiedArm {
    /// The scenario's grid, which the planner ran on (certification may split stages: the
    /// certified profile carries its own grid).
    pub grid: Grid,
    /// The main planner's run: its timing (over the repeats) and, as `outcome`, the certified
    /// plan (certification off: the planner's own).
    pub run: PlanRun,
    /// The plan in time (None when infeasible).
    pub trajectory: Option<Trajectory>,
    /// Its dense check at [`check_settings`] (None when infeasible).
    pub report: Option<CheckReport>,
    /// What certification did, and the planner's own duration and violation (None when the
    /// planner found no plan).
    pub certification: Option<Certification>,
    /// Time of the certification: the limits, the replanning rounds and their checks (ms).
    pub certify_ms: f64,
}

impl CertifiedArm {
    /// Why `tandem solve` rejects the plan (exit 2, cause `plan_fails_check`): it exceeds a
    /// limit at its gridpoints ([`gridpoint_failure`]). None: accepted, or no plan.
    pub fn rejection(&self) -> Option<String> {
        self.report.as_ref().and_then(gridpoint_failure)
    }
}

impl ArmScenario {
    /// Runs the main planner on the scenario's grid `options.repeats` times
    /// ([`run_planner`]) and certifies the last plan as the scenario's `certify` says, checked
    /// at [`check_settings`] with `options.check_tolerance`: what `tandem solve` reports (the
    /// compared planners aside). Errors: bad input, or a plan that cannot be timed or checked.
    pub fn solve(&self, options: &PlanOptions) -> Result<CertifiedArm> {
        let arm = &self.arm;
        let problem = &arm.problem;
        let method = self.planner.method;
        let grid = self.planner.grid.build(problem.path.as_ref())?;
        let mut run = run_planner(problem, &grid, method, &self.planner.dp, options.repeats)?;
        let start = Instant::now();
        let limits = arm
            .limits
            .checker_limits(&arm.model, problem)
            .map_err(|e| ScenarioError::Internal(format!("checker limits: {e}")))?;
        let trajectory = TrajectoryOptions {
            parameterization: self.output.parameterization,
            friction: arm.limits.friction,
        };
        let planner = PlannerSettings {
            dp: self.planner.dp.clone(),
            ..PlannerSettings::default()
        };
        let certified = certify(
            problem,
            &grid,
            method,
            &limits,
            &check_settings(grid.stages(), options.check_tolerance),
            &trajectory,
            &certify_settings(self.planner.certify),
            run.outcome.clone(),
            |problem, grid| Ok(solve(problem, grid, method, &planner)?.outcome),
        )
        .map_err(|e| ScenarioError::Internal(format!("certifying the plan: {e}")))?;
        run.outcome = certified.outcome;
        Ok(CertifiedArm {
            grid,
            run,
            trajectory: certified.trajectory,
            report: certified.report,
            certification: certified.certification,
            certify_ms: ms_since(start),
        })
    }
}

/// Timing of cooperating arms' repeated solves (ms): rows plus solve (median, minimum,
/// repeats, as for a single arm), and the two parts' medians.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct CoopTiming {
    /// Rows plus solve.
    #[serde(flatten)]
    pub total: Timing,
    /// Median of the row building (dynamics on the grid) alone; 0 for NI.
    pub rows_ms_median: f64,
    /// Median of the planner alone.
    pub planner_ms_median: f64,
}

impl CoopTiming {
    /// From the plans of repeated solves.
    pub fn from_plans(plans: &[&CoopPlan]) -> Self {
        let seconds = |f: fn(&CoopPlan) -> f64| -> Timing {
            Timing::from_seconds(plans.iter().map(|p| f(p)).collect())
        };
        Self {
            total: seconds(|p| p.rows_seconds + p.solve_seconds),
            rows_ms_median: seconds(|p| p.rows_seconds).solve_ms_median,
            planner_ms_median: seconds(|p| p.solve_seconds).solve_ms_median,
        }
    }
}

/// Cooperating arms' plan as `tandem solve` reports it ([`CoopScenario::solve`]).
#[derive(Clone)]
pub struct CertifiedCoop {
    /// The certified plan (certification off: the planner's own), its trajectory, dense check
    /// at [`coop_check_settings`] and what certification did.
    pub certified: CertifiedPlan,
    /// The certified plan at its gridpoints, checked there with the forces the report chooses
    /// (tandem-coop's `report` at its default settings; None when infeasible).
    pub at_gridpoints: Option<CoopReport>,
    /// Timing of the planner's runs.
    pub timing: CoopTiming,
    /// Time of the certification: the replanning rounds and their checks (ms).
    pub certify_ms: f64,
}

impl CertifiedCoop {
    /// Why `tandem solve` rejects the plan (exit 2, cause `plan_fails_check`): a torque,
    /// internal force, speed or acceleration beyond the limit at its gridpoints (by more than
    /// the report's tolerance). The object equation residual is reported, not judged: it
    /// measures how well the arms' joint splines follow the object path, which a coarse grid
    /// makes worse, not a limit. None: accepted, or no plan.
    pub fn rejection(&self) -> Option<String> {
        let tolerance = ReportSettings::default().violation_tolerance;
        let c = &self.at_gridpoints.as_ref()?.check;
        let violations = [
            c.torque_violation,
            c.force_limit_violation,
            c.speed_violation,
            c.acceleration_violation,
        ];
        violations
            .iter()
            .any(|v| *v > tolerance || v.is_nan())
            .then(|| {
                format!(
                    "the planner's plan exceeds the limits at its gridpoints (relative violations: torque {:.3e}, internal force {:.3e}, speed {:.3e}, acceleration {:.3e}; tolerance {tolerance:.0e}): the checker rejects it, so there is no valid plan; the limits may allow almost no motion, or the grid is too coarse",
                    c.torque_violation,
                    c.force_limit_violation,
                    c.speed_violation,
                    c.acceleration_violation,
                )
            })
    }
}

impl CoopScenario {
    /// Plans `options.repeats` times ([`CoopScenario::plan`]), certifies the last plan as the
    /// scenario's `certify` says (tandem-coop's `certify`, checked at [`coop_check_settings`]
    /// with `options.check_tolerance`) and reports it at its gridpoints: what `tandem solve`
    /// reports. Errors: bad input, or a plan that cannot be timed or checked.
    pub fn solve(&self, options: &PlanOptions) -> Result<CertifiedCoop> {
        let plans: Vec<CoopPlan> = (0..options.repeats.max(1))
            .map(|_| self.plan())
            .collect::<Result<_>>()?;
        let timing = CoopTiming::from_plans(&plans.iter().collect::<Vec<_>>());
        let Some(own) = plans.into_iter().last() else {
            return Err(ScenarioError::Internal("no plan was run".into()));
        };
        let start = Instant::now();
        let certified = tandem_coop::certify::certify(
            &self.system,
            self.method,
            &self.settings,
            &coop_check_settings(options.check_tolerance),
            &certify_settings(self.certify),
            own,
        )
        .map_err(|e| ScenarioError::Internal(format!("certifying the plan: {e}")))?;
        let certify_ms = ms_since(start);
        let plan = &certified.plan;
        let at_gridpoints = plan
            .profile()
            .map(|_| tandem_coop::report(&self.system, plan, &ReportSettings::default()))
            .transpose()
            .map_err(|e| ScenarioError::Internal(format!("checking the plan: {e}")))?;
        Ok(CertifiedCoop {
            certified,
            at_gridpoints,
            timing,
            certify_ms,
        })
    }
}

impl TableScenario {
    /// Runs every search of the plan ([`tandem_table::run_searches`]), reporting progress,
    /// with the best split's plan certified as the scenario's `certify` says and checked with
    /// `options.check_tolerance`: what `tandem solve` reports (`options.repeats` aside: the
    /// searches run once).
    pub fn solve(
        &self,
        options: &PlanOptions,
        progress: tandem_table::ProgressFn,
    ) -> Result<tandem_table::Report> {
        let plan = match options.check_tolerance {
            None => Cow::Borrowed(&self.plan),
            Some(tolerance) => Cow::Owned(tandem_table::SearchPlan {
                check_tolerance: Some(tolerance),
                ..self.plan.clone()
            }),
        };
        tandem_table::run_searches(&plan, progress)
            .map_err(|e| crate::SourceFile::reread(&self.file).table_error(e))
    }
}

/// The duration of a robot-and-table study's plan (s): the certified one when certification
/// replanned the best split, else the refined split's (or the best grid split's). None: no
/// split is feasible.
pub fn table_duration(report: &tandem_table::Report) -> Option<f64> {
    let best = report.refined.as_ref().or(report.best.as_ref())?;
    Some(match &report.certification {
        Some(c) if c.duration.is_finite() => c.duration,
        _ => best.duration,
    })
}

fn pct(v: f64) -> String {
    format!("{:.4}%", 100.0 * v)
}

/// The checker's finding when a plan exceeds a limit at its gridpoints, where the planners
/// impose them (between gridpoints a grid planner's plan may exceed them slightly; the summary
/// says by how much); `tandem solve` then rejects it. None: the limits hold there.
pub fn gridpoint_failure(report: &CheckReport) -> Option<String> {
    if report.ok || report.ok_at_gridpoints == Some(true) {
        return None;
    }
    let at_grid = report.at_gridpoints.as_ref().map_or_else(
        || report.max_violation.max_planned(),
        |f| f.max_violation.max_planned(),
    );
    let worst = report
        .worst_at_gridpoints_planned()
        .and_then(|l| l.at_gridpoints.map(|e| (l, e)))
        .map(|(l, e)| match e.s {
            Some(s) => format!(" (worst: {}[{}] at s = {s:.6})", l.constraint, l.label),
            None => format!(
                " (worst: {}[{}] at t = {:.4} s)",
                l.constraint, l.label, e.t
            ),
        })
        .unwrap_or_default();
    let ends = match &report.boundary {
        Some(b) if !b.ok => {
            let e = if b.start.deviation >= b.end.deviation {
                &b.start
            } else {
                &b.end
            };
            format!(
                "; it does not start or end at the boundary's speeds ({} moves at {:.6} instead of {:.6} at t = {:.4} s)",
                e.label, e.value, e.expected, e.t
            )
        }
        _ => String::new(),
    };
    Some(format!(
        "the planner's profile exceeds the limits at its gridpoints by up to {}{worst}{ends}: the checker rejects it, so there is no valid plan; the limits may allow almost no motion (a tiny bound), or the grid is too coarse",
        pct(at_grid)
    ))
}
