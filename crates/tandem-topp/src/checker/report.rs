//! The report: where the derivatives came from, the worst point of each limit row, the
//! figures per limit kind, and the verdict ([`CheckReport`], which serializes to the JSON the
//! CLI prints) with its look-ups.

use super::limits::LimitKind;
use crate::Real;
use crate::trajectory::Parameterization;
use serde::Serialize;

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
    ///
    /// [`Trajectory`]: crate::trajectory::Trajectory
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

/// One number per limit kind (0 for kinds without limits; `canonical`, `grasp_force` and
/// `position` only when present).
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
    /// Grasp (internal) forces.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grasp_force: Option<Real>,
    /// Joint positions (fractions of each range's half-width beyond its centre; 1 = at an end
    /// of the range).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position: Option<Real>,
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
            LimitKind::GraspForce => self.grasp_force.unwrap_or(0.0),
            LimitKind::Position => self.position.unwrap_or(0.0),
        }
    }

    pub(super) fn raise(&mut self, kind: LimitKind, v: Real) {
        let slot = match kind {
            LimitKind::Velocity => &mut self.velocity,
            LimitKind::Acceleration => &mut self.acceleration,
            LimitKind::Torque => &mut self.torque,
            LimitKind::CartesianSpeed => &mut self.cartesian_speed,
            LimitKind::Canonical => self.canonical.get_or_insert(0.0),
            LimitKind::GraspForce => self.grasp_force.get_or_insert(0.0),
            LimitKind::Position => self.position.get_or_insert(0.0),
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

    /// The largest figure over the kinds the planners impose (all but joint positions, which
    /// the given path decides).
    pub fn max_planned(&self) -> Real {
        LimitKind::ALL
            .iter()
            .filter(|k| **k != LimitKind::Position)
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

/// The joint whose speed deviates most from the one the boundary asks for, at one end.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EndSpeed {
    /// `|qdot_j - expected_j| / scale_j` (scale: the joint's speed limit, or 1 rad/s).
    pub deviation: Real,
    /// The joint's system index.
    pub joint: usize,
    /// Its name.
    pub label: String,
    /// Its speed in the motion (rad/s or m/s).
    pub value: Real,
    /// The speed the boundary asks for.
    pub expected: Real,
    /// Time of the state checked (s).
    pub t: Real,
}

/// The joint speeds at the start and the end against those the boundary asks for.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BoundaryReport {
    /// At the first state.
    pub start: EndSpeed,
    /// At the last state.
    pub end: EndSpeed,
    /// Both deviations within the tolerance.
    pub ok: bool,
}

/// The checker's verdict; serializes to the JSON the CLI prints:
/// `{"ok": .., "ok_at_gridpoints": .., "tolerance": .., "max_violation": {"velocity": ..,
/// "acceleration": .., "torque": .., "cartesian_speed": ..}, "max_utilization": {..},
/// "at_gridpoints": {"max_violation": {..}, "max_utilization": {..}}, "between_gridpoints":
/// {..}, "worst": {..}, "source": .., "parameterization": .., "derivatives": {..},
/// "evaluated": {..}, "checked": [..], "skipped": [..], "limits": [..]}`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckReport {
    /// No limit exceeded by more than `tolerance` anywhere, and the boundary speeds met.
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
    /// The joint speeds at both ends against the boundary's (when the limits have one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub boundary: Option<BoundaryReport>,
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

    /// The most utilized row over everything evaluated among the kinds the planners impose
    /// (all but joint positions).
    pub fn worst_planned(&self) -> Option<&LimitReport> {
        self.worst_where(|k| k != LimitKind::Position, |l| l.worst)
    }

    /// The most utilized row at the gridpoints among the kinds the planners impose.
    pub fn worst_at_gridpoints_planned(&self) -> Option<&LimitReport> {
        self.worst_where(|k| k != LimitKind::Position, |l| l.at_gridpoints)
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
        self.worst_where(|k| k == kind, f)
    }

    /// The row of a kind `keep` accepts whose figure `f` has the largest utilization (the
    /// first on ties).
    fn worst_where(
        &self,
        keep: impl Fn(LimitKind) -> bool,
        f: impl Fn(&LimitReport) -> Option<Extreme>,
    ) -> Option<&LimitReport> {
        self.limits
            .iter()
            .filter(|l| keep(l.kind))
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
}
