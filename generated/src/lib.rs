//! The paper's stance-path families (docs/model.md "The paper's families"), declared with the macro.
//!
//! One module per family, each holding exactly one `family!` declaration; the formatted
//! expansion of each is kept in `generated/expanded/<module>.rs` by a snapshot test
//! (`UPDATE=1 cargo test --test system codegen::snapshots` refreshes them).

mod circle;
mod free_sextic;
mod quadratic;
mod quartic;
mod sextic;
mod tuned_quartic;

pub use circle::Circle;
pub use free_sextic::FreeSextic;
pub use quadratic::Quadratic;
pub use quartic::Quartic;
pub use sextic::Sextic;
pub use tuned_quartic::TunedQuartic;
