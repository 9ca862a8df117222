//! Empty: the package exists for its benchmark target `evaluators` (`evaluators.rs`;
//! `cargo bench -p pmb-bench`).
