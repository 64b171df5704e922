//! The whole four-case sweep of Korayem et al.'s example (w = 0.1, 1, 10, 100 on the joint
//! speeds, R = diag(0.1, 0.1), motor-line bounds, t_f = 2 s) from the default quintic guess
//! with the library's continuation, exactly as `tests/ocp_korayem.rs` runs it, for the rigid
//! and the flexible arm (one mode per link). Run: `cargo bench -p tandem-ocp --bench korayem`.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use tandem_ocp::ocp::sweep::{ContinuationSettings, quintic_guess, sweep};
use tandem_ocp::ocp::{Boundary, ControlBounds, OptimalControlProblem, QuadraticCost, Saturation};

/// The sweep's total node count (all cases converged, checked in the closure).
fn run(flexible: bool) -> usize {
    let sys = common::korayem_system(flexible);
    let na = sys.arm.n_arm();
    let nx = 2 * na;
    let deg = std::f64::consts::PI / 180.0;
    let (mut start, mut end) = (vec![0.0; nx], vec![0.0; nx]);
    start[..2].copy_from_slice(&[90.0 * deg, 120.0 * deg]);
    end[..2].copy_from_slice(&[30.0 * deg, 60.0 * deg]);
    let bounds = ControlBounds::motor_lines(&[10.0, 10.0], &[3.5, 3.5], &[na, na + 1], nx).unwrap();
    let make = |w: f64| {
        let mut state_weight = vec![0.0; nx];
        state_weight[na] = w;
        state_weight[na + 1] = w;
        OptimalControlProblem {
            system: sys.clone(),
            cost: QuadraticCost::diagonal(&state_weight, &[0.1, 0.1]),
            bounds: bounds.clone(),
            boundary: Boundary::fixed(&start, &end),
            t_final: 2.0,
            saturation: Saturation::Exact,
        }
    };
    let weights = [0.1, 1.0, 10.0, 100.0];
    let (mesh, guess) = quintic_guess(&make(weights[0]), na, 21);
    let cases = sweep(
        make,
        &weights,
        &mesh,
        &guess,
        &ContinuationSettings::default(),
    )
    .unwrap();
    assert!(cases.iter().all(|c| c.converged), "every case converges");
    cases.iter().map(|c| c.solution.bvp.x.len()).sum()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("korayem_sweep");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(1))
        .measurement_time(Duration::from_secs(5));
    group.bench_function("rigid", |b| b.iter(|| black_box(run(black_box(false)))));
    group.bench_function("flexible", |b| b.iter(|| black_box(run(black_box(true)))));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
