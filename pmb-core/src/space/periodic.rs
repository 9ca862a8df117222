//! Straight running on alternating feet (docs/model.md "The stance in 3D"): the foot azimuth
//! `phi0` at which a stance touching down with `(vx, vy, vz)` takes off with `(vx, -vy, -vz)`,
//! so that the next stance, on the other foot, is its mirror image.
//!
//! The search runs over `phi0` with the sign of `vz0`: a scan of the open quarter-turn in
//! [`SCAN_STEPS`] steps for the first sign change of `vz1 + vz0` between two planned stances,
//! then Brent's method to [`AZIMUTH_XTOL`]. Near 90 deg the stance degenerates (zero stance
//! time), and where a stance cannot be planned the scan steps over it.

use super::stance::measure;
use super::touchdown::{Lateral, SpaceError, SpaceTouchDown};
use crate::model::{FitError, FittedPath, Model, TouchDown};
use crate::optimize::try_brent_root;
use crate::stance::{StanceError, StanceOptions, Workspace};

/// Steps of the scan over `(0, 90)` deg.
pub const SCAN_STEPS: usize = 36;
/// The azimuth's tolerance, rad.
pub const AZIMUTH_XTOL: f64 = 1e-14;

/// The periodic foot azimuth and how well it closes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodicAzimuth {
    /// `phi0`, rad.
    pub foot_azimuth: f64,
    /// `vz1 + vz0` there, m/s (0 at the exact azimuth).
    pub residual_mps: f64,
    /// Stances planned by the search.
    pub stances: usize,
}

/// The foot azimuth of the periodic alternating gait at this planar touch-down and lateral
/// velocity `vz0`, for the family fitted by `fit` (at [`SpaceTouchDown::fit_frame`]). At
/// `vz0 = 0` it is 0, the plane.
pub fn periodic_azimuth<P: FittedPath>(
    td: &TouchDown,
    vz0: f64,
    model: &Model,
    opts: &StanceOptions,
    fit: impl Fn(&TouchDown, &Model) -> Result<P, FitError>,
    ws: &mut Workspace,
) -> Result<PeriodicAzimuth, SpaceError> {
    periodic_azimuth_by(vz0, |phi| -> Result<f64, StanceError> {
        let lateral = Lateral {
            vz0,
            foot_azimuth: phi,
        };
        let std =
            SpaceTouchDown::new(td, &lateral, model).map_err(|e| StanceError::InvalidInput {
                what: e.kind(),
                value: phi.to_degrees(),
            })?;
        let (ftd, fm) = std.fit_frame(model);
        let fam = fit(&ftd, &fm)?;
        Ok(measure(&fam, &std, model, opts, ws)?.takeoff.vz)
    })
}

/// [`periodic_azimuth`] over any way of planning the stance: `vz1_at(phi0)` is the take-off
/// lateral velocity with the foot at `phi0` (a family handle's gait, say), m/s.
pub fn periodic_azimuth_by<E: core::fmt::Display>(
    vz0: f64,
    vz1_at: impl FnMut(f64) -> Result<f64, E>,
) -> Result<PeriodicAzimuth, SpaceError> {
    let stances = core::cell::Cell::new(0usize);
    let mut counted = vz1_at;
    let (foot_azimuth, residual_mps) = solve_azimuth(vz0, -vz0, |phi| {
        stances.set(stances.get() + 1);
        counted(phi)
    })?;
    Ok(PeriodicAzimuth {
        foot_azimuth,
        residual_mps,
        stances: stances.get(),
    })
}

/// The foot azimuth, with the sign of `vz0`, at which the take-off lateral velocity
/// `vz1_at(phi0)` is `target`, and the residual there: the scan of the quarter-turn and
/// Brent's method (this file's docs). At `vz0 = 0` and `target = 0` it is 0, the plane.
pub(crate) fn solve_azimuth<E: core::fmt::Display>(
    vz0: f64,
    target: f64,
    mut vz1_at: impl FnMut(f64) -> Result<f64, E>,
) -> Result<(f64, f64), SpaceError> {
    if vz0 == 0.0 && target == 0.0 {
        return Ok((0.0, 0.0));
    }
    if !(vz0.is_finite() && target.is_finite()) || vz0 == 0.0 {
        return Err(SpaceError::InvalidInput {
            what: "vz0, m/s (finite, not 0 for a lateral target)",
            value: vz0,
        });
    }
    let mut residual = |phi: f64| -> Result<f64, String> {
        vz1_at(phi)
            .map(|vz1| vz1 - target)
            .map_err(|e| e.to_string())
    };
    let sign = vz0.signum();
    let quarter = core::f64::consts::FRAC_PI_2;
    let mut last: Option<(f64, f64)> = None;
    let mut failures = Vec::new();
    for k in 0..SCAN_STEPS {
        let phi = sign * quarter * k as f64 / SCAN_STEPS as f64;
        match residual(phi) {
            Ok(f) => {
                if let Some((a, fa)) = last
                    && fa.signum() != f.signum()
                {
                    let (lo, hi) = if a < phi { (a, phi) } else { (phi, a) };
                    return match try_brent_root(&mut residual, lo, hi, AZIMUTH_XTOL) {
                        Ok(root) => Ok((root.x, root.f)),
                        Err(e) => Err(SpaceError::NoPeriodicAzimuth {
                            why: format!(
                                "the root search between {} and {} deg failed: {e}",
                                crate::numfmt::Num(lo.to_degrees()),
                                crate::numfmt::Num(hi.to_degrees())
                            ),
                        }),
                    };
                }
                last = Some((phi, f));
            }
            Err(e) => {
                if failures.len() < 3 {
                    failures.push(format!("{} deg: {e}", crate::numfmt::Num(phi.to_degrees())));
                }
                last = None;
            }
        }
    }
    Err(SpaceError::NoPeriodicAzimuth {
        why: format!(
            "the take-off lateral velocity never reaches {} m/s over the foot azimuths 0 to {} deg in steps of {} deg{}",
            crate::numfmt::Num(target),
            crate::numfmt::Num(sign * 90.0 * (SCAN_STEPS - 1) as f64 / SCAN_STEPS as f64),
            crate::numfmt::Num(90.0 / SCAN_STEPS as f64),
            if failures.is_empty() {
                String::new()
            } else {
                format!(" (not planned at {})", failures.join(", "))
            }
        ),
    })
}

/// The foot azimuth, with the sign of `vz0`, at which the take-off lateral velocity
/// `vz1_at(phi0)` is `target` (m/s): the lateral-deadbeat policy's placement (docs/model.md
/// "The stance in 3D"), by the same scan and root search as the periodic azimuth.
pub fn lateral_takeoff_azimuth<E: core::fmt::Display>(
    vz0: f64,
    target: f64,
    vz1_at: impl FnMut(f64) -> Result<f64, E>,
) -> Result<f64, SpaceError> {
    solve_azimuth(vz0, target, vz1_at).map(|(phi, _)| phi)
}
