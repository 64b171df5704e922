//! Speed of the cooperative planners on Moon & Ahmad's example (100 stages, the paper's
//! resolution). Targets: LPP-RA on case 5.1 under 1 ms, OLD under 0.2 ms.
//!
//! `cargo bench -p tandem-coop --bench coop`
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::PathBuf;
use tandem_coop::grid::CoopGrid;
use tandem_coop::ra::{RaSettings, solve_ra_bounds, solve_ra_lp};
use tandem_coop::*;

fn system(file: &str) -> CoopSystem {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(file);
    match tandem_scenario::Scenario::load(path).unwrap() {
        tandem_scenario::Scenario::Coop(s) => s.system,
        _ => panic!("{file} is not a cooperative scenario"),
    }
}

fn bench(c: &mut Criterion) {
    let grid = tandem_topp::Grid::uniform((0.0, 1.0), 100).unwrap();
    let ra = RaSettings::default();
    let s51 = system("moon_ahmad_5_1.toml");
    let s52 = system("moon_ahmad_5_2.toml");
    let sfree = system("moon_ahmad_free_internal.toml");
    let s53 = system("moon_ahmad_5_3.toml");
    let g53 = CoopGrid::build(&s53, &grid, true).unwrap();
    let g51 = CoopGrid::build(&s51, &grid, true).unwrap();
    let g52 = CoopGrid::build(&s52, &grid, false).unwrap();
    let gfree = CoopGrid::build(&sfree, &grid, false).unwrap();
    let mut group = c.benchmark_group("coop_100_stages");
    group.bench_function("5.1 old (line search 4.3/4.4, planner)", |b| {
        b.iter(|| {
            let mut bd = Bounder::new(Engine::LineSearch(OldAlgorithm::CandidatePoints), 2);
            black_box(solve_ra_bounds(&s51, &g51, &mut bd, &ra).unwrap())
        })
    });
    group.bench_function("5.1 old (line search 4.2, planner)", |b| {
        b.iter(|| {
            let mut bd = Bounder::new(Engine::LineSearch(OldAlgorithm::MinimumCurve), 2);
            black_box(solve_ra_bounds(&s51, &g51, &mut bd, &ra).unwrap())
        })
    });
    group.bench_function("5.3 old (line search 4.3/4.4, planner)", |b| {
        b.iter(|| {
            let mut bd = Bounder::new(Engine::LineSearch(OldAlgorithm::CandidatePoints), 2);
            black_box(solve_ra_bounds(&s53, &g53, &mut bd, &ra).unwrap())
        })
    });
    group.bench_function("5.1 lpp-ra (simplex of shares, planner)", |b| {
        b.iter(|| {
            let mut bd = Bounder::new(Engine::Simplex, 2);
            black_box(solve_ra_bounds(&s51, &g51, &mut bd, &ra).unwrap())
        })
    });
    group.bench_function("5.2 lpp-ra (stage LP over (u, x, F), planner)", |b| {
        b.iter(|| black_box(solve_ra_lp(&s52, &g52, &ra).unwrap()))
    });
    group.bench_function("free lpp-ra (stage LP over (u, x, F), planner)", |b| {
        b.iter(|| black_box(solve_ra_lp(&sfree, &gfree, &ra).unwrap()))
    });
    group.bench_function("5.1 rows (dynamics of both arms on the grid)", |b| {
        b.iter(|| black_box(CoopGrid::build(&s51, &grid, true).unwrap()))
    });
    group.bench_function("5.1 old (rows + planner)", |b| {
        b.iter(|| black_box(plan(&s51, CoopMethod::Old, &PlanSettings::default()).unwrap()))
    });
    group.bench_function("5.1 lpp-ra (rows + planner)", |b| {
        b.iter(|| black_box(plan(&s51, CoopMethod::LppRa, &PlanSettings::default()).unwrap()))
    });
    group.bench_function("5.2 lpp-ra (rows + planner)", |b| {
        b.iter(|| black_box(plan(&s52, CoopMethod::LppRa, &PlanSettings::default()).unwrap()))
    });
    group.sample_size(10);
    group.bench_function("5.1 lpp-ni (1000 RK4 steps)", |b| {
        b.iter(|| black_box(plan(&s51, CoopMethod::LppNi, &PlanSettings::default()).unwrap()))
    });
    group.bench_function("5.1 old-ni (1000 RK4 steps)", |b| {
        b.iter(|| black_box(plan(&s51, CoopMethod::OldNi, &PlanSettings::default()).unwrap()))
    });
    group.bench_function("5.2 lpp-ni (1000 RK4 steps)", |b| {
        b.iter(|| black_box(plan(&s52, CoopMethod::LppNi, &PlanSettings::default()).unwrap()))
    });
    group.finish();
    // One phase-plane query.
    let mut q = c.benchmark_group("coop_point_query");
    let rows51 = &g51.rows[60];
    let rows_free = &gfree.rows[60];
    let mut bl = Bounder::new(Engine::LineSearch(OldAlgorithm::CandidatePoints), 2);
    q.bench_function("line search u_max (5.1, s = 0.6)", |b| {
        b.iter(|| black_box(bl.one(rows51, 20.0, true).unwrap()))
    });
    let mut bs = Bounder::new(Engine::Simplex, 2);
    q.bench_function("simplex u_max (5.1, s = 0.6)", |b| {
        b.iter(|| black_box(bs.one(rows51, 20.0, true).unwrap()))
    });
    let mut bp = Bounder::new(Engine::Lp, 2);
    q.bench_function("LP u_max (free, s = 0.6)", |b| {
        b.iter(|| black_box(bp.one(rows_free, 20.0, true).unwrap()))
    });
    q.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
