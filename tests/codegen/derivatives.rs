//! Generated path derivatives, `xdd`, `F` and their partials against three independent
//! references, at random stance points of random touch-downs (proptest, deterministic):
//! - the IR interpreter (`Plan` of the same declaration, `Graph::eval`): same maths, no
//!   compiled code, no CSE;
//! - the hand-written chain rule `pmb_core::handwritten::partials_from_path` fed with the
//!   generated path derivatives (and, for the tuned quartic and the circle, the
//!   hand-written families themselves);
//! - central finite differences of the generated functions.

use super::support::{Agreement, reference, rt_td, runner, runtime};
use pmb_codegen::runtime::RuntimeFamily;
use pmb_core::handwritten::{HandCircle, HandTunedQuartic, partials_from_path};
use pmb_core::{DynamicsPartials, Family, Model, TouchDown};
use pmb_generated::{Circle, FreeSextic, Quadratic, Quartic, Sextic, TunedQuartic};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

const CASES: u32 = 64;

/// Generated vs interpreter: the same expressions, evaluated in another order.
const TOL_INTERP: f64 = 1e-11;
/// Generated vs the hand-written chain rule of docs/model.md.
const TOL_HAND: f64 = 1e-10;
/// Generated vs central differences (step 1e-5 relative).
const TOL_FD: f64 = 2e-6;
/// Floor of the coefficient partials, relative to `g` (for `xdd`) and `m g` (for `F`) per
/// unit coefficient: where they cancel to 0 (`dF/dc` at `x = 0`), rounding of the
/// cancelling terms (each of order `m g`) is all that is left.
const COEF_FLOOR: f64 = 1e-3;

fn fields(p: &DynamicsPartials) -> [(&'static str, f64); 12] {
    [
        ("y", p.y),
        ("dy", p.dy),
        ("denom", p.denom),
        ("xdd", p.xdd),
        ("xdd_x", p.xdd_x),
        ("xdd_xd", p.xdd_xd),
        ("force", p.force),
        ("force_x", p.force_x),
        ("force_xd", p.force_xd),
        ("force_xx", p.force_xx),
        ("force_xxd", p.force_xxd),
        ("force_xdxd", p.force_xdxd),
    ]
}

/// Typical magnitudes per field (floors of the relative differences), for a body of weight
/// `w` on a leg near 1 m: path quantities O(1), accelerations O(g), forces O(m g).
fn floor(name: &str, model: &Model) -> f64 {
    let w = model.weight();
    let scale = if name.starts_with("force") {
        w
    } else if name.starts_with("xdd") {
        model.gravity
    } else {
        1.0
    };
    1e-6 * scale
}

pub(super) struct Meters {
    pub(super) interp: Agreement,
    pub(super) hand: Agreement,
    pub(super) fd: Agreement,
}

impl Meters {
    pub(super) fn new() -> Self {
        Meters {
            interp: Agreement::new("generated vs interpreter", TOL_INTERP),
            hand: Agreement::new("generated vs hand-written chain rule", TOL_HAND),
            fd: Agreement::new("generated vs central differences", TOL_FD),
        }
    }
}

fn fail(e: String) -> TestCaseError {
    TestCaseError::fail(e)
}

/// All checks at one stance point `(x, xd)` of the family fitted at `td`.
#[allow(clippy::too_many_arguments)]
pub(super) fn check_point<F: Family>(
    rt: &RuntimeFamily,
    mk: &dyn Fn(&[f64], &[f64]) -> F,
    fam: &F,
    td: &TouchDown,
    model: &Model,
    x: f64,
    xd: f64,
    m: &mut Meters,
) -> Result<(), TestCaseError> {
    let (coef, params) = (fam.coefficients().to_vec(), fam.params().to_vec());
    let (mass, g) = (model.mass, model.gravity);
    let at = |q: &str| format!("{q} at x = {x}, xd = {xd}, td = {td:?}, coef = {coef:?}");

    // Path derivatives.
    let p = fam.path(x);
    let pr = rt.path(&coef, &params, x);
    let pg = [p.y, p.dy, p.d2y, p.d3y, p.d4y];
    for (k, name) in ["y", "dy", "d2y", "d3y", "d4y"].iter().enumerate() {
        m.interp
            .check(&at(name), pg[k], pr[k], 1e-9)
            .map_err(fail)?;
    }

    // Dynamics, partials: interpreter and hand-written chain rule.
    let dp = fam.dynamics_partials(x, xd, model);
    let rp = rt.partials(&coef, &params, x, xd, mass, g);
    let rp = DynamicsPartials {
        y: rp.y,
        dy: rp.dy,
        denom: rp.denom,
        xdd: rp.xdd,
        xdd_x: rp.xdd_x,
        xdd_xd: rp.xdd_xd,
        force: rp.force,
        force_x: rp.force_x,
        force_xd: rp.force_xd,
        force_xx: rp.force_xx,
        force_xxd: rp.force_xxd,
        force_xdxd: rp.force_xdxd,
    };
    let hp = partials_from_path(x, xd, &p, model);
    for ((name, gv), ((_, rv), (_, hv))) in fields(&dp)
        .into_iter()
        .zip(fields(&rp).into_iter().zip(fields(&hp)))
    {
        let fl = floor(name, model);
        m.interp.check(&at(name), gv, rv, fl).map_err(fail)?;
        m.hand.check(&at(name), gv, hv, fl).map_err(fail)?;
    }
    let d = fam.dynamics(x, xd, model);
    for (name, a, b) in [
        ("dynamics.y", d.y, dp.y),
        ("dynamics.dy", d.dy, dp.dy),
        ("dynamics.denom", d.denom, dp.denom),
        ("dynamics.xdd", d.xdd, dp.xdd),
        ("dynamics.force", d.force, dp.force),
        (
            "dynamics.force_per_length",
            d.force_per_length,
            dp.force / x.hypot(dp.y),
        ),
    ] {
        let fl = floor(&name["dynamics.".len()..], model);
        m.interp.check(&at(name), a, b, fl).map_err(fail)?;
    }

    // Coefficient partials.
    let n = coef.len();
    let (mut dx, mut df) = (vec![0.0; n], vec![0.0; n]);
    fam.coef_partials(x, xd, model, &mut dx, &mut df);
    let (rdx, rdf) = rt.coef_partials(&coef, &params, x, xd, mass, g);
    for i in 0..n {
        m.interp
            .check(
                &at(&format!("dxdd/dcoef{i}")),
                dx[i],
                rdx[i],
                COEF_FLOOR * g,
            )
            .map_err(fail)?;
        m.interp
            .check(
                &at(&format!("dF/dcoef{i}")),
                df[i],
                rdf[i],
                COEF_FLOOR * model.weight(),
            )
            .map_err(fail)?;
    }

    // Central differences of the generated functions.
    let h = 1e-5 * x.abs().max(0.05);
    let hv = 1e-5 * xd;
    let cd = |a: f64, b: f64, step: f64| (a - b) / (2.0 * step);
    let (pu, pl) = (fam.path(x + h), fam.path(x - h));
    let p0 = fam.path(td.x0);
    for (name, v, fd) in [
        ("dy", p.dy, cd(pu.y, pl.y, h)),
        ("d2y", p.d2y, cd(pu.dy, pl.dy, h)),
        ("d3y", p.d3y, cd(pu.d2y, pl.d2y, h)),
        ("d4y", p.d4y, cd(pu.d3y, pl.d3y, h)),
    ] {
        // Truncation error scales with the derivative's size over the stance (at x0).
        let at_x0 = match name {
            "dy" => p0.dy,
            "d2y" => p0.d2y,
            "d3y" => p0.d3y,
            _ => p0.d4y,
        };
        let fl = 1e-3 * at_x0.abs().max(1.0);
        m.fd.check(&at(name), v, fd, fl).map_err(fail)?;
    }
    let (xu, xl) = (
        fam.dynamics_partials(x + h, xd, model),
        fam.dynamics_partials(x - h, xd, model),
    );
    let (vu, vl) = (
        fam.dynamics_partials(x, xd + hv, model),
        fam.dynamics_partials(x, xd - hv, model),
    );
    let (w, gg) = (model.weight(), model.gravity);
    let d0 = fam.dynamics_partials(td.x0, xd, model);
    let d0 = fields(&d0);
    for (name, v, fd, fl) in [
        ("xdd_x", dp.xdd_x, cd(xu.xdd, xl.xdd, h), 1e-3 * gg),
        ("xdd_xd", dp.xdd_xd, cd(vu.xdd, vl.xdd, hv), 1e-3 * gg),
        ("force_x", dp.force_x, cd(xu.force, xl.force, h), 1e-3 * w),
        (
            "force_xd",
            dp.force_xd,
            cd(vu.force, vl.force, hv),
            1e-3 * w,
        ),
        (
            "force_xx",
            dp.force_xx,
            cd(xu.force_x, xl.force_x, h),
            1e-2 * w,
        ),
        (
            "force_xxd",
            dp.force_xxd,
            cd(vu.force_x, vl.force_x, hv),
            1e-2 * w,
        ),
        (
            "force_xdxd",
            dp.force_xdxd,
            cd(vu.force_xd, vl.force_xd, hv),
            1e-2 * w,
        ),
    ] {
        let size = d0
            .iter()
            .find(|(n, _)| *n == name)
            .map_or(0.0, |(_, v)| v.abs());
        let fl = f64::max(fl, 1e-4 * size);
        m.fd.check(&at(name), v, fd, fl).map_err(fail)?;
    }
    for i in 0..n {
        let hc = 1e-6 * coef[i].abs().max(1e-3);
        let (mut up, mut dn) = (coef.clone(), coef.clone());
        up[i] += hc;
        dn[i] -= hc;
        let (fu, fl_) = (
            mk(&up, &params).dynamics(x, xd, model),
            mk(&dn, &params).dynamics(x, xd, model),
        );
        let scale_c = coef[i].abs().max(1e-3);
        m.fd.check(
            &at(&format!("dxdd/dcoef{i}")),
            dx[i],
            cd(fu.xdd, fl_.xdd, hc),
            1e-3 * gg / scale_c,
        )
        .map_err(fail)?;
        m.fd.check(
            &at(&format!("dF/dcoef{i}")),
            df[i],
            cd(fu.force, fl_.force, hc),
            1e-3 * w / scale_c,
        )
        .map_err(fail)?;
    }
    Ok(())
}

/// Random touch-downs, a random stance point each (and a random free parameter).
fn run<F: Family>(module: &str, mk: &dyn Fn(&[f64], &[f64]) -> F) -> Meters {
    let rt = runtime(module);
    let model = Model::PAPER;
    let meters = std::cell::RefCell::new(Meters::new());
    let strategy = (
        8.0..30.0f64,
        1.5..5.0f64,
        -1.5..-0.1f64,
        -1.0..1.0f64,
        0.5..5.0f64,
        -30.0..10.0f64,
    );
    runner(CASES)
        .run(&strategy, |(deg, vx0, vy0, u, xd, a)| {
            let td = TouchDown::new(deg.to_radians(), vx0, vy0, &model).expect("valid");
            let params: Vec<f64> = if F::PARAMS.is_empty() {
                vec![]
            } else {
                vec![a]
            };
            let fam = F::fit(&td, &model, &params)
                .map_err(|e| TestCaseError::fail(format!("fit at {td:?}: {e}")))?;
            // Inside the stance: |x| <= |x0|.
            let x = u * td.x0.abs();
            check_point(&rt, mk, &fam, &td, &model, x, xd, &mut meters.borrow_mut())
        })
        .unwrap_or_else(|e| panic!("{module}: {e}"));
    let m = meters.into_inner();
    eprintln!(
        "{module}: {}; {}; {}",
        m.interp.report(),
        m.hand.report(),
        m.fd.report()
    );
    m
}

macro_rules! from_parts {
    ($ty:ty) => {
        &|c: &[f64], p: &[f64]| {
            <$ty>::from_parts(
                c.try_into().expect("coef count"),
                p.try_into().expect("param count"),
            )
        }
    };
}

#[test]
fn quadratic_against_references() {
    run::<Quadratic>("quadratic", from_parts!(Quadratic));
}

#[test]
fn quartic_against_references() {
    run::<Quartic>("quartic", from_parts!(Quartic));
}

#[test]
fn sextic_against_references() {
    run::<Sextic>("sextic", from_parts!(Sextic));
}

#[test]
fn tuned_quartic_against_references() {
    run::<TunedQuartic>("tuned_quartic", from_parts!(TunedQuartic));
}

#[test]
fn free_sextic_against_references() {
    run::<FreeSextic>("free_sextic", from_parts!(FreeSextic));
}

#[test]
fn circle_against_references() {
    run::<Circle>("circle", from_parts!(Circle));
}

/// Every method of a generated family against a hand-written one with the same
/// coefficients, at random stance points; returns the worst relative difference.
fn against_hand<G: Family, H: Family>(
    fit_hand: &dyn Fn(&TouchDown, &Model) -> H,
    tol: f64,
) -> Agreement {
    let model = Model::PAPER;
    let meter = std::cell::RefCell::new(Agreement::new("generated vs hand-written family", tol));
    let strategy = (
        8.0..30.0f64,
        1.5..5.0f64,
        -1.5..-0.1f64,
        -1.0..1.0f64,
        0.5..5.0f64,
    );
    runner(CASES)
        .run(&strategy, |(deg, vx0, vy0, u, xd)| {
            let mut m = meter.borrow_mut();
            let td = TouchDown::new(deg.to_radians(), vx0, vy0, &model).expect("valid");
            let gen_fam = G::fit(&td, &model, &[]).map_err(|e| fail(e.to_string()))?;
            let hand = fit_hand(&td, &model);
            let ctx = |q: &str| format!("{q} at td = {td:?}, u = {u}, xd = {xd}");
            for (i, (a, b)) in gen_fam
                .coefficients()
                .iter()
                .zip(hand.coefficients())
                .enumerate()
            {
                m.check(&ctx(&format!("coef{i}")), *a, *b, 1e-12)
                    .map_err(fail)?;
            }
            // Same coefficients from here on, so only the evaluation differs.
            let x = u * td.x0.abs();
            let (pg, ph) = (gen_fam.path(x), hand.path(x));
            for (name, a, b) in [
                ("y", pg.y, ph.y),
                ("dy", pg.dy, ph.dy),
                ("d2y", pg.d2y, ph.d2y),
                ("d3y", pg.d3y, ph.d3y),
                ("d4y", pg.d4y, ph.d4y),
            ] {
                m.check(&ctx(name), a, b, 1e-9).map_err(fail)?;
            }
            let (dg, dh) = (
                gen_fam.dynamics_partials(x, xd, &model),
                hand.dynamics_partials(x, xd, &model),
            );
            for ((name, a), (_, b)) in fields(&dg).into_iter().zip(fields(&dh)) {
                m.check(&ctx(name), a, b, floor(name, &model))
                    .map_err(fail)?;
            }
            let (fg, fh) = (
                gen_fam.dynamics(x, xd, &model),
                hand.dynamics(x, xd, &model),
            );
            m.check(&ctx("dynamics.xdd"), fg.xdd, fh.xdd, floor("xdd", &model))
                .map_err(fail)?;
            m.check(
                &ctx("dynamics.force"),
                fg.force,
                fh.force,
                floor("force", &model),
            )
            .map_err(fail)?;
            m.check(
                &ctx("dynamics.force_per_length"),
                fg.force_per_length,
                fh.force_per_length,
                floor("force", &model),
            )
            .map_err(fail)?;
            let n = G::UNKNOWNS.len();
            let (mut a1, mut b1, mut a2, mut b2) =
                (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            gen_fam.coef_partials(x, xd, &model, &mut a1, &mut b1);
            hand.coef_partials(x, xd, &model, &mut a2, &mut b2);
            for i in 0..n {
                m.check(
                    &ctx(&format!("dxdd/dcoef{i}")),
                    a1[i],
                    a2[i],
                    COEF_FLOOR * model.gravity,
                )
                .map_err(fail)?;
                m.check(
                    &ctx(&format!("dF/dcoef{i}")),
                    b1[i],
                    b2[i],
                    COEF_FLOOR * model.weight(),
                )
                .map_err(fail)?;
            }
            let (mut rg, mut rh) = (vec![0.0; n], vec![0.0; n]);
            gen_fam.residuals(&td, &model, &mut rg);
            hand.residuals(&td, &model, &mut rh);
            for i in 0..n {
                prop_assert!(
                    rg[i].abs() < 1e-12 && rh[i].abs() < 1e-12,
                    "residuals {rg:?} {rh:?}"
                );
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    let m = meter.into_inner();
    eprintln!("{} vs {}: {}", G::NAME, H::NAME, m.report());
    m
}

#[test]
fn tuned_quartic_matches_hand_written_to_1e12() {
    let m = against_hand::<TunedQuartic, HandTunedQuartic>(
        &|td, model| HandTunedQuartic::fit(td, model, &[]).expect("hand fit"),
        1e-12,
    );
    assert!(m.worst <= 1e-12, "{}", m.report());
}

#[test]
fn circle_matches_hand_written() {
    against_hand::<Circle, HandCircle>(
        &|td, model| HandCircle::fit(td, model, &[]).expect("hand fit"),
        1e-10,
    );
}

#[test]
fn reference_touchdown_interpreter_agreement() {
    // One fixed point per family, so a regression names a concrete value.
    let (td, model) = reference();
    let rt = runtime("tuned_quartic");
    let fam = TunedQuartic::fit(&td, &model, &[]).unwrap();
    let r = rt.residuals(fam.coefficients(), &[], &rt_td(&td), model.gravity);
    assert!(r.iter().all(|v| v.abs() < 1e-12), "{r:?}");
    let (xdd, f) = rt.dynamics(
        fam.coefficients(),
        &[],
        td.x0,
        td.vx0,
        model.mass,
        model.gravity,
    );
    let d = fam.dynamics(td.x0, td.vx0, &model);
    assert!(
        (xdd - d.xdd).abs() < 1e-12 && (f - d.force).abs() < 1e-9,
        "{xdd} {f} {d:?}"
    );
}
