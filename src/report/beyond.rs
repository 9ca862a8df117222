//! The report's section "Beyond the paper": the Floquet multipliers of the paper's gaits, a
//! step down in the ground under each policy, an asymmetric stance of the take-off quintic
//! and a speed transition (docs/model.md "Running many steps", "Asymmetric stance").
//!
//! The studies are `crate::studies::beyond`'s; this file only renders their results: the
//! tables, the sentences that read them, and the figures' layout.

use super::doc::Doc;
use super::writer::{ReportError, Writer};
use crate::studies::beyond::{
    MultiplierRow, Outcome, RECOVERY_TOL_M, RECOVERY_TOL_MPS, STEP_DOWN, StepDownRun, TakeoffRow,
    multiplier_cases, multipliers, speed_transition, step_down, step_down_plan, step_down_policies,
    takeoff_energy_change, takeoff_targets, theta1, transition_spec,
};
use crate::studies::family::FamilyRef;
use crate::studies::transition::{TransitionStudy, TransitionStudyError};
use pmb_core::gait::GaitOptions;
use pmb_core::steps::{Apex, Policy, StepsRun, difference_step};
use pmb_core::takeoff::THETA1_XTOL;
use pmb_core::{Model, TouchDown};

/// The figure of the step-down runs.
pub const STEP_DOWN_FIGURE: &str = "beyond_step_down_apex.svg";
/// The figures of the speed transition: each step's leg force, and the apex speeds.
pub const TRANSITION_FIGURES: [&str; 2] =
    ["beyond_transition_forces.svg", "beyond_transition_apex.svg"];

/// The label of a policy's runs, as the step-down figure names them.
pub fn policy_label(family: &FamilyRef, policy: Policy) -> String {
    match policy {
        Policy::Slip => "passive SLIP".to_string(),
        p => format!("{} re-plan ({family})", p.as_str()),
    }
}

fn modulus(z: &[f64; 2]) -> f64 {
    z[0].hypot(z[1])
}

/// A multiplier as the table writes it: `|lambda|`, and the complex value when it is not real.
pub fn multiplier_text(z: &[f64; 2]) -> String {
    if z[1] == 0.0 {
        format!("{:.6}", modulus(z))
    } else {
        format!("{:.6} ({:.6} {:+.6} i)", modulus(z), z[0], z[1])
    }
}

/// Writes the section (called by `write_report` after the paper's studies).
pub(super) fn section(
    doc: &mut Doc,
    w: &mut Writer<'_>,
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    free_sextic_a: f64,
    progress: &mut dyn FnMut(&str),
) -> Result<(), ReportError> {
    doc.h(1, "Beyond the paper");
    doc.p(format!(
        "Studies the paper does not make, at its touch-down (vx0 = {} m/s, vy0 = {} m/s, the SLIP periodic attack angle {:.4} deg), every stance at rtol = {:e}.",
        td.vx0,
        td.vy0,
        td.theta0.to_degrees(),
        opts.stance.rtol
    ));
    progress("beyond the paper: multipliers of the paper's gaits");
    let rows = multipliers(&multiplier_cases(free_sextic_a), td, model, opts);
    multipliers_table(doc, &rows, opts.stance.rtol);

    progress("beyond the paper: a step down under each policy");
    let runs = step_down(&step_down_policies(), &step_down_plan(), td, model, opts);
    step_down_part(doc, w, &runs, &rows)?;

    progress("beyond the paper: an asymmetric stance");
    let rows = crate::studies::beyond::asymmetric(&takeoff_targets(), td, model, opts);
    asymmetric_part(doc, &rows, td, model);

    progress("beyond the paper: a speed transition");
    transition_section(doc, w, &speed_transition(model, opts))?;
    Ok(())
}

fn multipliers_table(doc: &mut Doc, rows: &[MultiplierRow], rtol: f64) {
    doc.h(2, "Floquet multipliers of the paper's gaits");
    doc.p(format!(
        "The Jacobian of each policy's apex return map (apex height, apex speed) at the periodic gait, by central differences at the relative step cbrt(rtol) = {:.3e} and at half of it; the finer one is kept, the largest change of a multiplier between the two is its error estimate, and a multiplier within max(10 x error, 1e-6) of 1 is neutral (held there by a conserved quantity). A gait is stable when every multiplier that is not neutral lies inside the unit circle (docs/model.md \"Running many steps\").",
        difference_step(rtol)
    ));
    let body = rows
        .iter()
        .map(|r| {
            let family = if r.params.is_empty() {
                r.family.label().to_string()
            } else {
                format!("{} (a = {:.4})", r.family.label(), r.params[0])
            };
            let head = vec![family, r.policy.as_str().to_string()];
            let tail = match &r.result {
                Ok(s) => vec![
                    format!(
                        "{}, {}",
                        multiplier_text(&s.multipliers[0]),
                        multiplier_text(&s.multipliers[1])
                    ),
                    if s.neutral.len() == 2 {
                        "neutral (both at 1)".to_string()
                    } else if s.stable {
                        "yes".to_string()
                    } else {
                        "no".to_string()
                    },
                    format!(
                        "rtol {rtol:e}; step {:.2e} m, {:.2e} m/s (and half); error {:.1e}",
                        s.delta[0], s.delta[1], s.multiplier_error
                    ),
                ],
                Err(e) => vec![format!("not computed: {e}"), e.kind().into(), "-".into()],
            };
            head.into_iter().chain(tail).collect()
        })
        .collect();
    doc.table(
        &[
            "family",
            "policy",
            "multipliers (|lambda|)",
            "stable",
            "tolerance (rtol, difference step, error estimate)",
        ],
        body,
    );
}

fn outcome_text(o: &Option<Outcome>) -> String {
    match o {
        None => "-".into(),
        Some(Outcome::Recovered { from_step }) => format!("yes, from step {from_step}"),
        Some(Outcome::Settled) => "no: settles on another periodic gait".into(),
        Some(Outcome::Drifting) => "no: still drifting".into(),
        Some(Outcome::Failed { step, kind }) => format!("no: fails at step {step} ({kind})"),
    }
}

fn step_down_part(
    doc: &mut Doc,
    w: &mut Writer<'_>,
    runs: &[StepDownRun],
    multipliers: &[MultiplierRow],
) -> Result<(), ReportError> {
    let plan = step_down_plan();
    let drop_cm = -100.0 * STEP_DOWN.rise_m;
    doc.h(2, "A step down in the ground");
    doc.p(format!(
        "From the periodic gait the ground drops by {drop_cm} cm under step {} and stays there; {} steps at the fixed attack angle. Apex heights are measured above the ground the flight took off from; a run recovers when its last apex is its start apex within {} mm and {} mm/s.",
        STEP_DOWN.step,
        plan.steps,
        RECOVERY_TOL_M * 1e3,
        RECOVERY_TOL_MPS * 1e3
    ));
    let drawn: Vec<(FamilyRef, StepsRun)> = runs
        .iter()
        .filter_map(|r| {
            r.result
                .as_ref()
                .ok()
                .map(|s| (r.family.clone(), s.clone()))
        })
        .collect();
    w.figure(
        doc,
        STEP_DOWN_FIGURE,
        &format!(
            "Apex height (above the take-off ground) and apex speed against step, {drop_cm} cm step down at step {}.",
            STEP_DOWN.step
        ),
        crate::studies::steps::apex_svg(
            &drawn,
            &format!("{drop_cm} cm step down at step {}", STEP_DOWN.step),
        ),
    )?;
    let apex = |a: &Apex| format!("{:.4} m, {:.4} m/s", a.height_m, a.vx_mps);
    let mut body = Vec::new();
    let mut sentences = Vec::new();
    for r in runs {
        let label = policy_label(&r.family, r.policy);
        let run = match &r.result {
            Ok(run) => run,
            Err(e) => {
                body.push(vec![
                    label,
                    format!("not run: {e}"),
                    "-".into(),
                    "-".into(),
                    "-".into(),
                    "-".into(),
                    e.kind().into(),
                ]);
                continue;
            }
        };
        let apexes = r.apexes();
        let before = run
            .steps
            .iter()
            .find(|s| s.step == STEP_DOWN.step)
            .map_or("-".into(), |s| apex(&s.apex_before));
        let (last_step, last, ground) = apexes[apexes.len() - 1];
        let completed = run.steps.iter().filter(|s| s.feasible()).count();
        let outcome = r.outcome();
        body.push(vec![
            label.clone(),
            apex(&run.start_apex),
            before,
            format!("{} (step {last_step})", apex(&last)),
            format!("{:.4}", last.height_m + ground),
            format!("{completed} of {}", plan.steps),
            outcome_text(&outcome),
        ]);
        sentences.push(interpretation(
            &label,
            run,
            &outcome,
            (last, ground),
            multipliers
                .iter()
                .find(|m| m.family == r.family && m.policy == r.policy),
        ));
    }
    doc.table(
        &[
            "policy",
            "start apex (h, vx)",
            "apex before the step down",
            "last apex",
            "last apex above the first ground (m)",
            "steps completed",
            "recovers",
        ],
        body,
    );
    if !sentences.is_empty() {
        doc.p(sentences.join(" "));
    }
    Ok(())
}

/// One sentence per run from its numbers: what it did and what its multipliers say.
fn interpretation(
    label: &str,
    run: &StepsRun,
    outcome: &Option<Outcome>,
    (last, ground): (Apex, f64),
    multipliers: Option<&MultiplierRow>,
) -> String {
    let start = run.start_apex;
    let what = match outcome {
        Some(Outcome::Recovered { from_step }) => {
            format!("The {label} returns to its start apex by step {from_step}")
        }
        Some(Outcome::Settled) => format!(
            "The {label} does not return: it keeps the speed it lands with and settles on another periodic gait, apex {:+.4} m above its start apex over the lower ground ({:+.4} m in the world), speed {:+.4} m/s",
            last.height_m - start.height_m,
            last.height_m + ground - start.height_m,
            last.vx_mps - start.vx_mps
        ),
        Some(Outcome::Drifting) => format!(
            "The {label} is still drifting at the last step (apex {:+.4} m, {:+.4} m/s from its start)",
            last.height_m - start.height_m,
            last.vx_mps - start.vx_mps
        ),
        Some(Outcome::Failed { step, kind }) => format!(
            "The {label} drifts away from its start apex (by {:+.4} m and {:+.4} m/s at its last apex) and fails at step {step} ({kind})",
            last.height_m - start.height_m,
            last.vx_mps - start.vx_mps
        ),
        None => format!("The {label} did not run"),
    };
    let why = match multipliers.map(|m| &m.result) {
        Some(Ok(s)) => {
            let free: Vec<f64> = (0..2)
                .filter(|i| !s.neutral.contains(i))
                .map(|i| modulus(&s.multipliers[i]))
                .collect();
            match free.first() {
                None => "; both its multipliers are neutral, so no disturbance is undone".into(),
                Some(&m) if m < 1.0 => format!(
                    "; its multiplier that is not neutral is {m:.6}, inside the unit circle"
                ),
                Some(&m) => format!(
                    "; its multiplier that is not neutral is {m:.6}, outside the unit circle"
                ),
            }
        }
        _ => String::new(),
    };
    format!("{what}{why}.")
}

fn asymmetric_part(doc: &mut Doc, rows: &[TakeoffRow], td: &TouchDown, model: &Model) {
    doc.h(2, "An asymmetric stance: a step that speeds up");
    doc.p(format!(
        "One step of the take-off quintic from the touch-down at {} m/s to a faster take-off: theta1 is solved by shooting (Brent's method to {THETA1_XTOL:e} rad on the speed reached at the take-off point, docs/model.md \"Asymmetric stance\"), the step is then planned by each planner and verified by the forward replay. The signed leg work must equal the change of mechanical energy; the planner in x reports the energy change as its signed work, so the check is the time planner's quadrature.",
        td.vx0
    ));
    let mut body = Vec::new();
    let mut failures: Vec<String> = Vec::new();
    for r in rows {
        let target = format!("{} m/s, {} m/s", r.target.vx_mps, r.target.vy_mps);
        let row = match &r.result {
            Ok(g) => vec![
                target,
                r.planner.as_str().to_string(),
                theta1(g).map_or("-".into(), |t| format!("{:.6}", t.to_degrees())),
                format!(
                    "{:.1e} m/s, {:.1e} m/s",
                    (g.takeoff.vx - r.target.vx_mps).abs(),
                    (g.takeoff.vy - r.target.vy_mps).abs()
                ),
                format!("{:.2}", g.max_force_n),
                format!("{:.4}", g.signed_work_j),
                format!("{:.4}", g.energy_change_j),
                format!("{:.1e}", (g.signed_work_j - g.energy_change_j).abs()),
                g.verification_error_m
                    .map_or("-".into(), |e| format!("{e:.1e}")),
            ],
            Err(e) => {
                let why = format!(
                    "At {} / {} m/s there is no step ({}): {}.",
                    r.target.vx_mps,
                    r.target.vy_mps,
                    e.kind(),
                    e
                );
                if !failures.contains(&why) {
                    failures.push(why);
                }
                let mut row = vec![
                    target,
                    r.planner.as_str().to_string(),
                    format!("none: {}", e.kind()),
                ];
                row.resize(9, "-".into());
                row
            }
        };
        body.push(row);
    }
    doc.table(
        &[
            "take-off target (vx1, vy1)",
            "planner",
            "theta1 (deg)",
            "take-off velocity error",
            "max force (N)",
            "signed work (J)",
            "energy change (J)",
            "|work - energy change| (J)",
            "verification error (m)",
        ],
        body,
    );
    // The planners' difference is the error estimate of each number the table shows.
    let mut notes = failures;
    for pair in rows.chunks(2) {
        if let [a, b] = pair
            && let (Ok(ga), Ok(gb)) = (&a.result, &b.result)
        {
            let dt = match (theta1(ga), theta1(gb)) {
                (Some(x), Some(y)) if x == y => {
                    "nothing in theta1 (the shooting reads the speed off the solve in x for both)"
                        .to_string()
                }
                (Some(x), Some(y)) => {
                    format!("{:.1e} deg in theta1", (x - y).abs().to_degrees())
                }
                _ => "-".into(),
            };
            let (energy_change, kinetic) = takeoff_energy_change(ga, td, model);
            notes.push(format!(
                "At {} / {} m/s the planners differ by {dt}, {:.1e} N in the maximum force and {:.1e} J in the signed work; the energy change from the take-off state in closed form, m (v1^2 - v0^2) / 2 + m g (y1 - y0) = {:.4} J, of which kinetic {:+.4} J.",
                a.target.vx_mps,
                a.target.vy_mps,
                (ga.max_force_n - gb.max_force_n).abs(),
                (ga.signed_work_j - gb.signed_work_j).abs(),
                energy_change,
                kinetic,
            ));
        }
    }
    if !notes.is_empty() {
        doc.p(notes.join(" "));
    }
}

/// The speed transition: how the intermediate targets are chosen, the steps, why one step
/// fewer fails, and the figures.
fn transition_section(
    doc: &mut Doc,
    w: &mut Writer<'_>,
    study: &Result<TransitionStudy, TransitionStudyError>,
) -> Result<(), ReportError> {
    let spec = transition_spec();
    doc.h(2, "A speed transition");
    doc.p(format!(
        "From the periodic gait at {} m/s to the one at {} m/s (touch-downs at vy0 = {} m/s, each at its SLIP periodic attack angle) in the fewest asymmetric steps whose leg force stays within [0, limit]. For k steps, step j aims at the apex height, apex speed and next attack angle interpolated linearly at j/k between the two gaits', the last at the end gait's; each stance is a take-off quintic from the touch-down that occurs, its take-off speed solved so that the next apex is the target (the deadbeat stance, docs/model.md \"Running many steps\"). k = 1, 2, ... is tried until every step is feasible. `pmb transition --from-vx {} --to-vx {}` gives the same.",
        spec.from_speed_mps, spec.to_speed_mps, spec.vy_mps, spec.from_speed_mps, spec.to_speed_mps
    ));
    let study = match study {
        Ok(s) => s,
        Err(e) => {
            doc.p(format!("No transition ({}): {e}.", e.kind()));
            return Ok(());
        }
    };
    let t = &study.transition;
    doc.p(format!(
        "Force limit {:.1} N ({}; the periodic gaits' largest forces are {:.1} N and {:.1} N). Steps needed: {}.{}",
        study.max_force_n,
        if study.default_limit {
            format!(
                "{} x the larger periodic gait's largest force",
                crate::studies::transition::DEFAULT_FORCE_MARGIN
            )
        } else {
            "given".to_string()
        },
        study.periodic_max_force_n[0],
        study.periodic_max_force_n[1],
        t.steps_needed,
        match t.one_fewer.as_ref().and_then(|a| a.failure.as_ref()) {
            Some(f) => format!(" With one step fewer: {} ({}).", f.message, f.kind),
            None => String::new(),
        }
    ));
    let body = t
        .plan
        .steps
        .iter()
        .map(|s| {
            let g = &s.stance.gait;
            vec![
                s.step.to_string(),
                format!("{:.4}", g.touchdown.vx0),
                format!("{:.4}", g.takeoff.vx),
                format!("{:.4}", g.takeoff.vy),
                format!("{:.4}", s.stance.theta1_rad.to_degrees()),
                format!("{:.1}", g.max_force_n),
                format!("{:.4}, {:.4}", s.flight.apex.height_m, s.flight.apex.vx_mps),
                format!("{:.1e}", s.stance.apex_error_m.abs()),
                g.verification_error_m
                    .map_or("-".into(), |e| format!("{e:.1e}")),
            ]
        })
        .collect();
    doc.table(
        &[
            "step",
            "touch-down vx0 (m/s)",
            "take-off vx1 (m/s)",
            "take-off vy1 (m/s)",
            "theta1 (deg)",
            "max force (N)",
            "next apex (m, m/s)",
            "apex error (m)",
            "verification error (m)",
        ],
        body,
    );
    doc.p(format!(
        "Every stance at rtol = {:e}; theta1 by Brent's method to {THETA1_XTOL:e} rad; the apex error is the planned take-off's apex minus its target; the verification replays each stance through the forward dynamics.",
        super::writer::RTOL
    ));
    w.figure(
        doc,
        TRANSITION_FIGURES[0],
        "Leg force of each transition step against the time in its stance (the series every 1 ms).",
        crate::studies::transition::forces_svg(study),
    )?;
    w.figure(
        doc,
        TRANSITION_FIGURES[1],
        "Apex speed after each step's take-off, and its target.",
        crate::studies::transition::apex_svg(study),
    )?;
    Ok(())
}
