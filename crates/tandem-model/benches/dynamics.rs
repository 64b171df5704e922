//! Dynamics timings on the 7-DOF Panda: RNEA, CRBA, gravity, path coefficients, Jacobian.
//! Run: `cargo bench -p tandem-model --bench dynamics`.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tandem_model::sample::SplitMix64;
use tandem_model::*;

fn panda() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/panda.urdf");
    model_from_urdf_file(path).unwrap()
}

fn bench(c: &mut Criterion) {
    let model = panda();
    let mut data = model.create_data();
    let mut rng = SplitMix64::new(1);
    let n = model.dof();
    let states: Vec<[Vec<f64>; 3]> = (0..64)
        .map(|_| {
            [
                rng.vector(n, -2.0, 2.0),
                rng.vector(n, -2.0, 2.0),
                rng.vector(n, -2.0, 2.0),
            ]
        })
        .collect();
    let frame = model.last_body_frame().unwrap();
    let mut k = 0;
    let mut next = || {
        k = (k + 1) % states.len();
        k
    };
    c.bench_function("panda/rnea", |b| {
        b.iter(|| {
            let s = &states[next()];
            black_box(rnea(&model, &mut data, &s[0], &s[1], &s[2]).unwrap()[0])
        })
    });
    c.bench_function("panda/crba", |b| {
        b.iter(|| {
            let s = &states[next()];
            black_box(crba(&model, &mut data, &s[0]).unwrap()[(0, 0)])
        })
    });
    c.bench_function("panda/gravity", |b| {
        b.iter(|| {
            let s = &states[next()];
            black_box(gravity_torques(&model, &mut data, &s[0]).unwrap()[0])
        })
    });
    c.bench_function("panda/nonlinear_effects", |b| {
        b.iter(|| {
            let s = &states[next()];
            black_box(nonlinear_effects(&model, &mut data, &s[0], &s[1]).unwrap()[0])
        })
    });
    let (mut pa, mut pb, mut pc) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    c.bench_function("panda/path_torque_coefficients", |b| {
        b.iter(|| {
            let s = &states[next()];
            path_torque_coefficients(
                &model, &mut data, &s[0], &s[1], &s[2], &mut pa, &mut pb, &mut pc,
            )
            .unwrap();
            black_box(pa[0] + pb[0] + pc[0])
        })
    });
    c.bench_function("panda/frame_jacobian", |b| {
        b.iter(|| {
            let s = &states[next()];
            black_box(frame_jacobian(&model, &mut data, &s[0], frame).unwrap()[(0, 0)])
        })
    });
    c.bench_function("panda/forward_kinematics", |b| {
        b.iter(|| {
            let s = &states[next()];
            forward_kinematics(&model, &mut data, &s[0]).unwrap();
            black_box(data.frame_placements()[0].pos.x)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
