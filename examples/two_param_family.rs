//! A family with two free design parameters, optimised by the bounded Nelder–Mead of
//! `pmb::studies::optimize` (docs/model.md "Other studies the paper makes" extended to two
//! parameters).
//!
//! `y = a x^8 + e x^6 + b x^4 + c x^2 + d` with `b, c, d` fitted at touch-down by position,
//! velocity and acceleration (zero leg force at touch-down). At `a = 0` it is the free sextic
//! (with its `a` renamed `e`), at `a = e = 0` the tuned quartic, so its best maximum force can
//! only beat the free sextic's: the example prints both.
//!
//! Run: `cargo run --release --example two_param_family`.

use pmb::prelude::*;
use pmb::studies::optimize::{FreeParam, Objective, OptimizeSettings, optimize_family};

pmb::family! {
    /// Even octic with two design parameters `a` (x^8) and `e` (x^6); `b, c, d` fitted by
    /// position, velocity and acceleration.
    pub OcticSextic {
        path: y = a*x^8 + e*x^6 + b*x^4 + c*x^2 + d,
        unknowns: b, c, d,
        params: a = 0.0, e = 0.0,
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
    let opts = GaitOptions::new(1e-10);
    let theta0 = periodic_attack_angle(3.0, -0.5, &model, &opts.stance)?;
    let td = TouchDown::new(theta0, 3.0, -0.5, &model)?;
    let mut ws = Workspace::new();
    println!("family {}: y = {}", OcticSextic::NAME, OcticSextic::PATH);
    println!(
        "touch-down: theta0 = {:.4} deg (SLIP periodic), vx0 = 3 m/s, vy0 = -0.5 m/s",
        theta0.to_degrees()
    );

    // The free sextic's one-parameter optimum, for comparison.
    let sextic = FamilyName::FreeSextic.entry().optimize(
        &td,
        &model,
        &opts,
        &[0.0],
        &[FreeParam {
            index: 0,
            bracket: Bracket::new(-30.0, 10.0)?,
        }],
        Objective::MaxForce,
        &OptimizeSettings::for_params(1),
        &mut ws,
    )?;
    println!(
        "\nfree sextic (one parameter, {}):\n  a = {:.5}: max force {:.3} N, COT {:.5}",
        sextic.method, sextic.params[0], sextic.gait.max_force_n, sextic.gait.cot
    );

    let free = [
        FreeParam {
            index: 0,
            bracket: Bracket::new(-2000.0, 1000.0)?,
        },
        FreeParam {
            index: 1,
            bracket: Bracket::new(-60.0, 100.0)?,
        },
    ];
    for objective in [Objective::MaxForce, Objective::Cot] {
        let opt = optimize_family::<OcticSextic>(
            &td,
            &model,
            &opts,
            OcticSextic::PARAM_DEFAULTS,
            &free,
            objective,
            &OptimizeSettings::for_params(2),
            &mut ws,
        )?;
        let g = &opt.gait;
        println!(
            "\n{} minimising {} ({}, {} gaits):",
            OcticSextic::NAME,
            objective.as_str(),
            opt.method,
            opt.evaluations
        );
        println!(
            "  a = {:.4}, e = {:.5}{}",
            opt.params[0],
            opt.params[1],
            if opt.at_bound.iter().any(|b| *b) {
                " (at a bound of the box)"
            } else {
                ""
            }
        );
        println!(
            "  max force {:.3} N, COT {:.5}, {} ({} hump(s)), verification error {:.2e} m",
            g.max_force_n,
            g.cot,
            g.profile.as_str(),
            g.humps,
            g.verification_error_m.unwrap_or(f64::NAN)
        );
        if objective == Objective::MaxForce {
            println!(
                "  {:.3} N below the free sextic's best (the free sextic is this family at a = 0)",
                sextic.gait.max_force_n - g.max_force_n
            );
        }
    }
    Ok(())
}
