//! Equations of motion `M(q) qdd + h(q, qd) + K q + D qd = B u` of an [`Arm`], and of an arm
//! on a prescribed base ([`MobileArm`]): the arm's accelerations, the state equation
//! `x' = f(t, x, u)` and its exact Jacobians.
//!
//! `T = 1/2 sum_p m_p |J_p qd|^2 + 1/2 sum_a I_a (a_a . qd)^2` over the quadrature points
//! `p` (and joint and payload masses) and the rotary inertias `a`, with `J_p = dr_p/dq` and
//! `a_a = d alpha_a/dq`; hence `M = sum m J'J + sum I a a'` and `h = sum m J' (Jdot qd) + sum
//! I a (adot . qd)`, which is the Christoffel form of `dM/dq`. `J` comes from one dual-number
//! pass per coordinate, `Jdot qd` from one second-order dual pass along `qd`.

use super::ModelError;
use super::arm::Arm;
use super::base::{BaseMotion, BaseState};
use nalgebra::{DMatrix, DVector};
use num_dual::{Dual, Dual2, Dual64, DualNum};

/// `M` (row-major, `nq x nq`) and, when asked, `h` (length `nq`) at `q`, `qd`, in any number
/// type.
pub(crate) fn mass_and_bias<T: DualNum<f64> + Copy>(
    arm: &Arm,
    q: &[T],
    qd: Option<&[T]>,
) -> (Vec<T>, Vec<T>) {
    let nq = q.len();
    let pm = arm.point_masses();
    let ai = arm.angle_inertias();
    let np = pm.len();
    let na = ai.len();
    // Columns of the Jacobians: jx[p * nq + k].
    let mut jx = vec![T::zero(); np * nq];
    let mut jy = vec![T::zero(); np * nq];
    let mut ja = vec![T::zero(); na * nq];
    let mut qq: Vec<Dual<T, f64>> = q.iter().map(|&v| Dual::from_re(v)).collect();
    for k in 0..nq {
        qq[k].eps = T::one();
        let kin = arm.kinematics(&qq);
        for p in 0..np {
            jx[p * nq + k] = kin.pts[p][0].eps;
            jy[p * nq + k] = kin.pts[p][1].eps;
        }
        for a in 0..na {
            ja[a * nq + k] = kin.angles[a].eps;
        }
        qq[k].eps = T::zero();
    }
    let mut m = vec![T::zero(); nq * nq];
    for p in 0..np {
        if pm[p] == 0.0 {
            continue;
        }
        let (rx, ry) = (&jx[p * nq..(p + 1) * nq], &jy[p * nq..(p + 1) * nq]);
        for i in 0..nq {
            let (xi, yi) = (rx[i] * pm[p], ry[i] * pm[p]);
            for j in i..nq {
                m[i * nq + j] += xi * rx[j] + yi * ry[j];
            }
        }
    }
    for a in 0..na {
        if ai[a] == 0.0 {
            continue;
        }
        let r = &ja[a * nq..(a + 1) * nq];
        for i in 0..nq {
            let ri = r[i] * ai[a];
            for j in i..nq {
                m[i * nq + j] += ri * r[j];
            }
        }
    }
    for i in 0..nq {
        for j in 0..i {
            m[i * nq + j] = m[j * nq + i];
        }
    }
    let mut h = Vec::new();
    if let Some(qd) = qd {
        h = vec![T::zero(); nq];
        let q2: Vec<Dual2<T, f64>> = q
            .iter()
            .zip(qd)
            .map(|(&v, &w)| Dual2::new(v, w, T::zero()))
            .collect();
        let kin = arm.kinematics(&q2);
        for p in 0..np {
            if pm[p] == 0.0 {
                continue;
            }
            let (ax, ay) = (kin.pts[p][0].v2 * pm[p], kin.pts[p][1].v2 * pm[p]);
            for i in 0..nq {
                h[i] += jx[p * nq + i] * ax + jy[p * nq + i] * ay;
            }
        }
        for a in 0..na {
            if ai[a] == 0.0 {
                continue;
            }
            let aa = kin.angles[a].v2 * ai[a];
            for i in 0..nq {
                h[i] += ja[a * nq + i] * aa;
            }
        }
    }
    (m, h)
}

/// Solves `A x = b` for a symmetric positive definite `A` (row-major `n x n`) by Cholesky, in
/// any number type. None when `A` is not positive definite.
pub(crate) fn cholesky_solve<T: DualNum<f64> + Copy>(a: &[T], b: &[T]) -> Option<Vec<T>> {
    let n = b.len();
    let mut l = vec![T::zero(); n * n];
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= l[j * n + k] * l[j * n + k];
        }
        if d.re().is_nan() || d.re() <= 0.0 {
            return None;
        }
        let d = d.sqrt();
        l[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k];
            }
            l[i * n + j] = s / d;
        }
    }
    let mut y = b.to_vec();
    for i in 0..n {
        for k in 0..i {
            let t = l[i * n + k] * y[k];
            y[i] -= t;
        }
        y[i] /= l[i * n + i];
    }
    for i in (0..n).rev() {
        for k in i + 1..n {
            let t = l[k * n + i] * y[k];
            y[i] -= t;
        }
        y[i] /= l[i * n + i];
    }
    Some(y)
}

impl Arm {
    /// The full mass matrix `M(q)` (kg, kg m, kg m^2 by coordinate; `(3 + n_a) x (3 + n_a)`)
    /// at full coordinates `q` (length [`Arm::n_full`]). The base rows hold only the arm's
    /// inertia: the base's own is not modelled, its motion being prescribed.
    pub fn mass_matrix(&self, q: &[f64]) -> Result<DMatrix<f64>, ModelError> {
        self.check_len("q", q, self.n_full())?;
        let nq = q.len();
        let (m, _) = mass_and_bias(self, q, None);
        Ok(DMatrix::from_row_slice(nq, nq, &m))
    }

    /// The blocks of `M(q)` on the arm rows: `(M_aa (n_a x n_a), M_ab (n_a x 3))`, the arm
    /// block and its coupling to the base coordinates.
    pub fn mass_blocks(&self, q: &[f64]) -> Result<(DMatrix<f64>, DMatrix<f64>), ModelError> {
        let m = self.mass_matrix(q)?;
        let na = self.n_arm();
        Ok((
            m.view((3, 3), (na, na)).into_owned(),
            m.view((3, 0), (na, 3)).into_owned(),
        ))
    }

    /// The Coriolis and centrifugal vector `h(q, qd)` (N, N m; length `3 + n_a`), the
    /// Christoffel form of `dM/dq`, at full coordinates and rates (length [`Arm::n_full`]).
    pub fn bias(&self, q: &[f64], qd: &[f64]) -> Result<DVector<f64>, ModelError> {
        self.check_len("q", q, self.n_full())?;
        self.check_len("qd", qd, self.n_full())?;
        let (_, h) = mass_and_bias(self, q, Some(qd));
        Ok(DVector::from_vec(h))
    }

    /// The stiffness `K` on the arm coordinates (`n_a x n_a`, N/m on the modal block, zero on
    /// the joints): `K_jk = EI int phi_j'' phi_k'' dx` link by link.
    pub fn stiffness(&self) -> DMatrix<f64> {
        let na = self.n_arm();
        DMatrix::from_row_slice(na, na, &self.k)
    }

    /// The damping `D` on the arm coordinates (`n_a x n_a`).
    pub fn damping(&self) -> DMatrix<f64> {
        let na = self.n_arm();
        DMatrix::from_row_slice(na, na, &self.d)
    }

    /// The input matrix `B_a` (`n_a x n`): joint torque `u_i` (N m) is the generalized force on
    /// `th_i`, none on the modes.
    pub fn input_matrix(&self) -> DMatrix<f64> {
        let (na, n) = (self.n_arm(), self.n_links());
        DMatrix::from_fn(na, n, |i, j| if i == j { 1.0 } else { 0.0 })
    }

    /// Modal masses `int rho phi_j^2 dx` (kg; length `sum m_i`), mode by mode in coordinate
    /// order.
    pub fn modal_masses(&self) -> Vec<f64> {
        self.links
            .iter()
            .flat_map(|l| {
                (0..l.modes).map(move |a| {
                    (0..l.x.len())
                        .map(|p| l.m[p] * l.phi[p * l.modes + a].powi(2))
                        .sum::<f64>()
                })
            })
            .collect()
    }

    /// Kinetic energy `1/2 qd' M qd` plus elastic energy `1/2 q_a' K q_a` (J) at full `q`,
    /// `qd` (length [`Arm::n_full`]).
    pub fn energy(&self, q: &[f64], qd: &[f64]) -> Result<f64, ModelError> {
        let m = self.mass_matrix(q)?;
        self.check_len("qd", qd, self.n_full())?;
        let v = DVector::from_column_slice(qd);
        let qa = DVector::from_column_slice(&q[3..]);
        Ok(0.5 * (v.transpose() * &m * &v)[0] + 0.5 * (qa.transpose() * self.stiffness() * &qa)[0])
    }

    /// Arm accelerations `qdd_a = M_aa^-1 (B u - h_a - M_ab qdd_b - K q_a - D qd_a)` (length
    /// `n_a`) in any number type, for the base's state `base`.
    pub(crate) fn arm_accel_generic<T: DualNum<f64> + Copy>(
        &self,
        base: &BaseState,
        qa: &[T],
        qda: &[T],
        u: &[T],
    ) -> Option<Vec<T>> {
        let na = self.n_arm();
        let nq = na + 3;
        let mut q: Vec<T> = base.position.iter().map(|&v| T::from(v)).collect();
        q.extend_from_slice(qa);
        let mut qd: Vec<T> = base.velocity.iter().map(|&v| T::from(v)).collect();
        qd.extend_from_slice(qda);
        let (m, h) = mass_and_bias(self, &q, Some(&qd));
        let mut maa = vec![T::zero(); na * na];
        let mut rhs = vec![T::zero(); na];
        for i in 0..na {
            let r = 3 + i;
            let mut v = -h[r];
            if i < u.len() {
                v += u[i];
            }
            for (k, &a) in base.acceleration.iter().enumerate() {
                v -= m[r * nq + k] * a;
            }
            for j in 0..na {
                v -= qa[j] * self.k[i * na + j] + qda[j] * self.d[i * na + j];
                maa[i * na + j] = m[r * nq + 3 + j];
            }
            rhs[i] = v;
        }
        cholesky_solve(&maa, &rhs)
    }
}

/// An arm whose base follows a prescribed motion: the arm's equations in time.
#[derive(Clone, Debug)]
pub struct MobileArm {
    /// The arm.
    pub arm: Arm,
    /// The base's prescribed motion.
    pub base: BaseMotion,
}

/// `f(t, x, u)` and its Jacobians.
#[derive(Clone, Debug)]
pub struct StateJacobians {
    /// `f = [qd_a; qdd_a]` (length `2 n_a`).
    pub f: DVector<f64>,
    /// `df/dx` (`2 n_a x 2 n_a`), `x = [q_a; qd_a]`.
    pub dfdx: DMatrix<f64>,
    /// `df/du` (`2 n_a x n`).
    pub dfdu: DMatrix<f64>,
}

impl MobileArm {
    /// An arm on a base.
    pub fn new(arm: Arm, base: BaseMotion) -> Self {
        Self { arm, base }
    }

    /// Full coordinates and rates (length `3 + n_a`) from the base at `t` (s) and the arm's
    /// `q_a`, `qd_a` (length `n_a`).
    pub fn full_state(
        &self,
        t: f64,
        q_a: &[f64],
        qd_a: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>), ModelError> {
        let na = self.arm.n_arm();
        self.arm.check_len("q_a", q_a, na)?;
        self.arm.check_len("qd_a", qd_a, na)?;
        let b = self.base.state(t)?;
        let mut q = b.position.to_vec();
        q.extend_from_slice(q_a);
        let mut qd = b.velocity.to_vec();
        qd.extend_from_slice(qd_a);
        Ok((q, qd))
    }

    /// Arm accelerations `qdd_a` (rad/s^2, m/s^2; length `n_a`) at time `t` (s), arm
    /// coordinates and rates `q_a`, `qd_a` (length `n_a`) and joint torques `u` (N m, length
    /// n), the base following its prescribed motion.
    pub fn arm_acceleration(
        &self,
        t: f64,
        q_a: &[f64],
        qd_a: &[f64],
        u: &[f64],
    ) -> Result<DVector<f64>, ModelError> {
        let (na, n) = (self.arm.n_arm(), self.arm.n_links());
        self.arm.check_len("q_a", q_a, na)?;
        self.arm.check_len("qd_a", qd_a, na)?;
        self.arm.check_len("u", u, n)?;
        let b = self.base.state(t)?;
        self.arm
            .arm_accel_generic(&b, q_a, qd_a, u)
            .map(DVector::from_vec)
            .ok_or_else(|| not_pd(t))
    }

    /// The state equation `x' = f(t, x, u) = [qd_a; qdd_a]` (length `2 n_a`) for the state
    /// `x = [q_a; qd_a]` (length `2 n_a`) and torques `u` (N m, length n).
    pub fn state_derivative(
        &self,
        t: f64,
        x: &[f64],
        u: &[f64],
    ) -> Result<DVector<f64>, ModelError> {
        let na = self.arm.n_arm();
        self.arm.check_len("x", x, 2 * na)?;
        let a = self.arm_acceleration(t, &x[..na], &x[na..], u)?;
        Ok(DVector::from_iterator(
            2 * na,
            x[na..].iter().copied().chain(a.iter().copied()),
        ))
    }

    /// `f(t, x, u)` with its exact Jacobians `df/dx` and `df/du` (dual numbers: one pass per
    /// state, nested in the passes that build `M` and `h`).
    pub fn state_jacobians(
        &self,
        t: f64,
        x: &[f64],
        u: &[f64],
    ) -> Result<StateJacobians, ModelError> {
        let (na, n) = (self.arm.n_arm(), self.arm.n_links());
        let f = self.state_derivative(t, x, u)?;
        let b = self.base.state(t)?;
        let mut dfdx = DMatrix::zeros(2 * na, 2 * na);
        for i in 0..na {
            dfdx[(i, na + i)] = 1.0;
        }
        let mut xd: Vec<Dual64> = x.iter().map(|&v| Dual64::from_re(v)).collect();
        let ud: Vec<Dual64> = u.iter().map(|&v| Dual64::from_re(v)).collect();
        for k in 0..2 * na {
            xd[k].eps = 1.0;
            let a = self
                .arm
                .arm_accel_generic(&b, &xd[..na], &xd[na..], &ud)
                .ok_or_else(|| not_pd(t))?;
            for i in 0..na {
                dfdx[(na + i, k)] = a[i].eps;
            }
            xd[k].eps = 0.0;
        }
        // qdd_a is affine in u: df/du = [0; M_aa^-1 B_a].
        let (q, _) = self.full_state(t, &x[..na], &x[na..])?;
        let (maa, _) = self.arm.mass_blocks(&q)?;
        let chol = maa.cholesky().ok_or_else(|| not_pd(t))?;
        let mb = chol.solve(&self.arm.input_matrix());
        let mut dfdu = DMatrix::zeros(2 * na, n);
        dfdu.view_mut((na, 0), (na, n)).copy_from(&mb);
        Ok(StateJacobians { f, dfdx, dfdu })
    }

    /// End-effector position `[x, y]` (m) at time `t` (s) and arm coordinates `q_a` (length
    /// `n_a`).
    pub fn end_effector(&self, t: f64, q_a: &[f64]) -> Result<[f64; 2], ModelError> {
        let (q, _) = self.full_state(t, q_a, &vec![0.0; q_a.len()])?;
        self.arm.end_effector(&q)
    }
}

fn not_pd(t: f64) -> ModelError {
    ModelError::BadInput(format!(
        "the arm's mass matrix is not positive definite at t = {t} s (degenerate state)"
    ))
}
