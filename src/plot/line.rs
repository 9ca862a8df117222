//! Line charts: several labelled series, a legend in the emptiest corner, annotated points,
//! an optional equal aspect for spatial paths.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::frame::{Frame, PlotError, X_AREA, in_rect};
use super::layer::{Layers, PxMap, Shape, along, marker, polyline};
use super::style::{
    self, FONT, LEGEND_SIZE, LineStyle, Rgb, TICK_SIZE, TITLE_BAND, TickAxis, format_tick,
    nice_ticks, px, text_width,
};

/// One curve of a line chart.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// The legend's text; a series with an empty label has no legend entry.
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: LineStyle,
    /// The line's colour; `None` takes the palette's colour at the series' index.
    pub color: Option<Rgb>,
    /// Markers along the line (a few, spread evenly along its length and staggered between
    /// series), so that curves lying on top of each other stay distinguishable.
    pub marker: Option<Shape>,
    /// Markers on every data point instead (the series' shape, a circle without one): for
    /// series of discrete samples (one value per step), where the line only guides the eye.
    pub at_points: bool,
}

impl Series {
    /// A solid series in the palette's colour.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            style: LineStyle::Solid,
            color: None,
            marker: None,
            at_points: false,
        }
    }

    /// Markers on every data point ([`Series::at_points`]).
    pub fn marked_at_points(mut self) -> Self {
        self.at_points = true;
        self
    }

    pub fn with_marker(mut self, shape: Shape) -> Self {
        self.marker = Some(shape);
        self
    }

    pub fn with_style(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }

    pub fn with_color(mut self, color: Rgb) -> Self {
        self.color = Some(color);
        self
    }
}

/// A chart of curves against labelled axes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LineChart {
    pub title: String,
    /// The x axis' description, with its unit, e.g. `"time (s)"`.
    pub x_label: String,
    /// The y axis' description, with its unit.
    pub y_label: String,
    pub series: Vec<Series>,
    /// One metre (unit) is as long in x as in y: for paths in space.
    pub aspect_equal: bool,
    /// Annotated points `(x, y, label)`, drawn as rings with their label beside them.
    pub markers: Vec<(f64, f64, String)>,
    /// The x axis counts (steps, say): its ticks at whole numbers only.
    pub integer_x: bool,
}

impl LineChart {
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }

    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    pub fn with_marker(mut self, x: f64, y: f64, label: impl Into<String>) -> Self {
        self.markers.push((x, y, label.into()));
        self
    }

    /// Ticks at whole numbers only on the x axis ([`LineChart::integer_x`]).
    pub fn with_integer_x(mut self) -> Self {
        self.integer_x = true;
        self
    }

    /// Gives the `k`-th series the palette's `k`-th colour, the `k`-th line style and the
    /// `k`-th marker shape (each cycling), so that overlapping curves can be told apart by
    /// more than colour.
    pub fn distinguish(mut self) -> Self {
        for (k, s) in self.series.iter_mut().enumerate() {
            s.color = Some(style::palette(k));
            s.style = LineStyle::ALL[k % LineStyle::ALL.len()];
            s.marker = Some(Shape::ALL[k % Shape::ALL.len()]);
        }
        self
    }
}

/// Markers per series drawn by [`Series::marker`].
const MARKERS_PER_SERIES: usize = 6;
/// A marker's radius in pixels.
const MARKER_RADIUS: f64 = 4.5;

/// Draws `chart` as an SVG image of `width` x `height` pixels.
///
/// Refuses a chart without series, an empty series, and non-finite points or markers
/// (naming the series or marker).
pub fn line_chart_svg(chart: &LineChart, width: u32, height: u32) -> Result<String, PlotError> {
    validate(chart)?;
    let plan = plan(chart, width, height)?;
    render(chart, &plan)
}

fn validate(chart: &LineChart) -> Result<(), PlotError> {
    if chart.series.is_empty() {
        return Err(PlotError::NoSeries);
    }
    for s in &chart.series {
        if s.points.is_empty() {
            return Err(PlotError::EmptySeries {
                series: s.label.clone(),
            });
        }
        if let Some((index, &point)) = s
            .points
            .iter()
            .enumerate()
            .find(|(_, p)| !(p.0.is_finite() && p.1.is_finite()))
        {
            return Err(PlotError::NonFinitePoint {
                series: s.label.clone(),
                index,
                point,
            });
        }
    }
    if let Some(m) = chart
        .markers
        .iter()
        .find(|m| !(m.0.is_finite() && m.1.is_finite()))
    {
        return Err(PlotError::NonFiniteMarker { label: m.2.clone() });
    }
    Ok(())
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Corner {
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
    /// Outside the plotting area, beside it on the right (top aligned).
    Right,
    /// Outside the plotting area, under the x axis' description (centred).
    Below,
}

/// Gap between the legend box and the plotting area's border, in pixels.
const LEGEND_GAP: f64 = 8.0;
const LEGEND_ROW: i32 = 22;
const LEGEND_SAMPLE: i32 = 32;

struct Plan {
    frame: Frame,
    x: (f64, f64),
    y: (f64, f64),
    x_ticks: (Vec<f64>, usize),
    y_ticks: (Vec<f64>, usize),
    /// The legend's corner and size in pixels; `None` without labelled series.
    legend: Option<(Corner, i32, i32)>,
}

fn plan(chart: &LineChart, width: u32, height: u32) -> Result<Plan, PlotError> {
    let (x_data, y_data) = bounds(chart);
    let legend_size = legend_size(chart);
    let mut y_tick_width = 40;
    let mut attempt = 0;
    loop {
        let mut frame = Frame::new(width, height, y_tick_width, 24);
        let (mut pw, mut ph) = frame.check()?;
        let mut legend = None;
        if let Some((lw, lh)) = legend_size {
            let (mut x, mut y) = (padded(x_data), padded(y_data));
            if chart.aspect_equal {
                equalize(&mut x, &mut y, pw, ph);
            }
            let (corner, hits) = best_corner(chart, x, y, (pw, ph), (lw, lh));
            // Every corner covers data: the legend goes outside the plotting area (beside
            // it, or under it when that would leave the plot too narrow), and the data keep
            // their ranges.
            let corner = if hits == 0 {
                corner
            } else if f64::from(width) - f64::from(frame.margin_right) - pw
                + f64::from(lw)
                + 2.0 * LEGEND_GAP
                <= 0.45 * f64::from(width)
            {
                frame.margin_right += lw as u32 + 2 * LEGEND_GAP as u32;
                Corner::Right
            } else {
                frame.margin_bottom += lh as u32 + LEGEND_GAP as u32;
                Corner::Below
            };
            (pw, ph) = frame.check()?;
            legend = Some((corner, lw, lh));
        }
        let mut x = padded(x_data);
        let mut y = padded(y_data);
        if chart.aspect_equal {
            equalize(&mut x, &mut y, pw, ph);
        }
        let y_ticks = nice_ticks(y.0, y.1, ((ph / 55.0) as usize).clamp(4, 10));
        let widest = y_ticks
            .0
            .iter()
            .map(|&v| text_width(&format_tick(v, y_ticks.1), TICK_SIZE))
            .max()
            .unwrap_or(0);
        attempt += 1;
        if widest == y_tick_width || attempt == 3 {
            let x_ticks = x_ticks(x, pw, if chart.integer_x { 1.0 } else { 0.0 });
            return Ok(Plan {
                frame,
                x,
                y,
                x_ticks,
                y_ticks,
                legend,
            });
        }
        y_tick_width = widest;
    }
}

/// As many x ticks as fit side by side with room between their labels, at least `min_step`
/// apart (1: whole numbers only; 0: any step).
pub(crate) fn x_ticks(x: (f64, f64), pw: f64, min_step: f64) -> (Vec<f64>, usize) {
    let mut n = ((pw / 80.0) as usize).clamp(5, 10);
    loop {
        let (ticks, d) = style::nice_ticks_from(x.0, x.1, n, min_step);
        let widest = ticks
            .iter()
            .map(|&v| text_width(&format_tick(v, d), TICK_SIZE))
            .max()
            .unwrap_or(0);
        if n <= 2 || f64::from(widest + 20) * ticks.len() as f64 <= pw {
            return (ticks, d);
        }
        n -= 1;
    }
}

fn bounds(chart: &LineChart) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = x;
    let points = chart.series.iter().flat_map(|s| s.points.iter().copied());
    let marks = chart.markers.iter().map(|m| (m.0, m.1));
    for (px, py) in points.chain(marks) {
        x = (x.0.min(px), x.1.max(px));
        y = (y.0.min(py), y.1.max(py));
    }
    (x, y)
}

/// The range with 4% room on each side (a unit either way for a single value).
fn padded((lo, hi): (f64, f64)) -> (f64, f64) {
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.04 * span
    } else if lo != 0.0 {
        0.1 * lo.abs()
    } else {
        1.0
    };
    (lo - pad, hi + pad)
}

/// Widens one range about its centre so that a unit spans as many pixels in x as in y.
fn equalize(x: &mut (f64, f64), y: &mut (f64, f64), pw: f64, ph: f64) {
    let per_px = ((x.1 - x.0) / pw).max((y.1 - y.0) / ph);
    let widen = |r: &mut (f64, f64), px: f64| {
        let c = 0.5 * (r.0 + r.1);
        *r = (c - 0.5 * per_px * px, c + 0.5 * per_px * px);
    };
    widen(x, pw);
    widen(y, ph);
}

fn legend_size(chart: &LineChart) -> Option<(i32, i32)> {
    let labels: Vec<&str> = chart
        .series
        .iter()
        .map(|s| s.label.as_str())
        .filter(|l| !l.is_empty())
        .collect();
    let widest = labels.iter().map(|l| text_width(l, LEGEND_SIZE)).max()?;
    let w = 10 + LEGEND_SAMPLE + 8 + widest + 10;
    let h = labels.len() as i32 * LEGEND_ROW + 10;
    Some((w, h))
}

/// The legend's rectangle in plot pixels (origin top left) for a corner ([`Corner::Below`]
/// clears the x axis' label area).
fn corner_rect(corner: Corner, (pw, ph): (f64, f64), (lw, lh): (i32, i32)) -> [f64; 4] {
    let (lw, lh) = (f64::from(lw), f64::from(lh));
    let x0 = match corner {
        Corner::UpperLeft | Corner::LowerLeft => LEGEND_GAP,
        Corner::Right => pw + LEGEND_GAP,
        Corner::Below => (0.5 * (pw - lw)).max(0.0),
        _ => pw - LEGEND_GAP - lw,
    };
    let y0 = match corner {
        Corner::UpperLeft | Corner::UpperRight | Corner::Right => LEGEND_GAP,
        Corner::Below => ph + f64::from(X_AREA),
        _ => ph - LEGEND_GAP - lh,
    };
    [x0, y0, x0 + lw, y0 + lh]
}

/// The corner whose legend box covers the fewest samples of the curves (every 3 px along
/// each segment) and markers, and that count.
fn best_corner(
    chart: &LineChart,
    x: (f64, f64),
    y: (f64, f64),
    plot: (f64, f64),
    legend: (i32, i32),
) -> (Corner, usize) {
    let to_px = |p: (f64, f64)| {
        (
            (p.0 - x.0) / (x.1 - x.0) * plot.0,
            (y.1 - p.1) / (y.1 - y.0) * plot.1,
        )
    };
    let corners = [
        Corner::UpperRight,
        Corner::UpperLeft,
        Corner::LowerRight,
        Corner::LowerLeft,
    ];
    let rects: Vec<(f64, f64, f64, f64)> = corners
        .iter()
        .map(|&c| {
            let r = corner_rect(c, plot, legend);
            // A little clearance round the box.
            (r[0] - 4.0, r[1] - 4.0, r[2] + 4.0, r[3] + 4.0)
        })
        .collect();
    let mut hits = [0usize; 4];
    let mut count = |p: (f64, f64), weight: usize| {
        for (h, r) in hits.iter_mut().zip(&rects) {
            if in_rect(p, *r) {
                *h += weight;
            }
        }
    };
    for s in &chart.series {
        let px: Vec<(f64, f64)> = s.points.iter().map(|&p| to_px(p)).collect();
        if let Some(&first) = px.first() {
            count(first, 1);
        }
        for w in px.windows(2) {
            let (a, b) = (w[0], w[1]);
            let n = ((b.0 - a.0).hypot(b.1 - a.1) / 3.0).ceil().min(10_000.0) as usize;
            for k in 1..=n.max(1) {
                let t = k as f64 / n.max(1) as f64;
                count((a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t), 1);
            }
        }
    }
    for m in &chart.markers {
        let (mx, my) = to_px((m.0, m.1));
        let w = f64::from(text_width(&m.2, TICK_SIZE)) + 20.0;
        for dx in [-w, 0.0, w] {
            for dy in [-20.0, 0.0, 20.0] {
                count((mx + dx, my + dy), 100);
            }
        }
    }
    let best = (0..4).min_by_key(|&k| hits[k]).unwrap_or(0);
    (corners[best], hits[best])
}

fn render(chart: &LineChart, plan: &Plan) -> Result<String, PlotError> {
    let frame = plan.frame;
    let mut svg = String::new();
    let mut layers = Layers::default();
    {
        let root =
            SVGBackend::with_string(&mut svg, (frame.width, frame.height)).into_drawing_area();
        root.fill(&WHITE)?;
        draw_title(&root, &chart.title, frame.width)?;
        let (_, body) = root.split_vertically(TITLE_BAND);
        let (xd, yd) = (plan.x_ticks.1, plan.y_ticks.1);
        let mut cc = ChartBuilder::on(&body)
            .margin_top(frame.margin_top)
            .margin_right(frame.margin_right)
            .margin_bottom(frame.margin_bottom)
            .margin_left(frame.margin_left)
            .x_label_area_size(frame.x_area)
            .y_label_area_size(frame.y_area)
            .build_cartesian_2d(
                TickAxis::new(plan.x.0, plan.x.1, plan.x_ticks.0.clone()),
                TickAxis::new(plan.y.0, plan.y.1, plan.y_ticks.0.clone()),
            )?;
        cc.configure_mesh()
            .x_desc(chart.x_label.as_str())
            .y_desc(chart.y_label.as_str())
            .label_style((FONT, px(TICK_SIZE)))
            .axis_desc_style((FONT, px(style::DESC_SIZE)))
            .x_label_formatter(&|v| format_tick(*v, xd))
            .y_label_formatter(&|v| format_tick(*v, yd))
            .bold_line_style(BLACK.mix(0.12))
            .axis_style(BLACK.mix(0.75))
            .draw()?;

        // The curves, with sub-pixel coordinates (see `layer`).
        let map = PxMap::new(
            plan.x,
            plan.y,
            cc.backend_coord(&(plan.x.0, plan.y.0)),
            cc.backend_coord(&(plan.x.1, plan.y.1)),
        );
        let n_series = chart.series.len().max(1) as f64;
        let mut curves = String::new();
        let mut marks = String::new();
        for (k, s) in chart.series.iter().enumerate() {
            let color = s.color.unwrap_or_else(|| style::palette(k));
            let pts: Vec<(f64, f64)> = s.points.iter().map(|&p| map.pixel(p)).collect();
            polyline(&mut curves, &pts, color, 2.0, 1.0, s.style.dash_array());
            if s.at_points {
                for &p in &pts {
                    let shape = s.marker.unwrap_or(Shape::Circle);
                    marker(&mut marks, shape, p, MARKER_RADIUS, color);
                }
            } else if pts.len() == 1 {
                marker(&mut marks, Shape::Circle, pts[0], 4.0, color);
            } else if let Some(shape) = s.marker {
                let phase = (k as f64 + 0.5) / n_series;
                for p in along(&pts, MARKERS_PER_SERIES, phase) {
                    marker(&mut marks, shape, p, MARKER_RADIUS, color);
                }
            }
        }
        curves.push_str(&marks);
        layers.add(&root, curves)?;

        let (xr, yr) = cc.plotting_area().get_pixel_range();
        let plot_rect = (xr.start, yr.start, xr.end, yr.end);
        let legend_rect = plan.legend.map(|(corner, lw, lh)| {
            let pw = f64::from(xr.end - xr.start);
            let ph = f64::from(yr.end - yr.start);
            let r = corner_rect(corner, (pw, ph), (lw, lh));
            let (x0, y0) = (xr.start + r[0] as i32, yr.start + r[1] as i32);
            (x0, y0, x0 + lw, y0 + lh)
        });
        // The curves sampled every 3 px, for placing the markers' labels off them.
        let mut samples: Vec<(i32, i32)> = Vec::new();
        for s in &chart.series {
            let px: Vec<(f64, f64)> = s
                .points
                .iter()
                .map(|p| {
                    let (x, y) = cc.backend_coord(p);
                    (f64::from(x), f64::from(y))
                })
                .collect();
            samples.extend(px.first().map(|p| (p.0 as i32, p.1 as i32)));
            for w in px.windows(2) {
                let (a, b) = (w[0], w[1]);
                let n = ((b.0 - a.0).hypot(b.1 - a.1) / 3.0)
                    .ceil()
                    .clamp(1.0, 10_000.0) as usize;
                samples.extend((1..=n).map(|k| {
                    let t = k as f64 / n as f64;
                    (
                        (a.0 + (b.0 - a.0) * t) as i32,
                        (a.1 + (b.1 - a.1) * t) as i32,
                    )
                }));
            }
        }
        let mut taken: Vec<(i32, i32, i32, i32)> = legend_rect.into_iter().collect();
        for (mx, my, label) in &chart.markers {
            let at = cc.backend_coord(&(*mx, *my));
            let score = |r: (i32, i32, i32, i32)| {
                let inside = |p: &(i32, i32)| p.0 >= r.0 && p.0 <= r.2 && p.1 >= r.1 && p.1 <= r.3;
                let overlaps =
                    |t: &(i32, i32, i32, i32)| r.0 < t.2 && t.0 < r.2 && r.1 < t.3 && t.1 < r.3;
                samples.iter().filter(|p| inside(p)).count()
                    + 1000 * taken.iter().filter(|t| overlaps(t)).count()
            };
            let placed = draw_marker(&root, at, label, plot_rect, (BLACK, WHITE), &score)?;
            taken.extend(placed);
        }
        if let Some(r) = legend_rect {
            draw_legend(&root, chart, (r.0, r.1), r.2 - r.0, &mut layers)?;
        }
        root.present()?;
    }
    layers.splice(svg)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// The title, centred in the band at the top.
pub(crate) fn draw_title(root: &Area<'_>, title: &str, width: u32) -> Result<(), PlotError> {
    let size = style::title_size(title, width);
    let font = (FONT, px(size))
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Center));
    root.draw_text(
        title,
        &font,
        ((width / 2) as i32, (TITLE_BAND / 2 + 2) as i32),
    )?;
    Ok(())
}

fn draw_legend(
    root: &Area<'_>,
    chart: &LineChart,
    (x0, y0): (i32, i32),
    w: i32,
    layers: &mut Layers,
) -> Result<(), PlotError> {
    let rows: Vec<(usize, &Series)> = chart
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty())
        .collect();
    let h = rows.len() as i32 * LEGEND_ROW + 10;
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + w, y0 + h)],
        WHITE.mix(0.9).filled(),
    ))?;
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + w, y0 + h)],
        BLACK.mix(0.35).stroke_width(1),
    ))?;
    let font = (FONT, px(LEGEND_SIZE))
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let mut samples = String::new();
    for (row, (k, s)) in rows.into_iter().enumerate() {
        let cy = y0 + 5 + row as i32 * LEGEND_ROW + LEGEND_ROW / 2;
        let (a, b) = ((x0 + 10, cy), (x0 + 10 + LEGEND_SAMPLE, cy));
        let color = s.color.unwrap_or_else(|| style::palette(k));
        let (fa, fb) = (
            (f64::from(a.0), f64::from(a.1)),
            (f64::from(b.0), f64::from(b.1)),
        );
        polyline(
            &mut samples,
            &[fa, fb],
            color,
            2.0,
            1.0,
            s.style.dash_array(),
        );
        if let Some(shape) = s.marker {
            marker(
                &mut samples,
                shape,
                (0.5 * (fa.0 + fb.0), fa.1),
                MARKER_RADIUS,
                color,
            );
        }
        root.draw_text(&s.label, &font, (b.0 + 8, cy))?;
    }
    layers.add(root, samples)?;
    Ok(())
}

/// A rectangle in backend pixels: `(x0, y0, x1, y1)`.
pub(crate) type PxRect = (i32, i32, i32, i32);

/// A ring at `at` (backend pixels) with `label` in a box beside it, inside `plot`: of the
/// four diagonal places that fit, the one `score` finds least crowded (ties: upper right,
/// upper left, lower right, lower left). Returns the label's box.
pub(crate) fn draw_marker(
    root: &Area<'_>,
    at: (i32, i32),
    label: &str,
    plot: PxRect,
    (ring, fill): (RGBColor, RGBColor),
    score: &dyn Fn(PxRect) -> usize,
) -> Result<Option<PxRect>, PlotError> {
    root.draw(&Circle::new(at, 6, fill.filled()))?;
    root.draw(&Circle::new(at, 6, ring.stroke_width(2)))?;
    if label.is_empty() {
        return Ok(None);
    }
    let (w, h) = (text_width(label, TICK_SIZE) + 8, 22);
    let fits = |r: &PxRect| r.0 >= plot.0 && r.1 >= plot.1 && r.2 <= plot.2 && r.3 <= plot.3;
    let candidates: Vec<PxRect> = [
        (at.0 + 10, at.1 - 10 - h),
        (at.0 - 10 - w, at.1 - 10 - h),
        (at.0 + 10, at.1 + 10),
        (at.0 - 10 - w, at.1 + 10),
    ]
    .into_iter()
    .map(|(x0, y0)| (x0, y0, x0 + w, y0 + h))
    .filter(fits)
    .collect();
    let r = match candidates.iter().min_by_key(|&&r| score(r)) {
        Some(&r) => r,
        None => {
            // Too wide for every side: the upper right, pushed inside.
            let x0 = (at.0 + 10).clamp(plot.0, (plot.2 - w).max(plot.0));
            let y0 = (at.1 - 10 - h).clamp(plot.1, (plot.3 - h).max(plot.1));
            (x0, y0, x0 + w, y0 + h)
        }
    };
    root.draw(&Rectangle::new(
        [(r.0, r.1), (r.2, r.3)],
        WHITE.mix(0.85).filled(),
    ))?;
    root.draw(&Rectangle::new(
        [(r.0, r.1), (r.2, r.3)],
        BLACK.mix(0.3).stroke_width(1),
    ))?;
    let font = (FONT, px(TICK_SIZE))
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    root.draw_text(label, &font, (r.0 + 4, (r.1 + r.3) / 2))?;
    Ok(Some(r))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> LineChart {
        let t: Vec<f64> = (0..=200).map(|k| k as f64 * 0.001).collect();
        let bump = |p: f64| -> Vec<(f64, f64)> {
            t.iter()
                .map(|&t| (t, 1300.0 * (std::f64::consts::PI * t / 0.2).sin().powf(p)))
                .collect()
        };
        LineChart::new("Leg force over stance", "time (s)", "leg force (N)")
            .with_series(Series::new("circular arc", bump(1.0)))
            .with_series(Series::new("a x^4 + b", bump(2.0)).with_style(LineStyle::Dashed))
            .with_series(
                Series::new("force-actuated SLIP", bump(0.5)).with_style(LineStyle::Dotted),
            )
            .with_marker(0.1, 1300.0, "peak 1300 N")
    }

    #[test]
    fn svg_has_title_labels_and_legend() {
        let svg = line_chart_svg(&sample(), 800, 500).unwrap();
        assert!(svg.contains("<svg"));
        for text in [
            "Leg force over stance",
            "time (s)",
            "leg force (N)",
            "circular arc",
            "a x^4 + b",
            "force-actuated SLIP",
            "peak 1300 N",
        ] {
            assert!(svg.contains(text), "missing {text}");
        }
        assert!(svg.contains("font-size=\"14"), "tick labels at 14 px");
    }

    #[test]
    fn frame_matches_plotters_layout() {
        let chart = sample();
        let p = plan(&chart, 800, 500).unwrap();
        let (pw, ph) = p.frame.plot_size();
        let mut svg = String::new();
        let root = SVGBackend::with_string(&mut svg, (800, 500)).into_drawing_area();
        let (_, body) = root.split_vertically(TITLE_BAND);
        let f = p.frame;
        let cc = ChartBuilder::on(&body)
            .margin_top(f.margin_top)
            .margin_right(f.margin_right)
            .margin_bottom(f.margin_bottom)
            .margin_left(f.margin_left)
            .x_label_area_size(f.x_area)
            .y_label_area_size(f.y_area)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .unwrap();
        let (w, h) = cc.plotting_area().dim_in_pixel();
        assert_eq!((i64::from(w), i64::from(h)), (pw, ph));
    }

    #[test]
    fn equal_aspect_gives_equal_scales() {
        let path: Vec<(f64, f64)> = (0..=50)
            .map(|k| {
                let x = -0.3 + 0.6 * k as f64 / 50.0;
                (x, 0.95 - 0.2 * x * x)
            })
            .collect();
        let mut chart =
            LineChart::new("COM path", "x (m)", "y (m)").with_series(Series::new("parabola", path));
        chart.aspect_equal = true;
        let p = plan(&chart, 800, 500).unwrap();
        let (pw, ph) = p.frame.plot_size();
        let sx = (p.x.1 - p.x.0) / pw as f64;
        let sy = (p.y.1 - p.y.0) / ph as f64;
        assert!((sx - sy).abs() < 1e-12 * sx, "{sx} {sy}");
        line_chart_svg(&chart, 800, 500).unwrap();
    }

    #[test]
    fn legend_avoids_data() {
        // A rising line leaves the upper left and lower right corners empty.
        let line: Vec<(f64, f64)> = (0..=10).map(|k| (k as f64, k as f64)).collect();
        let chart = LineChart::new("t", "x", "y").with_series(Series::new("rising", line));
        let p = plan(&chart, 600, 400).unwrap();
        let corner = p.legend.unwrap().0;
        assert!(
            matches!(corner, Corner::UpperLeft | Corner::LowerRight),
            "{corner:?}"
        );
    }

    /// The `<text>` elements of an SVG: the start tag and the trimmed content.
    pub(crate) fn texts(svg: &str) -> Vec<(&str, &str)> {
        svg.split("<text")
            .skip(1)
            .map(|chunk| {
                let close = chunk.find('>').unwrap();
                let end = chunk.find("</text>").unwrap();
                (&chunk[..close], chunk[close + 1..end].trim())
            })
            .collect()
    }

    /// The value of `name="..."` in a start tag.
    pub(crate) fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
        let key = format!(" {name}=\"");
        let start = tag.find(&key)? + key.len();
        Some(&tag[start..start + tag[start..].find('"')?])
    }

    fn num(tag: &str, name: &str) -> f64 {
        attr(tag, name).unwrap().parse().unwrap()
    }

    /// Tick labels in tick-sized text: the x axis' (centred) and the y axis' (right-aligned).
    pub(crate) fn tick_labels(svg: &str) -> (Vec<String>, Vec<String>) {
        let ticks = |anchor: &str| {
            texts(svg)
                .into_iter()
                .filter(|(t, _)| {
                    attr(t, "text-anchor") == Some(anchor)
                        && attr(t, "font-size").is_some_and(|f| f.starts_with("13.7"))
                })
                .map(|(_, b)| b.to_string())
                .collect::<Vec<_>>()
        };
        (ticks("middle"), ticks("end"))
    }

    /// The data curves (2 px polylines of more than two points, so not legend samples) as
    /// pixel points, with their stroke colour.
    fn curves(svg: &str) -> Vec<(String, Vec<(f64, f64)>)> {
        svg.split("<polyline")
            .skip(1)
            .map(|c| &c[..c.find("/>").unwrap()])
            .filter(|t| attr(t, "stroke-width") == Some("2"))
            .map(|t| {
                let pts: Vec<(f64, f64)> = attr(t, "points")
                    .unwrap()
                    .split_whitespace()
                    .map(|p| {
                        let (x, y) = p.split_once(',').unwrap();
                        (x.parse().unwrap(), y.parse().unwrap())
                    })
                    .collect();
                (attr(t, "stroke").unwrap().to_string(), pts)
            })
            .filter(|(_, p)| p.len() > 2)
            .collect()
    }

    fn steps_chart(n: usize) -> LineChart {
        let pts = |f: fn(f64) -> f64| (0..=n).map(|k| (k as f64, f(k as f64))).collect();
        LineChart::new("Apex height", "step", "apex height (m)")
            .with_series(Series::new("passive SLIP", pts(|k| 0.95 + 0.01 * k)).marked_at_points())
            .with_series(Series::new("deadbeat", pts(|k| 0.95 - 0.003 * k)).marked_at_points())
            .distinguish()
    }

    #[test]
    fn markers_sit_on_every_data_point() {
        let n = 8;
        let svg = line_chart_svg(&steps_chart(n), 900, 520).unwrap();
        let curves = curves(&svg);
        assert_eq!(curves.len(), 2, "two curves");
        // Series 0 is drawn with circles: one on each of its vertices, one in the legend.
        let circles: Vec<(f64, f64)> = svg
            .split("<circle")
            .skip(1)
            .map(|c| &c[..c.find("/>").unwrap()])
            .filter(|t| attr(t, "r") == Some("4.5"))
            .map(|t| (num(t, "cx"), num(t, "cy")))
            .collect();
        assert_eq!(circles.len(), n + 1 + 1, "{circles:?}");
        for p in &curves[0].1 {
            assert!(circles.contains(p), "no marker at data point {p:?}");
        }
        // Series 1's squares: as many filled paths in its colour, plus its legend sample.
        let fill = format!("fill=\"{}\" stroke=\"#FFFFFF\"", curves[1].0);
        assert_eq!(svg.matches(&fill).count(), n + 1 + 1);
        // Without `at_points` the markers are the few spread along the line.
        let mut spread = steps_chart(n);
        spread.series.iter_mut().for_each(|s| s.at_points = false);
        let svg = line_chart_svg(&spread, 900, 520).unwrap();
        assert_eq!(svg.matches("r=\"4.5\"").count(), MARKERS_PER_SERIES + 1);
    }

    #[test]
    fn step_axes_have_whole_number_ticks() {
        // Steps 0..3 on 900 px: free ticks would fall every 0.5 step.
        let free = line_chart_svg(&steps_chart(3), 900, 520).unwrap();
        let (x, _) = tick_labels(&free);
        assert!(x.iter().any(|l| l.contains('.')), "{x:?}");
        let whole = line_chart_svg(&steps_chart(3).with_integer_x(), 900, 520).unwrap();
        let (x, y) = tick_labels(&whole);
        assert_eq!(x, ["0", "1", "2", "3"], "x ticks {x:?}");
        assert!(
            y.iter().any(|l| l.contains('.')),
            "y keeps its decimals: {y:?}"
        );
        // A long run: still whole numbers, and fewer of them than steps.
        let (x, _) =
            tick_labels(&line_chart_svg(&steps_chart(40).with_integer_x(), 900, 520).unwrap());
        assert!(x.len() >= 4 && x.len() < 41, "{x:?}");
        assert!(x.iter().all(|l| l.parse::<u32>().is_ok()), "{x:?}");
    }

    /// Curves along the top and the bottom of the range: every corner covers data.
    fn crowded(labels: [&str; 3]) -> LineChart {
        let t: Vec<f64> = (0..=100).map(|k| k as f64 * 0.002).collect();
        let line = |f: &dyn Fn(f64) -> f64| t.iter().map(|&t| (t, f(t))).collect::<Vec<_>>();
        LineChart::new("Leg force", "time (s)", "leg force (N)")
            .with_series(Series::new(labels[0], line(&|_| 2445.0)))
            .with_series(Series::new(labels[1], line(&|_| 0.0)))
            .with_series(Series::new(labels[2], line(&|t| 12_225.0 * t)))
            .distinguish()
    }

    #[test]
    fn a_legend_that_fits_no_corner_leaves_the_axes_alone() {
        let chart = crowded(["top", "bottom", "ramp"]);
        let p = plan(&chart, 960, 600).unwrap();
        assert_eq!(p.legend.map(|l| l.0), Some(Corner::Right));
        assert_eq!(p.y, padded((0.0, 2445.0)), "y range stretched");
        let svg = line_chart_svg(&chart, 960, 600).unwrap();
        let (_, y) = tick_labels(&svg);
        let top: f64 = y
            .iter()
            .map(|l| l.parse::<f64>().unwrap())
            .fold(0.0, f64::max);
        assert!(
            top <= 2445.0 * 1.04,
            "y ticks up to {top} for data up to 2445: {y:?}"
        );
        // The legend's labels lie right of every curve's last point.
        let right = curves(&svg)
            .iter()
            .flat_map(|(_, p)| p.iter().map(|q| q.0))
            .fold(0.0, f64::max);
        for (tag, body) in texts(&svg) {
            if ["top", "bottom", "ramp"].contains(&body) {
                assert!(num(tag, "x") > right, "legend label {body} inside the plot");
            }
        }
        // Too wide to go beside the plot: under it, below the x axis' description.
        let wide = "a label much too long to go beside the plotting area, really";
        let chart = crowded([wide, "bottom", "ramp"]);
        assert_eq!(
            plan(&chart, 960, 600).unwrap().legend.map(|l| l.0),
            Some(Corner::Below)
        );
        let svg = line_chart_svg(&chart, 960, 600).unwrap();
        let desc_y = texts(&svg)
            .iter()
            .find(|(_, b)| *b == "time (s)")
            .map(|(t, _)| num(t, "y"))
            .unwrap();
        let label_y = texts(&svg)
            .iter()
            .find(|(_, b)| *b == wide)
            .map(|(t, _)| num(t, "y"))
            .unwrap();
        assert!(label_y > desc_y, "{label_y} {desc_y}");
        let (_, y) = tick_labels(&svg);
        let top: f64 = y
            .iter()
            .map(|l| l.parse::<f64>().unwrap())
            .fold(0.0, f64::max);
        assert!(top <= 2445.0 * 1.04, "{y:?}");
    }

    #[test]
    fn bad_input_is_refused() {
        let empty = LineChart::new("t", "x", "y");
        assert_eq!(line_chart_svg(&empty, 800, 500), Err(PlotError::NoSeries));

        let no_points = empty.clone().with_series(Series::new("ghost", vec![]));
        assert_eq!(
            line_chart_svg(&no_points, 800, 500),
            Err(PlotError::EmptySeries {
                series: "ghost".into()
            })
        );

        let nan = empty
            .clone()
            .with_series(Series::new("ok", vec![(0.0, 1.0), (1.0, 2.0)]))
            .with_series(Series::new("bad", vec![(0.0, 1.0), (f64::NAN, 2.0)]));
        let err = line_chart_svg(&nan, 800, 500).unwrap_err();
        assert!(
            matches!(&err, PlotError::NonFinitePoint { series, index: 1, .. } if series == "bad"),
            "{err:?}"
        );
        assert!(err.to_string().contains("\"bad\""));

        let inf_marker = empty
            .clone()
            .with_series(Series::new("ok", vec![(0.0, 1.0)]))
            .with_marker(f64::INFINITY, 0.0, "far");
        assert_eq!(
            line_chart_svg(&inf_marker, 800, 500),
            Err(PlotError::NonFiniteMarker {
                label: "far".into()
            })
        );

        let ok = empty.with_series(Series::new("ok", vec![(0.0, 1.0), (1.0, 2.0)]));
        assert!(matches!(
            line_chart_svg(&ok, 90, 60),
            Err(PlotError::TooSmall { .. })
        ));
    }

    #[test]
    fn degenerate_ranges_draw() {
        // One point, and a horizontal line: zero-width ranges get padding.
        let one = LineChart::new("t", "x", "y").with_series(Series::new("dot", vec![(2.0, 3.0)]));
        assert!(line_chart_svg(&one, 400, 300).unwrap().contains("dot"));
        let flat = LineChart::new("t", "x", "y")
            .with_series(Series::new("zero", vec![(0.0, 0.0), (1.0, 0.0)]));
        line_chart_svg(&flat, 400, 300).unwrap();
    }
}
