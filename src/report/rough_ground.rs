//! The report's section "Stairs and viability" (docs/model.md "Terrain: how large an unseen
//! step a policy survives", "Viability: the Q-map and its viable set"): renders
//! [`crate::studies::rough_ground`]'s results, computes nothing.

use super::doc::Doc;
use super::writer::{ReportError, Writer};
use crate::plot::{LineChart, LineStyle, PlotError, Series, line_chart_svg, palette};
use crate::studies::robustness::{DISTURBANCE_STEP, HEIGHT_TOL_M, Margin, SEARCH_M};
use crate::studies::rough_ground::{HEIGHTS_M, RoughGround, SPEEDS_MPS, Staircase, THETA0_DEG};
use crate::studies::viability::policy_label;
use pmb_core::Model;
use pmb_core::numfmt::{Fix, Num};
use pmb_core::terrain::Ground;

/// The measure maps' files: the symmetric re-plan's, the deadbeat policy's, the SLIP's.
pub const MEASURE_MAPS: [&str; 3] = [
    "viability_symmetric.svg",
    "viability_deadbeat.svg",
    "viability_slip.svg",
];

/// The staircase run's side view.
pub const STAIRCASE: &str = "staircase.svg";

/// The staircase run seen from the side: the treads, each leg at touch-down from its foot
/// to the COM, the stance from touch-down to take-off as a chord (the path itself is the
/// take-off quintic's, not drawn), and each flight's ballistic arc.
fn staircase_svg(s: &Staircase, model: &Model) -> Result<String, PlotError> {
    let ground = Ground::stairs(s.rise_m, s.run_m, None)
        .map_err(|e| PlotError::Drawing(format!("stairs: {e}")))?;
    let steps = &s.run.steps;
    let mut legs = Vec::new();
    let mut chords = Vec::new();
    let mut arcs = Vec::new();
    let mut x_end = 0.0f64;
    for r in steps {
        let (Some(td), Some(st)) = (&r.touchdown, &r.stance) else {
            continue;
        };
        let com_td = (r.foot_x_m + td.x0, r.ground_m + td.y0);
        legs.push(vec![(r.foot_x_m, r.ground_m), com_td]);
        let to = &st.takeoff;
        let com_to = (r.foot_x_m + to.x, r.ground_m + to.y);
        chords.push(vec![com_td, com_to]);
        x_end = x_end.max(com_to.0);
        if let Some(f) = &r.flight_after {
            let arc: Vec<(f64, f64)> = (0..=24)
                .map(|k| {
                    let t = f.time_s * f64::from(k) / 24.0;
                    let (x, y) = to.position_at(t, model);
                    (r.foot_x_m + x, r.ground_m + y)
                })
                .collect();
            x_end = x_end.max(arc[arc.len() - 1].0);
            arcs.push(arc);
        }
    }
    let x_start = legs.first().map_or(0.0, |l| l[1].0.min(0.0)) - 0.1;
    x_end += 0.1;
    // The treads: level pieces joined by vertical risers.
    let mut profile = vec![(x_start, ground.height_at(x_start))];
    let mut k = 1;
    while (k as f64) * s.run_m < x_end {
        let x = k as f64 * s.run_m;
        profile.push((x, ground.height_at(x - 1e-9 * s.run_m)));
        profile.push((x, ground.height_at(x)));
        k += 1;
    }
    profile.push((x_end, ground.height_at(x_end)));
    let mut chart = LineChart::new(
        format!(
            "Up stairs ({} cm risers every {} m), deadbeat planned for each tread: {} stances",
            Num(s.rise_m * 100.0),
            Num(s.run_m),
            legs.len()
        ),
        "horizontal position (m)",
        "height (m)",
    )
    .with_series(Series::new("ground (treads)", profile).with_color(crate::plot::Rgb(90, 90, 90)));
    let named = |i: usize, label: &str| {
        if i == 0 {
            label.to_string()
        } else {
            String::new()
        }
    };
    for (i, l) in legs.into_iter().enumerate() {
        chart = chart.with_series(
            Series::new(named(i, "leg at touch-down (foot, COM)"), l)
                .with_color(palette(1))
                .marked_at_points(),
        );
    }
    for (i, c) in chords.into_iter().enumerate() {
        chart = chart.with_series(
            Series::new(named(i, "stance, touch-down to take-off (chord)"), c)
                .with_color(palette(2))
                .with_style(LineStyle::Dashed),
        );
    }
    for (i, a) in arcs.into_iter().enumerate() {
        chart = chart.with_series(
            Series::new(named(i, "COM in flight (ballistic)"), a).with_color(palette(0)),
        );
    }
    line_chart_svg(&chart, 1100, 520)
}

/// A margin in cm, `>= 50` where the whole search range is survived, with what breaks
/// just beyond it.
fn margin_cells(m: &Margin) -> [String; 2] {
    let height = match m.beyond {
        None => format!(">= {}", Num(m.max_m * 100.0)),
        Some(_) => Fix(m.max_m * 100.0, 1).to_string(),
    };
    let beyond = m.beyond.as_ref().map_or("-".into(), |b| match b.step {
        Some(s) => format!("{} at step {s}", b.kind),
        None => b.kind.clone(),
    });
    [height, beyond]
}

pub(super) fn section(
    doc: &mut Doc,
    w: &mut Writer<'_>,
    s: &RoughGround,
    rtol: f64,
) -> Result<(), ReportError> {
    doc.h(1, "Stairs and viability");
    doc.p(format!(
        "Beyond the paper, the future work on rough ground. From the periodic gait of the 3 / -0.5 m/s touch-down, each policy runs {} stances over ground it does not see: a single step up or down under step {DISTURBANCE_STEP}'s foot, or stairs up from step 1's foot (a riser every {} m, without end). The largest height all stances survive is found by bisection to {} mm over 0 to {} m (docs/model.md \"Terrain: how large an unseen step a policy survives\"); rtol {rtol:e}, no force limit. Heights in cm; what breaks names the first failure just beyond the margin.",
        s.spec.steps,
        Num(s.spec.stair_run_m),
        HEIGHT_TOL_M * 1e3,
        Num(SEARCH_M),
    ));
    let rows = s
        .margins
        .iter()
        .map(|(p, r)| match r {
            Ok(r) => {
                let [up, up_why] = margin_cells(&r.step_up);
                let [down, down_why] = margin_cells(&r.step_down);
                let [stairs, stairs_why] = margin_cells(&r.stairs);
                vec![
                    p.as_str().to_string(),
                    r.family.clone(),
                    up,
                    up_why,
                    down,
                    down_why,
                    stairs,
                    stairs_why,
                ]
            }
            Err(why) => {
                let mut row = vec![p.as_str().to_string(), "-".into()];
                row.push(format!("not measured: {why}"));
                row.extend(std::iter::repeat_n("-".to_string(), 5));
                row
            }
        })
        .collect();
    doc.table(
        &[
            "policy",
            "family",
            "step up (cm)",
            "beyond it",
            "step down (cm)",
            "beyond it",
            "stair rise (cm)",
            "beyond it",
        ],
        rows,
    );
    doc.p(format!(
        "Viability (docs/model.md \"Viability: the Q-map and its viable set\"): on a grid of apex states, heights {} to {} m in {} m and speeds {} to {} m/s in {} m/s, each state tries every attack angle {} to {} deg in {} deg for one step on level ground; a state is viable when some angle lands in a viable state, found by pruning to a fixed point. The measure is the fraction of a state's angles that stay viable (0 outside the viable set). Each policy at its family's default parameters.",
        Num(HEIGHTS_M.0),
        Num(HEIGHTS_M.1),
        Num(HEIGHTS_M.2),
        Num(SPEEDS_MPS.0),
        Num(SPEEDS_MPS.1),
        Num(SPEEDS_MPS.2),
        Num(THETA0_DEG.0),
        Num(THETA0_DEG.1),
        Num(THETA0_DEG.2),
    ));
    let rows = s
        .maps
        .iter()
        .map(|(q, v)| {
            let (ok, _) = q.counts();
            let viable = v.viable.iter().filter(|&&x| x).count();
            let mean = v.measure.iter().sum::<f64>() / v.measure.len().max(1) as f64;
            let best = v.measure.iter().copied().fold(0.0, f64::max);
            vec![
                policy_label(&q.spec),
                format!("{viable} of {}", q.states()),
                format!("{ok} of {}", q.cells.len()),
                Fix(mean, 3).to_string(),
                Fix(best, 3).to_string(),
                v.passes.to_string(),
            ]
        })
        .collect();
    doc.table(
        &[
            "policy",
            "viable states",
            "successful steps",
            "mean measure",
            "largest measure",
            "pruning passes",
        ],
        rows,
    );
    doc.p("On level ground the symmetric re-plan lands at the apex it started from, and the deadbeat policy, with no target among its actions, aims at that apex: every state with one feasible angle is viable, and their measures count the feasible angles. The passive SLIP chooses nothing but the angle, and keeps only the states from which some angle lands on the grid in a viable state: its measure is the one that says how much room a runner has.");
    match &s.staircase {
        Ok(st) => {
            let done = st.run.steps.iter().filter(|r| r.feasible()).count();
            let top = st.run.steps.iter().map(|r| r.ground_m).fold(0.0, f64::max);
            doc.p(format!(
                "A staircase run: the deadbeat policy that sees the ground plans each take-off for the tread the next foot lands on, up {} cm risers every {} m from the periodic gait; {done} of {} stances complete, the last foot {} cm above the first.",
                Num(st.rise_m * 100.0),
                Num(st.run_m),
                st.run.steps.len(),
                Fix(top * 100.0, 1),
            ));
            w.figure(
                doc,
                STAIRCASE,
                "The staircase run from the side: the treads, each leg at touch-down, each stance as the chord from touch-down to take-off, and each flight's ballistic arc.",
                staircase_svg(st, &s.model),
            )?;
        }
        Err(why) => doc.p(format!("The staircase run could not be planned: {why}.")),
    }
    for ((q, v), file) in s.maps.iter().zip(MEASURE_MAPS) {
        let Some(svg) = q.measure_svg(v) else {
            continue;
        };
        w.figure(
            doc,
            file,
            &format!(
                "Viability measure of the {} over apex speed and height: the fraction of attack angles whose step lands in a viable state (0: not viable).",
                policy_label(&q.spec)
            ),
            svg,
        )?;
    }
    Ok(())
}
