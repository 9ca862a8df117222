//! The biped's physical parameters (docs/model.md "Bodies and frames"): a leaf the touch-down
//! and the family trait read.

/// Physical parameters of the biped (docs/model.md "Bodies and frames"). SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model {
    /// Point mass `m`, kg.
    pub mass: f64,
    /// Free leg length `r0`, m.
    pub leg_length: f64,
    /// SLIP spring stiffness `K`, N/m.
    pub stiffness: f64,
    /// Gravity `g`, m/s^2.
    pub gravity: f64,
}

/// A model parameter that is not a positive finite number.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "model parameter {name} = {} must be a positive finite number ({unit})",
    crate::numfmt::Num(*value)
)]
pub struct ModelError {
    /// The parameter's name (`mass`, `leg_length`, `stiffness`, `gravity`).
    pub name: &'static str,
    /// The value given.
    pub value: f64,
    /// Its unit (`kg`, `m`, `N/m`, `m/s^2`).
    pub unit: &'static str,
}

impl Model {
    /// The equivalent SLIP of the ATRIAS robot (docs/model.md "Bodies and frames").
    pub const PAPER: Model = Model {
        mass: 61.9,
        leg_length: 0.95,
        stiffness: 16_000.0,
        gravity: 9.807,
    };

    /// Weight `m g`, N.
    pub fn weight(&self) -> f64 {
        self.mass * self.gravity
    }

    /// Refuses non-positive or non-finite parameters at the boundary.
    pub fn validate(&self) -> Result<(), ModelError> {
        for (name, value, unit) in [
            ("mass", self.mass, "kg"),
            ("leg_length", self.leg_length, "m"),
            ("stiffness", self.stiffness, "N/m"),
            ("gravity", self.gravity, "m/s^2"),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ModelError { name, value, unit });
            }
        }
        Ok(())
    }
}

impl Default for Model {
    fn default() -> Self {
        Model::PAPER
    }
}
