//! The report's section "Running in 3D" (docs/model.md "The stance in 3D"): renders
//! [`crate::studies::running3d`]'s results, computes nothing.

use super::doc::Doc;
use super::writer::{ReportError, Writer};
use crate::plot::{LineChart, Series, Shape, line_chart_svg, palette};
use crate::studies::running3d::{PUSH, RUN_STEPS, Running3d};
use pmb_core::numfmt::{Fix, Num};

/// The top view's file.
pub const TOP_VIEW: &str = "top_view_3d.svg";

pub(super) fn section(
    doc: &mut Doc,
    w: &mut Writer<'_>,
    s: &Running3d,
    rtol: f64,
) -> Result<(), ReportError> {
    doc.h(1, "Running in 3D");
    doc.p(format!(
        "Beyond the paper, its last future-work item. The {} path is read as a height over the horizontal distance from the foot, fitted at touch-down with the centrifugal term, and planned spectrally in the distance from the foot, in ln rho, or in time in (x, z) where that planner hands over (the table says which; docs/model.md \"The stance in 3D\", \"Solving the 3D stance in rho\"); the foot is placed at an azimuth from straight ahead. Straight running on alternating feet takes off with (vx, -vy, -vz), so that the next stance, on the other foot, is its mirror image; its foot azimuth is solved. Touch-down vx0 = 3 m/s, vy0 = -0.5 m/s at the SLIP periodic attack angle, rtol {rtol:e}; each gait replayed through the 3D forward dynamics.",
        s.family
    ));
    doc.h(2, "The periodic alternating gait");
    let rows = s
        .gaits
        .iter()
        .filter_map(|g| g.space.map(|sp| (g, sp)))
        .map(|(g, sp)| {
            vec![
                Fix(sp.vz0_mps, 2).to_string(),
                Fix(sp.foot_azimuth_rad.to_degrees(), 3).to_string(),
                Fix(g.max_force_n, 1).to_string(),
                Fix(sp.rho_min_m * 100.0, 2).to_string(),
                sp.dpsi_rad
                    .map_or("-".into(), |d| Fix(d.to_degrees(), 1).to_string()),
                Fix(g.stance_time_s, 4).to_string(),
                Fix(g.cot, 4).to_string(),
                g.verification_error_m
                    .map_or("-".into(), |e| format!("{e:.1e}")),
                match (g.spectral_degree, g.fallback) {
                    (Some(n), _) => format!("in rho, degree {n}"),
                    (None, Some(why)) => format!("in time ({})", why.as_str()),
                    (None, None) => "in time".into(),
                },
            ]
        })
        .collect();
    doc.table(
        &[
            "vz (m/s)",
            "foot azimuth (deg)",
            "max force (N)",
            "closest approach (cm)",
            "swept about the foot (deg)",
            "stance time (s)",
            "COT",
            "replay error (m)",
            "planner",
        ],
        rows,
    );
    let spaced: Vec<_> = s
        .gaits
        .iter()
        .filter_map(|g| g.space.map(|sp| (g, sp)))
        .collect();
    if let (Some((g0, s0)), Some((g1, s1))) = (spaced.first(), spaced.last()) {
        doc.p(format!(
            "The first row is the planar gait through the 3D planner (the COM passes over the foot, so no azimuth is swept). From vz = {} to {} m/s the foot azimuth goes from {} to {} deg, the closest approach from {} to {} cm and the largest leg force from {} to {} N.",
            Num(s0.vz0_mps),
            Num(s1.vz0_mps),
            Fix(s0.foot_azimuth_rad.to_degrees(), 3),
            Fix(s1.foot_azimuth_rad.to_degrees(), 3),
            Fix(s0.rho_min_m * 100.0, 2),
            Fix(s1.rho_min_m * 100.0, 2),
            Fix(g0.max_force_n, 1),
            Fix(g1.max_force_n, 1),
        ));
    }
    doc.h(2, "Heading stability of three foot placements");
    let rows = s
        .stability
        .iter()
        .map(|h| {
            let verdict = if (h.multiplier.abs() - 1.0).abs() <= h.multiplier_error.max(1e-6) {
                "neutral"
            } else if h.multiplier.abs() < 1.0 {
                "stable"
            } else {
                "unstable"
            };
            vec![
                h.policy.as_str().to_string(),
                format!("{:.6}", h.multiplier),
                format!("{:.1e}", h.multiplier_error),
                verdict.to_string(),
            ]
        })
        .collect();
    doc.table(
        &["policy", "heading multiplier", "error estimate", "verdict"],
        rows,
    );
    doc.p(format!(
        "The step folded by the mirror z -> -z maps the touch-down heading to the next; symmetric stances keep the apex height and the horizontal speed, so the other two multipliers are 1 (`pmb stability --3d --vz {}`). A foot fixed in the world frame is unstable, as Seipel and Holmes (2005) found for the 3D SLIP with fixed leg placement; placing it relative to the heading is neutral (a rotated motion is a motion); solving it for the lateral take-off speed is deadbeat.",
        Num(crate::studies::running3d::POLICY_SPEED)
    ));
    doc.h(2, "A lateral push");
    let rows = s
        .runs
        .iter()
        .map(|r| {
            let last = r.steps.last();
            let star = r.vz;
            let worst = r
                .steps
                .iter()
                .map(|k| (k.vz.abs() - star.abs()).abs())
                .fold(0.0f64, f64::max);
            vec![
                r.policy.as_str().to_string(),
                r.steps.len().to_string(),
                last.map_or("-".into(), |k| Fix(k.vz, 4).to_string()),
                Fix(worst, 4).to_string(),
                match &r.failure {
                    None => "completed".to_string(),
                    Some((k, e)) => format!("failed at step {k}: {}", e.kind()),
                },
            ]
        })
        .collect();
    doc.p(format!(
        "From the periodic gait at vz = {} m/s, the touch-down of step {} is pushed sideways by {} m/s; {} stances under each policy (`pmb steps --3d`).",
        Num(s.runs.first().map_or(0.0, |r| r.vz)),
        PUSH.step,
        Num(PUSH.dvz),
        RUN_STEPS
    ));
    doc.table(
        &[
            "policy",
            "stances",
            "last touch-down vz (m/s)",
            "largest |vz| off the periodic (m/s)",
            "outcome",
        ],
        rows,
    );
    let mut chart = LineChart::new(
        format!(
            "Top view after a {} m/s lateral push at step {}",
            Num(PUSH.dvz),
            PUSH.step
        ),
        "forward x (m)",
        "lateral z (m)",
    );
    for (i, r) in s.runs.iter().enumerate() {
        let colour = palette(i);
        chart = chart
            .with_series(
                Series::new(
                    format!("COM, {}", r.policy.as_str()),
                    r.steps.iter().map(|k| k.com).collect(),
                )
                .with_color(colour)
                .with_marker(Shape::Circle),
            )
            .with_series(
                Series::new(
                    format!("feet, {}", r.policy.as_str()),
                    r.steps.iter().map(|k| k.foot).collect(),
                )
                .with_color(colour)
                .with_style(crate::plot::LineStyle::Dotted)
                .with_marker(Shape::Square),
            );
    }
    w.figure(
        doc,
        TOP_VIEW,
        "The COM at each touch-down (circles) and the footprints (squares, alternating sides) seen from above, per policy after the push: the world-fixed foot lets the lateral oscillation grow, the heading-relative one keeps it, the lateral-deadbeat one removes it in one step. Goes beyond the paper (its future work).",
        line_chart_svg(&chart, 900, 480),
    )?;
    Ok(())
}
