//! Joint acceleration limits `lower_j <= qddot_j <= upper_j`.

use crate::Real;
use crate::constraint::{Constraint, PathPoint, Scratch, check_bounds};
use crate::error::Result;
use crate::rows::{Discretization, Order, Row, SpeedDependence};
use tandem_model::Model;

/// `lower_j <= q'_j u + q''_j x <= upper_j` (rad/s^2 or m/s^2), by default with toppra's
/// interpolation discretization.
#[derive(Clone, Debug)]
pub struct JointAcceleration {
    names: Vec<String>,
    lower: Vec<Real>,
    upper: Vec<Real>,
    discretization: Discretization,
}

impl JointAcceleration {
    /// Limits (length dof each; infinite entries mean no limit).
    pub fn new(
        names: Vec<String>,
        lower: Vec<Real>,
        upper: Vec<Real>,
        discretization: Discretization,
    ) -> Self {
        Self {
            names,
            lower,
            upper,
            discretization,
        }
    }

    /// Symmetric limits `|qddot_j| <= amax_j`, interpolation discretization.
    pub fn symmetric(names: Vec<String>, amax: &[Real]) -> Self {
        Self::new(
            names,
            amax.iter().map(|v| -v).collect(),
            amax.to_vec(),
            Discretization::Interpolation,
        )
    }

    /// The model's acceleration limits `|qddot_j| <= acceleration_j` (rad/s^2 or m/s^2, length
    /// dof, in the model's joint order and with its joint names), imposed with
    /// `discretization`. A joint the robot description gives no acceleration limit has an
    /// infinite one: no limit (as in [`super::JointTorque::from_model`]). URDF files carry
    /// acceleration limits only as URDF 1.2's `acceleration` attribute; TOML model files as
    /// `limits.acceleration`.
    pub fn from_model(model: &Model, discretization: Discretization) -> Self {
        let upper: Vec<Real> = model
            .bodies()
            .iter()
            .map(|b| b.joint.limits.acceleration)
            .collect();
        let lower = upper.iter().map(|v| -v).collect();
        Self::new(model.joint_names(), lower, upper, discretization)
    }

    /// The bounds (rad/s^2), lower and upper.
    pub fn bounds(&self) -> (&[Real], &[Real]) {
        (&self.lower, &self.upper)
    }
}

impl Constraint for JointAcceleration {
    fn name(&self) -> &str {
        "joint_acceleration"
    }

    fn num_rows(&self) -> usize {
        self.names.len()
    }

    fn row_label(&self, k: usize) -> String {
        self.names.get(k).cloned().unwrap_or_default()
    }

    fn order(&self) -> Order {
        Order::Second
    }

    fn discretization(&self) -> Discretization {
        self.discretization
    }

    fn check(&self, dof: usize) -> Result<()> {
        check_bounds("joint_acceleration", &self.lower, &self.upper, dof)
    }

    fn eval(
        &self,
        point: &PathPoint,
        _scratch: &mut Scratch,
        rows: &mut [Row],
        _speed: &mut [Option<SpeedDependence>],
    ) -> Result<()> {
        for (j, row) in rows.iter_mut().enumerate() {
            *row = Row {
                a: point.dq[j],
                b: point.ddq[j],
                c: 0.0,
                lo: self.lower[j],
                hi: self.upper[j],
            };
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_limits_are_the_joints_acceleration_limits() {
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
            type = "revolute"
            limits = { acceleration = 4.0 }
            link = { name = "lb", length = 0.5, mass = 1.0 }
            "#,
        )
        .unwrap();
        for d in [Discretization::Collocation, Discretization::Interpolation] {
            let c = JointAcceleration::from_model(&model, d);
            assert_eq!(c.bounds(), (&[-10.0, -4.0][..], &[10.0, 4.0][..]));
            assert_eq!(c.discretization(), d);
            assert_eq!((c.row_label(0), c.row_label(1)), ("a".into(), "b".into()));
            c.check(2).unwrap();
            assert!(c.check(1).is_err());
        }
        // A joint without an acceleration limit gets none.
        let free = tandem_model::model_from_toml_str(
            r#"
            name = "one"
            [[joint]]
            name = "a"
            type = "revolute"
            link = { name = "la", length = 1.0, mass = 1.0 }
            "#,
        )
        .unwrap();
        let c = JointAcceleration::from_model(&free, Discretization::Interpolation);
        assert_eq!(
            c.bounds(),
            (&[Real::NEG_INFINITY][..], &[Real::INFINITY][..])
        );
    }
}
