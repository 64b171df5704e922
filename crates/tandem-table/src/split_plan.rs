//! Planning the motion of one split: the DP of `tandem-topp` with cost `a1 T + a2 E`, the
//! exact time optimum (RA or NI) as a cross-check, the joint histories of a plan, and the
//! plan in time with its check ([`CheckedMotion`]).

use crate::Real;
use crate::error::{Result, TableError};
use crate::split::DeviceMotion;
use crate::system::{RobotTable, SystemProblem};
use serde::Serialize;
use std::fmt;
use std::sync::Arc;
use tandem_topp::certify::{Certification, CertifySettings, certify};
use tandem_topp::checker::{CheckReport, CheckSettings};
use tandem_topp::planners::dp::{DpResult, DpSettings, solve_dp_rows};
use tandem_topp::planners::ni::{NiSettings, solve_ni};
use tandem_topp::planners::{RaSettings, solve_ra_rows};
use tandem_topp::trajectory::{Parameterization, Trajectory, TrajectoryOptions};
use tandem_topp::{Grid, GridRows, Method, Outcome, Problem, Profile, RowId};

/// Settings of the planning of one motion.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanSettings {
    /// Stages of the planner's uniform grid in `s` (the path's breakpoints are added as
    /// gridpoints). Default 30 (the paper's stages, about 1.5 cm apart on its 0.42 m paths).
    pub stages: usize,
    /// The DP planner's settings: `time_weight` (a1, 1/s), `energy_weight` (a2, 1/J), energy
    /// measure, levels and refinement. The torque source is set by the system (the drive
    /// torques of both devices). Default: `DpSettings::default()` (time-optimal).
    pub dp: DpSettings,
}

impl Default for PlanSettings {
    fn default() -> Self {
        Self {
            stages: 30,
            dp: DpSettings::default(),
        }
    }
}

impl PlanSettings {
    /// Checks every field; the error names it.
    pub fn validate(&self) -> Result<()> {
        tandem_topp::check_stage_count(self.stages).map_err(|reason| TableError::BadValue {
            what: "planner.gridpoints".into(),
            value: self.stages as Real,
            reason,
        })?;
        self.dp.validate()?;
        Ok(())
    }

    /// The DP settings with the system's torque source.
    fn dp_for(&self, sp: &SystemProblem) -> DpSettings {
        DpSettings {
            torques: sp.torques.clone(),
            ..self.dp.clone()
        }
    }
}

/// What became of one split.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum SplitStatus {
    /// Planned: duration and energy are known.
    Solved,
    /// No plan exists: the robot's share leaves its workspace (or meets a singularity), or
    /// the limits cannot be met (the message says which).
    Infeasible,
    /// The planner failed on this split for another reason (the message says why).
    Error,
}

/// The result of one split, as the search reports it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SplitOutcome {
    /// Robot's share of the x motion (the mean over the knots for a varying split).
    pub a: Real,
    /// Robot's share of the y motion (the mean for a varying split).
    pub b: Real,
    /// Solved, infeasible or error.
    pub status: SplitStatus,
    /// Travel time (s), when solved.
    pub duration: Option<Real>,
    /// Energy `sum |tau dq|` of both devices' drives (J), when solved.
    pub energy: Option<Real>,
    /// `a1 * duration + a2 * energy`, when solved.
    pub cost: Option<Real>,
    /// Why not solved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
}

impl SplitOutcome {
    /// The cost, infinite when not solved (for comparisons).
    pub fn cost_or_inf(&self) -> Real {
        self.cost.unwrap_or(Real::INFINITY)
    }

    /// Whether solved.
    pub fn is_solved(&self) -> bool {
        self.status == SplitStatus::Solved
    }

    fn failed(a: Real, b: Real, status: SplitStatus, message: String) -> Self {
        Self {
            a,
            b,
            status,
            duration: None,
            energy: None,
            cost: None,
            message: Some(message),
        }
    }
}

/// A planned motion with everything needed to look inside it.
#[derive(Clone)]
pub struct Plan {
    /// The summary.
    pub outcome: SplitOutcome,
    /// The problem (None when the robot cannot follow its share).
    pub system: Option<SystemProblem>,
    /// The constraint rows on the grid (None when the problem could not be built).
    pub rows: Option<GridRows>,
    /// The DP's result (None when it did not run).
    pub dp: Option<DpResult>,
}

impl Plan {
    /// The profile, when solved.
    pub fn profile(&self) -> Option<&Profile> {
        self.dp.as_ref().and_then(|d| d.outcome.profile())
    }
}

/// A solved plan as a trajectory in time of all system joints (robot joints, then the
/// table's axes), with the independent checker's verdict on it at and between the
/// gridpoints (each device's joint speeds and drive torques, recomputed with its model).
/// Certified (see `tandem_topp::certify`) when asked: the DP replans with the limits
/// tightened where the check found them exceeded between the gridpoints.
#[derive(Clone)]
pub struct CheckedMotion {
    /// The DP's profile (the certified one when certified).
    pub profile: Profile,
    /// The binding limit of each stage (`robot.joint_torque[shoulder]`, ...).
    pub binding: Vec<String>,
    /// The trajectory (shared: reports are cloned).
    pub trajectory: Arc<Trajectory>,
    /// The check.
    pub check: CheckReport,
    /// What certification did (None: the plan was not planned again).
    pub certification: Option<Certification>,
}

impl fmt::Debug for CheckedMotion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("CheckedMotion")
            .field("duration", &self.trajectory.duration())
            .field("check.ok", &self.check.ok)
            .finish()
    }
}

impl PartialEq for CheckedMotion {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.trajectory, &other.trajectory) && self.check == other.check
    }
}

impl Plan {
    /// The solved plan in time, checked against `system`'s limits at `check`, and certified
    /// by `certify` (the DP of `settings` replans with the limits tightened where they are
    /// exceeded between the gridpoints, until the dense check passes; off: the DP's plan as
    /// it is). None when not solved.
    pub fn checked(
        &self,
        system: &RobotTable,
        settings: &PlanSettings,
        check: &CheckSettings,
        certify_settings: &CertifySettings,
    ) -> Result<Option<CheckedMotion>> {
        let (Some(sp), Some(rows), Some(dp)) = (&self.system, &self.rows, &self.dp) else {
            return Ok(None);
        };
        if dp.outcome.profile().is_none() {
            return Ok(None);
        }
        let options = TrajectoryOptions {
            parameterization: Parameterization::ConstantAcceleration,
            friction: system.limits().friction,
        };
        let dp_settings = settings.dp_for(sp);
        let replan = |problem: &Problem, grid: &Grid| -> tandem_topp::Result<Outcome> {
            let rows = GridRows::build(problem, grid)?;
            Ok(solve_dp_rows(problem, &rows, &dp_settings)?.outcome)
        };
        let certified = certify(
            &sp.problem,
            &rows.grid,
            Method::Dp,
            &system.checker_limits()?,
            check,
            &options,
            certify_settings,
            dp.outcome.clone(),
            replan,
        )?;
        let (Some(profile), Some(trajectory), Some(check)) = (
            certified.outcome.profile(),
            certified.trajectory,
            certified.report,
        ) else {
            return Ok(None);
        };
        Ok(Some(CheckedMotion {
            profile: profile.clone(),
            binding: profile.binding_names(&sp.problem),
            trajectory: Arc::new(trajectory),
            check,
            certification: certified.certification,
        }))
    }
}

/// The grid of a motion: `stages` uniform stages plus the motion's breakpoints.
pub fn motion_grid(motion: &DeviceMotion, stages: usize) -> Result<Grid> {
    let mut extra = motion.robot.breakpoints();
    extra.extend(motion.table.breakpoints());
    Ok(Grid::uniform((0.0, 1.0), stages)?.with_points(&extra)?)
}

/// Plans `motion` of `system` by DP. `(a, b)` label the outcome. Bad settings are an `Err`; a
/// split the robot cannot follow, or whose limits cannot be met, is an `Ok` plan whose status
/// says so.
pub fn plan_motion(
    system: &RobotTable,
    motion: &DeviceMotion,
    settings: &PlanSettings,
    (a, b): (Real, Real),
) -> Result<Plan> {
    settings.validate()?;
    let grid = motion_grid(motion, settings.stages)?;
    let sp = match system.problem(motion, grid.points())? {
        Ok(sp) => sp,
        Err(u) => {
            return Ok(Plan {
                outcome: SplitOutcome::failed(
                    a,
                    b,
                    SplitStatus::Infeasible,
                    format!("the robot cannot follow its share: {}", u.message),
                ),
                system: None,
                rows: None,
                dp: None,
            });
        }
    };
    let rows = match GridRows::build(&sp.problem, &grid) {
        Ok(r) => r,
        Err(e) => {
            return Ok(Plan {
                outcome: SplitOutcome::failed(a, b, SplitStatus::Error, e.to_string()),
                system: Some(sp),
                rows: None,
                dp: None,
            });
        }
    };
    let dp = match solve_dp_rows(&sp.problem, &rows, &settings.dp_for(&sp)) {
        Ok(r) => r,
        Err(e) => {
            return Ok(Plan {
                outcome: SplitOutcome::failed(a, b, SplitStatus::Error, e.to_string()),
                system: Some(sp),
                rows: Some(rows),
                dp: None,
            });
        }
    };
    let outcome = match &dp.outcome {
        Outcome::Solved(_) => SplitOutcome {
            a,
            b,
            status: SplitStatus::Solved,
            duration: Some(dp.time),
            energy: dp.energy,
            cost: Some(dp.cost),
            message: None,
        },
        Outcome::Infeasible(inf) => {
            SplitOutcome::failed(a, b, SplitStatus::Infeasible, inf.message.clone())
        }
    };
    Ok(Plan {
        outcome,
        system: Some(sp),
        rows: Some(rows),
        dp: Some(dp),
    })
}

/// The exact time optimum of a motion, for the cross-check of the DP.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimeOptimum {
    /// `"ra"` (reachability analysis, exact for the discretized problem, constant limits and no
    /// viscous friction) or `"ni"` (phase-plane integration of the continuous problem, for
    /// speed-dependent rows).
    pub method: String,
    /// Its travel time (s), when solved.
    pub duration: Option<Real>,
    /// Why not solved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
}

/// The time optimum of `motion` on the same grid as [`plan_motion`]: RA when no row depends on
/// the path speed, else NI (its default settings: at least 4000 integration steps).
pub fn time_optimum(
    system: &RobotTable,
    motion: &DeviceMotion,
    stages: usize,
) -> Result<TimeOptimum> {
    let grid = motion_grid(motion, stages)?;
    let sp = match system.problem(motion, grid.points())? {
        Ok(sp) => sp,
        Err(u) => {
            return Ok(TimeOptimum {
                method: "none".into(),
                duration: None,
                message: Some(u.message),
            });
        }
    };
    let (method, outcome) = if sp.problem.is_speed_dependent() {
        ("ni", solve_ni(&sp.problem, &grid, &NiSettings::default())?)
    } else {
        let rows = GridRows::build(&sp.problem, &grid)?;
        (
            "ra",
            solve_ra_rows(&sp.problem, &rows, &RaSettings::default())?.outcome,
        )
    };
    Ok(match outcome {
        Outcome::Solved(p) => TimeOptimum {
            method: method.into(),
            duration: Some(p.duration()),
            message: None,
        },
        Outcome::Infeasible(inf) => TimeOptimum {
            method: method.into(),
            duration: None,
            message: Some(inf.message),
        },
    })
}

/// Time histories of a plan at its gridpoints (the paper's Figures 7 to 9): path speed, joint
/// speeds and drive torques with their limits, for every system joint (robot joints first,
/// then the table's axes).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Histories {
    /// System joint names (`robot.yaw`, ..., `table.x`, `table.y`).
    pub joints: Vec<String>,
    /// Times of the gridpoints (s, length N + 1).
    pub t: Vec<Real>,
    /// Gridpoints (length N + 1).
    pub s: Vec<Real>,
    /// Path speed `sdot` (1/s, length N + 1).
    pub sdot: Vec<Real>,
    /// Joint speeds `q' sdot` (rad/s or m/s), per joint, length N + 1 each.
    pub speed: Vec<Vec<Real>>,
    /// Joint speed limits (rad/s or m/s), per joint (infinite when none).
    pub speed_limit: Vec<Real>,
    /// Times of the torque samples: each stage's start and end (length 2 N).
    pub torque_t: Vec<Real>,
    /// Drive torques (N m or N, friction included when it is), per joint, at each stage's start
    /// `(u_i, x_i)` and end `(u_i, x_(i+1))`, length 2 N each.
    pub torque: Vec<Vec<Real>>,
    /// The torque limits at those samples (at the joint's speed there), lower and upper.
    pub torque_lower: Vec<Vec<Real>>,
    /// See [`Histories::torque_lower`].
    pub torque_upper: Vec<Vec<Real>>,
}

impl Histories {
    /// Largest `|speed| / limit` of joint `j` over the plan (0 without a limit).
    pub fn speed_utilization(&self, j: usize) -> Real {
        let lim = self.speed_limit[j];
        if !lim.is_finite() || lim <= 0.0 {
            return 0.0;
        }
        self.speed[j].iter().fold(0.0, |m: Real, v| m.max(v.abs())) / lim
    }

    /// Largest `tau / upper` or `tau / lower` of joint `j` (the torque's use of its limit).
    pub fn torque_utilization(&self, j: usize) -> Real {
        let mut m: Real = 0.0;
        for k in 0..self.torque[j].len() {
            let t = self.torque[j][k];
            let (lo, hi) = (self.torque_lower[j][k], self.torque_upper[j][k]);
            if t > 0.0 && hi.is_finite() && hi > 0.0 {
                m = m.max(t / hi);
            } else if t < 0.0 && lo.is_finite() && lo < 0.0 {
                m = m.max(t / lo);
            }
        }
        m
    }
}

/// The histories of a solved plan, or `None`.
pub fn histories(plan: &Plan) -> Option<Histories> {
    let (sp, rows, profile) = (plan.system.as_ref()?, plan.rows.as_ref()?, plan.profile()?);
    let n = profile.u.len();
    let dof = sp.problem.dof();
    let names = sp.problem.joint_names.clone();
    let t = profile.times();
    let sdot = profile.sdot();
    let pts = rows.grid.points();
    let path = &sp.problem.path;
    let (mut q, mut dq, mut ddq) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
    let mut speed = vec![Vec::with_capacity(n + 1); dof];
    for (i, &s) in pts.iter().enumerate() {
        if i == n {
            path.eval_left(s, &mut q, &mut dq, &mut ddq);
        } else {
            path.eval(s, &mut q, &mut dq, &mut ddq);
        }
        for j in 0..dof {
            speed[j].push(dq[j] * sdot[i]);
        }
    }
    let speed_limit = sp.speed_limits.clone();
    // Position of each joint's torque row among the rows.
    let mut row_of = vec![None; dof];
    for (c, range) in [
        (sp.torque_constraints[0], sp.robot_joints.clone()),
        (sp.torque_constraints[1], sp.table_joints.clone()),
    ] {
        for (k, j) in range.enumerate() {
            row_of[j] = rows.ids.iter().position(|id| *id == RowId::new(c, k));
        }
    }
    let mut torque_t = Vec::with_capacity(2 * n);
    let mut torque = vec![Vec::with_capacity(2 * n); dof];
    let mut lower = vec![Vec::with_capacity(2 * n); dof];
    let mut upper = vec![Vec::with_capacity(2 * n); dof];
    for i in 0..n {
        for (end, g) in [(false, i), (true, i + 1)] {
            torque_t.push(t[g]);
            let x = profile.x[g].max(0.0);
            let sd = x.sqrt();
            for j in 0..dof {
                let Some(k) = row_of[j] else {
                    torque[j].push(Real::NAN);
                    lower[j].push(Real::NEG_INFINITY);
                    upper[j].push(Real::INFINITY);
                    continue;
                };
                let row = if end {
                    rows.row_from_left(g, k)
                } else {
                    rows.row(g, k)
                };
                let mut tau = row.a * profile.u[i] + row.b * x + row.c;
                let (mut lo, mut hi) = (row.lo, row.hi);
                if let Some(sd_dep) = rows.speed.as_ref().and_then(|v| v[g * rows.m + k]) {
                    let (extra, l, h) = sd_dep.at(sd, row.lo, row.hi);
                    tau += extra;
                    lo = l;
                    hi = h;
                }
                torque[j].push(tau);
                lower[j].push(lo);
                upper[j].push(hi);
            }
        }
    }
    Some(Histories {
        joints: names,
        t,
        s: pts.to_vec(),
        sdot,
        speed,
        speed_limit,
        torque_t,
        torque,
        torque_lower: lower,
        torque_upper: upper,
    })
}
