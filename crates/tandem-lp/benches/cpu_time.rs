//! CPU time per LP (user + system time of this thread, from `/proc/thread-self/stat`), for
//! machines shared with other work, where criterion's wall-clock figures include the time the
//! thread waits for a core. Same problems as `benches/lp.rs`.
//!
//! Run: `cargo bench -p tandem-lp --bench cpu_time`.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

mod common;

use common::{dense_path, lp2_path};
use std::hint::black_box;
use tandem_lp::{Active, DenseLp, DenseSettings, Lp2Settings, solve_lp2, solve_lp2_warm};

/// This thread's CPU time in clock ticks (1/100 s on Linux).
fn cpu_ticks() -> u64 {
    let s = std::fs::read_to_string("/proc/thread-self/stat").unwrap();
    let rest = &s[s.rfind(')').unwrap() + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    f[11].parse::<u64>().unwrap() + f[12].parse::<u64>().unwrap()
}

/// Repeats `f` (which returns how many LPs it solved) for 3 s of CPU time; ns per LP.
fn ns_per_lp(mut f: impl FnMut() -> usize) -> f64 {
    for _ in 0..10 {
        f();
    }
    let t0 = cpu_ticks();
    let mut n = 0;
    loop {
        n += f();
        let t = cpu_ticks() - t0;
        if t >= 300 {
            return t as f64 * 1e7 / n as f64;
        }
    }
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return; // nothing for `cargo bench -- --list`
    }
    let st = Lp2Settings::default();
    for m in [10, 30, 60] {
        let cases = lp2_path(m, 7 + m as u64);
        let cold = ns_per_lp(|| {
            for k in &cases {
                black_box(solve_lp2(black_box(k.c), black_box(&k.rows), k.bounds, &st).unwrap());
            }
            cases.len()
        });
        let warm = ns_per_lp(|| {
            let mut hints = [[Active::None; 2]; 3];
            for (i, k) in cases.iter().enumerate() {
                let h = &mut hints[i % 3];
                let s = solve_lp2_warm(black_box(k.c), black_box(&k.rows), k.bounds, *h, &st);
                *h = s.unwrap().active;
            }
            cases.len()
        });
        println!(
            "lp2   m={m:<3}        cold {cold:8.0} ns   warm {warm:8.0} ns   (CPU time per LP)"
        );
    }
    let st = DenseSettings::default();
    for n in [2, 6, 13] {
        for m in [30, 60] {
            let cases = dense_path(n, m, 100 + (n * m) as u64, 50);
            let mut ws = DenseLp::new(n, m);
            let cold = ns_per_lp(|| {
                for k in &cases {
                    black_box(ws.solve(black_box(&k.problem()), &st).unwrap().objective);
                }
                cases.len()
            });
            let warm = ns_per_lp(|| {
                for k in &cases {
                    black_box(
                        ws.solve_warm(black_box(&k.problem()), &st)
                            .unwrap()
                            .objective,
                    );
                }
                cases.len()
            });
            println!(
                "dense n={n:<2} m={m:<3}  cold {:8.2} us   warm {:8.2} us   (CPU time per LP)",
                cold / 1e3,
                warm / 1e3
            );
        }
    }
}
