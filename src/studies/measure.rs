//! What the studies keep of one gait (moved here from `studies/mod.rs` and `studies/scan.rs`
//! unchanged): [`StepMetrics`] and the mid-stance `d2F/dt2` of the single/double-hump scan
//! (docs/model.md "Other studies the paper makes"), and the JSON number form of the studies
//! (their CSV number is [`pmb_core::numfmt::csv_num`], the one every CSV uses). It names no
//! other study, so the family handle (`family.rs`) and the studies that take the handle all
//! sit above it (docs/design.md "Layers").

use pmb_core::gait::{Gait, GaitError, GaitOptions, measure};
use pmb_core::metrics::Profile;
use pmb_core::model::FittedPath;
use pmb_core::stance::{Workspace, plan_stance};
use pmb_core::{Family, Model, TouchDown};

/// What a grid point of a study keeps of one step: the numbers of [`Gait`] a study reads,
/// without its names, coefficients, series and reports, so that a sweep cell allocates
/// nothing once its workspace has grown and a map of 437k cells stays ~50 MB (a `Gait` is
/// several times larger). Made only by [`StepMetrics::of_gait`]. SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMetrics {
    /// Leg force at touch-down, N.
    pub start_force_n: f64,
    /// At mid-stance, `x = 0`.
    pub mid_force_n: f64,
    /// Largest leg force over the stance, N.
    pub max_force_n: f64,
    /// Stance duration, s.
    pub stance_time_s: f64,
    /// `W / (m g L)` by its definition (docs/model.md).
    pub cot: f64,
    /// Positive leg work `∫|F rd| dt`, J.
    pub work_j: f64,
    /// Step length, foot to next foot, m.
    pub step_length_m: f64,
    /// Flight time, s.
    pub flight_time_s: f64,
    /// Number of interior maxima of the leg force.
    pub humps: usize,
    /// The force profile's shape.
    pub profile: Profile,
    /// Whether the take-off mirrors the touch-down (a periodic step).
    pub periodic: bool,
    /// `None` when verification was not asked for (and for SLIP).
    pub verification_error_m: Option<f64>,
    /// The leg's largest knee torque, N m, when the options asked for a leg
    /// (`GaitOptions::leg`; docs/model.md "A robot's leg and its limits").
    pub max_knee_torque_nm: Option<f64>,
}

impl StepMetrics {
    /// The same numbers read off a full [`Gait`].
    pub fn of_gait(g: &Gait) -> StepMetrics {
        StepMetrics {
            start_force_n: g.start_force_n,
            mid_force_n: g.mid_force_n,
            max_force_n: g.max_force_n,
            stance_time_s: g.stance_time_s,
            cot: g.cot,
            work_j: g.work_j,
            step_length_m: g.step_length_m,
            flight_time_s: g.flight_time_s,
            humps: g.humps,
            profile: g.profile,
            periodic: g.periodic,
            verification_error_m: g.verification_error_m,
            max_knee_torque_nm: knee_torque(g.leg.as_ref()),
        }
    }

    /// Steps per second, `1 / (stance time + flight time)`, Hz.
    pub fn step_frequency_hz(&self) -> f64 {
        1.0 / (self.stance_time_s + self.flight_time_s)
    }

    /// Whether every number is finite (a study never writes NaN).
    pub fn is_finite(&self) -> bool {
        [
            self.start_force_n,
            self.mid_force_n,
            self.max_force_n,
            self.stance_time_s,
            self.cot,
            self.work_j,
            self.step_length_m,
            self.flight_time_s,
        ]
        .iter()
        .chain(self.verification_error_m.as_ref())
        .chain(self.max_knee_torque_nm.as_ref())
        .all(|v| v.is_finite())
    }
}

/// [`pmb_core::gait::pmb_gait`]'s numbers without naming the [`Gait`] (no allocation once
/// `ws` has grown): fit, then [`pmb_core::gait::measure`].
pub fn step_metrics<F: Family>(
    td: &TouchDown,
    model: &Model,
    params: &[f64],
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<StepMetrics, GaitError> {
    let family = F::fit(td, model, params)?;
    step_metrics_of(&family, td, model, opts, ws)
}

/// [`step_metrics`] of a family already fitted (a compiled one or a run-time
/// [`crate::runtime::RuntimeFitted`]).
pub fn step_metrics_of<P: FittedPath>(
    family: &P,
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<StepMetrics, GaitError> {
    measure(family, td, model, opts, ws).map(|g| StepMetrics::of_gait(&g))
}

/// The largest knee torque of a leg report that carries the stance.
fn knee_torque(leg: Option<&pmb_core::leg::LegReport>) -> Option<f64> {
    leg.and_then(|l| l.knee.as_ref().ok())
        .map(|k| k.max_knee_torque_nm)
}

/// A JSON number, or `null` for a value that is not finite (never NaN in output).
pub(crate) fn num(v: f64) -> serde_json::Value {
    if v.is_finite() {
        serde_json::json!(v)
    } else {
        serde_json::Value::Null
    }
}

/// `d2F/dt2` at mid-stance for the family `F` at these parameters, N/s^2.
pub fn mid_force_accel<F: Family>(
    td: &TouchDown,
    model: &Model,
    params: &[f64],
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<f64, GaitError> {
    let fam = F::fit(td, model, params)?;
    mid_force_accel_of(&fam, td, model, opts, ws)
}

/// [`mid_force_accel`] of a family already fitted (compiled or run-time).
pub fn mid_force_accel_of<P: FittedPath>(
    fam: &P,
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<f64, GaitError> {
    let stance = plan_stance(fam, td, model, &opts.stance, ws)?;
    // The stance state is `[x, xd, W, Ws, Jy, Jx]` (pmb_core::stance).
    let s = stance.mid_state();
    let (x, xd) = (s[0], s[1]);
    Ok(fam.dynamics_partials(x, xd, model).force_accel(xd))
}
