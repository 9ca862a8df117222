//! Design parameters that minimise the maximum leg force or the cost of transport.
//!
//! One parameter: the objective is scanned on a grid over the bracket first (the maximum force
//! is a maximum over time, so it is only piecewise smooth in the parameter, flat near its
//! minimum and may have several local minima), then the best grid cell is refined with
//! Brent's bounded minimiser (`pmb_core::optimize`), which stops on the parameter, not on the
//! objective.
//!
//! Several parameters: a coarse grid over the box, then the Nelder–Mead simplex method with
//! bounds by projection, restarted from its answer until a restart no longer moves it.
//!
//! Reference for [`nelder_mead_bounded`]: J. A. Nelder and R. Mead, "A simplex method for
//! function minimization", The Computer Journal 7 (1965) 308–313, with the coefficients
//! (reflection 1, expansion 2, contraction 1/2, shrink 1/2) and the ordering and acceptance
//! rules of J. C. Lagarias, J. A. Reeds, M. H. Wright and P. E. Wright, "Convergence properties
//! of the Nelder–Mead simplex method in low dimensions", SIAM J. Optim. 9 (1998) 112–147.
//! Bounds: every trial point is projected onto the box (clamped coordinate-wise); the
//! projection can flatten the simplex against a face, which the restarts undo (restarting is
//! the remedy recommended for Nelder–Mead's false convergence, e.g. Kelley, "Iterative Methods
//! for Optimization", SIAM 1999, section 8.1). No crate: argmin's Nelder–Mead has no bounds and
//! would bring its own framework; this is 150 lines and tested here.
//!
//! During the search the gaits are not verified against forward dynamics (the objective does
//! not depend on it); the returned optimum's gait is computed with the options as given.

use super::range::Bracket;
use super::{StepMetrics, step_metrics_of};
use pmb_core::gait::{Gait, GaitError, GaitOptions, gait_with};
use pmb_core::model::FittedPath;
use pmb_core::optimize::{TryOptimizeError, try_minimize_bounded};
use pmb_core::stance::Workspace;
use pmb_core::{Family, FitError, Model, TouchDown};

/// What to minimise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Objective {
    /// The largest leg force over the stance, N.
    MaxForce,
    /// The cost of transport `W / (m g L)`.
    Cot,
}

impl Objective {
    /// Every objective, in the order of `--minimize`'s help.
    pub const ALL: [Objective; 2] = [Objective::MaxForce, Objective::Cot];

    /// The command-line name (`max-force`, `cot`).
    pub fn as_str(self) -> &'static str {
        match self {
            Objective::MaxForce => "max-force",
            Objective::Cot => "cot",
        }
    }

    /// The objective with this command-line name, if any.
    pub fn parse(s: &str) -> Option<Objective> {
        Objective::ALL.into_iter().find(|o| o.as_str() == s)
    }

    /// The objective's value for one step.
    pub fn of(self, m: &StepMetrics) -> f64 {
        match self {
            Objective::MaxForce => m.max_force_n,
            Objective::Cot => m.cot,
        }
    }
}

/// A free parameter: its index in the family's parameter vector and its bracket.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeParam {
    /// Index into the family's parameter vector.
    pub index: usize,
    /// The interval searched.
    pub bracket: Bracket,
}

/// How hard to search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptimizeSettings {
    /// Grid points per free parameter before the local refinement (the multi-parameter grid
    /// has `grid^n` points; it is capped at [`MAX_GRID_POINTS`]).
    pub grid: usize,
    /// Tolerance on each parameter of the answer (absolute).
    pub xtol: f64,
    /// Objective evaluations allowed to one Nelder–Mead run.
    pub max_evaluations: usize,
    /// The highest step frequency `1 / (stance time + flight time)` a candidate may have, Hz:
    /// a gait above it is infeasible for the objective. `None`: no limit.
    pub max_step_frequency_hz: Option<f64>,
}

/// The most grid points a multi-parameter pre-scan visits.
pub const MAX_GRID_POINTS: usize = 4096;

impl Default for OptimizeSettings {
    fn default() -> Self {
        OptimizeSettings {
            grid: 41,
            xtol: 1e-4,
            max_evaluations: 2000,
            max_step_frequency_hz: None,
        }
    }
}

impl OptimizeSettings {
    /// Defaults for `n` free parameters: 41 grid points for one, 9 per axis for several.
    pub fn for_params(n: usize) -> Self {
        OptimizeSettings {
            grid: if n <= 1 { 41 } else { 9 },
            ..OptimizeSettings::default()
        }
    }
}

/// Why an optimisation produced no answer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OptimizeStudyError {
    #[error("{0}")]
    /// The request is invalid (the message says why).
    Setup(String),
    #[error(
        "no feasible gait at any of the {points} grid points of the bracket(s) (last failure: {last})"
    )]
    /// Every grid point of the bracket(s) was infeasible.
    NoFeasiblePoint {
        /// Grid points tried.
        points: usize,
        /// The last point's failure.
        last: GaitError,
    },
    /// Every feasible gait of the bracket(s) steps faster than the limit.
    #[error(
        "no gait at any of the {points} grid points of the bracket(s) is both feasible and within the step frequency limit of {limit_hz} Hz"
    )]
    AboveStepFrequencyLimit {
        /// Grid points tried.
        points: usize,
        /// The step frequency limit, Hz.
        limit_hz: f64,
    },
    #[error("the search failed: {0}")]
    /// The minimiser itself failed.
    Search(String),
    #[error(transparent)]
    /// The gait at the optimum failed.
    Gait(#[from] GaitError),
}

impl OptimizeStudyError {
    /// In the CLI's vocabulary of failure kinds.
    pub fn kind(&self) -> &'static str {
        match self {
            OptimizeStudyError::Setup(_) => "invalid-input",
            OptimizeStudyError::NoFeasiblePoint { .. }
            | OptimizeStudyError::AboveStepFrequencyLimit { .. } => "no-feasible-point",
            OptimizeStudyError::Search(_) => "optimize-failed",
            OptimizeStudyError::Gait(e) => e.kind(),
        }
    }
}

/// A located optimum.
#[derive(Clone, Debug, PartialEq)]
pub struct Optimum {
    /// What was minimised.
    pub objective: Objective,
    /// The family's whole parameter vector at the optimum.
    pub params: Vec<f64>,
    /// The free parameters (indices into `params`).
    pub free: Vec<FreeParam>,
    /// The objective's value there.
    pub value: f64,
    /// Whether each free parameter ended within `xtol` of a bound of its bracket.
    pub at_bound: Vec<bool>,
    /// The step at the optimum, computed with the caller's options (verified if asked).
    pub gait: Gait,
    /// Objective evaluations (gaits) spent.
    pub evaluations: usize,
    /// Grid points where no gait existed.
    pub infeasible_grid_points: usize,
    /// The search used, in words (grid + Brent in one dimension, grid + Nelder-Mead in several).
    pub method: &'static str,
}

/// A one-dimensional minimum found by [`grid_then_brent`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Min1 {
    /// Where the minimum lies.
    pub x: f64,
    /// The objective there.
    pub f: f64,
    /// Objective evaluations spent.
    pub evaluations: usize,
    /// Points of the last grid where no gait existed.
    pub infeasible_grid_points: usize,
    /// Grids laid (1: the bracket's only; more: laid again over the feasible points' span).
    pub grid_rounds: usize,
}

/// Why [`grid_then_brent`] found no minimum.
#[derive(Clone, Debug, PartialEq)]
pub enum Min1Error<E> {
    /// No grid point gave a finite value; the last failure (`None` if every value was
    /// merely not finite).
    NoFeasiblePoint(Option<E>),
    /// The refinement itself failed.
    Search(String),
}

/// Scans `f` on `grid` evenly spaced points of the bracket (both ends included), then
/// refines the best point with Brent's bounded minimiser on its two neighbouring cells to
/// `xtol` in `x`. Points where `f` fails are skipped on the grid; inside the refinement they
/// count as a value above every feasible grid value (so the search turns away from them).
///
/// Where fewer than a quarter of the grid's points are feasible, the grid is laid again over
/// the feasible points' span (one cell beyond each end), at most [`MAX_GRID_ROUNDS`] times
/// while that span is at most half the bracket: a wide bracket whose feasible set is one cell
/// (`a = -1e6:1e6` for the free sextic: 40 of 41 points infeasible, the one left a = 0 at
/// 1294.9 N against the 1092.4 N of the optimum) is searched where the gaits exist.
pub fn grid_then_brent<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    bracket: Bracket,
    grid: usize,
    xtol: f64,
) -> Result<Min1, Min1Error<E>> {
    let n = grid.max(2);
    let mut within = bracket;
    let mut evaluations = 0;
    let mut rounds = 0;
    let (step, x_grid, f_grid, worst, infeasible) = loop {
        rounds += 1;
        let step = within.width() / (n - 1) as f64;
        let mut best: Option<(f64, f64)> = None;
        let mut worst = f64::NEG_INFINITY;
        let mut last_err = None;
        let mut feasible = (f64::INFINITY, f64::NEG_INFINITY, 0usize);
        let mut infeasible = 0;
        for i in 0..n {
            let x = if i + 1 == n {
                within.hi
            } else {
                within.lo + step * i as f64
            };
            evaluations += 1;
            match f(x) {
                Ok(v) if v.is_finite() => {
                    worst = worst.max(v);
                    feasible = (feasible.0.min(x), feasible.1.max(x), feasible.2 + 1);
                    if best.is_none_or(|(_, fb)| v < fb) {
                        best = Some((x, v));
                    }
                }
                Ok(_) => infeasible += 1,
                Err(e) => {
                    infeasible += 1;
                    last_err = Some(e);
                }
            }
        }
        let Some((x_grid, f_grid)) = best else {
            return Err(Min1Error::NoFeasiblePoint(last_err));
        };
        let span = Bracket {
            lo: (feasible.0 - step).max(within.lo),
            hi: (feasible.1 + step).min(within.hi),
        };
        if 4 * feasible.2 >= n || rounds == MAX_GRID_ROUNDS || span.width() > 0.5 * within.width() {
            break (step, x_grid, f_grid, worst, infeasible);
        }
        within = span;
    };
    let penalty = worst + (worst.abs() + 1.0);
    let (a, b) = (
        (x_grid - step).max(within.lo),
        (x_grid + step).min(within.hi),
    );
    let min = try_minimize_bounded(
        |x| {
            evaluations += 1;
            Ok::<_, core::convert::Infallible>(match f(x) {
                Ok(v) if v.is_finite() => v,
                _ => penalty,
            })
        },
        a,
        b,
        xtol,
    )
    .map_err(|e| match e {
        TryOptimizeError::Optimize(e) => Min1Error::Search(e.to_string()),
        TryOptimizeError::Objective { source, .. } => match source {},
    })?;
    let (x, fx) = if min.f <= f_grid {
        (min.x, min.f)
    } else {
        (x_grid, f_grid)
    };
    Ok(Min1 {
        x,
        f: fx,
        evaluations,
        infeasible_grid_points: infeasible,
        grid_rounds: rounds,
    })
}

/// How many times [`grid_then_brent`] lays its grid at most (the first included): each round
/// at least halves the bracket, so ten reach 1/512 of it (1e6 wide to under 2000 wide at
/// worst, while a one-cell feasible set shrinks by 20 a round on a 41-point grid).
pub const MAX_GRID_ROUNDS: usize = 10;

/// Options of [`nelder_mead_bounded`].
#[derive(Clone, Debug, PartialEq)]
pub struct NelderMeadOptions {
    /// Initial simplex edge along each coordinate.
    pub step: Vec<f64>,
    /// Stop when every vertex lies within `xtol` of the best one in every coordinate.
    pub xtol: f64,
    /// Evaluation cap.
    pub max_evaluations: usize,
    /// Restarts from the answer with a fresh simplex (stops early when a restart moves the
    /// answer by less than `xtol`).
    pub max_restarts: usize,
}

/// The answer of [`nelder_mead_bounded`].
#[derive(Clone, Debug, PartialEq)]
pub struct NelderMeadResult {
    /// The best vertex.
    pub x: Vec<f64>,
    /// The objective there.
    pub f: f64,
    /// Objective evaluations spent.
    pub evaluations: usize,
    /// Simplex iterations.
    pub iterations: usize,
    /// The simplex shrank below `xtol` (rather than running out of evaluations).
    pub converged: bool,
}

fn project(x: &mut [f64], lo: &[f64], hi: &[f64]) {
    for ((v, &l), &h) in x.iter_mut().zip(lo).zip(hi) {
        *v = v.clamp(l, h);
    }
}

/// Minimises `f` over the box `[lo, hi]` from `x0` (see the module's doc for the method and
/// its references). `f` may return `+inf` (or NaN, treated as `+inf`) where it is undefined,
/// e.g. at an infeasible gait; the simplex moves away from such points.
pub fn nelder_mead_bounded(
    mut f: impl FnMut(&[f64]) -> f64,
    x0: &[f64],
    lo: &[f64],
    hi: &[f64],
    opts: &NelderMeadOptions,
) -> NelderMeadResult {
    let n = x0.len();
    assert!(
        lo.len() == n && hi.len() == n && opts.step.len() == n,
        "dimensions"
    );
    let mut eval = |x: &[f64], count: &mut usize| {
        *count += 1;
        let v = f(x);
        if v.is_nan() { f64::INFINITY } else { v }
    };
    let mut evaluations = 0;
    let mut iterations = 0;
    let mut start = x0.to_vec();
    project(&mut start, lo, hi);
    let mut best_x = start.clone();
    let mut best_f = eval(&best_x, &mut evaluations);
    let mut converged = false;
    for _restart in 0..=opts.max_restarts {
        // Initial simplex: x, and x + step_i e_i (stepping inward where the bound is near).
        let mut simplex: Vec<(Vec<f64>, f64)> = vec![(best_x.clone(), best_f)];
        for i in 0..n {
            let mut v = best_x.clone();
            let s = opts.step[i];
            v[i] = if v[i] + s <= hi[i] {
                v[i] + s
            } else {
                v[i] - s
            };
            project(&mut v, lo, hi);
            let fv = eval(&v, &mut evaluations);
            simplex.push((v, fv));
        }
        converged = false;
        while evaluations < opts.max_evaluations {
            simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
            let spread = simplex[1..]
                .iter()
                .flat_map(|(v, _)| v.iter().zip(&simplex[0].0).map(|(a, b)| (a - b).abs()))
                .fold(0.0f64, f64::max);
            if spread <= opts.xtol {
                converged = true;
                break;
            }
            iterations += 1;
            let centroid: Vec<f64> = (0..n)
                .map(|k| simplex[..n].iter().map(|(v, _)| v[k]).sum::<f64>() / n as f64)
                .collect();
            let worst = simplex[n].clone();
            let along = |t: f64| -> Vec<f64> {
                let mut p: Vec<f64> = centroid
                    .iter()
                    .zip(&worst.0)
                    .map(|(c, w)| c + t * (c - w))
                    .collect();
                project(&mut p, lo, hi);
                p
            };
            let (f_best, f_second_worst) = (simplex[0].1, simplex[n - 1].1);
            let xr = along(1.0);
            let fr = eval(&xr, &mut evaluations);
            if fr < f_best {
                let xe = along(2.0);
                let fe = eval(&xe, &mut evaluations);
                simplex[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
                continue;
            }
            if fr < f_second_worst {
                simplex[n] = (xr, fr);
                continue;
            }
            // Contraction: outside when the reflection beat the worst vertex, else inside.
            let (xc, fc, accept) = if fr < worst.1 {
                let xc = along(0.5);
                let fc = eval(&xc, &mut evaluations);
                let ok = fc <= fr;
                (xc, fc, ok)
            } else {
                let xc = along(-0.5);
                let fc = eval(&xc, &mut evaluations);
                let ok = fc < worst.1;
                (xc, fc, ok)
            };
            if accept {
                simplex[n] = (xc, fc);
                continue;
            }
            // Shrink towards the best vertex.
            let b = simplex[0].0.clone();
            for (v, fv) in simplex[1..].iter_mut() {
                for (vk, bk) in v.iter_mut().zip(&b) {
                    *vk = bk + 0.5 * (*vk - bk);
                }
                *fv = eval(v, &mut evaluations);
            }
        }
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let (x, fx) = simplex.swap_remove(0);
        let moved = x
            .iter()
            .zip(&best_x)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f64, f64::max);
        if fx <= best_f {
            best_x = x;
            best_f = fx;
        }
        if !converged || moved <= opts.xtol {
            break;
        }
    }
    NelderMeadResult {
        x: best_x,
        f: best_f,
        evaluations,
        iterations,
        converged,
    }
}

fn check_free(free: &[FreeParam], n_params: usize) -> Result<(), OptimizeStudyError> {
    if free.is_empty() {
        return Err(OptimizeStudyError::Setup(
            "give at least one free parameter to optimise".into(),
        ));
    }
    for (k, p) in free.iter().enumerate() {
        if p.index >= n_params {
            return Err(OptimizeStudyError::Setup(format!(
                "parameter index {} out of range (the family has {n_params})",
                p.index
            )));
        }
        if free[..k].iter().any(|q| q.index == p.index) {
            return Err(OptimizeStudyError::Setup(format!(
                "parameter index {} given twice",
                p.index
            )));
        }
    }
    Ok(())
}

/// The search over the free parameters with `eval` giving the step at a full parameter
/// vector; returns the best parameter vector, its value, evaluations, infeasible grid points
/// and the method's name.
fn search(
    mut eval: impl FnMut(&[f64]) -> Result<StepMetrics, GaitError>,
    base: &[f64],
    free: &[FreeParam],
    objective: Objective,
    settings: &OptimizeSettings,
) -> Result<(Vec<f64>, f64, usize, usize, &'static str), OptimizeStudyError> {
    let mut params = base.to_vec();
    let limit = settings.max_step_frequency_hz;
    // A gait above the step frequency limit is infeasible for the objective.
    let value = |m: &StepMetrics| {
        if limit.is_some_and(|hz| m.step_frequency_hz().is_nan() || m.step_frequency_hz() > hz) {
            f64::INFINITY
        } else {
            objective.of(m)
        }
    };
    let above_limit = |points: usize| {
        limit.map(|limit_hz| OptimizeStudyError::AboveStepFrequencyLimit { points, limit_hz })
    };
    if let [p] = free {
        let min = grid_then_brent(
            |x| {
                params[p.index] = x;
                eval(&params).map(|m| value(&m))
            },
            p.bracket,
            settings.grid,
            settings.xtol,
        )
        .map_err(|e| match e {
            Min1Error::NoFeasiblePoint(_) if limit.is_some() => {
                above_limit(settings.grid.max(2)).expect("a limit")
            }
            Min1Error::NoFeasiblePoint(Some(last)) => OptimizeStudyError::NoFeasiblePoint {
                points: settings.grid.max(2),
                last,
            },
            Min1Error::NoFeasiblePoint(None) => {
                OptimizeStudyError::Search("the objective is not finite anywhere".into())
            }
            Min1Error::Search(msg) => OptimizeStudyError::Search(msg),
        })?;
        params[p.index] = min.x;
        return Ok((
            params,
            min.f,
            min.evaluations,
            min.infeasible_grid_points,
            if min.grid_rounds > 1 {
                "grid, laid again over its feasible points' span (most of the bracket has no gait), + Brent bounded minimisation"
            } else {
                "grid + Brent bounded minimisation"
            },
        ));
    }
    // Coarse grid over the box (capped), then bounded Nelder–Mead from its best point.
    let n = free.len();
    let per_axis = {
        let mut g = settings.grid.max(2);
        while g > 2 && g.checked_pow(n as u32).is_none_or(|t| t > MAX_GRID_POINTS) {
            g -= 1;
        }
        g
    };
    let total = per_axis.pow(n as u32);
    let mut best: Option<(Vec<f64>, f64)> = None;
    let mut last_err = None;
    let mut infeasible = 0;
    let mut evaluations = 0;
    for k in 0..total {
        let mut rest = k;
        for p in free {
            let i = rest % per_axis;
            rest /= per_axis;
            let t = i as f64 / (per_axis - 1) as f64;
            params[p.index] = p.bracket.lo + t * p.bracket.width();
        }
        evaluations += 1;
        match eval(&params).map(|m| value(&m)) {
            Ok(v) if v.is_finite() => {
                if best.as_ref().is_none_or(|(_, fb)| v < *fb) {
                    best = Some((params.clone(), v));
                }
            }
            Ok(_) => infeasible += 1,
            Err(e) => {
                infeasible += 1;
                last_err = Some(e);
            }
        }
    }
    let Some((start, _)) = best else {
        if let Some(e) = above_limit(total) {
            return Err(e);
        }
        return Err(match last_err {
            Some(last) => OptimizeStudyError::NoFeasiblePoint {
                points: total,
                last,
            },
            None => OptimizeStudyError::Search("the objective is not finite anywhere".into()),
        });
    };
    let x0: Vec<f64> = free.iter().map(|p| start[p.index]).collect();
    let lo: Vec<f64> = free.iter().map(|p| p.bracket.lo).collect();
    let hi: Vec<f64> = free.iter().map(|p| p.bracket.hi).collect();
    let step: Vec<f64> = free
        .iter()
        .map(|p| p.bracket.width() / (per_axis - 1) as f64)
        .collect();
    let nm = nelder_mead_bounded(
        |x| {
            for (p, v) in free.iter().zip(x) {
                params[p.index] = *v;
            }
            match eval(&params) {
                Ok(m) => value(&m),
                Err(_) => f64::INFINITY,
            }
        },
        &x0,
        &lo,
        &hi,
        &NelderMeadOptions {
            step,
            xtol: settings.xtol,
            max_evaluations: settings.max_evaluations,
            max_restarts: 3,
        },
    );
    if !nm.converged {
        return Err(OptimizeStudyError::Search(format!(
            "Nelder–Mead did not converge to {:e} in {} evaluations",
            settings.xtol, nm.evaluations
        )));
    }
    for (p, v) in free.iter().zip(&nm.x) {
        params[p.index] = *v;
    }
    Ok((
        params,
        nm.f,
        evaluations + nm.evaluations,
        infeasible,
        "grid + bounded Nelder–Mead (projection, restarts)",
    ))
}

fn finish(
    (params, value, evaluations, infeasible, method): (Vec<f64>, f64, usize, usize, &'static str),
    free: &[FreeParam],
    objective: Objective,
    settings: &OptimizeSettings,
    gait: impl FnOnce(&[f64]) -> Result<Gait, GaitError>,
) -> Result<Optimum, OptimizeStudyError> {
    let gait = gait(&params)?;
    let at_bound = free
        .iter()
        .map(|p| {
            let v = params[p.index];
            (v - p.bracket.lo).abs() <= settings.xtol || (p.bracket.hi - v).abs() <= settings.xtol
        })
        .collect();
    Ok(Optimum {
        objective,
        params,
        free: free.to_vec(),
        value,
        at_bound,
        gait,
        evaluations: evaluations + 1,
        infeasible_grid_points: infeasible,
        method,
    })
}

fn search_options(opts: &GaitOptions) -> GaitOptions {
    GaitOptions {
        verify: false,
        series: None,
        ..*opts
    }
}

/// Minimises `objective` over the free parameters of the family `F` (declared anywhere, e.g.
/// with `pmb::family!` in an example); the other parameters keep their values in `base`.
#[allow(clippy::too_many_arguments)]
pub fn optimize_family<F: Family>(
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    base: &[f64],
    free: &[FreeParam],
    objective: Objective,
    settings: &OptimizeSettings,
    ws: &mut Workspace,
) -> Result<Optimum, OptimizeStudyError> {
    optimize_fitted(
        F::NAME,
        F::PARAMS.len(),
        |p| F::fit(td, model, p),
        td,
        model,
        opts,
        base,
        free,
        objective,
        settings,
        ws,
    )
}

/// [`optimize_family`] for a family fitted by `fit` (a run-time family), named `name`, with
/// `n_params` parameters.
#[allow(clippy::too_many_arguments)]
pub fn optimize_fitted<P: FittedPath>(
    name: &str,
    n_params: usize,
    fit: impl Fn(&[f64]) -> Result<P, FitError>,
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    base: &[f64],
    free: &[FreeParam],
    objective: Objective,
    settings: &OptimizeSettings,
    ws: &mut Workspace,
) -> Result<Optimum, OptimizeStudyError> {
    if base.len() != n_params {
        return Err(OptimizeStudyError::Setup(format!(
            "{name} takes {n_params} parameter value(s), got {}",
            base.len()
        )));
    }
    check_free(free, base.len())?;
    if opts.lateral.is_some() {
        // The fit above is at the planar touch-down; a 3D design is not built.
        return Err(OptimizeStudyError::Setup(
            "the optimiser plans in the plane: a 3D gait (GaitOptions::lateral) cannot be optimised".into(),
        ));
    }
    if let Some(hz) = settings.max_step_frequency_hz
        && !(hz.is_finite() && hz > 0.0)
    {
        return Err(OptimizeStudyError::Setup(format!(
            "the step frequency limit must be a positive finite number of Hz, got {hz}"
        )));
    }
    let quick = search_options(opts);
    let found = search(
        |p| step_metrics_of(&fit(p)?, td, model, &quick, ws),
        base,
        free,
        objective,
        settings,
    )?;
    finish(found, free, objective, settings, |p| {
        gait_with(td, model, |_, _| fit(p), opts, ws)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nelder_mead_finds_a_bounded_rosenbrock_minimum() {
        let rosen = |x: &[f64]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
        let opts = NelderMeadOptions {
            step: vec![0.5, 0.5],
            xtol: 1e-7,
            max_evaluations: 5000,
            max_restarts: 3,
        };
        let r = nelder_mead_bounded(rosen, &[-1.2, 1.0], &[-2.0, -2.0], &[2.0, 2.0], &opts);
        assert!(r.converged, "{r:?}");
        assert!(
            (r.x[0] - 1.0).abs() < 1e-5 && (r.x[1] - 1.0).abs() < 1e-5,
            "{r:?}"
        );
        // The unconstrained minimum lies outside: the answer sits on the bound x0 = 0.5.
        let r = nelder_mead_bounded(rosen, &[-1.2, 1.0], &[-2.0, -2.0], &[0.5, 2.0], &opts);
        assert!(
            (r.x[0] - 0.5).abs() < 1e-6 && (r.x[1] - 0.25).abs() < 1e-4,
            "{r:?}"
        );
    }

    #[test]
    fn a_bracket_mostly_without_gaits_is_searched_where_they_exist() {
        // Feasible only on [-2, 1] inside [-1e6, 1e6] (one grid point of 41, at 0), minimum at
        // x = -1.5: the first grid alone would answer 0.
        let f = |x: f64| {
            if (-2.0..=1.0).contains(&x) {
                Ok((x + 1.5) * (x + 1.5))
            } else {
                Err("infeasible")
            }
        };
        let m = grid_then_brent(f, Bracket::new(-1e6, 1e6).unwrap(), 41, 1e-8).unwrap();
        assert!((m.x + 1.5).abs() < 1e-6, "{m:?}");
        assert!(m.grid_rounds > 1, "{m:?}");
        // A bracket with gaits almost everywhere is gridded once, as before.
        let g = |x: f64| Ok::<_, &str>((x - 0.3) * (x - 0.3));
        let m = grid_then_brent(g, Bracket::new(-4.0, 4.0).unwrap(), 41, 1e-8).unwrap();
        assert_eq!((m.grid_rounds, m.evaluations > 41), (1, true));
    }

    #[test]
    fn grid_then_brent_skips_failures_and_finds_the_global_cell() {
        // Two minima; the deeper one at 2.0; failures on (-1, -0.5).
        let f = |x: f64| -> Result<f64, &'static str> {
            if (-1.0..-0.5).contains(&x) {
                Err("infeasible")
            } else {
                Ok(((x + 2.0).powi(2) - 0.5).min((x - 2.0).powi(2) - 1.0))
            }
        };
        let m = grid_then_brent(f, Bracket::new(-4.0, 4.0).unwrap(), 41, 1e-8).unwrap();
        assert!(
            (m.x - 2.0).abs() < 1e-6 && m.infeasible_grid_points > 0,
            "{m:?}"
        );
    }
}
