//! Jouaneh et al.'s corner paths: the robot alone on the sharp corners (it must stop at the corner),
//! the split strategy on them, and the sharp-corner strategy (robot on a clothoid-smoothed
//! corner, table along the tangent), whose geometry is checked here and whose travel times are
//! the paper's Tables III and IV.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::*;
use nalgebra::Vector3;
use std::sync::Arc;
use tandem_path::{CartesianPath, Path, clothoid_sharpness};
use tandem_table::{
    CornerRelativePath, SharpCorner, Split, SplitGrid, TorqueLaw, no_progress, paths,
};

/// Distance of `p` from the segment `a`-`b`.
fn segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let d = b - a;
    let t = ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
    (p - (a + t * d)).norm()
}

#[test]
fn sharp_corner_strategy_geometry() {
    for angle in [30.0, 60.0, 90.0] {
        let v = paths::paper_corner_vertices(angle).unwrap();
        let deflection = (180.0f64 - angle).to_radians();
        for pair in [0.024, 0.08, 0.144] {
            let k = clothoid_sharpness(deflection, pair);
            let c = Arc::new(SharpCorner::new(v, k).unwrap());
            let robot = c.robot_path();
            let table = c.table_path();
            let rel = CornerRelativePath(c.clone());
            let (mut q, mut d, mut dd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
            let mut worst_leg: f64 = 0.0;
            let mut worst_x: f64 = 0.0;
            for i in 0..=2000 {
                let s = i as f64 / 2000.0;
                table.eval(s, &mut q, &mut d, &mut dd);
                // The corner is symmetric about the x axis: the table moves along y only.
                worst_x = worst_x.max(q[0].abs()).max(d[0].abs()).max(dd[0].abs());
                // Robot minus table is on the sharp corner.
                let r = rel.eval(s).p;
                let p = robot.eval(s).p;
                assert!((p.x - q[0] - r.x).abs() < 1e-14 && (p.y - q[1] - r.y).abs() < 1e-14);
                let leg =
                    segment_distance(&r, &v[0], &v[1]).min(segment_distance(&r, &v[1], &v[2]));
                worst_leg = worst_leg.max(leg);
            }
            assert!(
                worst_x < 1e-12,
                "{angle} deg, k {k}: table x motion {worst_x:e}"
            );
            assert!(
                worst_leg < 1e-12,
                "{angle} deg, k {k}: off the corner by {worst_leg:e} m"
            );
            // Both start at the path start; at the apex the relative point is at the vertex and
            // at rest (as a function of s: zero relative speed at any path speed) while the
            // robot moves; the relative path ends at the corner's end.
            let apex = c.apex();
            assert!((rel.eval(0.0).p - v[0]).norm() < 1e-12);
            assert!(
                (rel.eval(apex).p - v[1]).norm() < 1e-9,
                "{}",
                (rel.eval(apex).p - v[1]).norm()
            );
            assert!(rel.eval(apex).dp.norm() < 1e-6 && robot.eval(apex).dp.norm() > 0.1);
            assert!((rel.eval(1.0).p - v[2]).norm() < 1e-12);
            // The table travels in one direction, Delta = 2 lambda sin h, and its velocity is
            // continuous at the apex while its acceleration jumps (a breakpoint, not a corner).
            let (mut ql, mut dl, mut ddl) = ([0.0; 2], [0.0; 2], [0.0; 2]);
            table.eval_left(apex, &mut ql, &mut dl, &mut ddl);
            table.eval(apex, &mut q, &mut d, &mut dd);
            assert!((dl[1] - d[1]).abs() < 1e-9 && (ddl[1] - dd[1]).abs() > 1e-3);
            table.eval(1.0, &mut q, &mut d, &mut dd);
            assert!((q[1] - c.table_travel()).abs() < 1e-12 && c.table_travel() > 0.0);
            // Finite differences of the table path (away from the apex).
            for &s in &[0.1, 0.3, 0.45, 0.55, 0.7, 0.9] {
                if (s - apex).abs() < 1e-3 {
                    continue;
                }
                let h = 1e-6;
                let (mut qa, mut qb) = ([0.0; 2], [0.0; 2]);
                let (mut da, mut db) = ([0.0; 2], [0.0; 2]);
                let mut tmp = [0.0; 2];
                table.eval(s - h, &mut qa, &mut da, &mut tmp);
                table.eval(s + h, &mut qb, &mut db, &mut tmp);
                table.eval(s, &mut q, &mut d, &mut dd);
                assert!(((qb[1] - qa[1]) / (2.0 * h) - d[1]).abs() < 1e-6, "s {s}");
                assert!(((db[1] - da[1]) / (2.0 * h) - dd[1]).abs() < 1e-4, "s {s}");
            }
        }
    }
}

#[test]
fn corner_paths_robot_alone_and_both_devices() {
    // The robot alone on the original sharp corners, and the opposite-direction split on a
    // coarse grid: the paper found coordinated motion faster than either device in all three.
    let mut robot_times = Vec::new();
    for angle in [30.0, 60.0, 90.0] {
        let study = study_on(
            Arc::new(paths::paper_corner(angle).unwrap()),
            TorqueLaw::Model,
        );
        let grid = SplitGrid::uniform(6);
        let r = study.search(&grid, &no_progress).unwrap();
        let robot = r.at(1.0, 1.0).unwrap().duration.unwrap();
        let table = r.at(0.0, 0.0).unwrap().duration.unwrap();
        let best = r.best().unwrap();
        eprintln!(
            "{angle} deg corner: robot alone {robot:.4} s (paper 0.748 / 0.687 / 0.594), table alone {table:.4} s, best ({:.1}, {:.1}) {:.4} s",
            best.a,
            best.b,
            best.duration.unwrap()
        );
        assert!(best.duration.unwrap() < robot.min(table));
        robot_times.push(robot);
    }
    // Sharper corners take longer (a larger change of velocity to brake and regain).
    assert!(
        robot_times[0] > robot_times[1] && robot_times[1] > robot_times[2],
        "{robot_times:?}"
    );
}

#[test]
fn sharp_corner_strategy_times_against_sharpness() {
    // The paper's Tables III and IV: robot on the smoothed corner, table on the tangent,
    // variable torque limits, on a grid fine enough for pairs of a few centimetres (300
    // stages). The robot alone along its smoothed corner is a lower bound (the coordinated
    // system has all of its limits and the table's).
    let mut table_iv = Vec::new();
    for angle in [30.0, 60.0, 90.0] {
        let v = paths::paper_corner_vertices(angle).unwrap();
        let study = study_on(
            Arc::new(paths::paper_corner(angle).unwrap()),
            TorqueLaw::Model,
        )
        .with_stages(300);
        let deflection = (180.0f64 - angle).to_radians();
        let ks: Vec<f64> = [0.024, 0.048, 0.08, 0.256]
            .iter()
            .map(|&l| clothoid_sharpness(deflection, l))
            .collect();
        let entries = study.sharp_corner(v, &ks, &no_progress).unwrap();
        let alone_sharp = study
            .evaluate(&Split::constant(1.0, 1.0))
            .unwrap()
            .duration
            .unwrap();
        for e in &entries {
            let (t, r) = (
                e.coordinated.duration.unwrap(),
                e.robot_alone.duration.unwrap(),
            );
            eprintln!(
                "{angle} deg, k = {:7.0}: coordinated {t:.4} s, robot alone on its smoothed corner {r:.4} s (robot path {:.4} m, table {:.4} m); robot alone on the sharp corner {alone_sharp:.4} s",
                e.sharpness,
                e.robot_length.unwrap(),
                e.table_travel.unwrap()
            );
            assert!(
                t >= r * (1.0 - 1e-4),
                "the robot alone is a lower bound: {t} < {r}"
            );
        }
        if angle == 90.0 {
            table_iv = entries;
        }
    }
    // 90 degrees, as in the paper's Table IV and text: the gentlest pair (k = 96, paper 0.608 s
    // coordinated) is slower in coordinated motion than a sharp one (k = 2727, 0.593 s), while
    // the robot alone on its smoothed path is a little faster with the gentle pair (0.586 s
    // against 0.591 s).
    let (sharp, gentle) = (&table_iv[1], &table_iv[3]);
    assert!((sharp.sharpness - 2727.0).abs() < 1.0 && (gentle.sharpness - 96.0).abs() < 1.0);
    assert!(gentle.coordinated.duration.unwrap() > sharp.coordinated.duration.unwrap());
    assert!(gentle.robot_alone.duration.unwrap() < sharp.robot_alone.duration.unwrap());
}
