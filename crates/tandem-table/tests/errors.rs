//! Bad input is an error naming the field; a split the robot cannot follow is reported
//! infeasible and the search goes on.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::*;
use nalgebra::Vector3;
use std::sync::Arc;
use tandem_path::Line;
use tandem_table::{
    RefineSettings, SharpCorner, Split, SplitGrid, SplitStatus, TableError, TorqueLaw,
    VaryingSettings, no_progress,
};

#[test]
fn unreachable_splits_are_infeasible_and_the_search_goes_on() {
    // A line far out: the robot reaches its start (1.1 m from the shoulder's axis) but not
    // x = 1.5 m, so splits with a large robot share of x leave its workspace.
    let far =
        Arc::new(Line::new(Vector3::new(1.1, -0.15, 0.8), Vector3::new(1.5, 0.15, 0.8)).unwrap());
    let study = study_on(far, TorqueLaw::Constant);
    let r = study.search(&SplitGrid::uniform(5), &no_progress).unwrap();
    let solved = r.splits.iter().filter(|o| o.is_solved()).count();
    // Splits the robot cannot follow (out of reach), and others it can follow but not hold
    // (its shoulder's torque limit at full stretch): both infeasible, with a message.
    let unreachable: Vec<_> = r
        .splits
        .iter()
        .filter(|o| {
            o.status == SplitStatus::Infeasible
                && o.message.as_deref().unwrap().contains("cannot follow")
        })
        .collect();
    assert!(solved > 0 && !unreachable.is_empty(), "{:?}", r.splits);
    for o in &unreachable {
        let m = o.message.as_deref().unwrap();
        assert!(m.contains("out of reach"), "{m}");
        assert!(o.a > 0.4 && o.duration.is_none(), "{o:?}");
    }
    for o in r.splits.iter().filter(|o| !o.is_solved()) {
        assert_eq!(o.status, SplitStatus::Infeasible, "{o:?}");
        assert!(o.duration.is_none() && o.message.is_some());
    }
    assert!(r.at(1.0, 1.0).unwrap().status == SplitStatus::Infeasible);
    assert!(r.at(0.0, 0.0).unwrap().is_solved());
    let best = r.best().unwrap();
    assert!(best.is_solved());
    // The refinement and the varying split step over infeasible neighbours.
    let refined = study
        .refine(best, &RefineSettings::default(), &no_progress)
        .unwrap();
    assert!(refined.best.cost.unwrap() <= best.cost.unwrap());
    let v = study
        .optimize_varying(
            &refined.best,
            &VaryingSettings {
                knots: 2,
                min_step: 0.05,
                ..VaryingSettings::default()
            },
            &no_progress,
        )
        .unwrap();
    assert!(v.outcome.cost.unwrap() <= refined.best.cost.unwrap());
    // JSON: the unreachable split has a status and a message, no numbers.
    let json = serde_json::to_value(&r.splits).unwrap();
    let bad = json
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["status"] == "infeasible")
        .unwrap();
    assert!(bad["duration"].is_null() && bad["message"].is_string());
}

#[test]
fn bad_fractions_and_settings_are_errors_naming_the_field() {
    let study = line_study(TorqueLaw::Constant);
    let e = study.evaluate(&Split::constant(f64::NAN, 0.5)).unwrap_err();
    assert!(e.to_string().contains("split.a"), "{e}");
    let e = study
        .evaluate(&Split::Varying {
            a: vec![0.5, 0.6],
            b: vec![0.5],
        })
        .unwrap_err();
    assert!(e.to_string().contains("varying"), "{e}");
    let e = study
        .search(
            &SplitGrid {
                a: vec![0.0, f64::INFINITY],
                b: vec![0.5],
            },
            &no_progress,
        )
        .unwrap_err();
    assert!(e.to_string().contains("split.a[1]"), "{e}");
    let e = study
        .with_stages(0)
        .evaluate(&Split::constant(0.5, 0.5))
        .unwrap_err();
    assert!(e.to_string().contains("gridpoints"), "{e}");
    let best = study.evaluate(&Split::constant(0.5, 0.5)).unwrap();
    let e = study
        .refine(
            &best,
            &RefineSettings {
                min_step: 0.0,
                ..RefineSettings::default()
            },
            &no_progress,
        )
        .unwrap_err();
    assert!(e.to_string().contains("min_step"), "{e}");
    let v = paths_corner();
    assert!(matches!(
        SharpCorner::new(v, -1.0).unwrap_err(),
        TableError::BadValue { .. }
    ));
    let mut tilted = v;
    tilted[2].z += 0.1;
    assert!(
        SharpCorner::new(tilted, 500.0)
            .unwrap_err()
            .to_string()
            .contains("z")
    );
    let e = study
        .sharp_corner(v, &[f64::NAN], &no_progress)
        .unwrap_err();
    assert!(e.to_string().contains("sharpness[0]"), "{e}");
}

fn paths_corner() -> [Vector3<f64>; 3] {
    tandem_table::paths::paper_corner_vertices(90.0).unwrap()
}

#[test]
fn a_clothoid_pair_that_does_not_fit_is_reported_not_fatal() {
    let study = study_on(
        Arc::new(tandem_table::paths::paper_corner(30.0).unwrap()),
        TorqueLaw::Model,
    );
    // A very gentle pair on the 30 degree corner needs more than the legs.
    let e = study
        .sharp_corner(
            tandem_table::paths::paper_corner_vertices(30.0).unwrap(),
            &[20.0, 1636.0],
            &no_progress,
        )
        .unwrap();
    assert_eq!(e[0].coordinated.status, SplitStatus::Infeasible);
    assert!(
        e[0].coordinated
            .message
            .as_deref()
            .unwrap()
            .contains("does not fit")
    );
    assert!(e[1].coordinated.is_solved());
}
