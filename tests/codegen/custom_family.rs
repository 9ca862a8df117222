//! The family of `examples/custom_family.rs` (not in the paper: an even octic with two free
//! parameters), declared again here: fit residuals, zero start force, derivatives against
//! the interpreter and central differences, and the sensitivity in both parameters.

use super::derivatives::{Meters, check_point};
use super::snapshots::{family_tokens, root};
use super::support::{others, reference, runner};
use pmb_codegen::RuntimeFamily;
use pmb_core::{Family, FitKind, Model, TouchDown};
use proptest::test_runner::TestCaseError;

pmb_macros::family! {
    /// Even octic `y = a x^8 + b x^6 + c x^4 + d x^2 + e`: `a`, `b` free, `c, d, e` fitted
    /// by position, velocity and acceleration (zero leg force at touch-down).
    pub Octic {
        path: y = a*x^8 + b*x^6 + c*x^4 + d*x^2 + e,
        unknowns: c, d, e,
        params: a = 0.0, b = 0.0,
        fit: position, velocity, acceleration,
    }
}

fn runtime() -> RuntimeFamily {
    RuntimeFamily::from_tokens(family_tokens(&root().join("examples/custom_family.rs")))
        .expect("the example's declaration plans")
}

#[test]
fn same_declaration_as_the_example() {
    let example = family_tokens(&root().join("examples/custom_family.rs"));
    let here = family_tokens(&root().join("tests/codegen/custom_family.rs"));
    assert_eq!(example.to_string(), here.to_string());
}

#[test]
fn constants() {
    assert_eq!(Octic::PATH, "a*x^8 + b*x^6 + c*x^4 + d*x^2 + e");
    assert_eq!(Octic::PARAMS, ["a", "b"]);
    assert_eq!(Octic::PARAM_DEFAULTS, [0.0, 0.0]);
    const { assert!(Octic::EVEN) };
    assert_eq!(Octic::FIT_KIND, FitKind::Linear);
}

#[test]
fn fits_with_zero_residuals_and_zero_start_force() {
    let model = Model::PAPER;
    let mut tds = vec![reference().0];
    tds.extend(others());
    for td in tds {
        for params in [[0.0, 0.0], [0.0, -20.0], [150.0, -40.0], [-300.0, 60.0]] {
            let fam = Octic::fit(&td, &model, &params).unwrap();
            let mut r = [0.0; 3];
            fam.residuals(&td, &model, &mut r);
            assert!(r.iter().all(|v| v.abs() < 1e-12), "{params:?}: {r:?}");
            let f0 = fam.dynamics(td.x0, td.vx0, &model).force;
            assert!(
                f0.abs() < 1e-9 * model.weight(),
                "{params:?}: start force {f0}"
            );
        }
    }
}

#[test]
fn derivatives_against_interpreter_and_differences() {
    let rt = runtime();
    let model = Model::PAPER;
    let mk = |c: &[f64], p: &[f64]| Octic::from_parts(c.try_into().unwrap(), p.try_into().unwrap());
    let meters = std::cell::RefCell::new(Meters::new());
    let strategy = (
        8.0..30.0f64,
        1.5..5.0f64,
        -1.5..-0.1f64,
        -1.0..1.0f64,
        0.5..5.0f64,
        (-300.0..300.0f64, -60.0..60.0f64),
    );
    runner(64)
        .run(&strategy, |(deg, vx0, vy0, u, xd, (a, b))| {
            let td = TouchDown::new(deg.to_radians(), vx0, vy0, &model).unwrap();
            let fam =
                Octic::fit(&td, &model, &[a, b]).map_err(|e| TestCaseError::fail(e.to_string()))?;
            let x = u * td.x0.abs();
            check_point(&rt, &mk, &fam, &td, &model, x, xd, &mut meters.borrow_mut())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    let m = meters.into_inner();
    eprintln!(
        "Octic: {}; {}; {}",
        m.interp.report(),
        m.hand.report(),
        m.fd.report()
    );
}

#[test]
fn sensitivity_in_both_parameters() {
    let (td, model) = reference();
    let p = [40.0, -10.0];
    let fam = Octic::fit(&td, &model, &p).unwrap();
    let mut s = [0.0; 6];
    fam.coef_sensitivity(&td, &model, &mut s).unwrap();
    for j in 0..2 {
        let h = 1e-2;
        let (mut up, mut dn) = (p, p);
        up[j] += h;
        dn[j] -= h;
        let fu = Octic::fit(&td, &model, &up).unwrap();
        let fl = Octic::fit(&td, &model, &dn).unwrap();
        for i in 0..3 {
            let fd = (fu.coefficients()[i] - fl.coefficients()[i]) / (2.0 * h);
            let v = s[i * 2 + j];
            assert!(
                (v - fd).abs() <= 1e-7 * fd.abs().max(1e-9),
                "d coef{i}/d param{j}: {v} vs {fd}"
            );
        }
    }
}
