//! A family swept over a grid of attack angles `theta0` and velocity angles `beta0` at one
//! touch-down speed (docs/model.md "Other studies the paper makes": the tuned quartic at
//! `V = 3 m/s`, both angles 1..34 deg, with COT and max-force maps and the trade-off index
//! `NI = COT / 0.2454 + Fmax / 1295` minimised over the grid).
//!
//! The grid runs in parallel (rayon, one [`Workspace`] per worker through `map_init`); a cell
//! keeps [`StepMetrics`] or the failure's kind from the fixed vocabulary of
//! [`GaitError::kind`], so an infeasible cell is a result, never a stop. [`shard`] splits a
//! sweep across machines: each shard runs its share of the cells through the same code, and
//! merging the parts gives this module's [`SweepResult`] again.

pub mod shard;

use std::collections::BTreeMap;
use std::io;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;
use serde_json::{Value, json};

use super::family::FamilyRef;
use super::range::Grid;
use super::{StepMetrics, csv_num, num};
use pmb_core::Model;
use pmb_core::TouchDown;
use pmb_core::gait::{GaitError, GaitOptions};
use pmb_core::stance::Workspace;

/// NI's COT normaliser: the tuned quartic's COT in the paper's Table 1.
pub const NI_COT_REF: f64 = 0.2454;
/// NI's force normaliser, N: the tuned quartic's (maximum = mid-stance) force in Table 1.
pub const NI_FORCE_REF_N: f64 = 1295.0;
/// NI as written into `summary.json`.
pub const NI_DEFINITION: &str = "COT/0.2454 + max_force_n/1295";
/// The touch-down speed of the paper's sweep, m/s.
pub const PAPER_SPEED_MPS: f64 = 3.0;

/// The trade-off index `NI = COT / 0.2454 + Fmax / 1295` (docs/model.md).
pub fn ni(cot: f64, max_force_n: f64) -> f64 {
    cot / NI_COT_REF + max_force_n / NI_FORCE_REF_N
}

/// What to sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    /// A PMB family (SLIP has no free attack angle: its gait is periodic at one angle only).
    pub family: FamilyRef,
    /// The family's design parameters (its defaults when empty is not allowed: give them all).
    pub params: Vec<f64>,
    /// Touch-down speed `V`, m/s.
    pub speed_mps: f64,
    /// Attack angles, deg, each in (0, 90).
    pub theta0_deg: Grid,
    /// Velocity angles below the horizontal, deg, each in [0, 90).
    pub beta0_deg: Grid,
    /// Body mass, leg length, stiffness, gravity.
    pub model: Model,
    /// `verify` is usually false for sweeps (forward dynamics doubles the cost).
    pub options: GaitOptions,
    /// The highest step frequency `1 / (stance time + flight time)` an optimum may have, Hz:
    /// cells above it stay in the results (and the CSV, marked) but not in the optima.
    /// `None`: no limit.
    pub max_step_frequency_hz: Option<f64>,
}

/// The step frequency as written into `summary.json`.
pub const STEP_FREQUENCY_DEFINITION: &str = "1/(stance_time_s + flight_time_s)";

impl SweepSpec {
    /// The paper's sweep of `family` at tolerance `rtol`: `V = 3 m/s`, both angles 1..34 deg
    /// in 1 deg steps, the paper's model, no verification.
    pub fn paper(family: impl Into<FamilyRef>, rtol: f64) -> SweepSpec {
        let family = family.into();
        let grid = Grid::new(1.0, 34.0, 1.0).expect("a valid grid");
        SweepSpec {
            params: family.params().1.to_vec(),
            family,
            speed_mps: PAPER_SPEED_MPS,
            theta0_deg: grid,
            beta0_deg: grid,
            model: Model::PAPER,
            options: GaitOptions {
                verify: false,
                ..GaitOptions::new(rtol)
            },
            max_step_frequency_hz: None,
        }
    }
}

/// Why a sweep could not start (checked before any cell runs).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SweepError {
    #[error(
        "family slip cannot be swept over the attack angle: its gait is periodic at one angle only (the SLIP fixed point); sweep a PMB family"
    )]
    /// SLIP was asked for.
    Slip,
    #[error(
        "the grid has {theta0} attack angles x {beta0} velocity angles = {cells} cells, more than {MAX_CELLS} (use larger steps)"
    )]
    /// The grid has more cells than [`MAX_CELLS`].
    TooManyCells {
        /// Attack angles in the grid.
        theta0: usize,
        /// Velocity angles in the grid.
        beta0: usize,
        /// Their product.
        cells: u128,
    },
    #[error("family {family} takes {expected} parameter value(s), got {got}")]
    /// The wrong number of parameter values.
    ParamCount {
        /// The family.
        family: String,
        /// How many it has.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    #[error("touch-down speed must be a positive finite number of m/s, got {0}")]
    /// The speed is not positive and finite (m/s).
    Speed(f64),
    #[error("attack angles must lie strictly between 0 and 90 deg, the grid {0} does not")]
    /// Some attack angle of the grid lies outside (0, 90) deg.
    Theta0(Grid),
    #[error("velocity angles must lie in [0, 90) deg below the horizontal, the grid {0} does not")]
    /// Some velocity angle of the grid lies outside [0, 90) deg.
    Beta0(Grid),
    #[error("the step frequency limit must be a positive finite number of Hz, got {0}")]
    /// The step frequency limit is not a positive finite number (Hz).
    StepFrequency(f64),
}

/// A cell that produced no gait: the reason in the fixed vocabulary of [`GaitError::kind`]
/// and the stance time at which it happened.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellFailure {
    /// Why, in the vocabulary of `GaitError::kind`.
    pub kind: &'static str,
    /// Stance time of the failure, s, where it has one.
    pub t_s: Option<f64>,
}

impl From<&GaitError> for CellFailure {
    fn from(e: &GaitError) -> Self {
        CellFailure {
            kind: e.kind(),
            t_s: e.t_s(),
        }
    }
}

/// One grid point's outcome.
pub type Cell = Result<StepMetrics, CellFailure>;

/// The reason given when a gait came out with a non-finite number (never seen; kept so that
/// no NaN can reach a file).
pub const NON_FINITE: &str = "non-finite-result";

/// A finished sweep: the axes and one outcome per cell.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepResult {
    /// The spec that was run.
    pub spec: SweepSpec,
    /// The attack-angle axis, deg (rows).
    pub theta0_deg: Vec<f64>,
    /// The velocity-angle axis, deg (columns).
    pub beta0_deg: Vec<f64>,
    /// Row-major: cell `(i, j)` at `i * beta0_deg.len() + j` is `(theta0_deg[i], beta0_deg[j])`.
    pub cells: Vec<Cell>,
    /// Wall time of the grid, s.
    pub wall_time_s: f64,
}

/// A grid cell that minimises a quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepOptimum {
    /// Row index (attack angle).
    pub i: usize,
    /// Column index (velocity angle).
    pub j: usize,
    /// Attack angle, deg.
    pub theta0_deg: f64,
    /// Velocity angle below the horizontal, deg.
    pub beta0_deg: f64,
    /// Cost of transport there.
    pub cot: f64,
    /// Max leg force there, N.
    pub max_force_n: f64,
    /// `NI = COT / 0.2454 + Fmax / 1295` there.
    pub ni: f64,
    /// On the edge of the swept grid: the true optimum may lie outside the range.
    pub on_boundary: bool,
    /// A neighbouring cell (of the 8) is infeasible: the optimum sits on the feasible
    /// region's edge.
    pub next_to_infeasible: bool,
    /// Steps per second of the optimum's gait, Hz.
    pub step_frequency_hz: f64,
    /// A neighbouring feasible cell (of the 8) lies above the step frequency limit: the
    /// optimum sits on the limit rather than inside the allowed region.
    pub next_to_step_frequency_limit: bool,
}

/// The grid's optima and counts.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSummary {
    /// The cell of least cost of transport.
    pub min_cot: Option<SweepOptimum>,
    /// The cell of least max force.
    pub min_max_force: Option<SweepOptimum>,
    /// The cell of least NI.
    pub min_ni: Option<SweepOptimum>,
    /// The cell of least knee torque, when the sweep has a leg.
    pub min_max_knee_torque: Option<SweepOptimum>,
    /// Number of feasible cells.
    pub feasible: usize,
    /// Infeasible cells by reason.
    pub infeasible: BTreeMap<&'static str, usize>,
    /// Feasible cells above the step frequency limit (left out of the optima).
    pub above_step_frequency_limit: usize,
}

/// Evaluates one cell.
pub fn sweep_cell(spec: &SweepSpec, theta0_deg: f64, beta0_deg: f64, ws: &mut Workspace) -> Cell {
    let td = match TouchDown::from_speed(
        theta0_deg.to_radians(),
        spec.speed_mps,
        beta0_deg.to_radians(),
        &spec.model,
    ) {
        Ok(td) => td,
        Err(_) => {
            return Err(CellFailure {
                kind: "invalid-input",
                t_s: None,
            });
        }
    };
    match spec
        .family
        .step_metrics(&td, &spec.model, &spec.params, &spec.options, ws)
    {
        Ok(m) if m.is_finite() => Ok(m),
        Ok(_) => Err(CellFailure {
            kind: NON_FINITE,
            t_s: None,
        }),
        Err(e) => Err(CellFailure::from(&e)),
    }
}

/// The most cells a sweep may have: the product of the axes' point counts (each axis alone
/// is bounded by [`super::range::MAX_POINTS`]).
pub const MAX_CELLS: usize = 1_000_000;

/// Refuses a grid of more than [`MAX_CELLS`] cells, naming both counts and the product.
pub fn check_cells(theta0: &Grid, beta0: &Grid) -> Result<(), SweepError> {
    let (nt, nb) = (theta0.len(), beta0.len());
    match nt.checked_mul(nb) {
        Some(n) if n <= MAX_CELLS => Ok(()),
        _ => Err(SweepError::TooManyCells {
            theta0: nt,
            beta0: nb,
            cells: nt as u128 * nb as u128,
        }),
    }
}

/// Checks a spec before any cell runs.
pub fn check_spec(spec: &SweepSpec) -> Result<(), SweepError> {
    if spec.family.is_slip() {
        return Err(SweepError::Slip);
    }
    let expected = spec.family.params().0.len();
    if spec.params.len() != expected {
        return Err(SweepError::ParamCount {
            family: spec.family.as_str().to_string(),
            expected,
            got: spec.params.len(),
        });
    }
    if !(spec.speed_mps.is_finite() && spec.speed_mps > 0.0) {
        return Err(SweepError::Speed(spec.speed_mps));
    }
    if let Some(hz) = spec.max_step_frequency_hz
        && !(hz.is_finite() && hz > 0.0)
    {
        return Err(SweepError::StepFrequency(hz));
    }
    check_cells(&spec.theta0_deg, &spec.beta0_deg)?;
    let t = &spec.theta0_deg;
    if !(t.start > 0.0 && t.value(t.len() - 1) < 90.0) {
        return Err(SweepError::Theta0(*t));
    }
    let b = &spec.beta0_deg;
    if !(b.start >= 0.0 && b.value(b.len() - 1) < 90.0) {
        return Err(SweepError::Beta0(*b));
    }
    Ok(())
}

/// The cells at row-major `indices` of the grid `theta x beta`, in parallel and in the order
/// of `indices`: the one code path of [`run_sweep`] and of a shard ([`shard::run_shard`]), so
/// that a sharded sweep computes every cell exactly as the unsharded one does.
fn evaluate(
    spec: &SweepSpec,
    theta: &[f64],
    beta: &[f64],
    indices: impl IndexedParallelIterator<Item = usize>,
    on_cell: &(dyn Fn() + Sync),
) -> Vec<Cell> {
    let nb = beta.len();
    indices
        .map_init(Workspace::new, |ws, k| {
            let cell = sweep_cell(spec, theta[k / nb], beta[k % nb], ws);
            on_cell();
            cell
        })
        .collect()
}

/// Runs the grid in parallel; `on_cell` is called once per finished cell (a progress bar).
pub fn run_sweep(spec: &SweepSpec, on_cell: &(dyn Fn() + Sync)) -> Result<SweepResult, SweepError> {
    check_spec(spec)?;
    let theta = spec.theta0_deg.values();
    let beta = spec.beta0_deg.values();
    let start = Instant::now();
    let cells = evaluate(
        spec,
        &theta,
        &beta,
        (0..theta.len() * beta.len()).into_par_iter(),
        on_cell,
    );
    Ok(SweepResult {
        spec: spec.clone(),
        theta0_deg: theta,
        beta0_deg: beta,
        cells,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

impl SweepResult {
    /// The outcome at `(theta0_deg[i], beta0_deg[j])`.
    pub fn cell(&self, i: usize, j: usize) -> &Cell {
        &self.cells[i * self.beta0_deg.len() + j]
    }

    /// A quantity over the grid, `None` where the cell is infeasible (row-major like
    /// [`SweepResult::cells`]), for contour maps.
    pub fn field(&self, f: impl Fn(&StepMetrics) -> f64) -> Vec<Option<f64>> {
        self.cells
            .iter()
            .map(|c| c.as_ref().ok().map(&f).filter(|v| v.is_finite()))
            .collect()
    }

    /// Whether a feasible cell's gait lies within the spec's step frequency limit (always,
    /// without a limit).
    pub fn within_step_frequency_limit(&self, m: &StepMetrics) -> bool {
        self.spec
            .max_step_frequency_hz
            .is_none_or(|hz| m.step_frequency_hz() <= hz)
    }

    fn optimum(&self, key: impl Fn(&StepMetrics) -> f64) -> Option<SweepOptimum> {
        let (nt, nb) = (self.theta0_deg.len(), self.beta0_deg.len());
        let mut best: Option<(usize, usize, StepMetrics, f64)> = None;
        for i in 0..nt {
            for j in 0..nb {
                if let Ok(m) = self.cell(i, j)
                    && self.within_step_frequency_limit(m)
                {
                    let v = key(m);
                    if v.is_finite() && best.as_ref().is_none_or(|b| v < b.3) {
                        best = Some((i, j, *m, v));
                    }
                }
            }
        }
        let (i, j, m, _) = best?;
        let mut next_to_infeasible = false;
        let mut next_to_step_frequency_limit = false;
        for di in -1i64..=1 {
            for dj in -1i64..=1 {
                let (a, b) = (i as i64 + di, j as i64 + dj);
                if (0..nt as i64).contains(&a) && (0..nb as i64).contains(&b) {
                    match self.cell(a as usize, b as usize) {
                        Err(_) => next_to_infeasible = true,
                        Ok(n) if !self.within_step_frequency_limit(n) => {
                            next_to_step_frequency_limit = true;
                        }
                        Ok(_) => {}
                    }
                }
            }
        }
        Some(SweepOptimum {
            i,
            j,
            theta0_deg: self.theta0_deg[i],
            beta0_deg: self.beta0_deg[j],
            cot: m.cot,
            max_force_n: m.max_force_n,
            ni: ni(m.cot, m.max_force_n),
            on_boundary: i == 0 || j == 0 || i + 1 == nt || j + 1 == nb,
            next_to_infeasible,
            step_frequency_hz: m.step_frequency_hz(),
            next_to_step_frequency_limit,
        })
    }

    /// The optima and the counts of feasible and infeasible cells.
    pub fn summary(&self) -> SweepSummary {
        let mut infeasible = BTreeMap::new();
        let mut feasible = 0;
        let mut above_step_frequency_limit = 0;
        for c in &self.cells {
            match c {
                Ok(m) => {
                    feasible += 1;
                    if !self.within_step_frequency_limit(m) {
                        above_step_frequency_limit += 1;
                    }
                }
                Err(f) => *infeasible.entry(f.kind).or_insert(0) += 1,
            }
        }
        SweepSummary {
            min_cot: self.optimum(|m| m.cot),
            min_max_force: self.optimum(|m| m.max_force_n),
            min_ni: self.optimum(|m| ni(m.cot, m.max_force_n)),
            min_max_knee_torque: self.optimum(|m| m.max_knee_torque_nm.unwrap_or(f64::NAN)),
            feasible,
            infeasible,
            above_step_frequency_limit,
        }
    }

    /// `sweep.csv`: one header row, one row per cell (theta0 outer, beta0 inner); infeasible
    /// cells keep their row with `feasible=false`, the reason and empty numbers. No NaN.
    /// `within_step_frequency_limit` says whether a feasible cell may be an optimum (true
    /// everywhere without a limit).
    pub fn csv(&self) -> String {
        // With a leg, the knee torque closes each row (docs/model.md "A robot's leg").
        let knee = self.spec.options.leg.is_some();
        let mut s = String::from(
            "theta0_deg,beta0_deg,feasible,reason,cot,max_force_n,stance_time_s,step_length_m,humps,profile,start_force_n,mid_force_n,work_j,ni,periodic,verification_error_m,failure_t_s,step_frequency_hz,within_step_frequency_limit",
        );
        s.push_str(if knee { ",max_knee_torque_nm\n" } else { "\n" });
        let nb = self.beta0_deg.len();
        for (k, c) in self.cells.iter().enumerate() {
            let (t, b) = (self.theta0_deg[k / nb], self.beta0_deg[k % nb]);
            match c {
                Ok(m) => s.push_str(&format!(
                    "{},{},true,,{},{},{},{},{},{},{},{},{},{},{},{},,{},{}",
                    csv_num(t),
                    csv_num(b),
                    csv_num(m.cot),
                    csv_num(m.max_force_n),
                    csv_num(m.stance_time_s),
                    csv_num(m.step_length_m),
                    m.humps,
                    m.profile.as_str(),
                    csv_num(m.start_force_n),
                    csv_num(m.mid_force_n),
                    csv_num(m.work_j),
                    csv_num(ni(m.cot, m.max_force_n)),
                    m.periodic,
                    m.verification_error_m.map_or(String::new(), csv_num),
                    csv_num(m.step_frequency_hz()),
                    self.within_step_frequency_limit(m),
                )),
                Err(f) => s.push_str(&format!(
                    "{},{},false,{},,,,,,,,,,,,,{},,",
                    csv_num(t),
                    csv_num(b),
                    f.kind,
                    f.t_s.map_or(String::new(), csv_num),
                )),
            }
            if knee {
                s.push(',');
                if let Ok(m) = c {
                    s.push_str(&m.max_knee_torque_nm.map_or(String::new(), csv_num));
                }
            }
            s.push('\n');
        }
        s
    }

    /// `summary.json`: the optima, the counts and everything that produced them.
    pub fn summary_value(&self) -> Value {
        let sum = self.summary();
        let opt = |o: &Option<SweepOptimum>| match o {
            None => Value::Null,
            Some(o) => json!({
                "theta0_deg": num(o.theta0_deg),
                "beta0_deg": num(o.beta0_deg),
                "cot": num(o.cot),
                "max_force_n": num(o.max_force_n),
                "ni": num(o.ni),
                "on_boundary": o.on_boundary,
                "next_to_infeasible": o.next_to_infeasible,
                "step_frequency_hz": num(o.step_frequency_hz),
                "next_to_step_frequency_limit": o.next_to_step_frequency_limit,
            }),
        };
        let grid = |g: &Grid, values: &[f64]| json!({"start": num(g.start), "stop": num(g.stop), "step": num(g.step), "n": values.len(), "rule": super::range::GRID_RULE});
        let spec = &self.spec;
        let names = spec.family.params().0;
        let params: serde_json::Map<String, Value> = names
            .iter()
            .zip(&spec.params)
            .map(|(n, v)| (n.to_string(), num(*v)))
            .collect();
        let m = &spec.model;
        let mut v = json!({
            "family": spec.family.as_str(),
            "params": params,
            "speed_mps": num(spec.speed_mps),
            "theta0_deg": grid(&spec.theta0_deg, &self.theta0_deg),
            "beta0_deg": grid(&spec.beta0_deg, &self.beta0_deg),
            "rtol": num(spec.options.stance.rtol),
            "verified": spec.options.verify,
            "verification_note": if spec.options.verify {
                "every feasible cell was replayed through the forward dynamics (verification_error_m in sweep.csv)"
            } else {
                "cells were not verified against forward dynamics (GaitOptions.verify = false; pass --verify to do so)"
            },
            "model": {
                "mass_kg": num(m.mass),
                "leg_length_m": num(m.leg_length),
                "stiffness_n_per_m": num(m.stiffness),
                "gravity_mps2": num(m.gravity),
            },
            "cells": self.cells.len(),
            "feasible": sum.feasible,
            "infeasible": self.cells.len() - sum.feasible,
            "infeasible_by_reason": sum.infeasible,
            "ni_definition": NI_DEFINITION,
            "max_step_frequency_hz": spec.max_step_frequency_hz.map_or(Value::Null, num),
            "step_frequency_definition": STEP_FREQUENCY_DEFINITION,
            "above_step_frequency_limit": sum.above_step_frequency_limit,
            "min_cot": opt(&sum.min_cot),
            "min_max_force": opt(&sum.min_max_force),
            "min_ni": opt(&sum.min_ni),
            "wall_time_s": num(self.wall_time_s),
        });
        if let (Some(leg), Value::Object(o)) = (spec.options.leg, &mut v) {
            o.insert(
                "leg".into(),
                json!({"thigh_m": num(leg.thigh_m), "shank_m": num(leg.shank_m), "gear": num(leg.gear)}),
            );
            let mut knee = opt(&sum.min_max_knee_torque);
            if let (Some(best), Value::Object(k)) = (&sum.min_max_knee_torque, &mut knee)
                && let Ok(m) = self.cell(best.i, best.j)
            {
                k.insert(
                    "max_knee_torque_nm".into(),
                    m.max_knee_torque_nm.map_or(Value::Null, num),
                );
            }
            o.insert("min_max_knee_torque".into(), knee);
        }
        v
    }
}

/// A contour map of one sweep quantity over (attack angle, velocity angle), as SVG.
pub fn contour_svg(
    result: &SweepResult,
    title: &str,
    value_label: &str,
    value: impl Fn(&StepMetrics) -> f64,
    marker: Option<&SweepOptimum>,
) -> Result<String, crate::plot::PlotError> {
    let (nt, nb) = (result.theta0_deg.len(), result.beta0_deg.len());
    let field = result.field(value);
    // The sweep stores theta0 outer; the plot grid wants y (beta0) outer.
    let values = (0..nb)
        .flat_map(|j| (0..nt).map(move |i| (i, j)))
        .map(|(i, j)| field[i * nb + j])
        .collect();
    let grid = crate::plot::Grid {
        xs: result.theta0_deg.clone(),
        ys: result.beta0_deg.clone(),
        values,
    };
    let mut map = crate::plot::ContourMap::new(
        title,
        "attack angle theta0 (deg)",
        "velocity angle beta0 below horizontal (deg)",
        value_label,
        grid,
    );
    if let Some(m) = marker {
        map = map.with_marker(m.theta0_deg, m.beta0_deg, format!("min NI {:.3}", m.ni));
    }
    crate::plot::contour_map_svg(&map, 900, 640)
}

/// The tables a sweep writes into its folder.
pub const TABLES: [&str; 2] = ["sweep.csv", "summary.json"];
/// The figures [`write_figures`] writes into the sweep's folder.
pub const FIGURES: [&str; 2] = ["cot.svg", "max_force.svg"];
/// The knee torque's map, drawn when the sweep has a leg.
pub const KNEE_FIGURE: &str = "knee_torque.svg";
/// Every figure a sweep may write (an earlier run's are removed before a new set).
pub const ALL_FIGURES: [&str; 3] = [FIGURES[0], FIGURES[1], KNEE_FIGURE];

/// A sweep with one attack angle or one velocity angle (1 x N, N x 1) has no area to map:
/// one sweep quantity against the angle that varies, as a line chart in SVG. Infeasible
/// cells leave gaps in the line.
pub fn line_svg(
    result: &SweepResult,
    title: &str,
    value_label: &str,
    value: impl Fn(&StepMetrics) -> f64,
    marker: Option<&SweepOptimum>,
) -> Result<String, crate::plot::PlotError> {
    use crate::plot::{LineChart, Series, palette};
    let field = result.field(value);
    let (theta, beta) = (&result.theta0_deg, &result.beta0_deg);
    let along_theta = beta.len() == 1 && theta.len() > 1;
    let (xs, x_label, held) = if along_theta {
        (
            theta,
            "attack angle theta0 (deg)",
            format!("beta0 = {} deg", pmb_core::numfmt::Num(beta[0])),
        )
    } else {
        (
            beta,
            "velocity angle beta0 below horizontal (deg)",
            format!("theta0 = {} deg", pmb_core::numfmt::Num(theta[0])),
        )
    };
    let mut chart = LineChart::new(title, x_label, value_label);
    let mut run: Vec<(f64, f64)> = Vec::new();
    let flush = |run: &mut Vec<(f64, f64)>, chart: &mut LineChart| {
        if !run.is_empty() {
            let label = if chart.series.is_empty() {
                held.clone()
            } else {
                String::new()
            };
            chart
                .series
                .push(Series::new(label, std::mem::take(run)).with_color(palette(0)));
        }
    };
    for (x, v) in xs.iter().zip(&field) {
        match v {
            Some(v) => run.push((*x, *v)),
            None => flush(&mut run, &mut chart),
        }
    }
    flush(&mut run, &mut chart);
    if let Some(m) = marker {
        let x = if along_theta {
            m.theta0_deg
        } else {
            m.beta0_deg
        };
        if let Some(y) = xs
            .iter()
            .zip(&field)
            .find(|(xi, _)| **xi == x)
            .and_then(|(_, v)| *v)
        {
            chart = chart.with_marker(x, y, format!("min NI {:.3}", m.ni));
        }
    }
    crate::plot::line_chart_svg(&chart, 900, 640)
}

/// Writes the sweep's figures ([`FIGURES`]: `cot.svg`, `max_force.svg`) into `dir`,
/// atomically: contour maps over both angles, or line charts against the varying angle for
/// a 1 x N or N x 1 sweep. A sweep with no feasible cell has nothing to draw: no figure, and
/// no error (a sweep never fails on its infeasible points).
pub fn write_figures(result: &SweepResult, dir: &Path) -> io::Result<Vec<PathBuf>> {
    let summary = result.summary();
    if summary.feasible == 0 {
        return Ok(Vec::new());
    }
    let one_axis = result.theta0_deg.len() == 1 || result.beta0_deg.len() == 1;
    let name = result.spec.family.as_str();
    let speed = pmb_core::numfmt::Num(result.spec.speed_mps);
    let knee = |m: &StepMetrics| m.max_knee_torque_nm.unwrap_or(f64::NAN);
    let mut figures = vec![
        (
            FIGURES[0],
            format!("{name}: cost of transport (V = {speed} m/s)"),
            "cost of transport (1)".to_string(),
            &(|m: &StepMetrics| m.cot) as &dyn Fn(&StepMetrics) -> f64,
        ),
        (
            FIGURES[1],
            format!("{name}: maximum leg force (V = {speed} m/s)"),
            "maximum leg force (N)".to_string(),
            &|m: &StepMetrics| m.max_force_n,
        ),
    ];
    if let Some(leg) = result.spec.options.leg {
        figures.push((
            KNEE_FIGURE,
            format!(
                "{name}: largest knee torque (V = {speed} m/s; thigh {} m, shank {} m)",
                pmb_core::numfmt::Num(leg.thigh_m),
                pmb_core::numfmt::Num(leg.shank_m)
            ),
            "maximum knee torque (N m)".to_string(),
            &knee,
        ));
    }
    let mut written = Vec::new();
    for (file, title, label, value) in figures {
        let svg = if one_axis {
            line_svg(result, &title, &label, value, summary.min_ni.as_ref())
        } else {
            contour_svg(result, &title, &label, value, summary.min_ni.as_ref())
        }
        .map_err(|e| io::Error::other(format!("figure {file}: {e}")))?;
        let path = dir.join(file);
        crate::output::write_atomic(&path, svg.as_bytes())?;
        written.push(path);
    }
    Ok(written)
}
