//! Inverse kinematics: round trips (forward kinematics of the lifted path against the Cartesian
//! path, through tandem-model) for Moon & Ahmad's planar arms, Jouaneh et al.'s yaw-pitch-pitch arm, the
//! Panda and the UR5; derivatives against finite differences; the null-space rule; errors.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::f64::consts::PI;
use std::sync::Arc;
use tandem_model::{
    Model, frame_jacobian, frame_jacobian_dot_times_v, frame_placement, model_from_urdf_file,
};
use tandem_path::*;

/// Three numbers, each uniform in `[-m, m)` for its `m` of `max`, drawn in order.
fn uniform3(r: &mut rand_chacha::ChaCha8Rng, max: [f64; 3]) -> [f64; 3] {
    max.map(|m| uniform(r, -m, m))
}

/// Random parameters plus all knots: where the round trip is checked.
fn check_points(lifted: &LiftedPath, count: usize, seed: u64) -> Vec<f64> {
    let mut r = rng(seed);
    let mut s: Vec<f64> = (0..count).map(|_| uniform(&mut r, 0.0, 1.0)).collect();
    s.extend_from_slice(lifted.knots());
    s
}

/// Moon & Ahmad's object path and robot i's grasp point and link-3 angle (docs/coop.md).
fn seed000_robot(i: usize) -> (Planar3R, Arc<dyn CartesianPath>, f64) {
    let object = Line::new(Vector3::new(0.35, 1.0, 0.0), Vector3::new(0.65, 1.4, 0.0)).unwrap();
    let pose = PosePath::new(
        Arc::new(object),
        Orientation::Planar(AnglePath::Constant(0.0)),
    )
    .unwrap();
    let (base, elbow, offset, angle) = if i == 1 {
        ([0.0, 0.0], Elbow::Negative, -0.15, 0.0)
    } else {
        ([0.7, 0.0], Elbow::Positive, 0.15, PI)
    };
    let grasp = OffsetPointPath::new(pose, Vector3::new(offset, 0.0, 0.0)).unwrap();
    (
        Planar3R::new(base, [1.0, 1.0, 0.1], elbow).unwrap(),
        Arc::new(grasp),
        angle,
    )
}

#[test]
fn planar_3r_closed_form_matches_tandem_model() {
    let mut r = rng(20);
    for i in [1, 2] {
        let (arm, _, _) = seed000_robot(i);
        let model = arm.chain_spec("arm").build().unwrap();
        let tip = model.frame_id("link3_tip").unwrap();
        let mut data = model.create_data();
        for _ in 0..cases(20) {
            let q = uniform3(&mut r, [3.0, 3.0, 3.0]);
            let v = uniform3(&mut r, [2.0; 3]);
            let x = frame_placement(&model, &mut data, &q, tip).unwrap();
            let f = arm.forward(&q);
            assert!((x.pos - Vector3::new(f[0], f[1], 0.0)).norm() < 1e-14);
            let phi = x.rot[(1, 0)].atan2(x.rot[(0, 0)]);
            assert!(((phi - f[2] + PI).rem_euclid(2.0 * PI) - PI).abs() < 1e-13);
            let j = frame_jacobian(&model, &mut data, &q, tip).unwrap().clone();
            let ja = arm.jacobian(&q);
            for c in 0..3 {
                for (ra, rm) in [(0, 0), (1, 1), (2, 5)] {
                    assert!((ja[(ra, c)] - j[(rm, c)]).abs() < 1e-13);
                }
            }
            let a = frame_jacobian_dot_times_v(&model, &mut data, &q, &v, tip).unwrap();
            let aa = arm.jacobian_dot_times_v(&q, &v);
            assert!(
                (aa.x - a[0]).abs() < 1e-12 && (aa.y - a[1]).abs() < 1e-12 && a[5].abs() < 1e-12
            );
            // Inverse of forward on the arm's branch.
            let sol = arm.inverse(f[0], f[1], f[2]).unwrap();
            let back = arm.forward(&sol);
            assert!((back[0] - f[0]).hypot(back[1] - f[1]) < 1e-12);
            assert_eq!(sol[1] < 0.0, arm.elbow() == Elbow::Negative);
        }
    }
}

#[test]
fn seed000_arms_follow_the_bar_path_to_1e10() {
    for i in [1, 2] {
        let (arm, grasp, angle) = seed000_robot(i);
        let ik = arm.ik(grasp.clone(), AnglePath::Constant(angle)).unwrap();
        let lifted = lift(&ik, &[0.0, 0.0, 0.0], &LiftOptions::default()).unwrap();
        let rep = lifted.report();
        eprintln!("Moon & Ahmad robot {i}: {rep:?}");
        let model = arm.chain_spec("arm").build().unwrap();
        let tip = model.frame_id("link3_tip").unwrap();
        let mut data = model.create_data();
        let mut worst: f64 = 0.0;
        for s in check_points(&lifted, 2000, i as u64) {
            let (q, _, _) = eval(&lifted, s);
            let x = frame_placement(&model, &mut data, &q, tip).unwrap();
            let g = grasp.eval(s).p;
            let phi = x.rot[(1, 0)].atan2(x.rot[(0, 0)]);
            let dphi = (phi - angle + PI).rem_euclid(2.0 * PI) - PI;
            let err = (x.pos - g).norm().max(dphi.abs());
            worst = worst.max(err);
            if i == 1 {
                assert!(q[1] < 0.0, "robot 1 elbow q2 < 0");
            } else {
                assert!(q[1] > 0.0, "robot 2 elbow q2 > 0");
            }
        }
        eprintln!("robot {i}: max |FK(IK(s)) - path| = {worst:.2e}");
        assert!(worst < 1e-10, "robot {i}: {worst:e}");
        assert!(rep.max_midpoint_residual < 1e-10);
        // q' and q'' against finite differences of the lifted path, across knots.
        for &s in lifted.knots().iter().skip(1).take(50) {
            if s < 1.0 {
                // A small step: across a knot q''' jumps, which a central difference of q''
                // sees as an O(h) error.
                assert!(path_fd_error(&lifted, s, 1e-7) < 1e-6, "fd at knot {s}");
            }
        }
        // Exactness on a planner's grid.
        let grid: Vec<f64> = (0..=100).map(|k| k as f64 / 100.0).collect();
        let mut exact = PathSamples::new(3);
        lift_on_grid(&ik, &lifted, &grid, &LiftOptions::default(), &mut exact).unwrap();
        for (k, &s) in grid.iter().enumerate() {
            let f = arm.forward(&[exact.q(k)[0], exact.q(k)[1], exact.q(k)[2]]);
            let g = grasp.eval(s).p;
            assert!((f[0] - g.x).hypot(f[1] - g.y) < 1e-14);
            let (q, dq, ddq) = eval(&lifted, s);
            assert_close("grid q", exact.q(k), &q, 1e-10);
            assert_close("grid dq", exact.dq(k), &dq, 1e-8);
            assert_close("grid ddq", exact.ddq(k), &ddq, 1e-6);
        }
    }
}

#[test]
fn ypp_conventions_match_its_chain_spec() {
    let arm = YawPitchPitch::seed002();
    let model = arm.chain_spec("ypp").build().unwrap();
    let tip = model.frame_id("forearm_tip").unwrap();
    let mut data = model.create_data();
    let mut r = rng(21);
    for _ in 0..cases(20) {
        let q = uniform3(&mut r, [3.0, 1.5, 3.0]);
        let v = uniform3(&mut r, [2.0; 3]);
        let x = frame_placement(&model, &mut data, &q, tip).unwrap();
        assert!((x.pos - arm.forward(&q)).norm() < 1e-14);
        let j = frame_jacobian(&model, &mut data, &q, tip)
            .unwrap()
            .fixed_rows::<3>(0)
            .into_owned();
        let ja: Matrix3<f64> = arm.jacobian(&q);
        assert!((j - ja).norm() < 1e-13);
        let a = frame_jacobian_dot_times_v(&model, &mut data, &q, &v, tip).unwrap();
        assert!((a.fixed_rows::<3>(0) - arm.jacobian_dot_times_v(&q, &v)).norm() < 1e-12);
        let sol = arm.inverse(&arm.forward(&q)).unwrap();
        assert!((arm.forward(&sol) - arm.forward(&q)).norm() < 1e-12);
        assert!(sol[2] <= 0.0, "elbow up: q3 <= 0");
    }
    // Zero configuration: arm straight along +x at the shoulder height; positive q2 raises it.
    assert!((arm.forward(&[0.0, 0.0, 0.0]) - Vector3::new(1.35, 0.0, 0.74)).norm() < 1e-15);
    assert!(arm.forward(&[0.0, 0.1, 0.0]).z > 0.74);
    assert!(arm.forward(&[0.3, 0.0, 0.0]).y > 0.0);
}

#[test]
fn ypp_follows_seed002_line_and_split_paths() {
    let arm = YawPitchPitch::seed002();
    let model = arm.chain_spec("ypp").build().unwrap();
    let tip = model.frame_id("forearm_tip").unwrap();
    let mut data = model.create_data();
    let relative: Arc<dyn CartesianPath> = Arc::new(
        Line::new(
            Vector3::new(0.60, -0.15, 0.80),
            Vector3::new(0.90, 0.15, 0.80),
        )
        .unwrap(),
    );
    for (a, b) in [(1.0, 1.0), (0.7, 0.6), (0.0, 0.3)] {
        let split = SplitMotion::constant(relative.clone(), a, b).unwrap();
        let robot: Arc<dyn CartesianPath> = Arc::new(split.robot_path());
        let table = split.table_path();
        let ik = arm.ik(robot.clone());
        let lifted = lift(&ik, &[0.0; 3], &LiftOptions::default()).unwrap();
        let mut worst: f64 = 0.0;
        for s in check_points(&lifted, 1000, 3) {
            let (q, _, _) = eval(&lifted, s);
            let x = frame_placement(&model, &mut data, &q, tip).unwrap();
            worst = worst.max((x.pos - robot.eval(s).p).norm());
            assert!(q[2] < 0.0, "elbow up");
            // Robot minus table is the relative path in x and y.
            let (t, _, _) = eval(&table, s);
            let rel = relative.eval(s).p;
            let rp = robot.eval(s).p;
            assert!((rp.x - t[0] - rel.x).abs() < 1e-15 && (rp.y - t[1] - rel.y).abs() < 1e-15);
        }
        eprintln!(
            "Jouaneh, Dornfeld & Tomizuka split ({a}, {b}): max |FK(IK(s)) - path| = {worst:.2e}, {:?}",
            lifted.report()
        );
        assert!(worst < 1e-10);
        for s in smooth_parameters(&[], 20, 1e-5, 4) {
            assert!(path_fd_error(&table, s, 1e-5) < 1e-8);
            assert!(cartesian_fd_error(&robot, s, 1e-5) < 1e-8);
        }
        assert_eq!(
            eval(&table, 0.0).0,
            vec![0.0, 0.0],
            "both devices start at the path start"
        );
    }
}

#[test]
fn varying_split_matches_finite_differences() {
    let v = [
        Vector3::new(0.6, -0.15, 0.8),
        Vector3::new(0.75, 0.0, 0.8),
        Vector3::new(0.6, 0.15, 0.8),
    ];
    let corner: Arc<dyn CartesianPath> =
        Arc::new(Polyline::new(&v, CornerBlend::Clothoid { sharpness: 981.0 }).unwrap());
    let a = SplitFraction::Function(Arc::new(|s: f64| (0.5 + 0.2 * s * s, 0.4 * s, 0.4)));
    let b = SplitFraction::Path(Arc::new(
        CubicSpline::natural(&uniform_knots(3), &[[0.2], [0.8], [0.5]]).unwrap(),
    ));
    let split = SplitMotion::new(corner, a, b).unwrap();
    let (robot, table) = (split.robot_path(), split.table_path());
    for s in smooth_parameters(&[0.5], 30, 1e-6, 9) {
        assert!(path_fd_error(&table, s, 1e-6) < 1e-6, "table at {s}");
        assert!(cartesian_fd_error(&robot, s, 1e-6) < 1e-6, "robot at {s}");
    }
}

fn fixture_model(name: &str) -> Model {
    model_from_urdf_file(fixtures_dir().join(format!("robots/{name}.urdf"))).unwrap()
}

/// Round trip for a numerical lifting: tool placement along the lifted path against the task.
fn numeric_round_trip(ik: &NumericIk, lifted: &LiftedPath, seed: u64) -> f64 {
    let mut data = ik.model().create_data();
    let mut worst: f64 = 0.0;
    for s in check_points(lifted, 1000, seed) {
        let (q, _, _) = eval(lifted, s);
        let x = ik.tool_placement(&mut data, &q).unwrap();
        let err = match ik.task() {
            IkTask::Position(p) => (x.pos - p.eval(s).p).norm(),
            IkTask::Pose(p) => {
                let t = p.eval(s);
                let w = rotation_log(&(t.orientation.rot * x.rot.transpose())).norm();
                (x.pos - t.position.p).norm().max(w)
            }
        };
        worst = worst.max(err);
    }
    worst
}

/// The round trip of a numerical lifting within 1e-10 (seed `seed`), then its rates (seed
/// `seed + 1`); `what` names the case.
fn check_numeric_lifting(what: &str, ik: &NumericIk, lifted: &LiftedPath, seed: u64) {
    let worst = numeric_round_trip(ik, lifted, seed);
    eprintln!(
        "{what}: max |FK(IK(s)) - path| = {worst:.2e}, {:?}",
        lifted.report()
    );
    assert!(worst < 1e-10, "{what}: {worst:e}");
    check_rates_along(ik, lifted, seed + 1);
}

/// The minimum-norm rule along the lifted path: q' = J^+ x' at q(s), and q'' its derivative.
fn check_rates_along(ik: &NumericIk, lifted: &LiftedPath, seed: u64) {
    let mut ws = ik.workspace();
    let n = ik.dof();
    let h = 1e-5;
    for s in smooth_parameters(&lifted.breakpoints(), 20, h, seed) {
        let (q, dq, ddq) = eval(lifted, s);
        let mut v = vec![0.0; n];
        ik.velocity(&mut ws, s, false, &q, &mut v).unwrap();
        assert_close("q' = J^+ x' along the lifted path", &dq, &v, 1e-8);
        let (qp, _, _) = eval(lifted, s + h);
        let (qm, _, _) = eval(lifted, s - h);
        let (mut vp, mut vm) = (vec![0.0; n], vec![0.0; n]);
        ik.velocity(&mut ws, s + h, false, &qp, &mut vp).unwrap();
        ik.velocity(&mut ws, s - h, false, &qm, &mut vm).unwrap();
        let fd: Vec<f64> = vp
            .iter()
            .zip(&vm)
            .map(|(a, b)| (a - b) / (2.0 * h))
            .collect();
        let scale = ddq.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        for j in 0..n {
            assert!(
                (fd[j] - ddq[j]).abs() < 1e-6 * scale,
                "q''[{j}] at {s}: {} vs fd {}",
                ddq[j],
                fd[j]
            );
        }
        assert!(path_fd_error(lifted, s, h) < 1e-6);
    }
}

#[test]
fn jacobian_derivative_matches_model_and_finite_differences() {
    let mut r = rng(22);
    for name in ["panda", "ur5"] {
        let model = fixture_model(name);
        let frame = model.last_body_frame().unwrap();
        let mut data = model.create_data();
        let n = model.dof();
        for _ in 0..cases(20) {
            let q: Vec<f64> = (0..n).map(|_| uniform(&mut r, -2.0, 2.0)).collect();
            let v: Vec<f64> = (0..n).map(|_| uniform(&mut r, -2.0, 2.0)).collect();
            let mut jd = nalgebra::Matrix6xX::zeros(n);
            frame_jacobian_derivative(&model, &mut data, &q, &v, frame, &mut jd).unwrap();
            let a = frame_jacobian_dot_times_v(&model, &mut data, &q, &v, frame).unwrap();
            let jdv = &jd * nalgebra::DVector::from_column_slice(&v);
            for k in 0..6 {
                assert!(
                    (jdv[k] - a[k]).abs() < 1e-11,
                    "{name}: (J' v)[{k}] {} vs {}",
                    jdv[k],
                    a[k]
                );
            }
            let h = 1e-6;
            let qp: Vec<f64> = q.iter().zip(&v).map(|(x, d)| x + h * d).collect();
            let qm: Vec<f64> = q.iter().zip(&v).map(|(x, d)| x - h * d).collect();
            let jp = frame_jacobian(&model, &mut data, &qp, frame)
                .unwrap()
                .clone();
            let jm = frame_jacobian(&model, &mut data, &qm, frame)
                .unwrap()
                .clone();
            let fd = (jp - jm) / (2.0 * h);
            assert!((fd - &jd).amax() < 1e-7, "{name}: J' vs finite differences");
        }
    }
}

#[test]
fn panda_follows_pose_and_position_paths() {
    let model = fixture_model("panda");
    let frame = model.frame_id("panda_link7").unwrap();
    let start = [0.1, -0.3, 0.1, -2.2, 0.1, 2.0, 0.8];
    let mut data = model.create_data();
    let x0 = frame_placement(&model, &mut data, &start, frame).unwrap();
    // Pose task: a line with a slerp of 0.4 rad (6 rows, one redundant joint).
    let line = Line::new(x0.pos, x0.pos + Vector3::new(0.15, 0.2, -0.1)).unwrap();
    let r0 = Rotation3::from_matrix_unchecked(x0.rot);
    let r1 = Rotation3::new(Vector3::new(0.2, -0.3, 0.1)) * r0;
    let pose = PosePath::new(Arc::new(line), Orientation::Slerp { from: r0, to: r1 }).unwrap();
    let ik = NumericIk::new(model.clone(), frame, IkTask::Pose(pose)).unwrap();
    let lifted = lift(&ik, &start, &LiftOptions::default()).unwrap();
    check_numeric_lifting("panda pose line", &ik, &lifted, 5);
    assert_close(
        "starts at the start configuration",
        &eval(&lifted, 0.0).0,
        &start,
        1e-9,
    );
    // Position task: an arc (3 rows, four redundant joints).
    let c = x0.pos + Vector3::new(0.0, 0.1, 0.0);
    let arc = CircularArc::new(c, x0.pos, Vector3::new(0.2, 0.1, 1.0), 1.5).unwrap();
    let ik = NumericIk::new(model, frame, IkTask::Position(Arc::new(arc))).unwrap();
    let lifted = lift(&ik, &start, &LiftOptions::default()).unwrap();
    check_numeric_lifting("panda position arc", &ik, &lifted, 7);
}

#[test]
fn ur5_follows_a_pose_line_and_a_cornered_path() {
    let model = fixture_model("ur5");
    let frame = model.frame_id("wrist_3_link").unwrap();
    let start = [0.3, -1.2, 1.5, -1.9, -1.4, 0.2];
    let mut data = model.create_data();
    let x0 = frame_placement(&model, &mut data, &start, frame).unwrap();
    let r0 = Rotation3::from_matrix_unchecked(x0.rot);
    let line = Line::new(x0.pos, x0.pos + Vector3::new(-0.1, 0.15, 0.1)).unwrap();
    let pose = PosePath::new(Arc::new(line), Orientation::Constant(r0)).unwrap();
    let ik = NumericIk::new(model.clone(), frame, IkTask::Pose(pose)).unwrap();
    let lifted = lift(&ik, &start, &LiftOptions::default()).unwrap();
    check_numeric_lifting("ur5 pose line", &ik, &lifted, 9);
    // A sharp-cornered polyline with a constant orientation: q' jumps at the corner.
    let v = [
        x0.pos,
        x0.pos + Vector3::new(0.1, 0.0, 0.0),
        x0.pos + Vector3::new(0.1, 0.1, 0.05),
    ];
    let poly = Polyline::sharp(&v).unwrap();
    let corner_s = poly.breakpoints()[0];
    let pose = PosePath::new(Arc::new(poly), Orientation::Constant(r0)).unwrap();
    let ik = NumericIk::new(model, frame, IkTask::Pose(pose)).unwrap();
    let lifted = lift(&ik, &start, &LiftOptions::default()).unwrap();
    assert_eq!(lifted.breakpoints(), vec![corner_s]);
    assert!(lifted.knots().contains(&corner_s));
    check_numeric_lifting("ur5 sharp corner", &ik, &lifted, 11);
    let n = 6;
    let (mut q, mut dl, mut al) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    lifted.eval_left(corner_s, &mut q, &mut dl, &mut al);
    let (_, dr, _) = eval(&lifted, corner_s);
    let jump = dl
        .iter()
        .zip(&dr)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(jump > 1e-2, "q' jumps at the corner ({jump})");
}

#[test]
fn lifting_reports_unreachable_targets_and_singularities_with_their_s() {
    // Planar robot 1 stretching out of reach: the wrist reaches 2.0 m at s* = (sqrt(3) - 0.4) / 2.
    let arm = Planar3R::new([0.0, 0.0], [1.0, 1.0, 0.1], Elbow::Negative).unwrap();
    let out = Line::new(Vector3::new(0.5, 1.0, 0.0), Vector3::new(2.5, 1.0, 0.0)).unwrap();
    let ik = arm.ik(Arc::new(out), AnglePath::Constant(0.0)).unwrap();
    let s_star = (3f64.sqrt() - 0.4) / 2.0;
    match lift(&ik, &[0.0; 3], &LiftOptions::default()) {
        Err(PathError::Unreachable { s, .. }) | Err(PathError::Singular { s, .. }) => {
            assert!(
                (s - s_star).abs() < 1e-6,
                "stopped at s = {s}, boundary at {s_star}"
            );
        }
        other => panic!("expected an out-of-reach error, got {other:?}"),
    }
    // Starting outside the workspace: the error is at s = 0.
    let far = Line::new(Vector3::new(3.0, 0.0, 0.0), Vector3::new(3.0, 1.0, 0.0)).unwrap();
    let ik = arm.ik(Arc::new(far), AnglePath::Constant(0.0)).unwrap();
    let e = lift(&ik, &[0.0; 3], &LiftOptions::default()).unwrap_err();
    assert!(
        matches!(e, PathError::Unreachable { s, .. } if s == 0.0),
        "{e}"
    );
    assert!(e.to_string().contains("reach"), "{e}");
    // The yaw-pitch-pitch arm passing through its yaw axis (shoulder singularity) at s = 0.5.
    let ypp = YawPitchPitch::seed002();
    let through = Line::new(Vector3::new(-0.3, 0.0, 1.2), Vector3::new(0.3, 0.0, 1.2)).unwrap();
    let e = lift(
        &ypp.ik(Arc::new(through)),
        &[PI, 0.0, 0.0],
        &LiftOptions::default(),
    )
    .unwrap_err();
    match &e {
        PathError::Singular {
            s,
            sigma_min,
            tolerance,
        } => {
            assert!((s - 0.5).abs() < 1e-5 && sigma_min < tolerance, "{e}");
        }
        other => panic!("expected a singularity, got {other:?}"),
    }
    assert!(e.to_string().contains("smallest singular value"));
    // The Panda asked to reach 2 m away.
    let model = fixture_model("panda");
    let frame = model.frame_id("panda_link7").unwrap();
    let start = [0.1, -0.3, 0.1, -2.2, 0.1, 2.0, 0.8];
    let mut data = model.create_data();
    let p0 = frame_placement(&model, &mut data, &start, frame)
        .unwrap()
        .pos;
    let away = Line::new(p0, p0 + Vector3::new(2.0, 0.0, 0.0)).unwrap();
    let opts = NumericIkOptions {
        check_joint_limits: false,
        ..NumericIkOptions::default()
    };
    let ik = NumericIk::new(model.clone(), frame, IkTask::Position(Arc::new(away)))
        .unwrap()
        .with_options(opts);
    match lift(&ik, &start, &LiftOptions::default()) {
        Err(PathError::Unreachable { s, .. })
        | Err(PathError::Singular { s, .. })
        | Err(PathError::LostPath { s, .. }) => {
            // The arm's reach is under 1 m: it fails well inside the path.
            assert!(s > 0.05 && s < 0.6, "failed at s = {s}");
        }
        other => panic!("expected an error, got {other:?}"),
    }
    // With joint limits checked, leaving them is reported with the joint.
    let ik = NumericIk::new(
        model,
        frame,
        IkTask::Position(Arc::new(
            Line::new(p0, p0 + Vector3::new(2.0, 0.0, 0.0)).unwrap(),
        )),
    )
    .unwrap();
    let e = lift(&ik, &start, &LiftOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            PathError::JointLimit { .. }
                | PathError::Singular { .. }
                | PathError::Unreachable { .. }
                | PathError::LostPath { .. }
        ),
        "{e}"
    );
}

#[test]
fn bad_ik_input_is_an_error() {
    let arm = Planar3R::new([0.0, 0.0], [1.0, 1.0, 0.1], Elbow::Negative).unwrap();
    let line =
        Arc::new(Line::new(Vector3::new(0.5, 1.0, 0.0), Vector3::new(0.6, 1.0, 0.0)).unwrap());
    let ik = arm.ik(line.clone(), AnglePath::Constant(0.0)).unwrap();
    assert!(matches!(
        lift(&ik, &[0.0; 2], &LiftOptions::default()),
        Err(PathError::LengthMismatch {
            what: "start",
            expected: 3,
            got: 2,
            ..
        })
    ));
    assert!(matches!(
        lift(&ik, &[0.0, f64::NAN, 0.0], &LiftOptions::default()),
        Err(PathError::NonFinite {
            what: "start",
            component: 1,
            ..
        })
    ));
    let opts = LiftOptions {
        samples: 1,
        ..LiftOptions::default()
    };
    assert!(matches!(
        lift(&ik, &[0.0; 3], &opts),
        Err(PathError::BadParameter {
            what: "samples",
            ..
        })
    ));
    let opts = LiftOptions {
        extra_knots: vec![0.5, 1.5],
        ..LiftOptions::default()
    };
    assert!(matches!(
        lift(&ik, &[0.0; 3], &opts),
        Err(PathError::BadParameter {
            what: "extra_knots",
            ..
        })
    ));
    assert!(Planar3R::new([0.0, 0.0], [1.0, 0.0, 0.1], Elbow::Negative).is_err());
    assert!(Planar3R::new([f64::NAN, 0.0], [1.0, 1.0, 0.1], Elbow::Negative).is_err());
    assert!(YawPitchPitch::new(Vector3::zeros(), 0.74, -0.55, 0.8, Elbow::Negative).is_err());
    assert!(
        arm.ik(
            line.clone(),
            AnglePath::Linear {
                from: 0.0,
                to: f64::NAN
            }
        )
        .is_err()
    );
    // A pose task (6 rows) on a 3-joint model.
    let model = arm.chain_spec("arm").build().unwrap();
    let tip = model.frame_id("link3_tip").unwrap();
    let pose = PosePath::new(line.clone(), Orientation::Constant(Rotation3::identity())).unwrap();
    assert!(matches!(
        NumericIk::new(model.clone(), tip, IkTask::Pose(pose)),
        Err(PathError::BadParameter {
            what: "task rows",
            ..
        })
    ));
    assert!(
        NumericIk::new(
            model.clone(),
            tandem_model::FrameId(999),
            IkTask::Position(line.clone())
        )
        .is_err()
    );
    // A planar arm cannot move its tip along z: a 3-D position task is singular everywhere.
    let ik = NumericIk::new(model, tip, IkTask::Position(line)).unwrap();
    assert!(matches!(
        lift(&ik, &[0.3, -1.0, 0.7], &LiftOptions::default()),
        Err(PathError::Singular { s, sigma_min, .. }) if s == 0.0 && sigma_min < 1e-12
    ));
    // Wrong-length start for a numerical solver; grid not increasing or outside [0, 1].
    let ypp = YawPitchPitch::seed002();
    let model = ypp.chain_spec("ypp").build().unwrap();
    let tip = model.frame_id("forearm_tip").unwrap();
    let q0 = [0.1, 0.2, -0.8];
    let p0 = ypp.forward(&q0);
    let line = Arc::new(Line::new(p0, p0 + Vector3::new(-0.1, -0.05, 0.05)).unwrap());
    let ik = NumericIk::new(model, tip, IkTask::Position(line)).unwrap();
    assert!(lift(&ik, &[0.0; 4], &LiftOptions::default()).is_err());
    let lifted = lift(&ik, &q0, &LiftOptions::default()).unwrap();
    let mut out = PathSamples::new(3);
    assert!(
        lift_on_grid(
            &ik,
            &lifted,
            &[0.0, 0.5, 0.4],
            &LiftOptions::default(),
            &mut out
        )
        .is_err()
    );
    assert!(lift_on_grid(&ik, &lifted, &[0.0, 1.5], &LiftOptions::default(), &mut out).is_err());
}

#[test]
fn extra_knots_make_the_lifted_path_exact_on_a_planner_grid() {
    let (arm, grasp, angle) = seed000_robot(1);
    let ik = arm.ik(grasp.clone(), AnglePath::Constant(angle)).unwrap();
    let grid: Vec<f64> = (0..=137).map(|k| k as f64 / 137.0).collect();
    let opts = LiftOptions {
        extra_knots: grid.clone(),
        samples: 11,
        ..LiftOptions::default()
    };
    let lifted = lift(&ik, &[0.0; 3], &opts).unwrap();
    for &s in &grid {
        assert!(lifted.knots().contains(&s), "grid point {s} is a knot");
    }
    let mut samples = PathSamples::new(3);
    lifted.eval_grid(&grid, &mut samples);
    for (k, &s) in grid.iter().enumerate() {
        let g = grasp.eval(s).p;
        let q = samples.q(k);
        let f = arm.forward(&[q[0], q[1], q[2]]);
        assert!(
            (f[0] - g.x).hypot(f[1] - g.y) < 1e-14,
            "exact at grid point {s}"
        );
    }
}
