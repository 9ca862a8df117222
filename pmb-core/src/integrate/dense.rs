//! Dense output: the continuous extensions of DOPRI5 (4th order) and DOP853 (7th order) and
//! their lookup over a solve.
//!
//! Reference: Hairer, Norsett & Wanner, "Solving ODEs I", 2nd ed., Section II.6 ("Dense
//! Output", the Dormand-Prince continuous extensions) and the Fortran codes' `CONTD5`
//! (DOPRI5) and `CONTD8` (DOP853): with `theta = (t - t0) / h` and `theta1 = 1 - theta`,
//!
//! ```text
//! CONTD8: y(t) = r1 + theta (r2 + theta1 (r3 + theta (r4 + theta1 c)))
//!         c    = r5 + theta (r6 + theta1 (r7 + theta r8))
//! r1 = y0, r2 = y1 - y0, r3 = h k1 - r2, r4 = r2 - h f(t1, y1) - r3,
//! DOPRI5: r5 = h (d1 k1 + d3 k3 + d4 k4 + d5 k5 + d6 k6 + d7 k7), r6 = r7 = r8 = 0 (CONTD5);
//! DOP853: r5..r8 from the d4j..d7j weights of all 16 stages (`dop853.rs`).
//! ```
//!
//! It is stored here as `theta1 y0 + theta y1 + theta theta1 (r3 + theta (r4 + theta1 c))`
//! (the same polynomial), which returns `y0` and `y1` bit for bit at `theta = 0` and `1`, so the
//! interpolant is exact at both step ends and continuous across steps. With `r6..r8 = 0`,
//! `c = r5` exactly, so DOPRI5's values are those of `CONTD5` bit for bit.

use nalgebra::SVector;

/// One accepted step's continuous extension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenseStep<const N: usize> {
    /// Start of the step.
    pub t0: f64,
    /// Step size (`t0 + h` is its nominal end).
    pub h: f64,
    // implementation private: interpolation coefficients
    /// End of the valid range (`t0 + h`, or the terminal event time).
    pub(super) end: f64,
    /// State at `t0`.
    pub(super) y0: SVector<f64, N>,
    /// State at `t0 + h`.
    pub(super) y1: SVector<f64, N>,
    /// Hairer's `rcont3..rcont8` (DOP853 `CONTD8`); DOPRI5's `CONTD5` is the same polynomial
    /// with `rcont6..rcont8 = 0`.
    pub(super) q: [SVector<f64, N>; 6],
}

/// The dense output of the last solve: continuous over `[t_start, t_end]`.
#[derive(Clone, Copy, Debug)]
pub struct DenseOutput<'a, const N: usize> {
    /// The accepted steps in time order.
    pub steps: &'a [DenseStep<N>],
}

impl<const N: usize> DenseStep<N> {
    /// A step from its `CONTD8` coefficients `r3..r8` (DOPRI5: `r6..r8 = 0`, i.e. `CONTD5`).
    #[inline]
    pub(super) fn from_coefficients(
        t0: f64,
        t1: f64,
        y0: &SVector<f64, N>,
        y1: &SVector<f64, N>,
        q: [SVector<f64, N>; 6],
    ) -> Self {
        DenseStep {
            t0,
            h: t1 - t0,
            end: t1,
            y0: *y0,
            y1: *y1,
            q,
        }
    }

    /// A zero-length step holding the single state `y0` (a solve with `t_end <= t0`).
    pub(super) fn point(t0: f64, y0: &SVector<f64, N>) -> Self {
        DenseStep {
            t0,
            h: 0.0,
            end: t0,
            y0: *y0,
            y1: *y0,
            q: [SVector::zeros(); 6],
        }
    }

    /// Truncates the valid range to `[t0, t_stop]` (a terminal event inside the step); the
    /// polynomial, and so `h`, is unchanged.
    #[inline]
    pub(super) fn truncate(&mut self, t_stop: f64) {
        self.end = t_stop;
    }

    #[inline]
    fn theta(&self, t: f64) -> f64 {
        if self.h != 0.0 {
            (t - self.t0) / self.h
        } else {
            0.0
        }
    }

    /// Evaluates the interpolant at `theta = (t - t0) / h`, also outside `[0, 1]`.
    #[inline]
    pub(super) fn eval_theta(&self, theta: f64) -> SVector<f64, N> {
        let theta1 = 1.0 - theta;
        let [r3, r4, r5, r6, r7, r8] = &self.q;
        let c = r5 + (r6 + (r7 + r8 * theta) * theta1) * theta;
        let inner = r3 + (r4 + c * theta1) * theta;
        self.y0 * theta1 + self.y1 * theta + inner * (theta * theta1)
    }

    /// End of the step's valid range: `t0 + h`, except for the last step of a solve stopped by
    /// a terminal event, which ends at the event time.
    #[inline]
    pub fn t1(&self) -> f64 {
        self.end
    }

    /// The interpolated state at `t` in `[t0, t1()]` (not clamped: outside, the polynomial is
    /// extrapolated).
    #[inline]
    pub fn eval(&self, t: f64) -> SVector<f64, N> {
        self.eval_theta(self.theta(t))
    }

    /// Component `i` of [`DenseStep::eval`] (the same operations, so the same value), for
    /// callers that need one or two components of a large state.
    #[inline]
    pub fn eval_component(&self, t: f64, i: usize) -> f64 {
        let theta = self.theta(t);
        let theta1 = 1.0 - theta;
        let [r3, r4, r5, r6, r7, r8] = &self.q;
        let c = r5[i] + (r6[i] + (r7[i] + r8[i] * theta) * theta1) * theta;
        let inner = r3[i] + (r4[i] + c * theta1) * theta;
        self.y0[i] * theta1 + self.y1[i] * theta + inner * (theta * theta1)
    }

    /// The state at `t0` (stored: no evaluation).
    #[inline]
    pub fn start_state(&self) -> SVector<f64, N> {
        self.y0
    }

    /// The state at [`DenseStep::t1`]: the stored end state unless a terminal event truncated
    /// the step (then the polynomial at the event time).
    #[inline]
    pub fn end_state(&self) -> SVector<f64, N> {
        if self.end == self.t0 + self.h {
            self.y1
        } else {
            self.eval(self.end)
        }
    }

    /// The time derivative of the interpolant at `t` (a 3rd-order approximation of `f(t, y)`
    /// for DOPRI5, 6th-order for DOP853; exact `f` at both step ends). `NaN` for a zero-length
    /// step.
    #[inline]
    pub fn eval_derivative(&self, t: f64) -> SVector<f64, N> {
        if self.h == 0.0 {
            return SVector::from_element(f64::NAN);
        }
        let theta = self.theta(t);
        let theta1 = 1.0 - theta;
        let [r3, r4, r5, r6, r7, r8] = &self.q;
        let s = 1.0 - 2.0 * theta;
        let tt1 = theta * theta1;
        // c = r5 + theta d, d = r6 + theta1 e, e = r7 + theta r8.
        let e = r7 + r8 * theta;
        let d = r6 + e * theta1;
        let c = r5 + d * theta;
        let dc = d + (r8 * theta1 - e) * theta;
        let q = r3 + (r4 + c * theta1) * theta;
        let dq = r4 + c * s + dc * tt1;
        (self.y1 - self.y0 + q * s + dq * tt1) / self.h
    }
}

impl<const N: usize> DenseOutput<'_, N> {
    /// The index of the step whose range holds `t` (the later one at a shared end point).
    #[inline]
    fn locate(&self, t: f64) -> usize {
        self.steps.partition_point(|s| s.t0 <= t).saturating_sub(1)
    }

    /// The step holding `t` after clamping, or `None` for an empty output.
    #[inline]
    fn step_at(&self, t: f64) -> Option<(&DenseStep<N>, f64)> {
        let (first, last) = (self.steps.first()?, self.steps.last()?);
        let t = t.clamp(first.t0, last.t1());
        Some((&self.steps[self.locate(t)], t))
    }
}

impl<const N: usize> DenseOutput<'_, N> {
    /// Start of the solved interval (`NaN` before any solve).
    #[inline]
    pub fn t_start(&self) -> f64 {
        self.steps.first().map_or(f64::NAN, |s| s.t0)
    }

    /// End of the solved interval: `t_end`, the terminal event time, or the last accepted step
    /// end of a failed solve (`NaN` before any solve).
    #[inline]
    pub fn t_end(&self) -> f64 {
        self.steps.last().map_or(f64::NAN, |s| s.t1())
    }

    /// The state at `t` (clamped to the solved interval); binary search over steps. All `NaN`
    /// for an empty output.
    #[inline]
    pub fn eval(&self, t: f64) -> SVector<f64, N> {
        match self.step_at(t) {
            Some((step, t)) => step.eval(t),
            None => SVector::from_element(f64::NAN),
        }
    }

    /// The derivative of the interpolant at `t` (clamped like [`DenseOutput::eval`]).
    #[inline]
    pub fn eval_derivative(&self, t: f64) -> SVector<f64, N> {
        match self.step_at(t) {
            Some((step, t)) => step.eval_derivative(t),
            None => SVector::from_element(f64::NAN),
        }
    }
}
