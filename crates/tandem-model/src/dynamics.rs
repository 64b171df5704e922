//! Inverse dynamics (RNEA), the joint-space mass matrix (CRBA) and their special cases.
//!
//! The equation of motion is `tau = M(q) a + C(q, v) v + g(q) - sum_k J_k^T w_k`, where `M`
//! includes the reflected rotor inertia of every actuator on its diagonal and `w_k` are external
//! wrenches acting on the robot. Friction is not part of these functions; add
//! [`Model::friction_torques`] where a drive's torque is needed.

use crate::error::Result;
use crate::kinematics::{
    cross_joint_motion, frame_world, joint_motion, joint_project, update_parent_placements,
    update_world_placements,
};
use crate::model::{FrameId, Model};
use crate::spatial::{Force, Motion};
use crate::{Data, Real};
use nalgebra::{DMatrix, Vector3};

/// A wrench acting **on** the robot at the origin of a frame, in world axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExternalWrench {
    /// The frame whose origin the wrench acts at.
    pub frame: FrameId,
    /// Force on the robot (N, world axes).
    pub force: Vector3<Real>,
    /// Moment on the robot about the frame origin (N m, world axes).
    pub moment: Vector3<Real>,
}

/// One recursive Newton-Euler sweep over the current parent placements (unchecked). `v = None`
/// and `a = None` mean zero vectors. The result is left in `data.tau`.
#[inline]
fn rnea_sweep(
    model: &Model,
    data: &mut Data,
    v: Option<&[Real]>,
    a: Option<&[Real]>,
    gravity: &Vector3<Real>,
) {
    forward_sweep(model, data, v, a, gravity);
    backward_sweep(model, data, a);
}

/// Forward half of the Newton-Euler recursion: body velocities, accelerations and the net
/// forces `I a + v x* I v` in body frames.
#[inline]
fn forward_sweep(
    model: &Model,
    data: &mut Data,
    v: Option<&[Real]>,
    a: Option<&[Real]>,
    gravity: &Vector3<Real>,
) {
    let base_acc = Motion {
        ang: Vector3::zeros(),
        lin: -gravity,
    };
    for (i, body) in model.bodies().iter().enumerate() {
        let x = &data.parent_placement[i];
        let (vp, ap) = match body.parent {
            Some(p) => (
                v.map(|_| x.motion_to_child(&data.velocity[p])),
                x.motion_to_child(&data.acceleration[p]),
            ),
            None => (v.map(|_| Motion::zero()), x.motion_to_child(&base_acc)),
        };
        let mut ai = ap;
        if let Some(a) = a {
            ai = ai.add(&joint_motion(&body.joint, a[i]));
        }
        let f = if let (Some(v), Some(vp)) = (v, vp) {
            let s_v = joint_motion(&body.joint, v[i]);
            let vi = vp.add(&s_v);
            ai = ai.add(&cross_joint_motion(&body.joint, &vi, v[i]));
            data.velocity[i] = vi;
            let h = body.inertia.apply(&vi);
            let fa = body.inertia.apply(&ai);
            let fc = vi.cross_force(&h);
            Force {
                ang: fa.ang + fc.ang,
                lin: fa.lin + fc.lin,
            }
        } else {
            body.inertia.apply(&ai)
        };
        data.acceleration[i] = ai;
        data.force[i] = f;
    }
}

/// Backward half: joint torques from body forces, accumulating child forces into parents.
#[inline]
fn backward_sweep(model: &Model, data: &mut Data, a: Option<&[Real]>) {
    let armature = model.armature();
    for (i, body) in model.bodies().iter().enumerate().rev() {
        let f = data.force[i];
        let mut t = joint_project(&body.joint, &f);
        if let Some(a) = a {
            t += armature[i] * a[i];
        }
        data.tau[i] = t;
        if let Some(p) = body.parent {
            let fp = data.parent_placement[i].force_to_parent(&f);
            let acc = &mut data.force[p];
            acc.ang += fp.ang;
            acc.lin += fp.lin;
        }
    }
}

fn check_qva(model: &Model, data: &Data, q: &[Real], v: &[Real], a: &[Real]) -> Result<()> {
    data.check(model)?;
    model.check_vector("q", q)?;
    model.check_vector("v", v)?;
    model.check_vector("a", a)
}

/// Inverse dynamics with the model's gravity: `tau = M(q) a + C(q, v) v + g(q)` for joint
/// positions `q`, velocities `v` and accelerations `a` (each length dof; rad, rad/s, rad/s^2 or
/// m, m/s, m/s^2). Returns the torques (length dof, N m or N), also kept in [`Data::tau`].
pub fn rnea<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[Real],
    v: &[Real],
    a: &[Real],
) -> Result<&'d [Real]> {
    check_qva(model, data, q, v, a)?;
    update_parent_placements(model, data, q);
    rnea_sweep(model, data, Some(v), Some(a), &model.gravity());
    Ok(&data.tau)
}

/// Inverse dynamics with an explicit gravity vector (m/s^2, world axes) and external wrenches
/// acting on the robot: `tau = M a + C v + g - sum_k J_k^T w_k`. Vectors as in [`rnea`].
pub fn rnea_with_wrenches<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[Real],
    v: &[Real],
    a: &[Real],
    gravity: &Vector3<Real>,
    wrenches: &[ExternalWrench],
) -> Result<&'d [Real]> {
    check_qva(model, data, q, v, a)?;
    if !gravity.iter().all(|g| g.is_finite()) {
        return Err(crate::ModelError::NonFinite {
            what: "gravity",
            index: gravity.iter().position(|g| !g.is_finite()).unwrap_or(0),
            joint: "-".into(),
            value: gravity
                .iter()
                .copied()
                .find(|g| !g.is_finite())
                .unwrap_or(0.0),
        });
    }
    for w in wrenches {
        model.frame(w.frame)?;
    }
    update_parent_placements(model, data, q);
    if wrenches.is_empty() {
        rnea_sweep(model, data, Some(v), Some(a), gravity);
        return Ok(&data.tau);
    }
    update_world_placements(model, data);
    // Forward sweep, then subtract the external forces (in body frames) before the backward one.
    forward_sweep(model, data, Some(v), Some(a), gravity);
    for w in wrenches {
        let Some(b) = model.frames()[w.frame.0].body else {
            continue; // a wrench on the fixed base does not load the joints
        };
        let xf = frame_world(model, data, w.frame);
        let xb = &data.world_placement[b];
        let rt = xb.rot.transpose();
        let moment_at_body = w.moment + (xf.pos - xb.pos).cross(&w.force);
        let fb = &mut data.force[b];
        fb.lin -= rt * w.force;
        fb.ang -= rt * moment_at_body;
    }
    backward_sweep(model, data, Some(a));
    Ok(&data.tau)
}

/// Nonlinear effects `C(q, v) v + g(q)` (= `rnea(q, v, 0)`), length dof.
pub fn nonlinear_effects<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[Real],
    v: &[Real],
) -> Result<&'d [Real]> {
    data.check(model)?;
    model.check_vector("q", q)?;
    model.check_vector("v", v)?;
    update_parent_placements(model, data, q);
    rnea_sweep(model, data, Some(v), None, &model.gravity());
    Ok(&data.tau)
}

/// Generalized gravity `g(q)` (= `rnea(q, 0, 0)`: the torque that holds `q` still), length dof.
pub fn gravity_torques<'d>(model: &Model, data: &'d mut Data, q: &[Real]) -> Result<&'d [Real]> {
    data.check(model)?;
    model.check_vector("q", q)?;
    update_parent_placements(model, data, q);
    rnea_sweep(model, data, None, None, &model.gravity());
    Ok(&data.tau)
}

/// Joint-space mass matrix `M(q)` (dof x dof, symmetric, kg m^2 / kg), including the reflected
/// rotor inertias on the diagonal, by the composite rigid body algorithm.
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[Real]) -> Result<&'d DMatrix<Real>> {
    data.check(model)?;
    model.check_vector("q", q)?;
    update_parent_placements(model, data, q);
    for (c, b) in data.composite.iter_mut().zip(model.bodies()) {
        *c = b.inertia;
    }
    let armature = model.armature();
    for i in (0..model.dof()).rev() {
        let body = &model.bodies()[i];
        let mut f = data.composite[i].apply(&joint_motion(&body.joint, 1.0));
        data.mass_matrix[(i, i)] = joint_project(&body.joint, &f) + armature[i];
        let mut j = i;
        while let Some(p) = model.bodies()[j].parent {
            f = data.parent_placement[j].force_to_parent(&f);
            j = p;
            let mij = joint_project(&model.bodies()[j].joint, &f);
            data.mass_matrix[(i, j)] = mij;
            data.mass_matrix[(j, i)] = mij;
        }
        if let Some(p) = body.parent {
            let up = data.parent_placement[i].inertia_to_parent(&data.composite[i]);
            data.composite[p] = data.composite[p].add(&up);
        }
    }
    // Entries of unrelated branches are zero.
    for i in 0..model.dof() {
        for j in 0..i {
            if !model.supports(j, i) {
                data.mass_matrix[(i, j)] = 0.0;
                data.mass_matrix[(j, i)] = 0.0;
            }
        }
    }
    Ok(&data.mass_matrix)
}

/// The torque coefficients of a path: with `qdot = q' sdot` and `qddot = q' sddot + q'' sdot^2`,
/// `tau = a * sddot + b * sdot^2 + c`, where `a = M(q) q'`, `b = M(q) q'' + C(q, q') q'` and
/// `c = g(q)`. Inputs `q`, `dq = q'(s)`, `ddq = q''(s)` and outputs `a`, `b`, `c` all have
/// length dof. One fused Newton-Euler recursion carrying the three right-hand sides together
/// (equal to three separate RNEA calls, at about the price of two).
#[allow(clippy::too_many_arguments)]
pub fn path_torque_coefficients(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    dq: &[Real],
    ddq: &[Real],
    a: &mut [Real],
    b: &mut [Real],
    c: &mut [Real],
) -> Result<()> {
    check_qva(model, data, q, dq, ddq)?;
    for (what, out) in [("a", &*a), ("b", &*b), ("c", &*c)] {
        crate::model::check_len(what, model.dof(), out.len())?;
    }
    update_parent_placements(model, data, q);
    let gravity_acc = Motion {
        ang: Vector3::zeros(),
        lin: -model.gravity(),
    };
    // Column 0: (v = 0, qddot = q'); column 1: (v = q', qddot = q''); column 2: gravity only.
    // Column 0's acceleration recursion is the velocity recursion of column 1 (both add S q'
    // to the transformed parent value), so it comes for free, and its force is the momentum
    // I v that the Coriolis term needs anyway. Column 2 has no angular part: gravity is a
    // linear acceleration and nothing rotates in that column.
    for (i, body) in model.bodies().iter().enumerate() {
        let x = &data.parent_placement[i];
        let joint = &body.joint;
        let (vp, ap, gp) = match body.parent {
            Some(p) => (
                x.motion_to_child(&data.velocity[p]),
                x.motion_to_child(&data.path_acc[p][1]),
                x.rot.tr_mul(&data.path_acc[p][2].lin),
            ),
            None => (
                Motion::zero(),
                Motion::zero(),
                x.rot.tr_mul(&gravity_acc.lin),
            ),
        };
        let s_dq = joint_motion(joint, dq[i]);
        let v = vp.add(&s_dq);
        let acc = ap
            .add(&joint_motion(joint, ddq[i]))
            .add(&cross_joint_motion(joint, &v, dq[i]));
        let inertia = &body.inertia;
        let h = inertia.apply(&v);
        let coriolis = v.cross_force(&h);
        let f1 = inertia.apply(&acc);
        let gravity = Force {
            ang: inertia.first_moment.cross(&gp),
            lin: gp * inertia.mass,
        };
        data.path_force[i] = [
            h,
            Force {
                ang: f1.ang + coriolis.ang,
                lin: f1.lin + coriolis.lin,
            },
            gravity,
        ];
        data.velocity[i] = v;
        data.path_acc[i] = [
            v,
            acc,
            Motion {
                ang: Vector3::zeros(),
                lin: gp,
            },
        ];
    }
    let armature = model.armature();
    for (i, body) in model.bodies().iter().enumerate().rev() {
        let f = data.path_force[i];
        a[i] = joint_project(&body.joint, &f[0]) + armature[i] * dq[i];
        b[i] = joint_project(&body.joint, &f[1]) + armature[i] * ddq[i];
        c[i] = joint_project(&body.joint, &f[2]);
        if let Some(p) = body.parent {
            let x = &data.parent_placement[i];
            for (k, fk) in f.iter().enumerate() {
                let up = x.force_to_parent(fk);
                let acc = &mut data.path_force[p][k];
                acc.ang += up.ang;
                acc.lin += up.lin;
            }
        }
    }
    Ok(())
}
