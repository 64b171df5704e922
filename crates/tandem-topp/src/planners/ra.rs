//! Reachability analysis (TOPP-RA, Pham & Pham 2018): a backward pass of controllable sets and
//! a greedy forward pass, each stage a 2-variable LP over `(u, x)`.
//!
//! Stage `i` couples `x_(i+1) = x_i + 2 Delta_i u_i` with the rows of gridpoint `i`
//! (collocation) and, for interpolated constraints, the rows of gridpoint `i + 1` evaluated at
//! `(u_i, x_(i+1))`. The controllable set `K_i = [min x_i, max x_i]` over the stage LP with
//! `x_(i+1) in K_(i+1)` and `K_N = {sd_end^2}`; the forward pass takes the largest `u_i` that keeps
//! `x_(i+1)` in `K_(i+1)`. Unlike toppra, no back-off below the boundary is applied: the profile
//! is the exact greedy one, and slight numerical infeasibility (a gap of at most
//! [`RaSettings::recovery_tolerance`]) is resolved by taking the midpoint of the crossed bounds.

use super::reach::{ReachStages, StageAnswer, StageBound, k_hi, reach};
use crate::Real;
use crate::diagnose::{check_ends_on_grid, explain, infeasible_ends};
use crate::error::{Result, ToppError};
use crate::evaluator::GridRows;
use crate::grid::Grid;
use crate::problem::Problem;
use crate::profile::{Method, Outcome, SwitchKind};
use crate::rows::RowId;
use tandem_lp::{Active, Lp2Settings, Lp2Status, Row2, solve_lp2_warm};

/// Settings of the reachability planner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RaSettings {
    /// Tolerances of the stage LPs.
    pub lp: Lp2Settings,
    /// Largest gap between crossed `u` bounds in the forward pass that is treated as numerical
    /// noise (relative to the bounds' magnitude). Default 1e-7.
    pub recovery_tolerance: Real,
}

impl Default for RaSettings {
    fn default() -> Self {
        Self {
            lp: Lp2Settings::default(),
            recovery_tolerance: 1e-7,
        }
    }
}

/// The result of RA: the outcome and the controllable sets `K_i = [lo, hi]` of `x` (as far as the
/// backward pass got; `None` below a failed stage).
#[derive(Clone, Debug)]
pub struct RaResult {
    /// Profile or infeasibility.
    pub outcome: Outcome,
    /// Controllable sets (length N + 1).
    pub controllable_sets: Vec<Option<[Real; 2]>>,
}

/// Solves `problem` on `grid` by reachability analysis.
pub fn solve_ra(problem: &Problem, grid: &Grid, settings: &RaSettings) -> Result<RaResult> {
    let rows = GridRows::build(problem, grid)?;
    solve_ra_rows(problem, &rows, settings)
}

/// RA on rows already evaluated (lets callers time row building and solving apart).
pub fn solve_ra_rows(
    problem: &Problem,
    rows: &GridRows,
    settings: &RaSettings,
) -> Result<RaResult> {
    if rows
        .speed
        .as_ref()
        .is_some_and(|s| s.iter().any(Option::is_some))
    {
        return Err(ToppError::Unsupported(
            "RA needs constraints linear in (sddot, sdot^2); this problem has speed-dependent torque limits or viscous friction: use the NI or DP planner".into(),
        ));
    }
    if let Some(cause) = check_ends_on_grid(problem, rows) {
        return Ok(RaResult {
            outcome: Outcome::Infeasible(infeasible_ends(problem, rows, Method::Ra, cause)),
            controllable_sets: vec![None; rows.grid.stages() + 1],
        });
    }
    let mut stages = Stage::new(problem, rows, settings);
    let r = reach(&mut stages, problem.sd_start, problem.sd_end)?;
    Ok(RaResult {
        outcome: match r.outcome {
            Ok(profile) => Outcome::Solved(profile),
            Err(inf) => Outcome::Infeasible(explain(problem, rows, Method::Ra, inf)),
        },
        controllable_sets: r.controllable_sets,
    })
}

/// Largest relative step down of a gridpoint speed that the forward pass takes to recover from
/// a numerically empty stage (toppra backs off by up to 1e-4 at every stage).
const BACK_OFF: Real = 1e-6;

/// Stages a repair window reaches back, tried in order.
const REPAIR_WINDOWS: [usize; 3] = [4, 16, 64];

/// Per-stage LP assembly, with buffers reused across stages.
struct Stage<'r> {
    problem: &'r Problem,
    rows: &'r GridRows,
    settings: &'r RaSettings,
    lp_rows: Vec<Row2>,
    /// For each LP row: the constraint row it came from (None: the K row).
    origin: Vec<Option<RowId>>,
    hint_min: [Active; 2],
    hint_max: [Active; 2],
}

impl<'r> Stage<'r> {
    fn new(problem: &'r Problem, rows: &'r GridRows, settings: &'r RaSettings) -> Self {
        // The layout of a stage's LP is the same for every stage: each row, its interpolated
        // copy at the stage's end when it has one, then the K row.
        let mut origin = Vec::with_capacity(2 * rows.m + 1);
        for k in 0..rows.m {
            origin.push(Some(rows.ids[k]));
            if rows.interpolated[k] {
                origin.push(Some(rows.ids[k]));
            }
        }
        origin.push(None);
        Self {
            problem,
            rows,
            settings,
            lp_rows: Vec::with_capacity(origin.len()),
            origin,
            hint_min: [Active::None; 2],
            hint_max: [Active::None; 2],
        }
    }

    /// The rows of stage `i` as coefficients of `(u, x)`: `lo <= a u + b x <= hi`, and the K row
    /// (in the order of `origin`).
    fn assemble(&mut self, i: usize, next: [Real; 2]) {
        let g = self.rows;
        let m = g.m;
        let two_delta = 2.0 * g.grid.delta(i);
        let here = i * m..(i + 1) * m;
        let (a, b, c) = (&g.a[here.clone()], &g.b[here.clone()], &g.c[here.clone()]);
        let (lo, hi) = (&g.lo[here.clone()], &g.hi[here]);
        let left = stage_end_is_left(g, i);
        self.lp_rows.clear();
        for k in 0..m {
            self.lp_rows
                .push(Row2::new([a[k], b[k]], lo[k] - c[k], hi[k] - c[k]));
            if g.interpolated[k] {
                let r = if left {
                    g.row_from_left(i + 1, k)
                } else {
                    g.row(i + 1, k)
                };
                self.lp_rows.push(Row2::new(
                    [r.a + two_delta * r.b, r.b],
                    r.lo - r.c,
                    r.hi - r.c,
                ));
            }
        }
        self.lp_rows
            .push(Row2::new([two_delta, 1.0], next[0], next[1]));
    }

    /// `K_i` from `K_(i+1) = next`, or the culprit row when the stage is infeasible.
    fn stage_set(
        &mut self,
        i: usize,
        next: [Real; 2],
    ) -> Result<std::result::Result<[Real; 2], Option<RowId>>> {
        self.assemble(i, next);
        let g = self.rows;
        let bounds = [[Real::NEG_INFINITY, Real::INFINITY], [g.x_lo[i], g.x_hi[i]]];
        // Fast path for min x: if (u, x) = (0, x_lo) is feasible, the minimum is x_lo (the
        // common case: the robot can stand still at the slowest admissible speed).
        let x_min = g.x_lo[i];
        if x_min <= g.x_hi[i] && self.lp_rows.iter().all(|r| contains(r, [0.0, x_min])) {
            return self
                .max_x(i, bounds, x_min)
                .map(|r| r.map(|hi| [x_min, hi]));
        }
        let lo = solve_lp2_warm(
            [0.0, 1.0],
            &self.lp_rows,
            bounds,
            self.hint_min,
            &self.settings.lp,
        )
        .map_err(|e| ToppError::Unsupported(format!("stage LP at gridpoint {i}: {e}")))?;
        match lo.status {
            Lp2Status::Optimal => self.hint_min = lo.active,
            Lp2Status::Infeasible => {
                let culprit = match lo.culprit {
                    Some(Active::Row { index, .. }) => self.origin.get(index).copied().flatten(),
                    Some(Active::Bound { var: 1, .. }) => g.x_hi_row[i],
                    _ => None,
                };
                return Ok(Err(culprit));
            }
            Lp2Status::Unbounded => {
                return Err(ToppError::Unsupported(format!(
                    "the path speed is unbounded below at gridpoint {i}: this cannot happen with x >= 0 (internal error)"
                )));
            }
        }
        let x_min = lo.y[1].max(0.0);
        self.max_x(i, bounds, x_min)
            .map(|r| r.map(|hi| [x_min, hi]))
    }

    /// The largest x of the assembled stage LP (at least `x_min`, its smallest).
    fn max_x(
        &mut self,
        i: usize,
        bounds: [[Real; 2]; 2],
        x_min: Real,
    ) -> Result<std::result::Result<Real, Option<RowId>>> {
        // Fast paths, both exact: the velocity bound itself is reachable, or the previous
        // stage's optimal vertex (same rows) is optimal again. Otherwise the full LP.
        let x_hi = bounds[1][1];
        if x_hi.is_finite() && self.admits_some_u(x_hi) {
            return Ok(Ok(x_hi.max(x_min)));
        }
        if let Some(x) = self.hint_vertex_max(bounds) {
            return Ok(Ok(x.max(x_min)));
        }
        let hi = solve_lp2_warm(
            [0.0, -1.0],
            &self.lp_rows,
            bounds,
            self.hint_max,
            &self.settings.lp,
        )
        .map_err(|e| ToppError::Unsupported(format!("stage LP at gridpoint {i}: {e}")))?;
        match hi.status {
            Lp2Status::Optimal => self.hint_max = hi.active,
            Lp2Status::Unbounded => {
                return Err(ToppError::Unsupported(format!(
                    "no constraint bounds the path speed at s = {} (gridpoint {i}): add a velocity, acceleration or torque limit",
                    self.rows.grid.points()[i]
                )));
            }
            Lp2Status::Infeasible => return Ok(Err(None)),
        }
        Ok(Ok(hi.y[1].max(x_min)))
    }

    /// Re-plans `x_(j0+1) ..= x_j1` (j0 = j1 - w for growing windows w) by an LP that maximizes
    /// their sum with `x_j0` fixed, every stage row, `x_i <= K_i` and `x_j1 in K_j1`, so that the
    /// profile keeps moving through gridpoint `j1`. Returns `j0` when the window moved. The
    /// stage rows are linear in the gridpoint speeds once `u_i = (x_(i+1) - x_i) / (2 Delta_i)`
    /// is substituted.
    fn repair_window(
        &mut self,
        k: &[Option<[Real; 2]>],
        x: &mut [Real],
        j1: usize,
        stop_tol: Real,
    ) -> Option<usize> {
        for w in REPAIR_WINDOWS {
            let j0 = j1.saturating_sub(w);
            let nv = j1 - j0;
            if nv == 0 {
                return None;
            }
            let (mut a, mut lo, mut hi) = (Vec::new(), Vec::new(), Vec::new());
            for stage in j0..j1 {
                let next = k[stage + 1]?;
                self.assemble(stage, next);
                let two_delta = 2.0 * self.rows.grid.delta(stage);
                for r in &self.lp_rows {
                    // alpha u + beta x_k = (alpha / 2D) x_(k+1) + (beta - alpha / 2D) x_k
                    let (c_next, c_here) =
                        (r.coef[0] / two_delta, r.coef[1] - r.coef[0] / two_delta);
                    let mut row = vec![0.0; nv];
                    let (mut l, mut h) = (r.lo, r.hi);
                    row[stage - j0] += c_next;
                    if stage == j0 {
                        l -= c_here * x[j0];
                        h -= c_here * x[j0];
                    } else {
                        row[stage - j0 - 1] += c_here;
                    }
                    a.extend_from_slice(&row);
                    lo.push(l);
                    hi.push(h);
                }
            }
            let var_lo: Vec<Real> = (j0 + 1..=j1)
                .map(|i| self.rows.x_lo[i].max(k[i].map_or(0.0, |s| s[0])))
                .collect();
            let var_hi: Vec<Real> = (j0 + 1..=j1).map(|i| k_hi(k, i)).collect();
            let c = vec![-1.0; nv];
            let problem = tandem_lp::DenseProblem {
                c: &c,
                a: &a,
                row_lo: &lo,
                row_hi: &hi,
                var_lo: &var_lo,
                var_hi: &var_hi,
            };
            let mut lp = tandem_lp::DenseLp::new(nv, lo.len());
            let Ok(sol) = lp.solve(&problem, &tandem_lp::DenseSettings::default()) else {
                continue;
            };
            if sol.status != tandem_lp::DenseStatus::Optimal {
                continue;
            }
            let y = sol.y.to_vec();
            // Accept when the patch keeps every stage moving.
            let moving = (0..nv).all(|m| {
                let before = if m == 0 { x[j0] } else { y[m - 1] };
                before.max(y[m]) > stop_tol
            });
            if moving {
                for (m, v) in y.iter().enumerate() {
                    x[j0 + 1 + m] = v.clamp(var_lo[m], var_hi[m]);
                }
                return Some(j0);
            }
        }
        None
    }

    /// The largest admissible `x <= x_i` of stage `i` by the full LP, if it is within
    /// [`BACK_OFF`] of `x_i` (a numerical, not a real, infeasibility).
    fn back_off_lp(&mut self, i: usize, x_i: Real, next: [Real; 2]) -> Option<Real> {
        self.assemble(i, next);
        let g = self.rows;
        let bounds = [
            [Real::NEG_INFINITY, Real::INFINITY],
            [g.x_lo[i], x_i.min(g.x_hi[i])],
        ];
        let sol = solve_lp2_warm(
            [0.0, -1.0],
            &self.lp_rows,
            bounds,
            [Active::None; 2],
            &self.settings.lp,
        )
        .ok()?;
        if sol.status != Lp2Status::Optimal {
            return None;
        }
        // Shave the LP's own feasibility tolerance off as well.
        let x = sol.y[1] * (1.0 - 10.0 * self.settings.lp.feas_tol);
        (x >= x_i * (1.0 - BACK_OFF) && x <= x_i).then_some(x.max(0.0))
    }

    /// Whether some `u` satisfies every assembled row at `x` (exact comparisons).
    fn admits_some_u(&self, x: Real) -> bool {
        let (mut lo, mut hi) = (Real::NEG_INFINITY, Real::INFINITY);
        for r in &self.lp_rows {
            let (a, rest) = (r.coef[0], r.coef[1] * x);
            if a == 0.0 {
                if rest < r.lo || rest > r.hi {
                    return false;
                }
            } else if a > 0.0 {
                lo = lo.max((r.lo - rest) / a);
                hi = hi.min((r.hi - rest) / a);
            } else {
                lo = lo.max((r.hi - rest) / a);
                hi = hi.min((r.lo - rest) / a);
            }
        }
        lo <= hi
    }

    /// The maximum of x if the vertex of the previous stage's two active rows is optimal for
    /// this stage too: primal feasible (to 1e-12 relative) and dual feasible.
    fn hint_vertex_max(&self, bounds: [[Real; 2]; 2]) -> Option<Real> {
        let side_row = |act: Active| -> Option<([Real; 2], Real)> {
            match act {
                Active::Row { index, side } => {
                    let r = self.lp_rows.get(index)?;
                    match side {
                        tandem_lp::Side::Upper => Some((r.coef, r.hi)),
                        tandem_lp::Side::Lower => Some(([-r.coef[0], -r.coef[1]], -r.lo)),
                    }
                }
                _ => None,
            }
        };
        let (g1, h1) = side_row(self.hint_max[0])?;
        let (g2, h2) = side_row(self.hint_max[1])?;
        if !(h1.is_finite() && h2.is_finite()) {
            return None;
        }
        let det = g1[0] * g2[1] - g1[1] * g2[0];
        let scale = (g1[0].abs() + g1[1].abs()) * (g2[0].abs() + g2[1].abs());
        if det.abs() <= 1e-12 * scale {
            return None;
        }
        // Vertex: g1 . y = h1, g2 . y = h2.
        let y = [
            (h1 * g2[1] - h2 * g1[1]) / det,
            (g1[0] * h2 - g2[0] * h1) / det,
        ];
        // Dual feasibility for max x: (0, 1) = l1 g1 + l2 g2 with l1, l2 >= 0.
        let l1 = -g2[0] / det;
        let l2 = g1[0] / det;
        if l1 < 0.0 || l2 < 0.0 {
            return None;
        }
        if y[1] < bounds[1][0] || y[1] > bounds[1][1] {
            return None;
        }
        let feasible = self.lp_rows.iter().all(|r| {
            let v = r.coef[0] * y[0] + r.coef[1] * y[1];
            let tol =
                1e-12 * (r.coef[0].abs() * y[0].abs() + r.coef[1].abs() * y[1].abs()).max(1.0);
            v >= r.lo - tol && v <= r.hi + tol
        });
        feasible.then_some(y[1])
    }

    /// Largest `u_i` at `x_i = x` keeping `x_(i+1)` in `next`, and what bounds it. Reads the
    /// grid rows directly (no LP assembly).
    fn greedy_u(&mut self, i: usize, x: Real, next: [Real; 2]) -> StageAnswer<(Real, StageBound)> {
        let g = self.rows;
        let delta = g.grid.delta(i);
        let mut lo = UEnd {
            value: Real::NEG_INFINITY,
            from: StageBound::Free,
        };
        let mut hi = UEnd {
            value: Real::INFINITY,
            from: StageBound::Free,
        };
        let mut add = |a: Real, rest: Real, r_lo: Real, r_hi: Real, from: StageBound| {
            if a == 0.0 {
                return; // rows without u were enforced on x by the backward pass
            }
            let (l, h) = if a > 0.0 {
                ((r_lo - rest) / a, (r_hi - rest) / a)
            } else {
                ((r_hi - rest) / a, (r_lo - rest) / a)
            };
            if l > lo.value {
                lo = UEnd { value: l, from };
            }
            if h < hi.value {
                hi = UEnd { value: h, from };
            }
        };
        // The stage's rows in the layout of `assemble`, read from the table directly.
        let m = g.m;
        let here = i * m..(i + 1) * m;
        let (ra, rb, rc) = (&g.a[here.clone()], &g.b[here.clone()], &g.c[here.clone()]);
        let (rlo, rhi) = (&g.lo[here.clone()], &g.hi[here]);
        let left = stage_end_is_left(g, i);
        for k in 0..m {
            let from = StageBound::Row(g.ids[k]);
            add(ra[k], rb[k] * x + rc[k], rlo[k], rhi[k], from);
            if g.interpolated[k] {
                let r = if left {
                    g.row_from_left(i + 1, k)
                } else {
                    g.row(i + 1, k)
                };
                add(r.a + 2.0 * delta * r.b, r.b * x + r.c, r.lo, r.hi, from);
            }
        }
        add(2.0 * delta, x, next[0], next[1], StageBound::Next);
        if lo.value > hi.value {
            let scale = lo.value.abs().max(hi.value.abs()).max(1.0);
            if lo.value - hi.value > self.settings.recovery_tolerance * scale {
                return Err(match (lo.from, hi.from) {
                    (StageBound::Row(id), _) | (_, StageBound::Row(id)) => Some(id),
                    _ => None,
                });
            }
            return Ok((0.5 * (lo.value + hi.value), hi.from));
        }
        if !hi.value.is_finite() {
            return Ok((0.0, StageBound::Free));
        }
        Ok((hi.value, hi.from))
    }
}

impl ReachStages for Stage<'_> {
    fn grid(&self) -> &Grid {
        &self.rows.grid
    }

    fn x_range(&self, i: usize) -> (Real, Real, Option<RowId>) {
        (self.rows.x_lo[i], self.rows.x_hi[i], self.rows.x_hi_row[i])
    }

    fn controllable(&mut self, i: usize, next: [Real; 2]) -> Result<StageAnswer<[Real; 2]>> {
        self.stage_set(i, next)
    }

    fn greedy(
        &mut self,
        i: usize,
        x: Real,
        next: [Real; 2],
    ) -> Result<StageAnswer<(Real, StageBound)>> {
        Ok(self.greedy_u(i, x, next))
    }

    fn back_off(&mut self, i: usize, x: Real, next: [Real; 2]) -> Result<Option<Real>> {
        Ok(self.back_off_lp(i, x, next))
    }

    fn repair(
        &mut self,
        k: &[Option<[Real; 2]>],
        x: &mut [Real],
        j1: usize,
        stop_tol: Real,
    ) -> Option<usize> {
        self.repair_window(k, x, j1, stop_tol)
    }

    /// Singular where the binding row's `a` nearly vanishes, discontinuous where the velocity
    /// bound jumps, else tangent.
    fn rejoin_kind(&self, i: usize, id: RowId) -> SwitchKind {
        let rows = self.rows;
        let k = rows.ids.iter().position(|r| *r == id).unwrap_or(0);
        let a = rows.a.get(i * rows.m + k).copied().unwrap_or(1.0);
        let scale = rows.a[i * rows.m..(i + 1) * rows.m]
            .iter()
            .fold(0.0, |m: Real, v| m.max(v.abs()));
        if a.abs() <= 1e-3 * scale.max(1e-12) {
            SwitchKind::Singular
        } else if (rows.x_hi[i] - rows.x_hi[i - 1]).abs() > 0.1 * rows.x_hi[i].abs().max(1e-12) {
            SwitchKind::Discontinuous
        } else {
            SwitchKind::Tangent
        }
    }

    fn limit_name(&self, id: RowId) -> String {
        self.problem.row_name(id)
    }
}

/// Whether the stage ending at gridpoint `i + 1` sees left-limit rows there (a breakpoint).
#[inline]
fn stage_end_is_left(g: &GridRows, i: usize) -> bool {
    !g.left.is_empty() && g.left.binary_search_by_key(&(i + 1), |(p, _)| *p).is_ok()
}

/// One end of the forward pass's `u` interval and what sets it.
#[derive(Clone, Copy)]
struct UEnd {
    value: Real,
    from: StageBound,
}

/// Whether `y` satisfies the LP row exactly.
#[inline]
fn contains(r: &Row2, y: [Real; 2]) -> bool {
    let v = r.coef[0] * y[0] + r.coef[1] * y[1];
    v >= r.lo && v <= r.hi
}

#[cfg(test)]
mod fit_tests {
    use super::*;
    use crate::checker::{CheckSettings, Limits, check_trajectory};
    use crate::phase::RowModel;
    use crate::planners::ni::{NiSettings, solve_ni, solve_ni_model};
    use crate::planners::reach::fit_to_stages;
    use crate::profile::Profile;
    use crate::sample::{RandomProblemOptions, random_problem};
    use crate::trajectory::{Trajectory, TrajectoryOptions};

    /// The trajectory through `x` and the worst violation the checker finds at its gridpoints.
    fn at_gridpoints(problem: &Problem, like: &Profile, x: &[Real]) -> (Real, Real) {
        let grid = &like.grid;
        let u = (0..x.len() - 1)
            .map(|i| (x[i + 1] - x[i]) / (2.0 * (grid[i + 1] - grid[i])))
            .collect();
        let p = Profile {
            x: x.to_vec(),
            u,
            ..like.clone()
        };
        let t = Trajectory::new(problem, &p, &TrajectoryOptions::default()).unwrap();
        let limits = Limits::from_problem(problem).unwrap();
        let c = check_trajectory(&t, &limits, &CheckSettings::default()).unwrap();
        (p.duration(), c.at_gridpoints.unwrap().max_violation.max())
    }

    /// The fit written for any system (over RA's stages) against NI's own fit over the rows:
    /// NI's unfitted samples on random problems with velocity, acceleration (interpolated)
    /// and torque (collocated) limits, fitted both ways, hold every limit at the gridpoints
    /// by the independent checker (the samples do not), never rise above the samples, and
    /// take the same time within 1e-4 (the fit over the stages lowers exactly to each
    /// stage's set, the one over rows a little more: 2e-5 of the time on the first case).
    #[test]
    fn the_generic_fit_holds_the_limits_like_the_fit_over_rows() {
        let opts = RandomProblemOptions {
            acceleration: true,
            ..RandomProblemOptions::default()
        };
        let mut fitted = 0;
        for seed in 0..tandem_fixtures::random_cases(6) {
            let problem = random_problem(seed, &opts).unwrap();
            let grid = Grid::uniform_with_breakpoints(problem.path.as_ref(), 60).unwrap();
            let settings = NiSettings::default();
            let samples = solve_ni_model(RowModel::new(&problem).unwrap(), &grid, &settings)
                .unwrap()
                .outcome;
            let (Outcome::Solved(raw), Outcome::Solved(by_rows)) =
                (samples, solve_ni(&problem, &grid, &settings).unwrap())
            else {
                continue;
            };
            let rows = GridRows::build(&problem, &grid).unwrap();
            let ra_settings = RaSettings::default();
            let mut x = raw.x.clone();
            let stats =
                fit_to_stages(&mut Stage::new(&problem, &rows, &ra_settings), &mut x).unwrap();
            assert_eq!(stats.unresolved, 0, "seed {seed}");
            assert!(x.iter().zip(&raw.x).all(|(a, b)| a <= b), "seed {seed}");
            let (t_stages, v_stages) = at_gridpoints(&problem, &by_rows, &x);
            let (t_rows, v_rows) = at_gridpoints(&problem, &by_rows, &by_rows.x);
            assert!(
                v_stages <= 1e-9 && v_rows <= 1e-9,
                "seed {seed}: {v_stages} {v_rows}"
            );
            assert!(
                (t_stages / t_rows - 1.0).abs() <= 1e-4,
                "seed {seed}: {t_stages} s (stages) vs {t_rows} s (rows)"
            );
            if stats.lowered > 0 {
                fitted += 1;
                let (_, v_raw) = at_gridpoints(&problem, &by_rows, &raw.x);
                assert!(v_raw > 0.0, "seed {seed}: the samples needed no fit");
            }
        }
        assert!(fitted > 0, "no case needed a fit");
    }
}
