//! Contour maps of a sweep: a filled heat map of the grid's cells, iso-lines by marching
//! squares over the feasible cells, a colour bar, infeasible cells in grey.

use std::collections::{HashMap, VecDeque};

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::line::{draw_marker, draw_title, x_ticks};
use super::style::{
    self, DESC_SIZE, FONT, INFEASIBLE, TICK_SIZE, TITLE_BAND, TickAxis, format_tick, nice_ticks,
    px, text_width, viridis,
};
use super::{Frame, PlotError};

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
    /// How many iso-lines: at `levels` values evenly spaced strictly inside the feasible
    /// values' range (0: none).
    pub levels: usize,
    /// A marked point `(x, y, label)`, e.g. the optimum.
    pub marker: Option<(f64, f64, String)>,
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
            marker: None,
        }
    }

    pub fn with_marker(mut self, x: f64, y: f64, label: impl Into<String>) -> Self {
        self.marker = Some((x, y, label.into()));
        self
    }

    /// The iso-line values: `levels` evenly spaced strictly between `lo` and `hi`.
    pub fn level_values(&self, lo: f64, hi: f64) -> Vec<f64> {
        if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            return Vec::new();
        }
        let n = self.levels;
        (1..=n)
            .map(|k| lo + (hi - lo) * k as f64 / (n + 1) as f64)
            .collect()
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
    if let Some((mx, my, label)) = &map.marker {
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

    // The colour bar's range and ticks (a constant field gets a small range round it).
    let (c0, c1) = if vmax > vmin {
        (vmin, vmax)
    } else {
        let d = (0.05 * vmin.abs()).max(1e-9);
        (vmin - d, vmax + d)
    };
    let bar_height = f64::from(height.saturating_sub(TITLE_BAND + 80));
    let c_ticks = nice_ticks(c0, c1, ((bar_height / 45.0) as usize).clamp(2, 10));
    let c_tick_width = c_ticks
        .0
        .iter()
        .map(|&v| text_width(&format_tick(v, c_ticks.1), TICK_SIZE))
        .max()
        .unwrap_or(0)
        .max(0) as u32;
    let bar_labels = c_tick_width + 12 + DESC_SIZE as u32 + 14;
    let legend_width = 20 + text_width("infeasible", TICK_SIZE) as u32 + 8;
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
        layout = Some((frame, x_ticks(x, pw), yt));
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
            (v - vmin) / (vmax - vmin)
        } else {
            0.5
        }
    };
    // Iso-lines in black over the light part of the ramp, white over the dark part.
    let line_color = |v: f64| {
        if viridis(t_of(v)).luminance() > 0.45 {
            BLACK.mix(0.8)
        } else {
            WHITE.mix(0.9)
        }
    };

    let mut svg = String::new();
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
        cc.draw_series((0..ny).flat_map(|j| {
            let xe = &xe;
            let ye = &ye;
            (0..nx).map(move |i| {
                let color = match grid.get(i, j) {
                    Some(v) => viridis(t_of(v)),
                    None => INFEASIBLE,
                };
                Rectangle::new(
                    [(xe[i], ye[j]), (xe[i + 1], ye[j + 1])],
                    color.to_plotters().filled(),
                )
            })
        }))?;
        for &level in &levels {
            let color = line_color(level);
            for line in iso_lines(grid, level) {
                cc.draw_series(LineSeries::new(line, color.stroke_width(2)))?;
            }
        }
        let (xr, yr) = cc.plotting_area().get_pixel_range();
        // Frame the heat map.
        root.draw(&Rectangle::new(
            [(xr.start, yr.start), (xr.end, yr.end)],
            BLACK.mix(0.75).stroke_width(1),
        ))?;
        if let Some((mx, my, label)) = &map.marker {
            let at = cc.backend_coord(&(*mx, *my));
            let plot = (xr.start, yr.start, xr.end, yr.end);
            let fill = style::PALETTE[1].to_plotters();
            draw_marker(&root, at, label, plot, (WHITE, fill), &|_| 0)?;
        }

        // The colour bar, as tall as the plotting area.
        let cd = c_ticks.1;
        let mut bar = ChartBuilder::on(&side)
            .margin_top(frame.margin_top)
            .margin_bottom(frame.margin_bottom + frame.x_area)
            .margin_left(14)
            .margin_right(bar_area - 14 - BAR - bar_labels)
            .set_label_area_size(LabelAreaPosition::Right, bar_labels)
            .build_cartesian_2d(0.0..1.0, TickAxis::new(c0, c1, c_ticks.0.clone()))?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(map.value_label.as_str())
            .label_style((FONT, px(TICK_SIZE)))
            .axis_desc_style((FONT, px(DESC_SIZE)))
            .y_label_formatter(&|v| format_tick(*v, cd))
            .axis_style(BLACK.mix(0.75))
            .draw()?;
        let steps = 128;
        bar.draw_series((0..steps).map(|k| {
            let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            let v = |s: f64| c0 + (c1 - c0) * s;
            let color = viridis(t_of(v(0.5 * (a + b))));
            Rectangle::new([(0.0, v(a)), (1.0, v(b))], color.to_plotters().filled())
        }))?;
        for &level in &levels {
            bar.draw_series(std::iter::once(PathElement::new(
                vec![(0.0, level), (1.0, level)],
                line_color(level).stroke_width(2),
            )))?;
        }
        let (bx, by) = bar.plotting_area().get_pixel_range();
        root.draw(&Rectangle::new(
            [(bx.start, by.start), (bx.end, by.end)],
            BLACK.mix(0.75).stroke_width(1),
        ))?;
        if any_infeasible {
            let (x0, y0) = (bx.start, by.end + 16);
            root.draw(&Rectangle::new(
                [(x0, y0), (x0 + 16, y0 + 16)],
                INFEASIBLE.to_plotters().filled(),
            ))?;
            root.draw(&Rectangle::new(
                [(x0, y0), (x0 + 16, y0 + 16)],
                BLACK.mix(0.5).stroke_width(1),
            ))?;
            let font = (FONT, px(TICK_SIZE))
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Left, VPos::Center));
            root.draw_text("infeasible", &font, (x0 + 22, y0 + 8))?;
        }
        root.present()?;
    }
    Ok(svg)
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
        map.marker = None;
        let svg = contour_map_svg(&map, 800, 600).unwrap();
        assert!(!svg.contains("infeasible"));
    }

    #[test]
    fn level_values_are_interior_and_even() {
        let mut map = ContourMap::new("t", "x", "y", "v", Grid::default());
        map.levels = 3;
        assert_eq!(map.level_values(0.0, 4.0), vec![1.0, 2.0, 3.0]);
        assert!(map.level_values(1.0, 1.0).is_empty());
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
