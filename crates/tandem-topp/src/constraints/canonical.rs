//! A user-supplied constraint given directly in canonical form.

use crate::constraint::{Constraint, PathPoint, Scratch};
use crate::error::{Result, ToppError};
use crate::rows::{Discretization, Order, Row, SpeedDependence};
use std::sync::Arc;

/// Fills the canonical rows at a path point (one per label).
pub type RowFunction = Arc<dyn Fn(&PathPoint, &mut [Row]) + Send + Sync>;

/// Any limit the user can write as rows `lo <= a u + b x + c <= hi` of the path point.
#[derive(Clone)]
pub struct CanonicalConstraint {
    name: String,
    labels: Vec<String>,
    order: Order,
    discretization: Discretization,
    rows: RowFunction,
}

impl CanonicalConstraint {
    /// A constraint named `name` with one row per label, computed by `rows`. First-order
    /// constraints must produce `a = 0`.
    pub fn new(
        name: &str,
        labels: Vec<String>,
        order: Order,
        discretization: Discretization,
        rows: RowFunction,
    ) -> Self {
        Self {
            name: name.to_string(),
            labels,
            order,
            discretization,
            rows,
        }
    }
}

impl Constraint for CanonicalConstraint {
    fn name(&self) -> &str {
        &self.name
    }

    fn num_rows(&self) -> usize {
        self.labels.len()
    }

    fn row_label(&self, k: usize) -> String {
        self.labels.get(k).cloned().unwrap_or_default()
    }

    fn order(&self) -> Order {
        self.order
    }

    fn discretization(&self) -> Discretization {
        self.discretization
    }

    fn check(&self, _dof: usize) -> Result<()> {
        Ok(())
    }

    fn eval(
        &self,
        point: &PathPoint,
        _scratch: &mut Scratch,
        rows: &mut [Row],
        _speed: &mut [Option<SpeedDependence>],
    ) -> Result<()> {
        (self.rows)(point, rows);
        for (k, r) in rows.iter().enumerate() {
            if [r.a, r.b, r.c].iter().any(|v| !v.is_finite()) || r.lo.is_nan() || r.hi.is_nan() {
                return Err(ToppError::BadValue {
                    what: format!("{}[{}] at s = {}", self.name, self.row_label(k), point.s),
                    value: Real::NAN,
                    reason: "row coefficients must be finite and bounds not NaN".into(),
                });
            }
            if self.order == Order::First && r.a != 0.0 {
                return Err(ToppError::BadValue {
                    what: format!("{}[{}] at s = {}", self.name, self.row_label(k), point.s),
                    value: r.a,
                    reason: "a first-order constraint must have a = 0".into(),
                });
            }
        }
        Ok(())
    }
}

use crate::Real;
