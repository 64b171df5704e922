//! A scenario turned into something to plan: the system, its problem and the settings.
//!
//! [`build_study`] looks at which sections the scenario has and builds the matching study. Today
//! there is one kind, [`SingleArm`] (`[robot]` + `[path]` + `[limits]`). Cooperating arms
//! (`[[arm]]`, `[object]`, `[[grasp]]`) and a robot with a positioning table (`[table]`,
//! `[split]`) each add a variant to [`Study`], a module here that builds it, and
//! their own plots and JSON fields in [`crate::solve`]; the settings ([`PlannerChoice`],
//! [`OutputChoice`]) and the device loading ([`device`]) are shared.

pub mod device;
pub mod limits;
pub mod path;

use crate::exit::CliError;
use crate::scenario::{GridpointsSpec, Scenario};
use std::path::PathBuf;
use std::sync::Arc;
use tandem_model::Model;
use tandem_topp::trajectory::Parameterization;
use tandem_topp::{AutoGridSettings, Grid, Method, Problem};

pub use limits::{Bounds, ResolvedLimits};

/// Default number of stages.
pub const DEFAULT_STAGES: usize = 1000;
/// Default time step of `trajectory.csv` (s).
pub const DEFAULT_DT: f64 = 0.001;
/// Most samples written to `trajectory.csv` with the default time step.
pub const MAX_DEFAULT_SAMPLES: usize = 20_000;

/// Command-line settings that replace the scenario's.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// `--method`, as given (each kind of system parses its own planner names).
    pub method: Option<String>,
    /// `--gridpoints`.
    pub gridpoints: Option<usize>,
    /// `--out`.
    pub out: Option<PathBuf>,
    /// `--no-plots`.
    pub no_plots: bool,
}

/// The grid to plan on.
#[derive(Clone, Debug)]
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
    pub fn build(&self, path: &dyn tandem_path::Path) -> Result<Grid, CliError> {
        let grid = match self {
            GridChoice::Uniform(n) => {
                Grid::uniform(path.domain(), *n).and_then(|g| g.with_points(&path.breakpoints()))
            }
            GridChoice::Auto(s) => Grid::auto(path, s),
            GridChoice::UniformExact(n) => Grid::uniform(path.domain(), *n),
        };
        grid.map_err(|e| CliError::input(format!("planner.gridpoints: {e}")))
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
}

/// What to write, where.
#[derive(Clone, Debug)]
pub struct OutputChoice {
    /// The output folder (None: write nothing).
    pub folder: Option<PathBuf>,
    /// Time step of `trajectory.csv` (s); None: the default, coarsened for long motions.
    pub dt: Option<f64>,
    /// Plot formats (`"png"`, `"svg"`).
    pub plots: Vec<String>,
    /// How `s(t)` is interpolated between gridpoints.
    pub parameterization: Parameterization,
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

/// A scenario ready to plan.
pub struct Study {
    /// The scenario's name.
    pub name: String,
    /// Its description.
    pub description: Option<String>,
    /// The scenario file.
    pub file: PathBuf,
    /// The system.
    pub system: System,
    /// Planner settings.
    pub planner: PlannerChoice,
    /// Output settings.
    pub output: OutputChoice,
}

/// The kinds of system a scenario can describe.
pub enum System {
    /// One arm along a path (`[robot]`, `[path]`, `[limits]`).
    SingleArm(Box<SingleArm>),
}

/// `--gridpoints N` with N below [`crate::scenario::MIN_STAGES`]: bad input.
fn check_gridpoints_override(over: &Overrides) -> Result<(), CliError> {
    match over.gridpoints {
        Some(n) if n < crate::scenario::MIN_STAGES => Err(CliError::input(format!(
            "--gridpoints {n}: {}",
            crate::scenario::min_stages_reason()
        ))),
        _ => Ok(()),
    }
}

/// The planners of single-arm scenarios.
pub const SINGLE_ARM_METHODS: &str =
    "ra (reachability), ni (phase-plane integration) or dp (dynamic programming)";
/// The planners of cooperating arms (tandem-coop).
pub const COOP_METHODS: &[&str] = &["lpp-ni", "lpp-ra", "old", "old-ni"];
/// The planners of robot-and-table scenarios (tandem-table).
pub const TABLE_METHODS: &[&str] = &["dp"];

/// Why planner `name` does not apply to a system that is planned with `supported` (`system`
/// says which, e.g. "cooperating arms carrying an object"): names the kind of system the planner belongs to, or
/// suggests the nearest supported name.
pub fn method_mismatch(name: &str, system: &str, supported: &[&str]) -> String {
    let owner = if ["ra", "ni", "dp"].contains(&name) {
        Some("a single arm")
    } else if COOP_METHODS.contains(&name) {
        Some("cooperating arms carrying an object")
    } else {
        None
    };
    let list = supported.join(", ");
    match owner {
        Some(o) => format!(
            "planner '{name}' plans {o}; this scenario describes {system}, planned with {list}"
        ),
        None => format!(
            "unknown planner '{name}': this scenario describes {system}, planned with {list}{}",
            crate::suggest::did_you_mean(name, supported)
        ),
    }
}

/// Parses a planner name.
pub fn parse_method(name: &str) -> Result<Method, String> {
    match name {
        "ra" => Ok(Method::Ra),
        "ni" => Ok(Method::Ni),
        "dp" => Ok(Method::Dp),
        other if COOP_METHODS.contains(&other) => Err(format!(
            "planner '{other}' plans cooperating arms carrying an object; a single arm is planned with {SINGLE_ARM_METHODS}"
        )),
        other => Err(format!(
            "unknown planner '{other}': expected {SINGLE_ARM_METHODS}{}",
            crate::suggest::did_you_mean(other, &["ra", "ni", "dp"])
        )),
    }
}

/// Builds the study of a scenario.
pub fn build_study(scenario: &Scenario, over: &Overrides) -> Result<Study, CliError> {
    let spec = &scenario.spec;
    let name = scenario.name();
    let (grid, stages_hint) = match (over.gridpoints, spec.planner.gridpoints) {
        (Some(n), _) => (GridChoice::Uniform(n), Some(n)),
        (None, None) => (GridChoice::Uniform(DEFAULT_STAGES), Some(DEFAULT_STAGES)),
        (None, Some(GridpointsSpec::Stages(n))) => (GridChoice::Uniform(n), Some(n)),
        (None, Some(GridpointsSpec::Auto)) => {
            let d = AutoGridSettings::default();
            let a = &spec.planner.auto_grid;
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
    let system = single_arm(scenario, stages_hint)?;
    let speed_dependent = system.problem.is_speed_dependent();
    let method = match (&over.method, &spec.planner.method) {
        (Some(m), _) => parse_method(m).map_err(|e| CliError::input(format!("--method: {e}")))?,
        (None, Some(m)) => parse_method(m.get_ref())
            .map_err(|e| scenario.error_at(m, format!("planner.method: {e}")))?,
        // DP's profile is exactly feasible for the discretized problem; NI's is exact in
        // continuous s but, sampled on the grid, can exceed a limit at a gridpoint (the
        // checker shows it), so DP is the default for speed-dependent limits.
        (None, None) if speed_dependent => Method::Dp,
        (None, None) => Method::Ra,
    };
    let mut compare = Vec::new();
    for c in &spec.planner.compare {
        let m = parse_method(c.get_ref())
            .map_err(|e| scenario.error_at(c, format!("planner.compare: {e}")))?;
        if m != method && !compare.contains(&m) {
            compare.push(m);
        }
    }
    let dp = dp_settings(scenario)?;
    let output = output_choice(scenario, over, &name)?;
    Ok(Study {
        name,
        description: spec.description.clone(),
        file: scenario.file.clone(),
        system: System::SingleArm(Box::new(system)),
        planner: PlannerChoice {
            method,
            compare,
            grid,
            dp,
        },
        output,
    })
}

fn single_arm(scenario: &Scenario, stages_hint: Option<usize>) -> Result<SingleArm, CliError> {
    let spec = &scenario.spec;
    let Some(robot) = &spec.robot else {
        return Err(scenario.error(
            "missing section [robot]: give the robot as urdf = \"file.urdf\" or model = \"file.toml\"",
        ));
    };
    let Some(path_spec) = &spec.path else {
        return Err(scenario.error(
            "missing section [path]: give joint waypoints or a Cartesian path (see docs/scenarios.md)",
        ));
    };
    let raw = device::read_device(scenario, robot)?;
    let velocity = limits::velocity_bounds(scenario, &spec.limits, &raw)?;
    let raw = match limits::torque_speed_actuators(scenario, &spec.limits, &raw, velocity.as_ref())?
    {
        Some(act) => device::with_actuators(&raw, &act)
            .map_err(|e| scenario.error(format!("limits.torque_speed: {e}")))?,
        None => raw,
    };
    let model = Arc::new(device::place_device(scenario, robot, raw)?);
    let hint: Vec<f64> = match stages_hint {
        Some(n) if path_spec.get_ref().waypoints.is_none() => {
            (0..=n).map(|i| i as f64 / n as f64).collect()
        }
        _ => Vec::new(),
    };
    let built = path::build_path(scenario, path_spec, &model, &hint)?;
    let (constraints, resolved) =
        limits::build_constraints(scenario, &spec.limits, &model, built.tool_frame)?;
    let b = &spec.boundary;
    for (what, v) in [("sd_start", b.sd_start), ("sd_end", b.sd_end)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(scenario.error(format!(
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
        .map_err(|e| scenario.error(format!("[limits]: {e}")))?;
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

fn dp_settings(scenario: &Scenario) -> Result<tandem_topp::planners::dp::DpSettings, CliError> {
    let s = scenario.spec.planner.dp.apply(Default::default());
    s.validate()
        .map_err(|e| scenario.error(format!("[planner.dp]: {e}")))?;
    Ok(s)
}

fn output_choice(
    scenario: &Scenario,
    over: &Overrides,
    name: &str,
) -> Result<OutputChoice, CliError> {
    let o = &scenario.spec.output;
    let folder = Some(match (&over.out, &o.folder) {
        (Some(f), _) => f.clone(),
        (None, Some(f)) => scenario.resolve(f),
        (None, None) => PathBuf::from("tandem-out").join(name),
    });
    if let Some(dt) = o.dt
        && !(dt.is_finite() && dt > 0.0)
    {
        return Err(scenario.error(format!(
            "output.dt = {dt}: the time step must be positive (s)"
        )));
    }
    let plots = if over.no_plots {
        Vec::new()
    } else {
        let p = o
            .plots
            .clone()
            .unwrap_or_else(|| vec!["png".into(), "svg".into()]);
        for f in &p {
            if f != "png" && f != "svg" {
                return Err(scenario.error(format!(
                    "output.plots: unknown format '{f}': expected \"png\" or \"svg\"{}",
                    crate::suggest::did_you_mean(f, &["png", "svg"])
                )));
            }
        }
        p
    };
    let parameterization = match o.parameterization.as_deref() {
        None | Some("constant_acceleration") => Parameterization::ConstantAcceleration,
        Some("smooth") => Parameterization::Smooth,
        Some(other) => {
            return Err(scenario.error(format!(
                "output.parameterization = '{other}': expected \"constant_acceleration\" or \"smooth\"{}",
                crate::suggest::did_you_mean(other, &["constant_acceleration", "smooth"])
            )));
        }
    };
    Ok(OutputChoice {
        folder,
        dt: o.dt,
        plots,
        parameterization,
    })
}

/// The study of a JSON benchmark problem file (the format of `bench/problems/`): its
/// limits, RA by default, exactly N uniform stages; results are written only with `--out`.
pub fn study_from_problem_file(
    loaded: &tandem_topp::problem_file::LoadedProblem,
    over: &Overrides,
) -> Result<Study, CliError> {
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
    let folder = over.out.clone();
    Ok(Study {
        name: loaded.spec.name.clone(),
        description: None,
        file: loaded.file.clone(),
        system: System::SingleArm(Box::new(SingleArm {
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
        })),
        planner: PlannerChoice {
            method: over
                .method
                .as_deref()
                .map(parse_method)
                .transpose()
                .map_err(|e| CliError::input(format!("--method: {e}")))?
                .unwrap_or(Method::Ra),
            compare: Vec::new(),
            grid: GridChoice::UniformExact(n),
            dp: tandem_topp::planners::dp::DpSettings::default(),
        },
        output: OutputChoice {
            folder,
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
