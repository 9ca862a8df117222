//! The terminal, written without panicking (README "How errors look"): `println!` panics when
//! stdout is a closed pipe or a full disk, `eprintln!` when stderr is.
//!
//! Standard output is written with [`out`], whose failure becomes [`CliError::Stdout`]:
//! `main` ends a broken pipe quietly with exit 1 (the reader left; stderr may be the same
//! pipe) and any other failure with exit 1 and one line on stderr. Standard error is written
//! with [`err_line`], which ignores failures: there is nowhere left to report them.
//!
//! A standard output that was closed when the process started (`pmb gait ... >&-`) is a
//! failure too: Rust's runtime reopens a closed descriptor 0-2 on `/dev/null` before `main`,
//! so every write would succeed and nothing would be delivered. A constructor that runs
//! before the runtime ([`STDOUT_CLOSED_AT_START`], Linux: `/proc/self/fd/1` is absent) notes
//! it, and [`out`] then fails with `EBADF` (exit 1, one line on stderr).

use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};

use serde_json::Value;

use super::error::CliError;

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

/// Whether descriptor 1 was closed when the process started (set before `main`).
static STDOUT_CLOSED_AT_START: AtomicBool = AtomicBool::new(false);

/// Runs before Rust's runtime reopens closed standard descriptors (an `.init_array` entry,
/// called by the C library before `main`): notes a closed descriptor 1. Where `/proc` is
/// not mounted nothing is noted.
#[cfg(target_os = "linux")]
extern "C" fn note_closed_stdout() {
    let fds = std::path::Path::new("/proc/self/fd");
    if fds.is_dir() && std::fs::symlink_metadata(fds.join("1")).is_err() {
        STDOUT_CLOSED_AT_START.store(true, Ordering::Relaxed);
    }
}

#[cfg(target_os = "linux")]
#[used]
#[unsafe(link_section = ".init_array")]
static NOTE_CLOSED_STDOUT: extern "C" fn() = note_closed_stdout;

/// Writes `text` to standard output and flushes it.
pub fn out(text: &str) -> Result<(), CliError> {
    if STDOUT_CLOSED_AT_START.load(Ordering::Relaxed) {
        return Err(CliError::Stdout(io::Error::other(
            "standard output is closed (nothing can be delivered)",
        )));
    }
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
