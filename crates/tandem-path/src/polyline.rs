//! Polylines: sharp corners, or corners smoothed by a circular blend or by a pair of clothoids
//! (Jouaneh et al.'s "double clothoid" corner).

use crate::Real;
use crate::cartesian::{CartesianPath, CartesianPoint, GEOMETRY_TOLERANCE, check_point};
use crate::error::{PathError, Result};
use crate::fresnel::fresnel;
use crate::path::clamp;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// How a polyline's interior corners are treated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CornerBlend {
    /// No blend: the path stops turning at the vertex; `p'` jumps there (a breakpoint).
    Sharp,
    /// A circular arc of `radius` (m) tangent to both segments. Curvature jumps from 0 to
    /// `1/radius` at the tangent points (breakpoints: `p''` jumps, `p'` is continuous).
    Circular {
        /// Arc radius (m), > 0.
        radius: Real,
    },
    /// A symmetric pair of clothoids (Euler spirals): the curvature grows linearly with arc
    /// length `sigma` from 0 at the first tangent point, `kappa = k sigma`, up to `k L` at the
    /// corner's bisector, and falls back to 0 at the second tangent point. `k` is Jouaneh et al.'s
    /// *sharpness* (1/m^2). Each clothoid has length `L = sqrt(delta / k)` and turns by
    /// `delta / 2`, `delta` being the corner's deflection (pi minus the corner angle). The path
    /// is C2 (curvature continuous): no breakpoints.
    Clothoid {
        /// Sharpness `k = d kappa / d sigma` (1/m^2), > 0.
        sharpness: Real,
    },
}

/// Sharpness (1/m^2) of a clothoid pair of total length `pair_length` (m) turning a corner of
/// deflection `deflection` (rad): `k = delta / L^2` with `L = pair_length / 2`. This is how seed
/// 002 obtained its sharpness values (corner angle and clothoid-pair arc length given).
pub fn clothoid_sharpness(deflection: Real, pair_length: Real) -> Real {
    let l = 0.5 * pair_length;
    deflection / (l * l)
}

/// The three vertices of a symmetric corner path (Jouaneh et al.'s corner paths): two legs of length
/// `total_length / 2` (m) meeting at `corner` with interior angle `corner_angle` (rad, in
/// (0, pi)). `opening` points from the corner into the angle (along its bisector) and `normal` is
/// the plane's normal; the path starts on the `-(normal x opening)` side.
pub fn symmetric_corner(
    corner: Vector3<Real>,
    corner_angle: Real,
    total_length: Real,
    opening: Vector3<Real>,
    normal: Vector3<Real>,
) -> Result<[Vector3<Real>; 3]> {
    check_point("corner", 0, &corner)?;
    if !(corner_angle > 0.0 && corner_angle < PI) {
        return Err(PathError::BadParameter {
            what: "corner_angle",
            value: corner_angle,
            reason: "must be in (0, pi) rad".into(),
        });
    }
    if !(total_length > GEOMETRY_TOLERANCE && total_length.is_finite()) {
        return Err(PathError::BadParameter {
            what: "total_length",
            value: total_length,
            reason: "must be positive (m)".into(),
        });
    }
    let o = opening.try_normalize(GEOMETRY_TOLERANCE);
    let side = o.and_then(|o| normal.cross(&o).try_normalize(1e-9));
    let (Some(o), Some(side)) = (o, side) else {
        return Err(PathError::Degenerate {
            what: "corner directions",
            index: 0,
            reason: "opening is zero or parallel to normal".into(),
        });
    };
    let h = 0.5 * total_length;
    let (sn, cs) = (0.5 * corner_angle).sin_cos();
    Ok([
        corner + (o * cs - side * sn) * h,
        corner,
        corner + (o * cs + side * sn) * h,
    ])
}

/// One arc-length parameterized piece.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Segment {
    /// `a + sigma u`.
    Line { a: Vector3<Real>, u: Vector3<Real> },
    /// `c + r (cos(sigma/r) e1 + sin(sigma/r) e2)`.
    Circle {
        c: Vector3<Real>,
        r: Real,
        e1: Vector3<Real>,
        e2: Vector3<Real>,
    },
    /// Clothoid with curvature `k sigma` from `t` along `u`, turning towards `m`.
    ClothoidOut {
        t: Vector3<Real>,
        u: Vector3<Real>,
        m: Vector3<Real>,
        k: Real,
    },
    /// Mirror clothoid of length `len` ending at `t` along `u` (curvature `k (len - sigma)`),
    /// turning towards `m`.
    ClothoidIn {
        t: Vector3<Real>,
        u: Vector3<Real>,
        m: Vector3<Real>,
        k: Real,
        len: Real,
    },
}

/// Local clothoid coordinates `(X, Y) = (int_0^sigma cos(k t^2/2), int_0^sigma sin(k t^2/2))`.
fn clothoid_xy(k: Real, sigma: Real) -> (Real, Real) {
    let a = (PI / k).sqrt();
    let (s, c) = fresnel(sigma / a);
    (a * c, a * s)
}

impl Segment {
    /// Position, unit tangent and curvature vector `dt/dsigma` at arc length `sigma`.
    fn eval(&self, sigma: Real) -> (Vector3<Real>, Vector3<Real>, Vector3<Real>) {
        match *self {
            Segment::Line { a, u } => (a + u * sigma, u, Vector3::zeros()),
            Segment::Circle { c, r, e1, e2 } => {
                let (sn, cs) = (sigma / r).sin_cos();
                let radial = e1 * cs + e2 * sn;
                (c + radial * r, e2 * cs - e1 * sn, -radial / r)
            }
            Segment::ClothoidOut { t, u, m, k } => {
                let (x, y) = clothoid_xy(k, sigma);
                let phi = 0.5 * k * sigma * sigma;
                let (sn, cs) = phi.sin_cos();
                (
                    t + u * x + m * y,
                    u * cs + m * sn,
                    (m * cs - u * sn) * (k * sigma),
                )
            }
            Segment::ClothoidIn { t, u, m, k, len } => {
                let tau = len - sigma;
                let (x, y) = clothoid_xy(k, tau);
                let phi = 0.5 * k * tau * tau;
                let (sn, cs) = phi.sin_cos();
                (
                    t - u * x + m * y,
                    u * cs - m * sn,
                    (u * sn + m * cs) * (k * tau),
                )
            }
        }
    }
}

/// A polyline through vertices, with sharp or blended interior corners, parameterized
/// proportionally to arc length on `[0, 1]` (`|p'| = length()`).
///
/// With [`CornerBlend::Sharp`] the path passes through every vertex and the interior vertices
/// are breakpoints (`p'` jumps). With a blend, each interior corner is replaced by the blend
/// tangent to both adjacent segments; the path then passes through the first and last vertex
/// only. Collinear interior vertices need no blend and are skipped.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    segments: Vec<Segment>,
    /// Arc length at the start of each segment, plus the total at the end.
    starts: Vec<Real>,
    breakpoints: Vec<Real>,
    vertices: Vec<Vector3<Real>>,
    blend: CornerBlend,
}

impl Polyline {
    /// Sharp-cornered polyline through `vertices` (>= 2, consecutive ones distinct).
    pub fn sharp(vertices: &[Vector3<Real>]) -> Result<Self> {
        Self::new(vertices, CornerBlend::Sharp)
    }

    /// Polyline through `vertices` (>= 2, consecutive ones distinct) with every interior corner
    /// treated by `blend`. A blend needs `d_i + d_(i+1) <= |V_(i+1) - V_i|` for the tangent
    /// distances `d_i` of adjacent corners, else [`PathError::BlendTooLarge`].
    pub fn new(vertices: &[Vector3<Real>], blend: CornerBlend) -> Result<Self> {
        if vertices.len() < 2 {
            return Err(PathError::TooFewPoints {
                what: "vertices",
                got: vertices.len(),
                min: 2,
            });
        }
        for (i, v) in vertices.iter().enumerate() {
            check_point("vertices", i, v)?;
        }
        for i in 1..vertices.len() {
            if (vertices[i] - vertices[i - 1]).norm() <= GEOMETRY_TOLERANCE {
                return Err(PathError::Degenerate {
                    what: "vertices",
                    index: i,
                    reason: format!("coincides with vertex {}", i - 1),
                });
            }
        }
        match blend {
            CornerBlend::Sharp => {}
            CornerBlend::Circular { radius } => {
                if !(radius.is_finite() && radius > GEOMETRY_TOLERANCE) {
                    return Err(PathError::BadParameter {
                        what: "radius",
                        value: radius,
                        reason: "must be positive and finite (m)".into(),
                    });
                }
            }
            CornerBlend::Clothoid { sharpness } => {
                if !(sharpness.is_finite() && sharpness > 0.0) {
                    return Err(PathError::BadParameter {
                        what: "sharpness",
                        value: sharpness,
                        reason: "must be positive and finite (1/m^2)".into(),
                    });
                }
            }
        }
        let nv = vertices.len();
        // Per corner: tangent distance and data.
        struct Corner {
            d: Real,
            u1: Vector3<Real>,
            u2: Vector3<Real>,
            m1: Vector3<Real>,
            m2: Vector3<Real>,
            delta: Real,
        }
        let mut corners: Vec<Option<Corner>> = (0..nv).map(|_| None).collect();
        if blend != CornerBlend::Sharp {
            for i in 1..nv - 1 {
                let u1 = (vertices[i] - vertices[i - 1]).normalize();
                let u2 = (vertices[i + 1] - vertices[i]).normalize();
                let cross = u1.cross(&u2);
                let delta = cross.norm().atan2(u1.dot(&u2));
                if delta <= 1e-12 {
                    continue;
                }
                if delta >= PI - 1e-9 {
                    return Err(PathError::Degenerate {
                        what: "vertices",
                        index: i,
                        reason: "the path reverses at this corner; no blend fits".into(),
                    });
                }
                let n = cross.normalize();
                let d = match blend {
                    CornerBlend::Circular { radius } => radius * (0.5 * delta).tan(),
                    CornerBlend::Clothoid { sharpness } => {
                        let len = (delta / sharpness).sqrt();
                        let (x, y) = clothoid_xy(sharpness, len);
                        x + y * (0.5 * delta).tan()
                    }
                    CornerBlend::Sharp => 0.0,
                };
                corners[i] = Some(Corner {
                    d,
                    u1,
                    u2,
                    m1: n.cross(&u1),
                    m2: n.cross(&u2),
                    delta,
                });
            }
            let dist = |c: &Option<Corner>| c.as_ref().map_or(0.0, |c| c.d);
            for i in 1..nv - 1 {
                if let Some(c) = &corners[i] {
                    let before = (vertices[i] - vertices[i - 1]).norm() - dist(&corners[i - 1]);
                    let after = (vertices[i + 1] - vertices[i]).norm() - dist(&corners[i + 1]);
                    let available = before.min(after);
                    if c.d > available * (1.0 + 1e-12) {
                        return Err(PathError::BlendTooLarge {
                            corner: i,
                            needed: c.d,
                            available,
                        });
                    }
                }
            }
        }
        let mut segments = Vec::new();
        let mut lengths = Vec::new();
        let push_line = |segments: &mut Vec<Segment>,
                         lengths: &mut Vec<Real>,
                         a: Vector3<Real>,
                         b: Vector3<Real>| {
            let l = (b - a).norm();
            if l > GEOMETRY_TOLERANCE {
                segments.push(Segment::Line { a, u: (b - a) / l });
                lengths.push(l);
            }
        };
        let mut from = vertices[0];
        for i in 1..nv {
            match (&corners[i], i < nv - 1) {
                (Some(c), true) => {
                    let t1 = vertices[i] - c.u1 * c.d;
                    let t2 = vertices[i] + c.u2 * c.d;
                    push_line(&mut segments, &mut lengths, from, t1);
                    match blend {
                        CornerBlend::Circular { radius } => {
                            let center = t1 + c.m1 * radius;
                            segments.push(Segment::Circle {
                                c: center,
                                r: radius,
                                e1: -c.m1,
                                e2: c.u1,
                            });
                            lengths.push(radius * c.delta);
                        }
                        CornerBlend::Clothoid { sharpness } => {
                            let len = (c.delta / sharpness).sqrt();
                            segments.push(Segment::ClothoidOut {
                                t: t1,
                                u: c.u1,
                                m: c.m1,
                                k: sharpness,
                            });
                            lengths.push(len);
                            segments.push(Segment::ClothoidIn {
                                t: t2,
                                u: c.u2,
                                m: c.m2,
                                k: sharpness,
                                len,
                            });
                            lengths.push(len);
                        }
                        CornerBlend::Sharp => {}
                    }
                    from = t2;
                }
                _ => {
                    push_line(&mut segments, &mut lengths, from, vertices[i]);
                    from = vertices[i];
                }
            }
        }
        let mut starts = Vec::with_capacity(lengths.len() + 1);
        let mut acc = 0.0;
        starts.push(0.0);
        for l in &lengths {
            acc += l;
            starts.push(acc);
        }
        let mut path = Self {
            segments,
            starts,
            breakpoints: Vec::new(),
            vertices: vertices.to_vec(),
            blend,
        };
        path.breakpoints = path.find_breakpoints();
        Ok(path)
    }

    fn find_breakpoints(&self) -> Vec<Real> {
        let total = self.length();
        let mut out = Vec::new();
        for i in 1..self.segments.len() {
            let sigma_end = self.starts[i] - self.starts[i - 1];
            let (_, t0, k0) = self.segments[i - 1].eval(sigma_end);
            let (_, t1, k1) = self.segments[i].eval(0.0);
            let curvature_scale = k0.norm().max(k1.norm()).max(1.0 / total);
            if (t0 - t1).norm() > 1e-9 || (k0 - k1).norm() > 1e-9 * curvature_scale {
                out.push(self.starts[i] / total);
            }
        }
        out
    }

    /// Total arc length (m).
    pub fn length(&self) -> Real {
        self.starts[self.starts.len() - 1]
    }

    /// The vertices given.
    pub fn vertices(&self) -> &[Vector3<Real>] {
        &self.vertices
    }

    /// The corner treatment.
    pub fn blend(&self) -> CornerBlend {
        self.blend
    }

    /// Number of arc-length pieces (lines, arcs, clothoids).
    pub fn pieces(&self) -> usize {
        self.segments.len()
    }

    fn eval_at(&self, s: Real, left: bool) -> CartesianPoint {
        let total = self.length();
        let s = clamp(s, 0.0, 1.0);
        let mut sigma = s * total;
        // Snap to a piece boundary within rounding, so that a breakpoint value s gives exactly
        // the one-sided limit asked for.
        let near = self.starts.partition_point(|&x| x < sigma);
        for j in [near.saturating_sub(1), near.min(self.starts.len() - 1)] {
            if (self.starts[j] - sigma).abs() <= 8.0 * Real::EPSILON * total {
                sigma = self.starts[j];
            }
        }
        let m = self.segments.len();
        let i = if left {
            self.starts.partition_point(|&x| x < sigma)
        } else {
            self.starts.partition_point(|&x| x <= sigma)
        };
        let i = i.saturating_sub(1).min(m - 1);
        let local = (sigma - self.starts[i]).clamp(0.0, self.starts[i + 1] - self.starts[i]);
        let (p, t, k) = self.segments[i].eval(local);
        CartesianPoint {
            p,
            dp: t * total,
            ddp: k * (total * total),
        }
    }
}

impl CartesianPath for Polyline {
    fn eval(&self, s: Real) -> CartesianPoint {
        self.eval_at(s, false)
    }
    fn eval_left(&self, s: Real) -> CartesianPoint {
        self.eval_at(s, true)
    }
    fn breakpoints(&self) -> Vec<Real> {
        self.breakpoints.clone()
    }
}
