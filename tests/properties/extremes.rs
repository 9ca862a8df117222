//! Random extreme inputs (issue 15, bounded work): model parameters and touch-down speeds
//! spanning 60 decades, through the whole pipeline of every path family and SLIP under both
//! planners. Each case must end, with a gait whose every number is finite or with an error
//! of the documented vocabulary, inside a per-case wall-clock budget (a hang guard, far
//! above the milliseconds a case takes; not a speed measurement).

use std::cell::Cell;
use std::time::{Duration, Instant};

use pmb::catalog::FamilyName;
use pmb::gait::{GaitOptions, Planner};
use pmb::stance::Workspace;
use pmb::{Model, TouchDown};
use proptest::prelude::*;

use super::runner;

const CASES: u32 = 24;
const BUDGET: Duration = Duration::from_secs(20);
const KINDS: [&str; 19] = [
    "stops-before-mid-stance",
    "leg-force-negative",
    "singular-path",
    "leg-over-length",
    "com-hits-ground",
    "no-touch-down",
    "no-stance-end",
    "no-periodic-gait",
    "fit-failed",
    "end-behind-touch-down",
    "integration-failed",
    "step-budget-exhausted",
    "verification-failed",
    "non-finite-result",
    "invalid-input",
    "optimize-failed",
    "no-feasible-point",
    // docs/model.md "Checks that hold on every gait".
    "unresolved",
    "path-undefined",
];

fn decade(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..hi).prop_map(|e: f64| 10f64.powf(e))
}

#[test]
fn extreme_inputs_end_within_budget_with_finite_numbers_or_a_known_kind() {
    let strategy = (
        decade(-30.0, 30.0), // mass, kg
        decade(-6.0, 8.0),   // leg length, m
        decade(-6.0, 30.0),  // stiffness, N/m
        decade(-30.0, 30.0), // gravity, m/s^2
        decade(-3.0, 5.0),   // touch-down speed, m/s
        1.0f64..60.0,        // attack angle, deg
        0.5f64..60.0,        // velocity angle below the horizontal, deg
    );
    let outcomes = Cell::new((0usize, 0usize));
    runner(CASES)
        .run(
            &strategy,
            |(mass, leg_length, stiffness, gravity, v, th, be)| {
                let model = Model {
                    mass,
                    leg_length,
                    stiffness,
                    gravity,
                };
                let Ok(td) = TouchDown::from_speed(th.to_radians(), v, be.to_radians(), &model)
                else {
                    return Ok(());
                };
                let mut ws = Workspace::new();
                for family in FamilyName::ALL {
                    for planner in Planner::ALL {
                        let opts = GaitOptions {
                            planner,
                            ..GaitOptions::new(1e-10)
                        };
                        let start = Instant::now();
                        let r = family.gait(&td, &model, family.params().1, &opts, &mut ws);
                        let took = start.elapsed();
                        prop_assert!(took < BUDGET, "{family:?} {model:?} {td:?}: {took:?}");
                        match r {
                            Ok(g) => {
                                let nums = [
                                    g.start_force_n,
                                    g.mid_force_n,
                                    g.max_force_n,
                                    g.stance_time_s,
                                    g.cot,
                                    g.work_j,
                                    g.step_length_m,
                                    g.flight_time_s,
                                    g.average_speed_mps,
                                    g.peak_power_w,
                                    g.max_friction_ratio,
                                ];
                                prop_assert!(nums.iter().all(|v| v.is_finite()), "{g:?}");
                                outcomes.set((outcomes.get().0 + 1, outcomes.get().1));
                            }
                            Err(e) => {
                                prop_assert!(KINDS.contains(&e.kind()), "{}: {e}", e.kind());
                                outcomes.set((outcomes.get().0, outcomes.get().1 + 1));
                            }
                        }
                    }
                }
                Ok(())
            },
        )
        .unwrap();
    let (gaits, errors) = outcomes.get();
    eprintln!("extreme inputs: {gaits} gaits, {errors} errors");
    assert!(gaits + errors > 0);
}
