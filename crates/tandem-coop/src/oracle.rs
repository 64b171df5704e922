//! The admissible path acceleration at a phase-plane point `(s, x)` for every cooperative
//! method (the engines behind reachability and behind [`crate::phase`], which NI integrates).

use crate::Real;
use crate::arm::Contact;
use crate::error::{CoopError, Result};
use crate::lpp::LpEngine;
use crate::rows::PointRows;
use crate::shares::{
    LineScratch, OldAlgorithm, ShareBound, ShareRow, ShareSettings, line_search_max_with,
    share_rows_at, simplex_max,
};
use crate::system::CoopSystem;

/// How the admissible accelerations are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Engine {
    /// Free internal forces: two LPs over `(u, z)` (dense simplex).
    Lp,
    /// Load shares, any number of arms: exact search on the simplex of shares.
    Simplex,
    /// Load shares, two arms: the paper's line search on `alpha`.
    LineSearch(OldAlgorithm),
}

/// The admissible `u` interval at a phase-plane point.
#[derive(Clone, Debug, PartialEq)]
pub enum PointBounds {
    /// `lo <= u <= hi` (either may be infinite), with the limiting rows (indices into the
    /// point's rows) and the load shares at each end (share engines; empty for the LP).
    Admissible {
        /// Smallest `u`.
        lo: Real,
        /// Largest `u`.
        hi: Real,
        /// Row limiting `lo`.
        lo_row: Option<usize>,
        /// Row limiting `hi`.
        hi_row: Option<usize>,
    },
    /// No admissible `u`: the row found violated (None: `x` out of range).
    Inadmissible {
        /// The row.
        row: Option<usize>,
        /// Whether `x` exceeded the speed bound `x_hi` (or was negative).
        speed: bool,
    },
}

impl PointBounds {
    /// `(lo, hi)` if admissible.
    pub fn interval(&self) -> Option<(Real, Real)> {
        match self {
            PointBounds::Admissible { lo, hi, .. } => Some((*lo, *hi)),
            PointBounds::Inadmissible { .. } => None,
        }
    }
}

/// One end of the admissible interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OneBound {
    /// The bound (may be infinite) and the limiting row.
    Bounded {
        /// The bound.
        u: Real,
        /// The limiting row (index into the point's rows).
        row: Option<usize>,
    },
    /// No admissible `u` at this `x`.
    Inadmissible {
        /// The violated row (None: `x` out of its speed range).
        row: Option<usize>,
        /// Whether `x` was outside `[0, x_hi]`.
        speed: bool,
    },
}

/// The `x` at which [`Bounder::one`] answers a query at `x`: `x` itself, 0 for negative values
/// within rounding; `None` outside `[0, x_hi]` (the answer is then inadmissible by speed,
/// without an engine run).
pub(crate) fn query_x(rows: &PointRows, x: Real) -> Option<Real> {
    let xt = 1e-9 * rows.x_hi.abs().max(1.0);
    if x < -xt || (rows.x_hi.is_finite() && x > rows.x_hi * (1.0 + 1e-9) + 1e-300) {
        None
    } else {
        Some(x.max(0.0))
    }
}

/// The admissible `u` interval from its two ends: the upper end `hi` and the lower end (asked
/// only when `hi` is admissible), merged as [`Bounder::bounds`] does.
///
/// # Errors
/// What `lo` reports.
pub(crate) fn merge_ends(
    hi: OneBound,
    lo: impl FnOnce() -> Result<OneBound>,
) -> Result<PointBounds> {
    let (h, hr) = match hi {
        OneBound::Bounded { u, row } => (u, row),
        OneBound::Inadmissible { row, speed } => {
            return Ok(PointBounds::Inadmissible { row, speed });
        }
    };
    let (l, lr) = match lo()? {
        OneBound::Bounded { u, row } => (u, row),
        OneBound::Inadmissible { row, speed } => {
            return Ok(PointBounds::Inadmissible { row, speed });
        }
    };
    if l > h + 1e-9 * l.abs().max(h.abs()).max(1.0) {
        return Ok(PointBounds::Inadmissible {
            row: hr.or(lr),
            speed: false,
        });
    }
    let (l, h) = if l > h {
        let m = 0.5 * (l + h);
        (m, m)
    } else {
        (l, h)
    };
    Ok(PointBounds::Admissible {
        lo: l,
        hi: h,
        lo_row: lr,
        hi_row: hr,
    })
}

/// Computes admissible intervals from a point's rows with one engine, keeping warm starts.
#[derive(Clone, Debug)]
pub struct Bounder {
    /// The engine.
    pub engine: Engine,
    /// Number of arms.
    pub n_arms: usize,
    lp: LpEngine,
    share_rows: Vec<ShareRow>,
    line: LineScratch,
    warm_hi: Vec<Real>,
    warm_lo: Vec<Real>,
    /// Settings of the share searches.
    pub share_settings: ShareSettings,
    /// Number of evaluations so far.
    pub evaluations: usize,
    /// Shares at the last upper bound (share engines).
    pub last_alpha_hi: Vec<Real>,
    /// Shares at the last lower bound (share engines).
    pub last_alpha_lo: Vec<Real>,
}

impl Bounder {
    /// A bounder for `n_arms` arms.
    pub fn new(engine: Engine, n_arms: usize) -> Self {
        Self {
            engine,
            n_arms,
            lp: LpEngine::new(16, 3),
            share_rows: Vec::new(),
            line: LineScratch::default(),
            warm_hi: Vec::new(),
            warm_lo: Vec::new(),
            share_settings: ShareSettings::default(),
            evaluations: 0,
            last_alpha_hi: Vec::new(),
            last_alpha_lo: Vec::new(),
        }
    }

    /// One end of the admissible `u` interval at `x`: the largest `u` (`upper`) or the
    /// smallest. Inadmissible when no `u` is admissible (each engine checks admissibility of the
    /// bound it returns).
    pub fn one(&mut self, rows: &PointRows, x: Real, upper: bool) -> Result<OneBound> {
        self.evaluations += 1;
        let Some(x) = query_x(rows, x) else {
            return Ok(OneBound::Inadmissible {
                row: None,
                speed: true,
            });
        };
        let sign = if upper { 1.0 } else { -1.0 };
        match self.engine {
            Engine::Lp => {
                if rows.shares {
                    return Err(CoopError::Unsupported(
                        "internal error: LP engine given share-form rows".into(),
                    ));
                }
                Ok(match self.lp.u_end(rows, x, upper)? {
                    Ok(e) => OneBound::Bounded { u: e.u, row: e.row },
                    Err(row) => OneBound::Inadmissible { row, speed: false },
                })
            }
            Engine::Simplex | Engine::LineSearch(_) => {
                if !rows.shares {
                    return Err(CoopError::Unsupported(
                        "internal error: share engine given free-form rows".into(),
                    ));
                }
                share_rows_at(rows, x, &mut self.share_rows);
                let n = rows.n_arms;
                let b = match self.engine {
                    Engine::LineSearch(alg) if n == 2 => {
                        line_search_max_with(&mut self.line, &self.share_rows, sign, alg)
                    }
                    _ => {
                        let warm = if upper {
                            &mut self.warm_hi
                        } else {
                            &mut self.warm_lo
                        };
                        simplex_max(&self.share_rows, n, sign, warm, &self.share_settings)
                    }
                };
                Ok(match b {
                    ShareBound::Bounded { u, alpha, row } => {
                        let target = if upper {
                            &mut self.last_alpha_hi
                        } else {
                            &mut self.last_alpha_lo
                        };
                        if alpha.is_empty() {
                            target.clear();
                            target.extend_from_slice(&self.line.alpha());
                        } else {
                            *target = alpha;
                        }
                        OneBound::Bounded {
                            u: sign * u,
                            row: row.map(|k| self.share_rows[k].index),
                        }
                    }
                    ShareBound::Unbounded => OneBound::Bounded {
                        u: sign * Real::INFINITY,
                        row: None,
                    },
                    ShareBound::Inadmissible { row } => OneBound::Inadmissible {
                        row: row.map(|k| self.share_rows[k].index),
                        speed: false,
                    },
                })
            }
        }
    }

    /// A cheap sufficient test: whether some `u` in `[need_lo, need_hi]` is admissible at `x`
    /// with the shares of the last lower bound found (share engines; always `false` for the
    /// LP engine or before any bound was found). `true` proves feasibility; `false` proves
    /// nothing.
    pub fn quick_feasible(
        &mut self,
        rows: &PointRows,
        x: Real,
        need_lo: Real,
        need_hi: Real,
    ) -> bool {
        if matches!(self.engine, Engine::Lp) || self.last_alpha_lo.len() != rows.n_arms {
            return false;
        }
        if x < 0.0 || x > rows.x_hi {
            return false;
        }
        share_rows_at(rows, x, &mut self.share_rows);
        let (lo, hi, ok) = crate::shares::interval_at(&self.share_rows, &self.last_alpha_lo);
        ok && lo <= hi && lo.max(need_lo) <= hi.min(need_hi)
    }

    /// The admissible `u` interval of `rows` at squared path speed `x`.
    pub fn bounds(&mut self, rows: &PointRows, x: Real) -> Result<PointBounds> {
        let hi = self.one(rows, x, true)?;
        merge_ends(hi, || {
            let lo = self.one(rows, x, false);
            // Both ends count as one evaluation.
            self.evaluations -= 1;
            lo
        })
    }
}

/// Checks that `engine` fits the system and the rows' form.
pub(crate) fn check_engine(sys: &CoopSystem, engine: Engine) -> Result<bool> {
    let shares = !matches!(engine, Engine::Lp);
    if shares && let Some(i) = sys.grasps.iter().position(|g| g.contact != Contact::Rigid) {
        return Err(CoopError::InconsistentGrasp {
            grasp: i.to_string(),
            reason: format!(
                "load shares (OLD) need rigid grasps; arm '{}' holds the object with a soft point contact",
                sys.arms[i].name
            ),
        });
    }
    if let Engine::LineSearch(_) = engine
        && sys.n_arms() != 2
    {
        return Err(CoopError::Unsupported(format!(
            "the line search of Algorithms 4.1-4.4 is for two arms; this system has {}: use the simplex engine",
            sys.n_arms()
        )));
    }
    if !shares && sys.forces.is_shares() {
        return Err(CoopError::Unsupported(
            "the LP engine is for free internal forces; a share model is solved with the simplex or line-search engine".into(),
        ));
    }
    Ok(shares)
}
