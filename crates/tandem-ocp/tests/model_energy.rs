//! Free motion on a still base (u = 0, no damping) conserves `T + V`: classical RK4 with
//! small steps over 2 s, for flexible arms of both mode families; with modal damping the
//! energy decreases.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use tandem_ocp::model::{
    ArmSpec, BaseMotion, BaseSpec, Damping, JointAngles, Link, MobileArm, ModeFamily, PointMass,
};

fn rk4(sys: &MobileArm, x: &[f64], u: &[f64], h: f64) -> Vec<f64> {
    let f = |y: &[f64]| sys.state_derivative(0.0, y, u).unwrap();
    let add = |a: &[f64], k: &nalgebra::DVector<f64>, s: f64| -> Vec<f64> {
        a.iter().zip(k.iter()).map(|(a, k)| a + s * k).collect()
    };
    let k1 = f(x);
    let k2 = f(&add(x, &k1, 0.5 * h));
    let k3 = f(&add(x, &k2, 0.5 * h));
    let k4 = f(&add(x, &k3, h));
    let k = (k1 + k2 * 2.0 + k3 * 2.0 + k4) / 6.0;
    add(x, &k, h)
}

fn energy(sys: &MobileArm, x: &[f64]) -> f64 {
    let na = sys.arm.n_arm();
    let (q, qd) = sys.full_state(0.0, &x[..na], &x[na..]).unwrap();
    sys.arm.energy(&q, &qd).unwrap()
}

/// Relative drift `max |E(t) - E(0)| / E(0)` over `t_end` (s) with step `h` (s).
fn drift(sys: &MobileArm, x0: &[f64], t_end: f64, h: f64) -> (f64, f64) {
    let u = vec![0.0; sys.arm.n_links()];
    let e0 = energy(sys, x0);
    let mut x = x0.to_vec();
    let mut worst = 0.0f64;
    let steps = (t_end / h).round() as usize;
    for k in 0..steps {
        x = rk4(sys, &x, &u, h);
        if k % 50 == 49 || k + 1 == steps {
            worst = worst.max((energy(sys, &x) - e0).abs() / e0);
        }
    }
    (worst, energy(sys, &x))
}

fn still_base() -> BaseMotion {
    BaseMotion::new(BaseSpec::Fixed {
        position: [0.5, 0.5],
        heading: 0.3,
    })
    .unwrap()
}

#[test]
fn free_motion_conserves_energy() {
    let cases = [
        (
            "Korayem arm (n = 2, simply supported, chord)",
            ArmSpec::new(vec![
                Link::flexible(
                    0.5,
                    3.0,
                    4.0,
                    1,
                    ModeFamily::SimplySupported
                );
                2
            ])
            .with_payload(1.0, 0.0),
            vec![1.2, 0.9, 0.004, -0.003, 0.8, -1.1, 0.05, 0.08],
        ),
        (
            "n = 3, clamped-free (2 modes on link 1), tip tangent, hubs, payload inertia",
            ArmSpec::new(vec![
                Link::flexible(0.5, 2.0, 6.0, 2, ModeFamily::ClampedFree),
                Link::flexible(0.4, 1.5, 5.0, 1, ModeFamily::ClampedFree),
                Link::rigid(0.3, 1.0),
            ])
            .with_payload(0.5, 0.002)
            .with_hubs(vec![
                PointMass {
                    mass: 0.3,
                    inertia: 0.001
                };
                3
            ])
            .with_joint_angles(JointAngles::TipTangent),
            vec![
                0.4, -0.6, 0.9, 0.002, -0.001, 0.003, 0.7, -0.5, 0.9, 0.03, -0.02, 0.04,
            ],
        ),
    ];
    for (name, spec, x0) in cases {
        let sys = MobileArm::new(spec.build().unwrap(), still_base());
        let (d, _) = drift(&sys, &x0, 2.0, 1e-4);
        println!("{name}: relative energy drift over 2 s (RK4, h = 1e-4 s): {d:.2e}");
        assert!(d < 1e-8, "{name}: drift {d:e}");
        // With damping the energy goes down.
        let damped = MobileArm::new(
            spec.with_damping(Damping::ModalRatio(0.05))
                .build()
                .unwrap(),
            still_base(),
        );
        let e0 = energy(&damped, &x0);
        let (_, e1) = drift(&damped, &x0, 0.2, 1e-4);
        assert!(e1 < e0, "{name}: damped energy {e1} >= {e0}");
    }
}
