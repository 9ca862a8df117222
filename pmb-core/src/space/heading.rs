//! Heading stability of straight running on alternating feet (docs/model.md "The stance in 3D",
//! "Running in 3D: heading policies"): the step composed with the mirror `z -> -z` maps the
//! touch-down heading `alpha = atan2(vz, vx)` to the next one, at fixed horizontal speed and
//! `vy` (symmetric stances keep both, so the folded map's other multipliers are 1), and its
//! derivative at the periodic gait is the heading multiplier.

use super::periodic::solve_azimuth;
use super::touchdown::SpaceError;

/// How a policy places each foot (docs/model.md "The stance in 3D").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeadingPolicy {
    /// The periodic gait's foot azimuth, mirrored each step, fixed in the world frame.
    World,
    /// The periodic foot azimuth relative to the current heading, mirrored each step.
    Heading,
    /// The foot azimuth solved each step so that the take-off lateral velocity is the
    /// periodic gait's `-vz*`.
    LateralDeadbeat,
}

impl HeadingPolicy {
    /// The command-line name.
    pub fn as_str(self) -> &'static str {
        match self {
            HeadingPolicy::World => "world",
            HeadingPolicy::Heading => "heading",
            HeadingPolicy::LateralDeadbeat => "lateral-deadbeat",
        }
    }

    /// The policy of a command-line name.
    pub fn parse(name: &str) -> Option<Self> {
        [
            HeadingPolicy::World,
            HeadingPolicy::Heading,
            HeadingPolicy::LateralDeadbeat,
        ]
        .into_iter()
        .find(|p| p.as_str() == name)
    }
}

/// The heading multiplier of a policy at the periodic alternating gait.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadingStability {
    /// The policy.
    pub policy: HeadingPolicy,
    /// The periodic gait's touch-down heading `atan2(vz*, vx*)`, rad.
    pub heading: f64,
    /// Its foot azimuth, rad.
    pub foot_azimuth: f64,
    /// `d alpha' / d alpha` of the folded map: Richardson's extrapolation of the central
    /// differences at `delta` and `delta / 2`.
    pub multiplier: f64,
    /// The change from the `delta / 2` difference to the extrapolation (an error estimate).
    pub multiplier_error: f64,
    /// The difference step, rad.
    pub delta: f64,
    /// `alpha'(alpha*) - alpha*`, rad (0 at an exact periodic gait).
    pub fixed_point_residual: f64,
    /// Stances planned.
    pub stances: usize,
}

/// The difference step of the heading multiplier, rad: the map is known to about `rtol`, so
/// the central difference's rounding is `rtol / delta` and its truncation, after Richardson's
/// extrapolation, `delta^4`.
pub const HEADING_DELTA: f64 = 1e-3;

/// The heading multiplier of `policy` at the periodic alternating gait that touches down with
/// horizontal velocity `(vx, vz)` (`vz != 0`). `step(vx, vz, phi0)` plans one stance with the
/// foot at `phi0` and returns its take-off horizontal velocity `(vx1, vz1)`; everything else
/// (the attack angle, `vy`, the family) is the caller's and fixed.
pub fn heading_stability<E: core::fmt::Display>(
    policy: HeadingPolicy,
    vx: f64,
    vz: f64,
    mut step: impl FnMut(f64, f64, f64) -> Result<(f64, f64), E>,
) -> Result<HeadingStability, SpaceError> {
    let stances = core::cell::Cell::new(0usize);
    let mut run = |vx: f64, vz: f64, phi: f64| {
        stances.set(stances.get() + 1);
        step(vx, vz, phi).map_err(|e| e.to_string())
    };
    let failed = |alpha: f64, why: String| SpaceError::NoPeriodicAzimuth {
        why: format!(
            "the {} policy's step at heading {} deg: {why}",
            policy.as_str(),
            crate::numfmt::Num(alpha.to_degrees())
        ),
    };
    let (phi_star, _) = solve_azimuth(vz, -vz, |phi| run(vx, vz, phi).map(|(_, vz1)| vz1))?;
    let alpha_star = vz.atan2(vx);
    let speed = vx.hypot(vz);
    let mut fold = |alpha: f64| -> Result<f64, SpaceError> {
        let (vxa, vza) = (speed * alpha.cos(), speed * alpha.sin());
        let phi = match policy {
            HeadingPolicy::World => phi_star,
            HeadingPolicy::Heading => phi_star + (alpha - alpha_star),
            HeadingPolicy::LateralDeadbeat => {
                solve_azimuth(vza, -vz, |phi| run(vxa, vza, phi).map(|(_, vz1)| vz1))?.0
            }
        };
        let (vx1, vz1) = run(vxa, vza, phi).map_err(|why| failed(alpha, why))?;
        // The mirror z -> -z folds the next (other-footed) touch-down onto this one's side.
        Ok(-vz1.atan2(vx1))
    };
    let residual = fold(alpha_star)? - alpha_star;
    let mut difference = |d: f64| -> Result<f64, SpaceError> {
        Ok((fold(alpha_star + d)? - fold(alpha_star - d)?) / (2.0 * d))
    };
    let coarse = difference(HEADING_DELTA)?;
    let fine = difference(HEADING_DELTA / 2.0)?;
    let multiplier = (4.0 * fine - coarse) / 3.0;
    Ok(HeadingStability {
        policy,
        heading: alpha_star,
        foot_azimuth: phi_star,
        multiplier,
        multiplier_error: (multiplier - fine).abs(),
        delta: HEADING_DELTA,
        fixed_point_residual: residual,
        stances: stances.get(),
    })
}
