#![warn(missing_docs)]
//! pmb-core: the numerics generated stance-path families plug into (docs/design.md "Layout").
//!
//! Layers, each module using only those of the layers before it (a unit test, `layers.rs`,
//! reads the sources and holds this; the facade's test `layers` holds that no source file of
//! any crate is in an import circle):
//!
//! 1. `numfmt`, `cheb`, `optimize` (roots and minima of scalar functions): no other module;
//!    `cheb::roots` (roots and maxima of a function on a grid's points) over `optimize`;
//! 2. `model` (touch-down, families, fits);
//! 3. `integrate` (its own layers inside: controller and stepper, the methods, dense output
//!    and events, the driver), `flight`;
//! 4. `metrics`: the analysis of a solution (roots, extrema, humps, work), `verify` (the
//!    forward-dynamics replay of a plan, given as a function of time: it knows no planner),
//!    and `terrain` (the ground by the foot's position and a flight's touch-down on it, over
//!    `flight`);
//! 5. the time planner `stance` (with its `analysis`, and `PlannedStance`: what the gait needs
//!    from any planned stance);
//! 6. `stance::slip` (the SLIP planner), and `leg` (a two-segment leg's knee read off any planned stance);
//! 7. the spectral planner `stance::spectral` (it hands over to the time planner; both are
//!    replayed by `verify`);
//! 7. `space`: the stance in 3D (an even family's path read as `p(rho)`, its planner, its
//!    replay and the periodic foot azimuth), over `stance`;
//! 8. `gait`, then `handwritten` (the independent references, which use everything),
//!    `steps` (many steps and the apex return map, over `gait`) and `takeoff` (the take-off
//!    angle of an asymmetric stance by shooting, over `gait`);
//! 9. `transition`: the deadbeat policy and transitions between periodic gaits, over `steps`
//!    and `takeoff`.

pub mod cheb;
pub mod flight;
// Docs of gait.rs and stance/ are filled after the stance/gait rework in flight there lands
// (issue 14 item 4); every other module is held to `missing_docs`.
#[allow(missing_docs)]
pub mod gait;
pub mod handwritten;
pub mod identities;
pub mod integrate;
#[cfg(test)]
mod layers;
pub mod leg;
pub mod metrics;
pub mod model;
pub mod numfmt;
pub mod optimize;
/// The SLIP planner, at the crate root as well as in `stance` (its public path since the start).
pub use stance::slip;
pub mod space;
#[allow(missing_docs)]
pub mod stance;
pub mod steps;
pub mod takeoff;
pub mod terrain;
#[cfg(test)]
pub(crate) mod test_support;
pub mod transition;
pub mod verify;

pub use gait::{Gait, GaitError, GaitOptions, Planner};
pub use model::{
    Dynamics, DynamicsPartials, Family, FitError, FitKind, Model, PathDerivs, StanceEnd, TouchDown,
    TouchDownError,
};
/// Re-exported so generated code needs only `::pmb_core`.
pub use nalgebra;
pub use stance::Workspace;
pub use stance::spectral::Fallback;
