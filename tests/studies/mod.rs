//! The studies (docs/model.md "Other studies the paper makes") against independent references:
//! range parsing, sweep cells against single gaits, the optimiser against brute force, the
//! hump threshold against hump counts, the path fit against neighbouring parameters, many
//! steps and the apex map's multipliers against ballistics and tighter Jacobians, and the
//! three commands through the binary.

mod beyond;
mod cli;
mod design;
mod library;
mod over;
mod range;
mod step_frequency;
mod steps;
mod terrain;
mod transition;
mod viability;
mod wide_bracket;
