//! RA on the fixture problems at N = 100, 1000, 10000 (row building + solve, the default
//! settings), and the solve alone, greedy (the default, toppra's answer) and exact
//! ([`RaSettings::exact`] on: the cost of the refinement, in the same run). Run:
//! `cargo bench -p tandem-topp --bench ra`.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tandem_topp::planners::{RaSettings, solve_ra, solve_ra_rows};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::{Grid, GridRows};

fn problems_dir() -> std::path::PathBuf {
    tandem_fixtures::fixture("topp/problems")
}

fn bench(c: &mut Criterion) {
    let settings = RaSettings::default();
    let exact = RaSettings {
        exact: true,
        ..RaSettings::default()
    };
    for name in ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"] {
        let loaded = load_problem_file(problems_dir().join(format!("{name}.json"))).unwrap();
        let mut group = c.benchmark_group(format!("ra/{name}"));
        group.sample_size(20);
        for n in [100usize, 1000, 10000] {
            let grid = Grid::uniform((0.0, 1.0), n).unwrap();
            group.bench_with_input(BenchmarkId::new("rows+solve", n), &grid, |b, grid| {
                b.iter(|| {
                    black_box(
                        solve_ra(&loaded.problem, grid, &settings)
                            .unwrap()
                            .outcome
                            .profile()
                            .map(|p| p.x[1]),
                    )
                })
            });
            let rows = GridRows::build(&loaded.problem, &grid).unwrap();
            for (label, s) in [("solve", &settings), ("solve-exact", &exact)] {
                group.bench_with_input(BenchmarkId::new(label, n), &rows, |b, rows| {
                    b.iter(|| {
                        black_box(
                            solve_ra_rows(&loaded.problem, rows, s)
                                .unwrap()
                                .outcome
                                .profile()
                                .map(|p| p.x[1]),
                        )
                    })
                });
            }
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
