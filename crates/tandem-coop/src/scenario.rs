//! The cooperative part of a scenario file (TOML): `[object]`, `[[arm]]`, `[[grasp]]`,
//! `[internal_forces]`, `[boundary]`, `[planner]`. Field by field in `docs/scenarios.md (section "Scenario files: cooperating arms")`.
//!
//! [`CoopScenario`] is the serde form (unknown fields are errors); [`CoopScenario::build`]
//! turns it into a [`CoopSystem`], resolving model files relative to the scenario's folder.

use crate::Real;
use crate::arm::{Arm, ArmIk, Contact, Grasp};
use crate::error::{CoopError, Result, check_finite};
use crate::forces::{Component, ForceLimit, ForceModel, WrenchSpace};
use crate::object::Object;
use crate::plan::{CoopMethod, PlanSettings};
use crate::shares::OldAlgorithm;
use crate::system::{BuildSettings, CoopSystem, CoopSystemBuilder};
use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tandem_model::Transform;
use tandem_path::{
    AnglePath, CartesianPath, CircularArc, CornerBlend, Elbow, Line, NumericIkOptions, Orientation,
    Polyline, PosePath,
};

/// A whole cooperative scenario file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoopScenario {
    /// Scenario name (default: the file name).
    pub name: Option<String>,
    /// Free text.
    pub description: Option<String>,
    /// Gravity for every arm (m/s^2, world); default: the arms' models' (they must agree).
    pub gravity: Option<[Real; 3]>,
    /// `"planar"`, `"spatial"` or `"auto"` (default): which wrench components the problem has.
    pub space: Option<String>,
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
    pub planner: PlannerSpec,
}

/// `[object]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Mass (kg).
    pub mass: Real,
    /// Centre of mass in the object frame (m). Default the origin.
    #[serde(default)]
    pub com: [Real; 3],
    /// Inertia about the centre of mass, object axes (kg m^2). Default zero.
    #[serde(default)]
    pub inertia: InertiaSpec,
    /// The path of the object frame.
    pub path: ObjectPathSpec,
}

/// An inertia tensor.
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertiaSpec {
    /// `I_xx` (kg m^2).
    #[serde(default)]
    pub ixx: Real,
    /// `I_yy`.
    #[serde(default)]
    pub iyy: Real,
    /// `I_zz`.
    #[serde(default)]
    pub izz: Real,
    /// `I_xy`.
    #[serde(default)]
    pub ixy: Real,
    /// `I_xz`.
    #[serde(default)]
    pub ixz: Real,
    /// `I_yz`.
    #[serde(default)]
    pub iyz: Real,
}

/// `[object.path]`: the object frame's position along a line, polyline or arc, and its
/// orientation.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectPathSpec {
    /// `"line"` (2 points), `"polyline"` (>= 2 vertices) or `"arc"` (3 points: start, via, end).
    pub shape: String,
    /// Points (m, world).
    pub points: Vec<[Real; 3]>,
    /// Corner blends of a polyline: `"sharp"` (default), `"circular"`, `"clothoid"`.
    pub blend: Option<String>,
    /// Blend radius (m) for circular blends.
    pub radius: Option<Real>,
    /// Sharpness (1/m^2) for clothoid blends.
    pub sharpness: Option<Real>,
    /// The orientation. Default constant identity.
    #[serde(default)]
    pub orientation: OrientationSpec,
}

/// The object's orientation along the path.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrientationSpec {
    /// `"constant"` (default; `rpy`), `"planar"` (rotation about world z from `from` to `to`,
    /// rad) or `"slerp"` (`from_rpy` to `to_rpy`).
    #[serde(default = "constant_kind")]
    pub kind: String,
    /// Roll, pitch, yaw (rad) of a constant orientation.
    #[serde(default)]
    pub rpy: [Real; 3],
    /// Planar: start angle (rad).
    pub from: Option<Real>,
    /// Planar: end angle (rad).
    pub to: Option<Real>,
    /// Slerp: start roll, pitch, yaw (rad).
    pub from_rpy: Option<[Real; 3]>,
    /// Slerp: end roll, pitch, yaw (rad).
    pub to_rpy: Option<[Real; 3]>,
}

fn constant_kind() -> String {
    "constant".into()
}

impl Default for OrientationSpec {
    fn default() -> Self {
        Self {
            kind: constant_kind(),
            rpy: [0.0; 3],
            from: None,
            to: None,
            from_rpy: None,
            to_rpy: None,
        }
    }
}

/// A placement.
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Translation (m).
    #[serde(default)]
    pub xyz: [Real; 3],
    /// Roll, pitch, yaw (rad, URDF convention).
    #[serde(default)]
    pub rpy: [Real; 3],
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
    pub torque_limits: Option<Vec<Real>>,
    /// Inverse kinematics.
    pub ik: IkSpec,
}

/// The inverse kinematics of an arm.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IkSpec {
    /// `"planar_3r"` (closed form) or `"numeric"`.
    pub kind: String,
    /// Planar 3R: `"positive"` or `"negative"` (the sign of `q2`).
    pub elbow: Option<String>,
    /// Numeric: the configuration Newton starts from at s = 0 (rad or m).
    pub start: Option<Vec<Real>>,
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
    pub point: [Real; 3],
    /// `"rigid"` (default) or `"soft_point"`.
    #[serde(default = "rigid")]
    pub contact: String,
    /// Orientation of the arm's grasp frame in the object frame (roll, pitch, yaw; rad).
    #[serde(default)]
    pub rpy: [Real; 3],
}

fn rigid() -> String {
    "rigid".into()
}

/// `[internal_forces]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InternalForcesSpec {
    /// `"zero"` (default: `F_i = alpha_i P`), `"specified"` (`F_i = alpha_i P + F_Ii` with
    /// `specified`) or `"free"` (only the object equation, and `limit`s).
    #[serde(default = "zero")]
    pub model: String,
    /// For `"specified"`: each arm's internal wrench `[fx, fy, fz, mx, my, mz]` (N, N m; object
    /// axes, at the centre of mass), in the order of the `[[arm]]` sections; they must cancel.
    pub specified: Option<Vec<[Real; 6]>>,
    /// Limits on components of each arm's wrench (equation (8)).
    #[serde(default, rename = "limit")]
    pub limits: Vec<ForceLimitSpec>,
}

fn zero() -> String {
    "zero".into()
}

impl Default for InternalForcesSpec {
    fn default() -> Self {
        Self {
            model: zero(),
            specified: None,
            limits: Vec::new(),
        }
    }
}

/// `[[internal_forces.limit]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceLimitSpec {
    /// The arm's name; default every arm.
    pub arm: Option<String>,
    /// `"tangent"`, `"normal"`, `"binormal"`, `"moment_x"`, `"moment_y"`, `"moment_z"`.
    pub component: String,
    /// `[lo, hi]` (N or N m).
    pub range: [Real; 2],
}

/// `[boundary]`.
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundarySpec {
    /// Path speed at s = 0 (1/s). Default 0.
    #[serde(default)]
    pub sd_start: Real,
    /// Path speed at s = 1 (1/s). Default 0.
    #[serde(default)]
    pub sd_end: Real,
}

/// `[planner]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSpec {
    /// `"lpp-ni"` (default), `"lpp-ra"`, `"old"` or `"old-ni"`.
    pub method: Option<String>,
    /// Uniform stages of the output grid. Default 100.
    pub stages: Option<usize>,
    /// NI integration steps per output stage. Default 10.
    pub ni_refinement: Option<usize>,
    /// OLD's two-arm line search: `"candidate_points"` (Algorithm 4.3/4.4, default) or
    /// `"minimum_curve"` (Algorithm 4.2).
    pub old_algorithm: Option<String>,
}

/// A scenario file read from disk.
#[derive(Clone, Debug)]
pub struct LoadedScenario {
    /// The parsed file.
    pub spec: CoopScenario,
    /// Its name (the `name` field or the file stem).
    pub name: String,
    /// The file's folder (model paths are relative to it).
    pub dir: PathBuf,
}

/// Reads and parses a scenario file.
pub fn load_scenario(path: impl AsRef<Path>) -> Result<LoadedScenario> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| CoopError::File {
        location: path.display().to_string(),
        message: e.to_string(),
    })?;
    let spec = parse_scenario(&text, &path.display().to_string())?;
    let name = spec.name.clone().unwrap_or_else(|| {
        path.file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "scenario".into())
    });
    Ok(LoadedScenario {
        spec,
        name,
        dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
    })
}

/// Parses scenario text (`origin` names it in messages).
pub fn parse_scenario(text: &str, origin: &str) -> Result<CoopScenario> {
    tandem_model::chain::from_toml(text, origin).map_err(|e| CoopError::File {
        location: e.location,
        message: e.message,
    })
}

fn rot(rpy: [Real; 3]) -> Matrix3<Real> {
    Transform::from_xyz_rpy([0.0; 3], rpy).rot
}

impl CoopScenario {
    /// The planner settings and method of the `[planner]` section (`method` overrides it).
    pub fn plan_settings(&self, method: Option<&str>) -> Result<(CoopMethod, PlanSettings)> {
        let m = CoopMethod::parse(
            method
                .or(self.planner.method.as_deref())
                .unwrap_or("lpp-ni"),
        )?;
        let mut st = PlanSettings::default();
        if let Some(n) = self.stages()? {
            st.stages = n;
        }
        if let Some(r) = self.planner.ni_refinement {
            st.ni_refinement = r.max(1);
        }
        if let Some(a) = &self.planner.old_algorithm {
            st.old_algorithm = match a.as_str() {
                "candidate_points" => OldAlgorithm::CandidatePoints,
                "minimum_curve" => OldAlgorithm::MinimumCurve,
                o => {
                    return Err(CoopError::BadValue {
                        what: format!("planner.old_algorithm '{o}'"),
                        value: Real::NAN,
                        reason: "expected candidate_points or minimum_curve".into(),
                    });
                }
            };
        }
        Ok((m, st))
    }

    /// `planner.stages`, checked (1 to `tandem_topp::MAX_UNIFORM_STAGES`), if given.
    fn stages(&self) -> Result<Option<usize>> {
        let Some(n) = self.planner.stages else {
            return Ok(None);
        };
        tandem_topp::check_stage_count(n).map_err(|reason| CoopError::BadValue {
            what: "planner.stages".into(),
            value: n as Real,
            reason,
        })?;
        Ok(Some(n))
    }

    /// Builds the system; model files are looked up relative to `dir`.
    pub fn build(&self, dir: &Path) -> Result<CoopSystem> {
        let o = &self.object;
        let i = &o.inertia;
        let object = Object {
            mass: o.mass,
            com: Vector3::from(o.com),
            inertia: Matrix3::new(
                i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
            ),
        };
        let pose = self.object_pose()?;
        let mut b = CoopSystemBuilder::new(object, pose);
        for (k, a) in self.arms.iter().enumerate() {
            b.arm(self.build_arm(k, a, dir)?);
        }
        for (k, g) in self.grasps.iter().enumerate() {
            let arm = self
                .arms
                .iter()
                .position(|a| a.name == g.arm)
                .ok_or_else(|| CoopError::InconsistentGrasp {
                    grasp: k.to_string(),
                    reason: format!("it names arm '{}', which no [[arm]] section defines", g.arm),
                })?;
            check_finite(&format!("grasp[{k}].point"), &g.point)?;
            check_finite(&format!("grasp[{k}].rpy"), &g.rpy)?;
            let contact = match g.contact.as_str() {
                "rigid" => Contact::Rigid,
                "soft_point" => Contact::SoftPoint,
                other => {
                    return Err(CoopError::BadValue {
                        what: format!("grasp[{k}].contact '{other}'"),
                        value: Real::NAN,
                        reason: "expected rigid or soft_point".into(),
                    });
                }
            };
            b.grasp(Grasp {
                arm,
                point: Vector3::from(g.point),
                rotation: rot(g.rpy),
                contact,
            });
        }
        let f = &self.internal_forces;
        let forces = match f.model.as_str() {
            "zero" => ForceModel::zero_internal(),
            "free" => ForceModel::Free,
            "specified" => {
                let v = f.specified.as_ref().ok_or_else(|| CoopError::BadValue {
                    what: "internal_forces.specified".into(),
                    value: Real::NAN,
                    reason: "model = \"specified\" needs one wrench per arm".into(),
                })?;
                ForceModel::Shares {
                    internal: v.iter().map(|w| Vector6::from_row_slice(w)).collect(),
                }
            }
            other => {
                return Err(CoopError::BadValue {
                    what: format!("internal_forces.model '{other}'"),
                    value: Real::NAN,
                    reason: "expected zero, specified or free".into(),
                });
            }
        };
        b.forces(forces);
        for (k, l) in f.limits.iter().enumerate() {
            let component = match l.component.as_str() {
                "tangent" => Component::Tangent,
                "normal" => Component::Normal,
                "binormal" => Component::Binormal,
                "moment_x" => Component::MomentX,
                "moment_y" => Component::MomentY,
                "moment_z" => Component::MomentZ,
                other => {
                    return Err(CoopError::BadValue {
                        what: format!("internal_forces.limit[{k}].component '{other}'"),
                        value: Real::NAN,
                        reason:
                            "expected tangent, normal, binormal, moment_x, moment_y or moment_z"
                                .into(),
                    });
                }
            };
            let arm = match &l.arm {
                None => None,
                Some(name) => Some(self.arms.iter().position(|a| &a.name == name).ok_or_else(
                    || CoopError::BadValue {
                        what: format!("internal_forces.limit[{k}].arm '{name}'"),
                        value: Real::NAN,
                        reason: "no [[arm]] has this name".into(),
                    },
                )?),
            };
            b.limit(ForceLimit {
                arm,
                component,
                lo: l.range[0],
                hi: l.range[1],
            });
        }
        b.boundary(self.boundary.sd_start, self.boundary.sd_end);
        if let Some(g) = self.gravity {
            b.gravity(Vector3::from(g));
        }
        let space = match self.space.as_deref() {
            None | Some("auto") => None,
            Some("planar") => Some(WrenchSpace::Planar),
            Some("spatial") => Some(WrenchSpace::Spatial),
            Some(o) => {
                return Err(CoopError::BadValue {
                    what: format!("space '{o}'"),
                    value: Real::NAN,
                    reason: "expected auto, planar or spatial".into(),
                });
            }
        };
        let mut settings = BuildSettings {
            space,
            ..BuildSettings::default()
        };
        if let Some(n) = self.stages()? {
            // Make the joint paths exact on the output grid.
            settings.lift.extra_knots = (0..=n).map(|k| k as Real / n as Real).collect();
        }
        b.settings(settings);
        b.build()
    }

    fn build_arm(&self, k: usize, a: &ArmSpec, dir: &Path) -> Result<Arm> {
        let file = match (&a.model, &a.urdf) {
            (Some(m), None) => m,
            (None, Some(u)) => u,
            _ => {
                return Err(CoopError::BadValue {
                    what: format!("arm[{k}] ('{}')", a.name),
                    value: Real::NAN,
                    reason: "give exactly one of model = \"...toml\" or urdf = \"...urdf\"".into(),
                });
            }
        };
        let path = dir.join(file);
        let model = tandem_model::model_from_file(&path).map_err(|source| CoopError::Model {
            arm: a.name.clone(),
            source,
        })?;
        check_finite(&format!("arm[{k}].base.xyz"), &a.base.xyz)?;
        check_finite(&format!("arm[{k}].base.rpy"), &a.base.rpy)?;
        let model = model.with_base_pose(&Transform::from_xyz_rpy(a.base.xyz, a.base.rpy));
        let ik = match a.ik.kind.as_str() {
            "planar_3r" => ArmIk::Planar3R {
                elbow: match a.ik.elbow.as_deref() {
                    Some("positive") => Elbow::Positive,
                    Some("negative") => Elbow::Negative,
                    other => {
                        return Err(CoopError::BadValue {
                            what: format!("arm[{k}].ik.elbow {other:?}"),
                            value: Real::NAN,
                            reason: "planar_3r needs elbow = \"positive\" or \"negative\"".into(),
                        });
                    }
                },
            },
            "numeric" => ArmIk::Numeric {
                start: a.ik.start.clone().ok_or_else(|| CoopError::BadValue {
                    what: format!("arm[{k}].ik.start"),
                    value: Real::NAN,
                    reason: "numeric IK needs a start configuration".into(),
                })?,
                options: NumericIkOptions {
                    check_joint_limits: a.ik.check_joint_limits.unwrap_or(true),
                    ..NumericIkOptions::default()
                },
            },
            other => {
                return Err(CoopError::BadValue {
                    what: format!("arm[{k}].ik.kind '{other}'"),
                    value: Real::NAN,
                    reason: "expected planar_3r or numeric".into(),
                });
            }
        };
        let arm = Arm::new(&a.name, model, &a.grasp_frame, ik)?;
        match &a.torque_limits {
            Some(t) => arm.with_torque_limits(t.clone()),
            None => Ok(arm),
        }
    }

    fn object_pose(&self) -> Result<PosePath> {
        let p = &self.object.path;
        let pts: Vec<Vector3<Real>> = p.points.iter().map(|v| Vector3::from(*v)).collect();
        for (k, v) in p.points.iter().enumerate() {
            check_finite(&format!("object.path.points[{k}]"), v)?;
        }
        let perr = |source| CoopError::Path {
            what: "object.path".into(),
            source,
        };
        let need = |n: usize| -> Result<()> {
            if pts.len() != n {
                return Err(CoopError::Dimension {
                    what: format!("object.path.points ({})", p.shape),
                    expected: n,
                    got: pts.len(),
                });
            }
            Ok(())
        };
        let position: Arc<dyn CartesianPath> = match p.shape.as_str() {
            "line" => {
                need(2)?;
                Arc::new(Line::new(pts[0], pts[1]).map_err(perr)?)
            }
            "arc" => {
                need(3)?;
                Arc::new(CircularArc::through(pts[0], pts[1], pts[2]).map_err(perr)?)
            }
            "polyline" => {
                let blend = match p.blend.as_deref().unwrap_or("sharp") {
                    "sharp" => CornerBlend::Sharp,
                    "circular" => CornerBlend::Circular {
                        radius: p.radius.ok_or_else(|| CoopError::BadValue {
                            what: "object.path.radius".into(),
                            value: Real::NAN,
                            reason: "circular blends need a radius (m)".into(),
                        })?,
                    },
                    "clothoid" => CornerBlend::Clothoid {
                        sharpness: p.sharpness.ok_or_else(|| CoopError::BadValue {
                            what: "object.path.sharpness".into(),
                            value: Real::NAN,
                            reason: "clothoid blends need a sharpness (1/m^2)".into(),
                        })?,
                    },
                    o => {
                        return Err(CoopError::BadValue {
                            what: format!("object.path.blend '{o}'"),
                            value: Real::NAN,
                            reason: "expected sharp, circular or clothoid".into(),
                        });
                    }
                };
                Arc::new(Polyline::new(&pts, blend).map_err(perr)?)
            }
            other => {
                return Err(CoopError::BadValue {
                    what: format!("object.path.shape '{other}'"),
                    value: Real::NAN,
                    reason: "expected line, polyline or arc".into(),
                });
            }
        };
        let o = &p.orientation;
        let orientation = match o.kind.as_str() {
            "constant" => {
                check_finite("object.path.orientation.rpy", &o.rpy)?;
                Orientation::Constant(Rotation3::from_matrix_unchecked(rot(o.rpy)))
            }
            "planar" => {
                let (from, to) = (o.from.unwrap_or(0.0), o.to.unwrap_or(0.0));
                Orientation::Planar(AnglePath::Linear { from, to })
            }
            "slerp" => {
                let f = o.from_rpy.unwrap_or([0.0; 3]);
                let t = o.to_rpy.unwrap_or([0.0; 3]);
                Orientation::Slerp {
                    from: Rotation3::from_matrix_unchecked(rot(f)),
                    to: Rotation3::from_matrix_unchecked(rot(t)),
                }
            }
            other => {
                return Err(CoopError::BadValue {
                    what: format!("object.path.orientation.kind '{other}'"),
                    value: Real::NAN,
                    reason: "expected constant, planar or slerp".into(),
                });
            }
        };
        PosePath::new(position, orientation).map_err(|source| CoopError::Path {
            what: "object.path.orientation".into(),
            source,
        })
    }
}
