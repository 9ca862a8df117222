//! What every chart draws in: the plot's error, the frame of a chart's drawing area and its
//! geometry helpers (a leaf the charts read).

use super::style;
use std::fmt;

/// Why a figure could not be drawn.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum PlotError {
    /// A line chart without any series.
    NoSeries,
    /// A series without points.
    EmptySeries { series: String },
    /// A point with a NaN or infinite coordinate.
    NonFinitePoint {
        series: String,
        index: usize,
        point: (f64, f64),
    },
    /// An annotated point with a NaN or infinite coordinate.
    NonFiniteMarker { label: String },
    /// A contour map's marker outside the grid's extent.
    MarkerOutsideGrid { label: String },
    /// A grid axis with fewer than two values.
    GridTooSmall { xs: usize, ys: usize },
    /// A grid axis that is not finite and strictly increasing.
    GridAxis { axis: &'static str, index: usize },
    /// `values.len()` is not `xs.len() * ys.len()`.
    GridShape { expected: usize, found: usize },
    /// A feasible cell whose value is NaN or infinite (use `None` for infeasible).
    NonFiniteCell { i: usize, j: usize },
    /// Every cell of the grid is infeasible: nothing to colour.
    AllInfeasible,
    /// The image is too small for axes, labels and a plotting area.
    TooSmall { width: u32, height: u32 },
    /// The drawing backend failed.
    Drawing(String),
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoSeries => write!(f, "line chart has no series"),
            Self::EmptySeries { series } => write!(f, "series \"{series}\" has no points"),
            Self::NonFinitePoint {
                series,
                index,
                point,
            } => write!(
                f,
                "series \"{series}\": point {index} ({}, {}) is not finite",
                point.0, point.1
            ),
            Self::NonFiniteMarker { label } => write!(f, "marker \"{label}\" is not finite"),
            Self::MarkerOutsideGrid { label } => {
                write!(f, "marker \"{label}\" lies outside the grid")
            }
            Self::GridTooSmall { xs, ys } => write!(
                f,
                "grid of {xs} x {ys} points: each axis needs at least 2 values"
            ),
            Self::GridAxis { axis, index } => write!(
                f,
                "grid axis {axis} is not finite and strictly increasing at index {index}"
            ),
            Self::GridShape { expected, found } => write!(
                f,
                "grid has {found} values, expected xs.len() * ys.len() = {expected}"
            ),
            Self::NonFiniteCell { i, j } => write!(
                f,
                "grid value at (i = {i}, j = {j}) is not finite (use None for infeasible)"
            ),
            Self::AllInfeasible => write!(f, "every grid cell is infeasible"),
            Self::TooSmall { width, height } => {
                write!(f, "image of {width} x {height} px is too small for a chart")
            }
            Self::Drawing(msg) => write!(f, "drawing failed: {msg}"),
        }
    }
}

impl std::error::Error for PlotError {}

impl<E: std::error::Error + Send + Sync> From<plotters::drawing::DrawingAreaErrorKind<E>>
    for PlotError
{
    fn from(e: plotters::drawing::DrawingAreaErrorKind<E>) -> Self {
        Self::Drawing(e.to_string())
    }
}

/// The frame around a plotting area, in pixels: the title band, margins and axis label
/// areas. Both chart kinds lay out with it, so the plotting area's size is known before
/// drawing (the equal-aspect option and the legend placement need it).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Frame {
    pub width: u32,
    pub height: u32,
    pub margin_top: u32,
    pub margin_right: u32,
    pub margin_bottom: u32,
    pub margin_left: u32,
    /// Left label area: tick labels and the rotated y description.
    pub y_area: u32,
    /// Bottom label area: tick labels and the x description.
    pub x_area: u32,
}

/// The bottom label area's height: tick labels and the x description.
pub(crate) const X_AREA: u32 = 8 + style::TICK_SIZE as u32 + 12 + style::DESC_SIZE as u32 + 8;

impl Frame {
    /// A frame whose left label area fits tick labels as wide as `y_tick_width`.
    pub fn new(width: u32, height: u32, y_tick_width: i32, margin_right: u32) -> Self {
        Self {
            width,
            height,
            margin_top: 10,
            margin_right,
            margin_bottom: 8,
            margin_left: 8,
            y_area: (y_tick_width.max(0) as u32) + 12 + style::DESC_SIZE as u32 + 14,
            x_area: X_AREA,
        }
    }

    /// The plotting area's width and height in pixels.
    pub fn plot_size(&self) -> (i64, i64) {
        let w =
            i64::from(self.width) - i64::from(self.margin_left + self.margin_right + self.y_area);
        let h = i64::from(self.height)
            - i64::from(style::TITLE_BAND + self.margin_top + self.margin_bottom + self.x_area);
        (w, h)
    }

    /// Refuses an image whose plotting area would be under 60 px either way.
    pub fn check(&self) -> Result<(f64, f64), PlotError> {
        let (w, h) = self.plot_size();
        if w < 60 || h < 60 {
            return Err(PlotError::TooSmall {
                width: self.width,
                height: self.height,
            });
        }
        Ok((w as f64, h as f64))
    }
}

/// Whether `(px, py)` in pixels lies in the rectangle `[x0, x1] x [y0, y1]`.
pub(crate) fn in_rect(p: (f64, f64), r: (f64, f64, f64, f64)) -> bool {
    p.0 >= r.0 && p.0 <= r.2 && p.1 >= r.1 && p.1 <= r.3
}
