//! The two passes of reachability analysis (TOPP-RA), written once for every system: what a
//! stage's sets are is the [`ReachStages`] implementation's business (single-arm rows as a
//! 2-variable LP over `(u, x)` in [`super::ra`]; cooperating arms as an LP over `(u, x, z)` with
//! the grasp forces `z` as extra variables, or a root search for load shares, in tandem-coop).
//!
//! * **Backward pass.** `K_N = {sd_end^2}`; `K_i` = the `x_i` from which some admissible `u_i`
//!   reaches `x_(i+1) = x_i + 2 Delta_i u_i` in `K_(i+1)` ([`ReachStages::controllable`]).
//! * **Forward pass.** From `x_0 = sd_start^2`, the largest admissible `u_i` keeping `x_(i+1)` in
//!   `K_(i+1)` ([`ReachStages::greedy`]), with a step back by rounding where the exact vertex
//!   is missed ([`ReachStages::back_off`]) and a repair of stages stuck at rest
//!   ([`ReachStages::repair`]).
//! * **Switching points** from the binding pattern ([`switch_points`]).
//! * **A profile fitted to the stages** ([`fit_to_stages`]): gridpoint values made elsewhere
//!   (samples of a phase-plane curve) lowered until every stage holds its limits with the
//!   constant `u` a trajectory follows.

use crate::Real;
use crate::error::Result;
use crate::grid::Grid;
use crate::profile::{Binding, Infeasibility, Method, Profile, SwitchKind, SwitchPoint};
use crate::rows::RowId;

/// What gives the largest admissible `u` of a stage in the forward pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StageBound {
    /// A limit (second-order row).
    Row(RowId),
    /// The next controllable set `K_(i+1)`.
    Next,
    /// Nothing (no limit bounds `u`; the pass takes `u = 0`).
    Free,
}

/// A stage's answer: the value, or the limit found violated (`None`: unknown).
pub type StageAnswer<T> = std::result::Result<T, Option<RowId>>;

/// The stages of a discretized problem as reachability reads them. Gridpoints `0..=N` of
/// [`ReachStages::grid`]; `x = sdot^2` (1/s^2 for a path parameter without unit), `u = sddot`.
pub trait ReachStages {
    /// The grid (N stages).
    fn grid(&self) -> &Grid;

    /// The first-order bounds of `x` at gridpoint `i`: `(x_lo, x_hi, the limit giving x_hi)`.
    fn x_range(&self, i: usize) -> (Real, Real, Option<RowId>);

    /// `K_i` from `K_(i+1) = next` (`[lo, hi]` of `x`), or the limit that empties it.
    ///
    /// # Errors
    /// A numerical failure or an unbounded stage.
    fn controllable(&mut self, i: usize, next: [Real; 2]) -> Result<StageAnswer<[Real; 2]>>;

    /// The largest admissible `u_i` at `x_i = x` with `x + 2 Delta_i u_i` in `next`, and what
    /// bounds it; the limit in the way when no `u` is admissible.
    ///
    /// # Errors
    /// A numerical failure.
    fn greedy(
        &mut self,
        i: usize,
        x: Real,
        next: [Real; 2],
    ) -> Result<StageAnswer<(Real, StageBound)>>;

    /// After [`ReachStages::greedy`] failed at `x`: a slightly lower `x_i` (by rounding, not
    /// a real infeasibility) from which it succeeds, if there is one.
    ///
    /// # Errors
    /// A numerical failure.
    fn back_off(&mut self, i: usize, x: Real, next: [Real; 2]) -> Result<Option<Real>>;

    /// Re-plans the gridpoint speeds before `j1` so that the profile keeps moving through
    /// `j1` where the greedy pass stopped at rest for a whole stage (infinite time). Returns the
    /// first changed stage. The default does nothing.
    fn repair(
        &mut self,
        _k: &[Option<[Real; 2]>],
        _x: &mut [Real],
        _j1: usize,
        _stop_tol: Real,
    ) -> Option<usize> {
        None
    }

    /// The kind of the switching point at gridpoint `i` where a maximum-acceleration arc bound
    /// by limit `id` starts after a deceleration arc. The default is a tangent point.
    fn rejoin_kind(&self, _i: usize, _id: RowId) -> SwitchKind {
        SwitchKind::Tangent
    }

    /// A readable name of a limit (`"joint_torque[panda_joint2]"`).
    fn limit_name(&self, id: RowId) -> String;
}

/// The passes' answer.
#[derive(Clone, Debug)]
pub struct Reach {
    /// The profile (method RA), or where and why there is none.
    pub outcome: std::result::Result<Profile, Infeasibility>,
    /// `K_i` (length N + 1; `None` below a stage where the backward pass stopped).
    pub controllable_sets: Vec<Option<[Real; 2]>>,
}

/// Runs both passes over `stages` between the path speeds `sd_start` and `sd_end` (1/s).
///
/// # Errors
/// What the stages report (numerical failures, unbounded stages).
pub fn reach<S: ReachStages>(stages: &mut S, sd_start: Real, sd_end: Real) -> Result<Reach> {
    let n = stages.grid().stages();
    let s_at = |st: &S, i: usize| st.grid().points()[i];
    let mut k: Vec<Option<[Real; 2]>> = vec![None; n + 1];
    let fail = |st: &S, k: Vec<Option<[Real; 2]>>, i: usize, id: Option<RowId>, message: String| {
        Ok(Reach {
            outcome: Err(Infeasibility {
                s: s_at(st, i),
                gridpoint: Some(i),
                constraint: id.map(|id| st.limit_name(id)),
                message,
                cause: None,
            }),
            controllable_sets: k,
        })
    };
    let x_end = sd_end * sd_end;
    let (lo_n, hi_n, hi_row_n) = stages.x_range(n);
    let tol_n = 1e-9 * hi_n.abs().max(1.0);
    if x_end > hi_n + tol_n || x_end < lo_n - tol_n {
        let message = format!(
            "the end speed sd_end = {sd_end} exceeds what the limits allow at the end of the path (sdot <= {:.6})",
            hi_n.max(0.0).sqrt()
        );
        return fail(stages, k, n, hi_row_n, message);
    }
    k[n] = Some([x_end, x_end]);
    for i in (0..n).rev() {
        let next = k[i + 1].unwrap_or([x_end, x_end]);
        match stages.controllable(i, next)? {
            Ok(set) => k[i] = Some(set),
            Err(culprit) => {
                let message = format!(
                    "no path speed at s = {:.6} (gridpoint {i}) can be brought to the end within the limits{}",
                    s_at(stages, i),
                    culprit
                        .map(|id| format!("; binding: {}", stages.limit_name(id)))
                        .unwrap_or_default()
                );
                return fail(stages, k, i, culprit, message);
            }
        }
    }
    let k0 = k[0].unwrap_or([0.0, 0.0]);
    let x0 = sd_start * sd_start;
    let tol0 = 1e-9 * k0[1].abs().max(1.0);
    if x0 > k0[1] + tol0 || x0 < k0[0] - tol0 {
        let message = format!(
            "the start speed sd_start = {sd_start} is outside the controllable range [{:.6}, {:.6}] of path speeds at s = {}",
            k0[0].max(0.0).sqrt(),
            k0[1].max(0.0).sqrt(),
            s_at(stages, 0)
        );
        return fail(stages, k, 0, None, message);
    }
    let mut x = vec![0.0; n + 1];
    let mut binding = Vec::with_capacity(n);
    x[0] = x0.clamp(k0[0], k0[1]);
    let k_max = k.iter().flatten().fold(0.0, |m: Real, s| m.max(s[1]));
    let stop_tol = 1e-12 * k_max.max(1e-300);
    for i in 0..n {
        let next = k[i + 1].unwrap_or([x_end, x_end]);
        let mut attempt = stages.greedy(i, x[i], next)?;
        if attempt.is_err()
            && let Some(backed) = stages.back_off(i, x[i], next)?
        {
            // x_i sits above the exact vertex by the LP's tolerance, where the admissible u
            // interval is a sliver: step down to the vertex itself (as toppra backs off).
            x[i] = backed;
            attempt = stages.greedy(i, x[i], next)?;
        }
        let (ui, bound) = match attempt {
            Ok(v) => v,
            Err(culprit) => {
                let message = format!(
                    "numerical failure in the forward pass at gridpoint {i} (s = {:.6}): the controllable set was not reachable",
                    s_at(stages, i)
                );
                return fail(stages, k, i, culprit, message);
            }
        };
        let delta = stages.grid().delta(i);
        x[i + 1] = (x[i] + 2.0 * delta * ui).clamp(next[0].max(0.0), next[1]);
        if x[i] <= stop_tol && x[i + 1] <= stop_tol && k_hi(&k, i).max(k_hi(&k, i + 1)) > stop_tol {
            // The greedy pass is stuck at rest for a whole stage (infinite time) although slower
            // earlier speeds would keep it moving: re-plan a window of stages before it.
            if let Some(j0) = stages.repair(&k, &mut x, i + 1, stop_tol) {
                for b in binding.iter_mut().skip(j0) {
                    *b = Binding::Controllability;
                }
            }
        }
        binding.push(binding_of(stages, i, bound, next));
    }
    let profile = profile_of(stages, &k, x, binding);
    Ok(Reach {
        outcome: Ok(profile),
        controllable_sets: k,
    })
}

/// What binds on stage `i` when the forward pass's `u_i` is bounded by `bound`, with `next` =
/// `K_(i+1)`: a limit's row, the velocity limit that `K_(i+1)`'s top is, the controllable set,
/// or nothing.
pub(crate) fn binding_of<S: ReachStages + ?Sized>(
    stages: &S,
    i: usize,
    bound: StageBound,
    next: [Real; 2],
) -> Binding {
    match bound {
        StageBound::Row(id) => Binding::Row { id },
        StageBound::Next => {
            let (_, x_hi, x_hi_row) = stages.x_range(i + 1);
            let at_velocity =
                x_hi_row.filter(|_| (next[1] - x_hi).abs() <= 1e-9 * x_hi.abs().max(1e-12));
            match at_velocity {
                Some(id) => Binding::Velocity { id },
                None => Binding::Controllability,
            }
        }
        StageBound::Free => Binding::None,
    }
}

/// The RA profile through the gridpoint values `x` (length N + 1) with the stages' `binding`
/// (length N) and the controllable sets `k`: `u` from `x`, so that `x_(i+1) = x_i + 2 Delta_i
/// u_i` holds exactly, and the switching points of the binding pattern.
pub(crate) fn profile_of<S: ReachStages + ?Sized>(
    stages: &S,
    k: &[Option<[Real; 2]>],
    x: Vec<Real>,
    binding: Vec<Binding>,
) -> Profile {
    let grid = stages.grid();
    let u: Vec<Real> = (0..grid.stages())
        .map(|i| (x[i + 1] - x[i]) / (2.0 * grid.delta(i)))
        .collect();
    let switch_points = switch_points(grid.points(), &binding, &|i, id| stages.rejoin_kind(i, id));
    Profile {
        method: Method::Ra,
        grid: grid.points().to_vec(),
        x,
        u,
        switch_points,
        binding,
        controllable_sets: k
            .iter()
            .map(|s| s.unwrap_or([Real::NAN, Real::NAN]))
            .collect(),
    }
}

/// The upper end of `K_i` (0 when unknown).
pub(crate) fn k_hi(k: &[Option<[Real; 2]>], i: usize) -> Real {
    k.get(i).copied().flatten().map_or(0.0, |s| s[1])
}

/// Switching points of a grid profile (gridpoints `grid`, length N + 1) from its binding
/// pattern (length N): where a maximum-acceleration arc (a limit binds, or none) gives way to
/// the controllable boundary (deceleration; a velocity-limit arc when that boundary is a
/// first-order limit) and back; `rejoin(i, id)` classifies the point where an arc bound by limit
/// `id` starts at gridpoint `i`. A deceleration arc of a single stage is the profile touching
/// the limit curve (one point, not two), and clusters within three stages (a profile grazing a
/// limit curve) count once.
pub fn switch_points(
    grid: &[Real],
    binding: &[Binding],
    rejoin: &dyn Fn(usize, RowId) -> SwitchKind,
) -> Vec<SwitchPoint> {
    let accel = |b: &Binding| matches!(b, Binding::Row { .. } | Binding::None);
    let mut out: Vec<SwitchPoint> = Vec::new();
    for i in 1..binding.len() {
        let (prev, cur) = (&binding[i - 1], &binding[i]);
        let s = grid[i];
        if accel(prev) && !accel(cur) {
            let kind = if matches!(cur, Binding::Velocity { .. }) {
                SwitchKind::VelocityLimit
            } else {
                SwitchKind::AccelToDecel
            };
            out.push(SwitchPoint { s, kind });
        } else if !accel(prev) && accel(cur) {
            let kind = match cur {
                Binding::Row { id } => rejoin(i, *id),
                _ => SwitchKind::Tangent,
            };
            if let Some(last) = out.last()
                && last.kind == SwitchKind::AccelToDecel
                && (s - last.s) <= (grid[i] - grid[i - 1]) * (1.0 + 1e-9)
            {
                out.pop();
                out.push(SwitchPoint {
                    s: grid[i - 1],
                    kind,
                });
                continue;
            }
            out.push(SwitchPoint { s, kind });
        }
    }
    merge_touches(out, grid)
}

/// Where the profile grazes the limit curve, the discrete binding pattern alternates for a few
/// stages; a cluster (points within three mean stages of each other, none of them a
/// velocity-limit arc) is one switching point of the most specific kind.
fn merge_touches(points: Vec<SwitchPoint>, grid: &[Real]) -> Vec<SwitchPoint> {
    let mut out: Vec<SwitchPoint> = Vec::with_capacity(points.len());
    let stages = grid.len().saturating_sub(1).max(1);
    let (a, b) = (grid[0], grid[grid.len() - 1]);
    let window = 3.0 * (b - a) / stages as Real * (1.0 + 1e-9);
    for p in points {
        if let Some(last) = out.last_mut()
            && p.kind != SwitchKind::VelocityLimit
            && last.kind != SwitchKind::VelocityLimit
            && p.s - last.s <= window
        {
            if last.kind == SwitchKind::AccelToDecel {
                last.kind = p.kind;
            }
            continue;
        }
        out.push(p);
    }
    out
}

/// Relative tolerance of a stage's end in [`fit_to_stages`] (the checker reports violations
/// above 1e-6 of a limit).
const FIT_TOLERANCE: Real = 1e-10;
/// Most backward + forward sweep pairs of [`fit_to_stages`].
const FIT_SWEEPS: usize = 64;

/// What [`fit_to_stages`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FitStats {
    /// Gridpoint values lowered (counted once per change).
    pub lowered: usize,
    /// Stages still not admissible after the sweeps (0 unless a boundary value is in the way).
    pub unresolved: usize,
}

/// Lowers the gridpoint values `x` (length N + 1; never raised, the ends never changed) until
/// every stage of `stages` is admissible with the constant `u_i = (x_(i+1) - x_i) / (2
/// Delta_i)` that a trajectory through them follows, as in RA's profiles. A backward sweep
/// lowers a start that cannot brake to its stage's end to the top of the stage's set
/// ([`ReachStages::controllable`] of `[x_lo, x_(i+1)]`); a forward sweep lowers an end that
/// its start cannot reach to the end of the largest admissible `u` ([`ReachStages::greedy`]).
/// The sweeps repeat until nothing changes. Exact when each stage's admissible `x` form one
/// interval, the planners' common assumption. Samples of a feasible phase-plane curve move by
/// the order of the stage length.
///
/// # Errors
/// What the stages report (a numerical failure).
pub fn fit_to_stages<S: ReachStages>(stages: &mut S, x: &mut [Real]) -> Result<FitStats> {
    let n = stages.grid().stages();
    let mut stats = FitStats::default();
    if x.len() != n + 1 {
        return Err(crate::error::ToppError::Dimension {
            what: "fit_to_stages: gridpoint values".into(),
            expected: n + 1,
            got: x.len(),
        });
    }
    let above = |v: Real, top: Real| v > top + FIT_TOLERANCE * top.abs().max(1e-12);
    for _ in 0..FIT_SWEEPS {
        let mut changed = false;
        stats.unresolved = 0;
        for i in (0..n).rev() {
            let next = [stages.x_range(i + 1).0, x[i + 1]];
            match stages.controllable(i, next)? {
                Ok([_, top]) if above(x[i], top) => {
                    if i == 0 {
                        stats.unresolved += 1;
                    } else {
                        x[i] = top.max(0.0);
                        stats.lowered += 1;
                        changed = true;
                    }
                }
                Ok(_) => {}
                Err(_) => stats.unresolved += 1,
            }
        }
        for i in 0..n {
            let next = [stages.x_range(i + 1).0, x[i + 1]];
            let delta = stages.grid().delta(i);
            match stages.greedy(i, x[i], next)? {
                Ok((u, _)) => {
                    let end = (x[i] + 2.0 * delta * u).max(0.0);
                    if above(x[i + 1], end) {
                        if i + 1 == n {
                            stats.unresolved += 1;
                        } else {
                            x[i + 1] = end;
                            stats.lowered += 1;
                            changed = true;
                        }
                    }
                }
                Err(_) => stats.unresolved += 1,
            }
        }
        if !changed {
            break;
        }
    }
    Ok(stats)
}
