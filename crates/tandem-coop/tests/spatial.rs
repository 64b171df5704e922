#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! Two Panda arms carry a turning box: spatial wrenches, the gyroscopic term, numerical IK.

mod common;
use common::*;
use tandem_coop::*;

#[test]
fn panda_pair_plans_pass_the_check_and_old_never_beats_lpp() {
    let free = panda_pair([Contact::Rigid; 2], ForceModel::Free, 0.25);
    let zero = panda_pair([Contact::Rigid; 2], ForceModel::zero_internal(), 0.25);
    let mut t = std::collections::BTreeMap::new();
    for (name, sys, m) in [
        ("free lpp-ra", &free, CoopMethod::LppRa),
        ("free lpp-ni", &free, CoopMethod::LppNi),
        ("zero lpp-ra", &zero, CoopMethod::LppRa),
        ("old", &free, CoopMethod::Old),
        ("old-ni", &free, CoopMethod::OldNi),
    ] {
        let p = solve(sys, m);
        let rep = report(sys, &p, &ReportSettings::default()).unwrap();
        println!("{name}: {:.4} ms, {:?}", p.duration * 1e3, rep.check);
        assert!(rep.check.ok, "{name}");
        assert!(rep.check.object_equation_residual < 1e-9);
        assert!(rep.check.torque_utilization > 1.0 - 1e-6);
        t.insert(name, p.duration);
    }
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    assert!(rel(t["free lpp-ra"], t["free lpp-ni"]) < 2e-3);
    assert!(rel(t["old"], t["old-ni"]) < 2e-3);
    assert!(
        rel(t["zero lpp-ra"], t["old"]) < 1e-9,
        "LPP with zero internal forces is OLD's problem"
    );
    assert!(t["old"] >= t["free lpp-ra"] * (1.0 - 1e-9));
    assert!(t["old-ni"] >= t["free lpp-ni"] * (1.0 - 1e-9));
}

#[test]
fn a_soft_point_contact_needs_free_internal_forces_and_a_rigid_partner() {
    // Soft + rigid: solvable with free internal forces.
    let sys = panda_pair([Contact::Rigid, Contact::SoftPoint], ForceModel::Free, 0.25);
    let p = solve(&sys, CoopMethod::LppRa);
    let rep = report(&sys, &p, &ReportSettings::default()).unwrap();
    assert!(rep.check.ok);
    // The soft contact transmits no moment at the grasp point: its wrench at the centre of mass
    // is (f, r x f).
    for g in &rep.gridpoints {
        let w = g.arms[1].wrench;
        let f = nalgebra::Vector3::new(w[0], w[1], w[2]);
        let m = nalgebra::Vector3::new(w[3], w[4], w[5]);
        let s = g.s;
        let o = sys.object.eval(s, false);
        let r = o.rot * sys.grasps[1].point - o.rot * sys.object.object.com;
        assert!((m - r.cross(&f)).amax() < 1e-9);
    }
    // Shares need rigid grasps.
    let e = panda_pair_builder(
        [Contact::Rigid, Contact::SoftPoint],
        ForceModel::zero_internal(),
        0.25,
    )
    .build()
    .unwrap_err();
    assert!(matches!(e, CoopError::InconsistentGrasp { .. }), "{e}");
    assert!(plan(&sys, CoopMethod::Old, &PlanSettings::default()).is_err());
    // Two soft point contacts cannot produce a moment about the line through them.
    let e = panda_pair_builder([Contact::SoftPoint; 2], ForceModel::Free, 0.25)
        .build()
        .unwrap_err();
    assert!(
        matches!(&e, CoopError::InconsistentGrasp { reason, .. } if reason.contains("5 of the 6")),
        "{e}"
    );
}
