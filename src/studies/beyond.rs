//! The studies of the report's section "Beyond the paper" (docs/model.md "Running many
//! steps", "Asymmetric stance"): the Floquet multipliers of the paper's gaits, a step down in
//! the ground under each policy, an asymmetric stance of the take-off quintic and a speed
//! transition, with the settings the report runs them at.
//!
//! Plain functions returning their results ([`multipliers`], [`step_down`], [`asymmetric`],
//! [`speed_transition`]), so a test can compare them with the library called directly;
//! `src/report/beyond.rs` renders them. [`step_down`] and [`multipliers`] take a list of
//! policies ([`step_down_policies`]: the symmetric re-plan, deadbeat and the passive SLIP).

use crate::catalog::FamilyName;
use crate::studies::family::FamilyRef;
use crate::studies::transition::{TransitionSpec, TransitionStudy, TransitionStudyError};
use pmb_core::gait::{Gait, GaitError, GaitOptions, Planner};
use pmb_core::steps::{Apex, Disturbance, Policy, Stability, StepsError, StepsPlan, StepsRun};
use pmb_core::takeoff::TakeoffTarget;
use pmb_core::{Model, TouchDown};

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

/// [`TAKEOFF_TARGETS`] as the take-off quintic's targets.
pub fn takeoff_targets() -> Vec<TakeoffTarget> {
    TAKEOFF_TARGETS
        .iter()
        .map(|&(vx_mps, vy_mps)| TakeoffTarget { vx_mps, vy_mps })
        .collect()
}

/// The cases of the multipliers table: SLIP, the symmetric re-plan of every other built-in
/// family (the free sextic at `free_sextic_a`, its min-max-force `a`), and the take-off
/// quintic's deadbeat.
pub fn multiplier_cases(free_sextic_a: f64) -> Vec<(FamilyRef, Policy, Vec<f64>)> {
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
    cases
}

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
        ground: None,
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

/// The theta1 a take-off quintic gait was solved for, rad.
pub fn theta1(g: &Gait) -> Option<f64> {
    g.takeoff_angle_rad
}

/// The change of mechanical energy from the touch-down `td` to the gait's take-off state in
/// closed form, J: `m (v1^2 - v0^2) / 2 + m g (y1 - y0)`, and its kinetic part.
pub fn takeoff_energy_change(g: &Gait, td: &TouchDown, model: &Model) -> (f64, f64) {
    let e0 = 0.5 * model.mass * (td.vx0 * td.vx0 + td.vy0 * td.vy0);
    let to = g.takeoff;
    let kinetic = 0.5 * model.mass * (to.vx * to.vx + to.vy * to.vy);
    let e1 = kinetic + model.weight() * (to.y - td.y0);
    (e1 - e0, kinetic - e0)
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
