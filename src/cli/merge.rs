//! `pmb merge`: the parts written by `pmb sweep --shard K/N` joined into the outputs of the
//! unsharded sweep (README "Sweeps on a cluster").

use clap::Args;
use std::path::PathBuf;

use super::sweep::{prepare_out, write_sweep};
use super::{CliError, UsageError};
use crate::catalog::Catalog;
use crate::studies::sweep::shard;

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Output folder (created if missing): sweep.csv, summary.json and the figures, as the
    /// unsharded `pmb sweep` writes them.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// A shard's output: the folder given to `pmb sweep --shard K/N --out` (every
    /// part-K-of-N.json in it) or a part file. Every shard 0 to N-1 must be given once.
    #[arg(value_name = "PART", required = true)]
    pub parts: Vec<PathBuf>,
    /// The declaration of a run-time family the parts were swept with (`sweep
    /// --family-file FILE`), repeatable: the parts name the family, the file declares it.
    #[arg(long = "family-file", value_name = "FILE")]
    pub family_files: Vec<PathBuf>,
    /// Do not draw the COT and max-force maps.
    #[arg(long)]
    pub no_figures: bool,
    /// Print summary.json on stdout instead of the readable summary.
    #[arg(long)]
    pub json: bool,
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
    let mut parts = Vec::new();
    for p in &a.parts {
        parts.extend(shard::read_parts(p, &families).map_err(|e| UsageError(e.to_string()))?);
    }
    let result = shard::merge(&parts).map_err(|e| UsageError(e.to_string()))?;
    // Only once the parts are known good: a refused merge writes nothing.
    prepare_out(&a.out, !a.no_figures)?;
    write_sweep(&result, &a.out, !a.no_figures, a.json, Some(WALL_TIME_NOTE))
}
