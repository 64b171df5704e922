//! A planar arm with rigid or flexible links on a wheeled base, moved between two rest states
//! in a fixed time by optimal control: the file's sections ([`OcpFile`]: `[[link]]`, `[arm]`,
//! `[base]`, `[motors]`, `[task]`, `[cost]`, `[solver]`, `[payload]` and the shared
//! `[output]`), and the scenario they build ([`OcpScenario`]: tandem-ocp's
//! [`ArmTask`] with its sweep over the joint-speed weight). Documented in `docs/scenarios.md`
//! (section "Scenario files: optimal control of an arm on a mobile base").

use crate::error::Result;
use crate::sections::{OutputChoice, OutputSpec, Overrides, finite, keyword, not_here};
use crate::source::SourceFile;
use serde::Deserialize;
use tandem_ocp::model::{
    ArmSpec, BaseMotion, BasePath, BaseSpec, Damping, JointAngles, Link, MobileArm, ModeFamily,
    PointMass, TimeLaw,
};
use tandem_ocp::ocp::check::CheckSettings;
use tandem_ocp::ocp::study::{ArmTask, PayloadSearch, RigidStart};
use tandem_ocp::ocp::sweep::ContinuationSettings;
use tandem_ocp::ocp::{Boundary, ControlBounds, EndCondition};
use toml::Spanned;

/// An optimal-control scenario file, section by section.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OcpFile {
    /// Scenario name (default: the file name without extension).
    pub name: Option<String>,
    /// Free text.
    pub description: Option<String>,
    /// The links from the base outward (at least one).
    #[serde(rename = "link")]
    pub links: Vec<Spanned<LinkSpec>>,
    /// What the links carry and how their angles are measured.
    #[serde(default)]
    pub arm: ArmSection,
    /// The base's prescribed motion.
    pub base: Spanned<BaseSection>,
    /// The joint torque bounds.
    pub motors: Spanned<MotorsSection>,
    /// The motion asked for.
    pub task: Spanned<TaskSection>,
    /// The cost and its sweep.
    pub cost: Spanned<CostSection>,
    /// The collocation solver and its continuation.
    #[serde(default)]
    pub solver: SolverSection,
    /// The largest payload on the task (searched when given).
    pub payload: Option<Spanned<PayloadSection>>,
    /// What to write (`folder`, `plots`).
    #[serde(default)]
    pub output: OutputSpec,
}

/// `[[link]]`: one link, uniform.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Length (m), > 0.
    pub length: f64,
    /// Mass (kg), > 0, spread evenly.
    pub mass: f64,
    /// Flexural rigidity `E I` (N m^2), > 0; omit for a rigid link.
    pub ei: Option<f64>,
    /// Assumed modes (>= 1 with `ei`; 0 or omitted for a rigid link).
    pub modes: Option<usize>,
    /// `"simply_supported"` (default, `sin(j pi x / L)`) or `"clamped_free"`.
    pub mode_family: Option<Spanned<String>>,
    /// The joint's range `[lower, upper]` (degrees); the task's end angles must lie in it.
    pub joint_range_deg: Option<[f64; 2]>,
    /// Hub or motor mass at the joint (kg, >= 0).
    pub hub_mass: Option<f64>,
    /// Rotor inertia at the joint (kg m^2, >= 0).
    pub hub_inertia: Option<f64>,
}

/// `[arm]`: the payload and conventions.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSection {
    /// Payload at the last link's tip (kg, >= 0). Default 0.
    pub payload_mass: Option<f64>,
    /// Payload rotary inertia (kg m^2, >= 0). Default 0.
    pub payload_inertia: Option<f64>,
    /// `"chord"` (default: angles between link chords) or `"tip_tangent"`.
    pub joint_angles: Option<Spanned<String>>,
    /// Damping ratio of every mode (>= 0). Default 0.
    pub damping_ratio: Option<f64>,
    /// Gauss-Legendre points per link (default `8 + 4 m_i`).
    pub quadrature_points: Option<usize>,
}

/// `[base]`: the base's prescribed motion.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseSection {
    /// `"line"` (from `from` to `to`), `"polyline"` (through `points`), `"fixed"` (at
    /// `position`, `heading`) or `"samples"` (`t`, `x`, `y`).
    pub kind: Spanned<String>,
    /// Line start `[x, y]` (m).
    pub from: Option<[f64; 2]>,
    /// Line end `[x, y]` (m).
    pub to: Option<[f64; 2]>,
    /// Polyline vertices (m).
    pub points: Option<Vec<[f64; 2]>>,
    /// Fixed base's point F (m).
    pub position: Option<[f64; 2]>,
    /// Fixed base's heading (rad).
    pub heading: Option<f64>,
    /// Sample times (s).
    pub t: Option<Vec<f64>>,
    /// Sampled x of F (m).
    pub x: Option<Vec<f64>>,
    /// Sampled y of F (m).
    pub y: Option<Vec<f64>>,
    /// Time law along a line or polyline: `"quintic"` (rest to rest). Default `"quintic"`.
    pub law: Option<Spanned<String>>,
    /// Start and end (s) of the time law. Default `[0, task.duration]`.
    pub law_interval: Option<[f64; 2]>,
    /// Distance from the wheel axle to F in the rolling constraint (m, > 0).
    pub l0: Option<f64>,
    /// Heading at the start (rad). Default 0.
    pub heading0: Option<f64>,
}

/// `[motors]`: the torque bounds, a DC motor's line per joint or constant.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorsSection {
    /// Stall torque `K1` per joint (N m, > 0): `U+- = +-K1 - (K1 / no_load_speed) qdot`.
    pub stall_torque: Option<Vec<f64>>,
    /// No-load speed per joint (rad/s, > 0).
    pub no_load_speed: Option<Vec<f64>>,
    /// Constant lower bounds per joint (N m), with `torque_upper`, instead of motor lines.
    pub torque_lower: Option<Vec<f64>>,
    /// Constant upper bounds per joint (N m).
    pub torque_upper: Option<Vec<f64>>,
}

/// `[task]`: from rest to rest in a fixed time.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSection {
    /// `t_f` (s), > 0.
    pub duration: f64,
    /// Joint angles at the start (degrees); modes and rates are zero.
    pub start_deg: Option<Vec<f64>>,
    /// Joint angles at the end (degrees).
    pub end_deg: Option<Vec<f64>>,
    /// Joint angles at the start (rad), instead of `start_deg`.
    pub start: Option<Vec<f64>>,
    /// Joint angles at the end (rad), instead of `end_deg`.
    pub end: Option<Vec<f64>>,
}

/// `[cost]`: `J = integral of 1/2 (X1' W1 X1 + X2' W2 X2 + U' R U) dt`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostSection {
    /// Diagonal of `R`, one per joint (> 0).
    pub control_weight: Vec<f64>,
    /// The weights `w` of `W2 = diag(w, .., 0, ..)` on the joint speeds, one case each,
    /// solved in this order with continuation (>= 0).
    pub joint_speed_weight: Vec<f64>,
    /// `W1`'s entry on every joint angle (>= 0). Default 0.
    pub joint_angle_weight: Option<f64>,
}

/// `[solver]`: the collocation solver and its continuation.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSection {
    /// RMS relative residual tolerance (default 1e-3, as scipy's `solve_bvp`).
    pub tolerance: Option<f64>,
    /// Largest number of mesh nodes (default 5000).
    pub max_nodes: Option<usize>,
    /// Nodes of the default guess (default 21).
    pub guess_nodes: Option<usize>,
    /// Widths of the smooth clips before the exact one (N m, decreasing; default [1.0, 0.1]).
    pub saturation_widths: Option<Vec<f64>>,
    /// Intermediate weights a case may insert (default 6).
    pub max_inserted_weights: Option<usize>,
    /// Samples of each trajectory (default 401).
    pub samples: Option<usize>,
    /// Tolerance of the independent checks (default 1e-3).
    pub check_tolerance: Option<f64>,
    /// When flexible links start from the rigid arm's answer: `"fallback"` (default: when the
    /// first case does not converge from the default guess), `"always"` or `"never"`.
    pub rigid_start: Option<Spanned<String>>,
}

/// `[payload]`: the largest payload search.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSection {
    /// The joint-speed weight of the task searched (default: the sweep's last).
    pub weight: Option<f64>,
    /// Upper end of the search (kg).
    pub upper: f64,
    /// Width of the final bracket (kg, default 0.01).
    pub tolerance: Option<f64>,
}

/// An optimal-control scenario, built.
#[derive(Clone, Debug)]
pub struct OcpScenario {
    /// The scenario's name.
    pub name: String,
    /// The task and its sweep.
    pub task: ArmTask,
    /// The payload search, when asked.
    pub payload: Option<PayloadSearch>,
    /// Joint names for results (`joint1`, ...).
    pub joint_names: Vec<String>,
    /// What to write.
    pub output: OutputChoice,
}

fn positive(source: &SourceFile, what: &str, v: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(source.error_at_field(what, format!("{what} = {v}: must be positive ({unit})")))
    }
}

fn non_negative(source: &SourceFile, what: &str, v: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(source.error_at_field(what, format!("{what} = {v}: must be >= 0 ({unit})")))
    }
}

fn per_joint(source: &SourceFile, what: &str, v: &[f64], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(source.error_at_field(
            what,
            format!("{what} has {} values; the arm has {n} joints", v.len()),
        ));
    }
    finite(source, what, v)
}

impl OcpFile {
    /// Checks the file's values and builds the scenario; `over` replaces the output settings
    /// (`--method` and `--gridpoints` do not apply).
    pub fn build(&self, source: &SourceFile, over: &Overrides) -> Result<OcpScenario> {
        if over.method.is_some() {
            return Err(source
                .error("--method does not apply to optimal control (the solver is collocation)"));
        }
        if over.gridpoints.is_some() {
            return Err(source.error(
                "--gridpoints does not apply to optimal control (see solver.guess_nodes and \
                 solver.max_nodes)",
            ));
        }
        over.refuse_certify(
            source,
            "optimal control (its answer is checked by simulation)",
        )?;
        let name = source.name(self.name.as_deref());
        let (arm, ranges) = self.arm(source)?;
        let n = arm.links.len();
        let task = self.task.get_ref();
        positive(source, "task.duration", task.duration, "s")?;
        let base = self.base(source, task.duration)?;
        let arm = arm
            .build()
            .map_err(|e| source.error(format!("the arm: {e}")))?;
        let na = arm.n_arm();
        let bounds = self.bounds(source, n, na)?;
        let (start, end) = self.ends(source, n)?;
        for (side, angles) in [("start", &start), ("end", &end)] {
            for (j, (&a, range)) in angles.iter().zip(&ranges).enumerate() {
                if let Some([lo, hi]) = range
                    && !(lo.to_radians() <= a && a <= hi.to_radians())
                {
                    return Err(source.error_at_field(
                        &format!("task.{side}"),
                        format!(
                            "task.{side}: joint {} at {:.4} deg is outside its range [{lo}, {hi}] \
                             deg (link[{j}].joint_range_deg)",
                            j + 1,
                            a.to_degrees()
                        ),
                    ));
                }
            }
        }
        let mut x0 = vec![0.0; 2 * na];
        let mut x1 = vec![0.0; 2 * na];
        x0[..n].copy_from_slice(&start);
        x1[..n].copy_from_slice(&end);
        let boundary = Boundary {
            start: x0.iter().map(|&v| EndCondition::Fixed(v)).collect(),
            end: x1.iter().map(|&v| EndCondition::Fixed(v)).collect(),
        };
        let cost = self.cost.get_ref();
        per_joint(source, "cost.control_weight", &cost.control_weight, n)?;
        for (i, &r) in cost.control_weight.iter().enumerate() {
            positive(
                source,
                &format!("cost.control_weight[{i}]"),
                r,
                "R must be positive definite",
            )?;
        }
        if cost.joint_speed_weight.is_empty() {
            return Err(source.error_at(
                &self.cost,
                "cost.joint_speed_weight is empty: give at least one weight",
            ));
        }
        for (i, &w) in cost.joint_speed_weight.iter().enumerate() {
            non_negative(source, &format!("cost.joint_speed_weight[{i}]"), w, "")?;
        }
        let joint_angle_weight = cost.joint_angle_weight.unwrap_or(0.0);
        non_negative(source, "cost.joint_angle_weight", joint_angle_weight, "")?;
        let (continuation, guess_nodes, samples, check_tolerance) = self.solver(source)?;
        let rigid_start = match &self.solver.rigid_start {
            None => RigidStart::Fallback,
            Some(v) => match keyword(
                source,
                "solver.rigid_start",
                v,
                &["fallback", "always", "never"],
            )? {
                "always" => RigidStart::Always,
                "never" => RigidStart::Never,
                _ => RigidStart::Fallback,
            },
        };
        let task = ArmTask {
            system: MobileArm::new(arm, base),
            bounds,
            boundary,
            t_final: task.duration,
            control_weight: cost.control_weight.clone(),
            joint_angle_weight,
            joint_speed_weights: cost.joint_speed_weight.clone(),
            continuation,
            guess_nodes,
            rigid_start,
            samples,
            check_tolerance,
            check: CheckSettings {
                box_divisions: 20,
                ..CheckSettings::default()
            },
        };
        task.validate()
            .map_err(|e| source.error(format!("the optimal control problem: {e}")))?;
        let payload = self.payload_search(source, &task)?;
        Ok(OcpScenario {
            joint_names: (1..=n).map(|j| format!("joint{j}")).collect(),
            output: self.output.choice(source, &name, over)?,
            name,
            task,
            payload,
        })
    }

    fn arm(&self, source: &SourceFile) -> Result<(ArmSpec, Vec<Option<[f64; 2]>>)> {
        if self.links.is_empty() {
            return Err(source.error("no [[link]]: the arm needs at least one link"));
        }
        let mut links = Vec::new();
        let mut hubs = Vec::new();
        let mut ranges = Vec::new();
        let any_hub = self
            .links
            .iter()
            .any(|l| l.get_ref().hub_mass.is_some() || l.get_ref().hub_inertia.is_some());
        for (i, spanned) in self.links.iter().enumerate() {
            let l = spanned.get_ref();
            let at = |f: &str| format!("link[{i}].{f}");
            positive(source, &at("length"), l.length, "m")?;
            positive(source, &at("mass"), l.mass, "kg")?;
            let modes = l.modes.unwrap_or(0);
            let link = match (l.ei, modes) {
                (None, 0) => {
                    if l.mode_family.is_some() {
                        return Err(source.error_at_field(
                            &at("mode_family"),
                            format!(
                                "{}: a rigid link has no modes (give ei and modes)",
                                at("mode_family")
                            ),
                        ));
                    }
                    Link::rigid(l.length, l.mass)
                }
                (None, m) => {
                    return Err(source.error_at_field(
                        &at("modes"),
                        format!(
                            "{} = {m}: a flexible link needs its rigidity ei (N m^2)",
                            at("modes")
                        ),
                    ));
                }
                (Some(ei), 0) => {
                    return Err(source.error_at_field(
                        &at("ei"),
                        format!(
                            "{} = {ei} with no modes: a flexible link needs modes >= 1 (omit ei \
                             for a rigid link)",
                            at("ei")
                        ),
                    ));
                }
                (Some(ei), m) => {
                    positive(source, &at("ei"), ei, "N m^2")?;
                    let family = match &l.mode_family {
                        None => ModeFamily::SimplySupported,
                        Some(f) => match keyword(
                            source,
                            &at("mode_family"),
                            f,
                            &["simply_supported", "clamped_free"],
                        )? {
                            "clamped_free" => ModeFamily::ClampedFree,
                            _ => ModeFamily::SimplySupported,
                        },
                    };
                    Link::flexible(l.length, l.mass, ei, m, family)
                }
            };
            links.push(link);
            if any_hub {
                let hub = PointMass {
                    mass: l.hub_mass.unwrap_or(0.0),
                    inertia: l.hub_inertia.unwrap_or(0.0),
                };
                non_negative(source, &at("hub_mass"), hub.mass, "kg")?;
                non_negative(source, &at("hub_inertia"), hub.inertia, "kg m^2")?;
                hubs.push(hub);
            }
            if let Some([lo, hi]) = l.joint_range_deg
                && !(lo.is_finite() && hi.is_finite() && lo < hi)
            {
                return Err(source.error_at_field(
                    &at("joint_range_deg"),
                    format!(
                        "{} = [{lo}, {hi}]: needs lower < upper",
                        at("joint_range_deg")
                    ),
                ));
            }
            ranges.push(l.joint_range_deg);
        }
        let a = &self.arm;
        let payload_mass = a.payload_mass.unwrap_or(0.0);
        let payload_inertia = a.payload_inertia.unwrap_or(0.0);
        non_negative(source, "arm.payload_mass", payload_mass, "kg")?;
        non_negative(source, "arm.payload_inertia", payload_inertia, "kg m^2")?;
        let mut spec = ArmSpec::new(links)
            .with_payload(payload_mass, payload_inertia)
            .with_hubs(hubs);
        if let Some(j) = &a.joint_angles {
            let angles = keyword(source, "arm.joint_angles", j, &["chord", "tip_tangent"])?;
            spec = spec.with_joint_angles(if angles == "tip_tangent" {
                JointAngles::TipTangent
            } else {
                JointAngles::Chord
            });
        }
        if let Some(z) = a.damping_ratio {
            non_negative(source, "arm.damping_ratio", z, "")?;
            spec = spec.with_damping(Damping::ModalRatio(z));
        }
        if let Some(p) = a.quadrature_points {
            spec = spec.with_quadrature_points(p);
        }
        Ok((spec, ranges))
    }

    fn base(&self, source: &SourceFile, duration: f64) -> Result<BaseMotion> {
        let b = self.base.get_ref();
        let kind = keyword(
            source,
            "base.kind",
            &b.kind,
            &["line", "polyline", "fixed", "samples"],
        )?;
        let given = |name: &str| match name {
            "from" => b.from.is_some(),
            "to" => b.to.is_some(),
            "points" => b.points.is_some(),
            "position" => b.position.is_some(),
            "heading" => b.heading.is_some(),
            "t" => b.t.is_some(),
            "x" => b.x.is_some(),
            "y" => b.y.is_some(),
            "law" => b.law.is_some(),
            "law_interval" => b.law_interval.is_some(),
            "l0" => b.l0.is_some(),
            "heading0" => b.heading0.is_some(),
            _ => false,
        };
        let used: &[&str] = match kind {
            "line" => &["from", "to", "law", "law_interval", "l0", "heading0"],
            "polyline" => &["points", "law", "law_interval", "l0", "heading0"],
            "fixed" => &["position", "heading"],
            _ => &["t", "x", "y", "l0", "heading0"],
        };
        let all = [
            "from",
            "to",
            "points",
            "position",
            "heading",
            "t",
            "x",
            "y",
            "law",
            "law_interval",
            "l0",
            "heading0",
        ];
        let unused: Vec<(&str, bool)> = all
            .iter()
            .filter(|f| !used.contains(f))
            .map(|f| (*f, given(f)))
            .collect();
        not_here(
            source,
            "base",
            &unused,
            &format!("does not apply to base.kind = \"{kind}\""),
        )?;
        let need = |what: &str| {
            source.error_at(
                &self.base,
                format!("base.kind = \"{kind}\" needs base.{what}"),
            )
        };
        let l0 = || -> Result<f64> {
            let l0 = b.l0.ok_or_else(|| need("l0 (m, wheel axle to F)"))?;
            if !(l0.is_finite() && l0 > 0.0) {
                return Err(source.error_at_field(
                    "base.l0",
                    format!(
                        "base.l0 = {l0}: the rolling constraint needs the axle to F distance > \
                         0 (m); with L0 = 0 the base cannot move sideways along this path"
                    ),
                ));
            }
            Ok(l0)
        };
        let law = || -> Result<TimeLaw> {
            if let Some(l) = &b.law {
                keyword(source, "base.law", l, &["quintic"])?;
            }
            let [t0, tf] = b.law_interval.unwrap_or([0.0, duration]);
            if !(t0.is_finite() && tf.is_finite() && t0 < tf) {
                return Err(source.error_at_field(
                    "base.law_interval",
                    format!("base.law_interval = [{t0}, {tf}]: needs start < end (s)"),
                ));
            }
            Ok(TimeLaw::Quintic { t0, tf })
        };
        let spec = match kind {
            "fixed" => BaseSpec::Fixed {
                position: b.position.ok_or_else(|| need("position"))?,
                heading: b.heading.unwrap_or(0.0),
            },
            "line" => BaseSpec::Path {
                path: BasePath::Line {
                    from: b.from.ok_or_else(|| need("from"))?,
                    to: b.to.ok_or_else(|| need("to"))?,
                },
                law: law()?,
                l0: l0()?,
                heading0: b.heading0.unwrap_or(0.0),
            },
            "polyline" => BaseSpec::Path {
                path: BasePath::Polyline {
                    points: b.points.clone().ok_or_else(|| need("points"))?,
                },
                law: law()?,
                l0: l0()?,
                heading0: b.heading0.unwrap_or(0.0),
            },
            _ => {
                let t = b.t.clone().ok_or_else(|| need("t"))?;
                if let (Some(first), Some(last)) = (t.first(), t.last())
                    && (*first > 0.0 || *last < duration)
                {
                    return Err(source.error_at_field(
                        "base.t",
                        format!(
                            "base.t covers [{first}, {last}] s; the motion needs [0, {duration}] s \
                             (task.duration)"
                        ),
                    ));
                }
                BaseSpec::Samples {
                    t,
                    x: b.x.clone().ok_or_else(|| need("x"))?,
                    y: b.y.clone().ok_or_else(|| need("y"))?,
                    l0: l0()?,
                    heading0: b.heading0.unwrap_or(0.0),
                }
            }
        };
        BaseMotion::new(spec).map_err(|e| source.error_at(&self.base, format!("the base: {e}")))
    }

    fn bounds(&self, source: &SourceFile, n: usize, na: usize) -> Result<ControlBounds> {
        let m = self.motors.get_ref();
        match (
            &m.stall_torque,
            &m.no_load_speed,
            &m.torque_lower,
            &m.torque_upper,
        ) {
            (Some(stall), Some(speed), None, None) => {
                per_joint(source, "motors.stall_torque", stall, n)?;
                per_joint(source, "motors.no_load_speed", speed, n)?;
                for j in 0..n {
                    positive(
                        source,
                        &format!("motors.stall_torque[{j}]"),
                        stall[j],
                        "N m",
                    )?;
                    positive(
                        source,
                        &format!("motors.no_load_speed[{j}]"),
                        speed[j],
                        "rad/s",
                    )?;
                }
                let index: Vec<usize> = (0..n).map(|j| na + j).collect();
                ControlBounds::motor_lines(stall, speed, &index, 2 * na)
                    .map_err(|e| source.error_at(&self.motors, e))
            }
            (None, None, Some(lo), Some(hi)) => {
                per_joint(source, "motors.torque_lower", lo, n)?;
                per_joint(source, "motors.torque_upper", hi, n)?;
                for j in 0..n {
                    if lo[j] >= hi[j] {
                        return Err(source.error_at_field(
                            &format!("motors.torque_lower[{j}]"),
                            format!(
                                "motors.torque_lower[{j}] = {} is not below torque_upper[{j}] = {}",
                                lo[j], hi[j]
                            ),
                        ));
                    }
                }
                Ok(ControlBounds::constant(lo.clone(), hi.clone(), 2 * na))
            }
            _ => Err(source.error_at(
                &self.motors,
                "[motors] needs either stall_torque and no_load_speed (motor lines) or \
                 torque_lower and torque_upper (constant bounds)",
            )),
        }
    }

    fn ends(&self, source: &SourceFile, n: usize) -> Result<(Vec<f64>, Vec<f64>)> {
        let t = self.task.get_ref();
        let side =
            |deg: &Option<Vec<f64>>, rad: &Option<Vec<f64>>, name: &str| -> Result<Vec<f64>> {
                match (deg, rad) {
                    (Some(d), None) => {
                        per_joint(source, &format!("task.{name}_deg"), d, n)?;
                        Ok(d.iter().map(|a| a.to_radians()).collect())
                    }
                    (None, Some(r)) => {
                        per_joint(source, &format!("task.{name}"), r, n)?;
                        Ok(r.clone())
                    }
                    (Some(_), Some(_)) => Err(source.error_at_field(
                        &format!("task.{name}"),
                        format!("task: give {name}_deg (degrees) or {name} (rad), not both"),
                    )),
                    (None, None) => Err(source.error_at(
                        &self.task,
                        format!("task needs the joint angles {name}_deg (degrees) or {name} (rad)"),
                    )),
                }
            };
        Ok((
            side(&t.start_deg, &t.start, "start")?,
            side(&t.end_deg, &t.end, "end")?,
        ))
    }

    fn solver(&self, source: &SourceFile) -> Result<(ContinuationSettings, usize, usize, f64)> {
        let s = &self.solver;
        let mut c = ContinuationSettings::default();
        if let Some(tol) = s.tolerance {
            positive(source, "solver.tolerance", tol, "relative residual")?;
            c.bvp.tol = tol;
        }
        if let Some(m) = s.max_nodes {
            if m < 3 {
                return Err(source.error_at_field(
                    "solver.max_nodes",
                    format!("solver.max_nodes = {m}: needs at least 3"),
                ));
            }
            c.bvp.max_nodes = m;
        }
        if let Some(w) = &s.saturation_widths {
            finite(source, "solver.saturation_widths", w)?;
            for (i, &e) in w.iter().enumerate() {
                positive(source, &format!("solver.saturation_widths[{i}]"), e, "N m")?;
            }
            c.saturation_widths.clone_from(w);
        }
        if let Some(k) = s.max_inserted_weights {
            c.max_inserted_weights = k;
        }
        let guess_nodes = s.guess_nodes.unwrap_or(21);
        if guess_nodes < 2 || guess_nodes > c.bvp.max_nodes {
            return Err(source.error_at_field(
                "solver.guess_nodes",
                format!(
                    "solver.guess_nodes = {guess_nodes}: needs 2 to solver.max_nodes ({})",
                    c.bvp.max_nodes
                ),
            ));
        }
        let samples = s.samples.unwrap_or(401);
        if samples < 2 {
            return Err(source.error_at_field(
                "solver.samples",
                format!("solver.samples = {samples}: needs at least 2"),
            ));
        }
        let check_tolerance = s.check_tolerance.unwrap_or(1e-3);
        positive(source, "solver.check_tolerance", check_tolerance, "")?;
        Ok((c, guess_nodes, samples, check_tolerance))
    }

    fn payload_search(&self, source: &SourceFile, task: &ArmTask) -> Result<Option<PayloadSearch>> {
        let Some(p) = &self.payload else {
            return Ok(None);
        };
        let v = p.get_ref();
        let weight = v
            .weight
            .unwrap_or(*task.joint_speed_weights.last().unwrap_or(&0.0));
        non_negative(source, "payload.weight", weight, "")?;
        let current = task.system.arm.spec().payload.mass;
        if !(v.upper.is_finite() && v.upper > current) {
            return Err(source.error_at_field(
                "payload.upper",
                format!(
                    "payload.upper = {} kg: must be above the arm's payload ({current} kg, \
                     arm.payload_mass)",
                    v.upper
                ),
            ));
        }
        let tolerance = v.tolerance.unwrap_or(0.01);
        positive(source, "payload.tolerance", tolerance, "kg")?;
        Ok(Some(PayloadSearch {
            weight,
            upper: v.upper,
            tolerance,
        }))
    }
}
