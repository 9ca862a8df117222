//! The paper's stance-path families (docs/model.md "The paper's families") and the take-off
//! quintic ("Asymmetric stance"), declared with the macro.
//!
//! One module per family, each holding exactly one `family!` declaration; the formatted
//! expansion of each is kept in `generated/expanded/<module>.rs` by a snapshot test
//! (`UPDATE=1 cargo test --test system codegen::snapshots` refreshes them).

mod circle;
mod free_sextic;
mod quadratic;
mod quartic;
mod sextic;
mod takeoff_quintic;
mod tuned_quartic;

pub use circle::Circle;
pub use free_sextic::FreeSextic;
pub use quadratic::Quadratic;
pub use quartic::Quartic;
pub use sextic::Sextic;
pub use takeoff_quintic::TakeoffQuintic;
pub use tuned_quartic::TunedQuartic;
