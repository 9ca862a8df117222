//! Scalar root finding and bounded minimisation.
//!
//! References: R. P. Brent, "Algorithms for Minimization without Derivatives" (1973):
//! chapter 4 (`zeroin`: bisection + secant + inverse quadratic interpolation on a bracket) and
//! chapter 5 (`localmin`: golden section + parabolic interpolation on a bounded interval).
//! Both guarantee convergence on a bracket/interval and stop on a tolerance in `x`.
//!
//! Every entry point has a fallible `try_` form whose objective returns `Result`, so that a
//! failing evaluation (an infeasible gait inside an optimisation over a design parameter)
//! stops the search with that error instead of poisoning it with a NaN.

use core::convert::Infallible;

/// Why a root or minimum could not be found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OptimizeError {
    #[error(
        "no sign change on the bracket [{a}, {b}]: f(a) = {fa:e}, f(b) = {fb:e} (a root needs opposite signs)"
    )]
    /// The bracket's ends have the same sign.
    NoSignChange {
        /// Lower end.
        a: f64,
        /// Upper end.
        b: f64,
        /// `f(a)`.
        fa: f64,
        /// `f(b)`.
        fb: f64,
    },
    #[error("interval [{a}, {b}] must be finite with a < b")]
    /// The interval is not finite or not increasing.
    BadInterval {
        /// Lower end.
        a: f64,
        /// Upper end.
        b: f64,
    },
    #[error("tolerance {xtol} must be positive and finite")]
    /// The tolerance is not positive and finite.
    BadTolerance {
        /// The tolerance given (in `x`'s units).
        xtol: f64,
    },
    #[error("the objective is not finite at x = {x} (f = {f})")]
    /// The objective returned NaN or infinity.
    NonFinite {
        /// Where.
        x: f64,
        /// The value returned.
        f: f64,
    },
    #[error("no convergence in {iterations} iterations (interval width {width:e})")]
    /// The iteration cap was reached.
    NoConvergence {
        /// Iterations taken.
        iterations: usize,
        /// The final interval's width.
        width: f64,
    },
}

/// A failure of the search itself or of one objective evaluation.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TryOptimizeError<E> {
    /// The search failed.
    #[error(transparent)]
    Optimize(#[from] OptimizeError),
    #[error("objective failed at x = {x}: {source}")]
    /// An objective evaluation failed.
    Objective {
        /// Where.
        x: f64,
        /// The objective's error.
        source: E,
    },
}

impl TryOptimizeError<Infallible> {
    fn into_plain(self) -> OptimizeError {
        match self {
            TryOptimizeError::Optimize(e) => e,
            TryOptimizeError::Objective { source, .. } => match source {},
        }
    }
}

/// A located root.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Root {
    /// The root's location.
    pub x: f64,
    /// `f(x)`.
    pub f: f64,
    /// The other end of the final bracket (where `f` has the sign opposite to `f(x)`); `x`
    /// itself when `f(x) = 0`. Event location reports the end past the crossing.
    pub other_end: f64,
    /// Objective evaluations used.
    pub evaluations: usize,
}

/// A located minimum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Minimum {
    /// The minimum's location.
    pub x: f64,
    /// `f(x)`.
    pub f: f64,
    /// Objective evaluations used.
    pub evaluations: usize,
}

const MAX_ITER: usize = 200;

fn check_interval(a: f64, b: f64, xtol: f64) -> Result<(), OptimizeError> {
    if !(xtol.is_finite() && xtol > 0.0) {
        return Err(OptimizeError::BadTolerance { xtol });
    }
    if !(a.is_finite() && b.is_finite()) {
        return Err(OptimizeError::BadInterval { a, b });
    }
    Ok(())
}

/// A root of `f` on the bracket `[a, b]` (either order) to `xtol` in `x`.
pub fn brent_root(
    f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    xtol: f64,
) -> Result<Root, OptimizeError> {
    let mut f = f;
    try_brent_root(|x| Ok::<_, Infallible>(f(x)), a, b, xtol).map_err(TryOptimizeError::into_plain)
}

/// [`brent_root`] with a fallible objective.
pub fn try_brent_root<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    a: f64,
    b: f64,
    xtol: f64,
) -> Result<Root, TryOptimizeError<E>> {
    check_interval(a, b, xtol)?;
    let fa = f(a).map_err(|source| TryOptimizeError::Objective { x: a, source })?;
    let fb = f(b).map_err(|source| TryOptimizeError::Objective { x: b, source })?;
    try_brent_root_with(f, a, fa, b, fb, xtol, 2)
}

/// [`brent_root`] when `f(a)` and `f(b)` are already known (saves two evaluations).
pub fn brent_root_with(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    fa: f64,
    b: f64,
    fb: f64,
    xtol: f64,
) -> Result<Root, OptimizeError> {
    check_interval(a, b, xtol)?;
    try_brent_root_with(|x| Ok::<_, Infallible>(f(x)), a, fa, b, fb, xtol, 0)
        .map_err(TryOptimizeError::into_plain)
}

/// Brent's `zeroin`.
fn try_brent_root_with<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    a: f64,
    fa: f64,
    b: f64,
    fb: f64,
    xtol: f64,
    mut evaluations: usize,
) -> Result<Root, TryOptimizeError<E>> {
    for (x, v) in [(a, fa), (b, fb)] {
        if !v.is_finite() {
            return Err(OptimizeError::NonFinite { x, f: v }.into());
        }
    }
    if fa == 0.0 {
        return Ok(Root {
            x: a,
            f: fa,
            other_end: a,
            evaluations,
        });
    }
    if fb == 0.0 {
        return Ok(Root {
            x: b,
            f: fb,
            other_end: b,
            evaluations,
        });
    }
    if (fa > 0.0) == (fb > 0.0) {
        return Err(OptimizeError::NoSignChange { a, b, fa, fb }.into());
    }
    // b: best estimate; a: previous b; c: contrapoint (f(b), f(c) of opposite signs).
    let (mut a, mut fa, mut b, mut fb) = (a, fa, b, fb);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..MAX_ITER {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok(Root {
                x: b,
                f: fb,
                other_end: if fb == 0.0 { b } else { c },
                evaluations,
            });
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            // Secant or inverse quadratic interpolation.
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b).map_err(|source| TryOptimizeError::Objective { x: b, source })?;
        evaluations += 1;
        if !fb.is_finite() {
            return Err(OptimizeError::NonFinite { x: b, f: fb }.into());
        }
    }
    Err(OptimizeError::NoConvergence {
        iterations: MAX_ITER,
        width: (c - b).abs(),
    }
    .into())
}

/// A minimum of `f` on `[lo, hi]` to `xtol` in `x` (a local minimum; the global one for
/// unimodal `f`). The ends are candidates: a minimum at a bound is found to `xtol`.
pub fn minimize_bounded(
    f: impl FnMut(f64) -> f64,
    lo: f64,
    hi: f64,
    xtol: f64,
) -> Result<Minimum, OptimizeError> {
    let mut f = f;
    try_minimize_bounded(|x| Ok::<_, Infallible>(f(x)), lo, hi, xtol)
        .map_err(TryOptimizeError::into_plain)
}

/// [`minimize_bounded`] with a fallible objective.
pub fn try_minimize_bounded<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    lo: f64,
    hi: f64,
    xtol: f64,
) -> Result<Minimum, TryOptimizeError<E>> {
    check_interval(lo, hi, xtol)?;
    if lo >= hi {
        return Err(OptimizeError::BadInterval { a: lo, b: hi }.into());
    }
    let mut eval = |x: f64| -> Result<f64, TryOptimizeError<E>> {
        let v = f(x).map_err(|source| TryOptimizeError::Objective { x, source })?;
        if v.is_nan() {
            return Err(OptimizeError::NonFinite { x, f: v }.into());
        }
        Ok(v)
    };
    // Brent's localmin: golden section with parabolic steps.
    let golden = 0.5 * (3.0 - 5f64.sqrt());
    let (mut a, mut b) = (lo, hi);
    let mut x = a + golden * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = eval(x)?;
    let (mut fw, mut fv) = (fx, fx);
    let mut evaluations = 1;
    let (mut d, mut e) = (0.0f64, 0.0f64);
    let mut converged = false;
    for _ in 0..MAX_ITER {
        let xm = 0.5 * (a + b);
        let tol1 = f64::EPSILON.sqrt() * 1e-4 * x.abs() + xtol / 3.0;
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            converged = true;
            break;
        }
        let mut golden_step = true;
        if e.abs() > tol1 {
            // Parabola through x, w, v.
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            let etemp = e;
            if p.abs() < (0.5 * q * etemp).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                golden_step = false;
            }
        }
        if golden_step {
            e = if x >= xm { a - x } else { b - x };
            d = golden * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = eval(u)?;
        evaluations += 1;
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            v = w;
            fv = fw;
            w = x;
            fw = fx;
            x = u;
            fx = fu;
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                v = w;
                fv = fw;
                w = u;
                fw = fu;
            } else if fu <= fv || v == x || v == w {
                v = u;
                fv = fu;
            }
        }
    }
    if !converged {
        return Err(OptimizeError::NoConvergence {
            iterations: MAX_ITER,
            width: b - a,
        }
        .into());
    }
    // localmin never evaluates the bounds themselves; a monotone objective converges to
    // within xtol of a bound, so compare with the bound to report the true minimum there.
    for bound in [lo, hi] {
        if (x - bound).abs() <= xtol {
            let fb = eval(bound)?;
            evaluations += 1;
            if fb < fx {
                x = bound;
                fx = fb;
            }
        }
    }
    if !fx.is_finite() {
        return Err(OptimizeError::NonFinite { x, f: fx }.into());
    }
    Ok(Minimum {
        x,
        f: fx,
        evaluations,
    })
}

/// A maximum of `f` on `[lo, hi]` to `xtol` (minimises `-f`).
pub fn maximize_bounded(
    mut f: impl FnMut(f64) -> f64,
    lo: f64,
    hi: f64,
    xtol: f64,
) -> Result<Minimum, OptimizeError> {
    let m = minimize_bounded(|x| -f(x), lo, hi, xtol)?;
    Ok(Minimum { f: -m.f, ..m })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn root_of_cubic_and_cos() {
        let r = brent_root(|x| x * x * x - 2.0 * x - 5.0, 2.0, 3.0, 1e-14).unwrap();
        assert!((r.x - 2.094_551_481_542_326_5).abs() < 1e-13, "{r:?}");
        let r = brent_root(f64::cos, 3.0, 0.5, 1e-15).unwrap();
        assert!((r.x - core::f64::consts::FRAC_PI_2).abs() < 1e-14);
        assert!(r.evaluations < 20, "{r:?}");
        // A root at a bracket end is returned as is.
        let r = brent_root(|x| x - 1.0, 1.0, 2.0, 1e-12).unwrap();
        assert_eq!(r.x, 1.0);
    }

    #[test]
    fn root_tolerance_is_honoured_on_a_flat_function() {
        // (x - 1/3)^5 is flat at its root: the x tolerance, not |f|, must decide.
        let r = brent_root(|x: f64| (x - 1.0 / 3.0).powi(5), 0.0, 1.0, 1e-10).unwrap();
        assert!((r.x - 1.0 / 3.0).abs() < 2e-10, "{r:?}");
    }

    #[test]
    fn root_bad_brackets() {
        assert!(matches!(
            brent_root(|x| x * x + 1.0, -1.0, 1.0, 1e-12),
            Err(OptimizeError::NoSignChange { .. })
        ));
        assert!(matches!(
            brent_root(|x| x, f64::NAN, 1.0, 1e-12),
            Err(OptimizeError::BadInterval { .. })
        ));
        assert!(matches!(
            brent_root(|x| x, -1.0, 1.0, 0.0),
            Err(OptimizeError::BadTolerance { .. })
        ));
        assert!(matches!(
            brent_root(
                |x| if x > 0.5 { f64::NAN } else { x - 0.7 },
                0.0,
                1.0,
                1e-12
            ),
            Err(OptimizeError::NonFinite { .. })
        ));
    }

    #[test]
    fn fallible_objective_stops_the_search() {
        let r = try_brent_root(
            |x: f64| {
                if x > 0.6 {
                    Err("infeasible")
                } else {
                    Ok(x - 0.5)
                }
            },
            0.0,
            0.55,
            1e-12,
        );
        assert!((r.unwrap().x - 0.5).abs() < 1e-12);
        let r = try_minimize_bounded(
            |x: f64| if x > 0.9 { Err("infeasible") } else { Ok(-x) },
            0.0,
            1.0,
            1e-6,
        );
        assert!(
            matches!(r, Err(TryOptimizeError::Objective { x, source: "infeasible" }) if x > 0.9),
            "{r:?}"
        );
    }

    #[test]
    fn minimum_of_parabola_quartic_and_cosh() {
        let m = minimize_bounded(|x| (x - 0.3).powi(2), -2.0, 5.0, 1e-10).unwrap();
        assert!((m.x - 0.3).abs() < 1e-9, "{m:?}");
        // Offset by 1, f is flat to rounding within sqrt(eps) of the minimum.
        let m = minimize_bounded(|x| (x - 0.3).powi(2) + 1.0, -2.0, 5.0, 1e-10).unwrap();
        assert!(
            (m.x - 0.3).abs() < 3e-8 && (m.f - 1.0).abs() < 1e-15,
            "{m:?}"
        );
        // A flat minimum: the x tolerance holds only to its square root in f.
        let m = minimize_bounded(|x: f64| (x + 1.5).powi(4), -3.0, 0.0, 1e-6).unwrap();
        assert!((m.x + 1.5).abs() < 1e-3, "{m:?}");
        let m = minimize_bounded(|x: f64| (x - 0.7).cosh(), -10.0, 10.0, 1e-8).unwrap();
        assert!((m.x - 0.7).abs() < 1e-7, "{m:?}");
        assert!(m.evaluations < 40, "{m:?}");
        let m = maximize_bounded(f64::sin, 0.0, 3.0, 1e-9).unwrap();
        assert!((m.x - core::f64::consts::FRAC_PI_2).abs() < 1e-8 && (m.f - 1.0).abs() < 1e-15);
    }

    #[test]
    fn minimum_at_a_bound_and_bad_interval() {
        let m = minimize_bounded(|x| x, 1.0, 2.0, 1e-9).unwrap();
        assert_eq!(m.x, 1.0);
        let m = minimize_bounded(|x| -x, 1.0, 2.0, 1e-9).unwrap();
        assert_eq!(m.x, 2.0);
        assert!(matches!(
            minimize_bounded(|x| x, 2.0, 1.0, 1e-9),
            Err(OptimizeError::BadInterval { .. })
        ));
        assert!(matches!(
            minimize_bounded(|_| f64::NAN, 0.0, 1.0, 1e-9),
            Err(OptimizeError::NonFinite { .. })
        ));
    }
}
