//! Joint torque limits through the model's inverse dynamics, with actuator friction and
//! torque-speed laws.

use crate::Real;
use crate::constraint::{Constraint, PathPoint, Scratch, check_bounds};
use crate::error::{Result, ToppError};
use crate::rows::{Discretization, Order, Row, SpeedDependence};
use std::sync::Arc;
use tandem_model::{Data, Model, path_torque_coefficients};

/// Options of [`JointTorque`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueOptions {
    /// Discretization; default collocation (toppra's default for torque).
    pub discretization: Discretization,
    /// Include the model's viscous and Coulomb friction in the drive torque. Default true.
    pub friction: bool,
    /// Use the model's torque-speed laws (needs symmetric limits). Default true.
    pub speed_law: bool,
}

impl Default for TorqueOptions {
    fn default() -> Self {
        Self {
            discretization: Discretization::Collocation,
            friction: true,
            speed_law: true,
        }
    }
}

/// `lower_j <= tau_j <= upper_j` with `tau = a(s) u + b(s) x + c(s)` from three Newton-Euler
/// sweeps per point (`a = M q'`, `b = M q'' + C(q, q') q'`, `c = g`, rotor inertia included),
/// plus the drive's friction `viscous * qdot + coulomb * sign(qdot)` when enabled. With a
/// torque-speed law or viscous friction the rows depend on the path speed (see
/// [`SpeedDependence`]). Coulomb friction uses `sign(q'_j)` (the path speed is never negative).
#[derive(Clone)]
pub struct JointTorque {
    model: Arc<Model>,
    lower: Vec<Real>,
    upper: Vec<Real>,
    options: TorqueOptions,
}

struct TorqueScratch {
    data: Data,
    a: Vec<Real>,
    b: Vec<Real>,
    c: Vec<Real>,
}

impl JointTorque {
    /// Limits `lower`, `upper` (length dof, N m or N) on `model`'s joints.
    pub fn new(
        model: Arc<Model>,
        lower: Vec<Real>,
        upper: Vec<Real>,
        options: TorqueOptions,
    ) -> Self {
        Self {
            model,
            lower,
            upper,
            options,
        }
    }

    /// The model's effort limits `|tau_j| <= effort_j`.
    pub fn from_model(model: Arc<Model>, options: TorqueOptions) -> Self {
        let upper: Vec<Real> = model
            .bodies()
            .iter()
            .map(|b| b.joint.limits.effort)
            .collect();
        let lower = upper.iter().map(|u| -u).collect();
        Self::new(model, lower, upper, options)
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The static bounds (N m), lower and upper.
    pub fn bounds(&self) -> (&[Real], &[Real]) {
        (&self.lower, &self.upper)
    }

    /// The options.
    pub fn options(&self) -> &TorqueOptions {
        &self.options
    }

    fn joint_speed_dependence(&self, j: usize, dq: Real) -> Option<SpeedDependence> {
        let act = self.model.joint(j).actuator;
        let viscous = if self.options.friction {
            act.viscous_friction
        } else {
            0.0
        };
        let law =
            (self.options.speed_law && act.is_speed_dependent()).then_some((act, self.upper[j]));
        (viscous != 0.0 || law.is_some()).then_some(SpeedDependence { dq, viscous, law })
    }
}

impl Constraint for JointTorque {
    fn name(&self) -> &str {
        "joint_torque"
    }

    fn num_rows(&self) -> usize {
        self.model.dof()
    }

    fn row_label(&self, k: usize) -> String {
        self.model
            .bodies()
            .get(k)
            .map(|b| b.joint.name.clone())
            .unwrap_or_default()
    }

    fn order(&self) -> Order {
        Order::Second
    }

    fn discretization(&self) -> Discretization {
        self.options.discretization
    }

    fn is_speed_dependent(&self) -> bool {
        (0..self.model.dof()).any(|j| self.joint_speed_dependence(j, 1.0).is_some())
    }

    fn check(&self, dof: usize) -> Result<()> {
        if self.model.dof() != dof {
            return Err(ToppError::Dimension {
                what: format!("joint_torque: model '{}' joints", self.model.name()),
                expected: dof,
                got: self.model.dof(),
            });
        }
        check_bounds("joint_torque", &self.lower, &self.upper, dof)?;
        if self.options.speed_law {
            for j in 0..dof {
                let act = self.model.joint(j).actuator;
                if act.is_speed_dependent() && self.lower[j] != -self.upper[j] {
                    return Err(ToppError::BadValue {
                        what: format!("joint_torque.lower[{j}] ({})", self.row_label(j)),
                        value: self.lower[j],
                        reason: format!(
                            "a torque-speed law needs symmetric limits (upper is {})",
                            self.upper[j]
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    fn new_scratch(&self) -> Scratch {
        let n = self.model.dof();
        Box::new(TorqueScratch {
            data: self.model.create_data(),
            a: vec![0.0; n],
            b: vec![0.0; n],
            c: vec![0.0; n],
        })
    }

    fn eval(
        &self,
        point: &PathPoint,
        scratch: &mut Scratch,
        rows: &mut [Row],
        speed: &mut [Option<SpeedDependence>],
    ) -> Result<()> {
        let ws = scratch.downcast_mut::<TorqueScratch>().ok_or_else(|| {
            ToppError::Unsupported("joint_torque: scratch of another constraint".into())
        })?;
        path_torque_coefficients(
            &self.model,
            &mut ws.data,
            point.q,
            point.dq,
            point.ddq,
            &mut ws.a,
            &mut ws.b,
            &mut ws.c,
        )?;
        for (j, row) in rows.iter_mut().enumerate() {
            let mut c = ws.c[j];
            if self.options.friction {
                let coulomb = self.model.joint(j).actuator.coulomb_friction;
                c += coulomb * point.dq[j].signum() * Real::from(point.dq[j] != 0.0);
            }
            *row = Row {
                a: ws.a[j],
                b: ws.b[j],
                c,
                lo: self.lower[j],
                hi: self.upper[j],
            };
            speed[j] = self.joint_speed_dependence(j, point.dq[j]);
        }
        Ok(())
    }
}
