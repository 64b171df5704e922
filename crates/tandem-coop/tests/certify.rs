//! Certified planning of cooperating arms: the certified motion holds every limit at and
//! between the gridpoints by a fresh check of the system's own limits, at a small price in
//! time; switched off, it is the planner's own plan, checked.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::*;
use tandem_coop::certify::certify;
use tandem_coop::check::{check_plan, checker_limits};
use tandem_coop::*;
use tandem_topp::certify::CertifySettings;
use tandem_topp::checker::{CheckSettings, check_trajectory};

/// The checker's settings `tandem solve` uses for cooperating arms.
fn check_settings() -> CheckSettings {
    CheckSettings {
        min_samples: 2000,
        samples_per_stage: 2,
        ..CheckSettings::default()
    }
}

/// Certifies `sys`'s plan by `method` and checks what comes back; returns the price (%) and
/// whether the planner's own plan exceeded a limit between the gridpoints.
fn certified(label: &str, sys: &CoopSystem, method: CoopMethod) -> (f64, bool) {
    let settings = PlanSettings::default();
    let check = check_settings();
    let first = plan(sys, method, &settings).unwrap();
    assert!(first.profile().is_some(), "{label}: {:?}", first.outcome);
    let own = check_plan(sys, &first, &check).unwrap().unwrap().1;

    let off = certify(
        sys,
        method,
        &settings,
        &check,
        &CertifySettings::off(),
        first.clone(),
    )
    .unwrap();
    let c = off.certification.unwrap();
    assert!(!c.enabled && c.rounds == 0, "{label}");
    assert_eq!(off.plan.duration, first.duration, "{label}");
    assert_eq!(off.report.as_ref(), Some(&own), "{label}");

    let on = certify(
        sys,
        method,
        &settings,
        &check,
        &CertifySettings::default(),
        first.clone(),
    )
    .unwrap();
    let c = on.certification.clone().unwrap();
    assert!(c.certified, "{label}: {c:?}");
    assert_eq!(c.uncertified_duration, first.duration, "{label}");
    assert_eq!(c.duration, on.plan.duration, "{label}");
    assert_eq!(c.rounds == 0, own.ok, "{label}: repaired only what failed");
    // A fresh check of the returned motion against the system's own (untightened) limits,
    // at twice the samples.
    let fresh = check_trajectory(
        on.trajectory.as_ref().unwrap(),
        &checker_limits(sys, on.plan.engine).unwrap(),
        &CheckSettings {
            min_samples: 4000,
            ..check
        },
    )
    .unwrap();
    assert!(fresh.ok, "{label}: {}", fresh.summary());
    assert!(
        on.planned_on.tightening.is_some() == (c.rounds > 0),
        "{label}"
    );
    assert!(sys.tightening.is_none());
    (c.price_percent, !own.ok)
}

#[test]
fn bundled_scenarios_are_certified_by_every_method_at_a_small_price() {
    for file in ["moon_ahmad_5_1.toml", "coop_three_arms_plate.toml"] {
        let (name, sys) = load(file);
        for method in [CoopMethod::LppNi, CoopMethod::LppRa] {
            let label = format!("{name} {}", method.name());
            let (price, repaired) = certified(&label, &sys, method);
            // These plans exceed a torque limit between the gridpoints (0.03 % to 0.7 %), so
            // the test sees the repair work.
            assert!(repaired, "{label}: nothing to repair");
            assert!(price.abs() < 0.5, "{label}: price {price} %");
        }
    }
}

#[test]
fn generated_pairs_are_certified() {
    let mut repaired = 0;
    for (k, turn) in [0.0, 0.15, 0.25, 0.4].into_iter().enumerate() {
        let forces = if k % 2 == 0 {
            ForceModel::Free
        } else {
            ForceModel::zero_internal()
        };
        let sys = panda_pair([Contact::Rigid; 2], forces, turn);
        for method in [CoopMethod::LppNi, CoopMethod::LppRa] {
            let label = format!("pair turn {turn} {}", method.name());
            let (price, r) = certified(&label, &sys, method);
            assert!(price.abs() < 3.0, "{label}: price {price} %");
            repaired += r as usize;
        }
    }
    assert!(repaired > 0, "no generated plan needed repair");
}
