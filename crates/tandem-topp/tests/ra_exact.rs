//! RA's exact refinement ([`RaSettings::exact`]) against an independent reference: the optimum
//! of the same discretized problem by Kelley's cutting-plane method on its epigraph form,
//! minimize `sum_i t_i` subject to `t_i` above tangent planes of `2 Delta_i / (sqrt(x_i) +
//! sqrt(x_(i+1)))` and every stage row, solved as a sequence of LPs with tandem-lp's dense
//! bounded simplex until the LP's bound and the time of its point agree to 1e-9. The rows are
//! assembled here from the grid's rows, not through the planner.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use tandem_fixtures::fixture;
use tandem_lp::{DenseLp, DenseProblem, DenseSettings, DenseStatus};
use tandem_topp::planners::{DpSettings, RaSettings, Refinement, solve_dp, solve_ra};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::sample::{RandomProblemOptions, random_problem};
use tandem_topp::{Grid, GridRows, Problem, Profile};

const FIXTURES: [&str; 3] = ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"];

fn fixture_problem(name: &str) -> Problem {
    load_problem_file(fixture(&format!("topp/problems/{name}.json")))
        .unwrap()
        .problem
}

fn settings(exact: bool) -> RaSettings {
    RaSettings {
        exact,
        ..RaSettings::default()
    }
}

/// RA's profile (exact or greedy) and what the refinement did.
fn ra(problem: &Problem, grid: &Grid, exact: bool) -> (Profile, Refinement) {
    let r = solve_ra(problem, grid, &settings(exact)).unwrap();
    (r.outcome.profile().unwrap().clone(), r.refinement)
}

/// The rows of stage `i` as `lo <= p x_i + q x_(i+1) <= hi`: every second-order row at `s_i`
/// with `u = (x_(i+1) - x_i) / (2 Delta)`, interpolated rows also at `s_(i+1)` (left limits).
fn stage_rows(rows: &GridRows, i: usize) -> Vec<([f64; 2], f64, f64)> {
    let d2 = 2.0 * rows.grid.delta(i);
    let mut out = Vec::new();
    for k in 0..rows.m {
        let r = rows.row(i, k);
        out.push(([r.b - r.a / d2, r.a / d2], r.lo - r.c, r.hi - r.c));
        if rows.interpolated[k] {
            let r = rows.row_from_left(i + 1, k);
            out.push(([-r.a / d2, r.a / d2 + r.b], r.lo - r.c, r.hi - r.c));
        }
    }
    out
}

/// The largest violation of the discretized problem by `x`: each row's excess relative to
/// its bound's size (at least 1), first-order bounds relative to the bound.
fn violation(rows: &GridRows, x: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for (i, &xi) in x.iter().enumerate() {
        worst = worst
            .max((xi - rows.x_hi[i]) / rows.x_hi[i].max(1e-12))
            .max(rows.x_lo[i] - xi)
            .max(-xi);
    }
    for i in 0..rows.grid.stages() {
        for (c, lo, hi) in stage_rows(rows, i) {
            let v = c[0] * x[i] + c[1] * x[i + 1];
            let size = |b: f64| if b.is_finite() { b.abs().max(1.0) } else { 1.0 };
            worst = worst.max((v - hi) / size(hi)).max((lo - v) / size(lo));
        }
    }
    worst
}

/// `2 Delta / (sqrt a + sqrt b)` and its gradient.
fn stage_time(delta: f64, a: f64, b: f64) -> (f64, [f64; 2]) {
    let s = a.sqrt() + b.sqrt();
    let g = 2.0 * delta / s;
    let common = -delta / (s * s);
    (g, [common / a.sqrt(), common / b.sqrt()])
}

/// The optimum of the discretized problem by Kelley's method: `(lower bound, time of the last
/// LP point, cut rounds)`, the two within 1e-9 of each other.
fn kelley(problem: &Problem, grid: &Grid) -> (f64, f64, usize) {
    let rows = GridRows::build(problem, grid).unwrap();
    let n = grid.stages();
    let nv = 2 * n + 1; // x_0 ..= x_N, then t_0 .. t_(N-1)
    let (x0, xn) = (
        problem.sd_start * problem.sd_start,
        problem.sd_end * problem.sd_end,
    );
    let mut var_lo: Vec<f64> = (0..=n).map(|i| rows.x_lo[i]).collect();
    let mut var_hi: Vec<f64> = (0..=n).map(|i| rows.x_hi[i]).collect();
    (var_lo[0], var_hi[0], var_lo[n], var_hi[n]) = (x0, x0, xn, xn);
    let fixed = |lo: &[f64], hi: &[f64], i: usize| lo[i] == hi[i];
    let is_fixed: Vec<bool> = (0..=n).map(|i| fixed(&var_lo, &var_hi, i)).collect();
    var_lo.extend(std::iter::repeat_n(0.0, n));
    var_hi.extend(std::iter::repeat_n(f64::INFINITY, n));
    let (mut a, mut row_lo, mut row_hi) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..n {
        for (c, lo, hi) in stage_rows(&rows, i) {
            let mut row = vec![0.0; nv];
            row[i] = c[0];
            row[i + 1] = c[1];
            a.extend_from_slice(&row);
            row_lo.push(lo);
            row_hi.push(hi);
        }
    }
    let mut c = vec![0.0; nv];
    c[n + 1..].fill(1.0);
    let max_rounds = 400;
    let mut lp = DenseLp::new(nv, row_lo.len() + max_rounds * n);
    let st = DenseSettings::default();
    let scale = var_hi[..=n]
        .iter()
        .filter(|v| v.is_finite())
        .fold(1.0_f64, |m, v| m.max(*v));
    for round in 0..max_rounds {
        let p = DenseProblem {
            c: &c,
            a: &a,
            row_lo: &row_lo,
            row_hi: &row_hi,
            var_lo: &var_lo,
            var_hi: &var_hi,
        };
        let sol = lp.solve(&p, &st).unwrap();
        assert_eq!(sol.status, DenseStatus::Optimal, "round {round}");
        let lower = sol.objective;
        let y = sol.y.to_vec();
        let mut upper = 0.0;
        let mut cuts = Vec::new();
        for i in 0..n {
            let delta = grid.delta(i);
            // The tangent plane at the LP point (moved off 0 where a free value is 0, where the
            // gradient is infinite: a tangent anywhere is a valid cut); in a fixed value the
            // stage time is a function of the other value alone.
            let at = |j: usize| {
                if is_fixed[j] {
                    y[j]
                } else {
                    y[j].max(1e-9 * scale)
                }
            };
            let (pa, pb) = (at(i), at(i + 1));
            let (g, mut grad) = stage_time(delta, pa, pb);
            upper += stage_time(delta, y[i].max(0.0), y[i + 1].max(0.0)).0;
            let mut rhs = -g;
            for (side, j, p) in [(0, i, pa), (1, i + 1, pb)] {
                if is_fixed[j] {
                    grad[side] = 0.0;
                } else {
                    rhs += grad[side] * p;
                }
            }
            if g > y[n + 1 + i] * (1.0 + 1e-12) {
                cuts.push((i, grad, rhs));
            }
        }
        if upper.is_finite() && upper - lower <= 1e-9 * upper {
            return (lower, upper, round);
        }
        for (i, grad, rhs) in cuts {
            let mut row = vec![0.0; nv];
            row[i] = grad[0];
            row[i + 1] = grad[1];
            row[n + 1 + i] = -1.0;
            a.extend_from_slice(&row);
            row_lo.push(f64::NEG_INFINITY);
            row_hi.push(rhs);
        }
    }
    panic!("Kelley's method did not converge in {max_rounds} rounds");
}

/// Checks an exact RA profile against the reference and the discretized problem, and returns
/// `(T exact, T greedy)`.
fn check_case(label: &str, problem: &Problem, n: usize) -> (f64, f64) {
    let grid = Grid::uniform(problem.path.domain(), n).unwrap();
    let rows = GridRows::build(problem, &grid).unwrap();
    let (exact, how) = ra(problem, &grid, true);
    let (greedy, _) = ra(problem, &grid, false);
    let (lower, upper, rounds) = kelley(problem, &grid);
    let t = exact.duration();
    eprintln!(
        "{label} N={n}: exact {t:.9} s, greedy {:.9} s ({:+.2e}), Kelley [{lower:.9}, {upper:.9}] in {rounds} rounds, {how:?}",
        greedy.duration(),
        greedy.duration() / t - 1.0
    );
    assert!(
        (t / upper - 1.0).abs() <= 1e-6,
        "{label} N={n}: exact RA {t} vs Kelley {upper}"
    );
    // Never below the cutting planes' lower bound (beyond the LP's tolerance).
    assert!(
        t >= lower * (1.0 - 1e-8),
        "{label} N={n}: {t} below {lower}"
    );
    assert!(t <= greedy.duration(), "{label} N={n}: exact above greedy");
    let v = violation(&rows, &exact.x);
    assert!(
        v <= 1e-9,
        "{label} N={n}: the profile violates a row by {v:.2e}"
    );
    // The profile's pieces agree: u from x, the ends, one binding per stage.
    for i in 0..n {
        let u = (exact.x[i + 1] - exact.x[i]) / (2.0 * grid.delta(i));
        assert!(
            (exact.u[i] - u).abs() <= 1e-12 * u.abs().max(1.0),
            "{label} N={n} stage {i}"
        );
    }
    assert_eq!(exact.x[0], problem.sd_start * problem.sd_start);
    assert_eq!(exact.x[n], problem.sd_end * problem.sd_end);
    assert_eq!(exact.binding.len(), n);
    assert_eq!(exact.controllable_sets.len(), n + 1);
    (t, greedy.duration())
}

#[test]
fn exact_ra_is_the_optimum_of_the_discretized_fixture_problems() {
    let mut strictly = 0;
    for name in FIXTURES {
        let problem = fixture_problem(name);
        for n in [10, 20, 30, 40] {
            let (t, t_greedy) = check_case(name, &problem, n);
            if t < t_greedy * (1.0 - 1e-6) {
                strictly += 1;
            }
        }
    }
    // b2_panda_vat_tight at N = 40: greedy 7.3134 s, exact 6.7476 s.
    let problem = fixture_problem("b2_panda_vat_tight");
    let (t, t_greedy) = check_case("b2_panda_vat_tight", &problem, 40);
    assert!(t < t_greedy * (1.0 - 0.05), "{t} vs greedy {t_greedy}");
    assert!(
        strictly >= 3,
        "greedy strictly slower in only {strictly} cases"
    );
}

#[test]
fn exact_ra_is_the_optimum_of_the_discretized_random_problems() {
    let mut strictly = 0;
    let cases = tandem_fixtures::random_cases(8);
    for seed in 0..cases {
        let problem = random_problem(seed, &RandomProblemOptions::mixed(seed)).unwrap();
        for n in [10, 25] {
            let (t, t_greedy) = check_case(&format!("random seed {seed}"), &problem, n);
            if t < t_greedy * (1.0 - 1e-6) {
                strictly += 1;
            }
        }
    }
    assert!(
        strictly >= 1,
        "greedy never strictly slower: the test cannot fail"
    );
}

/// The figure of the docs: b2_panda_vat_tight at N = 100, exact against greedy and against
/// DP, whose profiles are feasible for the same discretized problem (so DP is not below the
/// exact optimum beyond its transition test's tolerance, 1e-9 in u; 1e-7 in time as in
/// tests/dp.rs).
#[test]
fn b2_panda_vat_tight_at_100_stages() {
    let problem = fixture_problem("b2_panda_vat_tight");
    let grid = Grid::uniform(problem.path.domain(), 100).unwrap();
    let (exact, how) = ra(&problem, &grid, true);
    let (greedy, _) = ra(&problem, &grid, false);
    let dp = solve_dp(&problem, &grid, &DpSettings::default()).unwrap();
    let t_dp = dp.outcome.profile().unwrap().duration();
    let (t, t_greedy) = (exact.duration(), greedy.duration());
    eprintln!(
        "b2_panda_vat_tight N=100: exact {t:.6} s, greedy {t_greedy:.6} s ({:+.2} %), DP {t_dp:.6} s ({:+.2e}); {how:?}",
        100.0 * (t_greedy / t - 1.0),
        t_dp / t - 1.0
    );
    assert!(matches!(how, Refinement::Refined { .. }), "{how:?}");
    assert!(t < t_greedy * (1.0 - 0.01));
    assert!(t_dp >= t * (1.0 - 1e-7), "DP {t_dp} below exact RA {t}");
    assert!(t_dp <= t * (1.0 + 1e-3), "DP {t_dp} far above exact RA {t}");
}
