#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! Robot-and-table scenario files: bad input names the field and its place; every bundled
//! scenario builds.

use std::path::{Path, PathBuf};
use tandem_scenario::{Overrides, Scenario, ScenarioError, ScenarioFile, SourceFile};
use tandem_table::{SplitGrid, TableError, TorqueLaw};

fn scenario_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

const GOOD: &str = r#"
[robot]
model = "jouaneh_robot.toml"
[table]
model = "jouaneh_table.toml"
[path]
shape = "line"
points = [[0.60, -0.15, 0.80], [0.90, 0.15, 0.80]]
"#;

fn parse(text: &str) -> Result<Box<tandem_scenario::table::TableScenario>, ScenarioError> {
    let source = SourceFile::new(&scenario_file("virtual.toml"), text);
    match ScenarioFile::parse(source)?.build(&Overrides::default())? {
        Scenario::Table(t) => Ok(t),
        _ => panic!("not a robot-and-table scenario"),
    }
}

#[test]
fn scenario_errors_name_the_field_and_place() {
    assert!(parse(GOOD).is_ok());
    let e = parse(&GOOD.replace("shape = \"line\"", "shape = \"line\"\nshpae = 3")).unwrap_err();
    let m = e.to_string();
    assert!(m.contains("virtual.toml:8:") && m.contains("shpae"), "{m}");
    let e = parse(&GOOD.replace("\"line\"", "\"lnie\"")).unwrap_err();
    assert!(
        e.to_string().contains("path.shape") && e.to_string().contains("line"),
        "{e}"
    );
    let e = parse(&format!("{GOOD}[limits]\ntorque_speed = \"linear\"\n")).unwrap_err();
    assert!(e.to_string().contains("limits.torque_speed"), "{e}");
    let e = parse(&format!(
        "{GOOD}[split]\na = {{ from = 0, to = 1, step = -0.1 }}\n"
    ))
    .unwrap_err();
    assert!(e.to_string().contains("step"), "{e}");
    let e = parse(&format!("{GOOD}[split]\nsharpness = [500]\n")).unwrap_err();
    assert!(e.to_string().contains("sharp corner"), "{e}");
    let e = parse(&GOOD.replace("jouaneh_table.toml", "missing_table.toml")).unwrap_err();
    assert!(e.to_string().contains("missing_table.toml"), "{e}");
    let e = parse(&GOOD.replace("jouaneh_table.toml", "jouaneh_robot.toml")).unwrap_err();
    assert!(
        matches!(
            e,
            ScenarioError::Table {
                source: TableError::Device { .. },
                ..
            }
        ),
        "{e}"
    );
    let e = parse(&format!("{GOOD}[planner]\ngridpoints = 0\n")).unwrap_err();
    assert!(e.to_string().contains("gridpoints"), "{e}");
    let e = parse(&format!("{GOOD}[planner]\nmethod = \"ra\"\n")).unwrap_err();
    assert!(e.to_string().contains("planner.method"), "{e}");
    let e = parse(&format!("{GOOD}[planner.dp]\ntime_weight = -1.0\n")).unwrap_err();
    assert!(e.to_string().contains("time_weight"), "{e}");
}

/// Fields of the shared sections that a robot and a table does not use are refused at their
/// line, naming the field and what the section takes instead.
#[test]
fn shared_fields_a_table_does_not_use_are_refused_where_written() {
    let e = parse(&GOOD.replace(
        "[robot]\nmodel = \"jouaneh_robot.toml\"",
        "[robot]\nmodel = \"jouaneh_robot.toml\"\ngravity = [0.0, 0.0, -9.81]",
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("virtual.toml:4:") && e.contains("robot.gravity does not apply"),
        "{e}"
    );
    for (extra, field) in [
        ("[limits]\nacceleration = 3.0\n", "limits.acceleration"),
        ("[planner]\nstages = 10\n", "planner.stages"),
        (
            "[output]\nparameterization = \"smooth\"\n",
            "output.parameterization",
        ),
        ("[limits]\nvelocity = { scale = 0.5 }\n", "limits.velocity"),
    ] {
        let text = format!("{GOOD}{extra}");
        let line = text.lines().count();
        let e = parse(&text).unwrap_err().to_string();
        assert!(
            e.contains(&format!("virtual.toml:{line}:")) && e.contains(field),
            "{extra}: {e}"
        );
    }
}

/// `output.dt` sets the time step of the best plan's `trajectory.csv`, as for one arm.
#[test]
fn output_dt_applies_to_a_table() {
    let text = format!("{GOOD}[output]\ndt = 0.01\n");
    parse(&text).unwrap_or_else(|e| panic!("{e}"));
    let e = parse(&format!("{GOOD}[output]\ndt = -1.0\n")).unwrap_err();
    assert!(e.to_string().contains("output.dt"), "{e}");
}

#[test]
fn every_bundled_scenario_builds() {
    const SCENARIOS: [&str; 6] = [
        "jouaneh_line_constant.toml",
        "jouaneh_line_variable.toml",
        "jouaneh_line_time_energy.toml",
        "jouaneh_corner30.toml",
        "jouaneh_corner60.toml",
        "jouaneh_corner90.toml",
    ];
    let table = |name: &str| match Scenario::load(scenario_file(name)).unwrap() {
        Scenario::Table(t) => t,
        _ => panic!("{name} is not a robot-and-table scenario"),
    };
    for name in SCENARIOS {
        let plan = table(name).plan;
        assert_eq!(plan.name, name.trim_end_matches(".toml"));
        assert_eq!(plan.study.settings.stages, 30);
        if name.starts_with("jouaneh_line_") {
            assert_eq!(plan.grid, SplitGrid::uniform(11), "{name}");
        }
        if name.starts_with("jouaneh_corner") {
            assert_eq!(plan.sharp_corner.as_ref().unwrap().1.len(), 6, "{name}");
        }
    }
    let constant = table("jouaneh_line_constant.toml").plan;
    assert_eq!(
        constant.study.system.limits().torque_law,
        TorqueLaw::Constant
    );
    let variable = table("jouaneh_line_variable.toml").plan;
    assert_eq!(variable.study.system.limits().torque_law, TorqueLaw::Model);
}

#[test]
fn certify_is_on_by_default_and_switched_by_the_scenario_or_the_flag() {
    let text = std::fs::read_to_string(scenario_file("jouaneh_line_constant.toml")).unwrap();
    assert!(parse(&text).unwrap().plan.certify);
    let off = text.replacen("[planner]\n", "[planner]\ncertify = false\n", 1);
    assert_ne!(off, text, "the scenario has a [planner] section");
    assert!(!parse(&off).unwrap().plan.certify);
    let source = SourceFile::new(&scenario_file("virtual.toml"), &text);
    let over = Overrides {
        certify: Some(false),
        ..Overrides::default()
    };
    let Scenario::Table(s) = ScenarioFile::parse(source).unwrap().build(&over).unwrap() else {
        panic!("not a table scenario");
    };
    assert!(!s.plan.certify);
}
