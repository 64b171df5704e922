//! Cartesian paths of a point (a tool tip, an object's centre of mass): the
//! [`CartesianPath`] trait and the primitives [`Line`] and [`CircularArc`].

use crate::Real;
use crate::error::{PathError, Result, check_finite};
use crate::path::clamp;
use nalgebra::Vector3;

/// Position and its first two derivatives with respect to the path parameter at one `s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartesianPoint {
    /// Position `p(s)` (m, world coordinates).
    pub p: Vector3<Real>,
    /// `p'(s) = dp/ds` (m per unit s).
    pub dp: Vector3<Real>,
    /// `p''(s) = d^2p/ds^2` (m per unit s^2).
    pub ddp: Vector3<Real>,
}

/// A path of a point in space, `s in [0, 1] -> p(s)` with `p'` and `p''`.
///
/// Contract: the domain is always `[0, 1]`; a parameter outside is clamped (end values and end
/// derivatives). At a parameter listed in [`CartesianPath::breakpoints`] `p'` or `p''` may jump;
/// [`CartesianPath::eval`] gives the limit from the right there (from the left at `s = 1`),
/// [`CartesianPath::eval_left`] the limit from the left. The primitives of this crate are
/// parameterized proportionally to arc length: `|p'(s)|` is the path length (m).
pub trait CartesianPath: Send + Sync {
    /// Position and derivatives at `s` (limit from the right at breakpoints).
    fn eval(&self, s: Real) -> CartesianPoint;

    /// Position and derivatives at `s`, limits from the left at breakpoints. Default: `eval`.
    fn eval_left(&self, s: Real) -> CartesianPoint {
        self.eval(s)
    }

    /// Interior parameters where `p'` or `p''` jumps (sharp corners, line-arc joints),
    /// increasing. Default: none.
    fn breakpoints(&self) -> Vec<Real> {
        Vec::new()
    }
}

impl<T: CartesianPath + ?Sized> CartesianPath for std::sync::Arc<T> {
    fn eval(&self, s: Real) -> CartesianPoint {
        (**self).eval(s)
    }
    fn eval_left(&self, s: Real) -> CartesianPoint {
        (**self).eval_left(s)
    }
    fn breakpoints(&self) -> Vec<Real> {
        (**self).breakpoints()
    }
}

impl<T: CartesianPath + ?Sized> CartesianPath for Box<T> {
    fn eval(&self, s: Real) -> CartesianPoint {
        (**self).eval(s)
    }
    fn eval_left(&self, s: Real) -> CartesianPoint {
        (**self).eval_left(s)
    }
    fn breakpoints(&self) -> Vec<Real> {
        (**self).breakpoints()
    }
}

impl std::fmt::Debug for dyn CartesianPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.eval(0.0).p;
        let b = self.eval(1.0).p;
        write!(f, "CartesianPath({:?} -> {:?})", a.as_slice(), b.as_slice())
    }
}

pub(crate) fn check_point(what: &'static str, index: usize, p: &Vector3<Real>) -> Result<()> {
    check_finite(what, index, p.as_slice())
}

/// Minimum length (m) of a segment or radius below which geometry counts as degenerate.
pub const GEOMETRY_TOLERANCE: Real = 1e-12;

/// The straight line `p(s) = a + s (b - a)`: `p' = b - a`, `p'' = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    a: Vector3<Real>,
    b: Vector3<Real>,
}

impl Line {
    /// The line from `a` to `b` (m); they must differ.
    pub fn new(a: Vector3<Real>, b: Vector3<Real>) -> Result<Self> {
        check_point("line end points", 0, &a)?;
        check_point("line end points", 1, &b)?;
        if (b - a).norm() <= GEOMETRY_TOLERANCE {
            return Err(PathError::Degenerate {
                what: "line end points",
                index: 1,
                reason: format!("the end point equals the start point {a:?}"),
            });
        }
        Ok(Self { a, b })
    }

    /// Start point (m).
    pub fn start(&self) -> Vector3<Real> {
        self.a
    }

    /// End point (m).
    pub fn end(&self) -> Vector3<Real> {
        self.b
    }

    /// Length (m).
    pub fn length(&self) -> Real {
        (self.b - self.a).norm()
    }
}

impl CartesianPath for Line {
    fn eval(&self, s: Real) -> CartesianPoint {
        let s = clamp(s, 0.0, 1.0);
        let d = self.b - self.a;
        CartesianPoint {
            p: self.a + d * s,
            dp: d,
            ddp: Vector3::zeros(),
        }
    }
}

/// A circular arc `p(s) = c + r (cos(s theta) e1 + sin(s theta) e2)`, `e2 = n x e1`, swept by
/// `theta` (rad) counter-clockwise about the unit normal `n`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CircularArc {
    center: Vector3<Real>,
    radius: Real,
    e1: Vector3<Real>,
    e2: Vector3<Real>,
    angle: Real,
}

impl CircularArc {
    /// The arc around `center` starting at `start`, swept by `angle` (rad, any non-zero value;
    /// negative sweeps clockwise) about `normal` (m; need not be unit, its component along
    /// `start - center` is removed).
    pub fn new(
        center: Vector3<Real>,
        start: Vector3<Real>,
        normal: Vector3<Real>,
        angle: Real,
    ) -> Result<Self> {
        check_point("arc center", 0, &center)?;
        check_point("arc start", 0, &start)?;
        check_point("arc normal", 0, &normal)?;
        if !angle.is_finite() || angle.abs() <= GEOMETRY_TOLERANCE {
            return Err(PathError::BadParameter {
                what: "arc angle",
                value: angle,
                reason: "must be finite and non-zero (rad)".into(),
            });
        }
        let r_vec = start - center;
        let radius = r_vec.norm();
        if radius <= GEOMETRY_TOLERANCE {
            return Err(PathError::Degenerate {
                what: "arc",
                index: 0,
                reason: "the start point is the center (zero radius)".into(),
            });
        }
        let e1 = r_vec / radius;
        let n = normal - e1 * normal.dot(&e1);
        let nn = n.norm();
        if nn <= 1e-9 * normal.norm().max(GEOMETRY_TOLERANCE) || nn <= GEOMETRY_TOLERANCE {
            return Err(PathError::Degenerate {
                what: "arc",
                index: 0,
                reason: format!("the normal {normal:?} is zero or parallel to the radius"),
            });
        }
        let mut n = n / nn;
        let mut angle = angle;
        if angle < 0.0 {
            n = -n;
            angle = -angle;
        }
        Ok(Self {
            center,
            radius,
            e1,
            e2: n.cross(&e1),
            angle,
        })
    }

    /// The arc from `p0` through `p1` to `p2` (less than a full circle); the points must not be
    /// collinear.
    pub fn through(p0: Vector3<Real>, p1: Vector3<Real>, p2: Vector3<Real>) -> Result<Self> {
        for (i, p) in [p0, p1, p2].iter().enumerate() {
            check_point("arc points", i, p)?;
        }
        let a = p1 - p0;
        let b = p2 - p1;
        let n = a.cross(&b);
        let scale = a.norm() * b.norm();
        if n.norm() <= 1e-12 * scale.max(GEOMETRY_TOLERANCE) || scale <= GEOMETRY_TOLERANCE {
            return Err(PathError::Degenerate {
                what: "arc points",
                index: 1,
                reason: "the three points are collinear or coincide".into(),
            });
        }
        // Circumcenter of the triangle p0, p1, p2.
        let u = p1 - p0;
        let v = p2 - p0;
        let w = u.cross(&v);
        let center = p0
            + (w.cross(&u) * v.norm_squared() + v.cross(&w) * u.norm_squared())
                / (2.0 * w.norm_squared());
        let n = n.normalize();
        let e1 = (p0 - center).normalize();
        let e2 = n.cross(&e1);
        let d = p2 - center;
        let mut angle = d.dot(&e2).atan2(d.dot(&e1));
        if angle <= 0.0 {
            angle += 2.0 * std::f64::consts::PI;
        }
        Self::new(center, p0, n, angle)
    }

    /// Radius (m).
    pub fn radius(&self) -> Real {
        self.radius
    }

    /// Center (m).
    pub fn center(&self) -> Vector3<Real> {
        self.center
    }

    /// Swept angle (rad, > 0).
    pub fn angle(&self) -> Real {
        self.angle
    }

    /// Unit normal about which the arc turns counter-clockwise.
    pub fn normal(&self) -> Vector3<Real> {
        self.e1.cross(&self.e2)
    }

    /// Length `r theta` (m).
    pub fn length(&self) -> Real {
        self.radius * self.angle
    }
}

impl CartesianPath for CircularArc {
    fn eval(&self, s: Real) -> CartesianPoint {
        let s = clamp(s, 0.0, 1.0);
        let (sn, cs) = (s * self.angle).sin_cos();
        let radial = self.e1 * cs + self.e2 * sn;
        let tangent = self.e2 * cs - self.e1 * sn;
        let (r, th) = (self.radius, self.angle);
        CartesianPoint {
            p: self.center + radial * r,
            dp: tangent * (r * th),
            ddp: -radial * (r * th * th),
        }
    }
}
