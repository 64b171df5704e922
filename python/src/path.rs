//! `tandem.SplinePath`: a joint-space path through waypoints, evaluated over arrays of `s`.

use crate::convert::{array2, float_array, input_error, matrix, values_and_shape, vector};
use crate::robot::Robot;
use numpy::PyArray2;
use pyo3::prelude::*;
use std::sync::Arc;
use tandem::{CubicSpline, Path, uniform_knots};
use tandem_scenario::SourceFile;
use tandem_scenario::arm::path::build_path;
use tandem_scenario::sections::PathSpec;

/// A cubic spline through waypoints with not-a-knot ends (toppra's `SplineInterpolator`):
/// `q(s)` of class C2, `s` from the first knot to the last (`[0, 1]` on uniform knots).
#[pyclass(module = "tandem._tandem", name = "SplinePath", frozen)]
pub struct SplinePath {
    /// The spline, shared with the plans along it.
    pub spline: Arc<CubicSpline>,
    waypoints: Vec<Vec<f64>>,
    knots: Vec<f64>,
}

/// What a spline is rebuilt from: its waypoints (M x dof) and knots (M).
type SplineArgs = (Vec<Vec<f64>>, Vec<f64>);

/// Which derivative of the path to evaluate.
#[derive(Clone, Copy)]
enum Derivative {
    Zeroth,
    First,
    Second,
}

impl SplinePath {
    /// The path as a facade path.
    pub fn path(&self) -> Arc<dyn Path> {
        self.spline.clone()
    }
}

/// `q`, `q'` or `q''` of `path` at every `s` (an array of any length: rows; a scalar: one
/// row).
fn evaluate<'py>(
    path: &dyn Path,
    s: &Bound<'py, PyAny>,
    which: Derivative,
) -> PyResult<Bound<'py, PyAny>> {
    let py = s.py();
    let (values, shape) = values_and_shape(&float_array(s, "s")?)?;
    if shape.len() > 1 {
        return Err(input_error(format!(
            "s: expected a number or a 1-D array, got shape {shape:?}"
        )));
    }
    let (lo, hi) = path.domain();
    if let Some(bad) = values.iter().find(|v| !(lo..=hi).contains(*v)) {
        return Err(input_error(format!(
            "s = {bad}: outside the path's domain [{lo}, {hi}]"
        )));
    }
    let n = path.dof();
    let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut out = Vec::with_capacity(values.len() * n);
    for &si in &values {
        path.eval(si, &mut q, &mut dq, &mut ddq);
        out.extend_from_slice(match which {
            Derivative::Zeroth => &q,
            Derivative::First => &dq,
            Derivative::Second => &ddq,
        });
    }
    let rows: Bound<'py, PyArray2<f64>> = array2(py, out, values.len(), n)?;
    if shape.is_empty() {
        Ok(rows.get_item(0)?)
    } else {
        Ok(rows.into_any())
    }
}

#[pymethods]
impl SplinePath {
    /// A spline through `waypoints` (M x dof, M >= 2) at `knots` (M increasing numbers;
    /// default `M` uniform knots on `[0, 1]`).
    #[new]
    #[pyo3(signature = (waypoints, knots = None))]
    fn new(waypoints: &Bound<'_, PyAny>, knots: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let waypoints = matrix(waypoints, "waypoints", None)?;
        let knots = match knots {
            Some(k) => vector(k, "knots", waypoints.len())?,
            None => uniform_knots(waypoints.len()),
        };
        let spline = CubicSpline::not_a_knot(&knots, &waypoints).map_err(input_error)?;
        Ok(Self {
            spline: Arc::new(spline),
            waypoints,
            knots,
        })
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.spline.dof()
    }

    /// The path's domain `(s_start, s_end)`.
    #[getter]
    fn domain(&self) -> (f64, f64) {
        self.spline.domain()
    }

    /// The knots (length M).
    #[getter]
    fn knots(&self) -> Vec<f64> {
        self.knots.clone()
    }

    /// `q(s)`: a vector (length dof) for a number, an array (len(s) x dof) for an array.
    fn __call__<'py>(&self, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        evaluate(self.spline.as_ref(), s, Derivative::Zeroth)
    }

    /// `q'(s) = dq/ds`, shaped as `path(s)`.
    fn d<'py>(&self, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        evaluate(self.spline.as_ref(), s, Derivative::First)
    }

    /// `q''(s) = d^2q/ds^2`, shaped as `path(s)`.
    fn dd<'py>(&self, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        evaluate(self.spline.as_ref(), s, Derivative::Second)
    }

    /// Pickles as its waypoints and knots.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, SplineArgs)> {
        let this = slf.get();
        Ok((
            slf.get_type().into_any(),
            (this.waypoints.clone(), this.knots.clone()),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "SplinePath(dof={}, waypoints={}, domain={:?})",
            self.spline.dof(),
            self.waypoints.len(),
            self.spline.domain()
        )
    }
}

/// A Cartesian path of a robot's tool (a line, a polyline with blended corners, an arc), with
/// a fixed or free orientation, lifted to joint space by inverse kinematics: the `[path]`
/// section of a scenario file with `kind = "cartesian"` (docs/scenarios.md), built by the same
/// code. `q(s)`, `q'(s)`, `q''(s)` are joint-space, as for a spline.
#[pyclass(module = "tandem._tandem", name = "CartesianPath", frozen)]
pub struct CartesianPath {
    /// The lifted joint path.
    pub path: Arc<dyn Path>,
    robot: Py<Robot>,
    spec: String,
    exact_at: Vec<f64>,
    tool_frame: Option<String>,
    description: String,
}

impl CartesianPath {
    /// The tool frame's name.
    pub fn frame_name(&self) -> Option<String> {
        self.tool_frame.clone()
    }

    fn build(py: Python<'_>, robot: Py<Robot>, spec: String, exact_at: Vec<f64>) -> PyResult<Self> {
        let value: serde_json::Value =
            serde_json::from_str(&spec).map_err(|e| input_error(format!("path: {e}")))?;
        let mut table = toml::Table::new();
        let mut path =
            toml::Table::try_from(&value).map_err(|e| input_error(format!("path: {e}")))?;
        path.insert("kind".into(), toml::Value::String("cartesian".into()));
        table.insert("path".into(), toml::Value::Table(path));
        let text = toml::to_string(&table).map_err(|e| input_error(format!("path: {e}")))?;
        let source = SourceFile::new(std::path::Path::new("<CartesianPath>"), text);
        let parsed: PathOnly = source.parse().map_err(input_error)?;
        let model = robot.get().model.clone();
        let built = py
            .detach(|| build_path(&source, &parsed.path, &model, &exact_at))
            .map_err(input_error)?;
        let tool_frame = built
            .tool_frame
            .and_then(|f| model.frame(f).ok().map(|f| f.name.clone()));
        Ok(Self {
            path: built.path,
            robot,
            spec,
            exact_at,
            tool_frame,
            description: built.description,
        })
    }
}

/// What a Cartesian path is rebuilt from: its robot, its `[path]` fields as JSON, the `s`
/// where it is exact.
type CartesianArgs = (Py<Robot>, String, Vec<f64>);

/// A scenario's `[path]` section alone.
#[derive(serde::Deserialize)]
struct PathOnly {
    path: toml::Spanned<PathSpec>,
}

#[pymethods]
impl CartesianPath {
    /// The tool of `robot` along `shape` through `points` (m; line: 2, polyline: 2 or more
    /// vertices, arc: 3, start, via, end), starting from the joint configuration `start`
    /// (length dof). `relative`: points are offsets from the tool's position at `start`.
    /// `frame`: the tool frame (default the last link). `blend`: a polyline's corners, e.g.
    /// `{"kind": "circular", "radius": 0.02}` or `{"kind": "clothoid", "sharpness": 400.0}`.
    /// `orientation`: `"fixed"` (keep the tool's orientation at `start`) or `"free"`. `tool`
    /// and `ik`: as in a scenario file. `exact_at`: the number of uniform stages at whose
    /// gridpoints the lifted path is exact (the plan's `gridpoints`; default 1000), or None.
    #[new]
    #[pyo3(signature = (robot, shape, points, start, *, frame = None, relative = false,
        blend = None, orientation = None, tool = None, ik = None, exact_at = Some(1000)))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        robot: Py<Robot>,
        shape: String,
        points: &Bound<'_, PyAny>,
        start: &Bound<'_, PyAny>,
        frame: Option<String>,
        relative: bool,
        blend: Option<&Bound<'_, PyAny>>,
        orientation: Option<String>,
        tool: Option<&Bound<'_, PyAny>>,
        ik: Option<&Bound<'_, PyAny>>,
        exact_at: Option<usize>,
    ) -> PyResult<Self> {
        let dof = robot.get().model.dof();
        let mut spec = serde_json::json!({
            "shape": shape,
            "points": matrix(points, "points", Some(3))?,
            "start": vector(start, "start", dof)?,
            "relative": relative,
        });
        let json = py.import("json")?;
        let mut put = |key: &str, value: Option<&Bound<'_, PyAny>>| -> PyResult<()> {
            if let Some(v) = value.filter(|v| !v.is_none()) {
                let text: String = json.call_method1("dumps", (v,))?.extract()?;
                spec[key] =
                    serde_json::from_str(&text).map_err(|e| input_error(format!("{key}: {e}")))?;
            }
            Ok(())
        };
        put("blend", blend)?;
        put("tool", tool)?;
        put("ik", ik)?;
        if let Some(f) = frame {
            spec["frame"] = f.into();
        }
        if let Some(o) = orientation {
            spec["orientation"] = o.into();
        }
        let hint = match exact_at {
            Some(0) => return Err(input_error("exact_at = 0: give a number of stages or None")),
            Some(n) => (0..=n).map(|i| i as f64 / n as f64).collect(),
            None => Vec::new(),
        };
        Self::build(py, robot, spec.to_string(), hint)
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.path.dof()
    }

    /// The path's domain `(0, 1)`.
    #[getter]
    fn domain(&self) -> (f64, f64) {
        self.path.domain()
    }

    /// The tool frame's name.
    #[getter]
    fn frame(&self) -> Option<String> {
        self.tool_frame.clone()
    }

    /// Where the joint path's derivatives jump (sharp corners, line-arc joints).
    #[getter]
    fn breakpoints(&self) -> Vec<f64> {
        self.path.breakpoints()
    }

    /// `q(s)`: a vector (length dof) for a number, an array (len(s) x dof) for an array.
    fn __call__<'py>(&self, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        evaluate(self.path.as_ref(), s, Derivative::Zeroth)
    }

    /// `q'(s)`, shaped as `path(s)`.
    fn d<'py>(&self, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        evaluate(self.path.as_ref(), s, Derivative::First)
    }

    /// `q''(s)`, shaped as `path(s)`.
    fn dd<'py>(&self, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        evaluate(self.path.as_ref(), s, Derivative::Second)
    }

    /// Pickles as its robot and its description (lifted again on unpickling).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, CartesianArgs)> {
        let this = slf.get();
        let rebuild = slf
            .py()
            .import("tandem._tandem")?
            .getattr("_cartesian_path")?;
        Ok((
            rebuild,
            (
                this.robot.clone_ref(slf.py()),
                this.spec.clone(),
                this.exact_at.clone(),
            ),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "CartesianPath({}, dof={})",
            self.description,
            self.path.dof()
        )
    }
}

/// Rebuilds a pickled [`CartesianPath`].
#[pyfunction]
pub fn _cartesian_path(
    py: Python<'_>,
    robot: Py<Robot>,
    spec: String,
    exact_at: Vec<f64>,
) -> PyResult<CartesianPath> {
    CartesianPath::build(py, robot, spec, exact_at)
}
