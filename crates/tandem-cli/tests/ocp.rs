//! `tandem solve` on the optimal-control scenarios: Korayem et al.'s rigid arm on its wheeled
//! base, its four cases with the names `--json` keeps stable, the independent checks, the
//! trajectory files, and the paper's reported behaviour (speed peaks fall with the weight, the
//! most from the first case to the second; the torques grow; in the last case they reach
//! their bounds at the start and the end; th0(t_f) = 0.435 rad; the end-effector end points).

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::{json, root, tandem, temp_dir};

/// The rigid scenario without its payload search (the search has its own test in tandem-ocp).
fn rigid_without_payload(dir: &std::path::Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(root().join("scenarios/korayem_rigid.toml")).unwrap();
    let cut = text.find("[payload]").unwrap_or(text.len());
    let file = dir.join("korayem_rigid.toml");
    std::fs::write(&file, &text[..cut]).unwrap();
    file
}

#[test]
fn the_rigid_sweep_solves_every_case_and_shows_the_papers_trends() {
    let dir = temp_dir("ocp-rigid");
    let file = rigid_without_payload(&dir);
    let out = dir.join("out");
    let (code, stdout, stderr) = tandem(&[
        "solve",
        file.to_str().unwrap(),
        "--json",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v = json(&stdout);
    assert_eq!(v["status"], "optimal");
    assert_eq!(v["check"]["ok"], true);
    assert!(v["timing"]["solve_ms"].as_f64().unwrap() > 0.0);
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4);
    let f = |c: &serde_json::Value, k: &str| c[k].as_f64().unwrap();
    let list = |c: &serde_json::Value, k: &str| -> Vec<f64> {
        c[k].as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    for (c, w) in cases.iter().zip([0.1, 1.0, 10.0, 100.0]) {
        assert_eq!(f(c, "weight"), w);
        assert_eq!(c["status"], "converged");
        for key in [
            "cost",
            "joint_speed_min",
            "joint_speed_max",
            "base_heading_end",
        ] {
            assert!(c[key].as_f64().is_some_and(f64::is_finite), "{key}");
        }
        for key in ["control_abs_max", "time_at_bound", "deflection_abs_max"] {
            assert_eq!(list(c, key).len(), 2, "{key}");
        }
        assert!(c["solver"]["nodes"].as_u64().unwrap() >= 21);
        assert!(c["solver"]["iterations"].as_u64().unwrap() >= 1);
        assert!(c["solver"]["max_residual"].as_f64().unwrap() <= 1e-3);
        // th0(t_f) from the rolling constraint on the straight line: 0.435 rad (the paper).
        assert!((f(c, "base_heading_end") - 0.435).abs() < 1e-3);
        // Rigid links do not deflect.
        assert!(list(c, "deflection_abs_max").iter().all(|&d| d == 0.0));
    }
    let peak = |c: &serde_json::Value| f(c, "joint_speed_max").max(-f(c, "joint_speed_min"));
    let peaks: Vec<f64> = cases.iter().map(peak).collect();
    for k in 1..4 {
        assert!(peaks[k] < peaks[k - 1], "peaks fall with w: {peaks:?}");
        let (prev, now) = (
            list(&cases[k - 1], "control_abs_max"),
            list(&cases[k], "control_abs_max"),
        );
        assert!(now[0] > prev[0], "joint 1's torque grows with w");
    }
    let drops: Vec<f64> = (1..4).map(|k| peaks[k - 1] - peaks[k]).collect();
    assert!(drops[0] > drops[1] && drops[0] > drops[2], "{drops:?}");
    // The last case's torques sit on their bounds at the start and at the end of the motion.
    let csv = std::fs::read_to_string(out.join("trajectory_case4.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let on_bound = |r: &Vec<f64>, j: usize| {
        let (u, lo, hi) = (
            r[col(&format!("u{j}"))],
            r[col(&format!("u{j}_lower"))],
            r[col(&format!("u{j}_upper"))],
        );
        (u - lo).abs() < 1e-6 || (u - hi).abs() < 1e-6
    };
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    assert!(
        (1..=2).any(|j| on_bound(first, j)),
        "a torque on its bound at t = 0"
    );
    assert!(
        (1..=2).any(|j| on_bound(last, j)),
        "a torque on its bound at t_f"
    );
    // The end effector's end points, to the digits the paper prints: (0.56, 1.25) -> (2.076,
    // 2.362) m (its 0.56 is 0.567 cut to two decimals).
    let (ex, ey) = (col("ee_x"), col("ee_y"));
    assert!((first[ex] - 0.56).abs() < 1e-2 && (first[ey] - 1.25).abs() < 1e-2);
    assert!((last[ex] - 2.076).abs() < 1e-3 && (last[ey] - 2.362).abs() < 1e-3);
    for name in [
        "t",
        "base_x",
        "base_y",
        "base_th0",
        "joint1",
        "joint2_rate",
        "costate_joint1",
        "link2_deflection",
    ] {
        col(name);
    }
    assert!(out.join("summary.json").is_file());
}
