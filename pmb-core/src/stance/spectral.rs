//! The stance solved in x (docs/model.md "The stance in x", "Solving it spectrally").
//!
//! Along `y = p(x)`, `u = xd^2 / 2` obeys the linear ODE `u' = a(x) + b(x) u` with
//! `a = g x / D`, `b = 2 x p'' / D`, `D = p - x p'`, on the fixed interval from `x0` to the end
//! of stance. With the integrating factor `B = ∫ b dx`,
//!
//! ```text
//! u(x) = e^{B(x)} (u0 + ∫_{x0}^{x} a e^{-B} dx)
//! ```
//!
//! so a solve is two cumulative integrals on Chebyshev points (no linear system: the
//! integration matrices are well conditioned, and a solve costs `O(n^2)`). The degree climbs
//! [`DEGREES`] from [`first_degree`] until the trailing Chebyshev coefficients of `u` and of the
//! time integrand `1 / xd` fall below the tolerance ([`chop_tolerance`]); the time is their
//! cumulative integral.
//! Everything else is a function of `x` and `u`, located on the interpolant by root finding:
//! the extrema of `F` (roots of the exact `dF/dx`), the sign changes of the power (roots of
//! `x + p p'`), the peak power and friction ratio (bounded maximisation).
//!
//! The planner only claims what it can check: when the path or the dynamics leave the
//! feasible set anywhere on the interval (singular path, over-length leg, the body stops, the
//! leg pulls), the end is not a fixed `x`, or the degree cap is reached unresolved, it returns
//! a [`Fallback`] and the time-domain planner decides (its error, kind and time stand).

use super::error::{StanceError, integration_failed};
use super::options::{OVER_LENGTH_TOLERANCE, StanceOptions, check_inputs, force_threshold_at};
use super::series::{Sampling, SeriesRow, spaced_times};
use super::workspace::Workspace;
use crate::cheb::{self, DEGREES, Grid};
use crate::flight::TakeOff;
use crate::metrics::{Extremum, HUMP_THRESHOLD, Profile, StanceMetrics, count_humps};
use crate::metrics::{StancePoint, energy};
use crate::model::{FittedPath, Model, PathDerivs, StanceEnd, TouchDown};
use crate::optimize::{brent_root_with, maximize_bounded, minimize_bounded};
use crate::verify::{Planned, Verification, replay};

pub(crate) mod buffers;
pub mod gradient;

use buffers::{Located, PathColumns, Scan, SpectralBuffers};

pub use super::planned::Fallback;

pub use crate::cheb::chop_tolerance;

/// The degree the adaptive solve starts from: the lowest, 16, for tolerances down to 1e-9,
/// 24 below. A function of the tolerance only, so that a gait's answer never depends on the
/// gaits planned before it. Measured on the paper's 34 x 34 tuned-quartic grid: at rtol
/// 1e-10 the degree-16 interpolant is resolved in 118 of 1156 cells (at 1e-12 in 37), so
/// starting there costs the other 90% a solve that is thrown away; at 1e-8 it resolves 301.
pub fn first_degree(rtol: f64) -> usize {
    if rtol < 1e-9 { DEGREES[1] } else { DEGREES[0] }
}

/// A stance planned in x: the interpolants of `u(x)` and `t(x)` on the chosen grid.
pub struct SpectralStance<'a, F: FittedPath> {
    family: F,
    model: Model,
    td: TouchDown,
    rtol: f64,
    /// The interval `[x0, x1]`.
    x0: f64,
    x1: f64,
    level: usize,
    grid: &'static Grid,
    /// Set by [`plan_spectral`] (the analysis decides feasibility).
    metrics: Option<StanceMetrics>,
    ws: &'a mut Workspace,
}

impl<F: FittedPath> core::fmt::Debug for SpectralStance<'_, F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("SpectralStance")
            .field("family", &self.family)
            .field("interval", &(self.x0, self.x1))
            .field("degree", &self.degree())
            .finish_non_exhaustive()
    }
}

/// Everything the metrics read at one `x`, from the path there and `u`.
#[derive(Clone, Copy, Debug)]
struct Local {
    x: f64,
    p: PathDerivs,
    u: f64,
    xd: f64,
    r: f64,
    /// `1 / D`, `D = p - x p'`.
    inv_denom: f64,
    /// `q = (g + 2 p'' u) / D = F / (m r)`, 1/s^2.
    q: f64,
    force: f64,
}

impl Local {
    fn new(x: f64, p: PathDerivs, u: f64, m: &Model) -> Local {
        Local::from_parts(x, p, u, (2.0 * u).sqrt(), 1.0 / (p.y - x * p.dy), m)
    }

    /// [`Self::new`] with `xd = sqrt(2 u)` and `1 / (p - x p')` already known (at the solve's
    /// points).
    #[inline(always)]
    fn from_parts(x: f64, p: PathDerivs, u: f64, xd: f64, inv_denom: f64, m: &Model) -> Local {
        let q = (m.gravity + 2.0 * p.d2y * u) * inv_denom;
        // No overflow to guard against at a leg's scale: the plain root is 5x cheaper than hypot.
        let r = (x * x + p.y * p.y).sqrt();
        Local {
            x,
            p,
            u,
            xd,
            r,
            inv_denom,
            q,
            force: m.mass * r * q,
        }
    }

    fn denom(&self) -> f64 {
        self.p.y - self.x * self.p.dy
    }

    /// `x + p p'` (`r r'`; its sign is the leg power's), m.
    fn lever(&self) -> f64 {
        self.x + self.p.y * self.p.dy
    }

    /// `dF/dx` exactly: `F = m r q`, `r' = (x + p p') / r`, `u' = x q`, and `q'` ([`Self::dq`]).
    fn force_dx_with(&self, m: &Model, dq: f64) -> f64 {
        let dr = self.lever() / self.r;
        m.mass * (dr * self.q + self.r * dq)
    }

    /// `dq/dx = (2 p''' u + 2 p'' u' + x p'' q) / D` with `u' = x q` (`D' = -x p''`), so
    /// `(2 p''' u + 3 x p'' q) / D`.
    fn dq(&self) -> f64 {
        let (x, p) = (self.x, &self.p);
        (2.0 * p.d3y * self.u + 3.0 * x * p.d2y * self.q) * self.inv_denom
    }

    /// `dP/dx` with `P = m q xd w`, `w = x + p p'`: `xd' = x q / xd`, `w' = 1 + p'^2 + p p''`.
    fn power_dx_with(&self, m: &Model, dq: f64, inv_xd: f64) -> f64 {
        let p = &self.p;
        let w = self.lever();
        let dw = 1.0 + p.dy * p.dy + p.y * p.d2y;
        let dxd = self.x * self.q * inv_xd;
        m.mass * ((dq * self.xd + self.q * dxd) * w + self.q * self.xd * dw)
    }

    /// `d^2q/dx^2`: with `M = 2 p''' u + 3 x p'' q` (so `q' = M / D`),
    /// `q'' = (M' + x p'' q') / D = (2 p'''' u + 5 x p''' q + 3 p'' q + 4 x p'' q') / D`.
    fn d2q(&self, dq: f64) -> f64 {
        let (x, p, q) = (self.x, &self.p, self.q);
        (2.0 * p.d4y * self.u + 5.0 * x * p.d3y * q + 3.0 * p.d2y * q + 4.0 * x * p.d2y * dq)
            * self.inv_denom
    }

    /// `d^2F/dx^2 = m (r'' q + 2 r' q' + r q'')`, `r' = w / r`, `r'' = (w' - r'^2) / r`
    /// (`w = x + p p'`), N/m^2: the slope of `dF/dx` for Newton's method on its roots.
    fn force_d2x(&self, m: &Model, dq: f64) -> f64 {
        let p = &self.p;
        let dr = self.lever() / self.r;
        let dw = 1.0 + p.dy * p.dy + p.y * p.d2y;
        let d2r = (dw - dr * dr) / self.r;
        m.mass * (d2r * self.q + 2.0 * dr * dq + self.r * self.d2q(dq))
    }

    /// `d^2P/dx^2` for `P = m q xd w`: the product rule on three factors, with
    /// `xd' = x q / xd`, `xd'' = (u'' - xd'^2) / xd`, `u'' = q + x q'`, `w' = 1 + p'^2 + p p''`,
    /// `w'' = 3 p' p'' + p p'''`, W/m^2: the slope of `dP/dx` for Newton's method on its roots.
    fn power_d2x(&self, m: &Model, dq: f64, inv_xd: f64) -> f64 {
        let (p, q, xd) = (&self.p, self.q, self.xd);
        let w = self.lever();
        let dw = 1.0 + p.dy * p.dy + p.y * p.d2y;
        let d2w = 3.0 * p.dy * p.d2y + p.y * p.d3y;
        let dxd = self.x * q * inv_xd;
        let d2xd = (q + self.x * dq - dxd * dxd) * inv_xd;
        let d2q = self.d2q(dq);
        m.mass
            * (d2q * xd * w
                + q * d2xd * w
                + q * xd * d2w
                + 2.0 * (dq * dxd * w + dq * xd * dw + q * dxd * dw))
    }

    /// The leg power `F rd = m q xd (x + p p')`, W.
    fn power(&self, m: &Model) -> f64 {
        m.mass * self.q * self.xd * (self.x + self.p.y * self.p.dy)
    }

    /// `m (xd^2 + yd^2) / 2 + m g y = m (u (1 + p'^2) + g p)`, J.
    fn energy(&self, m: &Model) -> f64 {
        energy(m, self.p.y, self.xd, self.p.dy * self.xd)
    }

    fn point(&self, t: f64) -> StancePoint {
        StancePoint::new(
            t,
            self.x,
            self.p.y,
            self.xd,
            self.p.dy * self.xd,
            self.force,
        )
    }
}

/// The interval's end for a family, or why it has none.
fn interval_end<F: FittedPath>(family: &F, td: &TouchDown) -> Result<f64, Fallback> {
    match family.end() {
        StanceEnd::MirrorPoint => Ok(-td.x0),
        StanceEnd::AtX(x) => Ok(x),
        StanceEnd::ForceZero => Err(Fallback::EndNotFixed),
        // Unresolved (a `Family::stance_end` that did not give the fitted position).
        StanceEnd::AtFittedX => Err(Fallback::InvalidInput),
    }
}

/// Plans the stance along `family`'s path in x, or says why the time-domain planner must.
pub fn plan_spectral<'a, F: FittedPath>(
    family: &F,
    td: &TouchDown,
    model: &Model,
    opts: &StanceOptions,
    ws: &'a mut Workspace,
) -> Result<SpectralStance<'a, F>, Fallback> {
    let first = DEGREES
        .iter()
        .position(|&d| d == first_degree(opts.rtol))
        .unwrap_or(0);
    plan_levels(family, td, model, opts, first..DEGREES.len(), ws)
}

/// [`plan_spectral`] at one degree of [`DEGREES`] only (a convergence check: the adaptive
/// answer against the next degree's).
pub fn plan_spectral_at_degree<'a, F: FittedPath>(
    family: &F,
    td: &TouchDown,
    model: &Model,
    opts: &StanceOptions,
    degree: usize,
    ws: &'a mut Workspace,
) -> Result<SpectralStance<'a, F>, Fallback> {
    let level = DEGREES
        .iter()
        .position(|&d| d == degree)
        .ok_or(Fallback::InvalidInput)?;
    plan_levels(family, td, model, opts, level..level + 1, ws)
}

fn plan_levels<'a, F: FittedPath>(
    family: &F,
    td: &TouchDown,
    model: &Model,
    opts: &StanceOptions,
    levels: core::ops::Range<usize>,
    ws: &'a mut Workspace,
) -> Result<SpectralStance<'a, F>, Fallback> {
    check_inputs(td, model).map_err(|_| Fallback::InvalidInput)?;
    opts.check().map_err(|_| Fallback::InvalidInput)?;
    if !family.coefficients().iter().all(|c| c.is_finite()) {
        return Err(Fallback::InvalidInput);
    }
    let (x0, x1) = (td.x0, interval_end(family, td)?);
    if !(x0 < 0.0 && x1 > 0.0) {
        return Err(Fallback::EndsBeforeMidStance);
    }
    let tol = chop_tolerance(opts.rtol);
    let mut level = levels.start;
    loop {
        match solve_level(family, td, model, x0, x1, level, tol, &mut ws.spectral) {
            Ok(()) => break,
            Err(Fallback::Unresolved) if level + 1 < levels.end => level += 1,
            Err(e) => return Err(e),
        }
    }
    let mut stance = SpectralStance {
        family: *family,
        model: *model,
        td: *td,
        rtol: opts.rtol,
        x0,
        x1,
        level,
        grid: cheb::grid(level),
        metrics: None,
        ws,
    };
    stance.metrics = Some(stance.analyse()?);
    Ok(stance)
}

/// The horizontal speed at the end of the interval, `xd(x1) = sqrt(2 u(x1))`, m/s, from the
/// solve in x alone: none of [`plan_spectral`]'s feasibility analysis beyond `p - x p' > 0`
/// and `u > 0` on the interval. The residual of the shooting for a take-off angle
/// (`crate::takeoff`), which must be defined on both sides of its root: on one side the leg
/// force at take-off is negative, and a planned stance would be refused there.
pub fn end_speed<F: FittedPath>(
    family: &F,
    td: &TouchDown,
    model: &Model,
    opts: &StanceOptions,
    ws: &mut Workspace,
) -> Result<f64, Fallback> {
    check_inputs(td, model).map_err(|_| Fallback::InvalidInput)?;
    opts.check().map_err(|_| Fallback::InvalidInput)?;
    if !family.coefficients().iter().all(|c| c.is_finite()) {
        return Err(Fallback::InvalidInput);
    }
    let (x0, x1) = (td.x0, interval_end(family, td)?);
    if !(x0 < 0.0 && x1 > 0.0) {
        return Err(Fallback::EndsBeforeMidStance);
    }
    let tol = chop_tolerance(opts.rtol);
    let first = DEGREES
        .iter()
        .position(|&d| d == first_degree(opts.rtol))
        .unwrap_or(0);
    for level in first..DEGREES.len() {
        match solve_level(family, td, model, x0, x1, level, tol, &mut ws.spectral) {
            Ok(()) => {
                let last = cheb::grid(level).n;
                return Ok((2.0 * ws.spectral.u[last]).sqrt());
            }
            Err(Fallback::Unresolved) => {}
            Err(e) => return Err(e),
        }
    }
    Err(Fallback::Unresolved)
}

/// One solve at `DEGREES[level]`: `u` and `t` at the points, or why not.
#[allow(clippy::too_many_arguments)]
#[inline(never)] // once per degree tried; kept out of line so profiles attribute its cost
fn solve_level<F: FittedPath>(
    fam: &F,
    td: &TouchDown,
    m: &Model,
    x0: f64,
    x1: f64,
    level: usize,
    tol: f64,
    b: &mut SpectralBuffers,
) -> Result<(), Fallback> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2 (checked on the line above).
        return unsafe { solve_level_avx2(fam, td, m, x0, x1, level, tol, b) };
    }
    solve_level_body(fam, td, m, x0, x1, level, tol, b)
}

/// [`solve_level_body`] compiled for AVX2 (its point loops four wide; the same operations in
/// the same order, so the same bits: `the_vector_solve_gives_the_portable_bits`).
#[allow(clippy::too_many_arguments)]
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn solve_level_avx2<F: FittedPath>(
    fam: &F,
    td: &TouchDown,
    m: &Model,
    x0: f64,
    x1: f64,
    level: usize,
    tol: f64,
    b: &mut SpectralBuffers,
) -> Result<(), Fallback> {
    solve_level_body(fam, td, m, x0, x1, level, tol, b)
}

#[allow(clippy::too_many_arguments)]
#[inline(always)] // into each instruction set's copy
fn solve_level_body<F: FittedPath>(
    fam: &F,
    td: &TouchDown,
    m: &Model,
    x0: f64,
    x1: f64,
    level: usize,
    tol: f64,
    b: &mut SpectralBuffers,
) -> Result<(), Fallback> {
    let grid = cheb::grid(level);
    let n = grid.len();
    b.resize(n);
    let half = 0.5 * (x1 - x0);
    let g = m.gravity;
    let last = grid.n;
    // The loops test every point and decide after them (no exit per point: they vectorise).
    let mut ok = true;
    let pts = &grid.points[..n];
    let (xs, inv_denoms, works) = (&mut b.x[..n], &mut b.inv_denom[..n], &mut b.work[..n]);
    let PathColumns {
        y,
        dy,
        d2y,
        d3y,
        d4y,
    } = &mut b.path;
    let (ys, dys, d2ys) = (&mut y[..n], &mut dy[..n], &mut d2y[..n]);
    let (d3ys, d4ys) = (&mut d3y[..n], &mut d4y[..n]);
    for j in 0..n {
        // The last point is the interval's end exactly (its path is stored for the metrics).
        let x = if j == last {
            x1
        } else {
            x0 + half * (pts[j] + 1.0)
        };
        let p = fam.path(x);
        let denom = p.y - x * p.dy;
        ok &= denom > 0.0 && denom.is_finite();
        xs[j] = x;
        (ys[j], dys[j], d2ys[j], d3ys[j], d4ys[j]) = (p.y, p.dy, p.d2y, p.d3y, p.d4y);
        inv_denoms[j] = 1.0 / denom;
        works[j] = 2.0 * x * p.d2y * inv_denoms[j];
    }
    if !ok {
        return Err(Fallback::SingularPath);
    }
    // B = ∫ b dx, then a e^{-B} and its integral; u = e^B (u0 + ∫ a e^{-B}).
    grid.cumulative_into(&b.work, &mut b.integral);
    for (e, &integral) in b.u[..n].iter_mut().zip(&b.integral[..n]) {
        *e = (-half * integral).exp(); // e^{-B}, for the next lines
    }
    let (works, xs) = (&mut b.work[..n], &b.x[..n]);
    for (((work, &x), &inv_denom), &e) in works
        .iter_mut()
        .zip(xs)
        .zip(&b.inv_denom[..n])
        .zip(&b.u[..n])
    {
        *work = g * x * inv_denom * e;
    }
    grid.cumulative_into(&b.work, &mut b.integral);
    let u0 = 0.5 * td.vx0 * td.vx0;
    let (us, xds) = (&mut b.u[..n], &mut b.xd[..n]);
    let (inv_xds, integral) = (&mut b.inv_xd[..n], &b.integral[..n]);
    for (((u, xd), inv_xd), &i) in us.iter_mut().zip(xds).zip(inv_xds).zip(integral) {
        let v = (u0 + half * i) / *u;
        ok &= v > 0.0 && v.is_finite();
        *u = v;
        *xd = (2.0 * v).sqrt();
        *inv_xd = 1.0 / *xd;
    }
    if !ok {
        return Err(Fallback::BodyStops);
    }
    // Both are positive: the resolution test needs four rows of the transform, not all.
    if !(grid.positive_resolved(&b.u, tol) && grid.positive_resolved(&b.inv_xd, tol)) {
        return Err(Fallback::Unresolved);
    }
    grid.cumulative_into(&b.inv_xd, &mut b.t);
    for t in &mut b.t {
        *t *= half;
    }
    Ok(())
}

/// Root tolerance in x for located extrema and sign changes, m.
const ROOT_XTOL: f64 = 1e-13;

/// How far from a located extremum of a function a value of it may be taken, corrected by
/// half its slope times the distance, m (see its use).
const FLAT_XTOL: f64 = 1e-6;

/// Calls `visit(x, falling)` at every root of a function on `[xs[0], xs[last]]` in ascending
/// order (`f(x)` gives its value and slope; `vs` are its values at `xs`): sign changes between
/// scan points ([`locate_root`]), and pairs of roots hidden between them,
/// looked for where `|f|` has a local minimum at a scan point without a sign change (bounded
/// minimisation of `sign · f` over the two neighbouring intervals).
///
/// A scan value that is exactly 0 at an interior point (the mid-stance of a symmetric gait,
/// where `dF/dx` and `x + p p'` vanish by symmetry) is replaced by two points a hair to either
/// side ([`beside_zero`]), so the sign on each side, and any roots between it and its
/// neighbours, are seen.
fn for_each_root(
    xs: &[f64],
    vs: &[f64],
    mut f: impl FnMut(f64) -> (f64, f64),
    mut visit: impl FnMut(f64, bool),
) {
    let n = xs.len();
    let interior = &vs[1..n - 1];
    match interior.iter().position(|&v| v == 0.0) {
        // Without exact zeros inside, the stream is the scan itself (the common case).
        None => scan_steps(xs, vs, 1..n, &mut f, &mut visit),
        // One zero (the mid-stance of a symmetric gait), not next to another: the scan's own
        // steps up to it and after it, the stream's items only around it.
        Some(i) if !interior[i + 1..].contains(&0.0) => {
            let k = i + 1;
            scan_steps(xs, vs, 1..k, &mut f, &mut visit);
            let (l, r) = beside_zero(xs, vs, k, &mut f);
            let o = (k >= 2).then(|| Item::scan(xs, vs, k - 2));
            let items = [Item::scan(xs, vs, k - 1), l, r, Item::scan(xs, vs, k + 1)];
            let mut prev = o;
            for w in 1..items.len() {
                stream_step(xs, vs, prev, items[w - 1], items[w], &mut f, &mut visit);
                prev = Some(items[w - 1]);
            }
            if k + 2 < n {
                let q = Item::scan(xs, vs, k + 2);
                stream_step(xs, vs, Some(r), items[3], q, &mut f, &mut visit);
                scan_steps(xs, vs, k + 3..n, &mut f, &mut visit);
            }
        }
        Some(_) => stream_roots(xs, vs, &mut f, &mut visit),
    }
}

/// The steps of the root search at scan points `ks` when the two points before each are
/// scan points too: a sign change between `k - 1` and `k` is a root; otherwise a dip of
/// `|f|` at `k - 1` may hide a pair ([`hidden_pair`]).
#[inline(always)] // the common case: 25 points per function, three functions per stance
fn scan_steps(
    xs: &[f64],
    vs: &[f64],
    ks: core::ops::Range<usize>,
    f: &mut impl FnMut(f64) -> (f64, f64),
    visit: &mut impl FnMut(f64, bool),
) {
    for k in ks {
        let (p, q) = (vs[k - 1], vs[k]);
        if p * q < 0.0 {
            if let Some(x) = locate_root(f, xs, vs, k - 1) {
                visit(x, p > 0.0);
            }
        } else if k >= 2 {
            let o = vs[k - 2];
            if o * p > 0.0 && p * q > 0.0 && p.abs() < o.abs() && p.abs() < q.abs() {
                hidden_pair(f, (xs[k - 2], o), (xs[k], q), visit);
            }
        }
    }
}

/// One point of the root search's stream: a scan point, or one of the two points beside an
/// interior exact zero (the second carries the zero as the known root before it).
#[derive(Clone, Copy, Debug)]
struct Item {
    x: f64,
    v: f64,
    scan: Option<usize>,
    known: Option<f64>,
}

impl Item {
    fn scan(xs: &[f64], vs: &[f64], k: usize) -> Item {
        Item {
            x: xs[k],
            v: vs[k],
            scan: Some(k),
            known: None,
        }
    }
}

/// The two points a hair to either side of the interior scan point `k` (where the scan value
/// is exactly 0), so the sign on each side, and any roots between it and its neighbours, are
/// seen.
///
/// Their values come from the slope at the zero itself (cheap at a solve point: no
/// interpolation), `f(x_k ± δ) = ±δ f' + c δ^2 / 2` with `c` the second difference through the
/// neighbours, where the function is close to linear across them (`|c| h <= 10 |f'|`, so the
/// quadratic term is below 5e-4 of the linear one at `δ = 1e-4 h`); otherwise (a zero that is
/// nearly double, or `f` not exactly 0 there) from evaluations at both points.
fn beside_zero(
    xs: &[f64],
    vs: &[f64],
    k: usize,
    f: &mut impl FnMut(f64) -> (f64, f64),
) -> (Item, Item) {
    let (hl, hr) = (xs[k] - xs[k - 1], xs[k + 1] - xs[k]);
    let delta = 1e-4 * hl.min(hr);
    let (l, r) = (xs[k] - delta, xs[k] + delta);
    let (v0, d0) = f(xs[k]);
    let c = 2.0 * (vs[k + 1] / hr + vs[k - 1] / hl) / (hl + hr);
    let (fl, fr) = if v0 == 0.0 && d0 != 0.0 && (c * hl.max(hr)).abs() <= 10.0 * d0.abs() {
        let bend = 0.5 * c * delta * delta;
        (bend - delta * d0, bend + delta * d0)
    } else {
        (f(l).0, f(r).0)
    };
    (
        Item {
            x: l,
            v: fl,
            scan: None,
            known: None,
        },
        Item {
            x: r,
            v: fr,
            scan: None,
            known: Some(xs[k]),
        },
    )
}

/// One step of the stream at `q` after `p` (and `o` before it, if any): [`scan_steps`]'
/// tests, with the root of a sign change known (the zero), located on the scan (adjacent
/// scan points) or by Brent's method on the bracket otherwise.
fn stream_step(
    xs: &[f64],
    vs: &[f64],
    o: Option<Item>,
    p: Item,
    q: Item,
    f: &mut impl FnMut(f64) -> (f64, f64),
    visit: &mut impl FnMut(f64, bool),
) {
    if p.v * q.v < 0.0 {
        let root = match (q.known, p.scan, q.scan) {
            (Some(x), _, _) => Some(x),
            (None, Some(i), Some(j)) if j == i + 1 => locate_root(f, xs, vs, i),
            _ => brent_root_with(&mut |x| f(x).0, p.x, p.v, q.x, q.v, ROOT_XTOL)
                .ok()
                .map(|r| r.x),
        };
        if let Some(x) = root {
            visit(x, p.v > 0.0);
        }
    } else if let Some(o) = o
        && o.v * p.v > 0.0
        && p.v * q.v > 0.0
        && p.v.abs() < o.v.abs()
        && p.v.abs() < q.v.abs()
    {
        hidden_pair(f, (o.x, o.v), (q.x, q.v), visit);
    }
}

/// [`for_each_root`] for any number of interior zeros: the stream item by item (also the
/// reference the one-zero case is tested against).
fn stream_roots(
    xs: &[f64],
    vs: &[f64],
    f: &mut impl FnMut(f64) -> (f64, f64),
    visit: &mut impl FnMut(f64, bool),
) {
    let n = xs.len();
    let (mut o, mut p): (Option<Item>, Option<Item>) = (None, None);
    for k in 0..n {
        let zero = vs[k] == 0.0 && k > 0 && k + 1 < n;
        let (first, second) = if zero {
            let (l, r) = beside_zero(xs, vs, k, f);
            (l, Some(r))
        } else {
            (Item::scan(xs, vs, k), None)
        };
        for q in core::iter::once(first).chain(second) {
            if let Some(p) = p {
                stream_step(xs, vs, o, p, q, f, visit);
            }
            (o, p) = (p, Some(q));
        }
    }
}

/// The pair of roots of `f` that a dip of `|f|` at a scan point (between `o` and `q`, all
/// three of one sign, the middle one smallest) may hide: the minimum of `sign · f` on
/// `[o, q]`; if it crosses zero, the roots on either side of it, visited in order.
fn hidden_pair(
    f: &mut dyn FnMut(f64) -> (f64, f64),
    o: (f64, f64),
    q: (f64, f64),
    visit: &mut dyn FnMut(f64, bool),
) {
    let sign = o.1.signum();
    let mut f = |x| f(x).0;
    if let Ok(min) = minimize_bounded(|x| sign * f(x), o.0, q.0, ROOT_XTOL)
        && min.f < 0.0
    {
        let fm = sign * min.f;
        if let (Ok(r1), Ok(r2)) = (
            brent_root_with(&mut f, o.0, o.1, min.x, fm, ROOT_XTOL),
            brent_root_with(&mut f, min.x, fm, q.0, q.1, ROOT_XTOL),
        ) {
            visit(r1.x, o.1 > 0.0);
            visit(r2.x, o.1 < 0.0);
        }
    }
}

/// The root of `f` between scan points `i` and `i + 1` (values of opposite signs), to
/// [`ROOT_XTOL`], by Newton's method with the exact slope (`fd` gives `f` and `f'`): started
/// from the root of the cubic through the four scan points around the interval (good to about
/// `h^4` for a smooth `f`, `h` the spacing), each step kept inside the bracket that the
/// evaluations shrink. It stops when a step is below `ROOT_XTOL / 2`, or when the error after
/// the step, about `|f'' / (2 f')| step^2` with `f''` from the last two slopes, is below it
/// with a safety factor of 10 (quadratic convergence: from the cubic's guess, usually two
/// evaluations). Brent's method on the bracket is the safeguard when a step leaves the
/// bracket, a value is not finite, or eight steps were not enough.
fn locate_root(
    fd: &mut dyn FnMut(f64) -> (f64, f64),
    xs: &[f64],
    vs: &[f64],
    i: usize,
) -> Option<f64> {
    let (mut lo, mut flo, mut hi, mut fhi) = (xs[i], vs[i], xs[i + 1], vs[i + 1]);
    let mut x = cubic_root_guess(xs, vs, i);
    // The previous point and slope, for the curvature in the error estimate.
    let mut prev: Option<(f64, f64)> = None;
    for _ in 0..8 {
        let (fx, dfx) = fd(x);
        if !(fx.is_finite() && dfx.is_finite()) || dfx == 0.0 {
            break;
        }
        if fx == 0.0 {
            return Some(x);
        }
        if (fx > 0.0) == (flo > 0.0) {
            (lo, flo) = (x, fx);
        } else {
            (hi, fhi) = (x, fx);
        }
        let step = -fx / dfx;
        let next = x + step;
        if step.abs() <= 0.5 * ROOT_XTOL {
            return Some(next.clamp(lo, hi));
        }
        if let Some((xp, dp)) = prev {
            let curvature = (dfx - dp) / (x - xp);
            let error = (curvature / (2.0 * dfx)).abs() * step * step;
            if 10.0 * error <= 0.5 * ROOT_XTOL && next > lo && next < hi {
                return Some(next);
            }
        }
        if !(next > lo && next < hi) {
            break;
        }
        prev = Some((x, dfx));
        x = next;
    }
    brent_root_with(&mut |x| fd(x).0, lo, flo, hi, fhi, ROOT_XTOL)
        .ok()
        .map(|r| r.x)
}

/// The root in `(xs[i], xs[i + 1])` of the cubic through four neighbouring scan points
/// (Newton's divided differences; Newton's method on the cubic safeguarded by bisection).
fn cubic_root_guess(xs: &[f64], vs: &[f64], i: usize) -> f64 {
    let j = i.saturating_sub(1).min(xs.len() - 4);
    let (z, v) = (&xs[j..j + 4], &vs[j..j + 4]);
    let d01 = (v[1] - v[0]) / (z[1] - z[0]);
    let d12 = (v[2] - v[1]) / (z[2] - z[1]);
    let d23 = (v[3] - v[2]) / (z[3] - z[2]);
    let d012 = (d12 - d01) / (z[2] - z[0]);
    let d123 = (d23 - d12) / (z[3] - z[1]);
    let d0123 = (d123 - d012) / (z[3] - z[0]);
    let cubic = |x: f64| {
        let a2 = d012 + (x - z[2]) * d0123;
        let a1 = d01 + (x - z[1]) * a2;
        let slope = a1 + (x - z[0]) * (a2 + (x - z[1]) * d0123);
        (v[0] + (x - z[0]) * a1, slope)
    };
    let (mut lo, mut hi, flo) = (xs[i], xs[i + 1], vs[i]);
    // The cubic's root is a guess good to about 1e-3 of the spacing: finding it to 1e-8 of the
    // spacing is plenty (Newton's method on the cubic converges quadratically from the secant).
    let close = 1e-8 * (hi - lo);
    let mut x = lo - flo * (hi - lo) / (vs[i + 1] - flo);
    for _ in 0..6 {
        let (c, s) = cubic(x);
        if (c > 0.0) == (flo > 0.0) {
            lo = x;
        } else {
            hi = x;
        }
        let next = x - c / s;
        if next > lo && next < hi {
            let step = next - x;
            x = next;
            if step.abs() <= close {
                break;
            }
        } else {
            x = 0.5 * (lo + hi);
        }
    }
    x
}

/// The largest value of `f` over the scan points and the interior local maxima refined by
/// bounded maximisation: `(x, f(x))`.
fn max_on_grid(xs: &[f64], vs: &[f64], mut f: impl FnMut(f64) -> f64) -> (f64, f64) {
    let mut best = (xs[0], vs[0]);
    for (k, (&x, &v)) in xs.iter().zip(vs).enumerate() {
        if v > best.1 {
            best = (x, v);
        }
        if k > 0
            && k + 1 < xs.len()
            && v >= vs[k - 1]
            && v >= vs[k + 1]
            && let Ok(m) = maximize_bounded(&mut f, xs[k - 1], xs[k + 1], ROOT_XTOL)
            && m.f.is_finite()
            && m.f > best.1
        {
            best = (m.x, m.f);
        }
    }
    best
}

/// `Σ w_j v_j` in four interleaved lanes (independent additions: the loop vectorises).
fn weighted_sum(w: &[f64], v: &[f64]) -> f64 {
    let (w, v) = (&w[..v.len()], v);
    let mut lanes = [0.0; 4];
    let (wc, vc) = (w.chunks_exact(4), v.chunks_exact(4));
    let (wr, vr) = (wc.remainder(), vc.remainder());
    for (a, b) in wc.zip(vc) {
        for l in 0..4 {
            lanes[l] += a[l] * b[l];
        }
    }
    for (l, (a, b)) in wr.iter().zip(vr).enumerate() {
        lanes[l] += a * b;
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3])
}

impl<F: FittedPath> SpectralStance<'_, F> {
    fn grid(&self) -> &'static Grid {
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

    fn to_s(&self, x: f64) -> f64 {
        ((x - self.x0) / (0.5 * (self.x1 - self.x0)) - 1.0).clamp(-1.0, 1.0)
    }

    fn to_x(&self, s: f64) -> f64 {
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

    fn local(&self, x: f64) -> Local {
        Local::new(x, self.family.path(x), self.u_at(x), &self.model)
    }

    /// [`Self::local`] and the time at `x`, from one set of barycentric weights.
    fn local_and_time(&self, x: f64) -> (Local, f64) {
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
    fn node(&self, j: usize) -> Local {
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
    fn node_x(&self, j: usize) -> f64 {
        self.ws.spectral.x[j]
    }

    /// Why the solve points are infeasible: the first failing point's reason, tested in the
    /// analysis' order (the path, the body, the leg's pull, the leg's length).
    fn first_infeasible(&self, f_min: f64, r_max: f64) -> Fallback {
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
    fn analyse(&mut self) -> Result<StanceMetrics, Fallback> {
        let mut scan = core::mem::take(&mut self.ws.spectral.scan);
        let mut extrema = core::mem::take(&mut self.ws.spectral.extrema);
        let out = self.analyse_with(&mut scan, &mut extrema);
        self.ws.spectral.scan = scan;
        self.ws.spectral.extrema = extrema;
        out
    }

    fn analyse_with(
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

impl<F: FittedPath> super::planned::PlannedStance for SpectralStance<'_, F> {
    type Error = core::convert::Infallible;

    fn stance_time_s(&self) -> f64 {
        SpectralStance::stance_time_s(self)
    }

    fn metrics(&mut self) -> Result<StanceMetrics, Self::Error> {
        Ok(SpectralStance::metrics(self))
    }

    fn point(&self, t: f64) -> StancePoint {
        SpectralStance::point(self, t)
    }

    fn for_each_node(&self, visit: &mut dyn FnMut(StancePoint)) {
        let t = &self.ws.spectral.t;
        for (j, &t) in t.iter().enumerate().take(self.grid().n + 1) {
            visit(self.node(j).point(t));
        }
    }

    fn series(&self, sampling: Sampling) -> Vec<SeriesRow> {
        SpectralStance::series(self, sampling)
    }

    fn verify(&mut self) -> Option<Result<Verification, StanceError>> {
        Some(SpectralStance::verify(self))
    }

    fn ends_at_mirror(&self) -> bool {
        self.family.end() == crate::model::StanceEnd::MirrorPoint
    }

    fn spectral_degree(&self) -> Option<usize> {
        Some(self.degree())
    }

    fn coordinate(&self, p: &StancePoint) -> f64 {
        p.x
    }

    /// The point at `x` from one evaluation of `u(x)` and `t(x)` (no inversion of `t(x)`).
    fn point_at_coordinate(&self, x: f64) -> StancePoint {
        let (lo, hi) = self.interval();
        let (local, t) = self.local_and_time(x.clamp(lo.min(hi), lo.max(hi)));
        local.point(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::handwritten::{HandCircle, HandFreeSextic, HandTunedQuartic};
    use crate::stance::plan_stance;
    use crate::test_support::reference;

    fn compare<F: crate::model::Family>(params: &[f64]) -> (usize, f64) {
        let (td, model) = reference();
        let fam = F::fit(&td, &model, params).unwrap();
        let opts = StanceOptions::default();
        let mut ws = Workspace::new();
        let mut ws2 = Workspace::new();
        let mut time = plan_stance(&fam, &td, &model, &opts, &mut ws).unwrap();
        let mt = time.metrics();
        let sp = plan_spectral(&fam, &td, &model, &opts, &mut ws2).unwrap();
        let ms = sp.metrics();
        let pairs = [
            ("stance_time", mt.stance_time_s, ms.stance_time_s),
            ("start_force", mt.start_force_n, ms.start_force_n),
            ("mid_force", mt.mid_force_n, ms.mid_force_n),
            ("mid_time", mt.mid_time_s, ms.mid_time_s),
            ("end_force", mt.end_force_n, ms.end_force_n),
            ("max_force", mt.max_force_n, ms.max_force_n),
            ("max_force_time", mt.max_force_time_s, ms.max_force_time_s),
            ("work", mt.work_j, ms.work_j),
            ("signed_work", mt.signed_work_j, ms.signed_work_j),
            ("peak_power", mt.peak_power_w, ms.peak_power_w),
            (
                "peak_power_time",
                mt.peak_power_time_s,
                ms.peak_power_time_s,
            ),
            ("friction", mt.max_friction_ratio, ms.max_friction_ratio),
            ("jy", mt.vertical_impulse_ns, ms.vertical_impulse_ns),
            ("jx", mt.horizontal_impulse_ns, ms.horizontal_impulse_ns),
            ("e_mid", mt.energy_mid_j, ms.energy_mid_j),
            ("to_vx", mt.takeoff.vx, ms.takeoff.vx),
            ("to_vy", mt.takeoff.vy, ms.takeoff.vy),
        ];
        let mut worst = 0.0f64;
        for (name, a, b) in pairs {
            let scale = a.abs().max(b.abs()).max(match name {
                "start_force" | "end_force" | "jx" => model.weight(),
                "signed_work" => mt.work_j,
                "max_force_time" | "peak_power_time" => mt.stance_time_s,
                _ => 0.0,
            });
            // Equal maxima (the two humps, or the two ends, of a symmetric gait) may be
            // taken at either of two mirrored times: compare with the nearer one.
            let b = match name {
                "max_force_time" | "peak_power_time"
                    if (mt.stance_time_s - b - a).abs() < (a - b).abs() =>
                {
                    mt.stance_time_s - b
                }
                _ => b,
            };
            let e = if scale == 0.0 {
                0.0
            } else {
                (a - b).abs() / scale
            };
            eprintln!("{name:16} {a:.15e} {b:.15e} {e:.2e}");
            worst = worst.max(e);
        }
        assert_eq!(mt.humps, ms.humps);
        eprintln!("degree {} worst {worst:.2e}", sp.degree());
        (sp.degree(), worst)
    }

    /// The roots [`for_each_root`] visits (one interior zero: the scan's own steps around the
    /// stream's) against [`stream_roots`] (the stream item by item), bit for bit, on
    /// functions with a simple zero, a double zero and a nearby sign change at each interior
    /// point, and with a second root hidden between scan points.
    #[test]
    fn one_zero_roots_are_the_streams() {
        let g = cheb::grid(1);
        let xs: Vec<f64> = g.points.iter().map(|&s| 0.3 * s).collect();
        let n = xs.len();
        let mut cases = 0;
        for k in 1..n - 1 {
            let z = xs[k];
            let fs: [&dyn Fn(f64) -> f64; 4] = [
                &|x| (x - z) * (1.0 + x),
                &|x| -(x - z) * (x - z) * (2.0 - x),
                &|x| (x - z) * (x - z - 0.01) * (x + 0.9),
                &|x| (x - z) * ((x - 0.1).powi(2) - 1e-6),
            ];
            for (i, f) in fs.into_iter().enumerate() {
                let vs: Vec<f64> = xs.iter().map(|&x| f(x)).collect();
                assert_eq!(vs[k], 0.0);
                // The slope by central differences: it steers Newton's steps only, and both
                // searches get the same one.
                let mut fd = |x: f64| (f(x), (f(x + 1e-7) - f(x - 1e-7)) / 2e-7);
                let (mut a, mut b) = (Vec::new(), Vec::new());
                for_each_root(&xs, &vs, fd, |x, falling| a.push((x, falling)));
                stream_roots(&xs, &vs, &mut fd, &mut |x, falling| b.push((x, falling)));
                // A simple zero is a root (the double zero of the second touches 0 only).
                assert!(i == 1 || a.iter().any(|&(x, _)| x == z), "{k}: {a:?}");
                assert_eq!(a, b, "zero at {k}");
                cases += 1;
            }
        }
        assert_eq!(cases, 4 * (n - 2));
    }

    /// The solve's AVX2 copy (taken on processors that have it) gives the portable code's
    /// bits at every degree: the points' `u`, `1 / xd` and `t`.
    #[test]
    fn the_vector_solve_gives_the_portable_bits() {
        let (td, model) = reference();
        let fam = <HandFreeSextic as crate::model::Family>::fit(&td, &model, &[-12.24]).unwrap();
        let (x0, x1) = (td.x0, -td.x0);
        for level in 0..DEGREES.len() {
            let (mut a, mut b) = (SpectralBuffers::default(), SpectralBuffers::default());
            let ra = solve_level(&fam, &td, &model, x0, x1, level, 0.0, &mut a);
            let rb = solve_level_body(&fam, &td, &model, x0, x1, level, 0.0, &mut b);
            // Tolerance 0: never resolved, but every buffer is filled first.
            assert_eq!(
                (ra, rb),
                (Err(Fallback::Unresolved), Err(Fallback::Unresolved))
            );
            assert_eq!(
                (&a.u, &a.inv_xd, &a.x),
                (&b.u, &b.inv_xd, &b.x),
                "level {level}"
            );
        }
        let (mut a, mut b) = (SpectralBuffers::default(), SpectralBuffers::default());
        let tol = chop_tolerance(1e-10);
        solve_level(&fam, &td, &model, x0, x1, 2, tol, &mut a).unwrap();
        solve_level_body(&fam, &td, &model, x0, x1, 2, tol, &mut b).unwrap();
        assert_eq!(a.t, b.t);
    }

    /// Beside a simple zero, the values from the slope are the function's to 1e-3 of
    /// themselves (and of its signs); beside a nearly double zero they are the function's own.
    #[test]
    fn beside_a_zero_the_slope_gives_the_values() {
        let g = cheb::grid(1);
        let xs: Vec<f64> = g.points.iter().map(|&s| 0.3 * s).collect();
        for k in 1..xs.len() - 1 {
            let z = xs[k];
            let simple = |x: f64| ((x - z) * (1.0 + 3.0 * x), 1.0 + 3.0 * x + 3.0 * (x - z));
            // A second root 1% of the spacing away: nearly double.
            let e = 0.01 * (xs[k + 1] - xs[k]);
            let double = |x: f64| ((x - z) * (x - z - e), 2.0 * (x - z) - e);
            let vs: Vec<f64> = xs.iter().map(|&x| simple(x).0).collect();
            let (l, r) = beside_zero(&xs, &vs, k, &mut { simple });
            for it in [l, r] {
                let exact = simple(it.x).0;
                assert!(
                    (it.v - exact).abs() <= 1e-3 * exact.abs(),
                    "{k}: {} {exact}",
                    it.v
                );
            }
            let vs: Vec<f64> = xs.iter().map(|&x| double(x).0).collect();
            let (l, r) = beside_zero(&xs, &vs, k, &mut { double });
            assert_eq!((l.v, r.v), (double(l.x).0, double(r.x).0));
        }
    }

    /// The second derivatives that give Newton's method its slopes, against central
    /// differences of the first derivatives along solved stances (the interpolant of `u`;
    /// `u' = x q` is the ODE's, exact to its resolution), to 1e-6 of their scale.
    #[test]
    fn second_derivatives_are_the_slopes_of_the_first() {
        let (td, model) = reference();
        let m = model;
        for a in [-12.24, 5.0] {
            let fam = <HandFreeSextic as crate::model::Family>::fit(&td, &model, &[a]).unwrap();
            let mut ws = Workspace::new();
            let st = plan_spectral(&fam, &td, &model, &StanceOptions::default(), &mut ws).unwrap();
            let (x0, x1) = st.interval();
            let h = 1e-5;
            let dforce = |x: f64| {
                let l = st.local(x);
                l.force_dx_with(&m, l.dq())
            };
            let dpower = |x: f64| {
                let l = st.local(x);
                l.power_dx_with(&m, l.dq(), 1.0 / l.xd)
            };
            let mut worst = [0.0f64; 4]; // errors and scales of F'' and P''
            for k in 1..40 {
                let x = x0 + (x1 - x0) * k as f64 / 40.0;
                let l = st.local(x);
                let dq = l.dq();
                let (f2, p2) = (l.force_d2x(&m, dq), l.power_d2x(&m, dq, 1.0 / l.xd));
                let fd_f = (dforce(x + h) - dforce(x - h)) / (2.0 * h);
                let fd_p = (dpower(x + h) - dpower(x - h)) / (2.0 * h);
                worst[0] = worst[0].max((f2 - fd_f).abs());
                worst[1] = worst[1].max((p2 - fd_p).abs());
                worst[2] = worst[2].max(f2.abs());
                worst[3] = worst[3].max(p2.abs());
            }
            assert!(worst[0] <= 1e-6 * worst[2], "a = {a}: F'' {worst:?}");
            assert!(worst[1] <= 1e-6 * worst[3], "a = {a}: P'' {worst:?}");
        }
    }

    #[test]
    fn agrees_with_the_time_planner() {
        for (d, w) in [
            compare::<HandTunedQuartic>(&[]),
            compare::<HandFreeSextic>(&[-12.24]),
            compare::<HandFreeSextic>(&[5.0]),
            compare::<HandCircle>(&[]),
        ] {
            assert!(w < 1e-9 && d <= 64, "{d} {w}");
        }
    }
}
