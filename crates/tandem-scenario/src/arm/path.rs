//! `[path]` -> a joint path: a spline through joint waypoints, or a Cartesian path of the tool
//! lifted to joint space by inverse kinematics (tandem-path).

use crate::error::{Result, ScenarioError};
use crate::sections::{PathSpec, finite, keyword, not_here};
use crate::source::SourceFile;
use nalgebra::{Rotation3, Vector3};
use std::sync::Arc;
use tandem_model::{FrameId, Model, Transform, frame_placement};
use tandem_path::{
    CartesianPath, CircularArc, CornerBlend, CubicSpline, IkTask, LiftOptions, Line, NumericIk,
    NumericIkOptions, Orientation, Path, PiecewisePolynomial, Polyline, PosePath, lift,
    uniform_knots,
};
use toml::Spanned;

/// Largest distance (m) between a Cartesian path's first point and the tool position at
/// `path.start`.
pub const START_TOLERANCE: f64 = 1e-6;

/// The built path and what the user should know about it.
pub struct BuiltPath {
    /// The joint path on [0, 1] (or the knots' domain).
    pub path: Arc<dyn Path>,
    /// The tool frame of a Cartesian path (for Cartesian speed limits and plots).
    pub tool_frame: Option<FrameId>,
    /// A one-line description for the summary.
    pub description: String,
}

/// Builds the path of `[path]` for `model`. `grid_hint` are parameters where a lifted path
/// must be exact (the planner's uniform grid), empty when unknown.
pub fn build_path(
    source: &SourceFile,
    spec: &Spanned<PathSpec>,
    model: &Model,
    grid_hint: &[f64],
) -> Result<BuiltPath> {
    let p = spec.get_ref();
    not_here(
        source,
        "path",
        &[
            ("corner", p.corner.is_some()),
            ("angle_deg", p.angle_deg.is_some()),
            ("length", p.length.is_some()),
            ("opening", p.opening.is_some()),
            ("normal", p.normal.is_some()),
        ],
        "belongs to the corner path of a robot with a positioning table (shape = \"corner\"), not to a single arm's path",
    )?;
    let kind = match &p.kind {
        Some(k) => keyword(source, "path.kind", k, &["joint", "cartesian"])?,
        None if p.waypoints.is_some() => "joint",
        None if p.points.is_some() => "cartesian",
        None => {
            return Err(source.error_at(
                spec,
                "[path]: give joint `waypoints` (a joint path) or Cartesian `points` (see docs/scenarios.md)",
            ));
        }
    };
    if kind == "joint" {
        not_here(
            source,
            "path",
            &[
                ("shape", p.shape.is_some()),
                ("points", p.points.is_some()),
                ("relative", p.relative.is_some()),
                ("blend", p.blend.is_some()),
                ("frame", p.frame.is_some()),
                ("tool", p.tool.is_some()),
                ("start", p.start.is_some()),
                ("orientation", p.orientation.is_some()),
                ("ik", p.ik.is_some()),
            ],
            "belongs to Cartesian paths, but this path has kind = \"joint\"",
        )?;
        joint_path(source, spec, model)
    } else {
        not_here(
            source,
            "path",
            &[
                ("waypoints", p.waypoints.is_some()),
                ("knots", p.knots.is_some()),
                ("spline", p.spline.is_some()),
            ],
            "belongs to joint paths, but this path has kind = \"cartesian\"",
        )?;
        cartesian_path(source, spec, model, grid_hint)
    }
}

fn joint_path(source: &SourceFile, spec: &Spanned<PathSpec>, model: &Model) -> Result<BuiltPath> {
    let p = spec.get_ref();
    let n = model.dof();
    let Some(wp) = &p.waypoints else {
        return Err(source.error_at(spec, "[path]: a joint path needs `waypoints`"));
    };
    let rows = wp.get_ref();
    if rows.len() < 2 {
        return Err(source.error_at(
            wp,
            format!(
                "path.waypoints: {} waypoint(s) given, at least 2 needed",
                rows.len()
            ),
        ));
    }
    for (k, row) in rows.iter().enumerate() {
        if row.len() != n {
            return Err(source.error_at(
                wp,
                format!(
                    "path.waypoints[{k}] has {} entries, the robot '{}' has {n} joints ({})",
                    row.len(),
                    model.name(),
                    model.joint_names().join(", ")
                ),
            ));
        }
        finite(source, &format!("path.waypoints[{k}]"), row)?;
        for (j, q) in row.iter().enumerate() {
            let l = model.joint(j).limits;
            if *q < l.lower - 1e-12 || *q > l.upper + 1e-12 {
                return Err(source.error_at(
                    wp,
                    format!(
                        "path.waypoints[{k}][{j}] = {q} is outside the position limits [{}, {}] of joint '{}'",
                        l.lower,
                        l.upper,
                        model.joint(j).name
                    ),
                ));
            }
        }
    }
    let knots = match &p.knots {
        Some(k) => {
            if k.get_ref().len() != rows.len() {
                return Err(source.error_at(
                    k,
                    format!(
                        "path.knots has {} entries, path.waypoints {}",
                        k.get_ref().len(),
                        rows.len()
                    ),
                ));
            }
            finite(source, "path.knots", k.get_ref())?;
            k.get_ref().clone()
        }
        None => uniform_knots(rows.len()),
    };
    let spline = match &p.spline {
        None => "not_a_knot",
        Some(s) if s.get_ref() == "cubic" => "cubic",
        Some(s) => keyword(
            source,
            "path.spline",
            s,
            &["not_a_knot", "natural", "clamped", "linear"],
        )?,
    };
    let path_err = |e: tandem_path::PathError| source.error_at(wp, format!("path: {e}"));
    let path: Arc<dyn Path> = match spline {
        "natural" => Arc::new(CubicSpline::natural(&knots, rows).map_err(path_err)?),
        "clamped" => {
            let zero = vec![0.0; n];
            Arc::new(CubicSpline::clamped(&knots, rows, &zero, &zero).map_err(path_err)?)
        }
        "linear" => {
            let m = rows.len() - 1;
            let mut slope = Vec::with_capacity(m);
            let mut offset = Vec::with_capacity(m);
            for i in 0..m {
                let h = knots[i + 1] - knots[i];
                slope.push(
                    (0..n)
                        .map(|j| (rows[i + 1][j] - rows[i][j]) / h)
                        .collect::<Vec<f64>>(),
                );
                offset.push(rows[i].clone());
            }
            Arc::new(PiecewisePolynomial::from_scipy(&knots, &[slope, offset]).map_err(path_err)?)
        }
        // "not_a_knot" (or "cubic"), the rest keyword() admits.
        _ => Arc::new(CubicSpline::not_a_knot(&knots, rows).map_err(path_err)?),
    };
    Ok(BuiltPath {
        path,
        tool_frame: None,
        description: format!(
            "joint path, {spline} spline through {} waypoints",
            rows.len()
        ),
    })
}

fn cartesian_path(
    source: &SourceFile,
    spec: &Spanned<PathSpec>,
    model: &Model,
    grid_hint: &[f64],
) -> Result<BuiltPath> {
    let p = spec.get_ref();
    let n = model.dof();
    let frame_name = match &p.frame {
        Some(f) => f.get_ref().clone(),
        None => model
            .last_body_frame()
            .and_then(|id| model.frame(id).ok())
            .map(|f| f.name.clone())
            .ok_or_else(|| {
                source.error_at(
                    spec,
                    "path.frame: the model has no link to use as tool frame",
                )
            })?,
    };
    let frame = model.frame_id(&frame_name).map_err(|_| {
        let names: Vec<String> = model.frames().iter().map(|f| f.name.clone()).collect();
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let at = p.frame.as_ref().map_or(spec.span(), |f| f.span());
        ScenarioError::input(format!(
            "{}: path.frame = '{frame_name}': the robot has no such frame{}; frames: {}",
            source.location(at.start),
            crate::suggest::did_you_mean(&frame_name, &refs),
            names.join(", ")
        ))
    })?;
    let Some(start) = &p.start else {
        return Err(source.error_at(
            spec,
            format!("[path]: a Cartesian path needs `start`, the joint configuration the inverse kinematics starts from ({n} numbers)"),
        ));
    };
    if start.get_ref().len() != n {
        return Err(source.error_at(
            start,
            format!(
                "path.start has {} entries, the robot '{}' has {n} joints",
                start.get_ref().len(),
                model.name()
            ),
        ));
    }
    finite(source, "path.start", start.get_ref())?;
    let tool = p
        .tool
        .map(|t| Transform::from_xyz_rpy(t.xyz, t.rpy))
        .unwrap_or_else(Transform::identity);
    let mut data = model.create_data();
    let placement = frame_placement(model, &mut data, start.get_ref(), frame)
        .map_err(|e| source.error_at(start, format!("path.start: {e}")))?;
    let tool_start = placement.compose(&tool);
    let Some(points) = &p.points else {
        return Err(source.error_at(spec, "[path]: a Cartesian path needs `points` (m)"));
    };
    let pts: Vec<Vector3<f64>> = points
        .get_ref()
        .iter()
        .map(|q| {
            let v = Vector3::from(*q);
            if p.relative == Some(true) {
                tool_start.pos + v
            } else {
                v
            }
        })
        .collect();
    for (i, q) in points.get_ref().iter().enumerate() {
        finite(source, &format!("path.points[{i}]"), q)?;
    }
    // The robot is at `start` when the motion begins: a path that begins elsewhere would need
    // a motion to its first point that nobody planned (inverse kinematics would silently move
    // the start), so it is refused.
    if let Some(first) = pts.first() {
        let gap = (first - tool_start.pos).norm();
        if gap > START_TOLERANCE {
            let v = |p: &Vector3<f64>| format!("({:.6}, {:.6}, {:.6})", p.x, p.y, p.z);
            return Err(source.error_at(
                points,
                format!(
                    "path.points[0] = {} m is {gap:.6} m from the tool position {} m at path.start: the path must begin where the robot is; move path.start, or write the points as offsets from it with relative = true",
                    v(first),
                    v(&tool_start.pos)
                ),
            ));
        }
    }
    let shape = match &p.shape {
        Some(s) => keyword(source, "path.shape", s, &["line", "polyline", "arc"])?,
        None if pts.len() == 2 => "line",
        None => "polyline",
    };
    let need = |k: usize, what: &str| -> Result<()> {
        if pts.len() != k {
            return Err(source.error_at(
                points,
                format!(
                    "path.points: a {what} needs {k} points, {} given",
                    pts.len()
                ),
            ));
        }
        Ok(())
    };
    let geometry_err = |e: tandem_path::PathError| source.error_at(points, format!("path: {e}"));
    let cart: Arc<dyn CartesianPath> = match shape {
        "line" => {
            need(2, "line")?;
            Arc::new(Line::new(pts[0], pts[1]).map_err(geometry_err)?)
        }
        "arc" => {
            need(3, "arc (start, a point on the arc, end)")?;
            Arc::new(CircularArc::through(pts[0], pts[1], pts[2]).map_err(geometry_err)?)
        }
        // "polyline", the last shape keyword() admits.
        _ => {
            if pts.len() < 2 {
                return Err(
                    source.error_at(points, "path.points: a polyline needs at least 2 points")
                );
            }
            let blend = match &p.blend {
                None => CornerBlend::Sharp,
                Some(b) => b
                    .get_ref()
                    .corner_blend("path.blend")
                    .map_err(|m| source.error_at(b, m))?,
            };
            Arc::new(Polyline::new(&pts, blend).map_err(geometry_err)?)
        }
    };
    let orientation = match &p.orientation {
        Some(o) => keyword(source, "path.orientation", o, &["fixed", "free"])? == "fixed",
        None => n >= 6,
    };
    let task = if orientation {
        let rot = Rotation3::from_matrix_unchecked(tool_start.rot);
        IkTask::Pose(PosePath::new(cart.clone(), Orientation::Constant(rot)).map_err(geometry_err)?)
    } else {
        IkTask::Position(cart.clone())
    };
    let ik = p.ik.clone().unwrap_or_default();
    let defaults = NumericIkOptions::default();
    let solver = NumericIk::new(model.clone(), frame, task)
        .map_err(|e| source.error_at(spec, format!("path: {e}")))?
        .with_tool(tool)
        .with_options(NumericIkOptions {
            check_joint_limits: ik.check_joint_limits.unwrap_or(defaults.check_joint_limits),
            ..defaults
        });
    let lift_defaults = LiftOptions::default();
    let mut extra: Vec<f64> = grid_hint.to_vec();
    extra.extend(cart.breakpoints());
    let options = LiftOptions {
        samples: ik.samples.unwrap_or(lift_defaults.samples),
        extra_knots: extra,
        interpolation_tolerance: ik
            .interpolation_tolerance
            .unwrap_or(lift_defaults.interpolation_tolerance),
        max_joint_step: ik.max_joint_step.unwrap_or(lift_defaults.max_joint_step),
        singular_tolerance: ik
            .singular_tolerance
            .unwrap_or(lift_defaults.singular_tolerance),
        ..lift_defaults
    };
    let lifted = lift(&solver, start.get_ref(), &options).map_err(|e| {
        source.error_at(
            spec,
            format!("path: the tool cannot follow this Cartesian path: {e}"),
        )
    })?;
    let length = cart.eval(0.5).dp.norm();
    Ok(BuiltPath {
        path: Arc::new(lifted),
        tool_frame: Some(frame),
        description: format!(
            "Cartesian {shape} of frame '{frame_name}', {:.3} m, orientation {}, lifted by inverse kinematics",
            length,
            if orientation { "fixed" } else { "free" }
        ),
    })
}
