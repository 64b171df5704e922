//! Moon & Ahmad's LPP at one phase-plane point for free internal forces: with the torques and
//! the object equation eliminated (`rows.rs`), the extreme path accelerations are two small
//! LPs over `(u, z)` (`z` the internal-force variables), solved by `tandem-lp`'s dense simplex
//! with a warm start from the previous query.

use crate::Real;
use crate::error::Result;
use crate::rows::PointRows;
use tandem_lp::{Active, DenseLp, DenseProblem, DenseSettings, DenseStatus};

/// One end of the admissible `u` interval found by an LP.
#[derive(Clone, Debug, PartialEq)]
pub struct LpEnd {
    /// The bound (`+-inf` when unbounded).
    pub u: Real,
    /// The internal-force variables attaining it (length nz; empty when unbounded).
    pub z: Vec<Real>,
    /// The row that limits it (index into the rows).
    pub row: Option<usize>,
}

/// The admissible `u` at a phase-plane point, or the most violated row.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum LpBounds {
    /// `[lo, hi]`.
    Admissible {
        /// Smallest `u`.
        lo: LpEnd,
        /// Largest `u`.
        hi: LpEnd,
    },
    /// No `(u, z)` satisfies the rows.
    Inadmissible {
        /// The most violated row at the solver's last point.
        row: Option<usize>,
    },
}

/// Reusable LP workspaces (one per direction, each warm-started from its last solve).
#[derive(Clone, Debug)]
pub struct LpEngine {
    lp_min: DenseLp,
    lp_max: DenseLp,
    a: Vec<Real>,
    row_lo: Vec<Real>,
    row_hi: Vec<Real>,
    var_lo: Vec<Real>,
    var_hi: Vec<Real>,
    c_min: Vec<Real>,
    c_max: Vec<Real>,
    /// LP tolerances.
    pub settings: DenseSettings,
}

impl LpEngine {
    /// Workspaces for up to `max_rows` rows and `nz` internal-force variables.
    pub fn new(max_rows: usize, nz: usize) -> Self {
        let n = nz + 1;
        let mut c_min = vec![0.0; n];
        c_min[0] = 1.0;
        let mut c_max = vec![0.0; n];
        c_max[0] = -1.0;
        Self {
            lp_min: DenseLp::new(n, max_rows.max(1)),
            lp_max: DenseLp::new(n, max_rows.max(1)),
            a: Vec::with_capacity(max_rows * n),
            row_lo: Vec::with_capacity(max_rows),
            row_hi: Vec::with_capacity(max_rows),
            var_lo: vec![Real::NEG_INFINITY; n],
            var_hi: vec![Real::INFINITY; n],
            c_min,
            c_max,
            settings: DenseSettings::default(),
        }
    }

    /// Fills the LP data of free-form rows at squared path speed `x`.
    fn load(&mut self, rows: &PointRows, x: Real) {
        let nz = rows.nz;
        let n = nz + 1;
        let cap = self.lp_min.capacity();
        if self.var_lo.len() != n || cap.1 < rows.rows.len() {
            let settings = self.settings;
            *self = Self::new(rows.rows.len().max(cap.1), nz);
            self.settings = settings;
        }
        self.a.clear();
        self.row_lo.clear();
        self.row_hi.clear();
        for (k, r) in rows.rows.iter().enumerate() {
            let rest = r.b * x + r.c;
            self.a.push(r.a);
            self.a.extend_from_slice(rows.e_row(k));
            self.row_lo.push(r.lo - rest);
            self.row_hi.push(r.hi - rest);
        }
    }

    /// One end of the admissible `u` interval of free-form rows at `x`: the largest `u`
    /// (`upper`) or the smallest. `Ok(None)` if no `(u, z)` satisfies the rows (with the most
    /// violated row in the second field).
    pub fn u_end(
        &mut self,
        rows: &PointRows,
        x: Real,
        upper: bool,
    ) -> Result<std::result::Result<LpEnd, Option<usize>>> {
        self.load(rows, x);
        self.solve_end(rows, upper)
    }

    fn solve_end(
        &mut self,
        rows: &PointRows,
        upper: bool,
    ) -> Result<std::result::Result<LpEnd, Option<usize>>> {
        let (lp, c) = if upper {
            (&mut self.lp_max, &self.c_max)
        } else {
            (&mut self.lp_min, &self.c_min)
        };
        let p = DenseProblem {
            c,
            a: &self.a,
            row_lo: &self.row_lo,
            row_hi: &self.row_hi,
            var_lo: &self.var_lo,
            var_hi: &self.var_hi,
        };
        let mut sol = lp.solve_warm(&p, &self.settings)?;
        if matches!(
            sol.status,
            DenseStatus::IterationLimit | DenseStatus::NumericalFailure
        ) {
            sol = lp.solve(&p, &self.settings)?;
        }
        Ok(match sol.status {
            DenseStatus::Optimal => {
                // The limiting row: the active row with the largest multiplier.
                let mut row = None;
                let mut best = 0.0;
                for (k, d) in sol.row_dual.iter().enumerate() {
                    if d.abs() > best {
                        best = d.abs();
                        row = Some(k);
                    }
                }
                Ok(LpEnd {
                    u: sol.y[0],
                    z: sol.y[1..].to_vec(),
                    row,
                })
            }
            DenseStatus::Unbounded => Ok(LpEnd {
                u: if upper {
                    Real::INFINITY
                } else {
                    Real::NEG_INFINITY
                },
                z: Vec::new(),
                row: None,
            }),
            DenseStatus::Infeasible => Err(match sol.culprit {
                Some(Active::Row { index, .. }) => Some(index),
                _ => None,
            }),
            s => {
                return Err(crate::CoopError::Unsupported(format!(
                    "the phase-plane LP at s = {} failed ({s:?}); this is a numerical problem of the LP solver",
                    rows.s
                )));
            }
        })
    }

    /// The admissible `u` interval of free-form rows at squared path speed `x`.
    pub fn u_bounds(&mut self, rows: &PointRows, x: Real) -> Result<LpBounds> {
        self.load(rows, x);
        let lo = match self.solve_end(rows, false)? {
            Ok(e) => e,
            Err(row) => return Ok(LpBounds::Inadmissible { row }),
        };
        let hi = match self.solve_end(rows, true)? {
            Ok(e) => e,
            Err(row) => return Ok(LpBounds::Inadmissible { row }),
        };
        Ok(LpBounds::Admissible { lo, hi })
    }
}
