//! The free sextic `y = a x^6 + b x^4 + c x^2 + d` by hand (docs/model.md "The paper's families"):
//! `a` is a free design parameter, `b, c, d` are fitted by position, velocity and acceleration
//! at touch-down, so the leg force starts at zero for every `a`.
//!
//! Closed-form fit, with slope `s = vy0 / vx0` and curvature `k = -g / vx0^2` at `x0`:
//! subtracting `x0` times the acceleration condition from the velocity condition eliminates
//! `c`: `8 b x0^3 = k x0 - s - 24 a x0^5`; then `c = (k - 30 a x0^4 - 12 b x0^2) / 2` and
//! `d = y0 - a x0^6 - b x0^4 - c x0^2`. The sensitivity to `a` follows from the same
//! elimination: `d(b, c, d)/da = (-3 x0^2, 3 x0^4, -x0^6)`, i.e. a unit change of `a` adds
//! `(x^2 - x0^2)^3` to the path (zero with its first two derivatives at `x0`).

use super::chain_rule::partials_from_path;
use crate::model::fit::check_params;
use crate::model::{
    Dynamics, DynamicsPartials, Family, FitError, FitKind, Model, PathDerivs, StanceEnd, TouchDown,
};

/// The free sextic by hand: coefficients `[b, c, d]`, parameter `[a]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandFreeSextic {
    coef: [f64; 3],
    params: [f64; 1],
}

impl HandFreeSextic {
    /// The design parameter `a`.
    pub fn a(&self) -> f64 {
        self.params[0]
    }
}

impl Family for HandFreeSextic {
    const NAME: &'static str = "HandFreeSextic";
    const PATH: &'static str = "a*x^6 + b*x^4 + c*x^2 + d";
    const UNKNOWNS: &'static [&'static str] = &["b", "c", "d"];
    const PARAMS: &'static [&'static str] = &["a"];
    const PARAM_DEFAULTS: &'static [f64] = &[0.0];
    const EVEN: bool = true;
    const END: StanceEnd = StanceEnd::MirrorPoint;
    const FIT_KIND: FitKind = FitKind::Linear;

    fn fit(td: &TouchDown, model: &Model, params: &[f64]) -> Result<Self, FitError> {
        check_params(Self::NAME, Self::PARAMS, params)?;
        let a = params[0];
        let x0 = td.x0;
        if x0 == 0.0 {
            return Err(FitError::Singular { family: Self::NAME });
        }
        let (s, k) = (td.vy0 / td.vx0, -model.gravity / (td.vx0 * td.vx0));
        let x2 = x0 * x0;
        let x4 = x2 * x2;
        let b = (k * x0 - s - 24.0 * a * x4 * x0) / (8.0 * x2 * x0);
        let c = 0.5 * (k - 30.0 * a * x4 - 12.0 * b * x2);
        let d = td.y0 - ((a * x2 + b) * x2 + c) * x2;
        let coef = [b, c, d];
        if !coef.iter().all(|v| v.is_finite()) {
            return Err(FitError::NonFinite { family: Self::NAME });
        }
        Ok(HandFreeSextic { coef, params: [a] })
    }

    fn coefficients(&self) -> &[f64] {
        &self.coef
    }

    fn params(&self) -> &[f64] {
        &self.params
    }

    #[inline]
    fn path(&self, x: f64) -> PathDerivs {
        let ([b, c, d], [a]) = (self.coef, self.params);
        let x2 = x * x;
        PathDerivs {
            y: ((a * x2 + b) * x2 + c) * x2 + d,
            dy: ((6.0 * a * x2 + 4.0 * b) * x2 + 2.0 * c) * x,
            d2y: (30.0 * a * x2 + 12.0 * b) * x2 + 2.0 * c,
            d3y: (120.0 * a * x2 + 24.0 * b) * x,
            d4y: 360.0 * a * x2 + 24.0 * b,
        }
    }

    #[inline]
    fn dynamics(&self, x: f64, xd: f64, model: &Model) -> Dynamics {
        let ([b, c, d], [a]) = (self.coef, self.params);
        let x2 = x * x;
        let y = ((a * x2 + b) * x2 + c) * x2 + d;
        let dy = ((6.0 * a * x2 + 4.0 * b) * x2 + 2.0 * c) * x;
        let d2y = (30.0 * a * x2 + 12.0 * b) * x2 + 2.0 * c;
        // p - x p' = d - c x^2 - 3 b x^4 - 5 a x^6
        let denom = d - ((5.0 * a * x2 + 3.0 * b) * x2 + c) * x2;
        let q = (model.gravity + d2y * xd * xd) / denom;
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
        // The fitted b, c, d multiply x^4, x^2 and 1, as the tuned quartic's a, b, c do.
        let parts = super::chain_rule::even_quartic_parts(x);
        super::chain_rule::coef_partials_from_parts(
            x,
            xd,
            &self.path(x),
            model,
            &parts,
            d_xdd,
            d_force,
        );
    }

    fn residuals(&self, td: &TouchDown, model: &Model, out: &mut [f64]) {
        let p = self.path(td.x0);
        out[0] = p.y - td.y0;
        out[1] = p.dy - td.vy0 / td.vx0;
        out[2] = p.d2y + model.gravity / (td.vx0 * td.vx0);
    }

    fn coef_sensitivity(
        &self,
        td: &TouchDown,
        _model: &Model,
        out: &mut [f64],
    ) -> Result<(), FitError> {
        let x2 = td.x0 * td.x0;
        out[0] = -3.0 * x2;
        out[1] = 3.0 * x2 * x2;
        out[2] = -x2 * x2 * x2;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::reference;

    #[test]
    fn fit_residuals_sensitivity_and_partials() {
        let (td, model) = reference();
        for a in [-30.0, -8.0, 0.0, 10.0] {
            let fam = HandFreeSextic::fit(&td, &model, &[a]).unwrap();
            let mut r = [0.0; 3];
            fam.residuals(&td, &model, &mut r);
            assert!(r.iter().all(|v| v.abs() < 1e-12), "a = {a}: {r:?}");
            let f0 = fam.dynamics(td.x0, td.vx0, &model).force;
            assert!(f0.abs() < 1e-9 * model.weight(), "start force {f0}");
            // d coef / da against a central difference of the fit.
            let h = 1e-4;
            let up = HandFreeSextic::fit(&td, &model, &[a + h]).unwrap();
            let dn = HandFreeSextic::fit(&td, &model, &[a - h]).unwrap();
            let mut s = [0.0; 3];
            fam.coef_sensitivity(&td, &model, &mut s).unwrap();
            for i in 0..3 {
                let fd = (up.coef[i] - dn.coef[i]) / (2.0 * h);
                assert!(
                    (s[i] - fd).abs() < 1e-9 * (1.0 + fd.abs()),
                    "{i}: {s:?} {fd}"
                );
            }
        }
        // Path derivatives, fast dynamics and coefficient partials against differences.
        let fam = HandFreeSextic::fit(&td, &model, &[-8.0]).unwrap();
        let (x, xd, h) = (-0.13, 2.7, 1e-5);
        let close = |u: f64, v: f64| (u - v).abs() <= 1e-6 * (1.0 + v.abs());
        let fd = |a: f64, b: f64| (a - b) / (2.0 * h);
        let (p, pu, pl) = (fam.path(x), fam.path(x + h), fam.path(x - h));
        assert!(close(p.dy, fd(pu.y, pl.y)) && close(p.d2y, fd(pu.dy, pl.dy)));
        assert!(close(p.d3y, fd(pu.d2y, pl.d2y)) && close(p.d4y, fd(pu.d3y, pl.d3y)));
        let slow = partials_from_path(x, xd, &p, &model);
        let fast = fam.dynamics(x, xd, &model);
        assert!((fast.force - slow.force).abs() < 1e-10 && (fast.xdd - slow.xdd).abs() < 1e-12);
        assert!((fast.denom - slow.denom).abs() < 1e-14);
        let (mut dx, mut dfc) = ([0.0; 3], [0.0; 3]);
        fam.coef_partials(x, xd, &model, &mut dx, &mut dfc);
        for i in 0..3 {
            let (mut up, mut dn) = (fam, fam);
            up.coef[i] += h;
            dn.coef[i] -= h;
            let (fu, fl) = (up.dynamics(x, xd, &model), dn.dynamics(x, xd, &model));
            assert!(close(dfc[i], fd(fu.force, fl.force)), "dF/dcoef{i}");
            assert!(close(dx[i], fd(fu.xdd, fl.xdd)), "dxdd/dcoef{i}");
        }
    }
}
