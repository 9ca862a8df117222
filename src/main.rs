//! The `pmb` binary: parse, run, map errors to exit codes (see `cli`).

// Printing goes through `cli::io`, which never panics on a closed pipe or a full disk.
#![deny(clippy::print_stdout, clippy::print_stderr)]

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

/// A usage error (exit 2): one line on stderr and, when `--json` was asked for, the error
/// object on stdout with kind `usage` (nothing was computed, so `t_s` is null).
fn usage(message: &str, json: bool) -> ExitCode {
    cli::io::err_line(&format!("error: {message}"));
    if json {
        let f = cli::Failure {
            kind: "usage".into(),
            message: message.to_string(),
            t_s: None,
        };
        let _ = cli::io::out_line(&cli::failure_json(&f));
    }
    ExitCode::from(2)
}

fn main() -> ExitCode {
    // Whether the user asked for JSON, read off the raw arguments (the parse may fail).
    let wants_json = std::env::args_os().any(|a| a == "--json");
    let parsed = match cli::Cli::try_parse() {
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
    match cli::run(parsed) {
        Ok(()) => ExitCode::SUCCESS,
        Err((cli::CliError::Usage(u), json)) => usage(&u.0, json || wants_json),
        Err((cli::CliError::Failure(f), json)) => {
            cli::io::err_line(&f.message);
            if json {
                // Exit 1 either way: a stdout that cannot take the object changes nothing.
                let _ = cli::io::out_line(&cli::failure_json(&f));
            }
            ExitCode::from(1)
        }
        // The reader of a pipe left: stop quietly (stderr may be the same pipe).
        Err((cli::CliError::Stdout(e), _)) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            ExitCode::from(1)
        }
        Err((cli::CliError::Stdout(e), _)) => {
            cli::io::err_line(&format!("error: cannot write to standard output: {e}"));
            ExitCode::from(1)
        }
    }
}
