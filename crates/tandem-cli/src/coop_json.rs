//! The JSON object `tandem solve --json` prints for a cooperative scenario (the single-arm
//! fields plus `load_shares`). Field names are stable: results are checked from outside.

use crate::exit::CliError;
use serde::Serialize;
use tandem_coop::{
    CoopPlan, CoopReport, CoopSystem, GridpointCheck, LimitId, ReportSettings, report,
};
use tandem_model::Real;
use tandem_topp::checker::CheckReport;
use tandem_topp::{Binding, Outcome, SwitchKind};

/// Timing of repeated solves (ms), as tandem-scenario measures them.
pub use tandem_scenario::solve::CoopTiming as Timing;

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
    check: CheckJson<'a>,
    load_shares: &'a [Vec<Real>],
    arms: Vec<&'a str>,
}

/// The check of every system kind (at and between the gridpoints, per limit kind, the
/// worst row), and what cooperating arms have more to check: the plan's own forces at its
/// gridpoints.
#[derive(Serialize)]
struct CheckJson<'a> {
    #[serde(flatten)]
    trajectory: &'a CheckReport,
    /// The object equation, the arms' agreement on the object's motion and the recomputed
    /// torques with the forces the report chooses at each gridpoint.
    gridpoint_forces: GridpointCheck,
}

/// The trajectory check of a plan (None when infeasible).
pub fn check_plan(sys: &CoopSystem, plan: &CoopPlan) -> Result<Option<CheckReport>, CliError> {
    tandem_coop::check::check_plan(
        sys,
        plan,
        &tandem_scenario::solve::coop_check_settings(None),
    )
    .map(|c| c.map(|(_, r)| r))
    .map_err(|e| CliError::internal(format!("checking the plan: {e}")))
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

/// The JSON object of a plan (with its report and trajectory check, computed here if not
/// given).
pub fn solve_json(
    name: &str,
    sys: &CoopSystem,
    plan: &CoopPlan,
    (rep, checked): (Option<&CoopReport>, Option<&CheckReport>),
    timing: Timing,
) -> Result<serde_json::Value, CliError> {
    match &plan.outcome {
        Outcome::Solved(p) => {
            let owned;
            let rep = match rep {
                Some(r) => r,
                None => {
                    owned = report(sys, plan, &ReportSettings::default())
                        .map_err(|e| CliError::internal(format!("checking the plan: {e}")))?;
                    &owned
                }
            };
            let owned_check;
            let checked = match checked {
                Some(c) => c,
                None => {
                    owned_check = check_plan(sys, plan)?
                        .ok_or_else(|| CliError::internal("a solved plan without a trajectory"))?;
                    &owned_check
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
                check: CheckJson {
                    trajectory: checked,
                    gridpoint_forces: rep.check,
                },
                load_shares: &rep.load_shares,
                arms: sys.arms.iter().map(|a| a.name.as_str()).collect(),
            };
            serde_json::to_value(&out).map_err(|e| CliError::internal(e.to_string()))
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

#[cfg(test)]
mod tests {
    use super::*;
    use tandem_coop::{CoopMethod, PlanSettings, plan};
    use tandem_scenario::{ScenarioFile, SourceFile, Spec};

    /// The name and system of `moon_ahmad_5_1.toml` edited by `edit`.
    fn moon(edit: impl Fn(String) -> String) -> (String, CoopSystem) {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        let text = std::fs::read_to_string(dir.join("moon_ahmad_5_1.toml")).unwrap();
        let source = SourceFile::new(&dir.join("moon_ahmad_5_1.toml"), edit(text));
        let file = ScenarioFile::parse(source).unwrap();
        let Spec::Coop(spec) = &file.spec else {
            panic!("not a cooperative scenario");
        };
        let name = file.source.name(spec.name.as_deref());
        (name, spec.system(&file.source).unwrap())
    }

    #[test]
    fn json_has_the_stable_fields() {
        let (name, sys) = moon(|t| t);
        let p = plan(&sys, CoopMethod::LppRa, &PlanSettings::default()).unwrap();
        assert!(p.profile().is_some(), "{:?}", p.outcome);
        let t = Timing::from_plans(&[&p]);
        let v = solve_json(&name, &sys, &p, (None, None), t).unwrap();
        for f in [
            "status",
            "method",
            "duration",
            "gridpoints",
            "sd_sq",
            "switch_points",
            "timing",
            "check",
            "load_shares",
        ] {
            assert!(v.get(f).is_some(), "missing {f}");
        }
        assert_eq!(v["status"], "optimal");
        assert_eq!(v["method"], "lpp-ra");
        assert_eq!(v["load_shares"].as_array().unwrap().len(), 2);
        assert_eq!(v["load_shares"][0].as_array().unwrap().len(), 101);
        assert_eq!(v["sd_sq"].as_array().unwrap().len(), 101);
    }

    /// A 40 kg bar: every planner reports it infeasible, and the JSON names the arm, the joint
    /// and the gridpoint.
    #[test]
    fn infeasible_json_names_the_gridpoint_arm_and_joint() {
        let (_, sys) = moon(|t| t.replace("mass = 2.0", "mass = 40.0"));
        for m in [
            CoopMethod::LppRa,
            CoopMethod::LppNi,
            CoopMethod::Old,
            CoopMethod::OldNi,
        ] {
            let p = plan(&sys, m, &PlanSettings::default()).unwrap();
            assert!(p.profile().is_none(), "{m:?} solved a 40 kg bar");
            let v = solve_json("heavy", &sys, &p, (None, None), Timing::from_plans(&[&p])).unwrap();
            assert_eq!(v["status"], "infeasible");
            assert!(v["arm"].as_str().unwrap().starts_with("robot"));
            assert!(v["joint"].as_str().unwrap().starts_with("joint"));
            assert!(v["gridpoint"].as_u64().is_some());
        }
    }
}
