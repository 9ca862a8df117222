//! `--family NAME` or `--family-file FILE` (README "Declare a family at run time"): the family
//! a command runs, from the catalog by name or declared in a file (a run-time family, named
//! in the output by its declared name in the CLI's style, `Octic` -> `octic`).

use std::path::Path;

use super::{CliError, UsageError};
use crate::catalog::Catalog;
use crate::studies::family::FamilyRef;

/// The family of `--family` or `--family-file` (clap makes exactly one of them present).
pub fn resolve(
    name: Option<&str>,
    file: Option<&Path>,
    catalog: &Catalog,
) -> Result<FamilyRef, CliError> {
    match (name, file) {
        (_, Some(path)) => crate::runtime::Family::from_file(path)
            .map(|f| f.handle())
            .map_err(CliError::Diagnostics),
        (Some(name), None) => Ok(parse_family(name, catalog)?),
        (None, None) => {
            Err(UsageError("give the family: --family NAME or --family-file FILE".into()).into())
        }
    }
}

/// The catalog's family of `--family NAME`, or a usage error listing the known names.
pub fn parse_family(name: &str, catalog: &Catalog) -> Result<FamilyRef, UsageError> {
    catalog.get(name).ok_or_else(|| {
        UsageError(format!(
            "--family: unknown family `{name}` (known: {})",
            catalog.names()
        ))
    })
}
