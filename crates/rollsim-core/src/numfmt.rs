//! Short, readable numbers in messages: `1e300`, not 301 digits.

use std::fmt;

/// Displays an `f64` in short form: plain decimals for magnitudes in
/// \[1e-3, 1e6) (`0.25`, `-5`, `123456.7`), scientific otherwise (`1e300`,
/// `-1.5e-9`, `4e9`); `NaN`, `inf` and `-inf` as such.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Short(pub f64);

impl fmt::Display for Short {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v == 0.0 || !v.is_finite() || (1e-3..1e6).contains(&a) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// Displays a computed `f64` (an eigenvalue, a step bound) rounded to four
/// significant digits in the form of [`Short`]: `4.569e-4`, `6192`, `1.5`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sig(pub f64);

impl fmt::Display for Sig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if v == 0.0 || !v.is_finite() {
            return write!(f, "{v}");
        }
        let a = v.abs();
        if (1e-3..1e6).contains(&a) {
            let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
            let s = format!("{v:.decimals$}");
            let s = if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                s
            };
            f.write_str(&s)
        } else {
            let s = format!("{v:.3e}");
            let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
            let m = if m.contains('.') {
                m.trim_end_matches('0').trim_end_matches('.')
            } else {
                m
            };
            write!(f, "{m}e{e}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Short, Sig};

    #[test]
    fn computed_numbers_have_four_digits() {
        assert_eq!(Sig(4.568848846491608e-4).to_string(), "4.569e-4");
        assert_eq!(Sig(6192.115129729033).to_string(), "6192");
        assert_eq!(Sig(-3.8342298862130895e7).to_string(), "-3.834e7");
        assert_eq!(Sig(999999.9999999999).to_string(), "1000000");
        assert_eq!(Sig(1.5).to_string(), "1.5");
        assert_eq!(Sig(0.004578269975502409).to_string(), "0.004578");
        assert_eq!(Sig(1e300).to_string(), "1e300");
    }

    #[test]
    fn huge_and_tiny_numbers_are_short() {
        assert_eq!(Short(1e300).to_string(), "1e300");
        assert_eq!(Short(-1e300).to_string(), "-1e300");
        assert_eq!(Short(1.5e-9).to_string(), "1.5e-9");
        assert_eq!(Short(4e9).to_string(), "4e9");
        assert_eq!(Short(-5.0).to_string(), "-5");
        assert_eq!(Short(0.25).to_string(), "0.25");
        assert_eq!(Short(123456.7).to_string(), "123456.7");
        assert_eq!(Short(0.0).to_string(), "0");
        assert_eq!(Short(f64::NAN).to_string(), "NaN");
    }
}
