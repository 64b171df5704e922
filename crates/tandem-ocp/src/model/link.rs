//! One link: length, mass distribution, flexural rigidity and assumed mode shapes; the
//! Gauss-Legendre rule the energies are integrated with.

use super::ModelError;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::Arc;

/// A mass per unit length (kg/m) as a function of the abscissa (m).
#[derive(Clone)]
pub struct MassFunction(pub Arc<dyn Fn(f64) -> f64 + Send + Sync>);

impl std::fmt::Debug for MassFunction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("MassFunction(..)")
    }
}

impl PartialEq for MassFunction {
    /// The same function object.
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// The family of assumed mode shapes of a flexible link, `phi_j(x)` for `x` in `[0, L]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeFamily {
    /// Pinned-pinned beam: `phi_j(x) = sin(j pi x / L)`, dimensionless, `phi_j(0) = phi_j(L) = 0`
    /// (the tip does not deflect from the chord). Korayem et al.'s choice. Modal mass of a
    /// uniform link `m / 2`, modal stiffness `EI (j pi / L)^4 L / 2`.
    SimplySupported,
    /// Clamped-free (cantilever) beam: `phi_j(x) = cosh(b x) - cos(b x) - s_j (sinh(b x) -
    /// sin(b x))`, `b = beta_j`, `beta_j L` the j-th root of `cos z cosh z = -1` (1.8751, 4.6941,
    /// ...), `s_j = (cosh + cos) / (sinh + sin)` at `beta_j L`. Normalised so that
    /// `int_0^L phi_j^2 dx = L` (then `|phi_j(L)| = 2`). `phi_j(0) = phi_j'(0) = 0`.
    ClampedFree,
}

/// How the mass of a link is distributed along it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MassProfile {
    /// Uniform: total mass (kg) spread evenly, `rho = mass / L`.
    Uniform {
        /// Total mass of the link (kg), > 0.
        mass: f64,
    },
    /// Mass per unit length (kg/m) at abscissae `x` (m, increasing, from 0 to L inclusive),
    /// linear in between. The quadrature splits the link at these abscissae.
    Samples {
        /// Abscissae along the link (m), strictly increasing, `x[0] = 0`, last `= L`.
        x: Vec<f64>,
        /// Mass per unit length at each abscissa (kg/m), >= 0 with a positive integral.
        rho: Vec<f64>,
    },
    /// Mass per unit length (kg/m) given by a function on `[0, L]`, integrated by the
    /// quadrature on `segments` equal pieces (>= 1; more where it has kinks). Not
    /// serializable.
    #[serde(skip)]
    Function {
        /// `rho(x)` (kg/m), finite and >= 0 on `[0, L]`.
        rho: MassFunction,
        /// Equal pieces the link is split into for the quadrature.
        segments: usize,
    },
}

/// The flexibility of a link: Euler-Bernoulli beam with assumed modes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Flexibility {
    /// Flexural rigidity `E I` (N m^2), > 0.
    pub ei: f64,
    /// Number of assumed modes, >= 1.
    pub modes: usize,
    /// Family of the mode shapes.
    pub family: ModeFamily,
}

/// One link of a planar serial arm. Build with [`Link::rigid`] or [`Link::flexible`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Link {
    /// Length from the joint at its root to its tip (m), > 0.
    pub length: f64,
    /// Mass distribution.
    pub mass: MassProfile,
    /// None for a rigid link.
    pub flex: Option<Flexibility>,
}

impl Link {
    /// A rigid uniform link of `length` (m) and `mass` (kg): rotary inertia `m L^2 / 12` about
    /// its centre.
    pub fn rigid(length: f64, mass: f64) -> Self {
        Self {
            length,
            mass: MassProfile::Uniform { mass },
            flex: None,
        }
    }

    /// A flexible uniform link of `length` (m), `mass` (kg) and flexural rigidity `ei` (N m^2)
    /// with `modes` (>= 1) assumed modes of `family`.
    pub fn flexible(length: f64, mass: f64, ei: f64, modes: usize, family: ModeFamily) -> Self {
        Self {
            length,
            mass: MassProfile::Uniform { mass },
            flex: Some(Flexibility { ei, modes, family }),
        }
    }

    /// Number of modes (0 for a rigid link).
    pub fn modes(&self) -> usize {
        self.flex.map_or(0, |f| f.modes)
    }

    /// Mode family (simply supported for a rigid link, which has none).
    pub fn family(&self) -> ModeFamily {
        self.flex.map_or(ModeFamily::SimplySupported, |f| f.family)
    }

    /// Flexural rigidity (N m^2; infinite for a rigid link).
    pub fn ei(&self) -> f64 {
        self.flex.map_or(f64::INFINITY, |f| f.ei)
    }

    /// Replaces the mass distribution.
    pub fn with_mass_profile(mut self, mass: MassProfile) -> Self {
        self.mass = mass;
        self
    }

    /// Total mass (kg) of the link (the integral of its mass profile).
    pub fn total_mass(&self) -> f64 {
        match &self.mass {
            MassProfile::Uniform { mass } => *mass,
            MassProfile::Samples { x, rho } => x
                .windows(2)
                .zip(rho.windows(2))
                .map(|(x, r)| 0.5 * (x[1] - x[0]) * (r[0] + r[1]))
                .sum(),
            MassProfile::Function { rho, segments } => {
                let (gx, gw) = gauss_legendre(16);
                let h = self.length / (*segments).max(1) as f64;
                (0..(*segments).max(1))
                    .map(|k| {
                        gx.iter()
                            .zip(&gw)
                            .map(|(u, w)| 0.5 * h * w * (rho.0)(h * (k as f64 + 0.5 + 0.5 * u)))
                            .sum::<f64>()
                    })
                    .sum()
            }
        }
    }

    /// Where the quadrature splits the link (m, from 0 to L).
    pub(crate) fn breaks(&self) -> Vec<f64> {
        match &self.mass {
            MassProfile::Uniform { .. } => vec![0.0, self.length],
            MassProfile::Samples { x, .. } => x.clone(),
            MassProfile::Function { segments, .. } => {
                let n = (*segments).max(1);
                (0..=n).map(|k| self.length * k as f64 / n as f64).collect()
            }
        }
    }

    /// Checks the link's values; `i` is its index (from 1) for the messages.
    pub(crate) fn validate(&self, i: usize) -> Result<(), ModelError> {
        let bad = |field: &str, value: f64, why: &str| {
            Err(ModelError::BadValue {
                field: format!("links[{i}].{field}"),
                value,
                reason: why.to_string(),
            })
        };
        if !(self.length.is_finite() && self.length > 0.0) {
            return bad(
                "length",
                self.length,
                "must be a positive finite length (m)",
            );
        }
        match &self.mass {
            MassProfile::Uniform { mass } => {
                if !(mass.is_finite() && *mass > 0.0) {
                    return bad("mass", *mass, "must be a positive finite mass (kg)");
                }
            }
            MassProfile::Samples { x, rho } => {
                if x.len() < 2 || x.len() != rho.len() {
                    return Err(ModelError::BadInput(format!(
                        "links[{i}].mass samples: x has {} values and rho {}; they need the same \
                         length, at least 2",
                        x.len(),
                        rho.len()
                    )));
                }
                if x[0] != 0.0 {
                    return bad("mass.x[0]", x[0], "must be 0 (the link's root)");
                }
                let last = x[x.len() - 1];
                if (last - self.length).abs() > 1e-12 * self.length {
                    return bad(
                        &format!("mass.x[{}]", x.len() - 1),
                        last,
                        &format!("must equal the link's length {} m", self.length),
                    );
                }
                for k in 1..x.len() {
                    if !(x[k].is_finite() && x[k] > x[k - 1]) {
                        return bad(&format!("mass.x[{k}]"), x[k], "abscissae must increase");
                    }
                }
                for (k, r) in rho.iter().enumerate() {
                    if !(r.is_finite() && *r >= 0.0) {
                        return bad(
                            &format!("mass.rho[{k}]"),
                            *r,
                            "must be a finite mass per length >= 0 (kg/m)",
                        );
                    }
                }
                let m = self.total_mass();
                if m.is_nan() || m <= 0.0 {
                    return bad("mass", m, "the profile's total mass must be positive (kg)");
                }
            }
            MassProfile::Function { rho, segments } => {
                if *segments == 0 {
                    return Err(ModelError::BadInput(format!(
                        "links[{i}].mass.segments is 0; the quadrature needs at least 1"
                    )));
                }
                for k in 0..=64 {
                    let x = self.length * k as f64 / 64.0;
                    let r = (rho.0)(x);
                    if !(r.is_finite() && r >= 0.0) {
                        return bad(
                            &format!("mass.rho({x})"),
                            r,
                            "must be a finite mass per length >= 0 (kg/m)",
                        );
                    }
                }
                let m = self.total_mass();
                if m.is_nan() || m <= 0.0 {
                    return bad("mass", m, "the profile's total mass must be positive (kg)");
                }
            }
        }
        if let Some(f) = &self.flex {
            if !(f.ei.is_finite() && f.ei > 0.0) {
                return bad(
                    "flex.ei",
                    f.ei,
                    "must be a positive finite rigidity (N m^2)",
                );
            }
            if f.modes == 0 {
                return Err(ModelError::BadInput(format!(
                    "links[{i}].flex.modes is 0: a flexible link needs at least one assumed \
                     mode (make it rigid with flex = None otherwise)"
                )));
            }
            if f.modes > MAX_MODES {
                return Err(ModelError::BadInput(format!(
                    "links[{i}].flex.modes = {} exceeds the supported {MAX_MODES}",
                    f.modes
                )));
            }
        }
        Ok(())
    }

    /// Mass per unit length (kg/m) at abscissa `x` (m).
    pub fn rho(&self, x: f64) -> f64 {
        match &self.mass {
            MassProfile::Uniform { mass } => mass / self.length,
            MassProfile::Samples { x: xs, rho } => {
                let k = match xs.iter().position(|&v| v > x) {
                    Some(0) => 0,
                    Some(k) => k - 1,
                    None => xs.len() - 2,
                }
                .min(xs.len() - 2);
                let t = (x - xs[k]) / (xs[k + 1] - xs[k]);
                rho[k] + t * (rho[k + 1] - rho[k])
            }
            MassProfile::Function { rho, .. } => (rho.0)(x),
        }
    }

    /// The mode shape `phi_j` (j from 1) and its first and second derivatives at `x` (m):
    /// `(phi, phi' (1/m), phi'' (1/m^2))`.
    pub fn mode(&self, j: usize, x: f64) -> (f64, f64, f64) {
        mode_shape(self.family(), j, self.length, x)
    }
}

/// The largest number of modes per link (cantilever shapes lose accuracy beyond).
pub const MAX_MODES: usize = 12;

/// `beta_j L`, the j-th positive root (j from 1) of `cos z cosh z = -1`.
pub fn cantilever_root(j: usize) -> f64 {
    // cos z + 1 / cosh z = 0 is the same equation without the overflow of cosh.
    let mut z = if j == 1 {
        1.875_104_068_711_961
    } else {
        (j as f64 - 0.5) * PI
    };
    for _ in 0..50 {
        let f = z.cos() + 1.0 / z.cosh();
        let df = -z.sin() - z.tanh() / z.cosh();
        let dz = f / df;
        z -= dz;
        if dz.abs() < 1e-15 * z {
            break;
        }
    }
    z
}

/// Mode shape `j` (from 1) of `family` on a link of length `l` at `x`: `(phi, phi', phi'')`.
pub fn mode_shape(family: ModeFamily, j: usize, l: f64, x: f64) -> (f64, f64, f64) {
    match family {
        ModeFamily::SimplySupported => {
            let k = j as f64 * PI / l;
            let (s, c) = (k * x).sin_cos();
            (s, k * c, -k * k * s)
        }
        ModeFamily::ClampedFree => {
            let bl = cantilever_root(j);
            let b = bl / l;
            let z = b * x;
            // cosh z - s sinh z = ((1 - s) e^z + (1 + s) e^-z) / 2, with 1 - s written without
            // cancellation; likewise for the derivatives.
            let den = bl.sinh() + bl.sin();
            let one_minus_s = (bl.sin() - bl.cos() - (-bl).exp()) / den;
            let s = 1.0 - one_minus_s;
            let ez = z.exp();
            let emz = (-z).exp();
            let ch_m_sh = 0.5 * (one_minus_s * ez + (1.0 + s) * emz); // cosh - s sinh
            let sh_m_ch = 0.5 * (one_minus_s * ez - (1.0 + s) * emz); // sinh - s cosh
            let (sn, cs) = z.sin_cos();
            let phi = ch_m_sh - cs + s * sn;
            let dphi = b * (sh_m_ch + sn + s * cs);
            let ddphi = b * b * (ch_m_sh + cs - s * sn);
            (phi, dphi, ddphi)
        }
    }
}

/// Gauss-Legendre nodes and weights on `[-1, 1]` with `n` points (exact for polynomials of
/// degree `2 n - 1`).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        let mut z = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
        w[n - 1 - i] = w[i];
    }
    (x, w)
}
