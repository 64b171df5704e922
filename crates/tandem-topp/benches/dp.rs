//! The DP planner with its default settings (see `planners::dp`): the fixture Panda torque
//! problem `b2_panda_vat_tight` and a seeded random 5-joint problem (velocity, acceleration and
//! torque limits) at N = 30, 100 and 1000 stages, plus the 5-joint problem with speed-dependent
//! torque limits at N = 30 and 1000 and with an energy term at N = 30 (the case the robot-and-table split grid repeats 121 times).
//! The `dp/lattice_only/` groups repeat the time-only cases with the exact finish off and no
//! stop for stalling, which reproduces the defaults before the finish: their ratio in one run.
//! `rows+solve` includes building the constraint rows (RNEA per gridpoint); `solve` reuses them.
//!
//! Run: `cargo bench -p tandem-topp --bench dp`.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tandem_topp::planners::dp::{DpSettings, solve_dp, solve_dp_rows};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::sample::{RandomProblemOptions, random_problem};
use tandem_topp::{Grid, GridRows, Problem};

fn random5(speed_law: Option<f64>) -> Problem {
    random_problem(
        7,
        &RandomProblemOptions {
            dof: 5,
            acceleration: true,
            speed_law,
            ..RandomProblemOptions::default()
        },
    )
    .unwrap()
}

fn run(c: &mut Criterion, group: &str, problem: &Problem, ns: &[usize], settings: &DpSettings) {
    let mut g = c.benchmark_group(group);
    g.sample_size(20);
    for &n in ns {
        let grid = Grid::uniform(problem.path.domain(), n).unwrap();
        let rows = GridRows::build(problem, &grid).unwrap();
        // Solved, not infeasible: a benchmark of an early exit would measure nothing.
        assert!(
            solve_dp(problem, &grid, settings)
                .unwrap()
                .outcome
                .profile()
                .is_some()
        );
        g.bench_with_input(BenchmarkId::new("rows+solve", n), &grid, |b, grid| {
            b.iter(|| black_box(solve_dp(problem, grid, settings).unwrap().time))
        });
        g.bench_with_input(BenchmarkId::new("solve", n), &rows, |b, rows| {
            b.iter(|| black_box(solve_dp_rows(problem, rows, settings).unwrap().time))
        });
    }
    g.finish();
}

fn bench(c: &mut Criterion) {
    let time_only = DpSettings::default();
    let panda = load_problem_file(tandem_fixtures::fixture(
        "topp/problems/b2_panda_vat_tight.json",
    ))
    .unwrap();
    run(
        c,
        "dp/b2_panda_vat_tight",
        &panda.problem,
        &[30, 100, 1000],
        &time_only,
    );
    run(
        c,
        "dp/random5",
        &random5(None),
        &[30, 100, 1000],
        &time_only,
    );
    run(
        c,
        "dp/random5_speed_law",
        &random5(Some(1.5)),
        &[30, 1000],
        &time_only,
    );
    let energy = DpSettings {
        energy_weight: 0.05,
        ..DpSettings::default()
    };
    run(c, "dp/random5_energy", &random5(None), &[30], &energy);
    // The same cases with the lattice alone and no stop for stalling: the defaults before the
    // exact finish (the same passes and profile), for the ratio in one run.
    let lattice = DpSettings {
        finish: false,
        stalled_passes: 0,
        ..DpSettings::default()
    };
    run(
        c,
        "dp/lattice_only/b2_panda_vat_tight",
        &panda.problem,
        &[30, 100, 1000],
        &lattice,
    );
    run(
        c,
        "dp/lattice_only/random5",
        &random5(None),
        &[30, 100, 1000],
        &lattice,
    );
    run(
        c,
        "dp/lattice_only/random5_speed_law",
        &random5(Some(1.5)),
        &[30, 1000],
        &lattice,
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
