//! The driver: Newton on a mesh, residual estimate, refinement, until the residuals are below
//! tolerance or the node limit is reached.

use super::collocation::{Collocation, Rhs};
use super::mesh::{ResidualScratch, hermite, nodes_to_add, refine, rms_residuals};
use super::newton::{Newton, NewtonEnd};
use super::problem::BvpProblem;
use super::settings::{BvpError, BvpSettings, BvpSolution, BvpStatus};

/// Mesh iterations allowed without adding nodes while the boundary residuals stay above
/// `bc_tol`.
const MAX_MESH_ITERATIONS: usize = 10;

/// Solves `y' = f(t, y, p) (+ S y / (t - a))`, `bc(y(a), y(b), p) = 0` by collocation.
///
/// `x` is the initial mesh (length `m >= 2`, strictly increasing, `a = x[0]`, `b = x[m - 1]`),
/// `y` the initial guess at its nodes (node-major, length `m n`), `p` the initial guess of the
/// parameters (length `k`). Failing to converge is an outcome ([`BvpStatus`]); bad input is an
/// error.
pub fn solve_bvp<P: BvpProblem + ?Sized>(
    problem: &P,
    x: &[f64],
    y: &[f64],
    p: &[f64],
    settings: &BvpSettings,
) -> Result<BvpSolution, BvpError> {
    validate(problem, x, y, p, settings)?;
    let n = problem.n();
    let k = problem.k();
    let tol = settings.tol;
    let bc_tol = settings.bc_tol.unwrap_or(tol);
    let rhs = Rhs::new(problem, x[0]);

    let mut x = x.to_vec();
    let mut y = y.to_vec();
    let mut p = p.to_vec();
    rhs.project_left(&mut y[..n]);
    {
        let mut col = Collocation::new(n, k, x.len());
        col.eval(&rhs, &x, &y, &p);
        if col.f.iter().any(|v| !v.is_finite()) {
            return Err(BvpError::NonFinite("f at the initial guess"));
        }
        if col.res[(x.len() - 1) * n..].iter().any(|v| !v.is_finite()) {
            return Err(BvpError::NonFinite("bc at the initial guess"));
        }
    }

    let mut scratch = ResidualScratch::new(n);
    let mut rms = Vec::new();
    let mut iterations = 0;
    loop {
        let m = x.len();
        let mut col = Collocation::new(n, k, m);
        let mut newton = Newton::new(n, k, m)?;
        let end = newton.solve(
            &rhs,
            &x,
            &mut y,
            &mut p,
            &mut col,
            tol,
            bc_tol,
            settings.max_newton_iterations,
            settings.max_jacobian_evaluations,
        );
        iterations += 1;
        // Newton leaves `col` evaluated at the final iterate, whatever ended it.
        rms_residuals(&rhs, &x, &y, &p, &col, &mut scratch, &mut rms);
        let max_residual = rms.iter().copied().fold(0.0, f64::max);
        let max_bc_residual = col.res[(m - 1) * n..]
            .iter()
            .fold(0.0f64, |a, r| a.max(r.abs()));
        let finish = |status, x, y, yp, p, rms| {
            Ok(BvpSolution {
                status,
                n,
                x,
                y,
                yp,
                p,
                rms_residuals: rms,
                max_bc_residual,
                iterations,
            })
        };
        if matches!(end, NewtonEnd::Singular) {
            return finish(BvpStatus::SingularJacobian, x, y, col.f, p, rms);
        }
        let residual_ok = rms.iter().all(|&r| r <= tol);
        if !settings.refine {
            let status = if residual_ok && max_bc_residual <= bc_tol {
                BvpStatus::Converged
            } else {
                BvpStatus::NotConverged {
                    max_residual,
                    max_bc_residual,
                }
            };
            return finish(status, x, y, col.f, p, rms);
        }
        let added = nodes_to_add(&rms, tol);
        if m + added > settings.max_nodes {
            return finish(
                BvpStatus::NodeLimit {
                    nodes: m,
                    max_residual,
                },
                x,
                y,
                col.f,
                p,
                rms,
            );
        }
        if added > 0 {
            let x_new = refine(&x, &rms, tol);
            let mut y_new = vec![0.0; x_new.len() * n];
            for (i, &t) in x_new.iter().enumerate() {
                hermite(&x, &y, &col.f, n, t, &mut y_new[i * n..(i + 1) * n], None);
            }
            x = x_new;
            y = y_new;
        } else if max_bc_residual <= bc_tol {
            return finish(BvpStatus::Converged, x, y, col.f, p, rms);
        } else if iterations >= MAX_MESH_ITERATIONS {
            let status = BvpStatus::NotConverged {
                max_residual,
                max_bc_residual,
            };
            return finish(status, x, y, col.f, p, rms);
        }
    }
}

/// The Jacobian of the collocation system at `(x, y, p)` as a dense row-major matrix of size
/// `(m n + k) x (m n + k)` (rows: `m - 1` blocks of `n` collocation residuals, then `n + k`
/// boundary residuals; columns: node values node-major, then `p`). For checking Jacobians.
pub fn collocation_jacobian<P: BvpProblem + ?Sized>(
    problem: &P,
    x: &[f64],
    y: &[f64],
    p: &[f64],
) -> Result<Vec<f64>, BvpError> {
    validate(problem, x, y, p, &BvpSettings::default())?;
    let (n, k, m) = (problem.n(), problem.k(), x.len());
    let rhs = Rhs::new(problem, x[0]);
    let mut col = Collocation::new(n, k, m);
    col.eval(&rhs, x, y, p);
    let mut newton = Newton::new(n, k, m)?;
    newton.jac.assemble(&rhs, x, y, p, &col);
    Ok(newton.jac.dense())
}

fn validate<P: BvpProblem + ?Sized>(
    problem: &P,
    x: &[f64],
    y: &[f64],
    p: &[f64],
    settings: &BvpSettings,
) -> Result<(), BvpError> {
    let n = problem.n();
    let k = problem.k();
    if n == 0 {
        return Err(BvpError::EmptySystem);
    }
    if x.len() < 2 {
        return Err(BvpError::MeshTooShort(x.len()));
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(BvpError::NonFinite("the mesh x"));
    }
    if let Some(i) = (1..x.len()).find(|&i| x[i] <= x[i - 1]) {
        return Err(BvpError::MeshNotIncreasing {
            index: i,
            prev: x[i - 1],
            next: x[i],
        });
    }
    let check_len = |what, expected, got| {
        if expected == got {
            Ok(())
        } else {
            Err(BvpError::WrongLength {
                what,
                expected,
                got,
            })
        }
    };
    check_len("y (m n values, node-major)", x.len() * n, y.len())?;
    check_len("p", k, p.len())?;
    if let Some(s) = problem.singular_term() {
        check_len("the singular term S (n x n)", n * n, s.len())?;
        if s.iter().any(|v| !v.is_finite()) {
            return Err(BvpError::NonFinite("the singular term S"));
        }
    }
    if y.iter().any(|v| !v.is_finite()) {
        return Err(BvpError::NonFinite("the initial guess y"));
    }
    if p.iter().any(|v| !v.is_finite()) {
        return Err(BvpError::NonFinite("the initial guess p"));
    }
    if !(settings.tol.is_finite() && settings.tol > 0.0) {
        return Err(BvpError::BadSettings("tol must be positive and finite"));
    }
    if settings.bc_tol.is_some_and(|b| !(b.is_finite() && b > 0.0)) {
        return Err(BvpError::BadSettings("bc_tol must be positive and finite"));
    }
    if settings.max_newton_iterations == 0 || settings.max_jacobian_evaluations == 0 {
        return Err(BvpError::BadSettings(
            "max_newton_iterations and max_jacobian_evaluations must be at least 1",
        ));
    }
    if settings.max_nodes < x.len() {
        return Err(BvpError::BadSettings(
            "max_nodes is below the initial mesh size",
        ));
    }
    Ok(())
}
