//! The facade against the pipeline it wraps: the same problem, grid, profile and trajectory as
//! the crates' own calls; limits from the model and per joint; errors that name the input.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::Arc;
use tandem::{
    Bound, CertifySettings, CheckSettings, CubicSpline, Error, Grid, JointAcceleration,
    JointTorque, JointVelocity, LimitKind, Limits, Method, Model, Outcome, Parameterization, Path,
    PiecewisePolynomial, Plan, Planner, Problem, RaSettings, Real, TorqueOptions, Trajectory,
    TrajectoryOptions, solve_ra, uniform_knots,
};

const FRANKA_ACCELERATION: [Real; 7] = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0];

fn panda() -> Arc<Model> {
    tandem::load_model(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/panda.urdf"
    ))
    .unwrap()
}

fn quickstart_path() -> CubicSpline {
    let waypoints = [
        [0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8],
        [0.9, -0.2, 0.3, -1.6, -0.4, 1.9, 1.2],
        [1.4, 0.4, 0.2, -1.2, 0.3, 2.4, 0.4],
        [0.4, 0.1, -0.4, -2.0, 0.6, 1.8, -0.3],
    ];
    CubicSpline::not_a_knot(&uniform_knots(waypoints.len()), &waypoints).unwrap()
}

fn quickstart_limits() -> Limits {
    Limits::new()
        .velocity_from_model()
        .acceleration_symmetric(FRANKA_ACCELERATION)
        .torque_from_model()
}

/// RA's plan of the quick-start path under `limits` on `gridpoints` gridpoints.
fn quickstart_ra(model: &Arc<Model>, limits: &Limits, gridpoints: usize) -> Plan {
    tandem::plan(model, &quickstart_path(), limits, Method::Ra, gridpoints).unwrap()
}

#[test]
fn plan_is_the_pipeline_by_hand() {
    let model = panda();
    let path = quickstart_path();
    let planner = Planner::new(&model, Arc::new(path.clone()), &quickstart_limits()).stages(300);
    let plan = planner
        .clone()
        .certify(CertifySettings::off())
        .plan()
        .unwrap();

    // The same by hand: the model's limits, the problem, the grid, RA, the trajectory.
    let v: Vec<Real> = model
        .bodies()
        .iter()
        .map(|b| b.joint.limits.velocity)
        .collect();
    let names = model.joint_names();
    let problem = Problem::new(Arc::new(path.clone()))
        .with_model(model.clone())
        .with_constraint(Arc::new(JointVelocity::symmetric(names.clone(), &v)))
        .with_constraint(Arc::new(JointAcceleration::symmetric(
            names,
            &FRANKA_ACCELERATION,
        )))
        .with_constraint(Arc::new(JointTorque::from_model(
            model.clone(),
            TorqueOptions::default(),
        )));
    let grid = Grid::uniform(path.domain(), 300)
        .and_then(|g| g.with_points(&path.breakpoints()))
        .unwrap();
    let outcome = solve_ra(&problem, &grid, &RaSettings::default())
        .unwrap()
        .outcome;
    let profile = outcome.profile().unwrap();
    let traj = Trajectory::new(&problem, profile, &TrajectoryOptions::default()).unwrap();

    assert_eq!(plan.grid(), &grid);
    assert_eq!(plan.profile(), Some(profile));
    assert_eq!(plan.duration(), traj.duration());
    assert_eq!(plan.method(), Method::Ra);
    assert_eq!(plan.problem().constraints.len(), 3);
    assert_eq!(plan.problem().joint_names, model.joint_names());
    assert!(plan.dp_figures().is_none() && plan.infeasibility().is_none());
    let (a, b) = (plan.sample(0.01).unwrap(), traj.sample(0.01).unwrap());
    assert_eq!(a, b);
    // Off: the planner's own plan, not checked (no certification to report).
    assert!(plan.certification().is_none());

    // Certified (the default): the same followed by certification with the dense check.
    let certified = tandem::certify::certify(
        &problem,
        &grid,
        Method::Ra,
        &tandem::checker::Limits::from_problem(&problem).unwrap(),
        &CheckSettings::dense(grid.stages()),
        &TrajectoryOptions::default(),
        &CertifySettings::default(),
        outcome.clone(),
        |p, g| Ok(solve_ra(p, g, &RaSettings::default())?.outcome),
    )
    .unwrap();
    let plan = tandem::plan(&model, &path, &quickstart_limits(), Method::Ra, 300).unwrap();
    assert_eq!(plan.profile(), certified.outcome.profile());
    assert_eq!(plan.certification(), certified.certification.as_ref());
    let c = plan.certification().unwrap();
    // This plan needs repair (so the comparison shows it), and gets it.
    assert!(c.certified && c.rounds >= 1, "{c:?}");
    assert_eq!(plan.grid().points(), &plan.profile().unwrap().grid[..]);
    assert_eq!(c.uncertified_duration, traj.duration());
    assert_eq!(plan.duration(), c.duration);
    let report = plan.check().unwrap();
    assert!(report.ok, "{}", report.summary());
}

#[test]
fn samples_have_the_documented_lengths() {
    let model = panda();
    let plan = quickstart_ra(&model, &quickstart_limits(), 200);
    let t_end = plan.duration();
    assert!(t_end.is_finite() && t_end > 0.0);
    let dt = 0.002;
    let s = plan.sample(dt).unwrap();
    // 0, dt, 2 dt, ... and the end.
    let steps = (t_end / dt).floor() as usize;
    assert!(
        s.len() == steps + 1 || s.len() == steps + 2,
        "{} samples",
        s.len()
    );
    assert_eq!((s.t[0], s.t[s.len() - 1]), (0.0, t_end));
    assert!(
        s.t.windows(2)
            .all(|w| w[1] > w[0] && w[1] - w[0] <= dt + 1e-12)
    );
    assert_eq!(s.dof, 7);
    for v in [&s.q, &s.qdot, &s.qddot, &s.tau] {
        assert_eq!(v.len(), s.len() * 7);
    }
    // At rest at both ends, on the path's end points.
    assert!(
        s.qdot(0)
            .iter()
            .chain(s.qdot(s.len() - 1))
            .all(|v| v.abs() < 1e-12)
    );
    let end = [0.4, 0.1, -0.4, -2.0, 0.6, 1.8, -0.3];
    assert!(
        s.q(s.len() - 1)
            .iter()
            .zip(end)
            .all(|(q, e)| (q - e).abs() < 1e-12)
    );
    // The torques are the model's inverse dynamics of each sample (the URDF has no friction).
    let mut data = model.create_data();
    for k in (0..s.len()).step_by(37) {
        let tau = tandem::model::rnea(&model, &mut data, s.q(k), s.qdot(k), s.qddot(k)).unwrap();
        assert_eq!(s.tau(k).unwrap(), tau, "sample {k}");
    }
    assert!(plan.sample(0.0).is_err() && plan.sample(Real::NAN).is_err());
}

#[test]
fn the_check_looks_at_and_between_the_gridpoints() {
    let plan = quickstart_ra(&panda(), &quickstart_limits(), 200);
    let report = plan.check().unwrap();
    assert_eq!(report.ok_at_gridpoints, Some(true), "{}", report.summary());
    assert!(report.evaluated.gridpoint_states >= 2 * 200);
    assert!(report.evaluated.between_samples >= 9_000);
    // The planned limits, and the robot's joint ranges (the path's, not imposed by planning).
    assert_eq!(
        report.checked,
        [
            LimitKind::Velocity,
            LimitKind::Acceleration,
            LimitKind::Torque,
            LimitKind::Position
        ]
    );
    // Independent recomputation (RNEA for the torques), not the planner's rows.
    assert!(report.limits.iter().all(|l| l.independent));
    let at_grid = report.at_gridpoints.unwrap();
    assert!(at_grid.max_violation.max() <= report.tolerance);
    // Some limit binds: the motion is as fast as they allow. The certified plan holds its
    // limits at the gridpoints with the margin that keeps them between the gridpoints too; the
    // planner's own plan reaches them at the gridpoints.
    let max = report.max_utilization.max();
    assert!(max > 0.999 && max <= 1.0 + report.tolerance, "{max}");
    let own = Planner::new(&panda(), Arc::new(quickstart_path()), &quickstart_limits())
        .stages(200)
        .certify(CertifySettings::off())
        .plan()
        .unwrap();
    let own_report = own.check().unwrap();
    assert!(own_report.at_gridpoints.unwrap().max_utilization.max() > 0.999_999);
    // Every stage's time adds up to the plan's duration.
    let times = plan.trajectory().unwrap().gridpoint_times();
    assert_eq!(times[times.len() - 1], plan.duration());
}

#[test]
fn the_three_planners_agree() {
    let model = panda();
    let path = quickstart_path();
    let limits = quickstart_limits();
    let durations: Vec<Real> = [Method::Ra, Method::Ni, Method::Dp]
        .into_iter()
        .map(|m| {
            let plan = tandem::plan(&model, &path, &limits, m, 300).unwrap();
            assert_eq!(plan.method(), m);
            // DP's figures are its first plan's: gone when certification replanned.
            let replanned = plan.certification().unwrap().rounds > 0;
            assert_eq!(plan.dp_figures().is_some(), m == Method::Dp && !replanned);
            // Certified: every limit holds at and between the gridpoints.
            let report = plan.check().unwrap();
            assert!(report.ok, "{m:?}: {}", report.summary());
            plan.duration()
        })
        .collect();
    for d in &durations[1..] {
        assert!((d / durations[0] - 1.0).abs() < 2e-3, "{durations:?}");
    }
}

#[test]
fn the_paths_breakpoints_become_gridpoints() {
    // Two straight joint-space segments meeting with a corner at s = 0.37 (no gridpoint of a
    // uniform grid of 10 stages): the planner must stop there.
    let corner = [0.3, -0.2, 0.1, -1.9, 0.2, 1.7, 0.6];
    let (start, end) = (
        [0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8],
        [0.5, 0.1, -0.3, -1.5, 0.4, 2.0, 0.2],
    );
    let slope = |a: &[Real; 7], b: &[Real; 7], len: Real| -> Vec<Real> {
        a.iter().zip(b).map(|(a, b)| (b - a) / len).collect()
    };
    let path = PiecewisePolynomial::from_scipy(
        &[0.0, 0.37, 1.0],
        &[
            vec![slope(&start, &corner, 0.37), slope(&corner, &end, 0.63)],
            vec![start.to_vec(), corner.to_vec()],
        ],
    )
    .unwrap();
    assert_eq!(path.breakpoints(), vec![0.37]);
    let plan = tandem::plan(&panda(), &path, &quickstart_limits(), Method::Ra, 10).unwrap();
    let points = plan.grid().points();
    assert_eq!(plan.grid().stages(), 11);
    let k = points.iter().position(|&s| s == 0.37).unwrap();
    // At rest at the corner, where the joint velocities' directions jump.
    assert_eq!(plan.profile().unwrap().x[k], 0.0);
    let times = plan.trajectory().unwrap().gridpoint_times();
    assert!(plan.trajectory().unwrap().breakpoints().contains(&times[k]));
    let report = plan.check().unwrap();
    assert_eq!(report.ok_at_gridpoints, Some(true), "{}", report.summary());
}

#[test]
fn a_plan_is_a_path_for_the_next_plan() {
    // Re-timing a motion under half the velocity limits: slower, and within them. (The motion
    // starts and ends at rest, where the path in time has q' = 0: the acceleration limits
    // bound the speed there.)
    let model = panda();
    let first = quickstart_ra(&model, &quickstart_limits(), 200);
    let traj = first.trajectory().unwrap();
    let half: Vec<Real> = model
        .bodies()
        .iter()
        .map(|b| 0.5 * b.joint.limits.velocity)
        .collect();
    let limits = quickstart_limits().velocity_symmetric(half.clone());
    let second = tandem::plan(&model, traj, &limits, Method::Ra, 1000).unwrap();
    assert!(second.is_solved());
    assert_eq!(second.grid().domain(), (0.0, first.duration()));
    assert!(second.duration() > first.duration());
    let report = second.check().unwrap();
    assert_eq!(report.ok_at_gridpoints, Some(true), "{}", report.summary());
    // Between the gridpoints a grid planner exceeds a limit slightly (measured: 1.5e-4).
    assert!(
        report.max_utilization.velocity < 1.0 + 5e-4,
        "{}",
        report.summary()
    );
    let s = second.sample(0.005).unwrap();
    // The same geometric path: it ends where the first motion ends.
    let last = first.sample(1.0).unwrap();
    assert_eq!(s.q(s.len() - 1), last.q(last.len() - 1));
}

#[test]
fn the_planner_sets_everything_else() {
    let model = panda();
    let path: Arc<dyn Path> = Arc::new(quickstart_path());
    let base = Planner::new(&model, path.clone(), &quickstart_limits()).stages(200);
    // Moving at the ends.
    let moving = base.clone().boundary(0.2, 0.1).plan().unwrap();
    let x = &moving.profile().unwrap().x;
    assert!((x[0] - 0.04).abs() < 1e-12 && (x[x.len() - 1] - 0.01).abs() < 1e-12);
    assert!(moving.duration() < base.plan().unwrap().duration());
    // The smooth interpolation.
    let smooth = base
        .clone()
        .parameterization(Parameterization::Smooth)
        .plan()
        .unwrap();
    assert_eq!(
        smooth.trajectory().unwrap().parameterization(),
        Parameterization::Smooth
    );
    // An automatic grid and a given one.
    let auto = base
        .clone()
        .auto_grid(tandem::AutoGridSettings::default())
        .plan()
        .unwrap();
    assert!(auto.is_solved() && auto.grid().stages() >= 100);
    let given = Grid::uniform((0.0, 1.0), 50).unwrap();
    let on_given = base.clone().grid(given.clone()).plan().unwrap();
    assert_eq!(on_given.grid(), &given);
    // The problem it solves.
    let problem = base.problem().unwrap();
    assert_eq!((problem.sd_start, problem.sd_end), (0.0, 0.0));
    assert_eq!(problem.constraints.len(), 3);
}

#[test]
fn an_infeasible_plan_says_where_and_has_no_trajectory() {
    // Torque limits far below gravity: the arm cannot even hold still.
    let limits = Limits::new()
        .velocity_from_model()
        .torque_symmetric([1.0; 7]);
    let plan = tandem::plan(&panda(), &quickstart_path(), &limits, Method::Ra, 100).unwrap();
    assert!(!plan.is_solved() && plan.trajectory().is_none() && plan.profile().is_none());
    assert!(plan.duration().is_infinite());
    let inf = plan.infeasibility().unwrap().clone();
    assert!(matches!(plan.outcome(), Outcome::Infeasible(_)));
    assert!(
        inf.constraint
            .as_deref()
            .unwrap_or_default()
            .starts_with("joint_torque")
            || inf.message.contains("joint_torque"),
        "{inf:?}"
    );
    for e in [
        plan.sample(0.01).unwrap_err(),
        plan.check().unwrap_err(),
        plan.clone().into_trajectory().err().unwrap(),
    ] {
        assert_eq!(e, Error::Infeasible(Box::new(inf.clone())));
        assert!(e.to_string().contains(&inf.message));
    }
}

fn plan_error(limits: &Limits) -> String {
    match tandem::plan(&panda(), &quickstart_path(), limits, Method::Ra, 100) {
        Ok(_) => panic!("planned with {limits:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_limits_are_errors_that_name_them() {
    // The Panda's URDF has no acceleration limits.
    let e = plan_error(&Limits::from_model());
    assert!(
        e.contains("limits.acceleration[0] (panda_joint1)") && e.contains("per joint"),
        "{e}"
    );
    let e = plan_error(&Limits::new());
    assert!(e.contains("no limits"), "{e}");
    let e = plan_error(&Limits::new().velocity_symmetric([1.0; 6]));
    assert!(
        e.contains("joint_velocity.lower") && e.contains("6 entries, expected 7"),
        "{e}"
    );
    let e = plan_error(
        &Limits::new().acceleration_bounds([-1.0; 7], [1.0, 1.0, Real::NAN, 1.0, 1.0, 1.0, 1.0]),
    );
    assert!(e.contains("joint_acceleration.upper[2]"), "{e}");
    let e = plan_error(&Limits::new().torque_bounds([1.0; 7], [-1.0; 7]));
    assert!(e.contains("joint_torque.lower[0]"), "{e}");
    let e = plan_error(&Limits::new().cartesian_speed("no_such_frame", 1.0));
    assert!(e.contains("no_such_frame"), "{e}");
    let e = plan_error(&Limits::new().cartesian_speed("panda_hand", -1.0));
    assert!(e.contains("max_speed") && e.contains("-1"), "{e}");
    // A Cartesian speed limit on a real frame plans.
    let ok = quickstart_ra(
        &panda(),
        &quickstart_limits().cartesian_speed("panda_hand", 0.5),
        100,
    );
    assert!(ok.is_solved());
    assert_eq!(
        ok.check().unwrap().checked,
        [
            LimitKind::Velocity,
            LimitKind::Acceleration,
            LimitKind::Torque,
            LimitKind::CartesianSpeed,
            LimitKind::Position
        ]
    );
    // Explicit bounds equal the model's.
    let v: Vec<Real> = panda()
        .bodies()
        .iter()
        .map(|b| b.joint.limits.velocity)
        .collect();
    let a = quickstart_ra(&panda(), &Limits::new().velocity(Bound::symmetric(v)), 100);
    let b = quickstart_ra(&panda(), &Limits::new().velocity_from_model(), 100);
    assert_eq!(a.profile(), b.profile());
}

#[test]
fn bad_plans_are_errors_not_panics() {
    let model = panda();
    let limits = quickstart_limits();
    // Zero stages; too many.
    let e = tandem::plan(&model, &quickstart_path(), &limits, Method::Ra, 0).unwrap_err();
    assert!(e.to_string().contains("at least one stage"), "{e}");
    assert!(tandem::plan(&model, &quickstart_path(), &limits, Method::Ra, usize::MAX).is_err());
    // A path for another robot.
    let two = CubicSpline::not_a_knot(&uniform_knots(2), &[[0.0, 0.0], [1.0, 1.0]]).unwrap();
    let e = tandem::plan(&model, &two, &limits, Method::Ra, 100).unwrap_err();
    assert!(e.to_string().contains("expected 2"), "{e}");
    // Negative boundary speed.
    let e = Planner::new(&model, Arc::new(quickstart_path()), &limits)
        .boundary(-1.0, 0.0)
        .plan()
        .unwrap_err();
    assert!(e.to_string().contains("boundary.sd_start"), "{e}");
    // RA cannot plan torque-speed laws; it says which planners can.
    let law = tandem::model_from_toml_str(
        r#"
        name = "one"
        [[joint]]
        name = "j"
        type = "revolute"
        axis = [0, 1, 0]
        limits = { velocity = 2.0, effort = 30.0 }
        link = { name = "rod", length = 1.0, mass = 1.0 }
        [joint.actuator]
        viscous_friction = 0.5
        "#,
    )
    .unwrap();
    let path = CubicSpline::not_a_knot(&uniform_knots(2), &[[0.0], [1.0]]).unwrap();
    let limits = Limits::new().velocity_from_model().torque_from_model();
    let law = Arc::new(law);
    let e = tandem::plan(&law, &path, &limits, Method::Ra, 50).unwrap_err();
    assert!(e.to_string().contains("NI or DP"), "{e}");
    let dp = tandem::plan(&law, &path, &limits, Method::Dp, 50).unwrap();
    assert!(dp.is_solved() && dp.check().unwrap().ok_at_gridpoints == Some(true));
}

#[test]
fn a_kinematic_plan_is_the_plan_with_a_model_under_the_same_limits() {
    let model = panda();
    let path = Arc::new(quickstart_path());
    let velocity: Vec<Real> = (0..7).map(|j| model.joint(j).limits.velocity).collect();
    let limits = Limits::new()
        .velocity_symmetric(velocity)
        .acceleration_symmetric(FRANKA_ACCELERATION);
    for method in [Method::Ra, Method::Ni] {
        let with_model = Planner::new(&model, path.clone(), &limits)
            .method(method)
            .stages(300)
            .plan()
            .unwrap();
        let kinematic = Planner::kinematic(path.clone(), &limits)
            .method(method)
            .stages(300)
            .plan()
            .unwrap();
        assert!(kinematic.is_solved() && with_model.is_solved());
        assert_eq!(kinematic.duration(), with_model.duration(), "{method:?}");
        assert_eq!(
            kinematic.profile().unwrap().x,
            with_model.profile().unwrap().x
        );
        let report = kinematic.check().unwrap();
        assert!(report.ok, "{}", report.summary());
        let samples = kinematic.sample(0.01).unwrap();
        assert!(samples.tau.is_empty(), "no model, no torques");
    }
}

#[test]
fn a_kinematic_plan_refuses_limits_that_need_a_model() {
    let path = Arc::new(quickstart_path());
    for (limits, named) in [
        (Limits::new().velocity_from_model(), "limits.velocity"),
        (Limits::new().torque_symmetric([87.0; 7]), "limits.torque"),
        (
            Limits::new()
                .velocity_symmetric([1.0; 7])
                .cartesian_speed("panda_hand", 1.0),
            "limits.cartesian_speed",
        ),
    ] {
        let err = Planner::kinematic(path.clone(), &limits)
            .plan()
            .unwrap_err();
        let message = err.to_string();
        assert!(
            message.contains(named) && message.contains("needs a robot model"),
            "{message}"
        );
    }
    // Wrong lengths are named as with a model.
    let err = Planner::kinematic(path, &Limits::new().velocity_symmetric([1.0; 6]))
        .plan()
        .unwrap_err();
    assert!(err.to_string().contains("velocity"), "{err}");
}
