//! Inline model descriptions: a chain given joint by joint, for the robots of the papers that
//! have no URDF (planar 3R arms, a lead-screw positioning table, ...).
//!
//! The same description is read from a TOML *model file* (see `docs/models.md`) or built in code
//! with [`ChainSpec`]. Motor-side data (motor torque and speed limits, lead screws) is converted
//! to the joint side here, once.

use crate::Real;
use crate::actuator::{Actuator, BrakingQuadrant, TorqueSpeedLaw};
use crate::error::{ModelError, Result};
use crate::model::{Joint, JointKind, JointLimits, Model, ModelBuilder};
use crate::spatial::{SpatialInertia, Transform};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A whole model: a tree of joints, each carrying one link, plus extra frames.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainSpec {
    /// Model name.
    pub name: String,
    /// Gravity in world coordinates (m/s^2); default (0, 0, -9.81).
    #[serde(default = "default_gravity")]
    pub gravity: [Real; 3],
    /// Name of the base (world) frame; default `"base"`.
    #[serde(default = "default_base")]
    pub base: String,
    /// Joints, parents before children. Without `parent`, a joint hangs from the link of the
    /// joint before it (a serial chain).
    #[serde(default, rename = "joint")]
    pub joints: Vec<JointSpec>,
    /// Extra named frames on links.
    #[serde(default, rename = "frame")]
    pub frames: Vec<FrameSpec>,
}

fn default_gravity() -> [Real; 3] {
    crate::model::DEFAULT_GRAVITY
}

fn default_base() -> String {
    "base".into()
}

/// A placement: translation `xyz` (m) and URDF roll-pitch-yaw `rpy` (rad).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct OriginSpec {
    /// Translation (m).
    #[serde(default)]
    pub xyz: [Real; 3],
    /// Roll, pitch, yaw (rad).
    #[serde(default)]
    pub rpy: [Real; 3],
}

impl OriginSpec {
    /// The placement this describes.
    pub fn transform(&self) -> Transform {
        Transform::from_xyz_rpy(self.xyz, self.rpy)
    }
}

/// Joint kinds of a model file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointType {
    /// Rotation, with position limits.
    Revolute,
    /// Rotation without position limits.
    Continuous,
    /// Translation along the axis.
    Prismatic,
    /// No motion: the link is merged into its parent.
    Fixed,
}

/// One joint and the link it moves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Joint name.
    pub name: String,
    /// Joint kind.
    #[serde(rename = "type")]
    pub kind: JointType,
    /// Axis in the joint frame; default (0, 0, 1).
    #[serde(default = "default_axis")]
    pub axis: [Real; 3],
    /// Placement of the joint frame in the parent link's frame. Default: `[length, 0, 0]` of the
    /// parent link when it has a `length`, else the identity.
    #[serde(default)]
    pub origin: Option<OriginSpec>,
    /// Parent link name; default: the previous joint's link (or the base for the first joint).
    #[serde(default)]
    pub parent: Option<String>,
    /// Joint-side limits; missing ones are unlimited.
    #[serde(default)]
    pub limits: LimitsSpec,
    /// Drive data (joint side unless a field says motor).
    #[serde(default)]
    pub actuator: ActuatorSpec,
    /// The link this joint moves.
    pub link: LinkSpec,
}

fn default_axis() -> [Real; 3] {
    [0.0, 0.0, 1.0]
}

/// Joint-side limits. Missing values mean no limit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Lower position limit (rad or m).
    pub lower: Option<Real>,
    /// Upper position limit (rad or m).
    pub upper: Option<Real>,
    /// Speed limit (rad/s or m/s).
    pub velocity: Option<Real>,
    /// Acceleration limit (rad/s^2 or m/s^2).
    pub acceleration: Option<Real>,
    /// Stall torque / force limit (N m or N).
    pub effort: Option<Real>,
}

/// Drive data. Joint-side fields and their motor-side counterparts are alternatives.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// Gear ratio (motor speed / joint speed); default 1. Excludes `lead_screw`.
    pub gear_ratio: Option<Real>,
    /// A lead screw driving a prismatic joint: ratio 2 pi / pitch, screw inertia as rotor inertia.
    pub lead_screw: Option<LeadScrewSpec>,
    /// Rotor inertia, motor side (kg m^2).
    pub rotor_inertia: Option<Real>,
    /// Viscous friction, joint side (N m s/rad or N s/m).
    pub viscous_friction: Option<Real>,
    /// Viscous friction (damping), motor side (N m s/rad); times ratio^2 on the joint side.
    pub motor_viscous_friction: Option<Real>,
    /// Coulomb friction, joint side (N m or N).
    pub coulomb_friction: Option<Real>,
    /// Motor torque limit (N m); times the ratio it becomes the joint's effort limit.
    pub motor_torque_limit: Option<Real>,
    /// Motor speed limit (rad/s); divided by the ratio it becomes the joint's velocity limit.
    pub motor_speed_limit: Option<Real>,
    /// Motor speed limit in revolutions per minute (alternative to `motor_speed_limit`).
    pub motor_speed_limit_rpm: Option<Real>,
    /// Torque-speed law; default constant.
    pub torque_speed: Option<TorqueSpeedSpec>,
}

/// A lead screw: pitch (m per revolution) and screw inertia (kg m^2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LeadScrewSpec {
    /// Travel per screw revolution (m), > 0.
    pub pitch: Real,
    /// Inertia of the screw (and motor rotor) about its axis (kg m^2).
    pub inertia: Real,
}

/// Torque-speed law of a model file.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TorqueSpeedSpec {
    /// Constant limit.
    Constant,
    /// Linear DC-motor law, given by one of: the joint-side no-load speed (rad/s or m/s); the
    /// motor-side no-load speed (rad/s); or the fraction of stall torque left at the joint's
    /// velocity limit (Jouaneh, Dornfeld & Tomizuka: 0.5).
    Linear {
        /// Joint-side no-load speed.
        no_load_speed: Option<Real>,
        /// Motor-side no-load speed (rad/s).
        motor_no_load_speed: Option<Real>,
        /// Fraction of the stall torque available at the velocity limit, in [0, 1).
        fraction_at_velocity_limit: Option<Real>,
        /// Braking quadrant; default symmetric.
        #[serde(default)]
        braking: BrakingQuadrant,
    },
}

/// Inertial data of a link, in the link frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Link name (also the name of its frame).
    pub name: String,
    /// Distance to the next joint along the link's x axis (m). Places the next joint and adds a
    /// frame `<name>_tip` at `[length, 0, 0]`.
    #[serde(default)]
    pub length: Option<Real>,
    /// Mass (kg); default 0.
    #[serde(default)]
    pub mass: Real,
    /// Centre of mass in the link frame (m); default: mid-link `[length / 2, 0, 0]`, else origin.
    #[serde(default)]
    pub com: Option<[Real; 3]>,
    /// Rotational inertia about the centre of mass; default zero (a point mass).
    #[serde(default)]
    pub inertia: Option<InertiaSpec>,
}

/// A rotational inertia about the centre of mass, in link axes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum InertiaSpec {
    /// Explicit tensor entries (kg m^2).
    Tensor {
        /// I_xx.
        ixx: Real,
        /// I_yy.
        iyy: Real,
        /// I_zz.
        izz: Real,
        /// I_xy.
        #[serde(default)]
        ixy: Real,
        /// I_xz.
        #[serde(default)]
        ixz: Real,
        /// I_yz.
        #[serde(default)]
        iyz: Real,
    },
    /// A solid cylinder of the link's mass along the link's x axis.
    SolidCylinder {
        /// The cylinder.
        solid_cylinder: CylinderSpec,
    },
}

/// A solid cylinder along the link's x axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderSpec {
    /// Radius (m).
    pub radius: Real,
    /// Length (m); default the link's length.
    pub length: Option<Real>,
}

/// An extra named frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameSpec {
    /// Frame name.
    pub name: String,
    /// Link it is attached to (or the base).
    pub parent: String,
    /// Placement in the link frame.
    #[serde(default)]
    pub origin: OriginSpec,
}

/// Loads a TOML model file.
pub fn model_from_toml_file(path: impl AsRef<Path>) -> Result<Model> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    model_from_toml_named(&text, &path.display().to_string())
}

/// Parses a TOML model description from a string.
pub fn model_from_toml_str(text: &str) -> Result<Model> {
    model_from_toml_named(text, "<string>")
}

fn model_from_toml_named(text: &str, source: &str) -> Result<Model> {
    let spec: ChainSpec = from_toml(text, source).map_err(|e| ModelError::ModelFileSyntax {
        location: e.location,
        message: e.message,
    })?;
    spec.build()
}

/// 1-based line and column (in characters) of byte offset `at` in `text`.
pub fn line_col(text: &str, at: usize) -> (usize, usize) {
    let mut at = at.min(text.len());
    while at > 0 && !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// A TOML file that does not read: where (`origin:line:column`) and what, naming the field
/// path and the value (`limits.acceleration[0] = nan: not a number`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TomlError {
    /// `origin:line:column` (or `origin` when the position is unknown).
    pub location: String,
    /// What is wrong, with the field path and the value.
    pub message: String,
}

impl std::fmt::Display for TomlError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.location, self.message)
    }
}

type Span = std::ops::Range<usize>;
type Node<'i> = toml::Spanned<toml::de::DeValue<'i>>;

/// Reads TOML `text` (named `origin` in messages) into `T`. Besides the TOML and serde checks,
/// a NaN anywhere is refused, and every message names the line, column, field path
/// (`arm[1].model`, `limits.acceleration[0]`) and value; a key or section given twice names its
/// first line. Shared by the model, scenario, cooperative and table files.
pub fn from_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    origin: &str,
) -> std::result::Result<T, TomlError> {
    let at = |span: Option<Span>| match span {
        Some(s) => {
            let (line, col) = line_col(text, s.start);
            format!("{origin}:{line}:{col}")
        }
        None => origin.to_string(),
    };
    let (tree, errors) = toml::de::DeTable::parse_recoverable(text);
    if let Some(e) = errors.first() {
        let message = e.message().trim();
        let message = match e.span() {
            Some(span) if message.starts_with("duplicate key") => {
                duplicate_message(text, span.start)
            }
            _ => message.to_string(),
        };
        return Err(TomlError {
            location: at(e.span()),
            message,
        });
    }
    if let Some((path, span)) = tree
        .get_ref()
        .iter()
        .find_map(|(k, v)| find_nan(v, k.get_ref()))
    {
        return Err(TomlError {
            message: format!(
                "{path} = {}: not a number; give a finite number",
                text.get(span.clone()).unwrap_or("nan").trim()
            ),
            location: at(Some(span)),
        });
    }
    toml::from_str(text).map_err(|e| {
        let raw = e.message().trim().to_string();
        let message = match e.span().and_then(|s| path_at(tree.get_ref(), "", s.start)) {
            Some((path, key, span)) => with_path(&raw, &path, &key, value_text(text, &span)),
            None => raw,
        };
        TomlError {
            location: at(e.span()),
            message,
        }
    })
}

/// Where a field is written in TOML `text`: `(line, column)` of the value at `path`
/// (`object.com[0]`, `arm[1].base.xyz`, `split.varying.knots`), or of the nearest enclosing
/// field written in the file when the path goes deeper than the file does (a default, or a
/// value computed from it). `None` when not even the first key is in the file. For messages
/// about values that read but are not admissible, found after reading.
pub fn field_location(text: &str, path: &str) -> Option<(usize, usize)> {
    use toml::de::DeValue;
    let tree = toml::de::DeTable::parse(text).ok()?;
    let mut found: Option<Span> = None;
    let mut table: Option<&toml::de::DeTable<'_>> = Some(tree.get_ref());
    for segment in path.split('.') {
        let mut parts = segment.split('[');
        let key = parts.next().unwrap_or_default();
        let Some(mut node) = table.and_then(|t| t.get(key)) else {
            break;
        };
        found = Some(node.span());
        for index in parts {
            let Some(i) = index
                .strip_suffix(']')
                .and_then(|i| i.parse::<usize>().ok())
            else {
                break;
            };
            let DeValue::Array(a) = node.get_ref() else {
                break;
            };
            let Some(x) = a.get(i) else {
                break;
            };
            found = Some(x.span());
            node = x;
        }
        table = match node.get_ref() {
            DeValue::Table(t) => Some(t),
            _ => None,
        };
    }
    found.map(|span| line_col(text, span.start))
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// The path and span of the first NaN float in a value.
fn find_nan(v: &Node<'_>, path: &str) -> Option<(String, Span)> {
    use toml::de::DeValue;
    match v.get_ref() {
        DeValue::Float(f) => f
            .as_str()
            .to_ascii_lowercase()
            .contains("nan")
            .then(|| (path.to_string(), v.span())),
        DeValue::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, x)| find_nan(x, &format!("{path}[{i}]"))),
        DeValue::Table(t) => t
            .iter()
            .find_map(|(k, x)| find_nan(x, &join(path, k.get_ref()))),
        _ => None,
    }
}

/// The deepest field of `table` whose key or value contains byte `at`: its path, its own key
/// and the span of its value.
fn path_at(
    table: &toml::de::DeTable<'_>,
    prefix: &str,
    at: usize,
) -> Option<(String, String, Span)> {
    table.iter().find_map(|(k, v)| {
        let path = join(prefix, k.get_ref());
        value_path_at(v, &path, k.get_ref(), at).or_else(|| {
            k.span()
                .contains(&at)
                .then(|| (path.clone(), k.get_ref().to_string(), v.span()))
        })
    })
}

fn value_path_at(v: &Node<'_>, path: &str, key: &str, at: usize) -> Option<(String, String, Span)> {
    use toml::de::DeValue;
    let inner = match v.get_ref() {
        DeValue::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, x)| value_path_at(x, &format!("{path}[{i}]"), key, at)),
        DeValue::Table(t) => path_at(t, path, at),
        _ => None,
    };
    inner.or_else(|| {
        v.span()
            .contains(&at)
            .then(|| (path.to_string(), key.to_string(), v.span()))
    })
}

/// The text of a value for a message: one line of at most 60 characters, else None.
fn value_text<'a>(text: &'a str, span: &Span) -> Option<&'a str> {
    let v = text.get(span.clone())?.trim();
    (!v.is_empty() && !v.contains('\n') && v.chars().count() <= 60).then_some(v)
}

/// Puts the field path (and the value, when the message does not name it) in front of a serde
/// message; serde's "invalid type: X, expected Y" becomes "expected Y, found X". `key` is the
/// field's own name (the last part of `path`), `value` the value's text as written. Shared by
/// the TOML reader here and the JSON problem-file reader.
pub fn with_path(message: &str, path: &str, key: &str, value: Option<&str>) -> String {
    let message = match message
        .strip_prefix("invalid type: ")
        .and_then(|m| m.split_once(", expected "))
    {
        Some((found, expected)) => {
            let expected = match expected {
                "f64" | "f32" => "a number",
                "usize" | "u64" | "u32" | "i64" | "i32" => "a whole number",
                "bool" => "true or false",
                other => other,
            };
            format!("expected {expected}, found {found}")
        }
        None => message.to_string(),
    };
    if message.starts_with("unknown field") || message.starts_with("missing field") {
        return format!("{path}: {message}");
    }
    if let Some(rest) = message.strip_prefix(&format!("{key} = ")) {
        return format!("{path} = {rest}");
    }
    let first_clause = message.split(':').next().unwrap_or_default();
    match value {
        Some(v) if !first_clause.contains(" = ") => format!("{path} = {v}: {message}"),
        _ => format!("{path}: {message}"),
    }
}

/// The name inside a section header line (`[limits]`, `[[arm]]`, `[planner.dp]`).
fn header_name(line: &str) -> String {
    line.trim_start_matches('[')
        .split(']')
        .next()
        .unwrap_or_default()
        .replace([' ', '"'], "")
}

/// "section [limits] is given twice (first at line 5)" for a duplicate key at byte `at`.
fn duplicate_message(text: &str, at: usize) -> String {
    let line_start = text[..at.min(text.len())].rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next().unwrap_or_default().trim();
    let key_of = |l: &str| {
        l.split('=')
            .next()
            .unwrap_or_default()
            .replace([' ', '"'], "")
    };
    let before: Vec<(usize, &str)> = text[..line_start]
        .lines()
        .map(str::trim)
        .enumerate()
        .collect();
    // A section header names its path whole; a key is relative to the section above it.
    let (what, first) = if line.starts_with('[') {
        let name = header_name(line);
        let first = before
            .iter()
            .find(|(_, l)| l.starts_with('[') && header_name(l) == name)
            .map(|(k, _)| k + 1);
        (format!("section [{name}]"), first)
    } else {
        let key = key_of(line);
        let section = before.iter().rposition(|(_, l)| l.starts_with('['));
        let from = section.map_or(0, |k| k + 1);
        let first = before[from..]
            .iter()
            .find(|(_, l)| !l.starts_with('#') && l.contains('=') && key_of(l) == key)
            .map(|(k, _)| k + 1);
        let name = section
            .map(|k| header_name(before[k].1))
            .unwrap_or_default();
        (join(&name, &key), first)
    };
    match first {
        Some(l) => format!("{what} is given twice (first at line {l}); give it once"),
        None => format!("{what} is given twice; give it once"),
    }
}

impl ChainSpec {
    /// Builds the model, converting motor-side data to the joint side.
    pub fn build(&self) -> Result<Model> {
        let mut builder = ModelBuilder::new(&self.name, &self.base);
        builder.gravity(Vector3::from(self.gravity));
        // Link name -> (where it is, its placement there, its length).
        let mut previous: Option<&str> = None;
        let mut lengths: Vec<(String, Option<Real>)> = vec![(self.base.clone(), None)];
        for js in &self.joints {
            let parent_name = js
                .parent
                .as_deref()
                .or(previous)
                .unwrap_or(self.base.as_str())
                .to_string();
            let (parent, parent_placement) =
                builder
                    .frame(&parent_name)
                    .ok_or_else(|| ModelError::BadJoint {
                        joint: js.name.clone(),
                        reason: format!(
                            "parent link '{parent_name}' is not defined before this joint"
                        ),
                    })?;
            let parent_length = lengths
                .iter()
                .find(|(n, _)| *n == parent_name)
                .and_then(|(_, l)| *l);
            let origin = match (&js.origin, parent_length) {
                (Some(o), _) => o.transform(),
                (None, Some(l)) => Transform::from_translation(Vector3::new(l, 0.0, 0.0)),
                (None, None) => Transform::identity(),
            };
            let origin = parent_placement.compose(&origin);
            let inertia = js.link.inertia(&js.name)?;
            match js.kind {
                JointType::Fixed => {
                    builder.add_fixed_link(parent, origin, &js.link.name, inertia)?
                }
                kind => {
                    let joint = js.joint(kind, origin)?;
                    builder.add_joint(parent, joint, &js.link.name, inertia)?;
                }
            }
            if let Some(l) = js.link.length {
                let (p, x) = builder
                    .frame(&js.link.name)
                    .ok_or_else(|| ModelError::BadTree {
                        reason: format!("link '{}' vanished", js.link.name),
                    })?;
                let tip = x.compose(&Transform::from_translation(Vector3::new(l, 0.0, 0.0)));
                builder.add_frame(&format!("{}_tip", js.link.name), p, tip)?;
            }
            lengths.push((js.link.name.clone(), js.link.length));
            previous = Some(js.link.name.as_str());
        }
        for f in &self.frames {
            let (p, x) = builder
                .frame(&f.parent)
                .ok_or_else(|| ModelError::BadTree {
                    reason: format!(
                        "frame '{}' names parent link '{}', which is not defined",
                        f.name, f.parent
                    ),
                })?;
            builder.add_frame(&f.name, p, x.compose(&f.origin.transform()))?;
        }
        builder.build()
    }
}

impl LinkSpec {
    fn inertia(&self, joint: &str) -> Result<SpatialInertia> {
        let default_com = self.length.map_or([0.0; 3], |l| [l / 2.0, 0.0, 0.0]);
        let com = Vector3::from(self.com.unwrap_or(default_com));
        let ic =
            match self.inertia {
                None => Matrix3::zeros(),
                Some(InertiaSpec::Tensor {
                    ixx,
                    iyy,
                    izz,
                    ixy,
                    ixz,
                    iyz,
                }) => Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
                Some(InertiaSpec::SolidCylinder { solid_cylinder: c }) => {
                    let l = c.length.or(self.length).ok_or_else(|| ModelError::BadInertia {
                    link: self.name.clone(),
                    reason: format!(
                        "solid_cylinder needs a length (the link of joint '{joint}' has none)"
                    ),
                })?;
                    let m = self.mass;
                    let axial = m * c.radius * c.radius / 2.0;
                    let transverse = m * (3.0 * c.radius * c.radius + l * l) / 12.0;
                    Matrix3::from_diagonal(&Vector3::new(axial, transverse, transverse))
                }
            };
        Ok(SpatialInertia::from_com(self.mass, com, ic))
    }
}

impl JointSpec {
    fn joint(&self, kind: JointType, origin: Transform) -> Result<Joint> {
        let bad = |reason: String| ModelError::BadJoint {
            joint: self.name.clone(),
            reason,
        };
        let a = &self.actuator;
        let (gear_ratio, screw_inertia) = match (a.gear_ratio, a.lead_screw) {
            (Some(_), Some(_)) => {
                return Err(bad(
                    "give either actuator.gear_ratio or actuator.lead_screw, not both".into(),
                ));
            }
            (Some(g), None) => (g, None),
            (None, Some(ls)) => {
                if !(ls.pitch.is_finite() && ls.pitch > 0.0) {
                    return Err(bad(format!(
                        "lead_screw.pitch = {} must be positive",
                        ls.pitch
                    )));
                }
                (2.0 * std::f64::consts::PI / ls.pitch, Some(ls.inertia))
            }
            (None, None) => (1.0, None),
        };
        if screw_inertia.is_some() && a.rotor_inertia.is_some() {
            return Err(bad(
                "give the screw inertia in lead_screw.inertia or actuator.rotor_inertia, not both"
                    .into(),
            ));
        }
        let rotor_inertia = screw_inertia.or(a.rotor_inertia).unwrap_or(0.0);
        let either = |joint_side: Option<Real>, motor_side: Option<Real>, name: &str| match (
            joint_side, motor_side,
        ) {
            (Some(_), Some(_)) => Err(bad(format!(
                "{name} is given both on the joint and on the motor side"
            ))),
            (Some(v), None) => Ok(Some(v)),
            (None, m) => Ok(m),
        };
        let effort = either(
            self.limits.effort,
            a.motor_torque_limit.map(|t| t * gear_ratio),
            "the torque limit",
        )?;
        let motor_speed = match (a.motor_speed_limit, a.motor_speed_limit_rpm) {
            (Some(_), Some(_)) => {
                return Err(bad(
                    "give motor_speed_limit or motor_speed_limit_rpm, not both".into(),
                ));
            }
            (Some(w), None) => Some(w),
            (None, Some(rpm)) => Some(rpm * 2.0 * std::f64::consts::PI / 60.0),
            (None, None) => None,
        };
        let velocity = either(
            self.limits.velocity,
            motor_speed.map(|w| w / gear_ratio),
            "the speed limit",
        )?;
        let viscous = either(
            a.viscous_friction,
            a.motor_viscous_friction
                .map(|d| d * gear_ratio * gear_ratio),
            "viscous friction",
        )?;
        let velocity = velocity.unwrap_or(Real::INFINITY);
        let torque_speed = match a.torque_speed {
            None | Some(TorqueSpeedSpec::Constant) => TorqueSpeedLaw::Constant,
            Some(TorqueSpeedSpec::Linear {
                no_load_speed,
                motor_no_load_speed,
                fraction_at_velocity_limit,
                braking,
            }) => {
                let w0 = match (
                    no_load_speed,
                    motor_no_load_speed,
                    fraction_at_velocity_limit,
                ) {
                    (Some(w), None, None) => w,
                    (None, Some(w), None) => w / gear_ratio,
                    (None, None, Some(f)) => {
                        if !(0.0..1.0).contains(&f) {
                            return Err(bad(format!(
                                "fraction_at_velocity_limit = {f} must be in [0, 1)"
                            )));
                        }
                        if !velocity.is_finite() {
                            return Err(bad(
                                "fraction_at_velocity_limit needs a finite velocity limit".into(),
                            ));
                        }
                        velocity / (1.0 - f)
                    }
                    _ => {
                        return Err(bad(
                            "a linear torque-speed law needs exactly one of no_load_speed, motor_no_load_speed, fraction_at_velocity_limit".into(),
                        ));
                    }
                };
                TorqueSpeedLaw::Linear {
                    no_load_speed: w0,
                    braking,
                }
            }
        };
        let continuous = kind == JointType::Continuous;
        Ok(Joint {
            name: self.name.clone(),
            kind: if kind == JointType::Prismatic {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            },
            axis: Vector3::from(self.axis),
            origin,
            limits: JointLimits {
                lower: if continuous {
                    Real::NEG_INFINITY
                } else {
                    self.limits.lower.unwrap_or(Real::NEG_INFINITY)
                },
                upper: if continuous {
                    Real::INFINITY
                } else {
                    self.limits.upper.unwrap_or(Real::INFINITY)
                },
                velocity,
                acceleration: self.limits.acceleration.unwrap_or(Real::INFINITY),
                effort: effort.unwrap_or(Real::INFINITY),
            },
            actuator: Actuator {
                gear_ratio,
                rotor_inertia,
                viscous_friction: viscous.unwrap_or(0.0),
                coulomb_friction: a.coulomb_friction.unwrap_or(0.0),
                torque_speed,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based() {
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
        assert_eq!(line_col("ab\ncd", 99), (2, 3));
    }

    #[test]
    fn field_location_finds_values_in_sections_lists_and_arrays_of_tables() {
        let text = "[object]\nmass = 2.0\ncom = [0.0, 5.0, 0.0]\n\n[[arm]]\nname = \"a\"\n\n[[arm]]\nname = \"b\"\nbase = { xyz = [1.0, 2.0, 3.0] }\n";
        assert_eq!(field_location(text, "object.com[1]"), Some((3, 13)));
        assert_eq!(field_location(text, "arm[1].base.xyz[2]"), Some((10, 27)));
        assert_eq!(field_location(text, "arm[1].name"), Some((9, 8)));
        // Deeper than the file: the nearest enclosing value written.
        assert_eq!(field_location(text, "object.com[7]"), Some((3, 7)));
        assert_eq!(field_location(text, "planner.method"), None);
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Doc {
        a: Option<Inner>,
        list: Option<Vec<Inner>>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        x: Option<Vec<f64>>,
        n: Option<usize>,
    }

    fn message(text: &str) -> String {
        from_toml::<Doc>(text, "f.toml").unwrap_err().to_string()
    }

    #[test]
    fn toml_errors_name_the_line_the_field_path_and_the_value() {
        assert_eq!(
            message("[a]\nx = [1.0, nan]\n"),
            "f.toml:2:11: a.x[1] = nan: not a number; give a finite number"
        );
        assert_eq!(
            message("[a]\nx = [1.0, \"fast\"]\n"),
            "f.toml:2:11: a.x[1] = \"fast\": expected a number, found string \"fast\""
        );
        assert_eq!(
            message("[[list]]\nn = 1\n[[list]]\nn = \"many\"\n"),
            "f.toml:4:5: list[1].n = \"many\": expected a whole number, found string \"many\""
        );
        let m = message("[a]\nnn = 3\n");
        assert!(m.starts_with("f.toml:2:1: a.nn: unknown field `nn`"), "{m}");
        assert_eq!(
            message("[a]\nn = 1\n\n[a]\nn = 2\n"),
            "f.toml:4:2: section [a] is given twice (first at line 1); give it once"
        );
        assert_eq!(
            message("[a]\nn = 1\nn = 2\n"),
            "f.toml:3:1: a.n is given twice (first at line 2); give it once"
        );
        assert!(from_toml::<Doc>("[a]\nx = [1.0]\n", "f.toml").is_ok());
    }
}
