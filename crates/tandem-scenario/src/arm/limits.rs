//! `[limits]` -> tandem-topp constraints, and the resolved numbers (for plots and checks).

use crate::error::Result;
use crate::sections::LimitsSpec;
use crate::source::SourceFile;
use crate::values::{LimitSpec, TorqueSpeedChoice};
use std::sync::Arc;
use tandem_model::{Actuator, Model, TorqueSpeedLaw};
use tandem_topp::constraints::{
    CartesianSpeed, JointAcceleration, JointTorque, JointVelocity, TorqueOptions,
};
use tandem_topp::{Constraint, Discretization};
use toml::Spanned;

/// Per-joint bounds `lower[j] <= value <= upper[j]` (infinite = no limit).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Bounds {
    /// Lower bounds (length dof).
    pub lower: Vec<f64>,
    /// Upper bounds (length dof).
    pub upper: Vec<f64>,
}

/// The limits as planned with: the numbers, for plots, checks and the summary.
#[derive(Clone, Debug)]
pub struct ResolvedLimits {
    /// Joint velocity bounds (rad/s or m/s).
    pub velocity: Option<Bounds>,
    /// Joint acceleration bounds (rad/s^2 or m/s^2).
    pub acceleration: Option<Bounds>,
    /// Joint torque bounds at rest (N m or N); with a torque-speed law, the stall torques.
    pub torque: Option<Bounds>,
    /// Whether torque limits follow the model's torque-speed laws.
    pub speed_law: bool,
    /// Whether drive torques include the model's friction.
    pub friction: bool,
    /// Cartesian speed limits: frame, its name, m/s.
    pub cartesian: Vec<(tandem_model::FrameId, String, f64)>,
    /// How acceleration limits are imposed on a stage.
    pub acceleration_discretization: Discretization,
    /// How torque limits are imposed on a stage.
    pub torque_discretization: Discretization,
}

impl ResolvedLimits {
    /// The limits as tandem-topp's independent checker takes them (`model` is the robot of
    /// the torque and Cartesian speed limits; `problem` gives the path and the boundary path
    /// speeds), with the robot's joint ranges and the boundary's joint speeds.
    pub fn checker_limits(
        &self,
        model: &Arc<Model>,
        problem: &tandem_topp::Problem,
    ) -> tandem_topp::Result<tandem_topp::checker::Limits> {
        use tandem_topp::checker::{Limit, Limits};
        let mut l = Limits::new(model.joint_names()).with_path(problem.path.clone());
        l.push_joint_positions(0..model.dof(), model)?;
        if let Some(b) = &self.velocity {
            l.push(Limit::JointVelocity {
                lower: b.lower.clone(),
                upper: b.upper.clone(),
            })?;
        }
        if let Some(b) = &self.acceleration {
            l.push(Limit::JointAcceleration {
                lower: b.lower.clone(),
                upper: b.upper.clone(),
                discretization: self.acceleration_discretization,
            })?;
        }
        if let Some(b) = &self.torque {
            l.push(Limit::JointTorque {
                model: model.clone(),
                lower: b.lower.clone(),
                upper: b.upper.clone(),
                friction: self.friction,
                speed_law: self.speed_law,
                discretization: self.torque_discretization,
            })?;
        }
        for (frame, _, max) in &self.cartesian {
            l.push(Limit::CartesianSpeed {
                model: model.clone(),
                frame: *frame,
                max_speed: *max,
            })?;
        }
        let boundary =
            l.boundary_of_path(problem.path.as_ref(), problem.sd_start, problem.sd_end)?;
        Ok(l.with_boundary(boundary))
    }
}

/// Resolves a limit spec against the model's own limits (`model_values`, per joint, infinite
/// where the description has none).
fn resolve(
    source: &SourceFile,
    field: &str,
    spec: &Spanned<LimitSpec>,
    model: &Model,
    model_values: &[f64],
) -> Result<Option<Bounds>> {
    let n = model.dof();
    let (lower, upper) = match spec.get_ref() {
        LimitSpec::None => return Ok(None),
        LimitSpec::FromModel { scale } => {
            if let Some(j) = model_values.iter().position(|v| !v.is_finite()) {
                return Err(source.error_at(
                    spec,
                    format!(
                        "limits.{field} = \"model\": the robot description gives no {field} limit for joint '{}'; give numbers (one for every joint, or a list)",
                        model.joint(j).name
                    ),
                ));
            }
            let upper: Vec<f64> = model_values.iter().map(|v| v * scale).collect();
            (upper.iter().map(|v| -v).collect(), upper)
        }
        LimitSpec::Symmetric(v) => {
            let upper = v
                .resolve(&format!("limits.{field}"), n)
                .map_err(|m| source.error_at(spec, m))?;
            (upper.iter().map(|v| -v).collect(), upper)
        }
        LimitSpec::Bounds { lower, upper } => {
            let lo = lower
                .resolve(&format!("limits.{field}.lower"), n)
                .map_err(|m| source.error_at(spec, m))?;
            let hi = upper
                .resolve(&format!("limits.{field}.upper"), n)
                .map_err(|m| source.error_at(spec, m))?;
            for j in 0..n {
                if lo[j] > hi[j] {
                    return Err(source.error_at(
                        spec,
                        format!(
                            "limits.{field}.lower[{j}] = {} is above limits.{field}.upper[{j}] = {} (joint '{}')",
                            lo[j],
                            hi[j],
                            model.joint(j).name
                        ),
                    ));
                }
                if lo[j] > 0.0 || hi[j] < 0.0 {
                    return Err(source.error_at(
                        spec,
                        format!(
                            "limits.{field} of joint '{}' is [{}, {}], which excludes zero: the robot could not stand still",
                            model.joint(j).name,
                            lo[j],
                            hi[j]
                        ),
                    ));
                }
            }
            (lo, hi)
        }
    };
    Ok(Some(Bounds { lower, upper }))
}

/// The actuators with the `torque_speed` law of `[limits]` applied, when it changes them.
/// `velocity` are the effective velocity limits (for `fraction_at_velocity_limit`).
pub fn torque_speed_actuators(
    source: &SourceFile,
    limits: &LimitsSpec,
    model: &Model,
    velocity: Option<&Bounds>,
) -> Result<Option<Vec<Actuator>>> {
    let Some(choice) = &limits.torque_speed else {
        return Ok(None);
    };
    let n = model.dof();
    match choice.get_ref() {
        TorqueSpeedChoice::Model | TorqueSpeedChoice::Constant => Ok(None),
        TorqueSpeedChoice::Linear(law) => {
            let braking = law.braking.unwrap_or_default();
            let w0: Vec<f64> = match (&law.no_load_speed, &law.fraction_at_velocity_limit) {
                (Some(w), _) => w
                    .resolve("limits.torque_speed.no_load_speed", n)
                    .map_err(|m| source.error_at(choice, m))?,
                (None, Some(f)) => {
                    let f = f
                        .resolve("limits.torque_speed.fraction_at_velocity_limit", n)
                        .map_err(|m| source.error_at(choice, m))?;
                    let mut out = Vec::with_capacity(n);
                    for (j, fj) in f.iter().enumerate() {
                        let v = velocity
                            .map(|b| b.upper[j].min(-b.lower[j]))
                            .unwrap_or(model.joint(j).limits.velocity);
                        if !v.is_finite() {
                            return Err(source.error_at(
                                choice,
                                format!(
                                    "limits.torque_speed.fraction_at_velocity_limit needs a velocity limit for joint '{}' (limits.velocity or the robot description)",
                                    model.joint(j).name
                                ),
                            ));
                        }
                        out.push(v / (1.0 - fj));
                    }
                    out
                }
                (None, None) => {
                    return Err(source.error_at(
                        choice,
                        "limits.torque_speed: a linear law needs no_load_speed or fraction_at_velocity_limit",
                    ));
                }
            };
            Ok(Some(
                (0..n)
                    .map(|j| Actuator {
                        torque_speed: TorqueSpeedLaw::Linear {
                            no_load_speed: w0[j],
                            braking,
                        },
                        ..model.joint(j).actuator
                    })
                    .collect(),
            ))
        }
    }
}

/// The velocity bounds only (needed before the model is final, for torque-speed laws).
pub fn velocity_bounds(
    source: &SourceFile,
    limits: &LimitsSpec,
    model: &Model,
) -> Result<Option<Bounds>> {
    let values: Vec<f64> = model
        .bodies()
        .iter()
        .map(|b| b.joint.limits.velocity)
        .collect();
    match &limits.velocity {
        Some(v) => resolve(source, "velocity", v, model, &values),
        None => Ok(None),
    }
}

/// The constraints of `[limits]` on `model` (final: actuators set, base placed).
/// `default_frame` is the frame Cartesian speed limits use when they name none.
pub fn build_constraints(
    source: &SourceFile,
    limits: &LimitsSpec,
    model: &Arc<Model>,
    default_frame: Option<tandem_model::FrameId>,
) -> Result<(Vec<Arc<dyn Constraint>>, ResolvedLimits)> {
    let names = model.joint_names();
    let mut out: Vec<Arc<dyn Constraint>> = Vec::new();
    let mut resolved = ResolvedLimits {
        velocity: None,
        acceleration: None,
        torque: None,
        speed_law: false,
        friction: limits.friction,
        cartesian: Vec::new(),
        acceleration_discretization: Discretization::Interpolation,
        torque_discretization: Discretization::Interpolation,
    };
    resolved.velocity = velocity_bounds(source, limits, model)?;
    if let Some(b) = &resolved.velocity {
        out.push(Arc::new(JointVelocity::new(
            names.clone(),
            b.lower.clone(),
            b.upper.clone(),
        )));
    }
    if let Some(a) = &limits.acceleration {
        let values: Vec<f64> = model
            .bodies()
            .iter()
            .map(|b| b.joint.limits.acceleration)
            .collect();
        resolved.acceleration = resolve(source, "acceleration", a, model, &values)?;
        if let Some(b) = &resolved.acceleration {
            let d = limits
                .acceleration_discretization
                .unwrap_or(Discretization::Interpolation);
            resolved.acceleration_discretization = d;
            out.push(Arc::new(JointAcceleration::new(
                names.clone(),
                b.lower.clone(),
                b.upper.clone(),
                d,
            )));
        }
    }
    let speed_law = !matches!(
        limits.torque_speed.as_ref().map(|t| t.get_ref()),
        Some(TorqueSpeedChoice::Constant)
    );
    if let Some(t) = &limits.torque {
        let values: Vec<f64> = model
            .bodies()
            .iter()
            .map(|b| b.joint.limits.effort)
            .collect();
        resolved.torque = resolve(source, "torque", t, model, &values)?;
        if let Some(b) = &resolved.torque {
            let d = limits
                .torque_discretization
                .unwrap_or(Discretization::Interpolation);
            resolved.torque_discretization = d;
            out.push(Arc::new(JointTorque::new(
                model.clone(),
                b.lower.clone(),
                b.upper.clone(),
                TorqueOptions {
                    discretization: d,
                    friction: limits.friction,
                    speed_law,
                },
            )));
            resolved.speed_law =
                speed_law && (0..model.dof()).any(|j| model.joint(j).actuator.is_speed_dependent());
        }
    } else if limits.torque_speed.is_some() {
        return Err(source.error(
            "limits.torque_speed is given but limits.torque is not: a torque-speed law scales the torque limits, so give limits.torque too",
        ));
    }
    for c in &limits.cartesian_speed.0 {
        let frame = match &c.frame {
            Some(name) => model.frame_id(name).map_err(|_| {
                let names: Vec<String> = model.frames().iter().map(|f| f.name.clone()).collect();
                let refs: Vec<&str> = names.iter().map(String::as_str).collect();
                source.error(format!(
                    "limits.cartesian_speed.frame = '{name}': the robot has no such frame{}",
                    crate::suggest::did_you_mean(name, &refs)
                ))
            })?,
            None => default_frame
                .or_else(|| model.last_body_frame())
                .ok_or_else(|| source.error("limits.cartesian_speed: name a frame"))?,
        };
        if !(c.max.is_finite() && c.max > 0.0) {
            return Err(source.error(format!(
                "limits.cartesian_speed.max = {}: must be a positive speed (m/s)",
                c.max
            )));
        }
        let name = model
            .frame(frame)
            .map(|f| f.name.clone())
            .unwrap_or_default();
        out.push(Arc::new(CartesianSpeed::new(model.clone(), frame, c.max)));
        resolved.cartesian.push((frame, name, c.max));
    }
    if out.is_empty() {
        return Err(source.error(
            "[limits]: no limits given, so the path could be traversed in no time; give at least one of velocity, acceleration, torque, cartesian_speed",
        ));
    }
    Ok((out, resolved))
}
