//! The `tandem` program end to end: scenarios solve and write their results, the JSON contract
//! of `tandem solve`, `tandem check` on good and bad trajectories, `tandem batch`, `tandem
//! bench`, help texts, and a corpus of bad inputs (`tests/bad/*.toml`, each stating the exit
//! code and the message parts it must produce). The terminal summary and the error messages
//! are compared with snapshots in `tests/snapshots/` (regenerate with
//! `TANDEM_UPDATE_SNAPSHOTS=1 cargo test -p tandem-cli`).

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::{json, root, tandem, temp_dir};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Compares `text` with `tests/snapshots/<name>.txt`.
fn snapshot(name: &str, text: &str) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/snapshots/{name}.txt"));
    if std::env::var_os("TANDEM_UPDATE_SNAPSHOTS").is_some() {
        std::fs::write(&file, text).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&file).unwrap_or_else(|_| {
        panic!(
            "no snapshot {}: run with TANDEM_UPDATE_SNAPSHOTS=1 to create it",
            file.display()
        )
    });
    assert_eq!(
        text,
        expected,
        "the output differs from {} (TANDEM_UPDATE_SNAPSHOTS=1 updates it)",
        file.display()
    );
}

/// Replaces what changes from run to run: timings and the output folder.
fn normalize(summary: &str, out: &Path) -> String {
    summary
        .lines()
        .map(|l| {
            let l = l.replace(&out.display().to_string(), "[out]");
            if l.starts_with("  compute time") {
                "  compute time    [ms]".to_string()
            } else if l.starts_with("  compared") {
                match l.rfind(", ") {
                    Some(k) => format!("{}, [ms]", &l[..k]),
                    None => l,
                }
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

#[test]
fn quickstart_plans_checks_and_writes_results() {
    let out = temp_dir("quickstart");
    let o = out.to_str().unwrap();
    let (code, stdout, stderr) = tandem(&["solve", "scenarios/panda_quickstart.toml", "--out", o]);
    assert_eq!(code, 0, "{stderr}");
    snapshot("quickstart_summary", &normalize(&stdout, &out));
    for f in [
        "trajectory.csv",
        "profile.json",
        "summary.json",
        "phase_plane.png",
        "phase_plane.svg",
        "joint_velocity.png",
        "joint_acceleration.png",
        "joint_torque.png",
        "joint_torque.svg",
    ] {
        let p = out.join(f);
        assert!(p.is_file(), "{f} missing");
        assert!(std::fs::metadata(&p).unwrap().len() > 500, "{f} is tiny");
    }
    let png = std::fs::read(out.join("phase_plane.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = std::fs::read_to_string(out.join("phase_plane.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("maximum velocity curve"));
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("t,s,sdot,sddot,q_panda_joint1,"),
        "{header}"
    );
    assert!(header.contains("qdot_panda_joint7") && header.contains("tau_panda_joint7"));
    let summary = json(&std::fs::read_to_string(out.join("summary.json")).unwrap());
    assert_eq!(summary["status"], "optimal");
    let profile = json(&std::fs::read_to_string(out.join("profile.json")).unwrap());
    let n = profile["stages"].as_u64().unwrap() as usize;
    assert_eq!(profile["gridpoints"].as_array().unwrap().len(), n + 1);
    assert_eq!(profile["binding"].as_array().unwrap().len(), n);
    // The duration of the trajectory file matches the plan.
    let last_t: f64 = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((last_t - summary["duration"].as_f64().unwrap()).abs() < 1e-9);
}

#[test]
fn solve_json_has_the_report_fields_for_scenarios_and_problem_files() {
    let out = temp_dir("json");
    let o = out.to_str().unwrap();
    for input in [
        "scenarios/ur5_torque.toml",
        "bench/problems/b2_panda_vat_tight.json",
    ] {
        let (code, stdout, stderr) = tandem(&[
            "solve",
            input,
            "--json",
            "--gridpoints",
            "200",
            "--repeat",
            "3",
            "--out",
            o,
            "--no-plots",
        ]);
        assert_eq!(code, 0, "{input}: {stderr}");
        let v = json(&stdout);
        assert_eq!(v["status"], "optimal");
        assert_eq!(v["method"], "ra");
        let d = v["duration"].as_f64().unwrap();
        assert!(d > 0.1 && d < 100.0, "{d}");
        // Certified planning may split stages where tightening alone did not help.
        let added = v["certification"]["gridpoints_added"].as_u64().unwrap() as usize;
        assert_eq!(v["certification"]["certified"], true, "{input}");
        assert_eq!(v["gridpoints"].as_array().unwrap().len(), 201 + added);
        assert_eq!(v["sd_sq"].as_array().unwrap().len(), 201 + added);
        assert!(v["switch_points"].is_array());
        assert_eq!(v["timing"]["repeats"], 3);
        assert!(
            v["timing"]["solve_ms_median"].as_f64().unwrap()
                >= v["timing"]["solve_ms_min"].as_f64().unwrap()
        );
        for k in ["velocity", "acceleration", "torque"] {
            // At the gridpoints every limit holds; between them, the constant-acceleration
            // trajectory of a collocated torque limit can exceed it (b2 at N = 200: 16 %; it
            // shrinks with N), which the checker reports.
            let x = v["check"]["max_violation"][k].as_f64().unwrap();
            assert!(x.is_finite() && x >= 0.0, "{input}: {k} violation {x}");
            let g = v["check"]["at_gridpoints"]["max_violation"][k]
                .as_f64()
                .unwrap();
            assert!(g <= 1e-6, "{input}: {k} violation at the gridpoints {g}");
        }
    }
}

#[test]
fn planners_agree_in_the_comparison_scenario() {
    let out = temp_dir("compare");
    let (code, stdout, stderr) = tandem(&[
        "solve",
        "scenarios/planner_comparison.toml",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v = json(&stdout);
    let ra = v["duration"].as_f64().unwrap();
    assert_eq!(v["compare"][0]["method"], "ni");
    assert_eq!(v["compare"][1]["method"], "dp");
    let ni = v["compare"][0]["duration"].as_f64().unwrap();
    let dp = v["compare"][1]["duration"].as_f64().unwrap();
    // DP never beats RA on the same grid (it plans the same discretized problem on a speed
    // lattice); NI (continuous s) and DP agree with RA within 1 % on 200 stages.
    assert!(
        dp >= ra * (1.0 - 1e-9) && dp <= ra * 1.01,
        "ra {ra} dp {dp}"
    );
    assert!((ni / ra - 1.0).abs() < 0.01, "ra {ra} ni {ni}");
    assert!(out.join("phase_plane.png").is_file());
}

#[test]
fn check_accepts_the_plan_and_rejects_a_faster_copy() {
    let out = temp_dir("check");
    let o = out.to_str().unwrap();
    let (code, _, stderr) = tandem(&[
        "solve",
        "scenarios/ur5_torque.toml",
        "--out",
        o,
        "--no-plots",
        "--gridpoints",
        "300",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let csv = out.join("trajectory.csv");
    let (code, stdout, stderr) = tandem(&[
        "check",
        "scenarios/ur5_torque.toml",
        csv.to_str().unwrap(),
        "--json",
    ]);
    let v = json(&stdout);
    // Between gridpoints a constant-acceleration trajectory may exceed a limit slightly; the
    // checker says by how much, and it is small.
    let worst = ["velocity", "acceleration", "torque"]
        .iter()
        .map(|k| v["check"]["max_violation"][k].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!(worst < 2e-3, "{worst}");
    assert_eq!(code, if worst <= 1e-6 { 0 } else { 2 }, "{stderr}");
    assert!(v["path_deviation"].as_f64().unwrap() < 1e-9);
    // The same motion 25 % faster: velocities grow by 1/0.8, accelerations by 1/0.64.
    let text = std::fs::read_to_string(&csv).unwrap();
    let cols: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let fast = common::played_faster(&text, 0.8);
    let fast_file = out.join("fast.csv");
    std::fs::write(&fast_file, fast).unwrap();
    let (code, stdout, stderr) = tandem(&[
        "check",
        "scenarios/ur5_torque.toml",
        fast_file.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{stdout}{stderr}");
    assert!(
        stdout.contains("EXCEEDED") && stderr.contains("limit is exceeded"),
        "{stdout}{stderr}"
    );
    // Only t and q columns: velocities and accelerations by finite differences.
    let q_only: String = text
        .lines()
        .map(|l| {
            l.split(',')
                .zip(&cols)
                .filter(|(_, c)| **c == "t" || c.starts_with("q_"))
                .map(|(x, _)| x)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect::<Vec<_>>()
        .join("\n");
    let q_file = out.join("q_only.csv");
    std::fs::write(&q_file, q_only).unwrap();
    let (_, stdout, _) = tandem(&[
        "check",
        "scenarios/ur5_torque.toml",
        q_file.to_str().unwrap(),
        "--json",
    ]);
    let v = json(&stdout);
    assert_ne!(v["check"]["derivatives"]["qdot"], "given");
    assert_ne!(v["check"]["derivatives"]["qddot"], "given");
    assert!(v["check"]["max_violation"]["velocity"].as_f64().unwrap() < 1e-2);
}

#[test]
fn check_reports_bad_csv_files() {
    let dir = temp_dir("badcsv");
    let cases = [
        ("no_t.csv", "x,q_shoulder_pan_joint\n0,0\n", "no column 't'"),
        (
            "missing_joint.csv",
            "t,q_shoulder_pan_joint\n0,0\n1,0\n2,0\n",
            "no column 'q_shoulder_lift_joint'",
        ),
        (
            "text.csv",
            "t,q_shoulder_pan_joint,q_shoulder_lift_joint,q_elbow_joint,q_wrist_1_joint,q_wrist_2_joint,q_wrist_3_joint\n0,0,0,0,0,0,abc\n",
            "line 2, column 'q_wrist_3_joint': 'abc' is not a number",
        ),
        (
            "time.csv",
            "t,q_shoulder_pan_joint,q_shoulder_lift_joint,q_elbow_joint,q_wrist_1_joint,q_wrist_2_joint,q_wrist_3_joint\n0,0,0,0,0,0,0\n0,0,0,0,0,0,0\n",
            "line 3: t = 0 does not increase",
        ),
    ];
    for (name, text, expect) in cases {
        let f = dir.join(name);
        std::fs::write(&f, text).unwrap();
        let (code, stdout, stderr) = tandem(&[
            "check",
            "scenarios/ur5_torque.toml",
            f.to_str().unwrap(),
            "--json",
        ]);
        assert_eq!(code, 1, "{name}: {stderr}");
        assert!(stderr.contains(expect), "{name}: {stderr}");
        assert_eq!(json(&stdout)["status"], "error");
    }
}

#[test]
fn bad_inputs_give_exit_codes_and_messages_never_panics() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 15);
    let out = temp_dir("bad");
    let mut messages = String::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let expected_code: i32 = text
            .lines()
            .find_map(|l| l.strip_prefix("# exit: "))
            .map(|c| c.trim().parse().unwrap())
            .unwrap_or(1);
        let expects: Vec<&str> = text
            .lines()
            .filter_map(|l| l.strip_prefix("# expect: "))
            .collect();
        assert!(
            !expects.is_empty(),
            "{} states no expected message",
            f.display()
        );
        let (code, stdout, stderr) = solve_quiet(f, &out, &["--json"]);
        let name = f.file_name().unwrap().to_string_lossy();
        assert_eq!(code, expected_code, "{name}: {stderr}");
        assert!(
            !stderr.contains("panicked") && !stderr.contains("internal error"),
            "{name}: {stderr}"
        );
        for e in &expects {
            assert!(stderr.contains(e), "{name}: expected '{e}' in: {stderr}");
        }
        let v = json(&stdout);
        let status = v["status"].as_str().unwrap();
        assert_eq!(
            status,
            if expected_code == 2 {
                "infeasible"
            } else {
                "error"
            },
            "{name}"
        );
        assert!(
            v["message"].as_str().is_some_and(|m| !m.is_empty()),
            "{name}"
        );
        let line = stderr
            .trim()
            .replace(&dir.display().to_string(), "tests/bad");
        messages += &format!("{name} (exit {code}):\n  {line}\n");
    }
    snapshot("bad_inputs", &messages);
}

#[test]
fn missing_files_and_wrong_kinds_are_input_errors() {
    for (args, expect) in [
        (
            vec!["solve", "no/such/scenario.toml"],
            "cannot read the scenario",
        ),
        (
            vec!["solve", "README.md"],
            "expected a scenario (.toml) or a benchmark problem (.json)",
        ),
        (
            vec!["solve", "scenarios/ur5_torque.toml", "--method", "rq"],
            "unknown planner 'rq'",
        ),
        (vec!["batch", "no/such/folder"], "no such folder or file"),
        (
            vec!["solve", "--gridpoints", "many", "scenarios/ur5_torque.toml"],
            "invalid value 'many'",
        ),
        (vec!["solve"], "required"),
    ] {
        let (code, _, stderr) = tandem(&args);
        assert_eq!(code, 1, "{args:?}: {stderr}");
        assert!(stderr.contains(expect), "{args:?}: {stderr}");
    }
}

#[test]
fn bad_arguments_exit_1_with_json_when_asked() {
    let (code, stdout, _) = tandem(&["solve", "--json", "--repeat", "-3", "x.toml"]);
    assert_eq!(code, 1);
    assert_eq!(json(&stdout)["status"], "error");
}

#[test]
fn batch_plans_a_folder_in_parallel_and_tabulates() {
    let dir = temp_dir("batch");
    let out = dir.join("out");
    let base = std::fs::read_to_string(root().join("scenarios/ur5_torque.toml")).unwrap();
    let robots = root().join("robots");
    let base = base.replace("../robots", robots.to_str().unwrap());
    for (k, n) in [60, 80, 100, 120].iter().enumerate() {
        let text = base.replace("gridpoints = 1000", &format!("gridpoints = {n}"));
        std::fs::write(dir.join(format!("case{k}.toml")), text).unwrap();
    }
    let (code, stdout, stderr) = tandem(&[
        "batch",
        dir.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
        "--jobs",
        "2",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("4 of 4 planned") && stdout.contains("2 thread(s)"),
        "{stdout}"
    );
    for k in 0..4 {
        assert!(out.join(format!("case{k}/trajectory.csv")).is_file());
    }
    std::fs::write(dir.join("zbroken.toml"), "[robot\n").unwrap();
    let pattern = format!("{}/*.toml", dir.display());
    let (code, stdout, _) = tandem(&[
        "batch",
        &pattern,
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 1);
    let v = json(&stdout);
    assert_eq!(v["files"], 5);
    assert_eq!(v["solved"], 4);
    assert_eq!(v["results"][4]["status"], "error");
}

#[test]
fn bench_runs_the_bundled_problems() {
    let (code, stdout, stderr) = tandem(&[
        "bench",
        "--sizes",
        "100",
        "--methods",
        "ra",
        "--repeat",
        "1",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v = json(&stdout);
    let rows = v["results"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    for r in rows {
        assert_eq!(r["status"], "optimal");
        assert!(r["duration"].as_f64().unwrap() > 0.0);
    }
    // The papers' examples, timed next to the papers' figures.
    let papers = v["papers"].as_array().unwrap();
    for name in ["korayem_rigid", "korayem_flexible"] {
        let r = papers.iter().find(|r| r["example"] == name).unwrap();
        assert_eq!(r["converged"], true, "{r}");
        assert_eq!(r["cases"], 4, "{r}");
        assert!(r["timing"]["solve_ms_min"].as_f64().unwrap() > 0.0);
    }
    let moon: Vec<&Value> = papers
        .iter()
        .filter(|r| r["example"] == "moon_ahmad_5_1")
        .collect();
    assert_eq!(moon.len(), 3);
    for r in moon {
        assert!(
            (r["duration"].as_f64().unwrap() - 0.339).abs() < 0.339e-2,
            "{r}"
        );
        assert!(r["paper_compute_s"].as_f64().unwrap() > 0.0);
    }
    assert!(
        papers
            .iter()
            .any(|r| r["example"] == "jouaneh_line_constant")
    );
}

#[test]
fn every_command_has_help_with_an_example() {
    for cmd in ["solve", "check", "batch", "bench", "dynamics"] {
        let (code, stdout, _) = tandem(&[cmd, "--help"]);
        assert_eq!(code, 0);
        assert!(stdout.contains("Examples:"), "{cmd}: {stdout}");
        assert!(stdout.contains(&format!("tandem {cmd}")), "{cmd}");
    }
}

#[test]
fn every_bundled_scenario_solves() {
    // scenarios/ also holds model files of other systems: the single-arm scenarios by name.
    let files: Vec<PathBuf> = [
        "panda_quickstart",
        "ur5_torque",
        "panda_torque_speed",
        "panda_cartesian_line",
        "planner_comparison",
    ]
    .iter()
    .map(|n| root().join(format!("scenarios/{n}.toml")))
    .collect();
    let out = temp_dir("bundled");
    for f in files {
        let (code, stdout, stderr) = solve_quiet(&f, &out, &["--json"]);
        assert_eq!(code, 0, "{}: {stderr}", f.display());
        let v = json(&stdout);
        assert_eq!(v["status"], "optimal", "{}", f.display());
        let worst = ["velocity", "acceleration", "torque"]
            .iter()
            .map(|k| v["check"]["max_violation"][k].as_f64().unwrap())
            .fold(0.0, f64::max);
        // Bundled scenarios are planned finely enough (and with interpolated torque limits)
        // that what happens between gridpoints stays below 0.1 % of any limit.
        assert!(worst < 1e-3, "{}: {worst}", f.display());
        let grid = v["check"]["at_gridpoints"]["max_violation"]
            .as_object()
            .unwrap();
        for (k, x) in grid {
            assert!(
                x.as_f64().unwrap() <= 1e-6,
                "{}: {k} at the gridpoints {x}",
                f.display()
            );
        }
    }
}

#[test]
fn solve_dispatches_cooperative_and_table_scenarios_by_their_sections() {
    let out = temp_dir("systems");
    let o = out.to_str().unwrap();
    let (code, stdout, stderr) = tandem(&[
        "solve",
        "scenarios/moon_ahmad_5_1.toml",
        "--method",
        "old",
        "--json",
        "--out",
        o,
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v = json(&stdout);
    assert_eq!(v["status"], "optimal");
    assert_eq!(v["method"], "old");
    assert_eq!(v["load_shares"].as_array().unwrap().len(), 2);
    assert!(out.join("summary.json").is_file());
    // The gridpoints with the grasp wrenches and load shares, the trajectory in time with
    // every arm's joints, and the paper-style figures.
    let csv = std::fs::read_to_string(out.join("gridpoints.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("t,s,sdot,sddot,q_robot1_") && header.ends_with("share_robot2"),
        "{header}"
    );
    assert_eq!(csv.lines().count(), 1 + 101);
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("t,s,sdot,sddot,q_robot1.joint1,")
            && header.ends_with("qddot_robot2.joint3"),
        "{header}"
    );
    // 1 ms steps over the 0.339 s of the motion, and its end.
    assert_eq!(csv.lines().count(), 1 + 341, "{}", csv.lines().count());
    assert!(out.join("moon_ahmad_5_1_1_load_shares.png").is_file());
    // Every scenario of the bundled folder plans (model files in it are skipped).
    let (code, stdout, stderr) = tandem(&[
        "batch",
        "scenarios",
        "--no-plots",
        "--out",
        out.join("all").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(json(&stdout)["solved"].as_u64().unwrap() >= 16);
    let (code, _, stderr) = tandem(&["solve", "scenarios/moon_ahmad_5_1.toml", "--method", "rra"]);
    assert_eq!(code, 1, "{stderr}");
    let table = Path::new("scenarios/jouaneh_line_constant.toml");
    let (code, stdout, stderr) = solve_quiet(table, &out, &["--json"]);
    assert_eq!(code, 0, "{stderr}");
    let v = json(&stdout);
    assert_eq!(v["splits"].as_array().unwrap().len(), 121);
    assert!(v["best"]["duration"].as_f64().unwrap() > 0.0);
}

/// `tandem batch --resume` plans only the scenarios whose results are not complete: the one
/// whose summary.json (the completion marker) is gone and the one whose file was edited.
#[test]
fn batch_resume_plans_only_the_incomplete_scenarios() {
    let dir = temp_dir("resume");
    let out = dir.join("out");
    let base = std::fs::read_to_string(root().join("scenarios/ur5_torque.toml")).unwrap();
    let robots = root().join("robots");
    let base = base.replace("../robots", robots.to_str().unwrap());
    for k in 0..3 {
        let text = base.replace(
            "gridpoints = 1000",
            &format!("gridpoints = {}", 60 + 20 * k),
        );
        std::fs::write(dir.join(format!("case{k}.toml")), text).unwrap();
    }
    let batch = |extra: &[&str]| {
        let mut args = vec![
            "batch",
            dir.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
        ];
        args.extend_from_slice(extra);
        tandem(&args)
    };
    let (code, stdout, stderr) = batch(&["--json"]);
    assert_eq!(code, 0, "{stderr}");
    let v = json(&stdout);
    assert_eq!(
        (v["solved"].as_u64(), v["skipped"].as_u64()),
        (Some(3), Some(0))
    );
    // summary.json is the completion marker: it records the scenario's hash and its files.
    let summary = |k: usize| out.join(format!("case{k}/summary.json"));
    let s0 = std::fs::read_to_string(summary(0)).unwrap();
    let record = &json(&s0)["completion"];
    assert!(
        record["scenario_hash"]
            .as_str()
            .unwrap()
            .starts_with("fnv1a64:")
    );
    assert_eq!(record["status"], "optimal");
    let files: Vec<&str> = record["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert_eq!(files, vec!["trajectory.csv", "profile.json"]);
    // Case 1 lost its marker (as if interrupted), case 2's scenario was edited.
    std::fs::remove_file(summary(1)).unwrap();
    let edited = dir.join("case2.toml");
    let text = std::fs::read_to_string(&edited).unwrap() + "\n# edited\n";
    std::fs::write(&edited, text).unwrap();
    let (code, stdout, stderr) = batch(&["--json", "--resume"]);
    assert_eq!(code, 0, "{stderr}");
    let v = json(&stdout);
    assert_eq!(v["solved"], 3);
    assert_eq!(
        (v["skipped"].as_u64(), v["planned"].as_u64()),
        (Some(1), Some(2))
    );
    let skipped: Vec<bool> = v["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["skipped"].as_bool().unwrap())
        .collect();
    assert_eq!(skipped, vec![true, false, false]);
    assert_eq!(v["results"][0]["status"], "optimal");
    assert!(v["results"][0]["duration"].as_f64().unwrap() > 0.0);
    // The skipped scenario's results are untouched; the re-planned ones are complete again.
    assert_eq!(std::fs::read_to_string(summary(0)).unwrap(), s0);
    assert!(summary(1).is_file() && summary(2).is_file());
    // Everything complete now: the table says so.
    let (code, stdout, stderr) = batch(&["--resume"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("3 of 3 planned (3 skipped: complete results of an earlier run, --resume; 0 planned now)"),
        "{stdout}"
    );
    // A missing result file makes the results incomplete too.
    std::fs::remove_file(out.join("case0/trajectory.csv")).unwrap();
    let (code, stdout, _) = batch(&["--json", "--resume"]);
    assert_eq!(code, 0);
    assert_eq!(json(&stdout)["results"][0]["skipped"], false);
    assert!(out.join("case0/trajectory.csv").is_file());
    // No temporary file is left behind.
    for k in 0..3 {
        for e in std::fs::read_dir(out.join(format!("case{k}"))).unwrap() {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(!name.ends_with(".tmp"), "{name}");
        }
    }
}

/// Writes `text` with its first `from` replaced by `to` (which `text` must contain) to
/// `dir/name`.
fn write_edited(dir: &Path, name: &str, text: &str, from: &str, to: &str) {
    assert!(text.contains(from), "{name}: no {from:?} to replace");
    std::fs::write(dir.join(name), text.replacen(from, to, 1)).unwrap();
}

/// The quick-start scenario with `torque = { scale = <scale> }`, written into `dir`.
fn quickstart_with_torque_scale(dir: &Path, scale: f64) -> PathBuf {
    let text = std::fs::read_to_string(root().join("scenarios/panda_quickstart.toml")).unwrap();
    let urdf = root().join("robots/panda.urdf").display().to_string();
    let text = text
        .replace("\"../robots/panda.urdf\"", &format!("{urdf:?}"))
        .replace(
            "torque = \"model\"",
            &format!("torque = {{ scale = {scale} }}"),
        );
    assert!(text.contains(&format!("scale = {scale}")));
    let file = dir.join(format!("quickstart_torque_{scale}.toml"));
    std::fs::write(&file, text).unwrap();
    file
}

/// `tandem solve <file> --no-plots --out <out> <extra>`: exit code, stdout and stderr.
fn solve_quiet(file: &Path, out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec![
        "solve",
        file.to_str().unwrap(),
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    tandem(&args)
}

/// `tandem solve <file> --no-plots --out <out> --method <method> --json <extra>`: exit code,
/// stderr and the JSON report.
fn solve_json(file: &str, method: &str, out: &Path, extra: &[&str]) -> (i32, String, Value) {
    let args = [&["--method", method, "--json"], extra].concat();
    let (code, stdout, stderr) = solve_quiet(Path::new(file), out, &args);
    (code, stderr, json(&stdout))
}

/// Solves `file` with each planner (`--json`, results in `out/<planner>`): exit code, stderr
/// and the JSON report per planner.
fn solve_with_each_planner(file: &Path, out: &Path, extra: &[&str]) -> Vec<(i32, String, Value)> {
    ["ra", "ni", "dp"]
        .iter()
        .map(|m| solve_json(file.to_str().unwrap(), m, &out.join(m), extra))
        .collect()
}

#[test]
fn gravity_beyond_scaled_torque_limits_is_blamed_with_joint_range_and_scale() {
    let dir = temp_dir("gravity-blame");
    for scale in [0.2, 0.01] {
        let file = quickstart_with_torque_scale(&dir, scale);
        let runs = solve_with_each_planner(&file, &dir, &[]);
        for (code, stderr, v) in &runs {
            assert_eq!(*code, 2, "scale {scale}: {stderr}");
            let m = v["message"].as_str().unwrap();
            // Gravity on panda_joint4 exceeds its limit along the whole path (its gravity
            // torque reaches 23.41 N m; 0.2 * 87 N m = 17.4 N m), and the robot cannot even
            // start; the torque limits hold at rest from scale 0.509 (panda_joint2 needs it:
            // 44.21 N m of gravity against 87 N m).
            for part in [
                "the plan cannot start at s = 0.000 (gridpoint 0)",
                "gravity alone exceeds joint_torque[panda_joint4] on s = 0.000..1.000 (gridpoints 0..1000)",
                "|tau| up to 23.41 N m",
                "the torque limits hold at rest from scale 0.509",
            ] {
                assert!(m.contains(part), "scale {scale}: '{part}' not in: {m}");
            }
            assert!(stderr.contains(m), "{stderr}");
            assert_eq!(v["cause"], "cannot_start", "{v}");
            assert_eq!(v["joint"], "panda_joint4", "{v}");
            assert_eq!(v["limit"], "joint_torque", "{v}");
            assert_eq!(v["s_range"], serde_json::json!([0.0, 1.0]), "{v}");
            assert_eq!(v["gridpoint"], 0, "{v}");
            assert_eq!(v["constraint"], "joint_torque[panda_joint4]", "{v}");
            let r = &v["remedy"];
            assert_eq!(r["limit"], "joint_torque", "{v}");
            let needed = r["scale"].as_f64().unwrap();
            assert!((needed - 0.509).abs() < 1e-3, "{v}");
            assert!(
                (r["factor"].as_f64().unwrap() * scale - needed).abs() < 1e-12,
                "{v}"
            );
        }
        // The three planners agree on the cause, word for word.
        let messages: Vec<&str> = runs
            .iter()
            .map(|(_, _, v)| v["message"].as_str().unwrap())
            .collect();
        assert!(messages.windows(2).all(|w| w[0] == w[1]), "{messages:?}");
    }
}

/// Runs `tandem` with a stdout pipe whose reading end is closed at once (as `| head -1` does
/// after its line): the command must end quietly with its usual exit code, never with
/// "internal error" or a panic.
fn tandem_with_closed_stdout(args: &[&str]) -> (i32, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_tandem"))
        .args(args)
        .current_dir(root())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_closed_stdout_is_not_an_error() {
    let out = temp_dir("closed_stdout");
    let o = out.to_str().unwrap();
    let solve = [
        "solve",
        "scenarios/panda_quickstart.toml",
        "--gridpoints",
        "100",
        "--no-plots",
        "--out",
        o,
    ];
    let with_json: Vec<&str> = solve.iter().copied().chain(["--json"]).collect();
    let cases: Vec<(Vec<&str>, i32)> = vec![
        (solve.to_vec(), 0),
        (with_json, 0),
        (
            vec![
                "batch",
                "scenarios/ur5_torque.toml",
                "--no-plots",
                "--out",
                o,
            ],
            0,
        ),
        (vec!["dynamics", "robots/panda.urdf"], 0),
        // An error keeps its exit code when its JSON cannot be printed.
        (vec!["solve", "no/such/scenario.toml", "--json"], 1),
    ];
    for (args, expected) in cases {
        let (code, stderr) = tandem_with_closed_stdout(&args);
        assert_eq!(code, expected, "{args:?}: {stderr}");
        assert!(
            !stderr.contains("internal error") && !stderr.contains("panicked"),
            "{args:?}: {stderr}"
        );
    }
}

#[test]
fn too_few_gridpoints_are_bad_input_and_a_stalled_stage_is_infeasible() {
    for method in ["ra", "ni", "dp"] {
        for input in [
            "bench/problems/a_panda_va.json",
            "scenarios/panda_quickstart.toml",
        ] {
            for n in ["0", "1"] {
                let (code, _, stderr) = tandem(&[
                    "solve",
                    input,
                    "--gridpoints",
                    n,
                    "--method",
                    method,
                    "--no-plots",
                ]);
                assert_eq!(code, 1, "{input} {method} {n}: {stderr}");
                assert!(
                    stderr.contains(&format!("--gridpoints {n}: a grid needs at least 2 stages")),
                    "{input} {method} {n}: {stderr}"
                );
            }
        }
    }
    // On 3 stages NI's profile of the UR5 problem stops at s = 2/3 (zero path speed at both
    // ends of the last stage): infeasible on this grid, with the stage named.
    let (code, stdout, stderr) = tandem(&[
        "solve",
        "bench/problems/c_ur5_vt.json",
        "--gridpoints",
        "3",
        "--method",
        "ni",
        "--json",
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("path speed is zero at both ends of stage 2 (s in [0.666667, 1.000000])")
            && stderr.contains("use more gridpoints"),
        "{stderr}"
    );
    let v = json(&stdout);
    assert_eq!(v["status"], "infeasible");
    assert_eq!(v["gridpoint"], 2);
}

/// A copy of a bundled problem file with `edit` applied to its JSON, in a temporary folder
/// (the URDF path made absolute).
fn edited_problem(dir: &Path, name: &str, edit: impl Fn(&mut Value)) -> PathBuf {
    let file = root().join("bench/problems/a_panda_va.json");
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    v["urdf"] = Value::from(root().join("robots/panda.urdf").to_str().unwrap());
    edit(&mut v);
    let out = dir.join(name);
    std::fs::write(&out, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    out
}

#[test]
fn problem_files_refuse_unknown_fields_and_name_the_field_of_a_bad_value() {
    let dir = temp_dir("problem_fields");
    let limits = serde_json::json!({"lower": vec![-1.0; 7], "upper": vec![1.0; 7]});
    let cases = [
        (
            edited_problem(&dir, "jerk.json", |v| {
                v["constraints"]["joint_jerkk"] = limits.clone();
            }),
            vec![
                "jerk.json:",
                "constraints.joint_jerkk: unknown field 'joint_jerkk'; valid here: joint_velocity, joint_acceleration, joint_torque",
            ],
        ),
        (
            edited_problem(&dir, "typo.json", |v| {
                let c = v["constraints"].as_object_mut().unwrap();
                let vel = c.remove("joint_velocity").unwrap();
                c.insert("joint_velocty".into(), vel);
            }),
            vec![
                "typo.json:",
                "constraints.joint_velocty: unknown field 'joint_velocty' (did you mean 'joint_velocity'?)",
            ],
        ),
        (
            edited_problem(&dir, "fast.json", |v| {
                v["constraints"]["joint_velocity"]["upper"][3] = Value::from("fast");
            }),
            vec![
                "fast.json:",
                "constraints.joint_velocity.upper[3] = \"fast\": expected a number",
            ],
        ),
        (
            edited_problem(&dir, "top.json", |v| {
                v["boundry"] = serde_json::json!({"sd_start": 0.0});
            }),
            vec!["boundry: unknown field 'boundry' (did you mean 'boundary'?)"],
        ),
    ];
    for (file, expects) in cases {
        let (code, _, stderr) = tandem(&["solve", file.to_str().unwrap(), "--gridpoints", "50"]);
        assert_eq!(code, 1, "{}: {stderr}", file.display());
        for e in expects {
            assert!(stderr.contains(e), "expected '{e}' in: {stderr}");
        }
    }
}

#[test]
fn an_acceleration_bound_above_zero_is_infeasible_from_gridpoint_0() {
    let dir = temp_dir("accel-above-zero");
    let text = std::fs::read_to_string(root().join("bench/problems/a_panda_va.json")).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["urdf"] = Value::String(root().join("robots/panda.urdf").display().to_string());
    let lower = v["constraints"]["joint_acceleration"]["lower"]
        .as_array_mut()
        .unwrap();
    for x in lower.iter_mut() {
        *x = serde_json::json!(1e-300);
    }
    let file = dir.join("acceleration_above_zero.json");
    std::fs::write(&file, serde_json::to_string(&v).unwrap()).unwrap();
    let runs = solve_with_each_planner(&file, &dir, &["--gridpoints", "1000"]);
    for (code, stderr, v) in &runs {
        assert_eq!(*code, 2, "{stderr}");
        let m = v["message"].as_str().unwrap();
        assert!(
            m.contains("the plan cannot start at s = 0.000 (gridpoint 0)"),
            "{m}"
        );
        let joint = v["joint"].as_str().unwrap();
        assert!(joint.starts_with("panda_joint"), "{v}");
        assert!(
            m.contains(&format!("joint_acceleration[{joint}] excludes zero")),
            "{m}"
        );
        assert!(
            m.contains(&format!(
                "the lower bound of joint_acceleration[{joint}] must be at most 0"
            )),
            "{m}"
        );
        assert_eq!(v["cause"], "cannot_start", "{v}");
        assert_eq!(v["limit"], "joint_acceleration", "{v}");
        assert_eq!(v["gridpoint"], 0, "{v}");
        assert_eq!(v["remedy"]["bound"], "lower", "{v}");
        assert_eq!(v["remedy"]["needed"], 0.0, "{v}");
    }
    let messages: Vec<&str> = runs
        .iter()
        .map(|(_, _, v)| v["message"].as_str().unwrap())
        .collect();
    assert!(messages.windows(2).all(|w| w[0] == w[1]), "{messages:?}");
}

#[test]
fn model_coop_and_table_files_name_the_field_path() {
    let dir = temp_dir("model_fields");
    let scenarios = root().join("scenarios");
    let read = |n: &str| std::fs::read_to_string(scenarios.join(n)).unwrap();
    for n in [
        "moon_ahmad_3r.toml",
        "jouaneh_robot.toml",
        "jouaneh_table.toml",
    ] {
        std::fs::write(dir.join(n), read(n)).unwrap();
    }
    // A model file with a misspelled actuator field and one with a string for a mass, used by
    // a single-arm scenario.
    let robot = read("jouaneh_robot.toml");
    let gear = "\ngear_ratio = 130.0";
    write_edited(&dir, "typo_robot.toml", &robot, gear, "\ngear_rato = 130.0");
    let mass = "\nmass = 50.0 ";
    write_edited(
        &dir,
        "string_robot.toml",
        &robot,
        mass,
        "\nmass = \"heavy\" ",
    );
    let arm = |model: &str| {
        format!(
            "[robot]\nmodel = \"{model}\"\n[path]\nwaypoints = [[0.0, 0.3, -0.5], [0.5, 0.4, -0.6]]\n[limits]\nvelocity = \"model\"\n"
        )
    };
    std::fs::write(dir.join("arm_typo.toml"), arm("typo_robot.toml")).unwrap();
    std::fs::write(dir.join("arm_string.toml"), arm("string_robot.toml")).unwrap();
    // A cooperative scenario with a misspelled planner field, and one with a single-arm
    // planner; a table scenario with a misspelled field and one with a cooperative planner.
    let moon = read("moon_ahmad_5_1.toml");
    let lpp_ni = "\nmethod = \"lpp-ni\"";
    write_edited(
        &dir,
        "coop_typo.toml",
        &moon,
        lpp_ni,
        "\nmethd = \"lpp-ni\"",
    );
    write_edited(&dir, "coop_dp.toml", &moon, lpp_ni, "\nmethod = \"dp\"");
    let table = read("jouaneh_line_constant.toml");
    let dp = "\nmethod = \"dp\"";
    write_edited(&dir, "table_typo.toml", &table, dp, "\nmethd = \"dp\"");
    write_edited(&dir, "table_old.toml", &table, dp, "\nmethod = \"old\"");
    // The line of the planner's method, where a wrong planner is reported (column 10: the value).
    let method_line = |text: &str| {
        text.lines()
            .position(|l| l.starts_with("method = "))
            .unwrap()
            + 1
    };
    let coop_dp = format!(
        "coop_dp.toml:{}:10: planner.method = \"dp\": planner 'dp' plans a single arm; this scenario describes cooperating arms carrying an object, planned with lpp-ni, lpp-ra, old, old-ni",
        method_line(&moon)
    );
    let table_old = format!(
        "table_old.toml:{}:10: planner.method = \"old\": planner 'old' plans cooperating arms carrying an object; this scenario describes a robot with a positioning table, planned with dp",
        method_line(&table)
    );
    let cases: [(&str, &[&str], Vec<&str>); 6] = [
        (
            "arm_typo.toml",
            &[],
            vec![
                "typo_robot.toml:",
                "joint[0].actuator.gear_rato: unknown field 'gear_rato' (did you mean 'gear_ratio'?)",
            ],
        ),
        (
            "arm_string.toml",
            &[],
            vec![
                "string_robot.toml:",
                "joint[0].link.mass = \"heavy\": expected a number, found string \"heavy\"",
            ],
        ),
        (
            "coop_typo.toml",
            &[],
            vec![
                "coop_typo.toml:",
                "planner.methd: unknown field 'methd' (did you mean 'method'?)",
            ],
        ),
        ("coop_dp.toml", &[], vec![&coop_dp]),
        (
            "table_typo.toml",
            &[],
            vec![
                "table_typo.toml:",
                "planner.methd: unknown field 'methd' (did you mean 'method'?)",
            ],
        ),
        ("table_old.toml", &[], vec![&table_old]),
    ];
    for (name, extra, expects) in cases {
        let (code, _, stderr) = solve_quiet(&dir.join(name), &dir.join("out"), extra);
        assert_eq!(code, 1, "{name}: {stderr}");
        for e in expects {
            assert!(stderr.contains(e), "{name}: expected '{e}' in: {stderr}");
        }
    }
    // --method on the command line: the same message, for the bundled scenario.
    let (code, _, stderr) = tandem(&["solve", "scenarios/moon_ahmad_5_1.toml", "--method", "dp"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("--method dp: planner 'dp' plans a single arm; this scenario describes cooperating arms carrying an object, planned with lpp-ni, lpp-ra, old, old-ni")
            && !stderr.contains("NaN"),
        "{stderr}"
    );
}

/// A plan whose profile exceeds a limit at the gridpoints (the planner imposes the limits
/// there) is no plan: `tandem solve` must not end with exit 0 and call it solved. A 1e-300
/// rad/s^2 acceleration bound on the last joint leaves almost no motion; each planner either
/// reports it infeasible, or returns a plan the checker passes at the gridpoints.
#[test]
fn a_plan_the_checker_rejects_at_the_gridpoints_is_never_solved() {
    let dir = temp_dir("check-rejects");
    let text = std::fs::read_to_string(root().join("scenarios/panda_quickstart.toml")).unwrap();
    let urdf = root().join("robots/panda.urdf").display().to_string();
    let text = text
        .replace("\"../robots/panda.urdf\"", &format!("{urdf:?}"))
        .replace(
            "[15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]",
            "[15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 1e-300]",
        );
    assert!(text.contains("1e-300"));
    let file = dir.join("tiny_acceleration.toml");
    std::fs::write(&file, text).unwrap();
    let runs = solve_with_each_planner(&file, &dir, &["--gridpoints", "24"]);
    let mut rejected = 0;
    for (code, stderr, v) in &runs {
        match code {
            0 => assert_eq!(v["check"]["ok_at_gridpoints"], true, "{v}"),
            2 => {
                assert_eq!(v["status"], "infeasible", "{v}");
                let m = v["message"].as_str().unwrap();
                assert!(!m.is_empty(), "{v}");
                if v["cause"] == "plan_fails_check" {
                    rejected += 1;
                    assert!(m.contains("joint_acceleration[panda_joint7]"), "{m}");
                    assert_eq!(v["check"]["ok_at_gridpoints"], false, "{v}");
                }
            }
            _ => panic!("exit {code}: {stderr}"),
        }
    }
    // NI integrates through the tiny bound and returns a profile the checker rejects.
    assert!(rejected >= 1, "{runs:?}");
}

/// Values of cooperative and robot-and-table scenarios that read but are not admissible
/// (found when the system is built) are bad input that names file, line, column, field and
/// value, never an internal error or a panic: a centre of mass 1e300 m away, more knots than
/// a varying split can search, stage counts that cannot be allocated.
#[test]
fn coop_and_table_values_out_of_range_name_file_line_and_field() {
    let dir = temp_dir("values-in-range");
    for model in [
        "moon_ahmad_3r.toml",
        "jouaneh_robot.toml",
        "jouaneh_table.toml",
    ] {
        std::fs::copy(root().join("scenarios").join(model), dir.join(model)).unwrap();
    }
    let cases = [
        (
            "moon_ahmad_free_internal.toml",
            "com = [0.0, 0.0, 0.0]",
            "com = [-1e300, 0.0, 0.0]",
            "object.com[0] = -1e300: the centre of mass is more than 1000 m from the object frame",
        ),
        (
            "jouaneh_corner90.toml",
            "knots = 4",
            "knots = 9223372036854775807",
            "split.varying.knots = 9.223372036854776e18: needs 2 to 1000 knots",
        ),
        (
            "moon_ahmad_free_internal.toml",
            "stages = 100",
            "stages = 9223372036854775807",
            "planner.stages = 9.223372036854776e18: needs 1 to 10000000 stages",
        ),
        (
            "jouaneh_corner90.toml",
            "corner_stages = 300",
            "corner_stages = 9223372036854775807",
            "split.corner_stages = 9.223372036854776e18: needs 1 to 10000000 stages",
        ),
        (
            "jouaneh_corner90.toml",
            "gridpoints = 30",
            "gridpoints = 9223372036854775807",
            "planner.gridpoints = 9.223372036854776e18: needs 1 to 10000000 stages",
        ),
    ];
    for (name, from, to, expect) in cases {
        let text = std::fs::read_to_string(root().join("scenarios").join(name)).unwrap();
        assert!(text.contains(from), "{name}");
        let text = text.replacen(from, to, 1);
        let line = text.lines().position(|l| l.contains(to)).unwrap() + 1;
        let file = dir.join(name);
        std::fs::write(&file, &text).unwrap();
        let (code, _, stderr) = solve_quiet(&file, &dir.join("out"), &[]);
        assert_eq!(code, 1, "{name}: {stderr}");
        assert!(stderr.contains(expect), "{name}: {stderr}");
        let at = format!("{}:{line}:", file.display());
        assert!(stderr.contains(&at), "{name}: expected '{at}' in {stderr}");
    }
}

/// Cooperating arms on a single stage: the grid planners (LPP-RA, OLD) find zero path speed at
/// both ends, a motion that never gets across; that is infeasible on this grid (exit 2), not a
/// plan of infinite duration with exit 0. LPP-NI integrates in continuous s and still plans.
#[test]
fn a_coop_grid_plan_that_never_gets_across_a_stage_is_infeasible() {
    let dir = temp_dir("coop-one-stage");
    for (method, expect) in [("lpp-ra", 2), ("old", 2), ("lpp-ni", 0)] {
        let (code, stderr, v) = solve_json(
            "scenarios/moon_ahmad_5_1.toml",
            method,
            &dir.join(method),
            &["--gridpoints", "1"],
        );
        assert_eq!(code, expect, "{method}: {stderr}");
        if expect == 2 {
            assert_eq!(v["status"], "infeasible", "{v}");
            let m = v["message"].as_str().unwrap();
            assert!(
                m.contains("the path speed is zero at both ends of stage 0"),
                "{m}"
            );
        } else {
            assert!(v["duration"].as_f64().unwrap().is_finite(), "{v}");
        }
    }
}

/// A limit of -1e308 (how JSON writes minus infinity) must not break the plots: the padded
/// axis overflowed to -inf and plotters overflowed mapping the far-off limit line to pixels
/// (a panic, found by the fuzz campaign).
#[test]
fn plots_survive_a_limit_of_minus_1e308() {
    let dir = temp_dir("plot-extreme");
    let text =
        std::fs::read_to_string(root().join("bench/problems/b2_panda_vat_tight.json")).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["urdf"] = Value::String(root().join("robots/panda.urdf").display().to_string());
    v["constraints"]["joint_torque"]["lower"][0] = serde_json::json!(-1e308);
    let file = dir.join("extreme_limit.json");
    std::fs::write(&file, serde_json::to_string(&v).unwrap()).unwrap();
    let out = dir.join("out");
    let (code, _, stderr) = tandem(&[
        "solve",
        file.to_str().unwrap(),
        "--gridpoints",
        "24",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    for f in ["joint_torque.png", "joint_torque.svg", "phase_plane.png"] {
        assert!(out.join(f).is_file(), "{f} missing: {stderr}");
    }
}

/// On a coarse grid (24 stages) the cooperating arms' plans hold every limit, while the object
/// equation residual grows past the 1e-9 N of the coop check's `ok` (the arms' joint splines
/// follow the object path less closely): that is a plan (exit 0), not a rejected one; only a
/// limit exceeded at the gridpoints rejects a plan.
#[test]
fn a_coarse_coop_plan_within_its_limits_is_solved() {
    let dir = temp_dir("coop-coarse");
    for method in ["lpp-ni", "lpp-ra", "old", "old-ni"] {
        let (code, stderr, v) = solve_json(
            "scenarios/moon_ahmad_5_1.toml",
            method,
            &dir.join(method),
            &["--gridpoints", "24"],
        );
        assert_eq!(code, 0, "{method}: {stderr}");
        let c = &v["check"]["gridpoint_forces"];
        for k in [
            "torque_violation",
            "force_limit_violation",
            "speed_violation",
            "acceleration_violation",
        ] {
            assert!(c[k].as_f64().unwrap() <= 1e-6, "{method}: {c}");
        }
        // The trajectory's check holds them at its gridpoints too.
        assert_eq!(
            v["check"]["ok_at_gridpoints"], true,
            "{method}: {}",
            v["check"]
        );
    }
}

/// The soak's committed reproducers (problem files with a `metadata` object of provenance)
/// read and plan: problem files refuse unknown fields, and `metadata` is the one place for
/// what a generator wants to record.
#[test]
fn the_soak_reproducers_plan() {
    let dir = temp_dir("soak-cases");
    let cases = root().join("bench/peers/soak_cases");
    let mut planned = 0;
    for e in std::fs::read_dir(&cases).unwrap() {
        let file = e.unwrap().path();
        if file.extension().is_none_or(|x| x != "json") {
            continue;
        }
        let v: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        assert!(
            v["metadata"]["soak"]["master_seed"].is_u64(),
            "{}",
            file.display()
        );
        let out = dir.join(file.file_stem().unwrap());
        let (code, stderr, v) = solve_json(file.to_str().unwrap(), "ra", &out, &[]);
        assert_eq!(code, 0, "{}: {stderr}", file.display());
        assert!(v["duration"].as_f64().unwrap() > 0.0);
        planned += 1;
    }
    assert_eq!(planned, 3);
}
