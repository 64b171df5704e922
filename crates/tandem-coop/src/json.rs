//! The JSON object `tandem solve --json` prints for a cooperative scenario (the single-arm
//! fields plus `load_shares`). Field names are stable: results are checked from outside.

use crate::Real;
use crate::error::Result;
use crate::plan::CoopPlan;
use crate::report::{CoopReport, ReportSettings, report};
use crate::rows::LimitId;
use crate::system::CoopSystem;
use serde::Serialize;
use tandem_topp::{Binding, Outcome, SwitchKind};

/// Timing of repeated solves (ms).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Timing {
    /// Median over the repeats of rows plus solve.
    pub solve_ms_median: Real,
    /// Minimum over the repeats.
    pub solve_ms_min: Real,
    /// Number of repeats.
    pub repeats: usize,
    /// Median of the row building (dynamics on the grid) alone; 0 for NI.
    pub rows_ms_median: Real,
    /// Median of the planner alone.
    pub planner_ms_median: Real,
}

impl Timing {
    /// From the plans of repeated solves.
    pub fn from_plans(plans: &[&CoopPlan]) -> Self {
        let med = |mut v: Vec<Real>| -> Real {
            v.sort_by(|a, b| a.total_cmp(b));
            match v.len() {
                0 => 0.0,
                n if n % 2 == 1 => v[n / 2],
                n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
            }
        };
        let total: Vec<Real> = plans
            .iter()
            .map(|p| (p.rows_seconds + p.solve_seconds) * 1e3)
            .collect();
        Self {
            solve_ms_median: med(total.clone()),
            solve_ms_min: total.iter().copied().fold(Real::INFINITY, Real::min),
            repeats: plans.len(),
            rows_ms_median: med(plans.iter().map(|p| p.rows_seconds * 1e3).collect()),
            planner_ms_median: med(plans.iter().map(|p| p.solve_seconds * 1e3).collect()),
        }
    }
}

#[derive(Serialize)]
struct SolvedJson<'a> {
    status: &'static str,
    scenario: &'a str,
    method: &'static str,
    engine: String,
    duration: Real,
    stages: usize,
    gridpoints: &'a [Real],
    sd_sq: &'a [Real],
    sdd: &'a [Real],
    switch_points: Vec<Real>,
    switch_point_kinds: Vec<SwitchKind>,
    binding: Vec<String>,
    timing: Timing,
    check: crate::report::CheckReport,
    load_shares: &'a [Vec<Real>],
    arms: Vec<&'a str>,
}

/// Names of what binds on each stage of a plan.
pub fn binding_names(sys: &CoopSystem, b: &[Binding]) -> Vec<String> {
    b.iter()
        .map(|b| match b {
            Binding::Row { id } | Binding::Velocity { id } => LimitId::from_row_id(*id)
                .map(|l| l.name(sys))
                .unwrap_or_else(|| "unknown".into()),
            Binding::Controllability => "controllability".into(),
            Binding::None => "none".into(),
        })
        .collect()
}

/// The JSON object of a plan (with its report, computed here if not given).
pub fn solve_json(
    name: &str,
    sys: &CoopSystem,
    plan: &CoopPlan,
    rep: Option<&CoopReport>,
    timing: Timing,
) -> Result<serde_json::Value> {
    match &plan.outcome {
        Outcome::Solved(p) => {
            let owned;
            let rep = match rep {
                Some(r) => r,
                None => {
                    owned = report(sys, plan, &ReportSettings::default())?;
                    &owned
                }
            };
            let out = SolvedJson {
                status: "optimal",
                scenario: name,
                method: plan.method.name(),
                engine: format!("{:?}", plan.engine),
                duration: plan.duration,
                stages: p.u.len(),
                gridpoints: &p.grid,
                sd_sq: &p.x,
                sdd: &p.u,
                switch_points: p.switch_points.iter().map(|s| s.s).collect(),
                switch_point_kinds: p.switch_points.iter().map(|s| s.kind).collect(),
                binding: binding_names(sys, &p.binding),
                timing,
                check: rep.check,
                load_shares: &rep.load_shares,
                arms: sys.arms.iter().map(|a| a.name.as_str()).collect(),
            };
            serde_json::to_value(&out).map_err(|e| crate::CoopError::Unsupported(e.to_string()))
        }
        Outcome::Infeasible(inf) => {
            let limit = inf.constraint.clone();
            let (arm, joint) = limit.as_deref().map(split_limit).unwrap_or((None, None));
            Ok(serde_json::json!({
                "status": "infeasible",
                "scenario": name,
                "method": plan.method.name(),
                "message": inf.message,
                "s": inf.s,
                "gridpoint": inf.gridpoint,
                "constraint": limit,
                "arm": arm,
                "joint": joint,
                "timing": timing,
            }))
        }
    }
}

/// `arm[robot2].joint_torque[joint2]` -> (`robot2`, `joint2`).
fn split_limit(name: &str) -> (Option<String>, Option<String>) {
    let inner = |s: &str| -> Option<String> {
        let a = s.find('[')?;
        let b = s[a..].find(']')? + a;
        Some(s[a + 1..b].to_string())
    };
    let arm = inner(name);
    let rest = name.find("].").map(|k| &name[k + 2..]);
    let joint = rest.and_then(inner);
    (arm, joint)
}
