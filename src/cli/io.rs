//! The terminal, written without panicking (README "How errors look"): `println!` panics when
//! stdout is a closed pipe or a full disk, `eprintln!` when stderr is.
//!
//! Standard output is written with [`out`], whose failure becomes [`CliError::Stdout`]:
//! `main` ends a broken pipe quietly with exit 1 (the reader left; stderr may be the same
//! pipe) and any other failure with exit 1 and one line on stderr. Standard error is written
//! with [`err_line`], which ignores failures: there is nowhere left to report them.

use std::io::{self, Write};

use serde_json::Value;

use super::CliError;

/// What a command prints, computed before anything is printed: its JSON value (`--json`)
/// or its readable text. [`crate::cli::embed`] takes the value instead of printing it.
pub enum Output {
    /// The command's JSON value, printed on one line.
    Json(Value),
    /// The readable form, printed as it is.
    Text(String),
}

impl Output {
    /// Writes the output to standard output.
    pub fn print(self) -> Result<(), CliError> {
        match self {
            Output::Json(v) => out_line(&v.to_string()),
            Output::Text(s) => out(&s),
        }
    }
}

/// Writes `text` to standard output and flushes it.
pub fn out(text: &str) -> Result<(), CliError> {
    let mut o = io::stdout().lock();
    o.write_all(text.as_bytes())
        .and_then(|()| o.flush())
        .map_err(CliError::Stdout)
}

/// Writes `line` and a newline to standard output and flushes it.
pub fn out_line(line: &str) -> Result<(), CliError> {
    out(&format!("{line}\n"))
}

/// Writes `line` and a newline to standard error; a failure is ignored.
pub fn err_line(line: &str) {
    let mut e = io::stderr().lock();
    let _ = writeln!(e, "{line}").and_then(|()| e.flush());
}
