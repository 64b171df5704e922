//! Numbers in messages: a value a user wrote (or a mutation made), shown so it can be read.

use crate::Real;
use std::fmt;

/// Shows a number in error messages: plain (`{}`, Rust's shortest form that reads back to the
/// same value) between 1e-4 and 1e9 in magnitude, in exponent form outside (`-1e300`, not
/// three hundred digits), and `NaN`, `inf`, `-inf` as such.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Number(pub Real);

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v.is_finite() && a != 0.0 && !(1e-4..1e9).contains(&a) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Number;

    #[test]
    fn huge_and_tiny_values_use_the_exponent_form() {
        assert_eq!(Number(-1e300).to_string(), "-1e300");
        assert_eq!(
            Number(9.223372036854776e18).to_string(),
            "9.223372036854776e18"
        );
        assert_eq!(Number(1e-300).to_string(), "1e-300");
        assert_eq!(Number(0.5).to_string(), "0.5");
        assert_eq!(Number(-87.0).to_string(), "-87");
        assert_eq!(Number(0.0).to_string(), "0");
        assert_eq!(Number(f64::NAN).to_string(), "NaN");
        assert_eq!(Number(f64::NEG_INFINITY).to_string(), "-inf");
    }
}
