//! Identity tests on seeded random models (serial and branched, revolute and prismatic, fixed
//! links, rotor inertia) and random states. The number of random models is
//! `TANDEM_RANDOM_CASES` (default 20).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::{DVector, Matrix3, Vector3};
use tandem_model::sample::{RandomChainOptions, SplitMix64, random_chain};
use tandem_model::*;

fn cases() -> u64 {
    tandem_fixtures::random_cases(20)
}

/// Random models of every kind, with a random tool frame on the last link.
fn models() -> Vec<Model> {
    let mut out = Vec::new();
    for seed in 0..cases() {
        let opts = RandomChainOptions {
            dof: 1 + (seed as usize % 8),
            branch_probability: if seed % 3 == 0 { 0.5 } else { 0.0 },
            ..RandomChainOptions::default()
        };
        out.push(random_chain(seed, &opts).build().unwrap());
    }
    out
}

fn state(rng: &mut SplitMix64, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    (
        rng.vector(n, -3.0, 3.0),
        rng.vector(n, -2.0, 2.0),
        rng.vector(n, -2.0, 2.0),
    )
}

fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * w.abs().max(1.0),
            "{what}[{i}]: got {g:.15e}, want {w:.15e}"
        );
    }
}

#[test]
fn rnea_equals_mass_matrix_times_a_plus_nle_and_gravity() {
    let mut rng = SplitMix64::new(7);
    for model in models() {
        let mut data = model.create_data();
        let n = model.dof();
        for _ in 0..5 {
            let (q, v, a) = state(&mut rng, n);
            let tau = rnea(&model, &mut data, &q, &v, &a).unwrap().to_vec();
            let m = crba(&model, &mut data, &q).unwrap().clone();
            let nle = nonlinear_effects(&model, &mut data, &q, &v)
                .unwrap()
                .to_vec();
            let ma = &m * DVector::from_column_slice(&a);
            let want: Vec<f64> = (0..n).map(|i| ma[i] + nle[i]).collect();
            assert_close(&format!("{} tau", model.name()), &tau, &want, 1e-11);
            let g = gravity_torques(&model, &mut data, &q).unwrap().to_vec();
            let zeros = vec![0.0; n];
            let g2 = rnea(&model, &mut data, &q, &zeros, &zeros)
                .unwrap()
                .to_vec();
            assert_close("g", &g, &g2, 1e-13);
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_the_derivative_of_rnea() {
    let mut rng = SplitMix64::new(8);
    for model in models() {
        let mut data = model.create_data();
        let n = model.dof();
        let (q, v, _) = state(&mut rng, n);
        let m = crba(&model, &mut data, &q).unwrap().clone();
        assert!((&m - m.transpose()).abs().max() < 1e-12);
        assert!(
            m.clone().cholesky().is_some(),
            "{}: M not positive definite",
            model.name()
        );
        // rnea is affine in a: its columns are M's columns.
        let zeros = vec![0.0; n];
        let base = rnea(&model, &mut data, &q, &v, &zeros).unwrap().to_vec();
        for j in 0..n {
            let mut e = zeros.clone();
            e[j] = 1.0;
            let col = rnea(&model, &mut data, &q, &v, &e).unwrap().to_vec();
            let diff: Vec<f64> = col.iter().zip(&base).map(|(c, b)| c - b).collect();
            let want: Vec<f64> = (0..n).map(|i| m[(i, j)]).collect();
            assert_close("M column", &diff, &want, 1e-10);
        }
    }
}

fn rotation_log_rate(r_plus: &Matrix3<f64>, r_minus: &Matrix3<f64>, h: f64) -> Vector3<f64> {
    // omega^ = dR/dt R^T at the midpoint, by central differences.
    let r_mid = (r_plus + r_minus) * 0.5;
    let w = (r_plus - r_minus) / (2.0 * h) * r_mid.transpose();
    Vector3::new(
        w[(2, 1)] - w[(1, 2)],
        w[(0, 2)] - w[(2, 0)],
        w[(1, 0)] - w[(0, 1)],
    ) * 0.5
}

#[test]
fn jacobian_and_its_derivative_match_finite_differences() {
    let mut rng = SplitMix64::new(9);
    let h = 1e-6;
    for model in models() {
        let mut data = model.create_data();
        let n = model.dof();
        let frame = model.last_body_frame().unwrap();
        let (q, v, a) = state(&mut rng, n);
        let jac = frame_jacobian(&model, &mut data, &q, frame)
            .unwrap()
            .clone();
        for j in 0..n {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[j] += h;
            qm[j] -= h;
            let xp = frame_placement(&model, &mut data, &qp, frame).unwrap();
            let xm = frame_placement(&model, &mut data, &qm, frame).unwrap();
            let lin = (xp.pos - xm.pos) / (2.0 * h);
            let ang = rotation_log_rate(&xp.rot, &xm.rot, h);
            for r in 0..3 {
                assert!(
                    (jac[(r, j)] - lin[r]).abs() < 1e-7,
                    "{} J lin",
                    model.name()
                );
                assert!(
                    (jac[(r + 3, j)] - ang[r]).abs() < 1e-7,
                    "{} J ang",
                    model.name()
                );
            }
        }
        // Jdot v = d/dt (J(q + t v)) v at t = 0.
        let jdv = frame_jacobian_dot_times_v(&model, &mut data, &q, &v, frame).unwrap();
        let qp: Vec<f64> = q.iter().zip(&v).map(|(x, y)| x + h * y).collect();
        let qm: Vec<f64> = q.iter().zip(&v).map(|(x, y)| x - h * y).collect();
        let jp = frame_jacobian(&model, &mut data, &qp, frame)
            .unwrap()
            .clone();
        let jm = frame_jacobian(&model, &mut data, &qm, frame)
            .unwrap()
            .clone();
        let fd = (jp - jm) / (2.0 * h) * DVector::from_column_slice(&v);
        for r in 0..6 {
            assert!(
                (jdv[r] - fd[r]).abs() < 1e-6,
                "{} Jdot v row {r}: {} vs {}",
                model.name(),
                jdv[r],
                fd[r]
            );
        }
        // Frame velocity and acceleration are J v and J a + Jdot v.
        let vel = frame_velocity(&model, &mut data, &q, &v, frame).unwrap();
        let acc = frame_acceleration(&model, &mut data, &q, &v, &a, frame).unwrap();
        let jv = &jac * DVector::from_column_slice(&v);
        let ja = &jac * DVector::from_column_slice(&a);
        for r in 0..6 {
            assert!((vel[r] - jv[r]).abs() < 1e-12);
            assert!((acc[r] - ja[r] - jdv[r]).abs() < 1e-11);
        }
    }
}

#[test]
fn kinetic_energy_rate_equals_power_of_non_gravity_torques() {
    let mut rng = SplitMix64::new(10);
    let h = 1e-5;
    for model in models() {
        let mut data = model.create_data();
        let n = model.dof();
        let (q, v, a) = state(&mut rng, n);
        let mut kinetic = |t: f64| {
            let qt: Vec<f64> = (0..n)
                .map(|i| q[i] + t * v[i] + 0.5 * t * t * a[i])
                .collect();
            let vt = DVector::from_iterator(n, (0..n).map(|i| v[i] + t * a[i]));
            let m = crba(&model, &mut data, &qt).unwrap().clone();
            0.5 * (vt.transpose() * m * &vt)[(0, 0)]
        };
        let rate = (kinetic(h) - kinetic(-h)) / (2.0 * h);
        let mut data = model.create_data();
        let tau = rnea(&model, &mut data, &q, &v, &a).unwrap().to_vec();
        let g = gravity_torques(&model, &mut data, &q).unwrap().to_vec();
        let power: f64 = (0..n).map(|i| v[i] * (tau[i] - g[i])).sum();
        assert!(
            (rate - power).abs() < 1e-6 * power.abs().max(1.0),
            "{}: dT/dt = {rate}, qdot.(tau - g) = {power}",
            model.name()
        );
    }
}

#[test]
fn external_wrenches_enter_through_the_jacobian_transpose() {
    let mut rng = SplitMix64::new(11);
    for model in models() {
        let mut data = model.create_data();
        let n = model.dof();
        let frame = model.last_body_frame().unwrap();
        let (q, v, a) = state(&mut rng, n);
        let w = ExternalWrench {
            frame,
            force: Vector3::from(rng.unit_vector()) * 10.0,
            moment: Vector3::from(rng.unit_vector()) * 3.0,
        };
        let g = model.gravity();
        let with = rnea_with_wrenches(&model, &mut data, &q, &v, &a, &g, &[w])
            .unwrap()
            .to_vec();
        let without = rnea(&model, &mut data, &q, &v, &a).unwrap().to_vec();
        let jac = frame_jacobian(&model, &mut data, &q, frame)
            .unwrap()
            .clone();
        let wv = DVector::from_column_slice(&[
            w.force.x, w.force.y, w.force.z, w.moment.x, w.moment.y, w.moment.z,
        ]);
        let jtw = jac.transpose() * wv;
        let want: Vec<f64> = (0..n).map(|i| without[i] - jtw[i]).collect();
        assert_close("tau with wrench", &with, &want, 1e-11);
    }
}

#[test]
fn path_coefficients_reproduce_rnea_along_a_path() {
    let mut rng = SplitMix64::new(12);
    for model in models() {
        let mut data = model.create_data();
        let n = model.dof();
        let (q, dq, ddq) = state(&mut rng, n);
        let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        path_torque_coefficients(&model, &mut data, &q, &dq, &ddq, &mut a, &mut b, &mut c).unwrap();
        let (sd, sdd) = (rng.uniform(0.1, 2.0), rng.uniform(-3.0, 3.0));
        let v: Vec<f64> = dq.iter().map(|d| d * sd).collect();
        let acc: Vec<f64> = (0..n).map(|i| dq[i] * sdd + ddq[i] * sd * sd).collect();
        let tau = rnea(&model, &mut data, &q, &v, &acc).unwrap().to_vec();
        let want: Vec<f64> = (0..n).map(|i| a[i] * sdd + b[i] * sd * sd + c[i]).collect();
        assert_close("a u + b x + c", &tau, &want, 1e-11);
    }
}

#[test]
fn base_pose_is_equivalent_to_rotated_gravity() {
    let mut rng = SplitMix64::new(13);
    for model in models() {
        let base = Transform::from_xyz_rpy([0.3, -0.1, 0.2], [0.3, 0.5, -1.2]);
        let moved = model.clone().with_base_pose(&base);
        let rotated_gravity = model
            .clone()
            .with_gravity(base.rot.transpose() * model.gravity());
        let n = model.dof();
        let (q, v, a) = state(&mut rng, n);
        let mut d1 = moved.create_data();
        let mut d2 = rotated_gravity.create_data();
        let t1 = rnea(&moved, &mut d1, &q, &v, &a).unwrap().to_vec();
        let t2 = rnea(&rotated_gravity, &mut d2, &q, &v, &a)
            .unwrap()
            .to_vec();
        assert_close("tau with base pose", &t1, &t2, 1e-11);
        let f = model.last_body_frame().unwrap();
        let x1 = frame_placement(&moved, &mut d1, &q, f).unwrap();
        let x0 = frame_placement(&model, &mut d2, &q, f).unwrap();
        let want = base.compose(&x0);
        assert!((x1.pos - want.pos).norm() < 1e-12 && (x1.rot - want.rot).norm() < 1e-12);
    }
}

#[test]
fn friction_torques_follow_the_actuator_data() {
    let model = model_from_toml_str(
        r#"
        name = "slide"
        [[joint]]
        name = "x"
        type = "prismatic"
        axis = [1, 0, 0]
        actuator = { viscous_friction = 2.0, coulomb_friction = 0.5 }
        link = { name = "cart", mass = 1.0 }
        "#,
    )
    .unwrap();
    let mut out = [0.0];
    model.friction_torques(&[3.0], &mut out).unwrap();
    assert_eq!(out[0], 6.5);
    model.friction_torques(&[-1.0], &mut out).unwrap();
    assert_eq!(out[0], -2.5);
}

#[test]
fn jacobian_at_the_last_q_equals_the_jacobian_after_each_placing_algorithm() {
    let mut rng = SplitMix64::new(21);
    for model in models() {
        let mut data = model.create_data();
        let n = model.dof();
        let frame = model.last_body_frame().unwrap();
        let (q, v, a) = state(&mut rng, n);
        let (q_other, _, _) = state(&mut rng, n);
        let want = frame_jacobian(&model, &mut data, &q, frame)
            .unwrap()
            .clone();
        let (mut ca, mut cb, mut cc) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for placing in 0..4 {
            // Leave the placements of another q behind first.
            forward_kinematics(&model, &mut data, &q_other).unwrap();
            match placing {
                0 => {
                    rnea(&model, &mut data, &q, &v, &a).unwrap();
                }
                1 => {
                    path_torque_coefficients(
                        &model, &mut data, &q, &v, &a, &mut ca, &mut cb, &mut cc,
                    )
                    .unwrap();
                }
                2 => {
                    crba(&model, &mut data, &q).unwrap();
                }
                _ => forward_kinematics(&model, &mut data, &q).unwrap(),
            }
            let got = frame_jacobian_at_last_q(&model, &mut data, frame).unwrap();
            assert_close(
                &format!("Jacobian after algorithm {placing}"),
                got.as_slice(),
                want.as_slice(),
                1e-13,
            );
        }
    }
}
