//! What the gait pipeline needs from a planned stance, whichever planner made it: the time
//! planner ([`super::Stance`]), the spectral one ([`super::spectral::SpectralStance`]) and the
//! SLIP's ([`crate::stance::slip::SlipStance`]). `gait::measure` is written once over this trait, and
//! so is everything read off a stance after it is planned (the leg's knee, [`crate::leg`]).

use super::error::StanceError;
use super::series::{Sampling, SeriesRow};
use crate::metrics::{StanceMetrics, StancePoint};
use crate::verify::Verification;

/// A stance planned from one touch-down, ready to be measured.
pub trait PlannedStance {
    /// Why [`PlannedStance::metrics`] can fail (the path planners cannot: their events were
    /// located while planning; SLIP can, when its stance never reaches mid-stance).
    type Error;

    /// Stance time `T`, s.
    fn stance_time_s(&self) -> f64;

    /// The stance's metrics (docs/model.md "Events and metrics").
    fn metrics(&mut self) -> Result<StanceMetrics, Self::Error>;

    /// The COM and leg force at time `t`, clamped to `[0, T]`, as accurate as the plan.
    fn point(&self, t: f64) -> StancePoint;

    /// The planner's own coordinate along the stance at a point, increasing from touch-down to
    /// take-off: time for the time planners, `x` for the spectral one (whose solution is a
    /// function of `x`; `xd > 0` throughout a stance). Extrema are refined in it, where a
    /// point costs least.
    fn coordinate(&self, p: &StancePoint) -> f64 {
        p.t
    }

    /// The point at a value of [`PlannedStance::coordinate`] (clamped to the stance).
    fn point_at_coordinate(&self, c: f64) -> StancePoint {
        self.point(c)
    }

    /// Visits the planner's own points in time order, from touch-down to take-off (the
    /// integrator's step ends, or the spectral solve's nodes): where a quantity read off the
    /// stance is sampled before its extrema are refined with [`PlannedStance::point`].
    fn for_each_node(&self, visit: &mut dyn FnMut(StancePoint));

    /// Rows `t, x, y, xd, yd, F, Fx, Fy, power` at the planner's points or a given spacing.
    fn series(&self, sampling: Sampling) -> Vec<SeriesRow>;

    /// Replays the planned force through the forward dynamics (docs/model.md
    /// "Verification"); `None` where the stance is itself the forward dynamics (SLIP).
    fn verify(&mut self) -> Option<Result<Verification, StanceError>>;

    /// Whether the stance is meant to end at the mirror point `x = -x0` (the identities of a
    /// symmetric stance then apply, `crate::identities`).
    fn ends_at_mirror(&self) -> bool;

    /// The spectral solve's degree (`None` for the time planners).
    fn spectral_degree(&self) -> Option<usize> {
        None
    }
}

/// Why a spectral planner (in x in the plane, in rho in 3D) handed the stance to the time
/// planner.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fallback {
    /// The family's stance does not end at a fixed `x` (for example when the force returns
    /// to zero).
    EndNotFixed,
    /// The inputs or the fitted coefficients are not usable (the time planner says why).
    InvalidInput,
    /// The stance ends before mid-stance (`x = 0` not inside the interval).
    EndsBeforeMidStance,
    /// `p - x p'` is not positive somewhere on the interval.
    SingularPath,
    /// The leg is longer than `r0 (1 + 1e-9)` somewhere.
    LegOverLength,
    /// `u = xd^2 / 2` reaches 0 (the body stops) or the solution is not finite.
    BodyStops,
    /// The leg force falls below the threshold somewhere.
    LegForceNegative,
    /// The coefficients had not decayed at the largest degree.
    Unresolved,
    /// A 3D stance passes too near the foot for the planner in `rho`
    /// (`crate::space::radial::MIN_CLOSEST_RATIO`).
    NearFoot,
}

impl Fallback {
    pub fn as_str(self) -> &'static str {
        match self {
            Fallback::EndNotFixed => "end-not-fixed",
            Fallback::InvalidInput => "invalid-input",
            Fallback::EndsBeforeMidStance => "ends-before-mid-stance",
            Fallback::SingularPath => "singular-path",
            Fallback::LegOverLength => "leg-over-length",
            Fallback::BodyStops => "body-stops",
            Fallback::LegForceNegative => "leg-force-negative",
            Fallback::Unresolved => "unresolved",
            Fallback::NearFoot => "near-foot",
        }
    }
}
