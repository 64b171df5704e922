//! The carried object: its inertia, its pose path, and the wrench its motion requires.

use crate::Real;
use crate::error::{CoopError, Result, check_finite};
use nalgebra::{Matrix3, Vector3, Vector6};
use tandem_path::PosePath;

/// Largest distance of an object's centre of mass from its frame, per axis (m). Beyond it the
/// value is surely in the wrong unit, and the force problems lose all precision (their moment
/// rows grow with the offset).
pub const MAX_COM_OFFSET: Real = 1e3;

/// A rigid object: mass, centre of mass and inertia tensor.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// Mass (kg, > 0).
    pub mass: Real,
    /// Centre of mass in the object frame (m).
    pub com: Vector3<Real>,
    /// Inertia tensor about the centre of mass, object axes (kg m^2; symmetric, positive
    /// semi-definite).
    pub inertia: Matrix3<Real>,
}

impl Object {
    /// An object of mass `mass` (kg) with its centre of mass at the object frame's origin and
    /// zero inertia (a point mass).
    pub fn point_mass(mass: Real) -> Self {
        Self {
            mass,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// Checks the parameters: positive finite mass, a centre of mass within [`MAX_COM_OFFSET`]
    /// of the object frame, symmetric positive semi-definite inertia satisfying the triangle inequality.
    pub fn validate(&self) -> Result<()> {
        if !(self.mass.is_finite() && self.mass > 0.0) {
            return Err(CoopError::BadValue {
                what: "object.mass".into(),
                value: self.mass,
                reason: "the mass must be a positive finite number (kg)".into(),
            });
        }
        check_finite("object.com", self.com.as_slice())?;
        if let Some((i, v)) = self
            .com
            .iter()
            .enumerate()
            .find(|(_, v)| v.abs() > MAX_COM_OFFSET)
        {
            return Err(CoopError::BadValue {
                what: format!("object.com[{i}]"),
                value: *v,
                reason: format!(
                    "the centre of mass is more than {MAX_COM_OFFSET} m from the object frame (metres expected)"
                ),
            });
        }
        check_finite("object.inertia", self.inertia.as_slice())?;
        let asym = (self.inertia - self.inertia.transpose()).abs().max();
        let scale = self.inertia.abs().max().max(1e-12);
        if asym > 1e-9 * scale {
            return Err(CoopError::BadValue {
                what: "object.inertia".into(),
                value: asym,
                reason: "the inertia tensor must be symmetric".into(),
            });
        }
        let eig = self.inertia.symmetric_eigen().eigenvalues;
        let mut e = [eig[0], eig[1], eig[2]];
        e.sort_by(|a, b| a.total_cmp(b));
        if e[0] < -1e-12 * scale {
            return Err(CoopError::BadValue {
                what: "object.inertia".into(),
                value: e[0],
                reason: "the inertia tensor must be positive semi-definite (smallest eigenvalue is negative)".into(),
            });
        }
        if e[0] + e[1] < e[2] - 1e-9 * scale {
            return Err(CoopError::BadValue {
                what: "object.inertia".into(),
                value: e[2],
                reason: format!(
                    "principal moments {:.6e}, {:.6e}, {:.6e} violate the triangle inequality",
                    e[0], e[1], e[2]
                ),
            });
        }
        Ok(())
    }
}

/// The object's motion at one path parameter: centre-of-mass position and derivatives,
/// orientation, angular velocity and its derivative (all per unit s, world axes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectPoint {
    /// Centre of mass (m).
    pub com: Vector3<Real>,
    /// `dc/ds` (m per unit s).
    pub dcom: Vector3<Real>,
    /// `d^2c/ds^2` (m per unit s^2).
    pub ddcom: Vector3<Real>,
    /// Orientation, object frame -> world.
    pub rot: Matrix3<Real>,
    /// Angular velocity per unit s (rad per unit s, world axes).
    pub omega: Vector3<Real>,
    /// `d omega / ds` (rad per unit s^2).
    pub domega: Vector3<Real>,
    /// Object frame origin (m).
    pub origin: Vector3<Real>,
}

/// The wrench the object needs, `P = H u + C1 x + C0` (6-vectors: force (N) then moment about
/// the centre of mass (N m), world axes), with `u = sddot`, `x = sdot^2`:
/// `H = [m c'; I_w w]`, `C1 = [m c''; I_w w' + w x I_w w]`, `C0 = [-m g; 0]`, where `I_w` is the
/// inertia in world axes and `w` the angular velocity per unit s. The term `w x I_w w` is the
/// Coriolis (gyroscopic) term of a rotating object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RequiredWrench {
    /// Coefficient of `u` (N per unit sddot, N m per unit sddot).
    pub h: Vector6<Real>,
    /// Coefficient of `x` (N per unit sdot^2, N m per unit sdot^2).
    pub c1: Vector6<Real>,
    /// Constant part (N, N m).
    pub c0: Vector6<Real>,
}

impl RequiredWrench {
    /// `P(u, x) = H u + C1 x + C0`.
    pub fn at(&self, u: Real, x: Real) -> Vector6<Real> {
        self.h * u + self.c1 * x + self.c0
    }
}

/// The object and its pose path (the pose of the object frame).
#[derive(Clone, Debug)]
pub struct ObjectPath {
    /// The object.
    pub object: Object,
    /// Pose of the object frame along `s in [0, 1]`.
    pub pose: PosePath,
}

impl ObjectPath {
    /// The object's motion at `s` (limits from the left at breakpoints when `left`).
    pub fn eval(&self, s: Real, left: bool) -> ObjectPoint {
        let x = if left {
            self.pose.eval_left(s)
        } else {
            self.pose.eval(s)
        };
        let o = x.orientation;
        let r = o.rot * self.object.com;
        let wr = o.omega.cross(&r);
        ObjectPoint {
            com: x.position.p + r,
            dcom: x.position.dp + wr,
            ddcom: x.position.ddp + o.domega.cross(&r) + o.omega.cross(&wr),
            rot: o.rot,
            omega: o.omega,
            domega: o.domega,
            origin: x.position.p,
        }
    }

    /// The required wrench coefficients at a point of the object's motion, with gravity `g`
    /// (m/s^2, world).
    pub fn required_wrench(&self, p: &ObjectPoint, g: &Vector3<Real>) -> RequiredWrench {
        let m = self.object.mass;
        let iw = p.rot * self.object.inertia * p.rot.transpose();
        let iww = iw * p.omega;
        let top = |v: Vector3<Real>, w: Vector3<Real>| Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
        RequiredWrench {
            h: top(p.dcom * m, iww),
            c1: top(p.ddcom * m, iw * p.domega + p.omega.cross(&iww)),
            c0: top(-g * m, Vector3::zeros()),
        }
    }
}
