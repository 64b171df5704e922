//! The NI planner (phase-plane integration) against RA, on the fixture problems and on seeded
//! random ones, with speed-dependent limits, islands of inadmissibility, dynamic singularities,
//! zero path speed, corners, boundary speeds, infeasible problems and large grids.
//!
//! The comparison bound. RA solves a discretized problem: its duration `T_RA(N)` converges to
//! the continuous optimum `T*` as the grid is refined, roughly like `K / N^p` with `p` near 1 on
//! these problems. Then `T_RA(N) - T_RA(4N) = e(N) (1 - 4^-p)` and RA's error `e(N)` is at most
//! `2 |T_RA(N) - T_RA(4N)|` whenever `p >= 1/2`. NI integrates the continuous problem, with its
//! own error `e_NI` estimated by refining its step 4 times. The tests hold
//! `|T_NI - T_RA(N)| <= 2 |T_RA(N) - T_RA(4N)| + 2 e_NI + 1e-9 T` and show `|T_NI - T_RA(N)|`
//! shrinking over N = 100, 400, 1600. `T_NI` is the duration of NI's integrated curve
//! (`NiCurve::duration`); the duration of its profile sampled on the N-grid is printed too.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::sync::Arc;
use tandem_fixtures::fixture;
use tandem_model::Model;
use tandem_path::{CubicSpline, Path, PiecewisePolynomial};
use tandem_topp::constraints::{
    CanonicalConstraint, JointAcceleration, JointTorque, JointVelocity, TorqueOptions,
};
use tandem_topp::planners::ni::{
    NiCurve, NiResult, NiSettings, admissible_set, max_velocity_curve, solve_ni, solve_ni_detailed,
};
use tandem_topp::planners::{RaSettings, solve_ra};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::rows::SpeedDependence;
use tandem_topp::sample::{RandomProblemOptions, gravity_torque_limits, random_problem};
use tandem_topp::{
    Constraint, Discretization, Evaluator, Grid, Order, Outcome, PathPoint, PointRows, Problem,
    Row, Scratch, SwitchKind, ToppError,
};

const FIXTURES: [&str; 3] = ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"];

fn cases() -> u64 {
    tandem_fixtures::random_cases(6)
}

fn uniform(problem: &Problem, n: usize) -> Grid {
    Grid::uniform(problem.path.domain(), n).unwrap()
}

/// RA's greedy duration (toppra's answer), never below the exact one. The bounds below take
/// RA's discretization error from successive grids; the greedy profiles converge to NI's from
/// above, while the exact optimum of a collocated grid can lie below the continuous optimum
/// and move either way with N (random seed 3: 5.28024 s at N = 400, 5.28151 s at N = 1600,
/// NI 5.28132 s).
fn ra_duration(problem: &Problem, n: usize) -> f64 {
    let grid = uniform(problem, n);
    let duration = |exact| {
        let settings = RaSettings {
            exact,
            ..RaSettings::default()
        };
        match solve_ra(problem, &grid, &settings).unwrap().outcome {
            Outcome::Solved(p) => p.duration(),
            Outcome::Infeasible(i) => panic!("RA N={n}: {i:?}"),
        }
    };
    let (greedy, exact) = (duration(false), duration(true));
    assert!(
        exact <= greedy,
        "RA N={n}: exact {exact} above greedy {greedy}"
    );
    greedy
}

fn ni(problem: &Problem, n: usize, settings: &NiSettings) -> NiResult {
    let r = solve_ni_detailed(problem, &uniform(problem, n), settings).unwrap();
    if let Outcome::Infeasible(i) = &r.outcome {
        panic!("NI N={n}: {i:?}");
    }
    r
}

fn curve(r: &NiResult) -> &NiCurve {
    r.curve.as_ref().unwrap()
}

/// Worst violations of NI's integrated curve under the oracle: (relative distance of `x` from
/// the admissible set at the integration points, relative excess of each step's slope
/// `u = (x_(k+1) - x_k) / (2 h)` over the range of the oracle's bounds at the step's start,
/// middle and end).
fn mid_violations(problem: &Problem, c: &NiCurve) -> (f64, f64) {
    let mut worst: f64 = 0.0;
    let mut at = 0.0;
    for k in 0..c.arcs.len() {
        for t in [0.25, 0.5, 0.75] {
            let s = c.s[k] + t * (c.s[k + 1] - c.s[k]);
            let x = c.x[k] + t * (c.x[k + 1] - c.x[k]);
            let set = admissible_set(problem, s).unwrap();
            let d = set
                .iter()
                .map(|iv| {
                    if x < iv[0] {
                        iv[0] - x
                    } else if x > iv[1] {
                        x - iv[1]
                    } else {
                        0.0
                    }
                })
                .fold(f64::INFINITY, f64::min);
            if d / x.abs().max(1e-9) > worst {
                worst = d / x.abs().max(1e-9);
                at = s;
            }
        }
    }
    (worst, at)
}

fn curve_violations(problem: &Problem, c: &NiCurve) -> (f64, f64) {
    let mut ev = Evaluator::new(problem).unwrap();
    let mut p = PointRows::default();
    let bounds = |ev: &mut Evaluator, p: &mut PointRows, s: f64, x: f64| {
        ev.eval_point(s, p).unwrap();
        p.u_bounds(x).ok().map(|b| (b.lo, b.hi))
    };
    let mut worst_x: f64 = 0.0;
    let mut worst_u: f64 = 0.0;
    let m = c.arcs.len();
    for k in 0..=m {
        if bounds(&mut ev, &mut p, c.s[k], c.x[k]).is_none() {
            let set = admissible_set(problem, c.s[k]).unwrap();
            let d = set
                .iter()
                .map(|iv| {
                    if c.x[k] < iv[0] {
                        iv[0] - c.x[k]
                    } else if c.x[k] > iv[1] {
                        c.x[k] - iv[1]
                    } else {
                        0.0
                    }
                })
                .fold(f64::INFINITY, f64::min);
            worst_x = worst_x.max(d / c.x[k].abs().max(1e-9));
        }
    }
    for k in 0..m {
        let h = c.s[k + 1] - c.s[k];
        let u = (c.x[k + 1] - c.x[k]) / (2.0 * h);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (s, x) in [
            (c.s[k], c.x[k]),
            (0.5 * (c.s[k] + c.s[k + 1]), 0.5 * (c.x[k] + c.x[k + 1])),
            (c.s[k + 1], c.x[k + 1]),
        ] {
            if let Some((l, h)) = bounds(&mut ev, &mut p, s, x) {
                lo = lo.min(l);
                hi = hi.max(h);
            }
        }
        if !lo.is_finite() && !hi.is_finite() {
            continue;
        }
        let scale = lo.abs().max(hi.abs()).max(1.0);
        let excess = (lo - u).max(u - hi).max(0.0);
        worst_u = worst_u.max(excess / scale);
    }
    (worst_x, worst_u)
}

/// Compares NI with RA on one problem over N = 100, 400, 1600 and returns the differences
/// `|T_NI - T_RA(N)| / T_NI`.
fn compare_with_ra(label: &str, problem: &Problem) -> Vec<f64> {
    let ns = [100usize, 400, 1600];
    let t_ra: Vec<f64> = [100usize, 400, 1600, 6400]
        .iter()
        .map(|&n| ra_duration(problem, n))
        .collect();
    let coarse = ni(problem, 1600, &NiSettings::default());
    let fine = ni(
        problem,
        1600,
        &NiSettings {
            max_step: NiSettings::default().max_step / 4.0,
            ..NiSettings::default()
        },
    );
    let t_ni = curve(&coarse).duration();
    let e_ni = (t_ni - curve(&fine).duration()).abs();
    let (vx, vu) = curve_violations(problem, curve(&coarse));
    let mv = mid_violations(problem, curve(&coarse));
    eprintln!("  mid violations {mv:?}");
    eprintln!(
        "{label}: T_NI = {t_ni:.7} s (NI step error {:.1e}; {} steps, {} implicit; curve violations x {vx:.1e}, u {vu:.1e})",
        e_ni / t_ni,
        coarse.stats.steps,
        coarse.stats.implicit_steps_backward + coarse.stats.implicit_steps_forward
    );
    assert!(
        vx < 1e-7,
        "{label}: NI curve leaves the admissible set by {vx:.2e}"
    );
    assert!(
        vu < 1e-6,
        "{label}: NI curve slope violates the oracle by {vu:.2e}"
    );
    let mut diffs = Vec::new();
    for (j, &n) in ns.iter().enumerate() {
        let sampled = ni(problem, n, &NiSettings::default());
        let t_grid = sampled.outcome.profile().unwrap().duration();
        let d = (t_ni - t_ra[j]).abs();
        let bound = 2.0 * (t_ra[j] - t_ra[j + 1]).abs() + 2.0 * e_ni + 1e-9 * t_ni;
        eprintln!(
            "  N={n:5}: T_RA {:.7}, |T_NI - T_RA| = {:.3e} ({:.2e} rel), bound {:.3e}; NI profile on the N-grid {t_grid:.7} ({:+.2e} rel)",
            t_ra[j],
            d,
            d / t_ni,
            bound,
            (t_grid - t_ni) / t_ni
        );
        assert!(
            d <= bound,
            "{label} N={n}: |T_NI - T_RA| = {d:.3e} exceeds the bound {bound:.3e}"
        );
        diffs.push(d / t_ni);
    }
    diffs
}

#[test]
fn fixtures_ni_matches_ra_within_its_discretization_error() {
    for name in FIXTURES {
        let loaded = load_problem_file(fixture(&format!("topp/problems/{name}.json"))).unwrap();
        let d = compare_with_ra(name, &loaded.problem);
        if name == "a_panda_va" {
            // Velocity + acceleration: the profile rides the joint velocity limits.
            let r = ni(&loaded.problem, 400, &NiSettings::default());
            let p = r.outcome.profile().unwrap();
            let on_limit = p
                .binding
                .iter()
                .filter(|b| matches!(b, tandem_topp::Binding::Velocity { .. }))
                .count();
            let names = p.binding_names(&loaded.problem);
            eprintln!(
                "a_panda_va N=400: {on_limit} stages on a velocity limit, e.g. {:?}",
                names.iter().find(|n| n.starts_with("joint_velocity"))
            );
            assert!(on_limit > 20, "{on_limit}");
            assert!(
                p.switch_points
                    .iter()
                    .any(|sp| sp.kind == SwitchKind::VelocityLimit)
            );
        }
        // RA's error is not monotone in N on every problem (on c_ur5_vt, RA at N = 400 happens
        // to be closer to the optimum than at N = 1600: RA at N = 102400 gives 5.1603355 s, NI
        // 5.160321 s), so the shrinking is asserted from N = 100 on.
        assert!(
            d[1] < d[0] && d[2] < d[0] / 4.0,
            "{name}: |T_NI - T_RA| does not shrink with N: {d:?}"
        );
    }
}

#[test]
fn random_problems_ni_matches_ra() {
    for seed in 0..cases() {
        let opts = RandomProblemOptions::mixed(seed);
        let problem = random_problem(seed, &opts).unwrap();
        let d = compare_with_ra(&format!("random seed {seed} (dof {})", opts.dof), &problem);
        assert!(
            d[2] < d[0],
            "seed {seed}: |T_NI - T_RA| does not shrink from N = 100 to 1600: {d:?}"
        );
    }
}

/// A problem on `path` with the joint limits of `model` (velocity, acceleration) and torque
/// limits `margin` times the largest gravity torque along the path.
fn problem_on_path(model: Arc<Model>, path: Arc<dyn Path>, margin: f64) -> Problem {
    let upper = gravity_torque_limits(&model, path.as_ref(), margin).unwrap();
    let lower = upper.iter().map(|t| -t).collect();
    let acceleration = JointAcceleration::from_model(&model, Discretization::Interpolation);
    Problem::new(path)
        .with_model(model.clone())
        .with_constraint(Arc::new(JointVelocity::from_model(&model)))
        .with_constraint(Arc::new(acceleration))
        .with_constraint(Arc::new(JointTorque::new(
            model,
            lower,
            upper,
            TorqueOptions::default(),
        )))
}

#[test]
fn speed_dependent_torque_limits() {
    // A torque-speed law per joint whose no-load speed is `factor` times the velocity limit:
    // NI stays feasible under the exact oracle, its duration falls as the law relaxes, and it
    // tends to the constant-limit answer (NI's and RA's).
    for seed in 0..cases().min(4) {
        let base = RandomProblemOptions {
            dof: 2 + (seed as usize % 4),
            ..RandomProblemOptions::default()
        };
        let constant = random_problem(seed, &base).unwrap();
        // Durations of the profiles on one grid: near rest, speed-dependent rows make x grow
        // like a s + c s^1.5, and the constant-u time formula then errs by about a step; on a
        // common grid that error is the same for both (see NiCurve::duration).
        let t_const = ni(&constant, 400, &NiSettings::default())
            .outcome
            .profile()
            .unwrap()
            .duration();
        let t_ra: Vec<f64> = [1600usize, 6400]
            .iter()
            .map(|&n| ra_duration(&constant, n))
            .collect();
        let mut previous = f64::INFINITY;
        let mut gaps = Vec::new();
        for factor in [1.5, 3.0, 10.0, 100.0, 1e4] {
            let opts = RandomProblemOptions {
                speed_law: Some(factor),
                ..base
            };
            let problem = random_problem(seed, &opts).unwrap();
            assert!(problem.is_speed_dependent());
            let r = ni(&problem, 400, &NiSettings::default());
            let c = curve(&r);
            let t = r.outcome.profile().unwrap().duration();
            let (vx, vu) = curve_violations(&problem, c);
            let (vm, at) = mid_violations(&problem, c);
            eprintln!(
                "seed {seed} law factor {factor:>7}: T_NI = {t:.7} (constant limits {t_const:.7}, rel gap {:+.2e}); violations x {vx:.1e}, u {vu:.1e}, between points {vm:.1e} at s = {at:.4}; {} steps, {} implicit, recovered {:.1e}, max intervals {}",
                (t - t_const) / t_const,
                r.stats.steps,
                r.stats.implicit_steps_backward + r.stats.implicit_steps_forward,
                r.stats.max_recovery,
                r.stats.max_intervals
            );
            assert!(
                vx < 1e-7,
                "seed {seed} factor {factor}: x violation {vx:.2e}"
            );
            assert!(
                vu < 1e-6,
                "seed {seed} factor {factor}: slope violation {vu:.2e}"
            );
            assert!(
                vm < 1e-3,
                "seed {seed} factor {factor}: between points {vm:.2e}"
            );
            assert!(
                t <= previous * (1.0 + 1e-6),
                "seed {seed}: a weaker torque-speed law must not slow the motion ({t} after {previous})"
            );
            previous = t;
            gaps.push((t - t_const) / t_const);
        }
        // The law at 1e4 times the velocity limit takes at most 1e-4 of the torque.
        assert!(gaps.iter().all(|g| *g >= -1e-5), "seed {seed}: {gaps:?}");
        assert!(
            gaps[4] < 2e-4,
            "seed {seed}: factor 1e4 still {:.2e} slower",
            gaps[4]
        );
        let t_ni_const = curve(&ni(&constant, 400, &NiSettings::default())).duration();
        let bound = 2.0 * (t_ra[0] - t_ra[1]).abs() + 1e-4 * t_const;
        let previous = previous - t_const + t_ni_const;
        assert!(
            (previous - t_ra[0]).abs() <= bound,
            "seed {seed}: NI with a weak law {previous} vs RA(1600) {} (bound {bound:.2e})",
            t_ra[0]
        );
    }
}

/// One speed-dependent row without `u` that punches an island into the admissible set: with
/// `sigma = sdot`, `sigma^2 - 3 sigma + c(s) >= 0` where `c(s) = 2 + 20 (s - 0.5)^2`; the hole
/// `sigma in (1, 2)` at s = 0.5 shrinks to nothing at |s - 0.5| = 0.1118.
struct Island;

impl Constraint for Island {
    fn name(&self) -> &str {
        "island"
    }
    fn num_rows(&self) -> usize {
        1
    }
    fn row_label(&self, _k: usize) -> String {
        "hole".into()
    }
    fn order(&self) -> Order {
        Order::Second
    }
    fn is_speed_dependent(&self) -> bool {
        true
    }
    fn check(&self, _dof: usize) -> tandem_topp::Result<()> {
        Ok(())
    }
    fn eval(
        &self,
        point: &PathPoint,
        _scratch: &mut Scratch,
        rows: &mut [Row],
        speed: &mut [Option<SpeedDependence>],
    ) -> tandem_topp::Result<()> {
        let d = point.s - 0.5;
        rows[0] = Row {
            a: 0.0,
            b: 1.0,
            c: 2.0 + 20.0 * d * d,
            lo: 0.0,
            hi: f64::INFINITY,
        };
        // viscous * w with w = dq * sdot = -sdot: the middle gains -3 sdot.
        speed[0] = Some(SpeedDependence {
            dq: -1.0,
            viscous: 3.0,
            law: None,
        });
        Ok(())
    }
}

fn line_path() -> Arc<dyn Path> {
    Arc::new(CubicSpline::not_a_knot(&[0.0, 1.0], &[vec![0.0], vec![1.0]]).unwrap())
}

/// `|u| <= umax` and `x <= xmax` as canonical constraints.
fn box_limits(problem: Problem, umax: f64, xmax: f64) -> Problem {
    let acc = CanonicalConstraint::new(
        "path_acceleration",
        vec!["u".into()],
        Order::Second,
        Discretization::Collocation,
        Arc::new(move |_p: &PathPoint, rows: &mut [Row]| {
            rows[0] = Row {
                a: 1.0,
                b: 0.0,
                c: 0.0,
                lo: -umax,
                hi: umax,
            };
        }),
    );
    let speed = CanonicalConstraint::new(
        "path_speed",
        vec!["x".into()],
        Order::First,
        Discretization::Collocation,
        Arc::new(move |_p: &PathPoint, rows: &mut [Row]| {
            rows[0] = Row {
                a: 0.0,
                b: 1.0,
                c: 0.0,
                lo: f64::NEG_INFINITY,
                hi: xmax,
            };
        }),
    );
    problem
        .with_constraint(Arc::new(acc))
        .with_constraint(Arc::new(speed))
}

/// Whether `x` at `s` lies strictly inside the island.
fn in_island(s: f64, x: f64) -> bool {
    let c = 2.0 + 20.0 * (s - 0.5) * (s - 0.5);
    let sd = x.max(0.0).sqrt();
    sd * sd - 3.0 * sd + c < -1e-9
}

#[test]
fn islands_of_inadmissibility_are_avoided() {
    let problem = box_limits(Problem::new(line_path()), 4.0, 6.0).with_constraint(Arc::new(Island));
    let set = admissible_set(&problem, 0.5).unwrap();
    eprintln!("A(0.5) = {set:?}");
    assert_eq!(set.len(), 2, "{set:?}");
    assert!((set[0][1] - 1.0).abs() < 1e-9 && (set[1][0] - 4.0).abs() < 1e-9);
    assert_eq!(admissible_set(&problem, 0.3).unwrap().len(), 1);
    let mvc = max_velocity_curve(&problem, &[0.3, 0.5]).unwrap();
    assert!((mvc[0] - 6.0).abs() < 1e-12 && (mvc[1] - 6.0).abs() < 1e-12);

    // From rest to rest: the maximum-acceleration arc x = 8 s would run into the island, which
    // cannot be passed above (its top rises faster than the acceleration limit allows), so the
    // profile brakes and passes below it.
    let mut t = Vec::new();
    for max_step in [2.5e-4, 6.25e-5] {
        let r = ni(
            &problem,
            200,
            &NiSettings {
                max_step,
                ..NiSettings::default()
            },
        );
        let c = curve(&r);
        let (vx, vu) = curve_violations(&problem, c);
        let (vm, at) = mid_violations(&problem, c);
        let inside = (0..c.s.len())
            .filter(|&k| in_island(c.s[k], c.x[k]))
            .count();
        let k_mid = c.s.partition_point(|&s| s < 0.5);
        eprintln!(
            "island, rest to rest, max_step {max_step}: T = {:.7}, x(0.5) = {:.6}, violations x {vx:.1e}, u {vu:.1e}, between points {vm:.1e} at {at:.4}, points inside the island {inside}",
            c.duration(),
            c.x[k_mid]
        );
        assert_eq!(inside, 0);
        assert!(vx < 1e-7 && vu < 1e-6 && vm < 1e-4);
        assert!(c.x[k_mid] <= 1.0 + 1e-9, "x(0.5) = {}", c.x[k_mid]);
        t.push(c.duration());
    }
    // Without the island the bang-bang profile takes exactly 1 s.
    assert!(t[0] > 1.05, "the island must cost time: {t:?}");
    assert!((t[0] - t[1]).abs() < 1e-4 * t[1], "{t:?}");

    // Fast boundary speeds (x = 5 at both ends): the profile can pass above the island, and the
    // controllable sets have two components (below and above the island).
    let fast = box_limits(Problem::new(line_path()), 4.0, 6.0)
        .with_constraint(Arc::new(Island))
        .with_boundary(5f64.sqrt(), 5f64.sqrt());
    let r = ni(&fast, 200, &NiSettings::default());
    let c = curve(&r);
    let (vx, vu) = curve_violations(&fast, c);
    let inside = (0..c.s.len())
        .filter(|&k| in_island(c.s[k], c.x[k]))
        .count();
    let k_mid = c.s.partition_point(|&s| s < 0.5);
    eprintln!(
        "island, x = 5 at the ends: T = {:.7}, x(0.5) = {:.6}, max intervals per controllable set {}, violations x {vx:.1e}, u {vu:.1e}",
        c.duration(),
        c.x[k_mid],
        r.stats.max_intervals
    );
    assert_eq!(inside, 0);
    assert!(vx < 1e-7 && vu < 1e-6);
    assert!(r.stats.max_intervals >= 2, "{:?}", r.stats);
    assert!(
        c.x[k_mid] >= 4.0 - 1e-9,
        "the profile passes above: x(0.5) = {}",
        c.x[k_mid]
    );
}

#[test]
fn dynamic_singularity_on_the_mvc() {
    // |u| <= 1 and the row |(s - 0.5) u + x| <= 0.5, singular at s = 0.5 (a = 0): the MVC is
    // 0.5 + |s - 0.5| near s = 0.5, a V whose bottom the profile must pass on the singular arc.
    // Optimum: accelerate (x = 2 s) to x = 0.5, hold x = 0.5 (u = 0) through the singular point,
    // brake from s = 0.75: T* = 3 / sqrt(2).
    let singular = CanonicalConstraint::new(
        "singular",
        vec!["row".into()],
        Order::Second,
        Discretization::Collocation,
        Arc::new(|p: &PathPoint, rows: &mut [Row]| {
            rows[0] = Row {
                a: p.s - 0.5,
                b: 1.0,
                c: 0.0,
                lo: -0.5,
                hi: 0.5,
            };
        }),
    );
    let problem =
        box_limits(Problem::new(line_path()), 1.0, 100.0).with_constraint(Arc::new(singular));
    let exact = 3.0 / 2f64.sqrt();
    let mut errors = Vec::new();
    for n in [100usize, 101, 400] {
        let r = ni(&problem, n, &NiSettings::default());
        let c = curve(&r);
        let p = r.outcome.profile().unwrap();
        let (vx, vu) = curve_violations(&problem, c);
        let (vm, at) = mid_violations(&problem, c);
        let t_ra = ra_duration(&problem, n);
        let kinds: Vec<(String, SwitchKind)> = p
            .switch_points
            .iter()
            .map(|sp| (format!("{:.4}", sp.s), sp.kind))
            .collect();
        eprintln!(
            "singular N={n}: T_NI = {:.8} (exact {exact:.8}, rel err {:.1e}), T_RA = {t_ra:.6}; violations x {vx:.1e}, u {vu:.1e}, between points {vm:.1e} at {at:.4}; switch points {kinds:?}",
            c.duration(),
            (c.duration() - exact) / exact
        );
        assert!(vx < 1e-7 && vu < 1e-6 && vm < 1e-3);
        assert!(
            p.switch_points
                .iter()
                .any(|sp| sp.kind == SwitchKind::Singular && (sp.s - 0.5).abs() < 0.01),
            "no singular switching point at s = 0.5: {kinds:?}"
        );
        assert!(
            p.switch_points
                .iter()
                .any(|sp| sp.kind == SwitchKind::AccelToDecel && (sp.s - 0.75).abs() < 0.01),
            "no braking switch at s = 0.75: {kinds:?}"
        );
        errors.push((c.duration() - exact).abs() / exact);
        // RA converges to the same answer.
        assert!((t_ra - exact).abs() < 2.0 / n as f64, "RA {t_ra}");
    }
    assert!(errors.iter().all(|e| *e < 1e-6), "{errors:?}");
}

#[test]
fn path_speed_through_zero() {
    // Waypoints on a line in joint space with a repeated one: q(s) = q0 + d phi(s) where phi is
    // the cubic through (0, 0), (1/3, 1/2), (2/3, 1/2), (1, 1); phi' = 0 at s = 0.5 +- 0.0962,
    // where every joint stops and the path reverses in joint space.
    for seed in [1u64, 2, 4] {
        let base = random_problem(seed, &RandomProblemOptions::default()).unwrap();
        let model = base.model.clone().unwrap();
        let n = model.dof();
        let q0: Vec<f64> = (0..n).map(|j| 0.3 - 0.2 * j as f64).collect();
        let d: Vec<f64> = (0..n).map(|j| 0.8 + 0.1 * j as f64).collect();
        let w = [0.0, 0.5, 0.5, 1.0];
        let waypoints: Vec<Vec<f64>> = w
            .iter()
            .map(|wk| (0..n).map(|j| q0[j] + d[j] * wk).collect())
            .collect();
        let spline =
            CubicSpline::not_a_knot(&[0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0], &waypoints).unwrap();
        let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let s_stop = 0.5 - (0.125f64 / 13.5).sqrt();
        spline.eval(s_stop, &mut q, &mut dq, &mut ddq);
        let speed = dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(speed < 1e-9, "q' = {dq:?} at s = {s_stop}");
        let problem = problem_on_path(model, Arc::new(spline), 1.6);
        // Seed 4 once made RA's forward pass fail at N = 400 (a numerically empty stage just
        // before the stop); RA now backs off to the exact vertex.
        let d = compare_with_ra(&format!("zero path speed, seed {seed}"), &problem);
        assert!(d[2] < d[0], "{d:?}");
        let r = ni(&problem, 400, &NiSettings::default());
        let c = curve(&r);
        let (vx, vu) = curve_violations(&problem, c);
        let (vm, at) = mid_violations(&problem, c);
        // The stop is an integration point, where x is bounded by the rows with a = 0.
        let k = c.s.partition_point(|&s| s < s_stop - 1e-9);
        eprintln!(
            "zero path speed, seed {seed}: stop at s = {:.9}, x there {:.6} (MVC {:.6}); violations x {vx:.1e}, u {vu:.1e}, between points {vm:.1e} at {at:.4}",
            c.s[k], c.x[k], c.mvc[k]
        );
        assert!((c.s[k] - s_stop).abs() < 1e-9, "{} vs {s_stop}", c.s[k]);
        assert!(c.x[k].is_finite() && c.x[k] > 0.0 && c.x[k] <= c.mvc[k] * (1.0 + 1e-12));
        assert!(vx < 1e-7 && vu < 1e-6 && vm < 1e-3);
    }
}

#[test]
fn corners_stop_the_path() {
    // A polyline in joint space: q' jumps at s = 0.5, where x must be 0.
    let pp = PiecewisePolynomial::from_scipy(
        &[0.0, 0.5, 1.0],
        &[
            vec![vec![2.0, 1.0], vec![1.0, 2.0]],
            vec![vec![0.0, 0.0], vec![1.0, 0.5]],
        ],
    )
    .unwrap();
    assert_eq!(pp.breakpoints(), vec![0.5]);
    let names = vec!["j0".to_string(), "j1".to_string()];
    let problem = Problem::new(Arc::new(pp))
        .with_constraint(Arc::new(JointVelocity::symmetric(
            names.clone(),
            &[1.0, 1.0],
        )))
        .with_constraint(Arc::new(JointAcceleration::symmetric(names, &[2.0, 3.0])));
    let d = compare_with_ra("corner", &problem);
    assert!(d[2] < d[0], "{d:?}");
    for n in [100usize, 99] {
        let r = ni(&problem, n, &NiSettings::default());
        let c = curve(&r);
        let k = c.s.iter().position(|&s| s == 0.5).unwrap();
        assert_eq!(c.x[k], 0.0, "N={n}: x at the corner");
        assert!(c.x[k - 1] > 0.0 && c.x[k + 1] > 0.0);
        let p = r.outcome.profile().unwrap();
        assert!(
            p.switch_points
                .iter()
                .any(|sp| sp.kind == SwitchKind::Discontinuous && (sp.s - 0.5).abs() < 0.01),
            "N={n}: {:?}",
            p.switch_points
        );
        if n == 100 {
            assert_eq!(p.x[50], 0.0);
        }
    }
}

#[test]
fn nonzero_boundary_speeds() {
    let opts = RandomProblemOptions {
        sd_start: 0.05,
        sd_end: 0.04,
        acceleration: true,
        ..RandomProblemOptions::default()
    };
    let problem = random_problem(3, &opts).unwrap();
    let d = compare_with_ra("boundary speeds 0.05 / 0.04", &problem);
    assert!(d[2] < d[0], "{d:?}");
    let r = ni(&problem, 300, &NiSettings::default());
    let p = r.outcome.profile().unwrap();
    assert!((p.x[0] - 0.0025).abs() < 1e-15, "{}", p.x[0]);
    assert!((p.x[300] - 0.0016).abs() < 1e-15, "{}", p.x[300]);

    let grid = Grid::uniform((0.0, 1.0), 300).unwrap();
    for (start, end, gridpoint, what) in
        [(1e3, 0.0, 0, "start speed"), (0.0, 1e3, 300, "end speed")]
    {
        let opts = RandomProblemOptions {
            sd_start: start,
            sd_end: end,
            ..RandomProblemOptions::default()
        };
        let problem = random_problem(3, &opts).unwrap();
        match solve_ni(&problem, &grid, &NiSettings::default()).unwrap() {
            Outcome::Infeasible(inf) => {
                eprintln!("{what} 1000: {inf:?}");
                assert_eq!(inf.gridpoint, Some(gridpoint));
                assert!(inf.message.contains(what), "{}", inf.message);
            }
            Outcome::Solved(_) => panic!("a {what} of 1000 must be infeasible"),
        }
    }
}

#[test]
fn infeasible_problems_say_where() {
    // Torque limits below gravity somewhere on the path.
    let mut found = 0;
    for seed in 0..12u64 {
        let opts = RandomProblemOptions {
            torque_margin: 0.6,
            ..RandomProblemOptions::default()
        };
        let problem = random_problem(seed, &opts).unwrap();
        let grid = Grid::uniform((0.0, 1.0), 200).unwrap();
        let ra = solve_ra(&problem, &grid, &RaSettings::default())
            .unwrap()
            .outcome;
        let ni = solve_ni(&problem, &grid, &NiSettings::default()).unwrap();
        match (&ni, &ra) {
            (Outcome::Infeasible(a), Outcome::Infeasible(b)) => {
                found += 1;
                eprintln!(
                    "seed {seed}: NI at s = {:.5} (gridpoint {:?}, {:?}): {}\n         RA at s = {:.5} ({:?})",
                    a.s, a.gridpoint, a.constraint, a.message, b.s, b.constraint
                );
                assert!(a.s >= 0.0 && a.s <= 1.0);
                assert!(a.message.contains("s = "), "{}", a.message);
                let c = a.constraint.as_deref().unwrap_or("");
                assert!(c.starts_with("joint_torque["), "{c}");
                // Both find out on the backward pass, NI between RA's gridpoints.
                assert!((a.s - b.s).abs() <= 2.0 / 200.0, "NI {} vs RA {}", a.s, b.s);
            }
            (Outcome::Solved(_), Outcome::Solved(_)) => {}
            _ => panic!("seed {seed}: NI {ni:?} and RA {ra:?} disagree on feasibility"),
        }
    }
    assert!(found >= 3, "only {found} infeasible seeds");
}

#[test]
fn large_grids() {
    let loaded = load_problem_file(fixture("topp/problems/b2_panda_vat_tight.json")).unwrap();
    let r = ni(&loaded.problem, 10_000, &NiSettings::default());
    let p = r.outcome.profile().unwrap();
    let t_curve = curve(&r).duration();
    eprintln!(
        "b2_panda_vat_tight N=10000: profile T = {:.7}, curve T = {t_curve:.7}, {} steps",
        p.duration(),
        r.stats.steps
    );
    assert_eq!(p.x.len(), 10_001);
    // The gap is the grid's discretization error (7.5e-5 of T measured at N = 10000).
    assert!((p.duration() - t_curve).abs() < 2e-4 * t_curve);
    assert_eq!(r.stats.unfit_stages, 0);
    assert!((t_curve - 6.63668).abs() < 1e-4 * 6.6367, "{t_curve}");
    let problem = random_problem(2, &RandomProblemOptions::default()).unwrap();
    let r = ni(&problem, 50_000, &NiSettings::default());
    let p = r.outcome.profile().unwrap();
    assert!(p.x.iter().all(|x| x.is_finite() && *x >= 0.0));
    assert!(p.x[1..50_000].iter().all(|x| *x > 0.0));
    eprintln!("random seed 2 N=50000: T = {:.7}", p.duration());
}

#[test]
fn bad_settings_and_grids_are_errors() {
    let problem = random_problem(0, &RandomProblemOptions::default()).unwrap();
    let grid = Grid::uniform((0.0, 1.0), 50).unwrap();
    let with = |edit: fn(&mut NiSettings)| {
        let mut s = NiSettings::default();
        edit(&mut s);
        s
    };
    for (settings, field) in [
        (with(|s| s.max_step = 0.0), "max_step"),
        (with(|s| s.max_step = f64::NAN), "max_step"),
        (with(|s| s.min_substeps = 0), "min_substeps"),
        (with(|s| s.stiffness_limit = -1.0), "stiffness_limit"),
        (with(|s| s.max_intervals = 0), "max_intervals"),
    ] {
        match solve_ni(&problem, &grid, &settings) {
            Err(ToppError::BadValue { what, .. }) => assert!(what.contains(field), "{what}"),
            other => panic!("{field}: {other:?}"),
        }
    }
    let outside = Grid::uniform((0.0, 1.5), 50).unwrap();
    assert!(matches!(
        solve_ni(&problem, &outside, &NiSettings::default()),
        Err(ToppError::Grid(_))
    ));
    let too_many = NiSettings {
        max_steps: 1000,
        ..NiSettings::default()
    };
    assert!(matches!(
        solve_ni(&problem, &grid, &too_many),
        Err(ToppError::Unsupported(_))
    ));
}

#[test]
fn robustness_sweep() {
    // Random robots, limits, torque-speed laws and boundary speeds: NI never fails numerically,
    // solves whenever RA solves (constant limits), and its curve is feasible.
    let mut solved = 0;
    for seed in 0..cases() * 3 {
        let mut rng = tandem_model::sample::SplitMix64::new(seed ^ 0xA11CE);
        let dof = 2 + (rng.next_u64() % 6) as usize;
        let law = match rng.next_u64() % 3 {
            0 => None,
            1 => Some(1.2 + 3.0 * rng.uniform(0.0, 1.0)),
            _ => Some(5.0 + 50.0 * rng.uniform(0.0, 1.0)),
        };
        let moving = rng.next_u64().is_multiple_of(3);
        let opts = RandomProblemOptions {
            dof,
            waypoints: 3 + (rng.next_u64() % 5) as usize,
            acceleration: rng.next_u64().is_multiple_of(2),
            torque_margin: 1.2 + rng.uniform(0.0, 1.5),
            speed_law: law,
            sd_start: if moving { rng.uniform(0.0, 0.05) } else { 0.0 },
            sd_end: if moving { rng.uniform(0.0, 0.05) } else { 0.0 },
            ..RandomProblemOptions::default()
        };
        let problem = random_problem(seed, &opts).unwrap();
        let grid = uniform(&problem, 200);
        let r = solve_ni_detailed(&problem, &grid, &NiSettings::default()).unwrap();
        let ra = if law.is_none() {
            Some(
                solve_ra(&problem, &grid, &RaSettings::default())
                    .unwrap()
                    .outcome,
            )
        } else {
            None
        };
        match (&r.outcome, &ra) {
            (Outcome::Solved(p), _) => {
                solved += 1;
                let (vx, vu) = curve_violations(&problem, curve(&r));
                let t_ra = ra.as_ref().and_then(|o| o.profile()).map(|q| q.duration());
                eprintln!(
                    "sweep seed {seed}: dof {dof} law {law:?} acc {} sd {:.3}/{:.3}: T_NI {:.5} T_RA(200) {t_ra:?} violations {vx:.1e} {vu:.1e} recovered {:.1e}",
                    opts.acceleration,
                    opts.sd_start,
                    opts.sd_end,
                    p.duration(),
                    r.stats.max_recovery
                );
                assert!(
                    vx < 1e-7 && vu < 1e-6,
                    "seed {seed}: violations {vx:.2e} {vu:.2e}"
                );
            }
            (Outcome::Infeasible(inf), ra) => {
                eprintln!(
                    "sweep seed {seed}: dof {dof} law {law:?}: NI infeasible: {}",
                    inf.message
                );
                assert!(
                    !inf.message.contains("numerical failure"),
                    "seed {seed}: {}",
                    inf.message
                );
                if let Some(Outcome::Solved(_)) = ra {
                    panic!("seed {seed}: RA solves but NI says {inf:?}");
                }
            }
        }
    }
    assert!(solved >= cases(), "only {solved} solved");
}

/// q = (s, 0.5 sin(2 pi s)) with joint acceleration limits (1, 4): an MVC with tangent points
/// and with singular points where q2' = 0.
fn wave_problem() -> Problem {
    let m = 201;
    let knots: Vec<f64> = (0..m).map(|i| i as f64 / (m - 1) as f64).collect();
    let waypoints: Vec<Vec<f64>> = knots
        .iter()
        .map(|&s| vec![s, 0.5 * (2.0 * std::f64::consts::PI * s).sin()])
        .collect();
    let path = CubicSpline::not_a_knot(&knots, &waypoints).unwrap();
    let names = vec!["j0".to_string(), "j1".to_string()];
    Problem::new(Arc::new(path))
        .with_constraint(Arc::new(JointAcceleration::symmetric(
            names.clone(),
            &[1.0, 4.0],
        )))
        .with_constraint(Arc::new(JointVelocity::symmetric(names, &[3.0, 3.0])))
}

#[test]
fn tangent_switch_points_touch_the_mvc_where_the_slopes_agree() {
    // At a tangent switching point the profile touches the MVC and the MVC's slope equals
    // 2 u*, u* the only admissible acceleration on the MVC: g(s) = mvc'(s) - 2 u*(s) has a zero
    // (or a jump across zero, at spline knots) within a few integration steps of it.
    let mut checked = 0;
    for seed in 0..cases().max(4) * 2 {
        let opts = RandomProblemOptions {
            dof: 2 + (seed as usize % 4),
            acceleration: seed % 2 == 1,
            speed_law: Some(3.0),
            ..RandomProblemOptions::default()
        };
        let problem = random_problem(seed, &opts).unwrap();
        let r = ni(&problem, 400, &NiSettings::default());
        let c = curve(&r);
        let p = r.outcome.profile().unwrap();
        let mut ev = Evaluator::new(&problem).unwrap();
        let mut pr = PointRows::default();
        for sp in p
            .switch_points
            .iter()
            .filter(|sp| sp.kind == SwitchKind::Tangent)
        {
            let k = c.s.partition_point(|&s| s < sp.s);
            let h = c.s[k + 1] - c.s[k];
            let d = 1e-6;
            let g: Vec<f64> = (-6..=6)
                .map(|j| {
                    let s = sp.s + j as f64 * h / 2.0;
                    let m = max_velocity_curve(&problem, &[s - d, s, s + d]).unwrap();
                    ev.eval_point(s, &mut pr).unwrap();
                    let u = pr.u_bounds(m[1]).unwrap();
                    (m[2] - m[0]) / (2.0 * d) - 2.0 * u.hi
                })
                .collect();
            let touch = (c.x[k] - c.mvc[k]).abs() / c.mvc[k];
            let crosses = g.windows(2).any(|w| w[0] * w[1] <= 0.0);
            eprintln!(
                "seed {seed}: tangent at s = {:.5}: |x - mvc| / mvc = {touch:.1e}, mvc' - 2 u* around it: {:.3?}",
                sp.s, g
            );
            assert!(
                touch < 1e-6,
                "seed {seed}: the profile does not touch the MVC at {}",
                sp.s
            );
            assert!(
                crosses,
                "seed {seed}: no slope agreement near {}: {g:?}",
                sp.s
            );
            checked += 1;
        }
    }
    assert!(checked >= 2, "only {checked} tangent points found");
}

/// Worst excess of a profile's constant stage accelerations over the rows at both ends of
/// their stages (rows from the right at a stage's start, from the left at its end, and the
/// first-order bounds), as a fraction of the bound; at a stage's end only the rows with
/// interpolation discretization, as the checker and the planners impose them.
fn worst_end_excess(problem: &Problem, p: &tandem_topp::Profile) -> f64 {
    let mut ev = Evaluator::new(problem).unwrap();
    let mut pr = PointRows::default();
    let mut w: f64 = 0.0;
    let n = p.u.len();
    for i in 0..n {
        for (g, end) in [(i, false), (i + 1, true)] {
            if end {
                ev.eval_point_left(p.grid[g], &mut pr).unwrap();
                let rows = std::mem::take(&mut pr.rows);
                let ids = std::mem::take(&mut pr.ids);
                let speed = std::mem::take(&mut pr.speed);
                for ((r, id), sp) in rows.into_iter().zip(ids).zip(speed) {
                    let d = problem.constraints[id.constraint].discretization();
                    if d == Discretization::Interpolation {
                        pr.rows.push(r);
                        pr.ids.push(id);
                        pr.speed.push(sp);
                    }
                }
            } else {
                ev.eval_point(p.grid[g], &mut pr).unwrap();
            }
            let x = p.x[g];
            let xs = pr.x_hi.abs().max(1e-12);
            w = w.max((x - pr.x_hi) / xs).max((pr.x_lo - x) / xs);
            match pr.u_bounds(x) {
                Ok(b) => {
                    let scale = b.lo.abs().max(b.hi.abs()).max(1.0);
                    let e = (b.lo - p.u[i]).max(p.u[i] - b.hi).max(0.0) / scale;
                    if e > 1e-9 {
                        eprintln!(
                            "DBG stage {i} of {n} end {end} x {x} u {} bounds {:?}",
                            p.u[i], b
                        );
                    }
                    w = w.max(e);
                }
                Err(_) => w = w.max(1.0),
            }
        }
    }
    w
}

#[test]
fn output_profile_at_the_gridpoints() {
    // The output profile has one constant acceleration u_i per stage. The curve's own samples
    // would give the stage mean of u, which breaks the bound at one end of the stage by
    // O(Delta); the output is lowered until every stage holds at both ends (the checker's
    // gridpoint test), and stays within the discretization error of the curve.
    let mut cases: Vec<(String, Problem)> = Vec::new();
    for name in ["b2_panda_vat_tight", "c_ur5_vt"] {
        let file = format!("topp/problems/{name}.json");
        cases.push((
            name.into(),
            load_problem_file(fixture(&file)).unwrap().problem,
        ));
    }
    for seed in 0..4u64 {
        cases.push((
            format!("random seed {seed}"),
            random_problem(seed, &RandomProblemOptions::default()).unwrap(),
        ));
    }
    for seed in 0..2u64 {
        let opts = RandomProblemOptions {
            speed_law: Some(1.5),
            ..RandomProblemOptions::default()
        };
        cases.push((
            format!("random seed {seed}, torque-speed law"),
            random_problem(seed, &opts).unwrap(),
        ));
    }
    for (name, problem) in &cases {
        let mut gaps = Vec::new();
        for n in [100usize, 400, 1600] {
            let r = ni(problem, n, &NiSettings::default());
            let p = r.outcome.profile().unwrap();
            let w = worst_end_excess(problem, p);
            let t_curve = curve(&r).duration();
            let gap = (p.duration() - t_curve).abs() / t_curve;
            eprintln!(
                "{name} N={n}: worst excess at stage ends {w:.1e}, {} samples lowered, T {:.6} vs curve {t_curve:.6} ({gap:.1e})",
                r.stats.gridpoints_lowered,
                p.duration()
            );
            assert!(w < 1e-9, "{name} N={n}: {w:e}");
            assert_eq!(r.stats.unfit_stages, 0, "{name} N={n}");
            gaps.push(gap);
        }
        // First order in the stage length: N 16 times larger, gap at least 4 times smaller
        // (measured 14 to 150 times).
        assert!(gaps[2] < gaps[1] && gaps[1] < gaps[0], "{name}: {gaps:?}");
        assert!(
            gaps[2] < gaps[0] / 4.0 && gaps[2] < 5e-3,
            "{name}: {gaps:?}"
        );
    }
}

#[test]
fn joint_reversals_are_singular_points() {
    // Joint 2 of q = (s, 0.5 sin(2 pi s)) reverses at s = 0.25 and 0.75, where its
    // acceleration row's a = q2' vanishes: the MVC has its V there and the profile passes on the
    // singular arc.
    let problem = wave_problem();
    let d = compare_with_ra("wave", &problem);
    assert!(d[1] < d[0] && d[2] < d[1], "{d:?}");
    let r = ni(&problem, 400, &NiSettings::default());
    let p = r.outcome.profile().unwrap();
    for s_rev in [0.25, 0.75] {
        assert!(
            p.switch_points
                .iter()
                .any(|sp| sp.kind == SwitchKind::Singular && (sp.s - s_rev).abs() < 1e-3),
            "no singular point at {s_rev}: {:?}",
            p.switch_points
        );
    }
}
