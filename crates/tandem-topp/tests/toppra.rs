//! RA's greedy profile ([`RaSettings::exact`] off) against toppra 0.6.10 on the shared
//! benchmark problems: durations to 0.1 % and the profile pointwise.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use serde::Deserialize;
use tandem_fixtures::{fixture, read_json};
use tandem_topp::planners::{RaSettings, solve_ra};
use tandem_topp::problem_file::load_problem_file;
use tandem_topp::{Grid, Outcome};

#[derive(Deserialize)]
struct ToppraResult {
    status: String,
    duration: Option<f64>,
    gridpoints: Vec<f64>,
    sd: Option<Vec<f64>>,
    #[serde(rename = "K")]
    k: Vec<Option<Vec<Option<f64>>>>,
}

const PROBLEMS: [&str; 3] = ["a_panda_va", "b2_panda_vat_tight", "c_ur5_vt"];

#[test]
fn ra_matches_toppra_durations_and_profiles() {
    for name in PROBLEMS {
        let loaded = load_problem_file(fixture(&format!("topp/problems/{name}.json"))).unwrap();
        for n in [100usize, 1000] {
            let reference: ToppraResult = read_json(&format!("topp/toppra/{name}_{n}.json"));
            assert_eq!(reference.status, "ok");
            let grid = Grid::uniform((0.0, 1.0), n).unwrap();
            for (a, b) in grid.points().iter().zip(&reference.gridpoints) {
                assert!((a - b).abs() < 1e-15);
            }
            // toppra's answer is the greedy profile (the default); the exact one is never
            // slower and, where the greedy choice is not optimal, faster.
            let greedy = RaSettings {
                exact: false,
                ..RaSettings::default()
            };
            let exact_settings = RaSettings {
                exact: true,
                ..RaSettings::default()
            };
            let result = solve_ra(&loaded.problem, &grid, &greedy).unwrap();
            let Outcome::Solved(profile) = &result.outcome else {
                panic!("{name} N={n}: {:?}", result.outcome);
            };
            let exact = solve_ra(&loaded.problem, &grid, &exact_settings).unwrap();
            let t_exact = exact.outcome.profile().unwrap().duration();
            assert!(
                t_exact <= profile.duration(),
                "{name} N={n}: exact {t_exact} above greedy {}",
                profile.duration()
            );
            let t = profile.duration();
            let t_ref = reference.duration.unwrap();
            let rel = (t - t_ref) / t_ref;
            let sd = profile.sdot();
            let sd_ref = reference.sd.unwrap();
            let sd_max = sd_ref.iter().cloned().fold(0.0, f64::max);
            let worst = sd
                .iter()
                .zip(&sd_ref)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            // Controllable sets: toppra's upper bounds versus ours.
            let mut worst_k: f64 = 0.0;
            for (i, kr) in reference.k.iter().enumerate() {
                if let (Some(kr), Some(kt)) = (kr, &result.controllable_sets[i])
                    && let Some(Some(hi)) = kr.get(1)
                {
                    worst_k = worst_k.max((kt[1] - hi).abs() / hi.abs().max(1e-6));
                }
            }
            eprintln!(
                "{name} N={n}: T = {t:.6} s, toppra {t_ref:.6} s, rel diff {rel:+.2e}; max |sd - sd_toppra| = {worst:.2e} ({:.2e} of max sd); K_hi rel diff {worst_k:.2e}",
                worst / sd_max
            );
            // The issue asks for 0.1 %; we hold RA to 1e-4 (toppra's own back-off is ~1e-4).
            assert!(
                rel.abs() < 1e-4,
                "{name} N={n}: duration {t} vs toppra {t_ref}"
            );
            // Pointwise: sd within 1e-3 of the largest sd (toppra's profile sits up to ~1e-4
            // below the exact boundary; c_ur5_vt at N = 100 has toppra's one-gridpoint dip).
            assert!(
                worst < 1e-3 * sd_max,
                "{name} N={n}: profile differs by {worst}"
            );
            assert!(
                worst_k < 1e-5,
                "{name} N={n}: controllable sets differ by {worst_k:.2e}"
            );
        }
    }
}
