//! The base: a planar rigid body whose reference point F carries joint 1, moving on a
//! prescribed path with a prescribed time law; its heading follows from the rolling
//! constraint of a differential drive, `xdot sin th0 - ydot cos th0 + L0 th0dot = 0`.

use super::ModelError;
use serde::{Deserialize, Serialize};

/// The path of the point F in the plane (m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BasePath {
    /// Straight line from `from` to `to` (m); the heading has a closed form.
    Line {
        /// Start `[x, y]` (m).
        from: [f64; 2],
        /// End `[x, y]` (m).
        to: [f64; 2],
    },
    /// Polyline through `points` (m, at least 2), by arc length. At a corner the velocity turns
    /// at once unless the time law stops there: the accelerations are those of the segment
    /// being entered (one-sided).
    Polyline {
        /// Vertices `[x, y]` (m).
        points: Vec<[f64; 2]>,
    },
}

/// How far along its path F is at time t.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeLaw {
    /// Rest-to-rest quintic `s(t)/S = 10 tau^3 - 15 tau^4 + 6 tau^5`, `tau = (t - t0) / (tf -
    /// t0)`; F rests at the path's ends before `t0` and after `tf` (s).
    Quintic {
        /// Start time (s).
        t0: f64,
        /// End time (s), > t0.
        tf: f64,
    },
    /// Samples of the travelled fraction of the path `s/S` (dimensionless, 0 = start, 1 = end)
    /// at times `t` (s, increasing), interpolated by a natural cubic spline; no time outside
    /// the samples.
    Samples {
        /// Times (s), strictly increasing, at least 2.
        t: Vec<f64>,
        /// Travelled fraction at each time.
        s: Vec<f64>,
    },
}

/// The description of the base's motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BaseSpec {
    /// A fixed base: F at `[x, y]` (m) with heading `heading` (rad).
    Fixed {
        /// Position `[x, y]` of F (m).
        position: [f64; 2],
        /// Heading th0 (rad).
        heading: f64,
    },
    /// F follows `path` with `law`; the heading from the rolling constraint.
    Path {
        /// The path.
        path: BasePath,
        /// The time law along it.
        law: TimeLaw,
        /// Distance L0 (m, > 0) in the rolling constraint, from the wheel axle to F.
        l0: f64,
        /// Heading at the start (rad).
        heading0: f64,
    },
    /// F at sampled positions `x(t)`, `y(t)` (m) at times `t` (s), interpolated by natural
    /// cubic splines; the heading from the rolling constraint (numerically integrated).
    Samples {
        /// Times (s), strictly increasing, at least 2.
        t: Vec<f64>,
        /// x of F (m) at each time.
        x: Vec<f64>,
        /// y of F (m) at each time.
        y: Vec<f64>,
        /// Distance L0 (m, > 0) in the rolling constraint.
        l0: f64,
        /// Heading at the first time (rad).
        heading0: f64,
    },
}

/// The base at one time: position `[x_F, y_F, th0]` (m, m, rad), its velocity and its
/// acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseState {
    /// `[x_F, y_F, th0]` (m, m, rad).
    pub position: [f64; 3],
    /// `[xdot_F, ydot_F, th0dot]` (m/s, m/s, rad/s).
    pub velocity: [f64; 3],
    /// `[xddot_F, yddot_F, th0ddot]` (m/s^2, m/s^2, rad/s^2).
    pub acceleration: [f64; 3],
}

/// A natural cubic spline through `(t_k, y_k)`.
#[derive(Clone, Debug)]
struct Spline {
    t: Vec<f64>,
    y: Vec<f64>,
    m: Vec<f64>,
}

impl Spline {
    fn new(t: &[f64], y: &[f64]) -> Self {
        let n = t.len();
        let mut m = vec![0.0; n];
        if n > 2 {
            // Tridiagonal system for the second derivatives, natural ends.
            let mut c = vec![0.0; n];
            let mut d = vec![0.0; n];
            for i in 1..n - 1 {
                let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
                let a = h0 / 6.0;
                let b = (h0 + h1) / 3.0;
                let cc = h1 / 6.0;
                let r = (y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0;
                let den = b - a * c[i - 1];
                c[i] = cc / den;
                d[i] = (r - a * d[i - 1]) / den;
            }
            for i in (1..n - 1).rev() {
                m[i] = d[i] - c[i] * m[i + 1];
            }
        }
        Self {
            t: t.to_vec(),
            y: y.to_vec(),
            m,
        }
    }

    fn eval(&self, t: f64) -> (f64, f64, f64) {
        let n = self.t.len();
        let k = self.t[1..n - 1].partition_point(|&v| v <= t);
        let (t0, t1) = (self.t[k], self.t[k + 1]);
        let h = t1 - t0;
        let (a, b) = ((t1 - t) / h, (t - t0) / h);
        let (m0, m1) = (self.m[k], self.m[k + 1]);
        let (y0, y1) = (self.y[k], self.y[k + 1]);
        let y = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let dy = (y1 - y0) / h + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * h / 6.0;
        let ddy = a * m0 + b * m1;
        (y, dy, ddy)
    }
}

/// The prescribed motion of the base, built from a [`BaseSpec`] by [`BaseMotion::new`].
#[derive(Clone, Debug)]
pub struct BaseMotion {
    spec: BaseSpec,
    /// Vertices and cumulative arc lengths of the path (m).
    vertices: Vec<[f64; 2]>,
    arc: Vec<f64>,
    law: Option<Spline>,
    xy: Option<(Spline, Spline)>,
    /// Times (s) where the motion starts and ends.
    span: (f64, f64),
    /// Heading on a uniform grid of `span` (RK4), when there is no closed form.
    heading_grid: Vec<f64>,
}

/// RK4 steps over the span when the heading is integrated numerically.
const HEADING_STEPS: usize = 20_000;

fn check_finite(field: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ModelError::BadValue {
            field: field.into(),
            value: v,
            reason: "must be finite".into(),
        })
    }
}

fn check_times(field: &str, t: &[f64], others: &[(&str, &[f64])]) -> Result<(), ModelError> {
    if t.len() < 2 {
        return Err(ModelError::BadInput(format!(
            "{field} has {} samples; at least 2 are needed",
            t.len()
        )));
    }
    for (name, v) in others {
        if v.len() != t.len() {
            return Err(ModelError::BadInput(format!(
                "{name} has {} samples and {field} {}; they need the same length",
                v.len(),
                t.len()
            )));
        }
        for (k, x) in v.iter().enumerate() {
            check_finite(&format!("{name}[{k}]"), *x)?;
        }
    }
    for k in 0..t.len() {
        check_finite(&format!("{field}[{k}]"), t[k])?;
        if k > 0 && t[k] <= t[k - 1] {
            return Err(ModelError::BadValue {
                field: format!("{field}[{k}]"),
                value: t[k],
                reason: format!("times must increase (previous {})", t[k - 1]),
            });
        }
    }
    Ok(())
}

fn check_l0(l0: f64) -> Result<(), ModelError> {
    if l0.is_finite() && l0 > 0.0 {
        Ok(())
    } else {
        Err(ModelError::BadValue {
            field: "base.l0".into(),
            value: l0,
            reason: "must be a positive finite distance (m)".into(),
        })
    }
}

impl BaseMotion {
    /// Checks the description and prepares the motion (integrating the heading when it has no
    /// closed form).
    pub fn new(spec: BaseSpec) -> Result<Self, ModelError> {
        let mut me = Self {
            spec: spec.clone(),
            vertices: Vec::new(),
            arc: Vec::new(),
            law: None,
            xy: None,
            span: (0.0, 0.0),
            heading_grid: Vec::new(),
        };
        match &spec {
            BaseSpec::Fixed { position, heading } => {
                check_finite("base.position[0]", position[0])?;
                check_finite("base.position[1]", position[1])?;
                check_finite("base.heading", *heading)?;
                return Ok(me);
            }
            BaseSpec::Path {
                path,
                law,
                l0,
                heading0,
            } => {
                check_l0(*l0)?;
                check_finite("base.heading0", *heading0)?;
                let pts = match path {
                    BasePath::Line { from, to } => vec![*from, *to],
                    BasePath::Polyline { points } => points.clone(),
                };
                if pts.len() < 2 {
                    return Err(ModelError::BadInput(format!(
                        "base.path has {} points; at least 2 are needed",
                        pts.len()
                    )));
                }
                let mut arc = vec![0.0];
                for (k, p) in pts.iter().enumerate() {
                    check_finite(&format!("base.path.points[{k}][0]"), p[0])?;
                    check_finite(&format!("base.path.points[{k}][1]"), p[1])?;
                    if k > 0 {
                        let d = (p[0] - pts[k - 1][0]).hypot(p[1] - pts[k - 1][1]);
                        if d <= 0.0 {
                            return Err(ModelError::BadValue {
                                field: format!("base.path.points[{k}]"),
                                value: d,
                                reason: "repeats the previous point (zero-length segment)".into(),
                            });
                        }
                        arc.push(arc[k - 1] + d);
                    }
                }
                me.vertices = pts;
                me.arc = arc;
                match law {
                    TimeLaw::Quintic { t0, tf } => {
                        check_finite("base.law.t0", *t0)?;
                        check_finite("base.law.tf", *tf)?;
                        if tf <= t0 {
                            return Err(ModelError::BadValue {
                                field: "base.law.tf".into(),
                                value: *tf,
                                reason: format!("must be after t0 = {t0} s"),
                            });
                        }
                        me.span = (*t0, *tf);
                    }
                    TimeLaw::Samples { t, s } => {
                        check_times("base.law.t", t, &[("base.law.s", s)])?;
                        me.law = Some(Spline::new(t, s));
                        me.span = (t[0], t[t.len() - 1]);
                    }
                }
                if matches!(path, BasePath::Line { .. }) {
                    return Ok(me);
                }
            }
            BaseSpec::Samples {
                t,
                x,
                y,
                l0,
                heading0,
            } => {
                check_l0(*l0)?;
                check_finite("base.heading0", *heading0)?;
                check_times("base.t", t, &[("base.x", x), ("base.y", y)])?;
                me.xy = Some((Spline::new(t, x), Spline::new(t, y)));
                me.span = (t[0], t[t.len() - 1]);
            }
        }
        me.integrate_heading();
        Ok(me)
    }

    /// The description.
    pub fn spec(&self) -> &BaseSpec {
        &self.spec
    }

    /// The times (s) where the prescribed motion starts and ends (equal for a fixed base).
    pub fn span(&self) -> (f64, f64) {
        self.span
    }

    fn l0_heading0(&self) -> (f64, f64) {
        match &self.spec {
            BaseSpec::Fixed { heading, .. } => (1.0, *heading),
            BaseSpec::Path { l0, heading0, .. } | BaseSpec::Samples { l0, heading0, .. } => {
                (*l0, *heading0)
            }
        }
    }

    /// Position, velocity and acceleration of F at `t`, `[x, y]` each.
    fn point(&self, t: f64) -> Result<[[f64; 2]; 3], ModelError> {
        let (a, b) = self.span;
        match &self.spec {
            BaseSpec::Fixed { position, .. } => Ok([*position, [0.0; 2], [0.0; 2]]),
            BaseSpec::Samples { .. } => {
                self.in_span(t)?;
                let (sx, sy) = self.xy.as_ref().ok_or_else(internal)?;
                let (x, dx, ddx) = sx.eval(t);
                let (y, dy, ddy) = sy.eval(t);
                Ok([[x, y], [dx, dy], [ddx, ddy]])
            }
            BaseSpec::Path { law, .. } => {
                let total = self.arc[self.arc.len() - 1];
                let (f, df, ddf) = match law {
                    TimeLaw::Quintic { .. } => {
                        let d = b - a;
                        let tau = ((t - a) / d).clamp(0.0, 1.0);
                        let inside = t > a && t < b;
                        let (t2, t3) = (tau * tau, tau * tau * tau);
                        let f = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
                        let df = if inside {
                            30.0 * t2 * (1.0 - tau).powi(2) / d
                        } else {
                            0.0
                        };
                        let ddf = if inside {
                            60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (d * d)
                        } else {
                            0.0
                        };
                        (f, df, ddf)
                    }
                    TimeLaw::Samples { .. } => {
                        self.in_span(t)?;
                        self.law.as_ref().ok_or_else(internal)?.eval(t)
                    }
                };
                let (s, ds, dds) = (f * total, df * total, ddf * total);
                let nseg = self.vertices.len() - 1;
                let k = self.arc[1..nseg].partition_point(|&v| v <= s);
                let (p0, p1) = (self.vertices[k], self.vertices[k + 1]);
                let len = self.arc[k + 1] - self.arc[k];
                let u = [(p1[0] - p0[0]) / len, (p1[1] - p0[1]) / len];
                let r = s - self.arc[k];
                Ok([
                    [p0[0] + r * u[0], p0[1] + r * u[1]],
                    [ds * u[0], ds * u[1]],
                    [dds * u[0], dds * u[1]],
                ])
            }
        }
    }

    fn in_span(&self, t: f64) -> Result<(), ModelError> {
        let (a, b) = self.span;
        if t.is_finite() && t >= a - 1e-12 * (1.0 + a.abs()) && t <= b + 1e-12 * (1.0 + b.abs()) {
            Ok(())
        } else {
            Err(ModelError::BadValue {
                field: "t".into(),
                value: t,
                reason: format!("the sampled base motion covers [{a}, {b}] s only"),
            })
        }
    }

    fn heading_rate(&self, t: f64, th: f64) -> f64 {
        let (l0, _) = self.l0_heading0();
        let v = self.point(t).map(|p| p[1]).unwrap_or([0.0; 2]);
        let (s, c) = th.sin_cos();
        (v[1] * c - v[0] * s) / l0
    }

    fn integrate_heading(&mut self) {
        let (a, b) = self.span;
        let h = (b - a) / HEADING_STEPS as f64;
        let (_, mut th) = self.l0_heading0();
        let mut grid = Vec::with_capacity(HEADING_STEPS + 1);
        grid.push(th);
        for k in 0..HEADING_STEPS {
            th = self.rk4(a + k as f64 * h, th, h);
            grid.push(th);
        }
        self.heading_grid = grid;
    }

    fn rk4(&self, t: f64, th: f64, h: f64) -> f64 {
        let k1 = self.heading_rate(t, th);
        let k2 = self.heading_rate(t + 0.5 * h, th + 0.5 * h * k1);
        let k3 = self.heading_rate(t + 0.5 * h, th + 0.5 * h * k2);
        let k4 = self.heading_rate(t + h, th + h * k3);
        th + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    }

    fn heading(&self, t: f64) -> Result<f64, ModelError> {
        let (l0, th0) = self.l0_heading0();
        match &self.spec {
            BaseSpec::Fixed { heading, .. } => Ok(*heading),
            BaseSpec::Path {
                path: BasePath::Line { from, to },
                ..
            } => {
                // th0dot = v sin(g - th0) / L0 along a line of direction g: with phi = g - th0,
                // dphi/ds = -sin(phi) / L0, so tan(phi/2) decays as exp(-s / L0).
                let g = (to[1] - from[1]).atan2(to[0] - from[0]);
                let p = self.point(t)?;
                let s = (p[0][0] - from[0]).hypot(p[0][1] - from[1])
                    * if (p[0][0] - from[0]) * g.cos() + (p[0][1] - from[1]) * g.sin() < 0.0 {
                        -1.0
                    } else {
                        1.0
                    };
                let phi0 = wrap(g - th0);
                let phi = 2.0 * ((0.5 * phi0).sin() * (-s / l0).exp()).atan2((0.5 * phi0).cos());
                Ok(th0 + (phi0 - phi))
            }
            _ => {
                let (a, b) = self.span;
                let tc = t.clamp(a, b);
                if matches!(self.spec, BaseSpec::Samples { .. })
                    || matches!(
                        self.spec,
                        BaseSpec::Path {
                            law: TimeLaw::Samples { .. },
                            ..
                        }
                    )
                {
                    self.in_span(t)?;
                }
                let h = (b - a) / HEADING_STEPS as f64;
                let k = (((tc - a) / h).floor() as usize).min(HEADING_STEPS - 1);
                let tk = a + k as f64 * h;
                Ok(self.rk4(tk, self.heading_grid[k], tc - tk))
            }
        }
    }

    /// Position, velocity and acceleration of the base at time `t` (s), all three coordinates
    /// `[x_F, y_F, th0]`; `th0dot` and `th0ddot` from the rolling constraint and its time
    /// derivative.
    pub fn state(&self, t: f64) -> Result<BaseState, ModelError> {
        check_finite("t", t)?;
        let [p, v, a] = self.point(t)?;
        let th = self.heading(t)?;
        if let BaseSpec::Fixed { .. } = self.spec {
            return Ok(BaseState {
                position: [p[0], p[1], th],
                velocity: [0.0; 3],
                acceleration: [0.0; 3],
            });
        }
        let (l0, _) = self.l0_heading0();
        let (s, c) = th.sin_cos();
        let thd = (v[1] * c - v[0] * s) / l0;
        let thdd = (a[1] * c - a[0] * s - thd * (v[1] * s + v[0] * c)) / l0;
        Ok(BaseState {
            position: [p[0], p[1], th],
            velocity: [v[0], v[1], thd],
            acceleration: [a[0], a[1], thdd],
        })
    }
}

fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * std::f64::consts::PI);
    if w > std::f64::consts::PI {
        w - 2.0 * std::f64::consts::PI
    } else {
        w
    }
}

fn internal() -> ModelError {
    ModelError::BadInput("internal: base motion not prepared".into())
}
