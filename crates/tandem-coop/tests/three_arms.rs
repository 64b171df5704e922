#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! Three planar arms carry a plate: LPP and the n-arm OLD.

mod common;
use common::*;
use tandem_coop::*;
use tandem_scenario::coop::{ForceModelKind, OrientationKind};

fn with_free_forces(file: &str) -> CoopSystem {
    let (source, mut spec) = spec(file);
    spec.internal_forces.model = ForceModelKind::Free;
    spec.system(&source).unwrap()
}

#[test]
fn three_arms_lpp_and_old() {
    let (_, zero) = load("coop_three_arms_plate.toml");
    assert_eq!(zero.n_arms(), 3);
    let free = with_free_forces("coop_three_arms_plate.toml");
    let lpp_zero_ni = solve(&zero, CoopMethod::LppNi);
    let lpp_zero_ra = solve(&zero, CoopMethod::LppRa);
    let old = solve(&zero, CoopMethod::Old);
    let old_ni = solve(&zero, CoopMethod::OldNi);
    let lpp_free_ni = solve(&free, CoopMethod::LppNi);
    let lpp_free_ra = solve(&free, CoopMethod::LppRa);
    println!(
        "three arms: LPP zero internal {:.3} / {:.3} ms (ni / ra), OLD {:.3} / {:.3} ms (ra / ni), LPP free internal {:.3} / {:.3} ms",
        lpp_zero_ni.duration * 1e3,
        lpp_zero_ra.duration * 1e3,
        old.duration * 1e3,
        old_ni.duration * 1e3,
        lpp_free_ni.duration * 1e3,
        lpp_free_ra.duration * 1e3
    );
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    // Lemma 4.1's conditions hold (internal forces specified, the plate only translates):
    // LPP and OLD give the same trajectory.
    assert!(rel(old.duration, lpp_zero_ra.duration) < 1e-9);
    assert!(rel(old_ni.duration, lpp_zero_ni.duration) < 1e-9);
    assert!(rel(old.duration, lpp_zero_ni.duration) < 2e-3);
    // Free internal forces: LPP is faster; OLD never beats it.
    assert!(old.duration > lpp_free_ra.duration * 1.01);
    assert!(old_ni.duration > lpp_free_ni.duration * 1.01);
    assert!(rel(lpp_free_ra.duration, lpp_free_ni.duration) < 2e-3);
    for (sys, p) in [
        (&zero, &lpp_zero_ni),
        (&zero, &old),
        (&free, &lpp_free_ra),
        (&free, &lpp_free_ni),
    ] {
        let rep = report(sys, p, &ReportSettings::default()).unwrap();
        assert!(rep.check.ok, "{:?}", rep.check);
        assert_eq!(rep.load_shares.len(), 3);
        if sys.forces.is_shares() {
            for k in 0..rep.gridpoints.len() {
                let sum: f64 = rep.load_shares.iter().map(|v| v[k]).sum();
                assert!((sum - 1.0).abs() < 1e-9);
            }
        }
    }
}

#[test]
fn three_arms_with_a_turning_plate() {
    let (source, mut spec) = spec("coop_three_arms_plate.toml");
    spec.object.path.orientation.kind = OrientationKind::Planar;
    spec.object.path.orientation.from = Some(0.0);
    spec.object.path.orientation.to = Some(0.3);
    spec.object.inertia.izz = 0.3;
    spec.object.inertia.iyy = 0.3;
    let zero = spec.system(&source).unwrap();
    spec.internal_forces.model = ForceModelKind::Free;
    let free = spec.system(&source).unwrap();
    let old = solve(&zero, CoopMethod::Old);
    let old_ni = solve(&zero, CoopMethod::OldNi);
    let lpp_zero = solve(&zero, CoopMethod::LppRa);
    let lpp_free = solve(&free, CoopMethod::LppRa);
    let lpp_free_ni = solve(&free, CoopMethod::LppNi);
    println!(
        "turning plate: OLD {:.3} / {:.3} ms (ra / ni), LPP zero internal {:.3} ms, LPP free {:.3} / {:.3} ms",
        old.duration * 1e3,
        old_ni.duration * 1e3,
        lpp_zero.duration * 1e3,
        lpp_free.duration * 1e3,
        lpp_free_ni.duration * 1e3
    );
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    assert!(rel(old.duration, old_ni.duration) < 3e-3);
    assert!(rel(lpp_free.duration, lpp_free_ni.duration) < 3e-3);
    assert!(old.duration >= lpp_free.duration);
    assert!(rel(lpp_zero.duration, old.duration) < 1e-9);
    for (sys, p) in [(&zero, &old), (&zero, &old_ni), (&free, &lpp_free)] {
        let rep = report(sys, p, &ReportSettings::default()).unwrap();
        assert!(rep.check.ok, "{:?}", rep.check);
    }
}
