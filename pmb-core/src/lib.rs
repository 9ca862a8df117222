//! pmb-core: the numerics generated stance-path families plug into (design.md "Layout").

pub mod handwritten;
pub mod integrate;
pub mod model;

pub use model::{
    Dynamics, DynamicsPartials, Family, FitError, FitKind, Model, PathDerivs, StanceEnd, TouchDown,
    TouchDownError,
};
/// Re-exported so generated code needs only `::pmb_core`.
pub use nalgebra;
