//! Split motion of a robot and a positioning table (Jouaneh, Dornfeld & Tomizuka): the relative tool-to-table path
//! is shared between the two devices.

use crate::Real;
use crate::cartesian::{CartesianPath, CartesianPoint};
use crate::error::{PathError, Result, check_length};
use crate::path::{Path, clamp};
use nalgebra::Vector3;
use std::sync::Arc;

/// A split fraction along the path: `(f, f', f'')` at `s`.
#[derive(Clone)]
pub enum SplitFraction {
    /// A constant fraction (Jouaneh et al.'s `a` and `b`).
    Constant(Real),
    /// A one-coordinate path on [0, 1] (e.g. a [`crate::CubicSpline`] through fractions).
    Path(Arc<dyn Path>),
    /// A function `s -> (f, f', f'')`.
    Function(Arc<dyn Fn(Real) -> (Real, Real, Real) + Send + Sync>),
}

impl std::fmt::Debug for SplitFraction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SplitFraction::Constant(a) => write!(f, "Constant({a})"),
            SplitFraction::Path(_) => write!(f, "Path(..)"),
            SplitFraction::Function(_) => write!(f, "Function(..)"),
        }
    }
}

impl SplitFraction {
    fn eval(&self, s: Real, left: bool) -> (Real, Real, Real) {
        match self {
            SplitFraction::Constant(a) => (*a, 0.0, 0.0),
            SplitFraction::Path(p) => {
                let (mut q, mut d, mut dd) = ([0.0], [0.0], [0.0]);
                if left {
                    p.eval_left(s, &mut q, &mut d, &mut dd);
                } else {
                    p.eval(s, &mut q, &mut d, &mut dd);
                }
                (q[0], d[0], dd[0])
            }
            SplitFraction::Function(f) => f(clamp(s, 0.0, 1.0)),
        }
    }

    fn validate(&self, what: &'static str) -> Result<()> {
        match self {
            SplitFraction::Constant(a) => {
                if a.is_finite() {
                    Ok(())
                } else {
                    Err(PathError::NonFinite {
                        what,
                        index: 0,
                        component: 0,
                        value: *a,
                    })
                }
            }
            SplitFraction::Path(p) => {
                check_length(what, 0, 1, p.dof())?;
                Ok(())
            }
            SplitFraction::Function(_) => Ok(()),
        }
    }

    fn breakpoints(&self) -> Vec<Real> {
        match self {
            SplitFraction::Path(p) => p.breakpoints(),
            _ => Vec::new(),
        }
    }
}

/// Jouaneh et al.'s split: with `P(s)` the tool path relative to the table and `P0 = P(0)`, the robot's
/// tool point follows `P0 + diag(a, b, 1) (P(s) - P0)` and the table's displacement (its x and
/// y axes, m) is `-diag(1 - a, 1 - b) (P(s) - P0)`; the difference of the two is `P(s)` in x and
/// y. Both devices start at the path start. `a` and `b` (the robot's share of the relative x and
/// y motion) may vary along the path.
#[derive(Clone, Debug)]
pub struct SplitMotion {
    relative: Arc<dyn CartesianPath>,
    p0: Vector3<Real>,
    a: SplitFraction,
    b: SplitFraction,
}

impl SplitMotion {
    /// The split of `relative` with fractions `a` (x) and `b` (y).
    pub fn new(
        relative: Arc<dyn CartesianPath>,
        a: SplitFraction,
        b: SplitFraction,
    ) -> Result<Arc<Self>> {
        a.validate("split fraction a")?;
        b.validate("split fraction b")?;
        let p0 = relative.eval(0.0).p;
        Ok(Arc::new(Self { relative, p0, a, b }))
    }

    /// Constant fractions (Jouaneh et al.'s case).
    pub fn constant(relative: Arc<dyn CartesianPath>, a: Real, b: Real) -> Result<Arc<Self>> {
        Self::new(
            relative,
            SplitFraction::Constant(a),
            SplitFraction::Constant(b),
        )
    }

    /// The robot's tool path.
    pub fn robot_path(self: &Arc<Self>) -> SplitRobotPath {
        SplitRobotPath(self.clone())
    }

    /// The table's axis path (2 coordinates: x and y displacement, m).
    pub fn table_path(self: &Arc<Self>) -> SplitTablePath {
        SplitTablePath(self.clone())
    }

    fn breakpoints(&self) -> Vec<Real> {
        let mut b = self.relative.breakpoints();
        b.extend(self.a.breakpoints());
        b.extend(self.b.breakpoints());
        b.sort_by(|x, y| x.total_cmp(y));
        b.dedup();
        b
    }

    /// Per axis k (x, y): robot share `f` and the relative displacement `d = P - P0`:
    /// returns (f, f', f'') and (d, d', d'').
    fn parts(&self, s: Real, left: bool) -> (CartesianPoint, [(Real, Real, Real); 2]) {
        let p = if left {
            self.relative.eval_left(s)
        } else {
            self.relative.eval(s)
        };
        (p, [self.a.eval(s, left), self.b.eval(s, left)])
    }

    fn robot(&self, s: Real, left: bool) -> CartesianPoint {
        let (p, f) = self.parts(s, left);
        let mut out = p;
        for k in 0..2 {
            let (a, da, dda) = f[k];
            let d = p.p[k] - self.p0[k];
            out.p[k] = self.p0[k] + a * d;
            out.dp[k] = da * d + a * p.dp[k];
            out.ddp[k] = dda * d + 2.0 * da * p.dp[k] + a * p.ddp[k];
        }
        out
    }
}

/// The robot's tool path of a [`SplitMotion`]: `P0 + diag(a, b, 1) (P(s) - P0)`.
#[derive(Clone, Debug)]
pub struct SplitRobotPath(Arc<SplitMotion>);

impl CartesianPath for SplitRobotPath {
    fn eval(&self, s: Real) -> CartesianPoint {
        self.0.robot(s, false)
    }
    fn eval_left(&self, s: Real) -> CartesianPoint {
        self.0.robot(s, true)
    }
    fn breakpoints(&self) -> Vec<Real> {
        self.0.breakpoints()
    }
}

/// The table's axis path of a [`SplitMotion`]: `-diag(1 - a, 1 - b) (P(s) - P0)` as a
/// 2-coordinate joint path (x and y displacement, m).
#[derive(Clone, Debug)]
pub struct SplitTablePath(Arc<SplitMotion>);

impl SplitTablePath {
    fn fill(&self, s: Real, left: bool, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        let (p, f) = self.0.parts(s, left);
        for k in 0..2 {
            let (a, da, dda) = f[k];
            let d = p.p[k] - self.0.p0[k];
            // -(1 - a) d and its derivatives.
            q[k] = -(1.0 - a) * d;
            dq[k] = da * d - (1.0 - a) * p.dp[k];
            ddq[k] = dda * d + 2.0 * da * p.dp[k] - (1.0 - a) * p.ddp[k];
        }
    }
}

impl Path for SplitTablePath {
    fn dof(&self) -> usize {
        2
    }
    fn domain(&self) -> (Real, Real) {
        (0.0, 1.0)
    }
    fn eval(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.fill(s, false, q, dq, ddq)
    }
    fn eval_left(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.fill(s, true, q, dq, ddq)
    }
    fn breakpoints(&self) -> Vec<Real> {
        self.0.breakpoints()
    }
}
