//! Shared set-up of the side-by-side benchmark of Tandem's RA planner and the `copp` crate's
//! TOPP2-RA (`benches/copp_vs_tandem.rs`).
//!
//! Both planners get the same path samples: the problem file's path is loaded with
//! [`tandem_topp::problem_file::load_problem_file`] (the file's piecewise cubic), evaluated on
//! the uniform grid of N stages with `tandem-path`, and `q`, `q'`, `q''` are handed to copp as
//! `dof x (N + 1)` matrices (one column per gridpoint). copp is a dev-dependency of the bench
//! only, so this library does not see it: it provides the samples, the limits and the duration
//! formula.

use nalgebra::DMatrix;
use std::path::{Path, PathBuf};
use tandem_path::PathSamples;
use tandem_topp::problem_file::{LoadedProblem, load_problem_file};
use tandem_topp::{Grid, Real};

/// The velocity + acceleration problem both planners solve.
pub struct VaProblem {
    /// The problem file as Tandem loads it (path, constraints, boundary speeds).
    pub loaded: LoadedProblem,
    /// Joint velocity limits, lower (rad/s, length dof; negative).
    pub vel_lower: Vec<Real>,
    /// Joint velocity limits, upper (rad/s, length dof; positive).
    pub vel_upper: Vec<Real>,
    /// Joint acceleration limits, lower (rad/s^2, length dof; negative).
    pub acc_lower: Vec<Real>,
    /// Joint acceleration limits, upper (rad/s^2, length dof; positive).
    pub acc_upper: Vec<Real>,
}

/// The bundled velocity + acceleration problem, `bench/problems/a_panda_va.json`.
pub fn default_problem_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/a_panda_va.json")
}

impl VaProblem {
    /// Loads a problem file that has joint velocity and joint acceleration limits and no torque
    /// limits (copp's TOPP2-RA takes first- and second-order kinematic rows only here).
    pub fn load(file: &Path) -> Result<Self, String> {
        let loaded = load_problem_file(file).map_err(|e| e.to_string())?;
        let c = &loaded.spec.constraints;
        let v = c
            .joint_velocity
            .as_ref()
            .ok_or_else(|| format!("{}: no constraints.joint_velocity", file.display()))?;
        let a = c
            .joint_acceleration
            .as_ref()
            .ok_or_else(|| format!("{}: no constraints.joint_acceleration", file.display()))?;
        if c.joint_torque.is_some() {
            return Err(format!(
                "{}: has torque limits; this comparison is velocity + acceleration only",
                file.display()
            ));
        }
        if a.discretization.as_deref().unwrap_or("interpolation") != "interpolation" {
            return Err(format!(
                "{}: constraints.joint_acceleration.discretization must be 'interpolation' \
                 (copp's scheme)",
                file.display()
            ));
        }
        Ok(Self {
            vel_lower: v.lower.clone(),
            vel_upper: v.upper.clone(),
            acc_lower: a.lower.clone(),
            acc_upper: a.upper.clone(),
            loaded,
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.loaded.problem.path.dof()
    }

    /// The uniform grid of `stages` stages on the path's domain.
    pub fn grid(&self, stages: usize) -> Result<Grid, String> {
        Grid::uniform(self.loaded.problem.path.domain(), stages).map_err(|e| e.to_string())
    }

    /// Boundary path speeds squared `(sd_start^2, sd_end^2)` (copp's `a_boundary`).
    pub fn x_boundary(&self) -> (Real, Real) {
        let p = &self.loaded.problem;
        (p.sd_start * p.sd_start, p.sd_end * p.sd_end)
    }
}

/// `q`, `q'`, `q''` on a grid as copp wants them: `dof x (N + 1)`, column `i` = gridpoint `i`.
pub struct CoppSamples {
    /// `q(s_i)` (rad).
    pub q: DMatrix<Real>,
    /// `q'(s_i)` (rad per unit of s).
    pub dq: DMatrix<Real>,
    /// `q''(s_i)` (rad per unit of s squared).
    pub ddq: DMatrix<Real>,
}

/// Evaluates the path on `grid` with tandem-path (`scratch` is reused) and copies the samples into
/// copp's column-per-gridpoint layout. `PathSamples` is row-major per gridpoint
/// (`i * dof + j`), which is exactly nalgebra's column-major storage of a `dof x (N + 1)` matrix.
pub fn sample_for_copp(problem: &VaProblem, grid: &Grid, scratch: &mut PathSamples) -> CoppSamples {
    let n = problem.dof();
    let points = grid.points();
    problem.loaded.problem.path.eval_grid(points, scratch);
    CoppSamples {
        q: DMatrix::from_column_slice(n, points.len(), &scratch.q),
        dq: DMatrix::from_column_slice(n, points.len(), &scratch.dq),
        ddq: DMatrix::from_column_slice(n, points.len(), &scratch.ddq),
    }
}

/// Traversal time `T = sum_i 2 (s_(i+1) - s_i) / (sqrt(x_i) + sqrt(x_(i+1)))` (s) of a profile of
/// squared path speeds `x` (length N + 1) on the gridpoints `s` (length N + 1).
pub fn duration(s: &[Real], x: &[Real]) -> Real {
    s.windows(2)
        .zip(x.windows(2))
        .map(|(s, x)| 2.0 * (s[1] - s[0]) / (x[0].max(0.0).sqrt() + x[1].max(0.0).sqrt()))
        .sum()
}

/// Largest `|x_a - x_b| / max(x_b)` over the gridpoints (profiles of equal length), and where.
pub fn max_profile_difference(x_a: &[Real], x_b: &[Real]) -> (Real, usize) {
    let scale = x_b
        .iter()
        .copied()
        .fold(0.0, Real::max)
        .max(Real::MIN_POSITIVE);
    x_a.iter()
        .zip(x_b)
        .enumerate()
        .map(|(i, (a, b))| ((a - b).abs() / scale, i))
        .fold((0.0, 0), |best, d| if d.0 > best.0 { d } else { best })
}

/// Largest normalized excess of a profile over the discretized limits, per kind:
/// `max (value - upper) / upper` and `(lower - value) / |lower|` over joints and rows, where the
/// rows are those both planners impose (toppra's scheme): joint velocity `q'_i sqrt(x_i)` at every
/// gridpoint, and joint acceleration `q'_i u_i + q''_i x_i` at `s_i` and
/// `q'_(i+1) u_i + q''_(i+1) x_(i+1)` at `s_(i+1)` for each stage, with
/// `u_i = (x_(i+1) - x_i) / (2 (s_(i+1) - s_i))`. Zero means a limit is reached exactly,
/// positive means it is exceeded by that fraction, negative means every row has slack.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Excess {
    /// Joint velocity rows (fraction of the limit).
    pub velocity: Real,
    /// Joint acceleration rows, both ends of every stage (fraction of the limit).
    pub acceleration: Real,
}

/// Computes [`Excess`] of the profile `x` (length N + 1) on the gridpoints `s` with the samples `m`.
pub fn max_excess(problem: &VaProblem, s: &[Real], m: &CoppSamples, x: &[Real]) -> Excess {
    let excess = |v: Real, lo: Real, hi: Real| ((v - hi) / hi).max((lo - v) / lo.abs());
    let dof = problem.dof();
    let mut out = Excess {
        velocity: Real::NEG_INFINITY,
        acceleration: Real::NEG_INFINITY,
    };
    for (i, &xi) in x.iter().enumerate() {
        let sd = xi.max(0.0).sqrt();
        for j in 0..dof {
            let v = m.dq[(j, i)] * sd;
            out.velocity = out
                .velocity
                .max(excess(v, problem.vel_lower[j], problem.vel_upper[j]));
        }
    }
    for i in 0..x.len().saturating_sub(1) {
        let u = (x[i + 1] - x[i]) / (2.0 * (s[i + 1] - s[i]));
        for k in [i, i + 1] {
            for j in 0..dof {
                let a = m.dq[(j, k)] * u + m.ddq[(j, k)] * x[k];
                out.acceleration =
                    out.acceleration
                        .max(excess(a, problem.acc_lower[j], problem.acc_upper[j]));
            }
        }
    }
    out
}
