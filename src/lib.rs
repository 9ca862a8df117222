//! pmb: trajectory families compiled from declarations, and the verified gait pipeline.
//! This facade re-exports the core numerics, the `family!` macro and the paper's families,
//! and holds what the `pmb` command and the studies share.

pub mod catalog;
pub mod output;
pub mod paper;
pub mod plot;
pub mod report;
pub mod studies;

pub use pmb_core as core;
pub use pmb_core::*;
pub use pmb_generated as families;
pub use pmb_macros::family;
