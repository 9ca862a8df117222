//! Event location: sign changes of the event functions between accepted step ends, located on
//! the dense output by Brent's method.
//!
//! References: R. P. Brent, "Algorithms for Minimization without Derivatives", Prentice-Hall
//! 1973, Chapter 4 (procedure `zero`, here after the netlib Fortran `zeroin`); event location
//! on the continuous extension as in Hairer, Norsett & Wanner, "Solving ODEs I", 2nd ed.,
//! Section II.6 ("Dense Output ... Event Location").
//!
//! Rules (mod.rs and docs/model.md "Events and metrics: the traps"):
//! - a crossing is `g_prev < 0 <= g_new` (Rising) or `g_prev > 0 >= g_new` (Falling) between
//!   consecutive accepted step ends; a function that is exactly zero at a step end has no sign
//!   there, so a root at the start time never opens a crossing and its reference sign comes
//!   from the end of the first step;
//! - a located crossing within `START_WINDOW (1 + |t0|)` of the start time is a root at the
//!   start and is ignored;
//! - the reported time is the end of the final bracket on the far side of the crossing (where
//!   `g` has reached or passed zero), at most `LOCATE_TOL` (plus rounding) from the root;
//! - the earliest terminal crossing stops the solve; terminal crossings within `TIE_WINDOW
//!   (1 + |t|)` of it are simultaneous and the lowest index wins, also when a step end falls
//!   between them (the window is probed past the step end);
//! - a zero touched without a sign change between step ends is not an event (and neither are
//!   two crossings inside one step that leave the sign at the step ends unchanged).

use super::{DenseStep, Direction, EventHit, EventSpec, TIE_WINDOW};

/// Bracket width (s) at which a crossing counts as located.
pub(super) const LOCATE_TOL: f64 = 1e-12;

/// Crossings this close (relative to `1 + |t0|`) to the start time are roots at the start.
pub(super) const START_WINDOW: f64 = 2e-12;

/// Does `g` change sign from `g_prev` to `g_new` in the direction that counts?
#[inline]
pub(super) fn crosses(direction: Direction, g_prev: f64, g_new: f64) -> bool {
    let rising = g_prev < 0.0 && g_new >= 0.0;
    let falling = g_prev > 0.0 && g_new <= 0.0;
    match direction {
        Direction::Rising => rising,
        Direction::Falling => falling,
        Direction::Either => rising || falling,
    }
}

/// Brent's `zeroin` (the one in [`crate::optimize`]) on `[a, b]` with `fa = g(a) != 0` and
/// `fb = g(b)` of the other sign (or 0). Returns the end of the final bracket on the side of
/// `b` (`g * fa <= 0` there), within `tol` (plus `4 eps |t|`) of a root.
pub(super) fn brent<G: FnMut(f64) -> f64>(g: G, a: f64, fa: f64, b: f64, fb: f64, tol: f64) -> f64 {
    match crate::optimize::brent_root_with(g, a, fa, b, fb, tol) {
        Ok(r) if r.f == 0.0 || r.f * fa < 0.0 => r.x,
        Ok(r) => r.other_end,
        // A non-finite value inside the bracket, or no convergence: b is still past the
        // crossing, only less precisely located.
        Err(_) => b,
    }
}

/// A crossing located inside the current step.
#[derive(Clone, Copy, Debug)]
struct Crossing {
    t: f64,
    index: usize,
}

/// Locates every crossing of the step `step` (from `g_prev` at its start to `g_new` at its
/// end), records the non-terminal ones in time order up to the stopping time, and returns the
/// terminal hit that stops the solve, if any. Crossings at or before `t_ignore` (the start of
/// the solve plus `START_WINDOW`) are roots at the start and are skipped. When the tie window
/// of the earliest terminal crossing reaches past the step end, lower-index terminal events
/// are probed up to the window's end (at most `t_limit`, the solve's end) on the step's
/// polynomial, extrapolated by at most `TIE_WINDOW (1 + |t|)`: a tie split by a step end is
/// still a tie.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(super) fn process_step<G, const N: usize, const M: usize>(
    events: &mut G,
    specs: &[EventSpec; M],
    step: &DenseStep<N>,
    g_prev: &[f64; M],
    g_new: &[f64; M],
    t_ignore: f64,
    t_limit: f64,
    hits: &mut Vec<EventHit<N>>,
) -> Option<EventHit<N>>
where
    G: FnMut(f64, &nalgebra::SVector<f64, N>) -> [f64; M],
{
    let mut found = [Crossing { t: 0.0, index: 0 }; M];
    let mut n = 0;
    let (a, b) = (step.t0, step.t1());
    for (index, spec) in specs.iter().enumerate() {
        let (fa, fb) = (g_prev[index], g_new[index]);
        if !crosses(spec.direction, fa, fb) {
            continue;
        }
        let t = brent(
            |s| events(s, &step.eval(s))[index],
            a,
            fa,
            b,
            fb,
            LOCATE_TOL,
        );
        if t > t_ignore {
            found[n] = Crossing { t, index };
            n += 1;
        }
    }
    if n == 0 {
        return None;
    }
    let found = &mut found[..n];
    found.sort_unstable_by(|x, y| x.t.total_cmp(&y.t).then(x.index.cmp(&y.index)));

    // The earliest terminal crossing, then the lowest index among those tied with it.
    let mut winner = None;
    if let Some(first) = found.iter().find(|c| specs[c.index].terminal) {
        let window = first.t + TIE_WINDOW * (1.0 + first.t.abs());
        let mut w = found
            .iter()
            .filter(|c| specs[c.index].terminal && c.t <= window)
            .min_by_key(|c| c.index)
            .copied()
            .unwrap_or(*first);
        // The tie window reaches past the step end: a lower-index terminal event may cross
        // just after it. Probe the window's end on the (extrapolated) step polynomial.
        let window = window.min(t_limit);
        if window > b && specs[..w.index].iter().any(|s| s.terminal) {
            let g_probe = events(window, &step.eval(window));
            for (index, spec) in specs[..w.index].iter().enumerate() {
                let (fb, fp) = (g_new[index], g_probe[index]);
                if spec.terminal && crosses(spec.direction, fb, fp) {
                    let g = |s| events(s, &step.eval(s))[index];
                    let t = brent(g, b, fb, window, fp, LOCATE_TOL);
                    w = Crossing { t, index };
                    break;
                }
            }
        }
        winner = Some(w);
    }
    let t_stop = winner.map_or(f64::INFINITY, |w| w.t);
    for c in found.iter() {
        if !specs[c.index].terminal && c.t <= t_stop {
            hits.push(EventHit {
                index: c.index,
                t: c.t,
                y: step.eval(c.t),
            });
        }
    }
    winner.map(|w| {
        let hit = EventHit {
            index: w.index,
            t: w.t,
            y: step.eval(w.t),
        };
        hits.push(hit);
        hit
    })
}
