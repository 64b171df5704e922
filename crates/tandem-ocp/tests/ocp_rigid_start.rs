//! The continuation from rigid to flexible: Korayem et al.'s flexible arm at w = 1, started
//! from the rigid arm's answer (lifted with zero modes and modal costates), reaches the same
//! answer as the sweep from the default guess, and passes the checks.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use tandem_ocp::ocp::study::{ArmTask, RigidStart};

fn task(rigid_start: RigidStart) -> ArmTask {
    common::korayem_task(true, &[1.0], rigid_start)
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
