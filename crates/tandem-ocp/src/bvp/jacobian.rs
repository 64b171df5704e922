//! The sparse Jacobian of the collocation system: for each interval a block row
//! `[.. A_i C_i .. | P_i]`, then the boundary rows `[Bya .. Byb | Bp]`; unknowns are the node
//! values (node-major) followed by `p`.

use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};

use super::collocation::{BcScratch, Collocation, JacScratch, Rhs, mat_mat};
use super::problem::BvpProblem;
use super::settings::BvpError;

/// Jacobian storage and its factorization for one mesh.
pub(crate) struct SystemJacobian {
    n: usize,
    k: usize,
    m: usize,
    pattern: SymbolicSparseColMat<usize>,
    /// For each stored entry of `pattern`, its index in `values`.
    place: Vec<usize>,
    /// The values in `pattern`'s order.
    csc: Vec<f64>,
    symbolic_lu: Option<SymbolicLu<usize>>,
    /// Values in row order: each row has `2 n + k` entries.
    pub values: Vec<f64>,
    jf: Vec<f64>,
    jp: Vec<f64>,
    jf_mid: Vec<f64>,
    jp_mid: Vec<f64>,
    prod: Vec<f64>,
    diff: Vec<f64>,
    bya: Vec<f64>,
    byb: Vec<f64>,
    bp: Vec<f64>,
    scratch: JacScratch,
    bc_scratch: BcScratch,
}

/// The Jacobian could not be factored.
pub(crate) struct Singular;

impl SystemJacobian {
    pub fn new(n: usize, k: usize, m: usize) -> Result<Self, BvpError> {
        let size = m * n + k;
        let w = 2 * n + k;
        // The pattern column by column, rows ascending, with each entry's place in `values`
        // (row-major, `w` per row): a node's columns meet the interval before it (as its right
        // end), the interval after it (as its left end) and, for the end nodes, the boundary
        // rows; the parameters' columns meet every row. Built in order, so nothing is sorted.
        let bc_row = (m - 1) * n;
        let mut col_ptr = Vec::with_capacity(size + 1);
        let mut row_idx = Vec::with_capacity(size * w);
        let mut place = Vec::with_capacity(size * w);
        col_ptr.push(0);
        for j in 0..m {
            for cc in 0..n {
                if j >= 1 {
                    for r in (j - 1) * n..j * n {
                        row_idx.push(r);
                        place.push(r * w + n + cc);
                    }
                }
                if j + 1 < m {
                    for r in j * n..(j + 1) * n {
                        row_idx.push(r);
                        place.push(r * w + cc);
                    }
                }
                if j == 0 || j == m - 1 {
                    let offset = if j == 0 { cc } else { n + cc };
                    for r in bc_row..size {
                        row_idx.push(r);
                        place.push(r * w + offset);
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }
        for c in 0..k {
            for r in 0..size {
                row_idx.push(r);
                place.push(r * w + 2 * n + c);
            }
            col_ptr.push(row_idx.len());
        }
        let nnz = row_idx.len();
        let pattern = SymbolicSparseColMat::new_checked(size, size, col_ptr, None, row_idx);
        Ok(Self {
            n,
            k,
            m,
            pattern,
            place,
            csc: vec![0.0; nnz],
            symbolic_lu: None,
            values: vec![0.0; size * w],
            jf: vec![0.0; m * n * n],
            jp: vec![0.0; m * n * k],
            jf_mid: vec![0.0; n * n],
            jp_mid: vec![0.0; n * k],
            prod: vec![0.0; n * n.max(k)],
            diff: vec![0.0; n * k],
            bya: vec![0.0; (n + k) * n],
            byb: vec![0.0; (n + k) * n],
            bp: vec![0.0; (n + k) * k],
            scratch: JacScratch::new(n, k),
            bc_scratch: BcScratch::new(n, k),
        })
    }

    /// Fills [`values`](Self::values) at `(y, p)`, where `col` holds the collocation state there.
    pub fn assemble<P: BvpProblem + ?Sized>(
        &mut self,
        rhs: &Rhs<'_, P>,
        x: &[f64],
        y: &[f64],
        p: &[f64],
        col: &Collocation,
    ) {
        let (n, k, m) = (self.n, self.k, self.m);
        let w = 2 * n + k;
        for i in 0..m {
            rhs.jacobian(
                x[i],
                &y[i * n..(i + 1) * n],
                p,
                &col.f[i * n..(i + 1) * n],
                &mut self.jf[i * n * n..(i + 1) * n * n],
                &mut self.jp[i * n * k..(i + 1) * n * k],
                &mut self.scratch,
            );
        }
        for i in 0..m - 1 {
            let h = x[i + 1] - x[i];
            rhs.jacobian(
                x[i] + 0.5 * h,
                &col.y_mid[i * n..(i + 1) * n],
                p,
                &col.f_mid[i * n..(i + 1) * n],
                &mut self.jf_mid,
                &mut self.jp_mid,
                &mut self.scratch,
            );
            let j0 = &self.jf[i * n * n..(i + 1) * n * n];
            let j1 = &self.jf[(i + 1) * n * n..(i + 2) * n * n];
            let base = i * n * w;
            // A = -I - h/6 J0 - h/3 Jm - h^2/12 Jm J0
            mat_mat(&self.jf_mid, n, n, j0, n, &mut self.prod);
            for r in 0..n {
                for c in 0..n {
                    let e = r * n + c;
                    let id = if r == c { 1.0 } else { 0.0 };
                    self.values[base + r * w + c] = -id
                        - h / 6.0 * j0[e]
                        - h / 3.0 * self.jf_mid[e]
                        - h * h / 12.0 * self.prod[e];
                }
            }
            // C = I - h/6 J1 - h/3 Jm + h^2/12 Jm J1
            mat_mat(&self.jf_mid, n, n, j1, n, &mut self.prod);
            for r in 0..n {
                for c in 0..n {
                    let e = r * n + c;
                    let id = if r == c { 1.0 } else { 0.0 };
                    self.values[base + r * w + n + c] =
                        id - h / 6.0 * j1[e] - h / 3.0 * self.jf_mid[e]
                            + h * h / 12.0 * self.prod[e];
                }
            }
            if k > 0 {
                // P = -h/6 (P0 + P1 + 4 Pm) + h^2/12 Jm (P1 - P0)
                let p0 = &self.jp[i * n * k..(i + 1) * n * k];
                let p1 = &self.jp[(i + 1) * n * k..(i + 2) * n * k];
                for e in 0..n * k {
                    self.diff[e] = p1[e] - p0[e];
                }
                mat_mat(&self.jf_mid, n, n, &self.diff, k, &mut self.prod);
                for r in 0..n {
                    for c in 0..k {
                        let e = r * k + c;
                        self.values[base + r * w + 2 * n + c] = -h / 6.0
                            * (p0[e] + p1[e] + 4.0 * self.jp_mid[e])
                            + h * h / 12.0 * self.prod[e];
                    }
                }
            }
        }
        let (ya, yb) = (&y[..n], &y[(m - 1) * n..]);
        rhs.bc_jacobian(
            ya,
            yb,
            p,
            &col.res[(m - 1) * n..],
            &mut self.bya,
            &mut self.byb,
            &mut self.bp,
            &mut self.bc_scratch,
        );
        let base = (m - 1) * n * w;
        for r in 0..n + k {
            let row = &mut self.values[base + r * w..base + (r + 1) * w];
            row[..n].copy_from_slice(&self.bya[r * n..(r + 1) * n]);
            row[n..2 * n].copy_from_slice(&self.byb[r * n..(r + 1) * n]);
            row[2 * n..].copy_from_slice(&self.bp[r * k..(r + 1) * k]);
        }
    }

    /// Factors the assembled matrix (sparse LU with partial pivoting).
    pub fn factor(&mut self) -> Result<Lu<usize, f64>, Singular> {
        if self.values.iter().any(|v| !v.is_finite()) {
            return Err(Singular);
        }
        for (dst, &i) in self.csc.iter_mut().zip(&self.place) {
            *dst = self.values[i];
        }
        let mat = SparseColMatRef::new(self.pattern.as_ref(), &self.csc);
        if self.symbolic_lu.is_none() {
            self.symbolic_lu = Some(SymbolicLu::try_new(mat.symbolic()).map_err(|_| Singular)?);
        }
        let symbolic = self.symbolic_lu.clone().ok_or(Singular)?;
        Lu::try_new_with_symbolic(symbolic, mat).map_err(|_| Singular)
    }

    /// The assembled matrix as a dense row-major array (`(m n + k)^2`).
    pub fn dense(&self) -> Vec<f64> {
        let (n, k, m) = (self.n, self.k, self.m);
        let size = m * n + k;
        let w = 2 * n + k;
        let mut out = vec![0.0; size * size];
        for i in 0..m - 1 {
            for r in 0..n {
                let row = i * n + r;
                for c in 0..2 * n {
                    out[row * size + i * n + c] = self.values[row * w + c];
                }
                for c in 0..k {
                    out[row * size + m * n + c] = self.values[row * w + 2 * n + c];
                }
            }
        }
        for r in 0..n + k {
            let row = (m - 1) * n + r;
            for c in 0..n {
                out[row * size + c] = self.values[row * w + c];
                out[row * size + (m - 1) * n + c] += self.values[row * w + n + c];
            }
            for c in 0..k {
                out[row * size + m * n + c] = self.values[row * w + 2 * n + c];
            }
        }
        out
    }
}
