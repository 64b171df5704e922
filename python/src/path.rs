//! `tandem.SplinePath`: a joint-space path through waypoints, evaluated over arrays of `s`.

use crate::convert::{array2, float_array, input_error, matrix, values_and_shape, vector};
use numpy::PyArray2;
use pyo3::prelude::*;
use std::sync::Arc;
use tandem::{CubicSpline, Path, uniform_knots};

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

    /// `q`, `q'` or `q''` at every `s` (an array of any length: rows; a scalar: one row).
    fn evaluate<'py>(
        &self,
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
        let (lo, hi) = self.spline.domain();
        if let Some(bad) = values.iter().find(|v| !(lo..=hi).contains(*v)) {
            return Err(input_error(format!(
                "s = {bad}: outside the path's domain [{lo}, {hi}]"
            )));
        }
        let n = self.spline.dof();
        let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut out = Vec::with_capacity(values.len() * n);
        for &si in &values {
            self.spline.eval(si, &mut q, &mut dq, &mut ddq);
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
        self.evaluate(s, Derivative::Zeroth)
    }

    /// `q'(s) = dq/ds`, shaped as `path(s)`.
    fn d<'py>(&self, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        self.evaluate(s, Derivative::First)
    }

    /// `q''(s) = d^2q/ds^2`, shaped as `path(s)`.
    fn dd<'py>(&self, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        self.evaluate(s, Derivative::Second)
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
