//! The diagnosis of infeasible problems on seeded random robots (`tandem_model::sample`): the
//! torque scale at which the limits hold at rest decides the verdict, RA, NI and DP name the
//! same cause, and limits that exclude zero at rest are an infeasible outcome, never an error.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::sync::Arc;
use tandem_topp::constraints::{JointAcceleration, JointTorque};
use tandem_topp::diagnose::{rest_scale, rest_violations};
use tandem_topp::planners::{DpSettings, NiSettings, RaSettings, solve_dp, solve_ni, solve_ra};
use tandem_topp::sample::{RandomProblemOptions, random_problem};
use tandem_topp::{CauseKind, Discretization, Grid, GridRows, Outcome, Problem};

fn cases() -> u64 {
    tandem_fixtures::random_cases(6)
}

const STAGES: usize = 100;

fn torque_index(p: &Problem) -> usize {
    p.constraints
        .iter()
        .position(|c| c.as_any().downcast_ref::<JointTorque>().is_some())
        .unwrap()
}

/// `p` with its torque limits multiplied by `factor`.
fn scaled(p: &Problem, factor: f64) -> Problem {
    let k = torque_index(p);
    let t = p.constraints[k]
        .as_any()
        .downcast_ref::<JointTorque>()
        .unwrap();
    let (lo, hi) = t.bounds();
    let c = JointTorque::new(
        t.model().clone(),
        lo.iter().map(|v| v * factor).collect(),
        hi.iter().map(|v| v * factor).collect(),
        *t.options(),
    );
    let mut out = p.clone();
    out.constraints[k] = Arc::new(c);
    out
}

/// The three planners' outcomes on `p`.
fn outcomes(p: &Problem, grid: &Grid) -> Vec<(&'static str, Outcome)> {
    vec![
        (
            "ra",
            solve_ra(p, grid, &RaSettings::default()).unwrap().outcome,
        ),
        ("ni", solve_ni(p, grid, &NiSettings::default()).unwrap()),
        (
            "dp",
            solve_dp(p, grid, &DpSettings::default()).unwrap().outcome,
        ),
    ]
}

fn problem(seed: u64) -> Problem {
    let opts = RandomProblemOptions {
        dof: 2 + (seed as usize % 4),
        acceleration: seed % 2 == 1,
        ..RandomProblemOptions::default()
    };
    random_problem(seed, &opts).unwrap()
}

#[test]
fn the_rest_scale_of_the_torque_limits_decides_the_verdict() {
    let grid = Grid::uniform((0.0, 1.0), STAGES).unwrap();
    let (mut flipped, mut coasted) = (0, 0);
    for seed in 0..cases() {
        let base = problem(seed);
        let rows = GridRows::build(&base, &grid).unwrap();
        let f = rest_scale(&rows, torque_index(&base)).unwrap();
        assert!(f > 0.0 && f < 1.0, "seed {seed}: rest scale {f}");
        // Just above: standing still holds at every gridpoint, and every planner plans.
        let above = scaled(&base, f * 1.01);
        let rows_above = GridRows::build(&above, &grid).unwrap();
        assert!(
            rest_violations(&above, &rows_above).is_empty(),
            "seed {seed}"
        );
        for (name, o) in outcomes(&above, &grid) {
            assert!(
                matches!(o, Outcome::Solved(_)),
                "seed {seed}: {name} at {} times the rest scale: {o:?}",
                1.01
            );
        }
        // Just below: the robot cannot be held still somewhere. A planner either finds the
        // problem infeasible and blames exactly that, or its plan never holds still where the
        // drives could not hold it: it coasts through, or is at rest only for an instant while
        // it accelerates (at the ends of the path, where it must be at rest).
        let below = scaled(&base, f * 0.99);
        let rows_below = GridRows::build(&below, &grid).unwrap();
        let violations = rest_violations(&below, &rows_below);
        assert!(!violations.is_empty(), "seed {seed}");
        assert!(
            violations.iter().all(|v| v.limit == "joint_torque"),
            "seed {seed}: {violations:?}"
        );
        let mut causes = Vec::new();
        for (name, o) in outcomes(&below, &grid) {
            match o {
                Outcome::Infeasible(inf) => {
                    let c = inf.cause.expect("a diagnosed cause");
                    assert!(
                        matches!(
                            c.kind,
                            CauseKind::Rest | CauseKind::CannotStart | CauseKind::CannotStop
                        ),
                        "seed {seed} {name}: {c:?}"
                    );
                    let main = &c.rest[0];
                    assert_eq!(main.limit, "joint_torque", "seed {seed} {name}");
                    assert!(
                        inf.message.contains(&main.constraint)
                            && inf.message.contains(&format!(
                                "gridpoints {}..{}",
                                main.gridpoints[0], main.gridpoints[1]
                            )),
                        "seed {seed} {name}: {}",
                        inf.message
                    );
                    let r = c.remedy.as_ref().expect("a remedy");
                    let factor = r.factor.expect("a torque factor");
                    // The remedy is the rest scale relative to the scaled limits.
                    assert!(
                        (factor - 1.0 / 0.99).abs() < 1e-9,
                        "seed {seed} {name}: factor {factor}"
                    );
                    causes.push((c.kind, c.constraint.clone(), c.s_range, c.gridpoints));
                    flipped += 1;
                }
                Outcome::Solved(p) => {
                    let n = p.u.len();
                    for v in &violations {
                        for i in v.gridpoints[0]..=v.gridpoints[1] {
                            let u = if i < n { p.u[i] } else { p.u[n - 1] };
                            assert!(
                                p.x[i] > 0.0 || u != 0.0,
                                "seed {seed} {name}: holds still at gridpoint {i}, where {} cannot hold",
                                v.constraint
                            );
                        }
                    }
                    coasted += 1;
                }
            }
        }
        // Every planner that finds it infeasible names the same cause.
        assert!(
            causes.windows(2).all(|w| w[0] == w[1]),
            "seed {seed}: {causes:?}"
        );
    }
    eprintln!(
        "just below the rest scale: {flipped} infeasible outcomes, {coasted} plans that coast through"
    );
}

#[test]
fn ra_ni_and_dp_name_the_same_cause_when_gravity_exceeds_the_limits() {
    let grid = Grid::uniform((0.0, 1.0), STAGES).unwrap();
    for seed in 0..cases() {
        let base = problem(seed);
        let rows = GridRows::build(&base, &grid).unwrap();
        let f = rest_scale(&rows, torque_index(&base)).unwrap();
        // A tenth of what holds the robot still at its worst point: gravity alone exceeds the
        // limits on a wide stretch of the path, and at its start or end.
        let p = scaled(&base, 0.1 * f);
        let mut seen = Vec::new();
        for (name, o) in outcomes(&p, &grid) {
            let Outcome::Infeasible(inf) = o else {
                panic!("seed {seed}: {name} solved at a tenth of the rest scale");
            };
            let c = inf.cause.unwrap();
            let factor = c.remedy.as_ref().and_then(|r| r.factor).unwrap();
            assert!((factor - 10.0).abs() < 1e-9, "seed {seed} {name}: {factor}");
            seen.push((c.kind, c.constraint, c.gridpoints, inf.message));
        }
        for w in seen.windows(2) {
            assert_eq!(w[0], w[1], "seed {seed}");
        }
    }
}

#[test]
fn an_acceleration_bound_that_excludes_zero_means_the_plan_cannot_start() {
    let grid = Grid::uniform((0.0, 1.0), STAGES).unwrap();
    for seed in 0..cases() {
        let base = problem(seed);
        let n = base.dof();
        let names = base.joint_names.clone();
        // Every joint must accelerate by at least 1e-300: at rest no joint acceleration is
        // zero, and the joints moving backwards at the start need sddot < 0.
        let a = JointAcceleration::new(
            names,
            vec![1e-300; n],
            vec![10.0; n],
            Discretization::Interpolation,
        );
        let p = base.clone().with_constraint(Arc::new(a));
        let idx = p.constraints.len() - 1;
        for (name, o) in outcomes(&p, &grid) {
            let Outcome::Infeasible(inf) = o else {
                panic!("seed {seed}: {name} solved with accelerations bounded away from zero");
            };
            let c = inf.cause.unwrap();
            assert!(
                matches!(c.kind, CauseKind::CannotStart | CauseKind::CannotStop),
                "seed {seed} {name}: {c:?}"
            );
            let limit = p.constraints[idx].name();
            assert_eq!(c.limit.as_deref(), Some(limit), "seed {seed} {name}");
            let joint = c.joint.clone().unwrap();
            assert!(inf.message.contains(&joint), "{}", inf.message);
            if c.kind == CauseKind::CannotStart {
                assert_eq!(inf.gridpoint, Some(0), "seed {seed} {name}");
                assert!(inf.message.contains("gridpoint 0"), "{}", inf.message);
            }
            assert!(
                inf.message.contains("must be at most 0"),
                "seed {seed} {name}: {}",
                inf.message
            );
        }
    }
}
