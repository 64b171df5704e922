//! Cooperating arms carrying an object: the file's sections ([`CoopFile`]: `[object]`,
//! `[[arm]]`, `[[grasp]]`, `[internal_forces]`, and the shared `[boundary]`, `[planner]`,
//! `[output]`), and the scenario they build ([`CoopScenario`]: tandem-coop's [`CoopSystem`],
//! the method and its settings). Field by field in `docs/scenarios.md` (section "Scenario
//! files: cooperating arms"). Model files are resolved relative to the scenario file.

use crate::error::{Result, ScenarioError};
use crate::methods::CoopPlanner;
use crate::sections::{
    BlendSpec, BoundarySpec, OutputChoice, OutputSpec, Overrides, PlannerSpec, PoseSpec, finite,
    keyword, not_here, stage_count,
};
use crate::source::SourceFile;
use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};
use serde::Deserialize;
use std::path::PathBuf;
use std::sync::Arc;
use tandem_coop::{
    Arm, ArmIk, BuildSettings, Component, Contact, CoopError, CoopMethod, CoopPlan, CoopSystem,
    CoopSystemBuilder, ForceLimit, ForceModel, Grasp, Object, PlanSettings, WrenchSpace,
};
use tandem_model::Transform;
use tandem_path::{
    AnglePath, CartesianPath, CircularArc, CornerBlend, Elbow, Line, NumericIkOptions, Orientation,
    Polyline, PosePath,
};
use toml::Spanned;

/// A cooperating-arms scenario file, section by section.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoopFile {
    /// Scenario name (default: the file name).
    pub name: Option<String>,
    /// Free text.
    pub description: Option<String>,
    /// Gravity for every arm (m/s^2, world); default: the arms' models' (they must agree).
    pub gravity: Option<[f64; 3]>,
    /// Which wrench components the problem has. Default `"auto"`.
    pub space: Option<SpaceSpec>,
    /// The carried object.
    pub object: ObjectSpec,
    /// The arms.
    #[serde(rename = "arm")]
    pub arms: Vec<ArmSpec>,
    /// The grasps (one per arm).
    #[serde(rename = "grasp")]
    pub grasps: Vec<GraspSpec>,
    /// How the arms share the load.
    #[serde(default)]
    pub internal_forces: InternalForcesSpec,
    /// Path speeds at the ends.
    #[serde(default)]
    pub boundary: BoundarySpec,
    /// Planner choice and settings.
    #[serde(default)]
    pub planner: PlannerSpec<CoopPlanner>,
    /// What to write (`folder`, `plots`).
    #[serde(default)]
    pub output: OutputSpec,
}

/// `space`: which wrench components the problem has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum SpaceSpec {
    /// Planar when gravity, the object's motion and every arm lie in the world x-y plane, else
    /// spatial.
    Auto,
    /// Forces `fx, fy` and moment `mz`.
    Planar,
    /// All 6 components.
    Spatial,
}

/// `[object]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the object frame (m). Default the origin.
    #[serde(default)]
    pub com: [f64; 3],
    /// Inertia about the centre of mass, object axes (kg m^2). Default zero.
    #[serde(default)]
    pub inertia: InertiaSpec,
    /// The path of the object frame.
    pub path: ObjectPathSpec,
}

/// An inertia tensor (kg m^2).
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertiaSpec {
    /// `I_xx` (kg m^2).
    #[serde(default)]
    pub ixx: f64,
    /// `I_yy` (kg m^2).
    #[serde(default)]
    pub iyy: f64,
    /// `I_zz` (kg m^2).
    #[serde(default)]
    pub izz: f64,
    /// `I_xy` (kg m^2).
    #[serde(default)]
    pub ixy: f64,
    /// `I_xz` (kg m^2).
    #[serde(default)]
    pub ixz: f64,
    /// `I_yz` (kg m^2).
    #[serde(default)]
    pub iyz: f64,
}

/// `[object.path]`: the object frame's position along a line, polyline or arc, and its
/// orientation.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectPathSpec {
    /// `"line"` (2 points), `"polyline"` (>= 2 vertices) or `"arc"` (3 points: start, via, end).
    pub shape: Spanned<String>,
    /// Points (m, world).
    pub points: Vec<[f64; 3]>,
    /// Corner blends of a polyline ([`BlendSpec`], default sharp).
    pub blend: Option<Spanned<BlendSpec>>,
    /// Blend radius (m) next to `blend = "circular"` (the older flat form).
    pub radius: Option<f64>,
    /// Sharpness (1/m^2) next to `blend = "clothoid"` (the older flat form).
    pub sharpness: Option<f64>,
    /// The orientation. Default constant identity.
    #[serde(default)]
    pub orientation: OrientationSpec,
}

/// The kind of the object's orientation along the path.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum OrientationKind {
    /// Constant (`rpy`).
    #[default]
    Constant,
    /// A rotation about world z, linear in s from `from` to `to` (rad).
    Planar,
    /// Spherical linear interpolation from `from_rpy` to `to_rpy`.
    Slerp,
}

/// The object's orientation along the path.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrientationSpec {
    /// The kind. Default constant.
    #[serde(default)]
    pub kind: OrientationKind,
    /// Roll, pitch, yaw (rad) of a constant orientation.
    #[serde(default)]
    pub rpy: [f64; 3],
    /// Planar: start angle (rad).
    pub from: Option<f64>,
    /// Planar: end angle (rad).
    pub to: Option<f64>,
    /// Slerp: start roll, pitch, yaw (rad).
    pub from_rpy: Option<[f64; 3]>,
    /// Slerp: end roll, pitch, yaw (rad).
    pub to_rpy: Option<[f64; 3]>,
}

/// `[[arm]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// Name (unique; grasps refer to it).
    pub name: String,
    /// Tandem model file (`.toml`), relative to the scenario file.
    pub model: Option<String>,
    /// URDF file, relative to the scenario file.
    pub urdf: Option<String>,
    /// Placement of the robot's base in the world.
    #[serde(default)]
    pub base: PoseSpec,
    /// The frame that holds the object (its origin is the grasp point).
    pub grasp_frame: String,
    /// Symmetric joint torque limits (N m or N), one per joint; default the model's efforts.
    pub torque_limits: Option<Vec<f64>>,
    /// Inverse kinematics.
    pub ik: IkSpec,
}

/// The kind of an arm's inverse kinematics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum IkKind {
    /// The closed form of a planar 3R arm.
    #[serde(rename = "planar_3r")]
    Planar3R,
    /// Numerical IK on any arm.
    Numeric,
}

/// The elbow branch of a planar 3R arm: the sign of `q2`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum ElbowSpec {
    /// `q2 > 0`.
    Positive,
    /// `q2 < 0`.
    Negative,
}

/// The inverse kinematics of an arm.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IkSpec {
    /// `"planar_3r"` (closed form) or `"numeric"`.
    pub kind: IkKind,
    /// Planar 3R: `"positive"` or `"negative"` (the sign of `q2`).
    pub elbow: Option<ElbowSpec>,
    /// Numeric: the configuration Newton starts from at s = 0 (rad or m).
    pub start: Option<Vec<f64>>,
    /// Numeric: check the model's joint position limits (default true).
    pub check_joint_limits: Option<bool>,
}

/// `[[grasp]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspSpec {
    /// The arm's name.
    pub arm: String,
    /// The grasp point in the object frame (m).
    pub point: [f64; 3],
    /// `"rigid"` (default) or `"soft_point"`.
    #[serde(default = "rigid")]
    pub contact: Contact,
    /// Orientation of the arm's grasp frame in the object frame (roll, pitch, yaw; rad).
    #[serde(default)]
    pub rpy: [f64; 3],
}

fn rigid() -> Contact {
    Contact::Rigid
}

/// `internal_forces.model`: how the arms share the load.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum ForceModelKind {
    /// `F_i = alpha_i P` (load shares, no internal forces).
    #[default]
    Zero,
    /// `F_i = alpha_i P + F_Ii` with the given internal wrenches.
    Specified,
    /// Only the object equation, and the limits.
    Free,
}

/// `[internal_forces]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InternalForcesSpec {
    /// The model. Default zero.
    #[serde(default)]
    pub model: ForceModelKind,
    /// For `"specified"`: each arm's internal wrench `[fx, fy, fz, mx, my, mz]` (N, N m; object
    /// axes, at the centre of mass), in the order of the `[[arm]]` sections; they must cancel.
    pub specified: Option<Vec<[f64; 6]>>,
    /// Limits on components of each arm's wrench (equation (8)).
    #[serde(default, rename = "limit")]
    pub limits: Vec<ForceLimitSpec>,
}

/// `[[internal_forces.limit]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceLimitSpec {
    /// The arm's name; default every arm.
    pub arm: Option<String>,
    /// `"tangent"`, `"normal"`, `"binormal"`, `"moment_x"`, `"moment_y"`, `"moment_z"`.
    pub component: Component,
    /// `[lo, hi]` (N or N m).
    pub range: [f64; 2],
}

/// A cooperating-arms scenario, built: the system, the planner and what to write.
#[derive(Clone, Debug)]
pub struct CoopScenario {
    /// The scenario's name.
    pub name: String,
    /// Its description.
    pub description: Option<String>,
    /// The scenario file.
    pub file: PathBuf,
    /// The arms, the object, the grasps and the force model.
    pub system: CoopSystem,
    /// The planner.
    pub method: CoopMethod,
    /// Its settings.
    pub settings: PlanSettings,
    /// Certified planning (`tandem_coop::certify`): replan until the motion holds every limit
    /// between the gridpoints too; false: the planner's own plan.
    pub certify: bool,
    /// Output settings (`trajectory.csv` is written at the gridpoints, so `dt` is none).
    pub output: OutputChoice,
}

impl CoopScenario {
    /// Plans with the scenario's method. A grid plan that never gets across a stage (zero path
    /// speed at both ends, an infinite duration) is infeasible on that grid
    /// ([`crate::plan::stalled_stage`]), as for a single arm; NI's duration comes from its fine
    /// profile, so a plan of finite duration stands whatever its coarse samples are.
    pub fn plan(&self) -> Result<CoopPlan> {
        let mut p = tandem_coop::plan(&self.system, self.method, &self.settings)
            .map_err(|e| SourceFile::reread(&self.file).coop_error(e))?;
        if !p.duration.is_finite()
            && let Some(stall) = crate::plan::stalled_stage(&p.outcome)
        {
            p.outcome = tandem_topp::Outcome::Infeasible(stall);
        }
        Ok(p)
    }
}

fn rot(rpy: [f64; 3]) -> Matrix3<f64> {
    Transform::from_xyz_rpy([0.0; 3], rpy).rot
}

impl CoopFile {
    /// Builds the scenario: loads the arms' models, lifts each grasp path by inverse
    /// kinematics and checks the grasps (tandem-coop's [`CoopSystemBuilder`]); `over` replaces
    /// the file's planner, stages and output settings.
    pub fn build(&self, source: &SourceFile, over: &Overrides) -> Result<CoopScenario> {
        let name = source.name(self.name.as_deref());
        let p = &self.planner;
        let why = "does not apply to cooperating arms (their planner settings: method, stages, ni_refinement, old_algorithm, certify)";
        not_here(
            source,
            "planner",
            &[
                ("compare", !p.compare.is_empty()),
                ("gridpoints", p.gridpoints.is_some()),
                ("auto_grid", p.auto_grid.is_some()),
                ("dp", p.dp.is_some()),
            ],
            why,
        )?;
        let certify = over.certify.or(p.certify).unwrap_or(true);
        let o = &self.output;
        not_here(
            source,
            "output",
            &[("parameterization", o.parameterization.is_some())],
            "does not apply to cooperating arms",
        )?;
        let method = match (&over.method, &p.method) {
            (Some(m), _) => {
                m.parse::<CoopPlanner>()
                    .map_err(|e| ScenarioError::input(format!("--method {m}: {e}")))?
                    .0
            }
            (None, Some(m)) => m.get_ref().0,
            (None, None) => CoopMethod::LppNi,
        };
        if over.gridpoints == Some(0) {
            return Err(ScenarioError::input(
                "--gridpoints 0: a grid needs at least 1 stage",
            ));
        }
        let system = self.system(source)?;
        let mut settings = PlanSettings::default();
        if let Some(n) = self.stages(source)? {
            settings.stages = n;
        }
        if let Some(r) = p.ni_refinement {
            settings.ni_refinement = r.max(1);
        }
        if let Some(a) = p.old_algorithm {
            settings.old_algorithm = a;
        }
        if let Some(n) = over.gridpoints {
            settings.stages = n;
        }
        let output = self.output.choice(source, &name, over)?;
        Ok(CoopScenario {
            name,
            description: self.description.clone(),
            file: source.file.clone(),
            system,
            method,
            settings,
            certify,
            output,
        })
    }

    /// `planner.stages`, checked (1 to `tandem_topp::MAX_UNIFORM_STAGES`), if given.
    fn stages(&self, source: &SourceFile) -> Result<Option<usize>> {
        let Some(n) = self.planner.stages else {
            return Ok(None);
        };
        stage_count(source, "planner.stages", n)?;
        Ok(Some(n))
    }

    /// The system of the file (model files relative to it).
    pub fn system(&self, source: &SourceFile) -> Result<CoopSystem> {
        let o = &self.object;
        let i = &o.inertia;
        let object = Object {
            mass: o.mass,
            com: Vector3::from(o.com),
            inertia: Matrix3::new(
                i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
            ),
        };
        let pose = self.object_pose(source)?;
        let mut b = CoopSystemBuilder::new(object, pose);
        for (k, a) in self.arms.iter().enumerate() {
            b.arm(self.build_arm(source, k, a)?);
        }
        for (k, g) in self.grasps.iter().enumerate() {
            let arm = self
                .arms
                .iter()
                .position(|a| a.name == g.arm)
                .ok_or_else(|| {
                    source.coop_error_at(
                        &format!("grasp[{k}].arm"),
                        CoopError::InconsistentGrasp {
                            grasp: k.to_string(),
                            reason: format!(
                                "it names arm '{}', which no [[arm]] section defines",
                                g.arm
                            ),
                        },
                    )
                })?;
            finite(source, &format!("grasp[{k}].rpy"), &g.rpy)?;
            b.grasp(Grasp {
                arm,
                point: Vector3::from(g.point),
                rotation: rot(g.rpy),
                contact: g.contact,
            });
        }
        let f = &self.internal_forces;
        let forces = match f.model {
            ForceModelKind::Zero => ForceModel::zero_internal(),
            ForceModelKind::Free => ForceModel::Free,
            ForceModelKind::Specified => {
                let v = f.specified.as_ref().ok_or_else(|| {
                    source.error_at_field(
                        "internal_forces.model",
                        "internal_forces.specified: model = \"specified\" needs one wrench per arm",
                    )
                })?;
                ForceModel::Shares {
                    internal: v.iter().map(|w| Vector6::from_row_slice(w)).collect(),
                }
            }
        };
        b.forces(forces);
        for (k, l) in f.limits.iter().enumerate() {
            let arm = match &l.arm {
                None => None,
                Some(name) => Some(self.arms.iter().position(|a| &a.name == name).ok_or_else(
                    || {
                        let at = format!("internal_forces.limit[{k}].arm");
                        source.error_at_field(
                            &at,
                            format!("{at} = '{name}': no [[arm]] has this name"),
                        )
                    },
                )?),
            };
            b.limit(ForceLimit {
                arm,
                component: l.component,
                lo: l.range[0],
                hi: l.range[1],
            });
        }
        b.boundary(self.boundary.sd_start, self.boundary.sd_end);
        if let Some(g) = self.gravity {
            b.gravity(Vector3::from(g));
        }
        let space = match self.space {
            None | Some(SpaceSpec::Auto) => None,
            Some(SpaceSpec::Planar) => Some(WrenchSpace::Planar),
            Some(SpaceSpec::Spatial) => Some(WrenchSpace::Spatial),
        };
        let mut settings = BuildSettings {
            space,
            ..BuildSettings::default()
        };
        if let Some(n) = self.stages(source)? {
            // Make the joint paths exact on the output grid.
            settings.lift.extra_knots = (0..=n).map(|k| k as f64 / n as f64).collect();
        }
        b.settings(settings);
        b.build().map_err(|e| source.coop_error(e))
    }

    fn build_arm(&self, source: &SourceFile, k: usize, a: &ArmSpec) -> Result<Arm> {
        let (field, file) = match (&a.model, &a.urdf) {
            (Some(m), None) => ("model", m),
            (None, Some(u)) => ("urdf", u),
            _ => {
                return Err(source.error_at_field(
                    &format!("arm[{k}]"),
                    format!(
                        "arm[{k}] ('{}'): give exactly one of model = \"....toml\" or urdf = \"....urdf\"",
                        a.name
                    ),
                ));
            }
        };
        let at = format!("arm[{k}].{field}");
        let model = tandem_model::model_from_file(source.resolve(file)).map_err(|e| {
            source.coop_error_at(
                &at,
                CoopError::Model {
                    arm: a.name.clone(),
                    source: e,
                },
            )
        })?;
        finite(source, &format!("arm[{k}].base.xyz"), &a.base.xyz)?;
        finite(source, &format!("arm[{k}].base.rpy"), &a.base.rpy)?;
        let model = model.with_base_pose(&Transform::from_xyz_rpy(a.base.xyz, a.base.rpy));
        let at = format!("arm[{k}].ik");
        let ik = match a.ik.kind {
            IkKind::Planar3R => ArmIk::Planar3R {
                elbow: match a.ik.elbow {
                    Some(ElbowSpec::Positive) => Elbow::Positive,
                    Some(ElbowSpec::Negative) => Elbow::Negative,
                    None => {
                        return Err(source.error_at_field(
                            &at,
                            format!("{at}: planar_3r needs elbow = \"positive\" or \"negative\""),
                        ));
                    }
                },
            },
            IkKind::Numeric => ArmIk::Numeric {
                start: a.ik.start.clone().ok_or_else(|| {
                    source.error_at_field(
                        &at,
                        format!("{at}: numeric IK needs a start configuration (start = [...])"),
                    )
                })?,
                options: NumericIkOptions {
                    check_joint_limits: a.ik.check_joint_limits.unwrap_or(true),
                    ..NumericIkOptions::default()
                },
            },
        };
        let arm = Arm::new(&a.name, model, &a.grasp_frame, ik)
            .map_err(|e| source.coop_error_at(&format!("arm[{k}].grasp_frame"), e))?;
        match &a.torque_limits {
            Some(t) => arm
                .with_torque_limits(t.clone())
                .map_err(|e| source.coop_error_at(&format!("arm[{k}].torque_limits"), e)),
            None => Ok(arm),
        }
    }

    fn object_pose(&self, source: &SourceFile) -> Result<PosePath> {
        let p = &self.object.path;
        let pts: Vec<Vector3<f64>> = p.points.iter().map(|v| Vector3::from(*v)).collect();
        for (k, v) in p.points.iter().enumerate() {
            finite(source, &format!("object.path.points[{k}]"), v)?;
        }
        let perr = |source_error| {
            source.coop_error_at(
                "object.path",
                CoopError::Path {
                    what: "object.path".into(),
                    source: source_error,
                },
            )
        };
        let shape = keyword(
            source,
            "object.path.shape",
            &p.shape,
            &["line", "polyline", "arc"],
        )?;
        let need = |n: usize| -> Result<()> {
            if pts.len() != n {
                return Err(source.error_at_field(
                    "object.path.points",
                    format!(
                        "object.path.points ({shape}) has {} entries, expected {n}",
                        pts.len()
                    ),
                ));
            }
            Ok(())
        };
        let position: Arc<dyn CartesianPath> = match shape {
            "line" => {
                need(2)?;
                Arc::new(Line::new(pts[0], pts[1]).map_err(perr)?)
            }
            "arc" => {
                need(3)?;
                Arc::new(CircularArc::through(pts[0], pts[1], pts[2]).map_err(perr)?)
            }
            // "polyline", the last shape keyword() admits.
            _ => Arc::new(Polyline::new(&pts, self.object_blend(source)?).map_err(perr)?),
        };
        let o = &p.orientation;
        let orientation = match o.kind {
            OrientationKind::Constant => {
                finite(source, "object.path.orientation.rpy", &o.rpy)?;
                Orientation::Constant(Rotation3::from_matrix_unchecked(rot(o.rpy)))
            }
            OrientationKind::Planar => {
                let (from, to) = (o.from.unwrap_or(0.0), o.to.unwrap_or(0.0));
                Orientation::Planar(AnglePath::Linear { from, to })
            }
            OrientationKind::Slerp => {
                let f = o.from_rpy.unwrap_or([0.0; 3]);
                let t = o.to_rpy.unwrap_or([0.0; 3]);
                Orientation::Slerp {
                    from: Rotation3::from_matrix_unchecked(rot(f)),
                    to: Rotation3::from_matrix_unchecked(rot(t)),
                }
            }
        };
        PosePath::new(position, orientation).map_err(|e| {
            source.coop_error_at(
                "object.path.orientation",
                CoopError::Path {
                    what: "object.path.orientation".into(),
                    source: e,
                },
            )
        })
    }

    /// The polyline's corner blend: `blend` as for every path, or the older flat form
    /// (`blend = "circular"` with `radius` next to it).
    fn object_blend(&self, source: &SourceFile) -> Result<CornerBlend> {
        let p = &self.object.path;
        let Some(b) = &p.blend else {
            return not_here(
                source,
                "object.path",
                &[
                    ("radius", p.radius.is_some()),
                    ("sharpness", p.sharpness.is_some()),
                ],
                "is given without a blend: write blend = { kind = \"circular\", radius = r } or { kind = \"clothoid\", sharpness = k }",
            )
            .map(|()| CornerBlend::Sharp);
        };
        let mut blend = *b.get_ref();
        for (flat, own, name) in [
            (p.radius, &mut blend.radius, "radius"),
            (p.sharpness, &mut blend.sharpness, "sharpness"),
        ] {
            match (flat, *own) {
                (Some(_), Some(_)) => {
                    return Err(source.error_at_field(
                        &format!("object.path.{name}"),
                        format!("object.path.{name} is given twice: here and in object.path.blend; give it once, in blend"),
                    ));
                }
                (Some(v), None) => *own = Some(v),
                _ => {}
            }
        }
        blend
            .corner_blend("object.path.blend")
            .map_err(|m| source.error_at(b, m))
    }
}
