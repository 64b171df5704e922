#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! The library's `tandem_scenario::Scenario::plan` gives the numbers `tandem solve` writes:
//! the duration, the certification and the dense check of its `summary.json`, for one arm,
//! cooperating arms and a robot with a table.

mod common;

use serde_json::Value;
use tandem_scenario::{Overrides, Scenario};

/// Numbers within `1e-12` relative, everything else equal; `path` names the place.
fn assert_close(library: &Value, program: &Value, path: &str) {
    match (library, program) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            assert!(
                (a - b).abs() <= 1e-12 * a.abs().max(b.abs()),
                "{path}: library {a}, tandem solve {b}"
            );
        }
        (Value::Object(a), Value::Object(b)) => {
            for (k, v) in a {
                let w = b
                    .get(k)
                    .unwrap_or_else(|| panic!("{path}.{k}: not in tandem solve's summary"));
                assert_close(v, w, &format!("{path}.{k}"));
            }
        }
        (Value::Array(a), Value::Array(b)) => {
            assert_eq!(a.len(), b.len(), "{path}: lengths");
            for (k, (v, w)) in a.iter().zip(b).enumerate() {
                assert_close(v, w, &format!("{path}[{k}]"));
            }
        }
        (a, b) => assert_eq!(a, b, "{path}"),
    }
}

/// Solves `file` with `tandem solve` (with `args`) and with the library (with `over`), and
/// compares what both report.
fn same_as_tandem_solve(name: &str, file: &str, args: &[&str], over: &Overrides) {
    let out = common::temp_dir(name);
    let out_arg = out.to_str().unwrap();
    let mut all = vec!["solve", file, "--out", out_arg, "--no-plots", "--json"];
    all.extend(args);
    let (code, _, stderr) = common::tandem(&all);
    assert_eq!(code, 0, "{file}: {stderr}");
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let summary: Value = serde_json::from_str(&text).unwrap();
    let plan = Scenario::load_with(common::root().join(file), over)
        .unwrap()
        .plan()
        .unwrap();

    let duration = plan.duration().expect("a plan");
    let written = summary["completion"]["duration"].as_f64().unwrap();
    assert!(
        (duration - written).abs() <= 1e-12 * written,
        "{file}: library {duration} s, tandem solve {written} s"
    );
    assert_eq!(summary["completion"]["status"], "optimal", "{file}");
    assert_eq!(plan.rejection(), None, "{file}");

    let mut certification = summary["certification"].clone();
    certification.as_object_mut().unwrap().remove("time_ms");
    let library = serde_json::to_value(plan.certification().unwrap()).unwrap();
    assert_eq!(
        library.as_object().unwrap().len(),
        certification.as_object().unwrap().len(),
        "{file}: {library} against {certification}"
    );
    assert_close(&library, &certification, &format!("{file}: certification"));

    let check = serde_json::to_value(plan.check().unwrap()).unwrap();
    assert_close(&check, &summary["check"], &format!("{file}: check"));
}

#[test]
fn a_single_arm_plans_as_tandem_solve() {
    same_as_tandem_solve(
        "library-arm",
        "scenarios/panda_quickstart.toml",
        &[],
        &Overrides::default(),
    );
    let off = Overrides {
        certify: Some(false),
        ..Overrides::default()
    };
    same_as_tandem_solve(
        "library-arm-off",
        "scenarios/panda_quickstart.toml",
        &["--certify", "off"],
        &off,
    );
}

#[test]
fn cooperating_arms_plan_as_tandem_solve() {
    same_as_tandem_solve(
        "library-coop",
        "scenarios/moon_ahmad_5_1.toml",
        &[],
        &Overrides::default(),
    );
}

#[test]
fn a_robot_with_a_table_plans_as_tandem_solve() {
    same_as_tandem_solve(
        "library-table",
        "scenarios/jouaneh_line_time_energy.toml",
        &[],
        &Overrides::default(),
    );
}
