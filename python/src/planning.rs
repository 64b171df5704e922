//! `tandem._tandem.plan_path`: the facade's `Planner` on a robot and a path, and the handle of
//! its result (`tandem.Result` wraps it in Python).

use crate::convert::{array1, array2, float_array, input_error, to_python, values_and_shape};
use crate::path::{CartesianPath, SplinePath};
use crate::robot::Robot;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use tandem::Path;
use tandem::{
    Bound as LimitBound, CertifySettings, Discretization, Grid, Limits, Method, Outcome, Plan,
    Planner, TorqueOptions, Trajectory, TrajectorySamples,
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
    Ok(PlanHandle {
        plan: plan.map_err(input_error)?,
        plan_ms: seconds * 1e3,
    })
}

/// What a planned motion returns to Python: the facade's plan and how long planning took.
#[pyclass(module = "tandem._tandem", name = "PlanHandle", frozen)]
pub struct PlanHandle {
    plan: Plan,
    plan_ms: f64,
}

/// The default sampling step of a trajectory of `duration` s: 1 ms, coarser past 20 000
/// samples (as `tandem solve` writes `trajectory.csv`).
pub fn default_dt(duration: f64) -> f64 {
    tandem_scenario::arm::DEFAULT_DT
        .max(duration / tandem_scenario::arm::MAX_DEFAULT_SAMPLES as f64)
}

/// Samples as a dict of arrays: `t`, `s`, `sd`, `sdd` (length K) and `q`, `qd`, `qdd`, `tau`
/// (K x dof; `tau` is K x 0 without a model).
pub fn samples_dict<'py>(py: Python<'py>, s: TrajectorySamples) -> PyResult<Bound<'py, PyDict>> {
    let (k, n) = (s.t.len(), s.dof);
    let d = PyDict::new(py);
    d.set_item("t", array1(py, s.t))?;
    d.set_item("s", array1(py, s.s))?;
    d.set_item("sd", array1(py, s.sdot))?;
    d.set_item("sdd", array1(py, s.sddot))?;
    d.set_item("q", array2(py, s.q, k, n)?)?;
    d.set_item("qd", array2(py, s.qdot, k, n)?)?;
    d.set_item("qdd", array2(py, s.qddot, k, n)?)?;
    let torques = s.tau.len().checked_div(k).unwrap_or(0);
    d.set_item("tau", array2(py, s.tau, k, torques)?)?;
    Ok(d)
}

/// The trajectory at the given times (s, clamped to `[0, T]`), as [`samples_dict`].
pub fn samples_at<'py>(
    py: Python<'py>,
    traj: &Trajectory,
    times: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let (times, shape) = values_and_shape(&float_array(times, "t")?)?;
    if shape.len() > 1 {
        return Err(input_error(format!(
            "t: expected a 1-D array of times, got shape {shape:?}"
        )));
    }
    let dof = traj.dof();
    let mut out = TrajectorySamples {
        joint_names: Vec::new(),
        dof,
        t: Vec::with_capacity(times.len()),
        s: Vec::new(),
        sdot: Vec::new(),
        sddot: Vec::new(),
        q: Vec::new(),
        qdot: Vec::new(),
        qddot: Vec::new(),
        tau: Vec::new(),
    };
    let mut state = traj.new_state();
    for &t in &times {
        traj.eval(t, &mut state).map_err(input_error)?;
        out.t.push(state.t);
        out.s.push(state.s);
        out.sdot.push(state.sdot);
        out.sddot.push(state.sddot);
        out.q.extend_from_slice(&state.q);
        out.qdot.extend_from_slice(&state.qdot);
        out.qddot.extend_from_slice(&state.qddot);
        out.tau.extend_from_slice(&state.tau);
    }
    samples_dict(py, out)
}

/// Writes samples every `dt` s (default as [`default_dt`]) to a CSV file in the format
/// `tandem check` reads.
pub fn write_csv(traj: &Trajectory, path: PathBuf, dt: Option<f64>) -> PyResult<()> {
    let dt = dt.unwrap_or_else(|| default_dt(traj.duration()));
    let samples = traj.sample(dt).map_err(input_error)?;
    let mut file = std::io::BufWriter::new(
        std::fs::File::create(&path)
            .map_err(|e| input_error(format!("{}: {e}", path.display())))?,
    );
    samples
        .write_csv(&mut file)
        .map_err(|e| input_error(format!("{}: {e}", path.display())))
}

impl PlanHandle {
    fn trajectory(&self) -> PyResult<&Trajectory> {
        self.plan.trajectory().ok_or_else(|| {
            let why = self.plan.infeasibility().map_or("", |i| i.message.as_str());
            input_error(format!("the plan has no trajectory: {why}"))
        })
    }
}

/// The summary of an outcome: status, reason, duration, grid, profile, switching points.
pub fn outcome_dict<'py>(
    py: Python<'py>,
    outcome: &Outcome,
    grid: &[f64],
    duration: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match outcome {
        Outcome::Solved(p) => {
            d.set_item("status", "solved")?;
            d.set_item("reason", py.None())?;
            d.set_item("infeasibility", py.None())?;
            d.set_item("gridpoints", array1(py, p.grid.clone()))?;
            d.set_item("sd_sq", array1(py, p.x.clone()))?;
            d.set_item("u", array1(py, p.u.clone()))?;
            let switches = PyList::empty(py);
            for sp in &p.switch_points {
                let item = PyDict::new(py);
                item.set_item("s", sp.s)?;
                item.set_item("kind", to_python(py, &sp.kind)?)?;
                switches.append(item)?;
            }
            d.set_item("switch_points", switches)?;
        }
        Outcome::Infeasible(inf) => {
            d.set_item("status", "infeasible")?;
            d.set_item("reason", inf.message.clone())?;
            let info = PyDict::new(py);
            info.set_item("s", inf.s)?;
            info.set_item("gridpoint", inf.gridpoint)?;
            info.set_item("constraint", inf.constraint.clone())?;
            info.set_item("message", inf.message.clone())?;
            d.set_item("infeasibility", info)?;
            d.set_item("gridpoints", array1(py, grid.to_vec()))?;
            d.set_item("sd_sq", array1(py, Vec::new()))?;
            d.set_item("u", array1(py, Vec::new()))?;
            d.set_item("switch_points", PyList::empty(py))?;
        }
    }
    d.set_item("duration", duration)?;
    Ok(d)
}

#[pymethods]
impl PlanHandle {
    /// The result's fields: `status` ("solved" or "infeasible"), `reason`, `infeasibility`
    /// (s, gridpoint, constraint, message), `method`, `duration` (s; inf without a motion),
    /// `gridpoints` (N + 1), `sd_sq` (N + 1, 1/s^2), `u` (N, 1/s^2), `switch_points`,
    /// `certification` and `timing` (`plan_ms`).
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = outcome_dict(
            py,
            self.plan.outcome(),
            self.plan.grid().points(),
            self.plan.duration(),
        )?;
        d.set_item("method", self.plan.method().name())?;
        d.set_item("dof", self.plan.problem().path.dof())?;
        match self.plan.certification() {
            Some(c) => d.set_item("certification", to_python(py, c)?)?,
            None => d.set_item("certification", py.None())?,
        }
        let timing = PyDict::new(py);
        timing.set_item("plan_ms", self.plan_ms)?;
        d.set_item("timing", timing)?;
        Ok(d)
    }

    /// The checker's report on the trajectory (its default settings), as a dict; None
    /// without a motion.
    fn check<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        if !self.plan.is_solved() {
            return Ok(py.None().into_bound(py));
        }
        let report = py.detach(|| self.plan.check()).map_err(input_error)?;
        to_python(py, &report)
    }

    /// Samples every `dt` s (default 1 ms) from 0 to the end (always the last sample).
    #[pyo3(signature = (dt = None))]
    fn sample<'py>(&self, py: Python<'py>, dt: Option<f64>) -> PyResult<Bound<'py, PyDict>> {
        let traj = self.trajectory()?;
        let dt = dt.unwrap_or_else(|| default_dt(traj.duration()));
        let samples = py.detach(|| traj.sample(dt)).map_err(input_error)?;
        samples_dict(py, samples)
    }

    /// The trajectory at the times `t` (s).
    fn at<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        samples_at(py, self.trajectory()?, t)
    }

    /// Writes the trajectory sampled every `dt` s to a CSV file (`tandem check` reads it).
    #[pyo3(signature = (path, dt = None))]
    fn write_csv(&self, path: PathBuf, dt: Option<f64>) -> PyResult<()> {
        write_csv(self.trajectory()?, path, dt)
    }
}
