//! `pmb::family!` with `pmb` as the only dependency: the facade's `family!` passes
//! `crate = $crate::core;` to the proc macro, so the expansion names `pmb::core::...` and
//! never `::pmb_core` (pmb-codegen's `crate_option_names_every_core_path` checks the text).
//! Every path below is a `pmb::` path too.
//!
//! Run: `cargo run --example pmb_only`.

use pmb::{Family, Model, TouchDown};

pmb::family! {
    /// A cosine bump `y = c - h cos(k x)`, even in x; `h` and `c` fitted by position and
    /// velocity, the wave number `k` a design parameter.
    pub CosineBump {
        path: y = c - h*cos(k*x),
        unknowns: c, h,
        params: k = 2.0,
        fit: position, velocity,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = Model::PAPER;
    let td = TouchDown::new(17.83f64.to_radians(), 3.0, -0.5, &model)?;
    let f = CosineBump::fit(&td, &model, CosineBump::default_params())?;
    println!("family {}: y = {}", CosineBump::NAME, CosineBump::PATH);
    println!(
        "fitted c = {:.6} m, h = {:.6} m (k = {})",
        f.c(),
        f.h(),
        f.k()
    );
    let at_td = f.dynamics(td.x0, td.vx0, &model);
    println!(
        "at touch-down: y = {:.6} m (y0 = {:.6}), leg force {:.1} N",
        at_td.y, td.y0, at_td.force
    );
    Ok(())
}
