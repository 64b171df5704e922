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
