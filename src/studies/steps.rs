//! Many steps and stability over a family handle (docs/model.md "Running many steps"): the
//! policies of `pmb_core::steps` run with a [`FamilyRef`]'s gait as the stance planner, the
//! per-step CSV, and the figure of apex height and speed against step.

use super::family::FamilyRef;
#[cfg(feature = "plot")]
use crate::plot::{LineChart, PlotError, Series, line_chart_svg};
use pmb_core::gait::GaitOptions;
use pmb_core::stance::Workspace;
use pmb_core::steps::{
    Policy, Stability, StepsError, StepsPlan, StepsRun, run_steps, stability_at,
};
use pmb_core::{Model, TouchDown};

/// Refuses a policy the family cannot run: SLIP runs only the `slip` policy, the take-off
/// quintic only `deadbeat` (whose every stance it plans), another path family only
/// `symmetric`.
pub fn check_policy(family: &FamilyRef, policy: Policy) -> Result<(), String> {
    let kind = family.kind();
    let takeoff = kind == super::family::FamilyKind::TakeoffSolved;
    match (policy, !kind.has_path()) {
        (Policy::Slip, false) => Err(format!(
            "--policy slip runs the passive SLIP: leave --family out or give --family slip (not {family})"
        )),
        (Policy::Symmetric | Policy::Deadbeat | Policy::DeadbeatSeen, true) => Err(format!(
            "--policy {}: SLIP has no path to re-plan; give a path family (e.g. --family tuned-quartic) or --policy slip",
            policy.as_str()
        )),
        (Policy::Deadbeat | Policy::DeadbeatSeen, false) if !takeoff => Err(format!(
            "--policy {} plans every stance with the take-off quintic: leave --family out or give --family takeoff-quintic (not {family})",
            policy.as_str()
        )),
        (Policy::Symmetric, false) if takeoff => Err(
            "--policy symmetric: the take-off quintic is the deadbeat policy's stance; give a symmetric path family (e.g. --family tuned-quartic)".into(),
        ),
        _ => Ok(()),
    }
}

/// `plan.steps` steps of `family` under `policy` from its periodic gait at `td` (fixed attack
/// angle `td.theta0`): each stance is the family's gait at the touch-down that occurs; for
/// the deadbeat policy, [`run_deadbeat`] back to the gait at `td`.
pub fn run(
    family: &FamilyRef,
    policy: Policy,
    td: &TouchDown,
    plan: &StepsPlan,
    model: &Model,
    params: &[f64],
    opts: &GaitOptions,
) -> Result<StepsRun, StepsError> {
    check_policy(family, policy).map_err(StepsError::InvalidPlan)?;
    if policy.is_deadbeat() {
        return run_deadbeat(policy, td, td, plan, model, opts);
    }
    let mut ws = Workspace::new();
    run_steps(policy, td, plan, model, |t| {
        family.gait(t, model, params, opts, &mut ws)
    })
}

/// The deadbeat policy (blind, or seeing the ground: `policy`) from the periodic gait at
/// `start` toward the one at `target` (docs/model.md "Running many steps", "The deadbeat
/// policy that sees the ground"): every stance a take-off quintic planned so that the apex
/// after it is `target`'s, the touch-downs after the first at `target`'s attack angle
/// (`pmb_core::transition::run_deadbeat_policy`).
pub fn run_deadbeat(
    policy: Policy,
    start: &TouchDown,
    target: &TouchDown,
    plan: &StepsPlan,
    model: &Model,
    opts: &GaitOptions,
) -> Result<StepsRun, StepsError> {
    let mut ws = Workspace::new();
    pmb_core::transition::run_deadbeat_policy::<pmb_generated::TakeoffQuintic>(
        policy, start, target, plan, model, opts, &mut ws,
    )
}

/// The Floquet multipliers of `policy`'s apex map at the periodic gait of `family` at `td`
/// (`pmb_core::steps::stability_at`: central differences, the step `cbrt(rtol)` and its
/// half). The gaits of the differences are not verified (verification does not change them).
pub fn stability(
    family: &FamilyRef,
    policy: Policy,
    td: &TouchDown,
    model: &Model,
    params: &[f64],
    opts: &GaitOptions,
) -> Result<Stability, StepsError> {
    check_policy(family, policy).map_err(StepsError::InvalidPlan)?;
    let opts = GaitOptions {
        verify: false,
        series: None,
        ..*opts
    };
    let mut ws = Workspace::new();
    if policy.is_deadbeat() {
        return pmb_core::transition::deadbeat_stability::<pmb_generated::TakeoffQuintic>(
            td, model, &opts, &mut ws,
        );
    }
    stability_at(policy, td, model, opts.stance.rtol, |t| {
        family.gait(t, model, params, &opts, &mut ws)
    })
}

/// The columns of `steps.csv`, SI units in the names.
pub const CSV_HEADER: &str = "policy,family,step,ground_m,push_mps,apex_height_m,apex_vx_mps,theta0_deg,vx0_mps,vy0_mps,x1_m,y1_m,vx1_mps,vy1_mps,max_force_n,stance_time_s,work_j,step_length_m,cot,feasible,failure,foot_x_m,foot_on_edge";

fn cell(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| format!("{v}"))
}

/// One row per step of each run (apex: the one before the step; `theta0_deg` the step's own
/// attack angle; `foot_x_m` the foot's world position, step 1's at 0; empty cells where a
/// failed step has no value).
pub fn steps_csv(runs: &[(FamilyRef, StepsRun)]) -> String {
    let mut s = format!("{CSV_HEADER}\n");
    for (family, run) in runs {
        for r in &run.steps {
            let td = r.touchdown.as_ref();
            let st = r.stance.as_ref();
            let to = st.map(|s| s.takeoff);
            let cells = [
                run.policy.as_str().to_string(),
                family.as_str().to_string(),
                r.step.to_string(),
                format!("{}", r.ground_m),
                format!("{}", r.push_mps),
                format!("{}", r.apex_before.height_m),
                format!("{}", r.apex_before.vx_mps),
                format!("{}", td.map_or(run.theta0, |t| t.theta0).to_degrees()),
                cell(td.map(|t| t.vx0)),
                cell(td.map(|t| t.vy0)),
                cell(to.map(|t| t.x)),
                cell(to.map(|t| t.y)),
                cell(to.map(|t| t.vx)),
                cell(to.map(|t| t.vy)),
                cell(st.map(|s| s.max_force_n)),
                cell(st.map(|s| s.stance_time_s)),
                cell(st.map(|s| s.work_j)),
                cell(r.step_length_m),
                cell(r.cot),
                r.feasible().to_string(),
                r.failure.as_ref().map_or("", |f| f.kind).to_string(),
                format!("{}", r.foot_x_m),
                r.foot_on_edge.to_string(),
            ];
            s.push_str(&cells.join(","));
            s.push('\n');
        }
    }
    s
}

/// The apex points of a run: step 0 is the periodic gait's apex, step `k` the apex after
/// step `k`'s take-off (while the run lasts).
pub fn apex_points(run: &StepsRun) -> Vec<(usize, pmb_core::steps::Apex)> {
    let mut out = vec![(0, run.start_apex)];
    for r in &run.steps {
        if let Some(f) = r.flight_after {
            out.push((r.step, f.apex));
        }
    }
    out
}

/// Width and height of each panel of `apex.svg`, px.
pub const PANEL: (u32, u32) = (900, 520);

/// `apex.svg`: the apex height (above the ground it was left from) and the apex speed against
/// the step, one line per run, as two panels one above the other. `note` (e.g. the
/// disturbance) goes into the titles.
#[cfg(feature = "plot")]
pub fn apex_svg(runs: &[(FamilyRef, StepsRun)], note: &str) -> Result<String, PlotError> {
    let label = |f: &FamilyRef, r: &StepsRun| match r.policy {
        Policy::Slip => "passive SLIP".to_string(),
        Policy::Deadbeat => format!("deadbeat ({f})"),
        Policy::DeadbeatSeen => format!("deadbeat seeing the ground ({f})"),
        Policy::Symmetric => format!("symmetric re-plan ({f})"),
    };
    let panel = |title: &str, y_label: &str, value: fn(&pmb_core::steps::Apex) -> f64| {
        let mut chart = LineChart::new(title, "step", y_label).with_integer_x();
        for (f, r) in runs {
            let pts = apex_points(r)
                .iter()
                .map(|(k, a)| (*k as f64, value(a)))
                .collect();
            chart = chart.with_series(Series::new(label(f, r), pts).marked_at_points());
        }
        line_chart_svg(&chart.distinguish(), PANEL.0, PANEL.1)
    };
    let suffix = if note.is_empty() {
        String::new()
    } else {
        format!(" ({note})")
    };
    let top = panel(
        &format!("Apex height{suffix}"),
        "apex height above take-off ground (m)",
        |a| a.height_m,
    )?;
    let bottom = panel(
        &format!("Apex speed{suffix}"),
        "apex horizontal speed (m/s)",
        |a| a.vx_mps,
    )?;
    Ok(stack_panels(&[top, bottom], PANEL))
}

/// Panels of size `panel` (each a whole SVG document) one above the other in one SVG.
pub fn stack_panels(panels: &[String], panel: (u32, u32)) -> String {
    let inner = |svg: &str, y: u32| {
        let body = svg.find("<svg").map_or(svg, |i| &svg[i..]);
        body.replacen("<svg", &format!("<svg x=\"0\" y=\"{y}\""), 1)
    };
    let (w, h) = panel;
    let total = h * panels.len() as u32;
    let bodies: Vec<String> = panels
        .iter()
        .enumerate()
        .map(|(i, p)| inner(p, h * i as u32))
        .collect();
    format!(
        "<svg width=\"{w}\" height=\"{total}\" viewBox=\"0 0 {w} {total}\" xmlns=\"http://www.w3.org/2000/svg\">\n{}\n</svg>\n",
        bodies.join("\n")
    )
}
