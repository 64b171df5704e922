//! The report as a few lines of text for a terminal.

use super::report::{CheckReport, CheckSource, Derivative};

impl CheckReport {
    /// A few lines for a terminal: the verdict, then per kind the worst utilization and, when
    /// exceeded, by how much, where and at which joint.
    pub fn summary(&self) -> String {
        let verdict = if self.ok {
            "OK".to_string()
        } else if self.ok_at_gridpoints == Some(true) {
            "OK at the gridpoints, exceeded between them".to_string()
        } else {
            "LIMITS EXCEEDED".to_string()
        };
        let what = match (self.source, self.parameterization) {
            (CheckSource::Trajectory, Some(p)) => format!(
                "trajectory ({}), {} gridpoint states + {} samples",
                p.name().replace('_', " "),
                self.evaluated.gridpoint_states,
                self.evaluated.between_samples
            ),
            _ => format!(
                "{} samples (qdot {}, qddot {})",
                self.evaluated.samples,
                derivative_text(self.derivatives.qdot),
                derivative_text(self.derivatives.qddot)
            ),
        };
        let mut out = format!(
            "limit check of {what}, tolerance {:.0e}: {verdict}\n",
            self.tolerance
        );
        for kind in &self.checked {
            let util = self.max_utilization.get(*kind);
            let viol = self.max_violation.get(*kind);
            out.push_str(&format!(
                "  {:<16} max {:>8.3} % of the limit",
                kind.name(),
                100.0 * util
            ));
            if viol > self.tolerance
                && let Some(l) = self.worst_of(*kind)
                && let Some(e) = l.worst
            {
                let location = match (l.at_gridpoints, l.between_gridpoints) {
                    (Some(g), _) if g.utilization >= e.utilization => " at a gridpoint",
                    (_, Some(_)) => " between gridpoints",
                    _ => "",
                };
                let s = e.s.map(|s| format!(", s = {s:.6}")).unwrap_or_default();
                out.push_str(&format!(
                    ", exceeded by {:.4} %{location} ({}[{}] at t = {:.4} s{s})",
                    100.0 * viol,
                    l.constraint,
                    l.label,
                    e.t
                ));
            }
            out.push('\n');
        }
        if let Some(b) = &self.boundary {
            out.push_str(&format!(
                "  {:<16} start and end speeds off the boundary's by {:.1e} and {:.1e} of the speed limit",
                "boundary_speed", b.start.deviation, b.end.deviation
            ));
            for e in [&b.start, &b.end] {
                if e.deviation > self.tolerance {
                    out.push_str(&format!(
                        "; {} moves at {:.6} instead of {:.6} at t = {:.4} s",
                        e.label, e.value, e.expected, e.t
                    ));
                }
            }
            out.push('\n');
        }
        for s in &self.skipped {
            out.push_str(&format!("  not checked: {} ({})\n", s.constraint, s.reason));
        }
        out
    }
}

fn derivative_text(d: Derivative) -> &'static str {
    match d {
        Derivative::Trajectory => "exact",
        Derivative::Given => "given",
        Derivative::CentralDifferencesOfQ => "by central differences of q",
        Derivative::CentralDifferencesOfQdot => "by central differences of qdot",
        Derivative::SecondDifferencesOfQ => "by second differences of q",
    }
}
