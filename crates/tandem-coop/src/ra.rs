//! Reachability analysis (TOPP-RA) for cooperating arms, two ways:
//!
//! * [`solve_ra_lp`]: free internal forces. Each stage is one small LP over `(u, x, z)` (`z` the
//!   internal-force variables left after eliminating the torques and the object equation):
//!   `max x` and `min x` for the controllable set `K_i` (backward pass) and `max u` at the chosen
//!   `x_i` (forward pass), solved by `tandem-lp`'s dense simplex, each LP warm-started from the
//!   previous stage's.
//! * [`solve_ra_bounds`]: any engine (load shares in particular, whose stage set is not a
//!   polyhedron in `(u, x, F)`: `F_i = alpha_i P(u, x)` is bilinear). The backward pass finds
//!   `max x` of the stage exactly by a safeguarded regula falsi on the stage's feasibility margin
//!   `min((K_hi - x) / (2 Delta) - u_min(x), u_max(x) - (K_lo - x) / (2 Delta))`, the forward pass
//!   takes `min(u_max(x_i), (K_hi - x_i) / (2 Delta))`. Exact under the planners' common
//!   assumption that each stage's feasible `x` form one interval.
//!
//! Both use collocation: the rows of gridpoint `i` hold with the stage's `(u_i, x_i)`, and both
//! are stage implementations of tandem-topp's reachability passes (`tandem_topp::planners::reach`),
//! which run the backward and forward passes and find the switching points for every system.

use crate::Real;
use crate::error::{CoopError, Result};
use crate::grid::CoopGrid;
use crate::oracle::{Bounder, OneBound, PointBounds};
use crate::rows::{LimitId, PointRows};
use crate::system::CoopSystem;
use tandem_lp::{Active, DenseLp, DenseProblem, DenseSettings, DenseStatus};
use tandem_topp::planners::{FitStats, ReachStages, StageAnswer, StageBound, fit_to_stages, reach};
use tandem_topp::{Grid, Outcome, RowId};

/// Settings of the reachability planners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RaSettings {
    /// Tolerances of the stage LPs.
    pub lp: DenseSettings,
    /// Relative precision of `max x` in [`solve_ra_bounds`]. Default 1e-12.
    pub root_tolerance: Real,
    /// Largest relative gap between crossed bounds in the forward pass treated as rounding.
    /// Default 1e-7.
    pub recovery_tolerance: Real,
}

impl Default for RaSettings {
    fn default() -> Self {
        Self {
            lp: DenseSettings::default(),
            root_tolerance: 1e-12,
            recovery_tolerance: 1e-7,
        }
    }
}

/// RA's answer: the outcome and the controllable sets (`[NaN, NaN]` where the backward pass
/// did not get).
#[derive(Clone, Debug)]
pub struct RaOutput {
    /// Profile or infeasibility.
    pub outcome: Outcome,
    /// `K_i = [lo, hi]` of `x` per gridpoint (length N + 1).
    pub controllable_sets: Vec<[Real; 2]>,
}

fn row_id(rows: &PointRows, k: Option<usize>) -> Option<LimitId> {
    k.and_then(|k| rows.rows.get(k)).map(|r| r.id)
}

fn topp_id(rows: &PointRows, k: Option<usize>) -> Option<RowId> {
    row_id(rows, k).map(LimitId::to_row_id)
}

/// The passes over `stages`, with coop's form of the answer.
fn run<S: ReachStages>(stages: &mut S, sys: &CoopSystem) -> Result<RaOutput> {
    let r = reach(stages, sys.sd_start, sys.sd_end)
        .map_err(|e| CoopError::Unsupported(e.to_string()))?;
    Ok(RaOutput {
        outcome: match r.outcome {
            Ok(p) => Outcome::Solved(p),
            Err(inf) => Outcome::Infeasible(inf),
        },
        controllable_sets: r
            .controllable_sets
            .iter()
            .map(|s| s.unwrap_or([Real::NAN, Real::NAN]))
            .collect(),
    })
}

fn coop_err(e: CoopError) -> tandem_topp::ToppError {
    tandem_topp::ToppError::Unsupported(e.to_string())
}

/// Stage-LP workspaces for [`solve_ra_lp`] and NI's implicit steps.
#[derive(Clone, Debug)]
pub(crate) struct StageLp {
    lp_max: DenseLp,
    lp_min: DenseLp,
    lp_u: DenseLp,
    a: Vec<Real>,
    row_lo: Vec<Real>,
    row_hi: Vec<Real>,
    var_lo: Vec<Real>,
    var_hi: Vec<Real>,
    c_max: Vec<Real>,
    c_min: Vec<Real>,
    c_u: Vec<Real>,
}

impl StageLp {
    pub(crate) fn new(m: usize, nz: usize) -> Self {
        let n = nz + 2;
        let mut c_max = vec![0.0; n];
        c_max[1] = -1.0;
        let mut c_min = vec![0.0; n];
        c_min[1] = 1.0;
        let mut c_u = vec![0.0; n];
        c_u[0] = -1.0;
        Self {
            lp_max: DenseLp::new(n, m + 1),
            lp_min: DenseLp::new(n, m + 1),
            lp_u: DenseLp::new(n, m + 1),
            a: Vec::with_capacity((m + 1) * n),
            row_lo: Vec::with_capacity(m + 1),
            row_hi: Vec::with_capacity(m + 1),
            var_lo: vec![Real::NEG_INFINITY; n],
            var_hi: vec![Real::INFINITY; n],
            c_max,
            c_min,
            c_u,
        }
    }

    /// Rows of stage `i`: `lo - c <= a u + b x + e z <= hi - c`, then the strip row
    /// `K_lo <= 2 Delta u + x <= K_hi`.
    fn assemble(&mut self, rows: &PointRows, delta: Real, next: [Real; 2]) {
        let nz = rows.nz;
        self.a.clear();
        self.row_lo.clear();
        self.row_hi.clear();
        for (k, r) in rows.rows.iter().enumerate() {
            self.a.push(r.a);
            self.a.push(r.b);
            self.a.extend_from_slice(rows.e_row(k));
            self.row_lo.push(r.lo - r.c);
            self.row_hi.push(r.hi - r.c);
        }
        self.a.push(2.0 * delta);
        self.a.push(1.0);
        self.a.extend(std::iter::repeat_n(0.0, nz));
        self.row_lo.push(next[0]);
        self.row_hi.push(next[1]);
        self.var_lo[1] = 0.0;
        self.var_hi[1] = rows.x_hi;
    }
}

/// A limit's readable name from its `tandem_topp::RowId` form.
pub(crate) fn limit_name(sys: &CoopSystem, id: RowId) -> String {
    LimitId::from_row_id(id)
        .map(|l| l.name(sys))
        .unwrap_or_else(|| format!("row {}/{}", id.constraint, id.row))
}

/// The first-order bounds of gridpoint `i` as reachability reads them.
fn x_range_of(g: &CoopGrid, i: usize) -> (Real, Real, Option<RowId>) {
    let r = &g.rows[i];
    (0.0, r.x_hi, r.x_hi_id.map(LimitId::to_row_id))
}

/// The stage set by two LPs over `(u, x, z)`: the `x` of the point `rows` from which some
/// admissible `u` gives `x + 2 h u` in `target` (`h` may be negative: then what can be reached
/// from `target` over a step that ends at the point), or the limit that empties it.
pub(crate) fn lp_stage_set(
    st: &mut StageLp,
    rows: &PointRows,
    h: Real,
    target: [Real; 2],
    settings: &DenseSettings,
) -> Result<StageAnswer<[Real; 2]>> {
    st.assemble(rows, h, target);
    let mut set = [0.0, 0.0];
    for dir in 0..2 {
        let (lp, c) = if dir == 0 {
            (&mut st.lp_max, &st.c_max)
        } else {
            (&mut st.lp_min, &st.c_min)
        };
        let p = DenseProblem {
            c,
            a: &st.a,
            row_lo: &st.row_lo,
            row_hi: &st.row_hi,
            var_lo: &st.var_lo,
            var_hi: &st.var_hi,
        };
        let sol = lp.solve_warm(&p, settings)?;
        match sol.status {
            DenseStatus::Optimal => set[1 - dir] = sol.y[1].max(0.0),
            DenseStatus::Infeasible => {
                let culprit = match sol.culprit {
                    Some(Active::Row { index, .. }) => rows.rows.get(index).map(|r| r.id),
                    Some(Active::Bound { var: 1, .. }) => rows.x_hi_id,
                    _ => None,
                };
                return Ok(Err(culprit.map(LimitId::to_row_id)));
            }
            DenseStatus::Unbounded => {
                return Err(CoopError::Unsupported(format!(
                    "no limit bounds the path speed at s = {}: give torque or speed limits",
                    rows.s
                )));
            }
            s => {
                return Err(CoopError::Unsupported(format!(
                    "stage LP at s = {} failed: {s:?}",
                    rows.s
                )));
            }
        }
    }
    if set[0] > set[1] {
        set = [set[1], set[1]];
    }
    Ok(Ok(set))
}

/// The stages of a free-form grid: one LP over `(u, x, z)` each.
struct LpStages<'a> {
    sys: &'a CoopSystem,
    g: &'a CoopGrid,
    settings: &'a RaSettings,
    st: StageLp,
}

impl ReachStages for LpStages<'_> {
    fn grid(&self) -> &Grid {
        &self.g.grid
    }

    fn x_range(&self, i: usize) -> (Real, Real, Option<RowId>) {
        x_range_of(self.g, i)
    }

    fn controllable(
        &mut self,
        i: usize,
        next: [Real; 2],
    ) -> tandem_topp::Result<StageAnswer<[Real; 2]>> {
        lp_stage_set(
            &mut self.st,
            &self.g.rows[i],
            self.g.grid.delta(i),
            next,
            &self.settings.lp,
        )
        .map_err(coop_err)
    }

    fn greedy(
        &mut self,
        i: usize,
        x: Real,
        next: [Real; 2],
    ) -> tandem_topp::Result<StageAnswer<(Real, StageBound)>> {
        let rows = &self.g.rows[i];
        let delta = self.g.grid.delta(i);
        let st = &mut self.st;
        st.assemble(rows, delta, next);
        st.var_lo[1] = x;
        st.var_hi[1] = x;
        let p = DenseProblem {
            c: &st.c_u,
            a: &st.a,
            row_lo: &st.row_lo,
            row_hi: &st.row_hi,
            var_lo: &st.var_lo,
            var_hi: &st.var_hi,
        };
        let sol = st
            .lp_u
            .solve_warm(&p, &self.settings.lp)
            .map_err(|e| coop_err(e.into()))?;
        if sol.status == DenseStatus::Optimal {
            let strip = st.row_lo.len() - 1;
            let at_strip = matches!(sol.row_state[strip], tandem_lp::ConstraintState::AtUpper)
                || sol.row_dual[strip].abs()
                    >= sol
                        .row_dual
                        .iter()
                        .take(strip)
                        .fold(0.0, |m: Real, d| m.max(d.abs()));
            let bound = if at_strip {
                StageBound::Next
            } else {
                // The limit with the largest dual is the one that binds.
                let mut best = (0.0, None);
                for (kk, d) in sol.row_dual.iter().take(strip).enumerate() {
                    if d.abs() > best.0 {
                        best = (d.abs(), Some(kk));
                    }
                }
                topp_id(rows, best.1).map_or(StageBound::Free, StageBound::Row)
            };
            return Ok(Ok((sol.y[0], bound)));
        }
        // Rounding at the boundary of K: the largest u within the rows alone.
        let mut b = Bounder::new(crate::oracle::Engine::Lp, self.sys.n_arms());
        Ok(match b.bounds(rows, x).map_err(coop_err)? {
            PointBounds::Admissible { hi, .. } => {
                Ok((hi.min((next[1] - x) / (2.0 * delta)), StageBound::Next))
            }
            PointBounds::Inadmissible { row, .. } => Err(topp_id(rows, row)),
        })
    }

    fn back_off(
        &mut self,
        _i: usize,
        _x: Real,
        _next: [Real; 2],
    ) -> tandem_topp::Result<Option<Real>> {
        Ok(None)
    }

    fn limit_name(&self, id: RowId) -> String {
        limit_name(self.sys, id)
    }
}

/// Solves the problem of a free-form grid by reachability with the forces as stage variables.
pub fn solve_ra_lp(sys: &CoopSystem, g: &CoopGrid, settings: &RaSettings) -> Result<RaOutput> {
    if g.shares {
        return Err(CoopError::Unsupported(
            "solve_ra_lp needs free-form rows (free internal forces); use solve_ra_bounds for load shares".into(),
        ));
    }
    let m = g.rows.iter().map(|r| r.rows.len()).max().unwrap_or(0);
    let nz = g.rows[0].nz;
    let mut stages = LpStages {
        sys,
        g,
        settings,
        st: StageLp::new(m, nz),
    };
    run(&mut stages, sys)
}

/// The stage's feasibility margin at `x` (units of `u`): with the `u` that `x + 2 h u` in
/// `next` needs, `[need_lo, need_hi]` (`h = Delta > 0`: `[(K_lo - x) / (2 Delta), (K_hi - x) /
/// (2 Delta)]`; the ends swap for `h < 0`), `min(need_hi - u_min(x), u_max(x) - need_lo)`;
/// `None` if `x` is inadmissible; with the row limiting `u_min`.
fn stage_margin(
    b: &mut Bounder,
    rows: &PointRows,
    x: Real,
    delta: Real,
    next: [Real; 2],
) -> Result<(Option<Real>, Option<usize>)> {
    let (lo, lo_row) = match b.one(rows, x, false)? {
        OneBound::Bounded { u, row } => (u, row),
        OneBound::Inadmissible { row, .. } => return Ok((None, row)),
    };
    let (e0, e1) = ((next[0] - x) / (2.0 * delta), (next[1] - x) / (2.0 * delta));
    let (need, need_hi) = if delta > 0.0 { (e0, e1) } else { (e1, e0) };
    let m1 = need_hi - lo;
    if need <= lo {
        return Ok((Some(m1), lo_row));
    }
    match b.one(rows, x, true)? {
        OneBound::Bounded { u, .. } => Ok((Some(m1.min(u - need)), lo_row)),
        OneBound::Inadmissible { row, .. } => Ok((None, row)),
    }
}

/// The stages of any grid through an admissible-acceleration engine (root search per stage).
struct BoundStages<'a, 'b> {
    sys: &'a CoopSystem,
    g: &'a CoopGrid,
    settings: &'a RaSettings,
    bounder: &'b mut Bounder,
}

/// The stage set by root finding on the stage margin (any engine): the `x` of the point `rows`
/// from which some admissible `u` gives `x + 2 delta u` in `next` (`delta < 0`: what can be
/// reached from `next` over a step that ends at the point), or the limit that empties it.
/// Exact when the stage's feasible `x` form one interval.
pub(crate) fn share_stage_set(
    bounder: &mut Bounder,
    rows: &PointRows,
    delta: Real,
    next: [Real; 2],
    tol: Real,
) -> Result<StageAnswer<[Real; 2]>> {
    {
        let cap = rows.x_hi;
        let margin = |x: Real, b: &mut Bounder| stage_margin(b, rows, x, delta, next);
        // Smallest x: 0 in the usual case (a cheap sufficient test first).
        let (e0, e1) = (next[0] / (2.0 * delta), next[1] / (2.0 * delta));
        let quick = bounder.quick_feasible(rows, 0.0, e0.min(e1), e0.max(e1));
        let (m0, r0) = if quick {
            (Some(0.0), None)
        } else {
            margin(0.0, bounder)?
        };
        let mut lo = 0.0;
        let mut feasible: Option<(Real, Real)> = m0.filter(|m| *m >= 0.0).map(|m| (0.0, m));
        if feasible.is_none() {
            // Look for any feasible x, then the smallest.
            let mut probes = vec![next[0], next[1], 0.5 * (next[0] + next[1])];
            if cap.is_finite() {
                probes.push(cap);
            }
            for p in probes {
                if let (Some(m), _) = margin(p, bounder)?
                    && m >= 0.0
                {
                    feasible = Some((p, m));
                    break;
                }
            }
            let Some((xf, _)) = feasible else {
                return Ok(Err(topp_id(rows, r0)));
            };
            // Bisection for the smallest feasible x in [0, xf].
            let (mut a, mut b) = (0.0, xf);
            for _ in 0..200 {
                if b - a <= tol * b.abs().max(1e-12) {
                    break;
                }
                let mid = 0.5 * (a + b);
                match margin(mid, bounder)?.0 {
                    Some(m) if m >= 0.0 => b = mid,
                    _ => a = mid,
                }
            }
            lo = b;
            feasible = Some((b, margin(b, bounder)?.0.unwrap_or(0.0)));
        }
        let (xa, fa) = feasible.unwrap_or((lo, 0.0));
        // Largest x.
        let hi = if cap.is_finite() && margin(cap, bounder)?.0.is_some_and(|m| m >= 0.0) {
            cap
        } else {
            // Secant steps from the end of the stage (where the margin is -u_min(K_hi) if
            // admissible) and the explicit backward step from it.
            let top = next[1].min(cap);
            let (m_top, _) = margin(top, bounder)?;
            let guess = match m_top {
                Some(m) => (top + 2.0 * delta * m).max(xa),
                None => 0.5 * (xa + top),
            }
            .min(cap);
            let (m_guess, _) = margin(guess, bounder)?;
            let mut f = |x: Real| -> Result<Option<Real>> { Ok(margin(x, bounder)?.0) };
            let found = crate::roots::secant_boundary(&mut f, top, m_top, guess, m_guess, tol, 12)?;
            match found {
                Some((a, _)) if a >= xa => a,
                _ => {
                    // Fallback: grow a bracket from the feasible point, then Brent.
                    let (mut xa, mut fa) = (xa, fa);
                    let mut step = 1e-3 * xa.abs().max(1e-6);
                    let (xb, fb) = loop {
                        let xb = (xa + step).min(cap);
                        match margin(xb, bounder)?.0 {
                            Some(v) if v >= 0.0 => {
                                if xb >= cap {
                                    break (xb, Some(v));
                                }
                                xa = xb;
                                fa = v;
                                step *= 4.0;
                                if step > 1e15 {
                                    return Err(CoopError::Unsupported(format!(
                                        "no limit bounds the path speed at s = {}",
                                        rows.s
                                    )));
                                }
                            }
                            other => break (xb, other),
                        }
                    };
                    if fb.is_some_and(|v| v >= 0.0) {
                        xb
                    } else {
                        let mut f2 = |x: Real| -> Result<Real> {
                            Ok(margin(x, bounder)?.0.unwrap_or(-Real::MAX))
                        };
                        crate::roots::boundary(
                            &mut f2,
                            xa,
                            fa,
                            xb,
                            fb.unwrap_or(-Real::MAX),
                            tol,
                            0.0,
                            200,
                        )?
                        .0
                    }
                }
            }
        };
        Ok(Ok([lo, hi.max(lo)]))
    }
}

impl ReachStages for BoundStages<'_, '_> {
    fn grid(&self) -> &Grid {
        &self.g.grid
    }

    fn x_range(&self, i: usize) -> (Real, Real, Option<RowId>) {
        x_range_of(self.g, i)
    }

    fn controllable(
        &mut self,
        i: usize,
        next: [Real; 2],
    ) -> tandem_topp::Result<StageAnswer<[Real; 2]>> {
        share_stage_set(
            self.bounder,
            &self.g.rows[i],
            self.g.grid.delta(i),
            next,
            self.settings.root_tolerance,
        )
        .map_err(coop_err)
    }

    fn greedy(
        &mut self,
        i: usize,
        x: Real,
        next: [Real; 2],
    ) -> tandem_topp::Result<StageAnswer<(Real, StageBound)>> {
        let rows = &self.g.rows[i];
        let strip = (next[1] - x) / (2.0 * self.g.grid.delta(i));
        Ok(match self.bounder.one(rows, x, true).map_err(coop_err)? {
            OneBound::Bounded { u: hi, row } if hi <= strip => Ok((
                hi,
                topp_id(rows, row).map_or(StageBound::Free, StageBound::Row),
            )),
            OneBound::Bounded { .. } => Ok((strip, StageBound::Next)),
            OneBound::Inadmissible { row, .. } => Err(topp_id(rows, row)),
        })
    }

    /// Rounding at the top of `K_i`: one step back by the recovery tolerance.
    fn back_off(
        &mut self,
        i: usize,
        x: Real,
        _next: [Real; 2],
    ) -> tandem_topp::Result<Option<Real>> {
        let xr = x * (1.0 - self.settings.recovery_tolerance);
        let ok = matches!(
            self.bounder
                .one(&self.g.rows[i], xr, true)
                .map_err(coop_err)?,
            OneBound::Bounded { .. }
        );
        Ok(ok.then_some(xr))
    }

    fn limit_name(&self, id: RowId) -> String {
        limit_name(self.sys, id)
    }
}

/// Solves the problem on a grid by reachability with any admissible-acceleration engine.
pub fn solve_ra_bounds(
    sys: &CoopSystem,
    g: &CoopGrid,
    bounder: &mut Bounder,
    settings: &RaSettings,
) -> Result<RaOutput> {
    let mut stages = BoundStages {
        sys,
        g,
        settings,
        bounder,
    };
    run(&mut stages, sys)
}

/// Lowers gridpoint values `x` on `g` (samples of NI's curve) until every stage holds its
/// limits with its constant `u` (tandem-topp's `fit_to_stages`), with the stage sets of the
/// grid's form: the LP over `(u, x, z)` for free internal forces, the root search with
/// `engine` for load shares.
pub(crate) fn fit_to_grid(
    sys: &CoopSystem,
    g: &CoopGrid,
    engine: crate::oracle::Engine,
    x: &mut [Real],
) -> Result<FitStats> {
    let settings = RaSettings::default();
    let fit = if g.shares {
        let mut bounder = Bounder::new(engine, sys.n_arms());
        fit_to_stages(
            &mut BoundStages {
                sys,
                g,
                settings: &settings,
                bounder: &mut bounder,
            },
            x,
        )
    } else {
        let m = g.rows.iter().map(|r| r.rows.len()).max().unwrap_or(0);
        fit_to_stages(
            &mut LpStages {
                sys,
                g,
                settings: &settings,
                st: StageLp::new(m, g.rows[0].nz),
            },
            x,
        )
    };
    fit.map_err(|e| CoopError::Unsupported(e.to_string()))
}
