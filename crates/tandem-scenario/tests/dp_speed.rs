#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
//! DP at its default settings on the bundled single-arm scenario whose torque limits fall with
//! the joint speed (`panda_torque_speed`): the discrete optimum at every grid (against the same
//! DP run with far finer settings), and NI's continuous optimum on a fine grid. (The bundled
//! robot-and-table scenarios with speed laws and friction plan split grids, not one path.)

use std::path::{Path, PathBuf};
use tandem_scenario::{Overrides, Scenario};
use tandem_topp::planners::dp::{DpSettings, solve_dp};
use tandem_topp::planners::{NiSettings, solve_ni};
use tandem_topp::{Grid, Problem};

fn file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(name)
}

fn panda_torque_speed() -> Problem {
    let s = Scenario::load_with(
        file("scenarios/panda_torque_speed.toml"),
        &Overrides::default(),
    )
    .unwrap();
    let Scenario::SingleArm(arm) = s else {
        panic!("not a single arm");
    };
    assert!(arm.arm.problem.is_speed_dependent());
    arm.arm.problem
}

fn dp_time(problem: &Problem, n: usize, settings: &DpSettings) -> f64 {
    let grid = Grid::uniform(problem.path.domain(), n).unwrap();
    let r = solve_dp(problem, &grid, settings).unwrap();
    assert!(r.outcome.profile().is_some(), "N = {n}: infeasible");
    r.time
}

#[test]
fn default_dp_is_the_discrete_optimum_of_the_fine_reference() {
    let problem = panda_torque_speed();
    // Far finer than the defaults: more levels, a slower band, a tiny tolerance, no stop for
    // stalling (on 5000 stages fewer levels and passes, to keep the test short).
    let reference = |levels, passes| DpSettings {
        levels,
        shrink: 0.7,
        tolerance: 1e-10,
        max_refinements: passes,
        stalled_passes: 0,
        ..DpSettings::default()
    };
    for (n, fine) in [
        (100, reference(101, 2000)),
        (1000, reference(51, 400)),
        (5000, reference(31, 30)),
    ] {
        let t = dp_time(&problem, n, &DpSettings::default());
        let t_ref = dp_time(&problem, n, &fine);
        let gap = (t - t_ref) / t_ref;
        eprintln!("N = {n}: default {t:.10} s, reference {t_ref:.10} s, gap {gap:.1e}");
        assert!(gap.abs() <= 1e-6, "N = {n}: gap {gap:e}");
    }
}

#[test]
fn default_dp_equals_ni_on_a_fine_grid() {
    let problem = panda_torque_speed();
    let n = 5000;
    let t = dp_time(&problem, n, &DpSettings::default());
    let grid = Grid::uniform(problem.path.domain(), n).unwrap();
    let t_ni = solve_ni(&problem, &grid, &NiSettings::default())
        .unwrap()
        .profile()
        .unwrap()
        .duration();
    let gap = (t - t_ni) / t_ni;
    eprintln!("N = {n}: DP {t:.10} s, NI {t_ni:.10} s, gap {gap:.1e}");
    assert!(gap.abs() <= 2e-5, "gap {gap:e}");
}
