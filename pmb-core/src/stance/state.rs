//! The time planner's state: its layout, its events by index, and what the metrics keep of
//! it at each step end (a leaf every stance file may read).

use nalgebra::SVector;

/// The stance events by index (the order decides ties: the end of stance first).
pub(crate) const EV_END: usize = 0;
pub(crate) const EV_STOPS: usize = 1;
pub(crate) const EV_SINGULAR: usize = 2;
pub(crate) const EV_FORCE_NEGATIVE: usize = 3;
pub(crate) const EV_OVER_LENGTH: usize = 4;
pub(crate) const EV_MID_STANCE: usize = 5;

/// Width of the stance state `[x, xd, W, Ws, Jy, Jx, Ix]` (`Ix = ∫x dt`, for the angular
/// momentum identity of an asymmetric stance, docs/model.md "Asymmetric stance").
pub const STATE: usize = 7;
/// The stance state.
pub type State = SVector<f64, STATE>;

pub(crate) const IX: usize = 0;
pub(crate) const IXD: usize = 1;
pub(crate) const IW: usize = 2;
pub(crate) const IWS: usize = 3;
pub(crate) const IJY: usize = 4;
pub(crate) const IJX: usize = 5;
pub(crate) const IXT: usize = 6;

/// What the PMB metrics read at one step end, all from the state there (one
/// `dynamics_partials`): the force and its first two time derivatives, the leg power and its
/// time derivative, and the friction ratio `|x| / y`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct EndSample {
    pub(super) t: f64,
    pub(super) force: f64,
    /// `dF/dt`, N/s.
    pub(super) rate: f64,
    /// `d2F/dt2`, N/s^2.
    pub(super) accel: f64,
    /// `F rd`, W.
    pub(super) power: f64,
    /// `d(F rd)/dt`, W/s (with `rdd = r thetad^2 + F/m - g cos(theta)`).
    pub(super) power_rate: f64,
    pub(super) friction: f64,
}
