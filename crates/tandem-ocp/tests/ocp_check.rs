//! The answer checks on the minimum-energy double integrator, whose optimum is known in closed
//! form: rest at 0 to rest at 1 in 1 s, `u = 6 - 12 t`, `lambda = (-12, 12 t - 6)`, cost 6. The
//! exact answer passes; a perturbed control, a control outside its bounds and a wrong cost are
//! each caught by the figure meant to catch them.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::DoubleIntegrator;
use tandem_ocp::ocp::check::{CheckSettings, Samples, check_answer, simulate};
use tandem_ocp::ocp::{Boundary, ControlBounds, OptimalControlProblem, QuadraticCost, Saturation};

fn problem(bound: f64) -> OptimalControlProblem<DoubleIntegrator> {
    OptimalControlProblem {
        system: DoubleIntegrator,
        cost: QuadraticCost::diagonal(&[0.0, 0.0], &[1.0]),
        bounds: ControlBounds::constant(vec![-bound], vec![bound], 2),
        boundary: Boundary::fixed(&[0.0, 0.0], &[1.0, 0.0]),
        t_final: 1.0,
        saturation: Saturation::Exact,
    }
}

fn exact_samples(n: usize, u: &dyn Fn(f64) -> f64) -> Samples {
    let mut s = Samples::default();
    for k in 0..=n {
        let t = k as f64 / n as f64;
        s.t.push(t);
        s.x.push(vec![3.0 * t * t - 2.0 * t * t * t, 6.0 * t - 6.0 * t * t]);
        s.lambda.push(vec![-12.0, 12.0 * t - 6.0]);
        s.u.push(vec![u(t)]);
    }
    s
}

#[test]
fn the_exact_answer_passes_every_check() {
    let p = problem(10.0);
    let u = |t: f64| 6.0 - 12.0 * t;
    // The trapezoidal rule's error on 2000 intervals is about 1e-6 of the cost.
    let s = exact_samples(2000, &u);
    let c = check_answer(
        &p,
        &s,
        &|t| vec![u(t)],
        6.0,
        1e-5,
        &CheckSettings::default(),
    )
    .unwrap();
    assert!(c.ok, "{c:?}");
    assert!(c.final_state_error < 1e-9, "{c:?}");
    assert!(c.minimum_condition_gap == 0.0, "{c:?}");
    assert!((c.cost_quadrature - 6.0).abs() < 2e-6, "{c:?}");
}

#[test]
fn each_defect_is_caught_by_its_figure() {
    let settings = CheckSettings::default();
    let p = problem(10.0);
    // A control 5 % off: the end state is missed and the minimum condition fails.
    let off = |t: f64| 1.05 * (6.0 - 12.0 * t);
    let s = exact_samples(400, &off);
    let c = check_answer(&p, &s, &|t| vec![off(t)], 6.0, 1e-4, &settings).unwrap();
    assert!(!c.ok && c.final_state_error > 1e-3, "{c:?}");
    assert!(c.minimum_condition_gap > 1e-3, "{c:?}");
    // The exact control under bounds of +-5 N: outside them at both ends.
    let p5 = problem(5.0);
    let u = |t: f64| 6.0 - 12.0 * t;
    let s = exact_samples(400, &u);
    let c = check_answer(&p5, &s, &|t| vec![u(t)], 6.0, 1e-4, &settings).unwrap();
    assert!(!c.ok && (c.bound_violation - 1.0).abs() < 1e-12, "{c:?}");
    // A reported cost 1 % off.
    let c = check_answer(&p, &s, &|t| vec![u(t)], 6.06, 1e-4, &settings).unwrap();
    assert!(!c.ok && c.cost_relative_difference > 9e-3, "{c:?}");
    assert!(
        c.final_state_error < 1e-9 && c.bound_violation <= 0.0,
        "{c:?}"
    );
}

#[test]
fn the_simulation_is_accurate_on_a_known_motion() {
    // x'' = cos t from rest: x = 1 - cos t, x' = sin t.
    let x = simulate(
        &DoubleIntegrator,
        &[0.0, 0.0],
        0.0,
        3.0,
        &|t| vec![t.cos()],
        1e-12,
    )
    .unwrap();
    assert!((x[0] - (1.0 - 3f64.cos())).abs() < 1e-10, "{x:?}");
    assert!((x[1] - 3f64.sin()).abs() < 1e-10, "{x:?}");
}
