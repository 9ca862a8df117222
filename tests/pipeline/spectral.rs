//! The stance solved in x against the stance solved in time (docs/model.md "The stance in
//! x"): the two planners are independent (Chebyshev spectral integration of a linear ODE in x
//! against DOP853 with events in t) and must agree on every metric, on the same infeasibility
//! kinds, and the spectral answer must have converged at the degree it chose.

use super::{PMB_FAMILIES, reference};
use pmb::catalog::FamilyName;
use pmb::studies::sweep::{SweepSpec, run_sweep};
use pmb_core::Family;
use pmb_core::cheb::DEGREES;
use pmb_core::gait::{Gait, GaitOptions, Planner};
use pmb_core::stance::spectral::{Fallback, first_degree, plan_spectral, plan_spectral_at_degree};
use pmb_core::stance::{StanceOptions, Workspace};
use pmb_core::{Model, TouchDown};
use proptest::prelude::*;
use std::cell::RefCell;

/// Agreement between the planners on every metric, relative (issue 10's bar).
const AGREE: f64 = 1e-9;

fn with(planner: Planner, opts: &GaitOptions) -> GaitOptions {
    GaitOptions { planner, ..*opts }
}

/// The largest relative difference over every reported number of two gaits of one family,
/// with the field that has it. Forces that can be 0 are compared relative to `m g`, the
/// signed work to the work, the horizontal impulse to the vertical one, times of a maximum
/// to the stance time; a symmetric gait's equal maxima (two humps, or both ends) may sit at
/// either of two mirrored times, so those times are compared with the nearer of `t`, `T - t`.
fn worst_difference(a: &Gait, b: &Gait, model: &Model) -> (f64, &'static str) {
    let w = model.weight();
    let t_max = |x: f64, y: f64| {
        let y = if (a.stance_time_s - y - x).abs() < (x - y).abs() {
            a.stance_time_s - y
        } else {
            y
        };
        (x - y).abs() / a.stance_time_s
    };
    let r = |x: f64, y: f64, floor: f64| (x - y).abs() / x.abs().max(y.abs()).max(floor);
    let pairs = [
        ("start_force_n", r(a.start_force_n, b.start_force_n, w)),
        ("mid_force_n", r(a.mid_force_n, b.mid_force_n, w)),
        ("max_force_n", r(a.max_force_n, b.max_force_n, w)),
        (
            "max_force_time_s",
            t_max(a.max_force_time_s, b.max_force_time_s),
        ),
        ("end_force_n", r(a.end_force_n, b.end_force_n, w)),
        ("stance_time_s", r(a.stance_time_s, b.stance_time_s, 0.0)),
        ("cot", r(a.cot, b.cot, 0.0)),
        ("work_j", r(a.work_j, b.work_j, 0.0)),
        (
            "signed_work_j",
            r(a.signed_work_j, b.signed_work_j, a.work_j),
        ),
        ("step_length_m", r(a.step_length_m, b.step_length_m, 0.0)),
        ("flight_time_s", r(a.flight_time_s, b.flight_time_s, 0.0)),
        (
            "average_speed_mps",
            r(a.average_speed_mps, b.average_speed_mps, 0.0),
        ),
        ("peak_power_w", r(a.peak_power_w, b.peak_power_w, 0.0)),
        (
            "max_friction_ratio",
            r(a.max_friction_ratio, b.max_friction_ratio, 0.0),
        ),
        (
            "vertical_impulse_ns",
            r(a.vertical_impulse_ns, b.vertical_impulse_ns, 0.0),
        ),
        (
            "horizontal_impulse_ns",
            r(
                a.horizontal_impulse_ns,
                b.horizontal_impulse_ns,
                a.vertical_impulse_ns,
            ),
        ),
        ("takeoff.x", r(a.takeoff.x, b.takeoff.x, 0.0)),
        ("takeoff.y", r(a.takeoff.y, b.takeoff.y, 0.0)),
        ("takeoff.vx", r(a.takeoff.vx, b.takeoff.vx, 0.0)),
        ("takeoff.vy", r(a.takeoff.vy, b.takeoff.vy, 0.0)),
    ];
    pairs
        .into_iter()
        .map(|(name, d)| (if d.is_nan() { f64::INFINITY } else { d }, name))
        .fold((0.0, ""), |acc, x| if x.0 > acc.0 { x } else { acc })
}

/// Both planners on one family; `None` when both fail (with equal kinds and times).
fn both(
    family: FamilyName,
    td: &TouchDown,
    model: &Model,
    params: &[f64],
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Option<(Gait, Gait)> {
    let s = family.gait(td, model, params, &with(Planner::Spectral, opts), ws);
    let t = family.gait(td, model, params, &with(Planner::Time, opts), ws);
    match (s, t) {
        (Ok(s), Ok(t)) => Some((s, t)),
        (Err(s), Err(t)) => {
            assert_eq!(
                (s.kind(), s.t_s()),
                (t.kind(), t.t_s()),
                "{family:?} {td:?}"
            );
            None
        }
        (s, t) => panic!("{family:?} at {td:?}: spectral {s:?} vs time {t:?}"),
    }
}

fn check_pair(s: &Gait, t: &Gait, model: &Model, what: &str) {
    assert_eq!(
        s.planner,
        Planner::Spectral,
        "{what}: fell back ({:?})",
        s.fallback
    );
    assert_eq!(t.planner, Planner::Time);
    let (d, field) = worst_difference(s, t, model);
    assert!(d <= AGREE, "{what}: {field} differs by {d:.2e} relative");
    assert_eq!(
        (s.humps, s.profile, s.periodic),
        (t.humps, t.profile, t.periodic),
        "{what}"
    );
    for v in [s.verification_error_m, t.verification_error_m] {
        assert!(v.is_some_and(|e| e <= 1e-6), "{what}: verification {v:?}");
    }
}

#[test]
fn table1_rows_agree_between_the_planners() {
    let (td, model, opts) = reference();
    let mut ws = Workspace::new();
    let spectral =
        pmb::studies::paper::table1(&td, &model, &with(Planner::Spectral, &opts), &mut ws)
            .expect("Table 1 (spectral)");
    let time = pmb::studies::paper::table1(&td, &model, &with(Planner::Time, &opts), &mut ws)
        .expect("Table 1 (time)");
    for (s, t) in spectral.iter().zip(&time) {
        if s.family == "slip" {
            // SLIP has no path: both runs are the same time-domain solve.
            assert_eq!((s.planner, s.max_force_n), (Planner::Time, t.max_force_n));
            continue;
        }
        check_pair(s, t, &model, &s.family);
        // The Table 1 row itself (start, mid, stance time, COT) to 1e-8.
        for (a, b) in [
            (s.start_force_n, t.start_force_n),
            (s.mid_force_n, t.mid_force_n),
            (s.stance_time_s, t.stance_time_s),
            (s.cot, t.cot),
        ] {
            assert!((a - b).abs() <= 1e-8 * b.abs().max(model.weight() * 1e-3));
        }
    }
}

/// Random feasible touch-downs (attack angle 8..28 deg, vx0 2..4.5 m/s, vy0 -1.2..-0.1 m/s)
/// for every path family: the planners agree on feasible gaits and on the failure otherwise.
/// The draws come from a fixed seed (the same 32 in every run: CI cannot pass on one run and
/// fail on the next). A stance the spectral planner hands over (a path that needs more than
/// degree 128 at this tolerance, seen for the sextic at some draws) is the time planner's
/// answer by construction: that is checked, and such draws must stay rare.
#[test]
fn planners_agree_on_random_touchdowns() {
    use proptest::test_runner::{RngAlgorithm, TestRng};
    let model = Model::PAPER;
    let opts = GaitOptions::new(1e-10);
    let tally = RefCell::new((0usize, 0usize, 0usize));
    let mut runner = proptest::test_runner::TestRunner::new_with_rng(
        ProptestConfig {
            cases: 32,
            failure_persistence: None,
            ..ProptestConfig::default()
        },
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    );
    runner
        .run(
            &(8.0f64..28.0, 2.0f64..4.5, -1.2f64..-0.1),
            |(th, vx, vy)| {
                let td = TouchDown::new(th.to_radians(), vx, vy, &model).unwrap();
                let mut ws = Workspace::new();
                for family in PMB_FAMILIES {
                    let params = family.params().1;
                    let mut t = tally.borrow_mut();
                    match both(family, &td, &model, params, &opts, &mut ws) {
                        Some((s, tm)) if s.planner == Planner::Time => {
                            // Handed over: the time planner's gait, number for number.
                            assert!(s.fallback.is_some(), "{family:?} at {td:?}");
                            assert_eq!(worst_difference(&s, &tm, &model).0, 0.0);
                            t.2 += 1;
                        }
                        Some((s, tm)) => {
                            check_pair(&s, &tm, &model, &format!("{family:?} at {td:?}"));
                            t.0 += 1;
                        }
                        None => t.1 += 1,
                    }
                }
                Ok(())
            },
        )
        .unwrap();
    let handed_over = tally.borrow().2;
    assert!(
        handed_over <= 4,
        "{handed_over} of 192 gaits fell back to the time planner"
    );
    let (feasible, infeasible, _) = *tally.borrow();
    eprintln!(
        "planners agree: {feasible} feasible, {infeasible} infeasible, {handed_over} handed over"
    );
    assert!(
        feasible >= 60,
        "too few feasible draws ({feasible}) to prove anything"
    );
}

/// The paper's 34 x 34 tuned-quartic grid: the same cells feasible, the same kinds, the
/// same numbers to 1e-9.
#[test]
fn sweep_grid_has_the_same_feasibility_and_numbers() {
    let spectral = SweepSpec::paper(FamilyName::TunedQuartic, 1e-10);
    let mut time = spectral.clone();
    time.options.planner = Planner::Time;
    let (a, b) = (
        run_sweep(&spectral, &|| {}).unwrap(),
        run_sweep(&time, &|| {}).unwrap(),
    );
    let mut differ = Vec::new();
    let mut feasible = 0;
    for (k, (x, y)) in a.cells.iter().zip(&b.cells).enumerate() {
        match (x, y) {
            (Ok(x), Ok(y)) => {
                feasible += 1;
                let d = [
                    (x.cot, y.cot),
                    (x.max_force_n, y.max_force_n),
                    (x.stance_time_s, y.stance_time_s),
                    (x.work_j, y.work_j),
                ]
                .iter()
                .map(|(p, q)| (p - q).abs() / q.abs())
                .fold(0.0, f64::max);
                if d > AGREE || x.humps != y.humps {
                    differ.push((k, format!("{d:.1e}, humps {} vs {}", x.humps, y.humps)));
                }
            }
            (Err(x), Err(y)) if x.kind == y.kind => {}
            (x, y) => differ.push((k, format!("{x:?} vs {y:?}"))),
        }
    }
    assert!(
        differ.is_empty(),
        "cells that differ (index = i * 34 + j): {differ:?}"
    );
    assert!(feasible >= 1100, "{feasible}");
}

/// The adaptive degree does not stop early: the answer at the chosen degree agrees with the
/// one at twice that degree to a tenth of the tolerance (so a looser chop rule that stopped at
/// a degree whose error is still at the tolerance's level would fail here), and the degree
/// tried before the chosen one (when there is one: the solve starts at `first_degree`) is
/// reported unresolved.
#[test]
fn the_adaptive_degree_has_converged() {
    let (td, model, opts) = reference();
    fn fitted<F: Family>(td: &TouchDown, model: &Model, opts: &StanceOptions, name: FamilyName) {
        let fam = F::fit(td, model, F::default_params()).unwrap();
        check_converged(&fam, td, model, opts, name);
    }
    use pmb_generated::{Circle, FreeSextic, Quadratic, Quartic, Sextic, TunedQuartic};
    let o = &opts.stance;
    fitted::<Circle>(&td, &model, o, FamilyName::Circle);
    fitted::<Quadratic>(&td, &model, o, FamilyName::Quadratic);
    fitted::<Quartic>(&td, &model, o, FamilyName::Quartic);
    fitted::<Sextic>(&td, &model, o, FamilyName::Sextic);
    fitted::<TunedQuartic>(&td, &model, o, FamilyName::TunedQuartic);
    fitted::<FreeSextic>(&td, &model, o, FamilyName::FreeSextic);
}

fn check_converged<F: Family>(
    fam: &F,
    td: &TouchDown,
    model: &Model,
    opts: &StanceOptions,
    family: FamilyName,
) {
    let (mut ws, mut ws2) = (Workspace::new(), Workspace::new());
    let adaptive = plan_spectral(fam, td, model, opts, &mut ws).unwrap();
    let n = adaptive.degree();
    let fine = plan_spectral_at_degree(fam, td, model, opts, 2 * n, &mut ws2).unwrap();
    let (a, b) = (adaptive.metrics(), fine.metrics());
    let w = model.weight();
    for (name, x, y, floor) in [
        ("stance time", a.stance_time_s, b.stance_time_s, 0.0),
        ("max force", a.max_force_n, b.max_force_n, w),
        ("mid force", a.mid_force_n, b.mid_force_n, w),
        ("work", a.work_j, b.work_j, 0.0),
        (
            "vertical impulse",
            a.vertical_impulse_ns,
            b.vertical_impulse_ns,
            0.0,
        ),
        ("take-off vx", a.takeoff.vx, b.takeoff.vx, 0.0),
    ] {
        let d = (x - y).abs() / x.abs().max(y.abs()).max(floor);
        assert!(
            d <= 0.1 * opts.rtol,
            "{family:?}: {name} at degree {n} vs {}: {d:.2e}",
            2 * n
        );
    }
    let k = DEGREES.iter().position(|&d| d == n).unwrap();
    assert!(n >= first_degree(opts.rtol));
    if n > first_degree(opts.rtol) {
        let mut ws3 = Workspace::new();
        let coarse = plan_spectral_at_degree(fam, td, model, opts, DEGREES[k - 1], &mut ws3);
        assert_eq!(coarse.unwrap_err(), Fallback::Unresolved, "{family:?}");
    }
}

/// Where the spectral planner cannot vouch for a stance it hands over, and the time
/// planner's failure stands: a body that stops before mid-stance.
#[test]
fn an_infeasible_stance_is_reported_by_the_time_planner() {
    let model = Model::PAPER;
    let slow = TouchDown::new(30f64.to_radians(), 0.5, -0.5, &model).unwrap();
    let mut ws = Workspace::new();
    let fam = pmb_generated::TunedQuartic::fit(&slow, &model, &[]).unwrap();
    // The path fitted at so slow a touch-down turns singular beyond where the body stops:
    // either is a reason to hand over; the time planner finds which comes first.
    let why = plan_spectral(&fam, &slow, &model, &StanceOptions::default(), &mut ws).unwrap_err();
    assert!(
        matches!(why, Fallback::BodyStops | Fallback::SingularPath),
        "{why:?}"
    );
    let opts = GaitOptions::new(1e-10);
    let e = FamilyName::TunedQuartic
        .gait(&slow, &model, &[], &opts, &mut ws)
        .unwrap_err();
    let t = FamilyName::TunedQuartic
        .gait(&slow, &model, &[], &with(Planner::Time, &opts), &mut ws)
        .unwrap_err();
    assert_eq!(e.kind(), "stops-before-mid-stance");
    assert_eq!((e.kind(), e.t_s()), (t.kind(), t.t_s()));
}
