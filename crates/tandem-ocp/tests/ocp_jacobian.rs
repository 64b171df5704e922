//! The exact Jacobian of the TPBVP's right-hand side (`tpbvp_jacobian`) against central
//! differences of `tpbvp_rhs` at seeded random states and costates, for the double integrator,
//! a nonlinear system with two controls and a state-dependent input matrix, and Korayem et
//! al.'s arm rigid and flexible; with the exact clip (diagonal `R`), the box QP (full `R`) and
//! smooth clips, under bounds that move with the state, at points where controls saturate and
//! where they do not. Points whose difference stencil crosses a change of the active set are
//! skipped (the right-hand side has a kink there), and the test asserts that enough points of
//! both kinds were compared.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::{DoubleIntegrator, korayem_system};
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tandem_ocp::ocp::{
    Boundary, ControlBounds, ControlSystem, Linearization, OptimalControlProblem, QuadraticCost,
    Result, Saturation,
};

/// The double integrator with its (trivial) linearization.
#[derive(Clone, Copy, Debug)]
struct LinearizedDoubleIntegrator;

impl ControlSystem for LinearizedDoubleIntegrator {
    fn state_len(&self) -> usize {
        2
    }
    fn control_len(&self) -> usize {
        1
    }
    fn dynamics(&self, t: f64, x: &[f64], u: &[f64], out: &mut [f64]) -> Result<()> {
        DoubleIntegrator.dynamics(t, x, u, out)
    }
    fn input_matrix(&self, t: f64, x: &[f64], g: &mut DMatrix<f64>) -> Result<()> {
        DoubleIntegrator.input_matrix(t, x, g)
    }
    fn state_jacobian(&self, t: f64, x: &[f64], u: &[f64], fx: &mut DMatrix<f64>) -> Result<()> {
        DoubleIntegrator.state_jacobian(t, x, u, fx)
    }
    fn linearize(
        &self,
        t: f64,
        x: &[f64],
        _lambda: &[f64],
        control: &mut dyn FnMut(&DMatrix<f64>, &mut [f64]),
        u: &mut [f64],
        lin: &mut Linearization,
    ) -> Result<bool> {
        self.input_matrix(t, x, &mut lin.fu)?;
        control(&lin.fu, u);
        self.dynamics(t, x, u, &mut lin.f)?;
        self.state_jacobian(t, x, u, &mut lin.fx)?;
        lin.lambda_fxx.fill(0.0);
        lin.lambda_fxu.fill(0.0);
        Ok(true)
    }
}

/// `x = [p, v]`, `f = [v + 0.2 u1 sin p, -sin p - 0.1 v^3 + (1 + 0.3 cos p) u0 + 0.5 v u1]`.
#[derive(Clone, Copy, Debug)]
struct Nonlinear;

impl ControlSystem for Nonlinear {
    fn state_len(&self) -> usize {
        2
    }
    fn control_len(&self) -> usize {
        2
    }
    fn dynamics(&self, _: f64, x: &[f64], u: &[f64], out: &mut [f64]) -> Result<()> {
        let (p, v) = (x[0], x[1]);
        out[0] = v + 0.2 * u[1] * p.sin();
        out[1] = -p.sin() - 0.1 * v.powi(3) + (1.0 + 0.3 * p.cos()) * u[0] + 0.5 * v * u[1];
        Ok(())
    }
    fn input_matrix(&self, _: f64, x: &[f64], g: &mut DMatrix<f64>) -> Result<()> {
        let (p, v) = (x[0], x[1]);
        g[(0, 0)] = 0.0;
        g[(0, 1)] = 0.2 * p.sin();
        g[(1, 0)] = 1.0 + 0.3 * p.cos();
        g[(1, 1)] = 0.5 * v;
        Ok(())
    }
    fn state_jacobian(&self, _: f64, x: &[f64], u: &[f64], fx: &mut DMatrix<f64>) -> Result<()> {
        let (p, v) = (x[0], x[1]);
        fx[(0, 0)] = 0.2 * u[1] * p.cos();
        fx[(0, 1)] = 1.0;
        fx[(1, 0)] = -p.cos() - 0.3 * p.sin() * u[0];
        fx[(1, 1)] = -0.3 * v * v + 0.5 * u[1];
        Ok(())
    }
    fn linearize(
        &self,
        t: f64,
        x: &[f64],
        l: &[f64],
        control: &mut dyn FnMut(&DMatrix<f64>, &mut [f64]),
        u: &mut [f64],
        lin: &mut Linearization,
    ) -> Result<bool> {
        let (p, v) = (x[0], x[1]);
        self.input_matrix(t, x, &mut lin.fu)?;
        control(&lin.fu, u);
        self.dynamics(t, x, u, &mut lin.f)?;
        self.state_jacobian(t, x, u, &mut lin.fx)?;
        lin.lambda_fxx[(0, 0)] =
            -0.2 * l[0] * u[1] * p.sin() + l[1] * (p.sin() - 0.3 * p.cos() * u[0]);
        lin.lambda_fxx[(0, 1)] = 0.0;
        lin.lambda_fxx[(1, 0)] = 0.0;
        lin.lambda_fxx[(1, 1)] = -0.6 * l[1] * v;
        lin.lambda_fxu[(0, 0)] = -0.3 * l[1] * p.sin();
        lin.lambda_fxu[(0, 1)] = 0.2 * l[0] * p.cos();
        lin.lambda_fxu[(1, 0)] = 0.0;
        lin.lambda_fxu[(1, 1)] = 0.5 * l[1];
        Ok(true)
    }
}

/// The saturations compared, with the control weight each uses.
fn saturations(nu: usize) -> Vec<(&'static str, Saturation, DMatrix<f64>)> {
    let diagonal = DMatrix::from_diagonal_element(nu, nu, 0.1);
    let mut out = vec![
        ("exact", Saturation::Exact, diagonal.clone()),
        (
            "smooth 0.5",
            Saturation::Smooth { epsilon: 0.5 },
            diagonal.clone(),
        ),
        (
            "smooth 0.05",
            Saturation::Smooth { epsilon: 0.05 },
            diagonal,
        ),
    ];
    if nu == 2 {
        let full = DMatrix::from_row_slice(2, 2, &[0.1, 0.04, 0.04, 0.15]);
        out.push(("box QP", Saturation::Exact, full));
    }
    out
}

/// Which controls sit on a bound at `y`.
fn active<S: ControlSystem>(problem: &OptimalControlProblem<S>, y: &[f64]) -> Vec<bool> {
    let nx = problem.system.state_len();
    let mut ws = problem.workspace();
    let c = problem.control(0.7, &y[..nx], &y[nx..], &mut ws).unwrap();
    (0..c.u.len())
        .map(|i| c.u[i] <= c.lower[i] || c.u[i] >= c.upper[i])
        .collect()
}

/// Compares at `points` random `y` drawn by `draw`; returns (points compared with a control
/// on a bound, points compared with every control free).
fn compare<S: ControlSystem + Clone>(
    name: &str,
    system: S,
    bounds: &ControlBounds,
    points: usize,
    mut draw: impl FnMut(&mut ChaCha8Rng) -> Vec<f64>,
) -> (usize, usize) {
    let nx = system.state_len();
    let nu = system.control_len();
    let n = 2 * nx;
    let mut r = ChaCha8Rng::seed_from_u64(3);
    let (mut saturated, mut free) = (0, 0);
    for (label, saturation, r_weight) in saturations(nu) {
        let w: Vec<f64> = (0..nx).map(|i| 0.5 + 0.1 * i as f64).collect();
        let mut cost = QuadraticCost::diagonal(&w, &vec![0.1; nu]);
        cost.control_weight = r_weight;
        let problem = OptimalControlProblem {
            system: system.clone(),
            cost,
            bounds: bounds.clone(),
            boundary: Boundary::fixed(&vec![0.0; nx], &vec![0.0; nx]),
            t_final: 2.0,
            saturation,
        };
        problem.validate().unwrap();
        let mut ws = problem.workspace();
        let mut jac = vec![0.0; n * n];
        let (mut plus, mut minus) = (vec![0.0; n], vec![0.0; n]);
        let mut worst = 0.0f64;
        for _ in 0..points {
            let y = draw(&mut r);
            let t = 0.7;
            assert!(problem.tpbvp_jacobian(t, &y, &mut jac, &mut ws).unwrap());
            let set = active(&problem, &y);
            let mut kink = false;
            let mut fd = vec![0.0; n * n];
            for k in 0..n {
                let h = 1e-6 * (1.0 + y[k].abs());
                let (mut yp, mut ym) = (y.clone(), y.clone());
                yp[k] += h;
                ym[k] -= h;
                if matches!(saturation, Saturation::Exact)
                    && (active(&problem, &yp) != set || active(&problem, &ym) != set)
                {
                    kink = true;
                    break;
                }
                problem.tpbvp_rhs(t, &yp, &mut plus, &mut ws).unwrap();
                problem.tpbvp_rhs(t, &ym, &mut minus, &mut ws).unwrap();
                for row in 0..n {
                    fd[row * n + k] = (plus[row] - minus[row]) / (2.0 * h);
                }
            }
            if kink {
                continue;
            }
            // The smooth clips saturate softly: count a control within one width of a bound.
            let mut ws2 = problem.workspace();
            let c = problem.control(t, &y[..nx], &y[nx..], &mut ws2).unwrap();
            let width = match saturation {
                Saturation::Smooth { epsilon } => epsilon,
                Saturation::Exact => 0.0,
            };
            let on = (0..nu).any(|i| c.u[i] <= c.lower[i] + width || c.u[i] >= c.upper[i] - width);
            if on {
                saturated += 1;
            } else {
                free += 1;
            }
            let scale = fd.iter().fold(1.0f64, |a, v| a.max(v.abs()));
            let e = fd
                .iter()
                .zip(&jac)
                .fold(0.0f64, |a, (f, j)| a.max((f - j).abs()))
                / scale;
            worst = worst.max(e);
            assert!(
                e < 1e-6,
                "{name}, {label}: the Jacobian differs from central differences by {e:e} at {y:?} (saturated: {on})"
            );
        }
        println!("{name}, {label}: worst {worst:.1e}");
    }
    (saturated, free)
}

fn check_counts(name: &str, (saturated, free): (usize, usize)) {
    println!("{name}: {saturated} points with a control on a bound, {free} with none");
    assert!(
        saturated >= 5 && free >= 5,
        "{name}: too few points of a kind ({saturated} saturated, {free} free)"
    );
}

#[test]
fn the_double_integrators_jacobian_matches_differences() {
    let bounds = ControlBounds::motor_lines(&[1.0], &[2.0], &[1], 2).unwrap();
    let counts = compare(
        "double integrator",
        LinearizedDoubleIntegrator,
        &bounds,
        40,
        |r| {
            // Costates that put the unclipped torque both inside and outside the bounds.
            let mut y: Vec<f64> = (0..4).map(|_| r.random_range(-1.5..1.5)).collect();
            y[2] *= 0.2;
            y[3] *= 0.2;
            y
        },
    );
    check_counts("double integrator", counts);
}

#[test]
fn a_nonlinear_systems_jacobian_matches_differences() {
    let bounds = ControlBounds::motor_lines(&[1.0, 1.5], &[2.0, 3.0], &[1, 1], 2).unwrap();
    let counts = compare("nonlinear", Nonlinear, &bounds, 40, |r| {
        // Costates that put the unclipped torque both inside and outside the bounds.
        let mut y: Vec<f64> = (0..4).map(|_| r.random_range(-1.5..1.5)).collect();
        y[2] *= 0.2;
        y[3] *= 0.2;
        y
    });
    check_counts("nonlinear", counts);
}

fn arm_draw(na: usize) -> impl FnMut(&mut ChaCha8Rng) -> Vec<f64> {
    move |r| {
        let mut y = vec![0.0; 4 * na];
        for i in 0..na {
            let joint = i < 2;
            y[i] = if joint {
                r.random_range(0.0..3.0)
            } else {
                r.random_range(-0.02..0.02)
            };
            y[na + i] = if joint {
                r.random_range(-3.0..3.0)
            } else {
                r.random_range(-0.3..0.3)
            };
            // Costates of the size the sweep meets: torques from well inside the bounds to
            // far beyond them.
            y[2 * na + i] = r.random_range(-3.0..3.0);
            y[3 * na + i] = r.random_range(-2.0..2.0);
        }
        y
    }
}

#[test]
fn the_arms_jacobian_matches_differences() {
    for flexible in [false, true] {
        let sys = korayem_system(flexible);
        let na = sys.arm.n_arm();
        let bounds =
            ControlBounds::motor_lines(&[10.0, 10.0], &[3.5, 3.5], &[na, na + 1], 2 * na).unwrap();
        let name = if flexible {
            "flexible arm"
        } else {
            "rigid arm"
        };
        let counts = compare(name, sys, &bounds, 30, arm_draw(na));
        check_counts(name, counts);
    }
}
