//! Timings of the flexible-arm model on Korayem et al.'s arm (two links, one simply supported
//! mode each, on the quintic straight-line base): M, h, the arm's accelerations, the state
//! equation's exact Jacobians, and what the minimum principle needs: the costate term
//! `f_x' lambda` and the linearization with the second derivatives of `lambda' f`.
//! Run: `cargo bench -p tandem-ocp --bench model`.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tandem_ocp::model::*;

fn system() -> MobileArm {
    let link = Link::flexible(0.5, 3.0, 4.0, 1, ModeFamily::SimplySupported);
    let arm = ArmSpec::new(vec![link.clone(), link])
        .with_payload(1.0, 0.0)
        .build()
        .unwrap();
    let base = BaseMotion::new(BaseSpec::Path {
        path: BasePath::Line {
            from: [1.0, 1.0],
            to: [2.0, 1.5],
        },
        law: TimeLaw::Quintic { t0: 0.0, tf: 2.0 },
        l0: 0.4,
        heading0: 0.0,
    })
    .unwrap();
    MobileArm::new(arm, base)
}

fn bench(c: &mut Criterion) {
    let sys = system();
    let x = [1.2, 0.9, 0.004, -0.003, 0.8, -1.1, 0.05, 0.08];
    let u = [1.0, -0.5];
    let (q, qd) = sys.full_state(0.7, &x[..4], &x[4..]).unwrap();
    c.bench_function("korayem/mass_matrix", |b| {
        b.iter(|| black_box(sys.arm.mass_matrix(black_box(&q)).unwrap()[(3, 3)]))
    });
    c.bench_function("korayem/bias", |b| {
        b.iter(|| black_box(sys.arm.bias(black_box(&q), &qd).unwrap()[3]))
    });
    c.bench_function("korayem/state_derivative", |b| {
        b.iter(|| black_box(sys.state_derivative(0.7, black_box(&x), &u).unwrap()[4]))
    });
    c.bench_function("korayem/state_jacobians", |b| {
        b.iter(|| black_box(sys.state_jacobians(0.7, black_box(&x), &u).unwrap().dfdx[(4, 0)]))
    });
    let lambda = [0.3, -0.2, 1.5, -0.7, 0.1, 0.05, -0.4, 0.2];
    c.bench_function("korayem/costate_flow", |b| {
        b.iter(|| black_box(sys.costate_flow(0.7, black_box(&x), &u, &lambda).unwrap()[4]))
    });
    c.bench_function("korayem/linearize", |b| {
        b.iter(|| {
            black_box(
                sys.linearize(0.7, black_box(&x), &u, &lambda)
                    .unwrap()
                    .lambda_fxx[(4, 0)],
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
