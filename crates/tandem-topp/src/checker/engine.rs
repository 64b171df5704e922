//! The evaluation engine: every limit evaluated at a state, the worst point kept per limit
//! row and per place (at the gridpoints, between them, external samples), the report
//! assembled from them; and the check of a trajectory at and between its gridpoints.

use super::limits::{BoundedValue, Limit, LimitKind, Limits, SampledState};
use super::report::{
    BoundaryReport, CheckReport, CheckSource, Derivative, Derivatives, EndSpeed, Evaluated,
    Extreme, Figures, LimitReport, Skipped, Worst,
};
use super::settings::{CheckSettings, check_settings};
use crate::Real;
use crate::constraint::{PathPoint, Scratch};
use crate::error::{Result, ToppError};
use crate::rows::{Order, Row, SpeedDependence};
use crate::trajectory::{Parameterization, Trajectory, uniform_times};
use std::collections::HashMap;
use tandem_model::{Data, frame_velocity, rnea};

/// Where a state counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Class {
    Gridpoint = 0,
    Between = 1,
    Sample = 2,
}

/// A state to check. Path quantities are optional (external samples).
pub(super) struct Point<'a> {
    pub(super) t: Real,
    pub(super) s: Option<Real>,
    pub(super) sdot: Option<Real>,
    pub(super) sddot: Option<Real>,
    pub(super) q: &'a [Real],
    pub(super) qdot: &'a [Real],
    pub(super) qddot: &'a [Real],
    pub(super) dq: Option<&'a [Real]>,
    pub(super) ddq: Option<&'a [Real]>,
}

enum Work {
    None,
    Model(Box<Data>),
    Rows {
        scratch: Scratch,
        rows: Vec<Row>,
        speed: Vec<Option<SpeedDependence>>,
    },
    State(Vec<BoundedValue>),
}

/// The scale a bound's excess is measured in: the bound's magnitude, the other bound's when it
/// is zero or infinite, else 1 (see "Normalization" in the checker's module docs).
pub(crate) fn bound_scale(own: Real, other: Real) -> Real {
    let (own, other) = (own.abs(), other.abs());
    if own.is_finite() && own > 0.0 {
        own
    } else if other.is_finite() && other > 0.0 {
        other
    } else {
        1.0
    }
}

/// Per-row utilization of a value against bounds, with per-side scales (see "Normalization" in
/// the checker's module docs).
fn utilization(value: Real, lo: Real, hi: Real, scale_lo: Real, scale_hi: Real) -> Real {
    let up = if hi.is_finite() {
        (value - hi) / bound_scale(scale_hi, scale_lo)
    } else {
        Real::NEG_INFINITY
    };
    let dn = if lo.is_finite() {
        (lo - value) / bound_scale(scale_lo, scale_hi)
    } else {
        Real::NEG_INFINITY
    };
    let m = up.max(dn);
    if m == Real::NEG_INFINITY {
        return if lo > hi { Real::MAX } else { 0.0 };
    }
    let u = 1.0 + m;
    if u.is_nan() {
        Real::MAX
    } else {
        u.clamp(0.0, Real::MAX)
    }
}

fn finite(v: Real) -> Option<Real> {
    v.is_finite().then_some(v)
}

pub(super) struct Engine<'l> {
    limits: &'l Limits,
    work: Vec<Work>,
    /// Per limit, per row, per class.
    acc: Vec<Vec<[Option<Extreme>; 3]>>,
    skip_rows: Vec<bool>,
    tau: Vec<Real>,
    fric: Vec<Real>,
    /// The boundary speeds' deviations at the first and the last state, once visited.
    ends: [Option<EndSpeed>; 2],
    /// Why the boundary speeds were not checked.
    ends_skipped: Option<&'static str>,
    /// The stage of the states being visited (for `by_stage`).
    stage: usize,
    /// When collecting: the worst violation per (stage, limit, row), for certification.
    by_stage: Option<HashMap<(usize, usize, usize), Real>>,
}

/// A limit row exceeded within one stage: the largest normalized violation among the states
/// of that stage the checker visited (at its ends and between them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StageExcess {
    /// The stage (between gridpoints `stage` and `stage + 1`).
    pub stage: usize,
    /// The limit, an index into [`Limits::entries`].
    pub limit: usize,
    /// The row of that limit (a joint of its device, or a row of a canonical constraint).
    pub row: usize,
    /// Largest normalized violation (> 0; see the checker's normalization).
    pub violation: Real,
}

impl<'l> Engine<'l> {
    pub(super) fn new(limits: &'l Limits) -> Self {
        let dof = limits.dof();
        let work = limits
            .entries
            .iter()
            .map(|l| match l {
                Limit::JointTorque { model, .. } | Limit::CartesianSpeed { model, .. } => {
                    Work::Model(Box::new(model.create_data()))
                }
                Limit::Rows { constraint, .. } => Work::Rows {
                    scratch: constraint.new_scratch(),
                    rows: vec![Row::default(); constraint.num_rows()],
                    speed: vec![None; constraint.num_rows()],
                },
                Limit::State(l) => Work::State(vec![BoundedValue::default(); l.num_rows()]),
                _ => Work::None,
            })
            .collect();
        let acc = limits
            .entries
            .iter()
            .zip(&limits.joints)
            .map(|(l, j)| vec![[None; 3]; l.rows(j.len())])
            .collect();
        Self {
            limits,
            work,
            acc,
            skip_rows: vec![false; limits.entries.len()],
            tau: vec![0.0; dof],
            fric: vec![0.0; dof],
            ends: [None, None],
            ends_skipped: None,
            stage: 0,
            by_stage: None,
        }
    }

    /// Keeps the worst violation per stage from now on ([`Engine::set_stage`] says which).
    pub(super) fn collect_by_stage(&mut self) {
        self.by_stage = Some(HashMap::new());
    }

    /// The stage of the states visited next.
    pub(super) fn set_stage(&mut self, stage: usize) {
        self.stage = stage;
    }

    /// The stage violations collected, sorted by stage, limit and row.
    pub(super) fn stage_excess(&self) -> Vec<StageExcess> {
        let mut out: Vec<StageExcess> = self
            .by_stage
            .iter()
            .flatten()
            .map(|(&(stage, limit, row), &violation)| StageExcess {
                stage,
                limit,
                row,
                violation,
            })
            .collect();
        out.sort_by_key(|x| (x.stage, x.limit, x.row));
        out
    }

    fn note_stage(&mut self, e: usize, row: usize, violation: Real) {
        if violation > 0.0
            && let Some(map) = &mut self.by_stage
        {
            let v = map.entry((self.stage, e, row)).or_insert(0.0);
            *v = v.max(violation);
        }
    }

    /// Compares the joint speeds at `p`, the first (`end = 0`) or last (`end = 1`) state, with
    /// those the boundary asks for.
    pub(super) fn visit_end(&mut self, end: usize, p: &Point) {
        let Some(b) = &self.limits.boundary else {
            return;
        };
        let expected = if end == 0 { &b.start } else { &b.end };
        let mut worst: Option<EndSpeed> = None;
        for (j, (&v, &want)) in p.qdot.iter().zip(expected).enumerate() {
            let deviation = (v - want).abs() / b.scale[j];
            if worst.as_ref().is_none_or(|w| deviation > w.deviation) {
                worst = Some(EndSpeed {
                    deviation,
                    joint: j,
                    label: self.limits.joint_names[j].clone(),
                    value: v,
                    expected: want,
                    t: p.t,
                });
            }
        }
        self.ends[end] = worst;
    }

    /// Records that the boundary speeds cannot be checked, and why.
    pub(super) fn skip_ends(&mut self, reason: &'static str) {
        if self.limits.boundary.is_some() {
            self.ends_skipped = Some(reason);
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn record(
        &mut self,
        e: usize,
        row: usize,
        class: Class,
        p: &Point,
        util: Real,
        value: Real,
        lo: Option<Real>,
        hi: Option<Real>,
    ) {
        self.note_stage(e, row, (util - 1.0).max(0.0));
        let slot = &mut self.acc[e][row][class as usize];
        if slot.is_none_or(|x| util > x.utilization) {
            *slot = Some(Extreme {
                utilization: util,
                violation: (util - 1.0).max(0.0),
                t: p.t,
                s: p.s,
                value,
                lower: lo,
                upper: hi,
            });
        }
    }

    /// Records `values[j]` (per joint) against the constant box `[lower[j], upper[j]]`.
    fn record_box(
        &mut self,
        e: usize,
        class: Class,
        p: &Point,
        values: &[Real],
        lower: &[Real],
        upper: &[Real],
    ) {
        for (j, &v) in values.iter().enumerate() {
            let u = utilization(v, lower[j], upper[j], lower[j], upper[j]);
            self.record(e, j, class, p, u, v, finite(lower[j]), finite(upper[j]));
        }
    }

    /// Evaluates every limit at `p`; `class_of` says where each limit's figure goes (None:
    /// not evaluated here).
    pub(super) fn visit(
        &mut self,
        p: &Point,
        class_of: impl Fn(&Limit) -> Option<Class>,
    ) -> Result<()> {
        let limits = self.limits;
        for (e, limit) in limits.entries.iter().enumerate() {
            let Some(class) = class_of(limit) else {
                continue;
            };
            // The joints of the device the limit applies to.
            let on = limits.joints[e].clone();
            let (q, qdot, qddot) = (&p.q[on.clone()], &p.qdot[on.clone()], &p.qddot[on]);
            match limit {
                Limit::JointPosition { lower, upper } => {
                    // Scaled by the range's half-width: 1 at either end, 0 at its centre.
                    for (j, &v) in q.iter().enumerate() {
                        let half = 0.5 * (upper[j] - lower[j]);
                        let scale = if half.is_finite() && half > 0.0 {
                            half
                        } else {
                            1.0
                        };
                        let u = utilization(v, lower[j], upper[j], scale, scale);
                        self.record(e, j, class, p, u, v, finite(lower[j]), finite(upper[j]));
                    }
                }
                Limit::JointVelocity { lower, upper } => {
                    self.record_box(e, class, p, qdot, lower, upper);
                }
                Limit::JointAcceleration { lower, upper, .. } => {
                    self.record_box(e, class, p, qddot, lower, upper);
                }
                Limit::JointTorque {
                    model,
                    lower,
                    upper,
                    friction,
                    speed_law,
                    ..
                } => {
                    let Work::Model(data) = &mut self.work[e] else {
                        continue;
                    };
                    let n = q.len();
                    let (tau_buf, fric) = (&mut self.tau[..n], &mut self.fric[..n]);
                    tau_buf.copy_from_slice(rnea(model, data, q, qdot, qddot)?);
                    if *friction {
                        model.friction_torques(qdot, fric)?;
                        for (t, f) in tau_buf.iter_mut().zip(fric.iter()) {
                            *t += f;
                        }
                    }
                    for j in 0..n {
                        let act = model.joint(j).actuator;
                        let (lo, hi) = if *speed_law && act.is_speed_dependent() {
                            act.torque_bounds(upper[j], qdot[j])
                        } else {
                            (lower[j], upper[j])
                        };
                        let v = self.tau[j];
                        let u = utilization(v, lo, hi, lower[j], upper[j]);
                        self.record(e, j, class, p, u, v, finite(lo), finite(hi));
                    }
                }
                Limit::CartesianSpeed {
                    model,
                    frame,
                    max_speed,
                } => {
                    let Work::Model(data) = &mut self.work[e] else {
                        continue;
                    };
                    let v = frame_velocity(model, data, q, qdot, *frame)?;
                    let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                    let u = speed / max_speed;
                    self.record(e, 0, class, p, u, speed, None, Some(*max_speed));
                }
                Limit::Rows { constraint, .. } => {
                    let (Some(s), Some(sdot), Some(sddot), Some(dq), Some(ddq)) =
                        (p.s, p.sdot, p.sddot, p.dq, p.ddq)
                    else {
                        self.skip_rows[e] = true;
                        continue;
                    };
                    let Work::Rows {
                        scratch,
                        rows,
                        speed,
                    } = &mut self.work[e]
                    else {
                        continue;
                    };
                    speed.fill(None);
                    let point = PathPoint { s, q: p.q, dq, ddq };
                    constraint.eval(&point, scratch, rows, speed)?;
                    let x = sdot * sdot;
                    let first = constraint.order() == Order::First;
                    for k in 0..rows.len() {
                        let r = rows[k];
                        let (extra, lo, hi) = match &speed[k] {
                            Some(sp) => sp.at(sdot.max(0.0), r.lo, r.hi),
                            None => (0.0, r.lo, r.hi),
                        };
                        let value = r.a * sddot + r.b * x + r.c + extra;
                        let u = if first && r.c == 0.0 && r.b >= 0.0 && lo <= 0.0 && hi > 0.0 {
                            if hi.is_finite() {
                                (value.max(0.0) / hi).sqrt()
                            } else {
                                0.0
                            }
                        } else {
                            utilization(value, lo, hi, r.lo, r.hi)
                        };
                        if let Some(map) = &mut self.by_stage
                            && u > 1.0
                        {
                            let v = map.entry((self.stage, e, k)).or_insert(0.0);
                            *v = v.max(u - 1.0);
                        }
                        let slot = &mut self.acc[e][k][class as usize];
                        if slot.is_none_or(|x| u > x.utilization) {
                            *slot = Some(Extreme {
                                utilization: u,
                                violation: (u - 1.0).max(0.0),
                                t: p.t,
                                s: p.s,
                                value,
                                lower: finite(lo),
                                upper: finite(hi),
                            });
                        }
                    }
                }
                Limit::State(l) => {
                    let (Some(s), Some(sdot), Some(sddot)) = (p.s, p.sdot, p.sddot) else {
                        self.skip_rows[e] = true;
                        continue;
                    };
                    let Work::State(out) = &mut self.work[e] else {
                        continue;
                    };
                    let state = SampledState {
                        t: p.t,
                        s,
                        sdot,
                        sddot,
                        q: p.q,
                        qdot: p.qdot,
                        qddot: p.qddot,
                    };
                    l.eval(&state, out).map_err(|message| ToppError::BadValue {
                        what: format!("{} at t = {}", l.name(), p.t),
                        value: s,
                        reason: message,
                    })?;
                    let values = std::mem::take(out);
                    for (k, b) in values.iter().enumerate() {
                        let u = utilization(b.value, b.lower, b.upper, b.lower, b.upper);
                        self.record(e, k, class, p, u, b.value, finite(b.lower), finite(b.upper));
                    }
                    if let Work::State(out) = &mut self.work[e] {
                        *out = values;
                    }
                }
            }
        }
        Ok(())
    }

    pub(super) fn report(
        self,
        settings: &CheckSettings,
        source: CheckSource,
        parameterization: Option<Parameterization>,
        derivatives: Derivatives,
        evaluated: Evaluated,
    ) -> CheckReport {
        let limits = self.limits;
        let dof = limits.dof();
        let mut rows = Vec::new();
        let mut overall = Figures::default();
        let mut classes = [Figures::default(); 3];
        let mut used = [false; 3];
        let mut worst: Option<Worst> = None;
        let mut skipped = Vec::new();
        for (e, limit) in limits.entries.iter().enumerate() {
            let kind = limit.kind();
            if kind == LimitKind::Canonical {
                overall.max_violation.raise(kind, 0.0);
                overall.max_utilization.raise(kind, 0.0);
            }
            if self.skip_rows[e] {
                let reason = match limit {
                    Limit::State(_) => "it needs s, sdot and sddot with each sample",
                    _ => {
                        "a canonical constraint needs s, sdot and sddot with each sample (and the path)"
                    }
                };
                skipped.push(Skipped {
                    constraint: limit.name(),
                    reason: reason.into(),
                });
                continue;
            }
            let on = &limits.joints[e];
            for (k, acc) in self.acc[e].iter().enumerate() {
                let mut best: Option<(Extreme, usize)> = None;
                for (c, x) in acc.iter().enumerate() {
                    if let Some(x) = x {
                        used[c] = true;
                        classes[c].max_violation.raise(kind, x.violation);
                        classes[c].max_utilization.raise(kind, x.utilization);
                        if best.is_none_or(|(b, _)| x.utilization > b.utilization) {
                            best = Some((*x, c));
                        }
                    }
                }
                let label = limit.label(k, &limits.joint_names[on.clone()]);
                let joint = limit.joint(k, on, dof);
                if let Some((b, c)) = best {
                    overall.max_violation.raise(kind, b.violation);
                    overall.max_utilization.raise(kind, b.utilization);
                    if worst
                        .as_ref()
                        .is_none_or(|w| b.utilization > w.extreme.utilization)
                    {
                        worst = Some(Worst {
                            kind,
                            constraint: limit.name(),
                            label: label.clone(),
                            joint,
                            location: ["at_gridpoints", "between_gridpoints", "samples"][c],
                            extreme: b,
                        });
                    }
                }
                rows.push(LimitReport {
                    kind,
                    constraint: limit.name(),
                    label,
                    joint,
                    independent: limit.is_independent(),
                    worst: best.map(|(b, _)| b),
                    at_gridpoints: acc[0],
                    between_gridpoints: acc[1],
                    samples: acc[2],
                });
            }
        }
        let tol = settings.tolerance;
        let boundary = match self.ends {
            [Some(start), Some(end)] => {
                let ok = start.deviation <= tol && end.deviation <= tol;
                Some(BoundaryReport { start, end, ok })
            }
            _ => None,
        };
        if let Some(reason) = self.ends_skipped {
            skipped.push(Skipped {
                constraint: "boundary_speed".into(),
                reason: reason.into(),
            });
        }
        let ends_ok = boundary.as_ref().is_none_or(|b| b.ok);
        let trajectory = source == CheckSource::Trajectory;
        let at = trajectory.then_some(classes[0]);
        CheckReport {
            ok: overall.max_violation.max() <= tol && ends_ok,
            // What the planners impose: joint ranges are the path's, not the planner's.
            ok_at_gridpoints: at.map(|f| f.max_violation.max_planned() <= tol && ends_ok),
            tolerance: tol,
            max_violation: overall.max_violation,
            max_utilization: overall.max_utilization,
            at_gridpoints: at,
            between_gridpoints: (trajectory && used[1]).then_some(classes[1]),
            worst,
            source,
            parameterization,
            derivatives,
            evaluated,
            checked: limits
                .kinds()
                .into_iter()
                .filter(|k| {
                    limits
                        .entries
                        .iter()
                        .enumerate()
                        .any(|(e, l)| l.kind() == *k && !self.skip_rows[e])
                })
                .collect(),
            skipped,
            boundary,
            limits: rows,
        }
    }
}

/// Checks a trajectory against `limits` at its gridpoints and between them (see the module
/// docs). Errors: mismatched joint counts, a bad `dt`, a model that cannot evaluate a state.
pub fn check_trajectory(
    traj: &Trajectory,
    limits: &Limits,
    settings: &CheckSettings,
) -> Result<CheckReport> {
    Ok(run_check(traj, limits, settings, false)?.0)
}

/// [`check_trajectory`], and every limit row exceeded in each stage with its worst violation
/// (what certified planning repairs). Violations at or below the tolerance are listed too.
pub fn check_trajectory_by_stage(
    traj: &Trajectory,
    limits: &Limits,
    settings: &CheckSettings,
) -> Result<(CheckReport, Vec<StageExcess>)> {
    run_check(traj, limits, settings, true)
}

fn run_check(
    traj: &Trajectory,
    limits: &Limits,
    settings: &CheckSettings,
    by_stage: bool,
) -> Result<(CheckReport, Vec<StageExcess>)> {
    check_settings(settings)?;
    if limits.dof() != traj.dof() {
        return Err(ToppError::Dimension {
            what: "limits: joints".into(),
            expected: traj.dof(),
            got: limits.dof(),
        });
    }
    let mut engine = Engine::new(limits);
    if by_stage {
        engine.collect_by_stage();
    }
    let mut st = traj.new_state_without_torques();
    let times = traj.gridpoint_times();
    let n = traj.stages();
    let mut evaluated = Evaluated::default();
    macro_rules! point {
        ($st:expr) => {
            Point {
                t: $st.t,
                s: Some($st.s),
                sdot: Some($st.sdot),
                sddot: Some($st.sddot),
                q: &$st.q,
                qdot: &$st.qdot,
                qddot: &$st.qddot,
                dq: Some(&$st.dq),
                ddq: Some(&$st.ddq),
            }
        };
    }
    for (i, &ti) in times.iter().enumerate() {
        if i < n {
            engine.set_stage(i);
            traj.eval_in_stage(i, ti, &mut st)?;
            if i == 0 {
                engine.visit_end(0, &point!(st));
            }
            engine.visit(&point!(st), |_| Some(Class::Gridpoint))?;
            evaluated.gridpoint_states += 1;
        }
        if i > 0 {
            engine.set_stage(i - 1);
            traj.eval_in_stage(i - 1, ti, &mut st)?;
            if i == n {
                engine.visit_end(1, &point!(st));
            }
            engine.visit(&point!(st), |l| {
                Some(if l.imposed_at_stage_end() {
                    Class::Gridpoint
                } else {
                    Class::Between
                })
            })?;
            evaluated.gridpoint_states += 1;
        }
    }
    let duration = traj.duration();
    let samples = match settings.dt {
        Some(dt) => uniform_times(duration, dt, "check.dt")?,
        None => {
            let count = settings
                .min_samples
                .max(settings.samples_per_stage.saturating_mul(n))
                .clamp(2, crate::trajectory::MAX_SAMPLES);
            (0..count)
                .map(|k| duration * k as Real / (count - 1) as Real)
                .collect()
        }
    };
    let knot_tol = 1e-12 * duration.max(1.0);
    let mut hint = 0usize;
    for &t in &samples {
        while hint + 1 < times.len() && times[hint + 1] < t - knot_tol {
            hint += 1;
        }
        let near = times[hint..times.len().min(hint + 2)]
            .iter()
            .any(|&tk| (tk - t).abs() <= knot_tol);
        if near {
            continue;
        }
        engine.set_stage(hint.min(n.saturating_sub(1)));
        traj.eval(t, &mut st)?;
        engine.visit(&point!(st), |_| Some(Class::Between))?;
        evaluated.between_samples += 1;
    }
    let excess = engine.stage_excess();
    let report = engine.report(
        settings,
        CheckSource::Trajectory,
        Some(traj.parameterization()),
        Derivatives {
            qdot: Derivative::Trajectory,
            qddot: Derivative::Trajectory,
        },
        evaluated,
    );
    Ok((report, excess))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utilization_of_symmetric_and_one_sided_limits() {
        assert!((utilization(1.5, -2.0, 2.0, -2.0, 2.0) - 0.75).abs() < 1e-15);
        assert!((utilization(-2.2, -2.0, 2.0, -2.0, 2.0) - 1.1).abs() < 1e-15);
        assert!((utilization(3.0, -1.0, 2.0, -1.0, 2.0) - 1.5).abs() < 1e-15);
        assert!((utilization(-1.5, -1.0, 2.0, -1.0, 2.0) - 1.5).abs() < 1e-15);
        assert_eq!(
            utilization(5.0, Real::NEG_INFINITY, Real::INFINITY, 0.0, 0.0),
            0.0
        );
        // Zero bound: scaled by the other side.
        assert!((utilization(0.5, -2.0, 0.0, -2.0, 0.0) - 1.25).abs() < 1e-15);
        // A speed-dependent bound scaled by the static one.
        assert!((utilization(0.6, -0.5, 0.5, -10.0, 10.0) - 1.01).abs() < 1e-15);
    }
}
