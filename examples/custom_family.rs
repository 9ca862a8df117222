//! Declare your own family: a path the paper does not study, compiled by `family!`.
//!
//! The even octic `y = a x^8 + b x^6 + c x^4 + d x^2 + e` has two free design parameters
//! `a`, `b` and three unknowns `c, d, e` fitted at touch-down by position, velocity and
//! acceleration (docs/model.md "Boundary conditions"), so its leg force starts at zero like the
//! tuned quartic's (which it is for `a = b = 0`). The macro differentiates the path, derives
//! `xdd` and the leg force `F` (docs/model.md "Planning a PMB stance along a path") and the
//! fit's 3x3 linear system, and emits plain Rust implementing `pmb::Family`.
//!
//! Run: `cargo run --release --example custom_family`.

use pmb::prelude::*;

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

/// Prints an error's `Display` form (the library's one-line message) and exits 1, as the
/// `pmb` command does, rather than `main`'s `Debug` of a returned error.
fn main() {
    if let Err(e) = try_main() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn try_main() -> Result<(), Box<dyn std::error::Error>> {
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
    let opts = GaitOptions::default(); // spectral planner, verified, rtol 1e-10
    let mut ws = Workspace::new();
    for params in [[0.0, 0.0], [0.0, -20.0], [150.0, -40.0]] {
        let fam = Octic::fit(&td, &model, &params)?;
        // The whole pipeline on the fitted family: stance, metrics, verification, flight.
        let g = run(&fam, &td, &model, &opts, &mut ws)?;
        println!();
        println!("a = {} 1/m^7, b = {} 1/m^5:", fam.a(), fam.b());
        println!(
            "  fitted c = {:.6} 1/m^3, d = {:.6} 1/m, e = {:.6} m",
            fam.c(),
            fam.d(),
            fam.e()
        );
        println!(
            "  leg force: start {:.3e} N, mid-stance {:.1} N ({:.3} m g), max {:.1} N, {}",
            g.start_force_n,
            g.mid_force_n,
            g.mid_force_n / model.weight(),
            g.max_force_n,
            g.profile
        );
        println!(
            "  stance {:.5} s, COT {:.5}, verification error {} ({}, rtol {:e})",
            g.stance_time_s,
            g.cot,
            g.verification_error_m
                .map_or("n/a".to_string(), |e| format!("{e:.2e} m")),
            g.planner,
            g.rtol
        );
    }
    Ok(())
}
