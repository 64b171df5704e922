//! Which limits to plan with: each kind from the robot model or given per joint.

use crate::error::Result;
use crate::{
    CartesianSpeed, Constraint, Discretization, JointAcceleration, JointTorque, JointVelocity,
    Model, Real, ToppError, TorqueOptions,
};
use std::fmt;
use std::sync::Arc;

/// Where the bounds of one kind of joint limit come from.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub enum Bound {
    /// No limit of this kind.
    #[default]
    Unlimited,
    /// The robot description's symmetric limits `|v_j| <= limit_j`: `velocity` (rad/s or m/s),
    /// `acceleration` (rad/s^2 or m/s^2) or `effort` (N m or N) of every joint's
    /// [`crate::model::JointLimits`]. Every joint must have one: a joint without (URDF files have
    /// no acceleration limits, a URDF `velocity` or `effort` of 0 means none) is an error
    /// naming it.
    FromModel,
    /// `lower[j] <= v_j <= upper[j]` for every joint `j`, in the model's joint order (length
    /// dof each, same units as [`Bound::FromModel`]; an infinite entry means no limit on that
    /// joint).
    PerJoint {
        /// Lower bounds (length dof).
        lower: Vec<Real>,
        /// Upper bounds (length dof).
        upper: Vec<Real>,
    },
}

impl Bound {
    /// Symmetric bounds `|v_j| <= max[j]` (length dof).
    pub fn symmetric(max: impl Into<Vec<Real>>) -> Self {
        let upper = max.into();
        Bound::PerJoint {
            lower: upper.iter().map(|v| -v).collect(),
            upper,
        }
    }
}

/// A limit on the linear speed of a named frame's origin.
#[derive(Clone, Debug, PartialEq)]
pub struct CartesianLimit {
    /// The frame's name in the model (a URDF link name, e.g. `"panda_hand"`).
    pub frame: String,
    /// The largest speed (m/s, > 0).
    pub max_speed: Real,
}

/// The limits of a plan, kind by kind, before they meet a model: [`Limits::constraints`] turns
/// them into tandem-topp constraints on a model. Built in steps:
///
/// ```
/// use tandem::Limits;
/// // The model's velocity and torque limits, Franka's acceleration limits (rad/s^2).
/// let limits = Limits::new()
///     .velocity_from_model()
///     .acceleration_symmetric([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])
///     .torque_from_model();
/// assert_eq!(limits.velocity, tandem::Bound::FromModel);
/// ```
///
/// Vectors have one entry per joint (length dof) in the model's joint order
/// ([`Model::joint_names`]); their lengths and values are checked against the model by
/// [`Limits::constraints`] (and so by [`crate::plan`]).
#[derive(Clone)]
pub struct Limits {
    /// Joint velocity limits (rad/s or m/s). Default none.
    pub velocity: Bound,
    /// Joint acceleration limits (rad/s^2 or m/s^2). Default none.
    pub acceleration: Bound,
    /// Joint torque (force) limits (N m or N), through the model's inverse dynamics. Default
    /// none.
    pub torque: Bound,
    /// How acceleration limits are imposed on a stage. Default
    /// [`Discretization::Interpolation`] (as [`JointAcceleration::symmetric`]).
    pub acceleration_discretization: Discretization,
    /// Discretization, friction and torque-speed laws of the torque limits. Default
    /// [`TorqueOptions::default`] (collocation, with the model's friction and torque-speed
    /// laws). `friction` also decides whether the trajectory's torques include friction.
    pub torque_options: TorqueOptions,
    /// Cartesian speed limits. Default none.
    pub cartesian_speed: Vec<CartesianLimit>,
    /// Further constraints of any kind (written for the model's dof), added as they are.
    pub extra: Vec<Arc<dyn Constraint>>,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            velocity: Bound::Unlimited,
            acceleration: Bound::Unlimited,
            torque: Bound::Unlimited,
            acceleration_discretization: Discretization::Interpolation,
            torque_options: TorqueOptions::default(),
            cartesian_speed: Vec::new(),
            extra: Vec::new(),
        }
    }
}

impl fmt::Debug for Limits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let extra: Vec<&str> = self.extra.iter().map(|c| c.name()).collect();
        f.debug_struct("Limits")
            .field("velocity", &self.velocity)
            .field("acceleration", &self.acceleration)
            .field("torque", &self.torque)
            .field(
                "acceleration_discretization",
                &self.acceleration_discretization,
            )
            .field("torque_options", &self.torque_options)
            .field("cartesian_speed", &self.cartesian_speed)
            .field("extra", &extra)
            .finish()
    }
}

impl Limits {
    /// No limits yet (planning needs at least one).
    pub fn new() -> Self {
        Self::default()
    }

    /// Velocity, acceleration and torque limits all from the model ([`Bound::FromModel`]).
    /// URDF files carry no acceleration limits (except URDF 1.2's `acceleration` attribute):
    /// for them use [`Limits::acceleration_symmetric`] or [`Limits::acceleration_bounds`].
    pub fn from_model() -> Self {
        Self::new()
            .velocity_from_model()
            .acceleration_from_model()
            .torque_from_model()
    }

    /// Sets the velocity limits.
    pub fn velocity(mut self, bound: Bound) -> Self {
        self.velocity = bound;
        self
    }

    /// The model's velocity limits `|qdot_j| <= velocity_j` (rad/s or m/s).
    pub fn velocity_from_model(self) -> Self {
        self.velocity(Bound::FromModel)
    }

    /// `|qdot_j| <= max[j]` (rad/s or m/s, length dof).
    pub fn velocity_symmetric(self, max: impl Into<Vec<Real>>) -> Self {
        self.velocity(Bound::symmetric(max))
    }

    /// `lower[j] <= qdot_j <= upper[j]` (rad/s or m/s, length dof each).
    pub fn velocity_bounds(self, lower: impl Into<Vec<Real>>, upper: impl Into<Vec<Real>>) -> Self {
        self.velocity(Bound::PerJoint {
            lower: lower.into(),
            upper: upper.into(),
        })
    }

    /// Sets the acceleration limits.
    pub fn acceleration(mut self, bound: Bound) -> Self {
        self.acceleration = bound;
        self
    }

    /// The model's acceleration limits `|qddot_j| <= acceleration_j` (rad/s^2 or m/s^2).
    pub fn acceleration_from_model(self) -> Self {
        self.acceleration(Bound::FromModel)
    }

    /// `|qddot_j| <= max[j]` (rad/s^2 or m/s^2, length dof).
    pub fn acceleration_symmetric(self, max: impl Into<Vec<Real>>) -> Self {
        self.acceleration(Bound::symmetric(max))
    }

    /// `lower[j] <= qddot_j <= upper[j]` (rad/s^2 or m/s^2, length dof each).
    pub fn acceleration_bounds(
        self,
        lower: impl Into<Vec<Real>>,
        upper: impl Into<Vec<Real>>,
    ) -> Self {
        self.acceleration(Bound::PerJoint {
            lower: lower.into(),
            upper: upper.into(),
        })
    }

    /// Sets how acceleration limits are imposed on a stage.
    pub fn acceleration_discretization(mut self, discretization: Discretization) -> Self {
        self.acceleration_discretization = discretization;
        self
    }

    /// Sets the torque limits.
    pub fn torque(mut self, bound: Bound) -> Self {
        self.torque = bound;
        self
    }

    /// The model's effort limits `|tau_j| <= effort_j` (N m or N; the stall torques when the
    /// model's actuators have torque-speed laws).
    pub fn torque_from_model(self) -> Self {
        self.torque(Bound::FromModel)
    }

    /// `|tau_j| <= max[j]` (N m or N, length dof).
    pub fn torque_symmetric(self, max: impl Into<Vec<Real>>) -> Self {
        self.torque(Bound::symmetric(max))
    }

    /// `lower[j] <= tau_j <= upper[j]` (N m or N, length dof each; a torque-speed law needs
    /// `lower = -upper`).
    pub fn torque_bounds(self, lower: impl Into<Vec<Real>>, upper: impl Into<Vec<Real>>) -> Self {
        self.torque(Bound::PerJoint {
            lower: lower.into(),
            upper: upper.into(),
        })
    }

    /// Sets the torque limits' discretization, friction and torque-speed options.
    pub fn torque_options(mut self, options: TorqueOptions) -> Self {
        self.torque_options = options;
        self
    }

    /// Adds `|v| <= max_speed` (m/s) for the origin of the model's frame `frame`.
    pub fn cartesian_speed(mut self, frame: &str, max_speed: Real) -> Self {
        self.cartesian_speed.push(CartesianLimit {
            frame: frame.to_string(),
            max_speed,
        });
        self
    }

    /// Adds a constraint of any kind (written for the model's dof).
    pub fn constraint(mut self, constraint: Arc<dyn Constraint>) -> Self {
        self.extra.push(constraint);
        self
    }

    /// The constraints on `model`, in the order velocity, acceleration, torque, Cartesian
    /// speeds, extras, each checked against the model's dof ([`Constraint::check`]).
    ///
    /// Errors: no limits at all (the path could be traversed in no time); a
    /// [`Bound::FromModel`] joint the model gives no such limit (named, e.g.
    /// `limits.acceleration[0] (panda_joint1)`); vectors whose length is not the dof, NaN,
    /// `lower > upper`; an unknown frame or a non-positive Cartesian speed.
    pub fn constraints(&self, model: &Arc<Model>) -> Result<Vec<Arc<dyn Constraint>>> {
        self.constraints_for(JointsOf::Model(model))
    }

    /// The constraints without a robot model, for a path of `dof` joints (named `joint_1`
    /// ... `joint_dof` in messages): per-joint velocity and acceleration limits and extra
    /// constraints only, as toppra plans a kinematic problem.
    ///
    /// Errors: as [`Limits::constraints`], and a limit that needs a model (from the model,
    /// torque, Cartesian speed), named.
    pub fn kinematic_constraints(&self, dof: usize) -> Result<Vec<Arc<dyn Constraint>>> {
        self.constraints_for(JointsOf::Path(dof))
    }

    fn constraints_for(&self, joints: JointsOf<'_>) -> Result<Vec<Arc<dyn Constraint>>> {
        let (names, dof) = match joints {
            JointsOf::Model(m) => (m.joint_names(), m.dof()),
            JointsOf::Path(dof) => ((1..=dof).map(|j| format!("joint_{j}")).collect(), dof),
        };
        let model = match joints {
            JointsOf::Model(m) => Some(m),
            JointsOf::Path(_) => None,
        };
        // A limit that only a model can give, refused by name when there is none.
        let needs_model = |what: &str| -> Result<&Arc<Model>> {
            model.ok_or_else(|| {
                ToppError::Unsupported(format!(
                    "limits.{what}: needs a robot model (plan with a robot, or give per-joint \
                     velocity and acceleration limits only)"
                ))
                .into()
            })
        };
        let mut out: Vec<Arc<dyn Constraint>> = Vec::new();
        match &self.velocity {
            Bound::Unlimited => {}
            Bound::FromModel => {
                let model = needs_model("velocity (from the model)")?;
                let c = JointVelocity::from_model(model);
                all_finite("velocity", model, c.bounds().1)?;
                out.push(Arc::new(c));
            }
            Bound::PerJoint { lower, upper } => out.push(Arc::new(JointVelocity::new(
                names.clone(),
                lower.clone(),
                upper.clone(),
            ))),
        }
        let d = self.acceleration_discretization;
        match &self.acceleration {
            Bound::Unlimited => {}
            Bound::FromModel => {
                let model = needs_model("acceleration (from the model)")?;
                let c = JointAcceleration::from_model(model, d);
                all_finite("acceleration", model, c.bounds().1)?;
                out.push(Arc::new(c));
            }
            Bound::PerJoint { lower, upper } => out.push(Arc::new(JointAcceleration::new(
                names.clone(),
                lower.clone(),
                upper.clone(),
                d,
            ))),
        }
        let o = self.torque_options;
        match &self.torque {
            Bound::Unlimited => {}
            Bound::FromModel => {
                let model = needs_model("torque")?;
                let c = JointTorque::from_model(model.clone(), o);
                all_finite("torque", model, c.bounds().1)?;
                out.push(Arc::new(c));
            }
            Bound::PerJoint { lower, upper } => out.push(Arc::new(JointTorque::new(
                needs_model("torque")?.clone(),
                lower.clone(),
                upper.clone(),
                o,
            ))),
        }
        for c in &self.cartesian_speed {
            let model = needs_model("cartesian_speed")?;
            let frame = model.frame_id(&c.frame)?;
            out.push(Arc::new(CartesianSpeed::new(
                model.clone(),
                frame,
                c.max_speed,
            )));
        }
        out.extend(self.extra.iter().cloned());
        if out.is_empty() {
            return Err(ToppError::BadValue {
                what: "limits (number given)".into(),
                value: 0.0,
                reason: "with no limits the path could be traversed in no time: give at least one of velocity, acceleration, torque, cartesian_speed".into(),
            }
            .into());
        }
        for c in &out {
            c.check(dof)?;
        }
        Ok(out)
    }
}

/// Whose joints the limits are on: a model's, or a path's without a model.
#[derive(Clone, Copy)]
enum JointsOf<'a> {
    Model(&'a Arc<Model>),
    Path(usize),
}

/// `Err` naming the first joint whose model limit of `kind` is missing (infinite).
fn all_finite(kind: &str, model: &Model, upper: &[Real]) -> Result<()> {
    match upper.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(j) => Err(ToppError::BadValue {
            what: format!("limits.{kind}[{j}] ({})", model.joint(j).name),
            value: upper[j],
            reason: format!(
                "taken from the model, whose description gives this joint no {kind} limit: give the {kind} limits per joint (an infinite entry means no limit)"
            ),
        }
        .into()),
    }
}
