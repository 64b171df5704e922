//! Several joint paths side by side as one: the path of a system of devices that move together
//! (a robot and a positioning table, several arms), all on the same parameter `s`.

use crate::Real;
use crate::error::{PathError, Result};
use crate::path::Path;
use std::sync::Arc;

/// The joint coordinates of several paths concatenated: device 0's joints first, then device
/// 1's, and so on. All parts must share one domain. Breakpoints are the union of the parts'.
#[derive(Clone)]
pub struct StackedPath {
    parts: Vec<Arc<dyn Path>>,
    offsets: Vec<usize>,
    dof: usize,
    domain: (Real, Real),
}

impl StackedPath {
    /// Stacks `parts` (at least one; equal domains to 1e-12 relative).
    pub fn new(parts: Vec<Arc<dyn Path>>) -> Result<Self> {
        let first = parts.first().ok_or(PathError::TooFewPoints {
            what: "stacked path parts",
            got: 0,
            min: 1,
        })?;
        let domain = first.domain();
        let tol = 1e-12 * (domain.1 - domain.0).abs().max(1.0);
        let mut offsets = Vec::with_capacity(parts.len());
        let mut dof = 0;
        for (k, p) in parts.iter().enumerate() {
            let d = p.domain();
            if (d.0 - domain.0).abs() > tol || (d.1 - domain.1).abs() > tol {
                return Err(PathError::BadParameter {
                    what: "stacked path domain",
                    value: d.1,
                    reason: format!(
                        "part {k} has domain [{}, {}], part 0 has [{}, {}]",
                        d.0, d.1, domain.0, domain.1
                    ),
                });
            }
            offsets.push(dof);
            dof += p.dof();
        }
        Ok(Self {
            parts,
            offsets,
            dof,
            domain,
        })
    }

    /// The parts.
    pub fn parts(&self) -> &[Arc<dyn Path>] {
        &self.parts
    }

    /// Index range of part `k`'s joints in the stacked coordinates.
    pub fn joints_of(&self, k: usize) -> std::ops::Range<usize> {
        let start = self.offsets[k];
        start..start + self.parts[k].dof()
    }
}

impl Path for StackedPath {
    fn dof(&self) -> usize {
        self.dof
    }

    fn domain(&self) -> (Real, Real) {
        self.domain
    }

    fn eval(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        for (k, p) in self.parts.iter().enumerate() {
            let r = self.joints_of(k);
            p.eval(s, &mut q[r.clone()], &mut dq[r.clone()], &mut ddq[r]);
        }
    }

    fn eval_left(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        for (k, p) in self.parts.iter().enumerate() {
            let r = self.joints_of(k);
            p.eval_left(s, &mut q[r.clone()], &mut dq[r.clone()], &mut ddq[r]);
        }
    }

    fn breakpoints(&self) -> Vec<Real> {
        let mut all: Vec<Real> = self.parts.iter().flat_map(|p| p.breakpoints()).collect();
        all.sort_by(Real::total_cmp);
        all.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * (self.domain.1 - self.domain.0));
        all
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CubicSpline;

    #[test]
    fn stacked_values_are_the_parts_values() {
        let a: Arc<dyn Path> = Arc::new(
            CubicSpline::not_a_knot(
                &[0.0, 0.5, 1.0],
                &[vec![0.0, 1.0], vec![1.0, 0.0], vec![0.5, 2.0]],
            )
            .unwrap(),
        );
        let b: Arc<dyn Path> =
            Arc::new(CubicSpline::natural(&[0.0, 1.0], &[vec![3.0], vec![-1.0]]).unwrap());
        let s = StackedPath::new(vec![a.clone(), b.clone()]).unwrap();
        assert_eq!(s.dof(), 3);
        assert_eq!(s.joints_of(1), 2..3);
        let (mut q, mut d, mut dd) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        s.eval(0.3, &mut q, &mut d, &mut dd);
        let (mut qa, mut da, mut dda) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        a.eval(0.3, &mut qa, &mut da, &mut dda);
        let (mut qb, mut db, mut ddb) = ([0.0; 1], [0.0; 1], [0.0; 1]);
        b.eval(0.3, &mut qb, &mut db, &mut ddb);
        assert_eq!(&q[..2], &qa);
        assert_eq!(q[2], qb[0]);
        assert_eq!(&dd[..2], &dda);
        assert_eq!(d[2], db[0]);
    }

    #[test]
    fn parts_on_different_domains_are_refused() {
        let a: Arc<dyn Path> =
            Arc::new(CubicSpline::natural(&[0.0, 1.0], &[vec![0.0], vec![1.0]]).unwrap());
        let b: Arc<dyn Path> =
            Arc::new(CubicSpline::natural(&[0.0, 2.0], &[vec![0.0], vec![1.0]]).unwrap());
        assert!(StackedPath::new(vec![a, b]).is_err());
        assert!(StackedPath::new(vec![]).is_err());
    }
}
