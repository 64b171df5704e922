//! The planar serial arm: its description ([`ArmSpec`]), the compiled model ([`Arm`]) with
//! its quadrature points, and the kinematics of every point that carries mass, generic over
//! the number type so that dual numbers differentiate it exactly.

use super::ModelError;
use super::link::{Link, ModeFamily, gauss_legendre};
use num_dual::DualNum;
use serde::{Deserialize, Serialize};

/// Which angle a joint coordinate `th_i` measures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointAngles {
    /// Between link chords (the line from a link's root to its tip); `th_1` from the base
    /// heading. Needs mode shapes that vanish at the tip (simply supported, or rigid links),
    /// so that the chord is the link's undeformed line and the deflection is measured from it;
    /// clamped-free modes are refused with this convention.
    #[default]
    Chord,
    /// The next link's root follows the tangent of the deformed previous link at its tip:
    /// `psi_i = psi_(i-1) + atan(w'_(i-1)(L_(i-1))) + th_i`, `psi` the angle of a link's
    /// frame (the frame its deflection is measured in); `th_1` from the base heading.
    TipTangent,
}

/// Structural damping on the arm coordinates.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Damping {
    /// None.
    #[default]
    None,
    /// The same damping ratio (dimensionless, >= 0) for every mode: `D_jj = 2 zeta sqrt(k_jj
    /// m_jj)` on the modal coordinates, `m_jj` the modal mass of the link's distributed mass
    /// and `k_jj` the modal stiffness.
    ModalRatio(f64),
    /// A full damping matrix on the arm coordinates (N m s/rad, N s/m; row-major, `n_a x n_a`,
    /// `n_a` = joints + modes), symmetric positive semi-definite.
    Matrix(Vec<f64>),
}

/// A concentrated mass with a rotary inertia about its own centre.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointMass {
    /// Mass (kg), >= 0.
    pub mass: f64,
    /// Rotary inertia about the vertical axis through it (kg m^2), >= 0.
    pub inertia: f64,
}

/// The description of a planar serial arm on a base point F.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArmSpec {
    /// The links from the base outward (at least one).
    pub links: Vec<Link>,
    /// Payload at the last link's tip; its rotary inertia turns with the tip's tangent.
    pub payload: PointMass,
    /// Hub or motor at each joint (empty, or one per link): the mass sits at the joint, the
    /// rotor inertia turns with the frame of the link the joint drives.
    pub hubs: Vec<PointMass>,
    /// What the joint coordinates measure.
    pub joint_angles: JointAngles,
    /// Structural damping.
    pub damping: Damping,
    /// Gauss-Legendre points per link (None: `8 + 4 m_i`, enough for the products of the
    /// first `m_i` sines to round-off).
    pub quadrature_points: Option<usize>,
}

impl ArmSpec {
    /// An arm of `links` with no payload, hubs or damping and chord angles.
    pub fn new(links: Vec<Link>) -> Self {
        Self {
            links,
            payload: PointMass::default(),
            hubs: Vec::new(),
            joint_angles: JointAngles::Chord,
            damping: Damping::None,
            quadrature_points: None,
        }
    }

    /// Sets the payload: `mass` (kg) at the last tip, rotary `inertia` (kg m^2).
    pub fn with_payload(mut self, mass: f64, inertia: f64) -> Self {
        self.payload = PointMass { mass, inertia };
        self
    }

    /// Sets the hubs (one per link).
    pub fn with_hubs(mut self, hubs: Vec<PointMass>) -> Self {
        self.hubs = hubs;
        self
    }

    /// Sets the joint angle convention.
    pub fn with_joint_angles(mut self, joint_angles: JointAngles) -> Self {
        self.joint_angles = joint_angles;
        self
    }

    /// Sets the damping.
    pub fn with_damping(mut self, damping: Damping) -> Self {
        self.damping = damping;
        self
    }

    /// Sets the number of Gauss-Legendre points per link.
    pub fn with_quadrature_points(mut self, points: usize) -> Self {
        self.quadrature_points = Some(points);
        self
    }

    /// Checks the description and builds the model.
    pub fn build(&self) -> Result<Arm, ModelError> {
        Arm::new(self.clone())
    }
}

/// Quadrature and mode data of one link, precomputed.
#[derive(Clone, Debug)]
pub(crate) struct LinkData {
    pub(crate) length: f64,
    pub(crate) modes: usize,
    /// Offset of the link's first modal amplitude in the arm coordinates.
    pub(crate) mode_offset: usize,
    /// Quadrature abscissae (m) and masses `w_p rho(x_p)` (kg).
    pub(crate) x: Vec<f64>,
    pub(crate) m: Vec<f64>,
    /// `phi_j(x_p)`, row-major `[p * modes + j]`.
    pub(crate) phi: Vec<f64>,
    /// `phi_j(L)` and `phi_j'(L)` (1/m).
    pub(crate) phi_tip: Vec<f64>,
    pub(crate) dphi_tip: Vec<f64>,
    /// Moments of the quadrature masses, for sums over the link's points in closed form.
    pub(crate) moments: LinkMoments,
}

/// Moments of a link's quadrature masses `m_p` at abscissae `x_p` with mode values
/// `phi_pj`: any sum over the points of a product of at most two of `1, x, w = sum e_j
/// phi_j` (and of `w`'s rates) is a combination of these.
#[derive(Clone, Debug)]
pub(crate) struct LinkMoments {
    /// `sum m` (kg), `sum m x` (kg m), `sum m x^2` (kg m^2).
    pub(crate) m0: f64,
    pub(crate) m1: f64,
    pub(crate) m2: f64,
    /// `sum m phi_j` (kg) and `sum m x phi_j` (kg m), per mode.
    pub(crate) f: Vec<f64>,
    pub(crate) xf: Vec<f64>,
    /// `sum m phi_j phi_k` (kg), row-major `modes x modes`.
    pub(crate) ff: Vec<f64>,
}

impl LinkMoments {
    fn new(x: &[f64], m: &[f64], phi: &[f64], modes: usize) -> Self {
        let mut out = Self {
            m0: 0.0,
            m1: 0.0,
            m2: 0.0,
            f: vec![0.0; modes],
            xf: vec![0.0; modes],
            ff: vec![0.0; modes * modes],
        };
        for p in 0..x.len() {
            let (xp, mp) = (x[p], m[p]);
            out.m0 += mp;
            out.m1 += mp * xp;
            out.m2 += mp * xp * xp;
            for j in 0..modes {
                let pj = phi[p * modes + j];
                out.f[j] += mp * pj;
                out.xf[j] += mp * xp * pj;
                for k in 0..modes {
                    out.ff[j * modes + k] += mp * pj * phi[p * modes + k];
                }
            }
        }
        out
    }
}

/// A planar serial arm ready to evaluate: built from an [`ArmSpec`] by [`ArmSpec::build`].
///
/// Coordinates: the full vector `q = [x_F, y_F, th0, th_1 .. th_n, e_11 .. e_1m1, .., e_n1 ..
/// e_nmn]` (length `3 + n_a`), the base first (m, m, rad), then the arm coordinates `q_a`
/// (length `n_a = n + sum m_i`): joint angles (rad), then the modal amplitudes (m, since the
/// mode shapes are dimensionless) link by link.
#[derive(Clone, Debug)]
pub struct Arm {
    pub(crate) spec: ArmSpec,
    pub(crate) links: Vec<LinkData>,
    pub(crate) n_modes: usize,
    /// Stiffness and damping on the arm coordinates, row-major `n_a x n_a`.
    pub(crate) k: Vec<f64>,
    pub(crate) d: Vec<f64>,
    /// Point masses (hubs at joints 1..n, then the payload) with their masses (kg).
    pub(crate) hub_inertia: Vec<f64>,
    /// Masses (kg) of the points of [`Kinematics::pts`], in their order.
    pub(crate) point_mass: Vec<f64>,
}

/// Positions of the mass-carrying points and angles of the rotary inertias at one `q`.
pub(crate) struct Kinematics<T> {
    /// Quadrature points of every link, link by link, then the joints 1..n, then the tip.
    pub(crate) pts: Vec<[T; 2]>,
    /// Frame angles `psi_1..psi_n`, then the tip tangent angle.
    pub(crate) angles: Vec<T>,
}

fn check_finite_nonneg(field: String, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ModelError::BadValue {
            field,
            value: v,
            reason: "must be finite and >= 0".into(),
        })
    }
}

impl Arm {
    fn new(spec: ArmSpec) -> Result<Self, ModelError> {
        let n = spec.links.len();
        if n == 0 {
            return Err(ModelError::BadInput("the arm has no links".into()));
        }
        for (i, link) in spec.links.iter().enumerate() {
            link.validate(i + 1)?;
            if link.modes() > 0
                && spec.joint_angles == JointAngles::Chord
                && link.family() == ModeFamily::ClampedFree
            {
                return Err(ModelError::BadInput(format!(
                    "links[{}] has clamped-free modes, whose tip deflects off the chord: chord \
                     joint angles need simply supported modes; use JointAngles::TipTangent",
                    i + 1
                )));
            }
        }
        check_finite_nonneg("payload.mass".into(), spec.payload.mass)?;
        check_finite_nonneg("payload.inertia".into(), spec.payload.inertia)?;
        if !spec.hubs.is_empty() && spec.hubs.len() != n {
            return Err(ModelError::BadInput(format!(
                "hubs has {} entries; give none or one per link ({n})",
                spec.hubs.len()
            )));
        }
        for (i, h) in spec.hubs.iter().enumerate() {
            check_finite_nonneg(format!("hubs[{}].mass", i + 1), h.mass)?;
            check_finite_nonneg(format!("hubs[{}].inertia", i + 1), h.inertia)?;
        }
        if let Some(p) = spec.quadrature_points
            && !(1..=64).contains(&p)
        {
            return Err(ModelError::BadValue {
                field: "quadrature_points".into(),
                value: p as f64,
                reason: "must be between 1 and 64".into(),
            });
        }
        let mut links = Vec::with_capacity(n);
        let mut offset = n;
        for link in &spec.links {
            let points = spec.quadrature_points.unwrap_or(8 + 4 * link.modes());
            let (gx, gw) = gauss_legendre(points);
            let breaks = link.breaks();
            let (mut xs, mut ms) = (Vec::new(), Vec::new());
            for seg in breaks.windows(2) {
                let (a, b) = (seg[0], seg[1]);
                for (&u, &w) in gx.iter().zip(&gw) {
                    let x = 0.5 * (a + b) + 0.5 * (b - a) * u;
                    let rho = link.rho(x);
                    if !(rho.is_finite() && rho >= 0.0) {
                        return Err(ModelError::BadValue {
                            field: format!("links[{}].mass.rho({x})", links.len() + 1),
                            value: rho,
                            reason: "must be a finite mass per length >= 0 (kg/m)".into(),
                        });
                    }
                    xs.push(x);
                    ms.push(0.5 * (b - a) * w * rho);
                }
            }
            let m = link.modes();
            let mut phi = Vec::with_capacity(xs.len() * m);
            for &x in &xs {
                for j in 1..=m {
                    phi.push(link.mode(j, x).0);
                }
            }
            let tip: Vec<(f64, f64, f64)> = (1..=m).map(|j| link.mode(j, link.length)).collect();
            let moments = LinkMoments::new(&xs, &ms, &phi, m);
            links.push(LinkData {
                length: link.length,
                modes: m,
                mode_offset: offset,
                x: xs,
                m: ms,
                phi,
                phi_tip: tip.iter().map(|t| t.0).collect(),
                dphi_tip: tip.iter().map(|t| t.1).collect(),
                moments,
            });
            offset += m;
        }
        let na = offset;
        let n_modes = na - n;
        // K_jk = EI int phi_j'' phi_k'' dx, by the same rule (mode shapes are smooth).
        let mut k = vec![0.0; na * na];
        let mut modal_mass = vec![0.0; na];
        for (link, ld) in spec.links.iter().zip(&links) {
            if ld.modes == 0 {
                continue;
            }
            let points = spec
                .quadrature_points
                .unwrap_or(8 + 4 * link.modes())
                .max(8 + 4 * link.modes());
            let (gx, gw) = gauss_legendre(points);
            for (&u, &w) in gx.iter().zip(&gw) {
                let x = 0.5 * link.length * (1.0 + u);
                let wl = 0.5 * link.length * w;
                let dd: Vec<f64> = (1..=ld.modes).map(|j| link.mode(j, x).2).collect();
                for a in 0..ld.modes {
                    for b in 0..ld.modes {
                        k[(ld.mode_offset + a) * na + ld.mode_offset + b] +=
                            link.ei() * wl * dd[a] * dd[b];
                    }
                }
            }
            for a in 0..ld.modes {
                modal_mass[ld.mode_offset + a] = (0..ld.x.len())
                    .map(|p| ld.m[p] * ld.phi[p * ld.modes + a].powi(2))
                    .sum();
            }
        }
        let d = match &spec.damping {
            Damping::None => vec![0.0; na * na],
            Damping::ModalRatio(z) => {
                check_finite_nonneg("damping.modal_ratio".into(), *z)?;
                let mut d = vec![0.0; na * na];
                for i in n..na {
                    d[i * na + i] = 2.0 * z * (k[i * na + i] * modal_mass[i]).sqrt();
                }
                d
            }
            Damping::Matrix(d) => {
                if d.len() != na * na {
                    return Err(ModelError::BadInput(format!(
                        "damping matrix has {} values; the arm has {na} coordinates, so it needs \
                         {na} x {na} = {}",
                        d.len(),
                        na * na
                    )));
                }
                for i in 0..na {
                    for j in 0..na {
                        let (a, b) = (d[i * na + j], d[j * na + i]);
                        if !a.is_finite() {
                            return Err(ModelError::BadValue {
                                field: format!("damping[{i}][{j}]"),
                                value: a,
                                reason: "must be finite".into(),
                            });
                        }
                        if (a - b).abs() > 1e-12 * (a.abs() + b.abs()) {
                            return Err(ModelError::BadValue {
                                field: format!("damping[{i}][{j}]"),
                                value: a,
                                reason: format!(
                                    "the matrix must be symmetric (damping[{j}][{i}] = {b})"
                                ),
                            });
                        }
                    }
                    if d[i * na + i] < 0.0 {
                        return Err(ModelError::BadValue {
                            field: format!("damping[{i}][{i}]"),
                            value: d[i * na + i],
                            reason: "a diagonal term must be >= 0".into(),
                        });
                    }
                }
                d.clone()
            }
        };
        let mut hub_mass: Vec<f64> = spec.hubs.iter().map(|h| h.mass).collect();
        let mut hub_inertia: Vec<f64> = spec.hubs.iter().map(|h| h.inertia).collect();
        hub_mass.resize(n, 0.0);
        hub_inertia.resize(n, 0.0);
        hub_mass.push(spec.payload.mass);
        hub_inertia.push(spec.payload.inertia);
        let mut point_mass: Vec<f64> = links.iter().flat_map(|l| l.m.iter().copied()).collect();
        point_mass.extend_from_slice(&hub_mass);
        Ok(Self {
            spec,
            links,
            n_modes,
            k,
            d,
            hub_inertia,
            point_mass,
        })
    }

    /// The description this arm was built from.
    pub fn spec(&self) -> &ArmSpec {
        &self.spec
    }

    /// Number of links (= joints) `n`.
    pub fn n_links(&self) -> usize {
        self.links.len()
    }

    /// Number of modal amplitudes, `sum m_i`.
    pub fn n_modes(&self) -> usize {
        self.n_modes
    }

    /// Number of arm coordinates `n_a = n + sum m_i`.
    pub fn n_arm(&self) -> usize {
        self.links.len() + self.n_modes
    }

    /// Number of full coordinates `3 + n_a` (base first).
    pub fn n_full(&self) -> usize {
        3 + self.n_arm()
    }

    /// Index in the arm coordinates of mode `j` (from 1) of link `i` (from 1), if it exists.
    pub fn mode_index(&self, i: usize, j: usize) -> Option<usize> {
        let l = self.links.get(i.checked_sub(1)?)?;
        (j >= 1 && j <= l.modes).then(|| l.mode_offset + j - 1)
    }

    /// Masses (kg) of the points in [`Kinematics::pts`].
    pub(crate) fn point_masses(&self) -> &[f64] {
        &self.point_mass
    }

    /// Inertias (kg m^2) turning with [`Kinematics::angles`].
    pub(crate) fn angle_inertias(&self) -> &[f64] {
        &self.hub_inertia
    }

    /// The positions of every mass-carrying point and the angles of the rotary inertias, at
    /// full coordinates `q` (length [`Arm::n_full`]).
    pub(crate) fn kinematics<T: DualNum<f64> + Copy>(&self, q: &[T]) -> Kinematics<T> {
        let n = self.links.len();
        let mut pts =
            Vec::with_capacity(self.links.iter().map(|l| l.x.len()).sum::<usize>() + n + 1);
        let mut joints = Vec::with_capacity(n + 1);
        let mut angles = Vec::with_capacity(n + 1);
        let mut o = [q[0], q[1]];
        // Angle the next joint angle is measured from: the base heading, then the previous
        // link's chord or tip tangent.
        let mut reference = q[2];
        for (i, l) in self.links.iter().enumerate() {
            let e = &q[3 + l.mode_offset..3 + l.mode_offset + l.modes];
            let psi = reference + q[3 + i];
            let (s, c) = psi.sin_cos();
            for p in 0..l.x.len() {
                let mut w = T::zero();
                for (j, ej) in e.iter().enumerate() {
                    w += *ej * l.phi[p * l.modes + j];
                }
                let x = l.x[p];
                pts.push([o[0] + c * x - s * w, o[1] + s * x + c * w]);
            }
            joints.push(o);
            angles.push(psi);
            let mut w_tip = T::zero();
            let mut slope = T::zero();
            for (j, ej) in e.iter().enumerate() {
                w_tip += *ej * l.phi_tip[j];
                slope += *ej * l.dphi_tip[j];
            }
            o = [
                o[0] + c * l.length - s * w_tip,
                o[1] + s * l.length + c * w_tip,
            ];
            reference = match self.spec.joint_angles {
                JointAngles::Chord => psi,
                JointAngles::TipTangent => psi + slope.atan(),
            };
            if i + 1 == n {
                angles.push(psi + slope.atan());
            }
        }
        joints.push(o);
        pts.extend(joints);
        Kinematics { pts, angles }
    }

    /// Deflection `w_i(x)` (m) of link `i` (from 1) at abscissa `x` (m) from its frame's
    /// x-axis (the chord for simply supported modes), for arm coordinates `q_a` (length
    /// [`Arm::n_arm`]).
    pub fn deflection(&self, q_a: &[f64], i: usize, x: f64) -> Result<f64, ModelError> {
        self.check_len("q_a", q_a, self.n_arm())?;
        let l = self.links.get(i.wrapping_sub(1)).ok_or_else(|| {
            ModelError::BadInput(format!(
                "link {i} does not exist (1..={})",
                self.links.len()
            ))
        })?;
        let link = &self.spec.links[i - 1];
        Ok((0..l.modes)
            .map(|j| q_a[l.mode_offset + j] * link.mode(j + 1, x).0)
            .sum())
    }

    /// Tip deflections `w_i(L_i)` (m, length n) from each link's frame x-axis; zero for
    /// simply supported modes and rigid links by construction.
    pub fn tip_deflections(&self, q_a: &[f64]) -> Result<Vec<f64>, ModelError> {
        self.check_len("q_a", q_a, self.n_arm())?;
        Ok(self
            .links
            .iter()
            .map(|l| {
                (0..l.modes)
                    .map(|j| q_a[l.mode_offset + j] * l.phi_tip[j])
                    .sum()
            })
            .collect())
    }

    /// End-effector (last tip) position `[x, y]` (m) at full coordinates `q` (length
    /// [`Arm::n_full`]).
    pub fn end_effector(&self, q: &[f64]) -> Result<[f64; 2], ModelError> {
        self.check_len("q", q, self.n_full())?;
        let k = self.kinematics(q);
        Ok(k.pts[k.pts.len() - 1])
    }

    /// Joint positions `[x, y]` (m): joints 1..n, then the tip (length n + 1), at full `q`.
    pub fn joint_positions(&self, q: &[f64]) -> Result<Vec<[f64; 2]>, ModelError> {
        self.check_len("q", q, self.n_full())?;
        let k = self.kinematics(q);
        Ok(k.pts[k.pts.len() - self.links.len() - 1..].to_vec())
    }

    pub(crate) fn check_len(&self, what: &str, v: &[f64], n: usize) -> Result<(), ModelError> {
        if v.len() != n {
            return Err(ModelError::BadInput(format!(
                "{what} has {} values; this arm needs {n}",
                v.len()
            )));
        }
        if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(ModelError::BadValue {
                field: format!("{what}[{i}]"),
                value: *x,
                reason: "must be finite".into(),
            });
        }
        Ok(())
    }
}
