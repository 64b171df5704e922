//! `tandem.Robot`: a robot model (URDF or Tandem model file) and its rigid-body dynamics.

use crate::convert::{array1, input_error, matrix_array, vector};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;
use tandem::Model;
use tandem::model::{crba, frame_jacobian, frame_placement, gravity_torques, rnea};

/// A frame's placement: origin (3) and rotation (3 x 3).
type Placement<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// The two formats a model is read from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Urdf,
    Toml,
}

impl Format {
    fn name(self) -> &'static str {
        match self {
            Format::Urdf => "urdf",
            Format::Toml => "toml",
        }
    }

    fn of_file(path: &std::path::Path) -> PyResult<Self> {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("toml") => Ok(Format::Toml),
            Some(e) if e.eq_ignore_ascii_case("urdf") || e.eq_ignore_ascii_case("xml") => {
                Ok(Format::Urdf)
            }
            _ => Err(input_error(format!(
                "{}: unknown model file type: expected a .urdf (or .xml) or a .toml model file",
                path.display()
            ))),
        }
    }

    fn parse(self, text: &str) -> PyResult<Model> {
        match self {
            Format::Urdf => tandem::model_from_urdf_str(text),
            Format::Toml => tandem::model_from_toml_str(text),
        }
        .map_err(input_error)
    }
}

/// A robot model: joints, inertias, frames, joint limits and actuators, with its dynamics.
/// Vectors over joints have length `dof` in the order of `joint_names`; SI units (rad, rad/s,
/// rad/s^2, N m for revolute joints; m, m/s, m/s^2, N for prismatic ones).
#[pyclass(module = "tandem._tandem", name = "Robot", frozen)]
pub struct Robot {
    /// The model, shared with the plans made with it.
    pub model: Arc<Model>,
    format: Format,
    /// The text the model was read from (pickling re-reads it).
    text: String,
}

impl Robot {
    fn read(path: PathBuf, format: Option<Format>) -> PyResult<Self> {
        let format = match format {
            Some(f) => f,
            None => Format::of_file(&path)?,
        };
        let text = std::fs::read_to_string(&path)
            .map_err(|e| input_error(format!("{}: {e}", path.display())))?;
        // Read through the file so that messages name it.
        let model = match format {
            Format::Urdf => tandem::model_from_urdf_file(&path),
            Format::Toml => tandem::model_from_toml_file(&path),
        }
        .map_err(input_error)?;
        Ok(Self {
            model: Arc::new(model),
            format,
            text,
        })
    }

    /// `q` as a joint vector of this robot (length dof), or an error naming `what`.
    fn joints(&self, q: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
        vector(q, what, self.model.dof())
    }
}

#[pymethods]
impl Robot {
    /// Reads a URDF file (`.urdf` or `.xml`).
    #[staticmethod]
    fn from_urdf(path: PathBuf) -> PyResult<Self> {
        Self::read(path, Some(Format::Urdf))
    }

    /// Reads a Tandem model file (`.toml`, docs/models.md).
    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        Self::read(path, Some(Format::Toml))
    }

    /// Reads a URDF or a Tandem model file, by its extension.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        Self::read(path, None)
    }

    /// Parses a model from its text; `format` is `"urdf"` or `"toml"`.
    #[staticmethod]
    fn from_string(text: String, format: &str) -> PyResult<Self> {
        let format = match format {
            "urdf" => Format::Urdf,
            "toml" => Format::Toml,
            other => {
                return Err(input_error(format!(
                    "format = {other:?}: expected \"urdf\" or \"toml\""
                )));
            }
        };
        Ok(Self {
            model: Arc::new(format.parse(&text)?),
            format,
            text,
        })
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> String {
        self.model.name().to_string()
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// The joints' names, in the order of every joint vector.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names()
    }

    /// The frames' names (links and extra frames), for `jacobian`.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model.frames().iter().map(|f| f.name.clone()).collect()
    }

    /// The joint limits as arrays of length dof: `lower`, `upper` (position), `velocity`,
    /// `acceleration`, `effort` (inf where the model has none; a URDF has no acceleration
    /// limits).
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let joints: Vec<_> = (0..self.model.dof())
            .map(|i| self.model.joint(i).limits)
            .collect();
        let d = PyDict::new(py);
        let column = |f: fn(&tandem::JointLimits) -> f64| joints.iter().map(f).collect::<Vec<_>>();
        d.set_item("lower", array1(py, column(|l| l.lower)))?;
        d.set_item("upper", array1(py, column(|l| l.upper)))?;
        d.set_item("velocity", array1(py, column(|l| l.velocity)))?;
        d.set_item("acceleration", array1(py, column(|l| l.acceleration)))?;
        d.set_item("effort", array1(py, column(|l| l.effort)))?;
        Ok(d)
    }

    /// Inverse dynamics `tau = M(q) qdd + C(q, qd) qd + g(q)` (RNEA), with the model's
    /// gravity; `q`, `qd`, `qdd` of length dof; returns the torques (length dof).
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd, qdd) = (
            self.joints(q, "q")?,
            self.joints(qd, "qd")?,
            self.joints(qdd, "qdd")?,
        );
        let mut data = self.model.create_data();
        let tau = rnea(&self.model, &mut data, &q, &qd, &qdd).map_err(input_error)?;
        Ok(array1(py, tau.to_vec()))
    }

    /// The joint-space mass matrix `M(q)` (dof x dof, CRBA).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.joints(q, "q")?;
        let mut data = self.model.create_data();
        let m = crba(&self.model, &mut data, &q).map_err(input_error)?;
        matrix_array(py, m)
    }

    /// The gravity torques `g(q)` (length dof).
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.joints(q, "q")?;
        let mut data = self.model.create_data();
        let g = gravity_torques(&self.model, &mut data, &q).map_err(input_error)?;
        Ok(array1(py, g.to_vec()))
    }

    /// The 6 x dof Jacobian of frame `frame` at `q`, world-aligned at the frame's origin: rows
    /// 0-2 give the origin's linear velocity (m/s), rows 3-5 the angular velocity (rad/s), in
    /// world axes (Pinocchio's `LOCAL_WORLD_ALIGNED`).
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.joints(q, "q")?;
        let id = self.model.frame_id(frame).map_err(input_error)?;
        let mut data = self.model.create_data();
        let j = frame_jacobian(&self.model, &mut data, &q, id).map_err(input_error)?;
        matrix_array(py, j)
    }

    /// The world placement of frame `frame` at `q`: its origin (3, m) and its rotation (3 x 3,
    /// frame to world axes).
    fn placement<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
    ) -> PyResult<Placement<'py>> {
        let q = self.joints(q, "q")?;
        let id = self.model.frame_id(frame).map_err(input_error)?;
        let mut data = self.model.create_data();
        let x = frame_placement(&self.model, &mut data, &q, id).map_err(input_error)?;
        Ok((
            array1(py, x.pos.iter().copied().collect()),
            matrix_array(py, &x.rot)?,
        ))
    }

    /// Pickles as the model's text.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (String, &'static str))> {
        let this = slf.get();
        let rebuild = slf.get_type().getattr("from_string")?;
        Ok((rebuild, (this.text.clone(), this.format.name())))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, dof={}, joints={:?})",
            self.model.name(),
            self.model.dof(),
            self.model.joint_names()
        )
    }
}
