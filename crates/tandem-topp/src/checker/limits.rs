//! The limit model: the kinds of limits ([`LimitKind`]), one limit as the checker sees it
//! ([`Limit`]), and the set a trajectory is checked against ([`Limits`]), built from a
//! problem's constraints or by hand.

use crate::Real;
use crate::constraint::Constraint;
use crate::constraints::{CartesianSpeed, JointAcceleration, JointTorque, JointVelocity, OnJoints};
use crate::error::{Result, ToppError};
use crate::problem::Problem;
use crate::rows::{Discretization, Order};
use serde::Serialize;
use std::any::Any;
use std::fmt;
use std::ops::Range;
use std::sync::Arc;
use tandem_model::{FrameId, Model};
use tandem_path::Path;

/// The kinds of limits, as the JSON report names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    /// Joint velocity (rad/s or m/s).
    Velocity,
    /// Joint acceleration (rad/s^2 or m/s^2).
    Acceleration,
    /// Joint torque (N m or N).
    Torque,
    /// Linear speed of a frame (m/s).
    CartesianSpeed,
    /// A generic canonical constraint (fractions of its row bounds).
    Canonical,
    /// A limit on the forces a system applies through its grasps (internal-force limits of
    /// cooperating arms; N or N m).
    GraspForce,
    /// Joint position (rad or m): the range of the robot description.
    Position,
}

impl LimitKind {
    /// Every kind, in report order.
    pub const ALL: [LimitKind; 7] = [
        LimitKind::Velocity,
        LimitKind::Acceleration,
        LimitKind::Torque,
        LimitKind::CartesianSpeed,
        LimitKind::Canonical,
        LimitKind::GraspForce,
        LimitKind::Position,
    ];

    /// `"velocity"`, `"acceleration"`, `"torque"`, `"cartesian_speed"`, `"canonical"`,
    /// `"grasp_force"` or `"position"`.
    pub fn name(self) -> &'static str {
        match self {
            LimitKind::Velocity => "velocity",
            LimitKind::Acceleration => "acceleration",
            LimitKind::Torque => "torque",
            LimitKind::CartesianSpeed => "cartesian_speed",
            LimitKind::Canonical => "canonical",
            LimitKind::GraspForce => "grasp_force",
            LimitKind::Position => "position",
        }
    }

    /// The kind of a constraint from its [`Constraint::name`] (`"joint_velocity"` ->
    /// velocity, ...; anything else is canonical).
    pub fn of_constraint_name(name: &str) -> Self {
        match name {
            "joint_velocity" => LimitKind::Velocity,
            "joint_acceleration" => LimitKind::Acceleration,
            "joint_torque" => LimitKind::Torque,
            "cartesian_speed" => LimitKind::CartesianSpeed,
            "joint_position" => LimitKind::Position,
            _ => LimitKind::Canonical,
        }
    }
}

/// A state of a trajectory or a sample, as a [`StateLimit`] sees it. Vectors have the
/// system's dof.
#[derive(Clone, Copy, Debug)]
pub struct SampledState<'a> {
    /// Time (s).
    pub t: Real,
    /// Path parameter.
    pub s: Real,
    /// Path speed (1/s).
    pub sdot: Real,
    /// Path acceleration (1/s^2).
    pub sddot: Real,
    /// Joint positions (rad or m).
    pub q: &'a [Real],
    /// Joint velocities.
    pub qdot: &'a [Real],
    /// Joint accelerations.
    pub qddot: &'a [Real],
}

/// One limited value at a state and its bounds (infinite: no bound). The bounds also scale
/// the utilization (see "Normalization" in the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoundedValue {
    /// The value.
    pub value: Real,
    /// Its lower bound.
    pub lower: Real,
    /// Its upper bound.
    pub upper: Real,
}

/// A limit whose value the checker cannot recompute from the joint states alone, evaluated by
/// the system that defines it: for cooperating arms the joint torques and internal forces
/// depend on how the object's load is shared among the grasps, which the arms' states leave
/// open. It needs the path state (`s`, `sdot`, `sddot`), like [`Limit::Rows`].
pub trait StateLimit: Send + Sync {
    /// The constraint name in reports (`"arm_torque"`).
    fn name(&self) -> &str;
    /// The report kind.
    fn kind(&self) -> LimitKind;
    /// Number of rows (limited values).
    fn num_rows(&self) -> usize;
    /// Row label (`"robot1.joint2"`).
    fn row_label(&self, k: usize) -> String;
    /// The system joint of row `k`, for joint limits.
    fn row_joint(&self, k: usize) -> Option<usize>;
    /// Whether the planners impose it also at the end of each stage (see
    /// [`Limit::Rows`]; collocated second-order limits: false).
    fn imposed_at_stage_end(&self) -> bool;
    /// The rows' values and bounds at `state` (`out` has [`StateLimit::num_rows`] entries).
    /// An error is a message (the state could not be evaluated).
    fn eval(
        &self,
        state: &SampledState,
        out: &mut [BoundedValue],
    ) -> std::result::Result<(), String>;
}

/// One limit as the checker sees it. Vectors have the dof of the joints it applies to (the
/// robot's, or a device's with [`Limits::push_on`]).
#[derive(Clone)]
pub enum Limit {
    /// `lower_j <= q_j <= upper_j` (rad or m; infinite entries: no limit). The planners do not
    /// impose it (the path is given); it catches paths that leave the joints' ranges.
    JointPosition {
        /// Lower bounds.
        lower: Vec<Real>,
        /// Upper bounds.
        upper: Vec<Real>,
    },
    /// `lower_j <= qdot_j <= upper_j` (rad/s or m/s; infinite entries: no limit).
    JointVelocity {
        /// Lower bounds.
        lower: Vec<Real>,
        /// Upper bounds.
        upper: Vec<Real>,
    },
    /// `lower_j <= qddot_j <= upper_j` (rad/s^2 or m/s^2).
    JointAcceleration {
        /// Lower bounds.
        lower: Vec<Real>,
        /// Upper bounds.
        upper: Vec<Real>,
        /// How the planners impose it (decides which one-sided states count as gridpoints).
        discretization: Discretization,
    },
    /// `lower_j <= tau_j <= upper_j` with `tau = rnea(q, qdot, qddot)` of `model` (+ its
    /// friction torques when `friction`); with `speed_law`, joints whose actuator has a
    /// torque-speed law get the bounds `actuator.torque_bounds(upper_j, qdot_j)` (N m or N).
    JointTorque {
        /// The robot.
        model: Arc<Model>,
        /// Static lower bounds.
        lower: Vec<Real>,
        /// Static upper bounds (the stall torques of the torque-speed laws).
        upper: Vec<Real>,
        /// Include `Model::friction_torques` in the drive torque.
        friction: bool,
        /// Apply the actuators' torque-speed laws.
        speed_law: bool,
        /// How the planners impose it.
        discretization: Discretization,
    },
    /// `|v| <= max_speed` (m/s) for the linear velocity of `frame`'s origin.
    CartesianSpeed {
        /// The robot.
        model: Arc<Model>,
        /// The frame.
        frame: FrameId,
        /// Speed limit (m/s), > 0.
        max_speed: Real,
    },
    /// Any constraint, checked through its canonical rows at the sampled `(s, sddot, sdot^2)`
    /// (needs `s`; speed-dependent rows are evaluated exactly). `kind` names it in the report.
    Rows {
        /// Report kind.
        kind: LimitKind,
        /// The constraint.
        constraint: Arc<dyn Constraint>,
    },
    /// A limit a system evaluates itself at the sampled state (needs `s`, `sdot`, `sddot`).
    State(Arc<dyn StateLimit>),
}

impl fmt::Debug for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Limit::JointPosition { lower, upper } => f
                .debug_struct("JointPosition")
                .field("lower", lower)
                .field("upper", upper)
                .finish(),
            Limit::JointVelocity { lower, upper } => f
                .debug_struct("JointVelocity")
                .field("lower", lower)
                .field("upper", upper)
                .finish(),
            Limit::JointAcceleration {
                lower,
                upper,
                discretization,
            } => f
                .debug_struct("JointAcceleration")
                .field("lower", lower)
                .field("upper", upper)
                .field("discretization", discretization)
                .finish(),
            Limit::JointTorque {
                model,
                lower,
                upper,
                friction,
                speed_law,
                discretization,
            } => f
                .debug_struct("JointTorque")
                .field("model", &model.name())
                .field("lower", lower)
                .field("upper", upper)
                .field("friction", friction)
                .field("speed_law", speed_law)
                .field("discretization", discretization)
                .finish(),
            Limit::CartesianSpeed {
                model,
                frame,
                max_speed,
            } => f
                .debug_struct("CartesianSpeed")
                .field("model", &model.name())
                .field("frame", frame)
                .field("max_speed", max_speed)
                .finish(),
            Limit::Rows { kind, constraint } => f
                .debug_struct("Rows")
                .field("kind", kind)
                .field("constraint", &constraint.name())
                .finish(),
            Limit::State(l) => f
                .debug_struct("State")
                .field("kind", &l.kind())
                .field("name", &l.name())
                .finish(),
        }
    }
}

impl Limit {
    /// The limit of a constraint: the built-in constraint types become their typed limits
    /// (checked by independent recomputation); any other type, and a [`JointVelocity`] without
    /// finite constant bounds (a path-varying one), becomes [`Limit::Rows`].
    pub fn from_constraint(c: &Arc<dyn Constraint>) -> Self {
        limit_of_any(c.as_ref().as_any(), c.clone())
    }

    /// The limit of a constraint and the system joints it applies to: a constraint of one
    /// device within a larger system ([`OnJoints`]) becomes the typed limit of the wrapped
    /// constraint on the device's joints where it has one.
    fn placed(c: &Arc<dyn Constraint>, dof: usize) -> (Range<usize>, Self) {
        if let Some(on) = c.as_ref().as_any().downcast_ref::<OnJoints>() {
            let inner = Limit::from_constraint(on.inner());
            if inner.is_independent() {
                return (on.joints(), inner);
            }
        }
        (0..dof, Limit::from_constraint(c))
    }

    /// The report kind.
    pub fn kind(&self) -> LimitKind {
        match self {
            Limit::JointPosition { .. } => LimitKind::Position,
            Limit::JointVelocity { .. } => LimitKind::Velocity,
            Limit::JointAcceleration { .. } => LimitKind::Acceleration,
            Limit::JointTorque { .. } => LimitKind::Torque,
            Limit::CartesianSpeed { .. } => LimitKind::CartesianSpeed,
            Limit::Rows { kind, .. } => *kind,
            Limit::State(l) => l.kind(),
        }
    }

    /// The constraint name used in reports (`"joint_torque"`, or the constraint's own name).
    pub fn name(&self) -> String {
        match self {
            Limit::JointPosition { .. } => "joint_position".into(),
            Limit::JointVelocity { .. } => "joint_velocity".into(),
            Limit::JointAcceleration { .. } => "joint_acceleration".into(),
            Limit::JointTorque { .. } => "joint_torque".into(),
            Limit::CartesianSpeed { .. } => "cartesian_speed".into(),
            Limit::Rows { constraint, .. } => constraint.name().to_string(),
            Limit::State(l) => l.name().to_string(),
        }
    }

    /// Whether the check recomputes the quantity itself (false: through the constraint's rows,
    /// or by the system that defines a [`Limit::State`]).
    pub fn is_independent(&self) -> bool {
        !matches!(self, Limit::Rows { .. } | Limit::State(_))
    }

    /// Whether it is evaluated from the path state (`s`, `sdot`, `sddot`).
    pub(super) fn needs_path_state(&self) -> bool {
        matches!(self, Limit::Rows { .. } | Limit::State(_))
    }

    /// Number of rows on `dof` joints.
    pub(super) fn rows(&self, dof: usize) -> usize {
        match self {
            Limit::CartesianSpeed { .. } => 1,
            Limit::Rows { constraint, .. } => constraint.num_rows(),
            Limit::State(l) => l.num_rows(),
            _ => dof,
        }
    }

    /// Row `k`'s label; `joint_names` are those of the joints the limit applies to.
    pub(super) fn label(&self, k: usize, joint_names: &[String]) -> String {
        match self {
            Limit::CartesianSpeed { model, frame, .. } => model
                .frame(*frame)
                .map(|f| f.name.clone())
                .unwrap_or_else(|_| format!("frame #{}", frame.0)),
            Limit::Rows { constraint, .. } => constraint.row_label(k),
            Limit::State(l) => l.row_label(k),
            _ => joint_names.get(k).cloned().unwrap_or_default(),
        }
    }

    /// Row `k`'s system joint, for joint limits on the system joints `joints`.
    pub(super) fn joint(&self, k: usize, joints: &Range<usize>, dof: usize) -> Option<usize> {
        match self {
            Limit::CartesianSpeed { .. } => None,
            Limit::Rows { kind, constraint } => (matches!(
                kind,
                LimitKind::Velocity | LimitKind::Acceleration | LimitKind::Torque
            ) && constraint.num_rows() == dof)
                .then_some(k),
            Limit::State(l) => l.row_joint(k),
            _ => Some(joints.start + k),
        }
    }

    /// Whether the planners impose the limit also at the end of each stage (velocity-type
    /// limits hold at every gridpoint; second-order limits only with interpolation).
    pub(super) fn imposed_at_stage_end(&self) -> bool {
        match self {
            Limit::JointPosition { .. }
            | Limit::JointVelocity { .. }
            | Limit::CartesianSpeed { .. } => true,
            Limit::JointAcceleration { discretization, .. }
            | Limit::JointTorque { discretization, .. } => {
                *discretization == Discretization::Interpolation
            }
            Limit::Rows { constraint, .. } => {
                constraint.order() == Order::First
                    || constraint.discretization() == Discretization::Interpolation
            }
            Limit::State(l) => l.imposed_at_stage_end(),
        }
    }
}

/// The typed limit of a constraint seen as `Any` (`dynamic` is the same constraint, kept for
/// [`Limit::Rows`]).
fn limit_of_any(any: &dyn Any, dynamic: Arc<dyn Constraint>) -> Limit {
    if let Some(v) = any.downcast_ref::<JointVelocity>() {
        let (lower, upper) = v.bounds();
        if lower.iter().chain(upper).any(|b| b.is_finite()) {
            return Limit::JointVelocity {
                lower: lower.to_vec(),
                upper: upper.to_vec(),
            };
        }
    } else if let Some(a) = any.downcast_ref::<JointAcceleration>() {
        let (lower, upper) = a.bounds();
        return Limit::JointAcceleration {
            lower: lower.to_vec(),
            upper: upper.to_vec(),
            discretization: a.discretization(),
        };
    } else if let Some(t) = any.downcast_ref::<JointTorque>() {
        let (lower, upper) = t.bounds();
        let o = t.options();
        return Limit::JointTorque {
            model: t.model().clone(),
            lower: lower.to_vec(),
            upper: upper.to_vec(),
            friction: o.friction,
            speed_law: o.speed_law,
            discretization: o.discretization,
        };
    } else if let Some(c) = any.downcast_ref::<CartesianSpeed>() {
        let (frame, max_speed) = c.limit();
        return Limit::CartesianSpeed {
            model: c.model().clone(),
            frame,
            max_speed,
        };
    }
    Limit::Rows {
        kind: LimitKind::of_constraint_name(dynamic.name()),
        constraint: dynamic,
    }
}

/// The limits a trajectory is checked against.
#[derive(Clone)]
pub struct Limits {
    pub(super) joint_names: Vec<String>,
    pub(super) path: Option<Arc<dyn Path>>,
    pub(super) entries: Vec<Limit>,
    /// The system joints each entry applies to.
    pub(super) joints: Vec<Range<usize>>,
    pub(super) boundary: Option<BoundarySpeeds>,
}

/// The joint speeds a motion must have at its start and its end (from the boundary path
/// speeds: `qdot = q'(s) sdot` at both ends of the path), each length dof (rad/s or m/s), and
/// the per-joint scale of a deviation (the joint's speed limit, 1 where it has none).
#[derive(Clone, Debug, PartialEq)]
pub struct BoundarySpeeds {
    /// Joint speeds at the start.
    pub start: Vec<Real>,
    /// Joint speeds at the end.
    pub end: Vec<Real>,
    /// Scale of a deviation per joint (> 0).
    pub scale: Vec<Real>,
}

impl fmt::Debug for Limits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Limits")
            .field("joint_names", &self.joint_names)
            .field("path", &self.path.is_some())
            .field("entries", &self.entries)
            .field("joints", &self.joints)
            .field("boundary", &self.boundary)
            .finish()
    }
}

fn check_bound_pair(what: &str, lower: &[Real], upper: &[Real], dof: usize) -> Result<()> {
    for (name, v) in [("lower", lower), ("upper", upper)] {
        if v.len() != dof {
            return Err(ToppError::Dimension {
                what: format!("{what}.{name}"),
                expected: dof,
                got: v.len(),
            });
        }
        if let Some(j) = v.iter().position(|x| x.is_nan()) {
            return Err(ToppError::BadValue {
                what: format!("{what}.{name}[{j}]"),
                value: v[j],
                reason: "must be a number".into(),
            });
        }
    }
    if let Some(j) = (0..dof).find(|&j| lower[j] > upper[j]) {
        return Err(ToppError::BadValue {
            what: format!("{what}.lower[{j}]"),
            value: lower[j],
            reason: format!("is above {what}.upper[{j}] = {}", upper[j]),
        });
    }
    Ok(())
}

impl Limits {
    /// No limits yet, for a robot with these joints (their number is the dof).
    pub fn new(joint_names: Vec<String>) -> Self {
        Self {
            joint_names,
            path: None,
            entries: Vec::new(),
            joints: Vec::new(),
            boundary: None,
        }
    }

    /// Sets the path (needed for [`Limit::Rows`] on external samples with an `s` column).
    pub fn with_path(mut self, path: Arc<dyn Path>) -> Self {
        self.path = Some(path);
        self
    }

    /// Adds a limit on all joints after checking its sizes and values.
    pub fn push(&mut self, limit: Limit) -> Result<()> {
        self.push_on(0..self.dof(), limit)
    }

    /// Adds a limit of one device whose joints are the system joints `joints` (e.g. the
    /// table's axes in a robot-and-table system: its vectors and model have `joints.len()`
    /// joints), after checking its sizes and values. [`Limit::Rows`] and [`Limit::State`]
    /// see the whole system and take all joints.
    pub fn push_on(&mut self, joints: Range<usize>, limit: Limit) -> Result<()> {
        if joints.start > joints.end || joints.end > self.dof() {
            return Err(ToppError::Dimension {
                what: format!("{}: joints {joints:?}", limit.name()),
                expected: self.dof(),
                got: joints.end,
            });
        }
        if limit.needs_path_state() && joints != (0..self.dof()) {
            return Err(ToppError::BadValue {
                what: format!("{}: joints {joints:?}", limit.name()),
                value: joints.start as Real,
                reason: "a limit through rows or evaluated by its system takes all joints".into(),
            });
        }
        let dof = joints.len();
        match &limit {
            Limit::JointPosition { lower, upper } => {
                check_bound_pair("joint_position", lower, upper, dof)?
            }
            Limit::JointVelocity { lower, upper } => {
                check_bound_pair("joint_velocity", lower, upper, dof)?
            }
            Limit::JointAcceleration { lower, upper, .. } => {
                check_bound_pair("joint_acceleration", lower, upper, dof)?
            }
            Limit::JointTorque {
                model,
                lower,
                upper,
                ..
            } => {
                if model.dof() != dof {
                    return Err(ToppError::Dimension {
                        what: format!("joint_torque: model '{}' joints", model.name()),
                        expected: dof,
                        got: model.dof(),
                    });
                }
                check_bound_pair("joint_torque", lower, upper, dof)?
            }
            Limit::CartesianSpeed {
                model,
                frame,
                max_speed,
            } => {
                if model.dof() != dof {
                    return Err(ToppError::Dimension {
                        what: format!("cartesian_speed: model '{}' joints", model.name()),
                        expected: dof,
                        got: model.dof(),
                    });
                }
                model.frame(*frame)?;
                if !(max_speed.is_finite() && *max_speed > 0.0) {
                    return Err(ToppError::BadValue {
                        what: "cartesian_speed.max_speed".into(),
                        value: *max_speed,
                        reason: "must be positive and finite".into(),
                    });
                }
            }
            Limit::Rows { constraint, .. } => constraint.check(dof)?,
            Limit::State(_) => {}
        }
        self.entries.push(limit);
        self.joints.push(joints);
        Ok(())
    }

    /// The limits of `problem`: built-in constraint types get their typed limits (also a
    /// device's within a larger system, [`OnJoints`]), the others are checked through their
    /// rows; the robot's joint ranges when the problem has a model; the joint speeds its
    /// boundary path speeds give at both ends. The problem's path is kept for [`Limit::Rows`].
    pub fn from_problem(problem: &Problem) -> Result<Self> {
        let mut limits = Self::from_constraints(problem.joint_names.clone(), &problem.constraints)?
            .with_path(problem.path.clone());
        if let Some(model) = &problem.model {
            limits.push_joint_positions(0..limits.dof(), model)?;
        }
        let boundary =
            limits.boundary_of_path(problem.path.as_ref(), problem.sd_start, problem.sd_end)?;
        Ok(limits.with_boundary(boundary))
    }

    /// Adds the joint ranges of `model` (a device whose joints are the system joints `joints`)
    /// as a [`Limit::JointPosition`], unless every joint is unbounded.
    pub fn push_joint_positions(&mut self, joints: Range<usize>, model: &Model) -> Result<()> {
        let n = model.dof();
        let lower: Vec<Real> = (0..n).map(|j| model.joint(j).limits.lower).collect();
        let upper: Vec<Real> = (0..n).map(|j| model.joint(j).limits.upper).collect();
        if lower.iter().chain(&upper).all(|v| !v.is_finite()) {
            return Ok(());
        }
        self.push_on(joints, Limit::JointPosition { lower, upper })
    }

    /// Sets the joint speeds required at the start and the end.
    pub fn with_boundary(mut self, boundary: BoundarySpeeds) -> Self {
        self.boundary = Some(boundary);
        self
    }

    /// The boundary joint speeds of a motion along `path` (all joints of the system) that
    /// starts at path speed `sd_start` and ends at `sd_end` (1/s), scaled by the typed joint
    /// velocity limits already added (1 rad/s where there is none).
    pub fn boundary_of_path(
        &self,
        path: &dyn Path,
        sd_start: Real,
        sd_end: Real,
    ) -> Result<BoundarySpeeds> {
        let dof = self.dof();
        if path.dof() != dof {
            return Err(ToppError::Dimension {
                what: "boundary speeds: path joints".into(),
                expected: dof,
                got: path.dof(),
            });
        }
        let (a, b) = path.domain();
        let (mut q, mut dq, mut ddq) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
        let mut at = |s: Real, sd: Real| -> Vec<Real> {
            path.eval(s, &mut q, &mut dq, &mut ddq);
            dq.iter().map(|d| d * sd).collect()
        };
        let (start, end) = (at(a, sd_start), at(b, sd_end));
        Ok(BoundarySpeeds {
            start,
            end,
            scale: self.speed_scales(),
        })
    }

    /// The boundary of a motion from rest to rest: every joint speed zero at both ends.
    pub fn rest_to_rest(self) -> Self {
        let dof = self.dof();
        let scale = self.speed_scales();
        self.with_boundary(BoundarySpeeds {
            start: vec![0.0; dof],
            end: vec![0.0; dof],
            scale,
        })
    }

    /// Per system joint, the smallest speed limit of the typed velocity limits (1 where none).
    fn speed_scales(&self) -> Vec<Real> {
        let mut scale = vec![Real::INFINITY; self.dof()];
        for (limit, joints) in self.entries.iter().zip(&self.joints) {
            if let Limit::JointVelocity { lower, upper } = limit {
                for (k, j) in joints.clone().enumerate() {
                    let v = lower[k].abs().min(upper[k].abs());
                    if v.is_finite() && v > 0.0 {
                        scale[j] = scale[j].min(v);
                    }
                }
            }
        }
        scale
            .into_iter()
            .map(|v| if v.is_finite() { v } else { 1.0 })
            .collect()
    }

    /// The joint speeds required at both ends, if set.
    pub fn boundary(&self) -> Option<&BoundarySpeeds> {
        self.boundary.as_ref()
    }

    /// The limits of `constraints` on a system with these joints, as [`Limits::from_problem`]
    /// makes them (without a path).
    pub fn from_constraints(
        joint_names: Vec<String>,
        constraints: &[Arc<dyn Constraint>],
    ) -> Result<Self> {
        let mut out = Self::new(joint_names);
        for c in constraints {
            let (joints, limit) = Limit::placed(c, out.dof());
            out.push_on(joints, limit)?;
        }
        Ok(out)
    }

    /// The limits of `problem`, every constraint checked through its canonical rows (to
    /// compare the independent recomputation with the planners' own formulas), with the same
    /// joint ranges and boundary speeds as [`Limits::from_problem`].
    pub fn rows_only(problem: &Problem) -> Result<Self> {
        let typed = Self::from_problem(problem)?;
        let mut out = Self::new(problem.joint_names.clone()).with_path(problem.path.clone());
        for c in &problem.constraints {
            out.push(Limit::Rows {
                kind: LimitKind::of_constraint_name(c.name()),
                constraint: c.clone(),
            })?;
        }
        for (limit, joints) in typed.entries.iter().zip(&typed.joints) {
            if matches!(limit, Limit::JointPosition { .. }) {
                out.push_on(joints.clone(), limit.clone())?;
            }
        }
        out.boundary = typed.boundary;
        Ok(out)
    }

    /// What row `k` of limit `e` (an index into [`Limits::entries`]) limits: its kind, the
    /// system joint when it is one joint's, and the constraint when it is checked through that
    /// constraint's rows.
    pub fn row_target(
        &self,
        e: usize,
        k: usize,
    ) -> (LimitKind, Option<usize>, Option<Arc<dyn Constraint>>) {
        let limit = &self.entries[e];
        let joint = limit.joint(k, &self.joints[e], self.dof());
        let own = match limit {
            Limit::Rows { constraint, .. } => Some(constraint.clone()),
            _ => None,
        };
        (limit.kind(), joint, own)
    }

    /// The limits.
    pub fn entries(&self) -> &[Limit] {
        &self.entries
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }

    /// Joint names.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// The kinds present, in report order.
    pub fn kinds(&self) -> Vec<LimitKind> {
        LimitKind::ALL
            .into_iter()
            .filter(|k| self.entries.iter().any(|e| e.kind() == *k))
            .collect()
    }

    /// The friction setting of the first typed torque limit (what
    /// [`crate::trajectory::TrajectoryOptions::friction`] should be).
    pub fn torque_friction(&self) -> Option<bool> {
        self.entries.iter().find_map(|e| match e {
            Limit::JointTorque { friction, .. } => Some(*friction),
            _ => None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn speed(n: usize) -> Limit {
        Limit::JointVelocity {
            lower: vec![-1.0; n],
            upper: vec![1.0; n],
        }
    }

    /// A device's limit takes its own joints' sizes, inside the system's joints; limits that
    /// see the whole system take all of them.
    #[test]
    fn device_limits_are_placed_on_their_joints() {
        let names = ["r.a", "r.b", "t.x", "t.y"].map(String::from).to_vec();
        let mut limits = Limits::new(names);
        limits.push_on(2..4, speed(2)).unwrap();
        assert_eq!(limits.joints, vec![2..4]);
        let e = limits.push_on(2..4, speed(3)).unwrap_err().to_string();
        assert!(e.contains("joint_velocity"), "{e}");
        let e = limits.push_on(3..5, speed(2)).unwrap_err().to_string();
        assert!(e.contains("3..5"), "{e}");
        let c: Arc<dyn Constraint> = Arc::new(JointVelocity::symmetric(
            vec!["x".into(), "y".into()],
            &[1.0, 1.0],
        ));
        let rows = Limit::Rows {
            kind: LimitKind::Velocity,
            constraint: c.clone(),
        };
        let e = limits.push_on(2..4, rows).unwrap_err().to_string();
        assert!(e.contains("takes all joints"), "{e}");
        // A constraint of one device within the system gets its typed limit on the device.
        let on: Arc<dyn Constraint> = Arc::new(OnJoints::new("t", 2..4, c));
        let (joints, limit) = Limit::placed(&on, 4);
        assert_eq!(joints, 2..4);
        assert!(matches!(limit, Limit::JointVelocity { .. }));
        assert_eq!(limit.joint(1, &joints, 4), Some(3));
    }
}
