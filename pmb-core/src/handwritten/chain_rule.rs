//! The chain rule of a path's dynamics, written out by hand (docs/model.md "Planning a PMB
//! stance along a path"): a leaf every hand-written family reads.

use crate::model::{Dynamics, DynamicsPartials, Model, PathDerivs};

/// `xdd` and `F` from the path's derivatives, written out by hand.
#[inline]
pub fn dynamics_from_path(x: f64, xd: f64, p: &PathDerivs, model: &Model) -> Dynamics {
    let n = model.gravity + p.d2y * xd * xd;
    let denom = p.y - x * p.dy;
    let q = n / denom;
    let r = (x * x + p.y * p.y).sqrt();
    Dynamics {
        y: p.y,
        dy: p.dy,
        denom,
        xdd: x * q,
        force: model.mass * r * q,
        force_per_length: model.mass * q,
    }
}

/// `xdd`, `F` and their partials in `x` and `xd` (second order for `F`), by hand.
pub fn partials_from_path(x: f64, xd: f64, p: &PathDerivs, model: &Model) -> DynamicsPartials {
    let m = model.mass;
    let n = model.gravity + p.d2y * xd * xd;
    let n_x = p.d3y * xd * xd;
    let n_xd = 2.0 * p.d2y * xd;
    let n_xx = p.d4y * xd * xd;
    let n_xxd = 2.0 * p.d3y * xd;
    let n_xdxd = 2.0 * p.d2y;
    let d = p.y - x * p.dy;
    let d_x = -x * p.d2y;
    let d_xx = -p.d2y - x * p.d3y;
    let q = n / d;
    let q_x = n_x / d - n * d_x / (d * d);
    let q_xd = n_xd / d;
    let q_xx = n_xx / d - 2.0 * n_x * d_x / (d * d) - n * d_xx / (d * d)
        + 2.0 * n * d_x * d_x / (d * d * d);
    let q_xxd = n_xxd / d - n_xd * d_x / (d * d);
    let q_xdxd = n_xdxd / d;
    let r = (x * x + p.y * p.y).sqrt();
    let s = x + p.y * p.dy;
    let r_x = s / r;
    let r_xx = (1.0 + p.dy * p.dy + p.y * p.d2y) / r - s * s / (r * r * r);
    DynamicsPartials {
        y: p.y,
        dy: p.dy,
        denom: d,
        xdd: x * q,
        xdd_x: q + x * q_x,
        xdd_xd: x * q_xd,
        force: m * r * q,
        force_x: m * (r_x * q + r * q_x),
        force_xd: m * r * q_xd,
        force_xx: m * (r_xx * q + 2.0 * r_x * q_x + r * q_xx),
        force_xxd: m * (r_x * q_xd + r * q_xxd),
        force_xdxd: m * r * q_xdxd,
    }
}

/// `d xdd / dk` and `dF / dk` for each fitted coefficient `k`, from its
/// `(dp/dk, dp''/dk, d(p - x p')/dk)` in `parts`: the chain rule through `q = N / (p - x p')`
/// and `r` (docs/model.md "Planning a PMB stance").
pub(crate) fn coef_partials_from_parts(
    x: f64,
    xd: f64,
    p: &PathDerivs,
    model: &Model,
    parts: &[(f64, f64, f64)],
    d_xdd: &mut [f64],
    d_force: &mut [f64],
) {
    let n = model.gravity + p.d2y * xd * xd;
    let d = p.y - x * p.dy;
    let r = (x * x + p.y * p.y).sqrt();
    for (i, &(dp, dp2, dd)) in parts.iter().enumerate() {
        let dq = dp2 * xd * xd / d - n * dd / (d * d);
        d_xdd[i] = x * dq;
        d_force[i] = model.mass * (p.y * dp / r * (n / d) + r * dq);
    }
}

/// `parts` for coefficients of `x^4`, `x^2` and `1` (the tuned quartic's `a, b, c`, the free
/// sextic's fitted `b, c, d`).
pub(crate) fn even_quartic_parts(x: f64) -> [(f64, f64, f64); 3] {
    let x2 = x * x;
    [
        (x2 * x2, 12.0 * x2, -3.0 * x2 * x2),
        (x2, 2.0, -x2),
        (1.0, 0.0, 1.0),
    ]
}
