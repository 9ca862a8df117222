//! docs/model.md "What the paper reports (Table 1)": the published numbers we compare against.

use crate::catalog::FamilyName;

/// The paper pmb reproduces, cited in full (README, docs/model.md and the report cite it).
pub const CITATION: &str = "Dadashzadeh B, Esmaeili M, Macnab C (2017) Arbitrary Symmetric Running Gait Generation for an Underactuated Biped Model. PLoS ONE 12(1): e0170122. https://doi.org/10.1371/journal.pone.0170122";

/// One published row. `mid_force_n` is the free sextic's maximum force (docs/model.md says so).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperRow {
    /// The row's family.
    pub family: FamilyName,
    /// Leg force at touch-down, N.
    pub start_force_n: f64,
    /// Leg force at mid-stance (the maximum for the free sextic), N.
    pub mid_force_n: f64,
    /// Stance duration, s.
    pub stance_time_s: f64,
    /// Cost of transport (dimensionless).
    pub cot: f64,
}

const fn row(family: FamilyName, start: f64, mid: f64, t: f64, cot: f64) -> PaperRow {
    PaperRow {
        family,
        start_force_n: start,
        mid_force_n: mid,
        stance_time_s: t,
        cot,
    }
}

/// Table 1 at touch-down 3 / -0.5 m/s with the SLIP periodic attack angle.
pub const TABLE1: [PaperRow; 7] = [
    row(FamilyName::Circle, 1038.0, 872.2, 0.2054, 0.2463),
    row(FamilyName::Quadratic, 1024.0, 876.0, 0.2053, 0.2463),
    row(FamilyName::Quartic, 1737.0, 607.1, 0.2085, 0.2440),
    row(FamilyName::Sextic, 2445.0, 607.1, 0.2098, 0.2432),
    row(FamilyName::TunedQuartic, 0.0, 1295.0, 0.2007, 0.2454),
    row(FamilyName::FreeSextic, 0.0, 1092.4, 0.2024, 0.2459),
    row(FamilyName::Slip, 0.0, 1463.0, 0.1999, 0.2422),
];

impl PaperRow {
    /// Whether the paper's second force column is the maximum rather than the mid-stance value.
    pub fn force_is_max(&self) -> bool {
        self.family == FamilyName::FreeSextic
    }
}

/// One optimum of the paper's Table 2 (docs/model.md "Table 2"): the tuned quartic swept over
/// `theta0` and `beta0`, both 1..34 deg, at `V = 3 m/s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperOptimum {
    /// What is minimised: "COT", "Fmax" or "NI".
    pub minimised: &'static str,
    /// Attack angle of the optimum cell, deg.
    pub theta0_deg: f64,
    /// Velocity angle below the horizontal of the optimum cell, deg.
    pub beta0_deg: f64,
    /// Cost of transport there, as printed.
    pub cot: f64,
    /// Maximum leg force there, N, as printed.
    pub max_force_n: f64,
    /// Trade-off index `NI = COT / 0.2454 + Fmax / 1295` there, as printed.
    pub ni: f64,
}

const fn optimum(
    minimised: &'static str,
    theta0_deg: f64,
    beta0_deg: f64,
    cot: f64,
    max_force_n: f64,
    ni: f64,
) -> PaperOptimum {
    PaperOptimum {
        minimised,
        theta0_deg,
        beta0_deg,
        cot,
        max_force_n,
        ni,
    }
}

/// Table 2 as printed, but for the minimum-NI force: the text's 1228.2 N is a misprint for
/// 1128.2 N (NI = 1.0505 is only reached with 1128 N; docs/model.md says so).
pub const TABLE2: [PaperOptimum; 3] = [
    optimum("COT", 1.0, 1.0, 0.0176, 1789.8, 1.4536),
    optimum("Fmax", 34.0, 1.0, 0.346, 833.4, 2.0540),
    optimum("NI", 4.0, 1.0, 0.0440, 1128.2, 1.0505),
];
