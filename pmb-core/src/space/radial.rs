//! The 3D stance solved in the distance from the foot (docs/model.md "The stance in 3D",
//! "Solving the 3D stance in rho"): the spectral 3D planner, held against the time planner.
//!
//! With `U = rho'^2 / 2` as a function of `l = ln rho`, the radial equation is linear in `U`,
//!
//! ```text
//! dU/dl = rho (a + b U),   a = (p h^2 / rho^3 + g rho) / D,   b = 2 rho p'' / D,   D = p - rho p',
//! ```
//!
//! from `U(rho0) = rhod0^2 / 2` down to the closest approach `rho_min`, where `U = 0`. Since the
//! leg only pushes, the horizontal speed falls on the way in, so `rho_min >= |h| / |v_h0|`: the
//! equation is solved on `[ln(|h| / |v_h0|), ln rho0]` (the integrating factor, as in the plane)
//! and `rho_min` is the root of the interpolant of `U`. In `l` the `h^2` term, `e^{-2 l}`, is
//! entire (in `rho` its pole at the foot lies just beyond the interval). The time and the
//! azimuth have a square-root turning point at `rho_min` (`dt = drho / sqrt(2 U)`), which the
//! variable `zeta`, `l = ln rho_min + zeta^2`, removes: `dt = 2 rho dzeta / sqrt(2 W)`,
//! `W = U / zeta^2` smooth with `W(0) = rho_min a(rho_min)`. The stance is symmetric
//! about the closest approach, so the approach alone is solved and the departure is its mirror
//! image.

use super::stance::{SpaceMeasured, SpaceTakeOff, changes, replay};
use super::touchdown::SpaceTouchDown;
use crate::cheb::{self, DEGREES, Grid, chop_tolerance};
use crate::metrics::{Extremum, HUMP_THRESHOLD, Profile, StancePoint, count_humps};
use crate::model::{FittedPath, Model, StanceEnd};
use crate::optimize::{brent_root, maximize_bounded, minimize_bounded};
use crate::stance::Fallback;
use crate::stance::{Sampling, SeriesRow, StanceError, Workspace, spaced_times};
use crate::verify::Verification;

/// The smallest lower bound `|h| / |v_h0|` of the closest approach, relative to `rho0`, the
/// planner takes: the interval in `l` grows as `ln(rho0 / lo)` without bound towards the plane
/// (`h = 0`, the planar planner's), and the time planner runs. Measured at rtol 1e-12: degree
/// 64 at `lo = 0.0019 rho0`, 48 from `0.0095 rho0`, 32 from about `0.2 rho0`.
pub const MIN_CLOSEST_RATIO: f64 = 0.001;

/// The degrees the two stages start from, functions of nothing (a gait's answer never depends
/// on the gaits before it): measured on the 3D touch-downs of the tests at rtol 1e-10 and
/// 1e-12, `U` in `l` never resolved at 16 and the approach in `zeta` never at 24, so those
/// solves would be wasted.
const FIRST_DEGREE: usize = 24;
const FIRST_APPROACH_DEGREE: usize = 32;

/// The quantities at one `zeta` of the approach.
#[derive(Clone, Copy, Debug)]
struct Point {
    rho: f64,
    p: crate::model::PathDerivs,
    u: f64,
    /// `lambda = F / (m r)`, 1/s^2.
    lambda: f64,
    r: f64,
}

impl Point {
    fn force(&self, m: &Model) -> f64 {
        m.mass * self.lambda * self.r
    }
    /// `|F rd| = m lambda |rho'| |rho + p p'|`.
    fn power(&self, m: &Model) -> f64 {
        m.mass * self.lambda * (2.0 * self.u).sqrt() * (self.rho + self.p.y * self.p.dy).abs()
    }
    /// `E / m = U (1 + p'^2) + h^2 / (2 rho^2) + g p`.
    fn energy(&self, m: &Model, h: f64) -> f64 {
        m.mass
            * (self.u * (1.0 + self.p.dy * self.p.dy)
                + 0.5 * h * h / (self.rho * self.rho)
                + m.gravity * self.p.y)
    }
}

fn point<F: FittedPath>(fam: &F, m: &Model, h: f64, rho: f64, u: f64) -> Point {
    let p = fam.path(rho);
    let q = p.dy / rho;
    let lambda = (m.gravity + q * h * h / (rho * rho) + 2.0 * p.d2y * u) / (p.y - rho * p.dy);
    Point {
        rho,
        p,
        u,
        lambda,
        r: (rho * rho + p.y * p.y).sqrt(),
    }
}

/// `U` on the `l` interval: its closest approach and its series divided by that root.
struct Radial {
    /// `ln(|h| / |v_h0|)`, and the interval's half-length in `l`.
    l_lo: f64,
    half: f64,
    /// `ln rho_min`.
    l_min: f64,
    /// `zeta_max = sqrt(ln rho0 - ln rho_min)`, the approach's interval in `zeta`.
    zeta_max: f64,
    /// The series of `U / (s - s_min)` in the `l` interval's variable `s` (so
    /// `W = quotient(s) / half`).
    quotient: Vec<f64>,
}

impl Radial {
    fn s_of(&self, l: f64) -> f64 {
        ((l - self.l_lo) / self.half - 1.0).min(1.0)
    }
}

fn solve_radial<F: FittedPath>(
    fam: &F,
    td: &SpaceTouchDown,
    m: &Model,
    lo: f64,
    grid: &Grid,
    tol: f64,
) -> Result<Radial, Fallback> {
    let n = grid.n;
    let (rho0, h) = (td.rho0, td.h);
    let (l_lo, l_hi) = (lo.ln(), rho0.ln());
    let half = 0.5 * (l_hi - l_lo);
    let mut a = vec![0.0; n + 1];
    let mut b = vec![0.0; n + 1];
    for (j, &s) in grid.points.iter().enumerate() {
        let rho = (l_lo + half * (s + 1.0)).exp();
        let p = fam.path(rho);
        let d = p.y - rho * p.dy;
        if d.is_nan() || d <= 0.0 {
            return Err(Fallback::SingularPath);
        }
        a[j] = (p.y * h * h / (rho * rho) + m.gravity * rho * rho) / d;
        b[j] = 2.0 * rho * rho * p.d2y / d;
    }
    // U = e^B (C + ∫ a e^-B), B = ∫_lo b, C from U(rho0) = U0.
    // In place (four vectors a solve): `e = e^B` over `B`, `a e^-B` over `a`, `U` over its
    // integral.
    let mut e = vec![0.0; n + 1];
    grid.cumulative_into(&b, &mut e);
    for (ej, aj) in e.iter_mut().zip(a.iter_mut()) {
        *ej = (half * *ej).exp();
        *aj /= *ej;
    }
    let mut u = b;
    grid.cumulative_into(&a, &mut u);
    let u0 = 0.5 * td.rhod0 * td.rhod0;
    let c = u0 / e[n] - half * u[n];
    for (uj, ej) in u.iter_mut().zip(&e) {
        *uj = ej * (c + half * *uj);
    }
    let mut coef = a;
    grid.coefficients_into(&u, &mut coef);
    if !cheb::resolved(&coef, tol) {
        return Err(Fallback::Unresolved);
    }
    // The closest approach: the last sign change of U coming in from rho0 (none: the stance
    // has no closest approach above the bound).
    let k = (0..n)
        .rev()
        .find(|&j| u[j] <= 0.0)
        .ok_or(Fallback::EndsBeforeMidStance)?;
    let s_min = if u[k] == 0.0 {
        grid.points[k]
    } else {
        brent_root(
            |s| grid.eval(&u, s),
            grid.points[k],
            grid.points[k + 1],
            1e-15,
        )
        .map_err(|_| Fallback::EndsBeforeMidStance)?
        .x
    };
    let l_min = l_lo + half * (s_min + 1.0);
    Ok(Radial {
        l_lo,
        half,
        l_min,
        zeta_max: (l_hi - l_min).sqrt(),
        // Divided exactly: no cancellation near the turning point, where U is the difference
        // of two numbers of U0's size.
        quotient: chebyshev_divide(&coef, s_min),
    })
}

/// The approach on the `zeta` points: `W`, `dt/dzeta` and `rho`, or why not.
fn solve_approach(radial: &Radial, grid: &Grid, tol: f64) -> Result<[Vec<f64>; 3], Fallback> {
    let n = grid.n;
    let s_max = radial.zeta_max;
    let zeta = |j: usize| 0.5 * s_max * (grid.points[j] + 1.0);
    // `dt` holds the points' `s` in the `l` interval first, then `dt/dzeta`.
    let mut dt: Vec<f64> = (0..=n)
        .map(|j| radial.s_of(radial.l_min + zeta(j) * zeta(j)))
        .collect();
    let mut w = vec![0.0; n + 1];
    clenshaw_into(&radial.quotient, &dt, &mut w);
    let mut rho = vec![0.0; n + 1];
    for j in 0..=n {
        let wj = w[j] / radial.half;
        if wj.is_nan() || wj <= 0.0 {
            return Err(Fallback::BodyStops);
        }
        w[j] = wj;
        rho[j] = (radial.l_min + zeta(j) * zeta(j)).exp();
        dt[j] = 2.0 * rho[j] / (2.0 * wj).sqrt();
    }
    // dt/dzeta > 0: four rows of the transform decide.
    if !grid.positive_resolved(&dt, tol) {
        return Err(Fallback::Unresolved);
    }
    Ok([w, dt, rho])
}

/// A 3D stance planned in `rho`: the approach on Chebyshev points in `zeta` (index 0 the
/// closest approach, the last the touch-down), the departure its mirror image.
pub struct RadialStance<'a, F: FittedPath> {
    fam: F,
    model: Model,
    td: SpaceTouchDown,
    rtol: f64,
    radial: Radial,
    grid: &'static Grid,
    pts: Vec<Point>,
    /// `W` and `dt/dzeta` at the points.
    w: Vec<f64>,
    dt: Vec<f64>,
    /// The time from the closest approach and the azimuth swept from it, at the points.
    tau: Vec<f64>,
    psi: Vec<f64>,
    t_half: f64,
    /// The azimuth of the closest approach, rad.
    psi_mid: f64,
    /// The leg force's feasibility threshold (negative), N.
    f_min: f64,
    ws: &'a mut Workspace,
}

/// The COM, its velocity and the leg force at one instant of a 3D stance (foot at the origin,
/// SI units).
#[derive(Clone, Copy, Debug)]
struct SpacePoint {
    t: f64,
    pos: [f64; 3],
    vel: [f64; 3],
    rho: f64,
    rhod: f64,
    force: f64,
    power: f64,
}

/// Plans the 3D stance of an even family at `td` in `rho` (the family fitted at
/// [`SpaceTouchDown::fit_frame`]), or says why the time planner should: `rtol` sets the
/// resolution as for the planar spectral planner; the leg must push and stay within its
/// length at every point, at the time planner's thresholds.
pub fn plan<'a, F: FittedPath>(
    fam: &F,
    td: &SpaceTouchDown,
    model: &Model,
    rtol: f64,
    ws: &'a mut Workspace,
) -> Result<RadialStance<'a, F>, Fallback> {
    if fam.end() != StanceEnd::MirrorPoint {
        return Err(Fallback::EndNotFixed);
    }
    let m = *model;
    let h = td.h;
    let lo = h.abs() / td.horizontal_speed();
    if !(lo >= MIN_CLOSEST_RATIO * td.rho0 && lo < td.rho0) {
        return Err(Fallback::NearFoot);
    }
    let tol = chop_tolerance(rtol);
    let level_of = |degree: usize| DEGREES.iter().position(|&d| d == degree).unwrap_or(0);
    // U, then the approach, each at the lowest degree that resolves it.
    let mut level = level_of(FIRST_DEGREE);
    let radial = loop {
        match solve_radial(fam, td, &m, lo, cheb::grid(level), tol) {
            Err(Fallback::Unresolved) if level + 1 < DEGREES.len() => level += 1,
            other => break other?,
        }
    };
    level = level.max(level_of(FIRST_APPROACH_DEGREE));
    let (grid, [w, dt, rho]) = loop {
        let grid = cheb::grid(level);
        match solve_approach(&radial, grid, tol) {
            Err(Fallback::Unresolved) if level + 1 < DEGREES.len() => level += 1,
            other => break (grid, other?),
        }
    };
    let n = grid.n;
    let s_max = radial.zeta_max;
    let half_s = 0.5 * s_max;
    let mut pts: Vec<Point> = (0..=n)
        .map(|j| {
            let zeta = half_s * (grid.points[j] + 1.0);
            point(fam, &m, h, rho[j], zeta * zeta * w[j])
        })
        .collect();
    // The touch-down's own values at the last point (the solve reproduces them to rounding).
    pts[n] = point(fam, &m, h, td.rho0, 0.5 * td.rhod0 * td.rhod0);
    // The leg pushes and is no longer than its free length (the time planner's thresholds).
    let (fit_td, _) = td.fit_frame(&m);
    let f_min = -crate::stance::force_threshold_at(rtol, &m, &fit_td);
    let r_max = m.leg_length * (1.0 + crate::stance::OVER_LENGTH_TOLERANCE);
    // (NaN fails both tests.)
    if pts
        .iter()
        .any(|p| p.force(&m) < f_min || p.force(&m).is_nan())
    {
        return Err(Fallback::LegForceNegative);
    }
    if pts.iter().any(|p| p.r > r_max || p.r.is_nan()) {
        return Err(Fallback::LegOverLength);
    }
    // Time from the closest approach, and the azimuth swept from it, at every point.
    let mut tau = vec![0.0; n + 1];
    grid.cumulative_into(&dt, &mut tau);
    tau.iter_mut().for_each(|v| *v *= half_s);
    let dpsi: Vec<f64> = (0..=n)
        .map(|j| h / (pts[j].rho * pts[j].rho) * dt[j])
        .collect();
    let mut psi = vec![0.0; n + 1];
    grid.cumulative_into(&dpsi, &mut psi);
    psi.iter_mut().for_each(|v| *v *= half_s);
    let psi_mid = td.z0.atan2(td.x0) + psi[n];
    Ok(RadialStance {
        fam: *fam,
        model: m,
        td: *td,
        rtol,
        radial,
        grid,
        pts,
        w,
        dt,
        t_half: tau[n],
        tau,
        psi,
        psi_mid,
        f_min,
        ws,
    })
}

/// Plans and measures: [`plan`] then [`RadialStance::metrics`].
pub fn measure<F: FittedPath>(
    fam: &F,
    td: &SpaceTouchDown,
    model: &Model,
    rtol: f64,
    ws: &mut Workspace,
) -> Result<SpaceMeasured, Fallback> {
    plan(fam, td, model, rtol, ws)?
        .metrics()
        .map_err(|_| Fallback::LegForceNegative)
}

impl<F: FittedPath> RadialStance<'_, F> {
    /// Stance time, s.
    pub fn stance_time_s(&self) -> f64 {
        2.0 * self.t_half
    }

    /// The degree of the approach's solve in `zeta` (that of `U` in `l` is at most it).
    pub fn degree(&self) -> usize {
        self.grid.n
    }

    fn zeta_of(&self, j: usize) -> f64 {
        0.5 * self.radial.zeta_max * (self.grid.points[j] + 1.0)
    }

    fn s_of_zeta(&self, zeta: f64) -> f64 {
        (2.0 * zeta / self.radial.zeta_max - 1.0).clamp(-1.0, 1.0)
    }

    fn rho_of(&self, zeta: f64) -> f64 {
        (self.radial.l_min + zeta * zeta).exp()
    }

    /// The approach's quantities at `zeta` (`W` interpolated on the points: it is resolved
    /// there with `dt/dzeta`).
    fn at_zeta(&self, zeta: f64) -> Point {
        let w = self.grid.eval(&self.w, self.s_of_zeta(zeta));
        point(
            &self.fam,
            &self.model,
            self.td.h,
            self.rho_of(zeta),
            zeta * zeta * w,
        )
    }

    /// The instant at the signed coordinate `c`: `-zeta` on the approach, `+zeta` on the
    /// departure (increasing from touch-down to take-off); from a point's own values when
    /// `at` is its index.
    fn instant(&self, c: f64, at: Option<usize>) -> SpacePoint {
        let zeta = c.abs().min(self.radial.zeta_max);
        let (p, tau, psi) = match at {
            Some(j) => (self.pts[j], self.tau[j], self.psi[j]),
            None => {
                let s = self.s_of_zeta(zeta);
                let (tau, psi) = self.grid.eval2(&self.tau, &self.psi, s);
                (self.at_zeta(zeta), tau, psi)
            }
        };
        let side = if c < 0.0 { -1.0 } else { 1.0 };
        let (t, azimuth) = (self.t_half + side * tau, self.psi_mid + side * psi);
        let rhod = side * (2.0 * p.u).sqrt();
        let psid = self.td.h / (p.rho * p.rho);
        let (sa, ca) = azimuth.sin_cos();
        let pos = [p.rho * ca, p.p.y, p.rho * sa];
        let vel = [
            rhod * ca - p.rho * psid * sa,
            p.p.dy * rhod,
            rhod * sa + p.rho * psid * ca,
        ];
        let force = p.force(&self.model);
        let rd = (p.rho * rhod + p.p.y * vel[1]) / p.r;
        SpacePoint {
            t,
            pos,
            vel,
            rho: p.rho,
            rhod,
            force,
            power: force * rd,
        }
    }

    /// The signed coordinate at stance time `t` (clamped to the stance): `tau(zeta)` is
    /// increasing, inverted by Newton's method (`dtau/dzeta = dt/dzeta`) safeguarded by
    /// bisection.
    fn coordinate_at_time(&self, t: f64) -> f64 {
        let d = t.clamp(0.0, self.stance_time_s()) - self.t_half;
        let target = d.abs();
        let ts = &self.tau;
        let j = ts.partition_point(|&v| v <= target).clamp(1, ts.len() - 1);
        let (mut lo, mut hi) = (self.zeta_of(j - 1), self.zeta_of(j));
        let w = if ts[j] > ts[j - 1] {
            (target - ts[j - 1]) / (ts[j] - ts[j - 1])
        } else {
            0.0
        };
        let mut zeta = lo + w * (hi - lo);
        for _ in 0..100 {
            let (tau, rate) = self.grid.eval2(&self.tau, &self.dt, self.s_of_zeta(zeta));
            let e = tau - target;
            if e == 0.0 {
                break;
            }
            if e > 0.0 {
                hi = zeta;
            } else {
                lo = zeta;
            }
            let newton = zeta - e / rate;
            let next = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let done =
                (next - zeta).abs() <= 4.0 * f64::EPSILON * self.radial.zeta_max || hi - lo <= 0.0;
            zeta = next;
            if done {
                break;
            }
        }
        if d < 0.0 { -zeta } else { zeta }
    }

    /// The points in time order: the approach's (`zeta` falling), then the departure's.
    fn nodes(&self) -> impl Iterator<Item = SpacePoint> + '_ {
        let n = self.grid.n;
        let approach = (1..=n)
            .rev()
            .map(move |j| self.instant(-self.zeta_of(j), Some(j)));
        let departure = (0..=n).map(move |j| self.instant(self.zeta_of(j), Some(j)));
        approach.chain(departure)
    }

    fn row(p: &SpacePoint) -> SeriesRow {
        let r = (p.rho * p.rho + p.pos[1] * p.pos[1]).sqrt();
        let fr = p.force / r;
        SeriesRow {
            t: p.t,
            x: p.pos[0],
            y: p.pos[1],
            xd: p.vel[0],
            yd: p.vel[1],
            force: p.force,
            fx: fr * p.pos[0],
            fy: fr * p.pos[1],
            power: p.power,
            z: p.pos[2],
            zd: p.vel[2],
            fz: fr * p.pos[2],
        }
    }

    /// The stance series (the planar columns and `z`, `zd`, `F z / r`), at the solve's points
    /// mirrored ([`Sampling::Steps`]) or every `dt` seconds plus the end.
    pub fn series(&self, sampling: Sampling) -> Vec<SeriesRow> {
        match sampling {
            Sampling::Steps => self.nodes().map(|p| Self::row(&p)).collect(),
            Sampling::Spacing(dt) => {
                let t1 = self.stance_time_s();
                let mut rows = Vec::new();
                spaced_times(0.0, t1, dt, |t| {
                    rows.push(match t < t1 {
                        true => SeriesRow {
                            t,
                            ..Self::row(&self.instant(self.coordinate_at_time(t), None))
                        },
                        // The take-off from the last point's own values.
                        false => Self::row(&self.instant(self.radial.zeta_max, Some(self.grid.n))),
                    })
                });
                rows
            }
        }
    }

    /// The planned force `F(t)` replayed through the 3D forward dynamics from the touch-down,
    /// at the stance's tolerance (`super::stance::replay`).
    pub fn verify(&mut self) -> Result<Verification, StanceError> {
        let mut forward = core::mem::take(&mut self.ws.space_forward);
        let this = &*self;
        let planned = |t: f64| {
            let p = this.instant(this.coordinate_at_time(t), None);
            (p.pos, p.force)
        };
        let out = replay(
            &mut forward,
            &this.td,
            &this.model,
            this.rtol,
            this.stance_time_s(),
            planned,
        );
        self.ws.space_forward = forward;
        out
    }

    fn leg_point(p: &SpacePoint) -> StancePoint {
        StancePoint::new(p.t, p.rho, p.pos[1], p.rhod, p.vel[1], p.force)
    }

    /// The stance's numbers, as the time planner measures them ([`SpaceMeasured`];
    /// `max_force_time_s` is the approach's, the first of a symmetric pair); an interior
    /// minimum of the force below the threshold between the points is the time planner's
    /// error.
    pub fn metrics(&self) -> Result<SpaceMeasured, StanceError> {
        let (grid, td, m, fam) = (self.grid, &self.td, &self.model, &self.fam);
        let n = grid.n;
        let (rho0, h) = (td.rho0, td.h);
        let half_s = 0.5 * self.radial.zeta_max;
        let rho_of = |zeta: f64| self.rho_of(zeta);
        let (pts, dt, psi) = (&self.pts, &self.dt, &self.psi);
        let cc = grid.clenshaw_curtis();
        let quad = |f: &dyn Fn(usize) -> f64| half_s * (0..=n).map(|j| cc[j] * f(j)).sum::<f64>();
        let t_half = self.t_half;
        let psi_mid = self.psi_mid;
        let sweep_half = psi[n];
        let psi1 = psi_mid + sweep_half;

        // The take-off: the touch-down mirrored in the plane through the foot and the closest point.
        let rhod1 = -td.rhod0;
        let (s1, c1) = psi1.sin_cos();
        let vt = h / rho0;
        let p0 = fam.path(rho0);
        let takeoff = SpaceTakeOff {
            t: 2.0 * t_half,
            x: rho0 * c1,
            y: p0.y,
            z: rho0 * s1,
            vx: rhod1 * c1 - vt * s1,
            vy: p0.dy * rhod1,
            vz: rhod1 * s1 + vt * c1,
        };

        // Maxima over the approach (the departure mirrors it), refined between the points to
        // 1e-10 of the interval: a maximum's value is off by the square of that (its time by
        // 1e-10 of the stance, well inside what a flat maximum's position can mean).
        let x_tol = 1e-10 * self.radial.zeta_max;
        let refine = |val: &dyn Fn(usize) -> f64, f: &dyn Fn(f64) -> f64| -> (f64, f64) {
            let mut best = (0.0, val(0));
            for j in 0..=n {
                let v = val(j);
                if v > best.1 {
                    best = (self.zeta_of(j), v);
                }
                if j > 0
                    && j < n
                    && v >= val(j - 1)
                    && v >= val(j + 1)
                    && let Ok(mx) =
                        maximize_bounded(f, self.zeta_of(j - 1), self.zeta_of(j + 1), x_tol)
                    && mx.f > best.1
                {
                    best = (mx.x, mx.f);
                }
            }
            best
        };
        let forces: Vec<f64> = pts.iter().map(|p| p.force(m)).collect();
        let force_at = |zeta: f64| {
            if zeta <= 0.0 {
                forces[0]
            } else {
                self.at_zeta(zeta).force(m)
            }
        };
        let time_at = |zeta: f64| t_half - grid.eval(&self.tau, zeta / half_s - 1.0);
        let (_, peak_power) = refine(&|j| pts[j].power(m), &|zeta| {
            if zeta <= 0.0 {
                0.0
            } else {
                self.at_zeta(zeta).power(m)
            }
        });
        let (_, max_friction) = refine(&|j| pts[j].rho / pts[j].p.y, &|zeta| {
            let rho = rho_of(zeta);
            rho / fam.path(rho).y
        });

        // Interior extrema of F in time order: the approach's (zeta falling), the closest
        // approach itself (an extremum by symmetry), the departure's mirrored. The largest force
        // is the largest of the points and the refined maxima.
        let mut approach: Vec<Extremum> = Vec::new();
        let (mut zeta_f, mut max_force) = (0.0, forces[0]);
        for (j, &f) in forces.iter().enumerate() {
            if f > max_force {
                (zeta_f, max_force) = (self.zeta_of(j), f);
            }
        }
        for j in (1..n).rev() {
            let (l, c, r) = (forces[j + 1], forces[j], forces[j - 1]);
            let is_max = c >= l && c >= r;
            let is_min = c <= l && c <= r;
            if !(is_max || is_min) {
                continue;
            }
            let (a, b) = (self.zeta_of(j - 1), self.zeta_of(j + 1));
            let found = if is_max {
                maximize_bounded(&force_at, a, b, x_tol).map(|e| (e.x, e.f))
            } else {
                minimize_bounded(&force_at, a, b, x_tol).map(|e| (e.x, e.f))
            };
            if let Ok((x, f)) = found
                && x > 0.0
            {
                if is_max && f > max_force {
                    (zeta_f, max_force) = (x, f);
                }
                if !is_max && f < self.f_min {
                    return Err(StanceError::LegForceNegative {
                        t_s: time_at(x),
                        force_n: f,
                    });
                }
                approach.push(Extremum {
                    t: time_at(x),
                    force: f,
                    is_max,
                });
            }
        }
        let mid_is_max = forces[0] >= forces[1];
        let mut extrema = approach;
        let k = extrema.len();
        extrema.push(Extremum {
            t: t_half,
            force: forces[0],
            is_max: mid_is_max,
        });
        for i in (0..k).rev() {
            let e = extrema[i];
            extrema.push(Extremum {
                t: 2.0 * t_half - e.t,
                ..e
            });
        }
        let start_force = forces[n];
        let humps = count_humps(
            start_force,
            &mut extrema,
            start_force,
            HUMP_THRESHOLD * m.weight(),
        );

        // Positive work: twice the approach's, split where rho + p p' changes sign (the power's
        // sign, rho' < 0 throughout the approach).
        let lever = |j: usize| pts[j].rho + pts[j].p.y * pts[j].p.dy;
        let mut cuts: Vec<f64> = vec![self.radial.zeta_max];
        for j in (0..n).rev() {
            if lever(j) == 0.0 && j > 0 {
                cuts.push(self.zeta_of(j));
            } else if lever(j) * lever(j + 1) < 0.0
                && let Ok(root) = brent_root(
                    |zeta| {
                        let rho = rho_of(zeta);
                        let p = fam.path(rho);
                        rho + p.y * p.dy
                    },
                    self.zeta_of(j),
                    self.zeta_of(j + 1),
                    1e-14 * self.radial.zeta_max,
                )
            {
                cuts.push(root.x);
            }
        }
        cuts.push(0.0);
        let energy = |zeta: f64| {
            if zeta <= 0.0 {
                pts[0].energy(m, h)
            } else if zeta >= self.radial.zeta_max {
                pts[n].energy(m, h)
            } else {
                self.at_zeta(zeta).energy(m, h)
            }
        };
        let work: f64 = 2.0
            * cuts
                .windows(2)
                .map(|w| (energy(w[1]) - energy(w[0])).abs())
                .sum::<f64>();

        // Impulses and ∫x dt: the departure's integrand is the approach's reflected about the
        // closest direction psi_mid, so the horizontal ones point along it.
        let (sm, cm) = psi_mid.sin_cos();
        let vertical = 2.0 * quad(&|j| m.mass * pts[j].lambda * pts[j].p.y * dt[j]);
        let (mut along, mut x_time) = (0.0, 0.0);
        for j in 0..=n {
            let x = cc[j] * pts[j].rho * psi[j].cos() * dt[j];
            along += m.mass * pts[j].lambda * x;
            x_time += x;
        }
        let (along, x_time) = (2.0 * half_s * along, 2.0 * cm * half_s * x_time);
        let (energy_change, angular_momentum_change) = changes(td, &takeoff, m);
        Ok(SpaceMeasured {
            start_force_n: start_force,
            mid_force_n: forces[0],
            max_force_n: max_force,
            max_force_time_s: time_at(zeta_f),
            end_force_n: start_force,
            stance_time_s: 2.0 * t_half,
            mid_time_s: t_half,
            work_j: work,
            signed_work_j: energy_change,
            energy_change_j: energy_change,
            angular_momentum_change,
            x_time_integral_m_s: x_time,
            humps,
            profile: Profile::from_humps(humps),
            peak_power_w: peak_power,
            max_friction_ratio: max_friction,
            vertical_impulse_ns: vertical,
            horizontal_impulse_ns: along * cm,
            lateral_impulse_ns: along * sm,
            takeoff,
            rho_min_m: self.radial.l_min.exp(),
            dpsi_rad: Some(2.0 * sweep_half),
            h_m2ps: h,
            h_change_m2ps: takeoff.h() - h,
        })
    }
}

/// `sum c_k T_k(s)` by Clenshaw's recurrence.
fn clenshaw(c: &[f64], s: f64) -> f64 {
    let (mut b1, mut b2) = (0.0, 0.0);
    for &ck in c[1..].iter().rev() {
        let b0 = 2.0 * s * b1 - b2 + ck;
        (b2, b1) = (b1, b0);
    }
    s * b1 - b2 + c[0]
}

/// [`clenshaw`] at every `s` of `at`, eight at a time: the recurrence is a chain of
/// dependent multiply-adds, so independent chains side by side keep the processor busy.
fn clenshaw_into(c: &[f64], at: &[f64], out: &mut [f64]) {
    const LANES: usize = 8;
    let mut chunks = at.chunks_exact(LANES);
    let mut k = 0;
    for s in &mut chunks {
        let (mut b1, mut b2) = ([0.0; LANES], [0.0; LANES]);
        let two_s: [f64; LANES] = core::array::from_fn(|i| 2.0 * s[i]);
        for &ck in c[1..].iter().rev() {
            for i in 0..LANES {
                let b0 = two_s[i] * b1[i] - b2[i] + ck;
                (b2[i], b1[i]) = (b1[i], b0);
            }
        }
        for i in 0..LANES {
            out[k + i] = s[i] * b1[i] - b2[i] + c[0];
        }
        k += LANES;
    }
    for &s in chunks.remainder() {
        out[k] = clenshaw(c, s);
        k += 1;
    }
}

/// The series of `p(s) / (s - r)` for a series `p = sum c_k T_k` with a root at `r` in
/// `[-1, 1]`: from `(s - r) sum d_k T_k = sum c_k T_k` and `s T_k = (T_{k+1} + T_{k-1}) / 2`,
/// `d_{k-1} = 2 (c_k + r d_k) - d_{k+1}` from the top (`d_{n-1} = 2 c_n`), `d_0` from row 1
/// (`c_1 = d_0 + d_2 / 2 - r d_1`). With `r = cos(theta)` the recurrence's own solutions are
/// `cos(k theta)`, `sin(k theta)`: rounding errors do not grow geometrically.
fn chebyshev_divide(c: &[f64], r: f64) -> Vec<f64> {
    let n = c.len() - 1;
    let mut d = vec![0.0; n + 1];
    let at = |d: &[f64], k: usize| d.get(k).copied().unwrap_or(0.0);
    d[n - 1] = 2.0 * c[n];
    for k in (2..n).rev() {
        d[k - 1] = 2.0 * (c[k] + r * d[k]) - at(&d, k + 1);
    }
    d[0] = c[1] + r * d[1] - 0.5 * at(&d, 2);
    d
}

impl<F: FittedPath> super::stance::PlannedSpaceStance for RadialStance<'_, F> {
    fn stance_time_s(&self) -> f64 {
        RadialStance::stance_time_s(self)
    }
    fn metrics(&self) -> Result<SpaceMeasured, StanceError> {
        RadialStance::metrics(self)
    }
    fn series(&self, sampling: Sampling) -> Vec<SeriesRow> {
        RadialStance::series(self, sampling)
    }
    fn verify(&mut self) -> Result<Verification, StanceError> {
        RadialStance::verify(self)
    }
    fn spectral_degree(&self) -> Option<usize> {
        Some(self.degree())
    }
}

/// The knee reads the 3D stance along its leg as it reads a planar one, at the solve's points
/// mirrored, refined in the signed coordinate (`-zeta` approaching, `+zeta` departing).
impl<F: FittedPath> crate::leg::LegStance for RadialStance<'_, F> {
    fn leg_nodes(&self, visit: &mut dyn FnMut(StancePoint)) {
        for p in self.nodes() {
            visit(Self::leg_point(&p));
        }
    }
    fn leg_coordinate(&self, p: &StancePoint) -> f64 {
        let zeta = (p.x.ln() - self.radial.l_min).max(0.0).sqrt();
        if p.xd < 0.0 { -zeta } else { zeta }
    }
    fn leg_point_at(&self, c: f64) -> StancePoint {
        Self::leg_point(&self.instant(c, None))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A polynomial with a root at `r`, divided by `s - r` in its Chebyshev series, against the
    /// quotient written out (exact to rounding), and Clenshaw's sum against the values.
    #[test]
    fn a_series_divided_by_its_root_is_the_quotient() {
        let g = cheb::grid(2);
        let r = -0.83;
        let q = |s: f64| 2.0 * s.powi(5) - s.powi(3) + 0.5 * s - 1.0;
        let f = |s: f64| (s - r) * q(s);
        let values: Vec<f64> = g.points.iter().map(|&s| f(s)).collect();
        let mut c = vec![0.0; g.n + 1];
        g.coefficients_into(&values, &mut c);
        let d = chebyshev_divide(&c, r);
        for s in [-1.0, -0.83, -0.7, 0.0, 0.31, 1.0] {
            assert!((clenshaw(&c, s) - f(s)).abs() < 1e-13, "series at {s}");
            assert!((clenshaw(&d, s) - q(s)).abs() < 1e-12, "quotient at {s}");
        }
    }
}
