//! The `pmb` binary: parse, run, map errors to exit codes (see `cli`).

mod cli;

use clap::Parser;
use clap::error::ErrorKind;
use std::process::ExitCode;

/// Clap's error as one line: its message and tips, without the usage block and the
/// "For more information" footer (README "Errors": every bad argument is one line).
fn one_line(e: &clap::Error) -> String {
    if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        return "a command is required: gait, table1, report, sweep, optimize or scan (see pmb --help)"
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

fn main() -> ExitCode {
    let parsed = match cli::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // --help and --version are not errors; everything else is a usage error (exit 2).
            if !e.use_stderr() {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            eprintln!("error: {}", one_line(&e));
            return ExitCode::from(2);
        }
    };
    match cli::run(parsed) {
        Ok(()) => ExitCode::SUCCESS,
        Err((cli::CliError::Usage(u), _)) => {
            eprintln!("error: {}", u.0);
            ExitCode::from(2)
        }
        Err((cli::CliError::Failure(f), json)) => {
            eprintln!("{}", f.message);
            if json {
                println!("{}", cli::failure_json(&f));
            }
            ExitCode::from(1)
        }
    }
}
