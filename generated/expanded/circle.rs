// @generated from generated/src/circle.rs by pmb_codegen::expand + prettyplease; refresh: UPDATE=1 cargo test --test system codegen::snapshots
/// Circular arc `y = c - sqrt(R^2 - x^2)`, tangent to the touch-down velocity with its
/// centre `(0, c)` above the foot; fitted by position and velocity (closed form, root `R > 0`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    coef: [f64; 2],
    params: [f64; 0],
}
#[allow(dead_code)]
impl Circle {
    /// The family with these coefficient and parameter values, without fitting.
    #[must_use]
    pub const fn from_parts(coef: [f64; 2], params: [f64; 0]) -> Self {
        Self { coef, params }
    }
    /// The fitted coefficient `c` of `y = c - sqrt(R^2 - x^2)`.
    #[must_use]
    pub fn c(&self) -> f64 {
        self.coef[0]
    }
    /// The fitted coefficient `R` of `y = c - sqrt(R^2 - x^2)`.
    #[allow(non_snake_case)]
    #[must_use]
    pub fn R(&self) -> f64 {
        self.coef[1]
    }
}
#[allow(
    unused_variables,
    clippy::too_many_lines,
    clippy::unreadable_literal,
    clippy::excessive_precision
)]
impl ::pmb_core::Family for Circle {
    const NAME: &'static str = "Circle";
    const PATH: &'static str = "c - sqrt(R^2 - x^2)";
    const UNKNOWNS: &'static [&'static str] = &["c", "R"];
    const PARAMS: &'static [&'static str] = &[];
    const PARAM_DEFAULTS: &'static [f64] = &[];
    const EVEN: bool = true;
    const END: ::pmb_core::StanceEnd = ::pmb_core::StanceEnd::MirrorPoint;
    const FIT_KIND: ::pmb_core::FitKind = ::pmb_core::FitKind::ClosedForm;
    fn fit(
        td: &::pmb_core::TouchDown,
        model: &::pmb_core::Model,
        params: &[f64],
    ) -> ::core::result::Result<Self, ::pmb_core::FitError> {
        ::pmb_core::model::fit::check_params(Self::NAME, Self::PARAMS, params)?;
        let __pmb_g0: f64 = td.x0 * td.x0;
        let __pmb_g1: f64 = 1.0 / td.vy0;
        let __pmb_g2: f64 = td.x0 * td.vx0 * __pmb_g1;
        let __pmb_g3: f64 = td.vx0 * td.vx0;
        let __pmb_g4: f64 = __pmb_g1 * __pmb_g1;
        let __pmb_g5: f64 = ((1.0 + __pmb_g3 * __pmb_g4) * __pmb_g0).sqrt();
        let __pmb_g6: f64 = td.y0 + (__pmb_g0 * __pmb_g3 * __pmb_g4).sqrt();
        let __pmb_cf1: f64 = -1.01 * td.x0;
        let __pmb_cf6: f64 = -__pmb_g5;
        let __pmb_start: [f64; 2] = [td.y0, __pmb_cf1];
        let __pmb_candidates: [[f64; 2]; 2] = [
            if __pmb_g2 >= 0.0 { [__pmb_g6, __pmb_g5] } else { [f64::NAN; 2] },
            if __pmb_g2 >= 0.0 { [__pmb_g6, __pmb_cf6] } else { [f64::NAN; 2] },
        ];
        let __pmb_closed = ::pmb_core::model::fit::closed_form_root::<
            2,
        >(
            &__pmb_candidates,
            &__pmb_start,
            |__pmb_z: &[f64; 2]| {
                let __pmb_s0: f64 = (__pmb_z[1] * __pmb_z[1] - td.x0 * td.x0).sqrt();
                let __pmb_side0: f64 = __pmb_z[0] - __pmb_s0;
                let __pmb_side2: f64 = td.x0 / __pmb_s0;
                let __pmb_side3: f64 = td.vy0 / td.vx0;
                let __pmb_sides: [(f64, f64); 2] = [
                    (__pmb_side0, td.y0),
                    (__pmb_side2, __pmb_side3),
                ];
                __pmb_sides
                    .iter()
                    .all(|&(__pmb_l, __pmb_r)| ::pmb_core::model::fit::sides_agree(
                        __pmb_l,
                        __pmb_r,
                    )) && __pmb_z[1] > 0.0
            },
        );
        let __pmb_z = match __pmb_closed {
            ::core::option::Option::Some(__pmb_z) => {
                ::pmb_core::nalgebra::SVector::<f64, 2>::from_column_slice(&__pmb_z)
            }
            ::core::option::Option::None => {
                let __pmb_guess = ::pmb_core::nalgebra::SVector::<
                    f64,
                    2,
                >::from_column_slice(&__pmb_start);
                let __pmb_z = ::pmb_core::model::fit::damped_newton::<
                    2,
                >(
                    Self::NAME,
                    |__pmb_z: &::pmb_core::nalgebra::SVector<f64, 2>| {
                        let __pmb_t0: f64 = __pmb_z[1] * __pmb_z[1] - td.x0 * td.x0;
                        let __pmb_t1: f64 = __pmb_t0.sqrt();
                        let __pmb_t2: f64 = -__pmb_z[1];
                        let __pmb_r0: f64 = __pmb_z[0] - (td.y0 + __pmb_t1);
                        let __pmb_r1: f64 = td.x0 / __pmb_t1 - td.vy0 / td.vx0;
                        let __pmb_j1: f64 = __pmb_t2 / __pmb_t1;
                        let __pmb_j3: f64 = __pmb_t2 * td.x0 / (__pmb_t0 * __pmb_t1);
                        let __pmb_r = ::pmb_core::nalgebra::SVector::<
                            f64,
                            2,
                        >::from_column_slice(&[__pmb_r0, __pmb_r1]);
                        let __pmb_j = ::pmb_core::nalgebra::SMatrix::<
                            f64,
                            2,
                            2,
                        >::from_row_slice(&[1.0, __pmb_j1, 0.0, __pmb_j3]);
                        if __pmb_r
                            .iter()
                            .chain(__pmb_j.iter())
                            .all(|__pmb_v| __pmb_v.is_finite())
                        {
                            ::core::option::Option::Some((__pmb_r, __pmb_j))
                        } else {
                            ::core::option::Option::None
                        }
                    },
                    __pmb_guess,
                )?;
                let __pmb_s0: f64 = (__pmb_z[1] * __pmb_z[1] - td.x0 * td.x0).sqrt();
                let __pmb_side0: f64 = __pmb_z[0] - __pmb_s0;
                let __pmb_side2: f64 = td.x0 / __pmb_s0;
                let __pmb_side3: f64 = td.vy0 / td.vx0;
                let __pmb_sides: [(f64, f64); 2] = [
                    (__pmb_side0, td.y0),
                    (__pmb_side2, __pmb_side3),
                ];
                ::pmb_core::model::fit::accept_root(Self::NAME, __pmb_sides)?;
                __pmb_z
            }
        };
        let __pmb_coef: [f64; 2] = [__pmb_z[0], __pmb_z[1]];
        let __pmb_params: [f64; 0] = [];
        let __pmb_lhs0: f64 = __pmb_coef[1];
        let __pmb_rhs0: f64 = 0.0;
        if !matches!(
            __pmb_lhs0.partial_cmp(& __pmb_rhs0),
            ::core::option::Option::Some(::core::cmp::Ordering::Greater)
        ) {
            return ::core::result::Result::Err(::pmb_core::FitError::Constraint {
                family: Self::NAME,
                constraint: "R > 0",
            });
        }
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
        let __pmb_t0: f64 = self.coef[1] * self.coef[1];
        let __pmb_t1: f64 = x * x;
        let __pmb_t2: f64 = __pmb_t0 - __pmb_t1;
        let __pmb_t3: f64 = __pmb_t2.sqrt();
        let __pmb_t4: f64 = 1.0 / __pmb_t3;
        let __pmb_t5: f64 = 1.0 / __pmb_t2;
        let __pmb_t6: f64 = __pmb_t5 * __pmb_t5;
        ::pmb_core::PathDerivs {
            y: self.coef[0] - __pmb_t3,
            dy: x * __pmb_t4,
            d2y: __pmb_t0 * __pmb_t5 * __pmb_t4,
            d3y: 3.0 * x * __pmb_t0 * __pmb_t6 * __pmb_t4,
            d4y: (15.0 * __pmb_t1 * (__pmb_t6 * __pmb_t5) * __pmb_t4
                + 3.0 * __pmb_t6 * __pmb_t4) * __pmb_t0,
        }
    }
    #[inline]
    fn dynamics(
        &self,
        x: f64,
        xd: f64,
        model: &::pmb_core::Model,
    ) -> ::pmb_core::Dynamics {
        let __pmb_t0: f64 = self.coef[1] * self.coef[1];
        let __pmb_t1: f64 = x * x;
        let __pmb_t2: f64 = __pmb_t0 - __pmb_t1;
        let __pmb_t3: f64 = __pmb_t2.sqrt();
        let __pmb_t4: f64 = self.coef[0] - __pmb_t3;
        let __pmb_t5: f64 = x / __pmb_t3;
        let __pmb_denom: f64 = __pmb_t4 - x * __pmb_t5;
        let __pmb_n: f64 = model.gravity + xd * xd * __pmb_t0 / (__pmb_t2 * __pmb_t3);
        let __pmb_q: f64 = __pmb_n / __pmb_denom;
        ::pmb_core::Dynamics {
            y: __pmb_t4,
            dy: __pmb_t5,
            denom: __pmb_denom,
            xdd: x * __pmb_q,
            force: model.mass * (__pmb_t1 + __pmb_t4 * __pmb_t4).sqrt() * __pmb_q,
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
        let __pmb_t0: f64 = self.coef[1] * self.coef[1];
        let __pmb_t1: f64 = x * x;
        let __pmb_t2: f64 = __pmb_t0 - __pmb_t1;
        let __pmb_t3: f64 = __pmb_t2.sqrt();
        let __pmb_t4: f64 = self.coef[0] - __pmb_t3;
        let __pmb_t5: f64 = 1.0 / __pmb_t3;
        let __pmb_t6: f64 = x * __pmb_t5;
        let __pmb_t7: f64 = 1.0 / __pmb_t2;
        let __pmb_t8: f64 = __pmb_t4 - x * __pmb_t6;
        let __pmb_t9: f64 = xd * xd;
        let __pmb_t10: f64 = model.gravity + __pmb_t9 * __pmb_t0 * __pmb_t7 * __pmb_t5;
        let __pmb_t11: f64 = 1.0 / __pmb_t8;
        let __pmb_t12: f64 = __pmb_t1 + __pmb_t4 * __pmb_t4;
        let __pmb_t13: f64 = __pmb_t12.sqrt();
        let __pmb_t14: f64 = __pmb_t7 * __pmb_t5;
        let __pmb_t15: f64 = (__pmb_t14 * __pmb_t1 + __pmb_t5) * x;
        let __pmb_t16: f64 = __pmb_t11 * __pmb_t11;
        let __pmb_t17: f64 = __pmb_t7 * __pmb_t7;
        let __pmb_t18: f64 = __pmb_t16 * __pmb_t10;
        let __pmb_t19: f64 = 3.0 * __pmb_t9 * __pmb_t0 * __pmb_t17 * __pmb_t5 * __pmb_t11
            * x + __pmb_t18 * __pmb_t15;
        let __pmb_t20: f64 = (2.0 + 2.0 * __pmb_t4 * __pmb_t5) * x;
        let __pmb_t21: f64 = 1.0 / __pmb_t13;
        let __pmb_t22: f64 = __pmb_t18 * __pmb_t13;
        let __pmb_t23: f64 = 0.5 * __pmb_t11 * __pmb_t10 * __pmb_t21;
        let __pmb_t24: f64 = 3.0 * x * __pmb_t9 * __pmb_t0 * __pmb_t17 * __pmb_t5
            * __pmb_t11 * __pmb_t13;
        let __pmb_t25: f64 = 3.0 * __pmb_t17 * __pmb_t5;
        let __pmb_t26: f64 = 2.0 * __pmb_t7;
        let __pmb_t27: f64 = __pmb_t26 * __pmb_t5;
        let __pmb_t28: f64 = __pmb_t25 * __pmb_t11;
        let __pmb_t29: f64 = 15.0 * (__pmb_t17 * __pmb_t7) * __pmb_t5 * __pmb_t11
            * __pmb_t13 * x
            + (6.0 * __pmb_t17 * __pmb_t5 * __pmb_t16 * __pmb_t13 * __pmb_t15
                + __pmb_t28 * __pmb_t21 * __pmb_t20);
        let __pmb_t30: f64 = __pmb_t22
            * ((__pmb_t25 * __pmb_t1 + 4.0 * __pmb_t7 * __pmb_t5) * __pmb_t1 + __pmb_t5)
            + __pmb_t18 * __pmb_t21 * __pmb_t15 * __pmb_t20;
        let __pmb_t31: f64 = __pmb_t30
            + 2.0 * (__pmb_t16 * __pmb_t11) * __pmb_t10 * __pmb_t13
                * (__pmb_t15 * __pmb_t15)
            + __pmb_t23
                * ((__pmb_t27 * __pmb_t4 + __pmb_t26) * __pmb_t1
                    + (2.0 * (__pmb_t4 * __pmb_t5) + 2.0));
        let __pmb_t32: f64 = (__pmb_t29 * x + __pmb_t28 * __pmb_t13) * __pmb_t0
            * __pmb_t9
            + (__pmb_t31
                - 0.25 * __pmb_t11 * __pmb_t10 * __pmb_t21 * (__pmb_t20 * __pmb_t20)
                    / __pmb_t12);
        let __pmb_t33: f64 = (__pmb_t27 * __pmb_t16 * __pmb_t13 * __pmb_t15
            + __pmb_t14 * __pmb_t11 * __pmb_t21 * __pmb_t20
            + 6.0 * x * __pmb_t17 * __pmb_t5 * __pmb_t11 * __pmb_t13) * __pmb_t0;
        ::pmb_core::DynamicsPartials {
            y: __pmb_t4,
            dy: __pmb_t6,
            denom: __pmb_t8,
            xdd: x * __pmb_t11 * __pmb_t10,
            xdd_x: __pmb_t19 * x + __pmb_t11 * __pmb_t10,
            xdd_xd: 2.0 * x * xd * __pmb_t0 * __pmb_t7 * __pmb_t5 * __pmb_t11,
            force: model.mass * __pmb_t11 * __pmb_t10 * __pmb_t13,
            force_x: (__pmb_t22 * __pmb_t15 + __pmb_t23 * __pmb_t20 + __pmb_t24)
                * model.mass,
            force_xd: 2.0 * xd * model.mass * __pmb_t0 * __pmb_t7 * __pmb_t5 * __pmb_t11
                * __pmb_t13,
            force_xx: __pmb_t32 * model.mass,
            force_xxd: __pmb_t33 * model.mass * xd,
            force_xdxd: 2.0 * model.mass * __pmb_t0 * __pmb_t7 * __pmb_t5 * __pmb_t11
                * __pmb_t13,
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
        let __pmb_t0: f64 = self.coef[1] * self.coef[1];
        let __pmb_t1: f64 = x * x;
        let __pmb_t2: f64 = __pmb_t0 - __pmb_t1;
        let __pmb_t3: f64 = __pmb_t2.sqrt();
        let __pmb_t4: f64 = self.coef[0] - __pmb_t3;
        let __pmb_t5: f64 = 1.0 / __pmb_t3;
        let __pmb_t6: f64 = xd * xd;
        let __pmb_t7: f64 = 1.0 / __pmb_t2;
        let __pmb_t8: f64 = model.gravity + __pmb_t6 * __pmb_t0 * __pmb_t7 * __pmb_t5;
        let __pmb_t9: f64 = (__pmb_t1 + __pmb_t4 * __pmb_t4).sqrt();
        let __pmb_t10: f64 = 1.0 / (__pmb_t4 - __pmb_t1 * __pmb_t5);
        let __pmb_t11: f64 = __pmb_t10 * __pmb_t10;
        let __pmb_t12: f64 = (__pmb_t5 - __pmb_t1 * __pmb_t7 * __pmb_t5) * self.coef[1];
        let __pmb_t13: f64 = (3.0 * (__pmb_t7 * __pmb_t7) * __pmb_t5 * __pmb_t0
            - 2.0 * __pmb_t7 * __pmb_t5) * self.coef[1] * __pmb_t6;
        let __pmb_t14: f64 = __pmb_t11 * __pmb_t8;
        let __pmb_t15: f64 = 1.0 / __pmb_t9;
        let __pmb_t16: f64 = (self.coef[1] * __pmb_t5 * __pmb_t4 * __pmb_t10 * __pmb_t8
            * __pmb_t15 + __pmb_t10 * __pmb_t9 * __pmb_t13) * model.mass;
        d_xdd[0] = -x * __pmb_t11 * __pmb_t8;
        d_xdd[1] = (__pmb_t14 * __pmb_t12 - __pmb_t10 * __pmb_t13) * x;
        d_force[0] = (0.5 * __pmb_t10 * __pmb_t8 * __pmb_t15 * (2.0 * __pmb_t4)
            - __pmb_t14 * __pmb_t9) * model.mass;
        d_force[1] = __pmb_t12 * (model.mass * __pmb_t11 * __pmb_t8 * __pmb_t9)
            - __pmb_t16;
    }
    fn residuals(
        &self,
        td: &::pmb_core::TouchDown,
        model: &::pmb_core::Model,
        out: &mut [f64],
    ) {
        let __pmb_t0: f64 = (self.coef[1] * self.coef[1] - td.x0 * td.x0).sqrt();
        out[0] = self.coef[0] - (td.y0 + __pmb_t0);
        out[1] = td.x0 / __pmb_t0 - td.vy0 / td.vx0;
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
        let __pmb_t0: f64 = self.coef[1] * self.coef[1];
        let __pmb_t1: f64 = x * x;
        let __pmb_t2: f64 = __pmb_t0 - __pmb_t1;
        let __pmb_t3: f64 = 1.0 / __pmb_t2.sqrt();
        let __pmb_t4: f64 = 1.0 / __pmb_t2;
        let __pmb_t5: f64 = __pmb_t4 * __pmb_t4;
        let __pmb_t6: f64 = __pmb_t5 * __pmb_t4;
        let __pmb_t7: f64 = 6.0 * __pmb_t5 * __pmb_t3;
        out[0] = ::pmb_core::PathDerivs {
            y: 1.0,
            dy: 0.0,
            d2y: 0.0,
            d3y: 0.0,
            d4y: 0.0,
        };
        out[1] = ::pmb_core::PathDerivs {
            y: -self.coef[1] * __pmb_t3,
            dy: -x * self.coef[1] * __pmb_t4 * __pmb_t3,
            d2y: (-3.0 * __pmb_t5 * __pmb_t3 * __pmb_t0 + 2.0 * __pmb_t4 * __pmb_t3)
                * self.coef[1],
            d3y: (-15.0 * __pmb_t6 * __pmb_t3 * __pmb_t0 + __pmb_t7) * self.coef[1] * x,
            d4y: ((-105.0 * __pmb_t1 * (__pmb_t5 * __pmb_t5) * __pmb_t3
                - 15.0 * __pmb_t6 * __pmb_t3) * __pmb_t0
                + (30.0 * __pmb_t1 * __pmb_t6 * __pmb_t3 + __pmb_t7)) * self.coef[1],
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
        let __pmb_t1: f64 = self.coef[1] * self.coef[1] - __pmb_t0;
        let __pmb_t2: f64 = __pmb_t1.sqrt();
        let __pmb_t3: f64 = -self.coef[1];
        let __pmb_t4: f64 = __pmb_t1 * __pmb_t2;
        let __pmb_t5: f64 = 1.0 / td.vx0;
        let __pmb_j1: f64 = __pmb_t3 / __pmb_t2;
        let __pmb_j3: f64 = __pmb_t3 * td.x0 / __pmb_t4;
        let __pmb_dt0: f64 = td.x0 / __pmb_t2;
        let __pmb_dt1: f64 = -1.0;
        let __pmb_dt4: f64 = 1.0 / __pmb_t2 + __pmb_t0 / __pmb_t4;
        let __pmb_dt6: f64 = __pmb_t5 * __pmb_t5 * td.vy0;
        let __pmb_dt7: f64 = -__pmb_t5;
        let __pmb_j = ::pmb_core::nalgebra::SMatrix::<
            f64,
            2,
            2,
        >::from_row_slice(&[1.0, __pmb_j1, 0.0, __pmb_j3]);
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
