//! The switching points of the forward pass's profile: where its arcs change, merged when
//! close, and classified (tangent, discontinuous, singular, velocity limit).

use super::ArcKind;
use super::finegrid::FineGrid;
use crate::Real;
use crate::profile::{SwitchKind, SwitchPoint};
use crate::rows::RowId;

/// Switching points from the arcs of the forward pass (see [`ArcKind`]); points closer than
/// [`MERGE_STEPS`] integration steps are merged, keeping the most specific kind.
pub(super) fn switch_points(
    fg: &FineGrid,
    arcs: &[ArcKind],
    lo_rows: &[Option<RowId>],
    hi_rows: &[Option<RowId>],
    sign_changes: &[(usize, RowId)],
    mvc: &[Real],
) -> Vec<SwitchPoint> {
    let m = arcs.len();
    let mut found: Vec<(usize, SwitchKind)> = Vec::new();
    for k in 1..m {
        let kind = match change_at(arcs, k) {
            Change::None => continue,
            Change::Kind(kind) => kind,
            Change::OnCurve => classify(fg, k, lo_rows, hi_rows, sign_changes, mvc),
        };
        found.push((k, kind));
    }
    let rank = |k: SwitchKind| match k {
        SwitchKind::Discontinuous => 4,
        SwitchKind::Singular => 3,
        SwitchKind::VelocityLimit => 2,
        SwitchKind::Tangent => 1,
        SwitchKind::AccelToDecel => 0,
    };
    let mut merged: Vec<(usize, SwitchKind)> = Vec::new();
    for (k, kind) in found {
        if let Some(last) = merged.last_mut()
            && k - last.0 <= MERGE_STEPS
        {
            if rank(kind) >= rank(last.1) {
                *last = (k, kind);
            }
            continue;
        }
        merged.push((k, kind));
    }
    merged
        .into_iter()
        .map(|(k, kind)| SwitchPoint { s: fg.s[k], kind })
        .collect()
}

/// What the arcs do at integration point `k` (`1 <= k < arcs.len()`).
enum Change {
    /// They do not change (or change into or from the end).
    None,
    /// They change, and the arcs tell the kind.
    Kind(SwitchKind),
    /// They change on the maximum velocity curve: [`classify`] tells the kind.
    OnCurve,
}

fn change_at(arcs: &[ArcKind], k: usize) -> Change {
    let (prev, cur) = (arcs[k - 1], arcs[k]);
    if prev == cur || cur == ArcKind::End || prev == ArcKind::End {
        return Change::None;
    }
    match (prev, cur) {
        (ArcKind::VelocityLimit, _) | (_, ArcKind::VelocityLimit) => {
            Change::Kind(SwitchKind::VelocityLimit)
        }
        (ArcKind::Accel, ArcKind::Decel) => Change::Kind(SwitchKind::AccelToDecel),
        (ArcKind::Corner, _) | (_, ArcKind::Corner) => Change::Kind(SwitchKind::Discontinuous),
        _ => Change::OnCurve,
    }
}

/// The integration points whose maximum velocity curve [`switch_points`] reads (sorted, each
/// once).
pub(super) fn mvc_reads(fg: &FineGrid, arcs: &[ArcKind]) -> Vec<usize> {
    let m = arcs.len();
    let mut out: Vec<usize> = Vec::new();
    for k in 1..m {
        if !matches!(change_at(arcs, k), Change::OnCurve) {
            continue;
        }
        let (j0, j1) = window(k, m);
        if (j0..=j1).any(|j| fg.breakpoint[j] || fg.corner[j]) {
            continue;
        }
        let from = out.last().map_or(j0, |&last| j0.max(last + 1));
        out.extend(from..=j1);
    }
    out
}

/// The integration points around `k` that [`classify`] looks at.
fn window(k: usize, m: usize) -> (usize, usize) {
    (
        k.saturating_sub(CLASSIFY_STEPS),
        (k + CLASSIFY_STEPS).min(m),
    )
}

/// Switching points closer than this many integration steps are one.
const MERGE_STEPS: usize = 2;

/// Half-width (integration steps) of the neighbourhood in which a switching point looks for a
/// breakpoint, a jump of the maximum velocity curve or a sign change of a binding row's `a`.
const CLASSIFY_STEPS: usize = 3;

/// The kind of a switching point where the profile leaves (or joins) the maximum velocity
/// curve at integration point `k`.
fn classify(
    fg: &FineGrid,
    k: usize,
    lo_rows: &[Option<RowId>],
    hi_rows: &[Option<RowId>],
    sign_changes: &[(usize, RowId)],
    mvc: &[Real],
) -> SwitchKind {
    let (j0, j1) = window(k, fg.steps());
    if (j0..=j1).any(|j| fg.breakpoint[j] || fg.corner[j]) {
        return SwitchKind::Discontinuous;
    }
    let rows: Vec<RowId> = [lo_rows[k - 1], hi_rows[k - 1], lo_rows[k], hi_rows[k]]
        .into_iter()
        .flatten()
        .collect();
    if sign_changes
        .iter()
        .any(|(j, id)| *j >= j0 && *j <= j1 && rows.contains(id))
    {
        return SwitchKind::Singular;
    }
    let jump = (j0..j1).any(|j| {
        let (a, b) = (mvc[j], mvc[j + 1]);
        a.is_finite() && b.is_finite() && (a - b).abs() > 0.05 * a.abs().max(b.abs())
    });
    if jump {
        SwitchKind::Discontinuous
    } else {
        SwitchKind::Tangent
    }
}
