//! `tandem check` on the trajectories of every system kind that `tandem solve` writes:
//! cooperating arms and a robot with a positioning table. The check of the written samples
//! agrees with the solve's own check of the trajectory, and a copy of the motion played
//! faster fails it.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::{json, played_faster, tandem, temp_dir};
use serde_json::Value;

/// Solves `scenario` (with `extra` flags), then checks the written trajectory: the common
/// check schema in the solve's JSON, the result files, the columns named by device, the
/// samples' figures bounded by the solve's check of the same trajectory, the exit code
/// following the samples' verdict, and a copy 20 % faster rejected. Returns `tandem
/// check`'s JSON.
fn solve_then_check(name: &str, scenario: &str, extra: &[&str], device_column: &str) -> Value {
    let out = temp_dir(name);
    let o = out.to_str().unwrap();
    let mut args = vec!["solve", scenario, "--out", o, "--no-plots", "--json"];
    args.extend_from_slice(extra);
    let (code, stdout, stderr) = tandem(&args);
    assert_eq!(code, 0, "{stderr}");
    let solved = json(&stdout);
    let check = &solved["check"];
    for field in [
        "ok",
        "ok_at_gridpoints",
        "at_gridpoints",
        "between_gridpoints",
        "max_violation",
        "max_utilization",
        "worst",
        "limits",
    ] {
        assert!(check.get(field).is_some(), "{name}: check.{field} missing");
    }
    assert_eq!(check["ok_at_gridpoints"], true, "{name}: {check}");
    // Certified by default: every limit holds between the gridpoints too.
    assert_eq!(solved["certification"]["certified"], true, "{name}");
    assert_eq!(check["ok"], true, "{name}: {check}");
    // The result files of every system kind.
    let profile: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("profile.json")).unwrap()).unwrap();
    let stages = profile["stages"].as_u64().unwrap() as usize;
    for (field, len) in [
        ("gridpoints", stages + 1),
        ("t", stages + 1),
        ("binding", stages),
    ] {
        assert_eq!(
            profile[field].as_array().unwrap().len(),
            len,
            "{name}: {field}"
        );
    }
    assert!(out.join("summary.json").is_file());
    let csv = out.join("trajectory.csv");
    let header = std::fs::read_to_string(&csv).unwrap();
    assert!(
        header.lines().next().unwrap().contains(device_column),
        "{name}: no column {device_column}"
    );
    let (code, stdout, stderr) = tandem(&["check", scenario, csv.to_str().unwrap(), "--json"]);
    let samples = json(&stdout);
    let c = &samples["check"];
    assert_eq!(c["derivatives"]["qdot"], "given", "{name}");
    assert!(c["skipped"].as_array().unwrap().is_empty(), "{name}: {c}");
    // The solve checked the same trajectory on a denser sampling plus both one-sided states
    // at every gridpoint: the written samples show no more than it did.
    let kinds = ["velocity", "acceleration", "torque"];
    for kind in kinds {
        let of_samples = c["max_utilization"][kind].as_f64().unwrap();
        let of_solve = check["max_utilization"][kind].as_f64().unwrap();
        assert!(
            of_samples <= of_solve * (1.0 + 1e-6) + 1e-12,
            "{name} {kind}: samples {of_samples}, solve {of_solve}"
        );
    }
    let violation = kinds
        .iter()
        .map(|k| c["max_violation"][k].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert_eq!(
        code,
        if violation <= 1e-6 { 0 } else { 2 },
        "{name}: {stderr}"
    );
    // 20 % faster: speeds up by 1.25, accelerations and the torques' inertial part by 1.56.
    let fast = out.join("fast.csv");
    std::fs::write(
        &fast,
        played_faster(&std::fs::read_to_string(&csv).unwrap(), 0.8),
    )
    .unwrap();
    let (code, stdout, stderr) = tandem(&["check", scenario, fast.to_str().unwrap(), "--json"]);
    assert_eq!(code, 2, "{name}: the faster copy passes: {stdout}{stderr}");
    let fast = json(&stdout);
    assert!(fast["check"]["max_violation"]["torque"].as_f64().unwrap() > 0.01);
    samples
}

#[test]
fn check_takes_a_cooperative_trajectory() {
    let c = solve_then_check(
        "coop",
        "scenarios/moon_ahmad_5_1.toml",
        &["--method", "lpp-ra"],
        "q_robot2.joint3",
    );
    // The torques under the chosen grasp forces, every arm's joints.
    let labels: Vec<&str> = c["check"]["limits"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|l| l["constraint"] == "arm_torque")
        .map(|l| l["label"].as_str().unwrap())
        .collect();
    assert_eq!(labels.len(), 6, "{labels:?}");
    assert!(c["path_deviation"].as_f64().unwrap() < 1e-9);
}

#[test]
fn check_takes_a_robot_and_table_trajectory() {
    let c = solve_then_check(
        "table",
        "scenarios/jouaneh_line_variable.toml",
        &[],
        "q_table.x",
    );
    // Each device's torques recomputed with its own model.
    for label in ["robot.shoulder", "table.y"] {
        let row = c["check"]["limits"]
            .as_array()
            .unwrap()
            .iter()
            .find(|l| l["constraint"] == "joint_torque" && l["label"] == label)
            .unwrap_or_else(|| panic!("no torque row {label}"));
        assert_eq!(row["independent"], true);
    }
}

#[test]
fn check_names_the_missing_device_column() {
    let dir = temp_dir("columns");
    let f = dir.join("arm.csv");
    std::fs::write(&f, "t,q_robot.yaw\n0,0\n1,0\n2,0\n").unwrap();
    let (code, _, stderr) = tandem(&[
        "check",
        "scenarios/jouaneh_line_variable.toml",
        f.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("line 1: no column 'q_robot.shoulder'") && stderr.contains("table.x"),
        "{stderr}"
    );
}

#[test]
fn certify_off_gives_the_planners_own_cooperative_plan() {
    let run = |certify: &str| {
        let out = temp_dir(&format!("coop-certify-{certify}"));
        let (code, stdout, stderr) = tandem(&[
            "solve",
            "scenarios/moon_ahmad_5_1.toml",
            "--method",
            "lpp-ra",
            "--certify",
            certify,
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
            "--json",
        ]);
        assert_eq!(code, 0, "{stderr}");
        json(&stdout)
    };
    let (off, on) = (run("off"), run("on"));
    let c = &off["certification"];
    assert_eq!(c["enabled"], false);
    assert_eq!(c["rounds"], 0);
    // LPP-RA's own plan exceeds a torque limit between its gridpoints; certified, it does not.
    assert_eq!(off["check"]["ok"], false, "{}", off["check"]);
    assert_eq!(on["check"]["ok"], true, "{}", on["check"]);
    assert_eq!(
        on["certification"]["uncertified_duration"], off["duration"],
        "the same first plan"
    );
    assert_eq!(on["duration"], on["certification"]["duration"]);
}
