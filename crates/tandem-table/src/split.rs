//! How the relative motion is shared between the robot and the table: constant fractions, a
//! split varying smoothly along the path, or the sharp-corner strategy.

use crate::Real;
use crate::corner::SharpCorner;
use crate::error::{Result, TableError, in_range};
use serde::Serialize;
use std::sync::Arc;
use tandem_path::{CartesianPath, CubicSpline, Path, SplitFraction, SplitMotion, uniform_knots};

/// Largest magnitude of a split fraction accepted (a fraction above 1 makes the table move
/// with the tool, below 0 the robot against it; both are allowed within this bound).
pub const FRACTION_BOUND: Real = 10.0;

/// A split of the relative path `P(s)` (Jouaneh et al.'s reading, docs/table.md): the robot's
/// tool follows `P0 + diag(a, b, 1) (P(s) - P0)` and the table moves by
/// `-diag(1 - a, 1 - b) (P(s) - P0)`. `a` is the robot's share of the relative x motion, `b` of
/// the y motion; `(1, 1)` is the robot alone, `(0, 0)` the table alone.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Split {
    /// Constant fractions along the whole path (the paper's case).
    Constant {
        /// Robot's share of the x motion.
        a: Real,
        /// Robot's share of the y motion.
        b: Real,
    },
    /// Fractions varying along the path: not-a-knot cubic splines through the values at
    /// uniform knots `s = k / (K - 1)`, `k = 0..K` (K >= 2 values each; 2 values: linear).
    Varying {
        /// `a` at the knots (length K).
        a: Vec<Real>,
        /// `b` at the knots (length K).
        b: Vec<Real>,
    },
}

impl Split {
    /// Constant fractions `(a, b)`.
    pub fn constant(a: Real, b: Real) -> Self {
        Split::Constant { a, b }
    }

    /// The mean fractions over the knots (the constant fractions for [`Split::Constant`]).
    pub fn mean(&self) -> (Real, Real) {
        match self {
            Split::Constant { a, b } => (*a, *b),
            Split::Varying { a, b } => {
                let m = |v: &[Real]| v.iter().sum::<Real>() / v.len().max(1) as Real;
                (m(a), m(b))
            }
        }
    }

    /// Checks the values: finite, within [`FRACTION_BOUND`], equal lengths >= 2 for varying
    /// splits. The error names the fraction and index.
    pub fn validate(&self) -> Result<()> {
        match self {
            Split::Constant { a, b } => {
                in_range("split.a", *a, -FRACTION_BOUND, FRACTION_BOUND)?;
                in_range("split.b", *b, -FRACTION_BOUND, FRACTION_BOUND)?;
            }
            Split::Varying { a, b } => {
                if a.len() < 2 || a.len() != b.len() {
                    return Err(TableError::BadValue {
                        what: "split.varying knots".into(),
                        value: a.len().min(b.len()) as Real,
                        reason: format!(
                            "a varying split needs the same number (>= 2) of values of a and b, got {} and {}",
                            a.len(),
                            b.len()
                        ),
                    });
                }
                for (name, v) in [("a", a), ("b", b)] {
                    for (k, x) in v.iter().enumerate() {
                        in_range(
                            &format!("split.varying.{name}[{k}]"),
                            *x,
                            -FRACTION_BOUND,
                            FRACTION_BOUND,
                        )?;
                    }
                }
            }
        }
        Ok(())
    }

    fn fraction(values: &[Real]) -> Result<SplitFraction> {
        let rows: Vec<Vec<Real>> = values.iter().map(|v| vec![*v]).collect();
        let spline = CubicSpline::not_a_knot(&uniform_knots(values.len()), &rows)?;
        Ok(SplitFraction::Path(Arc::new(spline)))
    }

    /// The [`SplitMotion`] of `relative` under this split.
    pub fn motion(&self, relative: Arc<dyn CartesianPath>) -> Result<Arc<SplitMotion>> {
        self.validate()?;
        Ok(match self {
            Split::Constant { a, b } => SplitMotion::constant(relative, *a, *b)?,
            Split::Varying { a, b } => {
                SplitMotion::new(relative, Self::fraction(a)?, Self::fraction(b)?)?
            }
        })
    }
}

/// What each device follows: the robot's tool point (a Cartesian path) and the table's axes
/// (a 2-coordinate joint path: x and y displacement, m), on one path parameter `s` in [0, 1].
#[derive(Clone)]
pub struct DeviceMotion {
    /// The robot's tool path (m, robot base frame = world).
    pub robot: Arc<dyn CartesianPath>,
    /// The table's displacement along x and y (m).
    pub table: Arc<dyn Path>,
}

impl std::fmt::Debug for DeviceMotion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DeviceMotion").finish_non_exhaustive()
    }
}

impl DeviceMotion {
    /// The devices' paths when `relative` (the tool's path relative to the table, m) is shared
    /// by `split`.
    pub fn split(relative: Arc<dyn CartesianPath>, split: &Split) -> Result<Self> {
        let m = split.motion(relative)?;
        Ok(Self {
            robot: Arc::new(m.robot_path()),
            table: Arc::new(m.table_path()),
        })
    }

    /// The devices' paths of the sharp-corner strategy.
    pub fn sharp_corner(corner: &Arc<SharpCorner>) -> Self {
        Self {
            robot: corner.robot_path(),
            table: Arc::new(corner.table_path()),
        }
    }

    /// The robot alone along `path` (the table at rest).
    pub fn robot_alone(path: Arc<dyn CartesianPath>) -> Self {
        Self {
            robot: path,
            table: Arc::new(AtRest),
        }
    }
}

/// A table that does not move (2 coordinates, all zero).
#[derive(Clone, Copy, Debug)]
pub struct AtRest;

impl Path for AtRest {
    fn dof(&self) -> usize {
        2
    }
    fn domain(&self) -> (Real, Real) {
        (0.0, 1.0)
    }
    fn eval(&self, _s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        for v in q.iter_mut().chain(dq.iter_mut()).chain(ddq.iter_mut()) {
            *v = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use tandem_path::Line;

    #[test]
    fn a_varying_split_with_equal_knots_is_the_constant_split() {
        let line: Arc<dyn CartesianPath> = Arc::new(
            Line::new(Vector3::new(0.6, -0.15, 0.8), Vector3::new(0.9, 0.15, 0.8)).unwrap(),
        );
        let c = DeviceMotion::split(line.clone(), &Split::constant(0.7, 0.4)).unwrap();
        let v = DeviceMotion::split(
            line,
            &Split::Varying {
                a: vec![0.7; 4],
                b: vec![0.4; 4],
            },
        )
        .unwrap();
        for k in 0..=20 {
            let s = k as Real / 20.0;
            let (p, q) = (c.robot.eval(s), v.robot.eval(s));
            assert!((p.p - q.p).norm() < 1e-12 && (p.dp - q.dp).norm() < 1e-12);
            assert!((p.ddp - q.ddp).norm() < 1e-9);
        }
        let (ma, mb) = Split::Varying {
            a: vec![0.2, 0.4],
            b: vec![1.0, 0.0],
        }
        .mean();
        assert!((ma - 0.3).abs() < 1e-15 && mb == 0.5);
    }
}
