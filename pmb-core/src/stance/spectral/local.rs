//! What the spectral planner and its analysis read at one `x`: the path, `u` and the force.

use crate::metrics::{StancePoint, energy};
use crate::model::{Model, PathDerivs};

/// Everything the metrics read at one `x`, from the path there and `u`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Local {
    pub(super) x: f64,
    pub(super) p: PathDerivs,
    pub(super) u: f64,
    pub(super) xd: f64,
    pub(super) r: f64,
    /// `1 / D`, `D = p - x p'`.
    pub(super) inv_denom: f64,
    /// `q = (g + 2 p'' u) / D = F / (m r)`, 1/s^2.
    pub(super) q: f64,
    pub(super) force: f64,
}

impl Local {
    pub(super) fn new(x: f64, p: PathDerivs, u: f64, m: &Model) -> Local {
        Local::from_parts(x, p, u, (2.0 * u).sqrt(), 1.0 / (p.y - x * p.dy), m)
    }

    /// [`Self::new`] with `xd = sqrt(2 u)` and `1 / (p - x p')` already known (at the solve's
    /// points).
    #[inline(always)]
    pub(super) fn from_parts(
        x: f64,
        p: PathDerivs,
        u: f64,
        xd: f64,
        inv_denom: f64,
        m: &Model,
    ) -> Local {
        let q = (m.gravity + 2.0 * p.d2y * u) * inv_denom;
        // No overflow to guard against at a leg's scale: the plain root is 5x cheaper than hypot.
        let r = (x * x + p.y * p.y).sqrt();
        Local {
            x,
            p,
            u,
            xd,
            r,
            inv_denom,
            q,
            force: m.mass * r * q,
        }
    }

    pub(super) fn denom(&self) -> f64 {
        self.p.y - self.x * self.p.dy
    }

    /// `x + p p'` (`r r'`; its sign is the leg power's), m.
    pub(super) fn lever(&self) -> f64 {
        self.x + self.p.y * self.p.dy
    }

    /// `dF/dx` exactly: `F = m r q`, `r' = (x + p p') / r`, `u' = x q`, and `q'` ([`Self::dq`]).
    pub(super) fn force_dx_with(&self, m: &Model, dq: f64) -> f64 {
        let dr = self.lever() / self.r;
        m.mass * (dr * self.q + self.r * dq)
    }

    /// `dq/dx = (2 p''' u + 2 p'' u' + x p'' q) / D` with `u' = x q` (`D' = -x p''`), so
    /// `(2 p''' u + 3 x p'' q) / D`.
    pub(super) fn dq(&self) -> f64 {
        let (x, p) = (self.x, &self.p);
        (2.0 * p.d3y * self.u + 3.0 * x * p.d2y * self.q) * self.inv_denom
    }

    /// `dP/dx` with `P = m q xd w`, `w = x + p p'`: `xd' = x q / xd`, `w' = 1 + p'^2 + p p''`.
    pub(super) fn power_dx_with(&self, m: &Model, dq: f64, inv_xd: f64) -> f64 {
        let p = &self.p;
        let w = self.lever();
        let dw = 1.0 + p.dy * p.dy + p.y * p.d2y;
        let dxd = self.x * self.q * inv_xd;
        m.mass * ((dq * self.xd + self.q * dxd) * w + self.q * self.xd * dw)
    }

    /// `d^2q/dx^2`: with `M = 2 p''' u + 3 x p'' q` (so `q' = M / D`),
    /// `q'' = (M' + x p'' q') / D = (2 p'''' u + 5 x p''' q + 3 p'' q + 4 x p'' q') / D`.
    pub(super) fn d2q(&self, dq: f64) -> f64 {
        let (x, p, q) = (self.x, &self.p, self.q);
        (2.0 * p.d4y * self.u + 5.0 * x * p.d3y * q + 3.0 * p.d2y * q + 4.0 * x * p.d2y * dq)
            * self.inv_denom
    }

    /// `d^2F/dx^2 = m (r'' q + 2 r' q' + r q'')`, `r' = w / r`, `r'' = (w' - r'^2) / r`
    /// (`w = x + p p'`), N/m^2: the slope of `dF/dx` for Newton's method on its roots.
    pub(super) fn force_d2x(&self, m: &Model, dq: f64) -> f64 {
        let p = &self.p;
        let dr = self.lever() / self.r;
        let dw = 1.0 + p.dy * p.dy + p.y * p.d2y;
        let d2r = (dw - dr * dr) / self.r;
        m.mass * (d2r * self.q + 2.0 * dr * dq + self.r * self.d2q(dq))
    }

    /// `d^2P/dx^2` for `P = m q xd w`: the product rule on three factors, with
    /// `xd' = x q / xd`, `xd'' = (u'' - xd'^2) / xd`, `u'' = q + x q'`, `w' = 1 + p'^2 + p p''`,
    /// `w'' = 3 p' p'' + p p'''`, W/m^2: the slope of `dP/dx` for Newton's method on its roots.
    pub(super) fn power_d2x(&self, m: &Model, dq: f64, inv_xd: f64) -> f64 {
        let (p, q, xd) = (&self.p, self.q, self.xd);
        let w = self.lever();
        let dw = 1.0 + p.dy * p.dy + p.y * p.d2y;
        let d2w = 3.0 * p.dy * p.d2y + p.y * p.d3y;
        let dxd = self.x * q * inv_xd;
        let d2xd = (q + self.x * dq - dxd * dxd) * inv_xd;
        let d2q = self.d2q(dq);
        m.mass
            * (d2q * xd * w
                + q * d2xd * w
                + q * xd * d2w
                + 2.0 * (dq * dxd * w + dq * xd * dw + q * dxd * dw))
    }

    /// The leg power `F rd = m q xd (x + p p')`, W.
    pub(super) fn power(&self, m: &Model) -> f64 {
        m.mass * self.q * self.xd * (self.x + self.p.y * self.p.dy)
    }

    /// `m (xd^2 + yd^2) / 2 + m g y = m (u (1 + p'^2) + g p)`, J.
    pub(super) fn energy(&self, m: &Model) -> f64 {
        energy(m, self.p.y, self.xd, self.p.dy * self.xd)
    }

    pub(super) fn point(&self, t: f64) -> StancePoint {
        StancePoint::new(
            t,
            self.x,
            self.p.y,
            self.xd,
            self.p.dy * self.xd,
            self.force,
        )
    }
}
