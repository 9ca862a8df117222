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
use crate::integrate::DenseStep;
use crate::model::Model;
use crate::optimize::{brent_root_with, maximize_bounded};

/// Scan points per integrator step for sign changes of `dF/dt` and for local maxima.
pub const SCAN_PER_STEP: usize = 16;
/// A hump must stand this far (times `m g`) above the dip that separates it from its
/// neighbour (docs/model.md: near the free sextic's single/double threshold the dip is under a
/// millinewton deep).
pub const HUMP_THRESHOLD: f64 = 1e-6;

/// Root tolerance in time for located extrema, s.
pub(crate) const ROOT_XTOL: f64 = 1e-13;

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

pub(crate) fn span<const N: usize>(steps: &[DenseStep<N>]) -> (f64, f64) {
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

/// The COM, its velocity and the leg force at one stance time (everything in the stance
/// frame, SI units).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct StancePoint {
    /// Stance time, s.
    pub t: f64,
    /// COM position relative to the foot, m.
    pub x: f64,
    /// COM height above the foot, m.
    pub y: f64,
    /// COM velocity, m/s.
    pub xd: f64,
    /// Vertical COM velocity, m/s.
    pub yd: f64,
    /// Leg length, m.
    pub r: f64,
    /// Leg length rate, m/s.
    pub rd: f64,
    /// Leg force, N.
    pub force: f64,
    /// Its horizontal component `F x / r`, N.
    pub force_x: f64,
    /// Its vertical component `F y / r`, N.
    pub force_y: f64,
    /// Leg power `F rd`, W.
    pub power: f64,
}

impl StancePoint {
    /// From the COM state and the leg force.
    pub(crate) fn new(t: f64, x: f64, y: f64, xd: f64, yd: f64, force: f64) -> Self {
        let r = (x * x + y * y).sqrt();
        let rd = (x * xd + y * yd) / r;
        StancePoint {
            t,
            x,
            y,
            xd,
            yd,
            r,
            rd,
            force,
            force_x: force * x / r,
            force_y: force * y / r,
            power: force * rd,
        }
    }

    /// Mechanical energy `m (xd^2 + yd^2) / 2 + m g y`, J.
    pub fn energy(&self, model: &Model) -> f64 {
        energy(model, self.y, self.xd, self.yd)
    }
}

/// The two-segment knee's torque arm `a = dr/dgamma = l1 l2 sin(gamma) / r` at leg length `r`,
/// m, and its derivative `da/dr` (docs/model.md "A robot's leg and its limits"), for a leg of
/// reach `R = l1 + l2` and fold `f = |l1 - l2|`: `a = sqrt(A) / (2 r)`, `A = (R^2 - r^2)(r^2 - f^2)`,
/// accurate with the knee nearly straight; `da/dr = (R^2 + f^2 - 2 r^2) / (2 sqrt(A)) - a / r`.
/// The leg's knee ([`crate::leg`]) and the design derivatives (`stance::spectral::gradient`)
/// both read it.
pub fn knee_arm(reach: f64, fold: f64, r: f64) -> (f64, f64) {
    let big_a = (reach * reach - r * r) * (r * r - fold * fold);
    let arm = big_a.sqrt() / (2.0 * r);
    let arm_r = (reach * reach + fold * fold - 2.0 * r * r) / (2.0 * big_a.sqrt()) - arm / r;
    (arm, arm_r)
}

/// Mechanical energy of the point mass `m (vx^2 + vy^2) / 2 + m g y`, J.
pub fn energy(model: &Model, y: f64, vx: f64, vy: f64) -> f64 {
    model.mass * (0.5 * (vx * vx + vy * vy) + model.gravity * y)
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
    /// `∫x dt` over the stance, m s: gravity's torque about the foot integrated, so that the
    /// angular momentum about the foot changes by `-m g ∫x dt` (docs/model.md "Asymmetric
    /// stance"; 0 for a symmetric stance, up to rounding).
    pub x_time_integral_m_s: f64,
    /// Mechanical energy `m (xd^2 + yd^2)/2 + m g y` at touch-down, mid-stance and take-off, J.
    pub energy_start_j: f64,
    /// Mechanical energy at mid-stance, J.
    pub energy_mid_j: f64,
    /// Mechanical energy at take-off, J.
    pub energy_end_j: f64,
    /// The COM state at take-off.
    pub takeoff: TakeOff,
}

/// The angular momentum about the foot `H = m (x yd - y xd)` of the COM at `(x, y)` with
/// velocity `(vx, vy)`, kg m^2/s (docs/model.md "Asymmetric stance").
pub fn angular_momentum(model: &Model, x: f64, y: f64, vx: f64, vy: f64) -> f64 {
    model.mass * (x * vy - y * vx)
}

impl StanceMetrics {
    /// `E1 - E0`, the change of mechanical energy over the stance, J (equal to the signed work
    /// of the leg).
    pub fn energy_change_j(&self) -> f64 {
        self.energy_end_j - self.energy_start_j
    }

    /// `H1 - H0`, the change of the angular momentum about the foot over the stance from the
    /// touch-down `td`, kg m^2/s (equal to `-m g ∫x dt`: the leg force has no moment about
    /// the foot).
    pub fn angular_momentum_change(&self, td: &crate::model::TouchDown, model: &Model) -> f64 {
        let t = &self.takeoff;
        angular_momentum(model, t.x, t.y, t.vx, t.vy)
            - angular_momentum(model, td.x0, td.y0, td.vx0, td.vy0)
    }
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
    quadrature: [f64; 5],
    work: f64,
    peak_power: (f64, f64),
    friction: f64,
) -> StanceMetrics {
    let [w, ws, jy, jx, ix] = quadrature;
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
        x_time_integral_m_s: ix,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The knee's arm against the law of cosines (`gamma` from `r`, `a = l1 l2 sin(gamma) / r`)
    /// and its derivative against a central difference, unequal segments, from nearly folded
    /// to nearly straight.
    #[test]
    fn the_knee_arm_is_the_law_of_cosines_and_its_derivative() {
        let (l1, l2) = (0.45, 0.55);
        let (reach, fold): (f64, f64) = (l1 + l2, (l1 - l2).abs());
        let arm = |r: f64| {
            let gamma = ((l1 * l1 + l2 * l2 - r * r) / (2.0 * l1 * l2)).acos();
            l1 * l2 * gamma.sin() / r
        };
        for r in [0.15, 0.4, 0.7, 0.95, 0.99] {
            let (a, a_r) = knee_arm(reach, fold, r);
            assert!((a - arm(r)).abs() < 1e-13, "arm at {r}: {a} vs {}", arm(r));
            let h = 1e-6;
            let fd = (arm(r + h) - arm(r - h)) / (2.0 * h);
            assert!(
                (a_r - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                "da/dr at {r}: {a_r} vs {fd}"
            );
        }
    }
    use crate::flight;
    use crate::handwritten::HandTunedQuartic;
    use crate::integrate::{EventSpec, RungeKutta, Tolerance};
    use crate::model::Family;
    use crate::stance::{StanceOptions, Workspace, plan_stance};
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
