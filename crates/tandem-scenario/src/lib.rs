//! # tandem-scenario
//!
//! Tandem's scenario files in one place: the TOML format of every kind of system, read once,
//! the problem or system each one builds, and its plan as `tandem solve` finds it. The
//! algorithm crates (`tandem-topp`, `tandem-coop`, `tandem-table`) take plain values and know
//! nothing of files; the program (`tandem-cli`) writes results, plots and summaries. This
//! crate sits between them, so that a library user gets from a file to its plan in one call:
//!
//! ```
//! use tandem_scenario::Scenario;
//!
//! fn main() -> Result<(), tandem_scenario::ScenarioError> {
//! # std::env::set_current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).unwrap();
//!     // Any kind of scenario file: one arm, cooperating arms, a robot with a table.
//!     let scenario = Scenario::load("scenarios/moon_ahmad_5_1.toml")?;
//!     // Planned, certified and checked as `tandem solve` does.
//!     let plan = scenario.plan()?;
//!     let duration = plan.duration().expect("moon_ahmad_5_1.toml has a plan");
//!     println!("{:.2} ms", duration * 1e3); // Moon & Ahmad, section 5.1: 339 ms
//!     assert!((duration - 0.33899).abs() < 1e-5);
//!     assert!(plan.check().is_some_and(|c| c.ok)); // every limit holds, between gridpoints too
//!     let own = plan.certification().map(|c| c.uncertified_duration); // the planner's plan
//!     assert!(own.is_some_and(|t| (t - 0.33896).abs() < 1e-5));
//!     Ok(())
//! }
//! ```
//!
//! [`Scenario::plan`] returns the kind's plan ([`Plan`]) as `tandem solve` reports it: the
//! scenario's planner run, its plan certified as the scenario's `certify` says (replanned
//! until every limit holds between the gridpoints too; off: the planner's own), timed and
//! checked densely ([`solve`]); [`Scenario::plan_with`] takes the options of the command line
//! (`--repeat`, `--tolerance`). The program adds the compared planners of a single arm, the
//! result files and the plots.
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
//! (`.json`) too. Planning, certifying and checking are [`solve`]'s; plotting and writing
//! results are the program's.

pub mod arm;
pub mod coop;
mod error;
pub mod methods;
pub mod ocp;
pub mod plan;
pub mod sections;
pub mod solve;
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

/// What [`Scenario::plan`] found, per kind: the plan `tandem solve` reports, certified and
/// checked as the scenario says.
#[non_exhaustive]
pub enum Plan {
    /// The main planner's plan on the scenario's grid, certified, in time and checked.
    SingleArm(Box<solve::CertifiedArm>),
    /// The cooperating arms' plan, certified, in time and checked.
    Coop(Box<solve::CertifiedCoop>),
    /// Every search of the robot-and-table study, with the best split's plan certified and
    /// checked (`best_motion`, `check`, `certification`).
    Table(Box<tandem_table::Report>),
    /// Every case of the optimal-control sweep (each checked by simulation).
    Ocp(Vec<tandem_ocp::ocp::study::CaseReport>),
}

impl Plan {
    /// The duration of the plan `tandem solve` writes (s): the certified one, or with
    /// certification off the planner's own. None: no plan (infeasible), or an optimal-control
    /// sweep (its cases share the scenario's final time).
    pub fn duration(&self) -> Option<f64> {
        match self {
            Plan::SingleArm(p) => p.run.outcome.profile().map(|p| p.duration()),
            Plan::Coop(p) => p
                .certified
                .plan
                .profile()
                .map(|_| p.certified.plan.duration),
            Plan::Table(r) => solve::table_duration(r),
            Plan::Ocp(_) => None,
        }
    }

    /// What certification did (also when it is off: the planner's own duration and largest
    /// violation). None: no plan, or an optimal-control sweep.
    pub fn certification(&self) -> Option<&tandem_topp::certify::Certification> {
        match self {
            Plan::SingleArm(p) => p.certification.as_ref(),
            Plan::Coop(p) => p.certified.certification.as_ref(),
            Plan::Table(r) => r.certification.as_ref(),
            Plan::Ocp(_) => None,
        }
    }

    /// The dense check of the plan in time (the `check` of `tandem solve`'s JSON). None: no
    /// plan, or an optimal-control sweep (checked by simulation, in each case's report).
    pub fn check(&self) -> Option<&tandem_topp::checker::CheckReport> {
        match self {
            Plan::SingleArm(p) => p.report.as_ref(),
            Plan::Coop(p) => p.certified.report.as_ref(),
            Plan::Table(r) => r.check.as_ref(),
            Plan::Ocp(_) => None,
        }
    }

    /// Why `tandem solve` rejects the plan although the planner found it (exit 2, cause
    /// `plan_fails_check`): it exceeds a limit at its gridpoints. None: accepted, no plan, or
    /// an optimal-control sweep.
    pub fn rejection(&self) -> Option<String> {
        match self {
            Plan::SingleArm(p) => p.rejection(),
            Plan::Coop(p) => p.rejection(),
            Plan::Table(r) => r.check.as_ref().and_then(solve::gridpoint_failure),
            Plan::Ocp(_) => None,
        }
    }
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

    /// Plans as `tandem solve` does, at the default [`solve::PlanOptions`] (one run, the
    /// checker's default tolerance): [`Scenario::plan_with`].
    pub fn plan(&self) -> Result<Plan> {
        self.plan_with(&solve::PlanOptions::default())
    }

    /// Plans as `tandem solve` does with `options` (`--repeat`, `--tolerance`): the
    /// scenario's planner, its plan certified as the scenario's `certify` says and checked
    /// densely in time ([`arm::ArmScenario::solve`], [`coop::CoopScenario::solve`],
    /// [`table::TableScenario::solve`]; a single arm's compared planners are the program's to
    /// run). An optimal-control scenario solves its sweep, each case checked by simulation
    /// (`options` aside). A grid plan stalled on a stage is infeasible
    /// ([`plan::stalled_stage`]).
    pub fn plan_with(&self, options: &solve::PlanOptions) -> Result<Plan> {
        Ok(match self {
            Scenario::SingleArm(s) => Plan::SingleArm(Box::new(s.solve(options)?)),
            Scenario::Coop(s) => Plan::Coop(Box::new(s.solve(options)?)),
            Scenario::Table(s) => {
                Plan::Table(Box::new(s.solve(options, &tandem_table::no_progress)?))
            }
            Scenario::Ocp(s) => Plan::Ocp(
                s.task
                    .solve(&mut |_, _| {})
                    .map_err(|e| ScenarioError::input(format!("{}: {e}", s.name)))?,
            ),
        })
    }
}
