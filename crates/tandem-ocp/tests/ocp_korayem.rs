//! Korayem et al.'s two-link arm on a wheeled base (links 0.5 m, 3 kg, a 1 kg payload; the
//! base's point F on a line from (1, 1) to (2, 1.5) m with a quintic time law over 2 s; joint 1
//! from 90 to 30 degrees, joint 2 from 120 to 60, at rest at both ends; motor lines of 10 N m
//! stall torque and 3.5 rad/s no-load speed; R = diag(0.1, 0.1), W2 = diag(w, w) on the joint
//! speeds). From the default guess (a quintic in the joint angles, modes and costates zero),
//! with continuation in w (0.1, 1, 10, 100) and from smooth to exact saturation, every case
//! converges and passes the independent checks; the joint-speed peaks fall as w grows, the
//! most from the first case to the second, and the cost grows.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use tandem_ocp::ocp::study::RigidStart;

struct Case {
    cost: f64,
    peak_speed: f64,
}

/// The sweep over `weights` from the default guess with the library's continuation, each case
/// checked independently (201 samples, end state, bounds, minimum condition, cost to 1e-3).
fn sweep(flexible: bool, weights: &[f64]) -> Vec<Case> {
    let task = common::korayem_task(flexible, weights, RigidStart::Never);
    let mut cases = Vec::new();
    for case in task.solve(&mut |_, _| {}).unwrap() {
        let f = &case.figures;
        assert_eq!(
            f.status, "converged",
            "flexible {flexible}, w = {}: {} after {:?}",
            f.weight, f.reason, case.path
        );
        let c = case.check.as_ref().unwrap();
        assert!(c.ok, "flexible {flexible}, w = {}: {c:?}", f.weight);
        let peak_speed = f.joint_speed_max.max(-f.joint_speed_min);
        eprintln!(
            "flexible {flexible}, w = {}: cost {:.4}, peak joint speed {peak_speed:.4} rad/s, {} nodes, {} weights solved; end state off by {:.1e}",
            f.weight,
            f.cost,
            f.solver.nodes,
            case.path.len(),
            c.final_state_error
        );
        cases.push(Case {
            cost: f.cost,
            peak_speed,
        });
    }
    cases
}

/// The paper's trends: the joint-speed peaks fall as w grows, the most from the first case to
/// the second, and the cost grows.
fn assert_trends(flexible: bool, cases: &[Case]) {
    for k in 1..cases.len() {
        assert!(
            cases[k].peak_speed < cases[k - 1].peak_speed,
            "flexible {flexible}: peaks must fall with w"
        );
        assert!(
            cases[k].cost > cases[k - 1].cost,
            "flexible {flexible}: the cost grows with w"
        );
    }
    let drops: Vec<f64> = (1..cases.len())
        .map(|k| cases[k - 1].peak_speed - cases[k].peak_speed)
        .collect();
    assert!(
        drops[0] > drops[1] && drops[0] > drops[2],
        "flexible {flexible}: largest drop first: {drops:?}"
    );
}

#[test]
fn the_rigid_arm_converges_for_every_weight_and_its_speed_peaks_fall() {
    let cases = sweep(false, &[0.1, 1.0, 10.0, 100.0]);
    assert_trends(false, &cases);
}

#[test]
fn the_flexible_arm_converges_for_every_weight_and_its_speed_peaks_fall() {
    // The whole sweep, a few seconds on a 2-core machine with the exact collocation
    // Jacobians (benches/korayem.rs times it).
    let cases = sweep(true, &[0.1, 1.0, 10.0, 100.0]);
    assert_trends(true, &cases);
}
