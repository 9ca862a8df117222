//! What a program using pmb commonly needs, in one `use pmb::prelude::*;` (the crate docs'
//! quick start and the examples): the model and touch-down, the `Family` trait and the
//! `family!` macro, the gait pipeline, the families by name and their handle, and the sweep.
//!
//! Nothing here is new: each name is re-exported from where it is defined and documented.
//! `Family` is the trait `pmb_core::Family` (a run-time family is `pmb::runtime::Family`, not
//! exported here), and `run` is the gait pipeline's `pmb::gait::run`.

pub use crate::catalog::{Catalog, FamilyName};
pub use crate::family;
pub use crate::studies::family::FamilyRef;
pub use crate::studies::range::{Bracket, Grid};
pub use crate::studies::sweep::{Axis, AxisValues, Over, SweepSpec, Variable, Velocity, run_sweep};
pub use pmb_core::gait::{Gait, GaitError, GaitOptions, Planner, pmb_gait, run};
pub use pmb_core::slip::periodic_attack_angle;
pub use pmb_core::stance::Workspace;
pub use pmb_core::{Family, Model, TouchDown};
