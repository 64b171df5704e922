//! Orientation along a path, pose paths (position + orientation), and points rigidly attached to
//! a moving pose (grasp points of a carried object).

use crate::Real;
use crate::cartesian::{CartesianPath, CartesianPoint};
use crate::error::{PathError, Result, check_finite, check_length};
use crate::path::{Path, clamp};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::sync::Arc;

/// The rotation vector `w` (axis times angle in [0, pi], rad) with `Exp([w]x) = m`, accurate to
/// rounding also for small angles (where `acos` of the trace would lose half the digits).
pub fn rotation_log(m: &Matrix3<Real>) -> Vector3<Real> {
    let v = 0.5
        * Vector3::new(
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        );
    let sin = v.norm();
    let cos = 0.5 * (m.trace() - 1.0);
    if cos < 0.0 {
        // Near pi the skew part vanishes: use the symmetric part (nalgebra).
        return Rotation3::from_matrix_unchecked(*m).scaled_axis();
    }
    if sin < 1e-300 {
        return Vector3::zeros();
    }
    let angle = sin.atan2(cos);
    v * (angle / sin)
}

/// A scalar angle along the path (rad), for planar poses: `theta(s)`, `theta'`, `theta''`.
#[derive(Clone)]
pub enum AnglePath {
    /// A fixed angle (rad).
    Constant(Real),
    /// `theta(s) = from + s (to - from)` (rad).
    Linear {
        /// Angle at s = 0 (rad).
        from: Real,
        /// Angle at s = 1 (rad).
        to: Real,
    },
    /// Any one-coordinate joint-space path (e.g. a [`crate::CubicSpline`] through angles) on
    /// the domain `[0, 1]`; its breakpoints are the angle's.
    Path(Arc<dyn Path>),
}

impl std::fmt::Debug for AnglePath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AnglePath::Constant(a) => write!(f, "Constant({a})"),
            AnglePath::Linear { from, to } => write!(f, "Linear {{ from: {from}, to: {to} }}"),
            AnglePath::Path(p) => write!(f, "Path(dof {}, domain {:?})", p.dof(), p.domain()),
        }
    }
}

impl AnglePath {
    /// Checks the parameters (finite numbers; a path of one coordinate on `[0, 1]`).
    pub fn validate(&self) -> Result<()> {
        match self {
            AnglePath::Constant(a) => check_finite("angle", 0, &[*a]),
            AnglePath::Linear { from, to } => check_finite("angle", 0, &[*from, *to]),
            AnglePath::Path(p) => {
                check_length("angle path dof", 0, 1, p.dof())?;
                let (a, b) = p.domain();
                if a != 0.0 || b != 1.0 {
                    return Err(PathError::BadParameter {
                        what: "angle path domain end",
                        value: if a != 0.0 { a } else { b },
                        reason: "the domain must be [0, 1]".into(),
                    });
                }
                Ok(())
            }
        }
    }

    /// `(theta, theta', theta'')` at `s` (limit from the right at breakpoints, or from the left
    /// when `left`).
    pub fn eval_side(&self, s: Real, left: bool) -> (Real, Real, Real) {
        match self {
            AnglePath::Constant(a) => (*a, 0.0, 0.0),
            AnglePath::Linear { from, to } => {
                let s = clamp(s, 0.0, 1.0);
                (from + s * (to - from), to - from, 0.0)
            }
            AnglePath::Path(p) => {
                let (mut q, mut dq, mut ddq) = ([0.0], [0.0], [0.0]);
                if left {
                    p.eval_left(s, &mut q, &mut dq, &mut ddq);
                } else {
                    p.eval(s, &mut q, &mut dq, &mut ddq);
                }
                (q[0], dq[0], ddq[0])
            }
        }
    }

    /// `(theta, theta', theta'')` at `s`.
    pub fn eval(&self, s: Real) -> (Real, Real, Real) {
        self.eval_side(s, false)
    }

    /// Breakpoints of the angle.
    pub fn breakpoints(&self) -> Vec<Real> {
        match self {
            AnglePath::Path(p) => p.breakpoints(),
            _ => Vec::new(),
        }
    }
}

/// Orientation of a frame along the path.
#[derive(Clone, Debug)]
pub enum Orientation {
    /// A fixed orientation (rotation frame -> world).
    Constant(Rotation3<Real>),
    /// Spherical linear interpolation `R(s) = R0 Exp(s phi)`, `phi = log(R0^T R1)` (the shortest
    /// rotation, angle <= pi): constant world angular velocity `omega = R0 phi` per unit s.
    Slerp {
        /// Orientation at s = 0.
        from: Rotation3<Real>,
        /// Orientation at s = 1.
        to: Rotation3<Real>,
    },
    /// A rotation by `theta(s)` about the world z axis (planar poses in the x-y plane).
    Planar(AnglePath),
}

/// Orientation and its derivatives at one `s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientationPoint {
    /// Rotation frame -> world.
    pub rot: Matrix3<Real>,
    /// Angular velocity per unit s, world axes: `R' = [omega]x R` (rad per unit s).
    pub omega: Vector3<Real>,
    /// `omega' = d omega / ds` (rad per unit s^2).
    pub domega: Vector3<Real>,
}

impl Orientation {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<()> {
        let check = |what: &'static str, r: &Rotation3<Real>| {
            check_finite(what, 0, r.matrix().as_slice())?;
            let m = r.matrix();
            let err = (m.transpose() * m - Matrix3::identity()).norm();
            if err > 1e-9 || (m.determinant() - 1.0).abs() > 1e-9 {
                return Err(PathError::BadParameter {
                    what,
                    value: err,
                    reason: "not a rotation matrix (R^T R != I or det != 1)".into(),
                });
            }
            Ok(())
        };
        match self {
            Orientation::Constant(r) => check("orientation", r),
            Orientation::Slerp { from, to } => {
                check("orientation from", from)?;
                check("orientation to", to)
            }
            Orientation::Planar(a) => a.validate(),
        }
    }

    /// Orientation, angular velocity and its derivative at `s` (clamped to [0, 1]).
    pub fn eval_side(&self, s: Real, left: bool) -> OrientationPoint {
        match self {
            Orientation::Constant(r) => OrientationPoint {
                rot: *r.matrix(),
                omega: Vector3::zeros(),
                domega: Vector3::zeros(),
            },
            Orientation::Slerp { from, to } => {
                let s = clamp(s, 0.0, 1.0);
                let phi = rotation_log((from.inverse() * to).matrix());
                let rot = from * Rotation3::new(phi * s);
                OrientationPoint {
                    rot: *rot.matrix(),
                    omega: from * phi,
                    domega: Vector3::zeros(),
                }
            }
            Orientation::Planar(a) => {
                let (th, dth, ddth) = a.eval_side(s, left);
                OrientationPoint {
                    rot: *Rotation3::from_axis_angle(&Vector3::z_axis(), th).matrix(),
                    omega: Vector3::new(0.0, 0.0, dth),
                    domega: Vector3::new(0.0, 0.0, ddth),
                }
            }
        }
    }

    /// Orientation at `s` (limit from the right at breakpoints).
    pub fn eval(&self, s: Real) -> OrientationPoint {
        self.eval_side(s, false)
    }

    /// Breakpoints of the orientation.
    pub fn breakpoints(&self) -> Vec<Real> {
        match self {
            Orientation::Planar(a) => a.breakpoints(),
            _ => Vec::new(),
        }
    }
}

/// A pose path: a position path and an orientation along it, both on `s in [0, 1]`.
#[derive(Clone)]
pub struct PosePath {
    /// Position of the frame origin.
    pub position: Arc<dyn CartesianPath>,
    /// Orientation of the frame.
    pub orientation: Orientation,
}

impl std::fmt::Debug for PosePath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PosePath")
            .field("orientation", &self.orientation)
            .finish_non_exhaustive()
    }
}

/// Pose and derivatives at one `s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PosePoint {
    /// Position and its derivatives.
    pub position: CartesianPoint,
    /// Orientation and its derivatives.
    pub orientation: OrientationPoint,
}

impl PosePath {
    /// A pose path from a position path and an orientation (validated).
    pub fn new(position: Arc<dyn CartesianPath>, orientation: Orientation) -> Result<Self> {
        orientation.validate()?;
        Ok(Self {
            position,
            orientation,
        })
    }

    /// Pose at `s` (limits from the right at breakpoints).
    pub fn eval(&self, s: Real) -> PosePoint {
        PosePoint {
            position: self.position.eval(s),
            orientation: self.orientation.eval_side(s, false),
        }
    }

    /// Pose at `s`, limits from the left at breakpoints.
    pub fn eval_left(&self, s: Real) -> PosePoint {
        PosePoint {
            position: self.position.eval_left(s),
            orientation: self.orientation.eval_side(s, true),
        }
    }

    /// Breakpoints of position and orientation, merged.
    pub fn breakpoints(&self) -> Vec<Real> {
        let mut b = self.position.breakpoints();
        b.extend(self.orientation.breakpoints());
        b.sort_by(|x, y| x.total_cmp(y));
        b.dedup();
        b
    }
}

/// The path of a point rigidly attached to a moving pose: `p + R r`, e.g. a grasp point at
/// offset `r` (m, in the object frame) from the object's reference point.
#[derive(Clone, Debug)]
pub struct OffsetPointPath {
    pose: PosePath,
    offset: Vector3<Real>,
}

impl OffsetPointPath {
    /// The point at `offset` (m, pose frame) of `pose`.
    pub fn new(pose: PosePath, offset: Vector3<Real>) -> Result<Self> {
        check_finite("offset", 0, offset.as_slice())?;
        Ok(Self { pose, offset })
    }

    fn point_of(&self, x: PosePoint) -> CartesianPoint {
        let o = x.orientation;
        let r = o.rot * self.offset;
        let wr = o.omega.cross(&r);
        CartesianPoint {
            p: x.position.p + r,
            dp: x.position.dp + wr,
            ddp: x.position.ddp + o.domega.cross(&r) + o.omega.cross(&wr),
        }
    }
}

impl CartesianPath for OffsetPointPath {
    fn eval(&self, s: Real) -> CartesianPoint {
        self.point_of(self.pose.eval(s))
    }
    fn eval_left(&self, s: Real) -> CartesianPoint {
        self.point_of(self.pose.eval_left(s))
    }
    fn breakpoints(&self) -> Vec<Real> {
        self.pose.breakpoints()
    }
}
