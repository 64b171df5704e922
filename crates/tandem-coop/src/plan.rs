//! One entry point for every cooperative method: [`plan`].

use crate::Real;
use crate::error::{CoopError, Result};
use crate::grid::CoopGrid;
use crate::ni::{NiSettings, integrate};
use crate::oracle::{Bounder, CoopOracle, Engine, check_engine};
use crate::ra::{RaSettings, solve_ra_bounds, solve_ra_lp};
use crate::shares::OldAlgorithm;
use crate::system::CoopSystem;
use std::time::Instant;
use tandem_topp::{Grid, Outcome, Profile};

/// The cooperative planners.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum CoopMethod {
    /// LPP by phase-plane integration (the paper's way).
    #[serde(rename = "lpp-ni")]
    LppNi,
    /// LPP by reachability analysis with the forces as stage variables.
    #[serde(rename = "lpp-ra")]
    LppRa,
    /// Optimal load distribution on the grid (reachability with the OLD bounds).
    #[serde(rename = "old")]
    Old,
    /// Optimal load distribution by phase-plane integration.
    #[serde(rename = "old-ni")]
    OldNi,
}

impl CoopMethod {
    /// The method's name (`"lpp-ni"`, `"lpp-ra"`, `"old"`, `"old-ni"`).
    pub fn name(self) -> &'static str {
        match self {
            CoopMethod::LppNi => "lpp-ni",
            CoopMethod::LppRa => "lpp-ra",
            CoopMethod::Old => "old",
            CoopMethod::OldNi => "old-ni",
        }
    }

    /// Parses a method name.
    pub fn parse(name: &str) -> Result<Self> {
        Ok(match name {
            "lpp-ni" => CoopMethod::LppNi,
            "lpp-ra" => CoopMethod::LppRa,
            "old" => CoopMethod::Old,
            "old-ni" => CoopMethod::OldNi,
            other => {
                return Err(CoopError::BadValue {
                    what: format!("method '{other}'"),
                    value: Real::NAN,
                    reason: "expected lpp-ni, lpp-ra, old or old-ni".into(),
                });
            }
        })
    }

    /// Whether the method integrates in the phase plane.
    pub fn is_ni(self) -> bool {
        matches!(self, CoopMethod::LppNi | CoopMethod::OldNi)
    }

    /// Whether the method is OLD.
    pub fn is_old(self) -> bool {
        matches!(self, CoopMethod::Old | CoopMethod::OldNi)
    }
}

/// Settings of [`plan`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanSettings {
    /// Number of uniform stages of the output grid (and of the RA grid). Default 100.
    pub stages: usize,
    /// Integration steps per output stage for the NI methods. Default 10.
    pub ni_refinement: usize,
    /// NI settings (its `steps` is set from `stages * ni_refinement`).
    pub ni: NiSettings,
    /// RA settings.
    pub ra: RaSettings,
    /// OLD's line search for two arms.
    pub old_algorithm: OldAlgorithm,
}

impl Default for PlanSettings {
    fn default() -> Self {
        Self {
            stages: 100,
            ni_refinement: 10,
            ni: NiSettings::default(),
            ra: RaSettings::default(),
            old_algorithm: OldAlgorithm::CandidatePoints,
        }
    }
}

/// A plan: the outcome on the output grid and how long it took.
#[derive(Clone, Debug)]
pub struct CoopPlan {
    /// The method.
    pub method: CoopMethod,
    /// The engine of the admissible accelerations.
    pub engine: Engine,
    /// The profile on the output grid (`stages` uniform stages), or where it failed.
    pub outcome: Outcome,
    /// Traversal time (s): for NI from the integration nodes, for RA from the grid.
    pub duration: Real,
    /// Path acceleration at each output gridpoint that the limits were planned for: RA's stage
    /// value (the last gridpoint repeats the last stage's), NI's instantaneous value.
    pub gridpoint_u: Vec<Real>,
    /// NI only: the profile on the integration nodes.
    pub fine: Option<Profile>,
    /// Time to evaluate the rows (dynamics) on the grid (s; 0 for NI, which evaluates as it goes).
    pub rows_seconds: Real,
    /// Time of the planner proper (s).
    pub solve_seconds: Real,
    /// Number of admissible-interval evaluations.
    pub evaluations: usize,
}

impl CoopPlan {
    /// The profile, if solved.
    pub fn profile(&self) -> Option<&Profile> {
        self.outcome.profile()
    }
}

/// The engine a method uses on `sys`.
pub fn engine_for(sys: &CoopSystem, method: CoopMethod, settings: &PlanSettings) -> Engine {
    match method {
        CoopMethod::LppNi | CoopMethod::LppRa => {
            if sys.forces.is_shares() {
                Engine::Simplex
            } else {
                Engine::Lp
            }
        }
        CoopMethod::Old | CoopMethod::OldNi => {
            if sys.n_arms() == 2 {
                Engine::LineSearch(settings.old_algorithm)
            } else {
                Engine::Simplex
            }
        }
    }
}

/// Plans `sys` with `method`.
pub fn plan(sys: &CoopSystem, method: CoopMethod, settings: &PlanSettings) -> Result<CoopPlan> {
    let engine = engine_for(sys, method, settings);
    plan_with(sys, method, engine, settings)
}

/// Plans `sys` with `method` and an explicit engine (e.g. OLD's minimum-curve line search, or
/// the simplex engine for two arms).
pub fn plan_with(
    sys: &CoopSystem,
    method: CoopMethod,
    engine: Engine,
    settings: &PlanSettings,
) -> Result<CoopPlan> {
    let shares = check_engine(sys, engine)?;
    let stages = settings.stages.max(1);
    let grid = Grid::uniform((0.0, 1.0), stages)?;
    if method.is_ni() {
        let refine = settings.ni_refinement.max(1);
        let mut ni = settings.ni;
        ni.steps = stages * refine;
        let t0 = Instant::now();
        let mut oracle = CoopOracle::new(sys, engine)?;
        let out = integrate(&mut oracle, &ni)?;
        let solve_seconds = t0.elapsed().as_secs_f64();
        let evaluations = oracle.bounder.evaluations;
        let (outcome, duration, gridpoint_u, fine) = match out.outcome {
            Outcome::Solved(p) => {
                let duration = p.duration();
                let x: Vec<Real> = (0..=stages).map(|i| p.x[i * refine]).collect();
                let gu: Vec<Real> = (0..=stages).map(|i| out.node_u[i * refine]).collect();
                let u = (0..stages)
                    .map(|i| (x[i + 1] - x[i]) / (2.0 * grid.delta(i)))
                    .collect();
                let binding = (0..stages).map(|i| p.binding[i * refine]).collect();
                let coarse = Profile {
                    method: p.method,
                    grid: grid.points().to_vec(),
                    x,
                    u,
                    switch_points: p.switch_points.clone(),
                    binding,
                    controllable_sets: Vec::new(),
                };
                (Outcome::Solved(coarse), duration, gu, Some(p))
            }
            o => (o, Real::INFINITY, Vec::new(), None),
        };
        return Ok(CoopPlan {
            method,
            engine,
            outcome,
            duration,
            gridpoint_u,
            fine,
            rows_seconds: 0.0,
            solve_seconds,
            evaluations,
        });
    }
    let t0 = Instant::now();
    let g = CoopGrid::build(sys, &grid, shares)?;
    let rows_seconds = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let mut evaluations = 0;
    let out = match engine {
        Engine::Lp => solve_ra_lp(sys, &g, &settings.ra)?,
        _ => {
            let mut b = Bounder::new(engine, sys.n_arms());
            let o = solve_ra_bounds(sys, &g, &mut b, &settings.ra)?;
            evaluations = b.evaluations;
            o
        }
    };
    let solve_seconds = t1.elapsed().as_secs_f64();
    let (duration, gridpoint_u) = match &out.outcome {
        Outcome::Solved(p) => {
            let mut gu = p.u.clone();
            gu.push(p.u.last().copied().unwrap_or(0.0));
            (p.duration(), gu)
        }
        Outcome::Infeasible(_) => (Real::INFINITY, Vec::new()),
    };
    Ok(CoopPlan {
        method,
        engine,
        outcome: out.outcome,
        duration,
        gridpoint_u,
        fine: None,
        rows_seconds,
        solve_seconds,
        evaluations,
    })
}
