//! One DP pass over a lattice of path-speed levels: node tables, the forward Bellman sweep,
//! the trace-back, and the culprit when no level sequence gets through.

use super::tables::{Cursor, Tables};
use crate::Real;
use crate::rows::{Inadmissible, RowId, UBounds};

/// Cost weights of a pass.
#[derive(Clone, Copy, Debug)]
pub(super) struct Weights {
    /// `a1` (per second).
    pub time: Real,
    /// `a2` (per joule); 0 skips the energy term.
    pub energy: Real,
    /// Count only positive work.
    pub positive: bool,
}

/// Node tables of one lattice (flat over gridpoints; gridpoint `i` owns `off[i]..off[i + 1]`).
#[derive(Default)]
pub(super) struct Pass {
    off: Vec<usize>,
    /// Path speed of each node (ascending within a gridpoint).
    sd: Vec<Real>,
    /// `x = sd^2`.
    x: Vec<Real>,
    /// Admissible `u` as a stage start (empty: `lo > hi`), widened by the tolerance.
    us_lo: Vec<Real>,
    us_hi: Vec<Real>,
    /// Admissible `u` as a stage end; empty also when the node cannot start the next stage.
    ue_lo: Vec<Real>,
    ue_hi: Vec<Real>,
    /// Energy parts per node and term: start side of stage `i`, end side of stage `i - 1`.
    ps: Vec<Real>,
    pe: Vec<Real>,
    /// Energy coefficient of `u` per stage and term.
    acoef: Vec<Real>,
    nt: usize,
    /// Cost from the start.
    d: Vec<Real>,
    pred: Vec<u32>,
}

const EMPTY: (Real, Real) = (Real::INFINITY, Real::NEG_INFINITY);

impl Pass {
    /// Sets the levels: `levels(i, out)` appends the ascending path speeds of gridpoint `i`.
    pub fn set_levels(&mut self, n: usize, mut levels: impl FnMut(usize, &mut Vec<Real>)) {
        self.off.clear();
        self.sd.clear();
        for i in 0..=n {
            self.off.push(self.sd.len());
            levels(i, &mut self.sd);
        }
        self.off.push(self.sd.len());
    }

    /// Largest number of levels at one gridpoint.
    pub fn max_levels(&self) -> usize {
        self.off.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0)
    }

    /// Evaluates every node: speed bounds, the `u` intervals as stage start and end, and (with
    /// `energy`) the torque parts of the energy measure.
    pub fn evaluate(&mut self, t: &Tables, energy: bool) {
        let nn = self.sd.len();
        let n = t.n;
        self.x.clear();
        self.x.extend(self.sd.iter().map(|s| s * s));
        for v in [
            &mut self.us_lo,
            &mut self.us_hi,
            &mut self.ue_lo,
            &mut self.ue_hi,
        ] {
            v.clear();
            v.resize(nn, 0.0);
        }
        for i in 0..=n {
            let (mut cs, mut ce) = (Cursor::default(), Cursor::default());
            for node in self.off[i]..self.off[i + 1] {
                let (x, sd) = (self.x[node], self.sd[node]);
                let ok = t.in_speed_bounds(i, x);
                let us = if ok && i < n {
                    t.u_interval(i, false, x, sd, &mut cs).unwrap_or(EMPTY)
                } else {
                    EMPTY
                };
                let mut ue = if ok && i > 0 {
                    t.u_interval(i, true, x, sd, &mut ce).unwrap_or(EMPTY)
                } else {
                    EMPTY
                };
                if i < n && us.0 > us.1 {
                    ue = EMPTY;
                }
                (self.us_lo[node], self.us_hi[node]) = us;
                (self.ue_lo[node], self.ue_hi[node]) = ue;
            }
        }
        self.nt = 0;
        self.ps.clear();
        self.pe.clear();
        self.acoef.clear();
        let Some(e) = t.energy.as_ref().filter(|_| energy) else {
            return;
        };
        let nt = e.nt;
        self.nt = nt;
        self.ps.resize(nn * nt, 0.0);
        self.pe.resize(nn * nt, 0.0);
        for i in 0..n {
            for k in 0..nt {
                let j = i * nt + k;
                let jn = (i + 1) * nt + k;
                self.acoef.push(0.5 * e.dq[j] * (e.s_a[j] + e.e_a[jn]));
            }
        }
        for i in 0..=n {
            for node in self.off[i]..self.off[i + 1] {
                let (x, sd) = (self.x[node], self.sd[node]);
                for k in 0..nt {
                    let j = i * nt + k;
                    if i < n {
                        self.ps[node * nt + k] =
                            0.5 * e.dq[j] * (e.s_b[j] * x + e.s_c[j] + e.s_v[j] * sd);
                    }
                    if i > 0 {
                        let jp = (i - 1) * nt + k;
                        self.pe[node * nt + k] =
                            0.5 * e.dq[jp] * (e.e_b[j] * x + e.e_c[j] + e.e_v[j] * sd);
                    }
                }
            }
        }
    }

    /// The forward Bellman sweep: least cost from the start to every node. `None` when the end
    /// node is reached, else the first gridpoint no node of which can be reached.
    #[allow(clippy::needless_range_loop)] // node indices are stored as predecessors
    pub fn sweep(&mut self, t: &Tables, w: Weights) -> Option<usize> {
        let n = t.n;
        let nn = self.sd.len();
        self.d.clear();
        self.d.resize(nn, Real::INFINITY);
        self.pred.clear();
        self.pred.resize(nn, u32::MAX);
        if self.us_lo[0] > self.us_hi[0] {
            return Some(0);
        }
        self.d[0] = 0.0;
        let with_energy = w.energy > 0.0 && self.nt > 0;
        let nt = self.nt;
        for i in 0..n {
            let two_d = 2.0 * t.delta[i];
            let inv = 1.0 / two_d;
            let (a0, b0, b1) = (self.off[i], self.off[i + 1], self.off[i + 2]);
            let (d_a, d_b) = self.d.split_at_mut(b0);
            let d_b = &mut d_b[..b1 - b0];
            let pred_b = &mut self.pred[b0..b1];
            let xb = &self.x[b0..b1];
            let sdb = &self.sd[b0..b1];
            let ue_lo = &self.ue_lo[b0..b1];
            let ue_hi = &self.ue_hi[b0..b1];
            let acoef = if with_energy {
                &self.acoef[i * nt..(i + 1) * nt]
            } else {
                &[][..]
            };
            for a in a0..b0 {
                let da = d_a[a];
                let (lo, hi) = (self.us_lo[a], self.us_hi[a]);
                if !da.is_finite() || lo > hi {
                    continue;
                }
                let (xa, sa) = (self.x[a], self.sd[a]);
                let x_lo = xa + two_d * lo;
                let x_hi = xa + two_d * hi;
                let pad = 1e-12 * (x_lo.abs().max(x_hi.abs()));
                let first = xb.partition_point(|&x| x < x_lo - pad);
                let last = xb.partition_point(|&x| x <= x_hi + pad).max(first);
                let r = first..last;
                let (xs, ss) = (&xb[r.clone()], &sdb[r.clone()]);
                let (elo, ehi) = (&ue_lo[r.clone()], &ue_hi[r.clone()]);
                let (ds, preds) = (&mut d_b[r.clone()], &mut pred_b[r]);
                let len = xs.len();
                let (ss, elo, ehi, ds, preds) = (
                    &ss[..len],
                    &elo[..len],
                    &ehi[..len],
                    &mut ds[..len],
                    &mut preds[..len],
                );
                let a_u = a as u32;
                if !with_energy {
                    // Branch-free: every target is tested, the better ones are taken.
                    let tw = w.time * two_d;
                    for k in 0..len {
                        let v = sa + ss[k];
                        let u = (xs[k] - xa) * inv;
                        let ok = (v > 0.0) & (u >= lo) & (u <= hi) & (u >= elo[k]) & (u <= ehi[k]);
                        let cost = da + tw / v;
                        let better = ok & (cost < ds[k]);
                        ds[k] = if better { cost } else { ds[k] };
                        preds[k] = if better { a_u } else { preds[k] };
                    }
                    continue;
                }
                let ps = &self.ps[a * nt..(a + 1) * nt];
                for k in 0..len {
                    let v = sa + ss[k];
                    if v <= 0.0 {
                        continue; // no stage with zero speed at both ends
                    }
                    let u = (xs[k] - xa) * inv;
                    if u < lo || u > hi || u < elo[k] || u > ehi[k] {
                        continue;
                    }
                    let node = b0 + first + k;
                    let pe = &self.pe[node * nt..(node + 1) * nt];
                    let mut e = 0.0;
                    for j in 0..nt {
                        let work = acoef[j] * u + ps[j] + pe[j];
                        e += if w.positive {
                            work.max(0.0)
                        } else {
                            work.abs()
                        };
                    }
                    let cost = da + w.time * two_d / v + w.energy * e;
                    if cost < ds[k] {
                        ds[k] = cost;
                        preds[k] = a_u;
                    }
                }
            }
            if !d_b.iter().any(|d| d.is_finite()) {
                return Some(i + 1);
            }
        }
        None
    }

    /// Path speeds of the least-cost level sequence (length N + 1), after a successful sweep.
    pub fn trace(&self, n: usize) -> Vec<Real> {
        let mut out = vec![0.0; n + 1];
        let mut node = self.off[n];
        for i in (0..=n).rev() {
            out[i] = self.sd[node];
            if i > 0 {
                node = self.pred[node] as usize;
            }
        }
        out
    }

    /// Least cost of the end node after a successful sweep.
    pub fn end_cost(&self, n: usize) -> Real {
        self.d[self.off[n]]
    }

    /// After a sweep blocked at gridpoint `g` (>= 1): the row that keeps the nearest transition
    /// of stage `g - 1` from being feasible.
    pub fn culprit(&self, t: &Tables, g: usize) -> Option<RowId> {
        let i = g - 1;
        let two_d = 2.0 * t.delta[i];
        let mut best: Option<(Real, usize, usize, usize)> = None;
        for a in self.off[i]..self.off[i + 1] {
            if !self.d[a].is_finite() || self.us_lo[a] > self.us_hi[a] {
                continue;
            }
            for b in self.off[g]..self.off[g + 1] {
                if self.sd[a] + self.sd[b] <= 0.0 {
                    continue;
                }
                let u = (self.x[b] - self.x[a]) / two_d;
                let scale = u.abs().max(1.0);
                let v = [
                    u - self.us_hi[a],
                    self.us_lo[a] - u,
                    u - self.ue_hi[b],
                    self.ue_lo[b] - u,
                ];
                let (which, worst) =
                    v.iter()
                        .enumerate()
                        .fold(
                            (0, Real::NEG_INFINITY),
                            |m, (k, &e)| {
                                if e > m.1 { (k, e) } else { m }
                            },
                        );
                let worst = worst / scale;
                if best.is_none_or(|bst| worst < bst.0) {
                    best = Some((worst, a, b, which));
                }
            }
        }
        let (_, a, b, which) = best?;
        let named = |r: Result<UBounds, Inadmissible>, hi: bool| match r {
            Ok(u) => {
                if hi {
                    u.hi_row
                } else {
                    u.lo_row
                }
            }
            Err(Inadmissible::Acceleration { lo_row, hi_row }) => lo_row.or(hi_row),
            Err(Inadmissible::Speed { row }) => row,
        };
        match which {
            0 | 1 => named(t.start_rows(i).bounds(self.x[a]), which == 0),
            _ => {
                let xb = self.x[b];
                if !t.in_speed_bounds(g, xb) {
                    return t.rows.x_hi_row[g];
                }
                if g < t.n
                    && let Err(e) = t.start_rows(g).bounds(xb)
                {
                    return named(Err(e), true);
                }
                named(t.end_rows(g).bounds(xb), which == 2)
            }
        }
    }
}
