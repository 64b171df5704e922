//! Where a plan exceeds its limits between the gridpoints, predicted from the constraint rows at
//! the stage midpoints, without a dense check.
//!
//! In stage i the path acceleration `u_i` is constant, so `x` is linear in `s` and every row
//! `a(s) u + b(s) x(s) + c(s)` is a smooth function of `s` inside the stage. Its value at the
//! midpoint less the mean of its values at the two ends is the excess that the row's curvature
//! adds between the gridpoints: exact for a parabola, the leading term otherwise. A collocated
//! second-order row, imposed at the stage's start only, is also predicted at the stage's end.
//! The prediction costs one evaluation of the rows at every gridpoint and midpoint (about twice
//! the rows a grid planner evaluates), far less than a dense check and a replan per round.

use crate::Real;
use crate::checker::bound_scale;
use crate::constraint::PathPoint;
use crate::error::Result;
use crate::problem::Problem;
use crate::profile::Profile;
use crate::rows::{Discretization, Order, Row, SpeedDependence};
use tandem_path::PathSamples;

/// A row whose slack (fraction of its limit) at its worst point in the stage is below this, or
/// below four times its predicted excess, is tightened: the replan may make it binding there.
const NEAR_SLACK: Real = 0.01;

/// What the prediction found on one plan.
pub(super) struct Prediction {
    /// `(constraint, row, stage, delta)`: tighten the row at the stage's gridpoints by the
    /// fraction `delta` of its limit (the units of the repair's tightening).
    pub tightenings: Vec<(usize, usize, usize, Real)>,
    /// Per constraint: collocated second-order constraints that the plan exceeds at a stage's
    /// end (for the grid planners to impose at both gridpoints).
    pub interpolate: Vec<bool>,
    /// `(constraint, row, stage, delta)`: collocated rows exceeded at the stage's end by the
    /// fraction `delta / margin` (for NI, which integrates in continuous `s`, to tighten on the
    /// stage).
    pub stage_ends: Vec<(usize, usize, usize, Real)>,
    /// Largest predicted normalized violation (at the midpoints, and at the stage ends of
    /// collocated rows); `-inf` when nothing was predicted.
    pub violation: Real,
}

/// Whether a first-order row bounds `x = sdot^2` from above only: a joint speed limit, which
/// the repair tightens in units of speed.
pub(super) fn is_speed_bound(row: &Row) -> bool {
    row.a == 0.0 && row.c == 0.0 && row.b >= 0.0 && row.lo <= 0.0 && row.hi > 0.0
}

/// Normalized violation of `value` against `row`'s bounds (negative: the slack).
fn violation(value: Real, row: &Row) -> Real {
    let (sl, sh) = (bound_scale(row.lo, row.hi), bound_scale(row.hi, row.lo));
    let up = if row.hi.is_finite() {
        (value - row.hi) / sh
    } else {
        Real::NEG_INFINITY
    };
    let down = if row.lo.is_finite() {
        (row.lo - value) / sl
    } else {
        Real::NEG_INFINITY
    };
    up.max(down)
}

/// Predicts the violations between the gridpoints of `profile` on `problem` and the
/// tightenings that remove them: each predicted excess times `margin` (as the repair's
/// `CertifySettings::margin`: the midpoint underestimates an
/// excess that peaks off-centre, where a higher path derivative jumps inside the stage).
/// Speed-dependent constraints are not predicted (the dense check finds theirs).
pub(super) fn predict(
    problem: &Problem,
    profile: &Profile,
    tolerance: Real,
    margin: Real,
) -> Result<Prediction> {
    let grid = &profile.grid;
    let stages = grid.len() - 1;
    let dof = problem.dof();
    // Gridpoints whose stage end takes the path's left limits (breakpoints).
    let (a, b) = problem.path.domain();
    let knot_tol = 1e-12 * (b - a);
    let left: Vec<usize> = problem
        .path
        .breakpoints()
        .iter()
        .filter_map(|&s| {
            let i = grid.partition_point(|&p| p < s - knot_tol);
            (i > 0 && i < stages && (grid[i] - s).abs() <= knot_tol).then_some(i)
        })
        .collect();
    // (constraint, first order, collocated second order)
    let predicted: Vec<(usize, bool, bool)> = problem
        .constraints
        .iter()
        .enumerate()
        .filter(|(_, c)| !c.is_speed_dependent())
        .map(|(ci, c)| {
            let first = c.order() == Order::First;
            let collocated = !first && c.discretization() == Discretization::Collocation;
            (ci, first, collocated)
        })
        .collect();
    let mut scratch: Vec<_> = problem
        .constraints
        .iter()
        .map(|c| c.new_scratch())
        .collect();
    let max_rows = problem
        .constraints
        .iter()
        .map(|c| c.num_rows())
        .max()
        .unwrap_or(0);
    let mut speed: Vec<Option<SpeedDependence>> = vec![None; max_rows];
    // Rows at the stage's start, middle and end (one constraint's, `max_rows` each).
    let mut rows = vec![Row::default(); 3 * max_rows];
    let (mut q, mut dq, mut ddq) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
    let mut samples = PathSamples::with_capacity(dof, 2 * CHUNK_STAGES + 1);
    let mut points = Vec::with_capacity(2 * CHUNK_STAGES + 1);
    let mut out = Prediction {
        tightenings: Vec::new(),
        interpolate: vec![false; problem.constraints.len()],
        stage_ends: Vec::new(),
        violation: Real::NEG_INFINITY,
    };
    for from in (0..stages).step_by(CHUNK_STAGES) {
        let to = (from + CHUNK_STAGES).min(stages);
        // Gridpoints and midpoints interleaved: point 2l is s_(from + l), 2l + 1 its stage's
        // middle.
        points.clear();
        for i in from..to {
            points.extend([grid[i], 0.5 * (grid[i] + grid[i + 1])]);
        }
        points.push(grid[to]);
        problem.path.eval_grid(&points, &mut samples);
        for &(ci, first, collocated) in &predicted {
            let con = &problem.constraints[ci];
            let m = con.num_rows();
            let mut eval = |p: usize, at_left: bool, out: &mut [Row]| {
                let point = if at_left {
                    problem.path.eval_left(points[p], &mut q, &mut dq, &mut ddq);
                    PathPoint {
                        s: points[p],
                        q: &q,
                        dq: &dq,
                        ddq: &ddq,
                    }
                } else {
                    PathPoint {
                        s: points[p],
                        q: samples.q(p),
                        dq: samples.dq(p),
                        ddq: samples.ddq(p),
                    }
                };
                con.eval(&point, &mut scratch[ci], &mut out[..m], &mut speed[..m])
            };
            let (start, rest) = rows.split_at_mut(max_rows);
            let (mid, end) = rest.split_at_mut(max_rows);
            eval(0, false, start)?;
            for (l, i) in (from..to).enumerate() {
                eval(2 * l + 1, false, mid)?;
                let end_left = left.contains(&(i + 1));
                eval(2 * l + 2, end_left, end)?;
                let stage = Stage {
                    first,
                    collocated,
                    x: [profile.x[i], profile.x[i + 1]],
                    u: profile.u[i],
                    rows: [&start[..m], &mid[..m], &end[..m]],
                };
                stage.predict(ci, i, tolerance, margin, &mut out);
                if end_left {
                    eval(2 * l + 2, false, start)?;
                } else {
                    start[..m].copy_from_slice(&end[..m]);
                }
            }
        }
    }
    Ok(out)
}

/// Stages evaluated per batch of path samples (bounds the buffers).
const CHUNK_STAGES: usize = 512;

/// One stage of the plan with one constraint's rows at its start, middle and end.
struct Stage<'a> {
    /// Whether the constraint is first order.
    first: bool,
    /// Whether it is a collocated second-order one (imposed at the stage's start only).
    collocated: bool,
    /// `x` at the two gridpoints.
    x: [Real; 2],
    /// The stage's `u`.
    u: Real,
    rows: [&'a [Row]; 3],
}

impl Stage<'_> {
    /// Adds the stage's predicted violations and tightenings of constraint `ci` to `out`.
    fn predict(
        &self,
        ci: usize,
        stage: usize,
        tolerance: Real,
        margin: Real,
        out: &mut Prediction,
    ) {
        let [x0, x1] = self.x;
        let u = self.u;
        let [start, mid, end] = self.rows;
        for (k, ((r0, rm), r1)) in start.iter().zip(mid).zip(end).enumerate() {
            let f0 = r0.a * u + r0.b * x0 + r0.c;
            let f1 = r1.a * u + r1.b * x1 + r1.c;
            let fm = rm.a * u + rm.b * 0.5 * (x0 + x1) + rm.c;
            let speed_bound = self.first && is_speed_bound(rm);
            let at_mid = if speed_bound {
                // In units of speed, as the checker measures a speed limit: x = sdot^2.
                (1.0 + violation(fm, rm)).max(0.0).sqrt() - 1.0
            } else {
                violation(fm, rm)
            };
            let at_end = if self.collocated {
                violation(f1, r1)
            } else {
                Real::NEG_INFINITY
            };
            out.violation = out.violation.max(at_mid).max(at_end);
            if at_end > tolerance {
                out.interpolate[ci] = true;
                out.stage_ends.push((ci, k, stage, margin * at_end));
            }
            // The excess over the chord, in units of the side it pushes towards.
            let e = fm - 0.5 * (f0 + f1);
            let excess = if e > 0.0 {
                e / bound_scale(rm.hi, rm.lo)
            } else {
                -e / bound_scale(rm.lo, rm.hi)
            };
            let worst = violation(f0, r0)
                .max(violation(f1, r1))
                .max(violation(fm, rm));
            if !(excess > 0.1 * tolerance && -worst < NEAR_SLACK.max(4.0 * excess)) {
                continue;
            }
            let delta = if speed_bound {
                // `tighten` scales the bound on x by (1 - delta)^2.
                1.0 - (1.0 + margin * excess).powf(-0.5)
            } else {
                margin * excess
            };
            out.tightenings.push((ci, k, stage, delta));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checker::{CheckSettings, Limits, check_trajectory_by_stage};
    use crate::grid::Grid;
    use crate::planners::{PlannerSettings, solve};
    use crate::problem_file::load_problem_file;
    use crate::profile::{Method, Outcome};
    use crate::trajectory::{Trajectory, TrajectoryOptions};

    /// The prediction against the independent checker, on the spline paths of the benchmark
    /// problems with their knots on the grid (no higher derivative jumps inside a stage): the
    /// largest predicted violation is the dense check's largest, within what the check's
    /// sampling (uniform in time, not at the midpoints) and the cubic terms change.
    #[test]
    fn the_predicted_violation_is_the_one_the_checker_measures() {
        for name in ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"] {
            let path = tandem_fixtures::fixture(&format!("topp/problems/{name}.json"));
            let problem = load_problem_file(path).unwrap().problem;
            let limits = Limits::from_problem(&problem).unwrap();
            for n in [120, 600] {
                let grid = Grid::uniform((0.0, 1.0), n).unwrap();
                let planned = solve(&problem, &grid, Method::Ra, &PlannerSettings::default());
                let Outcome::Solved(profile) = planned.unwrap().outcome else {
                    panic!("{name} is feasible");
                };
                let traj = Trajectory::new(&problem, &profile, &TrajectoryOptions::default());
                let settings = CheckSettings::default();
                let (report, _) =
                    check_trajectory_by_stage(&traj.unwrap(), &limits, &settings).unwrap();
                let measured = report.max_violation.max_planned();
                let predicted = predict(&problem, &profile, settings.tolerance, 1.5).unwrap();
                eprintln!(
                    "{name} N={n}: predicted {:.4e}, measured {measured:.4e}",
                    predicted.violation
                );
                assert!(measured > 1e-5, "{name} N={n}: {measured}");
                let ratio = predicted.violation / measured;
                assert!((0.8..=1.05).contains(&ratio), "{name} N={n}: {ratio}");
            }
        }
    }
}
