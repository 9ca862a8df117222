//! Sub-pixel data layers.
//!
//! plotters hands its backends integer pixels (`BackendCoord = (i32, i32)`), so every curve it
//! draws is rounded to whole pixels: a staircase when zoomed. The charts therefore let
//! plotters draw the frame, the ticks and the text, and write the data (curves, iso-lines,
//! markers, legend samples) themselves as SVG elements with coordinates to 1/100 px. To keep
//! plotters' drawing order (a legend box above the curves, say), each data layer is first drawn
//! as a placeholder `<text>` element whose content is a unique token, then spliced in place of
//! that element once plotters has finished ([`Layers::splice`]).

use std::fmt::Write;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::frame::PlotError;
use super::style::{FONT, Rgb};

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// Data layers waiting to replace their placeholders.
#[derive(Default)]
pub(crate) struct Layers {
    fragments: Vec<String>,
}

fn token(k: usize) -> String {
    format!("pmb-layer-{k}")
}

impl Layers {
    /// Draws a placeholder for `fragment` (SVG elements) at this point of plotters' drawing
    /// order.
    pub fn add(&mut self, root: &Area<'_>, fragment: String) -> Result<(), PlotError> {
        let font = (FONT, 10.0)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Top));
        root.draw_text(&token(self.fragments.len()), &font, (0, 0))?;
        self.fragments.push(fragment);
        Ok(())
    }

    /// Replaces every placeholder of `svg` by its layer.
    pub fn splice(self, mut svg: String) -> Result<String, PlotError> {
        for (k, fragment) in self.fragments.into_iter().enumerate() {
            let needle = format!("\n{}\n</text>", token(k));
            let missing = || PlotError::Drawing(format!("data layer {k} lost its placeholder"));
            let at = svg.find(&needle).ok_or_else(missing)?;
            let start = svg[..at].rfind("<text").ok_or_else(missing)?;
            svg.replace_range(start..at + needle.len(), &fragment);
        }
        Ok(svg)
    }
}

/// A number for an SVG attribute: two decimals, trailing zeros dropped.
pub(crate) fn n(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// Data to pixels without rounding: the linear map through two points plotters placed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PxMap {
    /// `(data, pixel)` at the low and high end of each axis.
    pub x: ((f64, f64), (f64, f64)),
    pub y: ((f64, f64), (f64, f64)),
}

impl PxMap {
    /// The map of a chart whose data ranges `x`, `y` plotters drew at the pixels `lo`
    /// (data `(x.0, y.0)`) and `hi` (data `(x.1, y.1)`).
    pub fn new(x: (f64, f64), y: (f64, f64), lo: (i32, i32), hi: (i32, i32)) -> Self {
        Self {
            x: ((x.0, f64::from(lo.0)), (x.1, f64::from(hi.0))),
            y: ((y.0, f64::from(lo.1)), (y.1, f64::from(hi.1))),
        }
    }

    pub fn pixel(&self, p: (f64, f64)) -> (f64, f64) {
        let lin = |((d0, p0), (d1, p1)): ((f64, f64), (f64, f64)), v: f64| {
            if d1 == d0 {
                0.5 * (p0 + p1)
            } else {
                p0 + (v - d0) / (d1 - d0) * (p1 - p0)
            }
        };
        (lin(self.x, p.0), lin(self.y, p.1))
    }
}

/// A colour as SVG `#RRGGBB`.
pub(crate) fn hex(c: Rgb) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// A polyline through pixel points. `dash` is an SVG dash array (empty: solid).
pub(crate) fn polyline(
    out: &mut String,
    pts: &[(f64, f64)],
    color: Rgb,
    width: f64,
    opacity: f64,
    dash: &str,
) {
    if pts.is_empty() {
        return;
    }
    let _ = write!(
        out,
        "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-opacity=\"{}\" stroke-linejoin=\"round\"",
        hex(color),
        n(width),
        n(opacity)
    );
    if !dash.is_empty() {
        let _ = write!(out, " stroke-dasharray=\"{dash}\"");
    }
    out.push_str(" points=\"");
    for (k, p) in pts.iter().enumerate() {
        if k > 0 {
            out.push(' ');
        }
        let _ = write!(out, "{},{}", n(p.0), n(p.1));
    }
    out.push_str("\"/>\n");
}

/// Marker shapes that tell overlapping curves apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shape {
    Circle,
    Square,
    TriangleUp,
    Diamond,
    TriangleDown,
    Plus,
    Cross,
}

impl Shape {
    pub const ALL: [Shape; 7] = [
        Shape::Circle,
        Shape::Square,
        Shape::TriangleUp,
        Shape::Diamond,
        Shape::TriangleDown,
        Shape::Plus,
        Shape::Cross,
    ];
}

/// A marker of `shape` centred at the pixel `c`, radius `r`, filled with `color` and edged in
/// white (the strokes of a plus or a cross in `color`).
pub(crate) fn marker(out: &mut String, shape: Shape, c: (f64, f64), r: f64, color: Rgb) {
    let (x, y) = c;
    let path = |pts: &[(f64, f64)]| {
        let mut d = String::new();
        for (k, p) in pts.iter().enumerate() {
            let _ = write!(
                d,
                "{}{},{} ",
                if k == 0 { "M" } else { "L" },
                n(x + p.0 * r),
                n(y + p.1 * r)
            );
        }
        d.push('Z');
        d
    };
    let filled = |out: &mut String, d: String| {
        let _ = writeln!(
            out,
            "<path d=\"{d}\" fill=\"{}\" stroke=\"#FFFFFF\" stroke-width=\"1\"/>",
            hex(color)
        );
    };
    match shape {
        Shape::Circle => {
            let _ = writeln!(
                out,
                "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{}\" stroke=\"#FFFFFF\" stroke-width=\"1\"/>",
                n(x),
                n(y),
                n(r),
                hex(color)
            );
        }
        Shape::Square => filled(
            out,
            path(&[(-0.85, -0.85), (0.85, -0.85), (0.85, 0.85), (-0.85, 0.85)]),
        ),
        Shape::TriangleUp => filled(out, path(&[(0.0, -1.15), (1.0, 0.6), (-1.0, 0.6)])),
        Shape::TriangleDown => filled(out, path(&[(0.0, 1.15), (1.0, -0.6), (-1.0, -0.6)])),
        Shape::Diamond => filled(
            out,
            path(&[(0.0, -1.2), (1.05, 0.0), (0.0, 1.2), (-1.05, 0.0)]),
        ),
        Shape::Plus | Shape::Cross => {
            let a = if shape == Shape::Plus {
                [(-1.1, 0.0), (1.1, 0.0), (0.0, -1.1), (0.0, 1.1)]
            } else {
                [(-0.8, -0.8), (0.8, 0.8), (-0.8, 0.8), (0.8, -0.8)]
            };
            let _ = writeln!(
                out,
                "<path d=\"M{},{} L{},{} M{},{} L{},{}\" stroke=\"{}\" stroke-width=\"2.2\" fill=\"none\"/>",
                n(x + a[0].0 * r),
                n(y + a[0].1 * r),
                n(x + a[1].0 * r),
                n(y + a[1].1 * r),
                n(x + a[2].0 * r),
                n(y + a[2].1 * r),
                n(x + a[3].0 * r),
                n(y + a[3].1 * r),
                hex(color)
            );
        }
    }
}

/// Points at fractions `(k + phase) / count` of the polyline's length, `k = 0..count`.
pub(crate) fn along(pts: &[(f64, f64)], count: usize, phase: f64) -> Vec<(f64, f64)> {
    let seg: Vec<f64> = pts
        .windows(2)
        .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
        .collect();
    let total: f64 = seg.iter().sum();
    if pts.len() < 2 || total <= 0.0 {
        return pts.first().copied().into_iter().collect();
    }
    let mut out = Vec::with_capacity(count);
    let (mut k, mut acc) = (0usize, 0.0);
    for i in 0..count {
        let target = total * (i as f64 + phase) / count as f64;
        while k + 1 < seg.len() && acc + seg[k] < target {
            acc += seg[k];
            k += 1;
        }
        let t = if seg[k] > 0.0 {
            ((target - acc) / seg[k]).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (a, b) = (pts[k], pts[k + 1]);
        out.push((a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t));
    }
    out
}

/// Text with a white halo, centred at the pixel `c`.
pub(crate) fn halo_text(out: &mut String, text: &str, c: (f64, f64), size: f64) {
    let w = 0.6 * size * text.chars().count() as f64 + 4.0;
    let h = size + 2.0;
    let _ = writeln!(
        out,
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" rx=\"2\" fill=\"#FFFFFF\" fill-opacity=\"0.8\"/>",
        n(c.0 - 0.5 * w),
        n(c.1 - 0.5 * h),
        n(w),
        n(h)
    );
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"{}\" dy=\"0.35em\" text-anchor=\"middle\" font-family=\"{FONT}\" font-size=\"{}\" fill=\"#000000\">{}</text>",
        n(c.0),
        n(c.1),
        n(size),
        text.replace('&', "&amp;").replace('<', "&lt;")
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(n(1.0), "1");
        assert_eq!(n(1.256), "1.26");
        assert_eq!(n(-0.001), "0");
        assert_eq!(n(12.5), "12.5");
    }

    #[test]
    fn points_along_a_line() {
        let p = along(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)], 4, 0.5);
        assert_eq!(p, vec![(2.5, 0.0), (7.5, 0.0), (10.0, 2.5), (10.0, 7.5)]);
    }
}
