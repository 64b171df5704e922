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
use super::arm::{Arm, JointAngles};
use super::base::{BaseMotion, BaseState};
use nalgebra::{DMatrix, DVector};
use num_dual::{Dual, Dual2, Dual64, DualNum, HyperDual64};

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
        self.arm_accel_parts(base, qa, qda, u).map(|(_, qdd)| qdd)
    }

    /// `(M_aa, qdd_a)` (row-major `n_a x n_a`, length `n_a`) as [`Self::arm_accel_generic`].
    fn arm_accel_parts<T: DualNum<f64> + Copy>(
        &self,
        base: &BaseState,
        qa: &[T],
        qda: &[T],
        u: &[T],
    ) -> Option<(Vec<T>, Vec<T>)> {
        let (m, h) = self.full_mass_and_bias(base, qa, qda);
        self.accel_from(base, qa, qda, u, &m, &h)
    }

    /// `M` and `h` (full, row-major `nq x nq` and length `nq`) with the base in its state.
    fn full_mass_and_bias<T: DualNum<f64> + Copy>(
        &self,
        base: &BaseState,
        qa: &[T],
        qda: &[T],
    ) -> (Vec<T>, Vec<T>) {
        let mut q: Vec<T> = base.position.iter().map(|&v| T::from(v)).collect();
        q.extend_from_slice(qa);
        let mut qd: Vec<T> = base.velocity.iter().map(|&v| T::from(v)).collect();
        qd.extend_from_slice(qda);
        mass_and_bias(self, &q, Some(&qd))
    }

    /// `(M_aa, qdd_a)` from the full `M` and `h`.
    fn accel_from<T: DualNum<f64> + Copy>(
        &self,
        base: &BaseState,
        qa: &[T],
        qda: &[T],
        u: &[T],
        m: &[T],
        h: &[T],
    ) -> Option<(Vec<T>, Vec<T>)> {
        let na = self.n_arm();
        let nq = na + 3;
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
        let qdd = cholesky_solve(&maa, &rhs)?;
        Some((maa, qdd))
    }

    /// The virtual power of the inertia forces, `mu' [M(q) qdd + h(q, qd)]` over the arm
    /// rows, for the base's state `base` and the arm's coordinates, rates and accelerations
    /// `qa`, `qda`, `qdda` and a virtual displacement `mu` of the arm coordinates (each length
    /// `n_a`), in any number type. It is `sum_p m_p (J_p mu) . (J_p qdd + Jdot_p qd)` plus the
    /// rotary inertias' terms, with `J_p mu` from a dual pass along `mu` and the accelerations
    /// from a second-order pass along `(qd, qdd)`, both through the frames of the chain only
    /// (the operations of [`Arm::chain`], frame by frame, without allocating): the sum over a
    /// link's quadrature points is a combination of the link's mass moments
    /// ([`LinkMoments`](super::arm::LinkMoments)), so the cost does not grow with the points.
    /// Linear in `mu` and `qdd`, quadratic in `qd`: the derivatives of the equations of motion
    /// follow from its derivatives (see [`MobileArm::linearize`]).
    pub(crate) fn virtual_power<T: DualNum<f64> + Copy>(
        &self,
        base: &BaseState,
        qa: &[T],
        qda: &[T],
        qdda: &[T],
        mu: &[T],
    ) -> T {
        let n = self.links.len();
        let (bp, bv, ba) = (&base.position, &base.velocity, &base.acceleration);
        let dual = |v: f64| Dual::<T, f64>::from_re(T::from(v));
        let taylor =
            |k: usize| Dual2::<T, f64>::new(T::from(bp[k]), T::from(bv[k]), T::from(ba[k]));
        // The frame's origin and the reference angle along mu (ov, rv) and in time (ot, rt).
        let mut ov = [dual(bp[0]), dual(bp[1])];
        let mut ot = [taylor(0), taylor(1)];
        let (mut rv, mut rt) = (dual(bp[2]), taylor(2));
        let n_link_points = self.point_mass.len() - (n + 1);
        let point = |j: usize, v: &[Dual<T, f64>; 2], a: &[Dual2<T, f64>; 2]| {
            let mj = self.point_mass[n_link_points + j];
            if mj == 0.0 {
                T::zero()
            } else {
                (v[0].eps * a[0].v2 + v[1].eps * a[1].v2) * mj
            }
        };
        let mut total = T::zero();
        for (i, l) in self.links.iter().enumerate() {
            let o = l.mode_offset;
            let m = l.modes;
            let psi_v = rv + Dual::new(qa[i], mu[i]);
            let psi_t = rt + Dual2::new(qa[i], qda[i], qdda[i]);
            total += point(i, &ov, &ot);
            if self.hub_inertia[i] != 0.0 {
                total += psi_v.eps * psi_t.v2 * self.hub_inertia[i];
            }
            let (sv, cv) = psi_v.sin_cos();
            let (st, ct) = psi_t.sin_cos();
            // In the link's frame: A = R' delta o, B = R' o'', rho_p = (x_p, w_p).
            let (s, c) = (st.re, ct.re);
            let (dox, doy) = (ov[0].eps, ov[1].eps);
            let (ax, ay) = (ot[0].v2, ot[1].v2);
            let a0 = c * dox + s * doy;
            let a1 = c * doy - s * dox;
            let b0 = c * ax + s * ay;
            let b1 = c * ay - s * ax;
            let dpsi = psi_v.eps;
            let (w1, w2) = (psi_t.v1, psi_t.v2);
            let mo = &l.moments;
            let mut t = (a0 * b0 + a1 * b1) * mo.m0 + (a1 * w2 + dpsi * b1) * mo.m1
                - a0 * w1 * w1 * mo.m1
                + dpsi * w2 * mo.m2;
            let mut w_tip_v = Dual::from_re(T::zero());
            let mut w_tip_t = Dual2::from_re(T::zero());
            let mut slope_v = Dual::from_re(T::zero());
            let mut slope_t = Dual2::from_re(T::zero());
            if m > 0 {
                let (e, ed, edd) = (&qa[o..o + m], &qda[o..o + m], &qdda[o..o + m]);
                let de = &mu[o..o + m];
                let dot = |v: &[T], wts: &[f64]| {
                    v.iter()
                        .zip(wts)
                        .fold(T::zero(), |acc, (&a, &b)| acc + a * b)
                };
                let quad = |v: &[T], z: &[T]| {
                    let mut acc = T::zero();
                    for (&vj, row) in v.iter().zip(mo.ff.chunks_exact(m)) {
                        for (&zk, &f) in z.iter().zip(row) {
                            acc += vj * zk * f;
                        }
                    }
                    acc
                };
                let (w, wd, wdd, wv) = (
                    dot(e, &mo.f),
                    dot(ed, &mo.f),
                    dot(edd, &mo.f),
                    dot(de, &mo.f),
                );
                let (xwdd, xwv) = (dot(edd, &mo.xf), dot(de, &mo.xf));
                t += -a0 * w2 * w - a0 * w1 * wd * 2.0 - dpsi * b0 * w
                    + dpsi * w2 * quad(e, e)
                    + dpsi * w1 * quad(e, ed) * 2.0
                    - a1 * w1 * w1 * w
                    + a1 * wdd
                    + dpsi * xwdd
                    + b1 * wv
                    + w2 * xwv
                    - w1 * w1 * quad(de, e)
                    + quad(de, edd);
                for j in 0..m {
                    let ev = Dual::new(e[j], de[j]);
                    let et = Dual2::new(e[j], ed[j], edd[j]);
                    w_tip_v += ev * l.phi_tip[j];
                    w_tip_t += et * l.phi_tip[j];
                    slope_v += ev * l.dphi_tip[j];
                    slope_t += et * l.dphi_tip[j];
                }
            }
            total += t;
            ov = [
                ov[0] + cv * l.length - sv * w_tip_v,
                ov[1] + sv * l.length + cv * w_tip_v,
            ];
            ot = [
                ot[0] + ct * l.length - st * w_tip_t,
                ot[1] + st * l.length + ct * w_tip_t,
            ];
            let tangent = self.spec.joint_angles == JointAngles::TipTangent || i + 1 == n;
            let (tv, tt) = if tangent && m > 0 {
                (psi_v + slope_v.atan(), psi_t + slope_t.atan())
            } else {
                (psi_v, psi_t)
            };
            if i + 1 == n {
                total += point(n, &ov, &ot);
                if self.hub_inertia[n] != 0.0 {
                    total += tv.eps * tt.v2 * self.hub_inertia[n];
                }
            }
            (rv, rt) = match self.spec.joint_angles {
                JointAngles::Chord => (psi_v, psi_t),
                JointAngles::TipTangent => (tv, tt),
            };
        }
        total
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

/// `f(t, x, u)`, its Jacobians, and the second derivatives of `lambda' f` for a costate
/// `lambda`: what the exact Jacobian of the minimum principle's equations needs
/// ([`MobileArm::linearize`]).
#[derive(Clone, Debug)]
pub struct CostateJacobians {
    /// `f = [qd_a; qdd_a]` (length `2 n_a`).
    pub f: DVector<f64>,
    /// `df/dx` (`2 n_a x 2 n_a`).
    pub dfdx: DMatrix<f64>,
    /// `df/du` (`2 n_a x n`).
    pub dfdu: DMatrix<f64>,
    /// `d^2 (lambda' f) / dx^2` (`2 n_a x 2 n_a`, symmetric): the derivative of the costate
    /// term `f_x' lambda` with respect to `x`.
    pub lambda_fxx: DMatrix<f64>,
    /// `d^2 (lambda' f) / dx du` (`2 n_a x n`): the derivative of `f_x' lambda` with respect
    /// to `u`, and the transpose of `d (G' lambda) / dx`.
    pub lambda_fxu: DMatrix<f64>,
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

    /// `mu' ID(q_a, qd_a, qdd_a)`: the virtual power of the inverse dynamics
    /// `ID = [M qdd + h]_arm + K q_a + D qd_a` on the arm rows, the base following its state
    /// `b`, in any number type (each argument length `n_a`).
    fn id_power<T: DualNum<f64> + Copy>(
        &self,
        b: &BaseState,
        qa: &[T],
        qda: &[T],
        qdda: &[T],
        mu: &[T],
    ) -> T {
        let na = self.arm.n_arm();
        let mut p = self.arm.virtual_power(b, qa, qda, qdda, mu);
        for (i, &mi) in mu.iter().enumerate() {
            for j in 0..na {
                p += mi * (qa[j] * self.arm.k[i * na + j] + qda[j] * self.arm.d[i * na + j]);
            }
        }
        p
    }

    /// `d (mu' ID) / dx_j` for every state `j` (into `out`, length `2 n_a`) at fixed `qdd_a`
    /// and `mu` (length `n_a` each), `x = [q_a; qd_a]`: one dual pass each.
    fn id_power_gradient(
        &self,
        b: &BaseState,
        x: &[f64],
        qdd: &[f64],
        mu: &[f64],
        out: &mut [f64],
    ) {
        let na = self.arm.n_arm();
        let mut xd: Vec<Dual64> = x.iter().map(|&v| Dual64::from_re(v)).collect();
        let qdd: Vec<Dual64> = qdd.iter().map(|&v| Dual64::from_re(v)).collect();
        let mu: Vec<Dual64> = mu.iter().map(|&v| Dual64::from_re(v)).collect();
        for (j, o) in out.iter_mut().enumerate() {
            xd[j].eps = 1.0;
            *o = self.id_power(b, &xd[..na], &xd[na..], &qdd, &mu).eps;
            xd[j].eps = 0.0;
        }
    }

    /// `M_aa` (row-major `n_a x n_a`) and the bias `[h + M_ab qdd_b]_arm` (length `n_a`) from
    /// the virtual power: `e_j' M_aa e_k` at rest with `qdd_a = e_k`, the bias with
    /// `qdd_a = 0`; the same as from `M` and `h` to round-off, at a fraction of the cost.
    fn arm_mass_and_bias(&self, b: &BaseState, qa: &[f64], qda: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let na = self.arm.n_arm();
        let still = BaseState {
            position: b.position,
            velocity: [0.0; 3],
            acceleration: [0.0; 3],
        };
        let zeros = vec![0.0; na];
        let (mut e_j, mut e_k) = (zeros.clone(), zeros.clone());
        let mut maa = vec![0.0; na * na];
        let mut bias = vec![0.0; na];
        for j in 0..na {
            e_j[j] = 1.0;
            for k in j..na {
                e_k[k] = 1.0;
                let v = self.arm.virtual_power(&still, qa, &zeros, &e_k, &e_j);
                maa[j * na + k] = v;
                maa[k * na + j] = v;
                e_k[k] = 0.0;
            }
            bias[j] = self.arm.virtual_power(b, qa, qda, &zeros, &e_j);
            e_j[j] = 0.0;
        }
        (maa, bias)
    }

    /// `qdd_a = M_aa^-1 (B u - bias - K q_a - D qd_a)`.
    fn accel_with(
        &self,
        maa: &[f64],
        bias: &[f64],
        qa: &[f64],
        qda: &[f64],
        u: &[f64],
    ) -> Option<Vec<f64>> {
        let na = self.arm.n_arm();
        let rhs: Vec<f64> = (0..na)
            .map(|i| {
                let mut v = -bias[i];
                if i < u.len() {
                    v += u[i];
                }
                for j in 0..na {
                    v -= qa[j] * self.arm.k[i * na + j] + qda[j] * self.arm.d[i * na + j];
                }
                v
            })
            .collect();
        cholesky_solve(maa, &rhs)
    }

    /// `M_aa^-1 B` (`n_a x n`) into the rate rows of `g` (`2 n_a x n`, the rest zero).
    fn input_from(&self, t: f64, maa: &[f64], g: &mut DMatrix<f64>) -> Result<(), ModelError> {
        let (na, n) = (self.arm.n_arm(), self.arm.n_links());
        let chol = DMatrix::from_row_slice(na, na, maa)
            .cholesky()
            .ok_or_else(|| not_pd(t))?;
        let mb = chol.solve(&self.arm.input_matrix());
        g.fill(0.0);
        g.view_mut((na, 0), (na, n)).copy_from(&mb);
        Ok(())
    }

    fn check_point(&self, x: &[f64], u: &[f64], lambda: &[f64]) -> Result<(), ModelError> {
        let (na, n) = (self.arm.n_arm(), self.arm.n_links());
        self.arm.check_len("x", x, 2 * na)?;
        self.arm.check_len("u", u, n)?;
        self.arm.check_len("lambda", lambda, 2 * na)
    }

    /// The costate term `f_x(t, x, u)' lambda` (length `2 n_a`) for a costate `lambda` (length
    /// `2 n_a`), without forming `f_x`: with `M_aa mu = lambda_v` (the costate of the rates),
    /// `lambda_v' qdd_x = -mu' ID_x` at fixed accelerations (the adjoint of the equations of
    /// motion), one dual pass of the virtual power per state.
    pub fn costate_flow(
        &self,
        t: f64,
        x: &[f64],
        u: &[f64],
        lambda: &[f64],
    ) -> Result<Vec<f64>, ModelError> {
        self.check_point(x, u, lambda)?;
        let na = self.arm.n_arm();
        let b = self.base.state(t)?;
        let (maa, bias) = self.arm_mass_and_bias(&b, &x[..na], &x[na..]);
        let qdd = self
            .accel_with(&maa, &bias, &x[..na], &x[na..], u)
            .ok_or_else(|| not_pd(t))?;
        let mut out = vec![0.0; 2 * na];
        self.flow_from(t, &b, x, lambda, &maa, &qdd, &mut out)?;
        Ok(out)
    }

    /// `f_x' lambda` into `flow` from `M_aa`, the accelerations and the costate.
    #[allow(clippy::too_many_arguments)]
    fn flow_from(
        &self,
        t: f64,
        b: &BaseState,
        x: &[f64],
        lambda: &[f64],
        maa: &[f64],
        qdd: &[f64],
        flow: &mut [f64],
    ) -> Result<(), ModelError> {
        let na = self.arm.n_arm();
        let mu = cholesky_solve(maa, &lambda[na..]).ok_or_else(|| not_pd(t))?;
        self.id_power_gradient(b, x, qdd, &mu, flow);
        for (j, out) in flow.iter_mut().enumerate() {
            *out = if j < na { -*out } else { lambda[j - na] - *out };
        }
        Ok(())
    }

    /// For a costate `lambda` (length `2 n_a`): the input matrix `G = df/du` into `g`
    /// (`2 n_a x n`), then the torques `control(G)` into `u` (length `n`), then `f` and the
    /// costate term `f_x' lambda` at them into `f` and `flow` (each length `2 n_a`), from one
    /// evaluation of `M_aa` and the bias (by the virtual power, see [`Self::linearize`]); the
    /// same as [`Self::state_derivative`] and [`Self::costate_flow`] at the torques chosen, to
    /// round-off.
    #[allow(clippy::too_many_arguments)]
    pub fn controlled_flow(
        &self,
        t: f64,
        x: &[f64],
        lambda: &[f64],
        g: &mut DMatrix<f64>,
        control: &mut dyn FnMut(&DMatrix<f64>, &mut [f64]),
        u: &mut [f64],
        f: &mut [f64],
        flow: &mut [f64],
    ) -> Result<(), ModelError> {
        self.check_point(x, u, lambda)?;
        let (na, n) = (self.arm.n_arm(), self.arm.n_links());
        self.arm.check_len("f", f, 2 * na)?;
        self.arm.check_len("flow", flow, 2 * na)?;
        self.arm.check_len("g", g.as_slice(), 2 * na * n)?;
        let b = self.base.state(t)?;
        let (qa, qda) = x.split_at(na);
        let (maa, bias) = self.arm_mass_and_bias(&b, qa, qda);
        self.input_from(t, &maa, g)?;
        control(g, u);
        let qdd = self
            .accel_with(&maa, &bias, qa, qda, u)
            .ok_or_else(|| not_pd(t))?;
        f[..na].copy_from_slice(qda);
        f[na..].copy_from_slice(&qdd);
        self.flow_from(t, &b, x, lambda, &maa, &qdd, flow)
    }

    /// `f`, `df/dx`, `df/du` and the second derivatives of `lambda' f` at `(t, x, u)` for a
    /// costate `lambda` (length `2 n_a`), exactly.
    ///
    /// The accelerations solve `ID(x, qdd) = B u`, with `ID` the inverse dynamics on the arm
    /// rows, so `qdd_z = M_aa^-1 (B u_z - ID_z)` for `z = (x, u)`; and with `M_aa mu = lambda_v`,
    /// `s = lambda_v' qdd` has the Hessian `-P' H P`, where `H` is the Hessian of `mu' ID` in
    /// `(q_a, qd_a, qdd_a)` at fixed `mu` and `P = [I; qdd_z]` (the implicit function's second
    /// derivatives; `mu' ID` is linear in `qdd` and `B u` is linear in `u`). `mu' ID` is the
    /// virtual power of the chain's frames with closed-form link sums; its first derivatives
    /// come from dual numbers, its second from hyper-dual numbers along the columns of `P`, one
    /// pass per pair (pairs that vanish by its structure are skipped: a rate with a control,
    /// two controls).
    pub fn linearize(
        &self,
        t: f64,
        x: &[f64],
        u: &[f64],
        lambda: &[f64],
    ) -> Result<CostateJacobians, ModelError> {
        let mut given = u.to_vec();
        self.linearize_with_control(t, x, lambda, &mut |_, v| v.copy_from_slice(u), &mut given)
    }

    /// [`Self::linearize`] at the torques `control` chooses for the input matrix `G = df/du`
    /// (`2 n_a x n`; into `u`, length `n`), from one evaluation of `M_aa`.
    pub fn linearize_with_control(
        &self,
        t: f64,
        x: &[f64],
        lambda: &[f64],
        control: &mut dyn FnMut(&DMatrix<f64>, &mut [f64]),
        u: &mut [f64],
    ) -> Result<CostateJacobians, ModelError> {
        self.check_point(x, u, lambda)?;
        let (na, n) = (self.arm.n_arm(), self.arm.n_links());
        let nx = 2 * na;
        let b = self.base.state(t)?;
        let (qa, qda) = x.split_at(na);
        let (maa, bias) = self.arm_mass_and_bias(&b, qa, qda);
        let mut dfdu = DMatrix::zeros(nx, n);
        self.input_from(t, &maa, &mut dfdu)?;
        control(&dfdu, u);
        let u = &*u;
        let qdd = self
            .accel_with(&maa, &bias, qa, qda, u)
            .ok_or_else(|| not_pd(t))?;
        let solve = |rhs: &[f64]| cholesky_solve(&maa, rhs).ok_or_else(|| not_pd(t));
        let mu = solve(&lambda[na..])?;
        let mut f = DVector::zeros(nx);
        let mut dfdx = DMatrix::zeros(nx, nx);
        for i in 0..na {
            f[i] = qda[i];
            f[na + i] = qdd[i];
            dfdx[(i, na + i)] = 1.0;
        }
        // Columns of P below the identity: qdd_x (n_a x 2 n_a), then qdd_u = M_aa^-1 B.
        let mut qdd_z = DMatrix::zeros(na, nx + n);
        // ID_x (n_a x 2 n_a), row k the gradient of e_k' ID.
        let mut e_k = vec![0.0; na];
        let mut id_x = vec![0.0; na * nx];
        for (k, row) in id_x.chunks_exact_mut(nx).enumerate() {
            e_k[k] = 1.0;
            self.id_power_gradient(&b, x, &qdd, &e_k, row);
            e_k[k] = 0.0;
        }
        let mut id_col = vec![0.0; na];
        for j in 0..nx {
            for (k, v) in id_col.iter_mut().enumerate() {
                *v = id_x[k * nx + j];
            }
            let col = solve(&id_col)?;
            for i in 0..na {
                qdd_z[(i, j)] = -col[i];
                dfdx[(na + i, j)] = -col[i];
            }
        }
        for c in 0..n {
            for i in 0..na {
                qdd_z[(i, nx + c)] = dfdu[(na + i, c)];
            }
        }
        // Direction d of column z in (q_a, qd_a, qdd_a).
        let direction = |z: usize| -> [Vec<f64>; 3] {
            let mut dq = vec![0.0; na];
            let mut dqd = vec![0.0; na];
            if z < na {
                dq[z] = 1.0;
            } else if z < nx {
                dqd[z - na] = 1.0;
            }
            [dq, dqd, (0..na).map(|i| qdd_z[(i, z)]).collect()]
        };
        let dirs: Vec<[Vec<f64>; 3]> = (0..nx + n).map(direction).collect();
        let base = [qa, qda, &qdd[..]];
        let mu_h: Vec<HyperDual64> = mu.iter().map(|&v| HyperDual64::from_re(v)).collect();
        let mut seeds = vec![HyperDual64::from_re(0.0); 3 * na];
        let mut second = |i: usize, j: usize| -> f64 {
            for s in 0..3 {
                for k in 0..na {
                    seeds[s * na + k] =
                        HyperDual64::new(base[s][k], dirs[i][s][k], dirs[j][s][k], 0.0);
                }
            }
            let (q, rest) = seeds.split_at(na);
            let (qd, qdd) = rest.split_at(na);
            self.id_power(&b, q, qd, qdd, &mu_h).eps1eps2
        };
        let mut lambda_fxx = DMatrix::zeros(nx, nx);
        let mut lambda_fxu = DMatrix::zeros(nx, n);
        for i in 0..nx {
            for j in i..nx {
                let h = -second(i, j);
                lambda_fxx[(i, j)] = h;
                lambda_fxx[(j, i)] = h;
            }
            // A rate with a control: mu' ID is linear in qdd and has no qd-qdd term.
            if i < na {
                for c in 0..n {
                    lambda_fxu[(i, c)] = -second(i, nx + c);
                }
            }
        }
        Ok(CostateJacobians {
            f,
            dfdx,
            dfdu,
            lambda_fxx,
            lambda_fxu,
        })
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
