//! The spring-loaded inverted pendulum beside the PMB: a stance with `F = K (r0 - r)` from the
//! touch-down until the leg is back at its free length, its periodic attack angle, and the
//! "force-actuated SLIP" metrics in the PMB's vocabulary (docs/model.md "SLIP and its periodic
//! gait", "Flight, step and cost of transport").
//!
//! State `[x, y, vx, vy, W, Ws, Jy, Jx]` (Cartesian COM, then the quadrature states of
//! `crate::stance`). Events: 0 take-off `r = r0` rising (terminal; the root at `t = 0` is
//! ignored), 1 the COM reaches the ground `y = 0` (terminal), 2 mid-stance `x = 0` rising.

use crate::flight::TakeOff;
use crate::integrate::{DenseOutput, Direction, EventSpec, IntegrateError, Stats, Tolerance};
use crate::metrics::{StanceMetrics, analyze_force, assemble, scan_max, split_work};
use crate::model::{Model, TouchDown};
use crate::optimize::try_brent_root;
use crate::stance::{
    SLIP_STATE, Sampling, SeriesRow, StanceError, StanceOptions, StancePoint, Workspace,
    check_inputs, integrate_error_time, series_times,
};
use nalgebra::SVector;

/// The SLIP stance state.
pub type SlipState = SVector<f64, SLIP_STATE>;

/// First attack angle of the upward bracketing scan for the periodic gait, deg.
pub const SCAN_START_DEG: f64 = 1.0;
/// Step of that scan, deg.
pub const SCAN_STEP_DEG: f64 = 0.5;
/// Last attack angle tried, deg.
pub const SCAN_END_DEG: f64 = 89.0;
/// Attack-angle tolerance of the periodic solve, rad.
pub const ANGLE_XTOL: f64 = 1e-12;

/// The tolerance (relative to `1 + |value|`) within which a take-off counts as mirroring the
/// touch-down at integrator tolerance `rtol`.
pub fn periodic_tolerance(rtol: f64) -> f64 {
    (100.0 * rtol).max(1e-6)
}

/// Why a SLIP stance or its periodic attack angle failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SlipError {
    #[error("invalid input: {what} = {}", crate::numfmt::Num(*value))]
    /// An input is NaN, infinite or out of range.
    InvalidInput {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    #[error(
        "no periodic SLIP gait with forward take-off for touch-down velocity ({}, {}) m/s at attack angles {SCAN_START_DEG}..{SCAN_END_DEG} deg",
        crate::numfmt::Num(*vx0_mps),
        crate::numfmt::Num(*vy0_mps)
    )]
    /// No attack angle in the scanned range gives a mirrored take-off.
    NoPeriodicGait {
        /// Horizontal touch-down velocity, m/s.
        vx0_mps: f64,
        /// Vertical touch-down velocity, m/s.
        vy0_mps: f64,
    },
    #[error(
        "infeasible: the SLIP's centre of mass reaches the ground at t = {} s",
        crate::numfmt::Fixed4(*t_s)
    )]
    /// The COM reaches `y = 0`.
    HitsGround {
        /// Stance time, s.
        t_s: f64,
    },
    #[error(
        "the SLIP leg does not return to its free length before t = {} s (max_time_s)",
        crate::numfmt::Num(*t_s)
    )]
    /// The leg does not return to its free length within the time limit.
    NoTakeOff {
        /// The time limit, s.
        t_s: f64,
    },
    #[error(
        "infeasible: the SLIP takes off at t = {} s at x = {x_m:.4} m, before mid-stance (it bounces back)",
        crate::numfmt::Fixed4(*t_s)
    )]
    /// The SLIP takes off before passing over the foot.
    NoMidStance {
        /// Take-off time, s.
        t_s: f64,
        /// Horizontal COM position at take-off, m.
        x_m: f64,
    },
    #[error("integration failed: {source}")]
    /// The integrator failed.
    IntegrationFailed {
        /// Stance time, s.
        t_s: f64,
        /// The integrator's error.
        #[source]
        source: IntegrateError,
    },
}

impl SlipError {
    /// The failure in the vocabulary of [`StanceError::kind`] where it applies.
    pub fn kind(&self) -> &'static str {
        match self {
            SlipError::InvalidInput { .. } => "invalid-input",
            SlipError::NoPeriodicGait { .. } => "no-periodic-gait",
            SlipError::HitsGround { .. } => "com-hits-ground",
            SlipError::NoTakeOff { .. } => "no-stance-end",
            SlipError::NoMidStance { .. } => "stops-before-mid-stance",
            SlipError::IntegrationFailed { source, .. } => crate::stance::integrate_kind(source),
        }
    }

    /// When in the stance it happened, s (none for input and periodic-angle failures).
    pub fn t_s(&self) -> Option<f64> {
        match *self {
            SlipError::InvalidInput { .. } | SlipError::NoPeriodicGait { .. } => None,
            SlipError::HitsGround { t_s }
            | SlipError::NoTakeOff { t_s }
            | SlipError::NoMidStance { t_s, .. }
            | SlipError::IntegrationFailed { t_s, .. } => Some(t_s),
        }
    }
}

/// The input checks shared with the PMB stance return only `InvalidInput`.
fn from_stance_error(e: StanceError) -> SlipError {
    match e {
        StanceError::InvalidInput { what, value } => SlipError::InvalidInput { what, value },
        _ => SlipError::InvalidInput {
            what: "input",
            value: 0.0,
        },
    }
}

/// A SLIP stance solved into the workspace.
pub struct SlipStance<'a> {
    model: Model,
    td: TouchDown,
    rtol: f64,
    t_end: f64,
    end: SlipState,
    mid: Option<(f64, SlipState)>,
    ws: &'a mut Workspace,
}

impl core::fmt::Debug for SlipStance<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("SlipStance")
            .field("td", &self.td)
            .field("rtol", &self.rtol)
            .field("t_end", &self.t_end)
            .field("steps", &self.ws.slip.dense().steps.len())
            .finish_non_exhaustive()
    }
}

/// Integrates the SLIP stance from the touch-down until take-off (`r` back to `r0`).
pub fn slip_stance<'a>(
    td: &TouchDown,
    model: &Model,
    opts: &StanceOptions,
    ws: &'a mut Workspace,
) -> Result<SlipStance<'a>, SlipError> {
    check_inputs(td, model).map_err(from_stance_error)?;
    opts.check().map_err(from_stance_error)?;
    let m = *model;
    let (k, r0, mass, g) = (m.stiffness, m.leg_length, m.mass, m.gravity);
    let rhs = move |_t: f64, s: &SlipState| -> SlipState {
        let (x, y, vx, vy) = (s[0], s[1], s[2], s[3]);
        let r = (x * x + y * y).sqrt();
        let fr = k * (r0 - r) / r;
        let power = fr * (x * vx + y * vy);
        SlipState::from([
            vx,
            vy,
            fr * x / mass,
            fr * y / mass - g,
            power.abs(),
            power,
            fr * y,
            fr * x,
            x,
        ])
    };
    let events = move |_t: f64, s: &SlipState| -> [f64; 3] {
        let r = (s[0] * s[0] + s[1] * s[1]).sqrt();
        [r - r0, s[1], s[0]]
    };
    let specs = [
        EventSpec {
            direction: Direction::Rising,
            terminal: true,
        },
        EventSpec {
            direction: Direction::Falling,
            terminal: true,
        },
        EventSpec {
            direction: Direction::Rising,
            terminal: false,
        },
    ];
    let y0 = SlipState::from([td.x0, td.y0, td.vx0, td.vy0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    // `∫x dt` (the last state) rides on the steps of the others, outside the error norm, so
    // it changes no step.
    let mut mask = [true; SLIP_STATE];
    mask[SLIP_STATE - 1] = false;
    ws.slip.set_error_mask(mask);
    let out = ws
        .slip
        .solve(
            Tolerance::new(opts.rtol),
            rhs,
            0.0,
            y0,
            opts.max_time_s,
            events,
            &specs,
        )
        .map_err(|source| SlipError::IntegrationFailed {
            t_s: integrate_error_time(&source),
            source,
        })?;
    let Some(hit) = out.terminal else {
        return Err(SlipError::NoTakeOff { t_s: out.t });
    };
    if hit.index == 1 {
        return Err(SlipError::HitsGround { t_s: hit.t });
    }
    let mid = ws
        .slip
        .events()
        .iter()
        .find(|h| h.index == 2)
        .map(|h| (h.t, h.y));
    Ok(SlipStance {
        model: m,
        td: *td,
        rtol: opts.rtol,
        t_end: hit.t,
        end: hit.y,
        mid,
        ws,
    })
}

impl SlipStance<'_> {
    /// The touch-down this stance started from.
    pub fn touchdown(&self) -> &TouchDown {
        &self.td
    }

    /// Stance duration (touch-down to the leg's return to free length), s.
    pub fn stance_time_s(&self) -> f64 {
        self.t_end
    }

    /// The dense output of `[x, y, vx, vy, W, Ws, Jy, Jx]` over `[0, T]`.
    pub fn dense(&self) -> DenseOutput<'_, SLIP_STATE> {
        self.ws.slip.dense()
    }

    /// The integrator's work counters.
    pub fn stats(&self) -> Stats {
        self.ws.slip.stats()
    }

    /// The state at take-off, `[x, y, vx, vy, W, Ws, Jy, Jx]`.
    pub fn end_state(&self) -> SlipState {
        self.end
    }

    fn point_from_state(&self, t: f64, s: &SlipState) -> StancePoint {
        slip_point(&self.model, t, s)
    }

    /// The COM and spring force at `t` (clamped to `[0, T]`).
    pub fn point(&self, t: f64) -> StancePoint {
        let t = t.clamp(0.0, self.t_end);
        self.point_from_state(t, &self.dense().eval(t))
    }

    /// The COM state at take-off.
    pub fn takeoff(&self) -> TakeOff {
        let s = &self.end;
        TakeOff {
            t: self.t_end,
            x: s[0],
            y: s[1],
            vx: s[2],
            vy: s[3],
        }
    }

    /// Whether the take-off mirrors the touch-down (the periodic gait) to
    /// [`periodic_tolerance`].
    pub fn periodic(&self) -> bool {
        self.takeoff()
            .mirrors(&self.td, periodic_tolerance(self.rtol))
    }

    /// Force-actuated SLIP metrics in the PMB's vocabulary.
    pub fn metrics(&mut self) -> Result<StanceMetrics, SlipError> {
        let Some((t_mid, mid_state)) = self.mid else {
            return Err(SlipError::NoMidStance {
                t_s: self.t_end,
                x_m: self.end[0],
            });
        };
        let m = self.model;
        let (k, r0) = (m.stiffness, m.leg_length);
        let Workspace { slip, extrema, .. } = &mut *self.ws;
        let dense = slip.dense();
        let steps = dense.steps;
        let at = |t: f64| dense.eval(t);
        let force = analyze_force(
            steps,
            |t| {
                let s = at(t);
                k * (r0 - s[0].hypot(s[1]))
            },
            |t| {
                let s = at(t);
                -k * (s[0] * s[2] + s[1] * s[3]) / s[0].hypot(s[1])
            },
            m.weight(),
            extrema,
        );
        let peak = scan_max(steps, |t| slip_point(&m, t, &at(t)).power.abs());
        let friction = scan_max(steps, |t| {
            let s = at(t);
            s[0].abs() / s[1]
        })
        .1;
        let e = &self.end;
        let work = split_work(
            steps,
            |t| slip_point(&m, t, &at(t)).power,
            |t| at(t)[5],
            e[5],
        );
        let start = slip_point(&m, 0.0, &at(0.0));
        let mid = slip_point(&m, t_mid, &mid_state);
        let end = slip_point(&m, self.t_end, &self.end);
        Ok(assemble(
            &m,
            self.t_end,
            &start,
            &mid,
            &end,
            &force,
            [e[4], e[5], e[6], e[7], e[8]],
            work,
            peak,
            friction,
        ))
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
}

impl crate::stance::PlannedStance for SlipStance<'_> {
    type Error = SlipError;

    fn stance_time_s(&self) -> f64 {
        self.t_end
    }

    fn metrics(&mut self) -> Result<StanceMetrics, SlipError> {
        SlipStance::metrics(self)
    }

    fn point(&self, t: f64) -> StancePoint {
        SlipStance::point(self, t)
    }

    fn for_each_node(&self, visit: &mut dyn FnMut(StancePoint)) {
        let dense = self.dense();
        series_times(&dense, Sampling::Steps, |t| {
            visit(self.point_from_state(t, &dense.eval(t)))
        });
    }

    fn series(&self, sampling: Sampling) -> Vec<SeriesRow> {
        SlipStance::series(self, sampling)
    }

    /// SLIP's stance is already the forward dynamics of its spring: nothing to replay.
    fn verify(&mut self) -> Option<Result<crate::verify::Verification, StanceError>> {
        None
    }

    fn ends_at_mirror(&self) -> bool {
        false
    }
}

fn slip_point(model: &Model, t: f64, s: &SlipState) -> StancePoint {
    let r = s[0].hypot(s[1]);
    StancePoint::new(
        t,
        s[0],
        s[1],
        s[2],
        s[3],
        model.stiffness * (model.leg_length - r),
    )
}

/// The periodic (symmetric) SLIP attack angle for a touch-down velocity, rad: the first root,
/// scanning upward from [`SCAN_START_DEG`] in [`SCAN_STEP_DEG`] steps, of `vy(take-off) + vy0`
/// among angles whose take-off is forward (`vx > 0`, `x > 0`), refined by Brent to
/// [`ANGLE_XTOL`] and accepted only when the take-off mirrors the touch-down.
///
/// The answer is kept per process for the last [`ANGLE_CACHE`] inputs (a notebook's loop or a
/// sweep at one speed solves it once); a new input is solved by [`periodic_attack_angle_in`]
/// (the fast solve, which gives the answer of [`periodic_attack_angle_scan_reference`]).
pub fn periodic_attack_angle(
    vx0: f64,
    vy0: f64,
    model: &Model,
    opts: &StanceOptions,
) -> Result<f64, SlipError> {
    let key = [
        vx0,
        vy0,
        model.mass,
        model.leg_length,
        model.stiffness,
        model.gravity,
        opts.rtol,
        opts.max_time_s,
    ]
    .map(f64::to_bits);
    static CACHE: std::sync::Mutex<Vec<AngleEntry>> = std::sync::Mutex::new(Vec::new());
    let cached = |key: &[u64; 8]| {
        let cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
        cache.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone())
    };
    if let Some(answer) = cached(&key) {
        return answer;
    }
    let answer = periodic_attack_angle_in(vx0, vy0, model, opts, &mut Workspace::new());
    let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    if cache.len() == ANGLE_CACHE {
        let _oldest = cache.remove(0);
    }
    cache.push((key, answer.clone()));
    answer
}

/// One remembered periodic-angle solve: the inputs' bits and the answer.
type AngleEntry = ([u64; 8], Result<f64, SlipError>);

/// How many inputs [`periodic_attack_angle`] remembers (each 100 bytes).
pub const ANGLE_CACHE: usize = 256;

/// The tolerance of the periodic solve's scan: its stances (DOPRI5) only decide the residual's
/// sign at the scan points, and a sign is taken from them only where the residual exceeds
/// [`SCAN_SIGN_MARGIN`] m/s (thousands of times their error); nearer zero, and for the Brent
/// refinement, the stances run at the caller's tolerance.
pub const SCAN_RTOL: f64 = 1e-6;
/// See [`SCAN_RTOL`], m/s.
pub const SCAN_SIGN_MARGIN: f64 = 1e-3;

/// [`periodic_attack_angle`] in a given workspace, without the cache: the answer of
/// [`periodic_attack_angle_scan_reference`] (to 1e-10 rad at the default tolerance, bit for
/// bit above [`NEWTON_MAX_RTOL`]; the same errors) at a fraction of its cost.
///
/// The scan's cells are decided by a lean integration of the COM alone ([`LEAN_SCAN_RTOL`]),
/// which decides a scan point's sign only where the residual, the take-off's `vx` and its `x`
/// are all at least [`LEAN_MARGIN`] from zero (a hundred times that integration's error) and
/// the COM stays well above the ground; every other scan point is decided as the reference
/// decides it. The first bracketing cell is therefore the reference's. At the caller's
/// tolerance up to [`NEWTON_MAX_RTOL`] the root in that cell is found by Newton steps on the
/// lean integration at [`LEAN_FINE_RTOL`] (slopes from a second stance beside each iterate),
/// then one Newton step on a stance at the caller's tolerance, accepted only when that step
/// is below [`NEWTON_MAX_STEP`] rad (its error is that times the slope's relative error,
/// below 1e-3) and the stance takes off forward mirroring the touch-down; at looser
/// tolerances Brent runs on the cell at the caller's tolerance exactly as the reference does. Wherever this is in doubt (no cell,
/// a spent step budget, a refinement leaving the cell, a non-periodic root) the reference
/// gives the answer.
pub fn periodic_attack_angle_in(
    vx0: f64,
    vy0: f64,
    model: &Model,
    opts: &StanceOptions,
    ws: &mut Workspace,
) -> Result<f64, SlipError> {
    check_periodic_inputs(vx0, vy0, model, opts)?;
    if let Some(answer) = periodic_attack_angle_fast(vx0, vy0, model, opts, ws) {
        return answer;
    }
    periodic_attack_angle_scan_reference(vx0, vy0, model, opts, ws)
}

/// The reference periodic solve (what [`periodic_attack_angle_in`] reproduces): the upward
/// scan from [`SCAN_START_DEG`] in [`SCAN_STEP_DEG`] steps, then Brent on the first bracketing
/// cell at the caller's tolerance. Its scan runs at [`SCAN_RTOL`] where a stance's sign is
/// beyond doubt ([`SCAN_SIGN_MARGIN`]) and at the caller's tolerance elsewhere, so the
/// bracketing cell, and with it the root Brent finds from its ends at the caller's tolerance,
/// are those of a scan at the caller's tolerance bit for bit (a test compares them). Where the
/// loose scan finds no root, the scan at the caller's tolerance gives the answer (no periodic
/// gait, or a spent step budget).
pub fn periodic_attack_angle_scan_reference(
    vx0: f64,
    vy0: f64,
    model: &Model,
    opts: &StanceOptions,
    ws: &mut Workspace,
) -> Result<f64, SlipError> {
    periodic_attack_angle_scanned(vx0, vy0, model, opts, SCAN_RTOL.max(opts.rtol), ws)
}

/// The periodic solve's input checks, in the reference's order.
fn check_periodic_inputs(
    vx0: f64,
    vy0: f64,
    model: &Model,
    opts: &StanceOptions,
) -> Result<(), SlipError> {
    for (what, value) in [("vx0", vx0), ("vy0", vy0)] {
        if !value.is_finite() {
            return Err(SlipError::InvalidInput { what, value });
        }
    }
    // Refuse bad input here rather than report "no periodic gait" for it.
    if vx0 <= 0.0 {
        return Err(SlipError::InvalidInput {
            what: "vx0 (must be positive)",
            value: vx0,
        });
    }
    if vy0 > 0.0 {
        return Err(SlipError::InvalidInput {
            what: "vy0 (must not be upward, <= 0)",
            value: vy0,
        });
    }
    if let Err(e) = model.validate() {
        return Err(SlipError::InvalidInput {
            what: e.name,
            value: e.value,
        });
    }
    opts.check().map_err(from_stance_error)
}

/// One scan point's stance: `vy(take-off) + vy0` and whether the take-off mirrors the
/// touch-down, where the take-off is forward (`vx > 0`, `x > 0`); `Ok(None)` elsewhere or on
/// a failed stance. With `margin > 0`, a failed stance or a value nearer than `margin` to a
/// sign change (of the residual, or of the take-off's direction) is `Err(None)`: not to be
/// trusted at that tolerance. A spent step budget is `Err(Some(_))` (the same budget would be
/// spent at the next angles).
fn scan_residual(
    theta: f64,
    vx0: f64,
    vy0: f64,
    model: &Model,
    o: &StanceOptions,
    margin: f64,
    ws: &mut Workspace,
) -> Result<Option<(f64, bool)>, Option<SlipError>> {
    let Ok(td) = TouchDown::new(theta, vx0, vy0, model) else {
        return Ok(None);
    };
    let st = match slip_stance(&td, model, o, ws) {
        Ok(st) => st,
        Err(_) if margin > 0.0 => return Err(None),
        Err(e) if e.kind() == "step-budget-exhausted" => return Err(Some(e)),
        Err(_) => return Ok(None),
    };
    let to = st.takeoff();
    let h = to.vy + vy0;
    if margin > 0.0 && (h.abs() < margin || to.vx.abs() < margin || to.x.abs() < margin * 1e-3) {
        return Err(None);
    }
    Ok((to.vx > 0.0 && to.x > 0.0).then(|| (h, st.periodic())))
}

fn periodic_attack_angle_scanned(
    vx0: f64,
    vy0: f64,
    model: &Model,
    opts: &StanceOptions,
    scan_rtol: f64,
    ws: &mut Workspace,
) -> Result<f64, SlipError> {
    check_periodic_inputs(vx0, vy0, model, opts)?;
    let loose = StanceOptions {
        rtol: scan_rtol,
        ..*opts
    };
    // See `scan_residual`; once the step budget is spent every angle is `None`.
    let mut spent = None;
    let mut residual =
        |theta: f64, o: &StanceOptions, margin: f64| -> Result<Option<(f64, bool)>, ()> {
            if spent.is_some() {
                return Ok(None);
            }
            match scan_residual(theta, vx0, vy0, model, o, margin, ws) {
                Ok(v) => Ok(v),
                Err(None) => Err(()),
                Err(Some(e)) => {
                    spent = Some(e);
                    Ok(None)
                }
            }
        };
    let n = scan_points();
    let mut prev: Option<(f64, f64)> = None;
    for i in 0..=n {
        let theta = scan_angle(i);
        // The loose stance where its answer is beyond doubt, else the caller's.
        let sign = match (scan_rtol > opts.rtol).then(|| residual(theta, &loose, SCAN_SIGN_MARGIN))
        {
            Some(Ok(Some(v))) => Some(v),
            _ => residual(theta, opts, 0.0).unwrap_or(None),
        };
        let Some((h, _)) = sign else {
            prev = None;
            continue;
        };
        if let Some((ta, ha)) = prev
            && (ha > 0.0) != (h > 0.0)
        {
            let root = try_brent_root(
                |t| {
                    residual(t, opts, 0.0)
                        .ok()
                        .flatten()
                        .map(|(h, _)| h)
                        .ok_or(())
                },
                ta,
                theta,
                ANGLE_XTOL,
            );
            if let Ok(root) = root
                && let Ok(Some((_, true))) = residual(root.x, opts, 0.0)
            {
                return Ok(root.x);
            }
        }
        prev = Some((theta, h));
    }
    if let Some(e) = spent {
        return Err(e);
    }
    if scan_rtol > opts.rtol {
        // No root by the loose scan: the answer (none, or the step budget that the caller's
        // tolerance spends) is the full scan's at the caller's tolerance.
        return periodic_attack_angle_scanned(vx0, vy0, model, opts, opts.rtol, ws);
    }
    Err(SlipError::NoPeriodicGait {
        vx0_mps: vx0,
        vy0_mps: vy0,
    })
}

/// The index of the scan's last angle.
fn scan_points() -> usize {
    ((SCAN_END_DEG - SCAN_START_DEG) / SCAN_STEP_DEG).round() as usize
}

/// The scan's `i`-th angle, rad.
fn scan_angle(i: usize) -> f64 {
    (SCAN_START_DEG + i as f64 * SCAN_STEP_DEG).to_radians()
}

/// Tolerance of the coarse lean integration that decides the fast solve's scan signs away
/// from a sign change.
pub const LEAN_COARSE_RTOL: f64 = 1e-3;
/// The coarse lean stances are trusted this far from zero (m/s, m): ten times their largest
/// error on the tests' grid (9e-3; a test checks it).
pub const LEAN_COARSE_MARGIN: f64 = 0.1;
/// Tolerance of the lean integration that decides the fast solve's scan signs where the
/// coarse one is in doubt.
pub const LEAN_SCAN_RTOL: f64 = 3e-5;
/// The lean scan trusts a residual, a take-off `vx` (m/s) and a take-off `x` (m) only at least
/// this far from zero: 25 times the lean integration's largest error at [`LEAN_SCAN_RTOL`] on
/// the tests' grid of touch-downs and models (4e-4, at 2.5 / -0.1 m/s; a test checks that it
/// stays below 1e-3).
pub const LEAN_MARGIN: f64 = 1e-2;
/// Tolerance of the lean integration of the fast solve's Newton steps.
pub const LEAN_FINE_RTOL: f64 = 1e-9;
/// The loosest caller's tolerance at which the fast solve ends in a Newton step (looser ones
/// end in the reference's Brent on the same cell).
pub const NEWTON_MAX_RTOL: f64 = 1e-9;
/// The largest final Newton step the fast solve accepts, rad.
pub const NEWTON_MAX_STEP: f64 = 1e-8;
/// The lean Newton steps' slope is a difference over this, rad.
const FINE_DELTA: f64 = 1e-5;
/// ... and they stop after a step this short, rad (the error left, quadratic in it, is of the
/// order of 1e-9 rad; the Newton step at the caller's tolerance does the rest).
const FINE_DONE: f64 = 1e-4;
/// The lean integration is in doubt where the COM comes within this fraction of the leg
/// length of the ground.
const LEAN_GROUND: f64 = 0.1;
/// ... or where it takes this many steps.
const LEAN_MAX_STEPS: usize = 2000;

/// The fast solve (see [`periodic_attack_angle_in`]); `None` where the reference must answer.
fn periodic_attack_angle_fast(
    vx0: f64,
    vy0: f64,
    model: &Model,
    opts: &StanceOptions,
    ws: &mut Workspace,
) -> Option<Result<f64, SlipError>> {
    let loose = StanceOptions {
        rtol: SCAN_RTOL,
        ..*opts
    };
    // A scan point the lean integration cannot decide, decided as the reference decides it.
    let reference_point = |theta: f64, ws: &mut Workspace| -> Result<Option<f64>, ()> {
        let trusted = (SCAN_RTOL > opts.rtol)
            .then(|| scan_residual(theta, vx0, vy0, model, &loose, SCAN_SIGN_MARGIN, ws));
        match trusted {
            Some(Ok(Some((h, _)))) => Ok(Some(h)),
            _ => match scan_residual(theta, vx0, vy0, model, opts, 0.0, ws) {
                Ok(v) => Ok(v.map(|(h, _)| h)),
                Err(_) => Err(()),
            },
        }
    };
    let n = scan_points();
    let mut points = [LeanPoint::InDoubt; LEAN_LANES];
    let mut prev: Option<(f64, f64)> = None;
    for i in 0..=n {
        let theta = scan_angle(i);
        if i % LEAN_LANES == 0 {
            let angles = core::array::from_fn(|l| scan_angle((i + l).min(n)));
            points = lean_points(angles, vx0, vy0, model, opts.max_time_s);
        }
        let sign = match points[i % LEAN_LANES] {
            LeanPoint::Forward(h) => Some(h),
            LeanPoint::Other => None,
            // A spent step budget returns to the reference, which reports it.
            LeanPoint::InDoubt => reference_point(theta, ws).ok()?,
        };
        let Some(h) = sign else {
            prev = None;
            continue;
        };
        if let Some((ta, ha)) = prev
            && (ha > 0.0) != (h > 0.0)
        {
            return refine_in_cell(vx0, vy0, model, opts, ws, (ta, ha), (theta, h));
        }
        prev = Some((theta, h));
    }
    None
}

/// The root in the reference's bracketing cell `[a, b]` (with the lean scan's residuals there),
/// or `None` where the reference must answer.
fn refine_in_cell(
    vx0: f64,
    vy0: f64,
    model: &Model,
    opts: &StanceOptions,
    ws: &mut Workspace,
    (a, ha): (f64, f64),
    (b, hb): (f64, f64),
) -> Option<Result<f64, SlipError>> {
    let at_caller = |theta: f64, ws: &mut Workspace| {
        scan_residual(theta, vx0, vy0, model, opts, 0.0, ws)
            .ok()
            .flatten()
    };
    if opts.rtol > NEWTON_MAX_RTOL {
        // The reference's Brent on the reference's cell: the same root bit for bit.
        let root = try_brent_root(
            |t| at_caller(t, ws).map(|(h, _)| h).ok_or(()),
            a,
            b,
            ANGLE_XTOL,
        )
        .ok()?;
        let (_, periodic) = at_caller(root.x, ws)?;
        return periodic.then_some(Ok(root.x));
    }
    let (lo, hi) = (a.min(b), a.max(b));
    let inside = |t: f64| (lo..=hi).contains(&t);
    // Newton steps on the lean residual at `LEAN_FINE_RTOL` from the cell's chord's root, each
    // with its slope from a second lean stance `FINE_DELTA` away (side by side).
    let mut t0 = a - ha * (b - a) / (hb - ha);
    let mut slope = f64::NAN;
    for _ in 0..4 {
        let d = if inside(t0 + FINE_DELTA) {
            FINE_DELTA
        } else {
            -FINE_DELTA
        };
        if !inside(t0) {
            return None;
        }
        let pair = lean_takeoffs(
            [t0, t0 + d],
            vx0,
            vy0,
            model,
            LEAN_FINE_RTOL,
            opts.max_time_s,
        );
        let [f0, f1] = pair.map(|to| {
            to.filter(|to| to[2] > 0.0 && to[0] > 0.0)
                .map(|to| to[3] + vy0)
        });
        let (f0, f1) = (f0?, f1?);
        slope = (f1 - f0) / d;
        let step = -f0 / slope;
        t0 += step;
        if step.abs() <= FINE_DONE {
            break;
        }
    }
    if !(inside(t0) && slope.is_finite()) {
        return None;
    }
    // One Newton step on the caller's residual, with the lean slope.
    let td = TouchDown::new(t0, vx0, vy0, model).ok()?;
    let st = slip_stance(&td, model, opts, ws).ok()?;
    let to = st.takeoff();
    if !(to.vx > 0.0 && to.x > 0.0) {
        return None;
    }
    let theta = t0 - (to.vy + vy0) / slope;
    if !(inside(theta) && (theta - t0).abs() <= NEWTON_MAX_STEP) {
        return None;
    }
    // The take-off at `t0` mirrors the touch-down to half the tolerance, so at `theta`, within
    // 1e-8 rad of it, to the tolerance; otherwise the stance at `theta` decides.
    if !to.mirrors(&td, periodic_tolerance(opts.rtol) / 2.0) {
        let (_, periodic) = at_caller(theta, ws)?;
        if !periodic {
            return None;
        }
    }
    Some(Ok(theta))
}

/// A scan point by the lean integration at [`LEAN_SCAN_RTOL`].
#[derive(Clone, Copy, Debug, PartialEq)]
enum LeanPoint {
    /// A forward take-off with this residual, all at least [`LEAN_MARGIN`] from zero.
    Forward(f64),
    /// A take-off that is surely not forward.
    Other,
    /// Anything else: the reference decides.
    InDoubt,
}

/// The scan point of a lean take-off (`None`: in doubt) trusted `margin` from zero.
fn lean_point(takeoff: Option<[f64; 4]>, vy0: f64, margin: f64) -> LeanPoint {
    let Some([x, _, vx, vy]) = takeoff else {
        return LeanPoint::InDoubt;
    };
    let h = vy + vy0;
    if vx <= -margin || x <= -margin {
        LeanPoint::Other
    } else if vx >= margin && x >= margin && h.abs() >= margin {
        LeanPoint::Forward(h)
    } else {
        LeanPoint::InDoubt
    }
}

/// The scan points at `angles`: by coarse lean stances ([`LEAN_COARSE_RTOL`],
/// [`LEAN_COARSE_MARGIN`]), then those they leave in doubt (near a sign change) again at
/// [`LEAN_SCAN_RTOL`] ([`LEAN_MARGIN`]), side by side.
fn lean_points(
    angles: [f64; LEAN_LANES],
    vx0: f64,
    vy0: f64,
    model: &Model,
    max_time_s: f64,
) -> [LeanPoint; LEAN_LANES] {
    let coarse = lean_takeoffs(angles, vx0, vy0, model, LEAN_COARSE_RTOL, max_time_s);
    let mut points = coarse.map(|to| lean_point(to, vy0, LEAN_COARSE_MARGIN));
    let mut doubt = [0; LEAN_LANES];
    let mut count = 0;
    for (l, p) in points.iter().enumerate() {
        if *p == LeanPoint::InDoubt {
            doubt[count] = l;
            count += 1;
        }
    }
    let doubt = &doubt[..count];
    let again = |points: &mut [LeanPoint; LEAN_LANES], tos: &[Option<[f64; 4]>]| {
        for (&l, &to) in doubt.iter().zip(tos) {
            points[l] = lean_point(to, vy0, LEAN_MARGIN);
        }
    };
    // The smallest batch that holds them (padded with the last).
    let pick = |j: usize| angles[doubt[j.min(count.saturating_sub(1))]];
    let tol = LEAN_SCAN_RTOL;
    match count {
        0 => {}
        1..=2 => again(
            &mut points,
            &lean_takeoffs::<2>(core::array::from_fn(pick), vx0, vy0, model, tol, max_time_s),
        ),
        3..=4 => again(
            &mut points,
            &lean_takeoffs::<4>(core::array::from_fn(pick), vx0, vy0, model, tol, max_time_s),
        ),
        _ => again(
            &mut points,
            &lean_takeoffs::<LEAN_LANES>(
                core::array::from_fn(pick),
                vx0,
                vy0,
                model,
                tol,
                max_time_s,
            ),
        ),
    }
    points
}

/// Stances the lean scan integrates side by side (independent arithmetic that overlaps).
const LEAN_LANES: usize = 8;

/// States or slopes of `L` lean stances, `[x, y, vx, vy]` each.
type Lanes<const L: usize> = [[f64; 4]; L];

/// The take-offs `[x, y, vx, vy]` of the SLIP stances at attack angles `thetas` by a lean
/// DOPRI5 of the COM alone (no quadratures, no stored dense output, no events but the
/// take-off), error controlled at `rtol` (absolute and relative) with a step common to the
/// stances (the largest error among those still in stance decides it). `None` where a stance
/// is in doubt: the COM comes within [`LEAN_GROUND`] leg lengths of the ground, the leg does
/// not compress in the first step, the stance lasts past half of `max_time_s` or
/// [`LEAN_MAX_STEPS`] steps, or a value is not finite. Each take-off is the root of
/// `r^2 - r0^2` on the step's continuous extension (as the crate's event location), by
/// Newton's method.
fn lean_takeoffs<const L: usize>(
    thetas: [f64; L],
    vx0: f64,
    vy0: f64,
    model: &Model,
    rtol: f64,
    max_time_s: f64,
) -> [Option<[f64; 4]>; L] {
    let (w, r0, g) = (
        model.stiffness / model.mass,
        model.leg_length,
        model.gravity,
    );
    let f = |s: [f64; 4]| -> [f64; 4] {
        let r = (s[0] * s[0] + s[1] * s[1]).sqrt();
        let a = w * (r0 - r) / r;
        [s[2], s[3], a * s[0], a * s[1] - g]
    };
    let gap = |s: &[f64; 4]| s[0] * s[0] + s[1] * s[1] - r0 * r0;
    let mut y: Lanes<L> = thetas.map(|th| [-r0 * th.sin(), r0 * th.cos(), vx0, vy0]);
    let mut k = [[[0.0; 4]; L]; 7];
    k[0] = y.map(f);
    let mut y_new = y;
    let mut out = [None; L];
    let mut active = [true; L];
    let mut compressed = [false; L];
    let mut t = 0.0;
    // 1.25 times the spring's time scale `sqrt(m / K)` at 1e-3, scaled as DOPRI5's error: about
    // the step the controller settles on at the paper's touch-down (starting at 0.4 of it cost
    // a coarse stance one more of its four or five steps).
    let mut h = 1.25 * w.sqrt().recip() * fifth_root(rtol / 1e-3);
    let mut accepted = 0;
    while active.contains(&true) {
        if accepted >= LEAN_MAX_STEPS || t > 0.5 * max_time_s || !(h.is_finite() && h > 0.0) {
            break;
        }
        let errs = dopri5_step(f, &y, &mut k, &mut y_new, h, rtol);
        let mut err = 0.0f64;
        for l in 0..L {
            if active[l] && !errs[l].is_finite() {
                active[l] = false;
            } else if active[l] {
                err = err.max(errs[l]);
            }
        }
        // DOPRI5's controller without its PI term: safety 0.9, ratio in [0.2, 5].
        let ratio = (0.9 / fifth_root(err)).clamp(0.2, 5.0);
        if err > 1.0 {
            h *= ratio;
            continue;
        }
        accepted += 1;
        for l in 0..L {
            if !active[l] {
                continue;
            }
            let g_new = gap(&y_new[l]);
            if y_new[l][1] < LEAN_GROUND * r0 || (g_new >= 0.0 && !compressed[l]) {
                active[l] = false;
            } else if g_new < 0.0 {
                compressed[l] = true;
            } else {
                // Take-off in this step: Newton on the gap along the continuous extension,
                // from the chord's root.
                active[l] = false;
                let g0 = gap(&y[l]);
                let mut theta = g0 / (g0 - g_new);
                for _ in 0..8 {
                    let (s, ds) = dense(&y[l], &y_new[l], &k, l, h, theta);
                    let dtheta = -gap(&s) / (2.0 * (s[0] * ds[0] + s[1] * ds[1]));
                    theta += dtheta;
                    if dtheta.abs() <= 1e-3 * rtol {
                        let s = dense(&y[l], &y_new[l], &k, l, h, theta).0;
                        out[l] = s.iter().all(|v| v.is_finite()).then_some(s);
                        break;
                    }
                }
            }
        }
        t += h;
        y = y_new;
        k[0] = k[6];
        h *= ratio;
    }
    out
}

/// `x^(1/5)` to about 1e-4 for the step controller (`x >= 0` finite): the exponent divided by
/// five in the bits, then two Newton steps (cheaper than `powf`, which the scan felt).
fn fifth_root(x: f64) -> f64 {
    const ONE: u64 = 1023 << 52;
    let mut y = f64::from_bits(x.to_bits() / 5 + ONE / 5 * 4);
    for _ in 0..2 {
        let y2 = y * y;
        y = 0.8 * y + 0.2 * x / (y2 * y2);
    }
    y
}

/// One Dormand-Prince 5(4) step of `h` from each lane of `y`, with `k[0] = f(y)`: the stages
/// into `k` (`k[6] = f(y_new)`, FSAL), the new states into `y_new`, and each lane's RMS error
/// norm at `rtol` (`atol = rtol`, as the crate's DOPRI5) returned.
fn dopri5_step<const L: usize>(
    f: impl Fn([f64; 4]) -> [f64; 4],
    y: &Lanes<L>,
    k: &mut [Lanes<L>; 7],
    y_new: &mut Lanes<L>,
    h: f64,
    rtol: f64,
) -> [f64; L] {
    use crate::integrate::dopri5::*;
    // Stage `j` from the weights of the earlier ones, lane by lane (the lanes' arithmetic is
    // independent, so it overlaps).
    macro_rules! stage {
        ($j:expr; $($a:expr => $i:expr),*) => {
            for l in 0..L {
                let s = core::array::from_fn(|c| y[l][c] + h * (0.0 $(+ $a * k[$i][l][c])*));
                k[$j][l] = f(s);
            }
        };
    }
    stage!(1; A21 => 0);
    stage!(2; A31 => 0, A32 => 1);
    stage!(3; A41 => 0, A42 => 1, A43 => 2);
    stage!(4; A51 => 0, A52 => 1, A53 => 2, A54 => 3);
    stage!(5; A61 => 0, A62 => 1, A63 => 2, A64 => 3, A65 => 4);
    for l in 0..L {
        y_new[l] = core::array::from_fn(|c| {
            y[l][c]
                + h * (A71 * k[0][l][c]
                    + A73 * k[2][l][c]
                    + A74 * k[3][l][c]
                    + A75 * k[4][l][c]
                    + A76 * k[5][l][c])
        });
        k[6][l] = f(y_new[l]);
    }
    core::array::from_fn(|l| {
        let mut sum = 0.0;
        for c in 0..4 {
            let e = h
                * (E1 * k[0][l][c]
                    + E3 * k[2][l][c]
                    + E4 * k[3][l][c]
                    + E5 * k[4][l][c]
                    + E6 * k[5][l][c]
                    + E7 * k[6][l][c]);
            let sc = rtol * (1.0 + y[l][c].abs().max(y_new[l][c].abs()));
            sum += (e / sc) * (e / sc);
        }
        (sum / 4.0).sqrt()
    })
}

/// Lane `l`'s state and its derivative in `theta` at `t0 + theta h` on the step from `y0` to
/// `y1` with stages `k`: DOPRI5's continuous extension (`CONTD5`, as `integrate::dense`).
fn dense<const L: usize>(
    y0: &[f64; 4],
    y1: &[f64; 4],
    k: &[Lanes<L>; 7],
    l: usize,
    h: f64,
    theta: f64,
) -> ([f64; 4], [f64; 4]) {
    use crate::integrate::dopri5::{D1, D3, D4, D5, D6, D7};
    let theta1 = 1.0 - theta;
    let (mut s, mut ds) = ([0.0; 4], [0.0; 4]);
    for c in 0..4 {
        let dy = y1[c] - y0[c];
        let r3 = h * k[0][l][c] - dy;
        let r4 = dy - h * k[6][l][c] - r3;
        let r5 = h
            * (D1 * k[0][l][c]
                + D3 * k[2][l][c]
                + D4 * k[3][l][c]
                + D5 * k[4][l][c]
                + D6 * k[5][l][c]
                + D7 * k[6][l][c]);
        let q = r3 + (r4 + r5 * theta1) * theta;
        let dq = r4 + r5 * (1.0 - 2.0 * theta);
        s[c] = y0[c] * theta1 + y1[c] * theta + q * (theta * theta1);
        ds[c] = dy + q * (1.0 - 2.0 * theta) + dq * (theta * theta1);
    }
    (s, ds)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{reference, rel};

    #[test]
    fn the_loose_scan_finds_the_tight_scans_angle_bit_for_bit() {
        // Touch-down velocities across the paper's range and beyond, at two tolerances: the
        // scan at the caller's tolerance everywhere and the reference's loose scan give the
        // same bracket, so the same root; failures agree in kind. The public solve equals the
        // reference bit for bit above `NEWTON_MAX_RTOL` (Brent on the same cell) and to
        // 1e-10 rad below it (the grid test below covers more).
        let model = Model::PAPER;
        for rtol in [1e-10, 1e-8] {
            assert_eq!(rtol > NEWTON_MAX_RTOL, rtol == 1e-8);
            let opts = StanceOptions {
                rtol,
                ..StanceOptions::default()
            };
            for (vx, vy) in [
                (3.0, -0.5),
                (1.0, -0.2),
                (5.0, -1.0),
                (2.0, -0.05),
                (6.0, -2.0),
                (0.3, -1.5),
            ] {
                let mut ws = Workspace::new();
                let tight = periodic_attack_angle_scanned(vx, vy, &model, &opts, rtol, &mut ws);
                let loose = periodic_attack_angle_scan_reference(vx, vy, &model, &opts, &mut ws);
                let solved = periodic_attack_angle_in(vx, vy, &model, &opts, &mut ws);
                match (&tight, &loose, &solved) {
                    (Ok(a), Ok(b), Ok(c)) => {
                        assert_eq!(a.to_bits(), b.to_bits(), "{vx}, {vy}: {a} vs {b}");
                        if rtol > NEWTON_MAX_RTOL {
                            assert_eq!(a.to_bits(), c.to_bits(), "{vx}, {vy}: {a} vs {c}");
                        } else {
                            assert!((a - c).abs() <= 1e-10, "{vx}, {vy}: {a} vs {c}");
                        }
                    }
                    (Err(a), Err(b), Err(c)) => {
                        assert_eq!(a.kind(), b.kind(), "{vx}, {vy}");
                        assert_eq!(a.kind(), c.kind(), "{vx}, {vy}");
                    }
                    _ => panic!("{vx}, {vy} at {rtol}: {tight:?} vs {loose:?} vs {solved:?}"),
                }
                // And through the cache, twice.
                for _ in 0..2 {
                    let cached = periodic_attack_angle(vx, vy, &model, &opts);
                    assert_eq!(format!("{cached:?}"), format!("{solved:?}"));
                }
            }
        }
    }

    #[test]
    fn the_fast_solve_finds_the_reference_scans_root() {
        // Over touch-down velocities and three models, the fast solve (without its fallback)
        // answers (nearly) everywhere the reference does and equals it to 1e-10 rad (1.3e-12
        // at worst when written); the public solve (with its fallback) equals it too, and its
        // failures agree in kind. The lean scan's error stays well inside its sign margin.
        let models = [
            Model::PAPER,
            Model {
                stiffness: 10_000.0,
                leg_length: 1.05,
                ..Model::PAPER
            },
            Model {
                mass: 80.0,
                stiffness: 30_000.0,
                leg_length: 0.85,
                ..Model::PAPER
            },
        ];
        let opts = StanceOptions::default();
        let mut ws = Workspace::new();
        let (mut fast_answers, mut references) = (0, 0);
        let (mut lean_error, mut coarse_error) = (0.0f64, 0.0f64);
        for model in &models {
            for vx in [1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0] {
                for vy in [-1.2, -0.9, -0.6, -0.5, -0.3, -0.1] {
                    let reference =
                        periodic_attack_angle_scan_reference(vx, vy, model, &opts, &mut ws);
                    // The lean scan's error at every third scan point up to the root.
                    let root = reference.clone().unwrap_or(0.0);
                    for i in (0..=scan_points()).step_by(3) {
                        let theta = scan_angle(i);
                        if theta > root {
                            break;
                        }
                        // (A lean stance in doubt leaves the point to the reference.)
                        let lean = lean_takeoffs([theta], vx, vy, model, LEAN_SCAN_RTOL, 5.0)[0];
                        let coarse =
                            lean_takeoffs([theta], vx, vy, model, LEAN_COARSE_RTOL, 5.0)[0];
                        let td = TouchDown::new(theta, vx, vy, model).unwrap();
                        let Ok(st) = slip_stance(&td, model, &opts, &mut ws) else {
                            continue;
                        };
                        let to = st.takeoff();
                        for (lean, error) in [(lean, &mut lean_error), (coarse, &mut coarse_error)]
                        {
                            if let Some([x, _, vx1, vy1]) = lean {
                                for e in [x - to.x, vx1 - to.vx, vy1 - to.vy] {
                                    *error = error.max(e.abs());
                                }
                            }
                        }
                    }
                    let fast = periodic_attack_angle_fast(vx, vy, model, &opts, &mut ws);
                    let public = periodic_attack_angle_in(vx, vy, model, &opts, &mut ws);
                    let case = format!("{vx}, {vy}, {model:?}: {reference:?} vs {fast:?}");
                    match (&reference, &public) {
                        (Ok(a), Ok(b)) => assert!((a - b).abs() <= 1e-10, "{case}"),
                        (Err(a), Err(b)) => assert_eq!(a.kind(), b.kind(), "{case}"),
                        _ => panic!("{case}"),
                    }
                    if let Ok(a) = reference {
                        references += 1;
                        if let Some(b) = fast {
                            assert!((a - b.unwrap()).abs() <= 1e-10, "{case}");
                            fast_answers += 1;
                        }
                    }
                }
            }
        }
        // The margins are ten times the lean scans' errors, at least.
        assert!(lean_error < LEAN_MARGIN / 10.0, "{lean_error}");
        assert!(coarse_error < LEAN_COARSE_MARGIN / 10.0, "{coarse_error}");
        // The fast path answers (nearly) everywhere the reference finds a gait.
        assert!(references > 100, "{references}");
        assert!(
            fast_answers * 10 >= references * 9,
            "{fast_answers} of {references}"
        );
    }

    #[test]
    fn the_fast_solve_fails_as_the_reference_does() {
        // Failures, the same to the message: no gait (a soft spring; a time limit shorter than
        // any stance), invalid inputs, a spent step budget (a 1e-30 kg body); and a slow steep
        // touch-down whose gait lies at 2 deg.
        let d = StanceOptions::default();
        let soft = Model {
            stiffness: 300.0,
            ..Model::PAPER
        };
        let light = Model {
            mass: 1e-30,
            ..Model::PAPER
        };
        let short = StanceOptions {
            max_time_s: 0.05,
            ..d
        };
        let bad_rtol = StanceOptions { rtol: 1.0, ..d };
        let cases = [
            (3.0, -0.5, soft, d),
            (3.0, -0.5, Model::PAPER, short),
            (0.3, -1.5, Model::PAPER, d),
            (f64::NAN, -0.5, Model::PAPER, d),
            (-1.0, -0.5, Model::PAPER, d),
            (3.0, 0.5, Model::PAPER, d),
            (3.0, -0.5, Model::PAPER, bad_rtol),
            (3.0, -0.5, light, d),
        ];
        let mut ws = Workspace::new();
        for (vx, vy, model, opts) in cases {
            let reference = periodic_attack_angle_scan_reference(vx, vy, &model, &opts, &mut ws);
            let public = periodic_attack_angle_in(vx, vy, &model, &opts, &mut ws);
            match (&reference, &public) {
                (Ok(a), Ok(b)) => assert!((a - b).abs() <= 1e-10, "{vx} {vy}"),
                (Err(a), Err(b)) => {
                    assert_eq!(a.kind(), b.kind(), "{vx} {vy}");
                    assert_eq!(a.to_string(), b.to_string(), "{vx} {vy}");
                }
                _ => panic!("{vx} {vy}: {reference:?} vs {public:?}"),
            }
        }
    }

    #[test]
    fn fifth_root_is_close_enough_for_the_controller() {
        for e in -12..=4 {
            for m in [1.0, 1.7, 3.3, 7.9] {
                let x = m * 10f64.powi(e);
                let r = fifth_root(x);
                assert!(rel(r, x.powf(0.2)) < 1e-3, "{x}: {r}");
            }
        }
    }

    /// Total SLIP energy: kinetic + gravitational + spring, J.
    fn slip_energy(model: &Model, p: &StancePoint) -> f64 {
        let spring = model.stiffness * (model.leg_length - p.r).powi(2) / 2.0;
        crate::stance::energy(model, p.y, p.xd, p.yd) + spring
    }

    #[test]
    fn periodic_gait_matches_table_1_and_its_closed_forms() {
        let (td, model) = reference();
        // docs/model.md: theta0 ~= 17.83 deg.
        assert!(
            (td.theta0.to_degrees() - 17.83).abs() < 5e-3,
            "{}",
            td.theta0.to_degrees()
        );
        let mut ws = Workspace::new();
        let mut st = slip_stance(&td, &model, &StanceOptions::default(), &mut ws).unwrap();
        assert!(st.periodic());
        let to = st.takeoff();
        assert!(to.mirrors(&td, 1e-9), "{to:?}");
        let m = st.metrics().unwrap();
        // Table 1, force-actuated SLIP: 0 N, 1463 N, 0.1999 s.
        assert!(m.start_force_n.abs() < 1e-9, "{m:?}");
        assert!(rel(m.max_force_n, 1463.0) < 5e-3, "{m:?}");
        assert!(rel(m.stance_time_s, 0.1999) < 5e-3, "{m:?}");
        // Symmetric: the maximum is at mid-stance.
        assert!(rel(m.mid_force_n, m.max_force_n) < 1e-12, "{m:?}");
        assert!((m.mid_time_s - m.max_force_time_s).abs() < 1e-9);
        assert!((2.0 * m.mid_time_s - m.stance_time_s).abs() < 1e-9);
        assert_eq!(m.profile, crate::metrics::Profile::SingleHump);
        // Spring energy in and out: W = Fmax^2 / K.
        let w = m.max_force_n.powi(2) / model.stiffness;
        assert!(rel(m.work_j, w) < 1e-8, "{} vs {w}", m.work_j);
        assert!(
            rel(m.work_quadrature_j, w) < 1e-8,
            "{} vs {w}",
            m.work_quadrature_j
        );
        assert!(m.signed_work_j.abs() < 1e-8 * m.work_j);
    }

    #[test]
    fn slip_conserves_energy() {
        let (td, model) = reference();
        let mut ws = Workspace::new();
        for theta in [td.theta0, 0.25, 0.4] {
            let td = TouchDown::new(theta, 3.0, -0.5, &model).unwrap();
            let st = slip_stance(&td, &model, &StanceOptions::default(), &mut ws).unwrap();
            let e0 = slip_energy(&model, &st.point(0.0));
            let t_end = st.stance_time_s();
            for k in 1..=20 {
                let e = slip_energy(&model, &st.point(t_end * k as f64 / 20.0));
                assert!(rel(e, e0) < 1e-9, "theta {theta}: {e} vs {e0}");
            }
            let to = st.takeoff();
            let e_to = crate::stance::energy(&model, to.y, to.vx, to.vy);
            assert!(rel(e_to, e0) < 1e-9);
        }
    }

    #[test]
    fn other_angles_are_not_periodic_and_fly_from_their_takeoff() {
        let (_, model) = reference();
        let td = TouchDown::new(20f64.to_radians(), 3.0, -0.5, &model).unwrap();
        let mut ws = Workspace::new();
        let mut st = slip_stance(&td, &model, &StanceOptions::default(), &mut ws).unwrap();
        assert!(!st.periodic());
        let m = st.metrics().unwrap();
        assert!(rel(m.work_j, m.max_force_n.powi(2) / model.stiffness) < 1e-8);
        let to = st.takeoff();
        let fl = crate::flight::from_takeoff(&to, td.theta0, 0.0, &model).unwrap();
        assert!(fl.time_s > 0.0 && fl.step_length_m > 0.0, "{fl:?}");
    }

    #[test]
    fn the_backward_root_is_not_the_periodic_gait() {
        let (td, model) = reference();
        // Near 65 deg vy(take-off) + vy0 vanishes too, but the body bounces backwards.
        let mut ws = Workspace::new();
        let opts = StanceOptions::default();
        let lo = TouchDown::new(64f64.to_radians(), 3.0, -0.5, &model).unwrap();
        let hi = TouchDown::new(67f64.to_radians(), 3.0, -0.5, &model).unwrap();
        let h_lo = slip_stance(&lo, &model, &opts, &mut ws).unwrap().takeoff();
        let h_hi = slip_stance(&hi, &model, &opts, &mut ws).unwrap().takeoff();
        assert!((h_lo.vy - 0.5) * (h_hi.vy - 0.5) < 0.0 && h_lo.vx < 0.0 && h_hi.vx < 0.0);
        let theta = periodic_attack_angle(3.0, -0.5, &model, &opts).unwrap();
        assert_eq!(theta, td.theta0);
    }

    #[test]
    fn no_periodic_gait_on_a_soft_spring() {
        // m g / K > r0: the body sinks to the ground at every attack angle.
        let model = Model {
            stiffness: 300.0,
            ..Model::PAPER
        };
        let e = periodic_attack_angle(3.0, -0.5, &model, &StanceOptions::default()).unwrap_err();
        assert_eq!(e.kind(), "no-periodic-gait", "{e}");
        assert!(e.to_string().contains("(3, -0.5) m/s"), "{e}");
        let e = periodic_attack_angle(f64::NAN, -0.5, &model, &StanceOptions::default());
        assert_eq!(e.unwrap_err().kind(), "invalid-input");
    }
}
