//! The admissible-acceleration oracle: what phase-plane planners (NI) need to know about a
//! problem, independent of how the limits are written. Single-arm problems answer it from
//! their canonical rows ([`RowOracle`]); cooperating arms answer it with a small LP per query
//! (tandem-coop).

use crate::Real;
use crate::error::Result;
use crate::evaluator::{CORNER_TOLERANCE, Evaluator};
use crate::problem::Problem;
use crate::rows::{Inadmissible, PointRows, RowId, UBounds};

/// Which one-sided limit of the path to use at a breakpoint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The limit from the left (the stage that ends here).
    Left,
    /// The limit from the right (the stage that starts here).
    Right,
}

/// Answers "which path accelerations `u` are admissible at the phase-plane point `(s, x)`",
/// `x = sdot^2`.
pub trait PhaseOracle {
    /// The path parameter domain.
    fn domain(&self) -> (Real, Real);

    /// Path parameters where the path's derivatives jump (sorted).
    fn breakpoints(&self) -> Vec<Real>;

    /// Whether `s` is a corner: `q'` jumps there, so the path speed must be zero.
    fn is_corner(&mut self, s: Real) -> Result<bool>;

    /// An upper bound on admissible `x` at `s` that does not involve `u` (velocity-type limits;
    /// infinite when there are none), with the limit that gives it.
    fn x_upper(&mut self, s: Real, side: Side) -> Result<(Real, Option<RowId>)>;

    /// The admissible `u` interval at `(s, x)`, or why there is none.
    fn u_bounds(
        &mut self,
        s: Real,
        x: Real,
        side: Side,
    ) -> Result<std::result::Result<UBounds, Inadmissible>>;

    /// Path speeds at the ends of the domain.
    fn boundary_speeds(&self) -> (Real, Real);

    /// A readable name for a limit (`"joint_torque[panda_joint2]"`).
    fn row_name(&self, id: RowId) -> String;
}

/// The oracle of a [`Problem`] from its canonical rows, caching the rows of the last `s`.
pub struct RowOracle<'p> {
    evaluator: Evaluator<'p>,
    rows: PointRows,
    cached: Option<(Real, Side)>,
}

impl<'p> RowOracle<'p> {
    /// The oracle of `problem` (validated first).
    pub fn new(problem: &'p Problem) -> Result<Self> {
        Ok(Self {
            evaluator: Evaluator::new(problem)?,
            rows: PointRows::default(),
            cached: None,
        })
    }

    /// The rows at `s` (evaluated once per distinct `(s, side)`).
    pub fn rows(&mut self, s: Real, side: Side) -> Result<&PointRows> {
        if self.cached != Some((s, side)) {
            match side {
                Side::Left => self.evaluator.eval_point_left(s, &mut self.rows)?,
                Side::Right => self.evaluator.eval_point(s, &mut self.rows)?,
            }
            self.cached = Some((s, side));
        }
        Ok(&self.rows)
    }
}

impl PhaseOracle for RowOracle<'_> {
    fn domain(&self) -> (Real, Real) {
        self.evaluator.problem().path.domain()
    }

    fn breakpoints(&self) -> Vec<Real> {
        self.evaluator.problem().path.breakpoints()
    }

    fn is_corner(&mut self, s: Real) -> Result<bool> {
        let path = &self.evaluator.problem().path;
        let n = path.dof();
        let (mut q, mut dl, mut dr, mut dd) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        path.eval_left(s, &mut q, &mut dl, &mut dd);
        path.eval(s, &mut q, &mut dr, &mut dd);
        let scale = dl
            .iter()
            .chain(&dr)
            .fold(0.0, |m: Real, v| m.max(v.abs()))
            .max(1.0);
        let jump = dl
            .iter()
            .zip(&dr)
            .fold(0.0, |m: Real, (l, r)| m.max((l - r).abs()));
        Ok(jump > CORNER_TOLERANCE * scale)
    }

    fn x_upper(&mut self, s: Real, side: Side) -> Result<(Real, Option<RowId>)> {
        let rows = self.rows(s, side)?;
        Ok((rows.x_hi, rows.x_hi_row))
    }

    fn u_bounds(
        &mut self,
        s: Real,
        x: Real,
        side: Side,
    ) -> Result<std::result::Result<UBounds, Inadmissible>> {
        Ok(self.rows(s, side)?.u_bounds(x))
    }

    fn boundary_speeds(&self) -> (Real, Real) {
        let p = self.evaluator.problem();
        (p.sd_start, p.sd_end)
    }

    fn row_name(&self, id: RowId) -> String {
        self.evaluator.problem().row_name(id)
    }
}
