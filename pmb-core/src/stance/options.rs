//! What every stance planner is held to: the solve's options, the feasibility thresholds, the
//! step budget, the integration method by tolerance, and the checks of its inputs.

use super::error::{StanceError, integration_failed};
use crate::integrate::{EventHit, EventSpec, Method, RungeKutta, Tolerance};
use crate::model::{Model, StanceEnd, TouchDown};
use nalgebra::SVector;

/// Accuracy and limits of a stance solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StanceOptions {
    /// Relative (and absolute) tolerance of the integrator.
    pub rtol: f64,
    /// Give up when no stance end is found by this time, s.
    pub max_time_s: f64,
}

impl Default for StanceOptions {
    fn default() -> Self {
        StanceOptions {
            rtol: 1e-10,
            max_time_s: 5.0,
        }
    }
}

impl StanceOptions {
    pub(crate) fn check(&self) -> Result<(), StanceError> {
        if !(self.rtol.is_finite() && (1e-14..=0.1).contains(&self.rtol)) {
            return Err(StanceError::InvalidInput {
                what: "rtol (must lie in [1e-14, 0.1])",
                value: self.rtol,
            });
        }
        if !(self.max_time_s.is_finite() && self.max_time_s > 0.0) {
            return Err(StanceError::InvalidInput {
                what: "max_time_s (must be positive and finite)",
                value: self.max_time_s,
            });
        }
        Ok(())
    }
}

/// The leg force counts as negative (infeasible) only below `-FORCE_NEGATIVE_THRESHOLD m g`
/// (at tight tolerances; see [`force_negative_threshold`]).
pub const FORCE_NEGATIVE_THRESHOLD: f64 = 1e-9;
/// At loose tolerances the force near the ends of an acceleration-fitted stance, where the true
/// force is 0, is known only to about `2 m g δxd / vx0` with `δxd` the global error in `xd`:
/// the threshold grows as `FORCE_NEGATIVE_PER_RTOL rtol m g`.
pub const FORCE_NEGATIVE_PER_RTOL: f64 = 10.0;

/// Tolerances at or below this use DOP853 for the stance; looser ones DOPRI5. The
/// verification replay stays on DOPRI5: with DOP853 it took 12 + 4 steps on the reference gait
/// but needed 32 check points per step instead of 4 and cost 17% more instructions in all. On
/// the reference gait at rtol 1e-10 DOP853 takes 17 + 6 steps and 323 evaluations against
/// DOPRI5's 81 + 0 and 488; at loose tolerances its
/// long steps leave a larger error in the force near the stance ends than
/// [`force_negative_threshold`] (calibrated on DOPRI5) allows.
pub const DOP853_MAX_RTOL: f64 = 1e-9;

/// The integration method of the stance at `rtol` (see [`DOP853_MAX_RTOL`]).
pub fn stance_method(rtol: f64) -> Method {
    if rtol <= DOP853_MAX_RTOL {
        Method::Dop853
    } else {
        Method::Dopri5
    }
}

/// A stance's time-domain solve as every planner in time runs it: the method for the
/// tolerance, the error `mask` (quadratures ride on the motion's steps), from `t = 0` until a
/// terminal event, which it returns; none before `max_time_s` is `NoStanceEnd`.
pub(crate) fn solve_to_end<const N: usize, const M: usize>(
    rk: &mut RungeKutta<N>,
    opts: &StanceOptions,
    mask: [bool; N],
    rhs: impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    y0: SVector<f64, N>,
    events: impl FnMut(f64, &SVector<f64, N>) -> [f64; M],
    specs: &[EventSpec; M],
) -> Result<EventHit<N>, StanceError> {
    rk.set_error_mask(mask);
    rk.set_method(stance_method(opts.rtol));
    let out = rk
        .solve(
            Tolerance::new(opts.rtol),
            rhs,
            0.0,
            y0,
            opts.max_time_s,
            events,
            specs,
        )
        .map_err(integration_failed)?;
    out.terminal.ok_or(StanceError::NoStanceEnd { t_s: out.t })
}

/// The leg-force threshold below which the foot would lift, N (positive):
/// `max(FORCE_NEGATIVE_THRESHOLD, FORCE_NEGATIVE_PER_RTOL rtol) m g`.
pub fn force_negative_threshold(rtol: f64, model: &Model) -> f64 {
    FORCE_NEGATIVE_THRESHOLD.max(FORCE_NEGATIVE_PER_RTOL * rtol) * model.weight()
}

/// [`force_negative_threshold`] plus the rounding of the force itself at this touch-down:
/// `64 ε m V^2 / r0`, the force scale of the motion times a few dozen ulps (at high speed the
/// force at touch-down, 0 in exact arithmetic for the acceleration-fitted families, comes out
/// at `1e-16` of `m V^2 / r0`: 4e-5 N at 1e5 m/s; at the paper's 3 m/s the term is 9e-12 N).
pub fn force_threshold_at(rtol: f64, model: &Model, td: &TouchDown) -> f64 {
    let v2 = td.vx0 * td.vx0 + td.vy0 * td.vy0;
    force_negative_threshold(rtol, model) + 64.0 * f64::EPSILON * model.mass * v2 / model.leg_length
}
/// The leg counts as over-length only beyond `r0 (1 + OVER_LENGTH_TOLERANCE)`.
pub const OVER_LENGTH_TOLERANCE: f64 = 1e-9;

/// The step budget of every stance, SLIP and verification solve (step attempts). The paper's
/// gaits take 20-400 steps at any tolerance the planners accept; a stance that needs more than
/// this is one the model cannot describe at these inputs (for example a mass of 1e-38 kg on a
/// 16 kN/m spring), and stopping early keeps the work bounded whatever the magnitudes.
pub const STANCE_MAX_STEPS: usize = 100_000;

pub(super) fn check_finite(what: &'static str, value: f64) -> Result<(), StanceError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(StanceError::InvalidInput { what, value })
    }
}

/// Refuses a touch-down and model that would make the solve meaningless (non-finite numbers,
/// a non-positive `vx0`).
pub(crate) fn check_inputs(td: &TouchDown, model: &Model) -> Result<(), StanceError> {
    for (what, value) in [
        ("theta0", td.theta0),
        ("x0", td.x0),
        ("y0", td.y0),
        ("vx0", td.vx0),
        ("vy0", td.vy0),
    ] {
        check_finite(what, value)?;
    }
    if let Err(e) = model.validate() {
        return Err(StanceError::InvalidInput {
            what: e.name,
            value: e.value,
        });
    }
    if td.vx0 <= 0.0 {
        return Err(StanceError::InvalidInput {
            what: "vx0 (must be positive)",
            value: td.vx0,
        });
    }
    if td.y0 <= 0.0 {
        return Err(StanceError::InvalidInput {
            what: "y0 (must be positive)",
            value: td.y0,
        });
    }
    Ok(())
}

/// The path and its derivatives at the points a stance must pass where an expression written
/// in `x` is most often 0/0 or singular: the touch-down, mid-stance `x = 0` exactly (even paths
/// such as `sin(x)/x` or `ln(x^2)`) and the end, when it is a fixed `x`. The integrator never
/// lands on `x = 0` exactly, so without this a removable singularity there would be stepped
/// over and its neighbourhood's rounding reported (docs/model.md "Checks that hold on every
/// gait").
pub(crate) fn check_path_defined<F: crate::model::FittedPath>(
    fam: &F,
    x0: f64,
    end: StanceEnd,
) -> Result<(), StanceError> {
    let x1 = match end {
        StanceEnd::MirrorPoint => -x0,
        StanceEnd::AtX(x) => x,
        StanceEnd::ForceZero | StanceEnd::AtFittedX => 0.0,
    };
    for x in [x0, 0.0, x1] {
        let p = fam.path(x);
        if ![p.y, p.dy, p.d2y, p.d3y, p.d4y]
            .iter()
            .all(|v| v.is_finite())
        {
            return Err(StanceError::PathUndefined { x_m: x });
        }
    }
    Ok(())
}
