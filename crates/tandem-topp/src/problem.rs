//! A time-optimal path parameterization problem: a path, constraints, boundary speeds.

use crate::Real;
use crate::constraint::Constraint;
use crate::error::{Result, ToppError};
use crate::rows::RowId;
use std::sync::Arc;
use tandem_model::Model;
use tandem_path::Path;

/// Everything a planner needs: the joint path, the constraints along it and the path speeds
/// at its ends.
#[derive(Clone)]
pub struct Problem {
    /// The joint path `q(s)`, `s` in its domain.
    pub path: Arc<dyn Path>,
    /// The constraints.
    pub constraints: Vec<Arc<dyn Constraint>>,
    /// Path speed `sdot` at the start of the domain (>= 0).
    pub sd_start: Real,
    /// Path speed `sdot` at the end of the domain (>= 0).
    pub sd_end: Real,
    /// The robot, when the problem has one (trajectories use it for torques).
    pub model: Option<Arc<Model>>,
    /// Joint names (length dof), for messages and outputs.
    pub joint_names: Vec<String>,
}

impl Problem {
    /// A rest-to-rest problem on `path` with no constraints yet.
    pub fn new(path: Arc<dyn Path>) -> Self {
        let n = path.dof();
        Self {
            path,
            constraints: Vec::new(),
            sd_start: 0.0,
            sd_end: 0.0,
            model: None,
            joint_names: (0..n).map(|j| format!("joint{j}")).collect(),
        }
    }

    /// Sets the robot (and takes its joint names).
    pub fn with_model(mut self, model: Arc<Model>) -> Self {
        self.joint_names = model.joint_names();
        self.model = Some(model);
        self
    }

    /// Adds a constraint.
    pub fn with_constraint(mut self, c: Arc<dyn Constraint>) -> Self {
        self.constraints.push(c);
        self
    }

    /// Sets the boundary path speeds (>= 0).
    pub fn with_boundary(mut self, sd_start: Real, sd_end: Real) -> Self {
        self.sd_start = sd_start;
        self.sd_end = sd_end;
        self
    }

    /// Number of joints of the path.
    pub fn dof(&self) -> usize {
        self.path.dof()
    }

    /// Checks sizes and values of everything; planners call it first.
    pub fn validate(&self) -> Result<()> {
        let dof = self.path.dof();
        for (what, v) in [("sd_start", self.sd_start), ("sd_end", self.sd_end)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ToppError::BadValue {
                    what: format!("boundary.{what}"),
                    value: v,
                    reason: "the path speed at an end must be finite and non-negative".into(),
                });
            }
        }
        if let Some(m) = &self.model
            && m.dof() != dof
        {
            return Err(ToppError::Dimension {
                what: format!("model '{}' joints", m.name()),
                expected: dof,
                got: m.dof(),
            });
        }
        if self.joint_names.len() != dof {
            return Err(ToppError::Dimension {
                what: "joint_names".into(),
                expected: dof,
                got: self.joint_names.len(),
            });
        }
        let (a, b) = self.path.domain();
        if !(a.is_finite() && b.is_finite() && a < b) {
            return Err(ToppError::Path(format!(
                "domain [{a}, {b}] is empty or not finite"
            )));
        }
        for c in &self.constraints {
            c.check(dof)?;
        }
        Ok(())
    }

    /// `"joint_torque[panda_joint2]"`-style name of a row.
    pub fn row_name(&self, id: RowId) -> String {
        match self.constraints.get(id.constraint) {
            Some(c) => format!("{}[{}]", c.name(), c.row_label(id.row)),
            None => format!("constraint #{}", id.constraint),
        }
    }

    /// Whether some constraint depends on the path speed (torque-speed laws, viscous
    /// friction).
    pub fn is_speed_dependent(&self) -> bool {
        self.constraints.iter().any(|c| c.is_speed_dependent())
    }
}
