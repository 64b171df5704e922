//! `PlanHandle`: what a plan returns to Python, whether it came from `tandem.plan` (the
//! facade's `Plan`) or from a scenario file (`crate::scenario::ScenarioPlan`), with the
//! trajectory's sampling written once for both. `tandem.Result` wraps it in Python.

use crate::convert::{array1, array2, float_array, input_error, to_python, values_and_shape};
use crate::scenario::ScenarioPlan;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use tandem::{Outcome, Plan, Trajectory, TrajectorySamples};
use tandem_scenario::arm::default_dt;

/// Where a handle's plan came from.
pub enum Planned {
    /// `tandem.plan`: the facade's plan; its check runs when asked.
    Facade(Box<Plan>),
    /// A scenario file, planned and checked as `tandem solve` does.
    Scenario(Box<ScenarioPlan>),
}

/// A planned motion in Rust and how long planning took.
#[pyclass(module = "tandem._tandem", name = "PlanHandle", frozen)]
pub struct PlanHandle {
    planned: Planned,
    plan_ms: f64,
}

impl PlanHandle {
    /// A handle on `planned`, which took `plan_ms` ms.
    pub fn new(planned: Planned, plan_ms: f64) -> Self {
        Self { planned, plan_ms }
    }

    fn trajectory(&self) -> PyResult<&Trajectory> {
        match &self.planned {
            Planned::Facade(plan) => plan.trajectory().ok_or_else(|| {
                let why = plan.infeasibility().map_or("", |i| i.message.as_str());
                input_error(format!("the plan has no trajectory: {why}"))
            }),
            Planned::Scenario(plan) => plan.trajectory(),
        }
    }
}

/// Samples as a dict of arrays: `t`, `s`, `sd`, `sdd` (length K) and `q`, `qd`, `qdd`, `tau`
/// (K x dof; `tau` is K x 0 without a model).
fn samples_dict<'py>(py: Python<'py>, s: TrajectorySamples) -> PyResult<Bound<'py, PyDict>> {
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

/// The summary of an outcome: status, reason, infeasibility, duration, grid, profile,
/// switching points.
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
            d.set_item("switch_points", to_python(py, &p.switch_points)?)?;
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

/// The summary of a facade plan.
fn facade_summary<'py>(py: Python<'py>, plan: &Plan) -> PyResult<Bound<'py, PyDict>> {
    let d = outcome_dict(py, plan.outcome(), plan.grid().points(), plan.duration())?;
    d.set_item("method", plan.method().name())?;
    d.set_item("certification", to_python(py, &plan.certification())?)?;
    Ok(d)
}

#[pymethods]
impl PlanHandle {
    /// The result's fields: `status` ("solved" or "infeasible"), `reason`, `infeasibility`
    /// (s, gridpoint, constraint, message), `method`, `duration` (s; inf without a motion),
    /// `gridpoints` (N + 1), `sd_sq` (N + 1, 1/s^2), `u` (N, 1/s^2), `switch_points`,
    /// `certification` and `timing` (`plan_ms`); a scenario's also `kind`, `name` and
    /// `extra`.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = match &self.planned {
            Planned::Facade(plan) => facade_summary(py, plan)?,
            Planned::Scenario(plan) => plan.summary(py)?,
        };
        let timing = PyDict::new(py);
        timing.set_item("plan_ms", self.plan_ms)?;
        d.set_item("timing", timing)?;
        Ok(d)
    }

    /// The checker's dense report on the trajectory, as a dict (a facade plan is checked
    /// now, a scenario's was checked by its plan); None without a motion.
    fn check<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let report = match &self.planned {
            Planned::Facade(plan) if plan.is_solved() => {
                Some(py.detach(|| plan.check()).map_err(input_error)?)
            }
            Planned::Facade(_) => None,
            Planned::Scenario(plan) => plan.report.clone(),
        };
        to_python(py, &report)
    }

    /// Samples every `dt` s (default 1 ms, coarser past 20 000 samples) from 0 to the end
    /// (always the last sample).
    #[pyo3(signature = (dt = None))]
    fn sample<'py>(&self, py: Python<'py>, dt: Option<f64>) -> PyResult<Bound<'py, PyDict>> {
        let traj = self.trajectory()?;
        let dt = dt.unwrap_or_else(|| default_dt(traj.duration()));
        let samples = py.detach(|| traj.sample(dt)).map_err(input_error)?;
        samples_dict(py, samples)
    }

    /// The trajectory at the times `t` (s, clamped to `[0, T]`).
    fn at<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let traj = self.trajectory()?;
        let (times, shape) = values_and_shape(&float_array(t, "t")?)?;
        if shape.len() > 1 {
            return Err(input_error(format!(
                "t: expected a 1-D array of times, got shape {shape:?}"
            )));
        }
        let samples = traj.sample_at(&times).map_err(input_error)?;
        samples_dict(py, samples)
    }

    /// Writes the trajectory sampled every `dt` s (default as `sample`) to a CSV file, in the
    /// format `tandem check` reads.
    #[pyo3(signature = (path, dt = None))]
    fn write_csv(&self, path: PathBuf, dt: Option<f64>) -> PyResult<()> {
        let traj = self.trajectory()?;
        let dt = dt.unwrap_or_else(|| default_dt(traj.duration()));
        let samples = traj.sample(dt).map_err(input_error)?;
        let at = |e: std::io::Error| input_error(format!("{}: {e}", path.display()));
        let mut file = std::io::BufWriter::new(std::fs::File::create(&path).map_err(at)?);
        samples.write_csv(&mut file).map_err(at)
    }
}
