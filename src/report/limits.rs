//! The report's section "Designing for a robot's limits" (docs/model.md "A robot's leg and its
//! limits"): renders [`crate::studies::limits`]'s results, computes nothing.

use super::doc::Doc;
use super::writer::{ReportError, Writer};
use crate::paper::TABLE1;
use crate::studies::limits::{A_BOX, DESIGN_LIMITS, LimitsStudy, THETA0_BOX_DEG};
use pmb_core::gait::Gait;
use pmb_core::leg::{Leg, LegMetrics};
use pmb_core::numfmt::{Fix, Num};

/// The knee-torque map's file.
pub const KNEE_MAP: &str = "knee_torque_map.svg";

fn knee(g: &Gait) -> Option<&LegMetrics> {
    g.leg.as_ref().and_then(|l| l.knee.as_ref().ok())
}

fn step_frequency(g: &Gait) -> f64 {
    1.0 / (g.stance_time_s + g.flight_time_s)
}

fn or_dash(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| Fix(v, digits).to_string())
}

pub(super) fn section(
    doc: &mut Doc,
    w: &mut Writer<'_>,
    s: &LimitsStudy,
    rtol: f64,
) -> Result<(), ReportError> {
    let leg = Leg::DEFAULT;
    doc.h(1, "Designing for a robot's limits");
    doc.p(format!(
        "The paper argues that a PMB path can be optimised around a robot's limits, its motors' torque first. Here a two-segment leg (thigh {} m, shank {} m, knee between them, direct drive) carries each gait's leg force: knee torque tau = F l1 l2 sin(gamma) / r, knee speed gamma' = r' / (dr/dgamma), their maxima located on the planner's own points (docs/model.md \"A robot's leg and its limits\"). rtol {rtol:e}.",
        Num(leg.thigh_m),
        Num(leg.shank_m)
    ));
    doc.h(2, "The knee of the paper's gaits");
    let rows = s
        .gaits
        .iter()
        .zip(TABLE1.iter())
        .map(|(g, p)| {
            let k = knee(g);
            vec![
                p.family.paper_label().to_string(),
                Fix(g.max_force_n, 1).to_string(),
                or_dash(k.map(|k| k.max_knee_torque_nm), 1),
                k.map_or("-".into(), |k| {
                    format!(
                        "{} to {}",
                        Fix(k.knee_angle_min_rad.to_degrees(), 1),
                        Fix(k.knee_angle_max_rad.to_degrees(), 1)
                    )
                }),
                or_dash(k.map(|k| k.max_knee_speed_radps), 2),
                Fix(g.peak_power_w, 0).to_string(),
            ]
        })
        .collect();
    doc.table(
        &[
            "gait",
            "max force (N)",
            "max knee torque (N m)",
            "knee angle (deg, 180 = straight)",
            "max knee speed (rad/s)",
            "peak knee power (W)",
        ],
        rows,
    );
    doc.p("Peak torque is not peak force: the torque arm grows as the leg shortens, so the order of the gaits by knee torque differs from their order by force. The fastest knee and the straightest knee are at touch-down, where every gait starts from the same state (the leg at 0.95 m, shortening at the touch-down's radial speed), so those columns agree.");

    doc.h(2, "A design under a knee-torque and a step-frequency limit");
    let d = &s.design;
    let free = &s.gaits[5];
    let dg = &d.gait;
    let value = |name: &str| d.optimum.iter().find(|(n, _)| n == name).map(|(_, v)| *v);
    let rows = vec![
        vec![
            "a (1/m^4)".into(),
            Fix(free.params[0].1, 3).to_string(),
            or_dash(value("a"), 3),
        ],
        vec![
            "attack angle theta0 (deg)".into(),
            Fix(free.touchdown.theta0.to_degrees(), 3).to_string(),
            or_dash(value("theta0-deg"), 3),
        ],
        vec![
            "COT".into(),
            Fix(free.cot, 5).to_string(),
            Fix(dg.cot, 5).to_string(),
        ],
        vec![
            "max force (N)".into(),
            Fix(free.max_force_n, 1).to_string(),
            Fix(dg.max_force_n, 1).to_string(),
        ],
        vec![
            "max knee torque (N m)".into(),
            or_dash(knee(free).map(|k| k.max_knee_torque_nm), 1),
            or_dash(knee(dg).map(|k| k.max_knee_torque_nm), 1),
        ],
        vec![
            "step frequency (Hz)".into(),
            Fix(step_frequency(free), 3).to_string(),
            Fix(step_frequency(dg), 3).to_string(),
        ],
    ];
    doc.table(
        &[
            "",
            "paper's free sextic (min max force)",
            "design (min COT under the limits)",
        ],
        rows,
    );
    let active: Vec<String> = d
        .limits
        .iter()
        .filter(|l| l.active)
        .map(|l| {
            format!(
                "{} (multiplier {:.3e} COT per unit of the limit)",
                l.text, l.multiplier
            )
        })
        .collect();
    // What the paper's optimum does against the same limits, read off its gait.
    let broken: Vec<String> = [
        ("step-frequency<=3.2", step_frequency(free), 3.2, "Hz"),
        (
            "knee-torque<=250",
            knee(free).map_or(f64::NAN, |k| k.max_knee_torque_nm),
            250.0,
            "N m",
        ),
    ]
    .iter()
    .filter(|(limit, v, bound, _)| DESIGN_LIMITS.contains(limit) && (v.is_nan() || v > bound))
    .map(|(limit, v, _, unit)| format!("{limit} ({} {unit})", Fix(*v, 3)))
    .collect();
    let comparison = if broken.is_empty() {
        "The paper's free-sextic optimum meets both limits.".to_string()
    } else {
        format!(
            "The paper's free-sextic optimum breaks {}; meeting the limits {} the COT from {} to {}.",
            broken.join(" and "),
            if dg.cot > free.cot {
                "raises"
            } else {
                "lowers"
            },
            Fix(free.cot, 5),
            Fix(dg.cot, 5)
        )
    };
    doc.p(format!(
        "The free sextic's `a` in [{}, {}] and the attack angle in [{}, {}] deg, chosen to minimise the COT subject to {}, by SLSQP from {} starts on a grid ({} gaits, {} of {} gradients exact{}). Active at the answer: {}. KKT residual {:.1e}{}. {comparison}",
        Num(A_BOX.0),
        Num(A_BOX.1),
        Num(THETA0_BOX_DEG.0),
        Num(THETA0_BOX_DEG.1),
        DESIGN_LIMITS.join(" and "),
        d.starts,
        d.gaits,
        d.exact_gradients,
        d.gradient_evaluations,
        d.differenced_because
            .map_or(String::new(), |why| format!(", the others by central differences because {why}")),
        if active.is_empty() { "none".to_string() } else { active.join("; ") },
        d.kkt_residual,
        if d.converged {
            " (a verified local optimum)"
        } else {
            " (NOT a verified local optimum: the point meets every limit and is the best found)"
        },
    ));

    doc.h(2, "Knee torque over the touch-down grid");
    let title = format!(
        "Tuned quartic: largest knee torque (V = {} m/s; thigh {} m, shank {} m)",
        Num(s.sweep.spec.speed_mps),
        Num(leg.thigh_m),
        Num(leg.shank_m)
    );
    let best = s.sweep.summary().min_max_knee_torque;
    w.figure(
        doc,
        KNEE_MAP,
        "Largest knee torque of the tuned quartic over the paper's grid of attack and velocity angles (the marker: the least knee torque on the grid).",
        crate::studies::sweep::contour_svg(
            &s.sweep,
            &title,
            "maximum knee torque (N m)",
            |m| m.max_knee_torque_nm.unwrap_or(f64::NAN),
            &best
                .as_ref()
                .and_then(|o| {
                    crate::studies::sweep::own_mark(&s.sweep, o, "knee torque", " N m", |m| {
                        m.max_knee_torque_nm.unwrap_or(f64::NAN)
                    })
                })
                .into_iter()
                .collect::<Vec<_>>(),
        ),
    )?;
    Ok(())
}
