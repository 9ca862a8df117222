//! Run-time families against their compiled twins: each of the paper's six declarations read
//! from `examples/families/*.family` gives its Table 1 row to 1e-12 relative (the same
//! lowering, so in fact to the bit), and families not in the paper (`examples/my_pmb.rs`'s
//! octic and cosine bump) declared both ways agree over a range of parameters and touch-downs.

use super::{PMB_FAMILIES, reference};
use pmb::gait::{Gait, GaitOptions, run};
use pmb::runtime::Family as RuntimeFamily;
use pmb_core::Family;
use pmb_core::model::FittedPath;
use pmb_core::stance::Workspace;
use pmb_core::{Model, TouchDown};
use std::path::PathBuf;

pmb::family! {
    /// `y = k x^8 + a x^4 + b x^2 + c`: `k` free (1/m^7), `a, b, c` fitted by position, velocity
    /// and acceleration (zero leg force at touch-down); the tuned quartic at `k = 0`.
    pub Octic {
        path: y = k*x^8 + a*x^4 + b*x^2 + c,
        unknowns: a, b, c,
        params: k = 0.0,
        fit: position, velocity, acceleration,
    }
}

pmb::family! {
    /// `y = c - h cos(w x)`, even in x: the wave number `w` free (1/m), `c, h` fitted by position
    /// and velocity.
    pub CosineBump {
        path: y = c - h*cos(w*x),
        unknowns: c, h,
        params: w = 2.0,
        fit: position, velocity,
    }
}

fn family_file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("examples/families/{name}.family"))
}

fn runtime(name: &str) -> RuntimeFamily {
    RuntimeFamily::from_file(&family_file(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// Every number of a gait report, named.
fn numbers(g: &Gait) -> Vec<(String, f64)> {
    let mut v: Vec<(String, f64)> = [
        ("start_force_n", g.start_force_n),
        ("mid_force_n", g.mid_force_n),
        ("max_force_n", g.max_force_n),
        ("max_force_time_s", g.max_force_time_s),
        ("end_force_n", g.end_force_n),
        ("stance_time_s", g.stance_time_s),
        ("cot", g.cot),
        ("work_j", g.work_j),
        ("signed_work_j", g.signed_work_j),
        ("step_length_m", g.step_length_m),
        ("flight_time_s", g.flight_time_s),
        ("average_speed_mps", g.average_speed_mps),
        ("peak_power_w", g.peak_power_w),
        ("max_friction_ratio", g.max_friction_ratio),
        ("vertical_impulse_ns", g.vertical_impulse_ns),
        ("horizontal_impulse_ns", g.horizontal_impulse_ns),
        ("humps", g.humps as f64),
        (
            "verification_error_m",
            g.verification_error_m.unwrap_or(-1.0),
        ),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    v.extend(g.coefficients.iter().cloned());
    v.extend(g.params.iter().cloned());
    v
}

/// The two reports agree to `tol` relative in every number (absolutely near zero).
fn assert_same(what: &str, a: &Gait, b: &Gait, tol: f64) {
    let (na, nb) = (numbers(a), numbers(b));
    assert_eq!(na.len(), nb.len(), "{what}");
    for ((ka, va), (kb, vb)) in na.iter().zip(&nb) {
        assert_eq!(ka, kb, "{what}");
        let scale = va.abs().max(vb.abs()).max(1e-300);
        assert!(
            (va - vb).abs() <= tol * scale || (va - vb).abs() < 1e-300,
            "{what}: {ka} {va:e} vs {vb:e} (rel {:e})",
            (va - vb).abs() / scale
        );
    }
    assert_eq!(a.profile, b.profile, "{what}");
    assert_eq!(a.periodic, b.periodic, "{what}");
    assert_eq!(a.planner, b.planner, "{what}");
}

#[test]
fn each_paper_file_gives_its_compiled_twins_table1_row() {
    let (td, model, opts) = reference();
    let mut ws = Workspace::new();
    let rows = pmb::studies::paper::table1(&td, &model, &opts, &mut ws).unwrap();
    for (fam, row) in PMB_FAMILIES.iter().zip(&rows) {
        let name = fam.as_str();
        let rt = runtime(name);
        assert_eq!(rt.cli_name(), name);
        // The row's parameters (the free sextic's min-max-force `a`; none for the others).
        let params: Vec<f64> = row.params.iter().map(|(_, v)| *v).collect();
        let g = rt
            .handle()
            .gait(&td, &model, &params, &opts, &mut ws)
            .unwrap();
        assert_same(name, &g, row, 1e-12);
        assert_eq!(g.family, row.family);
        // And in time, the other planner.
        let time = GaitOptions {
            planner: pmb::gait::Planner::Time,
            ..opts
        };
        let a = fam.gait(&td, &model, &params, &time, &mut ws).unwrap();
        let b = rt
            .handle()
            .gait(&td, &model, &params, &time, &mut ws)
            .unwrap();
        assert_same(&format!("{name} (time)"), &b, &a, 1e-12);
    }
}

/// Fits, paths and dynamics at a spread of points: the run-time values are the compiled
/// ones to the last bit (the same lowering, operation for operation).
fn assert_bitwise<F: Family>(rt: RuntimeFamily, params: &[f64], td: &TouchDown, model: &Model) {
    let c = F::fit(td, model, params).unwrap();
    let r = rt.fit(td, model, params).unwrap();
    assert_eq!(
        FittedPath::coefficients(&c),
        r.coefficients(),
        "{}",
        F::NAME
    );
    assert_eq!(FittedPath::params(&c), r.params());
    for k in 0..=20 {
        let x = td.x0 * (1.0 - 0.1 * f64::from(k));
        let xd = td.vx0 * (1.0 + 0.01 * f64::from(k));
        assert_eq!(
            FittedPath::path(&c, x),
            r.path(x),
            "{} path at {x}",
            F::NAME
        );
        assert_eq!(
            FittedPath::dynamics(&c, x, xd, model),
            r.dynamics(x, xd, model)
        );
        assert_eq!(
            FittedPath::dynamics_partials(&c, x, xd, model),
            r.dynamics_partials(x, xd, model)
        );
    }
}

#[test]
fn families_not_in_the_paper_agree_declared_both_ways() {
    let (td, model, opts) = reference();
    let others = [
        TouchDown::new(14f64.to_radians(), 2.5, -0.3, &model).unwrap(),
        TouchDown::new(22f64.to_radians(), 4.0, -0.8, &model).unwrap(),
    ];
    let (octic, cosine) = (runtime("octic"), runtime("cosine-bump"));
    assert_eq!(
        (octic.name(), octic.cli_name(), octic.param_names()),
        ("Octic", "octic", &["k"][..])
    );
    let mut ws = Workspace::new();
    for t in std::iter::once(&td).chain(&others) {
        for k in [0.0, -40.0, 25.0] {
            assert_bitwise::<Octic>(octic, &[k], t, &model);
            let c = run(
                &Octic::fit(t, &model, &[k]).unwrap(),
                t,
                &model,
                &opts,
                &mut ws,
            );
            let r = run(
                &octic.fit(t, &model, &[k]).unwrap(),
                t,
                &model,
                &opts,
                &mut ws,
            );
            match (c, r) {
                (Ok(c), Ok(r)) => assert_same(&format!("octic k={k}"), &r, &c, 1e-12),
                (Err(c), Err(r)) => assert_eq!(c.to_string(), r.to_string()),
                (c, r) => panic!("octic k={k}: {c:?} vs {r:?}"),
            }
        }
        for w in [2.0, 0.5, 3.0] {
            assert_bitwise::<CosineBump>(cosine, &[w], t, &model);
        }
    }
    // The octic at k = 0 is the tuned quartic.
    let q = runtime("tuned-quartic").fit(&td, &model, &[]).unwrap();
    let o = octic.fit(&td, &model, &[0.0]).unwrap();
    assert_eq!(q.coefficients(), o.coefficients());
    // The cosine bump's gait through the handle, verified.
    let g = cosine
        .handle()
        .gait(&td, &model, &[2.0], &opts, &mut ws)
        .unwrap();
    assert!(g.verification_error_m.is_some_and(|e| e < 1e-6), "{g:?}");
    assert_eq!(g.family, "cosine-bump");
}

#[test]
fn fit_errors_are_the_generated_fits() {
    let model = Model::PAPER;
    let circle = runtime("circle");
    // A horizontal touch-down velocity: no tangent circle; the same error both ways.
    let td = TouchDown::new(0.3, 3.0, 0.0, &model).unwrap();
    let c = pmb_generated::Circle::fit(&td, &model, &[]).unwrap_err();
    let r = circle.fit(&td, &model, &[]).unwrap_err();
    assert_eq!(c, r);
    // Parameter checks.
    let octic = runtime("octic");
    assert_eq!(
        octic.fit(&td, &model, &[]).unwrap_err(),
        Octic::fit(&td, &model, &[]).unwrap_err()
    );
    assert_eq!(
        octic.fit(&td, &model, &[f64::INFINITY]).unwrap_err(),
        Octic::fit(&td, &model, &[f64::INFINITY]).unwrap_err()
    );
}

#[test]
fn declarations_over_the_run_time_limits_are_refused_at_the_name() {
    let names: Vec<String> = (0..9).map(|k| format!("a{k}")).collect();
    let terms: Vec<String> = names
        .iter()
        .enumerate()
        .map(|(k, n)| format!("{n}*x^{k}"))
        .collect();
    let text = format!(
        "pub Big {{ path: y = {}, unknowns: {}, fit: {}, end: force_zero }}",
        terms.join(" + "),
        names.join(", "),
        (0..9)
            .map(|k| format!("y({:?}) = 1", -0.5 + 0.1 * f64::from(k)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let e = RuntimeFamily::parse(&text).unwrap_err();
    assert_eq!(e.items().len(), 1, "{e}");
    assert!(
        e.items()[0]
            .message
            .starts_with("a run-time family may have at most 8 unknowns"),
        "{e}"
    );
    assert_eq!(&text[e.items()[0].bytes.clone()], "a8");
}

/// The take-off quintic read from its file (`end: x = <expr>`): each fit evaluates the end as
/// the compiled fit does, so the planners get `StanceEnd::AtX(r0 sin(theta1))` and both give
/// the compiled family's gait, at the mirrored take-off and at two solved asymmetric ones.
#[test]
fn an_expression_end_is_evaluated_by_the_fit_as_compiled() {
    use pmb::families::TakeoffQuintic;
    use pmb::gait::Planner;
    use pmb::takeoff::{TakeoffTarget, solve_theta1};
    use pmb_core::StanceEnd;
    let (td, model, opts) = reference();
    let rt = runtime("takeoff-quintic");
    assert_eq!(rt.end(), TakeoffQuintic::END);
    assert_eq!(rt.param_names(), TakeoffQuintic::PARAMS);
    let mut ws = Workspace::new();
    let mut solved = |vx_mps: f64, vy_mps: f64| {
        let target = TakeoffTarget { vx_mps, vy_mps };
        let s = solve_theta1::<TakeoffQuintic>(&td, &model, target, &opts, &mut ws).unwrap();
        [s.theta1_rad, vx_mps, vy_mps]
    };
    let cases = [
        [td.theta0, td.vx0, -td.vy0],
        solved(3.05, 0.55),
        solved(2.9, 0.45),
    ];
    for params in cases {
        let c = TakeoffQuintic::fit(&td, &model, &params).unwrap();
        let r = rt.fit(&td, &model, &params).unwrap();
        assert_eq!(r.end(), FittedPath::end(&c), "{params:?}");
        // Closed form: at touch-down sqrt(x0^2 + y0^2) is the leg length r0.
        let StanceEnd::AtX(x1) = r.end() else {
            panic!("{:?}", r.end())
        };
        assert!(
            (x1 - model.leg_length * params[0].sin()).abs() < 1e-14,
            "{x1}"
        );
        assert_bitwise::<TakeoffQuintic>(rt, &params, &td, &model);
        for planner in Planner::ALL {
            let o = GaitOptions { planner, ..opts };
            let a = run(&c, &td, &model, &o, &mut ws).unwrap();
            let b = run(&r, &td, &model, &o, &mut ws).unwrap();
            assert_same(&format!("{params:?} {}", planner.as_str()), &b, &a, 1e-12);
            assert_eq!(b.takeoff, a.takeoff);
        }
    }
    // Through the handle, as `--family-file` runs it.
    let g = rt
        .handle()
        .gait(&td, &model, &cases[1], &opts, &mut ws)
        .unwrap();
    assert!((g.takeoff.vx - 3.05).abs() < 1e-9 && (g.takeoff.vy - 0.55).abs() < 1e-9);
}

/// An end expression that is not finite at the fit is a fit error naming the expression; one
/// that reads an unknown is refused when the text is parsed.
#[test]
fn a_bad_end_expression_is_a_clear_error() {
    let (td, model, _) = reference();
    let fam = RuntimeFamily::parse(
        "pub LnEnd { path: y = a*x^3 + b*x^2 + c, unknowns: a, b, c, params: k = 1.3, \
         fit: position, velocity, acceleration, end: x = ln(k) }",
    )
    .unwrap();
    let ok = fam.fit(&td, &model, &[1.3]).unwrap();
    assert_eq!(ok.end(), pmb_core::StanceEnd::AtX(1.3f64.ln()));
    for k in [-1.0, 0.0] {
        let e = fam.fit(&td, &model, &[k]).unwrap_err();
        let text = e.to_string();
        assert!(
            text.starts_with("LnEnd: the stance end `x = ln(k)` is not finite"),
            "{text}"
        );
        let g = fam.handle().gait(
            &td,
            &model,
            &[k],
            &GaitOptions::default(),
            &mut Workspace::new(),
        );
        assert_eq!(g.unwrap_err().kind(), pmb::gait::GaitError::from(e).kind());
    }
    let e = RuntimeFamily::parse(
        "pub UnknownEnd { path: y = a*x^3 + b*x^2 + c, unknowns: a, b, c, \
         fit: position, velocity, acceleration, end: x = a + 0.1 }",
    )
    .unwrap_err();
    assert_eq!(e.items().len(), 1, "{e}");
    assert!(e.items()[0].message.contains('a'), "{e}");
}

pmb::family! {
    /// The circle's arc scaled by `k` in height, `y = c - k sqrt(R^2 - x^2)`: still
    /// triangular (velocity holds `R` once, then position `c`), with a parameter in the
    /// candidates.
    pub ScaledArc {
        path: y = c - k*sqrt(R^2 - x^2),
        unknowns: c, R,
        params: k = 1.0,
        fit: position, velocity,
        guess: c = y0, R = -1.01*x0,
        require: R > 0,
    }
}

const SCALED_ARC: &str = "ScaledArc { path: y = c - k*sqrt(R^2 - x^2), unknowns: c, R, params: k = 1.0, \
    fit: position, velocity, guess: c = y0, R = -1.01*x0, require: R > 0 }";

#[test]
fn a_closed_form_family_with_a_parameter_agrees_declared_both_ways() {
    use pmb_core::FitKind;
    let model = Model::PAPER;
    let rt = RuntimeFamily::parse(SCALED_ARC).unwrap();
    assert_eq!(rt.fit_kind(), FitKind::ClosedForm);
    assert_eq!(ScaledArc::FIT_KIND, FitKind::ClosedForm);
    let td = reference().0;
    for k in [0.5, 1.0, 2.0] {
        assert_bitwise::<ScaledArc>(rt, &[k], &td, &model);
        // The closed form by hand: k x0 / s = vy0 / vx0 with s = sqrt(R^2 - x0^2).
        let s = k * td.x0 * td.vx0 / td.vy0;
        let fam = ScaledArc::fit(&td, &model, &[k]).unwrap();
        let (c, r) = (td.y0 + k * s, (s * s + td.x0 * td.x0).sqrt());
        assert!((fam.c() - c).abs() <= 1e-15 * c && (fam.R() - r).abs() <= 1e-15 * r);
        let mut res = [0.0; 2];
        fam.residuals(&td, &model, &mut res);
        assert!(res.iter().all(|v| v.abs() < 1e-14), "{res:?}");
    }
}

#[test]
fn the_run_time_circle_fits_in_closed_form_as_compiled() {
    use pmb_core::FitKind;
    let model = Model::PAPER;
    let circle = runtime("circle");
    assert_eq!(circle.fit_kind(), FitKind::ClosedForm);
    assert_eq!(pmb_generated::Circle::FIT_KIND, FitKind::ClosedForm);
    // The same tapes' lowering as the emitted code: the same coefficients to the bit, and
    // so the same paths and dynamics, over a spread of touch-downs (steep ones included).
    for (deg, vx0, vy0) in [
        (17.83, 3.0, -0.5),
        (5.0, 1.0, -4.0),
        (40.0, 6.0, -0.05),
        (25.0, 3.0, -40.0),
    ] {
        let td = TouchDown::new(f64::to_radians(deg), vx0, vy0, &model).unwrap();
        assert_bitwise::<pmb_generated::Circle>(circle, &[], &td, &model);
    }
    // The guess orders the roots and `require` refuses the wrong one, at run time too.
    let negative = RuntimeFamily::parse(
        "NegativeCircle { path: y = c - sqrt(R^2 - x^2), unknowns: c, R, fit: position, velocity, \
         guess: c = y0 + 2*sqrt(x0^2 + y0^2), R = -2*sqrt(x0^2 + y0^2), require: R > 0 }",
    )
    .unwrap();
    let free = RuntimeFamily::parse(
        "FreeCircle { path: y = c - sqrt(R^2 - x^2), unknowns: c, R, fit: position, velocity, \
         guess: c = y0 + 2*sqrt(x0^2 + y0^2), R = -2*sqrt(x0^2 + y0^2) }",
    )
    .unwrap();
    let coupled = RuntimeFamily::parse(
        "CoupledCircle { path: y = c - sqrt(R^2 - x^2), unknowns: c, R, \
         fit: y(x0) = y0, y(x0) + dy(x0) = y0 + vy0/vx0, guess: c = y0, R = -1.01*x0, require: R > 0 }",
    )
    .unwrap();
    assert_eq!(coupled.fit_kind(), FitKind::Newton);
    let td = reference().0;
    let good = pmb_generated::Circle::fit(&td, &model, &[]).unwrap();
    let good = FittedPath::coefficients(&good).to_vec();
    assert_eq!(negative.fit(&td, &model, &[]).unwrap().coefficients(), good);
    let r = free.fit(&td, &model, &[]).unwrap();
    assert_eq!(r.coefficients(), [good[0], -good[1]]);
    let r = coupled.fit(&td, &model, &[]).unwrap();
    for (a, b) in r.coefficients().iter().zip(&good) {
        assert!(
            (a - b).abs() <= 1e-12 * b.abs(),
            "Newton {a} vs closed form {b}"
        );
    }
}

/// The design partials a run-time family's tapes give (`path_partials`, `design_sensitivity`)
/// are its compiled twin's: the same plan, lowered the same way, solved by the same linear
/// solve (to 1e-13 relative), for a family with a parameter and for the circle's closed form.
#[test]
fn run_time_design_partials_are_the_compiled_ones() {
    fn check<F: Family>(file: &str, params: &[f64]) {
        let (td, model, _) = reference();
        let compiled = F::fit(&td, &model, params).unwrap();
        let declared = runtime(file).fit(&td, &model, params).unwrap();
        let n = F::UNKNOWNS.len() + F::PARAMS.len();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * a.abs().max(b.abs()).max(1e-300);
        for x in [td.x0, -0.1, 0.0, 0.2] {
            let (mut a, mut b) = (vec![Default::default(); n], vec![Default::default(); n]);
            assert!(FittedPath::path_partials(&compiled, x, &mut a));
            assert!(declared.path_partials(x, &mut b));
            assert_eq!(a, b, "{file}: path partials at x = {x}");
        }
        let cols = F::PARAMS.len() + 4;
        let (mut a, mut b) = (
            vec![0.0; F::UNKNOWNS.len() * cols],
            vec![0.0; F::UNKNOWNS.len() * cols],
        );
        FittedPath::design_sensitivity(&compiled, &td, &model, &mut a)
            .unwrap()
            .unwrap();
        declared
            .design_sensitivity(&td, &model, &mut b)
            .unwrap()
            .unwrap();
        for (k, (x, y)) in a.iter().zip(&b).enumerate() {
            assert!(close(*x, *y), "{file}: sensitivity entry {k}: {x} vs {y}");
        }
    }
    check::<pmb::families::FreeSextic>("free-sextic", &[-12.0]);
    check::<pmb::families::Circle>("circle", &[]);
    check::<pmb::families::TunedQuartic>("tuned-quartic", &[]);
}
