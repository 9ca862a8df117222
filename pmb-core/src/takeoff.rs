//! The take-off leg angle of an asymmetric stance, by shooting (docs/model.md "Asymmetric
//! stance").
//!
//! A family such as the take-off quintic is fitted by three conditions at touch-down and three
//! at a take-off point `x1 = r0 sin(theta1)`, `y1 = r0 cos(theta1)` with a target take-off
//! velocity `(vx1, vy1)`: its parameters `theta1` (rad), `vx1`, `vy1` (m/s). The path then has
//! the target slope `vy1 / vx1` and zero leg force at take-off, but the speed the body arrives
//! with, `xd(x1)`, is the stance's own dynamics' to decide. [`solve_theta1`] finds the
//! `theta1` at which it is `vx1`: the residual `xd(x1; theta1) - vx1` is read off the solve in
//! x ([`crate::stance::spectral::end_speed`], the time planner where that solve is
//! unavailable), whatever the planner of the final gait, bracketed by a scan
//! outward from the touch-down angle in steps of [`SCAN_STEP_DEG`] within
//! [[`THETA1_MIN_DEG`], [`THETA1_MAX_DEG`]], and refined by Brent's method to [`THETA1_XTOL`].
//! With `xd(x1) = vx1` the slope condition gives `yd(x1) = p'(x1) xd = vy1`.

use crate::gait::{self, Gait, GaitError, GaitOptions};
use crate::model::{Family, Model, TouchDown};
use crate::optimize::{TryOptimizeError, try_brent_root};
use crate::stance::spectral::end_speed;
use crate::stance::{Workspace, check_inputs, plan_stance};

/// The smallest take-off leg angle searched, deg (take-off just after mid-stance).
pub const THETA1_MIN_DEG: f64 = 1.0;
/// The largest take-off leg angle searched, deg.
pub const THETA1_MAX_DEG: f64 = 60.0;
/// The spacing of the bracketing scan, deg.
pub const SCAN_STEP_DEG: f64 = 1.0;
/// Brent's tolerance on `theta1`, rad.
pub const THETA1_XTOL: f64 = 1e-13;

/// The take-off velocity a stance is planned to leave with, m/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TakeoffTarget {
    /// Horizontal take-off velocity `vx1` (> 0), m/s.
    pub vx_mps: f64,
    /// Vertical take-off velocity `vy1` (positive up), m/s.
    pub vy_mps: f64,
}

impl TakeoffTarget {
    /// The mirror image of the touch-down velocity, `(vx0, -vy0)`: the symmetric gait's.
    pub fn mirrored(td: &TouchDown) -> TakeoffTarget {
        TakeoffTarget {
            vx_mps: td.vx0,
            vy_mps: -td.vy0,
        }
    }
}

/// A solved take-off angle and the family fitted with it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TakeoffSolution<F> {
    /// The family fitted at the solved `theta1`.
    pub family: F,
    /// The take-off leg angle from the vertical, rad.
    pub theta1_rad: f64,
    /// `xd(x1) - vx1` at the solution, m/s.
    pub residual_mps: f64,
    /// Stances planned (scan and Brent).
    pub evaluations: usize,
}

/// The positions of `theta1`, `vx1`, `vy1` in `F::PARAMS`.
fn param_slots<F: Family>() -> Result<[usize; 3], GaitError> {
    let slot = |name: &'static str| {
        F::PARAMS
            .iter()
            .position(|p| *p == name)
            .ok_or(GaitError::Stance(
                crate::stance::StanceError::InvalidInput {
                    what: "family (a take-off family needs the parameters theta1, vx1, vy1)",
                    value: F::PARAMS.len() as f64,
                },
            ))
    };
    Ok([slot("theta1")?, slot("vx1")?, slot("vy1")?])
}

/// The fitted family at `theta1` and the horizontal speed its stance reaches the take-off
/// point with, m/s: from the solve in x without the feasibility analysis (on one side of the
/// root the force at take-off is negative), or from the time planner, feasible stances only,
/// where that solve is unavailable.
fn shoot<F: Family>(
    td: &TouchDown,
    model: &Model,
    params: &[f64],
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<(F, f64), GaitError> {
    let family = F::fit(td, model, params)?;
    if let Ok(vx) = end_speed(&family, td, model, &opts.stance, ws) {
        return Ok((family, vx));
    }
    let vx = plan_stance(&family, td, model, &opts.stance, ws)?
        .takeoff()
        .vx;
    Ok((family, vx))
}

/// Finds the take-off leg angle at which `F`'s stance from `td` leaves at `target.vx_mps`
/// (module docs). Errors: `no-takeoff-angle` when no feasible stance in the range reaches the
/// speed, the stance's own kind ([`GaitError::TakeoffInfeasible`]) when the angles toward it
/// are infeasible, `invalid-input` for a target that is not finite or has `vx1 <= 0`.
pub fn solve_theta1<F: Family>(
    td: &TouchDown,
    model: &Model,
    target: TakeoffTarget,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<TakeoffSolution<F>, GaitError> {
    check_inputs(td, model)?;
    let [it, ivx, ivy] = param_slots::<F>()?;
    for (what, v) in [
        ("take-off vx (must be positive and finite)", target.vx_mps),
        ("take-off vy (must be finite)", target.vy_mps),
    ] {
        if !v.is_finite() || (what.starts_with("take-off vx") && v <= 0.0) {
            return Err(GaitError::Stance(
                crate::stance::StanceError::InvalidInput { what, value: v },
            ));
        }
    }
    let mut params = F::PARAM_DEFAULTS.to_vec();
    params[ivx] = target.vx_mps;
    params[ivy] = target.vy_mps;
    let mut evaluations = 0usize;
    let mut residual = |theta1: f64, ws: &mut Workspace| {
        evaluations += 1;
        let mut p = params.clone();
        p[it] = theta1;
        shoot::<F>(td, model, &p, opts, ws).map(|(f, vx)| (f, vx - target.vx_mps))
    };

    // The scan: outward from the touch-down angle, both sides in turn, until two neighbours
    // on one side are feasible with residuals of opposite signs.
    let (lo, hi) = (THETA1_MIN_DEG.to_radians(), THETA1_MAX_DEG.to_radians());
    let step = SCAN_STEP_DEG.to_radians();
    let start = td.theta0.clamp(lo, hi);
    let mut scanned: Vec<(f64, Result<f64, GaitError>)> = Vec::new();
    let mut bracket = None;
    let mut last: [Option<(f64, f64)>; 2] = [None, None];
    let mut k = 0usize;
    'scan: loop {
        let mut inside = false;
        for (side, sign) in [(0usize, 1.0), (1, -1.0)] {
            if k == 0 && side == 1 {
                continue;
            }
            let theta = start + sign * k as f64 * step;
            if !(lo..=hi).contains(&theta) {
                continue;
            }
            inside = true;
            let r = residual(theta, ws).map(|(_, r)| r);
            match &r {
                Ok(0.0) => {
                    bracket = Some((theta, theta));
                    scanned.push((theta, r));
                    break 'scan;
                }
                Ok(v) => {
                    let prev = if k == 0 { last[0] } else { last[side] };
                    if let Some((tp, vp)) = prev
                        && vp.signum() != v.signum()
                    {
                        bracket = Some((tp, theta));
                        scanned.push((theta, r));
                        break 'scan;
                    }
                    last[side] = Some((theta, *v));
                    if k == 0 {
                        last[1] = last[0];
                    }
                }
                Err(_) => last[side] = None,
            }
            scanned.push((theta, r));
        }
        if !inside {
            break;
        }
        k += 1;
    }

    let Some((a, b)) = bracket else {
        return Err(no_angle(target, scanned, start));
    };
    let theta1 = if a == b {
        a
    } else {
        try_brent_root(|t| residual(t, ws).map(|(_, r)| r), a, b, THETA1_XTOL)
            .map_err(|e| match e {
                TryOptimizeError::Objective { x, source } => GaitError::TakeoffInfeasible {
                    vx1_mps: target.vx_mps,
                    theta1_deg: x.to_degrees(),
                    solved: false,
                    source: Box::new(source),
                },
                TryOptimizeError::Optimize(o) => GaitError::Optimize(o),
            })?
            .x
    };
    let (family, r) = residual(theta1, ws)?;
    Ok(TakeoffSolution {
        family,
        theta1_rad: theta1,
        residual_mps: r,
        evaluations,
    })
}

/// Why the scan found no bracket: the speeds the feasible stances reach, or the infeasible
/// stance next to the feasible one closest to the target.
fn no_angle(
    target: TakeoffTarget,
    mut scanned: Vec<(f64, Result<f64, GaitError>)>,
    start: f64,
) -> GaitError {
    scanned.sort_by(|a, b| a.0.total_cmp(&b.0));
    let best = scanned
        .iter()
        .enumerate()
        .filter_map(|(j, (_, r))| r.as_ref().ok().map(|v| (j, v.abs())))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(j, _)| j);
    let infeasible = |j: usize| {
        let (theta, r) = scanned.get(j)?;
        r.as_ref().err().map(|e| (*theta, e.clone()))
    };
    let cause = match best {
        // No feasible stance at all: the one nearest the touch-down angle says why.
        None => scanned
            .iter()
            .min_by(|a, b| (a.0 - start).abs().total_cmp(&(b.0 - start).abs()))
            .and_then(|(theta, r)| r.as_ref().err().map(|e| (*theta, e.clone()))),
        // The residual shrinks toward an infeasible neighbour: the target lies beyond it.
        Some(j) => {
            let size = |j: usize| scanned[j].1.as_ref().ok().map(|v| v.abs());
            let (left, right) = (j.checked_sub(1), Some(j + 1).filter(|&i| i < scanned.len()));
            let (l, r) = (left.and_then(size), right.and_then(size));
            let here = size(j).unwrap_or(0.0);
            match (l, r) {
                // Falling toward the right (or the left): the next one that way.
                (Some(l), _) if l > here => right.and_then(infeasible),
                (_, Some(r)) if r > here => left.and_then(infeasible),
                // No feasible neighbour: either infeasible one, the nearer the touch-down angle.
                (None, None) => {
                    let near = |i: &usize| (scanned[*i].0 - start).abs();
                    [left, right]
                        .into_iter()
                        .flatten()
                        .min_by(|a, b| near(a).total_cmp(&near(b)))
                        .and_then(infeasible)
                }
                _ => left
                    .and_then(infeasible)
                    .or_else(|| right.and_then(infeasible)),
            }
        }
    };
    if let Some((theta, e)) = cause {
        return GaitError::TakeoffInfeasible {
            vx1_mps: target.vx_mps,
            theta1_deg: theta.to_degrees(),
            solved: false,
            source: Box::new(e),
        };
    }
    let speeds = scanned
        .iter()
        .filter_map(|(_, r)| r.as_ref().ok().map(|v| v + target.vx_mps));
    let reached = speeds.fold(None, |acc: Option<(f64, f64)>, s| match acc {
        None => Some((s, s)),
        Some((a, b)) => Some((a.min(s), b.max(s))),
    });
    GaitError::NoTakeoffAngle {
        vx1_mps: target.vx_mps,
        lo_deg: THETA1_MIN_DEG,
        hi_deg: THETA1_MAX_DEG,
        reached_mps: reached,
    }
}

/// The measured, verified step of `F` that takes off at `target`: [`solve_theta1`], then
/// [`gait::run`] at the solved angle (its `params` hold the solved `theta1`, and so does
/// [`Gait::takeoff_angle_rad`]; its flight goes
/// from the take-off to the next touch-down at the same attack angle, which sets the step
/// length of the cost of transport).
pub fn takeoff_gait<F: Family>(
    td: &TouchDown,
    model: &Model,
    target: TakeoffTarget,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<Gait, GaitError> {
    let s = solve_theta1::<F>(td, model, target, opts, ws)?;
    match gait::run(&s.family, td, model, opts, ws) {
        Ok(g) => Ok(Gait {
            takeoff_angle_rad: Some(s.theta1_rad),
            ..g
        }),
        Err(e) => Err(GaitError::TakeoffInfeasible {
            vx1_mps: target.vx_mps,
            theta1_deg: s.theta1_rad.to_degrees(),
            solved: true,
            source: Box::new(e),
        }),
    }
}
