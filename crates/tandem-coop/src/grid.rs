//! The rows of a cooperative system at every gridpoint (what the grid planners read).

use crate::Real;
use crate::error::Result;
use crate::rows::{PointRows, build_rows};
use crate::system::{CoopSystem, SystemPoint};
use tandem_topp::Grid;

/// Rows at each gridpoint of a grid (the system's state there is evaluated into one scratch
/// point and not kept: the planners read only the rows, the reports re-evaluate the plan).
#[derive(Clone, Debug)]
pub struct CoopGrid {
    /// The grid.
    pub grid: Grid,
    /// Rows per gridpoint (length N + 1).
    pub rows: Vec<PointRows>,
    /// Whether the rows are in share form.
    pub shares: bool,
}

impl CoopGrid {
    /// Evaluates `sys` on `grid` (limits from the right at interior points, from the left at
    /// the last one) and builds the rows in share form (`shares`) or free form.
    pub fn build(sys: &CoopSystem, grid: &Grid, shares: bool) -> Result<Self> {
        let mut ws = sys.workspace();
        let pts = grid.points();
        let mut rows = Vec::with_capacity(pts.len());
        let mut pt = SystemPoint::new(sys);
        for (i, &s) in pts.iter().enumerate() {
            sys.eval_point(s, i + 1 == pts.len(), &mut ws, &mut pt)?;
            let mut r = PointRows::default();
            // Every point has as many rows as the one before (one allocation, not a growth).
            r.rows
                .reserve(rows.last().map_or(0, |p: &PointRows| p.rows.len()));
            build_rows(sys, &pt, shares, &mut r)?;
            rows.push(r);
        }
        Ok(Self {
            grid: grid.clone(),
            rows,
            shares,
        })
    }

    /// Number of stages.
    pub fn stages(&self) -> usize {
        self.grid.stages()
    }

    /// Gridpoint `i`.
    pub fn s(&self, i: usize) -> Real {
        self.grid.points()[i]
    }
}
