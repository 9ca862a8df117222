//! What a Runge-Kutta pair gives the step loop (`solve.rs`): its attempts, error norm and
//! accepted-step dense output. Implemented by DOPRI5 (`dopri5.rs`) and DOP853 (`dop853.rs`).

use nalgebra::SVector;

use super::controller::Controller;
use super::controller::Tolerance;
use super::dense::DenseStep;

/// One Runge-Kutta pair with its continuous extension, as the step loop uses it.
pub(super) trait Stepper<const N: usize> {
    /// The stages of one attempt.
    type Attempt;
    /// Evaluations of `f` per attempt (the first stage comes from the previous step: FSAL).
    const ATTEMPT_EVALS: usize;
    /// Extra evaluations of an accepted step (dense-output stages, and DOP853's FSAL stage).
    const ACCEPT_EVALS: usize;
    /// Order of the method (the initial-step estimate).
    const ORDER: f64;

    fn controller() -> Controller;

    /// One step attempt from `(t, y)`, `k1 = f(t, y)`, step `h`, ending at `t_new`.
    #[allow(clippy::too_many_arguments)]
    fn attempt<F>(
        f: &mut F,
        tol: Tolerance,
        mask: &[bool; N],
        t: f64,
        y: &SVector<f64, N>,
        k1: &SVector<f64, N>,
        h: f64,
        t_new: f64,
    ) -> Self::Attempt
    where
        F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>;

    /// Error norm in units of the tolerance; not finite when a stage is not.
    fn err(a: &Self::Attempt) -> f64;

    fn y_new(a: &Self::Attempt) -> SVector<f64, N>;

    /// The accepted step's dense output and `f(t_new, y_new)` (the next `k1`); `None` when a
    /// dense-output stage is not finite.
    fn accept<F>(
        f: &mut F,
        t: f64,
        t_new: f64,
        y: &SVector<f64, N>,
        k1: &SVector<f64, N>,
        a: &Self::Attempt,
    ) -> Option<(DenseStep<N>, SVector<f64, N>)>
    where
        F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>;
}
