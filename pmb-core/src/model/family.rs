//! The trait every stance-path family implements: the macro's output (docs/design.md "The data's
//! way through") and the hand-written references in `crate::handwritten` alike.

use super::body::Model;
use super::fit::FitError;
use super::touchdown::TouchDown;

/// How a stance along the family's path ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StanceEnd {
    /// At the mirror point `x = -x0` (even paths only, docs/model.md "Planning a PMB stance").
    MirrorPoint,
    /// When the leg force falls back to zero.
    ForceZero,
    /// At a given horizontal position, m.
    AtX(f64),
    /// At a horizontal position the fit computes from the touch-down and the parameters
    /// (`end: x = <expression>`, docs/model.md "Asymmetric stance"). Only the compile-time
    /// [`Family::END`] of such a family says this: a fitted instance's
    /// [`Family::stance_end`] (and so [`FittedPath::end`], which the planners read) gives the
    /// position as [`StanceEnd::AtX`]. A planner handed this variant refuses the stance as
    /// invalid input.
    AtFittedX,
}

/// How the coefficients are fitted from the boundary conditions (decided by the macro).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FitKind {
    /// Conditions linear in the unknowns: one fixed-size solve.
    Linear,
    /// Nonlinear conditions: damped Newton with the generated Jacobian.
    Newton,
    /// Nonlinear conditions that can be solved one unknown at a time (each in turn holds
    /// one unknown not yet solved, once): a few closed-form candidate roots, the one nearest
    /// the declared guess that meets every condition and `require:` taken; damped Newton
    /// from the guess when none does (docs/model.md "Boundary conditions that fit a path's
    /// coefficients at touch-down").
    ClosedForm,
}

/// The path `y = p(x)` and its x-derivatives at one `x`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PathDerivs {
    /// `p(x)`, m.
    pub y: f64,
    /// `p'(x)` (dimensionless).
    pub dy: f64,
    /// `p''(x)`, 1/m.
    pub d2y: f64,
    /// `p'''(x)`, 1/m^2.
    pub d3y: f64,
    /// `p''''(x)`, 1/m^3.
    pub d4y: f64,
}

/// The hot path of the stance ODE: horizontal dynamics and leg force at `(x, xd)`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Dynamics {
    /// `p(x)`, m.
    pub y: f64,
    /// `p'(x)`.
    pub dy: f64,
    /// The moment-free denominator `p - x p'`, m; the path is singular where it is 0.
    pub denom: f64,
    /// `xdd = x (g + p'' xd^2) / (p - x p')`, m/s^2.
    pub xdd: f64,
    /// Leg force `F = m r (g + p'' xd^2) / (p - x p')`, N.
    pub force: f64,
    /// `F / r = m (g + p'' xd^2) / (p - x p')`, N/m: the force per metre of leg, so the
    /// stance's power and impulse integrands (`F rd`, `F y / r`, `F x / r`) need no square
    /// root or second division.
    pub force_per_length: f64,
}

/// Dynamics with the partial derivatives the event and metric code needs
/// (`dF/dt = F_x xd + F_xd xdd`, and `d2F/dt2` from the second partials).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DynamicsPartials {
    /// `p(x)`, m.
    pub y: f64,
    /// `p'(x)`.
    pub dy: f64,
    /// `p - x p'`, m.
    pub denom: f64,
    /// `xdd`, m/s^2.
    pub xdd: f64,
    /// `d xdd / dx`, 1/s^2.
    pub xdd_x: f64,
    /// `d xdd / d xd`, 1/s.
    pub xdd_xd: f64,
    /// Leg force `F`, N.
    pub force: f64,
    /// `dF/dx`, N/m.
    pub force_x: f64,
    /// `dF/d xd`, N s/m.
    pub force_xd: f64,
    /// `d2F/dx2`, N/m^2.
    pub force_xx: f64,
    /// `d2F/(dx d xd)`, N s/m^2.
    pub force_xxd: f64,
    /// `d2F/d xd2`, N s^2/m^2.
    pub force_xdxd: f64,
}

impl DynamicsPartials {
    /// `dF/dt` along the motion, N/s.
    pub fn force_rate(&self, xd: f64) -> f64 {
        self.force_x * xd + self.force_xd * self.xdd
    }

    /// `d2F/dt2` along the motion, N/s^2.
    pub fn force_accel(&self, xd: f64) -> f64 {
        let xddd = self.xdd_x * xd + self.xdd_xd * self.xdd;
        self.force_xx * xd * xd
            + 2.0 * self.force_xxd * xd * self.xdd
            + self.force_xdxd * self.xdd * self.xdd
            + self.force_x * self.xdd
            + self.force_xd * xddd
    }
}

/// A fitted stance path as the planners, the metrics and the verification read it: the
/// instance half of [`Family`], without the compile-time constants and the fit, so that a
/// family known only at run time (declared in a file) runs through the same pipeline.
/// Every [`Family`] is one (blanket impl). `Copy`: the planners keep the fitted path by value
/// in their right-hand sides (a run-time family is a reference to its declaration plus
/// fixed-size arrays).
pub trait FittedPath: Copy + core::fmt::Debug + Send + Sync + 'static {
    /// The declared name.
    fn name(&self) -> &'static str;
    /// The unknowns' names, in the order of [`FittedPath::coefficients`].
    fn unknown_names(&self) -> &'static [&'static str];
    /// The design parameters' names, in the order of [`FittedPath::params`].
    fn param_names(&self) -> &'static [&'static str];
    /// How the stance ends.
    fn end(&self) -> StanceEnd;
    /// The fitted unknowns.
    fn coefficients(&self) -> &[f64];
    /// The design parameters of the fit.
    fn params(&self) -> &[f64];
    /// `p` and its first four x-derivatives.
    fn path(&self, x: f64) -> PathDerivs;
    /// `xdd` and the leg force at `(x, xd)`.
    fn dynamics(&self, x: f64, xd: f64, model: &Model) -> Dynamics;
    /// [`FittedPath::dynamics`] with the first and second partials in `x` and `xd`.
    fn dynamics_partials(&self, x: f64, xd: f64, model: &Model) -> DynamicsPartials;
    /// `d/dz` of `p .. p''''` at `x`, `z` the unknowns then the parameters (`out` holds one
    /// entry per unknown and parameter). `false` when the family does not provide them: exact
    /// design gradients (docs/model.md "Exact gradients of a design") are then not available.
    fn path_partials(&self, _x: f64, _out: &mut [PathDerivs]) -> bool {
        false
    }
    /// `d coef / d (params, x0, y0, vx0, vy0)` at the fit, row-major `unknowns x (params + 4)`;
    /// `None` when the family does not provide it.
    fn design_sensitivity(
        &self,
        _td: &TouchDown,
        _model: &Model,
        _out: &mut [f64],
    ) -> Option<Result<(), FitError>> {
        None
    }
}

impl<F: Family> FittedPath for F {
    fn name(&self) -> &'static str {
        F::NAME
    }
    fn unknown_names(&self) -> &'static [&'static str] {
        F::UNKNOWNS
    }
    fn param_names(&self) -> &'static [&'static str] {
        F::PARAMS
    }
    fn end(&self) -> StanceEnd {
        Family::stance_end(self)
    }
    #[inline]
    fn coefficients(&self) -> &[f64] {
        Family::coefficients(self)
    }
    #[inline]
    fn params(&self) -> &[f64] {
        Family::params(self)
    }
    #[inline(always)]
    fn path(&self, x: f64) -> PathDerivs {
        Family::path(self, x)
    }
    #[inline(always)]
    fn dynamics(&self, x: f64, xd: f64, model: &Model) -> Dynamics {
        Family::dynamics(self, x, xd, model)
    }
    #[inline(always)]
    fn dynamics_partials(&self, x: f64, xd: f64, model: &Model) -> DynamicsPartials {
        Family::dynamics_partials(self, x, xd, model)
    }
    fn path_partials(&self, x: f64, out: &mut [PathDerivs]) -> bool {
        Family::path_partials(self, x, out)
    }
    fn design_sensitivity(
        &self,
        td: &TouchDown,
        model: &Model,
        out: &mut [f64],
    ) -> Option<Result<(), FitError>> {
        let (n, np) = (F::UNKNOWNS.len(), F::PARAMS.len());
        let mut by_td = vec![0.0; n * 4];
        if let Err(e) = Family::touchdown_sensitivity(self, td, model, &mut by_td)? {
            return Some(Err(e));
        }
        let mut by_param = vec![0.0; n * np];
        if let Err(e) = Family::coef_sensitivity(self, td, model, &mut by_param) {
            return Some(Err(e));
        }
        let cols = np + 4;
        for i in 0..n {
            out[i * cols..i * cols + np].copy_from_slice(&by_param[i * np..(i + 1) * np]);
            out[i * cols + np..(i + 1) * cols].copy_from_slice(&by_td[i * 4..(i + 1) * 4]);
        }
        Some(Ok(()))
    }
}

/// A family of stance paths with fitted coefficients (unknowns) and free design parameters.
///
/// Slices returned or filled have the lengths of `UNKNOWNS` and `PARAMS`; sensitivities are
/// row-major `UNKNOWNS.len() x PARAMS.len()`.
pub trait Family: Copy + core::fmt::Debug + Send + Sync + 'static {
    /// The declared type name.
    const NAME: &'static str;
    /// The path expression as declared.
    const PATH: &'static str;
    /// The unknowns' names, in declaration order (the order of [`Family::coefficients`]).
    const UNKNOWNS: &'static [&'static str];
    /// The design parameters' names, in declaration order (the order of `fit`'s `params`).
    const PARAMS: &'static [&'static str];
    /// The parameters' declared defaults.
    const PARAM_DEFAULTS: &'static [f64];
    /// Whether `p(-x) = p(x)` (decided symbolically by the macro).
    const EVEN: bool;
    /// How the stance ends (`end:`, or mirror for an even path); [`StanceEnd::AtFittedX`]
    /// when the fit computes the end (then [`Family::stance_end`] gives it).
    const END: StanceEnd;
    /// Whether the fit is a linear solve or Newton's method.
    const FIT_KIND: FitKind;

    /// Fits the unknowns to the boundary conditions at this touch-down.
    fn fit(td: &TouchDown, model: &Model, params: &[f64]) -> Result<Self, FitError>;
    /// The fitted unknowns, in the order of `UNKNOWNS`.
    fn coefficients(&self) -> &[f64];
    /// The design parameters the family was fitted with, in the order of `PARAMS`.
    fn params(&self) -> &[f64];
    /// `p` and its first four x-derivatives.
    fn path(&self, x: f64) -> PathDerivs;
    /// `xdd` and the leg force at `(x, xd)`: the stance ODE's right-hand side.
    fn dynamics(&self, x: f64, xd: f64, model: &Model) -> Dynamics;
    /// [`Family::dynamics`] with the first and second partials in `x` and `xd`.
    fn dynamics_partials(&self, x: f64, xd: f64, model: &Model) -> DynamicsPartials;
    /// `d xdd / d coef_i` and `d F / d coef_i` at `(x, xd)`.
    fn coef_partials(&self, x: f64, xd: f64, model: &Model, d_xdd: &mut [f64], d_force: &mut [f64]);
    /// The boundary-condition residuals at these coefficients (0 at a successful fit).
    fn residuals(&self, td: &TouchDown, model: &Model, out: &mut [f64]);
    /// `d coef / d param = -J^-1 dR/dparam` at the fit, row-major.
    fn coef_sensitivity(
        &self,
        td: &TouchDown,
        model: &Model,
        out: &mut [f64],
    ) -> Result<(), FitError>;

    /// `d/dz` of `p .. p''''` at `x`, `z` the unknowns then the parameters (`out` has
    /// `UNKNOWNS.len() + PARAMS.len()` entries). `false`: not provided (the hand-written
    /// references), so exact design gradients are not available for the family.
    fn path_partials(&self, _x: f64, _out: &mut [PathDerivs]) -> bool {
        false
    }
    /// `d coef / d (x0, y0, vx0, vy0) = -J^-1 dR/d(x0, y0, vx0, vy0)` at the fit, row-major
    /// `UNKNOWNS.len() x 4`; `None`: not provided.
    fn touchdown_sensitivity(
        &self,
        _td: &TouchDown,
        _model: &Model,
        _out: &mut [f64],
    ) -> Option<Result<(), FitError>> {
        None
    }

    /// How this fitted instance's stance ends: [`Family::END`], except for a family whose end
    /// the fit computes ([`StanceEnd::AtFittedX`]), which overrides this to return the fitted
    /// position as [`StanceEnd::AtX`].
    fn stance_end(&self) -> StanceEnd {
        Self::END
    }

    /// The default parameter values as a fit argument.
    fn default_params() -> &'static [f64] {
        Self::PARAM_DEFAULTS
    }
}
