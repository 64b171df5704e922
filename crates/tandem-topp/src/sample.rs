//! Seeded random problems for tests and benchmarks: random robots (from
//! `tandem_model::sample`), random waypoints through a not-a-knot spline, and limits scaled so
//! that they bind. Nothing here is tuned to the fixture problems.

use crate::Real;
use crate::constraints::{JointAcceleration, JointTorque, JointVelocity, TorqueOptions};
use crate::error::{Result, ToppError};
use crate::problem::Problem;
use crate::rows::Discretization;
use std::sync::Arc;
use tandem_model::chain::TorqueSpeedSpec;
use tandem_model::sample::{RandomChainOptions, SplitMix64, random_chain};
use tandem_model::{BrakingQuadrant, Model, gravity_torques};
use tandem_path::{CubicSpline, Path, uniform_knots};

/// What to put in a random problem.
#[derive(Clone, Copy, Debug)]
pub struct RandomProblemOptions {
    /// Joints of the random robot.
    pub dof: usize,
    /// Waypoints of the spline (>= 2).
    pub waypoints: usize,
    /// Add joint velocity limits.
    pub velocity: bool,
    /// Add joint acceleration limits (interpolation).
    pub acceleration: bool,
    /// Add joint torque limits: `torque_margin` times the largest gravity torque along the path
    /// (so that the path is feasible at low speed and the limit binds when moving).
    pub torque: bool,
    /// See [`RandomProblemOptions::torque`]; > 1.
    pub torque_margin: Real,
    /// Give every joint a linear torque-speed law (symmetric braking) with this no-load speed
    /// as a multiple of the joint's velocity limit (None: constant limits).
    pub speed_law: Option<Real>,
    /// Boundary path speeds.
    pub sd_start: Real,
    /// See [`RandomProblemOptions::sd_start`].
    pub sd_end: Real,
}

impl Default for RandomProblemOptions {
    fn default() -> Self {
        Self {
            dof: 4,
            waypoints: 5,
            velocity: true,
            acceleration: false,
            torque: true,
            torque_margin: 1.6,
            speed_law: None,
            sd_start: 0.0,
            sd_end: 0.0,
        }
    }
}

impl RandomProblemOptions {
    /// The mix the randomized tests draw: `2 + seed % 5` joints, acceleration limits for even
    /// seeds, the rest default.
    pub fn mixed(seed: u64) -> Self {
        Self {
            dof: 2 + (seed as usize % 5),
            acceleration: seed.is_multiple_of(2),
            ..Self::default()
        }
    }
}

/// A random robot and path with limits, from `seed`.
pub fn random_problem(seed: u64, opts: &RandomProblemOptions) -> Result<Problem> {
    let mut chain = random_chain(
        seed,
        &RandomChainOptions {
            dof: opts.dof,
            prismatic_probability: 0.15,
            fixed_link_probability: 0.2,
            branch_probability: 0.0,
            actuators: true,
        },
    );
    if let Some(factor) = opts.speed_law {
        for j in &mut chain.joints {
            if let Some(v) = j.limits.velocity {
                j.actuator.torque_speed = Some(TorqueSpeedSpec::Linear {
                    no_load_speed: Some(factor * v),
                    motor_no_load_speed: None,
                    fraction_at_velocity_limit: None,
                    braking: BrakingQuadrant::Symmetric,
                });
            }
        }
    }
    let model = Arc::new(chain.build()?);
    let mut rng = SplitMix64::new(seed ^ 0x005E_ED0F_7099);
    let n = model.dof();
    let waypoints: Vec<Vec<Real>> = (0..opts.waypoints.max(2))
        .map(|_| rng.vector(n, -1.2, 1.2))
        .collect();
    let spline = CubicSpline::not_a_knot(&uniform_knots(waypoints.len()), &waypoints)
        .map_err(|e| ToppError::Path(e.to_string()))?;
    let path: Arc<dyn Path> = Arc::new(spline);
    let mut problem = Problem::new(path.clone())
        .with_model(model.clone())
        .with_boundary(opts.sd_start, opts.sd_end);
    if opts.velocity {
        problem = problem.with_constraint(Arc::new(JointVelocity::from_model(&model)));
    }
    if opts.acceleration {
        problem = problem.with_constraint(Arc::new(JointAcceleration::from_model(
            &model,
            Discretization::Interpolation,
        )));
    }
    if opts.torque {
        let limit = gravity_torque_limits(&model, path.as_ref(), opts.torque_margin)?;
        let lower = limit.iter().map(|t| -t).collect();
        problem = problem.with_constraint(Arc::new(JointTorque::new(
            model.clone(),
            lower,
            limit,
            TorqueOptions::default(),
        )));
    }
    Ok(problem)
}

/// Torque limits that bind but hold at rest: `margin` times the largest gravity torque of each
/// joint (N m or N, length dof, at least 1) at 201 uniform points of `path` (domain [0, 1]).
///
/// # Errors
/// A path point the model cannot evaluate.
pub fn gravity_torque_limits(model: &Model, path: &dyn Path, margin: Real) -> Result<Vec<Real>> {
    let n = model.dof();
    let mut data = model.create_data();
    let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut worst = vec![1.0 / margin; n];
    for k in 0..=200 {
        path.eval(k as Real / 200.0, &mut q, &mut dq, &mut ddq);
        let g = gravity_torques(model, &mut data, &q)?;
        for (w, t) in worst.iter_mut().zip(g) {
            *w = w.max(t.abs());
        }
    }
    Ok(worst.iter().map(|w| w * margin).collect())
}
