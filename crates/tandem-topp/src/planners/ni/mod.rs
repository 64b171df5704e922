//! Phase-plane numerical integration (NI): Bobrow's and Shin & McKay's switching-point method
//! (Shin & McKay), with Pham's treatment of singular arcs, in continuous `s`.
//!
//! # The problem in the phase plane
//!
//! At each path point the admissible-acceleration oracle ([`PointRows::u_bounds`]) gives the
//! interval `[alpha(s, x), beta(s, x)]` of path accelerations `u` allowed at `x = sdot^2`; the
//! *admissible set* `A(s)` is the set of `x` where that interval is not empty and the
//! first-order (velocity-type) limits hold. Its top is the maximum velocity curve (MVC). A
//! profile `x(s)` is feasible when `x(s) in A(s)` everywhere and `x' = 2 u` with `u` in
//! `[alpha, beta]`. The time-optimal profile is the pointwise largest feasible one: the pointwise
//! maximum of two feasible profiles is feasible (where they cross, each keeps its own admissible
//! slope), so the optimum is the largest `x` that is both reachable from the start and
//! controllable to the end.
//!
//! # The method
//!
//! 1. **Backward pass (maximum deceleration).** From the end condition `x = sd_end^2`, the
//!    controllable set `C(s)` (the `x` from which the end can still be reached) is integrated
//!    backwards: its upper edges follow the maximum-deceleration field `dx/ds = 2 alpha`, its
//!    lower edges the maximum-acceleration field `2 beta`, and at every integration point it is
//!    intersected with `A(s)`. Where a deceleration arc runs into the MVC the set is cut there,
//!    and it stays on the MVC (going backwards) exactly as long as the MVC can be followed
//!    with admissible deceleration; it leaves the MVC along a deceleration arc at the point
//!    where it no longer can. That point is the switching point of Bobrow's method: a
//!    *tangent* point (the MVC's slope equals the slope of the fields there), a *discontinuous*
//!    point (a jump of the MVC, at path breakpoints where `q''` jumps, and at corners where `q'`
//!    jumps and `x = 0`), a *singular* point (a dynamic singularity: the binding row's `a(s) = 0`,
//!    where the singular arc is followed on the MVC as in Pham's TOPP), or the end of a
//!    *velocity-limit arc* (first-order limits, which the profile follows where they are the
//!    MVC). The cut and the intersection find all of them without a search along the MVC, so
//!    none is missed between scan points.
//! 2. **Forward pass (maximum acceleration).** From `x = sd_start^2`, each step takes the largest
//!    `x` of the next controllable set that the step can reach, i.e. the maximum-acceleration
//!    arc `dx/ds = 2 beta` until it meets a controllable edge, then that edge. The profile is
//!    the classical sequence of acceleration arcs, deceleration arcs, singular and
//!    velocity-limit arcs, switching at the points above; [`NiCurve::arcs`] records which arc
//!    each step is on and [`crate::Profile::switch_points`] the switching points with their
//!    kinds.
//!
//! # Islands of inadmissibility
//!
//! With speed-dependent rows (torque-speed laws, viscous friction) `A(s)` can be a union of
//! intervals (Shin & McKay, section 3: each pair of friction-affected constraints can punch a hole
//! into the admissible interval). NI computes `A(s)` exactly as a union of intervals (the
//! quadratic roots of every pair of rows in `sdot`, see `sets.rs`), and the controllable sets are
//! unions of intervals too: a profile can pass below or above an island, never through one at an
//! integration point. An island thinner (in `s`) than one integration step can be stepped over;
//! everything wider is respected. At most [`NiSettings::max_intervals`] disjoint intervals are
//! kept per controllable set (the lowest are dropped first, which can only make the result
//! slower, never infeasible).
//!
//! # Integration
//!
//! The integration grid contains every output gridpoint and every path breakpoint, with each
//! output stage split into `max(min_substeps, ceil(Delta_i / (max_step * L)))` equal steps (`L`
//! the domain length; a stage containing breakpoints is split at them as well). Each step is a
//! classical RK4 step of the field, with the rows evaluated at both ends and the midpoint (left
//! limits at the end of a step that ends on a breakpoint). Near dynamic singularities the
//! fields become stiff (`2 h |d alpha / dx|` large): such steps, and steps whose stages are not
//! finite, use the implicit collocation step instead (the `x` at the start of the step from
//! which some admissible `u` reaches the next set: RA's stage set on the integration step,
//! first-order and unconditionally stable), in both passes. The output profile samples the
//! integrated curve at the gridpoints and sets `u_i = (x_(i+1) - x_i) / (2 Delta_i)`, so it has
//! the same form as RA's and DP's; the samples are first lowered where that constant `u_i`
//! would break a row at either end of its stage (`gridfit.rs`), so that the profile, like RA's
//! and DP's, satisfies every limit at every gridpoint.
//!
//! # What is not supported
//!
//! * An inadmissible region thinner than one integration step (in `s`) can be stepped over
//!   (reduce [`NiSettings::max_step`]).
//! * Admissible sets of measure zero (isolated admissible points) other than corners are
//!   ignored.
//! * Path corners that are not output gridpoints are respected by the integration (`x = 0`
//!   there), but a profile sampled on a grid that misses them cannot show the stop: put the
//!   path's breakpoints into the grid ([`Grid::with_points`]).
//! * At the end point `s_N` the rows must admit `x = sd_end^2` (NI solves the continuous
//!   problem; RA, like toppra, does not impose the last gridpoint's own rows).

pub(crate) mod field;
mod finegrid;
mod gridfit;
mod passes;
pub(crate) mod sets;
mod switches;

use crate::Real;
use crate::diagnose;
use crate::error::{Result, ToppError};
use crate::evaluator::{Evaluator, GridRows};
use crate::grid::Grid;
use crate::phase::{PhaseModel, RowModel};
use crate::problem::Problem;
use crate::profile::{Infeasibility, Method, Outcome, Profile};
use crate::rows::PointRows;
use finegrid::FineGrid;
use passes::Solver;

/// Integration steps on each side of a numerical failure that are refined.
const REFINE_STEPS: usize = 4;

/// Settings of the NI planner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NiSettings {
    /// Largest integration step as a fraction of the domain length. Default `2.5e-4`: at least
    /// 4000 steps along the path, more when the output grid is finer (then one step per output
    /// stage, see `min_substeps`).
    pub max_step: Real,
    /// Smallest number of integration steps per output stage. Default 1.
    pub min_substeps: usize,
    /// Stiffness limit: an RK4 step whose stages have `2 h |d alpha/dx|` (or `beta`) above this
    /// is replaced by the implicit collocation step. Default 1 (RK4's stability interval on the
    /// negative real axis ends at 2.79).
    pub stiffness_limit: Real,
    /// Largest relative gap (in `x`) between the reachable interval of a forward step and the
    /// next controllable set that is treated as rounding (the nearest controllable point is
    /// then taken). Larger gaps are reported as a numerical failure. Default `1e-5`.
    pub recovery_tolerance: Real,
    /// Most integration steps before NI refuses with an error. Default 20 000 000.
    pub max_steps: usize,
    /// Most disjoint intervals kept per controllable set (islands). Default 64.
    pub max_intervals: usize,
    /// Where the backward pass finds no controllable speed although some speed is admissible,
    /// or the forward pass misses the controllable set, the failure may be the integrator's (a
    /// dynamic singularity inside a step): the steps within 4 steps of it are refined 8-fold
    /// and the problem solved again, at most this many times. Default 4.
    pub max_refinements: usize,
}

impl Default for NiSettings {
    fn default() -> Self {
        Self {
            max_step: 2.5e-4,
            min_substeps: 1,
            stiffness_limit: 1.0,
            recovery_tolerance: 1e-5,
            max_steps: 20_000_000,
            max_intervals: 64,
            max_refinements: 4,
        }
    }
}

impl NiSettings {
    fn validate(&self) -> Result<()> {
        let bad = |what: &str, value: Real, reason: &str| ToppError::BadValue {
            what: format!("NiSettings.{what}"),
            value,
            reason: reason.into(),
        };
        if !(self.max_step.is_finite() && self.max_step > 0.0 && self.max_step <= 1.0) {
            return Err(bad("max_step", self.max_step, "must be in (0, 1]"));
        }
        if self.min_substeps == 0 {
            return Err(bad("min_substeps", 0.0, "must be at least 1"));
        }
        if !(self.stiffness_limit.is_finite() && self.stiffness_limit > 0.0) {
            return Err(bad(
                "stiffness_limit",
                self.stiffness_limit,
                "must be positive and finite",
            ));
        }
        if !(self.recovery_tolerance.is_finite() && self.recovery_tolerance >= 0.0) {
            return Err(bad(
                "recovery_tolerance",
                self.recovery_tolerance,
                "must be finite and non-negative",
            ));
        }
        if self.max_steps == 0 {
            return Err(bad("max_steps", 0.0, "must be at least 1"));
        }
        if self.max_intervals == 0 {
            return Err(bad("max_intervals", 0.0, "must be at least 1"));
        }
        Ok(())
    }
}

/// The arc an integration step of the forward pass lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArcKind {
    /// Maximum acceleration (`u = beta`).
    Accel,
    /// Maximum deceleration along the edge of the controllable set (`u = alpha`).
    Decel,
    /// On the maximum velocity curve of second-order rows (a singular arc, or the edge of an
    /// island).
    Boundary,
    /// On a first-order (velocity-type) limit.
    VelocityLimit,
    /// Into a path corner (`x = 0` there).
    Corner,
    /// The last step onto the end condition.
    End,
}

/// The integrated curve on the integration grid.
#[derive(Clone, Debug, PartialEq)]
pub struct NiCurve {
    /// Integration points `s_0 < ... < s_M` (the output gridpoints are among them).
    pub s: Vec<Real>,
    /// `x = sdot^2` at the integration points (length M + 1).
    pub x: Vec<Real>,
    /// The arc of each step (length M).
    pub arcs: Vec<ArcKind>,
    /// Top of the admissible set `A(s)` (the maximum velocity curve) at each integration point
    /// (length M + 1; at breakpoints, of both sides' rows; NaN where nothing is admissible).
    /// Where a model left the top unsearched because the controllable set stays below it (see
    /// [`crate::phase::PhasePoint::admissible_below`]; single-arm rows always search it), a
    /// lower bound of it, above the controllable set.
    pub mvc: Vec<Real>,
    /// Index in `s` of each output gridpoint (length N + 1).
    pub gridpoints: Vec<usize>,
}

impl NiCurve {
    /// Traversal time of the integrated curve (s): `sum_k 2 (s_(k+1) - s_k) / (sdot_k +
    /// sdot_(k+1))` over the integration steps (exact for constant `u` per step): the
    /// continuous optimum up to the integration error. Near rest with speed-dependent rows,
    /// where `x ~ a s + c s^1.5`, this formula itself has an error of the order of one step
    /// (the output profile's [`Profile::duration`] has the same kind of error on its grid).
    pub fn duration(&self) -> Real {
        (0..self.arcs.len())
            .map(|k| {
                let v = self.x[k].max(0.0).sqrt() + self.x[k + 1].max(0.0).sqrt();
                if v > 0.0 {
                    2.0 * (self.s[k + 1] - self.s[k]) / v
                } else {
                    Real::INFINITY
                }
            })
            .sum()
    }
}

/// Counters of one NI solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NiStats {
    /// Integration steps M.
    pub steps: usize,
    /// Row evaluations (path points).
    pub evaluations: usize,
    /// Backward steps whose upper edge (the one the profile follows) used the implicit
    /// collocation step (stiffness); the forward pass uses the explicit one there.
    pub implicit_steps_backward: usize,
    /// Edges of controllable intervals (upper or lower) that used the implicit step.
    pub implicit_edges_backward: usize,
    /// Forward steps that used the explicit collocation step because RK4 was stiff there.
    pub implicit_steps_forward: usize,
    /// Largest relative gap recovered in the forward pass (see
    /// [`NiSettings::recovery_tolerance`]).
    pub max_recovery: Real,
    /// Largest number of disjoint intervals in a controllable set (> 1: islands).
    pub max_intervals: usize,
    /// Intervals dropped because of [`NiSettings::max_intervals`].
    pub dropped_intervals: usize,
    /// Steps near rest split into substeps (speed-dependent rows).
    pub substepped: usize,
    /// Local refinements of the integration grid after numerical failures (see
    /// [`NiSettings::max_refinements`]).
    pub refinements: usize,
    /// Forward steps leaving the maximum velocity curve whose end was lowered to keep the
    /// step admissible at its midpoint.
    pub midpoint_caps: usize,
    /// Steps searched for a kink of the maximum velocity curve between their ends.
    pub kink_searches: usize,
    /// Gridpoint samples of the curve lowered so that each output stage's constant `u`
    /// satisfies the rows at both of its ends.
    pub gridpoints_lowered: usize,
    /// Output stages that still break a row at an end after that (0 unless the fixed boundary
    /// speeds are in the way; the checker then reports the violation).
    pub unfit_stages: usize,
}

/// NI's full answer: the outcome, the integrated curve (when solved) and counters.
#[derive(Clone, Debug)]
pub struct NiResult {
    /// Profile on the output grid, or where the problem is infeasible.
    pub outcome: Outcome,
    /// The curve on the integration grid (None when infeasible).
    pub curve: Option<NiCurve>,
    /// Counters.
    pub stats: NiStats,
}

/// Solves `problem` by phase-plane integration and samples the profile on `grid`.
///
/// # Errors
/// Bad input (see [`Problem::validate`], [`NiSettings`]), a grid outside the path's domain, a
/// path speed that no constraint bounds, or more than [`NiSettings::max_steps`] steps. An
/// infeasible problem is `Ok(Outcome::Infeasible(..))` with the `s`, the gridpoint when `s` is
/// one, and the binding constraint.
pub fn solve_ni(problem: &Problem, grid: &Grid, settings: &NiSettings) -> Result<Outcome> {
    Ok(solve_ni_detailed(problem, grid, settings)?.outcome)
}

/// The passes' answer on the integration grid.
struct Integrated {
    fg: FineGrid,
    mvc: Vec<Real>,
    fw: passes::Forward,
}

/// Both passes over `model`, with local refinement of the integration grid after numerical
/// failures; `fg` is the first integration grid when the caller built it already.
fn integrate<M: PhaseModel>(
    mut model: M,
    grid: &Grid,
    settings: &NiSettings,
    mut fg: Option<FineGrid>,
) -> Result<(std::result::Result<Integrated, Infeasibility>, NiStats)> {
    let mut zones: Vec<(Real, Real)> = Vec::new();
    let mut refinements = 0;
    loop {
        let fine = match fg.take() {
            Some(f) => f,
            None => FineGrid::new(&mut model, grid, settings, &zones)?,
        };
        let mut solver = Solver::new(model, fine, settings);
        solver.stats.steps = solver.fg.steps();
        solver.stats.refinements = refinements;
        let failure = match solver.backward()? {
            Ok(ctl) => match solver.forward(&ctl)? {
                Ok(fw) => {
                    let stats = solver.stats;
                    return Ok((
                        Ok(Integrated {
                            fg: solver.fg,
                            mvc: ctl.mvc,
                            fw,
                        }),
                        stats,
                    ));
                }
                Err(f) => f,
            },
            Err(f) => f,
        };
        match failure.refine_at {
            Some(s) if refinements < settings.max_refinements => {
                // Refine the steps around the failure and solve again.
                let k = solver.fg.s.partition_point(|&p| p < s);
                let lo = solver.fg.s[k.saturating_sub(REFINE_STEPS)];
                let hi = solver.fg.s[(k + REFINE_STEPS).min(solver.fg.steps())];
                zones.push((lo, hi));
                refinements += 1;
                model = solver.into_model();
            }
            _ => return Ok((Err(failure.infeasibility), solver.stats)),
        }
    }
}

/// The profile sampled at the output gridpoints `x` (length N + 1) of an integration.
fn output_profile(grid: &Grid, it: &Integrated, x: Vec<Real>) -> Profile {
    let n = grid.stages();
    let u: Vec<Real> = (0..n)
        .map(|i| (x[i + 1] - x[i]) / (2.0 * grid.delta(i)))
        .collect();
    Profile {
        method: Method::Ni,
        grid: grid.points().to_vec(),
        x,
        u,
        switch_points: it.fw.switch_points.clone(),
        binding: (0..n).map(|i| it.fw.binding[it.fg.out[i]]).collect(),
        controllable_sets: Vec::new(),
    }
}

fn curve_of(it: Integrated) -> NiCurve {
    NiCurve {
        s: it.fg.s,
        x: it.fw.x,
        arcs: it.fw.arcs,
        mvc: it.mvc,
        gridpoints: it.fg.out,
    }
}

/// [`solve_ni`] with the integrated curve and counters.
///
/// # Errors
/// As [`solve_ni`].
pub fn solve_ni_detailed(
    problem: &Problem,
    grid: &Grid,
    settings: &NiSettings,
) -> Result<NiResult> {
    settings.validate()?;
    problem.validate()?;
    let mut model = RowModel::new(problem)?;
    // The integration grid checks that `grid` lies in the path's domain before rows are built.
    let first = FineGrid::new(&mut model, grid, settings, &[])?;
    let rows = GridRows::build(problem, grid)?;
    if let Some(cause) = diagnose::check_ends_on_grid(problem, &rows) {
        let inf = diagnose::infeasible_ends(problem, &rows, Method::Ni, cause);
        return Ok(NiResult {
            outcome: Outcome::Infeasible(inf),
            curve: None,
            stats: NiStats::default(),
        });
    }
    let (it, mut stats) = match integrate(model, grid, settings, Some(first))? {
        (Ok(it), stats) => (it, stats),
        (Err(inf), stats) => {
            return Ok(NiResult {
                outcome: Outcome::Infeasible(diagnose::explain(problem, &rows, Method::Ni, inf)),
                curve: None,
                stats,
            });
        }
    };
    let mut x: Vec<Real> = it.fg.out.iter().map(|&k| it.fw.x[k]).collect();
    let fit = gridfit::fit_to_grid(&rows, &mut x);
    stats.gridpoints_lowered = fit.lowered;
    stats.unfit_stages = fit.unresolved;
    let profile = output_profile(grid, &it, x);
    Ok(NiResult {
        outcome: Outcome::Solved(profile),
        curve: Some(curve_of(it)),
        stats,
    })
}

/// NI over any [`PhaseModel`] (cooperating arms, for example): the integrated curve sampled at
/// the gridpoints of `grid` (inside the model's domain), with its switching points and the
/// binding limit of each stage. Unlike [`solve_ni_detailed`] the samples are not fitted to
/// the grid (that needs canonical rows); the model's owner checks its own gridpoints.
///
/// # Errors
/// Bad settings, a grid outside the model's domain, an unbounded path speed, or what the model
/// reports.
pub fn solve_ni_model<M: PhaseModel>(
    model: M,
    grid: &Grid,
    settings: &NiSettings,
) -> Result<NiResult> {
    settings.validate()?;
    let (it, stats) = integrate(model, grid, settings, None)?;
    Ok(match it {
        Ok(it) => {
            let x: Vec<Real> = it.fg.out.iter().map(|&k| it.fw.x[k]).collect();
            NiResult {
                outcome: Outcome::Solved(output_profile(grid, &it, x)),
                curve: Some(curve_of(it)),
                stats,
            }
        }
        Err(inf) => NiResult {
            outcome: Outcome::Infeasible(inf),
            curve: None,
            stats,
        },
    })
}

/// The admissible set `A(s)` of `x = sdot^2` at path parameter `s` (rows from the right at
/// breakpoints; corners are not applied): sorted disjoint closed intervals `[lo, hi]`, more
/// than one where islands of inadmissibility cut it; `hi` may be infinite.
///
/// # Errors
/// Bad input (see [`Problem::validate`]).
pub fn admissible_set(problem: &Problem, s: Real) -> Result<Vec<[Real; 2]>> {
    let mut ev = Evaluator::new(problem)?;
    let mut p = PointRows::default();
    ev.eval_point(s, &mut p)?;
    let mut out = Vec::new();
    sets::admissible(&p, &mut sets::SetWork::default(), &mut out)?;
    Ok(out.iter().map(|iv| [iv.lo, iv.hi]).collect())
}

/// Whether some path speed is admissible at the point with rows `p` (its admissible set, as
/// [`admissible_set`] computes it, is not empty).
pub(crate) fn admits_some_speed(p: &PointRows) -> Result<bool> {
    let mut out = Vec::new();
    sets::admissible(p, &mut sets::SetWork::default(), &mut out)?;
    Ok(!out.is_empty())
}

/// The maximum velocity curve: the top of [`admissible_set`] at each of `s` (NaN where nothing
/// is admissible; infinite where nothing bounds `x`). Length of `s`.
///
/// # Errors
/// Bad input (see [`Problem::validate`]).
pub fn max_velocity_curve(problem: &Problem, s: &[Real]) -> Result<Vec<Real>> {
    let mut ev = Evaluator::new(problem)?;
    let mut p = PointRows::default();
    let mut w = sets::SetWork::default();
    let mut out = Vec::new();
    s.iter()
        .map(|&si| {
            ev.eval_point(si, &mut p)?;
            sets::admissible(&p, &mut w, &mut out)?;
            Ok(out.last().map_or(Real::NAN, |iv| iv.hi))
        })
        .collect()
}
