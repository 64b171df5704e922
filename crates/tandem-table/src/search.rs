//! Searching the split: the grid of constant splits (in parallel), a local refinement around
//! the best grid point, a split that varies along the path, the time-energy trade-off, and the
//! sharp-corner strategy over sharpness values.

use crate::Real;
use crate::corner::SharpCorner;
use crate::error::{Result, TableError, in_range};
use crate::split::{DeviceMotion, Split};
use crate::split_plan::{
    Plan, PlanSettings, SplitOutcome, SplitStatus, TimeOptimum, plan_motion, time_optimum,
};
use crate::system::RobotTable;
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use tandem_path::CartesianPath;
use tandem_topp::planners::dp::DpSettings;

/// What the search is doing, for progress reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Phase {
    /// The grid of constant splits.
    Grid,
    /// The local refinement around the best grid point.
    Refine,
    /// The split varying along the path.
    Varying,
    /// The time-energy trade-off.
    Pareto,
    /// The sharp-corner strategy over sharpness values.
    Corner,
}

/// A progress report: `done` of `total` plans of `phase` finished (`total` is an estimate for
/// the iterative phases, which may stop early).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Progress {
    /// The phase.
    pub phase: Phase,
    /// Plans finished in this phase.
    pub done: usize,
    /// Plans expected in this phase.
    pub total: usize,
}

/// A progress callback (called from worker threads; must be cheap).
pub type ProgressFn<'a> = &'a (dyn Fn(Progress) + Sync);

/// A callback that ignores the reports.
pub fn no_progress(_: Progress) {}

/// Values of `a` and `b` to try (each in [-10, 10], finite); every pair is one split.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SplitGrid {
    /// Values of `a`.
    pub a: Vec<Real>,
    /// Values of `b`.
    pub b: Vec<Real>,
}

impl SplitGrid {
    /// `n` uniform values from 0 to 1 for both fractions (`n >= 2`; the paper's grid is `n = 11`:
    /// 0, 0.1, ..., 1).
    pub fn uniform(n: usize) -> Self {
        let v: Vec<Real> = (0..n.max(2))
            .map(|k| k as Real / (n.max(2) - 1) as Real)
            .collect();
        Self { a: v.clone(), b: v }
    }

    /// The splits, `a` outer, `b` inner: `(a[i], b[j])` at index `i * b.len() + j`.
    pub fn pairs(&self) -> Vec<(Real, Real)> {
        self.a
            .iter()
            .flat_map(|&a| self.b.iter().map(move |&b| (a, b)))
            .collect()
    }

    /// Checks the values (finite, within [-10, 10], at least one of each).
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [("a", &self.a), ("b", &self.b)] {
            if v.is_empty() {
                return Err(TableError::BadValue {
                    what: format!("split.{name}"),
                    value: 0.0,
                    reason: "needs at least one value".into(),
                });
            }
            for (k, x) in v.iter().enumerate() {
                in_range(&format!("split.{name}[{k}]"), *x, -10.0, 10.0)?;
            }
        }
        Ok(())
    }
}

/// The result of the grid search.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GridSearch {
    /// One outcome per split, in [`SplitGrid::pairs`] order.
    pub splits: Vec<SplitOutcome>,
    /// Index of the split of least cost among the solved ones (None if none is solved).
    pub best: Option<usize>,
}

impl GridSearch {
    /// The best split's outcome.
    pub fn best(&self) -> Option<&SplitOutcome> {
        self.best.map(|i| &self.splits[i])
    }

    /// The outcome at `(a, b)` (to 1e-9), if it is on the grid.
    pub fn at(&self, a: Real, b: Real) -> Option<&SplitOutcome> {
        self.splits
            .iter()
            .find(|o| (o.a - a).abs() < 1e-9 && (o.b - b).abs() < 1e-9)
    }
}

/// Settings of the local refinement of a constant split (a compass search).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RefineSettings {
    /// First step (in `a` and `b`). Default 0.05 (half the paper's grid spacing).
    pub step: Real,
    /// Stop when the step falls below this. Default 0.005.
    pub min_step: Real,
    /// Fractions are kept in `[lower, upper]`. Default 0.
    pub lower: Real,
    /// See [`RefineSettings::lower`]. Default 1.
    pub upper: Real,
    /// Most rounds (each evaluates up to 8 neighbours in parallel). Default 40.
    pub max_rounds: usize,
}

impl Default for RefineSettings {
    fn default() -> Self {
        Self {
            step: 0.05,
            min_step: 0.005,
            lower: 0.0,
            upper: 1.0,
            max_rounds: 40,
        }
    }
}

/// The result of a refinement.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Refinement {
    /// The best split found (never worse than the start).
    pub best: SplitOutcome,
    /// Plans evaluated.
    pub evaluations: usize,
    /// Rounds run.
    pub rounds: usize,
}

/// Most knots of a varying split's spline: a round of the search plans up to `4 * knots`
/// splits, and finer splines than this only cost time.
pub const MAX_KNOTS: usize = 1000;

/// Settings of the varying-split optimization (a compass search over the knot values).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct VaryingSettings {
    /// Knots of each fraction's spline (uniform in `s`, 2 to [`MAX_KNOTS`]). Default 4 (a cubic).
    pub knots: usize,
    /// First step of the knot values. Default 0.1.
    pub step: Real,
    /// Stop when the step falls below this. Default 0.0125.
    pub min_step: Real,
    /// Knot values are kept in `[lower, upper]`. Default 0.
    pub lower: Real,
    /// See [`VaryingSettings::lower`]. Default 1.
    pub upper: Real,
    /// Most rounds (each evaluates up to `4 * knots` neighbours in parallel). Default 30.
    pub max_rounds: usize,
}

impl VaryingSettings {
    /// Checks the settings: 2 to [`MAX_KNOTS`] knots, a finite box `lower <= upper`, and
    /// `0 < min_step <= step`.
    pub fn validate(&self) -> Result<()> {
        check_box(self.lower, self.upper, self.step, self.min_step)?;
        if !(2..=MAX_KNOTS).contains(&self.knots) {
            return Err(TableError::BadValue {
                what: "split.varying.knots".into(),
                value: self.knots as Real,
                reason: format!(
                    "needs 2 to {MAX_KNOTS} knots (each search round plans up to 4 x knots splits)"
                ),
            });
        }
        Ok(())
    }
}

impl Default for VaryingSettings {
    fn default() -> Self {
        Self {
            knots: 4,
            step: 0.1,
            min_step: 0.0125,
            lower: 0.0,
            upper: 1.0,
            max_rounds: 30,
        }
    }
}

/// The result of the varying-split optimization.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VaryingOutcome {
    /// The split found (the constant start split, as knot values, if nothing better was).
    pub split: Split,
    /// Its outcome (`a`, `b` are the mean knot values).
    pub outcome: SplitOutcome,
    /// The constant split it started from.
    pub start: SplitOutcome,
    /// `1 - cost / start cost`: how much better than the constant split (>= 0).
    pub improvement: Real,
    /// Plans evaluated.
    pub evaluations: usize,
}

/// One point of the time-energy trade-off.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParetoEntry {
    /// `a2 / a1` (1/J per 1/s).
    pub energy_weight: Real,
    /// Travel time (s).
    pub duration: Option<Real>,
    /// Energy (J).
    pub energy: Option<Real>,
    /// The weight of the DP run whose profile this is (see
    /// `tandem_topp::planners::dp::solve_dp_pareto`).
    pub solved_with: Real,
}

/// One sharpness of the sharp-corner strategy (the paper's Tables III and IV).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CornerEntry {
    /// Sharpness `k` (1/m^2).
    pub sharpness: Real,
    /// Length of the robot's smoothed path (m; None if the clothoid pair does not fit).
    pub robot_length: Option<Real>,
    /// The table's travel along the tangent (m).
    pub table_travel: Option<Real>,
    /// Both devices: robot on the smoothed corner, table along the tangent (Table III).
    pub coordinated: SplitOutcome,
    /// The robot alone along its smoothed corner (Table IV).
    pub robot_alone: SplitOutcome,
}

/// A robot-and-table study: the system, the relative tool path (relative to the table, m, in
/// the robot's base frame) and the planner settings. Every method plans with [`plan_motion`].
#[derive(Clone, Debug)]
pub struct Study {
    /// The devices.
    pub system: RobotTable,
    /// The tool's path relative to the table.
    pub relative: Arc<dyn CartesianPath>,
    /// Planner settings.
    pub settings: PlanSettings,
}

impl Study {
    /// A study; the settings are checked.
    pub fn new(
        system: RobotTable,
        relative: Arc<dyn CartesianPath>,
        settings: PlanSettings,
    ) -> Result<Self> {
        settings.validate()?;
        Ok(Self {
            system,
            relative,
            settings,
        })
    }

    /// The same study with other DP weights or settings.
    pub fn with_dp(&self, dp: DpSettings) -> Self {
        Self {
            settings: PlanSettings {
                dp,
                ..self.settings.clone()
            },
            ..self.clone()
        }
    }

    /// The same study with other stages.
    pub fn with_stages(&self, stages: usize) -> Self {
        Self {
            settings: PlanSettings {
                stages,
                ..self.settings.clone()
            },
            ..self.clone()
        }
    }

    /// The devices' paths under `split`.
    pub fn motion(&self, split: &Split) -> Result<DeviceMotion> {
        DeviceMotion::split(self.relative.clone(), split)
    }

    /// Plans one split (all details).
    pub fn plan(&self, split: &Split) -> Result<Plan> {
        let motion = self.motion(split)?;
        plan_motion(&self.system, &motion, &self.settings, split.mean())
    }

    /// Plans one split (the summary). Bad input (fractions out of range) is an `Err`.
    pub fn evaluate(&self, split: &Split) -> Result<SplitOutcome> {
        Ok(self.plan(split)?.outcome)
    }

    /// The exact time optimum of a split on the same grid (RA, or NI with speed-dependent rows).
    pub fn time_optimum(&self, split: &Split) -> Result<TimeOptimum> {
        time_optimum(&self.system, &self.motion(split)?, self.settings.stages)
    }

    /// Evaluates every split of `grid` in parallel on all cores (rayon), reporting progress after
    /// each. Splits that cannot be planned get their status; the search goes on.
    pub fn search(&self, grid: &SplitGrid, progress: ProgressFn) -> Result<GridSearch> {
        grid.validate()?;
        let pairs = grid.pairs();
        let done = AtomicUsize::new(0);
        let total = pairs.len();
        let splits: Vec<SplitOutcome> = pairs
            .par_iter()
            .map(|&(a, b)| {
                let r = self.evaluate(&Split::constant(a, b));
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(Progress {
                    phase: Phase::Grid,
                    done: d,
                    total,
                });
                r
            })
            .collect::<Result<_>>()?;
        let best = best_index(&splits);
        Ok(GridSearch { splits, best })
    }

    /// Refines a constant split by a compass search from `start` (usually the best grid point):
    /// the 8 neighbours at `+-step` in `a`, `b` and both are planned in parallel; the best one
    /// that lowers the cost becomes the centre, else the step halves; until the step is below
    /// `min_step`. Never returns a split worse than `start`.
    pub fn refine(
        &self,
        start: &SplitOutcome,
        settings: &RefineSettings,
        progress: ProgressFn,
    ) -> Result<Refinement> {
        check_box(
            settings.lower,
            settings.upper,
            settings.step,
            settings.min_step,
        )?;
        let mut best = start.clone();
        let mut step = settings.step;
        let (mut evaluations, mut rounds) = (0, 0);
        let expected = 8 * (((settings.step / settings.min_step).log2().ceil() as usize) + 2);
        while step >= settings.min_step && rounds < settings.max_rounds {
            rounds += 1;
            let clip = |v: Real| v.clamp(settings.lower, settings.upper);
            let mut cand: Vec<(Real, Real)> = Vec::with_capacity(8);
            for (da, db) in [
                (1.0, 0.0),
                (-1.0, 0.0),
                (0.0, 1.0),
                (0.0, -1.0),
                (1.0, 1.0),
                (-1.0, -1.0),
                (1.0, -1.0),
                (-1.0, 1.0),
            ] {
                let c = (
                    round12(clip(best.a + da * step)),
                    round12(clip(best.b + db * step)),
                );
                let same =
                    |p: &(Real, Real)| (p.0 - c.0).abs() < 1e-12 && (p.1 - c.1).abs() < 1e-12;
                if !same(&(best.a, best.b)) && !cand.iter().any(same) {
                    cand.push(c);
                }
            }
            let outcomes: Vec<SplitOutcome> = cand
                .par_iter()
                .map(|&(a, b)| self.evaluate(&Split::constant(a, b)))
                .collect::<Result<_>>()?;
            evaluations += outcomes.len();
            progress(Progress {
                phase: Phase::Refine,
                done: evaluations,
                total: expected.max(evaluations),
            });
            match outcomes
                .into_iter()
                .filter(|o| o.is_solved() && o.cost_or_inf() < best.cost_or_inf())
                .min_by(|x, y| x.cost_or_inf().total_cmp(&y.cost_or_inf()))
            {
                Some(o) => best = o,
                None => step *= 0.5,
            }
        }
        Ok(Refinement {
            best,
            evaluations,
            rounds,
        })
    }

    /// Optimizes a split that varies along the path: `a(s)` and `b(s)` are splines through
    /// `settings.knots` values each ([`Split::Varying`]), found by a compass search over the
    /// `2 * knots` values from the constant split `start` (all knots at `start.a`, `start.b`):
    /// each round plans the `+-step` neighbours of every value in parallel and moves to the best
    /// one that lowers the cost, else halves the step. The result is never worse than `start`
    /// (it is `start` itself if nothing better is found).
    pub fn optimize_varying(
        &self,
        start: &SplitOutcome,
        settings: &VaryingSettings,
        progress: ProgressFn,
    ) -> Result<VaryingOutcome> {
        settings.validate()?;
        if !start.is_solved() {
            return Err(TableError::BadValue {
                what: "varying split start".into(),
                value: start.a,
                reason: "the constant split to start from is not solved".into(),
            });
        }
        let k = settings.knots;
        let mut x: Vec<Real> = [vec![start.a; k], vec![start.b; k]].concat();
        let mut best: Option<(Split, SplitOutcome)> = None;
        let mut best_cost = start.cost_or_inf();
        let mut step = settings.step;
        let (mut evaluations, mut rounds) = (0, 0);
        let expected = 4 * k * (((settings.step / settings.min_step).log2().ceil() as usize) + 3);
        let to_split = |x: &[Real]| Split::Varying {
            a: x[..k].to_vec(),
            b: x[k..].to_vec(),
        };
        while step >= settings.min_step && rounds < settings.max_rounds {
            rounds += 1;
            let mut cand: Vec<Vec<Real>> = Vec::with_capacity(4 * k);
            for i in 0..2 * k {
                for sign in [1.0, -1.0] {
                    let v = round12((x[i] + sign * step).clamp(settings.lower, settings.upper));
                    if (v - x[i]).abs() > 1e-12 {
                        let mut c = x.clone();
                        c[i] = v;
                        cand.push(c);
                    }
                }
            }
            let outcomes: Vec<SplitOutcome> = cand
                .par_iter()
                .map(|c| self.evaluate(&to_split(c)))
                .collect::<Result<_>>()?;
            evaluations += outcomes.len();
            progress(Progress {
                phase: Phase::Varying,
                done: evaluations,
                total: expected.max(evaluations),
            });
            let pick = outcomes
                .iter()
                .enumerate()
                .filter(|(_, o)| o.is_solved() && o.cost_or_inf() < best_cost)
                .min_by(|p, q| p.1.cost_or_inf().total_cmp(&q.1.cost_or_inf()))
                .map(|(i, _)| i);
            match pick {
                Some(i) => {
                    x = cand[i].clone();
                    best_cost = outcomes[i].cost_or_inf();
                    best = Some((to_split(&x), outcomes[i].clone()));
                }
                None => step *= 0.5,
            }
        }
        let (split, outcome) = best.unwrap_or_else(|| {
            (
                Split::Varying {
                    a: vec![start.a; k],
                    b: vec![start.b; k],
                },
                start.clone(),
            )
        });
        let improvement = 1.0 - outcome.cost_or_inf() / start.cost_or_inf();
        Ok(VaryingOutcome {
            split,
            outcome,
            start: start.clone(),
            improvement,
            evaluations,
        })
    }

    /// The time-energy trade-off at `split`: one DP per `a2` of `energy_weights` (with this
    /// study's `a1`), each point taking the best of all runs' profiles for its weights
    /// (`tandem_topp::planners::dp::solve_dp_pareto`): as `a2 / a1` grows, the time does not
    /// fall and the energy does not rise.
    pub fn pareto(
        &self,
        split: &Split,
        energy_weights: &[Real],
        progress: ProgressFn,
    ) -> Result<Vec<ParetoEntry>> {
        for (i, w) in energy_weights.iter().enumerate() {
            if !(w.is_finite() && *w >= 0.0) {
                return Err(TableError::BadValue {
                    what: format!("split.pareto[{i}]"),
                    value: *w,
                    reason: "energy weights must be finite and >= 0".into(),
                });
            }
        }
        let motion = self.motion(split)?;
        let grid = crate::split_plan::motion_grid(&motion, self.settings.stages)?;
        let Ok(sp) = self.system.problem(&motion, grid.points())? else {
            return Ok(energy_weights
                .iter()
                .map(|&w| ParetoEntry {
                    energy_weight: w,
                    duration: None,
                    energy: None,
                    solved_with: w,
                })
                .collect());
        };
        let dp = DpSettings {
            torques: sp.torques.clone(),
            ..self.settings.dp.clone()
        };
        let points =
            tandem_topp::planners::dp::solve_dp_pareto(&sp.problem, &grid, &dp, energy_weights)?;
        progress(Progress {
            phase: Phase::Pareto,
            done: points.len(),
            total: energy_weights.len(),
        });
        Ok(points
            .into_iter()
            .map(|p| {
                let solved = p.result.outcome.profile().is_some();
                ParetoEntry {
                    energy_weight: p.energy_weight,
                    duration: solved.then_some(p.result.time),
                    energy: if solved { p.result.energy } else { None },
                    solved_with: p.solved_with,
                }
            })
            .collect())
    }

    /// The sharp-corner strategy on the relative corner `vertices` for each sharpness (in
    /// parallel): the coordinated motion and the robot alone along its smoothed corner.
    pub fn sharp_corner(
        &self,
        vertices: [Vector3<Real>; 3],
        sharpness: &[Real],
        progress: ProgressFn,
    ) -> Result<Vec<CornerEntry>> {
        let done = AtomicUsize::new(0);
        let total = sharpness.len();
        for (i, k) in sharpness.iter().enumerate() {
            if !(k.is_finite() && *k > 0.0) {
                return Err(TableError::BadValue {
                    what: format!("split.sharpness[{i}]"),
                    value: *k,
                    reason: "must be finite and positive (1/m^2)".into(),
                });
            }
        }
        sharpness
            .par_iter()
            .map(|&k| {
                let entry = match SharpCorner::new(vertices, k) {
                    Ok(corner) => {
                        let corner = Arc::new(corner);
                        let both = DeviceMotion::sharp_corner(&corner);
                        let alone = DeviceMotion::robot_alone(corner.robot_path());
                        CornerEntry {
                            sharpness: k,
                            robot_length: Some(corner.robot_length()),
                            table_travel: Some(corner.table_travel()),
                            coordinated: plan_motion(
                                &self.system,
                                &both,
                                &self.settings,
                                (Real::NAN, Real::NAN),
                            )?
                            .outcome,
                            robot_alone: plan_motion(
                                &self.system,
                                &alone,
                                &self.settings,
                                (1.0, 1.0),
                            )?
                            .outcome,
                        }
                    }
                    // A clothoid pair that does not fit on the legs: reported, not fatal.
                    Err(TableError::Path(e @ tandem_path::PathError::BlendTooLarge { .. })) => {
                        let failed = SplitOutcome {
                            a: Real::NAN,
                            b: Real::NAN,
                            status: SplitStatus::Infeasible,
                            duration: None,
                            energy: None,
                            cost: None,
                            message: Some(format!("the clothoid pair does not fit: {e}")),
                        };
                        CornerEntry {
                            sharpness: k,
                            robot_length: None,
                            table_travel: None,
                            coordinated: failed.clone(),
                            robot_alone: failed,
                        }
                    }
                    Err(e) => return Err(e),
                };
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(Progress {
                    phase: Phase::Corner,
                    done: d,
                    total,
                });
                Ok(entry)
            })
            .collect()
    }
}

/// Index of the solved outcome of least cost (first one on ties).
pub fn best_index(splits: &[SplitOutcome]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, o) in splits.iter().enumerate() {
        if o.status != SplitStatus::Solved {
            continue;
        }
        if best.is_none_or(|j| o.cost_or_inf() < splits[j].cost_or_inf()) {
            best = Some(i);
        }
    }
    best
}

/// `v` rounded to 12 decimals (search steps are binary fractions of decimal steps: this keeps
/// 0.1 + 0.05 at 0.15 in reports).
fn round12(v: Real) -> Real {
    (v * 1e12).round() / 1e12
}

fn check_box(lower: Real, upper: Real, step: Real, min_step: Real) -> Result<()> {
    if !(lower.is_finite() && upper.is_finite() && lower <= upper) {
        return Err(TableError::BadValue {
            what: "split bounds (lower)".into(),
            value: lower,
            reason: format!("must be finite and at most the upper bound {upper}"),
        });
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(TableError::BadValue {
            what: "step".into(),
            value: step,
            reason: "must be finite and positive".into(),
        });
    }
    if !(min_step.is_finite() && min_step > 0.0 && min_step <= step) {
        return Err(TableError::BadValue {
            what: "min_step".into(),
            value: min_step,
            reason: format!("must be positive and at most the step {step}"),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_pairs_are_a_outer_b_inner() {
        let g = SplitGrid::uniform(11);
        let p = g.pairs();
        assert_eq!(p.len(), 121);
        assert_eq!(p[3 * 11 + 7], (3.0 / 10.0, 7.0 / 10.0));
        assert!(g.validate().is_ok());
        assert!(
            SplitGrid {
                a: vec![],
                b: vec![0.0]
            }
            .validate()
            .is_err()
        );
    }

    #[test]
    fn best_index_skips_unsolved_splits() {
        let o = |cost: Option<Real>, status| SplitOutcome {
            a: 0.0,
            b: 0.0,
            status,
            duration: cost,
            energy: None,
            cost,
            message: None,
        };
        let v = vec![
            o(None, SplitStatus::Infeasible),
            o(Some(2.0), SplitStatus::Solved),
            o(Some(1.0), SplitStatus::Solved),
            o(None, SplitStatus::Error),
        ];
        assert_eq!(best_index(&v), Some(2));
        assert_eq!(best_index(&v[..1]), None);
    }
}
