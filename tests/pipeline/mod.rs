//! The gait pipeline: Table 1, hand-written references, closed-form checks.

mod gradients;
mod references;
mod runtime;
mod spectral;
mod table1;
mod takeoff;

use pmb::catalog::FamilyName;
use pmb_core::gait::GaitOptions;
use pmb_core::{Model, TouchDown};

/// The paper's reference touch-down: 3 / -0.5 m/s at the SLIP periodic attack angle.
pub fn reference() -> (TouchDown, Model, GaitOptions) {
    let model = Model::PAPER;
    let opts = GaitOptions::new(1e-10);
    let theta0 = pmb_core::slip::periodic_attack_angle(3.0, -0.5, &model, &opts.stance)
        .expect("the paper's SLIP has a periodic gait");
    let td = TouchDown::new(theta0, 3.0, -0.5, &model).unwrap();
    (td, model, opts)
}

pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

pub const PMB_FAMILIES: [FamilyName; 6] = [
    FamilyName::Circle,
    FamilyName::Quadratic,
    FamilyName::Quartic,
    FamilyName::Sextic,
    FamilyName::TunedQuartic,
    FamilyName::FreeSextic,
];
