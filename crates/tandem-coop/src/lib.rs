//! # tandem-coop
//!
//! Time-optimal motion of several arms carrying one object along a given object path (Moon &
//! Ahmad), for any number of arms and any arm model. User-level overview:
//! `docs/coop.md`; scenario files: `docs/scenarios.md (section "Scenario files: cooperating arms")`,
//! read by `tandem-scenario`, which builds a [`CoopSystem`] from a file.
//!
//! ## The pipeline
//!
//! * **System** ([`CoopSystemBuilder`] -> [`CoopSystem`]): arms ([`Arm`]: any `tandem-model`
//!   model with its base placed, a grasp frame, an [`ArmIk`]), a carried [`Object`] (mass,
//!   centre of mass, inertia), one [`Grasp`] per arm ([`Contact::Rigid`] or
//!   [`Contact::SoftPoint`], Definitions 2.1/2.2), the object's pose path (planar or spatial),
//!   the [`ForceModel`] and [`ForceLimit`]s. Building lifts each arm's grasp path by inverse
//!   kinematics (`tandem-path`: the closed-form planar 3R or numerical IK), checks that every
//!   grasp frame really sits on its grasp, decides planar or spatial wrenches
//!   ([`WrenchSpace`]) and that the grasps can balance any object wrench.
//! * **Dynamics at a path point** ([`CoopSystem::eval_point`] -> [`SystemPoint`]): per arm
//!   `tau_i = a_i u + b_i x + c_i + J_i^T F_i` (`path_torque_coefficients`, the grasp Jacobian
//!   mapping the arm's wrench at the object's centre of mass to joint torques, Coulomb friction
//!   in `c`); the object equation `sum_i F_i = P = H u + C1 x + C0` with the gyroscopic term
//!   `w x I w` of a rotating object ([`RequiredWrench`]); the path's tangent / normal / binormal
//!   frame of equation (8).
//! * **Rows** ([`build_rows`] -> [`PointRows`]): torques and the object equation eliminated.
//!   Free internal forces: `lo <= a u + b x + c + e . z <= hi` with `z` the internal-force
//!   variables left after solving the object equation for pivot force variables. Load shares
//!   (`F_i = alpha_i P + F_Ii`, the reading of "zero internal forces" in docs/coop.md):
//!   `lo <= a u + b x + c + alpha_i (p u + q x + r) <= hi`.
//! * **Admissible accelerations at `(s, x)`** ([`Bounder`]; [`CoopModel`] and [`CoopPoint`]
//!   make the system a `tandem_topp::phase::PhaseModel`): [`Engine::Lp`] (LPP: two dense LPs over `(u, z)`),
//!   [`Engine::LineSearch`] (OLD for two arms, Algorithms 4.1-4.4 in [`shares`]),
//!   [`Engine::Simplex`] (load shares for any number of arms, exact on the simplex).
//! * **Planners** ([`plan()`], [`CoopMethod`]): `lpp-ni` / `old-ni` integrate the phase plane
//!   with tandem-topp's NI over [`CoopModel`] ([`phase`]); `lpp-ra` is reachability with the forces as stage variables ([`ra::solve_ra_lp`]:
//!   one small LP over `(u, x, z)` per stage, warm-started) or, for load shares, whose stage set
//!   is not a polyhedron, the stage bounds by root finding ([`ra::solve_ra_bounds`]); `old` is
//!   the latter with OLD's line search.
//! * **Outputs** ([`report()`] -> [`CoopReport`], [`figure_data`]): joint states,
//!   torques against limits (recomputed independently with `rnea_with_wrenches`), end-effector
//!   and internal forces, load shares, binding limits, and a [`GridpointCheck`] (the object's
//!   Newton-Euler equation from the arms' own forward kinematics, torque and force limits).
//!   The JSON object `tandem solve --json` prints is the program's (tandem-cli).
//!
//! ## Readings and limits
//!
//! Under the reading of "zero internal forces" in docs/coop.md (each arm carries a non-negative share
//! of the required wrench) LPP's constraint set is OLD's: the paper's Lemma 4.1 holds by
//! construction, and LPP and OLD are two algorithms for one problem (the simplex search and the
//! line search). With free or limited internal forces (case 5.2) LPP is the paper's LP. The
//! share model's stage sets are bilinear in `(u, x, alpha)`, so reachability for them finds each
//! stage's bounds by root finding on the exact admissible interval, not by one LP. Torque
//! limits must be constant (no torque-speed laws, no viscous friction: they make the rows depend
//! on `sqrt(x)`).
//!
//! Brent's root finder ([`roots`]) is written here (a few dozen lines) rather than taken from a
//! crate: it needs a feasibility-bracket variant that maps inadmissible points to `-inf`.
//!
//! ```no_run
//! use tandem_coop::{CoopMethod, PlanSettings, plan};
//! use tandem_scenario::Scenario;
//! // The system of a scenario file (or built in code with `CoopSystemBuilder`).
//! let Scenario::Coop(s) = Scenario::load("scenarios/moon_ahmad_5_1.toml")? else {
//!     return Err("not a cooperative scenario".into());
//! };
//! let p = plan(&s.system, CoopMethod::LppRa, &PlanSettings::default())?;
//! println!("{:.1} ms", p.duration * 1e3); // 339.0 ms
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

// Numerical kernels index several arrays with one index; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

/// The floating-point type (= `tandem_model::Real`).
pub use tandem_model::Real;

mod arm;
pub mod certify;
pub mod check;
mod error;
pub mod figures;
mod forces;
pub mod grid;
pub mod lpp;
mod object;
pub mod oracle;
pub mod phase;
pub mod plan;
#[cfg(feature = "plots")]
pub mod plots;
pub mod ra;
pub mod report;
pub mod roots;
pub mod rows;
pub mod shares;
mod system;

pub use arm::{Arm, ArmIk, Contact, Grasp};
pub use error::{CoopError, Result};
pub use figures::{FigureData, figure_data};
pub use forces::{Component, ForceLimit, ForceModel, WrenchSpace};
pub use object::{MAX_COM_OFFSET, Object, ObjectPath, ObjectPoint, RequiredWrench};
pub use oracle::{Bounder, Engine, OneBound, PointBounds};
pub use phase::{CoopModel, CoopPoint};
pub use plan::{CoopMethod, CoopPlan, PlanSettings, engine_for, plan, plan_with};
pub use report::{
    CoopReport, GridpointCheck, GridpointState, ReportSettings, choose_forces, max_velocity_curve,
    report,
};
pub use rows::{CoopRow, ForceMap, LimitId, PointRows, build_rows};
pub use shares::OldAlgorithm;
pub use system::{ArmPoint, BuildSettings, CoopSystem, CoopSystemBuilder, SystemPoint, Workspace};
