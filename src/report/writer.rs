//! What every section of the report writes with: its tolerance, its error and the figure writer
//! (a leaf below the sections and `mod.rs`, which assembles them).

use std::path::{Path, PathBuf};

use super::doc::Doc;
use crate::output::write_atomic;
use pmb_core::gait::GaitError;

/// The paper's integration tolerance for every study of the report.
pub const RTOL: f64 = 1e-10;

/// Why the report could not be written.
#[derive(Debug)]
pub enum ReportError {
    /// A gait of the study failed (which one, and why).
    Gait(&'static str, GaitError),
    /// A figure could not be drawn (its file name, and why).
    Plot(String, crate::plot::PlotError),
    /// A file could not be written.
    Io(PathBuf, std::io::Error),
    /// A study failed (which one, and why).
    Study(&'static str, String),
}

impl std::fmt::Display for ReportError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReportError::Gait(what, e) => write!(f, "report: {what}: {e}"),
            ReportError::Plot(file, e) => write!(f, "report: figure {file}: {e}"),
            ReportError::Io(p, e) => write!(f, "report: cannot write {}: {e}", p.display()),
            ReportError::Study(what, e) => write!(f, "report: {what}: {e}"),
        }
    }
}

impl std::error::Error for ReportError {}

/// Writes the report's figures into its folder and names them in the document.
pub(super) struct Writer<'a> {
    pub(super) dir: &'a Path,
    pub(super) figures: Vec<PathBuf>,
    /// Every file the report may write (`super::FILES`): a figure not listed is a bug.
    pub(super) files: &'a [&'a str],
}

impl Writer<'_> {
    pub(super) fn figure(
        &mut self,
        doc: &mut Doc,
        file: &str,
        caption: &str,
        svg: Result<String, crate::plot::PlotError>,
    ) -> Result<(), ReportError> {
        debug_assert!(
            self.files.contains(&file),
            "{file} is missing from report::FILES"
        );
        let svg = svg.map_err(|e| ReportError::Plot(file.to_string(), e))?;
        let path = self.dir.join(file);
        write_atomic(&path, svg.as_bytes()).map_err(|e| ReportError::Io(path.clone(), e))?;
        self.figures.push(path);
        doc.figure(file, caption);
        Ok(())
    }
}
