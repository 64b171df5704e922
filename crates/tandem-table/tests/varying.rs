//! A split varying along the path (the paper's two-variable formulation, made affordable as a
//! search over smooth split profiles) is never slower than the best constant split; by how much
//! it is faster is printed for the line and the 90 degree corner.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::*;
use std::sync::Arc;
use tandem_path::CartesianPath;
use tandem_table::{
    RefineSettings, Split, SplitGrid, TorqueLaw, VaryingSettings, no_progress, paths,
};

fn check(name: &str, path: Arc<dyn CartesianPath>, law: TorqueLaw) -> f64 {
    let study = study_on(path, law);
    let grid = study.search(&SplitGrid::uniform(6), &no_progress).unwrap();
    let best = study
        .refine(
            grid.best().unwrap(),
            &RefineSettings::default(),
            &no_progress,
        )
        .unwrap()
        .best;
    let settings = VaryingSettings {
        knots: 3,
        step: 0.1,
        min_step: 0.025,
        ..VaryingSettings::default()
    };
    let v = study
        .optimize_varying(&best, &settings, &no_progress)
        .unwrap();
    let t_const = best.duration.unwrap();
    // Re-planned from the split alone: the same time, and never slower than the constant one.
    let t_var = study.evaluate(&v.split).unwrap().duration.unwrap();
    assert_eq!(Some(t_var), v.outcome.duration);
    assert!(
        t_var <= t_const,
        "{name}: varying {t_var} > constant {t_const}"
    );
    // The constant split's own time, re-planned.
    let again = study
        .evaluate(&Split::constant(best.a, best.b))
        .unwrap()
        .duration
        .unwrap();
    assert_eq!(again, t_const);
    let Split::Varying { a, b } = &v.split else {
        panic!("a varying split")
    };
    let varies =
        a.iter().any(|x| (x - a[0]).abs() > 1e-9) || b.iter().any(|x| (x - b[0]).abs() > 1e-9);
    if v.improvement == 0.0 {
        // Nothing better found: the start itself, constant.
        assert!(!varies && t_var == t_const, "{name}: {a:?} {b:?}");
    }
    eprintln!(
        "{name}: best constant ({:.3}, {:.3}) {t_const:.4} s, varying a = {a:.3?}, b = {b:.3?} {t_var:.4} s: {:.2} % faster, {} plans",
        best.a,
        best.b,
        100.0 * (1.0 - t_var / t_const),
        v.evaluations
    );
    1.0 - t_var / t_const
}

#[test]
fn a_varying_split_is_never_slower_than_the_best_constant_one() {
    let line = check(
        "line, constant limits",
        Arc::new(paths::paper_line().unwrap()),
        TorqueLaw::Constant,
    );
    let corner = check(
        "90 degree corner, variable limits",
        Arc::new(paths::paper_corner(90.0).unwrap()),
        TorqueLaw::Model,
    );
    // On the line a smooth profile does find something faster.
    assert!(line > 0.0 && corner >= 0.0);
}
