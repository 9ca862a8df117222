//! The studies as library calls, each against a reference computed another way.

use pmb::catalog::FamilyName;
use pmb::gait::{GaitOptions, pmb_gait};
use pmb::stance::Workspace;
use pmb::studies::StepMetrics;
use pmb::studies::fit_path::{
    DEFAULT_SAMPLES, LeastSquaresSettings, fit_to_path, path_distance, slip_reference,
    tuned_quartic_vs_slip,
};
use pmb::studies::optimize::{FreeParam, Objective, OptimizeSettings, optimize_family};
use pmb::studies::range::{Bracket, Grid};
use pmb::studies::scan::scan_param;
use pmb::studies::sweep::{SweepSpec, ni, run_sweep};
use pmb::{Family, Model, TouchDown};
use pmb_generated::FreeSextic;

pmb::family! {
    /// Two design parameters: `a` on x^8, `e` on x^6 (the free sextic at a = 0).
    pub OcticSextic {
        path: y = a*x^8 + e*x^6 + b*x^4 + c*x^2 + d,
        unknowns: b, c, d,
        params: a = 0.0, e = 0.0,
        fit: position, velocity, acceleration,
    }
}

fn paper_touchdown() -> (TouchDown, Model) {
    let model = Model::PAPER;
    let opts = GaitOptions::new(1e-10);
    let theta0 = pmb::slip::periodic_attack_angle(3.0, -0.5, &model, &opts.stance).unwrap();
    (TouchDown::new(theta0, 3.0, -0.5, &model).unwrap(), model)
}

fn quick() -> GaitOptions {
    GaitOptions {
        verify: false,
        ..GaitOptions::new(1e-10)
    }
}

#[test]
fn sweep_cells_match_single_gaits() {
    let spec = SweepSpec {
        theta0_deg: Grid::new(5.0, 30.0, 12.5).unwrap(),
        beta0_deg: Grid::new(2.0, 32.0, 15.0).unwrap(),
        ..SweepSpec::paper(FamilyName::TunedQuartic, 1e-10)
    };
    let r = run_sweep(&spec, &|| {}).unwrap();
    assert_eq!(
        (r.theta0_deg.len(), r.beta0_deg.len(), r.cells.len()),
        (3, 3, 9)
    );
    let mut ws = Workspace::new();
    let (mut ok, mut bad) = (0, 0);
    for (i, &t) in r.theta0_deg.iter().enumerate() {
        for (j, &b) in r.beta0_deg.iter().enumerate() {
            let td =
                TouchDown::from_speed(t.to_radians(), 3.0, b.to_radians(), &spec.model).unwrap();
            // The whole pipeline, verified, through the catalogue as `pmb gait` runs it.
            let single = FamilyName::TunedQuartic.gait(
                &td,
                &spec.model,
                &[],
                &GaitOptions::new(1e-10),
                &mut ws,
            );
            match (r.cell(i, j), single) {
                (Ok(cell), Ok(g)) => {
                    ok += 1;
                    let want = StepMetrics {
                        verification_error_m: None,
                        ..StepMetrics::of_gait(&g)
                    };
                    assert_eq!(*cell, want, "theta0 {t}, beta0 {b}");
                    assert!(g.verification_error_m.unwrap() < 1e-6);
                }
                (Err(f), Err(e)) => {
                    bad += 1;
                    assert_eq!(f.kind, e.kind(), "theta0 {t}, beta0 {b}");
                }
                (c, s) => panic!("theta0 {t}, beta0 {b}: sweep {c:?}, gait {s:?}"),
            }
        }
    }
    assert!(ok >= 3 && ok + bad == 9, "{ok} feasible, {bad} infeasible");
    // The summary's optima are the grid's minima and NI is its definition.
    let s = r.summary();
    let min_cot = r
        .cells
        .iter()
        .filter_map(|c| c.as_ref().ok())
        .map(|m| m.cot)
        .fold(f64::INFINITY, f64::min);
    let o = s.min_cot.unwrap();
    assert_eq!(o.cot, min_cot);
    assert_eq!(o.ni, o.cot / 0.2454 + o.max_force_n / 1295.0);
    assert_eq!(ni(0.2454, 1295.0), 2.0);
    let csv = r.csv();
    assert_eq!(csv.lines().count(), 10);
    assert!(!csv.to_lowercase().contains("nan"));
}

#[test]
fn sweep_refuses_slip_and_a_wrong_parameter_count() {
    let slip = SweepSpec::paper(FamilyName::Slip, 1e-10);
    assert!(run_sweep(&slip, &|| {}).is_err());
    let wrong = SweepSpec {
        params: vec![1.0],
        ..SweepSpec::paper(FamilyName::TunedQuartic, 1e-10)
    };
    assert!(run_sweep(&wrong, &|| {}).is_err());
}

#[test]
fn one_parameter_optimum_matches_a_fine_brute_force_scan() {
    let (td, model) = paper_touchdown();
    let mut ws = Workspace::new();
    let bracket = Bracket::new(-30.0, 10.0).unwrap();
    let opt = FamilyName::FreeSextic
        .entry()
        .optimize(
            &td,
            &model,
            &GaitOptions::new(1e-10),
            &[0.0],
            &[FreeParam { index: 0, bracket }],
            Objective::MaxForce,
            &OptimizeSettings::for_params(1),
            &mut ws,
        )
        .unwrap();
    let a_opt = opt.params[0];
    // Brute force: the whole bracket every 0.05, then every 0.0005 around the best point.
    let mut f = |a: f64| {
        FamilyName::FreeSextic
            .entry()
            .step_metrics(&td, &model, &[a], &quick(), &mut ws)
            .map(|m| m.max_force_n)
            .unwrap_or(f64::INFINITY)
    };
    let coarse = Grid::new(-30.0, 10.0, 0.05).unwrap();
    let (mut a_best, mut f_best) = (f64::NAN, f64::INFINITY);
    for a in coarse.values() {
        let v = f(a);
        if v < f_best {
            (a_best, f_best) = (a, v);
        }
    }
    let fine = Grid::new(a_best - 0.05, a_best + 0.05, 0.0005).unwrap();
    for a in fine.values() {
        let v = f(a);
        if v < f_best {
            (a_best, f_best) = (a, v);
        }
    }
    assert!(
        (a_opt - a_best).abs() < 1e-3,
        "optimiser a = {a_opt}, brute force a = {a_best}"
    );
    assert!(opt.value <= f_best + 1e-6, "{} vs {f_best}", opt.value);
    // docs/model.md: the paper's free sextic peaks at 1092.4 N.
    assert!((opt.value - 1092.4).abs() < 0.005 * 1092.4, "{}", opt.value);
    assert_eq!(opt.gait.max_force_n, opt.value);
    assert!(opt.gait.verification_error_m.unwrap() < 1e-6);
    // The existing Table 1 helper agrees.
    let (a_table, _) = pmb::studies::paper::free_sextic_min_max_force(
        &td,
        &model,
        &GaitOptions::new(1e-10),
        (-30.0, 10.0),
        41,
        1e-4,
        &mut ws,
    )
    .unwrap();
    assert!((a_table - a_opt).abs() < 1e-3, "{a_table} vs {a_opt}");
}

#[test]
fn two_parameter_optimum_beats_its_one_parameter_subfamily_and_a_grid() {
    let (td, model) = paper_touchdown();
    let mut ws = Workspace::new();
    let free = [
        FreeParam {
            index: 0,
            bracket: Bracket::new(-2000.0, 1000.0).unwrap(),
        },
        FreeParam {
            index: 1,
            bracket: Bracket::new(-60.0, 100.0).unwrap(),
        },
    ];
    let opt = optimize_family::<OcticSextic>(
        &td,
        &model,
        &GaitOptions::new(1e-10),
        &[0.0, 0.0],
        &free,
        Objective::MaxForce,
        &OptimizeSettings::for_params(2),
        &mut ws,
    )
    .unwrap();
    // At a = 0 the family is the free sextic: the free sextic's optimum is a feasible point.
    let sextic = FamilyName::FreeSextic
        .entry()
        .optimize(
            &td,
            &model,
            &GaitOptions::new(1e-10),
            &[0.0],
            &[FreeParam {
                index: 0,
                bracket: Bracket::new(-30.0, 10.0).unwrap(),
            }],
            Objective::MaxForce,
            &OptimizeSettings::for_params(1),
            &mut ws,
        )
        .unwrap();
    let at_sextic = pmb::studies::step_metrics::<OcticSextic>(
        &td,
        &model,
        &[0.0, sextic.params[0]],
        &quick(),
        &mut ws,
    )
    .unwrap();
    assert!((at_sextic.max_force_n - sextic.value).abs() < 1e-6 * sextic.value);
    assert!(
        opt.value <= sextic.value + 1e-6,
        "{} vs {}",
        opt.value,
        sextic.value
    );
    // No point of a 21 x 21 grid over the box, nor of a fine grid around the answer, is better.
    let mut f = |a: f64, e: f64| {
        pmb::studies::step_metrics::<OcticSextic>(&td, &model, &[a, e], &quick(), &mut ws)
            .map(|m| m.max_force_n)
            .unwrap_or(f64::INFINITY)
    };
    for i in 0..=20 {
        for j in 0..=20 {
            let a = -2000.0 + 150.0 * i as f64;
            let e = -60.0 + 8.0 * j as f64;
            assert!(
                f(a, e) >= opt.value - 1e-6,
                "({a}, {e}) beats {}",
                opt.value
            );
        }
    }
    let (a0, e0) = (opt.params[0], opt.params[1]);
    for i in -3..=3 {
        for j in -3..=3 {
            let (a, e) = (a0 + 0.5 * i as f64, e0 + 0.02 * j as f64);
            if free[0].bracket.contains(a) && free[1].bracket.contains(e) {
                assert!(
                    f(a, e) >= opt.value - 1e-6,
                    "({a}, {e}) beats {}",
                    opt.value
                );
            }
        }
    }
}

#[test]
fn hump_threshold_matches_the_hump_counts_on_a_fine_grid() {
    let (td, model) = paper_touchdown();
    let mut ws = Workspace::new();
    let r = scan_param(
        &FamilyName::FreeSextic.entry(),
        &td,
        &model,
        &quick(),
        &[0.0],
        "a",
        &Grid::new(-30.0, 10.0, 2.0).unwrap(),
        &mut ws,
    )
    .unwrap();
    assert_eq!(r.transitions.len(), 1, "{:?}", r.transitions);
    let t = *r.threshold().unwrap();
    assert!(t.double_below);
    assert!(t.bracket.0 <= t.value && t.value <= t.bracket.1);
    // Below the threshold double-hump, above single-hump (docs/model.md).
    let first = r.rows.first().unwrap().outcome.unwrap();
    let last = r.rows.last().unwrap().outcome.unwrap();
    assert_eq!((first.humps, last.humps), (2, 1));
    // The hump counter on a fine grid of a: the count flips from 2 to 1 exactly once, between
    // neighbouring grid points, next to the located root (the counter needs the dip to be
    // 1e-6 m g deep, so its flip may lie a few grid steps below the root, never above).
    let h = 0.01;
    let grid = Grid::new(t.value - 0.5, t.value + 0.5, h).unwrap().values();
    let humps: Vec<usize> = grid
        .iter()
        .map(|&a| {
            FamilyName::FreeSextic
                .entry()
                .step_metrics(&td, &model, &[a], &quick(), &mut ws)
                .unwrap()
                .humps
        })
        .collect();
    let flips: Vec<usize> = (1..humps.len())
        .filter(|&k| humps[k] != humps[k - 1])
        .collect();
    assert_eq!(flips.len(), 1, "{humps:?}");
    let k = flips[0];
    assert_eq!((humps[k - 1], humps[k]), (2, 1));
    let (below, above) = (grid[k - 1], grid[k]);
    assert!(
        above <= t.value + h && below >= t.value - 0.1,
        "counted flip between {below} and {above}, root at {}",
        t.value
    );
}

#[test]
fn scan_without_transition_says_why() {
    let (td, model) = paper_touchdown();
    let mut ws = Workspace::new();
    let r = scan_param(
        &FamilyName::FreeSextic.entry(),
        &td,
        &model,
        &quick(),
        &[0.0],
        "a",
        &Grid::new(0.0, 10.0, 5.0).unwrap(),
        &mut ws,
    )
    .unwrap();
    assert!(r.threshold().is_none());
    assert!(r.no_transition_reason.unwrap().contains("single-hump"));
    assert!(
        scan_param(
            &FamilyName::FreeSextic.entry(),
            &td,
            &model,
            &quick(),
            &[0.0],
            "q",
            &Grid::new(0.0, 1.0, 1.0).unwrap(),
            &mut ws
        )
        .is_err()
    );
}

#[test]
fn slip_fit_beats_its_neighbours_and_the_tuned_quartic() {
    let (td, model) = paper_touchdown();
    let mut ws = Workspace::new();
    let opts = GaitOptions::new(1e-10);
    let cmp = tuned_quartic_vs_slip(&td, &model, &opts.stance, &mut ws).unwrap();
    assert!(cmp.converged);
    let reference = &cmp.reference;
    assert_eq!(reference.x.len(), DEFAULT_SAMPLES);
    // The samples start at the touch-down and end at the SLIP's (mirrored) take-off.
    assert!((reference.x[0] - td.x0).abs() < 1e-12 && (reference.y[0] - td.y0).abs() < 1e-12);
    assert!((reference.x[DEFAULT_SAMPLES - 1] + td.x0).abs() < 1e-6);
    // The tuned quartic is the free sextic at a = 0.
    let at0 = path_distance(&FreeSextic::fit(&td, &model, &[0.0]).unwrap(), reference);
    assert!((at0.rms_m - cmp.tuned_quartic.rms_m).abs() < 1e-12);
    let rms = |a: f64| path_distance(&FreeSextic::fit(&td, &model, &[a]).unwrap(), reference).rms_m;
    let a = cmp.free_sextic_a;
    assert!(cmp.free_sextic.rms_m <= cmp.tuned_quartic.rms_m);
    for da in [-1e-2, -1e-4, 1e-4, 1e-2] {
        assert!(rms(a + da) >= cmp.free_sextic.rms_m, "a = {a} + {da}");
    }
    // Distances are millimetres, not metres or microns (the paper: "close").
    assert!(cmp.tuned_quartic.max_m > 1e-5 && cmp.tuned_quartic.max_m < 2e-2);
    // Two parameters fit at least as well as one (the free sextic is the octic at a = 0).
    let reference = slip_reference(&td, &model, &opts.stance, DEFAULT_SAMPLES, &mut ws).unwrap();
    let fit = fit_to_path::<OcticSextic>(
        &td,
        &model,
        &[0.0, 0.0],
        &[0, 1],
        &reference,
        &LeastSquaresSettings::default(),
    )
    .unwrap();
    assert!(fit.converged);
    assert!(fit.distance.rms_m <= cmp.free_sextic.rms_m * (1.0 + 1e-9));
    // And the free sextic's gait at its best-fitting a is feasible.
    assert!(pmb_gait::<FreeSextic>(&td, &model, &[a], &opts, &mut ws).is_ok());
}
