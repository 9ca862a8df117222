//! Sweeps split across machines (README "Sweeps on a cluster"): shard `K` of `N` computes
//! only its share of the grid ([`Shard::cells`]) and keeps it as a [`Part`], written to a
//! self-describing JSON file ([`Part::file_name`], `part-K-of-N.json`); [`merge`] checks
//! that a set of parts is exactly one sweep's `N` shards and rebuilds the [`SweepResult`]
//! one unsharded [`run_sweep`](super::run_sweep) would have produced, cell for cell and bit
//! for bit (the wall time excepted: the merge reports the sum of the shards' wall times).
//!
//! # The part file (format `pmb-sweep-part`, version [`PART_VERSION`])
//!
//! One JSON object, one cell per line:
//!
//! - `format` (`"pmb-sweep-part"`), `version` (2; version 1 had no `spec.declaration`);
//! - `shard`: `{"k": K, "n": N}`;
//! - `spec`: everything that reproduces the sweep: `family` (its name), `declaration` (the
//!   fingerprint of a run-time family's declaration, `fnv1a64:` and 16 hex digits, or null
//!   for a compiled one: `merge` refuses a part whose family is not the one it was swept
//!   with), `params` (a list of
//!   `{"name", "value"}` in the family's order), `speed_mps`, `theta0_deg` and `beta0_deg`
//!   (`{"start", "stop", "step"}`), `model` (`mass_kg`, `leg_length_m`, `stiffness_n_per_m`,
//!   `gravity_mps2`), `rtol`, `max_time_s`, `planner` (`spectral` | `time`), `verify` and
//!   `max_step_frequency_hz` (null for none); a general sweep's part (`version` 3,
//!   [`PART_VERSION_OVER`]) has instead of `speed_mps`, `theta0_deg` and `beta0_deg` the key
//!   `over`: `axes` (in order, each `{"name", "grid": {"start", "stop", "step"}}` or
//!   `{"name", "values": [...]}`, the name as `pmb sweep --over` takes it), `theta0_deg`
//!   (null: each cell's SLIP periodic angle) and `velocity` (`{"speed_mps", "beta0_deg"}` or
//!   `{"vx_mps", "vy_mps"}`);
//! - `cells_total`: the grid's cell count; `wall_time_s`: the shard's wall time;
//! - `cells`: the shard's cells in increasing row-major `index` (cell `(i, j)` is
//!   `i * beta0 points + j`; over general axes the last one fastest), each
//!   `{"index", "feasible": true}` with every [`StepMetrics`] field, or
//!   `{"index", "feasible": false, "kind", "t_s"}` for an infeasible cell.
//!
//! Numbers are JSON numbers in Rust's shortest round-trip form, read back exactly (serde_json
//! with `float_roundtrip`): a merged `sweep.csv` is byte-identical to the unsharded one. A
//! number that is not finite (never seen: a sweep never keeps one) is the string `"NaN"`,
//! `"inf"` or `"-inf"`, so that no value is lost either.

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;
use serde_json::{Value, json};

use super::{
    Axis, AxisValues, Cell, CellFailure, Over, Plan, SweepError, SweepResult, SweepSpec, Variable,
    Velocity, check_spec, evaluate,
};
use crate::catalog::Catalog;
use crate::studies::StepMetrics;
use crate::studies::family::FamilyRef;
use crate::studies::range::Grid;
use pmb_core::Model;
use pmb_core::gait::{GaitOptions, Planner};
use pmb_core::metrics::Profile;
use pmb_core::numfmt::Num;
use pmb_core::stance::{STANCE_MAX_STEPS, force_negative_threshold};

/// The `format` of a part file.
pub const PART_FORMAT: &str = "pmb-sweep-part";
/// The part-file format this build writes for the two-angle sweep, and reads (a change of
/// the layout bumps it).
pub const PART_VERSION: u64 = 2;
/// The part-file format of a general sweep (`pmb sweep --over`): version 2 and
/// `spec.over` (its axes and fixed touch-down) in place of `speed_mps`, `theta0_deg` and
/// `beta0_deg`. A pmb that reads only version 2 refuses it by its version.
pub const PART_VERSION_OVER: u64 = 3;

/// The most shards a sweep may be split into: [`super::MAX_CELLS`], the most cells a sweep
/// may have. More shards than cells only adds empty parts, so no useful split is refused,
/// and a merge's bookkeeping (one slot per shard) stays bounded.
pub const MAX_SHARDS: usize = super::MAX_CELLS;

/// The most bytes of one cell's line in a part file. The longest line is a feasible cell
/// with every number at its longest (24 characters, e.g. `-2.2250738585072014e-308`), a
/// 6-digit index and humps count, the longest profile name and a knee torque: 495 bytes with
/// the line's separator (449 without a leg; the test `the_longest_cell_line_fits_the_bound`
/// builds it); 512 leaves room.
pub const MAX_CELL_BYTES: u64 = 512;

/// The most bytes of a part file's header (format, shard, spec): a few hundred bytes for a
/// built-in family; a run-time family's name and parameters come from a declaration of at
/// most 1 MB (README "Declare a family at run time"), and each parameter costs its name and
/// at most 40 bytes of JSON around it in the spec, so 64 MiB is far above any real header.
pub const MAX_HEADER_BYTES: u64 = 64 << 20;

/// The largest part file [`read_part`] reads: the largest legal part, shard 0 of 1 of a
/// [`super::MAX_CELLS`]-cell sweep (1 000 000 lines of at most [`MAX_CELL_BYTES`]), plus its
/// header: 576 MiB. A larger file (or `/dev/zero`) is refused before it is read.
pub const MAX_PART_BYTES: u64 = super::MAX_CELLS as u64 * MAX_CELL_BYTES + MAX_HEADER_BYTES;

/// Shard `k` of `n` (`k` from 0 to `n - 1`).
///
/// The share is strided: cell `index` of the row-major grid belongs to shard `index mod n`.
/// A cell's cost depends on where it lies (an infeasible corner fails within a few steps, a
/// feasible region integrates whole stances), and neighbouring cells cost alike; striding
/// deals every region out over all shards, so the shards finish together, where contiguous
/// blocks would hand whole rows of cheap or costly cells to one shard.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Shard {
    /// This shard's number, `0..n`.
    pub k: usize,
    /// The number of shards, at least 1.
    pub n: usize,
}

impl Shard {
    /// Shard `k` of `n`, refusing `n = 0`, `n > MAX_SHARDS` and `k >= n`.
    pub fn new(k: usize, n: usize) -> Result<Shard, String> {
        if n == 0 {
            return Err("N must be at least 1 (shard K of N shards, K from 0 to N-1)".into());
        }
        if n > MAX_SHARDS {
            return Err(format!(
                "N must be at most {MAX_SHARDS}, the most cells a sweep may have (more shards than cells only write empty parts), got {n}"
            ));
        }
        if k >= n {
            return Err(format!(
                "K must be less than N: shards are numbered 0 to N-1, so {}",
                if n == 1 {
                    "the only shard is 0/1".to_string()
                } else {
                    format!("{n} shards are 0/{n} to {}/{n}", n - 1)
                }
            ));
        }
        Ok(Shard { k, n })
    }

    /// Parses `K/N` (decimal integers, `0 <= K < N`); the message says what is allowed.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let usage =
            || format!("`{s}`: give K/N, shard K of N shards with K from 0 to N-1 (e.g. 0/8)");
        let (k, n) = s.split_once('/').ok_or_else(usage)?;
        let int = |t: &str| -> Result<usize, String> {
            if t.is_empty() || !t.bytes().all(|b| b.is_ascii_digit()) {
                return Err(usage());
            }
            t.parse()
                .map_err(|_| format!("`{s}`: {t} is too large a shard number"))
        };
        Shard::new(int(k)?, int(n)?).map_err(|e| format!("`{s}`: {e}"))
    }

    /// The row-major indices of this shard's cells in a grid of `total` cells, in order.
    pub fn cells(&self, total: usize) -> impl Iterator<Item = usize> + use<> {
        (self.k..total).step_by(self.n)
    }

    /// How many cells of a grid of `total` cells are this shard's (0 when `k >= total`).
    pub fn count(&self, total: usize) -> usize {
        if self.k >= total {
            0
        } else {
            (total - self.k - 1) / self.n + 1
        }
    }

    /// The part file's name, `part-K-of-N.json`: the parts of one sweep may share a folder.
    pub fn file_name(&self) -> String {
        format!("part-{}-of-{}.json", self.k, self.n)
    }

    /// The shard a part file's name stands for, if it has the form `part-K-of-N.json`.
    pub fn of_file_name(name: &str) -> Option<Shard> {
        let (k, n) = name
            .strip_prefix("part-")?
            .strip_suffix(".json")?
            .split_once("-of-")?;
        Shard::parse(&format!("{k}/{n}")).ok()
    }

    /// The shard a part file's name stands for: `part-K-of-N.json` (a sweep's) or
    /// `viability-part-K-of-N.json` (a viability map's).
    pub fn of_any_file_name(name: &str) -> Option<Shard> {
        Shard::of_file_name(name.strip_prefix(VIABILITY_PREFIX).unwrap_or(name))
    }
}

/// What a viability map's part file names start with, before `part-K-of-N.json`.
pub const VIABILITY_PREFIX: &str = "viability-";

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// One shard's share of a sweep: the spec, which shard, and its cells with their indices.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    shard: Shard,
    spec: SweepSpec,
    cells_total: usize,
    cells: Vec<(usize, Cell)>,
    wall_time_s: f64,
}

/// Runs only `shard`'s cells of `spec`'s grid ([`Shard::cells`]), in parallel, through the
/// same code as [`run_sweep`](super::run_sweep); `on_cell` is called once per finished cell.
/// A shard with no cell (more shards than cells) is a valid, empty part.
pub fn run_shard(
    spec: &SweepSpec,
    shard: Shard,
    on_cell: &(dyn Fn() + Sync),
) -> Result<Part, SweepError> {
    check_spec(spec)?;
    let plan = Plan::new(spec);
    let total = plan.total();
    let indices: Vec<usize> = shard.cells(total).collect();
    let start = Instant::now();
    let cells = evaluate(spec, &plan, indices.par_iter().copied(), on_cell);
    Ok(Part {
        shard,
        spec: spec.clone(),
        cells_total: total,
        cells: indices.into_iter().zip(cells).collect(),
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

impl Part {
    /// Which shard this is.
    pub fn shard(&self) -> Shard {
        self.shard
    }

    /// The sweep this is a part of (`options.series` is always `None`: a sweep keeps none).
    pub fn spec(&self) -> &SweepSpec {
        &self.spec
    }

    /// The number of cells of the whole grid.
    pub fn cells_total(&self) -> usize {
        self.cells_total
    }

    /// This shard's cells with their row-major indices, in increasing order.
    pub fn cells(&self) -> &[(usize, Cell)] {
        &self.cells
    }

    /// Wall time of this shard's cells, s.
    pub fn wall_time_s(&self) -> f64 {
        self.wall_time_s
    }

    /// The part file's name ([`Shard::file_name`]).
    pub fn file_name(&self) -> String {
        self.shard.file_name()
    }

    /// The part file's text (the module documentation gives its layout).
    pub fn to_json(&self) -> String {
        let header = [
            ("format", json!(PART_FORMAT)),
            (
                "version",
                json!(if self.spec.over.is_some() {
                    PART_VERSION_OVER
                } else {
                    PART_VERSION
                }),
            ),
            ("shard", json!({"k": self.shard.k, "n": self.shard.n})),
            ("spec", spec_value(&self.spec)),
            ("cells_total", json!(self.cells_total)),
            ("wall_time_s", number(self.wall_time_s)),
        ];
        part_text(&header, &self.cells, cell_value)
    }

    /// Reads a part file's text, checking the format, the version, the spec and that the
    /// cells are exactly the shard's share. The message says what is wrong.
    pub fn from_json(text: &str, families: &Catalog) -> Result<Part, String> {
        let v: Value = serde_json::from_str(text).map_err(|e| format!("not JSON ({e})"))?;
        Part::from_value(&v, families)
    }

    /// [`Part::from_json`] of the parsed text.
    pub fn from_value(v: &Value, families: &Catalog) -> Result<Part, String> {
        let format = v.get("format").and_then(Value::as_str);
        if format != Some(PART_FORMAT) {
            return Err(format!(
                "not a pmb sweep part (no \"format\": \"{PART_FORMAT}\"; a viability map's part has \"pmb-viability-part\")"
            ));
        }
        let version = v.get("version").and_then(Value::as_u64);
        if version != Some(PART_VERSION) && version != Some(PART_VERSION_OVER) {
            return Err(format!(
                "part format version {}, this pmb reads version {PART_VERSION} (version {PART_VERSION_OVER} for a sweep --over) (merge with the pmb that wrote it, or rerun the shard)",
                v.get("version").map_or("(none)".into(), Value::to_string)
            ));
        }
        let shard = shard_of(v)?;
        let spec = spec_of(field(v, "spec")?, families).map_err(|e| format!("spec: {e}"))?;
        if spec.over.is_some() != (version == Some(PART_VERSION_OVER)) {
            return Err(format!(
                "a version {PART_VERSION} part holds a two-angle sweep (no spec.over), a version {PART_VERSION_OVER} part a general one (spec.over)"
            ));
        }
        let plan = Plan::new(&spec);
        let total = plan.total();
        let (cells_total, wall_time_s, cells) = body_of(v, shard, total, "grid", |c| {
            let (index, cell) = cell_of(c)?;
            if index < total {
                let (model, speed) = plan.model_and_speed(&spec, index);
                check_cell(index, &cell, &spec, &model, speed)?;
            }
            Ok((index, cell))
        })?;
        Ok(Part {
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

/// A part file's `shard`: `{"k": K, "n": N}`.
pub(crate) fn shard_of(v: &Value) -> Result<Shard, String> {
    let shard_v = field(v, "shard")?;
    Shard::new(
        uint(field(shard_v, "k")?, "shard.k")?,
        uint(field(shard_v, "n")?, "shard.n")?,
    )
    .map_err(|e| format!("shard: {e}"))
}

/// A part file's text: the `header` fields, one per line, then `cells`, one per line with
/// its index first, where a reader looks for it (the keys after it are sorted). Sweep and
/// viability parts alike.
pub(crate) fn part_text<C>(
    header: &[(&str, Value)],
    cells: &[(usize, C)],
    cell_value: impl Fn(&C) -> Value,
) -> String {
    let mut s = String::from("{\n");
    for (key, value) in header {
        s.push_str(&format!("  \"{key}\": {value},\n"));
    }
    s.push_str("  \"cells\": [");
    for (n, (index, cell)) in cells.iter().enumerate() {
        s.push_str(if n == 0 { "\n    " } else { ",\n    " });
        let body = cell_value(cell).to_string();
        s.push_str(&format!("{{\"index\":{index},{}", &body[1..]));
    }
    s.push_str(if cells.is_empty() {
        "]\n}\n"
    } else {
        "\n  ]\n}\n"
    });
    s
}

/// What [`body_of`] reads: `cells_total`, `wall_time_s` and the cells with their indices.
pub(crate) type PartBody<C> = (usize, f64, Vec<(usize, C)>);

/// A part file's `cells_total` (the `total` cells of the spec's `what`, a grid or a map),
/// `wall_time_s` and `cells`: exactly `shard`'s share in increasing index, each read by
/// `cell_of`. Sweep and viability parts alike.
pub(crate) fn body_of<C>(
    v: &Value,
    shard: Shard,
    total: usize,
    what: &str,
    mut cell_of: impl FnMut(&Value) -> Result<(usize, C), String>,
) -> Result<PartBody<C>, String> {
    let cells_total = uint(field(v, "cells_total")?, "cells_total")?;
    if cells_total != total {
        return Err(format!(
            "cells_total {cells_total}, but the spec's {what} has {total} cells"
        ));
    }
    let wall_time_s = float(field(v, "wall_time_s")?, "wall_time_s")?;
    if !(wall_time_s.is_finite() && wall_time_s >= 0.0) {
        return Err(format!(
            "wall_time_s {wall_time_s} is not a duration (finite, at least 0 s)"
        ));
    }
    let list = field(v, "cells")?.as_array().ok_or("cells: not a list")?;
    let mut cells = Vec::with_capacity(list.len());
    let mut expected = shard.cells(total);
    for c in list {
        let (index, cell) = cell_of(c)?;
        match expected.next() {
            Some(k) if k == index => cells.push((index, cell)),
            _ => {
                return Err(format!(
                    "cell {index} is not the next cell of shard {shard} (cells k with k mod {} = {}, in order)",
                    shard.n, shard.k
                ));
            }
        }
    }
    if let Some(k) = expected.next() {
        return Err(format!(
            "{} of shard {shard}'s {} cells, the first missing one is cell {k} (a truncated file?)",
            cells.len(),
            shard.count(total)
        ));
    }
    Ok((cells_total, wall_time_s, cells))
}

/// Why a set of parts could not be read or merged. Every message names the file(s).
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A path that could not be read (missing, not a file or folder, no permission).
    #[error("part {}: cannot read it ({source})", path.display())]
    Read {
        /// The path given.
        path: PathBuf,
        /// Why.
        source: io::Error,
    },
    /// A folder without a part file.
    #[error("part {}: no part file (part-K-of-N.json) in this folder (nor a viability map's viability-part-K-of-N.json)", dir.display())]
    NoPart {
        /// The folder.
        dir: PathBuf,
    },
    /// A file that is not a part of this format and version, or is inconsistent.
    #[error("part {}: {why}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// No part was given.
    #[error("no part given")]
    Empty,
    /// Parts of splits into different numbers of shards.
    #[error(
        "part {} is shard {} but {} is shard {}: parts of splits into different numbers of shards",
        path.display(), shard, first.display(), first_shard
    )]
    DifferentN {
        /// The first part.
        first: PathBuf,
        /// Its shard.
        first_shard: Shard,
        /// The part that disagrees.
        path: PathBuf,
        /// Its shard.
        shard: Shard,
    },
    /// Parts of different sweeps.
    #[error(
        "parts {} and {} are from different sweeps: spec.{key} is {there} in the first, {here} in the second",
        first.display(), path.display()
    )]
    DifferentSweep {
        /// The first part.
        first: PathBuf,
        /// The part that disagrees.
        path: PathBuf,
        /// The first spec field that differs.
        key: String,
        /// Its value in `path` (JSON).
        here: String,
        /// Its value in `first` (JSON).
        there: String,
    },
    /// Parts of different viability maps.
    #[error(
        "parts {} and {} are from different viability maps: spec.{key} is {there} in the first, {here} in the second",
        first.display(), path.display()
    )]
    DifferentMap {
        /// The first part.
        first: PathBuf,
        /// The part that disagrees.
        path: PathBuf,
        /// The first spec field that differs.
        key: String,
        /// Its value in `path` (JSON).
        here: String,
        /// Its value in `first` (JSON).
        there: String,
    },
    /// Parts of a sweep and of a viability map given together.
    #[error(
        "part {} is a {there} part but {} a {here} part: a merge joins the shards of one run",
        first.display(), path.display()
    )]
    DifferentKinds {
        /// The first part.
        first: PathBuf,
        /// The part that differs.
        path: PathBuf,
        /// What `path` is (`sweep`, `viability map`).
        here: String,
        /// What `first` is.
        there: String,
    },
    /// One shard given twice.
    #[error("shard {shard} is given twice: {} and {}", first.display(), path.display())]
    Duplicate {
        /// The shard.
        shard: Shard,
        /// Its first file.
        first: PathBuf,
        /// Its second file.
        path: PathBuf,
    },
    /// Some shards missing.
    #[error("{count} of the {n} shards missing: K = {} (a merge needs every shard, 0 to {})", list(first, *count), n - 1)]
    Missing {
        /// The number of shards.
        n: usize,
        /// How many are missing.
        count: usize,
        /// The first [`MISSING_SHOWN`] missing shards' numbers, in order.
        first: Vec<usize>,
    },
}

/// How many missing shards a [`MergeError::Missing`] names.
pub const MISSING_SHOWN: usize = 20;

/// The numbers `ks`, then how many more of `count` there are.
fn list(ks: &[usize], count: usize) -> String {
    let mut s: Vec<String> = ks.iter().map(usize::to_string).collect();
    if count > ks.len() {
        s.push(format!("and {} more", count - ks.len()));
    }
    s.join(", ")
}

/// A part as read, with the file it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct PartFile {
    /// The file.
    pub path: PathBuf,
    /// Its part.
    pub part: Part,
}

/// A part file's JSON: it must be a regular file (a symlink to one is read) of at most
/// [`MAX_PART_BYTES`] holding JSON. A sweep's and a viability map's parts are read alike
/// (their `format` says which; `crate::studies::viability_shard`).
pub fn read_part_value(path: &Path) -> Result<Value, MergeError> {
    let corrupt = |why: String| MergeError::Corrupt {
        path: path.to_path_buf(),
        why,
    };
    let read_err = |source| MergeError::Read {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(read_err)?;
    let meta = file.metadata().map_err(read_err)?;
    if !meta.is_file() {
        return Err(corrupt(
            "not a regular file (a part is the file pmb sweep --shard wrote)".into(),
        ));
    }
    let too_large = || {
        corrupt(format!(
            "larger than {MAX_PART_BYTES} bytes, the largest part a sweep can write (one shard of a {}-cell grid): not a part",
            super::MAX_CELLS
        ))
    };
    if meta.len() > MAX_PART_BYTES {
        return Err(too_large());
    }
    let mut text = String::new();
    // The file may grow after the check: never read more than the cap and a byte.
    io::Read::read_to_string(&mut io::Read::take(file, MAX_PART_BYTES + 1), &mut text)
        .map_err(read_err)?;
    if text.len() as u64 > MAX_PART_BYTES {
        return Err(too_large());
    }
    serde_json::from_str(&text).map_err(|e| corrupt(format!("not JSON ({e})")))
}

/// The `format` a part file's JSON names (`None`: none).
pub fn format_of(v: &Value) -> Option<&str> {
    v.get("format").and_then(Value::as_str)
}

/// Refuses a part whose file name `part-K-of-N.json` (or `PREFIX-part-K-of-N.json`, any
/// prefix) names another shard than the one it holds.
pub fn check_file_name(path: &Path, holds: Shard) -> Result<(), MergeError> {
    let named = path
        .file_name()
        .and_then(|n| n.to_str())
        .and_then(Shard::of_any_file_name);
    match named {
        Some(named) if named != holds => Err(MergeError::Corrupt {
            path: path.to_path_buf(),
            why: format!("holds shard {holds}, but its name says {named} (renamed?)"),
        }),
        _ => Ok(()),
    }
}

/// The sweep part of a part file's JSON `v` read from `path` ([`read_part_value`]).
pub fn part_of_value(path: &Path, v: &Value, families: &Catalog) -> Result<PartFile, MergeError> {
    let part = Part::from_value(v, families).map_err(|why| MergeError::Corrupt {
        path: path.to_path_buf(),
        why,
    })?;
    check_file_name(path, part.shard)?;
    Ok(PartFile {
        path: path.to_path_buf(),
        part,
    })
}

/// Reads one part file; a file named `part-K-of-N.json` must hold shard `K/N`. It must be a
/// regular file (a symlink to one is read) of at most [`MAX_PART_BYTES`].
pub fn read_part(path: &Path, families: &Catalog) -> Result<PartFile, MergeError> {
    part_of_value(path, &read_part_value(path)?, families)
}

/// The part files in folder `dir`, in shard order: `part-K-of-N.json` (a sweep's) and
/// `viability-part-K-of-N.json` (a viability map's); their `format` says what they hold.
pub fn part_files(dir: &Path) -> Result<Vec<PathBuf>, MergeError> {
    part_files_named(dir, Shard::of_any_file_name)
}

/// The files in `dir` whose name `of_name` reads as a shard's, in shard order.
fn part_files_named(
    dir: &Path,
    of_name: fn(&str) -> Option<Shard>,
) -> Result<Vec<PathBuf>, MergeError> {
    let read_err = |source| MergeError::Read {
        path: dir.to_path_buf(),
        source,
    };
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(read_err)? {
        let name = entry.map_err(read_err)?.file_name();
        if let Some(shard) = name.to_str().and_then(of_name) {
            names.push((shard, name));
        }
    }
    if names.is_empty() {
        return Err(MergeError::NoPart {
            dir: dir.to_path_buf(),
        });
    }
    names.sort();
    Ok(names.into_iter().map(|(_, name)| dir.join(name)).collect())
}

/// Checks that `shards` (each with its file) are every shard of one split exactly once, all
/// of splits into the same number: what both merges need once the parts agree on their spec.
pub fn check_set(shards: &[(&Path, Shard)]) -> Result<(), MergeError> {
    let Some(&(first_path, first_shard)) = shards.first() else {
        return Err(MergeError::Empty);
    };
    let n = first_shard.n;
    if let Some(&(path, shard)) = shards.iter().find(|(_, s)| s.n != n) {
        return Err(MergeError::DifferentN {
            first: first_path.to_path_buf(),
            first_shard,
            path: path.to_path_buf(),
            shard,
        });
    }
    let mut seen: std::collections::BTreeMap<usize, &Path> = std::collections::BTreeMap::new();
    for &(path, shard) in shards {
        if let Some(prev) = seen.insert(shard.k, path) {
            return Err(MergeError::Duplicate {
                shard,
                first: prev.to_path_buf(),
                path: path.to_path_buf(),
            });
        }
    }
    if seen.len() != n {
        // n <= MAX_SHARDS (Shard::new), and only the first few are kept.
        let first = (0..n)
            .filter(|k| !seen.contains_key(k))
            .take(MISSING_SHOWN)
            .collect();
        return Err(MergeError::Missing {
            n,
            count: n - seen.len(),
            first,
        });
    }
    Ok(())
}

/// The parts at `path`: every `part-K-of-N.json` in a folder (a shard's `--out`; several
/// shards may share one), in name order, or the part file `path` itself.
pub fn read_parts(path: &Path, families: &Catalog) -> Result<Vec<PartFile>, MergeError> {
    if !path.is_dir() {
        return Ok(vec![read_part(path, families)?]);
    }
    part_files_named(path, Shard::of_file_name)?
        .iter()
        .map(|p| read_part(p, families))
        .collect()
}

/// Merges one sweep's `N` parts (in any order) into the [`SweepResult`] the unsharded sweep
/// gives: the same spec, axes and cells; `wall_time_s` is the sum of the shards' wall times
/// (not the elapsed time of the whole). Refuses parts of different sweeps or splits,
/// a shard given twice and missing shards.
pub fn merge(parts: &[PartFile]) -> Result<SweepResult, MergeError> {
    let first = parts.first().ok_or(MergeError::Empty)?;
    let views: Vec<PartView<'_, Cell>> = parts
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
    let differ = |first, path, key, here, there| MergeError::DifferentSweep {
        first,
        path,
        key,
        here,
        there,
    };
    let (cells, wall_time_s) = merge_cells(&views, &SPEC_KEYS, differ)?;
    Ok(SweepResult::new(
        first.part.spec.clone(),
        cells,
        wall_time_s,
    ))
}

/// What [`merge_cells`] reads of one part file, a sweep's or a viability map's
/// (`crate::studies::viability_shard`): its file, shard, spec as the file names it, and cells.
pub(crate) struct PartView<'a, C> {
    pub path: &'a Path,
    pub shard: Shard,
    pub spec: Value,
    pub cells_total: usize,
    pub cells: &'a [(usize, C)],
    pub wall_time_s: f64,
}

/// The merge both kinds of part share: one shard count, the same spec under `keys` (`differ`
/// builds the error naming the first key that differs: the first file, this file, the key,
/// this value, the first's), a complete set of shards ([`check_set`]), every cell once; the
/// cells in grid order and the wall times summed in shard order.
pub(crate) fn merge_cells<C: Copy>(
    parts: &[PartView<'_, C>],
    keys: &[&str],
    differ: impl Fn(PathBuf, PathBuf, String, String, String) -> MergeError,
) -> Result<(Vec<C>, f64), MergeError> {
    let first = parts.first().ok_or(MergeError::Empty)?;
    for p in parts {
        if p.shard.n != first.shard.n {
            return Err(MergeError::DifferentN {
                first: first.path.to_path_buf(),
                first_shard: first.shard,
                path: p.path.to_path_buf(),
                shard: p.shard,
            });
        }
        if let Some(key) = keys.iter().find(|k| p.spec[**k] != first.spec[**k]) {
            return Err(differ(
                first.path.to_path_buf(),
                p.path.to_path_buf(),
                key.to_string(),
                p.spec[*key].to_string(),
                first.spec[*key].to_string(),
            ));
        }
    }
    let shards: Vec<(&Path, Shard)> = parts.iter().map(|p| (p.path, p.shard)).collect();
    check_set(&shards)?;
    // In shard order (the wall times add up in that order).
    let mut seen: Vec<&PartView<'_, C>> = parts.iter().collect();
    seen.sort_by_key(|p| p.shard.k);
    // Every part holds exactly its share (checked on reading), so every slot is filled once.
    let mut cells: Vec<Option<C>> = vec![None; first.cells_total];
    let mut wall_time_s = 0.0;
    for p in &seen {
        for (index, cell) in p.cells {
            cells[*index] = Some(*cell);
        }
        wall_time_s += p.wall_time_s;
    }
    let cells = cells
        .into_iter()
        .enumerate()
        .map(|(k, c)| {
            c.ok_or_else(|| MergeError::Corrupt {
                path: first.path.to_path_buf(),
                why: format!("no part holds cell {k}"),
            })
        })
        .collect::<Result<Vec<C>, MergeError>>()?;
    Ok((cells, wall_time_s))
}

/// The spec's fields as the part file names them (and as [`merge`] compares them).
const SPEC_KEYS: [&str; 15] = [
    "family",
    "declaration",
    "params",
    "speed_mps",
    "theta0_deg",
    "beta0_deg",
    "model",
    "rtol",
    "max_time_s",
    "planner",
    "verify",
    "max_step_frequency_hz",
    "series",
    "leg",
    "over",
];

/// A number in the part file: exact when finite, else its name as a string (never lost).
pub(crate) fn number(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else if v.is_nan() {
        json!("NaN")
    } else if v > 0.0 {
        json!("inf")
    } else {
        json!("-inf")
    }
}

pub(crate) fn field<'a>(v: &'a Value, key: &str) -> Result<&'a Value, String> {
    v.get(key).ok_or_else(|| format!("no `{key}`"))
}

pub(crate) fn float(v: &Value, what: &str) -> Result<f64, String> {
    match v {
        Value::Number(n) => n.as_f64(),
        Value::String(s) => match s.as_str() {
            "NaN" => Some(f64::NAN),
            "inf" => Some(f64::INFINITY),
            "-inf" => Some(f64::NEG_INFINITY),
            _ => None,
        },
        _ => None,
    }
    .ok_or_else(|| format!("{what}: not a number ({v})"))
}

pub(crate) fn opt_float(v: &Value, what: &str) -> Result<Option<f64>, String> {
    if v.is_null() {
        Ok(None)
    } else {
        float(v, what).map(Some)
    }
}

pub(crate) fn uint(v: &Value, what: &str) -> Result<usize, String> {
    v.as_u64()
        .and_then(|n| usize::try_from(n).ok())
        .ok_or_else(|| format!("{what}: not a count ({v})"))
}

pub(crate) fn boolean(v: &Value, what: &str) -> Result<bool, String> {
    v.as_bool()
        .ok_or_else(|| format!("{what}: not true or false ({v})"))
}

pub(crate) fn text<'a>(v: &'a Value, what: &str) -> Result<&'a str, String> {
    v.as_str()
        .ok_or_else(|| format!("{what}: not a string ({v})"))
}

/// The family a part names: the one place a part's family name is resolved.
fn family_by_name(name: &str, families: &Catalog) -> Result<FamilyRef, String> {
    families
        .get(name)
        .ok_or_else(|| format!("unknown family `{name}` (known: {})", families.names()))
}

pub(crate) fn grid_value(g: &Grid) -> Value {
    json!({"start": number(g.start), "stop": number(g.stop), "step": number(g.step)})
}

pub(crate) fn grid_of(v: &Value, what: &str) -> Result<Grid, String> {
    let f = |k: &str| float(field(v, k)?, &format!("{what}.{k}"));
    Grid::new(f("start")?, f("stop")?, f("step")?).map_err(|e| format!("{what}: {e}"))
}

/// The spec as the part file holds it. The family travels as its name and its parameters
/// as name/value pairs, so a reader needs nothing but the name to find the family again.
fn spec_value(spec: &SweepSpec) -> Value {
    let params = params_value(&spec.family, &spec.params);
    let o = &spec.options;
    let mut v = json!({
        "family": spec.family.as_str(),
        "declaration": spec.family.declaration(),
        "params": params,
        "speed_mps": number(spec.speed_mps),
        "theta0_deg": grid_value(&spec.theta0_deg),
        "beta0_deg": grid_value(&spec.beta0_deg),
        "model": model_value(&spec.model),
        "rtol": number(o.stance.rtol),
        "max_time_s": number(o.stance.max_time_s),
        "planner": o.planner.as_str(),
        "verify": o.verify,
        "max_step_frequency_hz": spec.max_step_frequency_hz.map_or(Value::Null, number),
        // A sweep keeps no time series ([`super::sweep_cell`] measures only); recorded so
        // that a spec asking for one does not pass for one that does not.
        "series": o.series.is_some(),
        // The leg whose knee torque the cells carry (null: none asked for).
        "leg": o.leg.map_or(Value::Null, |l| json!({
            "thigh_m": number(l.thigh_m),
            "shank_m": number(l.shank_m),
            "gear": number(l.gear),
        })),
    });
    // A general sweep: its axes and fixed touch-down in place of the two angles' grids.
    if let (Some(over), Value::Object(obj)) = (&spec.over, &mut v) {
        for k in ["speed_mps", "theta0_deg", "beta0_deg"] {
            obj.remove(k);
        }
        obj.insert("over".into(), over_value(over));
    }
    v
}

fn over_value(over: &Over) -> Value {
    let axes: Vec<Value> = over
        .axes
        .iter()
        .map(|a| match &a.values {
            AxisValues::Grid(g) => json!({"name": a.variable.name(), "grid": grid_value(g)}),
            AxisValues::List(v) => json!({
                "name": a.variable.name(),
                "values": v.iter().map(|x| number(*x)).collect::<Vec<_>>(),
            }),
        })
        .collect();
    let velocity = match over.velocity {
        Velocity::Polar {
            speed_mps,
            beta0_deg,
        } => json!({"speed_mps": number(speed_mps), "beta0_deg": number(beta0_deg)}),
        Velocity::Cartesian { vx_mps, vy_mps } => {
            json!({"vx_mps": number(vx_mps), "vy_mps": number(vy_mps)})
        }
    };
    json!({
        "axes": axes,
        "theta0_deg": over.theta0_deg.map_or(Value::Null, number),
        "velocity": velocity,
    })
}

fn over_of(v: &Value) -> Result<Over, String> {
    let list = field(v, "axes")?
        .as_array()
        .ok_or("over.axes: not a list")?;
    let mut axes = Vec::with_capacity(list.len());
    for a in list {
        let name = text(field(a, "name")?, "over.axes.name")?;
        let variable =
            Variable::parse(name).ok_or_else(|| format!("over.axes: unknown variable `{name}`"))?;
        let values = match (a.get("grid"), a.get("values")) {
            (Some(g), None) => AxisValues::Grid(grid_of(g, &format!("over.axes.{name}.grid"))?),
            (None, Some(Value::Array(xs))) => AxisValues::List(
                xs.iter()
                    .map(|x| float(x, &format!("over.axes.{name}.values")))
                    .collect::<Result<_, _>>()?,
            ),
            _ => return Err(format!("over.axes.{name}: give either `grid` or `values`")),
        };
        axes.push(Axis { variable, values });
    }
    let theta0_deg = opt_float(field(v, "theta0_deg")?, "over.theta0_deg")?;
    let vel = field(v, "velocity")?;
    let vf = |k: &str| float(field(vel, k)?, &format!("over.velocity.{k}"));
    let velocity = if vel.get("speed_mps").is_some() {
        Velocity::Polar {
            speed_mps: vf("speed_mps")?,
            beta0_deg: vf("beta0_deg")?,
        }
    } else {
        Velocity::Cartesian {
            vx_mps: vf("vx_mps")?,
            vy_mps: vf("vy_mps")?,
        }
    };
    Ok(Over {
        axes,
        theta0_deg,
        velocity,
    })
}

fn spec_of(v: &Value, families: &Catalog) -> Result<SweepSpec, String> {
    let obj = v.as_object().ok_or("not an object")?;
    if let Some(k) = obj.keys().find(|k| !SPEC_KEYS.contains(&k.as_str())) {
        return Err(format!("unknown field `{k}`"));
    }
    let family = family_of(v, families, "swept")?;
    let params = params_of(v, &family)?;
    let model = model_of(field(v, "model")?)?;
    let planner_name = text(field(v, "planner")?, "planner")?;
    let planner = Planner::parse(planner_name)
        .ok_or_else(|| format!("planner: unknown planner `{planner_name}`"))?;
    if boolean(field(v, "series")?, "series")? {
        return Err("series: a sweep keeps no time series".into());
    }
    let mut options = GaitOptions::new(float(field(v, "rtol")?, "rtol")?);
    options.stance.max_time_s = float(field(v, "max_time_s")?, "max_time_s")?;
    options.verify = boolean(field(v, "verify")?, "verify")?;
    options.planner = planner;
    options.series = None;
    // Absent from parts written before the leg: none was asked for.
    options.leg = match v.get("leg") {
        None | Some(Value::Null) => None,
        Some(l) => {
            let lf = |k: &str| float(field(l, k)?, &format!("leg.{k}"));
            Some(
                pmb_core::leg::Leg::new(lf("thigh_m")?, lf("shank_m")?, lf("gear")?)
                    .map_err(|e| e.to_string())?,
            )
        }
    };
    // A general sweep's part has `over` in place of the two angles' grids and the speed.
    let over = v.get("over").map(over_of).transpose()?;
    let paper = SweepSpec::paper(family.clone(), options.stance.rtol);
    let spec = SweepSpec {
        family,
        params,
        speed_mps: match over {
            Some(_) => paper.speed_mps,
            None => float(field(v, "speed_mps")?, "speed_mps")?,
        },
        theta0_deg: match over {
            Some(_) => paper.theta0_deg,
            None => grid_of(field(v, "theta0_deg")?, "theta0_deg")?,
        },
        beta0_deg: match over {
            Some(_) => paper.beta0_deg,
            None => grid_of(field(v, "beta0_deg")?, "beta0_deg")?,
        },
        over,
        model,
        options,
        max_step_frequency_hz: opt_float(
            field(v, "max_step_frequency_hz")?,
            "max_step_frequency_hz",
        )?,
    };
    check_spec(&spec).map_err(|e| e.to_string())?;
    Ok(spec)
}

/// The family a part's spec `v` names (`family`, `declaration`), checked against the
/// declaration it was run from: the one place a part's family is resolved (`verb`: what
/// the run did, `swept` or `mapped`).
pub(crate) fn family_of(v: &Value, families: &Catalog, verb: &str) -> Result<FamilyRef, String> {
    let recorded = field(v, "declaration")?;
    let recorded = if recorded.is_null() {
        None
    } else {
        Some(text(recorded, "declaration")?)
    };
    let name = text(field(v, "family")?, "family")?;
    let family = match (families.get(name), recorded) {
        (Some(f), _) => f,
        // A run-time family: its declaration is not in the part, only its fingerprint.
        (None, Some(r)) => {
            return Err(format!(
                "family `{name}` was {verb} from a declaration (fingerprint {r}): give the same file to merge with --family-file FILE"
            ));
        }
        (None, None) => family_by_name(name, families)?,
    };
    match (recorded, family.declaration()) {
        (None, None) => {}
        (Some(r), Some(here)) if r == here => {}
        (Some(r), Some(here)) => {
            return Err(format!(
                "family `{}` was {verb} from a declaration with fingerprint {r}, but the --family-file given declares it with {here} (another text under the same name)",
                family.as_str()
            ));
        }
        (Some(r), None) => {
            return Err(format!(
                "family `{}` was {verb} from a declaration (fingerprint {r}), but here `{}` is a compiled family: give the --family-file it was {verb} with",
                family.as_str(),
                family.as_str()
            ));
        }
        (None, Some(here)) => {
            return Err(format!(
                "family `{}` was {verb} as a compiled family, but here it is declared by a --family-file (fingerprint {here})",
                family.as_str()
            ));
        }
    }
    Ok(family)
}

/// The family's parameters of a part's spec `v` (`params`, name/value pairs in its order).
pub(crate) fn params_of(v: &Value, family: &FamilyRef) -> Result<Vec<f64>, String> {
    let names = family.params().0;
    let given = field(v, "params")?.as_array().ok_or("params: not a list")?;
    if given.len() != names.len() {
        return Err(format!(
            "params: family {} takes {} parameter(s), the part gives {}",
            family.as_str(),
            names.len(),
            given.len()
        ));
    }
    let mut params = Vec::with_capacity(names.len());
    for (name, p) in names.iter().zip(given) {
        let got = text(field(p, "name")?, "params.name")?;
        if got != *name {
            return Err(format!(
                "params: `{got}` where family {} has `{name}`",
                family.as_str()
            ));
        }
        params.push(float(field(p, "value")?, &format!("params.{name}"))?);
    }
    Ok(params)
}

/// The model of a part's spec (`model`: mass, leg length, stiffness, gravity), validated.
pub(crate) fn model_of(m: &Value) -> Result<Model, String> {
    let mf = |k: &str| float(field(m, k)?, &format!("model.{k}"));
    let model = Model {
        mass: mf("mass_kg")?,
        leg_length: mf("leg_length_m")?,
        stiffness: mf("stiffness_n_per_m")?,
        gravity: mf("gravity_mps2")?,
    };
    model.validate().map_err(|e| e.to_string())?;
    Ok(model)
}

/// The family's parameters as a part holds them, name/value pairs in the family's order.
pub(crate) fn params_value(family: &FamilyRef, params: &[f64]) -> Value {
    let names = family.params().0;
    params
        .iter()
        .enumerate()
        .map(|(i, v)| json!({"name": names.get(i), "value": number(*v)}))
        .collect()
}

/// The model as a part holds it.
pub(crate) fn model_value(m: &Model) -> Value {
    json!({
        "mass_kg": number(m.mass),
        "leg_length_m": number(m.leg_length),
        "stiffness_n_per_m": number(m.stiffness),
        "gravity_mps2": number(m.gravity),
    })
}

/// A cell's fields but its index (which [`Part::to_json`] writes first).
fn cell_value(cell: &Cell) -> Value {
    // Every field of StepMetrics (a new field fails to compile in `cell_of` below).
    match cell {
        Ok(m) => {
            let mut v = json!({
            "feasible": true,
            "start_force_n": number(m.start_force_n),
            "mid_force_n": number(m.mid_force_n),
            "max_force_n": number(m.max_force_n),
            "stance_time_s": number(m.stance_time_s),
            "cot": number(m.cot),
            "work_j": number(m.work_j),
            "step_length_m": number(m.step_length_m),
            "flight_time_s": number(m.flight_time_s),
            "humps": m.humps,
            "profile": m.profile.as_str(),
            "periodic": m.periodic,
            "verification_error_m": m.verification_error_m.map_or(Value::Null, number),
            });
            // Only with a leg (a sweep without one writes the parts it always wrote).
            if let (Some(t), Value::Object(o)) = (m.max_knee_torque_nm, &mut v) {
                o.insert("max_knee_torque_nm".into(), number(t));
            }
            v
        }
        Err(f) => json!({
            "feasible": false,
            "kind": f.kind,
            "t_s": f.t_s.map_or(Value::Null, number),
        }),
    }
}

const PROFILES: [Profile; 4] = [
    Profile::EndPeaked,
    Profile::SingleHump,
    Profile::DoubleHump,
    Profile::MultiHump,
];

fn cell_of(v: &Value) -> Result<(usize, Cell), String> {
    let index = uint(field(v, "index")?, "cell index")?;
    let at = |k: &str| -> Result<&Value, String> {
        v.get(k).ok_or_else(|| format!("cell {index}: no `{k}`"))
    };
    let f = |k: &str| float(at(k)?, &format!("cell {index}: {k}"));
    if !boolean(at("feasible")?, &format!("cell {index}: feasible"))? {
        let kind = text(at("kind")?, &format!("cell {index}: kind"))?;
        let t_s = opt_float(at("t_s")?, &format!("cell {index}: t_s"))?;
        return Ok((
            index,
            Err(CellFailure {
                kind: intern_kind(kind).ok_or_else(|| {
                    format!("cell {index}: kind `{kind}` is not a failure kind (a-z, 0-9 and -)")
                })?,
                t_s,
            }),
        ));
    }
    let profile_name = text(at("profile")?, &format!("cell {index}: profile"))?;
    let profile = PROFILES
        .into_iter()
        .find(|p| p.as_str() == profile_name)
        .ok_or_else(|| format!("cell {index}: unknown profile `{profile_name}`"))?;
    let m = StepMetrics {
        start_force_n: f("start_force_n")?,
        mid_force_n: f("mid_force_n")?,
        max_force_n: f("max_force_n")?,
        stance_time_s: f("stance_time_s")?,
        cot: f("cot")?,
        work_j: f("work_j")?,
        step_length_m: f("step_length_m")?,
        flight_time_s: f("flight_time_s")?,
        humps: uint(at("humps")?, &format!("cell {index}: humps"))?,
        profile,
        periodic: boolean(at("periodic")?, &format!("cell {index}: periodic"))?,
        verification_error_m: opt_float(
            at("verification_error_m")?,
            &format!("cell {index}: verification_error_m"),
        )?,
        // Absent from parts written before the leg: no knee was asked for there.
        max_knee_torque_nm: match v.get("max_knee_torque_nm") {
            None => None,
            Some(x) => opt_float(x, &format!("cell {index}: max_knee_torque_nm"))?,
        },
    };
    Ok((index, Ok(m)))
}

/// Refuses a cell value no sweep writes: every number finite; the forces at least the
/// leg-force-negative threshold (`stance::force_threshold_at` at the sweep's speed, twice
/// it for rounding: docs/model.md, a feasible stance never pulls); times, work, COT,
/// step length and verification error not negative (stance time and step length positive);
/// `humps` at most one per stance step ([`STANCE_MAX_STEPS`]) and matching the profile; a
/// failure time within the stance time limit. The message names the cell and the field.
fn check_cell(
    index: usize,
    cell: &Cell,
    spec: &SweepSpec,
    model: &Model,
    speed_mps: f64,
) -> Result<(), String> {
    let bad = |field: &str, v: f64, rule: &str| {
        Err(format!(
            "cell {index}: {field} = {} is not a value a sweep writes ({rule})",
            Num(v)
        ))
    };
    let limit = spec.options.stance.max_time_s;
    let m = match cell {
        Err(f) => {
            return match f.t_s {
                // Within twice the stance time limit: a last step may end past the limit.
                Some(t) if !(t.is_finite() && (0.0..=2.0 * limit).contains(&t)) => bad(
                    "t_s",
                    t,
                    &format!("a failure time lies in [0, 2 x the {limit} s stance time limit]"),
                ),
                _ => Ok(()),
            };
        }
        Ok(m) => m,
    };
    let v2 = speed_mps * speed_mps;
    let floor = -2.0
        * (force_negative_threshold(spec.options.stance.rtol, model)
            + 64.0 * f64::EPSILON * model.mass * v2 / model.leg_length);
    for (field, v) in [
        ("start_force_n", m.start_force_n),
        ("mid_force_n", m.mid_force_n),
        ("max_force_n", m.max_force_n),
    ] {
        if !(v.is_finite() && v >= floor) {
            return bad(
                field,
                v,
                &format!(
                    "a feasible stance's force is finite and at least {} N",
                    Num(floor)
                ),
            );
        }
    }
    for (field, v, positive) in [
        ("stance_time_s", m.stance_time_s, true),
        ("step_length_m", m.step_length_m, true),
        ("cot", m.cot, false),
        ("work_j", m.work_j, false),
        ("flight_time_s", m.flight_time_s, false),
    ] {
        if !(v.is_finite() && (v > 0.0 || (!positive && v == 0.0))) {
            return bad(
                field,
                v,
                if positive {
                    "finite and positive"
                } else {
                    "finite and not negative"
                },
            );
        }
    }
    if let Some(e) = m.verification_error_m
        && !(e.is_finite() && e >= 0.0)
    {
        return bad("verification_error_m", e, "finite and not negative");
    }
    if m.humps > STANCE_MAX_STEPS || Profile::from_humps(m.humps) != m.profile {
        return Err(format!(
            "cell {index}: humps = {} with profile {} is not a value a sweep writes (at most {STANCE_MAX_STEPS} humps, and the profile {} for that count)",
            m.humps,
            m.profile.as_str(),
            Profile::from_humps(m.humps.min(STANCE_MAX_STEPS)).as_str()
        ));
    }
    Ok(())
}

/// A failure kind read from a part, as the `&'static str` a [`CellFailure`] keeps: the
/// kinds are a small fixed vocabulary (`GaitError::kind`), so each distinct one is leaked
/// once and reused. `None` for text that cannot be a kind (it would reach `sweep.csv`).
pub(crate) fn intern_kind(kind: &str) -> Option<&'static str> {
    static KINDS: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());
    let valid = !kind.is_empty()
        && kind.len() <= 64
        && kind
            .bytes()
            .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-');
    if !valid {
        return None;
    }
    let mut known = KINDS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(k) = known.iter().find(|k| **k == kind) {
        return Some(k);
    }
    let k: &'static str = Box::leak(kind.to_owned().into_boxed_str());
    known.push(k);
    Some(k)
}
