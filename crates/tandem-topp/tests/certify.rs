//! Certified planning: on the benchmark problems and on seeded random problems, the plan that
//! `certify` returns holds every limit at and between the gridpoints (checked again here, from
//! scratch), its price in time stays small, and with certification off the plan is the
//! planner's own.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use tandem_fixtures::fixture;
use tandem_topp::certify::{Certified, CertifySettings, certify};
use tandem_topp::checker::{CheckSettings, Limits, check_trajectory};
use tandem_topp::planners::{PlannerSettings, solve};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::sample::{RandomProblemOptions, random_problem};
use tandem_topp::trajectory::{Trajectory, TrajectoryOptions};
use tandem_topp::{Grid, Method, Outcome, Problem};

fn run(problem: &Problem, n: usize, method: Method, settings: &CertifySettings) -> Certified {
    let grid = Grid::uniform(problem.path.domain(), n).unwrap();
    let limits = Limits::from_problem(problem).unwrap();
    let planner = PlannerSettings::default();
    let first = solve(problem, &grid, method, &planner).unwrap().outcome;
    certify(
        problem,
        &grid,
        method,
        &limits,
        &CheckSettings::default(),
        &TrajectoryOptions::default(),
        settings,
        first,
        |p, g| Ok(solve(p, g, method, &planner)?.outcome),
    )
    .unwrap()
}

/// The returned plan, checked again by the checker alone: a trajectory built from the profile
/// on the original problem, every limit of the original problem.
fn recheck(problem: &Problem, c: &Certified) -> tandem_topp::checker::CheckReport {
    let Outcome::Solved(profile) = &c.outcome else {
        panic!("no plan: {:?}", c.outcome);
    };
    let traj = Trajectory::new(problem, profile, &TrajectoryOptions::default()).unwrap();
    let limits = Limits::from_problem(problem).unwrap();
    check_trajectory(&traj, &limits, &CheckSettings::default()).unwrap()
}

#[test]
fn benchmark_problems_are_certified_by_every_planner_at_a_small_price() {
    for name in ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"] {
        let problem = load_problem_file(fixture(&format!("topp/problems/{name}.json")))
            .unwrap()
            .problem;
        for (n, target) in [(100usize, 3.0), (1000, 0.5)] {
            for method in [Method::Ra, Method::Ni, Method::Dp] {
                let c = run(
                    &problem,
                    n,
                    method,
                    &CertifySettings::reporting_uncertified(),
                );
                let cert = c.certification.clone().unwrap();
                eprintln!(
                    "{name} N={n} {}: certified {} after {} rounds, {:.5} s -> {:.5} s ({:+.4} %), violation {:?} -> {:.2e}",
                    method.name(),
                    cert.certified,
                    cert.rounds,
                    cert.uncertified_duration,
                    cert.duration,
                    cert.price_percent,
                    cert.uncertified_violation,
                    cert.violation
                );
                assert!(cert.certified, "{name} N={n} {}: {cert:?}", method.name());
                let report = recheck(&problem, &c);
                assert!(
                    report.ok,
                    "{name} N={n} {}: {}",
                    method.name(),
                    report.summary()
                );
                assert!(report.max_violation.max() <= 1e-6);
                assert!(
                    cert.price_percent < target,
                    "{name} N={n} {}: price {} %",
                    method.name(),
                    cert.price_percent
                );
                // The uncertified plans of these problems do exceed their limits between the
                // gridpoints: the repair had something to do.
                assert!(cert.uncertified_violation.unwrap() > 1e-6 && cert.rounds >= 1);
                // The grid planners' repair is predicted from the first plan: one replan.
                if method != Method::Ni {
                    assert_eq!(cert.rounds, 1, "{name} N={n} {}", method.name());
                }
            }
        }
    }
}

#[test]
fn repair_by_measurement_alone_still_certifies() {
    let problem = load_problem_file(fixture("topp/problems/b2_panda_vat_tight.json"))
        .unwrap()
        .problem;
    for method in [Method::Ra, Method::Dp] {
        let settings = CertifySettings {
            predict: false,
            ..CertifySettings::default()
        };
        let c = run(&problem, 1000, method, &settings);
        let cert = c.certification.clone().unwrap();
        assert!(cert.certified && cert.rounds >= 2, "{cert:?}");
        assert!(recheck(&problem, &c).ok);
        // Without the prediction the first plan is the first checked: its violation is known.
        assert!(cert.uncertified_violation.unwrap() > 1e-3, "{cert:?}");
    }
}

#[test]
fn certification_off_returns_the_planners_plan() {
    let problem = load_problem_file(fixture("topp/problems/b2_panda_vat_tight.json"))
        .unwrap()
        .problem;
    let grid = Grid::uniform((0.0, 1.0), 100).unwrap();
    let own = solve(&problem, &grid, Method::Ra, &PlannerSettings::default())
        .unwrap()
        .outcome;
    let c = run(&problem, 100, Method::Ra, &CertifySettings::off());
    let (Outcome::Solved(a), Outcome::Solved(b)) = (&own, &c.outcome) else {
        panic!("b2 is feasible");
    };
    assert_eq!(a.x, b.x);
    let cert = c.certification.unwrap();
    assert!(!cert.enabled && !cert.certified && cert.rounds == 0);
    // The planner's plan exceeds a torque limit between its gridpoints by about 22 %.
    assert!(cert.violation > 0.1, "{}", cert.violation);
    assert_eq!(cert.price_percent, 0.0);
}

#[test]
fn random_problems_are_certified() {
    let mut repaired = 0;
    for seed in 0..tandem_fixtures::random_cases(12) {
        let problem = random_problem(seed, &RandomProblemOptions::mixed(seed)).unwrap();
        for method in [Method::Ra, Method::Ni, Method::Dp] {
            if method == Method::Ra && problem.is_speed_dependent() {
                continue;
            }
            let c = run(&problem, 200, method, &CertifySettings::default());
            let Some(cert) = c.certification.clone() else {
                // An infeasible random problem: nothing to certify.
                assert!(matches!(c.outcome, Outcome::Infeasible(_)));
                continue;
            };
            let report = recheck(&problem, &c);
            eprintln!(
                "seed {seed} {}: certified {} in {} rounds, price {:+.4} %, violation {:?} -> {:.2e} {:?}",
                method.name(),
                cert.certified,
                cert.rounds,
                cert.price_percent,
                cert.uncertified_violation,
                cert.violation,
                cert.stopped
            );
            // Joint ranges are the path's: a random path may leave them, which no speed
            // profile repairs; every limit the planner imposes must hold.
            assert!(
                report.max_violation.max_planned() <= 1e-6,
                "seed {seed} {}: {}",
                method.name(),
                report.summary()
            );
            assert_eq!(cert.certified, report.ok);
            repaired += usize::from(cert.rounds > 0);
        }
    }
    assert!(repaired > 0, "no random problem needed a repair");
}
