//! `tandem check` looks at what a controller would refuse besides the planned limits: a joint
//! outside the range of its robot description, and a motion that does not start or end at the
//! boundary's speeds. A plan's samples, altered to break exactly one of them, are caught at the
//! right joint and time; `--tolerance` sets the verdict's tolerance.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::{json, tandem, temp_dir};
use serde_json::Value;

const SCENARIO: &str = "scenarios/panda_quickstart.toml";

/// The quickstart plan's trajectory CSV, as `tandem solve` writes it.
/// The planner's own plan (`--certify off`), whose only excess is between gridpoints.
fn plan_csv(dir: &std::path::Path) -> String {
    let o = dir.to_str().unwrap();
    let (code, _, stderr) = tandem(&[
        "solve",
        SCENARIO,
        "--out",
        o,
        "--no-plots",
        "--json",
        "--certify",
        "off",
    ]);
    assert_eq!(code, 0, "{stderr}");
    std::fs::read_to_string(dir.join("trajectory.csv")).unwrap()
}

/// The CSV with column `name` of row `row` (0 = first sample) set to `value`.
fn with_value(csv: &str, name: &str, row: usize, value: f64) -> String {
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let col = lines[0].split(',').position(|c| c == name).unwrap();
    let mut cells: Vec<String> = lines[1 + row].split(',').map(String::from).collect();
    cells[col] = format!("{value}");
    lines[1 + row] = cells.join(",");
    lines.join("\n") + "\n"
}

/// The CSV without the columns whose names start with `prefix`.
fn without_columns(csv: &str, prefix: &str) -> String {
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&k| !header[k].starts_with(prefix))
        .collect();
    csv.lines()
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            keep.iter().map(|&k| cells[k]).collect::<Vec<_>>().join(",")
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

fn check(dir: &std::path::Path, name: &str, csv: &str, extra: &[&str]) -> (i32, Value) {
    let file = dir.join(name);
    std::fs::write(&file, csv).unwrap();
    let f = file.to_str().unwrap();
    let mut args = vec!["check", SCENARIO, f, "--json"];
    args.extend_from_slice(extra);
    let (code, stdout, stderr) = tandem(&args);
    assert!(code == 0 || code == 2, "exit {code}: {stderr}");
    (code, json(&stdout))
}

fn sample_time(csv: &str, row: usize) -> f64 {
    csv.lines()
        .nth(1 + row)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn joint_ranges_and_boundary_speeds_are_checked_at_the_right_joint_and_time() {
    let dir = temp_dir("check-mutations");
    let csv = plan_csv(&dir);
    // The uncertified plan itself: its only excess is the 0.0015 % between gridpoints of a grid
    // planner (tolerance 1e-6), within 1e-4; ranges and boundary speeds hold.
    let (code, plan) = check(&dir, "plan.csv", &csv, &[]);
    assert_eq!(code, 2, "{plan}");
    let v = plan["check"]["max_violation"]["velocity"].as_f64().unwrap();
    assert!(v > 1e-6 && v < 1e-4, "{plan}");
    let (code, loose) = check(&dir, "plan.csv", &csv, &["--tolerance", "1e-4"]);
    assert_eq!(code, 0, "{loose}");
    assert_eq!(loose["check"]["tolerance"], 1e-4);
    assert_eq!(loose["check"]["max_violation"]["position"], 0.0, "{loose}");
    assert_eq!(loose["check"]["boundary"]["ok"], true, "{loose}");

    // The certified plan (the default) passes at the default tolerance.
    let certified = temp_dir("check-mutations-certified");
    let o = certified.to_str().unwrap();
    let (code, _, stderr) = tandem(&["solve", SCENARIO, "--out", o, "--no-plots", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let csv_certified = std::fs::read_to_string(certified.join("trajectory.csv")).unwrap();
    let (code, out) = check(&certified, "plan.csv", &csv_certified, &[]);
    assert_eq!(code, 0, "{out}");

    // Joint 4 of the Panda has the range [-3.0718, -0.0698] rad: one sample at -0.0498 is
    // 0.02 rad beyond it, 1.3 % of the range's half-width.
    let row = 700;
    let t = sample_time(&csv, row);
    let moved = with_value(&csv, "q_panda_joint4", row, -0.0498);
    let (code, out) = check(&dir, "range.csv", &moved, &["--tolerance", "1e-4"]);
    assert_eq!(code, 2, "{out}");
    let c = &out["check"];
    let p = c["max_violation"]["position"].as_f64().unwrap();
    assert!(
        (p - 0.02 / 1.501).abs() < 1e-3,
        "position violation {p}: {c}"
    );
    let rows = c["limits"].as_array().unwrap();
    let j4 = rows
        .iter()
        .find(|r| r["kind"] == "position" && r["label"] == "panda_joint4")
        .unwrap();
    assert_eq!(j4["worst"]["t"].as_f64().unwrap(), t, "{j4}");
    assert_eq!(j4["worst"]["value"].as_f64().unwrap(), -0.0498, "{j4}");
    for r in rows
        .iter()
        .filter(|r| r["kind"] == "position" && r["label"] != "panda_joint4")
    {
        assert_eq!(r["worst"]["violation"], 0.0, "{r}");
    }
    // Speeds and accelerations are those of the plan, the ends untouched.
    for kind in ["velocity", "acceleration"] {
        assert_eq!(
            c["max_violation"][kind], loose["check"]["max_violation"][kind],
            "{kind}"
        );
    }
    assert_eq!(c["boundary"]["ok"], true, "{c}");

    // A motion that starts with joint 1 at its full speed (2.175 rad/s, within its limit)
    // although the scenario is rest to rest.
    let rushed = with_value(&csv, "qdot_panda_joint1", 0, 2.175);
    let (code, out) = check(&dir, "start.csv", &rushed, &["--tolerance", "1e-4"]);
    assert_eq!(code, 2, "{out}");
    let b = &out["check"]["boundary"];
    assert_eq!(b["ok"], false, "{b}");
    assert_eq!(b["start"]["label"], "panda_joint1", "{b}");
    assert_eq!(
        b["start"]["t"].as_f64().unwrap(),
        sample_time(&csv, 0),
        "{b}"
    );
    assert!(
        (b["start"]["deviation"].as_f64().unwrap() - 1.0).abs() < 1e-12,
        "{b}"
    );
    assert_eq!(b["end"]["deviation"], 0.0, "{b}");
    assert!(
        out["check"]["max_violation"]["velocity"].as_f64().unwrap() < 1e-4,
        "the speed itself is within its limit: {out}"
    );
    // The same at the last sample is caught at the end.
    let last = csv.lines().count() - 2;
    let late = with_value(&csv, "qdot_panda_joint3", last, -0.5);
    let (code, out) = check(&dir, "end.csv", &late, &["--tolerance", "1e-4"]);
    assert_eq!(code, 2, "{out}");
    let b = &out["check"]["boundary"];
    assert_eq!(
        (b["ok"].clone(), b["end"]["label"].clone()),
        (Value::Bool(false), "panda_joint3".into()),
        "{b}"
    );

    // Without speed columns the ends cannot be judged (one-sided differences are off by about
    // qddot dt / 2): not checked, and said so.
    let bare = without_columns(&without_columns(&csv, "qdot_"), "qddot_");
    let (_, out) = check(&dir, "bare.csv", &bare, &["--tolerance", "1e-4"]);
    assert!(out["check"].get("boundary").is_none(), "{out}");
    let skipped = out["check"]["skipped"].as_array().unwrap();
    assert!(
        skipped.iter().any(|s| s["constraint"] == "boundary_speed"),
        "{skipped:?}"
    );
}

#[test]
fn a_bad_tolerance_is_bad_input() {
    let (code, _, stderr) = tandem(&["check", SCENARIO, "no_such.csv", "--tolerance=-1"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("--tolerance -1: needs a non-negative fraction"),
        "{stderr}"
    );
}

#[test]
fn solve_and_check_give_the_same_verdict_at_the_same_tolerance() {
    let dir = temp_dir("check-tolerance");
    for tolerance in [None, Some("1e-3")] {
        let o = dir.to_str().unwrap();
        let mut args = vec!["solve", SCENARIO, "--out", o, "--no-plots", "--json"];
        let flag;
        if let Some(t) = tolerance {
            flag = format!("--tolerance={t}");
            args.push(&flag);
        }
        let (code, stdout, stderr) = tandem(&args);
        assert_eq!(code, 0, "{stderr}");
        let solved = json(&stdout);
        let solve_ok = solved["check"]["ok"].as_bool().unwrap();
        let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
        let extra: Vec<String> = tolerance
            .iter()
            .map(|t| format!("--tolerance={t}"))
            .collect();
        let extra: Vec<&str> = extra.iter().map(String::as_str).collect();
        let (check_code, checked) = check(&dir, "plan.csv", &csv, &extra);
        assert_eq!(
            solve_ok,
            check_code == 0,
            "tolerance {tolerance:?}: solve says ok = {solve_ok}, check exits {check_code}: {}",
            checked["max_violation"]
        );
        if tolerance.is_some() {
            assert!(
                solve_ok,
                "the quickstart plan holds its limits within 0.1 %"
            );
            assert_eq!(solved["check"]["tolerance"].as_f64(), Some(1e-3));
        }
    }
}

#[test]
fn a_bad_solve_tolerance_is_bad_input() {
    let (code, _, stderr) = tandem(&["solve", SCENARIO, "--tolerance=nan"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("--tolerance NaN: needs a non-negative fraction"),
        "{stderr}"
    );
}
