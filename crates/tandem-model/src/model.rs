//! The immutable robot description: bodies connected by one-degree-of-freedom joints, frames,
//! limits and actuators.

use crate::actuator::Actuator;
use crate::error::{ModelError, Result};
use crate::spatial::{SpatialInertia, Transform};
use crate::{Data, Real};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// The kind of a movable joint. Fixed joints do not appear in a [`Model`]: the links they attach
/// are merged into their parent body, and their frames are kept as [`Frame`]s.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the joint axis (rad). URDF `revolute` and `continuous`.
    Revolute,
    /// Translation along the joint axis (m).
    Prismatic,
}

/// Limits of one joint, joint side. Missing limits are infinite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit (rad or m); `-inf` for continuous joints.
    pub lower: Real,
    /// Upper position limit (rad or m); `+inf` for continuous joints.
    pub upper: Real,
    /// Speed limit `|qdot| <= velocity` (rad/s or m/s), > 0.
    pub velocity: Real,
    /// Acceleration limit `|qddot| <= acceleration` (rad/s^2 or m/s^2), > 0. URDF has none.
    pub acceleration: Real,
    /// Stall torque / force limit `|tau| <= effort` (N m or N) at zero speed; see
    /// [`Actuator::torque_bounds`] for speed-dependent limits.
    pub effort: Real,
}

impl Default for JointLimits {
    fn default() -> Self {
        Self {
            lower: Real::NEG_INFINITY,
            upper: Real::INFINITY,
            velocity: Real::INFINITY,
            acceleration: Real::INFINITY,
            effort: Real::INFINITY,
        }
    }
}

/// A movable joint and its drive.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Joint name (unique in the model).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit axis in the joint frame.
    pub axis: Vector3<Real>,
    /// Placement of the joint frame (at `q = 0`) in the parent body's frame.
    pub origin: Transform,
    /// Position, speed, acceleration and torque limits.
    pub limits: JointLimits,
    /// Gear ratio, rotor inertia, friction and torque-speed law.
    pub actuator: Actuator,
}

/// A moving body: the link carried by one joint together with every link fixed to it.
/// Its frame is the joint frame (the URDF link frame of the joint's child link).
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Name of the joint's child link.
    pub name: String,
    /// Parent body; `None` for bodies attached to the fixed base (world).
    pub parent: Option<usize>,
    /// The joint connecting this body to its parent.
    pub joint: Joint,
    /// Inertia in the body frame, including links merged through fixed joints.
    pub inertia: SpatialInertia,
}

/// Index of a named frame in a [`Model`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId(pub usize);

/// A named frame rigidly attached to a body (or to the world).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Frame name (unique in the model). Every URDF link is a frame.
    pub name: String,
    /// The body it is attached to; `None` for the world (fixed base).
    pub body: Option<usize>,
    /// Placement of the frame in the body's frame.
    pub placement: Transform,
}

/// An immutable kinematic tree with dynamics parameters.
///
/// Bodies are stored in topological order (every parent before its children), so that index
/// `i` is at the same time the body, the joint and the velocity index. `nq == nv == dof`.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    name: String,
    bodies: Vec<Body>,
    frames: Vec<Frame>,
    gravity: Vector3<Real>,
    armature: Vec<Real>,
}

impl Model {
    /// Robot name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of movable joints (= length of q, v, a, tau).
    pub fn dof(&self) -> usize {
        self.bodies.len()
    }

    /// The bodies in topological order.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The joint of body `i`.
    pub fn joint(&self, i: usize) -> &Joint {
        &self.bodies[i].joint
    }

    /// Joint names in joint order.
    pub fn joint_names(&self) -> Vec<String> {
        self.bodies.iter().map(|b| b.joint.name.clone()).collect()
    }

    /// All named frames.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// The frame with id `id`.
    pub fn frame(&self, id: FrameId) -> Result<&Frame> {
        self.frames
            .get(id.0)
            .ok_or_else(|| ModelError::UnknownFrame {
                name: format!("#{}", id.0),
            })
    }

    /// Looks a frame up by name.
    pub fn frame_id(&self, name: &str) -> Result<FrameId> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .map(FrameId)
            .ok_or_else(|| ModelError::UnknownFrame {
                name: name.to_string(),
            })
    }

    /// The frame of the child link of the last movable joint (the usual tool frame of a serial
    /// arm, and the frame the dynamics fixtures use).
    pub fn last_body_frame(&self) -> Option<FrameId> {
        let last = self.bodies.len().checked_sub(1)?;
        self.frames
            .iter()
            .position(|f| f.body == Some(last) && f.name == self.bodies[last].name)
            .map(FrameId)
    }

    /// Gravity vector in world coordinates (m/s^2); default (0, 0, -9.81).
    pub fn gravity(&self) -> Vector3<Real> {
        self.gravity
    }

    /// The same model with another gravity vector (m/s^2, world coordinates).
    pub fn with_gravity(mut self, gravity: Vector3<Real>) -> Self {
        self.gravity = gravity;
        self
    }

    /// The same model with its fixed base placed at `base` in the world (the root link's frame
    /// in world coordinates). Useful for several arms sharing one world.
    pub fn with_base_pose(mut self, base: &Transform) -> Self {
        for b in &mut self.bodies {
            if b.parent.is_none() {
                b.joint.origin = base.compose(&b.joint.origin);
            }
        }
        for f in &mut self.frames {
            if f.body.is_none() {
                f.placement = base.compose(&f.placement);
            }
        }
        self
    }

    /// The same model with other actuators (length `dof`, joint order) and optionally other
    /// limits; the actuator data is validated like at build time.
    pub fn with_actuators(mut self, actuators: &[Actuator]) -> Result<Self> {
        check_len("actuators", self.dof(), actuators.len())?;
        for (b, a) in self.bodies.iter_mut().zip(actuators) {
            let mut joint = b.joint.clone();
            joint.actuator = *a;
            validate_joint(&mut joint)?;
            b.joint = joint;
        }
        self.armature = self
            .bodies
            .iter()
            .map(|b| b.joint.actuator.armature())
            .collect();
        Ok(self)
    }

    /// The same model with other joint limits (length `dof`, joint order), validated.
    pub fn with_limits(mut self, limits: &[JointLimits]) -> Result<Self> {
        check_len("limits", self.dof(), limits.len())?;
        for (b, l) in self.bodies.iter_mut().zip(limits) {
            let mut joint = b.joint.clone();
            joint.limits = *l;
            validate_joint(&mut joint)?;
            b.joint = joint;
        }
        Ok(self)
    }

    /// Reflected rotor inertia per joint (`gear_ratio^2 * rotor_inertia`), length `dof`.
    pub fn armature(&self) -> &[Real] {
        &self.armature
    }

    /// Friction torques at joint speeds `v` (length `dof`, rad/s or m/s) written into `out`
    /// (length `dof`, N m or N).
    pub fn friction_torques(&self, v: &[Real], out: &mut [Real]) -> Result<()> {
        self.check_vector("v", v)?;
        check_len("out", self.dof(), out.len())?;
        for ((o, b), &w) in out.iter_mut().zip(&self.bodies).zip(v) {
            *o = b.joint.actuator.friction_torque(w);
        }
        Ok(())
    }

    /// Admissible torque interval of joint `i` at joint speed `qdot` (see
    /// [`Actuator::torque_bounds`]), using the joint's effort as stall torque.
    pub fn torque_bounds(&self, i: usize, qdot: Real) -> (Real, Real) {
        let j = &self.bodies[i].joint;
        j.actuator.torque_bounds(j.limits.effort, qdot)
    }

    /// Fresh workspace buffers sized for this model.
    pub fn create_data(&self) -> Data {
        Data::new(self)
    }

    /// Checks a joint-space vector: length `dof`, all entries finite.
    pub fn check_vector(&self, what: &'static str, x: &[Real]) -> Result<()> {
        check_len(what, self.dof(), x.len())?;
        if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ModelError::NonFinite {
                what,
                index,
                joint: self.bodies[index].joint.name.clone(),
                value,
            });
        }
        Ok(())
    }

    /// Whether `anc` is `body` or one of its ancestors.
    pub fn supports(&self, anc: usize, body: usize) -> bool {
        let mut j = Some(body);
        while let Some(k) = j {
            if k == anc {
                return true;
            }
            if k < anc {
                return false;
            }
            j = self.bodies[k].parent;
        }
        false
    }
}

pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<()> {
    if expected != got {
        return Err(ModelError::DimensionMismatch {
            what,
            expected,
            got,
        });
    }
    Ok(())
}

/// Where a link or frame is attached while a model is being built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parent {
    /// The fixed base.
    World,
    /// A body already added (its index).
    Body(usize),
}

impl Parent {
    fn body(self) -> Option<usize> {
        match self {
            Parent::World => None,
            Parent::Body(i) => Some(i),
        }
    }
}

/// Builds a [`Model`] body by body. URDF import and inline chains both go through it, so the
/// validation lives in one place.
#[derive(Clone, Debug)]
pub struct ModelBuilder {
    name: String,
    bodies: Vec<Body>,
    frames: Vec<Frame>,
    gravity: Vector3<Real>,
}

/// Default gravity (m/s^2, world frame).
pub const DEFAULT_GRAVITY: [Real; 3] = [0.0, 0.0, -9.81];

impl ModelBuilder {
    /// An empty model named `name` with the world frame `world_frame` (the root link's name).
    pub fn new(name: &str, world_frame: &str) -> Self {
        Self {
            name: name.to_string(),
            bodies: Vec::new(),
            frames: vec![Frame {
                name: world_frame.to_string(),
                body: None,
                placement: Transform::identity(),
            }],
            gravity: Vector3::from(DEFAULT_GRAVITY),
        }
    }

    /// Sets the gravity vector (m/s^2, world coordinates).
    pub fn gravity(&mut self, g: Vector3<Real>) -> &mut Self {
        self.gravity = g;
        self
    }

    /// Adds a movable joint under `parent` carrying the link `link` with inertia `inertia`
    /// (mass, centre of mass and rotational inertia about it, in the link frame). Registers the
    /// link's frame. Returns the new body's index.
    pub fn add_joint(
        &mut self,
        parent: Parent,
        mut joint: Joint,
        link: &str,
        inertia: SpatialInertia,
    ) -> Result<usize> {
        if let Parent::Body(p) = parent
            && p >= self.bodies.len()
        {
            return Err(ModelError::BadTree {
                reason: format!(
                    "joint '{}' names parent body #{p}, which does not exist",
                    joint.name
                ),
            });
        }
        if self.bodies.iter().any(|b| b.joint.name == joint.name) {
            return Err(ModelError::BadJoint {
                joint: joint.name.clone(),
                reason: "a joint with this name already exists".into(),
            });
        }
        validate_joint(&mut joint)?;
        validate_inertia(link, &inertia)?;
        let index = self.bodies.len();
        self.bodies.push(Body {
            name: link.to_string(),
            parent: parent.body(),
            joint,
            inertia,
        });
        self.add_frame(link, Parent::Body(index), Transform::identity())?;
        Ok(index)
    }

    /// Attaches a link rigidly (fixed joint) to `parent` at `placement`: its inertia is merged
    /// into the parent body (ignored for the world) and its frame registered.
    pub fn add_fixed_link(
        &mut self,
        parent: Parent,
        placement: Transform,
        link: &str,
        inertia: SpatialInertia,
    ) -> Result<()> {
        validate_inertia(link, &inertia)?;
        if let Parent::Body(p) = parent {
            let body = self.bodies.get_mut(p).ok_or_else(|| ModelError::BadTree {
                reason: format!("link '{link}' is fixed to body #{p}, which does not exist"),
            })?;
            body.inertia = body.inertia.add(&placement.inertia_to_parent(&inertia));
        }
        self.add_frame(link, parent, placement)
    }

    /// Adds a named frame on `parent` at `placement` (in the parent body's frame).
    pub fn add_frame(&mut self, name: &str, parent: Parent, placement: Transform) -> Result<()> {
        if self.frames.iter().any(|f| f.name == name) {
            return Err(ModelError::BadTree {
                reason: format!("two frames (links) are named '{name}'"),
            });
        }
        if let Parent::Body(p) = parent
            && p >= self.bodies.len()
        {
            return Err(ModelError::BadTree {
                reason: format!("frame '{name}' names body #{p}, which does not exist"),
            });
        }
        self.frames.push(Frame {
            name: name.to_string(),
            body: parent.body(),
            placement,
        });
        Ok(())
    }

    /// Placement of a frame already added, in its body's frame, and its body.
    pub fn frame(&self, name: &str) -> Option<(Parent, Transform)> {
        self.frames
            .iter()
            .find(|f| f.name == name)
            .map(|f| (f.body.map_or(Parent::World, Parent::Body), f.placement))
    }

    /// Finishes the model.
    pub fn build(self) -> Result<Model> {
        if !self.gravity.iter().all(|g| g.is_finite()) {
            return Err(ModelError::BadTree {
                reason: format!("gravity {:?} is not finite", self.gravity.as_slice()),
            });
        }
        let armature = self
            .bodies
            .iter()
            .map(|b| b.joint.actuator.armature())
            .collect();
        Ok(Model {
            name: self.name,
            bodies: self.bodies,
            frames: self.frames,
            gravity: self.gravity,
            armature,
        })
    }
}

fn bad_joint(joint: &Joint, reason: String) -> ModelError {
    ModelError::BadJoint {
        joint: joint.name.clone(),
        reason,
    }
}

fn validate_joint(joint: &mut Joint) -> Result<()> {
    let n = joint.axis.norm();
    if !n.is_finite() || n < 1e-12 {
        return Err(bad_joint(
            joint,
            format!("axis {:?} is zero or not finite", joint.axis.as_slice()),
        ));
    }
    joint.axis /= n;
    if !joint
        .origin
        .rot
        .iter()
        .chain(joint.origin.pos.iter())
        .all(|x| x.is_finite())
    {
        return Err(bad_joint(joint, "origin is not finite".into()));
    }
    let l = joint.limits;
    if l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper {
        return Err(bad_joint(
            joint,
            format!("position limits lower = {} > upper = {}", l.lower, l.upper),
        ));
    }
    for (name, v) in [
        ("velocity", l.velocity),
        ("acceleration", l.acceleration),
        ("effort", l.effort),
    ] {
        if v.is_nan() || v <= 0.0 {
            return Err(bad_joint(
                joint,
                format!("{name} limit {v} must be positive (use infinity for none)"),
            ));
        }
    }
    let a = &joint.actuator;
    for (name, v) in [
        ("gear_ratio", a.gear_ratio),
        ("rotor_inertia", a.rotor_inertia),
        ("viscous_friction", a.viscous_friction),
        ("coulomb_friction", a.coulomb_friction),
    ] {
        if !v.is_finite() || v < 0.0 {
            return Err(bad_joint(
                joint,
                format!("actuator {name} = {v} must be finite and non-negative"),
            ));
        }
    }
    if let crate::TorqueSpeedLaw::Linear { no_load_speed, .. } = a.torque_speed
        && (!no_load_speed.is_finite() || no_load_speed <= 0.0)
    {
        return Err(bad_joint(
            joint,
            format!("torque-speed law no_load_speed = {no_load_speed} must be finite and positive"),
        ));
    }
    Ok(())
}

/// Relative tolerance for the positive semi-definiteness and triangle inequality of inertias.
pub const INERTIA_TOLERANCE: Real = 1e-9;

/// Checks that a link's inertia is physically possible: finite, non-negative mass, rotational
/// inertia about the centre of mass symmetric positive semi-definite and satisfying the
/// triangle inequality of principal moments. Massless, inertia-free links are allowed (frames).
pub fn validate_inertia(link: &str, inertia: &SpatialInertia) -> Result<()> {
    let bad = |reason: String| ModelError::BadInertia {
        link: link.to_string(),
        reason,
    };
    let m = inertia.mass;
    if !m.is_finite() {
        return Err(bad(format!("mass {m} is not finite")));
    }
    if m < 0.0 {
        return Err(bad(format!("mass {m} kg is negative")));
    }
    if !inertia
        .first_moment
        .iter()
        .chain(inertia.rot_inertia.iter())
        .all(|x| x.is_finite())
    {
        return Err(bad("centre of mass or inertia tensor is not finite".into()));
    }
    let ic: Matrix3<Real> = inertia.inertia_at_com();
    let scale = ic.abs().max().max(Real::MIN_POSITIVE);
    if (ic - ic.transpose()).abs().max() > INERTIA_TOLERANCE * scale {
        return Err(bad("inertia tensor is not symmetric".into()));
    }
    let eig = SymmetricEigen::new(ic).eigenvalues;
    let tol = INERTIA_TOLERANCE * scale;
    if eig.iter().any(|&e| e < -tol) {
        return Err(bad(format!(
            "inertia tensor is not positive semi-definite (principal moments {:.6e}, {:.6e}, {:.6e} kg m^2)",
            eig[0], eig[1], eig[2]
        )));
    }
    for k in 0..3 {
        let (a, b, c) = (eig[k], eig[(k + 1) % 3], eig[(k + 2) % 3]);
        if a + b < c - tol {
            return Err(bad(format!(
                "principal moments {a:.6e} + {b:.6e} < {c:.6e} kg m^2 violate the triangle inequality"
            )));
        }
    }
    Ok(())
}
