//! The circular arc (model.md "The paper's families"): tangent to the touch-down velocity,
//! centre on the vertical through the foot, `c = y0 + x0 vx0 / vy0`, `R = (x0 / vy0) V`.

pmb_macros::family! {
    /// Circular arc `y = c - sqrt(R^2 - x^2)`, tangent to the touch-down velocity with its
    /// centre `(0, c)` above the foot; fitted by position and velocity (Newton, root `R > 0`).
    pub Circle {
        path: y = c - sqrt(R^2 - x^2),
        unknowns: c, R,
        fit: position, velocity,
        guess: c = y0 + 2*sqrt(x0^2 + y0^2), R = 2*sqrt(x0^2 + y0^2),
        require: R > 0,
    }
}
