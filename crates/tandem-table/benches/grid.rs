//! The full 11 x 11 split grid of Jouaneh et al.'s straight line at 30 stages (the speed
//! target: well under 1 s on a 2-core machine), with constant and with speed-dependent torque
//! limits, on all cores (rayon), and one split alone.
//!
//! Run: `cargo bench -p tandem-table --bench grid`.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::sync::Arc;
use tandem_model::model_from_toml_file;
use tandem_table::{
    LimitSettings, PlanSettings, RobotTable, Split, SplitGrid, Study, TorqueLaw, no_progress, paths,
};

fn study(law: TorqueLaw) -> Study {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/");
    let robot = Arc::new(model_from_toml_file(format!("{dir}jouaneh_robot.toml")).unwrap());
    let table = Arc::new(model_from_toml_file(format!("{dir}jouaneh_table.toml")).unwrap());
    let limits = LimitSettings {
        torque_law: law,
        ..LimitSettings::default()
    };
    let system = RobotTable::from_models(robot, None, None, table, limits).unwrap();
    Study::new(
        system,
        Arc::new(paths::paper_line().unwrap()),
        PlanSettings::default(),
    )
    .unwrap()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("table/line_11x11_30_stages");
    g.sample_size(10);
    let grid = SplitGrid::uniform(11);
    for (name, law) in [
        ("constant", TorqueLaw::Constant),
        ("variable", TorqueLaw::Model),
    ] {
        let s = study(law);
        let r = s.search(&grid, &no_progress).unwrap();
        assert_eq!(r.splits.iter().filter(|o| o.is_solved()).count(), 121);
        g.bench_function(name, |b| {
            b.iter(|| black_box(s.search(&grid, &no_progress).unwrap().best))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("table/one_split_30_stages");
    for (name, law) in [
        ("constant", TorqueLaw::Constant),
        ("variable", TorqueLaw::Model),
    ] {
        let s = study(law);
        g.bench_function(name, |b| {
            b.iter(|| black_box(s.evaluate(&Split::constant(0.7, 0.6)).unwrap().duration))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
