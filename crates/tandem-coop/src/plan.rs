//! One entry point for every cooperative method: [`plan`].

use crate::Real;
use crate::error::{CoopError, Result};
use crate::grid::CoopGrid;
use crate::oracle::{Bounder, Engine, PointBounds, check_engine};
use crate::phase::CoopModel;
use crate::ra::{RaSettings, solve_ra_bounds, solve_ra_lp};
use crate::shares::OldAlgorithm;
use crate::system::CoopSystem;
use std::time::Instant;
use tandem_topp::planners::ni::{ArcKind, NiCurve, NiSettings, solve_ni_model};
use tandem_topp::{Binding, Grid, Method, Outcome, Profile};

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
    /// NI settings (tandem-topp's; `min_substeps` and `max_step` are set from
    /// `ni_refinement`).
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
        return plan_ni(sys, method, engine, &grid, settings);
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

/// The NI methods: tandem-topp's phase-plane integration over the system's [`CoopModel`], with
/// `settings.ni_refinement` integration steps per output stage.
fn plan_ni(
    sys: &CoopSystem,
    method: CoopMethod,
    engine: Engine,
    grid: &Grid,
    settings: &PlanSettings,
) -> Result<CoopPlan> {
    let mut ni = settings.ni;
    ni.min_substeps = settings.ni_refinement.max(1);
    ni.max_step = 1.0;
    let t0 = Instant::now();
    let mut model = CoopModel::new(sys, engine, settings.ra.lp)?;
    let out =
        solve_ni_model(&mut model, grid, &ni).map_err(|e| CoopError::Unsupported(e.to_string()))?;
    let solve_seconds = t0.elapsed().as_secs_f64();
    let (duration, gridpoint_u, fine) = match (&out.outcome, &out.curve) {
        (Outcome::Solved(_), Some(curve)) => {
            let gu = curve
                .gridpoints
                .iter()
                .map(|&k| node_u(&mut model, curve, k))
                .collect::<Result<Vec<Real>>>()?;
            let m = curve.arcs.len();
            let fine = Profile {
                method: Method::Ni,
                grid: curve.s.clone(),
                x: curve.x.clone(),
                u: (0..m)
                    .map(|k| (curve.x[k + 1] - curve.x[k]) / (2.0 * (curve.s[k + 1] - curve.s[k])))
                    .collect(),
                switch_points: out
                    .outcome
                    .profile()
                    .map(|p| p.switch_points.clone())
                    .unwrap_or_default(),
                binding: vec![Binding::None; m],
                controllable_sets: Vec::new(),
            };
            (curve.duration(), gu, Some(fine))
        }
        _ => (Real::INFINITY, Vec::new(), None),
    };
    Ok(CoopPlan {
        method,
        engine,
        outcome: out.outcome,
        duration,
        gridpoint_u,
        fine,
        rows_seconds: 0.0,
        solve_seconds,
        evaluations: model.evaluations(),
    })
}

/// The path acceleration the integrated curve uses at integration point `k`: the largest
/// admissible on acceleration arcs, the smallest on deceleration arcs (and into the end), the
/// step's own on the limit curves (within the admissible interval).
fn node_u(model: &mut CoopModel<'_>, curve: &NiCurve, k: usize) -> Result<Real> {
    let m = curve.arcs.len();
    let step = k.min(m - 1);
    let chord = (curve.x[step + 1] - curve.x[step]) / (2.0 * (curve.s[step + 1] - curve.s[step]));
    let p = model.point(curve.s[k])?;
    Ok(match p.u_bounds(curve.x[k].max(0.0))? {
        PointBounds::Admissible { lo, hi, .. } => match curve.arcs[step] {
            ArcKind::Accel if k < m => hi,
            ArcKind::Decel | ArcKind::End | ArcKind::Corner => lo,
            _ => chord.clamp(lo, hi),
        },
        PointBounds::Inadmissible { .. } => chord,
    })
}
