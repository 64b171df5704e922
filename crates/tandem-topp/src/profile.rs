//! Planner results: the path-speed profile on the grid, or where and why there is none.

use crate::Real;
use crate::problem::Problem;
use crate::rows::RowId;
use serde::Serialize;

/// The planners.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize, Hash)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Reachability analysis (TOPP-RA).
    Ra,
    /// Phase-plane numerical integration (Bobrow, Shin & McKay).
    Ni,
    /// Dynamic programming over a discretized path speed.
    Dp,
}

impl Method {
    /// Lower-case name (`"ra"`, `"ni"`, `"dp"`).
    pub fn name(self) -> &'static str {
        match self {
            Method::Ra => "ra",
            Method::Ni => "ni",
            Method::Dp => "dp",
        }
    }
}

/// The kind of a switching point of the phase-plane solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SwitchKind {
    /// Maximum acceleration changes to maximum deceleration.
    AccelToDecel,
    /// Deceleration changes back to acceleration where the profile touches the maximum velocity
    /// curve smoothly (tangent point).
    Tangent,
    /// ... at a discontinuity of the maximum velocity curve.
    Discontinuous,
    /// ... at a dynamic singularity (`a(s) = 0` for the binding row).
    Singular,
    /// ... where the profile follows a velocity-type (first-order) limit.
    VelocityLimit,
}

/// A switching point along the path.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SwitchPoint {
    /// Path parameter.
    pub s: Real,
    /// Its kind.
    pub kind: SwitchKind,
}

/// What limits the motion on a stage.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "type")]
pub enum Binding {
    /// A second-order row limits `u` (the robot accelerates or brakes as hard as that limit
    /// allows).
    Row {
        /// The row.
        #[serde(skip)]
        id: RowId,
    },
    /// A first-order (velocity-type) limit holds `x` at its bound.
    Velocity {
        /// The row.
        #[serde(skip)]
        id: RowId,
    },
    /// The profile follows the boundary of what can still be stopped in time (deceleration
    /// ahead) or the end condition.
    Controllability,
    /// Nothing binds (only possible on paths without limits).
    None,
}

/// A path-speed profile on a grid: `x_i = sdot_i^2` at the gridpoints and the constant path
/// acceleration `u_i` of each stage (`x_(i+1) = x_i + 2 (s_(i+1) - s_i) u_i`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Profile {
    /// The planner that made it.
    pub method: Method,
    /// Gridpoints `s_0 < ... < s_N`.
    pub grid: Vec<Real>,
    /// `x_i = sdot_i^2` (length N + 1).
    pub x: Vec<Real>,
    /// `u_i` per stage (length N).
    pub u: Vec<Real>,
    /// Switching points of the solution.
    pub switch_points: Vec<SwitchPoint>,
    /// What binds on each stage (length N).
    pub binding: Vec<Binding>,
    /// RA's controllable sets `[lo, hi]` of `x` per gridpoint (length N + 1); empty for other
    /// planners.
    pub controllable_sets: Vec<[Real; 2]>,
}

impl Profile {
    /// Path speeds `sdot_i = sqrt(x_i)` (length N + 1).
    pub fn sdot(&self) -> Vec<Real> {
        self.x.iter().map(|x| x.max(0.0).sqrt()).collect()
    }

    /// Traversal time `T = sum_i 2 (s_(i+1) - s_i) / (sdot_i + sdot_(i+1))` (s); infinite when
    /// the path speed is zero at both ends of a stage.
    pub fn duration(&self) -> Real {
        let sd = self.sdot();
        (0..self.u.len())
            .map(|i| {
                let v = sd[i] + sd[i + 1];
                if v > 0.0 {
                    2.0 * (self.grid[i + 1] - self.grid[i]) / v
                } else {
                    Real::INFINITY
                }
            })
            .sum()
    }

    /// Times at the gridpoints (length N + 1, starting at 0).
    pub fn times(&self) -> Vec<Real> {
        let sd = self.sdot();
        let mut t = Vec::with_capacity(self.grid.len());
        t.push(0.0);
        for i in 0..self.u.len() {
            let v = sd[i] + sd[i + 1];
            let dt = if v > 0.0 {
                2.0 * (self.grid[i + 1] - self.grid[i]) / v
            } else {
                Real::INFINITY
            };
            t.push(t[i] + dt);
        }
        t
    }

    /// Names of the binding limits per stage (`"joint_torque[j2]"`, `"controllability"`, ...).
    pub fn binding_names(&self, problem: &Problem) -> Vec<String> {
        self.binding
            .iter()
            .map(|b| match b {
                Binding::Row { id } | Binding::Velocity { id } => problem.row_name(*id),
                Binding::Controllability => "controllability".into(),
                Binding::None => "none".into(),
            })
            .collect()
    }
}

/// Where and why a problem has no solution.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Infeasibility {
    /// Path parameter where the planner found out.
    pub s: Real,
    /// Gridpoint index, when the planner works on a grid.
    pub gridpoint: Option<usize>,
    /// The binding constraint's name (`"joint_torque[panda_joint2]"`), when one can be named.
    pub constraint: Option<String>,
    /// A sentence for the user.
    pub message: String,
    /// What causes it and what would make it feasible (see [`crate::diagnose`]); `None` when
    /// not diagnosed.
    pub cause: Option<Box<crate::diagnose::Cause>>,
}

/// The answer of a planner: a profile, or where the problem is infeasible.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// A profile that satisfies every constraint at the gridpoints.
    Solved(Profile),
    /// No profile exists (with this discretization).
    Infeasible(Infeasibility),
}

impl Outcome {
    /// The profile, if solved.
    pub fn profile(&self) -> Option<&Profile> {
        match self {
            Outcome::Solved(p) => Some(p),
            Outcome::Infeasible(_) => None,
        }
    }
}

/// A profile with zero path speed at both ends of a stage never gets across it (an infinite
/// traversal time): on a grid too coarse for the limits (the speed at an inner gridpoint
/// forced to zero) the grid planners can return one. Such an outcome is infeasible on this
/// grid: the infeasibility says which stage and what to try; `None` for any other outcome.
pub fn stalled_stage(outcome: &Outcome) -> Option<Infeasibility> {
    let Outcome::Solved(p) = outcome else {
        return None;
    };
    let stages = p.u.len();
    let i = (0..stages).find(|&i| p.x[i] <= 0.0 && p.x[i + 1] <= 0.0)?;
    let (a, b) = (p.grid[i], p.grid[i + 1]);
    Some(Infeasibility {
        s: a,
        gridpoint: Some(i),
        constraint: None,
        cause: None,
        message: format!(
            "on this grid of {stages} stages the path speed is zero at both ends of stage {i} (s in [{a:.6}, {b:.6}]): the motion would never get across it: the grid is too coarse for the limits there (use more gridpoints), or the limits allow almost no path acceleration at rest (a tiny bound)"
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile(x: Vec<Real>) -> Profile {
        let n = x.len() - 1;
        let grid: Vec<Real> = (0..=n).map(|i| i as Real / n as Real).collect();
        let u = (0..n)
            .map(|i| (x[i + 1] - x[i]) / (2.0 * (grid[i + 1] - grid[i])))
            .collect();
        Profile {
            method: Method::Ra,
            grid,
            x,
            u,
            switch_points: Vec::new(),
            binding: vec![Binding::None; n],
            controllable_sets: Vec::new(),
        }
    }

    #[test]
    fn a_stage_at_rest_at_both_ends_is_a_stall() {
        let moving = Outcome::Solved(profile(vec![0.0, 1.0, 0.5, 0.0]));
        assert!(stalled_stage(&moving).is_none());
        let stalled = Outcome::Solved(profile(vec![0.0, 1.0, 0.0, 0.0, 1.0, 0.0]));
        let inf = stalled_stage(&stalled).unwrap();
        assert_eq!(inf.gridpoint, Some(2));
        assert_eq!(inf.s, 0.4);
        assert!(
            inf.message.contains("stage 2 (s in [0.400000, 0.600000])"),
            "{}",
            inf.message
        );
        assert!(stalled_stage(&Outcome::Infeasible(inf)).is_none());
    }
}
