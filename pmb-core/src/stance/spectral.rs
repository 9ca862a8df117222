//! The stance solved in x (docs/model.md "The stance in x", "Solving it spectrally").
//!
//! Along `y = p(x)`, `u = xd^2 / 2` obeys the linear ODE `u' = a(x) + b(x) u` with
//! `a = g x / D`, `b = 2 x p'' / D`, `D = p - x p'`, on the fixed interval from `x0` to the end
//! of stance. With the integrating factor `B = ∫ b dx`,
//!
//! ```text
//! u(x) = e^{B(x)} (u0 + ∫_{x0}^{x} a e^{-B} dx)
//! ```
//!
//! so a solve is two cumulative integrals on Chebyshev points (no linear system: the
//! integration matrices are well conditioned, and a solve costs `O(n^2)`). The degree climbs
//! [`DEGREES`] from [`first_degree`] until the trailing Chebyshev coefficients of `u` and of the
//! time integrand `1 / xd` fall below the tolerance ([`chop_tolerance`]); the time is their
//! cumulative integral.
//! Everything else is a function of `x` and `u`, located on the interpolant by root finding:
//! the extrema of `F` (roots of the exact `dF/dx`), the sign changes of the power (roots of
//! `x + p p'`), the peak power and friction ratio (bounded maximisation).
//!
//! The planner only claims what it can check: when the path or the dynamics leave the
//! feasible set anywhere on the interval (singular path, over-length leg, the body stops, the
//! leg pulls), the end is not a fixed `x`, or the degree cap is reached unresolved, it returns
//! a [`Fallback`] and the time-domain planner decides (its error, kind and time stand).
//!
//! Files: this one plans (the interval, the degrees, the take-over); `solve.rs` solves at one
//! degree; `local.rs` is what is read at one `x`; `analysis.rs` locates the metrics on the
//! interpolant (with the grid's root finding and maxima, `crate::cheb::roots`); `buffers.rs`
//! holds the points' columns; `gradient.rs` the exact design derivatives.

use super::error::StanceError;
use super::options::{StanceOptions, check_inputs};
use super::series::{Sampling, SeriesRow};
use super::workspace::Workspace;
use crate::cheb::{self, DEGREES, Grid};
use crate::metrics::{StanceMetrics, StancePoint};
use crate::model::{FittedPath, Model, StanceEnd, TouchDown};
use crate::verify::Verification;

mod analysis;
pub(crate) mod buffers;
pub mod gradient;
mod local;
mod solve;

use local::Local;
use solve::solve_level;

pub use super::planned::Fallback;

pub use crate::cheb::chop_tolerance;

/// The degree the adaptive solve starts from: the lowest, 16, for tolerances down to 1e-9,
/// 24 below. A function of the tolerance only, so that a gait's answer never depends on the
/// gaits planned before it. Measured on the paper's 34 x 34 tuned-quartic grid: at rtol
/// 1e-10 the degree-16 interpolant is resolved in 118 of 1156 cells (at 1e-12 in 37), so
/// starting there costs the other 90% a solve that is thrown away; at 1e-8 it resolves 301.
pub fn first_degree(rtol: f64) -> usize {
    if rtol < 1e-9 { DEGREES[1] } else { DEGREES[0] }
}

/// A stance planned in x: the interpolants of `u(x)` and `t(x)` on the chosen grid.
pub struct SpectralStance<'a, F: FittedPath> {
    family: F,
    model: Model,
    td: TouchDown,
    rtol: f64,
    /// The interval `[x0, x1]`.
    x0: f64,
    x1: f64,
    level: usize,
    grid: &'static Grid,
    /// Set by [`plan_spectral`] (the analysis decides feasibility).
    metrics: Option<StanceMetrics>,
    ws: &'a mut Workspace,
}

impl<F: FittedPath> core::fmt::Debug for SpectralStance<'_, F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("SpectralStance")
            .field("family", &self.family)
            .field("interval", &(self.x0, self.x1))
            .field("degree", &self.degree())
            .finish_non_exhaustive()
    }
}

/// The interval's end for a family, or why it has none.
fn interval_end<F: FittedPath>(family: &F, td: &TouchDown) -> Result<f64, Fallback> {
    match family.end() {
        StanceEnd::MirrorPoint => Ok(-td.x0),
        StanceEnd::AtX(x) => Ok(x),
        StanceEnd::ForceZero => Err(Fallback::EndNotFixed),
        // Unresolved (a `Family::stance_end` that did not give the fitted position).
        StanceEnd::AtFittedX => Err(Fallback::InvalidInput),
    }
}

/// Plans the stance along `family`'s path in x, or says why the time-domain planner must.
pub fn plan_spectral<'a, F: FittedPath>(
    family: &F,
    td: &TouchDown,
    model: &Model,
    opts: &StanceOptions,
    ws: &'a mut Workspace,
) -> Result<SpectralStance<'a, F>, Fallback> {
    let first = DEGREES
        .iter()
        .position(|&d| d == first_degree(opts.rtol))
        .unwrap_or(0);
    plan_levels(family, td, model, opts, first..DEGREES.len(), ws)
}

/// [`plan_spectral`] at one degree of [`DEGREES`] only (a convergence check: the adaptive
/// answer against the next degree's).
pub fn plan_spectral_at_degree<'a, F: FittedPath>(
    family: &F,
    td: &TouchDown,
    model: &Model,
    opts: &StanceOptions,
    degree: usize,
    ws: &'a mut Workspace,
) -> Result<SpectralStance<'a, F>, Fallback> {
    let level = DEGREES
        .iter()
        .position(|&d| d == degree)
        .ok_or(Fallback::InvalidInput)?;
    plan_levels(family, td, model, opts, level..level + 1, ws)
}

fn plan_levels<'a, F: FittedPath>(
    family: &F,
    td: &TouchDown,
    model: &Model,
    opts: &StanceOptions,
    levels: core::ops::Range<usize>,
    ws: &'a mut Workspace,
) -> Result<SpectralStance<'a, F>, Fallback> {
    check_inputs(td, model).map_err(|_| Fallback::InvalidInput)?;
    opts.check().map_err(|_| Fallback::InvalidInput)?;
    if !family.coefficients().iter().all(|c| c.is_finite()) {
        return Err(Fallback::InvalidInput);
    }
    let (x0, x1) = (td.x0, interval_end(family, td)?);
    if !(x0 < 0.0 && x1 > 0.0) {
        return Err(Fallback::EndsBeforeMidStance);
    }
    let tol = chop_tolerance(opts.rtol);
    let mut level = levels.start;
    loop {
        match solve_level(family, td, model, x0, x1, level, tol, &mut ws.spectral) {
            Ok(()) => break,
            Err(Fallback::Unresolved) if level + 1 < levels.end => level += 1,
            Err(e) => return Err(e),
        }
    }
    let mut stance = SpectralStance {
        family: *family,
        model: *model,
        td: *td,
        rtol: opts.rtol,
        x0,
        x1,
        level,
        grid: cheb::grid(level),
        metrics: None,
        ws,
    };
    stance.metrics = Some(stance.analyse()?);
    Ok(stance)
}

/// The horizontal speed at the end of the interval, `xd(x1) = sqrt(2 u(x1))`, m/s, from the
/// solve in x alone: none of [`plan_spectral`]'s feasibility analysis beyond `p - x p' > 0`
/// and `u > 0` on the interval. The residual of the shooting for a take-off angle
/// (`crate::takeoff`), which must be defined on both sides of its root: on one side the leg
/// force at take-off is negative, and a planned stance would be refused there.
pub fn end_speed<F: FittedPath>(
    family: &F,
    td: &TouchDown,
    model: &Model,
    opts: &StanceOptions,
    ws: &mut Workspace,
) -> Result<f64, Fallback> {
    check_inputs(td, model).map_err(|_| Fallback::InvalidInput)?;
    opts.check().map_err(|_| Fallback::InvalidInput)?;
    if !family.coefficients().iter().all(|c| c.is_finite()) {
        return Err(Fallback::InvalidInput);
    }
    let (x0, x1) = (td.x0, interval_end(family, td)?);
    if !(x0 < 0.0 && x1 > 0.0) {
        return Err(Fallback::EndsBeforeMidStance);
    }
    let tol = chop_tolerance(opts.rtol);
    let first = DEGREES
        .iter()
        .position(|&d| d == first_degree(opts.rtol))
        .unwrap_or(0);
    for level in first..DEGREES.len() {
        match solve_level(family, td, model, x0, x1, level, tol, &mut ws.spectral) {
            Ok(()) => {
                let last = cheb::grid(level).n;
                return Ok((2.0 * ws.spectral.u[last]).sqrt());
            }
            Err(Fallback::Unresolved) => {}
            Err(e) => return Err(e),
        }
    }
    Err(Fallback::Unresolved)
}

impl<F: FittedPath> super::planned::PlannedStance for SpectralStance<'_, F> {
    type Error = core::convert::Infallible;

    fn stance_time_s(&self) -> f64 {
        SpectralStance::stance_time_s(self)
    }

    fn metrics(&mut self) -> Result<StanceMetrics, Self::Error> {
        Ok(SpectralStance::metrics(self))
    }

    fn point(&self, t: f64) -> StancePoint {
        SpectralStance::point(self, t)
    }

    fn for_each_node(&self, visit: &mut dyn FnMut(StancePoint)) {
        let t = &self.ws.spectral.t;
        for (j, &t) in t.iter().enumerate().take(self.grid().n + 1) {
            visit(self.node(j).point(t));
        }
    }

    fn series(&self, sampling: Sampling) -> Vec<SeriesRow> {
        SpectralStance::series(self, sampling)
    }

    fn verify(&mut self) -> Option<Result<Verification, StanceError>> {
        Some(SpectralStance::verify(self))
    }

    fn ends_at_mirror(&self) -> bool {
        self.family.end() == crate::model::StanceEnd::MirrorPoint
    }

    fn spectral_degree(&self) -> Option<usize> {
        Some(self.degree())
    }

    fn coordinate(&self, p: &StancePoint) -> f64 {
        p.x
    }

    /// The point at `x` from one evaluation of `u(x)` and `t(x)` (no inversion of `t(x)`).
    fn point_at_coordinate(&self, x: f64) -> StancePoint {
        let (lo, hi) = self.interval();
        let (local, t) = self.local_and_time(x.clamp(lo.min(hi), lo.max(hi)));
        local.point(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::handwritten::{HandCircle, HandFreeSextic, HandTunedQuartic};
    use crate::stance::plan_stance;
    use crate::test_support::reference;

    fn compare<F: crate::model::Family>(params: &[f64]) -> (usize, f64) {
        let (td, model) = reference();
        let fam = F::fit(&td, &model, params).unwrap();
        let opts = StanceOptions::default();
        let mut ws = Workspace::new();
        let mut ws2 = Workspace::new();
        let mut time = plan_stance(&fam, &td, &model, &opts, &mut ws).unwrap();
        let mt = time.metrics();
        let sp = plan_spectral(&fam, &td, &model, &opts, &mut ws2).unwrap();
        let ms = sp.metrics();
        let pairs = [
            ("stance_time", mt.stance_time_s, ms.stance_time_s),
            ("start_force", mt.start_force_n, ms.start_force_n),
            ("mid_force", mt.mid_force_n, ms.mid_force_n),
            ("mid_time", mt.mid_time_s, ms.mid_time_s),
            ("end_force", mt.end_force_n, ms.end_force_n),
            ("max_force", mt.max_force_n, ms.max_force_n),
            ("max_force_time", mt.max_force_time_s, ms.max_force_time_s),
            ("work", mt.work_j, ms.work_j),
            ("signed_work", mt.signed_work_j, ms.signed_work_j),
            ("peak_power", mt.peak_power_w, ms.peak_power_w),
            (
                "peak_power_time",
                mt.peak_power_time_s,
                ms.peak_power_time_s,
            ),
            ("friction", mt.max_friction_ratio, ms.max_friction_ratio),
            ("jy", mt.vertical_impulse_ns, ms.vertical_impulse_ns),
            ("jx", mt.horizontal_impulse_ns, ms.horizontal_impulse_ns),
            ("e_mid", mt.energy_mid_j, ms.energy_mid_j),
            ("to_vx", mt.takeoff.vx, ms.takeoff.vx),
            ("to_vy", mt.takeoff.vy, ms.takeoff.vy),
        ];
        let mut worst = 0.0f64;
        for (name, a, b) in pairs {
            let scale = a.abs().max(b.abs()).max(match name {
                "start_force" | "end_force" | "jx" => model.weight(),
                "signed_work" => mt.work_j,
                "max_force_time" | "peak_power_time" => mt.stance_time_s,
                _ => 0.0,
            });
            // Equal maxima (the two humps, or the two ends, of a symmetric gait) may be
            // taken at either of two mirrored times: compare with the nearer one.
            let b = match name {
                "max_force_time" | "peak_power_time"
                    if (mt.stance_time_s - b - a).abs() < (a - b).abs() =>
                {
                    mt.stance_time_s - b
                }
                _ => b,
            };
            let e = if scale == 0.0 {
                0.0
            } else {
                (a - b).abs() / scale
            };
            eprintln!("{name:16} {a:.15e} {b:.15e} {e:.2e}");
            worst = worst.max(e);
        }
        assert_eq!(mt.humps, ms.humps);
        eprintln!("degree {} worst {worst:.2e}", sp.degree());
        (sp.degree(), worst)
    }

    /// The second derivatives that give Newton's method its slopes, against central
    /// differences of the first derivatives along solved stances (the interpolant of `u`;
    /// `u' = x q` is the ODE's, exact to its resolution), to 1e-6 of their scale.
    #[test]
    fn second_derivatives_are_the_slopes_of_the_first() {
        let (td, model) = reference();
        let m = model;
        for a in [-12.24, 5.0] {
            let fam = <HandFreeSextic as crate::model::Family>::fit(&td, &model, &[a]).unwrap();
            let mut ws = Workspace::new();
            let st = plan_spectral(&fam, &td, &model, &StanceOptions::default(), &mut ws).unwrap();
            let (x0, x1) = st.interval();
            let h = 1e-5;
            let dforce = |x: f64| {
                let l = st.local(x);
                l.force_dx_with(&m, l.dq())
            };
            let dpower = |x: f64| {
                let l = st.local(x);
                l.power_dx_with(&m, l.dq(), 1.0 / l.xd)
            };
            let mut worst = [0.0f64; 4]; // errors and scales of F'' and P''
            for k in 1..40 {
                let x = x0 + (x1 - x0) * k as f64 / 40.0;
                let l = st.local(x);
                let dq = l.dq();
                let (f2, p2) = (l.force_d2x(&m, dq), l.power_d2x(&m, dq, 1.0 / l.xd));
                let fd_f = (dforce(x + h) - dforce(x - h)) / (2.0 * h);
                let fd_p = (dpower(x + h) - dpower(x - h)) / (2.0 * h);
                worst[0] = worst[0].max((f2 - fd_f).abs());
                worst[1] = worst[1].max((p2 - fd_p).abs());
                worst[2] = worst[2].max(f2.abs());
                worst[3] = worst[3].max(p2.abs());
            }
            assert!(worst[0] <= 1e-6 * worst[2], "a = {a}: F'' {worst:?}");
            assert!(worst[1] <= 1e-6 * worst[3], "a = {a}: P'' {worst:?}");
        }
    }

    #[test]
    fn agrees_with_the_time_planner() {
        for (d, w) in [
            compare::<HandTunedQuartic>(&[]),
            compare::<HandFreeSextic>(&[-12.24]),
            compare::<HandFreeSextic>(&[5.0]),
            compare::<HandCircle>(&[]),
        ] {
            assert!(w < 1e-9 && d <= 64, "{d} {w}");
        }
    }
}
