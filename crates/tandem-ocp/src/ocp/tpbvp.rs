//! The minimum principle's two-point boundary value problem as a [`BvpProblem`], and its
//! solution by collocation ([`solve`]).

use super::check::Samples;
use super::{ControlSystem, OcpError, OptimalControlProblem, Result, Workspace};
use crate::bvp::{BvpProblem, BvpSettings, BvpSolution, solve_bvp};
use std::cell::{Cell, RefCell};

/// `y = [x; lambda]` (length `2 nx`), `y' = [f(t, x, u*); -dH/dx]`, the end conditions of the
/// problem; no unknown parameters. The Jacobian of `y'` is exact when the system provides
/// [`ControlSystem::linearize`] ([`OptimalControlProblem::tpbvp_jacobian`]), by finite
/// differences otherwise. A system that cannot be evaluated at a state makes the
/// right-hand side NaN there (the solver then stops with its reason) and keeps the first error
/// for [`Tpbvp::take_error`].
pub struct Tpbvp<'a, S> {
    problem: &'a OptimalControlProblem<S>,
    ws: RefCell<Workspace>,
    error: RefCell<Option<OcpError>>,
    /// Whether the system gives exact Jacobians (until it first says it does not).
    exact: Cell<bool>,
}

impl<'a, S: ControlSystem> Tpbvp<'a, S> {
    /// The TPBVP of `problem`.
    pub fn new(problem: &'a OptimalControlProblem<S>) -> Self {
        Self {
            problem,
            ws: RefCell::new(problem.workspace()),
            error: RefCell::new(None),
            exact: Cell::new(true),
        }
    }

    /// The first evaluation error, if any.
    pub fn take_error(&self) -> Option<OcpError> {
        self.error.borrow_mut().take()
    }
}

impl<S: ControlSystem> BvpProblem for Tpbvp<'_, S> {
    fn n(&self) -> usize {
        self.problem.tpbvp_len()
    }

    fn f(&self, t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        let mut ws = self.ws.borrow_mut();
        if let Err(e) = self.problem.tpbvp_rhs(t, y, out, &mut ws) {
            out.fill(f64::NAN);
            self.error.borrow_mut().get_or_insert(e);
        }
    }

    fn jacobian_f(
        &self,
        t: f64,
        y: &[f64],
        _p: &[f64],
        df_dy: &mut [f64],
        _df_dp: &mut [f64],
    ) -> bool {
        if !self.exact.get() {
            return false;
        }
        let mut ws = self.ws.borrow_mut();
        match self.problem.tpbvp_jacobian(t, y, df_dy, &mut ws) {
            Ok(exact) => {
                self.exact.set(exact);
                exact
            }
            Err(e) => {
                df_dy.fill(f64::NAN);
                self.error.borrow_mut().get_or_insert(e);
                true
            }
        }
    }

    fn bc(&self, ya: &[f64], yb: &[f64], _p: &[f64], out: &mut [f64]) {
        self.problem.boundary_residual(ya, yb, out);
    }
}

/// A solution of the TPBVP: the collocation solver's result, and the cost of the motion.
#[derive(Clone, Debug)]
pub struct OcpSolution {
    /// The solver's result (mesh, `y = [x; lambda]` at the nodes, status, residuals).
    pub bvp: BvpSolution,
    /// `J = integral of 1/2 (x' W x + u' R u) dt` along the collocation solution (Simpson's
    /// rule on each mesh interval, with the midpoint from the solution's interpolant).
    pub cost: f64,
}

impl OcpSolution {
    /// `count` (at least 2) uniform samples in time of the state, costate and control.
    pub fn samples<S: ControlSystem>(
        &self,
        problem: &OptimalControlProblem<S>,
        count: usize,
    ) -> Result<Samples> {
        let nx = problem.system.state_len();
        let count = count.max(2);
        let mut ws = problem.workspace();
        let mut out = Samples::default();
        for i in 0..count {
            let t = problem.t_final * i as f64 / (count - 1) as f64;
            let y = self.bvp.sol_vec(t);
            let c = problem.control(t, &y[..nx], &y[nx..], &mut ws)?;
            out.t.push(t);
            out.x.push(y[..nx].to_vec());
            out.lambda.push(y[nx..].to_vec());
            out.u.push(c.u);
        }
        Ok(out)
    }

    /// The control at time `t` (s) from the interpolated state and costate.
    pub fn control_at<S: ControlSystem>(
        &self,
        problem: &OptimalControlProblem<S>,
        t: f64,
    ) -> Result<Vec<f64>> {
        let nx = problem.system.state_len();
        let y = self.bvp.sol_vec(t);
        let mut ws = problem.workspace();
        Ok(problem.control(t, &y[..nx], &y[nx..], &mut ws)?.u)
    }
}

/// Solves the TPBVP of `problem` by collocation from the initial guess `guess` (`y` at the
/// nodes `mesh`, node-major, length `mesh.len() * 2 nx`).
///
/// Errors: a bad problem or guess; a system that could not be evaluated. A solve that does not
/// converge is not an error: see the solution's `bvp.status`.
pub fn solve<S: ControlSystem>(
    problem: &OptimalControlProblem<S>,
    mesh: &[f64],
    guess: &[f64],
    settings: &BvpSettings,
) -> Result<OcpSolution> {
    problem.validate()?;
    let tpbvp = Tpbvp::new(problem);
    let bvp = solve_bvp(&tpbvp, mesh, guess, &[], settings)
        .map_err(|e| OcpError::BadInput(format!("the boundary value problem: {e}")))?;
    if let Some(e) = tpbvp.take_error() {
        return Err(e);
    }
    let cost = cost_of(problem, &bvp)?;
    Ok(OcpSolution { bvp, cost })
}

/// The cost along the collocation solution by Simpson's rule on each mesh interval.
fn cost_of<S: ControlSystem>(problem: &OptimalControlProblem<S>, bvp: &BvpSolution) -> Result<f64> {
    let nx = problem.system.state_len();
    let mut ws = problem.workspace();
    let mut running = |t: f64| -> Result<f64> {
        let y = bvp.sol_vec(t);
        let c = problem.control(t, &y[..nx], &y[nx..], &mut ws)?;
        Ok(problem.cost.integrand(&y[..nx], &c.u))
    };
    let mut total = 0.0;
    for w in bvp.x.windows(2) {
        let (a, b) = (w[0], w[1]);
        total += (b - a) / 6.0 * (running(a)? + 4.0 * running(0.5 * (a + b))? + running(b)?);
    }
    Ok(total)
}

/// One solve of a continuation.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ContinuationStep {
    /// The smooth clip's width (units of the control), or `None` for the exact clip.
    pub epsilon: Option<f64>,
    /// Whether the solve converged.
    pub converged: bool,
    /// Mesh nodes of its solution.
    pub nodes: usize,
    /// Its mesh iterations.
    pub iterations: usize,
    /// Its largest RMS residual.
    pub max_residual: f64,
}

/// Solves with the exact clip after a continuation in the saturation: first with smooth clips
/// of the widths `epsilons` (decreasing, units of the control; each solve warm-started from
/// the previous one's mesh and solution), then with the exact clip from the last smooth
/// solution. Where every control sits on a bound that does not depend on the costate, the
/// exact clip's collocation Jacobian is singular; a smooth clip keeps it regular, and each
/// step starts close to the next answer. Returns the last solution and the path taken; a step
/// that does not converge ends the path (its solution is returned).
pub fn solve_tightening<S: ControlSystem + Clone>(
    problem: &OptimalControlProblem<S>,
    mesh: &[f64],
    guess: &[f64],
    settings: &BvpSettings,
    epsilons: &[f64],
) -> Result<(OcpSolution, Vec<ContinuationStep>)> {
    let mut path = Vec::new();
    let (mut mesh, mut guess) = (mesh.to_vec(), guess.to_vec());
    let mut last = None;
    let saturations = epsilons
        .iter()
        .map(|&epsilon| super::Saturation::Smooth { epsilon })
        .chain(std::iter::once(super::Saturation::Exact));
    for saturation in saturations {
        let mut p = problem.clone();
        p.saturation = saturation;
        let s = solve(&p, &mesh, &guess, settings)?;
        let converged = s.bvp.converged();
        path.push(ContinuationStep {
            epsilon: match saturation {
                super::Saturation::Smooth { epsilon } => Some(epsilon),
                super::Saturation::Exact => None,
            },
            converged,
            nodes: s.bvp.x.len(),
            iterations: s.bvp.iterations,
            max_residual: s.bvp.rms_residuals.iter().copied().fold(0.0, f64::max),
        });
        if converged {
            mesh.clone_from(&s.bvp.x);
            guess.clone_from(&s.bvp.y);
        }
        last = Some(s);
        if !converged {
            break;
        }
    }
    let last = last.ok_or_else(|| OcpError::BadInput("no solve in the continuation".into()))?;
    Ok((last, path))
}
