//! Jouaneh et al.'s devices as model files: the robot's forward kinematics is the yaw-pitch-pitch
//! convention of `tandem_path::YawPitchPitch::seed002()` (and is recognized as such), Table I's
//! and Table II's drive data arrive on the joint side as the paper's figures, and the table's
//! axes are found whatever their order.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::*;
use nalgebra::Vector3;
use std::sync::Arc;
use tandem_model::{crba, frame_placement, model_from_toml_str};
use tandem_path::{Elbow, YawPitchPitch};
use tandem_table::{
    LimitSettings, RobotKinematics, RobotTable, Split, Study, TableError, TorqueLaw,
    detect_yaw_pitch_pitch, paths, table_axes, tool_frame,
};

#[test]
fn robot_model_has_the_analytic_kinematics() {
    let model = robot_model();
    let arm = YawPitchPitch::seed002();
    let tip = model.frame_id("forearm_tip").unwrap();
    let mut data = model.create_data();
    let mut worst: f64 = 0.0;
    for k in 0..200 {
        let t = k as f64;
        let q = [
            3.0 * (0.37 * t).sin(),
            1.5 * (0.91 * t + 0.3).sin(),
            2.9 * (1.73 * t + 1.0).sin(),
        ];
        let p = frame_placement(&model, &mut data, &q, tip).unwrap().pos;
        worst = worst.max((p - arm.forward(&q)).norm());
    }
    assert!(
        worst < 1e-14,
        "model FK differs from YawPitchPitch by {worst:e} m"
    );
    // The file follows chain_spec's joint layout exactly (axes and origins).
    let spec = arm.chain_spec("ypp");
    for (j, js) in spec.joints.iter().enumerate() {
        let body = &model.bodies()[j];
        assert_eq!(body.joint.name, js.name);
        assert!((body.joint.axis - Vector3::from(js.axis)).norm() < 1e-15);
        let o = js.origin.unwrap();
        assert!(
            (body.joint.origin.pos - Vector3::from(o.xyz)).norm() < 1e-15,
            "joint {j}"
        );
    }
    // Recognized from the model alone, with the Jouaneh, Dornfeld & Tomizuka dimensions.
    let found = detect_yaw_pitch_pitch(&model, tool_frame(&model, None).unwrap(), Elbow::Negative)
        .expect("a yaw-pitch-pitch arm");
    let (h, l2, l3) = found.lengths();
    assert!((h - 0.74).abs() < 1e-12 && (l2 - 0.55).abs() < 1e-12 && (l3 - 0.80).abs() < 1e-12);
    let sys = system(TorqueLaw::Model);
    assert!(matches!(
        sys.kinematics(),
        RobotKinematics::YawPitchPitch(_)
    ));
}

#[test]
fn robot_drives_have_table_one_limits() {
    let m = robot_model();
    let ratio = [130.0, 128.0, 100.0];
    let motor_torque = [6.0, 3.0, 3.0];
    let w_motor = 2000.0 * 2.0 * std::f64::consts::PI / 60.0;
    let paper_speed = [1.611, 1.636, 2.094];
    for j in 0..3 {
        let l = m.joint(j).limits;
        assert!(
            (l.effort - ratio[j] * motor_torque[j]).abs() < 1e-9,
            "joint {j} effort"
        );
        assert!(
            (l.velocity - w_motor / ratio[j]).abs() < 1e-12,
            "joint {j} speed"
        );
        assert!(
            (l.velocity - paper_speed[j]).abs() < 5e-4,
            "joint {j}: {}",
            l.velocity
        );
        // Half the stall torque at the speed limit (Figure 11).
        let (lo, hi) = m.torque_bounds(j, l.velocity);
        assert!((hi - 0.5 * l.effort).abs() < 1e-9 && (lo + hi).abs() < 1e-9);
    }
    // The 12 kg wrist and payload at the end of link 3: the gravity torque of the shoulder with
    // the arm horizontal is g (30 * 0.275 + 24 * (0.55 + 0.4) + 12 * 1.35).
    let mut data = m.create_data();
    let g = tandem_model::gravity_torques(&m, &mut data, &[0.0, 0.0, 0.0]).unwrap();
    let expected = 9.81 * (30.0 * 0.275 + 24.0 * 0.95 + 12.0 * 1.35);
    assert!(
        (g[1] - expected).abs() < 1e-9,
        "shoulder gravity {} vs {expected}",
        g[1]
    );
}

#[test]
fn table_axes_have_table_two_data() {
    let m = table_model();
    assert_eq!(table_axes(&m).unwrap(), [0, 1]);
    let ratio = 2.0 * std::f64::consts::PI / 0.0254;
    let reflected = 3.5e-4 * ratio * ratio;
    let mut data = m.create_data();
    let mass = crba(&m, &mut data, &[0.0, 0.0]).unwrap();
    assert!(
        (mass[(0, 0)] - (200.0 + reflected)).abs() < 1e-9,
        "x: {}",
        mass[(0, 0)]
    );
    assert!(
        (mass[(1, 1)] - (100.0 + reflected)).abs() < 1e-9,
        "y: {}",
        mass[(1, 1)]
    );
    for j in 0..2 {
        let joint = m.joint(j);
        assert!((joint.limits.effort - 3.0 * ratio).abs() < 1e-9);
        assert!((joint.limits.velocity - 2000.0 / 60.0 * 0.0254).abs() < 1e-12);
        assert!((joint.actuator.viscous_friction - 0.01 * ratio * ratio).abs() < 1e-9);
    }
}

const SWAPPED_TABLE: &str = r#"
name = "swapped"
[[joint]]
name = "y"
type = "prismatic"
axis = [0, 1, 0]
limits = { velocity = 0.8, effort = 700.0 }
link = { name = "lower", mass = 100.0 }
[[joint]]
name = "x"
type = "prismatic"
axis = [1, 0, 0]
limits = { velocity = 0.8, effort = 700.0 }
link = { name = "upper", mass = 50.0 }
"#;

#[test]
fn a_table_whose_first_joint_is_y_gets_its_coordinates_in_its_order() {
    let swapped = Arc::new(model_from_toml_str(SWAPPED_TABLE).unwrap());
    assert_eq!(table_axes(&swapped).unwrap(), [1, 0]);
    let sys = RobotTable::from_models(robot_model(), None, None, swapped, LimitSettings::default())
        .unwrap();
    let line: Arc<dyn tandem_path::CartesianPath> = Arc::new(paths::paper_line().unwrap());
    let split = Split::constant(0.3, 0.6);
    let motion = tandem_table::DeviceMotion::split(line.clone(), &split).unwrap();
    let grid: Vec<f64> = (0..=10).map(|k| k as f64 / 10.0).collect();
    let sp = sys.problem(&motion, &grid).unwrap().unwrap();
    assert_eq!(
        sp.problem.joint_names[3..],
        ["table.y".to_string(), "table.x".to_string()]
    );
    let (mut q, mut d, mut dd) = ([0.0; 5], [0.0; 5], [0.0; 5]);
    let (mut t, mut td, mut tdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    for &s in &grid {
        sp.problem.path.eval(s, &mut q, &mut d, &mut dd);
        motion.table.eval(s, &mut t, &mut td, &mut tdd);
        // Model joint 0 (y) gets the y displacement, joint 1 (x) the x displacement.
        assert_eq!([q[3], q[4]], [t[1], t[0]]);
        assert_eq!([d[3], d[4]], [td[1], td[0]]);
    }
    // And the plan uses them: a solved split.
    let study = Study::new(sys, line, Default::default()).unwrap();
    assert!(study.evaluate(&split).unwrap().is_solved());
}

#[test]
fn tables_that_are_not_two_axes_along_x_and_y_are_refused() {
    let tilted =
        model_from_toml_str(&SWAPPED_TABLE.replace("axis = [0, 1, 0]", "axis = [0, 1, 1]"))
            .unwrap();
    let e = table_axes(&tilted).unwrap_err();
    assert!(
        matches!(e, TableError::Device { .. }) && e.to_string().contains("+x and +y"),
        "{e}"
    );
    let three = model_from_toml_str(&format!(
        "{SWAPPED_TABLE}\n[[joint]]\nname = \"z\"\ntype = \"prismatic\"\naxis = [0, 0, 1]\nlink = {{ name = \"top\" }}\n"
    ))
    .unwrap();
    assert!(
        table_axes(&three)
            .unwrap_err()
            .to_string()
            .contains("3 movable joints")
    );
    let rotary = model_from_toml_str(&SWAPPED_TABLE.replace(
        "type = \"prismatic\"\naxis = [1, 0, 0]",
        "type = \"revolute\"\naxis = [1, 0, 0]",
    ))
    .unwrap();
    assert!(
        table_axes(&rotary)
            .unwrap_err()
            .to_string()
            .contains("not prismatic")
    );
}

#[test]
fn a_robot_that_is_not_yaw_pitch_pitch_uses_numerical_ik() {
    // The same arm with the shoulder axis flipped (+y): its forward kinematics differs from the
    // yaw-pitch-pitch convention, so the closed form must not be used; numerical IK follows
    // the path from a start configuration on the right branch and gives the same plan.
    let text = std::fs::read_to_string(scenario_file("jouaneh_robot.toml")).unwrap();
    let flipped = text.replacen("axis = [0, -1, 0]", "axis = [0, 1, 0]", 1);
    let model = Arc::new(model_from_toml_str(&flipped).unwrap());
    let frame = tool_frame(&model, None).unwrap();
    assert!(detect_yaw_pitch_pitch(&model, frame, Elbow::Negative).is_none());
    // The start: the closed-form solution at the path start, with the shoulder angle negated.
    let arm = YawPitchPitch::seed002();
    let q0 = arm.inverse(&Vector3::from(paths::LINE_START)).unwrap();
    let start = [q0[0], -q0[1], q0[2]];
    let sys = RobotTable::from_models(
        model,
        None,
        Some(&start),
        table_model(),
        LimitSettings::default(),
    )
    .unwrap();
    assert!(matches!(sys.kinematics(), RobotKinematics::Numeric { .. }));
    let numeric = Study::new(
        sys,
        Arc::new(paths::paper_line().unwrap()),
        Default::default(),
    )
    .unwrap();
    let closed = line_study(TorqueLaw::Model);
    let split = Split::constant(0.7, 0.6);
    let (tn, tc) = (
        numeric.evaluate(&split).unwrap().duration.unwrap(),
        closed.evaluate(&split).unwrap().duration.unwrap(),
    );
    // The lifted path is exact at the gridpoints; the DP's lattice is the same: equal times.
    assert!(
        (tn - tc).abs() < 1e-6 * tc,
        "numerical IK {tn} s, closed form {tc} s"
    );
}
