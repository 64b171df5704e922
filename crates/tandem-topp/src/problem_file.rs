//! The JSON benchmark problem format of the shared fixtures (`topp/problems/*.json`, documented
//! in `shared/fixtures/README.md`), shared with the peers' benchmarks.
//!
//! The path is the file's piecewise polynomial (scipy layout) when present, else a not-a-knot
//! cubic spline through `waypoints` on `path.ss_waypoints`. `urdf` is relative to the file.

use crate::Real;
use crate::constraints::{JointAcceleration, JointTorque, JointVelocity, TorqueOptions};
use crate::error::{Result, ToppError};
use crate::problem::Problem;
use crate::rows::Discretization;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tandem_model::{Model, model_from_urdf_file};
use tandem_path::{CubicSpline, PiecewisePolynomial};

/// The fields Tandem reads from a problem file (others are descriptive and ignored).
#[derive(Clone, Debug, Deserialize)]
pub struct ProblemSpec {
    /// Problem id.
    pub name: String,
    /// URDF path relative to the problem file.
    pub urdf: String,
    /// Number of joints.
    pub dof: usize,
    /// Joint names in order.
    #[serde(default)]
    pub joint_names: Vec<String>,
    /// Waypoints (m x dof).
    #[serde(default)]
    pub waypoints: Vec<Vec<Real>>,
    /// The path.
    pub path: PathSpec,
    /// The limits.
    pub constraints: ConstraintsSpec,
    /// Boundary path speeds.
    #[serde(default)]
    pub boundary: BoundarySpec,
    /// Grid information (the N values the references use).
    #[serde(default)]
    pub grid: Option<GridSpec>,
}

/// `path` of a problem file.
#[derive(Clone, Debug, Deserialize)]
pub struct PathSpec {
    /// Spline knots of the waypoints.
    #[serde(default)]
    pub ss_waypoints: Vec<Real>,
    /// Breakpoints of the piecewise polynomial.
    #[serde(default)]
    pub breakpoints: Vec<Real>,
    /// scipy-layout coefficients `c[k][i][j]`.
    #[serde(default)]
    pub coefficients: Vec<Vec<Vec<Real>>>,
    /// End conditions (only `not-a-knot` is read from waypoints).
    #[serde(default)]
    pub bc_type: Option<String>,
}

/// Lower and upper bounds per joint.
#[derive(Clone, Debug, Deserialize)]
pub struct BoundsSpec {
    /// Lower bounds.
    pub lower: Vec<Real>,
    /// Upper bounds.
    pub upper: Vec<Real>,
    /// `collocation` or `interpolation`.
    #[serde(default)]
    pub discretization: Option<String>,
}

/// `constraints` of a problem file.
#[derive(Clone, Debug, Deserialize, Default)]
pub struct ConstraintsSpec {
    /// Joint velocity limits (rad/s).
    pub joint_velocity: Option<BoundsSpec>,
    /// Joint acceleration limits (rad/s^2), default interpolation.
    pub joint_acceleration: Option<BoundsSpec>,
    /// Joint torque limits (N m), default collocation.
    pub joint_torque: Option<BoundsSpec>,
}

/// `boundary` of a problem file.
#[derive(Clone, Debug, Deserialize, Default)]
pub struct BoundarySpec {
    /// Path speed at the start.
    #[serde(default)]
    pub sd_start: Real,
    /// Path speed at the end.
    #[serde(default)]
    pub sd_end: Real,
}

/// `grid` of a problem file.
#[derive(Clone, Debug, Deserialize, Default)]
pub struct GridSpec {
    /// The numbers of stages the references were computed with.
    #[serde(default, rename = "N_values")]
    pub n_values: Vec<usize>,
}

/// A loaded benchmark problem.
#[derive(Clone)]
pub struct LoadedProblem {
    /// The file as read.
    pub spec: ProblemSpec,
    /// The robot.
    pub model: Arc<Model>,
    /// The problem, ready for a planner.
    pub problem: Problem,
    /// Where the file is.
    pub file: PathBuf,
}

fn file_error(file: &Path, field: &str, message: impl Into<String>) -> ToppError {
    ToppError::File {
        location: if field.is_empty() {
            file.display().to_string()
        } else {
            format!("{}: field '{field}'", file.display())
        },
        message: message.into(),
    }
}

fn discretization(
    file: &Path,
    field: &str,
    v: &Option<String>,
    default: Discretization,
) -> Result<Discretization> {
    match v.as_deref() {
        None => Ok(default),
        Some("collocation") => Ok(Discretization::Collocation),
        Some("interpolation") => Ok(Discretization::Interpolation),
        Some(other) => Err(file_error(
            file,
            field,
            format!("unknown discretization '{other}' (expected 'collocation' or 'interpolation')"),
        )),
    }
}

/// Reads a problem file.
pub fn load_problem_file(file: impl AsRef<Path>) -> Result<LoadedProblem> {
    let file = file.as_ref();
    let text = std::fs::read_to_string(file)
        .map_err(|e| file_error(file, "", format!("cannot read: {e}")))?;
    let spec: ProblemSpec = serde_json::from_str(&text).map_err(|e| ToppError::File {
        location: format!("{}:{}:{}", file.display(), e.line(), e.column()),
        message: e.to_string(),
    })?;
    let dir = file.parent().unwrap_or(Path::new("."));
    let urdf = dir.join(&spec.urdf);
    let model =
        Arc::new(model_from_urdf_file(&urdf).map_err(|e| file_error(file, "urdf", e.to_string()))?);
    if model.dof() != spec.dof {
        return Err(file_error(
            file,
            "dof",
            format!(
                "says {} joints, the URDF '{}' has {}",
                spec.dof,
                urdf.display(),
                model.dof()
            ),
        ));
    }
    if !spec.joint_names.is_empty() && spec.joint_names != model.joint_names() {
        return Err(file_error(
            file,
            "joint_names",
            format!(
                "{:?} differ from the URDF's {:?}",
                spec.joint_names,
                model.joint_names()
            ),
        ));
    }
    let path: Arc<dyn tandem_path::Path> = if !spec.path.coefficients.is_empty() {
        Arc::new(
            PiecewisePolynomial::from_scipy(&spec.path.breakpoints, &spec.path.coefficients)
                .map_err(|e| file_error(file, "path.coefficients", e.to_string()))?,
        )
    } else {
        if let Some(bc) = &spec.path.bc_type
            && bc != "not-a-knot"
        {
            return Err(file_error(
                file,
                "path.bc_type",
                format!("'{bc}' is not supported here (only not-a-knot)"),
            ));
        }
        Arc::new(
            CubicSpline::not_a_knot(&spec.path.ss_waypoints, &spec.waypoints)
                .map_err(|e| file_error(file, "waypoints", e.to_string()))?,
        )
    };
    if path.dof() != model.dof() {
        return Err(file_error(
            file,
            "path",
            format!("has {} joints, the robot {}", path.dof(), model.dof()),
        ));
    }
    let names = model.joint_names();
    let mut problem = Problem::new(path)
        .with_model(model.clone())
        .with_boundary(spec.boundary.sd_start, spec.boundary.sd_end);
    let c = &spec.constraints;
    if let Some(v) = &c.joint_velocity {
        problem = problem.with_constraint(Arc::new(JointVelocity::new(
            names.clone(),
            v.lower.clone(),
            v.upper.clone(),
        )));
    }
    if let Some(a) = &c.joint_acceleration {
        let d = discretization(
            file,
            "constraints.joint_acceleration.discretization",
            &a.discretization,
            Discretization::Interpolation,
        )?;
        problem = problem.with_constraint(Arc::new(JointAcceleration::new(
            names.clone(),
            a.lower.clone(),
            a.upper.clone(),
            d,
        )));
    }
    if let Some(t) = &c.joint_torque {
        let d = discretization(
            file,
            "constraints.joint_torque.discretization",
            &t.discretization,
            Discretization::Collocation,
        )?;
        let options = TorqueOptions {
            discretization: d,
            friction: false,
            speed_law: false,
        };
        problem = problem.with_constraint(Arc::new(JointTorque::new(
            model.clone(),
            t.lower.clone(),
            t.upper.clone(),
            options,
        )));
    }
    problem
        .validate()
        .map_err(|e| file_error(file, "constraints", e.to_string()))?;
    Ok(LoadedProblem {
        spec,
        model,
        problem,
        file: file.to_path_buf(),
    })
}
