//! Robot-and-table scenario files (TOML), documented in `docs/scenarios.md (section "Scenario files: a robot with a positioning table")`.
//!
//! The sections `[table]` ([`TableSpec`]) and `[split]` ([`SplitSpec`]) are this crate's; the
//! CLI embeds them in its scenario format. The other sections ([`RobotSection`],
//! [`PathSection`], [`LimitsSection`], [`PlannerSection`], [`OutputSection`]) are the subset of
//! the CLI's sections a robot-and-table study reads, with the same field names and defaults, so
//! that one file serves both `tandem solve` and `examples/01_jouaneh.rs`. Every struct denies
//! unknown fields: a misspelled field is an error at its line and column.

use crate::Real;
use crate::error::{Result, TableError};
use crate::paths::paper_length;
use crate::plan::PlanSettings;
use crate::search::{RefineSettings, SplitGrid, Study, VaryingSettings};
use crate::system::{LimitSettings, RobotTable, TorqueLaw};
use nalgebra::Vector3;
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, de::value::MapAccessDeserializer};
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tandem_model::model_from_file;
use tandem_path::{CartesianPath, CornerBlend, Line, Polyline, symmetric_corner};
use tandem_topp::Discretization;
use tandem_topp::planners::dp::{DpSettings, DpSpec};

/// A whole robot-and-table scenario file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableScenarioSpec {
    /// Scenario name (default: the file name without extension).
    pub name: Option<String>,
    /// Free text.
    pub description: Option<String>,
    /// The robot.
    pub robot: RobotSection,
    /// The positioning table.
    pub table: TableSpec,
    /// The tool's path relative to the table.
    pub path: PathSection,
    /// The limits of both devices.
    #[serde(default)]
    pub limits: LimitsSection,
    /// The split and its search.
    #[serde(default)]
    pub split: SplitSpec,
    /// The planner.
    #[serde(default)]
    pub planner: PlannerSection,
    /// What to write.
    #[serde(default)]
    pub output: OutputSection,
}

/// `[robot]`: the robot's model file (the CLI's `[robot]`, fields `name`, `model`, `urdf`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// Name for messages.
    pub name: Option<String>,
    /// Tandem model file (`.toml`), relative to the scenario file.
    pub model: Option<String>,
    /// URDF file, relative to the scenario file.
    pub urdf: Option<String>,
}

/// `[table]`: the positioning table (this crate's section).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    /// Name for messages.
    pub name: Option<String>,
    /// Model file of the table (`.toml` or URDF), relative to the scenario file: exactly two
    /// prismatic joints, one moving the table along the robot base's +x, one along +y (usually
    /// the x axis carries the y axis). Joint values are displacements from the start (m).
    pub model: String,
}

/// `[path]`: the tool's path relative to the table, in the robot's base frame (m).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSection {
    /// `"line"` (2 points), `"polyline"` (>= 2 vertices) or `"corner"` (Jouaneh, Dornfeld & Tomizuka's symmetric
    /// corner: `corner`, `angle_deg`, `length`, `opening`, `normal`).
    pub shape: String,
    /// Points of a line or polyline (m).
    pub points: Option<Vec<[Real; 3]>>,
    /// Corner blends of a polyline or corner (default sharp).
    pub blend: Option<BlendSection>,
    /// Corner point of a `"corner"` (m).
    pub corner: Option<[Real; 3]>,
    /// Interior angle of a `"corner"` (degrees, in (0, 180)).
    pub angle_deg: Option<Real>,
    /// Total length of a `"corner"` (m; each leg is half). Default `0.3 sqrt(2)` (Jouaneh, Dornfeld & Tomizuka's).
    pub length: Option<Real>,
    /// Direction from the corner into the angle (along its bisector). Default `[-1, 0, 0]`.
    pub opening: Option<[Real; 3]>,
    /// Normal of the corner's plane; the path starts on the side of `-(normal x opening)`.
    /// Default `[0, 0, -1]` (with the default opening: from -y to +y).
    pub normal: Option<[Real; 3]>,
    /// The robot's tool frame (default `<last link>_tip`, else the last link).
    pub frame: Option<String>,
    /// Joint configuration the robot's inverse kinematics starts from (rad); for a
    /// yaw-pitch-pitch arm the sign of its joint 3 picks the elbow branch (default elbow up).
    pub start: Option<Vec<Real>>,
}

/// Corner blends (the CLI's `[path.blend]`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlendSection {
    /// `"sharp"`, `"circular"` or `"clothoid"`.
    pub kind: String,
    /// Radius of circular blends (m).
    pub radius: Option<Real>,
    /// Sharpness of clothoid blends (1/m^2).
    pub sharpness: Option<Real>,
}

/// `[limits]` (the CLI's names): which limits of the model files hold.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSection {
    /// `"model"` (default) or `"none"`: the models' joint speed limits.
    #[serde(default = "model_str")]
    pub velocity: String,
    /// `"model"` (default) or `"none"`: the models' torque (force) limits.
    #[serde(default = "model_str")]
    pub torque: String,
    /// `"model"` (default: the models' torque-speed laws) or `"constant"`.
    #[serde(default = "model_str")]
    pub torque_speed: String,
    /// Whether the drives must also overcome the models' friction (the table's damping).
    /// Default false (as in the CLI).
    #[serde(default)]
    pub friction: bool,
    /// `"collocation"` (default, as in the CLI) or `"interpolation"` for the torque limits.
    pub torque_discretization: Option<String>,
}

impl Default for LimitsSection {
    fn default() -> Self {
        Self {
            velocity: model_str(),
            torque: model_str(),
            torque_speed: model_str(),
            friction: false,
            torque_discretization: None,
        }
    }
}

fn model_str() -> String {
    "model".into()
}

/// Values of a split fraction: a list, or `{ from, to, step }`.
#[derive(Clone, Debug, PartialEq)]
pub struct Values(pub Vec<Real>);

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeSpec {
    from: Real,
    to: Real,
    step: Real,
}

struct ValuesVisitor;

impl<'de> Visitor<'de> for ValuesVisitor {
    type Value = Values;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a list of numbers or { from = ..., to = ..., step = ... }")
    }
    fn visit_f64<E: de::Error>(self, v: Real) -> std::result::Result<Values, E> {
        Ok(Values(vec![v]))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Values, E> {
        Ok(Values(vec![v as Real]))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Values, A::Error> {
        let mut out = Vec::new();
        while let Some(v) = seq.next_element::<Real>()? {
            out.push(v);
        }
        Ok(Values(out))
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> std::result::Result<Values, A::Error> {
        let r = RangeSpec::deserialize(MapAccessDeserializer::new(map))?;
        if !(r.from.is_finite() && r.to.is_finite() && r.step.is_finite() && r.step > 0.0) {
            return Err(de::Error::custom(format!(
                "{{ from = {}, to = {}, step = {} }}: needs finite ends and a positive step",
                r.from, r.to, r.step
            )));
        }
        let n = ((r.to - r.from) / r.step + 1e-9).floor();
        if !(0.0..=10_000.0).contains(&n) {
            return Err(de::Error::custom(format!(
                "{{ from = {}, to = {}, step = {} }}: gives {} values (at most 10001, to >= from)",
                r.from,
                r.to,
                r.step,
                n + 1.0
            )));
        }
        let n = n as usize;
        // Values on the lattice from + k step, rounded to 12 digits so that 0.1 steps give 0.3,
        // not 0.30000000000000004.
        Ok(Values(
            (0..=n)
                .map(|k| ((r.from + k as Real * r.step) * 1e12).round() / 1e12)
                .collect(),
        ))
    }
}

impl<'de> Deserialize<'de> for Values {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_any(ValuesVisitor)
    }
}

/// `[split]`: the split and its search (this crate's section).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SplitSpec {
    /// Values of `a` (the robot's share of the relative x motion) on the search grid. Default
    /// `{ from = 0, to = 1, step = 0.1 }` (the paper's 11 values).
    pub a: Option<Values>,
    /// Values of `b` (the robot's share of the y motion). Default as `a`.
    pub b: Option<Values>,
    /// Refine the best grid point by a local compass search. Default true.
    #[serde(default = "yes")]
    pub refine: bool,
    /// First step of the refinement. Default 0.05.
    pub refine_step: Option<Real>,
    /// Smallest step of the refinement. Default 0.005.
    pub refine_tolerance: Option<Real>,
    /// Optimize a split varying along the path, starting from the best constant split.
    pub varying: Option<VaryingSpec>,
    /// Splits `[a, b]` whose joint speed and torque histories are plotted (the best split is
    /// always added).
    #[serde(default)]
    pub profiles: Vec<[Real; 2]>,
    /// Energy weights `a2` (1/J, with `a1` of `[planner.dp]`) of a time-energy trade-off at the
    /// best split. Default none.
    #[serde(default)]
    pub pareto: Vec<Real>,
    /// Sharpness values (1/m^2) of the sharp-corner strategy (the path must be a sharp
    /// corner). Default none.
    #[serde(default)]
    pub sharpness: Vec<Real>,
    /// Stages of the sharp-corner strategy's plans (the clothoid pair is a few centimetres
    /// long, so it needs a finer grid than the split search). Default: `[planner] gridpoints`.
    pub corner_stages: Option<usize>,
}

impl Default for SplitSpec {
    fn default() -> Self {
        Self {
            a: None,
            b: None,
            refine: true,
            refine_step: None,
            refine_tolerance: None,
            varying: None,
            profiles: Vec::new(),
            pareto: Vec::new(),
            sharpness: Vec::new(),
            corner_stages: None,
        }
    }
}

fn yes() -> bool {
    true
}

/// `[split.varying]`: the split varying along the path.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VaryingSpec {
    /// Knots per fraction (>= 2). Default 4.
    pub knots: Option<usize>,
    /// First step of the knot values. Default 0.1.
    pub step: Option<Real>,
    /// Smallest step. Default 0.0125.
    pub tolerance: Option<Real>,
}

/// `[planner]` (the CLI's names): the DP and its grid.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSection {
    /// `"dp"` (default; the only planner of the split search).
    pub method: Option<String>,
    /// Exact time optima to compare the DP with at the best split: `"ra"` (constant limits
    /// without viscous friction) or `"ni"`.
    #[serde(default)]
    pub compare: Vec<String>,
    /// Stages of the uniform grid. Default 30.
    pub gridpoints: Option<usize>,
    /// DP settings.
    #[serde(default)]
    pub dp: DpSpec,
}

/// `[output]` (the CLI's names).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Output folder, relative to the scenario file (default `tandem-out/<name>` in the current
    /// directory).
    pub folder: Option<String>,
    /// Plot formats: any of `"png"`, `"svg"` (default both); `[]` for none.
    pub plots: Option<Vec<String>>,
}

/// A scenario as read: the spec, its file and text.
#[derive(Clone, Debug)]
pub struct TableScenario {
    /// The parsed file.
    pub spec: TableScenarioSpec,
    /// The file.
    pub file: PathBuf,
}

/// Parses a scenario from its text (`file` names it in errors and resolves relative paths).
pub fn parse_table_scenario(text: &str, file: &Path) -> Result<TableScenario> {
    let spec: TableScenarioSpec = tandem_model::chain::from_toml(text, &file.display().to_string())
        .map_err(|e| TableError::Scenario {
            location: e.location,
            message: e.message,
        })?;
    Ok(TableScenario {
        spec,
        file: file.to_path_buf(),
    })
}

/// Reads and parses a scenario file.
pub fn load_table_scenario(file: impl AsRef<Path>) -> Result<TableScenario> {
    let file = file.as_ref();
    let text = std::fs::read_to_string(file).map_err(|e| TableError::Io {
        path: file.display().to_string(),
        message: e.to_string(),
    })?;
    parse_table_scenario(&text, file)
}

fn bad(what: &str, value: Real, reason: impl Into<String>) -> TableError {
    TableError::BadValue {
        what: what.to_string(),
        value,
        reason: reason.into(),
    }
}

fn keyword<'a>(what: &str, v: &str, allowed: &[&'a str]) -> Result<&'a str> {
    allowed
        .iter()
        .find(|a| **a == v)
        .copied()
        .ok_or_else(|| TableError::Scenario {
            location: what.to_string(),
            message: format!("unknown value '{v}'; valid here: {}", allowed.join(", ")),
        })
}

/// What a scenario asks for, resolved: the study and the searches to run.
#[derive(Clone, Debug)]
pub struct ScenarioPlan {
    /// Scenario name.
    pub name: String,
    /// Description.
    pub description: Option<String>,
    /// The study (system, relative path, planner settings).
    pub study: Study,
    /// The split grid.
    pub grid: SplitGrid,
    /// The refinement, if any.
    pub refine: Option<RefineSettings>,
    /// The varying split, if any.
    pub varying: Option<VaryingSettings>,
    /// Splits whose histories are plotted.
    pub profiles: Vec<(Real, Real)>,
    /// Energy weights of the trade-off.
    pub pareto: Vec<Real>,
    /// The sharp corner `[S, V, E]` and the sharpness values of the strategy, if any.
    pub sharp_corner: Option<([Vector3<Real>; 3], Vec<Real>)>,
    /// Stages of the sharp-corner strategy's plans.
    pub corner_stages: usize,
    /// Exact optima to compare with: `"ra"` / `"ni"`.
    pub compare: Vec<String>,
    /// The output folder.
    pub folder: PathBuf,
    /// Plot formats.
    pub plots: Vec<String>,
}

impl TableScenario {
    /// The scenario's name.
    pub fn name(&self) -> String {
        self.spec.name.clone().unwrap_or_else(|| {
            self.file
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scenario".into())
        })
    }

    /// A file named in the scenario, relative to the scenario file.
    pub fn resolve(&self, p: &str) -> PathBuf {
        let p = Path::new(p);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.file.parent().unwrap_or(Path::new(".")).join(p)
        }
    }

    /// Loads the models and builds everything the scenario asks for. Errors name the field.
    pub fn build(&self) -> Result<ScenarioPlan> {
        let s = &self.spec;
        let robot_file = match (&s.robot.model, &s.robot.urdf) {
            (Some(m), None) | (None, Some(m)) => self.resolve(m),
            _ => {
                return Err(TableError::Scenario {
                    location: format!("{}: [robot]", self.file.display()),
                    message: "give exactly one of model and urdf".into(),
                });
            }
        };
        let robot = Arc::new(model_from_file(&robot_file)?);
        let table = Arc::new(model_from_file(self.resolve(&s.table.model))?);
        let limits = self.limits()?;
        let system = RobotTable::from_models(
            robot,
            s.path.frame.as_deref(),
            s.path.start.as_deref(),
            table,
            limits,
        )?;
        let (relative, corner) = self.path()?;
        let settings = self.plan_settings()?;
        let study = Study::new(system, relative, settings)?;
        let sp = &s.split;
        let corner_stages = sp.corner_stages.unwrap_or(study.settings.stages);
        tandem_topp::check_stage_count(corner_stages)
            .map_err(|reason| bad("split.corner_stages", corner_stages as Real, reason))?;
        let default_values = || Values((0..=10).map(|k| k as Real / 10.0).collect());
        let grid = SplitGrid {
            a: sp.a.clone().unwrap_or_else(default_values).0,
            b: sp.b.clone().unwrap_or_else(default_values).0,
        };
        grid.validate()?;
        let refine = sp.refine.then(|| RefineSettings {
            step: sp.refine_step.unwrap_or(RefineSettings::default().step),
            min_step: sp
                .refine_tolerance
                .unwrap_or(RefineSettings::default().min_step),
            ..RefineSettings::default()
        });
        let varying = sp.varying.as_ref().map(|v| {
            let d = VaryingSettings::default();
            VaryingSettings {
                knots: v.knots.unwrap_or(d.knots),
                step: v.step.unwrap_or(d.step),
                min_step: v.tolerance.unwrap_or(d.min_step),
                ..d
            }
        });
        if let Some(v) = &varying {
            v.validate()?;
        }
        let sharp_corner = if sp.sharpness.is_empty() {
            None
        } else {
            let Some(v) = corner else {
                return Err(TableError::Scenario {
                    location: format!("{}: [split] sharpness", self.file.display()),
                    message: "the sharp-corner strategy needs a path with one sharp corner (shape = \"corner\", or a polyline of 3 points without blend)".into(),
                });
            };
            for (i, k) in sp.sharpness.iter().enumerate() {
                if !(k.is_finite() && *k > 0.0) {
                    return Err(bad(
                        &format!("split.sharpness[{i}]"),
                        *k,
                        "must be finite and positive (1/m^2)",
                    ));
                }
            }
            Some((v, sp.sharpness.clone()))
        };
        for c in &s.planner.compare {
            keyword("planner.compare", c, &["ra", "ni"])?;
        }
        if let Some(m) = &s.planner.method {
            keyword("planner.method", m, &["dp"])?;
        }
        let plots = s
            .output
            .plots
            .clone()
            .unwrap_or_else(|| vec!["png".into(), "svg".into()]);
        for p in &plots {
            keyword("output.plots", p, &["png", "svg"])?;
        }
        let name = self.name();
        let folder = match &s.output.folder {
            Some(f) => self.resolve(f),
            None => PathBuf::from("tandem-out").join(&name),
        };
        Ok(ScenarioPlan {
            name,
            description: s.description.clone(),
            study,
            grid,
            refine,
            varying,
            profiles: sp.profiles.iter().map(|p| (p[0], p[1])).collect(),
            pareto: sp.pareto.clone(),
            sharp_corner,
            corner_stages,
            compare: s.planner.compare.clone(),
            folder,
            plots,
        })
    }

    fn limits(&self) -> Result<LimitSettings> {
        let l = &self.spec.limits;
        let velocity = keyword("limits.velocity", &l.velocity, &["model", "none"])? == "model";
        let torque = keyword("limits.torque", &l.torque, &["model", "none"])? == "model";
        let torque_law = match keyword(
            "limits.torque_speed",
            &l.torque_speed,
            &["model", "constant"],
        )? {
            "model" => TorqueLaw::Model,
            _ => TorqueLaw::Constant,
        };
        let discretization = match l.torque_discretization.as_deref() {
            None => Discretization::Collocation,
            Some(d) => {
                match keyword(
                    "limits.torque_discretization",
                    d,
                    &["collocation", "interpolation"],
                )? {
                    "collocation" => Discretization::Collocation,
                    _ => Discretization::Interpolation,
                }
            }
        };
        Ok(LimitSettings {
            velocity,
            torque,
            torque_law,
            friction: l.friction,
            discretization,
        })
    }

    fn plan_settings(&self) -> Result<PlanSettings> {
        let p = &self.spec.planner;
        let dp = p.dp.apply(DpSettings::default());
        let settings = PlanSettings {
            stages: p.gridpoints.unwrap_or(PlanSettings::default().stages),
            dp,
        };
        settings.validate()?;
        Ok(settings)
    }

    /// The relative path and, if it is one sharp corner, its vertices.
    #[allow(clippy::type_complexity)]
    fn path(&self) -> Result<(Arc<dyn CartesianPath>, Option<[Vector3<Real>; 3]>)> {
        let p = &self.spec.path;
        let blend = match &p.blend {
            None => CornerBlend::Sharp,
            Some(b) => match keyword(
                "path.blend.kind",
                &b.kind,
                &["sharp", "circular", "clothoid"],
            )? {
                "sharp" => CornerBlend::Sharp,
                "circular" => CornerBlend::Circular {
                    radius: b.radius.ok_or_else(|| {
                        bad(
                            "path.blend.radius",
                            Real::NAN,
                            "a circular blend needs radius (m)",
                        )
                    })?,
                },
                _ => CornerBlend::Clothoid {
                    sharpness: b.sharpness.ok_or_else(|| {
                        bad(
                            "path.blend.sharpness",
                            Real::NAN,
                            "a clothoid blend needs sharpness (1/m^2)",
                        )
                    })?,
                },
            },
        };
        let points = |min: usize| -> Result<Vec<Vector3<Real>>> {
            let pts = p.points.as_ref().ok_or_else(|| {
                bad(
                    "path.points",
                    Real::NAN,
                    format!("shape '{}' needs points", p.shape),
                )
            })?;
            if pts.len() < min {
                return Err(bad(
                    "path.points",
                    pts.len() as Real,
                    format!("shape '{}' needs at least {min} points", p.shape),
                ));
            }
            Ok(pts.iter().map(|q| Vector3::from(*q)).collect())
        };
        let sharp3 = |v: &[Vector3<Real>]| -> Option<[Vector3<Real>; 3]> {
            (v.len() == 3 && blend == CornerBlend::Sharp).then(|| [v[0], v[1], v[2]])
        };
        match keyword("path.shape", &p.shape, &["line", "polyline", "corner"])? {
            "line" => {
                let v = points(2)?;
                if v.len() != 2 {
                    return Err(bad("path.points", v.len() as Real, "a line has 2 points"));
                }
                Ok((Arc::new(Line::new(v[0], v[1])?), None))
            }
            "polyline" => {
                let v = points(2)?;
                let corner = sharp3(&v);
                Ok((Arc::new(Polyline::new(&v, blend)?), corner))
            }
            _ => {
                let corner = p.corner.ok_or_else(|| {
                    bad(
                        "path.corner",
                        Real::NAN,
                        "a corner needs its corner point (m)",
                    )
                })?;
                let angle = p.angle_deg.ok_or_else(|| {
                    bad(
                        "path.angle_deg",
                        Real::NAN,
                        "a corner needs its interior angle (degrees)",
                    )
                })?;
                if !(angle > 0.0 && angle < 180.0) {
                    return Err(bad("path.angle_deg", angle, "must be in (0, 180) degrees"));
                }
                let v = symmetric_corner(
                    corner.into(),
                    angle.to_radians(),
                    p.length.unwrap_or_else(paper_length),
                    p.opening.unwrap_or([-1.0, 0.0, 0.0]).into(),
                    p.normal.unwrap_or([0.0, 0.0, -1.0]).into(),
                )?;
                let corner = sharp3(&v);
                Ok((Arc::new(Polyline::new(&v, blend)?), corner))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    struct V {
        v: Values,
    }

    fn values(text: &str) -> std::result::Result<Vec<Real>, String> {
        toml::from_str::<V>(text)
            .map(|v| v.v.0)
            .map_err(|e| e.message().to_string())
    }

    #[test]
    fn split_values_from_lists_and_ranges() {
        let v = values("v = { from = 0.0, to = 1.0, step = 0.1 }").unwrap();
        assert_eq!(v.len(), 11);
        assert_eq!(v[3], 0.3);
        assert_eq!(v[10], 1.0);
        assert_eq!(values("v = [0.2, 0.5]").unwrap(), vec![0.2, 0.5]);
        assert_eq!(values("v = 0.5").unwrap(), vec![0.5]);
        assert!(values("v = { from = 0.0, to = 1.0, step = 0.0 }").is_err());
        assert!(values("v = { from = 1.0, to = 0.0, step = 0.1 }").is_err());
        let e = values("v = { from = 0.0, to = 1.0, stpe = 0.1 }").unwrap_err();
        assert!(e.contains("stpe"), "{e}");
    }
}
