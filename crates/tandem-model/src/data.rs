//! Workspace buffers for the dynamics algorithms.

use crate::spatial::{Force, Motion, SpatialInertia, Transform};
use crate::{Model, Real};
use nalgebra::{DMatrix, Matrix6xX};

/// Every buffer the algorithms write, sized for one [`Model`]. Create it once with
/// [`Model::create_data`] and reuse it: no algorithm allocates after that.
#[derive(Clone, Debug)]
pub struct Data {
    pub(crate) dof: usize,
    /// Placement of body i in its parent's frame at the last q.
    pub(crate) parent_placement: Vec<Transform>,
    /// Placement of body i in the world at the last forward kinematics.
    pub(crate) world_placement: Vec<Transform>,
    /// Placement of every frame in the world at the last forward kinematics.
    pub(crate) frame_placement: Vec<Transform>,
    pub(crate) velocity: Vec<Motion>,
    pub(crate) acceleration: Vec<Motion>,
    pub(crate) force: Vec<Force>,
    pub(crate) composite: Vec<SpatialInertia>,
    /// Accelerations and forces of the three right-hand sides of `path_torque_coefficients`.
    pub(crate) path_acc: Vec<[Motion; 3]>,
    pub(crate) path_force: Vec<[Force; 3]>,
    pub(crate) tau: Vec<Real>,
    pub(crate) mass_matrix: DMatrix<Real>,
    pub(crate) jacobian: Matrix6xX<Real>,
}

impl Data {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.dof();
        Self {
            dof: n,
            parent_placement: vec![Transform::identity(); n],
            world_placement: vec![Transform::identity(); n],
            frame_placement: vec![Transform::identity(); model.frames().len()],
            velocity: vec![Motion::zero(); n],
            acceleration: vec![Motion::zero(); n],
            force: vec![Force::zero(); n],
            composite: vec![SpatialInertia::zero(); n],
            path_acc: vec![[Motion::zero(); 3]; n],
            path_force: vec![[Force::zero(); 3]; n],
            tau: vec![0.0; n],
            mass_matrix: DMatrix::zeros(n, n),
            jacobian: Matrix6xX::zeros(n),
        }
    }

    /// Joint torques of the last [`crate::rnea`]-family call (length dof, N m or N).
    pub fn tau(&self) -> &[Real] {
        &self.tau
    }

    /// Mass matrix of the last [`crate::crba`] call (dof x dof).
    pub fn mass_matrix(&self) -> &DMatrix<Real> {
        &self.mass_matrix
    }

    /// Jacobian of the last [`crate::frame_jacobian`] call (6 x dof).
    pub fn jacobian(&self) -> &Matrix6xX<Real> {
        &self.jacobian
    }

    /// World placement of body `i` after [`crate::forward_kinematics`].
    pub fn body_placement(&self, i: usize) -> &Transform {
        &self.world_placement[i]
    }

    /// World placements of all frames after [`crate::forward_kinematics`], in frame order.
    pub fn frame_placements(&self) -> &[Transform] {
        &self.frame_placement
    }

    pub(crate) fn check(&self, model: &Model) -> crate::Result<()> {
        if self.dof != model.dof() || self.frame_placement.len() != model.frames().len() {
            return Err(crate::ModelError::DataMismatch {
                data_dof: self.dof,
                model_dof: model.dof(),
            });
        }
        Ok(())
    }
}
