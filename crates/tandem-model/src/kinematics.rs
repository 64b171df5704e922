//! Forward kinematics, frame Jacobians and frame velocities / accelerations.

use crate::error::Result;
use crate::model::{FrameId, Joint, JointKind, Model};
use crate::spatial::{Motion, Transform, axis_angle_matrix};
use crate::{Data, Real};
use nalgebra::{Matrix3, Matrix6xX, Vector3, Vector6};

/// Placement of a joint's child body in its parent body at position `q` (rad or m).
#[inline]
pub(crate) fn joint_placement(joint: &Joint, q: Real) -> Transform {
    match joint.kind {
        JointKind::Revolute => Transform {
            rot: rotate_about_axis(&joint.origin.rot, &joint.axis, q),
            pos: joint.origin.pos,
        },
        JointKind::Prismatic => Transform {
            rot: joint.origin.rot,
            pos: joint.origin.pos + joint.origin.rot * (joint.axis * q),
        },
    }
}

/// `rot * R(axis, q)`, with a fast path for axes along a coordinate axis (the common case in
/// URDFs), where only two columns of `rot` change.
#[inline]
fn rotate_about_axis(rot: &Matrix3<Real>, axis: &Vector3<Real>, q: Real) -> Matrix3<Real> {
    let aligned = |i: usize| {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        if axis[j] == 0.0 && axis[k] == 0.0 {
            Some((j, k, axis[i]))
        } else {
            None
        }
    };
    if let Some((j, k, sign)) = aligned(2).or_else(|| aligned(0)).or_else(|| aligned(1)) {
        // Rotation by sign * q about coordinate axis i: columns j, k rotate in their plane.
        let (s, c) = (sign * q).sin_cos();
        let mut out = *rot;
        let (cj, ck) = (rot.column(j).into_owned(), rot.column(k).into_owned());
        out.set_column(j, &(cj * c + ck * s));
        out.set_column(k, &(ck * c - cj * s));
        out
    } else {
        rot * axis_angle_matrix(axis, q)
    }
}

/// The joint's motion subspace `S` in the body frame times `qdot`.
#[inline]
pub(crate) fn joint_motion(joint: &Joint, qdot: Real) -> Motion {
    match joint.kind {
        JointKind::Revolute => Motion {
            ang: joint.axis * qdot,
            lin: Vector3::zeros(),
        },
        JointKind::Prismatic => Motion {
            ang: Vector3::zeros(),
            lin: joint.axis * qdot,
        },
    }
}

/// `v x (S qdot)`: the velocity-product acceleration of a joint, with S's zero half skipped.
#[inline]
pub(crate) fn cross_joint_motion(joint: &Joint, v: &Motion, qdot: Real) -> Motion {
    let s = joint.axis * qdot;
    match joint.kind {
        JointKind::Revolute => Motion {
            ang: v.ang.cross(&s),
            lin: v.lin.cross(&s),
        },
        JointKind::Prismatic => Motion {
            ang: Vector3::zeros(),
            lin: v.ang.cross(&s),
        },
    }
}

/// `S^T f` for a body-frame force `f`.
#[inline]
pub(crate) fn joint_project(joint: &Joint, f: &crate::Force) -> Real {
    match joint.kind {
        JointKind::Revolute => joint.axis.dot(&f.ang),
        JointKind::Prismatic => joint.axis.dot(&f.lin),
    }
}

/// Fills the body-in-parent placements for `q` (unchecked).
#[inline]
pub(crate) fn update_parent_placements(model: &Model, data: &mut Data, q: &[Real]) {
    for ((x, body), &qi) in data.parent_placement.iter_mut().zip(model.bodies()).zip(q) {
        *x = joint_placement(&body.joint, qi);
    }
}

/// Fills the body-in-world placements from the parent placements.
pub(crate) fn update_world_placements(model: &Model, data: &mut Data) {
    for (i, body) in model.bodies().iter().enumerate() {
        data.world_placement[i] = match body.parent {
            Some(p) => data.world_placement[p].compose(&data.parent_placement[i]),
            None => data.parent_placement[i],
        };
    }
}

/// World placement of frame `id` from the current body placements.
pub(crate) fn frame_world(model: &Model, data: &Data, id: FrameId) -> Transform {
    let f = &model.frames()[id.0];
    match f.body {
        Some(b) => data.world_placement[b].compose(&f.placement),
        None => f.placement,
    }
}

/// Forward kinematics: places every body and every frame in the world for joint positions `q`
/// (length dof, rad or m). Read the results with [`Data::body_placement`] and
/// [`Data::frame_placements`].
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[Real]) -> Result<()> {
    data.check(model)?;
    model.check_vector("q", q)?;
    update_parent_placements(model, data, q);
    update_world_placements(model, data);
    for k in 0..model.frames().len() {
        data.frame_placement[k] = frame_world(model, data, FrameId(k));
    }
    Ok(())
}

/// World placement of frame `frame` at joint positions `q` (length dof).
pub fn frame_placement(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    frame: FrameId,
) -> Result<Transform> {
    data.check(model)?;
    model.frame(frame)?;
    model.check_vector("q", q)?;
    update_parent_placements(model, data, q);
    update_world_placements(model, data);
    Ok(frame_world(model, data, frame))
}

/// The 6 x dof Jacobian of frame `frame` at `q` (length dof), world-aligned at the frame origin:
/// rows 0-2 map `qdot` to the linear velocity of the frame origin (m/s), rows 3-5 to the frame's
/// angular velocity (rad/s), both in world axes (Pinocchio's `LOCAL_WORLD_ALIGNED`).
pub fn frame_jacobian<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[Real],
    frame: FrameId,
) -> Result<&'d Matrix6xX<Real>> {
    frame_placement(model, data, q, frame)?;
    Ok(jacobian_from_world_placements(model, data, frame))
}

/// [`frame_jacobian`] at the `q` of the last call on `data` that placed the joints:
/// [`rnea`](crate::rnea), [`rnea_with_wrenches`](crate::rnea_with_wrenches),
/// [`nonlinear_effects`](crate::nonlinear_effects), [`gravity_torques`](crate::gravity_torques),
/// [`crba`](crate::crba), [`path_torque_coefficients`](crate::path_torque_coefficients),
/// [`forward_kinematics`], [`frame_placement`] and [`frame_jacobian`] all do. It skips
/// recomputing the joint placements (one `sin`/`cos` per joint), for callers that need torques
/// and a Jacobian at the same `q`; after a call with another `q` it is the Jacobian there.
///
/// # Errors
/// A `data` of another model, an unknown frame.
pub fn frame_jacobian_at_last_q<'d>(
    model: &Model,
    data: &'d mut Data,
    frame: FrameId,
) -> Result<&'d Matrix6xX<Real>> {
    data.check(model)?;
    model.frame(frame)?;
    update_world_placements(model, data);
    Ok(jacobian_from_world_placements(model, data, frame))
}

/// The frame Jacobian from the body-in-world placements in `data` (unchecked).
fn jacobian_from_world_placements<'d>(
    model: &Model,
    data: &'d mut Data,
    frame: FrameId,
) -> &'d Matrix6xX<Real> {
    let placement = frame_world(model, data, frame);
    data.jacobian.fill(0.0);
    let mut next = model.frames()[frame.0].body;
    while let Some(j) = next {
        let body = &model.bodies()[j];
        let xj = &data.world_placement[j];
        let z = xj.rot * body.joint.axis;
        let (lin, ang) = match body.joint.kind {
            JointKind::Revolute => (z.cross(&(placement.pos - xj.pos)), z),
            JointKind::Prismatic => (z, Vector3::zeros()),
        };
        let mut col = data.jacobian.column_mut(j);
        col.fixed_rows_mut::<3>(0).copy_from(&lin);
        col.fixed_rows_mut::<3>(3).copy_from(&ang);
        next = body.parent;
    }
    &data.jacobian
}

/// Forward pass of spatial velocities and accelerations without gravity (unchecked);
/// `a = None` means zero joint accelerations.
fn motion_pass(model: &Model, data: &mut Data, v: &[Real], a: Option<&[Real]>) {
    for (i, body) in model.bodies().iter().enumerate() {
        let x = data.parent_placement[i];
        let (vp, ap) = match body.parent {
            Some(p) => (
                x.motion_to_child(&data.velocity[p]),
                x.motion_to_child(&data.acceleration[p]),
            ),
            None => (Motion::zero(), Motion::zero()),
        };
        let vi = vp.add(&joint_motion(&body.joint, v[i]));
        let mut ai = ap.add(&cross_joint_motion(&body.joint, &vi, v[i]));
        if let Some(a) = a {
            ai = ai.add(&joint_motion(&body.joint, a[i]));
        }
        data.acceleration[i] = ai;
        data.velocity[i] = vi;
    }
}

/// Classical velocity of frame `frame` at `(q, v)`: `[linear (m/s); angular (rad/s)]` of the frame
/// origin in world axes (equals `J v`).
pub fn frame_velocity(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    v: &[Real],
    frame: FrameId,
) -> Result<Vector6<Real>> {
    let (vel, _) = frame_motion(model, data, q, v, None, frame)?;
    Ok(vel)
}

/// Classical acceleration of frame `frame` at `(q, v, a)` (all length dof):
/// `[linear (m/s^2); angular (rad/s^2)]` of the frame origin in world axes, `J a + Jdot v`.
pub fn frame_acceleration(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    v: &[Real],
    a: &[Real],
    frame: FrameId,
) -> Result<Vector6<Real>> {
    let (_, acc) = frame_motion(model, data, q, v, Some(a), frame)?;
    Ok(acc)
}

/// `Jdot(q, v) v` for frame `frame`: the classical acceleration of the frame at zero joint
/// acceleration, `[linear (m/s^2); angular (rad/s^2)]` in world axes.
pub fn frame_jacobian_dot_times_v(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    v: &[Real],
    frame: FrameId,
) -> Result<Vector6<Real>> {
    let (_, acc) = frame_motion(model, data, q, v, None, frame)?;
    Ok(acc)
}

/// Classical velocity and acceleration of a frame; `a = None` means zero joint acceleration.
fn frame_motion(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    v: &[Real],
    a: Option<&[Real]>,
    frame: FrameId,
) -> Result<(Vector6<Real>, Vector6<Real>)> {
    let placement = frame_placement(model, data, q, frame)?;
    model.check_vector("v", v)?;
    if let Some(a) = a {
        model.check_vector("a", a)?;
    }
    let f = &model.frames()[frame.0];
    let Some(b) = f.body else {
        return Ok((Vector6::zeros(), Vector6::zeros()));
    };
    motion_pass(model, data, v, a);
    let vf = f.placement.motion_to_child(&data.velocity[b]);
    let af = f.placement.motion_to_child(&data.acceleration[b]);
    let lin_acc = af.lin + vf.ang.cross(&vf.lin);
    let r = placement.rot;
    let vel = stack(&(r * vf.lin), &(r * vf.ang));
    let acc = stack(&(r * lin_acc), &(r * af.ang));
    Ok((vel, acc))
}

fn stack(top: &Vector3<Real>, bottom: &Vector3<Real>) -> Vector6<Real> {
    Vector6::new(top.x, top.y, top.z, bottom.x, bottom.y, bottom.z)
}
