//! A limit on the linear speed of a frame's origin.

use crate::Real;
use crate::constraint::{Constraint, PathPoint, Scratch};
use crate::error::{Result, ToppError};
use crate::rows::{Order, Row, SpeedDependence};
use std::sync::Arc;
use tandem_model::{Data, FrameId, Model, frame_jacobian};

/// `|v_frame| <= max_speed` (m/s) for the linear velocity of a frame's origin,
/// `v = J_lin(q) q' sdot`: the first-order row `|J_lin q'|^2 x <= max_speed^2`.
#[derive(Clone)]
pub struct CartesianSpeed {
    model: Arc<Model>,
    frame: FrameId,
    max_speed: Real,
}

impl CartesianSpeed {
    /// The limit `max_speed` (m/s, > 0) on `frame` of `model`.
    pub fn new(model: Arc<Model>, frame: FrameId, max_speed: Real) -> Self {
        Self {
            model,
            frame,
            max_speed,
        }
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The frame and its speed limit (m/s).
    pub fn limit(&self) -> (FrameId, Real) {
        (self.frame, self.max_speed)
    }
}

impl Constraint for CartesianSpeed {
    fn name(&self) -> &str {
        "cartesian_speed"
    }

    fn num_rows(&self) -> usize {
        1
    }

    fn row_label(&self, _k: usize) -> String {
        self.model
            .frame(self.frame)
            .map(|f| f.name.clone())
            .unwrap_or_default()
    }

    fn order(&self) -> Order {
        Order::First
    }

    fn check(&self, dof: usize) -> Result<()> {
        if self.model.dof() != dof {
            return Err(ToppError::Dimension {
                what: format!("cartesian_speed: model '{}' joints", self.model.name()),
                expected: dof,
                got: self.model.dof(),
            });
        }
        self.model.frame(self.frame)?;
        if self.max_speed.is_nan() || self.max_speed <= 0.0 {
            return Err(ToppError::BadValue {
                what: format!("cartesian_speed.max_speed ({})", self.row_label(0)),
                value: self.max_speed,
                reason: "must be positive".into(),
            });
        }
        Ok(())
    }

    fn new_scratch(&self) -> Scratch {
        Box::new(self.model.create_data())
    }

    fn eval(
        &self,
        point: &PathPoint,
        scratch: &mut Scratch,
        rows: &mut [Row],
        _speed: &mut [Option<SpeedDependence>],
    ) -> Result<()> {
        let data = scratch.downcast_mut::<Data>().ok_or_else(|| {
            ToppError::Unsupported("cartesian_speed: scratch of another constraint".into())
        })?;
        let jac = frame_jacobian(&self.model, data, point.q, self.frame)?;
        let mut v2 = 0.0;
        for r in 0..3 {
            let v: Real = (0..point.dq.len()).map(|j| jac[(r, j)] * point.dq[j]).sum();
            v2 += v * v;
        }
        rows[0] = Row {
            a: 0.0,
            b: v2,
            c: 0.0,
            lo: Real::NEG_INFINITY,
            hi: self.max_speed * self.max_speed,
        };
        Ok(())
    }
}
