//! The workspace's whole-system tests, in one binary (docs/design.md "Layout": every extra test
//! binary links nalgebra again on a 2-core machine).

mod cli;
mod codegen;
mod design_doc;
mod layers;
mod pipeline;
mod properties;
mod studies;

/// A fresh (removed if present) folder under the system's temporary folder, named after the
/// test module's `area`, the test's `name` and this process, so parallel tests never share one.
pub fn scratch_dir(area: &str, name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("pmb-{area}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}
