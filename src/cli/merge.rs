//! `pmb merge`: the parts written by `pmb sweep --shard K/N` joined into the outputs of the
//! unsharded sweep (README "Sweeps on a cluster"), or those of `pmb viability --shard K/N`
//! into the unsharded map's (README "Viability"); each part file's `format` says which.

use clap::Args;
use std::path::PathBuf;

use super::error::{CliError, UsageError};
use super::sweep::{prepare_out, write_sweep};
use super::viability;
use crate::catalog::Catalog;
use crate::studies::sweep::shard;
use crate::studies::viability_shard;

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Output folder (created if missing): sweep.csv, summary.json and the figures, as the
    /// unsharded `pmb sweep` writes them; for a viability map's parts qmap.csv, measure.csv
    /// and viability.svg, as `pmb viability` writes them.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// A shard's output: the folder given to `pmb sweep --shard K/N --out` or `pmb viability
    /// --shard K/N --out` (every part-K-of-N.json or viability-part-K-of-N.json in it) or a
    /// part file. Every shard 0 to N-1 must be given once.
    #[arg(value_name = "PART", required = true)]
    pub parts: Vec<PathBuf>,
    /// The declaration of a run-time family the parts were swept with (`sweep
    /// --family-file FILE`), repeatable: the parts name the family, the file declares it.
    #[arg(long = "family-file", value_name = "FILE")]
    pub family_files: Vec<PathBuf>,
    /// Do not draw the COT and max-force maps.
    #[arg(long)]
    pub no_figures: bool,
    /// A sweep's figures over these swept variables, as `pmb sweep --map` draws them.
    #[arg(long, value_name = "A[,B]", conflicts_with = "no_figures")]
    pub map: Option<String>,
    /// Print summary.json on stdout instead of the readable summary.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub figures: super::args::FormatArgs,
}

/// What `wall_time_s` of a merged summary is.
pub const WALL_TIME_NOTE: &str =
    "wall_time_s is the sum of the shards' wall times, not the elapsed time of the whole sweep";

pub fn run(a: MergeArgs, catalog: &Catalog) -> Result<(), CliError> {
    // The declared families first, then the command's own. A declaration named like a
    // built-in runs as `NAME-declared`, as `sweep --family-file` named it in its parts.
    let mut families = Catalog::empty();
    for file in &a.family_files {
        let (family, warning) = super::family_file::from_file(file, catalog)?;
        if let Some(w) = warning {
            super::io::err_line(&w);
        }
        families = families.with_entry(family);
    }
    families
        .check_names()
        .map_err(|e| UsageError(format!("--family-file: {e}")))?;
    let families = catalog.shadowed_by(families);
    let mut sweeps = Vec::new();
    let mut maps = Vec::new();
    // The first part's file and kind: every part must be of that kind.
    let mut first: Option<(PathBuf, &str)> = None;
    for p in &a.parts {
        let files = if p.is_dir() {
            shard::part_files(p).map_err(usage)?
        } else {
            vec![p.clone()]
        };
        for f in files {
            let v = shard::read_part_value(&f).map_err(usage)?;
            // The part says what it is: a viability map's, or else a sweep's (whose reader
            // refuses what is neither).
            let kind = if shard::format_of(&v) == Some(viability_shard::PART_FORMAT) {
                maps.push(viability_shard::part_of_value(&f, &v, &families).map_err(usage)?);
                "viability map"
            } else {
                sweeps.push(shard::part_of_value(&f, &v, &families).map_err(usage)?);
                "sweep"
            };
            match &first {
                None => first = Some((f, kind)),
                Some((path, there)) if *there != kind => {
                    return Err(usage(shard::MergeError::DifferentKinds {
                        first: path.clone(),
                        path: f,
                        here: kind.into(),
                        there: (*there).into(),
                    }));
                }
                Some(_) => {}
            }
        }
    }
    if !maps.is_empty() {
        if a.no_figures {
            return Err(UsageError(
                "--no-figures: a viability map's merge writes qmap.csv, measure.csv and viability.svg, as pmb viability does".into(),
            )
            .into());
        }
        if a.map.is_some() {
            return Err(UsageError(
                "--map: a viability map's merge draws viability.svg over height and speed, as pmb viability does".into(),
            )
            .into());
        }
        let q = viability_shard::merge(&maps).map_err(usage)?;
        // Only once the parts are known good: a refused merge writes nothing.
        let format = a.figures.checked()?;
        viability::prepare_out(&a.out, format)?;
        return viability::finish(&q, Some(&a.out), format, a.json, Some(WALL_TIME_NOTE));
    }
    let result = shard::merge(&sweeps).map_err(usage)?;
    // Only once the parts are known good: a refused merge writes nothing.
    let format = match a.no_figures {
        false => a.figures.checked()?,
        true => a.figures.format,
    };
    prepare_out(&a.out, !a.no_figures)?;
    let map = a
        .map
        .as_deref()
        .map(|m| super::sweep::map_axes(m, &result.spec))
        .transpose()?;
    write_sweep(
        &result,
        &a.out,
        !a.no_figures,
        map.as_deref(),
        format,
        a.json,
        Some(WALL_TIME_NOTE),
    )
}

fn usage(e: shard::MergeError) -> CliError {
    UsageError(e.to_string()).into()
}
