//! Phase-plane numerical integration (Bobrow; Shin & McKay) over any
//! `tandem_topp::PhaseOracle`: the maximum-acceleration curve from the start, the
//! maximum-deceleration curve into the end, and switching points on the maximum velocity curve
//! (MVC) where the forward curve runs into it.
//!
//! tandem-topp's NI is exact for problems written as canonical rows (it reads the rows'
//! structure); the cooperative oracle has no such rows (with zero internal forces the shares
//! make the admissible set of `(u, x)` bilinear, not a polygon), so the cooperative planners
//! integrate through the oracle alone with this simpler integrator. It handles what these
//! problems show (switching points on a smooth maximum velocity curve, joint speed limit arcs)
//! and is cross-checked against LPP-RA; on single-arm problems with interpolated acceleration
//! limits it can fail to find a switching point, which it reports as an infeasibility (use
//! tandem-topp's NI there). Curves are integrated with the classical Runge-Kutta method on a uniform
//! node grid of step `h` in `s` (`dx/ds = 2 u(s, x)`); where the forward curve crosses a
//! deceleration curve, the switching point is located by linear interpolation between nodes.
//! At an MVC contact the next switching point is the first node beyond it from which a
//! deceleration curve, integrated backwards, meets the forward curve without touching the MVC
//! (node resolution).

use crate::Real;
use tandem_topp::{
    Binding, Infeasibility, Method, Outcome, PhaseOracle, Profile, Result, RowId, Side, SwitchKind,
    SwitchPoint,
};

/// Settings of [`integrate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NiSettings {
    /// Number of integration steps on `[0, 1]`. Default 1000.
    pub steps: usize,
    /// Relative distance below the MVC at which curves start from a switching point. Default
    /// 1e-9.
    pub mvc_margin: Real,
    /// Relative precision of MVC values. Default 1e-11.
    pub mvc_tolerance: Real,
    /// Largest number of MVC switching points. Default 1000.
    pub max_switches: usize,
}

impl Default for NiSettings {
    fn default() -> Self {
        Self {
            steps: 1000,
            mvc_margin: 1e-9,
            mvc_tolerance: 1e-11,
            max_switches: 1000,
        }
    }
}

/// NI's answer.
#[derive(Clone, Debug)]
pub struct NiOutput {
    /// Profile (on the integration nodes) or infeasibility.
    pub outcome: Outcome,
    /// The path acceleration the final curve uses at each node (`u_max` on acceleration arcs,
    /// `u_min` on deceleration arcs), length = nodes.
    pub node_u: Vec<Real>,
    /// Number of contacts with the maximum velocity curve.
    pub mvc_contacts: usize,
    /// Number of oracle queries.
    pub queries: usize,
}

struct Ctx<'o, O: PhaseOracle> {
    oracle: &'o mut O,
    queries: usize,
}

impl<O: PhaseOracle> Ctx<'_, O> {
    /// `u_max` (dir > 0) or `u_min` (dir < 0) at `(s, x)`, `None` if inadmissible.
    fn accel(&mut self, s: Real, x: Real, dir: Real) -> Result<Option<(Real, Option<RowId>)>> {
        self.queries += 1;
        let side = if dir > 0.0 { Side::Right } else { Side::Left };
        let (xu, _) = self.oracle.x_upper(s, side)?;
        if x > xu * (1.0 + 1e-12) || x < -1e-12 {
            return Ok(None);
        }
        Ok(match self.oracle.u_bounds(s, x.max(0.0), side)? {
            Ok(b) => Some(if dir > 0.0 {
                (b.hi, b.hi_row)
            } else {
                (b.lo, b.lo_row)
            }),
            Err(_) => None,
        })
    }

    /// One RK4 step from `(s, x)` to `s + h` (h may be negative) along `u_max` / `u_min`.
    fn step(
        &mut self,
        s: Real,
        x: Real,
        h: Real,
        dir: Real,
    ) -> Result<Option<(Real, Real, Option<RowId>)>> {
        let Some((u1, row)) = self.accel(s, x, dir)? else {
            return Ok(None);
        };
        let k1 = 2.0 * u1;
        let Some((u2, _)) = self.accel(s + 0.5 * h, x + 0.5 * h * k1, dir)? else {
            return Ok(None);
        };
        let k2 = 2.0 * u2;
        let Some((u3, _)) = self.accel(s + 0.5 * h, x + 0.5 * h * k2, dir)? else {
            return Ok(None);
        };
        let k3 = 2.0 * u3;
        let Some((u4, _)) = self.accel(s + h, x + h * k3, dir)? else {
            return Ok(None);
        };
        let k4 = 2.0 * u4;
        if !(k1.is_finite() && k2.is_finite() && k3.is_finite() && k4.is_finite()) {
            return Err(tandem_topp::ToppError::Unsupported(format!(
                "no limit bounds the path acceleration at s = {s}: give torque limits"
            )));
        }
        let xn = (x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)).max(0.0);
        Ok(Some((xn, u1, row)))
    }

    /// A step along the joint speed limit curve `x_upper` from `(s_from, x)` to `s_to` (either
    /// direction): `Some((x_upper(s_to), u))` if the constant `u` it needs is admissible at both
    /// ends and `x` is at (or the step would cross) the limit.
    fn slide(
        &mut self,
        s_from: Real,
        s_to: Real,
        x: Real,
        dir: Real,
    ) -> Result<Option<(Real, Real)>> {
        let side = if dir > 0.0 { Side::Right } else { Side::Left };
        let (xu_from, _) = self.oracle.x_upper(s_from, side)?;
        let (xu_to, _) = self.oracle.x_upper(s_to, side)?;
        if !(xu_to.is_finite() && xu_from.is_finite()) {
            return Ok(None);
        }
        let xn = xu_to * (1.0 - 1e-12);
        let (s_lo, x_lo, s_hi, x_hi) = if dir > 0.0 {
            (s_from, x, s_to, xn)
        } else {
            (s_to, xn, s_from, x)
        };
        let u = (x_hi - x_lo) / (2.0 * (s_hi - s_lo));
        for (sp, xp) in [(s_lo, x_lo), (s_hi, x_hi)] {
            let (Some((hi, _)), Some((lo, _))) =
                (self.accel(sp, xp, 1.0)?, self.accel(sp, xp, -1.0)?)
            else {
                return Ok(None);
            };
            let tol = 1e-9 * hi.abs().max(lo.abs()).max(1.0);
            if u > hi + tol || u < lo - tol {
                return Ok(None);
            }
        }
        Ok(Some((xn, u)))
    }

    /// The MVC value at `s` (largest admissible x), searching up from `x_known` (admissible).
    fn mvc(&mut self, s: Real, x_known: Real, tol: Real) -> Result<Real> {
        let (xu, _) = self.oracle.x_upper(s, Side::Right)?;
        let ok = |c: &mut Self, x: Real| -> Result<bool> { Ok(c.accel(s, x, 1.0)?.is_some()) };
        if xu.is_finite() && ok(self, xu)? {
            return Ok(xu);
        }
        let mut a = x_known.max(0.0);
        if !ok(self, a)? {
            a = 0.0;
            if !ok(self, a)? {
                return Ok(-1.0);
            }
        }
        let mut b = (a * 2.0).max(1e-6);
        while ok(self, b.min(xu))? {
            a = b.min(xu);
            b *= 2.0;
            if b > 1e15 {
                return Ok(Real::INFINITY);
            }
        }
        let mut b = b.min(xu);
        while b - a > tol * b.max(1e-12) {
            let m = 0.5 * (a + b);
            if ok(self, m)? {
                a = m;
            } else {
                b = m;
            }
        }
        Ok(a)
    }
}

/// Integrates the time-optimal phase-plane profile of `oracle`.
pub fn integrate<O: PhaseOracle>(oracle: &mut O, settings: &NiSettings) -> Result<NiOutput> {
    let kmax = settings.steps.max(2);
    let (s0, s1) = oracle.domain();
    let h = (s1 - s0) / kmax as Real;
    let node = |k: usize| if k == kmax { s1 } else { s0 + k as Real * h };
    let (sd0, sd1) = oracle.boundary_speeds();
    let mut ctx = Ctx { oracle, queries: 0 };
    let inf = Real::INFINITY;
    // Backward from the end.
    let mut barrier = vec![inf; kmax + 1];
    let mut barrier_u = vec![0.0; kmax + 1];
    let mut barrier_row: Vec<Option<RowId>> = vec![None; kmax + 1];
    let x_end = sd1 * sd1;
    if ctx.accel(s1, x_end, -1.0)?.is_none() {
        return Ok(infeasible(
            &mut ctx,
            s1,
            kmax,
            "the end state is not admissible".into(),
        ));
    }
    barrier[kmax] = x_end;
    for k in (1..=kmax).rev() {
        match ctx.step(node(k), barrier[k], -h, -1.0)? {
            Some((xn, u, row)) => {
                barrier_u[k] = u;
                barrier_row[k] = row;
                barrier[k - 1] = xn;
            }
            None => match ctx.slide(node(k - 1), node(k), barrier[k], -1.0)? {
                // Along a joint speed limit: the controllable boundary follows it.
                Some((xn, u)) => {
                    barrier_u[k] = u;
                    barrier_row[k] = None;
                    barrier[k - 1] = xn;
                }
                None => break,
            },
        }
    }
    if barrier[0].is_finite() {
        barrier_u[0] = ctx.accel(s0, barrier[0], -1.0)?.map_or(0.0, |v| v.0);
    }
    // Forward passes.
    let mut fin = vec![inf; kmax + 1];
    let mut fin_u = vec![0.0; kmax + 1];
    let mut fin_row: Vec<Option<RowId>> = vec![None; kmax + 1];
    let mut switches: Vec<SwitchPoint> = Vec::new();
    let mut contacts = 0usize;
    let x0 = sd0 * sd0;
    if ctx.accel(s0, x0, 1.0)?.is_none() {
        return Ok(infeasible(
            &mut ctx,
            s0,
            0,
            "the start state is not admissible (the arms cannot hold the object there)".into(),
        ));
    }
    if x0 > barrier[0] * (1.0 + 1e-9) + 1e-12 {
        return Ok(infeasible(
            &mut ctx,
            s0,
            0,
            "the start speed is too high to stop in time".into(),
        ));
    }
    let mut k = 0usize;
    let mut cur = x0;
    'outer: loop {
        fin[k] = cur;
        if k == kmax {
            break;
        }
        match ctx.step(node(k), cur, h, 1.0)? {
            Some((xn, u, row)) if xn < barrier[k + 1] => {
                fin_u[k] = u;
                fin_row[k] = row;
                cur = xn;
                k += 1;
            }
            Some((xn, u, row)) => {
                // Crosses the deceleration curve between k and k + 1.
                let d0 = cur - barrier[k];
                let d1 = xn - barrier[k + 1];
                let t = if d0 < 0.0 && d1 > d0 {
                    (-d0 / (d1 - d0)).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                fin_u[k] = u;
                fin_row[k] = row;
                switches.push(SwitchPoint {
                    s: node(k) + t * h,
                    kind: SwitchKind::AccelToDecel,
                });
                fin[k + 1..].copy_from_slice(&barrier[k + 1..]);
                fin_u[k + 1..].copy_from_slice(&barrier_u[k + 1..]);
                fin_row[k + 1..].copy_from_slice(&barrier_row[k + 1..]);
                break 'outer;
            }
            None if ctx.slide(node(k), node(k + 1), cur, 1.0)?.is_some() => {
                // Along a joint speed limit.
                let (xn, u) = ctx
                    .slide(node(k), node(k + 1), cur, 1.0)?
                    .unwrap_or((cur, 0.0));
                if switches
                    .last()
                    .is_none_or(|sp| sp.kind != SwitchKind::VelocityLimit)
                {
                    switches.push(SwitchPoint {
                        s: node(k),
                        kind: SwitchKind::VelocityLimit,
                    });
                }
                fin_u[k] = u;
                fin_row[k] = ctx.oracle.x_upper(node(k + 1), Side::Right)?.1;
                if xn >= barrier[k + 1] * (1.0 - 1e-9) {
                    // It has joined the deceleration curve into the end.
                    fin[k + 1..].copy_from_slice(&barrier[k + 1..]);
                    fin_u[k + 1..].copy_from_slice(&barrier_u[k + 1..]);
                    fin_row[k + 1..].copy_from_slice(&barrier_row[k + 1..]);
                    break 'outer;
                }
                cur = xn;
                k += 1;
            }
            None => {
                // The forward curve meets the MVC: find the next switching point.
                contacts += 1;
                if contacts > settings.max_switches {
                    return Err(tandem_topp::ToppError::Unsupported(format!(
                        "more than {} contacts with the maximum velocity curve",
                        settings.max_switches
                    )));
                }
                let mut found = None;
                let mut x_known = cur;
                for ks in k + 1..=kmax {
                    let s = node(ks);
                    let xm = ctx.mvc(s, x_known.min(barrier[ks]), settings.mvc_tolerance)?;
                    if xm < 0.0 {
                        return Ok(infeasible(
                            &mut ctx,
                            s,
                            ks,
                            "the arms cannot hold the object at this point of the path at any speed"
                                .into(),
                        ));
                    }
                    x_known = xm;
                    if xm >= barrier[ks] {
                        // The deceleration curve into the end passes below the MVC here: the
                        // profile follows it (backward curve from ks meets the forward curve).
                        let xs = barrier[ks];
                        if let Some(end) = back_to_forward(&mut ctx, &fin, ks, xs, h, &node, k)? {
                            found = Some((ks, xs, end, true));
                            break;
                        }
                        continue;
                    }
                    let xs = xm * (1.0 - settings.mvc_margin);
                    // A valid switching point: both curves leave into the admissible region.
                    if ctx.step(s, xs, h.min(s1 - s).max(0.0), 1.0)?.is_none() && ks < kmax {
                        continue;
                    }
                    if let Some(end) = back_to_forward(&mut ctx, &fin, ks, xs, h, &node, k)? {
                        found = Some((ks, xs, end, false));
                        break;
                    }
                }
                let Some((ks, xs, (kint, seg), joins_barrier)) = found else {
                    return Ok(infeasible(
                        &mut ctx,
                        node(k),
                        k,
                        "no switching point found on the maximum velocity curve".into(),
                    ));
                };
                // Backward segment from ks down to kint + 1.
                for (j, (xv, uv, rv)) in seg.into_iter().enumerate() {
                    let idx = ks - j;
                    fin[idx] = xv;
                    fin_u[idx] = uv;
                    fin_row[idx] = rv;
                }
                switches.push(SwitchPoint {
                    s: node(kint),
                    kind: SwitchKind::AccelToDecel,
                });
                if joins_barrier {
                    fin[ks..].copy_from_slice(&barrier[ks..]);
                    fin_u[ks..].copy_from_slice(&barrier_u[ks..]);
                    fin_row[ks..].copy_from_slice(&barrier_row[ks..]);
                    break 'outer;
                }
                switches.push(SwitchPoint {
                    s: node(ks),
                    kind: SwitchKind::Tangent,
                });
                k = ks;
                cur = xs;
            }
        }
    }
    fin[kmax] = fin[kmax].min(x_end.max(0.0));
    let grid: Vec<Real> = (0..=kmax).map(node).collect();
    let u: Vec<Real> = (0..kmax)
        .map(|i| (fin[i + 1] - fin[i]) / (2.0 * (grid[i + 1] - grid[i])))
        .collect();
    let binding = (0..kmax)
        .map(|i| match fin_row[i] {
            Some(id) => Binding::Row { id },
            None => Binding::None,
        })
        .collect();
    let profile = Profile {
        method: Method::Ni,
        grid,
        x: fin,
        u,
        switch_points: switches,
        binding,
        controllable_sets: Vec::new(),
    };
    Ok(NiOutput {
        outcome: Outcome::Solved(profile),
        node_u: fin_u,
        mvc_contacts: contacts,
        queries: ctx.queries,
    })
}

type Segment = Vec<(Real, Real, Option<RowId>)>;

/// Integrates a deceleration curve backwards from `(node(ks), xs)` until it drops below the
/// forward curve `fin` (defined up to node `kf`). Returns the node where it meets it and the
/// curve's values from `ks` down to just above that node, or `None` if it hits the MVC first.
fn back_to_forward<O: PhaseOracle>(
    ctx: &mut Ctx<'_, O>,
    fin: &[Real],
    ks: usize,
    xs: Real,
    h: Real,
    node: &dyn Fn(usize) -> Real,
    kf: usize,
) -> Result<Option<(usize, Segment)>> {
    let mut seg: Segment = Vec::new();
    let mut x = xs;
    let mut j = ks;
    loop {
        let Some((xn, u, row)) = ctx.step(node(j), x, -h, -1.0)? else {
            return Ok(None);
        };
        seg.push((x, u, row));
        j -= 1;
        if j <= kf && xn >= fin[j] {
            return Ok(Some((j, seg)));
        }
        if j == 0 {
            return Ok(None);
        }
        x = xn;
    }
}

fn infeasible<O: PhaseOracle>(ctx: &mut Ctx<'_, O>, s: Real, k: usize, why: String) -> NiOutput {
    let constraint = ctx
        .oracle
        .u_bounds(s, 0.0, Side::Right)
        .ok()
        .and_then(|r| match r {
            Err(tandem_topp::Inadmissible::Acceleration { hi_row, .. }) => hi_row,
            Err(tandem_topp::Inadmissible::Speed { row }) => row,
            Ok(_) => None,
        })
        .map(|id| ctx.oracle.row_name(id));
    NiOutput {
        outcome: Outcome::Infeasible(Infeasibility {
            s,
            gridpoint: Some(k),
            constraint: constraint.clone(),
            message: format!(
                "{why} at s = {s:.6}{}",
                constraint
                    .map(|c| format!("; binding limit: {c}"))
                    .unwrap_or_default()
            ),
            cause: None,
        }),
        node_u: Vec::new(),
        mvc_contacts: 0,
        queries: ctx.queries,
    }
}
