//! Dynamic programming over the path speed (Shin & McKay 1986; Jouaneh, Dornfeld & Tomizuka
//! 1990; the recursive refinement of Singh & Leu 1987).
//!
//! # The discretized problem
//!
//! The stages are the grid's intervals `[s_i, s_(i+1)]`. At each gridpoint the path speed takes
//! one of a finite set of *levels*; a stage runs at constant path acceleration
//! `u_i = (x_(i+1) - x_i) / (2 Delta_i)` (`x = sdot^2`). A transition from level `x_i` to level
//! `x_(i+1)` is feasible when it satisfies every constraint with the constraint's own
//! discretization, exactly as RA sees the problem:
//!
//! * first-order (velocity-type) limits: `x_lo_i <= x_i <= x_hi_i` at every gridpoint;
//! * every second-order row at `s_i` with `(u_i, x_i)`;
//! * interpolated rows also at `s_(i+1)` with `(u_i, x_(i+1))`, left limits at path corners;
//! * rows that depend on the path speed (torque-speed laws, viscous friction) exactly, through
//!   the oracle [`crate::PointRows::u_bounds`] with `sdot = sqrt(x)` at each end;
//! * no motion reversal: `sdot >= 0`, and no stage with zero speed at both ends (it would take
//!   forever; their condition (9)).
//!
//! Per node the admissible `u` interval as a stage start and as a stage end is computed once,
//! so each transition test is O(1) (plus O(joints) for the energy term). The boundary speeds
//! `sd_start`, `sd_end` are the only levels of the first and last gridpoint (exact nodes,
//! non-zero allowed).
//!
//! Every DP profile is feasible for the discretized problem that RA solves, so the DP can never
//! beat that problem's optimum (up to the transition test's tolerance, `1e-9` relative in `u`),
//! and with the time cost it converges to it as the levels get finer. Note that RA's greedy
//! forward pass is that optimum only when the largest `x_(i+1)` reachable from `x_i` grows with
//! `x_i` on every stage: on coarse grids (and at a few stages of fine ones) it does not, RA rides
//! the top of a controllable set from which the next stage has to slow down (even to a stop),
//! and the DP finds faster profiles that satisfy every row (RA's exact refinement, a setting,
//! returns the optimum itself: [`crate::planners::RaSettings::exact`]). `tests/dp.rs` therefore
//! holds the
//! DP to an exact lower bound of the discretized problem (the componentwise largest feasible
//! `x`), to RA where RA attains that bound, and shows the gap shrinking.
//!
//! # Cost
//!
//! `a1 * time + a2 * energy` ([`DpSettings::time_weight`] in 1/s, [`DpSettings::energy_weight`]
//! in 1/J), summed over stages: stage time `2 Delta_i / (sdot_i + sdot_(i+1))` (s), stage energy
//! the mechanical work of the drives (J, or N m per rad for revolute joints, N per m for
//! prismatic ones):
//!
//! * [`EnergyMeasure::AbsoluteWork`] (default): `sum_j |tau_j_avg dq_j|`, where
//!   `tau_j_avg = (tau_j(s_i) + tau_j(s_(i+1))) / 2` is the trapezoid average of the drive torque
//!   at both stage ends (each end with its own `(u_i, x)`) and `dq_j = q_j(s_(i+1)) - q_j(s_i)`;
//!   braking costs as much as driving (no regeneration, energy spent either way).
//! * [`EnergyMeasure::PositiveWork`]: `sum_j max(0, tau_j_avg dq_j)`, the work the drives put
//!   in; braking is free (a regenerative or dissipating drive).
//!
//! This is Jouaneh, Dornfeld & Tomizuka's `a2 tau^T dq` term made sign-definite (with the plain signed sum, the net
//! work is nearly fixed by the path: potential energy plus friction).
//!
//! **The torques** are the drive torques `tau = a u + b x + c` (+ viscous friction
//! `viscous * q' * sdot`) of the problem's rows ([`TorqueSource`]): by default the first
//! `joint_torque` constraint with one row per joint (the torque it limits, so friction is in it
//! exactly when that constraint includes friction); if the problem has none but has a model,
//! the model's inverse dynamics with its friction (a `JointTorque` with unbounded limits,
//! evaluated on the same grid, used only for the cost); or rows named by the caller
//! ([`TorqueSource::Rows`], for systems like a robot plus a positioning table whose drives are
//! rows of several constraints). With neither torque rows nor a model, `energy_weight > 0` is an
//! error and [`DpResult::energy`] is `None`.
//!
//! # Levels and refinement
//!
//! 1. *Speed caps.* The largest admissible `x` at each gridpoint (the maximum velocity curve):
//!    the first-order bound and a 2-variable LP (tandem-lp) over the rows as stage start and as
//!    stage end; with speed-dependent rows, a scan of [`DpSettings::scan_points`] speeds and a
//!    bisection on the oracle below the LP bound of the other rows (an island of
//!    inadmissibility narrower than the scan spacing near the top can be missed).
//! 2. *First pass.* [`DpSettings::levels`] levels per gridpoint from 0 to an envelope, clustered
//!    towards it (`sdot = top (1 - (1 - k / (L - 1))^2)`, `k = 0 .. L - 1`: the optimum mostly
//!    lies just below it). The envelope is the speed cap, lowered near the path's ends and its
//!    zero-speed points by a maximum-acceleration arc forward from the start and a
//!    maximum-deceleration arc backward from the end (as Jouaneh, Dornfeld & Tomizuka start from a triangular
//!    profile: on a fine grid a lattice up to the cap has no level the first stage can reach
//!    from rest). If no level sequence gets through, the pass is repeated once with
//!    [`DpSettings::retry_factor`] times the levels.
//!    On grids of more than `2 *` [`DpSettings::coarse_stages`] stages the first pass is instead a
//!    band of +-5 % around the profile of the same DP on a coarse sub-grid (every
//!    `N / max(coarse_stages, N / 16)`-th gridpoint and the corners, so coarse DPs cascade on
//!    very fine grids; if no way leads through the band, once more from `N / 4` stages; `x` carried over linearly in `s`, which
//!    is the coarse constant-acceleration motion): on a fine grid the levels of a lattice that
//!    spans all speeds are further apart than one stage can accelerate (`2 Delta u`), so that
//!    lattice's paths cannot change level and the first pass is poor. If the band holds no way
//!    through, the envelope lattice is used.
//! 3. *Refinement* (Singh & Leu; Jouaneh, Dornfeld & Tomizuka section IV). Around the incumbent `sdot` profile, a
//!    band of half-width `w_i` with the same number of levels (the incumbent's own level
//!    included, so the cost never rises; 0 and the cap are added where the band reaches them).
//!    The first band is [`DpSettings::band`] first-pass spacings wide on each side; after each
//!    pass it shrinks by [`DpSettings::shrink`] at every gridpoint where the new optimum lies
//!    inside the band, and grows by `1 / shrink` where it sits on the band's edge (so the band
//!    can travel to an optimum the first pass could not see). It stops when the largest level
//!    spacing is below [`DpSettings::tolerance`] times the profile's peak speed, when
//!    [`DpSettings::stalled_passes`] passes in a row lower the cost by less than
//!    [`DpSettings::stall`] of it, or after [`DpSettings::max_refinements`] passes.
//! 4. *Exact finish* (time cost alone, `energy_weight = 0`). A lattice profile lies below the
//!    discrete optimum by its rounding, and that rounding adds up along every chain of stages on
//!    which a limit is active: each stage end can only take the highest level at or below what
//!    the stage start allows, about `m h` below the optimum after `m` such stages of spacing `h`.
//!    On fine grids the chains span hundreds of stages, far more than a band has levels, so the
//!    refinement crawls (on `panda_torque_speed` each pass gained about 1e-5 of the time, for
//!    more than a hundred passes at N = 5000) and the old defaults stopped at their pass cap,
//!    1.7e-5 above the discrete optimum at N = 1000 and 2.1e-4 at N = 5000, and further off the
//!    finer the grid. So every pass's profile is finished by coordinate ascent: each interior
//!    `x_i`, with its neighbours fixed, is raised to the largest value at which both of its
//!    stages are feasible (exactly, without the transition test's tolerance; a regula falsi on
//!    the least slack), in alternating forward and backward sweeps (a forward sweep carries an
//!    acceleration chain through, a backward one a braking chain) until a pair of sweeps lowers
//!    the time by less than 1e-12 of it. Each step keeps the profile feasible and lowers the
//!    time. Where the largest `x_(i+1)` reachable from `x_i` grows with `x_i` and the largest
//!    `x_i` that can brake to `x_(i+1)` grows with `x_(i+1)`, the feasible profiles are closed
//!    under the componentwise maximum and the sweeps' fixed point is the discrete optimum
//!    itself; elsewhere (coarse grids) it is the best profile near the lattice's, and the
//!    lattice refinement still chooses among them. After the first, a pass's profile is finished
//!    from its maximum with the best finished profile where that is feasible (a few sweeps), and
//!    the stall rule measures the finished cost. The lattice goes on from its own profile: a band
//!    around a finished profile has no lattice path above it. With an energy term the lattice
//!    alone sets the accuracy.
//!
//! Work per pass: `O(N L^2)` transition tests at most (only targets inside the start node's
//! `u` interval are visited; `O(joints)` more each with an energy term) and `O(N L)` envelope
//! look-ups for the node tables: once per solve, the rows of each gridpoint that do not depend on
//! the speed are folded into the lower and upper envelope of their `u` bounds as functions of
//! `x` (`O(m log m)`); speed-dependent rows cost `O(1)` per node each.
//!
//! # Defaults
//!
//! 15 levels, band 2, shrink 0.5, tolerance 1e-5, at most 40 refinements, stop after 8 passes
//! in a row that gain less than 1e-9, coarse start above 128 stages. On `panda_torque_speed`
//! (speed-dependent torque limits) the default time is within 1e-6 of the same DP run with far
//! finer settings (31 to 101 levels, shrink 0.7, tolerance 1e-10, no stop for stalling) at
//! N = 100 (8e-8), 1000 (3e-8) and 5000 (4e-10), and at N = 5000 and 20000 within 1e-9 of NI
//! (`tests/dp_speed.rs` in tandem-scenario; `tests/dp.rs` for random robots). At N = 30 a finer
//! lattice still finds a profile 1.8e-6 faster: on coarse grids the lattice, not the finish,
//! sets the accuracy. On fine grids the finish does the work: the first pass after the coarse
//! start, finished, is already the optimum, and the solve stops after 9 passes where the old
//! defaults ran 40 (and, at their pass cap, a second solve from the plain start). Growing the
//! band where the optimum sits on its edge matters for the lattice: keeping it there instead
//! raised the N = 1000 lattice gap to 8e-5, shrinking it anyway to 2e-2. The finish costs time
//! on coarse grids, where the lattice converges by its spacing anyway: `benches/dp.rs` against
//! the lattice alone in the same run (`finish: false, stalled_passes: 0`, which repeats the old
//! defaults' passes) gives 1.6 times the solve time on `b2_panda_vat_tight` at N = 30 and 100,
//! 1.4 at 1000, and 1.7 and 2.1 on the speed-law robot at N = 30 and 1000; on fine grids it
//! saves time (`tandem bench`, N = 10000: 0.2 to 0.8 of the old defaults' time). A 30-stage
//! solve takes under a millisecond, inside a 10 ms budget.

mod pass;
mod polish;
mod tables;

use crate::Real;
use crate::error::{Result, ToppError};
use crate::evaluator::GridRows;
use crate::grid::Grid;
use crate::problem::Problem;
use crate::profile::{Binding, Infeasibility, Method, Outcome, Profile, SwitchKind, SwitchPoint};
use crate::rows::RowId;
use pass::{Pass, Weights};
use tables::{Tables, TorqueOrigin};

/// Which mechanical work the energy term counts (see the module docs). In scenario files
/// `"absolute_work"` or `"positive_work"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EnergyMeasure {
    /// `sum_j |tau_j_avg dq_j|` per stage (J): driving and braking both cost.
    #[default]
    AbsoluteWork,
    /// `sum_j max(0, tau_j_avg dq_j)` per stage (J): only the work the drives put in.
    PositiveWork,
}

/// Rows of one constraint that are drive torques: row `k` of constraint `constraint` is the
/// torque (or force) of path joint `joints[k]` (length = the constraint's row count).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DriveRows {
    /// Index in [`Problem::constraints`].
    pub constraint: usize,
    /// Path joint of each row (each `< dof`).
    pub joints: Vec<usize>,
}

/// Where the energy term's torques come from.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum TorqueSource {
    /// The first constraint named `joint_torque` with one row per joint; else, when the problem
    /// has a model, the model's inverse dynamics with its friction; else no torques.
    #[default]
    Auto,
    /// The model's inverse dynamics with its friction, even if a torque constraint exists.
    Model,
    /// The given rows: for systems whose drives are rows of several constraints, e.g. a robot
    /// and a table stacked into one path, each device's `joint_torque` wrapped in `OnJoints`
    /// (`DriveRows { constraint, joints: vec![3, 4] }` for the table's rows on joints 3 and 4).
    Rows(Vec<DriveRows>),
}

/// Settings of the DP planner (defaults and their reasons: module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct DpSettings {
    /// `a1`, weight of the travel time (1/s), >= 0. Default 1.
    pub time_weight: Real,
    /// `a2`, weight of the energy (1/J), >= 0. Default 0 (time-optimal).
    pub energy_weight: Real,
    /// The energy measure. Default [`EnergyMeasure::AbsoluteWork`].
    pub energy: EnergyMeasure,
    /// The torques of the energy measure. Default [`TorqueSource::Auto`].
    pub torques: TorqueSource,
    /// Speed levels per gridpoint in every pass (>= 3; the refinement band uses
    /// `2 * ((levels - 1) / 2) + 1` of them plus, where reached, 0 and the cap). Default 15.
    pub levels: usize,
    /// Half-width of the first refinement band, in first-pass level spacings (> 0). Default 2.
    pub band: Real,
    /// Factor by which the band shrinks after a pass, in (0, 1). Default 0.5.
    pub shrink: Real,
    /// Stop refining when the largest level spacing is below this fraction of the profile's
    /// peak path speed (> 0). Default 1e-5.
    pub tolerance: Real,
    /// Most refinement passes after the first. Default 40.
    pub max_refinements: usize,
    /// A refinement pass has stalled when it lowers the cost (of the finished profile, with the
    /// time cost alone) by less than this fraction of it (>= 0; 0 = only a pass that lowers it
    /// not at all). Default 1e-9.
    pub stall: Real,
    /// Stop refining after this many stalled passes in a row (0 = never stop for stalling).
    /// Default 8.
    pub stalled_passes: usize,
    /// With the time cost alone, finish every pass's profile exactly by coordinate ascent (see
    /// the module docs; false: the lattice alone, as with an energy term). Default true.
    pub finish: bool,
    /// When the first pass finds no way through, it is repeated once with this many times the
    /// levels (>= 1; 1 = no retry). Default 4.
    pub retry_factor: usize,
    /// On grids of more than twice this many stages, the DP first runs on a grid of about this
    /// many stages (every `N / coarse_stages`-th gridpoint and the path corners) and starts the
    /// fine grid from a band of +-5 % around that profile (0 = never; the coarse DP refines to
    /// 1e-4). Default 64: on fine grids a lattice spanning all speeds cannot change level from
    /// one stage to the next (the steps in `x` exceed `2 Delta u`), the coarse grid can.
    pub coarse_stages: usize,
    /// Speeds scanned for the speed cap of points with speed-dependent rows (>= 2). Default 64.
    pub scan_points: usize,
    /// A stage's binding limit is the one with the least slack if that slack is below this
    /// fraction of the admissible `u` interval (or of `x_hi` for velocity limits), else
    /// [`Binding::None`]. Default 1e-2.
    pub binding_tolerance: Real,
}

impl Default for DpSettings {
    fn default() -> Self {
        Self {
            time_weight: 1.0,
            energy_weight: 0.0,
            energy: EnergyMeasure::AbsoluteWork,
            torques: TorqueSource::Auto,
            levels: 15,
            band: 2.0,
            shrink: 0.5,
            tolerance: 1e-5,
            max_refinements: 40,
            stall: 1e-9,
            stalled_passes: 8,
            finish: true,
            retry_factor: 4,
            coarse_stages: 64,
            scan_points: 64,
            binding_tolerance: 1e-2,
        }
    }
}

impl DpSettings {
    /// Checks every field; the error names the field and its value.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: &str, value: Real, reason: &str| {
            Err(ToppError::BadValue {
                what: format!("DpSettings::{what}"),
                value,
                reason: reason.into(),
            })
        };
        for (what, v) in [
            ("time_weight", self.time_weight),
            ("energy_weight", self.energy_weight),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(what, v, "must be finite and >= 0");
            }
        }
        if self.time_weight == 0.0 && self.energy_weight == 0.0 {
            return bad(
                "time_weight",
                0.0,
                "time_weight and energy_weight are both zero",
            );
        }
        if self.levels < 3 {
            return bad("levels", self.levels as Real, "needs at least 3 levels");
        }
        if !(self.band.is_finite() && self.band > 0.0) {
            return bad("band", self.band, "must be finite and > 0");
        }
        if !(self.shrink > 0.0 && self.shrink < 1.0) {
            return bad("shrink", self.shrink, "must be in (0, 1)");
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return bad("tolerance", self.tolerance, "must be finite and > 0");
        }
        if !(self.stall.is_finite() && self.stall >= 0.0) {
            return bad("stall", self.stall, "must be finite and >= 0");
        }
        if self.retry_factor == 0 {
            return bad("retry_factor", 0.0, "must be >= 1 (1 = no retry)");
        }
        if self.scan_points < 2 {
            return bad("scan_points", self.scan_points as Real, "must be >= 2");
        }
        if !(self.binding_tolerance.is_finite() && self.binding_tolerance >= 0.0) {
            return bad(
                "binding_tolerance",
                self.binding_tolerance,
                "must be finite and >= 0",
            );
        }
        Ok(())
    }
}

/// One DP pass: what it found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DpPass {
    /// `a1 T + a2 E` of the pass's optimum (with the exact finish, of the best finished profile
    /// so far; so are the other figures).
    pub cost: Real,
    /// Its travel time (s).
    pub time: Real,
    /// Its energy (J), when torques are available.
    pub energy: Option<Real>,
    /// Largest number of levels at one gridpoint.
    pub levels: usize,
    /// Largest level spacing of the pass, relative to the profile's peak path speed.
    pub spacing: Real,
}

/// The result of the DP planner.
#[derive(Clone, Debug)]
pub struct DpResult {
    /// The profile (method [`Method::Dp`]) or where the problem is infeasible.
    pub outcome: Outcome,
    /// `a1 * time + a2 * energy` (infinite when infeasible).
    pub cost: Real,
    /// Travel time (s; infinite when infeasible).
    pub time: Real,
    /// Energy of the chosen measure (J); `None` without torques or when infeasible.
    pub energy: Option<Real>,
    /// Time of each stage (s, length N; empty when infeasible).
    pub stage_time: Vec<Real>,
    /// Energy of each stage (J, length N; empty without torques or when infeasible).
    pub stage_energy: Vec<Real>,
    /// The passes, first pass first (the cost never rises from one to the next).
    pub passes: Vec<DpPass>,
    /// True when the torques were the model's inverse dynamics rather than constraint rows.
    pub torques_from_model: bool,
    /// Passes of the coarse-grid DP the fine grid started from (0: none, see
    /// [`DpSettings::coarse_stages`]).
    pub coarse_passes: usize,
    /// Sweeps of the exact finish after the lattice passes (0: none; see
    /// [`DpSettings::energy_weight`]).
    pub polish_sweeps: usize,
}

/// Solves `problem` on `grid` by dynamic programming.
pub fn solve_dp(problem: &Problem, grid: &Grid, settings: &DpSettings) -> Result<DpResult> {
    settings.validate()?;
    let rows = GridRows::build(problem, grid)?;
    solve_dp_rows(problem, &rows, settings)
}

/// DP on rows already evaluated (`rows` must be built from `problem`; lets callers reuse rows
/// and time row building and solving apart).
pub fn solve_dp_rows(
    problem: &Problem,
    rows: &GridRows,
    settings: &DpSettings,
) -> Result<DpResult> {
    let first = solve_dp_rows_once(problem, rows, settings)?;
    // A coarse start that runs out of refinement passes has not converged (its band can be
    // far from the optimum where the fine grid's limits differ); the plain start may do
    // better: keep the cheaper of the two.
    let capped = first.coarse_passes > 0 && first.passes.len() > settings.max_refinements;
    if capped {
        let plain = DpSettings {
            coarse_stages: 0,
            ..settings.clone()
        };
        let second = solve_dp_rows_once(problem, rows, &plain)?;
        if second.outcome.profile().is_some() && second.cost < first.cost {
            return Ok(second);
        }
    }
    Ok(first)
}

fn solve_dp_rows_once(
    problem: &Problem,
    rows: &GridRows,
    settings: &DpSettings,
) -> Result<DpResult> {
    settings.validate()?;
    problem.validate()?;
    if rows.grid.points().len() < 2 {
        return Err(ToppError::Grid("a grid needs at least one stage".into()));
    }
    let t = Tables::new(problem, rows, settings)?;
    let torques_from_model = t.torque_origin == TorqueOrigin::Model;
    let infeasible = |inf: Infeasibility| DpResult {
        outcome: Outcome::Infeasible(crate::diagnose::explain(problem, rows, Method::Dp, inf)),
        cost: Real::INFINITY,
        time: Real::INFINITY,
        energy: None,
        stage_time: Vec::new(),
        stage_energy: Vec::new(),
        passes: Vec::new(),
        torques_from_model,
        coarse_passes: 0,
        polish_sweeps: 0,
    };
    let x0 = problem.sd_start * problem.sd_start;
    let xn = problem.sd_end * problem.sd_end;
    if let Some(cause) = crate::diagnose::check_ends_on_grid(problem, rows) {
        let inf = crate::diagnose::infeasible_ends(problem, rows, Method::Dp, cause);
        return Ok(infeasible(inf));
    }
    if let Some(inf) = check_boundaries(&t, x0, xn) {
        return Ok(infeasible(inf));
    }
    let cap = match speed_caps(problem, &t, settings, x0, xn)? {
        Ok(cap) => cap,
        Err(inf) => return Ok(infeasible(inf)),
    };
    let lat = Lattice::new(&t, settings, &cap);
    let mut run = Run {
        pass: Pass::default(),
        passes: Vec::new(),
        polish_sweeps: 0,
    };
    // On a fine grid, start from the DP of a coarse grid: a band around its profile.
    let (start, coarse_passes) = coarse_start(problem, rows, settings, &t, &lat, &mut run)?;
    let (sd, w) = match start {
        Some(start) => start,
        None => match first_pass(problem, settings, &t, &lat, &cap, &mut run) {
            Ok(start) => start,
            Err(inf) => return Ok(infeasible(inf)),
        },
    };
    let sd = refine(settings, &t, &lat, &cap, &mut run, sd, w);
    let mut result = finish(&t, &sd, settings, run.passes, torques_from_model);
    result.coarse_passes = coarse_passes;
    result.polish_sweeps = run.polish_sweeps;
    Ok(result)
}

/// The speed caps `x` per gridpoint (the maximum velocity curve; the boundary values at the
/// ends), or the gridpoint where no speed is admissible.
fn speed_caps(
    problem: &Problem,
    t: &Tables,
    settings: &DpSettings,
    x0: Real,
    xn: Real,
) -> Result<std::result::Result<Vec<Real>, Infeasibility>> {
    let n = t.n;
    let pts = t.rows.grid.points();
    let mut cap = vec![0.0; n + 1];
    cap[0] = x0;
    cap[n] = xn;
    let (mut buf, mut origin) = (Vec::new(), Vec::new());
    for i in 1..n {
        match t.speed_cap(i, &mut buf, &mut origin, settings.scan_points)? {
            Ok(x) => cap[i] = x,
            Err(b) => {
                let constraint = b.row.map(|id| problem.row_name(id));
                return Ok(Err(Infeasibility {
                    s: pts[i],
                    gridpoint: Some(i),
                    message: format!(
                        "no path speed is admissible at s = {:.6} (gridpoint {i}){}",
                        pts[i],
                        binding_suffix(&constraint)
                    ),
                    constraint,
                    cause: None,
                }));
            }
        }
    }
    Ok(Ok(cap))
}

/// What every pass of one solve shares: the speed caps as `sdot`, the envelope of the first
/// lattice, the cost weights, and the levels on each side of a band's centre.
struct Lattice {
    smax: Vec<Real>,
    env: Vec<Real>,
    weights: Weights,
    with_energy: bool,
    k: usize,
}

impl Lattice {
    fn new(t: &Tables, settings: &DpSettings, cap: &[Real]) -> Self {
        Self {
            smax: cap.iter().map(|x| x.max(0.0).sqrt()).collect(),
            env: envelope(t, cap, settings.levels),
            weights: Weights {
                time: settings.time_weight,
                energy: settings.energy_weight,
                positive: settings.energy == EnergyMeasure::PositiveWork,
            },
            with_energy: settings.energy_weight > 0.0,
            k: ((settings.levels - 1) / 2).max(1),
        }
    }
}

/// A profile `sdot` per gridpoint and the half-widths of the band of levels around it.
type Band = (Vec<Real>, Vec<Real>);

/// The pass buffers and the record of the passes run.
struct Run {
    pass: Pass,
    passes: Vec<DpPass>,
    /// Sweeps of the exact finish so far.
    polish_sweeps: usize,
}

/// The largest `sdot` of a profile (at least the smallest positive number).
fn peak(sd: &[Real]) -> Real {
    sd.iter()
        .cloned()
        .fold(0.0, Real::max)
        .max(Real::MIN_POSITIVE)
}

/// A start from the DP of a coarser grid (ratios [`COARSE_RATIOS`]): the profile and the band
/// half-widths around it, with the number of coarse passes; `None` on a coarse grid or when
/// no coarse DP gives a start.
fn coarse_start(
    problem: &Problem,
    rows: &GridRows,
    settings: &DpSettings,
    t: &Tables,
    lat: &Lattice,
    run: &mut Run,
) -> Result<(Option<Band>, usize)> {
    let n = t.n;
    let k = lat.k;
    for ratio in COARSE_RATIOS {
        if settings.coarse_stages == 0 || n <= 2 * settings.coarse_stages {
            break;
        }
        let Some((mut guess, used)) = coarse_guess(problem, rows, settings, ratio)? else {
            continue;
        };
        for (g, s) in guess.iter_mut().zip(&lat.smax) {
            *g = g.min(*s);
        }
        (guess[0], guess[n]) = (lat.smax[0], lat.smax[n]);
        let top = peak(&guess);
        let w: Vec<Real> = (0..=n)
            .map(|i| {
                if i == 0 || i == n {
                    0.0
                } else {
                    COARSE_BAND * guess[i].max(COARSE_FLOOR * top)
                }
            })
            .collect();
        let pass = &mut run.pass;
        pass.set_levels(n, |i, out| band_levels(guess[i], w[i], k, lat.smax[i], out));
        pass.evaluate(t, lat.with_energy);
        if pass.sweep(t, lat.weights).is_none() {
            let sd = pass.trace(n);
            let spacing = w.iter().cloned().fold(0.0, Real::max) / k as Real / peak(&sd);
            run.passes
                .push(pass_record(t, &sd, settings, pass, spacing));
            return Ok((Some((sd, w)), used));
        }
    }
    Ok((None, 0))
}

/// The first pass on the envelope lattice, with one retry on a finer lattice: the profile and
/// the band half-widths for the refinements, or where no sequence of levels gets through.
fn first_pass(
    problem: &Problem,
    settings: &DpSettings,
    t: &Tables,
    lat: &Lattice,
    cap: &[Real],
    run: &mut Run,
) -> std::result::Result<Band, Infeasibility> {
    let n = t.n;
    let pts = t.rows.grid.points();
    let pass = &mut run.pass;
    let mut levels = settings.levels;
    let mut blocked = None;
    for attempt in 0..2 {
        if attempt == 1 {
            if settings.retry_factor <= 1 {
                break;
            }
            levels = settings.levels * settings.retry_factor;
        }
        pass.set_levels(n, |i, out| {
            first_levels(i, n, &lat.smax, &lat.env, levels, out)
        });
        pass.evaluate(t, lat.with_energy);
        blocked = pass.sweep(t, lat.weights);
        if blocked.is_none() {
            break;
        }
    }
    if let Some(g) = blocked {
        let constraint = if g == 0 {
            None
        } else {
            pass.culprit(t, g).map(|id| problem.row_name(id))
        };
        return Err(Infeasibility {
            s: pts[g],
            gridpoint: Some(g),
            message: format!(
                "no sequence of speed levels reaches s = {:.6} (gridpoint {g}) from the start within the limits ({levels} levels per gridpoint){}: the problem is infeasible, or the levels are too coarse (DpSettings::levels)",
                pts[g],
                binding_suffix(&constraint)
            ),
            constraint,
            cause: None,
        });
    }
    let sd = pass.trace(n);
    let env = &lat.env;
    let first_spacing = (0..=n)
        .map(|i| env[i].max(0.0).sqrt() / (levels - 1) as Real)
        .fold(0.0, Real::max);
    run.passes.push(pass_record(
        t,
        &sd,
        settings,
        pass,
        first_spacing / peak(&sd),
    ));
    let w: Vec<Real> = (0..=n)
        .map(|i| {
            if i == 0 || i == n {
                return 0.0;
            }
            let top = if env[i] > 0.0 { env[i] } else { cap[i] };
            settings.band * top.max(0.0).sqrt() / (levels - 1) as Real
        })
        .collect();
    Ok((sd, w))
}

/// Refinement passes on bands around the incumbent `sd` (half-widths `w`), shrinking a band
/// where the optimum stays inside it and widening it where the optimum reaches its edge. With
/// the time cost alone, each pass's profile is also finished by [`polish::polish`] (the
/// lattice goes on from its own profile: a band around a finished profile has no lattice path
/// above it) and the best finished profile is the result. Stops when the spacing reaches the
/// tolerance, when [`DpSettings::stalled_passes`] passes in a row lower the (finished) cost by
/// less than [`DpSettings::stall`] of it, or after the most passes.
fn refine(
    settings: &DpSettings,
    t: &Tables,
    lat: &Lattice,
    cap: &[Real],
    run: &mut Run,
    mut sd: Vec<Real>,
    mut w: Vec<Real>,
) -> Vec<Real> {
    let n = t.n;
    let (k, smax) = (lat.k, &lat.smax);
    let exact = settings.finish && settings.energy_weight == 0.0;
    let mut cost = run.pass.end_cost(n);
    // The best finished profile and its cost.
    let mut best: Option<(Real, Vec<Real>)> = None;
    let finish = |run: &mut Run, best: &mut Option<(Real, Vec<Real>)>, sd: &[Real], c| {
        if exact {
            run.polish_sweeps += finish_profile(t, cap, settings.time_weight, best, sd);
            best.as_ref().map_or(c, |(bc, _)| *bc)
        } else {
            c
        }
    };
    let mut value = finish(run, &mut best, &sd, cost);
    let mut stalled = 0;
    for _ in 0..settings.max_refinements {
        let spacing = w.iter().cloned().fold(0.0, Real::max) / k as Real / peak(&sd);
        if spacing <= settings.tolerance {
            break;
        }
        let pass = &mut run.pass;
        pass.set_levels(n, |i, out| band_levels(sd[i], w[i], k, smax[i], out));
        pass.evaluate(t, lat.with_energy);
        if pass.sweep(t, lat.weights).is_some() {
            break; // cannot happen: the incumbent is in the lattice
        }
        let next = pass.trace(n);
        let next_cost = pass.end_cost(n);
        if next_cost.is_nan() || next_cost > cost {
            break;
        }
        for i in 1..n {
            let (c, wi) = (sd[i], w[i]);
            let edge = wi * (1.0 - 1e-9);
            let at_top = next[i] >= c + edge && c + wi < smax[i];
            let at_bottom = next[i] <= c - edge && c - wi > 0.0;
            w[i] = if at_top || at_bottom {
                (wi / settings.shrink).min(smax[i])
            } else {
                wi * settings.shrink
            };
        }
        sd = next;
        cost = next_cost;
        let next_value = finish(run, &mut best, &sd, cost);
        stalled = if value - next_value <= settings.stall * next_value {
            stalled + 1
        } else {
            0
        };
        value = next_value;
        let shown = best.as_ref().map_or(&sd, |(_, p)| p);
        let record = pass_record(t, shown, settings, &run.pass, spacing);
        run.passes.push(record);
        if settings.stalled_passes > 0 && stalled >= settings.stalled_passes {
            break;
        }
    }
    match best {
        Some((_, p)) => p,
        None => sd,
    }
}

/// Finishes the lattice profile `sd` by [`polish::polish`] (from the larger of it and the best
/// finished profile where that is feasible, which it is where the feasible profiles are closed
/// under the maximum: a short finish, none where that is the best profile itself) and keeps the
/// result in `best` if it is cheaper there.
/// Returns the sweeps.
fn finish_profile(
    t: &Tables,
    cap: &[Real],
    time_weight: Real,
    best: &mut Option<(Real, Vec<Real>)>,
    sd: &[Real],
) -> usize {
    let mut p = sd.to_vec();
    let mut fixed = None;
    if let Some((_, b)) = best.as_ref() {
        let up: Vec<Real> = sd.iter().zip(b.iter()).map(|(a, b)| a.max(*b)).collect();
        if polish::feasible(t, &up) {
            p = up;
            fixed = Some(b.as_slice());
        }
    }
    let sweeps = polish::polish(t, cap, &mut p, fixed);
    let c = time_weight * polish::duration(t, &p);
    if best.as_ref().is_none_or(|(bc, _)| c < *bc) {
        *best = Some((c, p));
    }
    sweeps
}

/// One point of a time-energy trade-off.
#[derive(Clone, Debug)]
pub struct ParetoPoint {
    /// The energy weight `a2` (1/J) of this point.
    pub energy_weight: Real,
    /// The energy weight whose DP run produced the profile (see [`solve_dp_pareto`]).
    pub solved_with: Real,
    /// The result, with `cost` for this point's weights.
    pub result: DpResult,
}

/// The time-energy trade-off: one DP per energy weight `a2` in `energy_weights` (with
/// `settings.time_weight` as `a1`). The DP is exact only on its lattice, so a run may miss a
/// profile another run found that is better for its own weights; each point therefore takes
/// the profile of least `a1 T + a2 E` among all runs' profiles ([`ParetoPoint::solved_with`]
/// says which run). Over one common set of profiles the exchange argument holds exactly: as
/// `a2 / a1` grows, energy does not rise and time does not fall.
pub fn solve_dp_pareto(
    problem: &Problem,
    grid: &Grid,
    settings: &DpSettings,
    energy_weights: &[Real],
) -> Result<Vec<ParetoPoint>> {
    settings.validate()?;
    let rows = GridRows::build(problem, grid)?;
    let mut runs = Vec::with_capacity(energy_weights.len());
    for &a2 in energy_weights {
        let s = DpSettings {
            energy_weight: a2,
            ..settings.clone()
        };
        s.validate()?;
        let r = solve_dp_rows(problem, &rows, &s)?;
        if r.energy.is_none() && r.outcome.profile().is_some() {
            return Err(ToppError::Unsupported(
                "a Pareto front needs drive torques: the problem has no joint_torque constraint and no model".into(),
            ));
        }
        runs.push(r);
    }
    let a1 = settings.time_weight;
    let mut out = Vec::with_capacity(runs.len());
    for (k, &a2) in energy_weights.iter().enumerate() {
        let mut best = k;
        let value = |r: &DpResult| a1 * r.time + a2 * r.energy.unwrap_or(Real::INFINITY);
        for (j, r) in runs.iter().enumerate() {
            if r.outcome.profile().is_some() && value(r) < value(&runs[best]) {
                best = j;
            }
        }
        let mut result = runs[best].clone();
        if result.outcome.profile().is_some() {
            result.cost = value(&result);
        }
        out.push(ParetoPoint {
            energy_weight: a2,
            solved_with: energy_weights[best],
            result,
        });
    }
    Ok(out)
}

/// Half-width of the fine grid's first band around the coarse profile, relative to the speed.
const COARSE_BAND: Real = 0.05;
/// ... but at least `COARSE_BAND` times this fraction of the coarse profile's peak speed.
const COARSE_FLOOR: Real = 0.1;
/// Most fine stages per stage of the coarse grid the fine DP starts from, tried in turn until
/// a way leads through the band around the coarse profile (a_panda_va at N = 10000 from 64
/// stages: 1.6 % slower than RA after 40 passes; from 625: 1.6e-5; b2_panda_vat_tight needs
/// 2500).
const COARSE_RATIOS: [usize; 2] = [16, 4];
/// Refinement tolerance of the coarse DP (fixed, so that the fine run with a smaller tolerance
/// repeats the passes of one with a larger one and goes on).
const COARSE_TOLERANCE: Real = 1e-4;

/// The DP on a coarse sub-grid (about [`DpSettings::coarse_stages`] stages, keeping the path
/// corners) and its profile carried to the fine grid (`x` linear in `s` within a coarse stage,
/// which is its constant-acceleration motion), as path speeds; `None` when the coarse problem
/// has no solution. Also the coarse DP's passes.
fn coarse_guess(
    problem: &Problem,
    rows: &GridRows,
    settings: &DpSettings,
    ratio: usize,
) -> Result<Option<(Vec<Real>, usize)>> {
    let pts = rows.grid.points();
    let n = pts.len() - 1;
    // At most `ratio` fine stages per coarse one: from much coarser grids the +-5 % band can
    // miss the fine grid's feasible speeds, and the fine DP falls back to the envelope lattice.
    // The coarse DP cascades the same way.
    let nc = settings.coarse_stages.max(n.div_ceil(ratio));
    let mut idx: Vec<usize> = (0..=nc)
        .map(|j| ((j * n) as Real / nc as Real).round() as usize)
        .collect();
    idx.extend(rows.corners.iter().copied());
    idx.sort_unstable();
    idx.dedup();
    let grid = Grid::from_points(idx.iter().map(|&i| pts[i]).collect())?;
    let coarse_rows = GridRows::build(problem, &grid)?;
    let coarse = DpSettings {
        tolerance: COARSE_TOLERANCE,
        ..settings.clone()
    };
    let r = solve_dp_rows(problem, &coarse_rows, &coarse)?;
    let Some(p) = r.outcome.profile() else {
        return Ok(None);
    };
    let mut out = vec![0.0; n + 1];
    for (j, w) in idx.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        for i in a..=b {
            let f = (pts[i] - pts[a]) / (pts[b] - pts[a]);
            out[i] = (p.x[j] + f * (p.x[j + 1] - p.x[j])).max(0.0).sqrt();
        }
    }
    Ok(Some((out, r.passes.len())))
}

fn binding_suffix(constraint: &Option<String>) -> String {
    constraint
        .as_ref()
        .map(|c| format!("; binding: {c}"))
        .unwrap_or_default()
}

/// The boundary speeds must be admissible nodes.
fn check_boundaries(t: &Tables, x0: Real, xn: Real) -> Option<Infeasibility> {
    let n = t.n;
    let pts = t.rows.grid.points();
    let problem = t.problem;
    let name = |id: Option<RowId>| id.map(|id| problem.row_name(id));
    let rows_of = |e: crate::rows::Inadmissible| match e {
        crate::rows::Inadmissible::Acceleration { lo_row, hi_row } => lo_row.or(hi_row),
        crate::rows::Inadmissible::Speed { row } => row,
    };
    let start = if !t.in_speed_bounds(0, x0) {
        Some(t.rows.x_hi_row[0])
    } else {
        t.start_rows(0).bounds(x0).err().map(rows_of)
    };
    if let Some(row) = start {
        let constraint = name(row);
        return Some(Infeasibility {
            s: pts[0],
            gridpoint: Some(0),
            message: format!(
                "the start speed sd_start = {} is not admissible at s = {} (gridpoint 0; the speed bound there is sdot <= {:.6}){}",
                problem.sd_start,
                pts[0],
                t.rows.x_hi[0].max(0.0).sqrt(),
                binding_suffix(&constraint)
            ),
            constraint,
            cause: None,
        });
    }
    let end = if !t.in_speed_bounds(n, xn) {
        Some(t.rows.x_hi_row[n])
    } else if t.me > 0 {
        t.end_rows(n).bounds(xn).err().map(rows_of)
    } else {
        None
    };
    if let Some(row) = end {
        let constraint = name(row);
        return Some(Infeasibility {
            s: pts[n],
            gridpoint: Some(n),
            message: format!(
                "the end speed sd_end = {} is not admissible at s = {} (gridpoint {n}; the speed bound there is sdot <= {:.6}){}",
                problem.sd_end,
                pts[n],
                t.rows.x_hi[n].max(0.0).sqrt(),
                binding_suffix(&constraint)
            ),
            constraint,
            cause: None,
        });
    }
    None
}

/// The first pass's level envelope (in `x`): the cap, lowered by the maximum-acceleration arc
/// from the start and the maximum-deceleration arc into the end (both restart at zero-speed
/// points, where the cap is 0).
fn envelope(t: &Tables, cap: &[Real], samples: usize) -> Vec<Real> {
    let n = t.n;
    let mut fwd = cap.to_vec();
    for i in 0..n.saturating_sub(1) {
        let top = if i == 0 { cap[0] } else { fwd[i] };
        fwd[i + 1] = match t.accelerate(i, top, if i == 0 { 1 } else { samples }) {
            Some(x) => x.min(cap[i + 1]),
            None => cap[i + 1],
        };
    }
    let mut bwd = cap.to_vec();
    for i in (1..n).rev() {
        bwd[i] = t
            .decelerate(i, bwd[i + 1], cap[i], samples)
            .unwrap_or(cap[i]);
    }
    (0..=n)
        .map(|i| cap[i].min(fwd[i]).min(bwd[i]).max(0.0))
        .collect()
}

/// First-pass levels of gridpoint `i`: from 0 to the envelope, clustered towards it.
fn first_levels(
    i: usize,
    n: usize,
    smax: &[Real],
    env: &[Real],
    levels: usize,
    out: &mut Vec<Real>,
) {
    if i == 0 || i == n {
        out.push(smax[i]);
        return;
    }
    let top = env[i].max(0.0).sqrt();
    if top <= 0.0 {
        out.push(0.0);
        return;
    }
    let l = (levels - 1) as Real;
    out.extend((0..levels).map(|k| {
        let f = (levels - 1 - k) as Real / l;
        top * (1.0 - f * f)
    }));
}

/// Band levels around `c` (half-width `w`, `2k + 1` lattice points), clipped to `[0, smax]`
/// with 0 and `smax` added where the band reaches them.
fn band_levels(c: Real, w: Real, k: usize, smax: Real, out: &mut Vec<Real>) {
    if w <= 0.0 {
        out.push(c);
        return;
    }
    let h = w / k as Real;
    let start = out.len();
    let push = |out: &mut Vec<Real>, v: Real| {
        if v >= 0.0 && v <= smax && (out.len() == start || v > out[out.len() - 1]) {
            out.push(v);
        }
    };
    if c - w < 0.0 {
        push(out, 0.0);
    }
    let k = k as i64;
    for j in -k..=k {
        push(out, if j == 0 { c } else { c + j as Real * h });
    }
    if c + w > smax {
        push(out, smax);
    }
}

/// The stage times and energies of a profile (path speeds `sd`, length N + 1).
fn evaluate(t: &Tables, sd: &[Real], measure: EnergyMeasure) -> (Vec<Real>, Option<Vec<Real>>) {
    let n = t.n;
    let times = (0..n)
        .map(|i| {
            let v = sd[i] + sd[i + 1];
            if v > 0.0 {
                2.0 * t.delta[i] / v
            } else {
                Real::INFINITY
            }
        })
        .collect();
    let energy = t.energy.as_ref().map(|e| {
        let nt = e.nt;
        (0..n)
            .map(|i| {
                let (xa, xb) = (sd[i] * sd[i], sd[i + 1] * sd[i + 1]);
                let u = (xb - xa) / (2.0 * t.delta[i]);
                (0..nt)
                    .map(|k| {
                        let (j, jn) = (i * nt + k, (i + 1) * nt + k);
                        let ts = e.s_a[j] * u + e.s_b[j] * xa + e.s_c[j] + e.s_v[j] * sd[i];
                        let te = e.e_a[jn] * u + e.e_b[jn] * xb + e.e_c[jn] + e.e_v[jn] * sd[i + 1];
                        let work = 0.5 * (ts + te) * e.dq[j];
                        match measure {
                            EnergyMeasure::AbsoluteWork => work.abs(),
                            EnergyMeasure::PositiveWork => work.max(0.0),
                        }
                    })
                    .sum()
            })
            .collect()
    });
    (times, energy)
}

fn pass_record(
    t: &Tables,
    sd: &[Real],
    settings: &DpSettings,
    pass: &Pass,
    spacing: Real,
) -> DpPass {
    let (times, energy) = evaluate(t, sd, settings.energy);
    let time: Real = times.iter().sum();
    let energy = energy.map(|e| e.iter().sum::<Real>());
    DpPass {
        cost: settings.time_weight * time + settings.energy_weight * energy.unwrap_or(0.0),
        time,
        energy,
        levels: pass.max_levels(),
        spacing,
    }
}

/// Which side of the admissible interval a stage's binding limit is on.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Side {
    Accelerating,
    Braking,
    Velocity,
    Free,
}

/// The profile and the result from the final path speeds.
fn finish(
    t: &Tables,
    sd: &[Real],
    settings: &DpSettings,
    passes: Vec<DpPass>,
    torques_from_model: bool,
) -> DpResult {
    let n = t.n;
    let rows = t.rows;
    let x: Vec<Real> = sd.iter().map(|s| s * s).collect();
    let u: Vec<Real> = (0..n)
        .map(|i| (x[i + 1] - x[i]) / (2.0 * t.delta[i]))
        .collect();
    let mut binding = Vec::with_capacity(n);
    let mut sides = Vec::with_capacity(n);
    for i in 0..n {
        let mut best: Option<(Real, Binding, Side)> = None;
        let mut consider = |slack: Real, b: Binding, side: Side| {
            if slack.is_finite() && best.is_none_or(|(s, _, _)| slack < s) {
                best = Some((slack, b, side));
            }
        };
        let mut intervals = Vec::with_capacity(2);
        if let Ok(b) = t.start_rows(i).bounds(x[i]) {
            intervals.push(b);
        }
        if t.me > 0
            && let Ok(b) = t.end_rows(i + 1).bounds(x[i + 1])
        {
            intervals.push(b);
        }
        for b in &intervals {
            let width = (b.hi - b.lo)
                .abs()
                .max(1e-12 * b.hi.abs().max(b.lo.abs()).max(1.0));
            if let Some(id) = b.hi_row {
                consider(
                    (b.hi - u[i]) / width,
                    Binding::Row { id },
                    Side::Accelerating,
                );
            }
            if let Some(id) = b.lo_row {
                consider((u[i] - b.lo) / width, Binding::Row { id }, Side::Braking);
            }
        }
        for g in [i, i + 1] {
            if let Some(id) = rows.x_hi_row[g]
                && rows.x_hi[g] > 0.0
            {
                consider(
                    (rows.x_hi[g] - x[g]) / rows.x_hi[g],
                    Binding::Velocity { id },
                    Side::Velocity,
                );
            }
        }
        match best {
            Some((slack, b, side)) if slack <= settings.binding_tolerance => {
                binding.push(b);
                sides.push(side);
            }
            _ => {
                binding.push(Binding::None);
                sides.push(Side::Free);
            }
        }
    }
    let pts = rows.grid.points();
    let mut switch_points = Vec::new();
    for i in 1..n {
        let kind = match (sides[i - 1], sides[i]) {
            (Side::Accelerating, Side::Braking) => Some(SwitchKind::AccelToDecel),
            (Side::Braking, Side::Accelerating) => Some(SwitchKind::Tangent),
            (p, Side::Velocity) if p != Side::Velocity => Some(SwitchKind::VelocityLimit),
            _ => None,
        };
        if let Some(kind) = kind {
            switch_points.push(SwitchPoint { s: pts[i], kind });
        }
    }
    let (stage_time, stage_energy) = evaluate(t, sd, settings.energy);
    let time: Real = stage_time.iter().sum();
    let energy = stage_energy.as_ref().map(|e| e.iter().sum::<Real>());
    let cost = settings.time_weight * time + settings.energy_weight * energy.unwrap_or(0.0);
    let profile = Profile {
        method: Method::Dp,
        grid: pts.to_vec(),
        x,
        u,
        switch_points,
        binding,
        controllable_sets: Vec::new(),
    };
    DpResult {
        outcome: Outcome::Solved(profile),
        cost,
        time,
        energy,
        stage_time,
        stage_energy: stage_energy.unwrap_or_default(),
        passes,
        torques_from_model,
        coarse_passes: 0,
        polish_sweeps: 0,
    }
}
