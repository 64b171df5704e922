#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! `Scenario::plan`: the plan certified as the scenario says. On, the dense check passes; off,
//! the plan is the planner's own, checked as it is.

use std::path::{Path, PathBuf};
use tandem_scenario::plan::run_planner;
use tandem_scenario::solve::PlanOptions;
use tandem_scenario::{Overrides, Plan, Scenario};

fn file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(name)
}

fn load(name: &str, certify: bool) -> Scenario {
    let over = Overrides {
        certify: Some(certify),
        ..Overrides::default()
    };
    Scenario::load_with(file(name), &over).unwrap()
}

#[test]
fn a_single_arm_plan_certified_passes_the_check_and_uncertified_is_the_planners_own() {
    let name = "scenarios/panda_quickstart.toml";
    let on = load(name, true);
    let Plan::SingleArm(certified) = on.plan().unwrap() else {
        panic!("not a single arm's plan");
    };
    let c = certified.certification.as_ref().unwrap();
    assert!(c.enabled && c.certified, "{c:?}");
    let report = certified.report.as_ref().unwrap();
    assert!(report.ok, "{}", report.summary());
    assert!(certified.rejection().is_none());
    let duration = certified.run.outcome.profile().unwrap().duration();
    assert_eq!(c.duration, duration);

    let off = load(name, false);
    let Scenario::SingleArm(arm) = &off else {
        panic!("not a single arm");
    };
    let Plan::SingleArm(own) = off.plan().unwrap() else {
        panic!("not a single arm's plan");
    };
    let planner = run_planner(
        &arm.arm.problem,
        &own.grid,
        arm.planner.method,
        &arm.planner.dp,
        1,
    )
    .unwrap();
    let (p, q) = (
        own.run.outcome.profile().unwrap(),
        planner.outcome.profile().unwrap(),
    );
    assert_eq!((&p.grid, &p.x, &p.u), (&q.grid, &q.x, &q.u));
    let c = own.certification.as_ref().unwrap();
    assert!(!c.enabled && !c.certified && c.rounds == 0, "{c:?}");
    assert_eq!(c.duration, p.duration());
    assert_eq!(c.uncertified_duration, p.duration());
    // This plan exceeds a limit between its gridpoints (by 1.5e-5 of it), which the check of
    // the planner's own plan reports and certification repairs, at a price in time.
    let report = own.report.as_ref().unwrap();
    assert!(!report.ok && report.ok_at_gridpoints == Some(true));
    assert_eq!(report.max_violation.max(), c.uncertified_violation.unwrap());
    assert!(duration > p.duration(), "{duration} {}", p.duration());
    assert_eq!(
        certified.certification.unwrap().uncertified_duration,
        p.duration()
    );
}

#[test]
fn a_cooperative_plan_certified_passes_the_check_and_uncertified_is_the_planners_own() {
    let name = "scenarios/moon_ahmad_5_1.toml";
    let on = load(name, true).plan().unwrap();
    assert!(on.check().unwrap().ok);
    assert!(on.certification().unwrap().certified);
    assert!(on.rejection().is_none());

    let off = load(name, false);
    let Scenario::Coop(coop) = &off else {
        panic!("not cooperative");
    };
    let own = coop.plan().unwrap();
    let Plan::Coop(checked) = off.plan().unwrap() else {
        panic!("not a cooperative plan");
    };
    let plan = &checked.certified.plan;
    assert_eq!(plan.duration, own.duration);
    assert_eq!(plan.outcome.profile(), own.outcome.profile());
    let c = checked.certified.certification.as_ref().unwrap();
    assert!(!c.enabled && !c.certified, "{c:?}");
    assert!(!checked.certified.report.as_ref().unwrap().ok);
    assert!(checked.at_gridpoints.is_some());
    let certified = on.duration().unwrap();
    assert!(certified > own.duration, "{certified} {}", own.duration);
}

#[test]
fn repeats_time_the_same_plan() {
    let over = Overrides {
        gridpoints: Some(60),
        ..Overrides::default()
    };
    let s = Scenario::load_with(file("scenarios/panda_quickstart.toml"), &over).unwrap();
    let options = PlanOptions {
        repeats: 3,
        check_tolerance: Some(1e-3),
    };
    let (Plan::SingleArm(once), Plan::SingleArm(thrice)) =
        (s.plan().unwrap(), s.plan_with(&options).unwrap())
    else {
        panic!("not a single arm's plan");
    };
    assert_eq!(thrice.run.timing.repeats, 3);
    assert_eq!(once.run.timing.repeats, 1);
    assert_eq!(thrice.report.as_ref().unwrap().tolerance, 1e-3);
    // The same planner's plan, certified at another tolerance.
    let own = |p: &tandem_scenario::solve::CertifiedArm| {
        p.certification.as_ref().unwrap().uncertified_duration
    };
    assert_eq!(own(&once), own(&thrice));
}
