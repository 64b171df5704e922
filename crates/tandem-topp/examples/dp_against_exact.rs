//! DP at its default settings against the exact optimum of the same discretized problem (RA
//! with `RaSettings::exact`, checked against an all-stages LP in `tests/ra_exact.rs`) and
//! RA's greedy profile, on the benchmark problems at N = 100 and 1000: how far DP's defaults
//! stay above the discrete optimum (`dp/exact - 1`).
//!
//! `cargo run --release -p tandem-topp --example dp_against_exact`
use tandem_fixtures::fixture;
use tandem_topp::Grid;
use tandem_topp::planners::dp::{DpSettings, solve_dp};
use tandem_topp::planners::ra::{RaSettings, solve_ra};
use tandem_topp::problem_file::load_problem_file;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let exact = RaSettings {
        exact: true,
        ..RaSettings::default()
    };
    for name in ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"] {
        let problem = load_problem_file(fixture(&format!("topp/problems/{name}.json")))?.problem;
        for n in [100, 1000] {
            let grid = Grid::uniform((0.0, 1.0), n)?;
            let duration =
                |o: &tandem_topp::Outcome| o.profile().map_or(f64::NAN, |p| p.duration());
            let dp = duration(&solve_dp(&problem, &grid, &DpSettings::default())?.outcome);
            let best = duration(&solve_ra(&problem, &grid, &exact)?.outcome);
            let greedy = duration(&solve_ra(&problem, &grid, &RaSettings::default())?.outcome);
            println!(
                "{name:20} N={n:5}: dp {dp:.9} s, exact {best:.9} s, greedy RA {greedy:.9} s, dp/exact - 1 = {:.2e}",
                dp / best - 1.0
            );
        }
    }
    Ok(())
}
