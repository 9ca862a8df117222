//! The studies (docs/model.md "Other studies the paper makes") against independent references:
//! range parsing, sweep cells against single gaits, the optimiser against brute force, the
//! hump threshold against hump counts, the path fit against neighbouring parameters, and the
//! three commands through the binary.

mod cli;
mod library;
mod range;
mod step_frequency;
