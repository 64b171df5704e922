#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! Cooperative scenario files: bad input is an error naming what is wrong (tandem-coop's error
//! inside, where it refused the system); infeasible limits are an outcome naming where.

use std::path::PathBuf;
use tandem_coop::*;
use tandem_scenario::{ScenarioError, ScenarioFile, SourceFile, Spec};

type Edit = Box<dyn Fn(String) -> String>;

fn scenarios() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// The system of `moon_ahmad_5_1.toml` edited by `edit`, read as `scenarios/edited.toml`.
fn scenario_with(
    edit: impl Fn(String) -> String,
) -> std::result::Result<CoopSystem, ScenarioError> {
    let text = std::fs::read_to_string(scenarios().join("moon_ahmad_5_1.toml")).unwrap();
    let file = ScenarioFile::parse(SourceFile::new(
        &scenarios().join("edited.toml"),
        edit(text),
    ))?;
    let Spec::Coop(spec) = &file.spec else {
        panic!("not a cooperative scenario");
    };
    spec.system(&file.source)
}

/// tandem-coop's error inside a scenario error.
fn coop(e: ScenarioError) -> CoopError {
    match e {
        ScenarioError::Coop { source, .. } => source,
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_unreachable_grasp_names_the_arm_and_s() {
    let e =
        scenario_with(|t| t.replace("xyz = [0.7, 0.0, 0.0]", "xyz = [3.0, 0.0, 0.0]")).unwrap_err();
    println!("{e}");
    assert!(e.to_string().contains("edited.toml: arm 'robot2'"), "{e}");
    match &coop(e) {
        CoopError::Ik { arm, source } => {
            assert_eq!(arm, "robot2");
            assert!(matches!(source, tandem_path::PathError::Unreachable { s, .. } if *s == 0.0));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_object_path_leaving_the_workspace_names_the_first_s() {
    let e = scenario_with(|t| t.replace("[0.65, 1.4, 0.0]", "[0.65, 2.6, 0.0]")).unwrap_err();
    println!("{e}");
    let CoopError::Ik { source, .. } = &coop(e) else {
        panic!("not an IK error");
    };
    let tandem_path::PathError::Unreachable { s, .. } = source else {
        panic!("{source:?}");
    };
    // The wrist leaves the 2 m reach part of the way along.
    assert!(*s > 0.3 && *s < 1.0, "{s}");
}

#[test]
fn inconsistent_grasps_are_errors() {
    let cases: Vec<(&str, Edit)> = vec![
        (
            "grasp of an unknown arm",
            Box::new(|t| t.replacen("arm = \"robot2\"", "arm = \"robot3\"", 1)),
        ),
        (
            "two grasps for one arm",
            Box::new(|t| t.replacen("arm = \"robot2\"", "arm = \"robot1\"", 1)),
        ),
        (
            "both grasps at one point",
            Box::new(|t| t.replace("point = [0.15, 0.0, 0.0]", "point = [-0.15, 0.0, 0.0]")),
        ),
        (
            "a grasp frame that is not the tip of link 3",
            Box::new(|t| {
                t.replacen(
                    "grasp_frame = \"link3_tip\"",
                    "grasp_frame = \"link2_tip\"",
                    1,
                )
            }),
        ),
        (
            "specified internal forces that do not cancel",
            Box::new(|t| {
                t.replace(
                    "model = \"zero\"                     # zero | specified | free",
                    "model = \"specified\"\nspecified = [[1, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0]]",
                )
            }),
        ),
        (
            "shares with a soft point contact",
            Box::new(|t| t.replacen("contact = \"rigid\"", "contact = \"soft_point\"", 1)),
        ),
    ];
    for (what, edit) in cases {
        let e = scenario_with(edit).unwrap_err();
        println!("{what}: {e}");
        assert!(
            matches!(coop(e), CoopError::InconsistentGrasp { .. }),
            "{what}"
        );
    }
}

#[test]
fn bad_values_and_unknown_fields_are_errors() {
    let e = scenario_with(|t| t.replace("mass = 2.0", "mass = -2.0")).unwrap_err();
    // At the line of the mass (line 10 of the file).
    assert!(e.to_string().contains("edited.toml:10:"), "{e}");
    assert!(matches!(coop(e), CoopError::BadValue { what, .. } if what == "object.mass"),);
    let e = scenario_with(|t| t.replace("mass = 2.0", "mas = 2.0")).unwrap_err();
    let ScenarioError::Input(message) = &e else {
        panic!("{e:?}");
    };
    println!("{message}");
    assert!(
        message.contains("edited.toml:10:")
            && message.contains("object.mas: unknown field 'mas' (did you mean 'mass'?)"),
        "{message}"
    );
    let e = scenario_with(|t| {
        t.replace("torque_limits", "x").replace(
            "name = \"robot2\"\nmodel = \"moon_ahmad_3r.toml\"",
            "name = \"robot2\"\nmodel = \"moon_ahmad_3r.toml\"\ntorque_limits = [100.0, 80.0]",
        )
    })
    .unwrap_err();
    // At the line of the limits just written.
    assert!(
        e.to_string().contains("edited.toml:30:")
            && e.to_string()
                .contains("arm 'robot2'.torque_limits has 2 entries"),
        "{e}"
    );
    assert!(matches!(coop(e), CoopError::Dimension { .. }));
    let e =
        scenario_with(|t| t.replace("elbow = \"negative\"", "elbow = \"sideways\"")).unwrap_err();
    assert!(
        matches!(&e, ScenarioError::Input(m) if m.contains("edited.toml:25:") && m.contains("arm[0].ik.elbow = \"sideways\"")),
        "{e}"
    );
}

#[test]
fn infeasible_limits_name_the_gridpoint_arm_and_joint() {
    let sys = scenario_with(|t| t.replace("mass = 2.0", "mass = 40.0")).unwrap();
    for m in [
        CoopMethod::LppRa,
        CoopMethod::LppNi,
        CoopMethod::Old,
        CoopMethod::OldNi,
    ] {
        let p = plan(&sys, m, &PlanSettings::default()).unwrap();
        let tandem_topp::Outcome::Infeasible(inf) = &p.outcome else {
            panic!("{m:?} solved a 40 kg bar");
        };
        println!("{}: {}", m.name(), inf.message);
        assert!(inf.gridpoint.is_some());
        let c = inf.constraint.as_deref().unwrap_or_default();
        assert!(
            c.starts_with("arm[robot") && c.contains("joint_torque[joint"),
            "{m:?}: {c}"
        );
    }
}

/// A polyline's blend reads in the form of every path (`blend = { kind, radius }`) and in the
/// older flat form of cooperative files (`blend = "circular"` with `radius` beside it); both
/// give the same system. A radius given twice, or without a blend, is refused.
#[test]
fn object_path_blends_read_in_both_forms() {
    let polyline = |blend: &str| {
        let blend = blend.to_string();
        move |t: String| {
            t.replace(
                "shape = \"line\"                     # p(s) = p0 + s (p1 - p0)\npoints = [[0.35, 1.0, 0.0], [0.65, 1.4, 0.0]]",
                &format!("shape = \"polyline\"\npoints = [[0.35, 1.0, 0.0], [0.5, 1.1, 0.0], [0.65, 1.4, 0.0]]\n{blend}"),
            )
        }
    };
    let table = scenario_with(polyline("blend = { kind = \"circular\", radius = 0.02 }")).unwrap();
    let flat = scenario_with(polyline("blend = \"circular\"\nradius = 0.02")).unwrap();
    let sharp = scenario_with(polyline("blend = \"sharp\"")).unwrap();
    let q = |sys: &CoopSystem, s: f64| {
        let n = sys.arms[0].model.dof();
        let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        tandem_path::Path::eval(sys.paths[0].as_ref(), s, &mut q, &mut dq, &mut ddq);
        q
    };
    for s in [0.3, 0.5, 0.7] {
        assert_eq!(q(&table, s), q(&flat, s), "s = {s}");
    }
    // The blend changes the path near the corner (s = 0.5 is on the blend arc or close).
    assert_ne!(q(&table, 0.5), q(&sharp, 0.5));
    for (blend, expect) in [
        (
            "blend = { kind = \"circular\", radius = 0.02 }\nradius = 0.02",
            "object.path.radius is given twice",
        ),
        (
            "radius = 0.02",
            "object.path.radius is given without a blend",
        ),
        (
            "blend = \"circular\"",
            "object.path.blend: write { kind = \"sharp\" }",
        ),
        (
            "blend = \"round\"",
            "object.path.blend = \"round\": unknown value 'round'",
        ),
    ] {
        let e = scenario_with(polyline(blend)).unwrap_err().to_string();
        assert!(
            e.contains("edited.toml:") && e.contains(expect),
            "{blend}: {e}"
        );
    }
}
