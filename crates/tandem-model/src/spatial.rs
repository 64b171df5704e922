//! Spatial algebra (Featherstone) on nalgebra fixed-size types.
//!
//! Conventions: a [`Motion`] is `(angular, linear)`, a [`Force`] is `(moment, force)`, both
//! expressed in some frame and referred to that frame's origin. A [`Transform`] is the
//! placement of a child frame in a parent frame: `p_parent = rot * p_child + pos`.

use crate::Real;
use nalgebra::{Matrix3, Vector3};

/// Rigid placement of a child frame in a parent frame: `p_parent = rot * p_child + pos`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Rotation taking child-frame coordinates to parent-frame coordinates (3 x 3).
    pub rot: Matrix3<Real>,
    /// Origin of the child frame in parent-frame coordinates (m).
    pub pos: Vector3<Real>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity placement.
    pub fn identity() -> Self {
        Self {
            rot: Matrix3::identity(),
            pos: Vector3::zeros(),
        }
    }

    /// A placement from a rotation matrix and a translation (m).
    pub fn new(rot: Matrix3<Real>, pos: Vector3<Real>) -> Self {
        Self { rot, pos }
    }

    /// A pure translation (m).
    pub fn from_translation(pos: Vector3<Real>) -> Self {
        Self {
            rot: Matrix3::identity(),
            pos,
        }
    }

    /// A placement from URDF's `xyz` (m) and `rpy` (rad, fixed-axis roll-pitch-yaw:
    /// `R = Rz(yaw) Ry(pitch) Rx(roll)`).
    pub fn from_xyz_rpy(xyz: [Real; 3], rpy: [Real; 3]) -> Self {
        Self {
            rot: rpy_to_matrix(rpy),
            pos: Vector3::from(xyz),
        }
    }

    /// Composition `self * other`: the placement of `other`'s child in `self`'s parent.
    #[inline]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rot: self.rot * other.rot,
            pos: self.rot * other.pos + self.pos,
        }
    }

    /// The inverse placement (parent in child).
    pub fn inverse(&self) -> Transform {
        let rt = self.rot.transpose();
        Transform {
            rot: rt,
            pos: -(rt * self.pos),
        }
    }

    /// Expresses a parent-frame motion in the child frame (referred to the child origin).
    #[inline]
    pub fn motion_to_child(&self, m: &Motion) -> Motion {
        Motion {
            ang: self.rot.tr_mul(&m.ang),
            lin: self.rot.tr_mul(&(m.lin + m.ang.cross(&self.pos))),
        }
    }

    /// Expresses a child-frame motion in the parent frame (referred to the parent origin).
    #[inline]
    pub fn motion_to_parent(&self, m: &Motion) -> Motion {
        let ang = self.rot * m.ang;
        Motion {
            ang,
            lin: self.rot * m.lin + self.pos.cross(&ang),
        }
    }

    /// Expresses a child-frame force in the parent frame (moment about the parent origin).
    #[inline]
    pub fn force_to_parent(&self, f: &Force) -> Force {
        let lin = self.rot * f.lin;
        Force {
            ang: self.rot * f.ang + self.pos.cross(&lin),
            lin,
        }
    }

    /// Expresses a parent-frame force in the child frame (moment about the child origin).
    #[inline]
    pub fn force_to_child(&self, f: &Force) -> Force {
        Force {
            ang: self.rot.tr_mul(&(f.ang - self.pos.cross(&f.lin))),
            lin: self.rot.tr_mul(&f.lin),
        }
    }

    /// Expresses a child-frame spatial inertia in the parent frame.
    #[inline]
    pub fn inertia_to_parent(&self, i: &SpatialInertia) -> SpatialInertia {
        let h = self.rot * i.first_moment;
        let p = self.pos;
        let rot_inertia = self.rot * i.rot_inertia * self.rot.transpose();
        let px = p.cross_matrix();
        let hx = h.cross_matrix();
        SpatialInertia {
            mass: i.mass,
            first_moment: h + p * i.mass,
            rot_inertia: rot_inertia - hx * px - px * hx - px * px * i.mass,
        }
    }
}

/// Rotation matrix of URDF roll-pitch-yaw angles (rad): `Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy_to_matrix(rpy: [Real; 3]) -> Matrix3<Real> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Rotation by `angle` (rad) about the unit vector `axis` (Rodrigues' formula).
#[inline]
pub fn axis_angle_matrix(axis: &Vector3<Real>, angle: Real) -> Matrix3<Real> {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Matrix3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    )
}

/// A spatial motion vector: angular velocity (rad/s) and the linear velocity (m/s) of the
/// point at the frame origin (or their time derivatives for spatial accelerations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Angular part (rad/s or rad/s^2).
    pub ang: Vector3<Real>,
    /// Linear part at the frame origin (m/s or m/s^2).
    pub lin: Vector3<Real>,
}

impl Default for Motion {
    fn default() -> Self {
        Self::zero()
    }
}

impl Motion {
    /// The zero motion.
    pub fn zero() -> Self {
        Self {
            ang: Vector3::zeros(),
            lin: Vector3::zeros(),
        }
    }

    /// Spatial cross product `self x* f` (motion by force).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
            lin: self.ang.cross(&f.lin),
        }
    }

    /// Sum of two motions.
    #[inline]
    pub fn add(&self, m: &Motion) -> Motion {
        Motion {
            ang: self.ang + m.ang,
            lin: self.lin + m.lin,
        }
    }
}

/// A spatial force vector: moment about the frame origin (N m) and force (N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force {
    /// Moment about the frame origin (N m).
    pub ang: Vector3<Real>,
    /// Force (N).
    pub lin: Vector3<Real>,
}

impl Default for Force {
    fn default() -> Self {
        Self::zero()
    }
}

impl Force {
    /// The zero force.
    pub fn zero() -> Self {
        Self {
            ang: Vector3::zeros(),
            lin: Vector3::zeros(),
        }
    }

    /// Power pairing `m . f` (W or its analogue).
    #[inline]
    pub fn dot(&self, m: &Motion) -> Real {
        self.ang.dot(&m.ang) + self.lin.dot(&m.lin)
    }
}

/// Spatial inertia of a rigid body about a frame origin, stored as mass, first moment of mass
/// `h = m c` and the rotational inertia about the frame origin. In this form inertias of bodies
/// rigidly attached to the same frame simply add.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpatialInertia {
    /// Mass (kg).
    pub mass: Real,
    /// First moment of mass `m c` (kg m), `c` the centre of mass in frame coordinates.
    pub first_moment: Vector3<Real>,
    /// Rotational inertia about the frame origin, in frame axes (kg m^2).
    pub rot_inertia: Matrix3<Real>,
}

impl Default for SpatialInertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl SpatialInertia {
    /// A massless body.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            rot_inertia: Matrix3::zeros(),
        }
    }

    /// From mass (kg), centre of mass (m, frame coordinates) and the rotational inertia about
    /// the centre of mass in frame axes (kg m^2).
    pub fn from_com(mass: Real, com: Vector3<Real>, inertia_at_com: Matrix3<Real>) -> Self {
        let cx = com.cross_matrix();
        Self {
            mass,
            first_moment: com * mass,
            rot_inertia: inertia_at_com - cx * cx * mass,
        }
    }

    /// Centre of mass in frame coordinates (m); the origin for a massless body.
    pub fn com(&self) -> Vector3<Real> {
        if self.mass > 0.0 {
            self.first_moment / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// Rotational inertia about the centre of mass (kg m^2).
    pub fn inertia_at_com(&self) -> Matrix3<Real> {
        let c = self.com();
        let cx = c.cross_matrix();
        self.rot_inertia + cx * cx * self.mass
    }

    /// Sum of two inertias expressed in the same frame.
    #[inline]
    pub fn add(&self, o: &SpatialInertia) -> SpatialInertia {
        SpatialInertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            rot_inertia: self.rot_inertia + o.rot_inertia,
        }
    }

    /// Momentum `I v` of a body moving with spatial velocity `v` (same frame).
    #[inline]
    pub fn apply(&self, v: &Motion) -> Force {
        let lin = v.lin * self.mass + v.ang.cross(&self.first_moment);
        Force {
            ang: self.rot_inertia * v.ang + self.first_moment.cross(&v.lin),
            lin,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_transform() -> Transform {
        Transform::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -1.1, 2.0])
    }

    #[test]
    fn rpy_matrix_is_a_rotation() {
        let r = rpy_to_matrix([0.4, -1.1, 2.0]);
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
        assert!((r.determinant() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn axis_angle_matches_rpy_about_z() {
        let a = axis_angle_matrix(&Vector3::z(), 0.7);
        let b = rpy_to_matrix([0.0, 0.0, 0.7]);
        assert!((a - b).norm() < 1e-15);
    }

    #[test]
    fn motion_round_trip_and_power_invariance() {
        let x = sample_transform();
        let m = Motion {
            ang: Vector3::new(0.1, -0.4, 0.9),
            lin: Vector3::new(1.0, 2.0, -3.0),
        };
        let f = Force {
            ang: Vector3::new(-0.5, 0.2, 0.3),
            lin: Vector3::new(4.0, -1.0, 0.5),
        };
        let back = x.motion_to_child(&x.motion_to_parent(&m));
        assert!((back.ang - m.ang).norm() < 1e-14 && (back.lin - m.lin).norm() < 1e-14);
        let fb = x.force_to_child(&x.force_to_parent(&f));
        assert!((fb.ang - f.ang).norm() < 1e-14 && (fb.lin - f.lin).norm() < 1e-14);
        // Power does not depend on the frame it is computed in.
        let p_child = f.dot(&m);
        let p_parent = x.force_to_parent(&f).dot(&x.motion_to_parent(&m));
        assert!((p_child - p_parent).abs() < 1e-13);
    }

    #[test]
    fn inertia_transform_matches_momentum_transform() {
        let x = sample_transform();
        let i = SpatialInertia::from_com(
            2.5,
            Vector3::new(0.1, 0.2, -0.3),
            Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.2, -0.03, 0.02, -0.03, 0.25),
        );
        let v = Motion {
            ang: Vector3::new(0.3, -0.7, 0.2),
            lin: Vector3::new(-1.0, 0.5, 2.0),
        };
        // (X^-* I X^-1) (X v) = X^-* (I v)
        let lhs = x.inertia_to_parent(&i).apply(&x.motion_to_parent(&v));
        let rhs = x.force_to_parent(&i.apply(&v));
        assert!((lhs.ang - rhs.ang).norm() < 1e-13 && (lhs.lin - rhs.lin).norm() < 1e-13);
        assert!(
            (i.inertia_at_com()
                - SpatialInertia::from_com(2.5, i.com(), i.inertia_at_com()).inertia_at_com())
            .norm()
                < 1e-14
        );
    }
}
