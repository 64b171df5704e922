//! Profile -> trajectory and the checker on b2_panda_vat_tight (Panda with velocity,
//! acceleration and torque limits) at N = 1000: building the trajectory, sampling it every
//! millisecond, checking it (default sampling: 10000 uniform samples and 2000 gridpoint
//! states), and checking its positions alone with finite differences.
//! Run: `cargo bench -p tandem-topp --bench trajectory`.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::sync::Arc;
use tandem_topp::checker::{
    CheckSettings, ExternalSamples, Limits, check_samples, check_trajectory,
};
use tandem_topp::constraints::{JointAcceleration, JointTorque, JointVelocity, TorqueOptions};
use tandem_topp::planners::{RaSettings, solve_ra};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::rows::Discretization;
use tandem_topp::trajectory::{Parameterization, Trajectory, TrajectoryOptions};
use tandem_topp::{Grid, Problem};

/// The fixture problem with its constraints registered for the checker.
fn problem() -> (Problem, Limits) {
    let loaded = load_problem_file(tandem_fixtures::fixture(
        "topp/problems/b2_panda_vat_tight.json",
    ))
    .unwrap();
    let c = &loaded.spec.constraints;
    let names = loaded.model.joint_names();
    let (v, a, t) = (
        c.joint_velocity.as_ref().unwrap(),
        c.joint_acceleration.as_ref().unwrap(),
        c.joint_torque.as_ref().unwrap(),
    );
    let p = Problem::new(loaded.problem.path.clone())
        .with_model(loaded.model.clone())
        .with_constraint(Arc::new(JointVelocity::new(
            names.clone(),
            v.lower.clone(),
            v.upper.clone(),
        )))
        .with_constraint(Arc::new(JointAcceleration::new(
            names.clone(),
            a.lower.clone(),
            a.upper.clone(),
            Discretization::Interpolation,
        )))
        .with_constraint(Arc::new(JointTorque::new(
            loaded.model.clone(),
            t.lower.clone(),
            t.upper.clone(),
            TorqueOptions {
                friction: false,
                speed_law: false,
                ..TorqueOptions::default()
            },
        )));
    let limits = Limits::from_problem(&p).unwrap();
    (p, limits)
}

fn bench(c: &mut Criterion) {
    let (problem, limits) = problem();
    let grid = Grid::uniform((0.0, 1.0), 1000).unwrap();
    let result = solve_ra(&problem, &grid, &RaSettings::default()).unwrap();
    let profile = result.outcome.profile().unwrap().clone();
    let mut group = c.benchmark_group("trajectory/b2_panda_vat_tight/N=1000");
    group.sample_size(10);
    for kind in [
        Parameterization::ConstantAcceleration,
        Parameterization::Smooth,
    ] {
        let options = TrajectoryOptions {
            parameterization: kind,
            friction: false,
        };
        group.bench_function(BenchmarkId::new("build", kind.name()), |b| {
            b.iter(|| black_box(Trajectory::new(&problem, &profile, &options).unwrap()))
        });
        let traj = Trajectory::new(&problem, &profile, &options).unwrap();
        group.bench_function(BenchmarkId::new("sample_1ms", kind.name()), |b| {
            b.iter(|| black_box(traj.sample(1e-3).unwrap().len()))
        });
        group.bench_function(BenchmarkId::new("check_default", kind.name()), |b| {
            b.iter(|| {
                black_box(
                    check_trajectory(&traj, &limits, &CheckSettings::default())
                        .unwrap()
                        .ok,
                )
            })
        });
        let smp = traj.sample(1e-3).unwrap();
        let positions = ExternalSamples::new(smp.t.clone(), smp.q.clone());
        group.bench_function(BenchmarkId::new("check_positions_1ms", kind.name()), |b| {
            b.iter(|| {
                black_box(
                    check_samples(&positions, &limits, &CheckSettings::default())
                        .unwrap()
                        .ok,
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
