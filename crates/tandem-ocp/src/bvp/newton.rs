//! Damped Newton on the collocation equations, with the affine-invariant merit
//! `|J^-1 r|^2` (Ascher, Mattheij and Russell, "Numerical Solution of Boundary Value Problems
//! for Ordinary Differential Equations") and reuse of the Jacobian after full steps.

use faer::MatMut;
use faer::linalg::solvers::Solve;

use super::collocation::{Collocation, Rhs};
use super::jacobian::SystemJacobian;
use super::problem::BvpProblem;
use super::settings::BvpError;

/// Armijo constant of the backtracking.
const SIGMA: f64 = 0.2;
/// Step reduction factor.
const TAU: f64 = 0.5;
/// Backtracking steps (smallest step `TAU^TRIALS`).
const TRIALS: usize = 4;

/// What ended a Newton solve.
pub(crate) enum NewtonEnd {
    /// Converged, or ran out of iterations: the caller judges by the residuals.
    Done,
    /// The Jacobian could not be factored or gave a non-finite step.
    Singular,
}

/// Buffers of one mesh's Newton solve.
pub(crate) struct Newton {
    pub jac: SystemJacobian,
    step: Vec<f64>,
    step_new: Vec<f64>,
    y_new: Vec<f64>,
    p_new: Vec<f64>,
}

impl Newton {
    pub fn new(n: usize, k: usize, m: usize) -> Result<Self, BvpError> {
        Ok(Self {
            jac: SystemJacobian::new(n, k, m)?,
            step: vec![0.0; m * n + k],
            step_new: vec![0.0; m * n + k],
            y_new: vec![0.0; m * n],
            p_new: vec![0.0; k],
        })
    }

    /// Solves the collocation equations on mesh `x` from `(y, p)` in place; `col` holds the
    /// state at the final iterate on return. `tol` is the BVP tolerance, `bc_tol` that of the
    /// boundary residuals.
    #[allow(clippy::too_many_arguments)]
    pub fn solve<P: BvpProblem + ?Sized>(
        &mut self,
        rhs: &Rhs<'_, P>,
        x: &[f64],
        y: &mut [f64],
        p: &mut [f64],
        col: &mut Collocation,
        tol: f64,
        bc_tol: f64,
        max_iterations: usize,
        max_jacobians: usize,
    ) -> NewtonEnd {
        let n = rhs.n;
        let m = x.len();
        let size = m * n + rhs.k;
        col.eval(rhs, x, y, p);
        let mut jacobians = 0;
        let mut recompute = true;
        let mut lu = None;
        let mut cost = 0.0;
        for _ in 0..max_iterations {
            if recompute {
                self.jac.assemble(rhs, x, y, p, col);
                jacobians += 1;
                match self.jac.factor() {
                    Ok(f) => lu = Some(f),
                    Err(_) => return NewtonEnd::Singular,
                }
                let Some(lu) = lu.as_ref() else {
                    return NewtonEnd::Singular;
                };
                self.step.copy_from_slice(&col.res);
                lu.solve_in_place(MatMut::from_column_major_slice_mut(&mut self.step, size, 1));
                if self.step.iter().any(|v| !v.is_finite()) {
                    return NewtonEnd::Singular;
                }
                cost = dot(&self.step, &self.step);
            }
            let Some(lu) = lu.as_ref() else {
                return NewtonEnd::Singular;
            };
            let mut alpha = 1.0;
            let mut accepted = false;
            for trial in 0..=TRIALS {
                for (dst, (&v, &s)) in self.y_new.iter_mut().zip(y.iter().zip(&self.step)) {
                    *dst = v - alpha * s;
                }
                rhs.project_left(&mut self.y_new[..n]);
                for (dst, (&v, &s)) in self.p_new.iter_mut().zip(p.iter().zip(&self.step[m * n..]))
                {
                    *dst = v - alpha * s;
                }
                col.eval(rhs, x, &self.y_new, &self.p_new);
                self.step_new.copy_from_slice(&col.res);
                lu.solve_in_place(MatMut::from_column_major_slice_mut(
                    &mut self.step_new,
                    size,
                    1,
                ));
                let cost_new = dot(&self.step_new, &self.step_new);
                accepted = cost_new.is_finite();
                if accepted && cost_new < (1.0 - 2.0 * alpha * SIGMA) * cost {
                    break;
                }
                if trial < TRIALS {
                    alpha *= TAU;
                }
            }
            if !accepted {
                // Every trial point gave a non-finite residual: keep the last finite iterate.
                col.eval(rhs, x, y, p);
                return NewtonEnd::Done;
            }
            y.copy_from_slice(&self.y_new);
            p.copy_from_slice(&self.p_new);
            if jacobians == max_jacobians {
                break;
            }
            if converged(x, col, n, tol, bc_tol) {
                break;
            }
            if alpha == 1.0 {
                std::mem::swap(&mut self.step, &mut self.step_new);
                cost = dot(&self.step, &self.step);
                recompute = false;
            } else {
                recompute = true;
            }
        }
        NewtonEnd::Done
    }
}

/// Newton's stopping test: collocation residuals (which are `2 h / 3` times the relative
/// residual at the midpoints) 1.5 orders below `tol`, and boundary residuals below `bc_tol`.
fn converged(x: &[f64], col: &Collocation, n: usize, tol: f64, bc_tol: f64) -> bool {
    let m = x.len();
    for i in 0..m - 1 {
        let tol_r = 2.0 / 3.0 * (x[i + 1] - x[i]) * 5e-2 * tol;
        for j in 0..n {
            let e = i * n + j;
            if col.res[e].abs() >= tol_r * (1.0 + col.f_mid[e].abs()) {
                return false;
            }
        }
    }
    col.res[(m - 1) * n..].iter().all(|r| r.abs() < bc_tol)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
