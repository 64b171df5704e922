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
use tandem_ocp::ocp::study::RigidStart;
use tandem_ocp::ocp::sweep::{quintic_guess, sweep};

/// The sweep's total node count (all cases converged, checked in the closure).
fn run(flexible: bool) -> usize {
    let weights = [0.1, 1.0, 10.0, 100.0];
    let task = common::korayem_task(flexible, &weights, RigidStart::Never);
    let na = task.system.arm.n_arm();
    let (mesh, guess) = quintic_guess(&task.problem(weights[0]), na, task.guess_nodes);
    let cases = sweep(
        |w| task.problem(w),
        &weights,
        &mesh,
        &guess,
        &task.continuation,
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
