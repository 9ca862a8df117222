//! How large an unseen step in the ground a policy survives (docs/model.md "Terrain: how large
//! an unseen step a policy survives"): the largest single step up and step down at step 2, and
//! the largest rise of stairs up by the foot's position at a given run (docs/model.md "Terrain
//! by the foot's position"), after which every one of `steps` stances completes (within a
//! force limit where one is given), by bisection to [`HEIGHT_TOL_M`] over a stated search
//! range, with the cause of failure just beyond it.
//!
//! Bisection assumes survival is monotone in the height (a run that survives a higher step
//! survives a lower one); the two runs that bracket the answer are real runs, one surviving
//! and one failing, so the answer is exact to the tolerance at that bracket, whatever happens
//! elsewhere in the range.

#[cfg(feature = "plot")]
use crate::plot::{LineChart, PlotError, Series, line_chart_svg};
use crate::studies::family::FamilyRef;
use crate::studies::steps::{run, run_deadbeat};
use pmb_core::gait::GaitOptions;
use pmb_core::steps::{Disturbance, Policy, StepsError, StepsPlan, StepsRun};
use pmb_core::terrain::Ground;
use pmb_core::{Model, TouchDown};

/// The step at which the ground changes.
pub const DISTURBANCE_STEP: usize = 2;
/// How closely the largest height is found, m.
pub const HEIGHT_TOL_M: f64 = 1e-3;
/// The search range of each direction, m: the heights tried lie in `[0, SEARCH_M]`.
pub const SEARCH_M: f64 = 0.5;
/// The default stair run, m: a building stair's tread (0.28 to 0.30 m); the 3 m/s reference
/// gait's step of 0.89 m spans about three of them, so each step climbs about three risers.
pub const STAIR_RUN_M: f64 = 0.3;

/// Why a run just beyond the answer failed.
#[derive(Clone, Debug, PartialEq)]
pub struct Beyond {
    /// The height tried, m (a positive magnitude).
    pub height_m: f64,
    /// The step that failed (from 1), or `None` when every stance completed but one broke the
    /// force limit.
    pub step: Option<usize>,
    /// The failure's kind (`max-force-exceeded` for the force limit).
    pub kind: String,
    /// A readable sentence.
    pub message: String,
}

/// The largest height one direction survives.
#[derive(Clone, Debug, PartialEq)]
pub struct Margin {
    /// The largest height survived, m (a positive magnitude).
    pub max_m: f64,
    /// The run just beyond it (`None` when the whole search range is survived: then `max_m`
    /// is the range's end and the true margin is at least that).
    pub beyond: Option<Beyond>,
    /// Runs tried.
    pub runs: usize,
}

/// One policy's margins.
#[derive(Clone, Debug, PartialEq)]
pub struct PolicyRobustness {
    /// The policy.
    pub policy: Policy,
    /// The family it plans with.
    pub family: String,
    /// An unseen step up at step 2.
    pub step_up: Margin,
    /// An unseen step down at step 2.
    pub step_down: Margin,
    /// Stairs up from step 1's foot, the rise of each riser (at [`RobustnessSpec::stair_run_m`]).
    pub stairs: Margin,
}

/// What is asked.
#[derive(Clone, Debug)]
pub struct RobustnessSpec {
    /// Stances every run must complete (from step 1; the ground changes at step 2).
    pub steps: usize,
    /// The leg-force limit every stance must keep, N (`None`: none).
    pub max_force_n: Option<f64>,
    /// The tread depth of the stairs, m.
    pub stair_run_m: f64,
}

/// The plan of a robustness run: a single step of `rise` at [`DISTURBANCE_STEP`] (`stairs`
/// false), or stairs up of that rise at `spec.stair_run_m` without end.
pub fn plan(spec: &RobustnessSpec, stairs: bool, rise: f64) -> Result<StepsPlan, StepsError> {
    if stairs {
        let ground = Ground::stairs(rise, spec.stair_run_m, None)
            .map_err(|e| StepsError::InvalidPlan(e.to_string()))?;
        return Ok(StepsPlan {
            steps: spec.steps,
            disturbances: vec![],
            ground: Some(ground),
        });
    }
    Ok(StepsPlan {
        steps: spec.steps,
        ground: None,
        disturbances: vec![Disturbance {
            step: DISTURBANCE_STEP,
            rise_m: rise,
            push_mps: 0.0,
        }],
    })
}

/// Whether the run at `rise` (signed) survives, or why not.
fn outcome(run: &StepsRun, spec: &RobustnessSpec, rise: f64) -> Option<Beyond> {
    let height_m = rise.abs();
    if let Some(r) = run.steps.iter().find(|r| !r.feasible()) {
        let f = r
            .failure
            .as_ref()
            .expect("an infeasible step carries its failure");
        return Some(Beyond {
            height_m,
            step: Some(r.step),
            kind: f.kind.to_string(),
            message: f.message.clone(),
        });
    }
    if run.steps.len() < spec.steps {
        return Some(Beyond {
            height_m,
            step: Some(run.steps.len() + 1),
            kind: "stopped".into(),
            message: "the run stopped early".into(),
        });
    }
    if let Some(limit) = spec.max_force_n {
        let worst = run
            .steps
            .iter()
            .filter_map(|r| r.stance.as_ref())
            .map(|s| s.max_force_n)
            .fold(f64::NEG_INFINITY, f64::max);
        if worst > limit {
            let step = run
                .steps
                .iter()
                .find(|r| r.stance.as_ref().is_some_and(|s| s.max_force_n == worst))
                .map(|r| r.step);
            return Some(Beyond {
                height_m,
                step,
                kind: "max-force-exceeded".into(),
                message: format!(
                    "a stance needs {} N, more than the limit {} N",
                    pmb_core::numfmt::Fix(worst, 1),
                    pmb_core::numfmt::Num(limit)
                ),
            });
        }
    }
    None
}

/// The margins of `policy` (with `family`, the take-off quintic for deadbeat) from the
/// periodic gait at `td`.
pub fn robustness(
    family: &FamilyRef,
    policy: Policy,
    td: &TouchDown,
    model: &Model,
    params: &[f64],
    opts: &GaitOptions,
    spec: &RobustnessSpec,
) -> Result<PolicyRobustness, StepsError> {
    let try_at = |stairs: bool, rise: f64| -> Result<Option<Beyond>, StepsError> {
        let plan = plan(spec, stairs, rise)?;
        let run = if policy.is_deadbeat() {
            run_deadbeat(policy, td, td, &plan, model, opts)?
        } else {
            run(family, policy, td, &plan, model, params, opts)?
        };
        Ok(outcome(&run, spec, rise))
    };
    if let Some(why) = try_at(false, 0.0)? {
        return Err(StepsError::InvalidPlan(format!(
            "the {} policy does not survive level ground for {} steps ({}: {}), so no disturbance can be measured",
            policy.as_str(),
            spec.steps,
            why.kind,
            why.message
        )));
    }
    let margin = |stairs: bool, sign: f64| -> Result<Margin, StepsError> {
        let mut runs = 1;
        let (mut lo, mut hi) = (0.0, SEARCH_M);
        let mut beyond = try_at(stairs, sign * hi)?;
        runs += 1;
        if beyond.is_none() {
            return Ok(Margin {
                max_m: hi,
                beyond: None,
                runs,
            });
        }
        while hi - lo > HEIGHT_TOL_M {
            let mid = 0.5 * (lo + hi);
            runs += 1;
            match try_at(stairs, sign * mid)? {
                None => lo = mid,
                Some(why) => {
                    hi = mid;
                    beyond = Some(why);
                }
            }
        }
        Ok(Margin {
            max_m: lo,
            beyond,
            runs,
        })
    };
    Ok(PolicyRobustness {
        policy,
        family: family.as_str().to_string(),
        step_up: margin(false, 1.0)?,
        step_down: margin(false, -1.0)?,
        stairs: margin(true, 1.0)?,
    })
}

/// One touch-down speed of a table over speeds: each policy's margins, or why it could not be
/// measured there (policy, family, kind, message).
#[derive(Clone, Debug)]
pub struct SpeedRow {
    /// Touch-down horizontal velocity, m/s.
    pub vx_mps: f64,
    /// Touch-down speed, m/s.
    pub speed_mps: f64,
    /// Per policy.
    pub results: Vec<Result<PolicyRobustness, (Policy, String, String, String)>>,
}

/// `robustness.svg`: the largest step up, step down and stair rise against the touch-down
/// `vx`, one line per policy, three panels one above the other (the points a policy could not
/// be measured at are left out; a height at the search range's end is drawn at that end).
#[cfg(feature = "plot")]
pub fn robustness_svg(rows: &[SpeedRow], spec: &RobustnessSpec) -> Result<String, PlotError> {
    let mut policies: Vec<Policy> = Vec::new();
    for r in rows.iter().flat_map(|r| r.results.iter()).flatten() {
        if !policies.contains(&r.policy) {
            policies.push(r.policy);
        }
    }
    let panel = |title: String, pick: fn(&PolicyRobustness) -> &Margin| {
        let mut chart = LineChart::new(title, "touch-down vx (m/s)", "height (m)");
        for &p in &policies {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter_map(|row| {
                    row.results
                        .iter()
                        .flatten()
                        .find(|r| r.policy == p)
                        .map(|r| (row.vx_mps, pick(r).max_m))
                })
                .collect();
            chart = chart.with_series(Series::new(p.as_str(), pts).marked_at_points());
        }
        line_chart_svg(
            &chart.distinguish(),
            super::steps::PANEL.0,
            super::steps::PANEL.1,
        )
    };
    let n = spec.steps;
    let panels = [
        panel(
            format!("Largest unseen step up at step {DISTURBANCE_STEP} ({n} stances)"),
            |r| &r.step_up,
        )?,
        panel(
            format!("Largest unseen step down at step {DISTURBANCE_STEP} ({n} stances)"),
            |r| &r.step_down,
        )?,
        panel(
            format!(
                "Largest rise of stairs up, a riser every {} m ({n} stances)",
                pmb_core::numfmt::Num(spec.stair_run_m)
            ),
            |r| &r.stairs,
        )?,
    ];
    Ok(super::steps::stack_panels(&panels, super::steps::PANEL))
}
