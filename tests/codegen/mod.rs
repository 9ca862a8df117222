//! Macro output against independent references: snapshots, UI errors, derivatives, fits.

mod custom_family;
mod derivatives;
mod fits;
mod snapshots;
mod support;
mod ui;
