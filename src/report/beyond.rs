//! The report's section "Beyond the paper": the Floquet multipliers of the paper's gaits, a
//! step down in the ground under each policy, and an asymmetric stance of the take-off
//! quintic (docs/model.md "Running many steps", "Asymmetric stance").
//!
//! The studies are plain functions returning their results ([`multipliers`], [`step_down`],
//! [`asymmetric`], [`speed_transition`]), so a test can compare them with the library called
//! directly; the section renders them. [`step_down`] and [`multipliers`] take a list of
//! policies ([`step_down_policies`]: the symmetric re-plan, deadbeat and the passive SLIP).

use super::doc::Doc;
use super::{ReportError, Writer};
use crate::catalog::FamilyName;
use crate::studies::family::FamilyRef;
use crate::studies::transition::{TransitionSpec, TransitionStudy, TransitionStudyError};
use pmb_core::gait::{Gait, GaitError, GaitOptions, Planner};
use pmb_core::steps::{
    Apex, Disturbance, Policy, Stability, StepsError, StepsPlan, StepsRun, difference_step,
};
use pmb_core::takeoff::{THETA1_XTOL, TakeoffTarget};
use pmb_core::{Model, TouchDown};

/// The figure of the step-down runs.
pub const STEP_DOWN_FIGURE: &str = "beyond_step_down_apex.svg";
/// The figures of the speed transition: each step's leg force, and the apex speeds.
pub const TRANSITION_FIGURES: [&str; 2] =
    ["beyond_transition_forces.svg", "beyond_transition_apex.svg"];

/// The speed transition of the report: 3 to 3.5 m/s at vy0 = -0.5 m/s, the default force
/// limit (`pmb transition --from-speed 3 --to-speed 3.5`).
pub fn transition_spec() -> TransitionSpec {
    TransitionSpec {
        from_speed_mps: 3.0,
        to_speed_mps: 3.5,
        ..TransitionSpec::default()
    }
}

/// The step down: 5 cm lower ground from step 3 on, over a run of 10 steps.
pub const STEP_DOWN: Disturbance = Disturbance {
    step: 3,
    rise_m: -0.05,
    push_mps: 0.0,
};
/// The number of steps of the step-down runs.
pub const STEP_DOWN_STEPS: usize = 10;

/// A run recovers when its last apex is its start apex within this height, m (the apex
/// heights measured above the ground each flight took off from, docs/model.md "Running many
/// steps")...
pub const RECOVERY_TOL_M: f64 = 1e-3;
/// ... and this speed, m/s.
pub const RECOVERY_TOL_MPS: f64 = 1e-3;

/// The policies of the step-down runs and the family each plans with: the symmetric re-plan
/// of the tuned quartic, deadbeat (every stance a take-off quintic) and the passive SLIP.
pub fn step_down_policies() -> Vec<(FamilyRef, Policy)> {
    vec![
        (FamilyName::TunedQuartic.entry(), Policy::Symmetric),
        (crate::catalog::takeoff_quintic(), Policy::Deadbeat),
        (FamilyName::Slip.entry(), Policy::Slip),
    ]
}

/// The asymmetric stances: take-off velocities (vx1, vy1) in m/s from the 3 / -0.5 m/s
/// touch-down. At vy1 = 0.5 m/s the faster take-off leaves too low to come back down to the
/// touch-down height (docs/model.md "Asymmetric stance"), so a steeper one is shown beside it.
pub const TAKEOFF_TARGETS: [(f64, f64); 2] = [(3.2, 0.5), (3.2, 0.7)];

/// One family and policy's multipliers at the report's touch-down.
pub struct MultiplierRow {
    /// The family the policy plans with.
    pub family: FamilyRef,
    /// The policy.
    pub policy: Policy,
    /// The family's design parameters.
    pub params: Vec<f64>,
    /// `studies::steps::stability`, or why it could not run.
    pub result: Result<Stability, StepsError>,
}

/// The multipliers of each `(family, policy, params)` at `td`
/// (`crate::studies::steps::stability`, central differences at `cbrt(rtol)`).
pub fn multipliers(
    cases: &[(FamilyRef, Policy, Vec<f64>)],
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
) -> Vec<MultiplierRow> {
    cases
        .iter()
        .map(|(family, policy, params)| MultiplierRow {
            family: family.clone(),
            policy: *policy,
            params: params.clone(),
            result: crate::studies::steps::stability(family, *policy, td, model, params, opts),
        })
        .collect()
}

/// The plan of the step-down runs: [`STEP_DOWN`] over [`STEP_DOWN_STEPS`] steps.
pub fn step_down_plan() -> StepsPlan {
    StepsPlan {
        steps: STEP_DOWN_STEPS,
        disturbances: vec![STEP_DOWN],
    }
}

/// How a run ended up against its start apex.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Every step completed and the last apex is the start apex within the tolerances;
    /// `from_step`: the first step from which every apex stays within them.
    Recovered {
        /// Counted from 1.
        from_step: usize,
    },
    /// Every step completed, the last two apexes agree within the tolerances, but not with
    /// the start apex: another periodic gait.
    Settled,
    /// Every step completed and the apex still moves by more than the tolerances.
    Drifting,
    /// The run stopped at `step` for `kind`.
    Failed {
        /// The failed step.
        step: usize,
        /// Its cause, `GaitError::kind`'s vocabulary.
        kind: &'static str,
    },
}

/// One policy's step-down run.
pub struct StepDownRun {
    /// The family the policy plans with.
    pub family: FamilyRef,
    /// The policy.
    pub policy: Policy,
    /// The run, or why it could not start.
    pub result: Result<StepsRun, StepsError>,
}

impl StepDownRun {
    /// The apexes, step 0 the start, with the height of the ground each was measured from
    /// (m above the first step's ground).
    pub fn apexes(&self) -> Vec<(usize, Apex, f64)> {
        let Ok(run) = &self.result else {
            return Vec::new();
        };
        let mut out = vec![(0, run.start_apex, 0.0)];
        for r in &run.steps {
            if let Some(f) = r.flight_after {
                out.push((r.step, f.apex, r.ground_m));
            }
        }
        out
    }

    /// The run's [`Outcome`] (`None` when it did not start).
    pub fn outcome(&self) -> Option<Outcome> {
        let run = self.result.as_ref().ok()?;
        if let Some(r) = run.steps.iter().find(|r| !r.feasible()) {
            return Some(Outcome::Failed {
                step: r.step,
                kind: r.failure.as_ref().map_or("unknown", |f| f.kind),
            });
        }
        let apexes = self.apexes();
        let near = |a: &Apex, b: &Apex| {
            (a.height_m - b.height_m).abs() <= RECOVERY_TOL_M
                && (a.vx_mps - b.vx_mps).abs() <= RECOVERY_TOL_MPS
        };
        let start = run.start_apex;
        let within = |k: usize| apexes[k..].iter().all(|(_, a, _)| near(a, &start));
        let n = apexes.len();
        // From the step down on: an undisturbed run trivially starts within the tolerance.
        let first = STEP_DOWN.step.min(n - 1);
        if within(n - 1) {
            let from = (first..n).find(|&k| within(k)).unwrap_or(n - 1);
            return Some(Outcome::Recovered {
                from_step: apexes[from].0,
            });
        }
        if n >= 2 && near(&apexes[n - 1].1, &apexes[n - 2].1) {
            return Some(Outcome::Settled);
        }
        Some(Outcome::Drifting)
    }
}

/// Runs `plan` under each `(family, policy)` from the periodic gait at `td` (the hook for
/// more policies: add them to the list).
pub fn step_down(
    policies: &[(FamilyRef, Policy)],
    plan: &StepsPlan,
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
) -> Vec<StepDownRun> {
    let opts = GaitOptions {
        series: None,
        ..*opts
    };
    policies
        .iter()
        .map(|(family, policy)| StepDownRun {
            family: family.clone(),
            policy: *policy,
            result: crate::studies::steps::run(family, *policy, td, plan, model, &[], &opts),
        })
        .collect()
}

/// One asymmetric stance: a take-off target on one planner.
pub struct TakeoffRow {
    /// The take-off velocity asked for.
    pub target: TakeoffTarget,
    /// The stance planner of the gait.
    pub planner: Planner,
    /// The take-off quintic's gait with its solved `theta1`, or why there is none.
    pub result: Result<Gait, GaitError>,
}

/// The take-off quintic's step from `td` to each target, on both planners.
pub fn asymmetric(
    targets: &[TakeoffTarget],
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
) -> Vec<TakeoffRow> {
    let family = crate::catalog::takeoff_quintic();
    let mut ws = pmb_core::stance::Workspace::new();
    let mut out = Vec::new();
    for t in targets {
        for planner in [Planner::Spectral, Planner::Time] {
            let o = GaitOptions {
                planner,
                series: None,
                ..*opts
            };
            out.push(TakeoffRow {
                target: *t,
                planner,
                result: family.gait(td, model, &[t.vx_mps, t.vy_mps], &o, &mut ws),
            });
        }
    }
    out
}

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

/// The theta1 of a take-off quintic gait, rad.
pub fn theta1(g: &Gait) -> Option<f64> {
    g.params.iter().find(|(n, _)| n == "theta1").map(|p| p.1)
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
    let mut cases: Vec<(FamilyRef, Policy, Vec<f64>)> =
        vec![(FamilyName::Slip.entry(), Policy::Slip, Vec::new())];
    for f in FamilyName::ALL
        .into_iter()
        .filter(|f| *f != FamilyName::Slip)
    {
        let params = if f == FamilyName::FreeSextic {
            vec![free_sextic_a]
        } else {
            Vec::new()
        };
        cases.push((f.entry(), Policy::Symmetric, params));
    }
    cases.push((
        crate::catalog::takeoff_quintic(),
        Policy::Deadbeat,
        Vec::new(),
    ));
    let rows = multipliers(&cases, td, model, opts);
    multipliers_table(doc, &rows, opts.stance.rtol);

    progress("beyond the paper: a step down under each policy");
    let runs = step_down(&step_down_policies(), &step_down_plan(), td, model, opts);
    step_down_part(doc, w, &runs, &rows)?;

    progress("beyond the paper: an asymmetric stance");
    let targets: Vec<TakeoffTarget> = TAKEOFF_TARGETS
        .iter()
        .map(|&(vx_mps, vy_mps)| TakeoffTarget { vx_mps, vy_mps })
        .collect();
    asymmetric_part(doc, &asymmetric(&targets, td, model, opts), td, model);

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
            let e0 = 0.5 * model.mass * (td.vx0 * td.vx0 + td.vy0 * td.vy0);
            let to = ga.takeoff;
            let e1 = 0.5 * model.mass * (to.vx * to.vx + to.vy * to.vy)
                + model.weight() * (to.y - td.y0);
            notes.push(format!(
                "At {} / {} m/s the planners differ by {dt}, {:.1e} N in the maximum force and {:.1e} J in the signed work; the energy change from the take-off state in closed form, m (v1^2 - v0^2) / 2 + m g (y1 - y0) = {:.4} J, of which kinetic {:+.4} J.",
                a.target.vx_mps,
                a.target.vy_mps,
                (ga.max_force_n - gb.max_force_n).abs(),
                (ga.signed_work_j - gb.signed_work_j).abs(),
                e1 - e0,
                0.5 * model.mass * (to.vx * to.vx + to.vy * to.vy) - e0,
            ));
        }
    }
    if !notes.is_empty() {
        doc.p(notes.join(" "));
    }
}

/// The report's speed transition ([`transition_spec`]), its gaits verified and their force
/// series kept for the figure.
pub fn speed_transition(
    model: &Model,
    opts: &GaitOptions,
) -> Result<TransitionStudy, TransitionStudyError> {
    crate::studies::transition::transition(
        &transition_spec(),
        model,
        &crate::studies::transition::figure_options(opts),
    )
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
        "From the periodic gait at {} m/s to the one at {} m/s (touch-downs at vy0 = {} m/s, each at its SLIP periodic attack angle) in the fewest asymmetric steps whose leg force stays within [0, limit]. For k steps, step j aims at the apex height, apex speed and next attack angle interpolated linearly at j/k between the two gaits', the last at the end gait's; each stance is a take-off quintic from the touch-down that occurs, its take-off speed solved so that the next apex is the target (the deadbeat stance, docs/model.md \"Running many steps\"). k = 1, 2, ... is tried until every step is feasible. `pmb transition --from-speed {} --to-speed {}` gives the same.",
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
        crate::report::RTOL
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
