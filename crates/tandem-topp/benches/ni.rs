//! The NI planner with its default settings (see `planners::ni`): the fixture Panda torque
//! problem `b2_panda_vat_tight` at N = 100, 1000 and 10000 output stages (4000, 4000 and 10000
//! integration steps), the same problem with NI's step refined 4 times, and a seeded random
//! 5-joint problem with speed-dependent torque limits at N = 100. Every solve includes the row
//! evaluations (NI evaluates the rows itself, in continuous s).
//!
//! Run: `cargo bench -p tandem-topp --bench ni`.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tandem_topp::planners::ni::{NiSettings, solve_ni};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::sample::{RandomProblemOptions, random_problem};
use tandem_topp::{Grid, Outcome, Problem};

fn run(c: &mut Criterion, group: &str, problem: &Problem, ns: &[usize], settings: &NiSettings) {
    let mut g = c.benchmark_group(group);
    g.sample_size(10);
    for &n in ns {
        let grid = Grid::uniform(problem.path.domain(), n).unwrap();
        // Solved, not infeasible: a benchmark of an early exit would measure nothing.
        assert!(matches!(
            solve_ni(problem, &grid, settings).unwrap(),
            Outcome::Solved(_)
        ));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| black_box(solve_ni(problem, &grid, settings).unwrap()))
        });
    }
    g.finish();
}

fn bench(c: &mut Criterion) {
    let b2 = load_problem_file(tandem_fixtures::fixture(
        "topp/problems/b2_panda_vat_tight.json",
    ))
    .unwrap()
    .problem;
    let default = NiSettings::default();
    run(
        c,
        "ni/b2_panda_vat_tight",
        &b2,
        &[100, 1000, 10_000],
        &default,
    );
    let fine = NiSettings {
        max_step: default.max_step / 4.0,
        ..default
    };
    run(c, "ni/b2_panda_vat_tight_step_div4", &b2, &[1000], &fine);
    let law = random_problem(
        7,
        &RandomProblemOptions {
            dof: 5,
            acceleration: true,
            speed_law: Some(3.0),
            ..RandomProblemOptions::default()
        },
    )
    .unwrap();
    run(c, "ni/random5_speed_law", &law, &[100], &default);
}

criterion_group!(benches, bench);
criterion_main!(benches);
