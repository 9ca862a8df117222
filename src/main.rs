//! The `pmb` binary: parse, run, map errors to exit codes (see `cli`).

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let parsed = match cli::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // --help and --version are not errors; everything else is a usage error (exit 2).
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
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
