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
/// sweep at one speed solves it once), and the scan runs at a loose tolerance
/// ([`SCAN_RTOL`]) where the residual's sign is beyond doubt; see [`periodic_attack_angle_in`].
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

/// [`periodic_attack_angle`] in a given workspace, without the cache. The scan's cells and the
/// refinement's bracket are those of a scan at the caller's tolerance: a loose stance decides a
/// scan point's sign only where it takes off forward, its residual at least
/// [`SCAN_SIGN_MARGIN`] from zero and the take-off at least that far from backward (a stance
/// at the caller's tolerance decides otherwise), so the bracketing cell, and with it the root
/// Brent finds from its ends at the caller's tolerance, are the same bit for bit (a test
/// compares them with the scan at the caller's tolerance). Where the loose scan finds no root,
/// the scan at the caller's tolerance gives the answer (no periodic gait, or a spent step
/// budget).
pub fn periodic_attack_angle_in(
    vx0: f64,
    vy0: f64,
    model: &Model,
    opts: &StanceOptions,
    ws: &mut Workspace,
) -> Result<f64, SlipError> {
    periodic_attack_angle_scanned(vx0, vy0, model, opts, SCAN_RTOL.max(opts.rtol), ws)
}

fn periodic_attack_angle_scanned(
    vx0: f64,
    vy0: f64,
    model: &Model,
    opts: &StanceOptions,
    scan_rtol: f64,
    ws: &mut Workspace,
) -> Result<f64, SlipError> {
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
    opts.check().map_err(from_stance_error)?;
    let loose = StanceOptions {
        rtol: scan_rtol,
        ..*opts
    };
    // vy(take-off) + vy0 where the take-off is forward; None elsewhere or on failure. A spent
    // step budget ends the search (the same budget would be spent at the next angles). With
    // `margin`, a value nearer than it to a sign change (of the residual, or of the take-off's
    // direction) is `Err(())`: not to be trusted at that tolerance.
    let mut spent = None;
    let mut residual =
        |theta: f64, o: &StanceOptions, margin: f64| -> Result<Option<(f64, bool)>, ()> {
            if spent.is_some() {
                return Ok(None);
            }
            let Ok(td) = TouchDown::new(theta, vx0, vy0, model) else {
                return Ok(None);
            };
            let st = match slip_stance(&td, model, o, ws) {
                Ok(st) => st,
                Err(_) if margin > 0.0 => return Err(()),
                Err(e) => {
                    if e.kind() == "step-budget-exhausted" {
                        spent = Some(e);
                    }
                    return Ok(None);
                }
            };
            let to = st.takeoff();
            let h = to.vy + vy0;
            if margin > 0.0
                && (h.abs() < margin || to.vx.abs() < margin || to.x.abs() < margin * 1e-3)
            {
                return Err(());
            }
            Ok((to.vx > 0.0 && to.x > 0.0).then(|| (h, st.periodic())))
        };
    let n = ((SCAN_END_DEG - SCAN_START_DEG) / SCAN_STEP_DEG).round() as usize;
    let mut prev: Option<(f64, f64)> = None;
    for i in 0..=n {
        let theta = (SCAN_START_DEG + i as f64 * SCAN_STEP_DEG).to_radians();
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{reference, rel};

    #[test]
    fn the_loose_scan_finds_the_tight_scans_angle_bit_for_bit() {
        // Touch-down velocities across the paper's range and beyond, at two tolerances: the
        // scan at the caller's tolerance everywhere (the reference) and the loose scan give
        // the same bracket, so the same root; failures agree in kind.
        let model = Model::PAPER;
        for rtol in [1e-10, 1e-8] {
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
                let fast = periodic_attack_angle_in(vx, vy, &model, &opts, &mut ws);
                match (&tight, &fast) {
                    (Ok(a), Ok(b)) => {
                        assert_eq!(a.to_bits(), b.to_bits(), "{vx}, {vy}: {a} vs {b}")
                    }
                    (Err(a), Err(b)) => assert_eq!(a.kind(), b.kind(), "{vx}, {vy}"),
                    _ => panic!("{vx}, {vy} at {rtol}: {tight:?} vs {fast:?}"),
                }
                // And through the cache, twice.
                for _ in 0..2 {
                    let cached = periodic_attack_angle(vx, vy, &model, &opts);
                    assert_eq!(format!("{cached:?}"), format!("{fast:?}"));
                }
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
