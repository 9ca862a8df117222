//! A family as the studies and the `pmb` command hold it: a cloneable handle over what they
//! need of it (a gait, a grid point's numbers, the mid-stance force curvature, an
//! optimisation), so that one list can hold the paper's families, a user's `family!` types
//! and SLIP, each still run through the statically dispatched pipeline of its own type
//! (one virtual call per gait, then none).

use std::fmt;
use std::sync::Arc;

use super::measure::StepMetrics;
use super::optimize::{FreeParam, Objective, OptimizeSettings, OptimizeStudyError, Optimum};
use pmb_core::gait::{
    Direction, Gait, GaitDerivative, GaitError, GaitOptions, NoGradient, Planner, gait_with,
    run_with_gradient, slip_gait_in,
};
use pmb_core::model::FittedPath;
use pmb_core::stance::Workspace;
use pmb_core::steps::Policy;
use pmb_core::{Family, FitError, Model, StanceEnd, TouchDown};

/// What kind of family a handle runs, and so what it can do: the one place that says which
/// planners, policies and studies apply to each kind (a new kind answers here, and every
/// command and study asks here rather than testing for a family by name).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FamilyKind {
    /// A declared path `y = p(x)`: every planner and study.
    Path,
    /// The spring-loaded inverted pendulum: no path (planned in time only, no attack-angle
    /// sweep, no re-plan), run under its own passive policy.
    Slip,
    /// A path whose take-off angle is solved per step for a take-off velocity (the take-off
    /// quintic): `pmb gait` and the deadbeat policy's stances, not the grid studies.
    TakeoffSolved,
}

impl FamilyKind {
    /// Whether the family has a declared path (the spectral planner, the re-plan policies).
    pub fn has_path(self) -> bool {
        self != FamilyKind::Slip
    }

    /// The policy a many-step study runs this family under when none is given (steps,
    /// stability, viability): the symmetric re-plan of a path, the deadbeat policy of the
    /// take-off family, the passive SLIP.
    pub fn default_policy(self) -> Policy {
        match self {
            FamilyKind::Path => Policy::Symmetric,
            FamilyKind::Slip => Policy::Slip,
            FamilyKind::TakeoffSolved => Policy::Deadbeat,
        }
    }

    /// The planner of this kind's stances when `asked` is asked for (`None`: the spectral
    /// default): SLIP's is the time planner, a spectral request refused.
    pub fn planner(self, asked: Option<Planner>) -> Result<Planner, &'static str> {
        match (self, asked) {
            (FamilyKind::Slip, Some(Planner::Spectral)) => Err(
                "--method spectral: SLIP has no declared path to solve in x; its stance is planned in time (give --method time or leave --method out)",
            ),
            (FamilyKind::Slip, _) => Ok(Planner::Time),
            (_, Some(p)) => Ok(p),
            (_, None) => Ok(Planner::Spectral),
        }
    }

    /// Why a family of this kind has no [`PathStudies`] (a path family has them).
    pub fn without_path_studies(self) -> &'static str {
        match self {
            FamilyKind::Path => "family (its path studies are not provided)",
            FamilyKind::Slip => "family (slip has no path to differentiate)",
            FamilyKind::TakeoffSolved => "family (takeoff-quintic is run by `pmb gait` only)",
        }
    }

    /// Why a family of this kind is not optimised, after `family NAME `.
    pub fn not_optimised(self) -> &'static str {
        match self {
            FamilyKind::Path => "does not provide its optimisation",
            FamilyKind::Slip => "has no free parameters to optimise",
            FamilyKind::TakeoffSolved => {
                "has its take-off angle solved, not optimised; run it with `pmb gait`"
            }
        }
    }

    /// The planner that runs this kind's stances under options asking for `planner` (SLIP's
    /// always in time).
    pub fn stance_planner(self, planner: Planner) -> Planner {
        match self {
            FamilyKind::Slip => Planner::Time,
            FamilyKind::Path | FamilyKind::TakeoffSolved => planner,
        }
    }
}

/// A gait and its exact derivatives along the directions asked for, or why there are none.
pub type GaitWithGradient = (Gait, Result<Vec<GaitDerivative>, NoGradient>);

/// [`FamilyOps::gait_gradient`] of a path family fitted by `fit`: a 3D step has no exact
/// gradient (its gait as [`FamilyOps::gait`] plans it), a planar one [`run_with_gradient`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn gradient_of<P: pmb_core::model::FittedPath>(
    ops: &dyn FamilyOps,
    fit: impl FnOnce(&TouchDown, &Model) -> Result<P, pmb_core::FitError>,
    td: &TouchDown,
    model: &Model,
    params: &[f64],
    opts: &GaitOptions,
    ws: &mut Workspace,
    directions: &[Direction],
) -> Result<GaitWithGradient, GaitError> {
    if opts.lateral.is_some() {
        let gait = ops.gait(td, model, params, opts, ws)?;
        return Ok((gait, Err(NoGradient::NotSymmetric)));
    }
    let family = fit(td, model)?;
    run_with_gradient(&family, td, model, opts, ws, directions)
}

/// What a family must do to be swept, optimised, scanned and run from the command line.
/// Implemented for every `family!` type by [`FamilyRef::compiled`]; implement it yourself
/// only for a family that is not a path (SLIP is the one such family here).
pub trait FamilyOps: Send + Sync {
    /// The name as typed after `--family`.
    fn name(&self) -> &'static str;
    /// A short description of the path (the README's and the report's label).
    fn label(&self) -> &'static str;
    /// The free design parameters' names, in the order of a parameter vector.
    fn param_names(&self) -> &'static [&'static str];
    /// The parameters' defaults, in the same order.
    fn param_defaults(&self) -> &'static [f64];
    /// What kind of family this is ([`FamilyKind`]: a path, unless it says otherwise).
    fn kind(&self) -> FamilyKind {
        FamilyKind::Path
    }
    /// Whether this family plans in 3D (docs/model.md "The stance in 3D"): a path whose stance
    /// ends at the mirror point, read as `p(rho)`. SLIP and the take-off quintic do not.
    fn plans_in_3d(&self) -> bool {
        false
    }
    /// Refuses, before any fit, a touch-down at which the path cannot exist.
    fn precheck(&self, _td: &TouchDown) -> Result<(), GaitError> {
        Ok(())
    }
    /// For a family declared at run time, a fingerprint of its declaration's text (a sweep
    /// part records it and `pmb merge` checks it); `None` for a compiled family.
    fn declaration(&self) -> Option<&'static str> {
        None
    }
    /// One measured step (verified when `opts.verify`).
    fn gait(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<Gait, GaitError>;
    /// [`Self::gait`] with the exact derivatives of its metrics along `directions`
    /// (docs/model.md "Exact gradients of a design"), or why there are none; the default
    /// has none (SLIP, the take-off quintic).
    fn gait_gradient(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
        _directions: &[Direction],
    ) -> Result<GaitWithGradient, GaitError> {
        Ok((
            self.gait(td, model, params, opts, ws)?,
            Err(NoGradient::NotProvided),
        ))
    }
    /// The numbers a grid point keeps; a family that can skip building the [`Gait`] report
    /// overrides this (the default reads them off [`Self::gait`]).
    fn step_metrics(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<StepMetrics, GaitError> {
        self.gait(td, model, params, opts, ws)
            .map(|g| StepMetrics::of_gait(&g))
    }
    /// What this family's declared path can do beyond its gaits ([`PathStudies`]); `None`
    /// where there is no path to differentiate or optimise (SLIP, the take-off quintic), and
    /// the commands say so from its [`FamilyKind`].
    fn path_studies(&self) -> Option<&dyn PathStudies> {
        None
    }
}

/// The studies of a family with a declared path, beyond its gaits: the curvature of the
/// mid-stance force (`pmb scan`) and the optimum of its free parameters (`pmb optimize`).
pub trait PathStudies {
    /// `d2F/dt2` at mid-stance, N/s^2 (the single/double-hump indicator of `scan`).
    fn mid_force_accel(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<f64, GaitError>;
    /// Minimises `objective` over the `free` parameters, the others as in `base`.
    #[allow(clippy::too_many_arguments)]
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
    ) -> Result<Optimum, OptimizeStudyError>;
}

/// A family handle: cheap to clone, equal when the names are.
#[derive(Clone)]
pub struct FamilyRef(Arc<dyn FamilyOps>);

impl FamilyRef {
    /// Wraps any implementation of [`FamilyOps`].
    pub fn new(ops: impl FamilyOps + 'static) -> FamilyRef {
        FamilyRef(Arc::new(ops))
    }

    /// A family with a declared path ([`PathFamily`]: a compiled or a run-time one).
    pub fn path(family: impl PathFamily) -> FamilyRef {
        FamilyRef::new(PathOps(family))
    }

    /// A `family!` type under the name `name` (typed after `--family`) with a short label.
    pub fn compiled<F: Family>(name: &'static str, label: &'static str) -> FamilyRef {
        FamilyRef::path(Compiled::<F> {
            name,
            label,
            precheck: |_| Ok(()),
            family: std::marker::PhantomData,
        })
    }

    /// [`FamilyRef::compiled`] with a check run before every fit (a touch-down at which
    /// the path cannot exist gets a clear error instead of a failed fit).
    pub fn compiled_with_precheck<F: Family>(
        name: &'static str,
        label: &'static str,
        precheck: fn(&TouchDown) -> Result<(), GaitError>,
    ) -> FamilyRef {
        FamilyRef::path(Compiled::<F> {
            name,
            label,
            precheck,
            family: std::marker::PhantomData,
        })
    }

    /// The name as typed after `--family`.
    pub fn as_str(&self) -> &'static str {
        self.0.name()
    }

    /// A short description of the path.
    pub fn label(&self) -> &'static str {
        self.0.label()
    }

    /// The free design parameters' names and defaults.
    pub fn params(&self) -> (&'static [&'static str], &'static [f64]) {
        (self.0.param_names(), self.0.param_defaults())
    }

    /// The fingerprint of a run-time declaration ([`FamilyOps::declaration`]).
    pub fn declaration(&self) -> Option<&'static str> {
        self.0.declaration()
    }

    /// What kind of family this is, and so what it can do ([`FamilyKind`]).
    pub fn kind(&self) -> FamilyKind {
        self.0.kind()
    }

    /// [`FamilyOps::plans_in_3d`].
    pub fn plans_in_3d(&self) -> bool {
        self.0.plans_in_3d()
    }

    /// [`FamilyOps::path_studies`].
    pub fn path_studies(&self) -> Option<&dyn PathStudies> {
        self.0.path_studies()
    }

    /// Refuses a touch-down at which the path cannot exist.
    pub fn precheck(&self, td: &TouchDown) -> Result<(), GaitError> {
        self.0.precheck(td)
    }

    /// One measured, verified step (docs/model.md throughout), named after this handle.
    pub fn gait(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<Gait, GaitError> {
        self.0.precheck(td)?;
        let mut gait = self.0.gait(td, model, params, opts, ws)?;
        gait.family = self.as_str().to_string();
        Ok(gait)
    }

    /// [`Self::gait`] with the exact derivatives of its metrics along `directions`, or why
    /// there are none (docs/model.md "Exact gradients of a design").
    pub fn gait_gradient(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
        directions: &[Direction],
    ) -> Result<GaitWithGradient, GaitError> {
        self.0.precheck(td)?;
        let (mut gait, d) = self
            .0
            .gait_gradient(td, model, params, opts, ws, directions)?;
        gait.family = self.as_str().to_string();
        Ok((gait, d))
    }

    /// A grid point's numbers (no report built, no allocation once `ws` has grown).
    pub fn step_metrics(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<StepMetrics, GaitError> {
        self.0.precheck(td)?;
        self.0.step_metrics(td, model, params, opts, ws)
    }

    /// `d2F/dt2` at mid-stance, N/s^2.
    pub fn mid_force_accel(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<f64, GaitError> {
        self.0.precheck(td)?;
        match self.0.path_studies() {
            Some(path) => path.mid_force_accel(td, model, params, opts, ws),
            None => Err(GaitError::Stance(
                pmb_core::stance::StanceError::InvalidInput {
                    what: self.kind().without_path_studies(),
                    value: 0.0,
                },
            )),
        }
    }

    /// The optimum of `objective` over the `free` parameters; its gait named after this handle.
    #[allow(clippy::too_many_arguments)]
    pub fn optimize(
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
        self.0.precheck(td).map_err(OptimizeStudyError::Gait)?;
        let Some(path) = self.0.path_studies() else {
            return Err(OptimizeStudyError::Setup(format!(
                "family {self} {}",
                self.kind().not_optimised()
            )));
        };
        let mut optimum = path.optimize(td, model, opts, base, free, objective, settings, ws)?;
        optimum.gait.family = self.as_str().to_string();
        Ok(optimum)
    }
}

impl PartialEq for FamilyRef {
    fn eq(&self, other: &Self) -> bool {
        self.as_str() == other.as_str()
    }
}

impl fmt::Debug for FamilyRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "FamilyRef({})", self.as_str())
    }
}

impl fmt::Display for FamilyRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What a family with a declared path gives its handle: its names and its fit (a `family!`
/// type's `Family::fit`, or a run-time family's). [`FamilyRef::path`] wraps one, and one
/// implementation of [`FamilyOps`] and [`PathStudies`] serves every path family, compiled
/// or declared at run time.
pub trait PathFamily: Send + Sync + 'static {
    /// The fitted path every planner takes.
    type Fitted: FittedPath;
    /// The name as typed after `--family`.
    fn name(&self) -> &'static str;
    /// The family's own name (`Family::NAME`, or the declared one), which the optimiser's
    /// messages give.
    fn family_name(&self) -> &'static str;
    /// A short description of the path.
    fn label(&self) -> &'static str;
    /// The free design parameters' names, in the order of a parameter vector.
    fn param_names(&self) -> &'static [&'static str];
    /// The parameters' defaults, in the same order.
    fn param_defaults(&self) -> &'static [f64];
    /// How its stance ends (a stance that ends at the mirror point plans in 3D too).
    fn end(&self) -> StanceEnd;
    /// The path fitted at a touch-down with these parameters.
    fn fit(&self, td: &TouchDown, model: &Model, params: &[f64]) -> Result<Self::Fitted, FitError>;
    /// Refuses, before any fit, a touch-down at which the path cannot exist.
    fn precheck(&self, _td: &TouchDown) -> Result<(), GaitError> {
        Ok(())
    }
    /// [`FamilyOps::declaration`].
    fn declaration(&self) -> Option<&'static str> {
        None
    }
}

/// A path family behind a handle ([`FamilyRef::path`]).
struct PathOps<P>(P);

impl<P: PathFamily> FamilyOps for PathOps<P> {
    fn name(&self) -> &'static str {
        self.0.name()
    }
    fn label(&self) -> &'static str {
        self.0.label()
    }
    fn param_names(&self) -> &'static [&'static str] {
        self.0.param_names()
    }
    fn param_defaults(&self) -> &'static [f64] {
        self.0.param_defaults()
    }
    fn precheck(&self, td: &TouchDown) -> Result<(), GaitError> {
        self.0.precheck(td)
    }
    fn declaration(&self) -> Option<&'static str> {
        self.0.declaration()
    }
    fn plans_in_3d(&self) -> bool {
        self.0.end() == StanceEnd::MirrorPoint
    }
    fn gait(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<Gait, GaitError> {
        gait_with(td, model, |td, m| self.0.fit(td, m, params), opts, ws)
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
        gradient_of(self, fit, td, model, params, opts, ws, directions)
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
        super::measure::step_metrics_of(&fitted, td, model, opts, ws)
    }
    fn path_studies(&self) -> Option<&dyn PathStudies> {
        Some(self)
    }
}

impl<P: PathFamily> PathStudies for PathOps<P> {
    fn mid_force_accel(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<f64, GaitError> {
        let fitted = self.0.fit(td, model, params)?;
        super::measure::mid_force_accel_of(&fitted, td, model, opts, ws)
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
        super::optimize::optimize_fitted(
            self.0.family_name(),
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

/// A `family!` type as a [`PathFamily`].
struct Compiled<F> {
    name: &'static str,
    label: &'static str,
    precheck: fn(&TouchDown) -> Result<(), GaitError>,
    family: std::marker::PhantomData<fn() -> F>,
}

impl<F: Family> PathFamily for Compiled<F> {
    type Fitted = F;
    fn name(&self) -> &'static str {
        self.name
    }
    fn family_name(&self) -> &'static str {
        F::NAME
    }
    fn label(&self) -> &'static str {
        self.label
    }
    fn param_names(&self) -> &'static [&'static str] {
        F::PARAMS
    }
    fn param_defaults(&self) -> &'static [f64] {
        F::PARAM_DEFAULTS
    }
    fn end(&self) -> StanceEnd {
        F::END
    }
    fn fit(&self, td: &TouchDown, model: &Model, params: &[f64]) -> Result<F, FitError> {
        F::fit(td, model, params)
    }
    fn precheck(&self, td: &TouchDown) -> Result<(), GaitError> {
        (self.precheck)(td)
    }
}

/// The force-actuated SLIP (docs/model.md "SLIP"): its own stance, no path, no parameters.
pub struct Slip;

impl FamilyOps for Slip {
    fn name(&self) -> &'static str {
        "slip"
    }
    fn label(&self) -> &'static str {
        "force-actuated SLIP"
    }
    fn param_names(&self) -> &'static [&'static str] {
        &[]
    }
    fn param_defaults(&self) -> &'static [f64] {
        &[]
    }
    fn kind(&self) -> FamilyKind {
        FamilyKind::Slip
    }
    fn gait(
        &self,
        td: &TouchDown,
        model: &Model,
        _params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<Gait, GaitError> {
        slip_gait_in(td, model, opts, ws)
    }
}

/// The take-off quintic (docs/model.md "Asymmetric stance") with its take-off angle solved
/// (`pmb_core::takeoff`): the parameters are the target take-off velocity `vx1`, `vy1` (m/s);
/// the gait's own `params` hold the solved `theta1` (rad) with them.
pub struct TakeoffQuinticOps;

impl TakeoffQuinticOps {
    /// The handle's parameters.
    pub const PARAMS: [&'static str; 2] = ["vx1", "vy1"];
    /// Their defaults, m/s (the mirror image of the reference touch-down; `pmb gait` uses the
    /// mirror image of the given touch-down instead).
    pub const DEFAULTS: [f64; 2] = [3.0, 0.5];

    fn solve(
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<Gait, GaitError> {
        let target = pmb_core::takeoff::TakeoffTarget {
            vx_mps: params[0],
            vy_mps: params[1],
        };
        pmb_core::takeoff::takeoff_gait::<pmb_generated::TakeoffQuintic>(
            td, model, target, opts, ws,
        )
    }
}

impl FamilyOps for TakeoffQuinticOps {
    fn name(&self) -> &'static str {
        "takeoff-quintic"
    }
    fn label(&self) -> &'static str {
        "take-off quintic (theta1 solved for the take-off speed)"
    }
    fn param_names(&self) -> &'static [&'static str] {
        &Self::PARAMS
    }
    fn param_defaults(&self) -> &'static [f64] {
        &Self::DEFAULTS
    }
    fn kind(&self) -> FamilyKind {
        FamilyKind::TakeoffSolved
    }
    fn gait(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<Gait, GaitError> {
        Self::solve(td, model, params, opts, ws)
    }
}
