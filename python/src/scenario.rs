//! `tandem.load_scenario`: scenario files of every kind and benchmark problem files, planned,
//! certified and checked as `tandem solve` does (tandem-scenario's `Scenario::plan`).

use crate::convert::{input_error, to_json, to_python};
use crate::handle::{PlanHandle, Planned, outcome_dict};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use tandem::{Certification, CheckReport, Outcome, Trajectory};
use tandem_scenario::{Overrides, Plan, Scenario};

/// The kind of a built scenario, as Python names it.
fn kind_name(s: &Scenario) -> &'static str {
    match s {
        Scenario::SingleArm(_) => "single_arm",
        Scenario::Coop(_) => "cooperating_arms",
        Scenario::Table(_) => "robot_and_table",
        Scenario::Ocp(_) => "optimal_control",
        _ => "unknown",
    }
}

/// A scenario file (`.toml`, any kind) or a benchmark problem file (`.json`), read and built.
#[pyclass(module = "tandem._tandem", name = "ScenarioHandle", frozen)]
pub struct ScenarioHandle {
    file: PathBuf,
    kind: &'static str,
    name: String,
}

/// Reads and builds a scenario or problem file; errors name the file, line and field.
#[pyfunction]
pub fn load_scenario(py: Python<'_>, path: PathBuf) -> PyResult<ScenarioHandle> {
    let scenario = py.detach(|| Scenario::load(&path)).map_err(input_error)?;
    Ok(ScenarioHandle {
        kind: kind_name(&scenario),
        name: scenario.name().to_string(),
        file: path,
    })
}

/// What a scenario's plan gives Python: the fields of every result, the system's own as JSON,
/// the dense check `tandem solve` ran and the trajectory to sample.
pub struct ScenarioPlan {
    kind: &'static str,
    name: String,
    method: String,
    outcome: Option<Outcome>,
    grid: Vec<f64>,
    duration: f64,
    rejection: Option<String>,
    certification: Option<Certification>,
    /// The dense check of the motion in time.
    pub report: Option<CheckReport>,
    trajectory: Option<Arc<Trajectory>>,
    extra: serde_json::Value,
}

impl ScenarioPlan {
    fn from_plan(scenario: &Scenario, plan: Plan) -> PyResult<Self> {
        let mut out = Self {
            kind: kind_name(scenario),
            name: scenario.name().to_string(),
            method: String::new(),
            outcome: None,
            grid: Vec::new(),
            duration: plan.duration().unwrap_or(f64::INFINITY),
            rejection: plan.rejection(),
            certification: plan.certification().cloned(),
            report: plan.check().cloned(),
            trajectory: None,
            extra: serde_json::Value::Null,
        };
        match plan {
            Plan::SingleArm(p) => {
                let p = *p;
                out.method = p.run.method.name().to_string();
                out.grid = p.grid.points().to_vec();
                out.extra = serde_json::json!({
                    "timing": to_json(&p.run.timing)?,
                    "certify_ms": p.certify_ms,
                    "dp": to_json(&p.run.dp)?,
                });
                out.outcome = Some(p.run.outcome);
                out.trajectory = p.trajectory.map(Arc::new);
            }
            Plan::Coop(p) => {
                let p = *p;
                // The gridpoints' report, flat: load shares per arm, the states with their
                // grasp forces, and the check at the gridpoints.
                let report = to_json(&p.at_gridpoints)?;
                out.extra = serde_json::json!({
                    "load_shares": report["load_shares"],
                    "gridpoint_states": report["gridpoints"],
                    "gridpoint_check": report["check"],
                    "timing": to_json(&p.timing)?,
                    "certify_ms": p.certify_ms,
                });
                let plan = p.certified.plan;
                out.method = plan.method.name().to_string();
                out.grid = plan.profile().map(|pr| pr.grid.clone()).unwrap_or_default();
                out.outcome = Some(plan.outcome);
                out.trajectory = p.certified.trajectory.map(Arc::new);
            }
            Plan::Table(r) => {
                out.method = "dp".to_string();
                out.extra = to_json(&r)?;
                if let Some(m) = r.best_motion {
                    out.grid = m.profile.grid.clone();
                    out.outcome = Some(Outcome::Solved(m.profile));
                    out.trajectory = Some(m.trajectory);
                }
            }
            Plan::Ocp(cases) => {
                out.method = "minimum_principle".to_string();
                // Each case: its figures, its check by simulation and its trajectory at
                // uniform times.
                let mut list = Vec::with_capacity(cases.len());
                for c in &cases {
                    let mut case = to_json(&c.figures)?;
                    let tr = &c.trajectory;
                    case["check"] = to_json(&c.check)?;
                    case["trajectory"] = serde_json::json!({
                        "t": tr.t,
                        "base": tr.base,
                        "x": tr.samples.x,
                        "costate": tr.samples.lambda,
                        "u": tr.samples.u,
                        "u_lower": tr.lower,
                        "u_upper": tr.upper,
                        "end_effector": tr.end_effector,
                        "deflection": tr.deflection,
                    });
                    list.push(case);
                }
                out.extra = serde_json::json!({ "cases": list });
            }
            _ => {
                return Err(input_error(
                    "this kind of scenario has no Python result yet",
                ));
            }
        }
        Ok(out)
    }

    /// The result's fields, as a facade plan's, plus `kind`, `name` and `extra` (the
    /// system's own figures). A plan the checker rejects at its gridpoints is infeasible,
    /// as `tandem solve` reports it.
    pub fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = match &self.outcome {
            Some(o) => outcome_dict(py, o, &self.grid, self.duration)?,
            None => {
                let d = PyDict::new(py);
                let all_ok = self.extra["cases"]
                    .as_array()
                    .is_some_and(|c| c.iter().all(|c| c["status"] == "converged"));
                d.set_item("status", if all_ok { "solved" } else { "infeasible" })?;
                d.set_item("reason", py.None())?;
                d.set_item("infeasibility", py.None())?;
                d.set_item("duration", self.duration)?;
                d
            }
        };
        if let Some(why) = &self.rejection {
            d.set_item("status", "infeasible")?;
            d.set_item("reason", why.clone())?;
            d.set_item("duration", f64::INFINITY)?;
        }
        d.set_item("kind", self.kind)?;
        d.set_item("name", self.name.clone())?;
        d.set_item("method", self.method.clone())?;
        d.set_item("certification", to_python(py, &self.certification)?)?;
        d.set_item("extra", to_python(py, &self.extra)?)?;
        Ok(d)
    }

    /// The trajectory, or why there is none.
    pub fn trajectory(&self) -> PyResult<&Trajectory> {
        self.trajectory.as_deref().ok_or_else(|| {
            input_error(match self.kind {
                "optimal_control" => "an optimal-control sweep has one trajectory per case: see \
                     extra[\"cases\"][i][\"trajectory\"]"
                    .to_string(),
                _ => format!("the plan of {} has no trajectory", self.name),
            })
        })
    }
}

#[pymethods]
impl ScenarioHandle {
    /// The file.
    #[getter]
    fn file(&self) -> PathBuf {
        self.file.clone()
    }

    /// `"single_arm"`, `"cooperating_arms"`, `"robot_and_table"` or `"optimal_control"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }

    /// Plans it as `tandem solve` does; `method`, `gridpoints` and `certify` override the
    /// file as `--method`, `--gridpoints` and `--certify` do. The GIL is released.
    #[pyo3(signature = (method = None, gridpoints = None, certify = None))]
    fn plan(
        &self,
        py: Python<'_>,
        method: Option<String>,
        gridpoints: Option<usize>,
        certify: Option<bool>,
    ) -> PyResult<PlanHandle> {
        let over = Overrides {
            method,
            gridpoints,
            certify,
            no_plots: true,
            ..Overrides::default()
        };
        let (scenario, plan, ms) = py
            .detach(|| {
                let scenario = Scenario::load_with(&self.file, &over)?;
                let start = Instant::now();
                let plan = scenario.plan()?;
                Ok::<_, tandem_scenario::ScenarioError>((
                    scenario,
                    plan,
                    start.elapsed().as_secs_f64() * 1e3,
                ))
            })
            .map_err(input_error)?;
        let plan = ScenarioPlan::from_plan(&scenario, plan)?;
        Ok(PlanHandle::new(Planned::Scenario(Box::new(plan)), ms))
    }
}
