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
//!
//! The general sweep ([`Over`], `pmb sweep --over`; docs/model.md "Other studies the paper
//! makes", general sweeps) runs the same engine over any axes: touch-down variables, the
//! model and the family's parameters, each cell the gait planned at its point. The two-angle
//! sweep is its two-dimensional case ([`SweepSpec::axes`]).

pub mod shard;

use std::collections::BTreeMap;
#[cfg(feature = "plot")]
use std::io;
#[cfg(feature = "plot")]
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
use pmb_core::numfmt::Num;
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
    /// The general sweep (`pmb sweep --over`): its axes and the touch-down they vary. `None`:
    /// the two-angle sweep `theta0_deg x beta0_deg` at `speed_mps`, which is the
    /// two-dimensional case of the same engine ([`SweepSpec::axes`]). With `Some`,
    /// `speed_mps`, `theta0_deg` and `beta0_deg` are not read.
    pub over: Option<Over>,
}

/// A variable a general sweep can run over (`pmb sweep --over NAME=SPEC`).
#[derive(Clone, Debug, PartialEq)]
pub enum Variable {
    /// Attack angle from the vertical, deg.
    Theta0Deg,
    /// Velocity angle below the horizontal, deg (with the speed: the polar velocity).
    Beta0Deg,
    /// Touch-down speed `|v|`, m/s, at the fixed (or swept) `beta0`.
    Speed,
    /// Horizontal touch-down velocity, m/s (with `vy`: the Cartesian velocity).
    Vx,
    /// Vertical touch-down velocity, m/s, negative = downward.
    Vy,
    /// Body mass, kg.
    Mass,
    /// Free leg length `r0`, m.
    LegLength,
    /// SLIP leg stiffness, N/m.
    Stiffness,
    /// Gravity, m/s^2.
    Gravity,
    /// A design parameter of the family, by name.
    Param(String),
}

/// The variables' names as `--over` takes them (a parameter is `param:NAME`).
pub const VARIABLE_NAMES: &str =
    "theta0-deg, beta0-deg, speed, vx, vy, mass, leg-length, stiffness, gravity, param:NAME";

impl Variable {
    /// The variable `--over NAME=...` names, `None` for an unknown name.
    pub fn parse(name: &str) -> Option<Variable> {
        Some(match name {
            "theta0-deg" => Variable::Theta0Deg,
            "beta0-deg" => Variable::Beta0Deg,
            "speed" => Variable::Speed,
            "vx" => Variable::Vx,
            "vy" => Variable::Vy,
            "mass" => Variable::Mass,
            "leg-length" => Variable::LegLength,
            "stiffness" => Variable::Stiffness,
            "gravity" => Variable::Gravity,
            _ => match name.strip_prefix("param:") {
                Some(p) if !p.is_empty() => Variable::Param(p.to_string()),
                _ => return None,
            },
        })
    }

    /// The name as `--over` takes it.
    pub fn name(&self) -> String {
        match self {
            Variable::Param(p) => format!("param:{p}"),
            other => other.fixed_name().to_string(),
        }
    }

    fn fixed_name(&self) -> &'static str {
        match self {
            Variable::Theta0Deg => "theta0-deg",
            Variable::Beta0Deg => "beta0-deg",
            Variable::Speed => "speed",
            Variable::Vx => "vx",
            Variable::Vy => "vy",
            Variable::Mass => "mass",
            Variable::LegLength => "leg-length",
            Variable::Stiffness => "stiffness",
            Variable::Gravity => "gravity",
            Variable::Param(_) => "param",
        }
    }

    /// Its `sweep.csv` column, with the unit in the name (`speed_mps`, `param_a`).
    pub fn column(&self) -> String {
        match self {
            Variable::Theta0Deg => "theta0_deg".into(),
            Variable::Beta0Deg => "beta0_deg".into(),
            Variable::Speed => "speed_mps".into(),
            Variable::Vx => "vx_mps".into(),
            Variable::Vy => "vy_mps".into(),
            Variable::Mass => "mass_kg".into(),
            Variable::LegLength => "leg_length_m".into(),
            Variable::Stiffness => "stiffness_n_per_m".into(),
            Variable::Gravity => "gravity_mps2".into(),
            Variable::Param(p) => format!("param_{p}"),
        }
    }

    /// A figure's axis label, with the unit.
    pub fn label(&self) -> String {
        match self {
            Variable::Theta0Deg => "attack angle theta0 (deg)".into(),
            Variable::Beta0Deg => "velocity angle beta0 below horizontal (deg)".into(),
            Variable::Speed => "touch-down speed V (m/s)".into(),
            Variable::Vx => "horizontal touch-down velocity vx0 (m/s)".into(),
            Variable::Vy => "vertical touch-down velocity vy0 (m/s)".into(),
            Variable::Mass => "body mass (kg)".into(),
            Variable::LegLength => "leg length r0 (m)".into(),
            Variable::Stiffness => "leg stiffness (N/m)".into(),
            Variable::Gravity => "gravity (m/s^2)".into(),
            Variable::Param(p) => format!("family parameter {p} (1)"),
        }
    }

    /// A short name for a value in text (`theta0 = 10 deg`).
    pub fn short(&self) -> String {
        match self {
            Variable::Theta0Deg => "theta0".into(),
            Variable::Beta0Deg => "beta0".into(),
            Variable::Speed => "V".into(),
            Variable::Vx => "vx0".into(),
            Variable::Vy => "vy0".into(),
            Variable::Mass => "mass".into(),
            Variable::LegLength => "r0".into(),
            Variable::Stiffness => "stiffness".into(),
            Variable::Gravity => "gravity".into(),
            Variable::Param(p) => p.clone(),
        }
    }

    /// The unit after a value in text (`""` for a parameter).
    pub fn unit(&self) -> &'static str {
        match self {
            Variable::Theta0Deg | Variable::Beta0Deg => " deg",
            Variable::Speed | Variable::Vx | Variable::Vy => " m/s",
            Variable::Mass => " kg",
            Variable::LegLength => " m",
            Variable::Stiffness => " N/m",
            Variable::Gravity => " m/s^2",
            Variable::Param(_) => "",
        }
    }
}

/// The values of one axis: a grid `A:B:STEP` (both ends kept) or an explicit list.
#[derive(Clone, Debug, PartialEq)]
pub enum AxisValues {
    /// `A:B:STEP` ([`Grid`]).
    Grid(Grid),
    /// `v1,v2,...`: at least one value, finite, strictly increasing.
    List(Vec<f64>),
}

/// One axis of a general sweep: a variable and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// What varies.
    pub variable: Variable,
    /// Its values.
    pub values: AxisValues,
}

impl Axis {
    /// The axis' points, in order.
    pub fn points(&self) -> Vec<f64> {
        match &self.values {
            AxisValues::Grid(g) => g.values(),
            AxisValues::List(v) => v.clone(),
        }
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        match &self.values {
            AxisValues::Grid(g) => g.len(),
            AxisValues::List(v) => v.len(),
        }
    }

    /// Always false for a checked axis (at least one point).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values as typed: `A:B:STEP` or `v1,v2,...`.
    pub fn spec_text(&self) -> String {
        match &self.values {
            AxisValues::Grid(g) => g.to_string(),
            AxisValues::List(v) => v
                .iter()
                .map(|x| Num(*x).to_string())
                .collect::<Vec<_>>()
                .join(","),
        }
    }
}

/// The touch-down velocity a general sweep holds fixed or varies: `pmb gait`'s two forms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Velocity {
    /// Speed `|v|`, m/s, and angle below the horizontal, deg.
    Polar {
        /// m/s.
        speed_mps: f64,
        /// deg.
        beta0_deg: f64,
    },
    /// Horizontal and vertical components, m/s.
    Cartesian {
        /// m/s, positive.
        vx_mps: f64,
        /// m/s, not positive.
        vy_mps: f64,
    },
}

/// A general sweep: the axes (the first outermost, the last fastest in `sweep.csv`) and the
/// touch-down of every variable not swept (the model and the parameters are the spec's).
#[derive(Clone, Debug, PartialEq)]
pub struct Over {
    /// The swept variables, at least one, none twice.
    pub axes: Vec<Axis>,
    /// The attack angle when not swept, deg; `None`: each cell's SLIP periodic angle for its
    /// velocity and model (`pmb gait`'s default, docs/model.md "Touch-down").
    pub theta0_deg: Option<f64>,
    /// The velocity when neither of its components is swept, and the fixed component when
    /// one is.
    pub velocity: Velocity,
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
            over: None,
        }
    }

    /// The sweep's axes, the first outermost: `over`'s, or the two-angle sweep's attack
    /// angles then velocity angles.
    pub fn axes(&self) -> Vec<Axis> {
        match &self.over {
            Some(o) => o.axes.clone(),
            None => vec![
                Axis {
                    variable: Variable::Theta0Deg,
                    values: AxisValues::Grid(self.theta0_deg),
                },
                Axis {
                    variable: Variable::Beta0Deg,
                    values: AxisValues::Grid(self.beta0_deg),
                },
            ],
        }
    }

    /// The touch-down every cell starts from before its axes' values are set: the two-angle
    /// sweep's is `speed_mps` (both angles are swept).
    fn base(&self) -> (Option<f64>, Velocity) {
        match &self.over {
            Some(o) => (o.theta0_deg, o.velocity),
            None => (
                None,
                Velocity::Polar {
                    speed_mps: self.speed_mps,
                    beta0_deg: 0.0,
                },
            ),
        }
    }

    /// The speed every cell runs at, when it is one (for the figures' titles), m/s.
    pub fn fixed_speed(&self) -> Option<f64> {
        match (&self.over, self.base().1) {
            (None, _) => Some(self.speed_mps),
            (Some(o), Velocity::Polar { speed_mps, .. })
                if !o.axes.iter().any(|a| a.variable == Variable::Speed) =>
            {
                Some(speed_mps)
            }
            _ => None,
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
    #[error(
        "the sweep has {counts} points on its axes = {cells} cells, more than {MAX_CELLS} (use larger steps or fewer values)"
    )]
    /// A general sweep has more cells than [`MAX_CELLS`].
    TooManyAxisCells {
        /// The axes' point counts, `a x b x ...`.
        counts: String,
        /// Their product.
        cells: u128,
    },
    #[error("{0}")]
    /// A general sweep's axes or fixed touch-down are not valid (the message says why).
    Over(String),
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
    /// The attack-angle axis, deg (rows); empty when a general sweep does not sweep it.
    pub theta0_deg: Vec<f64>,
    /// The velocity-angle axis, deg (columns); empty when a general sweep does not sweep it.
    pub beta0_deg: Vec<f64>,
    /// Every axis with its points, the first outermost ([`SweepSpec::axes`]): the two-angle
    /// sweep's are `theta0_deg` and `beta0_deg`.
    pub axes: Vec<(Variable, Vec<f64>)>,
    /// Row-major over `axes`, the last fastest: in the two-angle sweep cell `(i, j)` at
    /// `i * beta0_deg.len() + j` is `(theta0_deg[i], beta0_deg[j])`.
    pub cells: Vec<Cell>,
    /// Wall time of the grid, s.
    pub wall_time_s: f64,
}

/// A grid cell that minimises a quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepOptimum {
    /// Row index (attack angle; a general sweep's index along its first axis).
    pub i: usize,
    /// Column index (velocity angle; a general sweep's index along its second axis, 0 for
    /// one axis).
    pub j: usize,
    /// The cell's index in [`SweepResult::cells`].
    pub index: usize,
    /// Attack angle, deg (the cell's own, also where a general sweep holds it fixed or
    /// takes the SLIP periodic one).
    pub theta0_deg: f64,
    /// Velocity angle below the horizontal, deg (the cell's own, as the attack angle).
    pub beta0_deg: f64,
    /// Cost of transport there.
    pub cot: f64,
    /// Max leg force there, N.
    pub max_force_n: f64,
    /// `NI = COT / 0.2454 + Fmax / 1295` there.
    pub ni: f64,
    /// On the edge of the swept grid: the true optimum may lie outside the range. An axis
    /// of one point has no edge (nothing was swept along it).
    pub on_boundary: bool,
    /// A neighbouring cell (of the 8; of the 3^n - 1 over n axes) is infeasible: the optimum sits on the feasible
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

/// Evaluates one cell of the two-angle sweep (the attack and velocity angles in deg, at
/// `spec.speed_mps`).
pub fn sweep_cell(spec: &SweepSpec, theta0_deg: f64, beta0_deg: f64, ws: &mut Workspace) -> Cell {
    let velocity = Velocity::Polar {
        speed_mps: spec.speed_mps,
        beta0_deg,
    };
    cell_at(
        spec,
        Some(theta0_deg),
        velocity,
        &spec.model,
        &spec.params,
        ws,
    )
}

/// The touch-down of a cell, built as `pmb gait` builds it: the polar velocity through
/// [`TouchDown::from_speed`], the Cartesian one as given, and without an attack angle the
/// SLIP periodic one for that velocity and model (docs/model.md "Touch-down").
fn touchdown_at(
    spec: &SweepSpec,
    theta0_deg: Option<f64>,
    velocity: Velocity,
    model: &Model,
) -> Result<TouchDown, CellFailure> {
    let invalid = CellFailure {
        kind: "invalid-input",
        t_s: None,
    };
    let (vx, vy) = match velocity {
        Velocity::Polar {
            speed_mps,
            beta0_deg,
        } => {
            let b = beta0_deg.to_radians();
            (speed_mps * b.cos(), -speed_mps * b.sin())
        }
        Velocity::Cartesian { vx_mps, vy_mps } => (vx_mps, vy_mps),
    };
    let theta0 = match theta0_deg {
        Some(d) => d.to_radians(),
        None => pmb_core::slip::periodic_attack_angle(vx, vy, model, &spec.options.stance)
            .map_err(|e| CellFailure::from(&GaitError::from(e)))?,
    };
    match velocity {
        Velocity::Polar {
            speed_mps,
            beta0_deg,
        } => TouchDown::from_speed(theta0, speed_mps, beta0_deg.to_radians(), model),
        Velocity::Cartesian { .. } => TouchDown::new(theta0, vx, vy, model),
    }
    .map_err(|_| invalid)
}

/// One cell from its touch-down, model and parameters.
fn cell_at(
    spec: &SweepSpec,
    theta0_deg: Option<f64>,
    velocity: Velocity,
    model: &Model,
    params: &[f64],
    ws: &mut Workspace,
) -> Cell {
    let td = touchdown_at(spec, theta0_deg, velocity, model)?;
    match spec
        .family
        .step_metrics(&td, model, params, &spec.options, ws)
    {
        Ok(m) if m.is_finite() => Ok(m),
        Ok(_) => Err(CellFailure {
            kind: NON_FINITE,
            t_s: None,
        }),
        Err(e) => Err(CellFailure::from(&e)),
    }
}

/// Where an axis' value goes in a cell (a parameter by its index in the family's list).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Slot {
    Theta0,
    Beta0,
    Speed,
    Vx,
    Vy,
    Mass,
    LegLength,
    Stiffness,
    Gravity,
    Param(usize),
}

/// The axes resolved once per sweep: each axis' slot and points, and the row-major strides
/// (the last axis fastest, as the two-angle sweep's `theta0` outer and `beta0` inner).
#[derive(Clone, Debug)]
pub(crate) struct Plan {
    slots: Vec<Slot>,
    points: Vec<Vec<f64>>,
    strides: Vec<usize>,
    total: usize,
    theta0_deg: Option<f64>,
    velocity: Velocity,
}

impl Plan {
    /// The plan of a checked spec (`check_spec`): every parameter axis names a parameter.
    pub(crate) fn new(spec: &SweepSpec) -> Plan {
        let axes = spec.axes();
        let names = spec.family.params().0;
        let slots = axes
            .iter()
            .map(|a| match &a.variable {
                Variable::Theta0Deg => Slot::Theta0,
                Variable::Beta0Deg => Slot::Beta0,
                Variable::Speed => Slot::Speed,
                Variable::Vx => Slot::Vx,
                Variable::Vy => Slot::Vy,
                Variable::Mass => Slot::Mass,
                Variable::LegLength => Slot::LegLength,
                Variable::Stiffness => Slot::Stiffness,
                Variable::Gravity => Slot::Gravity,
                Variable::Param(p) => {
                    Slot::Param(names.iter().position(|n| n == p).unwrap_or(usize::MAX))
                }
            })
            .collect();
        let points: Vec<Vec<f64>> = axes.iter().map(Axis::points).collect();
        let mut strides = vec![1; points.len()];
        for d in (0..points.len().saturating_sub(1)).rev() {
            strides[d] = strides[d + 1] * points[d + 1].len();
        }
        let total = points.iter().map(Vec::len).product();
        let (theta0_deg, velocity) = spec.base();
        Plan {
            slots,
            points,
            strides,
            total,
            theta0_deg,
            velocity,
        }
    }

    /// The number of cells.
    pub(crate) fn total(&self) -> usize {
        self.total
    }

    /// Cell `k`'s index along axis `d`.
    fn index(&self, k: usize, d: usize) -> usize {
        (k / self.strides[d]) % self.points[d].len()
    }

    /// Cell `k`'s value on axis `d`.
    fn value(&self, k: usize, d: usize) -> f64 {
        self.points[d][self.index(k, d)]
    }

    /// Cell `k`'s touch-down inputs and model, with its parameters written into `params`.
    fn inputs(
        &self,
        spec: &SweepSpec,
        k: usize,
        params: &mut [f64],
    ) -> (Option<f64>, Velocity, Model) {
        let (mut theta0, mut velocity, mut model) = (self.theta0_deg, self.velocity, spec.model);
        for (d, slot) in self.slots.iter().enumerate() {
            let v = self.value(k, d);
            match (slot, &mut velocity) {
                (Slot::Theta0, _) => theta0 = Some(v),
                (Slot::Beta0, Velocity::Polar { beta0_deg, .. }) => *beta0_deg = v,
                (Slot::Speed, Velocity::Polar { speed_mps, .. }) => *speed_mps = v,
                (Slot::Vx, Velocity::Cartesian { vx_mps, .. }) => *vx_mps = v,
                (Slot::Vy, Velocity::Cartesian { vy_mps, .. }) => *vy_mps = v,
                // A component of the other form: refused by `check_spec`.
                (Slot::Beta0 | Slot::Speed | Slot::Vx | Slot::Vy, _) => {}
                (Slot::Mass, _) => model.mass = v,
                (Slot::LegLength, _) => model.leg_length = v,
                (Slot::Stiffness, _) => model.stiffness = v,
                (Slot::Gravity, _) => model.gravity = v,
                (Slot::Param(i), _) => {
                    if let Some(p) = params.get_mut(*i) {
                        *p = v;
                    }
                }
            }
        }
        (theta0, velocity, model)
    }

    /// Cell `k`'s model and touch-down speed, m/s (a part's values are checked against them).
    pub(crate) fn model_and_speed(&self, spec: &SweepSpec, k: usize) -> (Model, f64) {
        let mut params = spec.params.clone();
        let (_, velocity, model) = self.inputs(spec, k, &mut params);
        let speed = match velocity {
            Velocity::Polar { speed_mps, .. } => speed_mps,
            Velocity::Cartesian { vx_mps, vy_mps } => vx_mps.hypot(vy_mps),
        };
        (model, speed)
    }

    /// Evaluates cell `k`; `params` is the worker's copy of the spec's parameters (the
    /// parameter axes overwrite their entries for every cell, the others never change).
    fn cell(&self, spec: &SweepSpec, k: usize, ws: &mut Workspace, params: &mut [f64]) -> Cell {
        let (theta0, velocity, model) = self.inputs(spec, k, params);
        cell_at(spec, theta0, velocity, &model, params, ws)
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
    if !spec.family.kind().has_path() {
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
    if let Some(hz) = spec.max_step_frequency_hz
        && !(hz.is_finite() && hz > 0.0)
    {
        return Err(SweepError::StepFrequency(hz));
    }
    if let Some(over) = &spec.over {
        return check_over(spec, over);
    }
    if !(spec.speed_mps.is_finite() && spec.speed_mps > 0.0) {
        return Err(SweepError::Speed(spec.speed_mps));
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

/// Whether `v` is a value of `variable` a cell can run at; `None` if so, else the rule (the
/// ranges of `pmb gait`'s flags, docs/model.md "Touch-down").
fn value_rule(variable: &Variable, v: f64, model: &Model) -> Option<String> {
    let ok = v.is_finite()
        && match variable {
            Variable::Theta0Deg => v > 0.0 && v < 90.0,
            Variable::Beta0Deg => (0.0..90.0).contains(&v),
            Variable::Speed | Variable::Vx => v > 0.0,
            Variable::Vy => v <= 0.0,
            Variable::Mass | Variable::LegLength | Variable::Stiffness | Variable::Gravity => {
                let mut m = *model;
                match variable {
                    Variable::Mass => m.mass = v,
                    Variable::LegLength => m.leg_length = v,
                    Variable::Stiffness => m.stiffness = v,
                    _ => m.gravity = v,
                }
                m.validate().is_ok()
            }
            Variable::Param(_) => true,
        };
    if ok {
        return None;
    }
    Some(match variable {
        Variable::Theta0Deg => "attack angles must lie strictly between 0 and 90 deg".into(),
        Variable::Beta0Deg => "velocity angles must lie in [0, 90) deg below the horizontal".into(),
        Variable::Speed => "a speed must be a positive number of m/s".into(),
        Variable::Vx => "vx must be a positive number of m/s (forward running)".into(),
        Variable::Vy => "vy must be <= 0 m/s (touch-down moves down or level)".into(),
        Variable::Param(_) => "a parameter value must be a finite number".into(),
        other => format!(
            "{} must be a positive number of{}",
            other.name(),
            other.unit()
        ),
    })
}

/// Checks a general sweep (docs/model.md "Other studies the paper makes", general sweeps):
/// at least one axis, none twice, one form of the velocity, every value one a cell can run
/// at, lists strictly increasing, at most [`MAX_CELLS`] cells.
fn check_over(spec: &SweepSpec, over: &Over) -> Result<(), SweepError> {
    let bad = |s: String| Err(SweepError::Over(s));
    if over.axes.is_empty() {
        return bad("a general sweep needs at least one axis".into());
    }
    let names = spec.family.params().0;
    let polar = matches!(over.velocity, Velocity::Polar { .. });
    for (n, a) in over.axes.iter().enumerate() {
        let name = a.variable.name();
        if over.axes[..n].iter().any(|b| b.variable == a.variable) {
            return bad(format!("axis {name} given twice"));
        }
        if let Variable::Param(p) = &a.variable
            && !names.contains(&p.as_str())
        {
            return bad(if names.is_empty() {
                format!(
                    "axis {name}: family {} has no free parameters",
                    spec.family.as_str()
                )
            } else {
                format!(
                    "axis {name}: family {} has no parameter `{p}` (it has: {})",
                    spec.family.as_str(),
                    names.join(", ")
                )
            });
        }
        let component_of_polar = matches!(a.variable, Variable::Speed | Variable::Beta0Deg);
        let component_of_cartesian = matches!(a.variable, Variable::Vx | Variable::Vy);
        if (component_of_polar && !polar) || (component_of_cartesian && polar) {
            return bad(format!(
                "axis {name}: the touch-down velocity is either speed and beta0-deg or vx and vy, and this sweep's is {}",
                if polar {
                    "speed and beta0-deg"
                } else {
                    "vx and vy"
                }
            ));
        }
        if let AxisValues::List(v) = &a.values {
            if v.is_empty() {
                return bad(format!("axis {name}: no value"));
            }
            if let Some(w) = v
                .windows(2)
                .find(|w| w[0].partial_cmp(&w[1]) != Some(std::cmp::Ordering::Less))
            {
                return bad(format!(
                    "axis {name}: the values must increase strictly ({} then {})",
                    Num(w[0]),
                    Num(w[1])
                ));
            }
        }
        for v in a.points() {
            if let Some(rule) = value_rule(&a.variable, v, &spec.model) {
                return bad(format!("axis {name}: {rule}, got {}", Num(v)));
            }
        }
    }
    let fixed: Vec<(Variable, f64)> = over
        .theta0_deg
        .map(|t| (Variable::Theta0Deg, t))
        .into_iter()
        .chain(match over.velocity {
            Velocity::Polar {
                speed_mps,
                beta0_deg,
            } => [
                (Variable::Speed, speed_mps),
                (Variable::Beta0Deg, beta0_deg),
            ],
            Velocity::Cartesian { vx_mps, vy_mps } => {
                [(Variable::Vx, vx_mps), (Variable::Vy, vy_mps)]
            }
        })
        .collect();
    for (variable, v) in fixed {
        if let Some(rule) = value_rule(&variable, v, &spec.model) {
            return bad(format!(
                "the fixed {}: {rule}, got {}",
                variable.name(),
                Num(v)
            ));
        }
    }
    let counts: Vec<usize> = over.axes.iter().map(Axis::len).collect();
    let cells = counts
        .iter()
        .try_fold(1usize, |n, c| n.checked_mul(*c))
        .filter(|n| *n <= MAX_CELLS);
    if cells.is_none() {
        return Err(SweepError::TooManyAxisCells {
            counts: counts
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(" x "),
            cells: counts
                .iter()
                .fold(1u128, |n, c| n.saturating_mul(*c as u128)),
        });
    }
    Ok(())
}

/// The cells at row-major `indices` of the sweep's axes, in parallel and in the order of
/// `indices`: the one code path of [`run_sweep`] and of a shard ([`shard::run_shard`]), so
/// that a sharded sweep computes every cell exactly as the unsharded one does. One
/// [`Workspace`] and one copy of the parameters per rayon worker, none per cell.
fn evaluate(
    spec: &SweepSpec,
    plan: &Plan,
    indices: impl IndexedParallelIterator<Item = usize>,
    on_cell: &(dyn Fn() + Sync),
) -> Vec<Cell> {
    indices
        .map_init(
            || (Workspace::new(), spec.params.clone()),
            |(ws, params), k| {
                let cell = plan.cell(spec, k, ws, params);
                on_cell();
                cell
            },
        )
        .collect()
}

/// Runs the grid in parallel; `on_cell` is called once per finished cell (a progress bar).
pub fn run_sweep(spec: &SweepSpec, on_cell: &(dyn Fn() + Sync)) -> Result<SweepResult, SweepError> {
    check_spec(spec)?;
    let plan = Plan::new(spec);
    let start = Instant::now();
    let cells = evaluate(spec, &plan, (0..plan.total()).into_par_iter(), on_cell);
    Ok(SweepResult::new(
        spec.clone(),
        cells,
        start.elapsed().as_secs_f64(),
    ))
}

/// `sweep.csv`'s columns after the axes' (the knee torque, `max_knee_torque_nm`, closes a
/// sweep with a leg).
pub const METRIC_COLUMNS: [&str; 17] = [
    "feasible",
    "reason",
    "cot",
    "max_force_n",
    "stance_time_s",
    "step_length_m",
    "humps",
    "profile",
    "start_force_n",
    "mid_force_n",
    "work_j",
    "ni",
    "periodic",
    "verification_error_m",
    "failure_t_s",
    "step_frequency_hz",
    "within_step_frequency_limit",
];

impl SweepResult {
    /// The result of `spec` from its cells (row-major over [`SweepSpec::axes`]): what
    /// [`run_sweep`] and a merge of shards ([`shard::merge`]) return.
    pub fn new(spec: SweepSpec, cells: Vec<Cell>, wall_time_s: f64) -> SweepResult {
        let axes: Vec<(Variable, Vec<f64>)> = spec
            .axes()
            .into_iter()
            .map(|a| {
                let points = a.points();
                (a.variable, points)
            })
            .collect();
        let of = |v: Variable| {
            axes.iter()
                .find(|(w, _)| *w == v)
                .map_or(Vec::new(), |(_, p)| p.clone())
        };
        SweepResult {
            theta0_deg: of(Variable::Theta0Deg),
            beta0_deg: of(Variable::Beta0Deg),
            axes,
            spec,
            cells,
            wall_time_s,
        }
    }

    /// The outcome at `(theta0_deg[i], beta0_deg[j])` of the two-angle sweep (a general
    /// sweep's: `i` along its first axis, `j` along its second).
    pub fn cell(&self, i: usize, j: usize) -> &Cell {
        let stride = self.axes.get(1).map_or(1, |(_, p)| p.len());
        &self.cells[i * stride + j]
    }

    /// The row-major strides of the axes (the last 1).
    fn strides(&self) -> Vec<usize> {
        let mut strides = vec![1; self.axes.len()];
        for d in (0..self.axes.len().saturating_sub(1)).rev() {
            strides[d] = strides[d + 1] * self.axes[d + 1].1.len();
        }
        strides
    }

    /// Cell `k`'s index along every axis.
    pub fn indices(&self, k: usize) -> Vec<usize> {
        self.strides()
            .iter()
            .zip(&self.axes)
            .map(|(s, (_, p))| (k / s) % p.len().max(1))
            .collect()
    }

    /// Cell `k`'s value on every axis, in the axes' order.
    pub fn point(&self, k: usize) -> Vec<f64> {
        self.indices(k)
            .iter()
            .zip(&self.axes)
            .map(|(i, (_, p))| p[*i])
            .collect()
    }

    /// The sweep seen along `keep` (one or two axis indices, in the order given: the first
    /// is a map's x axis) through cell `through`, every other axis held at that cell's value
    /// as a one-point axis: what `pmb sweep --map` draws, a map (or line chart) whose title
    /// names the held values. Its optima are the slice's own.
    pub fn slice(&self, keep: &[usize], through: usize) -> SweepResult {
        let at = self.indices(through);
        let axes = self.spec.axes();
        let order: Vec<usize> = keep
            .iter()
            .copied()
            .chain((0..axes.len()).filter(|d| !keep.contains(d)))
            .collect();
        let sliced: Vec<Axis> = order
            .iter()
            .map(|&d| match keep.contains(&d) {
                true => axes[d].clone(),
                false => Axis {
                    variable: axes[d].variable.clone(),
                    values: AxisValues::List(vec![self.axes[d].1[at[d]]]),
                },
            })
            .collect();
        let (theta0_deg, velocity) = self.spec.base();
        let spec = SweepSpec {
            over: Some(Over {
                axes: sliced,
                theta0_deg,
                velocity,
            }),
            ..self.spec.clone()
        };
        // Each cell of the slice (row-major over its axes) read at its place in this grid.
        let strides = self.strides();
        let lens: Vec<usize> = order.iter().map(|&d| self.axes[d].1.len()).collect();
        let count: usize = keep.iter().map(|&d| self.axes[d].1.len()).product();
        let cells = (0..count)
            .map(|n| {
                let mut rest = n;
                let mut index = 0;
                for (pos, &d) in order.iter().enumerate().rev() {
                    let i = if keep.contains(&d) {
                        let i = rest % lens[pos];
                        rest /= lens[pos];
                        i
                    } else {
                        at[d]
                    };
                    index += i * strides[d];
                }
                self.cells[index]
            })
            .collect();
        SweepResult::new(spec, cells, self.wall_time_s)
    }

    /// The axes with more than one point: the ones a figure can run along.
    pub fn varying_axes(&self) -> Vec<usize> {
        (0..self.axes.len())
            .filter(|d| self.axes[*d].1.len() > 1)
            .collect()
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
        let mut best: Option<(usize, StepMetrics, f64)> = None;
        for (k, c) in self.cells.iter().enumerate() {
            if let Ok(m) = c
                && self.within_step_frequency_limit(m)
            {
                let v = key(m);
                if v.is_finite() && best.as_ref().is_none_or(|b| v < b.2) {
                    best = Some((k, *m, v));
                }
            }
        }
        let (k, m, _) = best?;
        let at = self.indices(k);
        let lens: Vec<usize> = self.axes.iter().map(|(_, p)| p.len()).collect();
        // The neighbours: every cell at most one step away along every axis (the 8 around a
        // cell of a map; docs/model.md "Other studies the paper makes", general sweeps).
        let mut next_to_infeasible = false;
        let mut next_to_step_frequency_limit = false;
        let strides = self.strides();
        let near =
            |n: usize| (0..at.len()).all(|d| ((n / strides[d]) % lens[d]).abs_diff(at[d]) <= 1);
        for (n, c) in self.cells.iter().enumerate() {
            if n == k || !near(n) {
                continue;
            }
            match c {
                Err(_) => next_to_infeasible = true,
                Ok(o) if !self.within_step_frequency_limit(o) => {
                    next_to_step_frequency_limit = true;
                }
                Ok(_) => {}
            }
        }
        let (i, j) = (
            at.first().copied().unwrap_or(0),
            at.get(1).copied().unwrap_or(0),
        );
        let (theta0_deg, beta0_deg) = match &self.spec.over {
            None => (self.theta0_deg[i], self.beta0_deg[j]),
            Some(_) => self.angles(k),
        };
        Some(SweepOptimum {
            i,
            j,
            index: k,
            theta0_deg,
            beta0_deg,
            cot: m.cot,
            max_force_n: m.max_force_n,
            ni: ni(m.cot, m.max_force_n),
            // An axis of one point is not an edge: nothing was swept along it.
            on_boundary: at
                .iter()
                .zip(&lens)
                .any(|(a, n)| *n > 1 && (*a == 0 || a + 1 == *n)),
            next_to_infeasible,
            step_frequency_hz: m.step_frequency_hz(),
            next_to_step_frequency_limit,
        })
    }

    /// A feasible cell's attack and velocity angles, deg, from its touch-down (built again
    /// as the cell was: [`touchdown_at`]).
    fn angles(&self, k: usize) -> (f64, f64) {
        let plan = Plan::new(&self.spec);
        let mut params = self.spec.params.clone();
        let (theta0, velocity, model) = plan.inputs(&self.spec, k, &mut params);
        match touchdown_at(&self.spec, theta0, velocity, &model) {
            Ok(td) => (td.theta0.to_degrees(), td.beta0().to_degrees()),
            Err(_) => (0.0, 0.0),
        }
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

    /// `sweep.csv`: one header row, one row per cell (theta0 outer, beta0 inner; a general
    /// sweep's first axis outer, its last inner); a column per axis first (the two-angle
    /// sweep's `theta0_deg,beta0_deg`), then the metrics; infeasible cells keep their row
    /// with `feasible=false`, the reason and empty numbers. No NaN.
    /// `within_step_frequency_limit` says whether a feasible cell may be an optimum (true
    /// everywhere without a limit).
    pub fn csv(&self) -> String {
        // With a leg, the knee torque closes each row (docs/model.md "A robot's leg").
        let knee = self.spec.options.leg.is_some();
        let mut s: String = self
            .axes
            .iter()
            .map(|(v, _)| format!("{},", v.column()))
            .collect();
        s.push_str(&METRIC_COLUMNS.join(","));
        s.push_str(if knee { ",max_knee_torque_nm\n" } else { "\n" });
        for (k, c) in self.cells.iter().enumerate() {
            for v in self.point(k) {
                s.push_str(&csv_num(v));
                s.push(',');
            }
            match c {
                Ok(m) => s.push_str(&format!(
                    "true,,{},{},{},{},{},{},{},{},{},{},{},{},,{},{}",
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
                    "false,{},,,,,,,,,,,,,{},,",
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
            Some(o) => {
                let mut v = json!({
                "theta0_deg": num(o.theta0_deg),
                "beta0_deg": num(o.beta0_deg),
                "cot": num(o.cot),
                "max_force_n": num(o.max_force_n),
                "ni": num(o.ni),
                "on_boundary": o.on_boundary,
                "next_to_infeasible": o.next_to_infeasible,
                "step_frequency_hz": num(o.step_frequency_hz),
                "next_to_step_frequency_limit": o.next_to_step_frequency_limit,
                });
                // A general sweep's optimum also says where it lies on every axis.
                if let (Some(_), Value::Object(obj)) = (&self.spec.over, &mut v) {
                    let at: serde_json::Map<String, Value> = self
                        .axes
                        .iter()
                        .zip(self.point(o.index))
                        .map(|((var, _), x)| (var.column(), num(x)))
                        .collect();
                    obj.insert("at".into(), Value::Object(at));
                }
                v
            }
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
                && let Ok(m) = &self.cells[best.index]
            {
                k.insert(
                    "max_knee_torque_nm".into(),
                    m.max_knee_torque_nm.map_or(Value::Null, num),
                );
            }
            o.insert("min_max_knee_torque".into(), knee);
        }
        if let (Some(over), Value::Object(o)) = (&spec.over, &mut v) {
            general_summary(over, o);
        }
        v
    }
}

/// An axis in `summary.json`: its name, column, values (and a grid's `A:B:STEP`).
fn axis_value(a: &Axis) -> Value {
    let mut v = json!({
        "name": a.variable.name(),
        "column": a.variable.column(),
        "n": a.len(),
        "values": a.points().into_iter().map(num).collect::<Vec<_>>(),
    });
    if let (AxisValues::Grid(g), Value::Object(o)) = (&a.values, &mut v) {
        o.insert(
            "grid".into(),
            json!({"start": num(g.start), "stop": num(g.stop), "step": num(g.step), "rule": super::range::GRID_RULE}),
        );
    }
    v
}

/// A general sweep's `summary.json` keys: `axes`, and every variable's key (`speed_mps`,
/// `theta0_deg`, `beta0_deg`, `vx_mps`/`vy_mps`, a model or parameter entry) holding its
/// axis where it is swept and its value where it is fixed; `theta0_source` says where the
/// attack angle came from.
fn general_summary(over: &Over, o: &mut serde_json::Map<String, Value>) {
    o.insert(
        "axes".into(),
        Value::Array(over.axes.iter().map(axis_value).collect()),
    );
    let swept = |v: &Variable| over.axes.iter().find(|a| a.variable == *v);
    let theta0_source = if swept(&Variable::Theta0Deg).is_some() {
        "swept"
    } else if over.theta0_deg.is_some() {
        "given"
    } else {
        "slip-periodic"
    };
    o.insert("theta0_source".into(), theta0_source.into());
    o.insert(
        "theta0_deg".into(),
        over.theta0_deg.map_or(Value::Null, num),
    );
    match over.velocity {
        Velocity::Polar {
            speed_mps,
            beta0_deg,
        } => {
            o.insert("speed_mps".into(), num(speed_mps));
            o.insert("beta0_deg".into(), num(beta0_deg));
        }
        Velocity::Cartesian { vx_mps, vy_mps } => {
            o.insert("speed_mps".into(), Value::Null);
            o.insert("beta0_deg".into(), Value::Null);
            o.insert("vx_mps".into(), num(vx_mps));
            o.insert("vy_mps".into(), num(vy_mps));
        }
    }
    for a in &over.axes {
        let value = axis_value(a);
        let key = a.variable.column();
        match &a.variable {
            Variable::Param(p) => {
                if let Some(Value::Object(params)) = o.get_mut("params") {
                    params.insert(p.clone(), value);
                }
            }
            Variable::Mass | Variable::LegLength | Variable::Stiffness | Variable::Gravity => {
                if let Some(Value::Object(model)) = o.get_mut("model") {
                    model.insert(key, value);
                }
            }
            _ => {
                o.insert(key, value);
            }
        }
    }
}

/// A marked cell of a sweep's figure: the optimum and its label.
pub type Mark<'a> = (&'a SweepOptimum, String);

/// The label of the NI optimum's marker.
pub fn ni_mark(o: &SweepOptimum) -> Mark<'_> {
    (o, format!("min NI {:.3}", o.ni))
}

/// A value in a marker's label: three decimals under 100, whole numbers above.
pub fn mark_value(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.3}")
    }
}

/// The marker of a figure's own minimum: `min NAME VALUE UNIT` at the optimum `o` of the
/// quantity drawn (`value` of its cell).
pub fn own_mark<'a>(
    result: &SweepResult,
    o: &'a SweepOptimum,
    name: &str,
    unit: &str,
    value: impl Fn(&StepMetrics) -> f64,
) -> Option<Mark<'a>> {
    let m = result.cells.get(o.index)?.as_ref().ok()?;
    Some((o, format!("min {name} {}{unit}", mark_value(value(m)))))
}

/// A figure's markers: the NI optimum and the figure's own minimum (`own`, the optimum of the
/// quantity `value` drawn, labelled `min NAME VALUE UNIT`).
pub fn figure_marks<'a>(
    result: &SweepResult,
    summary: &'a SweepSummary,
    own: Option<(&'a SweepOptimum, &str, &str)>,
    value: &dyn Fn(&StepMetrics) -> f64,
) -> Vec<Mark<'a>> {
    let mut marks: Vec<Mark<'a>> = summary.min_ni.as_ref().map(ni_mark).into_iter().collect();
    if let Some((o, name, unit)) = own {
        marks.extend(own_mark(result, o, name, unit, value));
    }
    marks
}

/// What a sweep's figures hold fixed, for their titles: the touch-down speed (`V = 3 m/s`)
/// when not swept, a general sweep's fixed attack angle and velocity, every axis of a single
/// point, and the family's parameters not swept; empty when nothing is.
pub fn fixed_note(result: &SweepResult) -> String {
    use pmb_core::numfmt::Num;
    let spec = &result.spec;
    let on_axis = |v: &Variable| result.axes.iter().any(|(w, _)| w == v);
    // Four decimals at most (a derived beta0 is 9.4623 deg, not 9.462322208025617 deg).
    let at = |v: Variable, x: f64| {
        let shown = if x.abs() >= 1e-2 {
            (x * 1e4).round() / 1e4
        } else {
            x
        };
        format!("{} = {}{}", v.short(), Num(shown), v.unit())
    };
    let mut parts: Vec<String> = Vec::new();
    if let Some(v) = spec.fixed_speed() {
        parts.push(at(Variable::Speed, v));
    }
    if let Some(o) = &spec.over {
        if let Some(t) = o.theta0_deg.filter(|_| !on_axis(&Variable::Theta0Deg)) {
            parts.push(at(Variable::Theta0Deg, t));
        }
        match o.velocity {
            Velocity::Polar { beta0_deg, .. } if !on_axis(&Variable::Beta0Deg) => {
                parts.push(at(Variable::Beta0Deg, beta0_deg));
            }
            Velocity::Cartesian { vx_mps, vy_mps } => {
                if !on_axis(&Variable::Vx) {
                    parts.push(at(Variable::Vx, vx_mps));
                }
                if !on_axis(&Variable::Vy) {
                    parts.push(at(Variable::Vy, vy_mps));
                }
            }
            Velocity::Polar { .. } => {}
        }
    }
    for (v, p) in &result.axes {
        if p.len() == 1 && *v != Variable::Speed {
            parts.push(at(v.clone(), p[0]));
        }
    }
    let (names, _) = spec.family.params();
    for (name, value) in names.iter().zip(&spec.params) {
        if !on_axis(&Variable::Param((*name).to_string())) {
            parts.push(format!("{name} = {}", Num(*value)));
        }
    }
    parts.join(", ")
}

/// A contour map of one sweep quantity over the two axes that vary (the two-angle sweep's
/// attack and velocity angles), as SVG, with `marks` on their cells.
#[cfg(feature = "plot")]
pub fn contour_svg(
    result: &SweepResult,
    title: &str,
    value_label: &str,
    value: impl Fn(&StepMetrics) -> f64,
    marks: &[Mark<'_>],
) -> Result<String, crate::plot::PlotError> {
    let varying = result.varying_axes();
    let (a, b) = match varying[..] {
        [a, b] => (a, b),
        _ => (0, result.axes.len().min(2) - 1),
    };
    let strides = result.strides();
    let (na, nb) = (result.axes[a].1.len(), result.axes[b].1.len());
    let field = result.field(value);
    // The sweep stores its first axis outer; the plot grid wants y outer.
    let values = (0..nb)
        .flat_map(|j| (0..na).map(move |i| (i, j)))
        .map(|(i, j)| field[i * strides[a] + j * strides[b]])
        .collect();
    let grid = crate::plot::Grid {
        xs: result.axes[a].1.clone(),
        ys: result.axes[b].1.clone(),
        values,
    };
    let mut map = crate::plot::ContourMap::new(
        title,
        result.axes[a].0.label(),
        result.axes[b].0.label(),
        value_label,
        grid,
    );
    for (m, label) in marks {
        let p = result.point(m.index);
        map = map.with_marker(p[a], p[b], label.clone());
    }
    // The feasible cells a step-frequency limit leaves out of the optima, washed out.
    if let Some(hz) = result.spec.max_step_frequency_hz {
        let mask = (0..nb)
            .flat_map(|j| (0..na).map(move |i| (i, j)))
            .map(|(i, j)| {
                result.cells[i * strides[a] + j * strides[b]]
                    .as_ref()
                    .is_ok_and(|m| !result.within_step_frequency_limit(m))
            })
            .collect();
        map = map.with_shaded(mask, format!("above {} Hz", pmb_core::numfmt::Num(hz)));
    }
    crate::plot::contour_map_svg(&map, 900, 640)
}

/// The tables a sweep writes into its folder.
pub const TABLES: [&str; 2] = ["sweep.csv", "summary.json"];
/// The figures [`write_figures`] writes into the sweep's folder.
pub const FIGURES: [&str; 2] = ["cot.svg", "max_force.svg"];
/// The knee torque's map, drawn when the sweep has a leg.
pub const KNEE_FIGURE: &str = "knee_torque.svg";
/// Every figure a sweep may write, in either format (`--format svg|png`): an earlier run's
/// are all removed before a new set, so that a run in one format leaves no figure of the
/// other passing for its own.
pub const ALL_FIGURES: [&str; 6] = [
    FIGURES[0],
    FIGURES[1],
    KNEE_FIGURE,
    "cot.png",
    "max_force.png",
    "knee_torque.png",
];

/// A sweep with one attack angle or one velocity angle (1 x N, N x 1) has no area to map:
/// one sweep quantity against the angle that varies, as a line chart in SVG (a general
/// sweep's: against its one axis of more than one point). Infeasible cells leave gaps in
/// the line.
#[cfg(feature = "plot")]
pub fn line_svg(
    result: &SweepResult,
    title: &str,
    value_label: &str,
    value: impl Fn(&StepMetrics) -> f64,
    marks: &[Mark<'_>],
) -> Result<String, crate::plot::PlotError> {
    use crate::plot::{LineChart, Series, palette};
    let field = result.field(value);
    // The axis that varies (the last when none does).
    let d = match result.varying_axes()[..] {
        [d] => d,
        _ => result.axes.len() - 1,
    };
    let stride = result.strides()[d];
    let (variable, xs) = &result.axes[d];
    let held: Vec<String> = result
        .axes
        .iter()
        .enumerate()
        .filter(|(e, _)| *e != d)
        .map(|(_, (v, p))| {
            format!(
                "{} = {}{}",
                v.short(),
                pmb_core::numfmt::Num(p[0]),
                v.unit()
            )
        })
        .collect();
    let held = if held.is_empty() {
        result.spec.family.as_str().to_string()
    } else {
        held.join(", ")
    };
    let mut chart = LineChart::new(title, variable.label(), value_label);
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
    for (n, x) in xs.iter().enumerate() {
        match field[n * stride] {
            Some(v) => run.push((*x, v)),
            None => flush(&mut run, &mut chart),
        }
    }
    flush(&mut run, &mut chart);
    for (m, label) in marks {
        let n = result.indices(m.index)[d];
        if let Some(y) = field[n * stride] {
            chart = chart.with_marker(xs[n], y, label.clone());
        }
    }
    crate::plot::line_chart_svg(&chart, 900, 640)
}

/// Writes the sweep's figures ([`FIGURES`]: `cot.svg`, `max_force.svg`; with `format` png
/// `cot.png`, `max_force.png`) into `dir`, atomically: contour maps over both angles, or line charts against the varying angle for
/// a 1 x N or N x 1 sweep (a general sweep: maps over its two axes of more than one point,
/// line charts against its one). A sweep with no feasible cell has nothing to draw: no
/// figure, and no error (a sweep never fails on its infeasible points); nor has one with
/// more than two axes that vary ([`SweepResult::varying_axes`]).
#[cfg(feature = "plot")]
pub fn write_figures(
    result: &SweepResult,
    dir: &Path,
    format: crate::output::Format,
) -> io::Result<Vec<PathBuf>> {
    let summary = result.summary();
    if summary.feasible == 0 || result.varying_axes().len() > 2 {
        return Ok(Vec::new());
    }
    let one_axis = result.varying_axes().len() < 2;
    let name = result.spec.family.as_str();
    let fixed = fixed_note(result);
    let at = |more: &str| match (fixed.is_empty(), more.is_empty()) {
        (true, true) => String::new(),
        (false, true) => format!(" ({fixed})"),
        (true, false) => format!(" ({more})"),
        (false, false) => format!(" ({fixed}; {more})"),
    };
    let knee = |m: &StepMetrics| m.max_knee_torque_nm.unwrap_or(f64::NAN);
    // Each figure: its file, title, value label, value and own minimum (name, unit).
    let mut figures = vec![
        (
            FIGURES[0],
            format!("{name}: cost of transport{}", at("")),
            "cost of transport (1)".to_string(),
            &(|m: &StepMetrics| m.cot) as &dyn Fn(&StepMetrics) -> f64,
            (summary.min_cot.as_ref(), "COT", ""),
        ),
        (
            FIGURES[1],
            format!("{name}: maximum leg force{}", at("")),
            "maximum leg force (N)".to_string(),
            &|m: &StepMetrics| m.max_force_n,
            (summary.min_max_force.as_ref(), "max force", " N"),
        ),
    ];
    if let Some(leg) = result.spec.options.leg {
        figures.push((
            KNEE_FIGURE,
            format!(
                "{name}: largest knee torque{}",
                at(&format!(
                    "thigh {} m, shank {} m",
                    pmb_core::numfmt::Num(leg.thigh_m),
                    pmb_core::numfmt::Num(leg.shank_m)
                ))
            ),
            "maximum knee torque (N m)".to_string(),
            &knee,
            (summary.min_max_knee_torque.as_ref(), "knee torque", " N m"),
        ));
    }
    let mut written = Vec::new();
    for (file, title, label, value, (own, what, unit)) in figures {
        let marks = figure_marks(result, &summary, own.map(|o| (o, what, unit)), value);
        let svg = if one_axis {
            line_svg(result, &title, &label, value, &marks)
        } else {
            contour_svg(result, &title, &label, value, &marks)
        }
        .map_err(|e| io::Error::other(format!("figure {file}: {e}")))?;
        written.push(crate::output::write_figure(dir, file, &svg, format)?);
    }
    Ok(written)
}
