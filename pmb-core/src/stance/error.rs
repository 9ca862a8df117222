//! Why a stance could not be planned, in a fixed vocabulary shared by every planner.

use crate::integrate::IntegrateError;
use crate::model::FitError;

/// Why a stance could not be planned. `kind()` is one of a fixed vocabulary.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StanceError {
    #[error("fit failed: {0}")]
    Fit(#[from] FitError),
    #[error("invalid input: {what} = {}", crate::numfmt::Num(*value))]
    InvalidInput { what: &'static str, value: f64 },
    #[error(
        "infeasible: horizontal velocity reaches 0 at t = {} s, {}",
        crate::numfmt::Fixed4(*t_s),
        if *past_mid { "after mid-stance (the body falls back)" } else { "before mid-stance" }
    )]
    StopsBeforeMidStance { t_s: f64, x_m: f64, past_mid: bool },
    #[error(
        "infeasible: the stance ends at t = {} s at x = {x_m:.4} m, before mid-stance",
        crate::numfmt::Fixed4(*t_s)
    )]
    EndsBeforeMidStance { t_s: f64, x_m: f64 },
    #[error(
        "infeasible: the leg force falls below zero ({force_n:.3e} N) at t = {} s: the foot would lift",
        crate::numfmt::Fixed4(*t_s)
    )]
    LegForceNegative { t_s: f64, force_n: f64 },
    #[error(
        "infeasible: the path is singular (p - x p' = 0) at t = {} s, x = {x_m:.4} m",
        crate::numfmt::Fixed4(*t_s)
    )]
    SingularPath { t_s: f64, x_m: f64 },
    #[error(
        "the path is undefined at x = {} m: the path or one of its first four derivatives is not a finite number there (0/0, a logarithm or a power of 0, an overflow). pmb evaluates a path as written and does not take limits of removable singularities (sin(x)/x at 0): write the path without the singular expression there, e.g. as its series",
        crate::numfmt::Num(*x_m)
    )]
    PathUndefined { x_m: f64 },
    #[error(
        "infeasible: the leg is longer than its free length ({} m > {} m) at t = {} s",
        crate::numfmt::Num(*length_m),
        crate::numfmt::Num(*r0_m),
        crate::numfmt::Fixed4(*t_s)
    )]
    LegOverLength { t_s: f64, length_m: f64, r0_m: f64 },
    #[error(
        "no end of stance before t = {} s (max_time_s): the body neither reaches the end of the path nor stops",
        crate::numfmt::Num(*t_s)
    )]
    NoStanceEnd { t_s: f64 },
    #[error("integration failed: {source}")]
    IntegrationFailed {
        t_s: f64,
        #[source]
        source: IntegrateError,
    },
}

impl StanceError {
    /// The failure in a fixed vocabulary (for tables and sweep maps).
    pub fn kind(&self) -> &'static str {
        match self {
            StanceError::Fit(e) => e.kind(),
            StanceError::InvalidInput { .. } => "invalid-input",
            StanceError::StopsBeforeMidStance { .. } | StanceError::EndsBeforeMidStance { .. } => {
                "stops-before-mid-stance"
            }
            StanceError::LegForceNegative { .. } => "leg-force-negative",
            StanceError::SingularPath { .. } => "singular-path",
            StanceError::PathUndefined { .. } => "path-undefined",
            StanceError::LegOverLength { .. } => "leg-over-length",
            StanceError::NoStanceEnd { .. } => "no-stance-end",
            StanceError::IntegrationFailed { source, .. } => integrate_kind(source),
        }
    }

    /// Stance time at which it happened, s (`None` for fit failures and invalid input).
    pub fn t_s(&self) -> Option<f64> {
        match *self {
            StanceError::Fit(_)
            | StanceError::InvalidInput { .. }
            | StanceError::PathUndefined { .. } => None,
            StanceError::StopsBeforeMidStance { t_s, .. }
            | StanceError::EndsBeforeMidStance { t_s, .. }
            | StanceError::LegForceNegative { t_s, .. }
            | StanceError::SingularPath { t_s, .. }
            | StanceError::LegOverLength { t_s, .. }
            | StanceError::NoStanceEnd { t_s }
            | StanceError::IntegrationFailed { t_s, .. } => Some(t_s),
        }
    }
}

/// A stance's integrator failure (its own or its verification's), at the time it stopped.
pub(crate) fn integration_failed(source: IntegrateError) -> StanceError {
    StanceError::IntegrationFailed {
        t_s: integrate_error_time(&source),
        source,
    }
}

/// The kind of an integrator failure: a spent step budget has its own.
pub(crate) fn integrate_kind(e: &IntegrateError) -> &'static str {
    match e {
        IntegrateError::TooManySteps { .. } => "step-budget-exhausted",
        _ => "integration-failed",
    }
}

/// The time at which an integrator error happened.
pub(crate) fn integrate_error_time(e: &IntegrateError) -> f64 {
    match *e {
        IntegrateError::StepTooSmall { t }
        | IntegrateError::TooManySteps { t, .. }
        | IntegrateError::NonFinite { t } => t,
        IntegrateError::BadTolerance { .. } => 0.0,
    }
}
