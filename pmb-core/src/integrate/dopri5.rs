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

use super::solve::Stepper;
use super::{DenseStep, Tolerance};

// Nodes.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;

// Runge-Kutta matrix.
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// 5th-order weights (= row 7 of the matrix: FSAL).
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;

// Error weights: 5th-order minus embedded 4th-order solution.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// Coefficients of the 4th-order continuous extension (Hairer's `D1..D7`, routine DOPCOR).
pub(super) const D1: f64 = -12715105075.0 / 11282082432.0;
pub(super) const D3: f64 = 87487479700.0 / 32700410799.0;
pub(super) const D4: f64 = -10690763975.0 / 1880347072.0;
pub(super) const D5: f64 = 701980252875.0 / 199316789632.0;
pub(super) const D6: f64 = -1453857185.0 / 822651844.0;
pub(super) const D7: f64 = 69997945.0 / 29380423.0;

/// Safety factor of the step-size prediction.
const SAFETY: f64 = 0.9;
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
        Controller::new()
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
        Some((DenseStep::new(t, t_new, y, k1, a), a.k7))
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

/// `true` when every component of `v` is finite.
#[inline]
pub(super) fn all_finite<const N: usize>(v: &SVector<f64, N>) -> bool {
    v.iter().all(|x| x.is_finite())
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

/// Step-size controller of Hairer's DOPCOR (PI with beta = 0.04):
/// `fac = err^(0.2 - 0.75 beta) / facold^beta / safety`, `h_new = h / fac` limited to
/// `[0.2 h, 10 h]`; after a rejection `h_new = h / min(5, err^(0.2 - 0.75 beta) / safety)`.
/// Computed in logarithms: one `ln` and one `exp` per step instead of two `powf`.
/// [`Controller::with`] gives the same controller with other constants (DOP853's DP86CO).
#[derive(Clone, Copy, Debug)]
pub(super) struct Controller {
    /// `ln(max(err, 1e-4))` of the last accepted step.
    ln_facold: f64,
    rejected_last: bool,
    /// Exponent on the current error.
    expo1: f64,
    beta: f64,
    /// `1 / FAC_MAX` and `1 / FAC_MIN`.
    inv_fac_max: f64,
    inv_fac_min: f64,
}

/// `ln(1e-4)`: the floor of `facold`, and its initial value.
const LN_FACOLD_MIN: f64 = -9.210_340_371_976_184;

impl Controller {
    pub fn new() -> Self {
        Self::with(EXPO1, BETA, FAC_MIN, FAC_MAX)
    }

    /// The controller with exponent `expo1` on the error, PI constant `beta` and the step ratio
    /// limited to `[fac_min, fac_max]` (safety 0.9 in both codes).
    pub fn with(expo1: f64, beta: f64, fac_min: f64, fac_max: f64) -> Self {
        Controller {
            ln_facold: LN_FACOLD_MIN,
            rejected_last: false,
            expo1,
            beta,
            inv_fac_max: 1.0 / fac_max,
            inv_fac_min: 1.0 / fac_min,
        }
    }

    /// Accept or reject a step of size `h` with error norm `err` (finite); returns the decision
    /// and the next step size. After a rejection the next accepted step may not grow.
    #[inline]
    pub fn decide(&mut self, err: f64, h: f64) -> (bool, f64) {
        let ln_err = err.ln();
        if err <= 1.0 {
            let fac = (self.expo1 * ln_err - self.beta * self.ln_facold).exp() / SAFETY;
            let mut h_new = h / fac.clamp(self.inv_fac_max, self.inv_fac_min);
            if self.rejected_last {
                h_new = h_new.min(h);
            }
            self.ln_facold = ln_err.max(LN_FACOLD_MIN);
            self.rejected_last = false;
            (true, h_new)
        } else {
            self.rejected_last = true;
            let fac11 = (self.expo1 * ln_err).exp();
            (false, h / (fac11 / SAFETY).min(self.inv_fac_min))
        }
    }

    /// A step whose stages were not finite: shrink hard and forbid growth on the next accept.
    #[inline]
    pub fn reject_non_finite(&mut self, h: f64) -> f64 {
        self.rejected_last = true;
        h * 0.25
    }
}

/// Hairer's HINIT: a first step from the sizes of `y0`, `f0` and an estimate of the second
/// derivative (one extra evaluation of `f`). `f0 = f(t0, y0)`; the result is capped by `h_max`.
/// The norms run over the error-controlled components (`mask`) only; `order` is the method's
/// order (5 for DOPRI5, 8 for DOP853: Hairer's `IORD`).
#[allow(clippy::too_many_arguments)]
pub(super) fn initial_step<F, const N: usize>(
    f: &mut F,
    tol: Tolerance,
    mask: &[bool; N],
    t0: f64,
    y0: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    h_max: f64,
    order: f64,
) -> f64
where
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    let mut dnf = 0.0;
    let mut dny = 0.0;
    for ((y, d), _) in y0.iter().zip(f0.iter()).zip(mask).filter(|c| *c.1) {
        let sk = tol.atol + tol.rtol * y.abs();
        dnf += (d / sk) * (d / sk);
        dny += (y / sk) * (y / sk);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(h_max);
    // Explicit Euler step to estimate the second derivative.
    let y1 = y0 + f0 * h;
    let f1 = f(t0 + h, &y1);
    let mut der2 = 0.0;
    for (((a, b), y), _) in f1
        .iter()
        .zip(f0.iter())
        .zip(y0.iter())
        .zip(mask)
        .filter(|c| *c.1)
    {
        let sk = tol.atol + tol.rtol * y.abs();
        der2 += ((a - b) / sk) * ((a - b) / sk);
    }
    let der2 = der2.sqrt() / h;
    // `max` ignores a NaN `der2` (non-finite f1): fall back on the first derivative alone.
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (h.abs() * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / order)
    };
    let h = (100.0 * h.abs()).min(h1).min(h_max);
    if h > 0.0 && h.is_finite() {
        h
    } else {
        1e-6_f64.min(h_max)
    }
}
