//! Brent's root finder (zeroin), used to locate the boundary of a feasible set on a line: the
//! largest feasible path acceleration of the share model, the largest feasible `x` of a
//! reachability stage.

use crate::Real;

/// Finds the boundary between feasible (`f >= 0`) and infeasible (`f < 0`) points in `[a, b]`,
/// given `fa = f(a) >= 0` and `fb = f(b) < 0`, by Brent's method (inverse quadratic
/// interpolation and secant steps, safeguarded by bisection). Stops when the bracket is shorter
/// than `tol * max(|a|, |b|, 1) + abs_tol`, or after `max_iter` evaluations. Returns the
/// bracket `(feasible, infeasible)`.
#[allow(clippy::too_many_arguments)]
pub fn boundary<E>(
    f: &mut dyn FnMut(Real) -> Result<Real, E>,
    a: Real,
    fa: Real,
    b: Real,
    fb: Real,
    tol: Real,
    abs_tol: Real,
    max_iter: usize,
) -> Result<(Real, Real), E> {
    // Classic zeroin on g = f, tracking the bracket [b, c] with a sign change.
    let (mut a, mut fa, mut b, mut fb) = (a, fa, b, fb);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    // Keep the last feasible / infeasible points seen.
    let (mut feas, mut infeas) = if fa >= 0.0 { (a, b) } else { (b, a) };
    for _ in 0..max_iter {
        if (fb < 0.0) == (fc < 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 =
            2.0 * Real::EPSILON * b.abs() + 0.5 * (tol * b.abs().max(c.abs()).max(1.0) + abs_tol);
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            break;
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            let min1 = 3.0 * xm * q - (tol1 * q).abs();
            let min2 = (e * q).abs();
            if 2.0 * p < min1.min(min2) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b)?;
        if !fb.is_finite() {
            fb = if fb > 0.0 { Real::MAX } else { -Real::MAX };
        }
        if fb >= 0.0 {
            if (b - infeas).abs() < (feas - infeas).abs() {
                feas = b;
            }
        } else if (b - feas).abs() < (infeas - feas).abs() {
            infeas = b;
        }
    }
    Ok((feas, infeas))
}

/// Finds the boundary between feasible (`f >= 0`, below) and infeasible (`f < 0`, above) points
/// of a nearly linear margin `f`, starting from two points `(x0, f0)` and `(x1, f1)` (any
/// signs; `f = None` means infeasible without a value): secant steps until a bracket of relative
/// width `tol` is found, Brent's method on a wider bracket once one is known. Returns
/// `Some((feasible, infeasible))`, or `None` if no feasible point turned up within `max_iter`
/// evaluations.
#[allow(clippy::too_many_arguments)]
pub fn secant_boundary<E>(
    f: &mut dyn FnMut(Real) -> Result<Option<Real>, E>,
    x0: Real,
    f0: Option<Real>,
    x1: Real,
    f1: Option<Real>,
    tol: Real,
    max_iter: usize,
) -> Result<Option<(Real, Real)>, E> {
    let val = |v: Option<Real>| v.unwrap_or(-Real::MAX);
    let mut feas: Option<(Real, Real)> = None;
    let mut infeas: Option<(Real, Real)> = None;
    let note = |x: Real,
                v: Option<Real>,
                feas: &mut Option<(Real, Real)>,
                infeas: &mut Option<(Real, Real)>| match v {
        Some(fv) if fv >= 0.0 => {
            if feas.is_none_or(|(a, _)| x > a) {
                *feas = Some((x, fv));
            }
        }
        _ => {
            if infeas.is_none_or(|(b, _)| x < b) {
                *infeas = Some((x, val(v)));
            }
        }
    };
    note(x0, f0, &mut feas, &mut infeas);
    note(x1, f1, &mut feas, &mut infeas);
    let (mut pa, mut fa, mut pb, mut fb) = (x0, f0, x1, f1);
    for _ in 0..max_iter {
        if let (Some((a, va)), Some((b, vb))) = (feas, infeas)
            && a < b
        {
            let width = tol * a.abs().max(b.abs()).max(1.0);
            if b - a <= width {
                return Ok(Some((a, b)));
            }
            // A secant estimate from the latest points; Brent if it leaves the bracket.
            let guess = match (fa, fb) {
                (Some(u), Some(v)) if u != v => pb - v * (pb - pa) / (v - u),
                _ => Real::NAN,
            };
            if !(guess > a && guess < b) {
                let mut g = |x: Real| -> Result<Real, E> { Ok(val(f(x)?)) };
                return boundary(&mut g, a, va, b, vb, tol, 0.0, 200).map(Some);
            }
            // Probe just beyond the estimate on the side it is likely wrong, to close the
            // bracket in one step when the estimate is accurate.
            let fg = f(guess)?;
            note(guess, fg, &mut feas, &mut infeas);
            let probe = match fg {
                Some(v) if v >= 0.0 => guess + width,
                _ => guess - width,
            };
            if probe > a && probe < b {
                let fp = f(probe)?;
                note(probe, fp, &mut feas, &mut infeas);
            }
            pa = pb;
            fa = fb;
            pb = guess;
            fb = fg;
            continue;
        }
        // No bracket yet: extrapolate with the secant (or step away).
        let next = match (fa, fb) {
            (Some(u), Some(v)) if u != v && (pb - pa) != 0.0 => pb - v * (pb - pa) / (v - u),
            _ => {
                if let Some((a, _)) = feas {
                    a + (a.abs() * 1e-3).max(1e-9)
                } else {
                    0.5 * (pa + pb)
                }
            }
        };
        if !next.is_finite() {
            return Ok(None);
        }
        let fnx = f(next)?;
        note(next, fnx, &mut feas, &mut infeas);
        pa = pb;
        fa = fb;
        pb = next;
        fb = fnx;
    }
    Ok(match (feas, infeas) {
        (Some((a, _)), Some((b, _))) => Some((a, b)),
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_boundary_of_a_kinked_function() {
        // Feasible for x <= 0.3: piecewise linear with a kink at 0.1.
        let mut count = 0;
        let mut f = |x: Real| -> Result<Real, ()> {
            count += 1;
            Ok(if x < 0.1 {
                1.0 - 2.0 * x
            } else {
                0.8 * (0.3 - x) / 0.2
            })
        };
        let (a, b) = boundary(&mut f, 0.0, 1.0, 1.0, -2.8, 1e-13, 0.0, 100).unwrap();
        // The secant lands on the root exactly (f = 0 counts as feasible).
        assert!(a <= 0.3 && 0.3 - a < 1e-12 && b > 0.3, "{a} {b}");
        assert!(count < 20, "{count} evaluations");
    }

    #[test]
    fn handles_huge_negative_values_beyond_a_cliff() {
        let mut f = |x: Real| -> Result<Real, ()> { Ok(if x <= 0.7 { 0.7 - x } else { -1e300 }) };
        let (a, b) = boundary(&mut f, 0.0, 0.7, 1.0, -1e300, 1e-12, 0.0, 200).unwrap();
        assert!(a <= 0.7 && (0.7 - a) < 1e-11 && b > 0.7, "{a} {b}");
    }
}
