//! The data of Moon & Ahmad's Figures 5 to 7 for a plan: (a) the phase plane with the maximum
//! velocity curve and the switching points, (b) the load shares (or, with free or limited
//! internal forces, the end-effector forces along the path's tangent and normal and the moment),
//! (c) the joint torques against their limits. Plain series that serialize to JSON; the CLI (or
//! the example `02_figures`) draws them.

use crate::Real;
use crate::error::Result;
use crate::plan::CoopPlan;
use crate::report::{CoopReport, max_velocity_curve};
use crate::system::CoopSystem;
use serde::Serialize;

/// One curve.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Abscissae.
    pub x: Vec<Real>,
    /// Ordinates.
    pub y: Vec<Real>,
}

/// One panel of a figure.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Panel {
    /// Title.
    pub title: String,
    /// Axis labels.
    pub x_label: String,
    /// See `x_label`.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
    /// Marked points `(x, y, label)`.
    pub marks: Vec<(Real, Real, String)>,
}

/// Figure data of a plan.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct FigureData {
    /// Scenario and method.
    pub title: String,
    /// (a) phase plane, (b) load shares, (c) end-effector forces, (d) torques per arm.
    pub panels: Vec<Panel>,
}

/// Builds the figure data of a solved plan and its report.
pub fn figure_data(
    title: &str,
    sys: &CoopSystem,
    plan: &CoopPlan,
    rep: &CoopReport,
) -> Result<FigureData> {
    let s: Vec<Real> = rep.gridpoints.iter().map(|g| g.s).collect();
    let mut panels = Vec::new();
    // (a) phase plane.
    let mvc = max_velocity_curve(sys, plan.engine, &s)?;
    let (ps, psd) = match &plan.fine {
        Some(f) => (f.grid.clone(), f.sdot()),
        None => (s.clone(), rep.gridpoints.iter().map(|g| g.sdot).collect()),
    };
    let marks = plan
        .profile()
        .map(|p| {
            p.switch_points
                .iter()
                .map(|sp| {
                    let k = ps.partition_point(|&v| v < sp.s).min(ps.len() - 1);
                    (sp.s, psd[k], format!("{:?}", sp.kind))
                })
                .collect()
        })
        .unwrap_or_default();
    panels.push(Panel {
        title: "phase plane".into(),
        x_label: "s".into(),
        y_label: "sdot (1/s)".into(),
        series: vec![
            Series {
                label: "sdot(s)".into(),
                x: ps,
                y: psd,
            },
            Series {
                label: "maximum velocity curve".into(),
                x: s.clone(),
                y: mvc,
            },
        ],
        marks,
    });
    // (b) load shares.
    panels.push(Panel {
        title: "load shares".into(),
        x_label: "s".into(),
        y_label: "alpha_i".into(),
        series: sys
            .arms
            .iter()
            .enumerate()
            .map(|(i, a)| Series {
                label: a.name.clone(),
                x: s.clone(),
                y: rep.load_shares[i].clone(),
            })
            .collect(),
        marks: Vec::new(),
    });
    // (c) end-effector forces in the path frame.
    let mut series = Vec::new();
    for (i, a) in sys.arms.iter().enumerate() {
        for (c, name) in [(0, "f_t (N)"), (1, "f_n (N)"), (5, "m_z (N m)")] {
            series.push(Series {
                label: format!("{} {name}", a.name),
                x: s.clone(),
                y: rep
                    .gridpoints
                    .iter()
                    .map(|g| g.arms[i].wrench_path[c])
                    .collect(),
            });
        }
    }
    panels.push(Panel {
        title: "end-effector forces (path frame, at the centre of mass)".into(),
        x_label: "s".into(),
        y_label: "N, N m".into(),
        series,
        marks: Vec::new(),
    });
    // (d) torques.
    for (i, a) in sys.arms.iter().enumerate() {
        let mut series = Vec::new();
        for j in 0..a.model.dof() {
            let name = a.model.joint(j).name.clone();
            series.push(Series {
                label: format!("tau {name}"),
                x: s.clone(),
                y: rep
                    .gridpoints
                    .iter()
                    .map(|g| g.arms[i].torque_check[j])
                    .collect(),
            });
            series.push(Series {
                label: format!("limit {name}"),
                x: s.clone(),
                y: vec![a.torque_limits[j]; s.len()],
            });
        }
        panels.push(Panel {
            title: format!("joint torques of {}", a.name),
            x_label: "s".into(),
            y_label: "N m".into(),
            series,
            marks: Vec::new(),
        });
    }
    Ok(FigureData {
        title: title.to_string(),
        panels,
    })
}
