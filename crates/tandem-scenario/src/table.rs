//! A robot with a positioning table: the file's sections ([`TableFile`]: `[table]` and
//! `[split]`, and the shared `[robot]`, `[path]`, `[limits]`, `[planner]`, `[output]`), and the
//! scenario they build ([`TableScenario`]: tandem-table's [`SearchPlan`], the study and the
//! searches to run). Documented in `docs/scenarios.md` (section "Scenario files: a robot with
//! a positioning table").

use crate::error::Result;
use crate::methods::TablePlanner;
use crate::sections::{
    DeviceSpec, LimitsSpec, OutputChoice, OutputSpec, Overrides, PathSpec, PlannerSpec, keyword,
    not_here, stage_count,
};
use crate::source::SourceFile;
use crate::values::{GridpointsSpec, LimitSpec, TorqueSpeedChoice, Values};
use nalgebra::Vector3;
use serde::Deserialize;
use std::path::PathBuf;
use std::sync::Arc;
use tandem_model::Model;
use tandem_path::{CartesianPath, CornerBlend, Line, Polyline, symmetric_corner};
use tandem_table::{
    LimitSettings, PlanSettings, RefineSettings, RobotTable, SearchPlan, SplitGrid, Study,
    TableError, TorqueLaw, VaryingSettings,
};
use tandem_topp::{Discretization, Method};
use toml::Spanned;

/// A robot-and-table scenario file, section by section.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableFile {
    /// Scenario name (default: the file name without extension).
    pub name: Option<String>,
    /// Free text.
    pub description: Option<String>,
    /// The robot (`model` or `urdf`, `name`; its base frame is the world frame).
    pub robot: Spanned<DeviceSpec>,
    /// The positioning table.
    pub table: TableSpec,
    /// The tool's path relative to the table, in the robot's base frame (m).
    pub path: Spanned<PathSpec>,
    /// The limits of both devices.
    #[serde(default)]
    pub limits: LimitsSpec,
    /// The split and its search.
    #[serde(default)]
    pub split: SplitSpec,
    /// The planner.
    #[serde(default)]
    pub planner: PlannerSpec<TablePlanner>,
    /// What to write (`folder`, `plots`).
    #[serde(default)]
    pub output: OutputSpec,
}

/// `[table]`: the positioning table.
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

/// `[split]`: the split and its search.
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
    pub refine_step: Option<f64>,
    /// Smallest step of the refinement. Default 0.005.
    pub refine_tolerance: Option<f64>,
    /// Optimize a split varying along the path, starting from the best constant split.
    pub varying: Option<VaryingSpec>,
    /// Splits `[a, b]` whose joint speed and torque histories are plotted (the best split is
    /// always added).
    #[serde(default)]
    pub profiles: Vec<[f64; 2]>,
    /// Energy weights `a2` (1/J, with `a1` of `[planner.dp]`) of a time-energy trade-off at the
    /// best split. Default none.
    #[serde(default)]
    pub pareto: Vec<f64>,
    /// Sharpness values (1/m^2) of the sharp-corner strategy (the path must be a sharp
    /// corner). Default none.
    #[serde(default)]
    pub sharpness: Vec<f64>,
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
    pub step: Option<f64>,
    /// Smallest step. Default 0.0125.
    pub tolerance: Option<f64>,
}

/// A robot-and-table scenario, built: the study, the searches and what to write.
#[derive(Clone, Debug)]
pub struct TableScenario {
    /// The scenario's name.
    pub name: String,
    /// Its description.
    pub description: Option<String>,
    /// The scenario file.
    pub file: PathBuf,
    /// The study and the searches (tandem-table's [`tandem_table::run_searches`] runs them).
    pub plan: SearchPlan,
    /// Output settings (`folder`, `plots`).
    pub output: OutputChoice,
}

impl TableScenario {
    /// Runs every search of the plan ([`tandem_table::run_searches`]), reporting progress:
    /// [`TableScenario::solve`] at the default options.
    pub fn run(&self, progress: tandem_table::ProgressFn) -> Result<tandem_table::Report> {
        self.solve(&crate::solve::PlanOptions::default(), progress)
    }
}

/// The sharp corner `[S, V, E]` of a path, when it is one.
type SharpVertices = Option<[Vector3<f64>; 3]>;

impl TableFile {
    /// Loads the models and builds everything the scenario asks for. Errors name the field.
    /// A robot and a table take no `--method` or `--gridpoints` (`over`): their planner is set
    /// in the file.
    pub fn build(&self, source: &SourceFile, over: &Overrides) -> Result<TableScenario> {
        if over.method.is_some() || over.gridpoints.is_some() {
            return Err(source.error(
                "--method and --gridpoints do not apply to robot-and-table scenarios: set [planner] in the file",
            ));
        }
        let why = "does not apply to a robot with a positioning table";
        let r = self.robot.get_ref();
        not_here(
            source,
            "robot",
            &[
                ("base", r.base.is_some()),
                ("gravity", r.gravity.is_some()),
                ("actuators", r.actuators.is_some()),
            ],
            &format!(
                "{why} (the robot's base frame is the world frame; drives are set in its model file)"
            ),
        )?;
        let p = &self.planner;
        not_here(
            source,
            "planner",
            &[
                ("auto_grid", p.auto_grid.is_some()),
                ("stages", p.stages.is_some()),
                ("ni_refinement", p.ni_refinement.is_some()),
                ("old_algorithm", p.old_algorithm.is_some()),
            ],
            &format!("{why} (its planner settings: method, compare, gridpoints, dp, certify)"),
        )?;
        let o = &self.output;
        not_here(
            source,
            "output",
            &[("parameterization", o.parameterization.is_some())],
            &format!("{why} (its output settings: folder, dt, plots)"),
        )?;
        let robot_file = match (&r.model, &r.urdf) {
            (Some(m), None) | (None, Some(m)) => source.resolve(m.get_ref()),
            _ => {
                return Err(
                    source.error_at(&self.robot, "[robot]: give exactly one of model and urdf")
                );
            }
        };
        let model = |field: &str, file: PathBuf| -> Result<Arc<Model>> {
            tandem_model::model_from_file(file)
                .map(Arc::new)
                .map_err(|e| source.table_error_at(field, TableError::Model(e)))
        };
        let field = if r.model.is_some() {
            "robot.model"
        } else {
            "robot.urdf"
        };
        let robot = model(field, robot_file)?;
        let table = model("table.model", source.resolve(&self.table.model))?;
        let limits = self.limits(source)?;
        let path = self.path.get_ref();
        let system = RobotTable::from_models(
            robot,
            path.frame.as_ref().map(|f| f.get_ref().as_str()),
            path.start.as_ref().map(|s| s.get_ref().as_slice()),
            table,
            limits,
        )
        .map_err(|e| source.table_error(e))?;
        let (relative, corner) = self.path(source)?;
        let settings = self.plan_settings(source)?;
        let study = Study::new(system, relative, settings).map_err(|e| source.table_error(e))?;
        let sp = &self.split;
        let corner_stages = sp.corner_stages.unwrap_or(study.settings.stages);
        stage_count(source, "split.corner_stages", corner_stages)?;
        let default_values = || Values((0..=10).map(|k| k as f64 / 10.0).collect());
        let grid = SplitGrid {
            a: sp.a.clone().unwrap_or_else(default_values).0,
            b: sp.b.clone().unwrap_or_else(default_values).0,
        };
        grid.validate().map_err(|e| source.table_error(e))?;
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
            v.validate().map_err(|e| source.table_error(e))?;
        }
        let sharp_corner = if sp.sharpness.is_empty() {
            None
        } else {
            let Some(v) = corner else {
                return Err(source.error_at_field(
                    "split.sharpness",
                    "split.sharpness: the sharp-corner strategy needs a path with one sharp corner (shape = \"corner\", or a polyline of 3 points without blend)",
                ));
            };
            for (i, k) in sp.sharpness.iter().enumerate() {
                if !(k.is_finite() && *k > 0.0) {
                    let at = format!("split.sharpness[{i}]");
                    return Err(source.error_at_field(
                        &at,
                        format!("{at} = {k}: must be finite and positive (1/m^2)"),
                    ));
                }
            }
            Some((v, sp.sharpness.clone()))
        };
        for c in &p.compare {
            if c.get_ref().0 == Method::Dp {
                return Err(source.error_at(
                    c,
                    "planner.compare = 'dp': the DP is compared with the exact time optimum, \"ra\" or \"ni\"",
                ));
            }
        }
        let name = source.name(self.name.as_deref());
        let output = self.output.choice(source, &name, over)?;
        Ok(TableScenario {
            name: name.clone(),
            description: self.description.clone(),
            file: source.file.clone(),
            plan: SearchPlan {
                name,
                description: self.description.clone(),
                study,
                grid,
                refine,
                varying,
                profiles: sp.profiles.iter().map(|p| (p[0], p[1])).collect(),
                pareto: sp.pareto.clone(),
                sharp_corner,
                corner_stages,
                cross_check: !p.compare.is_empty(),
                check_tolerance: None,
                certify: over.certify.or(p.certify).unwrap_or(true),
            },
            output,
        })
    }

    /// The limits: each of velocity and torque the models' (`"model"`, the default) or none.
    fn limits(&self, source: &SourceFile) -> Result<LimitSettings> {
        let l = &self.limits;
        not_here(
            source,
            "limits",
            &[
                ("acceleration", l.acceleration.is_some()),
                (
                    "acceleration_discretization",
                    l.acceleration_discretization.is_some(),
                ),
                ("cartesian_speed", !l.cartesian_speed.0.is_empty()),
            ],
            "does not apply to a robot with a positioning table (its limits: velocity, torque, torque_speed, friction, torque_discretization)",
        )?;
        let from_model = |field: &str, v: &Option<Spanned<LimitSpec>>| -> Result<bool> {
            match v {
                None => Ok(true),
                Some(s) => match s.get_ref() {
                    LimitSpec::FromModel { scale } if *scale == 1.0 => Ok(true),
                    LimitSpec::None => Ok(false),
                    _ => Err(source.error_at(
                        s,
                        format!("limits.{field}: a robot with a positioning table takes \"model\" (the model files' limits) or \"none\""),
                    )),
                },
            }
        };
        let torque_law = match l.torque_speed.as_ref() {
            None => TorqueLaw::Model,
            Some(t) => match t.get_ref() {
                TorqueSpeedChoice::Model => TorqueLaw::Model,
                TorqueSpeedChoice::Constant => TorqueLaw::Constant,
                TorqueSpeedChoice::Linear(_) => {
                    return Err(source.error_at(
                        t,
                        "limits.torque_speed: a robot with a positioning table takes \"model\" (the model files' laws) or \"constant\"",
                    ));
                }
            },
        };
        Ok(LimitSettings {
            velocity: from_model("velocity", &l.velocity)?,
            torque: from_model("torque", &l.torque)?,
            torque_law,
            friction: l.friction,
            discretization: l
                .torque_discretization
                .unwrap_or(Discretization::Collocation),
        })
    }

    fn plan_settings(&self, source: &SourceFile) -> Result<PlanSettings> {
        let p = &self.planner;
        let dp = p.dp.clone().unwrap_or_default().settings(source)?;
        let stages = match &p.gridpoints {
            None => PlanSettings::default().stages,
            Some(g) => match g.get_ref() {
                GridpointsSpec::Stages(n) => *n,
                GridpointsSpec::Auto => {
                    return Err(source.error_at(
                        g,
                        "planner.gridpoints = \"auto\": a robot with a positioning table is planned on a uniform grid: give a number of stages",
                    ));
                }
            },
        };
        let settings = PlanSettings { stages, dp };
        settings.validate().map_err(|e| source.table_error(e))?;
        Ok(settings)
    }

    /// The relative path and, if it is one sharp corner, its vertices.
    fn path(&self, source: &SourceFile) -> Result<(Arc<dyn CartesianPath>, SharpVertices)> {
        let p = self.path.get_ref();
        not_here(
            source,
            "path",
            &[
                ("kind", p.kind.is_some()),
                ("waypoints", p.waypoints.is_some()),
                ("knots", p.knots.is_some()),
                ("spline", p.spline.is_some()),
                ("relative", p.relative.is_some()),
                ("tool", p.tool.is_some()),
                ("orientation", p.orientation.is_some()),
                ("ik", p.ik.is_some()),
            ],
            "does not apply to a robot with a positioning table (its path: shape, points, blend, the corner's fields, frame, start)",
        )?;
        let Some(shape) = &p.shape else {
            return Err(source.error_at(
                &self.path,
                "[path]: a robot with a positioning table needs shape = \"line\", \"polyline\" or \"corner\"",
            ));
        };
        let shape = keyword(source, "path.shape", shape, &["line", "polyline", "corner"])?;
        let blend = match &p.blend {
            None => CornerBlend::Sharp,
            Some(b) => b
                .get_ref()
                .corner_blend("path.blend")
                .map_err(|m| source.error_at(b, m))?,
        };
        let path_error = |e| source.table_error_at("path", TableError::Path(e));
        let sharp3 = |v: &[Vector3<f64>]| -> SharpVertices {
            (v.len() == 3 && blend == CornerBlend::Sharp).then(|| [v[0], v[1], v[2]])
        };
        let corner_fields = [
            ("corner", p.corner.is_some()),
            ("angle_deg", p.angle_deg.is_some()),
            ("length", p.length.is_some()),
            ("opening", p.opening.is_some()),
            ("normal", p.normal.is_some()),
        ];
        if shape == "corner" {
            not_here(
                source,
                "path",
                &[("points", p.points.is_some())],
                "does not apply to shape = \"corner\" (its fields: corner, angle_deg, length, opening, normal)",
            )?;
            let corner = p.corner.ok_or_else(|| {
                source.error_at(
                    &self.path,
                    "path.corner: a corner needs its corner point (m)",
                )
            })?;
            let angle = p.angle_deg.ok_or_else(|| {
                source.error_at(
                    &self.path,
                    "path.angle_deg: a corner needs its interior angle (degrees)",
                )
            })?;
            if !(angle > 0.0 && angle < 180.0) {
                return Err(source.error_at_field(
                    "path.angle_deg",
                    format!("path.angle_deg = {angle}: must be in (0, 180) degrees"),
                ));
            }
            let v = symmetric_corner(
                corner.into(),
                angle.to_radians(),
                p.length.unwrap_or_else(tandem_table::paths::paper_length),
                p.opening.unwrap_or([-1.0, 0.0, 0.0]).into(),
                p.normal.unwrap_or([0.0, 0.0, -1.0]).into(),
            )
            .map_err(path_error)?;
            let corner = sharp3(&v);
            return Ok((
                Arc::new(Polyline::new(&v, blend).map_err(path_error)?),
                corner,
            ));
        }
        not_here(
            source,
            "path",
            &corner_fields,
            &format!("belongs to shape = \"corner\", not to shape = \"{shape}\""),
        )?;
        let Some(points) = &p.points else {
            return Err(source.error_at(
                &self.path,
                format!("path.points: shape '{shape}' needs points (m)"),
            ));
        };
        let v: Vec<Vector3<f64>> = points.get_ref().iter().map(|q| Vector3::from(*q)).collect();
        let (min, max) = if shape == "line" {
            (2, 2)
        } else {
            (2, usize::MAX)
        };
        if v.len() < min || v.len() > max {
            let need = if shape == "line" {
                "a line has 2 points"
            } else {
                "a polyline needs at least 2 points"
            };
            return Err(source.error_at(points, format!("path.points: {need}, {} given", v.len())));
        }
        if shape == "line" {
            Ok((Arc::new(Line::new(v[0], v[1]).map_err(path_error)?), None))
        } else {
            let corner = sharp3(&v);
            Ok((
                Arc::new(Polyline::new(&v, blend).map_err(path_error)?),
                corner,
            ))
        }
    }
}
