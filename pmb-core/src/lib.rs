#![warn(missing_docs)]
//! pmb-core: the numerics generated stance-path families plug into (docs/design.md "Layout").

pub mod cheb;
pub mod flight;
// Docs of gait.rs and stance/ are filled after the stance/gait rework in flight there lands
// (issue 14 item 4); every other module is held to `missing_docs`.
#[allow(missing_docs)]
pub mod gait;
pub mod handwritten;
pub mod integrate;
pub mod metrics;
pub mod model;
pub mod numfmt;
pub mod optimize;
pub mod slip;
#[allow(missing_docs)]
pub mod stance;
#[cfg(test)]
pub(crate) mod test_support;
pub mod verify;

pub use gait::{Gait, GaitError, GaitOptions, Measured, Planner};
pub use model::{
    Dynamics, DynamicsPartials, Family, FitError, FitKind, Model, PathDerivs, StanceEnd, TouchDown,
    TouchDownError,
};
/// Re-exported so generated code needs only `::pmb_core`.
pub use nalgebra;
pub use stance::Workspace;
pub use stance::spectral::Fallback;
