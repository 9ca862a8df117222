//! Your own `pmb` command: the whole CLI (`gait`, `sweep`, `optimize`, `scan`, `families`,
//! and the paper's `table1` and `report`) over the built-in families plus two declared here.
//!
//! - `octic`: `y = k x^8 + a x^4 + b x^2 + c`, `k` free (1/m^7), `a, b, c` fitted by position,
//!   velocity and acceleration (docs/model.md "Boundary conditions"): the tuned quartic with
//!   an octic term, and exactly the tuned quartic at `k = 0`.
//! - `cosine-bump`: `y = c - h cos(w x)`, the wave number `w` free (1/m), `c, h` fitted by
//!   position and velocity.
//!
//! Run: `cargo run --release --example my_pmb -- gait --family octic --param k=-20 --theta0-deg 17.83`,
//! `... -- sweep --family octic --theta0-deg 10:30:2 --beta0-deg 4:16:2 --out octic-sweep`,
//! `... -- optimize --family octic --param k=-100:100 --theta0-deg 17.83`.
//! Exit codes, JSON errors and every flag are `pmb`'s.

use std::process::ExitCode;

use pmb::catalog::Catalog;

pmb::family! {
    /// `y = k x^8 + a x^4 + b x^2 + c`: `k` free, zero leg force at touch-down.
    pub Octic {
        path: y = k*x^8 + a*x^4 + b*x^2 + c,
        unknowns: a, b, c,
        params: k = 0.0,
        fit: position, velocity, acceleration,
    }
}

pmb::family! {
    /// `y = c - h cos(w x)`, even in x: `h`, `c` fitted by position and velocity.
    pub CosineBump {
        path: y = c - h*cos(w*x),
        unknowns: c, h,
        params: w = 2.0,
        fit: position, velocity,
    }
}

fn main() -> ExitCode {
    let families = Catalog::builtin()
        .with::<Octic>("octic", "k x^8 + a x^4 + b x^2 + c")
        .with::<CosineBump>("cosine-bump", "c - h cos(w x)");
    pmb::cli::main_with(families)
}
