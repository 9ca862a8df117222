//! One solve of `u' = a + b u` and of the time on a Chebyshev grid of one degree (docs/model.md
//! "Solving it spectrally"), with an AVX2 build of the same body.

use super::Fallback;
use super::buffers::{PathColumns, SpectralBuffers};
use crate::cheb;
use crate::model::{FittedPath, Model, TouchDown};

/// One solve at `DEGREES[level]`: `u` and `t` at the points, or why not.
#[allow(clippy::too_many_arguments)]
#[inline(never)] // once per degree tried; kept out of line so profiles attribute its cost
pub(super) fn solve_level<F: FittedPath>(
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
pub(super) fn solve_level_avx2<F: FittedPath>(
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
pub(super) fn solve_level_body<F: FittedPath>(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cheb::{DEGREES, chop_tolerance};
    use crate::handwritten::HandFreeSextic;
    use crate::test_support::reference;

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
}
