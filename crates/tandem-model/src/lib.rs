//! # tandem-model
//!
//! Robot models and rigid-body dynamics for Tandem.
//!
//! * [`Model`]: an immutable kinematic tree of revolute and prismatic joints (fixed joints are
//!   merged), with link inertias, named frames, joint limits and actuator data
//!   ([`Actuator`]: gear ratio, rotor inertia, friction, torque-speed law).
//! * [`Data`]: every buffer the algorithms write; built once per model, reused per call.
//! * Sources: URDF ([`model_from_urdf_file`]) and inline chains ([`ChainSpec`], TOML model files
//!   via [`model_from_toml_file`]); [`model_from_file`] picks by extension.
//! * Algorithms, free functions over `(&Model, &mut Data, ...)`: [`forward_kinematics`],
//!   [`frame_placement`], [`frame_jacobian`] (and [`frame_jacobian_at_last_q`]),
//!   [`frame_velocity`], [`frame_acceleration`], [`frame_jacobian_dot_times_v`], [`rnea`], [`rnea_with_wrenches`], [`crba`],
//!   [`nonlinear_effects`], [`gravity_torques`], [`path_torque_coefficients`].
//!
//! Rigid-body dynamics is written here rather than taken from a crate: no maintained Rust
//! crate offers allocation-free RNEA/CRBA on fixed-size types with URDF-faithful frames,
//! reflected rotor inertia and external wrenches, and every planner calls it per gridpoint.
//! The algorithms follow Featherstone's spatial-vector formulation in body frames.
//!
//! Units are SI throughout (m, kg, s, rad, N, N m). Vectors over joints have length
//! [`Model::dof`] and follow the joint order of [`Model::joint_names`].
//!
//! ```
//! use tandem_model::{model_from_toml_str, rnea};
//! let model = model_from_toml_str(r#"
//!     name = "pendulum"
//!     [[joint]]
//!     name = "hinge"
//!     type = "revolute"
//!     axis = [0, 1, 0]
//!     link = { name = "rod", length = 1.0, mass = 2.0 }
//! "#).unwrap();
//! let mut data = model.create_data();
//! // A 2 kg point mass at mid-rod, 0.5 m out along x, gravity along -z: gravity turns it
//! // positively about +y, so holding it still takes -m g l/2 about the hinge.
//! let tau = rnea(&model, &mut data, &[0.0], &[0.0], &[0.0]).unwrap();
//! assert!((tau[0] + 2.0 * 9.81 * 0.5).abs() < 1e-12);
//! ```

/// The floating-point type used everywhere in Tandem.
pub type Real = f64;

mod actuator;
pub mod chain;
mod data;
mod dynamics;
mod error;
mod kinematics;
mod model;
mod number;
pub mod sample;
pub mod spatial;
mod urdf;

pub use actuator::{Actuator, BrakingQuadrant, TorqueSpeedLaw};
pub use chain::{ChainSpec, model_from_toml_file, model_from_toml_str};
pub use data::Data;
pub use dynamics::{
    ExternalWrench, crba, gravity_torques, nonlinear_effects, path_torque_coefficients, rnea,
    rnea_with_wrenches,
};
pub use error::{ModelError, Result};
pub use kinematics::{
    forward_kinematics, frame_acceleration, frame_jacobian, frame_jacobian_at_last_q,
    frame_jacobian_dot_times_v, frame_placement, frame_velocity,
};
pub use model::{
    Body, DEFAULT_GRAVITY, Frame, FrameId, INERTIA_TOLERANCE, Joint, JointKind, JointLimits, Model,
    ModelBuilder, Parent, validate_inertia,
};
pub use number::Number;
pub use spatial::{Force, Motion, SpatialInertia, Transform};
pub use urdf::{model_from_urdf_file, model_from_urdf_str};

/// Loads a model from a URDF (`.urdf`, `.xml`) or a TOML model file (`.toml`).
pub fn model_from_file(path: impl AsRef<std::path::Path>) -> Result<Model> {
    let path = path.as_ref();
    match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => model_from_toml_file(path),
        Some("urdf") | Some("xml") => model_from_urdf_file(path),
        _ => Err(ModelError::Io {
            path: path.display().to_string(),
            message: "unknown model file type: expected a .urdf (or .xml) or a .toml model file"
                .into(),
        }),
    }
}
