//! Systems shared by the tests: the double integrator, and the arm and base of Korayem et
//! al.'s example (links 0.5 m, 3 kg, E I = 4 N m^2, one simply supported mode each when
//! flexible, a 1 kg tip payload; F on a line from (1, 1) to (2, 1.5) m, quintic over 2 s,
//! L0 = 0.4 m, starting heading 0).

#![allow(dead_code, missing_docs)]

use nalgebra::DMatrix;
use tandem_ocp::model::{
    Arm, ArmSpec, BaseMotion, BasePath, BaseSpec, Link, MobileArm, ModeFamily, TimeLaw,
};
use tandem_ocp::ocp::check::CheckSettings;
use tandem_ocp::ocp::study::{ArmTask, RigidStart};
use tandem_ocp::ocp::sweep::ContinuationSettings;
use tandem_ocp::ocp::{Boundary, ControlBounds, ControlSystem};

/// `x = [position, speed]`, `x' = [speed, u]`.
#[derive(Clone, Copy, Debug)]
pub struct DoubleIntegrator;

impl ControlSystem for DoubleIntegrator {
    fn state_len(&self) -> usize {
        2
    }
    fn control_len(&self) -> usize {
        1
    }
    fn dynamics(
        &self,
        _: f64,
        x: &[f64],
        u: &[f64],
        out: &mut [f64],
    ) -> tandem_ocp::ocp::Result<()> {
        out[0] = x[1];
        out[1] = u[0];
        Ok(())
    }
    fn input_matrix(&self, _: f64, _: &[f64], g: &mut DMatrix<f64>) -> tandem_ocp::ocp::Result<()> {
        g[(0, 0)] = 0.0;
        g[(1, 0)] = 1.0;
        Ok(())
    }
    fn state_jacobian(
        &self,
        _: f64,
        _: &[f64],
        _: &[f64],
        fx: &mut DMatrix<f64>,
    ) -> tandem_ocp::ocp::Result<()> {
        fx.fill(0.0);
        fx[(0, 1)] = 1.0;
        Ok(())
    }
}

/// The example's base.
pub fn korayem_base() -> BaseMotion {
    BaseMotion::new(BaseSpec::Path {
        path: BasePath::Line {
            from: [1.0, 1.0],
            to: [2.0, 1.5],
        },
        law: TimeLaw::Quintic { t0: 0.0, tf: 2.0 },
        l0: 0.4,
        heading0: 0.0,
    })
    .expect("base")
}

/// The example's arm, rigid or flexible.
pub fn korayem_arm(flexible: bool) -> Arm {
    let link = |_| {
        if flexible {
            Link::flexible(0.5, 3.0, 4.0, 1, ModeFamily::SimplySupported)
        } else {
            Link::rigid(0.5, 3.0)
        }
    };
    ArmSpec::new((0..2).map(link).collect())
        .with_payload(1.0, 0.0)
        .build()
        .expect("arm")
}

/// The example's arm on its base.
pub fn korayem_system(flexible: bool) -> MobileArm {
    MobileArm::new(korayem_arm(flexible), korayem_base())
}

/// The example's task (90, 120 -> 30, 60 degrees at rest in 2 s, motor lines of 10 N m and
/// 3.5 rad/s, R = diag(0.1, 0.1)) at the joint-speed weights `weights`.
pub fn korayem_task(flexible: bool, weights: &[f64], rigid_start: RigidStart) -> ArmTask {
    let system = korayem_system(flexible);
    let na = system.arm.n_arm();
    let (mut start, mut end) = (vec![0.0; 2 * na], vec![0.0; 2 * na]);
    start[..2].copy_from_slice(&[90f64.to_radians(), 120f64.to_radians()]);
    end[..2].copy_from_slice(&[30f64.to_radians(), 60f64.to_radians()]);
    ArmTask {
        bounds: ControlBounds::motor_lines(&[10.0, 10.0], &[3.5, 3.5], &[na, na + 1], 2 * na)
            .expect("bounds"),
        boundary: Boundary::fixed(&start, &end),
        system,
        t_final: 2.0,
        control_weight: vec![0.1, 0.1],
        joint_angle_weight: 0.0,
        joint_speed_weights: weights.to_vec(),
        continuation: ContinuationSettings::default(),
        guess_nodes: 21,
        rigid_start,
        samples: 201,
        check_tolerance: 1e-3,
        check: CheckSettings {
            box_divisions: 20,
            ..CheckSettings::default()
        },
    }
}
