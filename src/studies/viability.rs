//! Viability maps (docs/model.md "Viability: the Q-map and its viable set"): a grid of apex
//! states `(height, speed)` times a grid of actions, each cell one step of a policy from that
//! apex (the step machinery of `pmb_core::steps`: [`Apex::touchdown`], the policy's stance,
//! [`Apex::of_takeoff`]); the viable set by pruning until a pass removes nothing, and the
//! viability measure per state.
//!
//! The cells run in parallel (rayon, one [`Workspace`] per worker, as the sweep's); a cell
//! keeps its landing apex or its failure's kind, so an unsuccessful cell is a result, never a
//! stop. No cell is replayed through the forward dynamics (`GaitOptions::verify` is off).

use std::time::Instant;

use rayon::prelude::*;

use super::family::FamilyRef;
use super::range::Grid;
use pmb_core::Model;
use pmb_core::gait::{Gait, GaitOptions};
use pmb_core::stance::Workspace;
use pmb_core::steps::{Apex, Policy};

/// The most cells (states x actions) a map may have.
pub const MAX_CELLS: usize = 4_000_000;

/// The kind of a step whose take-off does not rise (`vy1 <= 0`): its flight has no apex
/// after the take-off, so there is no next state (docs/model.md "Viability").
pub const FALLING_TAKEOFF: &str = "falling-takeoff";
/// The kind of a step whose largest leg force exceeds the map's limit.
pub const MAX_FORCE_EXCEEDED: &str = "max-force-exceeded";
/// The kind of a step that produced a number that is not finite (never seen; kept so that no
/// NaN reaches a file).
pub const NON_FINITE: &str = "non-finite-result";

/// What an action axis sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionVar {
    /// The attack angle of the touch-down, deg (every policy).
    Theta0Deg,
    /// The deadbeat policy's target apex height, m.
    TargetHeight,
    /// The deadbeat policy's target apex speed, m/s.
    TargetSpeed,
    /// A design parameter of the symmetric policy's family (its index).
    Param(usize),
}

/// One axis of the action grid.
#[derive(Clone, Debug, PartialEq)]
pub struct ActionAxis {
    /// What it sets.
    pub var: ActionVar,
    /// Its name as typed after `--action` (`theta0-deg`, `target-height`, `target-speed`, or
    /// the parameter's name).
    pub name: String,
    /// Its values.
    pub grid: Grid,
}

impl ActionAxis {
    /// The column of `qmap.csv`, with the unit: `theta0_deg`, `target_height_m`,
    /// `target_speed_mps`, or the parameter's name.
    pub fn column(&self) -> String {
        match self.var {
            ActionVar::Theta0Deg => "theta0_deg".into(),
            ActionVar::TargetHeight => "target_height_m".into(),
            ActionVar::TargetSpeed => "target_speed_mps".into(),
            ActionVar::Param(_) => self.name.clone(),
        }
    }
}

/// What to map.
#[derive(Clone, Debug)]
pub struct ViabilitySpec {
    /// The family the policy plans with: `slip` for [`Policy::Slip`], the take-off quintic
    /// for [`Policy::Deadbeat`], a symmetric path family for [`Policy::Symmetric`].
    pub family: FamilyRef,
    /// How each stance is planned.
    pub policy: Policy,
    /// The family's design parameters (an action on a parameter overrides its entry).
    pub params: Vec<f64>,
    /// Apex heights above the ground, m.
    pub height_m: Grid,
    /// Apex horizontal speeds, m/s.
    pub speed_mps: Grid,
    /// The action axes; exactly one is [`ActionVar::Theta0Deg`]. The action grid is their
    /// product, the first axis outermost.
    pub actions: Vec<ActionAxis>,
    /// Body mass, leg length, stiffness, gravity.
    pub model: Model,
    /// Tolerance and planner (verification, the series and the leg are not used).
    pub options: GaitOptions,
    /// The largest leg force a successful step may need, N (`None`: no limit).
    pub max_force_n: Option<f64>,
}

/// Why a map could not start (checked before any cell runs).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ViabilityError(pub String);

/// A cell's outcome: the landing state (the next apex), or why the step fails, in
/// `GaitError::kind`'s vocabulary plus [`FALLING_TAKEOFF`] and [`MAX_FORCE_EXCEEDED`].
pub type QCell = Result<Apex, &'static str>;

/// The number of states of a spec's grid.
fn states_of(spec: &ViabilitySpec) -> usize {
    spec.height_m.len() * spec.speed_mps.len()
}

/// The number of actions of a spec's grid (the product of the axes' lengths).
fn actions_of(spec: &ViabilitySpec) -> Option<usize> {
    spec.actions
        .iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.grid.len()))
}

/// Checks a spec before any cell runs.
pub fn check_spec(spec: &ViabilitySpec) -> Result<(), ViabilityError> {
    let err = |m: String| Err(ViabilityError(m));
    super::steps::check_policy(&spec.family, spec.policy).map_err(ViabilityError)?;
    let expected = spec.family.params().0.len();
    if spec.params.len() != expected {
        return err(format!(
            "family {} takes {expected} parameter value(s), got {}",
            spec.family,
            spec.params.len()
        ));
    }
    let (h, v) = (&spec.height_m, &spec.speed_mps);
    if h.start <= 0.0 {
        return err(format!(
            "apex heights must be positive numbers of m, the grid {h} is not"
        ));
    }
    if v.start <= 0.0 {
        return err(format!(
            "apex speeds must be positive numbers of m/s (forward running), the grid {v} is not"
        ));
    }
    let thetas = spec
        .actions
        .iter()
        .filter(|a| a.var == ActionVar::Theta0Deg)
        .count();
    if thetas != 1 {
        return err(format!(
            "the actions need exactly one attack-angle axis theta0-deg=A:B:STEP, got {thetas}"
        ));
    }
    for (k, a) in spec.actions.iter().enumerate() {
        if spec.actions[..k].iter().any(|b| b.var == a.var) {
            return err(format!("action {} given twice", a.name));
        }
        let g = &a.grid;
        let last = g.value(g.len() - 1);
        match a.var {
            ActionVar::Theta0Deg if !(g.start > 0.0 && last < 90.0) => {
                return err(format!(
                    "action theta0-deg {g}: attack angles must lie strictly between 0 and 90 deg"
                ));
            }
            ActionVar::TargetHeight | ActionVar::TargetSpeed if spec.policy != Policy::Deadbeat => {
                return err(format!(
                    "action {}: only the deadbeat policy has a take-off target (this is policy {})",
                    a.name,
                    spec.policy.as_str()
                ));
            }
            ActionVar::TargetHeight if g.start <= 0.0 => {
                return err(format!(
                    "action target-height {g}: target apex heights must be positive numbers of m"
                ));
            }
            ActionVar::TargetSpeed if g.start <= 0.0 => {
                return err(format!(
                    "action target-speed {g}: target apex speeds must be positive numbers of m/s"
                ));
            }
            ActionVar::Param(i) if spec.policy != Policy::Symmetric || i >= expected => {
                return err(format!(
                    "action {}: only the symmetric policy's family has design parameters to set",
                    a.name
                ));
            }
            _ => {}
        }
    }
    if let Some(f) = spec.max_force_n
        && !(f.is_finite() && f > 0.0)
    {
        return err(format!(
            "the force limit must be a positive number of N, got {}",
            pmb_core::numfmt::Num(f)
        ));
    }
    let states = states_of(spec);
    match actions_of(spec).and_then(|a| a.checked_mul(states)) {
        Some(n) if n <= MAX_CELLS => Ok(()),
        _ => err(format!(
            "the map has {} heights x {} speeds x {} actions, more than {MAX_CELLS} cells (use larger steps)",
            h.len(),
            v.len(),
            actions_of(spec).map_or("too many".to_string(), |a| a.to_string())
        )),
    }
}

/// The values of action `k` (mixed radix over the axes' values, the first outermost), into
/// `out`.
fn action_values(axes: &[Vec<f64>], mut k: usize, out: &mut [f64]) {
    for (slot, a) in out.iter_mut().zip(axes).rev() {
        let n = a.len();
        *slot = a[k % n];
        k /= n;
    }
}

/// One step of `spec`'s policy from the apex `state` with the action `action` (one value per
/// axis of `spec.actions`), `params` a scratch copy of the family's parameters: the
/// touch-down at the action's attack angle on level ground (only when the apex lies above its
/// height), the policy's stance there, and the checks of docs/model.md "Viability"; success
/// is the next apex.
pub fn q_cell(
    spec: &ViabilitySpec,
    state: Apex,
    action: &[f64],
    params: &mut [f64],
    ws: &mut Workspace,
) -> QCell {
    let model = &spec.model;
    let mut theta0_deg = f64::NAN;
    // Deadbeat's target without a target axis: the state's own apex.
    let mut target = state;
    for (a, &value) in spec.actions.iter().zip(action) {
        match a.var {
            ActionVar::Theta0Deg => theta0_deg = value,
            ActionVar::TargetHeight => target.height_m = value,
            ActionVar::TargetSpeed => target.vx_mps = value,
            ActionVar::Param(i) => params[i] = value,
        }
    }
    let theta0 = theta0_deg.to_radians();
    // A touch-down exists only when the apex lies above its height r0 cos(theta0)
    // (docs/model.md "Running many steps"); an apex exactly at it would touch down with no
    // vertical speed, not falling onto the leg.
    if state.height_m <= model.leg_length * theta0.cos() {
        return Err("no-touch-down");
    }
    let td = state.touchdown(theta0, 0.0, model).map_err(|e| e.kind())?;
    let gait: Gait = match spec.policy {
        // On the map's level ground the deadbeat policy that sees the ground is the deadbeat
        // policy (docs/model.md "The deadbeat policy that sees the ground").
        Policy::Deadbeat | Policy::DeadbeatSeen => pmb_core::transition::deadbeat_gait::<
            pmb_generated::TakeoffQuintic,
        >(&td, target, model, &spec.options, ws)
        .map(|s| s.gait)
        .map_err(|e| e.kind())?,
        Policy::Symmetric | Policy::Slip => spec
            .family
            .gait(&td, model, params, &spec.options, ws)
            .map_err(|e| e.kind())?,
    };
    let to = gait.takeoff;
    if ![to.x, to.y, to.vx, to.vy, gait.max_force_n]
        .iter()
        .all(|v| v.is_finite())
    {
        return Err(NON_FINITE);
    }
    // The planners end a stance only with the leg at its length, past mid-stance, moving
    // forward and above the ground, with the force at or above zero (their kinds otherwise).
    if let Some(limit) = spec.max_force_n
        && gait.max_force_n > limit
    {
        return Err(MAX_FORCE_EXCEEDED);
    }
    if to.vy <= 0.0 {
        return Err(FALLING_TAKEOFF);
    }
    Ok(Apex::of_takeoff(&to, model))
}

/// A computed Q-map: the axes and one outcome per state-action pair.
#[derive(Clone, Debug)]
pub struct QMap {
    /// The spec that was run.
    pub spec: ViabilitySpec,
    /// The height axis, m.
    pub heights: Vec<f64>,
    /// The speed axis, m/s.
    pub speeds: Vec<f64>,
    /// Each action axis' values, in the order of `spec.actions`.
    pub action_axes: Vec<Vec<f64>>,
    /// Actions per state.
    pub actions: usize,
    /// Cell `(state, action)` at `state * actions + action`; state `s` is height
    /// `s / speeds.len()`, speed `s % speeds.len()`.
    pub cells: Vec<QCell>,
    /// Wall time of the cells, s.
    pub wall_time_s: f64,
}

/// The spec as its cells run: verification, the series and the leg off, and no landing
/// required of a stance (the next touch-down is the next cell's action: a stance is not
/// refused for the landing at its own attack angle; the rising take-off is checked instead).
pub(crate) fn as_run(spec: &ViabilitySpec) -> ViabilitySpec {
    let options = GaitOptions {
        verify: false,
        series: None,
        leg: None,
        landing_required: false,
        ..spec.options
    };
    ViabilitySpec {
        options,
        ..spec.clone()
    }
}

/// The number of cells of a checked spec's map (states x actions).
pub fn cells_of(spec: &ViabilitySpec) -> usize {
    states_of(spec) * actions_of(spec).unwrap_or(0)
}

/// The cells `indices` (row-major: `state * actions + action`) of `spec`'s map ([`as_run`]
/// applied), in parallel and in the order given; `on_cell` is called once per finished cell.
/// The one code the unsharded map and every shard run.
pub(crate) fn run_cells(
    spec: &ViabilitySpec,
    indices: &[usize],
    on_cell: &(dyn Fn() + Sync),
) -> Vec<QCell> {
    let heights = spec.height_m.values();
    let speeds = spec.speed_mps.values();
    // The axes' values once (a grid value is rounded through its decimal form).
    let action_axes: Vec<Vec<f64>> = spec.actions.iter().map(|a| a.grid.values()).collect();
    let actions = actions_of(spec).unwrap_or(0);
    let nv = speeds.len();
    let n_axes = spec.actions.len();
    indices
        .par_iter()
        .map_init(
            || (Workspace::new(), spec.params.clone(), vec![0.0; n_axes]),
            |(ws, params, action), &k| {
                let (s, a) = (k / actions, k % actions);
                let state = Apex {
                    height_m: heights[s / nv],
                    vx_mps: speeds[s % nv],
                };
                action_values(&action_axes, a, action);
                params.copy_from_slice(&spec.params);
                let cell = q_cell(spec, state, action, params, ws);
                on_cell();
                cell
            },
        )
        .collect()
}

/// Runs every cell in parallel; `on_cell` is called once per finished cell (a progress bar).
pub fn run_qmap(spec: &ViabilitySpec, on_cell: &(dyn Fn() + Sync)) -> Result<QMap, ViabilityError> {
    check_spec(spec)?;
    let spec = as_run(spec);
    let indices: Vec<usize> = (0..cells_of(&spec)).collect();
    let start = Instant::now();
    let cells = run_cells(&spec, &indices, on_cell);
    Ok(QMap::new(spec, cells, start.elapsed().as_secs_f64()))
}

/// The grid state nearest to `apex` per coordinate, when it lies inside `[first - d/2,
/// last + d/2]` on both axes (`d` the axis' STEP); on an exact tie between two grid values,
/// the lower one.
pub fn nearest_state(
    apex: &Apex,
    heights: &[f64],
    h: &Grid,
    speeds: &[f64],
    v: &Grid,
) -> Option<usize> {
    let i = nearest(apex.height_m, heights, h.step)?;
    let j = nearest(apex.vx_mps, speeds, v.step)?;
    Some(i * speeds.len() + j)
}

fn nearest(x: f64, axis: &[f64], step: f64) -> Option<usize> {
    let (first, last) = (axis[0], axis[axis.len() - 1]);
    if !(x >= first - 0.5 * step && x <= last + 0.5 * step) {
        return None;
    }
    // The first value not below x, and the one before it.
    let hi = axis.partition_point(|&a| a < x);
    Some(match hi {
        0 => 0,
        n if n == axis.len() => n - 1,
        n => {
            if x - axis[n - 1] <= axis[n] - x {
                n - 1
            } else {
                n
            }
        }
    })
}

/// The viable set and the measure of a Q-map.
#[derive(Clone, Debug, PartialEq)]
pub struct Viability {
    /// Per cell, the grid state it lands in (`None`: it fails or lands outside the grid).
    pub lands_in: Vec<Option<usize>>,
    /// Per state (height outer, speed inner), whether it is viable.
    pub viable: Vec<bool>,
    /// Per cell, whether it succeeds and lands in a viable state.
    pub stays: Vec<bool>,
    /// Per state, the fraction of its actions that stay viable (0 outside the viable set).
    pub measure: Vec<f64>,
    /// Pruning passes run, the last one removing nothing.
    pub passes: usize,
}

impl QMap {
    /// The map of `spec` ([`as_run`] applied) from its cells in row-major order (all of them:
    /// [`run_qmap`]'s, or the shards' merged) and their wall time, s.
    pub fn new(spec: ViabilitySpec, cells: Vec<QCell>, wall_time_s: f64) -> QMap {
        let spec = as_run(&spec);
        let heights = spec.height_m.values();
        let speeds = spec.speed_mps.values();
        let action_axes: Vec<Vec<f64>> = spec.actions.iter().map(|a| a.grid.values()).collect();
        let actions = actions_of(&spec).unwrap_or(0);
        debug_assert_eq!(cells.len(), heights.len() * speeds.len() * actions);
        QMap {
            spec,
            heights,
            speeds,
            action_axes,
            actions,
            cells,
            wall_time_s,
        }
    }

    /// The number of states.
    pub fn states(&self) -> usize {
        self.heights.len() * self.speeds.len()
    }

    /// The apex of state `s`.
    pub fn state(&self, s: usize) -> Apex {
        let nv = self.speeds.len();
        Apex {
            height_m: self.heights[s / nv],
            vx_mps: self.speeds[s % nv],
        }
    }

    /// The values of action `a`, one per axis of `spec.actions`.
    pub fn action(&self, a: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.spec.actions.len()];
        action_values(&self.action_axes, a, &mut out);
        out
    }

    /// Per cell, the grid state it lands in ([`nearest_state`]).
    pub fn lands_in(&self) -> Vec<Option<usize>> {
        self.cells
            .iter()
            .map(|c| {
                c.as_ref().ok().and_then(|apex| {
                    nearest_state(
                        apex,
                        &self.heights,
                        &self.spec.height_m,
                        &self.speeds,
                        &self.spec.speed_mps,
                    )
                })
            })
            .collect()
    }

    /// One pruning pass: a state stays viable when it is viable now and one of its actions
    /// succeeds into a state that is viable now.
    pub fn prune_pass(&self, lands_in: &[Option<usize>], viable: &[bool]) -> Vec<bool> {
        let n = self.actions;
        (0..self.states())
            .map(|s| {
                viable[s]
                    && lands_in[s * n..(s + 1) * n]
                        .iter()
                        .any(|t| t.is_some_and(|t| viable[t]))
            })
            .collect()
    }

    /// The viable set: from every state, [`QMap::prune_pass`] until a pass removes nothing;
    /// then the measure.
    pub fn viability(&self) -> Viability {
        let lands_in = self.lands_in();
        let mut viable = vec![true; self.states()];
        let mut passes = 0;
        loop {
            passes += 1;
            let next = self.prune_pass(&lands_in, &viable);
            if next == viable {
                break;
            }
            viable = next;
        }
        let stays: Vec<bool> = lands_in
            .iter()
            .map(|t| t.is_some_and(|t| viable[t]))
            .collect();
        let n = self.actions;
        let measure = (0..self.states())
            .map(|s| {
                let kept = stays[s * n..(s + 1) * n].iter().filter(|&&x| x).count();
                kept as f64 / n as f64
            })
            .collect();
        Viability {
            lands_in,
            viable,
            stays,
            measure,
            passes,
        }
    }

    /// `qmap.csv`: a row per cell (height outer, then speed, then the actions), the landing
    /// empty and `failure` the kind where the step fails; `viable` whether the cell stays in
    /// the viable set.
    pub fn csv(&self, v: &Viability) -> String {
        let mut s = String::from("height_m,speed_mps");
        for a in &self.spec.actions {
            s.push(',');
            s.push_str(&a.column());
        }
        s.push_str(",success,landing_height_m,landing_speed_mps,failure,viable\n");
        let mut action = vec![0.0; self.spec.actions.len()];
        for (k, c) in self.cells.iter().enumerate() {
            let (st, a) = (k / self.actions, k % self.actions);
            let apex = self.state(st);
            action_values(&self.action_axes, a, &mut action);
            s.push_str(&super::csv_num(apex.height_m));
            s.push(',');
            s.push_str(&super::csv_num(apex.vx_mps));
            for x in &action {
                s.push(',');
                s.push_str(&super::csv_num(*x));
            }
            match c {
                Ok(l) => s.push_str(&format!(
                    ",true,{},{},,{}\n",
                    super::csv_num(l.height_m),
                    super::csv_num(l.vx_mps),
                    v.stays[k]
                )),
                Err(kind) => s.push_str(&format!(",false,,,{kind},false\n")),
            }
        }
        s
    }

    /// `measure.csv`: a row per state, `height_m,speed_mps,measure`.
    pub fn measure_csv(&self, v: &Viability) -> String {
        let mut s = String::from("height_m,speed_mps,measure\n");
        for (st, m) in v.measure.iter().enumerate() {
            let apex = self.state(st);
            s.push_str(&format!(
                "{},{},{}\n",
                super::csv_num(apex.height_m),
                super::csv_num(apex.vx_mps),
                super::csv_num(*m)
            ));
        }
        s
    }

    /// The unsuccessful cells by kind, and the successful count.
    pub fn counts(&self) -> (usize, std::collections::BTreeMap<&'static str, usize>) {
        let mut failures = std::collections::BTreeMap::new();
        let mut ok = 0;
        for c in &self.cells {
            match c {
                Ok(_) => ok += 1,
                Err(k) => *failures.entry(*k).or_insert(0) += 1,
            }
        }
        (ok, failures)
    }

    /// The heat map of the measure over speed (x) and height (y), as SVG; `None` when an axis
    /// has a single value (no area to map).
    #[cfg(feature = "plot")]
    pub fn measure_svg(&self, v: &Viability) -> Option<Result<String, crate::plot::PlotError>> {
        if self.heights.len() < 2 || self.speeds.len() < 2 {
            return None;
        }
        let nv = self.speeds.len();
        let grid = crate::plot::Grid {
            xs: self.speeds.clone(),
            ys: self.heights.clone(),
            // Row-major with x (speed) fastest: the state order itself.
            values: (0..self.states()).map(|s| Some(v.measure[s])).collect(),
        };
        debug_assert_eq!(grid.values.len(), nv * self.heights.len());
        let mut map = crate::plot::ContourMap::new(
            format!(
                "Viability measure: {} ({} of {} states viable, {} actions each)",
                policy_label(&self.spec),
                v.viable.iter().filter(|&&x| x).count(),
                self.states(),
                self.actions
            ),
            "apex speed (m/s)",
            "apex height above ground (m)",
            "fraction of actions staying viable (1)",
            grid,
        );
        map.scale = crate::plot::ColorScale::Linear;
        Some(crate::plot::contour_map_svg(&map, 900, 640))
    }
}

/// The policy in words, with its family.
pub fn policy_label(spec: &ViabilitySpec) -> String {
    match spec.policy {
        Policy::Slip => "passive SLIP".into(),
        Policy::Deadbeat | Policy::DeadbeatSeen => "deadbeat (takeoff-quintic)".into(),
        Policy::Symmetric => format!("symmetric re-plan ({})", spec.family),
    }
}
