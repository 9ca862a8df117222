//! Generated fits against docs/model.md's closed forms, the zero start force of the
//! acceleration-fitted families, residuals at the fit, the free sextic's sensitivity, the
//! constants, and the fit's errors.

use super::support::{others, reference};
use pmb_core::handwritten::HandTunedQuartic;
use pmb_core::{Family, FitError, FitKind, Model, StanceEnd, TouchDown};
use pmb_generated::{Circle, FreeSextic, Quadratic, Quartic, Sextic, TunedQuartic};

pmb_macros::family! {
    /// A degree-11 polynomial through twelve points 0.05 apart: ill-conditioned but
    /// independent conditions (issue 15: once refused as singular, at compile time and by
    /// the run-time solve).
    pub Undecic {
        path: y = a0*x^0 + a1*x^1 + a2*x^2 + a3*x^3 + a4*x^4 + a5*x^5 + a6*x^6 + a7*x^7 + a8*x^8 + a9*x^9 + a10*x^10 + a11*x^11,
        unknowns: a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11,
        fit: y(-0.55) = 0.90,
            y(-0.5) = 0.91,
            y(-0.45) = 0.92,
            y(-0.4) = 0.93,
            y(-0.35) = 0.94,
            y(-0.3) = 0.95,
            y(-0.25) = 0.96,
            y(-0.2) = 0.97,
            y(-0.15) = 0.98,
            y(-0.1) = 0.99,
            y(-0.05) = 1.00,
            y(0.0) = 1.01,
        end: force_zero,
    }
}

#[test]
fn twelve_distinct_points_fit_a_degree_11_polynomial() {
    let model = Model::PAPER;
    let td = reference().0;
    let fam = Undecic::fit(&td, &model, &[]).expect("independent conditions are solved");
    let mut r = [0.0; 12];
    fam.residuals(&td, &model, &mut r);
    assert!(r.iter().all(|v| v.abs() < 1e-9), "residuals {r:?}");
    for k in 0..12 {
        let x = -0.55 + 0.05 * f64::from(k);
        let y = fam.path(x).y;
        assert!(
            (y - (0.9 + 0.01 * f64::from(k))).abs() < 1e-9,
            "y({x}) = {y}"
        );
    }
}

fn touchdowns() -> Vec<TouchDown> {
    let mut v = vec![reference().0];
    v.extend(others());
    v
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1e-300)
}

/// `a x^n + b` by position and velocity, by hand: `a = s / (n x0^(n-1))`, `b = y0 - a x0^n`.
fn two_coefficient<F: Family>(n: i32) {
    let model = Model::PAPER;
    let mut worst = 0.0f64;
    for td in touchdowns() {
        let s = td.vy0 / td.vx0;
        let a = s / (f64::from(n) * td.x0.powi(n - 1));
        let b = td.y0 - a * td.x0.powi(n);
        let fam = F::fit(&td, &model, &[]).unwrap();
        let c = fam.coefficients();
        for (u, v) in c.iter().zip([a, b]) {
            worst = worst.max((u - v).abs() / v.abs());
            assert!(close(*u, v, 1e-12), "{}: {u} vs {v} at {td:?}", F::NAME);
        }
        let mut r = [0.0; 2];
        fam.residuals(&td, &model, &mut r);
        assert!(
            r.iter().all(|v| v.abs() < 1e-13),
            "{}: residuals {r:?}",
            F::NAME
        );
    }
    eprintln!(
        "{}: worst relative difference to the closed form {worst:.2e}",
        F::NAME
    );
}

#[test]
fn quadratic_quartic_sextic_closed_forms() {
    two_coefficient::<Quadratic>(2);
    two_coefficient::<Quartic>(4);
    two_coefficient::<Sextic>(6);
}

#[test]
fn circle_closed_form() {
    let model = Model::PAPER;
    for td in touchdowns() {
        let c = td.y0 + td.x0 * td.vx0 / td.vy0;
        let radius = (td.x0 / td.vy0) * td.speed();
        let fam = Circle::fit(&td, &model, &[]).unwrap();
        assert!(close(fam.c(), c, 1e-12), "c {} vs {c}", fam.c());
        assert!(close(fam.R(), radius, 1e-12), "R {} vs {radius}", fam.R());
        assert!(fam.R() > td.x0.abs(), "R^2 > x^2 over the stance");
        let mut r = [0.0; 2];
        fam.residuals(&td, &model, &mut r);
        assert!(r.iter().all(|v| v.abs() < 1e-13), "residuals {r:?}");
    }
}

#[test]
fn circle_without_vertical_velocity_fails_naming_the_family() {
    let model = Model::PAPER;
    let td = TouchDown::new(17.83f64.to_radians(), 3.0, 0.0, &model).unwrap();
    let err = Circle::fit(&td, &model, &[]).unwrap_err();
    assert!(err.to_string().starts_with("Circle:"), "{err}");
}

#[test]
fn tuned_quartic_closed_form_and_zero_start_force() {
    let model = Model::PAPER;
    for td in touchdowns() {
        let fam = TunedQuartic::fit(&td, &model, &[]).unwrap();
        let hand = HandTunedQuartic::closed_form(&td, &model);
        for (u, v) in fam.coefficients().iter().zip(hand.coefficients()) {
            assert!(close(*u, *v, 1e-12), "{u} vs {v}");
        }
        let f0 = fam.dynamics(td.x0, td.vx0, &model).force;
        assert!(f0.abs() < 1e-9 * model.weight(), "start force {f0}");
        let mut r = [0.0; 3];
        fam.residuals(&td, &model, &mut r);
        assert!(r.iter().all(|v| v.abs() < 1e-12), "residuals {r:?}");
    }
}

#[test]
fn free_sextic_zero_start_force_for_any_a() {
    let model = Model::PAPER;
    for td in touchdowns() {
        for a in [-30.0, -12.5, -3.0, 0.0, 2.0, 10.0] {
            let fam = FreeSextic::fit(&td, &model, &[a]).unwrap();
            assert_eq!(fam.a(), a);
            let f0 = fam.dynamics(td.x0, td.vx0, &model).force;
            assert!(
                f0.abs() < 1e-9 * model.weight(),
                "a = {a}: start force {f0}"
            );
            let mut r = [0.0; 3];
            fam.residuals(&td, &model, &mut r);
            assert!(
                r.iter().all(|v| v.abs() < 1e-12),
                "a = {a}: residuals {r:?}"
            );
        }
        // a = 0 is the tuned quartic's family.
        let fs = FreeSextic::fit(&td, &model, &[0.0]).unwrap();
        let tq = TunedQuartic::fit(&td, &model, &[]).unwrap();
        for (u, v) in fs.coefficients().iter().zip(tq.coefficients()) {
            assert!(close(*u, *v, 1e-12), "{u} vs {v}");
        }
    }
}

#[test]
fn free_sextic_sensitivity_against_differences_of_the_fit() {
    let model = Model::PAPER;
    let mut worst = 0.0f64;
    for td in touchdowns() {
        for a in [-20.0, -5.0, 0.0, 7.0] {
            let fam = FreeSextic::fit(&td, &model, &[a]).unwrap();
            let mut s = [0.0; 3];
            fam.coef_sensitivity(&td, &model, &mut s).unwrap();
            let h = 1e-3;
            let up = FreeSextic::fit(&td, &model, &[a + h]).unwrap();
            let dn = FreeSextic::fit(&td, &model, &[a - h]).unwrap();
            for (i, si) in s.iter().enumerate() {
                let fd = (up.coefficients()[i] - dn.coefficients()[i]) / (2.0 * h);
                let rel = (si - fd).abs() / fd.abs().max(1e-12);
                worst = worst.max(rel);
                // The coefficients are linear in a: differences are exact to rounding.
                assert!(rel < 1e-7, "a = {a}: d coef{i}/da {si} vs {fd}");
            }
        }
    }
    eprintln!("FreeSextic: coef_sensitivity vs differences of the fit, worst {worst:.2e}");
    let (td, model) = reference();
    let fam = TunedQuartic::fit(&td, &model, &[]).unwrap();
    assert_eq!(fam.coef_sensitivity(&td, &model, &mut []), Ok(()));
}

#[test]
fn constants() {
    // Decided symbolically by the macro: p(-x) = p(x) for all six.
    const {
        assert!(Circle::EVEN && Quadratic::EVEN && Quartic::EVEN && Sextic::EVEN);
        assert!(TunedQuartic::EVEN && FreeSextic::EVEN);
    }
    // The circle's conditions are triangular (velocity holds R once, then position c once).
    assert_eq!(Circle::FIT_KIND, FitKind::ClosedForm);
    assert_eq!(CoupledCircle::FIT_KIND, FitKind::Newton);
    for kind in [
        Quadratic::FIT_KIND,
        Quartic::FIT_KIND,
        Sextic::FIT_KIND,
        TunedQuartic::FIT_KIND,
        FreeSextic::FIT_KIND,
    ] {
        assert_eq!(kind, FitKind::Linear);
    }
    assert_eq!(TunedQuartic::END, StanceEnd::MirrorPoint);
    assert_eq!(TunedQuartic::NAME, "TunedQuartic");
    assert_eq!(TunedQuartic::PATH, "a*x^4 + b*x^2 + c");
    assert_eq!(Circle::PATH, "c - sqrt(R^2 - x^2)");
    assert_eq!(FreeSextic::PATH, "a*x^6 + b*x^4 + c*x^2 + d");
    assert_eq!(TunedQuartic::UNKNOWNS, ["a", "b", "c"]);
    assert_eq!(FreeSextic::UNKNOWNS, ["b", "c", "d"]);
    assert_eq!(FreeSextic::PARAMS, ["a"]);
    assert_eq!(FreeSextic::PARAM_DEFAULTS, [0.0]);
    assert_eq!(FreeSextic::default_params(), [0.0]);
    assert!(Quadratic::PARAMS.is_empty() && Quadratic::PARAM_DEFAULTS.is_empty());
}

#[test]
fn fit_refuses_bad_parameters() {
    let (td, model) = reference();
    let err = FreeSextic::fit(&td, &model, &[]).unwrap_err();
    assert!(
        matches!(
            err,
            FitError::ParamCount {
                family: "FreeSextic",
                expected: 1,
                got: 0,
                ..
            }
        ),
        "{err:?}"
    );
    let err = FreeSextic::fit(&td, &model, &[f64::NAN]).unwrap_err();
    assert!(
        matches!(err, FitError::NonFiniteParam { name: "a", .. }),
        "{err:?}"
    );
    let err = Quadratic::fit(&td, &model, &[1.0]).unwrap_err();
    assert!(matches!(err, FitError::ParamCount { .. }), "{err:?}");
}

pmb_macros::family! {
    /// The circle started from the negative radius: of the closed form's two roots
    /// `R = ±(x0 / vy0) V` the guess prefers `R < 0`, which `require` refuses, so the other is
    /// taken.
    NegativeCircle {
        path: y = c - sqrt(R^2 - x^2),
        unknowns: c, R,
        fit: position, velocity,
        guess: c = y0 + 2*sqrt(x0^2 + y0^2), R = -2*sqrt(x0^2 + y0^2),
        require: R > 0,
    }
}

pmb_macros::family! {
    /// A nonlinear family without constraints, fitted by equations written out.
    WrittenCircle {
        path: y = c - sqrt(R^2 - x^2),
        unknowns: c, R,
        fit: y(x0) = y0, dy(x0) = vy0/vx0,
        guess: c = y0 + 2*sqrt(x0^2 + y0^2), R = -2*sqrt(x0^2 + y0^2),
    }
}

pmb_macros::family! {
    /// [`WrittenCircle`] guessed from the positive radius.
    PositiveWrittenCircle {
        path: y = c - sqrt(R^2 - x^2),
        unknowns: c, R,
        fit: y(x0) = y0, dy(x0) = vy0/vx0,
        guess: c = y0 + 2*sqrt(x0^2 + y0^2), R = 2*sqrt(x0^2 + y0^2),
    }
}

pmb_macros::family! {
    /// The circle's conditions, coupled so that neither holds one unknown alone (the second
    /// is the sum of position and velocity): not triangular, so damped Newton only. From
    /// the negative guess it lands on `R < 0`, which `require` refuses.
    CoupledCircle {
        path: y = c - sqrt(R^2 - x^2),
        unknowns: c, R,
        fit: y(x0) = y0, y(x0) + dy(x0) = y0 + vy0/vx0,
        guess: c = y0 + 2*sqrt(x0^2 + y0^2), R = -2*sqrt(x0^2 + y0^2),
        require: R > 0,
    }
}

pmb_macros::family! {
    /// [`CoupledCircle`] from the positive guess (Newton's only way to the `R > 0` root).
    CoupledPositiveCircle {
        path: y = c - sqrt(R^2 - x^2),
        unknowns: c, R,
        fit: y(x0) = y0, y(x0) + dy(x0) = y0 + vy0/vx0,
        guess: c = y0, R = -1.01*x0,
        require: R > 0,
    }
}

#[test]
fn the_guess_selects_the_closed_form_branch_and_require_refuses_the_wrong_one() {
    let (td, model) = reference();
    let good = Circle::fit(&td, &model, &[]).unwrap();
    // Nearest the negative guess is R < 0; refused by `require`, the other root is taken.
    let fam = NegativeCircle::fit(&td, &model, &[]).unwrap();
    assert_eq!(NegativeCircle::FIT_KIND, FitKind::ClosedForm);
    assert_eq!((fam.c(), fam.R()), (good.c(), good.R()));
    // Without the constraint the root nearest the guess is found: the same circle, R < 0.
    let fam = WrittenCircle::fit(&td, &model, &[]).unwrap();
    assert_eq!(WrittenCircle::FIT_KIND, FitKind::ClosedForm);
    assert!(close(fam.R(), -good.R(), 1e-14) && close(fam.c(), good.c(), 1e-14));
    // From the positive guess, R > 0.
    let fam = PositiveWrittenCircle::fit(&td, &model, &[]).unwrap();
    assert!(close(fam.R(), good.R(), 1e-14) && close(fam.c(), good.c(), 1e-14));
    // Newton from the negative guess (what the closed form's ordering follows) lands on
    // R < 0 too: the coupled declaration, Newton only, refuses it by `require`.
    let err = CoupledCircle::fit(&td, &model, &[]).unwrap_err();
    assert_eq!(
        err,
        FitError::Constraint {
            family: "CoupledCircle",
            constraint: "R > 0"
        }
    );
}

pmb_macros::family! {
    /// The circle with its centre height written `q^2`: two sign choices, four candidates
    /// `(±sqrt(c), ±R)`; the guess picks `q < 0`, `require` picks `R > 0`.
    SquaredCircle {
        path: y = q^2 - sqrt(R^2 - x^2),
        unknowns: q, R,
        fit: position, velocity,
        guess: q = -sqrt(y0), R = 1.01*x0,
        require: R > 0,
    }
}

#[test]
fn four_candidates_the_guess_and_require_choose() {
    const {
        assert!(matches!(SquaredCircle::FIT_KIND, FitKind::ClosedForm));
    }
    for td in std::iter::once(reference().0).chain(others()) {
        let model = Model::PAPER;
        let fam = SquaredCircle::fit(&td, &model, &[]).unwrap();
        let circle = Circle::fit(&td, &model, &[]).unwrap();
        assert!(
            close(fam.q(), -circle.c().sqrt(), 1e-14) && close(fam.R(), circle.R(), 1e-14),
            "{td:?}: {:?} vs c = {}, R = {}",
            fam.coefficients(),
            circle.c(),
            circle.R()
        );
    }
}

#[test]
fn conditions_that_are_not_triangular_stay_newton() {
    const {
        assert!(matches!(CoupledPositiveCircle::FIT_KIND, FitKind::Newton));
    }
    // The same circle by Newton on the coupled conditions, against the closed form.
    for td in std::iter::once(reference().0).chain(others()) {
        let model = Model::PAPER;
        let newton = CoupledPositiveCircle::fit(&td, &model, &[]).unwrap();
        let closed = Circle::fit(&td, &model, &[]).unwrap();
        assert!(
            close(newton.R(), closed.R(), 1e-12) && close(newton.c(), closed.c(), 1e-12),
            "{td:?}: Newton {:?}, closed form {:?}",
            newton.coefficients(),
            closed.coefficients()
        );
    }
}

#[test]
fn the_closed_form_circle_is_the_hand_written_circle() {
    use pmb_core::handwritten::circle_params;
    let model = Model::PAPER;
    let mut worst = 0.0f64;
    let mut steepest = f64::INFINITY;
    // Attack angles 5-40 deg, vx0 1-6 m/s, vy0 from -0.05 to -4 m/s (down to a velocity
    // 76 deg below the horizontal, where R - |x0| is under 3% of |x0|) and one at -40 m/s
    // (R - |x0| about 0.03% of |x0|).
    let vys = [-0.05, -0.2, -0.5, -1.0, -2.0, -4.0];
    for deg in [5.0, 12.0, 17.83, 25.0, 40.0] {
        for vx0 in [1.0, 3.0, 6.0] {
            for &vy0 in vys.iter().chain([-40.0].iter()) {
                let td = TouchDown::new(f64::to_radians(deg), vx0, vy0, &model).unwrap();
                let (c, r) = circle_params(&td).unwrap();
                let fam = Circle::fit(&td, &model, &[]).unwrap();
                for (got, want) in [(fam.c(), c), (fam.R(), r)] {
                    let rel = (got - want).abs() / want.abs();
                    worst = worst.max(rel);
                    assert!(rel <= 1e-14, "{td:?}: {got} vs {want} ({rel:.1e})");
                }
                steepest = steepest.min((r - td.x0.abs()) / td.x0.abs());
            }
        }
    }
    eprintln!(
        "closed-form circle vs circle_params: worst {worst:.1e}, smallest (R - |x0|)/|x0| {steepest:.1e}"
    );
    assert!(steepest < 1e-3);
    // A horizontal touch-down velocity: no circle. The candidates are not finite, the
    // Newton fallback finds no root: a clear fit error, as before the closed form.
    let td = TouchDown::new(0.3, 3.0, 0.0, &model).unwrap();
    assert!(circle_params(&td).is_err());
    let err = Circle::fit(&td, &model, &[]).unwrap_err();
    assert!(
        matches!(err, FitError::NoConvergence { family: "Circle", residual, .. } if residual.is_finite()),
        "{err:?}"
    );
}

/// The fit's acceptance rule and iteration cap are written once, in pmb-core's
/// `model::fit` (`ROOT_RTOL`, `MAX_ITERATIONS`, `sides_agree`, `accept_root`): the generated
/// code (`emit.rs`) and the run-time families (`src/runtime`) call them instead of repeating
/// `1e-10 (1 + |l| + |r|)` and `iterations: 100`.
#[test]
fn the_fit_rule_is_written_once() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut copies = Vec::new();
    for dir in [
        "pmb-macros/codegen/src",
        "src/runtime",
        "pmb-core/src/model",
    ] {
        for entry in std::fs::read_dir(root.join(dir)).expect("source folder reads") {
            let path = entry.expect("entry").path();
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let text = std::fs::read_to_string(&path).expect("source reads");
            let code = text.split("#[cfg(test)]").next().unwrap_or("");
            for (n, line) in code.lines().enumerate() {
                let line = line.split("//").next().unwrap_or("");
                let rule = line.contains("1e-10") && line.contains("abs()");
                let cap = line.contains("iterations: 100");
                let defined = line.contains("pub const ROOT_RTOL");
                if (rule || cap || line.contains("1e-10 *")) && !defined {
                    let file = path.strip_prefix(root).unwrap_or(&path).display();
                    copies.push(format!("{file}:{}: {}", n + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        copies.is_empty(),
        "the fit's constants written again:\n{}",
        copies.join("\n")
    );
}

/// `touchdown_sensitivity` (d coef / d(x0, y0, vx0, vy0)) against central differences of
/// the fit itself, each touch-down number moved alone (the fit reads them independently), on
/// a linear fit, the circle's closed form and the coupled circle's Newton solve.
#[test]
fn touchdown_sensitivity_matches_differences_of_the_fit() {
    fn check<F: Family>(params: &[f64]) {
        let (td, model) = reference();
        let fam = F::fit(&td, &model, params).unwrap();
        let n = F::UNKNOWNS.len();
        let mut s = vec![0.0; n * 4];
        fam.touchdown_sensitivity(&td, &model, &mut s)
            .expect("generated families provide it")
            .unwrap();
        let h = 1e-6;
        for k in 0..4 {
            let moved = |d: f64| {
                let mut t = td;
                match k {
                    0 => t.x0 += d,
                    1 => t.y0 += d,
                    2 => t.vx0 += d,
                    _ => t.vy0 += d,
                }
                F::fit(&t, &model, params).unwrap()
            };
            let (up, dn) = (moved(h), moved(-h));
            for i in 0..n {
                let fd = (up.coefficients()[i] - dn.coefficients()[i]) / (2.0 * h);
                let v = s[i * 4 + k];
                let scale = fd.abs().max(fam.coefficients()[i].abs()).max(1e-3);
                assert!(
                    (v - fd).abs() <= 1e-6 * scale,
                    "{}: d {}/d td[{k}]: {v} vs {fd}",
                    F::NAME,
                    F::UNKNOWNS[i]
                );
            }
        }
    }
    check::<FreeSextic>(&[-12.0]);
    check::<TunedQuartic>(&[]);
    check::<Quartic>(&[]);
    check::<Circle>(&[]);
    check::<CoupledPositiveCircle>(&[]);
}

/// `path_partials` (d/dz of p .. p'''' over the unknowns, then the parameters) against
/// central differences of `path` with one coefficient or parameter moved (`from_parts`), on a
/// path linear in them and on the circle, which is not.
#[test]
fn path_partials_match_differences_of_the_path() {
    let (td, model) = reference();
    let sextic = FreeSextic::fit(&td, &model, &[-12.0]).unwrap();
    let circle = Circle::fit(&td, &model, &[]).unwrap();
    let h = 1e-6;
    for x in [-0.3, -0.1, 0.0, 0.17, 0.29] {
        let mut out = [pmb_core::PathDerivs::default(); 4];
        assert!(sextic.path_partials(x, &mut out));
        let (c, a) = (
            <[f64; 3]>::try_from(sextic.coefficients()).unwrap(),
            [sextic.a()],
        );
        for (z, dz) in out.iter().enumerate() {
            let moved = |d: f64| {
                let (mut c, mut a) = (c, a);
                if z < 3 {
                    c[z] += d
                } else {
                    a[0] += d
                }
                FreeSextic::from_parts(c, a).path(x)
            };
            let (up, dn) = (moved(h), moved(-h));
            let fd = [
                up.y - dn.y,
                up.dy - dn.dy,
                up.d2y - dn.d2y,
                up.d3y - dn.d3y,
                up.d4y - dn.d4y,
            ]
            .map(|v| v / (2.0 * h));
            let got = [dz.y, dz.dy, dz.d2y, dz.d3y, dz.d4y];
            for (g, f) in got.iter().zip(fd) {
                assert!(
                    (g - f).abs() <= 1e-6 * f.abs().max(1.0),
                    "sextic z{z} at {x}: {g} vs {f}"
                );
            }
        }
        let mut out = [pmb_core::PathDerivs::default(); 2];
        assert!(circle.path_partials(x, &mut out));
        let c = <[f64; 2]>::try_from(circle.coefficients()).unwrap();
        for (z, dz) in out.iter().enumerate() {
            let moved = |d: f64| {
                let mut c = c;
                c[z] += d;
                Circle::from_parts(c, []).path(x)
            };
            let (up, dn) = (moved(h), moved(-h));
            let fd = [up.y - dn.y, up.dy - dn.dy, up.d2y - dn.d2y].map(|v| v / (2.0 * h));
            for (g, f) in [dz.y, dz.dy, dz.d2y].iter().zip(fd) {
                assert!(
                    (g - f).abs() <= 1e-6 * f.abs().max(1.0),
                    "circle z{z} at {x}: {g} vs {f}"
                );
            }
        }
    }
}
