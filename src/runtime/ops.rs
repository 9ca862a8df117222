//! A run-time family behind a [`FamilyRef`] (its `handle`): the same study helpers as a compiled family's
//! (`step_metrics_of`, `mid_force_accel_of`, `optimize_fitted`, `gait_with`,
//! `run_with_gradient`), with the run-time fit in place of `Family::fit`.

use super::Family;
use crate::studies::StepMetrics;
use crate::studies::family::{FamilyOps, FamilyRef, GaitWithGradient, PathStudies};
use crate::studies::optimize::{
    FreeParam, Objective, OptimizeSettings, OptimizeStudyError, Optimum,
};
use pmb_core::gait::{Direction, Gait, GaitError, GaitOptions, gait_with};
use pmb_core::stance::Workspace;
use pmb_core::{Model, TouchDown};

impl Family {
    /// This family as a handle for the studies and the commands (named [`Family::cli_name`]).
    pub fn handle(&self) -> FamilyRef {
        FamilyRef::new(RuntimeOps(*self))
    }
}

impl From<Family> for FamilyRef {
    fn from(f: Family) -> FamilyRef {
        f.handle()
    }
}

/// The [`FamilyOps`] of a run-time family.
struct RuntimeOps(Family);

impl FamilyOps for RuntimeOps {
    fn name(&self) -> &'static str {
        self.0.cli_name()
    }
    fn label(&self) -> &'static str {
        self.0.decl.label
    }
    fn param_names(&self) -> &'static [&'static str] {
        self.0.param_names()
    }
    fn param_defaults(&self) -> &'static [f64] {
        self.0.param_defaults()
    }
    fn plans_in_3d(&self) -> bool {
        self.0.end() == pmb_core::StanceEnd::MirrorPoint
    }
    fn gait(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<Gait, GaitError> {
        gait_with(
            td,
            model,
            |td, model| self.0.fit(td, model, params),
            opts,
            ws,
        )
    }
    fn gait_gradient(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
        directions: &[Direction],
    ) -> Result<GaitWithGradient, GaitError> {
        let fit = |td: &TouchDown, m: &Model| self.0.fit(td, m, params);
        crate::studies::family::gradient_of(self, fit, td, model, params, opts, ws, directions)
    }
    fn step_metrics(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<StepMetrics, GaitError> {
        let fitted = self.0.fit(td, model, params)?;
        crate::studies::step_metrics_of(&fitted, td, model, opts, ws)
    }
    fn path_studies(&self) -> Option<&dyn PathStudies> {
        Some(self)
    }
}

impl PathStudies for RuntimeOps {
    fn mid_force_accel(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<f64, GaitError> {
        let fitted = self.0.fit(td, model, params)?;
        crate::studies::scan::mid_force_accel_of(&fitted, td, model, opts, ws)
    }
    fn optimize(
        &self,
        td: &TouchDown,
        model: &Model,
        opts: &GaitOptions,
        base: &[f64],
        free: &[FreeParam],
        objective: Objective,
        settings: &OptimizeSettings,
        ws: &mut Workspace,
    ) -> Result<Optimum, OptimizeStudyError> {
        crate::studies::optimize::optimize_fitted(
            self.0.name(),
            self.0.param_names().len(),
            |p| self.0.fit(td, model, p),
            td,
            model,
            opts,
            base,
            free,
            objective,
            settings,
            ws,
        )
    }
}
