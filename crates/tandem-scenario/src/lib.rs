//! # tandem-scenario
//!
//! Tandem's scenario files in one place: the TOML format of every kind of system, read once,
//! and the problem or system each one builds. The algorithm crates (`tandem-topp`,
//! `tandem-coop`, `tandem-table`) take plain values and know nothing of files; the program
//! (`tandem-cli`) plans, checks and writes results. This crate sits between them, so that a
//! library user gets from a file to something to plan in one call:
//!
//! ```
//! use tandem_scenario::{Plan, Scenario};
//!
//! fn main() -> Result<(), tandem_scenario::ScenarioError> {
//! # std::env::set_current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).unwrap();
//!     // Any kind of scenario file: one arm, cooperating arms, a robot with a table.
//!     let scenario = Scenario::load("scenarios/moon_ahmad_5_1.toml")?;
//!     let Plan::Coop(plan) = scenario.plan()? else {
//!         panic!("moon_ahmad_5_1.toml describes cooperating arms");
//!     };
//!     println!("{:.2} ms", plan.duration * 1e3); // Moon & Ahmad, section 5.1: 339 ms
//!     assert!((plan.duration - 0.33896).abs() < 1e-5);
//!     Ok(())
//! }
//! ```
//!
//! [`Scenario::plan`] returns the kind's plan ([`Plan`]); the program `tandem solve` adds the
//! checker, the result files and the plots.
//!
//! ## The format
//!
//! A file is told apart by its sections ([`kind_of`]): `[object]`, `[[arm]]` or `[[grasp]]`
//! make cooperating arms ([`coop::CoopFile`]), `[table]` or `[split]` a robot with a
//! positioning table ([`table::TableFile`]), `[[link]]`, `[base]` or `[motors]` an arm on a
//! mobile base moved by optimal control ([`ocp::OcpFile`]), anything else one arm
//! ([`arm::ArmFile`]). The
//! sections they share are declared once ([`sections`]): `[robot]`, `[path]` (with one blend
//! schema, [`sections::BlendSpec`]), `[limits]`, `[boundary]`, `[planner]` (generic over the
//! kind's planner names, [`methods`]) and `[output]`; a section holds the fields of every kind
//! that reads it, and a kind refuses a field it does not use, at its line. Every reader goes
//! through tandem-model's TOML reader ([`tandem_model::chain::from_toml`]): a misspelled field,
//! a wrong type, a NaN, a duplicate key is an error at `file:line:column` naming the field
//! path and the value, with the nearest valid name ([`suggest`]). Values found wrong later
//! (lengths once the robot is known, a system that does not build) are located by their field
//! path ([`SourceFile::field_location`]). Field by field: `docs/scenarios.md`.
//!
//! ## Reading and building
//!
//! [`ScenarioFile::read`] parses a file into its [`Spec`] (the serde form, editable);
//! [`ScenarioFile::build`] loads the models and builds the kind's [`Scenario`]: a single arm's
//! tandem-topp `Problem` ([`arm::ArmScenario`]), tandem-coop's `CoopSystem`
//! ([`coop::CoopScenario`]) or tandem-table's `SearchPlan` ([`table::TableScenario`]), each
//! with its planner and output settings, which [`Overrides`] (`--method`, `--gridpoints`,
//! `--out`, `--no-plots`) replace. [`Scenario::load`] does both, for benchmark problem files
//! (`.json`) too. Checking, plotting and writing results are the program's.

pub mod arm;
pub mod coop;
mod error;
pub mod methods;
pub mod ocp;
pub mod plan;
pub mod sections;
mod source;
pub mod suggest;
pub mod table;
pub mod values;

pub use error::{Result, ScenarioError};
pub use sections::{OutputChoice, Overrides};
pub use source::SourceFile;

use std::path::Path;

/// The kinds of system a scenario file describes, told apart by their sections.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ScenarioKind {
    /// `[robot]` + `[path]`: one arm.
    SingleArm,
    /// `[object]` / `[[arm]]` / `[[grasp]]`: several arms carrying an object.
    Cooperative,
    /// `[table]` / `[split]`: a robot and a positioning table.
    RobotAndTable,
    /// `[[link]]` / `[base]` / `[motors]`: optimal control of an arm on a mobile base.
    OptimalControl,
}

/// The kind of a scenario from its top-level sections (single arm when the text does not
/// parse: the single-arm reader then reports the error with its position).
pub fn kind_of(text: &str) -> ScenarioKind {
    let has = |t: &toml::Table, keys: &[&str]| keys.iter().any(|k| t.contains_key(*k));
    match toml::from_str::<toml::Table>(text) {
        // First: an arm on a mobile base has an `[arm]` table, as cooperating arms have.
        Ok(t) if has(&t, &["link", "base", "motors"]) => ScenarioKind::OptimalControl,
        Ok(t) if has(&t, &["object", "arm", "grasp"]) => ScenarioKind::Cooperative,
        Ok(t) if has(&t, &["table", "split"]) => ScenarioKind::RobotAndTable,
        _ => ScenarioKind::SingleArm,
    }
}

/// Whether a TOML text is a Tandem model file (`[[joint]]` at the top level, docs/models.md)
/// rather than a scenario: folders of scenarios often hold the model files they use.
pub fn is_model_file(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("joint"))
}

/// A scenario file as written, of one kind.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum Spec {
    /// One arm along a path.
    SingleArm(Box<arm::ArmFile>),
    /// Cooperating arms carrying an object.
    Coop(Box<coop::CoopFile>),
    /// A robot and a positioning table.
    Table(Box<table::TableFile>),
    /// Optimal control of an arm on a mobile base.
    Ocp(Box<ocp::OcpFile>),
}

/// A scenario file, read and parsed.
#[derive(Clone, Debug)]
pub struct ScenarioFile {
    /// The file and its text (for positions in later messages and relative paths).
    pub source: SourceFile,
    /// What it says.
    pub spec: Spec,
}

impl ScenarioFile {
    /// Reads and parses a scenario file. Errors: the file cannot be read, or a parse error at
    /// `file:line:column` naming the field path and value.
    pub fn read(file: impl AsRef<Path>) -> Result<Self> {
        Self::parse(SourceFile::read(file.as_ref())?)
    }

    /// Parses a scenario's text, of the kind its sections say ([`kind_of`]).
    pub fn parse(source: SourceFile) -> Result<Self> {
        let spec = match kind_of(&source.text) {
            ScenarioKind::Cooperative => Spec::Coop(Box::new(source.parse()?)),
            ScenarioKind::RobotAndTable => Spec::Table(Box::new(source.parse()?)),
            ScenarioKind::OptimalControl => Spec::Ocp(Box::new(source.parse()?)),
            ScenarioKind::SingleArm => Spec::SingleArm(Box::new(source.parse()?)),
        };
        Ok(Self { source, spec })
    }

    /// Loads the models and builds the scenario; `over` replaces the file's settings.
    pub fn build(&self, over: &Overrides) -> Result<Scenario> {
        let s = &self.source;
        Ok(match &self.spec {
            Spec::SingleArm(f) => Scenario::SingleArm(Box::new(f.build(s, over)?)),
            Spec::Coop(f) => Scenario::Coop(Box::new(f.build(s, over)?)),
            Spec::Table(f) => Scenario::Table(Box::new(f.build(s, over)?)),
            Spec::Ocp(f) => Scenario::Ocp(Box::new(f.build(s, over)?)),
        })
    }
}

/// A scenario, built: the system or problem of its kind, with its planner and output settings.
#[non_exhaustive]
pub enum Scenario {
    /// One arm along a path (a scenario file or a benchmark problem file).
    SingleArm(Box<arm::ArmScenario>),
    /// Cooperating arms carrying an object.
    Coop(Box<coop::CoopScenario>),
    /// A robot and a positioning table.
    Table(Box<table::TableScenario>),
    /// Optimal control of an arm on a mobile base.
    Ocp(Box<ocp::OcpScenario>),
}

/// What [`Scenario::plan`] found, per kind.
#[non_exhaustive]
pub enum Plan {
    /// The main planner's run on the scenario's grid.
    SingleArm(plan::PlanRun),
    /// The cooperating arms' plan.
    Coop(tandem_coop::CoopPlan),
    /// Every search of the robot-and-table study.
    Table(Box<tandem_table::Report>),
    /// Every case of the optimal-control sweep.
    Ocp(Vec<tandem_ocp::ocp::study::CaseReport>),
}

impl Scenario {
    /// Reads and builds a scenario file (`.toml`) or a benchmark problem file (`.json`, the
    /// format of `bench/problems/`).
    pub fn load(file: impl AsRef<Path>) -> Result<Self> {
        Self::load_with(file, &Overrides::default())
    }

    /// [`Scenario::load`] with `over` replacing the file's settings.
    pub fn load_with(file: impl AsRef<Path>, over: &Overrides) -> Result<Self> {
        let file = file.as_ref();
        let extension = |e: &str| file.extension().is_some_and(|x| x.eq_ignore_ascii_case(e));
        if extension("json") {
            let loaded = tandem_topp::problem_file::load_problem_file(file)
                .map_err(|e| ScenarioError::input(e.to_string()))?;
            Ok(Scenario::SingleArm(Box::new(
                arm::ArmScenario::from_problem_file(&loaded, over)?,
            )))
        } else if extension("toml") {
            ScenarioFile::read(file)?.build(over)
        } else {
            Err(ScenarioError::input(format!(
                "{}: expected a scenario (.toml) or a benchmark problem (.json)",
                file.display()
            )))
        }
    }

    /// The scenario's name (names the default output folder).
    pub fn name(&self) -> &str {
        match self {
            Scenario::SingleArm(s) => &s.name,
            Scenario::Coop(s) => &s.name,
            Scenario::Table(s) => &s.name,
            Scenario::Ocp(s) => &s.name,
        }
    }

    /// What to write, where.
    pub fn output(&self) -> &OutputChoice {
        match self {
            Scenario::SingleArm(s) => &s.output,
            Scenario::Coop(s) => &s.output,
            Scenario::Table(s) => &s.output,
            Scenario::Ocp(s) => &s.output,
        }
    }

    /// Plans once with the scenario's planner (single arm: its main method on its grid; the
    /// compared planners are the program's to run). A grid plan stalled on a stage is
    /// infeasible ([`plan::stalled_stage`]).
    pub fn plan(&self) -> Result<Plan> {
        Ok(match self {
            Scenario::SingleArm(s) => {
                let problem = &s.arm.problem;
                let grid = s.planner.grid.build(problem.path.as_ref())?;
                Plan::SingleArm(plan::run_planner(
                    problem,
                    &grid,
                    s.planner.method,
                    &s.planner.dp,
                    1,
                )?)
            }
            Scenario::Coop(s) => Plan::Coop(s.plan()?),
            Scenario::Table(s) => Plan::Table(Box::new(s.run(&tandem_table::no_progress)?)),
            Scenario::Ocp(s) => Plan::Ocp(
                s.task
                    .solve(&mut |_, _| {})
                    .map_err(|e| ScenarioError::input(format!("{}: {e}", s.name)))?,
            ),
        })
    }
}
