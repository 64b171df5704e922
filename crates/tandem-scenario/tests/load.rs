#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! `Scenario::load` and `Scenario::plan`: from a file of each kind to its plan, and the
//! settings the command line replaces.

use std::path::{Path, PathBuf};
use tandem_scenario::{Overrides, Plan, Scenario, ScenarioFile, ScenarioKind, Spec};

fn file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(name)
}

#[test]
fn a_single_arm_scenario_loads_and_plans() {
    let over = Overrides {
        gridpoints: Some(50),
        ..Overrides::default()
    };
    let s = Scenario::load_with(file("scenarios/panda_quickstart.toml"), &over).unwrap();
    assert_eq!(s.name(), "panda_quickstart");
    let Scenario::SingleArm(arm) = &s else {
        panic!("not a single arm");
    };
    assert_eq!(arm.arm.model.dof(), 7);
    assert_eq!(arm.planner.method, tandem_topp::Method::Ra);
    let folder = s.output().folder.clone().unwrap();
    assert!(
        folder.ends_with("tandem-out/panda_quickstart"),
        "{folder:?}"
    );
    let Plan::SingleArm(plan) = s.plan().unwrap() else {
        panic!("not a single arm's plan");
    };
    assert_eq!(plan.grid.stages(), 50);
    let p = plan.run.outcome.profile().unwrap();
    assert_eq!(p.u.len(), 50);
    assert!(
        p.duration() > 0.1 && p.duration() < 100.0,
        "{}",
        p.duration()
    );
}

#[test]
fn a_benchmark_problem_file_loads_as_a_single_arm() {
    let over = Overrides {
        gridpoints: Some(40),
        method: Some("ni".into()),
        ..Overrides::default()
    };
    let s = Scenario::load_with(file("bench/problems/a_panda_va.json"), &over);
    let Ok(Scenario::SingleArm(arm)) = s else {
        panic!("not a single arm");
    };
    assert_eq!(arm.planner.method, tandem_topp::Method::Ni);
    // Problem files write results only where the command line says.
    assert_eq!(arm.output.folder, None);
}

#[test]
fn each_kind_is_told_by_its_sections() {
    for (name, kind) in [
        (
            "scenarios/panda_cartesian_line.toml",
            ScenarioKind::SingleArm,
        ),
        ("scenarios/moon_ahmad_5_2.toml", ScenarioKind::Cooperative),
        (
            "scenarios/jouaneh_corner60.toml",
            ScenarioKind::RobotAndTable,
        ),
    ] {
        let f = ScenarioFile::read(file(name)).unwrap();
        assert_eq!(tandem_scenario::kind_of(&f.source.text), kind, "{name}");
        let parsed = match f.spec {
            Spec::SingleArm(_) => ScenarioKind::SingleArm,
            Spec::Coop(_) => ScenarioKind::Cooperative,
            Spec::Table(_) => ScenarioKind::RobotAndTable,
            _ => panic!("a new kind"),
        };
        assert_eq!(parsed, kind, "{name}");
    }
    assert!(tandem_scenario::is_model_file(
        &std::fs::read_to_string(file("scenarios/jouaneh_robot.toml")).unwrap()
    ));
}

#[test]
fn a_cooperative_scenario_takes_the_command_line_planner_and_stages() {
    let over = Overrides {
        method: Some("old".into()),
        gridpoints: Some(40),
        out: Some(PathBuf::from("elsewhere")),
        no_plots: true,
        certify: None,
    };
    let s = Scenario::load_with(file("scenarios/moon_ahmad_5_1.toml"), &over).unwrap();
    let Scenario::Coop(c) = &s else {
        panic!("not cooperative");
    };
    assert_eq!(c.method, tandem_coop::CoopMethod::Old);
    assert_eq!(c.settings.stages, 40);
    assert_eq!(c.output.folder, Some(PathBuf::from("elsewhere")));
    assert!(c.output.plots.is_empty());
    let Plan::Coop(p) = s.plan().unwrap() else {
        panic!("not a cooperative plan");
    };
    // Moon & Ahmad's 339 ms, within 2 % on this coarser grid.
    let duration = p.certified.plan.duration;
    assert!((duration - 0.339).abs() < 0.02 * 0.339, "{duration}");
    // A planner of another kind of system is refused, naming the kind it plans.
    let over = Overrides {
        method: Some("dp".into()),
        ..Overrides::default()
    };
    let e = Scenario::load_with(file("scenarios/moon_ahmad_5_1.toml"), &over)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("--method dp: planner 'dp' plans a single arm"),
        "{e}"
    );
}

/// A single arm's `[path.blend]` also reads as the kind alone, the form of cooperative files.
#[test]
fn a_blend_reads_as_a_table_or_as_its_kind() {
    let f = ScenarioFile::read(file("scenarios/panda_cartesian_line.toml")).unwrap();
    let Spec::SingleArm(spec) = &f.spec else {
        panic!("not a single arm");
    };
    let blend = spec
        .path
        .as_ref()
        .unwrap()
        .get_ref()
        .blend
        .as_ref()
        .unwrap();
    assert_eq!(
        blend.get_ref().corner_blend("path.blend"),
        Ok(tandem_path::CornerBlend::Clothoid { sharpness: 400.0 })
    );
    let text = f.source.text.replace(
        "blend = { kind = \"clothoid\", sharpness = 400.0 }",
        "blend = \"sharp\"",
    );
    assert!(text.contains("blend = \"sharp\""));
    let f = ScenarioFile::parse(tandem_scenario::SourceFile::new(&f.source.file, text)).unwrap();
    let Spec::SingleArm(spec) = &f.spec else {
        panic!("not a single arm");
    };
    let blend = spec
        .path
        .as_ref()
        .unwrap()
        .get_ref()
        .blend
        .as_ref()
        .unwrap();
    assert_eq!(
        blend.get_ref().corner_blend("path.blend"),
        Ok(tandem_path::CornerBlend::Sharp)
    );
}
