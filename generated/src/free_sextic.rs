//! The free sextic (docs/model.md "The paper's families"): `a` is a free design parameter, the
//! rest is fitted like the tuned quartic.

pmb_macros::family! {
    /// Free sextic `y = a x^6 + b x^4 + c x^2 + d` with the design parameter `a` (default 0)
    /// and `b, c, d` fitted by position, velocity and acceleration (zero leg force at
    /// touch-down for every `a`).
    pub FreeSextic {
        path: y = a*x^6 + b*x^4 + c*x^2 + d,
        unknowns: b, c, d,
        params: a = 0.0,
        fit: position, velocity, acceleration,
    }
}
