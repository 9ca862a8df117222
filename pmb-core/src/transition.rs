//! The deadbeat policy and transitions between periodic gaits (docs/model.md "Running many
//! steps", "Asymmetric stance").
//!
//! A deadbeat stance is an asymmetric take-off stance ([`crate::takeoff`]) from whatever
//! touch-down occurs, planned so that the flight after it has a given apex `(h*, vx*)`: take-off
//! `vx1 = vx*`, and `vy1 >= 0` such that
//!
//! ```text
//! y1(theta1(vy1)) + vy1^2 / (2 g) = h*,      y1 = r0 cos(theta1)
//! ```
//!
//! with `theta1(vy1)` the shooting's take-off angle for that target velocity. The outer
//! equation is solved on `vy1` ([`deadbeat_gait`]): a fixed-point step
//! `vy1 <- sqrt(2 g (h* - y1(theta1(vy1))))`, accelerated by the secant through the last two
//! iterates, until `vy1` changes by at most [`VY1_TOL`] `(1 + |vy1|)` m/s. The next touch-down
//! at the target's attack angle then is the target's: the target is back after one step.
//!
//! A transition from the periodic gait at touch-down speed `A` to the one at `B` is `k` such
//! stances whose targets step from `A`'s apex and attack angle to `B`'s linearly in the step
//! index ([`transition_targets`]); [`plan_transition`] returns the fewest `k` for which every
//! stance is feasible with its largest leg force within the limit.

use crate::flight::{self, Apex, Flight};
use crate::gait::{self, Gait, GaitError, GaitOptions};
use crate::model::{Family, Model, TouchDown};
use crate::numfmt::Fix;
use crate::stance::{StanceError, Workspace};
use crate::steps::{
    Policy, Stability, StepFailure, StepsError, StepsPlan, StepsRun, run_steps_with, stability_at,
};
use crate::takeoff::{TakeoffTarget, solve_theta1};

/// Tolerance of the outer solve on the take-off `vy1`, m/s (relative to `1 + |vy1|`): the apex
/// height it leaves is off by about `vy1 VY1_TOL / g`, below `1e-13` m here.
pub const VY1_TOL: f64 = 1e-12;
/// The most outer iterations of [`deadbeat_gait`].
pub const MAX_OUTER_ITERATIONS: usize = 40;
/// The most steps [`plan_transition`] tries by default.
pub const MAX_TRANSITION_STEPS: usize = 50;

/// Where a deadbeat stance is to send the body: the apex of the flight after it, and the
/// attack angle of the touch-down that flight ends in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitTarget {
    /// The apex after the take-off, above the take-off's ground.
    pub apex: Apex,
    /// The attack angle of the next touch-down, rad.
    pub theta0: f64,
}

impl GaitTarget {
    /// The periodic gait at `td`: its apex `y0 + vy0^2 / (2 g)`, `vx0`, and its attack angle.
    pub fn periodic(td: &TouchDown, model: &Model) -> GaitTarget {
        GaitTarget {
            apex: Apex::of_touchdown(td, model),
            theta0: td.theta0,
        }
    }
}

/// A planned deadbeat stance.
#[derive(Clone, Debug, PartialEq)]
pub struct DeadbeatStance {
    /// The measured (and, when asked, verified) step of the take-off family.
    pub gait: Gait,
    /// The solved take-off leg angle, rad.
    pub theta1_rad: f64,
    /// The take-off velocity aimed at, m/s (`vx1 = vx*`, `vy1` from the outer solve).
    pub target: TakeoffTarget,
    /// Outer iterations used.
    pub iterations: usize,
    /// Apex of the planned take-off minus the target's, m.
    pub apex_error_m: f64,
}

/// Why a deadbeat stance could not be planned.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DeadbeatError {
    /// The take-off stance at some iterate failed (its own kind).
    #[error(transparent)]
    Gait(#[from] GaitError),
    /// The take-off point reached with `vx1 = vx*` lies above the target apex: no take-off
    /// velocity gives that apex.
    #[error(
        "infeasible: the take-off point (y1 = {} m at theta1 = {} deg) lies above the target apex {} m, so no take-off velocity reaches that apex",
        crate::numfmt::Fixed4(*y1_m), crate::numfmt::Fixed4(*theta1_deg), crate::numfmt::Fixed4(*apex_m)
    )]
    ApexBelowTakeoff {
        /// COM height at take-off, m.
        y1_m: f64,
        /// The take-off angle, deg.
        theta1_deg: f64,
        /// The target apex, m.
        apex_m: f64,
    },
    /// The outer solve on `vy1` did not settle.
    #[error(
        "the deadbeat take-off vy1 did not converge in {iterations} iterations (last change {} m/s)",
        crate::numfmt::Num(*change_mps)
    )]
    NoConvergence {
        /// Iterations used.
        iterations: usize,
        /// The last change of `vy1`, m/s.
        change_mps: f64,
    },
}

impl DeadbeatError {
    /// The cause in [`GaitError::kind`]'s vocabulary, plus `apex-below-takeoff` and
    /// `deadbeat-no-convergence`.
    pub fn kind(&self) -> &'static str {
        match self {
            DeadbeatError::Gait(e) => e.kind(),
            DeadbeatError::ApexBelowTakeoff { .. } => "apex-below-takeoff",
            DeadbeatError::NoConvergence { .. } => "deadbeat-no-convergence",
        }
    }

    /// As a [`GaitError`] (for the apex map of [`deadbeat_stability`], whose closures speak
    /// it): the two deadbeat-only causes become `invalid-input` with their values.
    pub fn into_gait(self) -> GaitError {
        match self {
            DeadbeatError::Gait(e) => e,
            DeadbeatError::ApexBelowTakeoff { y1_m, apex_m, .. } => {
                GaitError::Stance(StanceError::InvalidInput {
                    what: "deadbeat target (take-off point above the target apex, by m)",
                    value: y1_m - apex_m,
                })
            }
            DeadbeatError::NoConvergence { change_mps, .. } => {
                GaitError::Stance(StanceError::InvalidInput {
                    what: "deadbeat take-off vy1 (did not converge; last change, m/s)",
                    value: change_mps,
                })
            }
        }
    }
}

impl From<&DeadbeatError> for StepFailure {
    fn from(e: &DeadbeatError) -> Self {
        StepFailure {
            kind: e.kind(),
            message: e.to_string(),
        }
    }
}

/// The deadbeat stance of the take-off family `F` (parameters `theta1`, `vx1`, `vy1`, as the
/// take-off quintic) from `td` toward the apex `target` (module docs): the outer solve on
/// `vy1`, then the gait at the solved take-off angle, measured (and verified when
/// `opts.verify`) as any other. The gait's own step length and COT are those of a flight to a
/// touch-down at `td`'s attack angle; a run replaces them with the actual next flight's.
pub fn deadbeat_gait<F: Family>(
    td: &TouchDown,
    target: Apex,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<DeadbeatStance, DeadbeatError> {
    let r0 = model.leg_length;
    let h = target.height_m;
    // A mirrored take-off (theta1 = theta0) leaves at y0: the first guess.
    let mut v = target.speed_at(td.y0, model).unwrap_or(0.0);
    let mut prev: Option<(f64, f64)> = None;
    let mut change = f64::INFINITY;
    for it in 1..=MAX_OUTER_ITERATIONS {
        let aim = TakeoffTarget {
            vx_mps: target.vx_mps,
            vy_mps: v,
        };
        let s = solve_theta1::<F>(td, model, aim, opts, ws)?;
        let y1 = r0 * s.theta1_rad.cos();
        // The take-off vy1 that reaches the apex from y1 (docs/model.md "Running many steps").
        let Some(next) = target.speed_at(y1, model) else {
            return Err(DeadbeatError::ApexBelowTakeoff {
                y1_m: y1,
                theta1_deg: s.theta1_rad.to_degrees(),
                apex_m: h,
            });
        };
        let psi = v - next;
        if psi.abs() <= VY1_TOL * (1.0 + v.abs()) {
            let gait = gait::run(&s.family, td, model, opts, ws).map_err(|e| {
                GaitError::TakeoffInfeasible {
                    vx1_mps: aim.vx_mps,
                    theta1_deg: s.theta1_rad.to_degrees(),
                    solved: true,
                    source: Box::new(e),
                }
            })?;
            let gait = gait::Gait {
                takeoff_angle_rad: Some(s.theta1_rad),
                ..gait
            };
            let apex = Apex::of_takeoff(&gait.takeoff, model);
            return Ok(DeadbeatStance {
                apex_error_m: apex.height_m - h,
                gait,
                theta1_rad: s.theta1_rad,
                target: aim,
                iterations: it,
            });
        }
        // The secant through the last two iterates of psi(v) = v - next(v); the plain
        // fixed-point step where it is undefined or leaves vy1 >= 0.
        let secant = prev.and_then(|(vp, pp)| {
            let d = psi - pp;
            let s = v - psi * (v - vp) / d;
            (d != 0.0 && s.is_finite() && s >= 0.0).then_some(s)
        });
        let new = secant.unwrap_or(next);
        change = (new - v).abs();
        prev = Some((v, psi));
        v = new;
    }
    Err(DeadbeatError::NoConvergence {
        iterations: MAX_OUTER_ITERATIONS,
        change_mps: change,
    })
}

/// A run of the deadbeat policy (docs/model.md "Running many steps"): from the periodic gait at
/// `start` (step 1 touches down there), every stance a [`deadbeat_gait`] of `F` toward the
/// periodic gait at `target` (its apex, and its attack angle for every touch-down after the
/// first). With `target = start` a disturbance is undone in the step that meets it.
pub fn run_deadbeat<F: Family>(
    start: &TouchDown,
    target: &TouchDown,
    plan: &StepsPlan,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<StepsRun, StepsError> {
    run_deadbeat_policy::<F>(Policy::Deadbeat, start, target, plan, model, opts, ws)
}

/// [`run_deadbeat`] blind ([`Policy::Deadbeat`]: every apex aimed at `h*` above the take-off's
/// ground) or seeing ([`Policy::DeadbeatSeen`]: at `h* + dh` above it, `dh` the rise of the
/// next stance's ground, so `h*` above that ground; docs/model.md "The deadbeat policy that
/// sees the ground"). Any other policy is refused (`invalid-input`).
pub fn run_deadbeat_policy<F: Family>(
    policy: Policy,
    start: &TouchDown,
    target: &TouchDown,
    plan: &StepsPlan,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<StepsRun, StepsError> {
    if !policy.is_deadbeat() {
        return Err(StepsError::InvalidPlan(format!(
            "the {} policy is not a deadbeat policy",
            policy.as_str()
        )));
    }
    let aim = GaitTarget::periodic(target, model);
    // Every flight after a deadbeat stance lands at the target's attack angle.
    let opts = &GaitOptions {
        next_theta0: Some(aim.theta0),
        ..*opts
    };
    run_steps_with(
        policy,
        start,
        plan,
        model,
        |k| if k == 1 { start.theta0 } else { aim.theta0 },
        |_, td, rise| {
            // The apex is measured from the take-off's ground: `h*` above the next ground
            // is `h* + rise` above this one (0 for the blind policy).
            let apex = Apex {
                height_m: aim.apex.height_m + rise,
                ..aim.apex
            };
            deadbeat_gait::<F>(td, apex, model, opts, ws)
                .map(|s| s.gait)
                .map_err(|e| (&e).into())
        },
    )
}

/// The Floquet multipliers of the deadbeat apex map at the periodic gait at `td` (the map
/// plans every stance toward that gait's apex, so its Jacobian vanishes wherever the stance is
/// feasible): [`stability_at`] with the deadbeat stance.
pub fn deadbeat_stability<F: Family>(
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<Stability, StepsError> {
    let apex = Apex::of_touchdown(td, model);
    stability_at(Policy::Deadbeat, td, model, opts.stance.rtol, |t| {
        deadbeat_gait::<F>(t, apex, model, opts, ws)
            .map(|s| s.gait)
            .map_err(DeadbeatError::into_gait)
    })
}

/// The targets of a `k`-step transition from the periodic gait at `from` to the one at `to`:
/// target `j` (1..=k) is `from`'s apex and attack angle plus `j / k` of the way to `to`'s
/// (heights, speeds and angles each linearly in `j`); the last is `to`'s.
pub fn transition_targets(
    from: &TouchDown,
    to: &TouchDown,
    k: usize,
    model: &Model,
) -> Vec<GaitTarget> {
    let (a, b) = (
        GaitTarget::periodic(from, model),
        GaitTarget::periodic(to, model),
    );
    (1..=k)
        .map(|j| {
            if j == k {
                return b;
            }
            let s = j as f64 / k as f64;
            let lerp = |p: f64, q: f64| p + s * (q - p);
            GaitTarget {
                apex: Apex {
                    height_m: lerp(a.apex.height_m, b.apex.height_m),
                    vx_mps: lerp(a.apex.vx_mps, b.apex.vx_mps),
                },
                theta0: lerp(a.theta0, b.theta0),
            }
        })
        .collect()
}

/// One planned step of a transition.
#[derive(Clone, Debug, PartialEq)]
pub struct TransitionStep {
    /// Counted from 1.
    pub step: usize,
    /// The apex and next attack angle this step aims at.
    pub target: GaitTarget,
    /// The planned stance (its gait holds the touch-down, the metrics, the verification).
    pub stance: DeadbeatStance,
    /// The flight from its take-off to the next touch-down at `target.theta0`.
    pub flight: Flight,
    /// Foot to next foot, m: `x1 + vx1 tf + r0 sin(target.theta0)`.
    pub step_length_m: f64,
    /// `W / (m g L)` over this step.
    pub cot: f64,
}

/// Why a `k`-step transition failed: the step, its cause and, for the force limit, the force.
#[derive(Clone, Debug, PartialEq)]
pub struct TransitionFailure {
    /// The failing step, from 1.
    pub step: usize,
    /// `max-force-exceeded`, or the stance's or flight's kind.
    pub kind: &'static str,
    /// A readable sentence.
    pub message: String,
    /// The step's largest leg force when it exceeded the limit, N.
    pub max_force_n: Option<f64>,
}

/// A `k`-step transition as planned: the steps up to the first that failed.
#[derive(Clone, Debug, PartialEq)]
pub struct TransitionAttempt {
    /// The number of steps asked for.
    pub steps_asked: usize,
    /// The steps planned (all `steps_asked` of them when `failure` is `None`).
    pub steps: Vec<TransitionStep>,
    /// The first step that failed.
    pub failure: Option<TransitionFailure>,
}

impl TransitionAttempt {
    /// Every step feasible and within the force limit.
    pub fn feasible(&self) -> bool {
        self.failure.is_none() && self.steps.len() == self.steps_asked
    }
}

/// The `k`-step transition from the periodic gait at `from` to the one at `to`
/// ([`transition_targets`]), each stance a [`deadbeat_gait`] of `F`, each step's largest leg
/// force held to `max_force_n` (N); planning stops at the first step that fails.
pub fn transition_steps<F: Family>(
    from: &TouchDown,
    to: &TouchDown,
    k: usize,
    max_force_n: f64,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> TransitionAttempt {
    let targets = transition_targets(from, to, k, model);
    let mut attempt = TransitionAttempt {
        steps_asked: k,
        steps: Vec::with_capacity(k),
        failure: None,
    };
    let mut td = *from;
    for (i, target) in targets.iter().enumerate() {
        let step = i + 1;
        let fail = |kind: &'static str, message: String, force: Option<f64>| TransitionFailure {
            step,
            kind,
            message,
            max_force_n: force,
        };
        let o = GaitOptions {
            next_theta0: Some(target.theta0),
            ..*opts
        };
        let stance = match deadbeat_gait::<F>(&td, target.apex, model, &o, ws) {
            Ok(s) => s,
            Err(e) => {
                attempt.failure = Some(fail(e.kind(), e.to_string(), None));
                return attempt;
            }
        };
        let force = stance.gait.max_force_n;
        if force > max_force_n {
            attempt.failure = Some(fail(
                "max-force-exceeded",
                format!(
                    "step {step}: the leg force reaches {} N, above the limit {} N",
                    Fix(force, 1),
                    Fix(max_force_n, 1)
                ),
                Some(force),
            ));
            return attempt;
        }
        let to_ = stance.gait.takeoff;
        let flight = match flight::from_takeoff(&to_, target.theta0, 0.0, model) {
            Ok(f) => f,
            Err(e) => {
                let e = GaitError::from(e);
                attempt.failure = Some(fail(e.kind(), e.to_string(), None));
                return attempt;
            }
        };
        let length = flight.step_length_m;
        let next = TouchDown::new(target.theta0, flight.vx_mps, flight.vy_mps, model);
        attempt.steps.push(TransitionStep {
            step,
            target: *target,
            cot: stance.gait.work_j / (model.weight() * length),
            stance,
            flight,
            step_length_m: length,
        });
        match next {
            Ok(n) => td = n,
            Err(e) => {
                let e = GaitError::from(e);
                attempt.failure = Some(fail(e.kind(), e.to_string(), None));
                return attempt;
            }
        }
    }
    attempt
}

/// The fewest-step transition found by [`plan_transition`].
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    /// The number of steps needed.
    pub steps_needed: usize,
    /// The feasible plan with that many steps.
    pub plan: TransitionAttempt,
    /// The plan with one step fewer and why it failed (`None` when one step suffices).
    pub one_fewer: Option<TransitionAttempt>,
}

/// Why no transition was found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TransitionError {
    /// No number of steps up to the cap works; the last attempt says why.
    #[error(
        "no transition within {max_steps} steps: with {max_steps} steps, {}",
        last.failure.as_ref().map_or(String::new(), |f| f.message.clone())
    )]
    NoTransition {
        /// The cap.
        max_steps: usize,
        /// The attempt with `max_steps` steps.
        last: Box<TransitionAttempt>,
    },
    /// A periodic end gait itself breaks the force limit (or is infeasible).
    #[error("the periodic gait at {speed_mps} m/s: {message}")]
    EndGait {
        /// Its touch-down speed, m/s.
        speed_mps: f64,
        /// The cause's kind.
        kind: &'static str,
        /// Why.
        message: String,
    },
    /// The cap or the limit is not usable.
    #[error("{0}")]
    InvalidInput(String),
}

impl TransitionError {
    /// `no-transition`, the end gait's kind (`max-force-exceeded` for its force), or
    /// `invalid-input`.
    pub fn kind(&self) -> &'static str {
        match self {
            TransitionError::NoTransition { .. } => "no-transition",
            TransitionError::EndGait { kind, .. } => kind,
            TransitionError::InvalidInput(_) => "invalid-input",
        }
    }
}

/// The fewest steps `k` (1..=`max_steps`) for which [`transition_steps`] from the periodic gait
/// at `from` to the one at `to` is feasible with every step's leg force within
/// `[0, max_force_n]`; the attempt with `k - 1` steps is kept to say why it failed. The two
/// periodic gaits are checked first (each is the target's own deadbeat stance, a symmetric one).
///
/// The search doubles `k` (1, 2, 4, ...; `max_steps` last) until an attempt is feasible, then
/// bisects between the last infeasible and the first feasible `k`: about `2 K + K log2 K` stances
/// for an answer `K` instead of the `K^2 / 2` of trying every `k` in turn (1000 steps: 419 s
/// before). It assumes that more steps do not make a feasible transition infeasible (smaller
/// changes per step bring each stance closer to a periodic one; docs/model.md "Transitions"),
/// which [`fewest_steps_in_turn`] checks where a test wants it.
pub fn plan_transition<F: Family>(
    from: &TouchDown,
    to: &TouchDown,
    max_force_n: f64,
    max_steps: usize,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<Transition, TransitionError> {
    plan_transition_with::<F>(
        from,
        to,
        max_force_n,
        max_steps,
        model,
        opts,
        ws,
        &mut |_, _| {},
    )
}

/// [`plan_transition`], calling `attempted(k, feasible)` after each attempt (a progress line).
#[allow(clippy::too_many_arguments)]
pub fn plan_transition_with<F: Family>(
    from: &TouchDown,
    to: &TouchDown,
    max_force_n: f64,
    max_steps: usize,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
    attempted: &mut dyn FnMut(usize, bool),
) -> Result<Transition, TransitionError> {
    if max_steps == 0 {
        return Err(TransitionError::InvalidInput(
            "the cap on the number of steps must be at least 1".into(),
        ));
    }
    if !(max_force_n.is_finite() && max_force_n > 0.0) {
        return Err(TransitionError::InvalidInput(format!(
            "the force limit must be a positive number of N, got {}",
            crate::numfmt::Num(max_force_n)
        )));
    }
    for end in [from, to] {
        let quick = GaitOptions {
            verify: false,
            series: None,
            ..*opts
        };
        let apex = Apex::of_touchdown(end, model);
        let failed = |kind, message| TransitionError::EndGait {
            speed_mps: end.vx0,
            kind,
            message,
        };
        match deadbeat_gait::<F>(end, apex, model, &quick, ws) {
            Err(e) => return Err(failed(e.kind(), e.to_string())),
            Ok(s) if s.gait.max_force_n > max_force_n => {
                return Err(failed(
                    "max-force-exceeded",
                    format!(
                        "its leg force reaches {} N, above the limit {} N",
                        Fix(s.gait.max_force_n, 1),
                        Fix(max_force_n, 1)
                    ),
                ));
            }
            Ok(_) => {}
        }
    }
    let mut attempt = |k| {
        let a = transition_steps::<F>(from, to, k, max_force_n, model, opts, ws);
        attempted(k, a.feasible());
        a
    };
    // Doubling: `below` is the largest k known infeasible (with its attempt), `above` the
    // first known feasible.
    let mut below: Option<TransitionAttempt> = None;
    let mut k = 1;
    let mut above = loop {
        let a = attempt(k);
        if a.feasible() {
            break a;
        }
        if k == max_steps {
            return Err(TransitionError::NoTransition {
                max_steps,
                last: Box::new(a),
            });
        }
        below = Some(a);
        k = (2 * k).min(max_steps);
    };
    // Bisection between them.
    loop {
        let lo = below.as_ref().map_or(0, |b| b.steps_asked);
        if above.steps_asked - lo <= 1 {
            return Ok(Transition {
                steps_needed: above.steps_asked,
                plan: above,
                one_fewer: below,
            });
        }
        let a = attempt(lo + (above.steps_asked - lo) / 2);
        if a.feasible() {
            above = a;
        } else {
            below = Some(a);
        }
    }
}

/// [`plan_transition`]'s answer by trying every `k` from 1 in turn (`K^2 / 2` stances): the
/// reference that checks its doubling and bisection where feasibility is not known to grow
/// with `k`. `None` when no `k` up to `max_steps` is feasible.
pub fn fewest_steps_in_turn<F: Family>(
    from: &TouchDown,
    to: &TouchDown,
    max_force_n: f64,
    max_steps: usize,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Option<usize> {
    (1..=max_steps)
        .find(|&k| transition_steps::<F>(from, to, k, max_force_n, model, opts, ws).feasible())
}
