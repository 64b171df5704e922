//! Closed-form inverse kinematics of a 3-DOF yaw-pitch-pitch arm (Jouaneh et al.'s robot, as
//! docs/table.md reads it).

use super::closed::{ClosedForm3, closed_form_ik};
use super::{Elbow, IkSolver, nearest_angle};
use crate::Real;
use crate::cartesian::CartesianPath;
use crate::error::{PathError, Result, check_finite};
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;
use tandem_model::chain::{
    ActuatorSpec, ChainSpec, JointSpec, JointType, LimitsSpec, LinkSpec, OriginSpec,
};

/// A yaw-pitch-pitch arm: joint 1 yaw about the vertical (world z) axis at the base, a column of
/// height `h`, joint 2 shoulder pitch, joint 3 elbow pitch, upper arm `l2` and forearm `l3`, no
/// offsets; the tool point is the end of the forearm.
///
/// Conventions (chosen here; the robot-and-table model is built from
/// [`YawPitchPitch::chain_spec`], which follows them):
/// * `q1` (rad): yaw, counter-clockwise seen from above (+z); `q1 = 0` points the arm along +x.
/// * `q2` (rad): elevation of the upper arm above the horizontal plane; positive raises it.
/// * `q3` (rad): angle of the forearm relative to the upper arm, `q3 = 0` straight, positive
///   raises the forearm further (same sense as `q2`).
/// * Forward kinematics: `r = l2 cos q2 + l3 cos(q2 + q3)`,
///   `p = base + (r cos q1, r sin q1, h + l2 sin q2 + l3 sin(q2 + q3))`.
/// * Elbow up ([`Elbow::Negative`], Jouaneh et al.'s reading) is `q3 < 0`: the elbow lies above the
///   line from the shoulder to the tool point. The closed form uses the front solution
///   (`r >= 0`, the arm reaching towards the target).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YawPitchPitch {
    base: Vector3<Real>,
    column: Real,
    upper_arm: Real,
    forearm: Real,
    elbow: Elbow,
}

impl YawPitchPitch {
    /// An arm with its base (foot of the column, on the yaw axis) at `base` (m), column height
    /// `column` (m, >= 0), upper arm and forearm lengths (m, > 0) and elbow branch.
    pub fn new(
        base: Vector3<Real>,
        column: Real,
        upper_arm: Real,
        forearm: Real,
        elbow: Elbow,
    ) -> Result<Self> {
        check_finite("base", 0, base.as_slice())?;
        for (what, v, min_ok) in [
            ("column height", column, column >= 0.0),
            ("upper arm length", upper_arm, upper_arm > 0.0),
            ("forearm length", forearm, forearm > 0.0),
        ] {
            if !(v.is_finite() && min_ok) {
                return Err(PathError::BadParameter {
                    what,
                    value: v,
                    reason: "must be finite and positive (m)".into(),
                });
            }
        }
        Ok(Self {
            base,
            column,
            upper_arm,
            forearm,
            elbow,
        })
    }

    /// Jouaneh et al.'s robot as docs/table.md reads it: base at the origin, column 0.74 m, upper arm
    /// 0.55 m, forearm 0.80 m, elbow up.
    pub fn seed002() -> Self {
        Self {
            base: Vector3::zeros(),
            column: 0.74,
            upper_arm: 0.55,
            forearm: 0.80,
            elbow: Elbow::Negative,
        }
    }

    /// `(column, upper arm, forearm)` (m).
    pub fn lengths(&self) -> (Real, Real, Real) {
        (self.column, self.upper_arm, self.forearm)
    }

    /// Tool point (m) at `q` (rad).
    pub fn forward(&self, q: &[Real; 3]) -> Vector3<Real> {
        let (l2, l3) = (self.upper_arm, self.forearm);
        let r = l2 * q[1].cos() + l3 * (q[1] + q[2]).cos();
        let z = self.column + l2 * q[1].sin() + l3 * (q[1] + q[2]).sin();
        self.base + Vector3::new(r * q[0].cos(), r * q[0].sin(), z)
    }

    /// 3 x 3 Jacobian of the tool point.
    pub fn jacobian(&self, q: &[Real; 3]) -> Matrix3<Real> {
        let (l2, l3) = (self.upper_arm, self.forearm);
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let (s23, c23) = (q[1] + q[2]).sin_cos();
        let r = l2 * c2 + l3 * c23;
        let dr2 = -l2 * s2 - l3 * s23;
        let dr3 = -l3 * s23;
        let dz2 = l2 * c2 + l3 * c23;
        let dz3 = l3 * c23;
        Matrix3::new(
            -r * s1,
            c1 * dr2,
            c1 * dr3,
            r * c1,
            s1 * dr2,
            s1 * dr3,
            0.0,
            dz2,
            dz3,
        )
    }

    /// `J'(q, v) v`: tool acceleration at zero joint acceleration (m/s^2 per (rad/s)^2).
    pub fn jacobian_dot_times_v(&self, q: &[Real; 3], v: &[Real; 3]) -> Vector3<Real> {
        let (l2, l3) = (self.upper_arm, self.forearm);
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let (s23, c23) = (q[1] + q[2]).sin_cos();
        let (w1, w2, w23) = (v[0], v[1], v[1] + v[2]);
        let r = l2 * c2 + l3 * c23;
        let dr = -l2 * s2 * w2 - l3 * s23 * w23;
        let ddr = -l2 * c2 * w2 * w2 - l3 * c23 * w23 * w23;
        let ddz = -l2 * s2 * w2 * w2 - l3 * s23 * w23 * w23;
        Vector3::new(
            ddr * c1 - 2.0 * dr * s1 * w1 - r * c1 * w1 * w1,
            ddr * s1 + 2.0 * dr * c1 * w1 - r * s1 * w1 * w1,
            ddz,
        )
    }

    /// Closed-form inverse (principal angles) for the tool point `p` (m), or why it fails.
    pub fn inverse(&self, p: &Vector3<Real>) -> std::result::Result<[Real; 3], String> {
        let (l2, l3) = (self.upper_arm, self.forearm);
        let d = p - self.base;
        let r = d.x.hypot(d.y);
        let z = d.z - self.column;
        let c3 = (r * r + z * z - l2 * l2 - l3 * l3) / (2.0 * l2 * l3);
        if !c3.is_finite() || c3.abs() > 1.0 {
            return Err(format!(
                "the tool point is {:.6} m from the shoulder, the reach is [{:.6}, {:.6}] m",
                r.hypot(z),
                (l2 - l3).abs(),
                l2 + l3
            ));
        }
        let mut q3 = c3.acos();
        if self.elbow == Elbow::Negative {
            q3 = -q3;
        }
        let q1 = d.y.atan2(d.x);
        let q2 = z.atan2(r) - (l3 * q3.sin()).atan2(l2 + l3 * q3.cos());
        Ok([q1, q2, q3])
    }

    /// The arm as a `tandem-model` chain (kinematics only: zero masses; add the inertial data
    /// of Jouaneh et al.'s Table I before computing dynamics): joint `yaw` about +z at `base`, link
    /// `column`; joint `shoulder` about -y at height `h` on the column, link `upper_arm` of
    /// `length` l2; joint `elbow` about -y, link `forearm` of `length` l3, whose frame
    /// `forearm_tip` is the tool point. Gravity (0, 0, -9.81). Its forward kinematics equals
    /// [`YawPitchPitch::forward`] (rotation about -y by `q` raises an x-pointing link).
    pub fn chain_spec(&self, name: &str) -> ChainSpec {
        let joint =
            |jname: &str, axis: [Real; 3], origin: OriginSpec, link: &str, length: Option<Real>| {
                JointSpec {
                    name: jname.to_string(),
                    kind: JointType::Revolute,
                    axis,
                    origin: Some(origin),
                    parent: None,
                    limits: LimitsSpec::default(),
                    actuator: ActuatorSpec::default(),
                    link: LinkSpec {
                        name: link.to_string(),
                        length,
                        mass: 0.0,
                        com: None,
                        inertia: None,
                    },
                }
            };
        let at = |xyz: [Real; 3]| OriginSpec { xyz, rpy: [0.0; 3] };
        ChainSpec {
            name: name.to_string(),
            gravity: tandem_model::DEFAULT_GRAVITY,
            base: "base".into(),
            joints: vec![
                joint(
                    "yaw",
                    [0.0, 0.0, 1.0],
                    at([self.base.x, self.base.y, self.base.z]),
                    "column",
                    None,
                ),
                joint(
                    "shoulder",
                    [0.0, -1.0, 0.0],
                    at([0.0, 0.0, self.column]),
                    "upper_arm",
                    Some(self.upper_arm),
                ),
                joint(
                    "elbow",
                    [0.0, -1.0, 0.0],
                    at([self.upper_arm, 0.0, 0.0]),
                    "forearm",
                    Some(self.forearm),
                ),
            ],
            frames: Vec::new(),
        }
    }

    /// An IK solver for the tool point following `point`.
    pub fn ik(&self, point: Arc<dyn CartesianPath>) -> YppIk {
        YppIk { arm: *self, point }
    }
}

/// [`IkSolver`](super::IkSolver) of a [`YawPitchPitch`] arm: the tool point on a Cartesian path.
#[derive(Clone)]
pub struct YppIk {
    arm: YawPitchPitch,
    point: Arc<dyn CartesianPath>,
}

impl std::fmt::Debug for YppIk {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("YppIk")
            .field("arm", &self.arm)
            .finish_non_exhaustive()
    }
}

impl YppIk {
    /// The arm.
    pub fn arm(&self) -> &YawPitchPitch {
        &self.arm
    }
}

closed_form_ik!(YppIk);

impl ClosedForm3 for YppIk {
    fn task_breakpoints(&self) -> Vec<Real> {
        self.point.breakpoints()
    }

    fn task(&self, s: Real, left: bool) -> [Vector3<Real>; 3] {
        let x = if left {
            self.point.eval_left(s)
        } else {
            self.point.eval(s)
        };
        [x.p, x.dp, x.ddp]
    }

    fn inverse(&self, x: &Vector3<Real>) -> std::result::Result<[Real; 3], String> {
        self.arm.inverse(x)
    }

    fn jacobian(&self, q: &[Real; 3]) -> Matrix3<Real> {
        self.arm.jacobian(q)
    }

    fn jacobian_dot_times_v(&self, q: &[Real; 3], v: &[Real; 3]) -> Vector3<Real> {
        self.arm.jacobian_dot_times_v(q, v)
    }

    fn task_error(&self, q: &[Real; 3], x: &Vector3<Real>) -> Real {
        (self.arm.forward(q) - x).norm()
    }
}
