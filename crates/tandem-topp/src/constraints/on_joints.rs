//! A constraint of one device applied to its joints within a larger system's path.

use crate::constraint::{Constraint, PathPoint, Scratch};
use crate::error::{Result, ToppError};
use crate::rows::{Discretization, Order, Row, SpeedDependence};
use std::ops::Range;
use std::sync::Arc;

/// Applies `inner` (written for a device with `joints.len()` joints) to the joints `joints` of a
/// system path, e.g. the table's two axes in a robot-and-table system whose path is a
/// `tandem_path::StackedPath`. Row labels are prefixed with the device name.
#[derive(Clone)]
pub struct OnJoints {
    device: String,
    joints: Range<usize>,
    inner: Arc<dyn Constraint>,
    name: String,
}

impl OnJoints {
    /// `inner` on the system joints `joints`, labelled with `device`.
    pub fn new(device: &str, joints: Range<usize>, inner: Arc<dyn Constraint>) -> Self {
        let name = inner.name().to_string();
        Self {
            device: device.to_string(),
            joints,
            inner,
            name,
        }
    }

    /// The wrapped constraint.
    pub fn inner(&self) -> &Arc<dyn Constraint> {
        &self.inner
    }

    /// The system joints it applies to.
    pub fn joints(&self) -> Range<usize> {
        self.joints.clone()
    }
}

impl Constraint for OnJoints {
    fn name(&self) -> &str {
        &self.name
    }

    fn num_rows(&self) -> usize {
        self.inner.num_rows()
    }

    fn row_label(&self, k: usize) -> String {
        format!("{}.{}", self.device, self.inner.row_label(k))
    }

    fn order(&self) -> Order {
        self.inner.order()
    }

    fn discretization(&self) -> Discretization {
        self.inner.discretization()
    }

    fn is_speed_dependent(&self) -> bool {
        self.inner.is_speed_dependent()
    }

    fn check(&self, dof: usize) -> Result<()> {
        if self.joints.end > dof || self.joints.start > self.joints.end {
            return Err(ToppError::Dimension {
                what: format!("joints {:?} of device '{}'", self.joints, self.device),
                expected: dof,
                got: self.joints.end,
            });
        }
        self.inner.check(self.joints.len())
    }

    fn new_scratch(&self) -> Scratch {
        self.inner.new_scratch()
    }

    fn eval(
        &self,
        point: &PathPoint,
        scratch: &mut Scratch,
        rows: &mut [Row],
        speed: &mut [Option<SpeedDependence>],
    ) -> Result<()> {
        let r = self.joints.clone();
        let sub = PathPoint {
            s: point.s,
            q: &point.q[r.clone()],
            dq: &point.dq[r.clone()],
            ddq: &point.ddq[r],
        };
        self.inner.eval(&sub, scratch, rows, speed)
    }
}
