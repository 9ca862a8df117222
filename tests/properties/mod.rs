//! Properties on random inputs (proptest, deterministic, bounded case counts, no persistence
//! files) and the library's input boundary (README "Errors"):
//! - `boundary`: every public entry point that takes numbers refuses NaN and infinities with
//!   an error, never a panic or a NaN result;
//! - `physics`: on random feasible touch-downs every paper family verifies to 1e-6 m, SLIP
//!   conserves its total energy, and the PMB's leg work equals its energy change at every
//!   time in stance;
//! - `extremes`: extreme magnitudes end within a budget, finite or with a known kind.

mod boundary;
mod extremes;
mod physics;

use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// A deterministic runner with `cases` cases and no persistence files.
pub fn runner(cases: u32) -> TestRunner {
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
}
