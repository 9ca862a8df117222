//! Colours, line styles, fonts and tick placement shared by the chart kinds.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::style::RGBColor;

/// A colour as 8-bit red, green and blue.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    pub(crate) fn to_plotters(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }

    /// Relative luminance in `[0, 1]` (sRGB weights, no gamma), to pick a legible overlay.
    pub fn luminance(self) -> f64 {
        (0.2126 * f64::from(self.0) + 0.7152 * f64::from(self.1) + 0.0722 * f64::from(self.2))
            / 255.0
    }
}

/// How a series' line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LineStyle {
    #[default]
    Solid,
    Dashed,
    Dotted,
    DashDot,
    LongDash,
}

impl LineStyle {
    /// The styles in the order [`crate::plot::LineChart::distinguish`] hands them out.
    pub const ALL: [LineStyle; 5] = [
        LineStyle::Solid,
        LineStyle::Dashed,
        LineStyle::Dotted,
        LineStyle::DashDot,
        LineStyle::LongDash,
    ];

    /// The SVG dash array (empty for a solid line).
    pub fn dash_array(self) -> &'static str {
        match self {
            LineStyle::Solid => "",
            LineStyle::Dashed => "10 6",
            LineStyle::Dotted => "2 4",
            LineStyle::DashDot => "12 4 2 4",
            LineStyle::LongDash => "22 6",
        }
    }
}

/// The Okabe–Ito colour-blind-friendly palette, ordered for contrast on white
/// (its yellow comes last: it is faint on a white background).
pub const PALETTE: [Rgb; 8] = [
    Rgb(0x00, 0x72, 0xB2), // blue
    Rgb(0xD5, 0x5E, 0x00), // vermillion
    Rgb(0x00, 0x9E, 0x73), // bluish green
    Rgb(0xCC, 0x79, 0xA7), // reddish purple
    Rgb(0xE6, 0x9F, 0x00), // orange
    Rgb(0x56, 0xB4, 0xE9), // sky blue
    Rgb(0x00, 0x00, 0x00), // black
    Rgb(0xF0, 0xE4, 0x42), // yellow
];

/// The palette's colour for the `index`-th series (wrapping round).
pub fn palette(index: usize) -> Rgb {
    PALETTE[index % PALETTE.len()]
}

/// Light grey for infeasible cells: outside the colour map's hues.
pub const INFEASIBLE: Rgb = Rgb(0xD9, 0xD9, 0xD9);

/// Anchors of the viridis colour map at `k / 8`, `k = 0..=8`.
const VIRIDIS: [Rgb; 9] = [
    Rgb(68, 1, 84),
    Rgb(71, 45, 123),
    Rgb(59, 82, 139),
    Rgb(44, 114, 142),
    Rgb(33, 145, 140),
    Rgb(40, 174, 128),
    Rgb(94, 201, 98),
    Rgb(173, 220, 48),
    Rgb(253, 231, 37),
];

/// The viridis-like colour map: `t` in `[0, 1]` (clamped; NaN maps to 0) from dark purple
/// through blue and green to yellow, linearly interpolated between nine anchors.
pub fn viridis(t: f64) -> Rgb {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let s = t * (VIRIDIS.len() - 1) as f64;
    let k = (s.floor() as usize).min(VIRIDIS.len() - 2);
    let f = s - k as f64;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + (f64::from(q) - f64::from(p)) * f).round() as u8;
    Rgb(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

pub(crate) const FONT: &str = "sans-serif";

/// The plotters font size for text `size` px high: its SVG backend writes `size / 1.24`.
pub(crate) fn px(size: f64) -> f64 {
    size * 1.24
}
pub(crate) const TITLE_SIZE: f64 = 22.0;
pub(crate) const DESC_SIZE: f64 = 16.0;
pub(crate) const TICK_SIZE: f64 = 14.0;
pub(crate) const LEGEND_SIZE: f64 = 14.0;
/// Height of the band at the top that holds the title.
pub(crate) const TITLE_BAND: u32 = 40;

/// A conservative width of `text` at `size` px in a sans-serif font (wider than
/// plotters' own estimate, which is too narrow for most fonts).
pub(crate) fn text_width(text: &str, size: f64) -> i32 {
    (0.6 * size * text.chars().count() as f64).ceil() as i32
}

/// The title's font size: the normal size, shrunk (not below 14 px) to fit `width`.
pub(crate) fn title_size(title: &str, width: u32) -> f64 {
    let avail = f64::from(width.saturating_sub(20));
    let need = f64::from(text_width(title, TITLE_SIZE));
    if need <= avail {
        TITLE_SIZE
    } else {
        (TITLE_SIZE * avail / need).floor().max(14.0)
    }
}

/// Tick values at a 1-2-5 step inside `[lo, hi]`, at most `max_n` of them (at least 2 where
/// the range allows), and the number of decimals that shows the step exactly.
pub(crate) fn nice_ticks(lo: f64, hi: f64, max_n: usize) -> (Vec<f64>, usize) {
    nice_ticks_from(lo, hi, max_n, 0.0)
}

/// [`nice_ticks`] with a step of at least `min_step` (a power of ten, or 0 for none): with 1,
/// whole numbers only (the 1-2-5 steps from 1 on are whole).
pub(crate) fn nice_ticks_from(lo: f64, hi: f64, max_n: usize, min_step: f64) -> (Vec<f64>, usize) {
    let span = hi - lo;
    if !span.is_finite() || span <= 0.0 {
        return (vec![lo], 2);
    }
    let max_n = max_n.max(2);
    let mut step = 10f64
        .powf((span / max_n as f64).log10().floor())
        .max(min_step);
    let count = |step: f64| ((hi / step).floor() - (lo / step).ceil()) as i64 + 1;
    let mut k = 0;
    while count(step) > max_n as i64 {
        step *= [2.0, 2.5, 2.0][k % 3]; // 1 -> 2 -> 5 -> 10
        k += 1;
    }
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    let ticks = (first..=last).map(|n| n as f64 * step).collect();
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    (ticks, decimals.min(9))
}

/// A tick label: fixed decimals, no "-0".
pub(crate) fn format_tick(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// A linear f64 axis with given tick values (plotters' `with_key_points` loses the f64
/// formatter, so the axes carry their own ticks).
#[derive(Debug, Clone)]
pub(crate) struct TickAxis {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
}

impl TickAxis {
    pub fn new(lo: f64, hi: f64, ticks: Vec<f64>) -> Self {
        Self { lo, hi, ticks }
    }
}

impl Ranged for TickAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        // As plotters maps its own f64 ranges.
        let t = (v - self.lo) / (self.hi - self.lo);
        let len = f64::from(limit.1 - limit.0);
        if !t.is_finite() {
            return (limit.0 + limit.1) / 2;
        }
        if len >= 0.0 {
            limit.0 + (len * t + 1e-3).floor() as i32
        } else {
            limit.0 + (len * t - 1e-3).ceil() as i32
        }
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_ends_and_middle() {
        assert_eq!(viridis(0.0), Rgb(68, 1, 84));
        assert_eq!(viridis(1.0), Rgb(253, 231, 37));
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(viridis(0.5), Rgb(33, 145, 140));
        // Luminance rises monotonically along the ramp (a perceptual map's key property).
        let lum: Vec<f64> = (0..=100)
            .map(|k| viridis(k as f64 / 100.0).luminance())
            .collect();
        assert!(lum.windows(2).all(|w| w[1] >= w[0] - 1e-9), "{lum:?}");
    }

    #[test]
    fn palette_is_distinct_and_wraps() {
        for (a, ca) in PALETTE.iter().enumerate() {
            for cb in &PALETTE[a + 1..] {
                assert_ne!(ca, cb);
            }
        }
        assert_eq!(palette(0), palette(PALETTE.len()));
    }

    #[test]
    fn ticks_are_nice() {
        let (t, d) = nice_ticks(0.0, 1.0, 6);
        assert_eq!(t.len(), 6);
        assert_eq!(d, 1);
        assert_eq!(format_tick(t[3], d), "0.6");
        let (t, d) = nice_ticks(-0.37, 2445.0, 8);
        assert!(t.len() <= 8 && t.len() >= 2, "{t:?}");
        assert_eq!(d, 0);
        assert_eq!(t[0], 0.0);
        let (t, _) = nice_ticks(1.0, 34.0, 10);
        assert!(t.len() <= 10 && t.len() >= 4, "{t:?}");
        assert_eq!(format_tick(-0.0001, 2), "0.00");
    }
}
