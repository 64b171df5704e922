//! The DP planner against RA and against an exact bound of the discretized problem, its
//! time-energy trade-off, its energy bookkeeping (checked with RNEA), speed-dependent torque
//! limits, boundary speeds, corners, infeasible problems and bad settings.
//!
//! The reference for the time optimum. RA's greedy forward pass (RA's default, without its
//! exact refinement) is the exact optimum of the discretized problem only
//! when the largest `x_(i+1)` reachable from `x_i` grows with `x_i` on
//! every stage; on coarse grids (and at some points of fine ones) it does not, RA commits to
//! the top of a controllable set from which the next stage must slow down, and a DP profile
//! can be faster than RA's while satisfying every row (checked independently here). So the
//! tests hold DP to a bound that is exact for every grid: `x_bar_i`, the largest `x_i` over
//! all feasible profiles (the top of the set reachable from the start within RA's controllable
//! sets, by 2-variable LPs written here), gives `T_bound = sum 2 Delta / (sqrt(x_bar_i) +
//! sqrt(x_bar_(i+1))) <= T` of every feasible profile. Where `T_RA = T_bound` (to 1e-6), RA is
//! certified optimal and DP must not beat it; everywhere `T_DP >= T_bound`.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::sync::Arc;
use tandem_fixtures::fixture;
use tandem_lp::{Lp2Settings, Lp2Status, Row2, solve_lp2};
use tandem_model::sample::{RandomChainOptions, SplitMix64, random_chain};
use tandem_model::{Model, rnea};
use tandem_path::{CubicSpline, Path, PiecewisePolynomial, uniform_knots};
use tandem_topp::constraints::{JointAcceleration, JointTorque, JointVelocity, TorqueOptions};
use tandem_topp::planners::dp::{
    DpResult, DpSettings, DriveRows, EnergyMeasure, TorqueSource, solve_dp, solve_dp_pareto,
};
use tandem_topp::planners::{RaSettings, solve_ra};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::sample::{RandomProblemOptions, random_problem};
use tandem_topp::{
    Binding, Discretization, Evaluator, Grid, GridRows, Method, Outcome, PointRows, Problem,
    Profile, ToppError,
};

/// Relative slack of "DP never below the bound" (the transition test's tolerance is 1e-9 in u).
const FLOOR_TOLERANCE: f64 = 1e-7;
/// RA counts as certified optimal when `T_RA <= T_bound (1 + CERTIFIED)`.
const CERTIFIED: f64 = 1e-5;
/// Default settings: DP within this fraction of RA (or better).
const DEFAULT_GAP: f64 = 1e-3;
/// Fine settings (51 levels, tolerance 1e-7): DP within this of RA where RA is certified.
const FINE_GAP: f64 = 2e-5;

fn cases() -> u64 {
    tandem_fixtures::random_cases(6)
}

fn fixture_problem(name: &str) -> Problem {
    load_problem_file(fixture(&format!("topp/problems/{name}.json")))
        .unwrap()
        .problem
}

fn random(seed: u64) -> Problem {
    random_problem(seed, &RandomProblemOptions::mixed(seed)).unwrap()
}

fn fine() -> DpSettings {
    DpSettings {
        levels: 51,
        tolerance: 1e-7,
        ..DpSettings::default()
    }
}

fn solved(r: &DpResult) -> &Profile {
    match &r.outcome {
        Outcome::Solved(p) => p,
        Outcome::Infeasible(inf) => panic!("DP infeasible: {inf:?}"),
    }
}

/// Worst violation of the discretized problem by `p`, relative to the admissible interval's
/// scale: every row at `s_i` with `(u_i, x_i)` through the oracle (speed-dependent rows exact),
/// interpolated rows at `s_(i+1)` (left limits) with `(u_i, x_(i+1))`, first-order bounds.
/// Independent of the DP's own tables. Panics where the oracle finds no admissible `u` at all.
fn violation(problem: &Problem, p: &Profile) -> f64 {
    let mut ev = Evaluator::new(problem).unwrap();
    let mut interp = problem.clone();
    interp
        .constraints
        .retain(|c| c.discretization() == Discretization::Interpolation);
    let mut ev_end = Evaluator::new(&interp).unwrap();
    let (mut start, mut end) = (PointRows::default(), PointRows::default());
    let mut worst: f64 = 0.0;
    let mut check = |rows: &PointRows, x: f64, u: f64, what: &str| {
        let b = rows
            .u_bounds(x)
            .unwrap_or_else(|e| panic!("{what}: x = {x} inadmissible: {e:?}"));
        let scale = b.lo.abs().max(b.hi.abs()).max(1.0);
        worst = worst.max((u - b.hi) / scale).max((b.lo - u) / scale);
    };
    for i in 0..p.u.len() {
        ev.eval_point(p.grid[i], &mut start).unwrap();
        check(&start, p.x[i], p.u[i], &format!("gridpoint {i} (start)"));
        if !interp.constraints.is_empty() {
            ev_end.eval_point_left(p.grid[i + 1], &mut end).unwrap();
            check(
                &end,
                p.x[i + 1],
                p.u[i],
                &format!("gridpoint {} (end)", i + 1),
            );
        }
    }
    worst
}

/// `x_bar_i`: the largest `x_i` of any feasible profile (see the file docs).
fn upper_envelope(problem: &Problem, grid: &Grid) -> Vec<f64> {
    let rows = GridRows::build(problem, grid).unwrap();
    let ra = solve_ra(problem, grid, &RaSettings::default()).unwrap();
    let k: Vec<[f64; 2]> = ra.controllable_sets.iter().map(|k| k.unwrap()).collect();
    let n = grid.stages();
    let x0 = problem.sd_start * problem.sd_start;
    let mut reach = [x0, x0];
    let mut out = Vec::with_capacity(n + 1);
    let settings = Lp2Settings::default();
    for i in 0..=n {
        let lo = reach[0].max(k[i][0]);
        let hi = reach[1].min(k[i][1]);
        assert!(lo <= hi * (1.0 + 1e-9) + 1e-12, "empty set at {i}");
        out.push(hi);
        if i == n {
            break;
        }
        let d = grid.delta(i);
        let mut lp = Vec::new();
        for kk in 0..rows.m {
            let r = rows.row(i, kk);
            lp.push(Row2::new([r.a, r.b], r.lo - r.c, r.hi - r.c));
            if rows.interpolated[kk] {
                let r = rows.row_from_left(i + 1, kk);
                lp.push(Row2::new(
                    [r.a + 2.0 * d * r.b, r.b],
                    r.lo - r.c,
                    r.hi - r.c,
                ));
            }
        }
        lp.push(Row2::new(
            [2.0 * d, 1.0],
            k[i + 1][0].max(rows.x_lo[i + 1]),
            k[i + 1][1].min(rows.x_hi[i + 1]),
        ));
        let bounds = [[f64::NEG_INFINITY, f64::INFINITY], [lo, hi.max(lo)]];
        let mx = solve_lp2([-2.0 * d, -1.0], &lp, bounds, &settings).unwrap();
        let mn = solve_lp2([2.0 * d, 1.0], &lp, bounds, &settings).unwrap();
        assert_eq!(
            (mx.status, mn.status),
            (Lp2Status::Optimal, Lp2Status::Optimal)
        );
        reach = [
            (mn.y[1] + 2.0 * d * mn.y[0]).max(0.0),
            mx.y[1] + 2.0 * d * mx.y[0],
        ];
    }
    out
}

fn duration_of(grid: &Grid, x: &[f64]) -> f64 {
    (0..grid.stages())
        .map(|i| 2.0 * grid.delta(i) / (x[i].max(0.0).sqrt() + x[i + 1].max(0.0).sqrt()))
        .sum()
}

fn t_ra(problem: &Problem, grid: &Grid) -> f64 {
    solve_ra(problem, grid, &RaSettings::default())
        .unwrap()
        .outcome
        .profile()
        .unwrap()
        .duration()
}

#[test]
fn time_optimal_dp_is_bounded_by_the_discrete_optimum_and_matches_ra_where_ra_is_optimal() {
    let mut problems: Vec<(String, Problem, Vec<usize>)> = Vec::new();
    for name in ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"] {
        problems.push((name.into(), fixture_problem(name), vec![30, 100, 1000]));
    }
    for seed in 0..cases() {
        problems.push((
            format!("random seed {seed}"),
            random(seed),
            vec![30, 200, 1000],
        ));
    }
    eprintln!(
        "relative to T_bound: RA, DP first pass, DP default, DP fine (51 levels, tol 1e-7); certified = RA optimal"
    );
    let (mut certified, mut ra_beaten) = (0, 0);
    for (name, problem, ns) in &problems {
        for &n in ns {
            let grid = Grid::uniform(problem.path.domain(), n).unwrap();
            let t_bound = duration_of(&grid, &upper_envelope(problem, &grid));
            let ra = t_ra(problem, &grid);
            let first = solve_dp(
                problem,
                &grid,
                &DpSettings {
                    max_refinements: 0,
                    ..DpSettings::default()
                },
            )
            .unwrap();
            let default = solve_dp(problem, &grid, &DpSettings::default()).unwrap();
            let fine = solve_dp(problem, &grid, &fine()).unwrap();
            let rel = |t: f64| (t - t_bound) / t_bound;
            let is_certified = ra <= t_bound * (1.0 + CERTIFIED);
            eprintln!(
                "{name:>20} N={n:<5} T_bound {t_bound:.6} s | RA {:+.2e} | DP {:+.2e} {:+.2e} ({} passes) {:+.2e} ({} passes){}",
                rel(ra),
                rel(first.time),
                rel(default.time),
                default.passes.len(),
                rel(fine.time),
                fine.passes.len(),
                if is_certified {
                    "  certified"
                } else if fine.time < ra {
                    "  DP faster than RA"
                } else {
                    ""
                }
            );
            for (what, r) in [("first", &first), ("default", &default), ("fine", &fine)] {
                let p = solved(r);
                assert_eq!(p.x[0], problem.sd_start * problem.sd_start);
                assert_eq!(p.x[n], problem.sd_end * problem.sd_end);
                let v = violation(problem, p);
                assert!(v < 1e-8, "{name} N={n} {what}: violation {v:e}");
                assert!((r.time - p.duration()).abs() <= 1e-12 * r.time);
                assert!(
                    r.time >= t_bound * (1.0 - FLOOR_TOLERANCE),
                    "{name} N={n} {what}: T_DP {} below the bound {t_bound}",
                    r.time
                );
                let costs: Vec<f64> = r.passes.iter().map(|p| p.cost).collect();
                assert!(
                    costs.windows(2).all(|w| w[1] <= w[0]),
                    "{name} N={n} {what}: a refinement raised the cost: {costs:?}"
                );
            }
            assert!(
                default.time <= ra * (1.0 + DEFAULT_GAP),
                "{name} N={n}: DP {} vs RA {ra}",
                default.time
            );
            if is_certified {
                certified += 1;
                // DP cannot beat a certified RA by more than RA's own distance from the bound.
                assert!(default.time >= ra * (1.0 - CERTIFIED - FLOOR_TOLERANCE));
                assert!(fine.time >= ra * (1.0 - CERTIFIED - FLOOR_TOLERANCE));
                assert!(
                    fine.time <= ra * (1.0 + FINE_GAP),
                    "{name} N={n}: fine DP {} vs certified RA {ra}",
                    fine.time
                );
            } else if fine.time < ra {
                ra_beaten += 1;
            }
        }
    }
    eprintln!("RA certified optimal in {certified} cases; DP faster than RA in {ra_beaten}");
    assert!(
        certified >= 2,
        "too few certified cases to test convergence"
    );
}

#[test]
fn the_gap_to_ra_shrinks_with_levels_and_refinement() {
    // Cases where RA is certified optimal (T_RA = T_bound to 1e-6): the gap is DP's own error.
    let mut checked = 0;
    let mut candidates: Vec<(String, Problem)> =
        vec![("a_panda_va".into(), fixture_problem("a_panda_va"))];
    for seed in 0..cases() {
        candidates.push((format!("random seed {seed}"), random(seed)));
    }
    for (name, problem) in &candidates {
        let grid = Grid::uniform(problem.path.domain(), 1000).unwrap();
        // The greedy profile (where it attains the bound, it is the optimum); where only the
        // exact RA does, the DP's first pass can already sit at its own floor (random seed 1:
        // 4.7e-8 above it in every pass), so the gap cannot shrink.
        let ra = solve_ra(
            problem,
            &grid,
            &RaSettings {
                exact: false,
                ..RaSettings::default()
            },
        )
        .unwrap()
        .outcome
        .profile()
        .unwrap()
        .duration();
        let t_bound = duration_of(&grid, &upper_envelope(problem, &grid));
        if ra > t_bound * (1.0 + CERTIFIED) {
            continue;
        }
        checked += 1;
        // Refinement: the same run stopped at tolerances 1e-1 ... 1e-7 (a prefix of the passes),
        // the lattice alone (the exact finish reaches the optimum from the first pass on).
        let mut gaps = Vec::new();
        for tol in [1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7] {
            let r = solve_dp(
                problem,
                &grid,
                &DpSettings {
                    tolerance: tol,
                    finish: false,
                    stalled_passes: 0,
                    ..DpSettings::default()
                },
            )
            .unwrap();
            gaps.push(((r.time - ra) / ra, r.passes.len()));
        }
        let text: Vec<String> = gaps
            .iter()
            .map(|(g, p)| format!("{g:+.2e} ({p} passes)"))
            .collect();
        eprintln!(
            "{name} N=1000: (T_DP - T_RA) / T_RA by refinement tolerance 1e-1..1e-7: {}",
            text.join(", ")
        );
        assert!(gaps.windows(2).all(|w| w[1].0 <= w[0].0 + 1e-12));
        assert!(
            gaps[6].0 >= -CERTIFIED - FLOOR_TOLERANCE,
            "{name}: {gaps:?}"
        );
        assert!(gaps[6].0 <= gaps[0].0 * 1e-2 + 1e-9, "{name}: {gaps:?}");
        assert!(gaps[6].0 <= 2e-5, "{name}: {gaps:?}");
        // Levels: the first pass alone (on the envelope lattice, not from a coarse grid) with
        // 5 ... 161 levels.
        let mut by_levels = Vec::new();
        for levels in [5usize, 11, 21, 41, 81, 161] {
            let r = solve_dp(
                problem,
                &grid,
                &DpSettings {
                    levels,
                    max_refinements: 0,
                    coarse_stages: 0,
                    finish: false,
                    ..DpSettings::default()
                },
            )
            .unwrap();
            by_levels.push((r.time - ra) / ra);
        }
        let text: Vec<String> = by_levels.iter().map(|g| format!("{g:+.2e}")).collect();
        eprintln!(
            "{name} N=1000: first pass only, 5..161 levels: {}",
            text.join(", ")
        );
        assert!(by_levels.iter().all(|g| *g >= -CERTIFIED - FLOOR_TOLERANCE));
        // More levels, a better first pass (unless the first pass already sits on the optimum,
        // as when the envelope's arcs are the solution).
        assert!(by_levels[5] <= 5e-3, "{name}: {by_levels:?}");
        assert!(
            by_levels[5] <= by_levels[0].max(1e-3) * 0.2,
            "{name}: {by_levels:?}"
        );
    }
    assert!(checked >= 1, "no certified case");
}

#[test]
fn energy_weight_traces_a_pareto_front() {
    let problem = random_problem(
        11,
        &RandomProblemOptions {
            dof: 4,
            acceleration: true,
            ..RandomProblemOptions::default()
        },
    )
    .unwrap();
    let grid = Grid::uniform(problem.path.domain(), 40).unwrap();
    let base = solve_dp(&problem, &grid, &DpSettings::default()).unwrap();
    let (t0, e0) = (base.time, base.energy.unwrap());
    // Weights from 0 to 30 times the ratio that makes both terms equal at the time optimum.
    let scale = t0 / e0;
    let lambdas = [0.0, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0];
    // The work of the same path crawled at a tiny constant speed (gravity alone, essentially):
    // what no speed profile can save.
    let n = grid.stages();
    let crawl = Profile {
        method: Method::Dp,
        grid: grid.points().to_vec(),
        x: vec![1e-10; n + 1],
        u: vec![0.0; n],
        switch_points: Vec::new(),
        binding: vec![Binding::None; n],
        controllable_sets: Vec::new(),
    };
    let model = problem.model.clone().unwrap();
    let weights: Vec<f64> = lambdas.iter().map(|l| l * scale).collect();
    for measure in [EnergyMeasure::AbsoluteWork, EnergyMeasure::PositiveWork] {
        let settings = DpSettings {
            energy: measure,
            ..DpSettings::default()
        };
        let positive = measure == EnergyMeasure::PositiveWork;
        let e_crawl: f64 = rnea_stage_work(&model, problem.path.as_ref(), &crawl, positive)
            .iter()
            .sum();
        let front = solve_dp_pareto(&problem, &grid, &settings, &weights).unwrap();
        eprintln!("{measure:?}: a2 / (T0 / E0), T (s), E (J), solved with");
        for (l, p) in lambdas.iter().zip(&front) {
            let r = &p.result;
            let raw = solve_dp(
                &problem,
                &grid,
                &DpSettings {
                    energy_weight: p.energy_weight,
                    ..settings.clone()
                },
            )
            .unwrap();
            eprintln!(
                "  {l:>5}: T {:.5} E {:.5} (raw DP run: T {:.5} E {:.5}) from a2 = {:.3e}",
                r.time,
                r.energy.unwrap(),
                raw.time,
                raw.energy.unwrap(),
                p.solved_with
            );
            assert!(violation(&problem, solved(r)) < 1e-8);
            // The front's point is never worse for its own weights than its own run.
            assert!(r.cost <= raw.cost * (1.0 + 1e-12));
        }
        for w in front.windows(2) {
            let (a, b) = (&w[0].result, &w[1].result);
            assert!(b.energy.unwrap() <= a.energy.unwrap() * (1.0 + 1e-12));
            assert!(b.time >= a.time * (1.0 - 1e-12));
        }
        let (first, last) = (&front[0].result, &front[front.len() - 1].result);
        let (e_first, e_last) = (first.energy.unwrap(), last.energy.unwrap());
        eprintln!(
            "  crawl work {e_crawl:.5} J: the weight removes {:.0} % of the speed-dependent work",
            100.0 * (e_first - e_last) / (e_first - e_crawl)
        );
        assert!(e_last >= e_crawl * (1.0 - 1e-6));
        assert!(
            e_last - e_crawl < 0.5 * (e_first - e_crawl),
            "{measure:?}: the energy weight changed little: {e_first} -> {e_last} (crawl {e_crawl})"
        );
        assert!(last.time > first.time * 1.05);
    }
}

/// The drive torques of a profile, recomputed with RNEA (plus the model's friction), and the
/// stage work `sum_j |avg tau_j dq_j|` (absolute) or `sum_j max(0, avg tau_j dq_j)`.
fn rnea_stage_work(model: &Model, path: &dyn Path, p: &Profile, positive: bool) -> Vec<f64> {
    let n = model.dof();
    let mut data = model.create_data();
    let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut q1, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut fr = vec![0.0; n];
    let mut torque = |s: f64, x: f64, u: f64, left: bool, q_out: &mut [f64]| -> Vec<f64> {
        if left {
            path.eval_left(s, &mut q, &mut dq, &mut ddq);
        } else {
            path.eval(s, &mut q, &mut dq, &mut ddq);
        }
        let sd = x.max(0.0).sqrt();
        for j in 0..n {
            v[j] = dq[j] * sd;
            a[j] = dq[j] * u + ddq[j] * x;
        }
        q_out.copy_from_slice(&q);
        let tau = rnea(model, &mut data, &q, &v, &a).unwrap().to_vec();
        // Friction as JointTorque models it: Coulomb with the sign of q' (sdot >= 0).
        for j in 0..n {
            let act = model.joint(j).actuator;
            let sign = if dq[j] > 0.0 {
                1.0
            } else if dq[j] < 0.0 {
                -1.0
            } else {
                0.0
            };
            fr[j] = act.viscous_friction * v[j] + act.coulomb_friction * sign;
        }
        tau.iter().zip(&fr).map(|(t, f)| t + f).collect()
    };
    let mut q0 = vec![0.0; n];
    (0..p.u.len())
        .map(|i| {
            let ts = torque(p.grid[i], p.x[i], p.u[i], false, &mut q0);
            let te = torque(p.grid[i + 1], p.x[i + 1], p.u[i], true, &mut q1);
            (0..n)
                .map(|j| {
                    let w = 0.5 * (ts[j] + te[j]) * (q1[j] - q0[j]);
                    if positive { w.max(0.0) } else { w.abs() }
                })
                .sum()
        })
        .collect()
}

/// A random robot with viscous and Coulomb friction on every joint, a spline path, velocity
/// limits and, optionally, loose torque limits that include the friction.
fn friction_problem(seed: u64, torque: bool) -> (Problem, Arc<Model>) {
    let mut chain = random_chain(
        seed,
        &RandomChainOptions {
            dof: 3,
            ..RandomChainOptions::default()
        },
    );
    for j in &mut chain.joints {
        j.actuator.viscous_friction = Some(0.8);
        j.actuator.coulomb_friction = Some(0.3);
    }
    let model = Arc::new(chain.build().unwrap());
    let n = model.dof();
    let mut rng = SplitMix64::new(seed);
    let waypoints: Vec<Vec<f64>> = (0..4).map(|_| rng.vector(n, -1.0, 1.0)).collect();
    let path: Arc<dyn Path> =
        Arc::new(CubicSpline::not_a_knot(&uniform_knots(4), &waypoints).unwrap());
    let names = model.joint_names();
    let mut p = Problem::new(path)
        .with_model(model.clone())
        .with_constraint(Arc::new(JointVelocity::from_model(&model)))
        .with_constraint(Arc::new(JointAcceleration::symmetric(names, &vec![3.0; n])));
    if torque {
        p = p.with_constraint(Arc::new(JointTorque::new(
            model.clone(),
            vec![-1e4; n],
            vec![1e4; n],
            TorqueOptions::default(),
        )));
    }
    (p, model)
}

#[test]
fn energy_is_the_drive_work_recomputed_with_rnea() {
    // Torque constraint without friction (a random problem), with friction (viscous rows are
    // speed dependent), and no torque constraint at all (the model's inverse dynamics).
    let plain = random_problem(5, &RandomProblemOptions::default()).unwrap();
    let plain_model = plain.model.clone().unwrap();
    let (with_friction, fmodel) = friction_problem(3, true);
    let (model_only, mmodel) = friction_problem(3, false);
    for (name, problem, model, from_model) in [
        ("torque rows", &plain, &plain_model, false),
        ("torque rows with friction", &with_friction, &fmodel, false),
        ("model only", &model_only, &mmodel, true),
    ] {
        let grid = Grid::uniform(problem.path.domain(), 50).unwrap();
        for measure in [EnergyMeasure::AbsoluteWork, EnergyMeasure::PositiveWork] {
            let settings = DpSettings {
                energy_weight: 0.1,
                energy: measure,
                ..DpSettings::default()
            };
            let r = solve_dp(problem, &grid, &settings).unwrap();
            let p = solved(&r);
            assert_eq!(r.torques_from_model, from_model, "{name}");
            let reference = rnea_stage_work(
                model,
                problem.path.as_ref(),
                p,
                measure == EnergyMeasure::PositiveWork,
            );
            let total: f64 = reference.iter().sum();
            let worst = r
                .stage_energy
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "{name}, {measure:?}: E = {:.6} J, RNEA {total:.6} J, worst stage difference {worst:.2e} J",
                r.energy.unwrap()
            );
            assert!(worst <= 1e-9 * total.max(1.0), "{name}: {worst}");
            assert!((r.energy.unwrap() - total).abs() <= 1e-9 * total.max(1.0));
            assert!(
                (r.cost - (r.time + 0.1 * r.energy.unwrap())).abs() <= 1e-12 * r.cost,
                "{name}: cost"
            );
        }
    }
    // Explicit drive rows name the same torques as the automatic choice.
    let grid = Grid::uniform((0.0, 1.0), 40).unwrap();
    let torque_index = plain
        .constraints
        .iter()
        .position(|c| c.name() == "joint_torque")
        .unwrap();
    let explicit = DpSettings {
        energy_weight: 0.1,
        torques: TorqueSource::Rows(vec![DriveRows {
            constraint: torque_index,
            joints: (0..plain.dof()).collect(),
        }]),
        ..DpSettings::default()
    };
    let auto = DpSettings {
        energy_weight: 0.1,
        ..DpSettings::default()
    };
    let (a, b) = (
        solve_dp(&plain, &grid, &explicit).unwrap(),
        solve_dp(&plain, &grid, &auto).unwrap(),
    );
    assert_eq!(a.energy, b.energy);
    // A problem without torques or model cannot weigh energy.
    let mut bare = model_only.clone();
    bare.model = None;
    let err = solve_dp(&bare, &grid, &auto).unwrap_err();
    assert!(err.to_string().contains("energy_weight"), "{err}");
    assert!(
        solve_dp(&bare, &grid, &DpSettings::default())
            .unwrap()
            .energy
            .is_none()
    );
    // Bad drive rows are errors naming the field.
    for (torques, field) in [
        (
            TorqueSource::Rows(vec![DriveRows {
                constraint: 99,
                joints: vec![0],
            }]),
            "torques[0].constraint",
        ),
        (
            TorqueSource::Rows(vec![DriveRows {
                constraint: torque_index,
                joints: vec![0],
            }]),
            "torques[0].joints",
        ),
        (
            TorqueSource::Rows(vec![DriveRows {
                constraint: 0,
                joints: (0..plain.dof()).collect(),
            }]),
            "torques[0].constraint",
        ),
    ] {
        let err = solve_dp(
            &plain,
            &grid,
            &DpSettings {
                energy_weight: 0.1,
                torques,
                ..DpSettings::default()
            },
        )
        .unwrap_err();
        assert!(err.to_string().contains(field), "{err}");
    }
}

#[test]
fn speed_dependent_torque_limits() {
    for seed in 0..cases().min(4) {
        let opts = |law: Option<f64>| RandomProblemOptions {
            dof: 3 + seed as usize % 3,
            acceleration: seed % 2 == 1,
            torque_margin: 1.6,
            speed_law: law,
            ..RandomProblemOptions::default()
        };
        let constant = random_problem(seed, &opts(None)).unwrap();
        let law = random_problem(seed, &opts(Some(1.2))).unwrap();
        let huge = random_problem(seed, &opts(Some(1e9))).unwrap();
        assert!(law.is_speed_dependent() && huge.is_speed_dependent());
        let grid = Grid::uniform((0.0, 1.0), 60).unwrap();
        let settings = DpSettings::default();
        let rc = solve_dp(&constant, &grid, &settings).unwrap();
        let rl = solve_dp(&law, &grid, &settings).unwrap();
        let rh = solve_dp(&huge, &grid, &settings).unwrap();
        let (vl, vh) = (violation(&law, solved(&rl)), violation(&huge, solved(&rh)));
        eprintln!(
            "seed {seed}: T constant {:.6}, no-load speed 1.2 v_max {:.6} (violation {vl:.1e}), 1e9 v_max {:.6} (violation {vh:.1e}, difference {:.1e})",
            rc.time,
            rl.time,
            rh.time,
            (rh.time - rc.time) / rc.time
        );
        assert!(vl < 1e-8 && vh < 1e-8);
        // The falling limit can only slow the motion down.
        assert!(rl.time >= rc.time * (1.0 - 1e-6));
        // A no-load speed 1e9 times the velocity limit changes the limits by 1e-9: same plan.
        assert!(
            (rh.time - rc.time).abs() <= 1e-6 * rc.time,
            "seed {seed}: {} vs {}",
            rh.time,
            rc.time
        );
        let (pc, ph) = (solved(&rc), solved(&rh));
        let dx =
            pc.x.iter()
                .zip(&ph.x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
        let xmax = pc.x.iter().cloned().fold(0.0, f64::max);
        assert!(dx <= 1e-5 * xmax, "seed {seed}: profiles differ by {dx}");
    }
}

#[test]
fn nonzero_boundary_speeds_are_exact_nodes() {
    let opts = RandomProblemOptions {
        sd_start: 0.05,
        sd_end: 0.04,
        ..RandomProblemOptions::default()
    };
    let problem = random_problem(3, &opts).unwrap();
    let grid = Grid::uniform((0.0, 1.0), 150).unwrap();
    let r = solve_dp(&problem, &grid, &DpSettings::default()).unwrap();
    let p = solved(&r);
    assert_eq!(p.x[0], 0.05 * 0.05);
    assert_eq!(p.x[150], 0.04 * 0.04);
    let ra = t_ra(&problem, &grid);
    let t_bound = duration_of(&grid, &upper_envelope(&problem, &grid));
    eprintln!(
        "boundary speeds 0.05, 0.04: T_bound {t_bound:.6}, RA {ra:.6}, DP {:.6}",
        r.time
    );
    assert!(r.time >= t_bound * (1.0 - FLOOR_TOLERANCE));
    assert!(r.time <= ra * (1.0 + DEFAULT_GAP));
    assert!(violation(&problem, p) < 1e-8);
    // Too fast at either end: an infeasibility at that end, naming the velocity limit.
    for (sd_start, sd_end, gridpoint, what) in
        [(1e3, 0.0, 0, "start speed"), (0.0, 1e3, 150, "end speed")]
    {
        let problem = random_problem(
            3,
            &RandomProblemOptions {
                sd_start,
                sd_end,
                ..RandomProblemOptions::default()
            },
        )
        .unwrap();
        match solve_dp(&problem, &grid, &DpSettings::default())
            .unwrap()
            .outcome
        {
            Outcome::Infeasible(inf) => {
                eprintln!("{}", inf.message);
                assert_eq!(inf.gridpoint, Some(gridpoint));
                assert!(inf.message.contains(what), "{}", inf.message);
                assert!(
                    inf.constraint
                        .as_deref()
                        .is_some_and(|c| c.starts_with("joint_velocity")),
                    "{inf:?}"
                );
            }
            Outcome::Solved(_) => panic!("{what} of 1000 must be infeasible"),
        }
    }
}

#[test]
fn path_corners_stop_the_motion() {
    // Two joints along a polyline with a corner at s = 0.5: q' jumps there, so x must be 0.
    let coefficients = vec![
        vec![vec![1.0, 0.5], vec![-0.4, 1.0]],
        vec![vec![0.0, 0.0], vec![0.5, 0.25]],
    ];
    let path: Arc<dyn Path> =
        Arc::new(PiecewisePolynomial::from_scipy(&[0.0, 0.5, 1.0], &coefficients).unwrap());
    let names = vec!["a".to_string(), "b".to_string()];
    let problem = Problem::new(path)
        .with_constraint(Arc::new(JointVelocity::symmetric(
            names.clone(),
            &[1.0, 1.0],
        )))
        .with_constraint(Arc::new(JointAcceleration::symmetric(names, &[2.0, 3.0])));
    // N = 400 starts from the coarse grid, which keeps the corner.
    for n in [100usize, 400] {
        let grid = Grid::uniform((0.0, 1.0), n).unwrap();
        let r = solve_dp(&problem, &grid, &DpSettings::default()).unwrap();
        let p = solved(&r);
        let c = n / 2;
        assert_eq!(p.x[c], 0.0);
        assert!(p.x[c - 1] > 0.0 && p.x[c + 1] > 0.0);
        assert!(violation(&problem, p) < 1e-8);
        let ra = t_ra(&problem, &grid);
        let t_bound = duration_of(&grid, &upper_envelope(&problem, &grid));
        eprintln!(
            "corner, N = {n}: T_bound {t_bound:.6}, RA {ra:.6}, DP {:.6} ({} coarse passes)",
            r.time, r.coarse_passes
        );
        assert_eq!(r.coarse_passes > 0, n == 400);
        assert!(r.time >= t_bound * (1.0 - FLOOR_TOLERANCE));
        assert!(r.time <= ra * (1.0 + DEFAULT_GAP));
    }
}

#[test]
fn velocity_limits_alone() {
    // No second-order rows at all: every transition between admissible speeds is allowed, the
    // optimum rides the velocity bound (the start and end stages jump to it in one stage).
    let problem = random_problem(
        4,
        &RandomProblemOptions {
            torque: false,
            ..RandomProblemOptions::default()
        },
    )
    .unwrap();
    let grid = Grid::uniform((0.0, 1.0), 60).unwrap();
    let r = solve_dp(&problem, &grid, &DpSettings::default()).unwrap();
    let ra = t_ra(&problem, &grid);
    let rows = GridRows::build(&problem, &grid).unwrap();
    let p = solved(&r);
    eprintln!("velocity only: RA {ra:.6}, DP {:.6}", r.time);
    for i in 1..60 {
        assert!(
            (p.x[i] - rows.x_hi[i]).abs() <= 1e-9 * rows.x_hi[i],
            "gridpoint {i}"
        );
    }
    assert!((r.time - ra).abs() <= 1e-9 * ra);
}

#[test]
fn infeasible_problems_say_where() {
    // Torque limits below the gravity torque somewhere: no speed is admissible there.
    let problem = random_problem(
        2,
        &RandomProblemOptions {
            torque_margin: 0.6,
            ..RandomProblemOptions::default()
        },
    )
    .unwrap();
    let grid = Grid::uniform((0.0, 1.0), 100).unwrap();
    let inf = match solve_dp(&problem, &grid, &DpSettings::default())
        .unwrap()
        .outcome
    {
        Outcome::Infeasible(inf) => inf,
        Outcome::Solved(_) => panic!("torque limits below gravity must be infeasible"),
    };
    eprintln!("{}", inf.message);
    let g = inf.gridpoint.unwrap();
    assert_eq!(inf.s, grid.points()[g]);
    assert!(
        inf.constraint
            .as_deref()
            .unwrap()
            .starts_with("joint_torque["),
        "{inf:?}"
    );
    let rows = GridRows::build(&problem, &grid).unwrap();
    let mut point = PointRows::default();
    rows.point(g, &mut point);
    for x in [0.0, 1e-4, 1e-2, 1.0] {
        assert!(point.u_bounds(x).is_err(), "gridpoint {g} admits x = {x}");
    }
    assert!(matches!(
        solve_ra(&problem, &grid, &RaSettings::default())
            .unwrap()
            .outcome,
        Outcome::Infeasible(_)
    ));
    // One joint along q = s, |qddot| <= 1: x grows by at most 2 over the path, so an end speed
    // of 5 (x = 25) cannot be reached although it is admissible at the end.
    let path: Arc<dyn Path> = Arc::new(
        PiecewisePolynomial::from_scipy(&[0.0, 1.0], &[vec![vec![1.0]], vec![vec![0.0]]]).unwrap(),
    );
    let names = vec!["q".to_string()];
    let problem = Problem::new(path)
        .with_constraint(Arc::new(JointVelocity::symmetric(names.clone(), &[10.0])))
        .with_constraint(Arc::new(JointAcceleration::symmetric(names, &[1.0])))
        .with_boundary(0.0, 5.0);
    let grid = Grid::uniform((0.0, 1.0), 20).unwrap();
    let inf = match solve_dp(&problem, &grid, &DpSettings::default())
        .unwrap()
        .outcome
    {
        Outcome::Infeasible(inf) => inf,
        Outcome::Solved(_) => panic!("end speed 5 must be unreachable"),
    };
    eprintln!("{}", inf.message);
    assert_eq!(inf.gridpoint, Some(20));
    assert_eq!(inf.constraint.as_deref(), Some("joint_acceleration[q]"));
    assert!(matches!(
        solve_ra(&problem, &grid, &RaSettings::default())
            .unwrap()
            .outcome,
        Outcome::Infeasible(_)
    ));
}

#[test]
fn bad_settings_are_errors_naming_the_field() {
    let problem = random(1);
    let grid = Grid::uniform((0.0, 1.0), 20).unwrap();
    let with = |edit: fn(&mut DpSettings)| {
        let mut s = DpSettings::default();
        edit(&mut s);
        s
    };
    let cases = [
        (with(|s| s.levels = 2), "DpSettings::levels"),
        (with(|s| s.shrink = 1.0), "DpSettings::shrink"),
        (with(|s| s.time_weight = 0.0), "DpSettings::time_weight"),
        (
            with(|s| s.energy_weight = f64::NAN),
            "DpSettings::energy_weight",
        ),
        (with(|s| s.tolerance = 0.0), "DpSettings::tolerance"),
    ];
    for (settings, field) in cases {
        match solve_dp(&problem, &grid, &settings) {
            Err(ToppError::BadValue { what, .. }) => assert_eq!(what, field),
            other => panic!("{field}: {other:?}"),
        }
    }
}

#[test]
fn fine_grids_start_from_a_cascade_of_coarse_dps() {
    // On fine grids a lattice spanning all speeds cannot change level from one stage to the
    // next, so the DP starts from a band around coarser DPs' profiles; it must get through and
    // stay within the discretization error of RA (measured 5.8e-6 and 4.9e-5 at N = 5000 and
    // 10000 on b2, 9.1e-6 and 1.6e-5 on a_panda).
    for name in ["a_panda_va", "b2_panda_vat_tight"] {
        let loaded = load_problem_file(fixture(&format!("topp/problems/{name}.json"))).unwrap();
        let problem = &loaded.problem;
        for n in [5000usize, 10_000] {
            let grid = Grid::uniform((0.0, 1.0), n).unwrap();
            let dp = solve_dp(problem, &grid, &DpSettings::default()).unwrap();
            let t_ra = solve_ra(problem, &grid, &RaSettings::default())
                .unwrap()
                .outcome
                .profile()
                .unwrap()
                .duration();
            let gap = dp.time / t_ra - 1.0;
            eprintln!(
                "{name} N={n}: DP {:.6} s, RA {t_ra:.6} s, gap {gap:+.2e}, {} passes after {} coarse",
                dp.time,
                dp.passes.len(),
                dp.coarse_passes
            );
            assert!(dp.coarse_passes > 0, "{name} N={n}: no coarse start");
            assert!(gap.abs() < 2e-4, "{name} N={n}: gap {gap:e}");
        }
    }
}

#[test]
fn default_settings_reach_the_discrete_optimum_with_speed_dependent_limits() {
    // No exact bound is known for speed-dependent rows: the reference is the DP itself with far
    // finer settings (more levels, a slower band, a tiny tolerance, no stop for stalling). These
    // laws are steep (no-load speed 1.5 times the velocity limit): on 100 to 300 stages the
    // discrete problem has several local optima and neither setting finds the best reliably
    // (seed 3 at N = 100: the default is 3.9e-5 above the reference, which 25 levels with shrink
    // 0.7 beat by 6.8e-5), so only N = 1000 is held to 1e-6.
    let reference = |levels, passes| DpSettings {
        levels,
        shrink: 0.7,
        tolerance: 1e-10,
        max_refinements: passes,
        stalled_passes: 0,
        ..DpSettings::default()
    };
    for seed in [3, 7] {
        let problem = random_problem(
            seed,
            &RandomProblemOptions {
                dof: 5,
                acceleration: true,
                speed_law: Some(1.5),
                ..RandomProblemOptions::default()
            },
        )
        .unwrap();
        assert!(problem.is_speed_dependent());
        let (n, fine) = (1000, reference(51, 400));
        let grid = Grid::uniform(problem.path.domain(), n).unwrap();
        let r = solve_dp(&problem, &grid, &DpSettings::default()).unwrap();
        let f = solve_dp(&problem, &grid, &fine).unwrap();
        let gap = (r.time - f.time) / f.time;
        eprintln!(
            "seed {seed} N = {n}: default {:.10} s ({} passes, {} finishing sweeps), reference {:.10} s, gap {gap:.1e}",
            r.time,
            r.passes.len(),
            r.polish_sweeps,
            f.time
        );
        assert!(violation(&problem, solved(&r)) < 1e-8);
        assert!(gap.abs() <= 1e-6, "seed {seed} N = {n}: gap {gap:e}");
    }
}
