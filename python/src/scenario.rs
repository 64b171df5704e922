//! `tandem.load_scenario`: scenario files of every kind and benchmark problem files, planned
//! as `tandem solve` plans them.

use crate::convert::input_error;
use pyo3::prelude::*;
use std::path::PathBuf;
use tandem_scenario::Scenario;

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
}
