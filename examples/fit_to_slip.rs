//! How close the paper's zero-start-force paths lie to the SLIP's COM path, in metres.
//!
//! The paper observes that the tuned quartic lies close to SLIP. Here the SLIP stance at the
//! paper's touch-down (3 / -0.5 m/s, the SLIP periodic attack angle) is sampled evenly in `x`,
//! and a family's free design parameters are fitted by least squares
//! (`pmb::studies::fit_path`, Levenberg–Marquardt on faer's QR) so that its path follows it:
//! the free sextic's `a`, and both parameters of a two-parameter octic.
//!
//! Run: `cargo run --release --example fit_to_slip`.

use pmb::prelude::*;
use pmb::studies::fit_path::{
    DEFAULT_SAMPLES, LeastSquaresSettings, fit_to_path, slip_reference, tuned_quartic_vs_slip,
};

pmb::family! {
    /// Even octic with two design parameters `a` (x^8) and `e` (x^6).
    pub OcticSextic {
        path: y = a*x^8 + e*x^6 + b*x^4 + c*x^2 + d,
        unknowns: b, c, d,
        params: a = 0.0, e = 0.0,
        fit: position, velocity, acceleration,
    }
}

fn mm(m: f64) -> String {
    format!("{:.4} mm", m * 1e3)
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
    let opts = GaitOptions::new(1e-10);
    let theta0 = periodic_attack_angle(3.0, -0.5, &model, &opts.stance)?;
    let td = TouchDown::new(theta0, 3.0, -0.5, &model)?;
    let mut ws = Workspace::new();
    let cmp = tuned_quartic_vs_slip(&td, &model, &opts.stance, &mut ws)?;
    println!(
        "SLIP stance at theta0 = {:.4} deg, vx0 = 3 m/s, vy0 = -0.5 m/s: {} samples evenly in x",
        theta0.to_degrees(),
        cmp.reference.x.len()
    );
    println!(
        "tuned quartic (free sextic at a = 0) vs SLIP: RMS {}, max {} (vertical)",
        mm(cmp.tuned_quartic.rms_m),
        mm(cmp.tuned_quartic.max_m)
    );
    println!(
        "free sextic, best-fitting a = {:.5}: RMS {}, max {}{}",
        cmp.free_sextic_a,
        mm(cmp.free_sextic.rms_m),
        mm(cmp.free_sextic.max_m),
        if cmp.converged {
            ""
        } else {
            " (not converged)"
        }
    );

    let reference = slip_reference(&td, &model, &opts.stance, DEFAULT_SAMPLES, &mut ws)?;
    let fit = fit_to_path::<OcticSextic>(
        &td,
        &model,
        OcticSextic::PARAM_DEFAULTS,
        &[0, 1],
        &reference,
        &LeastSquaresSettings::default(),
    )?;
    println!(
        "{} (a x^8 + e x^6 + ...), best-fitting a = {:.4}, e = {:.5}: RMS {}, max {} ({} iterations)",
        OcticSextic::NAME,
        fit.params[0],
        fit.params[1],
        mm(fit.distance.rms_m),
        mm(fit.distance.max_m),
        fit.iterations
    );
    let g =
        pmb_gait::<pmb::families::FreeSextic>(&td, &model, &[cmp.free_sextic_a], &opts, &mut ws)?;
    println!(
        "the free sextic at that a: max force {:.2} N, COT {:.5}, {} ({} hump(s))",
        g.max_force_n,
        g.cot,
        g.profile.as_str(),
        g.humps
    );
    Ok(())
}
