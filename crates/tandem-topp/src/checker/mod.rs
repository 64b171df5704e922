//! The independent checker: re-evaluates every limit on a trajectory sampled in time, or on
//! samples made elsewhere, and reports the worst normalized violation per limit and where.
//!
//! It knows nothing about the planners. From a [`Trajectory`] it takes `q`, `qdot`, `qddot`
//! (and `s`, `sdot`, `sddot`) at each time, then recomputes the limited quantities itself: joint
//! velocity and acceleration directly, joint torque with the limit's model's RNEA
//! (`tandem_model::rnea`, + `Model::friction_torques` when the torque limit includes friction,
//! against the torque-speed law's bounds at the sampled joint speed), Cartesian speed with the
//! model's kinematics (`tandem_model::frame_velocity`), and a generic canonical constraint
//! through its rows `a u + b x + c` at the sampled `(s, u = sddot, x = sdot^2)`.
//!
//! # Where it looks
//!
//! * **At the gridpoints**: exactly at every gridpoint time, with the one-sided states the
//!   discretized problem imposes: the state `(s_i, sdot(t_i), sddot(t_i+))` of the stage that
//!   starts there, for every limit; and the state of the stage that ends there for
//!   velocity-type limits and for second-order limits with interpolation discretization (which
//!   the planners impose at `s_(i+1)` with `u_i`). A planner's profile under
//!   [`crate::trajectory::Parameterization::ConstantAcceleration`] must show no violation here
//!   beyond its tolerance.
//! * **Between the gridpoints**: on a uniform time grid (a user `dt`, or
//!   `max(min_samples, samples_per_stage * N)` samples; samples that fall on a gridpoint time
//!   are left to the first figure), plus the end-of-stage states of collocated second-order
//!   limits (the closure of the stage interior, where a collocated limit is usually worst).
//! * **External samples** ([`check_samples`], what `tandem check` uses): every sample, one
//!   figure. Missing `qdot`/`qddot` are computed by finite differences (see [`Derivative`]).
//!   Canonical constraints need `s`, `sdot` and `sddot` columns (and the path); without them
//!   they are listed as skipped.
//!
//! # Positions and boundary speeds
//!
//! Joint ranges ([`Limit::JointPosition`]; [`Limits::from_problem`] adds the model's) are
//! checked like the other limits; the planners do not impose them, so a violation means the
//! path leaves a range. The joint speeds at the first and the last state are compared with
//! those the boundary path speeds give ([`BoundarySpeeds`]; the report's `boundary`); a
//! deviation above the tolerance, as a fraction of the joint's speed limit, fails the check.
//! External samples need their `qdot` columns for it (one-sided differences at the ends are
//! off by about `qddot dt / 2`).
//!
//! # Normalization
//!
//! For a value `v` with bounds `lo <= v <= hi`: utilization
//! `max(0, 1 + max((v - hi) / |hi|, (lo - v) / |lo|))` (terms of infinite bounds left out; a row
//! without finite bounds has utilization 0) and violation `max(0, utilization - 1)`. For
//! symmetric limits this is `|v| / limit` and `max(0, |v| / limit - 1)`; 1 means at the limit.
//! Joint positions are scaled by the half-width of their range (0 at its centre, 1 at an end). A
//! zero bound is scaled by the other bound's magnitude (or 1 when both are zero). Torques under a
//! torque-speed law are scaled by the static (stall) bounds, since the speed-dependent bound
//! can be zero. Cartesian speed: `|v| / max_speed`. For the rows of a first-order canonical
//! constraint of the form `b x <= hi` (`b >= 0`, `lo <= 0`, `c = 0`), the utilization is the
//! fraction of the admissible path speed, `sqrt(b x / hi)`.
//!
//! # Which limits: [`Limits`]
//!
//! The checker reads an explicit, plain description of the limits ([`Limit`]).
//! [`Limits::from_problem`] recognizes the built-in constraint types through
//! [`Constraint::as_any`](crate::AsAny::as_any) and checks them by independent recomputation
//! (RNEA, kinematics); any other constraint (user-supplied canonical rows, constraints applied
//! to a device's joints of a larger system) is checked through its canonical rows
//! ([`Limit::Rows`]), which is exact but reuses the constraint's own row formulas; the report
//! says which kind each limit got. A [`Limits`] can also be built by hand ([`Limits::push`]),
//! e.g. from a scenario file.
//!
//! [`Trajectory`]: crate::trajectory::Trajectory
//!
//! # Layout
//!
//! `limits.rs` (the limit model), `settings.rs` (sampling density, tolerance), `engine.rs`
//! (every limit evaluated at a state; the check of a trajectory at and between its
//! gridpoints), `report.rs` (report types and figures), `text.rs` (the report for a terminal),
//! `samples.rs` (external samples: CSV, validation, their check) and `differences.rs` (finite
//! differences for missing derivatives).

mod differences;
mod engine;
mod limits;
mod report;
mod samples;
mod settings;
mod text;

pub(crate) use engine::bound_scale;
pub use engine::{StageExcess, check_trajectory, check_trajectory_by_stage};
pub use limits::{
    BoundarySpeeds, BoundedValue, Limit, LimitKind, Limits, SampledState, StateLimit,
};
pub use report::{
    BoundaryReport, CheckReport, CheckSource, Derivative, Derivatives, EndSpeed, Evaluated,
    Extreme, Figures, KindFigures, LimitReport, Skipped, Worst,
};
pub use samples::{ExternalSamples, check_samples};
pub use settings::{
    CheckSettings, DEFAULT_MIN_SAMPLES, DEFAULT_SAMPLES_PER_STAGE, DEFAULT_TOLERANCE,
    DENSE_MAX_SAMPLES, DENSE_MIN_SAMPLES, DENSE_SAMPLES_PER_STAGE, dense_samples,
};
