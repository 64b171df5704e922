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

use common::korayem_system as system;
use tandem_ocp::ocp::check::{CheckSettings, check_answer};
use tandem_ocp::ocp::sweep::{ContinuationSettings, quintic_guess};
use tandem_ocp::ocp::{Boundary, ControlBounds, OptimalControlProblem, QuadraticCost, Saturation};

struct Case {
    cost: f64,
    peak_speed: f64,
}

/// The sweep over `weights` from the default guess with the library's continuation.
fn sweep(flexible: bool, weights: &[f64]) -> Vec<Case> {
    let sys = system(flexible);
    let na = sys.arm.n_arm();
    let nx = 2 * na;
    let deg = std::f64::consts::PI / 180.0;
    let (from, to) = ([90.0 * deg, 120.0 * deg], [30.0 * deg, 60.0 * deg]);
    let (mut start, mut end) = (vec![0.0; nx], vec![0.0; nx]);
    start[..2].copy_from_slice(&from);
    end[..2].copy_from_slice(&to);
    let bounds = ControlBounds::motor_lines(&[10.0, 10.0], &[3.5, 3.5], &[na, na + 1], nx).unwrap();
    let make = |w: f64| {
        let mut state_weight = vec![0.0; nx];
        state_weight[na] = w;
        state_weight[na + 1] = w;
        OptimalControlProblem {
            system: sys.clone(),
            cost: QuadraticCost::diagonal(&state_weight, &[0.1, 0.1]),
            bounds: bounds.clone(),
            boundary: Boundary::fixed(&start, &end),
            t_final: 2.0,
            saturation: Saturation::Exact,
        }
    };
    let (mesh, guess) = quintic_guess(&make(weights[0]), na, 21);
    let solved = tandem_ocp::ocp::sweep::sweep(
        make,
        weights,
        &mesh,
        &guess,
        &ContinuationSettings::default(),
    )
    .unwrap();
    let mut cases = Vec::new();
    for case in solved {
        let (w, s) = (case.weight, &case.solution);
        assert!(
            case.converged,
            "flexible {flexible}, w = {w}: {:?} after {:?}",
            s.bvp.status, case.path
        );
        let problem = make(w);
        let samples = s.samples(&problem, 201).unwrap();
        let control = |t: f64| s.control_at(&problem, t).unwrap();
        let settings = CheckSettings {
            box_divisions: 20,
            ..CheckSettings::default()
        };
        let c = check_answer(&problem, &samples, &control, s.cost, 1e-3, &settings).unwrap();
        assert!(c.ok, "flexible {flexible}, w = {w}: {c:?}");
        let peak_speed = samples
            .x
            .iter()
            .flat_map(|x| [x[na].abs(), x[na + 1].abs()])
            .fold(0.0, f64::max);
        eprintln!(
            "flexible {flexible}, w = {w}: cost {:.4}, peak joint speed {peak_speed:.4} rad/s, {} nodes, {} weights solved; end state off by {:.1e}",
            s.cost,
            s.bvp.x.len(),
            case.path.len(),
            c.final_state_error
        );
        cases.push(Case {
            cost: s.cost,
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
