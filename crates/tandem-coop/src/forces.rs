//! How the arms may share the object's load: the force model (specified internal forces with
//! load shares, or free internal forces) and limits on the internal forces (Moon & Ahmad,
//! section 3.2, equation (8)).

use crate::Real;
use crate::error::{CoopError, Result, check_finite};
use nalgebra::{DMatrix, DVector, Vector6};

/// Which wrench components the problem has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum WrenchSpace {
    /// Motion in the world x-y plane: forces `fx`, `fy` and the moment `mz` (3 components).
    Planar,
    /// Spatial motion: `fx, fy, fz, mx, my, mz` (6 components).
    Spatial,
}

impl WrenchSpace {
    /// Indices of the used components in a 6-vector `(fx, fy, fz, mx, my, mz)`.
    pub fn components(self) -> &'static [usize] {
        match self {
            WrenchSpace::Planar => &[0, 1, 5],
            WrenchSpace::Spatial => &[0, 1, 2, 3, 4, 5],
        }
    }

    /// Number of used components (3 or 6).
    pub fn len(self) -> usize {
        self.components().len()
    }

    /// Always false (there is at least one component); for clippy's `len_without_is_empty`.
    pub fn is_empty(self) -> bool {
        false
    }

    /// Number of force components a soft point contact transmits (2 or 3).
    pub fn force_len(self) -> usize {
        match self {
            WrenchSpace::Planar => 2,
            WrenchSpace::Spatial => 3,
        }
    }
}

/// How the end-effector wrenches `F_i` (at the object's centre of mass, world axes) are related
/// to the wrench `P` the object's motion requires.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ForceModel {
    /// Specified internal forces (Moon & Ahmad's OLD model, equation (20), and docs/coop.md's
    /// reading of "zero internal forces"): `F_i = alpha_i P + F_Ii` with load shares
    /// `alpha_i >= 0`, `sum alpha_i = 1`, and given internal wrenches `F_Ii` (object axes, at the
    /// centre of mass: force (N) then moment (N m); they must sum to zero). An empty list means
    /// zero internal forces. Needs rigid grasps.
    Shares {
        /// Internal wrench of each arm (length = number of arms, or empty for zero).
        internal: Vec<Vector6<Real>>,
    },
    /// Only the object equation `sum_i F_i = P` binds the forces: the internal forces are free
    /// (within the [`ForceLimit`]s, if any). This is the paper's LPP.
    Free,
}

impl ForceModel {
    /// Zero internal forces: `F_i = alpha_i P`.
    pub fn zero_internal() -> Self {
        ForceModel::Shares {
            internal: Vec::new(),
        }
    }

    /// Whether this is the share model.
    pub fn is_shares(&self) -> bool {
        matches!(self, ForceModel::Shares { .. })
    }

    /// The internal wrench of arm `i` (zero when none were given).
    pub fn internal(&self, i: usize) -> Vector6<Real> {
        match self {
            ForceModel::Shares { internal } => internal.get(i).copied().unwrap_or_default(),
            ForceModel::Free => Vector6::zeros(),
        }
    }

    /// Checks the internal wrenches: one per arm (or none), finite, summing to zero (to 1e-9 of
    /// their size).
    pub fn validate(&self, arms: usize) -> Result<()> {
        if let ForceModel::Shares { internal } = self {
            if internal.is_empty() {
                return Ok(());
            }
            if internal.len() != arms {
                return Err(CoopError::Dimension {
                    what: "internal_forces.specified".into(),
                    expected: arms,
                    got: internal.len(),
                });
            }
            for (i, w) in internal.iter().enumerate() {
                check_finite(&format!("internal_forces.specified[{i}]"), w.as_slice())?;
            }
            let sum: Vector6<Real> = internal.iter().sum();
            let scale = internal.iter().map(|w| w.amax()).fold(1.0, Real::max);
            if sum.amax() > 1e-9 * scale {
                return Err(CoopError::InconsistentGrasp {
                    grasp: "internal_forces".into(),
                    reason: format!(
                        "specified internal wrenches must cancel (sum to zero); their sum is {:?}",
                        sum.as_slice()
                    ),
                });
            }
        }
        Ok(())
    }
}

/// A component of an arm's wrench (at the object's centre of mass) that a [`ForceLimit`]
/// bounds: the force along the path's tangent, normal or binormal (`e_t`, `e_n`, `e_b`), or the
/// moment about a world axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Component {
    /// `e_t . f_i`, with `e_t` the unit tangent of the centre of mass's path (N).
    Tangent,
    /// `e_n . f_i`: in the plane, `e_n = z x e_t`; in space, the principal normal (or, on
    /// straight stretches, the component of "up" (`-g`) normal to `e_t`) (N).
    Normal,
    /// `e_b . f_i`, `e_b = e_t x e_n` (N).
    Binormal,
    /// Moment about the world x axis through the centre of mass (N m).
    MomentX,
    /// Moment about the world y axis (N m).
    MomentY,
    /// Moment about the world z axis (N m).
    MomentZ,
}

impl Component {
    /// All components, in the order tangent, normal, binormal, moment x, y, z.
    pub const ALL: [Component; 6] = [
        Component::Tangent,
        Component::Normal,
        Component::Binormal,
        Component::MomentX,
        Component::MomentY,
        Component::MomentZ,
    ];

    /// Snake-case name (`"normal"`, `"moment_z"`).
    pub fn name(self) -> &'static str {
        match self {
            Component::Tangent => "tangent",
            Component::Normal => "normal",
            Component::Binormal => "binormal",
            Component::MomentX => "moment_x",
            Component::MomentY => "moment_y",
            Component::MomentZ => "moment_z",
        }
    }

    /// Index in [`Component::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Whether the component exists in `space` (planar problems have no binormal force and no
    /// moments about x and y).
    pub fn exists_in(self, space: WrenchSpace) -> bool {
        match space {
            WrenchSpace::Spatial => true,
            WrenchSpace::Planar => !matches!(
                self,
                Component::Binormal | Component::MomentX | Component::MomentY
            ),
        }
    }
}

/// A limit `lo <= component <= hi` on the wrench of one arm (or of every arm), equation (8).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceLimit {
    /// The arm (index), or `None` for every arm.
    pub arm: Option<usize>,
    /// The bounded component.
    pub component: Component,
    /// Lower bound (N or N m; may be `-inf`).
    pub lo: Real,
    /// Upper bound (N or N m; may be `+inf`).
    pub hi: Real,
}

impl ForceLimit {
    /// Checks the bounds (not NaN, `lo <= hi`) and the arm index.
    pub fn validate(&self, index: usize, arms: usize, space: WrenchSpace) -> Result<()> {
        let what = format!(
            "internal_forces.limits[{index}] ({})",
            self.component.name()
        );
        if self.lo.is_nan() || self.hi.is_nan() || self.lo > self.hi {
            return Err(CoopError::BadValue {
                what,
                value: if self.lo.is_nan() { self.lo } else { self.hi },
                reason: format!("need lo <= hi, got [{}, {}]", self.lo, self.hi),
            });
        }
        if let Some(a) = self.arm
            && a >= arms
        {
            return Err(CoopError::BadValue {
                what,
                value: a as Real,
                reason: format!("arm index out of range (the system has {arms} arms)"),
            });
        }
        if !self.component.exists_in(space) && (self.lo > 0.0 || self.hi < 0.0) {
            return Err(CoopError::BadValue {
                what,
                value: if self.lo > 0.0 { self.lo } else { self.hi },
                reason: "this component is always zero in a planar problem, so its limits must contain 0".into(),
            });
        }
        Ok(())
    }
}

/// Chooses `k` columns of the grasp matrix that span its range (greedy, in column order): the
/// variables eliminated with the object equation.
pub(crate) fn pivot_columns(g: &DMatrix<Real>) -> Option<Vec<usize>> {
    let k = g.nrows();
    let mut basis: Vec<DVector<Real>> = Vec::with_capacity(k);
    let mut cols = Vec::with_capacity(k);
    for j in 0..g.ncols() {
        let mut v = g.column(j).clone_owned();
        let norm = v.norm();
        if norm <= 1e-12 {
            continue;
        }
        for b in &basis {
            let d = b.dot(&v);
            v -= b * d;
        }
        if v.norm() > 1e-6 * norm {
            let n = v.norm();
            basis.push(v / n);
            cols.push(j);
            if cols.len() == k {
                return Some(cols);
            }
        }
    }
    None
}
