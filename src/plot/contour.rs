//! Contour maps of a sweep: a filled heat map of the grid's cells, iso-lines by marching
//! squares over the feasible cells, a colour bar, infeasible cells in grey.

use std::collections::{HashMap, VecDeque};

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use std::fmt::Write;

use super::frame::{Frame, PlotError};
use super::layer::{Layers, PxMap, along, halo_text, hex, n, polyline};
use super::line::{PxRect, draw_marker, draw_title, x_ticks};
use super::style::{
    self, DESC_SIZE, FONT, INFEASIBLE, Rgb, TICK_SIZE, TITLE_BAND, TickAxis, format_tick,
    nice_ticks, px, text_width, viridis,
};

/// Values on a rectangular grid: `values[j * xs.len() + i]` is at `(xs[i], ys[j])`;
/// `None` marks an infeasible point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Grid {
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub values: Vec<Option<f64>>,
}

impl Grid {
    /// The grid of `f(x, y)` over `xs` x `ys`, row-major (x fastest).
    pub fn from_fn(xs: Vec<f64>, ys: Vec<f64>, mut f: impl FnMut(f64, f64) -> Option<f64>) -> Self {
        let values = ys
            .iter()
            .flat_map(|&y| xs.iter().map(move |&x| (x, y)))
            .map(|(x, y)| f(x, y))
            .collect();
        Self { xs, ys, values }
    }

    /// The value at `(xs[i], ys[j])`: `None` where infeasible, not finite or out of range.
    pub fn get(&self, i: usize, j: usize) -> Option<f64> {
        if i >= self.xs.len() || j >= self.ys.len() {
            return None;
        }
        self.values
            .get(j * self.xs.len() + i)
            .copied()
            .flatten()
            .filter(|v| v.is_finite())
    }

    /// Checks the grid's shape and values; returns the smallest and largest feasible value.
    pub fn check(&self) -> Result<(f64, f64), PlotError> {
        let (nx, ny) = (self.xs.len(), self.ys.len());
        if nx < 2 || ny < 2 {
            return Err(PlotError::GridTooSmall { xs: nx, ys: ny });
        }
        for (axis, v) in [("x", &self.xs), ("y", &self.ys)] {
            if let Some(index) =
                (0..v.len()).find(|&k| !v[k].is_finite() || (k > 0 && v[k] <= v[k - 1]))
            {
                return Err(PlotError::GridAxis { axis, index });
            }
        }
        if self.values.len() != nx * ny {
            return Err(PlotError::GridShape {
                expected: nx * ny,
                found: self.values.len(),
            });
        }
        let mut range = (f64::INFINITY, f64::NEG_INFINITY);
        for (k, v) in self.values.iter().enumerate() {
            match v {
                Some(v) if !v.is_finite() => {
                    return Err(PlotError::NonFiniteCell {
                        i: k % nx,
                        j: k / nx,
                    });
                }
                Some(v) => range = (range.0.min(*v), range.1.max(*v)),
                None => {}
            }
        }
        if range.0 > range.1 {
            return Err(PlotError::AllInfeasible);
        }
        Ok(range)
    }
}

/// A heat map with iso-lines.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ContourMap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// The colour bar's description, with its unit, e.g. `"max leg force (N)"`.
    pub value_label: String,
    pub grid: Grid,
    /// At most how many iso-lines: at round values (1-2-5 steps, or 1-2-5 per decade on a
    /// log scale) strictly inside the feasible values' range, each labelled with its value
    /// (0: none).
    pub levels: usize,
    /// How values map to colours.
    pub scale: ColorScale,
    /// Marked points `(x, y, label)`, e.g. the optima, each a ring with its label beside it
    /// (the labels placed off each other).
    pub markers: Vec<(f64, f64, String)>,
    /// Cells drawn washed out, in grid order (`j * nx + i`; empty: none), e.g. those a
    /// limit leaves out, with their legend entry.
    pub shaded: Vec<bool>,
    /// The legend entry of the shaded cells.
    pub shaded_label: String,
}

impl ContourMap {
    /// A map with 8 iso-lines and no marker.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        value_label: impl Into<String>,
        grid: Grid,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            value_label: value_label.into(),
            grid,
            levels: 8,
            scale: ColorScale::Auto,
            markers: Vec::new(),
            shaded: Vec::new(),
            shaded_label: String::new(),
        }
    }

    /// Washes out the cells of `mask` (grid order, `j * nx + i`), `label` their legend entry.
    pub fn with_shaded(mut self, mask: Vec<bool>, label: impl Into<String>) -> Self {
        self.shaded = mask;
        self.shaded_label = label.into();
        self
    }

    pub fn with_marker(mut self, x: f64, y: f64, label: impl Into<String>) -> Self {
        self.markers.push((x, y, label.into()));
        self
    }

    /// The scale [`ColorScale::Auto`] resolves to for feasible values in `[lo, hi]`.
    pub fn resolved_scale(&self, lo: f64, hi: f64) -> ColorScale {
        match self.scale {
            ColorScale::Auto if lo > 0.0 && hi > 10.0 * lo => ColorScale::Log,
            ColorScale::Auto => ColorScale::Linear,
            s => s,
        }
    }

    /// The iso-line values: at most `levels` round values strictly between `lo` and `hi`
    /// (1-2-5 steps on a linear scale; 1, 2, 5 times a power of ten on a log scale, thinned to
    /// 1 and 3, then 1, where too many), with the decimals that print them.
    pub fn level_values(&self, lo: f64, hi: f64) -> Vec<f64> {
        if self.levels == 0 || hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            return Vec::new();
        }
        let inside = |v: &f64| *v > lo && *v < hi;
        match self.resolved_scale(lo, hi) {
            ColorScale::Log if lo > 0.0 => {
                let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
                for mantissas in [&[1.0, 2.0, 5.0][..], &[1.0, 3.0], &[1.0]] {
                    let v: Vec<f64> = (k0..=k1)
                        .flat_map(|k| mantissas.iter().map(move |m| m * 10f64.powi(k)))
                        .filter(inside)
                        .collect();
                    if v.len() <= self.levels {
                        return v;
                    }
                }
                Vec::new()
            }
            _ => {
                let mut n = self.levels + 2;
                loop {
                    let v: Vec<f64> = nice_ticks(lo, hi, n).0.into_iter().filter(inside).collect();
                    if v.len() <= self.levels || n <= 2 {
                        return v;
                    }
                    n -= 1;
                }
            }
        }
    }
}

/// How a contour map's values map to colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ColorScale {
    /// Log where the feasible values are positive and span more than a decade, else linear.
    #[default]
    Auto,
    Linear,
    /// Colour by the logarithm of the value (positive values only).
    Log,
}

/// A value label with about three significant digits.
fn value_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor() as i32;
    let decimals = (2 - mag).clamp(0, 9) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The iso-lines `f = level` of the grid by marching squares, as polylines in data
/// coordinates (a closed loop repeats its first point at the end). Squares with an
/// infeasible or non-finite corner are skipped, so lines end at infeasible regions; a saddle
/// square is resolved by the mean of its corners.
pub fn iso_lines(grid: &Grid, level: f64) -> Vec<Vec<(f64, f64)>> {
    let (nx, ny) = (grid.xs.len(), grid.ys.len());
    if nx < 2 || ny < 2 || grid.values.len() != nx * ny || !level.is_finite() {
        return Vec::new();
    }
    // Edge keys: 2 * (j * nx + i) is the edge (i, j)-(i + 1, j); plus 1, (i, j)-(i, j + 1).
    let h_key = |i: usize, j: usize| 2 * (j * nx + i);
    let v_key = |i: usize, j: usize| 2 * (j * nx + i) + 1;
    let mut segments: Vec<(usize, usize)> = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let (Some(c0), Some(c1), Some(c2), Some(c3)) = (
                grid.get(i, j),
                grid.get(i + 1, j),
                grid.get(i + 1, j + 1),
                grid.get(i, j + 1),
            ) else {
                continue;
            };
            // Corners counter-clockwise; edge k joins corner k and corner k + 1.
            let c = [c0, c1, c2, c3];
            let edges = [h_key(i, j), v_key(i + 1, j), h_key(i, j + 1), v_key(i, j)];
            let above = c.map(|v| v >= level);
            let crossed: Vec<usize> = (0..4).filter(|&k| above[k] != above[(k + 1) % 4]).collect();
            match crossed.len() {
                2 => segments.push((edges[crossed[0]], edges[crossed[1]])),
                4 => {
                    // Saddle: the corners on the other side from the centre are cut off.
                    let centre = 0.25 * (c0 + c1 + c2 + c3) >= level;
                    for m in (0..4).filter(|&m| above[m] != centre) {
                        segments.push((edges[(m + 3) % 4], edges[m]));
                    }
                }
                _ => {}
            }
        }
    }
    let point = |key: usize| -> (f64, f64) {
        let (i, j) = ((key / 2) % nx, (key / 2) / nx);
        let (i1, j1) = if key.is_multiple_of(2) {
            (i + 1, j)
        } else {
            (i, j + 1)
        };
        let (a, b) = (
            grid.get(i, j).unwrap_or(level),
            grid.get(i1, j1).unwrap_or(level),
        );
        let t = if b != a {
            ((level - a) / (b - a)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        (
            grid.xs[i] + t * (grid.xs[i1] - grid.xs[i]),
            grid.ys[j] + t * (grid.ys[j1] - grid.ys[j]),
        )
    };
    chain(&segments)
        .into_iter()
        .map(|keys| keys.into_iter().map(point).collect())
        .collect()
}

/// Joins segments that share an edge key into maximal polylines of keys.
fn chain(segments: &[(usize, usize)]) -> Vec<Vec<usize>> {
    let mut at: HashMap<usize, Vec<usize>> = HashMap::new();
    for (s, &(a, b)) in segments.iter().enumerate() {
        at.entry(a).or_default().push(s);
        at.entry(b).or_default().push(s);
    }
    let mut used = vec![false; segments.len()];
    let next = |end: usize, used: &mut Vec<bool>| -> Option<usize> {
        let s = *at.get(&end)?.iter().find(|&&s| !used[s])?;
        used[s] = true;
        let (a, b) = segments[s];
        Some(if a == end { b } else { a })
    };
    let mut lines = Vec::new();
    for s0 in 0..segments.len() {
        if used[s0] {
            continue;
        }
        used[s0] = true;
        let mut line = VecDeque::from([segments[s0].0, segments[s0].1]);
        while let Some(k) = next(*line.back().unwrap_or(&0), &mut used) {
            line.push_back(k);
        }
        while let Some(k) = next(*line.front().unwrap_or(&0), &mut used) {
            line.push_front(k);
        }
        lines.push(line.into());
    }
    lines
}

/// Cell boundaries: midway between grid values, half a spacing beyond the ends.
fn cell_edges(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    let mut e = Vec::with_capacity(n + 1);
    e.push(v[0] - 0.5 * (v[1] - v[0]));
    e.extend(v.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

/// The cells as SVG rectangles between the pixel edges `px_x`, `px_y` (`nx + 1`, `ny + 1`
/// of them), in grid order: `(i, j)` is the `(j * nx + i)`-th.
fn cells_svg(
    nx: usize,
    ny: usize,
    px_x: &[f64],
    px_y: &[f64],
    color_at: &dyn Fn(usize, usize) -> Rgb,
) -> String {
    let mut out = String::with_capacity(nx * ny * 64);
    out.push_str("<g class=\"pmb-cells\" stroke=\"none\">\n");
    for j in 0..ny {
        let (y0, y1) = (px_y[j].min(px_y[j + 1]), px_y[j].max(px_y[j + 1]));
        for i in 0..nx {
            let (x0, x1) = (px_x[i].min(px_x[i + 1]), px_x[i].max(px_x[i + 1]));
            let _ = writeln!(
                out,
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"/>",
                n(x0),
                n(y0),
                n(x1 - x0),
                n(y1 - y0),
                hex(color_at(i, j))
            );
        }
    }
    out.push_str("</g>\n");
    out
}

/// The shaded cells of `mask` (grid order) as white rectangles at [`SHADE_OPACITY`] over
/// the cells, between the same pixel edges as [`cells_svg`].
fn shade_svg(nx: usize, ny: usize, px_x: &[f64], px_y: &[f64], mask: &[bool]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<g class=\"pmb-shaded\" stroke=\"none\" fill=\"#FFFFFF\" fill-opacity=\"{SHADE_OPACITY}\">"
    );
    for j in 0..ny {
        let (y0, y1) = (px_y[j].min(px_y[j + 1]), px_y[j].max(px_y[j + 1]));
        for i in 0..nx {
            if !mask.get(j * nx + i).copied().unwrap_or(false) {
                continue;
            }
            let (x0, x1) = (px_x[i].min(px_x[i + 1]), px_x[i].max(px_x[i + 1]));
            let _ = writeln!(
                out,
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>",
                n(x0),
                n(y0),
                n(x1 - x0),
                n(y1 - y0)
            );
        }
    }
    out.push_str("</g>\n");
    out
}

/// Above this many cells a map's cells are one embedded PNG image instead of a rectangle
/// each (a 661 x 661 map would be 437k rectangles, tens of MB of SVG); axes, iso-lines,
/// labels and markers stay vector.
pub const RASTER_CELLS: usize = 40_000;
/// The raster's pixels per SVG pixel (sharp when zoomed in twice).
const RASTER_SCALE: usize = 2;

/// The cells as one `<image>` over the pixel edges `px_x` (increasing), `px_y` (decreasing:
/// `j = 0` at the bottom): each raster pixel takes the colour of the cell under its centre,
/// washed out where `shaded` says so, as [`shade_svg`] would draw it.
fn cells_raster(
    px_x: &[f64],
    px_y: &[f64],
    color_at: &dyn Fn(usize, usize) -> Rgb,
    shaded: &dyn Fn(usize, usize) -> bool,
) -> Result<String, PlotError> {
    use base64::Engine as _;
    let (nx, ny) = (px_x.len() - 1, px_y.len() - 1);
    let (left, top) = (px_x[0].min(px_x[nx]), px_y[0].min(px_y[ny]));
    let (w, h) = ((px_x[nx] - px_x[0]).abs(), (px_y[0] - px_y[ny]).abs());
    let (pw, ph) = (w as usize * RASTER_SCALE, h as usize * RASTER_SCALE);
    if pw == 0 || ph == 0 {
        return Err(PlotError::Drawing(
            "a map's plotting area has no pixels".into(),
        ));
    }
    let k = RASTER_SCALE as f64;
    let mut rgb = Vec::with_capacity(pw * ph * 3);
    for v in 0..ph {
        let y = top + (v as f64 + 0.5) / k;
        // Edges below `y` (larger pixel y) come first: cell j spans px_y[j + 1]..px_y[j].
        let j = px_y.partition_point(|&e| e > y).clamp(1, ny) - 1;
        for u in 0..pw {
            let x = left + (u as f64 + 0.5) / k;
            let i = px_x.partition_point(|&e| e <= x).clamp(1, nx) - 1;
            let Rgb(r, g, b) = color_at(i, j);
            let c = [r, g, b].map(|c| {
                if shaded(i, j) {
                    let white = 255.0 * SHADE_OPACITY + f64::from(c) * (1.0 - SHADE_OPACITY);
                    white.round() as u8
                } else {
                    c
                }
            });
            rgb.extend_from_slice(&c);
        }
    }
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, pw as u32, ph as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Best);
        let mut writer = enc
            .write_header()
            .map_err(|e| PlotError::Drawing(format!("raster cells: {e}")))?;
        writer
            .write_image_data(&rgb)
            .map_err(|e| PlotError::Drawing(format!("raster cells: {e}")))?;
    }
    Ok(format!(
        "<image class=\"pmb-cells-raster\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" style=\"image-rendering:pixelated\" href=\"data:image/png;base64,{}\"/>\n",
        n(left),
        n(top),
        n(w),
        n(h),
        base64::engine::general_purpose::STANDARD.encode(&bytes)
    ))
}

/// How far a shaded cell is washed out (the white overlay's opacity).
const SHADE_OPACITY: f64 = 0.65;

/// The colour bar's share of the width: gap, bar, ticks, rotated description.
const BAR: u32 = 22;

/// Draws `map` as an SVG image of `width` x `height` pixels.
///
/// Refuses a malformed grid (fewer than 2 values on an axis, an axis not strictly
/// increasing, a wrong number of values, a non-finite feasible value), a grid with no
/// feasible cell, and a marker that is not finite or lies outside the grid.
pub fn contour_map_svg(map: &ContourMap, width: u32, height: u32) -> Result<String, PlotError> {
    let grid = &map.grid;
    let (vmin, vmax) = grid.check()?;
    let xe = cell_edges(&grid.xs);
    let ye = cell_edges(&grid.ys);
    let (nx, ny) = (grid.xs.len(), grid.ys.len());
    let x = (xe[0], xe[nx]);
    let y = (ye[0], ye[ny]);
    for (mx, my, label) in &map.markers {
        if !(mx.is_finite() && my.is_finite()) {
            return Err(PlotError::NonFiniteMarker {
                label: label.clone(),
            });
        }
        if !(x.0..=x.1).contains(mx) || !(y.0..=y.1).contains(my) {
            return Err(PlotError::MarkerOutsideGrid {
                label: label.clone(),
            });
        }
    }
    let any_infeasible = grid.values.iter().any(Option::is_none);
    debug_assert!(map.shaded.is_empty() || map.shaded.len() == grid.values.len());
    let any_shaded = map.shaded.iter().any(|&s| s);

    // The colour bar's range and ticks (a constant field gets a small range round it).
    let (c0, c1) = if vmax > vmin {
        (vmin, vmax)
    } else {
        let d = (0.05 * vmin.abs()).max(1e-9);
        (vmin - d, vmax + d)
    };
    let bar_height = f64::from(height.saturating_sub(TITLE_BAND + 80));
    let max_ticks = ((bar_height / 45.0) as usize).clamp(2, 10);
    let log = map.resolved_scale(vmin, vmax) == ColorScale::Log && vmin > 0.0;
    // Colours (and the bar's axis) are linear in `tr(v)`: v itself, or log10 v.
    let tr = |v: f64| if log { v.log10() } else { v };
    let (c_ticks, c_labels): (Vec<f64>, Vec<String>) = if log {
        let mut probe = map.clone();
        probe.scale = ColorScale::Log;
        probe.levels = max_ticks;
        let ends = [c0, c1];
        let mut v = probe.level_values(c0 * (1.0 - 1e-12), c1 * (1.0 + 1e-12));
        if v.len() < 2 {
            v = ends.to_vec();
        }
        (
            v.iter().map(|&v| v.log10()).collect(),
            v.iter().map(|&v| value_label(v)).collect(),
        )
    } else {
        let (t, d) = nice_ticks(c0, c1, max_ticks);
        let labels = t.iter().map(|&v| format_tick(v, d)).collect();
        (t, labels)
    };
    let c_tick_width = c_labels
        .iter()
        .map(|l| text_width(l, TICK_SIZE))
        .max()
        .unwrap_or(0)
        .max(0) as u32;
    let bar_labels = c_tick_width + 12 + DESC_SIZE as u32 + 14;
    let legend_width = 20
        + text_width("infeasible", TICK_SIZE).max(if any_shaded {
            text_width(&map.shaded_label, TICK_SIZE)
        } else {
            0
        }) as u32
        + 8;
    let bar_area = 14 + (BAR + bar_labels).max(legend_width);
    let main_width = width.saturating_sub(bar_area);

    // The main chart's frame: y ticks sized to their labels.
    let mut y_tick_width = 40;
    let mut layout = None;
    for _ in 0..3 {
        let frame = Frame::new(main_width, height, y_tick_width, 10);
        let (pw, ph) = frame.check()?;
        let yt = nice_ticks(y.0, y.1, ((ph / 55.0) as usize).clamp(4, 10));
        let widest =
            yt.0.iter()
                .map(|&v| text_width(&format_tick(v, yt.1), TICK_SIZE))
                .max()
                .unwrap_or(0);
        let done = widest == y_tick_width;
        layout = Some((frame, x_ticks(x, pw, 0.0), yt));
        if done {
            break;
        }
        y_tick_width = widest;
    }
    let Some((frame, xt, yt)) = layout else {
        return Err(PlotError::TooSmall { width, height });
    };
    let levels = map.level_values(vmin, vmax);
    let t_of = |v: f64| {
        if vmax > vmin {
            (tr(v) - tr(vmin)) / (tr(vmax) - tr(vmin))
        } else {
            0.5
        }
    };
    let value_desc = if log {
        format!("{}, log scale", map.value_label)
    } else {
        map.value_label.clone()
    };
    // Iso-lines in black over the light part of the ramp, white over the dark part.
    let line_color = |v: f64| {
        if viridis(t_of(v)).luminance() > 0.45 {
            (super::style::Rgb(0, 0, 0), 0.8)
        } else {
            (super::style::Rgb(255, 255, 255), 0.9)
        }
    };

    let mut svg = String::new();
    let mut layers = Layers::default();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        draw_title(&root, &map.title, width)?;
        let (_, body) = root.split_vertically(TITLE_BAND);
        let (main, side) = body.split_horizontally(main_width);

        let (xd, yd) = (xt.1, yt.1);
        let mut cc = ChartBuilder::on(&main)
            .margin_top(frame.margin_top)
            .margin_right(frame.margin_right)
            .margin_bottom(frame.margin_bottom)
            .margin_left(frame.margin_left)
            .x_label_area_size(frame.x_area)
            .y_label_area_size(frame.y_area)
            .build_cartesian_2d(
                TickAxis::new(x.0, x.1, xt.0.clone()),
                TickAxis::new(y.0, y.1, yt.0.clone()),
            )?;
        cc.configure_mesh()
            .disable_mesh()
            .x_desc(map.x_label.as_str())
            .y_desc(map.y_label.as_str())
            .label_style((FONT, px(TICK_SIZE)))
            .axis_desc_style((FONT, px(DESC_SIZE)))
            .x_label_formatter(&|v| format_tick(*v, xd))
            .y_label_formatter(&|v| format_tick(*v, yd))
            .axis_style(BLACK.mix(0.75))
            .draw()?;
        let pxmap = PxMap::new(
            x,
            y,
            cc.backend_coord(&(x.0, y.0)),
            cc.backend_coord(&(x.1, y.1)),
        );
        // The cells, one rectangle each in grid order (x fastest), edges at whole pixels so
        // that neighbours tile without seams.
        let color_at = |i: usize, j: usize| match grid.get(i, j) {
            Some(v) => viridis(t_of(v)),
            None => INFEASIBLE,
        };
        let px_x: Vec<f64> = xe
            .iter()
            .map(|&v| pxmap.pixel((v, y.0)).0.round())
            .collect();
        let px_y: Vec<f64> = ye
            .iter()
            .map(|&v| pxmap.pixel((x.0, v)).1.round())
            .collect();
        if nx * ny > RASTER_CELLS {
            let shaded = |i: usize, j: usize| map.shaded.get(j * nx + i).copied().unwrap_or(false);
            layers.add(&root, cells_raster(&px_x, &px_y, &color_at, &shaded)?)?;
        } else {
            layers.add(&root, cells_svg(nx, ny, &px_x, &px_y, &color_at))?;
            if any_shaded {
                layers.add(&root, shade_svg(nx, ny, &px_x, &px_y, &map.shaded))?;
            }
        }
        // Iso-lines with sub-pixel coordinates (see `layer`), each labelled with its value
        // at the middle of its longer pieces.
        let mut lines_svg = String::new();
        let mut labels_svg = String::new();
        for &level in &levels {
            let (color, opacity) = line_color(level);
            let mut pieces: Vec<Vec<(f64, f64)>> = iso_lines(grid, level)
                .into_iter()
                .map(|l| l.into_iter().map(|p| pxmap.pixel(p)).collect())
                .collect();
            for p in &pieces {
                polyline(&mut lines_svg, p, color, 1.6, opacity, "");
            }
            let length = |p: &Vec<(f64, f64)>| {
                p.windows(2)
                    .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
                    .sum::<f64>()
            };
            pieces.sort_by(|a, b| length(b).total_cmp(&length(a)));
            for p in pieces.iter().take(2).filter(|p| length(p) > 90.0) {
                if let Some(&at) = along(p, 1, 0.5).first() {
                    halo_text(&mut labels_svg, &value_label(level), at, 12.0);
                }
            }
        }
        lines_svg.push_str(&labels_svg);
        layers.add(&root, lines_svg)?;
        let (xr, yr) = cc.plotting_area().get_pixel_range();
        // Frame the heat map.
        root.draw(&Rectangle::new(
            [(xr.start, yr.start), (xr.end, yr.end)],
            BLACK.mix(0.75).stroke_width(1),
        ))?;
        // The markers' labels keep off each other's boxes and rings.
        let mut taken: Vec<PxRect> = Vec::new();
        let rings: Vec<(i32, i32)> = map
            .markers
            .iter()
            .map(|(mx, my, _)| cc.backend_coord(&(*mx, *my)))
            .collect();
        for ((_, _, label), &at) in map.markers.iter().zip(&rings) {
            let plot = (xr.start, yr.start, xr.end, yr.end);
            let fill = style::PALETTE[1].to_plotters();
            let score = |r: PxRect| {
                let overlaps = |t: &PxRect| r.0 < t.2 && t.0 < r.2 && r.1 < t.3 && t.1 < r.3;
                let ring = |c: &(i32, i32)| overlaps(&(c.0 - 7, c.1 - 7, c.0 + 7, c.1 + 7));
                taken.iter().filter(|t| overlaps(t)).count()
                    + rings.iter().filter(|c| ring(c)).count()
            };
            let placed = draw_marker(&root, at, label, plot, (WHITE, fill), &score)?;
            taken.extend(placed);
        }

        // The colour bar, as tall as the plotting area.
        let mut bar = ChartBuilder::on(&side)
            .margin_top(frame.margin_top)
            .margin_bottom(frame.margin_bottom + frame.x_area)
            .margin_left(14)
            .margin_right(bar_area - 14 - BAR - bar_labels)
            .set_label_area_size(LabelAreaPosition::Right, bar_labels)
            .build_cartesian_2d(0.0..1.0, TickAxis::new(tr(c0), tr(c1), c_ticks.clone()))?;
        let tick_label = |v: &f64| {
            c_ticks
                .iter()
                .position(|t| (t - v).abs() <= 1e-12 * (1.0 + t.abs()))
                .map_or_else(String::new, |k| c_labels[k].clone())
        };
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(value_desc.as_str())
            .label_style((FONT, px(TICK_SIZE)))
            .axis_desc_style((FONT, px(DESC_SIZE)))
            .y_label_formatter(&tick_label)
            .axis_style(BLACK.mix(0.75))
            .draw()?;
        let steps = 128;
        bar.draw_series((0..steps).map(|k| {
            let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            let v = |s: f64| tr(c0) + (tr(c1) - tr(c0)) * s;
            let t = if vmax > vmin { 0.5 * (a + b) } else { 0.5 };
            Rectangle::new(
                [(0.0, v(a)), (1.0, v(b))],
                viridis(t).to_plotters().filled(),
            )
        }))?;
        for &level in &levels {
            let (color, opacity) = line_color(level);
            bar.draw_series(std::iter::once(PathElement::new(
                vec![(0.0, tr(level)), (1.0, tr(level))],
                color.to_plotters().mix(opacity).stroke_width(2),
            )))?;
        }
        let (bx, by) = bar.plotting_area().get_pixel_range();
        root.draw(&Rectangle::new(
            [(bx.start, by.start), (bx.end, by.end)],
            BLACK.mix(0.75).stroke_width(1),
        ))?;
        // A legend entry below the bar: a square of `fills` drawn in order, framed, and its
        // label.
        let entry = |y0: i32, fills: &[ShapeStyle], label: &str| -> Result<(), PlotError> {
            let x0 = bx.start;
            let square = [(x0, y0), (x0 + 16, y0 + 16)];
            for fill in fills {
                root.draw(&Rectangle::new(square, *fill))?;
            }
            root.draw(&Rectangle::new(square, BLACK.mix(0.5).stroke_width(1)))?;
            let font = (FONT, px(TICK_SIZE))
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Left, VPos::Center));
            root.draw_text(label, &font, (x0 + 22, y0 + 8))?;
            Ok(())
        };
        if any_infeasible {
            entry(
                by.end + 16,
                &[INFEASIBLE.to_plotters().filled()],
                "infeasible",
            )?;
        }
        if any_shaded {
            // Below the infeasible entry where there is one: a mid colour washed out as the
            // cells are.
            entry(
                by.end + if any_infeasible { 40 } else { 16 },
                &[
                    viridis(0.5).to_plotters().filled(),
                    WHITE.mix(SHADE_OPACITY).filled(),
                ],
                &map.shaded_label,
            )?;
        }
        root.present()?;
    }
    layers.splice(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
            .collect()
    }

    fn bowl(n: usize) -> Grid {
        let v = linspace(-2.0, 2.0, n);
        Grid::from_fn(v.clone(), v, |x, y| Some(x * x + y * y))
    }

    /// A raster's placement in the SVG: x, y, width, height.
    type Placement = (f64, f64, f64, f64);
    /// Decoded RGB pixels: width, height, bytes.
    type Pixels = (usize, usize, Vec<u8>);

    /// The `<image>` tag of a raster map, its placement and the decoded RGB pixels.
    fn raster_of(svg: &str) -> (Placement, Pixels) {
        use base64::Engine as _;
        let start = svg
            .find("<image class=\"pmb-cells-raster\"")
            .expect("a raster");
        let tag = &svg[start..start + svg[start..].find("/>").unwrap()];
        let attr = |k: &str| -> f64 {
            let key = format!(" {k}=\"");
            let a = tag.find(&key).unwrap() + key.len();
            tag[a..a + tag[a..].find('"').unwrap()].parse().unwrap()
        };
        let data = tag.split("base64,").nth(1).unwrap().trim_end_matches('"');
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(data)
            .unwrap();
        let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        buf.truncate(info.buffer_size());
        (
            (attr("x"), attr("y"), attr("width"), attr("height")),
            (info.width as usize, info.height as usize, buf),
        )
    }

    #[test]
    fn a_large_map_is_one_raster_whose_pixels_are_its_cells_colours() {
        // 260 x 250 cells (above RASTER_CELLS): a linear ramp in x, the left tenth infeasible
        // and a band of rows washed out. Each cell's centre pixel has the cell's colour.
        let (nx, ny) = (260, 250);
        let grid = Grid::from_fn(linspace(0.0, 1.0, nx), linspace(0.0, 1.0, ny), |x, _| {
            (x >= 0.1).then_some(1.0 + x)
        });
        let values: Vec<Option<f64>> = grid.values.clone();
        let (vmin, vmax) = (1.0 + grid.xs[26], 2.0);
        let shaded: Vec<bool> = (0..nx * ny)
            .map(|k| (100..120).contains(&(k / nx)))
            .collect();
        let mut map = ContourMap::new("ramp", "x", "y", "v", grid).with_shaded(shaded, "left out");
        map.scale = ColorScale::Linear;
        map.levels = 0;
        let svg = contour_map_svg(&map, 900, 640).unwrap();
        assert!(!svg.contains("pmb-cells\""), "no rectangle per cell");
        assert!(svg.len() < 400_000, "{} bytes", svg.len());
        let ((x0, y0, w, h), (pw, ph, rgb)) = raster_of(&svg);
        assert_eq!((pw, ph), ((w * 2.0) as usize, (h * 2.0) as usize));
        for (i, j) in [
            (0, 0),
            (25, 3),
            (26, 40),
            (130, 110),
            (259, 249),
            (200, 100),
            (77, 119),
        ] {
            // The cell's centre in SVG pixels (y grows downward, j = 0 at the bottom).
            let cx = x0 + (i as f64 + 0.5) * w / nx as f64;
            let cy = y0 + h - (j as f64 + 0.5) * h / ny as f64;
            let (u, v) = (((cx - x0) * 2.0) as usize, ((cy - y0) * 2.0) as usize);
            let px = &rgb[(v * pw + u) * 3..][..3];
            let mut want = match values[j * nx + i] {
                Some(v) => viridis((v - vmin) / (vmax - vmin)),
                None => INFEASIBLE,
            };
            if (100..120).contains(&j) {
                let wash = |c: u8| {
                    (255.0 * SHADE_OPACITY + f64::from(c) * (1.0 - SHADE_OPACITY)).round() as u8
                };
                want = Rgb(wash(want.0), wash(want.1), wash(want.2));
            }
            assert_eq!(px, [want.0, want.1, want.2], "cell ({i}, {j})");
        }
        // A small map keeps its rectangles.
        let small = ContourMap::new("bowl", "x", "y", "v", bowl(41));
        let svg = contour_map_svg(&small, 900, 640).unwrap();
        assert!(svg.contains("pmb-cells\"") && !svg.contains("<image"));
    }

    #[test]
    fn unit_circle_by_marching_squares() {
        let n = 41;
        let h = 4.0 / (n - 1) as f64;
        let lines = iso_lines(&bowl(n), 1.0);
        assert_eq!(lines.len(), 1, "one closed loop");
        let line = &lines[0];
        assert!(line.len() > 20);
        assert_eq!(line.first(), line.last(), "closed");
        for &(x, y) in line {
            let r = x.hypot(y);
            assert!((r - 1.0).abs() < h, "point ({x}, {y}) at r = {r}");
        }
        // It goes all the way round.
        let angles: Vec<f64> = line.iter().map(|p| p.1.atan2(p.0)).collect();
        let max_gap = {
            let mut a = angles.clone();
            a.sort_by(f64::total_cmp);
            a.push(a[0] + std::f64::consts::TAU);
            a.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max)
        };
        assert!(max_gap < 0.3, "{max_gap}");
    }

    #[test]
    fn iso_lines_stop_at_infeasible_cells() {
        // The left half infeasible: the unit circle becomes an open arc on the right.
        let v = linspace(-2.0, 2.0, 41);
        let grid = Grid::from_fn(v.clone(), v, |x, y| (x > 0.0).then_some(x * x + y * y));
        let lines = iso_lines(&grid, 1.0);
        assert_eq!(lines.len(), 1);
        let line = &lines[0];
        assert_ne!(line.first(), line.last());
        assert!(line.iter().all(|p| p.0 > 0.0));
        assert!(iso_lines(&grid, 100.0).is_empty());
    }

    #[test]
    fn saddle_squares_give_two_segments() {
        // f = x y on a 2 x 2 grid: a saddle in its one square.
        let g = Grid::from_fn(vec![-1.0, 1.0], vec![-1.0, 1.0], |x, y| Some(x * y));
        let lines = iso_lines(&g, 0.5);
        assert_eq!(lines.len(), 2);
        assert!(lines.iter().all(|l| l.len() == 2));
    }

    #[test]
    fn svg_has_title_labels_bar_and_infeasible_legend() {
        let v = linspace(1.0, 34.0, 34);
        let grid = Grid::from_fn(v.clone(), v, |a, b| {
            (a + b < 60.0)
                .then_some(0.24 + 0.001 * (a - 12.0).powi(2) + 0.0005 * (b - 20.0).powi(2))
        });
        let mut map = ContourMap::new(
            "Cost of transport",
            "attack angle (deg)",
            "velocity angle (deg)",
            "COT (-)",
            grid,
        )
        .with_marker(12.0, 20.0, "minimum");
        map.levels = 6;
        let svg = contour_map_svg(&map, 800, 600).unwrap();
        assert!(svg.contains("<svg"));
        for text in [
            "Cost of transport",
            "attack angle (deg)",
            "velocity angle (deg)",
            "COT (-)",
            "minimum",
            "infeasible",
        ] {
            assert!(svg.contains(text), "missing {text}");
        }
        // All feasible: no "infeasible" legend entry.
        map.grid = bowl(11);
        map.markers.clear();
        let svg = contour_map_svg(&map, 800, 600).unwrap();
        assert!(!svg.contains("infeasible"));
    }

    #[test]
    fn level_values_are_interior_and_round() {
        let mut map = ContourMap::new("t", "x", "y", "v", Grid::default());
        map.levels = 3;
        assert_eq!(map.level_values(0.0, 4.0), vec![1.0, 2.0, 3.0]);
        assert!(map.level_values(1.0, 1.0).is_empty());
        let v = map.level_values(0.1, 0.5);
        assert_eq!(v.len(), 3);
        assert!((v[1] - 0.3).abs() < 1e-12, "{v:?}");
        map.levels = 8;
        // More than a decade: a log scale, 1-2-5 per decade.
        assert_eq!(map.resolved_scale(833.0, 25_000.0), ColorScale::Log);
        assert_eq!(
            map.level_values(833.0, 25_000.0),
            vec![1000.0, 2000.0, 5000.0, 10_000.0, 20_000.0]
        );
        assert_eq!(map.resolved_scale(-1.0, 25_000.0), ColorScale::Linear);
        assert_eq!(value_label(0.0440), "0.044");
        assert_eq!(value_label(1128.2), "1128");
    }

    #[test]
    fn bad_grids_are_refused() {
        let map = |grid: Grid| ContourMap::new("t", "x", "y", "v", grid);
        let svg = |grid: Grid| contour_map_svg(&map(grid), 600, 400);
        let xs = vec![0.0, 1.0, 2.0];
        let ys = vec![0.0, 1.0];
        assert_eq!(
            svg(Grid {
                xs: xs.clone(),
                ys: ys.clone(),
                values: vec![Some(1.0); 5],
            }),
            Err(PlotError::GridShape {
                expected: 6,
                found: 5
            })
        );
        assert_eq!(
            svg(Grid {
                xs: xs.clone(),
                ys: ys.clone(),
                values: vec![None; 6],
            }),
            Err(PlotError::AllInfeasible)
        );
        let mut values = vec![Some(1.0); 6];
        values[4] = Some(f64::NAN);
        assert_eq!(
            svg(Grid {
                xs: xs.clone(),
                ys: ys.clone(),
                values,
            }),
            Err(PlotError::NonFiniteCell { i: 1, j: 1 })
        );
        assert_eq!(
            svg(Grid {
                xs: vec![0.0, 2.0, 1.0],
                ys: ys.clone(),
                values: vec![Some(1.0); 6],
            }),
            Err(PlotError::GridAxis {
                axis: "x",
                index: 2
            })
        );
        assert_eq!(
            svg(Grid {
                xs: vec![0.0],
                ys: ys.clone(),
                values: vec![Some(1.0); 2],
            }),
            Err(PlotError::GridTooSmall { xs: 1, ys: 2 })
        );
        let ok = Grid {
            xs,
            ys,
            values: vec![Some(1.0); 6],
        };
        // A constant field draws (no iso-lines).
        assert!(svg(ok.clone()).is_ok());
        assert_eq!(
            contour_map_svg(&map(ok.clone()).with_marker(9.0, 0.5, "far"), 600, 400),
            Err(PlotError::MarkerOutsideGrid {
                label: "far".into()
            })
        );
        assert_eq!(
            contour_map_svg(&map(ok).with_marker(f64::NAN, 0.5, "nan"), 600, 400),
            Err(PlotError::NonFiniteMarker {
                label: "nan".into()
            })
        );
    }
}
