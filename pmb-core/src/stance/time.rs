//! Planning a PMB stance along a family's path: the horizontal dynamics `xdd(x, xd)` with the
//! work and impulse integrals as quadrature states, and the stance events (docs/model.md "Planning
//! a PMB stance along a path", "Flight, step and cost of transport", "Events and metrics: the
//! traps").
//!
//! State `[x, xd, W, Ws, Jy, Jx]`: `W = ∫|F rd| dt` (the positive work of the leg, a
//! quadrature state left out of the step-size control: `RungeKutta::set_error_mask`), `Ws = ∫F rd dt` (signed work), `Jy = ∫F y/r dt` and `Jx = ∫F x/r dt` (the leg's
//! impulse, for the closed-form momentum checks).
//!
//! Events, evaluated together (index order decides ties, so the end of stance is first):
//! 0. end of stance: the mirror point `x = -x0`, or the family's `END` (force back to zero,
//!    or a given `x`);
//! 1. `xd` falls to 0: the body stops (before mid-stance) or falls back;
//! 2. `p - x p'` reaches 0: the path is singular;
//! 3. `F` falls below `-max(1e-9, 10 rtol) m g`: the foot would lift (a naive `F < 0` flags
//!    feasible gaits whose force starts or ends at 0 to rounding, or, at loose tolerances, to
//!    the integration error);
//! 4. `r` exceeds `r0 (1 + 1e-9)`: the leg is over-length (`r = r0` exactly at both ends);
//! 5. `x` rises through 0: mid-stance (not terminal).
//!
//! Roots at `t = 0` (where `F = 0` and `r = r0` for the acceleration-fitted families) are
//! ignored by the integrator.

use super::error::{StanceError, integration_failed};
use super::options::{
    OVER_LENGTH_TOLERANCE, StanceOptions, check_finite, check_inputs, check_path_defined,
    force_threshold_at, solve_to_end,
};
use super::planned::PlannedStance;
use super::series::{Sampling, SeriesRow, series_times};
use super::state::*;
use super::workspace::Workspace;
use crate::flight::TakeOff;
use crate::integrate::{DenseOutput, Direction, EventSpec, IntegrateError, Stats};
use crate::metrics::StancePoint;
use crate::model::{Model, StanceEnd, TouchDown};
use crate::verify::{Planned, Verification, replay};

/// A planned stance: the family, the touch-down and the dense output in the workspace.
pub struct Stance<'a, F: crate::model::FittedPath> {
    pub(crate) family: F,
    pub(crate) model: Model,
    pub(crate) td: TouchDown,
    pub(crate) rtol: f64,
    pub(crate) t_end: f64,
    pub(crate) end: State,
    pub(crate) t_mid: f64,
    pub(crate) mid: State,
    pub(crate) ws: &'a mut Workspace,
}

impl<F: crate::model::FittedPath> core::fmt::Debug for Stance<'_, F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Stance")
            .field("family", &self.family)
            .field("td", &self.td)
            .field("rtol", &self.rtol)
            .field("t_end", &self.t_end)
            .field("t_mid", &self.t_mid)
            .field("steps", &self.ws.stance.dense().steps.len())
            .finish_non_exhaustive()
    }
}

/// Integrates the stance along `family`'s path from the touch-down to its end.
pub fn plan_stance<'a, F: crate::model::FittedPath>(
    family: &F,
    td: &TouchDown,
    model: &Model,
    opts: &StanceOptions,
    ws: &'a mut Workspace,
) -> Result<Stance<'a, F>, StanceError> {
    check_inputs(td, model)?;
    opts.check()?;
    for &c in family.coefficients() {
        check_finite("coefficient", c)?;
    }
    let fam = *family;
    let end_kind = fam.end();
    check_path_defined(&fam, td.x0, end_kind)?;
    let m = *model;
    let x0 = td.x0;
    let r_max = m.leg_length * (1.0 + OVER_LENGTH_TOLERANCE);
    let f_min = -force_threshold_at(opts.rtol, &m, td);

    // Checks at t = 0, where the event functions may sit exactly on their roots.
    let d0 = fam.dynamics_partials(x0, td.vx0, &m);
    if d0.denom.is_finite() && d0.denom > 0.0 && !d0.force.is_finite() {
        // The path is regular; the numbers overflow (a huge speed, mass or gravity).
        return Err(StanceError::IntegrationFailed {
            t_s: 0.0,
            source: IntegrateError::NonFinite { t: 0.0 },
        });
    }
    if !(d0.denom.is_finite() && d0.force.is_finite()) || d0.denom <= 0.0 {
        return Err(StanceError::SingularPath { t_s: 0.0, x_m: x0 });
    }
    if d0.force < f_min {
        return Err(StanceError::LegForceNegative {
            t_s: 0.0,
            force_n: d0.force,
        });
    }
    let r_start = x0.hypot(d0.y);
    if r_start > r_max {
        return Err(StanceError::LegOverLength {
            t_s: 0.0,
            length_m: r_start,
            r0_m: m.leg_length,
        });
    }
    if end_kind == StanceEnd::ForceZero && d0.force <= -f_min && d0.force_rate(td.vx0) < 0.0 {
        // Starting at F = 0 and falling: negative at once (the end event would fire at t = 0+).
        return Err(StanceError::LegForceNegative {
            t_s: 0.0,
            force_n: d0.force,
        });
    }

    let rhs = move |_t: f64, s: &State| -> State {
        let (x, xd) = (s[IX], s[IXD]);
        let d = fam.dynamics(x, xd, &m);
        // F rd = (F / r) (x xd + y yd): no square root in the right-hand side.
        let fr = d.force_per_length;
        let power = fr * (x * xd + d.y * d.dy * xd);
        State::from([xd, d.xdd, power.abs(), power, fr * d.y, fr * x, x])
    };
    // The end position, or `None` when the force's return to zero ends the stance.
    let end_at = match end_kind {
        StanceEnd::MirrorPoint => Some(-x0),
        StanceEnd::AtX(xe) => Some(xe),
        StanceEnd::ForceZero => None,
        StanceEnd::AtFittedX => {
            return Err(StanceError::InvalidInput {
                what: "stance end (AtFittedX: the fitted family's stance_end must give the position)",
                value: f64::NAN,
            });
        }
    };
    if let Some(xe) = end_at {
        check_finite("stance end x", xe)?;
    }
    let end_spec = match end_at {
        None => Direction::Falling,
        Some(_) => Direction::Rising,
    };
    let events = move |_t: f64, s: &State| -> [f64; 6] {
        let (x, xd) = (s[IX], s[IXD]);
        let d = fam.dynamics(x, xd, &m);
        // `x - (-x0)` is `x + x0` exactly.
        let end = match end_at {
            Some(xe) => x - xe,
            None => d.force,
        };
        let r = (x * x + d.y * d.y).sqrt();
        // In the order of the EV_* indices.
        [end, xd, d.denom, d.force - f_min, r - r_max, x]
    };
    let terminal = |direction| EventSpec {
        direction,
        terminal: true,
    };
    let specs = [
        terminal(end_spec),
        terminal(Direction::Falling),
        terminal(Direction::Either),
        terminal(Direction::Falling),
        terminal(Direction::Rising),
        EventSpec {
            direction: Direction::Rising,
            terminal: false,
        },
    ];
    let y0 = State::from([x0, td.vx0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    // `|F rd|` has a kink at every sign change of the power: `W` is a quadrature state
    // outside the error control (the reported work is the signed work split at the located
    // sign changes, metrics.rs), so the kink costs no rejected steps.
    let mut mask = [true; STATE];
    mask[IW] = false;
    // `∫x dt` is a smooth quadrature riding on the steps of the others; left out of the error
    // norm, it leaves every step (and so every other number) as it was without it.
    mask[IXT] = false;
    let hit = solve_to_end(&mut ws.stance, opts, mask, rhs, y0, events, &specs)?;
    let (t, x) = (hit.t, hit.y[IX]);
    match hit.index {
        EV_END => {}
        EV_STOPS => {
            return Err(StanceError::StopsBeforeMidStance {
                t_s: t,
                x_m: x,
                past_mid: x > 0.0,
            });
        }
        EV_SINGULAR => return Err(StanceError::SingularPath { t_s: t, x_m: x }),
        EV_FORCE_NEGATIVE => {
            return Err(StanceError::LegForceNegative {
                t_s: t,
                force_n: fam.dynamics(x, hit.y[IXD], &m).force,
            });
        }
        _ => {
            debug_assert_eq!(hit.index, EV_OVER_LENGTH);
            let y = fam.path(x).y;
            return Err(StanceError::LegOverLength {
                t_s: t,
                length_m: x.hypot(y),
                r0_m: m.leg_length,
            });
        }
    }
    let Some(mid) = ws
        .stance
        .events()
        .iter()
        .find(|h| h.index == EV_MID_STANCE)
        .copied()
    else {
        return Err(StanceError::EndsBeforeMidStance { t_s: t, x_m: x });
    };
    Ok(Stance {
        family: fam,
        model: m,
        td: *td,
        rtol: opts.rtol,
        t_end: t,
        end: hit.y,
        t_mid: mid.t,
        mid: mid.y,
        ws,
    })
}

impl<F: crate::model::FittedPath> Stance<'_, F> {
    pub fn family(&self) -> &F {
        &self.family
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn touchdown(&self) -> &TouchDown {
        &self.td
    }

    pub fn rtol(&self) -> f64 {
        self.rtol
    }

    /// Stance time `T`, s.
    pub fn stance_time_s(&self) -> f64 {
        self.t_end
    }

    /// The time of mid-stance (`x = 0`), s.
    pub fn mid_time_s(&self) -> f64 {
        self.t_mid
    }

    /// The dense output of `[x, xd, W, Ws, Jy, Jx]` over `[0, T]`.
    pub fn dense(&self) -> DenseOutput<'_, STATE> {
        self.ws.stance.dense()
    }

    /// The integrator's work counters.
    pub fn stats(&self) -> Stats {
        self.ws.stance.stats()
    }

    /// The full state at the end of stance (the located event).
    pub fn end_state(&self) -> State {
        self.end
    }

    /// The full state at mid-stance (the located event).
    pub fn mid_state(&self) -> State {
        self.mid
    }

    /// The COM and leg force from a stance state.
    pub fn point_from_state(&self, t: f64, s: &State) -> StancePoint {
        let (x, xd) = (s[IX], s[IXD]);
        let d = self.family.dynamics(x, xd, &self.model);
        StancePoint::new(t, x, d.y, xd, d.dy * xd, d.force)
    }

    /// The COM and leg force at time `t` (clamped to `[0, T]`).
    pub fn point(&self, t: f64) -> StancePoint {
        let t = t.clamp(0.0, self.t_end);
        self.point_from_state(t, &self.dense().eval(t))
    }

    /// The take-off state (at the located end of stance).
    pub fn takeoff(&self) -> TakeOff {
        let p = self.point_from_state(self.t_end, &self.end);
        TakeOff {
            t: self.t_end,
            x: p.x,
            y: p.y,
            vx: p.xd,
            vy: p.yd,
        }
    }

    /// Rows `t, x, y, xd, yd, F, Fx, Fy, power` at the integrator's steps or a given spacing.
    pub fn series(&self, sampling: Sampling) -> Vec<SeriesRow> {
        let dense = self.dense();
        let mut rows = Vec::with_capacity(dense.steps.len() + 1);
        series_times(&dense, sampling, |t| {
            rows.push(self.point_from_state(t, &dense.eval(t)).into())
        });
        rows
    }

    /// Replays the planned force through the polar forward dynamics (same tolerance as the
    /// stance) and measures how far the simulated COM strays from the planned path
    /// (`crate::verify`, docs/model.md "Verification").
    pub fn verify(&mut self) -> Result<Verification, StanceError> {
        let (fam, m, t_end) = (self.family, self.model, self.t_end);
        let Workspace {
            stance, forward, ..
        } = &mut *self.ws;
        let plan = stance.dense();
        let planned = |t: f64| {
            let s = plan.eval(t);
            let d = fam.dynamics(s[0], s[IXD], &m);
            Planned {
                x: s[0],
                y: d.y,
                force: d.force,
            }
        };
        replay(forward, &self.td, &m, self.rtol, t_end, planned).map_err(integration_failed)
    }
}

impl<F: crate::model::FittedPath> PlannedStance for Stance<'_, F> {
    type Error = core::convert::Infallible;

    fn stance_time_s(&self) -> f64 {
        self.t_end
    }

    fn metrics(&mut self) -> Result<crate::metrics::StanceMetrics, Self::Error> {
        Ok(Stance::metrics(self))
    }

    fn point(&self, t: f64) -> StancePoint {
        Stance::point(self, t)
    }

    fn for_each_node(&self, visit: &mut dyn FnMut(StancePoint)) {
        series_times(&self.dense(), Sampling::Steps, |t| {
            visit(self.point_from_state(t, &self.dense().eval(t)))
        });
    }

    fn series(&self, sampling: Sampling) -> Vec<SeriesRow> {
        Stance::series(self, sampling)
    }

    fn verify(&mut self) -> Option<Result<Verification, StanceError>> {
        Some(Stance::verify(self))
    }

    fn ends_at_mirror(&self) -> bool {
        self.family.end() == StanceEnd::MirrorPoint
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::handwritten::{HandTunedQuartic, dynamics_from_path, partials_from_path};
    use crate::model::FitError;
    use crate::model::{Dynamics, DynamicsPartials, Family, FitKind, PathDerivs};
    use crate::stance::force_negative_threshold;
    use crate::test_support::{allocations, reference};

    fn quartic_error(theta_deg: f64, vx0: f64, vy0: f64) -> StanceError {
        let model = Model::PAPER;
        let td = TouchDown::new(theta_deg.to_radians(), vx0, vy0, &model).unwrap();
        let fam = HandTunedQuartic::fit(&td, &model, &[]).unwrap();
        let mut ws = Workspace::new();
        plan_stance(&fam, &td, &model, &StanceOptions::default(), &mut ws).unwrap_err()
    }

    /// `y = c + a x^2 + d x^4` with given coefficients (no fit): a path that bends down
    /// faster than free fall around mid-stance, so the leg would have to pull.
    #[derive(Clone, Copy, Debug)]
    struct Hump {
        coef: [f64; 3],
    }

    impl Family for Hump {
        const NAME: &'static str = "Hump";
        const PATH: &'static str = "c + a*x^2 + d*x^4";
        const UNKNOWNS: &'static [&'static str] = &["c", "a", "d"];
        const PARAMS: &'static [&'static str] = &[];
        const PARAM_DEFAULTS: &'static [f64] = &[];
        const EVEN: bool = true;
        const END: StanceEnd = StanceEnd::MirrorPoint;
        const FIT_KIND: FitKind = FitKind::Linear;
        fn fit(_: &TouchDown, _: &Model, _: &[f64]) -> Result<Self, FitError> {
            Err(FitError::Singular { family: "Hump" })
        }
        fn coefficients(&self) -> &[f64] {
            &self.coef
        }
        fn params(&self) -> &[f64] {
            &[]
        }
        fn path(&self, x: f64) -> PathDerivs {
            let [c, a, d] = self.coef;
            PathDerivs {
                y: c + a * x * x + d * x.powi(4),
                dy: 2.0 * a * x + 4.0 * d * x.powi(3),
                d2y: 2.0 * a + 12.0 * d * x * x,
                d3y: 24.0 * d * x,
                d4y: 24.0 * d,
            }
        }
        fn dynamics(&self, x: f64, xd: f64, model: &Model) -> Dynamics {
            dynamics_from_path(x, xd, &Family::path(self, x), model)
        }
        fn dynamics_partials(&self, x: f64, xd: f64, model: &Model) -> DynamicsPartials {
            partials_from_path(x, xd, &Family::path(self, x), model)
        }
        fn coef_partials(&self, _: f64, _: f64, _: &Model, _: &mut [f64], _: &mut [f64]) {}
        fn residuals(&self, _: &TouchDown, _: &Model, _: &mut [f64]) {}
        fn coef_sensitivity(
            &self,
            _: &TouchDown,
            _: &Model,
            _: &mut [f64],
        ) -> Result<(), FitError> {
            Ok(())
        }
    }

    /// The tuned quartic with another declared end of stance.
    #[derive(Clone, Copy, Debug)]
    struct Ending<const FORCE_ZERO: bool>(HandTunedQuartic);

    impl<const FORCE_ZERO: bool> Family for Ending<FORCE_ZERO> {
        const NAME: &'static str = "Ending";
        const PATH: &'static str = HandTunedQuartic::PATH;
        const UNKNOWNS: &'static [&'static str] = HandTunedQuartic::UNKNOWNS;
        const PARAMS: &'static [&'static str] = &[];
        const PARAM_DEFAULTS: &'static [f64] = &[];
        const EVEN: bool = false;
        // The reference touch-down's mirror point, for AtX.
        const END: StanceEnd = if FORCE_ZERO {
            StanceEnd::ForceZero
        } else {
            StanceEnd::AtX(0.290_880_113_717_523)
        };
        const FIT_KIND: FitKind = FitKind::Linear;
        fn fit(td: &TouchDown, model: &Model, params: &[f64]) -> Result<Self, FitError> {
            HandTunedQuartic::fit(td, model, params).map(Ending)
        }
        fn coefficients(&self) -> &[f64] {
            Family::coefficients(&self.0)
        }
        fn params(&self) -> &[f64] {
            &[]
        }
        fn path(&self, x: f64) -> PathDerivs {
            self.0.path(x)
        }
        fn dynamics(&self, x: f64, xd: f64, model: &Model) -> Dynamics {
            self.0.dynamics(x, xd, model)
        }
        fn dynamics_partials(&self, x: f64, xd: f64, model: &Model) -> DynamicsPartials {
            self.0.dynamics_partials(x, xd, model)
        }
        fn coef_partials(&self, x: f64, xd: f64, m: &Model, a: &mut [f64], b: &mut [f64]) {
            self.0.coef_partials(x, xd, m, a, b)
        }
        fn residuals(&self, td: &TouchDown, model: &Model, out: &mut [f64]) {
            self.0.residuals(td, model, out)
        }
        fn coef_sensitivity(
            &self,
            _: &TouchDown,
            _: &Model,
            _: &mut [f64],
        ) -> Result<(), FitError> {
            Ok(())
        }
    }

    #[test]
    fn force_zero_and_at_x_ends_agree_with_the_mirror_point() {
        // F = 0 at touch-down (ignored: a root at t = 0) and again at the mirror point.
        let (td, model) = reference();
        let StanceEnd::AtX(xe) = Ending::<false>::END else {
            unreachable!()
        };
        assert!((xe + td.x0).abs() < 1e-11, "{xe} vs {}", -td.x0);
        let opts = StanceOptions::default();
        let mut ws = Workspace::new();
        let mirror = {
            let fam = HandTunedQuartic::fit(&td, &model, &[]).unwrap();
            plan_stance(&fam, &td, &model, &opts, &mut ws)
                .unwrap()
                .stance_time_s()
        };
        let fz = Ending::<true>::fit(&td, &model, &[]).unwrap();
        let st = plan_stance(&fz, &td, &model, &opts, &mut ws).unwrap();
        assert!(
            (st.stance_time_s() - mirror).abs() < 1e-8,
            "{st:?} vs {mirror}"
        );
        let ax = Ending::<false>::fit(&td, &model, &[]).unwrap();
        let st = plan_stance(&ax, &td, &model, &opts, &mut ws).unwrap();
        assert!(
            (st.stance_time_s() - mirror).abs() < 1e-12,
            "{st:?} vs {mirror}"
        );
    }

    #[test]
    fn slow_steep_touchdown_stops_before_mid_stance() {
        let e = quartic_error(30.0, 0.5, -0.5);
        assert_eq!(e.kind(), "stops-before-mid-stance");
        let t = e.t_s().unwrap();
        assert!(t.is_finite() && t > 0.0 && t < 0.2, "{e}");
        let msg = e.to_string();
        assert!(
            msg.contains("before mid-stance") && !msg.contains("NaN"),
            "{msg}"
        );
        assert!(
            msg.starts_with("infeasible: horizontal velocity reaches 0 at t = 0.03"),
            "{msg}"
        );
    }

    #[test]
    fn loose_tolerances_do_not_mark_feasible_gaits_infeasible() {
        // docs/model.md "the traps": at the ends of the tuned quartic's stance F = 0, and at loose
        // tolerances the integration error alone pushes it a little below 0 before the mirror
        // point (with a fixed -1e-9 m g threshold 206 of these 1156 cells failed at 1e-6).
        let model = Model::PAPER;
        let mut ws = Workspace::new();
        for rtol in [1e-4, 1e-6, 1e-8] {
            let opts = StanceOptions {
                rtol,
                ..Default::default()
            };
            for th in 1..=34 {
                for be in 1..=34 {
                    let (th, be) = (f64::from(th).to_radians(), f64::from(be).to_radians());
                    let td = TouchDown::from_speed(th, 3.0, be, &model).unwrap();
                    let fam = HandTunedQuartic::fit(&td, &model, &[]).unwrap();
                    if let Err(e) = plan_stance(&fam, &td, &model, &opts, &mut ws) {
                        assert_ne!(e.kind(), "leg-force-negative", "rtol {rtol}: {e}");
                    }
                }
            }
        }
    }

    #[test]
    fn singular_path_at_touchdown() {
        // theta0 + beta0 > 90 deg: p - x p' < 0 already at touch-down.
        let e = quartic_error(60.0, 2.3, -1.93);
        assert_eq!((e.kind(), e.t_s()), ("singular-path", Some(0.0)), "{e}");
    }

    /// A `Hump` through the touch-down with the touch-down slope and `p''(0) = 2 a`.
    fn hump(td: &TouchDown, a: f64) -> Hump {
        let (x0, s) = (td.x0, td.vy0 / td.vx0);
        let d = (s - 2.0 * a * x0) / (4.0 * x0.powi(3));
        Hump {
            coef: [td.y0 - a * x0 * x0 - d * x0.powi(4), a, d],
        }
    }

    #[test]
    fn pulling_leg_is_infeasible_inside_the_stance() {
        let model = Model::PAPER;
        let td = TouchDown::new(17.0f64.to_radians(), 3.0, -0.5, &model).unwrap();
        // p''(0) xd^2 ~ -22 m/s^2 < -g around mid-stance.
        let fam = hump(&td, -1.25);
        assert!(fam.dynamics(td.x0, td.vx0, &model).force > 0.0);
        let mut ws = Workspace::new();
        let e = plan_stance(&fam, &td, &model, &StanceOptions::default(), &mut ws).unwrap_err();
        assert_eq!(e.kind(), "leg-force-negative", "{e}");
        let t = e.t_s().unwrap();
        assert!(t > 0.0 && t < 0.1, "{e}");
        let StanceError::LegForceNegative { force_n, .. } = e else {
            unreachable!()
        };
        let thr = force_negative_threshold(1e-10, &model);
        assert!((force_n + thr).abs() < 1e-6, "{force_n}");
    }

    #[test]
    fn leg_over_length_is_reported() {
        // A path that climbs above the leg's reach before mid-stance, with F > 0.
        let model = Model::PAPER;
        let td = TouchDown::new(17.0f64.to_radians(), 1.6, -0.1, &model).unwrap();
        let fam = hump(&td, -1.5);
        assert!(fam.path(0.0).y > model.leg_length);
        let mut ws = Workspace::new();
        let e = plan_stance(&fam, &td, &model, &StanceOptions::default(), &mut ws).unwrap_err();
        assert_eq!(e.kind(), "leg-over-length", "{e}");
        let t = e.t_s().unwrap();
        assert!(t > 0.01 && t < 0.2, "{e}");
    }

    #[test]
    fn non_finite_inputs_are_refused() {
        let (td, model) = reference();
        let fam = HandTunedQuartic::fit(&td, &model, &[]).unwrap();
        let mut ws = Workspace::new();
        let bad = TouchDown {
            vy0: f64::NAN,
            ..td
        };
        let e = plan_stance(&fam, &bad, &model, &StanceOptions::default(), &mut ws).unwrap_err();
        assert_eq!((e.kind(), e.t_s()), ("invalid-input", None));
        let opts = StanceOptions {
            rtol: f64::NAN,
            ..Default::default()
        };
        let e = plan_stance(&fam, &td, &model, &opts, &mut ws).unwrap_err();
        assert_eq!(e.kind(), "invalid-input");
        let heavy = Model {
            mass: f64::INFINITY,
            ..model
        };
        let e = plan_stance(&fam, &td, &heavy, &StanceOptions::default(), &mut ws).unwrap_err();
        assert_eq!(e.kind(), "invalid-input");
    }

    #[test]
    fn max_time_gives_no_stance_end() {
        let (td, model) = reference();
        let fam = HandTunedQuartic::fit(&td, &model, &[]).unwrap();
        let mut ws = Workspace::new();
        let opts = StanceOptions {
            max_time_s: 0.05,
            ..Default::default()
        };
        let e = plan_stance(&fam, &td, &model, &opts, &mut ws).unwrap_err();
        assert_eq!((e.kind(), e.t_s()), ("no-stance-end", Some(0.05)), "{e}");
    }

    #[test]
    fn second_gait_on_a_workspace_allocates_nothing() {
        let (td, model) = reference();
        let opts = StanceOptions::default();
        let mut ws = Workspace::new();
        let run = |td: &TouchDown, ws: &mut Workspace| {
            let fam = HandTunedQuartic::fit(td, &model, &[]).unwrap();
            let mut st = plan_stance(&fam, td, &model, &opts, ws).unwrap();
            let m = st.metrics();
            let v = st.verify().unwrap();
            (m, v)
        };
        let first = run(&td, &mut ws);
        let caps = ws.capacities();
        assert!(
            caps.stance.0 > 0 && caps.forward.0 > 0 && caps.extrema > 0,
            "{caps:?}"
        );
        let before = allocations();
        let again = run(&td, &mut ws);
        assert_eq!(allocations(), before, "a second gait allocated");
        assert_eq!(ws.capacities(), caps);
        assert_eq!(first, again);
    }

    #[test]
    fn series_rows_follow_the_path() {
        let (td, model) = reference();
        let fam = HandTunedQuartic::fit(&td, &model, &[]).unwrap();
        let mut ws = Workspace::new();
        let st = plan_stance(&fam, &td, &model, &StanceOptions::default(), &mut ws).unwrap();
        let rows = st.series(Sampling::Steps);
        assert_eq!(rows.len(), st.dense().steps.len() + 1);
        let (first, last) = (rows[0], rows[rows.len() - 1]);
        assert_eq!((first.t, first.x, first.xd), (0.0, td.x0, td.vx0));
        assert!((first.y - td.y0).abs() < 1e-14 && (first.yd - td.vy0).abs() < 1e-12);
        assert_eq!(last.t, st.stance_time_s());
        assert!((last.x + td.x0).abs() < 1e-10);
        for r in &rows {
            assert!((r.fx.hypot(r.fy) - r.force.abs()).abs() < 1e-9 * (1.0 + r.force));
            assert!((r.y - fam.path(r.x).y).abs() < 1e-15);
        }
        let spaced = st.series(Sampling::Spacing(0.01));
        // 0, 0.01, ..., 0.20 and the end 0.2007.
        assert_eq!(spaced.len(), 22, "T = {}", st.stance_time_s());
        assert!(spaced.windows(2).all(|w| w[1].t > w[0].t));
        assert!((spaced[5].t - 0.05).abs() < 1e-15);
    }
}
