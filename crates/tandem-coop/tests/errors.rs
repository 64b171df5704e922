#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! Bad input is an error naming what is wrong; infeasible limits are an outcome naming where.

mod common;
use common::*;
use tandem_coop::*;

type Edit = Box<dyn Fn(String) -> String>;

fn scenario_with(edit: impl Fn(String) -> String) -> std::result::Result<CoopSystem, CoopError> {
    let text = std::fs::read_to_string(scenarios().join("moon_ahmad_5_1.toml")).unwrap();
    let text = edit(text);
    let spec = parse_scenario(&text, "edited.toml")?;
    spec.build(&scenarios())
}

#[test]
fn an_unreachable_grasp_names_the_arm_and_s() {
    let e =
        scenario_with(|t| t.replace("xyz = [0.7, 0.0, 0.0]", "xyz = [3.0, 0.0, 0.0]")).unwrap_err();
    println!("{e}");
    match &e {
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
    let CoopError::Ik { source, .. } = &e else {
        panic!("{e:?}");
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
            matches!(e, CoopError::InconsistentGrasp { .. }),
            "{what}: {e:?}"
        );
    }
}

#[test]
fn bad_values_and_unknown_fields_are_errors() {
    let e = scenario_with(|t| t.replace("mass = 2.0", "mass = -2.0")).unwrap_err();
    assert!(
        matches!(&e, CoopError::BadValue { what, .. } if what == "object.mass"),
        "{e}"
    );
    let e = scenario_with(|t| t.replace("mass = 2.0", "mas = 2.0")).unwrap_err();
    let CoopError::File { location, message } = &e else {
        panic!("{e:?}");
    };
    println!("{location}: {message}");
    assert!(location.starts_with("edited.toml:"), "{location}");
    let e = scenario_with(|t| {
        t.replace("torque_limits", "x").replace(
            "name = \"robot2\"\nmodel = \"moon_ahmad_3r.toml\"",
            "name = \"robot2\"\nmodel = \"moon_ahmad_3r.toml\"\ntorque_limits = [100.0, 80.0]",
        )
    })
    .unwrap_err();
    assert!(matches!(e, CoopError::Dimension { .. }), "{e}");
    let e =
        scenario_with(|t| t.replace("elbow = \"negative\"", "elbow = \"sideways\"")).unwrap_err();
    assert!(matches!(e, CoopError::BadValue { .. }), "{e}");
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
        let v = solve_json("heavy", &sys, &p, None, Timing::from_plans(&[&p])).unwrap();
        assert_eq!(v["status"], "infeasible");
        assert!(v["arm"].as_str().unwrap().starts_with("robot"));
        assert!(v["joint"].as_str().unwrap().starts_with("joint"));
        assert!(v["gridpoint"].as_u64().is_some());
    }
}
