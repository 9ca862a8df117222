//! Ranges as the studies take them on the command line: a grid `A:B:STEP` and a bracket
//! `LO:HI`.
//!
//! A grid `A:B:STEP` (`A <= B`, `STEP > 0`, decimal values allowed) keeps both ends whatever
//! the step ([`GRID_RULE`]): `A` first, then `A + k STEP` while it lies below `B` by more
//! than `1e-9 STEP`, then `B` itself. A last step that falls short of `B` still ends at `B`
//! (`1:2:0.6` is `1, 1.6, 2`; `1:2:0.3` is `1, 1.3, 1.6, 1.9, 2`; `-30:10:100` is `-30, 10`),
//! and a grid point within `1e-9 STEP` of `B` is `B` exactly (`0.1:0.3:0.1` ends at 0.3
//! despite decimal rounding; `1:34:1` is 34 points). Points are computed as `A + k STEP` (no
//! accumulated rounding), rounded to 15 significant digits (so decimal grids print as typed).

use core::fmt;
use pmb_core::numfmt::Num;

/// Points within this fraction of a step of `B` count as `B` (decimal rounding only).
pub const ON_GRID_TOLERANCE: f64 = 1e-9;
/// The rule in words, as README "Command line" and `summary.json` state it.
pub const GRID_RULE: &str =
    "A, then A + k STEP while below B by more than 1e-9 STEP, then B: both ends always included";
/// The most points a grid may have (a typo such as `0:1:1e-9` is refused, not run).
pub const MAX_POINTS: usize = 1_000_000;

/// Why a range was refused. The message says what is allowed; the caller names the flag.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RangeError(pub String);

impl fmt::Display for RangeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RangeError {}

/// An inclusive grid `A:B:STEP`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// First value `A`.
    pub start: f64,
    /// Last value `B` (included).
    pub stop: f64,
    /// Step, `> 0`.
    pub step: f64,
    len: usize,
}

impl Grid {
    /// A validated grid from its three numbers.
    pub fn new(start: f64, stop: f64, step: f64) -> Result<Grid, RangeError> {
        let shown = format!("{}:{}:{}", Num(start), Num(stop), Num(step));
        if !(start.is_finite() && stop.is_finite() && step.is_finite()) {
            return Err(RangeError(format!(
                "`{shown}`: A, B and STEP must be finite numbers"
            )));
        }
        if start > stop {
            return Err(RangeError(format!(
                "`{shown}`: A must not exceed B (write the range upward, A:B:STEP with A <= B)"
            )));
        }
        if step <= 0.0 {
            return Err(RangeError(format!("`{shown}`: STEP must be positive")));
        }
        let span = (stop - start) / step;
        // `A + k STEP` for every k below `span - tol`, then `B`; `A` alone when `A = B`.
        let inner = (span - ON_GRID_TOLERANCE).ceil().max(0.0);
        if inner >= MAX_POINTS as f64 {
            return Err(RangeError(format!(
                "`{shown}`: more than {MAX_POINTS} points (use a larger STEP)"
            )));
        }
        let len = inner as usize + 1;
        Ok(Grid {
            start,
            stop,
            step,
            len,
        })
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a grid has at least its start.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The `k`-th point: `A + k STEP`, and `B` for the last one.
    pub fn value(&self, k: usize) -> f64 {
        if k + 1 == self.len {
            return self.stop;
        }
        // Rounded to 15 significant digits: `-7.4 + 18 * 0.01` is -7.22, not -7.220000000000001.
        let v = self.start + k as f64 * self.step;
        let v = format!("{v:.14e}").parse().unwrap_or(v);
        v.min(self.stop)
    }

    /// Every point, in order.
    pub fn values(&self) -> Vec<f64> {
        (0..self.len).map(|k| self.value(k)).collect()
    }
}

impl fmt::Display for Grid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}",
            Num(self.start),
            Num(self.stop),
            Num(self.step)
        )
    }
}

/// A bracket `LO:HI` with `LO < HI`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bracket {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Bracket {
    /// A validated bracket: finite, `lo < hi`.
    pub fn new(lo: f64, hi: f64) -> Result<Bracket, RangeError> {
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(RangeError(format!(
                "`{lo}:{hi}`: LO and HI must be finite numbers"
            )));
        }
        if lo >= hi {
            return Err(RangeError(format!(
                "`{lo}:{hi}`: LO must be less than HI (a bracket LO:HI)"
            )));
        }
        Ok(Bracket { lo, hi })
    }

    /// `hi - lo`.
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }

    /// Whether `lo <= x <= hi`.
    pub fn contains(&self, x: f64) -> bool {
        (self.lo..=self.hi).contains(&x)
    }
}

impl fmt::Display for Bracket {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", Num(self.lo), Num(self.hi))
    }
}

fn number(part: &str, what: &str, text: &str, form: &str) -> Result<f64, RangeError> {
    let p = part.trim();
    if p.is_empty() {
        return Err(RangeError(format!(
            "`{text}`: {what} is missing (expected {form})"
        )));
    }
    let v: f64 = p.parse().map_err(|_| {
        RangeError(format!(
            "`{text}`: {what} `{p}` is not a number (expected {form})"
        ))
    })?;
    if !v.is_finite() {
        return Err(RangeError(format!(
            "`{text}`: {what} `{p}` is not a finite number (expected {form})"
        )));
    }
    Ok(v)
}

const GRID_FORM: &str = "A:B:STEP with A <= B and STEP > 0";
const BRACKET_FORM: &str = "LO:HI with LO < HI";

/// Parses `A:B:STEP`.
pub fn parse_grid(text: &str) -> Result<Grid, RangeError> {
    let parts: Vec<&str> = text.split(':').collect();
    if parts.len() != 3 {
        return Err(RangeError(format!(
            "`{text}`: expected {GRID_FORM} (three numbers separated by `:`)"
        )));
    }
    let a = number(parts[0], "A", text, GRID_FORM)?;
    let b = number(parts[1], "B", text, GRID_FORM)?;
    let s = number(parts[2], "STEP", text, GRID_FORM)?;
    Grid::new(a, b, s)
}

/// Parses `LO:HI`.
pub fn parse_bracket(text: &str) -> Result<Bracket, RangeError> {
    let parts: Vec<&str> = text.split(':').collect();
    if parts.len() != 2 {
        return Err(RangeError(format!(
            "`{text}`: expected {BRACKET_FORM} (two numbers separated by `:`)"
        )));
    }
    let lo = number(parts[0], "LO", text, BRACKET_FORM)?;
    let hi = number(parts[1], "HI", text, BRACKET_FORM)?;
    Bracket::new(lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids() {
        assert_eq!(parse_grid("1:34:1").unwrap().len(), 34);
        assert_eq!(parse_grid("0.5:1:0.25").unwrap().values(), [0.5, 0.75, 1.0]);
        assert_eq!(
            parse_grid("1:2:0.3").unwrap().values(),
            [1.0, 1.3, 1.6, 1.9, 2.0]
        );
        assert_eq!(
            parse_grid("1:2.1:0.4").unwrap().values(),
            [1.0, 1.4, 1.8, 2.1]
        );
        assert_eq!(parse_grid("1:2:0.6").unwrap().values(), [1.0, 1.6, 2.0]);
        assert_eq!(parse_grid("-30:10:100").unwrap().values(), [-30.0, 10.0]);
        assert_eq!(parse_grid("0.1:0.3:0.1").unwrap().values()[2], 0.3);
        assert_eq!(parse_grid("2:2:1").unwrap().values(), [2.0]);
        assert!(parse_grid("2:1:1").is_err());
        assert!(parse_grid("1:2:0").is_err());
        assert!(parse_grid("1:2").is_err());
        assert!(parse_grid("1::1").is_err());
        assert!(parse_grid("NaN:2:1").is_err());
        assert!(parse_bracket("-30:10").is_ok());
        assert!(parse_bracket("10:-30").is_err());
    }
}
