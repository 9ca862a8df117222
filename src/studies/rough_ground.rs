//! The report's study "Stairs and viability" (docs/model.md "Terrain: how large an unseen
//! step a policy survives" and "Viability: the Q-map and its viable set"): every policy's
//! margins against an unseen step and stairs from the report's periodic gait, and the
//! viability measure of three policies over one grid of apex states. Computed here, rendered
//! by `src/report/rough_ground.rs`.

use super::family::FamilyRef;
use super::range::Grid;
use super::robustness::{PolicyRobustness, RobustnessSpec, STAIR_RUN_M, plan, robustness};
use super::steps::run_deadbeat;
use super::viability::{
    ActionAxis, ActionVar, QMap, Viability, ViabilityError, ViabilitySpec, run_qmap,
};
use crate::catalog::FamilyName;
use pmb_core::gait::GaitOptions;
use pmb_core::steps::{Policy, StepsRun};
use pmb_core::{Model, TouchDown};

/// Stances every robustness run must complete.
pub const STEPS: usize = 10;
/// The maps' apex heights above the ground, m: start, stop, step.
pub const HEIGHTS_M: (f64, f64, f64) = (0.90, 1.10, 0.02);
/// The maps' apex speeds, m/s.
pub const SPEEDS_MPS: (f64, f64, f64) = (2.0, 4.5, 0.25);
/// The maps' one action, the attack angle, deg.
pub const THETA0_DEG: (f64, f64, f64) = (4.0, 40.0, 2.0);

/// The staircase run's riser height, m (the seen deadbeat policy climbs it; a blind policy
/// does not, see the margins).
pub const STAIR_RISE_M: f64 = 0.02;
/// The staircase run's stances.
pub const STAIR_STEPS: usize = 8;

/// A run up stairs: the seen deadbeat policy from the periodic gait, each foot on the tread
/// under it.
pub struct Staircase {
    /// Riser height and tread depth, m.
    pub rise_m: f64,
    /// See `rise_m`.
    pub run_m: f64,
    /// The run (its steps' feet, ground heights, touch-downs, take-offs and flights).
    pub run: StepsRun,
}

/// The family each policy plans with: the symmetric re-plan of the tuned quartic, the
/// take-off quintic for both deadbeat policies, the SLIP for the passive SLIP.
pub fn family_of(policy: Policy) -> FamilyRef {
    match policy {
        Policy::Symmetric => FamilyName::TunedQuartic.entry(),
        Policy::Deadbeat | Policy::DeadbeatSeen => crate::catalog::takeoff_quintic(),
        Policy::Slip => FamilyName::Slip.entry(),
    }
}

/// The study's results.
pub struct RoughGround {
    /// What each robustness run asks (no force limit).
    pub spec: RobustnessSpec,
    /// Per policy (all four), its margins or why they could not be measured.
    pub margins: Vec<(Policy, Result<PolicyRobustness, String>)>,
    /// The symmetric, deadbeat and passive SLIP maps with their viable sets.
    pub maps: Vec<(QMap, Viability)>,
    /// The staircase run, or why it could not be planned.
    pub staircase: Result<Staircase, String>,
    /// The model every run used.
    pub model: Model,
}

/// The map of `policy` over the study's grid, the attack angle its one action.
pub fn map_spec(policy: Policy, model: &Model, opts: &GaitOptions) -> ViabilitySpec {
    let grid = |(a, b, s): (f64, f64, f64)| Grid::new(a, b, s).expect("a valid constant grid");
    let family = family_of(policy);
    ViabilitySpec {
        params: family.params().1.to_vec(),
        family,
        policy,
        height_m: grid(HEIGHTS_M),
        speed_mps: grid(SPEEDS_MPS),
        actions: vec![ActionAxis {
            var: ActionVar::Theta0Deg,
            name: "theta0-deg".into(),
            grid: grid(THETA0_DEG),
        }],
        model: *model,
        options: GaitOptions {
            verify: false,
            series: None,
            ..*opts
        },
        max_force_n: None,
    }
}

/// Runs the study from the periodic gait at `td` (each policy at its family's default
/// parameters). A policy whose margins cannot be measured (it does not survive level ground)
/// is a row saying why; a map that cannot start is an error.
pub fn rough_ground(
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
) -> Result<RoughGround, ViabilityError> {
    let spec = RobustnessSpec {
        steps: STEPS,
        max_force_n: None,
        stair_run_m: STAIR_RUN_M,
    };
    let quiet = GaitOptions {
        verify: false,
        series: None,
        ..*opts
    };
    let margins = Policy::ALL
        .into_iter()
        .map(|p| {
            let family = family_of(p);
            let params = family.params().1.to_vec();
            let r = robustness(&family, p, td, model, &params, &quiet, &spec)
                .map_err(|e| e.to_string());
            (p, r)
        })
        .collect();
    let stairs_spec = RobustnessSpec {
        steps: STAIR_STEPS,
        ..spec.clone()
    };
    let staircase = plan(&stairs_spec, true, STAIR_RISE_M)
        .and_then(|p| run_deadbeat(Policy::DeadbeatSeen, td, td, &p, model, &quiet))
        .map(|run| Staircase {
            rise_m: STAIR_RISE_M,
            run_m: STAIR_RUN_M,
            run,
        })
        .map_err(|e| e.to_string());
    let mut maps = Vec::new();
    for p in [Policy::Symmetric, Policy::Deadbeat, Policy::Slip] {
        let q = run_qmap(&map_spec(p, model, opts), &|| {})?;
        let v = q.viability();
        maps.push((q, v));
    }
    Ok(RoughGround {
        spec,
        margins,
        maps,
        staircase,
        model: *model,
    })
}
