//! Point-to-point optimal control of planar arms whose links may be flexible, on a fixed or a
//! wheeled base (Korayem et al., "Trajectory optimization of flexible mobile manipulators using
//! open-loop optimal control method"): the equations of motion by assumed modes, Pontryagin's
//! minimum principle, and the two-point boundary value problem it leads to, solved by
//! collocation.
//!
//! - [`model`]: planar serial arms with rigid or flexible links (assumed modes) on a base that
//!   follows a prescribed motion; `M(q) qdd + h(q, qd) + K q + D qd = B u`.
//! - [`ocp`]: the optimal control problem (quadratic cost, control bounds that may move with
//!   the state, fixed or free ends) and its necessary conditions by the minimum principle, as a
//!   two-point boundary value problem in the state and costate.
//! - [`bvp`]: a general collocation solver for `y' = f(t, y, p)`, `bc(y(a), y(b), p) = 0`.

pub mod bvp;
pub mod model;
pub mod ocp;
