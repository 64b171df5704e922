//! Independent checks of an optimal control answer: a forward simulation of the returned
//! control from the initial state reaches the final state, the control respects its bounds, the
//! minimum condition holds at every sample (no control in a dense grid of the box gives a lower
//! Hamiltonian), and the cost recomputed by quadrature equals the reported one.
//!
//! None of it uses the solver: the simulation integrates `x' = f(t, x, u(t))` and the running
//! cost with an adaptive Dormand-Prince 5(4) method at tight tolerances, and the Hamiltonian is evaluated through
//! [`ControlSystem`] at the sampled states and costates.

use super::{ControlSystem, EndCondition, OptimalControlProblem, Result};
use serde::Serialize;

/// How closely the answer is checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckSettings {
    /// Relative and absolute tolerance of the simulation's steps. Default 1e-10.
    pub simulation_tolerance: f64,
    /// Divisions per control of the grid over the box searched at each sample. Default 40.
    pub box_divisions: usize,
}

impl Default for CheckSettings {
    fn default() -> Self {
        Self {
            simulation_tolerance: 1e-10,
            box_divisions: 40,
        }
    }
}

/// An answer sampled in time: `t` (s, increasing from 0 to `t_f`), and at each sample the state
/// `x` (length `nx`), the costate `lambda` (length `nx`) and the control `u` (length `nu`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Samples {
    /// Times (s).
    pub t: Vec<f64>,
    /// States.
    pub x: Vec<Vec<f64>>,
    /// Costates.
    pub lambda: Vec<Vec<f64>>,
    /// Controls.
    pub u: Vec<Vec<f64>>,
}

/// What the checks found. `ok` when every figure is within its tolerance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OcpCheck {
    /// The state the simulation reaches at `t_f` (length `nx`).
    pub simulated_final_state: Vec<f64>,
    /// Largest difference between it and the fixed final components (their units).
    pub final_state_error: f64,
    /// Largest excess of a control over its bounds at a sample (N m for torques; 0 = within).
    pub bound_violation: f64,
    /// Largest amount by which some control in the box grid lowers the Hamiltonian below the
    /// returned control's at a sample, relative to `1 + |H|` (0 = the minimum condition holds).
    pub minimum_condition_gap: f64,
    /// The cost recomputed along the simulation (the running cost integrated with the state).
    pub cost_quadrature: f64,
    /// The cost the solver reported.
    pub cost_reported: f64,
    /// `|cost_quadrature - cost_reported| / max(1, |cost_reported|)`.
    pub cost_relative_difference: f64,
    /// Whether every check passed at `tolerance`.
    pub ok: bool,
    /// The tolerance the figures were held to.
    pub tolerance: f64,
}

/// Checks `samples` of an answer to `problem` whose control between samples is `control(t)`
/// (length `nu`), against `cost_reported`; every figure must be at most `tolerance`.
pub fn check_answer<S: ControlSystem>(
    problem: &OptimalControlProblem<S>,
    samples: &Samples,
    control: &dyn Fn(f64) -> Vec<f64>,
    cost_reported: f64,
    tolerance: f64,
    settings: &CheckSettings,
) -> Result<OcpCheck> {
    let sys = &problem.system;
    let x0: Vec<f64> = problem
        .boundary
        .start
        .iter()
        .zip(&samples.x[0])
        .map(|(c, &x)| match c {
            EndCondition::Fixed(v) => *v,
            EndCondition::Free => x,
        })
        .collect();
    // The state and the running cost, integrated together.
    let nx = x0.len();
    let mut start = x0.clone();
    start.push(0.0);
    let mut rate = |t: f64, y: &[f64], out: &mut [f64]| -> Result<()> {
        let u = control(t);
        sys.dynamics(t, &y[..nx], &u, &mut out[..nx])?;
        out[nx] = problem.cost.integrand(&y[..nx], &u);
        Ok(())
    };
    let mut simulated = integrate(
        &start,
        0.0,
        problem.t_final,
        &mut rate,
        settings.simulation_tolerance,
    )?;
    let cost_quadrature = simulated.pop().unwrap_or(f64::NAN);
    let final_state_error = problem
        .boundary
        .end
        .iter()
        .zip(&simulated)
        .filter_map(|(c, x)| match c {
            EndCondition::Fixed(v) => Some((x - v).abs()),
            EndCondition::Free => None,
        })
        .fold(0.0, f64::max);
    let mut ws = problem.workspace();
    let mut bound_violation: f64 = 0.0;
    let mut gap: f64 = 0.0;
    let nu = sys.control_len();
    let mut trial = vec![0.0; nu];
    let mut g = nalgebra::DMatrix::zeros(sys.state_len(), nu);
    let zero = vec![0.0; nu];
    for k in 0..samples.t.len() {
        let (t, x, lambda, u) = (
            samples.t[k],
            &samples.x[k],
            &samples.lambda[k],
            &samples.u[k],
        );
        let bounds: Vec<(f64, f64)> = (0..nu).map(|i| problem.bounds.at(i, x)).collect();
        for (i, &(lo, hi)) in bounds.iter().enumerate() {
            bound_violation = bound_violation.max(u[i] - hi).max(lo - u[i]);
        }
        let h_returned = problem.hamiltonian(t, x, lambda, u, &mut ws)?;
        // The system is affine in the control, so over the box H is
        // h0 + (G' lambda)' u + 1/2 u' R u with h0 = H at u = 0: one evaluation of the system
        // per sample instead of one per grid point. The form is checked at the returned
        // control against the full evaluation; a difference counts as a gap.
        let h0 = problem.hamiltonian(t, x, lambda, &zero, &mut ws)?;
        sys.input_matrix(t, x, &mut g)?;
        let c: Vec<f64> = (0..nu)
            .map(|j| (0..lambda.len()).map(|k| g[(k, j)] * lambda[k]).sum())
            .collect();
        let r = &problem.cost.control_weight;
        let h_of = |v: &[f64]| {
            let mut h = h0;
            for i in 0..nu {
                h += c[i] * v[i];
                for j in 0..nu {
                    h += 0.5 * v[i] * r[(i, j)] * v[j];
                }
            }
            h
        };
        gap = gap.max((h_of(u) - h_returned).abs() / (1.0 + h_returned.abs()));
        let d = settings.box_divisions.max(1);
        let mut index = vec![0usize; nu];
        loop {
            for i in 0..nu {
                let (lo, hi) = bounds[i];
                let (lo, hi) = (finite_or(lo, u[i] - 1e3), finite_or(hi, u[i] + 1e3));
                trial[i] = lo + (hi - lo) * index[i] as f64 / d as f64;
            }
            let h = h_of(&trial);
            gap = gap.max((h_returned - h) / (1.0 + h_returned.abs()));
            // Next grid point (odometer order).
            let mut i = 0;
            while i < nu {
                index[i] += 1;
                if index[i] <= d {
                    break;
                }
                index[i] = 0;
                i += 1;
            }
            if i == nu {
                break;
            }
        }
    }
    let cost_relative_difference =
        (cost_quadrature - cost_reported).abs() / cost_reported.abs().max(1.0);
    let ok = final_state_error <= tolerance
        && bound_violation <= tolerance
        && gap <= tolerance
        && cost_relative_difference <= tolerance;
    Ok(OcpCheck {
        simulated_final_state: simulated,
        final_state_error,
        bound_violation,
        minimum_condition_gap: gap,
        cost_quadrature,
        cost_reported,
        cost_relative_difference,
        ok,
        tolerance,
    })
}

fn finite_or(v: f64, fallback: f64) -> f64 {
    if v.is_finite() { v } else { fallback }
}

/// The state at `t_end` of `x' = f(t, x, control(t))` from `x0` at `t_start` (see
/// [`integrate`]).
pub fn simulate<S: ControlSystem + ?Sized>(
    sys: &S,
    x0: &[f64],
    t_start: f64,
    t_end: f64,
    control: &dyn Fn(f64) -> Vec<f64>,
    tolerance: f64,
) -> Result<Vec<f64>> {
    let mut rate = |t: f64, x: &[f64], out: &mut [f64]| sys.dynamics(t, x, &control(t), out);
    integrate(x0, t_start, t_end, &mut rate, tolerance)
}

/// The right-hand side `rate(t, y, out)` of an ODE `y' = rate(t, y)` (`out` as long as `y`).
pub type Rate<'a> = dyn FnMut(f64, &[f64], &mut [f64]) -> Result<()> + 'a;

/// The solution at `t_end` of `y' = rate(t, y)` from `y0` at `t_start`, by an adaptive
/// Dormand-Prince 5(4) method whose steps keep the local error below `tolerance` relative to
/// `1 + |y|` in every component.
pub fn integrate(
    y0: &[f64],
    t_start: f64,
    t_end: f64,
    rate: &mut Rate<'_>,
    tolerance: f64,
) -> Result<Vec<f64>> {
    // Dormand and Prince's coefficients (the 5th-order solution is propagated).
    const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
    const A: [[f64; 6]; 7] = [
        [0.0; 6],
        [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    const B5: [f64; 7] = [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ];
    const B4: [f64; 7] = [
        5179.0 / 57600.0,
        0.0,
        7571.0 / 16695.0,
        393.0 / 640.0,
        -92097.0 / 339200.0,
        187.0 / 2100.0,
        1.0 / 40.0,
    ];
    let n = y0.len();
    let mut x = y0.to_vec();
    let mut t = t_start;
    let mut h = (t_end - t_start) / 100.0;
    let mut k = vec![vec![0.0; n]; 7];
    let mut stage = vec![0.0; n];
    let mut x5 = vec![0.0; n];
    let min_step = (t_end - t_start).abs() * 1e-14;
    while t < t_end {
        h = h.min(t_end - t);
        for s in 0..7 {
            for i in 0..n {
                stage[i] = x[i] + h * (0..s).map(|j| A[s][j] * k[j][i]).sum::<f64>();
            }
            let ts = t + C[s] * h;
            rate(ts, &stage, &mut k[s])?;
        }
        let mut err: f64 = 0.0;
        for i in 0..n {
            x5[i] = x[i] + h * (0..7).map(|j| B5[j] * k[j][i]).sum::<f64>();
            let x4 = x[i] + h * (0..7).map(|j| B4[j] * k[j][i]).sum::<f64>();
            let scale = tolerance * (1.0 + x[i].abs().max(x5[i].abs()));
            err = err.max((x5[i] - x4).abs() / scale);
        }
        if err <= 1.0 || h <= min_step {
            t += h;
            x.copy_from_slice(&x5);
        }
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        h = (h * factor).max(min_step);
    }
    Ok(x)
}
