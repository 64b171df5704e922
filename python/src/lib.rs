//! # tandem-python
//!
//! Tandem from Python: the extension module `tandem._tandem`, which the pure-Python package
//! `tandem` (`python/tandem/`) wraps. It binds the library facade (crate `tandem`: models,
//! paths, limits, `Planner` -> `Plan`) and the scenario files (crate `tandem-scenario`: every
//! kind, planned and certified as `tandem solve` plans them), not the command-line program.
//!
//! Conventions at the boundary:
//! - numbers come in as anything numpy turns into float64 arrays and go out as numpy arrays
//!   (per-joint vectors length dof in the model's joint order; samples row by row);
//! - planning releases the GIL (`Python::detach`), so that threads plan in parallel;
//! - bad input raises `tandem.InputError` (a `ValueError`) carrying the Rust message, which
//!   names the argument, joint or field and the value; an infeasible problem is a result, not
//!   an exception;
//! - robots and paths pickle as the text or the numbers they were made from, so that they and
//!   the results holding them travel between processes (`python/tandem/_result.py`).
//!
//! The crate is built by maturin (`pip install ./python`); it has no Rust tests of its own:
//! `python/tests/` tests it through Python.

mod convert;
mod handle;
mod path;
mod planning;
mod robot;
mod scenario;

use pyo3::prelude::*;

pyo3::create_exception!(
    _tandem,
    InputError,
    pyo3::exceptions::PyValueError,
    "Bad input: a file that does not parse, an argument of the wrong length or value, a field \
     out of range. The message names the file, argument, joint or field and the value."
);

/// The extension module.
#[pymodule]
fn _tandem(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<path::SplinePath>()?;
    m.add_class::<path::CartesianPath>()?;
    m.add_function(wrap_pyfunction!(path::_cartesian_path, m)?)?;
    m.add_class::<handle::PlanHandle>()?;
    m.add_class::<scenario::ScenarioHandle>()?;
    m.add_function(wrap_pyfunction!(planning::plan_path, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::load_scenario, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
