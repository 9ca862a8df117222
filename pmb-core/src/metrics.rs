//! Gait metrics from a stance's dense output, located by root finding on the interpolant
//! rather than read off samples (docs/model.md "Flight, step and cost of transport", "Events and
//! metrics: the traps").
//!
//! - Maximum force: the largest of the end values and the interior roots of `dF/dt`, found by
//!   a scan of every integrator step at [`SCAN_PER_STEP`] points followed by Brent on each
//!   sign change.
//! - Humps: interior local maxima of `F(t)` that stand more than [`HUMP_THRESHOLD`] `m g`
//!   above the deepest dip between them and their neighbour ([`count_humps`]).
//! - Peak leg power `max |F rd|` and the friction ratio `|x| / y`: sampled the same way and
//!   refined by bounded Brent maximisation around every local maximum of the samples.
//! - Work, signed work and impulses: the quadrature states of the stance ODE.

use crate::flight::TakeOff;
use crate::integrate::{DenseOutput, DenseStep};
use crate::model::{DynamicsPartials, FittedPath, Model};
use crate::optimize::{brent_root_with, maximize_bounded};
use crate::stance::{IJX, IJY, IW, IWS, IXD, Stance, StancePoint, State, Workspace, energy};
use nalgebra::SVector;

/// Scan points per integrator step for sign changes of `dF/dt` and for local maxima.
pub const SCAN_PER_STEP: usize = 16;
/// A hump must stand this far (times `m g`) above the dip that separates it from its
/// neighbour (docs/model.md: near the free sextic's single/double threshold the dip is under a
/// millinewton deep).
pub const HUMP_THRESHOLD: f64 = 1e-6;

/// Root tolerance in time for located extrema, s.
const ROOT_XTOL: f64 = 1e-13;

/// The shape of the leg-force profile over the stance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Profile {
    /// No interior hump: the force peaks at touch-down and take-off.
    EndPeaked,
    /// One interior maximum.
    SingleHump,
    /// Two interior maxima (the free sextic for `a` below its threshold).
    DoubleHump,
    /// More than two humps (not seen in the paper's families).
    MultiHump,
}

impl Profile {
    /// The profile with this many interior maxima of the force.
    pub fn from_humps(humps: usize) -> Self {
        match humps {
            0 => Profile::EndPeaked,
            1 => Profile::SingleHump,
            2 => Profile::DoubleHump,
            _ => Profile::MultiHump,
        }
    }

    /// The name printed and written to JSON (`end-peaked`, `single-hump`, ...).
    pub fn as_str(&self) -> &'static str {
        match self {
            Profile::EndPeaked => "end-peaked",
            Profile::SingleHump => "single-hump",
            Profile::DoubleHump => "double-hump",
            Profile::MultiHump => "multi-hump",
        }
    }
}

impl core::fmt::Display for Profile {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// An interior extremum of the leg force (a root of `dF/dt`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremum {
    /// Stance time of the extremum, s.
    pub t: f64,
    /// Leg force there, N.
    pub force: f64,
    /// A maximum (`dF/dt` falls through 0) or a minimum.
    pub is_max: bool,
}

/// Counts the humps of a force profile given its end values and its interior extrema in time
/// order (alternating maxima and minima). Extrema that differ from their neighbour (or from
/// the adjacent end value) by at most `threshold` are removed in pairs, the shallowest first
/// (a 1-D persistence simplification): a maximum separated from the next one by a dip shallower
/// than `threshold` merges with it. `interior` is consumed as scratch.
pub fn count_humps(start: f64, interior: &mut Vec<Extremum>, end: f64, threshold: f64) -> usize {
    loop {
        // The shallowest removable feature: an end-adjacent extremum or an adjacent pair.
        let mut best: Option<(f64, usize, bool)> = None; // (depth, index, pair?)
        let mut consider = |depth: f64, index: usize, pair: bool| {
            if depth <= threshold && best.is_none_or(|(b, _, _)| depth < b) {
                best = Some((depth, index, pair));
            }
        };
        let n = interior.len();
        if n == 0 {
            break;
        }
        consider((interior[0].force - start).abs(), 0, false);
        consider((interior[n - 1].force - end).abs(), n - 1, false);
        for i in 0..n.saturating_sub(1) {
            consider((interior[i].force - interior[i + 1].force).abs(), i, true);
        }
        match best {
            Some((_, i, true)) => {
                interior.remove(i + 1);
                interior.remove(i);
            }
            Some((_, i, false)) => {
                interior.remove(i);
            }
            None => break,
        }
    }
    interior.iter().filter(|e| e.is_max).count()
}

/// The scan times: the start, then `SCAN_PER_STEP` points across every step ending on the
/// step's end (so each bracket between consecutive scan times lies in one step).
pub(crate) fn sample_times<const N: usize>(
    steps: &[DenseStep<N>],
) -> impl Iterator<Item = f64> + '_ {
    steps
        .first()
        .map(|s| s.t0)
        .into_iter()
        .chain(steps.iter().filter(|s| s.t1() > s.t0).flat_map(|s| {
            (1..=SCAN_PER_STEP).map(move |k| {
                if k == SCAN_PER_STEP {
                    s.t1()
                } else {
                    s.t0 + (s.t1() - s.t0) * (k as f64 / SCAN_PER_STEP as f64)
                }
            })
        }))
}

fn span<const N: usize>(steps: &[DenseStep<N>]) -> (f64, f64) {
    match (steps.first(), steps.last()) {
        (Some(a), Some(b)) => (a.t0, b.t1()),
        _ => (0.0, 0.0),
    }
}

/// Interior roots of `g` over the steps' span: every sign change between scan points,
/// located by Brent to [`ROOT_XTOL`]; `on_root(t, falling)` with `falling` when `g` goes from
/// positive to negative. Roots within `1e-12 (1 + T)` of either end are not interior.
pub(crate) fn scan_roots<const N: usize>(
    steps: &[DenseStep<N>],
    mut g: impl FnMut(f64) -> f64,
    mut on_root: impl FnMut(f64, bool),
) {
    let (t_start, t_end) = span(steps);
    let edge = 1e-12 * (1.0 + t_end.abs());
    let mut prev: Option<(f64, f64)> = None;
    for t in sample_times(steps) {
        let v = g(t);
        if !v.is_finite() || v == 0.0 {
            continue;
        }
        if let Some((tp, vp)) = prev
            && (vp > 0.0) != (v > 0.0)
        {
            let root =
                brent_root_with(&mut g, tp, vp, t, v, ROOT_XTOL).map_or(0.5 * (tp + t), |r| r.x);
            if root > t_start + edge && root < t_end - edge {
                on_root(root, vp > 0.0);
            }
        }
        prev = Some((t, v));
    }
}

/// The maximum of `g` over the steps' span: the largest scan value, refined by bounded Brent
/// maximisation between the neighbours of every interior local maximum of the scan (the ends
/// are candidates as they are). Returns `(t, g)`.
pub(crate) fn scan_max<const N: usize>(
    steps: &[DenseStep<N>],
    mut g: impl FnMut(f64) -> f64,
) -> (f64, f64) {
    let mut best = (span(steps).0, f64::NEG_INFINITY);
    let mut w: [Option<(f64, f64)>; 2] = [None, None];
    for t in sample_times(steps) {
        let v = g(t);
        if v.is_finite() && v > best.1 {
            best = (t, v);
        }
        if let [Some((ta, va)), Some((tb, vb))] = w
            && vb >= va
            && vb >= v
            && tb > ta
            && t > tb
            && let Ok(m) = maximize_bounded(&mut g, ta, t, 1e-12 * (1.0 + t.abs()))
            && m.f.is_finite()
            && m.f > best.1
        {
            best = (m.x, m.f);
        }
        w = [w[1], Some((t, v))];
    }
    best
}

/// The leg force's ends, maximum and humps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ForceAnalysis {
    pub start: f64,
    pub end: f64,
    pub max: f64,
    pub max_t: f64,
    pub humps: usize,
}

/// Analyses `force(t)` with its time derivative `rate(t)` over the steps' span.
pub(crate) fn analyze_force<const N: usize>(
    steps: &[DenseStep<N>],
    mut force: impl FnMut(f64) -> f64,
    mut rate: impl FnMut(f64) -> f64,
    weight: f64,
    extrema: &mut Vec<Extremum>,
) -> ForceAnalysis {
    let (t0, t1) = span(steps);
    let (start, end) = (force(t0), force(t1));
    extrema.clear();
    scan_roots(steps, &mut rate, |t, falling| {
        extrema.push(Extremum {
            t,
            force: force(t),
            is_max: falling,
        })
    });
    let (mut max, mut max_t) = if end > start { (end, t1) } else { (start, t0) };
    for e in extrema.iter() {
        if e.is_max && e.force > max {
            (max, max_t) = (e.force, e.t);
        }
    }
    let humps = count_humps(start, extrema, end, HUMP_THRESHOLD * weight);
    ForceAnalysis {
        start,
        end,
        max,
        max_t,
        humps,
    }
}

/// Everything measured on one stance, in the same vocabulary for PMB and SLIP. SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StanceMetrics {
    /// Stance duration, touch-down to take-off, s.
    pub stance_time_s: f64,
    /// Leg force at touch-down, N.
    pub start_force_n: f64,
    /// Leg force at mid-stance (`x = 0`), N.
    pub mid_force_n: f64,
    /// Time of mid-stance (`x = 0`), s.
    pub mid_time_s: f64,
    /// Leg force at take-off, N.
    pub end_force_n: f64,
    /// The largest leg force over the stance, N, and when it occurs.
    pub max_force_n: f64,
    /// Time of the largest force, s.
    pub max_force_time_s: f64,
    /// Number of interior maxima of the force (roots of `dF/dt` where it falls through 0).
    pub humps: usize,
    /// The force profile's shape, from `humps`.
    pub profile: Profile,
    /// Positive work of the leg `W = ∫|F rd| dt`, J: the sum of `|ΔWs|` over the intervals
    /// between the located sign changes of the power `F rd` (smooth integrands only, so as
    /// accurate as the integrator's tolerance).
    pub work_j: f64,
    /// The same `W` read off the `∫|F rd| dt` quadrature state: not error-controlled (it is
    /// left out of the integrator's error norm, since its integrand has a kink at every sign
    /// change of the power; it rides on the steps of the other states), a cross-check only.
    pub work_quadrature_j: f64,
    /// Net work `∫F rd dt`, J.
    pub signed_work_j: f64,
    /// `max |F rd|`, W, and when it occurs.
    pub peak_power_w: f64,
    /// Time of the peak power, s.
    pub peak_power_time_s: f64,
    /// `max |Fx / Fy| = max |x| / y` over the stance (at the ends, where the force may vanish,
    /// its limit).
    pub max_friction_ratio: f64,
    /// Leg impulse `∫F y/r dt` and `∫F x/r dt`, N s.
    pub vertical_impulse_ns: f64,
    /// Horizontal leg impulse `∫F x/r dt`, N s.
    pub horizontal_impulse_ns: f64,
    /// Mechanical energy `m (xd^2 + yd^2)/2 + m g y` at touch-down, mid-stance and take-off, J.
    pub energy_start_j: f64,
    /// Mechanical energy at mid-stance, J.
    pub energy_mid_j: f64,
    /// Mechanical energy at take-off, J.
    pub energy_end_j: f64,
    /// The COM state at take-off.
    pub takeoff: TakeOff,
}

/// Cost of transport `W / (m g L)`.
pub fn cost_of_transport(work_j: f64, model: &Model, step_length_m: f64) -> f64 {
    work_j / (model.weight() * step_length_m)
}

/// Energy-based closed form of the work for a symmetric path with `F >= 0`: the leg shortens
/// until mid-stance and lengthens after, so `W = 2 (E0 - Emid)`.
pub fn symmetric_work_closed_form(energy_start_j: f64, energy_mid_j: f64) -> f64 {
    2.0 * (energy_start_j - energy_mid_j)
}

/// `W = ∫|P| dt` as `Σ |Ws(t_{i+1}) - Ws(t_i)|` over the intervals between the interior sign
/// changes `t_i` of the power `P` (located on the dense output), with `Ws = ∫P dt` the signed
/// work read at those times.
pub(crate) fn split_work<const N: usize>(
    steps: &[DenseStep<N>],
    power: impl FnMut(f64) -> f64,
    signed_work_at: impl Fn(f64) -> f64,
    signed_work_end: f64,
) -> f64 {
    let (t0, _) = span(steps);
    let mut total = 0.0;
    let mut last = signed_work_at(t0);
    scan_roots(steps, power, |t, _| {
        let w = signed_work_at(t);
        total += (w - last).abs();
        last = w;
    });
    total + (signed_work_end - last).abs()
}

/// The quadrature states and the points at the ends and mid-stance, assembled.
#[allow(clippy::too_many_arguments)]
pub(crate) fn assemble(
    model: &Model,
    stance_time_s: f64,
    start: &StancePoint,
    mid: &StancePoint,
    end: &StancePoint,
    force: &ForceAnalysis,
    quadrature: [f64; 4],
    work: f64,
    peak_power: (f64, f64),
    friction: f64,
) -> StanceMetrics {
    let [w, ws, jy, jx] = quadrature;
    StanceMetrics {
        stance_time_s,
        start_force_n: force.start,
        mid_force_n: mid.force,
        mid_time_s: mid.t,
        end_force_n: force.end,
        max_force_n: force.max,
        max_force_time_s: force.max_t,
        humps: force.humps,
        profile: Profile::from_humps(force.humps),
        work_j: work,
        work_quadrature_j: w,
        signed_work_j: ws,
        peak_power_w: peak_power.1,
        peak_power_time_s: peak_power.0,
        max_friction_ratio: friction,
        vertical_impulse_ns: jy,
        horizontal_impulse_ns: jx,
        energy_start_j: energy(model, start.y, start.xd, start.yd),
        energy_mid_j: energy(model, mid.y, mid.xd, mid.yd),
        energy_end_j: energy(model, end.y, end.xd, end.yd),
        takeoff: TakeOff {
            t: end.t,
            x: end.x,
            y: end.y,
            vx: end.xd,
            vy: end.yd,
        },
    }
}

/// What the PMB metrics read at one step end, all from the state there (one
/// `dynamics_partials`): the force and its first two time derivatives, the leg power and its
/// time derivative, and the friction ratio `|x| / y`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct EndSample {
    t: f64,
    force: f64,
    /// `dF/dt`, N/s.
    rate: f64,
    /// `d2F/dt2`, N/s^2.
    accel: f64,
    /// `F rd`, W.
    power: f64,
    /// `d(F rd)/dt`, W/s (with `rdd = r thetad^2 + F/m - g cos(theta)`).
    power_rate: f64,
    friction: f64,
}

fn end_sample<F: FittedPath>(fam: &F, m: &Model, t: f64, s: &State) -> EndSample {
    let (x, xd) = (s[0], s[IXD]);
    end_sample_from(&fam.dynamics_partials(x, xd, m), m, t, x, xd)
}

fn end_sample_from(p: &DynamicsPartials, m: &Model, t: f64, x: f64, xd: f64) -> EndSample {
    let yd = p.dy * xd;
    let r = (x * x + p.y * p.y).sqrt();
    let rd = (x * xd + p.y * yd) / r;
    let thd = (p.y * xd - x * yd) / (r * r);
    let rdd = r * thd * thd + p.force / m.mass - m.gravity * p.y / r;
    let rate = p.force_rate(xd);
    EndSample {
        t,
        force: p.force,
        rate,
        accel: p.force_accel(xd),
        power: p.force * rd,
        power_rate: rate * rd + p.force * rdd,
        friction: x.abs() / p.y,
    }
}

/// Whether the step may hide roots of `g` that its end values do not show: the cubic Hermite
/// interpolant through `(0, g0)` and `(1, g1)` with slopes `m0`, `m1` (per unit of the step)
/// changes sign more often inside `(0, 1)` than the end values say, or one of its interior
/// extrema comes within 5% of the end values' size of zero (a near-tangent root pair).
fn may_hide_roots(g0: f64, m0: f64, g1: f64, m1: f64) -> bool {
    // H'(u) = a u^2 + b u + m0.
    let a = 6.0 * (g0 - g1) + 3.0 * (m0 + m1);
    let b = 6.0 * (g1 - g0) - 4.0 * m0 - 2.0 * m1;
    if !(a.is_finite() && b.is_finite() && m0.is_finite() && m1.is_finite()) {
        return true;
    }
    // Fast exit (almost every step): H' keeps the sign of m0 = H'(0) and m1 = H'(1) on the
    // whole step, so H is monotone and its sign changes are the end values'.
    if (m0 > 0.0 && m1 > 0.0) || (m0 < 0.0 && m1 < 0.0) {
        let u = -b / (2.0 * a);
        if !(u > 0.0 && u < 1.0) || ((a * u + b) * u + m0 > 0.0) == (m0 > 0.0) {
            return false;
        }
    }
    let h = |u: f64| {
        let (u2, u3) = (u * u, u * u * u);
        (2.0 * u3 - 3.0 * u2 + 1.0) * g0
            + (u3 - 2.0 * u2 + u) * m0
            + (3.0 * u2 - 2.0 * u3) * g1
            + (u3 - u2) * m1
    };
    let mut crit = [f64::NAN; 2];
    if a != 0.0 {
        let disc = b * b - 4.0 * a * m0;
        if disc >= 0.0 {
            let sq = disc.sqrt();
            let (u1, u2) = ((-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a));
            crit = [u1.min(u2), u1.max(u2)];
        }
    } else if b != 0.0 {
        crit[0] = -m0 / b;
    }
    let scale = g0.abs().max(g1.abs());
    let mut changes = 0;
    let mut last = g0;
    for u in crit {
        if u > 0.0 && u < 1.0 {
            let v = h(u);
            if v.abs() <= 0.05 * scale {
                return true;
            }
            if (v > 0.0) != (last > 0.0) {
                changes += 1;
            }
            last = v;
        }
    }
    if (g1 > 0.0) != (last > 0.0) {
        changes += 1;
    }
    changes > 1
}

/// Interior roots of a function `g` of the stance state, from its values and slopes at the step
/// ends (`ends(j) = (t, g, dg/dt)` for the `j`-th step end, `j = 0` the start): a sign change
/// between step ends is located by Brent on the step's polynomial; a step whose Hermite
/// interpolant admits hidden roots ([`may_hide_roots`]) is scanned at [`SCAN_PER_STEP`] points first (so close pairs of
/// roots inside one step are not lost). Same rules as [`scan_roots`]: zero and non-finite values
/// carry no sign; roots within `1e-12 (1 + T)` of either end are not interior. With
/// `falling_only`, only crossings from positive to negative are located. A non-finite slope
/// skips the hidden-root check.
fn roots_from_ends<const N: usize, G: FnMut(f64, f64, f64) -> f64>(
    dense: &DenseOutput<'_, N>,
    falling_only: bool,
    ends: impl Fn(usize) -> (f64, f64, f64),
    mut g: G,
    mut on_root: impl FnMut(f64, &SVector<f64, N>, bool),
) {
    let steps = dense.steps;
    let (t_start, t_end) = span(steps);
    let edge = 1e-12 * (1.0 + t_end.abs());
    let mut prev: Option<(f64, f64)> = None;
    let mut visit = |g: &mut G, step: &DenseStep<N>, t: f64, v: f64| {
        if !v.is_finite() || v == 0.0 {
            return;
        }
        if let Some((tp, vp)) = prev
            && (vp > 0.0) != (v > 0.0)
            && (vp > 0.0 || !falling_only)
        {
            // The step's own polynomial inside it (a bracket can reach back past skipped zeros).
            let in_step = |s: f64| s >= step.t0 && s <= step.t1();
            let at = |s: f64| {
                if in_step(s) {
                    step.eval(s)
                } else {
                    dense.eval(s)
                }
            };
            // Brent needs only `x` and `xd` from the dense output.
            let x_xd = |s: f64| {
                if in_step(s) {
                    (step.eval_component(s, 0), step.eval_component(s, IXD))
                } else {
                    let y = dense.eval(s);
                    (y[0], y[IXD])
                }
            };
            let root = brent_root_with(
                |s| {
                    let (x, xd) = x_xd(s);
                    g(s, x, xd)
                },
                tp,
                vp,
                t,
                v,
                ROOT_XTOL,
            )
            .map_or(0.5 * (tp + t), |r| r.x);
            if root > t_start + edge && root < t_end - edge {
                on_root(root, &at(root), vp > 0.0);
            }
        }
        prev = Some((t, v));
    };
    let (t0, g0, _) = ends(0);
    if let Some(first) = steps.first() {
        visit(&mut g, first, t0, g0);
    }
    for (j, step) in steps.iter().filter(|s| s.t1() > s.t0).enumerate() {
        let (ta, ga, sa) = ends(j);
        let (tb, gb, sb) = ends(j + 1);
        let h = tb - ta;
        if sa.is_finite() && sb.is_finite() && may_hide_roots(ga, sa * h, gb, sb * h) {
            for k in 1..SCAN_PER_STEP {
                let t = ta + h * (k as f64 / SCAN_PER_STEP as f64);
                let v = g(t, step.eval_component(t, 0), step.eval_component(t, IXD));
                visit(&mut g, step, t, v);
            }
        }
        visit(&mut g, step, tb, gb);
    }
}

/// [`scan_max`] on precomputed step-end values `value(j)` (`j = 0..n`): the largest, refined by
/// bounded Brent maximisation of `g` between the neighbours of every interior local maximum.
fn max_from_ends<const N: usize>(
    dense: &DenseOutput<'_, N>,
    n: usize,
    value: impl Fn(usize) -> (f64, f64),
    mut g: impl FnMut(&SVector<f64, N>) -> f64,
) -> (f64, f64) {
    let mut best = (span(dense.steps).0, f64::NEG_INFINITY);
    for j in 0..n {
        let (t, v) = value(j);
        if v.is_finite() && v > best.1 {
            best = (t, v);
        }
        if j >= 2 {
            let ((ta, va), (tb, vb)) = (value(j - 2), value(j - 1));
            if vb >= va
                && vb >= v
                && tb > ta
                && t > tb
                && let Ok(m) =
                    maximize_bounded(|s| g(&dense.eval(s)), ta, t, 1e-12 * (1.0 + t.abs()))
                && m.f.is_finite()
                && m.f > best.1
            {
                best = (m.x, m.f);
            }
        }
    }
    best
}

impl<F: FittedPath> Stance<'_, F> {
    /// Measures the stance (allocates nothing once the workspace has grown).
    ///
    /// Everything is read from one sample per step end (force, its rates, power and its rate,
    /// friction ratio, all from the state there); the dense output is evaluated only to locate
    /// the roots of `dF/dt` and of the power, to refine the maxima, and to scan the few steps
    /// whose end values and slopes admit hidden pairs of roots.
    pub fn metrics(&mut self) -> StanceMetrics {
        let (fam, m) = (self.family, self.model);
        let Workspace {
            stance,
            extrema,
            samples,
            ..
        } = &mut *self.ws;
        let dense = stance.dense();
        let steps = dense.steps;
        samples.clear();
        if let Some(first) = steps.first() {
            samples.push(end_sample(&fam, &m, first.t0, &first.start_state()));
        }
        for s in steps.iter().filter(|s| s.t1() > s.t0) {
            samples.push(end_sample(&fam, &m, s.t1(), &s.end_state()));
        }
        let samples = &samples[..];
        let n = samples.len();

        let force_at = |s: &State| fam.dynamics(s[0], s[IXD], &m).force;
        let (start_f, end_f) = (samples[0].force, samples[n - 1].force);
        let (t0, t1) = (samples[0].t, samples[n - 1].t);
        extrema.clear();
        roots_from_ends(
            &dense,
            false,
            |j| (samples[j].t, samples[j].rate, samples[j].accel),
            |_, x, xd| fam.dynamics_partials(x, xd, &m).force_rate(xd),
            |t, s, falling| {
                extrema.push(Extremum {
                    t,
                    force: force_at(s),
                    is_max: falling,
                })
            },
        );
        let (mut max, mut max_t) = if end_f > start_f {
            (end_f, t1)
        } else {
            (start_f, t0)
        };
        for e in extrema.iter() {
            if e.is_max && e.force > max {
                (max, max_t) = (e.force, e.t);
            }
        }
        let humps = count_humps(start_f, extrema, end_f, HUMP_THRESHOLD * m.weight());
        let force = ForceAnalysis {
            start: start_f,
            end: end_f,
            max,
            max_t,
            humps,
        };

        let point = |t: f64, s: &State| {
            let d = fam.dynamics(s[0], s[IXD], &m);
            StancePoint::new(t, s[0], d.y, s[IXD], d.dy * s[IXD], d.force)
        };
        // The power `F rd = (F / r)(x xd + y yd)`, W, for root finding (no square root).
        let power_at = |x: f64, xd: f64| {
            let d = fam.dynamics(x, xd, &m);
            d.force_per_length * (x * xd + d.y * d.dy * xd)
        };
        // Peak |P|: the largest end value and every interior maximum of |P| (a root of
        // d|P|/dt = sgn(P) dP/dt falling through 0).
        let mut peak = (t0, f64::NEG_INFINITY);
        for e in samples {
            if e.power.abs() > peak.1 {
                peak = (e.t, e.power.abs());
            }
        }
        roots_from_ends(
            &dense,
            true,
            |j| {
                let e = &samples[j];
                (e.t, e.power.signum() * e.power_rate, f64::NAN)
            },
            |t, x, xd| {
                let p = fam.dynamics_partials(x, xd, &m);
                let e = end_sample_from(&p, &m, t, x, xd);
                e.power_rate * e.power.signum()
            },
            |t, s, falling| {
                let v = point(t, s).power.abs();
                if falling && v > peak.1 {
                    peak = (t, v);
                }
            },
        );
        let friction = max_from_ends(
            &dense,
            n,
            |j| (samples[j].t, samples[j].friction),
            |s| s[0].abs() / fam.path(s[0]).y,
        )
        .1;
        let e = &self.end;
        let mut work = 0.0;
        let mut last = dense.eval(t0)[IWS];
        roots_from_ends(
            &dense,
            false,
            |j| (samples[j].t, samples[j].power, samples[j].power_rate),
            |_, x, xd| power_at(x, xd),
            |_, s, _| {
                work += (s[IWS] - last).abs();
                last = s[IWS];
            },
        );
        work += (e[IWS] - last).abs();
        let start = point(0.0, &dense.eval(0.0));
        let mid = point(self.t_mid, &self.mid);
        let end = point(self.t_end, &self.end);
        assemble(
            &m,
            self.t_end,
            &start,
            &mid,
            &end,
            &force,
            [e[IW], e[IWS], e[IJY], e[IJX]],
            work,
            peak,
            friction,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight;
    use crate::handwritten::HandTunedQuartic;
    use crate::integrate::{EventSpec, RungeKutta, Tolerance};
    use crate::model::Family;
    use crate::stance::{StanceOptions, plan_stance};
    use crate::test_support::{reference, rel};
    use nalgebra::Vector1;

    fn ext(force: f64, is_max: bool) -> Extremum {
        Extremum {
            t: 0.0,
            force,
            is_max,
        }
    }

    #[test]
    fn hump_counter_on_extremum_lists() {
        let thr = HUMP_THRESHOLD * Model::PAPER.weight(); // 0.6 mN
        let humps = |start: f64, v: &[(f64, bool)], end: f64| {
            let mut v: Vec<_> = v.iter().map(|&(f, m)| ext(f, m)).collect();
            count_humps(start, &mut v, end, thr)
        };
        assert_eq!(humps(0.0, &[(1295.0, true)], 0.0), 1);
        assert_eq!(humps(1038.0, &[(872.2, false)], 1038.0), 0);
        assert_eq!(humps(0.0, &[], 0.0), 0);
        // Double hump with a 1 mN dip: two humps; with a 0.1 mN dip: one.
        let dh = |dip: f64| [(1092.4, true), (1092.4 - dip, false), (1092.4 + 1e-6, true)];
        assert_eq!(humps(0.0, &dh(1e-3), 0.0), 2);
        assert_eq!(humps(0.0, &dh(1e-4), 0.0), 1);
        // Rounding noise at an end and a shoulder next to an end peak do not count.
        assert_eq!(
            humps(0.0, &[(-1e-12, false), (1295.0, true), (1e-13, false)], 0.0),
            1
        );
        assert_eq!(
            humps(1000.0, &[(1000.0 + 1e-5, true), (600.0, false)], 1000.0),
            0
        );
        // Three clear humps.
        let three = [
            (10.0, true),
            (5.0, false),
            (10.0, true),
            (5.0, false),
            (10.0, true),
        ];
        assert_eq!(humps(0.0, &three, 0.0), 3);
        assert_eq!(Profile::from_humps(3).as_str(), "multi-hump");
    }

    /// A time grid over [0, 1] from the integrator (steps of at most 0.01 s).
    fn grid() -> RungeKutta<1> {
        let mut s = RungeKutta::<1>::new().with_max_step_size(0.01);
        let specs: [EventSpec; 0] = [];
        s.solve(
            Tolerance::new(1e-10),
            |_, _| Vector1::new(1.0),
            0.0,
            Vector1::new(0.0),
            1.0,
            |_, _| [],
            &specs,
        )
        .unwrap();
        s
    }

    #[test]
    fn hump_counter_on_a_synthetic_profile() {
        // F(t) = P - q (u^2 - w^2)^2, u = t - 1/2: maxima P at u = +-w, a dip of q w^4 at u = 0.
        let g = grid();
        let steps = g.dense().steps;
        let weight = Model::PAPER.weight();
        let (p, w) = (1092.4f64, 0.2f64);
        let mut extrema = Vec::new();
        let mut run = |dip: f64| {
            let q = dip / w.powi(4);
            let f = |t: f64| {
                let u: f64 = t - 0.5;
                p - q * (u * u - w * w).powi(2)
            };
            let df = |t: f64| {
                let u: f64 = t - 0.5;
                -4.0 * q * u * (u * u - w * w)
            };
            analyze_force(steps, f, df, weight, &mut extrema)
        };
        let deep = run(1e-3);
        assert_eq!(deep.humps, 2, "{deep:?}");
        assert!(rel(deep.max, p) < 1e-14, "{deep:?}");
        assert!((deep.max_t - 0.3).abs() < 1e-6 || (deep.max_t - 0.7).abs() < 1e-6);
        assert_eq!(run(1e-4).humps, 1);
        // End-peaked: F = 1000 + 100 u^2 peaks at both ends.
        let ends = analyze_force(
            steps,
            |t| 1000.0 + 100.0 * (t - 0.5).powi(2),
            |t| 200.0 * (t - 0.5),
            weight,
            &mut extrema,
        );
        assert_eq!((ends.humps, ends.max), (0, 1025.0));
        // scan_max on a smooth peak between scan points.
        let (t, v) = scan_max(steps, |t| -(t - 0.123_456_7f64).powi(2));
        assert!((t - 0.123_456_7).abs() < 1e-7 && v > -1e-14, "{t} {v}");
    }

    #[test]
    fn tuned_quartic_reference_gait() {
        let (td, model) = reference();
        let fam = HandTunedQuartic::fit(&td, &model, &[]).unwrap();
        let mut ws = Workspace::new();
        let mut st = plan_stance(&fam, &td, &model, &StanceOptions::default(), &mut ws).unwrap();
        let m = st.metrics();
        // Table 1, a x^4 + b x^2 + c: 0 N, 1295 N, 0.2007 s (within 0.5%).
        assert!(m.start_force_n.abs() < 1e-9 * model.weight(), "{m:?}");
        assert!(m.end_force_n.abs() < 1e-6 * model.weight(), "{m:?}");
        assert!(rel(m.mid_force_n, 1295.0) < 5e-3, "{m:?}");
        assert!(rel(m.stance_time_s, 0.2007) < 5e-3, "{m:?}");
        assert_eq!(m.profile, Profile::SingleHump);
        assert!(rel(m.max_force_n, m.mid_force_n) < 1e-12);
        // W = 2 (E0 - Emid) for a symmetric path with F >= 0; the net work is the energy change.
        let w = symmetric_work_closed_form(m.energy_start_j, m.energy_mid_j);
        assert!(rel(m.work_j, w) < 1e-8, "{} vs {w}", m.work_j);
        // `work_quadrature_j` (the `∫|F rd|` state) is not error-controlled in the PMB stance
        // (left out of the error norm for its kink at mid-stance): no accuracy to pin here;
        // the reported `work_j` above carries this check.
        assert!((m.signed_work_j - (m.energy_end_j - m.energy_start_j)).abs() < 1e-8 * w);
        // Impulses over the step: vertical m g (T + tf), horizontal 0.
        let fl = flight::symmetric(&td, &model);
        let jy = model.weight() * (m.stance_time_s + fl.time_s);
        assert!(
            rel(m.vertical_impulse_ns, jy) < 1e-8,
            "{} vs {jy}",
            m.vertical_impulse_ns
        );
        assert!(
            m.horizontal_impulse_ns.abs() < 1e-8 * jy,
            "{}",
            m.horizontal_impulse_ns
        );
        // The friction ratio is largest at the ends: tan(theta0).
        assert!(rel(m.max_friction_ratio, td.theta0.tan()) < 1e-9);
        // Maximum force and peak power against brute-force sampling of the dense output.
        let (mut f_max, mut p_max) = (0.0f64, 0.0f64);
        for k in 0..=20_000 {
            let p = st.point(m.stance_time_s * k as f64 / 20_000.0);
            f_max = f_max.max(p.force);
            p_max = p_max.max(p.power.abs());
        }
        // Located maxima are at least the sampled ones, up to rounding (a few ulps: the
        // force at the located root of dF/dt and at a sample next to it may differ by one).
        let ulps = |v: f64| 4.0 * f64::EPSILON * v;
        assert!(
            m.max_force_n >= f_max - ulps(f_max) && rel(m.max_force_n, f_max) < 1e-9,
            "{} vs {f_max}",
            m.max_force_n
        );
        assert!(m.peak_power_w >= p_max - ulps(p_max) && rel(m.peak_power_w, p_max) < 1e-7);
        let at = st.point(m.peak_power_time_s);
        assert!(rel(at.power.abs(), m.peak_power_w) < 1e-12);
    }
}
