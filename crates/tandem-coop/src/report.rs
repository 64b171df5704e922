//! What a plan means for every arm: joint states, torques against limits, end-effector and
//! internal forces, load shares, which limits bind, and an independent check of the result
//! (torques recomputed by `tandem_model::rnea_with_wrenches`, the object's Newton-Euler
//! equation from the arms' own kinematics).

use crate::Real;
use crate::arm::Contact;
use crate::error::{CoopError, Result};
use crate::oracle::{Bounder, Engine, OneBound};
use crate::plan::CoopPlan;
use crate::rows::{LimitId, PointRows, build_rows};
use crate::system::{CoopSystem, SystemPoint};
use nalgebra::{Vector3, Vector6};
use serde::Serialize;
use tandem_lp::{DenseLp, DenseProblem, DenseSettings, DenseStatus};
use tandem_model::{ExternalWrench, frame_acceleration, frame_velocity, rnea_with_wrenches};
use tandem_topp::Outcome;

/// Tolerances of the report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReportSettings {
    /// A limit binds where its slack is below this fraction of its bound. Default 1e-6.
    pub binding_tolerance: Real,
    /// A torque is a violation when it exceeds its limit by more than this fraction. Default
    /// 1e-6.
    pub violation_tolerance: Real,
}

impl Default for ReportSettings {
    fn default() -> Self {
        Self {
            binding_tolerance: 1e-6,
            violation_tolerance: 1e-6,
        }
    }
}

/// One arm at one gridpoint.
#[derive(Clone, Debug, Serialize)]
pub struct ArmState {
    /// Joint positions (rad or m).
    pub q: Vec<Real>,
    /// Joint speeds (rad/s or m/s).
    pub qdot: Vec<Real>,
    /// Joint accelerations (rad/s^2 or m/s^2).
    pub qddot: Vec<Real>,
    /// Joint torques from the planner's rows (N m or N).
    pub torque: Vec<Real>,
    /// Joint torques recomputed by `rnea_with_wrenches` with the arm's grasp wrench, plus
    /// Coulomb friction (N m or N).
    pub torque_check: Vec<Real>,
    /// Symmetric torque limits (N m or N).
    pub torque_limit: Vec<Real>,
    /// The arm's wrench on the object at its centre of mass, world axes: `fx, fy, fz` (N),
    /// `mx, my, mz` (N m).
    pub wrench: [Real; 6],
    /// The same force along the path's tangent, normal and binormal (N), then the moments.
    pub wrench_path: [Real; 6],
    /// Internal part `F_i - alpha_i P` (world axes, at the centre of mass).
    pub internal: [Real; 6],
    /// Load share `alpha_i`: exact for the share model; for free internal forces the
    /// projection `f_i . f_P / |f_P|^2` of the arm's force on the required force.
    pub share: Real,
}

/// Everything at one gridpoint.
#[derive(Clone, Debug, Serialize)]
pub struct GridpointState {
    /// Path parameter.
    pub s: Real,
    /// Time (s).
    pub t: Real,
    /// Path speed `sdot` (1/s).
    pub sdot: Real,
    /// Path acceleration `sddot` planned for this gridpoint (1/s^2).
    pub sddot: Real,
    /// The wrench the object needs (N, N m; world axes, at the centre of mass).
    pub required: [Real; 6],
    /// Per arm.
    pub arms: Vec<ArmState>,
    /// Limits at their bound here (`arm[robot2].joint_torque[joint2]`, ...).
    pub binding: Vec<String>,
    /// Largest uniform relative slack the forces allow at this `(sdot, sddot)` (0 where a
    /// limit binds, negative if the point is infeasible).
    pub margin: Real,
}

/// The check of a plan at its gridpoints with the forces the report chooses there: the
/// object's equation of motion from the arms' own kinematics, the arms' agreement on the
/// object's motion, the torques recomputed against the planner's rows, and the limits (the
/// check of the whole trajectory, at and between the gridpoints, is [`crate::check`]'s).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct GridpointCheck {
    /// Largest `|sum_i F_i - (m (a - g), I w' + w x I w)|` over the checked gridpoints, with the
    /// object's acceleration taken from an arm's forward kinematics (N or N m).
    pub object_equation_residual: Real,
    /// Largest difference between the centre-of-mass accelerations implied by different rigid
    /// arms (m/s^2): how well the arms agree on the object's motion.
    pub grasp_acceleration_mismatch: Real,
    /// Largest `(|tau| - limit) / limit` of the recomputed torques (<= 0: no violation).
    pub torque_violation: Real,
    /// Largest `|tau| / limit` of the recomputed torques.
    pub torque_utilization: Real,
    /// Largest difference between the planner's torques and the recomputed ones (N m).
    pub torque_recompute_difference: Real,
    /// Largest relative violation of an internal-force limit (<= 0: none).
    pub force_limit_violation: Real,
    /// Largest `|qdot| / limit - 1` over joints with a speed limit (<= 0: none).
    pub speed_violation: Real,
    /// Largest `|qddot| / limit - 1` over joints with an acceleration limit (<= 0: none).
    pub acceleration_violation: Real,
    /// Number of gridpoints checked (for grid planners the last gridpoint, where no stage
    /// starts, is not checked).
    pub points: usize,
    /// Whether every check passed (residual <= 1e-9 N, no violation beyond the tolerance).
    pub ok: bool,
}

/// The report of a plan.
#[derive(Clone, Debug, Serialize)]
pub struct CoopReport {
    /// Per gridpoint (length N + 1).
    pub gridpoints: Vec<GridpointState>,
    /// The check.
    pub check: GridpointCheck,
    /// Load shares per arm at the gridpoints (`load_shares[i][k]`: arm i, gridpoint k).
    pub load_shares: Vec<Vec<Real>>,
}

/// Forces chosen at one `(s, u, x)`: the most interior ones (largest uniform relative slack).
#[derive(Clone, Debug, PartialEq)]
pub struct ForceChoice {
    /// Each arm's wrench at the centre of mass (full 6-vectors, world axes).
    pub wrenches: Vec<Vector6<Real>>,
    /// Shares (exact for the share model, empty otherwise).
    pub alpha: Vec<Real>,
    /// The LP variables (shares, or internal-force variables of the free model).
    pub variables: Vec<Real>,
    /// Value of every row (same order as the rows).
    pub values: Vec<Real>,
    /// The slack margin (relative).
    pub margin: Real,
}

fn scale_of(lo: Real, hi: Real) -> Real {
    let a = if lo.is_finite() { lo.abs() } else { 0.0 };
    let b = if hi.is_finite() { hi.abs() } else { 0.0 };
    a.max(b).max(1e-9)
}

/// Chooses the forces at `(u, x)` that keep every row farthest inside its bounds (a small LP:
/// maximize `t` subject to `lo + t w <= row <= hi - t w`, `t <= 1`, `w` the row's bound size).
/// Where several force distributions give that margin, a second LP picks the one closest (sum
/// of absolute differences) to `reference` (the variables of a neighbouring point: shares, or
/// internal-force variables), so that shares do not jump between gridpoints.
pub fn choose_forces(
    rows: &PointRows,
    u: Real,
    x: Real,
    reference: Option<&[Real]>,
) -> Result<ForceChoice> {
    let n_arms = rows.n_arms;
    let nv = if rows.shares { n_arms } else { rows.nz };
    let n = nv + 1;
    let mut a = Vec::new();
    let mut lo = Vec::new();
    let mut hi = Vec::new();
    for (k, r) in rows.rows.iter().enumerate() {
        let w = scale_of(r.lo, r.hi);
        let mut coef = vec![0.0; nv];
        let rest;
        if rows.shares {
            coef[r.arm] = r.p * u + r.q * x + r.r;
            rest = r.a * u + r.b * x + r.c;
        } else {
            coef.copy_from_slice(rows.e_row(k));
            rest = r.a * u + r.b * x + r.c;
        }
        if r.hi.is_finite() {
            a.extend_from_slice(&coef);
            a.push(w);
            lo.push(Real::NEG_INFINITY);
            hi.push(r.hi - rest);
        }
        if r.lo.is_finite() {
            a.extend_from_slice(&coef);
            a.push(-w);
            lo.push(r.lo - rest);
            hi.push(Real::INFINITY);
        }
    }
    let (mut vlo, mut vhi) = (vec![Real::NEG_INFINITY; n], vec![Real::INFINITY; n]);
    if rows.shares {
        let mut row = vec![1.0; nv];
        row.push(0.0);
        a.extend_from_slice(&row);
        lo.push(1.0);
        hi.push(1.0);
        for i in 0..nv {
            vlo[i] = 0.0;
            vhi[i] = 1.0;
        }
    }
    vhi[nv] = 1.0;
    vlo[nv] = -1e9;
    let mut c = vec![0.0; n];
    c[nv] = -1.0;
    let mut lp = DenseLp::new(n, lo.len().max(1));
    let p = DenseProblem {
        c: &c,
        a: &a,
        row_lo: &lo,
        row_hi: &hi,
        var_lo: &vlo,
        var_hi: &vhi,
    };
    let sol = lp.solve(&p, &DenseSettings::default())?;
    if sol.status != DenseStatus::Optimal {
        return Err(CoopError::Unsupported(format!(
            "choosing the forces at s = {} failed ({:?})",
            rows.s, sol.status
        )));
    }
    let mut v = sol.y[..nv].to_vec();
    let margin = sol.y[nv];
    if let Some(rf) = reference.filter(|r| r.len() == nv && nv > 0) {
        // Variables (v, t, d): min sum d, d >= |v - ref|, t >= margin - tol.
        let n2 = 2 * nv + 1;
        let m1 = lo.len();
        let mut a2 = Vec::with_capacity((m1 + 2 * nv) * n2);
        for k in 0..m1 {
            a2.extend_from_slice(&a[k * n..(k + 1) * n]);
            a2.extend(std::iter::repeat_n(0.0, nv));
        }
        let (mut lo2, mut hi2) = (lo.clone(), hi.clone());
        for i in 0..nv {
            for sgn in [1.0, -1.0] {
                let mut row = vec![0.0; n2];
                row[i] = -sgn;
                row[n + i] = 1.0;
                a2.extend_from_slice(&row);
                lo2.push(-sgn * rf[i]);
                hi2.push(Real::INFINITY);
            }
        }
        let mut vlo2 = vlo.clone();
        let mut vhi2 = vhi.clone();
        vlo2[nv] = margin - 1e-9 * margin.abs().max(1e-3);
        vlo2.extend(std::iter::repeat_n(0.0, nv));
        vhi2.extend(std::iter::repeat_n(Real::INFINITY, nv));
        let mut c2 = vec![0.0; n2];
        for i in 0..nv {
            c2[n + i] = 1.0;
        }
        let mut lp2 = DenseLp::new(n2, lo2.len());
        let p2 = DenseProblem {
            c: &c2,
            a: &a2,
            row_lo: &lo2,
            row_hi: &hi2,
            var_lo: &vlo2,
            var_hi: &vhi2,
        };
        let sol2 = lp2.solve(&p2, &DenseSettings::default())?;
        if sol2.status == DenseStatus::Optimal {
            v.copy_from_slice(&sol2.y[..nv]);
        }
    }
    let map = &rows.map;
    let reduced = if rows.shares {
        map.wrenches_shares(u, x, &v)
    } else {
        map.wrenches_free(u, x, &v)
    };
    let values = rows
        .rows
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let base = r.a * u + r.b * x + r.c;
            if rows.shares {
                base + v[r.arm] * (r.p * u + r.q * x + r.r)
            } else {
                base + rows
                    .e_row(k)
                    .iter()
                    .zip(&v)
                    .map(|(e, z)| e * z)
                    .sum::<Real>()
            }
        })
        .collect();
    Ok(ForceChoice {
        variables: v.clone(),
        wrenches: reduced.iter().map(|w| map.full(w)).collect(),
        alpha: if rows.shares { v } else { Vec::new() },
        values,
        margin,
    })
}

fn arr(v: &Vector6<Real>) -> [Real; 6] {
    [v[0], v[1], v[2], v[3], v[4], v[5]]
}

/// Builds the report of a solved plan (an error for an infeasible one).
pub fn report(sys: &CoopSystem, plan: &CoopPlan, settings: &ReportSettings) -> Result<CoopReport> {
    let Outcome::Solved(profile) = &plan.outcome else {
        return Err(CoopError::Unsupported(
            "the plan is infeasible: there is nothing to report".into(),
        ));
    };
    let shares = !matches!(plan.engine, Engine::Lp);
    let times = profile.times();
    let sdot = profile.sdot();
    let n_pts = profile.grid.len();
    let mut ws = sys.workspace();
    let mut pt = SystemPoint::new(sys);
    let mut rows = PointRows::default();
    let mut data: Vec<_> = sys.arms.iter().map(|a| a.model.create_data()).collect();
    let mut out = Vec::with_capacity(n_pts);
    let mut check = GridpointCheck {
        object_equation_residual: 0.0,
        grasp_acceleration_mismatch: 0.0,
        torque_violation: Real::NEG_INFINITY,
        torque_utilization: 0.0,
        torque_recompute_difference: 0.0,
        force_limit_violation: Real::NEG_INFINITY,
        speed_violation: Real::NEG_INFINITY,
        acceleration_violation: Real::NEG_INFINITY,
        points: 0,
        ok: true,
    };
    let mut shares_out = vec![Vec::with_capacity(n_pts); sys.n_arms()];
    let mut reference: Option<Vec<Real>> = None;
    for k in 0..n_pts {
        let s = profile.grid[k];
        let x = profile.x[k].max(0.0);
        let u = plan.gridpoint_u.get(k).copied().unwrap_or(0.0);
        let sd = sdot[k];
        sys.eval_point(s, k + 1 == n_pts, &mut ws, &mut pt)?;
        build_rows(sys, &pt, shares, &mut rows)?;
        let choice = choose_forces(&rows, u, x, reference.as_deref())?;
        reference = Some(choice.variables.clone());
        let p_req = pt.wrench.at(u, x);
        let mut arms = Vec::with_capacity(sys.n_arms());
        let mut binding = Vec::new();
        let checked = plan.method.is_ni() || k + 1 < n_pts;
        for (kr, r) in rows.rows.iter().enumerate() {
            let v = choice.values[kr];
            let w = scale_of(r.lo, r.hi);
            if (r.hi.is_finite() && r.hi - v <= settings.binding_tolerance * w)
                || (r.lo.is_finite() && v - r.lo <= settings.binding_tolerance * w)
            {
                binding.push(r.id.name(sys));
            }
            if let (LimitId::Force { .. }, true) = (r.id, checked) {
                let viol = (v - r.hi).max(r.lo - v) / w;
                check.force_limit_violation = check.force_limit_violation.max(viol);
            }
        }
        let mut com_acc: Option<Vector3<Real>> = None;
        let mut sum = Vector6::zeros();
        for i in 0..sys.n_arms() {
            let at = ArmAt {
                sys,
                pt: &pt,
                rows: &rows,
                choice: &choice,
                p_req: &p_req,
                u,
                x,
                sd,
                checked,
            };
            let (state, acc) = arm_state(&at, i, &mut data[i], &mut check)?;
            sum += Vector6::from_row_slice(&state.wrench);
            if let Some(ac) = acc {
                match com_acc {
                    None => com_acc = Some(ac),
                    Some(a0) => {
                        check.grasp_acceleration_mismatch =
                            check.grasp_acceleration_mismatch.max((ac - a0).amax());
                    }
                }
            }
            shares_out[i].push(state.share);
            arms.push(state);
        }
        // Object equation: the wrench sum against the object's dynamics from the first rigid
        // arm's kinematics (or from the object path when no grasp is rigid).
        if checked {
            let residual = object_residual(sys, &pt, &arms, &mut data, sum, u, x, sd)?;
            check.object_equation_residual = check.object_equation_residual.max(residual);
            check.points += 1;
        }
        out.push(GridpointState {
            s,
            t: times[k],
            sdot: sd,
            sddot: u,
            required: arr(&p_req),
            arms,
            binding,
            margin: choice.margin,
        });
    }
    if check.torque_violation == Real::NEG_INFINITY {
        check.torque_violation = 0.0;
    }
    for v in [
        &mut check.force_limit_violation,
        &mut check.speed_violation,
        &mut check.acceleration_violation,
    ] {
        if *v == Real::NEG_INFINITY {
            *v = 0.0;
        }
    }
    check.ok = check.object_equation_residual <= 1e-9
        && check.torque_violation <= settings.violation_tolerance
        && check.force_limit_violation <= settings.violation_tolerance
        && check.speed_violation <= settings.violation_tolerance
        && check.acceleration_violation <= settings.violation_tolerance;
    Ok(CoopReport {
        gridpoints: out,
        check,
        load_shares: shares_out,
    })
}

/// What the state of one arm at one gridpoint is computed from.
struct ArmAt<'a> {
    sys: &'a CoopSystem,
    pt: &'a SystemPoint,
    rows: &'a PointRows,
    choice: &'a ForceChoice,
    p_req: &'a Vector6<Real>,
    u: Real,
    x: Real,
    sd: Real,
    /// Whether the gridpoint's limits are checked.
    checked: bool,
}

/// Arm `i`'s joint states, torques (from the rows' forces and recomputed by RNEA with the
/// grasp wrench), wrench, internal wrench and load share at one gridpoint, its limits checked
/// into `check`; with the object's centre-of-mass acceleration from this arm's kinematics
/// when its grasp is rigid.
fn arm_state(
    at: &ArmAt<'_>,
    i: usize,
    data: &mut tandem_model::Data,
    check: &mut GridpointCheck,
) -> Result<(ArmState, Option<Vector3<Real>>)> {
    let (sys, pt, u, x, sd) = (at.sys, at.pt, at.u, at.x, at.sd);
    let arm = &sys.arms[i];
    let ap = &pt.arms[i];
    let n = arm.model.dof();
    let qdot: Vec<Real> = ap.dq.iter().map(|d| d * sd).collect();
    let qddot: Vec<Real> = (0..n).map(|j| ap.dq[j] * u + ap.ddq[j] * x).collect();
    let torque: Vec<Real> = (0..n)
        .map(|j| {
            at.rows
                .rows
                .iter()
                .position(|r| r.id == LimitId::Torque { arm: i, joint: j })
                .map_or(Real::NAN, |kr| at.choice.values[kr])
        })
        .collect();
    let w = at.choice.wrenches[i];
    let f = w.fixed_rows::<3>(0).into_owned();
    let m_c = w.fixed_rows::<3>(3).into_owned();
    let mut torque_check = vec![0.0; n];
    grasp_torques(
        sys,
        i,
        data,
        [&ap.q, &qdot, &qddot, &ap.dq],
        (&w, pt.object.com - ap.grasp),
        &mut torque_check,
    )?;
    if at.checked {
        for j in 0..n {
            let jl = arm.model.joint(j).limits;
            if jl.velocity.is_finite() {
                check.speed_violation =
                    check.speed_violation.max(qdot[j].abs() / jl.velocity - 1.0);
            }
            if jl.acceleration.is_finite() {
                check.acceleration_violation = check
                    .acceleration_violation
                    .max(qddot[j].abs() / jl.acceleration - 1.0);
            }
            let lim = arm.torque_limits[j];
            if lim.is_finite() {
                let r = torque_check[j].abs() / lim;
                check.torque_utilization = check.torque_utilization.max(r);
                check.torque_violation = check.torque_violation.max(r - 1.0);
            }
            check.torque_recompute_difference = check
                .torque_recompute_difference
                .max((torque_check[j] - torque[j]).abs());
        }
    }
    // The object's centre-of-mass acceleration from this arm's kinematics.
    let com_acc = if sys.grasps[i].contact == Contact::Rigid {
        let (ac, _, _) = com_motion(arm, data, &ap.q, &qdot, &qddot, pt.object.com - ap.grasp)?;
        Some(ac)
    } else {
        None
    };
    let fp = at.p_req.fixed_rows::<3>(0).into_owned();
    let share = if at.choice.alpha.is_empty() {
        let d = fp.norm_squared();
        if d > 0.0 { f.dot(&fp) / d } else { Real::NAN }
    } else {
        at.choice.alpha[i]
    };
    let internal = w - at.p_req * share;
    let [t, nrm, b] = pt.frame;
    let state = ArmState {
        q: ap.q.clone(),
        qdot,
        qddot,
        torque,
        torque_check,
        torque_limit: arm.torque_limits.clone(),
        wrench: arr(&w),
        wrench_path: [f.dot(&t), f.dot(&nrm), f.dot(&b), m_c.x, m_c.y, m_c.z],
        internal: arr(&internal),
        share,
    };
    Ok((state, com_acc))
}

/// Arm `i`'s joint torques at the joint state `[q, qdot, qddot]` when it applies `wrench` to
/// the object (at the centre of mass, world axes; `r` from the grasp point to the centre of
/// mass): `rnea_with_wrenches` with the opposite wrench at the grasp frame, plus Coulomb
/// friction in the direction of the joint's path derivative `dq` (the rows' model: the path
/// is traversed forward, also from rest) (N m or N, into `out`, the arm's dof).
pub(crate) fn grasp_torques(
    sys: &CoopSystem,
    i: usize,
    data: &mut tandem_model::Data,
    [q, qdot, qddot, dq]: [&[Real]; 4],
    (wrench, r): (&Vector6<Real>, Vector3<Real>),
    out: &mut [Real],
) -> Result<()> {
    let arm = &sys.arms[i];
    let f = wrench.fixed_rows::<3>(0).into_owned();
    let moment = wrench.fixed_rows::<3>(3).into_owned() + r.cross(&f);
    let ext = ExternalWrench {
        frame: arm.grasp_frame,
        force: -f,
        moment: -moment,
    };
    let tau = rnea_with_wrenches(&arm.model, data, q, qdot, qddot, &sys.gravity, &[ext]).map_err(
        |source| CoopError::Model {
            arm: arm.name.clone(),
            source,
        },
    )?;
    for (j, (o, t)) in out.iter_mut().zip(tau).enumerate() {
        let cf = arm.model.joint(j).actuator.coulomb_friction;
        *o = t + cf * dq[j].signum() * (dq[j] != 0.0) as i32 as Real;
    }
    Ok(())
}

/// The object's centre-of-mass acceleration, angular velocity and angular acceleration from
/// an arm's grasp frame (rigid grasp; `r` from the grasp point to the centre of mass).
fn com_motion(
    arm: &crate::arm::Arm,
    data: &mut tandem_model::Data,
    q: &[Real],
    qdot: &[Real],
    qddot: &[Real],
    r: Vector3<Real>,
) -> Result<(Vector3<Real>, Vector3<Real>, Vector3<Real>)> {
    let merr = |source| CoopError::Model {
        arm: arm.name.clone(),
        source,
    };
    let v = frame_velocity(&arm.model, data, q, qdot, arm.grasp_frame).map_err(merr)?;
    let acc =
        frame_acceleration(&arm.model, data, q, qdot, qddot, arm.grasp_frame).map_err(merr)?;
    let om = v.fixed_rows::<3>(3).into_owned();
    let al = acc.fixed_rows::<3>(3).into_owned();
    let ac = acc.fixed_rows::<3>(0).into_owned() + al.cross(&r) + om.cross(&om.cross(&r));
    Ok((ac, om, al))
}

/// The object equation's residual at one gridpoint: the sum of the arms' wrenches against the
/// object's dynamics from the first rigid arm's kinematics (or from the object path when no
/// grasp is rigid), largest component (N, N m).
#[allow(clippy::too_many_arguments)]
fn object_residual(
    sys: &CoopSystem,
    pt: &SystemPoint,
    arms: &[ArmState],
    data: &mut [tandem_model::Data],
    sum: Vector6<Real>,
    u: Real,
    x: Real,
    sd: Real,
) -> Result<Real> {
    let (ac, om, al) = match sys.grasps.iter().position(|g| g.contact == Contact::Rigid) {
        Some(i) => {
            let st = &arms[i];
            let r = pt.object.com - pt.arms[i].grasp;
            com_motion(&sys.arms[i], &mut data[i], &st.q, &st.qdot, &st.qddot, r)?
        }
        None => {
            let o = &pt.object;
            (
                o.dcom * u + o.ddcom * x,
                o.omega * sd,
                o.omega * u + o.domega * x,
            )
        }
    };
    let rot = pt.object.rot;
    let iw = rot * sys.object.object.inertia * rot.transpose();
    let fr = (ac - sys.gravity) * sys.object.object.mass;
    let mr = iw * al + om.cross(&(iw * om));
    let req = Vector6::new(fr.x, fr.y, fr.z, mr.x, mr.y, mr.z);
    Ok((sum - req).amax())
}

/// The maximum velocity curve `sdot_max(s)` at the gridpoints `s` (1/s; infinite where no
/// limit bounds the speed, 0 where no speed is admissible): the largest `x` with an
/// admissible `u`, by bisection with the method's engine.
pub fn max_velocity_curve(sys: &CoopSystem, engine: Engine, s: &[Real]) -> Result<Vec<Real>> {
    let shares = crate::oracle::check_engine(sys, engine)?;
    let mut ws = sys.workspace();
    let mut pt = SystemPoint::new(sys);
    let mut rows = PointRows::default();
    let mut b = Bounder::new(engine, sys.n_arms());
    let mut out = Vec::with_capacity(s.len());
    for (k, &sk) in s.iter().enumerate() {
        sys.eval_point(sk, k + 1 == s.len() && s.len() > 1, &mut ws, &mut pt)?;
        build_rows(sys, &pt, shares, &mut rows)?;
        let mut ok = |x: Real| -> Result<bool> {
            Ok(matches!(b.one(&rows, x, true)?, OneBound::Bounded { .. }))
        };
        if !ok(0.0)? {
            out.push(0.0);
            continue;
        }
        if rows.x_hi.is_finite() && ok(rows.x_hi)? {
            out.push(rows.x_hi.sqrt());
            continue;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        while ok(hi)? {
            lo = hi;
            hi *= 2.0;
            if hi > 1e12 {
                break;
            }
        }
        if hi > 1e12 {
            out.push(Real::INFINITY);
            continue;
        }
        let hi0 = hi.min(rows.x_hi);
        let mut hi = hi0;
        while hi - lo > 1e-10 * hi {
            let m = 0.5 * (lo + hi);
            if ok(m)? {
                lo = m;
            } else {
                hi = m;
            }
        }
        out.push(lo.sqrt());
    }
    Ok(out)
}
