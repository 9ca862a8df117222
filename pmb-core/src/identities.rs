//! The identities every planned stance obeys whatever the planner (docs/model.md "Checks that
//! hold on every gait"): a radial leg force changes the energy by its signed work, the momentum
//! by its impulse and the angular momentum about the foot only by gravity's torque; the work
//! and the impulses bound the peak power and the peak force from below; a stance along an even
//! path that ends at the mirror point takes off mirrored. Each is checked on every gait, so a
//! stance that the arithmetic or a planner cannot resolve at the requested tolerance is refused
//! with [`Unresolved`] instead of reported. The checks compare numbers the planners compute by
//! different routes (quadratures against states at the ends, maxima against integrals), so they
//! catch an integrator that lost the stance's scale and a maximum located on the wrong side.

use crate::metrics::StanceMetrics;
use crate::model::{Model, TouchDown};
use crate::numfmt::Num;

/// The identities' tolerance relative to the stance's energy and momentum scales: the
/// verification's `1000 rtol` (at least `1e-12`), since both bound what a plan at `rtol` may
/// get wrong (measured: the paper's families, SLIP, the sweep grid and random touch-downs at
/// rtol 1e-4 to 1e-14 stay within `1e-3` of this under both planners).
pub fn identity_tolerance(rtol: f64) -> f64 {
    (1e3 * rtol).max(1e-12)
}

/// How many units in the last place of the energy scale the work may lose to rounding: the
/// energies at the ends and the quadrature's sum each round to a few ulps of `m v^2 / 2`.
const ROUNDING_ULPS: f64 = 8.0;

/// A result the arithmetic cannot stand behind at the requested tolerance.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Unresolved {
    /// Two routes to one quantity disagree.
    #[error(
        "not resolved at rtol {}: {what} is {} {unit} but {identity} gives {} {unit} (allowed {} {unit}); the stance is outside what the planner resolves at these inputs",
        Num(*rtol),
        Num(*value),
        Num(*expected),
        Num(*tol)
    )]
    Identity {
        /// The quantity as the planner reported it.
        what: &'static str,
        /// The identity it must satisfy.
        identity: &'static str,
        /// Its unit.
        unit: &'static str,
        /// The reported value.
        value: f64,
        /// What the identity gives.
        expected: f64,
        /// The allowed difference.
        tol: f64,
        /// The requested tolerance.
        rtol: f64,
    },
    /// Floating point cannot resolve the work beside the stance's energy.
    #[error(
        "not resolved at rtol {}: the stance exchanges {} J of work against a mechanical energy of {} J, and double precision resolves that energy only to {} J; the work, cost of transport and power are not resolved (a smaller speed, or a looser --rtol, is within reach)",
        Num(*rtol),
        Num(*work_j),
        Num(*energy_j),
        Num(*resolution_j)
    )]
    Precision {
        /// The reported work, J.
        work_j: f64,
        /// The energy scale `m (v^2 / 2 + g r0)`, J.
        energy_j: f64,
        /// What rounding leaves of it, J.
        resolution_j: f64,
        /// The requested tolerance.
        rtol: f64,
    },
}

/// Checks the identities on one stance's metrics from the touch-down `td`; `mirror` says the
/// path is even and ends at the mirror point (so the take-off must mirror the touch-down:
/// `periodic`).
pub fn check(
    m: &StanceMetrics,
    td: &TouchDown,
    model: &Model,
    rtol: f64,
    mirror: bool,
    periodic: bool,
) -> Result<(), Unresolved> {
    let (mass, g, r0) = (model.mass, model.gravity, model.leg_length);
    let t = m.stance_time_s;
    let k = m.takeoff;
    let v0 = td.vx0.hypot(td.vy0);
    let rel = identity_tolerance(rtol);
    let energy = mass * (0.5 * v0 * v0 + g * r0) + m.work_j.abs();
    let momentum =
        mass * (v0 + g * t) + m.vertical_impulse_ns.abs() + m.horizontal_impulse_ns.abs();
    let (tol_e, tol_p) = (rel * energy, rel * momentum);

    let resolution_j = ROUNDING_ULPS * f64::EPSILON * energy;
    if resolution_j > rel * (m.work_j.abs() + mass * g * r0) {
        return Err(Unresolved::Precision {
            work_j: m.work_j,
            energy_j: energy,
            resolution_j,
            rtol,
        });
    }
    let same = |what, identity, unit, value: f64, expected: f64, tol: f64| {
        if (value - expected).abs() <= tol {
            Ok(())
        } else {
            Err(Unresolved::Identity {
                what,
                identity,
                unit,
                value,
                expected,
                tol,
                rtol,
            })
        }
    };
    // At least: `value >= bound - tol`.
    let at_least = |what, identity, unit, value: f64, bound: f64, tol: f64| {
        if value >= bound - tol {
            Ok(())
        } else {
            same(what, identity, unit, value, bound, tol)
        }
    };
    same(
        "the signed work",
        "the energy change E1 - E0",
        "J",
        m.signed_work_j,
        m.energy_change_j(),
        tol_e,
    )?;
    same(
        "the vertical impulse",
        "the momentum change m (vy1 - vy0) + m g T",
        "N s",
        m.vertical_impulse_ns,
        mass * (k.vy - td.vy0) + mass * g * t,
        tol_p,
    )?;
    same(
        "the horizontal impulse",
        "the momentum change m (vx1 - vx0)",
        "N s",
        m.horizontal_impulse_ns,
        mass * (k.vx - td.vx0),
        tol_p,
    )?;
    let h = |x: f64, y: f64, vx: f64, vy: f64| mass * (x * vy - y * vx);
    same(
        "the angular momentum change about the foot",
        "gravity's torque -m g ∫x dt",
        "kg m^2/s",
        h(k.x, k.y, k.vx, k.vy) - h(td.x0, td.y0, td.vx0, td.vy0),
        -mass * g * m.x_time_integral_m_s,
        tol_p * r0,
    )?;
    at_least(
        "the work ∫|F rd| dt",
        "|∫F rd dt|",
        "J",
        m.work_j,
        m.signed_work_j.abs(),
        tol_e,
    )?;
    if mirror {
        at_least(
            "the work ∫|F rd| dt",
            "2 (E0 - Emid) of the symmetric stance",
            "J",
            m.work_j,
            2.0 * (m.energy_start_j - m.energy_mid_j),
            tol_e,
        )?;
    }
    at_least(
        "the peak power times the stance time",
        "the work ∫|F rd| dt",
        "J",
        m.peak_power_w * t * (1.0 + rel),
        m.work_j,
        tol_e,
    )?;
    at_least(
        "the max force times the stance time",
        "the impulse's size |∫F dt|",
        "N s",
        m.max_force_n * t * (1.0 + rel),
        m.vertical_impulse_ns.hypot(m.horizontal_impulse_ns),
        tol_p,
    )?;
    if mirror && !periodic {
        // An even path's stance is reversible: u(-x0) = u(x0) exactly (docs/model.md "The stance
        // in x"), so a take-off that does not mirror the touch-down is the planner's error. The
        // velocity component furthest from its mirror is named.
        let (what, value, expected) = if (k.vx - td.vx0).abs() > (k.vy + td.vy0).abs() {
            ("the take-off horizontal velocity", k.vx, td.vx0)
        } else {
            ("the take-off vertical velocity", k.vy, -td.vy0)
        };
        return Err(Unresolved::Identity {
            what,
            identity: "the mirror of the touch-down on an even path",
            unit: "m/s",
            value,
            expected,
            tol: crate::stance::slip::periodic_tolerance(rtol) * (1.0 + expected.abs()),
            rtol,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::handwritten::HandTunedQuartic;
    use crate::model::Family;
    use crate::stance::spectral::plan_spectral;
    use crate::stance::{PlannedStance, StanceOptions, Workspace, plan_stance};
    use crate::test_support::reference;

    /// The reference tuned-quartic stance's metrics, planned by each planner.
    fn measured(planner: crate::gait::Planner) -> (StanceMetrics, TouchDown, Model) {
        let (td, model) = reference();
        let fam = HandTunedQuartic::fit(&td, &model, &[]).unwrap();
        let (opts, mut ws) = (StanceOptions::default(), Workspace::new());
        let Ok(m) = match planner {
            crate::gait::Planner::Spectral => PlannedStance::metrics(
                &mut plan_spectral(&fam, &td, &model, &opts, &mut ws).unwrap(),
            ),
            crate::gait::Planner::Time => {
                PlannedStance::metrics(&mut plan_stance(&fam, &td, &model, &opts, &mut ws).unwrap())
            }
        };
        (m, td, model)
    }

    #[test]
    fn a_resolved_stance_passes_and_each_broken_identity_is_named() {
        for planner in crate::gait::Planner::ALL {
            let (m, td, model) = measured(planner);
            let rtol = 1e-10;
            assert_eq!(check(&m, &td, &model, rtol, true, true), Ok(()));
            // Each quantity moved by 1e-4 of its scale (the tolerance is 1e-7 of it) breaks
            // the identity that holds it, and the message names that quantity.
            let energy = model.mass * (0.5 * td.speed() * td.speed() + model.gravity * 0.95);
            let momentum = model.mass * td.speed();
            type Edit = fn(&mut StanceMetrics, f64, f64);
            let edits: [(&str, Edit); 7] = [
                ("the signed work", |m, e, _| m.signed_work_j += 1e-4 * e),
                ("the vertical impulse", |m, _, p| {
                    m.vertical_impulse_ns += 1e-4 * p
                }),
                ("the horizontal impulse", |m, _, p| {
                    m.horizontal_impulse_ns += 1e-4 * p
                }),
                ("the angular momentum change", |m, _, _| {
                    m.x_time_integral_m_s += 1e-3
                }),
                ("the work", |m, e, _| {
                    // Below the symmetric stance's 2 (E0 - Emid), as a missed sign change of
                    // the power would leave it.
                    m.work_j = 2.0 * (m.energy_start_j - m.energy_mid_j) - 1e-4 * e;
                }),
                // 0.3 Pmax T is below W = 132.7 J (Pmax T = 288 J).
                ("the peak power", |m, _, _| m.peak_power_w *= 0.3),
                ("the max force", |m, _, _| m.max_force_n *= 0.5),
            ];
            for (what, edit) in edits {
                let mut bad = m;
                edit(&mut bad, energy, momentum);
                let err = check(&bad, &td, &model, rtol, true, true).unwrap_err();
                assert!(err.to_string().contains(what), "{planner}: {what}: {err}");
            }
            // An even path's stance that does not take off mirrored.
            let err = check(&m, &td, &model, rtol, true, false).unwrap_err();
            assert!(err.to_string().contains("mirror"), "{planner}: {err}");
        }
    }

    #[test]
    fn the_work_beside_a_huge_energy_is_unresolved() {
        let (m, td, model) = measured(crate::gait::Planner::Spectral);
        // The same work (133 J) beside an energy scale 1e10 times larger (a touch-down speed
        // 1e5 times larger): 8 eps of it (5e-3 J) exceeds 1e-7 of the work and m g r0 (7e-5 J).
        let fast = TouchDown::new(td.theta0, 3e5, td.vy0, &model).unwrap();
        let err = check(&m, &fast, &model, 1e-10, false, false).unwrap_err();
        assert!(matches!(err, Unresolved::Precision { .. }), "{err}");
        // At a looser tolerance the same numbers' resolution suffices for that check.
        assert!(!matches!(
            check(&m, &fast, &model, 1e-6, false, false),
            Err(Unresolved::Precision { .. })
        ));
    }
}
