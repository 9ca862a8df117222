//! Adaptive explicit Runge-Kutta with dense output and event location (design.md
//! "integrate/"). Reference: Hairer, Norsett & Wanner, "Solving ODEs I", DOPRI5 (5(4) with
//! the 4th-order continuous extension).
//!
//! API CONTRACT (stance, SLIP, verification are written against it; keep these signatures):
//! - `Dopri5<N>` owns a reusable workspace: the dense output of the last solve and its event
//!   hits. `solve` clears and refills it (keeping capacity: a second solve of similar length
//!   allocates nothing).
//! - Events: `events(t, &y) -> [f64; M]` evaluates all M event functions at once (so they can
//!   share work); `specs[i]` gives each one's direction and whether it is terminal. A crossing
//!   is located on the dense output to 1e-12 in t. A root at the start time is never
//!   reported. A zero that is touched but not crossed is not an event. Terminal events found
//!   within `TIE_WINDOW` of the earliest terminal one count as simultaneous and the lowest
//!   index wins (the stance lists the mirror point first so that it wins ties).

use nalgebra::SVector;

/// Terminal events closer than this (s, relative to `1 + |t|`) count as simultaneous.
pub const TIE_WINDOW: f64 = 1e-9;

/// Error control: `err_i <= atol + rtol * max(|y_i|, |y_new_i|)` per component (RMS norm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    pub rtol: f64,
    pub atol: f64,
}

impl Tolerance {
    /// `rtol` with `atol = rtol` (states here are O(1) in SI units).
    pub fn new(rtol: f64) -> Self {
        Tolerance { rtol, atol: rtol }
    }
}

/// Which sign changes of an event function count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// From negative to non-negative.
    Rising,
    /// From positive to non-positive.
    Falling,
    Either,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EventSpec {
    pub direction: Direction,
    pub terminal: bool,
}

/// A located event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventHit<const N: usize> {
    /// Index into the `specs` array.
    pub index: usize,
    pub t: f64,
    pub y: SVector<f64, N>,
}

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome<const N: usize> {
    pub t: f64,
    pub y: SVector<f64, N>,
    /// The terminal event that stopped the solve; `None` when `t_end` was reached.
    pub terminal: Option<EventHit<N>>,
}

/// Work counters of the last solve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    pub accepted: usize,
    pub rejected: usize,
    pub evaluations: usize,
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IntegrateError {
    #[error("tolerance rtol = {rtol}, atol = {atol} must be positive and finite (rtol >= 1e-14)")]
    BadTolerance { rtol: f64, atol: f64 },
    #[error("step size underflow at t = {t} s")]
    StepTooSmall { t: f64 },
    #[error("more than {max} steps before t = {t} s")]
    TooManySteps { t: f64, max: usize },
    #[error("the right-hand side is not finite at t = {t} s")]
    NonFinite { t: f64 },
}

/// One accepted step's continuous extension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenseStep<const N: usize> {
    pub t0: f64,
    pub h: f64,
    // implementation private: interpolation coefficients
}

impl<const N: usize> DenseStep<N> {
    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }
    /// The interpolated state at `t` in `[t0, t0 + h]`.
    pub fn eval(&self, t: f64) -> SVector<f64, N> {
        let _ = t;
        todo!()
    }
}

/// The dense output of the last solve: continuous over `[t_start, t_end]`.
#[derive(Clone, Copy, Debug)]
pub struct DenseOutput<'a, const N: usize> {
    pub steps: &'a [DenseStep<N>],
}

impl<const N: usize> DenseOutput<'_, N> {
    pub fn t_start(&self) -> f64 {
        todo!()
    }
    pub fn t_end(&self) -> f64 {
        todo!()
    }
    /// The state at `t` (clamped to the solved interval); binary search over steps.
    pub fn eval(&self, t: f64) -> SVector<f64, N> {
        let _ = t;
        todo!()
    }
}

/// DOPRI5 with its workspace.
#[derive(Clone, Debug, Default)]
pub struct Dopri5<const N: usize> {
    // implementation private: Vec<DenseStep<N>>, Vec<EventHit<N>>, Stats, ...
}

impl<const N: usize> Dopri5<N> {
    pub fn new() -> Self {
        todo!()
    }

    /// Integrates `y' = f(t, y)` from `(t0, y0)` until `t_end` or the first terminal event.
    #[allow(clippy::too_many_arguments)]
    pub fn solve<F, G, const M: usize>(
        &mut self,
        tol: Tolerance,
        f: F,
        t0: f64,
        y0: SVector<f64, N>,
        t_end: f64,
        events: G,
        specs: &[EventSpec; M],
    ) -> Result<Outcome<N>, IntegrateError>
    where
        F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
        G: FnMut(f64, &SVector<f64, N>) -> [f64; M],
    {
        let _ = (tol, f, t0, y0, t_end, events, specs);
        todo!()
    }

    /// The last solve's dense output.
    pub fn dense(&self) -> DenseOutput<'_, N> {
        todo!()
    }

    /// Every event located in the last solve (non-terminal ones and the terminal one), in time order.
    pub fn events(&self) -> &[EventHit<N>] {
        todo!()
    }

    pub fn stats(&self) -> Stats {
        todo!()
    }
}
