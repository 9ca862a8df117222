//! Hand-written reference families: the independent check for generated code (tests) and its
//! baseline (benchmarks). Derivatives worked out by hand from docs/model.md "Planning a PMB stance
//! along a path"; nothing here is produced by the macro.

use crate::model::fit::{check_params, linear_solve};
use crate::model::{
    Dynamics, DynamicsPartials, Family, FitError, FitKind, Model, PathDerivs, StanceEnd, TouchDown,
};
use nalgebra::{SMatrix, SVector};

mod chain_rule;
mod circle;
mod sextic;
use chain_rule::{coef_partials_from_parts, even_quartic_parts};
pub use chain_rule::{dynamics_from_path, partials_from_path};
pub use circle::{CircleError, CircleStance, HandCircle, circle_params, circle_stance};
pub use sextic::HandFreeSextic;

/// The tuned quartic `y = a x^4 + b x^2 + c` fitted by position, velocity and acceleration
/// (docs/model.md "The paper's families"), by hand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandTunedQuartic {
    coef: [f64; 3],
}

impl HandTunedQuartic {
    /// Closed-form fit: `a = (k x0 - s) / (8 x0^3)` with slope `s = vy0/vx0` and curvature
    /// `k = -g/vx0^2`, then `b` and `c` by back-substitution.
    pub fn closed_form(td: &TouchDown, model: &Model) -> Self {
        let (x0, s, k) = (td.x0, td.vy0 / td.vx0, -model.gravity / (td.vx0 * td.vx0));
        let a = (k * x0 - s) / (8.0 * x0 * x0 * x0);
        let b = (k - 12.0 * a * x0 * x0) / 2.0;
        let c = td.y0 - a * x0.powi(4) - b * x0 * x0;
        HandTunedQuartic { coef: [a, b, c] }
    }
}

impl Family for HandTunedQuartic {
    const NAME: &'static str = "HandTunedQuartic";
    const PATH: &'static str = "a*x^4 + b*x^2 + c";
    const UNKNOWNS: &'static [&'static str] = &["a", "b", "c"];
    const PARAMS: &'static [&'static str] = &[];
    const PARAM_DEFAULTS: &'static [f64] = &[];
    const EVEN: bool = true;
    const END: StanceEnd = StanceEnd::MirrorPoint;
    const FIT_KIND: FitKind = FitKind::Linear;

    fn fit(td: &TouchDown, model: &Model, params: &[f64]) -> Result<Self, FitError> {
        check_params(Self::NAME, Self::PARAMS, params)?;
        let x0 = td.x0;
        let (x2, x3, x4) = (x0 * x0, x0 * x0 * x0, x0 * x0 * x0 * x0);
        #[rustfmt::skip]
        let a = SMatrix::<f64, 3, 3>::new(
            x4,         x2,       1.0,
            4.0 * x3,   2.0 * x0, 0.0,
            12.0 * x2,  2.0,      0.0,
        );
        let b = SVector::<f64, 3>::new(td.y0, td.vy0 / td.vx0, -model.gravity / (td.vx0 * td.vx0));
        let z = linear_solve(Self::NAME, a, b)?;
        Ok(HandTunedQuartic {
            coef: [z[0], z[1], z[2]],
        })
    }

    fn coefficients(&self) -> &[f64] {
        &self.coef
    }

    fn params(&self) -> &[f64] {
        &[]
    }

    #[inline]
    fn path(&self, x: f64) -> PathDerivs {
        let [a, b, c] = self.coef;
        let x2 = x * x;
        PathDerivs {
            y: (a * x2 + b) * x2 + c,
            dy: (4.0 * a * x2 + 2.0 * b) * x,
            d2y: 12.0 * a * x2 + 2.0 * b,
            d3y: 24.0 * a * x,
            d4y: 24.0 * a,
        }
    }

    #[inline]
    fn dynamics(&self, x: f64, xd: f64, model: &Model) -> Dynamics {
        let [a, b, c] = self.coef;
        let x2 = x * x;
        let y = (a * x2 + b) * x2 + c;
        let dy = (4.0 * a * x2 + 2.0 * b) * x;
        let d2y = 12.0 * a * x2 + 2.0 * b;
        let n = model.gravity + d2y * xd * xd;
        // p - x p' = c - b x^2 - 3 a x^4
        let denom = c - (b + 3.0 * a * x2) * x2;
        let q = n / denom;
        Dynamics {
            y,
            dy,
            denom,
            xdd: x * q,
            force: model.mass * (x2 + y * y).sqrt() * q,
            force_per_length: model.mass * q,
        }
    }

    fn dynamics_partials(&self, x: f64, xd: f64, model: &Model) -> DynamicsPartials {
        partials_from_path(x, xd, &self.path(x), model)
    }

    fn coef_partials(
        &self,
        x: f64,
        xd: f64,
        model: &Model,
        d_xdd: &mut [f64],
        d_force: &mut [f64],
    ) {
        let parts = even_quartic_parts(x);
        coef_partials_from_parts(x, xd, &self.path(x), model, &parts, d_xdd, d_force);
    }

    fn residuals(&self, td: &TouchDown, model: &Model, out: &mut [f64]) {
        let p = self.path(td.x0);
        out[0] = p.y - td.y0;
        out[1] = p.dy - td.vy0 / td.vx0;
        out[2] = p.d2y + model.gravity / (td.vx0 * td.vx0);
    }

    fn coef_sensitivity(&self, _: &TouchDown, _: &Model, _: &mut [f64]) -> Result<(), FitError> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> (TouchDown, Model) {
        let model = Model::PAPER;
        (
            TouchDown::new(17.83f64.to_radians(), 3.0, -0.5, &model).unwrap(),
            model,
        )
    }

    #[test]
    fn lu_fit_matches_closed_form_and_zero_start_force() {
        let (td, model) = reference();
        let fam = HandTunedQuartic::fit(&td, &model, &[]).unwrap();
        let closed = HandTunedQuartic::closed_form(&td, &model);
        for (u, v) in fam.coefficients().iter().zip(closed.coefficients()) {
            assert!((u - v).abs() <= 1e-12 * v.abs().max(1.0), "{u} vs {v}");
        }
        let mut r = [0.0; 3];
        fam.residuals(&td, &model, &mut r);
        assert!(r.iter().all(|v| v.abs() < 1e-12), "{r:?}");
        let f0 = fam.dynamics(td.x0, td.vx0, &model).force;
        assert!(f0.abs() < 1e-9 * model.weight(), "start force {f0}");
    }

    #[test]
    fn partials_match_central_differences() {
        let (td, model) = reference();
        let fam = HandTunedQuartic::fit(&td, &model, &[]).unwrap();
        let (x, xd, h) = (-0.13, 2.7, 1e-5);
        let p = fam.dynamics_partials(x, xd, &model);
        let f = |x: f64, xd: f64| fam.dynamics_partials(x, xd, &model);
        let fd = |a: f64, b: f64| (a - b) / (2.0 * h);
        let close = |u: f64, v: f64| (u - v).abs() <= 1e-6 * (1.0 + v.abs());
        assert!(close(p.force_x, fd(f(x + h, xd).force, f(x - h, xd).force)));
        assert!(close(
            p.force_xd,
            fd(f(x, xd + h).force, f(x, xd - h).force)
        ));
        assert!(close(p.xdd_x, fd(f(x + h, xd).xdd, f(x - h, xd).xdd)));
        assert!(close(p.xdd_xd, fd(f(x, xd + h).xdd, f(x, xd - h).xdd)));
        assert!(close(
            p.force_xx,
            fd(f(x + h, xd).force_x, f(x - h, xd).force_x)
        ));
        assert!(close(
            p.force_xxd,
            fd(f(x, xd + h).force_x, f(x, xd - h).force_x)
        ));
        assert!(close(
            p.force_xdxd,
            fd(f(x, xd + h).force_xd, f(x, xd - h).force_xd)
        ));
        let fast = fam.dynamics(x, xd, &model);
        assert!((fast.force - p.force).abs() < 1e-10 && (fast.xdd - p.xdd).abs() < 1e-12);
        let (mut dx, mut dfc) = ([0.0; 3], [0.0; 3]);
        fam.coef_partials(x, xd, &model, &mut dx, &mut dfc);
        for i in 0..3 {
            let mut up = fam;
            up.coef[i] += h;
            let mut dn = fam;
            dn.coef[i] -= h;
            let fu = up.dynamics(x, xd, &model);
            let fl = dn.dynamics(x, xd, &model);
            assert!(close(dfc[i], fd(fu.force, fl.force)), "dF/dcoef{i}");
            assert!(close(dx[i], fd(fu.xdd, fl.xdd)), "dxdd/dcoef{i}");
        }
    }
}
