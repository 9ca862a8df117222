//! The report's figures from measured gaits (issue "Studies and the report", item 4).

use crate::plot::{LineChart, LineStyle, PlotError, Series, line_chart_svg};
use pmb_core::Model;
use pmb_core::gait::Gait;

pub const WIDTH: u32 = 960;
pub const HEIGHT: u32 = 600;

fn rows(g: &Gait) -> &[pmb_core::stance::SeriesRow] {
    g.series.as_deref().unwrap_or(&[])
}

/// The COM through one step: stance along the planned path, then ballistic flight from the
/// take-off state until the next touch-down (foot of this stance at x = 0).
pub fn com_paths(gaits: &[(String, &Gait)], model: &Model) -> Result<String, PlotError> {
    let mut chart = LineChart::new(
        "COM path through one step (stance, then flight)",
        "horizontal position x (m), stance foot at 0",
        "height y (m), vertical scale exaggerated",
    );
    // Fitted to the data, not to scale: to scale, the 4 cm between the paths would be a few
    // pixels under a metre of horizontal travel.
    for (label, g) in gaits {
        let mut pts: Vec<(f64, f64)> = rows(g).iter().map(|r| (r.x, r.y)).collect();
        let to = g.takeoff;
        let n = 40;
        for k in 1..=n {
            let t = g.flight_time_s * f64::from(k) / f64::from(n);
            pts.push(to.position_at(t, model));
        }
        chart.series.push(Series::new(label.clone(), pts));
    }
    line_chart_svg(&chart.distinguish(), WIDTH, HEIGHT)
}

/// One stance quantity against time for several gaits.
pub fn against_time(
    title: &str,
    y_label: &str,
    gaits: &[(String, &Gait)],
    value: impl Fn(&pmb_core::stance::SeriesRow) -> f64,
) -> Result<String, PlotError> {
    let mut chart = LineChart::new(title, "time in stance t (s)", y_label);
    for (label, g) in gaits {
        let pts = rows(g).iter().map(|r| (r.t, value(r))).collect();
        chart.series.push(Series::new(label.clone(), pts));
    }
    line_chart_svg(&chart.distinguish(), WIDTH, HEIGHT)
}

/// Ground-reaction components of SLIP against the tuned quartic.
pub fn ground_reaction(slip: &Gait, quartic: &Gait) -> Result<String, PlotError> {
    let mut chart = LineChart::new(
        "Ground reaction force: SLIP vs tuned quartic",
        "time in stance t (s)",
        "force on the body (N)",
    );
    for (name, g, color) in [("SLIP", slip, 0), ("tuned quartic", quartic, 1)] {
        let c = crate::plot::palette(color);
        chart.series.push(
            Series::new(
                format!("{name}: vertical Fy"),
                rows(g).iter().map(|r| (r.t, r.fy)).collect(),
            )
            .with_color(c),
        );
        chart.series.push(
            Series::new(
                format!("{name}: horizontal Fx"),
                rows(g).iter().map(|r| (r.t, r.fx)).collect(),
            )
            .with_color(c)
            .with_style(LineStyle::Dashed),
        );
    }
    line_chart_svg(&chart, WIDTH, HEIGHT)
}

/// The free sextic's maximum leg force against its free coefficient `a`.
pub fn max_force_against_a(
    points: &[(f64, f64)],
    optimum: (f64, f64),
    threshold: Option<f64>,
) -> Result<String, PlotError> {
    let mut chart = LineChart::new(
        "Free sextic: maximum leg force against a",
        "free coefficient a (1/m^5)",
        "maximum leg force (N)",
    )
    .with_series(Series::new("max force", points.to_vec()))
    .with_marker(
        optimum.0,
        optimum.1,
        format!("min {:.1} N at a = {:.3}", optimum.1, optimum.0),
    );
    if let Some(a) = threshold
        && let Some(&(_, f)) = points
            .iter()
            .min_by(|p, q| (p.0 - a).abs().total_cmp(&(q.0 - a).abs()))
    {
        chart = chart.with_marker(a, f, format!("single/double hump at a = {a:.3}"));
    }
    line_chart_svg(&chart, WIDTH, HEIGHT)
}

/// The stance COM paths of SLIP and of the PMB paths compared with it (`paths`: label and
/// height at each of the reference's x), and their vertical gaps to SLIP in mm.
pub fn slip_paths(
    reference: &crate::studies::fit_path::ReferencePath,
    paths: &[(String, Vec<f64>)],
) -> (Result<String, PlotError>, Result<String, PlotError>) {
    let xy = |y: &[f64]| reference.x.iter().copied().zip(y.iter().copied()).collect();
    let mut chart = LineChart::new(
        "Stance COM path: SLIP and the PMB paths beside it",
        "horizontal position x (m), stance foot at 0",
        "height y (m)",
    )
    .with_series(Series::new("SLIP (spring leg)", xy(&reference.y)));
    let mut gap = LineChart::new(
        "Height of each path above the SLIP path",
        "horizontal position x (m), stance foot at 0",
        "y - y_SLIP (mm)",
    )
    .with_series(Series::new(
        "SLIP (zero)",
        xy(&vec![0.0; reference.x.len()]),
    ));
    for (label, y) in paths {
        chart.series.push(Series::new(label.clone(), xy(y)));
        let d: Vec<f64> = y
            .iter()
            .zip(&reference.y)
            .map(|(a, b)| 1e3 * (a - b))
            .collect();
        gap.series.push(Series::new(label.clone(), xy(&d)));
    }
    (
        line_chart_svg(&chart.distinguish(), WIDTH, HEIGHT),
        line_chart_svg(&gap.distinguish(), WIDTH, HEIGHT),
    )
}
