//! The independent checker: re-evaluates every limit on a trajectory sampled in time, or on
//! samples made elsewhere, and reports the worst normalized violation per limit and where.
//!
//! It knows nothing about the planners. From a [`Trajectory`] it takes `q`, `qdot`, `qddot`
//! (and `s`, `sdot`, `sddot`) at each time, then recomputes the limited quantities itself: joint
//! velocity and acceleration directly, joint torque with the limit's model's RNEA
//! (`tandem_model::rnea`, + `Model::friction_torques` when the torque limit includes friction,
//! against the torque-speed law's bounds at the sampled joint speed), Cartesian speed with the
//! model's kinematics (`tandem_model::frame_velocity`), and a generic canonical constraint
//! through its rows `a u + b x + c` at the sampled `(s, u = sddot, x = sdot^2)`.
//!
//! # Where it looks
//!
//! * **At the gridpoints**: exactly at every gridpoint time, with the one-sided states the
//!   discretized problem imposes: the state `(s_i, sdot(t_i), sddot(t_i+))` of the stage that
//!   starts there, for every limit; and the state of the stage that ends there for
//!   velocity-type limits and for second-order limits with interpolation discretization (which
//!   the planners impose at `s_(i+1)` with `u_i`). A planner's profile under
//!   [`crate::trajectory::Parameterization::ConstantAcceleration`] must show no violation here
//!   beyond its tolerance.
//! * **Between the gridpoints**: on a uniform time grid (a user `dt`, or
//!   `max(min_samples, samples_per_stage * N)` samples; samples that fall on a gridpoint time
//!   are left to the first figure), plus the end-of-stage states of collocated second-order
//!   limits (the closure of the stage interior, where a collocated limit is usually worst).
//! * **External samples** ([`check_samples`], what `tandem check` uses): every sample, one
//!   figure. Missing `qdot`/`qddot` are computed by finite differences (see [`Derivative`]).
//!   Canonical constraints need `s`, `sdot` and `sddot` columns (and the path); without them
//!   they are listed as skipped.
//!
//! # Normalization
//!
//! For a value `v` with bounds `lo <= v <= hi`: utilization
//! `max(0, 1 + max((v - hi) / |hi|, (lo - v) / |lo|))` (terms of infinite bounds left out; a row
//! without finite bounds has utilization 0) and violation `max(0, utilization - 1)`. For
//! symmetric limits this is `|v| / limit` and `max(0, |v| / limit - 1)`; 1 means at the limit. A
//! zero bound is scaled by the other bound's magnitude (or 1 when both are zero). Torques under a
//! torque-speed law are scaled by the static (stall) bounds, since the speed-dependent bound
//! can be zero. Cartesian speed: `|v| / max_speed`. For the rows of a first-order canonical
//! constraint of the form `b x <= hi` (`b >= 0`, `lo <= 0`, `c = 0`), the utilization is the
//! fraction of the admissible path speed, `sqrt(b x / hi)`.
//!
//! # Which limits: [`Limits`]
//!
//! The checker reads an explicit, plain description of the limits ([`Limit`]).
//! [`Limits::from_problem`] recognizes the built-in constraint types through
//! [`Constraint::as_any`](crate::AsAny::as_any) and checks them by independent recomputation
//! (RNEA, kinematics); any other constraint (user-supplied canonical rows, constraints applied
//! to a device's joints of a larger system) is checked through its canonical rows
//! ([`Limit::Rows`]), which is exact but reuses the constraint's own row formulas; the report
//! says which kind each limit got. A [`Limits`] can also be built by hand ([`Limits::push`]),
//! e.g. from a scenario file.

use crate::Real;
use crate::constraint::{Constraint, PathPoint, Scratch};
use crate::constraints::{CartesianSpeed, JointAcceleration, JointTorque, JointVelocity};
use crate::error::{Result, ToppError};
use crate::problem::Problem;
use crate::rows::{Discretization, Order, Row, SpeedDependence};
use crate::trajectory::{Parameterization, Trajectory, TrajectorySamples, uniform_times};
use serde::Serialize;
use std::any::Any;
use std::fmt;
use std::sync::Arc;
use tandem_model::{Data, FrameId, Model, frame_velocity, rnea};
use tandem_path::Path;

/// Default verdict tolerance: a normalized violation above it fails the check.
pub const DEFAULT_TOLERANCE: Real = 1e-6;

/// Default smallest number of uniform time samples between the gridpoints.
pub const DEFAULT_MIN_SAMPLES: usize = 10_000;

/// Default number of uniform time samples per stage (when it gives more than
/// [`DEFAULT_MIN_SAMPLES`]).
pub const DEFAULT_SAMPLES_PER_STAGE: usize = 4;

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
}

impl LimitKind {
    /// Every kind, in report order.
    pub const ALL: [LimitKind; 5] = [
        LimitKind::Velocity,
        LimitKind::Acceleration,
        LimitKind::Torque,
        LimitKind::CartesianSpeed,
        LimitKind::Canonical,
    ];

    /// `"velocity"`, `"acceleration"`, `"torque"`, `"cartesian_speed"` or `"canonical"`.
    pub fn name(self) -> &'static str {
        match self {
            LimitKind::Velocity => "velocity",
            LimitKind::Acceleration => "acceleration",
            LimitKind::Torque => "torque",
            LimitKind::CartesianSpeed => "cartesian_speed",
            LimitKind::Canonical => "canonical",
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
            _ => LimitKind::Canonical,
        }
    }
}

/// One limit as the checker sees it. Vectors have the robot's dof.
#[derive(Clone)]
pub enum Limit {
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
}

impl fmt::Debug for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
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

    /// The report kind.
    pub fn kind(&self) -> LimitKind {
        match self {
            Limit::JointVelocity { .. } => LimitKind::Velocity,
            Limit::JointAcceleration { .. } => LimitKind::Acceleration,
            Limit::JointTorque { .. } => LimitKind::Torque,
            Limit::CartesianSpeed { .. } => LimitKind::CartesianSpeed,
            Limit::Rows { kind, .. } => *kind,
        }
    }

    /// The constraint name used in reports (`"joint_torque"`, or the constraint's own name).
    pub fn name(&self) -> String {
        match self {
            Limit::JointVelocity { .. } => "joint_velocity".into(),
            Limit::JointAcceleration { .. } => "joint_acceleration".into(),
            Limit::JointTorque { .. } => "joint_torque".into(),
            Limit::CartesianSpeed { .. } => "cartesian_speed".into(),
            Limit::Rows { constraint, .. } => constraint.name().to_string(),
        }
    }

    /// Whether the check recomputes the quantity itself (false: through the constraint's rows).
    pub fn is_independent(&self) -> bool {
        !matches!(self, Limit::Rows { .. })
    }

    fn rows(&self, dof: usize) -> usize {
        match self {
            Limit::CartesianSpeed { .. } => 1,
            Limit::Rows { constraint, .. } => constraint.num_rows(),
            _ => dof,
        }
    }

    fn label(&self, k: usize, joint_names: &[String]) -> String {
        match self {
            Limit::CartesianSpeed { model, frame, .. } => model
                .frame(*frame)
                .map(|f| f.name.clone())
                .unwrap_or_else(|_| format!("frame #{}", frame.0)),
            Limit::Rows { constraint, .. } => constraint.row_label(k),
            _ => joint_names.get(k).cloned().unwrap_or_default(),
        }
    }

    fn joint(&self, k: usize, dof: usize) -> Option<usize> {
        match self {
            Limit::CartesianSpeed { .. } => None,
            Limit::Rows { kind, constraint } => (matches!(
                kind,
                LimitKind::Velocity | LimitKind::Acceleration | LimitKind::Torque
            ) && constraint.num_rows() == dof)
                .then_some(k),
            _ => Some(k),
        }
    }

    /// Whether the planners impose the limit also at the end of each stage (velocity-type
    /// limits hold at every gridpoint; second-order limits only with interpolation).
    fn imposed_at_stage_end(&self) -> bool {
        match self {
            Limit::JointVelocity { .. } | Limit::CartesianSpeed { .. } => true,
            Limit::JointAcceleration { discretization, .. }
            | Limit::JointTorque { discretization, .. } => {
                *discretization == Discretization::Interpolation
            }
            Limit::Rows { constraint, .. } => {
                constraint.order() == Order::First
                    || constraint.discretization() == Discretization::Interpolation
            }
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
    joint_names: Vec<String>,
    path: Option<Arc<dyn Path>>,
    entries: Vec<Limit>,
}

impl fmt::Debug for Limits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Limits")
            .field("joint_names", &self.joint_names)
            .field("path", &self.path.is_some())
            .field("entries", &self.entries)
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
        }
    }

    /// Sets the path (needed for [`Limit::Rows`] on external samples with an `s` column).
    pub fn with_path(mut self, path: Arc<dyn Path>) -> Self {
        self.path = Some(path);
        self
    }

    /// Adds a limit after checking its sizes and values.
    pub fn push(&mut self, limit: Limit) -> Result<()> {
        let dof = self.dof();
        match &limit {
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
        }
        self.entries.push(limit);
        Ok(())
    }

    /// The limits of `problem`: built-in constraint types get their typed limits, the others
    /// are checked through their rows. The problem's path is kept for [`Limit::Rows`].
    pub fn from_problem(problem: &Problem) -> Result<Self> {
        let mut out = Self::new(problem.joint_names.clone()).with_path(problem.path.clone());
        for c in &problem.constraints {
            out.push(Limit::from_constraint(c))?;
        }
        Ok(out)
    }

    /// The limits of `problem`, every one checked through its canonical rows (to compare the
    /// independent recomputation with the planners' own formulas).
    pub fn rows_only(problem: &Problem) -> Result<Self> {
        let mut out = Self::new(problem.joint_names.clone()).with_path(problem.path.clone());
        for c in &problem.constraints {
            out.push(Limit::Rows {
                kind: LimitKind::of_constraint_name(c.name()),
                constraint: c.clone(),
            })?;
        }
        Ok(out)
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

/// Settings of the checker.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckSettings {
    /// Time step of the uniform samples between gridpoints (s); `None`: see `min_samples`.
    pub dt: Option<Real>,
    /// Without `dt`: at least this many uniform samples. Default [`DEFAULT_MIN_SAMPLES`].
    pub min_samples: usize,
    /// Without `dt`: at least this many samples per stage on average. Default
    /// [`DEFAULT_SAMPLES_PER_STAGE`].
    pub samples_per_stage: usize,
    /// Largest normalized violation that passes. Default [`DEFAULT_TOLERANCE`].
    pub tolerance: Real,
}

impl Default for CheckSettings {
    fn default() -> Self {
        Self {
            dt: None,
            min_samples: DEFAULT_MIN_SAMPLES,
            samples_per_stage: DEFAULT_SAMPLES_PER_STAGE,
            tolerance: DEFAULT_TOLERANCE,
        }
    }
}

/// Where a derivative came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Derivative {
    /// Evaluated exactly from the trajectory.
    Trajectory,
    /// Given with the samples.
    Given,
    /// `qdot`: second-order central differences of `q` on the (non-uniform) time grid,
    /// second-order one-sided differences at both ends.
    CentralDifferencesOfQ,
    /// `qddot`: central differences of the given `qdot` (as above).
    CentralDifferencesOfQdot,
    /// `qddot`: three-point second differences of `q` (at both ends those of the first / last
    /// three samples).
    SecondDifferencesOfQ,
}

/// The sources of `qdot` and `qddot`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Derivatives {
    /// Joint velocities.
    pub qdot: Derivative,
    /// Joint accelerations.
    pub qddot: Derivative,
}

/// What was checked.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CheckSource {
    /// A [`Trajectory`].
    Trajectory,
    /// External samples.
    Samples,
}

/// The worst point of one limit row over a set of states.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Extreme {
    /// Largest utilization (1 = at the limit).
    pub utilization: Real,
    /// `max(0, utilization - 1)`: fraction by which the limit is exceeded.
    pub violation: Real,
    /// Time (s).
    pub t: Real,
    /// Path parameter, when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub s: Option<Real>,
    /// The limited quantity there (rad/s, rad/s^2, N m, m/s, or row units).
    pub value: Real,
    /// Its lower bound there (absent when infinite).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lower: Option<Real>,
    /// Its upper bound there (absent when infinite).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper: Option<Real>,
}

/// The figures of one limit row (one joint of a joint limit).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LimitReport {
    /// Kind.
    pub kind: LimitKind,
    /// Constraint name (`"joint_torque"`).
    pub constraint: String,
    /// Row label (joint or frame name).
    pub label: String,
    /// Joint index, for joint limits.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint: Option<usize>,
    /// Whether the quantity was recomputed independently (false: through the constraint rows).
    pub independent: bool,
    /// The worst over everything evaluated.
    pub worst: Option<Extreme>,
    /// The worst at the gridpoints (trajectories).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub at_gridpoints: Option<Extreme>,
    /// The worst between the gridpoints (trajectories).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub between_gridpoints: Option<Extreme>,
    /// The worst over external samples.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub samples: Option<Extreme>,
}

/// One number per limit kind (0 for kinds without limits; `canonical` only when present).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct KindFigures {
    /// Joint velocity.
    pub velocity: Real,
    /// Joint acceleration.
    pub acceleration: Real,
    /// Joint torque.
    pub torque: Real,
    /// Cartesian speed.
    pub cartesian_speed: Real,
    /// Canonical constraints.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub canonical: Option<Real>,
}

impl KindFigures {
    /// The figure of `kind` (0 when absent).
    pub fn get(&self, kind: LimitKind) -> Real {
        match kind {
            LimitKind::Velocity => self.velocity,
            LimitKind::Acceleration => self.acceleration,
            LimitKind::Torque => self.torque,
            LimitKind::CartesianSpeed => self.cartesian_speed,
            LimitKind::Canonical => self.canonical.unwrap_or(0.0),
        }
    }

    fn raise(&mut self, kind: LimitKind, v: Real) {
        let slot = match kind {
            LimitKind::Velocity => &mut self.velocity,
            LimitKind::Acceleration => &mut self.acceleration,
            LimitKind::Torque => &mut self.torque,
            LimitKind::CartesianSpeed => &mut self.cartesian_speed,
            LimitKind::Canonical => self.canonical.get_or_insert(0.0),
        };
        *slot = slot.max(v);
    }

    /// The largest figure over all kinds.
    pub fn max(&self) -> Real {
        LimitKind::ALL
            .iter()
            .map(|k| self.get(*k))
            .fold(0.0, Real::max)
    }
}

/// Worst violation and utilization per kind over one set of states.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Figures {
    /// Worst normalized violation per kind (fractions of the limit; 0 = within).
    pub max_violation: KindFigures,
    /// Worst utilization per kind (1 = at the limit).
    pub max_utilization: KindFigures,
}

/// The limit row with the largest utilization.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Worst {
    /// Kind.
    pub kind: LimitKind,
    /// Constraint name.
    pub constraint: String,
    /// Row label (joint or frame).
    pub label: String,
    /// Joint index, for joint limits.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint: Option<usize>,
    /// `"at_gridpoints"`, `"between_gridpoints"` or `"samples"`.
    pub location: &'static str,
    /// The point.
    #[serde(flatten)]
    pub extreme: Extreme,
}

/// Numbers of states evaluated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Evaluated {
    /// One-sided states at gridpoint times.
    pub gridpoint_states: usize,
    /// Uniform time samples between the gridpoints.
    pub between_samples: usize,
    /// External samples.
    pub samples: usize,
}

/// A limit that could not be checked, and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Skipped {
    /// Constraint name.
    pub constraint: String,
    /// Why.
    pub reason: String,
}

/// The checker's verdict; serializes to the JSON the CLI prints:
/// `{"ok": .., "ok_at_gridpoints": .., "tolerance": .., "max_violation": {"velocity": ..,
/// "acceleration": .., "torque": .., "cartesian_speed": ..}, "max_utilization": {..},
/// "at_gridpoints": {"max_violation": {..}, "max_utilization": {..}}, "between_gridpoints":
/// {..}, "worst": {..}, "source": .., "parameterization": .., "derivatives": {..},
/// "evaluated": {..}, "checked": [..], "skipped": [..], "limits": [..]}`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckReport {
    /// No limit exceeded by more than `tolerance` anywhere.
    pub ok: bool,
    /// The same at the gridpoints only (trajectories; null for samples).
    pub ok_at_gridpoints: Option<bool>,
    /// The verdict tolerance.
    pub tolerance: Real,
    /// Worst normalized violation per kind over everything evaluated.
    pub max_violation: KindFigures,
    /// Worst utilization per kind over everything evaluated.
    pub max_utilization: KindFigures,
    /// The figures at the gridpoints (trajectories).
    pub at_gridpoints: Option<Figures>,
    /// The figures between the gridpoints (trajectories).
    pub between_gridpoints: Option<Figures>,
    /// The most utilized limit row.
    pub worst: Option<Worst>,
    /// Trajectory or external samples.
    pub source: CheckSource,
    /// The trajectory's parameterization (trajectories).
    pub parameterization: Option<Parameterization>,
    /// Where `qdot` and `qddot` came from.
    pub derivatives: Derivatives,
    /// How many states were evaluated.
    pub evaluated: Evaluated,
    /// The kinds checked.
    pub checked: Vec<LimitKind>,
    /// Limits that could not be checked.
    pub skipped: Vec<Skipped>,
    /// Per limit row.
    pub limits: Vec<LimitReport>,
}

impl CheckReport {
    /// The row of `kind` whose label is `label` (a joint or frame name), if checked.
    pub fn limit(&self, kind: LimitKind, label: &str) -> Option<&LimitReport> {
        self.limits
            .iter()
            .find(|l| l.kind == kind && l.label == label)
    }

    /// The most utilized row of `kind` over everything evaluated.
    pub fn worst_of(&self, kind: LimitKind) -> Option<&LimitReport> {
        self.worst_by(kind, |l| l.worst)
    }

    /// The most utilized row of `kind` at the gridpoints.
    pub fn worst_at_gridpoints(&self, kind: LimitKind) -> Option<&LimitReport> {
        self.worst_by(kind, |l| l.at_gridpoints)
    }

    /// The most utilized row of `kind` between the gridpoints.
    pub fn worst_between_gridpoints(&self, kind: LimitKind) -> Option<&LimitReport> {
        self.worst_by(kind, |l| l.between_gridpoints)
    }

    fn worst_by(
        &self,
        kind: LimitKind,
        f: impl Fn(&LimitReport) -> Option<Extreme>,
    ) -> Option<&LimitReport> {
        self.limits
            .iter()
            .filter(|l| l.kind == kind)
            .filter_map(|l| f(l).map(|e| (l, e.utilization)))
            .fold(
                None,
                |best: Option<(&LimitReport, Real)>, (l, u)| match best {
                    Some((_, bu)) if bu >= u => best,
                    _ => Some((l, u)),
                },
            )
            .map(|(l, _)| l)
    }

    /// A few lines for a terminal: the verdict, then per kind the worst utilization and, when
    /// exceeded, by how much, where and at which joint.
    pub fn summary(&self) -> String {
        let verdict = if self.ok {
            "OK".to_string()
        } else if self.ok_at_gridpoints == Some(true) {
            "OK at the gridpoints, exceeded between them".to_string()
        } else {
            "LIMITS EXCEEDED".to_string()
        };
        let what = match (self.source, self.parameterization) {
            (CheckSource::Trajectory, Some(p)) => format!(
                "trajectory ({}), {} gridpoint states + {} samples",
                p.name().replace('_', " "),
                self.evaluated.gridpoint_states,
                self.evaluated.between_samples
            ),
            _ => format!(
                "{} samples (qdot {}, qddot {})",
                self.evaluated.samples,
                derivative_text(self.derivatives.qdot),
                derivative_text(self.derivatives.qddot)
            ),
        };
        let mut out = format!(
            "limit check of {what}, tolerance {:.0e}: {verdict}\n",
            self.tolerance
        );
        for kind in &self.checked {
            let util = self.max_utilization.get(*kind);
            let viol = self.max_violation.get(*kind);
            out.push_str(&format!(
                "  {:<16} max {:>8.3} % of the limit",
                kind.name(),
                100.0 * util
            ));
            if viol > self.tolerance
                && let Some(l) = self.worst_of(*kind)
                && let Some(e) = l.worst
            {
                let location = match (l.at_gridpoints, l.between_gridpoints) {
                    (Some(g), _) if g.utilization >= e.utilization => " at a gridpoint",
                    (_, Some(_)) => " between gridpoints",
                    _ => "",
                };
                let s = e.s.map(|s| format!(", s = {s:.6}")).unwrap_or_default();
                out.push_str(&format!(
                    ", exceeded by {:.4} %{location} ({}[{}] at t = {:.4} s{s})",
                    100.0 * viol,
                    l.constraint,
                    l.label,
                    e.t
                ));
            }
            out.push('\n');
        }
        for s in &self.skipped {
            out.push_str(&format!("  not checked: {} ({})\n", s.constraint, s.reason));
        }
        out
    }
}

fn derivative_text(d: Derivative) -> &'static str {
    match d {
        Derivative::Trajectory => "exact",
        Derivative::Given => "given",
        Derivative::CentralDifferencesOfQ => "by central differences of q",
        Derivative::CentralDifferencesOfQdot => "by central differences of qdot",
        Derivative::SecondDifferencesOfQ => "by second differences of q",
    }
}

/// Where a state counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Class {
    Gridpoint = 0,
    Between = 1,
    Sample = 2,
}

/// A state to check. Path quantities are optional (external samples).
struct Point<'a> {
    t: Real,
    s: Option<Real>,
    sdot: Option<Real>,
    sddot: Option<Real>,
    q: &'a [Real],
    qdot: &'a [Real],
    qddot: &'a [Real],
    dq: Option<&'a [Real]>,
    ddq: Option<&'a [Real]>,
}

enum Work {
    None,
    Model(Box<Data>),
    Rows {
        scratch: Scratch,
        rows: Vec<Row>,
        speed: Vec<Option<SpeedDependence>>,
    },
}

/// Per-row utilization of a value against bounds, with per-side scales (see the module docs).
fn utilization(value: Real, lo: Real, hi: Real, scale_lo: Real, scale_hi: Real) -> Real {
    fn side(own: Real, other: Real) -> Real {
        if own.is_finite() && own > 0.0 {
            own
        } else if other.is_finite() && other > 0.0 {
            other
        } else {
            1.0
        }
    }
    let (sl, sh) = (scale_lo.abs(), scale_hi.abs());
    let up = if hi.is_finite() {
        (value - hi) / side(sh, sl)
    } else {
        Real::NEG_INFINITY
    };
    let dn = if lo.is_finite() {
        (lo - value) / side(sl, sh)
    } else {
        Real::NEG_INFINITY
    };
    let m = up.max(dn);
    if m == Real::NEG_INFINITY {
        return if lo > hi { Real::MAX } else { 0.0 };
    }
    let u = 1.0 + m;
    if u.is_nan() {
        Real::MAX
    } else {
        u.clamp(0.0, Real::MAX)
    }
}

fn finite(v: Real) -> Option<Real> {
    v.is_finite().then_some(v)
}

struct Engine<'l> {
    limits: &'l Limits,
    work: Vec<Work>,
    /// Per limit, per row, per class.
    acc: Vec<Vec<[Option<Extreme>; 3]>>,
    skip_rows: Vec<bool>,
    tau: Vec<Real>,
    fric: Vec<Real>,
}

impl<'l> Engine<'l> {
    fn new(limits: &'l Limits) -> Self {
        let dof = limits.dof();
        let work = limits
            .entries
            .iter()
            .map(|l| match l {
                Limit::JointTorque { model, .. } | Limit::CartesianSpeed { model, .. } => {
                    Work::Model(Box::new(model.create_data()))
                }
                Limit::Rows { constraint, .. } => Work::Rows {
                    scratch: constraint.new_scratch(),
                    rows: vec![Row::default(); constraint.num_rows()],
                    speed: vec![None; constraint.num_rows()],
                },
                _ => Work::None,
            })
            .collect();
        let acc = limits
            .entries
            .iter()
            .map(|l| vec![[None; 3]; l.rows(dof)])
            .collect();
        Self {
            limits,
            work,
            acc,
            skip_rows: vec![false; limits.entries.len()],
            tau: vec![0.0; dof],
            fric: vec![0.0; dof],
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn record(
        &mut self,
        e: usize,
        row: usize,
        class: Class,
        p: &Point,
        util: Real,
        value: Real,
        lo: Option<Real>,
        hi: Option<Real>,
    ) {
        let slot = &mut self.acc[e][row][class as usize];
        if slot.is_none_or(|x| util > x.utilization) {
            *slot = Some(Extreme {
                utilization: util,
                violation: (util - 1.0).max(0.0),
                t: p.t,
                s: p.s,
                value,
                lower: lo,
                upper: hi,
            });
        }
    }

    /// Records `values[j]` (per joint) against the constant box `[lower[j], upper[j]]`.
    fn record_box(
        &mut self,
        e: usize,
        class: Class,
        p: &Point,
        values: &[Real],
        lower: &[Real],
        upper: &[Real],
    ) {
        for (j, &v) in values.iter().enumerate() {
            let u = utilization(v, lower[j], upper[j], lower[j], upper[j]);
            self.record(e, j, class, p, u, v, finite(lower[j]), finite(upper[j]));
        }
    }

    /// Evaluates every limit at `p`; `class_of` says where each limit's figure goes (None:
    /// not evaluated here).
    fn visit(&mut self, p: &Point, class_of: impl Fn(&Limit) -> Option<Class>) -> Result<()> {
        let limits = self.limits;
        for (e, limit) in limits.entries.iter().enumerate() {
            let Some(class) = class_of(limit) else {
                continue;
            };
            match limit {
                Limit::JointVelocity { lower, upper } => {
                    self.record_box(e, class, p, p.qdot, lower, upper);
                }
                Limit::JointAcceleration { lower, upper, .. } => {
                    self.record_box(e, class, p, p.qddot, lower, upper);
                }
                Limit::JointTorque {
                    model,
                    lower,
                    upper,
                    friction,
                    speed_law,
                    ..
                } => {
                    let Work::Model(data) = &mut self.work[e] else {
                        continue;
                    };
                    let tau = rnea(model, data, p.q, p.qdot, p.qddot)?;
                    self.tau.copy_from_slice(tau);
                    if *friction {
                        model.friction_torques(p.qdot, &mut self.fric)?;
                        for (t, f) in self.tau.iter_mut().zip(&self.fric) {
                            *t += f;
                        }
                    }
                    for j in 0..self.tau.len() {
                        let act = model.joint(j).actuator;
                        let (lo, hi) = if *speed_law && act.is_speed_dependent() {
                            act.torque_bounds(upper[j], p.qdot[j])
                        } else {
                            (lower[j], upper[j])
                        };
                        let v = self.tau[j];
                        let u = utilization(v, lo, hi, lower[j], upper[j]);
                        self.record(e, j, class, p, u, v, finite(lo), finite(hi));
                    }
                }
                Limit::CartesianSpeed {
                    model,
                    frame,
                    max_speed,
                } => {
                    let Work::Model(data) = &mut self.work[e] else {
                        continue;
                    };
                    let v = frame_velocity(model, data, p.q, p.qdot, *frame)?;
                    let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                    let u = speed / max_speed;
                    self.record(e, 0, class, p, u, speed, None, Some(*max_speed));
                }
                Limit::Rows { constraint, .. } => {
                    let (Some(s), Some(sdot), Some(sddot), Some(dq), Some(ddq)) =
                        (p.s, p.sdot, p.sddot, p.dq, p.ddq)
                    else {
                        self.skip_rows[e] = true;
                        continue;
                    };
                    let Work::Rows {
                        scratch,
                        rows,
                        speed,
                    } = &mut self.work[e]
                    else {
                        continue;
                    };
                    speed.fill(None);
                    let point = PathPoint { s, q: p.q, dq, ddq };
                    constraint.eval(&point, scratch, rows, speed)?;
                    let x = sdot * sdot;
                    let first = constraint.order() == Order::First;
                    for k in 0..rows.len() {
                        let r = rows[k];
                        let (extra, lo, hi) = match &speed[k] {
                            Some(sp) => sp.at(sdot.max(0.0), r.lo, r.hi),
                            None => (0.0, r.lo, r.hi),
                        };
                        let value = r.a * sddot + r.b * x + r.c + extra;
                        let u = if first && r.c == 0.0 && r.b >= 0.0 && lo <= 0.0 && hi > 0.0 {
                            if hi.is_finite() {
                                (value.max(0.0) / hi).sqrt()
                            } else {
                                0.0
                            }
                        } else {
                            utilization(value, lo, hi, r.lo, r.hi)
                        };
                        let slot = &mut self.acc[e][k][class as usize];
                        if slot.is_none_or(|x| u > x.utilization) {
                            *slot = Some(Extreme {
                                utilization: u,
                                violation: (u - 1.0).max(0.0),
                                t: p.t,
                                s: p.s,
                                value,
                                lower: finite(lo),
                                upper: finite(hi),
                            });
                        }
                    }
                }
            }
        }
        Ok(())
    }

    fn report(
        self,
        settings: &CheckSettings,
        source: CheckSource,
        parameterization: Option<Parameterization>,
        derivatives: Derivatives,
        evaluated: Evaluated,
    ) -> CheckReport {
        let limits = self.limits;
        let dof = limits.dof();
        let mut rows = Vec::new();
        let mut overall = Figures::default();
        let mut classes = [Figures::default(); 3];
        let mut used = [false; 3];
        let mut worst: Option<Worst> = None;
        let mut skipped = Vec::new();
        for (e, limit) in limits.entries.iter().enumerate() {
            let kind = limit.kind();
            if kind == LimitKind::Canonical {
                overall.max_violation.raise(kind, 0.0);
                overall.max_utilization.raise(kind, 0.0);
            }
            if self.skip_rows[e] {
                skipped.push(Skipped {
                    constraint: limit.name(),
                    reason: "a canonical constraint needs s, sdot and sddot with each sample (and the path)".into(),
                });
                continue;
            }
            for (k, acc) in self.acc[e].iter().enumerate() {
                let mut best: Option<(Extreme, usize)> = None;
                for (c, x) in acc.iter().enumerate() {
                    if let Some(x) = x {
                        used[c] = true;
                        classes[c].max_violation.raise(kind, x.violation);
                        classes[c].max_utilization.raise(kind, x.utilization);
                        if best.is_none_or(|(b, _)| x.utilization > b.utilization) {
                            best = Some((*x, c));
                        }
                    }
                }
                let label = limit.label(k, &limits.joint_names);
                let joint = limit.joint(k, dof);
                if let Some((b, c)) = best {
                    overall.max_violation.raise(kind, b.violation);
                    overall.max_utilization.raise(kind, b.utilization);
                    if worst
                        .as_ref()
                        .is_none_or(|w| b.utilization > w.extreme.utilization)
                    {
                        worst = Some(Worst {
                            kind,
                            constraint: limit.name(),
                            label: label.clone(),
                            joint,
                            location: ["at_gridpoints", "between_gridpoints", "samples"][c],
                            extreme: b,
                        });
                    }
                }
                rows.push(LimitReport {
                    kind,
                    constraint: limit.name(),
                    label,
                    joint,
                    independent: limit.is_independent(),
                    worst: best.map(|(b, _)| b),
                    at_gridpoints: acc[0],
                    between_gridpoints: acc[1],
                    samples: acc[2],
                });
            }
        }
        let tol = settings.tolerance;
        let trajectory = source == CheckSource::Trajectory;
        let at = trajectory.then_some(classes[0]);
        CheckReport {
            ok: overall.max_violation.max() <= tol,
            ok_at_gridpoints: at.map(|f| f.max_violation.max() <= tol),
            tolerance: tol,
            max_violation: overall.max_violation,
            max_utilization: overall.max_utilization,
            at_gridpoints: at,
            between_gridpoints: (trajectory && used[1]).then_some(classes[1]),
            worst,
            source,
            parameterization,
            derivatives,
            evaluated,
            checked: limits
                .kinds()
                .into_iter()
                .filter(|k| {
                    limits
                        .entries
                        .iter()
                        .enumerate()
                        .any(|(e, l)| l.kind() == *k && !self.skip_rows[e])
                })
                .collect(),
            skipped,
            limits: rows,
        }
    }
}

fn check_settings(settings: &CheckSettings) -> Result<()> {
    if !(settings.tolerance.is_finite() && settings.tolerance >= 0.0) {
        return Err(ToppError::BadValue {
            what: "check.tolerance".into(),
            value: settings.tolerance,
            reason: "must be finite and non-negative".into(),
        });
    }
    Ok(())
}

/// Checks a trajectory against `limits` at its gridpoints and between them (see the module
/// docs). Errors: mismatched joint counts, a bad `dt`, a model that cannot evaluate a state.
pub fn check_trajectory(
    traj: &Trajectory,
    limits: &Limits,
    settings: &CheckSettings,
) -> Result<CheckReport> {
    check_settings(settings)?;
    if limits.dof() != traj.dof() {
        return Err(ToppError::Dimension {
            what: "limits: joints".into(),
            expected: traj.dof(),
            got: limits.dof(),
        });
    }
    let mut engine = Engine::new(limits);
    let mut st = traj.new_state_without_torques();
    let times = traj.gridpoint_times();
    let n = traj.stages();
    let mut evaluated = Evaluated::default();
    macro_rules! point {
        ($st:expr) => {
            Point {
                t: $st.t,
                s: Some($st.s),
                sdot: Some($st.sdot),
                sddot: Some($st.sddot),
                q: &$st.q,
                qdot: &$st.qdot,
                qddot: &$st.qddot,
                dq: Some(&$st.dq),
                ddq: Some(&$st.ddq),
            }
        };
    }
    for (i, &ti) in times.iter().enumerate() {
        if i < n {
            traj.eval_in_stage(i, ti, &mut st)?;
            engine.visit(&point!(st), |_| Some(Class::Gridpoint))?;
            evaluated.gridpoint_states += 1;
        }
        if i > 0 {
            traj.eval_in_stage(i - 1, ti, &mut st)?;
            engine.visit(&point!(st), |l| {
                Some(if l.imposed_at_stage_end() {
                    Class::Gridpoint
                } else {
                    Class::Between
                })
            })?;
            evaluated.gridpoint_states += 1;
        }
    }
    let duration = traj.duration();
    let samples = match settings.dt {
        Some(dt) => uniform_times(duration, dt, "check.dt")?,
        None => {
            let count = settings
                .min_samples
                .max(settings.samples_per_stage.saturating_mul(n))
                .clamp(2, crate::trajectory::MAX_SAMPLES);
            (0..count)
                .map(|k| duration * k as Real / (count - 1) as Real)
                .collect()
        }
    };
    let knot_tol = 1e-12 * duration.max(1.0);
    let mut hint = 0usize;
    for &t in &samples {
        while hint + 1 < times.len() && times[hint + 1] < t - knot_tol {
            hint += 1;
        }
        let near = times[hint..times.len().min(hint + 2)]
            .iter()
            .any(|&tk| (tk - t).abs() <= knot_tol);
        if near {
            continue;
        }
        traj.eval(t, &mut st)?;
        engine.visit(&point!(st), |_| Some(Class::Between))?;
        evaluated.between_samples += 1;
    }
    Ok(engine.report(
        settings,
        CheckSource::Trajectory,
        Some(traj.parameterization()),
        Derivatives {
            qdot: Derivative::Trajectory,
            qddot: Derivative::Trajectory,
        },
        evaluated,
    ))
}

/// Samples made elsewhere: times and joint positions, optionally velocities, accelerations
/// and the path state. Per-joint vectors are row-major (`k * dof + j`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExternalSamples {
    /// Times (s), strictly increasing.
    pub t: Vec<Real>,
    /// Joint positions (rad or m), `len * dof`.
    pub q: Vec<Real>,
    /// Joint velocities (rad/s or m/s), `len * dof`; `None`: finite differences of `q`.
    pub qdot: Option<Vec<Real>>,
    /// Joint accelerations, `len * dof`; `None`: finite differences.
    pub qddot: Option<Vec<Real>>,
    /// Path parameter per sample (needed for canonical constraints).
    pub s: Option<Vec<Real>>,
    /// Path speed per sample.
    pub sdot: Option<Vec<Real>>,
    /// Path acceleration per sample.
    pub sddot: Option<Vec<Real>>,
}

impl ExternalSamples {
    /// Times and positions only.
    pub fn new(t: Vec<Real>, q: Vec<Real>) -> Self {
        Self {
            t,
            q,
            ..Self::default()
        }
    }

    /// Everything from a sampled trajectory.
    pub fn from_trajectory_samples(s: &TrajectorySamples) -> Self {
        Self {
            t: s.t.clone(),
            q: s.q.clone(),
            qdot: Some(s.qdot.clone()),
            qddot: Some(s.qddot.clone()),
            s: Some(s.s.clone()),
            sdot: Some(s.sdot.clone()),
            sddot: Some(s.sddot.clone()),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Reads the CSV the CLI writes (`trajectory.csv`, see
    /// [`TrajectorySamples::write_csv`]) or any CSV with a header line naming the columns:
    /// `t` and `q_<joint>` for every joint are required; `qdot_<joint>` and `qddot_<joint>`
    /// are optional (for all joints or none); `s`, `sdot`, `sddot` optional; other columns are
    /// ignored. Blank lines and lines starting with `#` are skipped. `source` names the input
    /// in errors (`<source>:<line>`).
    pub fn from_csv(text: &str, source: &str, joint_names: &[String]) -> Result<Self> {
        let err = |line: usize, message: String| ToppError::File {
            location: format!("{source}:{line}"),
            message,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((hline, header)) = lines.next() else {
            return Err(err(1, "no header line".into()));
        };
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        for (i, a) in names.iter().enumerate() {
            if names[..i].contains(a) {
                return Err(err(hline, format!("column '{a}' appears twice")));
            }
        }
        let col = |name: &str| names.iter().position(|n| *n == name);
        let Some(t_col) = col("t") else {
            return Err(err(hline, "no column 't' (time, s)".into()));
        };
        let group = |prefix: &str, required: bool| -> Result<Option<Vec<usize>>> {
            let found: Vec<Option<usize>> = joint_names
                .iter()
                .map(|j| col(&format!("{prefix}_{j}")))
                .collect();
            if found.iter().all(Option::is_some) {
                return Ok(Some(found.into_iter().flatten().collect()));
            }
            let missing: Vec<String> = joint_names
                .iter()
                .zip(&found)
                .filter(|(_, f)| f.is_none())
                .map(|(j, _)| format!("{prefix}_{j}"))
                .collect();
            if required || found.iter().any(Option::is_some) {
                return Err(err(
                    hline,
                    format!(
                        "missing column(s) {} ({} needs one column per joint)",
                        missing.join(", "),
                        prefix
                    ),
                ));
            }
            Ok(None)
        };
        let q_cols = group("q", true)?.unwrap_or_default();
        let qd_cols = group("qdot", false)?;
        let qdd_cols = group("qddot", false)?;
        let (s_col, sd_col, sdd_col) = (col("s"), col("sdot"), col("sddot"));
        let mut out = ExternalSamples {
            qdot: qd_cols.as_ref().map(|_| Vec::new()),
            qddot: qdd_cols.as_ref().map(|_| Vec::new()),
            s: s_col.map(|_| Vec::new()),
            sdot: sd_col.map(|_| Vec::new()),
            sddot: sdd_col.map(|_| Vec::new()),
            ..ExternalSamples::default()
        };
        for (ln, line) in lines {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != names.len() {
                return Err(err(
                    ln,
                    format!("{} fields, the header has {}", fields.len(), names.len()),
                ));
            }
            let num = |c: usize| -> Result<Real> {
                match fields[c].parse::<Real>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => Err(err(
                        ln,
                        format!(
                            "column {} ('{}'): '{}' is not a finite number",
                            c + 1,
                            names[c],
                            fields[c]
                        ),
                    )),
                }
            };
            out.t.push(num(t_col)?);
            for &c in &q_cols {
                out.q.push(num(c)?);
            }
            if let (Some(cols), Some(v)) = (&qd_cols, out.qdot.as_mut()) {
                for &c in cols {
                    v.push(num(c)?);
                }
            }
            if let (Some(cols), Some(v)) = (&qdd_cols, out.qddot.as_mut()) {
                for &c in cols {
                    v.push(num(c)?);
                }
            }
            for (c, v) in [
                (s_col, out.s.as_mut()),
                (sd_col, out.sdot.as_mut()),
                (sdd_col, out.sddot.as_mut()),
            ] {
                if let (Some(c), Some(v)) = (c, v) {
                    v.push(num(c)?);
                }
            }
        }
        Ok(out)
    }

    fn validate(&self, dof: usize) -> Result<()> {
        let m = self.t.len();
        if m < 2 {
            return Err(ToppError::Dimension {
                what: "samples.t (at least 2 samples)".into(),
                expected: 2,
                got: m,
            });
        }
        for (k, &t) in self.t.iter().enumerate() {
            if !t.is_finite() {
                return Err(ToppError::BadValue {
                    what: format!("samples.t[{k}]"),
                    value: t,
                    reason: "must be finite".into(),
                });
            }
            if k > 0 && t <= self.t[k - 1] {
                return Err(ToppError::BadValue {
                    what: format!("samples.t[{k}]"),
                    value: t,
                    reason: format!("times must increase (t[{}] = {})", k - 1, self.t[k - 1]),
                });
            }
        }
        let joint_vectors = [
            ("samples.q", Some(&self.q)),
            ("samples.qdot", self.qdot.as_ref()),
            ("samples.qddot", self.qddot.as_ref()),
        ];
        for (what, v) in joint_vectors {
            if let Some(v) = v {
                if v.len() != m * dof {
                    return Err(ToppError::Dimension {
                        what: format!("{what} ({m} samples x {dof} joints)"),
                        expected: m * dof,
                        got: v.len(),
                    });
                }
                if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                    return Err(ToppError::BadValue {
                        what: format!("{what}[sample {}, joint {}]", i / dof, i % dof),
                        value: v[i],
                        reason: "must be finite".into(),
                    });
                }
            }
        }
        let scalars = [
            ("samples.s", self.s.as_ref()),
            ("samples.sdot", self.sdot.as_ref()),
            ("samples.sddot", self.sddot.as_ref()),
        ];
        for (what, v) in scalars {
            if let Some(v) = v {
                if v.len() != m {
                    return Err(ToppError::Dimension {
                        what: what.into(),
                        expected: m,
                        got: v.len(),
                    });
                }
                if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                    return Err(ToppError::BadValue {
                        what: format!("{what}[{i}]"),
                        value: v[i],
                        reason: "must be finite".into(),
                    });
                }
            }
        }
        if (self.qdot.is_none() || self.qddot.is_none()) && m < 3 {
            return Err(ToppError::Dimension {
                what: "samples.t (finite differences need at least 3 samples)".into(),
                expected: 3,
                got: m,
            });
        }
        Ok(())
    }
}

/// First derivative of row-major `f` (`len * n`) on the time grid `t`: three-point
/// second-order differences (one-sided at both ends). Needs `t.len() >= 3`.
fn central_differences(t: &[Real], f: &[Real], n: usize) -> Vec<Real> {
    let m = t.len();
    let mut out = vec![0.0; m * n];
    let at = |k: usize, j: usize| f[k * n + j];
    for k in 0..m {
        // Stencil centre c with neighbours c-1, c+1; evaluate the quadratic's slope at t[k].
        let c = k.clamp(1, m - 2);
        let (t0, t1, t2) = (t[c - 1], t[c], t[c + 1]);
        let x = t[k];
        // Derivatives of the Lagrange basis polynomials at x.
        let l0 = ((x - t1) + (x - t2)) / ((t0 - t1) * (t0 - t2));
        let l1 = ((x - t0) + (x - t2)) / ((t1 - t0) * (t1 - t2));
        let l2 = ((x - t0) + (x - t1)) / ((t2 - t0) * (t2 - t1));
        for j in 0..n {
            out[k * n + j] = l0 * at(c - 1, j) + l1 * at(c, j) + l2 * at(c + 1, j);
        }
    }
    out
}

/// Second derivative of row-major `f` by three-point differences (the first and last samples
/// take those of their neighbours' stencils). Needs `t.len() >= 3`.
fn second_differences(t: &[Real], f: &[Real], n: usize) -> Vec<Real> {
    let m = t.len();
    let mut out = vec![0.0; m * n];
    for k in 0..m {
        let c = k.clamp(1, m - 2);
        let (h1, h2) = (t[c] - t[c - 1], t[c + 1] - t[c]);
        for j in 0..n {
            let (a, b, d) = (f[(c - 1) * n + j], f[c * n + j], f[(c + 1) * n + j]);
            out[k * n + j] = 2.0 * (a / (h1 * (h1 + h2)) - b / (h1 * h2) + d / (h2 * (h1 + h2)));
        }
    }
    out
}

/// Checks external samples against `limits` (what `tandem check` does): every sample, one
/// figure. Missing `qdot` / `qddot` come from finite differences (the report says which).
/// Canonical constraints ([`Limit::Rows`]) are evaluated when the samples carry `s`, `sdot` and
/// `sddot` and the limits have the path; otherwise they are reported as skipped.
pub fn check_samples(
    samples: &ExternalSamples,
    limits: &Limits,
    settings: &CheckSettings,
) -> Result<CheckReport> {
    check_settings(settings)?;
    let n = limits.dof();
    samples.validate(n)?;
    let m = samples.len();
    let (qdot_src, qdot_fd);
    let qdot: &[Real] = match &samples.qdot {
        Some(v) => {
            qdot_src = Derivative::Given;
            v
        }
        None => {
            qdot_src = Derivative::CentralDifferencesOfQ;
            qdot_fd = central_differences(&samples.t, &samples.q, n);
            &qdot_fd
        }
    };
    let (qddot_src, qddot_fd);
    let qddot: &[Real] = match (&samples.qddot, &samples.qdot) {
        (Some(v), _) => {
            qddot_src = Derivative::Given;
            v
        }
        (None, Some(v)) => {
            qddot_src = Derivative::CentralDifferencesOfQdot;
            qddot_fd = central_differences(&samples.t, v, n);
            &qddot_fd
        }
        (None, None) => {
            qddot_src = Derivative::SecondDifferencesOfQ;
            qddot_fd = second_differences(&samples.t, &samples.q, n);
            &qddot_fd
        }
    };
    let path = limits
        .path
        .as_ref()
        .filter(|_| limits.entries.iter().any(|l| !l.is_independent()));
    let (mut pq, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut engine = Engine::new(limits);
    for k in 0..m {
        let r = k * n..(k + 1) * n;
        let s = samples.s.as_ref().map(|v| v[k]);
        let have_path = match (path, s) {
            (Some(p), Some(s)) if p.dof() == n => {
                p.eval(s, &mut pq, &mut dq, &mut ddq);
                true
            }
            _ => false,
        };
        let point = Point {
            t: samples.t[k],
            s,
            sdot: samples.sdot.as_ref().map(|v| v[k]),
            sddot: samples.sddot.as_ref().map(|v| v[k]),
            q: &samples.q[r.clone()],
            qdot: &qdot[r.clone()],
            qddot: &qddot[r],
            dq: have_path.then_some(&dq[..]),
            ddq: have_path.then_some(&ddq[..]),
        };
        engine.visit(&point, |_| Some(Class::Sample))?;
    }
    Ok(engine.report(
        settings,
        CheckSource::Samples,
        None,
        Derivatives {
            qdot: qdot_src,
            qddot: qddot_src,
        },
        Evaluated {
            samples: m,
            ..Evaluated::default()
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utilization_of_symmetric_and_one_sided_limits() {
        assert!((utilization(1.5, -2.0, 2.0, -2.0, 2.0) - 0.75).abs() < 1e-15);
        assert!((utilization(-2.2, -2.0, 2.0, -2.0, 2.0) - 1.1).abs() < 1e-15);
        assert!((utilization(3.0, -1.0, 2.0, -1.0, 2.0) - 1.5).abs() < 1e-15);
        assert!((utilization(-1.5, -1.0, 2.0, -1.0, 2.0) - 1.5).abs() < 1e-15);
        assert_eq!(
            utilization(5.0, Real::NEG_INFINITY, Real::INFINITY, 0.0, 0.0),
            0.0
        );
        // Zero bound: scaled by the other side.
        assert!((utilization(0.5, -2.0, 0.0, -2.0, 0.0) - 1.25).abs() < 1e-15);
        // A speed-dependent bound scaled by the static one.
        assert!((utilization(0.6, -0.5, 0.5, -10.0, 10.0) - 1.01).abs() < 1e-15);
    }

    #[test]
    fn finite_differences_are_exact_for_quadratics() {
        let t = [0.0, 0.1, 0.25, 0.3, 0.6];
        let f: Vec<Real> = t.iter().map(|t| 3.0 * t * t - t + 2.0).collect();
        let d = central_differences(&t, &f, 1);
        let dd = second_differences(&t, &f, 1);
        for k in 0..t.len() {
            assert!((d[k] - (6.0 * t[k] - 1.0)).abs() < 1e-12, "{k}: {}", d[k]);
            assert!((dd[k] - 6.0).abs() < 1e-9, "{k}: {}", dd[k]);
        }
    }

    #[test]
    fn csv_errors_name_line_and_column() {
        let names = vec!["a".to_string(), "b".to_string()];
        let ok = "t,q_a,q_b\n0,1,2\n0.1,1.5,2.5\n";
        let s = ExternalSamples::from_csv(ok, "x.csv", &names).unwrap();
        assert_eq!(s.q, vec![1.0, 2.0, 1.5, 2.5]);
        assert!(s.qdot.is_none());
        let e = ExternalSamples::from_csv("t,q_a\n0,1\n", "x.csv", &names).unwrap_err();
        assert!(e.to_string().contains("q_b"), "{e}");
        let e = ExternalSamples::from_csv("t,q_a,q_b\n0,1,zz\n", "x.csv", &names).unwrap_err();
        assert!(e.to_string().contains("x.csv:2") && e.to_string().contains("'q_b'"));
        let e =
            ExternalSamples::from_csv("t,q_a,q_b,qdot_a\n0,1,2,3\n", "x.csv", &names).unwrap_err();
        assert!(e.to_string().contains("qdot_b"), "{e}");
        let e = ExternalSamples::from_csv("t,q_a,q_b\n0,1\n", "x.csv", &names).unwrap_err();
        assert!(e.to_string().contains("2 fields"), "{e}");
    }
}
