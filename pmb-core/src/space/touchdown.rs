//! The 3D touch-down (docs/model.md "The stance in 3D"): the lateral request, the touch-down in
//! 3D, the planar frame its family is fitted in, and the 3D errors.

use crate::model::{Model, TouchDown};

/// What a 3D gait asks beyond the planar touch-down (`theta0`, `vx0`, `vy0`): the lateral
/// velocity and where the foot is placed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lateral {
    /// Lateral touch-down velocity `vz0`, m/s (`z` to the runner's left).
    pub vz0: f64,
    /// Foot azimuth `phi0`, rad: the foot lies at this angle from `+x` toward `+z`, seen
    /// from the COM, in (-90, 90) deg.
    pub foot_azimuth: f64,
}

/// Why a 3D stance cannot be set up or solved for. `kind()` is one of a fixed vocabulary.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpaceError {
    /// The foot azimuth is not in (-90, 90) deg or a lateral input is not finite.
    #[error("invalid 3D input: {what} = {}", crate::numfmt::Num(*value))]
    InvalidInput {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The COM does not approach the foot at touch-down (`rhod0 >= 0`): the foot is placed
    /// behind or beside the horizontal velocity.
    #[error(
        "infeasible: with the foot at azimuth {} deg the COM moves away from it at touch-down (d rho/dt = {} m/s >= 0): place the foot ahead of the horizontal velocity",
        crate::numfmt::Fixed4(foot_azimuth_rad.to_degrees()),
        crate::numfmt::Fixed4(*rhod0_mps)
    )]
    FootBehind {
        /// The foot azimuth, rad.
        foot_azimuth_rad: f64,
        /// `d rho / dt` at touch-down, m/s.
        rhod0_mps: f64,
    },
    /// The family has no 3D stance: its stance does not end at the mirror point (a path not
    /// even in `x`, which has no reading as `p(rho)`), or it is SLIP (no 3D SLIP is built).
    #[error(
        "family {family} does not plan in 3D: only path families whose stance ends at the mirror point (paths even in x, read as p(rho)) do"
    )]
    NotIn3d {
        /// The family's name.
        family: String,
    },
    /// No foot azimuth gives the periodic alternating gait in the searched range.
    #[error("no periodic foot azimuth: {why}")]
    NoPeriodicAzimuth {
        /// What the search found.
        why: String,
    },
}

impl SpaceError {
    /// The failure in a fixed vocabulary.
    pub fn kind(&self) -> &'static str {
        match self {
            SpaceError::InvalidInput { .. } => "invalid-input",
            SpaceError::FootBehind { .. } => "foot-behind",
            SpaceError::NotIn3d { .. } => "not-in-3d",
            SpaceError::NoPeriodicAzimuth { .. } => "no-periodic-azimuth",
        }
    }
}

/// The touch-down in 3D, foot at the origin (docs/model.md "The stance in 3D"): the COM at
/// `-rho0 (cos phi0, sin phi0)` in `(x, z)`, height `y0 = r0 cos theta0`, velocity
/// `(vx0, vy0, vz0)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpaceTouchDown {
    /// Attack angle from the vertical, rad.
    pub theta0: f64,
    /// Foot azimuth, rad.
    pub phi0: f64,
    /// Horizontal distance from the foot, `r0 sin theta0`, m.
    pub rho0: f64,
    /// COM position relative to the foot, m.
    pub x0: f64,
    /// COM height, m.
    pub y0: f64,
    /// Lateral COM position relative to the foot, m.
    pub z0: f64,
    /// COM velocity, m/s.
    pub vx0: f64,
    /// Vertical COM velocity (`<= 0`), m/s.
    pub vy0: f64,
    /// Lateral COM velocity, m/s.
    pub vz0: f64,
    /// `h = x zd - z xd`, the angular momentum per unit mass about the vertical through the
    /// foot, m^2/s (conserved in stance).
    pub h: f64,
    /// `d rho / dt` at touch-down, m/s (negative: approaching the foot).
    pub rhod0: f64,
}

impl SpaceTouchDown {
    /// The 3D touch-down of a planar one (`theta0`, `vx0`, `vy0`) with `lateral`.
    pub fn new(td: &TouchDown, lateral: &Lateral, model: &Model) -> Result<Self, SpaceError> {
        let phi0 = lateral.foot_azimuth;
        if !(phi0.is_finite() && phi0.abs() < core::f64::consts::FRAC_PI_2) {
            return Err(SpaceError::InvalidInput {
                what: "foot azimuth, deg (must lie in (-90, 90))",
                value: phi0.to_degrees(),
            });
        }
        if !lateral.vz0.is_finite() {
            return Err(SpaceError::InvalidInput {
                what: "vz0, m/s",
                value: lateral.vz0,
            });
        }
        let rho0 = model.leg_length * td.theta0.sin();
        let (c, s) = (phi0.cos(), phi0.sin());
        let (x0, z0) = (-rho0 * c, -rho0 * s);
        let (vx0, vz0) = (td.vx0, lateral.vz0);
        let rhod0 = -(c * vx0 + s * vz0);
        if rhod0.is_nan() || rhod0 >= 0.0 {
            return Err(SpaceError::FootBehind {
                foot_azimuth_rad: phi0,
                rhod0_mps: rhod0,
            });
        }
        Ok(SpaceTouchDown {
            theta0: td.theta0,
            phi0,
            rho0,
            x0,
            y0: model.leg_length * td.theta0.cos(),
            z0,
            vx0,
            vy0: td.vy0,
            vz0,
            h: x0 * vz0 - z0 * vx0,
            rhod0,
        })
    }

    /// The planar touch-down and model the family is fitted at (docs/model.md "The stance in
    /// 3D"): the named conditions at `rho0` are the planar ones at `x0 := -rho0` with
    /// `vx0 := -rhod0`, and the acceleration condition's centrifugal term
    /// `p'(rho0) h^2 / rho0^3` (with `p'(rho0) = vy0 / rhod0` from the velocity condition)
    /// added to the gravity. The plane, `h = 0`, gives back `td` and `model`.
    pub fn fit_frame(&self, model: &Model) -> (TouchDown, Model) {
        let centrifugal = self.vy0 / self.rhod0 * self.h * self.h / self.rho0.powi(3);
        (
            TouchDown {
                theta0: self.theta0,
                x0: -self.rho0,
                y0: self.y0,
                vx0: -self.rhod0,
                vy0: self.vy0,
            },
            Model {
                gravity: model.gravity + centrifugal,
                ..*model
            },
        )
    }

    /// The horizontal touch-down speed `|(vx0, vz0)|`, m/s.
    pub fn horizontal_speed(&self) -> f64 {
        self.vx0.hypot(self.vz0)
    }

    /// The heading `atan2(vz0, vx0)`, rad.
    pub fn heading(&self) -> f64 {
        self.vz0.atan2(self.vx0)
    }
}
