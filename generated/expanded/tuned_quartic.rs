// @generated from generated/src/tuned_quartic.rs by pmb_codegen::expand + prettyplease; refresh: UPDATE=1 cargo test --test system codegen::snapshots
/// Tuned quartic `y = a x^4 + b x^2 + c`, fitted by position, velocity and acceleration
/// (zero leg force at touch-down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TunedQuartic {
    coef: [f64; 3],
    params: [f64; 0],
}
#[allow(dead_code)]
impl TunedQuartic {
    /// The family with these coefficient and parameter values, without fitting.
    #[must_use]
    pub const fn from_parts(coef: [f64; 3], params: [f64; 0]) -> Self {
        Self { coef, params }
    }
    /// The fitted coefficient `a` of `y = a*x^4 + b*x^2 + c`.
    #[must_use]
    pub fn a(&self) -> f64 {
        self.coef[0]
    }
    /// The fitted coefficient `b` of `y = a*x^4 + b*x^2 + c`.
    #[must_use]
    pub fn b(&self) -> f64 {
        self.coef[1]
    }
    /// The fitted coefficient `c` of `y = a*x^4 + b*x^2 + c`.
    #[must_use]
    pub fn c(&self) -> f64 {
        self.coef[2]
    }
}
#[allow(
    unused_variables,
    clippy::too_many_lines,
    clippy::unreadable_literal,
    clippy::excessive_precision
)]
impl ::pmb_core::Family for TunedQuartic {
    const NAME: &'static str = "TunedQuartic";
    const PATH: &'static str = "a*x^4 + b*x^2 + c";
    const UNKNOWNS: &'static [&'static str] = &["a", "b", "c"];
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
        let __pmb_t0: f64 = 1.0 / td.vx0;
        let __pmb_t1: f64 = td.x0 * td.x0;
        let __pmb_a0: f64 = __pmb_t1 * __pmb_t1;
        let __pmb_a3: f64 = 4.0 * (__pmb_t1 * td.x0);
        let __pmb_a4: f64 = 2.0 * td.x0;
        let __pmb_a6: f64 = 12.0 * __pmb_t1;
        let __pmb_b1: f64 = __pmb_t0 * td.vy0;
        let __pmb_b2: f64 = -model.gravity * (__pmb_t0 * __pmb_t0);
        let __pmb_a = ::pmb_core::nalgebra::SMatrix::<
            f64,
            3,
            3,
        >::from_row_slice(
            &[__pmb_a0, __pmb_t1, 1.0, __pmb_a3, __pmb_a4, 0.0, __pmb_a6, 2.0, 0.0],
        );
        let __pmb_b = ::pmb_core::nalgebra::SVector::<
            f64,
            3,
        >::from_column_slice(&[td.y0, __pmb_b1, __pmb_b2]);
        let __pmb_z = ::pmb_core::model::fit::linear_solve::<
            3,
        >(Self::NAME, __pmb_a, __pmb_b)?;
        let __pmb_coef: [f64; 3] = [__pmb_z[0], __pmb_z[1], __pmb_z[2]];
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
        let __pmb_t1: f64 = 2.0 * self.coef[1];
        ::pmb_core::PathDerivs {
            y: (self.coef[0] * __pmb_t0 + self.coef[1]) * __pmb_t0 + self.coef[2],
            dy: (4.0 * self.coef[0] * __pmb_t0 + __pmb_t1) * x,
            d2y: __pmb_t1 + 12.0 * __pmb_t0 * self.coef[0],
            d3y: 24.0 * x * self.coef[0],
            d4y: 24.0 * self.coef[0],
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
        let __pmb_t1: f64 = (self.coef[0] * __pmb_t0 + self.coef[1]) * __pmb_t0
            + self.coef[2];
        let __pmb_t2: f64 = 2.0 * self.coef[1];
        let __pmb_denom: f64 = self.coef[2]
            - (3.0 * self.coef[0] * __pmb_t0 + self.coef[1]) * __pmb_t0;
        let __pmb_n: f64 = model.gravity
            + xd * xd * (__pmb_t2 + 12.0 * __pmb_t0 * self.coef[0]);
        let __pmb_q: f64 = __pmb_n / __pmb_denom;
        ::pmb_core::Dynamics {
            y: __pmb_t1,
            dy: (4.0 * self.coef[0] * __pmb_t0 + __pmb_t2) * x,
            denom: __pmb_denom,
            xdd: x * __pmb_q,
            force: model.mass * (__pmb_t0 + __pmb_t1 * __pmb_t1).sqrt() * __pmb_q,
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
        let __pmb_t1: f64 = (self.coef[0] * __pmb_t0 + self.coef[1]) * __pmb_t0
            + self.coef[2];
        let __pmb_t2: f64 = 2.0 * self.coef[1];
        let __pmb_t3: f64 = (4.0 * self.coef[0] * __pmb_t0 + __pmb_t2) * x;
        let __pmb_t4: f64 = __pmb_t2 + 12.0 * __pmb_t0 * self.coef[0];
        let __pmb_t5: f64 = self.coef[2]
            - (3.0 * self.coef[0] * __pmb_t0 + self.coef[1]) * __pmb_t0;
        let __pmb_t6: f64 = xd * xd;
        let __pmb_t7: f64 = model.gravity + __pmb_t6 * __pmb_t4;
        let __pmb_t8: f64 = 1.0 / -__pmb_t5;
        let __pmb_t9: f64 = __pmb_t0 + __pmb_t1 * __pmb_t1;
        let __pmb_t10: f64 = __pmb_t9.sqrt();
        let __pmb_t11: f64 = (12.0 * self.coef[0] * __pmb_t0 + __pmb_t2) * x;
        let __pmb_t12: f64 = __pmb_t8 * __pmb_t8;
        let __pmb_t13: f64 = 2.0 * __pmb_t1;
        let __pmb_t14: f64 = 2.0 * x + __pmb_t13 * __pmb_t3;
        let __pmb_t15: f64 = 1.0 / __pmb_t10;
        let __pmb_t16: f64 = 0.5 * __pmb_t7 * __pmb_t8 * __pmb_t15;
        let __pmb_t17: f64 = (__pmb_t16 * __pmb_t14
            + 24.0 * x * __pmb_t6 * self.coef[0] * __pmb_t8 * __pmb_t10) * model.mass;
        let __pmb_t18: f64 = 24.0 * __pmb_t8;
        let __pmb_t19: f64 = ((48.0 * __pmb_t12 * __pmb_t10 * __pmb_t11
            - __pmb_t18 * __pmb_t15 * __pmb_t14) * x - __pmb_t18 * __pmb_t10)
            * self.coef[0];
        let __pmb_t20: f64 = __pmb_t7 * __pmb_t12;
        let __pmb_t21: f64 = __pmb_t20 * __pmb_t10
            * (__pmb_t2 + 36.0 * __pmb_t0 * self.coef[0])
            + __pmb_t20 * __pmb_t15 * __pmb_t11 * __pmb_t14
            + 0.25 * __pmb_t7 * __pmb_t8 * __pmb_t15 * (__pmb_t14 * __pmb_t14) / __pmb_t9
            - 2.0 * __pmb_t7 * (__pmb_t12 * __pmb_t8) * __pmb_t10
                * (__pmb_t11 * __pmb_t11);
        let __pmb_t22: f64 = __pmb_t19 * __pmb_t6
            + (__pmb_t21
                - __pmb_t16
                    * (2.0 * (__pmb_t3 * __pmb_t3) + __pmb_t13 * __pmb_t4 + 2.0));
        let __pmb_t23: f64 = (__pmb_t4 * __pmb_t8 * __pmb_t15 * __pmb_t14
            + 48.0 * x * self.coef[0] * __pmb_t8 * __pmb_t10) * model.mass * xd;
        ::pmb_core::DynamicsPartials {
            y: __pmb_t1,
            dy: __pmb_t3,
            denom: __pmb_t5,
            xdd: -x * __pmb_t7 * __pmb_t8,
            xdd_x: x * __pmb_t7 * __pmb_t12 * __pmb_t11
                - (24.0 * (__pmb_t0 * __pmb_t6 * self.coef[0] * __pmb_t8)
                    + __pmb_t7 * __pmb_t8),
            xdd_xd: -2.0 * x * xd * __pmb_t4 * __pmb_t8,
            force: -model.mass * __pmb_t7 * __pmb_t8 * __pmb_t10,
            force_x: model.mass * __pmb_t7 * __pmb_t12 * __pmb_t10 * __pmb_t11
                - __pmb_t17,
            force_xd: -2.0 * xd * model.mass * __pmb_t4 * __pmb_t8 * __pmb_t10,
            force_xx: __pmb_t22 * model.mass,
            force_xxd: 2.0
                * (xd * model.mass * __pmb_t4 * __pmb_t12 * __pmb_t10 * __pmb_t11)
                - __pmb_t23,
            force_xdxd: -2.0 * model.mass * __pmb_t4 * __pmb_t8 * __pmb_t10,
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
        let __pmb_t1: f64 = (self.coef[0] * __pmb_t0 + self.coef[1]) * __pmb_t0
            + self.coef[2];
        let __pmb_t2: f64 = xd * xd;
        let __pmb_t3: f64 = model.gravity
            + __pmb_t2 * (2.0 * self.coef[1] + 12.0 * __pmb_t0 * self.coef[0]);
        let __pmb_t4: f64 = (__pmb_t0 + __pmb_t1 * __pmb_t1).sqrt();
        let __pmb_t5: f64 = 1.0
            / ((3.0 * self.coef[0] * __pmb_t0 + self.coef[1]) * __pmb_t0 - self.coef[2]);
        let __pmb_t6: f64 = __pmb_t5 * __pmb_t5;
        let __pmb_t7: f64 = __pmb_t0 * x;
        let __pmb_t8: f64 = 12.0 * __pmb_t2;
        let __pmb_t9: f64 = __pmb_t3 * __pmb_t6;
        let __pmb_t10: f64 = 2.0 * __pmb_t2 * __pmb_t5;
        let __pmb_t11: f64 = -x;
        let __pmb_t12: f64 = __pmb_t11 * __pmb_t3 * __pmb_t6;
        let __pmb_t13: f64 = (model.mass * __pmb_t1 * __pmb_t3 * __pmb_t5 / __pmb_t4
            * __pmb_t0 + __pmb_t8 * model.mass * __pmb_t5 * __pmb_t4) * __pmb_t0;
        d_xdd[0] = (3.0 * __pmb_t3 * __pmb_t6 * __pmb_t0 - __pmb_t8 * __pmb_t5)
            * __pmb_t7;
        d_xdd[1] = (__pmb_t9 * __pmb_t0 - __pmb_t10) * x;
        d_xdd[2] = __pmb_t12;
        d_force[0] = 3.0 * (x * model.mass * __pmb_t4 * (__pmb_t7 * __pmb_t3 * __pmb_t6))
            - __pmb_t13;
        d_force[1] = __pmb_t11 * model.mass * __pmb_t4 * __pmb_t12
            - (__pmb_t0 * __pmb_t1 * __pmb_t3 * __pmb_t5 / __pmb_t4
                + __pmb_t10 * __pmb_t4) * model.mass;
        d_force[2] = (-0.5 * __pmb_t3 * __pmb_t5 * (2.0 * __pmb_t1) / __pmb_t4
            - __pmb_t9 * __pmb_t4) * model.mass;
    }
    fn residuals(
        &self,
        td: &::pmb_core::TouchDown,
        model: &::pmb_core::Model,
        out: &mut [f64],
    ) {
        let __pmb_t0: f64 = td.x0 * td.x0;
        let __pmb_t1: f64 = 1.0 / td.vx0;
        let __pmb_t2: f64 = 2.0 * self.coef[1];
        out[0] = (self.coef[0] * __pmb_t0 + self.coef[1]) * __pmb_t0
            + (self.coef[2] - td.y0);
        out[1] = (4.0 * self.coef[0] * __pmb_t0 + __pmb_t2) * td.x0 - __pmb_t1 * td.vy0;
        out[2] = __pmb_t2 + 12.0 * self.coef[0] * __pmb_t0
            + model.gravity * (__pmb_t1 * __pmb_t1);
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
        out[0] = ::pmb_core::PathDerivs {
            y: __pmb_t0 * __pmb_t0,
            dy: 4.0 * (__pmb_t0 * x),
            d2y: 12.0 * __pmb_t0,
            d3y: 24.0 * x,
            d4y: 24.0,
        };
        out[1] = ::pmb_core::PathDerivs {
            y: __pmb_t0,
            dy: 2.0 * x,
            d2y: 2.0,
            d3y: 0.0,
            d4y: 0.0,
        };
        out[2] = ::pmb_core::PathDerivs {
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
        let __pmb_t1: f64 = 2.0 * self.coef[1];
        let __pmb_t2: f64 = 1.0 / td.vx0;
        let __pmb_t3: f64 = __pmb_t2 * __pmb_t2;
        let __pmb_j0: f64 = __pmb_t0 * __pmb_t0;
        let __pmb_j3: f64 = 4.0 * (__pmb_t0 * td.x0);
        let __pmb_j4: f64 = 2.0 * td.x0;
        let __pmb_j6: f64 = 12.0 * __pmb_t0;
        let __pmb_dt0: f64 = (4.0 * self.coef[0] * __pmb_t0 + __pmb_t1) * td.x0;
        let __pmb_dt1: f64 = -1.0;
        let __pmb_dt4: f64 = __pmb_t1 + 12.0 * self.coef[0] * __pmb_t0;
        let __pmb_dt6: f64 = __pmb_t3 * td.vy0;
        let __pmb_dt7: f64 = -__pmb_t2;
        let __pmb_dt8: f64 = 24.0 * self.coef[0] * td.x0;
        let __pmb_dt10: f64 = -2.0 * model.gravity * (__pmb_t3 * __pmb_t2);
        let __pmb_j = ::pmb_core::nalgebra::SMatrix::<
            f64,
            3,
            3,
        >::from_row_slice(
            &[__pmb_j0, __pmb_t0, 1.0, __pmb_j3, __pmb_j4, 0.0, __pmb_j6, 2.0, 0.0],
        );
        let __pmb_dt = ::pmb_core::nalgebra::SMatrix::<
            f64,
            3,
            4,
        >::from_row_slice(
            &[
                __pmb_dt0,
                __pmb_dt1,
                0.0,
                0.0,
                __pmb_dt4,
                0.0,
                __pmb_dt6,
                __pmb_dt7,
                __pmb_dt8,
                0.0,
                __pmb_dt10,
                0.0,
            ],
        );
        ::core::option::Option::Some(
            ::pmb_core::model::fit::sensitivity::<
                3,
                4,
            >(Self::NAME, __pmb_j, __pmb_dt, out),
        )
    }
}
