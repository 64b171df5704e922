//! A bundled scenario file (read by tandem-scenario): a reduced run gives the JSON object the
//! CLI prints (`splits` with `a`, `b`, `status`, `duration`, `energy`; `best`; `timing`).

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::*;
use tandem_scenario::Scenario;
use tandem_table::{SplitGrid, no_progress, run_searches};

#[test]
fn a_reduced_run_gives_the_json_the_cli_prints() {
    let Scenario::Table(scenario) = Scenario::load(scenario_file("jouaneh_corner90.toml")).unwrap()
    else {
        panic!("not a robot-and-table scenario");
    };
    let mut plan = scenario.plan;
    plan.grid = SplitGrid::uniform(3);
    plan.varying = None;
    plan.refine = None;
    plan.pareto = vec![0.0, 0.01];
    plan.cross_check = true;
    if let Some((_, ks)) = &mut plan.sharp_corner {
        ks.truncate(2);
    }
    let report = run_searches(&plan, &no_progress).unwrap();
    let json = serde_json::to_value(&report).unwrap();
    let splits = json["splits"].as_array().unwrap();
    assert_eq!(splits.len(), 9);
    for s in splits {
        for key in ["a", "b", "status", "duration", "energy"] {
            assert!(s.get(key).is_some(), "{key} missing in {s}");
        }
        assert_eq!(s["status"], "solved");
    }
    for key in ["a", "b", "duration", "energy"] {
        assert!(json["best"][key].is_number(), "best.{key}");
    }
    assert!(json["timing"]["total_ms"].is_number());
    assert_eq!(json["corner"].as_array().unwrap().len(), 2);
    assert_eq!(json["pareto"].as_array().unwrap().len(), 2);
    assert_eq!(json["cross_check"][0]["optimum"]["method"], "ni");
    // The best is the least time of the splits.
    let least = splits
        .iter()
        .map(|s| s["duration"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(json["best"]["duration"].as_f64().unwrap(), least);
    // Histories of a = b = 1 (the scenario's profiles) and of the best split, if different.
    let best_is_robot = json["best"]["a"] == 1.0 && json["best"]["b"] == 1.0;
    assert_eq!(report.profiles.len(), if best_is_robot { 1 } else { 2 });
    assert!(report.profiles[0].label.contains("a = 1.000, b = 1.000"));
}

/// The plan of a scenario's best split of its grid (no refinement, varying split, trade-off or
/// corner strategy), certified or not.
fn best_split_report(name: &str, certify: bool) -> tandem_table::Report {
    let Scenario::Table(scenario) = Scenario::load(scenario_file(name)).unwrap() else {
        panic!("{name}: not a robot-and-table scenario");
    };
    let mut plan = scenario.plan;
    plan.varying = None;
    plan.refine = None;
    plan.pareto = Vec::new();
    plan.sharp_corner = None;
    plan.cross_check = false;
    plan.certify = certify;
    run_searches(&plan, &no_progress).unwrap()
}

#[test]
fn the_best_split_is_certified_between_the_gridpoints_and_off_gives_the_dp_plan() {
    for name in ["jouaneh_line_constant.toml", "jouaneh_line_variable.toml"] {
        let off = best_split_report(name, false);
        let on = best_split_report(name, true);
        let (off_check, on_check) = (off.check.as_ref().unwrap(), on.check.as_ref().unwrap());
        let tol = off_check.tolerance;
        // The DP's own plan holds its limits at the gridpoints only (so the repair has work).
        assert_eq!(off_check.ok_at_gridpoints, Some(true), "{name}");
        assert!(
            off_check.max_violation.max() > tol,
            "{name}: the DP plan already holds every limit: {}",
            off_check.max_violation.max()
        );
        let c_off = off.certification.as_ref().unwrap();
        assert!(
            !c_off.enabled && c_off.rounds == 0 && !c_off.certified,
            "{name}"
        );
        let best = off.best_motion.as_ref().unwrap();
        assert_eq!(best.trajectory.duration(), c_off.uncertified_duration);
        // Certified: every limit holds at and between the gridpoints, by a fresh check of the
        // trajectory written out, at a small price in time.
        let c = on.certification.as_ref().unwrap();
        assert!(c.enabled && c.certified && c.rounds >= 1, "{name}: {c:?}");
        assert!(on_check.ok, "{name}: {}", on_check.summary());
        let motion = on.best_motion.as_ref().unwrap();
        let system = {
            let Scenario::Table(s) = Scenario::load(scenario_file(name)).unwrap() else {
                unreachable!()
            };
            s.plan.study.system
        };
        let fresh = tandem_topp::checker::check_trajectory(
            &motion.trajectory,
            &system.checker_limits().unwrap(),
            &tandem_topp::checker::CheckSettings::default(),
        )
        .unwrap();
        assert!(fresh.ok, "{name}: {}", fresh.summary());
        assert_eq!(motion.trajectory.duration(), c.duration);
        assert_eq!(c.uncertified_duration, c_off.uncertified_duration, "{name}");
        assert!(c.price_percent.abs() < 0.5, "{name}: price {c:?}");
    }
}
