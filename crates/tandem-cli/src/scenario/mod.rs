//! Scenario files (TOML): what the user wrote, section by section, and how it is read.
//!
//! Every section is a plain struct with `deny_unknown_fields`, so that a misspelled field is an
//! error at its line and column with the nearest valid name ([`load_scenario`]). Values are
//! checked where they are read (NaN, negative limits, unknown keywords), lengths once the robot
//! is known ([`crate::study`]). The format is documented field by field in `docs/scenarios.md`.
//!
//! Sections: `[robot]` ([`DeviceSpec`]), `[path]` ([`PathSpec`]), `[limits]` ([`LimitsSpec`]),
//! `[boundary]`, `[planner]`, `[output]`. Later kinds of system add their own sections here
//! (cooperating arms: `[[arm]]`, `[object]`, `[[grasp]]`; robot and table: `[table]`, `[split]`)
//! and their own study in [`crate::study`]; nothing else changes.

mod values;

pub use values::{
    GridpointsSpec, JointValues, LimitSpec, MIN_STAGES, OneOrMany, TorqueSpeedChoice,
    min_stages_reason,
};

use crate::exit::CliError;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// A whole scenario file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Scenario name (default: the file name without extension); names the output folder.
    pub name: Option<String>,
    /// Free text, shown in the summary.
    pub description: Option<String>,
    /// The robot.
    pub robot: Option<Spanned<DeviceSpec>>,
    /// The geometric path.
    pub path: Option<Spanned<PathSpec>>,
    /// The limits.
    #[serde(default)]
    pub limits: LimitsSpec,
    /// Path speeds at the ends.
    #[serde(default)]
    pub boundary: BoundarySpec,
    /// The planner(s).
    #[serde(default)]
    pub planner: PlannerSpec,
    /// What to write.
    #[serde(default)]
    pub output: OutputSpec,
}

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

/// A device: a robot from a URDF or a Tandem model file, placed in the world.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeviceSpec {
    /// Name for messages (default: the model's).
    pub name: Option<String>,
    /// URDF file, relative to the scenario file.
    pub urdf: Option<Spanned<String>>,
    /// Tandem model file (`.toml`, docs/models.md), relative to the scenario file.
    pub model: Option<Spanned<String>>,
    /// Placement of the robot's base (root link) in the world.
    pub base: Option<PoseSpec>,
    /// Gravity (m/s^2, world frame); default the model's ((0, 0, -9.81) for URDF).
    pub gravity: Option<[f64; 3]>,
    /// Drive-train overrides.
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

/// The path: joint waypoints through a spline, or a Cartesian path of the tool lifted by IK.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// `"joint"` or `"cartesian"` (default: `"joint"` when `waypoints` is given, else
    /// `"cartesian"`).
    pub kind: Option<String>,
    // --- joint paths
    /// Joint waypoints (rad or m), one list of dof numbers per waypoint.
    pub waypoints: Option<Spanned<Vec<Vec<f64>>>>,
    /// Path parameter of each waypoint (strictly increasing; default uniform on [0, 1]).
    pub knots: Option<Spanned<Vec<f64>>>,
    /// `"not_a_knot"` (default, scipy's and toppra's), `"natural"`, `"clamped"` (zero `q'` at
    /// both ends) or `"linear"` (straight segments, sharp corners at the waypoints).
    pub spline: Option<Spanned<String>>,
    // --- Cartesian paths
    /// `"line"`, `"polyline"` or `"arc"`.
    pub shape: Option<Spanned<String>>,
    /// Points of the shape (m): line 2, polyline >= 2 vertices, arc 3 (start, via, end).
    pub points: Option<Spanned<Vec<[f64; 3]>>>,
    /// Whether `points` are offsets from the tool's position at `start` (world axes). Default
    /// false (world coordinates).
    #[serde(default)]
    pub relative: bool,
    /// Corner blends of a polyline.
    pub blend: Option<Spanned<BlendSpec>>,
    /// The tool frame (default: the child link of the last joint).
    pub frame: Option<Spanned<String>>,
    /// Tool offset in that frame.
    pub tool: Option<PoseSpec>,
    /// Joint configuration the IK starts from (rad or m, dof numbers).
    pub start: Option<Spanned<Vec<f64>>>,
    /// `"fixed"` (the tool keeps its orientation at `start`) or `"free"` (position only).
    /// Default fixed for arms with 6 joints or more, free otherwise.
    pub orientation: Option<Spanned<String>>,
    /// Inverse-kinematics settings.
    #[serde(default)]
    pub ik: IkSpec,
}

/// Corner blends of a Cartesian polyline.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlendSpec {
    /// `"sharp"` (stop at corners), `"circular"` or `"clothoid"`.
    pub kind: String,
    /// Blend radius of circular blends (m).
    pub radius: Option<f64>,
    /// Sharpness of clothoid blends (1/m^2).
    pub sharpness: Option<f64>,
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

/// The limits of the robot.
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
    pub acceleration_discretization: Option<String>,
    /// `"interpolation"` (default) or `"collocation"` for torque limits.
    pub torque_discretization: Option<String>,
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

/// Path speeds at the ends (1/s; `sdot` with `s` in [0, 1]).
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundarySpec {
    /// `sdot` at s = 0 (>= 0). Default 0 (start at rest).
    #[serde(default)]
    pub sd_start: f64,
    /// `sdot` at s = 1 (>= 0). Default 0 (stop at the end).
    #[serde(default)]
    pub sd_end: f64,
}

/// The planner and its settings.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSpec {
    /// `"ra"`, `"ni"` or `"dp"` (default `"ra"`, or `"dp"` when a limit depends on speed).
    pub method: Option<Spanned<String>>,
    /// Further planners to run on the same problem, compared in the summary and overlaid in
    /// the phase-plane plot.
    #[serde(default)]
    pub compare: Vec<Spanned<String>>,
    /// Number of stages N of a uniform grid, or `"auto"`. Default 1000.
    pub gridpoints: Option<GridpointsSpec>,
    /// Settings of the automatic grid.
    #[serde(default)]
    pub auto_grid: AutoGridSpec,
    /// Settings of the DP planner.
    #[serde(default)]
    pub dp: tandem_topp::planners::dp::DpSpec,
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

/// What to write.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Output folder, relative to the scenario file (default `tandem-out/<name>` in the current
    /// directory).
    pub folder: Option<String>,
    /// Time step of `trajectory.csv` (s). Default 0.001, coarsened to at most 20 000 samples.
    pub dt: Option<f64>,
    /// Plot formats: any of `"png"`, `"svg"` (default both); `[]` for no plots.
    pub plots: Option<Vec<String>>,
    /// `"constant_acceleration"` (default, exact for the planner's grid) or `"smooth"` (rounded
    /// phase-plane corners, continuous path acceleration).
    pub parameterization: Option<String>,
}

/// The kinds of system a scenario file describes, told apart by their sections.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScenarioKind {
    /// `[robot]` + `[path]`: one arm (this module).
    SingleArm,
    /// `[object]` / `[[arm]]` / `[[grasp]]`: several arms carrying an object (tandem-coop's
    /// scenario format).
    Cooperative,
    /// `[table]` / `[split]`: a robot and a positioning table (tandem-table's format).
    RobotAndTable,
}

/// The kind of a scenario from its top-level sections (single arm when the text does not
/// parse: the single-arm reader then reports the error with its position).
pub fn kind_of(text: &str) -> ScenarioKind {
    match toml::from_str::<toml::Table>(text) {
        Ok(t)
            if ["object", "arm", "grasp"]
                .iter()
                .any(|k| t.contains_key(*k)) =>
        {
            ScenarioKind::Cooperative
        }
        Ok(t) if ["table", "split"].iter().any(|k| t.contains_key(*k)) => {
            ScenarioKind::RobotAndTable
        }
        _ => ScenarioKind::SingleArm,
    }
}

/// Whether a TOML text is a Tandem model file (`[[joint]]` at the top level, docs/models.md)
/// rather than a scenario: folders of scenarios often hold the model files they use.
pub fn is_model_file(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("joint"))
}

/// A scenario as read: the spec, its file and text (for line numbers in later errors).
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The parsed file.
    pub spec: ScenarioSpec,
    /// The file.
    pub file: PathBuf,
    /// Its text.
    pub text: String,
}

impl Scenario {
    /// The scenario's name.
    pub fn name(&self) -> String {
        self.spec.name.clone().unwrap_or_else(|| {
            self.file
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scenario".into())
        })
    }

    /// A path written in the scenario, resolved relative to the scenario file.
    pub fn resolve(&self, p: &str) -> PathBuf {
        let p = Path::new(p);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.file.parent().unwrap_or(Path::new(".")).join(p)
        }
    }

    /// `file:line:column` of a byte offset.
    pub fn location(&self, at: usize) -> String {
        let (line, col) = line_col(&self.text, at);
        format!("{}:{line}:{col}", self.file.display())
    }

    /// An input error at the value `span` of the file.
    pub fn error_at<T>(&self, value: &Spanned<T>, message: impl std::fmt::Display) -> CliError {
        CliError::input(format!("{}: {message}", self.location(value.span().start)))
    }

    /// An input error about the file as a whole (or a field without a position).
    pub fn error(&self, message: impl std::fmt::Display) -> CliError {
        CliError::input(format!("{}: {message}", self.file.display()))
    }
}

/// 1-based line and column (in characters) of a byte offset.
pub fn line_col(text: &str, at: usize) -> (usize, usize) {
    tandem_model::chain::line_col(text, at)
}

/// Reads and parses a scenario file. Errors: the file cannot be read, or a parse error at
/// `file:line:column` naming the field path and value (unknown fields with the nearest valid
/// name, see [`CliError::input`]).
pub fn load_scenario(file: &Path) -> Result<Scenario, CliError> {
    let text = std::fs::read_to_string(file).map_err(|e| {
        CliError::input(format!("{}: cannot read the scenario: {e}", file.display()))
    })?;
    let spec: ScenarioSpec = tandem_model::chain::from_toml(&text, &file.display().to_string())
        .map_err(|e| CliError::input(e.to_string()))?;
    Ok(Scenario {
        spec,
        file: file.to_path_buf(),
        text,
    })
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
}
