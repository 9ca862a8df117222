//! The method-neutral parts of the step loop: the error tolerance, the PI step-size
//! controller, the initial step (Hairer's HINIT) and the finiteness check of a stage. Each
//! method (`dopri5.rs`, `dop853.rs`) gives its own constants; the driver (`solve.rs`) owns one
//! controller per solve.

use nalgebra::SVector;

/// Error control: `err_i <= atol + rtol * max(|y_i|, |y_new_i|)` per component (RMS norm over
/// the components of [`RungeKutta::set_error_mask`](super::RungeKutta::set_error_mask), by
/// default all).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (in the state's units).
    pub atol: f64,
}

impl Tolerance {
    /// `rtol` with `atol = rtol` (states here are O(1) in SI units).
    pub fn new(rtol: f64) -> Self {
        Tolerance { rtol, atol: rtol }
    }
}

/// Safety factor of the step-size prediction.
const SAFETY: f64 = 0.9;

/// Step-size controller of Hairer's DOPCOR (PI with beta = 0.04):
/// `fac = err^(0.2 - 0.75 beta) / facold^beta / safety`, `h_new = h / fac` limited to
/// `[0.2 h, 10 h]`; after a rejection `h_new = h / min(5, err^(0.2 - 0.75 beta) / safety)`.
/// Computed in logarithms: one `ln` and one `exp` per step instead of two `powf`.
/// Each method gives its constants to [`Controller::with`] (DOPRI5's DOPCOR, DOP853's DP86CO).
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

/// `true` when every component of `v` is finite.
#[inline]
pub(super) fn all_finite<const N: usize>(v: &SVector<f64, N>) -> bool {
    v.iter().all(|x| x.is_finite())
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
