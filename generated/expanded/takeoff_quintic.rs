// @generated from generated/src/takeoff_quintic.rs by pmb_codegen::expand + prettyplease; refresh: UPDATE=1 cargo test --test system codegen::snapshots
/// Take-off quintic `y = c5 x^5 + c4 x^4 + c3 x^3 + c2 x^2 + c1 x + c0`: position, velocity
/// and acceleration (zero leg force) at touch-down and at the take-off point
/// `x1 = r0 sin(theta1)`, `y1 = r0 cos(theta1)` (`r0 = sqrt(x0^2 + y0^2)`, the leg at
/// touch-down), with the take-off velocity `(vx1, vy1)`. `theta1` is in rad; the stance
/// ends at `x1`. `pmb_core::takeoff` finds the `theta1` at which the stance's own dynamics
/// deliver `vx1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TakeoffQuintic {
    coef: [f64; 6],
    params: [f64; 3],
    end_x: f64,
}
#[allow(dead_code)]
impl TakeoffQuintic {
    /// The family with these coefficient and parameter values and this end of
    /// stance (m), without fitting.
    #[must_use]
    pub const fn from_parts(coef: [f64; 6], params: [f64; 3], end_x: f64) -> Self {
        Self { coef, params, end_x }
    }
    /// Where the stance ends, m: the declared `end: x = ..` at the fit's touch-down.
    #[must_use]
    pub fn end_x(&self) -> f64 {
        self.end_x
    }
    /// The fitted coefficient `c5` of `y = c5*x^5 + c4*x^4 + c3*x^3 + c2*x^2 + c1*x + c0`.
    #[must_use]
    pub fn c5(&self) -> f64 {
        self.coef[0]
    }
    /// The fitted coefficient `c4` of `y = c5*x^5 + c4*x^4 + c3*x^3 + c2*x^2 + c1*x + c0`.
    #[must_use]
    pub fn c4(&self) -> f64 {
        self.coef[1]
    }
    /// The fitted coefficient `c3` of `y = c5*x^5 + c4*x^4 + c3*x^3 + c2*x^2 + c1*x + c0`.
    #[must_use]
    pub fn c3(&self) -> f64 {
        self.coef[2]
    }
    /// The fitted coefficient `c2` of `y = c5*x^5 + c4*x^4 + c3*x^3 + c2*x^2 + c1*x + c0`.
    #[must_use]
    pub fn c2(&self) -> f64 {
        self.coef[3]
    }
    /// The fitted coefficient `c1` of `y = c5*x^5 + c4*x^4 + c3*x^3 + c2*x^2 + c1*x + c0`.
    #[must_use]
    pub fn c1(&self) -> f64 {
        self.coef[4]
    }
    /// The fitted coefficient `c0` of `y = c5*x^5 + c4*x^4 + c3*x^3 + c2*x^2 + c1*x + c0`.
    #[must_use]
    pub fn c0(&self) -> f64 {
        self.coef[5]
    }
    /// The design parameter `theta1` (default 0.3).
    #[must_use]
    pub fn theta1(&self) -> f64 {
        self.params[0]
    }
    /// The design parameter `vx1` (default 3).
    #[must_use]
    pub fn vx1(&self) -> f64 {
        self.params[1]
    }
    /// The design parameter `vy1` (default 0.5).
    #[must_use]
    pub fn vy1(&self) -> f64 {
        self.params[2]
    }
}
#[allow(
    unused_variables,
    clippy::too_many_lines,
    clippy::unreadable_literal,
    clippy::excessive_precision
)]
impl ::pmb_core::Family for TakeoffQuintic {
    const NAME: &'static str = "TakeoffQuintic";
    const PATH: &'static str = "c5*x^5 + c4*x^4 + c3*x^3 + c2*x^2 + c1*x + c0";
    const UNKNOWNS: &'static [&'static str] = &["c5", "c4", "c3", "c2", "c1", "c0"];
    const PARAMS: &'static [&'static str] = &["theta1", "vx1", "vy1"];
    const PARAM_DEFAULTS: &'static [f64] = &[0.3, 3.0, 0.5];
    const EVEN: bool = false;
    const END: ::pmb_core::StanceEnd = ::pmb_core::StanceEnd::AtFittedX;
    const FIT_KIND: ::pmb_core::FitKind = ::pmb_core::FitKind::Linear;
    fn fit(
        td: &::pmb_core::TouchDown,
        model: &::pmb_core::Model,
        params: &[f64],
    ) -> ::core::result::Result<Self, ::pmb_core::FitError> {
        ::pmb_core::model::fit::check_params(Self::NAME, Self::PARAMS, params)?;
        let __pmb_t0: f64 = 1.0 / td.vx0;
        let __pmb_t1: f64 = -model.gravity;
        let __pmb_t2: f64 = td.x0 * td.x0;
        let __pmb_t3: f64 = __pmb_t2 + td.y0 * td.y0;
        let __pmb_t4: f64 = __pmb_t3.sqrt();
        let __pmb_t5: f64 = params[0].sin();
        let __pmb_t6: f64 = 1.0 / params[1];
        let __pmb_t7: f64 = __pmb_t2 * __pmb_t2;
        let __pmb_t8: f64 = __pmb_t2 * td.x0;
        let __pmb_t9: f64 = __pmb_t3 * __pmb_t3;
        let __pmb_t10: f64 = __pmb_t5 * __pmb_t5;
        let __pmb_t11: f64 = __pmb_t10 * __pmb_t10;
        let __pmb_t12: f64 = __pmb_t10 * __pmb_t5;
        let __pmb_a0: f64 = __pmb_t7 * td.x0;
        let __pmb_a6: f64 = 5.0 * __pmb_t7;
        let __pmb_a7: f64 = 4.0 * __pmb_t8;
        let __pmb_a8: f64 = 3.0 * __pmb_t2;
        let __pmb_a9: f64 = 2.0 * td.x0;
        let __pmb_a12: f64 = 20.0 * __pmb_t8;
        let __pmb_a13: f64 = 12.0 * __pmb_t2;
        let __pmb_a14: f64 = 6.0 * td.x0;
        let __pmb_a18: f64 = __pmb_t9 * __pmb_t4 * (__pmb_t11 * __pmb_t5);
        let __pmb_a19: f64 = __pmb_t9 * __pmb_t11;
        let __pmb_a20: f64 = __pmb_t3 * __pmb_t4 * __pmb_t12;
        let __pmb_a21: f64 = __pmb_t3 * __pmb_t10;
        let __pmb_a22: f64 = __pmb_t4 * __pmb_t5;
        let __pmb_a24: f64 = 5.0 * __pmb_t9 * __pmb_t11;
        let __pmb_a25: f64 = 4.0 * __pmb_t3 * __pmb_t4 * __pmb_t12;
        let __pmb_a26: f64 = 3.0 * __pmb_t3 * __pmb_t10;
        let __pmb_a27: f64 = 2.0 * __pmb_t4 * __pmb_t5;
        let __pmb_a30: f64 = 20.0 * __pmb_t3 * __pmb_t4 * __pmb_t12;
        let __pmb_a31: f64 = 12.0 * __pmb_t3 * __pmb_t10;
        let __pmb_a32: f64 = 6.0 * __pmb_t4 * __pmb_t5;
        let __pmb_b1: f64 = __pmb_t0 * td.vy0;
        let __pmb_b2: f64 = __pmb_t1 * (__pmb_t0 * __pmb_t0);
        let __pmb_b3: f64 = __pmb_t4 * params[0].cos();
        let __pmb_b4: f64 = params[2] * __pmb_t6;
        let __pmb_b5: f64 = __pmb_t1 * (__pmb_t6 * __pmb_t6);
        let __pmb_a = ::pmb_core::nalgebra::SMatrix::<
            f64,
            6,
            6,
        >::from_row_slice(
            &[
                __pmb_a0,
                __pmb_t7,
                __pmb_t8,
                __pmb_t2,
                td.x0,
                1.0,
                __pmb_a6,
                __pmb_a7,
                __pmb_a8,
                __pmb_a9,
                1.0,
                0.0,
                __pmb_a12,
                __pmb_a13,
                __pmb_a14,
                2.0,
                0.0,
                0.0,
                __pmb_a18,
                __pmb_a19,
                __pmb_a20,
                __pmb_a21,
                __pmb_a22,
                1.0,
                __pmb_a24,
                __pmb_a25,
                __pmb_a26,
                __pmb_a27,
                1.0,
                0.0,
                __pmb_a30,
                __pmb_a31,
                __pmb_a32,
                2.0,
                0.0,
                0.0,
            ],
        );
        let __pmb_b = ::pmb_core::nalgebra::SVector::<
            f64,
            6,
        >::from_column_slice(&[td.y0, __pmb_b1, __pmb_b2, __pmb_b3, __pmb_b4, __pmb_b5]);
        let __pmb_z = ::pmb_core::model::fit::linear_solve::<
            6,
        >(Self::NAME, __pmb_a, __pmb_b)?;
        let __pmb_coef: [f64; 6] = [
            __pmb_z[0],
            __pmb_z[1],
            __pmb_z[2],
            __pmb_z[3],
            __pmb_z[4],
            __pmb_z[5],
        ];
        let __pmb_params: [f64; 3] = [params[0], params[1], params[2]];
        let __pmb_end_x: f64 = (td.x0 * td.x0 + td.y0 * td.y0).sqrt()
            * __pmb_params[0].sin();
        if !__pmb_coef
            .iter()
            .chain(::core::iter::once(&__pmb_end_x))
            .all(|__pmb_v| __pmb_v.is_finite())
        {
            return ::core::result::Result::Err(::pmb_core::FitError::NonFinite {
                family: Self::NAME,
            });
        }
        ::pmb_core::model::fit::check_end_ahead(Self::NAME, __pmb_end_x, td.x0)?;
        ::core::result::Result::Ok(Self {
            coef: __pmb_coef,
            params: __pmb_params,
            end_x: __pmb_end_x,
        })
    }
    #[inline]
    fn stance_end(&self) -> ::pmb_core::StanceEnd {
        ::pmb_core::StanceEnd::AtX(self.end_x)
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
        let __pmb_t0: f64 = (((self.coef[0] * x + self.coef[1]) * x + self.coef[2]) * x
            + self.coef[3]) * x;
        let __pmb_t1: f64 = 2.0 * self.coef[3];
        let __pmb_t2: f64 = ((5.0 * self.coef[0] * x + 4.0 * self.coef[1]) * x
            + 3.0 * self.coef[2]) * x + __pmb_t1;
        let __pmb_t3: f64 = 6.0 * self.coef[2];
        let __pmb_t4: f64 = 24.0 * self.coef[1];
        ::pmb_core::PathDerivs {
            y: (__pmb_t0 + self.coef[4]) * x + self.coef[5],
            dy: __pmb_t2 * x + self.coef[4],
            d2y: ((20.0 * self.coef[0] * x + 12.0 * self.coef[1]) * x + __pmb_t3) * x
                + __pmb_t1,
            d3y: (60.0 * self.coef[0] * x + __pmb_t4) * x + __pmb_t3,
            d4y: __pmb_t4 + 120.0 * x * self.coef[0],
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
        let __pmb_t1: f64 = (((self.coef[0] * x + self.coef[1]) * x + self.coef[2]) * x
            + self.coef[3]) * x;
        let __pmb_t2: f64 = (__pmb_t1 + self.coef[4]) * x + self.coef[5];
        let __pmb_t3: f64 = 2.0 * self.coef[3];
        let __pmb_t4: f64 = ((5.0 * self.coef[0] * x + 4.0 * self.coef[1]) * x
            + 3.0 * self.coef[2]) * x + __pmb_t3;
        let __pmb_t5: f64 = ((20.0 * self.coef[0] * x + 12.0 * self.coef[1]) * x
            + 6.0 * self.coef[2]) * x + __pmb_t3;
        let __pmb_t6: f64 = ((4.0 * self.coef[0] * x + 3.0 * self.coef[1]) * x
            + 2.0 * self.coef[2]) * x + self.coef[3];
        let __pmb_denom: f64 = self.coef[5] - __pmb_t6 * __pmb_t0;
        let __pmb_n: f64 = model.gravity + xd * xd * __pmb_t5;
        let __pmb_q: f64 = __pmb_n / __pmb_denom;
        ::pmb_core::Dynamics {
            y: __pmb_t2,
            dy: __pmb_t4 * x + self.coef[4],
            denom: __pmb_denom,
            xdd: x * __pmb_q,
            force: model.mass * (__pmb_t0 + __pmb_t2 * __pmb_t2).sqrt() * __pmb_q,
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
        let __pmb_t1: f64 = (((self.coef[0] * x + self.coef[1]) * x + self.coef[2]) * x
            + self.coef[3]) * x;
        let __pmb_t2: f64 = (__pmb_t1 + self.coef[4]) * x + self.coef[5];
        let __pmb_t3: f64 = 2.0 * self.coef[3];
        let __pmb_t4: f64 = ((5.0 * self.coef[0] * x + 4.0 * self.coef[1]) * x
            + 3.0 * self.coef[2]) * x + __pmb_t3;
        let __pmb_t5: f64 = __pmb_t4 * x + self.coef[4];
        let __pmb_t6: f64 = 6.0 * self.coef[2];
        let __pmb_t7: f64 = ((20.0 * self.coef[0] * x + 12.0 * self.coef[1]) * x
            + __pmb_t6) * x + __pmb_t3;
        let __pmb_t8: f64 = 24.0 * self.coef[1];
        let __pmb_t9: f64 = (60.0 * self.coef[0] * x + __pmb_t8) * x + __pmb_t6;
        let __pmb_t10: f64 = ((4.0 * self.coef[0] * x + 3.0 * self.coef[1]) * x
            + 2.0 * self.coef[2]) * x + self.coef[3];
        let __pmb_t11: f64 = self.coef[5] - __pmb_t10 * __pmb_t0;
        let __pmb_t12: f64 = xd * xd;
        let __pmb_t13: f64 = model.gravity + __pmb_t12 * __pmb_t7;
        let __pmb_t14: f64 = 1.0 / -__pmb_t11;
        let __pmb_t15: f64 = __pmb_t0 + __pmb_t2 * __pmb_t2;
        let __pmb_t16: f64 = __pmb_t15.sqrt();
        let __pmb_t17: f64 = __pmb_t7 * x;
        let __pmb_t18: f64 = __pmb_t14 * __pmb_t14;
        let __pmb_t19: f64 = 2.0 * __pmb_t2;
        let __pmb_t20: f64 = 2.0 * x + __pmb_t19 * __pmb_t5;
        let __pmb_t21: f64 = 1.0 / __pmb_t16;
        let __pmb_t22: f64 = 0.5 * __pmb_t13 * __pmb_t14 * __pmb_t21;
        let __pmb_t23: f64 = ((80.0 * self.coef[0] * x + 36.0 * self.coef[1]) * x
            + 12.0 * self.coef[2]) * x + __pmb_t3;
        let __pmb_t24: f64 = 2.0 * __pmb_t9;
        let __pmb_t25: f64 = (__pmb_t24 * __pmb_t18 * __pmb_t16 * __pmb_t17
            - __pmb_t9 * __pmb_t14 * __pmb_t21 * __pmb_t20
            - (__pmb_t8 + 120.0 * x * self.coef[0]) * __pmb_t14 * __pmb_t16) * __pmb_t12;
        let __pmb_t26: f64 = __pmb_t13 * __pmb_t18;
        let __pmb_t27: f64 = __pmb_t26 * __pmb_t16 * __pmb_t23
            + __pmb_t26 * __pmb_t21 * __pmb_t17 * __pmb_t20
            + 0.25 * __pmb_t13 * __pmb_t14 * __pmb_t21 * (__pmb_t20 * __pmb_t20)
                / __pmb_t15
            - 2.0 * __pmb_t13 * (__pmb_t18 * __pmb_t14) * __pmb_t16
                * (__pmb_t17 * __pmb_t17);
        let __pmb_t28: f64 = __pmb_t25
            + (__pmb_t27
                - __pmb_t22
                    * (2.0 * (__pmb_t5 * __pmb_t5) + __pmb_t19 * __pmb_t7 + 2.0));
        ::pmb_core::DynamicsPartials {
            y: __pmb_t2,
            dy: __pmb_t5,
            denom: __pmb_t11,
            xdd: -x * __pmb_t13 * __pmb_t14,
            xdd_x: x * __pmb_t13 * __pmb_t18 * __pmb_t17
                - (x * __pmb_t12 * __pmb_t9 * __pmb_t14 + __pmb_t13 * __pmb_t14),
            xdd_xd: -2.0 * x * xd * __pmb_t7 * __pmb_t14,
            force: -model.mass * __pmb_t13 * __pmb_t14 * __pmb_t16,
            force_x: model.mass * __pmb_t13 * __pmb_t18 * __pmb_t16 * __pmb_t17
                - (__pmb_t22 * __pmb_t20 + __pmb_t12 * __pmb_t9 * __pmb_t14 * __pmb_t16)
                    * model.mass,
            force_xd: -2.0 * xd * model.mass * __pmb_t7 * __pmb_t14 * __pmb_t16,
            force_xx: __pmb_t28 * model.mass,
            force_xxd: 2.0
                * (xd * model.mass * __pmb_t7 * __pmb_t18 * __pmb_t16 * __pmb_t17)
                - (__pmb_t7 * __pmb_t14 * __pmb_t21 * __pmb_t20
                    + __pmb_t24 * __pmb_t14 * __pmb_t16) * model.mass * xd,
            force_xdxd: -2.0 * model.mass * __pmb_t7 * __pmb_t14 * __pmb_t16,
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
        let __pmb_t1: f64 = __pmb_t0 * __pmb_t0;
        let __pmb_t2: f64 = __pmb_t0 * x;
        let __pmb_t3: f64 = (((self.coef[0] * x + self.coef[1]) * x + self.coef[2]) * x
            + self.coef[3]) * x;
        let __pmb_t4: f64 = (__pmb_t3 + self.coef[4]) * x + self.coef[5];
        let __pmb_t5: f64 = ((20.0 * self.coef[0] * x + 12.0 * self.coef[1]) * x
            + 6.0 * self.coef[2]) * x + 2.0 * self.coef[3];
        let __pmb_t6: f64 = xd * xd;
        let __pmb_t7: f64 = model.gravity + __pmb_t6 * __pmb_t5;
        let __pmb_t8: f64 = ((4.0 * self.coef[0] * x + 3.0 * self.coef[1]) * x
            + 2.0 * self.coef[2]) * x + self.coef[3];
        let __pmb_t9: f64 = (__pmb_t0 + __pmb_t4 * __pmb_t4).sqrt();
        let __pmb_t10: f64 = 1.0 / (__pmb_t8 * __pmb_t0 - self.coef[5]);
        let __pmb_t11: f64 = __pmb_t10 * __pmb_t10;
        let __pmb_t12: f64 = 20.0 * __pmb_t6;
        let __pmb_t13: f64 = 12.0 * __pmb_t6;
        let __pmb_t14: f64 = 6.0 * __pmb_t6;
        let __pmb_t15: f64 = __pmb_t7 * __pmb_t11;
        let __pmb_t16: f64 = 2.0 * __pmb_t6 * __pmb_t10;
        let __pmb_t17: f64 = -x;
        let __pmb_t18: f64 = __pmb_t17 * __pmb_t7 * __pmb_t11;
        let __pmb_t19: f64 = model.mass * __pmb_t9;
        let __pmb_t20: f64 = model.mass * __pmb_t4 * __pmb_t7 * __pmb_t10 / __pmb_t9
            * __pmb_t0;
        let __pmb_t21: f64 = __pmb_t17 * model.mass;
        d_xdd[0] = (4.0 * __pmb_t7 * __pmb_t11 * __pmb_t0 - __pmb_t12 * __pmb_t10)
            * __pmb_t1;
        d_xdd[1] = (3.0 * __pmb_t7 * __pmb_t11 * __pmb_t0 - __pmb_t13 * __pmb_t10)
            * __pmb_t2;
        d_xdd[2] = (2.0 * __pmb_t7 * __pmb_t11 * __pmb_t0 - __pmb_t14 * __pmb_t10)
            * __pmb_t0;
        d_xdd[3] = (__pmb_t15 * __pmb_t0 - __pmb_t16) * x;
        d_xdd[4] = 0.0;
        d_xdd[5] = __pmb_t18;
        d_force[0] = 4.0 * (__pmb_t19 * (__pmb_t1 * x * __pmb_t7 * __pmb_t11))
            - (__pmb_t20 + __pmb_t12 * model.mass * __pmb_t10 * __pmb_t9) * __pmb_t2;
        d_force[1] = 3.0 * (__pmb_t19 * (__pmb_t1 * __pmb_t7 * __pmb_t11))
            - (__pmb_t20 + __pmb_t13 * model.mass * __pmb_t10 * __pmb_t9) * __pmb_t0;
        d_force[2] = 2.0 * (__pmb_t19 * (__pmb_t2 * __pmb_t7 * __pmb_t11))
            - (__pmb_t20 + __pmb_t14 * model.mass * __pmb_t10 * __pmb_t9) * x;
        d_force[3] = __pmb_t21 * __pmb_t9 * __pmb_t18
            - (__pmb_t0 * __pmb_t4 * __pmb_t7 * __pmb_t10 / __pmb_t9
                + __pmb_t16 * __pmb_t9) * model.mass;
        d_force[4] = __pmb_t21 * __pmb_t4 * __pmb_t7 * __pmb_t10 / __pmb_t9;
        d_force[5] = (-0.5 * __pmb_t7 * __pmb_t10 * (2.0 * __pmb_t4) / __pmb_t9
            - __pmb_t15 * __pmb_t9) * model.mass;
    }
    fn residuals(
        &self,
        td: &::pmb_core::TouchDown,
        model: &::pmb_core::Model,
        out: &mut [f64],
    ) {
        let __pmb_t0: f64 = 1.0 / td.vx0;
        let __pmb_t1: f64 = td.x0 * td.x0 + td.y0 * td.y0;
        let __pmb_t2: f64 = __pmb_t1.sqrt();
        let __pmb_t3: f64 = self.params[0].sin();
        let __pmb_t4: f64 = __pmb_t1 * __pmb_t1;
        let __pmb_t5: f64 = __pmb_t3 * __pmb_t3;
        let __pmb_t6: f64 = __pmb_t5 * __pmb_t5;
        let __pmb_t7: f64 = __pmb_t5 * __pmb_t3;
        let __pmb_t8: f64 = 1.0 / self.params[1];
        let __pmb_t9: f64 = (((self.coef[0] * td.x0 + self.coef[1]) * td.x0
            + self.coef[2]) * td.x0 + self.coef[3]) * td.x0;
        let __pmb_t10: f64 = 5.0 * self.coef[0];
        let __pmb_t11: f64 = 4.0 * self.coef[1];
        let __pmb_t12: f64 = 3.0 * self.coef[2];
        let __pmb_t13: f64 = 2.0 * self.coef[3];
        let __pmb_t14: f64 = (((__pmb_t10 * td.x0 + __pmb_t11) * td.x0 + __pmb_t12)
            * td.x0 + __pmb_t13) * td.x0;
        let __pmb_t15: f64 = 20.0 * self.coef[0];
        let __pmb_t16: f64 = 12.0 * self.coef[1];
        let __pmb_t17: f64 = 6.0 * self.coef[2];
        let __pmb_t18: f64 = self.coef[5]
            + self.coef[0] * __pmb_t4 * __pmb_t2 * (__pmb_t6 * __pmb_t3)
            + self.coef[1] * __pmb_t4 * __pmb_t6
            + self.coef[2] * __pmb_t1 * __pmb_t2 * __pmb_t7
            + self.coef[3] * __pmb_t1 * __pmb_t5;
        out[0] = (__pmb_t9 + self.coef[4]) * td.x0 + (self.coef[5] - td.y0);
        out[1] = __pmb_t14 + (self.coef[4] - __pmb_t0 * td.vy0);
        out[2] = ((__pmb_t15 * td.x0 + __pmb_t16) * td.x0 + __pmb_t17) * td.x0
            + (__pmb_t13 + model.gravity * (__pmb_t0 * __pmb_t0));
        out[3] = __pmb_t18 + self.coef[4] * __pmb_t2 * __pmb_t3
            - __pmb_t2 * self.params[0].cos();
        out[4] = self.coef[4] + __pmb_t10 * __pmb_t4 * __pmb_t6
            + __pmb_t11 * __pmb_t1 * __pmb_t2 * __pmb_t7
            + __pmb_t12 * __pmb_t1 * __pmb_t5 + __pmb_t13 * __pmb_t2 * __pmb_t3
            - self.params[2] * __pmb_t8;
        out[5] = __pmb_t13 + __pmb_t15 * __pmb_t1 * __pmb_t2 * __pmb_t7
            + __pmb_t16 * __pmb_t1 * __pmb_t5 + __pmb_t17 * __pmb_t2 * __pmb_t3
            + model.gravity * (__pmb_t8 * __pmb_t8);
    }
    fn coef_sensitivity(
        &self,
        td: &::pmb_core::TouchDown,
        model: &::pmb_core::Model,
        out: &mut [f64],
    ) -> ::core::result::Result<(), ::pmb_core::FitError> {
        let __pmb_t0: f64 = td.x0 * td.x0;
        let __pmb_t1: f64 = __pmb_t0 + td.y0 * td.y0;
        let __pmb_t2: f64 = __pmb_t1.sqrt();
        let __pmb_t3: f64 = self.params[0].sin();
        let __pmb_t4: f64 = __pmb_t2 * __pmb_t3;
        let __pmb_t5: f64 = self.params[0].cos();
        let __pmb_t6: f64 = __pmb_t0 * __pmb_t0;
        let __pmb_t7: f64 = __pmb_t0 * td.x0;
        let __pmb_t8: f64 = __pmb_t1 * __pmb_t1;
        let __pmb_t9: f64 = __pmb_t3 * __pmb_t3;
        let __pmb_t10: f64 = __pmb_t9 * __pmb_t9;
        let __pmb_t11: f64 = __pmb_t9 * __pmb_t3;
        let __pmb_t12: f64 = __pmb_t4
            + 5.0 * self.coef[0] * __pmb_t8 * __pmb_t2 * __pmb_t10 * __pmb_t5
            + 4.0 * self.coef[1] * __pmb_t8 * __pmb_t11 * __pmb_t5;
        let __pmb_t13: f64 = 2.0 * self.coef[3];
        let __pmb_t14: f64 = __pmb_t12
            + 3.0 * self.coef[2] * __pmb_t1 * __pmb_t2 * __pmb_t9 * __pmb_t5
            + __pmb_t13 * __pmb_t1 * __pmb_t3 * __pmb_t5;
        let __pmb_t15: f64 = 6.0 * self.coef[2];
        let __pmb_t16: f64 = 20.0 * self.coef[0] * __pmb_t8 * __pmb_t11 * __pmb_t5
            + 12.0 * self.coef[1] * __pmb_t1 * __pmb_t2 * __pmb_t9 * __pmb_t5
            + __pmb_t15 * __pmb_t1 * __pmb_t3 * __pmb_t5;
        let __pmb_t17: f64 = 1.0 / self.params[1];
        let __pmb_t18: f64 = __pmb_t17 * __pmb_t17;
        let __pmb_j0: f64 = __pmb_t6 * td.x0;
        let __pmb_j6: f64 = 5.0 * __pmb_t6;
        let __pmb_j7: f64 = 4.0 * __pmb_t7;
        let __pmb_j8: f64 = 3.0 * __pmb_t0;
        let __pmb_j9: f64 = 2.0 * td.x0;
        let __pmb_j12: f64 = 20.0 * __pmb_t7;
        let __pmb_j13: f64 = 12.0 * __pmb_t0;
        let __pmb_j14: f64 = 6.0 * td.x0;
        let __pmb_j18: f64 = __pmb_t8 * __pmb_t2 * (__pmb_t10 * __pmb_t3);
        let __pmb_j19: f64 = __pmb_t8 * __pmb_t10;
        let __pmb_j20: f64 = __pmb_t1 * __pmb_t2 * __pmb_t11;
        let __pmb_j21: f64 = __pmb_t1 * __pmb_t9;
        let __pmb_j24: f64 = 5.0 * __pmb_t8 * __pmb_t10;
        let __pmb_j25: f64 = 4.0 * __pmb_t1 * __pmb_t2 * __pmb_t11;
        let __pmb_j26: f64 = 3.0 * __pmb_t1 * __pmb_t9;
        let __pmb_j27: f64 = 2.0 * __pmb_t2 * __pmb_t3;
        let __pmb_j30: f64 = 20.0 * __pmb_t1 * __pmb_t2 * __pmb_t11;
        let __pmb_j31: f64 = 12.0 * __pmb_t1 * __pmb_t9;
        let __pmb_j32: f64 = 6.0 * __pmb_t2 * __pmb_t3;
        let __pmb_dp9: f64 = __pmb_t14 + self.coef[4] * __pmb_t2 * __pmb_t5;
        let __pmb_dp12: f64 = __pmb_t16 + __pmb_t13 * __pmb_t2 * __pmb_t5;
        let __pmb_dp13: f64 = self.params[2] * __pmb_t18;
        let __pmb_dp14: f64 = -__pmb_t17;
        let __pmb_dp15: f64 = 60.0 * self.coef[0] * __pmb_t1 * __pmb_t2 * __pmb_t9
            * __pmb_t5 + 24.0 * self.coef[1] * __pmb_t1 * __pmb_t3 * __pmb_t5
            + __pmb_t15 * __pmb_t2 * __pmb_t5;
        let __pmb_dp16: f64 = -2.0 * model.gravity * (__pmb_t18 * __pmb_t17);
        let __pmb_j = ::pmb_core::nalgebra::SMatrix::<
            f64,
            6,
            6,
        >::from_row_slice(
            &[
                __pmb_j0,
                __pmb_t6,
                __pmb_t7,
                __pmb_t0,
                td.x0,
                1.0,
                __pmb_j6,
                __pmb_j7,
                __pmb_j8,
                __pmb_j9,
                1.0,
                0.0,
                __pmb_j12,
                __pmb_j13,
                __pmb_j14,
                2.0,
                0.0,
                0.0,
                __pmb_j18,
                __pmb_j19,
                __pmb_j20,
                __pmb_j21,
                __pmb_t4,
                1.0,
                __pmb_j24,
                __pmb_j25,
                __pmb_j26,
                __pmb_j27,
                1.0,
                0.0,
                __pmb_j30,
                __pmb_j31,
                __pmb_j32,
                2.0,
                0.0,
                0.0,
            ],
        );
        let __pmb_dp = ::pmb_core::nalgebra::SMatrix::<
            f64,
            6,
            3,
        >::from_row_slice(
            &[
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                __pmb_dp9,
                0.0,
                0.0,
                __pmb_dp12,
                __pmb_dp13,
                __pmb_dp14,
                __pmb_dp15,
                __pmb_dp16,
                0.0,
            ],
        );
        ::pmb_core::model::fit::sensitivity::<6, 3>(Self::NAME, __pmb_j, __pmb_dp, out)
    }
    fn path_partials(&self, x: f64, out: &mut [::pmb_core::PathDerivs]) -> bool {
        let __pmb_t0: f64 = x * x;
        let __pmb_t1: f64 = __pmb_t0 * __pmb_t0;
        let __pmb_t2: f64 = __pmb_t0 * x;
        out[0] = ::pmb_core::PathDerivs {
            y: __pmb_t1 * x,
            dy: 5.0 * __pmb_t1,
            d2y: 20.0 * __pmb_t2,
            d3y: 60.0 * __pmb_t0,
            d4y: 120.0 * x,
        };
        out[1] = ::pmb_core::PathDerivs {
            y: __pmb_t1,
            dy: 4.0 * __pmb_t2,
            d2y: 12.0 * __pmb_t0,
            d3y: 24.0 * x,
            d4y: 24.0,
        };
        out[2] = ::pmb_core::PathDerivs {
            y: __pmb_t2,
            dy: 3.0 * __pmb_t0,
            d2y: 6.0 * x,
            d3y: 6.0,
            d4y: 0.0,
        };
        out[3] = ::pmb_core::PathDerivs {
            y: __pmb_t0,
            dy: 2.0 * x,
            d2y: 2.0,
            d3y: 0.0,
            d4y: 0.0,
        };
        out[4] = ::pmb_core::PathDerivs {
            y: x,
            dy: 1.0,
            d2y: 0.0,
            d3y: 0.0,
            d4y: 0.0,
        };
        out[5] = ::pmb_core::PathDerivs {
            y: 1.0,
            dy: 0.0,
            d2y: 0.0,
            d3y: 0.0,
            d4y: 0.0,
        };
        out[6] = ::pmb_core::PathDerivs {
            y: 0.0,
            dy: 0.0,
            d2y: 0.0,
            d3y: 0.0,
            d4y: 0.0,
        };
        out[7] = ::pmb_core::PathDerivs {
            y: 0.0,
            dy: 0.0,
            d2y: 0.0,
            d3y: 0.0,
            d4y: 0.0,
        };
        out[8] = ::pmb_core::PathDerivs {
            y: 0.0,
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
        let __pmb_t2: f64 = __pmb_t0 * td.x0;
        let __pmb_t3: f64 = 4.0 * self.coef[1];
        let __pmb_t4: f64 = 2.0 * self.coef[3];
        let __pmb_t5: f64 = ((5.0 * self.coef[0] * td.x0 + __pmb_t3) * td.x0
            + 3.0 * self.coef[2]) * td.x0 + __pmb_t4;
        let __pmb_t6: f64 = 20.0 * self.coef[0];
        let __pmb_t7: f64 = 6.0 * self.coef[2];
        let __pmb_t8: f64 = __pmb_t0 + td.y0 * td.y0;
        let __pmb_t9: f64 = __pmb_t8.sqrt();
        let __pmb_t10: f64 = self.params[0].sin();
        let __pmb_t11: f64 = __pmb_t8 * __pmb_t8;
        let __pmb_t12: f64 = __pmb_t10 * __pmb_t10;
        let __pmb_t13: f64 = __pmb_t12 * __pmb_t12;
        let __pmb_t14: f64 = __pmb_t13 * __pmb_t10;
        let __pmb_t15: f64 = __pmb_t12 * __pmb_t10;
        let __pmb_t16: f64 = 4.0 * __pmb_t8;
        let __pmb_t17: f64 = __pmb_t16 * __pmb_t9;
        let __pmb_t18: f64 = 2.0 * __pmb_t9;
        let __pmb_t19: f64 = 20.0 * __pmb_t8;
        let __pmb_t20: f64 = 1.0 / td.vx0;
        let __pmb_t21: f64 = __pmb_t20 * __pmb_t20;
        let __pmb_t22: f64 = 24.0 * self.coef[1];
        let __pmb_t23: f64 = (__pmb_t11 * __pmb_t14 / __pmb_t9 + __pmb_t17 * __pmb_t14)
            * self.coef[0]
            + ((__pmb_t8 * __pmb_t15 / __pmb_t9 + __pmb_t18 * __pmb_t15) * self.coef[2]
                + (__pmb_t3 * __pmb_t8 * __pmb_t13 + __pmb_t4 * __pmb_t12
                    + self.coef[4] * __pmb_t10 / __pmb_t9
                    - self.params[0].cos() / __pmb_t9));
        let __pmb_t24: f64 = (__pmb_t16 * __pmb_t15 / __pmb_t9
            + 8.0 * __pmb_t9 * __pmb_t15) * self.coef[1]
            + (__pmb_t6 * __pmb_t8 * __pmb_t13 + __pmb_t7 * __pmb_t12
                + __pmb_t4 * __pmb_t10 / __pmb_t9);
        let __pmb_t25: f64 = (__pmb_t19 * __pmb_t15 / __pmb_t9
            + 40.0 * __pmb_t9 * __pmb_t15) * self.coef[0]
            + (__pmb_t22 * __pmb_t12 + __pmb_t7 * __pmb_t10 / __pmb_t9);
        let __pmb_j0: f64 = __pmb_t1 * td.x0;
        let __pmb_j6: f64 = 5.0 * __pmb_t1;
        let __pmb_j7: f64 = 4.0 * __pmb_t2;
        let __pmb_j8: f64 = 3.0 * __pmb_t0;
        let __pmb_j9: f64 = 2.0 * td.x0;
        let __pmb_j12: f64 = 20.0 * __pmb_t2;
        let __pmb_j13: f64 = 12.0 * __pmb_t0;
        let __pmb_j14: f64 = 6.0 * td.x0;
        let __pmb_j18: f64 = __pmb_t11 * __pmb_t9 * __pmb_t14;
        let __pmb_j19: f64 = __pmb_t11 * __pmb_t13;
        let __pmb_j20: f64 = __pmb_t8 * __pmb_t9 * __pmb_t15;
        let __pmb_j21: f64 = __pmb_t8 * __pmb_t12;
        let __pmb_j22: f64 = __pmb_t9 * __pmb_t10;
        let __pmb_j24: f64 = 5.0 * __pmb_t11 * __pmb_t13;
        let __pmb_j25: f64 = __pmb_t17 * __pmb_t15;
        let __pmb_j26: f64 = 3.0 * __pmb_t8 * __pmb_t12;
        let __pmb_j27: f64 = __pmb_t18 * __pmb_t10;
        let __pmb_j30: f64 = __pmb_t19 * __pmb_t9 * __pmb_t15;
        let __pmb_j31: f64 = 12.0 * __pmb_t8 * __pmb_t12;
        let __pmb_j32: f64 = 6.0 * __pmb_t9 * __pmb_t10;
        let __pmb_dt0: f64 = __pmb_t5 * td.x0 + self.coef[4];
        let __pmb_dt1: f64 = -1.0;
        let __pmb_dt4: f64 = ((__pmb_t6 * td.x0 + 12.0 * self.coef[1]) * td.x0
            + __pmb_t7) * td.x0 + __pmb_t4;
        let __pmb_dt6: f64 = __pmb_t21 * td.vy0;
        let __pmb_dt7: f64 = -__pmb_t20;
        let __pmb_dt8: f64 = (60.0 * self.coef[0] * td.x0 + __pmb_t22) * td.x0
            + __pmb_t7;
        let __pmb_dt10: f64 = -2.0 * model.gravity * (__pmb_t21 * __pmb_t20);
        let __pmb_dt12: f64 = __pmb_t23 * td.x0;
        let __pmb_dt13: f64 = __pmb_t23 * td.y0;
        let __pmb_dt16: f64 = __pmb_t24 * td.x0;
        let __pmb_dt17: f64 = __pmb_t24 * td.y0;
        let __pmb_dt20: f64 = __pmb_t25 * td.x0;
        let __pmb_dt21: f64 = __pmb_t25 * td.y0;
        let __pmb_j = ::pmb_core::nalgebra::SMatrix::<
            f64,
            6,
            6,
        >::from_row_slice(
            &[
                __pmb_j0,
                __pmb_t1,
                __pmb_t2,
                __pmb_t0,
                td.x0,
                1.0,
                __pmb_j6,
                __pmb_j7,
                __pmb_j8,
                __pmb_j9,
                1.0,
                0.0,
                __pmb_j12,
                __pmb_j13,
                __pmb_j14,
                2.0,
                0.0,
                0.0,
                __pmb_j18,
                __pmb_j19,
                __pmb_j20,
                __pmb_j21,
                __pmb_j22,
                1.0,
                __pmb_j24,
                __pmb_j25,
                __pmb_j26,
                __pmb_j27,
                1.0,
                0.0,
                __pmb_j30,
                __pmb_j31,
                __pmb_j32,
                2.0,
                0.0,
                0.0,
            ],
        );
        let __pmb_dt = ::pmb_core::nalgebra::SMatrix::<
            f64,
            6,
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
                __pmb_dt12,
                __pmb_dt13,
                0.0,
                0.0,
                __pmb_dt16,
                __pmb_dt17,
                0.0,
                0.0,
                __pmb_dt20,
                __pmb_dt21,
                0.0,
                0.0,
            ],
        );
        ::core::option::Option::Some(
            ::pmb_core::model::fit::sensitivity::<
                6,
                4,
            >(Self::NAME, __pmb_j, __pmb_dt, out),
        )
    }
}
