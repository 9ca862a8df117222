//! The sextic path (docs/model.md "The paper's families").

pmb_macros::family! {
    /// Sextic path `y = a x^6 + b`, fitted by position and velocity at touch-down.
    pub Sextic {
        path: y = a*x^6 + b,
        unknowns: a, b,
        fit: position, velocity,
    }
}
