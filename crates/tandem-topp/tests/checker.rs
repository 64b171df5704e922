//! The checker on RA trajectories (and on NI's and DP's): no violation at the gridpoints, measured (and shrinking)
//! violations between them for both parameterizations, violations of scaled profiles caught at
//! the right limit and joint, external samples with finite differences, the rows-based route,
//! torque-speed laws, friction and Cartesian speed.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::sync::Arc;
use tandem_fixtures::fixture;
use tandem_model::chain::TorqueSpeedSpec;
use tandem_model::sample::{RandomChainOptions, SplitMix64, random_chain};
use tandem_model::{BrakingQuadrant, Model};
use tandem_path::{CubicSpline, Path, uniform_knots};
use tandem_topp::checker::{
    CheckReport, CheckSettings, Derivative, ExternalSamples, LimitKind, Limits, check_samples,
    check_trajectory,
};
use tandem_topp::constraints::{
    CartesianSpeed, JointAcceleration, JointTorque, JointVelocity, TorqueOptions,
};
use tandem_topp::planners::{DpSettings, NiSettings, RaSettings, solve_dp, solve_ni, solve_ra};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::rows::Discretization;
use tandem_topp::sample::{RandomProblemOptions, gravity_torque_limits, random_problem};
use tandem_topp::trajectory::{Parameterization, Trajectory, TrajectoryOptions};
use tandem_topp::{Grid, GridRows, Outcome, Problem, Profile};

const PROBLEMS: [&str; 3] = ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"];
const KINDS: [Parameterization; 2] = [
    Parameterization::ConstantAcceleration,
    Parameterization::Smooth,
];
const GRID_BOUND: f64 = 1e-6;

fn cases() -> u64 {
    tandem_fixtures::random_cases(6)
}

/// A fixture problem rebuilt with its constraints registered (the same constraints
/// `load_problem_file` makes), and the limits of the registry.
fn fixture_problem(name: &str) -> (Problem, Limits) {
    let loaded = load_problem_file(fixture(&format!("topp/problems/{name}.json"))).unwrap();
    let c = &loaded.spec.constraints;
    let names = loaded.model.joint_names();
    let mut p = Problem::new(loaded.problem.path.clone())
        .with_model(loaded.model.clone())
        .with_boundary(loaded.problem.sd_start, loaded.problem.sd_end);
    if let Some(v) = &c.joint_velocity {
        p = p.with_constraint(Arc::new(JointVelocity::new(
            names.clone(),
            v.lower.clone(),
            v.upper.clone(),
        )));
    }
    if let Some(a) = &c.joint_acceleration {
        assert_eq!(a.discretization.as_deref(), Some("interpolation"));
        p = p.with_constraint(Arc::new(JointAcceleration::new(
            names.clone(),
            a.lower.clone(),
            a.upper.clone(),
            Discretization::Interpolation,
        )));
    }
    if let Some(t) = &c.joint_torque {
        assert_eq!(t.discretization.as_deref(), Some("collocation"));
        p = p.with_constraint(Arc::new(JointTorque::new(
            loaded.model.clone(),
            t.lower.clone(),
            t.upper.clone(),
            TorqueOptions {
                discretization: Discretization::Collocation,
                friction: false,
                speed_law: false,
            },
        )));
    }
    assert_eq!(p.constraints.len(), loaded.problem.constraints.len());
    let limits = Limits::from_problem(&p).unwrap();
    assert!(limits.entries().iter().all(|l| l.is_independent()));
    (p, limits)
}

/// A seeded random problem (robot and path of `tandem_topp::sample`) with registered
/// velocity, optional acceleration and torque limits.
fn random_case(seed: u64) -> (Problem, Limits) {
    let opts = RandomProblemOptions::mixed(seed);
    let base = random_problem(seed, &opts).unwrap();
    let model = base.model.clone().unwrap();
    let mut p = Problem::new(base.path.clone())
        .with_model(model.clone())
        .with_constraint(Arc::new(JointVelocity::from_model(&model)));
    if opts.acceleration {
        let a = JointAcceleration::from_model(&model, Discretization::Interpolation);
        p = p.with_constraint(Arc::new(a));
    }
    let t = gravity_torque_limits(&model, base.path.as_ref(), opts.torque_margin).unwrap();
    p = p.with_constraint(Arc::new(JointTorque::new(
        model.clone(),
        t.iter().map(|x| -x).collect(),
        t,
        TorqueOptions::default(),
    )));
    let limits = Limits::from_problem(&p).unwrap();
    (p, limits)
}

fn ra(problem: &Problem, n: usize) -> Profile {
    let grid = Grid::uniform(problem.path.domain(), n).unwrap();
    match solve_ra(problem, &grid, &RaSettings::default())
        .unwrap()
        .outcome
    {
        Outcome::Solved(p) => p,
        Outcome::Infeasible(i) => panic!("infeasible: {}", i.message),
    }
}

fn trajectory(problem: &Problem, profile: &Profile, kind: Parameterization) -> Trajectory {
    Trajectory::new(
        problem,
        profile,
        &TrajectoryOptions {
            parameterization: kind,
            friction: true,
        },
    )
    .unwrap()
}

fn kind_row(report: &CheckReport, which: &str, kind: LimitKind) -> (f64, f64) {
    let f = match which {
        "at" => report.at_gridpoints.unwrap(),
        _ => report.between_gridpoints.unwrap(),
    };
    (f.max_violation.get(kind), f.max_utilization.get(kind))
}

#[test]
fn ra_trajectories_respect_the_limits_at_gridpoints_and_converge_between() {
    eprintln!(
        "{:<20} {:>6} {:<22} {:<13} {:>12} {:>12} {:>12} {:>12}",
        "problem",
        "N",
        "parameterization",
        "limit",
        "viol@grid",
        "util@grid",
        "viol between",
        "util between"
    );
    for name in PROBLEMS {
        let (problem, limits) = fixture_problem(name);
        // between[kind][limit] over N.
        let mut between: Vec<Vec<Vec<f64>>> = vec![vec![Vec::new(); LimitKind::ALL.len()]; 2];
        for n in [100usize, 1000, 10000] {
            let profile = ra(&problem, n);
            for (ki, kind) in KINDS.iter().enumerate() {
                let traj = trajectory(&problem, &profile, *kind);
                let report = check_trajectory(&traj, &limits, &CheckSettings::default()).unwrap();
                for lk in &report.checked {
                    let (vg, ug) = kind_row(&report, "at", *lk);
                    let (vb, ub) = kind_row(&report, "between", *lk);
                    let at = report
                        .worst_between_gridpoints(*lk)
                        .and_then(|l| l.between_gridpoints.map(|e| (l.label.clone(), e)))
                        .map(|(j, e)| format!("{j} s={:.4}", e.s.unwrap_or(f64::NAN)))
                        .unwrap_or_default();
                    eprintln!(
                        "{name:<20} {n:>6} {:<22} {:<13} {vg:>12.3e} {ug:>12.9} {vb:>12.3e} {ub:>12.9}  {at}",
                        kind.name(),
                        lk.name()
                    );
                    between[ki][*lk as usize].push(vb);
                    if *kind == Parameterization::ConstantAcceleration {
                        assert!(
                            vg <= GRID_BOUND,
                            "{name} N={n} {}: violation {vg:.3e} at the gridpoints\n{}",
                            lk.name(),
                            report.summary()
                        );
                    }
                }
            }
        }
        for (ki, kind) in KINDS.iter().enumerate() {
            for (lk, v) in between[ki].iter().enumerate() {
                for w in v.windows(2) {
                    // Strictly smaller where there is something to shrink.
                    assert!(
                        w[1] < w[0] || w[0] <= 1e-12,
                        "{name} {} limit kind #{lk}: between-gridpoint violation {:?} does not decrease with N",
                        kind.name(),
                        v
                    );
                }
            }
        }
    }
}

#[test]
fn ni_and_dp_plans_respect_the_limits_at_gridpoints() {
    // Every planner's profile, followed with constant acceleration per stage, must hold at the
    // gridpoints: NI's after lowering its sampled curve, DP's by construction.
    let mut cases_: Vec<(String, Problem, Limits)> = PROBLEMS
        .iter()
        .map(|name| {
            let (p, l) = fixture_problem(name);
            (name.to_string(), p, l)
        })
        .collect();
    for seed in 0..cases().min(4) {
        let (p, l) = random_case(seed);
        cases_.push((format!("random seed {seed}"), p, l));
    }
    for (name, problem, limits) in &cases_ {
        for n in [100usize, 1000] {
            let grid = Grid::uniform(problem.path.domain(), n).unwrap();
            let ni = solve_ni(problem, &grid, &NiSettings::default()).unwrap();
            let dp = solve_dp(problem, &grid, &DpSettings::default())
                .unwrap()
                .outcome;
            for (method, outcome) in [("ni", ni), ("dp", dp)] {
                let profile = match outcome {
                    Outcome::Solved(p) => p,
                    Outcome::Infeasible(i) => panic!("{name} {method}: {}", i.message),
                };
                let traj = trajectory(problem, &profile, Parameterization::ConstantAcceleration);
                let report = check_trajectory(&traj, limits, &CheckSettings::default()).unwrap();
                for lk in &report.checked {
                    let (vg, ug) = kind_row(&report, "at", *lk);
                    eprintln!(
                        "{name} {method} N={n} {}: at the gridpoints violation {vg:.1e}, utilization {ug:.6}",
                        lk.name()
                    );
                    assert!(
                        vg <= GRID_BOUND,
                        "{name} {method} N={n} {}: {vg:e} at the gridpoints\n{}",
                        lk.name(),
                        report.summary()
                    );
                }
            }
        }
    }
}

#[test]
fn random_problems_respect_the_limits_at_gridpoints_and_converge_between() {
    for seed in 0..cases() {
        let (problem, limits) = random_case(seed);
        let mut between: Vec<Vec<Vec<f64>>> = vec![vec![Vec::new(); LimitKind::ALL.len()]; 2];
        for n in [100usize, 1000, 10000] {
            let profile = ra(&problem, n);
            for (ki, kind) in KINDS.iter().enumerate() {
                let traj = trajectory(&problem, &profile, *kind);
                let report = check_trajectory(&traj, &limits, &CheckSettings::default()).unwrap();
                let mut line = format!("random seed {seed:<3} N={n:<6} {:<22}", kind.name());
                for lk in &report.checked {
                    let (vg, _) = kind_row(&report, "at", *lk);
                    let (vb, _) = kind_row(&report, "between", *lk);
                    line.push_str(&format!(" {}: at {vg:.1e} between {vb:.2e};", lk.name()));
                    between[ki][*lk as usize].push(vb);
                    if *kind == Parameterization::ConstantAcceleration {
                        assert!(
                            vg <= GRID_BOUND,
                            "seed {seed} N={n} {}: {vg:e} at the gridpoints\n{}",
                            lk.name(),
                            report.summary()
                        );
                    }
                }
                eprintln!("{line}");
            }
        }
        // Asymptotically the violation shrinks like Delta; before that it need not: seed 30 has
        // its worst torque just after a tangency with the velocity limit and goes 2.3e-3, 4.0e-3,
        // 4.6e-4 at N = 100, 1000, 10000. So: smaller at N = 10000 than at 1000 and at 100, and
        // every other rise is printed.
        for (ki, kind) in KINDS.iter().enumerate() {
            for (lk, v) in between[ki].iter().enumerate() {
                if v.len() == 3 && v[1] > v[0] && v[0] > 1e-12 {
                    eprintln!(
                        "seed {seed} {} limit kind #{lk}: NOT MONOTONE from N = 100 to 1000: {v:?}",
                        kind.name()
                    );
                }
                if let [a, b, c] = v[..] {
                    assert!(
                        (c < b || b <= 1e-12) && (c < a || a <= 1e-12),
                        "seed {seed} {} limit kind #{lk}: {v:?} does not decrease from N = 1000 or 100 to 10000",
                        kind.name()
                    );
                }
            }
        }
    }
}

/// The utilization of `value` against its bounds, as the checker documents it.
fn util(value: f64, lo: f64, hi: f64) -> f64 {
    let up = if hi.is_finite() {
        (value - hi) / hi.abs()
    } else {
        f64::NEG_INFINITY
    };
    let dn = if lo.is_finite() {
        (lo - value) / lo.abs()
    } else {
        f64::NEG_INFINITY
    };
    (1.0 + up.max(dn)).max(0.0)
}

/// Lower and upper bounds per joint.
type Bounds = (Vec<f64>, Vec<f64>);

/// Bounds of one constraint of a fixture problem file.
fn file_bounds(name: &str, which: &str) -> Bounds {
    let loaded = load_problem_file(fixture(&format!("topp/problems/{name}.json"))).unwrap();
    let c = loaded.spec.constraints;
    let b = match which {
        "joint_velocity" => c.joint_velocity,
        "joint_acceleration" => c.joint_acceleration,
        _ => c.joint_torque,
    }
    .unwrap();
    (b.lower, b.upper)
}

#[test]
fn scaled_profiles_are_caught_at_the_right_limit_and_joint() {
    // x and u scaled by (1 + e)^2: joint velocities grow by 1 + e, accelerations by (1 + e)^2,
    // torques by (1 + e)^2 except what holds gravity. The expected worst violations at the
    // gridpoints are predicted from the path (velocity) and from the constraint rows
    // a u + b x + c (acceleration, torque), a route the checker does not take (it calls RNEA).
    let e = 0.03;
    let k = (1.0 + e) * (1.0 + e);
    for name in PROBLEMS {
        let (problem, limits) = fixture_problem(name);
        let n = 100;
        let profile = ra(&problem, n);
        let scaled = Profile {
            x: profile.x.iter().map(|x| x * k).collect(),
            u: profile.u.iter().map(|u| u * k).collect(),
            ..profile.clone()
        };
        let traj = trajectory(&problem, &scaled, Parameterization::ConstantAcceleration);
        let report = check_trajectory(&traj, &limits, &CheckSettings::default()).unwrap();
        assert!(!report.ok && report.ok_at_gridpoints == Some(false));
        let grid = Grid::uniform((0.0, 1.0), n).unwrap();
        let rows = GridRows::build(&problem, &grid).unwrap();
        let names = problem.joint_names.clone();
        let dof = problem.dof();
        // Predicted worst utilization per (kind, joint) at the gridpoint states.
        let mut predicted: Vec<(LimitKind, Vec<f64>)> = Vec::new();
        let (mut q, mut dq, mut ddq) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
        let (vlo, vhi) = file_bounds(name, "joint_velocity");
        let mut per_joint = vec![0.0f64; dof];
        for (i, &s) in grid.points().iter().enumerate() {
            if i == n {
                problem.path.eval_left(s, &mut q, &mut dq, &mut ddq);
            } else {
                problem.path.eval(s, &mut q, &mut dq, &mut ddq);
            }
            for j in 0..dof {
                per_joint[j] = per_joint[j].max(util(dq[j] * scaled.x[i].sqrt(), vlo[j], vhi[j]));
            }
        }
        predicted.push((LimitKind::Velocity, per_joint));
        for (cname, kind) in [
            ("joint_acceleration", LimitKind::Acceleration),
            ("joint_torque", LimitKind::Torque),
        ] {
            let Some(ci) = problem.constraints.iter().position(|c| c.name() == cname) else {
                continue;
            };
            let mut per_joint = vec![0.0f64; dof];
            for (r, id) in rows.ids.iter().enumerate() {
                if id.constraint != ci {
                    continue;
                }
                for i in 0..n {
                    let mut states = vec![(rows.row(i, r), scaled.x[i])];
                    if rows.interpolated[r] {
                        states.push((rows.row_from_left(i + 1, r), scaled.x[i + 1]));
                    }
                    for (row, x) in states {
                        let u = util(row.a * scaled.u[i] + row.b * x + row.c, row.lo, row.hi);
                        per_joint[id.row] = per_joint[id.row].max(u);
                    }
                }
            }
            predicted.push((kind, per_joint));
        }
        let at = report.at_gridpoints.unwrap();
        for (kind, per_joint) in predicted {
            for (j, u) in per_joint.iter().enumerate() {
                let got = report
                    .limit(kind, &names[j])
                    .unwrap()
                    .at_gridpoints
                    .unwrap();
                assert!(
                    (got.utilization - u).abs() <= 1e-9 * u.max(1.0),
                    "{name} {} {}: checker {} vs predicted {u}",
                    kind.name(),
                    names[j],
                    got.utilization
                );
            }
            let u_max = per_joint.iter().cloned().fold(0.0, f64::max);
            let row = report.worst_at_gridpoints(kind).unwrap();
            let joint = row.joint.unwrap();
            let tied: Vec<&str> = (0..dof)
                .filter(|&j| per_joint[j] >= u_max - 1e-9)
                .map(|j| names[j].as_str())
                .collect();
            eprintln!(
                "{name} scaled by {:.0} % in speed: {} predicted {:.6} % over at {tied:?}, checker {:.6} % over at {} (t = {:.4} s)",
                100.0 * e,
                kind.name(),
                100.0 * (u_max - 1.0),
                100.0 * at.max_violation.get(kind),
                row.label,
                row.at_gridpoints.unwrap().t
            );
            assert!(
                u_max > 1.0 + 1e-3,
                "{name} {}: the scaled profile should violate",
                kind.name()
            );
            assert!((at.max_utilization.get(kind) - u_max).abs() <= 1e-9 * u_max);
            assert!(tied.contains(&row.label.as_str()), "{name} {}", kind.name());
            assert!(per_joint[joint] >= u_max - 1e-9);
            assert!(report.max_violation.get(kind) >= u_max - 1.0 - 1e-12);
        }
        assert!(
            report.summary().contains("LIMITS EXCEEDED"),
            "{}",
            report.summary()
        );
    }
}

/// Central differences on a uniform grid (second-order one-sided at the ends), row-major.
fn fd_first(h: f64, f: &[f64], n: usize) -> Vec<f64> {
    let m = f.len() / n;
    let mut out = vec![0.0; f.len()];
    for k in 0..m {
        for j in 0..n {
            let v = |i: usize| f[i * n + j];
            out[k * n + j] = if k == 0 {
                (-3.0 * v(0) + 4.0 * v(1) - v(2)) / (2.0 * h)
            } else if k == m - 1 {
                (3.0 * v(k) - 4.0 * v(k - 1) + v(k - 2)) / (2.0 * h)
            } else {
                (v(k + 1) - v(k - 1)) / (2.0 * h)
            };
        }
    }
    out
}

/// Second differences on a uniform grid (the ends take their neighbours' stencils).
fn fd_second(h: f64, f: &[f64], n: usize) -> Vec<f64> {
    let m = f.len() / n;
    let mut out = vec![0.0; f.len()];
    for k in 0..m {
        let c = k.clamp(1, m - 2);
        for j in 0..n {
            let v = |i: usize| f[i * n + j];
            out[k * n + j] = (v(c + 1) - 2.0 * v(c) + v(c - 1)) / (h * h);
        }
    }
    out
}

#[test]
fn external_samples_with_finite_differences_give_the_same_verdict() {
    // Positions sampled every dt = 1 ms, checked without their derivatives. The finite-
    // difference error is measured here: with the test's own differences of the samples, the
    // largest change of any sample's utilization (per kind, over joints) against the exact
    // derivatives. The checker's worst utilization per kind may move by at most that
    // (|max a - max b| <= max |a - b|), and the verdict and the most utilized limit and joint
    // must not change.
    let dt = 1e-3;
    let settings = CheckSettings::default();
    for name in PROBLEMS {
        let (problem, limits) = fixture_problem(name);
        let model = problem.model.clone().unwrap();
        let mut data = model.create_data();
        let n = problem.dof();
        let bounds: Vec<(LimitKind, Bounds)> = [
            (LimitKind::Velocity, "joint_velocity"),
            (LimitKind::Acceleration, "joint_acceleration"),
            (LimitKind::Torque, "joint_torque"),
        ]
        .into_iter()
        .filter(|(k, _)| limits.kinds().contains(k))
        .map(|(k, w)| (k, file_bounds(name, w)))
        .collect();
        let profile = ra(&problem, 1000);
        for scale in [1.0, 1.03] {
            let k = scale * scale;
            let p = Profile {
                x: profile.x.iter().map(|x| x * k).collect(),
                u: profile.u.iter().map(|u| u * k).collect(),
                ..profile.clone()
            };
            for kind in KINDS {
                let traj = trajectory(&problem, &p, kind);
                let m = (traj.duration() / dt).floor() as usize;
                let times: Vec<f64> = (0..=m).map(|i| i as f64 * dt).collect();
                let smp = traj.sample_at(&times).unwrap();
                let exact = check_samples(
                    &ExternalSamples::from_trajectory_samples(&smp),
                    &limits,
                    &settings,
                )
                .unwrap();
                let positions = ExternalSamples::new(smp.t.clone(), smp.q.clone());
                let fd = check_samples(&positions, &limits, &settings).unwrap();
                let mut with_qdot = positions.clone();
                with_qdot.qdot = Some(smp.qdot.clone());
                let fd_qdot = check_samples(&with_qdot, &limits, &settings).unwrap();
                assert_eq!(fd.derivatives.qdot, Derivative::CentralDifferencesOfQ);
                assert_eq!(fd.derivatives.qddot, Derivative::SecondDifferencesOfQ);
                assert_eq!(fd_qdot.derivatives.qdot, Derivative::Given);
                assert_eq!(
                    fd_qdot.derivatives.qddot,
                    Derivative::CentralDifferencesOfQdot
                );
                // The finite-difference error, per kind, for both routes.
                let routes = [
                    (fd_first(dt, &smp.q, n), fd_second(dt, &smp.q, n)),
                    (smp.qdot.clone(), fd_first(dt, &smp.qdot, n)),
                ];
                let mut line = format!("{name} x{scale:.2} {:<22}", kind.name());
                for (lk, (lo, hi)) in &bounds {
                    let mut err = [0.0f64; 2];
                    for (r, (qd, qdd)) in routes.iter().enumerate() {
                        for i in 0..smp.len() {
                            let span = i * n..(i + 1) * n;
                            let pair = match lk {
                                LimitKind::Velocity => {
                                    (smp.qdot[span.clone()].to_vec(), qd[span].to_vec())
                                }
                                LimitKind::Acceleration => {
                                    (smp.qddot[span.clone()].to_vec(), qdd[span].to_vec())
                                }
                                _ => {
                                    let q = &smp.q[span.clone()];
                                    let a = tandem_model::rnea(
                                        &model,
                                        &mut data,
                                        q,
                                        &smp.qdot[span.clone()],
                                        &smp.qddot[span.clone()],
                                    )
                                    .unwrap()
                                    .to_vec();
                                    let b = tandem_model::rnea(
                                        &model,
                                        &mut data,
                                        q,
                                        &qd[span.clone()],
                                        &qdd[span],
                                    )
                                    .unwrap()
                                    .to_vec();
                                    (a, b)
                                }
                            };
                            for j in 0..n {
                                let d = (util(pair.0[j], lo[j], hi[j])
                                    - util(pair.1[j], lo[j], hi[j]))
                                .abs();
                                err[r] = err[r].max(d);
                            }
                        }
                    }
                    let (ue, uf, uq) = (
                        exact.max_utilization.get(*lk),
                        fd.max_utilization.get(*lk),
                        fd_qdot.max_utilization.get(*lk),
                    );
                    line.push_str(&format!(
                        " {}: {ue:.6}, fd(q) {:+.1e} (error {:.1e}), fd(qdot) {:+.1e} (error {:.1e});",
                        lk.name(),
                        uf - ue,
                        err[0],
                        uq - ue,
                        err[1]
                    ));
                    assert!((uf - ue).abs() <= err[0] + 1e-12, "{line}");
                    assert!((uq - ue).abs() <= err[1] + 1e-12, "{line}");
                }
                eprintln!("{line}");
                assert_eq!(fd.ok, exact.ok, "{line}");
                assert_eq!(fd_qdot.ok, exact.ok, "{line}");
                let (we, wf) = (exact.worst.clone().unwrap(), fd.worst.clone().unwrap());
                assert_eq!((we.kind, &we.label), (wf.kind, &wf.label), "{line}");
                if scale > 1.0 {
                    assert!(!fd.ok && !exact.ok);
                }
            }
        }
    }
}

#[test]
fn constraints_checked_through_their_rows_give_the_same_figures() {
    // The fixture problems as load_problem_file builds them (nothing registered): every limit
    // is checked through its canonical rows, and the figures equal the typed (RNEA) ones.
    for name in PROBLEMS {
        let loaded = load_problem_file(fixture(&format!("topp/problems/{name}.json"))).unwrap();
        let rows_limits = Limits::rows_only(&loaded.problem).unwrap();
        // Every constraint through its rows (the joint ranges are no constraint).
        assert!(
            rows_limits
                .entries()
                .iter()
                .filter(|l| l.kind() != LimitKind::Position)
                .all(|l| !l.is_independent())
        );
        let (problem, typed) = fixture_problem(name);
        let profile = ra(&problem, 300);
        for kind in KINDS {
            let traj = trajectory(&problem, &profile, kind);
            let a = check_trajectory(&traj, &typed, &CheckSettings::default()).unwrap();
            let b = check_trajectory(&traj, &rows_limits, &CheckSettings::default()).unwrap();
            assert_eq!(a.checked, b.checked);
            assert_eq!(a.limits.len(), b.limits.len());
            let mut worst: f64 = 0.0;
            for (la, lb) in a.limits.iter().zip(&b.limits) {
                assert_eq!((la.kind, &la.label), (lb.kind, &lb.label));
                // Joint ranges are checked the same way in both (no constraint rows).
                let range = la.kind == LimitKind::Position;
                assert!(la.independent && (range || !lb.independent));
                for (x, y) in [
                    (la.at_gridpoints, lb.at_gridpoints),
                    (la.between_gridpoints, lb.between_gridpoints),
                ] {
                    let (x, y) = (x.unwrap(), y.unwrap());
                    worst = worst.max((x.utilization - y.utilization).abs());
                    assert!(
                        (x.utilization - y.utilization).abs() <= 1e-9,
                        "{name} {} {}: {} vs {}",
                        la.kind.name(),
                        la.label,
                        x.utilization,
                        y.utilization
                    );
                }
            }
            eprintln!(
                "{name} {}: typed vs rows, largest utilization difference {worst:.1e}",
                kind.name()
            );
        }
    }
}

/// A random robot whose joints have viscous friction and linear torque-speed laws, and a path.
fn geared_robot(seed: u64) -> (Arc<Model>, Arc<dyn Path>) {
    let mut chain = random_chain(
        seed,
        &RandomChainOptions {
            dof: 4,
            ..RandomChainOptions::default()
        },
    );
    for j in &mut chain.joints {
        j.actuator.viscous_friction = Some(0.8);
        j.actuator.torque_speed = Some(TorqueSpeedSpec::Linear {
            no_load_speed: Some(2.0 * j.limits.velocity.unwrap_or(2.0)),
            motor_no_load_speed: None,
            fraction_at_velocity_limit: None,
            braking: BrakingQuadrant::MotorLine,
        });
    }
    let model = Arc::new(chain.build().unwrap());
    let mut rng = SplitMix64::new(seed ^ 0xC0FFEE);
    let waypoints: Vec<Vec<f64>> = (0..5).map(|_| rng.vector(model.dof(), -1.0, 1.0)).collect();
    let path: Arc<dyn Path> =
        Arc::new(CubicSpline::not_a_knot(&uniform_knots(5), &waypoints).unwrap());
    (model, path)
}

#[test]
fn speed_laws_friction_and_cartesian_speed_agree_with_the_rows() {
    for seed in 0..cases().min(4) {
        let (model, path) = geared_robot(seed);
        let t = gravity_torque_limits(&model, path.as_ref(), 2.0).unwrap();
        // RA plans with constant limits and no friction; the check adds friction and the laws.
        let plan = Problem::new(path.clone())
            .with_model(model.clone())
            .with_constraint(Arc::new(JointVelocity::from_model(&model)))
            .with_constraint(Arc::new(JointTorque::new(
                model.clone(),
                t.iter().map(|x| -x).collect(),
                t.clone(),
                TorqueOptions {
                    friction: false,
                    speed_law: false,
                    ..TorqueOptions::default()
                },
            )));
        let profile = ra(&plan, 200);
        let law = Arc::new(JointTorque::new(
            model.clone(),
            t.iter().map(|x| -x).collect(),
            t.clone(),
            TorqueOptions::default(),
        ));
        let frame = model.last_body_frame().unwrap();
        let checked = Problem::new(path.clone())
            .with_model(model.clone())
            .with_constraint(law)
            .with_constraint(Arc::new(CartesianSpeed::new(model.clone(), frame, 0.5)));
        let typed = Limits::from_problem(&checked).unwrap();
        assert!(typed.entries().iter().all(|l| l.is_independent()));
        assert_eq!(typed.torque_friction(), Some(true));
        let rows = Limits::rows_only(&checked).unwrap();
        for kind in KINDS {
            let traj = Trajectory::new(
                &checked,
                &profile,
                &TrajectoryOptions {
                    parameterization: kind,
                    friction: typed.torque_friction().unwrap(),
                },
            )
            .unwrap();
            let a = check_trajectory(&traj, &typed, &CheckSettings::default()).unwrap();
            let b = check_trajectory(&traj, &rows, &CheckSettings::default()).unwrap();
            assert_eq!(
                a.checked,
                vec![LimitKind::Torque, LimitKind::CartesianSpeed]
            );
            for (la, lb) in a.limits.iter().zip(&b.limits) {
                let (x, y) = (la.worst.unwrap(), lb.worst.unwrap());
                assert!(
                    (x.utilization - y.utilization).abs() <= 1e-9 * x.utilization.max(1.0),
                    "seed {seed} {} {}: {} vs {}",
                    la.kind.name(),
                    la.label,
                    x.utilization,
                    y.utilization
                );
            }
            // The bounds recorded at each joint's worst torque are the torque-speed law's at the
            // joint speed there; somewhere the law has moved them off the stall torque.
            let mut st = traj.new_state();
            let mut moved = false;
            for row in a.limits.iter().filter(|l| l.kind == LimitKind::Torque) {
                let (j, w) = (row.joint.unwrap(), row.worst.unwrap());
                traj.eval(w.t, &mut st).unwrap();
                let (lo, hi) = model.joint(j).actuator.torque_bounds(t[j], st.qdot[j]);
                assert!(
                    (w.lower.unwrap() - lo).abs() <= 1e-9 * t[j]
                        && (w.upper.unwrap() - hi).abs() <= 1e-9 * t[j],
                    "seed {seed} {}: bounds [{}, {}] vs law [{lo}, {hi}]",
                    row.label,
                    w.lower.unwrap(),
                    w.upper.unwrap()
                );
                moved |= (hi - t[j]).abs() > 1e-3 * t[j];
            }
            assert!(moved, "seed {seed}: the speed law never moved a bound");
            let row = a.worst_of(LimitKind::Torque).unwrap();
            let worst = row.worst.unwrap();
            eprintln!(
                "seed {seed} {}: worst torque {:.4} of the limit ({:.3} N m against [{:.3}, {:.3}] N m, stall {:.3}, at t = {:.3} s, {}), cartesian speed {:.4} of 0.5 m/s",
                kind.name(),
                worst.utilization,
                worst.value,
                worst.lower.unwrap(),
                worst.upper.unwrap(),
                t[row.joint.unwrap()],
                worst.t,
                row.label,
                a.max_utilization.cartesian_speed
            );
        }
    }
}

#[test]
fn reports_serialize_to_the_cli_json() {
    let (problem, limits) = fixture_problem("b2_panda_vat_tight");
    let profile = ra(&problem, 100);
    let traj = trajectory(&problem, &profile, Parameterization::ConstantAcceleration);
    let report = check_trajectory(&traj, &limits, &CheckSettings::default()).unwrap();
    let v = serde_json::to_value(&report).unwrap();
    for k in ["velocity", "acceleration", "torque", "cartesian_speed"] {
        assert!(v["max_violation"][k].is_f64(), "{k}: {v}");
        assert!(v["max_utilization"][k].is_f64());
        assert!(v["at_gridpoints"]["max_violation"][k].is_f64());
        assert!(v["between_gridpoints"]["max_violation"][k].is_f64());
    }
    assert!(v["max_violation"].get("canonical").is_none());
    assert_eq!(v["max_violation"]["cartesian_speed"], 0.0);
    assert_eq!(v["ok"], false);
    assert_eq!(v["ok_at_gridpoints"], true);
    assert_eq!(v["source"], "trajectory");
    assert_eq!(v["parameterization"], "constant_acceleration");
    assert_eq!(v["derivatives"]["qdot"], "trajectory");
    // The planned kinds, and the robot's joint ranges.
    assert_eq!(
        v["checked"],
        serde_json::json!(["velocity", "acceleration", "torque", "position"])
    );
    let worst = &v["worst"];
    assert_eq!(worst["kind"], "torque");
    assert!(worst["t"].is_f64() && worst["s"].is_f64() && worst["label"].is_string());
    assert_eq!(worst["location"], "between_gridpoints");
    assert_eq!(v["limits"].as_array().unwrap().len(), 4 * 7);
    let text = report.summary();
    eprintln!("{text}");
    assert!(
        text.contains("OK at the gridpoints, exceeded between them"),
        "{text}"
    );
    assert!(
        text.contains("torque") && text.contains("between gridpoints"),
        "{text}"
    );
    eprintln!(
        "{}",
        serde_json::to_string_pretty(&v["max_violation"]).unwrap()
    );
    // Samples: no gridpoint figures.
    let smp = traj.sample(0.01).unwrap();
    let r = check_samples(
        &ExternalSamples::new(smp.t.clone(), smp.q.clone()),
        &limits,
        &CheckSettings::default(),
    )
    .unwrap();
    let v = serde_json::to_value(&r).unwrap();
    assert!(v["at_gridpoints"].is_null() && v["ok_at_gridpoints"].is_null());
    assert_eq!(v["source"], "samples");
    assert_eq!(v["derivatives"]["qddot"], "second_differences_of_q");
    eprintln!("{}", r.summary());
}

#[test]
fn bad_samples_are_errors_that_say_where() {
    let (_, limits) = fixture_problem("c_ur5_vt");
    let n = limits.dof();
    let set = CheckSettings::default();
    let ok_t = vec![0.0, 0.1, 0.2, 0.3];
    let q = vec![0.0; 4 * n];
    assert!(
        check_samples(
            &ExternalSamples::new(ok_t.clone(), q.clone()),
            &limits,
            &set
        )
        .is_ok()
    );
    let msg = |s: ExternalSamples, set: &CheckSettings| {
        check_samples(&s, &limits, set).unwrap_err().to_string()
    };
    let e = msg(
        ExternalSamples::new(vec![0.0, 0.1, 0.1, 0.3], q.clone()),
        &set,
    );
    assert!(e.contains("samples.t[2]"), "{e}");
    let e = msg(ExternalSamples::new(ok_t.clone(), vec![0.0; 3 * n]), &set);
    assert!(e.contains("samples.q"), "{e}");
    let mut nan = q.clone();
    nan[n + 2] = f64::NAN;
    let e = msg(ExternalSamples::new(ok_t.clone(), nan), &set);
    assert!(e.contains("sample 1, joint 2"), "{e}");
    let e = msg(ExternalSamples::new(vec![0.0, 0.1], vec![0.0; 2 * n]), &set);
    assert!(e.contains("at least 3"), "{e}");
    let e = msg(
        ExternalSamples::new(ok_t, q),
        &CheckSettings {
            tolerance: -1.0,
            ..set
        },
    );
    assert!(e.contains("check.tolerance"), "{e}");
    // Limits checked through their rows need s; samples without it list them as skipped.
    let loaded = load_problem_file(fixture("topp/problems/c_ur5_vt.json")).unwrap();
    let rows = Limits::rows_only(&loaded.problem).unwrap();
    let r = check_samples(
        &ExternalSamples::new(vec![0.0, 0.1, 0.2], vec![0.1; 3 * n]),
        &rows,
        &set,
    )
    .unwrap();
    // The two constraints, and the boundary speeds (no qdot given); the joint ranges need
    // only q.
    assert_eq!(r.skipped.len(), 3, "{:?}", r.skipped);
    assert_eq!(r.skipped[2].constraint, "boundary_speed");
    assert_eq!(r.checked, [LimitKind::Position]);
    assert!(r.summary().contains("not checked"), "{}", r.summary());
}
