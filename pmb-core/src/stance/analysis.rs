//! The time planner's metrics: the general analysis of `metrics.rs` (roots, extrema, humps,
//! work) read off this stance's dense output, with the step-end samples the root searches
//! start from (docs/model.md "Events and metrics: the traps").

use super::state::{EndSample, IJX, IJY, IW, IWS, IXD, IXT, State};
use super::time::Stance;
use super::workspace::Workspace;
use crate::integrate::{DenseOutput, DenseStep};
use crate::metrics::*;
use crate::model::{DynamicsPartials, FittedPath, Model};
use crate::optimize::{brent_root_with, maximize_bounded};
use nalgebra::SVector;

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
            [e[IW], e[IWS], e[IJY], e[IJX], e[IXT]],
            work,
            peak,
            friction,
        )
    }
}
