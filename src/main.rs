//! The `pmb` binary: the library's command (`pmb::cli::main`).

fn main() -> std::process::ExitCode {
    pmb::cli::main()
}
