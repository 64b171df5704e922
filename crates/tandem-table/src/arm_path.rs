//! The robot's joint path in closed form: a yaw-pitch-pitch arm's inverse kinematics evaluated
//! exactly at every `s` the planner asks for.

use crate::Real;
use std::sync::Arc;
use tandem_path::{CartesianPath, IkSolver, Path, PathError, YawPitchPitch, YppIk};

/// Smallest singular value of the arm's Jacobian accepted along a path (same default as
/// `tandem_path::LiftOptions::singular_tolerance`).
pub const SINGULAR_TOLERANCE: Real = 1e-6;

/// Largest change of a joint angle (rad) between two consecutive check samples before the
/// closed form is said to have switched branches.
pub const BRANCH_JUMP: Real = 1.0;

/// Uniform samples [`ArmJointPath::check`] visits besides the planner's grid.
pub const CHECK_SAMPLES: usize = 201;

/// Joint angles (rad), `q'`, `q''` (3 each) and the Jacobian's smallest singular value at one
/// `s`.
pub type ArmPoint = ([Real; 3], [Real; 3], [Real; 3], Real);

/// The joint path `q(s)` of a [`YawPitchPitch`] arm whose tool point follows a Cartesian path,
/// solved in closed form at every `s` (no interpolation: `q`, `q'` and `q''` are exact, `q'`
/// and `q''` from the Jacobian relations `J q' = p'`, `J q'' = p'' - J' q'`).
///
/// Angles are the `2 pi`-equivalents nearest to the solution at `s = 0`, on the arm's elbow
/// branch. Because [`Path::eval`] cannot fail, a target out of reach or a singular point gives
/// NaN there: call [`ArmJointPath::check`] first (the planning functions of this crate do),
/// which reports the first failing `s`.
#[derive(Clone)]
pub struct ArmJointPath {
    ik: YppIk,
    tool: Arc<dyn CartesianPath>,
    reference: [Real; 3],
}

impl std::fmt::Debug for ArmJointPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ArmJointPath")
            .field("arm", self.ik.arm())
            .field("reference", &self.reference)
            .finish_non_exhaustive()
    }
}

impl ArmJointPath {
    /// The joint path of `arm` with its tool point on `tool`. Errors: the start of the path is
    /// out of reach.
    pub fn new(arm: YawPitchPitch, tool: Arc<dyn CartesianPath>) -> Result<Self, PathError> {
        let ik = arm.ik(tool.clone());
        let mut q = [0.0; 3];
        ik.solve(&mut (), 0.0, &[0.0; 3], &mut q)?;
        Ok(Self {
            ik,
            tool,
            reference: q,
        })
    }

    /// The arm.
    pub fn arm(&self) -> &YawPitchPitch {
        self.ik.arm()
    }

    /// The tool path.
    pub fn tool(&self) -> &Arc<dyn CartesianPath> {
        &self.tool
    }

    /// Joint angles (rad), `q'` and `q''` at `s` (limits from the left when `left`), or why
    /// they cannot be computed.
    pub fn try_eval(&self, s: Real, left: bool) -> Result<ArmPoint, PathError> {
        let mut q = [0.0; 3];
        let (mut dq, mut ddq) = ([0.0; 3], [0.0; 3]);
        self.ik.solve(&mut (), s, &self.reference, &mut q)?;
        let sigma = self.ik.rates(&mut (), s, left, &q, &mut dq, &mut ddq)?;
        Ok((q, dq, ddq, sigma))
    }

    /// Checks that the path can be followed: every `s` of `extra` (e.g. the planner's grid) and
    /// [`CHECK_SAMPLES`] uniform samples in reach, the Jacobian's smallest singular value at
    /// least [`SINGULAR_TOLERANCE`], and no joint jumping by more than [`BRANCH_JUMP`] between
    /// consecutive samples. The error names the first failing `s`.
    pub fn check(&self, extra: &[Real]) -> Result<(), PathError> {
        let mut s: Vec<Real> = (0..CHECK_SAMPLES)
            .map(|k| k as Real / (CHECK_SAMPLES - 1) as Real)
            .chain(extra.iter().copied())
            .chain(self.tool.breakpoints())
            .collect();
        s.sort_by(Real::total_cmp);
        s.dedup();
        let mut previous: Option<[Real; 3]> = None;
        for &si in &s {
            if !si.is_finite() {
                return Err(PathError::BadParameter {
                    what: "path parameter",
                    value: si,
                    reason: "must be finite".into(),
                });
            }
            let (q, _, _, sigma) = self.try_eval(si, false)?;
            if si > 0.0 {
                let (_, _, _, sl) = self.try_eval(si, true)?;
                if sl < SINGULAR_TOLERANCE {
                    return Err(PathError::Singular {
                        s: si,
                        sigma_min: sl,
                        tolerance: SINGULAR_TOLERANCE,
                    });
                }
            }
            if sigma < SINGULAR_TOLERANCE {
                return Err(PathError::Singular {
                    s: si,
                    sigma_min: sigma,
                    tolerance: SINGULAR_TOLERANCE,
                });
            }
            if let Some(p) = previous {
                for j in 0..3 {
                    if (q[j] - p[j]).abs() > BRANCH_JUMP {
                        return Err(PathError::LostPath {
                            s: si,
                            reason: format!(
                                "joint {j} jumps by {:.3} rad between samples (a branch change)",
                                q[j] - p[j]
                            ),
                        });
                    }
                }
            }
            previous = Some(q);
        }
        Ok(())
    }

    fn fill(&self, s: Real, left: bool, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        match self.try_eval(s, left) {
            Ok((a, b, c, _)) => {
                q[..3].copy_from_slice(&a);
                dq[..3].copy_from_slice(&b);
                ddq[..3].copy_from_slice(&c);
            }
            Err(_) => {
                for v in q.iter_mut().chain(dq.iter_mut()).chain(ddq.iter_mut()) {
                    *v = Real::NAN;
                }
            }
        }
    }
}

impl Path for ArmJointPath {
    fn dof(&self) -> usize {
        3
    }

    fn domain(&self) -> (Real, Real) {
        (0.0, 1.0)
    }

    fn eval(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        let s = if s.is_nan() { s } else { s.clamp(0.0, 1.0) };
        self.fill(s, s >= 1.0, q, dq, ddq)
    }

    fn eval_left(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        let s = if s.is_nan() { s } else { s.clamp(0.0, 1.0) };
        self.fill(s, s > 0.0, q, dq, ddq)
    }

    fn breakpoints(&self) -> Vec<Real> {
        self.tool.breakpoints()
    }
}
