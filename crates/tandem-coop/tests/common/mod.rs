#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs, dead_code)]
use std::path::PathBuf;
use tandem_coop::*;

pub fn scenarios() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// The name and system of a bundled cooperative scenario (read by tandem-scenario).
pub fn load(name: &str) -> (String, CoopSystem) {
    let (source, spec) = spec(name);
    let name = source.name(spec.name.as_deref());
    let sys = spec.system(&source).unwrap();
    (name, sys)
}

/// A bundled cooperative scenario file as written, to edit before building it with
/// `spec.system(&source)`.
pub fn spec(name: &str) -> (tandem_scenario::SourceFile, tandem_scenario::coop::CoopFile) {
    let file = tandem_scenario::ScenarioFile::read(scenarios().join(name)).unwrap();
    match file.spec {
        tandem_scenario::Spec::Coop(spec) => (file.source, *spec),
        _ => panic!("{name} is not a cooperative scenario"),
    }
}

pub fn solve(sys: &CoopSystem, m: CoopMethod) -> CoopPlan {
    let p = plan(sys, m, &PlanSettings::default()).unwrap();
    assert!(p.profile().is_some(), "{m:?}: {:?}", p.outcome);
    p
}

use nalgebra::{Matrix3, Rotation3, Vector3};
use std::sync::Arc;
use tandem_model::{Transform, frame_placement, model_from_file};
use tandem_path::{Line, NumericIkOptions, Orientation, PosePath};

/// Two Panda arms facing each other hold a 1 kg box between their hands (rigid grasps, or soft
/// point contacts); the box moves 0.14 m and turns 0.25 rad about the vertical.
pub fn panda_pair(contacts: [Contact; 2], forces: ForceModel, turn: f64) -> CoopSystem {
    panda_pair_builder(contacts, forces, turn).build().unwrap()
}

/// The builder of [`panda_pair`].
pub fn panda_pair_builder(
    contacts: [Contact; 2],
    forces: ForceModel,
    turn: f64,
) -> CoopSystemBuilder {
    let urdf = scenarios().join("../robots/panda.urdf");
    let q0 = vec![0.1, -0.3, 0.1, -2.2, 0.1, 2.0, 0.8];
    let m1 = model_from_file(&urdf).unwrap();
    let base2 = Transform::from_xyz_rpy([1.244, 0.0, 0.0], [0.0, 0.0, std::f64::consts::PI]);
    let m2 = model_from_file(&urdf).unwrap().with_base_pose(&base2);
    let tcp = |m: &tandem_model::Model| {
        let f = m.frame_id("panda_hand_tcp").unwrap();
        let mut d = m.create_data();
        frame_placement(m, &mut d, &q0, f).unwrap()
    };
    let (t1, t2) = (tcp(&m1), tcp(&m2));
    let mid = 0.5 * (t1.pos + t2.pos);
    let obj = Object {
        mass: 1.0,
        com: Vector3::zeros(),
        inertia: Matrix3::from_diagonal(&Vector3::new(0.012, 0.004, 0.014)),
    };
    let line = Line::new(mid, mid + Vector3::new(0.1, 0.05, 0.08)).unwrap();
    let orientation = Orientation::Slerp {
        from: Rotation3::identity(),
        to: Rotation3::from_axis_angle(&Vector3::z_axis(), turn),
    };
    let pose = PosePath::new(Arc::new(line), orientation).unwrap();
    let mut b = CoopSystemBuilder::new(obj, pose);
    let ik = ArmIk::Numeric {
        start: q0.clone(),
        options: NumericIkOptions::default(),
    };
    b.arm(Arm::new("panda1", m1, "panda_hand_tcp", ik.clone()).unwrap());
    b.arm(Arm::new("panda2", m2, "panda_hand_tcp", ik).unwrap());
    for (i, t) in [t1, t2].iter().enumerate() {
        b.grasp(Grasp {
            arm: i,
            point: t.pos - mid,
            rotation: t.rot,
            contact: contacts[i],
        });
    }
    b.forces(forces);
    b
}
