//! The tuned quartic (docs/model.md "The paper's families"): the acceleration condition makes the
//! leg force start at zero.

pmb_macros::family! {
    /// Tuned quartic `y = a x^4 + b x^2 + c`, fitted by position, velocity and acceleration
    /// (zero leg force at touch-down).
    pub TunedQuartic {
        path: y = a*x^4 + b*x^2 + c,
        unknowns: a, b, c,
        fit: position, velocity, acceleration,
    }
}
