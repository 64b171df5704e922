//! Agreement with Pinocchio 4.1.0 on the shared dynamics fixtures (Panda and UR5, 12 states
//! each): tau, M, nle, g, frame placement and Jacobian to 1e-9 relative, 1e-12 absolute floor.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use tandem_fixtures::{close, dynamics_fixture, fixture};
use tandem_model::*;

const REL: f64 = 1e-9;
const ABS: f64 = 1e-12;

fn assert_vec(what: &str, robot: &str, k: usize, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{robot} state {k}: {what} length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            close(*g, *w, REL, ABS),
            "{robot} state {k}: {what}[{i}] = {g:.17e}, Pinocchio {w:.17e}, diff {:.3e}",
            g - w
        );
    }
}

fn check_robot(robot: &str) {
    let fx = dynamics_fixture(robot);
    let model = model_from_urdf_file(fixture(&format!("robots/{robot}.urdf"))).unwrap();
    assert_eq!(model.dof(), fx.dof);
    assert_eq!(model.joint_names(), fx.joint_names);
    let frame = model.last_body_frame().unwrap();
    assert_eq!(model.frame(frame).unwrap().name, fx.frame_name);
    assert_eq!(model.frame_id(&fx.frame_name).unwrap(), frame);
    let mut data = model.create_data();
    let n = model.dof();
    let mut worst = 0.0f64;
    for (k, s) in fx.states.iter().enumerate() {
        let tau = rnea(&model, &mut data, &s.q, &s.v, &s.a).unwrap().to_vec();
        assert_vec("tau", robot, k, &tau, &s.tau);
        let m = crba(&model, &mut data, &s.q).unwrap().clone();
        for i in 0..n {
            let row: Vec<f64> = (0..n).map(|j| m[(i, j)]).collect();
            assert_vec(&format!("M[{i}]"), robot, k, &row, &s.mass_matrix[i]);
        }
        let nle = nonlinear_effects(&model, &mut data, &s.q, &s.v)
            .unwrap()
            .to_vec();
        assert_vec("nle", robot, k, &nle, &s.nle);
        let g = gravity_torques(&model, &mut data, &s.q).unwrap().to_vec();
        assert_vec("g", robot, k, &g, &s.g);
        let x = frame_placement(&model, &mut data, &s.q, frame).unwrap();
        assert_vec(
            "frame_position",
            robot,
            k,
            x.pos.as_slice(),
            &s.frame_position,
        );
        for i in 0..3 {
            let row: Vec<f64> = (0..3).map(|j| x.rot[(i, j)]).collect();
            assert_vec(
                &format!("frame_rotation[{i}]"),
                robot,
                k,
                &row,
                &s.frame_rotation[i],
            );
        }
        let jac = frame_jacobian(&model, &mut data, &s.q, frame)
            .unwrap()
            .clone();
        for i in 0..6 {
            let row: Vec<f64> = (0..n).map(|j| jac[(i, j)]).collect();
            assert_vec(&format!("jacobian[{i}]"), robot, k, &row, &s.jacobian[i]);
        }
        for (g, w) in tau.iter().zip(&s.tau) {
            worst = worst.max((g - w).abs() / w.abs().max(1.0));
        }
    }
    eprintln!("{robot}: worst tau difference relative to max(|tau|, 1): {worst:.2e}");
}

#[test]
fn panda_matches_pinocchio() {
    check_robot("panda");
}

#[test]
fn ur5_matches_pinocchio() {
    check_robot("ur5");
}
