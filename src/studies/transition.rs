//! Transitions between periodic gaits (docs/model.md "Running many steps"): the periodic gaits
//! at two touch-down speeds, the fewest deadbeat-like take-off quintic steps between them within
//! a leg-force limit (`pmb_core::transition::plan_transition`), and the figures of the force
//! profiles and the apex speeds.

#[cfg(feature = "plot")]
use crate::plot::{LineChart, PlotError, Series, line_chart_svg};
use pmb_core::gait::{GaitError, GaitOptions};
use pmb_core::stance::{Sampling, Workspace};
use pmb_core::steps::Apex;
use pmb_core::transition::{
    DeadbeatError, MAX_TRANSITION_STEPS, Transition, TransitionError, deadbeat_gait,
    plan_transition_with,
};
use pmb_core::{Model, TouchDown};
use pmb_generated::TakeoffQuintic;

/// The margin of the default force limit over the larger periodic gait's largest force.
pub const DEFAULT_FORCE_MARGIN: f64 = 1.1;

/// What a transition is asked to do. Speeds are horizontal touch-down speeds, m/s.
#[derive(Clone, Debug, PartialEq)]
pub struct TransitionSpec {
    /// The periodic gait's touch-down `vx` at the start, m/s.
    pub from_speed_mps: f64,
    /// The periodic gait's touch-down `vx` at the end, m/s.
    pub to_speed_mps: f64,
    /// The periodic gaits' touch-down `vy` (negative = down), m/s.
    pub vy_mps: f64,
    /// The leg-force limit, N; `None`: [`DEFAULT_FORCE_MARGIN`] times the larger of the two
    /// periodic gaits' largest forces.
    pub max_force_n: Option<f64>,
    /// The most steps tried.
    pub max_steps: usize,
}

impl Default for TransitionSpec {
    fn default() -> Self {
        TransitionSpec {
            from_speed_mps: 3.0,
            to_speed_mps: 3.5,
            vy_mps: -0.5,
            max_force_n: None,
            max_steps: MAX_TRANSITION_STEPS,
        }
    }
}

/// A transition with its ends and its limit.
#[derive(Clone, Debug, PartialEq)]
pub struct TransitionStudy {
    /// The periodic gait's touch-down at the start (attack angle: SLIP's periodic one).
    pub from: TouchDown,
    /// The periodic gait's touch-down at the end.
    pub to: TouchDown,
    /// The largest leg forces of the two periodic gaits, N.
    pub periodic_max_force_n: [f64; 2],
    /// The limit used, N.
    pub max_force_n: f64,
    /// Whether the limit is the default (else given).
    pub default_limit: bool,
    /// The fewest steps and their plan.
    pub transition: Transition,
}

/// Why a transition study failed.
#[derive(Debug, thiserror::Error)]
pub enum TransitionStudyError {
    /// A periodic end gait could not be found or planned.
    #[error(transparent)]
    Gait(#[from] GaitError),
    /// No transition (or the limit or the cap is unusable).
    #[error(transparent)]
    Transition(#[from] TransitionError),
}

impl TransitionStudyError {
    /// The cause's kind (`no-transition`, `max-force-exceeded`, a gait's kind).
    pub fn kind(&self) -> &'static str {
        match self {
            TransitionStudyError::Gait(e) => e.kind(),
            TransitionStudyError::Transition(e) => e.kind(),
        }
    }
}

/// The periodic gait's touch-down at horizontal speed `vx` and `vy`, at the SLIP periodic
/// attack angle (as `pmb gait` chooses it).
pub fn periodic_touchdown(
    vx: f64,
    vy: f64,
    model: &Model,
    opts: &GaitOptions,
) -> Result<TouchDown, GaitError> {
    let theta0 = pmb_core::slip::periodic_attack_angle(vx, vy, model, &opts.stance)?;
    Ok(TouchDown::new(theta0, vx, vy, model)?)
}

/// The largest leg force of the periodic gait at `td` (its own deadbeat stance, the mirrored
/// take-off quintic, i.e. the tuned quartic), N. A deadbeat-only failure keeps its own kind
/// (`apex-below-takeoff`: the take-off point lies above the apex, e.g. a touch-down so nearly
/// horizontal that the apex is the touch-down height), as `plan_transition` reports it for
/// an end gait, never `invalid-input` for valid input.
fn periodic_force(
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
) -> Result<f64, TransitionStudyError> {
    let quick = GaitOptions {
        verify: false,
        series: None,
        ..*opts
    };
    match deadbeat_gait::<TakeoffQuintic>(
        td,
        Apex::of_touchdown(td, model),
        model,
        &quick,
        &mut Workspace::new(),
    ) {
        Ok(s) => Ok(s.gait.max_force_n),
        Err(DeadbeatError::Gait(e)) => Err(e.into()),
        Err(e) => Err(TransitionError::EndGait {
            speed_mps: td.vx0,
            kind: e.kind(),
            message: e.to_string(),
        }
        .into()),
    }
}

/// The fewest-step transition of `spec` (the gaits verified and their force series kept when
/// `opts` asks for them).
pub fn transition(
    spec: &TransitionSpec,
    model: &Model,
    opts: &GaitOptions,
) -> Result<TransitionStudy, TransitionStudyError> {
    transition_with(spec, model, opts, &mut |_, _| {})
}

/// [`transition`], calling `attempted(k, feasible)` after each number of steps tried.
pub fn transition_with(
    spec: &TransitionSpec,
    model: &Model,
    opts: &GaitOptions,
    attempted: &mut dyn FnMut(usize, bool),
) -> Result<TransitionStudy, TransitionStudyError> {
    let from = periodic_touchdown(spec.from_speed_mps, spec.vy_mps, model, opts)?;
    let to = periodic_touchdown(spec.to_speed_mps, spec.vy_mps, model, opts)?;
    let forces = [
        periodic_force(&from, model, opts)?,
        periodic_force(&to, model, opts)?,
    ];
    let (max_force_n, default_limit) = match spec.max_force_n {
        Some(n) => (n, false),
        None => (DEFAULT_FORCE_MARGIN * forces[0].max(forces[1]), true),
    };
    let mut ws = Workspace::new();
    let transition = plan_transition_with::<TakeoffQuintic>(
        &from,
        &to,
        max_force_n,
        spec.max_steps,
        model,
        opts,
        &mut ws,
        attempted,
    )?;
    Ok(TransitionStudy {
        from,
        to,
        periodic_max_force_n: forces,
        max_force_n,
        default_limit,
        transition,
    })
}

/// The options of a transition's figures: verified gaits with their force series every 1 ms.
pub fn figure_options(opts: &GaitOptions) -> GaitOptions {
    GaitOptions {
        series: Some(Sampling::Spacing(1e-3)),
        ..*opts
    }
}

/// Width and height of each figure, px.
pub const SIZE: (u32, u32) = (900, 520);

/// `forces.svg`: each step's leg force against the time within its stance (one line per step,
/// from the gaits' series; a gait without a series is left out).
#[cfg(feature = "plot")]
pub fn forces_svg(study: &TransitionStudy) -> Result<String, PlotError> {
    let t = &study.transition;
    let mut chart = LineChart::new(
        format!(
            "Leg force of each transition step, {} to {} m/s in {} steps (limit {:.0} N)",
            study.from.vx0, study.to.vx0, t.steps_needed, study.max_force_n
        ),
        "time in stance (s)",
        "leg force (N)",
    );
    for s in &t.plan.steps {
        if let Some(series) = &s.stance.gait.series {
            let pts = series.iter().map(|r| (r.t, r.force)).collect();
            chart = chart.with_series(Series::new(format!("step {}", s.step), pts));
        }
    }
    line_chart_svg(&chart.distinguish(), SIZE.0, SIZE.1)
}

/// The apex speeds of a transition: step 0 the start gait's, step `k` the one after step
/// `k`'s take-off, m/s.
pub fn apex_speeds(study: &TransitionStudy) -> Vec<(usize, f64)> {
    let mut out = vec![(0, study.from.vx0)];
    out.extend(
        study
            .transition
            .plan
            .steps
            .iter()
            .map(|s| (s.step, s.flight.apex.vx_mps)),
    );
    out
}

/// `apex.svg`: the apex speed against the step, with the targets.
#[cfg(feature = "plot")]
pub fn apex_svg(study: &TransitionStudy) -> Result<String, PlotError> {
    let t = &study.transition;
    let reached = apex_speeds(study)
        .into_iter()
        .map(|(k, v)| (k as f64, v))
        .collect();
    let mut targets = vec![(0.0, study.from.vx0)];
    targets.extend(
        t.plan
            .steps
            .iter()
            .map(|s| (s.step as f64, s.target.apex.vx_mps)),
    );
    let chart = LineChart::new(
        format!(
            "Apex speed over the transition, {} to {} m/s",
            study.from.vx0, study.to.vx0
        ),
        "step",
        "apex horizontal speed (m/s)",
    )
    .with_integer_x()
    .with_series(Series::new("after the step's take-off", reached).marked_at_points())
    .with_series(Series::new("target", targets).marked_at_points());
    line_chart_svg(&chart.distinguish(), SIZE.0, SIZE.1)
}
