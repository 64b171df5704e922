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
//!
//! # The exact optimum
//!
//! The greedy profile is the optimum of the discretized problem only where starting a stage
//! faster never lowers the best reachable next speed (every row's coefficients on `x_i` and
//! `x_(i+1)` of opposite signs or one zero: the lattice property). With collocated rows this
//! fails where `b / a > 1 / (2 Delta)`: on coarse grids often, on fine ones near the zeros of
//! a row's `a` (b2_panda_vat_tight at N = 100: greedy 6.77866 s, optimum 6.67962 s, 1.5 %;
//! at N = 1000: 1.0e-4; c_ur5_vt at N = 1000: 6.3e-4). With [`RaSettings::exact`] (off by
//! default, for its cost below) RA then returns the optimum, `min T(x) = sum_i 2 Delta_i / (sqrt(x_i) +
//! sqrt(x_(i+1)))` (convex) subject to exactly the stage rows above:
//!
//! 1. *Certificate.* Stage by stage the greedy values are shown to be the largest feasible
//!    ones: by the signs of the rows' coefficients (no work beyond a pass over the rows), or
//!    where they do not show it, by an LP over the starts below the greedy one
//!    ([`Refinement::Certified`]; then nothing else runs).
//! 2. *Windows.* Around a stage `f` where the certificate fails, first the window with one
//!    degree of freedom (`Stage::solve_one_dof`): with `x_f = t`, the largest values to the
//!    left and, from `x_f`, to the right (each gridpoint tied to the next by its stage's tight
//!    row) until they meet the greedy values or the controllable sets' tops; Newton's method
//!    on the window's time in `t`, then a proof of optimality by the tight rows' multipliers
//!    (nonnegative, solved inward from both ends). Where that proof fails (several same-sign
//!    rows tight in a row, as on the coarse grids and in the chattering near a singular
//!    point), the window is solved by the chain interior-point method of
//!    `planners/ra_exact.rs` (tridiagonal Newton systems, `O(N)` per iteration) with its ends
//!    bounded by the profile's values there, grown until its optimum meets the profile at
//!    both ends; the certificate then goes on. See `Stage::refine` for why the pieces
//!    together are the optimum.
//! 3. *Checks.* The result must hold every row of the changed stages to 1e-9 (relative) and
//!    be faster than the greedy profile; else the greedy profile is kept
//!    ([`Refinement::Kept`] says why).
//!
//! *Cost* (criterion medians, `cargo bench -p tandem-topp --bench ra -- /solve --warm-up-time 1
//! --measurement-time 3`, `solve-exact` over `solve` (greedy) in the same run, at N = 100, 1000,
//! 10000):
//! c_ur5_vt 20, 1.69, 1.37 (at N = 1000 and 10000 every window by the one-parameter method);
//! a_panda_va 16, 12, 20 and b2_panda_vat_tight 13.5, 9.2, 12, where windows still go to the
//! interior-point method (their optimum has several degrees of freedom near a singular
//! point). The interior-point window starts as far back as the one-parameter method's last
//! left chain reached, so each is solved once rather than grown by doubling (at N = 1000 that
//! took the a_panda_va and b2 ratios from 30 and 22 to 12 and 9.2). At that cost it is off by
//! default: the default RA is the greedy pass, as fast as before; the exact optimum is one
//! setting away, and certified planning (`crate::certify`) works with either.
//!
//! The profile's `u`, binding limits and switching points are those of the refined `x`. An
//! interior-point method was chosen over an active-set or cutting-plane method because its
//! iteration count hardly depends on how many rows change from active to inactive (the
//! windows move many at once), and each iteration is one tridiagonal solve; `tests/ra_exact.rs`
//! checks it against Kelley's cutting-plane method on the epigraph form.

use super::ra_exact::{Chain, ChainFailure, ChainRow, ChainSettings, solve_chain, term};
use super::reach::{ReachStages, StageAnswer, StageBound, binding_of, k_hi, profile_of, reach};
use crate::Real;
use crate::diagnose::{check_ends_on_grid, explain, infeasible_ends};
use crate::error::{Result, ToppError};
use crate::evaluator::GridRows;
use crate::grid::Grid;
use crate::problem::Problem;
use crate::profile::{Binding, Method, Outcome, Profile, SwitchKind};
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
    /// Whether the greedy profile is made the exact optimum of the discretized problem (see the
    /// module docs): certified optimal by a cheap test, or else replaced by the optimum of the
    /// interior-point method. `false` gives the greedy profile of TOPP-RA (toppra's answer).
    /// Default `false`: the exact optimum costs 9 to 20 times the greedy pass on two of the
    /// three benchmark problems (module docs).
    pub exact: bool,
}

impl Default for RaSettings {
    fn default() -> Self {
        Self {
            lp: Lp2Settings::default(),
            recovery_tolerance: 1e-7,
            exact: false,
        }
    }
}

/// What the exact refinement ([`RaSettings::exact`]) did with the greedy profile.
#[derive(Clone, Debug, PartialEq)]
pub enum Refinement {
    /// Not run: switched off, or no profile (infeasible) or one that stops for a whole stage.
    Off,
    /// The greedy profile is optimal: at every stage the best reachable next speed does not
    /// fall as the stage starts faster (by the signs of the rows' coefficients, or at the
    /// `checked` stages where the signs do not show it, by an LP).
    Certified {
        /// Stages checked by an LP.
        checked: usize,
    },
    /// The greedy profile was replaced by the optimum of the discretized problem.
    Refined {
        /// The greedy profile's duration (s).
        greedy_duration: Real,
        /// Interior-point iterations.
        iterations: usize,
        /// Bound on the distance of the duration from the optimum (s).
        gap: Real,
    },
    /// The refinement found nothing better or failed: the greedy profile is kept.
    Kept {
        /// Why.
        reason: String,
    },
}

/// The result of RA: the outcome and the controllable sets `K_i = [lo, hi]` of `x` (as far as the
/// backward pass got; `None` below a failed stage).
#[derive(Clone, Debug)]
pub struct RaResult {
    /// Profile or infeasibility.
    pub outcome: Outcome,
    /// Controllable sets (length N + 1).
    pub controllable_sets: Vec<Option<[Real; 2]>>,
    /// What the exact refinement did.
    pub refinement: Refinement,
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
            refinement: Refinement::Off,
        });
    }
    let mut stages = Stage::new(problem, rows, settings);
    let r = reach(&mut stages, problem.sd_start, problem.sd_end)?;
    let (outcome, refinement) = match r.outcome {
        Ok(profile) if settings.exact => {
            let (profile, how) = stages.refine(profile, &r.controllable_sets)?;
            (Outcome::Solved(profile), how)
        }
        Ok(profile) => (Outcome::Solved(profile), Refinement::Off),
        Err(inf) => (
            Outcome::Infeasible(explain(problem, rows, Method::Ra, inf)),
            Refinement::Off,
        ),
    };
    Ok(RaResult {
        outcome,
        controllable_sets: r.controllable_sets,
        refinement,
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
    /// Windows the forward pass re-planned (its profile is then not the greedy one).
    repaired: usize,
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
            repaired: 0,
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
                self.repaired += 1;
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
    fn greedy_u(&self, i: usize, x: Real, next: [Real; 2]) -> StageAnswer<(Real, StageBound)> {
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

/// Largest relative violation of a stage row (against the size of its terms and bounds) that
/// a refined profile may have; the checker reports violations above 1e-6 of a limit.
const EXACT_FEASIBILITY: Real = 1e-9;

/// Relative amount by which the best next speed of a stage checked by LP may exceed the greedy
/// one for the greedy profile to count as optimal.
const CERTIFY_TOLERANCE: Real = 1e-9;

/// Stages on each side of a stage the certificate cannot show optimal in the first window.
const WINDOW: usize = 8;

/// Window solves per failing stage before the whole grid is solved at once.
const MAX_WINDOW_SOLVES: usize = 12;

/// Relative widening of the top of a controllable set as a bound of the exact problem (the LP
/// that computes it stops within 1e-10 of a row).
const K_WIDEN: Real = 1e-8;

/// Largest relative distance of a window's end below its pin that counts as "at the pin".
const PIN_TOLERANCE: Real = 1e-10;

impl Stage<'_> {
    /// The greedy profile if it is optimal, else the optimum of the discretized problem by the
    /// chain interior-point method ([`super::ra_exact`]) on windows of stages around the
    /// stages where the greedy choice may be wrong; never a slower or infeasible profile.
    ///
    /// The stages are certified from the start ([`Stage::first_failure`]) while the profile's
    /// values are the largest feasible ones. At a stage `f` where that cannot be shown, a
    /// window around it is solved with one degree of freedom if its optimum has one
    /// ([`Stage::solve_one_dof`], with the same pins as below), else a window `[j0, j1]`
    /// around it is solved alone by the interior-point method, its ends bounded above by their
    /// values (pins): `j0` inside the certified part (so no feasible `x_j0` is larger), `j1` a
    /// gridpoint where the greedy profile is on top of its controllable set (no feasible
    /// `x_j1` is larger either). The window is accepted when its optimum has both ends at the
    /// pins (then it joins the greedy profile outside), else it grows on that side (merging
    /// with an earlier window if needed); then the certificate goes on from `j1`. Every
    /// feasible profile is componentwise below the certified greedy values and, inside each
    /// window, takes at least the window's optimal time, so the result is the optimum (to the
    /// method's tolerances).
    fn refine(
        &mut self,
        greedy: Profile,
        k: &[Option<[Real; 2]>],
    ) -> Result<(Profile, Refinement)> {
        let t_greedy = greedy.duration();
        if !t_greedy.is_finite() {
            return Ok((greedy, Refinement::Off));
        }
        let n = self.rows.grid.stages();
        let keep = |greedy, reason: String| Ok((greedy, Refinement::Kept { reason }));
        let scale = greedy.x.iter().fold(0.0, |m: Real, v| m.max(*v));
        if scale <= 0.0 || scale.is_nan() {
            return keep(greedy, "the path speed is zero throughout".into());
        }
        let mut x = greedy.x.clone();
        let mut windows: Vec<[usize; 2]> = Vec::new();
        // Gridpoints `[j0, j1]` whose inner values changed.
        let mut changed: Vec<[usize; 2]> = Vec::new();
        let mut dof = DofWindow::default();
        let (mut checked, mut iterations, mut gap) = (0, 0, 0.0);
        // A forward pass that re-planned stages is not greedy there: solve the whole grid.
        let mut from = if self.repaired > 0 { None } else { Some(0) };
        loop {
            let f = match from {
                Some(start) => match self.first_failure(start, &x, k, &mut checked) {
                    Some(f) => f,
                    None => break,
                },
                None => 0,
            };
            if from.is_some() {
                let floor = windows.last().map_or(0, |w| w[1]);
                dof.vals.clear();
                if let Some(([j0, j1, end], g)) = self.solve_one_dof(f, &mut x, k, floor, &mut dof)
                {
                    windows.push([j0, j1]);
                    if x[j0..=end] != greedy.x[j0..=end] {
                        changed.push([j0, end]);
                    }
                    gap += g / t_greedy;
                    if j1 >= n {
                        break;
                    }
                    from = Some(j1);
                    continue;
                }
            }
            // The one-parameter method's last window, where it got one, shows how far back the
            // optimum leaves the greedy profile: the interior-point window starts there (with
            // a margin) rather than growing to it.
            let reach_back = if from.is_some() && !dof.vals.is_empty() && dof.j0 < f {
                f - dof.j0 + WINDOW / 2
            } else {
                0
            };
            let (mut wl, mut wr) = (WINDOW.max(reach_back), WINDOW);
            let floor = |w: &[[usize; 2]]| w.last().map_or(0, |w| w[1]);
            let mut j0 = if from.is_none() {
                0
            } else {
                f.saturating_sub(wl).max(floor(&windows))
            };
            let mut j1 = if from.is_none() {
                n
            } else {
                self.right_pin(f + 1 + wr, &x, k)
            };
            let mut solves = 0;
            loop {
                solves += 1;
                if solves > MAX_WINDOW_SOLVES {
                    (j0, j1) = (0, n);
                    windows.clear();
                    changed.clear();
                }
                let Some(chain) = self.chain(&x, k, t_greedy, scale, j0, j1) else {
                    return keep(greedy, "a limit holds only with equality".into());
                };
                let y0: Vec<Real> = x[j0..=j1].iter().map(|x| x / scale).collect();
                let sol = match solve_chain(&chain, &y0, &ChainSettings::default()) {
                    Ok(sol) => sol,
                    Err(ChainFailure::NotConverged { gap, residual }) => {
                        return keep(
                            greedy,
                            format!(
                                "the interior-point method did not converge on stages {j0}..{j1} (bound on the gap {gap:.1e} of the duration, residual {residual:.1e})"
                            ),
                        );
                    }
                    Err(ChainFailure::Numerical) => {
                        return keep(
                            greedy,
                            format!(
                                "numerical failure of the interior-point method on stages {j0}..{j1}"
                            ),
                        );
                    }
                };
                // An end below its pin: a lower pin gains, grow the window on that side.
                let at_pin = |j: usize| sol.y[j - j0] >= y0[j - j0] * (1.0 - PIN_TOLERANCE);
                let left_ok = at_pin(j0);
                let right_ok = at_pin(j1);
                if left_ok && right_ok || (j0, j1) == (0, n) {
                    // The ends go to their pins exactly, the values between them in proportion
                    // (moving a value next to a pin alone would change that stage's u by the
                    // gap over 2 Delta).
                    let nl = j1 - j0;
                    let ratio = |j: usize| {
                        let y = sol.y[j];
                        if y > 0.0 { y0[j] / y } else { 1.0 }
                    };
                    let (r0, r1) = (ratio(0), ratio(nl));
                    for (j, y) in sol.y.iter().enumerate() {
                        let i = j0 + j;
                        if chain.fixed[j].is_none() && i != j0 && i != j1 {
                            let r = r0 + (r1 - r0) * j as Real / nl as Real;
                            x[i] = (y * r * scale)
                                .clamp(self.rows.x_lo[i], self.rows.x_hi[i])
                                .max(0.0);
                        }
                    }
                    iterations += sol.iterations;
                    gap += sol.gap;
                    windows.push([j0, j1]);
                    // An earlier window merged into this one is inside it.
                    while changed.last().is_some_and(|c| c[0] >= j0) {
                        changed.pop();
                    }
                    changed.push([j0, j1]);
                    break;
                }
                if !left_ok {
                    if j0 > floor(&windows) {
                        wl *= 2;
                        j0 = f.saturating_sub(wl).max(floor(&windows));
                    } else if let Some(prev) = windows.pop() {
                        j0 = prev[0];
                    }
                }
                if !right_ok {
                    wr *= 2;
                    j1 = self.right_pin(f + 1 + wr, &x, k);
                }
            }
            if j1 >= n {
                break;
            }
            from = Some(j1);
        }
        if changed.is_empty() {
            return Ok((greedy, Refinement::Certified { checked }));
        }
        let violation = self.violation(&x, &changed);
        if violation > EXACT_FEASIBILITY {
            return keep(
                greedy,
                format!("the refined profile violates a limit by {violation:.1e} (relative)"),
            );
        }
        let binding = self.bindings(&x, k, &greedy.binding, &changed);
        let profile = profile_of(self, k, x, binding);
        let t = profile.duration();
        if t >= t_greedy * (1.0 - 1e-12) || t.is_nan() {
            return keep(greedy, "the greedy profile is optimal".into());
        }
        Ok((
            profile,
            Refinement::Refined {
                greedy_duration: t_greedy,
                iterations,
                gap: gap * t_greedy,
            },
        ))
    }

    /// The first stage at or after `start` where the certificate fails: up to it the values
    /// `x` (the greedy pass's, from the start or from a raised window end) are the largest
    /// feasible ones (given that `x_start` is). By induction: if
    /// `x_i` is the largest feasible value at gridpoint `i`, the largest feasible `x_(i+1)` is
    /// the best next speed over the starts `x_i' <= x_i`; the greedy pass took the one from
    /// `x_i` itself, which is the best wherever every row's coefficients on `x_i` and `x_(i+1)`
    /// are of opposite signs or zero (the lattice property, [`Stage::lattice`]). At the other
    /// stages (counted in `checked`) an LP maximizes the next speed over the starts in
    /// `[K_i lo, x_i]`.
    fn first_failure(
        &mut self,
        start: usize,
        x: &[Real],
        k: &[Option<[Real; 2]>],
        checked: &mut usize,
    ) -> Option<usize> {
        let g = self.rows;
        for i in start..g.grid.stages() {
            if self.lattice(i) {
                continue;
            }
            *checked += 1;
            let (Some(here), Some(next)) = (k[i], k[i + 1]) else {
                return Some(i);
            };
            self.assemble(i, next);
            let two_delta = 2.0 * g.grid.delta(i);
            let lo = g.x_lo[i].max(here[0]).min(x[i]);
            let bounds = [[Real::NEG_INFINITY, Real::INFINITY], [lo, x[i]]];
            let Ok(sol) =
                tandem_lp::solve_lp2([-two_delta, -1.0], &self.lp_rows, bounds, &self.settings.lp)
            else {
                return Some(i);
            };
            if sol.status != Lp2Status::Optimal {
                return Some(i);
            }
            let top = sol.y[1] + two_delta * sol.y[0];
            if top > x[i + 1] + CERTIFY_TOLERANCE * top.abs().max(next[1].abs()).max(1e-300) {
                return Some(i);
            }
        }
        None
    }

    /// The first gridpoint at or after `from` where the greedy profile `x` is on top of its
    /// controllable set (so no feasible profile is faster there), or the last one.
    fn right_pin(&self, from: usize, x: &[Real], k: &[Option<[Real; 2]>]) -> usize {
        let n = self.rows.grid.stages();
        (from..n)
            .find(|&j| k[j].is_some_and(|s| x[j] >= s[1] * (1.0 - 1e-12)))
            .unwrap_or(n)
    }

    /// Whether every row of stage `i` has coefficients of opposite signs (or a zero) on `x_i`
    /// and `x_(i+1)`: with `a u + b x_i` and `u = (x_(i+1) - x_i) / (2 Delta)`, they are
    /// `b - a / (2 Delta)` and `a / (2 Delta)`, of one sign iff `a (2 Delta b - a) > 0`.
    fn lattice(&self, i: usize) -> bool {
        let g = self.rows;
        let m = g.m;
        let two_delta = 2.0 * g.grid.delta(i);
        let here = i * m..(i + 1) * m;
        let (a, b) = (&g.a[here.clone()], &g.b[here]);
        let left = stage_end_is_left(g, i);
        for kk in 0..m {
            if a[kk] * (two_delta * b[kk] - a[kk]) > 0.0 {
                return false;
            }
            if g.interpolated[kk] {
                let r = if left {
                    g.row_from_left(i + 1, kk)
                } else {
                    g.row(i + 1, kk)
                };
                let au = r.a + two_delta * r.b;
                if au * (two_delta * r.b - au) > 0.0 {
                    return false;
                }
            }
        }
        true
    }

    /// RA's discretized problem on gridpoints `j0..=j1` as a chain problem in `y = x / scale`
    /// with the objective divided by the time `t` (s): the path's ends, corners and gridpoints
    /// whose controllable set is a point fixed at their values in `x`, the window's ends
    /// bounded above by them, every stage row and first-order bound. `None` when a row is an
    /// equality (no interior).
    fn chain(
        &mut self,
        x: &[Real],
        k: &[Option<[Real; 2]>],
        t: Real,
        scale: Real,
        j0: usize,
        j1: usize,
    ) -> Option<Chain> {
        let g = self.rows;
        let point = |s: [Real; 2]| s[1] - s[0] <= 1e-12 * s[1].abs().max(1e-300);
        let by_limits = |i: usize| {
            g.x_hi[i] <= g.x_lo[i] || k[i].is_none_or(point) || i == 0 || i == g.grid.stages()
        };
        let fixed: Vec<Option<Real>> = (j0..=j1)
            .map(|i| by_limits(i).then_some(x[i] / scale))
            .collect();
        // The top of the controllable set bounds every feasible x (widened by the LP's
        // tolerance): a row of the problem, implied by the others, that lets the box test
        // below drop the rows that cannot bind.
        let x_top = |i: usize| {
            let top = k[i].map_or(Real::INFINITY, |s| s[1] * (1.0 + K_WIDEN));
            top.min(g.x_hi[i]).max(x[i])
        };
        let nl = j1 - j0;
        let mut rows = Vec::new();
        for (j, side) in [(0, 0), (nl, 1)] {
            if fixed[j].is_none() {
                let mut c = [0.0; 2];
                c[side] = 1.0;
                rows.push(ChainRow {
                    stage: j - side,
                    c,
                    h: x[j0 + j] / scale,
                });
            }
        }
        for (j, f) in fixed.iter().enumerate() {
            if f.is_some() {
                continue;
            }
            let i = j0 + j;
            let (stage, side) = if j < nl { (j, 0) } else { (j - 1, 1) };
            let mut c = [0.0; 2];
            c[side] = 1.0;
            let top = x_top(i);
            if top.is_finite() {
                rows.push(ChainRow {
                    stage,
                    c,
                    h: top / scale,
                });
            }
            if g.x_lo[i] > 0.0 {
                rows.push(ChainRow {
                    stage,
                    c: [-c[0], -c[1]],
                    h: -g.x_lo[i] / scale,
                });
            }
        }
        for j in 0..nl {
            let i = j0 + j;
            let next = k[i + 1].unwrap_or([x[i + 1], x[i + 1]]);
            self.assemble(i, next);
            let two_delta = 2.0 * g.grid.delta(i);
            // Every row but the last (K_(i+1), implied by the others), less the sides that no
            // feasible point reaches: over the box of x_i in [x_lo, top] and u in the range
            // the rows allow there.
            let (xl, xh) = (g.x_lo[i], x_top(i));
            let stage_rows = &self.lp_rows[..self.lp_rows.len() - 1];
            let (mut u_lo, mut u_hi) = (Real::NEG_INFINITY, Real::INFINITY);
            if xh.is_finite() {
                for r in stage_rows {
                    let (a, b) = (r.coef[0], r.coef[1]);
                    if a == 0.0 {
                        continue;
                    }
                    let (up, down) = if a > 0.0 { (r.hi, r.lo) } else { (r.lo, r.hi) };
                    let at = |bound: Real, xv: Real| (bound - b * xv) / a;
                    u_hi = u_hi.min(at(up, xl).max(at(up, xh)));
                    u_lo = u_lo.max(at(down, xl).min(at(down, xh)));
                }
            }
            for r in stage_rows {
                let (a, b) = (r.coef[0], r.coef[1]);
                let (mut v_max, mut v_min) = (Real::NEG_INFINITY, Real::INFINITY);
                for u in [u_lo, u_hi] {
                    for xv in [xl, xh] {
                        let v = if a == 0.0 { b * xv } else { a * u + b * xv };
                        v_max = v_max.max(v);
                        v_min = v_min.min(v);
                    }
                }
                let margin = 1e-9
                    * (r.lo.abs().max(r.hi.abs()).min(1e300)
                        + v_max.abs().max(v_min.abs()).min(1e300));
                let r = &Row2::new(
                    r.coef,
                    if v_min.is_nan() || v_min < r.lo + margin {
                        r.lo
                    } else {
                        Real::NEG_INFINITY
                    },
                    if v_max.is_nan() || v_max > r.hi - margin {
                        r.hi
                    } else {
                        Real::INFINITY
                    },
                );
                let (au, bx) = (r.coef[0], r.coef[1]);
                let mut c = [(bx - au / two_delta) * scale, au / two_delta * scale];
                let mut shift = 0.0;
                for side in 0..2 {
                    if let Some(v) = fixed[j + side] {
                        shift += c[side] * v;
                        c[side] = 0.0;
                    }
                }
                let norm = c[0].abs().max(c[1].abs());
                if norm == 0.0 {
                    continue;
                }
                if r.lo == r.hi {
                    return None;
                }
                let c = [c[0] / norm, c[1] / norm];
                if r.hi.is_finite() {
                    rows.push(ChainRow {
                        stage: j,
                        c,
                        h: (r.hi - shift) / norm,
                    });
                }
                if r.lo.is_finite() {
                    rows.push(ChainRow {
                        stage: j,
                        c: [-c[0], -c[1]],
                        h: (shift - r.lo) / norm,
                    });
                }
            }
        }
        let root = scale.sqrt();
        let weights = (j0..j1)
            .map(|i| 2.0 * g.grid.delta(i) / (root * t))
            .collect();
        let upper = (j0..=j1)
            .map(|i| k[i].map_or(g.x_hi[i], |s| s[1]).max(x[i]) / scale)
            .collect();
        Some(Chain {
            weights,
            fixed,
            upper,
            rows,
        })
    }

    /// The largest violation of a stage row by the profile `x` (with `u` from `x`), relative to
    /// the size of the row's terms and bounds, or of a first-order bound relative to the bound,
    /// on the gridpoints `[j0, j1]` of `ranges` and the stages between them (the others are the
    /// greedy profile's).
    fn violation(&mut self, x: &[Real], ranges: &[[usize; 2]]) -> Real {
        let g = self.rows;
        let mut worst: Real = 0.0;
        for &[j0, j1] in ranges {
            for (i, &xi) in x.iter().enumerate().take(j1 + 1).skip(j0) {
                let v = (xi - g.x_hi[i]).max(g.x_lo[i] - xi).max(-xi);
                worst = worst.max(v / g.x_hi[i].abs().min(1e300).max(g.x_lo[i]).max(1e-300));
            }
        }
        for i in ranges.iter().flat_map(|r| r[0]..r[1]) {
            let u = (x[i + 1] - x[i]) / (2.0 * g.grid.delta(i));
            self.assemble(i, [Real::NEG_INFINITY, Real::INFINITY]);
            for r in &self.lp_rows {
                let (t0, t1) = (r.coef[0] * u, r.coef[1] * x[i]);
                let v = t0 + t1;
                let mut size = t0.abs() + t1.abs();
                for b in [r.lo, r.hi] {
                    if b.is_finite() {
                        size = size.max(b.abs());
                    }
                }
                let excess = (v - r.hi).max(r.lo - v);
                if excess > 0.0 {
                    worst = worst.max(excess / size.max(1e-300));
                }
            }
        }
        worst
    }

    /// What binds on each stage of a refined profile: where `u_i` is the largest admissible at
    /// `x_i` (within `K_(i+1)`), the limit giving it, as in the forward pass; elsewhere the stage
    /// starts below its best because a later stage needs it (controllability). Stages outside
    /// `ranges` keep the `greedy` profile's binding.
    fn bindings(
        &mut self,
        x: &[Real],
        k: &[Option<[Real; 2]>],
        greedy: &[Binding],
        ranges: &[[usize; 2]],
    ) -> Vec<Binding> {
        let mut out = greedy.to_vec();
        for i in ranges.iter().flat_map(|r| r[0]..r[1]) {
            out[i] = {
                let next = k[i + 1].unwrap_or([x[i + 1], x[i + 1]]);
                let two_delta = 2.0 * self.rows.grid.delta(i);
                match self.greedy_u(i, x[i], next) {
                    Ok((u_max, bound)) => {
                        let top = x[i] + two_delta * u_max;
                        let tol = 1e-7 * top.abs().max(x[i].abs()).max(1e-300);
                        if x[i + 1] >= top - tol {
                            binding_of(self, i, bound, next)
                        } else {
                            Binding::Controllability
                        }
                    }
                    Err(_) => Binding::Controllability,
                }
            };
        }
        out
    }
}

/// The coefficients of a row of a stage as `p x_i + q x_(i+1) <= h`: the tight row that ties two neighbouring
/// gridpoints of a one-parameter window.
#[derive(Clone, Copy, Debug)]
struct Link {
    p: Real,
    q: Real,
}

/// Where a row bound counts as meeting a gridpoint's cap (relative): the controllable sets
/// come from LPs that stop within 1e-10 of a row.
const TIE: Real = 1e-10;

/// Newton steps of the one-parameter method before it gives the window to the
/// interior-point method.
const DOF_ITERATIONS: usize = 60;

/// A window solved by the one-parameter method: values `x_j0 ..= x_j1`, the tight row of
/// each stage (none at the two end stages), `d x / d t` per gridpoint.
#[derive(Default)]
struct DofWindow {
    j0: usize,
    vals: Vec<Real>,
    betas: Vec<Real>,
    links: Vec<Option<Link>>,
    /// Left of the parameter, from `f - 1` down (value, tight row of its stage, beta).
    left: Vec<(Real, Link, Real)>,
    /// Right of the parameter, from `f + 1` up (value, tight row of the stage before it, beta).
    right: Vec<(Real, Link, Real)>,
}

impl DofWindow {
    fn j1(&self) -> usize {
        self.j0 + self.vals.len() - 1
    }
}

impl Stage<'_> {
    /// Calls `visit(p, q, lo, hi)` for every row of stage `i` as `lo <= p x_i + q x_(i+1) <=
    /// hi` (the layout of `assemble`, without the `K` row).
    #[inline]
    fn each_row(&self, i: usize, mut visit: impl FnMut(Real, Real, Real, Real)) {
        let g = self.rows;
        let m = g.m;
        let two_delta = 2.0 * g.grid.delta(i);
        let left = stage_end_is_left(g, i);
        for kk in 0..m {
            let j = i * m + kk;
            let (a, b) = (g.a[j], g.b[j]);
            visit(
                b - a / two_delta,
                a / two_delta,
                g.lo[j] - g.c[j],
                g.hi[j] - g.c[j],
            );
            if g.interpolated[kk] {
                let r = if left {
                    g.row_from_left(i + 1, kk)
                } else {
                    g.row(i + 1, kk)
                };
                visit(
                    -r.a / two_delta,
                    r.a / two_delta + r.b,
                    r.lo - r.c,
                    r.hi - r.c,
                );
            }
        }
    }

    /// The rows of stage `i` with one end fixed at `v` (`side` 0: `x_i = v`, bounds on
    /// `x_(i+1)`; 1: `x_(i+1) = v`, bounds on `x_i`): the smallest upper bound and its row (as
    /// a [`Link`] in `<=` form), and the largest lower bound; `None` when a row without the
    /// other end fails at `v`.
    fn end_bounds(&self, i: usize, v: Real, side: usize) -> Option<(Real, Option<Link>, Real)> {
        let (mut up, mut link, mut dn) = (Real::INFINITY, None, Real::NEG_INFINITY);
        let mut ok = true;
        self.each_row(i, |p, q, lo, hi| {
            // `c_free w + c_fixed v` with w the other end.
            let (c_free, c_fixed) = if side == 0 { (q, p) } else { (p, q) };
            let rest = c_fixed * v;
            if c_free == 0.0 {
                let tol = 1e-12 * rest.abs().max(lo.abs().min(hi.abs()));
                ok &= rest >= lo - tol && rest <= hi + tol;
                return;
            }
            let (u, d, l) = if c_free > 0.0 {
                ((hi - rest) / c_free, (lo - rest) / c_free, Link { p, q })
            } else {
                (
                    (lo - rest) / c_free,
                    (hi - rest) / c_free,
                    Link { p: -p, q: -q },
                )
            };
            if u < up {
                up = u;
                link = u.is_finite().then_some(l);
            }
            dn = dn.max(d);
        });
        ok.then_some((up, link, dn))
    }

    /// The left chain of a window whose leftmost free value is `x_c0 = t`: from gridpoint
    /// `c0 - 1` down, the largest values given the next one (each stage's tightest row, as
    /// (value, row, `d value / d t`)) until the bound reaches the current value `x_i` (the
    /// largest feasible one), which is returned as the window's left end `j0`. `None` when a
    /// stage is infeasible or the chain would reach `floor`.
    fn left_chain(
        &self,
        c0: usize,
        t: Real,
        x: &[Real],
        floor: usize,
        out: &mut Vec<(Real, Link, Real)>,
    ) -> Option<usize> {
        let g = self.rows;
        let feasible = |v: Real, lb: Real| v > 0.0 && v >= lb - 1e-12 * v.abs();
        out.clear();
        let (mut y, mut beta, mut i) = (t, 1.0, c0);
        let j0 = loop {
            if i <= floor {
                return None;
            }
            i -= 1;
            let cap = x[i];
            let (up, link, dn) = self.end_bounds(i, y, 1)?;
            let dn = dn.max(g.x_lo[i]);
            let go_on = link.filter(|l| {
                up < cap * (1.0 - TIE) || (up <= cap * (1.0 + TIE) && -l.q / l.p * beta > 0.0)
            });
            match go_on {
                Some(l) => {
                    let v = up.min(cap);
                    if !feasible(v, dn) || i == floor {
                        return None;
                    }
                    beta *= -l.q / l.p;
                    out.push((v, l, beta));
                    y = v;
                }
                None => {
                    if !feasible(cap, dn) {
                        return None;
                    }
                    break i;
                }
            }
        };
        Some(j0)
    }

    /// The right chain of a window whose rightmost free value is `x_c1 = t`: from gridpoint
    /// `c1 + 1` up, the largest values given the one before (as in [`Stage::left_chain`])
    /// until the top of the controllable set caps it; returns that cap, the value of the
    /// window's right end. `None` when a stage is infeasible or the chain reaches the path's
    /// end.
    fn right_chain(
        &self,
        c1: usize,
        t: Real,
        k: &[Option<[Real; 2]>],
        out: &mut Vec<(Real, Link, Real)>,
    ) -> Option<Real> {
        let g = self.rows;
        let n = g.grid.stages();
        let feasible = |v: Real, lb: Real| v > 0.0 && v >= lb - 1e-12 * v.abs();
        out.clear();
        let (mut xv, mut beta, mut i) = (t, 1.0, c1);
        let pin = loop {
            let next = k[i + 1]?;
            let cap = next[1];
            let (up, link, dn) = self.end_bounds(i, xv, 0)?;
            let dn = dn.max(g.x_lo[i + 1]).max(next[0]);
            let go_on = link.filter(|l| {
                up < cap * (1.0 - TIE) || (up <= cap * (1.0 + TIE) && -l.p / l.q * beta > 0.0)
            });
            match go_on {
                Some(l) => {
                    let v = up.min(cap);
                    if !feasible(v, dn) || i + 1 >= n {
                        return None;
                    }
                    beta *= -l.p / l.q;
                    out.push((v, l, beta));
                    xv = v;
                    i += 1;
                }
                None => {
                    if !feasible(cap, dn) {
                        return None;
                    }
                    break cap;
                }
            }
        };
        Some(pin)
    }

    /// The one-parameter window through stage `f` at `x_f = t`: to the left the largest
    /// values with `x_f = t` (each stage's tightest row gives `x_i` from `x_(i+1)`, until the
    /// bound reaches the current value, which is the largest feasible one), to the right the
    /// largest values from `x_f = t` (each stage's tightest row gives `x_(i+1)` from `x_i`,
    /// until the top of the controllable set caps it). Returns the window's time and its first
    /// two derivatives in `t`; `None` when a stage is infeasible on the way or the window
    /// would reach `floor` or the path's end.
    #[allow(clippy::too_many_arguments)]
    fn dof_pass(
        &self,
        f: usize,
        t: Real,
        x: &[Real],
        k: &[Option<[Real; 2]>],
        floor: usize,
        w: &mut DofWindow,
    ) -> Option<[Real; 3]> {
        let g = self.rows;
        let j0 = self.left_chain(f, t, x, floor, &mut w.left)?;
        let pin = self.right_chain(f, t, k, &mut w.right)?;
        // The window j0 ..= j1 in order.
        w.j0 = j0;
        w.vals.clear();
        w.betas.clear();
        w.links.clear();
        w.vals.push(x[j0]);
        w.betas.push(0.0);
        w.links.push(None);
        for &(v, l, b) in w.left.iter().rev() {
            w.vals.push(v);
            w.betas.push(b);
            w.links.push(Some(l));
        }
        w.vals.push(t);
        w.betas.push(1.0);
        for &(v, l, b) in &w.right {
            w.links.push(Some(l));
            w.vals.push(v);
            w.betas.push(b);
        }
        w.links.push(None);
        w.vals.push(pin);
        w.betas.push(0.0);
        let (mut tw, mut d1, mut d2) = (0.0, 0.0, 0.0);
        for (s, pair) in w.vals.windows(2).enumerate() {
            let (fi, gr, h) = term(2.0 * g.grid.delta(j0 + s), pair[0], pair[1]);
            let (ba, bb) = (w.betas[s], w.betas[s + 1]);
            tw += fi;
            if ba != 0.0 || bb != 0.0 {
                d1 += gr[0] * ba + gr[1] * bb;
                d2 += h[0] * ba * ba + 2.0 * h[2] * ba * bb + h[1] * bb * bb;
            }
        }
        Some([tw, d1, d2])
    }

    /// The optimum of the window around a stage `f` where the certificate failed, when it has
    /// one degree of freedom: every gridpoint between two pinned ends tied to the next by one
    /// tight row, the chain through `x_f = t`. Newton's method on the window's time in `t`
    /// (convex: a partial minimum of a convex problem where the two sides are the largest
    /// values), then a proof of optimality: the multipliers of the tight rows, solved from the
    /// stationarity conditions inward from both ends, are nonnegative and the condition left
    /// at `x_f` holds (or, at `t = x_f`, has the sign of the bound `x_f <= x_f`, the largest
    /// feasible value). Writes the optimum into `x` (and the greedy pass from a raised right
    /// end until it meets `x` again) and returns the window's ends and the last changed
    /// gridpoint, and the bound on the window's distance from its optimal time (s); `None`
    /// (nothing written) when any step fails, for the interior-point method.
    fn solve_one_dof(
        &self,
        f: usize,
        x: &mut [Real],
        k: &[Option<[Real; 2]>],
        floor: usize,
        w: &mut DofWindow,
    ) -> Option<([usize; 3], Real)> {
        let g = self.rows;
        let top = x[f];
        let (mut lo, mut hi) = (0.0, top);
        let mut t = top;
        let mut done = None;
        for it in 0..DOF_ITERATIONS {
            let Some([tw, d1, d2]) = self.dof_pass(f, t, x, k, floor, w) else {
                if it == 0 {
                    return None;
                }
                lo = t;
                t = 0.5 * (lo + hi);
                continue;
            };
            if d1 <= 0.0 {
                if t == top {
                    // The greedy values are optimal here; the chain must be them.
                    let j0 = w.j0;
                    if w.vals
                        .iter()
                        .enumerate()
                        .any(|(j, v)| (v - x[j0 + j]).abs() > 1e-9 * x[j0 + j].abs())
                    {
                        return None;
                    }
                    done = Some(tw);
                    break;
                }
                lo = t;
            } else {
                hi = t;
            }
            if d2.is_nan() || d2 <= 0.0 {
                return None;
            }
            let step = -d1 / d2;
            if step.abs() <= 1e-15 * t || d1 * d1 <= 1e-26 * d2 * tw || hi - lo <= 1e-15 * top {
                done = Some(tw);
                break;
            }
            let next = t + step;
            t = if next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
        }
        let tw = done?;
        // The proof: multipliers of the tight rows from both ends inward.
        let j0 = w.j0;
        let j1 = w.j1();
        let nv = w.vals.len();
        let mut grads = vec![[0.0; 2]; nv - 1];
        for (s, pair) in w.vals.windows(2).enumerate() {
            grads[s] = term(2.0 * g.grid.delta(j0 + s), pair[0], pair[1]).1;
        }
        let d = |j: usize| grads[j - 1][1] + grads[j][0]; // d T / d x_(j0 + j), 0 < j < nv - 1
        let jf = f - j0;
        let mut lam_prev = 0.0; // multiplier of the row of the stage before
        let mut lam_max: Real = 0.0;
        let mut lam_min: Real = 0.0;
        for j in 1..jf {
            let l = w.links[j]?;
            let q_prev = if j > 1 { w.links[j - 1]?.q } else { 0.0 };
            let lam = -(d(j) + lam_prev * q_prev) / l.p;
            if !lam.is_finite() {
                return None;
            }
            lam_max = lam_max.max(lam.abs());
            lam_min = lam_min.min(lam);
            lam_prev = lam;
        }
        let lam_left = if jf > 1 { lam_prev } else { 0.0 };
        let q_left = if jf > 1 { w.links[jf - 1]?.q } else { 0.0 };
        let mut lam_next = 0.0;
        for j in (jf + 1..nv - 1).rev() {
            // x_j is solved from the row of stage j - 1.
            let l = w.links[j - 1]?;
            let p_next = if j + 1 < nv - 1 { w.links[j]?.p } else { 0.0 };
            let lam = -(d(j) + lam_next * p_next) / l.q;
            if !lam.is_finite() {
                return None;
            }
            lam_max = lam_max.max(lam.abs());
            lam_min = lam_min.min(lam);
            lam_next = lam;
        }
        let p_right = if jf + 1 < nv - 1 { w.links[jf]?.p } else { 0.0 };
        let lam_right = if jf + 1 < nv - 1 { lam_next } else { 0.0 };
        if lam_min.is_nan() || lam_min < -1e-9 * lam_max || !lam_max.is_finite() {
            return None;
        }
        let r = d(jf) + lam_left * q_left + lam_right * p_right;
        let t = w.vals[jf];
        let gap = if t >= top { r.max(0.0) } else { r.abs() } * top;
        if !(gap.is_finite() && tw.is_finite()) || gap > 1e-11 * tw {
            return None;
        }
        let end = self.write_window(x, k, j0, &w.vals)?;
        Some(([j0, j1, end], gap))
    }

    /// Writes a window's values `vals` (gridpoints `j0 ..`) into `x`, and where its right end
    /// is raised the greedy pass from it until it meets `x` again; returns the last changed
    /// gridpoint, `None` (nothing written) when that pass fails.
    fn write_window(
        &self,
        x: &mut [Real],
        k: &[Option<[Real; 2]>],
        j0: usize,
        vals: &[Real],
    ) -> Option<usize> {
        let g = self.rows;
        let n = g.grid.stages();
        let nv = vals.len();
        let j1 = j0 + nv - 1;
        // A raised right end: the greedy pass from it until it meets x again.
        let mut end = j1;
        let mut tail = Vec::new();
        if vals[nv - 1] > x[j1] * (1.0 + 1e-15) {
            let mut prev = vals[nv - 1];
            loop {
                let next = k[end + 1]?;
                let (u, _) = self.greedy_u(end, prev, next).ok()?;
                let v = (prev + 2.0 * g.grid.delta(end) * u).clamp(next[0].max(0.0), next[1]);
                end += 1;
                if v <= x[end] * (1.0 + 1e-15) {
                    if v < x[end] * (1.0 - 1e-9) {
                        return None;
                    }
                    break;
                }
                if end >= n {
                    return None;
                }
                tail.push(v);
                prev = v;
            }
        }
        x[j0 + 1..=j1].copy_from_slice(&vals[1..]);
        x[j1 + 1..j1 + 1 + tail.len()].copy_from_slice(&tail);
        Some(end)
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
