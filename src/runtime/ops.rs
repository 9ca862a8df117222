//! A run-time family behind a [`FamilyRef`]: a [`PathFamily`] whose fit is the run-time
//! fit, so that it runs through the very implementation of the studies a compiled family
//! runs through (`crate::studies::family`'s path ops).

use super::{Family, RuntimeFitted};
use crate::studies::family::{FamilyRef, PathFamily};
use pmb_core::{FitError, Model, StanceEnd, TouchDown};

impl Family {
    /// This family as a handle for the studies and the commands (named [`Family::cli_name`]).
    pub fn handle(&self) -> FamilyRef {
        FamilyRef::path(Declared {
            family: *self,
            name: self.cli_name(),
            declaration: None,
        })
    }

    /// [`Family::handle`] under the name `name`, carrying the fingerprint of its declaration's
    /// text (a sweep part records it and `pmb merge` checks it).
    pub fn handle_declared(&self, name: &'static str, declaration: &'static str) -> FamilyRef {
        FamilyRef::path(Declared {
            family: *self,
            name,
            declaration: Some(declaration),
        })
    }
}

impl From<Family> for FamilyRef {
    fn from(f: Family) -> FamilyRef {
        f.handle()
    }
}

/// A run-time family under the name the commands give it.
struct Declared {
    family: Family,
    name: &'static str,
    declaration: Option<&'static str>,
}

impl PathFamily for Declared {
    type Fitted = RuntimeFitted;
    fn name(&self) -> &'static str {
        self.name
    }
    fn family_name(&self) -> &'static str {
        self.family.name()
    }
    fn label(&self) -> &'static str {
        self.family.decl.label
    }
    fn param_names(&self) -> &'static [&'static str] {
        self.family.param_names()
    }
    fn param_defaults(&self) -> &'static [f64] {
        self.family.param_defaults()
    }
    fn end(&self) -> StanceEnd {
        self.family.end()
    }
    fn fit(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
    ) -> Result<RuntimeFitted, FitError> {
        self.family.fit(td, model, params)
    }
    fn declaration(&self) -> Option<&'static str> {
        self.declaration
    }
}
