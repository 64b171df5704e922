//! The minimum principle's conditions: the control minimizes the Hamiltonian over its box (KKT
//! on random QPs), the costate rate is minus the total derivative of the minimized Hamiltonian
//! (finite differences on a nonlinear system with speed-dependent bounds), the smooth clip tends
//! to the exact one, the boundary residuals, and bad problem data.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tandem_ocp::ocp::control::{BoxQp, smooth_clip};
use tandem_ocp::ocp::{
    Boundary, ControlBounds, ControlSystem, EndCondition, OcpError, OptimalControlProblem,
    QuadraticCost, Saturation,
};

/// Two coupled nonlinear joints: `x = [q1, q2, qd1, qd2]`,
/// `qdd1 = -sin q1 + 0.3 q2 qd2 + u1`, `qdd2 = -q1 q2 + (1 + 0.5 cos q1) u2`.
struct TwoJoints;

impl ControlSystem for TwoJoints {
    fn state_len(&self) -> usize {
        4
    }
    fn control_len(&self) -> usize {
        2
    }
    fn dynamics(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        out: &mut [f64],
    ) -> tandem_ocp::ocp::Result<()> {
        out[0] = x[2];
        out[1] = x[3];
        out[2] = -x[0].sin() + 0.3 * x[1] * x[3] + u[0];
        out[3] = -x[0] * x[1] + (1.0 + 0.5 * x[0].cos()) * u[1];
        Ok(())
    }
    fn input_matrix(
        &self,
        _t: f64,
        x: &[f64],
        g: &mut DMatrix<f64>,
    ) -> tandem_ocp::ocp::Result<()> {
        g.fill(0.0);
        g[(2, 0)] = 1.0;
        g[(3, 1)] = 1.0 + 0.5 * x[0].cos();
        Ok(())
    }
    fn state_jacobian(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        fx: &mut DMatrix<f64>,
    ) -> tandem_ocp::ocp::Result<()> {
        fx.fill(0.0);
        fx[(0, 2)] = 1.0;
        fx[(1, 3)] = 1.0;
        fx[(2, 0)] = -x[0].cos();
        fx[(2, 1)] = 0.3 * x[3];
        fx[(2, 3)] = 0.3 * x[1];
        fx[(3, 0)] = -x[1] - 0.5 * x[0].sin() * u[1];
        fx[(3, 1)] = -x[0];
        Ok(())
    }
}

fn problem(r: DMatrix<f64>, saturation: Saturation) -> OptimalControlProblem<TwoJoints> {
    OptimalControlProblem {
        system: TwoJoints,
        cost: QuadraticCost {
            state_weight: DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
                0.5, 0.0, 2.0, 1.0,
            ])),
            control_weight: r,
        },
        // The paper's kind of bound: U+- = +-K1 - K2 qdot on each joint's speed.
        bounds: ControlBounds::motor_lines(&[1.5, 2.0], &[3.5, 2.5], &[2, 3], 4).unwrap(),
        boundary: Boundary {
            start: vec![EndCondition::Fixed(0.1); 4],
            end: vec![
                EndCondition::Fixed(1.0),
                EndCondition::Free,
                EndCondition::Fixed(0.0),
                EndCondition::Free,
            ],
        },
        t_final: 2.0,
        saturation,
    }
}

fn random_spd(rng: &mut ChaCha8Rng, n: usize) -> DMatrix<f64> {
    let a = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
    &a * a.transpose() + DMatrix::identity(n, n) * 0.2
}

/// The minimized Hamiltonian `min over the box of H(x, u, lambda)`.
fn min_h(p: &OptimalControlProblem<TwoJoints>, x: &[f64], lambda: &[f64]) -> f64 {
    let mut ws = p.workspace();
    let c = p.control(0.0, x, lambda, &mut ws).unwrap();
    p.hamiltonian(0.0, x, lambda, &c.u, &mut ws).unwrap()
}

#[test]
fn the_box_qp_meets_the_kkt_conditions_on_random_problems() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut on_bounds = 0;
    for case in 0..400 {
        let n = 1 + case % 5;
        let r = random_spd(&mut rng, n);
        let c: Vec<f64> = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
        let lo: Vec<f64> = (0..n).map(|_| rng.random_range(-1.5..0.0)).collect();
        let hi: Vec<f64> = lo.iter().map(|l| l + rng.random_range(0.1..2.0)).collect();
        let mut u = vec![0.0; n];
        BoxQp::new(&r).solve(&c, &lo, &hi, &mut u);
        for i in 0..n {
            assert!(
                u[i] >= lo[i] && u[i] <= hi[i],
                "case {case}: u {u:?} outside the box"
            );
            let g: f64 = c[i] + (0..n).map(|j| r[(i, j)] * u[j]).sum::<f64>();
            if u[i] <= lo[i] {
                assert!(
                    g >= -1e-9,
                    "case {case}: control {i} on its lower bound, gradient {g}"
                );
                on_bounds += 1;
            } else if u[i] >= hi[i] {
                assert!(
                    g <= 1e-9,
                    "case {case}: control {i} on its upper bound, gradient {g}"
                );
                on_bounds += 1;
            } else {
                assert!(
                    g.abs() <= 1e-9,
                    "case {case}: free control {i}, gradient {g}"
                );
            }
        }
        // No sampled feasible point does better (KKT is sufficient; this is the cross-check).
        let obj = |v: &[f64]| {
            let mut s = 0.0;
            for i in 0..n {
                s += c[i] * v[i];
                for j in 0..n {
                    s += 0.5 * v[i] * r[(i, j)] * v[j];
                }
            }
            s
        };
        let best = obj(&u);
        for _ in 0..200 {
            let v: Vec<f64> = (0..n).map(|i| rng.random_range(lo[i]..hi[i])).collect();
            assert!(
                obj(&v) >= best - 1e-12,
                "case {case}: a sampled point beats the QP"
            );
        }
    }
    assert!(
        on_bounds > 100,
        "the random problems must exercise the bounds ({on_bounds})"
    );
}

#[test]
fn the_diagonal_box_qp_is_the_clipped_minimizer() {
    let r = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.1, 0.4]));
    let mut u = vec![0.0; 2];
    BoxQp::new(&r).solve(&[0.5, -0.02], &[-1.0, -1.0], &[1.0, 1.0], &mut u);
    assert_eq!(u[0], -1.0);
    assert!((u[1] - 0.05).abs() < 1e-15, "{u:?}");
}

#[test]
fn the_smooth_clip_tends_to_the_clip_and_its_derivatives_match_differences() {
    for &(v, lo, hi) in &[
        (0.3, -1.0, 1.0),
        (2.0, -1.0, 1.0),
        (-4.0, -1.0, 0.5),
        (0.99, -1.0, 1.0),
    ] {
        let exact = f64::clamp(v, lo, hi);
        let (u, _, _) = smooth_clip(v, lo, hi, 1e-9);
        assert!(
            (u - exact).abs() < 1e-8,
            "{v} in [{lo}, {hi}]: {u} vs {exact}"
        );
        let eps = 0.05;
        let (_, d_lo, d_hi) = smooth_clip(v, lo, hi, eps);
        let h = 1e-6;
        let fd_lo =
            (smooth_clip(v, lo + h, hi, eps).0 - smooth_clip(v, lo - h, hi, eps).0) / (2.0 * h);
        let fd_hi =
            (smooth_clip(v, lo, hi + h, eps).0 - smooth_clip(v, lo, hi - h, eps).0) / (2.0 * h);
        assert!((d_lo - fd_lo).abs() < 1e-7 && (d_hi - fd_hi).abs() < 1e-7);
    }
    let (u, d_lo, d_hi) = smooth_clip(3.0, f64::NEG_INFINITY, f64::INFINITY, 0.1);
    assert_eq!((u, d_lo, d_hi), (3.0, 0.0, 0.0));
}

/// `lambda' = -dH*/dx` where `H*(x, lambda) = min over the box of H`: free controls, controls
/// on a bound that moves with the joint speed, diagonal and full `R`.
#[test]
fn the_costate_rate_is_minus_the_gradient_of_the_minimized_hamiltonian() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let full = DMatrix::from_row_slice(2, 2, &[0.3, 0.1, 0.1, 0.2]);
    let diagonal = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.1, 0.1]));
    let mut saturated = 0;
    for case in 0..300 {
        let r = if case % 2 == 0 {
            diagonal.clone()
        } else {
            full.clone()
        };
        let p = problem(r, Saturation::Exact);
        let x: Vec<f64> = (0..4).map(|_| rng.random_range(-1.0..1.0)).collect();
        let lambda: Vec<f64> = (0..4).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut ws = p.workspace();
        let c = p.control(0.0, &x, &lambda, &mut ws).unwrap();
        let margin = (0..2)
            .map(|i| (c.u[i] - c.lower[i]).min(c.upper[i] - c.u[i]))
            .fold(f64::INFINITY, f64::min);
        if margin == 0.0 {
            saturated += 1;
        }
        let mut y = x.clone();
        y.extend_from_slice(&lambda);
        let mut rate = vec![0.0; 8];
        p.tpbvp_rhs(0.0, &y, &mut rate, &mut ws).unwrap();
        let mut f = vec![0.0; 4];
        p.system.dynamics(0.0, &x, &c.u, &mut f).unwrap();
        assert_eq!(
            &rate[..4],
            &f[..],
            "case {case}: the state rate is f(x, u*)"
        );
        let h = 1e-6;
        for k in 0..4 {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += h;
            xm[k] -= h;
            let fd = (min_h(&p, &xp, &lambda) - min_h(&p, &xm, &lambda)) / (2.0 * h);
            assert!(
                (rate[4 + k] + fd).abs() < 1e-6 * (1.0 + fd.abs()),
                "case {case}, component {k}: costate rate {} vs -dH*/dx {}",
                rate[4 + k],
                -fd
            );
        }
    }
    assert!(
        saturated > 30,
        "the cases must exercise saturated controls ({saturated})"
    );
}

#[test]
fn the_smooth_saturation_costate_tends_to_the_exact_one() {
    let r = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.1, 0.1]));
    let exact = problem(r.clone(), Saturation::Exact);
    let y = [0.2, -0.3, 0.4, 0.1, 0.5, -0.2, 0.3, 0.8];
    let mut want = vec![0.0; 8];
    exact
        .tpbvp_rhs(0.0, &y, &mut want, &mut exact.workspace())
        .unwrap();
    let mut last = f64::INFINITY;
    for epsilon in [1e-1, 1e-2, 1e-3, 1e-4, 1e-6] {
        let p = problem(r.clone(), Saturation::Smooth { epsilon });
        let mut got = vec![0.0; 8];
        p.tpbvp_rhs(0.0, &y, &mut got, &mut p.workspace()).unwrap();
        let err = got
            .iter()
            .zip(&want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            err <= last,
            "epsilon {epsilon}: error {err} grew from {last}"
        );
        last = err;
    }
    assert!(last < 1e-5, "epsilon 1e-6 leaves {last}");
}

#[test]
fn fixed_ends_give_the_state_and_free_ends_the_costate() {
    let p = problem(DMatrix::identity(2, 2), Saturation::Exact);
    let ya = [0.1, 0.1, 0.1, 0.1, 9.0, 9.0, 9.0, 9.0];
    let yb = [1.5, 7.0, 0.25, 7.0, 9.0, 0.5, 9.0, -0.75];
    let mut res = vec![f64::NAN; 8];
    p.boundary_residual(&ya, &yb, &mut res);
    assert_eq!(res, vec![0.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.25, -0.75]);
}

#[test]
fn bad_problem_data_is_an_error_naming_the_field() {
    let message = |p: &OptimalControlProblem<TwoJoints>| match p.validate() {
        Err(OcpError::BadInput(m)) => m,
        other => panic!("not a bad-input error: {other:?}"),
    };
    let mut p = problem(
        DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]),
        Saturation::Exact,
    );
    assert!(message(&p).contains("control_weight (R) is not positive definite"));
    p.cost.control_weight = DMatrix::identity(2, 2);
    p.cost.state_weight[(1, 1)] = -1.0;
    assert!(message(&p).contains("state_weight (W) is not positive semi-definite"));
    p.cost.state_weight[(1, 1)] = 0.0;
    p.t_final = 0.0;
    assert!(message(&p).contains("t_final = 0 s"));
    p.t_final = 2.0;
    p.boundary.end.pop();
    assert!(message(&p).contains("boundary.end has 3 components"));
    p.boundary.end.push(EndCondition::Fixed(f64::NAN));
    assert!(message(&p).contains("boundary.end[3] = NaN"));
    p.boundary.end[3] = EndCondition::Free;
    p.saturation = Saturation::Smooth { epsilon: 0.1 };
    p.cost.control_weight = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.1, 1.0]);
    assert!(message(&p).contains("smooth saturation needs a diagonal"));
    p.saturation = Saturation::Exact;
    assert!(p.validate().is_ok());
    let bad = ControlBounds::motor_lines(&[10.0, 0.0], &[3.5, 3.5], &[2, 3], 4).unwrap_err();
    assert!(
        bad.to_string().contains("motor 1: stall torque 0 N m"),
        "{bad}"
    );
    let bad = ControlBounds::motor_lines(&[10.0], &[3.5], &[4], 4).unwrap_err();
    assert!(
        bad.to_string().contains("speed index 4 is outside"),
        "{bad}"
    );
    let bounds = ControlBounds::constant(vec![1.0, 0.0], vec![1.0, 1.0], 4);
    assert!(
        bounds
            .validate(4, 2)
            .unwrap_err()
            .to_string()
            .contains("control 0")
    );
}
