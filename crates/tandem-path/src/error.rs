//! The error type of `tandem-path`.

use crate::Real;
use tandem_model::ModelError;
use thiserror::Error;

/// Everything that can go wrong when building a path or lifting one to joint space.
///
/// Construction errors name the argument (`what`), the index (waypoint, vertex, corner) and the
/// offending value; lifting errors name the path parameter `s` where the lifting stopped.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum PathError {
    /// Fewer points than the path kind needs.
    #[error("{what}: {got} given, at least {min} needed")]
    TooFewPoints {
        /// Which argument (`waypoints`, `vertices`, `breakpoints`, ...).
        what: &'static str,
        /// How many were given.
        got: usize,
        /// The minimum.
        min: usize,
    },
    /// A sequence that must increase strictly does not.
    #[error("{what}[{index}] = {value} does not exceed {what}[{}] = {previous}", index - 1)]
    NotIncreasing {
        /// Which argument (`knots`, `breakpoints`, `grid`, ...).
        what: &'static str,
        /// Index of the offending entry (>= 1).
        index: usize,
        /// The entry before it.
        previous: Real,
        /// The entry.
        value: Real,
    },
    /// Vectors that must have one length do not.
    #[error("{what}[{index}] has length {got}, expected {expected}")]
    LengthMismatch {
        /// Which argument (`waypoints`, `coefficients`, `start`, ...).
        what: &'static str,
        /// Index of the offending entry (waypoint, row, ...).
        index: usize,
        /// The expected length.
        expected: usize,
        /// The actual length.
        got: usize,
    },
    /// A NaN or infinite number in the input.
    #[error("{what}[{index}][{component}] is {value}, expected a finite number")]
    NonFinite {
        /// Which argument.
        what: &'static str,
        /// Index of the entry (waypoint, vertex, ...; 0 for a scalar).
        index: usize,
        /// Component within the entry (joint, coordinate; 0 for a scalar).
        component: usize,
        /// The value.
        value: Real,
    },
    /// A scalar parameter out of its admissible range.
    #[error("{what} = {}: {reason}", tandem_model::Number(*.value))]
    BadParameter {
        /// Which parameter (`radius`, `sharpness`, `samples`, ...).
        what: &'static str,
        /// Its value.
        value: Real,
        /// What it must satisfy.
        reason: String,
    },
    /// Geometry that defines no path (coincident points, collinear arc points, a zero axis).
    #[error("{what}[{index}]: {reason}")]
    Degenerate {
        /// Which argument (`vertices`, `arc`, ...).
        what: &'static str,
        /// Index of the offending entry.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// A corner blend that does not fit on the adjacent segments.
    #[error(
        "corner {corner}: the blend needs {needed} m along each adjacent segment, only {available} m available"
    )]
    BlendTooLarge {
        /// Index of the corner vertex in the polyline (1 ..= vertices - 2).
        corner: usize,
        /// Tangent distance the blend needs (m).
        needed: Real,
        /// Length available on the shorter side (m).
        available: Real,
    },
    /// The target leaves the robot's workspace.
    #[error("the target at s = {s} is out of reach: {reason}")]
    Unreachable {
        /// Path parameter of the first unreachable target found.
        s: Real,
        /// Why (distance and reach, or the residual left by Newton's method).
        reason: String,
    },
    /// The path passes (or comes too close to) a kinematic singularity.
    #[error(
        "singular configuration at s = {s}: smallest singular value of the task Jacobian {sigma_min:.3e} < tolerance {tolerance:.3e}"
    )]
    Singular {
        /// Path parameter of the first sample found below the tolerance.
        s: Real,
        /// Smallest singular value of the task Jacobian there (mixed units: m/rad, 1).
        sigma_min: Real,
        /// The tolerance it fell below.
        tolerance: Real,
    },
    /// Newton's method or the continuation could not follow the path.
    #[error("inverse kinematics lost the path at s = {s}: {reason}")]
    LostPath {
        /// Path parameter where the continuation stopped.
        s: Real,
        /// What failed (no convergence, a jump of joint `j` by `x` rad, ...).
        reason: String,
    },
    /// A lifted configuration leaves a joint's position limits.
    #[error("at s = {s} joint {joint} ('{name}') is at {value}, outside [{lower}, {upper}]")]
    JointLimit {
        /// Path parameter.
        s: Real,
        /// Joint index.
        joint: usize,
        /// Joint name.
        name: String,
        /// Joint position (rad or m).
        value: Real,
        /// Lower limit.
        lower: Real,
        /// Upper limit.
        upper: Real,
    },
    /// An error of the robot model (unknown frame, wrong vector length, ...).
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// Shorthand result type of this crate.
pub type Result<T> = std::result::Result<T, PathError>;

/// Checks that every entry of `x` is finite.
pub(crate) fn check_finite(what: &'static str, index: usize, x: &[Real]) -> Result<()> {
    match x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((component, &value)) => Err(PathError::NonFinite {
            what,
            index,
            component,
            value,
        }),
        None => Ok(()),
    }
}

/// Checks that a length `got` is the `expected` one; `what` and `index` name the item.
pub(crate) fn check_length(
    what: &'static str,
    index: usize,
    expected: usize,
    got: usize,
) -> Result<()> {
    if got == expected {
        return Ok(());
    }
    Err(PathError::LengthMismatch {
        what,
        index,
        expected,
        got,
    })
}

/// Checks that `x` increases strictly and is finite.
pub(crate) fn check_increasing(what: &'static str, x: &[Real]) -> Result<()> {
    for (i, &v) in x.iter().enumerate() {
        if !v.is_finite() {
            return Err(PathError::NonFinite {
                what,
                index: i,
                component: 0,
                value: v,
            });
        }
        if i > 0 && v <= x[i - 1] {
            return Err(PathError::NotIncreasing {
                what,
                index: i,
                previous: x[i - 1],
                value: v,
            });
        }
    }
    Ok(())
}
