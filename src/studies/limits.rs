//! The report's "Designing for a robot's limits" as a study (docs/model.md "A robot's leg and
//! its limits"): the knee of the paper's gaits with the default leg, the COT design under a
//! knee-torque and a step-frequency limit beside the paper's free-sextic optimum, and the
//! tuned quartic's knee torque over the paper's touch-down grid.

use crate::catalog::FamilyName;
use crate::studies::design::{DesignError, DesignProblem, DesignResult, Metric, Variable, solve};
use crate::studies::paper::table1;
use crate::studies::sweep::{SweepError, SweepResult, SweepSpec, run_sweep};
use pmb_core::gait::{Gait, GaitError, GaitOptions};
use pmb_core::leg::Leg;
use pmb_core::stance::Workspace;
use pmb_core::{Model, TouchDown};

/// The limits of the report's design: the paper's 3.2 Hz caveat and a knee torque just under
/// the free-sextic optimum's.
pub const DESIGN_LIMITS: [&str; 2] = ["step-frequency<=3.2", "knee-torque<=250"];
/// The design's boxes: the free sextic's `a` (1/m^4) and the attack angle (deg).
pub const A_BOX: (f64, f64) = (-20.0, 5.0);
/// The attack angle's box, deg.
pub const THETA0_BOX_DEG: (f64, f64) = (10.0, 30.0);

/// The report's design problem under other limits: the free sextic's `a` in [`A_BOX`] and
/// the attack angle in [`THETA0_BOX_DEG`] from the touch-down `td`, minimising the COT
/// subject to `limits` (as `--subject-to` writes them), on a 9-point grid per variable.
pub fn free_sextic_design(
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    limits: &[&str],
) -> Result<DesignProblem, String> {
    let mut p = DesignProblem::new(FamilyName::FreeSextic.into(), *model, *td, Metric::Cot)
        .param("a", A_BOX.0, A_BOX.1)
        .and_then(|p| p.vary(Variable::Theta0Deg, THETA0_BOX_DEG.0, THETA0_BOX_DEG.1))
        .map_err(|e| e.to_string())?;
    for l in limits {
        p = p.subject_to(l).map_err(|e| e.to_string())?;
    }
    Ok(p.with_options(*opts).with_grid(9))
}

/// What the section shows.
pub struct LimitsStudy {
    /// Table 1's seven gaits, each with the default leg's knee.
    pub gaits: Vec<Gait>,
    /// The COT design under [`DESIGN_LIMITS`].
    pub design: DesignResult,
    /// The tuned quartic over the paper's grid with the default leg.
    pub sweep: SweepResult,
}

/// Why the study failed.
#[derive(Debug)]
pub enum LimitsError {
    /// A Table 1 gait with the leg.
    Gait(GaitError),
    /// The design.
    Design(DesignError),
    /// The sweep.
    Sweep(SweepError),
}

impl std::fmt::Display for LimitsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LimitsError::Gait(e) => write!(f, "Table 1 with the leg: {e}"),
            LimitsError::Design(e) => write!(f, "the constrained design: {e}"),
            LimitsError::Sweep(e) => write!(f, "the knee-torque sweep: {e}"),
        }
    }
}

/// Runs the study at the paper's touch-down `td` and tolerance of `opts`.
pub fn robot_limits(
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<LimitsStudy, LimitsError> {
    let with_leg = GaitOptions {
        leg: Some(Leg::DEFAULT),
        series: None,
        ..*opts
    };
    let gaits = table1(td, model, &with_leg, ws).map_err(LimitsError::Gait)?;
    let options = GaitOptions {
        series: None,
        ..*opts
    };
    let problem =
        free_sextic_design(td, model, &options, &DESIGN_LIMITS).expect("the report's limits parse");
    let design = solve(&problem, &|_| {}).map_err(LimitsError::Design)?;
    let mut spec = SweepSpec::paper(FamilyName::TunedQuartic, opts.stance.rtol);
    spec.options.leg = Some(Leg::DEFAULT);
    let sweep = run_sweep(&spec, &|| {}).map_err(LimitsError::Sweep)?;
    Ok(LimitsStudy {
        gaits,
        design,
        sweep,
    })
}
