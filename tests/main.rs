//! The workspace's whole-system tests, in one binary (docs/design.md "Layout": every extra test
//! binary links nalgebra again on a 2-core machine).

mod cli;
mod codegen;
mod pipeline;
mod properties;
mod studies;
