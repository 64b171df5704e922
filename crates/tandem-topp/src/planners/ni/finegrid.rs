//! The integration grid: every output gridpoint, every path breakpoint inside the domain,
//! the stops of the path, and equal substeps in between (refined around numerical failures).

use super::NiSettings;
use crate::Real;
use crate::error::{Result, ToppError};
use crate::grid::Grid;
use crate::phase::PhaseModel;

/// The integration grid: every output gridpoint, every path breakpoint inside the domain, and
/// equal substeps in between.
pub(crate) struct FineGrid {
    /// Integration points (length M + 1).
    pub s: Vec<Real>,
    /// Index in `s` of each output gridpoint (length N + 1).
    pub out: Vec<usize>,
    /// Whether a point is a path breakpoint (rows from both sides apply).
    pub breakpoint: Vec<bool>,
    /// Whether a point is a path corner (`q'` jumps: `x = 0`).
    pub corner: Vec<bool>,
    /// Whether a point is a stop of the path (`q' = 0` to rounding): its rows are evaluated
    /// with `q' = 0` exactly.
    pub stop: Vec<bool>,
}

/// Refinement of the integration steps around a numerical failure (see
/// [`NiSettings::max_refinements`]).
pub(crate) const REFINE_FACTOR: usize = 8;
/// Nested refinements of one place count at most this many times.
const MAX_NESTED_REFINEMENTS: u32 = 3;

/// A local minimum of `|q'|` below this fraction of its largest value along the path is put
/// into the integration grid.
const NEAR_STOP: Real = 1e-3;
/// ... and below this fraction it is a stop: the rows there are evaluated with `q' = 0`.
const STOP: Real = 1e-8;

/// Local minima of `|q'(s)|` (relative to its largest value) below [`NEAR_STOP`] at the
/// integration points `s`, refined by golden-section search: `(s, |q'|, max |q'|)`. Nothing for
/// a model that does not evaluate stops.
fn near_stops<M: PhaseModel>(model: &mut M, s: &[Real]) -> Vec<(Real, Real)> {
    if model.stop_speed(s[0]).is_none() {
        return Vec::new();
    }
    let mut speed = |t: Real| -> Real { model.stop_speed(t).unwrap_or(Real::NAN) };
    let v: Vec<Real> = s.iter().map(|&t| speed(t)).collect();
    let top = v.iter().cloned().fold(0.0, Real::max);
    let mut out = Vec::new();
    if top.is_nan() || top <= 0.0 {
        return out;
    }
    for k in 1..v.len().saturating_sub(1) {
        if !(v[k] <= v[k - 1] && v[k] < v[k + 1] && v[k] < NEAR_STOP * top) {
            continue;
        }
        const INV_PHI: Real = 0.618_033_988_749_894_8;
        let (mut a, mut b) = (s[k - 1], s[k + 1]);
        let mut c = b - INV_PHI * (b - a);
        let mut d = a + INV_PHI * (b - a);
        let (mut fc, mut fd) = (speed(c), speed(d));
        for _ in 0..STOP_ITERATIONS {
            if fc < fd {
                b = d;
                d = c;
                fd = fc;
                c = b - INV_PHI * (b - a);
                fc = speed(c);
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + INV_PHI * (b - a);
                fd = speed(d);
            }
        }
        let (t, f) = if fc < fd { (c, fc) } else { (d, fd) };
        out.push((t, f / top));
    }
    out
}

/// Golden-section iterations locating a stop of the path between integration points.
const STOP_ITERATIONS: usize = 80;

impl FineGrid {
    /// Builds the integration grid for `grid` (see [`NiSettings`] for the step rule).
    /// `zones`: intervals of `s` where the steps are refined [`REFINE_FACTOR`]-fold, once per
    /// zone that contains a step's midpoint (after a numerical failure there).
    pub fn new<M: PhaseModel>(
        model: &mut M,
        grid: &Grid,
        settings: &NiSettings,
        zones: &[(Real, Real)],
    ) -> Result<Self> {
        let pts = grid.points();
        let n = grid.stages();
        let (a, b) = grid.domain();
        let (pa, pb) = model.domain();
        let tol = 1e-12 * (b - a);
        if a < pa - tol || b > pb + tol {
            return Err(ToppError::Grid(format!(
                "the grid [{a}, {b}] leaves the path's domain [{pa}, {pb}]"
            )));
        }
        let hmax = settings.max_step * (b - a);
        let bps: Vec<Real> = model
            .breakpoints()
            .into_iter()
            .filter(|&s| s > a + tol && s < b - tol)
            .collect();
        let mut s = Vec::with_capacity(n + 1);
        let mut out = Vec::with_capacity(n + 1);
        s.push(a);
        out.push(0);
        let mut j = 0;
        let mut knots = Vec::new();
        for i in 0..n {
            let (g0, g1) = (pts[i], pts[i + 1]);
            knots.clear();
            knots.push(g0);
            while j < bps.len() && bps[j] < g1 - tol {
                if bps[j] > g0 + tol {
                    knots.push(bps[j]);
                }
                j += 1;
            }
            knots.push(g1);
            let stage_steps = ((g1 - g0) / hmax).ceil().max(settings.min_substeps as Real);
            let hs = (g1 - g0) / stage_steps;
            for w in knots.windows(2) {
                let steps = ((w[1] - w[0]) / hs - 1e-9).ceil().max(1.0) as usize;
                for q in 1..steps {
                    s.push(w[0] + (w[1] - w[0]) * q as Real / steps as Real);
                }
                s.push(w[1]);
            }
            out.push(s.len() - 1);
            if s.len() > settings.max_steps + 1 {
                return Err(ToppError::Unsupported(format!(
                    "NI would need more than NiSettings::max_steps = {} integration steps on this grid; raise max_steps or max_step",
                    settings.max_steps
                )));
            }
        }
        if !zones.is_empty() {
            let mut refined = Vec::with_capacity(s.len());
            refined.push(s[0]);
            for w in s.windows(2) {
                let mid = 0.5 * (w[0] + w[1]);
                let c = zones.iter().filter(|z| mid >= z.0 && mid <= z.1).count() as u32;
                let pieces = REFINE_FACTOR.pow(c.min(MAX_NESTED_REFINEMENTS));
                for q in 1..pieces {
                    refined.push(w[0] + (w[1] - w[0]) * q as Real / pieces as Real);
                }
                refined.push(w[1]);
                if refined.len() > settings.max_steps + 1 {
                    return Err(ToppError::Unsupported(format!(
                        "NI would need more than NiSettings::max_steps = {} integration steps on this grid; raise max_steps or max_step",
                        settings.max_steps
                    )));
                }
            }
            let mut j = 0;
            for o in out.iter_mut() {
                while refined[j] < s[*o] {
                    j += 1;
                }
                *o = j;
            }
            s = refined;
        }
        // Stops of the path (q' = 0: every row is singular there at once) become integration
        // points, so that the passes see the bound x <= x* that holds only at the stop itself.
        let stops = near_stops(model, &s);
        let mut stop_points = Vec::new();
        for &(t, rel) in &stops {
            let k = s.partition_point(|&p| p < t);
            if k == 0 || k >= s.len() {
                continue;
            }
            let gap = 1e-9 * (s[k] - s[k - 1]);
            if t - s[k - 1] > gap && s[k] - t > gap {
                s.insert(k, t);
                out.iter_mut().filter(|o| **o >= k).for_each(|o| *o += 1);
            }
            let k = s.partition_point(|&p| p < t - 1e-9 * (b - a));
            if rel <= STOP {
                stop_points.push(k);
            }
        }
        let m = s.len();
        let mut breakpoint = vec![false; m];
        let mut corner = vec![false; m];
        let mut stop = vec![false; m];
        for k in stop_points {
            if k > 0 && k + 1 < m {
                stop[k] = true;
            }
        }
        for &bp in &bps {
            let k = s.partition_point(|&p| p < bp - tol);
            if k == 0 || k >= m - 1 || (s[k] - bp).abs() > tol {
                continue;
            }
            breakpoint[k] = true;
            corner[k] = model.is_corner(s[k]);
        }
        Ok(Self {
            s,
            out,
            breakpoint,
            corner,
            stop,
        })
    }

    /// Number of integration steps M.
    pub fn steps(&self) -> usize {
        self.s.len() - 1
    }

    /// The output gridpoint at integration point `k`, if it is one.
    pub fn gridpoint(&self, k: usize) -> Option<usize> {
        self.out.binary_search(&k).ok()
    }
}
