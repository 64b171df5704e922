//! Getting the TPBVP to converge without hand-holding: the default initial guess and the
//! continuation over a sweep of cost weights.
//!
//! A user asks for a list of weights and gets each one solved, or told why not. The cases are
//! solved in the order given, each warm-started from the last converged solution (its mesh and
//! `y`), and each one through [`solve_tightening`] (smooth clips, then the exact one). When a
//! warm start does not converge, intermediate weights are inserted between the last converged
//! weight and the target (their geometric mean) and solved first, up to a limit; the path
//! taken is reported case by case ([`WeightStep`]). Korayem et al. needed exactly this
//! continuation in the weight: a cold start at the larger weights fails.

use super::tpbvp::{ContinuationStep, OcpSolution, solve_tightening};
use super::{ControlSystem, EndCondition, OptimalControlProblem, Result};
use crate::bvp::BvpSettings;

/// Settings of [`sweep`].
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuationSettings {
    /// Settings of each collocation solve (default: scipy's tolerance `1e-3`, up to 5000
    /// nodes).
    pub bvp: BvpSettings,
    /// Widths of the smooth clips solved before the exact one, decreasing (units of the
    /// control; default `[1.0, 0.1]`); empty for the exact clip only.
    pub saturation_widths: Vec<f64>,
    /// Largest number of intermediate weights inserted within one case (default 6).
    pub max_inserted_weights: usize,
}

impl Default for ContinuationSettings {
    fn default() -> Self {
        Self {
            bvp: BvpSettings {
                max_nodes: 5000,
                ..BvpSettings::default()
            },
            saturation_widths: vec![1.0, 0.1],
            max_inserted_weights: 6,
        }
    }
}

/// One weight solved on the way to a case: the case's own weight, or one inserted before it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WeightStep {
    /// The weight solved.
    pub weight: f64,
    /// Whether it converged with the exact clip.
    pub converged: bool,
    /// Its continuation in the saturation.
    pub saturation: Vec<ContinuationStep>,
}

/// One case of a sweep.
#[derive(Clone, Debug)]
pub struct SweepCase {
    /// The weight asked for.
    pub weight: f64,
    /// Whether it converged (with the exact clip, at this weight).
    pub converged: bool,
    /// The last solve at this weight, or, when every attempt at it failed, the last solve tried
    /// on the way to it: the answer when converged, how far it got otherwise.
    pub solution: OcpSolution,
    /// The weights solved for this case, in order (inserted ones first, the case's own last
    /// when it converged).
    pub path: Vec<WeightStep>,
}

/// The default initial guess for a second-order system whose state starts with `positions`
/// coordinates followed by their rates (`x = [q; qd; ...]`): each coordinate follows the
/// quintic rest-to-rest law between its end values (a free end takes the other end's value,
/// two free ends stay at 0), its rate that law's derivative, every other component and every
/// costate 0. Returns the mesh (`nodes` uniform times on `[0, t_f]`, at least 2) and `y` at
/// the nodes (node-major, length `nodes * 2 nx`).
pub fn quintic_guess<S: ControlSystem>(
    problem: &OptimalControlProblem<S>,
    positions: usize,
    nodes: usize,
) -> (Vec<f64>, Vec<f64>) {
    let nx = problem.system.state_len();
    let positions = positions.min(nx / 2);
    let nodes = nodes.max(2);
    let tf = problem.t_final;
    let value = |c: &EndCondition| match c {
        EndCondition::Fixed(v) => Some(*v),
        EndCondition::Free => None,
    };
    let ends: Vec<(f64, f64)> = (0..positions)
        .map(|i| {
            let (a, b) = (
                value(&problem.boundary.start[i]),
                value(&problem.boundary.end[i]),
            );
            let a0 = a.or(b).unwrap_or(0.0);
            (a0, b.unwrap_or(a0))
        })
        .collect();
    let mut mesh = Vec::with_capacity(nodes);
    let mut y = Vec::with_capacity(nodes * 2 * nx);
    for k in 0..nodes {
        let t = tf * k as f64 / (nodes - 1) as f64;
        let s = t / tf;
        let p = s.powi(3) * (10.0 - 15.0 * s + 6.0 * s * s);
        let dp = 30.0 * s * s * (1.0 - s) * (1.0 - s) / tf;
        let mut node = vec![0.0; 2 * nx];
        for (i, &(a, b)) in ends.iter().enumerate() {
            node[i] = a + (b - a) * p;
            node[positions + i] = (b - a) * dp;
        }
        mesh.push(t);
        y.extend(node);
    }
    (mesh, y)
}

/// Solves `make(w)` for each weight `w` of `weights` in order, starting from `mesh` and
/// `guess` (as for [`super::tpbvp::solve`]) and continuing as the module docs say. `make`
/// builds the problem of a weight (the same system, bounds and ends; only the cost changes).
///
/// Errors: a bad problem, or a system that could not be evaluated; a case that does not
/// converge is reported in its [`SweepCase`], and the next case starts from the last
/// converged one.
pub fn sweep<S, F>(
    make: F,
    weights: &[f64],
    mesh: &[f64],
    guess: &[f64],
    settings: &ContinuationSettings,
) -> Result<Vec<SweepCase>>
where
    S: ControlSystem + Clone,
    F: Fn(f64) -> OptimalControlProblem<S>,
{
    sweep_with_progress(make, weights, mesh, guess, settings, &mut |_, _| {})
}

/// [`sweep`], calling `progress(k, case)` as case `k` (from 0) is done (for a progress
/// display).
pub fn sweep_with_progress<S, F>(
    make: F,
    weights: &[f64],
    mesh: &[f64],
    guess: &[f64],
    settings: &ContinuationSettings,
    progress: &mut dyn FnMut(usize, &SweepCase),
) -> Result<Vec<SweepCase>>
where
    S: ControlSystem + Clone,
    F: Fn(f64) -> OptimalControlProblem<S>,
{
    let (mut mesh, mut guess) = (mesh.to_vec(), guess.to_vec());
    let mut last_weight: Option<f64> = None;
    let mut cases = Vec::with_capacity(weights.len());
    for &weight in weights {
        let mut targets = vec![weight];
        let mut path = Vec::new();
        let mut inserted = 0;
        let (converged, solution) = loop {
            let target = *targets.last().unwrap_or(&weight);
            let problem = make(target);
            let (solution, saturation) = solve_tightening(
                &problem,
                &mesh,
                &guess,
                &settings.bvp,
                &settings.saturation_widths,
            )?;
            let converged = solution.bvp.converged();
            path.push(WeightStep {
                weight: target,
                converged,
                saturation,
            });
            if converged {
                mesh.clone_from(&solution.bvp.x);
                guess.clone_from(&solution.bvp.y);
                last_weight = Some(target);
                targets.pop();
                if targets.is_empty() {
                    break (true, solution);
                }
                continue;
            }
            if inserted == settings.max_inserted_weights {
                break (false, solution);
            }
            inserted += 1;
            targets.push(intermediate(last_weight, target));
        };
        let case = SweepCase {
            weight,
            converged,
            solution,
            path,
        };
        progress(cases.len(), &case);
        cases.push(case);
    }
    Ok(cases)
}

/// The weight solved before `target` when the warm start from `last` failed: their geometric
/// mean (arithmetic when one is 0), or a tenth of the target with nothing solved yet.
fn intermediate(last: Option<f64>, target: f64) -> f64 {
    match last {
        Some(last) if last > 0.0 && target > 0.0 => (last * target).sqrt(),
        Some(last) => 0.5 * (last + target),
        None => 0.1 * target,
    }
}
