//! Roots and maxima of a function known at the points of a grid with its value and slope
//! anywhere (the interpolant of a solve): sign changes located by Brent's method, pairs of
//! roots hidden between points, the largest value, and a quadrature's weighted sum. Nothing
//! here knows the physics of what it is handed.

use crate::optimize::{brent_root_with, maximize_bounded, minimize_bounded};

/// Root tolerance in x for located extrema and sign changes, m.
const ROOT_XTOL: f64 = 1e-13;

/// How far from a located extremum of a function a value of it may be taken, corrected by
/// half its slope times the distance, m (see its use).
pub(crate) const FLAT_XTOL: f64 = 1e-6;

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
pub(crate) fn for_each_root(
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
pub(crate) fn max_on_grid(xs: &[f64], vs: &[f64], mut f: impl FnMut(f64) -> f64) -> (f64, f64) {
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
pub(crate) fn weighted_sum(w: &[f64], v: &[f64]) -> f64 {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cheb;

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
}
