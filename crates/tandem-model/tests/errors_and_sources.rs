//! Bad input gives errors that name what is wrong; inline chains convert motor-side data.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use tandem_model::*;

fn urdf_with(joint_type: &str, inertia: &str, mass: &str) -> String {
    format!(
        r#"<robot name="r">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="{mass}"/>
      <inertia {inertia}/>
    </inertial>
  </link>
  <joint name="j1" type="{joint_type}">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
</robot>"#
    )
}

const GOOD_INERTIA: &str = r#"ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0""#;

fn message(e: ModelError) -> String {
    e.to_string()
}

#[test]
fn a_valid_urdf_loads() {
    let m = model_from_urdf_str(&urdf_with("revolute", GOOD_INERTIA, "1")).unwrap();
    assert_eq!(m.dof(), 1);
    assert_eq!(m.joint(0).limits.effort, 10.0);
}

#[test]
fn missing_urdf_file_names_the_path() {
    let e = model_from_urdf_file("/nonexistent/robot.urdf").unwrap_err();
    let m = message(e);
    assert!(m.contains("/nonexistent/robot.urdf"), "{m}");
}

#[test]
fn malformed_urdf_is_an_error() {
    let e = model_from_urdf_str("<robot name=\"r\"><link name=\"a\">").unwrap_err();
    assert!(matches!(e, ModelError::UrdfSyntax { .. }), "{e}");
    let missing_mass = urdf_with("revolute", GOOD_INERTIA, "1").replace("<mass value=\"1\"/>", "");
    let m = message(model_from_urdf_str(&missing_mass).unwrap_err());
    assert!(m.contains("mass"), "{m}");
}

#[test]
fn unsupported_joint_kinds_name_the_joint() {
    for kind in ["floating", "planar"] {
        let e = model_from_urdf_str(&urdf_with(kind, GOOD_INERTIA, "1")).unwrap_err();
        assert_eq!(
            e,
            ModelError::UnsupportedJoint {
                joint: "j1".into(),
                kind: kind.into()
            }
        );
    }
}

#[test]
fn bad_inertias_name_the_link() {
    let negative_mass =
        model_from_urdf_str(&urdf_with("revolute", GOOD_INERTIA, "-1")).unwrap_err();
    assert!(
        matches!(&negative_mass, ModelError::BadInertia { link, reason } if link == "arm" && reason.contains("negative")),
        "{negative_mass}"
    );
    let not_psd = r#"ixx="0.1" iyy="-0.1" izz="0.1" ixy="0" ixz="0" iyz="0""#;
    let e = model_from_urdf_str(&urdf_with("revolute", not_psd, "1")).unwrap_err();
    assert!(
        matches!(&e, ModelError::BadInertia { link, reason } if link == "arm" && reason.contains("positive semi-definite")),
        "{e}"
    );
    let triangle = r#"ixx="0.1" iyy="0.1" izz="0.5" ixy="0" ixz="0" iyz="0""#;
    let e = model_from_urdf_str(&urdf_with("revolute", triangle, "1")).unwrap_err();
    assert!(
        matches!(&e, ModelError::BadInertia { reason, .. } if reason.contains("triangle")),
        "{e}"
    );
}

#[test]
fn broken_trees_are_errors() {
    let two_roots = r#"<robot name="r"><link name="a"/><link name="b"/></robot>"#;
    let e = model_from_urdf_str(two_roots).unwrap_err();
    assert!(message(e).contains("several root links: a, b"));
    let unknown = urdf_with("revolute", GOOD_INERTIA, "1")
        .replace("<child link=\"arm\"/>", "<child link=\"nope\"/>");
    let m = message(model_from_urdf_str(&unknown).unwrap_err());
    assert!(m.contains("'nope'"), "{m}");
}

#[test]
fn vectors_of_wrong_length_or_non_finite_are_errors() {
    let m = model_from_urdf_str(&urdf_with("revolute", GOOD_INERTIA, "1")).unwrap();
    let mut d = m.create_data();
    let e = rnea(&m, &mut d, &[0.0, 1.0], &[0.0], &[0.0]).unwrap_err();
    assert_eq!(
        e,
        ModelError::DimensionMismatch {
            what: "q",
            expected: 1,
            got: 2
        }
    );
    let e = rnea(&m, &mut d, &[0.0], &[f64::NAN], &[0.0]).unwrap_err();
    let text = message(e);
    assert!(
        text.contains("v[0]") && text.contains("j1") && text.contains("NaN"),
        "{text}"
    );
    let e = crba(&m, &mut d, &[f64::INFINITY]).unwrap_err();
    assert!(matches!(e, ModelError::NonFinite { what: "q", .. }));
    let e = frame_jacobian(&m, &mut d, &[0.0], FrameId(99)).unwrap_err();
    assert!(matches!(e, ModelError::UnknownFrame { .. }));
    let other = model_from_toml_str("name = \"empty\"").unwrap();
    let mut wrong = other.create_data();
    let e = rnea(&m, &mut wrong, &[0.0], &[0.0], &[0.0]).unwrap_err();
    assert!(matches!(e, ModelError::DataMismatch { .. }));
}

#[test]
fn model_files_report_line_and_column() {
    let text = "name = \"x\"\n[[joint]]\nname = \"j\"\ntype = \"revolute\"\nmasss = 3\nlink = { name = \"l\" }\n";
    let e = model_from_toml_str(text).unwrap_err();
    let m = message(e);
    assert!(m.contains("<string>:5:1") && m.contains("masss"), "{m}");
    let e = model_from_toml_str(
        "name = \"x\"\n[[joint]]\nname = \"j\"\ntype = \"ball\"\nlink = { name = \"l\" }\n",
    )
    .unwrap_err();
    assert!(message(e).contains("ball"));
}

#[test]
fn zero_axis_and_bad_limits_name_the_joint() {
    let e = model_from_toml_str(
        "name = \"x\"\n[[joint]]\nname = \"j\"\ntype = \"revolute\"\naxis = [0, 0, 0]\nlink = { name = \"l\" }\n",
    )
    .unwrap_err();
    assert!(
        matches!(&e, ModelError::BadJoint { joint, .. } if joint == "j"),
        "{e}"
    );
    let e = model_from_toml_str(
        "name = \"x\"\n[[joint]]\nname = \"j\"\ntype = \"revolute\"\nlimits = { velocity = -1 }\nlink = { name = \"l\" }\n",
    )
    .unwrap_err();
    assert!(message(e).contains("velocity limit -1"));
}

#[test]
fn lead_screw_adds_reflected_inertia_and_converts_motor_limits() {
    // Jouaneh et al.'s table x axis: 200 kg, screw 3.5e-4 kg m^2, pitch 0.0254 m, motor 3 N m, 2000 r/min.
    let m = model_from_toml_str(
        r#"
        name = "table"
        gravity = [0, 0, -9.81]
        [[joint]]
        name = "x"
        type = "prismatic"
        axis = [1, 0, 0]
        link = { name = "carriage", mass = 200.0 }
        [joint.actuator]
        lead_screw = { pitch = 0.0254, inertia = 3.5e-4 }
        motor_torque_limit = 3.0
        motor_speed_limit_rpm = 2000.0
        motor_viscous_friction = 0.01
        torque_speed = { kind = "linear", fraction_at_velocity_limit = 0.5 }
        "#,
    )
    .unwrap();
    let ratio = 2.0 * std::f64::consts::PI / 0.0254;
    let mut d = m.create_data();
    let mass = crba(&m, &mut d, &[0.0]).unwrap()[(0, 0)];
    assert!((mass - (200.0 + 3.5e-4 * ratio * ratio)).abs() < 1e-9);
    let j = m.joint(0);
    assert!((j.limits.effort - 3.0 * ratio).abs() < 1e-9);
    let v_max = 2000.0 / 60.0 * 0.0254;
    assert!((j.limits.velocity - v_max).abs() < 1e-12);
    assert!((j.actuator.viscous_friction - 0.01 * ratio * ratio).abs() < 1e-9);
    let (lo, hi) = m.torque_bounds(0, v_max);
    assert!((hi - 0.5 * j.limits.effort).abs() < 1e-9 && (lo + hi).abs() < 1e-9);
    // The accelerating force includes the reflected inertia.
    let tau = rnea(&m, &mut d, &[0.0], &[0.0], &[1.0]).unwrap()[0];
    assert!((tau - mass).abs() < 1e-9);
}

#[test]
fn planar_chain_shorthand_places_joints_and_tips() {
    // Moon & Ahmad's 3R arm: lengths 1, 1, 0.1; masses 5, 4, 0.5; solid cylinders r = 0.1.
    let m = model_from_toml_str(
        r#"
        name = "arm3r"
        gravity = [0, -9.81, 0]
        [[joint]]
        name = "q1"
        type = "revolute"
        link = { name = "l1", length = 1.0, mass = 5.0, inertia = { solid_cylinder = { radius = 0.1 } } }
        [[joint]]
        name = "q2"
        type = "revolute"
        link = { name = "l2", length = 1.0, mass = 4.0, inertia = { solid_cylinder = { radius = 0.1 } } }
        [[joint]]
        name = "q3"
        type = "revolute"
        link = { name = "l3", length = 0.1, mass = 0.5, inertia = { solid_cylinder = { radius = 0.1 } } }
        "#,
    )
    .unwrap();
    let mut d = m.create_data();
    let tip = m.frame_id("l3_tip").unwrap();
    let q = [0.3, -0.7, 0.4];
    let x = frame_placement(&m, &mut d, &q, tip).unwrap();
    let (a1, a2, a3) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
    let want = [
        a1.cos() + a2.cos() + 0.1 * a3.cos(),
        a1.sin() + a2.sin() + 0.1 * a3.sin(),
    ];
    assert!(
        (x.pos.x - want[0]).abs() < 1e-14
            && (x.pos.y - want[1]).abs() < 1e-14
            && x.pos.z.abs() < 1e-14
    );
    // Static gravity torque at the stretched-out pose: sum of m g x_com about joint 1.
    let g = gravity_torques(&m, &mut d, &[0.0, 0.0, 0.0]).unwrap()[0];
    let want = 9.81 * (5.0 * 0.5 + 4.0 * 1.5 + 0.5 * 2.05);
    assert!((g - want).abs() < 1e-10, "{g} vs {want}");
    // Link 1's inertia about joint 1: m (3 r^2 + l^2) / 12 + m (l/2)^2 plus the outer links.
    let mm = crba(&m, &mut d, &[0.0, 0.0, 0.0]).unwrap()[(2, 2)];
    let i3 = 0.5 * (3.0 * 0.01 + 0.01) / 12.0 + 0.5 * 0.05 * 0.05;
    assert!((mm - i3).abs() < 1e-12);
}

#[test]
fn unknown_model_file_extension_is_an_error() {
    let e = model_from_file("robot.stl").unwrap_err();
    assert!(message(e).contains("unknown model file type"));
}

#[test]
fn actuators_and_limits_can_be_replaced() {
    let m = model_from_urdf_str(&urdf_with("revolute", GOOD_INERTIA, "1")).unwrap();
    let mut act = m.joint(0).actuator;
    act.gear_ratio = 10.0;
    act.rotor_inertia = 0.01;
    let m2 = m.clone().with_actuators(&[act]).unwrap();
    let (mut d, mut d2) = (m.create_data(), m2.create_data());
    let mm = crba(&m, &mut d, &[0.3]).unwrap()[(0, 0)];
    let mm2 = crba(&m2, &mut d2, &[0.3]).unwrap()[(0, 0)];
    assert!((mm2 - mm - 1.0).abs() < 1e-12);
    act.viscous_friction = -1.0;
    assert!(m.clone().with_actuators(&[act]).is_err());
    assert!(m.clone().with_actuators(&[]).is_err());
    let mut limits = m.joint(0).limits;
    limits.velocity = 0.5;
    assert_eq!(
        m.clone()
            .with_limits(&[limits])
            .unwrap()
            .joint(0)
            .limits
            .velocity,
        0.5
    );
    limits.velocity = -0.5;
    assert!(m.with_limits(&[limits]).is_err());
}
