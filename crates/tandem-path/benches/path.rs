#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! Benchmarks: evaluating a 7-DOF spline on a 1000-point grid, and lifting a Panda pose path
//! to joint space on 1000 points. Figures and machine: benches/README.md.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Rotation3, Vector3};
use std::hint::black_box;
use std::sync::Arc;
use tandem_model::{frame_placement, model_from_urdf_file};
use tandem_path::*;

fn fixtures() -> std::path::PathBuf {
    tandem_fixtures::fixtures_dir()
}

fn spline_grid(c: &mut Criterion) {
    // The a_panda_va waypoints: 7 waypoints x 7 joints, not-a-knot.
    let text = std::fs::read_to_string(fixtures().join("topp/problems/a_panda_va.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let waypoints: Vec<Vec<f64>> = v["waypoints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect();
    let spline = CubicSpline::not_a_knot(&uniform_knots(waypoints.len()), &waypoints).unwrap();
    let grid = uniform_knots(1000);
    let mut out = PathSamples::with_capacity(7, 1000);
    c.bench_function("spline7_eval_grid_1000", |b| {
        b.iter(|| {
            spline.eval_grid(black_box(&grid), &mut out);
            black_box(&out);
        })
    });
    let (mut q, mut dq, mut ddq) = ([0.0; 7], [0.0; 7], [0.0; 7]);
    c.bench_function("spline7_eval_pointwise_1000", |b| {
        b.iter(|| {
            for &s in &grid {
                spline.eval(black_box(s), &mut q, &mut dq, &mut ddq);
                black_box((&q, &dq, &ddq));
            }
        })
    });
}

fn panda_lift(c: &mut Criterion) {
    let model = model_from_urdf_file(fixtures().join("robots/panda.urdf")).unwrap();
    let frame = model.frame_id("panda_link7").unwrap();
    let start = [0.1, -0.3, 0.1, -2.2, 0.1, 2.0, 0.8];
    let mut data = model.create_data();
    let x0 = frame_placement(&model, &mut data, &start, frame).unwrap();
    let line = Line::new(x0.pos, x0.pos + Vector3::new(0.15, 0.2, -0.1)).unwrap();
    let r0 = Rotation3::from_matrix_unchecked(x0.rot);
    let r1 = Rotation3::new(Vector3::new(0.2, -0.3, 0.1)) * r0;
    let pose = PosePath::new(Arc::new(line), Orientation::Slerp { from: r0, to: r1 }).unwrap();
    let ik = NumericIk::new(model, frame, IkTask::Pose(pose)).unwrap();
    let options = LiftOptions {
        samples: 1000,
        ..LiftOptions::default()
    };
    let lifted = lift(&ik, &start, &options).unwrap();
    eprintln!("panda lift, 1000 samples: {:?}", lifted.report());
    let mut group = c.benchmark_group("panda");
    group.sample_size(10);
    group.bench_function("panda_pose_lift_1000", |b| {
        b.iter(|| black_box(lift(&ik, &start, &options).unwrap()))
    });
    let grid = uniform_knots(1000);
    let mut out = PathSamples::new(7);
    group.bench_function("panda_lift_on_grid_1000", |b| {
        b.iter(|| {
            lift_on_grid(&ik, &lifted, &grid, &options, &mut out).unwrap();
            black_box(&out);
        })
    });
    group.bench_function("panda_lifted_eval_grid_1000", |b| {
        b.iter(|| {
            lifted.eval_grid(black_box(&grid), &mut out);
            black_box(&out);
        })
    });
    group.finish();
}

criterion_group!(benches, spline_grid, panda_lift);
criterion_main!(benches);
