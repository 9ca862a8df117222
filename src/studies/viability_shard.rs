//! Viability maps split across machines (README "Viability"): shard `K` of `N` runs only its
//! share of the map's cells ([`Shard::cells`], every `N`-th cell of the row-major order
//! `state * actions + action`, strided as the sweep's shards are) through the same code as
//! [`run_qmap`](super::viability::run_qmap) and keeps them as a [`ViabilityPart`], written to
//! a self-describing JSON file, `viability-part-K-of-N.json`; [`merge`] checks that a set of
//! parts is exactly one map's `N` shards and rebuilds the [`QMap`] the unsharded run gives,
//! cell for cell and bit for bit (the wall time excepted: the merge reports the sum of the
//! shards'). The viable set and the measure are computed from the merged map only: the
//! pruning needs every cell (docs/model.md "Viability: the Q-map and its viable set").
//!
//! # The part file (format `pmb-viability-part`, version [`PART_VERSION`])
//!
//! One JSON object, one cell per line, read by the sweep's reader (`pmb merge` tells the two
//! kinds apart by `format`):
//!
//! - `format` (`"pmb-viability-part"`), `version` (1);
//! - `shard`: `{"k": K, "n": N}`;
//! - `spec`: everything that reproduces the map: `family` (its name), `declaration` (a
//!   run-time family's fingerprint, or null), `policy`, `params` (`{"name", "value"}` in the
//!   family's order), `height_m` and `speed_mps` (`{"start", "stop", "step"}`), `actions`
//!   (in order, each `{"name", "grid"}`, the name as `--action` takes it), `model`, `rtol`,
//!   `max_time_s`, `planner` and `max_force_n` (null for none);
//! - `cells_total`: the map's cell count; `wall_time_s`: the shard's wall time;
//! - `cells`: the shard's cells in increasing `index`, each `{"index", "success": true,
//!   "landing_height_m", "landing_speed_mps"}` or `{"index", "success": false, "failure"}`.
//!
//! Numbers are JSON numbers in Rust's shortest round-trip form, read back exactly: a merged
//! `qmap.csv` and `measure.csv` are byte-identical to the unsharded ones.

use std::io;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde_json::{Value, json};

use super::range::Grid;
use super::sweep::shard::{
    MAX_CELL_BYTES as SWEEP_CELL_BYTES, MergeError, PartView, Shard, VIABILITY_PREFIX, body_of,
    boolean, check_file_name, family_of, field, float, grid_of, grid_value, intern_kind,
    merge_cells, model_of, model_value, number, params_of, params_value, part_text, shard_of, text,
    uint,
};
use super::viability::{
    ActionAxis, ActionVar, MAX_CELLS, QCell, QMap, ViabilityError, ViabilitySpec, as_run, cells_of,
    check_spec, run_cells,
};
use crate::catalog::Catalog;
use pmb_core::gait::{GaitOptions, Planner};
use pmb_core::steps::{Apex, Policy};

/// The `format` of a viability part file.
pub const PART_FORMAT: &str = "pmb-viability-part";
/// The part-file format this build writes and reads (a change of the layout bumps it).
pub const PART_VERSION: u64 = 1;

/// The most bytes of one cell's line: a successful cell with a 7-digit index and both
/// numbers at their longest (24 characters each) is 118 bytes with its separator; 128
/// leaves room. The largest part, shard 0 of 1 of a [`MAX_CELLS`]-cell map, is within the
/// sweep's [`MAX_PART_BYTES`](super::sweep::shard::MAX_PART_BYTES), which the shared reader caps every part file at.
pub const MAX_CELL_BYTES: u64 = 128;
const _: () =
    assert!(MAX_CELLS as u64 * MAX_CELL_BYTES <= super::sweep::MAX_CELLS as u64 * SWEEP_CELL_BYTES);

/// The part file's name of shard `s`, `viability-part-K-of-N.json` (a sweep's shard writes
/// `part-K-of-N.json`: the two may share a folder).
pub fn file_name(s: Shard) -> String {
    format!("{VIABILITY_PREFIX}{}", s.file_name())
}

/// One shard's share of a map: the spec, which shard, and its cells with their indices.
#[derive(Clone, Debug)]
pub struct ViabilityPart {
    shard: Shard,
    spec: ViabilitySpec,
    cells_total: usize,
    cells: Vec<(usize, QCell)>,
    wall_time_s: f64,
}

/// Runs only `shard`'s cells of `spec`'s map ([`Shard::cells`]), in parallel, through the
/// same code as the unsharded map; `on_cell` is called once per finished cell. A shard with
/// no cell (more shards than cells) is a valid, empty part.
pub fn run_shard(
    spec: &ViabilitySpec,
    shard: Shard,
    on_cell: &(dyn Fn() + Sync),
) -> Result<ViabilityPart, ViabilityError> {
    check_spec(spec)?;
    let spec = as_run(spec);
    let total = cells_of(&spec);
    let indices: Vec<usize> = shard.cells(total).collect();
    let start = Instant::now();
    let cells = run_cells(&spec, &indices, on_cell);
    Ok(ViabilityPart {
        shard,
        spec,
        cells_total: total,
        cells: indices.into_iter().zip(cells).collect(),
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// The spec's fields as the part file names them (and as [`merge`] compares them).
const SPEC_KEYS: [&str; 13] = [
    "family",
    "declaration",
    "policy",
    "params",
    "height_m",
    "speed_mps",
    "actions",
    "model",
    "rtol",
    "max_time_s",
    "planner",
    "max_force_n",
    "verify",
];

/// The spec as the part file holds it.
fn spec_value(spec: &ViabilitySpec) -> Value {
    let o = &spec.options;
    json!({
        "family": spec.family.as_str(),
        "declaration": spec.family.declaration(),
        "policy": spec.policy.as_str(),
        "params": params_value(&spec.family, &spec.params),
        "height_m": grid_value(&spec.height_m),
        "speed_mps": grid_value(&spec.speed_mps),
        "actions": spec.actions.iter().map(|a| json!({
            "name": a.name,
            "grid": grid_value(&a.grid),
        })).collect::<Vec<_>>(),
        "model": model_value(&spec.model),
        "rtol": number(o.stance.rtol),
        "max_time_s": number(o.stance.max_time_s),
        "planner": o.planner.as_str(),
        "max_force_n": spec.max_force_n.map_or(Value::Null, number),
        // A map never replays its cells (recorded so that no part passes for a verified one).
        "verify": o.verify,
    })
}

/// The action `name` stands for under `policy` with the family's parameter `names`.
fn action_var(name: &str, policy: Policy, names: &[&str]) -> Result<ActionVar, String> {
    Ok(match name {
        "theta0-deg" => ActionVar::Theta0Deg,
        "target-height" => ActionVar::TargetHeight,
        "target-speed" => ActionVar::TargetSpeed,
        other => match names.iter().position(|n| *n == other) {
            Some(i) if policy == Policy::Symmetric => ActionVar::Param(i),
            _ => {
                return Err(format!(
                    "actions: `{other}` is no action of policy {}",
                    policy.as_str()
                ));
            }
        },
    })
}

fn spec_of(v: &Value, families: &Catalog) -> Result<ViabilitySpec, String> {
    let obj = v.as_object().ok_or("not an object")?;
    if let Some(k) = obj.keys().find(|k| !SPEC_KEYS.contains(&k.as_str())) {
        return Err(format!("unknown field `{k}`"));
    }
    let family = family_of(v, families, "mapped")?;
    let params = params_of(v, &family)?;
    let model = model_of(field(v, "model")?)?;
    let policy_name = text(field(v, "policy")?, "policy")?;
    let policy = Policy::parse(policy_name)
        .ok_or_else(|| format!("policy: unknown policy `{policy_name}`"))?;
    let names = family.params().0;
    let list = field(v, "actions")?
        .as_array()
        .ok_or("actions: not a list")?;
    let mut actions = Vec::with_capacity(list.len());
    for a in list {
        let name = text(field(a, "name")?, "actions.name")?;
        actions.push(ActionAxis {
            var: action_var(name, policy, names)?,
            name: name.to_string(),
            grid: grid_of(field(a, "grid")?, &format!("actions.{name}.grid"))?,
        });
    }
    let planner_name = text(field(v, "planner")?, "planner")?;
    let planner = Planner::parse(planner_name)
        .ok_or_else(|| format!("planner: unknown planner `{planner_name}`"))?;
    if boolean(field(v, "verify")?, "verify")? {
        return Err("verify: a viability map replays no cell".into());
    }
    let mut options = GaitOptions {
        verify: false,
        planner,
        ..GaitOptions::new(float(field(v, "rtol")?, "rtol")?)
    };
    options.stance.max_time_s = float(field(v, "max_time_s")?, "max_time_s")?;
    let max_force_n = match field(v, "max_force_n")? {
        Value::Null => None,
        x => Some(float(x, "max_force_n")?),
    };
    let grid = |k: &str| -> Result<Grid, String> { grid_of(field(v, k)?, k) };
    let spec = ViabilitySpec {
        family,
        policy,
        params,
        height_m: grid("height_m")?,
        speed_mps: grid("speed_mps")?,
        actions,
        model,
        options,
        max_force_n,
    };
    check_spec(&spec).map_err(|e| e.0)?;
    Ok(as_run(&spec))
}

fn cell_value(cell: &QCell) -> Value {
    match cell {
        Ok(apex) => json!({
            "success": true,
            "landing_height_m": number(apex.height_m),
            "landing_speed_mps": number(apex.vx_mps),
        }),
        Err(kind) => json!({"success": false, "failure": kind}),
    }
}

fn cell_of(v: &Value) -> Result<(usize, QCell), String> {
    let index = uint(field(v, "index")?, "cell index")?;
    let at = |k: &str| -> Result<&Value, String> {
        v.get(k).ok_or_else(|| format!("cell {index}: no `{k}`"))
    };
    if !boolean(at("success")?, &format!("cell {index}: success"))? {
        let kind = text(at("failure")?, &format!("cell {index}: failure"))?;
        let kind = intern_kind(kind).ok_or_else(|| {
            format!("cell {index}: failure `{kind}` is not a failure kind (a-z, 0-9 and -)")
        })?;
        return Ok((index, Err(kind)));
    }
    let f = |k: &str| -> Result<f64, String> {
        let x = float(at(k)?, &format!("cell {index}: {k}"))?;
        // A map keeps no landing that is not finite (such a step is `non-finite-result`).
        if x.is_finite() {
            Ok(x)
        } else {
            Err(format!(
                "cell {index}: {k} = {x} is not a value a map writes (finite)"
            ))
        }
    };
    Ok((
        index,
        Ok(Apex {
            height_m: f("landing_height_m")?,
            vx_mps: f("landing_speed_mps")?,
        }),
    ))
}

impl ViabilityPart {
    /// Which shard this is.
    pub fn shard(&self) -> Shard {
        self.shard
    }

    /// The map this is a part of.
    pub fn spec(&self) -> &ViabilitySpec {
        &self.spec
    }

    /// The number of cells of the whole map.
    pub fn cells_total(&self) -> usize {
        self.cells_total
    }

    /// This shard's cells with their row-major indices, in increasing order.
    pub fn cells(&self) -> &[(usize, QCell)] {
        &self.cells
    }

    /// Wall time of this shard's cells, s.
    pub fn wall_time_s(&self) -> f64 {
        self.wall_time_s
    }

    /// The part file's name ([`file_name`]).
    pub fn file_name(&self) -> String {
        file_name(self.shard)
    }

    /// The part file's text (the module documentation gives its layout).
    pub fn to_json(&self) -> String {
        let header = [
            ("format", json!(PART_FORMAT)),
            ("version", json!(PART_VERSION)),
            ("shard", json!({"k": self.shard.k, "n": self.shard.n})),
            ("spec", spec_value(&self.spec)),
            ("cells_total", json!(self.cells_total)),
            ("wall_time_s", number(self.wall_time_s)),
        ];
        part_text(&header, &self.cells, cell_value)
    }

    /// Reads a part file's JSON, checking the format, the version, the spec and that the
    /// cells are exactly the shard's share. The message says what is wrong.
    pub fn from_value(v: &Value, families: &Catalog) -> Result<ViabilityPart, String> {
        if v.get("format").and_then(Value::as_str) != Some(PART_FORMAT) {
            return Err(format!(
                "not a pmb viability part (no \"format\": \"{PART_FORMAT}\")"
            ));
        }
        let version = v.get("version").and_then(Value::as_u64);
        if version != Some(PART_VERSION) {
            return Err(format!(
                "viability part format version {}, this pmb reads version {PART_VERSION} (merge with the pmb that wrote it, or rerun the shard)",
                v.get("version").map_or("(none)".into(), Value::to_string)
            ));
        }
        let shard = shard_of(v)?;
        let spec = spec_of(field(v, "spec")?, families).map_err(|e| format!("spec: {e}"))?;
        let total = cells_of(&spec);
        let (cells_total, wall_time_s, cells) = body_of(v, shard, total, "map", cell_of)?;
        Ok(ViabilityPart {
            shard,
            spec,
            cells_total,
            cells,
            wall_time_s,
        })
    }

    /// Writes the part file into `dir` (atomically), returning its path.
    pub fn write(&self, dir: &Path) -> io::Result<PathBuf> {
        let path = dir.join(self.file_name());
        crate::output::write_atomic(&path, self.to_json().as_bytes())?;
        Ok(path)
    }
}

/// A viability part as read, with the file it came from.
#[derive(Clone, Debug)]
pub struct ViabilityPartFile {
    /// The file.
    pub path: PathBuf,
    /// Its part.
    pub part: ViabilityPart,
}

/// The viability part of a part file's JSON `v` read from `path`
/// (`sweep::shard::read_part_value`); a file named `viability-part-K-of-N.json` must hold
/// shard `K/N`.
pub fn part_of_value(
    path: &Path,
    v: &Value,
    families: &Catalog,
) -> Result<ViabilityPartFile, MergeError> {
    let part = ViabilityPart::from_value(v, families).map_err(|why| MergeError::Corrupt {
        path: path.to_path_buf(),
        why,
    })?;
    check_file_name(path, part.shard)?;
    Ok(ViabilityPartFile {
        path: path.to_path_buf(),
        part,
    })
}

/// Merges one map's `N` parts (in any order) into the [`QMap`] the unsharded map gives: the
/// same spec, axes and cells; `wall_time_s` is the sum of the shards' wall times (in shard
/// order). Refuses parts of different maps or splits, a shard given twice and missing shards.
pub fn merge(parts: &[ViabilityPartFile]) -> Result<QMap, MergeError> {
    let first = parts.first().ok_or(MergeError::Empty)?;
    let views: Vec<PartView<'_, QCell>> = parts
        .iter()
        .map(|p| PartView {
            path: &p.path,
            shard: p.part.shard,
            spec: spec_value(&p.part.spec),
            cells_total: p.part.cells_total,
            cells: &p.part.cells,
            wall_time_s: p.part.wall_time_s,
        })
        .collect();
    let differ = |first, path, key, here, there| MergeError::DifferentMap {
        first,
        path,
        key,
        here,
        there,
    };
    let (cells, wall_time_s) = merge_cells(&views, &SPEC_KEYS, differ)?;
    Ok(QMap::new(first.part.spec.clone(), cells, wall_time_s))
}
