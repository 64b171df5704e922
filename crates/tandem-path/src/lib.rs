//! # tandem-path (docs written at the end)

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
