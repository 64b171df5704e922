#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs, dead_code)]
use std::path::PathBuf;
use tandem_coop::*;

pub fn scenarios() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

pub fn load(name: &str) -> (LoadedScenario, CoopSystem) {
    let l = load_scenario(scenarios().join(name)).unwrap();
    let sys = l.spec.build(&l.dir).unwrap();
    (l, sys)
}

pub fn solve(sys: &CoopSystem, m: CoopMethod) -> CoopPlan {
    let p = plan(sys, m, &PlanSettings::default()).unwrap();
    assert!(p.profile().is_some(), "{m:?}: {:?}", p.outcome);
    p
}
