//! The quadratic path (docs/model.md "The paper's families").

pmb_macros::family! {
    /// Quadratic path `y = a x^2 + b`, fitted by position and velocity at touch-down.
    pub Quadratic {
        path: y = a*x^2 + b,
        unknowns: a, b,
        fit: position, velocity,
    }
}
