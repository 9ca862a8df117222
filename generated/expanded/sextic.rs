// @generated from generated/src/sextic.rs by pmb_codegen::expand + prettyplease; refresh: UPDATE=1 cargo test --test system codegen::snapshots
/// Sextic path `y = a x^6 + b`, fitted by position and velocity at touch-down.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sextic {
    coef: [f64; 2],
    params: [f64; 0],
}
#[allow(dead_code)]
impl Sextic {
    /// The family with these coefficient and parameter values, without fitting.
    #[must_use]
    pub const fn from_parts(coef: [f64; 2], params: [f64; 0]) -> Self {
        Self { coef, params }
    }
    /// The fitted coefficient `a` of `y = a*x^6 + b`.
    #[must_use]
    pub fn a(&self) -> f64 {
        self.coef[0]
    }
    /// The fitted coefficient `b` of `y = a*x^6 + b`.
    #[must_use]
    pub fn b(&self) -> f64 {
        self.coef[1]
    }
}
#[allow(
    unused_variables,
    clippy::too_many_lines,
    clippy::unreadable_literal,
    clippy::excessive_precision
)]
impl ::pmb_core::Family for Sextic {
    const NAME: &'static str = "Sextic";
    const PATH: &'static str = "a*x^6 + b";
    const UNKNOWNS: &'static [&'static str] = &["a", "b"];
    const PARAMS: &'static [&'static str] = &[];
    const PARAM_DEFAULTS: &'static [f64] = &[];
    const EVEN: bool = true;
    const END: ::pmb_core::StanceEnd = ::pmb_core::StanceEnd::MirrorPoint;
    const FIT_KIND: ::pmb_core::FitKind = ::pmb_core::FitKind::Linear;
    fn fit(
        td: &::pmb_core::TouchDown,
        model: &::pmb_core::Model,
        params: &[f64],
    ) -> ::core::result::Result<Self, ::pmb_core::FitError> {
        ::pmb_core::model::fit::check_params(Self::NAME, Self::PARAMS, params)?;
        let __pmb_t0: f64 = td.x0 * td.x0;
        let __pmb_t1: f64 = __pmb_t0 * td.x0;
        let __pmb_a0: f64 = __pmb_t1 * __pmb_t1;
        let __pmb_a2: f64 = 6.0 * (__pmb_t0 * __pmb_t0 * td.x0);
        let __pmb_b1: f64 = td.vy0 / td.vx0;
        let __pmb_a = ::pmb_core::nalgebra::SMatrix::<
            f64,
            2,
            2,
        >::from_row_slice(&[__pmb_a0, 1.0, __pmb_a2, 0.0]);
        let __pmb_b = ::pmb_core::nalgebra::SVector::<
            f64,
            2,
        >::from_column_slice(&[td.y0, __pmb_b1]);
        let __pmb_z = ::pmb_core::model::fit::linear_solve::<
            2,
        >(Self::NAME, __pmb_a, __pmb_b)?;
        let __pmb_coef: [f64; 2] = [__pmb_z[0], __pmb_z[1]];
        let __pmb_params: [f64; 0] = [];
        if !__pmb_coef.iter().all(|__pmb_v| __pmb_v.is_finite()) {
            return ::core::result::Result::Err(::pmb_core::FitError::NonFinite {
                family: Self::NAME,
            });
        }
        ::core::result::Result::Ok(Self {
            coef: __pmb_coef,
            params: __pmb_params,
        })
    }
    #[inline]
    fn coefficients(&self) -> &[f64] {
        &self.coef
    }
    #[inline]
    fn params(&self) -> &[f64] {
        &self.params
    }
    #[inline]
    fn path(&self, x: f64) -> ::pmb_core::PathDerivs {
        let __pmb_t0: f64 = x * x;
        let __pmb_t1: f64 = __pmb_t0 * x;
        let __pmb_t2: f64 = __pmb_t0 * __pmb_t0;
        ::pmb_core::PathDerivs {
            y: __pmb_t1 * __pmb_t1 * self.coef[0] + self.coef[1],
            dy: 6.0 * (__pmb_t2 * x) * self.coef[0],
            d2y: 30.0 * __pmb_t2 * self.coef[0],
            d3y: 120.0 * __pmb_t1 * self.coef[0],
            d4y: 360.0 * __pmb_t0 * self.coef[0],
        }
    }
    #[inline]
    fn dynamics(
        &self,
        x: f64,
        xd: f64,
        model: &::pmb_core::Model,
    ) -> ::pmb_core::Dynamics {
        let __pmb_t0: f64 = x * x;
        let __pmb_t1: f64 = __pmb_t0 * x;
        let __pmb_t2: f64 = __pmb_t1 * __pmb_t1;
        let __pmb_t3: f64 = __pmb_t2 * self.coef[0] + self.coef[1];
        let __pmb_t4: f64 = __pmb_t0 * __pmb_t0;
        let __pmb_denom: f64 = self.coef[1] - 5.0 * __pmb_t2 * self.coef[0];
        let __pmb_n: f64 = model.gravity + 30.0 * __pmb_t4 * (xd * xd) * self.coef[0];
        let __pmb_q: f64 = __pmb_n / __pmb_denom;
        ::pmb_core::Dynamics {
            y: __pmb_t3,
            dy: 6.0 * (__pmb_t4 * x) * self.coef[0],
            denom: __pmb_denom,
            xdd: x * __pmb_q,
            force: model.mass * (__pmb_t0 + __pmb_t3 * __pmb_t3).sqrt() * __pmb_q,
            force_per_length: model.mass * __pmb_q,
        }
    }
    #[inline]
    fn dynamics_partials(
        &self,
        x: f64,
        xd: f64,
        model: &::pmb_core::Model,
    ) -> ::pmb_core::DynamicsPartials {
        let __pmb_t0: f64 = x * x;
        let __pmb_t1: f64 = __pmb_t0 * x;
        let __pmb_t2: f64 = __pmb_t1 * __pmb_t1;
        let __pmb_t3: f64 = __pmb_t2 * self.coef[0];
        let __pmb_t4: f64 = __pmb_t3 + self.coef[1];
        let __pmb_t5: f64 = __pmb_t0 * __pmb_t0;
        let __pmb_t6: f64 = __pmb_t5 * x;
        let __pmb_t7: f64 = self.coef[1] - 5.0 * __pmb_t2 * self.coef[0];
        let __pmb_t8: f64 = xd * xd;
        let __pmb_t9: f64 = model.gravity + 30.0 * __pmb_t5 * __pmb_t8 * self.coef[0];
        let __pmb_t10: f64 = 1.0 / -__pmb_t7;
        let __pmb_t11: f64 = __pmb_t0 + __pmb_t4 * __pmb_t4;
        let __pmb_t12: f64 = __pmb_t11.sqrt();
        let __pmb_t13: f64 = __pmb_t10 * __pmb_t10;
        let __pmb_t14: f64 = (12.0 * self.coef[0] * __pmb_t4 * __pmb_t5 + 2.0) * x;
        let __pmb_t15: f64 = 1.0 / __pmb_t12;
        let __pmb_t16: f64 = 0.5 * __pmb_t9 * __pmb_t10 * __pmb_t15;
        let __pmb_t17: f64 = (__pmb_t16 * __pmb_t14
            + 120.0 * __pmb_t1 * __pmb_t8 * self.coef[0] * __pmb_t10 * __pmb_t12)
            * model.mass;
        let __pmb_t18: f64 = -60.0 * __pmb_t5;
        let __pmb_t19: f64 = self.coef[0] * self.coef[0];
        let __pmb_t20: f64 = (-1800.0 * __pmb_t19 * __pmb_t9 * (__pmb_t13 * __pmb_t10)
            * __pmb_t12 * __pmb_t0
            + 7200.0 * __pmb_t8 * __pmb_t19 * __pmb_t13 * __pmb_t12) * __pmb_t1;
        let __pmb_t21: f64 = (__pmb_t20
            + 30.0 * self.coef[0] * __pmb_t9 * __pmb_t13 * __pmb_t15 * __pmb_t14) * x;
        let __pmb_t22: f64 = (__pmb_t21
            + 150.0 * self.coef[0] * __pmb_t9 * __pmb_t13 * __pmb_t12) * x
            - 120.0 * __pmb_t8 * self.coef[0] * __pmb_t10 * __pmb_t15 * __pmb_t14;
        let __pmb_t23: f64 = 0.25 * __pmb_t9 * __pmb_t10 * __pmb_t15
            * (__pmb_t14 * __pmb_t14) / __pmb_t11
            - __pmb_t16
                * ((72.0 * __pmb_t19 * __pmb_t2 + 60.0 * self.coef[0] * __pmb_t4)
                    * __pmb_t5 + 2.0);
        let __pmb_t24: f64 = (__pmb_t22 * x
            - 360.0 * __pmb_t8 * self.coef[0] * __pmb_t10 * __pmb_t12) * __pmb_t0
            + __pmb_t23;
        let __pmb_t25: f64 = __pmb_t5 * __pmb_t5 * x * xd * model.mass * __pmb_t19
            * __pmb_t13 * __pmb_t12;
        let __pmb_t26: f64 = 30.0 * xd * model.mass * self.coef[0] * __pmb_t10
            * __pmb_t15 * __pmb_t14 * x;
        let __pmb_t27: f64 = (__pmb_t26
            + 240.0 * xd * model.mass * self.coef[0] * __pmb_t10 * __pmb_t12) * __pmb_t1;
        ::pmb_core::DynamicsPartials {
            y: __pmb_t4,
            dy: 6.0 * __pmb_t6 * self.coef[0],
            denom: __pmb_t7,
            xdd: -x * __pmb_t9 * __pmb_t10,
            xdd_x: 30.0 * (__pmb_t3 * __pmb_t9 * __pmb_t13)
                - (120.0 * (__pmb_t5 * __pmb_t8 * self.coef[0] * __pmb_t10)
                    + __pmb_t9 * __pmb_t10),
            xdd_xd: -60.0 * __pmb_t6 * xd * self.coef[0] * __pmb_t10,
            force: -model.mass * __pmb_t9 * __pmb_t10 * __pmb_t12,
            force_x: 30.0
                * (__pmb_t6 * model.mass * self.coef[0] * __pmb_t9 * __pmb_t13
                    * __pmb_t12) - __pmb_t17,
            force_xd: __pmb_t18 * xd * model.mass * self.coef[0] * __pmb_t10 * __pmb_t12,
            force_xx: __pmb_t24 * model.mass,
            force_xxd: 1800.0 * __pmb_t25 - __pmb_t27,
            force_xdxd: __pmb_t18 * model.mass * self.coef[0] * __pmb_t10 * __pmb_t12,
        }
    }
    #[inline]
    fn coef_partials(
        &self,
        x: f64,
        xd: f64,
        model: &::pmb_core::Model,
        d_xdd: &mut [f64],
        d_force: &mut [f64],
    ) {
        let __pmb_t0: f64 = x * x;
        let __pmb_t1: f64 = __pmb_t0 * x;
        let __pmb_t2: f64 = __pmb_t1 * __pmb_t1;
        let __pmb_t3: f64 = __pmb_t2 * self.coef[0] + self.coef[1];
        let __pmb_t4: f64 = __pmb_t0 * __pmb_t0;
        let __pmb_t5: f64 = xd * xd;
        let __pmb_t6: f64 = model.gravity + 30.0 * __pmb_t4 * __pmb_t5 * self.coef[0];
        let __pmb_t7: f64 = (__pmb_t0 + __pmb_t3 * __pmb_t3).sqrt();
        let __pmb_t8: f64 = 1.0 / (5.0 * __pmb_t2 * self.coef[0] - self.coef[1]);
        let __pmb_t9: f64 = __pmb_t8 * __pmb_t8;
        let __pmb_t10: f64 = __pmb_t4 * x;
        let __pmb_t11: f64 = 30.0 * __pmb_t5;
        let __pmb_t12: f64 = -x * __pmb_t6 * __pmb_t9;
        let __pmb_t13: f64 = (model.mass * __pmb_t3 * __pmb_t6 * __pmb_t8 / __pmb_t7
            * __pmb_t0 + __pmb_t11 * model.mass * __pmb_t8 * __pmb_t7) * __pmb_t4;
        d_xdd[0] = (5.0 * __pmb_t6 * __pmb_t9 * __pmb_t0 - __pmb_t11 * __pmb_t8)
            * __pmb_t10;
        d_xdd[1] = __pmb_t12;
        d_force[0] = 5.0 * (-__pmb_t10 * model.mass * __pmb_t7 * __pmb_t12) - __pmb_t13;
        d_force[1] = (-0.5 * __pmb_t6 * __pmb_t8 * (2.0 * __pmb_t3) / __pmb_t7
            - __pmb_t6 * __pmb_t9 * __pmb_t7) * model.mass;
    }
    fn residuals(
        &self,
        td: &::pmb_core::TouchDown,
        model: &::pmb_core::Model,
        out: &mut [f64],
    ) {
        let __pmb_t0: f64 = td.x0 * td.x0;
        let __pmb_t1: f64 = __pmb_t0 * td.x0;
        out[0] = self.coef[1] + self.coef[0] * (__pmb_t1 * __pmb_t1) - td.y0;
        out[1] = 6.0 * self.coef[0] * (__pmb_t0 * __pmb_t0 * td.x0) - td.vy0 / td.vx0;
    }
    fn coef_sensitivity(
        &self,
        _td: &::pmb_core::TouchDown,
        _model: &::pmb_core::Model,
        _out: &mut [f64],
    ) -> ::core::result::Result<(), ::pmb_core::FitError> {
        ::core::result::Result::Ok(())
    }
    fn path_partials(&self, x: f64, out: &mut [::pmb_core::PathDerivs]) -> bool {
        let __pmb_t0: f64 = x * x;
        let __pmb_t1: f64 = __pmb_t0 * x;
        let __pmb_t2: f64 = __pmb_t0 * __pmb_t0;
        out[0] = ::pmb_core::PathDerivs {
            y: __pmb_t1 * __pmb_t1,
            dy: 6.0 * (__pmb_t2 * x),
            d2y: 30.0 * __pmb_t2,
            d3y: 120.0 * __pmb_t1,
            d4y: 360.0 * __pmb_t0,
        };
        out[1] = ::pmb_core::PathDerivs {
            y: 1.0,
            dy: 0.0,
            d2y: 0.0,
            d3y: 0.0,
            d4y: 0.0,
        };
        true
    }
    fn touchdown_sensitivity(
        &self,
        td: &::pmb_core::TouchDown,
        model: &::pmb_core::Model,
        out: &mut [f64],
    ) -> ::core::option::Option<::core::result::Result<(), ::pmb_core::FitError>> {
        let __pmb_t0: f64 = td.x0 * td.x0;
        let __pmb_t1: f64 = __pmb_t0 * __pmb_t0;
        let __pmb_t2: f64 = __pmb_t1 * td.x0;
        let __pmb_t3: f64 = __pmb_t0 * td.x0;
        let __pmb_t4: f64 = 1.0 / td.vx0;
        let __pmb_j0: f64 = __pmb_t3 * __pmb_t3;
        let __pmb_j2: f64 = 6.0 * __pmb_t2;
        let __pmb_dt0: f64 = 6.0 * self.coef[0] * __pmb_t2;
        let __pmb_dt1: f64 = -1.0;
        let __pmb_dt4: f64 = 30.0 * self.coef[0] * __pmb_t1;
        let __pmb_dt6: f64 = __pmb_t4 * __pmb_t4 * td.vy0;
        let __pmb_dt7: f64 = -__pmb_t4;
        let __pmb_j = ::pmb_core::nalgebra::SMatrix::<
            f64,
            2,
            2,
        >::from_row_slice(&[__pmb_j0, 1.0, __pmb_j2, 0.0]);
        let __pmb_dt = ::pmb_core::nalgebra::SMatrix::<
            f64,
            2,
            4,
        >::from_row_slice(
            &[__pmb_dt0, __pmb_dt1, 0.0, 0.0, __pmb_dt4, 0.0, __pmb_dt6, __pmb_dt7],
        );
        ::core::option::Option::Some(
            ::pmb_core::model::fit::sensitivity::<
                2,
                4,
            >(Self::NAME, __pmb_j, __pmb_dt, out),
        )
    }
}
