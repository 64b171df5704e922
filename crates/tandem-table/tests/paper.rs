//! Jouaneh et al.'s straight line with the readings of docs/table.md: the robot alone, the table alone and
//! the best split, with constant and with speed-dependent ("variable") torque limits, and the
//! properties the paper reports. The figures are printed (`--nocapture`) and collected in
//! docs/table.md; nothing is tuned to the paper's numbers.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::*;
use tandem_table::{
    GridSearch, RefineSettings, Split, SplitGrid, Study, TorqueLaw, histories, no_progress,
};

struct Case {
    robot: f64,
    table: f64,
    best: (f64, f64, f64),
    refined: (f64, f64, f64),
    search: GridSearch,
}

fn run(study: &Study, name: &str) -> Case {
    let search = study.search(&SplitGrid::uniform(11), &no_progress).unwrap();
    assert!(
        search.splits.iter().all(|o| o.is_solved()),
        "{name}: every split is reachable"
    );
    let t = |a: f64, b: f64| search.at(a, b).unwrap().duration.unwrap();
    let best = search.best().unwrap().clone();
    let refined = study
        .refine(&best, &RefineSettings::default(), &no_progress)
        .unwrap();
    let r = &refined.best;
    let case = Case {
        robot: t(1.0, 1.0),
        table: t(0.0, 0.0),
        best: (best.a, best.b, best.duration.unwrap()),
        refined: (r.a, r.b, r.duration.unwrap()),
        search,
    };
    eprintln!(
        "{name}: robot alone {:.4} s, table alone {:.4} s, best grid split ({:.1}, {:.1}) {:.4} s ({:.1} % below the robot alone), refined ({:.3}, {:.3}) {:.4} s ({:.1} %) after {} plans",
        case.robot,
        case.table,
        case.best.0,
        case.best.1,
        case.best.2,
        100.0 * (1.0 - case.best.2 / case.robot),
        case.refined.0,
        case.refined.1,
        case.refined.2,
        100.0 * (1.0 - case.refined.2 / case.robot),
        refined.evaluations
    );
    case
}

#[test]
fn coordinated_motion_on_the_line_beats_both_devices() {
    let constant = run(&line_study(TorqueLaw::Constant), "constant torque limits");
    let variable = run(&line_study(TorqueLaw::Model), "variable torque limits");
    for (name, c) in [("constant", &constant), ("variable", &variable)] {
        // Coordinated motion beats both devices alone.
        assert!(c.best.2 < c.robot.min(c.table), "{name}: best {:?}", c.best);
        assert!(
            c.refined.2 <= c.best.2,
            "{name}: the refinement never loses"
        );
        // The best split favours the faster device (here the robot in both cases).
        assert!(c.robot < c.table, "{name}: the robot is the faster device");
        assert!(
            c.best.0 > 0.5 && c.best.1 > 0.5,
            "{name}: best split {:?}",
            c.best
        );
        // With a = 0 the table's x axis does all the x motion and sets the time, whatever b.
        let at_a0: Vec<f64> = (0..=10)
            .map(|k| c.search.at(0.0, k as f64 / 10.0).unwrap().duration.unwrap())
            .collect();
        let (lo, hi) = at_a0
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, h), t| (l.min(*t), h.max(*t)));
        eprintln!("{name}: a = 0, times over b from {lo:.6} to {hi:.6} s");
        assert!(hi - lo <= 1e-4 * lo, "{name}: a = 0 spread {lo} .. {hi}");
        // Not so for a = 1: the robot's share of y matters.
        let at_a1: Vec<f64> = (0..=10)
            .map(|k| c.search.at(1.0, k as f64 / 10.0).unwrap().duration.unwrap())
            .collect();
        let spread1 = at_a1.iter().cloned().fold(0.0, f64::max)
            - at_a1.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(spread1 > 0.05 * c.robot, "{name}: a = 1 spread {spread1}");
    }
    // Speed-dependent torque limits give a larger saving than constant ones (the paper: 30 %
    // against 22 %, relative to the robot alone).
    let saving = |c: &Case| 1.0 - c.best.2 / c.robot;
    assert!(
        saving(&variable) > saving(&constant),
        "savings {} (variable) vs {} (constant)",
        saving(&variable),
        saving(&constant)
    );
}

#[test]
fn the_robots_joint_2_speed_limit_binds_when_the_robot_does_most_of_the_motion() {
    let study = line_study(TorqueLaw::Constant);
    let util = |a: f64, b: f64, j: usize| {
        let plan = study.plan(&Split::constant(a, b)).unwrap();
        let h = histories(&plan).unwrap();
        (h.speed_utilization(j), h.torque_utilization(j))
    };
    let (robot_most, _) = util(0.9, 0.9, 1);
    let (table_most, _) = util(0.1, 0.1, 1);
    eprintln!(
        "joint 2 speed / limit: {robot_most:.5} at a = b = 0.9, {table_most:.5} at a = b = 0.1"
    );
    assert!(
        robot_most > 0.999,
        "joint 2 reaches its speed limit: {robot_most}"
    );
    assert!(
        table_most < 0.5,
        "joint 2 is far from it when the table moves: {table_most}"
    );
    // When the table does most of the motion its drives are at their limits (Figure 9 (d)).
    let plan = study.plan(&Split::constant(0.1, 0.1)).unwrap();
    let h = histories(&plan).unwrap();
    let x = h.joints.iter().position(|n| n == "table.x").unwrap();
    assert!(
        h.torque_utilization(x) > 0.999,
        "table x force {}",
        h.torque_utilization(x)
    );
    // And no drive exceeds its limit at any stage end (interpolated torque limits).
    for j in 0..h.joints.len() {
        assert!(
            h.torque_utilization(j) <= 1.0 + 1e-6,
            "{}: {}",
            h.joints[j],
            h.torque_utilization(j)
        );
        assert!(
            h.speed_utilization(j) <= 1.0 + 1e-6,
            "{}: {}",
            h.joints[j],
            h.speed_utilization(j)
        );
    }
}
