//! `tandem dynamics`: its JSON matches the Pinocchio fixtures, bad input gives exit code 1 and
//! a message naming the file and field.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::tandem;
use tandem_fixtures::{close, dynamics_fixture, fixture};

fn temp_file(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("tandem-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn flat(v: &serde_json::Value) -> Vec<f64> {
    match v {
        serde_json::Value::Array(a) => a.iter().flat_map(flat).collect(),
        serde_json::Value::Number(n) => vec![n.as_f64().unwrap()],
        other => panic!("not a number: {other}"),
    }
}

#[test]
fn json_output_matches_pinocchio_fixtures() {
    for robot in ["panda", "ur5"] {
        let fx = dynamics_fixture(robot);
        let states: Vec<serde_json::Value> = fx
            .states
            .iter()
            .map(|s| serde_json::json!({"q": s.q, "v": s.v, "a": s.a}))
            .collect();
        let states_file = temp_file(
            &format!("{robot}_states.json"),
            &serde_json::to_string(&states).unwrap(),
        );
        let urdf = fixture(&format!("robots/{robot}.urdf"));
        let (code, stdout, stderr) = tandem(&[
            "dynamics",
            urdf.to_str().unwrap(),
            "--states",
            states_file.to_str().unwrap(),
            "--json",
        ]);
        assert_eq!(code, 0, "{stderr}");
        let out: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        assert_eq!(out["dof"], fx.dof);
        assert_eq!(out["joint_names"], serde_json::json!(fx.joint_names));
        let results = out["results"].as_array().unwrap();
        assert_eq!(results.len(), fx.states.len());
        for (r, s) in results.iter().zip(&fx.states) {
            assert_eq!(r["frame"]["name"], fx.frame_name.as_str());
            let pairs = [
                (flat(&r["tau"]), s.tau.clone()),
                (flat(&r["M"]), s.mass_matrix.concat()),
                (flat(&r["nle"]), s.nle.clone()),
                (flat(&r["g"]), s.g.clone()),
                (flat(&r["frame"]["position"]), s.frame_position.clone()),
                (flat(&r["frame"]["rotation"]), s.frame_rotation.concat()),
                (flat(&r["jacobian"]), s.jacobian.concat()),
            ];
            for (got, want) in pairs {
                assert_eq!(got.len(), want.len());
                for (g, w) in got.iter().zip(&want) {
                    assert!(close(*g, *w, 1e-9, 1e-12), "{robot}: {g} vs {w}");
                }
            }
        }
    }
}

#[test]
fn bad_inputs_exit_with_code_1_and_name_the_problem() {
    let urdf = fixture("robots/panda.urdf");
    let urdf = urdf.to_str().unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["dynamics".into(), "/no/such/robot.urdf".into()],
            "/no/such/robot.urdf",
        ),
        (
            vec![
                "dynamics".into(),
                urdf.into(),
                "--states".into(),
                temp_file("short.json", r#"[{"q": [0, 0, 0]}]"#)
                    .display()
                    .to_string(),
            ],
            "field 'q' has 3 values",
        ),
        (
            vec![
                "dynamics".into(),
                urdf.into(),
                "--states".into(),
                temp_file("bad.json", r#"[{"q": [0, 0, 0, 0, 0, 0, NaN]}]"#)
                    .display()
                    .to_string(),
            ],
            "bad.json:1:",
        ),
        (
            vec![
                "dynamics".into(),
                urdf.into(),
                "--frame".into(),
                "hand".into(),
            ],
            "no frame 'hand'",
        ),
        (
            vec![
                "dynamics".into(),
                temp_file("broken.urdf", "<robot name=\"x\"><link name=\"a\">")
                    .display()
                    .to_string(),
            ],
            "malformed URDF",
        ),
    ];
    for (args, needle) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, stderr) = tandem(&args);
        assert_eq!(code, 1, "{args:?}: {stderr}");
        assert!(
            stderr.contains(needle),
            "{args:?}: expected '{needle}' in: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
        // The same with --json prints a JSON error object on stdout.
        let mut with_json = args.clone();
        with_json.push("--json");
        let (code, stdout, _) = tandem(&with_json);
        assert_eq!(code, 1);
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        assert_eq!(v["status"], "error");
        assert!(v["message"].as_str().unwrap().contains(needle));
    }
}
