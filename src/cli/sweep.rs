//! `pmb sweep`: a family over a grid of attack and velocity angles at one speed
//! (docs/model.md "Other studies the paper makes").

use super::output::Fix;
use clap::Args;
use std::path::{Path, PathBuf};

use super::args::{ModelArgs, TolArgs, family_params, finite, step_frequency};
use super::output::{io_failure, prepare_folder, remove_old_set, write_atomic};
use super::{CliError, UsageError};
use crate::catalog::Catalog;
use crate::studies::range::parse_grid;
use crate::studies::sweep::shard::{self, Shard};
use crate::studies::sweep::{
    self, PAPER_SPEED_MPS, SweepOptimum, SweepResult, SweepSpec, run_sweep,
};
use pmb_core::gait::GaitOptions;
use pmb_core::numfmt::Num;

#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Family: circle, quadratic, quartic, sextic, tuned-quartic, free-sextic (not slip).
    #[arg(long, value_name = "NAME", required_unless_present = "family_file")]
    pub family: Option<String>,
    /// A family declared in FILE (the text of a `family!` declaration) instead of --family.
    #[arg(long, value_name = "FILE", conflicts_with = "family")]
    pub family_file: Option<std::path::PathBuf>,
    /// Attack angles from the vertical, deg, as A:B:STEP (both ends included).
    #[arg(long, value_name = "A:B:STEP", allow_hyphen_values = true)]
    pub theta0_deg: String,
    /// Velocity angles below the horizontal, deg, as A:B:STEP (both ends included).
    #[arg(long, value_name = "A:B:STEP", allow_hyphen_values = true)]
    pub beta0_deg: String,
    /// Touch-down speed, m/s (the paper's sweep runs at 3).
    #[arg(long, value_name = "V", default_value_t = PAPER_SPEED_MPS, value_parser = finite, allow_hyphen_values = true)]
    pub speed: f64,
    /// A free design parameter of the family, NAME=VALUE (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub params: Vec<String>,
    #[command(flatten)]
    pub model: ModelArgs,
    /// With any of --thigh/--shank/--gear: each cell's largest knee torque (sweep.csv's last
    /// column, knee_torque.svg, summary.json's min_max_knee_torque).
    #[command(flatten)]
    pub leg: super::args::LegArgs,
    #[command(flatten)]
    pub tol: TolArgs,
    /// Output folder (created if missing): sweep.csv, summary.json and the figures; with
    /// --shard only the part file part-K-of-N.json.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Compute only shard K of N (K from 0 to N-1: every N-th cell of the grid) and write
    /// its part file; `pmb merge` joins the N parts into the unsharded sweep's outputs.
    #[arg(long, value_name = "K/N", value_parser = Shard::parse, allow_hyphen_values = true)]
    pub shard: Option<Shard>,
    /// Do not draw the COT and max-force maps.
    #[arg(long)]
    pub no_figures: bool,
    /// Replay every cell through the forward dynamics (doubles the cost; off by default).
    #[arg(long)]
    pub verify: bool,
    /// Leave cells whose step frequency 1 / (stance time + flight time) exceeds HZ out of the
    /// optima (they stay in sweep.csv, marked in within_step_frequency_limit).
    #[arg(long, value_name = "HZ", value_parser = step_frequency, allow_hyphen_values = true)]
    pub max_step_frequency: Option<f64>,
    /// Print summary.json on stdout instead of the readable summary.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub progress: super::progress::ProgressArgs,
}

/// Creates `dir` if needed and proves it writable, before any work: no file the sweep will
/// write may exist as a folder.
pub(super) fn prepare_out(dir: &Path, figures: bool) -> Result<(), UsageError> {
    let mut names = sweep::TABLES.to_vec();
    if figures {
        names.extend(sweep::ALL_FIGURES);
    }
    // The earlier run's maps are removed even with --no-figures ([`write_sweep`]).
    super::output::check_none_read_only(dir, &sweep::ALL_FIGURES)?;
    prepare_folder(dir, &names, "sweep.csv")
}

fn optimum_line(label: &str, o: &Option<SweepOptimum>) -> String {
    match o {
        None => format!("  {label:<14} none (no feasible cell)\n"),
        Some(o) => format!(
            "  {label:<14} theta0 {:>7} deg, beta0 {:>7} deg: COT {}, max force {} N, NI {}{}{}{}\n",
            Fix(o.theta0_deg, 3),
            Fix(o.beta0_deg, 3),
            Fix(o.cot, 5),
            Fix(o.max_force_n, 2),
            Fix(o.ni, 4),
            if o.on_boundary {
                " [on the grid's edge]"
            } else {
                ""
            },
            if o.next_to_infeasible {
                " [next to an infeasible cell]"
            } else {
                ""
            },
            if o.next_to_step_frequency_limit {
                format!(
                    " [on the step frequency limit: {:.3} Hz]",
                    o.step_frequency_hz
                )
            } else {
                String::new()
            },
        ),
    }
}

/// The sweep the arguments ask for, validated (every usage error of the command but those of
/// `--out`, which [`run`] checks next); [`super::embed::sweep`] runs it without writing files.
pub fn spec(a: &SweepArgs, catalog: &Catalog) -> Result<SweepSpec, CliError> {
    let family =
        super::family_file::resolve(a.family.as_deref(), a.family_file.as_deref(), catalog)?;
    if family.is_slip() {
        return Err(UsageError(
            "--family slip: SLIP has no free attack angle (its gait is periodic at one angle only); sweep a PMB family".into(),
        )
        .into());
    }
    super::gait::refuse_gait_only(&family, "sweep")?;
    let theta = parse_grid(&a.theta0_deg).map_err(|e| UsageError(format!("--theta0-deg {e}")))?;
    let beta = parse_grid(&a.beta0_deg).map_err(|e| UsageError(format!("--beta0-deg {e}")))?;
    if !(theta.start > 0.0 && theta.value(theta.len() - 1) < 90.0) {
        return Err(UsageError(format!(
            "--theta0-deg {theta}: attack angles must lie strictly between 0 and 90 deg"
        ))
        .into());
    }
    if !(beta.start >= 0.0 && beta.value(beta.len() - 1) < 90.0) {
        return Err(UsageError(format!(
            "--beta0-deg {beta}: velocity angles must lie in [0, 90) deg below the horizontal"
        ))
        .into());
    }
    sweep::check_cells(&theta, &beta)
        .map_err(|e| UsageError(format!("--theta0-deg {theta} --beta0-deg {beta}: {e}")))?;
    if a.speed <= 0.0 {
        return Err(UsageError(format!(
            "--speed must be a positive number of m/s, got {}",
            Num(a.speed)
        ))
        .into());
    }
    let model = a.model.model()?;
    let rtol = a.tol.rtol()?;
    let planner = a.tol.planner_for(&family)?;
    let (names, defaults) = family.params();
    let params = family_params(family.as_str(), names, defaults, &a.params)?;
    Ok(SweepSpec {
        family,
        params,
        speed_mps: a.speed,
        theta0_deg: theta,
        beta0_deg: beta,
        model,
        options: GaitOptions {
            verify: a.verify,
            planner,
            // A leg flag asks for the knee torque in every cell (and its map); a cell the leg
            // cannot carry is infeasible with its kind.
            leg: if a.leg.any() {
                Some(a.leg.leg()?)
            } else {
                None
            },
            ..GaitOptions::new(rtol)
        },
        max_step_frequency_hz: a.max_step_frequency,
    })
}

pub fn run(a: SweepArgs, catalog: &Catalog) -> Result<(), CliError> {
    let spec = spec(&a, catalog)?;
    let (family, theta, beta) = (spec.family.clone(), spec.theta0_deg, spec.beta0_deg);
    match a.shard {
        Some(shard) => {
            let name = shard.file_name();
            prepare_folder(&a.out, &[&name], &name)?;
        }
        None => prepare_out(&a.out, !a.no_figures)?,
    }
    let total = theta.len() * beta.len();
    let n = a.shard.map_or(total, |s| s.count(total)) as u64;
    let bar = super::progress::Progress::counter(
        a.progress.progress,
        match a.shard {
            Some(s) => format!("sweep {} shard {s}", family.as_str()),
            None => format!("sweep {}", family.as_str()),
        },
        n,
        "cells",
    );
    if let Some(shard) = a.shard {
        let part =
            shard::run_shard(&spec, shard, &|| bar.inc()).map_err(|e| UsageError(e.to_string()))?;
        bar.finish();
        return write_part(&part, &a.out, a.json);
    }
    let result = run_sweep(&spec, &|| bar.inc()).map_err(|e| UsageError(e.to_string()))?;
    bar.finish();
    write_sweep(&result, &a.out, !a.no_figures, a.json, None)
}

/// The first line of the readable summary: the family, the grid and the settings.
fn heading(spec: &SweepSpec, what: &str) -> String {
    format!(
        "sweep {}{what} (theta0 {} deg, beta0 {} deg), V = {} m/s, rtol {:e}, {}\n",
        spec.family.as_str(),
        spec.theta0_deg,
        spec.beta0_deg,
        Num(spec.speed_mps),
        spec.options.stance.rtol,
        if spec.options.verify {
            "verified against forward dynamics"
        } else {
            "not verified (pass --verify)"
        }
    )
}

/// A shard's output: its part file only (the tables and maps need every cell: `pmb merge`).
fn write_part(part: &shard::Part, out: &Path, json: bool) -> Result<(), CliError> {
    let path = part
        .write(out)
        .map_err(|e| CliError::Failure(io_failure(&out.join(part.file_name()), &e)))?;
    let feasible = part.cells().iter().filter(|(_, c)| c.is_ok()).count();
    let (s, total) = (part.shard(), part.cells_total());
    let note = "a shard writes only its part file (no sweep.csv, summary.json or figures): once every shard is done, pmb merge --out DIR PART... writes them";
    if json {
        let v = serde_json::json!({
            "shard": {"k": s.k, "n": s.n},
            "part": path.display().to_string(),
            "cells": part.cells().len(),
            "cells_total": total,
            "feasible": feasible,
            "infeasible": part.cells().len() - feasible,
            "note": note,
            "wall_time_s": crate::studies::num(part.wall_time_s()),
        });
        super::io::out_line(&v.to_string())?;
        return Ok(());
    }
    let spec = part.spec();
    let mut text = heading(
        spec,
        &format!(
            " shard {s}: {} of the {} x {} = {total} cells",
            part.cells().len(),
            spec.theta0_deg.len(),
            spec.beta0_deg.len()
        ),
    );
    text.push_str(&format!(
        "  feasible {feasible}, infeasible {}\n",
        part.cells().len() - feasible
    ));
    text.push_str(&format!("  wrote {}\n", path.display()));
    text.push_str(&format!("  {note}\n"));
    text.push_str(&format!("  wall time {:.2} s\n", part.wall_time_s()));
    super::io::out(&text)?;
    Ok(())
}

/// Writes a finished sweep into `out` and prints its summary: `pmb sweep` and `pmb merge`
/// (which passes `wall_time_note`, saying what its `wall_time_s` adds up) alike.
pub(super) fn write_sweep(
    result: &SweepResult,
    out: &Path,
    figures: bool,
    json: bool,
    wall_time_note: Option<&str>,
) -> Result<(), CliError> {
    // The earlier run's set first, figures too (with --no-figures, stale maps would pass for
    // this run's): an interruption leaves part of the new set, never a mix.
    let mut old = sweep::TABLES.to_vec();
    old.extend(sweep::ALL_FIGURES);
    remove_old_set(out, &old)?;
    let write = |name: &str, bytes: &[u8]| -> Result<PathBuf, CliError> {
        let path = out.join(name);
        write_atomic(&path, bytes).map_err(|e| CliError::Failure(io_failure(&path, &e)))?;
        Ok(path)
    };
    let mut written = vec![write("sweep.csv", result.csv().as_bytes())?];
    let mut summary = result.summary_value();
    if let (Some(note), Some(obj)) = (wall_time_note, summary.as_object_mut()) {
        obj.insert("wall_time_note".into(), note.into());
    }
    written.push(write(
        "summary.json",
        format!(
            "{}\n",
            serde_json::to_string_pretty(&summary).unwrap_or_default()
        )
        .as_bytes(),
    )?);
    let mut no_figures_note = None;
    if figures {
        let figs = sweep::write_figures(result, out).map_err(|e| {
            CliError::Failure(super::Failure {
                kind: "io-error".into(),
                message: format!("cannot write the figures in {}: {e}", out.display()),
                t_s: None,
            })
        })?;
        if figs.is_empty() {
            no_figures_note = Some("  figures: none drawn (no feasible cell to map)\n");
        }
        written.extend(figs);
    }

    if json {
        super::io::out_line(&summary.to_string())?;
        return Ok(());
    }
    let s = result.summary();
    let mut out = heading(
        &result.spec,
        &format!(
            ": {} x {} cells",
            result.theta0_deg.len(),
            result.beta0_deg.len()
        ),
    );
    let reasons: Vec<String> = s
        .infeasible
        .iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect();
    out.push_str(&format!(
        "  feasible {}, infeasible {}{}\n",
        s.feasible,
        result.cells.len() - s.feasible,
        if reasons.is_empty() {
            String::new()
        } else {
            format!(" ({})", reasons.join(", "))
        }
    ));
    if let Some(hz) = result.spec.max_step_frequency_hz {
        out.push_str(&format!(
            "  step frequency limit {} Hz: {} feasible cells above it, left out of the optima\n",
            Num(hz),
            s.above_step_frequency_limit
        ));
    }
    out.push_str(&optimum_line("min COT", &s.min_cot));
    out.push_str(&optimum_line("min max force", &s.min_max_force));
    out.push_str(&optimum_line("min NI", &s.min_ni));
    if result.spec.options.leg.is_some() {
        out.push_str(&optimum_line("min knee torq", &s.min_max_knee_torque));
        if let Some(o) = &s.min_max_knee_torque
            && let Ok(m) = result.cell(o.i, o.j)
            && let Some(t) = m.max_knee_torque_nm
        {
            out.push_str(&format!("  {:<14} {} N m there\n", "", Fix(t, 2)));
        }
    }
    out.push_str(&format!("  NI = {}\n", sweep::NI_DEFINITION));
    for p in &written {
        out.push_str(&format!("  wrote {}\n", p.display()));
    }
    if let Some(note) = no_figures_note {
        out.push_str(note);
    }
    out.push_str(&format!(
        "  wall time {:.2} s{}\n",
        result.wall_time_s,
        if wall_time_note.is_some() {
            " (the shards' wall times added up)"
        } else {
            ""
        }
    ));
    super::io::out(&out)?;
    Ok(())
}
