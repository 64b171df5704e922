//! Running the searches of a study ([`SearchPlan`]): the grid search, refinement, varying
//! split, cross-check, trade-off and sharp-corner strategy, collected into one [`Report`]
//! (serialized as the JSON object `tandem solve --json` prints for a robot-and-table
//! scenario).

use crate::Real;
use crate::error::Result;
use crate::search::{
    CornerEntry, GridSearch, ParetoEntry, ProgressFn, RefineSettings, Refinement, SplitGrid, Study,
    VaryingOutcome, VaryingSettings,
};
use crate::split::Split;
use crate::split_plan::{CheckedMotion, Histories, SplitOutcome, TimeOptimum, histories};
use nalgebra::Vector3;
use serde::Serialize;
use std::time::Instant;

/// A study and the searches to run on it ([`run_searches`]).
#[derive(Clone, Debug)]
pub struct SearchPlan {
    /// Names the report (its `scenario` field).
    pub name: String,
    /// Describes it.
    pub description: Option<String>,
    /// The study (system, relative path, planner settings).
    pub study: Study,
    /// The split grid.
    pub grid: SplitGrid,
    /// The refinement, if any.
    pub refine: Option<RefineSettings>,
    /// The varying split, if any.
    pub varying: Option<VaryingSettings>,
    /// Splits `(a, b)` whose histories are kept for plots.
    pub profiles: Vec<(Real, Real)>,
    /// Energy weights (1/J) of the trade-off.
    pub pareto: Vec<Real>,
    /// The sharp corner `[S, V, E]` (m) and the sharpness values (1/m^2) of the strategy, if
    /// any.
    pub sharp_corner: Option<([Vector3<Real>; 3], Vec<Real>)>,
    /// Stages of the sharp-corner strategy's plans.
    pub corner_stages: usize,
    /// Compare the DP with the exact time optimum at the best split ([`Study::time_optimum`]).
    pub cross_check: bool,
    /// The checker's tolerance on the best split's plan (fraction of a limit; None: its
    /// default).
    pub check_tolerance: Option<Real>,
    /// Certify the best split's plan (`tandem_topp::certify`: replanned until every limit
    /// holds between the gridpoints too); false: its DP plan as it is.
    pub certify: bool,
}

/// A split and its result, as `best` reports it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Best {
    /// Robot's share of x.
    pub a: Real,
    /// Robot's share of y.
    pub b: Real,
    /// Travel time (s).
    pub duration: Real,
    /// Energy (J).
    pub energy: Option<Real>,
    /// `a1 T + a2 E`.
    pub cost: Real,
}

impl Best {
    fn of(o: &SplitOutcome) -> Option<Self> {
        Some(Self {
            a: o.a,
            b: o.b,
            duration: o.duration?,
            energy: o.energy,
            cost: o.cost?,
        })
    }
}

/// The DP against the exact time optimum at one split.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CrossCheck {
    /// The split.
    pub a: Real,
    /// See [`CrossCheck::a`].
    pub b: Real,
    /// The DP's travel time (s) with the time-only cost.
    pub dp_duration: Option<Real>,
    /// The exact optimum.
    pub optimum: TimeOptimum,
    /// `dp_duration / optimum - 1`.
    pub relative_gap: Option<Real>,
}

/// The varying split in the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VaryingReport {
    /// `a` at the uniform knots.
    pub a: Vec<Real>,
    /// `b` at the uniform knots.
    pub b: Vec<Real>,
    /// Travel time (s).
    pub duration: Option<Real>,
    /// Energy (J).
    pub energy: Option<Real>,
    /// Cost.
    pub cost: Option<Real>,
    /// The constant split it started from (the best constant split found).
    pub start: Option<Best>,
    /// `1 - cost / start cost`.
    pub improvement: Real,
    /// Plans evaluated.
    pub evaluations: usize,
}

impl VaryingReport {
    fn of(v: &VaryingOutcome) -> Self {
        let (a, b) = match &v.split {
            Split::Varying { a, b } => (a.clone(), b.clone()),
            Split::Constant { a, b } => (vec![*a], vec![*b]),
        };
        Self {
            a,
            b,
            duration: v.outcome.duration,
            energy: v.outcome.energy,
            cost: v.outcome.cost,
            start: Best::of(&v.start),
            improvement: v.improvement,
            evaluations: v.evaluations,
        }
    }
}

/// Wall-clock times of the phases (ms).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Timing {
    /// Everything (building excluded).
    pub total_ms: Real,
    /// The grid search.
    pub search_ms: Real,
    /// Plans in the grid search.
    pub search_plans: usize,
    /// The refinement.
    pub refine_ms: Real,
    /// The varying split.
    pub varying_ms: Real,
    /// The exact optima.
    pub cross_check_ms: Real,
    /// The trade-off.
    pub pareto_ms: Real,
    /// The sharp-corner strategy.
    pub corner_ms: Real,
    /// The histories.
    pub profiles_ms: Real,
    /// The check of the best plan.
    pub check_ms: Real,
    /// Worker threads (rayon).
    pub threads: usize,
}

/// The histories of one split (not in the JSON; for the plots).
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileEntry {
    /// Label (`"a = 0.7, b = 0.6"`).
    pub label: String,
    /// The histories.
    pub histories: Histories,
    /// Speed of the tool relative to the table at the gridpoints (m/s).
    pub relative_speed: Vec<Real>,
}

/// Everything a scenario run found. The JSON names `splits`, `best` and `timing` are stable.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// Scenario name.
    pub scenario: String,
    /// Description.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// `"model"` or `"constant"` torque-speed law.
    pub torque_speed: String,
    /// Stages of the planner's grid.
    pub stages: usize,
    /// `a1` (1/s).
    pub time_weight: Real,
    /// `a2` (1/J).
    pub energy_weight: Real,
    /// One entry per split of the grid (`a`, `b`, `status`, `duration`, `energy`, ...).
    pub splits: Vec<SplitOutcome>,
    /// The best grid split (None if none is solved).
    pub best: Option<Best>,
    /// The robot alone (`a = b = 1`), if on the grid.
    pub robot_alone: Option<Best>,
    /// The table alone (`a = b = 0`), if on the grid.
    pub table_alone: Option<Best>,
    /// The refined best constant split.
    pub refined: Option<Best>,
    /// Plans of the refinement.
    pub refine_evaluations: usize,
    /// The varying split.
    pub varying: Option<VaryingReport>,
    /// The DP against exact optima at the best split.
    pub cross_check: Vec<CrossCheck>,
    /// The time-energy trade-off at the best split.
    pub pareto: Vec<ParetoEntry>,
    /// The sharp-corner strategy per sharpness.
    pub corner: Vec<CornerEntry>,
    /// Stages of the sharp-corner strategy's plans.
    pub corner_stages: usize,
    /// The robot alone on the original (sharp) corner, on the strategy's grid.
    pub corner_robot_alone: Option<Best>,
    /// The independent checker's verdict on the best constant split's plan (the refined one
    /// when refined): the check schema of every system kind.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub check: Option<tandem_topp::checker::CheckReport>,
    /// What certification did to that plan: its duration before and after, the price, the
    /// repair rounds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub certification: Option<tandem_topp::certify::Certification>,
    /// Wall-clock times.
    pub timing: Timing,
    /// The best constant split's plan in time and its check (for the trajectory file; not
    /// serialized, `check` is).
    #[serde(skip)]
    pub best_motion: Option<CheckedMotion>,
    /// Histories of the profile splits (for the plots; not serialized).
    #[serde(skip)]
    pub profiles: Vec<ProfileEntry>,
    /// Values of `a` of the grid (for the heat maps; not serialized).
    #[serde(skip)]
    pub grid_a: Vec<Real>,
    /// Values of `b` of the grid (not serialized).
    #[serde(skip)]
    pub grid_b: Vec<Real>,
}

fn ms(t: Instant) -> Real {
    t.elapsed().as_secs_f64() * 1e3
}

/// Runs everything `plan` asks for, reporting progress.
pub fn run_searches(plan: &SearchPlan, progress: ProgressFn) -> Result<Report> {
    let t_all = Instant::now();
    let study = &plan.study;
    let mut timing = Timing {
        threads: rayon::current_num_threads(),
        ..Timing::default()
    };
    let t = Instant::now();
    let search: GridSearch = study.search(&plan.grid, progress)?;
    timing.search_ms = ms(t);
    timing.search_plans = search.splits.len();
    let best = search.best().cloned();
    let alone = |a: Real, b: Real| search.at(a, b).and_then(Best::of);
    let mut refined: Option<Refinement> = None;
    let t = Instant::now();
    if let (Some(settings), Some(start)) = (&plan.refine, &best) {
        refined = Some(study.refine(start, settings, progress)?);
    }
    timing.refine_ms = ms(t);
    let best_constant = refined
        .as_ref()
        .map(|r| r.best.clone())
        .or_else(|| best.clone());
    let t = Instant::now();
    let varying = match (&plan.varying, &best_constant) {
        (Some(v), Some(start)) => Some(study.optimize_varying(start, v, progress)?),
        _ => None,
    };
    timing.varying_ms = ms(t);
    let t = Instant::now();
    let mut cross_check = Vec::new();
    if let (Some(b), true) = (&best_constant, plan.cross_check) {
        let split = Split::constant(b.a, b.b);
        let time_only = study.with_dp(tandem_topp::planners::dp::DpSettings {
            energy_weight: 0.0,
            time_weight: 1.0,
            ..study.settings.dp.clone()
        });
        // The method follows from the problem (RA needs rows linear in sdot^2, else NI):
        // "ra" and "ni" both ask for the exact optimum.
        let optimum = study.time_optimum(&split)?;
        let dp = time_only.evaluate(&split)?.duration;
        let relative_gap = match (dp, optimum.duration) {
            (Some(d), Some(o)) => Some(d / o - 1.0),
            _ => None,
        };
        cross_check.push(CrossCheck {
            a: b.a,
            b: b.b,
            dp_duration: dp,
            optimum,
            relative_gap,
        });
    }
    timing.cross_check_ms = ms(t);
    let t = Instant::now();
    let pareto = match (&best_constant, plan.pareto.is_empty()) {
        (Some(b), false) => study.pareto(&Split::constant(b.a, b.b), &plan.pareto, progress)?,
        _ => Vec::new(),
    };
    timing.pareto_ms = ms(t);
    let t = Instant::now();
    let (corner, corner_robot_alone) = match &plan.sharp_corner {
        Some((v, ks)) => {
            let fine = study.with_stages(plan.corner_stages);
            (
                fine.sharp_corner(*v, ks, progress)?,
                Best::of(&fine.evaluate(&Split::constant(1.0, 1.0))?),
            )
        }
        None => (Vec::new(), None),
    };
    timing.corner_ms = ms(t);
    let t = Instant::now();
    let mut splits_to_show: Vec<(Real, Real)> = plan.profiles.clone();
    if let Some(b) = &best_constant
        && !splits_to_show
            .iter()
            .any(|p| (p.0 - b.a).abs() < 1e-9 && (p.1 - b.b).abs() < 1e-9)
    {
        splits_to_show.push((b.a, b.b));
    }
    let mut profiles = Vec::new();
    for &(a, b) in &splits_to_show {
        let p = study.plan(&Split::constant(a, b))?;
        if let Some(h) = histories(&p) {
            let relative_speed =
                h.s.iter()
                    .zip(&h.sdot)
                    .map(|(&s, &sd)| study.relative.eval(s).dp.norm() * sd)
                    .collect();
            profiles.push(ProfileEntry {
                label: format!("a = {a:.3}, b = {b:.3}"),
                histories: h,
                relative_speed,
            });
        }
    }
    timing.profiles_ms = ms(t);
    let t = Instant::now();
    let best_motion = match &best_constant {
        Some(b) => study.plan(&Split::constant(b.a, b.b))?.checked(
            &study.system,
            &study.settings,
            &tandem_topp::checker::CheckSettings {
                tolerance: plan
                    .check_tolerance
                    .unwrap_or(tandem_topp::checker::CheckSettings::default().tolerance),
                ..tandem_topp::checker::CheckSettings::default()
            },
            // The planner's own plan is checked too, for the report's uncertified violation.
            &if plan.certify {
                tandem_topp::certify::CertifySettings::reporting_uncertified()
            } else {
                tandem_topp::certify::CertifySettings::off()
            },
        )?,
        None => None,
    };
    timing.check_ms = ms(t);
    timing.total_ms = ms(t_all);
    let limits = study.system.limits();
    Ok(Report {
        scenario: plan.name.clone(),
        description: plan.description.clone(),
        torque_speed: match limits.torque_law {
            crate::TorqueLaw::Model => "model".into(),
            crate::TorqueLaw::Constant => "constant".into(),
        },
        stages: study.settings.stages,
        time_weight: study.settings.dp.time_weight,
        energy_weight: study.settings.dp.energy_weight,
        best: best.as_ref().and_then(Best::of),
        robot_alone: alone(1.0, 1.0),
        table_alone: alone(0.0, 0.0),
        refined: refined.as_ref().and_then(|r| Best::of(&r.best)),
        refine_evaluations: refined.as_ref().map(|r| r.evaluations).unwrap_or(0),
        varying: varying.as_ref().map(VaryingReport::of),
        splits: search.splits,
        cross_check,
        pareto,
        corner,
        corner_stages: plan.corner_stages,
        corner_robot_alone,
        check: best_motion.as_ref().map(|m| m.check.clone()),
        certification: best_motion.as_ref().and_then(|m| m.certification.clone()),
        timing,
        best_motion,
        profiles,
        grid_a: plan.grid.a.clone(),
        grid_b: plan.grid.b.clone(),
    })
}
