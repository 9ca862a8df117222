//! The paper's studies as library calls shared by the CLI, the report and the tests
//! (docs/model.md "Other studies the paper makes"):
//!
//! - [`sweep`]: a family over a grid of attack and velocity angles (COT and max-force maps,
//!   the trade-off index NI);
//! - [`optimize`]: design parameters minimising the max leg force or the COT (grid + Brent
//!   for one parameter, bounded Nelder–Mead for several);
//! - [`scan`]: one design parameter over a grid, with the single/double-hump threshold
//!   located by root finding;
//! - [`family`]: the family handle every study takes (compiled types, SLIP);
//! - [`fit_path`]: design parameters fitted by least squares to a reference COM path (the
//!   SLIP stance);
//! - [`steps`]: many steps and the apex map's multipliers per policy (beyond the paper);
//! - [`range`]: the `A:B:STEP` grids and `LO:HI` brackets they take;
//! - here: Table 1, the free sextic's min-max-force `a`, and the allocation-free
//!   [`StepMetrics`] every grid point keeps.

pub mod family;
pub mod fit_path;
pub mod optimize;
pub mod range;
pub mod scan;
pub mod steps;
pub mod sweep;
pub mod transition;

use crate::catalog::FamilyName;
use pmb_core::gait::{Gait, GaitError, GaitOptions, measure};
use pmb_core::metrics::Profile;
use pmb_core::model::FittedPath;
use pmb_core::optimize::{TryOptimizeError, try_minimize_bounded};
use pmb_core::stance::Workspace;
use pmb_core::{Family, Model, TouchDown};

/// What a grid point of a study keeps of one step: the numbers of [`Gait`] without its names,
/// coefficients and series, so that a sweep cell allocates nothing once its workspace has
/// grown. SI units.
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
    /// Positive leg work `∫
    /// F rd
    ///  dt`, J.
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
        .all(|v| v.is_finite())
    }
}

/// [`pmb_core::gait::pmb_gait`]'s numbers without building the [`Gait`] report (no
/// allocation once `ws` has grown): fit, then [`pmb_core::gait::measure`].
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
    let s = measure(family, td, model, opts, ws)?;
    let m = &s.metrics;
    Ok(StepMetrics {
        start_force_n: m.start_force_n,
        mid_force_n: m.mid_force_n,
        max_force_n: m.max_force_n,
        stance_time_s: m.stance_time_s,
        cot: s.cot,
        work_j: m.work_j,
        step_length_m: s.flight.step_length_m,
        flight_time_s: s.flight.time_s,
        humps: m.humps,
        profile: m.profile,
        periodic: s.periodic,
        verification_error_m: s.verification_error_m,
    })
}

/// A JSON number, or `null` for a value that is not finite (never NaN in output).
pub(crate) fn num(v: f64) -> serde_json::Value {
    if v.is_finite() {
        serde_json::json!(v)
    } else {
        serde_json::Value::Null
    }
}

/// A number for a CSV cell: the shortest round-trip form (exponent notation for very small
/// or large magnitudes), or empty when not finite.
pub(crate) fn csv_num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:?}")
    } else {
        String::new()
    }
}

/// The free sextic's `a` bracket studied by the paper (docs/model.md "Other studies the paper makes").
pub const FREE_SEXTIC_A_RANGE: (f64, f64) = (-30.0, 10.0);

/// The `a` that minimises the free sextic's maximum leg force, with its gait.
///
/// The maximum force is a maximum over time, so it is only piecewise smooth in `a` and may
/// have several local minima: scan the bracket on a grid of `grid` points first, then refine
/// the best cell with Brent's bounded minimiser to `xtol` in `a`.
pub fn free_sextic_min_max_force(
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    (lo, hi): (f64, f64),
    grid: usize,
    xtol: f64,
    ws: &mut Workspace,
) -> Result<(f64, Gait), GaitError> {
    let fam = FamilyName::FreeSextic;
    let max_force = |a: f64, ws: &mut Workspace| -> Result<f64, GaitError> {
        fam.gait(td, model, &[a], opts, ws).map(|g| g.max_force_n)
    };
    let step = (hi - lo) / (grid.max(2) - 1) as f64;
    let mut best: Option<(f64, f64)> = None;
    let mut last_err = None;
    for i in 0..grid.max(2) {
        let a = lo + step * i as f64;
        match max_force(a, ws) {
            Ok(f) if best.is_none_or(|(_, fb)| f < fb) => best = Some((a, f)),
            Ok(_) => {}
            Err(e) => last_err = Some(e),
        }
    }
    let Some((a_grid, _)) = best else {
        return Err(last_err.expect("grid has at least two points"));
    };
    let (a0, a1) = ((a_grid - step).max(lo), (a_grid + step).min(hi));
    let min = try_minimize_bounded(|a| max_force(a, ws), a0, a1, xtol).map_err(|e| match e {
        TryOptimizeError::Objective { source, .. } => source,
        TryOptimizeError::Optimize(e) => GaitError::from(e),
    })?;
    let gait = fam.gait(td, model, &[min.x], opts, ws)?;
    Ok((min.x, gait))
}

/// docs/model.md's Table 1: the seven rows at one touch-down, in the paper's order.
pub fn table1(
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<Vec<Gait>, GaitError> {
    FamilyName::ALL
        .into_iter()
        .map(|fam| match fam {
            FamilyName::FreeSextic => {
                free_sextic_min_max_force(td, model, opts, FREE_SEXTIC_A_RANGE, 41, 1e-4, ws)
                    .map(|(_, g)| g)
            }
            _ => {
                let (_, defaults) = fam.params();
                fam.gait(td, model, defaults, opts, ws)
            }
        })
        .collect()
}
