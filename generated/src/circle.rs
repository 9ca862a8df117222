//! The circular arc (docs/model.md "The paper's families"): tangent to the touch-down velocity,
//! centre on the vertical through the foot, `c = y0 + x0 vx0 / vy0`, `R = (x0 / vy0) V`.
//!
//! The guess starts R just beyond |x0| (x0 < 0 at touch-down): there the tangency residual
//! `x0 / sqrt(R^2 - x0^2) - vy0/vx0` is increasing and concave in R, so Newton climbs to the
//! root from below without overshooting to the mirror root -R (docs/model.md warns of it). From a
//! guess above the root the first step can overshoot past -|x0| and land on -R.

pmb_macros::family! {
    /// Circular arc `y = c - sqrt(R^2 - x^2)`, tangent to the touch-down velocity with its
    /// centre `(0, c)` above the foot; fitted by position and velocity (Newton, root `R > 0`).
    pub Circle {
        path: y = c - sqrt(R^2 - x^2),
        unknowns: c, R,
        fit: position, velocity,
        guess: c = y0, R = -1.01*x0,
        require: R > 0,
    }
}
