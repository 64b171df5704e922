//! RA on seeded random problems: solutions respect every row at the gridpoints, durations
//! converge as the grid is refined, and boundary speeds are honoured.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use tandem_topp::planners::{RaSettings, solve_ra};
use tandem_topp::sample::{RandomProblemOptions, random_problem};
use tandem_topp::{Grid, GridRows, Outcome, PointRows};

fn cases() -> u64 {
    tandem_fixtures::random_cases(20)
}

#[test]
fn random_problems_are_solved_and_feasible_at_the_gridpoints() {
    let mut solved = 0;
    for seed in 0..cases() {
        let problem = random_problem(seed, &RandomProblemOptions::mixed(seed)).unwrap();
        let grid = Grid::uniform((0.0, 1.0), 200).unwrap();
        let result = solve_ra(&problem, &grid, &RaSettings::default()).unwrap();
        let Outcome::Solved(p) = result.outcome else {
            panic!("seed {seed}: {:?}", result.outcome);
        };
        solved += 1;
        let rows = GridRows::build(&problem, &grid).unwrap();
        let mut point = PointRows::default();
        for i in 0..grid.stages() {
            rows.point(i, &mut point);
            let b = point
                .u_bounds(p.x[i])
                .unwrap_or_else(|e| panic!("seed {seed} gridpoint {i}: {e:?}"));
            let tol = 1e-7 * b.hi.abs().max(b.lo.abs()).max(1.0);
            assert!(
                p.u[i] <= b.hi + tol && p.u[i] >= b.lo - tol,
                "seed {seed} stage {i}: u {} not in [{}, {}]",
                p.u[i],
                b.lo,
                b.hi
            );
        }
        assert!(p.x[0].abs() < 1e-12 && p.x[grid.stages()].abs() < 1e-12);
        assert!(p.duration().is_finite() && p.duration() > 0.0);
    }
    assert_eq!(solved, cases());
}

#[test]
fn durations_converge_with_the_grid() {
    for seed in 0..cases().min(8) {
        let problem = random_problem(seed, &RandomProblemOptions::default()).unwrap();
        let t: Vec<f64> = [100, 400, 1600]
            .iter()
            .map(|&n| {
                let grid = Grid::uniform((0.0, 1.0), n).unwrap();
                solve_ra(&problem, &grid, &RaSettings::default())
                    .unwrap()
                    .outcome
                    .profile()
                    .unwrap()
                    .duration()
            })
            .collect();
        let (d1, d2) = ((t[0] - t[1]).abs(), (t[1] - t[2]).abs());
        eprintln!(
            "seed {seed}: T(100, 400, 1600) = {t:?}, successive differences {d1:.2e}, {d2:.2e}"
        );
        assert!(d2 <= d1 + 1e-9 * t[2], "seed {seed}: no convergence {t:?}");
        assert!(d2 < 2e-2 * t[2], "seed {seed}: {t:?}");
    }
}

#[test]
fn nonzero_boundary_speeds_are_honoured() {
    let opts = RandomProblemOptions {
        sd_start: 0.05,
        sd_end: 0.04,
        ..RandomProblemOptions::default()
    };
    let problem = random_problem(3, &opts).unwrap();
    let grid = Grid::uniform((0.0, 1.0), 300).unwrap();
    let result = solve_ra(&problem, &grid, &RaSettings::default()).unwrap();
    let p = result
        .outcome
        .profile()
        .unwrap_or_else(|| panic!("{:?}", result.outcome));
    assert!((p.x[0] - 0.0025).abs() < 1e-12);
    assert!((p.x[300] - 0.0016).abs() < 1e-9);
    // A start speed far above what the limits allow is an infeasibility at gridpoint 0.
    let opts = RandomProblemOptions {
        sd_start: 1e3,
        ..RandomProblemOptions::default()
    };
    let problem = random_problem(3, &opts).unwrap();
    match solve_ra(&problem, &grid, &RaSettings::default())
        .unwrap()
        .outcome
    {
        Outcome::Infeasible(inf) => {
            assert_eq!(inf.gridpoint, Some(0));
            assert!(inf.message.contains("start speed"), "{}", inf.message);
        }
        Outcome::Solved(_) => panic!("a start speed of 1000 must be infeasible"),
    }
}

/// On coarse grids the greedy forward pass can get stuck at rest for a whole stage (starting a
/// stage faster can lower the best reachable next speed); RA then re-plans a window of stages.
/// Its profiles must keep moving, stay feasible, and be close to DP's optimum of the same grid.
#[test]
fn coarse_grids_never_stop_for_a_whole_stage() {
    use tandem_fixtures::fixture;
    use tandem_topp::planners::{DpSettings, solve_dp};
    use tandem_topp::problem_file::load_problem_file;
    for name in ["b2_panda_vat_tight", "c_ur5_vt"] {
        let loaded = load_problem_file(fixture(&format!("topp/problems/{name}.json"))).unwrap();
        for n in [20usize, 30, 40, 60] {
            let grid = Grid::uniform((0.0, 1.0), n).unwrap();
            let ra = solve_ra(&loaded.problem, &grid, &RaSettings::default()).unwrap();
            let p = ra.outcome.profile().unwrap().clone();
            assert!(p.duration().is_finite(), "{name} N={n}: infinite duration");
            let rows = GridRows::build(&loaded.problem, &grid).unwrap();
            let mut point = PointRows::default();
            for i in 0..n {
                rows.point(i, &mut point);
                let b = point.u_bounds(p.x[i]).unwrap();
                let tol = 1e-7 * b.hi.abs().max(b.lo.abs()).max(1.0);
                assert!(
                    p.u[i] <= b.hi + tol && p.u[i] >= b.lo - tol,
                    "{name} N={n} stage {i}"
                );
            }
            // On such coarse grids RA's greedy pass (toppra's too) may be slower than the
            // discretized optimum; the exact refinement (`RaSettings::exact`) returns the
            // optimum, which DP's profiles (feasible for the same problem) cannot beat beyond
            // the transition test's tolerance.
            let dp = solve_dp(&loaded.problem, &grid, &DpSettings::default()).unwrap();
            let t_dp = dp.outcome.profile().unwrap().duration();
            let exact = RaSettings {
                exact: true,
                ..RaSettings::default()
            };
            let t_exact = solve_ra(&loaded.problem, &grid, &exact)
                .unwrap()
                .outcome
                .profile()
                .unwrap()
                .duration();
            eprintln!(
                "{name} N={n}: RA {:.6} s, exact {t_exact:.6} s, DP {t_dp:.6} s ({:+.2} %)",
                p.duration(),
                100.0 * (p.duration() / t_dp - 1.0)
            );
            assert!(t_exact <= p.duration(), "{name} N={n}: exact above greedy");
            assert!(
                t_dp >= t_exact * (1.0 - 1e-7),
                "{name} N={n}: DP {t_dp} below exact RA {t_exact}"
            );
        }
    }
}

/// Where only q'' jumps (a line meeting an arc), the stage that ends at the breakpoint must see
/// the left-side q'': the interpolated acceleration rows there use it, and the plan keeps the
/// acceleration limit on both sides of the joint.
#[test]
fn stages_ending_at_a_curvature_jump_use_the_left_rows() {
    use std::sync::Arc;
    use tandem_path::PiecewisePolynomial;
    use tandem_topp::Problem;
    use tandem_topp::constraints::{JointAcceleration, JointVelocity};
    // q = s^2 on [0, 0.5] (q'' = 2), then a straight continuation (q'' = 0) with q and q'
    // continuous: the arc limits the speed at its end, the line does not.
    let pp = PiecewisePolynomial::from_scipy(
        &[0.0, 0.5, 1.0],
        &[
            vec![vec![1.0], vec![0.0]],
            vec![vec![0.0], vec![1.0]],
            vec![vec![0.0], vec![0.25]],
        ],
    )
    .unwrap();
    assert_eq!(tandem_path::Path::breakpoints(&pp), vec![0.5]);
    let names = vec!["j".to_string()];
    let problem = Problem::new(Arc::new(pp))
        .with_constraint(Arc::new(JointVelocity::symmetric(names.clone(), &[1.0])))
        .with_constraint(Arc::new(JointAcceleration::symmetric(names, &[1.0])));
    for n in [10usize, 50, 200] {
        let grid = Grid::uniform((0.0, 1.0), n).unwrap();
        let rows = GridRows::build(&problem, &grid).unwrap();
        let (left, right) = (rows.row_from_left(n / 2, 0), rows.row(n / 2, 0));
        assert_eq!(
            (left.a, left.b, right.a, right.b),
            (1.0, 2.0, 1.0, 0.0),
            "N={n}"
        );
        let p = solve_ra(&problem, &grid, &RaSettings::default())
            .unwrap()
            .outcome
            .profile()
            .unwrap()
            .clone();
        let i = n / 2;
        // Joint acceleration at the end of stage i - 1 (left side: q' = 1, q'' = 2).
        let acc = p.u[i - 1] * 1.0 + 2.0 * p.x[i];
        assert!(
            acc.abs() <= 1.0 + 1e-9,
            "N={n}: qddot at s = 0.5 from the left is {acc}"
        );
        // And at the start of stage i (right side: q'' = 0).
        let acc = p.u[i] * 1.0;
        assert!(
            acc.abs() <= 1.0 + 1e-9,
            "N={n}: qddot at s = 0.5 from the right is {acc}"
        );
    }
}
