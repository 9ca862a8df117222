//! The take-off quintic (docs/model.md "Asymmetric stance"): three conditions at touch-down and
//! three at a take-off point set by the take-off leg angle, so the stance need not mirror the
//! touch-down.

pmb_macros::family! {
    /// Take-off quintic `y = c5 x^5 + c4 x^4 + c3 x^3 + c2 x^2 + c1 x + c0`: position, velocity
    /// and acceleration (zero leg force) at touch-down and at the take-off point
    /// `x1 = r0 sin(theta1)`, `y1 = r0 cos(theta1)` (`r0 = sqrt(x0^2 + y0^2)`, the leg at
    /// touch-down), with the take-off velocity `(vx1, vy1)`. `theta1` is in rad; the stance
    /// ends at `x1`. `pmb_core::takeoff` finds the `theta1` at which the stance's own dynamics
    /// deliver `vx1`.
    pub TakeoffQuintic {
        path: y = c5*x^5 + c4*x^4 + c3*x^3 + c2*x^2 + c1*x + c0,
        unknowns: c5, c4, c3, c2, c1, c0,
        params: theta1 = 0.3, vx1 = 3.0, vy1 = 0.5,
        fit: position, velocity, acceleration,
             y(sqrt(x0^2 + y0^2)*sin(theta1)) = sqrt(x0^2 + y0^2)*cos(theta1),
             dy(sqrt(x0^2 + y0^2)*sin(theta1)) = vy1/vx1,
             d2y(sqrt(x0^2 + y0^2)*sin(theta1)) = -g/vx1^2,
        end: x = sqrt(x0^2 + y0^2)*sin(theta1),
    }
}
