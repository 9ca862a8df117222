//! The 3D stance solved in the distance from the foot (docs/model.md "The stance in 3D",
//! "Solving the 3D stance in rho"): a second planner, spectral, held against the time planner.
//!
//! With `U = rho'^2 / 2` as a function of `rho`, the radial equation is linear in `U`,
//!
//! ```text
//! dU/drho = a + b U,   a = (p h^2 / rho^3 + g rho) / D,   b = 2 rho p'' / D,   D = p - rho p',
//! ```
//!
//! from `U(rho0) = rhod0^2 / 2` down to the closest approach `rho_min`, where `U = 0`. Since the
//! leg only pushes, the horizontal speed falls on the way in, so `rho_min >= |h| / |v_h0|`: the
//! equation is solved on `[|h| / |v_h0|, rho0]` (the integrating factor, as in the plane) and
//! `rho_min` is the root of the interpolant of `U`. The time and the azimuth have a square-root
//! turning point there (`dt = drho / sqrt(2 U)`), which the variable `sigma`,
//! `rho = rho_min + sigma^2`, removes: `dt = 2 dsigma / sqrt(2 W)`, `W = U / sigma^2` smooth with
//! `W(0) = a(rho_min)`. The stance is symmetric about the closest approach, so the approach
//! alone is solved and the departure is its mirror image.

use super::stance::{SpaceMeasured, SpaceTakeOff, changes};
use super::touchdown::SpaceTouchDown;
use crate::cheb::{self, DEGREES, Grid, chop_tolerance};
use crate::metrics::{Extremum, HUMP_THRESHOLD, Profile, count_humps};
use crate::model::{FittedPath, Model, StanceEnd};
use crate::optimize::{brent_root, maximize_bounded, minimize_bounded};

/// The smallest lower bound `|h| / |v_h0|` of the closest approach, relative to `rho0`, the
/// planner takes: nearer the foot the `h^2 / rho^3` term varies too fast for a polynomial on
/// the interval (the plane, `h = 0`, is the planar planner's), and the time planner runs.
pub const MIN_CLOSEST_RATIO: f64 = 0.05;

/// Why the stance in `rho` was not solved: the time planner's answer stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RadialFallback {
    /// The family's stance does not end at the mirror point.
    NotMirror,
    /// The COM passes too near the foot ([`MIN_CLOSEST_RATIO`]).
    NearFoot,
    /// `p - rho p' <= 0` on the interval (a singular path).
    Singular,
    /// `U` has no root on the interval (no closest approach), or the leg pulls.
    Infeasible,
    /// The degree cap was reached with the series unresolved.
    Unresolved,
}

/// The quantities at one `sigma` of the approach.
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

/// The solve at one degree: `U` on the `rho` interval, the closest approach, and the
/// approach's values on the `sigma` points.
struct Solve {
    grid: &'static Grid,
    lo: f64,
    rho_min: f64,
    /// `sqrt(rho0 - rho_min)`.
    s_max: f64,
    /// `dt/dsigma = 2 / sqrt(2 W)` at the `sigma` points.
    dt: Vec<f64>,
    /// The series of `U / (s - s_min)` in the `rho` interval's variable `s` (so
    /// `W = quotient(s) / half-length`).
    quotient: Vec<f64>,
}

/// The 3D stance of an even family at `td`, solved in `rho`, measured as the time planner
/// measures it ([`SpaceMeasured`]; `max_force_time_s` is the approach's, the first of a
/// symmetric pair), or why not. `rtol` sets the resolution as for the planar spectral planner.
pub fn measure<F: FittedPath>(
    fam: &F,
    td: &SpaceTouchDown,
    model: &Model,
    rtol: f64,
) -> Result<SpaceMeasured, RadialFallback> {
    if fam.end() != StanceEnd::MirrorPoint {
        return Err(RadialFallback::NotMirror);
    }
    let m = *model;
    let h = td.h;
    let lo = h.abs() / td.horizontal_speed();
    if !(lo >= MIN_CLOSEST_RATIO * td.rho0 && lo < td.rho0) {
        return Err(RadialFallback::NearFoot);
    }
    let tol = chop_tolerance(rtol);
    // From degree 32: below it the h^2 / rho^3 term is not resolved on the paper's touch-downs.
    let first = DEGREES.iter().position(|&d| d == 32).unwrap_or(0);
    let mut solved = None;
    for level in first..DEGREES.len() {
        match solve(fam, td, &m, lo, level, tol) {
            Ok(s) => {
                solved = Some(s);
                break;
            }
            Err(RadialFallback::Unresolved) => {}
            Err(e) => return Err(e),
        }
    }
    let s = solved.ok_or(RadialFallback::Unresolved)?;
    metrics(fam, td, &m, &s, rtol)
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

fn solve<F: FittedPath>(
    fam: &F,
    td: &SpaceTouchDown,
    m: &Model,
    lo: f64,
    level: usize,
    tol: f64,
) -> Result<Solve, RadialFallback> {
    let grid = cheb::grid(level);
    let n = grid.n;
    let (rho0, h) = (td.rho0, td.h);
    let half = 0.5 * (rho0 - lo);
    let rhos: Vec<f64> = grid.points.iter().map(|&s| lo + half * (s + 1.0)).collect();
    let mut a = vec![0.0; n + 1];
    let mut b = vec![0.0; n + 1];
    for (j, &rho) in rhos.iter().enumerate() {
        let p = fam.path(rho);
        let d = p.y - rho * p.dy;
        if d.is_nan() || d <= 0.0 {
            return Err(RadialFallback::Singular);
        }
        a[j] = (p.y * h * h / rho.powi(3) + m.gravity * rho) / d;
        b[j] = 2.0 * rho * p.d2y / d;
    }
    // U = e^B (C + ∫ a e^-B), B = ∫_lo b, C from U(rho0) = U0.
    let mut big_b = vec![0.0; n + 1];
    grid.cumulative_into(&b, &mut big_b);
    let e: Vec<f64> = big_b.iter().map(|&v| (half * v).exp()).collect();
    let g: Vec<f64> = a.iter().zip(&e).map(|(a, e)| a / e).collect();
    let mut ig = vec![0.0; n + 1];
    grid.cumulative_into(&g, &mut ig);
    let u0 = 0.5 * td.rhod0 * td.rhod0;
    let c = u0 / e[n] - half * ig[n];
    let u: Vec<f64> = (0..=n).map(|j| e[j] * (c + half * ig[j])).collect();
    let mut coef = vec![0.0; n + 1];
    grid.coefficients_into(&u, &mut coef);
    if !cheb::resolved(&coef, tol) {
        return Err(RadialFallback::Unresolved);
    }
    // The closest approach: the last sign change of U coming in from rho0.
    let k = (0..n)
        .rev()
        .find(|&j| u[j] <= 0.0)
        .ok_or(RadialFallback::Infeasible)?;
    let to_s = |rho: f64| ((rho - lo) / half - 1.0).clamp(-1.0, 1.0);
    let rho_min = if u[k] == 0.0 {
        rhos[k]
    } else {
        brent_root(
            |rho| grid.eval(&u, to_s(rho)),
            rhos[k],
            rhos[k + 1],
            1e-15 * rho0,
        )
        .map_err(|_| RadialFallback::Infeasible)?
        .x
    };
    let s_max = (rho0 - rho_min).sqrt();
    // dt/dsigma = 2 / sqrt(2 W), W = U / sigma^2 = U / (rho - rho_min): the interpolant's
    // series divided by its root exactly (no cancellation near the turning point, where U is
    // the difference of two numbers of U0's size).
    let quotient = chebyshev_divide(&coef, to_s(rho_min));
    let mut dt = vec![0.0; n + 1];
    for (j, &s) in grid.points.iter().enumerate() {
        let sigma = 0.5 * s_max * (s + 1.0);
        let w = clenshaw(&quotient, to_s(rho_min + sigma * sigma)) / half;
        if w.is_nan() || w <= 0.0 {
            return Err(RadialFallback::Infeasible);
        }
        dt[j] = 2.0 / (2.0 * w).sqrt();
    }
    grid.coefficients_into(&dt, &mut coef);
    if !cheb::resolved(&coef, tol) {
        return Err(RadialFallback::Unresolved);
    }
    Ok(Solve {
        grid,
        lo,
        rho_min,
        s_max,
        dt,
        quotient,
    })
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

fn metrics<F: FittedPath>(
    fam: &F,
    td: &SpaceTouchDown,
    m: &Model,
    s: &Solve,
    rtol: f64,
) -> Result<SpaceMeasured, RadialFallback> {
    let grid = s.grid;
    let n = grid.n;
    let (rho0, h) = (td.rho0, td.h);
    let half_s = 0.5 * s.s_max;
    let sigma_of = |j: usize| half_s * (grid.points[j] + 1.0);
    // U = sigma^2 W, W from the quotient series (at the points, from dt = 2 / sqrt(2 W)).
    let half_rho = 0.5 * (rho0 - s.lo);
    let at_sigma = |sigma: f64| {
        let rho = s.rho_min + sigma * sigma;
        let w = clenshaw(&s.quotient, (rho - s.lo) / half_rho - 1.0) / half_rho;
        point(fam, m, h, rho, sigma * sigma * w)
    };
    let pts: Vec<Point> = (0..=n)
        .map(|j| {
            let sigma = sigma_of(j);
            let w = 2.0 / (s.dt[j] * s.dt[j]);
            point(fam, m, h, s.rho_min + sigma * sigma, sigma * sigma * w)
        })
        .collect();
    // The leg pushes and is no longer than its free length (the time planner's thresholds).
    let (fit_td, _) = td.fit_frame(m);
    let f_min = -crate::stance::force_threshold_at(rtol, m, &fit_td);
    let r_max = m.leg_length * (1.0 + crate::stance::OVER_LENGTH_TOLERANCE);
    if pts.iter().any(|p| !(p.force(m) >= f_min && p.r <= r_max)) {
        return Err(RadialFallback::Infeasible);
    }
    let cc = grid.clenshaw_curtis();
    let quad = |f: &dyn Fn(usize) -> f64| half_s * (0..=n).map(|j| cc[j] * f(j)).sum::<f64>();
    // Time from the closest approach, and the azimuth swept from it, at every point.
    let mut tau = vec![0.0; n + 1];
    grid.cumulative_into(&s.dt, &mut tau);
    tau.iter_mut().for_each(|v| *v *= half_s);
    let dpsi: Vec<f64> = (0..=n)
        .map(|j| h / (pts[j].rho * pts[j].rho) * s.dt[j])
        .collect();
    let mut psi = vec![0.0; n + 1];
    grid.cumulative_into(&dpsi, &mut psi);
    psi.iter_mut().for_each(|v| *v *= half_s);
    let t_half = quad(&|j| s.dt[j]);
    let sweep_half = quad(&|j| dpsi[j]);
    let psi0 = td.z0.atan2(td.x0);
    let psi_mid = psi0 + sweep_half;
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

    // Maxima over the approach (the departure mirrors it), refined between the points.
    let refine = |vals: &[f64], f: &dyn Fn(f64) -> f64| -> (f64, f64) {
        let mut best = (0.0, vals[0]);
        for j in 0..=n {
            if vals[j] > best.1 {
                best = (sigma_of(j), vals[j]);
            }
            if j > 0
                && j < n
                && vals[j] >= vals[j - 1]
                && vals[j] >= vals[j + 1]
                && let Ok(mx) = maximize_bounded(f, sigma_of(j - 1), sigma_of(j + 1), 1e-13)
                && mx.f > best.1
            {
                best = (mx.x, mx.f);
            }
        }
        best
    };
    let forces: Vec<f64> = pts.iter().map(|p| p.force(m)).collect();
    let force_at = |sigma: f64| {
        if sigma <= 0.0 {
            forces[0]
        } else {
            at_sigma(sigma).force(m)
        }
    };
    let (sigma_f, max_force) = refine(&forces, &force_at);
    let time_at = |sigma: f64| t_half - grid.eval(&tau, sigma / half_s - 1.0);
    let powers: Vec<f64> = pts.iter().map(|p| p.power(m)).collect();
    let (_, peak_power) = refine(&powers, &|sigma| {
        if sigma <= 0.0 {
            0.0
        } else {
            at_sigma(sigma).power(m)
        }
    });
    let friction: Vec<f64> = pts.iter().map(|p| p.rho / p.p.y).collect();
    let (_, max_friction) = refine(&friction, &|sigma| {
        let rho = s.rho_min + sigma * sigma;
        rho / fam.path(rho).y
    });

    // Interior extrema of F in time order: the approach's (sigma falling), the closest
    // approach itself (an extremum by symmetry), the departure's mirrored.
    let mut approach: Vec<Extremum> = Vec::new();
    for j in (1..n).rev() {
        let (l, c, r) = (forces[j + 1], forces[j], forces[j - 1]);
        let is_max = c >= l && c >= r;
        let is_min = c <= l && c <= r;
        if !(is_max || is_min) {
            continue;
        }
        let (a, b) = (sigma_of(j - 1), sigma_of(j + 1));
        let found = if is_max {
            maximize_bounded(&force_at, a, b, 1e-13).map(|e| (e.x, e.f))
        } else {
            minimize_bounded(&force_at, a, b, 1e-13).map(|e| (e.x, e.f))
        };
        if let Ok((x, f)) = found
            && x > 0.0
        {
            approach.push(Extremum {
                t: time_at(x),
                force: f,
                is_max,
            });
        }
    }
    let mid_is_max = forces[0] >= forces[1];
    let mut extrema = approach.clone();
    extrema.push(Extremum {
        t: t_half,
        force: forces[0],
        is_max: mid_is_max,
    });
    extrema.extend(approach.iter().rev().map(|e| Extremum {
        t: 2.0 * t_half - e.t,
        ..*e
    }));
    let start_force = forces[n];
    let humps = count_humps(
        start_force,
        &mut extrema,
        start_force,
        HUMP_THRESHOLD * m.weight(),
    );

    // Positive work: twice the approach's, split where rho + p p' changes sign (the power's
    // sign, rho' < 0 throughout the approach).
    let lever: Vec<f64> = pts.iter().map(|p| p.rho + p.p.y * p.p.dy).collect();
    let mut cuts: Vec<f64> = vec![s.s_max];
    for j in (0..n).rev() {
        if lever[j] == 0.0 && j > 0 {
            cuts.push(sigma_of(j));
        } else if lever[j] * lever[j + 1] < 0.0
            && let Ok(root) = brent_root(
                |sigma| {
                    let rho = s.rho_min + sigma * sigma;
                    let p = fam.path(rho);
                    rho + p.y * p.dy
                },
                sigma_of(j),
                sigma_of(j + 1),
                1e-14 * s.s_max,
            )
        {
            cuts.push(root.x);
        }
    }
    cuts.push(0.0);
    let energy = |sigma: f64| {
        if sigma <= 0.0 {
            pts[0].energy(m, h)
        } else if sigma >= s.s_max {
            pts[n].energy(m, h)
        } else {
            at_sigma(sigma).energy(m, h)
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
    let vertical = 2.0 * quad(&|j| m.mass * pts[j].lambda * pts[j].p.y * s.dt[j]);
    let along = 2.0 * quad(&|j| m.mass * pts[j].lambda * pts[j].rho * psi[j].cos() * s.dt[j]);
    let x_time = 2.0 * cm * quad(&|j| pts[j].rho * psi[j].cos() * s.dt[j]);
    let (energy_change, angular_momentum_change) = changes(td, &takeoff, m);
    Ok(SpaceMeasured {
        start_force_n: start_force,
        mid_force_n: forces[0],
        max_force_n: max_force,
        max_force_time_s: time_at(sigma_f),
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
        rho_min_m: s.rho_min,
        dpsi_rad: Some(2.0 * sweep_half),
        h_m2ps: h,
        h_change_m2ps: takeoff.h() - h,
    })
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
