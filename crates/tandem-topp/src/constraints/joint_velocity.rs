//! Joint velocity limits `lower_j <= qdot_j <= upper_j`, constant or varying along the path.

use crate::Real;
use crate::constraint::{Constraint, PathPoint, Scratch, check_bounds};
use crate::error::Result;
use crate::rows::{Order, Row, SpeedDependence};
use std::sync::Arc;
use tandem_model::Model;

/// Bounds of joint velocity as functions of `s`: writes `(lower, upper)` (each length dof, rad/s).
pub type VelocityProfile = Arc<dyn Fn(Real, &mut [Real], &mut [Real]) + Send + Sync>;

/// `lower_j <= q'_j(s) sdot <= upper_j` for every joint (rad/s or m/s). With `sdot >= 0` each
/// joint bounds `x` from above by `(upper / q')^2` (or `(lower / q')^2` when `q' < 0`).
#[derive(Clone)]
pub struct JointVelocity {
    names: Vec<String>,
    lower: Vec<Real>,
    upper: Vec<Real>,
    varying: Option<VelocityProfile>,
}

impl JointVelocity {
    /// Constant limits (length dof each; infinite entries mean no limit).
    pub fn new(names: Vec<String>, lower: Vec<Real>, upper: Vec<Real>) -> Self {
        Self {
            names,
            lower,
            upper,
            varying: None,
        }
    }

    /// Symmetric constant limits `|qdot_j| <= vmax_j`.
    pub fn symmetric(names: Vec<String>, vmax: &[Real]) -> Self {
        Self::new(names, vmax.iter().map(|v| -v).collect(), vmax.to_vec())
    }

    /// The model's velocity limits `|qdot_j| <= velocity_j` (rad/s or m/s, length dof, in the
    /// model's joint order and with its joint names). A joint the robot description gives no
    /// velocity limit has an infinite one: no limit (as in [`super::JointTorque::from_model`]).
    pub fn from_model(model: &Model) -> Self {
        let vmax: Vec<Real> = model
            .bodies()
            .iter()
            .map(|b| b.joint.limits.velocity)
            .collect();
        Self::symmetric(model.joint_names(), &vmax)
    }

    /// Limits that vary along the path: `profile(s, lower, upper)` fills both (length dof).
    pub fn path_varying(names: Vec<String>, profile: VelocityProfile) -> Self {
        let n = names.len();
        Self {
            names,
            lower: vec![Real::NEG_INFINITY; n],
            upper: vec![Real::INFINITY; n],
            varying: Some(profile),
        }
    }

    /// The path-varying bounds, if any (then [`JointVelocity::bounds`] are infinite).
    pub fn profile(&self) -> Option<&VelocityProfile> {
        self.varying.as_ref()
    }

    /// The constant bounds (rad/s), lower and upper.
    pub fn bounds(&self) -> (&[Real], &[Real]) {
        (&self.lower, &self.upper)
    }
}

/// The first-order row of `lower <= dq * sdot <= upper` in terms of `x = sdot^2` (with
/// `sdot >= 0`): `b = dq^2` and bounds `lo <= dq^2 x <= hi`, the squares of the bounds on the
/// joint speed that the path direction meets (no division needed).
pub(crate) fn speed_row(dq: Real, lower: Real, upper: Real) -> Row {
    if dq == 0.0 {
        // The joint does not move here: the limit holds iff it admits zero speed.
        return Row {
            a: 0.0,
            b: 0.0,
            c: 0.0,
            lo: lower,
            hi: upper,
        };
    }
    // Moving forward along the path moves the joint towards `upper` (dq > 0) or `lower`.
    let (toward, away) = if dq > 0.0 {
        (upper, lower)
    } else {
        (-lower, -upper)
    };
    let b = dq * dq;
    if toward < 0.0 {
        // No non-negative path speed satisfies the limit: an infeasible row.
        return Row {
            a: 0.0,
            b,
            c: 0.0,
            lo: Real::INFINITY,
            hi: Real::NEG_INFINITY,
        };
    }
    let lo = if away > 0.0 { away * away } else { 0.0 };
    Row {
        a: 0.0,
        b,
        c: 0.0,
        lo,
        hi: toward * toward,
    }
}

impl Constraint for JointVelocity {
    fn name(&self) -> &str {
        "joint_velocity"
    }

    fn num_rows(&self) -> usize {
        self.names.len()
    }

    fn row_label(&self, k: usize) -> String {
        self.names.get(k).cloned().unwrap_or_default()
    }

    fn order(&self) -> Order {
        Order::First
    }

    fn check(&self, dof: usize) -> Result<()> {
        check_bounds("joint_velocity", &self.lower, &self.upper, dof)
    }

    fn new_scratch(&self) -> Scratch {
        Box::new((vec![0.0; self.names.len()], vec![0.0; self.names.len()]))
    }

    fn eval(
        &self,
        point: &PathPoint,
        scratch: &mut Scratch,
        rows: &mut [Row],
        _speed: &mut [Option<SpeedDependence>],
    ) -> Result<()> {
        let (lower, upper): (&[Real], &[Real]) = match (
            &self.varying,
            scratch.downcast_mut::<(Vec<Real>, Vec<Real>)>(),
        ) {
            (Some(f), Some((lo, hi))) => {
                f(point.s, lo, hi);
                (lo, hi)
            }
            _ => (&self.lower, &self.upper),
        };
        for (j, row) in rows.iter_mut().enumerate() {
            *row = speed_row(point.dq[j], lower[j], upper[j]);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rows::first_order_interval;

    #[test]
    fn model_limits_are_the_joints_velocity_limits() {
        let model = tandem_model::model_from_toml_str(
            r#"
            name = "two"
            [[joint]]
            name = "a"
            type = "revolute"
            limits = { velocity = 2.0, acceleration = 10.0, effort = 50.0 }
            link = { name = "la", length = 1.0, mass = 1.0 }
            [[joint]]
            name = "b"
            type = "prismatic"
            link = { name = "lb", length = 0.5, mass = 1.0 }
            "#,
        )
        .unwrap();
        let c = JointVelocity::from_model(&model);
        assert_eq!(c.bounds().0, &[-2.0, Real::NEG_INFINITY]);
        assert_eq!(c.bounds().1, &[2.0, Real::INFINITY]);
        assert_eq!(c.num_rows(), 2);
        assert_eq!((c.row_label(0), c.row_label(1)), ("a".into(), "b".into()));
        c.check(2).unwrap();
        assert!(c.check(3).is_err());
        // The row of joint a where q' = 4: sdot <= 2 / 4.
        let mut rows = vec![speed_row(0.0, 0.0, 0.0); 2];
        let point = PathPoint {
            s: 0.3,
            q: &[0.0, 0.0],
            dq: &[4.0, 1.0],
            ddq: &[0.0, 0.0],
        };
        c.eval(&point, &mut c.new_scratch(), &mut rows, &mut [None, None])
            .unwrap();
        assert_eq!(first_order_interval(&rows[0]), (0.0, 0.25));
        assert!(first_order_interval(&rows[1]).1.is_infinite());
    }

    #[test]
    fn speed_rows_bound_the_squared_path_speed() {
        // qdot = 2 sdot in [-1, 3]: sdot <= 1.5.
        let (lo, hi) = first_order_interval(&speed_row(2.0, -1.0, 3.0));
        assert_eq!((lo, hi), (0.0, 2.25));
        // qdot = -2 sdot in [-1, 3]: sdot <= 0.5.
        let (lo, hi) = first_order_interval(&speed_row(-2.0, -1.0, 3.0));
        assert_eq!((lo, hi), (0.0, 0.25));
        // qdot = 2 sdot in [1, 3]: 0.5 <= sdot <= 1.5.
        let (lo, hi) = first_order_interval(&speed_row(2.0, 1.0, 3.0));
        assert_eq!((lo, hi), (0.25, 2.25));
        // qdot = 2 sdot in [-3, -1]: impossible with sdot >= 0.
        let (lo, hi) = first_order_interval(&speed_row(2.0, -3.0, -1.0));
        assert!(lo > hi);
        // A joint at rest: fine iff 0 is allowed.
        let (lo, hi) = first_order_interval(&speed_row(0.0, -1.0, 1.0));
        assert!(lo <= 0.0 && hi.is_infinite());
        let (lo, hi) = first_order_interval(&speed_row(0.0, 0.5, 1.0));
        assert!(lo > hi);
    }
}
