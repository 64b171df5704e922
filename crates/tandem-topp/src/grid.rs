//! Grids of gridpoints `s_0 < s_1 < ... < s_N` along the path.

use crate::Real;
use crate::error::{Result, ToppError};
use tandem_path::Path;

/// An increasing sequence of at least two gridpoints (N stages, N + 1 points).
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    points: Vec<Real>,
}

/// Settings of [`Grid::auto`] (toppra's "auto" gridpoint proposal, by interval bisection).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutoGridSettings {
    /// Largest allowed deviation of the path from the chord of a grid interval, estimated at its
    /// midpoint as `max_j |q_j(mid) - (q_j(a) + q_j(b)) / 2|` (rad or m). Default 1e-4.
    pub max_chord_error: Real,
    /// Largest allowed interval, as a fraction of the domain length. Default 0.05.
    pub max_interval: Real,
    /// Smallest number of stages. Default 100.
    pub min_stages: usize,
    /// Largest number of stages (bisection stops there). Default 100 000.
    pub max_stages: usize,
}

impl Default for AutoGridSettings {
    fn default() -> Self {
        Self {
            max_chord_error: 1e-4,
            max_interval: 0.05,
            min_stages: 100,
            max_stages: 100_000,
        }
    }
}

/// Most stages of a uniform grid ([`Grid::uniform`]): beyond it the gridpoints alone would
/// take gigabytes, and a count such as `2^63` cannot be allocated at all.
pub const MAX_UNIFORM_STAGES: usize = 10_000_000;

/// Checks the stage count of a uniform grid against the bound [`Grid::uniform`] enforces (1 to
/// [`MAX_UNIFORM_STAGES`]), before anything is allocated for it. `Err` is the reason
/// (`"needs 1 to 10000000 stages"`), for messages that name the field the count came from.
pub fn check_stage_count(stages: usize) -> std::result::Result<(), String> {
    if (1..=MAX_UNIFORM_STAGES).contains(&stages) {
        Ok(())
    } else {
        Err(format!("needs 1 to {MAX_UNIFORM_STAGES} stages"))
    }
}

impl Grid {
    /// `stages` equal stages over `domain` (numpy's `linspace(a, b, stages + 1)`: the points
    /// are `a + i * (b - a) / stages`, the last exactly `b`).
    pub fn uniform(domain: (Real, Real), stages: usize) -> Result<Self> {
        let (a, b) = domain;
        if stages == 0 {
            return Err(ToppError::Grid("a grid needs at least one stage".into()));
        }
        if stages > MAX_UNIFORM_STAGES {
            return Err(ToppError::Grid(format!(
                "{stages} stages: a uniform grid has at most {MAX_UNIFORM_STAGES}"
            )));
        }
        if !(a.is_finite() && b.is_finite() && a < b) {
            return Err(ToppError::Grid(format!(
                "domain [{a}, {b}] is empty or not finite"
            )));
        }
        let step = (b - a) / stages as Real;
        let mut points: Vec<Real> = (0..=stages).map(|i| a + i as Real * step).collect();
        points[stages] = b;
        Ok(Self { points })
    }

    /// `stages` equal stages over the path's domain ([`Grid::uniform`]) with the path's
    /// breakpoints ([`Path::breakpoints`], where `q'` or `q''` jumps) added as gridpoints
    /// ([`Grid::with_points`]): so the grid has `stages` stages or a few more.
    pub fn uniform_with_breakpoints(path: &dyn Path, stages: usize) -> Result<Self> {
        Self::uniform(path.domain(), stages)?.with_points(&path.breakpoints())
    }

    /// A user-given grid: finite, strictly increasing, at least two points.
    pub fn from_points(points: Vec<Real>) -> Result<Self> {
        if points.len() < 2 {
            return Err(ToppError::Grid(format!(
                "a grid needs at least 2 gridpoints, got {}",
                points.len()
            )));
        }
        if let Some(i) = points.iter().position(|p| !p.is_finite()) {
            return Err(ToppError::Grid(format!("gridpoint {i} is {}", points[i])));
        }
        if let Some(i) = points.windows(2).position(|w| w[1] <= w[0]) {
            return Err(ToppError::Grid(format!(
                "gridpoints must increase: s[{}] = {} >= s[{}] = {}",
                i,
                points[i],
                i + 1,
                points[i + 1]
            )));
        }
        Ok(Self { points })
    }

    /// A grid refined where the path curves: starting from the domain ends and the path's
    /// breakpoints, intervals are bisected while the chord error or the interval length exceeds
    /// the settings, then all intervals are bisected until there are at least `min_stages`.
    pub fn auto(path: &dyn Path, settings: &AutoGridSettings) -> Result<Self> {
        let (a, b) = path.domain();
        let mut points = vec![a];
        points.extend(path.breakpoints().into_iter().filter(|&s| s > a && s < b));
        points.push(b);
        let n = path.dof();
        let (mut q0, mut q1, mut qm) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut d, mut dd) = (vec![0.0; n], vec![0.0; n]);
        let max_len = settings.max_interval * (b - a);
        loop {
            let mut next = Vec::with_capacity(points.len() * 2);
            let mut split = false;
            for w in points.windows(2) {
                next.push(w[0]);
                if next.len() + points.len() > settings.max_stages {
                    continue;
                }
                let mid = 0.5 * (w[0] + w[1]);
                path.eval(w[0], &mut q0, &mut d, &mut dd);
                path.eval_left(w[1], &mut q1, &mut d, &mut dd);
                path.eval(mid, &mut qm, &mut d, &mut dd);
                let err = (0..n)
                    .map(|j| (qm[j] - 0.5 * (q0[j] + q1[j])).abs())
                    .fold(0.0, Real::max);
                if err > settings.max_chord_error || w[1] - w[0] > max_len {
                    next.push(mid);
                    split = true;
                }
            }
            next.push(b);
            points = next;
            if !split || points.len() > settings.max_stages {
                break;
            }
        }
        while points.len() - 1 < settings.min_stages {
            let mut next = Vec::with_capacity(points.len() * 2);
            for w in points.windows(2) {
                next.push(w[0]);
                next.push(0.5 * (w[0] + w[1]));
            }
            next.push(b);
            points = next;
        }
        Self::from_points(points)
    }

    /// The same grid with `extra` points inserted (kept sorted; points closer than `1e-12` of
    /// the domain length to an existing one are not added).
    pub fn with_points(&self, extra: &[Real]) -> Result<Self> {
        let (a, b) = (self.points[0], self.points[self.points.len() - 1]);
        let tol = 1e-12 * (b - a);
        let mut points = self.points.clone();
        for &s in extra {
            if s <= a || s >= b {
                continue;
            }
            let k = points.partition_point(|&p| p < s);
            let near = (k < points.len() && (points[k] - s).abs() <= tol)
                || (k > 0 && (s - points[k - 1]).abs() <= tol);
            if !near {
                points.insert(k, s);
            }
        }
        Self::from_points(points)
    }

    /// The gridpoints (length N + 1).
    pub fn points(&self) -> &[Real] {
        &self.points
    }

    /// Number of stages N.
    pub fn stages(&self) -> usize {
        self.points.len() - 1
    }

    /// Length of stage i, `s_(i+1) - s_i`.
    pub fn delta(&self, i: usize) -> Real {
        self.points[i + 1] - self.points[i]
    }

    /// First and last gridpoint.
    pub fn domain(&self) -> (Real, Real) {
        (self.points[0], self.points[self.points.len() - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_absurd_stage_count_is_an_error_not_a_panic() {
        // A scenario's `corner_stages = 9223372036854775807` once panicked here (capacity
        // overflow).
        let e = Grid::uniform((0.0, 1.0), i64::MAX as usize).unwrap_err();
        assert!(e.to_string().contains("at most 10000000"), "{e}");
        assert!(Grid::uniform((0.0, 1.0), MAX_UNIFORM_STAGES + 1).is_err());
        assert_eq!(Grid::uniform((0.0, 1.0), 3).unwrap().points().len(), 4);
    }

    #[test]
    fn uniform_grid_matches_linspace() {
        let g = Grid::uniform((0.0, 1.0), 10).unwrap();
        assert_eq!(g.points().len(), 11);
        assert_eq!(g.points()[3], 3.0 * 0.1);
        assert_eq!(g.points()[10], 1.0);
        assert!(Grid::uniform((0.0, 1.0), 0).is_err());
        assert!(Grid::uniform((1.0, 1.0), 3).is_err());
    }

    #[test]
    fn uniform_grids_on_a_path_get_its_breakpoints() {
        struct Cornered;
        impl Path for Cornered {
            fn dof(&self) -> usize {
                1
            }
            fn domain(&self) -> (Real, Real) {
                (0.0, 2.0)
            }
            fn eval(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
                q[0] = s.min(0.7) - (s - 0.7).max(0.0);
                dq[0] = if s < 0.7 { 1.0 } else { -1.0 };
                ddq[0] = 0.0;
            }
            fn breakpoints(&self) -> Vec<Real> {
                vec![0.7, 1.0]
            }
        }
        let g = Grid::uniform_with_breakpoints(&Cornered, 4).unwrap();
        // 1.0 is a gridpoint already; 0.7 is added.
        assert_eq!(g.points(), &[0.0, 0.5, 0.7, 1.0, 1.5, 2.0]);
        assert_eq!(g.stages(), 5);
        assert!(Grid::uniform_with_breakpoints(&Cornered, 0).is_err());
    }

    #[test]
    fn user_grids_must_increase() {
        assert!(Grid::from_points(vec![0.0, 0.5, 0.5, 1.0]).is_err());
        assert!(Grid::from_points(vec![0.0]).is_err());
        assert!(Grid::from_points(vec![0.0, Real::NAN]).is_err());
        let g = Grid::from_points(vec![0.0, 0.2, 1.0]).unwrap();
        let h = g.with_points(&[0.5, 0.2, 2.0]).unwrap();
        assert_eq!(h.points(), &[0.0, 0.2, 0.5, 1.0]);
    }
}
