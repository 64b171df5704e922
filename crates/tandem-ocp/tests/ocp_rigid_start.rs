//! The continuation from rigid to flexible: Korayem et al.'s flexible arm at w = 1, started
//! from the rigid arm's answer (lifted with zero modes and modal costates), reaches the same
//! answer as the sweep from the default guess, and passes the checks.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use tandem_ocp::ocp::check::CheckSettings;
use tandem_ocp::ocp::study::{ArmTask, RigidStart};
use tandem_ocp::ocp::sweep::ContinuationSettings;
use tandem_ocp::ocp::{Boundary, ControlBounds};

fn task(rigid_start: RigidStart) -> ArmTask {
    let system = common::korayem_system(true);
    let na = system.arm.n_arm();
    let (mut start, mut end) = (vec![0.0; 2 * na], vec![0.0; 2 * na]);
    start[..2].copy_from_slice(&[90f64.to_radians(), 120f64.to_radians()]);
    end[..2].copy_from_slice(&[30f64.to_radians(), 60f64.to_radians()]);
    ArmTask {
        bounds: ControlBounds::motor_lines(&[10.0, 10.0], &[3.5, 3.5], &[na, na + 1], 2 * na)
            .unwrap(),
        boundary: Boundary::fixed(&start, &end),
        system,
        t_final: 2.0,
        control_weight: vec![0.1, 0.1],
        joint_angle_weight: 0.0,
        joint_speed_weights: vec![1.0],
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

#[test]
fn starting_from_the_rigid_answer_reaches_the_same_flexible_answer() {
    let from_rigid = task(RigidStart::Always).solve(&mut |_, _| {}).unwrap();
    let direct = task(RigidStart::Never).solve(&mut |_, _| {}).unwrap();
    let (a, b) = (&from_rigid[0], &direct[0]);
    assert_eq!(a.figures.status, "converged", "{}", a.figures.reason);
    assert_eq!(b.figures.status, "converged", "{}", b.figures.reason);
    assert!(a.check.as_ref().unwrap().ok, "{:?}", a.check);
    let rel = (a.figures.cost - b.figures.cost).abs() / b.figures.cost;
    eprintln!(
        "from rigid: cost {:.6}, {} nodes; direct: cost {:.6}, {} nodes",
        a.figures.cost, a.figures.solver.nodes, b.figures.cost, b.figures.solver.nodes
    );
    assert!(rel < 1e-4, "costs differ by {rel:e}");
    let peak = |c: &tandem_ocp::ocp::study::CaseReport| {
        c.figures.joint_speed_max.max(-c.figures.joint_speed_min)
    };
    assert!((peak(a) - peak(b)).abs() < 1e-3);
}
