//! Closed-form inverse kinematics of a planar 3R arm with a prescribed absolute angle of link 3
//! (Moon & Ahmad's arms: the tip of link 3 at a grasp point, link 3 at a fixed angle).

use super::closed::{ClosedForm3, closed_form_ik};
use super::{Elbow, IkSolver, nearest_angle};
use crate::Real;
use crate::cartesian::CartesianPath;
use crate::error::{PathError, Result, check_finite};
use crate::orientation::AnglePath;
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;
use tandem_model::chain::{
    ActuatorSpec, ChainSpec, JointSpec, JointType, LimitsSpec, LinkSpec, OriginSpec,
};

/// A planar arm of three revolute joints about the world z axis, links along their x axes, in
/// the world x-y plane.
///
/// Conventions (those of docs/coop.md): `q1` is the absolute angle of link 1 from
/// +x, `q2` and `q3` are relative angles, counter-clockwise positive; the tip of link 3 is at
/// `base + sum_k l_k (cos theta_k, sin theta_k)` with `theta_k = q1 + ... + qk`, and link 3's
/// absolute angle is `phi = q1 + q2 + q3`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Planar3R {
    base: [Real; 2],
    lengths: [Real; 3],
    elbow: Elbow,
}

impl Planar3R {
    /// An arm with its first joint at `base` (m, world x-y), link lengths `lengths` (m, > 0) and
    /// elbow branch `elbow` (the sign of `q2`).
    pub fn new(base: [Real; 2], lengths: [Real; 3], elbow: Elbow) -> Result<Self> {
        check_finite("base", 0, &base)?;
        check_finite("lengths", 0, &lengths)?;
        for (i, &l) in lengths.iter().enumerate() {
            if l <= 0.0 {
                return Err(PathError::BadParameter {
                    what: "link length",
                    value: l,
                    reason: format!("link {} must be longer than 0 m", i + 1),
                });
            }
        }
        Ok(Self {
            base,
            lengths,
            elbow,
        })
    }

    /// Base position (m).
    pub fn base(&self) -> [Real; 2] {
        self.base
    }

    /// Link lengths (m).
    pub fn lengths(&self) -> [Real; 3] {
        self.lengths
    }

    /// Elbow branch.
    pub fn elbow(&self) -> Elbow {
        self.elbow
    }

    /// Tip of link 3 and its absolute angle: `[x (m), y (m), phi (rad)]` at `q` (rad).
    pub fn forward(&self, q: &[Real; 3]) -> [Real; 3] {
        let [l1, l2, l3] = self.lengths;
        let t1 = q[0];
        let t2 = t1 + q[1];
        let t3 = t2 + q[2];
        [
            self.base[0] + l1 * t1.cos() + l2 * t2.cos() + l3 * t3.cos(),
            self.base[1] + l1 * t1.sin() + l2 * t2.sin() + l3 * t3.sin(),
            t3,
        ]
    }

    /// The 3 x 3 Jacobian of `(x, y, phi)` with respect to `q`.
    pub fn jacobian(&self, q: &[Real; 3]) -> Matrix3<Real> {
        let [l1, l2, l3] = self.lengths;
        let t1 = q[0];
        let t2 = t1 + q[1];
        let t3 = t2 + q[2];
        let (s1, c1, s2, c2, s3, c3) = (t1.sin(), t1.cos(), t2.sin(), t2.cos(), t3.sin(), t3.cos());
        Matrix3::new(
            -l1 * s1 - l2 * s2 - l3 * s3,
            -l2 * s2 - l3 * s3,
            -l3 * s3,
            l1 * c1 + l2 * c2 + l3 * c3,
            l2 * c2 + l3 * c3,
            l3 * c3,
            1.0,
            1.0,
            1.0,
        )
    }

    /// `J'(q, q') q'`: the acceleration of `(x, y, phi)` at zero joint acceleration.
    pub fn jacobian_dot_times_v(&self, q: &[Real; 3], v: &[Real; 3]) -> Vector3<Real> {
        let [l1, l2, l3] = self.lengths;
        let t1 = q[0];
        let t2 = t1 + q[1];
        let t3 = t2 + q[2];
        let w1 = v[0];
        let w2 = w1 + v[1];
        let w3 = w2 + v[2];
        Vector3::new(
            -(l1 * t1.cos() * w1 * w1 + l2 * t2.cos() * w2 * w2 + l3 * t3.cos() * w3 * w3),
            -(l1 * t1.sin() * w1 * w1 + l2 * t2.sin() * w2 * w2 + l3 * t3.sin() * w3 * w3),
            0.0,
        )
    }

    /// Closed-form inverse: `q` (rad, principal values) putting the tip of link 3 at `(x, y)`
    /// with absolute angle `phi`, on this arm's elbow branch. `Err` with the reason when the
    /// wrist point is out of reach.
    pub fn inverse(&self, x: Real, y: Real, phi: Real) -> std::result::Result<[Real; 3], String> {
        let [l1, l2, l3] = self.lengths;
        let wx = x - self.base[0] - l3 * phi.cos();
        let wy = y - self.base[1] - l3 * phi.sin();
        let r2 = wx * wx + wy * wy;
        let c2 = (r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if !c2.is_finite() || c2.abs() > 1.0 {
            return Err(format!(
                "the wrist (tip of link 2) would be {:.6} m from the base, the reach is [{:.6}, {:.6}] m",
                r2.sqrt(),
                (l1 - l2).abs(),
                l1 + l2
            ));
        }
        let mut q2 = c2.acos();
        if self.elbow == Elbow::Negative {
            q2 = -q2;
        }
        let q1 = wy.atan2(wx) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
        Ok([q1, q2, phi - q1 - q2])
    }

    /// The arm as a `tandem-model` chain (kinematics only: zero link masses; add inertial data
    /// before computing dynamics). Joints `joint1..3` about z, links `link1..3` with `length`
    /// (so frames `link3_tip` etc. mark the link tips), the first joint at `(base, 0)`, gravity
    /// `(0, -9.81, 0)` (a vertical x-y plane, as in Moon & Ahmad). Its forward kinematics equals
    /// [`Planar3R::forward`].
    pub fn chain_spec(&self, name: &str) -> ChainSpec {
        let joint = |k: usize, origin: Option<OriginSpec>| JointSpec {
            name: format!("joint{k}"),
            kind: JointType::Revolute,
            axis: [0.0, 0.0, 1.0],
            origin,
            parent: None,
            limits: LimitsSpec::default(),
            actuator: ActuatorSpec::default(),
            link: LinkSpec {
                name: format!("link{k}"),
                length: Some(self.lengths[k - 1]),
                mass: 0.0,
                com: None,
                inertia: None,
            },
        };
        ChainSpec {
            name: name.to_string(),
            gravity: [0.0, -tandem_model::DEFAULT_GRAVITY[2].abs(), 0.0],
            base: "base".into(),
            joints: vec![
                joint(
                    1,
                    Some(OriginSpec {
                        xyz: [self.base[0], self.base[1], 0.0],
                        rpy: [0.0; 3],
                    }),
                ),
                joint(2, None),
                joint(3, None),
            ],
            frames: Vec::new(),
        }
    }

    /// An IK solver for the tip of link 3 following `point` (its x and y; z is ignored) with
    /// link 3's absolute angle following `angle`.
    pub fn ik(&self, point: Arc<dyn CartesianPath>, angle: AnglePath) -> Result<Planar3RIk> {
        angle.validate()?;
        Ok(Planar3RIk {
            arm: *self,
            point,
            angle,
        })
    }
}

/// [`IkSolver`](super::IkSolver) of a [`Planar3R`]: tip of link 3 on a point path, link 3 at a prescribed
/// absolute angle. Task vector `x = (x, y, phi)`.
#[derive(Clone)]
pub struct Planar3RIk {
    arm: Planar3R,
    point: Arc<dyn CartesianPath>,
    angle: AnglePath,
}

impl std::fmt::Debug for Planar3RIk {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Planar3RIk")
            .field("arm", &self.arm)
            .field("angle", &self.angle)
            .finish_non_exhaustive()
    }
}

impl Planar3RIk {
    /// The arm.
    pub fn arm(&self) -> &Planar3R {
        &self.arm
    }
}

closed_form_ik!(Planar3RIk);

impl ClosedForm3 for Planar3RIk {
    fn task_breakpoints(&self) -> Vec<Real> {
        let mut b = self.point.breakpoints();
        b.extend(self.angle.breakpoints());
        b.sort_by(|x, y| x.total_cmp(y));
        b.dedup();
        b
    }

    fn task(&self, s: Real, left: bool) -> [Vector3<Real>; 3] {
        let p = if left {
            self.point.eval_left(s)
        } else {
            self.point.eval(s)
        };
        let (a, da, dda) = self.angle.eval_side(s, left);
        [
            Vector3::new(p.p.x, p.p.y, a),
            Vector3::new(p.dp.x, p.dp.y, da),
            Vector3::new(p.ddp.x, p.ddp.y, dda),
        ]
    }

    fn inverse(&self, x: &Vector3<Real>) -> std::result::Result<[Real; 3], String> {
        self.arm.inverse(x.x, x.y, x.z)
    }

    fn jacobian(&self, q: &[Real; 3]) -> Matrix3<Real> {
        self.arm.jacobian(q)
    }

    fn jacobian_dot_times_v(&self, q: &[Real; 3], v: &[Real; 3]) -> Vector3<Real> {
        self.arm.jacobian_dot_times_v(q, v)
    }

    fn task_error(&self, q: &[Real; 3], x: &Vector3<Real>) -> Real {
        let f = self.arm.forward(q);
        let dphi = f[2] - x.z;
        let dphi =
            dphi - 2.0 * std::f64::consts::PI * (dphi / (2.0 * std::f64::consts::PI)).round();
        (f[0] - x.x).hypot(f[1] - x.y).max(dphi.abs())
    }
}
