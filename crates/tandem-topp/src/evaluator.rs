//! Evaluating all constraints of a problem: at one point (for NI and DP) or on a whole grid
//! (for RA), into canonical rows.

use crate::Real;
use crate::constraint::{PathPoint, Scratch};
use crate::error::{Result, ToppError};
use crate::grid::Grid;
use crate::problem::Problem;
use crate::rows::{
    Discretization, Order, PointRows, Row, RowId, SpeedDependence, first_order_interval,
};
use tandem_path::PathSamples;

/// Relative size of a jump in `q'` at a path breakpoint above which the point is a corner:
/// the path speed must be zero there (the joint velocity would jump otherwise).
pub const CORNER_TOLERANCE: Real = 1e-9;

/// Whether a path derivative jumps between its left values `l` and right values `r` (same
/// length): by more than [`CORNER_TOLERANCE`] relative to the larger of their sizes and 1.
pub fn derivative_jumps(l: &[Real], r: &[Real]) -> bool {
    let scale = l
        .iter()
        .chain(r)
        .fold(0.0, |m: Real, v| m.max(v.abs()))
        .max(1.0);
    let d = l
        .iter()
        .zip(r)
        .fold(0.0, |m: Real, (x, y)| m.max((x - y).abs()));
    d > CORNER_TOLERANCE * scale
}

/// Evaluates a problem's constraints at single path points. Holds every buffer, so repeated
/// calls do not allocate.
pub struct Evaluator<'p> {
    problem: &'p Problem,
    scratch: Vec<Scratch>,
    q: Vec<Real>,
    dq: Vec<Real>,
    ddq: Vec<Real>,
    rows: Vec<Row>,
    speed: Vec<Option<SpeedDependence>>,
    /// Per constraint: its order and whether it writes speed terms (asked once).
    kinds: Vec<(Order, bool)>,
}

impl<'p> Evaluator<'p> {
    /// An evaluator for `problem` (validated first).
    pub fn new(problem: &'p Problem) -> Result<Self> {
        problem.validate()?;
        let n = problem.dof();
        let max_rows = problem
            .constraints
            .iter()
            .map(|c| c.num_rows())
            .max()
            .unwrap_or(0);
        Ok(Self {
            problem,
            scratch: problem
                .constraints
                .iter()
                .map(|c| c.new_scratch())
                .collect(),
            q: vec![0.0; n],
            dq: vec![0.0; n],
            ddq: vec![0.0; n],
            rows: vec![Row::default(); max_rows],
            speed: vec![None; max_rows],
            kinds: problem
                .constraints
                .iter()
                .map(|c| (c.order(), c.is_speed_dependent()))
                .collect(),
        })
    }

    /// The problem.
    pub fn problem(&self) -> &'p Problem {
        self.problem
    }

    /// All rows at path parameter `s` (right limits at breakpoints).
    pub fn eval_point(&mut self, s: Real, out: &mut PointRows) -> Result<()> {
        self.problem
            .path
            .eval(s, &mut self.q, &mut self.dq, &mut self.ddq);
        self.fill_into(s, out)
    }

    /// All rows at `s` with the path's left limits (differs from [`Evaluator::eval_point`] only
    /// at breakpoints).
    pub fn eval_point_left(&mut self, s: Real, out: &mut PointRows) -> Result<()> {
        self.problem
            .path
            .eval_left(s, &mut self.q, &mut self.dq, &mut self.ddq);
        self.fill_into(s, out)
    }

    /// All rows at a point whose path values are given (each length dof).
    pub fn eval_sample(
        &mut self,
        s: Real,
        q: &[Real],
        dq: &[Real],
        ddq: &[Real],
        out: &mut PointRows,
    ) -> Result<()> {
        self.q.copy_from_slice(q);
        self.dq.copy_from_slice(dq);
        self.ddq.copy_from_slice(ddq);
        self.fill_into(s, out)
    }

    /// Evaluates every constraint at the stored path values and hands the rows to `sink`.
    fn fill_into<S: RowSink>(&mut self, s: Real, sink: &mut S) -> Result<()> {
        check_path_values(s, &self.q, &self.dq, &self.ddq)?;
        sink.begin(s);
        let point = PathPoint {
            s,
            q: &self.q,
            dq: &self.dq,
            ddq: &self.ddq,
        };
        for (ci, c) in self.problem.constraints.iter().enumerate() {
            let m = c.num_rows();
            let (rows, speed) = (&mut self.rows[..m], &mut self.speed[..m]);
            let (order, speed_dependent) = self.kinds[ci];
            if speed_dependent {
                speed.fill(None);
            }
            c.eval(&point, &mut self.scratch[ci], rows, speed)?;
            let id = |row| RowId::new(ci, row);
            match order {
                Order::First => {
                    for (k, r) in rows.iter().enumerate() {
                        sink.first_order(r, id(k));
                    }
                }
                Order::Second => {
                    for (k, r) in rows.iter().enumerate() {
                        let sp = if speed_dependent { speed[k] } else { None };
                        sink.second_order(r, id(k), sp);
                    }
                }
            }
        }
        Ok(())
    }
}

/// Receives the rows of one path point, in constraint order.
trait RowSink {
    /// A new point at `s` begins.
    fn begin(&mut self, s: Real);
    /// A first-order row (folded into bounds on `x`).
    fn first_order(&mut self, row: &Row, id: RowId);
    /// A second-order row.
    fn second_order(&mut self, row: &Row, id: RowId, speed: Option<SpeedDependence>);
}

impl RowSink for PointRows {
    fn begin(&mut self, s: Real) {
        self.clear(s);
    }

    fn first_order(&mut self, row: &Row, id: RowId) {
        self.add_first_order(row, id);
    }

    fn second_order(&mut self, row: &Row, id: RowId, speed: Option<SpeedDependence>) {
        self.rows.push(*row);
        self.ids.push(id);
        self.speed.push(speed);
    }
}

impl RowSink for GridRows {
    fn begin(&mut self, _s: Real) {
        self.x_lo.push(0.0);
        self.x_hi.push(Real::INFINITY);
        self.x_hi_row.push(None);
        self.x_lo_row.push(None);
    }

    fn first_order(&mut self, row: &Row, id: RowId) {
        let (lo, hi) = first_order_interval(row);
        let i = self.x_hi.len() - 1;
        if hi < self.x_hi[i] {
            self.x_hi[i] = hi;
            self.x_hi_row[i] = Some(id);
        }
        if lo > self.x_lo[i] {
            self.x_lo[i] = lo;
            self.x_lo_row[i] = Some(id);
        }
    }

    fn second_order(&mut self, row: &Row, _id: RowId, speed: Option<SpeedDependence>) {
        self.a.push(row.a);
        self.b.push(row.b);
        self.c.push(row.c);
        self.lo.push(row.lo);
        self.hi.push(row.hi);
        if let Some(sp) = &mut self.speed {
            sp.push(speed);
        }
    }
}

fn check_path_values(s: Real, q: &[Real], dq: &[Real], ddq: &[Real]) -> Result<()> {
    for (what, v) in [("q", q), ("q'", dq), ("q''", ddq)] {
        if let Some(j) = v.iter().position(|x| !x.is_finite()) {
            return Err(ToppError::Path(format!(
                "{what}[{j}] = {} at s = {s}",
                v[j]
            )));
        }
    }
    Ok(())
}

/// The rows of every gridpoint of a grid, stored flat (structure of arrays): what RA reads.
///
/// Second-order rows: `m` per gridpoint, row `k` of gridpoint `i` at index `i * m + k`.
/// First-order constraints are folded into bounds `x_lo[i] <= x_i <= x_hi[i]`. At path corners
/// (breakpoints where `q'` jumps) `x_hi` is 0; at every breakpoint where `q'` or `q''` jumps
/// the rows of the left side are kept in [`GridRows::left`] for the interpolation rows of the
/// stage that ends there.
#[derive(Clone, Debug)]
pub struct GridRows {
    /// The grid.
    pub grid: Grid,
    /// Second-order rows per gridpoint.
    pub m: usize,
    /// Row coefficients and bounds, length `(N + 1) * m` each.
    pub a: Vec<Real>,
    /// See [`GridRows::a`].
    pub b: Vec<Real>,
    /// See [`GridRows::a`].
    pub c: Vec<Real>,
    /// See [`GridRows::a`].
    pub lo: Vec<Real>,
    /// See [`GridRows::a`].
    pub hi: Vec<Real>,
    /// Id of each of the `m` rows.
    pub ids: Vec<RowId>,
    /// Whether row `k` is also imposed at the end of each stage (interpolation).
    pub interpolated: Vec<bool>,
    /// Speed dependence, `(N + 1) * m`, when any row has one (RA refuses those).
    pub speed: Option<Vec<Option<SpeedDependence>>>,
    /// Bounds on `x` at each gridpoint (length N + 1).
    pub x_lo: Vec<Real>,
    /// See [`GridRows::x_lo`].
    pub x_hi: Vec<Real>,
    /// The first-order row giving `x_hi[i]` (None: unbounded, or a corner).
    pub x_hi_row: Vec<Option<RowId>>,
    /// The first-order row giving `x_lo[i]`.
    pub x_lo_row: Vec<Option<RowId>>,
    /// Gridpoints that are path corners (`x` must be 0 there).
    pub corners: Vec<usize>,
    /// Left-limit rows at breakpoints: `(gridpoint, rows)` with `m` rows each, sorted.
    pub left: Vec<(usize, Vec<Row>)>,
}

/// Points evaluated per batch when building [`GridRows`] (bounds the path-sample buffers).
const CHUNK: usize = 1024;

impl GridRows {
    /// Evaluates every constraint of `problem` at every gridpoint of `grid`.
    pub fn build(problem: &Problem, grid: &Grid) -> Result<Self> {
        let mut ev = Evaluator::new(problem)?;
        let np = grid.points().len();
        let mut point = PointRows::default();
        // Shape from the first point.
        ev.eval_point(grid.points()[0], &mut point)?;
        let m = point.rows.len();
        let ids = point.ids.clone();
        let interpolated: Vec<bool> = ids
            .iter()
            .map(|id| {
                problem.constraints[id.constraint].discretization() == Discretization::Interpolation
            })
            .collect();
        let any_speed = problem.is_speed_dependent();
        let mut out = Self {
            grid: grid.clone(),
            m,
            a: Vec::with_capacity(np * m),
            b: Vec::with_capacity(np * m),
            c: Vec::with_capacity(np * m),
            lo: Vec::with_capacity(np * m),
            hi: Vec::with_capacity(np * m),
            ids,
            interpolated,
            speed: any_speed.then(|| Vec::with_capacity(np * m)),
            x_lo: Vec::with_capacity(np),
            x_hi: Vec::with_capacity(np),
            x_hi_row: Vec::with_capacity(np),
            x_lo_row: Vec::with_capacity(np),
            corners: Vec::new(),
            left: Vec::new(),
        };
        let n = problem.dof();
        let mut samples = PathSamples::with_capacity(n, CHUNK.min(np));
        for chunk in grid.points().chunks(CHUNK) {
            problem.path.eval_grid(chunk, &mut samples);
            for (k, &s) in chunk.iter().enumerate() {
                ev.q.copy_from_slice(samples.q(k));
                ev.dq.copy_from_slice(samples.dq(k));
                ev.ddq.copy_from_slice(samples.ddq(k));
                ev.fill_into(s, &mut out)?;
            }
        }
        out.mark_corners(problem, &mut ev)?;
        Ok(out)
    }

    fn mark_corners(&mut self, problem: &Problem, ev: &mut Evaluator) -> Result<()> {
        let bps = problem.path.breakpoints();
        if bps.is_empty() {
            return Ok(());
        }
        let n = problem.dof();
        let (mut q, mut dl, mut dr, mut ddl, mut ddr) = (
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
        );
        let points = self.grid.points().to_vec();
        let (a, b) = self.grid.domain();
        let tol = 1e-12 * (b - a);
        let mut left_point = PointRows::default();
        let jump = derivative_jumps;
        for s in bps {
            let i = points.partition_point(|&p| p < s - tol);
            if i == 0 || i >= points.len() - 1 || (points[i] - s).abs() > tol {
                continue;
            }
            problem.path.eval_left(s, &mut q, &mut dl, &mut ddl);
            problem.path.eval(s, &mut q, &mut dr, &mut ddr);
            let corner = jump(&dl, &dr);
            if !corner && !jump(&ddl, &ddr) {
                continue;
            }
            if corner {
                // Velocity-type bounds must hold on both sides; at a corner x is zero anyway.
                self.x_hi[i] = 0.0;
                self.x_hi_row[i] = None;
                self.corners.push(i);
            }
            // The stage that ends here sees the left limits (q' at corners, q'' at the joints
            // of a line and an arc).
            ev.eval_point_left(points[i], &mut left_point)?;
            self.left.push((i, left_point.rows.clone()));
        }
        Ok(())
    }

    /// Row `k` of gridpoint `i`.
    #[inline]
    pub fn row(&self, i: usize, k: usize) -> Row {
        let j = i * self.m + k;
        Row {
            a: self.a[j],
            b: self.b[j],
            c: self.c[j],
            lo: self.lo[j],
            hi: self.hi[j],
        }
    }

    /// Row `k` at gridpoint `i` as seen from the stage that ends there (left limit at corners).
    #[inline]
    pub fn row_from_left(&self, i: usize, k: usize) -> Row {
        if !self.left.is_empty()
            && let Ok(pos) = self.left.binary_search_by_key(&i, |(g, _)| *g)
        {
            return self.left[pos].1[k];
        }
        self.row(i, k)
    }

    /// The rows of gridpoint `i` as a [`PointRows`] (for the oracle at gridpoints).
    pub fn point(&self, i: usize, out: &mut PointRows) {
        out.clear(self.grid.points()[i]);
        out.x_lo = self.x_lo[i];
        out.x_hi = self.x_hi[i];
        out.x_hi_row = self.x_hi_row[i];
        out.x_lo_row = self.x_lo_row[i];
        for k in 0..self.m {
            out.rows.push(self.row(i, k));
            out.ids.push(self.ids[k]);
            out.speed
                .push(self.speed.as_ref().and_then(|s| s[i * self.m + k]));
        }
    }

    /// `x` interval of a first-order row (re-exported helper for planners).
    pub fn first_order_interval(row: &Row) -> (Real, Real) {
        first_order_interval(row)
    }
}
