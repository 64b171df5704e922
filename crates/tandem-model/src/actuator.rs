//! Actuator data per joint: gear ratio, rotor inertia, friction and the torque-speed law.
//!
//! All values stored here are on the **joint side** (after the gearbox): torques in N m (N for
//! prismatic joints), speeds in rad/s (m/s). Motor-side data from a data sheet is converted when
//! the model is built (see [`crate::chain`]): a joint torque limit is the gear ratio times the
//! motor's, a joint speed limit is the motor's divided by the ratio.

use crate::Real;
use serde::{Deserialize, Serialize};

/// How the available torque of a joint depends on its speed.
///
/// The stall torque `T` is the joint's effort limit ([`crate::JointLimits::effort`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TorqueSpeedLaw {
    /// `-T <= tau <= T` at every speed.
    #[default]
    Constant,
    /// The linear DC-motor law: the driving torque falls linearly from `T` at rest to zero at
    /// `no_load_speed` (joint side, rad/s or m/s): `tau_max(w) = T (1 - w / w_noload)`.
    Linear {
        /// Joint speed at which the driving torque reaches zero (rad/s or m/s), > 0.
        no_load_speed: Real,
        /// What limits torque that opposes the motion.
        #[serde(default)]
        braking: BrakingQuadrant,
    },
}

/// The torque limit in the braking quadrant (torque opposing the joint's speed) of a
/// [`TorqueSpeedLaw::Linear`] actuator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BrakingQuadrant {
    /// Braking torque shrinks like driving torque: `|tau| <= T (1 - |w| / w_noload)`, clamped at
    /// zero (Jouaneh, Dornfeld & Tomizuka).
    #[default]
    Symmetric,
    /// The motor line continues into the braking quadrant: `-T - k w <= tau <= T - k w` with
    /// `k = T / w_noload` (Korayem et al.: `U+- = +-K1 - K2 w`).
    MotorLine,
    /// Braking torque is limited only by the stall torque: for `w >= 0`,
    /// `-T <= tau <= T max(0, 1 - w / w_noload)`, mirrored for `w < 0`.
    Stall,
}

/// Drive-train data of one joint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Actuator {
    /// Gear ratio (motor speed / joint speed; for a lead screw 2 pi / pitch, rad/m). >= 0.
    pub gear_ratio: Real,
    /// Rotor (or screw) inertia on the motor side (kg m^2). It adds
    /// `gear_ratio^2 * rotor_inertia` to the joint's diagonal of the mass matrix.
    pub rotor_inertia: Real,
    /// Viscous friction on the joint side (N m s/rad or N s/m): `tau_f = viscous * qdot`.
    pub viscous_friction: Real,
    /// Coulomb friction on the joint side (N m or N): `tau_f = coulomb * sign(qdot)`.
    pub coulomb_friction: Real,
    /// How the torque limit depends on joint speed.
    pub torque_speed: TorqueSpeedLaw,
}

impl Default for Actuator {
    fn default() -> Self {
        Self {
            gear_ratio: 1.0,
            rotor_inertia: 0.0,
            viscous_friction: 0.0,
            coulomb_friction: 0.0,
            torque_speed: TorqueSpeedLaw::Constant,
        }
    }
}

impl Actuator {
    /// Reflected rotor inertia added to the mass matrix diagonal (kg m^2 or kg).
    pub fn armature(&self) -> Real {
        self.gear_ratio * self.gear_ratio * self.rotor_inertia
    }

    /// Friction torque at joint speed `qdot` (N m or N). Coulomb friction is zero at rest.
    pub fn friction_torque(&self, qdot: Real) -> Real {
        let sign = if qdot > 0.0 {
            1.0
        } else if qdot < 0.0 {
            -1.0
        } else {
            0.0
        };
        self.viscous_friction * qdot + self.coulomb_friction * sign
    }

    /// The admissible joint torque interval `[lo, hi]` at joint speed `qdot` for a stall
    /// torque `stall` (N m or N, >= 0; infinite means unlimited).
    pub fn torque_bounds(&self, stall: Real, qdot: Real) -> (Real, Real) {
        match self.torque_speed {
            TorqueSpeedLaw::Constant => (-stall, stall),
            TorqueSpeedLaw::Linear {
                no_load_speed,
                braking,
            } => {
                if !stall.is_finite() {
                    return (-stall, stall);
                }
                let r = qdot / no_load_speed;
                match braking {
                    BrakingQuadrant::Symmetric => {
                        let m = (1.0 - r.abs()).max(0.0);
                        (-stall * m, stall * m)
                    }
                    BrakingQuadrant::MotorLine => (-stall * (1.0 + r), stall * (1.0 - r)),
                    BrakingQuadrant::Stall => {
                        if r >= 0.0 {
                            (-stall, stall * (1.0 - r).max(0.0))
                        } else {
                            (-stall * (1.0 + r).max(0.0), stall)
                        }
                    }
                }
            }
        }
    }

    /// Whether the torque limit depends on speed (true for [`TorqueSpeedLaw::Linear`]).
    pub fn is_speed_dependent(&self) -> bool {
        !matches!(self.torque_speed, TorqueSpeedLaw::Constant)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear(braking: BrakingQuadrant) -> Actuator {
        Actuator {
            torque_speed: TorqueSpeedLaw::Linear {
                no_load_speed: 4.0,
                braking,
            },
            ..Actuator::default()
        }
    }

    #[test]
    fn symmetric_law_halves_torque_at_half_no_load_speed() {
        let a = linear(BrakingQuadrant::Symmetric);
        assert_eq!(a.torque_bounds(10.0, 2.0), (-5.0, 5.0));
        assert_eq!(a.torque_bounds(10.0, -2.0), (-5.0, 5.0));
        assert_eq!(a.torque_bounds(10.0, 5.0), (0.0, 0.0));
    }

    #[test]
    fn motor_line_extends_into_braking() {
        let a = linear(BrakingQuadrant::MotorLine);
        assert_eq!(a.torque_bounds(10.0, 2.0), (-15.0, 5.0));
        assert_eq!(a.torque_bounds(10.0, -2.0), (-5.0, 15.0));
    }

    #[test]
    fn stall_braking_keeps_full_opposing_torque() {
        let a = linear(BrakingQuadrant::Stall);
        assert_eq!(a.torque_bounds(10.0, 2.0), (-10.0, 5.0));
        assert_eq!(a.torque_bounds(10.0, -2.0), (-5.0, 10.0));
    }

    #[test]
    fn armature_and_friction() {
        let a = Actuator {
            gear_ratio: 100.0,
            rotor_inertia: 1e-4,
            viscous_friction: 0.5,
            coulomb_friction: 2.0,
            torque_speed: TorqueSpeedLaw::Constant,
        };
        assert!((a.armature() - 1.0).abs() < 1e-12);
        assert_eq!(a.friction_torque(2.0), 3.0);
        assert_eq!(a.friction_torque(-2.0), -3.0);
        assert_eq!(a.friction_torque(0.0), 0.0);
    }
}
