//! Numbers across the boundary: Python objects to float vectors (through numpy, so that
//! lists, tuples, scalars and arrays of any numeric dtype all work) and vectors to arrays.

use crate::InputError;
use nalgebra::{Dim, Matrix, RawStorage};
use numpy::{PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Bad input as `tandem.InputError` with `message`.
pub fn input_error(message: impl std::fmt::Display) -> PyErr {
    InputError::new_err(message.to_string())
}

/// `obj` as a float64 array of any shape (numpy's `asarray`), or an error naming `what`.
pub fn float_array<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let py = obj.py();
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    let array = py
        .import("numpy")?
        .call_method("asarray", (obj,), Some(&kwargs))
        .map_err(|e| input_error(format!("{what}: not numbers ({e})")))?;
    Ok(array.cast_into::<PyArrayDyn<f64>>()?)
}

/// A float array's values (row-major) and shape.
pub fn values_and_shape(array: &Bound<'_, PyArrayDyn<f64>>) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let shape = array.shape().to_vec();
    let values = array.readonly().as_array().iter().copied().collect();
    Ok((values, shape))
}

/// `obj` as a vector of exactly `len` numbers, every one finite, or an error naming `what`.
pub fn vector(obj: &Bound<'_, PyAny>, what: &str, len: usize) -> PyResult<Vec<f64>> {
    let (values, shape) = values_and_shape(&float_array(obj, what)?)?;
    if shape.len() != 1 || shape[0] != len {
        return Err(input_error(format!(
            "{what}: expected {len} numbers (a vector), got an array of shape {shape:?}"
        )));
    }
    if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(input_error(format!("{what}[{i}] = {v}: must be finite")));
    }
    Ok(values)
}

/// `obj` as a matrix with `cols` columns (rows of numbers), every entry finite.
pub fn matrix(obj: &Bound<'_, PyAny>, what: &str, cols: Option<usize>) -> PyResult<Vec<Vec<f64>>> {
    let (values, shape) = values_and_shape(&float_array(obj, what)?)?;
    let ok_cols = |c: usize| cols.is_none_or(|want| want == c);
    if shape.len() != 2 || !ok_cols(shape[1]) {
        let want = cols.map_or("a 2-D array".to_string(), |c| {
            format!("rows of {c} numbers")
        });
        return Err(input_error(format!(
            "{what}: expected {want}, got an array of shape {shape:?}"
        )));
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        let (r, c) = (i / shape[1], i % shape[1]);
        return Err(input_error(format!(
            "{what}[{r}][{c}] = {}: must be finite",
            values[i]
        )));
    }
    Ok(values.chunks(shape[1]).map(<[f64]>::to_vec).collect())
}

/// A vector as a 1-D array.
pub fn array1<'py>(py: Python<'py>, values: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, values)
}

/// Row-major values as a `rows x cols` array.
pub fn array2<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_vec(py, values).reshape([rows, cols])
}

/// A matrix as a 2-D array of the same shape.
pub fn matrix_array<'py, R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    py: Python<'py>,
    m: &Matrix<f64, R, C, S>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (rows, cols) = m.shape();
    let values = (0..rows)
        .flat_map(|i| (0..cols).map(move |j| (i, j)))
        .map(|ij| m[ij])
        .collect();
    array2(py, values, rows, cols)
}

/// A serializable value as a Python object (through JSON: dicts, lists, floats, None).
pub fn to_python<'py, T: serde::Serialize>(
    py: Python<'py>,
    value: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(serialization_error)?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A serializable value as JSON, for results assembled in Rust before they go to Python.
pub fn to_json<T: serde::Serialize>(value: &T) -> PyResult<serde_json::Value> {
    serde_json::to_value(value).map_err(serialization_error)
}

fn serialization_error(e: serde_json::Error) -> PyErr {
    pyo3::exceptions::PyRuntimeError::new_err(format!("serializing: {e}"))
}
