//! The report's study "Running in 3D" (docs/model.md "The stance in 3D"): the tuned quartic's
//! periodic gait on alternating feet at two lateral speeds, the heading multipliers of the
//! three foot placement policies, and one lateral push run under each.

use super::family::FamilyRef;
use super::space_steps::{Push, SpaceRun, lateral_gait, run_space_steps, takeoff_horizontal};
use crate::catalog::FamilyName;
use pmb_core::gait::{Gait, GaitError, GaitOptions};
use pmb_core::space::{
    HeadingPolicy, HeadingStability, Lateral, heading_stability, periodic_azimuth_by,
};
use pmb_core::stance::Workspace;
use pmb_core::{Model, TouchDown};

/// The lateral touch-down speeds of the periodic gaits shown, m/s (0: the planar gait,
/// through the 3D planner).
pub const LATERAL_SPEEDS: [f64; 3] = [0.0, 0.1, 0.2];
/// The lateral speed of the multipliers and the push runs, m/s.
pub const POLICY_SPEED: f64 = 0.1;
/// The push of the recovery runs: lateral, at step 2's touch-down.
pub const PUSH: Push = Push {
    step: 2,
    dvx: 0.0,
    dvz: 0.05,
};
/// Stances of each recovery run.
pub const RUN_STEPS: usize = 10;
/// The three policies, in the report's order.
pub const POLICIES: [HeadingPolicy; 3] = [
    HeadingPolicy::World,
    HeadingPolicy::Heading,
    HeadingPolicy::LateralDeadbeat,
];

/// What the section shows.
pub struct Running3d {
    /// The family (the tuned quartic).
    pub family: FamilyRef,
    /// The periodic alternating gait at each of [`LATERAL_SPEEDS`], verified.
    pub gaits: Vec<Gait>,
    /// The heading multiplier of each of [`POLICIES`] at [`POLICY_SPEED`].
    pub stability: Vec<HeadingStability>,
    /// Each policy's run with [`PUSH`] from the periodic gait at [`POLICY_SPEED`].
    pub runs: Vec<SpaceRun>,
}

/// Runs the study at the reference touch-down `td`.
pub fn running_in_3d(
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
) -> Result<Running3d, GaitError> {
    let family: FamilyRef = FamilyName::TunedQuartic.into();
    let mut ws = Workspace::new();
    let base = GaitOptions {
        leg: None,
        series: None,
        ..*opts
    };
    let with = |vz: f64, phi: f64, verify: bool| GaitOptions {
        verify,
        lateral: Some(Lateral {
            vz0: vz,
            foot_azimuth: phi,
        }),
        ..base
    };
    let mut gaits = Vec::new();
    for vz in LATERAL_SPEEDS {
        let phi = periodic_azimuth_by(vz, |phi| {
            family
                .gait(td, model, &[], &with(vz, phi, false), &mut ws)
                .map(|g| g.space.map_or(f64::NAN, |s| s.takeoff.vz))
        })?
        .foot_azimuth;
        gaits.push(family.gait(td, model, &[], &with(vz, phi, true), &mut ws)?);
    }
    let vz = POLICY_SPEED;
    let mut stability = Vec::new();
    for policy in POLICIES {
        let step = with(vz, 0.0, false);
        stability.push(heading_stability(policy, td.vx0, vz, |vx, vz, phi| {
            let g = lateral_gait(
                &family,
                model,
                &[],
                &step,
                td.theta0,
                (vx, td.vy0, vz),
                phi,
                &mut ws,
            )?;
            Ok::<_, GaitError>(takeoff_horizontal(&g))
        })?);
    }
    let run_opts = GaitOptions {
        verify: false,
        ..base
    };
    let mut runs = Vec::new();
    for policy in POLICIES {
        runs.push(run_space_steps(
            &family,
            td,
            model,
            &[],
            &run_opts,
            policy,
            vz,
            RUN_STEPS,
            &[PUSH],
        )?);
    }
    Ok(Running3d {
        family,
        gaits,
        stability,
        runs,
    })
}
