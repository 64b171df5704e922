//! External samples: times and joint positions (optionally velocities, accelerations and the
//! path state) from a CSV or a sampled trajectory, validated and checked sample by sample.

use super::differences::{central_differences, second_differences};
use super::engine::{Class, Engine, Point};
use super::limits::{Limit, Limits};
use super::report::{CheckReport, CheckSource, Derivative, Derivatives, Evaluated};
use super::settings::{CheckSettings, check_settings};
use crate::Real;
use crate::error::{Result, ToppError};
use crate::trajectory::TrajectorySamples;

/// Samples made elsewhere: times and joint positions, optionally velocities, accelerations
/// and the path state. Per-joint vectors are row-major (`k * dof + j`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExternalSamples {
    /// Times (s), strictly increasing.
    pub t: Vec<Real>,
    /// Joint positions (rad or m), `len * dof`.
    pub q: Vec<Real>,
    /// Joint velocities (rad/s or m/s), `len * dof`; `None`: finite differences of `q`.
    pub qdot: Option<Vec<Real>>,
    /// Joint accelerations, `len * dof`; `None`: finite differences.
    pub qddot: Option<Vec<Real>>,
    /// Path parameter per sample (needed for canonical constraints).
    pub s: Option<Vec<Real>>,
    /// Path speed per sample.
    pub sdot: Option<Vec<Real>>,
    /// Path acceleration per sample.
    pub sddot: Option<Vec<Real>>,
}

impl ExternalSamples {
    /// Times and positions only.
    pub fn new(t: Vec<Real>, q: Vec<Real>) -> Self {
        Self {
            t,
            q,
            ..Self::default()
        }
    }

    /// Everything from a sampled trajectory.
    pub fn from_trajectory_samples(s: &TrajectorySamples) -> Self {
        Self {
            t: s.t.clone(),
            q: s.q.clone(),
            qdot: Some(s.qdot.clone()),
            qddot: Some(s.qddot.clone()),
            s: Some(s.s.clone()),
            sdot: Some(s.sdot.clone()),
            sddot: Some(s.sddot.clone()),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Reads the CSV the CLI writes (`trajectory.csv`, see
    /// [`TrajectorySamples::write_csv`]) or any CSV with a header line naming the columns:
    /// `t` and `q_<joint>` for every joint are required; `qdot_<joint>` and `qddot_<joint>`
    /// are optional (for all joints or none); `s`, `sdot`, `sddot` optional; other columns are
    /// ignored. Blank lines and lines starting with `#` are skipped. `source` names the input
    /// in errors (`<source>:<line>`).
    pub fn from_csv(text: &str, source: &str, joint_names: &[String]) -> Result<Self> {
        // `message` continues "line N": ": what is wrong" or ", column 'c': what is wrong".
        let err = |line: usize, message: String| ToppError::File {
            location: source.to_string(),
            message: format!("line {line}{message}"),
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((hline, header)) = lines.next() else {
            return Err(err(1, ": no header line".into()));
        };
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        for (i, a) in names.iter().enumerate() {
            if names[..i].contains(a) {
                return Err(err(hline, format!(": column '{a}' appears twice")));
            }
        }
        let col = |name: &str| names.iter().position(|n| *n == name);
        let Some(t_col) = col("t") else {
            return Err(err(hline, ": no column 't' (time, s)".into()));
        };
        let group = |prefix: &str, required: bool| -> Result<Option<Vec<usize>>> {
            let found: Vec<Option<usize>> = joint_names
                .iter()
                .map(|j| col(&format!("{prefix}_{j}")))
                .collect();
            if found.iter().all(Option::is_some) {
                return Ok(Some(found.into_iter().flatten().collect()));
            }
            let missing: Vec<String> = joint_names
                .iter()
                .zip(&found)
                .filter(|(_, f)| f.is_none())
                .map(|(j, _)| format!("{prefix}_{j}"))
                .collect();
            if required {
                return Err(err(
                    hline,
                    format!(
                        ": no column '{}': the joints are {} (columns {prefix}_<joint>)",
                        missing[0],
                        joint_names.join(", ")
                    ),
                ));
            }
            if found.iter().any(Option::is_some) {
                return Err(err(
                    hline,
                    format!(
                        ": missing column(s) {} ({} needs one column per joint)",
                        missing.join(", "),
                        prefix
                    ),
                ));
            }
            Ok(None)
        };
        let q_cols = group("q", true)?.unwrap_or_default();
        let qd_cols = group("qdot", false)?;
        let qdd_cols = group("qddot", false)?;
        let (s_col, sd_col, sdd_col) = (col("s"), col("sdot"), col("sddot"));
        let mut out = ExternalSamples {
            qdot: qd_cols.as_ref().map(|_| Vec::new()),
            qddot: qdd_cols.as_ref().map(|_| Vec::new()),
            s: s_col.map(|_| Vec::new()),
            sdot: sd_col.map(|_| Vec::new()),
            sddot: sdd_col.map(|_| Vec::new()),
            ..ExternalSamples::default()
        };
        for (ln, line) in lines {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != names.len() {
                return Err(err(
                    ln,
                    format!(": {} fields, the header has {}", fields.len(), names.len()),
                ));
            }
            let num = |c: usize| -> Result<Real> {
                let what = match fields[c].parse::<Real>() {
                    Ok(v) if v.is_finite() => return Ok(v),
                    Ok(_) => "a finite number",
                    Err(_) => "a number",
                };
                Err(err(
                    ln,
                    format!(", column '{}': '{}' is not {what}", names[c], fields[c]),
                ))
            };
            let t = num(t_col)?;
            if let Some(&prev) = out.t.last()
                && t <= prev
            {
                return Err(err(
                    ln,
                    format!(": t = {t} does not increase (previous {prev})"),
                ));
            }
            out.t.push(t);
            for &c in &q_cols {
                out.q.push(num(c)?);
            }
            if let (Some(cols), Some(v)) = (&qd_cols, out.qdot.as_mut()) {
                for &c in cols {
                    v.push(num(c)?);
                }
            }
            if let (Some(cols), Some(v)) = (&qdd_cols, out.qddot.as_mut()) {
                for &c in cols {
                    v.push(num(c)?);
                }
            }
            for (c, v) in [
                (s_col, out.s.as_mut()),
                (sd_col, out.sdot.as_mut()),
                (sdd_col, out.sddot.as_mut()),
            ] {
                if let (Some(c), Some(v)) = (c, v) {
                    v.push(num(c)?);
                }
            }
        }
        Ok(out)
    }

    fn validate(&self, dof: usize) -> Result<()> {
        let m = self.t.len();
        if m < 2 {
            return Err(ToppError::Dimension {
                what: "samples.t (at least 2 samples)".into(),
                expected: 2,
                got: m,
            });
        }
        for (k, &t) in self.t.iter().enumerate() {
            if !t.is_finite() {
                return Err(ToppError::BadValue {
                    what: format!("samples.t[{k}]"),
                    value: t,
                    reason: "must be finite".into(),
                });
            }
            if k > 0 && t <= self.t[k - 1] {
                return Err(ToppError::BadValue {
                    what: format!("samples.t[{k}]"),
                    value: t,
                    reason: format!("times must increase (t[{}] = {})", k - 1, self.t[k - 1]),
                });
            }
        }
        let joint_vectors = [
            ("samples.q", Some(&self.q)),
            ("samples.qdot", self.qdot.as_ref()),
            ("samples.qddot", self.qddot.as_ref()),
        ];
        for (what, v) in joint_vectors {
            if let Some(v) = v {
                if v.len() != m * dof {
                    return Err(ToppError::Dimension {
                        what: format!("{what} ({m} samples x {dof} joints)"),
                        expected: m * dof,
                        got: v.len(),
                    });
                }
                if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                    return Err(ToppError::BadValue {
                        what: format!("{what}[sample {}, joint {}]", i / dof, i % dof),
                        value: v[i],
                        reason: "must be finite".into(),
                    });
                }
            }
        }
        let scalars = [
            ("samples.s", self.s.as_ref()),
            ("samples.sdot", self.sdot.as_ref()),
            ("samples.sddot", self.sddot.as_ref()),
        ];
        for (what, v) in scalars {
            if let Some(v) = v {
                if v.len() != m {
                    return Err(ToppError::Dimension {
                        what: what.into(),
                        expected: m,
                        got: v.len(),
                    });
                }
                if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                    return Err(ToppError::BadValue {
                        what: format!("{what}[{i}]"),
                        value: v[i],
                        reason: "must be finite".into(),
                    });
                }
            }
        }
        if (self.qdot.is_none() || self.qddot.is_none()) && m < 3 {
            return Err(ToppError::Dimension {
                what: "samples.t (finite differences need at least 3 samples)".into(),
                expected: 3,
                got: m,
            });
        }
        Ok(())
    }
}

/// Checks external samples against `limits` (what `tandem check` does): every sample, one
/// figure. Missing `qdot` / `qddot` come from finite differences (the report says which).
/// Canonical constraints ([`Limit::Rows`]) are evaluated when the samples carry `s`, `sdot` and
/// `sddot` and the limits have the path; otherwise they are reported as skipped.
///
/// [`Limit::Rows`]: super::Limit::Rows
pub fn check_samples(
    samples: &ExternalSamples,
    limits: &Limits,
    settings: &CheckSettings,
) -> Result<CheckReport> {
    check_settings(settings)?;
    let n = limits.dof();
    samples.validate(n)?;
    let m = samples.len();
    let (qdot_src, qdot_fd);
    let qdot: &[Real] = match &samples.qdot {
        Some(v) => {
            qdot_src = Derivative::Given;
            v
        }
        None => {
            qdot_src = Derivative::CentralDifferencesOfQ;
            qdot_fd = central_differences(&samples.t, &samples.q, n);
            &qdot_fd
        }
    };
    let (qddot_src, qddot_fd);
    let qddot: &[Real] = match (&samples.qddot, &samples.qdot) {
        (Some(v), _) => {
            qddot_src = Derivative::Given;
            v
        }
        (None, Some(v)) => {
            qddot_src = Derivative::CentralDifferencesOfQdot;
            qddot_fd = central_differences(&samples.t, v, n);
            &qddot_fd
        }
        (None, None) => {
            qddot_src = Derivative::SecondDifferencesOfQ;
            qddot_fd = second_differences(&samples.t, &samples.q, n);
            &qddot_fd
        }
    };
    let path = limits.path.as_ref().filter(|_| {
        limits
            .entries
            .iter()
            .any(|l| matches!(l, Limit::Rows { .. }))
    });
    let (mut pq, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut engine = Engine::new(limits);
    for k in 0..m {
        let r = k * n..(k + 1) * n;
        let s = samples.s.as_ref().map(|v| v[k]);
        let have_path = match (path, s) {
            (Some(p), Some(s)) if p.dof() == n => {
                p.eval(s, &mut pq, &mut dq, &mut ddq);
                true
            }
            _ => false,
        };
        let point = Point {
            t: samples.t[k],
            s,
            sdot: samples.sdot.as_ref().map(|v| v[k]),
            sddot: samples.sddot.as_ref().map(|v| v[k]),
            q: &samples.q[r.clone()],
            qdot: &qdot[r.clone()],
            qddot: &qddot[r],
            dq: have_path.then_some(&dq[..]),
            ddq: have_path.then_some(&ddq[..]),
        };
        if qdot_src == Derivative::Given {
            if k == 0 {
                engine.visit_end(0, &point);
            }
            if k + 1 == m {
                engine.visit_end(1, &point);
            }
        }
        engine.visit(&point, |_| Some(Class::Sample))?;
    }
    if qdot_src != Derivative::Given {
        // One-sided differences at the ends are off by about qddot dt / 2: no verdict on
        // rest-to-rest from them.
        engine.skip_ends("it needs the joint speeds (qdot columns) with the samples");
    }
    Ok(engine.report(
        settings,
        CheckSource::Samples,
        None,
        Derivatives {
            qdot: qdot_src,
            qddot: qddot_src,
        },
        Evaluated {
            samples: m,
            ..Evaluated::default()
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_errors_name_line_and_column() {
        let names = vec!["a".to_string(), "b".to_string()];
        let ok = "t,q_a,q_b\n0,1,2\n0.1,1.5,2.5\n";
        let s = ExternalSamples::from_csv(ok, "x.csv", &names).unwrap();
        assert_eq!(s.q, vec![1.0, 2.0, 1.5, 2.5]);
        assert!(s.qdot.is_none());
        let e = ExternalSamples::from_csv("t,q_a\n0,1\n", "x.csv", &names).unwrap_err();
        assert!(e.to_string().contains("q_b"), "{e}");
        let e = ExternalSamples::from_csv("t,q_a,q_b\n0,1,zz\n", "x.csv", &names).unwrap_err();
        assert!(
            e.to_string()
                .contains("x.csv: line 2, column 'q_b': 'zz' is not a number"),
            "{e}"
        );
        let e =
            ExternalSamples::from_csv("t,q_a,q_b\n0,1,2\n0,1,2\n", "x.csv", &names).unwrap_err();
        assert!(
            e.to_string().contains("line 3: t = 0 does not increase"),
            "{e}"
        );
        let e =
            ExternalSamples::from_csv("t,q_a,q_b,qdot_a\n0,1,2,3\n", "x.csv", &names).unwrap_err();
        assert!(e.to_string().contains("qdot_b"), "{e}");
        let e = ExternalSamples::from_csv("t,q_a,q_b\n0,1\n", "x.csv", &names).unwrap_err();
        assert!(e.to_string().contains("2 fields"), "{e}");
    }
}
