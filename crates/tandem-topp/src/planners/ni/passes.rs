//! The backward pass (controllable sets as unions of intervals) and the forward pass (the
//! greedy maximal profile).

use super::field::{Step, explicit_reach, rk4};
use super::finegrid::FineGrid;
use super::sets::{Edge, Interval, SetWork, TOUCH_TOLERANCE, TopSig, intersect, normalize};
use super::switches::{mvc_reads, switch_points};
use super::{ArcKind, NiSettings, NiStats};
use crate::Real;
use crate::error::{Result, ToppError};
use crate::phase::{BoundSide as Side, PhaseModel, PhasePoint};
use crate::profile::{Binding, Infeasibility, SwitchPoint};
use crate::rows::RowId;

/// The controllable sets of the backward pass: at each integration point, the `x` from which
/// the end condition can be reached within the limits (sorted disjoint intervals).
pub(crate) struct Controllable {
    flat: Vec<Interval>,
    /// `offs[j]..offs[j + 1]`: the set of point `M - j`.
    offs: Vec<usize>,
    /// Top of the admissible set (the maximum velocity curve) at each point; NaN where empty;
    /// a lower bound where `mvc_exact` is `false`.
    pub mvc: Vec<Real>,
    /// Per point: whether `mvc` is the top of `A(s)` (else the model left it unsearched, see
    /// [`PhasePoint::admissible_below`]).
    pub mvc_exact: Vec<bool>,
    /// Per step: how the backward pass moved the top edge of the highest controllable
    /// interval (the forward pass uses the matching scheme when RK4 is stiff).
    pub schemes: Vec<Scheme>,
    /// Per step: the largest `x` at the step's end that can come through a dip of the maximum
    /// velocity curve inside the step (infinite where there is none).
    pub fwd_cap: Vec<Real>,
}

impl Controllable {
    fn set(&self, k: usize) -> &[Interval] {
        let j = self.mvc.len() - 1 - k;
        &self.flat[self.offs[j]..self.offs[j + 1]]
    }
}

/// The result of the forward pass on the integration grid.
pub(crate) struct Forward {
    pub x: Vec<Real>,
    pub arcs: Vec<ArcKind>,
    pub binding: Vec<Binding>,
    pub switch_points: Vec<SwitchPoint>,
}

/// A pass that found no solution: where and why, and whether the integration grid should be
/// refined there and the solve repeated (a failure that may be numerical).
pub(crate) struct Failure {
    pub infeasibility: Infeasibility,
    pub refine_at: Option<Real>,
}

/// The two passes with their buffers.
pub(crate) struct Solver<M: PhaseModel> {
    model: M,
    pub fg: FineGrid,
    settings: NiSettings,
    w: SetWork,
    pub stats: NiStats,
    p_start: M::Point,
    p_mid: M::Point,
    p_end: M::Point,
    p_left: M::Point,
    p_probe: M::Point,
    a_probe: Vec<Interval>,
    /// Buffers of `substepped` (taken while it runs).
    p_sub: Option<[M::Point; 3]>,
    a_set: Vec<Interval>,
    a_left: Vec<Interval>,
    a_tmp: Vec<Interval>,
    mapped: Vec<Interval>,
    tmp: Vec<Interval>,
}

fn top_of(set: &[Interval]) -> Real {
    set.last().map_or(Real::NAN, |iv| iv.hi)
}

/// How high the admissible set at a point is needed when `mapped` is the image of the next
/// controllable set: up to its top (infinite when it is empty or unbounded). Where a model then
/// leaves the top unsearched, the forward pass searches it if the profile comes near it.
fn search_cap(mapped: &[Interval]) -> Real {
    let top = top_of(mapped);
    if top.is_finite() { top } else { Real::INFINITY }
}

/// The admissible set at an integration point, as [`Solver::admissible_at`] found it.
struct AdmissibleAt {
    /// The limit that empties the set, if it is empty.
    culprit: Option<RowId>,
    /// What gives the top of the set of the rows from the right.
    sig_right: TopSig,
    /// What gives the top of the set of the rows from the left (at breakpoints; else as
    /// `sig_right`).
    sig_left: TopSig,
    /// Whether the top of the set is the top of `A(s)` (else a lower bound of it).
    exact: bool,
    /// The same for the set of the left rows alone (at breakpoints; else as `exact`).
    exact_left: bool,
}

impl<M: PhaseModel> Solver<M> {
    pub fn new(model: M, fg: FineGrid, settings: &NiSettings) -> Self {
        let pt = || model.new_point();
        Self {
            p_start: pt(),
            p_mid: pt(),
            p_end: pt(),
            p_left: pt(),
            p_probe: pt(),
            p_sub: Some([pt(), pt(), pt()]),
            model,
            fg,
            settings: *settings,
            w: SetWork::default(),
            stats: NiStats::default(),
            a_probe: Vec::new(),
            a_set: Vec::new(),
            a_left: Vec::new(),
            a_tmp: Vec::new(),
            mapped: Vec::new(),
            tmp: Vec::new(),
        }
    }

    /// The model (to take back after the passes).
    pub fn into_model(self) -> M {
        self.model
    }

    /// Limits at integration point `k` (with `q' = 0` at stops of the path).
    fn eval_point_k(&mut self, k: usize, which: Which) -> Result<()> {
        let s = self.fg.s[k];
        if !self.fg.stop[k] {
            return self.eval(s, which);
        }
        self.stats.evaluations += 1;
        let out = match which {
            Which::Start => &mut self.p_start,
            Which::Left => &mut self.p_left,
            Which::Mid => &mut self.p_mid,
            Which::End | Which::EndLeft => &mut self.p_end,
        };
        self.model.eval_stop(s, out)
    }

    fn eval(&mut self, s: Real, which: Which) -> Result<()> {
        self.stats.evaluations += 1;
        match which {
            Which::Start => self.model.eval_point(s, &mut self.p_start),
            Which::Mid => self.model.eval_point(s, &mut self.p_mid),
            Which::End => self.model.eval_point(s, &mut self.p_end),
            Which::EndLeft => self.model.eval_point_left(s, &mut self.p_end),
            Which::Left => self.model.eval_point_left(s, &mut self.p_left),
        }
    }

    fn infeasible(&self, k: usize, constraint: Option<RowId>, message: String) -> Infeasibility {
        Infeasibility {
            s: self.fg.s[k],
            gridpoint: self.fg.gridpoint(k),
            constraint: constraint.map(|id| self.model.limit_name(id)),
            message,
            cause: None,
        }
    }

    /// The admissible set at integration point `k` into `self.a_set`, with `p_start` holding
    /// the rows from the right at `s_k` (and the left rows evaluated into `p_left` at
    /// breakpoints), needed up to `cap` (see [`PhasePoint::admissible_below`]; infinite: all of
    /// it). Returns the culprit row when the set is empty, what gives the top of the set from
    /// the right and from the left (see [`TopSig`]), and whether the set's top is the top of
    /// `A(s_k)` (else a lower bound of it, at least `cap`).
    fn admissible_at(&mut self, k: usize, cap: Real) -> Result<AdmissibleAt> {
        let (sig_right, mut exact) =
            self.p_start
                .admissible_below(cap, &mut self.w, &mut self.a_set)?;
        let mut sig_left = sig_right;
        let mut exact_set_left = exact;
        let mut culprit = None;
        if self.a_set.is_empty() {
            culprit = self.p_start.inadmissible_culprit();
        }
        if self.fg.breakpoint[k] {
            self.eval(self.fg.s[k], Which::Left)?;
            let (sig, exact_left) =
                self.p_left
                    .admissible_below(cap, &mut self.w, &mut self.a_left)?;
            sig_left = sig;
            exact_set_left = exact_left;
            exact &= exact_left;
            if self.a_left.is_empty() && culprit.is_none() {
                culprit = self.p_left.inadmissible_culprit();
            }
            intersect(&self.a_set, &self.a_left, &mut self.a_tmp);
            std::mem::swap(&mut self.a_set, &mut self.a_tmp);
        }
        if self.fg.corner[k] {
            let rest = self.a_set.first().is_some_and(|iv| iv.lo <= 0.0);
            self.a_set.clear();
            exact = true;
            if rest {
                self.a_set.push(Interval {
                    lo: 0.0,
                    hi: 0.0,
                    edge: Edge::Corner,
                });
            }
        }
        Ok(AdmissibleAt {
            culprit,
            sig_right,
            sig_left,
            exact,
            exact_left: exact_set_left,
        })
    }

    /// The top of the admissible set at integration point `k` (the maximum velocity curve,
    /// searched in full), with `p_start` holding the rows from the right at `s_k`.
    fn exact_top(&mut self, k: usize) -> Result<Real> {
        self.admissible_at(k, Real::INFINITY)?;
        Ok(top_of(&self.a_set))
    }

    /// Top of the admissible set at `s` (inside a path segment), NaN where it is empty.
    fn top_at(&mut self, s: Real) -> Result<Real> {
        self.stats.evaluations += 1;
        self.model.eval_point(s, &mut self.p_probe)?;
        self.p_probe.admissible(&mut self.w, &mut self.a_probe)?;
        Ok(top_of(&self.a_probe))
    }

    /// The lowest point `(s_c, x_c)` of the maximum velocity curve strictly inside the step
    /// `[s0, s1]`, when it lies below both ends (a kink of the curve, such as the V of a
    /// dynamic singularity, between two integration points): golden-section search.
    fn dip(&mut self, s0: Real, s1: Real, top0: Real, top1: Real) -> Result<Option<(Real, Real)>> {
        const INV_PHI: Real = 0.618_033_988_749_894_8;
        self.stats.kink_searches += 1;
        let (mut a, mut b) = (s0, s1);
        let mut c = b - INV_PHI * (b - a);
        let mut d = a + INV_PHI * (b - a);
        let key = |v: Real| if v.is_nan() { Real::NEG_INFINITY } else { v };
        let mut fc = key(self.top_at(c)?);
        let mut fd = key(self.top_at(d)?);
        let mut best = if fc < fd { (c, fc) } else { (d, fd) };
        for _ in 0..DIP_ITERATIONS {
            if fc < fd {
                b = d;
                d = c;
                fd = fc;
                c = b - INV_PHI * (b - a);
                fc = key(self.top_at(c)?);
                if fc < best.1 {
                    best = (c, fc);
                }
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + INV_PHI * (b - a);
                fd = key(self.top_at(d)?);
                if fd < best.1 {
                    best = (d, fd);
                }
            }
        }
        let ends = top0.min(top1);
        if best.1.is_finite() && best.1 < ends * (1.0 - 1e-12) && best.1 >= 0.0 {
            Ok(Some(best))
        } else {
            Ok(None)
        }
    }

    /// RK4 of `side`'s field over `NEAR_REST_SUBSTEPS` equal substeps of the step `[s0, s0 + h]`,
    /// forwards from `x` at `s0` or backwards from `x` at `s0 + h`. For speed-dependent rows
    /// near rest, where `sqrt(x)` in the rows makes the field rough and RK4 loses its order.
    /// The first substep from rest is a first-order step (it is short); `None` when a later
    /// substep is stiff.
    fn substepped(
        &mut self,
        s0: Real,
        h: Real,
        x: Real,
        side: Side,
        backward: bool,
    ) -> Result<Option<Real>> {
        let n = NEAR_REST_SUBSTEPS;
        let limit = self.settings.stiffness_limit;
        let Some([mut a, mut m, mut b]) = self.p_sub.take() else {
            return Err(ToppError::Unsupported(
                "NI's substep buffers are in use (internal error)".into(),
            ));
        };
        a.clone_from(if backward { &self.p_end } else { &self.p_start });
        let hs = h / n as Real;
        let dh = if backward { -hs } else { hs };
        let origin = if backward { s0 + h } else { s0 };
        let mut v = x;
        let mut result = Some(());
        for j in 0..n {
            let t0 = origin + dh * j as Real;
            self.stats.evaluations += 2;
            self.model.eval_point(t0 + 0.5 * dh, &mut m)?;
            if j + 1 == n {
                b.clone_from(if backward { &self.p_start } else { &self.p_end });
            } else {
                self.model.eval_point(t0 + dh, &mut b)?;
            }
            // The substep touching rest (x at its larger-s end below `AT_REST` times its
            // change) is first order with the field at that end, decided on the same value in
            // both passes, so that they invert each other exactly there: backwards
            // x_a = x_b - 2 d f(b, x_b), forwards x_b - 2 d f(b, x_b) = x_a.
            let late_rows = if backward { &a } else { &b };
            let first_order = if backward {
                let f = late_rows.bound(v, side).0;
                (f.is_finite() && v < AT_REST * 2.0 * hs * f.abs()).then_some(v + 2.0 * dh * f)
            } else {
                implicit_at_end(late_rows, v, hs, side).filter(|&w| {
                    let f = late_rows.bound(w, side).0;
                    f.is_finite() && w < AT_REST * 2.0 * hs * f.abs()
                })
            };
            if let Some(w) = first_order {
                v = w;
            } else {
                match rk4(&a, &m, &b, v, dh, side, limit) {
                    Step::Value(w) => v = w,
                    Step::Stiff => {
                        let w = if backward {
                            let f = a.bound(v, side).0;
                            f.is_finite().then_some(v + 2.0 * dh * f)
                        } else {
                            implicit_at_end(&b, v, hs, side)
                        };
                        match w {
                            Some(w) => v = w,
                            None => {
                                result = None;
                                break;
                            }
                        }
                    }
                }
            }
            std::mem::swap(&mut a, &mut b);
        }
        self.p_sub = Some([a, m, b]);
        Ok(result.map(|()| v))
    }

    /// Whether a step from `x` (rows `p` at its start) is near rest for speed-dependent rows:
    /// `x` below [`NEAR_REST`] times the step's change `2 h |f|`.
    fn near_rest(p: &M::Point, x: Real, side: Side, h: Real) -> bool {
        p.is_speed_dependent() && {
            let f = p.bound(x, side).0;
            f.is_finite() && x < NEAR_REST * 2.0 * h * f.abs()
        }
    }

    /// One edge of a controllable interval moved back over the step `[s_k, s_k + h]` (rows in
    /// `p_start`, `p_mid`, `p_end`): an upper edge (`side` = `Lower`, along `alpha`) or a lower
    /// edge (`Upper`, along `beta`). RK4 where it is not stiff; else, where the field contracts
    /// forwards (`d f/dx < 0` at the step's end) the explicit step from the end, which is
    /// stable there, and where it expands the implicit (collocation) step at the start, RA's
    /// stage bound, which is stable there.
    fn back_edge(&mut self, value: Real, side: Side, h: Real) -> Result<(Real, Scheme)> {
        if !value.is_finite() {
            return Ok((value, Scheme::Rk4));
        }
        let limit = self.settings.stiffness_limit;
        if side == Side::Lower
            && Self::near_rest(&self.p_end, value, side, h)
            && let Some(v) = self.substepped(self.p_start.s(), h, value, side, true)?
        {
            self.stats.substepped += 1;
            return Ok((v, Scheme::Substeps));
        }
        if let Step::Value(v) = rk4(
            &self.p_end,
            &self.p_mid,
            &self.p_start,
            value,
            -h,
            side,
            limit,
        ) {
            return Ok((v, Scheme::Rk4));
        }
        if self.p_end.slope(value, side).is_some_and(|nu| nu < 0.0) {
            let (f, _) = self.p_end.bound(value, side);
            return Ok((value - 2.0 * h * f, Scheme::End));
        }
        let target = match side {
            Side::Lower => Interval {
                lo: Real::NEG_INFINITY,
                hi: value,
                edge: Edge::Flow,
            },
            Side::Upper => Interval {
                lo: value,
                hi: Real::INFINITY,
                edge: Edge::Flow,
            },
        };
        self.tmp.clear();
        self.p_start
            .implicit_step(h, &target, &mut self.w, &mut self.tmp)?;
        let v = match side {
            Side::Lower => self.tmp.last().map_or(Real::NEG_INFINITY, |iv| iv.hi),
            Side::Upper => self.tmp.first().map_or(Real::INFINITY, |iv| iv.lo),
        };
        Ok((v, Scheme::Start))
    }

    /// One side of the forward step's reachable interval from `x` over `[s_k, s_k + h]`: RK4
    /// where it is not stiff, else the first-order step matching `scheme` (explicit from the
    /// start, or implicit at the end: `x' - 2 h f(s_k + h, x') = x`).
    fn forward_side(&mut self, x: Real, side: Side, h: Real, scheme: Scheme) -> Result<Real> {
        let limit = self.settings.stiffness_limit;
        let near = match scheme {
            Scheme::Substeps => true,
            Scheme::Rk4 => Self::near_rest(&self.p_start, x, side, h),
            _ => false,
        };
        if near && let Some(v) = self.substepped(self.p_start.s(), h, x, side, false)? {
            self.stats.substepped += 1;
            return Ok(v);
        }
        if matches!(scheme, Scheme::Rk4 | Scheme::Substeps)
            && let Step::Value(v) = rk4(&self.p_start, &self.p_mid, &self.p_end, x, h, side, limit)
        {
            return Ok(v);
        }
        self.stats.implicit_steps_forward += 1;
        let at_end = match scheme {
            Scheme::End => true,
            Scheme::Start => false,
            Scheme::Rk4 | Scheme::Substeps => self.p_end.slope(x, side).is_some_and(|nu| nu < 0.0),
        };
        let explicit = x + 2.0 * h * self.p_start.bound(x, side).0;
        if !at_end {
            return Ok(explicit);
        }
        let target = Interval {
            lo: x,
            hi: x,
            edge: Edge::Flow,
        };
        self.tmp.clear();
        self.p_end
            .implicit_step(-h, &target, &mut self.w, &mut self.tmp)?;
        Ok(match (side, self.tmp.first(), self.tmp.last()) {
            (Side::Lower, Some(first), _) => first.lo,
            (Side::Upper, _, Some(last)) => last.hi,
            _ => explicit,
        })
    }

    /// The backward pass: controllable sets from the end condition back to the start.
    pub fn backward(&mut self) -> Result<std::result::Result<Controllable, Failure>> {
        let m = self.fg.steps();
        let mut flat = Vec::with_capacity(m + 1);
        let mut offs = Vec::with_capacity(m + 2);
        let mut mvc = vec![Real::NAN; m + 1];
        let mut mvc_exact = vec![true; m + 1];
        let mut schemes = vec![Scheme::Rk4; m];
        // The end point: x_end must be admissible there.
        let s_end = self.fg.s[m];
        self.eval(s_end, Which::Start)?;
        let sd_end = self.model.boundary_speeds().1;
        let x_end = sd_end * sd_end;
        let fits_end = |set: &[Interval]| {
            set.iter().any(|iv| {
                let tol = 1e-9 * iv.hi.abs().max(1.0);
                x_end >= iv.lo - tol && x_end <= iv.hi + tol
            })
        };
        // The set up to x_end first: where it holds x_end, so does A(s) (the tolerance grows
        // with the top); else A(s) in full, for the test and the message. At a breakpoint the
        // first step's kink test reads the top of both sides' set: that too is then searched.
        let mut at = self.admissible_at(m, x_end)?;
        let mut fits = fits_end(&self.a_set);
        if !at.exact && (!fits || self.fg.breakpoint[m]) {
            at = self.admissible_at(m, Real::INFINITY)?;
            fits = fits_end(&self.a_set);
        }
        let AdmissibleAt {
            culprit,
            sig_left: sig_end,
            exact: exact_end,
            ..
        } = at;
        mvc[m] = top_of(&self.a_set);
        mvc_exact[m] = exact_end;
        if !fits {
            let message = if self.a_set.is_empty() {
                let c = culprit.map(|id| self.model.limit_name(id));
                format!(
                    "the end speed sd_end = {} is not admissible at the end of the path s = {s_end}: no path speed is admissible there{}",
                    sd_end,
                    c.as_ref()
                        .map(|c| format!(" (binding: {c})"))
                        .unwrap_or_default()
                )
            } else {
                format!(
                    "the end speed sd_end = {} is not admissible at the end of the path s = {s_end} (admissible sdot there: {})",
                    sd_end,
                    self.a_set
                        .iter()
                        .map(|iv| format!(
                            "[{:.6}, {:.6}]",
                            iv.lo.max(0.0).sqrt(),
                            iv.hi.max(0.0).sqrt()
                        ))
                        .collect::<Vec<_>>()
                        .join(" ")
                )
            };
            let constraint = culprit.or(self.p_start.x_hi_row());
            return Ok(Err(Failure {
                infeasibility: self.infeasible(m, constraint, message),
                refine_at: None,
            }));
        }
        offs.push(0);
        flat.push(Interval {
            lo: x_end,
            hi: x_end,
            edge: Edge::End,
        });
        offs.push(1);
        let mut cur: Vec<Interval> = vec![flat[0]];
        let mut next: Vec<Interval> = Vec::new();
        // After the end point's evaluation, p_start holds its rows (from the left at s_M,
        // which is what `eval_point` returns at the domain end).
        let mut fwd_cap = vec![Real::INFINITY; m];
        let mut sig_next = sig_end;
        let mut top_next = mvc[m];
        let mut exact_next = exact_end;
        for k in (0..m).rev() {
            let (s0, s1) = (self.fg.s[k], self.fg.s[k + 1]);
            let h = s1 - s0;
            if self.fg.breakpoint[k + 1] {
                std::mem::swap(&mut self.p_end, &mut self.p_left);
            } else {
                std::mem::swap(&mut self.p_end, &mut self.p_start);
            }
            self.eval(s0 + 0.5 * h, Which::Mid)?;
            self.eval_point_k(k, Which::Start)?;
            self.mapped.clear();
            // The upper edges follow RK4 of alpha and the lower edges RK4 of beta; an edge whose
            // step is stiff takes the first-order step that is stable there (see `back_edge`).
            let mut imp = false;
            let mut top_scheme = Scheme::Rk4;
            for (idx, iv) in cur.iter().enumerate() {
                let (u, su) = self.back_edge(iv.hi, Side::Lower, h)?;
                let (l, sl) = self.back_edge(iv.lo, Side::Upper, h)?;
                if matches!(su, Scheme::Start | Scheme::End)
                    || matches!(sl, Scheme::Start | Scheme::End)
                {
                    self.stats.implicit_edges_backward += 1;
                }
                if idx + 1 == cur.len() {
                    top_scheme = su;
                }
                imp |= matches!(su, Scheme::Start | Scheme::End);
                if l <= u + TOUCH_TOLERANCE * (1.0 + u.abs()) {
                    self.mapped.push(Interval {
                        lo: l.min(u),
                        hi: u,
                        edge: Edge::Flow,
                    });
                } else {
                    // The two edges' schemes disagree: RA's stage set of the whole interval.
                    self.tmp.clear();
                    self.p_start
                        .implicit_step(h, iv, &mut self.w, &mut self.tmp)?;
                    self.mapped.extend_from_slice(&self.tmp);
                }
            }
            if imp {
                self.stats.implicit_steps_backward += 1;
            }
            schemes[k] = top_scheme;
            normalize(&mut self.mapped, &mut self.tmp);
            // The admissible set, needed only as high as the image of the next set reaches.
            let AdmissibleAt {
                culprit,
                sig_right: sig_start,
                sig_left,
                mut exact,
                mut exact_left,
            } = self.admissible_at(k, search_cap(&self.mapped))?;
            let mut top_start = top_of(&self.a_set);
            // A kink of the maximum velocity curve inside the step: nothing may pass above its
            // lowest point, in either pass.
            let kink = sig_start != sig_next
                && sig_start != TopSig::None
                && sig_next != TopSig::None
                && !self.fg.corner[k]
                && !self.fg.corner[k + 1];
            if kink && !exact {
                top_start = self.exact_top(k)?;
                (exact, exact_left) = (true, true);
            }
            if kink && !exact_next {
                // The next point's own rows are in `p_end` (its left rows at a breakpoint).
                self.p_end.admissible(&mut self.w, &mut self.a_probe)?;
                top_next = top_of(&self.a_probe);
            }
            if kink
                && top_start.is_finite()
                && top_next.is_finite()
                && let Some((sc, xc)) = self.dip(s0, s1, top_start, top_next)?
            {
                let target = Interval {
                    lo: 0.0,
                    hi: xc,
                    edge: Edge::Flow,
                };
                self.tmp.clear();
                self.p_start
                    .implicit_step(sc - s0, &target, &mut self.w, &mut self.tmp)?;
                if let Some(cut) = self.tmp.last().map(|iv| iv.hi) {
                    for iv in self.mapped.iter_mut() {
                        iv.hi = iv.hi.min(cut);
                    }
                    self.mapped.retain(|iv| iv.hi >= iv.lo);
                }
                self.tmp.clear();
                self.p_end
                    .implicit_step(-(s1 - sc), &target, &mut self.w, &mut self.tmp)?;
                if let Some(cap) = self.tmp.last().map(|iv| iv.hi) {
                    fwd_cap[k] = cap;
                }
            }
            sig_next = sig_left;
            (top_next, exact_next) = if self.fg.breakpoint[k] {
                (top_of(&self.a_left), exact_left)
            } else {
                (top_start, exact)
            };
            mvc[k] = top_of(&self.a_set);
            mvc_exact[k] = exact;
            intersect(&self.mapped, &self.a_set, &mut next);
            if next.is_empty() {
                // An empty admissible set is exact; an empty image of the next set may be the
                // integrator's (a singular point inside the step): refine and retry.
                let refine_at = (!self.a_set.is_empty()).then_some(s0);
                return Ok(Err(Failure {
                    infeasibility: self.backward_failure(k, culprit),
                    refine_at,
                }));
            }
            if next.len() > self.settings.max_intervals {
                let drop = next.len() - self.settings.max_intervals;
                next.drain(..drop);
                self.stats.dropped_intervals += drop;
            }
            self.stats.max_intervals = self.stats.max_intervals.max(next.len());
            flat.extend_from_slice(&next);
            offs.push(flat.len());
            std::mem::swap(&mut cur, &mut next);
        }
        Ok(Ok(Controllable {
            flat,
            offs,
            mvc,
            mvc_exact,
            schemes,
            fwd_cap,
        }))
    }

    /// Why the controllable set at point `k` is empty.
    fn backward_failure(&self, k: usize, culprit: Option<RowId>) -> Infeasibility {
        let s = self.fg.s[k];
        if self.a_set.is_empty() {
            let c = culprit.map(|id| self.model.limit_name(id));
            let message = format!(
                "no path speed is admissible at s = {s:.6}{}: the limits cannot hold there even at rest{}",
                self.fg
                    .gridpoint(k)
                    .map(|g| format!(" (gridpoint {g})"))
                    .unwrap_or_default(),
                c.as_ref()
                    .map(|c| format!("; binding: {c}"))
                    .unwrap_or_default()
            );
            return self.infeasible(k, culprit, message);
        }
        let a_lo = self.a_set[0].lo;
        let a_hi = top_of(&self.a_set);
        let m_hi = top_of(&self.mapped);
        let m_lo = self.mapped.first().map_or(Real::NAN, |iv| iv.lo);
        let (row, what) = if self.mapped.is_empty() || m_hi < a_lo {
            // Every admissible speed is too fast to brake in time.
            let (_, r) = self.p_start.bound(a_lo, Side::Lower);
            (
                r,
                "every admissible path speed here is too fast to be brought to the end within the limits",
            )
        } else if m_lo > a_hi {
            let (_, r) = self.p_start.bound(a_hi, Side::Upper);
            (
                r,
                "the path speed needed to reach the end exceeds what is admissible here",
            )
        } else {
            let (_, r) = self.p_start.bound(a_hi, Side::Lower);
            (
                r,
                "the speeds that reach the end all fall in inadmissible regions here",
            )
        };
        let id = row.map(|r| self.p_start.limit_id(r));
        let c = id.map(|id| self.model.limit_name(id));
        let message = format!(
            "no path speed at s = {s:.6}{} can be brought to the end within the limits: {what}{}",
            self.fg
                .gridpoint(k)
                .map(|g| format!(" (gridpoint {g})"))
                .unwrap_or_default(),
            c.as_ref()
                .map(|c| format!("; binding: {c}"))
                .unwrap_or_default()
        );
        self.infeasible(k, id, message)
    }

    /// The forward pass: from the start speed, the largest controllable `x` reachable at each
    /// step.
    pub fn forward(&mut self, ctl: &Controllable) -> Result<std::result::Result<Forward, Failure>> {
        let m = self.fg.steps();
        let mut x = vec![0.0; m + 1];
        let mut arcs = Vec::with_capacity(m);
        let mut binding = Vec::with_capacity(m);
        let mut lo_rows: Vec<Option<RowId>> = Vec::with_capacity(m);
        let mut hi_rows: Vec<Option<RowId>> = Vec::with_capacity(m);
        let mut sign_changes: Vec<(usize, RowId)> = Vec::new();
        let mut signs: Vec<i8> = Vec::new();
        // Start.
        let sd_start = self.model.boundary_speeds().0;
        let x0 = sd_start * sd_start;
        let c0 = ctl.set(0);
        match nearest(c0, x0) {
            Some((v, d)) if d <= 1e-9 * x0.max(v).max(1.0) => x[0] = v,
            _ => {
                let (lo, hi) = (c0.first().map_or(0.0, |i| i.lo), top_of(c0));
                let message = format!(
                    "the start speed sd_start = {} is outside the controllable range [{:.6}, {:.6}] of path speeds at s = {}",
                    sd_start,
                    lo.max(0.0).sqrt(),
                    hi.max(0.0).sqrt(),
                    self.fg.s[0]
                );
                return Ok(Err(Failure {
                    infeasibility: self.infeasible(0, None, message),
                    refine_at: None,
                }));
            }
        }
        for k in 0..m {
            let (s0, s1) = (self.fg.s[k], self.fg.s[k + 1]);
            let h = s1 - s0;
            if k == 0 || self.fg.breakpoint[k] {
                self.eval_point_k(k, Which::Start)?;
            } else {
                std::mem::swap(&mut self.p_start, &mut self.p_end);
            }
            self.eval(s0 + 0.5 * h, Which::Mid)?;
            if self.fg.breakpoint[k + 1] {
                self.eval_point_k(k + 1, Which::EndLeft)?;
            } else {
                self.eval_point_k(k + 1, Which::End)?;
            }
            // Sign changes of a(s) per row (dynamic singularities), for the classification.
            let nl = self.p_start.limit_count();
            if signs.len() != nl {
                signs = (0..nl).map(|idx| self.p_start.u_sign(idx)).collect();
            } else {
                for (idx, sg) in signs.iter_mut().enumerate() {
                    let now = self.p_start.u_sign(idx);
                    if now != *sg {
                        sign_changes.push((k, self.p_start.limit_id(idx)));
                        *sg = now;
                    }
                }
            }
            let xk = x[k];
            let (e_lo, e_hi, ra, rb) = explicit_reach(&self.p_start, xk, h);
            let e_hi = e_hi.min(ctl.fwd_cap[k]);
            let scheme = ctl.schemes[k];
            let r_lo = self.forward_side(xk, Side::Lower, h, scheme)?;
            let r_hi = self
                .forward_side(xk, Side::Upper, h, Scheme::Rk4)?
                .min(ctl.fwd_cap[k]);
            let (r_lo, r_hi) = (r_lo.min(r_hi), r_lo.max(r_hi));
            let explicit = scheme == Scheme::Start;
            let next = ctl.set(k + 1);
            let mut choice = pick(next, r_lo, r_hi);
            // Leaving the maximum velocity curve on an acceleration arc, RK4's stages run
            // above the curve, where the fields ignore first-order limits: keep the step's
            // chord admissible at its midpoint.
            let mut mvc_k = ctl.mvc[k];
            if !ctl.mvc_exact[k]
                && matches!(choice.kind, Picked::Reach)
                && xk >= mvc_k * (1.0 - 1e-9)
            {
                // Only a lower bound of the top is known, and x is near it: search the top.
                mvc_k = self.exact_top(k)?;
            }
            if matches!(choice.kind, Picked::Reach)
                && mvc_k.is_finite()
                && xk >= mvc_k * (1.0 - 1e-9)
            {
                self.p_mid.admissible(&mut self.w, &mut self.a_probe)?;
                let mid_top = top_of(&self.a_probe);
                if mid_top.is_finite() {
                    let cap = 2.0 * mid_top - xk;
                    if cap < choice.x {
                        self.stats.midpoint_caps += 1;
                        choice = pick(next, r_lo.min(cap), cap.max(r_lo));
                    }
                }
            }
            if choice.gap > 0.0 && !explicit {
                let other = pick(next, e_lo, e_hi);
                if other.gap < choice.gap {
                    choice = other;
                }
            }
            let scale = xk.max(choice.x.abs()).max(1e-12);
            // On the top edge of its controllable interval the profile follows that edge: the
            // backward pass made the next edge the image of this one, so a gap there is the
            // difference between the two passes' integrators, not a missing connection.
            let on_edge = ctl
                .set(k)
                .iter()
                .any(|iv| (iv.hi - xk).abs() <= 1e-9 * scale)
                && matches!(choice.kind, Picked::Edge(_));
            let tolerance = if on_edge {
                EDGE_RECOVERY * self.settings.recovery_tolerance.max(1e-12)
            } else {
                self.settings.recovery_tolerance
            };
            if choice.gap > tolerance * scale {
                let message = format!(
                    "numerical failure of NI's forward pass at s = {s0:.6}: the reachable path speeds miss the controllable set by {:.3e} in sdot^2 (x = {xk:.6e}); try a smaller NiSettings::max_step",
                    choice.gap
                );
                return Ok(Err(Failure {
                    infeasibility: self.infeasible(k, None, message),
                    refine_at: Some(s0),
                }));
            }
            self.stats.max_recovery = self.stats.max_recovery.max(choice.gap / scale);
            if !choice.x.is_finite() {
                return Err(ToppError::Unsupported(format!(
                    "no constraint bounds the path speed at s = {s1}: add a velocity, acceleration or torque limit"
                )));
            }
            x[k + 1] = choice.x;
            let lo_id = ra.map(|r| self.p_start.limit_id(r));
            let hi_id = rb.map(|r| self.p_start.limit_id(r));
            let (arc, bind) = match choice.kind {
                Picked::Reach => (
                    ArcKind::Accel,
                    hi_id.map_or(Binding::None, |id| Binding::Row { id }),
                ),
                Picked::Edge(Edge::Flow) => (
                    ArcKind::Decel,
                    lo_id.map_or(Binding::Controllability, |id| Binding::Row { id }),
                ),
                Picked::Edge(Edge::Velocity(row)) => (
                    ArcKind::VelocityLimit,
                    row.map_or(Binding::Controllability, |id| Binding::Velocity { id }),
                ),
                Picked::Edge(Edge::Boundary) => (
                    ArcKind::Boundary,
                    hi_id
                        .or(lo_id)
                        .map_or(Binding::Controllability, |id| Binding::Row { id }),
                ),
                Picked::Edge(Edge::Corner) => (ArcKind::Corner, Binding::Controllability),
                Picked::Edge(Edge::End) | Picked::Edge(Edge::Unbounded) => {
                    (ArcKind::End, Binding::Controllability)
                }
            };
            arcs.push(arc);
            binding.push(bind);
            lo_rows.push(lo_id);
            hi_rows.push(hi_id);
        }
        // The classification of a switching point on the maximum velocity curve reads the
        // curve around it: search its top where it was left unsearched.
        let mut mvc = ctl.mvc.clone();
        for j in mvc_reads(&self.fg, &arcs) {
            if !ctl.mvc_exact[j] {
                self.eval_point_k(j, Which::Start)?;
                mvc[j] = self.exact_top(j)?;
            }
        }
        let switch_points = switch_points(&self.fg, &arcs, &lo_rows, &hi_rows, &sign_changes, &mvc);
        Ok(Ok(Forward {
            x,
            arcs,
            binding,
            switch_points,
        }))
    }
}

/// How a step of an edge was integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Scheme {
    /// Classical RK4.
    Rk4,
    /// RK4 on substeps (near rest, speed-dependent rows).
    Substeps,
    /// First order, the field taken at the start of the step (RA's collocation).
    Start,
    /// First order, the field taken at the end of the step.
    End,
}

/// Which point buffer to fill.
#[derive(Clone, Copy)]
enum Which {
    Start,
    Mid,
    End,
    EndLeft,
    Left,
}

/// The forward first-order step with the field at its end: the `x_b` with
/// `x_b - 2 d f(p_b, x_b) = x_a` (`d > 0`), by bisection from `[0, 2 x_a + 8 d |f|]` (grown
/// until it holds the root); a value `<= 0` when even `x_b = 0` is too high (the step leaves
/// `x >= 0`), `None` when no root is found.
fn implicit_at_end<P: PhasePoint>(p_b: &P, x_a: Real, d: Real, side: Side) -> Option<Real> {
    let g = |x: Real| x - 2.0 * d * p_b.bound(x, side).0 - x_a;
    let f_a = p_b.bound(x_a, side).0;
    if !f_a.is_finite() {
        return None;
    }
    let (mut lo, mut hi) = (0.0, 2.0 * x_a + 8.0 * d * f_a.abs() + 1e-300);
    let g_lo = g(lo);
    if !g_lo.is_finite() {
        return None;
    }
    if g_lo > 0.0 {
        // Even x_b = 0 is not low enough: the step leaves x >= 0 (the reach ends below 0).
        return Some((x_a + 2.0 * d * f_a).min(0.0));
    }
    let mut grow = 0;
    while g(hi) < 0.0 {
        hi *= 2.0;
        grow += 1;
        if grow > 60 || !hi.is_finite() {
            return None;
        }
    }
    for _ in 0..IMPLICIT_ITERATIONS {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// Bisection steps of [`implicit_at_end`] (the bracket shrinks by `2^-n`).
const IMPLICIT_ITERATIONS: usize = 100;

/// What the forward pass took.
#[derive(Clone, Copy, Debug)]
enum Picked {
    /// The end of the reachable interval (maximum acceleration).
    Reach,
    /// The top of a controllable interval.
    Edge(Edge),
}

struct Choice {
    x: Real,
    kind: Picked,
    /// Distance to the controllable set when the reachable interval misses it (0 otherwise).
    gap: Real,
}

/// The largest point of `set` inside `[r_lo, r_hi]`, or the nearest point with the gap.
fn pick(set: &[Interval], r_lo: Real, r_hi: Real) -> Choice {
    for (idx, iv) in set.iter().enumerate().rev() {
        if iv.lo <= r_hi {
            let (cand, kind) = if r_hi <= iv.hi {
                (r_hi, Picked::Reach)
            } else {
                (iv.hi, Picked::Edge(iv.edge))
            };
            if cand >= r_lo {
                return Choice {
                    x: cand,
                    kind,
                    gap: 0.0,
                };
            }
            let below = Choice {
                x: cand,
                kind,
                gap: r_lo - cand,
            };
            return match set.get(idx + 1) {
                Some(up) if up.lo - r_hi < below.gap => Choice {
                    x: up.lo,
                    kind: Picked::Reach,
                    gap: up.lo - r_hi,
                },
                _ => below,
            };
        }
    }
    match set.first() {
        Some(iv) => Choice {
            x: iv.lo,
            kind: Picked::Reach,
            gap: iv.lo - r_hi,
        },
        None => Choice {
            x: Real::NAN,
            kind: Picked::Reach,
            gap: Real::INFINITY,
        },
    }
}

/// The point of `set` nearest to `x` and its distance.
fn nearest(set: &[Interval], x: Real) -> Option<(Real, Real)> {
    set.iter()
        .map(|iv| {
            let v = x.clamp(iv.lo, iv.hi.max(iv.lo));
            (v, (v - x).abs())
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// A step of speed-dependent rows starting below this many times its change of `x` is split
/// into [`NEAR_REST_SUBSTEPS`] substeps.
const NEAR_REST: Real = 5.0;
/// A substep whose `x` at its larger-`s` end is below this many times its change of `x` is a
/// first-order step (see [`Solver::substepped`]).
const AT_REST: Real = 2.0;
/// Substeps of a step near rest.
const NEAR_REST_SUBSTEPS: usize = 32;

/// How much more gap (relative to [`NiSettings::recovery_tolerance`]) is accepted where the
/// profile follows the top edge of its controllable interval (see [`Solver::forward`]).
const EDGE_RECOVERY: Real = 100.0;

/// Golden-section iterations locating a kink of the maximum velocity curve inside a step
/// (the bracket shrinks to `0.618^n` of the step).
const DIP_ITERATIONS: usize = 24;
