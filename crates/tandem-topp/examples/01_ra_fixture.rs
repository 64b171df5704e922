//! Solves a benchmark problem file with RA and prints the duration and switching points.
//! Run: `cargo run --release -p tandem-topp --example 01_ra_fixture -- <problem.json> [N] [repeats]`.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use tandem_topp::planners::{RaSettings, solve_ra};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::{Grid, Outcome};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let file = args
        .get(1)
        .expect("usage: 01_ra_fixture <problem.json> [N] [repeats]");
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let repeats: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let loaded = load_problem_file(file).unwrap();
    let grid = Grid::uniform((0.0, 1.0), n).unwrap();
    let mut last = None;
    let start = std::time::Instant::now();
    for _ in 0..repeats {
        last = Some(solve_ra(&loaded.problem, &grid, &RaSettings::default()).unwrap());
    }
    let per = start.elapsed().as_secs_f64() / repeats as f64;
    match last.map(|r| r.outcome) {
        Some(Outcome::Solved(p)) => {
            println!(
                "{}: N = {n}, duration {:.6} s, {} switching points, {:.3} ms per solve",
                loaded.spec.name,
                p.duration(),
                p.switch_points.len(),
                per * 1e3
            );
        }
        Some(Outcome::Infeasible(i)) => println!("infeasible: {}", i.message),
        None => {}
    }
}
