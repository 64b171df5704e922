//! The constraint contract: every limit turns a path point into canonical rows.

use crate::Real;
use crate::error::Result;
use crate::rows::{Discretization, Order, Row, SpeedDependence};
use std::any::Any;

/// A path point as constraints see it: `s` and the joint path's `q`, `q'`, `q''` there (each of
/// the path's dof).
#[derive(Clone, Copy, Debug)]
pub struct PathPoint<'a> {
    /// Path parameter.
    pub s: Real,
    /// Joint positions `q(s)` (rad or m).
    pub q: &'a [Real],
    /// `q'(s) = dq/ds`.
    pub dq: &'a [Real],
    /// `q''(s) = d^2q/ds^2`.
    pub ddq: &'a [Real],
}

/// Per-constraint scratch space (model buffers and the like), created once per evaluator.
pub type Scratch = Box<dyn Any + Send>;

/// Access to a constraint's concrete type (the checker reads typed limits this way).
pub trait AsAny {
    /// `self` as `Any`, for downcasting to the concrete constraint type.
    fn as_any(&self) -> &dyn Any;
}

impl<T: Any> AsAny for T {
    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// A limit on the motion along the path, in the canonical form `lo <= a u + b x + c <= hi` per
/// row (see [`crate::rows`]). One type per file in [`crate::constraints`].
pub trait Constraint: AsAny + Send + Sync {
    /// Short name, e.g. `"joint_torque"`.
    fn name(&self) -> &str;

    /// Rows per path point.
    fn num_rows(&self) -> usize;

    /// What row `k` concerns (a joint or frame name).
    fn row_label(&self, k: usize) -> String;

    /// First-order constraints (velocity-type) have `a = 0` everywhere.
    fn order(&self) -> Order;

    /// How the rows are imposed on a stage (ignored for first-order constraints, which hold
    /// at every gridpoint).
    fn discretization(&self) -> Discretization {
        Discretization::Collocation
    }

    /// Whether rows carry a [`SpeedDependence`] (then RA cannot use them exactly).
    fn is_speed_dependent(&self) -> bool {
        false
    }

    /// Checks the constraint against the path's number of joints.
    fn check(&self, dof: usize) -> Result<()>;

    /// Scratch space for [`Constraint::eval`].
    fn new_scratch(&self) -> Scratch {
        Box::new(())
    }

    /// Writes the rows at `point` into `rows` (length [`Constraint::num_rows`]) and, for
    /// speed-dependent constraints, their speed terms into `speed` (same length).
    fn eval(
        &self,
        point: &PathPoint,
        scratch: &mut Scratch,
        rows: &mut [Row],
        speed: &mut [Option<SpeedDependence>],
    ) -> Result<()>;
}

/// Checks that a per-joint vector has the path's length and finite (or infinite, if allowed)
/// entries; `what` names the field.
pub(crate) fn check_joint_vector(
    what: &str,
    v: &[Real],
    dof: usize,
    allow_infinite: bool,
) -> Result<()> {
    if v.len() != dof {
        return Err(crate::ToppError::Dimension {
            what: what.to_string(),
            expected: dof,
            got: v.len(),
        });
    }
    for (i, &x) in v.iter().enumerate() {
        if x.is_nan() || (!allow_infinite && x.is_infinite()) {
            return Err(crate::ToppError::BadValue {
                what: format!("{what}[{i}]"),
                value: x,
                reason: "must be a finite number".into(),
            });
        }
    }
    Ok(())
}

/// Checks a pair of per-joint bounds: lengths, no NaN, `lower <= upper`.
pub(crate) fn check_bounds(name: &str, lower: &[Real], upper: &[Real], dof: usize) -> Result<()> {
    check_joint_vector(&format!("{name}.lower"), lower, dof, true)?;
    check_joint_vector(&format!("{name}.upper"), upper, dof, true)?;
    for (i, (l, u)) in lower.iter().zip(upper).enumerate() {
        if l > u {
            return Err(crate::ToppError::BadValue {
                what: format!("{name}.lower[{i}]"),
                value: *l,
                reason: format!("is above {name}.upper[{i}] = {u}"),
            });
        }
    }
    Ok(())
}
