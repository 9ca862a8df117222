//! Macro output against independent references: snapshots, UI errors, derivatives, fits.

mod custom_family;
mod derivatives;
mod fits;
mod fuzz;
mod runtime_messages;
mod snapshots;
mod support;
