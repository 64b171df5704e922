//! Fresnel integrals `S(x) = int_0^x sin(pi t^2 / 2) dt`, `C(x) = int_0^x cos(pi t^2 / 2) dt`.
//!
//! Written here because no maintained pure-Rust crate provides them with double accuracy
//! (the clothoid blends need them). Method: the power series for `|x| <= 1.6`, and above that
//! the continued fraction of the complementary error function, `C + i S = (1 + i)/2 erf(z)` with
//! `z = sqrt(pi)/2 (1 - i) x`, evaluated by the modified Lentz algorithm. Both are accurate to a
//! few units in 1e-15 (tests compare with 20-digit reference values and with quadrature).

use crate::Real;
use nalgebra::Complex;
use std::f64::consts::PI;

/// Argument above which the continued fraction replaces the power series.
const SERIES_LIMIT: Real = 1.6;

/// The Fresnel integrals `(S(x), C(x))` with the normalization `sin(pi t^2 / 2)`,
/// `cos(pi t^2 / 2)` (so `S(inf) = C(inf) = 1/2`). Odd functions; NaN gives NaN.
pub fn fresnel(x: Real) -> (Real, Real) {
    if x.is_nan() {
        return (Real::NAN, Real::NAN);
    }
    let ax = x.abs();
    let (s, c) = if ax.is_infinite() {
        (0.5, 0.5)
    } else if ax <= SERIES_LIMIT {
        series(ax)
    } else {
        continued_fraction(ax)
    };
    if x < 0.0 { (-s, -c) } else { (s, c) }
}

/// Power series: `C = sum (-1)^n (pi/2)^(2n) x^(4n+1) / ((2n)! (4n+1))`,
/// `S = sum (-1)^n (pi/2)^(2n+1) x^(4n+3) / ((2n+1)! (4n+3))`.
fn series(x: Real) -> (Real, Real) {
    let w = 0.5 * PI * x * x; // (pi/2) x^2
    // term_k = w^k / k! * x, alternating signs in pairs.
    let mut c = 0.0;
    let mut s = 0.0;
    let mut term = x; // w^0 / 0! * x
    let mut k = 0usize;
    loop {
        let contrib = term / (2 * k + 1) as Real;
        let sign = if (k / 2).is_multiple_of(2) { 1.0 } else { -1.0 };
        if k.is_multiple_of(2) {
            c += sign * contrib;
        } else {
            s += sign * contrib;
        }
        if contrib.abs() < 1e-17 * c.abs().max(s.abs()).max(Real::MIN_POSITIVE) && k > 2 {
            break;
        }
        k += 1;
        term *= w / k as Real;
        if k > 200 {
            break;
        }
    }
    (s, c)
}

/// Continued fraction for `x > 1.6`:
/// `C + i S = (1 + i)/2 - x e^(i pi x^2 / 2) h`,
/// `h = 1 / (b_0 + a_1 / (b_1 + a_2 / (b_2 + ...)))`, `b_k = 1 + 4k - i pi x^2`,
/// `a_k = -(2k - 1)(2k)`.
fn continued_fraction(x: Real) -> (Real, Real) {
    let tiny = 1e-300;
    let pix2 = PI * x * x;
    let mut b = Complex::new(1.0, -pix2);
    let mut cc = Complex::new(1.0 / tiny, 0.0);
    let mut d = Complex::new(1.0, 0.0) / b;
    let mut h = d;
    let mut n = -1.0;
    for _ in 0..1000 {
        n += 2.0;
        let a = -n * (n + 1.0);
        b += Complex::new(4.0, 0.0);
        d = Complex::new(1.0, 0.0) / (d * a + b);
        cc = b + Complex::new(a, 0.0) / cc;
        let del = cc * d;
        h *= del;
        if (del - Complex::new(1.0, 0.0)).norm() < 1e-16 {
            break;
        }
    }
    let (sn, cs) = (0.5 * pix2).sin_cos();
    let e = Complex::new(cs, sn);
    let r = Complex::new(0.5, 0.5) - e * h * x;
    (r.im, r.re)
}
