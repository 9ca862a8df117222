//! Declare your own family: a path the paper does not study, compiled by `family!`.
//!
//! The even octic `y = a x^8 + b x^6 + c x^4 + d x^2 + e` has two free design parameters
//! `a`, `b` and three unknowns `c, d, e` fitted at touch-down by position, velocity and
//! acceleration (docs/model.md "Boundary conditions"), so its leg force starts at zero like the
//! tuned quartic's (which it is for `a = b = 0`). The macro differentiates the path, derives
//! `xdd` and the leg force `F` (docs/model.md "Planning a PMB stance along a path") and the
//! fit's 3x3 linear system, and emits plain Rust implementing `pmb::Family`.
//!
//! Run: `cargo run --example custom_family`.

use pmb::{Family, Model, TouchDown};

pmb::family! {
    /// Even octic `y = a x^8 + b x^6 + c x^4 + d x^2 + e`: `a`, `b` free, `c, d, e` fitted
    /// by position, velocity and acceleration (zero leg force at touch-down).
    pub Octic {
        path: y = a*x^8 + b*x^6 + c*x^4 + d*x^2 + e,
        unknowns: c, d, e,
        params: a = 0.0, b = 0.0,
        fit: position, velocity, acceleration,
    }
}

/// Horizontal speed at mid-stance (`x = 0`), from the stance ODE written in `x`:
/// `d(xd)/dx = xdd(x, xd) / xd`, classical RK4 from `(x0, vx0)`.
fn mid_stance_speed(fam: &Octic, td: &TouchDown, model: &Model) -> f64 {
    let steps = 4000;
    let h = -td.x0 / f64::from(steps);
    let f = |x: f64, v: f64| fam.dynamics(x, v, model).xdd / v;
    let (mut x, mut v) = (td.x0, td.vx0);
    for _ in 0..steps {
        let k1 = f(x, v);
        let k2 = f(x + h / 2.0, v + h / 2.0 * k1);
        let k3 = f(x + h / 2.0, v + h / 2.0 * k2);
        let k4 = f(x + h, v + h * k3);
        v += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        x += h;
    }
    v
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = Model::PAPER;
    // The paper's reference touch-down: theta0 = 17.83 deg, vx0 = 3 m/s, vy0 = -0.5 m/s.
    let td = TouchDown::new(17.83f64.to_radians(), 3.0, -0.5, &model)?;
    println!("family {}: y = {}", Octic::NAME, Octic::PATH);
    println!(
        "touch-down: x0 = {:.4} m, y0 = {:.4} m, vx0 = {} m/s, vy0 = {} m/s; weight m g = {:.1} N",
        td.x0,
        td.y0,
        td.vx0,
        td.vy0,
        model.weight()
    );
    for params in [[0.0, 0.0], [0.0, -20.0], [150.0, -40.0]] {
        let fam = Octic::fit(&td, &model, &params)?;
        let start = fam.dynamics(td.x0, td.vx0, &model).force;
        let v_mid = mid_stance_speed(&fam, &td, &model);
        let mid = fam.dynamics(0.0, v_mid, &model).force;
        println!();
        println!("a = {} 1/m^7, b = {} 1/m^5:", fam.a(), fam.b());
        println!(
            "  fitted c = {:.6} 1/m^3, d = {:.6} 1/m, e = {:.6} m",
            fam.c(),
            fam.d(),
            fam.e()
        );
        println!("  leg force at touch-down F = {start:.3e} N");
        println!(
            "  mid-stance: xd = {v_mid:.4} m/s, leg force F = {mid:.1} N ({:.3} m g)",
            mid / model.weight()
        );
    }
    Ok(())
}
