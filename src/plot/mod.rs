//! Figures as SVG text: line charts (force profiles, COM paths) and contour maps (sweeps).
//!
//! Data in, SVG out: this module knows nothing of the pipeline. Each function renders into a
//! `String`, so the caller decides where (and how atomically) to write it. Text is drawn as
//! SVG `<text>` in the generic `sans-serif` family: no font files are read. With the feature
//! `png`, [`svg_to_png`] renders such text to PNG (resvg), in a system font ([`Fonts`]).
//!
//! ```
//! use pmb::plot::{LineChart, Series, line_chart_svg};
//! let chart = LineChart {
//!     title: "Leg force".into(),
//!     x_label: "time (s)".into(),
//!     y_label: "force (N)".into(),
//!     series: vec![Series::new("quartic", vec![(0.0, 0.0), (0.1, 1295.0), (0.2, 0.0)])],
//!     ..LineChart::default()
//! };
//! let svg = line_chart_svg(&chart, 800, 500).unwrap();
//! assert!(svg.contains("<svg"));
//! ```

mod contour;
mod frame;
mod layer;
mod line;
#[cfg(feature = "png")]
mod png;
mod style;

#[cfg(feature = "png")]
pub use self::png::{Fonts, PNG_SCALE, PREFERRED_FAMILIES, PngError, svg_to_png};
pub use contour::{ColorScale, ContourMap, Grid, contour_map_svg, iso_lines};
pub use frame::PlotError;
pub use layer::Shape;
pub use line::{LineChart, Series, line_chart_svg};
pub use style::{INFEASIBLE, LineStyle, PALETTE, Rgb, palette, viridis};
