//! Adaptive explicit Runge-Kutta with dense output and event location (docs/design.md
//! "integrate/"). Reference: Hairer, Norsett & Wanner, "Solving ODEs I", DOPRI5 (5(4) with
//! the 4th-order continuous extension) and DOP853 (8(5,3) with the 7th-order continuous
//! extension `CONTD8`), selected by [`Method`] on the same workspace type.
//!
//! API CONTRACT (stance, SLIP, verification are written against it; keep these signatures):
//! - `RungeKutta<N>` owns a reusable workspace: the dense output of the last solve and its event
//!   hits. `solve` clears and refills it (keeping capacity: a second solve of similar length
//!   allocates nothing).
//! - Events: `events(t, &y) -> [f64; M]` evaluates all M event functions at once (so they can
//!   share work); `specs[i]` gives each one's direction and whether it is terminal. A crossing
//!   is located on the dense output to 1e-12 in t. A root at the start time is never
//!   reported. A zero that is touched but not crossed is not an event. Terminal events found
//!   within `TIE_WINDOW` of the earliest terminal one count as simultaneous and the lowest
//!   index wins (the stance lists the mirror point first so that it wins ties).
//!
//! Files: `dopri5.rs` (tableau, step attempt, error norm, controller, initial step),
//! `dop853.rs` (the DOP853 tableau, step attempt, error norm and dense coefficients),
//! `dense.rs` (continuous extension and its lookup, `DenseStep` and `DenseOutput`; one
//! polynomial form holds both methods' interpolants), `events.rs`
//! (crossings and Brent root location), `solve.rs` (the step loop, generic over the method),
//! `tests.rs`.
//!
//! Semantics fixed here beyond the contract:
//! - `t_end <= t0` (or `t_end` NaN) is not an error: `solve` returns `(t0, y0)` at once, with a
//!   dense output of one zero-length step holding `y0`, no events and no evaluations.
//!   `t_end = +inf` is allowed (integrate until a terminal event or `TooManySteps`).
//! - A non-finite `t0` or `y0`, or a non-finite `f(t0, y0)`, is `NonFinite` at once; a step
//!   whose stages are not finite is retried with a 4x smaller step (up to 12 times in a row)
//!   before `NonFinite`.
//! - `TooManySteps` counts step attempts (accepted and rejected), default
//!   [`DEFAULT_MAX_STEPS`].
//! - Events (details in `events.rs`): an event exactly 0 at `t0` takes its reference sign from
//!   the end of the first step; a located crossing within `2e-12 (1 + |t0|)` of `t0` is a root
//!   at the start and is ignored. The reported time is the end of the final root bracket on
//!   the far side of the crossing (`g` has reached or passed zero there), within 1e-12 s of
//!   the root of `g(t, dense(t))`; `EventHit::y` is the dense state there. A terminal event
//!   ends the solve at its time: `Outcome::{t, y}` are the hit's, the dense output ends
//!   there, and non-terminal crossings after it (in the same step) are dropped.
//! - An event whose value at a step end is NaN has no sign there (no crossing into or out of
//!   it). Two sign changes inside one step that leave the end signs equal are not seen; cap
//!   the step with [`RungeKutta::with_max_step_size`] if that matters.
//! - After an error the dense output and events hold what was accepted before it.

// Layers, each using only those above it: `controller` (tolerance, PI step control, HINIT)
// and `dense` (a step's continuous extension and its evaluation); `stepper` (what a method
// gives the loop); the methods `dopri5`, `dop853`; `events` (crossings located on the dense
// output); `solve` (the driver loop over any method).
mod controller;
mod dense;
mod dop853;
/// Its tableau is shared with the SLIP module's lean scan (`crate::stance::slip`).
pub(crate) mod dopri5;
mod events;
mod solve;
mod stepper;
#[cfg(test)]
mod test_problems;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_dop853;

use nalgebra::SVector;

pub use controller::Tolerance;
pub use dense::{DenseOutput, DenseStep};

/// Default cap on step attempts per solve.
pub const DEFAULT_MAX_STEPS: usize = 1_000_000;

/// Terminal events closer than this (s, relative to `1 + |t|`) count as simultaneous.
pub const TIE_WINDOW: f64 = 1e-9;

/// The Runge-Kutta pair of a [`RungeKutta`] workspace. Everything else (events, dense output
/// lookup, error mask, workspace reuse, stats) is shared; the dense output and the event
/// location use the method's own continuous extension.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// Dormand-Prince 5(4), 4th-order dense output: 6 evaluations per step attempt (FSAL).
    #[default]
    Dopri5,
    /// Dormand-Prince 8(5,3), 7th-order dense output: 11 evaluations per step attempt, plus 4
    /// per accepted step (the FSAL stage, which is the next step's first, and 3 for the dense
    /// output).
    Dop853,
}

/// Which sign changes of an event function count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// From negative to non-negative.
    Rising,
    /// From positive to non-positive.
    Falling,
    /// Either sign change.
    Either,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
/// An event function's trigger: which crossings count, and whether one stops the solve.
pub struct EventSpec {
    /// Which sign changes count.
    pub direction: Direction,
    /// Whether a hit stops the solve (else it is recorded and the solve goes on).
    pub terminal: bool,
}

/// A located event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventHit<const N: usize> {
    /// Index into the `specs` array.
    pub index: usize,
    /// Time of the crossing, located on the dense output.
    pub t: f64,
    /// State at `t`.
    pub y: SVector<f64, N>,
}

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome<const N: usize> {
    /// Time the solve stopped: `t_end` or the terminal event's time.
    pub t: f64,
    /// State at `t`.
    pub y: SVector<f64, N>,
    /// The terminal event that stopped the solve; `None` when `t_end` was reached.
    pub terminal: Option<EventHit<N>>,
}

/// Work counters of the last solve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected step attempts.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
/// Why a solve failed.
pub enum IntegrateError {
    #[error(
        "tolerance rtol = {}, atol = {} must be positive and finite (rtol >= 1e-14)",
        crate::numfmt::Num(*rtol),
        crate::numfmt::Num(*atol)
    )]
    /// A tolerance that is not positive and finite, or `rtol < 1e-14`.
    BadTolerance {
        /// The relative tolerance given.
        rtol: f64,
        /// The absolute tolerance given.
        atol: f64,
    },
    #[error(
        "step size underflow at t = {} s (the motion is too fast or too stiff to follow)",
        crate::numfmt::Num(*t)
    )]
    /// The step size fell below what `t`'s precision resolves.
    StepTooSmall {
        /// Time of the failure, s.
        t: f64,
    },
    #[error("more than {max} steps before t = {} s", crate::numfmt::Num(*t))]
    /// The step-attempt cap was reached.
    TooManySteps {
        /// Time reached, s.
        t: f64,
        /// The cap.
        max: usize,
    },
    #[error(
        "the equations of motion are not finite at t = {} s (an input is out of range)",
        crate::numfmt::Num(*t)
    )]
    /// The right-hand side returned NaN or infinity.
    NonFinite {
        /// Time of the failure, s.
        t: f64,
    },
}

/// An explicit Runge-Kutta solver ([`Method::Dopri5`] by default, or [`Method::Dop853`])
/// with its workspace.
#[derive(Clone, Debug)]
pub struct RungeKutta<const N: usize> {
    // implementation private: Vec<DenseStep<N>>, Vec<EventHit<N>>, Stats, ...
    steps: Vec<DenseStep<N>>,
    hits: Vec<EventHit<N>>,
    stats: Stats,
    max_steps: usize,
    max_step_size: f64,
    initial_step: Option<f64>,
    /// Components in the error norm ([`RungeKutta::set_error_mask`]).
    error_mask: [bool; N],
    method: Method,
}

impl<const N: usize> Default for RungeKutta<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> RungeKutta<N> {
    /// An empty workspace with [`DEFAULT_MAX_STEPS`], no step-size cap and the automatic
    /// initial step.
    pub fn new() -> Self {
        RungeKutta {
            steps: Vec::new(),
            hits: Vec::new(),
            stats: Stats::default(),
            max_steps: DEFAULT_MAX_STEPS,
            max_step_size: f64::INFINITY,
            initial_step: None,
            error_mask: [true; N],
            method: Method::Dopri5,
        }
    }

    /// A DOP853 workspace (`new().with_method(Method::Dop853)`).
    pub fn dop853() -> Self {
        Self::new().with_method(Method::Dop853)
    }

    /// Selects the Runge-Kutta pair.
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// Selects the Runge-Kutta pair (keeps the workspace's buffers).
    pub fn set_method(&mut self, method: Method) {
        self.method = method;
    }

    /// The Runge-Kutta pair in use.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Caps the number of step attempts per solve (beyond it: `TooManySteps`).
    pub fn with_max_steps(mut self, max_steps: usize) -> Self {
        self.max_steps = max_steps;
        self
    }

    /// Caps the step size (s); `inf` (the default) for none. Non-positive or NaN values are
    /// ignored.
    pub fn with_max_step_size(mut self, h_max: f64) -> Self {
        if h_max > 0.0 {
            self.max_step_size = h_max;
        }
        self
    }

    /// Fixes the first step size (`None`, the default: Hairer's automatic estimate, one extra
    /// evaluation). A non-positive or non-finite value means automatic.
    pub fn set_initial_step(&mut self, h0: Option<f64>) {
        self.initial_step = h0;
    }

    /// Which components the step-size control sees: `mask[i] = false` leaves component `i`
    /// out of the error norm (and of the initial-step estimate), like a quadrature state with
    /// SUNDIALS' quadrature error control off. Such a component is still integrated by the
    /// same steps with the same formula and dense output, but its error is not
    /// bounded by the tolerance. The norm is the RMS over the controlled components; all
    /// `true` (the default) is the plain norm of the module docs, and all `false` accepts
    /// every finite step (the step size then grows by the controller's maximum ratio).
    pub fn set_error_mask(&mut self, mask: [bool; N]) {
        self.error_mask = mask;
    }

    /// Integrates `y' = f(t, y)` from `(t0, y0)` until `t_end` or the first terminal event.
    #[allow(clippy::too_many_arguments)]
    #[inline]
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
        match self.method {
            Method::Dopri5 => {
                self.run::<dopri5::Scheme, F, G, M>(tol, f, t0, y0, t_end, events, specs)
            }
            Method::Dop853 => {
                self.run::<dop853::Scheme, F, G, M>(tol, f, t0, y0, t_end, events, specs)
            }
        }
    }

    /// The last solve's dense output.
    #[inline]
    pub fn dense(&self) -> DenseOutput<'_, N> {
        DenseOutput { steps: &self.steps }
    }

    /// Every event located in the last solve (non-terminal ones and the terminal one), in time order.
    #[inline]
    pub fn events(&self) -> &[EventHit<N>] {
        &self.hits
    }

    #[inline]
    /// Work counters of the last solve.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Capacities of the workspace vectors `(dense steps, event hits)`: unchanged by a solve
    /// that needs no more room than an earlier one (no allocation).
    pub fn capacity(&self) -> (usize, usize) {
        (self.steps.capacity(), self.hits.capacity())
    }
}
