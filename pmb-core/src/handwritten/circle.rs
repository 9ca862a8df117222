//! The circular-arc path by hand, twice (docs/model.md "The paper's families", the circle paragraph):
//!
//! - [`circle_stance`]: the paper's own solver in the angle `t1` of the COM about the centre
//!   `C = (0, c)`, COM `= (R sin t1, c - R cos t1)`,
//!   `t1dd = (sin t1 / R) (c (R t1d^2 + g cos t1) / (c cos t1 - R) - g)`,
//!   `F = m (R t1d^2 + g cos t1) r / (c cos t1 - R)`, `t1(0) = asin(x0 / R)`, `t1d(0) = V / R`,
//!   integrated until the mirror point `t1 = -t1(0)`;
//! - [`HandCircle`]: the Cartesian family `p = c - sqrt(R^2 - x^2)` with its derivatives by
//!   hand, for the generic stance pipeline.
//!
//! Both fit `c` and `R` by the closed form `c = y0 + x0 vx0 / vy0`, `R = (x0 / vy0) V` (the
//! circle tangent to the touch-down velocity with its centre above the foot; `R > 0`).

use super::chain_rule::partials_from_path;
use crate::integrate::{Direction, EventSpec, IntegrateError, RungeKutta, Stats, Tolerance};
use crate::metrics::{Extremum, analyze_force};
use crate::model::fit::check_params;
use crate::model::{
    Dynamics, DynamicsPartials, Family, FitError, FitKind, Model, PathDerivs, StanceEnd, TouchDown,
};
use crate::stance::{force_threshold_at, integrate_error_time};
use nalgebra::Vector2;

/// Why the hand-written circle stance failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CircleError {
    #[error(
        "no circle: with vy0 = {vy0} m/s the touch-down velocity is horizontal (the circle does not exist)"
    )]
    /// A horizontal touch-down velocity (or a radius that does not exceed `|x0|`).
    NoCircle {
        /// Vertical touch-down velocity, m/s.
        vy0: f64,
    },
    #[error("invalid input: {what} = {value}")]
    /// A touch-down quantity is NaN or infinite.
    InvalidInput {
        /// Which quantity (`x0`, `y0`, `vx0`, `vy0`).
        what: &'static str,
        /// Its value.
        value: f64,
    },
    #[error("infeasible: angular velocity reaches 0 at t = {t_s:.4} s")]
    /// The body stops on the arc.
    Stops {
        /// Stance time, s.
        t_s: f64,
    },
    #[error("infeasible: the circle path is singular (c cos t1 = R) at t = {t_s:.4} s")]
    /// The arc is singular for the leg (`c cos t1 = R`).
    Singular {
        /// Stance time, s.
        t_s: f64,
    },
    #[error("infeasible: the leg force falls below zero at t = {t_s:.4} s")]
    /// The leg would have to pull.
    ForceNegative {
        /// Stance time, s.
        t_s: f64,
    },
    #[error("no end of stance before t = {t_s} s")]
    /// No end of stance within the time limit.
    NoEnd {
        /// The time limit, s.
        t_s: f64,
    },
    #[error("integration failed: {source}")]
    /// The integrator failed.
    Integrate {
        /// Stance time of the failure, s.
        t_s: f64,
        /// The integrator's error.
        #[source]
        source: IntegrateError,
    },
}

/// The centre height `c` and radius `R > 0` of the touch-down circle.
pub fn circle_params(td: &TouchDown) -> Result<(f64, f64), CircleError> {
    for (what, value) in [
        ("x0", td.x0),
        ("y0", td.y0),
        ("vx0", td.vx0),
        ("vy0", td.vy0),
    ] {
        if !value.is_finite() {
            return Err(CircleError::InvalidInput { what, value });
        }
    }
    if td.vy0 == 0.0 {
        return Err(CircleError::NoCircle { vy0: td.vy0 });
    }
    let c = td.y0 + td.x0 * td.vx0 / td.vy0;
    let radius = (td.x0 / td.vy0) * td.speed();
    if !(radius.is_finite() && radius > td.x0.abs() && c.is_finite()) {
        return Err(CircleError::NoCircle { vy0: td.vy0 });
    }
    Ok((c, radius))
}

/// Results of the hand-written circle stance. SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CircleStance {
    /// Height of the circle's centre above the foot, m.
    pub c: f64,
    /// Radius `R`, m.
    pub radius: f64,
    /// Stance duration, s.
    pub stance_time_s: f64,
    /// Leg force at touch-down, N.
    pub start_force_n: f64,
    /// At `t1 = 0` (mid-stance, `x = 0`).
    pub mid_force_n: f64,
    /// Time of mid-stance, s.
    pub mid_time_s: f64,
    /// Largest of the end values and the interior maxima (roots of `dF/dt`).
    pub max_force_n: f64,
    /// The integrator's step counts.
    pub stats: Stats,
}

/// `(F, dF/dt, t1dd)` at `(t1, t1d)`.
fn circle_force(c: f64, rr: f64, t1: f64, w: f64, model: &Model) -> (f64, f64, f64) {
    let g = model.gravity;
    let (s, co) = t1.sin_cos();
    let n = rr * w * w + g * co;
    let d = c * co - rr;
    let r = (rr * rr + c * c - 2.0 * c * rr * co).sqrt();
    let wd = (s / rr) * (c * n / d - g);
    let n_t = 2.0 * rr * w * wd - g * s * w;
    let d_t = -c * s * w;
    let r_t = c * rr * s * w / r;
    let f = model.mass * n * r / d;
    let f_t = model.mass * (n_t * r / d + n * r_t / d - n * r * d_t / (d * d));
    (f, f_t, wd)
}

/// The paper's circle solver in the angle about the centre, to the mirror point.
pub fn circle_stance(
    td: &TouchDown,
    model: &Model,
    rtol: f64,
) -> Result<CircleStance, CircleError> {
    let (c, rr) = circle_params(td)?;
    if let Err(e) = model.validate() {
        return Err(CircleError::InvalidInput {
            what: e.name,
            value: e.value,
        });
    }
    let m = *model;
    let t10 = (td.x0 / rr).asin();
    let w0 = td.speed() / rr;
    let f_min = -force_threshold_at(rtol, &m, td);
    let rhs = |_t: f64, s: &Vector2<f64>| Vector2::new(s[1], circle_force(c, rr, s[0], s[1], &m).2);
    let events = |_t: f64, s: &Vector2<f64>| {
        let f = circle_force(c, rr, s[0], s[1], &m).0;
        [s[0] + t10, s[1], c * s[0].cos() - rr, f - f_min, s[0]]
    };
    let spec = |direction, terminal| EventSpec {
        direction,
        terminal,
    };
    let specs = [
        spec(Direction::Rising, true),
        spec(Direction::Falling, true),
        spec(Direction::Either, true),
        spec(Direction::Falling, true),
        spec(Direction::Rising, false),
    ];
    let mut solver = RungeKutta::<2>::new();
    let out = solver
        .solve(
            Tolerance::new(rtol),
            rhs,
            0.0,
            Vector2::new(t10, w0),
            10.0,
            events,
            &specs,
        )
        .map_err(|source| CircleError::Integrate {
            t_s: integrate_error_time(&source),
            source,
        })?;
    let Some(hit) = out.terminal else {
        return Err(CircleError::NoEnd { t_s: out.t });
    };
    match hit.index {
        0 => {}
        1 => return Err(CircleError::Stops { t_s: hit.t }),
        2 => return Err(CircleError::Singular { t_s: hit.t }),
        _ => return Err(CircleError::ForceNegative { t_s: hit.t }),
    }
    let mid = solver
        .events()
        .iter()
        .find(|h| h.index == 4)
        .copied()
        .ok_or(CircleError::Stops { t_s: hit.t })?;
    let dense = solver.dense();
    let mut extrema: Vec<Extremum> = Vec::new();
    let force = analyze_force(
        dense.steps,
        |t| {
            let s = dense.eval(t);
            circle_force(c, rr, s[0], s[1], &m).0
        },
        |t| {
            let s = dense.eval(t);
            circle_force(c, rr, s[0], s[1], &m).1
        },
        m.weight(),
        &mut extrema,
    );
    Ok(CircleStance {
        c,
        radius: rr,
        stance_time_s: hit.t,
        start_force_n: force.start,
        mid_force_n: circle_force(c, rr, mid.y[0], mid.y[1], &m).0,
        mid_time_s: mid.t,
        max_force_n: force.max,
        stats: solver.stats(),
    })
}

/// The circular arc `y = c - sqrt(R^2 - x^2)` as a Cartesian family, derivatives by hand:
/// with `s = sqrt(R^2 - x^2)`, `p' = x / s`, `p'' = R^2 / s^3`, `p''' = 3 R^2 x / s^5`,
/// `p'''' = 3 R^2 (R^2 + 4 x^2) / s^7`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandCircle {
    /// `[c, R]`.
    coef: [f64; 2],
}

impl HandCircle {
    /// The circle with centre height `c` (m) and radius `radius` (m), as [`circle_params`] gives.
    pub fn new(c: f64, radius: f64) -> Self {
        HandCircle { coef: [c, radius] }
    }
}

impl Family for HandCircle {
    const NAME: &'static str = "HandCircle";
    const PATH: &'static str = "c - sqrt(R^2 - x^2)";
    const UNKNOWNS: &'static [&'static str] = &["c", "R"];
    const PARAMS: &'static [&'static str] = &[];
    const PARAM_DEFAULTS: &'static [f64] = &[];
    const EVEN: bool = true;
    const END: StanceEnd = StanceEnd::MirrorPoint;
    const FIT_KIND: FitKind = FitKind::ClosedForm;

    fn fit(td: &TouchDown, _model: &Model, params: &[f64]) -> Result<Self, FitError> {
        check_params(Self::NAME, Self::PARAMS, params)?;
        let (c, radius) =
            circle_params(td).map_err(|_| FitError::Singular { family: Self::NAME })?;
        Ok(HandCircle::new(c, radius))
    }

    fn coefficients(&self) -> &[f64] {
        &self.coef
    }

    fn params(&self) -> &[f64] {
        &[]
    }

    #[inline]
    fn path(&self, x: f64) -> PathDerivs {
        let [c, rr] = self.coef;
        let r2 = rr * rr;
        let s2 = r2 - x * x;
        let s = s2.sqrt();
        let s3 = s2 * s;
        let s5 = s3 * s2;
        let s7 = s5 * s2;
        PathDerivs {
            y: c - s,
            dy: x / s,
            d2y: r2 / s3,
            d3y: 3.0 * r2 * x / s5,
            d4y: 3.0 * r2 * (r2 + 4.0 * x * x) / s7,
        }
    }

    #[inline]
    fn dynamics(&self, x: f64, xd: f64, model: &Model) -> Dynamics {
        super::chain_rule::dynamics_from_path(x, xd, &self.path(x), model)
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
        let [_, rr] = self.coef;
        let s = (rr * rr - x * x).sqrt();
        // (dp, dp'', d(p - x p')) per coefficient: c, then R (ds/dR = R / s).
        let s3 = s * s * s;
        let parts = [
            (1.0, 0.0, 1.0),
            (
                -rr / s,
                2.0 * rr / s3 - 3.0 * rr * rr * rr / (s3 * s * s),
                -rr / s + x * x * rr / s3,
            ),
        ];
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

    fn residuals(&self, td: &TouchDown, _model: &Model, out: &mut [f64]) {
        let p = self.path(td.x0);
        out[0] = p.y - td.y0;
        out[1] = p.dy - td.vy0 / td.vx0;
    }

    fn coef_sensitivity(&self, _: &TouchDown, _: &Model, _: &mut [f64]) -> Result<(), FitError> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stance::slip::periodic_attack_angle;
    use crate::stance::{StanceOptions, Workspace, plan_stance};

    fn reference() -> (TouchDown, Model) {
        let model = Model::PAPER;
        let theta0 = periodic_attack_angle(3.0, -0.5, &model, &StanceOptions::default()).unwrap();
        (TouchDown::new(theta0, 3.0, -0.5, &model).unwrap(), model)
    }

    #[test]
    fn hand_circle_fit_and_partials() {
        let (td, model) = reference();
        let fam = HandCircle::fit(&td, &model, &[]).unwrap();
        let mut r = [0.0; 2];
        fam.residuals(&td, &model, &mut r);
        assert!(r.iter().all(|v| v.abs() < 1e-14), "{r:?}");
        let (x, xd, h) = (-0.11, 2.8, 1e-5);
        let close = |u: f64, v: f64| (u - v).abs() <= 1e-6 * (1.0 + v.abs());
        let p = fam.path(x);
        let ph = |x: f64| fam.path(x);
        let fd = |a: f64, b: f64| (a - b) / (2.0 * h);
        assert!(close(p.dy, fd(ph(x + h).y, ph(x - h).y)));
        assert!(close(p.d2y, fd(ph(x + h).dy, ph(x - h).dy)));
        assert!(close(p.d3y, fd(ph(x + h).d2y, ph(x - h).d2y)));
        assert!(close(p.d4y, fd(ph(x + h).d3y, ph(x - h).d3y)));
        let (mut dx, mut dfc) = ([0.0; 2], [0.0; 2]);
        fam.coef_partials(x, xd, &model, &mut dx, &mut dfc);
        for i in 0..2 {
            let (mut up, mut dn) = (fam, fam);
            up.coef[i] += h;
            dn.coef[i] -= h;
            let (fu, fl) = (up.dynamics(x, xd, &model), dn.dynamics(x, xd, &model));
            assert!(close(dfc[i], fd(fu.force, fl.force)), "dF/dcoef{i}");
            assert!(close(dx[i], fd(fu.xdd, fl.xdd)), "dxdd/dcoef{i}");
        }
        let flat = TouchDown { vy0: 0.0, ..td };
        assert!(matches!(
            HandCircle::fit(&flat, &model, &[]),
            Err(FitError::Singular { .. })
        ));
        assert!(matches!(
            circle_stance(&flat, &model, 1e-10),
            Err(CircleError::NoCircle { .. })
        ));
    }

    #[test]
    fn angle_solver_matches_cartesian_circle_and_table_1() {
        let (td, model) = reference();
        let rtol = 1e-12;
        let angle = circle_stance(&td, &model, rtol).unwrap();
        let fam = HandCircle::fit(&td, &model, &[]).unwrap();
        let mut ws = Workspace::new();
        let opts = StanceOptions {
            rtol,
            ..StanceOptions::default()
        };
        let mut st = plan_stance(&fam, &td, &model, &opts, &mut ws).unwrap();
        let m = st.metrics();
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(
            rel(angle.stance_time_s, m.stance_time_s) < 1e-9,
            "{angle:?} {m:?}"
        );
        assert!(
            rel(angle.start_force_n, m.start_force_n) < 1e-9,
            "{angle:?} {m:?}"
        );
        assert!(
            rel(angle.mid_force_n, m.mid_force_n) < 1e-9,
            "{angle:?} {m:?}"
        );
        assert!(
            rel(angle.max_force_n, m.max_force_n) < 1e-9,
            "{angle:?} {m:?}"
        );
        assert!(
            rel(angle.mid_time_s, m.mid_time_s) < 1e-9,
            "{angle:?} {m:?}"
        );
        // docs/model.md Table 1, circular arc: 1038 N, 872.2 N, 0.2054 s (within 0.5%).
        assert!(rel(angle.start_force_n, 1038.0) < 5e-3, "{angle:?}");
        assert!(rel(angle.mid_force_n, 872.2) < 5e-3, "{angle:?}");
        assert!(rel(angle.stance_time_s, 0.2054) < 5e-3, "{angle:?}");
        // End-peaked: the maximum is the start (= end) value.
        assert_eq!(m.profile, crate::metrics::Profile::EndPeaked);
        assert!(rel(m.max_force_n, m.start_force_n) < 1e-9);
    }
}
