//! The spectral stance's analysis: the metrics located on the interpolant (extrema of the
//! force, sign changes of the power, peak power and friction), its points, take-off, series
//! and verification (docs/model.md "Solving it spectrally").

use super::Fallback;
use super::SpectralStance;
use super::buffers::{Located, Scan};
use super::local::Local;
use crate::cheb::roots::{FLAT_XTOL, for_each_root, max_on_grid, weighted_sum};
use crate::cheb::{DEGREES, Grid};
use crate::flight::TakeOff;
use crate::metrics::{Extremum, HUMP_THRESHOLD, Profile, StanceMetrics, StancePoint, count_humps};
use crate::model::{FittedPath, PathDerivs};
use crate::stance::error::{StanceError, integration_failed};
use crate::stance::options::{OVER_LENGTH_TOLERANCE, force_threshold_at};
use crate::stance::series::{Sampling, SeriesRow, spaced_times};
use crate::verify::{Planned, Verification, replay};

impl<F: FittedPath> SpectralStance<'_, F> {
    pub(super) fn grid(&self) -> &'static Grid {
        self.grid
    }

    /// The degree of the interpolant (`n + 1` points).
    pub fn degree(&self) -> usize {
        DEGREES[self.level]
    }

    pub fn family(&self) -> &F {
        &self.family
    }

    /// `[x0, x1]`, m.
    pub fn interval(&self) -> (f64, f64) {
        (self.x0, self.x1)
    }

    pub(super) fn to_s(&self, x: f64) -> f64 {
        ((x - self.x0) / (0.5 * (self.x1 - self.x0)) - 1.0).clamp(-1.0, 1.0)
    }

    pub(super) fn to_x(&self, s: f64) -> f64 {
        self.x0 + 0.5 * (self.x1 - self.x0) * (s + 1.0)
    }

    /// `u = xd^2 / 2` at `x`, m^2/s^2 (the interpolant; exact at the points).
    pub fn u_at(&self, x: f64) -> f64 {
        self.grid().eval(&self.ws.spectral.u, self.to_s(x))
    }

    /// The stance time at which the COM passes `x`, s.
    pub fn time_at(&self, x: f64) -> f64 {
        self.grid().eval(&self.ws.spectral.t, self.to_s(x))
    }

    /// Stance time `T`, s.
    pub fn stance_time_s(&self) -> f64 {
        *self.ws.spectral.t.last().expect("solved")
    }

    pub(super) fn local(&self, x: f64) -> Local {
        Local::new(x, self.family.path(x), self.u_at(x), &self.model)
    }

    /// [`Self::local`] and the time at `x`, from one set of barycentric weights.
    pub(super) fn local_and_time(&self, x: f64) -> (Local, f64) {
        let b = &self.ws.spectral;
        let (u, t) = self.grid().eval2(&b.u, &b.t, self.to_s(x));
        (Local::new(x, self.family.path(x), u, &self.model), t)
    }

    /// The `x` the COM passes at time `t` (clamped to the stance): `t(x)` is increasing,
    /// inverted by Newton's method (`dt/dx = 1 / xd`) safeguarded by bisection.
    pub fn x_at_time(&self, t: f64) -> f64 {
        let ts = &self.ws.spectral.t;
        let t = t.clamp(0.0, self.stance_time_s());
        let pts = &self.grid().points;
        // Start from linear interpolation between the bracketing points.
        let j = ts.partition_point(|&v| v <= t).clamp(1, ts.len() - 1);
        let (lo_s, hi_s) = (pts[j - 1], pts[j]);
        let w = if ts[j] > ts[j - 1] {
            (t - ts[j - 1]) / (ts[j] - ts[j - 1])
        } else {
            0.0
        };
        let (mut lo, mut hi) = (self.to_x(lo_s), self.to_x(hi_s));
        let mut x = lo + w * (hi - lo);
        for _ in 0..100 {
            let e = self.time_at(x) - t;
            if e == 0.0 {
                return x;
            }
            if e > 0.0 {
                hi = x;
            } else {
                lo = x;
            }
            let newton = x - e * (2.0 * self.u_at(x)).sqrt();
            let next = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if (next - x).abs() <= 2.0 * f64::EPSILON * x.abs().max(1e-300) || hi - lo <= 0.0 {
                return next;
            }
            x = next;
        }
        x
    }

    /// The local state at solve point `j`, from the stored path and `u`.
    #[inline(always)] // in the analysis' pass over the points, so their latencies overlap
    pub(super) fn node(&self, j: usize) -> Local {
        let b = &self.ws.spectral;
        Local::from_parts(
            self.node_x(j),
            b.path.get(j),
            b.u[j],
            b.xd[j],
            b.inv_denom[j],
            &self.model,
        )
    }

    /// The `x` of solve point `j` (the last is the interval's end exactly).
    pub(super) fn node_x(&self, j: usize) -> f64 {
        self.ws.spectral.x[j]
    }

    /// Why the solve points are infeasible: the first failing point's reason, tested in the
    /// analysis' order (the path, the body, the leg's pull, the leg's length).
    pub(super) fn first_infeasible(&self, f_min: f64, r_max: f64) -> Fallback {
        for j in 0..=self.grid().n {
            let l = self.node(j);
            if l.denom().is_nan() || l.denom() <= 0.0 {
                return Fallback::SingularPath;
            } else if !(l.u > 0.0 && l.force.is_finite()) {
                return Fallback::BodyStops;
            } else if l.force < f_min {
                return Fallback::LegForceNegative;
            } else if l.r > r_max {
                return Fallback::LegOverLength;
            }
        }
        unreachable!("called only when a point failed a test")
    }

    /// The analysis of the solved stance (docs/model.md "The stance in x", "Events and
    /// metrics: the traps"): feasibility on the scan grid and at the located extrema, then the
    /// metrics. An infeasible stance is a [`Fallback`]: the time planner reports it.
    #[inline(never)] // once per stance; kept out of line so profiles attribute its cost
    pub(super) fn analyse(&mut self) -> Result<StanceMetrics, Fallback> {
        let mut scan = core::mem::take(&mut self.ws.spectral.scan);
        let mut extrema = core::mem::take(&mut self.ws.spectral.extrema);
        let out = self.analyse_with(&mut scan, &mut extrema);
        self.ws.spectral.scan = scan;
        self.ws.spectral.extrema = extrema;
        out
    }

    pub(super) fn analyse_with(
        &self,
        scan: &mut Scan,
        extrema: &mut Vec<Extremum>,
    ) -> Result<StanceMetrics, Fallback> {
        let m = self.model;
        let r_max = m.leg_length * (1.0 + OVER_LENGTH_TOLERANCE);
        let f_min = -force_threshold_at(self.rtol, &m, &self.td);
        let fam = self.family;
        let grid = self.grid();
        let n = grid.n;
        let half = 0.5 * (self.x1 - self.x0);
        let inv_xd = &self.ws.spectral.inv_xd;

        // One pass over the solve points: feasibility (the path, the body, the leg), the
        // functions whose roots and maxima are located below, and the quadratures: the
        // impulses ∫F y/(r xd) dx, ∫F x/(r xd) dx, the unsplit ∫|F rd| dt = ∫|m q w| dx and
        // ∫x dt = ∫x / xd dx by Clenshaw-Curtis (smooth integrands but the third).
        let cc = grid.clenshaw_curtis();
        let np = n + 1;
        let b = &self.ws.spectral;
        let (xs, us) = (&b.x[..np], &b.u[..np]);
        let pc = &b.path;
        let (ys, dys, d2ys) = (&pc.y[..np], &pc.dy[..np], &pc.d2y[..np]);
        let (d3ys, d4ys) = (&pc.d3y[..np], &pc.d4y[..np]);
        let (xds, inv_ds, inv_xd) = (&b.xd[..np], &b.inv_denom[..np], &inv_xd[..np]);
        let (dforce, dpower, lever) = (
            &mut scan.dforce[..np],
            &mut scan.dpower[..np],
            &mut scan.lever[..np],
        );
        let (leg, friction) = (&mut scan.leg[..np], &mut scan.friction[..np]);
        let [i0, i1, i2, i3] = &mut scan.integrands;
        let (i0, i1, i2, i3) = (&mut i0[..np], &mut i1[..np], &mut i2[..np], &mut i3[..np]);
        // Every point is tested and the verdict taken after the loop (no exit per point: the
        // loop vectorises); an infeasible stance is then searched for its first failing point.
        let mut bad = false;
        for j in 0..np {
            let p = PathDerivs {
                y: ys[j],
                dy: dys[j],
                d2y: d2ys[j],
                d3y: d3ys[j],
                d4y: d4ys[j],
            };
            let l = Local::from_parts(xs[j], p, us[j], xds[j], inv_ds[j], &m);
            let d = l.denom();
            bad |= d.is_nan()
                | (d <= 0.0)
                | !(l.u > 0.0 && l.force.is_finite())
                | (l.force < f_min)
                | (l.r > r_max);
            let dq = l.dq();
            let w = l.lever();
            let ixd = inv_xd[j];
            dforce[j] = l.force_dx_with(&m, dq);
            dpower[j] = l.power_dx_with(&m, dq, ixd);
            lever[j] = w;
            leg[j] = l.r;
            friction[j] = l.x.abs() / l.p.y;
            let fr = m.mass * l.q;
            i0[j] = fr * l.p.y * ixd;
            i1[j] = fr * l.x * ixd;
            i2[j] = (fr * w).abs();
            i3[j] = l.x * ixd;
        }
        if bad {
            return Err(self.first_infeasible(f_min, r_max));
        }
        let quad = [&*i0, &*i1, &*i2, &*i3].map(|v| half * weighted_sum(cc, v));
        extrema.clear();
        let start = self.node(0);
        let end = self.node(n);
        let mid = self.local(0.0);

        // Extrema of F: the roots of dF/dx (xd > 0, so the same as those of dF/dt).
        let (mut max, mut max_t, mut max_x) = if end.force > start.force {
            (end.force, self.stance_time_s(), end.x)
        } else {
            (start.force, 0.0, start.x)
        };
        for_each_root(
            xs,
            &scan.dforce,
            |x| {
                let l = self.local(x);
                let dq = l.dq();
                (l.force_dx_with(&m, dq), l.force_d2x(&m, dq))
            },
            |x, falling| {
                let (l, t) = self.local_and_time(x);
                // The first maximum above the ends' and the maxima before it.
                if falling && l.force > max {
                    (max, max_t, max_x) = (l.force, t, x);
                }
                extrema.push(Extremum {
                    t,
                    force: l.force,
                    is_max: falling,
                })
            },
        );
        let mut min = start.force.min(end.force);
        for e in extrema.iter() {
            min = min.min(e.force);
        }
        if min < f_min || !max.is_finite() {
            return Err(Fallback::LegForceNegative);
        }
        let humps = count_humps(start.force, extrema, end.force, HUMP_THRESHOLD * m.weight());

        // The leg length between the scan points (the stored path at the points).
        let (_, r) = max_on_grid(xs, &scan.leg, |x| {
            let y = fam.path(x).y;
            (x * x + y * y).sqrt()
        });
        if r > r_max {
            return Err(Fallback::LegOverLength);
        }
        // Friction ratio |x| / p: a property of the path.
        let (friction_x, friction) = max_on_grid(xs, &scan.friction, |x| x.abs() / fam.path(x).y);
        // Peak |P|, P = F rd: the end values and the extrema of P (roots of dP/dx, a
        // continuous function, unlike the derivative of |P|) that are maxima of |P|: maxima of
        // P where P > 0, minima where P < 0.
        let (mut peak_x, mut peak) = (start.x, start.power(&m).abs());
        if end.power(&m).abs() > peak {
            (peak_x, peak) = (end.x, end.power(&m).abs());
        }
        // The power at the last point the root search evaluated, when that is within
        // `FLAT_XTOL` of the located extremum `x`: with `d = x - x_last`, P(x) = P_last +
        // P'_last d + P'' d^2 / 2 + O(d^3), and P'(x) = 0 gives P'' d = -P'_last + O(d^2), so
        // P(x) = P_last + P'_last d / 2 + O(P''' d^3), below 1e-16 relative for d = 1e-6 m on
        // a stance 0.1 m and more long (|P'''| ~ |P| / L^3).
        let last = core::cell::Cell::new((f64::NAN, 0.0, 0.0));
        for_each_root(
            xs,
            &scan.dpower,
            |x| {
                let l = self.local(x);
                let (dq, inv_xd) = (l.dq(), 1.0 / l.xd);
                let dp = l.power_dx_with(&m, dq, inv_xd);
                last.set((x, l.power(&m), dp));
                (dp, l.power_d2x(&m, dq, inv_xd))
            },
            |x, falling| {
                let p = match last.get() {
                    (at, p, dp) if (x - at).abs() <= FLAT_XTOL => p + 0.5 * dp * (x - at),
                    _ => self.local(x).power(&m),
                };
                if (falling == (p > 0.0)) && p.abs() > peak {
                    (peak_x, peak) = (x, p.abs());
                }
            },
        );
        // Work: the power's sign is that of x + p p' (F >= 0, xd > 0); between its roots the
        // leg's work is the change of mechanical energy (work-energy theorem).
        let lever = |x: f64| {
            let p = fam.path(x);
            (x + p.y * p.dy, 1.0 + p.dy * p.dy + p.y * p.d2y)
        };
        let mut work = 0.0;
        let mut last = start.energy(&m);
        let mut roots = core::mem::take(&mut scan.located.lever_roots);
        roots.clear();
        for_each_root(xs, &scan.lever, lever, |x, _| {
            let e = self.local(x).energy(&m);
            work += (e - last).abs();
            last = e;
            roots.push(x);
        });
        scan.located = Located {
            force_x: max_x,
            power_x: peak_x,
            friction_x,
            lever_roots: roots,
        };
        let (e0, e1) = (start.energy(&m), end.energy(&m));
        work += (e1 - last).abs();
        let t_end = self.stance_time_s();
        Ok(StanceMetrics {
            stance_time_s: t_end,
            start_force_n: start.force,
            mid_force_n: mid.force,
            mid_time_s: self.time_at(0.0),
            end_force_n: end.force,
            max_force_n: max,
            max_force_time_s: max_t,
            humps,
            profile: Profile::from_humps(humps),
            work_j: work,
            work_quadrature_j: quad[2],
            signed_work_j: e1 - e0,
            peak_power_w: peak,
            peak_power_time_s: self.time_at(peak_x),
            max_friction_ratio: friction,
            vertical_impulse_ns: quad[0],
            horizontal_impulse_ns: quad[1],
            x_time_integral_m_s: quad[3],
            energy_start_j: e0,
            energy_mid_j: mid.energy(&m),
            energy_end_j: e1,
            takeoff: TakeOff {
                t: t_end,
                x: end.x,
                y: end.p.y,
                vx: end.xd,
                vy: end.p.dy * end.xd,
            },
        })
    }

    /// The metrics (computed when the stance was planned).
    pub fn metrics(&self) -> StanceMetrics {
        self.metrics
            .expect("plan_spectral analyses every stance it returns")
    }

    /// The take-off state.
    pub fn takeoff(&self) -> TakeOff {
        self.metrics().takeoff
    }

    /// The COM and leg force at time `t` (clamped to `[0, T]`).
    pub fn point(&self, t: f64) -> StancePoint {
        let t = t.clamp(0.0, self.stance_time_s());
        self.local(self.x_at_time(t)).point(t)
    }

    /// Rows `t, x, y, xd, yd, F, Fx, Fy, power` at the solve's points
    /// ([`Sampling::Steps`]) or every `dt` seconds plus the end.
    pub fn series(&self, sampling: Sampling) -> Vec<SeriesRow> {
        let b = &self.ws.spectral;
        match sampling {
            Sampling::Steps => {
                let n = self.grid().n;
                (0..=n).map(|j| self.node(j).point(b.t[j]).into()).collect()
            }
            Sampling::Spacing(dt) => {
                let mut rows = Vec::new();
                spaced_times(0.0, self.stance_time_s(), dt, |t| {
                    rows.push(self.point(t).into())
                });
                rows
            }
        }
    }

    /// Replays the planned force `F(t) = F(x(t))` through the polar forward dynamics
    /// (`crate::verify`), at the stance's tolerance.
    pub fn verify(&mut self) -> Result<Verification, StanceError> {
        let t_end = self.stance_time_s();
        let (td, m, rtol) = (self.td, self.model, self.rtol);
        let mut forward = core::mem::take(&mut self.ws.forward);
        let this = &*self;
        let planned = |t: f64| {
            let l = this.local(this.x_at_time(t));
            Planned {
                x: l.x,
                y: l.p.y,
                force: l.force,
            }
        };
        let out = replay(&mut forward, &td, &m, rtol, t_end, planned).map_err(integration_failed);
        self.ws.forward = forward;
        out
    }
}
