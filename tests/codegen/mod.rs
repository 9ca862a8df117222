//! Macro output against independent references: snapshots, UI errors, derivatives, fits.

mod custom_family;
mod derivatives;
mod fits;
mod fuzz;
mod snapshots;
mod support;
