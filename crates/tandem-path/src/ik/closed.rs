//! What the closed-form 3-joint solvers ([`super::Planar3RIk`], [`super::YppIk`]) share: a task
//! vector of length 3 with a square Jacobian, solved on a fixed elbow branch.

#[cfg(doc)]
use super::IkSolver;
use crate::Real;
use nalgebra::{Matrix3, Vector3};

/// A 3-joint arm with a closed-form inverse for a task vector of length 3; [`closed_form_ik`]
/// makes it an [`IkSolver`] with no workspace.
pub(crate) trait ClosedForm3: Send + Sync {
    /// Breakpoints of the task path, increasing, in (0, 1).
    fn task_breakpoints(&self) -> Vec<Real>;

    /// Task `(x, x', x'')` at `s`; `left` takes the limits from the left at breakpoints.
    fn task(&self, s: Real, left: bool) -> [Vector3<Real>; 3];

    /// The closed-form inverse (rad, principal values) reaching task `x`, or why it fails.
    fn inverse(&self, x: &Vector3<Real>) -> std::result::Result<[Real; 3], String>;

    /// The 3 x 3 task Jacobian at `q` (rad).
    fn jacobian(&self, q: &[Real; 3]) -> Matrix3<Real>;

    /// `J'(q, v) v`: the task acceleration at zero joint acceleration.
    fn jacobian_dot_times_v(&self, q: &[Real; 3], v: &[Real; 3]) -> Vector3<Real>;

    /// Task-space error of `q` from task `x` (m, or rad for an angle).
    fn task_error(&self, q: &[Real; 3], x: &Vector3<Real>) -> Real;
}

/// `impl IkSolver for $t` through its [`ClosedForm3`] methods (a macro rather than a blanket
/// impl, so that the solver's docs list the impl like any other). The invoking module imports
/// what the body names: `IkSolver`, `nearest_angle`, `PathError`, `Result`, `Real`.
macro_rules! closed_form_ik {
    ($t:ty) => {
        impl IkSolver for $t {
            type Workspace = ();

            fn dof(&self) -> usize {
                3
            }

            fn workspace(&self) {}

            fn breakpoints(&self) -> Vec<Real> {
                self.task_breakpoints()
            }

            fn predicts(&self) -> bool {
                false
            }

            fn solve(&self, _: &mut (), s: Real, near: &[Real], q: &mut [Real]) -> Result<()> {
                let [x, _, _] = self.task(s, false);
                let sol = self
                    .inverse(&x)
                    .map_err(|reason| PathError::Unreachable { s, reason })?;
                for j in 0..3 {
                    q[j] = nearest_angle(sol[j], near[j]);
                }
                Ok(())
            }

            fn velocity(
                &self,
                ws: &mut (),
                s: Real,
                left: bool,
                q: &[Real],
                dq: &mut [Real],
            ) -> Result<Real> {
                let mut ddq = [0.0; 3];
                self.rates(ws, s, left, q, dq, &mut ddq)
            }

            fn rates(
                &self,
                _: &mut (),
                s: Real,
                left: bool,
                q: &[Real],
                dq: &mut [Real],
                ddq: &mut [Real],
            ) -> Result<Real> {
                let [_, dx, ddx] = self.task(s, left);
                let q3 = [q[0], q[1], q[2]];
                let j = self.jacobian(&q3);
                let sigma = j.singular_values().min();
                let lu = j.lu();
                let singular = PathError::Singular {
                    s,
                    sigma_min: sigma,
                    tolerance: 0.0,
                };
                let v = lu.solve(&dx).ok_or(singular.clone())?;
                let rhs = ddx - self.jacobian_dot_times_v(&q3, &[v.x, v.y, v.z]);
                let a = lu.solve(&rhs).ok_or(singular)?;
                dq[..3].copy_from_slice(v.as_slice());
                ddq[..3].copy_from_slice(a.as_slice());
                Ok(sigma)
            }

            fn residual(&self, _: &mut (), s: Real, q: &[Real]) -> Result<Real> {
                let [x, _, _] = self.task(s, false);
                Ok(self.task_error(&[q[0], q[1], q[2]], &x))
            }
        }
    };
}
pub(crate) use closed_form_ik;
