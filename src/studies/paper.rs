//! The paper's own studies over its built-in families (docs/model.md "What the paper reports
//! (Table 1)", "Other studies the paper makes"): Table 1 at one touch-down and the free
//! sextic's min-max-force `a`.

use crate::catalog::FamilyName;
use pmb_core::gait::{Gait, GaitError, GaitOptions};
use pmb_core::optimize::{TryOptimizeError, try_minimize_bounded};
use pmb_core::stance::Workspace;
use pmb_core::{Model, TouchDown};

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
