//! Exact design derivatives of a stance planned in x (docs/model.md "Exact gradients of a
//! design"): how its metrics move when the family's parameters and the touch-down move.
//!
//! The path moves by `dp = sum_z (dp/dz) dz`, `z` the fitted unknowns (moved by the fit's
//! sensitivity, [`FittedPath::design_sensitivity`]) and the parameters
//! ([`FittedPath::path_partials`]). The stance equation `u' = a + b u` is linear in `u`, so
//! its variation at fixed `x` obeys the linear equation
//!
//! ```text
//! du' = b du + x (2 u dp'' - q dD) / D,     du(x0) = vx0 dvx0 - u'(x0) dx0
//! ```
//!
//! solved with the same integrating factor on the same Chebyshev points. Each metric's
//! variation follows from `du` and `dp` at the point where the metric is read (a maximum's
//! derivative is the variation of the function at its location, the envelope theorem), plus
//! the motion of the interval's ends (`dx1 = -dx0` at the mirror point).

use super::{Local, SpectralStance};
use crate::model::{FittedPath, PathDerivs, StanceEnd};

/// A direction in the design: how the family's parameters and the touch-down state move per
/// unit of one decision variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Direction {
    /// `d param_j`, one per parameter of the family (its unit per decision unit).
    pub params: Vec<f64>,
    /// `d (x0, y0, vx0, vy0)`: m, m, m/s, m/s per decision unit.
    pub touchdown: [f64; 4],
}

/// The derivatives of a gait's metrics along one [`Direction`], each in the metric's unit
/// per decision unit. The knee's are NaN when no leg was measured.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GaitDerivative {
    /// `d T`, s.
    pub stance_time_s: f64,
    /// `d max F`, N.
    pub max_force_n: f64,
    /// `d W` (positive work), J.
    pub work_j: f64,
    /// `d max |P|`, W.
    pub peak_power_w: f64,
    /// `d max |x| / p`.
    pub max_friction_ratio: f64,
    /// `d max tau`, N m.
    pub max_knee_torque_nm: f64,
    /// `d max tau / n`, N m.
    pub max_motor_torque_nm: f64,
    /// `d max |gamma'|`, rad/s.
    pub max_knee_speed_radps: f64,
    /// `d tf`, s (set by the gait, which knows the flight).
    pub flight_time_s: f64,
    /// `d L`, m (the gait's).
    pub step_length_m: f64,
    /// `d COT` (the gait's).
    pub cot: f64,
    /// `d (1 / (T + tf))`, Hz (the gait's).
    pub step_frequency_hz: f64,
}

/// The leg whose knee is differentiated, and where its maxima were found on this stance
/// (plain numbers, so the stance need not know `crate::leg`, which reads stances).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KneeAt {
    /// Thigh plus shank, m.
    pub reach_m: f64,
    /// `|thigh - shank|`, m.
    pub fold_m: f64,
    /// The gear ratio.
    pub gear: f64,
    /// When the largest knee torque occurs, s.
    pub torque_time_s: f64,
    /// When the fastest knee speed occurs, s.
    pub speed_time_s: f64,
}

/// Why a gait has no exact design derivatives (the caller falls back to differences).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoGradient {
    /// The family provides no design partials of its path (a hand-written reference).
    NotProvided,
    /// The fit's sensitivity could not be formed (a singular Jacobian at the fit).
    SingularFit,
    /// The stance was planned in time (the time planner asked for, or the spectral
    /// planner's fallback): its sensitivities are not built.
    TimePlanner,
    /// The stance does not end at the mirror point, or the step is not the symmetric
    /// periodic one (another landing angle, a flight not in closed form).
    NotSymmetric,
    /// A direction's parameter count differs from the family's.
    Shape,
}

impl NoGradient {
    /// A short reason, for a report.
    pub fn as_str(self) -> &'static str {
        match self {
            NoGradient::NotProvided => "the family provides no design partials",
            NoGradient::SingularFit => "the fit's sensitivity is singular",
            NoGradient::TimePlanner => "the stance was planned in time",
            NoGradient::NotSymmetric => "the step is not the symmetric periodic one",
            NoGradient::Shape => "a direction has the wrong number of parameters",
        }
    }
}

/// A point's fixed-`x` variations of the quantities the metrics read.
struct Moved {
    dp: PathDerivs,
    du: f64,
}

impl Local {
    /// `dq` at fixed `x`: `q = (g + 2 p'' u) / D`, `D = p - x p'`.
    fn vary_q(&self, v: &Moved) -> f64 {
        let d_denom = v.dp.y - self.x * v.dp.dy;
        (2.0 * (v.dp.d2y * self.u + self.p.d2y * v.du) - self.q * d_denom) * self.inv_denom
    }

    /// `dr` at fixed `x`, `r = sqrt(x^2 + p^2)`.
    fn vary_r(&self, v: &Moved) -> f64 {
        self.p.y * v.dp.y / self.r
    }

    fn vary_force(&self, v: &Moved, m: &crate::Model) -> f64 {
        m.mass * (self.vary_r(v) * self.q + self.r * self.vary_q(v))
    }

    /// `d (x + p p')`.
    fn vary_lever(&self, v: &Moved) -> f64 {
        v.dp.y * self.p.dy + self.p.y * v.dp.dy
    }

    /// `dP`, `P = m q xd w`, `dxd = du / xd`.
    fn vary_power(&self, v: &Moved, m: &crate::Model) -> f64 {
        let w = self.lever();
        m.mass
            * (self.vary_q(v) * self.xd * w
                + self.q * (v.du / self.xd) * w
                + self.q * self.xd * self.vary_lever(v))
    }

    /// `dE`, `E = m (u (1 + p'^2) + g p)`.
    fn vary_energy(&self, v: &Moved, m: &crate::Model) -> f64 {
        let p = &self.p;
        m.mass * (v.du * (1.0 + p.dy * p.dy) + 2.0 * self.u * p.dy * v.dp.dy + m.gravity * v.dp.y)
    }

    /// `dE/dx = F rd / xd = m q (x + p p')`.
    fn energy_dx(&self, m: &crate::Model) -> f64 {
        m.mass * self.q * self.lever()
    }

    /// The knee's torque and speed and their fixed-`x` variations and `x`-derivatives:
    /// `tau = F a(r)`, `gamma' = rd / a(r)`, `rd = xd w / r` (docs/model.md "A robot's leg and
    /// its limits"), with `a_r = (R^2 + f^2 - 2 r^2) / (2 sqrt(A)) - a / r`,
    /// `A = (R^2 - r^2)(r^2 - f^2)`.
    fn knee(&self, leg: &KneeAt, m: &crate::Model, v: &Moved) -> KneeMoves {
        let r = self.r;
        let (arm, arm_r) = crate::metrics::knee_arm(leg.reach_m, leg.fold_m, r);
        let (w, p) = (self.lever(), &self.p);
        let dw_dx = 1.0 + p.dy * p.dy + p.y * p.d2y;
        let r_x = w / r;
        let dq = self.dq();
        let force_x = self.force_dx_with(m, dq);
        let rd = self.xd * w / r;
        let speed = rd / arm;
        let dr = self.vary_r(v);
        let d_rd = ((v.du / self.xd) * w + self.xd * self.vary_lever(v)) / r - rd * dr / r;
        let xd_x = self.x * self.q / self.xd;
        KneeMoves {
            d_torque: self.vary_force(v, m) * arm + self.force * arm_r * dr,
            torque_x: force_x * arm + self.force * arm_r * r_x,
            speed,
            d_speed: d_rd / arm - speed * arm_r * dr / arm,
            speed_x: (xd_x * w + self.xd * dw_dx) / (r * arm)
                - speed * (r_x / r + arm_r * r_x / arm),
        }
    }
}

struct KneeMoves {
    d_torque: f64,
    torque_x: f64,
    speed: f64,
    d_speed: f64,
    speed_x: f64,
}

impl<F: FittedPath> SpectralStance<'_, F> {
    /// The exact derivatives of this stance's metrics along each direction (the stance
    /// part of [`GaitDerivative`]; the flight's fields are left 0 for the gait to fill), the
    /// knee's with `leg` (where its maxima were measured on this stance).
    pub fn design_derivatives(
        &self,
        leg: Option<KneeAt>,
        directions: &[Direction],
    ) -> Result<Vec<GaitDerivative>, NoGradient> {
        if self.family.end() != StanceEnd::MirrorPoint {
            return Err(NoGradient::NotSymmetric);
        }
        let fam = &self.family;
        let (nc, np) = (fam.coefficients().len(), fam.params().len());
        if directions.iter().any(|d| d.params.len() != np) {
            return Err(NoGradient::Shape);
        }
        let cols = np + 4;
        let mut sens = vec![0.0; nc * cols];
        match fam.design_sensitivity(&self.td, &self.model, &mut sens) {
            None => return Err(NoGradient::NotProvided),
            Some(Err(_)) => return Err(NoGradient::SingularFit),
            Some(Ok(())) => {}
        }
        // Each direction in the path's own variables: the unknowns, then the parameters.
        let dz: Vec<Vec<f64>> = directions
            .iter()
            .map(|d| {
                let mut z: Vec<f64> = (0..nc)
                    .map(|i| {
                        let row = &sens[i * cols..(i + 1) * cols];
                        let by_param: f64 =
                            row[..np].iter().zip(&d.params).map(|(s, v)| s * v).sum();
                        let by_td: f64 =
                            row[np..].iter().zip(&d.touchdown).map(|(s, v)| s * v).sum();
                        by_param + by_td
                    })
                    .collect();
                z.extend(&d.params);
                z
            })
            .collect();
        let mut partials = vec![PathDerivs::default(); nc + np];
        let mut dpath = |x: f64, z: &[f64]| -> Result<PathDerivs, NoGradient> {
            if !fam.path_partials(x, &mut partials) {
                return Err(NoGradient::NotProvided);
            }
            let mut d = PathDerivs::default();
            for (pz, &w) in partials.iter().zip(z) {
                d.y += pz.y * w;
                d.dy += pz.dy * w;
                d.d2y += pz.d2y * w;
                d.d3y += pz.d3y * w;
                d.d4y += pz.d4y * w;
            }
            Ok(d)
        };

        let m = self.model;
        let grid = self.grid();
        let n = grid.n;
        let half = 0.5 * (self.x1 - self.x0);
        let nodes: Vec<Local> = (0..=n).map(|j| self.node(j)).collect();
        // The integrating factor e^B, B = ∫ b, b = 2 x p'' / D (the same for every direction).
        let b: Vec<f64> = nodes
            .iter()
            .map(|l| 2.0 * l.x * l.p.d2y * l.inv_denom)
            .collect();
        let mut big_b = vec![0.0; n + 1];
        grid.cumulative_into(&b, &mut big_b);
        let factor: Vec<f64> = big_b.iter().map(|&v| (half * v).exp()).collect();
        let cc = grid.clenshaw_curtis();
        let t_end = self.stance_time_s();
        let (start, end) = (&nodes[0], &nodes[n]);
        let span = self.x1 - self.x0;
        // Where a metric's maximum lies: an end (its motion adds a term) or inside.
        let at = |t: f64| -> f64 {
            if t <= 0.0 {
                self.x0
            } else if t >= t_end {
                self.x1
            } else {
                self.x_at_time(t)
            }
        };
        let end_of = |x: f64| -> Option<bool> {
            if (x - self.x0).abs() <= 1e-6 * span {
                Some(false)
            } else if (x - self.x1).abs() <= 1e-6 * span {
                Some(true)
            } else {
                None
            }
        };
        // Where the analysis read the metrics: the maxima and the work's partition.
        let located = &self.ws.spectral.scan.located;
        let (x_force, x_power, x_friction) = (located.force_x, located.power_x, located.friction_x);
        let roots = &located.lever_roots;
        let x_knee = leg.map(|k| (at(k.torque_time_s), at(k.speed_time_s)));

        let mut out = Vec::with_capacity(directions.len());
        let mut du = vec![0.0; n + 1];
        let mut h = vec![0.0; n + 1];
        let mut dps = vec![PathDerivs::default(); n + 1];
        let mut integral = vec![0.0; n + 1];
        for (d, z) in directions.iter().zip(&dz) {
            let [dx0, _, dvx0, _] = d.touchdown;
            let dx1 = -dx0;
            for (j, l) in nodes.iter().enumerate() {
                let dp = dpath(l.x, z)?;
                let d_denom = dp.y - l.x * dp.dy;
                h[j] = l.x * (2.0 * l.u * dp.d2y - l.q * d_denom) * l.inv_denom / factor[j];
                dps[j] = dp;
            }
            grid.cumulative_into(&h, &mut integral);
            // du(x0) at fixed x: the start moves by dx0 along u' = x q.
            let du0 = self.td.vx0 * dvx0 - start.x * start.q * dx0;
            for j in 0..=n {
                du[j] = factor[j] * (du0 + half * integral[j]);
            }
            let mut moved = |x: f64| -> Result<(Local, Moved), NoGradient> {
                let l = self.local(x);
                let s = self.to_s(x);
                Ok((
                    l,
                    Moved {
                        dp: dpath(x, z)?,
                        du: grid.eval(&du, s),
                    },
                ))
            };
            let node_moved = |j: usize| Moved {
                dp: dps[j],
                du: du[j],
            };
            let (v0, v1) = (node_moved(0), node_moved(n));
            // The end terms: a quantity read at an end moves with it.
            let end_shift = |is_end: Option<bool>, slope: f64| match is_end {
                Some(false) => slope * dx0,
                Some(true) => slope * dx1,
                None => 0.0,
            };

            // T = ∫ dx / xd: d(1 / xd) = -du / xd^3.
            let inner: f64 = (0..=n)
                .map(|j| -cc[j] * du[j] / (nodes[j].xd * nodes[j].u * 2.0))
                .sum();
            let d_time = half * inner + dx1 / end.xd - dx0 / start.xd;

            let (lf, vf) = moved(x_force)?;
            let e = end_of(x_force);
            let d_force = lf.vary_force(&vf, &m) + end_shift(e, lf.force_dx_with(&m, lf.dq()));

            let (lp, vp) = moved(x_power)?;
            let sign = lp.power(&m).signum();
            let slope = lp.power_dx_with(&m, lp.dq(), 1.0 / lp.xd);
            let d_power = sign * (lp.vary_power(&vp, &m) + end_shift(end_of(x_power), slope));

            // W = Σ |ΔE| between the roots; a root moves without changing E (E' = 0 there).
            let e_start = start.vary_energy(&v0, &m) + start.energy_dx(&m) * dx0;
            let e_end = end.vary_energy(&v1, &m) + end.energy_dx(&m) * dx1;
            let (mut last_e, mut last_de, mut d_work) = (start.energy(&m), e_start, 0.0);
            for &x in roots {
                let (l, v) = moved(x)?;
                let (e, de) = (l.energy(&m), l.vary_energy(&v, &m));
                d_work += (e - last_e).signum() * (de - last_de);
                (last_e, last_de) = (e, de);
            }
            d_work += (end.energy(&m) - last_e).signum() * (e_end - last_de);

            // max |x| / p, a property of the path.
            let (lr, vr) = moved(x_friction)?;
            let ax = lr.x.abs();
            let slope = (lr.x.signum() * lr.p.y - ax * lr.p.dy) / (lr.p.y * lr.p.y);
            let d_friction =
                -ax * vr.dp.y / (lr.p.y * lr.p.y) + end_shift(end_of(x_friction), slope);

            let (mut d_torque, mut d_speed) = (f64::NAN, f64::NAN);
            if let (Some(leg), Some((xt, xs))) = (&leg, x_knee) {
                let (lt, vt) = moved(xt)?;
                let k = lt.knee(leg, &m, &vt);
                d_torque = k.d_torque + end_shift(end_of(xt), k.torque_x);
                let (ls, vs) = moved(xs)?;
                let k = ls.knee(leg, &m, &vs);
                d_speed = k.speed.signum() * (k.d_speed + end_shift(end_of(xs), k.speed_x));
            }
            out.push(GaitDerivative {
                stance_time_s: d_time,
                max_force_n: d_force,
                work_j: d_work,
                peak_power_w: d_power,
                max_friction_ratio: d_friction,
                max_knee_torque_nm: d_torque,
                max_motor_torque_nm: leg.map_or(f64::NAN, |l| d_torque / l.gear),
                max_knee_speed_radps: d_speed,
                ..GaitDerivative::default()
            });
        }
        Ok(out)
    }
}
