//! A family's free design parameters fitted by least squares so that its path follows a
//! sampled reference COM path, here the SLIP stance at the same touch-down (docs/model.md: the
//! paper observes that the tuned quartic lies close to the SLIP path; this makes it a number).
//!
//! The residuals are the vertical distances `p(x_i; params) - y_i` at the reference samples,
//! where the path's unknowns are refitted to the touch-down conditions at every parameter
//! value (the path always starts at the touch-down with its velocity, and its acceleration
//! where the family fits it). They are minimised by Levenberg–Marquardt with Marquardt's
//! diagonal scaling (K. Levenberg 1944, D. W. Marquardt 1963; as in J. J. Moré, "The
//! Levenberg–Marquardt algorithm: implementation and theory", 1978): each step solves the
//! damped problem `min |J d + r|^2 + lambda |D d|^2` as the run-time-sized least-squares
//! system `[J; sqrt(lambda) D] d = [-r; 0]` by faer's Householder QR. The Jacobian comes
//! from central differences (a fit is one small linear solve, so they are cheap and, for the
//! families linear in their parameters, exact to rounding). It stops on the step in the
//! parameters.

use faer::Mat;
use faer::prelude::SolveLstsq;

use pmb_core::gait::GaitError;
use pmb_core::optimize::brent_root;
use pmb_core::slip::slip_stance;
use pmb_core::stance::{StanceOptions, Workspace};
use pmb_core::{Family, FitError, Model, TouchDown};
use pmb_generated::{FreeSextic, TunedQuartic};

/// A sampled reference COM path.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferencePath {
    /// Horizontal COM positions, m, increasing.
    pub x: Vec<f64>,
    /// COM heights at `x`, m.
    pub y: Vec<f64>,
}

/// Samples in [`slip_reference`] by default.
pub const DEFAULT_SAMPLES: usize = 201;

/// The SLIP stance's COM path at this touch-down, `samples` points evenly spaced in `x` from
/// touch-down to take-off (each found by Brent on the dense output's `x(t)`, monotone while
/// the body moves forward).
pub fn slip_reference(
    td: &TouchDown,
    model: &Model,
    opts: &StanceOptions,
    samples: usize,
    ws: &mut Workspace,
) -> Result<ReferencePath, GaitError> {
    let st = slip_stance(td, model, opts, ws)?;
    let t_end = st.stance_time_s();
    let (x_start, x_end) = (st.point(0.0).x, st.point(t_end).x);
    let n = samples.max(2);
    let mut x = Vec::with_capacity(n);
    let mut y = Vec::with_capacity(n);
    for k in 0..n {
        let target = x_start + (x_end - x_start) * k as f64 / (n - 1) as f64;
        let t = if k == 0 {
            0.0
        } else if k + 1 == n {
            t_end
        } else {
            brent_root(|t| st.point(t).x - target, 0.0, t_end, 1e-14)?.x
        };
        let p = st.point(t);
        x.push(p.x);
        y.push(p.y);
    }
    Ok(ReferencePath { x, y })
}

/// The vertical distance between a path and a reference, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathDistance {
    /// Root mean square of the distance, m.
    pub rms_m: f64,
    /// Largest distance, m.
    pub max_m: f64,
    /// Where the largest distance occurs, m.
    pub max_at_x_m: f64,
    /// Number of reference samples compared.
    pub samples: usize,
}

/// `|p(x_i) - y_i|` over the reference samples: its RMS and maximum.
pub fn path_distance<F: Family>(family: &F, reference: &ReferencePath) -> PathDistance {
    let mut sum = 0.0;
    let (mut max, mut at) = (0.0f64, reference.x.first().copied().unwrap_or(0.0));
    for (&x, &y) in reference.x.iter().zip(&reference.y) {
        let d = (family.path(x).y - y).abs();
        sum += d * d;
        if d > max {
            max = d;
            at = x;
        }
    }
    let n = reference.x.len().max(1);
    PathDistance {
        rms_m: (sum / n as f64).sqrt(),
        max_m: max,
        max_at_x_m: at,
        samples: reference.x.len(),
    }
}

/// Why a path fit failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FitPathError {
    #[error("{0}")]
    /// The settings or the parameter choice are invalid (the message says which).
    Setup(String),
    #[error("the family cannot be fitted at the start values: {0}")]
    /// The family could not be fitted at the start values.
    Fit(#[from] FitError),
    #[error(transparent)]
    /// The reference gait failed.
    Gait(#[from] GaitError),
}

/// Limits of the Levenberg–Marquardt iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeastSquaresSettings {
    /// Iteration cap.
    pub max_iterations: usize,
    /// Stop when every parameter's step is below `xtol (1 + |param|)`.
    pub xtol: f64,
}

impl Default for LeastSquaresSettings {
    fn default() -> Self {
        LeastSquaresSettings {
            max_iterations: 100,
            xtol: 1e-10,
        }
    }
}

/// A fitted family.
#[derive(Clone, Debug, PartialEq)]
pub struct PathFit<F: Family> {
    /// The family at the best parameters (its unknowns fitted to the touch-down).
    pub family: F,
    /// The whole parameter vector.
    pub params: Vec<f64>,
    /// Indices of the fitted parameters.
    pub free: Vec<usize>,
    /// The fitted path's distance from the reference.
    pub distance: PathDistance,
    /// Levenberg-Marquardt iterations taken.
    pub iterations: usize,
    /// Residual evaluations (family fits).
    pub evaluations: usize,
    /// Whether the step tolerance was met within the iteration cap.
    pub converged: bool,
}

fn residuals<F: Family>(
    td: &TouchDown,
    model: &Model,
    params: &[f64],
    reference: &ReferencePath,
    out: &mut [f64],
) -> Result<(), FitError> {
    let fam = F::fit(td, model, params)?;
    for ((o, &x), &y) in out.iter_mut().zip(&reference.x).zip(&reference.y) {
        *o = fam.path(x).y - y;
    }
    if out.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(FitError::NonFinite { family: F::NAME })
    }
}

fn cost(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Fits the parameters at indices `free` of family `F` (the others as in `start`) so that the
/// path follows `reference` in least squares (see the module's doc).
pub fn fit_to_path<F: Family>(
    td: &TouchDown,
    model: &Model,
    start: &[f64],
    free: &[usize],
    reference: &ReferencePath,
    settings: &LeastSquaresSettings,
) -> Result<PathFit<F>, FitPathError> {
    if start.len() != F::PARAMS.len() {
        return Err(FitPathError::Setup(format!(
            "{} takes {} parameter value(s), got {}",
            F::NAME,
            F::PARAMS.len(),
            start.len()
        )));
    }
    if free.is_empty() || free.iter().any(|&i| i >= start.len()) {
        return Err(FitPathError::Setup(format!(
            "free parameter indices {free:?} must be non-empty and below {}",
            start.len()
        )));
    }
    let (n, q) = (reference.x.len(), free.len());
    if n < q {
        return Err(FitPathError::Setup(format!(
            "{n} reference samples cannot determine {q} parameters"
        )));
    }
    let mut params = start.to_vec();
    let mut r = vec![0.0; n];
    let mut evaluations = 1;
    residuals::<F>(td, model, &params, reference, &mut r)?;
    let mut c = cost(&r);
    let mut lambda: f64 = 1e-3;
    let (mut rp, mut rm, mut trial_r) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut jac = Mat::<f64>::zeros(n, q);
    let mut converged = false;
    let mut iterations = 0;
    'outer: while iterations < settings.max_iterations {
        iterations += 1;
        // Central-difference Jacobian.
        for (j, &i) in free.iter().enumerate() {
            let h = 1e-6 * params[i].abs().max(1.0);
            let mut p = params.clone();
            p[i] = params[i] + h;
            residuals::<F>(td, model, &p, reference, &mut rp)?;
            p[i] = params[i] - h;
            residuals::<F>(td, model, &p, reference, &mut rm)?;
            evaluations += 2;
            for k in 0..n {
                jac[(k, j)] = (rp[k] - rm[k]) / (2.0 * h);
            }
        }
        // Marquardt scaling: D = diag(|J_j|), floored so a vanishing column stays damped.
        let scale: Vec<f64> = (0..q)
            .map(|j| {
                (0..n)
                    .map(|k| jac[(k, j)] * jac[(k, j)])
                    .sum::<f64>()
                    .sqrt()
                    .max(1e-12)
            })
            .collect();
        loop {
            let sl = lambda.sqrt();
            let a = Mat::<f64>::from_fn(n + q, q, |k, j| {
                if k < n {
                    jac[(k, j)]
                } else if k - n == j {
                    sl * scale[j]
                } else {
                    0.0
                }
            });
            let b = Mat::<f64>::from_fn(n + q, 1, |k, _| if k < n { -r[k] } else { 0.0 });
            let d = a.qr().solve_lstsq(&b);
            let step: Vec<f64> = (0..q).map(|j| d[(j, 0)]).collect();
            if step.iter().any(|v| !v.is_finite()) {
                break 'outer;
            }
            let small = free
                .iter()
                .zip(&step)
                .all(|(&i, s)| s.abs() <= settings.xtol * (1.0 + params[i].abs()));
            let mut p = params.clone();
            for (&i, s) in free.iter().zip(&step) {
                p[i] += s;
            }
            evaluations += 1;
            let ok = residuals::<F>(td, model, &p, reference, &mut trial_r).is_ok();
            let tc = if ok { cost(&trial_r) } else { f64::INFINITY };
            if tc <= c {
                params = p;
                std::mem::swap(&mut r, &mut trial_r);
                c = tc;
                lambda = (lambda * 0.3).max(1e-12);
                if small {
                    converged = true;
                    break 'outer;
                }
                break;
            }
            if small {
                // No decrease from a step below tolerance: at the minimum to rounding.
                converged = true;
                break 'outer;
            }
            lambda *= 10.0;
            if lambda > 1e12 {
                break 'outer;
            }
        }
    }
    let family = F::fit(td, model, &params)?;
    Ok(PathFit {
        distance: path_distance(&family, reference),
        family,
        params,
        free: free.to_vec(),
        iterations,
        evaluations,
        converged,
    })
}

/// The paper's observation as numbers: how far the tuned quartic's path lies from the SLIP
/// path at the same touch-down, and the free sextic's `a` that follows it best.
#[derive(Clone, Debug, PartialEq)]
pub struct SlipComparison {
    /// The SLIP stance's COM path, sampled evenly in `x`.
    pub reference: ReferencePath,
    /// The tuned quartic's distance from it.
    pub tuned_quartic: PathDistance,
    /// The free sextic's `a` fitted to it by least squares, 1/m^5.
    pub free_sextic_a: f64,
    /// That free sextic's distance from it.
    pub free_sextic: PathDistance,
    /// Whether the least-squares fit converged.
    pub converged: bool,
}

/// [`SlipComparison`] at this touch-down (the SLIP periodic angle for the paper's case).
pub fn tuned_quartic_vs_slip(
    td: &TouchDown,
    model: &Model,
    opts: &StanceOptions,
    ws: &mut Workspace,
) -> Result<SlipComparison, FitPathError> {
    let reference = slip_reference(td, model, opts, DEFAULT_SAMPLES, ws)?;
    let tq = TunedQuartic::fit(td, model, &[])?;
    let fit = fit_to_path::<FreeSextic>(
        td,
        model,
        FreeSextic::PARAM_DEFAULTS,
        &[0],
        &reference,
        &LeastSquaresSettings::default(),
    )?;
    Ok(SlipComparison {
        tuned_quartic: path_distance(&tq, &reference),
        free_sextic_a: fit.params[0],
        free_sextic: fit.distance,
        converged: fit.converged,
        reference,
    })
}
