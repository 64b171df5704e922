//! The collocation residual on a mesh: Simpson's rule on the cubic Hermite interpolant of the
//! nodes (the 3-stage Lobatto IIIA scheme, 4th order), and the right-hand side with its
//! optional singular term and finite-difference Jacobians.

use super::problem::BvpProblem;

/// The right-hand side `f(t, y, p) + S y / (t - a)` of a problem, with `(I - S)^+ f` at `t = a`.
pub(crate) struct Rhs<'a, P: BvpProblem + ?Sized> {
    pub problem: &'a P,
    pub n: usize,
    pub k: usize,
    /// Left end of the interval.
    pub a: f64,
    /// `S`, `n x n` row-major, if there is a singular term.
    pub s: Option<&'a [f64]>,
    /// `(I - S)^+`, `n x n` row-major.
    pub d: Vec<f64>,
    /// `I - S^+ S`, `n x n` row-major: projects `y(a)` onto `S y(a) = 0`.
    pub b: Vec<f64>,
    /// Scratch of length `n`.
    tmp: std::cell::RefCell<Vec<f64>>,
}

impl<'a, P: BvpProblem + ?Sized> Rhs<'a, P> {
    pub fn new(problem: &'a P, a: f64) -> Self {
        let n = problem.n();
        let k = problem.k();
        let s = problem.singular_term();
        let (d, b) = match s {
            Some(s) => {
                let sm = nalgebra::DMatrix::from_row_slice(n, n, s);
                let ims = nalgebra::DMatrix::<f64>::identity(n, n) - &sm;
                let d = pinv(&ims);
                let b = nalgebra::DMatrix::<f64>::identity(n, n) - pinv(&sm) * &sm;
                (row_major(&d), row_major(&b))
            }
            None => (Vec::new(), Vec::new()),
        };
        Self {
            problem,
            n,
            k,
            a,
            s,
            d,
            b,
            tmp: std::cell::RefCell::new(vec![0.0; n]),
        }
    }

    /// `out = f(t, y, p)` with the singular term (length `n`).
    pub fn eval(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        self.problem.f(t, y, p, out);
        if let Some(s) = self.s {
            let n = self.n;
            if t == self.a {
                let mut tmp = self.tmp.borrow_mut();
                tmp.copy_from_slice(out);
                mat_vec(&self.d, n, n, &tmp, out);
            } else {
                let inv = 1.0 / (t - self.a);
                for r in 0..n {
                    let sy: f64 = (0..n).map(|c| s[r * n + c] * y[c]).sum();
                    out[r] += sy * inv;
                }
            }
        }
    }

    /// Projects `y(a)` onto `S y(a) = 0` (no-op without a singular term).
    pub fn project_left(&self, ya: &mut [f64]) {
        if self.s.is_some() {
            let mut tmp = self.tmp.borrow_mut();
            tmp.copy_from_slice(ya);
            mat_vec(&self.b, self.n, self.n, &tmp, ya);
        }
    }

    /// `df/dy` (`n x n`) and `df/dp` (`n x k`) of the right-hand side at `(t, y, p)`, where
    /// `f0` is its value there; `ypert` and `fpert` are scratch of length `n`, `ppert` of
    /// length `k`.
    #[allow(clippy::too_many_arguments)]
    pub fn jacobian(
        &self,
        t: f64,
        y: &[f64],
        p: &[f64],
        f0: &[f64],
        df_dy: &mut [f64],
        df_dp: &mut [f64],
        scratch: &mut JacScratch,
    ) {
        let n = self.n;
        let k = self.k;
        if self.problem.jacobian_f(t, y, p, df_dy, df_dp) {
            if let Some(s) = self.s {
                if t == self.a {
                    scratch.mat.clear();
                    scratch.mat.extend_from_slice(df_dy);
                    mat_mat(&self.d, n, n, &scratch.mat, n, df_dy);
                    scratch.mat.clear();
                    scratch.mat.extend_from_slice(df_dp);
                    mat_mat(&self.d, n, n, &scratch.mat, k, df_dp);
                } else {
                    let inv = 1.0 / (t - self.a);
                    for (dst, &sv) in df_dy.iter_mut().zip(s) {
                        *dst += sv * inv;
                    }
                }
            }
            return;
        }
        // Forward differences of the whole right-hand side (singular term included).
        let JacScratch {
            y: yp,
            f: fp,
            p: pp,
            ..
        } = scratch;
        yp.copy_from_slice(y);
        for c in 0..n {
            let step = f64::EPSILON.sqrt() * (1.0 + y[c].abs());
            yp[c] = y[c] + step;
            let dh = yp[c] - y[c];
            self.eval(t, yp, p, fp);
            for r in 0..n {
                df_dy[r * n + c] = (fp[r] - f0[r]) / dh;
            }
            yp[c] = y[c];
        }
        pp.copy_from_slice(p);
        for c in 0..k {
            let step = f64::EPSILON.sqrt() * (1.0 + p[c].abs());
            pp[c] = p[c] + step;
            let dh = pp[c] - p[c];
            self.eval(t, y, pp, fp);
            for r in 0..n {
                df_dp[r * k + c] = (fp[r] - f0[r]) / dh;
            }
            pp[c] = p[c];
        }
    }

    /// `dbc/dya`, `dbc/dyb` (`(n + k) x n`) and `dbc/dp` (`(n + k) x k`), where `bc0` is the
    /// residual at `(ya, yb, p)`.
    #[allow(clippy::too_many_arguments)]
    pub fn bc_jacobian(
        &self,
        ya: &[f64],
        yb: &[f64],
        p: &[f64],
        bc0: &[f64],
        dya: &mut [f64],
        dyb: &mut [f64],
        dp: &mut [f64],
        scratch: &mut BcScratch,
    ) {
        let n = self.n;
        let k = self.k;
        let nb = n + k;
        if self.problem.jacobian_bc(ya, yb, p, dya, dyb, dp) {
            return;
        }
        let BcScratch {
            ya: yap,
            yb: ybp,
            p: pp,
            bc,
        } = scratch;
        yap.copy_from_slice(ya);
        ybp.copy_from_slice(yb);
        pp.copy_from_slice(p);
        for c in 0..n {
            let step = f64::EPSILON.sqrt() * (1.0 + ya[c].abs());
            yap[c] = ya[c] + step;
            let dh = yap[c] - ya[c];
            self.problem.bc(yap, yb, p, bc);
            for r in 0..nb {
                dya[r * n + c] = (bc[r] - bc0[r]) / dh;
            }
            yap[c] = ya[c];
        }
        for c in 0..n {
            let step = f64::EPSILON.sqrt() * (1.0 + yb[c].abs());
            ybp[c] = yb[c] + step;
            let dh = ybp[c] - yb[c];
            self.problem.bc(ya, ybp, p, bc);
            for r in 0..nb {
                dyb[r * n + c] = (bc[r] - bc0[r]) / dh;
            }
            ybp[c] = yb[c];
        }
        for c in 0..k {
            let step = f64::EPSILON.sqrt() * (1.0 + p[c].abs());
            pp[c] = p[c] + step;
            let dh = pp[c] - p[c];
            self.problem.bc(ya, yb, pp, bc);
            for r in 0..nb {
                dp[r * k + c] = (bc[r] - bc0[r]) / dh;
            }
            pp[c] = p[c];
        }
    }
}

/// Scratch for [`Rhs::jacobian`].
pub(crate) struct JacScratch {
    y: Vec<f64>,
    f: Vec<f64>,
    p: Vec<f64>,
    mat: Vec<f64>,
}

impl JacScratch {
    pub fn new(n: usize, k: usize) -> Self {
        Self {
            y: vec![0.0; n],
            f: vec![0.0; n],
            p: vec![0.0; k],
            mat: Vec::with_capacity(n * n.max(k)),
        }
    }
}

/// Scratch for [`Rhs::bc_jacobian`].
pub(crate) struct BcScratch {
    ya: Vec<f64>,
    yb: Vec<f64>,
    p: Vec<f64>,
    bc: Vec<f64>,
}

impl BcScratch {
    pub fn new(n: usize, k: usize) -> Self {
        Self {
            ya: vec![0.0; n],
            yb: vec![0.0; n],
            p: vec![0.0; k],
            bc: vec![0.0; n + k],
        }
    }
}

/// The collocation state on one mesh: values at nodes and interval midpoints.
pub(crate) struct Collocation {
    /// `f` at the nodes, node-major (`m n`).
    pub f: Vec<f64>,
    /// `y` at the midpoints (`(m - 1) n`).
    pub y_mid: Vec<f64>,
    /// `f` at the midpoints (`(m - 1) n`).
    pub f_mid: Vec<f64>,
    /// Residuals: `(m - 1) n` collocation residuals, then `n + k` boundary residuals.
    pub res: Vec<f64>,
}

impl Collocation {
    pub fn new(n: usize, k: usize, m: usize) -> Self {
        Self {
            f: vec![0.0; m * n],
            y_mid: vec![0.0; (m - 1) * n],
            f_mid: vec![0.0; (m - 1) * n],
            res: vec![0.0; m * n + k],
        }
    }

    /// Evaluates everything at `(y, p)` on mesh `x`.
    pub fn eval<P: BvpProblem + ?Sized>(
        &mut self,
        rhs: &Rhs<'_, P>,
        x: &[f64],
        y: &[f64],
        p: &[f64],
    ) {
        let n = rhs.n;
        let m = x.len();
        for i in 0..m {
            rhs.eval(
                x[i],
                &y[i * n..(i + 1) * n],
                p,
                &mut self.f[i * n..(i + 1) * n],
            );
        }
        for i in 0..m - 1 {
            let h = x[i + 1] - x[i];
            let (y0, y1) = (&y[i * n..(i + 1) * n], &y[(i + 1) * n..(i + 2) * n]);
            let (f0, f1) = (
                &self.f[i * n..(i + 1) * n],
                &self.f[(i + 1) * n..(i + 2) * n],
            );
            let ym = &mut self.y_mid[i * n..(i + 1) * n];
            for j in 0..n {
                ym[j] = 0.5 * (y0[j] + y1[j]) - 0.125 * h * (f1[j] - f0[j]);
            }
            let fm = &mut self.f_mid[i * n..(i + 1) * n];
            rhs.eval(x[i] + 0.5 * h, ym, p, fm);
            let r = &mut self.res[i * n..(i + 1) * n];
            for j in 0..n {
                r[j] = y1[j] - y0[j] - h / 6.0 * (f0[j] + f1[j] + 4.0 * fm[j]);
            }
        }
        let (ya, yb) = (&y[..n], &y[(m - 1) * n..]);
        rhs.problem.bc(ya, yb, p, &mut self.res[(m - 1) * n..]);
    }
}

/// `out = a v` for `a` of size `r x c` (row-major).
pub(crate) fn mat_vec(a: &[f64], r: usize, c: usize, v: &[f64], out: &mut [f64]) {
    for i in 0..r {
        out[i] = (0..c).map(|j| a[i * c + j] * v[j]).sum();
    }
}

/// `out = a b` for `a` of size `r x c` and `b` of size `c x q` (row-major).
pub(crate) fn mat_mat(a: &[f64], r: usize, c: usize, b: &[f64], q: usize, out: &mut [f64]) {
    for i in 0..r {
        for j in 0..q {
            out[i * q + j] = (0..c).map(|l| a[i * c + l] * b[l * q + j]).sum();
        }
    }
}

fn pinv(m: &nalgebra::DMatrix<f64>) -> nalgebra::DMatrix<f64> {
    let svd = m.clone().svd(true, true);
    let smax = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let eps = (m.nrows().max(m.ncols()) as f64) * f64::EPSILON * smax;
    // Cannot fail: both factors were computed and eps is non-negative.
    svd.pseudo_inverse(eps.max(f64::MIN_POSITIVE))
        .unwrap_or_else(|_| nalgebra::DMatrix::zeros(m.ncols(), m.nrows()))
}

fn row_major(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(m.len());
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            v.push(m[(i, j)]);
        }
    }
    v
}
