//! The circular arc (docs/model.md "The paper's families"): tangent to the touch-down velocity,
//! centre on the vertical through the foot, `c = y0 + x0 vx0 / vy0`, `R = (x0 / vy0) V`.
//!
//! The conditions are triangular (velocity holds `R` alone, once; then position holds `c`
//! once), so the macro fits them in closed form: `R = ±sqrt(x0^2 + (x0 vx0 / vy0)^2)`, the
//! root nearest the guess that passes `require: R > 0` taken (docs/model.md "Boundary
//! conditions that fit a path's coefficients at touch-down"). The guess also starts the
//! damped Newton fallback: it starts R just beyond |x0| (x0 < 0 at touch-down), where the
//! tangency residual `x0 / sqrt(R^2 - x0^2) - vy0/vx0` is increasing and concave in R, so
//! Newton climbs to the root from below without overshooting to the mirror root -R
//! (docs/model.md warns of it). From a guess above the root the first step can overshoot
//! past -|x0| and land on -R.

pmb_macros::family! {
    /// Circular arc `y = c - sqrt(R^2 - x^2)`, tangent to the touch-down velocity with its
    /// centre `(0, c)` above the foot; fitted by position and velocity (closed form, root `R > 0`).
    pub Circle {
        path: y = c - sqrt(R^2 - x^2),
        unknowns: c, R,
        fit: position, velocity,
        guess: c = y0, R = -1.01*x0,
        require: R > 0,
    }
}
