//! The 3D stance planned in time (docs/model.md "The stance in 3D"): the horizontal motion
//! `(x, z)` is central about the foot, `x'' = lambda x`, `z'' = lambda z`, with `lambda = F /
//! (m |r|)` from the path `y = p(rho)`:
//!
//! ```text
//! lambda (p - rho p') = g + q |v_h|^2 + (p'' - q) rhod^2,   q = p'(rho) / rho,
//! ```
//!
//! (the model's `P(s)`, `s = rho^2` form multiplied out: `2 P' = q`, `4 P'' rho^2 = p'' - q`),
//! regular through the foot (`q -> p''(0)` and `(p'' - q) rhod^2 -> 0` as `rho -> 0`), so the
//! planar stance at `h = 0` is its special case.
//!
//! State `[x, z, xd, zd, Ws, Jy, Jx, Jz, Ix]`: the signed leg work and the impulse and `∫x dt`
//! quadratures. Events, in index order: 0 the end (`rho` back at `rho0`, rising), 1 the path
//! singular (`p - rho p' = 0`), 2 the leg force below its threshold, 3 the leg over-length,
//! 4 the closest approach (`x xd + z zd` rising through 0, not terminal), 5 a sign change of
//! the leg power (not terminal: the positive work `∫|F rd| dt` is the signed work split there).

use super::touchdown::SpaceTouchDown;
use crate::flight::TakeOff;
use crate::integrate::{Direction, EventSpec, RungeKutta, Tolerance};
use crate::metrics::{Extremum, HUMP_THRESHOLD, Profile, StancePoint, count_humps};
use crate::model::{FittedPath, Model, StanceEnd};
use crate::optimize::{maximize_bounded, minimize_bounded};
use crate::stance::{
    OVER_LENGTH_TOLERANCE, Sampling, SeriesRow, StanceError, StanceOptions, Workspace,
    force_threshold_at, integration_failed, solve_to_end, spaced_times,
};
use crate::verify::{CHECKS_PER_STEP, Verification};
use nalgebra::SVector;

/// Width of the 3D stance state.
const STATE: usize = crate::stance::SPACE_STATE;
type State = SVector<f64, STATE>;

const EV_END: usize = 0;
const EV_SINGULAR: usize = 1;
const EV_FORCE_NEGATIVE: usize = 2;
const EV_CLOSEST: usize = 4;
const EV_POWER: usize = 5;

/// Samples of the force, power and friction ratio per integrator step for the maxima (each
/// then refined by Brent's method on the dense output).
const SAMPLES_PER_STEP: usize = 8;

/// The COM and the leg at one state: what the right-hand side, the events and the metrics read.
#[derive(Clone, Copy, Debug)]
struct Kin {
    rho: f64,
    y: f64,
    yd: f64,
    /// `p - rho p'`, m.
    denom: f64,
    /// `F / r`, N/m.
    force_per_length: f64,
    force: f64,
    r: f64,
    /// `x xd + z zd = rho rhod`, m^2/s.
    sdot: f64,
}

impl Kin {
    fn power(&self) -> f64 {
        // F rd = (F / r) (r . v).
        self.force_per_length * (self.sdot + self.y * self.yd)
    }
}

fn kin<F: FittedPath>(fam: &F, m: &Model, s: &State) -> Kin {
    let (x, z, xd, zd) = (s[0], s[1], s[2], s[3]);
    let rho = x.hypot(z);
    let p = fam.path(rho);
    let sdot = x * xd + z * zd;
    let vh2 = xd * xd + zd * zd;
    // At rho = 0 exactly (only on the planar limit's mid-stance) q is p''(0) and the radial
    // term vanishes with p'' - q.
    let (q, rhod2) = if rho > 0.0 {
        let rhod = sdot / rho;
        (p.dy / rho, rhod * rhod)
    } else {
        (p.d2y, vh2)
    };
    let denom = p.y - rho * p.dy;
    let lambda = (m.gravity + q * vh2 + (p.d2y - q) * rhod2) / denom;
    let r = (rho * rho + p.y * p.y).sqrt();
    Kin {
        rho,
        y: p.y,
        yd: q * sdot,
        denom,
        force_per_length: m.mass * lambda,
        force: m.mass * lambda * r,
        r,
        sdot,
    }
}

/// The kinematics at the metrics' sample times.
struct Samples {
    times: Vec<f64>,
    kin: Vec<Kin>,
}

/// The take-off (or any) state of a 3D stance, foot at the origin. SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpaceTakeOff {
    /// Stance time, s.
    pub t: f64,
    /// COM position relative to the foot, m.
    pub x: f64,
    /// COM height, m.
    pub y: f64,
    /// Lateral COM position, m.
    pub z: f64,
    /// COM velocity, m/s.
    pub vx: f64,
    /// Vertical COM velocity, m/s.
    pub vy: f64,
    /// Lateral COM velocity, m/s.
    pub vz: f64,
}

impl SpaceTakeOff {
    /// The planar components (`x`, `y`, `vx`, `vy`), as a planar flight reads them.
    pub fn planar(&self) -> TakeOff {
        TakeOff {
            t: self.t,
            x: self.x,
            y: self.y,
            vx: self.vx,
            vy: self.vy,
        }
    }

    /// `h = x zd - z xd`, m^2/s.
    pub fn h(&self) -> f64 {
        self.x * self.vz - self.z * self.vx
    }
}

/// From touch-down to take-off: the change of the mechanical energy `m (|v|^2 / 2 + g y)`, J,
/// and of the planar angular momentum `m (x yd - y xd)` about the lateral axis through the
/// foot, kg m^2/s.
pub(super) fn changes(td: &SpaceTouchDown, to: &SpaceTakeOff, m: &Model) -> (f64, f64) {
    let e = |y: f64, vx: f64, vy: f64, vz: f64| {
        m.mass * (0.5 * (vx * vx + vy * vy + vz * vz) + m.gravity * y)
    };
    let h = |x: f64, y: f64, vx: f64, vy: f64| m.mass * (x * vy - y * vx);
    (
        e(to.y, to.vx, to.vy, to.vz) - e(td.y0, td.vx0, td.vy0, td.vz0),
        h(to.x, to.y, to.vx, to.vy) - h(td.x0, td.y0, td.vx0, td.vy0),
    )
}

/// A 3D stance's numbers, in the planar stance's vocabulary where it carries over. SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpaceMeasured {
    /// Leg force at touch-down, N.
    pub start_force_n: f64,
    /// At the closest approach to the foot.
    pub mid_force_n: f64,
    /// The largest leg force, N, and when, s.
    pub max_force_n: f64,
    #[allow(missing_docs)]
    pub max_force_time_s: f64,
    /// Leg force at take-off, N.
    pub end_force_n: f64,
    /// Stance time, s.
    pub stance_time_s: f64,
    /// Time of the closest approach, s.
    pub mid_time_s: f64,
    /// `W = ∫|F rd| dt`, J.
    pub work_j: f64,
    /// `∫F rd dt`, J.
    pub signed_work_j: f64,
    /// `E1 - E0` in 3D, J.
    pub energy_change_j: f64,
    /// The change of `m (x yd - y xd)` (the planar angular momentum, about the lateral axis
    /// through the foot), kg m^2/s.
    pub angular_momentum_change: f64,
    /// `∫x dt`, m s.
    pub x_time_integral_m_s: f64,
    /// Interior maxima of the force and the profile they make.
    pub humps: usize,
    #[allow(missing_docs)]
    pub profile: Profile,
    /// The largest leg power `F rd`, W.
    pub peak_power_w: f64,
    /// Largest `|F_h| / F_y = rho / y`.
    pub max_friction_ratio: f64,
    /// `∫F y/r dt`, `∫F x/r dt`, `∫F z/r dt`, N s.
    pub vertical_impulse_ns: f64,
    #[allow(missing_docs)]
    pub horizontal_impulse_ns: f64,
    #[allow(missing_docs)]
    pub lateral_impulse_ns: f64,
    /// The take-off state.
    pub takeoff: SpaceTakeOff,
    /// The closest approach to the foot, m.
    pub rho_min_m: f64,
    /// The azimuth swept about the foot, rad, with the sign of `h` (`None` where `h = 0`: the
    /// COM passes over the foot, where the azimuth is undefined).
    pub dpsi_rad: Option<f64>,
    /// `h` at touch-down, m^2/s.
    pub h_m2ps: f64,
    /// `h` at take-off minus `h` at touch-down, m^2/s (0 in exact arithmetic).
    pub h_change_m2ps: f64,
}

/// What the 3D gait reads off a planned 3D stance, whichever planner made it: the time
/// planner's [`SpaceStance`] and the planner in `rho`'s [`super::radial::RadialStance`]
/// (`crate::gait` is written once over it, as over [`crate::stance::PlannedStance`] in the
/// plane; the knee reads either through [`crate::leg::LegStance`]).
pub trait PlannedSpaceStance: crate::leg::LegStance {
    /// Stance time, s.
    fn stance_time_s(&self) -> f64;
    /// The stance's numbers.
    fn metrics(&self) -> Result<SpaceMeasured, StanceError>;
    /// The series' rows (the planar columns and `z`, `zd`, `F z / r`).
    fn series(&self, sampling: Sampling) -> Vec<SeriesRow>;
    /// The planned force replayed through the 3D forward dynamics (`replay`).
    fn verify(&mut self) -> Result<Verification, StanceError>;
    /// The spectral solve's degree (`None` for the time planner).
    fn spectral_degree(&self) -> Option<usize> {
        None
    }
}

impl<F: FittedPath> PlannedSpaceStance for SpaceStance<'_, F> {
    fn stance_time_s(&self) -> f64 {
        SpaceStance::stance_time_s(self)
    }
    fn metrics(&self) -> Result<SpaceMeasured, StanceError> {
        SpaceStance::metrics(self)
    }
    fn series(&self, sampling: Sampling) -> Vec<SeriesRow> {
        SpaceStance::series(self, sampling)
    }
    fn verify(&mut self) -> Result<Verification, StanceError> {
        SpaceStance::verify(self)
    }
}

/// A planned 3D stance: the family, the touch-down and the dense output in the workspace.
pub struct SpaceStance<'a, F: FittedPath> {
    fam: F,
    model: Model,
    td: SpaceTouchDown,
    rtol: f64,
    t_end: f64,
    end: State,
    t_mid: f64,
    mid: State,
    ws: &'a mut Workspace,
}

/// Integrates the 3D stance of a fitted even family from the touch-down until `rho` is back at
/// `rho0` (the family fitted at [`SpaceTouchDown::fit_frame`]).
pub fn plan<'a, F: FittedPath>(
    family: &F,
    td: &SpaceTouchDown,
    model: &Model,
    opts: &StanceOptions,
    ws: &'a mut Workspace,
) -> Result<SpaceStance<'a, F>, StanceError> {
    if family.end() != StanceEnd::MirrorPoint {
        return Err(StanceError::InvalidInput {
            what: "stance end (a 3D stance needs a family that ends at the mirror point)",
            value: f64::NAN,
        });
    }
    let fam = *family;
    let m = *model;
    let (fit_td, _) = td.fit_frame(model);
    let f_min = -force_threshold_at(opts.rtol, &m, &fit_td);
    let r_max = m.leg_length * (1.0 + OVER_LENGTH_TOLERANCE);
    let y0 = State::from([td.x0, td.z0, td.vx0, td.vz0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let k0 = kin(&fam, &m, &y0);
    if !(k0.denom.is_finite() && k0.denom > 0.0 && k0.force.is_finite()) {
        return Err(StanceError::SingularPath {
            t_s: 0.0,
            x_m: td.x0,
        });
    }
    if k0.force < f_min {
        return Err(StanceError::LegForceNegative {
            t_s: 0.0,
            force_n: k0.force,
        });
    }
    let rho0_sq = td.rho0 * td.rho0;
    let rhs = move |_t: f64, s: &State| -> State {
        let k = kin(&fam, &m, s);
        let fr = k.force_per_length;
        let lambda = fr / m.mass;
        State::from([
            s[2],
            s[3],
            lambda * s[0],
            lambda * s[1],
            k.power(),
            fr * k.y,
            fr * s[0],
            fr * s[1],
            s[0],
        ])
    };
    let events = move |_t: f64, s: &State| -> [f64; 6] {
        let k = kin(&fam, &m, s);
        [
            (s[0] * s[0] + s[1] * s[1]) - rho0_sq,
            k.denom,
            k.force - f_min,
            k.r - r_max,
            k.sdot,
            k.power(),
        ]
    };
    let spec = |direction, terminal| EventSpec {
        direction,
        terminal,
    };
    let specs = [
        spec(Direction::Rising, true),
        spec(Direction::Either, true),
        spec(Direction::Falling, true),
        spec(Direction::Rising, true),
        spec(Direction::Rising, false),
        spec(Direction::Either, false),
    ];
    let mut mask = [true; STATE];
    // Quadratures ride on the steps of the motion (as in the planar time planner).
    for m in mask.iter_mut().skip(4) {
        *m = false;
    }
    let hit = solve_to_end(&mut ws.space, opts, mask, rhs, y0, events, &specs)?;
    let k = kin(&fam, &m, &hit.y);
    match hit.index {
        EV_END => {}
        EV_SINGULAR => {
            return Err(StanceError::SingularPath {
                t_s: hit.t,
                x_m: k.rho,
            });
        }
        EV_FORCE_NEGATIVE => {
            return Err(StanceError::LegForceNegative {
                t_s: hit.t,
                force_n: k.force,
            });
        }
        _ => {
            return Err(StanceError::LegOverLength {
                t_s: hit.t,
                length_m: k.r,
                r0_m: m.leg_length,
            });
        }
    }
    let Some(mid) = ws
        .space
        .events()
        .iter()
        .find(|h| h.index == EV_CLOSEST)
        .copied()
    else {
        return Err(StanceError::EndsBeforeMidStance {
            t_s: hit.t,
            x_m: hit.y[0],
        });
    };
    // The COM must still move forward past the foot: a closest approach where the
    // horizontal velocity has turned back is the body stopping and falling back (the planar
    // stance's `xd` reaching 0).
    if mid.y[2] * td.vx0 + mid.y[3] * td.vz0 <= 0.0 {
        return Err(StanceError::StopsBeforeMidStance {
            t_s: mid.t,
            x_m: mid.y[0],
            past_mid: false,
        });
    }
    Ok(SpaceStance {
        fam,
        model: m,
        td: *td,
        rtol: opts.rtol,
        t_end: hit.t,
        end: hit.y,
        t_mid: mid.t,
        mid: mid.y,
        ws,
    })
}

/// Plans and measures: [`plan`] then [`SpaceStance::metrics`].
pub fn measure<F: FittedPath>(
    family: &F,
    td: &SpaceTouchDown,
    model: &Model,
    opts: &StanceOptions,
    ws: &mut Workspace,
) -> Result<SpaceMeasured, StanceError> {
    plan(family, td, model, opts, ws)?.metrics()
}

impl<F: FittedPath> SpaceStance<'_, F> {
    /// Stance time, s.
    pub fn stance_time_s(&self) -> f64 {
        self.t_end
    }

    fn state(&self, t: f64) -> State {
        self.ws.space.dense().eval(t)
    }

    fn kin_at(&self, t: f64) -> Kin {
        kin(&self.fam, &self.model, &self.state(t))
    }

    /// The stance seen along the leg, as the knee sees it ([`crate::leg::LegStance`]): at time
    /// `t` a planar point at the horizontal distance `rho` and height `y`, whose leg length
    /// `r = |(x, y, z)|`, its rate `rd = (x xd + y yd + z zd) / r` and force `F` are the 3D
    /// stance's own.
    fn leg_point(&self, t: f64) -> StancePoint {
        let t = t.clamp(0.0, self.t_end);
        let k = self.kin_at(t);
        // rho * rhod = x xd + z zd (0 at rho = 0, where rhod itself has no value).
        let rhod = if k.rho > 0.0 { k.sdot / k.rho } else { 0.0 };
        StancePoint::new(t, k.rho, k.y, rhod, k.yd, k.force)
    }

    /// The state's kinematics at [`SAMPLES_PER_STEP`] points per integrator step, computed once
    /// for every maximum and extremum the metrics locate.
    fn samples(&self) -> Samples {
        let dense = self.ws.space.dense();
        let mut times = Vec::with_capacity(1 + SAMPLES_PER_STEP * dense.steps.len());
        times.push(0.0);
        for step in dense.steps {
            let span = step.t1() - step.t0;
            for k in 1..=SAMPLES_PER_STEP {
                times.push(step.t0 + span * (k as f64 / SAMPLES_PER_STEP as f64));
            }
        }
        if let Some(last) = times.last_mut() {
            *last = self.t_end;
        }
        let kin = times.iter().map(|&t| self.kin_at(t)).collect();
        Samples { times, kin }
    }

    /// The largest value of `f` over the stance: the best sample, refined by Brent's method
    /// between its neighbours; `(t, value)`.
    fn maximum(&self, s: &Samples, f: impl Fn(&Kin) -> f64) -> (f64, f64) {
        let (i, best) =
            s.kin
                .iter()
                .map(&f)
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |best, (i, v)| {
                    if v > best.1 { (i, v) } else { best }
                });
        let times = &s.times;
        let (lo, hi) = (
            times[i.saturating_sub(1)],
            times[(i + 1).min(times.len() - 1)],
        );
        if hi - lo <= 0.0 {
            return (times[i], best);
        }
        match maximize_bounded(|t| f(&self.kin_at(t)), lo, hi, 1e-13 * self.t_end) {
            Ok(m) if m.f > best => (m.x, m.f),
            _ => (times[i], best),
        }
    }

    /// The interior extrema of the force, refined on the dense output, in time order.
    fn force_extrema(&self, s: &Samples) -> Vec<Extremum> {
        let (times, kin) = (&s.times, &s.kin);
        let mut out = Vec::new();
        for i in 1..times.len().saturating_sub(1) {
            let (a, b, c) = (kin[i - 1].force, kin[i].force, kin[i + 1].force);
            let is_max = b > a && b >= c;
            let is_min = b < a && b <= c;
            if !(is_max || is_min) {
                continue;
            }
            let (lo, hi) = (times[i - 1], times[i + 1]);
            let force = |t: f64| self.kin_at(t).force;
            let refined = if is_max {
                maximize_bounded(force, lo, hi, 1e-13 * self.t_end).map(|m| (m.x, m.f))
            } else {
                minimize_bounded(force, lo, hi, 1e-13 * self.t_end).map(|m| (m.x, m.f))
            };
            let (t, force) = refined.unwrap_or((times[i], b));
            out.push(Extremum { t, force, is_max });
        }
        out
    }

    /// The take-off state.
    pub fn takeoff(&self) -> SpaceTakeOff {
        self.point_state(self.t_end, &self.end)
    }

    fn point_state(&self, t: f64, s: &State) -> SpaceTakeOff {
        let k = kin(&self.fam, &self.model, s);
        SpaceTakeOff {
            t,
            x: s[0],
            y: k.y,
            z: s[1],
            vx: s[2],
            vy: k.yd,
            vz: s[3],
        }
    }

    /// The stance's numbers (docs/model.md "The stance in 3D", "Events and metrics").
    pub fn metrics(&self) -> Result<SpaceMeasured, StanceError> {
        let m = &self.model;
        let td = &self.td;
        let k0 = kin(&self.fam, m, &self.ws.space.dense().eval(0.0));
        let k_end = kin(&self.fam, m, &self.end);
        let k_mid = kin(&self.fam, m, &self.mid);
        // The positive work: the signed work split at the located sign changes of the power.
        let mut cuts: Vec<(f64, f64)> = vec![(0.0, 0.0)];
        for e in self.ws.space.events() {
            if e.index == EV_POWER && e.t > 0.0 && e.t < self.t_end {
                cuts.push((e.t, e.y[4]));
            }
        }
        cuts.push((self.t_end, self.end[4]));
        let work_j: f64 = cuts.windows(2).map(|w| (w[1].1 - w[0].1).abs()).sum();
        let samples = self.samples();
        let (t_max, max_force) = self.maximum(&samples, |k| k.force);
        let (_, peak_power) = self.maximum(&samples, |k| k.power());
        let (_, friction) = self.maximum(&samples, |k| k.rho / k.y);
        let mut extrema = self.force_extrema(&samples);
        let humps = count_humps(
            k0.force,
            &mut extrema,
            k_end.force,
            HUMP_THRESHOLD * m.weight(),
        );
        let to = self.takeoff();
        let (energy_change, dh_planar) = changes(td, &to, m);
        // The sweep is symmetric about the closest approach: twice the angle from the
        // touch-down's horizontal position to the closest one.
        let dpsi = (td.h != 0.0).then(|| {
            let (ax, az) = (td.x0, td.z0);
            let (bx, bz) = (self.mid[0], self.mid[1]);
            2.0 * (ax * bz - az * bx).atan2(ax * bx + az * bz)
        });
        let metrics = SpaceMeasured {
            start_force_n: k0.force,
            mid_force_n: k_mid.force,
            max_force_n: max_force,
            max_force_time_s: t_max,
            end_force_n: k_end.force,
            stance_time_s: self.t_end,
            mid_time_s: self.t_mid,
            work_j,
            signed_work_j: self.end[4],
            energy_change_j: energy_change,
            angular_momentum_change: dh_planar,
            x_time_integral_m_s: self.end[8],
            humps,
            profile: Profile::from_humps(humps),
            peak_power_w: peak_power,
            max_friction_ratio: friction,
            vertical_impulse_ns: self.end[5],
            horizontal_impulse_ns: self.end[6],
            lateral_impulse_ns: self.end[7],
            takeoff: to,
            rho_min_m: k_mid.rho,
            dpsi_rad: dpsi,
            h_m2ps: td.h,
            h_change_m2ps: to.h() - td.h,
        };
        Ok(metrics)
    }

    /// The stance series (the planar columns and `z`, `zd`, `F z / r`).
    pub fn series(&self, sampling: Sampling) -> Vec<SeriesRow> {
        let mut times = Vec::new();
        match sampling {
            Sampling::Steps => {
                times.push(0.0);
                times.extend(self.ws.space.dense().steps.iter().map(|s| s.t1()));
            }
            Sampling::Spacing(dt) => spaced_times(0.0, self.t_end, dt, |t| times.push(t)),
        }
        times
            .into_iter()
            .map(|t| {
                let s = self.state(t.min(self.t_end));
                let k = kin(&self.fam, &self.model, &s);
                let fr = k.force_per_length;
                SeriesRow {
                    t,
                    x: s[0],
                    y: k.y,
                    xd: s[2],
                    yd: k.yd,
                    force: k.force,
                    fx: fr * s[0],
                    fy: fr * k.y,
                    power: k.power(),
                    z: s[1],
                    zd: s[3],
                    fz: fr * s[1],
                }
            })
            .collect()
    }

    /// The planned force replayed through the 3D forward dynamics from the touch-down
    /// (`replay`).
    pub fn verify(&mut self) -> Result<Verification, StanceError> {
        let (fam, model) = (self.fam, self.model);
        let plan = self.ws.space.dense();
        let planned = |t: f64| {
            let s = plan.eval(t);
            let k = kin(&fam, &model, &s);
            ([s[0], k.y, s[1]], k.force)
        };
        replay(
            &mut self.ws.space_forward,
            &self.td,
            &model,
            self.rtol,
            self.t_end,
            planned,
        )
    }
}

/// The planned force replayed through the 3D forward dynamics `m r'' = F r / |r| - m g e_y`
/// from the touch-down (docs/model.md "Verification"), whichever planner made the plan:
/// `planned(t)` is the planned COM `(x, y, z)` and leg force at `t`. The largest distance from
/// the planned COM at every forward step end and [`CHECKS_PER_STEP`]` - 1` points inside.
pub(super) fn replay(
    forward: &mut RungeKutta<6>,
    td: &SpaceTouchDown,
    model: &Model,
    rtol: f64,
    t_end: f64,
    planned: impl Fn(f64) -> ([f64; 3], f64),
) -> Result<Verification, StanceError> {
    let (g, mass) = (model.gravity, model.mass);
    let rhs = |t: f64, s: &SVector<f64, 6>| {
        let r = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
        let a = planned(t).1 / (mass * r);
        SVector::<f64, 6>::new(s[3], s[4], s[5], a * s[0], a * s[1] - g, a * s[2])
    };
    let no_events = |_: f64, _: &SVector<f64, 6>| -> [f64; 0] { [] };
    let specs: [EventSpec; 0] = [];
    let start = SVector::<f64, 6>::new(td.x0, td.y0, td.z0, td.vx0, td.vy0, td.vz0);
    forward
        .solve(
            Tolerance::new(rtol),
            rhs,
            0.0,
            start,
            t_end,
            no_events,
            &specs,
        )
        .map_err(integration_failed)?;
    let mut worst = (0.0f64, 0.0f64);
    let mut checks = 0usize;
    for step in forward.dense().steps {
        let span = step.t1() - step.t0;
        for k in 1..=CHECKS_PER_STEP {
            let t = step.t0 + span * (k as f64 / CHECKS_PER_STEP as f64);
            let sim = step.eval(t);
            let (p, _) = planned(t);
            let e = ((sim[0] - p[0]).powi(2) + (sim[1] - p[1]).powi(2) + (sim[2] - p[2]).powi(2))
                .sqrt();
            checks += 1;
            if e.is_nan() || e > worst.0 {
                worst = (if e.is_nan() { f64::INFINITY } else { e }, t);
            }
        }
    }
    Ok(Verification {
        max_error_m: worst.0,
        at_t_s: worst.1,
        checks,
        stats: forward.stats(),
    })
}

/// What a 3D gait reports beyond the planar report's fields (`crate::gait::Gait::space`).
/// SI units, angles in rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpaceReport {
    /// The lateral touch-down velocity, m/s.
    pub vz0_mps: f64,
    /// The foot azimuth, rad.
    pub foot_azimuth_rad: f64,
    /// The take-off state, foot at the origin.
    pub takeoff: SpaceTakeOff,
    /// The azimuth swept about the foot, rad (`None` where `h = 0`).
    pub dpsi_rad: Option<f64>,
    /// The closest approach to the foot, m.
    pub rho_min_m: f64,
    /// `h`, m^2/s.
    pub h_m2ps: f64,
    /// `h1 - h0`, m^2/s.
    pub h_change_m2ps: f64,
    /// `∫F z/r dt`, N s.
    pub lateral_impulse_ns: f64,
    /// Time of the closest approach, s.
    pub mid_time_s: f64,
    /// The COM's horizontal displacement from this touch-down to the next, `(dx, dz)`, m
    /// (NaN where the flight does not land).
    pub step_displacement_m: (f64, f64),
}

/// The knee reads the 3D stance in time, at the integrator's step ends (docs/model.md "A
/// robot's leg and its limits": the leg's length, rate and force are all it needs).
impl<F: FittedPath> crate::leg::LegStance for SpaceStance<'_, F> {
    fn leg_nodes(&self, visit: &mut dyn FnMut(StancePoint)) {
        visit(self.leg_point(0.0));
        for step in self.ws.space.dense().steps {
            visit(self.leg_point(step.t1()));
        }
    }
    fn leg_coordinate(&self, p: &StancePoint) -> f64 {
        p.t
    }
    fn leg_point_at(&self, c: f64) -> StancePoint {
        self.leg_point(c)
    }
}
