//! The phase-plane abstraction that NI integrates, for every system: a [`PhaseModel`] evaluates
//! the limits at a path parameter `s` into a [`PhasePoint`], which answers what the passes need
//! to know at `(s, x)` (`x = sdot^2`, `u = sddot`): the bounds of `u` (the fields of maximum
//! acceleration and deceleration), the admissible set of `x`, and the set of the implicit
//! (collocation) step.
//!
//! Two implementations: single-arm canonical rows ([`PointRows`], exact sets from the rows'
//! structure, with the speed dependence of torque-speed laws and friction applied in one place,
//! `PointRows::u_bounds`), evaluated by [`RowModel`]; and cooperating arms in tandem-coop,
//! whose rows carry the grasp forces as extra variables and whose bounds come from small LPs
//! or a search over load shares.

use crate::Real;
use crate::error::Result;
use crate::evaluator::{Evaluator, derivative_jumps};
use crate::problem::Problem;
use crate::rows::{Inadmissible, PointRows, RowId};

pub use crate::planners::ni::sets::{Edge, Interval, SetWork, TopSig};

/// Which bound of `u` at a phase-plane point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundSide {
    /// `alpha`: the largest lower bound (maximum deceleration).
    Lower,
    /// `beta`: the smallest upper bound (maximum acceleration).
    Upper,
}

/// The limits at one path point, as the phase-plane passes read them. Limits are numbered
/// `0..` within the point; [`PhasePoint::limit_id`] names them.
pub trait PhasePoint: Clone {
    /// The path parameter of the point.
    fn s(&self) -> Real;

    /// `alpha` ([`BoundSide::Lower`]) or `beta` ([`BoundSide::Upper`]) at `x`, and the index
    /// of the limit that gives it (`None`: no limit bounds that side, the value is then `-inf`
    /// or `+inf`). Where possible evaluated without the admissibility test, so that integrator
    /// stages slightly outside the admissible region still get a value; a point that cannot
    /// extrapolate returns NaN with a limit index, which the integrator treats as a stiff
    /// step.
    fn bound(&self, x: Real, side: BoundSide) -> (Real, Option<usize>);

    /// `d/dx` of [`PhasePoint::bound`] along the limit that gives it (the stiffness test);
    /// `None` when no limit bounds that side or the slope is not known (then no step counts as
    /// stiff).
    fn slope(&self, x: Real, side: BoundSide) -> Option<Real>;

    /// [`PhasePoint::bound`] and [`PhasePoint::slope`] together (the integrator's stage
    /// needs both; a point can compute them in one pass).
    fn bound_and_slope(&self, x: Real, side: BoundSide) -> (Real, Option<usize>, Option<Real>) {
        let (f, row) = self.bound(x, side);
        (f, row, row.and_then(|_| self.slope(x, side)))
    }

    /// The admissible set `A(s)` of `x` (sorted disjoint intervals) into `out`, and what gives
    /// its top (a change of it between two points marks a kink of the maximum velocity curve).
    ///
    /// # Errors
    /// A numerical failure of the point's solver.
    fn admissible(&self, w: &mut SetWork, out: &mut Vec<Interval>) -> Result<TopSig>;

    /// [`PhasePoint::admissible`] for a caller that needs `A(s)` only up to `cap`: either
    /// `A(s)` itself (then the flag is `true`), or `A(s)` cut at an admissible `c >= cap`
    /// (everything of `A(s)` up to `c`; the last interval then ends at `c`, and the flag is
    /// `false`), which spares a model whose top search is costly that search where nothing
    /// comes near the top. The [`TopSig`] is that of `A(s)` either way. The default returns
    /// `A(s)`.
    ///
    /// # Errors
    /// As [`PhasePoint::admissible`].
    fn admissible_below(
        &self,
        cap: Real,
        w: &mut SetWork,
        out: &mut Vec<Interval>,
    ) -> Result<(TopSig, bool)> {
        let _ = cap;
        Ok((self.admissible(w, out)?, true))
    }

    /// The implicit (collocation) step: the `x` of `A(s)` at this point from which some
    /// admissible `u` reaches `target` with `x + 2 h u` (`h > 0`: the point starts the step;
    /// `h < 0`: it ends it, and the result is what can be reached from `target`), into `out`.
    ///
    /// # Errors
    /// A numerical failure of the point's solver.
    fn implicit_step(
        &self,
        h: Real,
        target: &Interval,
        w: &mut SetWork,
        out: &mut Vec<Interval>,
    ) -> Result<()>;

    /// Whether the bounds depend on `sqrt(x)` (torque-speed laws, viscous friction).
    fn is_speed_dependent(&self) -> bool;

    /// Number of limits at the point.
    fn limit_count(&self) -> usize;

    /// The id of limit `index`.
    fn limit_id(&self, index: usize) -> RowId;

    /// The sign (-1, 0, 1) of limit `index`'s coefficient of `u` (a sign change between points
    /// is a dynamic singularity).
    fn u_sign(&self, index: usize) -> i8;

    /// The limit that makes every `x` inadmissible at the point, if known.
    fn inadmissible_culprit(&self) -> Option<RowId>;

    /// The first-order limit giving the top of the `x` range, if any.
    fn x_hi_row(&self) -> Option<RowId>;
}

/// A system whose limits can be evaluated at any path parameter.
pub trait PhaseModel {
    /// The point type.
    type Point: PhasePoint;

    /// A point buffer (filled by the `eval_*` methods).
    fn new_point(&self) -> Self::Point;

    /// The path parameter domain `(s_start, s_end)`.
    fn domain(&self) -> (Real, Real);

    /// Path parameters where the path's derivatives jump (sorted).
    fn breakpoints(&self) -> Vec<Real>;

    /// Whether `s` is a corner: a path's first derivative jumps there, so `x = 0`.
    fn is_corner(&self, s: Real) -> bool;

    /// `|q'(s)|` of the path whose stops (`q' = 0`, where every limit is singular at once)
    /// must be integration points; `None` when the model does not evaluate stops.
    fn stop_speed(&mut self, s: Real) -> Option<Real>;

    /// The limits at `s` (from the right at breakpoints; from the left at the domain's end).
    ///
    /// # Errors
    /// Evaluation failures (e.g. a non-finite path value).
    fn eval_point(&mut self, s: Real, out: &mut Self::Point) -> Result<()>;

    /// The limits at `s` from the left.
    ///
    /// # Errors
    /// As [`PhaseModel::eval_point`].
    fn eval_point_left(&mut self, s: Real, out: &mut Self::Point) -> Result<()>;

    /// The limits at a stop of the path (`q' = 0` exactly). The default evaluates the point.
    ///
    /// # Errors
    /// As [`PhaseModel::eval_point`].
    fn eval_stop(&mut self, s: Real, out: &mut Self::Point) -> Result<()> {
        self.eval_point(s, out)
    }

    /// Path speeds at the start and the end of the domain (1/s).
    fn boundary_speeds(&self) -> (Real, Real);

    /// A readable name of a limit (`"joint_torque[panda_joint2]"`).
    fn limit_name(&self, id: RowId) -> String;
}

/// A model lent to the passes (so that its owner can read it afterwards).
impl<M: PhaseModel> PhaseModel for &mut M {
    type Point = M::Point;

    fn new_point(&self) -> M::Point {
        (**self).new_point()
    }

    fn domain(&self) -> (Real, Real) {
        (**self).domain()
    }

    fn breakpoints(&self) -> Vec<Real> {
        (**self).breakpoints()
    }

    fn is_corner(&self, s: Real) -> bool {
        (**self).is_corner(s)
    }

    fn stop_speed(&mut self, s: Real) -> Option<Real> {
        (**self).stop_speed(s)
    }

    fn eval_point(&mut self, s: Real, out: &mut M::Point) -> Result<()> {
        (**self).eval_point(s, out)
    }

    fn eval_point_left(&mut self, s: Real, out: &mut M::Point) -> Result<()> {
        (**self).eval_point_left(s, out)
    }

    fn eval_stop(&mut self, s: Real, out: &mut M::Point) -> Result<()> {
        (**self).eval_stop(s, out)
    }

    fn boundary_speeds(&self) -> (Real, Real) {
        (**self).boundary_speeds()
    }

    fn limit_name(&self, id: RowId) -> String {
        (**self).limit_name(id)
    }
}

impl PhasePoint for PointRows {
    fn s(&self) -> Real {
        self.s
    }

    fn bound(&self, x: Real, side: BoundSide) -> (Real, Option<usize>) {
        crate::planners::ni::field::bound(self, x, side)
    }

    fn slope(&self, x: Real, side: BoundSide) -> Option<Real> {
        crate::planners::ni::field::slope(self, x, side)
    }

    fn bound_and_slope(&self, x: Real, side: BoundSide) -> (Real, Option<usize>, Option<Real>) {
        let (f, row) = crate::planners::ni::field::bound(self, x, side);
        (
            f,
            row,
            row.map(|k| crate::planners::ni::field::bound_slope(self, k, x, side)),
        )
    }

    fn admissible(&self, w: &mut SetWork, out: &mut Vec<Interval>) -> Result<TopSig> {
        crate::planners::ni::sets::admissible(self, w, out)
    }

    fn implicit_step(
        &self,
        h: Real,
        target: &Interval,
        w: &mut SetWork,
        out: &mut Vec<Interval>,
    ) -> Result<()> {
        crate::planners::ni::sets::implicit_step(self, h, target, w, out)
    }

    fn is_speed_dependent(&self) -> bool {
        PointRows::is_speed_dependent(self)
    }

    fn limit_count(&self) -> usize {
        self.rows.len()
    }

    fn limit_id(&self, index: usize) -> RowId {
        self.ids[index]
    }

    fn u_sign(&self, index: usize) -> i8 {
        let a = self.rows[index].a;
        a.signum() as i8 * i8::from(a != 0.0)
    }

    /// The culprit at the smallest `x` the first-order limits allow.
    fn inadmissible_culprit(&self) -> Option<RowId> {
        let x = self.x_lo.max(0.0);
        let probe = if x <= self.x_hi {
            x
        } else {
            self.x_hi.max(0.0)
        };
        match self.u_bounds(probe) {
            Err(Inadmissible::Speed { row }) => row.or(self.x_lo_row).or(self.x_hi_row),
            Err(Inadmissible::Acceleration { lo_row, hi_row }) => hi_row.or(lo_row),
            Ok(_) => None,
        }
    }

    fn x_hi_row(&self) -> Option<RowId> {
        self.x_hi_row
    }
}

/// The phase-plane model of a single-arm [`Problem`]: its canonical rows at any `s`.
pub struct RowModel<'p> {
    problem: &'p Problem,
    ev: Evaluator<'p>,
    q: [Vec<Real>; 3],
}

impl<'p> RowModel<'p> {
    /// The model of `problem` (validated first).
    ///
    /// # Errors
    /// Bad input (see [`Problem::validate`]).
    pub fn new(problem: &'p Problem) -> Result<Self> {
        let n = problem.dof();
        Ok(Self {
            problem,
            ev: Evaluator::new(problem)?,
            q: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
        })
    }

    /// The problem.
    pub fn problem(&self) -> &'p Problem {
        self.problem
    }
}

impl PhaseModel for RowModel<'_> {
    type Point = PointRows;

    fn new_point(&self) -> PointRows {
        PointRows::default()
    }

    fn domain(&self) -> (Real, Real) {
        self.problem.path.domain()
    }

    fn breakpoints(&self) -> Vec<Real> {
        self.problem.path.breakpoints()
    }

    fn is_corner(&self, s: Real) -> bool {
        is_corner_of(self.problem.path.as_ref(), s)
    }

    fn stop_speed(&mut self, s: Real) -> Option<Real> {
        let [q, dq, ddq] = &mut self.q;
        self.problem.path.eval(s, q, dq, ddq);
        Some(dq.iter().map(|v| v * v).sum::<Real>().sqrt())
    }

    fn eval_point(&mut self, s: Real, out: &mut PointRows) -> Result<()> {
        self.ev.eval_point(s, out)
    }

    fn eval_point_left(&mut self, s: Real, out: &mut PointRows) -> Result<()> {
        self.ev.eval_point_left(s, out)
    }

    /// The rows with `q' = 0` exactly.
    fn eval_stop(&mut self, s: Real, out: &mut PointRows) -> Result<()> {
        let [q, dq, ddq] = &mut self.q;
        self.problem.path.eval(s, q, dq, ddq);
        dq.iter_mut().for_each(|v| *v = 0.0);
        self.ev.eval_sample(s, q, dq, ddq, out)
    }

    fn boundary_speeds(&self) -> (Real, Real) {
        (self.problem.sd_start, self.problem.sd_end)
    }

    fn limit_name(&self, id: RowId) -> String {
        self.problem.row_name(id)
    }
}

/// Whether the first derivative of `path` jumps at `s` (see [`derivative_jumps`]): a corner,
/// where the path speed must be zero.
pub fn is_corner_of(path: &dyn tandem_path::Path, s: Real) -> bool {
    let n = path.dof();
    let (mut q, mut dl, mut dr, mut dd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    path.eval_left(s, &mut q, &mut dl, &mut dd);
    path.eval(s, &mut q, &mut dr, &mut dd);
    derivative_jumps(&dl, &dr)
}
