//! `pmb report --out DIR`: the main job (README's first command).

use clap::Args;
use std::path::PathBuf;
use std::time::Instant;

use super::error::{CliError, Failure, UsageError};

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Folder for report.md, report.html and the SVG figures (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Stance planner for the path families: `spectral` (default) or `time`.
    #[arg(long, value_name = "METHOD", value_parser = super::args::parse_planner)]
    pub method: Option<pmb_core::gait::Planner>,
}

pub fn run(a: ReportArgs) -> Result<(), CliError> {
    let start = Instant::now();
    let files = write(&a, &mut |stage: &str| {
        super::io::err_line(&format!(
            "[{:>6.2} s] {stage}",
            start.elapsed().as_secs_f64()
        ));
    })?;
    super::io::err_line(&format!(
        "[{:>6.2} s] wrote {}, {} and {} figures",
        start.elapsed().as_secs_f64(),
        files.markdown.display(),
        files.html.display(),
        files.figures.len()
    ));
    Ok(())
}

/// Checks the folder, then writes the report into it, calling `progress` at each stage (the
/// command prints it; `embed::report` keeps quiet).
pub fn write(
    a: &ReportArgs,
    progress: &mut dyn FnMut(&str),
) -> Result<crate::report::ReportFiles, CliError> {
    super::output::check_outputs(&a.out, &crate::report::FILES)?;
    std::fs::create_dir_all(&a.out).map_err(|e| {
        UsageError(format!(
            "--out {}: cannot create the folder ({e})",
            a.out.display()
        ))
    })?;
    super::output::check_writable(&a.out.join("report.md"), "--out")?;
    // The earlier report's files go first: an interrupted report leaves part of the new
    // set, never a mix of two runs (README "Files").
    super::output::remove_old_set(&a.out, &crate::report::FILES)?;
    crate::report::write_report(
        &a.out,
        a.method.unwrap_or(pmb_core::gait::Planner::Spectral),
        progress,
    )
    .map_err(|e| {
        Failure {
            kind: match e {
                crate::report::ReportError::Io(..) => "io-error",
                _ => "report-failed",
            }
            .into(),
            message: e.to_string(),
            t_s: None,
        }
        .into()
    })
}
