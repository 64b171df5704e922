//! The price of certified planning in solve time: on the benchmark problems at N = 1000, for
//! RA, NI and DP, `plan+check` is the planner's solve, its trajectory and one dense check
//! (`certify` switched off: what `tandem solve --certify off` does) and `certified` the same
//! solve followed by certification (repair rounds, each one more solve and dense check, until
//! the check passes). Both check with the checker's default settings. Besides criterion's
//! medians, which time each variant in a block of its own, the bench prints the two medians
//! of interleaved runs (off, on, off, ... : the same load for both on a shared machine) and
//! their ratio, the figure docs/certified.md reports.
//!
//! Run: `cargo bench -p tandem-topp --bench certify`.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tandem_topp::certify::{Certified, CertifySettings, certify};
use tandem_topp::checker::{CheckSettings, Limits};
use tandem_topp::planners::{PlannerSettings, solve};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::trajectory::TrajectoryOptions;
use tandem_topp::{Grid, Method, Problem};

fn plan_and_certify(
    problem: &Problem,
    grid: &Grid,
    method: Method,
    limits: &Limits,
    settings: &CertifySettings,
) -> Certified {
    let planner = PlannerSettings::default();
    certify(
        problem,
        grid,
        method,
        limits,
        &CheckSettings::default(),
        &TrajectoryOptions::default(),
        settings,
        solve(problem, grid, method, &planner).unwrap().outcome,
        |p, g| Ok(solve(p, g, method, &planner)?.outcome),
    )
    .unwrap()
}

/// Medians (ms) of `pairs` interleaved runs with certification off and on.
fn interleaved(problem: &Problem, grid: &Grid, method: Method, limits: &Limits) -> (f64, f64) {
    let pairs = 21;
    let mut times = [Vec::new(), Vec::new()];
    for k in 0..2 * pairs {
        let settings = if k % 2 == 0 {
            CertifySettings::off()
        } else {
            CertifySettings::default()
        };
        let start = std::time::Instant::now();
        black_box(plan_and_certify(problem, grid, method, limits, &settings));
        times[k % 2].push(start.elapsed().as_secs_f64() * 1e3);
    }
    let median = |t: &mut Vec<f64>| {
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    };
    let [mut off, mut on] = times;
    (median(&mut off), median(&mut on))
}

fn bench(c: &mut Criterion) {
    let n = 1000;
    for name in ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"] {
        let problem = load_problem_file(tandem_fixtures::fixture(&format!(
            "topp/problems/{name}.json"
        )))
        .unwrap()
        .problem;
        let limits = Limits::from_problem(&problem).unwrap();
        let grid = Grid::uniform((0.0, 1.0), n).unwrap();
        let mut g = c.benchmark_group(format!("certify/{name}"));
        g.sample_size(10);
        for method in [Method::Ra, Method::Ni, Method::Dp] {
            // What is timed must be what is claimed: a solved plan, and certified when on.
            let on = plan_and_certify(
                &problem,
                &grid,
                method,
                &limits,
                &CertifySettings::default(),
            );
            let cert = on.certification.unwrap();
            assert!(cert.certified, "{name} {}: {cert:?}", method.name());
            let (off, on) = interleaved(&problem, &grid, method, &limits);
            println!(
                "interleaved certify/{name}/{}/{n}: plan+check {off:.3} ms, certified {on:.3} ms, ratio {:.2}, rounds {}",
                method.name(),
                on / off,
                cert.rounds
            );
            for (label, settings) in [
                ("plan+check", CertifySettings::off()),
                ("certified", CertifySettings::default()),
            ] {
                let id = BenchmarkId::new(format!("{}/{label}", method.name()), n);
                g.bench_with_input(id, &settings, |b, settings| {
                    b.iter(|| {
                        black_box(plan_and_certify(&problem, &grid, method, &limits, settings))
                    })
                });
            }
        }
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
