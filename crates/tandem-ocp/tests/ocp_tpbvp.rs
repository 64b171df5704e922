//! The minimum principle's TPBVP solved by collocation, end to end, on the double integrator:
//! without active bounds the answer is the closed-form optimum (`u = 6 - 12 t`, cost 6); with
//! constant bounds and with a DC motor's speed-dependent line the answer passes the
//! independent checks (simulation, bounds, minimum condition, cost) and costs more.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::DoubleIntegrator;
use tandem_ocp::bvp::{BvpSettings, BvpStatus};
use tandem_ocp::ocp::check::{CheckSettings, check_answer};
use tandem_ocp::ocp::tpbvp::{OcpSolution, solve, solve_tightening};
use tandem_ocp::ocp::{
    Boundary, ControlBounds, EndCondition, OptimalControlProblem, QuadraticCost, Saturation,
};

fn problem(bounds: ControlBounds) -> OptimalControlProblem<DoubleIntegrator> {
    OptimalControlProblem {
        system: DoubleIntegrator,
        cost: QuadraticCost::diagonal(&[0.0, 0.0], &[1.0]),
        bounds,
        boundary: Boundary::fixed(&[0.0, 0.0], &[1.0, 0.0]),
        t_final: 1.0,
        saturation: Saturation::Exact,
    }
}

/// From a cold start: the position a straight line between the ends, speed and costates zero.
fn cold_solve(p: &OptimalControlProblem<DoubleIntegrator>) -> OcpSolution {
    let mesh: Vec<f64> = (0..=10).map(|i| i as f64 / 10.0).collect();
    let guess: Vec<f64> = mesh.iter().flat_map(|&t| [t, 0.0, 0.0, 0.0]).collect();
    let settings = BvpSettings {
        tol: 1e-8,
        ..BvpSettings::default()
    };
    solve(p, &mesh, &guess, &settings).unwrap()
}

fn checked(p: &OptimalControlProblem<DoubleIntegrator>, s: &OcpSolution, tolerance: f64) {
    let samples = s.samples(p, 401).unwrap();
    let control = |t: f64| s.control_at(p, t).unwrap();
    let c = check_answer(
        p,
        &samples,
        &control,
        s.cost,
        tolerance,
        &CheckSettings::default(),
    )
    .unwrap();
    assert!(c.ok, "{c:?}");
}

#[test]
fn without_active_bounds_the_closed_form_optimum() {
    let p = problem(ControlBounds::constant(vec![-10.0], vec![10.0], 2));
    let s = cold_solve(&p);
    assert_eq!(s.bvp.status, BvpStatus::Converged);
    assert!((s.cost - 6.0).abs() < 1e-9, "cost {}", s.cost);
    for k in 0..=20 {
        let t = k as f64 / 20.0;
        let u = s.control_at(&p, t).unwrap()[0];
        assert!((u - (6.0 - 12.0 * t)).abs() < 1e-7, "t = {t}: u = {u}");
        let y = s.bvp.sol_vec(t);
        assert!(
            (y[2] + 12.0).abs() < 1e-7 && (y[3] - (12.0 * t - 6.0)).abs() < 1e-7,
            "{y:?}"
        );
    }
    checked(&p, &s, 1e-8);
}

#[test]
fn saturated_controls_pass_the_checks_and_cost_more() {
    // +-5 N cuts the unconstrained optimum's +-6 N near both ends. Two routes: the exact clip
    // from a cold start, and smooth clips of shrinking width leading to the exact one; they
    // give the same answer. (At +-4 N the only motion left is bang-bang, the edge of
    // feasibility, where the costate is not determined.)
    let p = problem(ControlBounds::constant(vec![-5.0], vec![5.0], 2));
    let cold = cold_solve(&p);
    assert_eq!(cold.bvp.status, BvpStatus::Converged);
    let mesh: Vec<f64> = (0..=10).map(|i| i as f64 / 10.0).collect();
    let guess: Vec<f64> = mesh.iter().flat_map(|&t| [t, 0.0, 0.0, 0.0]).collect();
    let settings = BvpSettings {
        tol: 1e-8,
        ..BvpSettings::default()
    };
    let (s, path) = solve_tightening(&p, &mesh, &guess, &settings, &[1.0, 0.1, 0.01]).unwrap();
    assert_eq!(path.len(), 4, "{path:?}");
    assert!(path.iter().all(|step| step.converged), "{path:?}");
    assert_eq!(path[3].epsilon, None);
    assert_eq!(s.bvp.status, BvpStatus::Converged);
    assert!(
        (s.cost - cold.cost).abs() < 1e-9,
        "{} vs {}",
        s.cost,
        cold.cost
    );
    assert!(s.cost > 6.0, "cost {}", s.cost);
    assert_eq!(
        s.control_at(&p, 0.0).unwrap()[0],
        5.0,
        "saturated at the start"
    );
    assert_eq!(
        s.control_at(&p, 1.0).unwrap()[0],
        -5.0,
        "saturated at the end"
    );
    checked(&p, &s, 1e-6);
    checked(&p, &cold, 1e-6);
}

#[test]
fn a_speed_dependent_bound_passes_the_checks() {
    // A motor line U+- = +-5 - 2.5 qdot (stall 5 N, no-load speed 2 m/s): the bound falls as
    // the speed rises, and the multiplier term of the costate matters.
    let bounds = ControlBounds::motor_lines(&[5.0], &[2.0], &[1], 2).unwrap();
    let p = problem(bounds);
    let s = cold_solve(&p);
    assert_eq!(s.bvp.status, BvpStatus::Converged);
    let samples = s.samples(&p, 401).unwrap();
    let saturated = samples
        .u
        .iter()
        .zip(&samples.x)
        .filter(|(u, x)| {
            (u[0] - (5.0 - 2.5 * x[1])).abs() < 1e-9 || (u[0] - (-5.0 - 2.5 * x[1])).abs() < 1e-9
        })
        .count();
    assert!(
        saturated > 20,
        "the bound must be active ({saturated} samples)"
    );
    assert!(s.cost > 6.0, "cost {}", s.cost);
    checked(&p, &s, 1e-5);
}

#[test]
fn a_free_end_speed_takes_the_transversality_condition() {
    // Reach position 1 at t = 1 at any speed: u = 3 (1 - t), cost 1.5, end speed 1.5.
    let mut p = problem(ControlBounds::unbounded(1, 2));
    p.boundary.end[1] = EndCondition::Free;
    let s = cold_solve(&p);
    assert_eq!(s.bvp.status, BvpStatus::Converged);
    assert!((s.cost - 1.5).abs() < 1e-9, "cost {}", s.cost);
    let end = s.bvp.sol_vec(1.0);
    assert!(
        (end[1] - 1.5).abs() < 1e-8 && end[3].abs() < 1e-9,
        "{end:?}"
    );
    checked(&p, &s, 1e-8);
}
