//! Numbers in messages: readable at every magnitude (never 300 digits for `1e300`), and the
//! time of an event with enough digits to place it (`t = 0.0831 s`, `t = 3.316e-7 s`).

use core::fmt;

/// A value as the user would type it: the shortest round-trip decimal between `1e-4` and
/// `1e15` in magnitude, exponent notation outside (`1e308`, `-2.5e-12`), `0` for zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v == 0.0 {
            f.write_str("0")
        } else if !v.is_finite() || (1e-4..1e15).contains(&a) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// A time (or any quantity of order one) to four decimals, or to four significant digits
/// when it is smaller than `1e-3` or at least `1e6` in magnitude; `0` for zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fixed4(pub f64);

impl fmt::Display for Fixed4 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v == 0.0 {
            f.write_str("0")
        } else if !v.is_finite() || (1e-3..1e6).contains(&a) {
            write!(f, "{v:.4}")
        } else {
            write!(f, "{v:.3e}")
        }
    }
}

/// A value with a fixed number of decimals (`Dec(1294.9106, 2)` is `1294.91`, `Dec(1e-13, 2)`
/// is `0.00`), in exponent form with four significant digits from `1e9` in magnitude up, so
/// that no number is printed wider than its decimals plus ten characters (`Dec(1e80, 2)` is
/// `1.000e80`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dec(pub f64, pub usize);

impl fmt::Display for Dec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (v, d) = (self.0, self.1);
        let a = v.abs();
        if !v.is_finite() || a < 1e9 {
            write!(f, "{v:.d$}")
        } else {
            write!(f, "{v:.3e}")
        }
    }
}

/// A number in a readable table with `.1` decimals (`Fix(v, d)`), as `{:.d$}` prints it, but in exponent
/// form (four significant digits) where that would mislead: from `1e9` in magnitude up (no
/// 150-digit `--vx 1e150`), and for a value other than 0 that would print as zero (`--max-force
/// 1e-300` is not `0.0 N`). Width and alignment (`{:>7}`) apply to the whole.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fix(pub f64, pub usize);

impl fmt::Display for Fix {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (v, d) = (self.0, self.1);
        let a = v.abs();
        let shown_as_zero = a < 0.5 * 10f64.powi(-(d as i32));
        let text = if v.is_finite() && v != 0.0 && (a >= 1e9 || shown_as_zero) {
            format!("{v:.3e}")
        } else {
            format!("{v:.d$}")
        };
        f.pad(&text)
    }
}

/// A number for a CSV cell, the one form every CSV of pmb uses: the shortest text that reads
/// back to the same `f64`, `{}` (Rust's shortest round-trip digits) or `{:e}` whichever is
/// shorter (`3`, `0.1`, `2.440930940203324e-13`, not `0.0000000000002440930940203324`), and
/// an empty cell for a value that is not finite (never `NaN` in a file).
pub fn csv_num(v: f64) -> String {
    if !v.is_finite() {
        return String::new();
    }
    let plain = format!("{v}");
    let sci = format!("{v:e}");
    if sci.len() < plain.len() { sci } else { plain }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_numbers_read_back_exactly_and_stay_short() {
        for v in [
            3.0,
            0.1,
            -2.5e-13,
            1e300,
            123456.789,
            1e-4,
            f64::MIN_POSITIVE,
            1.0 / 3.0,
        ] {
            let text = csv_num(v);
            assert_eq!(text.parse::<f64>().unwrap(), v, "{text}");
            assert!(text.len() <= format!("{v}").len(), "{text}");
        }
        assert_eq!(csv_num(3.0), "3");
        assert_eq!(csv_num(2.440930940203324e-13), "2.440930940203324e-13");
        assert_eq!(csv_num(f64::NAN), "");
        assert_eq!(csv_num(f64::INFINITY), "");
    }

    #[test]
    fn magnitudes_stay_short() {
        assert_eq!(Num(1e308).to_string(), "1e308");
        assert_eq!(Num(-1e-300).to_string(), "-1e-300");
        assert_eq!(Num(3.0).to_string(), "3");
        assert_eq!(Num(-0.5).to_string(), "-0.5");
        assert_eq!(Num(0.0).to_string(), "0");
        assert_eq!(Fixed4(0.0831234).to_string(), "0.0831");
        assert_eq!(Fixed4(3.3161e-7).to_string(), "3.316e-7");
        assert_eq!(Fixed4(0.0).to_string(), "0");
        assert_eq!(Fixed4(-0.3249).to_string(), "-0.3249");
        assert_eq!(Dec(1294.91059, 2).to_string(), "1294.91");
        assert_eq!(Dec(0.0, 2).to_string(), "0.00");
        assert_eq!(Dec(1e80, 2).to_string(), "1.000e80");
        assert_eq!(Dec(-2.5e-12, 5).to_string(), "-0.00000");
        assert_eq!(Dec(-3.2e12, 1).to_string(), "-3.200e12");
    }

    #[test]
    fn fixed_decimals_never_hide_a_magnitude() {
        assert_eq!(Fix(1731.8123, 1).to_string(), "1731.8");
        assert_eq!(Fix(1e-300, 1).to_string(), "1.000e-300");
        assert_eq!(Fix(0.04, 1).to_string(), "4.000e-2");
        assert_eq!(Fix(0.05, 1).to_string(), "0.1");
        assert_eq!(Fix(0.0, 2).to_string(), "0.00");
        assert_eq!(Fix(1e150, 4).to_string(), "1.000e150");
        assert_eq!(Fix(-2.5e9, 1).to_string(), "-2.500e9");
        assert_eq!(format!("{:>9}", Fix(3.25, 2)), "     3.25");
        assert_eq!(format!("{:>9}", Fix(1e-20, 2)), "1.000e-20");
    }
}
