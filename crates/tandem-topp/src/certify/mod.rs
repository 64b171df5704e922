//! Certified planning: plans that hold every limit on the whole trajectory, not only at the
//! gridpoints.
//!
//! A planner imposes the limits at the gridpoints (with each constraint's discretization); the
//! trajectory between them can exceed a limit, most at the end of a stage whose limit was
//! imposed only at its start (collocation: the stage's constant `u_i` meets the next point's
//! dynamics) and where `q'(s)` curves inside a stage. [`certify`] closes that gap by
//! measurement: it plans, checks the trajectory densely with the independent checker
//! ([`check_trajectory_by_stage`]), and wherever a limit row is exceeded in a stage by more than
//! the tolerance, it tightens that row there by the measured excess (times
//! [`CertifySettings::margin`]) and plans again, until the dense check passes.
//!
//! # Why tightening, and where
//!
//! Refining the grid shrinks the excess only in proportion to the stage length at a collocated
//! limit (the jump of `u` at a gridpoint does not vanish), so reaching 1e-6 from several percent
//! would take ten or more local halvings; tightening the limit by the measured excess removes
//! it in one or two rounds and costs time only in the stages where it acts.
//! A row is tightened on the points that bind the stage's interior: for the grid planners (RA,
//! DP) at the stage's first gridpoint for collocated second-order rows (they alone bound the
//! stage's `u_i`), at both gridpoints for first-order rows and interpolated ones; for NI, which
//! integrates in continuous `s`, on the whole stage `[s_i, s_(i+1)]`.
//!
//! A stage whose excess did not at least halve after its tightening is not bound there by that
//! limit (the profile follows another one): the grid planners split it at its midpoint (a split
//! that makes the plan worse is undone and not tried again), NI tightens it with its neighbours
//! at full strength, and each further time its step doubles.
//!
//! In units of the limit (the checker's normalization): a bound `hi` becomes
//! `hi - delta * |hi|` (and `lo` likewise), a torque-speed law's stall torque shrinks by the
//! same fraction, and a velocity-type bound on `x = sdot^2` is scaled by `(1 - delta)^2`, so
//! that the joint speed falls by the fraction `delta`.
//!
//! # Predicted before it is measured
//!
//! Most of what the dense check finds is predictable from the planner's first plan alone
//! (`predict.rs`): the excess of each row's curvature inside a stage, from the rows at the stage
//! midpoints, and the stage-end values of collocated rows. Before any dense check, the repair
//! tightens those rows by the predicted excess (and imposes such collocated rows at both
//! gridpoints) and replans once; the dense check then usually passes, so that certification
//! costs one more solve and one check instead of a round of both per repair.
//! [`CertifySettings::predict`] switches the prediction off (repair by measurement alone).
//!
//! Joint ranges and boundary speeds are not repaired (the planners do not impose them: the path
//! and the problem's ends fix them); a check that fails only there ends the repair and is
//! reported.

use crate::Real;
use crate::checker::{
    CheckReport, CheckSettings, LimitKind, Limits, StageExcess, bound_scale,
    check_trajectory_by_stage,
};
use crate::constraint::{Constraint, PathPoint, Scratch};
use crate::constraints::OnJoints;
use crate::error::{Result, ToppError};
use crate::grid::Grid;
use crate::problem::Problem;
use crate::profile::{Method, Outcome, Profile};
use crate::rows::{Discretization, Order, Row, SpeedDependence};
use crate::trajectory::{Trajectory, TrajectoryOptions};
use std::collections::{HashMap, HashSet};
use std::sync::Arc;

mod predict;

/// Settings of certified planning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CertifySettings {
    /// Repair until the dense check passes (default true); false plans exactly as without
    /// certification.
    pub enabled: bool,
    /// Most replanning rounds (>= 1). Default 12.
    pub max_rounds: usize,
    /// A row exceeded by `v` (normalized) is tightened by `margin * v + tolerance` more (>= 1).
    /// Default 1.5.
    pub margin: Real,
    /// Largest total tightening of a row at a point, as a fraction of its limit (in (0, 1)).
    /// Default 0.5.
    pub max_tightening: Real,
    /// Seed the repair with the violations predicted from the first plan's rows at the stage
    /// midpoints (see the module docs). Default true.
    pub predict: bool,
    /// Check the planner's own plan densely too, for [`Certification::uncertified_violation`]
    /// (one more dense check when the prediction replans). Default false.
    pub check_uncertified: bool,
}

impl Default for CertifySettings {
    fn default() -> Self {
        Self {
            enabled: true,
            max_rounds: 12,
            margin: 1.5,
            max_tightening: 0.5,
            predict: true,
            check_uncertified: false,
        }
    }
}

impl CertifySettings {
    /// Certification on, with the planner's own plan checked too
    /// ([`CertifySettings::check_uncertified`]): what `tandem solve` reports.
    pub fn reporting_uncertified() -> Self {
        Self {
            check_uncertified: true,
            ..Self::default()
        }
    }

    /// Certification off: the plan is the planner's.
    pub fn off() -> Self {
        Self {
            enabled: false,
            ..Self::default()
        }
    }

    /// Checks every field; the error names it.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: &str, value: Real, reason: &str| {
            Err(ToppError::BadValue {
                what: format!("certify.{what}"),
                value,
                reason: reason.into(),
            })
        };
        if self.max_rounds == 0 {
            return bad("max_rounds", 0.0, "must be at least 1");
        }
        if !(self.margin.is_finite() && self.margin >= 1.0) {
            return bad("margin", self.margin, "must be finite and at least 1");
        }
        if !(self.max_tightening > 0.0 && self.max_tightening < 1.0) {
            return bad("max_tightening", self.max_tightening, "must be in (0, 1)");
        }
        Ok(())
    }
}

/// What certification did and what it cost.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Certification {
    /// Whether the final plan passes the dense check (every limit at and between the gridpoints
    /// within the tolerance, and the boundary speeds).
    pub certified: bool,
    /// Whether repair was on ([`CertifySettings::enabled`]).
    pub enabled: bool,
    /// Replanning rounds after the first plan.
    pub rounds: usize,
    /// Gridpoints added to the grid (midpoints of stages where tightening did not help).
    pub gridpoints_added: usize,
    /// Stages whose limits were tightened somewhere.
    pub tightened_stages: usize,
    /// Duration of the planner's own plan (s).
    pub uncertified_duration: Real,
    /// Duration of the returned plan (s).
    pub duration: Real,
    /// `100 (duration / uncertified_duration - 1)`: the price of certification in time (%).
    pub price_percent: Real,
    /// Largest normalized violation of the uncertified plan (at and between gridpoints), when
    /// it was checked: always with certification off or when it was the first plan checked,
    /// and with [`CertifySettings::check_uncertified`].
    pub uncertified_violation: Option<Real>,
    /// Largest normalized violation of the returned plan.
    pub violation: Real,
    /// The check's tolerance (normalized violation that still passes).
    pub tolerance: Real,
    /// Why the repair stopped short of a certified plan (`None` when certified or off).
    pub stopped: Option<String>,
}

/// A plan through [`certify`]: the profile, its trajectory and its dense check.
pub struct Certified {
    /// The returned plan: certified, or the best that the repair reached (or the uncertified
    /// one). Infeasible when the planner found no plan at all.
    pub outcome: Outcome,
    /// The trajectory of `outcome` (None when infeasible).
    pub trajectory: Option<Trajectory>,
    /// The dense check of `trajectory`.
    pub report: Option<CheckReport>,
    /// What the repair did.
    pub certification: Option<Certification>,
}

/// A constraint with some of its rows tightened on intervals of `s`.
struct Tightened {
    inner: Arc<dyn Constraint>,
    /// The tightening of each row (length: the constraint's rows).
    windows: Vec<Windows>,
    /// Imposed also at each stage's end (a collocated constraint made interpolated).
    interpolate: bool,
}

/// A tightening of a limit on an interval of `s`: the fraction `delta` of the limit on
/// `[a, b]`, falling linearly to 0 at `lo <= a` and `hi >= b` (so that NI meets no step in a
/// limit; `lo = a` and `hi = b` for none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Where the taper starts.
    pub lo: Real,
    /// Where the full tightening starts.
    pub a: Real,
    /// Where it ends.
    pub b: Real,
    /// Where the taper ends.
    pub hi: Real,
    /// The fraction of the limit (0 to 1).
    pub delta: Real,
}

impl Window {
    /// The tightening at the one point `s`.
    pub fn point(s: Real, delta: Real) -> Self {
        Self {
            lo: s,
            a: s,
            b: s,
            hi: s,
            delta,
        }
    }

    /// The tightening at `s` (0 outside `[lo, hi]`).
    pub fn at(&self, s: Real) -> Real {
        if s < self.lo || s > self.hi {
            0.0
        } else if s < self.a {
            self.delta * (s - self.lo) / (self.a - self.lo)
        } else if s > self.b {
            self.delta * (self.hi - s) / (self.hi - self.b)
        } else {
            self.delta
        }
    }

    /// The windows that tighten the stage `[a, b]` of `grid` (its gridpoints) by `delta`.
    /// Grid planners (`continuous` false) bound a stage through its gridpoints: the stage's
    /// start, and its end too when `both_ends` (first-order and interpolated limits). NI
    /// (`continuous`) integrates in continuous `s`: the tightening tapers off over the
    /// neighbouring stages (a step in a limit would give the profile a corner inside a stage),
    /// and with `widened` (it did not help on the stage alone) holds on them too.
    pub fn for_stage(
        grid: &[Real],
        (a, b): (Real, Real),
        delta: Real,
        continuous: bool,
        both_ends: bool,
        widened: bool,
    ) -> Vec<Self> {
        if !continuous {
            let mut out = vec![Self::point(a, delta)];
            if both_ends {
                out.push(Self::point(b, delta));
            }
            return out;
        }
        let i = grid.partition_point(|&p| p < a);
        let lo = grid[i.saturating_sub(1)];
        let hi = grid[(i + 2).min(grid.len() - 1)].max(b);
        let (a, b) = if widened { (lo, hi) } else { (a, b) };
        vec![Self {
            lo: lo.min(a),
            a,
            b,
            hi: hi.max(b),
            delta,
        }]
    }
}

/// Windows of one limit row: the largest tightening at `s` of any of them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Windows {
    /// Sorted by `lo`.
    list: Vec<Window>,
    /// The longest window (to bound the search).
    longest: Real,
}

impl Windows {
    /// The windows, in any order.
    pub fn new(mut list: Vec<Window>) -> Self {
        list.sort_by(|x, y| x.lo.total_cmp(&y.lo));
        let longest = list.iter().map(|x| x.hi - x.lo).fold(0.0, Real::max);
        Self { list, longest }
    }

    /// The largest tightening at `s` (0 where none applies).
    pub fn at(&self, s: Real) -> Real {
        let end = self.list.partition_point(|w| w.lo <= s);
        let mut d: Real = 0.0;
        for w in self.list[..end].iter().rev() {
            if w.lo < s - self.longest {
                break;
            }
            d = d.max(w.at(s));
        }
        d
    }

    /// Whether there is no window.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }
}

impl Tightened {
    fn delta_at(&self, s: Real, out: &mut [Real]) {
        for (d, w) in out.iter_mut().zip(&self.windows) {
            *d = w.at(s);
        }
    }
}

impl Constraint for Tightened {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn num_rows(&self) -> usize {
        self.inner.num_rows()
    }
    fn row_label(&self, k: usize) -> String {
        self.inner.row_label(k)
    }
    fn order(&self) -> Order {
        self.inner.order()
    }
    fn discretization(&self) -> Discretization {
        if self.interpolate {
            Discretization::Interpolation
        } else {
            self.inner.discretization()
        }
    }
    fn is_speed_dependent(&self) -> bool {
        self.inner.is_speed_dependent()
    }
    fn check(&self, dof: usize) -> Result<()> {
        self.inner.check(dof)
    }
    fn new_scratch(&self) -> Scratch {
        Box::new((self.inner.new_scratch(), vec![0.0; self.inner.num_rows()]))
    }
    fn eval(
        &self,
        point: &PathPoint,
        scratch: &mut Scratch,
        rows: &mut [Row],
        speed: &mut [Option<SpeedDependence>],
    ) -> Result<()> {
        let Some((inner, delta)) = scratch.downcast_mut::<(Scratch, Vec<Real>)>() else {
            return Err(ToppError::Unsupported(
                "a tightened constraint got another constraint's scratch".into(),
            ));
        };
        self.inner.eval(point, inner, rows, speed)?;
        self.delta_at(point.s, delta);
        let first = self.inner.order() == Order::First;
        for ((row, sp), &d) in rows.iter_mut().zip(speed.iter_mut()).zip(delta.iter()) {
            if d > 0.0 {
                tighten(row, sp, d, first);
            }
        }
        Ok(())
    }
}

/// Tightens one row by the fraction `delta` of its limit (see the module docs).
fn tighten(row: &mut Row, speed: &mut Option<SpeedDependence>, delta: Real, first: bool) {
    if first && predict::is_speed_bound(row) {
        // A bound on x = sdot^2: the joint speed falls by the fraction delta.
        row.hi *= (1.0 - delta) * (1.0 - delta);
        return;
    }
    // In the checker's units, so that `delta` is the fraction of the limit it reports.
    let (sl, sh) = (bound_scale(row.lo, row.hi), bound_scale(row.hi, row.lo));
    let (lo, hi) = (row.lo, row.hi);
    if hi.is_finite() {
        row.hi = hi - delta * sh;
    }
    if lo.is_finite() {
        row.lo = lo + delta * sl;
    }
    if row.lo > row.hi {
        let mid = 0.5 * (lo + hi);
        row.lo = mid;
        row.hi = mid;
    }
    if let Some(SpeedDependence {
        law: Some((_, stall)),
        ..
    }) = speed
    {
        *stall *= 1.0 - delta;
    }
}

/// Which constraint rows a checked limit row stands for: constraints of the same kind, at the
/// same joint (or all their rows when the limit is not one joint's), or the very constraint a
/// canonical limit checks.
fn targets(
    problem: &Problem,
    limits: &Limits,
    limit: usize,
    row: usize,
) -> Vec<(usize, Option<usize>)> {
    let (kind, joint, own) = limits.row_target(limit, row);
    if kind == LimitKind::Position || kind == LimitKind::GraspForce {
        return Vec::new();
    }
    let dof = problem.dof();
    problem
        .constraints
        .iter()
        .enumerate()
        .filter_map(|(c, con)| {
            if let Some(own) = &own {
                return Arc::ptr_eq(own, con).then_some((c, Some(row)));
            }
            if LimitKind::of_constraint_name(con.name()) != kind {
                return None;
            }
            // A device's constraint in a larger system: the joint's row, or none of it.
            if let Some(on) = con.as_ref().as_any().downcast_ref::<OnJoints>() {
                let joints = on.joints();
                return match joint {
                    Some(j) if joints.contains(&j) && con.num_rows() == joints.len() => {
                        Some((c, Some(j - joints.start)))
                    }
                    Some(_) => None,
                    None => Some((c, None)),
                };
            }
            Some((c, joint.filter(|_| con.num_rows() == dof)))
        })
        .collect()
}

/// A stage by its ends (bit patterns of `s_i`, `s_(i+1)`), so that tightenings keep their
/// place when the grid is refined.
type StageKey = (u64, u64);

fn stage_key(grid: &[Real], stage: usize) -> StageKey {
    (grid[stage].to_bits(), grid[stage + 1].to_bits())
}

/// The problem with the tightenings applied (keys: constraint, row, stage) on `grid`.
fn tightened_problem(
    problem: &Problem,
    tightenings: &HashMap<(usize, usize, StageKey), Real>,
    interpolate: &[bool],
    grid: &[Real],
    continuous: bool,
    widened: &HashSet<StageKey>,
) -> Problem {
    let mut windows: Vec<Vec<Vec<Window>>> = problem
        .constraints
        .iter()
        .map(|c| vec![Vec::new(); c.num_rows()])
        .collect();
    for (&(c, row, (a, b)), &delta) in tightenings {
        let con = &problem.constraints[c];
        let both_ends = con.order() == Order::First
            || interpolate[c]
            || con.discretization() == Discretization::Interpolation;
        let key = (a, b);
        let (a, b) = (Real::from_bits(a), Real::from_bits(b));
        windows[c][row].extend(Window::for_stage(
            grid,
            (a, b),
            delta,
            continuous,
            both_ends,
            widened.contains(&key),
        ));
    }
    let mut out = problem.clone();
    for (c, rows) in windows.into_iter().enumerate() {
        if rows.iter().all(Vec::is_empty) && !interpolate[c] {
            continue;
        }
        out.constraints[c] = Arc::new(Tightened {
            inner: problem.constraints[c].clone(),
            windows: rows.into_iter().map(Windows::new).collect(),
            interpolate: interpolate[c],
        });
    }
    out
}

/// Largest violation the repair can act on (planned limits), and whether anything else fails.
fn repairable(report: &CheckReport, tolerance: Real) -> (Real, Option<String>) {
    let planned = report.max_violation.max_planned();
    let mut other = None;
    if report.max_violation.position.unwrap_or(0.0) > tolerance {
        other = Some("a joint leaves its range along the path (the path fixes it; no speed profile can repair it)".to_string());
    }
    if report.boundary.as_ref().is_some_and(|b| !b.ok) {
        other = Some("the boundary joint speeds differ from the problem's".to_string());
    }
    (planned, other)
}

fn check_plan(
    problem: &Problem,
    profile: &Profile,
    limits: &Limits,
    check: &CheckSettings,
    trajectory: &TrajectoryOptions,
) -> Result<(Trajectory, CheckReport, Vec<StageExcess>)> {
    let traj = Trajectory::new(problem, profile, trajectory)?;
    let (report, excess) = check_trajectory_by_stage(&traj, limits, check)?;
    Ok((traj, report, excess))
}

/// Takes `first`, the outcome of a planner on `problem` and `grid`, and repairs and replans
/// with `plan` (the same planner: `plan(problem, grid)` returns its outcome) until the
/// trajectory (built with `trajectory`) passes the dense check of `limits` at `check` (see the
/// module docs): the first replan from the violations predicted on `first` (when any are
/// predicted and [`CertifySettings::predict`] is on), then one per dense check that fails.
/// `method` says how a limit binds a stage's interior (NI: in continuous `s`). With
/// `settings.enabled == false` the planner's plan is returned, checked, and `certification`
/// says so.
///
/// The returned plan is always one the planner produced for some tightening: certified, or
/// the last feasible one with `stopped` saying why the repair ended. An infeasible first plan
/// is returned as it is. Errors: bad settings, a trajectory or check that cannot be built.
#[allow(clippy::too_many_arguments)]
pub fn certify(
    problem: &Problem,
    grid: &Grid,
    method: Method,
    limits: &Limits,
    check: &CheckSettings,
    trajectory: &TrajectoryOptions,
    settings: &CertifySettings,
    first: Outcome,
    mut plan: impl FnMut(&Problem, &Grid) -> Result<Outcome>,
) -> Result<Certified> {
    settings.validate()?;
    let Outcome::Solved(profile) = &first else {
        return Ok(Certified {
            outcome: first,
            trajectory: None,
            report: None,
            certification: None,
        });
    };
    let tol = check.tolerance;
    let uncertified_duration = profile.duration();
    let continuous = method == Method::Ni;
    let mut grid = grid.clone();
    let stages_before = grid.stages();
    let mut rounds = 0;
    let mut tightenings: HashMap<(usize, usize, StageKey), Real> = HashMap::new();
    let mut interpolate = vec![false; problem.constraints.len()];
    let mut uncertified_violation = None;
    let check_first = |uncertified_violation: &mut Option<Real>| {
        let checked = check_plan(problem, profile, limits, check, trajectory)?;
        *uncertified_violation = Some(checked.1.max_violation.max());
        Ok::<_, ToppError>(checked)
    };
    // The predicted violations replace the first round of measurement (module docs).
    let predicted = if settings.enabled && settings.predict {
        Some(predict::predict(problem, profile, tol, settings.margin)?)
            .filter(|p| p.violation > tol)
    } else {
        None
    };
    let mut seeded = None;
    if let Some(prediction) = predicted {
        let points = grid.points();
        for &(c, row, stage, delta) in &prediction.tightenings {
            let d = tightenings
                .entry((c, row, stage_key(points, stage)))
                .or_insert(0.0);
            *d = d.max(delta.min(settings.max_tightening));
        }
        if continuous {
            for &(c, row, stage, delta) in &prediction.stage_ends {
                let d = tightenings
                    .entry((c, row, stage_key(points, stage)))
                    .or_insert(0.0);
                *d = (*d + delta).min(settings.max_tightening);
            }
        } else {
            interpolate = prediction.interpolate;
        }
        let tight = tightened_problem(
            problem,
            &tightenings,
            &interpolate,
            points,
            continuous,
            &HashSet::new(),
        );
        let next = plan(&tight, &grid)?;
        if let Outcome::Solved(p) = &next {
            let checked = check_plan(problem, p, limits, check, trajectory)?;
            rounds = 1;
            seeded = Some((next, checked));
        } else {
            // The predicted tightening left no plan: repair by measurement from the first.
            tightenings.clear();
            interpolate.fill(false);
        }
    }
    let mut best = match seeded {
        Some((next, (traj, report, excess))) => {
            if settings.check_uncertified {
                check_first(&mut uncertified_violation)?;
            }
            (next, traj, report, excess)
        }
        None => {
            let (traj, report, excess) = check_first(&mut uncertified_violation)?;
            (first.clone(), traj, report, excess)
        }
    };
    // The violations of the last round, per stage and limit row, to see which tightening did
    // not help.
    let mut last: HashMap<(StageKey, usize, usize), Real> = HashMap::new();
    // Midpoints whose split made the plan worse.
    let mut unsplit: Vec<u64> = Vec::new();
    // NI's stages whose tightening did not help: tightened with their neighbours.
    let mut widened: HashSet<StageKey> = HashSet::new();
    // How often a stage's row stayed violated after its tightening.
    let mut boost: HashMap<(StageKey, usize, usize), u32> = HashMap::new();
    let mut stopped = None;
    loop {
        let (planned, other) = repairable(&best.2, tol);
        if !settings.enabled || best.2.ok {
            break;
        }
        if planned <= tol {
            stopped = other.or(Some("the check fails beyond the planned limits".into()));
            break;
        }
        if rounds == settings.max_rounds {
            stopped = Some(format!(
                "{rounds} rounds left a violation of {planned:.3e} (tolerance {tol:.1e})"
            ));
            break;
        }
        let points = grid.points().to_vec();
        let violated: Vec<StageExcess> = best
            .3
            .iter()
            .copied()
            .filter(|x| x.violation > tol)
            .collect();
        // A grid planner bounds a collocated row's stage only at its start: the stage's end,
        // where such a row is usually worst, needs the row there too. A constraint switched
        // this round is replanned before it is tightened.
        let mut switched = vec![false; problem.constraints.len()];
        for x in &violated {
            for (c, _) in targets(problem, limits, x.limit, x.row) {
                let con = &problem.constraints[c];
                if !continuous
                    && !interpolate[c]
                    && con.order() == Order::Second
                    && con.discretization() == Discretization::Collocation
                {
                    switched[c] = true;
                }
            }
        }
        for (c, &s) in switched.iter().enumerate() {
            interpolate[c] |= s;
        }
        let mut saturated = false;
        let mut split = Vec::new();
        let mut now = HashMap::new();
        for x in &violated {
            let key = stage_key(&points, x.stage);
            now.insert((key, x.limit, x.row), x.violation);
            // Tightened before and not even halved: the limit does not bind this stage's
            // interior (the profile follows another limit there); a finer grid follows the
            // motion more closely.
            if last
                .get(&(key, x.limit, x.row))
                .is_some_and(|&v| x.violation > 0.5 * v)
            {
                *boost.entry((key, x.limit, x.row)).or_insert(0) += 1;
                if continuous {
                    widened.insert(key);
                }
                split.push(0.5 * (points[x.stage] + points[x.stage + 1]));
            }
            for (c, row) in targets(problem, limits, x.limit, x.row) {
                if switched[c] {
                    continue;
                }
                let rows: Vec<usize> = match row {
                    Some(r) => vec![r],
                    None => (0..problem.constraints[c].num_rows()).collect(),
                };
                for r in rows {
                    let d = tightenings.entry((c, r, key)).or_insert(0.0);
                    // Doubled each time it did not help.
                    let times = boost.get(&(key, x.limit, x.row)).copied().unwrap_or(0);
                    let step = settings.margin
                        * x.violation
                        * Real::powi(2.0, times.min(20) as i32 - 1).max(1.0);
                    let want = *d + step + tol;
                    if want > settings.max_tightening {
                        saturated = true;
                    }
                    *d = want.min(settings.max_tightening);
                }
            }
        }
        last = now;
        split.retain(|s| !unsplit.contains(&s.to_bits()));
        let coarse = grid.clone();
        if !split.is_empty() {
            grid = grid.with_points(&split)?;
        }
        rounds += 1;
        let replan = |grid: &Grid, plan: &mut dyn FnMut(&Problem, &Grid) -> Result<Outcome>| {
            let tight = tightened_problem(
                problem,
                &tightenings,
                &interpolate,
                grid.points(),
                continuous,
                &widened,
            );
            plan(&tight, grid)
        };
        let checked = |next: &Outcome| match next {
            Outcome::Solved(p) => check_plan(problem, p, limits, check, trajectory).map(Some),
            Outcome::Infeasible(_) => Ok(None),
        };
        let mut next = replan(&grid, &mut plan)?;
        let mut next_check = checked(&next)?;
        // A split that makes the plan worse (a finer grid can resolve a sharp turn of the
        // profile that the coarse one averaged) is undone, and not tried again.
        let worse = next_check
            .as_ref()
            .is_none_or(|(_, report, _)| report.max_violation.max_planned() > planned);
        if !split.is_empty() && worse {
            unsplit.extend(split.iter().map(|s| s.to_bits()));
            grid = coarse;
            next = replan(&grid, &mut plan)?;
            next_check = checked(&next)?;
        }
        let Some((traj, report, excess)) = next_check else {
            stopped = Some(format!(
                "tightening the limits by the measured excess left no plan (round {rounds}); the plan returned is the last one found"
            ));
            break;
        };
        best = (next, traj, report, excess);
        if saturated && !best.2.ok {
            stopped = Some(format!(
                "a limit was tightened by {:.0} % of itself without holding between the gridpoints",
                100.0 * settings.max_tightening
            ));
            break;
        }
    }
    let (outcome, traj, report, _) = best;
    let duration = match &outcome {
        Outcome::Solved(p) => p.duration(),
        Outcome::Infeasible(_) => Real::INFINITY,
    };
    let mut stages: Vec<StageKey> = tightenings.keys().map(|k| k.2).collect();
    stages.sort_unstable();
    stages.dedup();
    let certification = Certification {
        certified: report.ok,
        enabled: settings.enabled,
        rounds,
        gridpoints_added: grid.stages() - stages_before,
        tightened_stages: stages.len(),
        uncertified_duration,
        duration,
        price_percent: 100.0 * (duration / uncertified_duration - 1.0),
        uncertified_violation,
        violation: report.max_violation.max(),
        tolerance: tol,
        stopped: if report.ok { None } else { stopped },
    };
    Ok(Certified {
        outcome,
        trajectory: Some(traj),
        report: Some(report),
        certification: Some(certification),
    })
}
