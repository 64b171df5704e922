//! The cooperative system: arms, grasps, the object and its path, the force model, and each
//! arm's joint path (inverse kinematics of its grasp along the object path). Evaluates the
//! dynamics of everything at one path parameter ([`SystemPoint`]).

use crate::Real;
use crate::arm::{Arm, ArmIk, Contact, Grasp, planar_3r_of};
use crate::error::{CoopError, Result, check_finite};
use crate::forces::{Component, ForceLimit, ForceModel, WrenchSpace};
use crate::object::{Object, ObjectPath, ObjectPoint, RequiredWrench};
use nalgebra::{DMatrix, Matrix3, Matrix6xX, Vector3, Vector6};
use std::sync::Arc;
use tandem_model::{Data, Model, frame_jacobian_at_last_q, path_torque_coefficients};
use tandem_path::{
    AnglePath, CartesianPath, IkTask, LiftOptions, LiftedPath, NumericIk, OffsetPointPath,
    Orientation, Path, PosePath, lift,
};

/// Settings of [`CoopSystemBuilder::build`].
#[derive(Clone, Debug, PartialEq)]
pub struct BuildSettings {
    /// Inverse-kinematics lifting of each arm's grasp path (defaults: docs/paths.md; the
    /// default 201 uniform samples make the joint paths exact at every multiple of 1/200).
    pub lift: LiftOptions,
    /// Largest distance (m) or angle (rad) between an arm's grasp frame and its grasp on the
    /// object, checked at the lifting samples. Default 1e-6.
    pub grasp_tolerance: Real,
    /// Force the wrench space (`None`: planar when gravity, object motion and every arm's grasp
    /// Jacobian lie in the world x-y plane, spatial otherwise).
    pub space: Option<WrenchSpace>,
    /// Number of samples of the consistency and planarity checks. Default 21.
    pub check_samples: usize,
}

impl Default for BuildSettings {
    fn default() -> Self {
        Self {
            lift: LiftOptions::default(),
            grasp_tolerance: 1e-6,
            space: None,
            check_samples: 21,
        }
    }
}

/// A validated cooperative system with each arm's joint path. Build it with
/// [`CoopSystemBuilder`].
#[derive(Clone, Debug)]
pub struct CoopSystem {
    /// The arms (bases placed in the world).
    pub arms: Vec<Arm>,
    /// One grasp per arm, `grasps[i].arm == i`.
    pub grasps: Vec<Grasp>,
    /// The object and its pose path.
    pub object: ObjectPath,
    /// Gravity (m/s^2, world), shared by every arm.
    pub gravity: Vector3<Real>,
    /// Planar or spatial wrenches.
    pub space: WrenchSpace,
    /// How the arms share the load.
    pub forces: ForceModel,
    /// Limits on the arms' wrenches (equation (8)).
    pub limits: Vec<ForceLimit>,
    /// Path speed at s = 0 (>= 0).
    pub sd_start: Real,
    /// Path speed at s = 1 (>= 0).
    pub sd_end: Real,
    /// Each arm's joint path.
    pub paths: Vec<Arc<LiftedPath>>,
    /// Columns of the grasp matrix eliminated with the object equation (free force model).
    pub pivots: Vec<usize>,
    /// Limits tightened on intervals of `s` (certified planning, [`crate::certify`]; None
    /// for the system's own limits).
    pub tightening: Option<Arc<crate::certify::Tightening>>,
}

/// Builds a [`CoopSystem`].
#[derive(Clone, Debug)]
pub struct CoopSystemBuilder {
    object: Object,
    pose: PosePath,
    arms: Vec<Arm>,
    grasps: Vec<Grasp>,
    forces: ForceModel,
    limits: Vec<ForceLimit>,
    sd: (Real, Real),
    gravity: Option<Vector3<Real>>,
    settings: BuildSettings,
}

impl CoopSystemBuilder {
    /// A system carrying `object` whose frame follows `pose` (s in [0, 1]). Defaults: zero
    /// internal forces, no force limits, rest to rest.
    pub fn new(object: Object, pose: PosePath) -> Self {
        Self {
            object,
            pose,
            arms: Vec::new(),
            grasps: Vec::new(),
            forces: ForceModel::zero_internal(),
            limits: Vec::new(),
            sd: (0.0, 0.0),
            gravity: None,
            settings: BuildSettings::default(),
        }
    }

    /// Adds an arm; returns its index.
    pub fn arm(&mut self, arm: Arm) -> usize {
        self.arms.push(arm);
        self.arms.len() - 1
    }

    /// Adds a grasp (one per arm).
    pub fn grasp(&mut self, grasp: Grasp) -> &mut Self {
        self.grasps.push(grasp);
        self
    }

    /// Sets the force model.
    pub fn forces(&mut self, forces: ForceModel) -> &mut Self {
        self.forces = forces;
        self
    }

    /// Adds a force limit.
    pub fn limit(&mut self, limit: ForceLimit) -> &mut Self {
        self.limits.push(limit);
        self
    }

    /// Path speeds at the ends (>= 0).
    pub fn boundary(&mut self, sd_start: Real, sd_end: Real) -> &mut Self {
        self.sd = (sd_start, sd_end);
        self
    }

    /// Overrides every arm's gravity (m/s^2, world). Default: the arms' (they must agree).
    pub fn gravity(&mut self, g: Vector3<Real>) -> &mut Self {
        self.gravity = Some(g);
        self
    }

    /// Build settings.
    pub fn settings(&mut self, settings: BuildSettings) -> &mut Self {
        self.settings = settings;
        self
    }

    /// Validates everything, lifts every arm's grasp path by inverse kinematics and checks that
    /// the arms really hold the object where the grasps say.
    pub fn build(&self) -> Result<CoopSystem> {
        self.object.validate()?;
        self.pose
            .orientation
            .validate()
            .map_err(|source| CoopError::Path {
                what: "object.path.orientation".into(),
                source,
            })?;
        let n = self.arms.len();
        if n == 0 {
            return Err(CoopError::InconsistentGrasp {
                grasp: "-".into(),
                reason: "the system has no arm".into(),
            });
        }
        for a in &self.arms {
            a.validate()?;
        }
        for (i, a) in self.arms.iter().enumerate() {
            if self.arms[..i].iter().any(|b| b.name == a.name) {
                return Err(CoopError::InconsistentGrasp {
                    grasp: format!("arm '{}'", a.name),
                    reason: "two arms have this name".into(),
                });
            }
        }
        // One grasp per arm.
        let mut grasps: Vec<Option<Grasp>> = vec![None; n];
        for (k, g) in self.grasps.iter().enumerate() {
            if g.arm >= n {
                return Err(CoopError::InconsistentGrasp {
                    grasp: k.to_string(),
                    reason: format!("it names arm {} but the system has {n} arms", g.arm),
                });
            }
            check_finite(&format!("grasp[{k}].point"), g.point.as_slice())?;
            check_finite(&format!("grasp[{k}].rotation"), g.rotation.as_slice())?;
            let err = (g.rotation.transpose() * g.rotation - Matrix3::identity()).amax();
            if err > 1e-9 || (g.rotation.determinant() - 1.0).abs() > 1e-9 {
                return Err(CoopError::InconsistentGrasp {
                    grasp: k.to_string(),
                    reason: "its rotation is not a rotation matrix".into(),
                });
            }
            if grasps[g.arm].is_some() {
                return Err(CoopError::InconsistentGrasp {
                    grasp: k.to_string(),
                    reason: format!(
                        "arm '{}' already has a grasp (one grasp per arm)",
                        self.arms[g.arm].name
                    ),
                });
            }
            grasps[g.arm] = Some(g.clone());
        }
        let mut gs = Vec::with_capacity(n);
        for (i, g) in grasps.into_iter().enumerate() {
            gs.push(g.ok_or_else(|| CoopError::InconsistentGrasp {
                grasp: format!("arm '{}'", self.arms[i].name),
                reason: "this arm holds the object nowhere (no grasp names it)".into(),
            })?);
        }
        for (i, g) in gs.iter().enumerate() {
            if let Some(j) = gs[..i]
                .iter()
                .position(|h| (h.point - g.point).norm() < 1e-9)
            {
                return Err(CoopError::InconsistentGrasp {
                    grasp: i.to_string(),
                    reason: format!(
                        "arms '{}' and '{}' grasp the same point {:?}",
                        self.arms[j].name,
                        self.arms[i].name,
                        g.point.as_slice()
                    ),
                });
            }
        }
        // Gravity.
        let gravity = match self.gravity {
            Some(g) => {
                check_finite("gravity", g.as_slice())?;
                g
            }
            None => {
                let g = self.arms[0].model.gravity();
                for a in &self.arms[1..] {
                    if (a.model.gravity() - g).amax() > 1e-12 {
                        return Err(CoopError::InconsistentGrasp {
                            grasp: format!("arm '{}'", a.name),
                            reason: format!(
                                "its model's gravity {:?} differs from arm '{}''s {:?}; set one gravity for the system",
                                a.model.gravity().as_slice(),
                                self.arms[0].name,
                                g.as_slice()
                            ),
                        });
                    }
                }
                g
            }
        };
        let arms: Vec<Arm> = self
            .arms
            .iter()
            .map(|a| {
                let mut a = a.clone();
                if (a.model.gravity() - gravity).amax() > 0.0 {
                    a.model = Arc::new((*a.model).clone().with_gravity(gravity));
                }
                a
            })
            .collect();
        self.forces.validate(n)?;
        if self.forces.is_shares()
            && let Some(i) = gs.iter().position(|g| g.contact != Contact::Rigid)
        {
            return Err(CoopError::InconsistentGrasp {
                grasp: i.to_string(),
                reason: format!(
                    "load shares (F_i = alpha_i P + F_Ii, specified internal forces) need rigid grasps: arm '{}''s soft point contact cannot carry its share of the object's moment; use free internal forces",
                    arms[i].name
                ),
            });
        }
        for (k, v) in [self.sd.0, self.sd.1].iter().enumerate() {
            if !(v.is_finite() && *v >= 0.0) {
                return Err(CoopError::BadValue {
                    what: if k == 0 { "sd_start" } else { "sd_end" }.into(),
                    value: *v,
                    reason: "a boundary path speed must be finite and >= 0".into(),
                });
            }
        }
        let object = ObjectPath {
            object: self.object.clone(),
            pose: self.pose.clone(),
        };
        // Lift every arm.
        let mut paths = Vec::with_capacity(n);
        for (arm, g) in arms.iter().zip(&gs) {
            paths.push(Arc::new(lift_arm(arm, g, &self.pose, &self.settings.lift)?));
        }
        let mut sys = CoopSystem {
            arms,
            grasps: gs,
            object,
            gravity,
            space: WrenchSpace::Spatial,
            forces: self.forces.clone(),
            limits: self.limits.clone(),
            sd_start: self.sd.0,
            sd_end: self.sd.1,
            paths,
            pivots: Vec::new(),
            tightening: None,
        };
        sys.check_grasps(&self.settings)?;
        let planar = sys.is_planar(&self.settings)?;
        sys.space = match self.settings.space {
            Some(WrenchSpace::Planar) if !planar => {
                return Err(CoopError::BadValue {
                    what: "space".into(),
                    value: 0.0,
                    reason: "the system was declared planar but gravity, the object's motion or an arm leaves the world x-y plane".into(),
                });
            }
            Some(s) => s,
            None if planar => WrenchSpace::Planar,
            None => WrenchSpace::Spatial,
        };
        for (k, l) in sys.limits.iter().enumerate() {
            l.validate(k, n, sys.space)?;
        }
        // The grasps must be able to balance any object wrench.
        let mut ws = sys.workspace();
        let mut pt = SystemPoint::new(&sys);
        sys.eval_point(0.5, false, &mut ws, &mut pt)?;
        let rank = pt.grasp_rank();
        let pivots = crate::forces::pivot_columns(&pt.grasp_matrix());
        if let Some(p) = pivots {
            sys.pivots = p;
        }
        if rank < sys.space.len() || sys.pivots.len() < sys.space.len() {
            return Err(CoopError::InconsistentGrasp {
                grasp: "all".into(),
                reason: format!(
                    "the grasps can exert only {rank} of the {} independent object wrench components (e.g. soft point contacts on one line cannot produce a moment about it)",
                    sys.space.len()
                ),
            });
        }
        Ok(sys)
    }
}

/// The planar angle of an orientation plus `extra` (rad).
fn planar_angle(o: &Orientation, extra: Real, what: &str) -> Result<AnglePath> {
    let yaw_of = |r: &Matrix3<Real>| -> Result<Real> {
        if (r[(2, 2)] - 1.0).abs() > 1e-9 {
            return Err(CoopError::Unsupported(format!(
                "{what}: the planar 3R inverse kinematics needs rotations about the world z axis"
            )));
        }
        Ok(r[(1, 0)].atan2(r[(0, 0)]))
    };
    Ok(match o {
        Orientation::Constant(r) => AnglePath::Constant(yaw_of(r.matrix())? + extra),
        Orientation::Slerp { from, to } => {
            let a = yaw_of(from.matrix())?;
            let b = yaw_of(to.matrix())?;
            let d = (b - a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
            AnglePath::Linear {
                from: a + extra,
                to: a + d + extra,
            }
        }
        Orientation::Planar(a) => match a {
            AnglePath::Constant(c) => AnglePath::Constant(c + extra),
            AnglePath::Linear { from, to } => AnglePath::Linear {
                from: from + extra,
                to: to + extra,
            },
            AnglePath::Path(p) => AnglePath::Path(Arc::new(ShiftedPath {
                inner: p.clone(),
                shift: extra,
            })),
        },
    })
}

/// A one-coordinate path plus a constant.
struct ShiftedPath {
    inner: Arc<dyn Path>,
    shift: Real,
}

impl Path for ShiftedPath {
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    fn domain(&self) -> (Real, Real) {
        self.inner.domain()
    }
    fn eval(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.inner.eval(s, q, dq, ddq);
        q.iter_mut().for_each(|v| *v += self.shift);
    }
    fn eval_left(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.inner.eval_left(s, q, dq, ddq);
        q.iter_mut().for_each(|v| *v += self.shift);
    }
    fn breakpoints(&self) -> Vec<Real> {
        self.inner.breakpoints()
    }
}

/// The orientation of a frame fixed at `rg` in the object frame.
fn composed_orientation(o: &Orientation, rg: &Matrix3<Real>) -> Result<Orientation> {
    let rg = nalgebra::Rotation3::from_matrix_unchecked(*rg);
    Ok(match o {
        Orientation::Constant(r) => Orientation::Constant(r * rg),
        Orientation::Slerp { from, to } => Orientation::Slerp {
            from: from * rg,
            to: to * rg,
        },
        Orientation::Planar(a) => {
            let m = rg.matrix();
            if (m[(2, 2)] - 1.0).abs() > 1e-9 {
                return Err(CoopError::Unsupported(
                    "a planar object orientation with a grasp rotation that is not about z cannot be expressed as a pose path; use a constant or slerp orientation".into(),
                ));
            }
            Orientation::Planar(planar_angle(
                &Orientation::Planar(a.clone()),
                m[(1, 0)].atan2(m[(0, 0)]),
                "grasp",
            )?)
        }
    })
}

/// Lifts one arm's grasp path to its joint path.
fn lift_arm(arm: &Arm, g: &Grasp, pose: &PosePath, opts: &LiftOptions) -> Result<LiftedPath> {
    let point = OffsetPointPath::new(pose.clone(), g.point).map_err(|source| CoopError::Path {
        what: format!("grasp of arm '{}'", arm.name),
        source,
    })?;
    let point: Arc<dyn CartesianPath> = Arc::new(point);
    let ik_err = |source| CoopError::Ik {
        arm: arm.name.clone(),
        source,
    };
    match &arm.ik {
        ArmIk::Planar3R { elbow } => {
            let (planar, offset) = planar_3r_of(arm, *elbow)?;
            let yaw = g.rotation[(1, 0)].atan2(g.rotation[(0, 0)]);
            if (g.rotation[(2, 2)] - 1.0).abs() > 1e-9 {
                return Err(CoopError::InconsistentGrasp {
                    grasp: format!("arm '{}'", arm.name),
                    reason: "a planar 3R arm's grasp rotation must be about the z axis".into(),
                });
            }
            let angle = planar_angle(
                &pose.orientation,
                yaw - offset,
                &format!("arm '{}'", arm.name),
            )?;
            let ik = planar.ik(point, angle).map_err(ik_err)?;
            lift(&ik, &[0.0; 3], opts).map_err(ik_err)
        }
        ArmIk::Numeric { start, options } => {
            let task = match g.contact {
                Contact::Rigid => IkTask::Pose(
                    PosePath::new(point, composed_orientation(&pose.orientation, &g.rotation)?)
                        .map_err(ik_err)?,
                ),
                Contact::SoftPoint => IkTask::Position(point),
            };
            let ik = NumericIk::new((*arm.model).clone(), arm.grasp_frame, task)
                .map_err(ik_err)?
                .with_options(*options);
            lift(&ik, start, opts).map_err(ik_err)
        }
    }
}

/// Reusable buffers for [`CoopSystem::eval_point`] (one per thread).
#[derive(Clone, Debug)]
pub struct Workspace {
    data: Vec<Data>,
}

/// One arm at one path parameter.
#[derive(Clone, Debug)]
pub struct ArmPoint {
    /// Joint positions (rad or m, length dof).
    pub q: Vec<Real>,
    /// `q' = dq/ds` (length dof).
    pub dq: Vec<Real>,
    /// `q'' = d^2q/ds^2` (length dof).
    pub ddq: Vec<Real>,
    /// Torque coefficients without the object: `tau = a u + b x + c + ...` (length dof); `c`
    /// includes Coulomb friction in the direction of motion.
    pub a: Vec<Real>,
    /// See `a`.
    pub b: Vec<Real>,
    /// See `a`.
    pub c: Vec<Real>,
    /// The grasp frame's Jacobian (6 x dof, world-aligned at the grasp point).
    pub jacobian: Matrix6xX<Real>,
    /// The grasp point (m, world).
    pub grasp: Vector3<Real>,
    /// Joint torques per unit of the arm's force variables (dof x k_i): for a rigid grasp the
    /// variables are its wrench at the object's centre of mass (the used components, world
    /// axes); for a soft point contact the force at the grasp point.
    pub tq: DMatrix<Real>,
    /// The object wrench at the centre of mass per unit of the arm's force variables
    /// (k x k_i, k = number of used components).
    pub gw: DMatrix<Real>,
}

/// Everything at one path parameter.
#[derive(Clone, Debug)]
pub struct SystemPoint {
    /// Path parameter.
    pub s: Real,
    /// The object's motion.
    pub object: ObjectPoint,
    /// The wrench the object needs (full 6-vectors).
    pub wrench: RequiredWrench,
    /// Unit tangent, normal and binormal of the centre of mass's path (world).
    pub frame: [Vector3<Real>; 3],
    /// Per arm.
    pub arms: Vec<ArmPoint>,
    /// Used components (indices into 6-vectors).
    pub comps: &'static [usize],
}

impl SystemPoint {
    /// Buffers sized for `sys`.
    pub fn new(sys: &CoopSystem) -> Self {
        let k = sys.space.len();
        let arms = sys
            .arms
            .iter()
            .zip(&sys.grasps)
            .map(|(a, g)| {
                let n = a.model.dof();
                let ki = sys.force_vars(g.contact);
                ArmPoint {
                    q: vec![0.0; n],
                    dq: vec![0.0; n],
                    ddq: vec![0.0; n],
                    a: vec![0.0; n],
                    b: vec![0.0; n],
                    c: vec![0.0; n],
                    jacobian: Matrix6xX::zeros(n),
                    grasp: Vector3::zeros(),
                    tq: DMatrix::zeros(n, ki),
                    gw: DMatrix::zeros(k, ki),
                }
            })
            .collect();
        let zero = Vector6::zeros();
        Self {
            s: 0.0,
            object: ObjectPoint {
                com: Vector3::zeros(),
                dcom: Vector3::zeros(),
                ddcom: Vector3::zeros(),
                rot: Matrix3::identity(),
                omega: Vector3::zeros(),
                domega: Vector3::zeros(),
                origin: Vector3::zeros(),
            },
            wrench: RequiredWrench {
                h: zero,
                c1: zero,
                c0: zero,
            },
            frame: [Vector3::x(), Vector3::y(), Vector3::z()],
            arms,
            comps: sys.space.components(),
        }
    }

    /// A 6-vector reduced to the used components: the first `comps.len()` entries, the rest
    /// zero.
    pub fn reduce(&self, v: &Vector6<Real>) -> [Real; 6] {
        let mut out = [0.0; 6];
        for (o, &c) in out.iter_mut().zip(self.comps) {
            *o = v[c];
        }
        out
    }

    /// The reduced axis vector of a wrench component: the unit force direction or moment axis
    /// (as [`SystemPoint::reduce`] gives it).
    pub fn component_axis(&self, c: Component) -> [Real; 6] {
        let [t, n, b] = self.frame;
        let full = match c {
            Component::Tangent => Vector6::new(t.x, t.y, t.z, 0.0, 0.0, 0.0),
            Component::Normal => Vector6::new(n.x, n.y, n.z, 0.0, 0.0, 0.0),
            Component::Binormal => Vector6::new(b.x, b.y, b.z, 0.0, 0.0, 0.0),
            Component::MomentX => Vector6::new(0.0, 0.0, 0.0, 1.0, 0.0, 0.0),
            Component::MomentY => Vector6::new(0.0, 0.0, 0.0, 0.0, 1.0, 0.0),
            Component::MomentZ => Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
        };
        self.reduce(&full)
    }

    /// The grasp matrix `G = [gw_1 ... gw_n]` (k x sum k_i).
    pub fn grasp_matrix(&self) -> DMatrix<Real> {
        let k = self.comps.len();
        let m: usize = self.arms.iter().map(|a| a.gw.ncols()).sum();
        let mut g = DMatrix::zeros(k, m);
        let mut col = 0;
        for a in &self.arms {
            g.view_mut((0, col), (k, a.gw.ncols())).copy_from(&a.gw);
            col += a.gw.ncols();
        }
        g
    }

    /// Numerical rank of the grasp matrix.
    pub fn grasp_rank(&self) -> usize {
        let g = self.grasp_matrix();
        let sv = g.singular_values();
        let tol = 1e-9 * sv.iter().fold(0.0, |m: Real, v| m.max(*v)).max(1.0);
        sv.iter().filter(|v| **v > tol).count()
    }
}

impl CoopSystem {
    /// Number of arms.
    pub fn n_arms(&self) -> usize {
        self.arms.len()
    }

    /// Number of force variables of a grasp of kind `contact`.
    pub fn force_vars(&self, contact: Contact) -> usize {
        match contact {
            Contact::Rigid => self.space.len(),
            Contact::SoftPoint => self.space.force_len(),
        }
    }

    /// Fresh buffers.
    pub fn workspace(&self) -> Workspace {
        Workspace {
            data: self.arms.iter().map(|a| a.model.create_data()).collect(),
        }
    }

    /// Joint path breakpoints of all arms and the object path, merged.
    pub fn breakpoints(&self) -> Vec<Real> {
        let mut b = self.object.pose.breakpoints();
        for p in &self.paths {
            b.extend(p.breakpoints());
        }
        b.sort_by(|x, y| x.total_cmp(y));
        b.dedup();
        b
    }

    /// Evaluates every arm and the object at `s` (limits from the left at breakpoints when
    /// `left`) into `out`.
    pub fn eval_point(
        &self,
        s: Real,
        left: bool,
        ws: &mut Workspace,
        out: &mut SystemPoint,
    ) -> Result<()> {
        out.s = s;
        out.object = self.object.eval(s, left);
        out.wrench = self.object.required_wrench(&out.object, &self.gravity);
        out.frame = self.path_frame(&out.object);
        let com = out.object.com;
        let comps = self.space.components();
        for (i, arm) in self.arms.iter().enumerate() {
            let ap = &mut out.arms[i];
            let model: &Model = &arm.model;
            let merr = |source| CoopError::Model {
                arm: arm.name.clone(),
                source,
            };
            if left {
                self.paths[i].eval_left(s, &mut ap.q, &mut ap.dq, &mut ap.ddq);
            } else {
                self.paths[i].eval(s, &mut ap.q, &mut ap.dq, &mut ap.ddq);
            }
            let data = &mut ws.data[i];
            path_torque_coefficients(
                model, data, &ap.q, &ap.dq, &ap.ddq, &mut ap.a, &mut ap.b, &mut ap.c,
            )
            .map_err(merr)?;
            for j in 0..model.dof() {
                let cf = model.joint(j).actuator.coulomb_friction;
                if cf != 0.0 {
                    ap.c[j] += cf * ap.dq[j].signum() * (ap.dq[j] != 0.0) as i32 as Real;
                }
            }
            // The joints are placed for ap.q by path_torque_coefficients.
            let jac = frame_jacobian_at_last_q(model, data, arm.grasp_frame).map_err(merr)?;
            ap.jacobian.copy_from(jac);
            let f = model.frame(arm.grasp_frame).map_err(merr)?;
            ap.grasp = match f.body {
                Some(b) => data.body_placement(b).compose(&f.placement).pos,
                None => f.placement.pos,
            };
            let jac = &ap.jacobian;
            match self.grasps[i].contact {
                Contact::Rigid => {
                    // tau = J_lin^T f + J_ang^T (m_c + d x f), d = c - g: joint j's row of the
                    // force part is (lin_j + ang_j x d)^T.
                    let d = com - ap.grasp;
                    for j in 0..model.dof() {
                        let lin = Vector3::new(jac[(0, j)], jac[(1, j)], jac[(2, j)]);
                        let ang = Vector3::new(jac[(3, j)], jac[(4, j)], jac[(5, j)]);
                        let force = lin + ang.cross(&d);
                        for (col, &c) in comps.iter().enumerate() {
                            ap.tq[(j, col)] = if c < 3 { force[c] } else { ang[c - 3] };
                        }
                    }
                    ap.gw.fill_with_identity();
                }
                Contact::SoftPoint => {
                    let r = ap.grasp - com;
                    let nf = self.space.force_len();
                    for col in 0..nf {
                        for j in 0..model.dof() {
                            ap.tq[(j, col)] = jac[(col, j)];
                        }
                        // COM wrench of a unit force along axis col at r: (e, r x e).
                        let mut e = Vector3::zeros();
                        e[col] = 1.0;
                        let m = r.cross(&e);
                        let full = Vector6::new(e.x, e.y, e.z, m.x, m.y, m.z);
                        for (row, &c) in comps.iter().enumerate() {
                            ap.gw[(row, col)] = full[c];
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// The path frame `[e_t, e_n, e_b]` at a point of the object's motion.
    fn path_frame(&self, p: &ObjectPoint) -> [Vector3<Real>; 3] {
        let speed = p.dcom.norm();
        let z = Vector3::z();
        if speed <= 1e-12 {
            return [Vector3::x(), Vector3::y(), z];
        }
        let t = p.dcom / speed;
        if self.space == WrenchSpace::Planar {
            return [t, z.cross(&t), z];
        }
        let curv = p.ddcom - t * p.ddcom.dot(&t);
        let n = if curv.norm() > 1e-9 * speed * speed {
            curv.normalize()
        } else {
            let up = if self.gravity.norm() > 0.0 {
                -self.gravity.normalize()
            } else {
                z
            };
            let mut v = up - t * up.dot(&t);
            if v.norm() < 1e-9 {
                let x = Vector3::x();
                v = x - t * x.dot(&t);
                if v.norm() < 1e-9 {
                    let y = Vector3::y();
                    v = y - t * y.dot(&t);
                }
            }
            v.normalize()
        };
        [t, n, t.cross(&n)]
    }

    /// Checks, at sample points, that each arm's grasp frame sits on its grasp (position, and
    /// orientation for rigid grasps) within the tolerance.
    fn check_grasps(&self, settings: &BuildSettings) -> Result<()> {
        let m = settings.check_samples.max(2);
        let mut data: Vec<Data> = self.arms.iter().map(|a| a.model.create_data()).collect();
        for k in 0..m {
            let s = k as Real / (m - 1) as Real;
            let o = self.object.eval(s, false);
            for (i, arm) in self.arms.iter().enumerate() {
                let g = &self.grasps[i];
                let n = arm.model.dof();
                let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                self.paths[i].eval(s, &mut q, &mut dq, &mut ddq);
                let f =
                    tandem_model::frame_placement(&arm.model, &mut data[i], &q, arm.grasp_frame)
                        .map_err(|source| CoopError::Model {
                            arm: arm.name.clone(),
                            source,
                        })?;
                let target = o.origin + o.rot * g.point;
                let dp = (f.pos - target).norm();
                let dr = if g.contact == Contact::Rigid {
                    tandem_path::rotation_log(&(f.rot.transpose() * o.rot * g.rotation)).norm()
                } else {
                    0.0
                };
                if dp > settings.grasp_tolerance || dr > settings.grasp_tolerance {
                    return Err(CoopError::InconsistentGrasp {
                        grasp: format!("arm '{}'", arm.name),
                        reason: format!(
                            "at s = {s:.4} its grasp frame is {dp:.3e} m and {dr:.3e} rad away from the grasp on the object (tolerance {:.1e}): the arm model and its inverse kinematics disagree",
                            settings.grasp_tolerance
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    /// Whether gravity, the object's motion and every arm's grasp Jacobian lie in the world x-y
    /// plane (checked at sample points).
    fn is_planar(&self, settings: &BuildSettings) -> Result<bool> {
        if self.gravity.z.abs() > 0.0 {
            return Ok(false);
        }
        let m = settings.check_samples.max(2);
        let mut ws = self.workspace();
        // Evaluate with a spatial frame so that nothing is dropped.
        let mut probe = self.clone();
        probe.space = WrenchSpace::Spatial;
        let mut pt = SystemPoint::new(&probe);
        let z0 = self.object.eval(0.0, false).com.z;
        for k in 0..m {
            let s = k as Real / (m - 1) as Real;
            probe.eval_point(s, false, &mut ws, &mut pt)?;
            let o = &pt.object;
            let tol = 1e-12;
            let off_plane = [
                o.dcom.z,
                o.ddcom.z,
                o.com.z - z0,
                o.omega.x,
                o.omega.y,
                o.domega.x,
                o.domega.y,
            ];
            if off_plane
                .iter()
                .any(|v| v.abs() > tol * (1.0 + o.com.norm()))
            {
                return Ok(false);
            }
            let w = &pt.wrench;
            let wscale = w.h.amax().max(w.c1.amax()).max(w.c0.amax()).max(1.0);
            for v in [&w.h, &w.c1, &w.c0] {
                if (2..5).any(|c| v[c].abs() > 1e-12 * wscale) {
                    return Ok(false);
                }
            }
            for a in &pt.arms {
                let scale = a.jacobian.amax().max(1.0);
                for r in [2, 3, 4] {
                    if a.jacobian.row(r).amax() > 1e-12 * scale {
                        return Ok(false);
                    }
                }
                if (a.grasp.z - z0).abs() > 1e-9 {
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }
}
