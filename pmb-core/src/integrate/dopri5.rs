//! The Dormand-Prince 5(4) stepper: Butcher tableau, one step attempt, the RMS error norm, the
//! step-size controller and the automatic initial step.
//!
//! Reference: E. Hairer, S. P. Norsett, G. Wanner, "Solving Ordinary Differential Equations I:
//! Nonstiff Problems", 2nd ed., Springer 1993: Section II.5, Table 5.2 (DOPRI5 coefficients);
//! Section II.4, "Automatic Step Size Control" and "Starting Step Size" (Eq. 4.11-4.13 and the
//! algorithm HINIT); and the authors' Fortran code DOPRI5 (routines DOPCOR and HINIT), whose
//! controller constants are used here: safety 0.9, step ratio limited to [0.2, 10], PI
//! stabilisation with beta = 0.04.

use nalgebra::SVector;

use super::controller::Tolerance;
use super::controller::{Controller, all_finite};
use super::dense::DenseStep;
use super::stepper::Stepper;

// Nodes.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;

// Runge-Kutta matrix.
pub(crate) const A21: f64 = 1.0 / 5.0;
pub(crate) const A31: f64 = 3.0 / 40.0;
pub(crate) const A32: f64 = 9.0 / 40.0;
pub(crate) const A41: f64 = 44.0 / 45.0;
pub(crate) const A42: f64 = -56.0 / 15.0;
pub(crate) const A43: f64 = 32.0 / 9.0;
pub(crate) const A51: f64 = 19372.0 / 6561.0;
pub(crate) const A52: f64 = -25360.0 / 2187.0;
pub(crate) const A53: f64 = 64448.0 / 6561.0;
pub(crate) const A54: f64 = -212.0 / 729.0;
pub(crate) const A61: f64 = 9017.0 / 3168.0;
pub(crate) const A62: f64 = -355.0 / 33.0;
pub(crate) const A63: f64 = 46732.0 / 5247.0;
pub(crate) const A64: f64 = 49.0 / 176.0;
pub(crate) const A65: f64 = -5103.0 / 18656.0;
// 5th-order weights (= row 7 of the matrix: FSAL).
pub(crate) const A71: f64 = 35.0 / 384.0;
pub(crate) const A73: f64 = 500.0 / 1113.0;
pub(crate) const A74: f64 = 125.0 / 192.0;
pub(crate) const A75: f64 = -2187.0 / 6784.0;
pub(crate) const A76: f64 = 11.0 / 84.0;

// Error weights: 5th-order minus embedded 4th-order solution.
pub(crate) const E1: f64 = 71.0 / 57600.0;
pub(crate) const E3: f64 = -71.0 / 16695.0;
pub(crate) const E4: f64 = 71.0 / 1920.0;
pub(crate) const E5: f64 = -17253.0 / 339200.0;
pub(crate) const E6: f64 = 22.0 / 525.0;
pub(crate) const E7: f64 = -1.0 / 40.0;

/// Coefficients of the 4th-order continuous extension (Hairer's `D1..D7`, routine DOPCOR).
pub(crate) const D1: f64 = -12715105075.0 / 11282082432.0;
pub(crate) const D3: f64 = 87487479700.0 / 32700410799.0;
pub(crate) const D4: f64 = -10690763975.0 / 1880347072.0;
pub(crate) const D5: f64 = 701980252875.0 / 199316789632.0;
pub(crate) const D6: f64 = -1453857185.0 / 822651844.0;
pub(crate) const D7: f64 = 69997945.0 / 29380423.0;

/// Smallest ratio `h_new / h`.
const FAC_MIN: f64 = 0.2;
/// Largest ratio `h_new / h`.
const FAC_MAX: f64 = 10.0;
/// PI stabilisation (Hairer's DOPRI5 default; 0 would be the plain I controller).
const BETA: f64 = 0.04;
/// Exponent on the current error: `1/5 - 0.75 beta`.
const EXPO1: f64 = 0.2 - BETA * 0.75;

/// Number of right-hand-side evaluations of one step attempt (FSAL: 7 stages, the first reused).
pub(super) const EVALS_PER_STEP: usize = 6;

/// DOPRI5 as a [`Stepper`] of the shared step loop (`solve.rs`).
pub(super) struct Scheme;

impl<const N: usize> Stepper<N> for Scheme {
    type Attempt = Attempt<N>;
    const ATTEMPT_EVALS: usize = EVALS_PER_STEP;
    const ACCEPT_EVALS: usize = 0;
    const ORDER: f64 = 5.0;

    #[inline]
    fn controller() -> Controller {
        Controller::with(EXPO1, BETA, FAC_MIN, FAC_MAX)
    }

    #[inline]
    fn attempt<F>(
        f: &mut F,
        tol: Tolerance,
        mask: &[bool; N],
        t: f64,
        y: &SVector<f64, N>,
        k1: &SVector<f64, N>,
        h: f64,
        t_new: f64,
    ) -> Attempt<N>
    where
        F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    {
        attempt(f, tol, mask, t, y, k1, h, t_new)
    }

    #[inline]
    fn err(a: &Attempt<N>) -> f64 {
        a.err
    }

    #[inline]
    fn y_new(a: &Attempt<N>) -> SVector<f64, N> {
        a.y_new
    }

    #[inline]
    fn accept<F>(
        _f: &mut F,
        t: f64,
        t_new: f64,
        y: &SVector<f64, N>,
        k1: &SVector<f64, N>,
        a: &Attempt<N>,
    ) -> Option<(DenseStep<N>, SVector<f64, N>)>
    where
        F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    {
        // CONTD5's coefficients (dense.rs): r3, r4 from the step ends, r5 from the stages.
        let h = t_new - t;
        let r2 = a.y_new - y;
        let r3 = k1 * h - r2;
        let r4 = r2 - a.k7 * h - r3;
        let r5 = (k1 * D1 + a.k3 * D3 + a.k4 * D4 + a.k5 * D5 + a.k6 * D6 + a.k7 * D7) * h;
        let z = SVector::zeros();
        let q = [r3, r4, r5, z, z, z];
        Some((DenseStep::from_coefficients(t, t_new, y, &a.y_new, q), a.k7))
    }
}

/// The stages of one attempted step from `(t, y)` with step `h`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Attempt<const N: usize> {
    pub y_new: SVector<f64, N>,
    pub k3: SVector<f64, N>,
    pub k4: SVector<f64, N>,
    pub k5: SVector<f64, N>,
    pub k6: SVector<f64, N>,
    /// `f(t + h, y_new)`: the next step's first stage (FSAL).
    pub k7: SVector<f64, N>,
    /// RMS error norm in units of the tolerance (accept when `<= 1`); `NaN`/`inf` when any
    /// stage or the new state is not finite.
    pub err: f64,
}

/// One DOPRI5 step attempt. `k1 = f(t, y)`; `t_new` is `t + h` (passed so that the last step
/// lands exactly on `t_end`).
#[inline]
#[allow(clippy::too_many_arguments)]
pub(super) fn attempt<F, const N: usize>(
    f: &mut F,
    tol: Tolerance,
    mask: &[bool; N],
    t: f64,
    y: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    h: f64,
    t_new: f64,
) -> Attempt<N>
where
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    let k2 = f(t + C2 * h, &(y + k1 * (h * A21)));
    let k3 = f(t + C3 * h, &(y + (k1 * A31 + k2 * A32) * h));
    let k4 = f(t + C4 * h, &(y + (k1 * A41 + k2 * A42 + k3 * A43) * h));
    let k5 = f(
        t + C5 * h,
        &(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h),
    );
    let k6 = f(
        t_new,
        &(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h),
    );
    let y_new = y + (k1 * A71 + k3 * A73 + k4 * A74 + k5 * A75 + k6 * A76) * h;
    let k7 = f(t_new, &y_new);
    let err_vec = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
    let err = if all_finite(&y_new) && all_finite(&k7) {
        error_norm(tol, mask, &err_vec, y, &y_new)
    } else {
        f64::NAN
    };
    Attempt {
        y_new,
        k3,
        k4,
        k5,
        k6,
        k7,
        err,
    }
}

/// `sqrt(mean((e_i / (atol + rtol max(|y_i|, |y_new_i|)))^2))` over the components `i` with
/// `mask[i]` (all of them by default: [`super::RungeKutta::set_error_mask`]).
#[inline]
pub(super) fn error_norm<const N: usize>(
    tol: Tolerance,
    mask: &[bool; N],
    e: &SVector<f64, N>,
    y: &SVector<f64, N>,
    y_new: &SVector<f64, N>,
) -> f64 {
    let mut sum = 0.0;
    let mut n = 0usize;
    for (((e, a), b), &m) in e.iter().zip(y.iter()).zip(y_new.iter()).zip(mask) {
        if m {
            let r = e / (tol.atol + tol.rtol * a.abs().max(b.abs()));
            sum += r * r;
            n += 1;
        }
    }
    if n == 0 {
        return 0.0;
    }
    (sum / n as f64).sqrt()
}
