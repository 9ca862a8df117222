//! The paper's own studies over its built-in families (docs/model.md "What the paper reports
//! (Table 1)", "Other studies the paper makes"), as `pmb report` runs them: the reference
//! touch-down, Table 1, the free sextic over its `a` (its min-max-force `a`, the maximum
//! force curve, the hump threshold, the force profiles), the tuned quartic's sweep with and
//! without a step frequency limit, and the paths beside the SLIP path.

use crate::catalog::FamilyName;
use crate::studies::fit_path::{FitPathError, SlipComparison, tuned_quartic_vs_slip};
use crate::studies::range::Grid;
use crate::studies::scan::{ScanError, ScanResult, scan_param};
use crate::studies::sweep::{SweepError, SweepResult, SweepSpec, SweepSummary, run_sweep};
use pmb_core::Family;
use pmb_core::gait::{Gait, GaitError, GaitOptions};
use pmb_core::optimize::{TryOptimizeError, try_minimize_bounded};
use pmb_core::stance::{StanceOptions, Workspace};
use pmb_core::{Model, TouchDown};
use pmb_generated::{FreeSextic, TunedQuartic};

/// The paper's touch-down velocity `(vx0, vy0)`, m/s.
pub const TOUCHDOWN_VELOCITY: (f64, f64) = (3.0, -0.5);

/// Why [`reference_touchdown`] found no touch-down.
#[derive(Debug)]
pub enum ReferenceError {
    /// The SLIP periodic attack angle was not found.
    AttackAngle(GaitError),
    /// The touch-down at that angle is invalid.
    TouchDown(GaitError),
}

/// The paper's touch-down: [`TOUCHDOWN_VELOCITY`] at the SLIP periodic attack angle.
pub fn reference_touchdown(
    model: &Model,
    opts: &StanceOptions,
) -> Result<TouchDown, ReferenceError> {
    let (vx0, vy0) = TOUCHDOWN_VELOCITY;
    let theta0 = pmb_core::slip::periodic_attack_angle(vx0, vy0, model, opts)
        .map_err(|e| ReferenceError::AttackAngle(e.into()))?;
    TouchDown::new(theta0, vx0, vy0, model)
        .map_err(|e| ReferenceError::TouchDown(GaitError::from(e)))
}

/// The free sextic's `a` bracket studied by the paper (docs/model.md "Other studies the paper makes").
pub const FREE_SEXTIC_A_RANGE: (f64, f64) = (-30.0, 10.0);

/// The `a` that minimises the free sextic's maximum leg force, with its gait.
///
/// The maximum force is a maximum over time, so it is only piecewise smooth in `a` and may
/// have several local minima: scan the bracket on a grid of `grid` points first, then refine
/// the best cell with Brent's bounded minimiser to `xtol` in `a`.
pub fn free_sextic_min_max_force(
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    (lo, hi): (f64, f64),
    grid: usize,
    xtol: f64,
    ws: &mut Workspace,
) -> Result<(f64, Gait), GaitError> {
    let fam = FamilyName::FreeSextic;
    let max_force = |a: f64, ws: &mut Workspace| -> Result<f64, GaitError> {
        fam.gait(td, model, &[a], opts, ws).map(|g| g.max_force_n)
    };
    let step = (hi - lo) / (grid.max(2) - 1) as f64;
    let mut best: Option<(f64, f64)> = None;
    let mut last_err = None;
    for i in 0..grid.max(2) {
        let a = lo + step * i as f64;
        match max_force(a, ws) {
            Ok(f) if best.is_none_or(|(_, fb)| f < fb) => best = Some((a, f)),
            Ok(_) => {}
            Err(e) => last_err = Some(e),
        }
    }
    let Some((a_grid, _)) = best else {
        return Err(last_err.expect("grid has at least two points"));
    };
    let (a0, a1) = ((a_grid - step).max(lo), (a_grid + step).min(hi));
    let min = try_minimize_bounded(|a| max_force(a, ws), a0, a1, xtol).map_err(|e| match e {
        TryOptimizeError::Objective { source, .. } => source,
        TryOptimizeError::Optimize(e) => GaitError::from(e),
    })?;
    let gait = fam.gait(td, model, &[min.x], opts, ws)?;
    Ok((min.x, gait))
}

/// docs/model.md's Table 1: the seven rows at one touch-down, in the paper's order.
pub fn table1(
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<Vec<Gait>, GaitError> {
    FamilyName::ALL
        .into_iter()
        .map(|fam| match fam {
            FamilyName::FreeSextic => {
                free_sextic_min_max_force(td, model, opts, FREE_SEXTIC_A_RANGE, 41, 1e-4, ws)
                    .map(|(_, g)| g)
            }
            _ => {
                let (_, defaults) = fam.params();
                fam.gait(td, model, defaults, opts, ws)
            }
        })
        .collect()
}

/// Intervals of the free sextic's maximum force curve over [`FREE_SEXTIC_A_RANGE`].
pub const FREE_SEXTIC_CURVE_INTERVALS: u32 = 160;

/// The free sextic's maximum leg force over [`FREE_SEXTIC_A_RANGE`], and the scan of `a` with
/// its single/double-hump threshold.
pub struct FreeSexticCurve {
    /// `(a, max force in N)` at [`FREE_SEXTIC_CURVE_INTERVALS`] + 1 even points; an `a`
    /// without a gait is left out.
    pub points: Vec<(f64, f64)>,
    /// `a` over the range in steps of 1, the threshold located by Brent's method.
    pub scan: ScanResult,
}

/// [`FreeSexticCurve`] at `td`: neither series nor verification (`opts` otherwise).
pub fn free_sextic_curve(
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<FreeSexticCurve, ScanError> {
    let fam = FamilyName::FreeSextic;
    let (lo, hi) = FREE_SEXTIC_A_RANGE;
    let mut points = Vec::new();
    let mut no_series = *opts;
    no_series.series = None;
    no_series.verify = false;
    let n = FREE_SEXTIC_CURVE_INTERVALS;
    for k in 0..=n {
        let a = lo + (hi - lo) * f64::from(k) / f64::from(n);
        if let Ok(g) = fam.gait(td, model, &[a], &no_series, ws) {
            points.push((a, g.max_force_n));
        }
    }
    let grid = Grid::new(lo, hi, 1.0).expect("a valid grid");
    let scan = scan_param(&fam.entry(), td, model, &no_series, &[0.0], "a", &grid, ws)?;
    Ok(FreeSexticCurve { points, scan })
}

/// The free sextic's gaits (with `opts`' series) at `a` = -30, -20, `a_opt` (its
/// min-max-force `a`), -5, 0, 5 and 10, in that order, as `(a, gait)`.
pub fn free_sextic_profiles(
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    a_opt: f64,
    ws: &mut Workspace,
) -> Result<Vec<(f64, Gait)>, GaitError> {
    [-30.0, -20.0, a_opt, -5.0, 0.0, 5.0, 10.0]
        .into_iter()
        .map(|a| {
            FamilyName::FreeSextic
                .gait(td, model, &[a], opts, ws)
                .map(|g| (a, g))
        })
        .collect()
}

/// The step frequency limit of the sweep's second set of optima, Hz: about the step
/// frequency of human runners at the sweep's 3 m/s (160-180 steps a minute).
pub const STEP_FREQUENCY_LIMIT_HZ: f64 = 3.0;

/// The tuned quartic over the paper's grid of attack and velocity angles.
pub struct TunedQuarticSweep {
    /// The grid.
    pub result: SweepResult,
    /// Its optima and counts.
    pub summary: SweepSummary,
    /// The paper's caveat as a study: the optima of the same grid without the cells whose
    /// step frequency exceeds [`STEP_FREQUENCY_LIMIT_HZ`].
    pub limited: SweepSummary,
}

/// [`TunedQuarticSweep`] at `rtol` (`SweepSpec::paper`).
pub fn tuned_quartic_sweep(rtol: f64) -> Result<TunedQuarticSweep, SweepError> {
    let result = run_sweep(&SweepSpec::paper(FamilyName::TunedQuartic, rtol), &|| {})?;
    let summary = result.summary();
    let mut limited = result.clone();
    limited.spec.max_step_frequency_hz = Some(STEP_FREQUENCY_LIMIT_HZ);
    let limited = limited.summary();
    Ok(TunedQuarticSweep {
        result,
        summary,
        limited,
    })
}

/// The tuned quartic's and the fitted free sextic's paths beside the SLIP stance path.
pub struct SlipPaths {
    /// The distances and the free sextic's fitted `a` (`tuned_quartic_vs_slip`).
    pub comparison: SlipComparison,
    /// The tuned quartic's height at each of the reference's `x`, m.
    pub tuned_quartic_y: Vec<f64>,
    /// The fitted free sextic's height at each of the reference's `x`, m.
    pub free_sextic_y: Vec<f64>,
}

/// Why [`slip_paths`] failed.
#[derive(Debug)]
pub enum SlipPathsError {
    /// The comparison itself.
    Comparison(FitPathError),
    /// The tuned quartic's fit at the touch-down.
    TunedQuartic(GaitError),
    /// The free sextic's fit at its fitted `a`.
    FreeSextic(GaitError),
}

/// [`SlipPaths`] at `td`.
pub fn slip_paths(
    td: &TouchDown,
    model: &Model,
    opts: &StanceOptions,
    ws: &mut Workspace,
) -> Result<SlipPaths, SlipPathsError> {
    let comparison =
        tuned_quartic_vs_slip(td, model, opts, ws).map_err(SlipPathsError::Comparison)?;
    let heights = |f: &dyn Fn(f64) -> f64| comparison.reference.x.iter().map(|&x| f(x)).collect();
    let tq =
        TunedQuartic::fit(td, model, &[]).map_err(|e| SlipPathsError::TunedQuartic(e.into()))?;
    let fs = FreeSextic::fit(td, model, &[comparison.free_sextic_a])
        .map_err(|e| SlipPathsError::FreeSextic(e.into()))?;
    let tuned_quartic_y = heights(&|x| tq.path(x).y);
    let free_sextic_y = heights(&|x| fs.path(x).y);
    Ok(SlipPaths {
        comparison,
        tuned_quartic_y,
        free_sextic_y,
    })
}
