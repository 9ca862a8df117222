//! The stance initial condition (docs/model.md "Touch-down").

use super::body::Model;

/// The touch-down state in the stance frame: foot at the origin, COM at `(x0, y0)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TouchDown {
    /// Attack angle `theta0 > 0` from the vertical, rad.
    pub theta0: f64,
    /// COM position at touch-down, m (`x0 < 0`: behind the foot).
    pub x0: f64,
    /// COM height at touch-down, m (`y0 > 0`).
    pub y0: f64,
    /// COM velocity at touch-down, m/s (`vy0 < 0`: downward).
    pub vx0: f64,
    /// Vertical COM velocity at touch-down, m/s (`<= 0`).
    pub vy0: f64,
}

/// A touch-down that is not physically meaningful.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TouchDownError {
    #[error("attack angle {} deg must lie strictly between 0 and 90 deg", crate::numfmt::Num(*deg))]
    /// An attack angle outside (0, 90) deg, or not finite.
    AttackAngle {
        /// The angle given, deg.
        deg: f64,
    },
    #[error("horizontal touch-down velocity vx0 = {} m/s must be positive and finite", crate::numfmt::Num(*vx0))]
    /// `vx0` not positive and finite.
    HorizontalVelocity {
        /// The value given, m/s.
        vx0: f64,
    },
    #[error("vertical touch-down velocity vy0 = {} m/s must be finite and not upward (<= 0)", crate::numfmt::Num(*vy0))]
    /// `vy0` upward or not finite.
    VerticalVelocity {
        /// The value given, m/s.
        vy0: f64,
    },
    #[error("touch-down speed {} m/s must be positive and finite", crate::numfmt::Num(*speed))]
    /// A speed that is not positive and finite.
    Speed {
        /// The value given, m/s.
        speed: f64,
    },
    #[error("velocity angle {} deg must lie in [0, 90) deg below the horizontal", crate::numfmt::Num(*deg))]
    /// A velocity angle outside [0, 90) deg below the horizontal.
    VelocityAngle {
        /// The angle given, deg.
        deg: f64,
    },
    /// The model is invalid.
    #[error(transparent)]
    Model(#[from] super::body::ModelError),
}

impl TouchDown {
    /// From the attack angle (rad) and Cartesian touch-down velocity (m/s).
    pub fn new(theta0: f64, vx0: f64, vy0: f64, model: &Model) -> Result<Self, TouchDownError> {
        model.validate()?;
        if !(theta0.is_finite() && theta0 > 0.0 && theta0 < std::f64::consts::FRAC_PI_2) {
            return Err(TouchDownError::AttackAngle {
                deg: theta0.to_degrees(),
            });
        }
        if !(vx0.is_finite() && vx0 > 0.0) {
            return Err(TouchDownError::HorizontalVelocity { vx0 });
        }
        if !(vy0.is_finite() && vy0 <= 0.0) {
            return Err(TouchDownError::VerticalVelocity { vy0 });
        }
        let r0 = model.leg_length;
        Ok(TouchDown {
            theta0,
            x0: -r0 * theta0.sin(),
            y0: r0 * theta0.cos(),
            vx0,
            vy0,
        })
    }

    /// From the attack angle, speed `V` and velocity angle `beta0` below the horizontal (rad).
    pub fn from_speed(
        theta0: f64,
        speed: f64,
        beta0: f64,
        model: &Model,
    ) -> Result<Self, TouchDownError> {
        if !(speed.is_finite() && speed > 0.0) {
            return Err(TouchDownError::Speed { speed });
        }
        if !(beta0.is_finite() && (0.0..std::f64::consts::FRAC_PI_2).contains(&beta0)) {
            return Err(TouchDownError::VelocityAngle {
                deg: beta0.to_degrees(),
            });
        }
        Self::new(theta0, speed * beta0.cos(), -speed * beta0.sin(), model)
    }

    /// Touch-down speed `V`, m/s.
    pub fn speed(&self) -> f64 {
        self.vx0.hypot(self.vy0)
    }

    /// Velocity angle below the horizontal `beta0`, rad.
    pub fn beta0(&self) -> f64 {
        (-self.vy0).atan2(self.vx0)
    }

    /// Leg length at touch-down, m.
    pub fn r0(&self) -> f64 {
        self.x0.hypot(self.y0)
    }
}
