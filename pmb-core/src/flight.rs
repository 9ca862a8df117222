//! Ballistic flight between take-off and the next touch-down (docs/model.md "Flight, step and cost
//! of transport", "SLIP and its periodic gait": a non-periodic step flies from its actual
//! take-off state; "Running many steps": over a ground rise, and its apex). The one place the
//! flight's formulas are written: the gait, the runs of many steps and the transitions all fly
//! with [`from_takeoff`] (or its periodic closed form [`symmetric`]).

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

    /// The COM `(x, y)` in flight `t` s after this take-off (same frame): `(x1 + vx1 t,
    /// y1 + vy1 t - g t^2 / 2)`, the parabola whose descending root [`from_takeoff`] solves.
    pub fn position_at(&self, t: f64, model: &Model) -> (f64, f64) {
        (
            self.x + self.vx * t,
            self.y + self.vy * t - 0.5 * model.gravity * t * t,
        )
    }
}

/// The state of a flight at its apex (the vertex of the ballistic parabola). SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Apex {
    /// COM height at the apex above the ground of the preceding take-off, m.
    pub height_m: f64,
    /// Horizontal COM velocity, m/s (constant in flight).
    pub vx_mps: f64,
}

impl Apex {
    /// The vertex of the flight from a take-off: `y1 + vy1^2 / (2 g)`, `vx1`. With `vy1 < 0`
    /// the vertex lies before the take-off on the same parabola (the flight is then the
    /// descending branch only).
    pub fn of_takeoff(to: &TakeOff, model: &Model) -> Apex {
        Apex {
            height_m: to.y + to.vy * to.vy / (2.0 * model.gravity),
            vx_mps: to.vx,
        }
    }

    /// The apex of the flight that ends at a touch-down: `y0 + vy0^2 / (2 g)`, `vx0` (for a
    /// periodic gait, also the apex after its take-off).
    pub fn of_touchdown(td: &TouchDown, model: &Model) -> Apex {
        Apex {
            height_m: td.y0 + td.vy0 * td.vy0 / (2.0 * model.gravity),
            vx_mps: td.vx0,
        }
    }

    /// The vertical speed `sqrt(2 g (H - y))` of the COM at height `y` (same reference as
    /// `H`) on this apex's parabola, rising or falling; `None` for a `y` above the apex (or not
    /// a number).
    pub fn speed_at(&self, y: f64, model: &Model) -> Option<f64> {
        let drop = self.height_m - y;
        if drop.is_nan() || drop < 0.0 {
            return None;
        }
        Some((2.0 * model.gravity * drop).sqrt())
    }

    /// The vertical velocity `vy0 = -sqrt(2 g (H - r0 cos(theta0) - h))` (docs/model.md
    /// "Running many steps") falling from this apex to the touch-down at attack angle `theta0`
    /// on the ground `rise_m` above the ground the apex is measured from (the touch-down
    /// itself is `Apex::touchdown` of `crate::steps`). An apex not above the touch-down height
    /// is [`FlightError::NoTouchDown`].
    pub fn touchdown_vy(
        &self,
        theta0: f64,
        rise_m: f64,
        model: &Model,
    ) -> Result<f64, FlightError> {
        let height = model.leg_length * theta0.cos() + rise_m;
        match self.speed_at(height, model) {
            Some(v) => Ok(-v),
            None => Err(FlightError::NoTouchDown {
                height_m: height,
                y_m: self.height_m,
                vy_mps: 0.0,
            }),
        }
    }
}

/// A flight phase from a take-off to the next touch-down, and the step it completes. SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flight {
    /// Flight time `tf`, s.
    pub time_s: f64,
    /// Step length `L` (foot to next foot), m.
    pub step_length_m: f64,
    /// The COM's horizontal travel in flight, `vx1 tf`, m.
    pub distance_m: f64,
    /// Horizontal COM velocity at the next touch-down (before any push), m/s.
    pub vx_mps: f64,
    /// Vertical COM velocity at the next touch-down (positive up), m/s.
    pub vy_mps: f64,
    /// The flight's apex (above the take-off's ground).
    pub apex: Apex,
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

/// The symmetric (periodic) step in closed form (docs/model.md "Flight, step and cost of
/// transport"): `tf = 2 |vy0| / g`, `L = 2 r0 sin(theta0) + vx0 tf`, landing with the touch-down
/// velocity `(vx0, vy0)`; [`from_takeoff`] from the mirrored take-off `(-x0, y0, vx0, -vy0)`
/// at the same angle on level ground is this flight (the tests hold it).
pub fn symmetric(td: &TouchDown, model: &Model) -> Flight {
    let tf = 2.0 * td.vy0.abs() / model.gravity;
    let distance = td.vx0 * tf;
    Flight {
        time_s: tf,
        step_length_m: 2.0 * model.leg_length * td.theta0.sin() + distance,
        distance_m: distance,
        vx_mps: td.vx0,
        vy_mps: td.vy0,
        apex: Apex::of_touchdown(td, model),
    }
}

/// The flight from the take-off `to` (stance frame of its foot) to the next touch-down at
/// attack angle `theta0` (rad; a policy may change it from step to step) on ground `rise_m`
/// higher than the take-off's ground (docs/model.md "Flight, step and cost of transport",
/// "Running many steps"): the COM descends through `y = r0 cos(theta0) + h` at
/// `tf = (vy1 + sqrt(vy1^2 + 2 g (y1 - r0 cos(theta0) - h))) / g` and arrives with
/// `(vx1, vy1 - g tf)`; the step length is measured from the stance foot at the origin to the
/// next foot, `x1 + vx1 tf + r0 sin(theta0)`. A negative discriminant (the apex is below that
/// height) or `tf < 0` (taking off below it, falling) is [`FlightError::NoTouchDown`].
pub fn from_takeoff(
    to: &TakeOff,
    theta0: f64,
    rise_m: f64,
    model: &Model,
) -> Result<Flight, FlightError> {
    if ![to.x, to.y, to.vx, to.vy, rise_m]
        .iter()
        .all(|v| v.is_finite())
    {
        return Err(FlightError::NonFinite);
    }
    if !(theta0 > 0.0 && theta0 < core::f64::consts::FRAC_PI_2) {
        return Err(FlightError::AttackAngle { theta0_rad: theta0 });
    }
    let g = model.gravity;
    let r0 = model.leg_length;
    let height = r0 * theta0.cos() + rise_m;
    // y(t) = y1 + vy1 t - g t^2 / 2 = height: the later (descending) root.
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
    let distance = to.vx * tf;
    Ok(Flight {
        time_s: tf,
        step_length_m: to.x + distance + r0 * theta0.sin(),
        distance_m: distance,
        vx_mps: to.vx,
        vy_mps: to.vy - g * tf,
        apex: Apex::of_takeoff(to, model),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mechanical energy per unit mass at height `y` with velocity `(vx, vy)`.
    fn energy(y: f64, vx: f64, vy: f64, model: &Model) -> f64 {
        0.5 * (vx * vx + vy * vy) + model.gravity * y
    }

    #[test]
    fn symmetric_flight_equals_flight_from_the_mirrored_takeoff() {
        let model = Model::PAPER;
        let td = TouchDown::new(0.3, 3.0, -0.5, &model).unwrap();
        let sym = symmetric(&td, &model);
        // docs/model.md "Flight, step and cost of transport": tf = 2 |vy0| / g,
        // L = 2 r0 sin(theta0) + vx0 tf.
        let tf = 2.0 * 0.5 / model.gravity;
        assert!((sym.time_s - 1.0 / 9.807).abs() < 1e-15);
        assert!((sym.time_s - tf).abs() < 1e-15);
        let length = 2.0 * model.leg_length * 0.3f64.sin() + 3.0 * tf;
        assert!((sym.step_length_m - length).abs() < 1e-14);
        assert!((sym.distance_m - 3.0 * tf).abs() < 1e-14);
        assert_eq!((sym.vx_mps, sym.vy_mps), (td.vx0, td.vy0));
        let to = TakeOff {
            t: 0.2,
            x: -td.x0,
            y: td.y0,
            vx: td.vx0,
            vy: -td.vy0,
        };
        assert!(to.mirrors(&td, 1e-12));
        // The general flight at the same angle on level ground is the special case.
        let general = from_takeoff(&to, td.theta0, 0.0, &model).unwrap();
        assert!((general.time_s - sym.time_s).abs() < 1e-15);
        assert!((general.step_length_m - sym.step_length_m).abs() < 1e-14);
        assert!((general.distance_m - sym.distance_m).abs() < 1e-14);
        assert_eq!(general.vx_mps, td.vx0);
        assert!((general.vy_mps - td.vy0).abs() < 1e-14);
        assert!((general.apex.height_m - sym.apex.height_m).abs() < 1e-15);
        assert_eq!(general.apex.vx_mps, sym.apex.vx_mps);
        // Energy is conserved from take-off to touch-down.
        let e1 = energy(to.y, to.vx, to.vy, &model);
        let e0 = energy(td.y0, sym.vx_mps, sym.vy_mps, &model);
        assert!((e0 - e1).abs() <= 1e-12 * e1);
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
        let f = from_takeoff(&to, td.theta0, 0.0, &model).unwrap();
        let h = to.y + to.vy * f.time_s - 0.5 * model.gravity * f.time_s.powi(2);
        assert!((h - model.leg_length * td.theta0.cos()).abs() < 1e-14);
        assert!(f.vy_mps < 0.0);
        assert!(!to.mirrors(&td, 1e-6));
        // Taking off below the touch-down height and falling: never comes back up.
        let low = TakeOff {
            y: 0.5,
            vy: -0.1,
            ..to
        };
        assert!(matches!(
            from_takeoff(&low, td.theta0, 0.0, &model),
            Err(FlightError::NoTouchDown { .. })
        ));
    }

    /// The descending root of `y1 + vy1 t - g t^2 / 2 = height` by bisection between the
    /// apex time `vy1 / g` (or 0 when falling) and a time well past the touch-down.
    fn bisected_root(to: &TakeOff, height: f64, g: f64) -> f64 {
        let y = |t: f64| to.y + to.vy * t - 0.5 * g * t * t - height;
        let (mut lo, mut hi) = ((to.vy / g).max(0.0), 10.0);
        assert!(y(lo) >= 0.0 && y(hi) < 0.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if y(mid) >= 0.0 { lo = mid } else { hi = mid }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn raised_and_lowered_ground_against_the_bisected_root() {
        let model = Model::PAPER;
        let (g, r0, theta0) = (model.gravity, model.leg_length, 0.3f64);
        let to = TakeOff {
            t: 0.2,
            x: 0.25,
            y: 0.93,
            vx: 2.8,
            vy: 0.7,
        };
        let e1 = energy(to.y, to.vx, to.vy, &model);
        // The apex is at 0.93 + 0.49 / (2 g) = 0.955 m; the level touch-down at 0.9076 m.
        for rise in [-0.2, -0.05, 0.0, 0.02, 0.04] {
            let height = r0 * theta0.cos() + rise;
            let f = from_takeoff(&to, theta0, rise, &model).unwrap();
            let t = bisected_root(&to, height, g);
            assert!(
                (f.time_s - t).abs() <= 1e-12 * t,
                "rise {rise}: {} vs {t}",
                f.time_s
            );
            assert!((f.vy_mps - (to.vy - g * t)).abs() <= 1e-11, "rise {rise}");
            assert_eq!(f.vx_mps, to.vx);
            assert!((f.distance_m - to.vx * t).abs() <= 1e-11);
            let length = to.x + to.vx * t + r0 * theta0.sin();
            assert!((f.step_length_m - length).abs() <= 1e-11);
            // The vertex of the parabola, evaluated at the apex time vy1 / g.
            let ta = to.vy / g;
            let top = to.y + to.vy * ta - 0.5 * g * ta * ta;
            assert!((f.apex.height_m - top).abs() <= 1e-15);
            assert_eq!(f.apex.vx_mps, to.vx);
            let (xe, ye) = to.position_at(f.time_s, &model);
            assert!((ye - height).abs() <= 1e-12 && (xe - (to.x + f.distance_m)).abs() <= 1e-11);
            let e0 = energy(height, f.vx_mps, f.vy_mps, &model);
            assert!((e0 - e1).abs() <= 1e-12 * e1, "rise {rise}: {e0} vs {e1}");
        }
        // Higher ground lands later than lower ground.
        let up = from_takeoff(&to, theta0, 0.02, &model).unwrap();
        let down = from_takeoff(&to, theta0, -0.05, &model).unwrap();
        assert!(up.time_s < down.time_s);
        // Ground above the apex: never lands there.
        match from_takeoff(&to, theta0, 0.06, &model) {
            Err(FlightError::NoTouchDown { height_m, y_m, .. }) => {
                assert!((height_m - (r0 * theta0.cos() + 0.06)).abs() < 1e-15);
                assert_eq!(y_m, to.y);
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(
            from_takeoff(&to, theta0, f64::NAN, &model),
            Err(FlightError::NonFinite)
        );
        for bad in [0.0, -0.1, core::f64::consts::FRAC_PI_2, f64::NAN] {
            assert!(matches!(
                from_takeoff(&to, bad, 0.0, &model),
                Err(FlightError::AttackAngle { .. })
            ));
        }
    }

    #[test]
    fn falling_from_an_apex_converts_its_height_to_speed() {
        let model = Model::PAPER;
        let (g, r0) = (model.gravity, model.leg_length);
        let apex = Apex {
            height_m: 1.0,
            vx_mps: 3.0,
        };
        for (theta0, rise) in [(0.3f64, 0.0), (0.35, 0.05), (0.3, -0.1)] {
            let vy0 = apex.touchdown_vy(theta0, rise, &model).unwrap();
            let drop = 1.0 - r0 * theta0.cos() - rise;
            // Energy: vy0^2 / 2 = g (H - y0), falling.
            assert!(vy0 < 0.0);
            assert!((0.5 * vy0 * vy0 - g * drop).abs() <= 1e-12 * g * drop);
            // The flight from a take-off at the apex lands with that velocity.
            let to = TakeOff {
                t: 0.0,
                x: 0.0,
                y: 1.0,
                vx: 3.0,
                vy: 0.0,
            };
            let f = from_takeoff(&to, theta0, rise, &model).unwrap();
            assert!((f.vy_mps - vy0).abs() <= 1e-14);
        }
        assert_eq!(apex.speed_at(1.0, &model), Some(0.0));
        assert_eq!(apex.speed_at(1.01, &model), None);
        assert_eq!(apex.speed_at(f64::NAN, &model), None);
        assert!(matches!(
            apex.touchdown_vy(0.3, 0.2, &model),
            Err(FlightError::NoTouchDown { vy_mps, .. }) if vy_mps == 0.0
        ));
    }
}
