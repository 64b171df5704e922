//! Reachability analysis (TOPP-RA) for cooperating arms, two ways:
//!
//! * [`solve_ra_lp`]: free internal forces. Each stage is one small LP over `(u, x, z)` (`z` the
//!   internal-force variables left after eliminating the torques and the object equation):
//!   `max x` and `min x` for the controllable set `K_i` (backward pass) and `max u` at the chosen
//!   `x_i` (forward pass), solved by `tandem-lp`'s dense simplex, each LP warm-started from the
//!   previous stage's.
//! * [`solve_ra_bounds`]: any engine (load shares in particular, whose stage set is not a
//!   polyhedron in `(u, x, F)`: `F_i = alpha_i P(u, x)` is bilinear). The backward pass finds
//!   `max x` of the stage exactly by a safeguarded regula falsi on the stage's feasibility margin
//!   `min((K_hi - x) / (2 Delta) - u_min(x), u_max(x) - (K_lo - x) / (2 Delta))`, the forward pass
//!   takes `min(u_max(x_i), (K_hi - x_i) / (2 Delta))`. Exact under the planners' common
//!   assumption that each stage's feasible `x` form one interval.
//!
//! Both use collocation: the rows of gridpoint `i` hold with the stage's `(u_i, x_i)`.

use crate::Real;
use crate::error::{CoopError, Result};
use crate::grid::CoopGrid;
use crate::oracle::{Bounder, OneBound, PointBounds};
use crate::rows::{LimitId, PointRows};
use crate::system::CoopSystem;
use tandem_lp::{Active, DenseLp, DenseProblem, DenseSettings, DenseStatus};
use tandem_topp::{Binding, Infeasibility, Method, Outcome, Profile, SwitchKind, SwitchPoint};

/// Settings of the reachability planners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RaSettings {
    /// Tolerances of the stage LPs.
    pub lp: DenseSettings,
    /// Relative precision of `max x` in [`solve_ra_bounds`]. Default 1e-12.
    pub root_tolerance: Real,
    /// Largest relative gap between crossed bounds in the forward pass treated as rounding.
    /// Default 1e-7.
    pub recovery_tolerance: Real,
}

impl Default for RaSettings {
    fn default() -> Self {
        Self {
            lp: DenseSettings::default(),
            root_tolerance: 1e-12,
            recovery_tolerance: 1e-7,
        }
    }
}

/// RA's answer: the outcome and the controllable sets (`[NaN, NaN]` where the backward pass
/// did not get).
#[derive(Clone, Debug)]
pub struct RaOutput {
    /// Profile or infeasibility.
    pub outcome: Outcome,
    /// `K_i = [lo, hi]` of `x` per gridpoint (length N + 1).
    pub controllable_sets: Vec<[Real; 2]>,
}

fn infeasible(
    sys: &CoopSystem,
    g: &CoopGrid,
    i: usize,
    id: Option<LimitId>,
    what: &str,
) -> Outcome {
    let constraint = id.map(|l| l.name(sys));
    let s = g.s(i);
    Outcome::Infeasible(Infeasibility {
        s,
        gridpoint: Some(i),
        constraint: constraint.clone(),
        message: format!(
            "{what} at s = {s:.6} (gridpoint {i}){}",
            constraint
                .map(|c| format!("; binding limit: {c}"))
                .unwrap_or_default()
        ),
        cause: None,
    })
}

fn row_id(rows: &PointRows, k: Option<usize>) -> Option<LimitId> {
    k.and_then(|k| rows.rows.get(k)).map(|r| r.id)
}

/// Checks the end speed against the last gridpoint's speed bound.
fn end_state(sys: &CoopSystem, g: &CoopGrid) -> std::result::Result<Real, Box<Outcome>> {
    let n = g.stages();
    let x_end = sys.sd_end * sys.sd_end;
    let xh = g.rows[n].x_hi;
    if x_end > xh * (1.0 + 1e-9) {
        return Err(Box::new(infeasible(
            sys,
            g,
            n,
            g.rows[n].x_hi_id,
            &format!(
                "the end speed sd_end = {} exceeds the joint speed limits (sdot <= {:.6})",
                sys.sd_end,
                xh.sqrt()
            ),
        )));
    }
    Ok(x_end)
}

/// The start state `x_0 = sd_start^2` (clamped into `K_0` against rounding), or the
/// infeasibility when it lies outside the controllable set `K_0 = k[0]`.
fn start_state(
    sys: &CoopSystem,
    g: &CoopGrid,
    k: &[[Real; 2]],
) -> std::result::Result<Real, Box<Outcome>> {
    let x0 = sys.sd_start * sys.sd_start;
    let [lo, hi] = k[0];
    if x0 > hi * (1.0 + 1e-9) + 1e-12 || x0 < lo * (1.0 - 1e-9) - 1e-12 {
        return Err(Box::new(infeasible(
            sys,
            g,
            0,
            None,
            &format!(
                "the start speed sd_start = {} is outside the controllable range [{:.6}, {:.6}]",
                sys.sd_start,
                lo.sqrt(),
                hi.sqrt()
            ),
        )));
    }
    Ok(x0.clamp(lo, hi))
}

/// Assembles the profile from the forward pass.
fn finish(
    g: &CoopGrid,
    x: Vec<Real>,
    binding: Vec<Binding>,
    k: &[[Real; 2]],
    velocity_at: &dyn Fn(usize) -> bool,
) -> Profile {
    let n = g.stages();
    let u: Vec<Real> = (0..n)
        .map(|i| (x[i + 1] - x[i]) / (2.0 * g.grid.delta(i)))
        .collect();
    let binding: Vec<Binding> = binding
        .into_iter()
        .enumerate()
        .map(|(i, b)| match b {
            Binding::Controllability if velocity_at(i + 1) => Binding::Velocity {
                id: g.rows[i + 1]
                    .x_hi_id
                    .map(LimitId::to_row_id)
                    .unwrap_or(tandem_topp::RowId {
                        constraint: 3,
                        row: 0,
                    }),
            },
            b => b,
        })
        .collect();
    let switch_points = switch_points(g.grid.points(), &binding);
    Profile {
        method: Method::Ra,
        grid: g.grid.points().to_vec(),
        x,
        u,
        switch_points,
        binding,
        controllable_sets: k.to_vec(),
    }
}

/// Switching points from the binding pattern of a grid profile: where a maximum-acceleration arc
/// (a row binds) gives way to the controllable boundary (deceleration) and back. Clusters within
/// three stages (a profile grazing a limit curve) count once.
pub fn switch_points(grid: &[Real], binding: &[Binding]) -> Vec<SwitchPoint> {
    let accel = |b: &Binding| matches!(b, Binding::Row { .. } | Binding::None);
    let mut out: Vec<SwitchPoint> = Vec::new();
    for i in 1..binding.len() {
        let (prev, cur) = (&binding[i - 1], &binding[i]);
        let s = grid[i];
        let kind = if accel(prev) && !accel(cur) {
            if matches!(cur, Binding::Velocity { .. }) {
                SwitchKind::VelocityLimit
            } else {
                SwitchKind::AccelToDecel
            }
        } else if !accel(prev) && accel(cur) {
            SwitchKind::Tangent
        } else {
            continue;
        };
        let window = 3.0 * (grid[i] - grid[i - 1]) * (1.0 + 1e-9);
        if let Some(last) = out.last_mut()
            && s - last.s <= window
            && kind != SwitchKind::VelocityLimit
            && last.kind != SwitchKind::VelocityLimit
        {
            if last.kind == SwitchKind::AccelToDecel {
                last.kind = kind;
            }
            continue;
        }
        out.push(SwitchPoint { s, kind });
    }
    out
}

/// Stage-LP workspaces for [`solve_ra_lp`].
struct StageLp {
    lp_max: DenseLp,
    lp_min: DenseLp,
    lp_u: DenseLp,
    a: Vec<Real>,
    row_lo: Vec<Real>,
    row_hi: Vec<Real>,
    var_lo: Vec<Real>,
    var_hi: Vec<Real>,
    c_max: Vec<Real>,
    c_min: Vec<Real>,
    c_u: Vec<Real>,
}

impl StageLp {
    fn new(m: usize, nz: usize) -> Self {
        let n = nz + 2;
        let mut c_max = vec![0.0; n];
        c_max[1] = -1.0;
        let mut c_min = vec![0.0; n];
        c_min[1] = 1.0;
        let mut c_u = vec![0.0; n];
        c_u[0] = -1.0;
        Self {
            lp_max: DenseLp::new(n, m + 1),
            lp_min: DenseLp::new(n, m + 1),
            lp_u: DenseLp::new(n, m + 1),
            a: Vec::with_capacity((m + 1) * n),
            row_lo: Vec::with_capacity(m + 1),
            row_hi: Vec::with_capacity(m + 1),
            var_lo: vec![Real::NEG_INFINITY; n],
            var_hi: vec![Real::INFINITY; n],
            c_max,
            c_min,
            c_u,
        }
    }

    /// Rows of stage `i`: `lo - c <= a u + b x + e z <= hi - c`, then the strip row
    /// `K_lo <= 2 Delta u + x <= K_hi`.
    fn assemble(&mut self, rows: &PointRows, delta: Real, next: [Real; 2]) {
        let nz = rows.nz;
        self.a.clear();
        self.row_lo.clear();
        self.row_hi.clear();
        for (k, r) in rows.rows.iter().enumerate() {
            self.a.push(r.a);
            self.a.push(r.b);
            self.a.extend_from_slice(rows.e_row(k));
            self.row_lo.push(r.lo - r.c);
            self.row_hi.push(r.hi - r.c);
        }
        self.a.push(2.0 * delta);
        self.a.push(1.0);
        self.a.extend(std::iter::repeat_n(0.0, nz));
        self.row_lo.push(next[0]);
        self.row_hi.push(next[1]);
        self.var_lo[1] = 0.0;
        self.var_hi[1] = rows.x_hi;
    }
}

/// Solves the problem of a free-form grid by reachability with the forces as stage variables.
pub fn solve_ra_lp(sys: &CoopSystem, g: &CoopGrid, settings: &RaSettings) -> Result<RaOutput> {
    if g.shares {
        return Err(CoopError::Unsupported(
            "solve_ra_lp needs free-form rows (free internal forces); use solve_ra_bounds for load shares".into(),
        ));
    }
    let n = g.stages();
    let nan = [Real::NAN, Real::NAN];
    let mut k = vec![nan; n + 1];
    let x_end = match end_state(sys, g) {
        Ok(x) => x,
        Err(o) => {
            return Ok(RaOutput {
                outcome: *o,
                controllable_sets: k,
            });
        }
    };
    k[n] = [x_end, x_end];
    let m = g.rows.iter().map(|r| r.rows.len()).max().unwrap_or(0);
    let nz = g.rows[0].nz;
    let mut st = StageLp::new(m, nz);
    let culprit = |sol_culprit: Option<Active>, rows: &PointRows| match sol_culprit {
        Some(Active::Row { index, .. }) => rows.rows.get(index).map(|r| r.id),
        Some(Active::Bound { var: 1, .. }) => rows.x_hi_id,
        _ => None,
    };
    for i in (0..n).rev() {
        let rows = &g.rows[i];
        st.assemble(rows, g.grid.delta(i), k[i + 1]);
        let mut set = [0.0, 0.0];
        for dir in 0..2 {
            let (lp, c) = if dir == 0 {
                (&mut st.lp_max, &st.c_max)
            } else {
                (&mut st.lp_min, &st.c_min)
            };
            let p = DenseProblem {
                c,
                a: &st.a,
                row_lo: &st.row_lo,
                row_hi: &st.row_hi,
                var_lo: &st.var_lo,
                var_hi: &st.var_hi,
            };
            let sol = lp.solve_warm(&p, &settings.lp)?;
            match sol.status {
                DenseStatus::Optimal => set[1 - dir] = sol.y[1].max(0.0),
                DenseStatus::Infeasible => {
                    let id = culprit(sol.culprit, rows);
                    return Ok(RaOutput {
                        outcome: infeasible(
                            sys,
                            g,
                            i,
                            id,
                            "no path speed can be brought to the end within the limits",
                        ),
                        controllable_sets: k,
                    });
                }
                DenseStatus::Unbounded => {
                    return Err(CoopError::Unsupported(format!(
                        "no limit bounds the path speed at s = {} (gridpoint {i}): give torque or speed limits",
                        g.s(i)
                    )));
                }
                s => {
                    return Err(CoopError::Unsupported(format!(
                        "stage LP at gridpoint {i} failed: {s:?}"
                    )));
                }
            }
        }
        if set[0] > set[1] {
            set = [set[1], set[1]];
        }
        k[i] = set;
    }
    // Forward pass.
    let x0 = match start_state(sys, g, &k) {
        Ok(x) => x,
        Err(o) => {
            return Ok(RaOutput {
                outcome: *o,
                controllable_sets: k,
            });
        }
    };
    let mut x = vec![0.0; n + 1];
    x[0] = x0;
    let mut binding = Vec::with_capacity(n);
    for i in 0..n {
        let rows = &g.rows[i];
        let delta = g.grid.delta(i);
        st.assemble(rows, delta, k[i + 1]);
        st.var_lo[1] = x[i];
        st.var_hi[1] = x[i];
        let p = DenseProblem {
            c: &st.c_u,
            a: &st.a,
            row_lo: &st.row_lo,
            row_hi: &st.row_hi,
            var_lo: &st.var_lo,
            var_hi: &st.var_hi,
        };
        let sol = st.lp_u.solve_warm(&p, &settings.lp)?;
        let (u, b) = match sol.status {
            DenseStatus::Optimal => {
                let strip = st.row_lo.len() - 1;
                let at_strip = matches!(sol.row_state[strip], tandem_lp::ConstraintState::AtUpper)
                    || sol.row_dual[strip].abs()
                        >= sol
                            .row_dual
                            .iter()
                            .take(strip)
                            .fold(0.0, |m: Real, d| m.max(d.abs()));
                let b = if at_strip {
                    Binding::Controllability
                } else {
                    let mut best = (0.0, None);
                    for (kk, d) in sol.row_dual.iter().take(strip).enumerate() {
                        if d.abs() > best.0 {
                            best = (d.abs(), Some(kk));
                        }
                    }
                    match row_id(rows, best.1) {
                        Some(id) => Binding::Row { id: id.to_row_id() },
                        None => Binding::None,
                    }
                };
                (sol.y[0], b)
            }
            _ => {
                // Rounding at the boundary of K: take the largest u within the rows alone.
                let mut b = Bounder::new(crate::oracle::Engine::Lp, sys.n_arms());
                match b.bounds(rows, x[i])? {
                    PointBounds::Admissible { hi, .. } => (
                        hi.min((k[i + 1][1] - x[i]) / (2.0 * delta)),
                        Binding::Controllability,
                    ),
                    PointBounds::Inadmissible { row, .. } => {
                        return Ok(RaOutput {
                            outcome: infeasible(
                                sys,
                                g,
                                i,
                                row_id(rows, row),
                                "numerical failure in the forward pass",
                            ),
                            controllable_sets: k,
                        });
                    }
                }
            }
        };
        x[i + 1] = (x[i] + 2.0 * delta * u).clamp(k[i + 1][0].max(0.0), k[i + 1][1]);
        binding.push(b);
    }
    let profile = finish(g, x, binding, &k, &|i| {
        let r = &g.rows[i];
        r.x_hi.is_finite() && (k[i][1] - r.x_hi).abs() <= 1e-9 * r.x_hi.max(1e-12)
    });
    Ok(RaOutput {
        outcome: Outcome::Solved(profile),
        controllable_sets: k,
    })
}

/// The stage's feasibility margin at `x` (units of `u`): `min((K_hi - x) / (2 Delta) - u_min(x),
/// u_max(x) - (K_lo - x) / (2 Delta))`, `None` if `x` is inadmissible; with the row limiting
/// `u_min`.
fn stage_margin(
    b: &mut Bounder,
    rows: &PointRows,
    x: Real,
    delta: Real,
    next: [Real; 2],
) -> Result<(Option<Real>, Option<usize>)> {
    let (lo, lo_row) = match b.one(rows, x, false)? {
        OneBound::Bounded { u, row } => (u, row),
        OneBound::Inadmissible { row, .. } => return Ok((None, row)),
    };
    let m1 = (next[1] - x) / (2.0 * delta) - lo;
    let need = (next[0] - x) / (2.0 * delta);
    if need <= lo {
        return Ok((Some(m1), lo_row));
    }
    match b.one(rows, x, true)? {
        OneBound::Bounded { u, .. } => Ok((Some(m1.min(u - need)), lo_row)),
        OneBound::Inadmissible { row, .. } => Ok((None, row)),
    }
}

/// Solves the problem on a grid by reachability with any admissible-acceleration engine.
pub fn solve_ra_bounds(
    sys: &CoopSystem,
    g: &CoopGrid,
    bounder: &mut Bounder,
    settings: &RaSettings,
) -> Result<RaOutput> {
    let n = g.stages();
    let nan = [Real::NAN, Real::NAN];
    let mut k = vec![nan; n + 1];
    let x_end = match end_state(sys, g) {
        Ok(x) => x,
        Err(o) => {
            return Ok(RaOutput {
                outcome: *o,
                controllable_sets: k,
            });
        }
    };
    k[n] = [x_end, x_end];
    let tol = settings.root_tolerance;
    for i in (0..n).rev() {
        let rows = &g.rows[i];
        let delta = g.grid.delta(i);
        let next = k[i + 1];
        let cap = rows.x_hi;
        let margin = |x: Real, b: &mut Bounder| stage_margin(b, rows, x, delta, next);
        // Smallest x: 0 in the usual case (a cheap sufficient test first).
        let quick = bounder.quick_feasible(
            rows,
            0.0,
            (next[0] - 0.0) / (2.0 * delta),
            (next[1] - 0.0) / (2.0 * delta),
        );
        let (m0, r0) = if quick {
            (Some(0.0), None)
        } else {
            margin(0.0, bounder)?
        };
        let mut lo = 0.0;
        let mut feasible: Option<(Real, Real)> = m0.filter(|m| *m >= 0.0).map(|m| (0.0, m));
        if feasible.is_none() {
            // Look for any feasible x, then the smallest.
            let mut probes = vec![next[0], next[1], 0.5 * (next[0] + next[1])];
            if cap.is_finite() {
                probes.push(cap);
            }
            for p in probes {
                if let (Some(m), _) = margin(p, bounder)?
                    && m >= 0.0
                {
                    feasible = Some((p, m));
                    break;
                }
            }
            let Some((xf, _)) = feasible else {
                return Ok(RaOutput {
                    outcome: infeasible(
                        sys,
                        g,
                        i,
                        row_id(rows, r0),
                        "no path speed can be brought to the end within the limits",
                    ),
                    controllable_sets: k,
                });
            };
            // Bisection for the smallest feasible x in [0, xf].
            let (mut a, mut b) = (0.0, xf);
            for _ in 0..200 {
                if b - a <= tol * b.abs().max(1e-12) {
                    break;
                }
                let mid = 0.5 * (a + b);
                match margin(mid, bounder)?.0 {
                    Some(m) if m >= 0.0 => b = mid,
                    _ => a = mid,
                }
            }
            lo = b;
            feasible = Some((b, margin(b, bounder)?.0.unwrap_or(0.0)));
        }
        let (xa, fa) = feasible.unwrap_or((lo, 0.0));
        // Largest x.
        let hi = if cap.is_finite() && margin(cap, bounder)?.0.is_some_and(|m| m >= 0.0) {
            cap
        } else {
            // Secant steps from the end of the stage (where the margin is -u_min(K_hi) if
            // admissible) and the explicit backward step from it.
            let top = next[1].min(cap);
            let (m_top, _) = margin(top, bounder)?;
            let guess = match m_top {
                Some(m) => (top + 2.0 * delta * m).max(xa),
                None => 0.5 * (xa + top),
            }
            .min(cap);
            let (m_guess, _) = margin(guess, bounder)?;
            let mut f = |x: Real| -> Result<Option<Real>> { Ok(margin(x, bounder)?.0) };
            let found = crate::roots::secant_boundary(&mut f, top, m_top, guess, m_guess, tol, 12)?;
            match found {
                Some((a, _)) if a >= xa => a,
                _ => {
                    // Fallback: grow a bracket from the feasible point, then Brent.
                    let (mut xa, mut fa) = (xa, fa);
                    let mut step = 1e-3 * xa.abs().max(1e-6);
                    let (xb, fb) = loop {
                        let xb = (xa + step).min(cap);
                        match margin(xb, bounder)?.0 {
                            Some(v) if v >= 0.0 => {
                                if xb >= cap {
                                    break (xb, Some(v));
                                }
                                xa = xb;
                                fa = v;
                                step *= 4.0;
                                if step > 1e15 {
                                    return Err(CoopError::Unsupported(format!(
                                        "no limit bounds the path speed at s = {} (gridpoint {i})",
                                        g.s(i)
                                    )));
                                }
                            }
                            other => break (xb, other),
                        }
                    };
                    if fb.is_some_and(|v| v >= 0.0) {
                        xb
                    } else {
                        let mut f2 = |x: Real| -> Result<Real> {
                            Ok(margin(x, bounder)?.0.unwrap_or(-Real::MAX))
                        };
                        crate::roots::boundary(
                            &mut f2,
                            xa,
                            fa,
                            xb,
                            fb.unwrap_or(-Real::MAX),
                            tol,
                            0.0,
                            200,
                        )?
                        .0
                    }
                }
            }
        };
        k[i] = [lo, hi.max(lo)];
    }
    // Forward pass.
    let x0 = match start_state(sys, g, &k) {
        Ok(x) => x,
        Err(o) => {
            return Ok(RaOutput {
                outcome: *o,
                controllable_sets: k,
            });
        }
    };
    let mut x = vec![0.0; n + 1];
    x[0] = x0;
    let mut binding = Vec::with_capacity(n);
    for i in 0..n {
        let rows = &g.rows[i];
        let delta = g.grid.delta(i);
        let next = k[i + 1];
        let strip = (next[1] - x[i]) / (2.0 * delta);
        let (u, b) = match bounder.one(rows, x[i], true)? {
            OneBound::Bounded { u: hi, row } => {
                if hi <= strip {
                    let b = match row_id(rows, row) {
                        Some(id) => Binding::Row { id: id.to_row_id() },
                        None => Binding::None,
                    };
                    (hi, b)
                } else {
                    (strip, Binding::Controllability)
                }
            }
            OneBound::Inadmissible { row, .. } => {
                // Rounding at the top of K_i: step back within the recovery tolerance.
                let xr = x[i] * (1.0 - settings.recovery_tolerance);
                match bounder.one(rows, xr, true)? {
                    OneBound::Bounded { u: hi, .. } => {
                        x[i] = xr;
                        (hi.min(strip), Binding::Controllability)
                    }
                    OneBound::Inadmissible { .. } => {
                        return Ok(RaOutput {
                            outcome: infeasible(
                                sys,
                                g,
                                i,
                                row_id(rows, row),
                                "numerical failure in the forward pass",
                            ),
                            controllable_sets: k,
                        });
                    }
                }
            }
        };
        x[i + 1] = (x[i] + 2.0 * delta * u).clamp(next[0].max(0.0), next[1]);
        binding.push(b);
    }
    let profile = finish(g, x, binding, &k, &|i| {
        let r = &g.rows[i];
        r.x_hi.is_finite() && (k[i][1] - r.x_hi).abs() <= 1e-9 * r.x_hi.max(1e-12)
    });
    Ok(RaOutput {
        outcome: Outcome::Solved(profile),
        controllable_sets: k,
    })
}
