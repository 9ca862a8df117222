//! The `pmb` command: a stable interface that scripts rely on (README "Command line").
//! Exit codes: 0 success, 1 infeasible gait or failed computation, 2 bad arguments.

// Printing goes through `io`, which never panics on a closed pipe or a full disk.
#![deny(clippy::print_stdout, clippy::print_stderr)]

mod args;
pub mod embed;
mod error;
mod families;
mod family_file;
mod gait;
pub(crate) mod io;
mod merge;
mod optimize;
mod output;
mod progress;
mod report;
mod robustness;
mod scan;
mod space_steps;
mod stability;
mod steps;
mod sweep;
mod table1;
mod terrain;
mod transition;
mod viability;

pub use error::{CliError, Failure, UsageError};
pub(crate) use output::failure_json;

use clap::error::ErrorKind;
use clap::{Parser, Subcommand};
use std::process::ExitCode;

use crate::catalog::Catalog;

#[derive(Parser, Debug)]
#[command(
    name = "pmb",
    version,
    about = "Point-mass biped running gaits from declared stance paths, verified against forward dynamics",
    long_about = None
)]
/// The parsed command line.
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands (README "Command line").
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
    /// Join the parts of a sweep run as shards (`sweep --shard K/N`) into its outputs.
    Merge(merge::MergeArgs),
    /// Design parameters minimising the max leg force or the COT at one touch-down.
    Optimize(optimize::OptimizeArgs),
    /// Scan one design parameter; locate the single/double-hump threshold.
    Scan(scan::ScanArgs),
    /// List the families this command knows, with their parameters and defaults.
    Families(families::FamiliesArgs),
    /// Many steps from a periodic gait over ground changes and pushes, per policy.
    Steps(steps::StepsArgs),
    /// Floquet multipliers of a policy's apex return map at the periodic gait.
    Stability(stability::StabilityArgs),
    /// The fewest asymmetric steps from the periodic gait at one speed to another's.
    Transition(transition::TransitionArgs),
    /// The largest unseen step up and step down each policy survives (bisection to 1 mm).
    Robustness(robustness::RobustnessArgs),
    /// The Q-map of a policy over apex states and actions, its viable set and measure.
    Viability(viability::ViabilityArgs),
}

impl Command {
    /// Whether the command was asked for JSON (`--json`), which is how a failure is reported
    /// on stdout too; `report` writes files and has no such flag.
    fn json(&self) -> bool {
        match self {
            Command::Gait(a) => a.json,
            Command::Table1(a) => a.json,
            Command::Report(_) => false,
            Command::Sweep(a) => a.json,
            Command::Merge(a) => a.json,
            Command::Optimize(a) => a.json,
            Command::Scan(a) => a.json,
            Command::Families(a) => a.json,
            Command::Steps(a) => a.json,
            Command::Stability(a) => a.json,
            Command::Transition(a) => a.json,
            Command::Robustness(a) => a.json,
            Command::Viability(a) => a.json,
        }
    }
}

/// Runs the parsed command; `json` tells how a failure is reported on stdout.
pub fn run(cli: Cli, catalog: &Catalog) -> Result<(), (CliError, bool)> {
    let json = cli.command.json();
    match cli.command {
        Command::Gait(a) => gait::run(a, catalog),
        Command::Table1(a) => table1::run(a),
        Command::Report(a) => report::run(a),
        Command::Sweep(a) => sweep::run(a, catalog),
        Command::Merge(a) => merge::run(a, catalog),
        Command::Optimize(a) => optimize::run(a, catalog),
        Command::Scan(a) => scan::run(a, catalog),
        Command::Families(a) => families::run(a, catalog),
        Command::Steps(a) if a.three_d => space_steps::run(a, catalog),
        Command::Steps(a) => steps::run(a, catalog),
        Command::Stability(a) => stability::run(a, catalog),
        Command::Transition(a) => transition::run(a),
        Command::Robustness(a) => robustness::run(a, catalog),
        Command::Viability(a) => viability::run(a, catalog),
    }
    .map_err(|e| (e, json))
}

/// Clap's error as one line: its message and tips, without the usage block and the
/// "For more information" footer (README "Errors": every bad argument is one line).
fn one_line(e: &clap::Error) -> String {
    if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        return "a command is required: gait, table1, report, sweep, merge, optimize, scan, families, steps, stability, transition, robustness or viability (see pmb --help)"
            .into();
    }
    let text = e.render().to_string();
    let mut parts: Vec<String> = Vec::new();
    for para in text.split("\n\n") {
        let para = para.trim();
        if para.is_empty() || para.starts_with("Usage:") || para.starts_with("For more information")
        {
            continue;
        }
        let joined = para
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join(" ");
        parts.push(joined);
    }
    let mut line = parts.join("; ");
    if matches!(
        e.kind(),
        ErrorKind::UnknownArgument | ErrorKind::InvalidSubcommand
    ) && !line.contains("tip:")
    {
        line.push_str(" (see --help for what is allowed)");
    }
    line.strip_prefix("error: ").unwrap_or(&line).to_string()
}

/// A usage error (exit 2): one line on stderr and, when `--json` was asked for, the error
/// object on stdout with kind `usage` (nothing was computed, so `t_s` is null).
fn usage(message: &str, json: bool) -> ExitCode {
    io::err_line(&format!("error: {message}"));
    if json {
        let f = Failure {
            kind: "usage".into(),
            message: message.to_string(),
            t_s: None,
        };
        let _ = io::out_line(&failure_json(&f));
    }
    ExitCode::from(2)
}

/// The `pmb` command over the built-in families: parses the process arguments, runs, and
/// maps the outcome to an exit code (0 success, 1 failed computation, 2 bad arguments;
/// README "Command line").
pub fn main() -> ExitCode {
    main_with(Catalog::builtin())
}

/// The `pmb` command over `families`: a user's binary gets `gait`, `sweep`, `optimize`,
/// `scan` (and the paper's `table1` and `report`) for its own `family!` types, with the same
/// arguments, outputs and exit codes as `pmb`.
///
/// ```no_run
/// pmb::family! {
///     /// `y = a x^8 + b x^4 + c`, zero force at touch-down.
///     pub Octic {
///         path: y = a*x^8 + b*x^4 + c,
///         unknowns: a, b, c,
///         fit: position, velocity, acceleration,
///     }
/// }
///
/// fn main() -> std::process::ExitCode {
///     let families = pmb::catalog::Catalog::builtin().with::<Octic>("octic", "a x^8 + b x^4 + c");
///     pmb::cli::main_with(families)
/// }
/// ```
///
/// A family list with a bad or repeated name, or none, is refused with exit code 2.
pub fn main_with(families: Catalog) -> ExitCode {
    // Whether the user asked for JSON, read off the raw arguments (the parse may fail).
    let wants_json = std::env::args_os().any(|a| a == "--json");
    if let Err(problem) = families.check() {
        return usage(&format!("the command's family list: {problem}"), wants_json);
    }
    let parsed = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // --help and --version are not errors; everything else is a usage error (exit 2).
            if !e.use_stderr() {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            return usage(&one_line(&e), wants_json);
        }
    };
    match run(parsed, &families) {
        Ok(()) => ExitCode::SUCCESS,
        Err((CliError::Usage(u), json)) => usage(&u.0, json || wants_json),
        Err((CliError::Diagnostics(d), json)) => {
            // The rendered diagnostics on stderr (each starts `error: `), the usage object
            // with one `FILE:LINE:COL: message` per error on stdout when JSON was asked for.
            io::err_line(&d.to_string());
            if json || wants_json {
                let f = Failure {
                    kind: "usage".into(),
                    message: d.summary(),
                    t_s: None,
                };
                let _ = io::out_line(&failure_json(&f));
            }
            ExitCode::from(2)
        }
        Err((CliError::Failure(f), json)) => {
            io::err_line(&f.message);
            if json {
                // Exit 1 either way: a stdout that cannot take the object changes nothing.
                let _ = io::out_line(&failure_json(&f));
            }
            ExitCode::from(1)
        }
        // The reader of a pipe left: stop quietly (stderr may be the same pipe).
        Err((CliError::Stdout(e), _)) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            ExitCode::from(1)
        }
        Err((CliError::Stdout(e), _)) => {
            io::err_line(&format!("error: cannot write to standard output: {e}"));
            ExitCode::from(1)
        }
    }
}
