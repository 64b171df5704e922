//! Outcomes other than convergence, input errors, and finite-difference Jacobians.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use tandem_ocp::bvp::{
    BvpError, BvpProblem, BvpSettings, BvpStatus, FiniteDifference, collocation_jacobian, solve_bvp,
};

/// `eps y'' + t y' = 0` on `[-1, 1]`, `y(-1) = -1`, `y(1) = 1`.
struct TurningPoint {
    eps: f64,
}

impl BvpProblem for TurningPoint {
    fn n(&self) -> usize {
        2
    }
    fn f(&self, t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[1];
        out[1] = -t * y[1] / self.eps;
    }
    fn bc(&self, ya: &[f64], yb: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = ya[0] + 1.0;
        out[1] = yb[0] - 1.0;
    }
}

fn linspace(a: f64, b: f64, m: usize) -> Vec<f64> {
    (0..m)
        .map(|i| a + (b - a) * i as f64 / (m - 1) as f64)
        .collect()
}

#[test]
fn tiny_node_limit_gives_node_limit() {
    let x = linspace(-1.0, 1.0, 11);
    let y: Vec<f64> = x.iter().flat_map(|&t| [t, 1.0]).collect();
    let settings = BvpSettings {
        max_nodes: 40,
        ..BvpSettings::default()
    };
    let sol = solve_bvp(&TurningPoint { eps: 1e-4 }, &x, &y, &[], &settings).unwrap();
    match sol.status {
        BvpStatus::NodeLimit {
            nodes,
            max_residual,
        } => {
            assert!(nodes <= 40);
            assert_eq!(nodes, sol.nodes());
            assert!(max_residual > settings.tol);
        }
        other => panic!("expected NodeLimit, got {other:?}"),
    }
}

/// `y'' = 0` with `y'(0) = y'(1) = 0`: `y` is determined only up to a constant.
struct Neumann;

impl BvpProblem for Neumann {
    fn n(&self) -> usize {
        2
    }
    fn f(&self, _t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[1];
        out[1] = 0.0;
    }
    fn bc(&self, ya: &[f64], yb: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = ya[1];
        out[1] = yb[1];
    }
}

#[test]
fn singular_jacobian_is_reported() {
    let x = linspace(0.0, 1.0, 6);
    let y: Vec<f64> = x.iter().flat_map(|&t| [t, 1.0]).collect();
    let sol = solve_bvp(&Neumann, &x, &y, &[], &BvpSettings::default()).unwrap();
    assert_eq!(sol.status, BvpStatus::SingularJacobian);
    assert!(!sol.converged());
}

/// A problem whose right-hand side is NaN.
struct NanRhs;

impl BvpProblem for NanRhs {
    fn n(&self) -> usize {
        1
    }
    fn f(&self, _t: f64, _y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = f64::NAN;
    }
    fn bc(&self, ya: &[f64], _yb: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = ya[0];
    }
}

#[test]
fn bad_inputs_are_errors() {
    let p = TurningPoint { eps: 0.1 };
    let s = BvpSettings::default();
    let x = linspace(-1.0, 1.0, 5);
    let y = vec![0.0; 10];
    assert_eq!(
        solve_bvp(&p, &[0.0], &[0.0, 0.0], &[], &s).unwrap_err(),
        BvpError::MeshTooShort(1)
    );
    let bad_x = [-1.0, 0.0, 0.0, 0.5, 1.0];
    assert!(matches!(
        solve_bvp(&p, &bad_x, &y, &[], &s),
        Err(BvpError::MeshNotIncreasing { index: 2, .. })
    ));
    let decreasing = [1.0, 0.5, 0.0, -0.5, -1.0];
    assert!(matches!(
        solve_bvp(&p, &decreasing, &y, &[], &s),
        Err(BvpError::MeshNotIncreasing { index: 1, .. })
    ));
    assert!(matches!(
        solve_bvp(&p, &x, &y[..9], &[], &s),
        Err(BvpError::WrongLength {
            expected: 10,
            got: 9,
            ..
        })
    ));
    assert!(matches!(
        solve_bvp(&p, &x, &y, &[1.0], &s),
        Err(BvpError::WrongLength {
            expected: 0,
            got: 1,
            ..
        })
    ));
    let mut y_nan = y.clone();
    y_nan[3] = f64::NAN;
    assert!(matches!(
        solve_bvp(&p, &x, &y_nan, &[], &s),
        Err(BvpError::NonFinite(_))
    ));
    let x_nan = [-1.0, f64::NAN, 0.0, 0.5, 1.0];
    assert!(matches!(
        solve_bvp(&p, &x_nan, &y, &[], &s),
        Err(BvpError::NonFinite(_))
    ));
    assert!(matches!(
        solve_bvp(&NanRhs, &x, &[0.0; 5], &[], &s),
        Err(BvpError::NonFinite(_))
    ));
    let bad_tol = BvpSettings {
        tol: 0.0,
        ..BvpSettings::default()
    };
    assert!(matches!(
        solve_bvp(&p, &x, &y, &[], &bad_tol),
        Err(BvpError::BadSettings(_))
    ));
    let bad_nodes = BvpSettings {
        max_nodes: 3,
        ..BvpSettings::default()
    };
    assert!(matches!(
        solve_bvp(&p, &x, &y, &[], &bad_nodes),
        Err(BvpError::BadSettings(_))
    ));
    // The messages say what is wrong.
    let msg = solve_bvp(&p, &bad_x, &y, &[], &s).unwrap_err().to_string();
    assert!(msg.contains("strictly increasing"), "{msg}");
}

/// `y0' = y1`, `y1' = -k^2 y0 + t y0^3 + k y1 / 4` with `k` unknown, and the Emden-like
/// singular term `S = [[0, 0], [0, -2]]` optional; exact Jacobians.
struct Exact {
    s: Option<[f64; 4]>,
}

impl BvpProblem for Exact {
    fn n(&self) -> usize {
        2
    }
    fn k(&self) -> usize {
        1
    }
    fn f(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = y[1];
        out[1] = -p[0] * p[0] * y[0] + t * y[0].powi(3) + 0.25 * p[0] * y[1];
    }
    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = ya[0] * ya[1] + yb[1];
        out[1] = yb[0] - p[0] * 0.1;
        out[2] = ya[1] * p[0] - 1.0 + ya[0].sin();
    }
    fn jacobian_f(
        &self,
        t: f64,
        y: &[f64],
        p: &[f64],
        df_dy: &mut [f64],
        df_dp: &mut [f64],
    ) -> bool {
        df_dy.copy_from_slice(&[0.0, 1.0, -p[0] * p[0] + 3.0 * t * y[0] * y[0], 0.25 * p[0]]);
        df_dp.copy_from_slice(&[0.0, -2.0 * p[0] * y[0] + 0.25 * y[1]]);
        true
    }
    fn jacobian_bc(
        &self,
        ya: &[f64],
        _yb: &[f64],
        p: &[f64],
        dya: &mut [f64],
        dyb: &mut [f64],
        dp: &mut [f64],
    ) -> bool {
        dya.copy_from_slice(&[ya[1], ya[0], 0.0, 0.0, ya[0].cos(), p[0]]);
        dyb.copy_from_slice(&[0.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
        dp.copy_from_slice(&[0.0, -0.1, ya[1]]);
        true
    }
    fn singular_term(&self) -> Option<&[f64]> {
        self.s.as_ref().map(|s| &s[..])
    }
}

#[test]
fn finite_difference_jacobian_agrees_with_exact() {
    let x = [0.0, 0.1, 0.25, 0.5, 0.8, 1.0];
    let y: Vec<f64> = x
        .iter()
        .flat_map(|&t: &f64| [0.3 + t.sin(), 0.7 - t * t])
        .collect();
    let p = [2.5];
    for s in [None, Some([0.0, 0.0, 0.0, -2.0])] {
        let problem = Exact { s };
        let exact = collocation_jacobian(&problem, &x, &y, &p).unwrap();
        let fd = collocation_jacobian(&FiniteDifference(&problem), &x, &y, &p).unwrap();
        assert_eq!(exact.len(), (2 * x.len() + 1).pow(2));
        let mut worst = 0.0f64;
        for (a, b) in exact.iter().zip(&fd) {
            worst = worst.max((a - b).abs() / (1.0 + a.abs()));
        }
        eprintln!(
            "singular term {:?}: max rel. difference FD vs exact {worst:.2e}",
            s.is_some()
        );
        assert!(worst < 1e-6, "FD Jacobian differs by {worst:e}");
        // And the exact Jacobian is not trivially equal to anything: it has the p column.
        let size = 2 * x.len() + 1;
        assert!((0..size - 1).any(|r| exact[r * size + size - 1] != 0.0));
    }
}

/// `y' = 0` with the unsatisfiable `y(a)^2 + 1 = 0`.
struct Unsatisfiable;

impl BvpProblem for Unsatisfiable {
    fn n(&self) -> usize {
        1
    }
    fn f(&self, _t: f64, _y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = 0.0;
    }
    fn bc(&self, ya: &[f64], _yb: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = ya[0] * ya[0] + 1.0;
    }
}

#[test]
fn unsatisfiable_boundary_condition_is_not_converged() {
    let x = linspace(0.0, 1.0, 5);
    let sol = solve_bvp(&Unsatisfiable, &x, &[0.7; 5], &[], &BvpSettings::default()).unwrap();
    match sol.status {
        BvpStatus::NotConverged {
            max_bc_residual, ..
        } => {
            assert!(max_bc_residual >= 1.0);
            assert_eq!(max_bc_residual, sol.max_bc_residual);
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
}
