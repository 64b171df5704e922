//! The optimal control problem and its necessary conditions by Pontryagin's minimum principle.
//!
//! A system `x' = f(t, x, u)` (state length `nx`, control length `nu`) that is affine in the
//! control, `f = a(t, x) + G(t, x) u` ([`ControlSystem`]), a quadratic cost
//! `J = integral over [0, t_f] of 1/2 (x' W x + u' R u) dt` ([`QuadraticCost`]), control bounds
//! `U-(x) <= u <= U+(x)` that may move with the state ([`ControlBounds`]: constant, or a DC
//! motor's line `U+- = +-K1 - K2 qdot`), and end states fixed or free per component
//! ([`Boundary`]).
//!
//! With the Hamiltonian `H = 1/2 x' W x + 1/2 u' R u + lambda' f(t, x, u)`:
//!
//! * **Control.** `u*` minimizes `H` over the box `[U-(x), U+(x)]`:
//!   `1/2 u' R u + (G' lambda)' u` is a strictly convex quadratic, so with a diagonal `R` the
//!   minimizer is the unconstrained one `-R^-1 G' lambda` clipped to the box; otherwise a small
//!   box-constrained QP is solved exactly ([`control`]).
//! * **Costate.** `lambda' = -dH/dx` along `u*(x, lambda)`. Where `u*` is interior, `dH/du = 0`
//!   and the total derivative is the partial one, `W x + f_x' lambda`. Where a control sits on
//!   a bound that moves with the state, `u_i = U_i(x)`, the minimum principle for mixed
//!   state-control constraints adds the multiplier term `(dH/du_i) dU_i/dx`; it equals the
//!   total derivative of `H(x, U(x), lambda)`, so both readings agree, and this module uses it
//!   ([`OptimalControlProblem::tpbvp_rhs`]).
//! * **Boundary conditions.** A fixed end component gives `x_i = value`; a free one the
//!   transversality condition `lambda_i = 0` (no terminal cost). The result is a two-point
//!   boundary value problem in `y = [x; lambda]` (length `2 nx`) with `2 nx` conditions.
//!
//! [`tpbvp::solve`] solves the TPBVP with [`crate::bvp`]'s collocation;
//! [`tpbvp::solve_tightening`] reaches the exact clip through smooth ones.
//! [`sweep::sweep`] runs a sweep of weights with the continuation a user needs; [`study`]
//! plans an arm on its base that way, checks each case and finds the largest payload.
//! [`check::check_answer`] checks an answer independently of the solver that found it.
//!
//! For continuation, the clip can be replaced by a smooth one of width `epsilon`
//! ([`Saturation::Smooth`]); the costate then uses the same multiplier term with the smooth
//! clip's derivatives with respect to the bounds, and reduces to the exact one as `epsilon`
//! goes to 0.
//!
//! # The Jacobian of the TPBVP
//!
//! Collocation needs `d y'/dy` at every mesh node and interval midpoint, and a Newton solve
//! of a sweep forms it tens of thousands of times. It is exact when the system provides
//! [`ControlSystem::linearize`]: `f`, `f_x`, `f_u = G` and the second derivatives of
//! `lambda' f` (`d/dx` and `d/du` of the costate term `f_x' lambda`; none in `u` alone, `f`
//! being affine in `u`). [`OptimalControlProblem::tpbvp_jacobian`] assembles `d y'/dy` from
//! them by the chain rule through `u*(x, lambda)`: a control on a bound of the exact clip
//! follows the bound (slope `S`, nothing from `lambda`), the free ones the box QP's optimality
//! on its active set (the clip's slope when `R` is diagonal), the smooth clip its derivatives;
//! and the multiplier term through its weight, `dH/du_i` and `S`. Why: by forward
//! differences, every point costs `2 nx + 1` evaluations of the right-hand side, each of which
//! differentiates the model once more for `f_x`; in Korayem et al.'s flexible sweep those were
//! three quarters of its 465,000 evaluations, and the exact Jacobian takes the same Newton
//! steps (the same meshes and iterations) for a fraction of the cost. A system without `linearize` keeps working through
//! forward differences (the default). [`ControlSystem::controlled_flow`] lets a system
//! evaluate `G`, `f` and `f_x' lambda` for the right-hand side from shared parts, and
//! `linearize` likewise hands the system the control law; the arm ([`mobile_arm`]) evaluates
//! its mass matrix once for each and never forms `f_x` for the right-hand side (see
//! [`crate::model::MobileArm::linearize`] for how its derivatives are obtained).

pub mod check;
pub mod control;
pub mod mobile_arm;
pub mod study;
pub mod sweep;
pub mod tpbvp;

use nalgebra::{DMatrix, DVector};
use thiserror::Error;

/// Errors of the optimal control layer: bad problem data (sizes, weights, bounds) or a system
/// that could not be evaluated.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum OcpError {
    /// A value of the problem is not admissible; the message names the field and the value.
    #[error("{0}")]
    BadInput(String),
    /// The system could not be evaluated at a state (a singular mass matrix, say).
    #[error("the system cannot be evaluated at t = {t} s: {reason}")]
    Evaluation {
        /// Time (s).
        t: f64,
        /// What went wrong.
        reason: String,
    },
}

/// Result of this module.
pub type Result<T> = std::result::Result<T, OcpError>;

/// A controlled system `x' = f(t, x, u) = a(t, x) + G(t, x) u`, affine in the control.
pub trait ControlSystem {
    /// Length of the state `nx`.
    fn state_len(&self) -> usize;
    /// Length of the control `nu`.
    fn control_len(&self) -> usize;
    /// `f(t, x, u)` into `out` (length `nx`); `x` has length `nx`, `u` length `nu`.
    fn dynamics(&self, t: f64, x: &[f64], u: &[f64], out: &mut [f64]) -> Result<()>;
    /// `G(t, x) = df/du` into `g` (`nx x nu`).
    fn input_matrix(&self, t: f64, x: &[f64], g: &mut DMatrix<f64>) -> Result<()>;
    /// `df/dx` at `(t, x, u)` into `fx` (`nx x nx`).
    fn state_jacobian(&self, t: f64, x: &[f64], u: &[f64], fx: &mut DMatrix<f64>) -> Result<()>;

    /// The costate term `f_x(t, x, u)' lambda` into `out` (length `nx`) for a costate `lambda`
    /// (length `nx`); `fx` (`nx x nx`) is scratch. The default forms `f_x` by
    /// [`Self::state_jacobian`]; a system may do without it (the arm does, by the adjoint of its
    /// equations of motion).
    fn costate_flow(
        &self,
        t: f64,
        x: &[f64],
        u: &[f64],
        lambda: &[f64],
        fx: &mut DMatrix<f64>,
        out: &mut [f64],
    ) -> Result<()> {
        self.state_jacobian(t, x, u, fx)?;
        for (k, o) in out.iter_mut().enumerate() {
            *o = (0..lambda.len()).map(|j| fx[(j, k)] * lambda[j]).sum();
        }
        Ok(())
    }

    /// Everything the TPBVP's right-hand side needs at `(t, x)` for a costate `lambda` (length
    /// `nx`), from one evaluation where the system can share its parts: `G(t, x)` into `g`,
    /// then the control that `control` chooses for that `G` into `u` (length `nu`), then
    /// `f(t, x, u)` into `f` and `f_x' lambda` into `flow` (each length `nx`); `fx` is
    /// scratch. The default calls [`Self::input_matrix`], `control`, [`Self::dynamics`] and
    /// [`Self::costate_flow`]; the arm builds its mass matrix once for all of them.
    #[allow(clippy::too_many_arguments)]
    fn controlled_flow(
        &self,
        t: f64,
        x: &[f64],
        lambda: &[f64],
        g: &mut DMatrix<f64>,
        fx: &mut DMatrix<f64>,
        control: &mut dyn FnMut(&DMatrix<f64>, &mut [f64]),
        u: &mut [f64],
        f: &mut [f64],
        flow: &mut [f64],
    ) -> Result<()> {
        self.input_matrix(t, x, g)?;
        control(g, u);
        self.dynamics(t, x, u, f)?;
        self.costate_flow(t, x, u, lambda, fx, flow)
    }

    /// The system linearized at `(t, x, u)` with the second derivatives of `lambda' f` for a
    /// costate `lambda` (length `nx`), where `u` (length `nu`) is the control that `control`
    /// chooses for the input matrix `G(t, x)`: `G` into `lin.fu`, then `control(&lin.fu, u)`,
    /// then the rest of `lin` at that `u`; returns `true`. Or returns `false` (the default),
    /// calling nothing, when the system does not provide them: the TPBVP's Jacobian is then
    /// taken by finite differences of its right-hand side
    /// ([`OptimalControlProblem::tpbvp_jacobian`]).
    fn linearize(
        &self,
        _t: f64,
        _x: &[f64],
        _lambda: &[f64],
        _control: &mut dyn FnMut(&DMatrix<f64>, &mut [f64]),
        _u: &mut [f64],
        _lin: &mut Linearization,
    ) -> Result<bool> {
        Ok(false)
    }
}

/// A system linearized at one point, with what the costate equations' derivatives need
/// ([`ControlSystem::linearize`]). Since `f` is affine in `u`, `d^2 (lambda' f) / du^2 = 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    /// `f(t, x, u)` (length `nx`).
    pub f: Vec<f64>,
    /// `df/dx` (`nx x nx`).
    pub fx: DMatrix<f64>,
    /// `df/du = G` (`nx x nu`).
    pub fu: DMatrix<f64>,
    /// `d^2 (lambda' f) / dx^2` (`nx x nx`, symmetric): the derivative of `f_x' lambda` with
    /// respect to `x` at fixed `u` and `lambda`.
    pub lambda_fxx: DMatrix<f64>,
    /// `d^2 (lambda' f) / dx du` (`nx x nu`): the derivative of `f_x' lambda` with respect to
    /// `u`; its transpose is `d (G' lambda) / dx`.
    pub lambda_fxu: DMatrix<f64>,
}

impl Linearization {
    /// All zero, for a state of length `nx` and a control of length `nu`.
    pub fn zeros(nx: usize, nu: usize) -> Self {
        Self {
            f: vec![0.0; nx],
            fx: DMatrix::zeros(nx, nx),
            fu: DMatrix::zeros(nx, nu),
            lambda_fxx: DMatrix::zeros(nx, nx),
            lambda_fxu: DMatrix::zeros(nx, nu),
        }
    }
}

/// The weights of `J = integral of 1/2 (x' W x + u' R u) dt`.
#[derive(Clone, Debug, PartialEq)]
pub struct QuadraticCost {
    /// `W` (`nx x nx`): symmetric positive semi-definite.
    pub state_weight: DMatrix<f64>,
    /// `R` (`nu x nu`): symmetric positive definite.
    pub control_weight: DMatrix<f64>,
}

impl QuadraticCost {
    /// Diagonal weights: `W = diag(w)`, `R = diag(r)`.
    pub fn diagonal(w: &[f64], r: &[f64]) -> Self {
        Self {
            state_weight: DMatrix::from_diagonal(&DVector::from_column_slice(w)),
            control_weight: DMatrix::from_diagonal(&DVector::from_column_slice(r)),
        }
    }

    /// Checks sizes, symmetry, `W >= 0` and `R > 0` (errors name the weight and the value).
    pub fn validate(&self, nx: usize, nu: usize) -> Result<()> {
        check_square(&self.state_weight, nx, "cost.state_weight (W)")?;
        check_square(&self.control_weight, nu, "cost.control_weight (R)")?;
        let w_min = self.state_weight.clone().symmetric_eigenvalues().min();
        if w_min < -1e-12 * self.state_weight.amax().max(1.0) {
            return Err(OcpError::BadInput(format!(
                "cost.state_weight (W) is not positive semi-definite: smallest eigenvalue {w_min}"
            )));
        }
        let r_min = self.control_weight.clone().symmetric_eigenvalues().min();
        if r_min <= 0.0 {
            return Err(OcpError::BadInput(format!(
                "cost.control_weight (R) is not positive definite: smallest eigenvalue {r_min}"
            )));
        }
        Ok(())
    }

    /// The integrand `1/2 (x' W x + u' R u)`.
    pub fn integrand(&self, x: &[f64], u: &[f64]) -> f64 {
        0.5 * (quadratic_form(&self.state_weight, x) + quadratic_form(&self.control_weight, u))
    }
}

fn quadratic_form(m: &DMatrix<f64>, v: &[f64]) -> f64 {
    let mut sum = 0.0;
    for i in 0..v.len() {
        for j in 0..v.len() {
            sum += v[i] * m[(i, j)] * v[j];
        }
    }
    sum
}

fn check_square(m: &DMatrix<f64>, n: usize, name: &str) -> Result<()> {
    if m.nrows() != n || m.ncols() != n {
        return Err(OcpError::BadInput(format!(
            "{name} is {} x {}, needs {n} x {n}",
            m.nrows(),
            m.ncols()
        )));
    }
    if let Some(v) = m.iter().find(|v| !v.is_finite()) {
        return Err(OcpError::BadInput(format!("{name} has the value {v}")));
    }
    let asym = (m - m.transpose()).amax();
    if asym > 1e-12 * m.amax().max(1.0) {
        return Err(OcpError::BadInput(format!(
            "{name} is not symmetric (largest difference {asym})"
        )));
    }
    Ok(())
}

/// Control bounds `U-(x) = lower + S x <= u <= U+(x) = upper + S x` (each length `nu`; `S` is
/// `nu x nx`). Both bounds move together, so the box never empties: `upper - lower > 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlBounds {
    /// `U-` at `x = 0` (length `nu`; `-inf` allowed).
    pub lower: Vec<f64>,
    /// `U+` at `x = 0` (length `nu`; `+inf` allowed).
    pub upper: Vec<f64>,
    /// `S = dU/dx` (`nu x nx`), shared by both bounds.
    pub slope: DMatrix<f64>,
}

impl ControlBounds {
    /// Bounds that do not depend on the state.
    pub fn constant(lower: Vec<f64>, upper: Vec<f64>, nx: usize) -> Self {
        let nu = lower.len();
        Self {
            lower,
            upper,
            slope: DMatrix::zeros(nu, nx),
        }
    }

    /// No bounds: every control free.
    pub fn unbounded(nu: usize, nx: usize) -> Self {
        Self::constant(vec![f64::NEG_INFINITY; nu], vec![f64::INFINITY; nu], nx)
    }

    /// A DC motor's torque-speed line per control: `U+- = +-stall - (stall / no_load_speed) x_k`
    /// where `x_k = x[speed_index[i]]` is the speed of that motor's joint (N m, rad/s).
    pub fn motor_lines(
        stall: &[f64],
        no_load_speed: &[f64],
        speed_index: &[usize],
        nx: usize,
    ) -> Result<Self> {
        let nu = stall.len();
        if no_load_speed.len() != nu || speed_index.len() != nu {
            return Err(OcpError::BadInput(format!(
                "motor lines: {nu} stall torques, {} no-load speeds and {} speed indices",
                no_load_speed.len(),
                speed_index.len()
            )));
        }
        let mut slope = DMatrix::zeros(nu, nx);
        for i in 0..nu {
            let (k1, w) = (stall[i], no_load_speed[i]);
            if !(k1.is_finite() && k1 > 0.0) {
                return Err(OcpError::BadInput(format!(
                    "motor {i}: stall torque {k1} N m must be positive"
                )));
            }
            if !(w.is_finite() && w > 0.0) {
                return Err(OcpError::BadInput(format!(
                    "motor {i}: no-load speed {w} rad/s must be positive"
                )));
            }
            if speed_index[i] >= nx {
                return Err(OcpError::BadInput(format!(
                    "motor {i}: speed index {} is outside the state (length {nx})",
                    speed_index[i]
                )));
            }
            slope[(i, speed_index[i])] = -k1 / w;
        }
        Ok(Self {
            lower: stall.iter().map(|k| -k).collect(),
            upper: stall.to_vec(),
            slope,
        })
    }

    /// Checks sizes and that `lower < upper` with no NaN.
    pub fn validate(&self, nx: usize, nu: usize) -> Result<()> {
        if self.lower.len() != nu || self.upper.len() != nu {
            return Err(OcpError::BadInput(format!(
                "control bounds have {} lower and {} upper values, needs {nu}",
                self.lower.len(),
                self.upper.len()
            )));
        }
        if self.slope.nrows() != nu || self.slope.ncols() != nx {
            return Err(OcpError::BadInput(format!(
                "control bound slope is {} x {}, needs {nu} x {nx}",
                self.slope.nrows(),
                self.slope.ncols()
            )));
        }
        for i in 0..nu {
            let (lo, hi) = (self.lower[i], self.upper[i]);
            if lo.is_nan() || hi.is_nan() || lo >= hi {
                return Err(OcpError::BadInput(format!(
                    "control {i}: lower bound {lo} is not below upper bound {hi}"
                )));
            }
        }
        if let Some(v) = self.slope.iter().find(|v| !v.is_finite()) {
            return Err(OcpError::BadInput(format!(
                "control bound slope has the value {v}"
            )));
        }
        Ok(())
    }

    /// `(U-(x), U+(x))` of control `i`.
    pub fn at(&self, i: usize, x: &[f64]) -> (f64, f64) {
        let shift: f64 = (0..x.len()).map(|k| self.slope[(i, k)] * x[k]).sum();
        (self.lower[i] + shift, self.upper[i] + shift)
    }
}

/// One end condition of a state component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EndCondition {
    /// The component takes this value.
    Fixed(f64),
    /// The component is free: its costate vanishes there (transversality).
    Free,
}

/// End conditions at `t = 0` and at `t = t_f` (each length `nx`).
#[derive(Clone, Debug, PartialEq)]
pub struct Boundary {
    /// At `t = 0`.
    pub start: Vec<EndCondition>,
    /// At `t = t_f`.
    pub end: Vec<EndCondition>,
}

impl Boundary {
    /// Every component fixed at both ends.
    pub fn fixed(start: &[f64], end: &[f64]) -> Self {
        Self {
            start: start.iter().map(|&v| EndCondition::Fixed(v)).collect(),
            end: end.iter().map(|&v| EndCondition::Fixed(v)).collect(),
        }
    }

    fn validate(&self, nx: usize) -> Result<()> {
        for (name, side) in [("start", &self.start), ("end", &self.end)] {
            if side.len() != nx {
                return Err(OcpError::BadInput(format!(
                    "boundary.{name} has {} components, the state has {nx}",
                    side.len()
                )));
            }
            for (i, c) in side.iter().enumerate() {
                if let EndCondition::Fixed(v) = c
                    && !v.is_finite()
                {
                    return Err(OcpError::BadInput(format!("boundary.{name}[{i}] = {v}")));
                }
            }
        }
        Ok(())
    }
}

/// How the control is clipped to its bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Saturation {
    /// The exact minimizer of `H` over the box.
    Exact,
    /// A smooth clip of width `epsilon` (units of the control) for continuation; needs a
    /// diagonal `R`.
    Smooth {
        /// Width of the rounding (N m for torques); > 0.
        epsilon: f64,
    },
}

/// A point-to-point optimal control problem on `[0, t_final]`.
#[derive(Clone, Debug)]
pub struct OptimalControlProblem<S> {
    /// The system.
    pub system: S,
    /// The cost weights.
    pub cost: QuadraticCost,
    /// The control bounds.
    pub bounds: ControlBounds,
    /// The end conditions.
    pub boundary: Boundary,
    /// Final time `t_f` (s), > 0.
    pub t_final: f64,
    /// Exact or smooth saturation.
    pub saturation: Saturation,
}

/// Buffers of one evaluation of the necessary conditions (no allocation per point).
#[derive(Clone, Debug)]
pub struct Workspace {
    g: DMatrix<f64>,
    fx: DMatrix<f64>,
    u: Vec<f64>,
    ctl: ControlScratch,
    f: Vec<f64>,
    /// `f_x' lambda` (length `nx`).
    flow: Vec<f64>,
    lin: Linearization,
    /// `du*/dx`, `du*/dlambda`, and those of each control's multiplier weight (`nu x nx`).
    ux: DMatrix<f64>,
    ul: DMatrix<f64>,
    ax: DMatrix<f64>,
    al: DMatrix<f64>,
}

/// What choosing the control leaves for the costate.
#[derive(Clone, Debug)]
struct ControlScratch {
    /// `G' lambda` (length `nu`).
    c: Vec<f64>,
    /// Weight of each control's multiplier term (1 on a bound, 0 inside; smooth in between).
    active: Vec<f64>,
    /// `U-(x)` and `U+(x)` (length `nu`).
    lo: Vec<f64>,
    hi: Vec<f64>,
    qp: control::BoxQp,
}

/// The control at one point with what the costate needs.
#[derive(Clone, Debug, PartialEq)]
pub struct PointControl {
    /// `u*` (length `nu`).
    pub u: Vec<f64>,
    /// The bounds `U-(x)` and `U+(x)` (each length `nu`).
    pub lower: Vec<f64>,
    /// See `lower`.
    pub upper: Vec<f64>,
}

impl<S: ControlSystem> OptimalControlProblem<S> {
    /// Checks every part of the problem (sizes, weights, bounds, ends, `t_f`).
    pub fn validate(&self) -> Result<()> {
        let (nx, nu) = (self.system.state_len(), self.system.control_len());
        self.cost.validate(nx, nu)?;
        self.bounds.validate(nx, nu)?;
        self.boundary.validate(nx)?;
        if !(self.t_final.is_finite() && self.t_final > 0.0) {
            return Err(OcpError::BadInput(format!(
                "t_final = {} s: the final time must be positive",
                self.t_final
            )));
        }
        if let Saturation::Smooth { epsilon } = self.saturation {
            if !(epsilon.is_finite() && epsilon > 0.0) {
                return Err(OcpError::BadInput(format!(
                    "smooth saturation width {epsilon} must be positive"
                )));
            }
            if !is_diagonal(&self.cost.control_weight) {
                return Err(OcpError::BadInput(
                    "smooth saturation needs a diagonal control weight R".into(),
                ));
            }
        }
        Ok(())
    }

    /// Buffers for [`Self::tpbvp_rhs`] and [`Self::control`].
    pub fn workspace(&self) -> Workspace {
        let (nx, nu) = (self.system.state_len(), self.system.control_len());
        Workspace {
            g: DMatrix::zeros(nx, nu),
            fx: DMatrix::zeros(nx, nx),
            u: vec![0.0; nu],
            ctl: ControlScratch {
                c: vec![0.0; nu],
                active: vec![0.0; nu],
                lo: vec![0.0; nu],
                hi: vec![0.0; nu],
                qp: control::BoxQp::new(&self.cost.control_weight),
            },
            f: vec![0.0; nx],
            flow: vec![0.0; nx],
            lin: Linearization::zeros(nx, nu),
            ux: DMatrix::zeros(nu, nx),
            ul: DMatrix::zeros(nu, nx),
            ax: DMatrix::zeros(nu, nx),
            al: DMatrix::zeros(nu, nx),
        }
    }

    /// Length of the BVP state `y = [x; lambda]`: `2 nx`.
    pub fn tpbvp_len(&self) -> usize {
        2 * self.system.state_len()
    }

    /// The control `u*(t, x, lambda)` minimizing the Hamiltonian, into `ws.u`, with each
    /// control's multiplier weight into `ws.ctl.active`.
    fn control_in(&self, t: f64, x: &[f64], lambda: &[f64], ws: &mut Workspace) -> Result<()> {
        self.system.input_matrix(t, x, &mut ws.g)?;
        self.choose_control(x, lambda, &ws.g, &mut ws.u, &mut ws.ctl);
        Ok(())
    }

    /// The control minimizing the Hamiltonian for the input matrix `g` into `u`, with `G'
    /// lambda`, the bounds and each control's multiplier weight into `ctl`.
    fn choose_control(
        &self,
        x: &[f64],
        lambda: &[f64],
        g: &DMatrix<f64>,
        u: &mut [f64],
        ctl: &mut ControlScratch,
    ) {
        let nu = self.system.control_len();
        for j in 0..nu {
            ctl.c[j] = (0..lambda.len()).map(|k| g[(k, j)] * lambda[k]).sum();
        }
        for i in 0..nu {
            (ctl.lo[i], ctl.hi[i]) = self.bounds.at(i, x);
        }
        let r = &self.cost.control_weight;
        match self.saturation {
            Saturation::Smooth { epsilon } => {
                for i in 0..nu {
                    let v = -ctl.c[i] / r[(i, i)];
                    let (ui, d_lo, d_hi) = control::smooth_clip(v, ctl.lo[i], ctl.hi[i], epsilon);
                    u[i] = ui;
                    ctl.active[i] = d_lo + d_hi;
                }
            }
            Saturation::Exact => {
                ctl.qp.solve(&ctl.c, &ctl.lo, &ctl.hi, u);
                for (i, &ui) in u.iter().enumerate() {
                    let on_bound = ui <= ctl.lo[i] || ui >= ctl.hi[i];
                    ctl.active[i] = if on_bound { 1.0 } else { 0.0 };
                }
            }
        }
    }

    /// The control at `(t, x, lambda)` and its bounds there.
    pub fn control(
        &self,
        t: f64,
        x: &[f64],
        lambda: &[f64],
        ws: &mut Workspace,
    ) -> Result<PointControl> {
        self.control_in(t, x, lambda, ws)?;
        Ok(PointControl {
            u: ws.u.clone(),
            lower: ws.ctl.lo.clone(),
            upper: ws.ctl.hi.clone(),
        })
    }

    /// The Hamiltonian `1/2 x' W x + 1/2 u' R u + lambda' f(t, x, u)` at a given `u`.
    pub fn hamiltonian(
        &self,
        t: f64,
        x: &[f64],
        lambda: &[f64],
        u: &[f64],
        ws: &mut Workspace,
    ) -> Result<f64> {
        self.system.dynamics(t, x, u, &mut ws.f)?;
        let flow: f64 = lambda.iter().zip(&ws.f).map(|(l, f)| l * f).sum();
        Ok(self.cost.integrand(x, u) + flow)
    }

    /// The right-hand side of the TPBVP: `y = [x; lambda]` (length `2 nx`) gives
    /// `y' = [f(t, x, u*); -dH/dx]` into `out` (length `2 nx`).
    pub fn tpbvp_rhs(&self, t: f64, y: &[f64], out: &mut [f64], ws: &mut Workspace) -> Result<()> {
        let nx = self.system.state_len();
        let (x, lambda) = y.split_at(nx);
        let (state_rate, costate_rate) = out.split_at_mut(nx);
        {
            let Workspace {
                g,
                fx,
                u,
                ctl,
                flow,
                ..
            } = &mut *ws;
            let mut choose = |g: &DMatrix<f64>, u: &mut [f64]| {
                self.choose_control(x, lambda, g, u, ctl);
            };
            self.system
                .controlled_flow(t, x, lambda, g, fx, &mut choose, u, state_rate, flow)?;
        }
        let w = &self.cost.state_weight;
        let r = &self.cost.control_weight;
        let nu = self.system.control_len();
        for k in 0..nx {
            let mut h_x: f64 = (0..nx).map(|j| w[(k, j)] * x[j]).sum::<f64>() + ws.flow[k];
            for i in 0..nu {
                if ws.ctl.active[i] != 0.0 {
                    let h_u: f64 = ws.ctl.c[i] + (0..nu).map(|j| r[(i, j)] * ws.u[j]).sum::<f64>();
                    h_x += ws.ctl.active[i] * h_u * self.bounds.slope[(i, k)];
                }
            }
            costate_rate[k] = -h_x;
        }
        Ok(())
    }

    /// The Jacobian of [`Self::tpbvp_rhs`] with respect to `y = [x; lambda]` into `jac`
    /// (row-major `2 nx x 2 nx`), exactly, returning `true`; or `false`, `jac` untouched, when
    /// the system does not provide [`ControlSystem::linearize`].
    ///
    /// By the chain rule through the control: `du*/dx` and `du*/dlambda` follow from
    /// `c = G' lambda` (`dc/dx = lambda_fxu'`, `dc/dlambda = G'`). With the exact clip a
    /// control on a bound follows the bound (`du_i/dx = S_i`, nothing from `lambda`) and the
    /// free ones solve `R_FF du_F = -(dc_F + R_FA du_A)`, the box QP's optimality on its active
    /// set (with a diagonal `R`, the clip's slope); with the smooth clip, its derivatives with
    /// respect to `v = -c_i / R_ii` and to the bounds. The multiplier term
    /// `a_i (c_i + (R u)_i) S_i` is differentiated through all three factors (`a_i` constant
    /// with the exact clip, from the clip's curvature with the smooth one).
    pub fn tpbvp_jacobian(
        &self,
        t: f64,
        y: &[f64],
        jac: &mut [f64],
        ws: &mut Workspace,
    ) -> Result<bool> {
        let nx = self.system.state_len();
        let nu = self.system.control_len();
        let n = 2 * nx;
        let (x, lambda) = y.split_at(nx);
        {
            let Workspace { u, ctl, lin, .. } = &mut *ws;
            let mut choose = |g: &DMatrix<f64>, u: &mut [f64]| {
                self.choose_control(x, lambda, g, u, ctl);
            };
            if !self.system.linearize(t, x, lambda, &mut choose, u, lin)? {
                return Ok(false);
            }
        }
        let r = &self.cost.control_weight;
        let w = &self.cost.state_weight;
        let s = &self.bounds.slope;
        let lin = &ws.lin;
        match self.saturation {
            Saturation::Smooth { epsilon } => {
                for i in 0..nu {
                    let rii = r[(i, i)];
                    let v = -ws.ctl.c[i] / rii;
                    let (_, d_lo, d_hi) =
                        control::smooth_clip(v, ws.ctl.lo[i], ws.ctl.hi[i], epsilon);
                    let (k_lo, k_hi) =
                        control::smooth_clip_curvature(v, ws.ctl.lo[i], ws.ctl.hi[i], epsilon);
                    let sv = 1.0 - d_lo - d_hi;
                    for k in 0..nx {
                        let dvx = -lin.lambda_fxu[(k, i)] / rii;
                        let dvl = -lin.fu[(k, i)] / rii;
                        ws.ux[(i, k)] = sv * dvx + (d_lo + d_hi) * s[(i, k)];
                        ws.ul[(i, k)] = sv * dvl;
                        // d_lo = p'(lo - v), d_hi = p'(v - hi), both bounds moving with S_i.
                        ws.ax[(i, k)] = (k_lo - k_hi) * (s[(i, k)] - dvx);
                        ws.al[(i, k)] = -(k_lo - k_hi) * dvl;
                    }
                }
            }
            Saturation::Exact => {
                ws.ax.fill(0.0);
                ws.al.fill(0.0);
                let free: Vec<usize> = (0..nu).filter(|&i| ws.ctl.active[i] == 0.0).collect();
                for i in (0..nu).filter(|&i| ws.ctl.active[i] != 0.0) {
                    for k in 0..nx {
                        ws.ux[(i, k)] = s[(i, k)];
                        ws.ul[(i, k)] = 0.0;
                    }
                }
                if !free.is_empty() {
                    let rff =
                        DMatrix::from_fn(free.len(), free.len(), |a, b| r[(free[a], free[b])]);
                    let chol = rff.cholesky().ok_or_else(|| {
                        OcpError::BadInput("the control weight R is not positive definite".into())
                    })?;
                    let mut rhs = DMatrix::zeros(free.len(), n);
                    for (a, &i) in free.iter().enumerate() {
                        for k in 0..nx {
                            let (mut bx, mut bl) = (lin.lambda_fxu[(k, i)], lin.fu[(k, i)]);
                            for j in (0..nu).filter(|&j| ws.ctl.active[j] != 0.0) {
                                bx += r[(i, j)] * ws.ux[(j, k)];
                                bl += r[(i, j)] * ws.ul[(j, k)];
                            }
                            rhs[(a, k)] = -bx;
                            rhs[(a, nx + k)] = -bl;
                        }
                    }
                    let sol = chol.solve(&rhs);
                    for (a, &i) in free.iter().enumerate() {
                        for k in 0..nx {
                            ws.ux[(i, k)] = sol[(a, k)];
                            ws.ul[(i, k)] = sol[(a, nx + k)];
                        }
                    }
                }
            }
        }
        for row in 0..nx {
            for k in 0..nx {
                let (mut dx, mut dl) = (lin.fx[(row, k)], 0.0);
                for j in 0..nu {
                    dx += lin.fu[(row, j)] * ws.ux[(j, k)];
                    dl += lin.fu[(row, j)] * ws.ul[(j, k)];
                }
                jac[row * n + k] = dx;
                jac[row * n + nx + k] = dl;
            }
        }
        for row in 0..nx {
            for k in 0..nx {
                let mut dx = w[(row, k)] + lin.lambda_fxx[(row, k)];
                let mut dl = lin.fx[(k, row)];
                for j in 0..nu {
                    dx += lin.lambda_fxu[(row, j)] * ws.ux[(j, k)];
                    dl += lin.lambda_fxu[(row, j)] * ws.ul[(j, k)];
                }
                for i in 0..nu {
                    if ws.ctl.active[i] == 0.0 && ws.ax[(i, k)] == 0.0 && ws.al[(i, k)] == 0.0 {
                        continue;
                    }
                    let h_u = ws.ctl.c[i] + (0..nu).map(|j| r[(i, j)] * ws.u[j]).sum::<f64>();
                    let mut dhx = lin.lambda_fxu[(k, i)];
                    let mut dhl = lin.fu[(k, i)];
                    for j in 0..nu {
                        dhx += r[(i, j)] * ws.ux[(j, k)];
                        dhl += r[(i, j)] * ws.ul[(j, k)];
                    }
                    dx += s[(i, row)] * (ws.ax[(i, k)] * h_u + ws.ctl.active[i] * dhx);
                    dl += s[(i, row)] * (ws.al[(i, k)] * h_u + ws.ctl.active[i] * dhl);
                }
                jac[(nx + row) * n + k] = -dx;
                jac[(nx + row) * n + nx + k] = -dl;
            }
        }
        Ok(true)
    }

    /// The boundary conditions' residuals (length `2 nx`, start first) at `y(0)` and
    /// `y(t_f)`: `x_i - value` where fixed, `lambda_i` where free.
    pub fn boundary_residual(&self, y_start: &[f64], y_end: &[f64], out: &mut [f64]) {
        let nx = self.system.state_len();
        for (side, (conds, y)) in [(&self.boundary.start, y_start), (&self.boundary.end, y_end)]
            .into_iter()
            .enumerate()
        {
            for (i, c) in conds.iter().enumerate() {
                out[side * nx + i] = match c {
                    EndCondition::Fixed(v) => y[i] - v,
                    EndCondition::Free => y[nx + i],
                };
            }
        }
    }
}

fn is_diagonal(m: &DMatrix<f64>) -> bool {
    (0..m.nrows()).all(|i| (0..m.ncols()).all(|j| i == j || m[(i, j)] == 0.0))
}
