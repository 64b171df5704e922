//! Systems of several devices on one path parameter: constraints applied to a device's joints
//! of a stacked path give the same plan as the device alone when the other device does not
//! bind, and the slower device sets the pace when it does.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::Arc;
use tandem_path::StackedPath;
use tandem_topp::constraints::{JointVelocity, OnJoints};
use tandem_topp::planners::{RaSettings, solve_ra};
use tandem_topp::sample::{RandomProblemOptions, random_problem};
use tandem_topp::{Grid, Problem};

fn duration(p: &Problem, n: usize) -> f64 {
    let grid = Grid::uniform((0.0, 1.0), n).unwrap();
    solve_ra(p, &grid, &RaSettings::default())
        .unwrap()
        .outcome
        .profile()
        .unwrap()
        .duration()
}

#[test]
fn a_device_on_its_joints_of_a_stacked_path_plans_as_alone() {
    for seed in 0..6 {
        let a = random_problem(
            seed,
            &RandomProblemOptions {
                dof: 3,
                ..Default::default()
            },
        )
        .unwrap();
        let b = random_problem(
            seed + 100,
            &RandomProblemOptions {
                dof: 2,
                ..Default::default()
            },
        )
        .unwrap();
        let stacked = Arc::new(StackedPath::new(vec![a.path.clone(), b.path.clone()]).unwrap());
        let na = a.dof();
        let mut system = Problem::new(stacked.clone());
        for c in &a.constraints {
            system = system.with_constraint(Arc::new(OnJoints::new("a", 0..na, c.clone())));
        }
        let t_alone = duration(&a, 300);
        let t_system = duration(&system, 300);
        assert!(
            (t_alone - t_system).abs() <= 1e-12 * t_alone,
            "seed {seed}: {t_alone} vs {t_system}"
        );
        // Adding device b's limits can only slow the system down, and the system is as slow as
        // the slower of the two devices at least.
        for c in &b.constraints {
            system = system.with_constraint(Arc::new(OnJoints::new("b", na..na + 2, c.clone())));
        }
        let t_both = duration(&system, 300);
        let t_b = duration(&b, 300);
        assert!(
            t_both >= t_alone.max(t_b) - 1e-9,
            "seed {seed}: {t_both} < max({t_alone}, {t_b})"
        );
        // Labels name the device.
        let names: Vec<String> = (0..system.constraints.len())
            .map(|k| system.constraints[k].row_label(0))
            .collect();
        assert!(names.iter().any(|n| n.starts_with("b.")), "{names:?}");
    }
}

#[test]
fn wrong_joint_ranges_are_errors() {
    let a = random_problem(
        1,
        &RandomProblemOptions {
            dof: 3,
            ..Default::default()
        },
    )
    .unwrap();
    let names = vec!["x".to_string(), "y".to_string()];
    let c = Arc::new(JointVelocity::symmetric(names, &[1.0, 1.0]));
    let p = Problem::new(a.path.clone()).with_constraint(Arc::new(OnJoints::new("table", 2..4, c)));
    let grid = Grid::uniform((0.0, 1.0), 10).unwrap();
    let e = solve_ra(&p, &grid, &RaSettings::default()).err().unwrap();
    assert!(e.to_string().contains("table"), "{e}");
}
