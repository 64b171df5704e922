//! Tandem RA vs copp 0.2.3 `topp2_ra`, in one process, on the same path samples.
//!
//! Problem: `bench/problems/a_panda_va.json` (Panda, joint velocity + joint acceleration with
//! toppra's interpolation scheme, rest to rest), or the file in `$PEERS_COPP_PROBLEM`. Grids:
//! uniform, N = 100, 1000, 10000 stages (or the list in `$PEERS_COPP_N`, comma-separated).
//!
//! 1. Check: both planners solve every N once; their durations and `x = sd^2` profiles are compared
//!    (the bench fails if the durations differ by more than `DURATION_RTOL`).
//! 2. Criterion benchmarks (wall clock), group `copp_vs_tandem`, per N:
//!    * `tandem_rows_solve`: `solve_ra` = path evaluation + constraint rows + backward and
//!      forward passes (what `tandem solve` times);
//!    * `tandem_solve`: `solve_ra_rows` on rows built beforehand;
//!    * `copp_sample_rows_solve`: path evaluation with tandem-path, copy into copp's matrices,
//!      `Robot::with_s / with_q / with_axial_velocity / with_axial_acceleration`, problem build,
//!      `topp2_ra` (the same work as `tandem_rows_solve`);
//!    * `copp_rows_solve`: the same from path samples taken beforehand;
//!    * `copp_solve`: `topp2_ra` on a robot built beforehand (problem build included).
//! 3. The same five routines timed in thread CPU time (`cpu-time`'s `ThreadTime`): per routine, a
//!    loop of K calls (K for about 0.3 s), 5 loops, median of the per-call times. Unlike wall
//!    clock, this does not count time the thread waited for a core on a loaded machine.
//! 4. Summary: criterion's median estimates of this run and the CPU times, the ratios
//!    copp / Tandem, written to `$PEERS_COPP_RESULTS` (default `bench/peers/copp/results.json`).
//!
//! Run: `bench/peers/copp/run.sh` (or `cargo bench` in this directory).

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use copp::robot::Robot;
use copp::solver::topp2_ra::{
    ReachSet2Options, ReachSet2OptionsBuilder, Topp2ProblemBuilder, s_to_t_topp2, topp2_ra,
};
use cpu_time::ThreadTime;
use criterion::{BenchmarkId, Criterion};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};
use tandem_path::PathSamples;
use tandem_peers_copp::{
    CoppSamples, Excess, VaProblem, default_problem_file, duration, max_excess,
    max_profile_difference, sample_for_copp,
};
use tandem_topp::planners::{RaSettings, solve_ra, solve_ra_rows};
use tandem_topp::{Grid, GridRows, Real};

/// Largest relative difference of the two durations accepted by the check. Both planners solve the
/// same discretized problem (same grid, same samples, same interpolation rows) exactly, without
/// toppra's back-off; what remains is floating-point rounding in different formulations.
const DURATION_RTOL: Real = 1e-7;

const GROUP: &str = "copp_vs_tandem";
const BENCHES: [&str; 5] = [
    "tandem_rows_solve",
    "tandem_solve",
    "copp_sample_rows_solve",
    "copp_rows_solve",
    "copp_solve",
];

/// copp's robot with velocity and acceleration rows on all N + 1 gridpoints.
fn copp_robot(p: &VaProblem, s: &[Real], m: &CoppSamples) -> Robot<usize> {
    let n = s.len();
    let mut robot = Robot::with_capacity(p.dof(), n);
    robot
        .with_s(s)
        .unwrap()
        .with_q(&m.q.as_view(), &m.dq.as_view(), &m.ddq.as_view(), None, 0)
        .unwrap()
        .with_axial_velocity((p.vel_upper.as_slice(), n), (p.vel_lower.as_slice(), n), 0)
        .unwrap()
        .with_axial_acceleration((p.acc_upper.as_slice(), n), (p.acc_lower.as_slice(), n), 0)
        .unwrap();
    robot
}

fn copp_solve(p: &VaProblem, robot: &Robot<usize>, n: usize, opts: &ReachSet2Options) -> Vec<Real> {
    let problem = Topp2ProblemBuilder::new(robot, (0, n - 1), p.x_boundary())
        .build()
        .unwrap();
    topp2_ra(&problem, opts).unwrap()
}

/// Everything one N needs, built once; the five timed routines read it.
struct Fixture<'a> {
    p: &'a VaProblem,
    opts: &'a ReachSet2Options,
    settings: RaSettings,
    grid: Grid,
    rows: GridRows,
    samples: CoppSamples,
    robot: Robot<usize>,
}

impl<'a> Fixture<'a> {
    fn new(p: &'a VaProblem, opts: &'a ReachSet2Options, stages: usize) -> Self {
        let grid = p.grid(stages).unwrap();
        let rows = GridRows::build(&p.loaded.problem, &grid).unwrap();
        let mut scratch = PathSamples::new(p.dof());
        let samples = sample_for_copp(p, &grid, &mut scratch);
        let robot = copp_robot(p, grid.points(), &samples);
        Self {
            p,
            opts,
            settings: RaSettings::default(),
            grid,
            rows,
            samples,
            robot,
        }
    }

    fn n(&self) -> usize {
        self.grid.points().len()
    }

    /// Runs routine `which` (an index into `BENCHES`) once; returns x at gridpoint 1.
    fn run(&self, which: usize) -> Real {
        let problem = &self.p.loaded.problem;
        let tandem = |o: tandem_topp::Outcome| o.profile().map_or(Real::NAN, |pr| pr.x[1]);
        match which {
            0 => tandem(
                solve_ra(problem, &self.grid, &self.settings)
                    .unwrap()
                    .outcome,
            ),
            1 => tandem(
                solve_ra_rows(problem, &self.rows, &self.settings)
                    .unwrap()
                    .outcome,
            ),
            2 => {
                // Fresh scratch per call, as `GridRows::build` allocates its own.
                let mut scratch = PathSamples::with_capacity(self.p.dof(), self.n());
                let m = sample_for_copp(self.p, &self.grid, &mut scratch);
                let robot = copp_robot(self.p, self.grid.points(), &m);
                copp_solve(self.p, &robot, self.n(), self.opts)[1]
            }
            3 => {
                let robot = copp_robot(self.p, self.grid.points(), &self.samples);
                copp_solve(self.p, &robot, self.n(), self.opts)[1]
            }
            _ => copp_solve(self.p, &self.robot, self.n(), self.opts)[1],
        }
    }

    /// Thread CPU time per call of routine `which`, ms: median over 5 loops of K calls.
    fn cpu_ms(&self, which: usize) -> Real {
        let t = ThreadTime::now();
        black_box(self.run(which));
        let one = t.elapsed().as_secs_f64().max(1e-7);
        let k = ((0.3 / 5.0 / one).ceil() as usize).clamp(3, 200_000);
        let mut per_call: Vec<Real> = (0..5)
            .map(|_| {
                let t = ThreadTime::now();
                for _ in 0..k {
                    black_box(self.run(which));
                }
                t.elapsed().as_secs_f64() * 1e3 / k as Real
            })
            .collect();
        per_call.sort_by(Real::total_cmp);
        per_call[2]
    }
}

struct Check {
    stages: usize,
    t_tandem: Real,
    t_copp: Real,
    t_copp_own: Real,
    rel_diff: Real,
    x_diff: Real,
    x_diff_at: usize,
    /// Extremes of (x_copp - x_tandem) / max x_tandem.
    x_signed: (Real, Real),
    excess_tandem: Excess,
    excess_copp: Excess,
}

fn check(fx: &Fixture) -> Check {
    let s = fx.grid.points();
    let x_copp = copp_solve(fx.p, &fx.robot, s.len(), fx.opts);
    let r = solve_ra(&fx.p.loaded.problem, &fx.grid, &fx.settings).unwrap();
    let x_tandem = match r.outcome.profile() {
        Some(profile) => profile.x.clone(),
        None => panic!("Tandem RA: infeasible: {:?}", r.outcome),
    };
    let (t_copp_own, _) = s_to_t_topp2(s, &x_copp, 0.0).unwrap();
    let t_copp = duration(s, &x_copp);
    let t_tandem = duration(s, &x_tandem);
    let (x_diff, x_diff_at) = max_profile_difference(&x_copp, &x_tandem);
    let scale = x_tandem.iter().copied().fold(0.0, Real::max);
    let x_signed = x_copp
        .iter()
        .zip(&x_tandem)
        .map(|(c, t)| (c - t) / scale)
        .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), d| {
            (lo.min(d), hi.max(d))
        });
    Check {
        stages: fx.grid.stages(),
        t_tandem,
        t_copp,
        t_copp_own,
        rel_diff: (t_copp - t_tandem) / t_tandem,
        x_diff,
        x_diff_at,
        x_signed,
        excess_tandem: max_excess(fx.p, s, &fx.samples, &x_tandem),
        excess_copp: max_excess(fx.p, s, &fx.samples, &x_copp),
    }
}

/// Where criterion writes this run's estimates (criterion's own rule, without `cargo metadata`).
fn criterion_home() -> PathBuf {
    if let Some(h) = std::env::var_os("CRITERION_HOME") {
        PathBuf::from(h)
    } else if let Some(t) = std::env::var_os("CARGO_TARGET_DIR") {
        PathBuf::from(t).join("criterion")
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("target/criterion")
    }
}

/// Criterion's median estimate (ns) of one benchmark, if it was measured in this run.
fn median_ns(home: &Path, bench: &str, stages: usize, since: SystemTime) -> Option<Real> {
    let file = home
        .join(GROUP)
        .join(bench)
        .join(stages.to_string())
        .join("new/estimates.json");
    let modified = std::fs::metadata(&file).ok()?.modified().ok()?;
    if modified < since {
        return None;
    }
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&file).ok()?).ok()?;
    v["median"]["point_estimate"].as_f64()
}

fn main() {
    let started = SystemTime::now();
    let file = std::env::var_os("PEERS_COPP_PROBLEM")
        .map(PathBuf::from)
        .unwrap_or_else(default_problem_file);
    let ns: Vec<usize> = std::env::var("PEERS_COPP_N")
        .ok()
        .map(|v| v.split(',').map(|n| n.trim().parse().unwrap()).collect())
        .unwrap_or_else(|| vec![100, 1000, 10000]);
    let p = VaProblem::load(&file).unwrap();
    let opts = ReachSet2OptionsBuilder::new().build().unwrap();
    let fixtures: Vec<Fixture> = ns.iter().map(|&n| Fixture::new(&p, &opts, n)).collect();

    println!("problem: {}", file.display());
    println!(
        "{:>7} {:>16} {:>16} {:>16} {:>11} {:>14} {:>6}",
        "N", "T tandem s", "T copp s", "T copp (own) s", "rel diff", "max|dx|/max x", "at i"
    );
    let mut checks = Vec::new();
    for fx in &fixtures {
        let ch = check(fx);
        println!(
            "{:>7} {:>16.12} {:>16.12} {:>16.12} {:>11.2e} {:>14.2e} {:>6}",
            ch.stages, ch.t_tandem, ch.t_copp, ch.t_copp_own, ch.rel_diff, ch.x_diff, ch.x_diff_at
        );
        assert!(
            ch.rel_diff.abs() <= DURATION_RTOL,
            "N = {}: durations differ by {:.3e} relative (> {DURATION_RTOL:e})",
            ch.stages,
            ch.rel_diff
        );
        println!(
            "{:>7} (x_copp - x_tandem) / max x in [{:.2e}, {:.2e}]; largest excess over the limits \
             (fraction; > 0 = exceeded): Tandem velocity {:.2e} acceleration {:.2e}, \
             copp velocity {:.2e} acceleration {:.2e}",
            "",
            ch.x_signed.0,
            ch.x_signed.1,
            ch.excess_tandem.velocity,
            ch.excess_tandem.acceleration,
            ch.excess_copp.velocity,
            ch.excess_copp.acceleration
        );
        checks.push(ch);
    }

    let mut c = Criterion::default().configure_from_args();
    {
        let mut group = c.benchmark_group(GROUP);
        group.sample_size(20);
        group.warm_up_time(Duration::from_millis(500));
        group.measurement_time(Duration::from_secs(2));
        for fx in &fixtures {
            for (which, name) in BENCHES.iter().enumerate() {
                group.bench_function(BenchmarkId::new(*name, fx.grid.stages()), |b| {
                    b.iter(|| black_box(fx.run(which)))
                });
            }
        }
        group.finish();
    }
    c.final_summary();

    println!("\nthread CPU time per call, ms (median of 5 loops):");
    let cpu: Vec<Vec<Real>> = fixtures
        .iter()
        .map(|fx| {
            let v: Vec<Real> = (0..BENCHES.len()).map(|w| fx.cpu_ms(w)).collect();
            println!(
                "  N = {:>6}: {}",
                fx.grid.stages(),
                BENCHES
                    .iter()
                    .zip(&v)
                    .map(|(b, t)| format!("{b} {t:.4}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            v
        })
        .collect();

    let home = criterion_home();
    println!(
        "\nsummary (criterion medians of this run from {}; cpu = thread CPU time):",
        home.display()
    );
    println!(
        "{:>7} {:>6} {:>12} {:>12} {:>12} {:>12} {:>12} {:>10} {:>11}",
        "N",
        "clock",
        "tandem ms",
        "tandem solve",
        "copp ms",
        "copp r+s",
        "copp solve",
        "ratio",
        "solve ratio"
    );
    let ratio = |a: Option<Real>, b: Option<Real>| a.zip(b).map(|(a, b)| a / b);
    let f = |v: Option<Real>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
    let mut rows = Vec::new();
    for (ch, cpu) in checks.iter().zip(&cpu) {
        let wall: Vec<Option<Real>> = BENCHES
            .iter()
            .map(|b| median_ns(&home, b, ch.stages, started).map(|ns| ns * 1e-6))
            .collect();
        let cpu: Vec<Option<Real>> = cpu.iter().map(|&v| Some(v)).collect();
        let mut o = serde_json::Map::new();
        o.insert("N".into(), ch.stages.into());
        o.insert("duration_tandem_s".into(), ch.t_tandem.into());
        o.insert("duration_copp_s".into(), ch.t_copp.into());
        o.insert("duration_copp_s_to_t_topp2".into(), ch.t_copp_own.into());
        o.insert(
            "duration_rel_diff_copp_minus_tandem".into(),
            ch.rel_diff.into(),
        );
        o.insert("x_max_abs_diff_over_max_x".into(), ch.x_diff.into());
        o.insert("x_max_diff_at_gridpoint".into(), ch.x_diff_at.into());
        o.insert(
            "x_copp_minus_tandem_over_max_x_min".into(),
            ch.x_signed.0.into(),
        );
        o.insert(
            "x_copp_minus_tandem_over_max_x_max".into(),
            ch.x_signed.1.into(),
        );
        o.insert(
            "excess_tandem".into(),
            serde_json::json!({"velocity": ch.excess_tandem.velocity,
                               "acceleration": ch.excess_tandem.acceleration}),
        );
        o.insert(
            "excess_copp".into(),
            serde_json::json!({"velocity": ch.excess_copp.velocity,
                               "acceleration": ch.excess_copp.acceleration}),
        );
        for (clock, m, sfx) in [("wall", &wall, ""), ("cpu", &cpu, "_cpu")] {
            let total = ratio(m[2], m[0]);
            let solve = ratio(m[4], m[1]);
            println!(
                "{:>7} {:>6} {:>12} {:>12} {:>12} {:>12} {:>12} {:>10} {:>11}",
                ch.stages,
                clock,
                f(m[0]),
                f(m[1]),
                f(m[2]),
                f(m[3]),
                f(m[4]),
                f(total),
                f(solve)
            );
            for (b, v) in BENCHES.iter().zip(m.iter()) {
                o.insert(format!("{b}{sfx}_ms_median"), (*v).into());
            }
            o.insert(format!("ratio{sfx}_copp_over_tandem_total"), total.into());
            o.insert(format!("ratio{sfx}_copp_over_tandem_solve"), solve.into());
        }
        rows.push(serde_json::Value::Object(o));
    }
    let out = serde_json::json!({
        "problem": file.display().to_string(),
        "copp_version": "0.2.3",
        "criterion_home": home.display().to_string(),
        "duration_rtol_checked": DURATION_RTOL,
        "timings": "ms per call; '<bench>_ms_median' = criterion median (wall clock), \
                    '<bench>_cpu_ms_median' = thread CPU time, median of 5 loops; \
                    see the bench's doc comment for what each bench includes",
        "results": rows,
    });
    let results = std::env::var_os("PEERS_COPP_RESULTS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("results.json"));
    std::fs::write(&results, serde_json::to_string_pretty(&out).unwrap() + "\n").unwrap();
    println!("wrote {}", results.display());
}
