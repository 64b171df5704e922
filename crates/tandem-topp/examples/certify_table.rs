//! The price of certified planning on the benchmark problems: for RA, NI and DP at N = 100,
//! 1000 and 10000, the planner's own duration and violation against the certified ones, the
//! repair rounds and the time taken (plan + dense checks). Set `ONLY` to one problem's name to
//! run just that one.
//!
//! `cargo run --release -p tandem-topp --example certify_table`
use tandem_fixtures::fixture;
use tandem_topp::certify::{CertifySettings, certify};
use tandem_topp::checker::{CheckSettings, Limits};
use tandem_topp::planners::{PlannerSettings, solve};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::trajectory::TrajectoryOptions;
use tandem_topp::{Grid, Method};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    for name in std::env::var("ONLY").map(|s| vec![s]).unwrap_or(vec![
        "a_panda_va".into(),
        "b2_panda_vat_tight".into(),
        "c_ur5_vt".into(),
    ]) {
        let loaded = load_problem_file(fixture(&format!("topp/problems/{name}.json")))?;
        let problem = &loaded.problem;
        let limits = Limits::from_problem(problem)?;
        for n in [100usize, 1000, 10000] {
            for method in [Method::Ra, Method::Ni, Method::Dp] {
                let grid = Grid::uniform((0.0, 1.0), n)?;
                let t0 = std::time::Instant::now();
                let c = certify(
                    problem,
                    &grid,
                    method,
                    &limits,
                    &CheckSettings::default(),
                    &TrajectoryOptions::default(),
                    &CertifySettings::reporting_uncertified(),
                    solve(problem, &grid, method, &PlannerSettings::default())?.outcome,
                    |p, g| Ok(solve(p, g, method, &PlannerSettings::default())?.outcome),
                )?;
                let ms = t0.elapsed().as_secs_f64() * 1e3;
                let Some(cert) = c.certification else {
                    println!("{name:20} N={n:5} {:2}: infeasible", method.name());
                    continue;
                };
                println!(
                    "{name:20} N={n:5} {:2}: cert={} rounds={:2} stages={:4} T0={:.5} T={:.5} price={:+.3}% viol0={:.2e} viol={:.2e} {:.0} ms {:?}",
                    method.name(),
                    cert.certified,
                    cert.rounds,
                    cert.tightened_stages,
                    cert.uncertified_duration,
                    cert.duration,
                    cert.price_percent,
                    cert.uncertified_violation.unwrap_or(f64::NAN),
                    cert.violation,
                    ms,
                    cert.stopped
                );
            }
        }
    }
    Ok(())
}
