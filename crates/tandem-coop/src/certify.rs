//! Certified planning of cooperating arms: plans whose motion holds every limit between the
//! gridpoints too, as `tandem_topp::certify` does for one arm. The plan in time is checked
//! densely ([`crate::check`]: every arm's joint speeds and accelerations, its torques and the
//! internal forces under the most interior grasp forces at each checked state); where a limit
//! is exceeded in a stage by more than the tolerance, that limit ([`LimitId`]: an arm's joint,
//! or an internal-force component) is tightened there by the measured excess (times
//! `CertifySettings::margin`, doubled each time it did not at least halve the excess) and the
//! system is planned again, until the check passes.
//!
//! The tightening is a [`Tightening`] the system carries ([`CoopSystem::tightening`]):
//! [`crate::rows::build_rows`] shrinks each row's bounds by the fraction of the limit it gives
//! at `s` (a joint speed by that fraction, so its bound on `x = sdot^2` by its square). The
//! planners see it wherever they evaluate rows; the checker always checks the system's own
//! limits. The windows are the single-arm ones ([`Window::for_stage`]): at a grid planner's
//! gridpoints (both ends of the stage: the cooperative rows are collocated, so the start
//! bounds the stage's `u` and the end the next stage's), tapered over the neighbouring
//! integration steps for NI. Grids are not refined (the cooperative planners plan on uniform
//! grids).

use crate::Real;
use crate::check::{arm_joints, checker_limits, force_limits, trajectory};
use crate::error::{CoopError, Result};
use crate::plan::{CoopMethod, CoopPlan, PlanSettings, plan_with};
use crate::rows::{LimitId, PointRows};
use crate::system::CoopSystem;
use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;
use tandem_topp::certify::{Certification, CertifySettings, Window, Windows};
use tandem_topp::checker::{
    CheckReport, CheckSettings, LimitKind, Limits, check_trajectory_by_stage,
};
use tandem_topp::trajectory::Trajectory;

/// Limits of a cooperative system tightened on intervals of `s`, as fractions of each limit.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tightening {
    by_limit: HashMap<LimitId, Windows>,
}

impl Tightening {
    /// The tightenings of each limit.
    pub fn new(by_limit: HashMap<LimitId, Vec<Window>>) -> Self {
        Self {
            by_limit: by_limit
                .into_iter()
                .map(|(id, w)| (id, Windows::new(w)))
                .collect(),
        }
    }

    /// The fraction of limit `id` taken off at `s` (0 where not tightened).
    pub fn at(&self, s: Real, id: LimitId) -> Real {
        self.by_limit.get(&id).map_or(0.0, |w| w.at(s))
    }

    /// Shrinks the bounds of `rows` (built at `rows.s`) by their limits' tightening there, in
    /// the checker's units (a fraction of the bound's magnitude, or of the other bound's when
    /// it is zero).
    pub(crate) fn apply(&self, rows: &mut PointRows) {
        let s = rows.s;
        for r in &mut rows.rows {
            let d = self.at(s, r.id);
            if d <= 0.0 {
                continue;
            }
            let (lo, hi) = (r.lo, r.hi);
            if hi.is_finite() {
                r.hi = hi - d * scale(hi, lo);
            }
            if lo.is_finite() {
                r.lo = lo + d * scale(lo, hi);
            }
            if r.lo > r.hi {
                let mid = 0.5 * (lo + hi);
                (r.lo, r.hi) = (mid, mid);
            }
        }
    }
}

/// The magnitude a bound's excess is measured in: its own, else the other bound's, else 1
/// (as the checker normalizes).
fn scale(own: Real, other: Real) -> Real {
    [own.abs(), other.abs()]
        .into_iter()
        .find(|v| v.is_finite() && *v > 0.0)
        .unwrap_or(1.0)
}

/// A plan through [`certify`]: the plan, its motion in time and the dense check of that.
#[derive(Clone)]
pub struct CertifiedPlan {
    /// The returned plan (certified, or the last the repair reached, or the planner's own).
    pub plan: CoopPlan,
    /// Its motion in time (None when infeasible).
    pub trajectory: Option<Trajectory>,
    /// The dense check of `trajectory` against the system's own limits.
    pub report: Option<CheckReport>,
    /// What the repair did (None when infeasible).
    pub certification: Option<Certification>,
    /// The system the returned plan was planned on (the tightened one when repaired): its
    /// gridpoint report and motion are the plan's.
    pub planned_on: CoopSystem,
}

/// Which limit a checked row is: an arm's joint speed, acceleration or torque, or an
/// internal-force row (in the order [`crate::check`] lists them).
struct RowMap {
    arm_joints: Vec<Range<usize>>,
    force_ids: Vec<LimitId>,
}

impl RowMap {
    fn new(sys: &CoopSystem, shares: bool) -> Result<Self> {
        Ok(Self {
            arm_joints: arm_joints(sys),
            force_ids: force_limits(sys, shares)?,
        })
    }

    fn limit(&self, limits: &Limits, e: usize, row: usize) -> Option<LimitId> {
        let (kind, joint, _) = limits.row_target(e, row);
        if kind == LimitKind::GraspForce {
            return self.force_ids.get(row).copied();
        }
        let j = joint?;
        let arm = self.arm_joints.iter().position(|r| r.contains(&j))?;
        let joint = j - self.arm_joints[arm].start;
        match kind {
            LimitKind::Velocity => Some(LimitId::JointVelocity { arm, joint }),
            LimitKind::Acceleration => Some(LimitId::JointAcceleration { arm, joint }),
            LimitKind::Torque => Some(LimitId::Torque { arm, joint }),
            _ => None,
        }
    }
}

/// A stage by the bit patterns of its ends (the fine grid of NI changes between rounds).
type StageKey = (u64, u64);

/// Checks `first`, a plan of `sys` with `method` and `settings`, densely at `check` and, with
/// `certify` enabled, repairs and replans until every limit holds between the gridpoints
/// (see the module docs). Off: the plan as it is, checked, and the certification says so. An
/// infeasible first plan is returned as it is. Errors: bad settings, a plan that cannot be
/// timed or checked.
pub fn certify(
    sys: &CoopSystem,
    method: CoopMethod,
    settings: &PlanSettings,
    check: &CheckSettings,
    certify: &CertifySettings,
    first: CoopPlan,
) -> Result<CertifiedPlan> {
    certify
        .validate()
        .map_err(|e| CoopError::Unsupported(e.to_string()))?;
    let engine = first.engine;
    let limits = checker_limits(sys, engine)?;
    let checked = |on: &CoopSystem, plan: &CoopPlan| -> Result<Option<Checked>> {
        let Some(traj) = trajectory(on, plan)? else {
            return Ok(None);
        };
        let (report, excess) = check_trajectory_by_stage(&traj, &limits, check)?;
        let excess = excess
            .into_iter()
            .filter(|x| x.violation > check.tolerance)
            .map(|x| (x.stage, x.limit, x.row, x.violation))
            .collect();
        Ok(Some(Checked {
            trajectory: traj,
            report,
            excess,
        }))
    };
    let Some(start) = checked(sys, &first)? else {
        return Ok(CertifiedPlan {
            plan: first,
            trajectory: None,
            report: None,
            certification: None,
            planned_on: sys.clone(),
        });
    };
    let tol = check.tolerance;
    let uncertified_duration = first.duration;
    let uncertified_violation = start.report.max_violation.max();
    let map = RowMap::new(sys, crate::oracle::check_engine(sys, engine)?)?;
    let mut best = (first, start, sys.clone());
    let mut rounds = 0;
    let mut tightenings: HashMap<(LimitId, StageKey), Real> = HashMap::new();
    let mut last: HashMap<(LimitId, StageKey), Real> = HashMap::new();
    let mut boost: HashMap<(LimitId, StageKey), i32> = HashMap::new();
    let mut stopped = None;
    while certify.enabled && !best.1.report.ok {
        let planned = best.1.report.max_violation.max_planned();
        if planned <= tol {
            stopped = Some(
                "the check fails beyond the planned limits (joint ranges or boundary speeds, which the path and the problem fix)"
                    .to_string(),
            );
            break;
        }
        if rounds == certify.max_rounds {
            stopped = Some(format!(
                "{rounds} rounds left a violation of {planned:.3e} (tolerance {tol:.1e})"
            ));
            break;
        }
        let grid = best.1.trajectory.grid().to_vec();
        let mut now = HashMap::new();
        let mut saturated = false;
        for &(stage, e, row, violation) in &best.1.excess {
            let Some(id) = map.limit(&limits, e, row) else {
                continue;
            };
            let key = (id, (grid[stage].to_bits(), grid[stage + 1].to_bits()));
            let v = now.entry(key).or_insert(0.0);
            *v = violation.max(*v);
        }
        for (&key, &violation) in &now {
            // Tightened before and not even halved: the step doubles.
            if last.get(&key).is_some_and(|&v| violation > 0.5 * v) {
                *boost.entry(key).or_insert(0) += 1;
            }
            let times = boost.get(&key).copied().unwrap_or(0).min(20);
            let d = tightenings.entry(key).or_insert(0.0);
            let want = *d + certify.margin * violation * Real::powi(2.0, times) + tol;
            saturated |= want > certify.max_tightening;
            *d = want.min(certify.max_tightening);
        }
        last = now;
        rounds += 1;
        let tight = tightened(sys, method, &tightenings, &grid);
        let next = plan_with(&tight, method, engine, settings)?;
        let Some(next_check) = checked(&tight, &next)? else {
            stopped = Some(format!(
                "tightening the limits by the measured excess left no plan (round {rounds}); the plan returned is the last one found"
            ));
            break;
        };
        best = (next, next_check, tight);
        if saturated && !best.1.report.ok {
            stopped = Some(format!(
                "a limit was tightened by {:.0} % of itself without holding between the gridpoints",
                100.0 * certify.max_tightening
            ));
            break;
        }
    }
    let (plan, done, planned_on) = best;
    let mut stages: Vec<StageKey> = tightenings.keys().map(|k| k.1).collect();
    stages.sort_unstable();
    stages.dedup();
    let certification = Certification {
        certified: done.report.ok,
        enabled: certify.enabled,
        rounds,
        gridpoints_added: 0,
        tightened_stages: stages.len(),
        uncertified_duration,
        duration: plan.duration,
        price_percent: 100.0 * (plan.duration / uncertified_duration - 1.0),
        uncertified_violation: Some(uncertified_violation),
        violation: done.report.max_violation.max(),
        tolerance: tol,
        stopped: if done.report.ok { None } else { stopped },
    };
    Ok(CertifiedPlan {
        plan,
        trajectory: Some(done.trajectory),
        report: Some(done.report),
        certification: Some(certification),
        planned_on,
    })
}

/// A plan's motion, its check and the rows it exceeds: `(stage, limit, row, violation)`.
struct Checked {
    trajectory: Trajectory,
    report: CheckReport,
    excess: Vec<(usize, usize, usize, Real)>,
}

/// `sys` with the tightenings (keys: limit, stage of `grid`) as its [`Tightening`].
fn tightened(
    sys: &CoopSystem,
    method: CoopMethod,
    tightenings: &HashMap<(LimitId, StageKey), Real>,
    grid: &[Real],
) -> CoopSystem {
    let mut windows: HashMap<LimitId, Vec<Window>> = HashMap::new();
    for (&(id, (a, b)), &delta) in tightenings {
        windows.entry(id).or_default().extend(Window::for_stage(
            grid,
            (Real::from_bits(a), Real::from_bits(b)),
            delta,
            method.is_ni(),
            true,
            false,
        ));
    }
    let mut out = sys.clone();
    out.tightening = Some(Arc::new(Tightening::new(windows)));
    out
}
