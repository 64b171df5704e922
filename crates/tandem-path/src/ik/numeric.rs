//! Numerical inverse kinematics on any `tandem-model` arm: damped least squares / Newton on the
//! frame Jacobian, minimum-norm joint velocity for redundant arms.

use super::IkSolver;
use crate::Real;
use crate::cartesian::CartesianPath;
use crate::error::{PathError, Result};
use crate::orientation::{PosePath, rotation_log};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6xX, Vector3};
use std::sync::Arc;
use tandem_model::{
    Data, FrameId, JointKind, Model, Transform, frame_jacobian, frame_jacobian_dot_times_v,
    frame_placement,
};

/// What the tool must follow.
#[derive(Clone, Debug)]
pub enum IkTask {
    /// The tool point follows a Cartesian path; orientation free (3 task rows).
    Position(Arc<dyn CartesianPath>),
    /// The tool frame follows a pose path (6 task rows: position, then orientation).
    Pose(PosePath),
}

impl IkTask {
    fn rows(&self) -> usize {
        match self {
            IkTask::Position(_) => 3,
            IkTask::Pose(_) => 6,
        }
    }

    fn breakpoints(&self) -> Vec<Real> {
        match self {
            IkTask::Position(p) => p.breakpoints(),
            IkTask::Pose(p) => p.breakpoints(),
        }
    }

    /// Target position, rotation, and task derivatives `x'`, `x''` (length rows).
    fn eval(
        &self,
        s: Real,
        left: bool,
    ) -> (Vector3<Real>, Option<Matrix3<Real>>, [Real; 6], [Real; 6]) {
        match self {
            IkTask::Position(p) => {
                let x = if left { p.eval_left(s) } else { p.eval(s) };
                let mut d1 = [0.0; 6];
                let mut d2 = [0.0; 6];
                d1[..3].copy_from_slice(x.dp.as_slice());
                d2[..3].copy_from_slice(x.ddp.as_slice());
                (x.p, None, d1, d2)
            }
            IkTask::Pose(p) => {
                let x = if left { p.eval_left(s) } else { p.eval(s) };
                let mut d1 = [0.0; 6];
                let mut d2 = [0.0; 6];
                d1[..3].copy_from_slice(x.position.dp.as_slice());
                d1[3..].copy_from_slice(x.orientation.omega.as_slice());
                d2[..3].copy_from_slice(x.position.ddp.as_slice());
                d2[3..].copy_from_slice(x.orientation.domega.as_slice());
                (x.position.p, Some(x.orientation.rot), d1, d2)
            }
        }
    }
}

/// Settings of [`NumericIk`]'s Newton iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NumericIkOptions {
    /// Newton stops when the task error is below this (m and rad). Default 1e-12.
    pub tolerance: Real,
    /// Iteration limit. Default 50.
    pub max_iterations: usize,
    /// Damping `lambda` of the least-squares step `dq = J^T (J J^T + lambda^2 I)^-1 e`
    /// (m or rad). Small, so that converged solutions are exact. Default 1e-6.
    pub damping: Real,
    /// Largest joint change of one Newton iteration (rad or m); longer steps are scaled down.
    /// Default 0.3.
    pub max_iteration_step: Real,
    /// Whether lifted configurations must respect the model's joint position limits
    /// ([`PathError::JointLimit`] otherwise). Default true.
    pub check_joint_limits: bool,
}

impl Default for NumericIkOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            max_iterations: 50,
            damping: 1e-6,
            max_iteration_step: 0.3,
            check_joint_limits: true,
        }
    }
}

/// Numerical IK of a frame of any [`Model`] (optionally with a tool offset in that frame).
///
/// * Position: Newton's method with damped least-squares steps on the task Jacobian (the frame
///   Jacobian's rows 0-2, or all six rows for a pose task, moved to the tool point).
/// * Redundant arms (dof > task rows) follow the **minimum-norm joint velocity** rule:
///   `q' = J^+ x'`, so the lifted path is the integral curve of that rule from the start
///   configuration, and `q'' = J^+ (x'' - J' q') + (I - J^+ J) J'^T (J J^T)^-1 x'`, the exact
///   derivative of `J^+ x'` along the path (the second term is the null-space part; `J' q'`
///   comes from `tandem_model::frame_jacobian_dot_times_v` and `J'` from
///   [`frame_jacobian_derivative`]).
/// * Non-redundant arms: `q' = J^-1 x'`, `q'' = J^-1 (x'' - J' q')`.
#[derive(Clone, Debug)]
pub struct NumericIk {
    model: Model,
    frame: FrameId,
    tool: Transform,
    task: IkTask,
    options: NumericIkOptions,
}

/// Buffers of [`NumericIk`] (one per thread).
#[derive(Clone, Debug)]
pub struct NumericIkWorkspace {
    data: Data,
    jd: Matrix6xX<Real>,
}

/// Singular value decomposition of a task Jacobian (rows <= columns).
struct Decomposition {
    u: DMatrix<Real>,
    sigma: DVector<Real>,
    v_t: DMatrix<Real>,
}

impl Decomposition {
    fn new(j: DMatrix<Real>) -> Self {
        let svd = j.svd(true, true);
        let m = svd.singular_values.len();
        Self {
            u: svd.u.unwrap_or_else(|| DMatrix::identity(m, m)),
            sigma: svd.singular_values,
            v_t: svd.v_t.unwrap_or_else(|| DMatrix::zeros(m, 0)),
        }
    }

    fn sigma_min(&self) -> Real {
        self.sigma.iter().copied().fold(Real::INFINITY, Real::min)
    }

    /// `V diag(f(sigma)) U^T b`.
    fn apply(&self, b: &DVector<Real>, f: impl Fn(Real) -> Real) -> DVector<Real> {
        let mut c = self.u.transpose() * b;
        for (ci, &s) in c.iter_mut().zip(self.sigma.iter()) {
            *ci *= f(s);
        }
        self.v_t.transpose() * c
    }
}

impl NumericIk {
    /// IK of frame `frame` of `model` for `task`. The task needs at most `dof` rows.
    pub fn new(model: Model, frame: FrameId, task: IkTask) -> Result<Self> {
        model.frame(frame)?;
        if let IkTask::Pose(p) = &task {
            p.orientation.validate()?;
        }
        let rows = task.rows();
        if model.dof() < rows {
            return Err(PathError::BadParameter {
                what: "task rows",
                value: rows as Real,
                reason: format!(
                    "the model '{}' has {} joints, fewer than the task's rows",
                    model.name(),
                    model.dof()
                ),
            });
        }
        Ok(Self {
            model,
            frame,
            tool: Transform::identity(),
            task,
            options: NumericIkOptions::default(),
        })
    }

    /// The same solver with a tool frame at `tool` in the model frame (the task applies to the
    /// tool frame's origin and orientation).
    pub fn with_tool(mut self, tool: Transform) -> Self {
        self.tool = tool;
        self
    }

    /// The same solver with other Newton settings.
    pub fn with_options(mut self, options: NumericIkOptions) -> Self {
        self.options = options;
        self
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The task.
    pub fn task(&self) -> &IkTask {
        &self.task
    }

    /// World placement of the tool frame at `q` (length dof).
    pub fn tool_placement(&self, data: &mut Data, q: &[Real]) -> Result<Transform> {
        let x = frame_placement(&self.model, data, q, self.frame)?;
        Ok(x.compose(&self.tool))
    }

    /// Task Jacobian (rows x dof) at `q` for the tool point, and the tool offset in world axes.
    fn jacobian(&self, data: &mut Data, q: &[Real]) -> Result<(DMatrix<Real>, Vector3<Real>)> {
        let x = frame_placement(&self.model, data, q, self.frame)?;
        let r = x.rot * self.tool.pos;
        let j6 = frame_jacobian(&self.model, data, q, self.frame)?;
        let rows = self.task.rows();
        let n = self.model.dof();
        let mut j = DMatrix::zeros(rows, n);
        for c in 0..n {
            let lin = Vector3::new(j6[(0, c)], j6[(1, c)], j6[(2, c)]);
            let ang = Vector3::new(j6[(3, c)], j6[(4, c)], j6[(5, c)]);
            let lin = lin + ang.cross(&r);
            for k in 0..3 {
                j[(k, c)] = lin[k];
            }
            if rows == 6 {
                for k in 0..3 {
                    j[(3 + k, c)] = ang[k];
                }
            }
        }
        Ok((j, r))
    }

    /// Task error `x_target - x(q)` (rows): position, then the rotation vector of
    /// `R_target R^T` (world axes).
    fn error(&self, data: &mut Data, s: Real, q: &[Real]) -> Result<DVector<Real>> {
        let (p_t, r_t, _, _) = self.task.eval(s, false);
        let x = self.tool_placement(data, q)?;
        let rows = self.task.rows();
        let mut e = DVector::zeros(rows);
        let dp = p_t - x.pos;
        e.fixed_rows_mut::<3>(0).copy_from(&dp);
        if let Some(r_t) = r_t {
            let w = rotation_log(&(r_t * x.rot.transpose()));
            e.fixed_rows_mut::<3>(3).copy_from(&w);
        }
        Ok(e)
    }
}

fn task_norm(e: &DVector<Real>) -> Real {
    let p = e.fixed_rows::<3>(0).norm();
    if e.len() == 6 {
        p.max(e.fixed_rows::<3>(3).norm())
    } else {
        p
    }
}

/// `J` and `J' = dJ/ds` (6 x dof each, layout of `tandem_model::frame_jacobian`: rows 0-2
/// linear velocity of the frame origin, rows 3-5 angular velocity, world axes) along the joint
/// velocity `dq` (length dof, per unit s or per second): `J' = sum_i dJ/dq_i dq_i`.
/// `jdot` receives `J'`; `J' dq` equals `frame_jacobian_dot_times_v(q, dq)`.
pub fn frame_jacobian_derivative(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    dq: &[Real],
    frame: FrameId,
    jdot: &mut Matrix6xX<Real>,
) -> Result<()> {
    model.check_vector("dq", dq)?;
    let p = frame_placement(model, data, q, frame)?.pos;
    let j = frame_jacobian(model, data, q, frame)?.clone();
    let n = model.dof();
    if jdot.ncols() != n {
        *jdot = Matrix6xX::zeros(n);
    }
    jdot.fill(0.0);
    let mut chain = Vec::new();
    let mut next = model.frames()[frame.0].body;
    while let Some(b) = next {
        chain.push(b);
        next = model.bodies()[b].parent;
    }
    chain.reverse();
    let vp = Vector3::new(
        (0..n).map(|c| j[(0, c)] * dq[c]).sum(),
        (0..n).map(|c| j[(1, c)] * dq[c]).sum(),
        (0..n).map(|c| j[(2, c)] * dq[c]).sum(),
    );
    let axis = |b: usize| data.body_placement(b).rot * model.bodies()[b].joint.axis;
    let origin = |b: usize| data.body_placement(b).pos;
    for (k, &b) in chain.iter().enumerate() {
        let z = axis(b);
        let o = origin(b);
        let mut omega = Vector3::zeros();
        let mut vo = Vector3::zeros();
        for &a in &chain[..k] {
            let za = axis(a);
            match model.bodies()[a].joint.kind {
                JointKind::Revolute => {
                    omega += za * dq[a];
                    vo += za.cross(&(o - origin(a))) * dq[a];
                }
                JointKind::Prismatic => vo += za * dq[a],
            }
        }
        let (lin, ang) = match model.bodies()[b].joint.kind {
            JointKind::Revolute => {
                omega += z * dq[b];
                let zd = omega.cross(&z);
                (zd.cross(&(p - o)) + z.cross(&(vp - vo)), zd)
            }
            JointKind::Prismatic => (omega.cross(&z), Vector3::zeros()),
        };
        let mut col = jdot.column_mut(b);
        col.fixed_rows_mut::<3>(0).copy_from(&lin);
        col.fixed_rows_mut::<3>(3).copy_from(&ang);
    }
    Ok(())
}

impl IkSolver for NumericIk {
    type Workspace = NumericIkWorkspace;

    fn dof(&self) -> usize {
        self.model.dof()
    }

    fn workspace(&self) -> NumericIkWorkspace {
        NumericIkWorkspace {
            data: self.model.create_data(),
            jd: Matrix6xX::zeros(self.model.dof()),
        }
    }

    fn breakpoints(&self) -> Vec<Real> {
        self.task.breakpoints()
    }

    fn predicts(&self) -> bool {
        true
    }

    fn solve(
        &self,
        ws: &mut NumericIkWorkspace,
        s: Real,
        near: &[Real],
        q: &mut [Real],
    ) -> Result<()> {
        let o = &self.options;
        q.copy_from_slice(near);
        let lambda2 = o.damping * o.damping;
        let mut last = Real::INFINITY;
        let mut sigma = Real::NAN;
        for _ in 0..=o.max_iterations {
            let e = self.error(&mut ws.data, s, q)?;
            let err = task_norm(&e);
            if !err.is_finite() {
                break;
            }
            last = err;
            if err <= o.tolerance {
                return Ok(());
            }
            let (j, _) = self.jacobian(&mut ws.data, q)?;
            let d = Decomposition::new(j);
            sigma = d.sigma_min();
            let mut dq = d.apply(&e, |sv| sv / (sv * sv + lambda2));
            let big = dq.amax();
            if big > o.max_iteration_step {
                dq *= o.max_iteration_step / big;
            }
            for (qi, d) in q.iter_mut().zip(dq.iter()) {
                *qi += d;
            }
        }
        Err(PathError::Unreachable {
            s,
            reason: format!(
                "Newton's method stopped at a task error of {last:.3e} after {} iterations (smallest singular value {sigma:.3e})",
                o.max_iterations
            ),
        })
    }

    fn velocity(
        &self,
        ws: &mut NumericIkWorkspace,
        s: Real,
        left: bool,
        q: &[Real],
        dq: &mut [Real],
    ) -> Result<Real> {
        let (_, _, d1, _) = self.task.eval(s, left);
        let rows = self.task.rows();
        let (j, _) = self.jacobian(&mut ws.data, q)?;
        let d = Decomposition::new(j);
        let sigma = d.sigma_min();
        if sigma <= 0.0 || !sigma.is_finite() {
            return Err(PathError::Singular {
                s,
                sigma_min: sigma,
                tolerance: 0.0,
            });
        }
        let v = d.apply(&DVector::from_column_slice(&d1[..rows]), |sv| 1.0 / sv);
        dq.copy_from_slice(v.as_slice());
        Ok(sigma)
    }

    fn rates(
        &self,
        ws: &mut NumericIkWorkspace,
        s: Real,
        left: bool,
        q: &[Real],
        dq: &mut [Real],
        ddq: &mut [Real],
    ) -> Result<Real> {
        let (_, _, d1, d2) = self.task.eval(s, left);
        let rows = self.task.rows();
        let n = self.model.dof();
        let (j, r) = self.jacobian(&mut ws.data, q)?;
        let d = Decomposition::new(j);
        let sigma = d.sigma_min();
        if sigma <= 0.0 || !sigma.is_finite() {
            return Err(PathError::Singular {
                s,
                sigma_min: sigma,
                tolerance: 0.0,
            });
        }
        let xd = DVector::from_column_slice(&d1[..rows]);
        let v = d.apply(&xd, |sv| 1.0 / sv);
        dq.copy_from_slice(v.as_slice());
        // J' q' of the tool point: a_o + alpha x r + omega x (omega x r).
        let a = frame_jacobian_dot_times_v(&self.model, &mut ws.data, q, dq, self.frame)?;
        let j6 = frame_jacobian(&self.model, &mut ws.data, q, self.frame)?;
        let omega = Vector3::new(
            (0..n).map(|c| j6[(3, c)] * dq[c]).sum(),
            (0..n).map(|c| j6[(4, c)] * dq[c]).sum(),
            (0..n).map(|c| j6[(5, c)] * dq[c]).sum(),
        );
        let alpha = Vector3::new(a[3], a[4], a[5]);
        let lin = Vector3::new(a[0], a[1], a[2]) + alpha.cross(&r) + omega.cross(&omega.cross(&r));
        let mut rhs = DVector::from_column_slice(&d2[..rows]);
        for k in 0..3 {
            rhs[k] -= lin[k];
        }
        if rows == 6 {
            for k in 0..3 {
                rhs[3 + k] -= alpha[k];
            }
        }
        let mut acc = d.apply(&rhs, |sv| 1.0 / sv);
        if n > rows {
            // Null-space part of the derivative of J^+ x': (I - J^+ J) J'^T (J J^T)^-1 x'.
            frame_jacobian_derivative(&self.model, &mut ws.data, q, dq, self.frame, &mut ws.jd)?;
            let mut jd = DMatrix::zeros(rows, n);
            let rd = omega.cross(&r);
            for c in 0..n {
                let ang = Vector3::new(
                    j6_col(&ws.jd, c, 3),
                    j6_col(&ws.jd, c, 4),
                    j6_col(&ws.jd, c, 5),
                );
                let lin = Vector3::new(
                    j6_col(&ws.jd, c, 0),
                    j6_col(&ws.jd, c, 1),
                    j6_col(&ws.jd, c, 2),
                );
                let angj = {
                    let j6 = ws.data.jacobian();
                    Vector3::new(j6[(3, c)], j6[(4, c)], j6[(5, c)])
                };
                let lin = lin + ang.cross(&r) + angj.cross(&rd);
                for k in 0..3 {
                    jd[(k, c)] = lin[k];
                }
                if rows == 6 {
                    for k in 0..3 {
                        jd[(3 + k, c)] = ang[k];
                    }
                }
            }
            let w = {
                let mut c = d.u.transpose() * &xd;
                for (ci, &sv) in c.iter_mut().zip(d.sigma.iter()) {
                    *ci /= sv * sv;
                }
                &d.u * c
            };
            let y = jd.transpose() * w;
            let proj = d.v_t.transpose() * (&d.v_t * &y);
            acc += y - proj;
        }
        ddq.copy_from_slice(acc.as_slice());
        Ok(sigma)
    }

    fn residual(&self, ws: &mut NumericIkWorkspace, s: Real, q: &[Real]) -> Result<Real> {
        let e = self.error(&mut ws.data, s, q)?;
        Ok(task_norm(&e))
    }

    fn check_limits(&self, s: Real, q: &[Real]) -> Result<()> {
        if !self.options.check_joint_limits {
            return Ok(());
        }
        for (i, &v) in q.iter().enumerate() {
            let l = &self.model.joint(i).limits;
            if v < l.lower - 1e-12 || v > l.upper + 1e-12 {
                return Err(PathError::JointLimit {
                    s,
                    joint: i,
                    name: self.model.joint(i).name.clone(),
                    value: v,
                    lower: l.lower,
                    upper: l.upper,
                });
            }
        }
        Ok(())
    }
}

fn j6_col(m: &Matrix6xX<Real>, c: usize, r: usize) -> Real {
    m[(r, c)]
}
