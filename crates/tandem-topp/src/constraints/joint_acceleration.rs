//! Joint acceleration limits `lower_j <= qddot_j <= upper_j`.

use crate::Real;
use crate::constraint::{Constraint, PathPoint, Scratch, check_bounds};
use crate::error::Result;
use crate::rows::{Discretization, Order, Row, SpeedDependence};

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
