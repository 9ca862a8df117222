//! `pmb viability`: the Q-map of a policy over apex states and actions, its viable set and
//! the viability measure per state (`crate::studies::viability`; docs/model.md "Viability:
//! the Q-map and its viable set"). Exit codes as every command: 2 for a bad argument (before
//! any cell runs), 1 for a file that cannot be written; unsuccessful cells are results.

use clap::Args;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

use super::args::{ModelArgs, TolArgs, family_params, finite};
use super::error::{CliError, Failure, UsageError};
use super::output::{Fix, Format, io_failure, num, prepare_folder, remove_old_set, write_atomic};
use super::steps::{family_for, parse_policy};
use crate::catalog::Catalog;
use crate::studies::range::parse_grid;
use crate::studies::sweep::shard::Shard;
use crate::studies::viability::{
    ActionAxis, ActionVar, QMap, Viability, ViabilitySpec, policy_label, run_qmap,
};
use crate::studies::viability_shard;
use pmb_core::gait::GaitOptions;
use pmb_core::numfmt::Num;
use pmb_core::steps::Policy;

/// The files a map writes into `--out` (`viability.png` for `viability.svg` with `--format
/// png`).
pub const FILES: [&str; 3] = ["qmap.csv", "measure.csv", "viability.svg"];

/// Creates `--out` if needed and proves it writable before any work, its figure in `format`.
pub(super) fn prepare_out(dir: &Path, format: Format) -> Result<(), UsageError> {
    super::output::prepare_figures_folder(dir, &FILES, FILES[0], format)
}

/// What the summary says of verification.
pub const VERIFICATION_NOTE: &str =
    "cells were not replayed through the forward dynamics (no verification in a viability map)";

#[derive(Args, Debug)]
pub struct ViabilityArgs {
    #[command(flatten)]
    pub family: super::family_file::PolicyFamilyArgs,
    /// How each stance is planned: symmetric, deadbeat or slip (default: slip for --family
    /// slip, deadbeat for takeoff-quintic, symmetric for a path family).
    #[arg(long, value_name = "POLICY", value_parser = parse_policy)]
    pub policy: Option<Policy>,
    /// Apex heights above the ground, m, as A:B:STEP (both ends included).
    #[arg(long, value_name = "A:B:STEP", allow_hyphen_values = true)]
    pub height: String,
    /// Apex horizontal speeds, m/s, as A:B:STEP.
    #[arg(long, value_name = "A:B:STEP", allow_hyphen_values = true)]
    pub speed: String,
    /// An action axis, NAME=A:B:STEP (repeatable; theta0-deg is required): theta0-deg (the
    /// attack angle, deg), for the deadbeat policy target-height (m) and target-speed (m/s),
    /// for the symmetric policy a parameter of the family by its name.
    #[arg(
        long,
        value_name = "NAME=A:B:STEP",
        allow_hyphen_values = true,
        required = true
    )]
    pub action: Vec<String>,
    /// A free design parameter of the family held fixed, NAME=VALUE (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub params: Vec<String>,
    /// The largest leg force a successful step may need, N (default: none).
    #[arg(long, value_name = "N", value_parser = finite, allow_hyphen_values = true)]
    pub max_force: Option<f64>,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub tol: TolArgs,
    /// Write qmap.csv, measure.csv and viability.svg into DIR (created if missing); with
    /// --shard only the part file viability-part-K-of-N.json.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Compute only shard K of N (K from 0 to N-1: every N-th cell of the map) and write its
    /// part file into --out; `pmb merge` joins the N parts into the unsharded map's outputs
    /// (the viable set and the measure need every cell, so they come from the merge).
    #[arg(long, value_name = "K/N", value_parser = Shard::parse, allow_hyphen_values = true)]
    pub shard: Option<Shard>,
    #[command(flatten)]
    pub figures: super::args::FormatArgs,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub progress: super::progress::ProgressArgs,
}

/// The action axes of `--action NAME=A:B:STEP`.
fn actions(
    given: &[String],
    policy: Policy,
    names: &[&str],
) -> Result<Vec<ActionAxis>, UsageError> {
    let mut out: Vec<ActionAxis> = Vec::new();
    for item in given {
        let Some((name, range)) = item.split_once('=') else {
            return Err(UsageError(format!(
                "--action takes NAME=A:B:STEP, got `{item}`"
            )));
        };
        let name = name.trim();
        let var = match name {
            "theta0-deg" => ActionVar::Theta0Deg,
            "target-height" | "target-speed" if policy != Policy::Deadbeat => {
                return Err(UsageError(format!(
                    "--action {name}: only the deadbeat policy has a take-off target (this is policy {})",
                    policy.as_str()
                )));
            }
            "target-height" => ActionVar::TargetHeight,
            "target-speed" => ActionVar::TargetSpeed,
            other => match names.iter().position(|n| *n == other) {
                Some(i) if policy == Policy::Symmetric => ActionVar::Param(i),
                _ => {
                    let known = match policy {
                        Policy::Slip => "theta0-deg".to_string(),
                        Policy::Deadbeat | Policy::DeadbeatSeen => {
                            "theta0-deg, target-height, target-speed".to_string()
                        }
                        Policy::Symmetric if names.is_empty() => "theta0-deg".to_string(),
                        Policy::Symmetric => {
                            format!("theta0-deg or a parameter: {}", names.join(", "))
                        }
                    };
                    return Err(UsageError(format!(
                        "--action {other}: no such action for policy {} (known: {known})",
                        policy.as_str()
                    )));
                }
            },
        };
        if out.iter().any(|a| a.var == var) {
            return Err(UsageError(format!("--action {name}: given twice")));
        }
        let grid = parse_grid(range).map_err(|e| UsageError(format!("--action {name} {e}")))?;
        out.push(ActionAxis {
            var,
            name: name.to_string(),
            grid,
        });
    }
    if !out.iter().any(|a| a.var == ActionVar::Theta0Deg) {
        return Err(UsageError(
            "--action theta0-deg=A:B:STEP is required (the attack angles of the touch-down)".into(),
        ));
    }
    Ok(out)
}

/// The map the arguments ask for, validated (every usage error but those of `--out`).
pub fn spec(a: &ViabilityArgs, catalog: &Catalog) -> Result<ViabilitySpec, CliError> {
    let named = a.family.resolve(catalog)?;
    let policy = match (a.policy, &named) {
        (Some(p), _) => p,
        (None, Some(f)) => f.kind().default_policy(),
        (None, None) => {
            return Err(UsageError(
                "give --family NAME or --family-file FILE (slip, a path family, or takeoff-quintic) or --policy POLICY"
                    .into(),
            )
            .into());
        }
    };
    if policy == Policy::DeadbeatSeen {
        return Err(UsageError(
            "--policy deadbeat-seen: the map's steps are on level ground, where the policy that sees the ground is the deadbeat policy; give --policy deadbeat".into(),
        )
        .into());
    }
    let family = family_for(policy, a.policy.is_some(), named, catalog)?;
    let (names, defaults) = family.params();
    if policy == Policy::Deadbeat && !a.params.is_empty() {
        return Err(UsageError(
            "--param: the deadbeat policy's take-off quintic has its take-off velocity set by the target and its angle solved".into(),
        )
        .into());
    }
    let params = family_params(family.as_str(), names, defaults, &a.params)?;
    let actions = actions(&a.action, policy, names)?;
    let height = parse_grid(&a.height).map_err(|e| UsageError(format!("--height {e}")))?;
    let speed = parse_grid(&a.speed).map_err(|e| UsageError(format!("--speed {e}")))?;
    if height.start <= 0.0 {
        return Err(UsageError(format!(
            "--height {height}: apex heights must be positive numbers of m"
        ))
        .into());
    }
    if speed.start <= 0.0 {
        return Err(UsageError(format!(
            "--speed {speed}: apex speeds must be positive numbers of m/s (forward running)"
        ))
        .into());
    }
    if let Some(f) = a.max_force
        && f <= 0.0
    {
        return Err(UsageError(format!(
            "--max-force must be a positive number of N, got {}",
            Num(f)
        ))
        .into());
    }
    let spec = ViabilitySpec {
        family: family.clone(),
        policy,
        params,
        height_m: height,
        speed_mps: speed,
        actions,
        model: a.model.model()?,
        options: GaitOptions {
            verify: false,
            planner: a.tol.planner_for(&family)?,
            ..GaitOptions::new(a.tol.rtol()?)
        },
        max_force_n: a.max_force,
    };
    crate::studies::viability::check_spec(&spec).map_err(|e| UsageError(e.0))?;
    Ok(spec)
}

/// The summary as JSON (the `--json` output).
pub fn summary_value(q: &QMap, v: &Viability, files: &[PathBuf]) -> Value {
    let spec = &q.spec;
    let grid = |g: &crate::studies::range::Grid, n: usize| json!({"start": num(g.start), "stop": num(g.stop), "step": num(g.step), "n": n});
    let (ok, failures) = q.counts();
    let names = spec.family.params().0;
    let params: serde_json::Map<String, Value> = names
        .iter()
        .zip(&spec.params)
        .map(|(n, x)| (n.to_string(), num(*x)))
        .collect();
    json!({
        "policy": spec.policy.as_str(),
        "family": spec.family.as_str(),
        "params": params,
        "height_m": grid(&spec.height_m, q.heights.len()),
        "speed_mps": grid(&spec.speed_mps, q.speeds.len()),
        "actions": spec.actions.iter().map(|a| json!({
            "name": a.name,
            "column": a.column(),
            "start": num(a.grid.start),
            "stop": num(a.grid.stop),
            "step": num(a.grid.step),
            "n": a.grid.len(),
        })).collect::<Vec<_>>(),
        "states": q.states(),
        "actions_per_state": q.actions,
        "cells": q.cells.len(),
        "successful_cells": ok,
        "failed_cells_by_kind": failures,
        "viable_states": v.viable.iter().filter(|&&x| x).count(),
        "pruning_passes": v.passes,
        "mean_measure": num(v.measure.iter().sum::<f64>() / v.measure.len() as f64),
        "max_force_n": spec.max_force_n.map_or(Value::Null, num),
        "rtol": num(spec.options.stance.rtol),
        "planner": spec.family.kind().stance_planner(spec.options.planner).as_str(),
        "verified": false,
        "verification_note": VERIFICATION_NOTE,
        "files": files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        "wall_time_s": num(q.wall_time_s),
    })
}

/// Writes the map's files into `dir`, the figure in `format`; the figure only when both
/// state axes have two values. The earlier run's set goes first, its figure in either format.
fn write_files(
    q: &QMap,
    v: &Viability,
    dir: &Path,
    format: Format,
) -> Result<(Vec<PathBuf>, bool), CliError> {
    let old = super::output::every_format(&FILES);
    remove_old_set(dir, &old.iter().map(String::as_str).collect::<Vec<_>>())?;
    let write = |name: &str, bytes: &[u8]| -> Result<PathBuf, CliError> {
        let path = dir.join(name);
        write_atomic(&path, bytes).map_err(|e| CliError::Failure(io_failure(&path, &e)))?;
        Ok(path)
    };
    let mut written = vec![
        write(FILES[0], q.csv(v).as_bytes())?,
        write(FILES[1], q.measure_csv(v).as_bytes())?,
    ];
    let drawn = match q.measure_svg(v) {
        None => false,
        Some(svg) => {
            let svg = svg.map_err(|e| {
                CliError::Failure(Failure {
                    kind: "io-error".into(),
                    message: format!(
                        "cannot draw {}: {e}",
                        dir.join(format.file_name(FILES[2])).display()
                    ),
                    t_s: None,
                })
            })?;
            let path = super::output::write_figure_file(dir, FILES[2], &svg, format)?;
            written.push(path);
            true
        }
    };
    Ok((written, drawn))
}

pub fn run(a: ViabilityArgs, catalog: &Catalog) -> Result<(), CliError> {
    let spec = spec(&a, catalog)?;
    let total = crate::studies::viability::cells_of(&spec);
    if let Some(shard) = a.shard {
        let Some(dir) = &a.out else {
            return Err(UsageError(
                "--shard K/N needs --out DIR, the folder its part file is written to".into(),
            )
            .into());
        };
        let name = viability_shard::file_name(shard);
        prepare_folder(dir, &[&name], &name)?;
        let bar = super::progress::Progress::counter(
            a.progress.progress,
            format!("viability {} shard {shard}", spec.policy.as_str()),
            shard.count(total) as u64,
            "cells",
        );
        let part =
            viability_shard::run_shard(&spec, shard, &|| bar.inc()).map_err(|e| UsageError(e.0))?;
        bar.finish();
        return write_part(&part, dir, a.json);
    }
    let format = match a.out {
        Some(_) => a.figures.checked()?,
        None => a.figures.format,
    };
    if let Some(dir) = &a.out {
        prepare_out(dir, format)?;
    }
    let bar = super::progress::Progress::counter(
        a.progress.progress,
        format!("viability {}", spec.policy.as_str()),
        total as u64,
        "cells",
    );
    let q = run_qmap(&spec, &|| bar.inc()).map_err(|e| UsageError(e.0))?;
    bar.finish();
    finish(&q, a.out.as_deref(), format, a.json, None)
}

/// The viable set and measure of a finished map, its files written into `out` and its
/// summary printed: `pmb viability` and `pmb merge` (which passes `wall_time_note`, saying
/// what its `wall_time_s` adds up) alike.
pub(super) fn finish(
    q: &QMap,
    out: Option<&Path>,
    format: Format,
    json: bool,
    wall_time_note: Option<&str>,
) -> Result<(), CliError> {
    let v = q.viability();
    let (files, drawn) = match out {
        Some(dir) => write_files(q, &v, dir, format)?,
        None => (Vec::new(), false),
    };
    if json {
        let mut value = summary_value(q, &v, &files);
        if let (Some(note), Some(obj)) = (wall_time_note, value.as_object_mut()) {
            obj.insert("wall_time_note".into(), note.into());
        }
        return super::io::out_line(&value.to_string());
    }
    let mut text = summary_text(q, &v, &files, (out.is_some() && !drawn).then_some(format));
    if wall_time_note.is_some() {
        text = format!("{} (the shards' wall times added up)\n", text.trim_end());
    }
    super::io::out(&text)
}

/// What a shard writes: its part file only (the viable set needs every cell: `pmb merge`).
pub const SHARD_NOTE: &str = "a shard writes only its part file (no qmap.csv, measure.csv or viability.svg: the viable set needs every cell): once every shard is done, pmb merge --out DIR PART... writes them";

fn write_part(
    part: &viability_shard::ViabilityPart,
    dir: &Path,
    json: bool,
) -> Result<(), CliError> {
    let path = part
        .write(dir)
        .map_err(|e| CliError::Failure(io_failure(&dir.join(part.file_name()), &e)))?;
    let ok = part.cells().iter().filter(|(_, c)| c.is_ok()).count();
    let (s, total) = (part.shard(), part.cells_total());
    if json {
        let v = json!({
            "shard": {"k": s.k, "n": s.n},
            "part": path.display().to_string(),
            "cells": part.cells().len(),
            "cells_total": total,
            "successful_cells": ok,
            "failed_cells": part.cells().len() - ok,
            "note": SHARD_NOTE,
            "wall_time_s": num(part.wall_time_s()),
        });
        return super::io::out_line(&v.to_string());
    }
    let text = format!(
        "viability of the {} shard {s}: {} of the {total} cells\n  successful steps {ok}, failed {}\n  wrote {}\n  {SHARD_NOTE}\n  wall time {:.2} s\n",
        policy_label(part.spec()),
        part.cells().len(),
        part.cells().len() - ok,
        path.display(),
        part.wall_time_s()
    );
    super::io::out(&text)
}

/// The readable summary; `no_figure`: the format of the figure not drawn (a state axis with
/// one value).
pub fn summary_text(
    q: &QMap,
    v: &Viability,
    files: &[PathBuf],
    no_figure: Option<Format>,
) -> String {
    let spec = &q.spec;
    let axes: Vec<String> = spec
        .actions
        .iter()
        .map(|a| format!("{} {}", a.name, a.grid))
        .collect();
    let mut out = format!(
        "viability of the {}: {} heights ({} m) x {} speeds ({} m/s) = {} states, {} actions each ({}), {} cells; rtol {:e}, not verified against forward dynamics\n",
        policy_label(spec),
        q.heights.len(),
        spec.height_m,
        q.speeds.len(),
        spec.speed_mps,
        q.states(),
        q.actions,
        axes.join(", "),
        q.cells.len(),
        spec.options.stance.rtol,
    );
    if let Some(f) = spec.max_force_n {
        out.push_str(&format!("  force limit {} N\n", Num(f)));
    }
    let (ok, failures) = q.counts();
    let reasons: Vec<String> = failures.iter().map(|(k, n)| format!("{k} {n}")).collect();
    out.push_str(&format!(
        "  successful steps {ok} of {}{}\n",
        q.cells.len(),
        if reasons.is_empty() {
            String::new()
        } else {
            format!(" (failed: {})", reasons.join(", "))
        }
    ));
    let viable = v.viable.iter().filter(|&&x| x).count();
    out.push_str(&format!(
        "  viable states {viable} of {} after {} pruning pass{} (the last removes nothing); mean measure {}\n",
        q.states(),
        v.passes,
        if v.passes == 1 { "" } else { "es" },
        Fix(v.measure.iter().sum::<f64>() / v.measure.len() as f64, 4)
    ));
    for p in files {
        out.push_str(&format!("  wrote {}\n", p.display()));
    }
    if let Some(format) = no_figure {
        out.push_str(&format!(
            "  {}: not drawn (a state axis with one value has no area to map)\n",
            format.file_name(FILES[2])
        ));
    }
    out.push_str(&format!("  wall time {:.2} s\n", q.wall_time_s));
    out
}
