//! The quartic path (docs/model.md "The paper's families").

pmb_macros::family! {
    /// Quartic path `y = a x^4 + b`, fitted by position and velocity at touch-down.
    pub Quartic {
        path: y = a*x^4 + b,
        unknowns: a, b,
        fit: position, velocity,
    }
}
