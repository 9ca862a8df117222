//! Command-line arguments shared by every command that integrates (the README's contract).

use crate::studies::family::FamilyRef;
use clap::Args;
use pmb_core::gait::Planner;
use pmb_core::leg::{Leg, LegError};
use pmb_core::numfmt::Num;
use pmb_core::{Model, TouchDown};

use super::error::UsageError;
use crate::output::Format;

/// The paper's reference touch-down velocity (docs/model.md "Touch-down"), m/s.
pub const DEFAULT_VX: f64 = 3.0;
pub const DEFAULT_VY: f64 = -0.5;

/// Parses a finite number; NaN and infinities are refused at the boundary.
pub fn finite(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("`{s}` is not a finite number"))
    }
}

/// Parses a step frequency limit: a positive finite number of Hz.
pub fn step_frequency(s: &str) -> Result<f64, String> {
    let v = finite(s)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(format!(
            "`{s}`: a step frequency limit must be a positive number of Hz"
        ))
    }
}

/// Where the attack angle came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Theta0Source {
    SlipPeriodic,
    Given,
    /// A decision variable of `pmb optimize --vary theta0-deg=LO:HI`.
    Optimized,
}

impl Theta0Source {
    pub fn as_str(self) -> &'static str {
        match self {
            Theta0Source::SlipPeriodic => "slip-periodic",
            Theta0Source::Given => "given",
            Theta0Source::Optimized => "optimized",
        }
    }
}

/// The touch-down: attack angle and velocity, either Cartesian or speed + angle.
#[derive(Args, Clone, Debug, Default)]
pub struct TouchDownArgs {
    /// Attack angle from the vertical, deg (default: the SLIP periodic angle for the velocity).
    #[arg(long, value_name = "D", value_parser = finite, allow_hyphen_values = true)]
    pub theta0_deg: Option<f64>,
    /// Touch-down speed, m/s (with --beta0-deg; default 3.0414).
    #[arg(long, value_name = "V", value_parser = finite, allow_hyphen_values = true)]
    pub speed: Option<f64>,
    /// Velocity angle below the horizontal, deg (with --speed; default 9.4623).
    #[arg(long, value_name = "B", value_parser = finite, allow_hyphen_values = true)]
    pub beta0_deg: Option<f64>,
    /// Horizontal touch-down velocity, m/s (with --vy; default 3).
    #[arg(long, value_name = "VX", value_parser = finite, allow_hyphen_values = true)]
    pub vx: Option<f64>,
    /// Vertical touch-down velocity, m/s, negative = downward (with --vx; default -0.5).
    #[arg(long, value_name = "VY", value_parser = finite, allow_hyphen_values = true)]
    pub vy: Option<f64>,
}

impl TouchDownArgs {
    /// The touch-down velocity `(vx0, vy0)` in m/s, refusing a mix of the two forms.
    pub fn velocity(&self) -> Result<(f64, f64), UsageError> {
        let cartesian = self.vx.is_some() || self.vy.is_some();
        let polar = self.speed.is_some() || self.beta0_deg.is_some();
        if cartesian && polar {
            return Err(UsageError(
                "give the touch-down velocity either as --vx/--vy or as --speed/--beta0-deg, not both"
                    .into(),
            ));
        }
        if polar {
            let (speed, beta0_deg) = self.polar()?;
            let beta0 = beta0_deg.to_radians();
            return Ok((speed * beta0.cos(), -speed * beta0.sin()));
        }
        self.cartesian()
    }

    /// `--speed` and `--beta0-deg` (m/s, deg) with their defaults, validated.
    pub fn polar(&self) -> Result<(f64, f64), UsageError> {
        let speed = self.speed.unwrap_or(DEFAULT_VX.hypot(DEFAULT_VY));
        let beta0_deg = self
            .beta0_deg
            .unwrap_or((-DEFAULT_VY).atan2(DEFAULT_VX).to_degrees());
        if speed <= 0.0 {
            return Err(UsageError(format!(
                "--speed must be a positive number of m/s, got {}",
                Num(speed)
            )));
        }
        if !(0.0..90.0).contains(&beta0_deg) {
            return Err(UsageError(format!(
                "--beta0-deg must lie in [0, 90) deg below the horizontal, got {}",
                Num(beta0_deg)
            )));
        }
        Ok((speed, beta0_deg))
    }

    /// `--vx` and `--vy` (m/s) with their defaults, validated.
    pub fn cartesian(&self) -> Result<(f64, f64), UsageError> {
        let vx = self.vx.unwrap_or(DEFAULT_VX);
        let vy = self.vy.unwrap_or(DEFAULT_VY);
        if vx <= 0.0 {
            return Err(UsageError(format!(
                "--vx must be a positive number of m/s (forward running), got {}",
                Num(vx)
            )));
        }
        if vy > 0.0 {
            return Err(UsageError(format!(
                "--vy must be <= 0 m/s (touch-down moves down or level), got {}",
                Num(vy)
            )));
        }
        Ok((vx, vy))
    }

    /// The given attack angle in rad, validated; `None` means "use the SLIP periodic angle".
    pub fn theta0(&self) -> Result<Option<f64>, UsageError> {
        match self.theta0_deg {
            None => Ok(None),
            Some(d) if d > 0.0 && d < 90.0 => Ok(Some(d.to_radians())),
            Some(d) => Err(UsageError(format!(
                "--theta0-deg must lie strictly between 0 and 90 deg, got {}",
                Num(d)
            ))),
        }
    }
}

/// The biped's physical parameters (defaults: docs/model.md's ATRIAS-equivalent SLIP).
#[derive(Args, Clone, Debug, Default)]
pub struct ModelArgs {
    /// Body mass, kg (default 61.9).
    #[arg(long, value_name = "KG", value_parser = finite, allow_hyphen_values = true)]
    pub mass: Option<f64>,
    /// Free leg length r0, m (default 0.95).
    #[arg(long, value_name = "M", value_parser = finite, allow_hyphen_values = true)]
    pub leg_length: Option<f64>,
    /// SLIP leg stiffness, N/m (default 16000).
    #[arg(long, value_name = "N_PER_M", value_parser = finite, allow_hyphen_values = true)]
    pub stiffness: Option<f64>,
    /// Gravity, m/s^2 (default 9.807).
    #[arg(long, value_name = "MPS2", value_parser = finite, allow_hyphen_values = true)]
    pub gravity: Option<f64>,
}

impl ModelArgs {
    pub fn model(&self) -> Result<Model, UsageError> {
        let p = Model::PAPER;
        let model = Model {
            mass: self.mass.unwrap_or(p.mass),
            leg_length: self.leg_length.unwrap_or(p.leg_length),
            stiffness: self.stiffness.unwrap_or(p.stiffness),
            gravity: self.gravity.unwrap_or(p.gravity),
        };
        model.validate().map_err(|e| {
            let flag = match e.name {
                "leg_length" => "leg-length",
                other => other,
            };
            UsageError(format!(
                "--{flag} must be a positive number of {}, got {}",
                e.unit,
                Num(e.value)
            ))
        })?;
        Ok(model)
    }
}

/// The robot's leg: two segments and a gear (docs/model.md "A robot's leg and its limits").
#[derive(Args, Clone, Debug, Default)]
pub struct LegArgs {
    /// Thigh (hip to knee) length, m (default 0.5).
    #[arg(long, value_name = "M", value_parser = finite, allow_hyphen_values = true)]
    pub thigh: Option<f64>,
    /// Shank (knee to foot) length, m (default 0.5).
    #[arg(long, value_name = "M", value_parser = finite, allow_hyphen_values = true)]
    pub shank: Option<f64>,
    /// Gear ratio between the knee and its motor: motor torque = knee torque / N, motor speed
    /// = N x knee speed (default 1, a direct drive).
    #[arg(long, value_name = "N", value_parser = finite, allow_hyphen_values = true)]
    pub gear: Option<f64>,
}

impl LegArgs {
    /// The leg, defaults filled in and refused unless every number is positive.
    pub fn leg(&self) -> Result<Leg, UsageError> {
        let d = Leg::DEFAULT;
        Leg::new(
            self.thigh.unwrap_or(d.thigh_m),
            self.shank.unwrap_or(d.shank_m),
            self.gear.unwrap_or(d.gear),
        )
        .map_err(|e| match e {
            LegError::Invalid { what, value } => UsageError(format!(
                "--{what} must be a positive number{}, got {}",
                if what == "gear" { "" } else { " of m" },
                Num(value)
            )),
            other => UsageError(other.to_string()),
        })
    }

    /// Whether a segment was given: then the leg is a limit the stance must meet (exit 1 when
    /// it cannot), else the default leg is reported where it can carry the stance.
    pub fn given(&self) -> bool {
        self.thigh.is_some() || self.shank.is_some()
    }

    /// Whether any leg flag was given (the gear too).
    pub fn any(&self) -> bool {
        self.given() || self.gear.is_some()
    }
}

/// Integration tolerance (relative and absolute), default 1e-10.
#[derive(Args, Clone, Debug)]
pub struct TolArgs {
    /// Relative (and absolute) integration tolerance (default 1e-10).
    #[arg(long, value_name = "R", default_value_t = 1e-10, hide_default_value = true, value_parser = finite, allow_hyphen_values = true)]
    pub rtol: f64,
    /// Stance planner for path families: `spectral` (in x, the default) or `time` (DOP853
    /// with events); SLIP is always planned in time.
    #[arg(long, value_name = "METHOD", value_parser = parse_planner)]
    pub method: Option<Planner>,
}

pub fn parse_planner(s: &str) -> Result<Planner, String> {
    Planner::parse(s).ok_or_else(|| format!("unknown method `{s}` (known: spectral, time)"))
}

impl TolArgs {
    /// The planner asked for (default spectral), refused for SLIP when spectral is asked.
    pub fn planner_for(&self, family: &FamilyRef) -> Result<Planner, UsageError> {
        family
            .kind()
            .planner(self.method)
            .map_err(|why| UsageError(why.into()))
    }

    pub fn rtol(&self) -> Result<f64, UsageError> {
        if self.rtol >= 1e-14 && self.rtol <= 1e-2 {
            Ok(self.rtol)
        } else {
            Err(UsageError(format!(
                "--rtol must lie in [1e-14, 1e-2], got {}",
                Num(self.rtol)
            )))
        }
    }
}

/// `--format svg|png`: the file format of the figures a command writes into `--out DIR`
/// (README "Command line"), flattened into every such command.
#[derive(Args, Clone, Copy, Debug, Default)]
pub struct FormatArgs {
    /// The figures' file format: svg (the default) or png (the SVG rendered at 2 pixels per
    /// SVG pixel, its text in a system font), NAME.png instead of NAME.svg.
    #[arg(
        long,
        value_name = "FORMAT",
        value_parser = parse_format,
        default_value = "svg",
        hide_default_value = true,
        requires = "out"
    )]
    pub format: Format,
}

pub fn parse_format(s: &str) -> Result<Format, String> {
    Format::parse(s).ok_or_else(|| format!("unknown figure format `{s}` (known: svg, png)"))
}

impl FormatArgs {
    /// The format asked for, checked before any work: PNG figures need a system font that
    /// draws their labels, found now (and kept for the writes), so that a long computation
    /// never ends in figures that cannot be drawn.
    pub fn checked(&self) -> Result<Format, UsageError> {
        #[cfg(feature = "png")]
        if self.format == Format::Png {
            crate::plot::Fonts::system().map_err(|e| UsageError(format!("--format png: {e}")))?;
        }
        #[cfg(not(feature = "png"))]
        if self.format == Format::Png {
            return Err(UsageError(
                "--format png: this pmb was built without PNG figures (the feature `png`: cargo install --features png, or cargo run --features png)".into(),
            ));
        }
        Ok(self.format)
    }
}

/// Parses `NAME=VALUE` into the family's parameter vector (defaults for the rest).
pub fn family_params(
    family: &str,
    names: &[&str],
    defaults: &[f64],
    given: &[String],
) -> Result<Vec<f64>, UsageError> {
    let mut values = defaults.to_vec();
    let mut seen: Vec<usize> = Vec::new();
    for item in given {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| UsageError(format!("--param takes NAME=VALUE, got `{item}`")))?;
        let name = name.trim();
        let Some(i) = names.iter().position(|n| *n == name) else {
            return Err(UsageError(if names.is_empty() {
                format!("--param {name}: family {family} has no free parameters")
            } else {
                format!(
                    "--param {name}: family {family} has no parameter `{name}` (it has: {})",
                    names.join(", ")
                )
            }));
        };
        if seen.contains(&i) {
            return Err(UsageError(format!("--param {name}: given twice")));
        }
        seen.push(i);
        values[i] = finite(value).map_err(|e| UsageError(format!("--param {name}: {e}")))?;
    }
    Ok(values)
}

/// Builds the touch-down once the attack angle is known.
pub fn touchdown(theta0: f64, vx: f64, vy: f64, model: &Model) -> Result<TouchDown, UsageError> {
    TouchDown::new(theta0, vx, vy, model).map_err(|e| UsageError(e.to_string()))
}

/// A 3D stance (docs/model.md "The stance in 3D"): the lateral touch-down velocity and where the
/// foot is placed, or the foot azimuth of straight running on alternating feet solved.
#[derive(Args, Clone, Debug, Default)]
pub struct SpaceArgs {
    /// Lateral touch-down velocity, m/s (z to the runner's left): plans the stance in 3D, with
    /// the family's path read as a height over the distance from the foot (default 0).
    #[arg(long, value_name = "V", value_parser = finite, allow_hyphen_values = true)]
    pub vz: Option<f64>,
    /// Foot azimuth, deg: the foot placed at this angle from straight ahead toward the left
    /// (+z), seen from the COM, in (-90, 90) (default 0).
    #[arg(long, value_name = "DEG", value_parser = finite, allow_hyphen_values = true)]
    pub foot_azimuth_deg: Option<f64>,
    /// Solve the foot azimuth of straight running on alternating feet: the stance that takes
    /// off with (vx0, -vy0, -vz), the next foot on the other side (needs --vz, not 0).
    #[arg(long, conflicts_with = "foot_azimuth_deg")]
    pub periodic_3d: bool,
}

/// What [`SpaceArgs`] ask: `None` for the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpaceAsked {
    /// `vz0`, m/s.
    pub vz0: f64,
    /// The foot azimuth, rad; `None` when it is to be solved (`--periodic-3d`).
    pub foot_azimuth: Option<f64>,
}

impl SpaceArgs {
    /// The 3D request, checked: `None` when no 3D flag is given.
    pub fn asked(&self, family: &FamilyRef) -> Result<Option<SpaceAsked>, UsageError> {
        if self.vz.is_none() && self.foot_azimuth_deg.is_none() && !self.periodic_3d {
            return Ok(None);
        }
        if !family.plans_in_3d() {
            return Err(UsageError(format!(
                "--vz/--foot-azimuth-deg/--periodic-3d: family {} does not plan in 3D (only path families whose stance ends at the mirror point, paths even in x, do; there is no 3D SLIP)",
                family.as_str()
            )));
        }
        let vz0 = self.vz.unwrap_or(0.0);
        if self.periodic_3d {
            if vz0 == 0.0 {
                return Err(UsageError(
                    "--periodic-3d needs a lateral velocity --vz other than 0 (at --vz 0 the periodic gait is the planar one, foot azimuth 0)".into(),
                ));
            }
            return Ok(Some(SpaceAsked {
                vz0,
                foot_azimuth: None,
            }));
        }
        let deg = self.foot_azimuth_deg.unwrap_or(0.0);
        if !(deg > -90.0 && deg < 90.0) {
            return Err(UsageError(format!(
                "--foot-azimuth-deg must lie in (-90, 90) deg, got {}",
                Num(deg)
            )));
        }
        Ok(Some(SpaceAsked {
            vz0,
            foot_azimuth: Some(deg.to_radians()),
        }))
    }
}
