#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! Moon & Ahmad's examples (section 5) with the readings of docs/coop.md.

mod common;
use common::*;
use tandem_coop::*;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn case_5_1_matches_the_paper() {
    let (_, sys) = load("moon_ahmad_5_1.toml");
    let ni = solve(&sys, CoopMethod::LppNi);
    let ra = solve(&sys, CoopMethod::LppRa);
    let old = solve(&sys, CoopMethod::Old);
    let old_ni = solve(&sys, CoopMethod::OldNi);
    println!(
        "5.1: lpp-ni {:.3} ms, lpp-ra {:.3} ms, old {:.3} ms, old-ni {:.3} ms",
        ni.duration * 1e3,
        ra.duration * 1e3,
        old.duration * 1e3,
        old_ni.duration * 1e3
    );
    // Within 1 % of the paper's 339 ms.
    assert!(rel(ni.duration, 0.339) < 0.01, "{}", ni.duration);
    // LPP equals OLD within 0.2 % (grid and phase-plane versions alike).
    assert!(rel(old.duration, ni.duration) < 0.002);
    assert!(rel(old_ni.duration, ni.duration) < 0.002);
    assert!(rel(ra.duration, ni.duration) < 0.002);
    // One switching point near s = 0.6.
    let sw = &ni.profile().unwrap().switch_points;
    assert_eq!(sw.len(), 1, "{sw:?}");
    assert!((sw[0].s - 0.6).abs() < 0.02, "{sw:?}");
    assert_eq!(sw[0].kind, tandem_topp::SwitchKind::AccelToDecel);
    let sw_ra = &ra.profile().unwrap().switch_points;
    assert_eq!(sw_ra.len(), 1, "{sw_ra:?}");
    assert!((sw_ra[0].s - sw[0].s).abs() <= 0.011);
}

#[test]
fn case_5_1_never_touches_the_maximum_velocity_curve() {
    let (_, sys) = load("moon_ahmad_5_1.toml");
    let p = solve(&sys, CoopMethod::LppNi);
    let prof = p.profile().unwrap();
    let mvc = max_velocity_curve(&sys, p.engine, &prof.grid).unwrap();
    let sd = prof.sdot();
    let worst = (1..prof.grid.len() - 1)
        .map(|k| sd[k] / mvc[k])
        .fold(0.0, f64::max);
    println!("largest sdot / sdot_mvc over the gridpoints: {worst:.4}");
    assert!(worst < 0.95, "{worst}");
}

#[test]
fn case_5_1_robot_2_carries_the_load_while_decelerating() {
    let (_, sys) = load("moon_ahmad_5_1.toml");
    let p = solve(&sys, CoopMethod::Old);
    let rep = report(&sys, &p, &ReportSettings::default()).unwrap();
    let sw = p.profile().unwrap().switch_points[0].s;
    let decel: Vec<f64> = rep
        .gridpoints
        .iter()
        .zip(&rep.load_shares[1])
        .filter(|(g, _)| g.s > sw + 0.05)
        .map(|(_, a)| *a)
        .collect();
    let mean = decel.iter().sum::<f64>() / decel.len() as f64;
    let accel: Vec<f64> = rep
        .gridpoints
        .iter()
        .zip(&rep.load_shares[1])
        .filter(|(g, _)| g.s < sw - 0.05)
        .map(|(_, a)| *a)
        .collect();
    let mean_acc = accel.iter().sum::<f64>() / accel.len() as f64;
    println!("robot 2's mean share: accelerating {mean_acc:.3}, decelerating {mean:.3}");
    assert!(mean > 0.8, "{mean}");
    assert!(mean > mean_acc + 0.2);
    // Shares are shares.
    for k in 0..rep.gridpoints.len() {
        let sum: f64 = rep.load_shares.iter().map(|v| v[k]).sum();
        assert!((sum - 1.0).abs() < 1e-9);
        assert!(rep.load_shares.iter().all(|v| v[k] >= -1e-12));
    }
}

#[test]
fn cases_5_2_5_3_and_free_internal_forces_rank_as_expected() {
    let (_, s1) = load("moon_ahmad_5_1.toml");
    let (_, s2) = load("moon_ahmad_5_2.toml");
    let (_, s3) = load("moon_ahmad_5_3.toml");
    let (_, sf) = load("moon_ahmad_free_internal.toml");
    let t1 = solve(&s1, CoopMethod::LppRa).duration;
    let t2 = solve(&s2, CoopMethod::LppRa).duration;
    let t3 = solve(&s3, CoopMethod::Old).duration;
    let tf = solve(&sf, CoopMethod::LppRa).duration;
    println!(
        "5.1 {:.2} ms, 5.2 {:.2} ms ({:+.1} %), 5.3 {:.2} ms ({:+.1} %), free {:.2} ms",
        t1 * 1e3,
        t2 * 1e3,
        (t2 / t1 - 1.0) * 100.0,
        t3 * 1e3,
        (t3 / t1 - 1.0) * 100.0,
        tf * 1e3
    );
    // 5.2: a few percent faster than 5.1.
    assert!(t2 < t1 * 0.99 && t2 > t1 * 0.9, "{t2} vs {t1}");
    // 5.3: slower than 5.1.
    assert!(t3 > t1 * 1.01, "{t3} vs {t1}");
    // Free internal forces: faster still.
    assert!(tf < t2 * 0.99, "{tf} vs {t2}");
}

#[test]
fn case_5_3_shifts_the_load_towards_robot_1() {
    let share1 = |file: &str| {
        let (_, sys) = load(file);
        let p = solve(&sys, CoopMethod::Old);
        let rep = report(&sys, &p, &ReportSettings::default()).unwrap();
        let v = &rep.load_shares[0];
        v.iter().sum::<f64>() / v.len() as f64
    };
    let (a1, a3) = (share1("moon_ahmad_5_1.toml"), share1("moon_ahmad_5_3.toml"));
    println!("robot 1's mean share: 5.1 {a1:.3}, 5.3 {a3:.3}");
    assert!(a3 > a1 + 0.2, "{a3} vs {a1}");
}

#[test]
fn lpp_ni_and_lpp_ra_agree_and_old_never_beats_lpp() {
    for file in [
        "moon_ahmad_5_1.toml",
        "moon_ahmad_5_2.toml",
        "moon_ahmad_5_3.toml",
        "moon_ahmad_free_internal.toml",
    ] {
        let (_, sys) = load(file);
        let ni = solve(&sys, CoopMethod::LppNi).duration;
        let ra = solve(&sys, CoopMethod::LppRa).duration;
        let old = solve(&sys, CoopMethod::Old).duration;
        let old_ni = solve(&sys, CoopMethod::OldNi).duration;
        println!("{file}: lpp-ni {ni:.6} lpp-ra {ra:.6} old {old:.6} old-ni {old_ni:.6}");
        // Same answer within the collocation error of 100 stages (it shrinks with the grid:
        // ra_converges_to_ni_as_the_grid_is_refined).
        assert!(rel(ra, ni) < 2e-3, "{file}: {ra} vs {ni}");
        // OLD is never faster than LPP (same discretization compared).
        assert!(old >= ra * (1.0 - 1e-9), "{file}: old {old} < lpp {ra}");
        assert!(
            old_ni >= ni * (1.0 - 1e-9),
            "{file}: old-ni {old_ni} < lpp {ni}"
        );
    }
}

#[test]
fn ra_converges_to_ni_as_the_grid_is_refined() {
    let (_, sys) = load("moon_ahmad_free_internal.toml");
    let ni = solve(&sys, CoopMethod::LppNi).duration;
    let mut last = f64::INFINITY;
    for stages in [50, 100, 400] {
        let st = PlanSettings {
            stages,
            ..PlanSettings::default()
        };
        let ra = plan(&sys, CoopMethod::LppRa, &st).unwrap().duration;
        let err = rel(ra, ni);
        println!("{stages} stages: ra {ra:.6} ni {ni:.6} rel {err:.2e}");
        assert!(err < last || err < 1e-4);
        last = err;
    }
    assert!(last < 2e-4);
}

#[test]
fn every_plan_passes_the_independent_check() {
    for file in [
        "moon_ahmad_5_1.toml",
        "moon_ahmad_5_2.toml",
        "moon_ahmad_5_3.toml",
        "moon_ahmad_free_internal.toml",
    ] {
        let (_, sys) = load(file);
        for m in [
            CoopMethod::LppNi,
            CoopMethod::LppRa,
            CoopMethod::Old,
            CoopMethod::OldNi,
        ] {
            let p = solve(&sys, m);
            let rep = report(&sys, &p, &ReportSettings::default()).unwrap();
            let c = rep.check;
            println!("{file} {}: {c:?}", m.name());
            assert!(c.object_equation_residual < 1e-9, "{file} {m:?}");
            assert!(c.torque_violation < 1e-6, "{file} {m:?}");
            assert!(c.force_limit_violation < 1e-6, "{file} {m:?}");
            assert!(c.torque_recompute_difference < 1e-8, "{file} {m:?}");
            assert!(c.grasp_acceleration_mismatch < 1e-8, "{file} {m:?}");
            // Time-optimal: some torque is at its limit.
            assert!(c.torque_utilization > 1.0 - 1e-6, "{file} {m:?}");
            assert!(c.ok);
        }
    }
}
