//! The driver loop of `RungeKutta::solve`, generic over the method ([`Stepper`]: DOPRI5 or
//! DOP853): validation, initial step, step attempts with error control, dense output
//! recording and event handling.
//!
//! Reference: the step loops of Hairer's Fortran DOPRI5 and DOP853 (routines DOPCOR and
//! DP86CO), in Hairer, Norsett & Wanner, "Solving ODEs I", 2nd ed., Section II.4 and the
//! appendix codes. Differences: every rejected attempt is counted (the codes skip rejections
//! before the first accepted step), and a step whose stages are not finite is retried with a
//! quarter of the step size (for DOP853 also when its FSAL stage, evaluated after acceptance
//! as in DP86CO, is not finite).

use nalgebra::SVector;

use super::controller::{all_finite, initial_step};
use super::events::{START_WINDOW, process_step};
use super::stepper::Stepper;
use super::{DenseStep, EventSpec, IntegrateError, Outcome, RungeKutta, Stats, Tolerance};

/// Consecutive non-finite attempts (each shrinking the step fourfold) before `NonFinite`.
const MAX_NON_FINITE_RETRIES: usize = 12;

impl<const N: usize> RungeKutta<N> {
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub(super) fn run<S, F, G, const M: usize>(
        &mut self,
        tol: Tolerance,
        mut f: F,
        t0: f64,
        y0: SVector<f64, N>,
        t_end: f64,
        mut events: G,
        specs: &[EventSpec; M],
    ) -> Result<Outcome<N>, IntegrateError>
    where
        S: Stepper<N>,
        F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
        G: FnMut(f64, &SVector<f64, N>) -> [f64; M],
    {
        self.steps.clear();
        self.hits.clear();
        self.stats = Stats::default();

        let Tolerance { rtol, atol } = tol;
        if !(rtol.is_finite() && rtol >= 1e-14 && atol.is_finite() && atol > 0.0) {
            return Err(IntegrateError::BadTolerance { rtol, atol });
        }
        if !(t0.is_finite() && all_finite(&y0)) {
            return Err(IntegrateError::NonFinite { t: t0 });
        }
        // Nothing to integrate (also a NaN t_end): the solution is the initial point.
        if t_end.is_nan() || t_end <= t0 {
            self.steps.push(DenseStep::point(t0, &y0));
            return Ok(Outcome {
                t: t0,
                y: y0,
                terminal: None,
            });
        }

        let mut k1 = f(t0, &y0);
        self.stats.evaluations += 1;
        if !all_finite(&k1) {
            return Err(IntegrateError::NonFinite { t: t0 });
        }
        let mut g_prev = events(t0, &y0);
        let t_ignore = t0 + START_WINDOW * (1.0 + t0.abs());

        let h_max = self.max_step_size.min(t_end - t0);
        let mut h = match self.initial_step {
            Some(h) if h > 0.0 && h.is_finite() => h.min(h_max),
            _ => {
                self.stats.evaluations += 1;
                initial_step(&mut f, tol, &self.error_mask, t0, &y0, &k1, h_max, S::ORDER)
            }
        };

        let mut controller = S::controller();
        let mut t = t0;
        let mut y = y0;
        let mut attempts = 0usize;
        let mut non_finite = 0usize;
        loop {
            if attempts >= self.max_steps {
                return Err(IntegrateError::TooManySteps {
                    t,
                    max: self.max_steps,
                });
            }
            if h.is_nan() || h <= 16.0 * f64::EPSILON * t.abs() {
                return Err(if non_finite > 0 {
                    IntegrateError::NonFinite { t }
                } else {
                    IntegrateError::StepTooSmall { t }
                });
            }
            let last = t + 1.01 * h >= t_end;
            if last {
                h = t_end - t;
            }
            let t_new = if last { t_end } else { t + h };
            attempts += 1;

            let a = S::attempt(&mut f, tol, &self.error_mask, t, &y, &k1, h, t_new);
            self.stats.evaluations += S::ATTEMPT_EVALS;
            let err = S::err(&a);

            if !err.is_finite() {
                self.stats.rejected += 1;
                non_finite += 1;
                if non_finite > MAX_NON_FINITE_RETRIES {
                    return Err(IntegrateError::NonFinite { t });
                }
                h = controller.reject_non_finite(h);
                continue;
            }
            let (accepted, h_next) = controller.decide(err, h);
            if !accepted {
                self.stats.rejected += 1;
                h = h_next;
                continue;
            }
            self.stats.evaluations += S::ACCEPT_EVALS;
            let Some((step, k_next)) = S::accept(&mut f, t, t_new, &y, &k1, &a) else {
                // A dense-output stage is not finite: retry like a non-finite attempt.
                self.stats.rejected += 1;
                non_finite += 1;
                if non_finite > MAX_NON_FINITE_RETRIES {
                    return Err(IntegrateError::NonFinite { t });
                }
                h = controller.reject_non_finite(h);
                continue;
            };
            non_finite = 0;
            self.stats.accepted += 1;
            let y_new = S::y_new(&a);
            self.steps.push(step);

            if M > 0 {
                let g_new = events(t_new, &y_new);
                if let Some(hit) = process_step(
                    &mut events,
                    specs,
                    &step,
                    &g_prev,
                    &g_new,
                    t_ignore,
                    t_end,
                    &mut self.hits,
                ) {
                    if let Some(s) = self.steps.last_mut() {
                        s.truncate(hit.t);
                    }
                    return Ok(Outcome {
                        t: hit.t,
                        y: hit.y,
                        terminal: Some(hit),
                    });
                }
                g_prev = g_new;
            }

            t = t_new;
            y = y_new;
            k1 = k_next;
            if last {
                return Ok(Outcome {
                    t,
                    y,
                    terminal: None,
                });
            }
            h = h_next.min(h_max);
        }
    }
}
