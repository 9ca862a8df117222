//! Macro output against independent references: snapshots, UI errors, derivatives, fits.
