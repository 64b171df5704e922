//! Cooperating arms as a phase-plane model (`tandem_topp::phase`), so that tandem-topp's NI
//! integrates them as it integrates one arm: the same controllable sets, switching points with
//! their kinds, refinement after numerical failures and counters.
//!
//! A point's limits are the cooperative rows ([`PointRows`]: torques and the object equation
//! eliminated, the grasp forces left as extra variables or in share form). What NI asks of
//! them is answered with the system's engine ([`Bounder`]):
//!
//! * the bounds of `u` at `x` (the fields) by the engine; above the top of the admissible set,
//!   where the engine has no answer, the field is continued by its value at the top (RK4's
//!   stages may look there);
//! * the admissible set `A(s) = [x_lo, x_top]`: for free internal forces two LPs over
//!   `(u, x, z)`; for load shares a bisection for the largest `x` at which some `u` is
//!   admissible (the share model's set is not a polyhedron), in a bracket around the top that
//!   the last tops predict. One interval: the cooperative limits are constant (no
//!   torque-speed laws), so there are no islands. Where NI needs the set only up to the
//!   controllable set ([`PhasePoint::admissible_below`]), which stays below the top almost
//!   everywhere, the top is not searched: one admissible `x` at or above what is needed
//!   suffices (most often a query the passes made anyway);
//! * the implicit (collocation) step by the stage LP (free forces) or the root search on the
//!   stage margin (shares) of reachability (`crate::ra`).
//!
//! Each path point is evaluated once and kept with the engine's answers there: both passes
//! visit every integration point, and they ask the same question at a point more than once.
//!
//! No slope of the fields is known, so NI's stiffness test does not apply (the cooperative
//! fields have no speed dependence; a dynamic singularity still shows as a non-finite field).

use crate::Real;
use crate::error::{CoopError, Result};
use crate::oracle::{Bounder, Engine, OneBound, PointBounds, check_engine, merge_ends, query_x};
use crate::ra::{StageLp, lp_stage_set, share_stage_set};
use crate::rows::{LimitId, PointRows, build_rows};
use crate::system::{CoopSystem, SystemPoint, Workspace};
use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::rc::Rc;
use tandem_lp::DenseSettings;
use tandem_topp::RowId;
use tandem_topp::phase::{BoundSide, Edge, Interval, PhaseModel, PhasePoint, SetWork, TopSig};

/// Relative precision of the top of the admissible set (the maximum velocity curve).
const TOP_TOLERANCE: Real = 1e-10;
/// Largest relative half-width of the first bracket around the predicted top.
const TOP_BRACKET: Real = 1e-3;
/// Root-finding tolerance of the implicit step's stage set.
const STEP_TOLERANCE: Real = 1e-12;
/// Most path points whose rows and engine answers a model keeps (a few kB each; NI's default
/// 1000 steps evaluate about 2000); beyond, it starts over.
const MAX_RECORDS: usize = 1 << 14;

/// What every point of one model shares: the engine with its warm starts, the LP buffers and
/// the last top found (a warm start for the next).
#[derive(Debug)]
struct Shared {
    bounder: RefCell<Bounder>,
    /// The engine for queries at rest (`x = 0`, where the lower edges of the controllable sets
    /// ask), with warm starts of its own: they would be poor for the queries at speed, and
    /// these for them.
    rest: RefCell<Bounder>,
    lp: RefCell<StageLp>,
    lp_settings: DenseSettings,
    /// The last three tops found (newest first).
    last_tops: Cell<[Real; 3]>,
    /// Relative error of the last predicted top.
    last_error: Cell<Real>,
}

/// One path point's rows and what the engine answered there. The passes ask the same questions
/// at a point more than once (both passes visit every integration point, an RK4 step and the
/// explicit step start with the same query, and the stages below the admissible set all ask at
/// its lowest point), so each answer is kept.
#[derive(Debug)]
struct Record {
    rows: PointRows,
    /// `(x, upper, answer)` of the engine's queries (`x` as the engine evaluates it).
    answers: RefCell<Vec<(Real, bool, OneBound)>>,
    /// The smallest admissible `x` once known: `Some(None)` when nothing is admissible.
    lo: Cell<Option<Option<Real>>>,
    /// `A(s)` once searched: `Some(None)` when empty.
    set: Cell<Option<Option<[Real; 2]>>>,
    /// The largest `x` an engine found admissible (`-inf`: none yet).
    known: Cell<Real>,
}

impl Record {
    fn new(rows: PointRows) -> Self {
        Self {
            rows,
            answers: RefCell::new(Vec::with_capacity(16)),
            lo: Cell::new(None),
            set: Cell::new(None),
            known: Cell::new(Real::NEG_INFINITY),
        }
    }
}

/// One path point of a cooperative system, as NI reads it.
#[derive(Clone, Debug)]
pub struct CoopPoint {
    rec: Rc<Record>,
    shared: Rc<Shared>,
}

impl CoopPoint {
    /// The point's rows.
    pub fn rows(&self) -> &PointRows {
        &self.rec.rows
    }

    fn engine_err(e: CoopError) -> tandem_topp::ToppError {
        tandem_topp::ToppError::Unsupported(e.to_string())
    }

    fn is_lp(&self) -> bool {
        matches!(self.shared.bounder.borrow().engine, Engine::Lp)
    }

    /// One end of the admissible `u` interval at `x` ([`Bounder::one`], asked once per `x`).
    fn one(&self, x: Real, upper: bool) -> Result<OneBound> {
        let rec = &*self.rec;
        let Some(x) = query_x(&rec.rows, x) else {
            return Ok(OneBound::Inadmissible {
                row: None,
                speed: true,
            });
        };
        let found = rec
            .answers
            .borrow()
            .iter()
            .rev()
            .find(|(xa, up, _)| *xa == x && *up == upper)
            .map(|a| a.2);
        if let Some(b) = found {
            return Ok(b);
        }
        let engine = if x == 0.0 {
            &self.shared.rest
        } else {
            &self.shared.bounder
        };
        let b = engine.borrow_mut().one(&rec.rows, x, upper)?;
        if matches!(b, OneBound::Bounded { .. }) && x > rec.known.get() {
            rec.known.set(x);
        }
        rec.answers.borrow_mut().push((x, upper, b));
        Ok(b)
    }

    /// The admissible interval of `u` at `x`.
    pub fn u_bounds(&self, x: Real) -> Result<PointBounds> {
        let hi = self.one(x, true)?;
        merge_ends(hi, || self.one(x, false))
    }

    fn admissible_at(&self, x: Real) -> Result<bool> {
        Ok(matches!(self.u_bounds(x)?, PointBounds::Admissible { .. }))
    }

    /// Whether some `u` is admissible at `x` (one engine query).
    fn feasible(&self, x: Real) -> Result<bool> {
        Ok(matches!(self.one(x, true)?, OneBound::Bounded { .. }))
    }

    /// The smallest admissible `x` (`None`: nothing is admissible), cached per point.
    fn lowest(&self) -> Result<Option<Real>> {
        if let Some(lo) = self.rec.lo.get() {
            return Ok(lo);
        }
        // Rest is admissible when the engine finds an admissible `u` there (its largest: the
        // smallest is not asked for, as only the lower edge of the controllable sets asks at
        // `x = 0`, for the largest).
        let lo = if self.feasible(0.0)? {
            Some(0.0)
        } else if self.is_lp() {
            self.range()?.map(|[lo, _]| lo)
        } else {
            // The arms cannot hold the object at rest: the set is searched from the top down.
            let wide = [Real::NEG_INFINITY, Real::INFINITY];
            let mut b = self.shared.bounder.borrow_mut();
            let set = share_stage_set(&mut b, &self.rec.rows, 1.0, wide, STEP_TOLERANCE)?.ok();
            self.rec.set.set(Some(set));
            set.map(|[lo, _]| lo)
        };
        self.rec.lo.set(Some(lo));
        Ok(lo)
    }

    /// `A(s)` (cached per point).
    fn range(&self) -> Result<Option<[Real; 2]>> {
        if let Some(r) = self.rec.set.get() {
            return Ok(r);
        }
        let r = self.compute_range()?;
        self.rec.set.set(Some(r));
        Ok(r)
    }

    fn compute_range(&self) -> Result<Option<[Real; 2]>> {
        let sh = &self.shared;
        let rows = &self.rec.rows;
        if self.is_lp() {
            let all = [Real::NEG_INFINITY, Real::INFINITY];
            let mut lp = sh.lp.borrow_mut();
            return Ok(lp_stage_set(&mut lp, rows, 1.0, all, &sh.lp_settings)?.ok());
        }
        // Load shares: the lowest admissible x is 0 unless the arms cannot hold the object at
        // rest (then `lowest` searched the whole set).
        let Some(lo) = self.lowest()? else {
            return Ok(None);
        };
        if let Some(r) = self.rec.set.get() {
            return Ok(r);
        }
        let cap = rows.x_hi;
        if cap.is_finite() && self.admissible_at(cap)? {
            return Ok(Some([lo, cap]));
        }
        // Bisection on admissibility (one engine query per step) in a bracket around the top
        // that the previous two points predict, grown until it holds the top.
        let [t1, t2, t3] = sh.last_tops.get();
        // Quadratic extrapolation through the last three tops (on equal steps), else lower order.
        let guess = if t3.is_finite() {
            3.0 * t1 - 3.0 * t2 + t3
        } else if t2.is_finite() {
            2.0 * t1 - t2
        } else {
            t1
        };
        // The bracket's half-width: a few times the last prediction's error.
        let half = (4.0 * sh.last_error.get()).clamp(TOP_TOLERANCE, TOP_BRACKET);
        let predicted = guess.is_finite() && guess > lo;
        let (mut a, mut b) = if predicted {
            (guess * (1.0 - half), guess * (1.0 + half))
        } else {
            (lo, (2.0 * lo).max(1.0))
        };
        b = b.min(cap);
        // Grow the bracket downwards until its lower end is admissible.
        while a > lo && !self.feasible(a)? {
            let width = b - a;
            b = a;
            a = (a - 4.0 * width).max(lo);
        }
        let mut grow = 0;
        while self.feasible(b)? {
            if b >= cap {
                return Ok(Some([lo, cap]));
            }
            let width = b - a;
            a = b;
            b = (b + 4.0 * width).min(cap);
            grow += 1;
            if grow > 60 {
                return Err(CoopError::Unsupported(format!(
                    "no limit bounds the path speed at s = {}: give torque or speed limits",
                    rows.s
                )));
            }
        }
        while b - a > TOP_TOLERANCE * b.abs().max(1e-12) {
            let m = 0.5 * (a + b);
            if self.feasible(m)? {
                a = m;
            } else {
                b = m;
            }
        }
        sh.last_tops.set([a, t1, t2]);
        if predicted {
            sh.last_error.set(((a - guess) / a.abs().max(1e-300)).abs());
        }
        Ok(Some([lo, a]))
    }

    /// `A(s)` needed up to `cap`: `Some([lo, c])` with an admissible `c >= cap` (the set is
    /// one interval, so it holds `[lo, c]`) when one is found without searching the top,
    /// `Some(None)` when the set is empty, `None` when the top must be searched.
    fn range_below(&self, cap: Real) -> Result<Option<Option<[Real; 2]>>> {
        if self.rec.set.get().is_some() || !cap.is_finite() {
            return Ok(None);
        }
        let Some(lo) = self.lowest()? else {
            return Ok(Some(None));
        };
        if self.rec.set.get().is_some() {
            return Ok(None);
        }
        let x_hi = self.rec.rows.x_hi;
        if x_hi.is_finite() {
            // Whether the speed limit gives the top (what `admissible` reports as the top's
            // origin) must be known: it does where x_hi is admissible, and may where the set
            // reaches just below x_hi; there the top is searched (a short search).
            let near = x_hi * (1.0 - 1e-12);
            if cap >= near
                || self.rec.known.get() >= near
                || self.admissible_at(x_hi)?
                || self.feasible(near)?
            {
                return Ok(None);
            }
        }
        let c = if cap <= lo {
            lo
        } else if self.rec.known.get() >= cap || self.feasible(cap)? {
            self.rec.known.get()
        } else {
            return Ok(None);
        };
        Ok(Some(Some([lo, c])))
    }
}

impl PhasePoint for CoopPoint {
    fn s(&self) -> Real {
        self.rec.rows.s
    }

    fn bound(&self, x: Real, side: BoundSide) -> (Real, Option<usize>) {
        let upper = side == BoundSide::Upper;
        match self.one(x, upper) {
            Ok(OneBound::Bounded { u, row }) => (u, row),
            Ok(OneBound::Inadmissible { row, .. }) => {
                // Continue the field from the nearest end of the admissible set (below it only
                // its lowest point is needed).
                let at = match self.lowest() {
                    Ok(Some(lo)) if x < lo => Some(lo),
                    Ok(Some(_)) => match self.range() {
                        Ok(Some([_, hi])) if x > hi => Some(hi * (1.0 - 1e-12)),
                        _ => None,
                    },
                    _ => None,
                };
                match at.map(|at| self.one(at, upper)) {
                    Some(Ok(OneBound::Bounded { u, row })) => (u, row),
                    _ => (Real::NAN, row),
                }
            }
            Err(_) => (Real::NAN, None),
        }
    }

    fn slope(&self, _x: Real, _side: BoundSide) -> Option<Real> {
        None
    }

    fn admissible(&self, _w: &mut SetWork, out: &mut Vec<Interval>) -> tandem_topp::Result<TopSig> {
        out.clear();
        let Some([lo, hi]) = self.range().map_err(Self::engine_err)? else {
            return Ok(TopSig::None);
        };
        let rows = &self.rec.rows;
        let velocity = rows.x_hi.is_finite() && hi >= rows.x_hi * (1.0 - 1e-12);
        let x_hi_row = rows.x_hi_id.map(LimitId::to_row_id);
        out.push(Interval {
            lo,
            hi,
            edge: if !hi.is_finite() {
                Edge::Unbounded
            } else if velocity {
                Edge::Velocity(x_hi_row)
            } else {
                Edge::Boundary
            },
        });
        // The top is a velocity limit or the engine's boundary; which limits close the u
        // interval there is not tracked (ties between arms make it flicker from point to point).
        Ok(if velocity {
            TopSig::Velocity(x_hi_row)
        } else {
            TopSig::Single(usize::MAX, 0)
        })
    }

    /// The top (a dozen engine queries or more for the share model, an LP for free forces) is
    /// searched only where no admissible `x >= cap` is known or found by one query.
    fn admissible_below(
        &self,
        cap: Real,
        w: &mut SetWork,
        out: &mut Vec<Interval>,
    ) -> tandem_topp::Result<(TopSig, bool)> {
        match self.range_below(cap).map_err(Self::engine_err)? {
            None => Ok((self.admissible(w, out)?, true)),
            Some(None) => {
                out.clear();
                Ok((TopSig::None, true))
            }
            Some(Some([lo, c])) => {
                out.clear();
                out.push(Interval {
                    lo,
                    hi: c,
                    edge: Edge::Boundary,
                });
                Ok((TopSig::Single(usize::MAX, 0), false))
            }
        }
    }

    fn implicit_step(
        &self,
        h: Real,
        target: &Interval,
        _w: &mut SetWork,
        out: &mut Vec<Interval>,
    ) -> tandem_topp::Result<()> {
        let sh = &self.shared;
        let rows = &self.rec.rows;
        let t = [target.lo, target.hi];
        let set = if self.is_lp() {
            let mut lp = sh.lp.borrow_mut();
            lp_stage_set(&mut lp, rows, h, t, &sh.lp_settings)
        } else {
            let mut b = sh.bounder.borrow_mut();
            share_stage_set(&mut b, rows, h, t, STEP_TOLERANCE)
        }
        .map_err(Self::engine_err)?;
        if let Ok([lo, hi]) = set {
            out.push(Interval {
                lo,
                hi,
                edge: Edge::Flow,
            });
        }
        Ok(())
    }

    fn is_speed_dependent(&self) -> bool {
        false
    }

    fn limit_count(&self) -> usize {
        self.rec.rows.rows.len()
    }

    fn limit_id(&self, index: usize) -> RowId {
        self.rec.rows.rows[index].id.to_row_id()
    }

    fn u_sign(&self, index: usize) -> i8 {
        let a = self.rec.rows.rows[index].a;
        a.signum() as i8 * i8::from(a != 0.0)
    }

    fn inadmissible_culprit(&self) -> Option<RowId> {
        let rows = &self.rec.rows;
        match self.u_bounds(0.0).ok()? {
            PointBounds::Inadmissible { row, speed } => {
                if speed {
                    rows.x_hi_id.map(LimitId::to_row_id)
                } else {
                    row.and_then(|k| rows.rows.get(k)).map(|r| r.id.to_row_id())
                }
            }
            PointBounds::Admissible { .. } => None,
        }
    }

    fn x_hi_row(&self) -> Option<RowId> {
        self.rec.rows.x_hi_id.map(LimitId::to_row_id)
    }
}

/// A cooperative system with one engine, as a phase-plane model.
pub struct CoopModel<'s> {
    sys: &'s CoopSystem,
    shares: bool,
    ws: Workspace,
    pt: SystemPoint,
    shared: Rc<Shared>,
    /// The points evaluated so far, by `s` (its bits) and side (`true`: from the left).
    records: HashMap<(u64, bool), Rc<Record>, BuildHasherDefault<KeyHasher>>,
    /// Numbers of rows and of `e` entries of the last point (buffer sizes of the next).
    sizes: (usize, usize),
}

/// The hash of a record's key: the bits of `s` and the side, mixed by a multiplication.
#[derive(Default)]
struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0 ^ (self.0 >> 29)
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }

    fn write_u8(&mut self, v: u8) {
        self.write_u64(u64::from(v));
    }
}

impl<'s> CoopModel<'s> {
    /// The model of `sys` with `engine`.
    ///
    /// # Errors
    /// An engine that does not fit the system (see `check_engine`).
    pub fn new(sys: &'s CoopSystem, engine: Engine, lp_settings: DenseSettings) -> Result<Self> {
        let shares = check_engine(sys, engine)?;
        let mut ws = sys.workspace();
        let mut pt = SystemPoint::new(sys);
        let mut rows = PointRows::default();
        sys.eval_point(0.0, false, &mut ws, &mut pt)?;
        build_rows(sys, &pt, shares, &mut rows)?;
        let shared = Shared {
            bounder: RefCell::new(Bounder::new(engine, sys.n_arms())),
            rest: RefCell::new(Bounder::new(engine, sys.n_arms())),
            lp: RefCell::new(StageLp::new(rows.rows.len(), rows.nz)),
            lp_settings,
            last_tops: Cell::new([Real::NAN; 3]),
            last_error: Cell::new(TOP_BRACKET),
        };
        Ok(Self {
            sys,
            shares,
            ws,
            pt,
            shared: Rc::new(shared),
            records: HashMap::default(),
            sizes: (0, 0),
        })
    }

    /// The limits at `s` (from the left at the end of the domain).
    ///
    /// # Errors
    /// Evaluation failures.
    pub fn point(&mut self, s: Real) -> Result<CoopPoint> {
        let mut p = self.new_point();
        self.eval_point(s, &mut p)
            .map_err(|e| CoopError::Unsupported(e.to_string()))?;
        Ok(p)
    }

    /// Engine evaluations so far.
    pub fn evaluations(&self) -> usize {
        self.shared.bounder.borrow().evaluations + self.shared.rest.borrow().evaluations
    }

    /// The point at `s` into `out`: evaluated once, then kept (the passes visit each point
    /// twice, and the rows do not depend on anything else).
    fn eval(&mut self, s: Real, left: bool, out: &mut CoopPoint) -> tandem_topp::Result<()> {
        let key = (s.to_bits(), left);
        if let Some(rec) = self.records.get(&key) {
            out.rec = Rc::clone(rec);
            return Ok(());
        }
        let mut rows = PointRows {
            rows: Vec::with_capacity(self.sizes.0),
            e: Vec::with_capacity(self.sizes.1),
            ..PointRows::default()
        };
        self.sys
            .eval_point(s, left, &mut self.ws, &mut self.pt)
            .and_then(|()| build_rows(self.sys, &self.pt, self.shares, &mut rows))
            .map_err(CoopPoint::engine_err)?;
        self.sizes = (rows.rows.len(), rows.e.len());
        if self.records.len() >= MAX_RECORDS {
            self.records.clear();
        }
        let rec = Rc::new(Record::new(rows));

        self.records.insert(key, Rc::clone(&rec));
        out.rec = rec;
        Ok(())
    }
}

impl PhaseModel for CoopModel<'_> {
    type Point = CoopPoint;

    fn new_point(&self) -> CoopPoint {
        CoopPoint {
            rec: Rc::new(Record::new(PointRows::default())),
            shared: Rc::clone(&self.shared),
        }
    }

    fn domain(&self) -> (Real, Real) {
        (0.0, 1.0)
    }

    fn breakpoints(&self) -> Vec<Real> {
        self.sys.breakpoints()
    }

    /// A corner of any arm's joint path.
    fn is_corner(&self, s: Real) -> bool {
        self.sys
            .paths
            .iter()
            .any(|p| tandem_topp::phase::is_corner_of(p.as_ref(), s))
    }

    fn stop_speed(&mut self, _s: Real) -> Option<Real> {
        None
    }

    fn eval_point(&mut self, s: Real, out: &mut CoopPoint) -> tandem_topp::Result<()> {
        // From the left at the end of the domain, as the grid rows are.
        self.eval(s, s >= 1.0, out)
    }

    fn eval_point_left(&mut self, s: Real, out: &mut CoopPoint) -> tandem_topp::Result<()> {
        self.eval(s, true, out)
    }

    fn boundary_speeds(&self) -> (Real, Real) {
        (self.sys.sd_start, self.sys.sd_end)
    }

    fn limit_name(&self, id: RowId) -> String {
        crate::ra::limit_name(self.sys, id)
    }
}
