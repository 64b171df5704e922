//! Shared helpers of the integration tests: Jouaneh et al.'s devices from the bundled model files.

#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::sync::Arc;
use tandem_model::{Model, model_from_toml_file};
use tandem_path::CartesianPath;
use tandem_table::{LimitSettings, PlanSettings, RobotTable, Study, TorqueLaw, paths};

pub fn scenario_file(name: &str) -> String {
    format!("{}/../../scenarios/{name}", env!("CARGO_MANIFEST_DIR"))
}

pub fn robot_model() -> Arc<Model> {
    Arc::new(model_from_toml_file(scenario_file("jouaneh_robot.toml")).unwrap())
}

pub fn table_model() -> Arc<Model> {
    Arc::new(model_from_toml_file(scenario_file("jouaneh_table.toml")).unwrap())
}

pub fn limits(law: TorqueLaw) -> LimitSettings {
    LimitSettings {
        torque_law: law,
        ..LimitSettings::default()
    }
}

pub fn system(law: TorqueLaw) -> RobotTable {
    RobotTable::from_models(robot_model(), None, None, table_model(), limits(law)).unwrap()
}

pub fn study_on(path: Arc<dyn CartesianPath>, law: TorqueLaw) -> Study {
    Study::new(system(law), path, PlanSettings::default()).unwrap()
}

pub fn line_study(law: TorqueLaw) -> Study {
    study_on(Arc::new(paths::paper_line().unwrap()), law)
}
