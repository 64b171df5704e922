//! `tandem._tandem.plan_path`: the facade's `Planner` on a robot and a path, the limits as
//! Python spells them.

use crate::convert::{float_array, input_error, values_and_shape};
use crate::handle::{PlanHandle, Planned};
use crate::path::{CartesianPath, SplinePath};
use crate::robot::Robot;
use pyo3::prelude::*;
use std::sync::Arc;
use std::time::Instant;
use tandem::Path;
use tandem::{
    Bound as LimitBound, CertifySettings, Discretization, Grid, Limits, Method, Planner,
    TorqueOptions,
};

/// A planner's name as a method.
pub fn method_of(name: &str) -> PyResult<Method> {
    match name.to_ascii_lowercase().as_str() {
        "ra" => Ok(Method::Ra),
        "ni" => Ok(Method::Ni),
        "dp" => Ok(Method::Dp),
        _ => Err(input_error(format!(
            "method = {name:?}: expected \"ra\" (reachability analysis), \"ni\" (phase-plane \
             integration) or \"dp\" (dynamic programming)"
        ))),
    }
}

/// One kind of limit from its Python spelling: None (no limit), `"model"` (the robot's), a
/// number (every joint, symmetric), an array per joint (symmetric) or a pair of arrays
/// (lower, upper), each of length dof.
fn limit_bound(spec: Option<&Bound<'_, PyAny>>, what: &str, dof: usize) -> PyResult<LimitBound> {
    let Some(spec) = spec.filter(|s| !s.is_none()) else {
        return Ok(LimitBound::Unlimited);
    };
    if let Ok(text) = spec.extract::<String>() {
        return match text.as_str() {
            "model" => Ok(LimitBound::FromModel),
            _ => Err(input_error(format!(
                "{what} = {text:?}: expected \"model\", a number, an array per joint or a pair \
                 of arrays (lower, upper)"
            ))),
        };
    }
    let (values, shape) = values_and_shape(&float_array(spec, what)?)?;
    if let Some(i) = values.iter().position(|v| v.is_nan()) {
        let at = match shape.as_slice() {
            [] => String::new(),
            [_] => format!("[{i}]"),
            [_, cols, ..] => format!("[{}][{}]", i / cols.max(&1), i % cols.max(&1)),
        };
        return Err(input_error(format!(
            "{what}{at} is NaN: give a number (inf for no limit)"
        )));
    }
    match shape.as_slice() {
        [] => Ok(LimitBound::symmetric(vec![values[0]; dof])),
        [n] if *n == dof => Ok(LimitBound::symmetric(values)),
        [2, n] if *n == dof => Ok(LimitBound::PerJoint {
            lower: values[..dof].to_vec(),
            upper: values[dof..].to_vec(),
        }),
        _ => Err(input_error(format!(
            "{what}: expected a number, {dof} numbers (one per joint) or a pair of {dof} \
             numbers (lower, upper), got an array of shape {shape:?}"
        ))),
    }
}

/// A discretization by name (`what` names the argument in the error).
fn discretization_of(what: &str, name: &str) -> PyResult<Discretization> {
    match name {
        "interpolation" => Ok(Discretization::Interpolation),
        "collocation" => Ok(Discretization::Collocation),
        other => Err(input_error(format!(
            "{what} = {other:?}: expected \"interpolation\" (at both ends of a stage) or \
             \"collocation\" (at its start)"
        ))),
    }
}

/// The joint path of a `SplinePath` or a `CartesianPath`, and the latter's tool frame.
fn joint_path(path: &Bound<'_, PyAny>) -> PyResult<(Arc<dyn Path>, Option<String>)> {
    if let Ok(spline) = path.cast::<SplinePath>() {
        return Ok((spline.get().path(), None));
    }
    if let Ok(cartesian) = path.cast::<CartesianPath>() {
        let c = cartesian.get();
        return Ok((c.path.clone(), c.frame_name()));
    }
    Err(input_error(format!(
        "path: expected a tandem.SplinePath or a tandem.CartesianPath, got {}",
        path.get_type().name()?
    )))
}

/// Cartesian speed limits: a number (m/s, the Cartesian path's tool frame), a pair
/// `(frame, max)` or a dict `{frame: max}`.
fn cartesian_limits(
    spec: Option<&Bound<'_, PyAny>>,
    tool_frame: Option<&str>,
) -> PyResult<Vec<(String, f64)>> {
    let Some(spec) = spec.filter(|s| !s.is_none()) else {
        return Ok(Vec::new());
    };
    if let Ok(max) = spec.extract::<f64>() {
        let frame = tool_frame.ok_or_else(|| {
            input_error(
                "cartesian_speed: a number needs a CartesianPath (its tool frame); give \
                 (frame, max) or {frame: max}",
            )
        })?;
        return Ok(vec![(frame.to_string(), max)]);
    }
    if let Ok(pair) = spec.extract::<(String, f64)>() {
        return Ok(vec![pair]);
    }
    if let Ok(map) = spec.extract::<std::collections::BTreeMap<String, f64>>() {
        return Ok(map.into_iter().collect());
    }
    Err(input_error(
        "cartesian_speed: expected a number (m/s), (frame, max) or {frame: max}",
    ))
}

/// Plans a robot along a path (see `tandem.plan` for the arguments); the GIL is released
/// while planning.
#[pyfunction]
#[pyo3(signature = (robot, path, *, velocity = None, acceleration = None, torque = None,
    method = "ra", gridpoints = None, grid = None, certify = true, sd_start = 0.0, sd_end = 0.0,
    acceleration_discretization = "interpolation", torque_discretization = "collocation",
    cartesian_speed = None))]
#[allow(clippy::too_many_arguments)]
pub fn plan_path(
    py: Python<'_>,
    robot: Option<&Robot>,
    path: &Bound<'_, PyAny>,
    velocity: Option<&Bound<'_, PyAny>>,
    acceleration: Option<&Bound<'_, PyAny>>,
    torque: Option<&Bound<'_, PyAny>>,
    method: &str,
    gridpoints: Option<usize>,
    grid: Option<&Bound<'_, PyAny>>,
    certify: bool,
    sd_start: f64,
    sd_end: f64,
    acceleration_discretization: &str,
    torque_discretization: &str,
    cartesian_speed: Option<&Bound<'_, PyAny>>,
) -> PyResult<PlanHandle> {
    let (path, tool_frame) = joint_path(path)?;
    let dof = path.dof();
    let torque_options = TorqueOptions {
        discretization: discretization_of("torque_discretization", torque_discretization)?,
        ..TorqueOptions::default()
    };
    let limits = Limits::new()
        .velocity(limit_bound(velocity, "velocity", dof)?)
        .acceleration(limit_bound(acceleration, "acceleration", dof)?)
        .acceleration_discretization(discretization_of(
            "acceleration_discretization",
            acceleration_discretization,
        )?)
        .torque(limit_bound(torque, "torque", dof)?)
        .torque_options(torque_options);
    let mut limits = limits;
    for (frame, max) in cartesian_limits(cartesian_speed, tool_frame.as_deref())? {
        limits = limits.cartesian_speed(&frame, max);
    }
    let planner = match robot {
        Some(robot) => Planner::new(&robot.model, path, &limits),
        None => Planner::kinematic(path, &limits),
    };
    let planner = match (gridpoints, grid) {
        (Some(_), Some(_)) => {
            return Err(input_error(
                "gridpoints and grid: give one (a number of stages, or the gridpoints)",
            ));
        }
        (_, Some(points)) => {
            let (points, shape) = values_and_shape(&float_array(points, "grid")?)?;
            if shape.len() != 1 {
                return Err(input_error(format!(
                    "grid: expected a 1-D array of gridpoints, got shape {shape:?}"
                )));
            }
            planner.grid(Grid::from_points(points).map_err(input_error)?)
        }
        (stages, None) => planner.stages(stages.unwrap_or(tandem::DEFAULT_STAGES)),
    };
    let planner = planner
        .method(method_of(method)?)
        .boundary(sd_start, sd_end)
        .certify(if certify {
            CertifySettings::default()
        } else {
            CertifySettings::off()
        });
    let (plan, seconds) = py.detach(|| {
        let start = Instant::now();
        let plan = planner.plan();
        (plan, start.elapsed().as_secs_f64())
    });
    Ok(PlanHandle::new(
        Planned::Facade(Box::new(plan.map_err(input_error)?)),
        seconds * 1e3,
    ))
}
