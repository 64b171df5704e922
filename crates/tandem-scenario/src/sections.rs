//! The sections every kind of scenario shares, declared once: `[robot]` ([`DeviceSpec`]),
//! `[path]` ([`PathSpec`], with its `blend`, [`BlendSpec`]), `[limits]` ([`LimitsSpec`]),
//! `[boundary]` ([`BoundarySpec`]), `[planner]` ([`PlannerSpec`], generic over the kind's
//! planner names) and `[output]` ([`OutputSpec`]).
//!
//! Every section is a plain struct with `deny_unknown_fields`, so that a misspelled field is an
//! error at its line and column with the nearest valid name. A section holds the fields of
//! every kind that reads it; a kind refuses, at its line, a field given that it does not use
//! ([`not_here`]), rather than ignoring it. Values are checked where they are read (NaN,
//! negative limits, unknown keywords), lengths once the robot is known. The format is
//! documented field by field in `docs/scenarios.md`.

use crate::error::Result;
use crate::methods::ArmMethod;
use crate::source::SourceFile;
use crate::values::{GridpointsSpec, JointValues, LimitSpec, OneOrMany, TorqueSpeedChoice};
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, de::value::MapAccessDeserializer};
use std::fmt;
use std::path::PathBuf;
use tandem_path::CornerBlend;
use tandem_topp::Discretization;
use tandem_topp::planners::dp::{DpSettings, EnergyMeasure};
use tandem_topp::trajectory::Parameterization;
use toml::Spanned;

/// A placement: translation `xyz` (m) and roll-pitch-yaw `rpy` (rad, URDF convention).
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Translation (m).
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (rad).
    #[serde(default)]
    pub rpy: [f64; 3],
}

/// `[robot]`: a robot from a URDF or a Tandem model file, placed in the world.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeviceSpec {
    /// Name for messages (default: the model's).
    pub name: Option<String>,
    /// URDF file, relative to the scenario file.
    pub urdf: Option<Spanned<String>>,
    /// Tandem model file (`.toml`, docs/models.md), relative to the scenario file.
    pub model: Option<Spanned<String>>,
    /// Placement of the robot's base (root link) in the world (single arm).
    pub base: Option<PoseSpec>,
    /// Gravity (m/s^2, world frame); default the model's ((0, 0, -9.81) for URDF) (single arm).
    pub gravity: Option<[f64; 3]>,
    /// Drive-train overrides (single arm).
    pub actuators: Option<Spanned<ActuatorOverrides>>,
}

/// Drive-train data that replaces the model's, per joint (a number for every joint or a list).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorOverrides {
    /// Gear ratio (motor speed / joint speed, > 0).
    pub gear_ratio: Option<JointValues>,
    /// Rotor inertia, motor side (kg m^2, >= 0); adds `gear_ratio^2 * rotor_inertia` to M.
    pub rotor_inertia: Option<JointValues>,
    /// Viscous friction, joint side (N m s/rad or N s/m, >= 0).
    pub viscous_friction: Option<JointValues>,
    /// Coulomb friction, joint side (N m or N, >= 0).
    pub coulomb_friction: Option<JointValues>,
}

/// `[path]`: joint waypoints through a spline, or a Cartesian path of the tool (lifted by IK
/// for a single arm; relative to the table for a robot and a table).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// `"joint"` or `"cartesian"` (default: `"joint"` when `waypoints` is given, else
    /// `"cartesian"`).
    pub kind: Option<Spanned<String>>,
    // --- joint paths
    /// Joint waypoints (rad or m), one list of dof numbers per waypoint.
    pub waypoints: Option<Spanned<Vec<Vec<f64>>>>,
    /// Path parameter of each waypoint (strictly increasing; default uniform on [0, 1]).
    pub knots: Option<Spanned<Vec<f64>>>,
    /// `"not_a_knot"` (default, scipy's and toppra's), `"natural"`, `"clamped"` (zero `q'` at
    /// both ends) or `"linear"` (straight segments, sharp corners at the waypoints).
    pub spline: Option<Spanned<String>>,
    // --- Cartesian paths
    /// `"line"`, `"polyline"` or `"arc"`; for a robot and a table `"line"`, `"polyline"` or
    /// `"corner"`.
    pub shape: Option<Spanned<String>>,
    /// Points of the shape (m): line 2, polyline >= 2 vertices, arc 3 (start, via, end).
    pub points: Option<Spanned<Vec<[f64; 3]>>>,
    /// Whether `points` are offsets from the tool's position at `start` (world axes). Default
    /// false (world coordinates).
    pub relative: Option<bool>,
    /// Corner blends of a polyline (or a corner).
    pub blend: Option<Spanned<BlendSpec>>,
    /// The tool frame (default: the child link of the last joint; for a robot and a table
    /// `<last link>_tip`, else the last link).
    pub frame: Option<Spanned<String>>,
    /// Tool offset in that frame.
    pub tool: Option<PoseSpec>,
    /// Joint configuration the IK starts from (rad or m, dof numbers).
    pub start: Option<Spanned<Vec<f64>>>,
    /// `"fixed"` (the tool keeps its orientation at `start`) or `"free"` (position only).
    /// Default fixed for arms with 6 joints or more, free otherwise.
    pub orientation: Option<Spanned<String>>,
    /// Inverse-kinematics settings.
    pub ik: Option<IkSpec>,
    // --- the corner of a robot and a table (`shape = "corner"`)
    /// Corner point (m).
    pub corner: Option<[f64; 3]>,
    /// Interior angle (degrees, in (0, 180)).
    pub angle_deg: Option<f64>,
    /// Total length (m; each leg is half). Default `0.3 sqrt(2)` (Jouaneh, Dornfeld &
    /// Tomizuka's).
    pub length: Option<f64>,
    /// Direction from the corner into the angle (along its bisector). Default `[-1, 0, 0]`.
    pub opening: Option<[f64; 3]>,
    /// Normal of the corner's plane; the path starts on the side of `-(normal x opening)`.
    /// Default `[0, 0, -1]` (with the default opening: from -y to +y).
    pub normal: Option<[f64; 3]>,
}

/// The kind of a corner blend.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum BlendKind {
    /// No blend: the path stops at the corner.
    Sharp,
    /// A circular arc of `radius` (m).
    Circular,
    /// A clothoid pair of `sharpness` (1/m^2).
    Clothoid,
}

/// Corner blends of a polyline: `{ kind = "circular", radius = r }` (m), `{ kind = "clothoid",
/// sharpness = k }` (1/m^2), `{ kind = "sharp" }`, or the kind alone (`"sharp"`; cooperating
/// arms' object path may give `radius` and `sharpness` next to it, the older flat form).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlendSpec {
    /// The kind.
    pub kind: BlendKind,
    /// Blend radius of circular blends (m).
    pub radius: Option<f64>,
    /// Sharpness of clothoid blends (1/m^2).
    pub sharpness: Option<f64>,
}

/// The table form, deserialized as derived; [`BlendSpec`]'s own `Deserialize` also takes the
/// kind alone.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, remote = "BlendSpec")]
struct BlendTable {
    kind: BlendKind,
    radius: Option<f64>,
    sharpness: Option<f64>,
}

impl BlendSpec {
    /// The blend as tandem-path builds it; `field` names it in the error (`path.blend`).
    pub fn corner_blend(&self, field: &str) -> std::result::Result<CornerBlend, String> {
        match (self.kind, self.radius, self.sharpness) {
            (BlendKind::Sharp, None, None) => Ok(CornerBlend::Sharp),
            (BlendKind::Circular, Some(r), None) if r.is_finite() && r > 0.0 => {
                Ok(CornerBlend::Circular { radius: r })
            }
            (BlendKind::Clothoid, None, Some(k)) if k.is_finite() && k > 0.0 => {
                Ok(CornerBlend::Clothoid { sharpness: k })
            }
            _ => Err(format!(
                "{field}: write {{ kind = \"sharp\" }}, {{ kind = \"circular\", radius = r }} (m, > 0) or {{ kind = \"clothoid\", sharpness = k }} (1/m^2, > 0)"
            )),
        }
    }
}

impl<'de> Deserialize<'de> for BlendSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = BlendSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("{ kind = \"sharp\" | \"circular\" | \"clothoid\", ... } or the kind")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<BlendSpec, E> {
                let kind = BlendKind::deserialize(de::value::StrDeserializer::<E>::new(v))?;
                Ok(BlendSpec {
                    kind,
                    radius: None,
                    sharpness: None,
                })
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                map: A,
            ) -> std::result::Result<BlendSpec, A::Error> {
                BlendTable::deserialize(MapAccessDeserializer::new(map))
            }
        }
        d.deserialize_any(V)
    }
}

/// Inverse-kinematics settings (defaults: docs/paths.md).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IkSpec {
    /// Uniform samples the lifting visits (>= 2). Default 201.
    pub samples: Option<usize>,
    /// Largest task-space error between knots (m or rad). Default 1e-10.
    pub interpolation_tolerance: Option<f64>,
    /// Largest joint change between knots (rad or m). Default 0.05.
    pub max_joint_step: Option<f64>,
    /// Smallest singular value of the task Jacobian accepted. Default 1e-6.
    pub singular_tolerance: Option<f64>,
    /// Whether the joint position limits must hold. Default true.
    pub check_joint_limits: Option<bool>,
}

/// `[limits]`: the limits of the robot (of both devices for a robot and a table).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Joint velocity limits (rad/s or m/s).
    pub velocity: Option<Spanned<LimitSpec>>,
    /// Joint acceleration limits (rad/s^2 or m/s^2).
    pub acceleration: Option<Spanned<LimitSpec>>,
    /// Joint torque limits (N m or N); the stall torque of a torque-speed law.
    pub torque: Option<Spanned<LimitSpec>>,
    /// How the torque limit depends on joint speed.
    pub torque_speed: Option<Spanned<TorqueSpeedChoice>>,
    /// Whether the drive must also overcome the model's friction. Default false.
    #[serde(default)]
    pub friction: bool,
    /// `"interpolation"` (default) or `"collocation"` for acceleration limits.
    pub acceleration_discretization: Option<Discretization>,
    /// `"interpolation"` (default; `"collocation"` for a robot and a table) or `"collocation"`
    /// for torque limits.
    pub torque_discretization: Option<Discretization>,
    /// Limits on the linear speed of frames (m/s).
    #[serde(default)]
    pub cartesian_speed: OneOrMany<CartesianSpeedSpec>,
}

/// `|v| <= max` for the origin of a frame.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CartesianSpeedSpec {
    /// Frame name (default: the path's tool frame, or the last link).
    pub frame: Option<String>,
    /// Largest linear speed (m/s, > 0).
    pub max: f64,
}

/// `[boundary]`: path speeds at the ends (1/s; `sdot` with `s` in [0, 1]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundarySpec {
    /// `sdot` at s = 0 (>= 0). Default 0 (start at rest).
    #[serde(default)]
    pub sd_start: f64,
    /// `sdot` at s = 1 (>= 0). Default 0 (stop at the end).
    #[serde(default)]
    pub sd_end: f64,
}

/// `[planner]`: the planner and its settings; `M` is the kind's planner name
/// ([`ArmMethod`], [`crate::methods::CoopPlanner`], [`crate::methods::TablePlanner`]).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSpec<M> {
    /// The planner (single arm: `"ra"`, `"ni"` or `"dp"`, default `"ra"`, or `"dp"` when a
    /// limit depends on speed; cooperating arms: `"lpp-ni"` (default), `"lpp-ra"`, `"old"`,
    /// `"old-ni"`; a robot and a table: `"dp"`).
    pub method: Option<Spanned<M>>,
    /// Further planners on the same problem, compared in the summary and overlaid in the
    /// phase-plane plot (single arm); the exact optimum the DP is compared with at the best
    /// split, `"ra"` or `"ni"` (a robot and a table).
    #[serde(default)]
    pub compare: Vec<Spanned<ArmMethod>>,
    /// Number of stages N of a uniform grid, or `"auto"` (single arm). Default 1000 (single
    /// arm), 30 (a robot and a table).
    pub gridpoints: Option<Spanned<GridpointsSpec>>,
    /// Settings of the automatic grid (single arm).
    pub auto_grid: Option<AutoGridSpec>,
    /// Settings of the DP planner (single arm, a robot and a table).
    pub dp: Option<DpSpec>,
    /// Uniform stages of the output grid (cooperating arms). Default 100.
    pub stages: Option<usize>,
    /// NI integration steps per output stage (cooperating arms). Default 10.
    pub ni_refinement: Option<usize>,
    /// OLD's two-arm line search (cooperating arms): `"candidate_points"` (Algorithm 4.3/4.4,
    /// default) or `"minimum_curve"` (Algorithm 4.2).
    pub old_algorithm: Option<tandem_coop::OldAlgorithm>,
    /// Certified planning (a single arm, cooperating arms, a robot with a table): repair and
    /// replan until the trajectory holds every limit between the gridpoints too. Default true.
    pub certify: Option<bool>,
}

impl<M> Default for PlannerSpec<M> {
    fn default() -> Self {
        Self {
            method: None,
            compare: Vec::new(),
            gridpoints: None,
            auto_grid: None,
            dp: None,
            stages: None,
            ni_refinement: None,
            old_algorithm: None,
            certify: None,
        }
    }
}

/// Settings of `gridpoints = "auto"` (toppra-style refinement; defaults in tandem-topp).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutoGridSpec {
    /// Largest chord error of a grid interval (rad or m). Default 1e-4.
    pub max_chord_error: Option<f64>,
    /// Largest interval as a fraction of the path. Default 0.05.
    pub max_interval: Option<f64>,
    /// Fewest stages. Default 100.
    pub min_stages: Option<usize>,
    /// Most stages. Default 100000.
    pub max_stages: Option<usize>,
}

/// `[planner.dp]`: each field replaces the [`DpSettings`] field it names.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DpSpec {
    /// [`DpSettings::time_weight`] (a1, 1/s).
    pub time_weight: Option<f64>,
    /// [`DpSettings::energy_weight`] (a2, 1/J).
    pub energy_weight: Option<f64>,
    /// [`DpSettings::energy`].
    pub energy: Option<EnergyMeasure>,
    /// [`DpSettings::levels`].
    pub levels: Option<usize>,
    /// [`DpSettings::max_refinements`].
    pub refinements: Option<usize>,
    /// [`DpSettings::tolerance`] (fraction of the peak path speed).
    pub tolerance: Option<f64>,
}

impl DpSpec {
    /// The DP settings: the defaults with the fields this spec gives replaced, validated
    /// (the error names `[planner.dp]` and the field).
    pub fn settings(&self, source: &SourceFile) -> Result<DpSettings> {
        let base = DpSettings::default();
        let s = DpSettings {
            time_weight: self.time_weight.unwrap_or(base.time_weight),
            energy_weight: self.energy_weight.unwrap_or(base.energy_weight),
            energy: self.energy.unwrap_or(base.energy),
            levels: self.levels.unwrap_or(base.levels),
            max_refinements: self.refinements.unwrap_or(base.max_refinements),
            tolerance: self.tolerance.unwrap_or(base.tolerance),
            ..base
        };
        s.validate()
            .map_err(|e| source.error(format!("[planner.dp]: {e}")))?;
        Ok(s)
    }
}

/// A plot format of `output.plots`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum PlotFormat {
    /// PNG.
    Png,
    /// SVG.
    Svg,
}

impl PlotFormat {
    /// `"png"` or `"svg"` (the file extension).
    pub fn name(self) -> &'static str {
        match self {
            PlotFormat::Png => "png",
            PlotFormat::Svg => "svg",
        }
    }
}

/// `[output]`: what to write.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Output folder, relative to the scenario file (default `tandem-out/<name>` in the current
    /// directory).
    pub folder: Option<String>,
    /// Time step of `trajectory.csv` (s; single arm). Default 0.001, coarsened to at most
    /// 20 000 samples.
    pub dt: Option<f64>,
    /// Plot formats: any of `"png"`, `"svg"` (default both); `[]` for no plots.
    pub plots: Option<Vec<PlotFormat>>,
    /// `"constant_acceleration"` (default, exact for the planner's grid) or `"smooth"` (rounded
    /// phase-plane corners, continuous path acceleration; single arm).
    pub parameterization: Option<Parameterization>,
}

/// What to write, where.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputChoice {
    /// The output folder (None: write nothing).
    pub folder: Option<PathBuf>,
    /// Time step of `trajectory.csv` (s); None: the default, coarsened for long motions.
    pub dt: Option<f64>,
    /// Plot formats (`"png"`, `"svg"`); empty for none.
    pub plots: Vec<String>,
    /// How `s(t)` is interpolated between gridpoints.
    pub parameterization: Parameterization,
}

/// Settings from outside the file (the command line) that replace the file's.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Overrides {
    /// `--method`, as given (each kind of system parses its own planner names).
    pub method: Option<String>,
    /// `--gridpoints`: stages of the uniform grid.
    pub gridpoints: Option<usize>,
    /// `--out`: the output folder.
    pub out: Option<PathBuf>,
    /// `--no-plots`.
    pub no_plots: bool,
    /// `--certify on|off`: certified planning (a single arm, cooperating arms, a robot with a
    /// table).
    pub certify: Option<bool>,
}

impl Overrides {
    /// `Err` when `--certify` was given to a kind of system it does not cover.
    pub fn refuse_certify(&self, source: &SourceFile, kind: &str) -> Result<()> {
        match self.certify {
            Some(_) => Err(source.error(format!(
                "--certify does not apply to {kind}: certified planning covers the systems that follow a path (one arm, cooperating arms, a robot with a table)"
            ))),
            None => Ok(()),
        }
    }
}

impl OutputSpec {
    /// What to write, where: the folder is `--out`, else `folder` (relative to the scenario
    /// file), else `tandem-out/<name>` in the current directory.
    pub fn choice(
        &self,
        source: &SourceFile,
        name: &str,
        over: &Overrides,
    ) -> Result<OutputChoice> {
        let folder = Some(match (&over.out, &self.folder) {
            (Some(f), _) => f.clone(),
            (None, Some(f)) => source.resolve(f),
            (None, None) => PathBuf::from("tandem-out").join(name),
        });
        if let Some(dt) = self.dt
            && !(dt.is_finite() && dt > 0.0)
        {
            return Err(source.error_at_field(
                "output.dt",
                format!("output.dt = {dt}: the time step must be positive (s)"),
            ));
        }
        let plots = match (&self.plots, over.no_plots) {
            (_, true) => Vec::new(),
            (Some(p), false) => p.iter().map(|f| f.name().to_string()).collect(),
            (None, false) => vec!["png".into(), "svg".into()],
        };
        Ok(OutputChoice {
            folder,
            dt: self.dt,
            plots,
            parameterization: self.parameterization.unwrap_or_default(),
        })
    }
}

/// `Err` at the first of `fields` (names in `section`, with whether the file gives them) that
/// is given: it `why` (`"does not apply to cooperating arms"`), rather than being ignored.
pub fn not_here(
    source: &SourceFile,
    section: &str,
    fields: &[(&str, bool)],
    why: &str,
) -> Result<()> {
    match fields.iter().find(|(_, given)| *given) {
        Some((name, _)) => {
            let path = format!("{section}.{name}");
            Err(source.error_at_field(&path, format!("{path} {why}")))
        }
        None => Ok(()),
    }
}

/// `Err` at field `what` unless `stages` is a stage count a uniform grid can have
/// ([`tandem_topp::check_stage_count`]).
pub fn stage_count(source: &SourceFile, what: &str, stages: usize) -> Result<()> {
    tandem_topp::check_stage_count(stages).map_err(|reason| {
        let n = tandem_model::Number(stages as f64);
        source.error_at_field(what, format!("{what} = {n}: {reason}"))
    })
}

/// `Err` at the first entry of `values` (the list at field `what`) that is not finite.
pub fn finite(source: &SourceFile, what: &str, values: &[f64]) -> Result<()> {
    match values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((i, v)) => {
            let path = format!("{what}[{i}]");
            Err(source.error_at_field(&path, format!("{path} = {v}: must be a finite number")))
        }
        None => Ok(()),
    }
}

/// The keyword `value` of field `what` if it is one of `allowed`, else `Err` at its position
/// naming what is allowed and the nearest keyword.
pub fn keyword<'a>(
    source: &SourceFile,
    what: &str,
    value: &Spanned<String>,
    allowed: &[&'a str],
) -> Result<&'a str> {
    let v = value.get_ref().as_str();
    if let Some(k) = allowed.iter().find(|a| **a == v) {
        return Ok(k);
    }
    let quoted: Vec<String> = allowed.iter().map(|a| format!("\"{a}\"")).collect();
    let list = match quoted.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    };
    Err(source.error_at(
        value,
        format!(
            "{what} = '{v}': expected {list}{}",
            crate::suggest::did_you_mean(v, allowed)
        ),
    ))
}
