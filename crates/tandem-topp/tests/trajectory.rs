//! Profile -> trajectory: derivatives against finite differences of the trajectory's own
//! samples, duration, staying on the path, continuity, torques against the constraint rows,
//! CSV, errors.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::sync::Arc;
use tandem_fixtures::fixture;
use tandem_path::{Path, uniform_knots};
use tandem_topp::checker::ExternalSamples;
use tandem_topp::planners::{RaSettings, solve_ra};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::sample::{RandomProblemOptions, random_problem};
use tandem_topp::trajectory::{Parameterization, Trajectory, TrajectoryOptions};
use tandem_topp::{Grid, GridRows, Method, Outcome, Problem, Profile};

const PROBLEMS: [&str; 3] = ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"];
const KINDS: [Parameterization; 2] = [
    Parameterization::ConstantAcceleration,
    Parameterization::Smooth,
];

fn cases() -> u64 {
    tandem_fixtures::random_cases(4)
}

/// A fixture problem and the knots of its joint spline (where q''' jumps).
fn fixture_problem(name: &str) -> (Problem, Vec<f64>) {
    let loaded = load_problem_file(fixture(&format!("topp/problems/{name}.json"))).unwrap();
    let knots = if loaded.spec.path.breakpoints.is_empty() {
        loaded.spec.path.ss_waypoints.clone()
    } else {
        loaded.spec.path.breakpoints.clone()
    };
    (loaded.problem, knots)
}

fn random_case(seed: u64) -> (Problem, Vec<f64>) {
    let opts = RandomProblemOptions::mixed(seed);
    (
        random_problem(seed, &opts).unwrap(),
        uniform_knots(opts.waypoints),
    )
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

fn traj(problem: &Problem, profile: &Profile, kind: Parameterization) -> Trajectory {
    Trajectory::new(problem, profile, &TrajectoryOptions::with(kind)).unwrap()
}

/// Whether a sorted list has an entry in `[a, b]`.
fn hits(sorted: &[f64], a: f64, b: f64) -> bool {
    let k = sorted.partition_point(|&x| x < a);
    k < sorted.len() && sorted[k] <= b
}

struct FdFigures {
    /// Worst |central difference - derivative| / max |derivative| for s, sdot, q, qdot.
    rel: [f64; 4],
    used: usize,
    total: usize,
}

/// Compares the trajectory's derivatives with central differences of its own samples at step
/// `h`: `|D_h f - f'| <= |D_2h f - D_h f| + rounding` wherever the window `[t - 2h, t + 2h]`
/// holds no junction of pieces and no path knot, rounding being a few eps of the largest `|f|`
/// and of `T |f'|` over `h` (the Richardson estimate: for smooth `f`,
/// `D_h f - f' = h^2 f''' / 6 + O(h^4)` is a third of `D_2h f - D_h f`). Near the junctions of
/// the constant-acceleration kind, `s` is C1 with a jump in `sddot`; there
/// `|D_h s - sdot| <= h (max sddot - min sddot) / 4` is checked instead.
fn check_fd(tr: &Trajectory, knots: &[f64], what: &str) -> FdFigures {
    let t_end = tr.duration();
    let h = t_end / 40_000.0;
    let m = (t_end / h).floor() as usize;
    let times: Vec<f64> = (0..=m).map(|k| k as f64 * h).collect();
    let smp = tr.sample_at(&times).unwrap();
    let n = tr.dof();
    let junctions = tr.piece_times();
    let eps = f64::EPSILON;
    let sdd_max = smp.sddot.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    // (values, derivatives, stride, offset) for s, sdot, q_j, qdot_j.
    let series: [(&[f64], &[f64], usize); 4] = [
        (&smp.s, &smp.sdot, 1),
        (&smp.sdot, &smp.sddot, 1),
        (&smp.q, &smp.qdot, n),
        (&smp.qdot, &smp.qddot, n),
    ];
    // Largest magnitudes of each series and of its derivative (rounding and reporting scales).
    let fmax: Vec<f64> = series
        .iter()
        .map(|(f, _, _)| f.iter().fold(0.0f64, |a, v| a.max(v.abs())))
        .collect();
    let dmax: Vec<f64> = series
        .iter()
        .map(|(_, d, _)| d.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-300))
        .collect();
    let mut rel = [0.0f64; 4];
    let mut used = 0;
    for k in 2..m.saturating_sub(2) {
        let (ta, tb) = (times[k - 2], times[k + 2]);
        let near_junction = hits(&junctions, ta, tb);
        let near_knot = hits(knots, smp.s[k - 2], smp.s[k + 2]);
        if near_junction
            && tr.parameterization() == Parameterization::ConstantAcceleration
            && !near_knot
        {
            let d1 = (smp.s[k + 1] - smp.s[k - 1]) / (2.0 * h);
            let sd_max = smp.sdot.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let bound = h * 2.0 * sdd_max / 4.0 + 16.0 * eps * (1.0 + t_end * sd_max) / h;
            assert!(
                (d1 - smp.sdot[k]).abs() <= bound,
                "{what}: s at t = {}: D_h s = {d1}, sdot = {} (bound {bound:e})",
                times[k],
                smp.sdot[k]
            );
        }
        if near_junction || near_knot {
            continue;
        }
        used += 1;
        for (qi, (f, df, stride)) in series.iter().enumerate() {
            for j in 0..*stride {
                let at = |i: usize| f[i * stride + j];
                let d1 = (at(k + 1) - at(k - 1)) / (2.0 * h);
                let d2 = (at(k + 2) - at(k - 2)) / (4.0 * h);
                let exact = df[k * stride + j];
                // Rounding: the values carry errors of a few eps of the series' magnitude, and
                // the sample times k h of a few eps of T (which moves a value by f' eps T).
                let bound = (d2 - d1).abs() + 16.0 * eps * (fmax[qi] + t_end * dmax[qi]) / h;
                let err = (d1 - exact).abs();
                assert!(
                    err <= bound,
                    "{what}: quantity #{qi} joint {j} at t = {} (s = {}): central difference {d1}, trajectory {exact}, error {err:e} > bound {bound:e}",
                    times[k],
                    smp.s[k]
                );
                rel[qi] = rel[qi].max(err / dmax[qi]);
            }
        }
    }
    FdFigures {
        rel,
        used,
        total: m.saturating_sub(3),
    }
}

#[test]
fn derivatives_agree_with_finite_differences_of_the_samples() {
    let mut problems: Vec<(String, Problem, Vec<f64>)> = PROBLEMS
        .iter()
        .map(|n| {
            let (p, k) = fixture_problem(n);
            (n.to_string(), p, k)
        })
        .collect();
    for seed in 0..cases() {
        let (p, k) = random_case(seed);
        problems.push((format!("random seed {seed}"), p, k));
    }
    for (name, problem, knots) in &problems {
        let profile = ra(problem, 100);
        for kind in KINDS {
            let tr = traj(problem, &profile, kind);
            let what = format!("{name} {}", kind.name());
            let f = check_fd(&tr, knots, &what);
            eprintln!(
                "{what:<40} h = T/40000: worst |FD - exact| / max|exact|: sdot {:.1e}, sddot {:.1e}, qdot {:.1e}, qddot {:.1e} ({} of {} samples away from junctions and knots)",
                f.rel[0], f.rel[1], f.rel[2], f.rel[3], f.used, f.total
            );
            assert!(
                f.used * 2 > f.total,
                "{what}: only {} of {} samples compared",
                f.used,
                f.total
            );
        }
    }
}

#[test]
fn duration_follows_the_formula_and_the_path_is_followed() {
    for name in PROBLEMS {
        let (problem, _) = fixture_problem(name);
        let mut smooth_dt = Vec::new();
        for n in [100usize, 1000, 10000] {
            let profile = ra(&problem, n);
            for kind in KINDS {
                let tr = traj(&problem, &profile, kind);
                let t_ref = profile.duration();
                let rel = (tr.duration() - t_ref) / t_ref;
                if kind == Parameterization::ConstantAcceleration {
                    assert!(rel.abs() <= 1e-14, "{name} N={n}: {rel:e}");
                    for (a, b) in tr.gridpoint_times().iter().zip(profile.times()) {
                        assert!((a - b).abs() <= 1e-14 * t_ref);
                    }
                } else {
                    smooth_dt.push(rel);
                    eprintln!(
                        "{name} N={n}: smooth duration {:.6} s vs formula {t_ref:.6} s, rel diff {rel:+.2e}",
                        tr.duration()
                    );
                }
                // On the path: s(t) monotone from s_0 to s_N, q(t) = q(s(t)), s(t_i) = s_i.
                let smp = tr.sample(tr.duration() / 5000.0).unwrap();
                assert_eq!(smp.s[0], profile.grid[0]);
                assert_eq!(*smp.s.last().unwrap(), *profile.grid.last().unwrap());
                assert_eq!(*smp.t.last().unwrap(), tr.duration());
                let n_dof = problem.dof();
                let (mut q, mut dq, mut ddq) =
                    (vec![0.0; n_dof], vec![0.0; n_dof], vec![0.0; n_dof]);
                for k in 0..smp.len() {
                    if k > 0 {
                        assert!(smp.s[k] >= smp.s[k - 1], "{name}: s decreases at {k}");
                        assert!(smp.t[k] > smp.t[k - 1]);
                    }
                    assert!(smp.sdot[k] >= 0.0);
                    problem.path.eval(smp.s[k], &mut q, &mut dq, &mut ddq);
                    assert_eq!(smp.q(k), &q[..], "{name}: sample {k} is off the path");
                }
                let mut st = tr.new_state();
                for (i, &t) in tr.gridpoint_times().iter().enumerate() {
                    tr.eval(t, &mut st).unwrap();
                    let tol = if kind == Parameterization::ConstantAcceleration {
                        0.0
                    } else {
                        1e-12
                    };
                    assert!(
                        (st.s - profile.grid[i]).abs() <= tol,
                        "{name} {} N={n}: s(t_{i}) = {} vs {}",
                        kind.name(),
                        st.s,
                        profile.grid[i]
                    );
                }
            }
        }
        // Each rounded corner changes the time by O(Delta^2) (asymptotically): smaller at
        // N = 10000 than at 1000 and 100. (Not monotone before that: c_ur5_vt is off by 6.1e-5 at
        // N = 100, where its one-gridpoint dip to sdot = 0 is a stop, and by 8.5e-5 at 1000.)
        if let [a, b, c] = smooth_dt[..] {
            assert!(
                c.abs() < b.abs() && c.abs() < a.abs(),
                "{name}: {smooth_dt:?}"
            );
        }
    }
}

#[test]
fn one_sided_values_at_the_junctions() {
    let (problem, _) = fixture_problem("b2_panda_vat_tight");
    let profile = ra(&problem, 100);
    for kind in KINDS {
        let tr = traj(&problem, &profile, kind);
        let (mut l, mut r) = (tr.new_state(), tr.new_state());
        let mut sddot_jumps: f64 = 0.0;
        for &t in &tr.piece_times()[1..tr.piece_times().len() - 1] {
            tr.eval_left(t, &mut l).unwrap();
            tr.eval(t, &mut r).unwrap();
            let vscale = l.sdot.abs().max(1.0);
            assert!(
                (l.s - r.s).abs() <= 1e-14,
                "{}: s jumps at {t}",
                kind.name()
            );
            assert!(
                (l.sdot - r.sdot).abs() <= 1e-12 * vscale,
                "{}: sdot jumps at t = {t}: {} vs {}",
                kind.name(),
                l.sdot,
                r.sdot
            );
            sddot_jumps = sddot_jumps.max((l.sddot - r.sddot).abs());
        }
        eprintln!(
            "{}: largest jump of sddot at a junction: {sddot_jumps:.3e}",
            kind.name()
        );
        match kind {
            // The profile's stage accelerations on either side.
            Parameterization::ConstantAcceleration => {
                let i = 40;
                tr.eval_left(tr.gridpoint_times()[i], &mut l).unwrap();
                tr.eval(tr.gridpoint_times()[i], &mut r).unwrap();
                assert!((l.sddot - profile.u[i - 1]).abs() <= 1e-12 * profile.u[i - 1].abs());
                assert!((r.sddot - profile.u[i]).abs() <= 1e-12 * profile.u[i].abs());
                assert!(sddot_jumps > 1e-3);
            }
            // Continuous path acceleration (rest-to-rest: no interior stop on this path).
            Parameterization::Smooth => assert!(sddot_jumps <= 1e-9, "{sddot_jumps:e}"),
        }
    }
}

#[test]
fn gridpoint_torques_equal_the_constraint_rows() {
    // RNEA along the trajectory (tau) against tau = a u + b x + c of the torque rows, at the
    // gridpoint states of the constant-acceleration trajectory.
    for name in ["b2_panda_vat_tight", "c_ur5_vt"] {
        let (problem, _) = fixture_problem(name);
        let n = 200;
        let profile = ra(&problem, n);
        let tr = traj(&problem, &profile, Parameterization::ConstantAcceleration);
        let grid = Grid::uniform((0.0, 1.0), n).unwrap();
        let rows = GridRows::build(&problem, &grid).unwrap();
        let ci = problem
            .constraints
            .iter()
            .position(|c| c.name() == "joint_torque")
            .unwrap();
        let mut st = tr.new_state();
        let mut worst: f64 = 0.0;
        for i in 0..n {
            tr.eval(tr.gridpoint_times()[i], &mut st).unwrap();
            for (k, id) in rows.ids.iter().enumerate() {
                if id.constraint != ci {
                    continue;
                }
                let r = rows.row(i, k);
                let tau = r.a * profile.u[i] + r.b * profile.x[i] + r.c;
                let scale = r.hi.abs().max(1.0);
                worst = worst.max((st.tau[id.row] - tau).abs() / scale);
            }
        }
        eprintln!("{name}: max |tau_rnea - (a u + b x + c)| / limit = {worst:.2e}");
        assert!(worst <= 1e-10, "{name}: {worst:e}");
    }
}

#[test]
fn samples_round_trip_through_csv() {
    let (problem, _) = fixture_problem("c_ur5_vt");
    let profile = ra(&problem, 100);
    let tr = traj(&problem, &profile, Parameterization::Smooth);
    let smp = tr.sample(0.01).unwrap();
    let header = smp.csv_header();
    assert_eq!(
        &header[..5],
        &["t", "s", "sdot", "sddot", "q_shoulder_pan_joint"]
    );
    assert_eq!(header.len(), 4 + 4 * 6);
    assert_eq!(header.last().unwrap(), "tau_wrist_3_joint");
    let mut buf = Vec::new();
    smp.write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    assert_eq!(text.lines().count(), smp.len() + 1);
    let back = ExternalSamples::from_csv(&text, "trajectory.csv", tr.joint_names()).unwrap();
    assert_eq!(back, ExternalSamples::from_trajectory_samples(&smp));
}

#[test]
fn clamping_errors_and_trajectories_without_a_model() {
    let (problem, _) = fixture_problem("a_panda_va");
    let profile = ra(&problem, 50);
    let tr = traj(&problem, &profile, Parameterization::ConstantAcceleration);
    let (mut a, mut b) = (tr.new_state(), tr.new_state());
    tr.eval(-3.0, &mut a).unwrap();
    tr.eval(0.0, &mut b).unwrap();
    assert_eq!((a.t, a.s, a.sdot, a.sddot), (b.t, b.s, b.sdot, b.sddot));
    tr.eval(tr.duration() + 7.0, &mut a).unwrap();
    tr.eval(tr.duration(), &mut b).unwrap();
    assert_eq!(
        (a.t, a.s, a.sdot, a.qddot.clone()),
        (b.t, b.s, b.sdot, b.qddot.clone())
    );
    assert_eq!(a.s, 1.0);
    assert!(tr.eval(f64::NAN, &mut a).is_err());
    assert!(tr.sample(0.0).is_err());
    assert!(tr.sample(-1.0).is_err());
    assert!(tr.sample(1e-9).is_err(), "more than MAX_SAMPLES");
    let other = traj(
        &fixture_problem("c_ur5_vt").0,
        &ra(&fixture_problem("c_ur5_vt").0, 20),
        Parameterization::Smooth,
    );
    assert!(
        other.eval(0.1, &mut a).is_err(),
        "state of a 7-joint trajectory"
    );
    // A stage with zero speed at both ends, and an inconsistent u, are errors that say where.
    let stuck = Profile {
        method: Method::Ra,
        grid: vec![0.0, 0.5, 1.0],
        x: vec![0.0, 0.0, 1.0],
        u: vec![0.0, 1.0],
        switch_points: vec![],
        binding: vec![],
        controllable_sets: vec![],
    };
    let e = Trajectory::new(&problem, &stuck, &TrajectoryOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("stage 0") && e.contains("profile.x[0..=1]"),
        "{e}"
    );
    let inconsistent = Profile {
        x: vec![0.0, 1.0, 0.0],
        u: vec![1.0, -1.5],
        ..stuck.clone()
    };
    let e = Trajectory::new(&problem, &inconsistent, &TrajectoryOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("profile.u[1]"), "{e}");
    let short = Profile {
        x: vec![0.0, 1.0],
        ..stuck.clone()
    };
    assert!(Trajectory::new(&problem, &short, &TrajectoryOptions::default()).is_err());
    let negative = Profile {
        x: vec![0.0, -1.0, 0.0],
        u: vec![-1.0, 1.0],
        ..stuck.clone()
    };
    let e = Trajectory::new(&problem, &negative, &TrajectoryOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("profile.x[1]"), "{e}");

    // A numerical zero of the path speed (what planners leave at a dip) is a stop for the
    // smooth parameterization, not a corner to round.
    let dip = Profile {
        x: vec![0.0, 0.3, 5e-17, 0.2, 0.0],
        u: vec![0.6, -0.6, 0.4, -0.4],
        grid: vec![0.0, 0.25, 0.5, 0.75, 1.0],
        ..stuck.clone()
    };
    let tr = Trajectory::new(
        &problem,
        &dip,
        &TrajectoryOptions::with(Parameterization::Smooth),
    )
    .unwrap();
    assert!(tr.gridpoint_times().windows(2).all(|w| w[1] > w[0]));
    assert_eq!(tr.knot_sdot()[2], 5e-17f64.sqrt());
    assert!(
        tr.knot_sdot()[1] < 0.3f64.sqrt(),
        "the corner at gridpoint 1 is rounded"
    );

    // Without a model there are no torques (and no tau columns).
    let bare = Problem::new(problem.path.clone());
    let bare = Problem {
        constraints: problem.constraints.clone(),
        ..bare
    };
    let p = ra(&bare, 50);
    let tr = traj(&bare, &p, Parameterization::ConstantAcceleration);
    let smp = tr.sample(0.05).unwrap();
    assert!(!smp.has_tau() && smp.tau(0).is_none());
    assert!(!smp.csv_header().iter().any(|h| h.starts_with("tau_")));
    let _: Arc<dyn Path> = tr.path().clone();
}
