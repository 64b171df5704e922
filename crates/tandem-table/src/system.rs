//! The two devices and how they combine into one planning problem: the robot's joints first,
//! the table's two axes after, on one path parameter.

use crate::Real;
use crate::arm_path::ArmJointPath;
use crate::error::{Result, TableError};
use crate::split::DeviceMotion;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use tandem_model::{FrameId, JointKind, Model, frame_placement};
use tandem_path::{
    CartesianPath, Elbow, IkTask, LiftOptions, NumericIk, Path, PathError, StackedPath,
    YawPitchPitch, lift,
};
use tandem_topp::checker::Limits;
use tandem_topp::constraints::{JointTorque, JointVelocity, OnJoints, TorqueOptions};
use tandem_topp::planners::dp::{DriveRows, TorqueSource};
use tandem_topp::{Constraint, Discretization, Problem};

/// Tolerance (m) of the forward-kinematics comparison that recognizes a yaw-pitch-pitch arm.
pub const YPP_TOLERANCE: Real = 1e-9;

/// How the torque limits depend on speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum TorqueLaw {
    /// The models' torque-speed laws (Jouaneh et al.'s "variable torque limits" with the bundled
    /// model files).
    #[default]
    Model,
    /// Constant limits (the stall torque at every speed), whatever the models say.
    Constant,
}

/// Which limits hold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitSettings {
    /// Joint speed limits of both devices (the models' velocity limits). Default true.
    pub velocity: bool,
    /// Joint torque (force) limits of both devices (the models' effort limits). Default true.
    /// When false, the torques are still computed for the energy term, without bounds.
    pub torque: bool,
    /// Speed dependence of the torque limits. Default [`TorqueLaw::Model`].
    pub torque_law: TorqueLaw,
    /// Whether the drives must also overcome the models' friction (the table's lead-screw
    /// damping). Default true.
    pub friction: bool,
    /// How the torque limits are imposed on a stage: at its start only (collocation), or at
    /// both ends with the stage's path acceleration (interpolation, so that the torques stay
    /// within their limits over each stage's end points too). Default interpolation.
    pub discretization: Discretization,
}

impl Default for LimitSettings {
    fn default() -> Self {
        Self {
            velocity: true,
            torque: true,
            torque_law: TorqueLaw::Model,
            friction: true,
            discretization: Discretization::Interpolation,
        }
    }
}

/// How the robot's joint path is obtained from its tool path.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum RobotKinematics {
    /// Closed form for a yaw-pitch-pitch arm (exact at every `s`, see [`ArmJointPath`]).
    YawPitchPitch(YawPitchPitch),
    /// Numerical inverse kinematics of any arm (`tandem_path::NumericIk`, position task of
    /// `frame`), lifted by continuation from `start` (rad or m, length dof).
    Numeric {
        /// The tool frame.
        frame: FrameId,
        /// The configuration the lifting starts from.
        start: Vec<Real>,
    },
}

/// A robot and a two-axis positioning table working together: the models, how the robot's
/// joint path is found, which table joint moves along x and which along y, and the limits.
///
/// The robot's base frame is the world frame; the table's axes are parallel to its x and y
/// axes, and the table's joint values are displacements from where it starts.
#[derive(Clone, Debug)]
pub struct RobotTable {
    robot: Arc<Model>,
    kinematics: RobotKinematics,
    table: Arc<Model>,
    axes: [usize; 2],
    limits: LimitSettings,
}

/// The planning problem of one motion of the system, with what the planners need to know
/// about it.
#[derive(Clone)]
pub struct SystemProblem {
    /// The problem: stacked path (robot joints, then table axes x, y in the table model's joint
    /// order) and the constraints of both devices.
    pub problem: Problem,
    /// The drive torques for the DP's energy term (rows of both devices' torque constraints).
    pub torques: TorqueSource,
    /// System joints of the robot.
    pub robot_joints: std::ops::Range<usize>,
    /// System joints of the table.
    pub table_joints: std::ops::Range<usize>,
    /// Index in `problem.constraints` of the velocity limits of (robot, table).
    pub velocity_constraints: [usize; 2],
    /// Index in `problem.constraints` of the torque limits of (robot, table).
    pub torque_constraints: [usize; 2],
    /// Joint speed limits of the system joints (rad/s or m/s; infinite when none).
    pub speed_limits: Vec<Real>,
}

/// Why a motion cannot be planned at all (the robot's share leaves its workspace, a singular
/// point): the split is infeasible, the search goes on.
#[derive(Clone, Debug, PartialEq)]
pub struct Unreachable {
    /// Path parameter of the first failure.
    pub s: Real,
    /// The reason, from the inverse kinematics.
    pub message: String,
}

fn device_err(device: &str, reason: impl Into<String>) -> TableError {
    TableError::Device {
        device: device.to_string(),
        reason: reason.into(),
    }
}

impl RobotTable {
    /// The system of `robot` (its joint path by `kinematics`) and `table` (exactly two prismatic
    /// joints, one moving its last body along +x and one along +y of the world, in either
    /// order; the x axis usually carries the y axis). Errors name the device and what is wrong.
    pub fn new(
        robot: Arc<Model>,
        kinematics: RobotKinematics,
        table: Arc<Model>,
        limits: LimitSettings,
    ) -> Result<Self> {
        let axes = table_axes(&table)?;
        if let RobotKinematics::Numeric { frame, start } = &kinematics {
            robot.frame(*frame)?;
            robot.check_vector("start", start)?;
        }
        Ok(Self {
            robot,
            kinematics,
            table,
            axes,
            limits,
        })
    }

    /// Like [`RobotTable::new`], with the robot's kinematics chosen from its model: the closed
    /// form when the model's forward kinematics of `tool` (default: the frame `<link>_tip` of
    /// the last link if there is one, else the last link's frame) is that of a yaw-pitch-pitch
    /// arm ([`detect_yaw_pitch_pitch`]), else numerical IK from `start` (default all zeros).
    /// `start` also chooses the elbow branch of the closed form (the sign of its joint 3; default
    /// elbow up).
    pub fn from_models(
        robot: Arc<Model>,
        tool: Option<&str>,
        start: Option<&[Real]>,
        table: Arc<Model>,
        limits: LimitSettings,
    ) -> Result<Self> {
        let frame = tool_frame(&robot, tool)?;
        let elbow = match start {
            Some(q) if q.len() == 3 && q[2] > 0.0 => Elbow::Positive,
            _ => Elbow::Negative,
        };
        let kinematics = match detect_yaw_pitch_pitch(&robot, frame, elbow) {
            Some(arm) => RobotKinematics::YawPitchPitch(arm),
            None => RobotKinematics::Numeric {
                frame,
                start: start
                    .map(|s| s.to_vec())
                    .unwrap_or_else(|| vec![0.0; robot.dof()]),
            },
        };
        Self::new(robot, kinematics, table, limits)
    }

    /// The robot's model.
    pub fn robot(&self) -> &Arc<Model> {
        &self.robot
    }

    /// The table's model.
    pub fn table(&self) -> &Arc<Model> {
        &self.table
    }

    /// The robot's kinematics.
    pub fn kinematics(&self) -> &RobotKinematics {
        &self.kinematics
    }

    /// The table joints moving along x and y (indices in the table model).
    pub fn table_axes(&self) -> [usize; 2] {
        self.axes
    }

    /// The limits.
    pub fn limits(&self) -> &LimitSettings {
        &self.limits
    }

    /// The same system with other limits.
    pub fn with_limits(&self, limits: LimitSettings) -> Self {
        Self {
            limits,
            ..self.clone()
        }
    }

    /// Number of system joints (robot's plus 2).
    pub fn dof(&self) -> usize {
        self.robot.dof() + 2
    }

    /// Joint names of the system: `robot.<joint>` then `table.<joint>`.
    pub fn joint_names(&self) -> Vec<String> {
        self.robot
            .joint_names()
            .into_iter()
            .map(|n| format!("robot.{n}"))
            .chain(
                self.table
                    .joint_names()
                    .into_iter()
                    .map(|n| format!("table.{n}")),
            )
            .collect()
    }

    /// The robot's joint path for its tool path, checked to be followable at `grid` (and at
    /// uniform samples): `Ok(Err(..))` when the robot cannot follow it.
    pub fn robot_joint_path(
        &self,
        tool: Arc<dyn CartesianPath>,
        grid: &[Real],
    ) -> Result<std::result::Result<Arc<dyn Path>, Unreachable>> {
        let unreachable =
            |e: PathError| -> Result<std::result::Result<Arc<dyn Path>, Unreachable>> {
                let s = match &e {
                    PathError::Unreachable { s, .. }
                    | PathError::Singular { s, .. }
                    | PathError::LostPath { s, .. }
                    | PathError::JointLimit { s, .. } => *s,
                    _ => return Err(e.into()),
                };
                Ok(Err(Unreachable {
                    s,
                    message: e.to_string(),
                }))
            };
        match &self.kinematics {
            RobotKinematics::YawPitchPitch(arm) => {
                let path = match ArmJointPath::new(*arm, tool) {
                    Ok(p) => p,
                    Err(e) => return unreachable(e),
                };
                match path.check(grid) {
                    Ok(()) => Ok(Ok(Arc::new(path))),
                    Err(e) => unreachable(e),
                }
            }
            RobotKinematics::Numeric { frame, start } => {
                let ik = NumericIk::new((*self.robot).clone(), *frame, IkTask::Position(tool))?;
                let options = LiftOptions {
                    extra_knots: grid.to_vec(),
                    ..LiftOptions::default()
                };
                match lift(&ik, start, &options) {
                    Ok(p) => Ok(Ok(Arc::new(p))),
                    Err(e) => unreachable(e),
                }
            }
        }
    }

    /// The planning problem of `motion`, or why the robot cannot follow its share. `grid` is
    /// where the robot's path is checked (the planner's gridpoints).
    pub fn problem(
        &self,
        motion: &DeviceMotion,
        grid: &[Real],
    ) -> Result<std::result::Result<SystemProblem, Unreachable>> {
        if motion.table.dof() != 2 {
            return Err(device_err(
                "table",
                format!(
                    "the table path has {} coordinates, expected 2 (x, y)",
                    motion.table.dof()
                ),
            ));
        }
        let robot_path = match self.robot_joint_path(motion.robot.clone(), grid)? {
            Ok(p) => p,
            Err(u) => return Ok(Err(u)),
        };
        let table_path: Arc<dyn Path> = if self.axes == [0, 1] {
            motion.table.clone()
        } else {
            Arc::new(Swapped(motion.table.clone()))
        };
        let nr = self.robot.dof();
        let stacked = Arc::new(StackedPath::new(vec![robot_path, table_path])?);
        let robot_joints = 0..nr;
        let table_joints = nr..nr + 2;
        let mut problem = Problem::new(stacked);
        problem.joint_names = self.joint_names();
        for c in self.device_constraints() {
            problem = problem.with_constraint(c);
        }
        let torques = TorqueSource::Rows(vec![
            DriveRows {
                constraint: 1,
                joints: robot_joints.clone().collect(),
            },
            DriveRows {
                constraint: 3,
                joints: table_joints.clone().collect(),
            },
        ]);
        Ok(Ok(SystemProblem {
            problem,
            torques,
            robot_joints,
            table_joints,
            velocity_constraints: [0, 2],
            torque_constraints: [1, 3],
            speed_limits: self.speed_limits(),
        }))
    }

    /// Each device's velocity and torque constraints on its system joints, in this order:
    /// robot velocity, robot torque, table velocity, table torque (the indices
    /// [`SystemProblem`] names).
    fn device_constraints(&self) -> [Arc<dyn Constraint>; 4] {
        let nr = self.robot.dof();
        let on = |device: &str, joints: std::ops::Range<usize>, c| -> Arc<dyn Constraint> {
            Arc::new(OnJoints::new(device, joints, c))
        };
        [
            on("robot", 0..nr, self.velocity_limits(&self.robot)),
            on("robot", 0..nr, self.torque_limits(&self.robot)),
            on("table", nr..nr + 2, self.velocity_limits(&self.table)),
            on("table", nr..nr + 2, self.torque_limits(&self.table)),
        ]
    }

    /// The limits a trajectory of the system is checked against (`tandem_topp::checker`):
    /// each device's joint ranges, joint speeds (when velocity limits are on) and drive
    /// torques, recomputed with its own model, on its system joints (robot joints first, then
    /// the table's axes); the motion is from rest to rest.
    pub fn checker_limits(&self) -> Result<Limits> {
        let mut constraints = self.device_constraints().to_vec();
        if !self.limits.velocity {
            constraints = vec![constraints[1].clone(), constraints[3].clone()];
        }
        let mut limits = Limits::from_constraints(self.joint_names(), &constraints)?;
        let nr = self.robot.dof();
        limits.push_joint_positions(0..nr, &self.robot)?;
        limits.push_joint_positions(nr..nr + self.table.dof(), &self.table)?;
        Ok(limits.rest_to_rest())
    }

    /// Joint speed limits of the system joints (rad/s or m/s; infinite when none or when
    /// velocity limits are off), in the model's joint order (robot, then table).
    pub fn speed_limits(&self) -> Vec<Real> {
        [&self.robot, &self.table]
            .iter()
            .flat_map(|m| Self::model_speed_limits(m, self.limits.velocity))
            .collect()
    }

    fn model_speed_limits(model: &Model, on: bool) -> Vec<Real> {
        model
            .bodies()
            .iter()
            .map(|b| {
                if on {
                    b.joint.limits.velocity
                } else {
                    Real::INFINITY
                }
            })
            .collect()
    }

    fn velocity_limits(&self, model: &Model) -> Arc<dyn Constraint> {
        let v = Self::model_speed_limits(model, self.limits.velocity);
        Arc::new(JointVelocity::symmetric(model.joint_names(), &v))
    }

    fn torque_limits(&self, model: &Arc<Model>) -> Arc<dyn Constraint> {
        let options = TorqueOptions {
            discretization: self.limits.discretization,
            friction: self.limits.friction,
            speed_law: self.limits.torque && self.limits.torque_law == TorqueLaw::Model,
        };
        if self.limits.torque {
            Arc::new(JointTorque::from_model(model.clone(), options))
        } else {
            let n = model.dof();
            Arc::new(JointTorque::new(
                model.clone(),
                vec![Real::NEG_INFINITY; n],
                vec![Real::INFINITY; n],
                options,
            ))
        }
    }
}

/// The table path with its two coordinates swapped (for a table model whose joint 0 moves
/// along y).
#[derive(Clone)]
struct Swapped(Arc<dyn Path>);

impl Path for Swapped {
    fn dof(&self) -> usize {
        2
    }
    fn domain(&self) -> (Real, Real) {
        self.0.domain()
    }
    fn eval(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.0.eval(s, q, dq, ddq);
        q.swap(0, 1);
        dq.swap(0, 1);
        ddq.swap(0, 1);
    }
    fn eval_left(&self, s: Real, q: &mut [Real], dq: &mut [Real], ddq: &mut [Real]) {
        self.0.eval_left(s, q, dq, ddq);
        q.swap(0, 1);
        dq.swap(0, 1);
        ddq.swap(0, 1);
    }
    fn breakpoints(&self) -> Vec<Real> {
        self.0.breakpoints()
    }
}

/// The robot's tool frame: `name`, or `<last link>_tip` if the model has it, or the last
/// link's frame.
pub fn tool_frame(robot: &Model, name: Option<&str>) -> Result<FrameId> {
    if let Some(n) = name {
        return Ok(robot.frame_id(n)?);
    }
    let last = robot
        .bodies()
        .last()
        .ok_or_else(|| device_err("robot", "the model has no movable joint"))?;
    if let Ok(f) = robot.frame_id(&format!("{}_tip", last.name)) {
        return Ok(f);
    }
    robot
        .last_body_frame()
        .ok_or_else(|| device_err("robot", "the model has no frame on its last link"))
}

/// Which table joint moves along x and which along y: index of the x joint, then of the y
/// joint. Each must be prismatic and move the table's last body by exactly +1 m along its world
/// axis per metre of joint travel (at the start configuration).
pub fn table_axes(table: &Model) -> Result<[usize; 2]> {
    if table.dof() != 2 {
        return Err(device_err(
            "table",
            format!(
                "model '{}' has {} movable joints, a positioning table has 2 (x and y)",
                table.name(),
                table.dof()
            ),
        ));
    }
    for (j, b) in table.bodies().iter().enumerate() {
        if b.joint.kind != JointKind::Prismatic {
            return Err(device_err(
                "table",
                format!("joint {j} ('{}') is not prismatic", b.joint.name),
            ));
        }
    }
    let frame = table
        .last_body_frame()
        .ok_or_else(|| device_err("table", "the model has no frame on its last link"))?;
    let mut data = table.create_data();
    let p0 = frame_placement(table, &mut data, &[0.0, 0.0], frame)?.pos;
    let mut dirs = [Vector3::zeros(); 2];
    for (j, d) in dirs.iter_mut().enumerate() {
        let mut q = [0.0; 2];
        q[j] = 1.0;
        *d = frame_placement(table, &mut data, &q, frame)?.pos - p0;
    }
    let is = |d: &Vector3<Real>, axis: usize| (d - Vector3::ith(axis, 1.0)).norm() < 1e-9;
    if is(&dirs[0], 0) && is(&dirs[1], 1) {
        Ok([0, 1])
    } else if is(&dirs[0], 1) && is(&dirs[1], 0) {
        Ok([1, 0])
    } else {
        Err(device_err(
            "table",
            format!(
                "its joints move the table by {:?} and {:?} per metre; expected +x and +y of the robot's base frame (one each)",
                dirs[0].as_slice(),
                dirs[1].as_slice()
            ),
        ))
    }
}

/// The [`YawPitchPitch`] arm whose tool point (the frame `tool` of `robot`) moves exactly as the
/// model's (to [`YPP_TOLERANCE`] at a set of test configurations), or `None`. The arm's
/// dimensions are read from the model's forward kinematics: the tool at `q = (0, 0, 0)`,
/// `(pi, 0, 0)`, `(0, 0, pi / 2)`; the elbow branch is `elbow`.
pub fn detect_yaw_pitch_pitch(robot: &Model, tool: FrameId, elbow: Elbow) -> Option<YawPitchPitch> {
    if robot.dof() != 3
        || robot
            .bodies()
            .iter()
            .any(|b| b.joint.kind != JointKind::Revolute)
    {
        return None;
    }
    let mut data = robot.create_data();
    let mut fk = |q: [Real; 3]| {
        frame_placement(robot, &mut data, &q, tool)
            .ok()
            .map(|t| t.pos)
    };
    let half = std::f64::consts::FRAC_PI_2;
    let p0 = fk([0.0, 0.0, 0.0])?;
    let pb = fk([std::f64::consts::PI, 0.0, 0.0])?;
    let p3 = fk([0.0, 0.0, half])?;
    // Only base.z + column is observable; keep the column non-negative.
    let (base_z, column) = if p0.z >= 0.0 {
        (0.0, p0.z)
    } else {
        (p0.z, 0.0)
    };
    let base = Vector3::new(0.5 * (p0.x + pb.x), 0.5 * (p0.y + pb.y), base_z);
    let reach = p0.x - base.x;
    let forearm = p3.z - p0.z;
    let upper = reach - forearm;
    let arm = YawPitchPitch::new(base, column, upper, forearm, elbow).ok()?;
    // Deterministic test configurations spread over the joint space.
    for k in 0..24 {
        let t = k as Real;
        let q = [
            (0.7 * t).sin() * 2.5,
            (1.3 * t + 0.4).sin() * 1.4,
            (2.1 * t + 1.1).sin() * 2.8,
        ];
        let p = fk(q)?;
        if (p - arm.forward(&q)).norm() > YPP_TOLERANCE {
            return None;
        }
    }
    Some(arm)
}
