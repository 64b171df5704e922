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
//!   `(u, x, z)`; for load shares a Brent search for the largest `x` at which the admissible
//!   interval of `u` is not empty (the share model's set is not a polyhedron), started from
//!   the previous point's top. One interval: the cooperative limits are constant (no
//!   torque-speed laws), so there are no islands;
//! * the implicit (collocation) step by the stage LP (free forces) or the root search on the
//!   stage margin (shares) of reachability (`crate::ra`).
//!
//! No slope of the fields is known, so NI's stiffness test does not apply (the cooperative
//! fields have no speed dependence; a dynamic singularity still shows as a non-finite field).

use crate::Real;
use crate::error::{CoopError, Result};
use crate::oracle::{Bounder, Engine, OneBound, PointBounds, check_engine};
use crate::ra::{StageLp, lp_stage_set, share_stage_set};
use crate::rows::{LimitId, PointRows, build_rows};
use crate::system::{CoopSystem, SystemPoint, Workspace};
use std::cell::{Cell, RefCell};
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

/// What every point of one model shares: the engine with its warm starts, the LP buffers and
/// the last top found (a warm start for the next).
#[derive(Debug)]
struct Shared {
    bounder: RefCell<Bounder>,
    lp: RefCell<StageLp>,
    lp_settings: DenseSettings,
    /// The last three tops found (newest first).
    last_tops: Cell<[Real; 3]>,
    /// Relative error of the last predicted top.
    last_error: Cell<Real>,
}

/// One path point of a cooperative system, as NI reads it.
#[derive(Clone, Debug)]
pub struct CoopPoint {
    rows: PointRows,
    shared: Rc<Shared>,
    /// `A(s)` once computed: `Some(None)` when empty.
    set: Cell<Option<Option<[Real; 2]>>>,
}

impl CoopPoint {
    /// The point's rows.
    pub fn rows(&self) -> &PointRows {
        &self.rows
    }

    fn engine_err(e: CoopError) -> tandem_topp::ToppError {
        tandem_topp::ToppError::Unsupported(e.to_string())
    }

    /// The admissible interval of `u` at `x`.
    pub fn u_bounds(&self, x: Real) -> Result<PointBounds> {
        self.shared.bounder.borrow_mut().bounds(&self.rows, x)
    }

    /// `A(s)` (cached per evaluation of the point).
    fn range(&self) -> tandem_topp::Result<Option<[Real; 2]>> {
        if let Some(r) = self.set.get() {
            return Ok(r);
        }
        let r = self.compute_range().map_err(Self::engine_err)?;
        self.set.set(Some(r));
        Ok(r)
    }

    fn admissible_at(&self, x: Real) -> Result<bool> {
        Ok(matches!(self.u_bounds(x)?, PointBounds::Admissible { .. }))
    }

    fn compute_range(&self) -> Result<Option<[Real; 2]>> {
        let sh = &self.shared;
        if matches!(sh.bounder.borrow().engine, Engine::Lp) {
            let all = [Real::NEG_INFINITY, Real::INFINITY];
            let mut lp = sh.lp.borrow_mut();
            return Ok(lp_stage_set(&mut lp, &self.rows, 1.0, all, &sh.lp_settings)?.ok());
        }
        // Load shares: the lowest admissible x is 0 unless the arms cannot hold the object at
        // rest; then the set is searched from the top down.
        let cap = self.rows.x_hi;
        let lo = if self.admissible_at(0.0)? {
            0.0
        } else {
            let wide = [Real::NEG_INFINITY, Real::INFINITY];
            let mut b = sh.bounder.borrow_mut();
            return Ok(share_stage_set(&mut b, &self.rows, 1.0, wide, STEP_TOLERANCE)?.ok());
        };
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
                    self.rows.s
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

    /// Whether some `u` is admissible at `x` (one engine query).
    fn feasible(&self, x: Real) -> Result<bool> {
        Ok(matches!(
            self.shared.bounder.borrow_mut().one(&self.rows, x, true)?,
            OneBound::Bounded { .. }
        ))
    }
}

impl PhasePoint for CoopPoint {
    fn s(&self) -> Real {
        self.rows.s
    }

    fn bound(&self, x: Real, side: BoundSide) -> (Real, Option<usize>) {
        let upper = side == BoundSide::Upper;
        let mut b = self.shared.bounder.borrow_mut();
        match b.one(&self.rows, x, upper) {
            Ok(OneBound::Bounded { u, row }) => (u, row),
            Ok(OneBound::Inadmissible { row, .. }) => {
                drop(b);
                // Continue the field from the nearest end of the admissible set.
                match self.range() {
                    Ok(Some([lo, hi])) if x > hi || x < lo => {
                        let at = if x > hi { hi * (1.0 - 1e-12) } else { lo };
                        match self.shared.bounder.borrow_mut().one(&self.rows, at, upper) {
                            Ok(OneBound::Bounded { u, row }) => (u, row),
                            _ => (Real::NAN, row),
                        }
                    }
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
        let Some([lo, hi]) = self.range()? else {
            return Ok(TopSig::None);
        };
        let velocity = self.rows.x_hi.is_finite() && hi >= self.rows.x_hi * (1.0 - 1e-12);
        let x_hi_row = self.rows.x_hi_id.map(LimitId::to_row_id);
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

    fn implicit_step(
        &self,
        h: Real,
        target: &Interval,
        _w: &mut SetWork,
        out: &mut Vec<Interval>,
    ) -> tandem_topp::Result<()> {
        let sh = &self.shared;
        let t = [target.lo, target.hi];
        let set = if matches!(sh.bounder.borrow().engine, Engine::Lp) {
            let mut lp = sh.lp.borrow_mut();
            lp_stage_set(&mut lp, &self.rows, h, t, &sh.lp_settings)
        } else {
            let mut b = sh.bounder.borrow_mut();
            share_stage_set(&mut b, &self.rows, h, t, STEP_TOLERANCE)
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
        self.rows.rows.len()
    }

    fn limit_id(&self, index: usize) -> RowId {
        self.rows.rows[index].id.to_row_id()
    }

    fn u_sign(&self, index: usize) -> i8 {
        let a = self.rows.rows[index].a;
        a.signum() as i8 * i8::from(a != 0.0)
    }

    fn inadmissible_culprit(&self) -> Option<RowId> {
        match self.u_bounds(0.0).ok()? {
            PointBounds::Inadmissible { row, speed } => {
                if speed {
                    self.rows.x_hi_id.map(LimitId::to_row_id)
                } else {
                    row.and_then(|k| self.rows.rows.get(k))
                        .map(|r| r.id.to_row_id())
                }
            }
            PointBounds::Admissible { .. } => None,
        }
    }

    fn x_hi_row(&self) -> Option<RowId> {
        self.rows.x_hi_id.map(LimitId::to_row_id)
    }
}

/// A cooperative system with one engine, as a phase-plane model.
pub struct CoopModel<'s> {
    sys: &'s CoopSystem,
    shares: bool,
    ws: Workspace,
    pt: SystemPoint,
    shared: Rc<Shared>,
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
        self.shared.bounder.borrow().evaluations
    }

    fn eval(&mut self, s: Real, left: bool, out: &mut CoopPoint) -> tandem_topp::Result<()> {
        self.sys
            .eval_point(s, left, &mut self.ws, &mut self.pt)
            .and_then(|()| build_rows(self.sys, &self.pt, self.shares, &mut out.rows))
            .map_err(CoopPoint::engine_err)?;
        out.set.set(None);
        Ok(())
    }
}

impl PhaseModel for CoopModel<'_> {
    type Point = CoopPoint;

    fn new_point(&self) -> CoopPoint {
        CoopPoint {
            rows: PointRows::default(),
            shared: Rc::clone(&self.shared),
            set: Cell::new(None),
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
