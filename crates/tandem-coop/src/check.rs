//! A plan of cooperating arms through the checker every system shares
//! (`tandem_topp::checker`): the arms' joint motions as one trajectory in time (every arm's
//! joints, named `<arm>.<joint>`), each arm's joint speed and acceleration limits checked on
//! its own joints, and the limits that depend on how the object's load is shared evaluated
//! at every checked state: the most interior grasp forces there ([`choose_forces`]), each
//! arm's joint torques recomputed from its joint state by `rnea_with_wrenches` with its grasp
//! wrench (plus Coulomb friction) against its torque limits, and the internal-force limits.
//! A state at which no force distribution keeps every limit shows as a violation of the
//! torques or forces there.

use crate::Real;
use crate::error::{CoopError, Result};
use crate::grid::CoopGrid;
use crate::oracle::{Engine, check_engine};
use crate::plan::CoopPlan;
use crate::report::choose_forces;
use crate::rows::{LimitId, PointRows, build_rows};
use crate::system::{CoopSystem, SystemPoint, Workspace};
use std::ops::Range;
use std::sync::{Arc, Mutex};
use tandem_path::{Path, StackedPath};
use tandem_topp::checker::{
    BoundedValue, CheckReport, CheckSettings, Limit, LimitKind, Limits, SampledState, StateLimit,
    check_trajectory,
};
use tandem_topp::trajectory::{Parameterization, Trajectory, TrajectoryOptions};
use tandem_topp::{Grid, Problem, Profile};

/// The system joints `<arm>.<joint>`, arm by arm.
pub fn joint_names(sys: &CoopSystem) -> Vec<String> {
    sys.arms
        .iter()
        .flat_map(|a| {
            a.model
                .joint_names()
                .into_iter()
                .map(move |j| format!("{}.{j}", a.name))
        })
        .collect()
}

/// Each arm's system joints.
pub(crate) fn arm_joints(sys: &CoopSystem) -> Vec<Range<usize>> {
    let mut start = 0;
    sys.arms
        .iter()
        .map(|a| {
            let r = start..start + a.model.dof();
            start = r.end;
            r
        })
        .collect()
}

/// The arms' joint paths stacked into one path of the system joints ([`joint_names`]).
pub fn joint_path(sys: &CoopSystem) -> Result<Arc<dyn Path>> {
    let paths: Vec<Arc<dyn Path>> = sys
        .paths
        .iter()
        .map(|p| p.clone() as Arc<dyn Path>)
        .collect();
    let stacked = StackedPath::new(paths).map_err(|source| CoopError::Path {
        what: "the arms' joint paths".into(),
        source,
    })?;
    Ok(Arc::new(stacked))
}

fn stacked_problem(sys: &CoopSystem) -> Result<Problem> {
    let mut problem = Problem::new(joint_path(sys)?);
    problem.joint_names = joint_names(sys);
    Ok(problem)
}

/// The plan in time: every arm's joints along the profile the planner integrated, with
/// constant path acceleration per stage. For RA that is its profile on the grid; for NI the
/// curve's samples at its integration nodes, fitted to the nodes' stages (lowered where the
/// constant `u` of a stage would break a limit at its start, see
/// `tandem_topp::planners::fit_to_stages`), as single-arm NI fits its output grid. None
/// when the plan is infeasible.
pub fn trajectory(sys: &CoopSystem, plan: &CoopPlan) -> Result<Option<Trajectory>> {
    let options = TrajectoryOptions {
        parameterization: Parameterization::ConstantAcceleration,
        friction: false,
    };
    let problem = stacked_problem(sys)?;
    let fitted;
    let profile = match (&plan.fine, plan.profile()) {
        (_, None) => return Ok(None),
        (None, Some(p)) => p,
        (Some(fine), Some(_)) => {
            let grid = Grid::from_points(fine.grid.clone())?;
            let g = CoopGrid::build(sys, &grid, check_engine(sys, plan.engine)?)?;
            let mut x = fine.x.clone();
            crate::ra::fit_to_grid(sys, &g, plan.engine, &mut x)?;
            let u = (0..x.len() - 1)
                .map(|i| (x[i + 1] - x[i]) / (2.0 * grid.delta(i)))
                .collect();
            fitted = Profile {
                x,
                u,
                ..fine.clone()
            };
            &fitted
        }
    };
    Ok(Some(Trajectory::new(&problem, profile, &options)?))
}

/// The limits a trajectory of the system's joints is checked against: every arm's joint
/// ranges, speed and acceleration limits (its model's, where finite) on its joints, then the
/// torques and internal forces under the grasp forces `engine`'s force model chooses (load
/// shares or free internal forces); the motion is from rest to rest.
pub fn checker_limits(sys: &CoopSystem, engine: Engine) -> Result<Limits> {
    let shares = check_engine(sys, engine)?;
    let mut limits = Limits::new(joint_names(sys));
    for (arm, joints) in sys.arms.iter().zip(arm_joints(sys)) {
        let n = arm.model.dof();
        let of = |f: fn(&tandem_model::JointLimits) -> Real| -> Vec<Real> {
            (0..n).map(|j| f(&arm.model.joint(j).limits)).collect()
        };
        let speed = of(|l| l.velocity);
        let acceleration = of(|l| l.acceleration);
        let neg = |v: &[Real]| v.iter().map(|x| -x).collect::<Vec<_>>();
        limits.push_joint_positions(joints.clone(), &arm.model)?;
        if speed.iter().any(|v| v.is_finite()) {
            limits.push_on(
                joints.clone(),
                Limit::JointVelocity {
                    lower: neg(&speed),
                    upper: speed.clone(),
                },
            )?;
        }
        if acceleration.iter().any(|v| v.is_finite()) {
            limits.push_on(
                joints.clone(),
                Limit::JointAcceleration {
                    lower: neg(&acceleration),
                    upper: acceleration.clone(),
                    discretization: tandem_topp::Discretization::Collocation,
                },
            )?;
        }
    }
    let loads = Arc::new(Loads::new(sys, shares)?);
    limits.push(Limit::State(Arc::new(LoadLimit {
        loads: loads.clone(),
        kind: LimitKind::Torque,
    })))?;
    if !loads.force_rows.is_empty() {
        limits.push(Limit::State(Arc::new(LoadLimit {
            loads,
            kind: LimitKind::GraspForce,
        })))?;
    }
    Ok(limits.rest_to_rest())
}

/// The plan in time and its check, at and between the gridpoints (None when infeasible).
pub fn check_plan(
    sys: &CoopSystem,
    plan: &CoopPlan,
    settings: &CheckSettings,
) -> Result<Option<(Trajectory, CheckReport)>> {
    let Some(traj) = trajectory(sys, plan)? else {
        return Ok(None);
    };
    let report = check_trajectory(&traj, &checker_limits(sys, plan.engine)?, settings)?;
    Ok(Some((traj, report)))
}

/// The torques and internal forces at a state under the most interior grasp forces, for
/// both [`LoadLimit`]s (the checker visits them one after the other at each state, so the
/// last state's values are kept).
struct Loads {
    sys: CoopSystem,
    shares: bool,
    joints: Vec<Range<usize>>,
    /// `(arm, label)` of the internal-force limits, in row order.
    force_rows: Vec<(usize, String)>,
    work: Mutex<LoadWork>,
}

struct LoadWork {
    ws: Workspace,
    /// Buffers of the recomputed torques, one per arm.
    data: Vec<tandem_model::Data>,
    pt: SystemPoint,
    rows: PointRows,
    /// The state last evaluated (`t`, `s`, `sdot`, `sddot` bits) and its values.
    key: Option<[u64; 4]>,
    torques: Vec<BoundedValue>,
    forces: Vec<BoundedValue>,
}

/// The internal-force limits of the system's rows, in row order (the rows of the checker's
/// internal-force limit).
pub(crate) fn force_limits(sys: &CoopSystem, shares: bool) -> Result<Vec<LimitId>> {
    let mut ws = sys.workspace();
    let mut pt = SystemPoint::new(sys);
    let mut rows = PointRows::default();
    sys.eval_point(0.0, false, &mut ws, &mut pt)?;
    build_rows(sys, &pt, shares, &mut rows)?;
    Ok(rows
        .rows
        .iter()
        .map(|r| r.id)
        .filter(|id| matches!(id, LimitId::Force { .. }))
        .collect())
}

impl Loads {
    fn new(sys: &CoopSystem, shares: bool) -> Result<Self> {
        let ws = sys.workspace();
        let pt = SystemPoint::new(sys);
        let rows = PointRows::default();
        let force_rows = force_limits(sys, shares)?
            .into_iter()
            .filter_map(|id| match id {
                LimitId::Force { arm, component } => {
                    Some((arm, format!("{}.{}", sys.arms[arm].name, component.name())))
                }
                _ => None,
            })
            .collect();
        Ok(Self {
            sys: sys.clone(),
            shares,
            joints: arm_joints(sys),
            force_rows,
            work: Mutex::new(LoadWork {
                ws,
                data: sys.arms.iter().map(|a| a.model.create_data()).collect(),
                pt,
                rows,
                key: None,
                torques: Vec::new(),
                forces: Vec::new(),
            }),
        })
    }

    fn torque_labels(&self) -> Vec<String> {
        joint_names(&self.sys)
    }

    /// Evaluates the state into `work` unless it is the one last evaluated.
    fn eval(&self, st: &SampledState, work: &mut LoadWork) -> Result<()> {
        let key = [st.t, st.s, st.sdot, st.sddot].map(Real::to_bits);
        if work.key == Some(key) {
            return Ok(());
        }
        work.key = None;
        let sys = &self.sys;
        let end = sys.paths[0].domain().1;
        let LoadWork {
            ws, pt, rows, data, ..
        } = work;
        sys.eval_point(st.s, st.s >= end, ws, pt)?;
        build_rows(sys, pt, self.shares, rows)?;
        let choice = choose_forces(rows, st.sddot, st.sdot * st.sdot, None)?;
        let mut tau = vec![0.0; st.q.len()];
        for (i, r) in self.joints.iter().enumerate() {
            let r = r.clone();
            crate::report::grasp_torques(
                sys,
                i,
                &mut data[i],
                [
                    &st.q[r.clone()],
                    &st.qdot[r.clone()],
                    &st.qddot[r.clone()],
                    &pt.arms[i].dq,
                ],
                (&choice.wrenches[i], pt.object.com - pt.arms[i].grasp),
                &mut tau[r],
            )?;
        }
        let limits = sys.arms.iter().flat_map(|a| a.torque_limits.iter());
        let torques = tau
            .iter()
            .zip(limits)
            .map(|(&value, &limit)| BoundedValue {
                value,
                lower: -limit,
                upper: limit,
            })
            .collect();
        let forces = rows
            .rows
            .iter()
            .zip(&choice.values)
            .filter(|(r, _)| matches!(r.id, LimitId::Force { .. }))
            .map(|(r, &value)| BoundedValue {
                value,
                lower: r.lo,
                upper: r.hi,
            })
            .collect::<Vec<_>>();
        if forces.len() != self.force_rows.len() {
            return Err(CoopError::Unsupported(format!(
                "{} internal-force limits at s = {}, {} at s = 0",
                forces.len(),
                st.s,
                self.force_rows.len()
            )));
        }
        work.torques = torques;
        work.forces = forces;
        work.key = Some(key);
        Ok(())
    }
}

/// The torques (kind torque) or internal forces (kind grasp force) of [`Loads`].
struct LoadLimit {
    loads: Arc<Loads>,
    kind: LimitKind,
}

impl StateLimit for LoadLimit {
    fn name(&self) -> &str {
        match self.kind {
            LimitKind::Torque => "arm_torque",
            _ => "internal_force",
        }
    }

    fn kind(&self) -> LimitKind {
        self.kind
    }

    fn num_rows(&self) -> usize {
        match self.kind {
            LimitKind::Torque => self.loads.joints.last().map_or(0, |r| r.end),
            _ => self.loads.force_rows.len(),
        }
    }

    fn row_label(&self, k: usize) -> String {
        match self.kind {
            LimitKind::Torque => self.loads.torque_labels()[k].clone(),
            _ => self.loads.force_rows[k].1.clone(),
        }
    }

    fn row_joint(&self, k: usize) -> Option<usize> {
        (self.kind == LimitKind::Torque).then_some(k)
    }

    fn imposed_at_stage_end(&self) -> bool {
        false
    }

    fn eval(
        &self,
        state: &SampledState,
        out: &mut [BoundedValue],
    ) -> std::result::Result<(), String> {
        let mut work = self
            .loads
            .work
            .lock()
            .map_err(|_| "a previous evaluation panicked".to_string())?;
        self.loads
            .eval(state, &mut work)
            .map_err(|e| e.to_string())?;
        let values = match self.kind {
            LimitKind::Torque => &work.torques,
            _ => &work.forces,
        };
        out.copy_from_slice(values);
        Ok(())
    }
}
