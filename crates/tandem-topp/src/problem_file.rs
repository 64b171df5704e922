//! The JSON benchmark problem format (`bench/problems/*.json`, documented in
//! `crates/tandem-fixtures/data/README.md`), shared with the peers' benchmarks.
//!
//! The path is the file's piecewise polynomial (scipy layout) when present, else a not-a-knot
//! cubic spline through `waypoints` on `path.ss_waypoints`. `urdf` is relative to the file.

use crate::Real;
use crate::constraints::{JointAcceleration, JointTorque, JointVelocity, TorqueOptions};
use crate::error::{Result, ToppError};
use crate::problem::Problem;
use crate::rows::Discretization;
use serde::Deserialize;
use serde::de::IgnoredAny;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tandem_model::{Model, model_from_urdf_file};
use tandem_path::{CubicSpline, PiecewisePolynomial};

/// A problem file. Every field of the format is known: the descriptive ones (what the problem
/// is, how its waypoints were drawn) are read and not used; any other name is an error, so
/// that a misspelled constraint is not silently dropped.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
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
    /// What the problem is (text).
    #[serde(default)]
    pub description: Option<String>,
    /// The robot's name (text; the URDF is `urdf`).
    #[serde(default)]
    pub robot: Option<String>,
    /// Seed of the waypoint draw (descriptive).
    #[serde(default)]
    pub waypoint_seed: Option<IgnoredAny>,
    /// How the waypoints were drawn (descriptive).
    #[serde(default)]
    pub waypoint_sampling: Option<IgnoredAny>,
    /// Smallest distance of the path to the position limits (rad, descriptive).
    #[serde(default)]
    pub path_min_margin_to_position_limits_rad: Option<IgnoredAny>,
    /// The traversal-time formula of the references (descriptive).
    #[serde(default)]
    pub duration_formula: Option<IgnoredAny>,
    /// Anything a generator of problem files wants to record (provenance: seeds, settings);
    /// not read. Every other unknown field is refused, so that a misspelt one is not ignored.
    #[serde(default)]
    pub metadata: Option<IgnoredAny>,
}

/// `path` of a problem file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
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
    /// The kind of path (descriptive: `cubic_spline`).
    #[serde(default, rename = "type")]
    pub kind: Option<IgnoredAny>,
    /// Which implementation made the coefficients (descriptive).
    #[serde(default)]
    pub implementation: Option<IgnoredAny>,
    /// The path's domain (descriptive; the breakpoints or knots define it).
    #[serde(default)]
    pub domain: Option<IgnoredAny>,
    /// The layout of `coefficients` (descriptive: scipy's).
    #[serde(default)]
    pub coefficients_layout: Option<IgnoredAny>,
}

/// Lower and upper bounds per joint.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsSpec {
    /// Lower bounds.
    pub lower: Vec<Real>,
    /// Upper bounds.
    pub upper: Vec<Real>,
    /// `collocation` or `interpolation`.
    #[serde(default)]
    pub discretization: Option<String>,
    /// Where the values come from (descriptive).
    #[serde(default)]
    pub source: Option<IgnoredAny>,
    /// The dynamics model of a torque limit (descriptive).
    #[serde(default)]
    pub dynamics: Option<IgnoredAny>,
    /// Dry friction per joint (N m): only zeros, Tandem's problem files model no friction.
    #[serde(default)]
    pub dry_friction_coef: Option<Vec<Real>>,
}

/// `constraints` of a problem file.
#[derive(Clone, Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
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
#[serde(deny_unknown_fields)]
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
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// The numbers of stages the references were computed with.
    #[serde(default, rename = "N_values")]
    pub n_values: Vec<usize>,
    /// Grid spacing (descriptive: `uniform`).
    #[serde(default)]
    pub spacing: Option<IgnoredAny>,
    /// What N means (descriptive).
    #[serde(default)]
    pub definition: Option<IgnoredAny>,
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

/// A JSON error at `file:line:column` with the field path (`constraints.joint_velocity.upper[0]`)
/// and, where serde names none, the value.
fn json_error(file: &Path, text: &str, e: &serde_json::Error) -> ToppError {
    let full = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    let message = full.strip_suffix(&suffix).unwrap_or(&full);
    let offset = byte_offset(text, e.line(), e.column());
    let (path, value) = json_path_at(text, offset);
    let message = if path.is_empty() {
        message.to_string()
    } else {
        let key = path.rsplit('.').next().unwrap_or(&path);
        tandem_model::chain::with_path(message, &path, key, value.as_deref())
    };
    ToppError::File {
        location: format!("{}:{}:{}", file.display(), e.line(), e.column()),
        message,
    }
}

/// Byte offset of a 1-based line and column (in characters; serde_json's position).
fn byte_offset(text: &str, line: usize, column: usize) -> usize {
    let start: usize = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum();
    let rest = &text[start.min(text.len())..];
    start
        + rest
            .char_indices()
            .nth(column)
            .map_or(rest.len(), |(i, _)| i)
}

/// The field path (`constraints.joint_velocity.upper[0]`) of the JSON value being read at byte
/// `offset`, and the text of that value when it ends before `offset`.
fn json_path_at(text: &str, offset: usize) -> (String, Option<String>) {
    enum Frame {
        Object(Option<String>),
        Array(usize),
    }
    let mut stack: Vec<Frame> = Vec::new();
    let mut value_start: Option<usize> = None;
    let mut expect_key = false;
    let bytes = text.as_bytes();
    let end = offset.min(bytes.len());
    let mut i = 0;
    while i < end {
        match bytes[i] {
            b'"' => {
                let start = i;
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                let s = text.get(start + 1..i.min(text.len())).unwrap_or_default();
                match stack.last_mut() {
                    Some(Frame::Object(key)) if expect_key => {
                        *key = Some(s.to_string());
                        expect_key = false;
                    }
                    _ => value_start = Some(start),
                }
            }
            b'{' => {
                stack.push(Frame::Object(None));
                expect_key = true;
                value_start = None;
            }
            b'[' => {
                stack.push(Frame::Array(0));
                value_start = None;
            }
            b'}' | b']' => {
                stack.pop();
                value_start = None;
            }
            b',' => {
                match stack.last_mut() {
                    Some(Frame::Object(key)) => {
                        *key = None;
                        expect_key = true;
                    }
                    Some(Frame::Array(k)) => *k += 1,
                    None => {}
                }
                value_start = None;
            }
            b':' => value_start = None,
            c if c.is_ascii_whitespace() => {}
            _ => {
                if value_start.is_none() {
                    value_start = Some(i);
                }
            }
        }
        i += 1;
    }
    let mut path = String::new();
    for f in &stack {
        match f {
            Frame::Object(Some(k)) => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
            }
            Frame::Object(None) => {}
            Frame::Array(k) => path.push_str(&format!("[{k}]")),
        }
    }
    let value = value_start
        .and_then(|s| text.get(s..end))
        .map(|v| v.trim().trim_end_matches(',').trim().to_string())
        .filter(|v| !v.is_empty() && v.len() <= 60 && !v.contains('\n'));
    (path, value)
}

/// Reads a problem file.
pub fn load_problem_file(file: impl AsRef<Path>) -> Result<LoadedProblem> {
    let file = file.as_ref();
    let text = std::fs::read_to_string(file)
        .map_err(|e| file_error(file, "", format!("cannot read: {e}")))?;
    let spec: ProblemSpec = serde_json::from_str(&text).map_err(|e| json_error(file, &text, &e))?;
    let c = &spec.constraints;
    for (name, b) in [
        ("joint_velocity", &c.joint_velocity),
        ("joint_acceleration", &c.joint_acceleration),
        ("joint_torque", &c.joint_torque),
    ] {
        let friction = b.as_ref().and_then(|b| b.dry_friction_coef.as_ref());
        if let Some((j, v)) = friction.and_then(|f| f.iter().enumerate().find(|(_, v)| **v != 0.0))
        {
            return Err(file_error(
                file,
                &format!("constraints.{name}.dry_friction_coef[{j}]"),
                format!("{v}: dry friction is not modelled in problem files; only 0 is accepted"),
            ));
        }
    }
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
