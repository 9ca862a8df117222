//! Why a command stopped, and so its exit code: the error types every command returns.

/// A bad argument: printed as one line, exit code 2.
#[derive(Debug)]
pub struct UsageError(pub String);

/// A computation that failed (an infeasible gait, a fit that does not exist): exit code 1.
#[derive(Debug)]
pub struct Failure {
    /// The machine-readable cause (`GaitError::kind`'s vocabulary, `usage`, `io-error`).
    pub kind: String,
    /// The line printed on stderr.
    pub message: String,
    /// The stance time reached when the gait failed, s, where there is one.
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

/// Why a command stopped, and so its exit code.
pub enum CliError {
    /// A bad argument: exit code 2.
    Usage(UsageError),
    /// A failed computation: exit code 1.
    Failure(Failure),
    /// Standard output could not be written (a closed pipe, a full disk): exit code 1.
    Stdout(std::io::Error),
    /// A `--family-file` that does not declare a family: rustc-style diagnostics, exit code 2.
    Diagnostics(crate::runtime::Diagnostics),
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
