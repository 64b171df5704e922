//! Canonical rows of the cooperative problem at one path parameter (docs/notation.md's
//! `lo <= a u + b x + c + E y <= hi`, with torques and the object equation eliminated).
//!
//! Two forms, one per force model:
//!
//! * **Free internal forces** ([`crate::ForceModel::Free`]): the object equation `G y = P(u, x)` (grasp
//!   matrix `G`, force variables `y` of all arms) is solved for `k` pivot variables, so that
//!   `y = Yp P(u, x) + Yz z` with `z` the remaining (internal-force) variables. Every torque and
//!   force-limit row becomes `lo <= a u + b x + c + e . z <= hi`: an LP in `(u, z)` at a phase-plane
//!   point, in `(u, x, z)` on a reachability stage.
//! * **Load shares** ([`crate::ForceModel::Shares`]): `F_i = alpha_i P + F_Ii`; a row of arm `i` reads
//!   `lo <= a u + b x + c + alpha_i (p u + q x + r) <= hi`, linear in `alpha` at fixed `(u, x)` and
//!   in `(u, x)` at fixed `alpha`, but not jointly: the OLD search of `shares.rs` handles it.
//!
//! First-order limits (joint speeds) become an upper bound on `x`; joint acceleration limits are
//! rows without forces.

use crate::Real;
use crate::error::{CoopError, Result};
use crate::forces::Component;
use crate::system::{CoopSystem, SystemPoint};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use tandem_topp::RowId;

/// Which limit a row (or an `x` bound) comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
#[non_exhaustive]
pub enum LimitId {
    /// Joint torque of an arm.
    Torque {
        /// Arm index.
        arm: usize,
        /// Joint index.
        joint: usize,
    },
    /// An internal-force limit on a wrench component of an arm.
    Force {
        /// Arm index.
        arm: usize,
        /// The component.
        component: Component,
    },
    /// Joint acceleration limit.
    JointAcceleration {
        /// Arm index.
        arm: usize,
        /// Joint index.
        joint: usize,
    },
    /// Joint speed limit (bounds `x`).
    JointVelocity {
        /// Arm index.
        arm: usize,
        /// Joint index.
        joint: usize,
    },
    /// A load share at its bound (`alpha_i >= 0`).
    Share {
        /// Arm index.
        arm: usize,
    },
}

impl LimitId {
    /// The `tandem_topp::RowId` of this limit: `constraint` = the kind (0 torque, 1 force, 2
    /// joint acceleration, 3 joint speed, 4 share), `row` = the joint or force component,
    /// `device` = the arm.
    pub fn to_row_id(self) -> RowId {
        let (constraint, device, row) = match self {
            LimitId::Torque { arm, joint } => (0, arm, joint),
            LimitId::Force { arm, component } => (1, arm, component.index()),
            LimitId::JointAcceleration { arm, joint } => (2, arm, joint),
            LimitId::JointVelocity { arm, joint } => (3, arm, joint),
            LimitId::Share { arm } => (4, arm, 0),
        };
        RowId {
            constraint,
            row,
            device,
        }
    }

    /// The inverse of [`LimitId::to_row_id`].
    pub fn from_row_id(id: RowId) -> Option<Self> {
        let (arm, j) = (id.device, id.row);
        Some(match id.constraint {
            0 => LimitId::Torque { arm, joint: j },
            1 => LimitId::Force {
                arm,
                component: *Component::ALL.get(j)?,
            },
            2 => LimitId::JointAcceleration { arm, joint: j },
            3 => LimitId::JointVelocity { arm, joint: j },
            4 => LimitId::Share { arm },
            _ => return None,
        })
    }

    /// The arm concerned.
    pub fn arm(self) -> usize {
        match self {
            LimitId::Torque { arm, .. }
            | LimitId::Force { arm, .. }
            | LimitId::JointAcceleration { arm, .. }
            | LimitId::JointVelocity { arm, .. }
            | LimitId::Share { arm } => arm,
        }
    }

    /// A readable name: `arm[robot2].joint_torque[joint2]`.
    pub fn name(self, sys: &CoopSystem) -> String {
        let arm = &sys.arms[self.arm().min(sys.arms.len() - 1)];
        let joint = |j: usize| {
            if j < arm.model.dof() {
                arm.model.joint(j).name.clone()
            } else {
                format!("#{j}")
            }
        };
        match self {
            LimitId::Torque { joint: j, .. } => {
                format!("arm[{}].joint_torque[{}]", arm.name, joint(j))
            }
            LimitId::Force { component, .. } => {
                format!("arm[{}].internal_force[{}]", arm.name, component.name())
            }
            LimitId::JointAcceleration { joint: j, .. } => {
                format!("arm[{}].joint_acceleration[{}]", arm.name, joint(j))
            }
            LimitId::JointVelocity { joint: j, .. } => {
                format!("arm[{}].joint_velocity[{}]", arm.name, joint(j))
            }
            LimitId::Share { .. } => format!("arm[{}].load_share", arm.name),
        }
    }
}

/// One row `lo <= a u + b x + c + alpha_arm (p u + q x + r) + e . z <= hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoopRow {
    /// Coefficient of `u`.
    pub a: Real,
    /// Coefficient of `x`.
    pub b: Real,
    /// Constant.
    pub c: Real,
    /// Share model: coefficient of `alpha_arm u`.
    pub p: Real,
    /// Share model: coefficient of `alpha_arm x`.
    pub q: Real,
    /// Share model: coefficient of `alpha_arm`.
    pub r: Real,
    /// Lower bound.
    pub lo: Real,
    /// Upper bound.
    pub hi: Real,
    /// The arm whose share multiplies `p, q, r`.
    pub arm: usize,
    /// Where the row comes from.
    pub id: LimitId,
}

/// How to turn the LP variables back into each arm's wrench at the object's centre of mass.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForceMap {
    /// Used wrench components (indices into 6-vectors; k of them).
    pub comps: &'static [usize],
    /// Required wrench `P = H u + C1 x + C0`, used components (the first k entries; the rest
    /// zero).
    pub h: [Real; 6],
    /// See `h`.
    pub c1: [Real; 6],
    /// See `h`.
    pub c0: [Real; 6],
    /// Share model: internal wrench of each arm, world axes, used components (first k
    /// entries).
    pub internal: Vec<[Real; 6]>,
    /// Free model: per arm, `gw_i` (k x k_i): COM wrench per unit of the arm's variables.
    pub gw: Vec<DMatrix<Real>>,
    /// Free model: per arm, `Yp_i P` split into coefficients of `u`, `x` and 1 (length k_i each).
    pub yp: Vec<[DVector<Real>; 3]>,
    /// Free model: per arm, `Yz_i` (k_i x nz).
    pub yz: Vec<DMatrix<Real>>,
}

impl ForceMap {
    /// The required wrench at `(u, x)` (used components).
    pub fn required(&self, u: Real, x: Real) -> Vec<Real> {
        (0..self.comps.len())
            .map(|c| self.h[c] * u + self.c1[c] * x + self.c0[c])
            .collect()
    }

    /// Each arm's wrench at the centre of mass (used components) for the share model.
    pub fn wrenches_shares(&self, u: Real, x: Real, alpha: &[Real]) -> Vec<Vec<Real>> {
        let p = self.required(u, x);
        alpha
            .iter()
            .enumerate()
            .map(|(i, a)| {
                p.iter()
                    .zip(&self.internal[i])
                    .map(|(pc, fi)| a * pc + fi)
                    .collect()
            })
            .collect()
    }

    /// Each arm's force variables `y_i` for the free model.
    pub fn variables_free(&self, u: Real, x: Real, z: &[Real]) -> Vec<DVector<Real>> {
        let zv = DVector::from_column_slice(z);
        self.yp
            .iter()
            .zip(&self.yz)
            .map(|(yp, yz)| &yp[0] * u + &yp[1] * x + &yp[2] + yz * &zv)
            .collect()
    }

    /// Each arm's wrench at the centre of mass (used components) for the free model.
    pub fn wrenches_free(&self, u: Real, x: Real, z: &[Real]) -> Vec<Vec<Real>> {
        self.variables_free(u, x, z)
            .iter()
            .zip(&self.gw)
            .map(|(y, gw)| (gw * y).iter().copied().collect())
            .collect()
    }

    /// A reduced wrench as a full 6-vector (zeros for unused components).
    pub fn full(&self, w: &[Real]) -> nalgebra::Vector6<Real> {
        let mut v = nalgebra::Vector6::zeros();
        for (k, &c) in self.comps.iter().enumerate() {
            v[c] = w[k];
        }
        v
    }
}

/// All rows at one path parameter.
#[derive(Clone, Debug, Default)]
pub struct PointRows {
    /// Path parameter.
    pub s: Real,
    /// Upper bound on `x` from joint speed limits (infinite without).
    pub x_hi: Real,
    /// The limit giving `x_hi`.
    pub x_hi_id: Option<LimitId>,
    /// Whether the rows are in share form (else free form).
    pub shares: bool,
    /// Number of arms.
    pub n_arms: usize,
    /// Number of internal-force variables `z` (free form; 0 in share form).
    pub nz: usize,
    /// The rows.
    pub rows: Vec<CoopRow>,
    /// Free form: `e` of every row, row-major (`rows.len() * nz`).
    pub e: Vec<Real>,
    /// From variables back to wrenches.
    pub map: ForceMap,
}

impl PointRows {
    /// `e` of row `k` (length nz).
    pub fn e_row(&self, k: usize) -> &[Real] {
        &self.e[k * self.nz..(k + 1) * self.nz]
    }
}

/// Builds the rows of `pt` in share form (`shares = true`) or free form, with the system's
/// limits tightened where its [`CoopSystem::tightening`] says (certified planning).
pub fn build_rows(
    sys: &CoopSystem,
    pt: &SystemPoint,
    shares: bool,
    out: &mut PointRows,
) -> Result<()> {
    build_untightened_rows(sys, pt, shares, out)?;
    if let Some(t) = &sys.tightening {
        t.apply(out);
    }
    Ok(())
}

fn build_untightened_rows(
    sys: &CoopSystem,
    pt: &SystemPoint,
    shares: bool,
    out: &mut PointRows,
) -> Result<()> {
    out.s = pt.s;
    out.shares = shares;
    out.n_arms = sys.n_arms();
    out.rows.clear();
    out.e.clear();
    out.x_hi = Real::INFINITY;
    out.x_hi_id = None;
    let k = pt.comps.len();
    let h = pt.reduce(&pt.wrench.h);
    let c1 = pt.reduce(&pt.wrench.c1);
    let c0 = pt.reduce(&pt.wrench.c0);
    let map = &mut out.map;
    map.comps = pt.comps;
    map.h = h;
    map.c1 = c1;
    map.c0 = c0;
    let (h, c1, c0) = (&map.h[..k], &map.c1[..k], &map.c0[..k]);
    map.internal.clear();
    map.internal.reserve(pt.arms.len());
    map.gw.clear();
    map.yp.clear();
    map.yz.clear();
    // Joint speed and acceleration limits.
    for (i, (arm, ap)) in sys.arms.iter().zip(&pt.arms).enumerate() {
        for j in 0..arm.model.dof() {
            let lim = arm.model.joint(j).limits;
            let dq = ap.dq[j].abs();
            if lim.velocity.is_finite() && dq > 0.0 {
                let id = LimitId::JointVelocity { arm: i, joint: j };
                let cut = sys.tightening.as_ref().map_or(0.0, |t| t.at(pt.s, id));
                let xv = (lim.velocity * (1.0 - cut) / dq).powi(2);
                if xv < out.x_hi {
                    out.x_hi = xv;
                    out.x_hi_id = Some(id);
                }
            }
            if lim.acceleration.is_finite() {
                out.rows.push(CoopRow {
                    a: ap.dq[j],
                    b: ap.ddq[j],
                    c: 0.0,
                    p: 0.0,
                    q: 0.0,
                    r: 0.0,
                    lo: -lim.acceleration,
                    hi: lim.acceleration,
                    arm: i,
                    id: LimitId::JointAcceleration { arm: i, joint: j },
                });
            }
        }
    }
    let n_plain = out.rows.len();
    if shares {
        out.nz = 0;
        for (i, ap) in pt.arms.iter().enumerate() {
            // World-axes internal wrench (given in object axes).
            let fi_obj = sys.forces.internal(i);
            let r = pt.object.rot;
            let f = r * fi_obj.fixed_rows::<3>(0);
            let m = r * fi_obj.fixed_rows::<3>(3);
            let fi_w = nalgebra::Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
            let fi = pt.reduce(&fi_w);
            let dot = |w: &[Real], v: &[Real]| w.iter().zip(v).map(|(a, b)| a * b).sum::<Real>();
            let mut row_buf = [0.0; 6];
            for j in 0..ap.tq.nrows() {
                let w = &mut row_buf[..k];
                for (c, wc) in w.iter_mut().enumerate() {
                    *wc = ap.tq[(j, c)];
                }
                let t = sys.arms[i].torque_limits[j];
                out.rows.push(CoopRow {
                    a: ap.a[j],
                    b: ap.b[j],
                    c: ap.c[j] + dot(w, &fi),
                    p: dot(w, h),
                    q: dot(w, c1),
                    r: dot(w, c0),
                    lo: -t,
                    hi: t,
                    arm: i,
                    id: LimitId::Torque { arm: i, joint: j },
                });
            }
            for l in sys.limits.iter().filter(|l| l.arm.is_none_or(|a| a == i)) {
                if !l.component.exists_in(sys.space) {
                    continue;
                }
                let w = pt.component_axis(l.component);
                out.rows.push(CoopRow {
                    a: 0.0,
                    b: 0.0,
                    c: dot(&w, &fi),
                    p: dot(&w, h),
                    q: dot(&w, c1),
                    r: dot(&w, c0),
                    lo: l.lo,
                    hi: l.hi,
                    arm: i,
                    id: LimitId::Force {
                        arm: i,
                        component: l.component,
                    },
                });
            }
            map.internal.push(fi);
        }
        return Ok(());
    }
    // Free form: eliminate the object equation with the system's pivot columns.
    let g = pt.grasp_matrix();
    let m = g.ncols();
    let piv = &sys.pivots;
    let nz = m - k;
    out.nz = nz;
    let mut gb = DMatrix::zeros(k, k);
    for (c, &j) in piv.iter().enumerate() {
        gb.set_column(c, &g.column(j));
    }
    let free: Vec<usize> = (0..m).filter(|j| !piv.contains(j)).collect();
    let mut gn = DMatrix::zeros(k, nz);
    for (c, &j) in free.iter().enumerate() {
        gn.set_column(c, &g.column(j));
    }
    let lu = gb.lu();
    let gb_inv = lu
        .try_inverse()
        .ok_or_else(|| CoopError::InconsistentGrasp {
            grasp: "all".into(),
            reason: format!(
                "the grasps cannot balance every object wrench at s = {:.6} (singular grasp matrix)",
                pt.s
            ),
        })?;
    // y_piv = Gb^-1 (P - Gn z), y_free = z.
    let yp_full = DMatrix::from_fn(m, k, |r, c| {
        piv.iter()
            .position(|&j| j == r)
            .map_or(0.0, |pi| gb_inv[(pi, c)])
    });
    let gbgn = &gb_inv * &gn;
    let yz_full = DMatrix::from_fn(m, nz, |r, c| {
        if let Some(pi) = piv.iter().position(|&j| j == r) {
            -gbgn[(pi, c)]
        } else {
            let fi = free.iter().position(|&j| j == r).unwrap_or(usize::MAX);
            if fi == c { 1.0 } else { 0.0 }
        }
    });
    let hv = DVector::from_column_slice(h);
    let c1v = DVector::from_column_slice(c1);
    let c0v = DVector::from_column_slice(c0);
    let mut off = 0;
    for (i, ap) in pt.arms.iter().enumerate() {
        let ki = ap.gw.ncols();
        let ypi = yp_full.rows(off, ki).clone_owned();
        let yzi = yz_full.rows(off, ki).clone_owned();
        off += ki;
        let yh = &ypi * &hv;
        let yc1 = &ypi * &c1v;
        let yc0 = &ypi * &c0v;
        let mut push = |w: &DVector<Real>, base: (Real, Real, Real), lo: Real, hi: Real, id| {
            out.rows.push(CoopRow {
                a: base.0 + w.dot(&yh),
                b: base.1 + w.dot(&yc1),
                c: base.2 + w.dot(&yc0),
                p: 0.0,
                q: 0.0,
                r: 0.0,
                lo,
                hi,
                arm: i,
                id,
            });
            let e = yzi.transpose() * w;
            out.e.extend(e.iter());
        };
        for j in 0..ap.tq.nrows() {
            let w = ap.tq.row(j).transpose();
            let t = sys.arms[i].torque_limits[j];
            push(
                &w,
                (ap.a[j], ap.b[j], ap.c[j]),
                -t,
                t,
                LimitId::Torque { arm: i, joint: j },
            );
        }
        for l in sys.limits.iter().filter(|l| l.arm.is_none_or(|a| a == i)) {
            if !l.component.exists_in(sys.space) {
                continue;
            }
            let axis = DVector::from_column_slice(&pt.component_axis(l.component)[..k]);
            let w = ap.gw.transpose() * axis;
            push(
                &w,
                (0.0, 0.0, 0.0),
                l.lo,
                l.hi,
                LimitId::Force {
                    arm: i,
                    component: l.component,
                },
            );
        }
        map.gw.push(ap.gw.clone());
        map.yp.push([yh, yc1, yc0]);
        map.yz.push(yzi);
    }
    // Rows without forces have zero e.
    let mut e = vec![0.0; n_plain * nz];
    e.extend_from_slice(&out.e);
    out.e = e;
    Ok(())
}
