//! A planar arm on its prescribed base ([`MobileArm`]) as a [`ControlSystem`]: the state is
//! `x = [q_a; qd_a]` (joint angles and modal coordinates, then their rates; length `2 n_a`),
//! the control the joint torques (N m, one per link).

use super::{ControlSystem, Linearization, OcpError, Result};
use crate::model::{MobileArm, ModelError};
use nalgebra::DMatrix;

fn evaluation(t: f64, e: ModelError) -> OcpError {
    OcpError::Evaluation {
        t,
        reason: e.to_string(),
    }
}

impl ControlSystem for MobileArm {
    fn state_len(&self) -> usize {
        2 * self.arm.n_arm()
    }

    fn control_len(&self) -> usize {
        self.arm.n_links()
    }

    fn dynamics(&self, t: f64, x: &[f64], u: &[f64], out: &mut [f64]) -> Result<()> {
        let f = self
            .state_derivative(t, x, u)
            .map_err(|e| evaluation(t, e))?;
        out.copy_from_slice(f.as_slice());
        Ok(())
    }

    fn input_matrix(&self, t: f64, x: &[f64], g: &mut DMatrix<f64>) -> Result<()> {
        // G = [0; M_aa^-1 B_a]: the accelerations are affine in the torques.
        let na = self.arm.n_arm();
        let (q, _) = self
            .full_state(t, &x[..na], &x[na..])
            .map_err(|e| evaluation(t, e))?;
        let (maa, _) = self.arm.mass_blocks(&q).map_err(|e| evaluation(t, e))?;
        let chol = maa.cholesky().ok_or_else(|| OcpError::Evaluation {
            t,
            reason: "the arm's mass matrix is not positive definite".into(),
        })?;
        let mb = chol.solve(&self.arm.input_matrix());
        g.fill(0.0);
        g.view_mut((na, 0), (na, self.arm.n_links())).copy_from(&mb);
        Ok(())
    }

    fn state_jacobian(&self, t: f64, x: &[f64], u: &[f64], fx: &mut DMatrix<f64>) -> Result<()> {
        let j = self
            .state_jacobians(t, x, u)
            .map_err(|e| evaluation(t, e))?;
        fx.copy_from(&j.dfdx);
        Ok(())
    }

    fn costate_flow(
        &self,
        t: f64,
        x: &[f64],
        u: &[f64],
        lambda: &[f64],
        _fx: &mut DMatrix<f64>,
        out: &mut [f64],
    ) -> Result<()> {
        let flow = MobileArm::costate_flow(self, t, x, u, lambda).map_err(|e| evaluation(t, e))?;
        out.copy_from_slice(&flow);
        Ok(())
    }

    fn controlled_flow(
        &self,
        t: f64,
        x: &[f64],
        lambda: &[f64],
        g: &mut DMatrix<f64>,
        _fx: &mut DMatrix<f64>,
        control: &mut dyn FnMut(&DMatrix<f64>, &mut [f64]),
        u: &mut [f64],
        f: &mut [f64],
        flow: &mut [f64],
    ) -> Result<()> {
        MobileArm::controlled_flow(self, t, x, lambda, g, control, u, f, flow)
            .map_err(|e| evaluation(t, e))
    }

    fn linearize(
        &self,
        t: f64,
        x: &[f64],
        lambda: &[f64],
        control: &mut dyn FnMut(&DMatrix<f64>, &mut [f64]),
        u: &mut [f64],
        lin: &mut Linearization,
    ) -> Result<bool> {
        let j = MobileArm::linearize_with_control(self, t, x, lambda, control, u)
            .map_err(|e| evaluation(t, e))?;
        lin.f.copy_from_slice(j.f.as_slice());
        lin.fx.copy_from(&j.dfdx);
        lin.fu.copy_from(&j.dfdu);
        lin.lambda_fxx.copy_from(&j.lambda_fxx);
        lin.lambda_fxu.copy_from(&j.lambda_fxu);
        Ok(true)
    }
}
