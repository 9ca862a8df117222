//! Bodies, touch-down states and the family trait that generated code implements.
//! Science: docs/model.md "Bodies and frames", "Touch-down", "Planning a PMB stance along a path".

mod body;
mod family;
pub mod fit;
mod touchdown;

pub use body::{Model, ModelError};
pub use family::{Dynamics, DynamicsPartials, Family, FitKind, FittedPath, PathDerivs, StanceEnd};
pub use fit::FitError;
pub use touchdown::{TouchDown, TouchDownError};
