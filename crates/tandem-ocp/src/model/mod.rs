//! Planar serial arms with rigid or flexible links (assumed modes) on a base that follows a
//! prescribed motion, in a horizontal plane (no gravity):
//! `M(q) qdd + h(q, qd) + K q + D qd = B u`.
//!
//! # Conventions
//!
//! - **Coordinates** (full, length `3 + n_a`): `q = [x_F, y_F, th0, th_1 .. th_n, e_11 ..
//!   e_1m1, .., e_n1 .. e_nmn]`: the base's point F (m) and heading (rad), then the arm
//!   coordinates `q_a` (length `n_a = n + sum m_i`): joint angles (rad), then the modal
//!   amplitudes (m) link by link. The state of the arm is `x = [q_a; qd_a]` (length `2 n_a`),
//!   the controls `u` are the joint torques (N m, length n).
//! - **Links**: link i has a frame at its root (joint i) turned by `psi_i`; a point at abscissa
//!   `x` in `[0, L_i]` sits at `O_i + R(psi_i) [x, w_i(x)]`, `w_i(x) = sum_j e_ij phi_ij(x)`
//!   perpendicular to the frame's x-axis; the next joint is at `x = L_i`. `th_1` is measured
//!   from the base heading `th0`. [`JointAngles::Chord`] (default): `psi_i = psi_(i-1) + th_i`,
//!   the frame's x-axis is the chord, which needs modes with `phi(L) = 0` (simply supported);
//!   clamped-free modes with chord angles are refused with an error rather than given a chord
//!   that moves with the deflection. [`JointAngles::TipTangent`]: `psi_i = psi_(i-1) +
//!   atan(w'_(i-1)(L)) + th_i`, for either family. Angles counter-clockwise, SI units.
//! - **Modes**: [`ModeFamily::SimplySupported`] `sin(j pi x / L)` (Korayem et al.), or
//!   [`ModeFamily::ClampedFree`], the cantilever shapes normalised to `int phi^2 = L`.
//! - **Inputs**: `B u` puts `u_i` on `th_i` and nothing on the modes ([`Arm::input_matrix`]).
//!   Rotor inertias of hubs turn with the frame of the link their joint drives; payload rotary
//!   inertia with the last tip's tangent.
//!
//! # How the equations are built
//!
//! Generically, for any number of links and modes, rather than from a closed-form derivation of
//! one arm: the distributed mass is replaced by a Gauss-Legendre rule on each link (point
//! masses `w_p rho(x_p)`, `8 + 4 m_i` points by default, exact for the rigid terms and to
//! round-off for products of the modes), so `T = 1/2 qd' M qd` is a sum over points;
//! `M = sum m_p J_p' J_p` with the Jacobians `J_p` from dual numbers (one pass per coordinate
//! through the position of each point), and `h = sum m_p J_p' (Jdot_p qd)` with `Jdot qd` from
//! one second-order dual pass along `qd`: the Christoffel form of `dM/dq` of that same `M`,
//! exactly. `V = 1/2 sum EI int (w'')^2` gives `K`. The same generic code runs on nested dual
//! numbers, which gives exact derivatives of the accelerations for the costate equations
//! ([`MobileArm::state_jacobians`]). Tests compare with an independent symbolic model of the
//! two-link example, with tandem-model's RNEA for rigid links, and with finite differences.
//!
//! The minimum principle needs more, at every collocation point: `f_x' lambda` for the
//! costate, and for the collocation Jacobian `f_x` and the second derivatives of `lambda' f`
//! ([`MobileArm::costate_flow`], [`MobileArm::linearize`]). Nesting dual numbers once more
//! around the passes that build `M` and `h` would cost, per state, as many passes over every
//! quadrature point as there are coordinates (and per pair of states for the second
//! derivatives), so these come from one scalar instead, the virtual power of the inertia forces
//! `mu' [M qdd + h]`: linear in `mu` and `qdd`, quadratic in `qd`, evaluated through the
//! frames of the chain only, the sum over a link's quadrature points being a combination of
//! the link's mass moments (`sum m`, `sum m x`, `sum m x^2`, `sum m phi_j`, `sum m x phi_j`,
//! `sum m phi_j phi_k`: the same rule, summed in closed form). With `M_aa mu = lambda_v` (the
//! adjoint of the equations of motion), `lambda_v' qdd_x = -mu' ID_x` at fixed accelerations
//! (`ID` the inverse dynamics), one dual pass per state; and the Hessian of `lambda_v' qdd` is
//! that of `mu' ID` along the implicit function's directions `[I; qdd_z]`, one hyper-dual pass
//! per pair. `M_aa` and the bias `[h + M_ab qdd_b]` these paths need come from the same
//! scalar (`e_j' M_aa e_k` at rest), equal to those of `M` and `h` to round-off. The tests
//! check all of it against `state_jacobians` and finite differences.
//!
//! # Where the paper is silent
//!
//! No hub masses, payload rotary inertia or damping unless given; the beams have no rotary
//! inertia of their cross-sections (Euler-Bernoulli), so a rigid link has `m L^2 / 12` about its
//! centre from the distributed mass alone; the base's own inertia is not modelled (its motion
//! is prescribed, the base rows of `M` and `h` are the arm's reaction only); deflections are
//! small but the kinematics keep them exactly as written above (no linearisation).
//!
//! # Example
//!
//! Korayem et al.'s arm (two 0.5 m, 3 kg links, `EI = 4 N m^2`, one simply supported mode
//! each, a 1 kg payload) on a base whose point F runs from (1, 1) to (2, 1.5) m in 2 s:
//!
//! ```
//! use tandem_ocp::model::*;
//! let link = Link::flexible(0.5, 3.0, 4.0, 1, ModeFamily::SimplySupported);
//! let arm = ArmSpec::new(vec![link.clone(), link]).with_payload(1.0, 0.0).build()?;
//! let base = BaseMotion::new(BaseSpec::Path {
//!     path: BasePath::Line { from: [1.0, 1.0], to: [2.0, 1.5] },
//!     law: TimeLaw::Quintic { t0: 0.0, tf: 2.0 },
//!     l0: 0.4,
//!     heading0: 0.0,
//! })?;
//! assert!((base.state(2.0)?.position[2] - 0.4348).abs() < 1e-4);
//! assert!((arm.modal_masses()[0] - 1.5).abs() < 1e-12);
//! let sys = MobileArm::new(arm, base);
//! // x = [th1, th2, e1, e2, rates], u = joint torques (N m).
//! let x = [1.57, 2.09, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
//! let j = sys.state_jacobians(1.0, &x, &[1.0, -0.5])?;
//! assert_eq!((j.dfdx.nrows(), j.dfdx.ncols(), j.dfdu.ncols()), (8, 8, 2));
//! # Ok::<(), ModelError>(())
//! ```

mod arm;
mod base;
mod dynamics;
mod link;

pub use arm::{Arm, ArmSpec, Damping, JointAngles, PointMass};
pub use base::{BaseMotion, BasePath, BaseSpec, BaseState, TimeLaw};
pub use dynamics::{CostateJacobians, MobileArm, StateJacobians};
pub use link::{
    Flexibility, Link, MAX_MODES, MassFunction, MassProfile, ModeFamily, cantilever_root,
    gauss_legendre, mode_shape,
};

/// Why a model could not be built or evaluated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A value out of its range.
    #[error("{field} = {value}: {reason}")]
    BadValue {
        /// The field, as a path (`links[2].mass`).
        field: String,
        /// Its value.
        value: f64,
        /// What was expected.
        reason: String,
    },
    /// Inconsistent input (lengths, missing parts).
    #[error("{0}")]
    BadInput(String),
}
