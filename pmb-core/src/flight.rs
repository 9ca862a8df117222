//! Ballistic flight between take-off and the next touch-down (docs/model.md "Flight, step and cost
//! of transport", "SLIP and its periodic gait": a non-periodic step flies from its actual
//! take-off state).

use crate::model::{Model, TouchDown};

/// The COM state at take-off, in the stance frame (foot at the origin). SI units.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TakeOff {
    /// Stance time at take-off, s.
    pub t: f64,
    /// Horizontal COM position from the foot, m.
    pub x: f64,
    /// COM height above the foot, m.
    pub y: f64,
    /// Horizontal velocity, m/s.
    pub vx: f64,
    /// Vertical velocity (positive up), m/s.
    pub vy: f64,
}

impl TakeOff {
    /// Whether this take-off mirrors the touch-down (`x = -x0`, `vx = vx0`, `vy = -vy0`, the
    /// symmetric gait of docs/model.md) to `tol` (m and m/s, relative to `1 + |value|`).
    pub fn mirrors(&self, td: &TouchDown, tol: f64) -> bool {
        let close = |a: f64, b: f64| (a - b).abs() <= tol * (1.0 + b.abs());
        close(self.x, -td.x0)
            && close(self.y, td.y0)
            && close(self.vx, td.vx0)
            && close(self.vy, -td.vy0)
    }
}

/// A flight phase and the step it completes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flight {
    /// Flight time `tf`, s.
    pub time_s: f64,
    /// Step length `L` (foot to next foot), m.
    pub step_length_m: f64,
    /// The COM velocity at the next touch-down, m/s.
    pub vx_touchdown: f64,
    /// Vertical COM velocity at the next touch-down (positive up), m/s.
    pub vy_touchdown: f64,
}

/// The flight never brings the COM back down to the touch-down height.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FlightError {
    #[error(
        "infeasible: the flight never comes back down to the touch-down height {height_m:.4} m (take-off at y = {y_m:.4} m, vy = {vy_mps:.4} m/s)"
    )]
    /// The COM does not come back down to `height_m` (it rises, or is already below it).
    NoTouchDown {
        /// The touch-down height to reach, m.
        height_m: f64,
        /// COM height at take-off, m.
        y_m: f64,
        /// Vertical velocity at take-off (positive up), m/s.
        vy_mps: f64,
    },
    #[error("the take-off state is not finite")]
    /// A take-off coordinate is NaN or infinite.
    NonFinite,
    /// The next touch-down's attack angle is not in (0, 90) deg.
    #[error(
        "the next touch-down's attack angle {} deg is not in (0, 90) deg",
        crate::numfmt::Num(theta0_rad.to_degrees())
    )]
    AttackAngle {
        /// The angle given, rad.
        theta0_rad: f64,
    },
}

/// The symmetric (periodic) step: `tf = 2 |vy0| / g`, `L = 2 r0 sin(theta0) + vx0 tf`.
pub fn symmetric(td: &TouchDown, model: &Model) -> Flight {
    let tf = 2.0 * td.vy0.abs() / model.gravity;
    Flight {
        time_s: tf,
        step_length_m: 2.0 * model.leg_length * td.theta0.sin() + td.vx0 * tf,
        vx_touchdown: td.vx0,
        vy_touchdown: td.vy0,
    }
}

/// Flight from the actual take-off state to the next touch-down at the same attack angle
/// (COM height `r0 cos(theta0)`, descending); the step length is measured from the stance
/// foot at the origin to the next foot, `x_to + vx tf + r0 sin(theta0)`.
pub fn from_takeoff(to: &TakeOff, td: &TouchDown, model: &Model) -> Result<Flight, FlightError> {
    from_takeoff_to(to, td.theta0, model)
}

/// [`from_takeoff`] to a next touch-down at attack angle `theta0` (rad), which a policy may
/// change from step to step (docs/model.md "Running many steps").
pub fn from_takeoff_to(to: &TakeOff, theta0: f64, model: &Model) -> Result<Flight, FlightError> {
    if ![to.x, to.y, to.vx, to.vy].iter().all(|v| v.is_finite()) {
        return Err(FlightError::NonFinite);
    }
    if !(theta0 > 0.0 && theta0 < core::f64::consts::FRAC_PI_2) {
        return Err(FlightError::AttackAngle { theta0_rad: theta0 });
    }
    let g = model.gravity;
    let r0 = model.leg_length;
    let height = r0 * theta0.cos();
    // y(t) = y_to + vy t - g t^2 / 2 = height: the later (descending) root.
    let disc = to.vy * to.vy + 2.0 * g * (to.y - height);
    let no = FlightError::NoTouchDown {
        height_m: height,
        y_m: to.y,
        vy_mps: to.vy,
    };
    if disc < 0.0 {
        return Err(no);
    }
    let tf = (to.vy + disc.sqrt()) / g;
    if tf.is_nan() || tf < 0.0 {
        return Err(no);
    }
    Ok(Flight {
        time_s: tf,
        step_length_m: to.x + to.vx * tf + r0 * theta0.sin(),
        vx_touchdown: to.vx,
        vy_touchdown: to.vy - g * tf,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_flight_equals_flight_from_the_mirrored_takeoff() {
        let model = Model::PAPER;
        let td = TouchDown::new(0.3, 3.0, -0.5, &model).unwrap();
        let sym = symmetric(&td, &model);
        assert!((sym.time_s - 1.0 / 9.807).abs() < 1e-15);
        let to = TakeOff {
            t: 0.2,
            x: -td.x0,
            y: td.y0,
            vx: td.vx0,
            vy: -td.vy0,
        };
        assert!(to.mirrors(&td, 1e-12));
        let general = from_takeoff(&to, &td, &model).unwrap();
        assert!((general.time_s - sym.time_s).abs() < 1e-15);
        assert!((general.step_length_m - sym.step_length_m).abs() < 1e-14);
        assert!((general.vy_touchdown - td.vy0).abs() < 1e-14);
    }

    #[test]
    fn general_flight_lands_at_the_touchdown_height() {
        let model = Model::PAPER;
        let td = TouchDown::new(0.3, 3.0, -0.5, &model).unwrap();
        let to = TakeOff {
            t: 0.2,
            x: 0.25,
            y: 0.9, // below the touch-down height 0.9076 m, rising fast enough to get there
            vx: 2.5,
            vy: 0.6,
        };
        let f = from_takeoff(&to, &td, &model).unwrap();
        let h = to.y + to.vy * f.time_s - 0.5 * model.gravity * f.time_s.powi(2);
        assert!((h - model.leg_length * td.theta0.cos()).abs() < 1e-14);
        assert!(f.vy_touchdown < 0.0);
        assert!(!to.mirrors(&td, 1e-6));
        // Taking off below the touch-down height and falling: never comes back up.
        let low = TakeOff {
            y: 0.5,
            vy: -0.1,
            ..to
        };
        assert!(matches!(
            from_takeoff(&low, &td, &model),
            Err(FlightError::NoTouchDown { .. })
        ));
    }
}
