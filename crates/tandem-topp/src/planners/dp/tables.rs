//! What the DP reads per gridpoint: the rows a node must satisfy as a stage start and as a stage
//! end, the drive-torque rows of the energy measure, the joint displacements, the speed caps.

use super::{DpSettings, DriveRows, TorqueSource};
use crate::Real;
use crate::constraints::{JointTorque, TorqueOptions};
use crate::error::{Result, ToppError};
use crate::evaluator::GridRows;
use crate::problem::Problem;
use crate::rows::{
    Discretization, Inadmissible, Order, Row, RowId, SpeedDependence, UBounds, u_bounds_of_rows,
};
use std::sync::Arc;
use tandem_lp::{Active, Lp2Settings, Lp2Status, Row2, solve_lp2};

/// Largest path speed (1/s) the speed-cap search tries before it calls the path speed
/// unbounded (only for problems whose every speed-bounding row depends on the speed).
const SDOT_SEARCH_LIMIT: Real = 1e8;
/// Bisection steps of the speed-cap search (on `sdot`; 2^-60 of the bracket).
const CAP_BISECTIONS: usize = 60;
/// Bisection steps of the first-pass deceleration envelope (2^-30 of the bracket is plenty: it
/// only shapes the first lattice).
const ARC_BISECTIONS: usize = 30;

/// Why no speed is admissible at a gridpoint.
#[derive(Clone, Copy, Debug)]
pub(super) struct Blocked {
    /// The binding row, when one can be named.
    pub row: Option<RowId>,
}

/// Rows of one side of one gridpoint as slices.
#[derive(Clone, Copy)]
pub(super) struct RowSet<'t> {
    pub rows: &'t [Row],
    pub ids: &'t [RowId],
    pub speed: &'t [Option<SpeedDependence>],
}

impl RowSet<'_> {
    /// The admissible `u` interval at `x` (`sdot = sqrt(x)`), exact for speed-dependent rows.
    #[inline]
    pub fn bounds(&self, x: Real) -> std::result::Result<UBounds, Inadmissible> {
        u_bounds_of_rows(self.rows, self.ids, self.speed, x, x.max(0.0).sqrt())
    }

    fn is_speed_dependent(&self) -> bool {
        self.speed.iter().any(Option::is_some)
    }
}

/// The rows of one side (stage start or stage end) of every gridpoint, prepared for fast
/// evaluation of the admissible `u` interval. A row with `a != 0` and no speed dependence
/// bounds `u` between two lines in `x`; the smallest upper bound over those rows is a concave
/// piecewise-linear function of `x`, the largest lower bound a convex one, each stored as its
/// envelope over `x >= 0` (a few lines out of `m`). Rows that depend on the speed, or have
/// `a = 0`, are evaluated exactly as the oracle does.
#[derive(Default)]
struct FastRows {
    /// Upper envelope (min of lines) per gridpoint: `hi_off[i]..hi_off[i + 1]`.
    hi: Envelopes,
    /// Lower envelope (max of lines, stored negated as a min of lines).
    lo: Envelopes,
    special_off: Vec<usize>,
    /// Positions (within the gridpoint's row set) of the rows evaluated exactly.
    special: Vec<usize>,
    /// A linear row with an infinite bound on the wrong side: nothing is admissible.
    never: Vec<bool>,
}

/// Where the last [`Tables::u_interval`] of one gridpoint side found its active lines (lets
/// ascending queries walk the envelopes once).
#[derive(Clone, Copy, Debug)]
pub(super) struct Cursor {
    hi: usize,
    lo: usize,
    x: Real,
}

impl Default for Cursor {
    fn default() -> Self {
        Self {
            hi: 0,
            lo: 0,
            x: Real::NEG_INFINITY,
        }
    }
}

/// Minimum-of-lines envelopes `min_k (alpha_k + beta_k x)` over `x >= 0`, one per gridpoint:
/// lines `off[i]..off[i + 1]` in order of use as `x` grows, line `j` active up to `until[j]`.
#[derive(Default)]
struct Envelopes {
    off: Vec<usize>,
    alpha: Vec<Real>,
    beta: Vec<Real>,
    until: Vec<Real>,
}

impl Envelopes {
    /// Appends the envelope of `lines` (`(alpha, beta)`, finite). Returns nothing; an empty set
    /// is the constant `+inf`.
    fn push(&mut self, lines: &mut [(Real, Real)]) {
        self.off.push(self.alpha.len());
        // Slopes descending; for equal slopes the smaller intercept first (`+ 0.0` turns -0
        // into +0, so that equal slopes sort together).
        for l in lines.iter_mut() {
            l.1 += 0.0;
        }
        lines.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.total_cmp(&b.0)));
        let start = self.alpha.len();
        for &(alpha, beta) in lines.iter() {
            // Skip a parallel line that is never lower than the previous one.
            if self.alpha.len() > start && self.beta[self.alpha.len() - 1] == beta {
                continue;
            }
            loop {
                let len = self.alpha.len();
                if len == start {
                    break;
                }
                let (a1, b1) = (self.alpha[len - 1], self.beta[len - 1]);
                // x where the new line (smaller slope) drops below the last one.
                let cross = (alpha - a1) / (b1 - beta);
                let from = if len - 1 > start {
                    self.until[len - 2]
                } else {
                    0.0
                };
                if cross <= from {
                    // The last line is never the minimum on x >= 0 after the new one.
                    self.alpha.pop();
                    self.beta.pop();
                    self.until.pop();
                    continue;
                }
                self.until[len - 1] = cross;
                break;
            }
            self.alpha.push(alpha);
            self.beta.push(beta);
            self.until.push(Real::INFINITY);
        }
    }

    fn finish(&mut self) {
        self.off.push(self.alpha.len());
    }

    /// `min_k (alpha_k + beta_k x)` at gridpoint `i` (`+inf` without lines), starting the
    /// search for the active line at `*j` when `x` did not decrease since the last call.
    #[inline]
    fn eval_from(&self, i: usize, x: Real, j: &mut usize, last_x: Real) -> Real {
        let (a, b) = (self.off[i], self.off[i + 1]);
        if a == b {
            return Real::INFINITY;
        }
        if *j < a || *j >= b || x < last_x {
            *j = a;
        }
        while *j + 1 < b && x > self.until[*j] {
            *j += 1;
        }
        self.alpha[*j] + self.beta[*j] * x
    }

    #[cfg(test)]
    fn eval(&self, i: usize, x: Real) -> Real {
        let mut j = 0;
        self.eval_from(i, x, &mut j, Real::NEG_INFINITY)
    }
}

impl FastRows {
    fn push_point(
        &mut self,
        rows: &[Row],
        speed: &[Option<SpeedDependence>],
        scratch: &mut [Vec<(Real, Real)>; 2],
    ) {
        self.special_off.push(self.special.len());
        let [up, down] = scratch;
        up.clear();
        down.clear();
        let mut never = false;
        for (k, r) in rows.iter().enumerate() {
            if r.a == 0.0 || speed[k].is_some() {
                self.special.push(k);
                continue;
            }
            let (lo, hi) = (r.lo - r.c, r.hi - r.c);
            let (p, q) = if r.a > 0.0 { (lo, hi) } else { (hi, lo) };
            let (slope, inv) = (-r.b / r.a, 1.0 / r.a);
            // u <= q / a - (b / a) x
            let alpha_hi = q * inv;
            if alpha_hi == Real::NEG_INFINITY || alpha_hi.is_nan() {
                never = true;
            } else if alpha_hi.is_finite() {
                up.push((alpha_hi, slope));
            }
            // u >= p / a - (b / a) x, i.e. -u <= -p / a + (b / a) x
            let alpha_lo = -(p * inv);
            if alpha_lo == Real::NEG_INFINITY || alpha_lo.is_nan() {
                never = true;
            } else if alpha_lo.is_finite() {
                down.push((alpha_lo, -slope));
            }
        }
        self.hi.push(up);
        self.lo.push(down);
        self.never.push(never);
    }

    fn finish(&mut self) {
        self.hi.finish();
        self.lo.finish();
        self.special_off.push(self.special.len());
    }
}

/// Drive-torque rows for the energy measure: per gridpoint and term `t`, the torque
/// `tau_t = a u + b x + c + v sdot` at the start of a stage (right limits) and at its end (left
/// limits), and the displacement of the term's joint over each stage.
pub(super) struct EnergyTables {
    /// Terms per gridpoint.
    pub nt: usize,
    /// Start-side coefficients, `(N + 1) * nt` each.
    pub s_a: Vec<Real>,
    pub s_b: Vec<Real>,
    pub s_c: Vec<Real>,
    /// Viscous term per unit path speed (`viscous * q'`).
    pub s_v: Vec<Real>,
    /// End-side (left-limit) coefficients, `(N + 1) * nt` each.
    pub e_a: Vec<Real>,
    pub e_b: Vec<Real>,
    pub e_c: Vec<Real>,
    pub e_v: Vec<Real>,
    /// Joint displacement `q_j(s_(i+1)) - q_j(s_i)` of each term's joint, `N * nt`.
    pub dq: Vec<Real>,
}

impl EnergyTables {
    /// From the rows at positions `picks = [(k, joint)]` of `rows`; `q` holds the path's joint
    /// positions at the gridpoints (`(N + 1) * dof`).
    fn new(rows: &GridRows, picks: &[(usize, usize)], q: &[Real], dof: usize) -> Self {
        let np = rows.grid.points().len();
        let nt = picks.len();
        let mut t = Self {
            nt,
            s_a: Vec::with_capacity(np * nt),
            s_b: Vec::with_capacity(np * nt),
            s_c: Vec::with_capacity(np * nt),
            s_v: Vec::with_capacity(np * nt),
            e_a: Vec::with_capacity(np * nt),
            e_b: Vec::with_capacity(np * nt),
            e_c: Vec::with_capacity(np * nt),
            e_v: Vec::with_capacity(np * nt),
            dq: Vec::with_capacity((np - 1) * nt),
        };
        for i in 0..np {
            for &(k, j) in picks {
                let v = rows
                    .speed
                    .as_ref()
                    .and_then(|s| s[i * rows.m + k])
                    .map_or(0.0, |sp| sp.viscous * sp.dq);
                let r = rows.row(i, k);
                t.s_a.push(r.a);
                t.s_b.push(r.b);
                t.s_c.push(r.c);
                t.s_v.push(v);
                let l = rows.row_from_left(i, k);
                t.e_a.push(l.a);
                t.e_b.push(l.b);
                t.e_c.push(l.c);
                // At a corner x = 0, so the viscous term vanishes on either side.
                t.e_v.push(v);
                if i + 1 < np {
                    t.dq.push(q[(i + 1) * dof + j] - q[i * dof + j]);
                }
            }
        }
        t
    }
}

/// Everything per gridpoint the DP passes read.
pub(super) struct Tables<'a> {
    pub problem: &'a Problem,
    pub rows: &'a GridRows,
    /// Stages N.
    pub n: usize,
    /// Stage lengths `Delta_i` (length N).
    pub delta: Vec<Real>,
    /// All second-order rows per gridpoint (stage-start rows), `(N + 1) * m`.
    pub m: usize,
    start: Vec<Row>,
    start_speed: Vec<Option<SpeedDependence>>,
    /// Interpolated rows per gridpoint, left limits (stage-end rows), `(N + 1) * me`.
    pub me: usize,
    end: Vec<Row>,
    end_speed: Vec<Option<SpeedDependence>>,
    end_ids: Vec<RowId>,
    fast_start: FastRows,
    fast_end: FastRows,
    /// Drive torques, when a torque source exists.
    pub energy: Option<EnergyTables>,
    /// Where the torques come from (for the docs of the result).
    pub torque_origin: TorqueOrigin,
}

/// Where the energy measure's torques came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum TorqueOrigin {
    Constraint,
    Model,
    None,
}

impl<'a> Tables<'a> {
    pub fn new(problem: &'a Problem, rows: &'a GridRows, settings: &DpSettings) -> Result<Self> {
        let n = rows.grid.stages();
        let m = rows.m;
        let np = n + 1;
        let mut start = Vec::with_capacity(np * m);
        let mut start_speed = Vec::with_capacity(np * m);
        let interp: Vec<usize> = (0..m).filter(|&k| rows.interpolated[k]).collect();
        let me = interp.len();
        let mut end = Vec::with_capacity(np * me);
        let mut end_speed = Vec::with_capacity(np * me);
        for i in 0..np {
            for k in 0..m {
                start.push(rows.row(i, k));
                start_speed.push(rows.speed.as_ref().and_then(|s| s[i * m + k]));
            }
            for &k in &interp {
                end.push(rows.row_from_left(i, k));
                end_speed.push(rows.speed.as_ref().and_then(|s| s[i * m + k]));
            }
        }
        let end_ids = interp.iter().map(|&k| rows.ids[k]).collect();
        let (mut fast_start, mut fast_end) = (FastRows::default(), FastRows::default());
        let mut scratch = [Vec::new(), Vec::new()];
        for i in 0..np {
            let (r, re) = (i * m..(i + 1) * m, i * me..(i + 1) * me);
            fast_start.push_point(&start[r.clone()], &start_speed[r], &mut scratch);
            fast_end.push_point(&end[re.clone()], &end_speed[re], &mut scratch);
        }
        fast_start.finish();
        fast_end.finish();
        let delta = (0..n).map(|i| rows.grid.delta(i)).collect();
        let need_energy = settings.energy_weight > 0.0;
        let (energy, torque_origin) = energy_tables(problem, rows, &settings.torques, need_energy)?;
        Ok(Self {
            problem,
            rows,
            n,
            delta,
            m,
            start,
            start_speed,
            me,
            end,
            end_speed,
            end_ids,
            fast_start,
            fast_end,
            energy,
            torque_origin,
        })
    }

    /// Rows a node at gridpoint `i` must satisfy as the start of stage `i` (every row at `s_i`).
    #[inline]
    pub fn start_rows(&self, i: usize) -> RowSet<'_> {
        let r = i * self.m..(i + 1) * self.m;
        RowSet {
            rows: &self.start[r.clone()],
            ids: &self.rows.ids,
            speed: &self.start_speed[r],
        }
    }

    /// Rows a node at gridpoint `i` must satisfy as the end of stage `i - 1` (the interpolated
    /// rows at `s_i`, left limits).
    #[inline]
    pub fn end_rows(&self, i: usize) -> RowSet<'_> {
        let r = i * self.me..(i + 1) * self.me;
        RowSet {
            rows: &self.end[r.clone()],
            ids: &self.end_ids,
            speed: &self.end_speed[r],
        }
    }

    /// The admissible `u` interval of gridpoint `i` at `x` (`sdot = sd`) as a stage start
    /// (`end = false`) or a stage end, widened by the oracle's tolerance; `None` when empty.
    /// Agrees with [`RowSet::bounds`] up to rounding.
    #[inline]
    pub fn u_interval(
        &self,
        i: usize,
        end: bool,
        x: Real,
        sd: Real,
        cursor: &mut Cursor,
    ) -> Option<(Real, Real)> {
        self.u_interval_with(i, end, x, sd, cursor, true)
    }

    /// As [`Tables::u_interval`], but not widened: the interval the oracle returns.
    #[inline]
    pub fn u_interval_exact(
        &self,
        i: usize,
        end: bool,
        x: Real,
        sd: Real,
        cursor: &mut Cursor,
    ) -> Option<(Real, Real)> {
        self.u_interval_with(i, end, x, sd, cursor, false)
    }

    #[inline(always)]
    fn u_interval_with(
        &self,
        i: usize,
        end: bool,
        x: Real,
        sd: Real,
        cursor: &mut Cursor,
        widen: bool,
    ) -> Option<(Real, Real)> {
        let (f, set) = if end {
            (&self.fast_end, self.end_rows(i))
        } else {
            (&self.fast_start, self.start_rows(i))
        };
        if f.never[i] {
            return None;
        }
        let mut hi = f.hi.eval_from(i, x, &mut cursor.hi, cursor.x);
        let mut lo = -f.lo.eval_from(i, x, &mut cursor.lo, cursor.x);
        cursor.x = x;
        for &k in &f.special[f.special_off[i]..f.special_off[i + 1]] {
            let r = &set.rows[k];
            let (extra, rlo, rhi) = match &set.speed[k] {
                Some(sp) => sp.at(sd, r.lo, r.hi),
                None => (0.0, r.lo, r.hi),
            };
            let rest = r.b * x + r.c + extra;
            if r.a == 0.0 {
                let tol = crate::rows::ROW_TOLERANCE
                    * (r.b * x).abs().max(r.c.abs()).max(extra.abs()).max(1.0);
                if rest < rlo - tol || rest > rhi + tol {
                    return None;
                }
                continue;
            }
            let (l, h) = if r.a > 0.0 {
                ((rlo - rest) / r.a, (rhi - rest) / r.a)
            } else {
                ((rhi - rest) / r.a, (rlo - rest) / r.a)
            };
            if l > lo {
                lo = l;
            }
            if h < hi {
                hi = h;
            }
        }
        let mut scale: Real = 1.0;
        if lo.is_finite() {
            scale = scale.max(lo.abs());
        }
        if hi.is_finite() {
            scale = scale.max(hi.abs());
        }
        let tol = crate::rows::ROW_TOLERANCE * scale;
        if lo > hi + tol {
            return None;
        }
        if lo > hi {
            let mid = 0.5 * (lo + hi);
            (lo, hi) = (mid, mid);
        }
        if widen {
            Some((lo - tol, hi + tol))
        } else {
            Some((lo, hi))
        }
    }

    /// Whether `x` is within the first-order bounds of gridpoint `i` (with the oracle's
    /// tolerance).
    #[inline]
    pub fn in_speed_bounds(&self, i: usize, x: Real) -> bool {
        let (lo, hi) = (self.rows.x_lo[i], self.rows.x_hi[i]);
        let scale = if hi.is_finite() {
            hi.abs().max(1.0)
        } else {
            1.0
        };
        let tol_lo = crate::rows::ROW_TOLERANCE * scale;
        let tol_hi = crate::rows::ROW_TOLERANCE * hi.abs().max(1e-12);
        x >= lo - tol_lo && x >= -tol_lo && x <= hi + tol_hi
    }

    /// The largest admissible `x` at gridpoint `i` (first-order bounds, and some admissible `u`
    /// as a stage start and as a stage end): the maximum velocity curve. `Ok(Err(_))` when no
    /// speed at all is admissible; `Err` when nothing bounds the speed.
    pub fn speed_cap(
        &self,
        i: usize,
        buf: &mut Vec<Row2>,
        origin: &mut Vec<RowId>,
        scan: usize,
    ) -> Result<std::result::Result<Real, Blocked>> {
        let (x_lo, x_hi) = (self.rows.x_lo[i].max(0.0), self.rows.x_hi[i]);
        if x_hi < x_lo {
            return Ok(Err(Blocked {
                row: self.rows.x_hi_row[i].or(self.rows.x_lo_row[i]),
            }));
        }
        let mut cap = x_hi;
        if i < self.n {
            match max_x(self.start_rows(i), x_lo, x_hi, buf, origin, scan)? {
                Ok(x) => cap = cap.min(x),
                Err(b) => return Ok(Err(b.or_speed(self.rows.x_hi_row[i]))),
            }
        }
        if i > 0 && self.me > 0 {
            match max_x(self.end_rows(i), x_lo, x_hi, buf, origin, scan)? {
                Ok(x) => cap = cap.min(x),
                Err(b) => return Ok(Err(b.or_speed(self.rows.x_hi_row[i]))),
            }
        }
        if !cap.is_finite() {
            return Err(ToppError::Unsupported(format!(
                "no constraint bounds the path speed at s = {} (gridpoint {i}): add a velocity, acceleration or torque limit",
                self.rows.grid.points()[i]
            )));
        }
        Ok(Ok(cap.max(x_lo)))
    }

    /// An estimate of the largest `x_(i+1)` reachable in one stage from some `x_i` in
    /// `[0, top]`: the largest admissible `u` (exact for rows independent of the speed;
    /// speed-dependent end rows taken at the start speed) from `samples` start speeds uniform in
    /// `sdot` (the reach need not grow with `x_i`). `None` when no sample is an admissible start.
    pub fn accelerate(&self, i: usize, top: Real, samples: usize) -> Option<Real> {
        if samples <= 1 {
            return self.accelerate_from(i, top);
        }
        let st = top.max(0.0).sqrt();
        (0..samples)
            .filter_map(|k| {
                let sd = st * k as Real / (samples - 1) as Real;
                self.accelerate_from(i, sd * sd)
            })
            .reduce(Real::max)
    }

    fn accelerate_from(&self, i: usize, x: Real) -> Option<Real> {
        let us = self.start_rows(i).bounds(x).ok()?;
        let two_d = 2.0 * self.delta[i];
        let mut hi = us.hi;
        let sdot = x.max(0.0).sqrt();
        let set = self.end_rows(i + 1);
        for (k, r) in set.rows.iter().enumerate() {
            let (extra, lo_b, hi_b) = match &set.speed[k] {
                Some(sp) => sp.at(sdot, r.lo, r.hi),
                None => (0.0, r.lo, r.hi),
            };
            // lo <= a u + b (x + 2 Delta u) + c + extra <= hi
            let a = r.a + two_d * r.b;
            let rest = r.b * x + r.c + extra;
            if a > 0.0 {
                hi = hi.min((hi_b - rest) / a);
            } else if a < 0.0 {
                hi = hi.min((lo_b - rest) / a);
            }
        }
        if !hi.is_finite() || hi < us.lo {
            return None;
        }
        Some((x + two_d * hi).max(0.0))
    }

    /// An estimate of the largest `x_i <= cap` from which stage `i` can brake to
    /// `x_(i+1) <= next` (start-side rows only): the largest of `samples` speeds uniform in
    /// `sdot` that can, refined by bisection towards the next sample. `None` when no sample can.
    pub fn decelerate(&self, i: usize, next: Real, cap: Real, samples: usize) -> Option<Real> {
        let two_d = 2.0 * self.delta[i];
        let rows = self.start_rows(i);
        let ok = |x: Real| match rows.bounds(x) {
            Ok(b) => x + two_d * b.lo <= next * (1.0 + 1e-12),
            Err(_) => false,
        };
        let samples = samples.max(2);
        let top = cap.max(0.0).sqrt();
        let at = |k: usize| top * k as Real / (samples - 1) as Real;
        let best = (0..samples).rev().find(|&k| ok(at(k) * at(k)))?;
        if best == samples - 1 {
            return Some(cap);
        }
        let (mut lo, mut hi) = (at(best), at(best + 1));
        for _ in 0..ARC_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if ok(mid * mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(lo * lo)
    }
}

impl Blocked {
    fn or_speed(self, row: Option<RowId>) -> Self {
        Self {
            row: self.row.or(row),
        }
    }
}

/// The largest `x in [x_lo, x_hi]` with some admissible `u` for `set`: a 2-variable LP over the
/// rows that do not depend on the speed, then, with speed-dependent rows, a scan of `scan`
/// speeds and a bisection on the oracle below the LP's bound.
fn max_x(
    set: RowSet,
    x_lo: Real,
    x_hi: Real,
    buf: &mut Vec<Row2>,
    origin: &mut Vec<RowId>,
    scan: usize,
) -> Result<std::result::Result<Real, Blocked>> {
    buf.clear();
    origin.clear();
    for (k, r) in set.rows.iter().enumerate() {
        if set.speed[k].is_none() {
            buf.push(Row2::new([r.a, r.b], r.lo - r.c, r.hi - r.c));
            origin.push(set.ids[k]);
        }
    }
    let bounds = [[Real::NEG_INFINITY, Real::INFINITY], [x_lo, x_hi]];
    let lp = solve_lp2([0.0, -1.0], buf, bounds, &Lp2Settings::default())
        .map_err(|e| ToppError::Unsupported(format!("speed-cap LP: {e}")))?;
    let x_lin = match lp.status {
        Lp2Status::Optimal => lp.y[1].max(x_lo),
        Lp2Status::Unbounded => Real::INFINITY,
        Lp2Status::Infeasible => {
            let row = match lp.culprit {
                Some(Active::Row { index, .. }) => origin.get(index).copied(),
                _ => None,
            };
            return Ok(Err(Blocked { row }));
        }
    };
    if !set.is_speed_dependent() {
        return Ok(Ok(x_lin));
    }
    let ok = |x: Real| set.bounds(x).is_ok();
    let s_lo = x_lo.sqrt();
    let s_top = if x_lin.is_finite() {
        x_lin.sqrt()
    } else {
        let mut sd = s_lo.max(1.0);
        while ok(sd * sd) {
            if sd > SDOT_SEARCH_LIMIT {
                return Ok(Ok(Real::INFINITY));
            }
            sd *= 2.0;
        }
        sd
    };
    let scan = scan.max(2);
    let at = |k: usize| s_lo + (s_top - s_lo) * k as Real / (scan - 1) as Real;
    let Some(best) = (0..scan).rev().find(|&k| ok(at(k) * at(k))) else {
        let row = match set.bounds(x_lo) {
            Err(Inadmissible::Acceleration { lo_row, hi_row }) => lo_row.or(hi_row),
            _ => None,
        };
        return Ok(Err(Blocked { row }));
    };
    if best == scan - 1 {
        return Ok(Ok(x_lin.min(s_top * s_top)));
    }
    let (mut lo, mut hi) = (at(best), at(best + 1));
    for _ in 0..CAP_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if ok(mid * mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Ok(lo * lo))
}

/// The drive-torque rows of the energy measure (see [`TorqueSource`]).
fn energy_tables(
    problem: &Problem,
    rows: &GridRows,
    source: &TorqueSource,
    needed: bool,
) -> Result<(Option<EnergyTables>, TorqueOrigin)> {
    let dof = problem.dof();
    let picks_of = |drive: &[DriveRows]| -> Result<Vec<(usize, usize)>> {
        let mut picks = Vec::new();
        for (d_index, d) in drive.iter().enumerate() {
            let Some(c) = problem.constraints.get(d.constraint) else {
                return Err(ToppError::BadValue {
                    what: format!("DpSettings::torques[{d_index}].constraint"),
                    value: d.constraint as Real,
                    reason: format!("the problem has {} constraints", problem.constraints.len()),
                });
            };
            if c.order() != Order::Second {
                return Err(ToppError::BadValue {
                    what: format!("DpSettings::torques[{d_index}].constraint"),
                    value: d.constraint as Real,
                    reason: format!(
                        "constraint '{}' is first-order (velocity-type): it has no torques",
                        c.name()
                    ),
                });
            }
            if d.joints.len() != c.num_rows() {
                return Err(ToppError::Dimension {
                    what: format!("DpSettings::torques[{d_index}].joints"),
                    expected: c.num_rows(),
                    got: d.joints.len(),
                });
            }
            for (row, &j) in d.joints.iter().enumerate() {
                if j >= dof {
                    return Err(ToppError::BadValue {
                        what: format!("DpSettings::torques[{d_index}].joints[{row}]"),
                        value: j as Real,
                        reason: format!("the path has {dof} joints"),
                    });
                }
                let k = rows
                    .ids
                    .iter()
                    .position(|id| id.constraint == d.constraint && id.row == row)
                    .ok_or_else(|| {
                        ToppError::Unsupported(format!(
                            "row {row} of constraint {} is not among the evaluated rows",
                            d.constraint
                        ))
                    })?;
                picks.push((k, j));
            }
        }
        Ok(picks)
    };
    let auto_constraint = problem
        .constraints
        .iter()
        .position(|c| c.name() == "joint_torque" && c.num_rows() == dof);
    let model_only = |problem: &Problem| -> Result<Option<EnergyTables>> {
        let Some(model) = &problem.model else {
            return Ok(None);
        };
        let torque = JointTorque::new(
            model.clone(),
            vec![Real::NEG_INFINITY; dof],
            vec![Real::INFINITY; dof],
            TorqueOptions {
                discretization: Discretization::Collocation,
                friction: true,
                speed_law: false,
            },
        );
        let mut p = problem.clone();
        p.constraints = vec![Arc::new(torque)];
        let g = GridRows::build(&p, &rows.grid)?;
        let picks: Vec<(usize, usize)> = (0..dof).map(|j| (j, j)).collect();
        let q = path_positions(problem, rows);
        Ok(Some(EnergyTables::new(&g, &picks, &q, dof)))
    };
    let (tables, origin) = match source {
        TorqueSource::Rows(drive) => {
            let picks = picks_of(drive)?;
            let q = path_positions(problem, rows);
            (
                Some(EnergyTables::new(rows, &picks, &q, dof)),
                TorqueOrigin::Constraint,
            )
        }
        TorqueSource::Model => match model_only(problem)? {
            Some(t) => (Some(t), TorqueOrigin::Model),
            None => {
                return Err(ToppError::Unsupported(
                    "DpSettings::torques is Model but the problem has no model".into(),
                ));
            }
        },
        TorqueSource::Auto => match auto_constraint {
            Some(ci) => {
                let drive = [DriveRows {
                    constraint: ci,
                    joints: (0..dof).collect(),
                }];
                let picks = picks_of(&drive)?;
                let q = path_positions(problem, rows);
                (
                    Some(EnergyTables::new(rows, &picks, &q, dof)),
                    TorqueOrigin::Constraint,
                )
            }
            None => match model_only(problem)? {
                Some(t) => (Some(t), TorqueOrigin::Model),
                None => (None, TorqueOrigin::None),
            },
        },
    };
    if needed && tables.is_none() {
        return Err(ToppError::Unsupported(
            "DpSettings::energy_weight > 0 needs drive torques: the problem has no joint_torque constraint and no model (give one, or TorqueSource::Rows)".into(),
        ));
    }
    Ok((tables, origin))
}

/// Joint positions at the gridpoints, `(N + 1) * dof`.
fn path_positions(problem: &Problem, rows: &GridRows) -> Vec<Real> {
    let n = problem.dof();
    let pts = rows.grid.points();
    let mut q = vec![0.0; pts.len() * n];
    let (mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n]);
    for (i, &s) in pts.iter().enumerate() {
        problem
            .path
            .eval(s, &mut q[i * n..(i + 1) * n], &mut dq, &mut ddq);
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute-force minimum of the lines.
    fn min_of(lines: &[(Real, Real)], x: Real) -> Real {
        lines
            .iter()
            .map(|(a, b)| a + b * x)
            .fold(Real::INFINITY, Real::min)
    }

    #[test]
    fn envelopes_equal_the_minimum_of_their_lines() {
        let mut rng = tandem_model::sample::SplitMix64::new(7);
        for case in 0..500 {
            let m = 1 + case % 9;
            let mut lines: Vec<(Real, Real)> = (0..m)
                .map(|_| {
                    // Include parallel lines and signed zero slopes.
                    let slope = match rng.below(4) {
                        0 => 0.0,
                        1 => -0.0,
                        _ => rng.uniform(-5.0, 5.0),
                    };
                    (rng.uniform(-3.0, 3.0), slope)
                })
                .collect();
            let reference = lines.clone();
            let mut env = Envelopes::default();
            env.push(&mut lines);
            env.finish();
            for k in 0..200 {
                let x = 0.05 * k as Real;
                let (got, want) = (env.eval(0, x), min_of(&reference, x));
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "case {case} x {x}: {got} vs {want} for {reference:?}"
                );
            }
        }
        let mut env = Envelopes::default();
        env.push(&mut []);
        env.finish();
        assert_eq!(env.eval(0, 1.0), Real::INFINITY);
    }
}
