//! With rigid links, the arm rows of `M qdd + h` equal tandem-model's RNEA for the same planar
//! arm (revolute z joints, rods of inertia m L^2 / 12 about their centres, hubs, and the
//! payload as a point mass with rotary inertia on the last link), on a fixed base.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::{Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tandem_model::{
    Actuator, Joint, JointKind, JointLimits, ModelBuilder, Parent, SpatialInertia, Transform, crba,
    rnea,
};
use tandem_ocp::model::{ArmSpec, BaseMotion, BaseSpec, Link, MobileArm, PointMass};

/// A disc's inertia tensor with `iz` (kg m^2) about its axis z: only z acts in the plane,
/// x and y make it a valid tensor.
fn disc(iz: f64) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(0.5 * iz, 0.5 * iz, iz))
}

#[test]
fn rigid_arm_rows_equal_rnea() {
    let mut r = ChaCha8Rng::seed_from_u64(3);
    let cases = tandem_fixtures::random_cases(20);
    let mut worst = 0.0f64;
    for n in [1usize, 2, 3, 4] {
        let lengths: Vec<f64> = (0..n).map(|_| r.random_range(0.2..1.0)).collect();
        let masses: Vec<f64> = (0..n).map(|_| r.random_range(0.5..5.0)).collect();
        let hubs: Vec<PointMass> = (0..n)
            .map(|_| PointMass {
                mass: r.random_range(0.0..1.0),
                inertia: r.random_range(0.0..0.01),
            })
            .collect();
        let (mp, ip) = (r.random_range(0.0..2.0), r.random_range(0.0..0.02));
        let spec = ArmSpec::new((0..n).map(|i| Link::rigid(lengths[i], masses[i])).collect())
            .with_payload(mp, ip)
            .with_hubs(hubs.clone());
        let arm = spec.build().unwrap();

        let mut b = ModelBuilder::new("planar", "world");
        b.gravity(Vector3::zeros());
        let mut parent = Parent::World;
        for i in 0..n {
            let origin = if i == 0 {
                Transform::identity()
            } else {
                Transform::from_translation(Vector3::new(lengths[i - 1], 0.0, 0.0))
            };
            let (l, m) = (lengths[i], masses[i]);
            let rod = SpatialInertia::from_com(
                m,
                Vector3::new(0.5 * l, 0.0, 0.0),
                Matrix3::from_diagonal(&Vector3::new(0.0, m * l * l / 12.0, m * l * l / 12.0)),
            );
            let hub =
                SpatialInertia::from_com(hubs[i].mass, Vector3::zeros(), disc(hubs[i].inertia));
            let mut inertia = rod.add(&hub);
            if i + 1 == n {
                inertia = inertia.add(&SpatialInertia::from_com(
                    mp,
                    Vector3::new(l, 0.0, 0.0),
                    disc(ip),
                ));
            }
            let joint = Joint {
                name: format!("j{i}"),
                kind: JointKind::Revolute,
                axis: Vector3::z(),
                origin,
                limits: JointLimits::default(),
                actuator: Actuator::default(),
            };
            let body = b
                .add_joint(parent, joint, &format!("link{i}"), inertia)
                .unwrap();
            parent = Parent::Body(body);
        }
        let model = b.build().unwrap();
        let mut data = model.create_data();

        let (x, y, th0) = (0.3, -0.2, 0.7);
        let base = BaseMotion::new(BaseSpec::Fixed {
            position: [x, y],
            heading: th0,
        })
        .unwrap();
        let sys = MobileArm::new(arm.clone(), base);
        for _ in 0..cases {
            let th: Vec<f64> = (0..n).map(|_| r.random_range(-3.0..3.0)).collect();
            let thd: Vec<f64> = (0..n).map(|_| r.random_range(-3.0..3.0)).collect();
            let thdd: Vec<f64> = (0..n).map(|_| r.random_range(-5.0..5.0)).collect();
            let mut q = vec![x, y, th0];
            q.extend_from_slice(&th);
            let mut qd = vec![0.0; 3];
            qd.extend_from_slice(&thd);
            let (maa, _) = arm.mass_blocks(&q).unwrap();
            let h = arm.bias(&q, &qd).unwrap();
            let ours = &maa * nalgebra::DVector::from_column_slice(&thdd) + h.rows(3, n);
            let tau = rnea(&model, &mut data, &th, &thd, &thdd).unwrap().to_vec();
            let scale = tau.iter().fold(1.0f64, |a, b| a.max(b.abs()));
            for i in 0..n {
                let e = (ours[i] - tau[i]).abs() / scale;
                worst = worst.max(e);
                assert!(
                    e < 1e-10,
                    "n = {n}: row {i}: {} vs RNEA {} ({e:e})",
                    ours[i],
                    tau[i]
                );
            }
            let m_ref = crba(&model, &mut data, &th).unwrap().clone();
            let e = (&maa - &m_ref).amax() / m_ref.amax();
            worst = worst.max(e);
            assert!(e < 1e-10, "n = {n}: M_aa vs CRBA {e:e}");
            // And the forward dynamics: torques tau give back thdd.
            let acc = sys.arm_acceleration(0.0, &th, &thd, &tau).unwrap();
            let e = acc
                .iter()
                .zip(&thdd)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                / 5.0;
            worst = worst.max(e);
            assert!(
                e < 1e-9,
                "n = {n}: accelerations from RNEA torques off by {e:e}"
            );
        }
    }
    println!("rigid arm vs tandem-model RNEA / CRBA: worst relative difference {worst:.2e}");
}
