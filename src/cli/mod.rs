//! The `pmb` command: a stable interface that scripts rely on (README "Command line").
//! Exit codes: 0 success, 1 infeasible gait or failed computation, 2 bad arguments.

mod args;
mod gait;
pub mod io;
mod optimize;
mod output;
mod report;
mod scan;
mod sweep;
mod table1;

pub use output::failure_json;

use clap::{Parser, Subcommand};

/// A bad argument: printed as one line, exit code 2.
#[derive(Debug)]
pub struct UsageError(pub String);

/// A computation that failed (an infeasible gait, a fit that does not exist): exit code 1.
#[derive(Debug)]
pub struct Failure {
    pub kind: String,
    pub message: String,
    pub t_s: Option<f64>,
}

impl From<pmb_core::gait::GaitError> for Failure {
    fn from(e: pmb_core::gait::GaitError) -> Self {
        Failure {
            kind: e.kind().to_string(),
            message: e.to_string(),
            t_s: e.t_s(),
        }
    }
}

pub enum CliError {
    Usage(UsageError),
    Failure(Failure),
    /// Standard output could not be written (a closed pipe, a full disk): exit code 1.
    Stdout(std::io::Error),
}

impl From<UsageError> for CliError {
    fn from(e: UsageError) -> Self {
        CliError::Usage(e)
    }
}

impl From<Failure> for CliError {
    fn from(e: Failure) -> Self {
        CliError::Failure(e)
    }
}

impl From<pmb_core::gait::GaitError> for CliError {
    fn from(e: pmb_core::gait::GaitError) -> Self {
        CliError::Failure(e.into())
    }
}

#[derive(Parser, Debug)]
#[command(
    name = "pmb",
    version,
    about = "Point-mass biped running gaits from declared stance paths, verified against forward dynamics",
    long_about = None
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Plan, verify and measure one step of a family.
    Gait(gait::GaitArgs),
    /// Reproduce docs/model.md's Table 1 (touch-down 3 / -0.5 m/s, SLIP attack angle).
    Table1(table1::Table1Args),
    /// Run every study of the paper and write report.md, report.html and figures (main job).
    Report(report::ReportArgs),
    /// Sweep a family over attack and velocity angles: sweep.csv, summary.json, maps.
    Sweep(sweep::SweepArgs),
    /// Design parameters minimising the max leg force or the COT at one touch-down.
    Optimize(optimize::OptimizeArgs),
    /// Scan one design parameter; locate the single/double-hump threshold.
    Scan(scan::ScanArgs),
}

/// Runs the parsed command; `json` tells how a failure is reported on stdout.
pub fn run(cli: Cli) -> Result<(), (CliError, bool)> {
    match cli.command {
        Command::Gait(a) => {
            let json = a.json;
            gait::run(a).map_err(|e| (e, json))
        }
        Command::Table1(a) => {
            let json = a.json;
            table1::run(a).map_err(|e| (e, json))
        }
        Command::Report(a) => report::run(a).map_err(|e| (e, false)),
        Command::Sweep(a) => {
            let json = a.json;
            sweep::run(a).map_err(|e| (e, json))
        }
        Command::Optimize(a) => {
            let json = a.json;
            optimize::run(a).map_err(|e| (e, json))
        }
        Command::Scan(a) => {
            let json = a.json;
            scan::run(a).map_err(|e| (e, json))
        }
    }
}
