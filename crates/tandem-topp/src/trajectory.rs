//! Profile -> trajectory: a time parameterization `s(t)` of a planner's [`Profile`], evaluated
//! at any time into joint positions, velocities, accelerations and torques.
//!
//! # The two parameterizations
//!
//! * [`Parameterization::ConstantAcceleration`] (default): in stage i, for `tau = t - t_i`,
//!   `sdot = sdot_i + u_i tau` and `s = s_i + sdot_i tau + u_i tau^2 / 2`, with
//!   `u_i = (x_(i+1) - x_i) / (2 Delta_i)` and stage duration `2 Delta_i / (sdot_i +
//!   sdot_(i+1))`. This is exactly the discretized problem: at every gridpoint the state
//!   `(s_i, x_i, u_i)` is the one the planner made feasible, and the total duration is the
//!   problem files' formula `T = sum_i 2 Delta_i / (sdot_i + sdot_(i+1))` (=
//!   [`Profile::duration`]). `s` and `sdot` are continuous; `sddot` jumps at the gridpoints (so
//!   do `qddot` and `tau`).
//! * [`Parameterization::Smooth`]: the profile's phase-plane curve `x(s)` (piecewise linear)
//!   with each corner at an interior gridpoint rounded by a parabola on `[s_i - w_i, s_i + w_i]`,
//!   `w_i = SMOOTHING * min(Delta_(i-1), Delta_i)` ([`SMOOTHING`] = 1/2: on a uniform grid the
//!   path acceleration is then the piecewise-linear interpolation of the `u_i` between stage
//!   midpoints). The path acceleration `sddot = u(s)` is continuous and
//!   always between the two neighbouring stages' `u` (no overshoot), so `s(t)` is C2 and the
//!   jerk is bounded; `q(t)` stays on the path and is C2 where the path is. The motion is solved
//!   exactly: on a rounded corner `sddot = u_0 + k (s - s_a)`, whose solution is a cosh/cos
//!   curve in time. Outside the rounded corners it is the constant-acceleration motion itself.
//!   Corners at gridpoints with `x_i = 0` (stops, e.g. at path corners; `x_i <=`
//!   [`STOP_TOLERANCE`] `* max x` counts as zero) are not rounded: there `sddot` may still jump. Because `x` rises (falls) by `(u_i - u_(i-1)) w_i / 2` at a rounded
//!   gridpoint, the limits the planner guaranteed there can be exceeded by an amount of order
//!   `Delta`, and the duration differs from the formula by a little (both shrink as the grid is
//!   refined; the checker measures them).
//!
//! A global C2 cubic spline of `s(t)` through the gridpoint times (what toppra's
//! `ParametrizeSpline` does in joint space) was tried and rejected: at bang-bang switching
//! points it rings and exceeded the Panda's acceleration limits by about 10 % at N = 100, 1000
//! and 10000 alike. (A cubic Hermite through `(t_i, s_i, sdot_i)` is no alternative: since
//! `s_(i+1) - s_i = (t_(i+1) - t_i) (sdot_i + sdot_(i+1)) / 2`, it is the constant-acceleration
//! quadratic itself.)
//!
//! # Evaluation
//!
//! [`Trajectory::eval`] fills a [`TrajectoryState`] (made once by [`Trajectory::new_state`]; no
//! allocation per call) with `s`, `sdot`, `sddot`, `q = q(s)`, `qdot = q' sdot`,
//! `qddot = q' sddot + q'' sdot^2` and, when the problem has a model, the drive torque
//! `tau = rnea(q, qdot, qddot)` (+ the model's friction torques when
//! [`TrajectoryOptions::friction`] is set). Times outside `[0, T]` are clamped to it: the state
//! is the one at the nearest end (speeds and accelerations are not set to zero). At a
//! gridpoint time, `eval` gives the limit from the right (the stage that starts there; at `T` the
//! last stage) and [`Trajectory::eval_left`] the limit from the left.
//!
//! A `Trajectory` is also a [`Path`] whose parameter is time: `q(t)` on `[0, T]` with
//! `qdot` and `qddot` as its derivatives, and breakpoints where `qddot` may jump (see the
//! `impl Path for Trajectory`). So a planned motion can be the path of another problem.

use crate::Real;
use crate::error::{Result, ToppError};
use crate::problem::Problem;
use crate::profile::Profile;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::sync::Arc;
use tandem_model::{Data, Model, rnea};
use tandem_path::Path;

/// Largest relative mismatch between a profile's `u_i` and `(x_(i+1) - x_i) / (2 Delta_i)`
/// accepted by [`Trajectory::new`] (relative to `1 + |u_i| + max(x_i, x_(i+1)) / Delta_i`).
pub const PROFILE_TOLERANCE: Real = 1e-6;

/// Largest number of samples [`Trajectory::sample`] produces (bounds memory: each sample holds
/// `4 + 4 dof` numbers).
pub const MAX_SAMPLES: usize = 10_000_000;

/// [`Parameterization::Smooth`]: half-width of the rounded corner at a gridpoint as a fraction
/// of the shorter neighbouring stage (at most 1/2, so that corners do not overlap).
pub const SMOOTHING: Real = 0.5;

/// [`Parameterization::Smooth`]: a gridpoint with `x_i <= STOP_TOLERANCE * max x` is a stop
/// (its corner is not rounded; planners leave such numerical zeros where the path speed dips
/// to zero).
pub const STOP_TOLERANCE: Real = 1e-12;

/// How `s(t)` is interpolated between the gridpoints (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Parameterization {
    /// Constant path acceleration `u_i` per stage: exact for the discretized problem.
    #[default]
    ConstantAcceleration,
    /// Rounded phase-plane corners: continuous path acceleration (C2 `s(t)`).
    Smooth,
}

impl Parameterization {
    /// `"constant_acceleration"` or `"smooth"`.
    pub fn name(self) -> &'static str {
        match self {
            Parameterization::ConstantAcceleration => "constant_acceleration",
            Parameterization::Smooth => "smooth",
        }
    }
}

/// Options of [`Trajectory::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectoryOptions {
    /// The interpolation of `s(t)`. Default [`Parameterization::ConstantAcceleration`].
    pub parameterization: Parameterization,
    /// Add the model's friction torques (`Model::friction_torques` at `qdot`) to `tau`. Set it
    /// like the problem's torque constraint ([`crate::constraints::TorqueOptions::friction`];
    /// `crate::checker::Limits::torque_friction` reads it). Default true (that option's
    /// default).
    pub friction: bool,
}

impl Default for TrajectoryOptions {
    fn default() -> Self {
        Self {
            parameterization: Parameterization::ConstantAcceleration,
            friction: true,
        }
    }
}

impl TrajectoryOptions {
    /// Default options with the given parameterization.
    pub fn with(parameterization: Parameterization) -> Self {
        Self {
            parameterization,
            ..Self::default()
        }
    }
}

/// The path state at one time: `s(t)` and its time derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathState {
    /// Time (s), after clamping.
    pub t: Real,
    /// Path parameter.
    pub s: Real,
    /// `sdot = ds/dt` (1/s).
    pub sdot: Real,
    /// `sddot = d^2s/dt^2` (1/s^2).
    pub sddot: Real,
    /// The stage (0..N) that contains the state.
    pub stage: usize,
}

/// Everything [`Trajectory::eval`] writes, with the buffers it needs (create it with
/// [`Trajectory::new_state`]; vectors have the path's dof, `tau` is empty without a model).
#[derive(Clone, Debug)]
pub struct TrajectoryState {
    /// Time (s), after clamping to `[0, T]`.
    pub t: Real,
    /// Path parameter.
    pub s: Real,
    /// `sdot` (1/s).
    pub sdot: Real,
    /// `sddot` (1/s^2).
    pub sddot: Real,
    /// The stage that contains the state.
    pub stage: usize,
    /// Joint positions `q(s)` (rad or m).
    pub q: Vec<Real>,
    /// `q'(s)` (rad or m per unit of s).
    pub dq: Vec<Real>,
    /// `q''(s)`.
    pub ddq: Vec<Real>,
    /// Joint velocities `q' sdot` (rad/s or m/s).
    pub qdot: Vec<Real>,
    /// Joint accelerations `q' sddot + q'' sdot^2` (rad/s^2 or m/s^2).
    pub qddot: Vec<Real>,
    /// Drive torques (N m or N; length dof with a model, else empty; also empty for a state
    /// from [`Trajectory::new_state_without_torques`]).
    pub tau: Vec<Real>,
    piece: usize,
    data: Option<Data>,
    friction: Vec<Real>,
}

/// One piece of `s(t)` on `[t0, t1]`: with `z = s - s0`, `zddot = u0 + k z`, `z(0) = 0`,
/// `zdot(0) = v0`. Constant acceleration has `k = 0`; a rounded corner has `k != 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Piece {
    t0: Real,
    t1: Real,
    s0: Real,
    s1: Real,
    v0: Real,
    v1: Real,
    u0: Real,
    k: Real,
    /// The stage that contains `s0`.
    stage: usize,
}

/// `(C, S, C2)` with `C = cosh(sqrt(k) tau)`, `S = sinh(sqrt(k) tau) / sqrt(k)`,
/// `C2 = (C - 1) / k` (cos / sin for `k < 0`; the limits `1, tau, tau^2 / 2` for `k = 0`), by
/// their power series when `|k| tau^2` is small.
fn oscillator(k: Real, tau: Real) -> (Real, Real, Real) {
    let x = k * tau * tau;
    if x.abs() < 0.1 {
        // Terms x^n / (2n)!, x^n / (2n+1)!, x^n / (2n+2)! up to n = 9 (x^9 / 18! < 1e-25).
        let (mut c, mut s, mut c2) = (1.0, 1.0, 0.5);
        let (mut tc, mut ts, mut tc2) = (1.0, 1.0, 0.5);
        for n in 1..10 {
            let m = (2 * n) as Real;
            tc *= x / ((m - 1.0) * m);
            ts *= x / (m * (m + 1.0));
            tc2 *= x / ((m + 1.0) * (m + 2.0));
            c += tc;
            s += ts;
            c2 += tc2;
        }
        (c, s * tau, c2 * tau * tau)
    } else if k > 0.0 {
        // (cosh y - 1) = 2 sinh^2(y / 2), free of cancellation.
        let r = k.sqrt();
        let h = (0.5 * r * tau).sinh() / r;
        ((r * tau).cosh(), (r * tau).sinh() / r, 2.0 * h * h)
    } else {
        let w = (-k).sqrt();
        let h = (0.5 * w * tau).sin() / w;
        ((w * tau).cos(), (w * tau).sin() / w, 2.0 * h * h)
    }
}

impl Piece {
    /// `(s, sdot, sddot)` at local time `tau` (clamped to the piece).
    #[inline]
    fn at(&self, tau: Real) -> (Real, Real, Real) {
        let h = self.t1 - self.t0;
        if tau <= 0.0 {
            return (self.s0, self.v0, self.u0);
        }
        if tau >= h {
            return (self.s1, self.v1, self.u0 + self.k * (self.s1 - self.s0));
        }
        let (c, s, c2) = oscillator(self.k, tau);
        let z = self.v0 * s + self.u0 * c2;
        let zd = self.v0 * c + self.u0 * s;
        (
            (self.s0 + z).clamp(self.s0, self.s1),
            zd,
            self.u0 + self.k * z,
        )
    }
}

/// The first time at which the speed `zdot = v0 C + u0 S` of `zddot = u0 + k z`, `zdot(0) = v0
/// > 0`, reaches zero (infinite if never): up to it `z` increases.
fn turning_time(v0: Real, u0: Real, k: Real) -> Real {
    if k < 0.0 {
        let w = (-k).sqrt();
        (v0 * w).atan2(-u0) / w
    } else if k > 0.0 {
        let r = k.sqrt();
        let q = -v0 * r / u0;
        if u0 < 0.0 && q < 1.0 {
            q.atanh() / r
        } else {
            Real::INFINITY
        }
    } else if u0 < 0.0 {
        -v0 / u0
    } else {
        Real::INFINITY
    }
}

/// The local time at which a piece starting at speed `v0 > 0` with `zddot = u0 + k z` has moved
/// by `len`, given a lower bound `vmin > 0` of its speed on the way (`v1`: the speed there, for
/// the first guess). Newton's method inside a bracket on which `z` increases
/// (`[0, min(len / vmin, turning time)]`), bisection when a step leaves it or the motion
/// overflows. `None` when the bracket is empty or not finite.
fn time_to_travel(v0: Real, v1: Real, vmin: Real, u0: Real, k: Real, len: Real) -> Option<Real> {
    if len <= 0.0 {
        return Some(0.0);
    }
    let (mut lo, mut hi) = (0.0, (len / vmin).min(turning_time(v0, u0, k)));
    if !(hi.is_finite() && hi > 0.0) {
        return None;
    }
    let mut tau = (2.0 * len / (v0 + v1)).max(lo).min(hi);
    for _ in 0..200 {
        let (c, s, c2) = oscillator(k, tau);
        let f = v0 * s + u0 * c2 - len;
        let fd = v0 * c + u0 * s;
        // z increases on the bracket: f < 0 is too early; f >= 0 (or an overflow) too late.
        if f < 0.0 {
            lo = tau;
        } else {
            hi = tau;
        }
        let mut next = tau - f / fd;
        if !(next > lo && next < hi && next.is_finite()) {
            next = 0.5 * (lo + hi);
        }
        if (next - tau).abs() <= 4.0 * Real::EPSILON * tau || hi - lo <= 4.0 * Real::EPSILON * hi {
            return Some(next);
        }
        tau = next;
    }
    Some(tau)
}

/// The smallest value on `[0, len]` of `x(z) = x0 + 2 u0 z + k z^2` (the squared speed along a
/// piece) whose end value is `x1`.
fn min_on_piece(x0: Real, x1: Real, u0: Real, k: Real, len: Real) -> Real {
    let mut m = x0.min(x1);
    if k > 0.0 {
        let z = -u0 / k;
        if z > 0.0 && z < len {
            m = m.min(x0 + u0 * z);
        }
    }
    m
}

/// A time parameterization of a path from a planner's profile (see the module docs).
#[derive(Clone)]
pub struct Trajectory {
    parameterization: Parameterization,
    friction: bool,
    path: Arc<dyn Path>,
    model: Option<Arc<Model>>,
    joint_names: Vec<String>,
    grid: Vec<Real>,
    times: Vec<Real>,
    profile_sdot: Vec<Real>,
    knot_sdot: Vec<Real>,
    pieces: Vec<Piece>,
}

fn bad(what: String, value: Real, reason: impl Into<String>) -> ToppError {
    ToppError::BadValue {
        what,
        value,
        reason: reason.into(),
    }
}

/// Checks the profile against the problem; returns `sdot_i` and `u_i` recomputed from `x`.
fn check_profile(problem: &Problem, profile: &Profile) -> Result<(Vec<Real>, Vec<Real>)> {
    let np = profile.grid.len();
    if np < 2 {
        return Err(ToppError::Dimension {
            what: "profile.grid".into(),
            expected: 2,
            got: np,
        });
    }
    let n = np - 1;
    if profile.x.len() != np {
        return Err(ToppError::Dimension {
            what: "profile.x".into(),
            expected: np,
            got: profile.x.len(),
        });
    }
    if profile.u.len() != n {
        return Err(ToppError::Dimension {
            what: "profile.u".into(),
            expected: n,
            got: profile.u.len(),
        });
    }
    if problem.joint_names.len() != problem.dof() {
        return Err(ToppError::Dimension {
            what: "problem.joint_names".into(),
            expected: problem.dof(),
            got: problem.joint_names.len(),
        });
    }
    if let Some(m) = &problem.model
        && m.dof() != problem.dof()
    {
        return Err(ToppError::Dimension {
            what: format!("model '{}' joints", m.name()),
            expected: problem.dof(),
            got: m.dof(),
        });
    }
    let (a, b) = problem.path.domain();
    let dom_tol = 1e-12 * (b - a).abs().max(1.0);
    for (i, &s) in profile.grid.iter().enumerate() {
        if !s.is_finite() || s < a - dom_tol || s > b + dom_tol {
            return Err(bad(
                format!("profile.grid[{i}]"),
                s,
                format!("must lie in the path's domain [{a}, {b}]"),
            ));
        }
        if i > 0 && s <= profile.grid[i - 1] {
            return Err(bad(
                format!("profile.grid[{i}]"),
                s,
                format!(
                    "gridpoints must increase (profile.grid[{}] = {})",
                    i - 1,
                    profile.grid[i - 1]
                ),
            ));
        }
    }
    let x_scale = profile
        .x
        .iter()
        .filter(|x| x.is_finite())
        .fold(1.0, |m: Real, x| m.max(x.abs()));
    for (i, &x) in profile.x.iter().enumerate() {
        if !x.is_finite() || x < -1e-12 * x_scale {
            return Err(bad(
                format!("profile.x[{i}]"),
                x,
                "x = sdot^2 must be finite and non-negative",
            ));
        }
    }
    let sd: Vec<Real> = profile.x.iter().map(|x| x.max(0.0).sqrt()).collect();
    let mut u = Vec::with_capacity(n);
    for i in 0..n {
        let delta = profile.grid[i + 1] - profile.grid[i];
        if sd[i] + sd[i + 1] <= 0.0 {
            return Err(bad(
                format!("profile.x[{i}..={}]", i + 1),
                0.0,
                format!(
                    "the path speed is zero at both ends of stage {i} (s in [{}, {}]): it would take forever",
                    profile.grid[i],
                    profile.grid[i + 1]
                ),
            ));
        }
        let ui = (profile.x[i + 1].max(0.0) - profile.x[i].max(0.0)) / (2.0 * delta);
        let tol = PROFILE_TOLERANCE
            * (1.0 + profile.u[i].abs() + profile.x[i].max(profile.x[i + 1]) / delta);
        if !profile.u[i].is_finite() || (profile.u[i] - ui).abs() > tol {
            return Err(bad(
                format!("profile.u[{i}]"),
                profile.u[i],
                format!(
                    "disagrees with the path speeds: (x[{}] - x[{i}]) / (2 Delta) = {ui}",
                    i + 1
                ),
            ));
        }
        u.push(ui);
    }
    Ok((sd, u))
}

/// The constant-acceleration pieces (one per stage) and the gridpoint times.
fn constant_acceleration_pieces(grid: &[Real], sd: &[Real], u: &[Real]) -> (Vec<Piece>, Vec<Real>) {
    let n = u.len();
    let mut times = Vec::with_capacity(n + 1);
    times.push(0.0);
    let mut pieces = Vec::with_capacity(n);
    for i in 0..n {
        let t1 = times[i] + 2.0 * (grid[i + 1] - grid[i]) / (sd[i] + sd[i + 1]);
        pieces.push(Piece {
            t0: times[i],
            t1,
            s0: grid[i],
            s1: grid[i + 1],
            v0: sd[i],
            v1: sd[i + 1],
            u0: u[i],
            k: 0.0,
            stage: i,
        });
        times.push(t1);
    }
    (pieces, times)
}

/// One piece of the smooth motion from `(s0, x0)` to `(s1, x1)` with `sddot = u0 + k (s - s0)`
/// starting at time `t0`; returns it with its end time.
#[allow(clippy::too_many_arguments)]
fn timed_piece(
    t0: Real,
    s0: Real,
    x0: Real,
    s1: Real,
    x1: Real,
    u0: Real,
    k: Real,
    stage: usize,
) -> Option<Piece> {
    let (v0, v1) = (x0.max(0.0).sqrt(), x1.max(0.0).sqrt());
    let dt = if k == 0.0 {
        2.0 * (s1 - s0) / (v0 + v1)
    } else {
        let vmin = min_on_piece(x0, x1, u0, k, s1 - s0).max(0.0).sqrt();
        time_to_travel(v0, v1, vmin, u0, k, s1 - s0)?
    };
    let t1 = t0 + dt;
    (t1.is_finite() && t1 >= t0).then_some(Piece {
        t0,
        t1,
        s0,
        s1,
        v0,
        v1,
        u0,
        k,
        stage,
    })
}

fn corner_failure(gridpoint: usize) -> ToppError {
    ToppError::Unsupported(format!(
        "the smooth parameterization cannot time the rounded corner at gridpoint {gridpoint}; use the constant-acceleration parameterization"
    ))
}

/// The smooth pieces: constant-acceleration stretches and rounded corners (see the module
/// docs), the gridpoint times and the speeds there.
fn smooth_pieces(
    grid: &[Real],
    x: &[Real],
    u: &[Real],
    smoothing: Real,
) -> Result<(Vec<Piece>, Vec<Real>, Vec<Real>)> {
    let n = u.len();
    let delta = |i: usize| grid[i + 1] - grid[i];
    let x_max = x.iter().fold(0.0, |m: Real, v| m.max(*v));
    // Half-widths of the rounded corners at the gridpoints (0: not rounded).
    let w: Vec<Real> = (0..=n)
        .map(|i| {
            if i == 0 || i == n || x[i] <= STOP_TOLERANCE * x_max || u[i] == u[i - 1] {
                0.0
            } else {
                smoothing * delta(i - 1).min(delta(i))
            }
        })
        .collect();
    let mut pieces: Vec<Piece> = Vec::with_capacity(2 * n);
    let mut times = vec![0.0; n + 1];
    let mut knot_sdot: Vec<Real> = x.iter().map(|x| x.max(0.0).sqrt()).collect();
    // Phase-plane state at the start of the next piece.
    let (mut s_cur, mut x_cur, mut t_cur) = (grid[0], x[0].max(0.0), 0.0);
    for i in 0..n {
        // Constant acceleration u_i from the end of the corner at gridpoint i to the start of
        // the corner at gridpoint i + 1 (the stage's own line x_(i+1) - 2 u_i (s_(i+1) - s)).
        let b = grid[i + 1] - w[i + 1];
        if b > s_cur + 1e-12 * delta(i) {
            let xb = if w[i + 1] == 0.0 {
                x[i + 1]
            } else {
                x[i + 1] - 2.0 * u[i] * w[i + 1]
            };
            let p = timed_piece(t_cur, s_cur, x_cur, b, xb, u[i], 0.0, i)
                .ok_or_else(|| corner_failure(i + 1))?;
            t_cur = p.t1;
            pieces.push(p);
            s_cur = b;
            x_cur = xb;
        }
        if w[i + 1] == 0.0 {
            times[i + 1] = t_cur;
            continue;
        }
        // The rounded corner at gridpoint i + 1: sddot = u_i + k (s - corner start).
        let (g, l) = (grid[i + 1], s_cur);
        let r = g + w[i + 1];
        let xr = x[i + 1] + 2.0 * u[i + 1] * w[i + 1];
        let k = (u[i + 1] - u[i]) / (r - l);
        let xg = x[i + 1] + 0.5 * (u[i + 1] - u[i]) * w[i + 1];
        knot_sdot[i + 1] = xg.max(0.0).sqrt();
        let to_gridpoint =
            timed_piece(t_cur, l, x_cur, g, xg, u[i], k, i).ok_or_else(|| corner_failure(i + 1))?;
        times[i + 1] = to_gridpoint.t1;
        let p =
            timed_piece(t_cur, l, x_cur, r, xr, u[i], k, i).ok_or_else(|| corner_failure(i + 1))?;
        if p.t1 < times[i + 1] {
            return Err(corner_failure(i + 1));
        }
        t_cur = p.t1;
        pieces.push(p);
        s_cur = r;
        x_cur = xr;
    }
    times[n] = t_cur;
    Ok((pieces, times, knot_sdot))
}

impl Trajectory {
    /// The trajectory of `profile` (a solution of `problem`).
    ///
    /// Errors: a profile whose lengths disagree (`grid` N + 1, `x` N + 1, `u` N), non-finite or
    /// negative `x`, a grid that does not increase or leaves the path's domain, a `u_i` that
    /// disagrees with the `x` values beyond [`PROFILE_TOLERANCE`], a stage with zero speed at
    /// both ends (it would take forever), and (smooth only) a rounded corner that cannot be
    /// timed numerically.
    pub fn new(problem: &Problem, profile: &Profile, options: &TrajectoryOptions) -> Result<Self> {
        let (sd, u) = check_profile(problem, profile)?;
        let (pieces, times, knot_sdot) = match options.parameterization {
            Parameterization::ConstantAcceleration => {
                let (p, t) = constant_acceleration_pieces(&profile.grid, &sd, &u);
                (p, t, sd.clone())
            }
            Parameterization::Smooth => {
                let x: Vec<Real> = profile.x.iter().map(|x| x.max(0.0)).collect();
                smooth_pieces(&profile.grid, &x, &u, SMOOTHING)?
            }
        };
        Ok(Self {
            parameterization: options.parameterization,
            friction: options.friction,
            path: problem.path.clone(),
            model: problem.model.clone(),
            joint_names: problem.joint_names.clone(),
            grid: profile.grid.clone(),
            times,
            profile_sdot: sd,
            knot_sdot,
            pieces,
        })
    }

    /// The parameterization.
    pub fn parameterization(&self) -> Parameterization {
        self.parameterization
    }

    /// Whether `tau` includes the model's friction torques.
    pub fn includes_friction(&self) -> bool {
        self.friction
    }

    /// Total duration (s): `T = sum_i 2 Delta_i / (sdot_i + sdot_(i+1))` for constant
    /// acceleration; the time of the rounded-corner motion for [`Parameterization::Smooth`].
    pub fn duration(&self) -> Real {
        self.times[self.times.len() - 1]
    }

    /// Number of stages N.
    pub fn stages(&self) -> usize {
        self.grid.len() - 1
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.path.dof()
    }

    /// Joint names (length dof).
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// The path.
    pub fn path(&self) -> &Arc<dyn Path> {
        &self.path
    }

    /// The model used for `tau`, if any.
    pub fn model(&self) -> Option<&Arc<Model>> {
        self.model.as_ref()
    }

    /// Gridpoints `s_0 < ... < s_N` (length N + 1).
    pub fn grid(&self) -> &[Real] {
        &self.grid
    }

    /// The times at which `s = s_i` (s, length N + 1, from 0 to T).
    pub fn gridpoint_times(&self) -> &[Real] {
        &self.times
    }

    /// The times where the pieces of `s(t)` meet (s, increasing, from 0 to T): the gridpoint
    /// times for constant acceleration (`sddot` jumps there), the ends of the rounded corners
    /// and the unrounded gridpoints for the smooth one (the jerk jumps there).
    pub fn piece_times(&self) -> Vec<Real> {
        let mut t: Vec<Real> = self.pieces.iter().map(|p| p.t0).collect();
        t.push(self.duration());
        t
    }

    /// The profile's path speeds `sdot_i = sqrt(x_i)` at the gridpoints (1/s, length N + 1).
    pub fn profile_sdot(&self) -> &[Real] {
        &self.profile_sdot
    }

    /// The trajectory's path speeds at the gridpoints (1/s, length N + 1): the profile's for
    /// constant acceleration, those of the rounded corners for the smooth one.
    pub fn knot_sdot(&self) -> &[Real] {
        &self.knot_sdot
    }

    /// The piece used at time `t`: from the right (`left = false`: the piece that starts at
    /// `t`, the last at `T`) or from the left. `hint` is tried first.
    fn locate(&self, t: Real, left: bool, hint: usize) -> usize {
        let p = &self.pieces;
        let n = p.len();
        let fits = |i: usize| {
            if left {
                (p[i].t0 < t || i == 0) && t <= p[i].t1
            } else {
                p[i].t0 <= t && (t < p[i].t1 || i == n - 1)
            }
        };
        if hint < n && fits(hint) {
            return hint;
        }
        if hint + 1 < n && fits(hint + 1) {
            return hint + 1;
        }
        let k = if left {
            p.partition_point(|q| q.t1 < t)
        } else {
            p.partition_point(|q| q.t0 <= t).saturating_sub(1)
        };
        k.min(n - 1)
    }

    fn clamp_time(&self, t: Real) -> Result<Real> {
        if t.is_nan() {
            return Err(bad("t".into(), t, "time must be a number"));
        }
        Ok(t.clamp(0.0, self.duration()))
    }

    fn state_of_piece(&self, i: usize, t: Real) -> PathState {
        let p = &self.pieces[i];
        let t = t.clamp(p.t0, p.t1);
        let (s, sdot, sddot) = p.at(t - p.t0);
        let stage = if p.stage + 1 < self.grid.len() - 1 && s > self.grid[p.stage + 1] {
            p.stage + 1
        } else {
            p.stage
        };
        PathState {
            t,
            s,
            sdot,
            sddot,
            stage,
        }
    }

    /// The path state at time `t` (clamped to `[0, T]`; limit from the right at gridpoint
    /// times). Errors on NaN.
    pub fn path_state(&self, t: Real) -> Result<PathState> {
        let t = self.clamp_time(t)?;
        Ok(self.state_of_piece(self.locate(t, false, 0), t))
    }

    /// Fresh buffers for [`Trajectory::eval`].
    pub fn new_state(&self) -> TrajectoryState {
        self.state_with(self.model.is_some())
    }

    /// Buffers for [`Trajectory::eval`] that skip the torques (`tau` stays empty): cheaper when
    /// only the motion is needed, as in the checker, which computes torques itself.
    pub fn new_state_without_torques(&self) -> TrajectoryState {
        self.state_with(false)
    }

    fn state_with(&self, torques: bool) -> TrajectoryState {
        let n = self.dof();
        TrajectoryState {
            t: 0.0,
            s: self.grid[0],
            sdot: self.knot_sdot[0],
            sddot: 0.0,
            stage: 0,
            q: vec![0.0; n],
            dq: vec![0.0; n],
            ddq: vec![0.0; n],
            qdot: vec![0.0; n],
            qddot: vec![0.0; n],
            tau: if torques { vec![0.0; n] } else { Vec::new() },
            piece: 0,
            data: self
                .model
                .as_ref()
                .filter(|_| torques)
                .map(|m| m.create_data()),
            friction: vec![0.0; n],
        }
    }

    /// Evaluates everything at time `t` (clamped to `[0, T]`; at a gridpoint time the limit
    /// from the right) into `state`. No allocation. Errors on NaN `t`, a state from another
    /// trajectory (wrong lengths) or a path the model cannot evaluate.
    pub fn eval(&self, t: Real, state: &mut TrajectoryState) -> Result<()> {
        let t = self.clamp_time(t)?;
        let i = self.locate(t, false, state.piece);
        self.fill(i, t, false, state)
    }

    /// Like [`Trajectory::eval`] with the limit from the left at gridpoint times (the stage that
    /// ends there; at `t = 0` the first stage).
    pub fn eval_left(&self, t: Real, state: &mut TrajectoryState) -> Result<()> {
        let t = self.clamp_time(t)?;
        let i = self.locate(t, true, state.piece);
        self.fill(i, t, true, state)
    }

    /// Evaluates stage `stage` (below [`Trajectory::stages`]; larger values mean the last) at
    /// time `t` clamped to the stage's time interval: at its first gridpoint the limit from the
    /// right, at its last the limit from the left.
    pub fn eval_in_stage(&self, stage: usize, t: Real, state: &mut TrajectoryState) -> Result<()> {
        if t.is_nan() {
            return Err(bad("t".into(), t, "time must be a number"));
        }
        let i = stage.min(self.stages() - 1);
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        let t = t.clamp(t0, t1);
        let left = t >= t1;
        let hint = if self.parameterization == Parameterization::ConstantAcceleration {
            i
        } else {
            state.piece
        };
        let p = self.locate(t, left, hint);
        self.fill(p, t, left, state)
    }

    fn fill(&self, piece: usize, t: Real, left: bool, state: &mut TrajectoryState) -> Result<()> {
        let n = self.dof();
        if state.q.len() != n
            || state.dq.len() != n
            || state.ddq.len() != n
            || state.qdot.len() != n
            || state.qddot.len() != n
            || state.friction.len() != n
            || (state.data.is_some() && self.model.is_none())
        {
            return Err(ToppError::Dimension {
                what: "trajectory state (made by another trajectory?)".into(),
                expected: n,
                got: state.q.len(),
            });
        }
        let ps = self.state_of_piece(piece, t);
        state.t = ps.t;
        state.s = ps.s;
        state.sdot = ps.sdot;
        state.sddot = ps.sddot;
        state.stage = ps.stage;
        state.piece = piece;
        if left {
            self.path
                .eval_left(ps.s, &mut state.q, &mut state.dq, &mut state.ddq);
        } else {
            self.path
                .eval(ps.s, &mut state.q, &mut state.dq, &mut state.ddq);
        }
        let x = ps.sdot * ps.sdot;
        for j in 0..n {
            state.qdot[j] = state.dq[j] * ps.sdot;
            state.qddot[j] = state.dq[j] * ps.sddot + state.ddq[j] * x;
        }
        if let (Some(model), Some(data)) = (&self.model, state.data.as_mut()) {
            let tau = rnea(model, data, &state.q, &state.qdot, &state.qddot)?;
            state.tau.resize(n, 0.0);
            state.tau.copy_from_slice(tau);
            if self.friction {
                model.friction_torques(&state.qdot, &mut state.friction)?;
                for (t, f) in state.tau.iter_mut().zip(&state.friction) {
                    *t += f;
                }
            }
        }
        Ok(())
    }

    /// Samples at `t = 0, dt, 2 dt, ...` and at `T` (appended when the last multiple of `dt` is
    /// more than `1e-9 dt` short of `T`, else that multiple is replaced by `T`). `dt` (s) must be
    /// positive and give at most [`MAX_SAMPLES`] samples.
    pub fn sample(&self, dt: Real) -> Result<TrajectorySamples> {
        let times = uniform_times(self.duration(), dt, "dt")?;
        self.sample_at(&times)
    }

    /// Samples at the given times (each clamped to `[0, T]`; right limits at gridpoint times).
    pub fn sample_at(&self, times: &[Real]) -> Result<TrajectorySamples> {
        let n = self.dof();
        let m = times.len();
        let with_tau = self.model.is_some();
        let mut out = TrajectorySamples {
            joint_names: self.joint_names.clone(),
            dof: n,
            t: Vec::with_capacity(m),
            s: Vec::with_capacity(m),
            sdot: Vec::with_capacity(m),
            sddot: Vec::with_capacity(m),
            q: Vec::with_capacity(m * n),
            qdot: Vec::with_capacity(m * n),
            qddot: Vec::with_capacity(m * n),
            tau: Vec::with_capacity(if with_tau { m * n } else { 0 }),
        };
        let mut st = self.new_state();
        for (k, &t) in times.iter().enumerate() {
            if t.is_nan() {
                return Err(bad(format!("times[{k}]"), t, "time must be a number"));
            }
            self.eval(t, &mut st)?;
            out.t.push(st.t);
            out.s.push(st.s);
            out.sdot.push(st.sdot);
            out.sddot.push(st.sddot);
            out.q.extend_from_slice(&st.q);
            out.qdot.extend_from_slice(&st.qdot);
            out.qddot.extend_from_slice(&st.qddot);
            if with_tau {
                out.tau.extend_from_slice(&st.tau);
            }
        }
        Ok(out)
    }
}

/// Relative size (on `1 + max |sddot|` of the two sides) above which a jump of the path
/// acceleration where two pieces of `s(t)` meet makes that time a breakpoint of the trajectory
/// as a [`Path`] (the rounded corners of [`Parameterization::Smooth`] end at the next stage's
/// acceleration up to rounding).
pub const JUMP_TOLERANCE: Real = 1e-9;

impl Trajectory {
    /// The time at which `s(t)` reaches `s` (the first, if it rests there), by bisection
    /// inside the piece that contains it; `None` outside the grid or for NaN.
    fn time_at(&self, s: Real) -> Option<Real> {
        let first = self.pieces.first()?;
        if !(s >= first.s0 && s <= self.grid[self.grid.len() - 1]) {
            return None;
        }
        let k = self.pieces.partition_point(|p| p.s1 < s);
        let p = self.pieces.get(k)?;
        if s <= p.s0 {
            return Some(p.t0);
        }
        if s >= p.s1 {
            return Some(p.t1);
        }
        let (mut lo, mut hi) = (0.0, p.t1 - p.t0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if p.at(mid).0 < s {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(p.t0 + hi)
    }

    /// `q`, `qdot`, `qddot` at time `t` into the [`Path`] outputs (no allocation).
    fn eval_in_time(&self, t: Real, left: bool, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        let n = self.dof();
        if t.is_nan() {
            for v in q
                .iter_mut()
                .chain(dq.iter_mut())
                .chain(ddq.iter_mut())
                .take(3 * n)
            {
                *v = Real::NAN;
            }
            return;
        }
        let t = t.clamp(0.0, self.duration());
        let ps = self.state_of_piece(self.locate(t, left, 0), t);
        if left {
            self.path.eval_left(ps.s, q, dq, ddq);
        } else {
            self.path.eval(ps.s, q, dq, ddq);
        }
        let x = ps.sdot * ps.sdot;
        for j in 0..n {
            let (d1, d2) = (dq[j], ddq[j]);
            dq[j] = d1 * ps.sdot;
            ddq[j] = d1 * ps.sddot + d2 * x;
        }
    }
}

/// A trajectory is a joint path whose parameter is time: `q(t)` on `[0, T]` (s) with
/// derivatives `dq/dt = qdot` (rad/s or m/s) and `d^2q/dt^2 = qddot` (rad/s^2 or m/s^2), the
/// same values [`Trajectory::eval`] gives (no torques). So plans compose: a trajectory can be
/// the path of another problem (re-timed under other limits, stacked with another device's
/// motion, checked as a path). Times outside `[0, T]` are clamped; at a breakpoint `eval`
/// gives the limit from the right (at `T` from the left), `eval_left` the limit from the left.
///
/// Breakpoints: the times where the path acceleration `sddot` jumps (where two pieces of
/// `s(t)` meet with accelerations that differ by more than [`JUMP_TOLERANCE`]; for
/// [`Parameterization::ConstantAcceleration`] the gridpoint times between stages of different
/// `u`) and the times at which `s` reaches one of the path's breakpoints.
impl Path for Trajectory {
    fn dof(&self) -> usize {
        self.path.dof()
    }

    fn domain(&self) -> (Real, Real) {
        (0.0, self.duration())
    }

    fn eval(&self, t: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.eval_in_time(t, false, q, dq, ddq);
    }

    fn eval_left(&self, t: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.eval_in_time(t, true, q, dq, ddq);
    }

    fn breakpoints(&self) -> Vec<Real> {
        let mut out: Vec<Real> = self
            .pieces
            .windows(2)
            .filter(|w| {
                let left = w[0].u0 + w[0].k * (w[0].s1 - w[0].s0);
                let right = w[1].u0;
                (left - right).abs() > JUMP_TOLERANCE * (1.0 + left.abs().max(right.abs()))
            })
            .map(|w| w[1].t0)
            .collect();
        out.extend(
            self.path
                .breakpoints()
                .into_iter()
                .filter_map(|s| self.time_at(s)),
        );
        let end = self.duration();
        out.retain(|t| *t > 0.0 && *t < end);
        out.sort_by(Real::total_cmp);
        out.dedup();
        out
    }
}

/// `0, dt, 2 dt, ...` up to `duration`, ending exactly at `duration` (appended when the last
/// multiple is more than `1e-9 dt` short of it, else replacing that multiple). `what` names
/// `dt` in errors.
pub(crate) fn uniform_times(duration: Real, dt: Real, what: &str) -> Result<Vec<Real>> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(bad(
            what.into(),
            dt,
            "the time step must be positive and finite",
        ));
    }
    let steps = (duration / dt).floor();
    if !(steps.is_finite() && steps < MAX_SAMPLES as Real) {
        return Err(bad(
            what.into(),
            dt,
            format!(
                "gives {} samples over {duration} s; at most {MAX_SAMPLES}",
                steps + 1.0
            ),
        ));
    }
    let steps = steps as usize;
    let mut times: Vec<Real> = (0..=steps).map(|k| k as Real * dt).collect();
    if duration - steps as Real * dt > 1e-9 * dt {
        times.push(duration);
    } else if let Some(last) = times.last_mut() {
        *last = duration;
    }
    Ok(times)
}

/// A trajectory sampled in time: what the CLI writes as `trajectory.csv`. Per-joint columns are
/// row-major: sample `k`, joint `j` at index `k * dof + j`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrajectorySamples {
    /// Joint names (length dof), for column headers.
    pub joint_names: Vec<String>,
    /// Number of joints.
    pub dof: usize,
    /// Times (s).
    pub t: Vec<Real>,
    /// Path parameter.
    pub s: Vec<Real>,
    /// Path speed (1/s).
    pub sdot: Vec<Real>,
    /// Path acceleration (1/s^2).
    pub sddot: Vec<Real>,
    /// Joint positions (rad or m), `len * dof`.
    pub q: Vec<Real>,
    /// Joint velocities (rad/s or m/s), `len * dof`.
    pub qdot: Vec<Real>,
    /// Joint accelerations (rad/s^2 or m/s^2), `len * dof`.
    pub qddot: Vec<Real>,
    /// Drive torques (N m or N), `len * dof`; empty when the problem has no model.
    pub tau: Vec<Real>,
}

impl TrajectorySamples {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Whether torques were computed.
    pub fn has_tau(&self) -> bool {
        !self.tau.is_empty()
    }

    fn row(v: &[Real], k: usize, n: usize) -> &[Real] {
        &v[k * n..(k + 1) * n]
    }

    /// `q` of sample `k` (length dof). Panics if `k >= len()`.
    pub fn q(&self, k: usize) -> &[Real] {
        Self::row(&self.q, k, self.dof)
    }

    /// `qdot` of sample `k` (length dof). Panics if `k >= len()`.
    pub fn qdot(&self, k: usize) -> &[Real] {
        Self::row(&self.qdot, k, self.dof)
    }

    /// `qddot` of sample `k` (length dof). Panics if `k >= len()`.
    pub fn qddot(&self, k: usize) -> &[Real] {
        Self::row(&self.qddot, k, self.dof)
    }

    /// `tau` of sample `k` (length dof), if torques were computed. Panics if `k >= len()`.
    pub fn tau(&self, k: usize) -> Option<&[Real]> {
        self.has_tau().then(|| Self::row(&self.tau, k, self.dof))
    }

    /// Column names: `t, s, sdot, sddot`, then `q_<joint>`, `qdot_<joint>`, `qddot_<joint>` and
    /// (with torques) `tau_<joint>` for every joint in order.
    pub fn csv_header(&self) -> Vec<String> {
        let mut h: Vec<String> = ["t", "s", "sdot", "sddot"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let mut kinds = vec!["q", "qdot", "qddot"];
        if self.has_tau() {
            kinds.push("tau");
        }
        for k in kinds {
            h.extend(self.joint_names.iter().map(|j| format!("{k}_{j}")));
        }
        h
    }

    /// Writes the samples as CSV: the [`TrajectorySamples::csv_header`] line, then one line per
    /// sample; numbers in Rust's shortest round-trip form.
    pub fn write_csv<W: Write>(&self, w: &mut W) -> std::io::Result<()> {
        writeln!(w, "{}", self.csv_header().join(","))?;
        let n = self.dof;
        let mut line = String::new();
        for k in 0..self.len() {
            line.clear();
            use std::fmt::Write as _;
            let _ = write!(
                line,
                "{},{},{},{}",
                self.t[k], self.s[k], self.sdot[k], self.sddot[k]
            );
            let mut cols: Vec<&[Real]> = vec![self.q(k), self.qdot(k), self.qddot(k)];
            if let Some(t) = self.tau(k) {
                cols.push(t);
            }
            for c in cols {
                for v in c.iter().take(n) {
                    let _ = write!(line, ",{v}");
                }
            }
            writeln!(w, "{line}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A two-joint path with a jump of joint 0's `q''` at `s = 0.5` (C1, not C2), under
    /// velocity and acceleration limits, planned by RA on 40 stages.
    fn planned(parameterization: Parameterization) -> (Problem, Trajectory) {
        use crate::constraints::{JointAcceleration, JointVelocity};
        use crate::planners::{RaSettings, solve_ra};
        use tandem_path::PiecewisePolynomial;
        let path = PiecewisePolynomial::from_scipy(
            &[0.0, 0.5, 1.0],
            &[
                vec![[0.0, 1.0], [0.3, -2.0]],
                vec![[0.6, 0.0], [-1.0, 1.5]],
                vec![[1.0, -0.5], [1.6, 0.25]],
                vec![[0.0, 0.2], [0.65, 0.075]],
            ],
        )
        .unwrap();
        assert_eq!(path.breakpoints(), vec![0.5]);
        let names = vec!["a".to_string(), "b".to_string()];
        let problem = Problem::new(Arc::new(path))
            .with_constraint(Arc::new(JointVelocity::symmetric(
                names.clone(),
                &[1.0, 1.5],
            )))
            .with_constraint(Arc::new(JointAcceleration::symmetric(names, &[2.0, 3.0])));
        let grid = crate::Grid::uniform_with_breakpoints(problem.path.as_ref(), 40).unwrap();
        let outcome = solve_ra(&problem, &grid, &RaSettings::default())
            .unwrap()
            .outcome;
        let profile = outcome.profile().unwrap();
        let traj = Trajectory::new(
            &problem,
            profile,
            &TrajectoryOptions::with(parameterization),
        )
        .unwrap();
        (problem, traj)
    }

    fn path_at(p: &dyn Path, t: Real, left: bool) -> [Vec<Real>; 3] {
        let n = p.dof();
        let (mut q, mut d, mut dd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        if left {
            p.eval_left(t, &mut q, &mut d, &mut dd);
        } else {
            p.eval(t, &mut q, &mut d, &mut dd);
        }
        [q, d, dd]
    }

    #[test]
    fn a_trajectory_is_a_path_in_time_with_its_own_values() {
        for par in [
            Parameterization::ConstantAcceleration,
            Parameterization::Smooth,
        ] {
            let (_, traj) = planned(par);
            let path: &dyn Path = &traj;
            let end = traj.duration();
            assert_eq!(path.domain(), (0.0, end));
            assert_eq!(path.dof(), 2);
            let mut st = traj.new_state();
            // Uniform times, every gridpoint time and every piece junction, from both sides.
            let mut times: Vec<Real> = (0..=997).map(|k| end * k as Real / 997.0).collect();
            times.extend_from_slice(traj.gridpoint_times());
            times.extend(traj.piece_times());
            for &t in &times {
                traj.eval(t, &mut st).unwrap();
                assert_eq!(
                    path_at(path, t, false),
                    [st.q.clone(), st.qdot.clone(), st.qddot.clone()],
                    "{par:?} t = {t}"
                );
                traj.eval_left(t, &mut st).unwrap();
                assert_eq!(
                    path_at(path, t, true),
                    [st.q.clone(), st.qdot.clone(), st.qddot.clone()],
                    "{par:?} t = {t} (left)"
                );
            }
            // The samples agree too.
            let samples = traj.sample(end / 50.0).unwrap();
            for k in 0..samples.len() {
                let [q, qd, qdd] = path_at(path, samples.t[k], false);
                assert_eq!(
                    (&q[..], &qd[..], &qdd[..]),
                    (samples.q(k), samples.qdot(k), samples.qddot(k))
                );
            }
            // Clamped outside the domain, NaN in, NaN out.
            assert_eq!(path_at(path, end + 1.0, false), path_at(path, end, false));
            assert_eq!(path_at(path, -1.0, false), path_at(path, 0.0, false));
            assert!(
                path_at(path, Real::NAN, false)
                    .iter()
                    .flatten()
                    .all(|v| v.is_nan())
            );
        }
    }

    #[test]
    fn a_trajectory_path_has_the_derivatives_of_its_positions() {
        for par in [
            Parameterization::ConstantAcceleration,
            Parameterization::Smooth,
        ] {
            let (_, traj) = planned(par);
            let path: &dyn Path = &traj;
            let joints = traj.piece_times();
            let mut worst: [Real; 2] = [0.0; 2];
            // Central differences in the middle of every piece (qddot is smooth inside one).
            for w in joints.windows(2) {
                let t = 0.5 * (w[0] + w[1]);
                let h = 1e-5;
                assert!(w[1] - w[0] > 4.0 * h, "{par:?}: piece [{}, {}]", w[0], w[1]);
                let [_, d, dd] = path_at(path, t, false);
                let [qp, dp, _] = path_at(path, t + h, false);
                let [qm, dm, _] = path_at(path, t - h, false);
                for j in 0..2 {
                    let fd1 = (qp[j] - qm[j]) / (2.0 * h);
                    let fd2 = (dp[j] - dm[j]) / (2.0 * h);
                    worst[0] = worst[0].max((fd1 - d[j]).abs() / (1.0 + d[j].abs()));
                    worst[1] = worst[1].max((fd2 - dd[j]).abs() / (1.0 + dd[j].abs()));
                }
            }
            // Measured: 7.7e-11 and 4.0e-10 (constant acceleration), 4.7e-10 and 1.7e-9 (smooth).
            assert!(worst[0] < 1e-9 && worst[1] < 1e-8, "{par:?}: {worst:?}");
        }
    }

    #[test]
    fn a_trajectory_path_breaks_where_its_acceleration_jumps() {
        let (problem, traj) = planned(Parameterization::ConstantAcceleration);
        let bp = Path::breakpoints(&traj);
        let times = traj.gridpoint_times();
        // The time of the path's breakpoint s = 0.5 (gridpoint 20) is one.
        let k = traj.grid().iter().position(|&s| s == 0.5).unwrap();
        assert!(bp.contains(&times[k]), "{bp:?}");
        assert!(bp.windows(2).all(|w| w[0] < w[1]));
        assert!(bp.iter().all(|t| *t > 0.0 && *t < traj.duration()));
        // Every other one is a gridpoint time where the stage accelerations differ, and every
        // such gridpoint time is one.
        let profile = crate::planners::solve(
            &problem,
            &crate::Grid::from_points(traj.grid().to_vec()).unwrap(),
            crate::Method::Ra,
            &Default::default(),
        )
        .unwrap()
        .outcome;
        let u = &profile.profile().unwrap().u;
        for i in 1..traj.stages() {
            let jumps =
                (u[i] - u[i - 1]).abs() > JUMP_TOLERANCE * (1.0 + u[i].abs().max(u[i - 1].abs()));
            assert_eq!(bp.contains(&times[i]), jumps || i == k, "gridpoint {i}");
        }
        assert_eq!(
            bp.len(),
            (1..traj.stages())
                .filter(|&i| bp.contains(&times[i]))
                .count()
        );
        // Left and right limits differ there: q'' of joint 0 jumps at s = 0.5.
        let [_, _, right] = path_at(&traj, times[k], false);
        let [_, _, left] = path_at(&traj, times[k], true);
        assert_ne!(left[0], right[0]);
    }

    #[test]
    fn a_trajectory_can_be_planned_again_as_a_path() {
        // The time-optimal motion along a geometric path does not depend on how the path is
        // parameterized: planning the trajectory (the same geometry, parameterized by time)
        // under the same limits converges to the optimum of the original path. Its error is
        // first order in the grid spacing (measured: the gap halves with every doubling;
        // 8.4e-3 at 400 stages), as the time parameterization starts and ends at zero path
        // speed, where `q'(t)` vanishes.
        let (problem, traj) = planned(Parameterization::ConstantAcceleration);
        let mut again = problem.clone();
        again.path = Arc::new(traj.clone());
        let duration = |p: &Problem, stages: usize| {
            let grid = crate::Grid::uniform_with_breakpoints(p.path.as_ref(), stages).unwrap();
            let outcome = crate::planners::solve(p, &grid, crate::Method::Ra, &Default::default())
                .unwrap()
                .outcome;
            outcome.profile().unwrap().duration()
        };
        let mut last_gap = Real::INFINITY;
        for stages in [1600, 3200, 6400, 12800] {
            let (direct, retimed) = (duration(&problem, stages), duration(&again, stages));
            let gap = retimed / direct - 1.0;
            assert!(
                gap > 0.0 && gap < 0.55 * last_gap,
                "{stages} stages: {direct} s, planned again {retimed} s"
            );
            last_gap = gap;
        }
        assert!(last_gap < 3e-4, "{last_gap}");
    }

    #[test]
    fn oscillator_series_and_closed_forms_agree() {
        for k in [-3.0, -1e-3, 0.0, 1e-6, 2.0, 40.0] {
            for tau in [1e-4, 0.05, 0.2, 0.5] {
                let (c, s, c2) = oscillator(k, tau);
                // Against the closed forms (cancellation-free for C2).
                let (cr, sr) = if k > 0.0 {
                    let r: Real = (k as Real).sqrt();
                    ((r * tau).cosh(), (r * tau).sinh() / r)
                } else if k < 0.0 {
                    let r: Real = (-k as Real).sqrt();
                    ((r * tau).cos(), (r * tau).sin() / r)
                } else {
                    (1.0, tau)
                };
                assert!((c - cr).abs() < 1e-14 * cr.abs().max(1.0), "{k} {tau}");
                assert!((s - sr).abs() < 1e-14 * sr.abs().max(1e-300), "{k} {tau}");
                // C2 = integral of S.
                let c2r = if k > 0.0 {
                    let r: Real = (k as Real).sqrt();
                    2.0 * ((0.5 * r * tau).sinh() / r).powi(2)
                } else if k < 0.0 {
                    let r: Real = (-k as Real).sqrt();
                    2.0 * ((0.5 * r * tau).sin() / r).powi(2)
                } else {
                    0.5 * tau * tau
                };
                assert!((c2 - c2r).abs() < 1e-14 * c2r, "{k} {tau}: {c2} {c2r}");
            }
        }
    }

    #[test]
    fn time_to_travel_inverts_the_motion() {
        for (v0, u0, k) in [(1.0, 0.5, 0.0), (0.3, 2.0, -5.0), (2.0, -1.0, 3.0)] {
            let len: Real = 0.01;
            let tau_ref: Real = 0.004;
            let (c, s, c2) = oscillator(k, tau_ref);
            let z = v0 * s + u0 * c2;
            let v1 = v0 * c + u0 * s;
            let tau = time_to_travel(v0, v1, v0.min(v1) * 0.5, u0, k, z).unwrap();
            assert!((tau - tau_ref).abs() < 1e-15, "{tau} vs {tau_ref}");
            assert!(len > 0.0);
        }
    }

    #[test]
    fn turning_times_are_where_the_speed_vanishes() {
        for (v0, u0, k) in [
            (1.0, -2.0, 0.0),
            (1.0, -2.0, -3.0),
            (0.5, -3.0, 4.0),
            (1.0, 0.5, -2.0),
        ] {
            let t: Real = turning_time(v0, u0, k);
            let (c, s, _) = oscillator(k, t);
            assert!((v0 * c + u0 * s).abs() < 1e-12, "{v0} {u0} {k}");
            let (c, s, _) = oscillator(k, 0.999 * t);
            assert!(v0 * c + u0 * s > 0.0);
        }
        assert!(turning_time(1.0, 0.5, 0.0).is_infinite());
        assert!(turning_time(1.0, -0.1, 4.0).is_infinite());
    }

    #[test]
    fn uniform_times_end_at_the_duration() {
        let t = uniform_times(1.0, 0.3, "dt").unwrap();
        assert_eq!(t.len(), 5);
        assert_eq!(t[4], 1.0);
        let t = uniform_times(1.0, 0.25, "dt").unwrap();
        assert_eq!(t, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        assert!(uniform_times(1.0, 0.0, "dt").is_err());
        assert!(uniform_times(1.0, Real::NAN, "dt").is_err());
        assert!(uniform_times(1e9, 1e-9, "dt").is_err());
    }
}
