//! The constraints, one type per file.

mod canonical;
mod cartesian_speed;
mod joint_acceleration;
mod joint_torque;
mod joint_velocity;
mod on_joints;

pub use canonical::CanonicalConstraint;
pub use cartesian_speed::CartesianSpeed;
pub use joint_acceleration::JointAcceleration;
pub use joint_torque::{JointTorque, TorqueOptions};
pub use joint_velocity::{JointVelocity, VelocityProfile};
pub use on_joints::OnJoints;
