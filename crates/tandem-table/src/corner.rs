//! Jouaneh et al.'s sharp-corner strategy: the robot follows a smoothed corner (a clothoid pair) and
//! the table moves along the straight tangent, so that the tool's path relative to the table
//! keeps the sharp corner.
//!
//! # Geometry
//!
//! The relative path is a sharp corner `S -> V -> E` (legs of directions `d1 = (V - S) / |V - S|`
//! and `d2 = (E - V) / |E - V|`, interior angle `2 h`), in a horizontal plane. Let `e_v` be the
//! unit bisector pointing from inside the angle to the vertex and `e_t = (d1 + d2) / |d1 + d2|`
//! the direction of travel at the vertex (`d1 . e_v = cos h`). The table moves along `e_t` only
//! (the paper: "the table motion along the tangent path is one dimensional"), so at every
//! instant the robot's tool and the relative point have the same coordinate along `e_v`: the
//! robot's path must reach the vertex's `e_v` coordinate exactly at its apex.
//!
//! The robot's path `C` is therefore the polyline `S -> V_R -> E_R` with a clothoid blend of
//! sharpness `k` at `V_R`, where `V_R = V + lambda d1` lies on the first leg's line beyond the
//! vertex and the second leg is parallel to the relative one: `E_R = E + lambda (d1 + d2)`.
//! `lambda = e / cos h`, `e` being the blend's inset (the distance from its vertex to its apex
//! along the bisector, which depends only on `k` and the angle). The robot starts on the
//! relative path (the table at rest at its start), leaves it where the blend begins, passes its
//! apex at the vertex's `e_v` coordinate and ends `Delta = 2 lambda sin h` further along `e_t`;
//! the table travels `Delta` along `e_t` in one direction.
//!
//! Parameter: `s` in `[0, 1]` proportional to the robot path's arc length. With
//! `u(s) = (C(s) - V) . e_v <= 0`, the relative point is `R(s) = V + (u / cos h) d1` before the
//! apex `s_apex` and `R(s) = V - (u / cos h) d2` after it, and the table's displacement is
//! `D(s) = C(s) - R(s)` (along `e_t`). At the apex `u' = 0`: the relative speed is zero at the
//! vertex while the robot keeps moving (Jouaneh, Dornfeld & Tomizuka, Figure 12 and 13); `D'` is continuous there and
//! `D''` jumps (a breakpoint of the table path, not a corner).

use crate::Real;
use crate::error::{Result, TableError};
use nalgebra::Vector3;
use std::sync::Arc;
use tandem_path::{CartesianPath, CartesianPoint, CornerBlend, Path, PathError, Polyline};

/// Geometry tolerance of the corner checks (m).
pub const CORNER_TOLERANCE: Real = 1e-9;

/// Jouaneh et al.'s sharp-corner strategy for one corner and one sharpness (module docs).
#[derive(Clone, Debug)]
pub struct SharpCorner {
    vertices: [Vector3<Real>; 3],
    sharpness: Real,
    robot: Arc<Polyline>,
    d1: Vector3<Real>,
    d2: Vector3<Real>,
    e_v: Vector3<Real>,
    cos_h: Real,
    s_apex: Real,
    lambda: Real,
}

impl SharpCorner {
    /// The strategy for the relative corner `vertices = [S, V, E]` (m, one horizontal plane) with
    /// a clothoid pair of sharpness `sharpness` (1/m^2, > 0) on the robot's path. Errors: points
    /// not in one horizontal plane, a straight or reversing corner, a blend that does not fit.
    pub fn new(vertices: [Vector3<Real>; 3], sharpness: Real) -> Result<Self> {
        if !(sharpness.is_finite() && sharpness > 0.0) {
            return Err(TableError::BadValue {
                what: "sharpness".into(),
                value: sharpness,
                reason: "must be finite and positive (1/m^2)".into(),
            });
        }
        let [s, v, e] = vertices;
        for (k, p) in vertices.iter().enumerate() {
            if p.iter().any(|c| !c.is_finite()) {
                return Err(PathError::NonFinite {
                    what: "corner vertices",
                    index: k,
                    component: 0,
                    value: Real::NAN,
                }
                .into());
            }
            if (p.z - s.z).abs() > CORNER_TOLERANCE {
                return Err(TableError::BadValue {
                    what: format!("corner vertices[{k}].z"),
                    value: p.z,
                    reason: format!(
                        "the table moves in the horizontal plane: every vertex needs z = {} (that of the first)",
                        s.z
                    ),
                });
            }
        }
        let (l1, l2) = ((v - s).norm(), (e - v).norm());
        if l1 <= CORNER_TOLERANCE || l2 <= CORNER_TOLERANCE {
            return Err(PathError::Degenerate {
                what: "corner vertices",
                index: if l1 <= CORNER_TOLERANCE { 1 } else { 2 },
                reason: "coincides with the previous vertex".into(),
            }
            .into());
        }
        let (d1, d2) = ((v - s) / l1, (e - v) / l2);
        let sum = d1 + d2;
        let diff = d1 - d2;
        if sum.norm() < 1e-9 || diff.norm() < 1e-9 {
            return Err(PathError::Degenerate {
                what: "corner vertices",
                index: 1,
                reason: "the path does not turn at the corner (straight) or turns back on itself"
                    .into(),
            }
            .into());
        }
        let e_v = diff.normalize();
        let cos_h = d1.dot(&e_v);
        let blend = CornerBlend::Clothoid { sharpness };
        // The blend's inset along the bisector, on a reference corner with long legs.
        let mut leg = 1.0;
        let inset = loop {
            match Polyline::new(&[v - leg * d1, v, v + leg * d2], blend) {
                Ok(p) => break (v - p.eval(0.5).p).dot(&e_v),
                Err(PathError::BlendTooLarge { needed, .. }) if leg < 1e6 => {
                    leg = 2.0 * needed.max(leg);
                }
                Err(err) => return Err(err.into()),
            }
        };
        let lambda = inset / cos_h;
        let robot = Arc::new(Polyline::new(
            &[s, v + lambda * d1, e + lambda * sum],
            blend,
        )?);
        // The apex: where the robot's velocity along the bisector changes sign.
        let along = |x: Real| robot.eval(x).dp.dot(&e_v);
        let (mut lo, mut hi) = (0.0, 1.0);
        if !(along(lo) > 0.0 && along(hi) < 0.0) {
            return Err(PathError::Degenerate {
                what: "corner vertices",
                index: 1,
                reason: "the smoothed corner has no apex".into(),
            }
            .into());
        }
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if along(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(Self {
            vertices,
            sharpness,
            robot,
            d1,
            d2,
            e_v,
            cos_h,
            s_apex: 0.5 * (lo + hi),
            lambda,
        })
    }

    /// The relative corner `[S, V, E]` (m).
    pub fn vertices(&self) -> [Vector3<Real>; 3] {
        self.vertices
    }

    /// The clothoid sharpness (1/m^2).
    pub fn sharpness(&self) -> Real {
        self.sharpness
    }

    /// The robot's path (the smoothed corner `S -> V_R -> E_R`), `s` proportional to its arc
    /// length.
    pub fn robot_path(&self) -> Arc<Polyline> {
        self.robot.clone()
    }

    /// Length of the robot's path (m).
    pub fn robot_length(&self) -> Real {
        self.robot.length()
    }

    /// Parameter of the apex (where the relative point is at the vertex).
    pub fn apex(&self) -> Real {
        self.s_apex
    }

    /// How far the table travels along the tangent (m), `2 lambda sin h`.
    pub fn table_travel(&self) -> Real {
        self.lambda * (self.d1 + self.d2).norm()
    }

    /// The table's axis path: displacement `D(s)` along x and y (m; 2 coordinates).
    pub fn table_path(self: &Arc<Self>) -> CornerTablePath {
        CornerTablePath(self.clone())
    }

    /// The relative point `R(s) = C(s) - D(s)` and its derivatives (on the sharp corner).
    pub fn relative(&self, s: Real, left: bool) -> CartesianPoint {
        let (c, d) = self.parts(s, left);
        CartesianPoint {
            p: c.p - d.p,
            dp: c.dp - d.dp,
            ddp: c.ddp - d.ddp,
        }
    }

    /// The robot's point `C(s)` and the table displacement `D(s)` (3-vectors, `D` along `e_t`).
    fn parts(&self, s: Real, left: bool) -> (CartesianPoint, CartesianPoint) {
        let c = if left {
            self.robot.eval_left(s)
        } else {
            self.robot.eval(s)
        };
        let v = self.vertices[1];
        let u = (c.p - v).dot(&self.e_v);
        let du = c.dp.dot(&self.e_v);
        let ddu = c.ddp.dot(&self.e_v);
        let first_leg = s < self.s_apex || (left && s <= self.s_apex);
        // R = V + (u / cos h) d1 on the first leg, V - (u / cos h) d2 on the second.
        let dir = if first_leg { self.d1 } else { -self.d2 };
        let r = CartesianPoint {
            p: v + dir * (u / self.cos_h),
            dp: dir * (du / self.cos_h),
            ddp: dir * (ddu / self.cos_h),
        };
        let d = CartesianPoint {
            p: c.p - r.p,
            dp: c.dp - r.dp,
            ddp: c.ddp - r.ddp,
        };
        (c, d)
    }
}

/// The table's path of a [`SharpCorner`]: its x and y displacement (m), a 2-coordinate joint
/// path with one breakpoint at the apex (where `D''` jumps).
#[derive(Clone, Debug)]
pub struct CornerTablePath(Arc<SharpCorner>);

impl CornerTablePath {
    fn fill(&self, s: Real, left: bool, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        let s = if s.is_nan() { s } else { s.clamp(0.0, 1.0) };
        let (_, d) = self.0.parts(s, left);
        for k in 0..2 {
            q[k] = d.p[k];
            dq[k] = d.dp[k];
            ddq[k] = d.ddp[k];
        }
    }
}

impl Path for CornerTablePath {
    fn dof(&self) -> usize {
        2
    }
    fn domain(&self) -> (Real, Real) {
        (0.0, 1.0)
    }
    fn eval(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.fill(s, s >= 1.0, q, dq, ddq)
    }
    fn eval_left(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.fill(s, s > 0.0, q, dq, ddq)
    }
    fn breakpoints(&self) -> Vec<Real> {
        vec![self.0.s_apex]
    }
}

/// The relative path realized by a [`SharpCorner`] (robot minus table): the sharp corner,
/// traversed with zero speed at the vertex.
#[derive(Clone, Debug)]
pub struct CornerRelativePath(pub Arc<SharpCorner>);

impl CartesianPath for CornerRelativePath {
    fn eval(&self, s: Real) -> CartesianPoint {
        self.0.relative(s.clamp(0.0, 1.0), s >= 1.0)
    }
    fn eval_left(&self, s: Real) -> CartesianPoint {
        self.0.relative(s.clamp(0.0, 1.0), s > 0.0)
    }
    fn breakpoints(&self) -> Vec<Real> {
        vec![self.0.s_apex]
    }
}
