//! Optimal-control scenarios: the bundled Korayem et al. files build the paper's task (two
//! links, one mode each when flexible, motor lines on the joint speeds, the four weights), and
//! bad values are errors at their line naming the field.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::path::{Path, PathBuf};
use tandem_ocp::ocp::EndCondition;
use tandem_scenario::{Overrides, Scenario, ScenarioError, ScenarioFile, SourceFile};

fn scenario_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

fn build(text: &str) -> Result<Scenario, ScenarioError> {
    ScenarioFile::parse(SourceFile::new(Path::new("ocp.toml"), text))?.build(&Overrides::default())
}

#[test]
fn the_bundled_scenarios_build_the_papers_task() {
    for (name, modes) in [("korayem_flexible.toml", 2), ("korayem_rigid.toml", 0)] {
        let Scenario::Ocp(s) = Scenario::load(scenario_file(name)).unwrap() else {
            panic!("{name} is not an optimal-control scenario");
        };
        let task = &s.task;
        let arm = &task.system.arm;
        assert_eq!((arm.n_links(), arm.n_modes()), (2, modes), "{name}");
        let na = arm.n_arm();
        assert_eq!(task.joint_speed_weights, vec![0.1, 1.0, 10.0, 100.0]);
        assert_eq!(task.control_weight, vec![0.1, 0.1]);
        assert_eq!(task.t_final, 2.0);
        // Motor lines on the joint speeds: U+ = 10 - (10 / 3.5) qdot.
        let mut x = vec![0.0; 2 * na];
        x[na] = 1.0;
        let (lo, hi) = task.bounds.at(0, &x);
        assert!((hi - (10.0 - 10.0 / 3.5)).abs() < 1e-12 && (lo + 10.0 + 10.0 / 3.5).abs() < 1e-12);
        let EndCondition::Fixed(th1) = task.boundary.start[0] else {
            panic!("fixed start");
        };
        assert!((th1 - 90f64.to_radians()).abs() < 1e-15);
        assert_eq!(task.boundary.end.len(), 2 * na);
        assert!((arm.spec().payload.mass - 1.0).abs() < 1e-15);
        assert_eq!(s.payload.is_some(), name == "korayem_rigid.toml");
    }
}

#[test]
fn bad_values_name_their_field_and_line() {
    let good = std::fs::read_to_string(scenario_file("korayem_rigid.toml")).unwrap();
    for (from, to, expect) in [
        (
            "control_weight = [0.1, 0.1]",
            "control_weight = [0.1, -1.0]",
            "ocp.toml:49:24: cost.control_weight[1] = -1",
        ),
        (
            "payload_mass = 1.0 ",
            "payload_mass = -1.0 ",
            "arm.payload_mass = -1: must be >= 0 (kg)",
        ),
        (
            "kind = \"line\"",
            "kind = \"lines\"",
            "base.kind = 'lines': expected \"line\"",
        ),
        (
            "stall_torque = [10.0, 10.0]",
            "stall_torque = [10.0]",
            "motors.stall_torque has 1 values; the arm has 2 joints",
        ),
        (
            "end_deg = [30.0, 60.0]",
            "end_deg = [30.0, 200.0]",
            "joint 2 at 200.0000 deg is outside its range",
        ),
        (
            "joint_speed_weight = [0.1, 1.0, 10.0, 100.0]",
            "joint_speed_weight = []",
            "cost.joint_speed_weight is empty",
        ),
        (
            "heading0 = 0.0",
            "heading0 = 0.0\npoints = [[0.0, 0.0]]",
            "base.points does not apply to base.kind = \"line\"",
        ),
        (
            "tolerance = 1e-3 ",
            "tolerances = 1e-3 ",
            "unknown field 'tolerances' (did you mean 'tolerance'?)",
        ),
    ] {
        assert_eq!(good.matches(from).count(), 1, "{from}");
        let e = match build(&good.replacen(from, to, 1)) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("{to}: accepted"),
        };
        assert!(e.contains(expect), "{to}: {e}");
    }
}

#[test]
fn method_and_gridpoints_do_not_apply() {
    let text = std::fs::read_to_string(scenario_file("korayem_rigid.toml")).unwrap();
    let file = ScenarioFile::parse(SourceFile::new(Path::new("ocp.toml"), text)).unwrap();
    let over = Overrides {
        method: Some("ra".into()),
        ..Overrides::default()
    };
    let e = file.build(&over).err().unwrap().to_string();
    assert!(
        e.contains("--method does not apply to optimal control"),
        "{e}"
    );
}
