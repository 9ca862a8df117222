//! `--family NAME` or `--family-file FILE` (README "Declare a family at run time"): the family
//! a command runs, from the catalog by name or declared in a file (a run-time family, named
//! in the output by its declared name in the CLI's style, `Octic` -> `octic`).
//!
//! A declared family never takes a built-in family's name silently: one whose name is a
//! built-in's (`pub TunedQuartic { path: y = a*x^2 + b, ... }`) runs as `NAME-declared`
//! (`tuned-quartic-declared`) in every output, with a warning on stderr. It is not refused:
//! the paper's own declarations (`examples/families/`) are the built-ins' twins and run as
//! such. Every declared family carries a fingerprint of its text ([`fingerprint`]), which a
//! sweep part records and `pmb merge` checks.

use std::path::Path;

use super::error::{CliError, UsageError};
use crate::catalog::Catalog;
use crate::studies::family::FamilyRef;

/// What a declared family that shadows a built-in's name is called: `NAME-declared`.
pub const SHADOW_SUFFIX: &str = "-declared";

/// `--family NAME | --family-file FILE`, one of them required: the commands that run a family
/// given by the user (gait, sweep, optimize, scan), flattened into each command's arguments.
#[derive(clap::Args, Clone, Debug, Default, PartialEq)]
pub struct FamilyArgs {
    /// The family by name (`pmb families` lists them and their parameters).
    #[arg(long, value_name = "NAME", required_unless_present = "family_file")]
    pub family: Option<String>,
    /// A family declared in FILE (the text of a `family!` declaration) instead of --family.
    #[arg(long, value_name = "FILE", conflicts_with = "family")]
    pub family_file: Option<std::path::PathBuf>,
}

impl FamilyArgs {
    /// The family these flags name ([`resolve`]).
    pub fn resolve(&self, catalog: &Catalog) -> Result<FamilyRef, CliError> {
        resolve(self.family.as_deref(), self.family_file.as_deref(), catalog)
    }
}

/// `[--family NAME | --family-file FILE]`: the commands whose policy implies a family when
/// none is given (steps, stability, robustness, viability).
#[derive(clap::Args, Clone, Debug, Default, PartialEq)]
pub struct PolicyFamilyArgs {
    /// The family (default: the one the policy implies: tuned-quartic for the symmetric
    /// re-plan, the take-off quintic for deadbeat, slip for slip).
    #[arg(long, value_name = "NAME")]
    pub family: Option<String>,
    /// A family declared in FILE (the text of a `family!` declaration) instead of --family.
    #[arg(long, value_name = "FILE", conflicts_with = "family")]
    pub family_file: Option<std::path::PathBuf>,
}

impl PolicyFamilyArgs {
    /// The family these flags name, `None` when neither is given ([`resolve_optional`]).
    pub fn resolve(&self, catalog: &Catalog) -> Result<Option<FamilyRef>, CliError> {
        resolve_optional(self.family.as_deref(), self.family_file.as_deref(), catalog)
    }

    /// Whether either flag was given.
    pub fn given(&self) -> bool {
        self.family.is_some() || self.family_file.is_some()
    }
}

/// The family of `--family` or `--family-file` (clap makes exactly one of them present).
pub fn resolve(
    name: Option<&str>,
    file: Option<&Path>,
    catalog: &Catalog,
) -> Result<FamilyRef, CliError> {
    match (name, file) {
        (_, Some(path)) => {
            let (family, warning) = from_file(path, catalog)?;
            if let Some(w) = warning {
                super::io::err_line(&w);
            }
            Ok(family)
        }
        (Some(name), None) => Ok(parse_family(name, catalog)?),
        (None, None) => {
            Err(UsageError("give the family: --family NAME or --family-file FILE".into()).into())
        }
    }
}

/// The family of an optional `--family NAME` or `--family-file FILE` (the commands whose
/// policy implies a family: steps, stability, viability, robustness); None when neither is
/// given.
pub fn resolve_optional(
    name: Option<&str>,
    file: Option<&Path>,
    catalog: &Catalog,
) -> Result<Option<FamilyRef>, CliError> {
    if name.is_none() && file.is_none() {
        return Ok(None);
    }
    resolve(name, file, catalog).map(Some)
}

/// The family `path` declares, as the commands run it: named by the one family-name rule
/// ([`crate::catalog::check_family_name`]), renamed `NAME-declared` when `catalog` has a
/// family of its name (the warning says so), and carrying its declaration's fingerprint.
pub fn from_file(path: &Path, catalog: &Catalog) -> Result<(FamilyRef, Option<String>), CliError> {
    let family = crate::runtime::Family::from_file(path).map_err(CliError::Diagnostics)?;
    // The parse read it whole (at most the declaration cap); read again for the fingerprint.
    let text = std::fs::read(path).map_err(|e| {
        UsageError(format!(
            "--family-file {}: cannot read it ({e})",
            path.display()
        ))
    })?;
    declared(
        &family,
        &text,
        catalog,
        &format!("--family-file {}", path.display()),
    )
    .map_err(CliError::from)
}

/// A run-time `family` declared by `text` as every command (and Python's `pmb.Family`) runs it:
/// its name checked by the one family-name rule, renamed `NAME-declared` when `catalog` has a
/// family of that name (the warning, which names `origin`, says so), and carrying the text's
/// fingerprint.
pub fn declared(
    family: &crate::runtime::Family,
    text: &[u8],
    catalog: &Catalog,
    origin: &str,
) -> Result<(FamilyRef, Option<String>), UsageError> {
    let declared = family.cli_name();
    crate::catalog::check_family_name(declared).map_err(|e| {
        UsageError(format!(
            "{origin}: `{}` declares the family {e}",
            family.name()
        ))
    })?;
    let (name, warning) = if catalog.get(declared).is_some() {
        let name: &'static str = Box::leak(format!("{declared}{SHADOW_SUFFIX}").into_boxed_str());
        let warning = format!(
            "warning: {origin}: `{}` is named `{declared}`, like the built-in family; it runs as `{name}` (its outputs say so) and the built-in `{declared}` is unchanged",
            family.name()
        );
        (name, Some(warning))
    } else {
        (declared, None)
    };
    let declaration: &'static str = Box::leak(fingerprint(text).into_boxed_str());
    Ok((family.handle_declared(name, declaration), warning))
}

/// A declaration's fingerprint: `fnv1a64:` and the 64-bit FNV-1a hash of its bytes in hex
/// (stable across runs, builds and machines, unlike std's seeded hashers).
pub fn fingerprint(text: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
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
