//! The DP against the exact time optimum: RA on the same grid when the rows are linear in
//! `(sddot, sdot^2)` (constant torque limits, no damping), NI (the continuous problem) with the
//! table's damping and speed-dependent limits; and the time-energy trade-off.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::*;
use std::sync::Arc;
use tandem_table::{LimitSettings, PlanSettings, Split, Study, TorqueLaw, no_progress, paths};
use tandem_topp::Discretization;

fn study(limits: LimitSettings, stages: usize) -> Study {
    let sys =
        tandem_table::RobotTable::from_models(robot_model(), None, None, table_model(), limits)
            .unwrap();
    Study::new(
        sys,
        Arc::new(paths::paper_line().unwrap()),
        PlanSettings {
            stages,
            ..PlanSettings::default()
        },
    )
    .unwrap()
}

#[test]
fn dp_equals_ra_on_the_same_grid() {
    // Constant limits without the table's damping: every row is linear in (u, x) and RA solves
    // the DP's discretized problem exactly.
    for discretization in [Discretization::Collocation, Discretization::Interpolation] {
        let limits = LimitSettings {
            torque_law: TorqueLaw::Constant,
            friction: false,
            discretization,
            ..LimitSettings::default()
        };
        let s = study(limits, 30);
        for (a, b) in [(1.0, 1.0), (0.0, 0.0), (0.7, 0.6), (0.3, 0.9)] {
            let split = Split::constant(a, b);
            let opt = s.time_optimum(&split).unwrap();
            assert_eq!(opt.method, "ra");
            let (t_ra, t_dp) = (
                opt.duration.unwrap(),
                s.evaluate(&split).unwrap().duration.unwrap(),
            );
            let gap = t_dp / t_ra - 1.0;
            eprintln!(
                "{discretization:?} ({a}, {b}): RA {t_ra:.6} s, DP {t_dp:.6} s, gap {gap:+.2e}"
            );
            assert!(gap.abs() < 1e-3, "({a}, {b}): gap {gap}");
        }
    }
}

/// Relative gaps at 30, 90 and 270 stages: within 5 % at 30 stages, and at least halved with
/// each tripling of the stages (first-order convergence divides them by 3) until they reach the
/// DP's own tolerance (2e-5).
fn converges(gaps: &[f64]) {
    assert!(gaps[0].abs() < 0.05, "30 stages: {gaps:?}");
    for w in gaps.windows(2) {
        assert!(
            w[1].abs() <= (0.5 * w[0].abs()).max(2e-5),
            "the gap does not shrink like 1/N: {gaps:?}"
        );
    }
}

/// Time and distance to go from rest to `v` under `M dv/dt = f0 - k v` (m/s, s, m); `k` may be
/// negative or zero.
fn phase(m: f64, f0: f64, k: f64, v: f64) -> (f64, f64) {
    if k.abs() < 1e-12 {
        return (m * v / f0, 0.5 * m * v * v / f0);
    }
    let l = (1.0 - k * v / f0).ln();
    (-m / k * l, m / (k * k) * (-k * v - f0 * l))
}

/// The exact minimum time of one prismatic axis of mass `m` (kg) moving `dist` (m) from rest
/// to rest, with driving force `f0 (1 - v / w0)` (or `f0` when `w0` is infinite), the same limit
/// on the braking force (symmetric braking), viscous friction `c` (N s/m) and speed limit `vmax`.
/// Accelerating, the net force is `f0 - (f0 / w0 + c) v`; braking (time reversed) it is
/// `f0 - (f0 / w0 - c) v`.
fn bang_bang(m: f64, f0: f64, w0: f64, c: f64, vmax: f64, dist: f64) -> f64 {
    let (ka, kb) = (f0 / w0 + c, f0 / w0 - c);
    let reach = |v: f64| phase(m, f0, ka, v).1 + phase(m, f0, kb, v).1;
    let top = if ka > 0.0 {
        vmax.min(f0 / ka * (1.0 - 1e-12))
    } else {
        vmax
    };
    if reach(top) <= dist {
        let (ta, da) = phase(m, f0, ka, top);
        let (tb, db) = phase(m, f0, kb, top);
        return ta + tb + (dist - da - db) / top;
    }
    let (mut lo, mut hi) = (0.0, top);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if reach(mid) < dist {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    phase(m, f0, ka, lo).0 + phase(m, f0, kb, lo).0
}

#[test]
fn dp_converges_to_the_exact_optimum_of_the_table_alone() {
    // The table alone (a = b = 0) on the line: both axes travel 0.3 m on the same s, the
    // heavier x axis sets the pace (the y axis, 100 kg lighter, follows), and the x axis's time
    // optimum is a bang-bang motion with a closed form, with and without the speed-dependent law
    // and the damping.
    let table = table_model();
    let mut data = table.create_data();
    let m = tandem_model::crba(&table, &mut data, &[0.0, 0.0]).unwrap()[(0, 0)];
    let x = table.joint(0);
    let (f0, vmax, c) = (
        x.limits.effort,
        x.limits.velocity,
        x.actuator.viscous_friction,
    );
    let (_, at_vmax) = table.torque_bounds(0, vmax);
    let w0 = vmax / (1.0 - at_vmax / f0);
    for law in [TorqueLaw::Constant, TorqueLaw::Model] {
        for friction in [false, true] {
            let exact = bang_bang(
                m,
                f0,
                if law == TorqueLaw::Model {
                    w0
                } else {
                    f64::INFINITY
                },
                if friction { c } else { 0.0 },
                vmax,
                0.3,
            );
            for discretization in [Discretization::Collocation, Discretization::Interpolation] {
                let limits = LimitSettings {
                    torque_law: law,
                    friction,
                    discretization,
                    ..LimitSettings::default()
                };
                let gaps: Vec<f64> = [30, 90, 270]
                    .iter()
                    .map(|&n| {
                        study(limits, n)
                            .evaluate(&Split::constant(0.0, 0.0))
                            .unwrap()
                            .duration
                            .unwrap()
                            / exact
                            - 1.0
                    })
                    .collect();
                eprintln!(
                    "table alone, {law:?} law, friction {friction}, {discretization:?}: exact {exact:.6} s, DP gaps at 30/90/270 stages {:+.2e} {:+.2e} {:+.2e}",
                    gaps[0], gaps[1], gaps[2]
                );
                converges(&gaps);
                if discretization == Discretization::Interpolation {
                    // Limits at both ends of every stage: never faster than the exact optimum
                    // (up to the DP's tolerance).
                    assert!(gaps.iter().all(|g| *g > -1e-4), "{gaps:?}");
                }
            }
        }
    }
}

#[test]
fn dp_converges_to_ni_with_constant_limits_and_damping() {
    // The whole system at the paper's best split: with constant torque limits and the table's
    // damping (rows linear in sdot, so RA cannot take them), NI integrates the continuous
    // problem and the DP approaches it from both sides. NI's plan is its integrated curve lowered
    // until it holds on its own grid (an error of the order of a stage), so the reference is
    // NI on a fine grid.
    for discretization in [Discretization::Collocation, Discretization::Interpolation] {
        let limits = LimitSettings {
            torque_law: TorqueLaw::Constant,
            discretization,
            ..LimitSettings::default()
        };
        let split = Split::constant(0.7, 0.6);
        let opt = study(limits, 3000).time_optimum(&split).unwrap();
        assert_eq!(opt.method, "ni");
        let t_ni = opt.duration.unwrap();
        let gaps: Vec<f64> = [30, 90, 270]
            .iter()
            .map(|&n| study(limits, n).evaluate(&split).unwrap().duration.unwrap() / t_ni - 1.0)
            .collect();
        eprintln!(
            "(0.7, 0.6), constant limits, {discretization:?}: NI {t_ni:.6} s, DP gaps at 30/90/270 stages {:+.2e} {:+.2e} {:+.2e}",
            gaps[0], gaps[1], gaps[2]
        );
        converges(&gaps);
    }
}

#[test]
fn energy_falls_and_time_rises_as_the_energy_weight_grows() {
    let s = line_study(TorqueLaw::Constant);
    let weights = [0.0, 1e-4, 3e-4, 1e-3, 2e-3, 5e-3, 1e-2, 3e-2];
    let front = s
        .pareto(&Split::constant(0.8, 0.7), &weights, &no_progress)
        .unwrap();
    for p in &front {
        eprintln!(
            "a2 = {:<7} T = {:.4} s, E = {:.2} J (profile of a2 = {})",
            p.energy_weight,
            p.duration.unwrap(),
            p.energy.unwrap(),
            p.solved_with
        );
    }
    for w in front.windows(2) {
        let (t0, t1) = (w[0].duration.unwrap(), w[1].duration.unwrap());
        let (e0, e1) = (w[0].energy.unwrap(), w[1].energy.unwrap());
        assert!(t1 >= t0 - 1e-12 && e1 <= e0 + 1e-9, "{w:?}");
    }
    let (first, last) = (&front[0], &front[front.len() - 1]);
    // The trade-off is real: a large energy weight saves a good share of the energy and costs
    // time.
    assert!(
        last.energy.unwrap() < 0.85 * first.energy.unwrap(),
        "{first:?} {last:?}"
    );
    assert!(
        last.duration.unwrap() > 1.2 * first.duration.unwrap(),
        "{first:?} {last:?}"
    );
    // Energy only (a1 = 0): the least energy of all, the longest time (the DP's levels and
    // the no-standstill rule of Jouaneh et al.'s constraint (9) keep the motion going).
    let energy_only = s
        .with_dp(tandem_topp::planners::dp::DpSettings {
            time_weight: 0.0,
            energy_weight: 1.0,
            ..Default::default()
        })
        .evaluate(&Split::constant(0.8, 0.7))
        .unwrap();
    eprintln!(
        "energy only: T = {:.4} s, E = {:.2} J",
        energy_only.duration.unwrap(),
        energy_only.energy.unwrap()
    );
    assert!(energy_only.energy.unwrap() < last.energy.unwrap());
    assert!(energy_only.duration.unwrap() > last.duration.unwrap());
    // a2 = 0 is the time optimum of the study's own DP.
    let t = s
        .evaluate(&Split::constant(0.8, 0.7))
        .unwrap()
        .duration
        .unwrap();
    assert!((first.duration.unwrap() - t).abs() < 1e-9);
}
