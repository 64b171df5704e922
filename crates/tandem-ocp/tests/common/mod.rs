//! Systems shared by the optimal control tests.

#![allow(dead_code, missing_docs)]

use nalgebra::DMatrix;
use tandem_ocp::ocp::ControlSystem;

/// `x = [position, speed]`, `x' = [speed, u]`.
#[derive(Clone, Copy, Debug)]
pub struct DoubleIntegrator;

impl ControlSystem for DoubleIntegrator {
    fn state_len(&self) -> usize {
        2
    }
    fn control_len(&self) -> usize {
        1
    }
    fn dynamics(
        &self,
        _: f64,
        x: &[f64],
        u: &[f64],
        out: &mut [f64],
    ) -> tandem_ocp::ocp::Result<()> {
        out[0] = x[1];
        out[1] = u[0];
        Ok(())
    }
    fn input_matrix(&self, _: f64, _: &[f64], g: &mut DMatrix<f64>) -> tandem_ocp::ocp::Result<()> {
        g[(0, 0)] = 0.0;
        g[(1, 0)] = 1.0;
        Ok(())
    }
    fn state_jacobian(
        &self,
        _: f64,
        _: &[f64],
        _: &[f64],
        fx: &mut DMatrix<f64>,
    ) -> tandem_ocp::ocp::Result<()> {
        fx.fill(0.0);
        fx[(0, 1)] = 1.0;
        Ok(())
    }
}
