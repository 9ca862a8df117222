//! The stance in 3D (docs/model.md "The stance in 3D"): an even family's path read as a height
//! over the horizontal distance from the foot, `y = p(rho)`, with the foot placed at an azimuth
//! and a lateral touch-down velocity. The plane is the case `vz0 = 0`, `phi0 = 0`.
//!
//! `touchdown.rs` holds the geometry ([`Lateral`], what a gait asks beyond the planar
//! touch-down; [`SpaceTouchDown`], the touch-down in 3D and the planar frame its family is
//! fitted in) and the errors; `stance.rs` the planner; `periodic.rs` the foot azimuth of
//! straight running on alternating feet; `radial.rs` the same stance solved spectrally in the distance
//! from the foot, the time planner's cross-check.

mod heading;
mod periodic;
pub mod radial;
mod stance;
mod touchdown;

pub use heading::{HEADING_DELTA, HeadingPolicy, HeadingStability, heading_stability};
pub use periodic::{
    PeriodicAzimuth, lateral_takeoff_azimuth, periodic_azimuth, periodic_azimuth_by,
};
pub use stance::{
    PlannedSpaceStance, SpaceMeasured, SpaceReport, SpaceStance, SpaceTakeOff, measure, plan,
};
pub use touchdown::{Lateral, SpaceError, SpaceTouchDown};

#[cfg(test)]
mod tests;
