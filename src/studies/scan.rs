//! One design parameter over a grid (docs/model.md "Other studies the paper makes": the free
//! sextic over `a` in [-30, 10], single-hump force profiles for larger `a`, double-hump below
//! a threshold), and the threshold itself located by root finding rather than read off the
//! grid.
//!
//! The root function is `d2F/dt2` at mid-stance, from the family's generated second partials
//! (`DynamicsPartials::force_accel`) at the located mid-stance state. A symmetric stance has
//! `dF/dt = 0` there; the mid-stance is the single hump's top where `d2F/dt2 < 0` and the dip
//! between two humps where `d2F/dt2 > 0`, so the profile turns from single- to double-hump
//! where `d2F/dt2` changes sign. Brent's method (`pmb_core::optimize::try_brent_root`) refines
//! every sign change between neighbouring feasible grid points.
//!
//! The hump counter (docs/model.md "Events and metrics: the traps") counts a hump only where it
//! stands more than `1e-6 m g` above the dip between it and its neighbour, so just past the
//! root, where the dip is shallower than that, the count still says single-hump: the counted
//! flip lies a little beyond the located threshold, on the double-hump side.

use super::StepMetrics;
use super::family::FamilyRef;
pub use super::measure::{mid_force_accel, mid_force_accel_of};
use super::range::Grid;
use super::sweep::CellFailure;
use pmb_core::gait::GaitOptions;
use pmb_core::optimize::{TryOptimizeError, try_brent_root};
use pmb_core::stance::Workspace;
use pmb_core::{Model, TouchDown};

/// Tolerance of the threshold in the parameter.
pub const THRESHOLD_XTOL: f64 = 1e-9;
/// The method as reported.
pub const THRESHOLD_METHOD: &str = "Brent root of d2F/dt2 at mid-stance (generated second partials at the located mid-stance state)";

/// One grid point of a scan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScanRow {
    /// The scanned parameter's value.
    pub value: f64,
    /// The step there, or why there is none.
    pub outcome: Result<StepMetrics, CellFailure>,
    /// `d2F/dt2` at mid-stance, N/s^2 (`None` where the stance is infeasible).
    pub mid_force_accel: Option<f64>,
}

/// Where the profile turns between single and double hump.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HumpThreshold {
    /// The parameter value where `d2F/dt2` at mid-stance is zero.
    pub value: f64,
    /// The neighbouring grid points that bracket it.
    pub bracket: (f64, f64),
    /// Whether the double-hump side is below the threshold (the free sextic's case).
    pub double_below: bool,
    /// Gaits spent locating it.
    pub evaluations: usize,
}

/// A scan and its transitions.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanResult {
    /// The family scanned.
    pub family: FamilyRef,
    /// Index of the scanned parameter in the family's parameter vector.
    pub param_index: usize,
    /// Its name.
    pub param_name: &'static str,
    /// The family's parameters as given (the scanned one replaced by the grid's values).
    pub params: Vec<f64>,
    /// The values scanned.
    pub grid: Grid,
    /// One row per grid value, in order.
    pub rows: Vec<ScanRow>,
    /// Every located sign change of `d2F/dt2` at mid-stance, in grid order.
    pub transitions: Vec<HumpThreshold>,
    /// Why no transition was found, when there is none.
    pub no_transition_reason: Option<String>,
}

impl ScanResult {
    /// The first transition (the paper's threshold for the free sextic).
    pub fn threshold(&self) -> Option<&HumpThreshold> {
        self.transitions.first()
    }
}

/// Why a scan could not run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ScanError {
    #[error("family {family} has no parameter `{name}` ({})", if names.is_empty() { "it has none".to_string() } else { format!("it has: {}", names.join(", ")) })]
    /// The family has no parameter of that name.
    UnknownParam {
        /// The family.
        family: String,
        /// The name asked for.
        name: String,
        /// The family's parameters.
        names: Vec<&'static str>,
    },
    #[error("family {family} takes {expected} parameter value(s), got {got}")]
    /// The wrong number of parameter values was given.
    ParamCount {
        /// The family.
        family: String,
        /// How many it has.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    #[error("locating the threshold failed: {0}")]
    /// The threshold's root search failed.
    Root(String),
}

/// Scans parameter `name` of `family` over `grid` (the other parameters as in `params`, the
/// family's whole vector) and locates every single/double-hump transition.
#[allow(clippy::too_many_arguments)]
pub fn scan_param(
    family: &FamilyRef,
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    params: &[f64],
    name: &str,
    grid: &Grid,
    ws: &mut Workspace,
) -> Result<ScanResult, ScanError> {
    let (names, _) = family.params();
    let Some(index) = names.iter().position(|n| *n == name) else {
        return Err(ScanError::UnknownParam {
            family: family.as_str().to_string(),
            name: name.to_string(),
            names: names.to_vec(),
        });
    };
    if params.len() != names.len() {
        return Err(ScanError::ParamCount {
            family: family.as_str().to_string(),
            expected: names.len(),
            got: params.len(),
        });
    }
    let mut p = params.to_vec();
    let mut rows = Vec::with_capacity(grid.len());
    for value in grid.values() {
        p[index] = value;
        let outcome = family
            .step_metrics(td, model, &p, opts, ws)
            .map_err(|e| CellFailure::from(&e));
        let mid_force_accel = match outcome {
            Ok(_) => family
                .mid_force_accel(td, model, &p, opts, ws)
                .ok()
                .filter(|v| v.is_finite()),
            Err(_) => None,
        };
        rows.push(ScanRow {
            value,
            outcome,
            mid_force_accel,
        });
    }
    let mut transitions = Vec::new();
    for w in rows.windows(2) {
        let (Some(ga), Some(gb)) = (w[0].mid_force_accel, w[1].mid_force_accel) else {
            continue;
        };
        if (ga > 0.0) == (gb > 0.0) {
            continue;
        }
        let mut evaluations = 0;
        let root = try_brent_root(
            |v| {
                evaluations += 1;
                p[index] = v;
                family.mid_force_accel(td, model, &p, opts, ws)
            },
            w[0].value,
            w[1].value,
            THRESHOLD_XTOL,
        )
        .map_err(|e| match e {
            TryOptimizeError::Optimize(e) => ScanError::Root(e.to_string()),
            TryOptimizeError::Objective { x, source } => {
                ScanError::Root(format!("at {name} = {x}: {source}"))
            }
        })?;
        transitions.push(HumpThreshold {
            value: root.x,
            bracket: (w[0].value, w[1].value),
            double_below: ga > 0.0,
            evaluations,
        });
    }
    let no_transition_reason = transitions.is_empty().then(|| {
        let feasible: Vec<&ScanRow> = rows
            .iter()
            .filter(|r| r.mid_force_accel.is_some())
            .collect();
        match feasible.as_slice() {
            [] => "no feasible gait on the grid".to_string(),
            [_] => "only one feasible grid point".to_string(),
            f => format!(
                "d2F/dt2 at mid-stance keeps its sign ({}) between neighbouring feasible grid points: the profile stays {} over {} = {}..{}",
                if f[0].mid_force_accel.unwrap_or(0.0) > 0.0 { "positive" } else { "negative" },
                if f[0].mid_force_accel.unwrap_or(0.0) > 0.0 {
                    "with a dip at mid-stance (double-hump or end-peaked)"
                } else {
                    "peaked at mid-stance (single-hump)"
                },
                name,
                f[0].value,
                f[f.len() - 1].value
            ),
        }
    });
    p[index] = params[index];
    Ok(ScanResult {
        family: family.clone(),
        param_index: index,
        param_name: names[index],
        params: p,
        grid: *grid,
        rows,
        transitions,
        no_transition_reason,
    })
}
