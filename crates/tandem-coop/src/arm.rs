//! Arms and grasps: which robot holds the object where, and how its joint path is found.

use crate::Real;
use crate::error::{CoopError, Result, check_finite};
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;
use tandem_model::{FrameId, JointKind, Model, forward_kinematics, frame_placement};
use tandem_path::{Elbow, NumericIkOptions, Planar3R};

/// How a gripper holds the object (Moon & Ahmad, Definitions 2.1 and 2.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Contact {
    /// Neither the contact point nor the relative orientation may change: the gripper transmits
    /// a full wrench (force and moment).
    Rigid,
    /// The contact point may not move but the gripper may rotate relative to the object: it
    /// transmits a force only, whose moment about the centre of mass is `r x f`.
    SoftPoint,
}

/// How an arm's joint path is computed from its grasp's path.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ArmIk {
    /// Closed-form planar 3R arm (`tandem_path::Planar3R`): the grasp frame is the tip of link 3,
    /// whose absolute angle follows the object's planar angle plus the grasp's yaw. The
    /// geometry (base, link lengths) is read from the model and checked against it.
    Planar3R {
        /// Elbow branch (sign of `q2`).
        elbow: Elbow,
    },
    /// Numerical IK on any arm (`tandem_path::NumericIk`): a pose task for rigid grasps, a
    /// position task for soft point contacts.
    Numeric {
        /// The configuration Newton starts from at s = 0 (rad or m, length dof).
        start: Vec<Real>,
        /// Newton settings.
        options: NumericIkOptions,
    },
}

/// One arm of the cooperative system.
#[derive(Clone, Debug)]
pub struct Arm {
    /// Name for messages and outputs.
    pub name: String,
    /// The robot, with its base already placed in the world (`Model::with_base_pose`).
    pub model: Arc<Model>,
    /// The frame of the arm that holds the object: its origin is the grasp point, its axes the
    /// gripper's.
    pub grasp_frame: FrameId,
    /// How its joint path is computed.
    pub ik: ArmIk,
    /// Symmetric joint torque limits `|tau_j| <= torque_limits[j]` (N m or N, length dof, > 0;
    /// infinite means unlimited). Default: the model's effort limits.
    pub torque_limits: Vec<Real>,
}

impl Arm {
    /// An arm from a model (base already placed), the name of its grasp frame and its IK.
    /// Torque limits default to the model's effort limits.
    pub fn new(name: &str, model: Model, grasp_frame: &str, ik: ArmIk) -> Result<Self> {
        let frame = model
            .frame_id(grasp_frame)
            .map_err(|source| CoopError::Model {
                arm: name.to_string(),
                source,
            })?;
        let torque_limits = (0..model.dof())
            .map(|j| model.joint(j).limits.effort)
            .collect();
        let arm = Self {
            name: name.to_string(),
            model: Arc::new(model),
            grasp_frame: frame,
            ik,
            torque_limits,
        };
        arm.validate()?;
        Ok(arm)
    }

    /// The same arm with other torque limits (N m or N, length dof, > 0).
    pub fn with_torque_limits(mut self, limits: Vec<Real>) -> Result<Self> {
        self.torque_limits = limits;
        self.validate()?;
        Ok(self)
    }

    /// Checks the torque limits, the IK settings and the drives (constant torque limits,
    /// no viscous friction).
    pub fn validate(&self) -> Result<()> {
        let n = self.model.dof();
        if self.torque_limits.len() != n {
            return Err(CoopError::Dimension {
                what: format!("arm '{}'.torque_limits", self.name),
                expected: n,
                got: self.torque_limits.len(),
            });
        }
        for (j, &t) in self.torque_limits.iter().enumerate() {
            if t.is_nan() || t <= 0.0 {
                return Err(CoopError::BadValue {
                    what: format!("arm '{}'.torque_limits[{j}]", self.name),
                    value: t,
                    reason: "a torque limit must be positive (N m or N)".into(),
                });
            }
        }
        for j in 0..n {
            let joint = self.model.joint(j);
            if joint.actuator.is_speed_dependent() {
                return Err(CoopError::Unsupported(format!(
                    "arm '{}' joint '{}': speed-dependent torque limits are not supported by the cooperative planners yet; use constant limits",
                    self.name, joint.name
                )));
            }
            if joint.actuator.viscous_friction != 0.0 {
                return Err(CoopError::Unsupported(format!(
                    "arm '{}' joint '{}': viscous friction ({} N m s/rad) makes the torque rows depend on sdot = sqrt(x), which the cooperative planners do not support yet",
                    self.name, joint.name, joint.actuator.viscous_friction
                )));
            }
        }
        if let ArmIk::Numeric { start, .. } = &self.ik {
            if start.len() != n {
                return Err(CoopError::Dimension {
                    what: format!("arm '{}'.ik.start", self.name),
                    expected: n,
                    got: start.len(),
                });
            }
            check_finite(&format!("arm '{}'.ik.start", self.name), start)?;
        }
        Ok(())
    }
}

/// Where and how an arm holds the object.
#[derive(Clone, Debug, PartialEq)]
pub struct Grasp {
    /// Index of the arm in the system.
    pub arm: usize,
    /// The grasp point in the object frame (m): the arm's grasp frame origin stays there.
    pub point: Vector3<Real>,
    /// Orientation of the arm's grasp frame in the object frame (rigid contacts keep it; soft
    /// point contacts ignore it except for the planar 3R IK, which needs link 3's angle).
    pub rotation: Matrix3<Real>,
    /// Rigid or soft point contact.
    pub contact: Contact,
}

impl Grasp {
    /// A rigid grasp of arm `arm` at `point` (m, object frame) with the grasp frame's
    /// orientation `rotation` in the object frame.
    pub fn rigid(arm: usize, point: Vector3<Real>, rotation: Matrix3<Real>) -> Self {
        Self {
            arm,
            point,
            rotation,
            contact: Contact::Rigid,
        }
    }

    /// A soft point contact of arm `arm` at `point` (m, object frame); `rotation` as for
    /// [`Grasp::rigid`] (used only to orient a planar 3R arm's link 3).
    pub fn soft_point(arm: usize, point: Vector3<Real>, rotation: Matrix3<Real>) -> Self {
        Self {
            arm,
            point,
            rotation,
            contact: Contact::SoftPoint,
        }
    }
}

/// The planar 3R geometry of an arm model: the `Planar3R` it matches and the absolute angle of
/// the grasp frame's x axis when link 3's absolute angle is 0.
pub(crate) fn planar_3r_of(arm: &Arm, elbow: Elbow) -> Result<(Planar3R, Real)> {
    let model = &arm.model;
    let bad = |reason: String| CoopError::InconsistentGrasp {
        grasp: format!("arm '{}'", arm.name),
        reason: format!("the planar_3r inverse kinematics does not fit the model: {reason}"),
    };
    if model.dof() != 3 || (0..3).any(|j| model.joint(j).kind != JointKind::Revolute) {
        return Err(bad(format!(
            "the model has {} joints; a planar 3R arm has 3 revolute joints",
            model.dof()
        )));
    }
    let mut data = model.create_data();
    let q0 = [0.0; 3];
    forward_kinematics(model, &mut data, &q0).map_err(|source| CoopError::Model {
        arm: arm.name.clone(),
        source,
    })?;
    let p: Vec<Vector3<Real>> = (0..3).map(|j| data.body_placement(j).pos).collect();
    for j in 0..3 {
        let axis = data.body_placement(j).rot * model.joint(j).axis;
        if (axis.z - 1.0).abs() > 1e-9 {
            return Err(bad(format!(
                "joint {} axis is {:?} in the world, expected +z",
                model.joint(j).name,
                axis.as_slice()
            )));
        }
    }
    let tip = frame_placement(model, &mut data, &q0, arm.grasp_frame).map_err(|source| {
        CoopError::Model {
            arm: arm.name.clone(),
            source,
        }
    })?;
    let lengths = [
        (p[1] - p[0]).norm(),
        (p[2] - p[1]).norm(),
        (tip.pos - p[2]).norm(),
    ];
    let planar = Planar3R::new([p[0].x, p[0].y], lengths, elbow).map_err(|e| bad(e.to_string()))?;
    let offset = tip.rot[(1, 0)].atan2(tip.rot[(0, 0)]);
    // The closed form must reproduce the model's forward kinematics.
    let probes = [
        [0.3, -0.7, 1.1],
        [-1.2, 0.4, -0.5],
        [2.0, 1.5, -2.5],
        [0.0, 0.0, 0.0],
    ];
    for q in probes {
        let x = planar.forward(&q);
        let f = frame_placement(model, &mut data, &q, arm.grasp_frame).map_err(|source| {
            CoopError::Model {
                arm: arm.name.clone(),
                source,
            }
        })?;
        let ang = f.rot[(1, 0)].atan2(f.rot[(0, 0)]) - offset;
        let dang = (ang - x[2] + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        let err = (f.pos.x - x[0])
            .abs()
            .max((f.pos.y - x[1]).abs())
            .max((f.pos.z - tip.pos.z).abs())
            .max(dang.abs());
        if err > 1e-9 {
            return Err(bad(format!(
                "at q = {q:?} the model's grasp frame is at ({:.6}, {:.6}, {:.6}), the planar 3R closed form gives ({:.6}, {:.6}): the model is not a planar 3R chain in the world x-y plane with links along x at q = 0",
                f.pos.x, f.pos.y, f.pos.z, x[0], x[1]
            )));
        }
    }
    Ok((planar, offset))
}
