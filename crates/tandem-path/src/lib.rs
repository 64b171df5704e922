//! # tandem-path
//!
//! Geometric paths for Tandem: every planner works along a path `s in [0, 1]` and needs, at each
//! gridpoint, `q(s)`, `q'(s)` and `q''(s)` for every device. This crate provides the joint-space
//! paths users give, Cartesian and pose paths, and their lifting to joint space by inverse
//! kinematics. User-level overview: `docs/paths.md`.
//!
//! ## The `Path` contract
//!
//! [`Path`] is the one interface planners use:
//! * `dof()` joint coordinates (rad or m); `domain()` = `[s_start, s_end]` (`[0, 1]` for every
//!   path built here except splines on user knots).
//! * `eval(s, q, dq, ddq)` writes `q(s)`, `q' = dq/ds`, `q'' = d^2q/ds^2` into slices of length
//!   `dof`, without allocating; `s` outside the domain is **clamped** (end values and end
//!   derivatives); NaN gives NaN, never a panic.
//! * `breakpoints()` lists the interior `s` where `q'` or `q''` jumps (sharp corners, line-arc
//!   joints). `eval` returns the limit from the right there (from the left at `s_end`),
//!   `eval_left` the limit from the left. Planners should put gridpoints at breakpoints.
//! * `eval_grid(grid, out)` evaluates an increasing grid into [`PathSamples`] (row-major, no
//!   reallocation when the capacity suffices); splines walk their segments monotonically.
//!
//! Joint-space paths: [`CubicSpline`] (not-a-knot, natural, clamped, given second derivative,
//! mixed; reproduces `scipy.interpolate.CubicSpline` coefficients: 4.6e-13 worst against the
//! benchmark problem files) and [`PiecewisePolynomial`] (scipy `PPoly` layout, any degree).
//!
//! ## Parameterization conventions
//!
//! * Cartesian paths ([`CartesianPath`]: [`Line`], [`CircularArc`], [`Polyline`] with
//!   [`CornerBlend`] sharp / circular / clothoid) live on `[0, 1]` and are parameterized
//!   proportionally to arc length: `|p'(s)|` is the path length in m. Positions in m, world
//!   coordinates; `p'` in m per unit s, `p''` in m per unit s^2.
//! * Orientation ([`Orientation`]: constant, slerp, planar angle) is parameterized linearly in
//!   the same `s`; angular velocity `omega` (world axes) is per unit s. [`PosePath`] pairs a
//!   position path with an orientation; [`OffsetPointPath`] is a point fixed in a moving pose.
//! * Clothoid blends use Jouaneh et al.'s *sharpness* `k` (1/m^2): curvature `k sigma` along arc
//!   length; [`clothoid_sharpness`] converts a deflection and a pair length. The Fresnel
//!   integrals they need are written here ([`fresnel`]; no maintained pure-Rust crate offers them
//!   at double accuracy): worst error 7.8e-16 against 20-digit mpmath values.
//! * Split motion ([`SplitMotion`], Jouaneh, Dornfeld & Tomizuka): robot tool path `P0 + diag(a, b, 1)(P - P0)` and
//!   table axis path `-diag(1 - a, 1 - b)(P - P0)`, with constant or varying fractions.
//!
//! ## Inverse kinematics
//!
//! An [`IkSolver`] solves one `s` at a time: positions near a reference configuration, and
//! `q'`, `q''` from the Jacobian relations `J q' = x'`, `J q'' = x'' - J' q'` (never by finite
//! differences). Solvers: [`Planar3RIk`] (closed form, both elbow branches, fixed or varying
//! absolute link-3 angle), [`YppIk`] (closed form yaw-pitch-pitch arm; joint conventions and the
//! matching `ChainSpec` in [`YawPitchPitch`]), and [`NumericIk`] (any `tandem-model` arm and
//! frame, position or full pose task, damped least squares / Newton; redundant arms use the
//! **minimum-norm joint velocity** rule `q' = J^+ x'`, whose exact derivative
//! `q'' = J^+ (x'' - J' q') + (I - J^+ J) J'^T (J J^T)^-1 x'` is what `q''` is).
//!
//! [`lift`] follows the path by continuation from a start configuration: steps through uniform
//! samples (default 201), the planner's extra knots and the task's breakpoints; each step is
//! predicted (RK4 on `q' = J^+ x'` for numerical solvers), corrected by Newton, and rejected and
//! halved on a failed Newton, a correction above `max_correction` (a branch jump), a joint
//! change above `max_joint_step`, a Jacobian singular value below `singular_tolerance`, or an
//! interpolation error above `interpolation_tolerance` at the segment midpoint. Errors name the
//! first failing `s` (within `min_step`, default 1e-9) and, for singularities, the smallest
//! singular value.
//!
//! The result, a [`LiftedPath`], is a quintic Hermite interpolant of the exact
//! `(q, q', q'')` at its knots. **Accuracy**:
//! * at the knots (including every `extra_knots` entry, e.g. the planner's grid) `q` is the
//!   Newton-converged (`NumericIkOptions::tolerance`, default 1e-12) or closed-form solution, and
//!   `q'`, `q''` are the Jacobian values: forward kinematics matches the path to about 1e-12
//!   (measured 1e-15 to 1e-12 in the tests);
//! * between knots the midpoint check bounds the task-space error of the interpolant by
//!   `interpolation_tolerance` (default 1e-10; the quintic Hermite error peaks at the segment
//!   middle). Measured over whole paths at 1000 random `s`: 6e-16 (Moon & Ahmad arms), 5e-16
//!   (Jouaneh et al.'s YPP), 1e-12 (Panda pose line), 3e-13 (UR5 cornered path);
//! * [`lift_on_grid`] re-solves exactly on any grid from the interpolant's guess.
//!
//! Lifted paths are `q`-continuous; `q'` and `q''` are continuous except at the task's
//! breakpoints, where both one-sided values are exact.
//!
//! ## Example
//!
//! ```
//! use std::sync::Arc;
//! use nalgebra::Vector3;
//! use tandem_path::*;
//!
//! // A joint-space spline, evaluated on a planner's grid.
//! let spline = CubicSpline::not_a_knot(&uniform_knots(3), &[[0.0, 1.0], [0.5, 0.2], [1.0, 0.0]])?;
//! let mut samples = PathSamples::new(2);
//! spline.eval_grid(&uniform_knots(101), &mut samples);
//! assert_eq!(samples.q(100), &[1.0, 0.0]);
//!
//! // A planar 3R arm whose link-3 tip follows a line with link 3 kept horizontal.
//! let arm = Planar3R::new([0.0, 0.0], [1.0, 1.0, 0.1], Elbow::Negative)?;
//! let line = Line::new(Vector3::new(0.2, 1.0, 0.0), Vector3::new(0.5, 1.4, 0.0))?;
//! let ik = arm.ik(Arc::new(line), AnglePath::Constant(0.0))?;
//! let lifted = lift(&ik, &[0.0; 3], &LiftOptions::default())?;
//! let (mut q, mut dq, mut ddq) = ([0.0; 3], [0.0; 3], [0.0; 3]);
//! lifted.eval(0.37, &mut q, &mut dq, &mut ddq);
//! let tip = arm.forward(&q);
//! assert!((tip[0] - (0.2 + 0.37 * 0.3)).abs() < 1e-10 && q[1] < 0.0);
//! # Ok::<(), PathError>(())
//! ```

// Numerical kernels index several arrays with one joint index; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

/// The floating-point type used everywhere in Tandem (re-exported from `tandem-model`).
pub use tandem_model::Real;

mod cartesian;
mod error;
mod fresnel;
pub mod ik;
mod orientation;
mod path;
mod piecewise;
mod polyline;
mod spline;
mod split;
mod stacked;

pub use cartesian::{CartesianPath, CartesianPoint, CircularArc, GEOMETRY_TOLERANCE, Line};
pub use error::{PathError, Result};
pub use fresnel::fresnel;
pub use ik::{
    Elbow, IkSolver, IkTask, LiftOptions, LiftReport, LiftedPath, MIN_KNOT_SPACING, NumericIk,
    NumericIkOptions, Planar3R, Planar3RIk, YawPitchPitch, YppIk, frame_jacobian_derivative, lift,
    lift_on_grid,
};
pub use orientation::{
    AnglePath, OffsetPointPath, Orientation, OrientationPoint, PosePath, PosePoint, rotation_log,
};
pub use path::{Path, PathSamples};
pub use piecewise::{CONTINUITY_TOLERANCE, PiecewisePolynomial};
pub use polyline::{CornerBlend, Polyline, clothoid_sharpness, symmetric_corner};
pub use spline::{CubicSpline, EndCondition, uniform_knots};
pub use split::{SplitFraction, SplitMotion, SplitRobotPath, SplitTablePath};
pub use stacked::StackedPath;
