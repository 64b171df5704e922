//! One arm along a path: the file's sections ([`ArmFile`]: `[robot]`, `[path]`, `[limits]`,
//! `[boundary]`, `[planner]`, `[output]`), and the scenario they build ([`ArmScenario`]: the
//! robot, its tandem-topp [`Problem`], the planner and output settings). A JSON benchmark
//! problem file builds the same ([`ArmScenario::from_problem_file`]).

pub mod device;
pub mod limits;
pub mod path;

use crate::error::{Result, ScenarioError};
use crate::methods::ArmMethod;
use crate::sections::{
    BoundarySpec, DeviceSpec, LimitsSpec, OutputChoice, OutputSpec, Overrides, PathSpec,
    PlannerSpec, not_here,
};
use crate::source::SourceFile;
use crate::values::{GridpointsSpec, MIN_STAGES, min_stages_reason};
use serde::Deserialize;
use std::path::PathBuf;
use std::sync::Arc;
use tandem_model::Model;
use tandem_topp::trajectory::Parameterization;
use tandem_topp::{AutoGridSettings, Grid, Method, Problem};
use toml::Spanned;

pub use limits::{Bounds, ResolvedLimits};

/// Default number of stages.
pub const DEFAULT_STAGES: usize = 1000;
/// Default time step of `trajectory.csv` (s).
pub const DEFAULT_DT: f64 = 0.001;
/// Most samples written to `trajectory.csv` with the default time step.
pub const MAX_DEFAULT_SAMPLES: usize = 20_000;

/// The time step of `trajectory.csv` for a motion of `duration` s when the scenario gives
/// none: [`DEFAULT_DT`], coarser past [`MAX_DEFAULT_SAMPLES`] samples.
pub fn default_dt(duration: f64) -> f64 {
    DEFAULT_DT.max(duration / MAX_DEFAULT_SAMPLES as f64)
}

/// A single-arm scenario file, section by section.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmFile {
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
    pub planner: PlannerSpec<ArmMethod>,
    /// What to write.
    #[serde(default)]
    pub output: OutputSpec,
}

/// The grid to plan on.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum GridChoice {
    /// N uniform stages, plus the path's breakpoints.
    Uniform(usize),
    /// toppra-style automatic grid.
    Auto(AutoGridSettings),
    /// Exactly N uniform stages (benchmark problem files, as the references computed them).
    UniformExact(usize),
}

impl GridChoice {
    /// The grid for `path`.
    pub fn build(&self, path: &dyn tandem_path::Path) -> Result<Grid> {
        let grid = match self {
            GridChoice::Uniform(n) => {
                Grid::uniform(path.domain(), *n).and_then(|g| g.with_points(&path.breakpoints()))
            }
            GridChoice::Auto(s) => Grid::auto(path, s),
            GridChoice::UniformExact(n) => Grid::uniform(path.domain(), *n),
        };
        grid.map_err(|e| ScenarioError::input(format!("planner.gridpoints: {e}")))
    }
}

/// Which planners, on which grid, with which settings.
#[derive(Clone, Debug)]
pub struct PlannerChoice {
    /// The planner whose result is written.
    pub method: Method,
    /// Further planners, compared and overlaid.
    pub compare: Vec<Method>,
    /// The grid.
    pub grid: GridChoice,
    /// DP settings.
    pub dp: tandem_topp::planners::dp::DpSettings,
    /// Certified planning (`planner.certify`, `--certify`; default on).
    pub certify: bool,
}

/// One arm along a path.
pub struct SingleArm {
    /// The robot, final (actuators set, base placed).
    pub model: Arc<Model>,
    /// The planning problem.
    pub problem: Problem,
    /// The limits as numbers.
    pub limits: ResolvedLimits,
    /// One line about the path.
    pub path_description: String,
    /// The robot's name (`[robot] name`, else the model's).
    pub name: String,
}

/// A single-arm scenario, built: the arm and its problem, the planners, what to write.
pub struct ArmScenario {
    /// The scenario's name.
    pub name: String,
    /// Its description.
    pub description: Option<String>,
    /// The scenario (or problem) file.
    pub file: PathBuf,
    /// The arm and its planning problem.
    pub arm: SingleArm,
    /// Planner settings.
    pub planner: PlannerChoice,
    /// Output settings.
    pub output: OutputChoice,
}

/// `--gridpoints N` with N below [`MIN_STAGES`]: bad input.
fn check_gridpoints_override(over: &Overrides) -> Result<()> {
    match over.gridpoints {
        Some(n) if n < MIN_STAGES => Err(ScenarioError::input(format!(
            "--gridpoints {n}: {}",
            min_stages_reason()
        ))),
        _ => Ok(()),
    }
}

/// `--method`, parsed as a single arm's planner.
fn method_override(over: &Overrides) -> Result<Option<Method>> {
    over.method
        .as_deref()
        .map(|m| {
            m.parse::<ArmMethod>()
                .map(|m| m.0)
                .map_err(|e| ScenarioError::input(format!("--method: {e}")))
        })
        .transpose()
}

impl ArmFile {
    /// Builds the scenario: loads the robot, builds the path and the limits, and resolves the
    /// settings (`over` replaces the file's).
    pub fn build(&self, source: &SourceFile, over: &Overrides) -> Result<ArmScenario> {
        let name = source.name(self.name.as_deref());
        let p = &self.planner;
        not_here(
            source,
            "planner",
            &[
                ("stages", p.stages.is_some()),
                ("ni_refinement", p.ni_refinement.is_some()),
                ("old_algorithm", p.old_algorithm.is_some()),
            ],
            "is a setting of cooperating arms; a single arm's grid is planner.gridpoints",
        )?;
        let (grid, stages_hint) =
            match (over.gridpoints, p.gridpoints.as_ref().map(|g| *g.get_ref())) {
                (Some(n), _) => (GridChoice::Uniform(n), Some(n)),
                (None, None) => (GridChoice::Uniform(DEFAULT_STAGES), Some(DEFAULT_STAGES)),
                (None, Some(GridpointsSpec::Stages(n))) => (GridChoice::Uniform(n), Some(n)),
                (None, Some(GridpointsSpec::Auto)) => {
                    let d = AutoGridSettings::default();
                    let a = p.auto_grid.clone().unwrap_or_default();
                    (
                        GridChoice::Auto(AutoGridSettings {
                            max_chord_error: a.max_chord_error.unwrap_or(d.max_chord_error),
                            max_interval: a.max_interval.unwrap_or(d.max_interval),
                            min_stages: a.min_stages.unwrap_or(d.min_stages),
                            max_stages: a.max_stages.unwrap_or(d.max_stages),
                        }),
                        None,
                    )
                }
            };
        check_gridpoints_override(over)?;
        let arm = self.single_arm(source, stages_hint)?;
        let speed_dependent = arm.problem.is_speed_dependent();
        let method = match (method_override(over)?, &p.method) {
            (Some(m), _) => m,
            (None, Some(m)) => m.get_ref().0,
            // RA takes only rows linear in (u, x); with speed-dependent limits DP is the
            // default: its profile is the optimum of the discretized problem itself.
            (None, None) if speed_dependent => Method::Dp,
            (None, None) => Method::Ra,
        };
        let mut compare = Vec::new();
        for c in &p.compare {
            let m = c.get_ref().0;
            if m != method && !compare.contains(&m) {
                compare.push(m);
            }
        }
        let dp = p.dp.clone().unwrap_or_default().settings(source)?;
        let output = self.output.choice(source, &name, over)?;
        Ok(ArmScenario {
            name,
            description: self.description.clone(),
            file: source.file.clone(),
            arm,
            planner: PlannerChoice {
                method,
                compare,
                grid,
                dp,
                certify: over.certify.or(p.certify).unwrap_or(true),
            },
            output,
        })
    }

    fn single_arm(&self, source: &SourceFile, stages_hint: Option<usize>) -> Result<SingleArm> {
        let Some(robot) = &self.robot else {
            return Err(source.error(
                "missing section [robot]: give the robot as urdf = \"file.urdf\" or model = \"file.toml\"",
            ));
        };
        let Some(path_spec) = &self.path else {
            return Err(source.error(
                "missing section [path]: give joint waypoints or a Cartesian path (see docs/scenarios.md)",
            ));
        };
        let raw = device::read_device(source, robot)?;
        let velocity = limits::velocity_bounds(source, &self.limits, &raw)?;
        let raw =
            match limits::torque_speed_actuators(source, &self.limits, &raw, velocity.as_ref())? {
                Some(act) => device::with_actuators(&raw, &act)
                    .map_err(|e| source.error(format!("limits.torque_speed: {e}")))?,
                None => raw,
            };
        let model = Arc::new(device::place_device(source, robot, raw)?);
        let hint: Vec<f64> = match stages_hint {
            Some(n) if path_spec.get_ref().waypoints.is_none() => {
                (0..=n).map(|i| i as f64 / n as f64).collect()
            }
            _ => Vec::new(),
        };
        let built = path::build_path(source, path_spec, &model, &hint)?;
        let (constraints, resolved) =
            limits::build_constraints(source, &self.limits, &model, built.tool_frame)?;
        let b = &self.boundary;
        for (what, v) in [("sd_start", b.sd_start), ("sd_end", b.sd_end)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(source.error(format!(
                    "boundary.{what} = {v}: the path speed at an end must be finite and >= 0 (1/s)"
                )));
            }
        }
        let mut problem = Problem::new(built.path.clone())
            .with_model(model.clone())
            .with_boundary(b.sd_start, b.sd_end);
        for c in constraints {
            problem = problem.with_constraint(c);
        }
        problem
            .validate()
            .map_err(|e| source.error(format!("[limits]: {e}")))?;
        let name = robot
            .get_ref()
            .name
            .clone()
            .unwrap_or_else(|| model.name().to_string());
        Ok(SingleArm {
            model,
            problem,
            limits: resolved,
            path_description: built.description,
            name,
        })
    }
}

impl ArmScenario {
    /// The scenario of a JSON benchmark problem file (the format of `bench/problems/`): its
    /// limits, RA by default, exactly N uniform stages; results are written only with `--out`.
    pub fn from_problem_file(
        loaded: &tandem_topp::problem_file::LoadedProblem,
        over: &Overrides,
    ) -> Result<Self> {
        let c = &loaded.spec.constraints;
        let bounds = |b: &Option<tandem_topp::problem_file::BoundsSpec>| {
            b.as_ref().map(|b| Bounds {
                lower: b.lower.clone(),
                upper: b.upper.clone(),
            })
        };
        let disc = |b: &Option<tandem_topp::problem_file::BoundsSpec>, default| match b
            .as_ref()
            .and_then(|b| b.discretization.as_deref())
        {
            Some("collocation") => tandem_topp::Discretization::Collocation,
            Some("interpolation") => tandem_topp::Discretization::Interpolation,
            _ => default,
        };
        let limits = ResolvedLimits {
            velocity: bounds(&c.joint_velocity),
            acceleration: bounds(&c.joint_acceleration),
            torque: bounds(&c.joint_torque),
            speed_law: false,
            friction: false,
            cartesian: Vec::new(),
            acceleration_discretization: disc(
                &c.joint_acceleration,
                tandem_topp::Discretization::Interpolation,
            ),
            torque_discretization: disc(&c.joint_torque, tandem_topp::Discretization::Collocation),
        };
        check_gridpoints_override(over)?;
        let n = over.gridpoints.unwrap_or(DEFAULT_STAGES);
        Ok(ArmScenario {
            name: loaded.spec.name.clone(),
            description: None,
            file: loaded.file.clone(),
            arm: SingleArm {
                model: loaded.model.clone(),
                problem: loaded.problem.clone(),
                limits,
                path_description: format!(
                    "benchmark problem {}",
                    loaded
                        .file
                        .file_name()
                        .map(|f| f.to_string_lossy().into_owned())
                        .unwrap_or_default()
                ),
                name: loaded.model.name().to_string(),
            },
            planner: PlannerChoice {
                method: method_override(over)?.unwrap_or(Method::Ra),
                compare: Vec::new(),
                grid: GridChoice::UniformExact(n),
                dp: tandem_topp::planners::dp::DpSettings::default(),
                certify: over.certify.unwrap_or(true),
            },
            output: OutputChoice {
                folder: over.out.clone(),
                dt: None,
                plots: if over.no_plots {
                    Vec::new()
                } else {
                    vec!["png".into(), "svg".into()]
                },
                parameterization: Parameterization::ConstantAcceleration,
            },
        })
    }
}
