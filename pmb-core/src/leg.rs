//! A robot's leg under a planned stance: two massless segments (thigh, shank) with a knee
//! between them and a point foot, optionally geared to a motor (docs/model.md "A robot's leg
//! and its limits"). From any [`LegStance`] (every [`PlannedStance`], and the 3D stance seen
//! along its leg) it reads the knee angle, torque, speed and power and the motor's torque and
//! speed as functions of the stance (from its points, not a resampled series) and locates their
//! maxima as the stance metrics locate the leg force's. The knee sees only the leg's length,
//! its rate and the force along it, so the same reading holds in the plane and in 3D.

use crate::metrics::StancePoint;
use crate::numfmt::{Fixed4, Num};
use crate::optimize::maximize_bounded;
use crate::stance::{PlannedStance, SeriesRow};

/// A two-segment leg: hip to knee (`thigh_m`), knee to foot (`shank_m`), and the gear ratio
/// between the knee and its motor (`gear`: motor torque `tau / n`, motor speed `n gamma'`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leg {
    /// Hip to knee, m.
    pub thigh_m: f64,
    /// Knee to foot, m.
    pub shank_m: f64,
    /// Motor turns per knee turn `n`: motor torque `tau / n`, motor speed `n gamma'`.
    pub gear: f64,
}

impl Default for Leg {
    fn default() -> Self {
        Leg::DEFAULT
    }
}

impl Leg {
    /// The defaults of `--thigh`, `--shank`, `--gear` (docs/model.md "A robot's leg and its
    /// limits"): equal segments of 0.5 m, whose 1 m reach just exceeds the paper's 0.95 m free
    /// leg so that the knee is bent by 36 deg at touch-down, driven directly (gear 1). A round
    /// reference leg, not a measured robot's.
    pub const DEFAULT: Leg = Leg {
        thigh_m: 0.5,
        shank_m: 0.5,
        gear: 1.0,
    };

    /// A leg of positive, finite segment lengths (m) and gear ratio.
    pub fn new(thigh_m: f64, shank_m: f64, gear: f64) -> Result<Leg, LegError> {
        for (what, value) in [("thigh", thigh_m), ("shank", shank_m), ("gear", gear)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(LegError::Invalid { what, value });
            }
        }
        Ok(Leg {
            thigh_m,
            shank_m,
            gear,
        })
    }

    /// The longest leg, knee straight: `l1 + l2`, m.
    pub fn reach_m(&self) -> f64 {
        self.thigh_m + self.shank_m
    }

    /// The shortest leg, knee folded shut: `|l1 - l2|`, m.
    pub fn fold_m(&self) -> f64 {
        (self.thigh_m - self.shank_m).abs()
    }

    /// The knee angle `gamma` at leg length `r` (`pi` with the knee straight), rad, from
    /// `r^2 = l1^2 + l2^2 - 2 l1 l2 cos(gamma)`; NaN outside `[fold, reach]`.
    pub fn knee_angle(&self, r: f64) -> f64 {
        let (l1, l2) = (self.thigh_m, self.shank_m);
        ((l1 * l1 + l2 * l2 - r * r) / (2.0 * l1 * l2)).acos()
    }

    /// The knee's torque arm `dr/dgamma = l1 l2 sin(gamma) / r`, m, written as
    /// `sqrt((reach^2 - r^2)(r^2 - fold^2)) / (2 r)` so that it stays accurate with the knee
    /// nearly straight.
    pub fn torque_arm_m(&self, r: f64) -> f64 {
        crate::metrics::knee_arm(self.reach_m(), self.fold_m(), r).0
    }

    /// The knee at one point of the stance: torque `F dr/dgamma`, speed `rd / (dr/dgamma)`,
    /// power `tau gamma'` (`= F rd`).
    pub fn knee(&self, p: &StancePoint) -> Knee {
        let arm = self.torque_arm_m(p.r);
        let torque_nm = p.force * arm;
        let speed_radps = p.rd / arm;
        Knee {
            angle_rad: self.knee_angle(p.r),
            torque_nm,
            speed_radps,
            power_w: torque_nm * speed_radps,
        }
    }
}

impl Leg {
    /// The knee at one row of a stance series, planar or 3D: the row seen along its leg, at
    /// the horizontal distance `rho = |(x, z)|` (`rho rhod = x xd + z zd`), so that the leg
    /// length is `|(x, y, z)|` (the planar rows have `z = 0`).
    pub fn knee_at_row(&self, row: &SeriesRow) -> Knee {
        let rho = row.x.hypot(row.z);
        let rhod = if rho > 0.0 {
            (row.x * row.xd + row.z * row.zd) / rho
        } else {
            0.0
        };
        self.knee(&StancePoint::new(
            row.t, rho, row.y, rhod, row.yd, row.force,
        ))
    }
}

/// The knee at one point of a stance. Signs: the torque is positive while the leg pushes
/// (`F > 0`), the speed negative while the knee flexes (the leg shortens).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Knee {
    /// `gamma`, rad (`pi` straight).
    pub angle_rad: f64,
    /// `tau = F dr/dgamma`, N m.
    pub torque_nm: f64,
    /// `gamma'`, rad/s.
    pub speed_radps: f64,
    /// `tau gamma'`, W.
    pub power_w: f64,
}

/// The leg's numbers over one stance: the largest of each and when it occurs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegMetrics {
    /// `max tau`, N m.
    pub max_knee_torque_nm: f64,
    /// When the largest knee torque occurs, s.
    pub max_knee_torque_time_s: f64,
    /// The smallest knee angle over the stance, rad (at the shortest leg: `gamma` grows with
    /// the leg's length).
    pub knee_angle_min_rad: f64,
    /// The largest knee angle, rad (at the longest leg).
    pub knee_angle_max_rad: f64,
    /// `max |gamma'|`, rad/s.
    pub max_knee_speed_radps: f64,
    /// When the fastest knee speed occurs, s.
    pub max_knee_speed_time_s: f64,
    /// `max |tau gamma'|`, W (the leg's peak power: a massless leg passes it on).
    pub peak_knee_power_w: f64,
    /// `max tau / n`, N m.
    pub max_motor_torque_nm: f64,
    /// `max |n gamma'|`, rad/s.
    pub max_motor_speed_radps: f64,
}

/// A leg and what it gives over one stance: its knee's numbers, or why it cannot carry the
/// stance (reported so only where the leg is not a limit, `GaitOptions::leg_required` off).
#[derive(Clone, Debug, PartialEq)]
pub struct LegReport {
    /// The leg asked for.
    pub leg: Leg,
    /// Its knee over the stance, or why it cannot carry it.
    pub knee: Result<LegMetrics, LegError>,
}

/// Why a leg cannot carry a stance.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LegError {
    /// A segment length or gear ratio that is not a positive finite number.
    #[error("invalid leg: {what} = {} (a positive number{})", Num(*value), if *what == "gear" { "" } else { " of m" })]
    Invalid {
        /// `thigh`, `shank` or `gear`.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// The stance needs the leg at or beyond thigh + shank.
    #[error(
        "infeasible for this leg: the stance needs the leg {} m long at t = {} s, and thigh + shank reach only {} m (a straight knee cannot shorten at a finite speed)",
        Num(*length_m),
        Fixed4(*t_s),
        Num(*reach_m)
    )]
    Overextended {
        /// When the leg is longest, s.
        t_s: f64,
        /// The longest leg the stance needs, m.
        length_m: f64,
        /// `thigh + shank`, m.
        reach_m: f64,
    },
    /// The stance needs the leg at or below |thigh - shank|.
    #[error(
        "infeasible for this leg: the stance needs the leg {} m short at t = {} s, and the knee folded shut leaves |thigh - shank| = {} m",
        Num(*length_m),
        Fixed4(*t_s),
        Num(*fold_m)
    )]
    Overfolded {
        /// When the leg is shortest, s.
        t_s: f64,
        /// The shortest leg the stance needs, m.
        length_m: f64,
        /// `|thigh - shank|`, m.
        fold_m: f64,
    },
}

impl LegError {
    /// The failure in the fixed vocabulary of the gait's kinds.
    pub fn kind(&self) -> &'static str {
        match self {
            LegError::Invalid { .. } => "invalid-input",
            LegError::Overextended { .. } => "knee-overextended",
            LegError::Overfolded { .. } => "knee-overfolded",
        }
    }

    /// Stance time at which it happened, s.
    pub fn t_s(&self) -> Option<f64> {
        match *self {
            LegError::Invalid { .. } => None,
            LegError::Overextended { t_s, .. } | LegError::Overfolded { t_s, .. } => Some(t_s),
        }
    }
}

/// How closely the time of a maximum is refined, relative to the stance time: the value is
/// then exact to `f'' (XTOL T)^2`, far below the plan's own accuracy.
const XTOL: f64 = 1e-6;

/// What the leg reads of a stance: the planner's points in time order, its coordinate along
/// the stance and the point at any value of it (each point's leg length `r`, its rate `rd` and
/// the force `F` along the leg are what the knee needs).
pub trait LegStance {
    /// Visits the planner's own points in time order ([`PlannedStance::for_each_node`]).
    fn leg_nodes(&self, visit: &mut dyn FnMut(StancePoint));
    /// The planner's coordinate at a point ([`PlannedStance::coordinate`]).
    fn leg_coordinate(&self, p: &StancePoint) -> f64;
    /// The point at a value of the coordinate ([`PlannedStance::point_at_coordinate`]).
    fn leg_point_at(&self, c: f64) -> StancePoint;
}

impl<S: PlannedStance + ?Sized> LegStance for S {
    fn leg_nodes(&self, visit: &mut dyn FnMut(StancePoint)) {
        self.for_each_node(visit);
    }
    fn leg_coordinate(&self, p: &StancePoint) -> f64 {
        self.coordinate(p)
    }
    fn leg_point_at(&self, c: f64) -> StancePoint {
        self.point_at_coordinate(c)
    }
}

/// The largest `f` over the stance and when: every node that is not below its neighbours
/// (the ends included) is refined between them, in the planner's coordinate, on the stance's
/// own points.
fn max_over<S: LegStance + ?Sized>(
    stance: &S,
    nodes: &Nodes,
    f: impl Fn(&StancePoint) -> f64,
) -> (f64, f64) {
    let (points, coord) = (&nodes.points, &nodes.coord);
    let values: Vec<f64> = points.iter().map(&f).collect();
    let n = values.len();
    let mut best = (points[0].t, values[0]);
    for j in 0..n {
        let (lo, hi) = (j.saturating_sub(1), (j + 1).min(n - 1));
        if values[j] < values[lo] || values[j] < values[hi] {
            continue;
        }
        if values[j] > best.1 {
            best = (points[j].t, values[j]);
        }
        let (a, b) = (coord[lo], coord[hi]);
        if b > a
            && let Ok(m) = maximize_bounded(|c| f(&stance.leg_point_at(c)), a, b, nodes.xtol)
            && m.f > best.1
        {
            best = (stance.leg_point_at(m.x).t, m.f);
        }
    }
    best
}

/// The planner's points in time order, their coordinates and the refinement's tolerance in
/// it: read once per stance, shared by every maximum [`leg_metrics`] locates.
struct Nodes {
    points: Vec<StancePoint>,
    coord: Vec<f64>,
    xtol: f64,
}

impl Nodes {
    fn of<S: LegStance + ?Sized>(stance: &S) -> Nodes {
        let mut points = Vec::new();
        stance.leg_nodes(&mut |p| points.push(p));
        points.sort_by(|a, b| a.t.total_cmp(&b.t));
        let coord: Vec<f64> = points.iter().map(|p| stance.leg_coordinate(p)).collect();
        let xtol = XTOL * (coord[coord.len() - 1] - coord[0]).abs();
        Nodes {
            points,
            coord,
            xtol,
        }
    }
}

/// The leg's numbers over a planned stance, or why the leg cannot carry it (the leg longer than
/// thigh + shank, or shorter than the knee folds).
pub fn leg_metrics<S: LegStance + ?Sized>(stance: &S, leg: &Leg) -> Result<LegMetrics, LegError> {
    let nodes = Nodes::of(stance);
    let (t_long, r_long) = max_over(stance, &nodes, |p| p.r);
    let (t_short, neg_r_short) = max_over(stance, &nodes, |p| -p.r);
    let r_short = -neg_r_short;
    // A straight knee has no torque arm: the leg must stay strictly inside its reach.
    if r_long >= leg.reach_m() * (1.0 - 1e-12) {
        return Err(LegError::Overextended {
            t_s: t_long,
            length_m: r_long,
            reach_m: leg.reach_m(),
        });
    }
    if r_short <= leg.fold_m() * (1.0 + 1e-12) {
        return Err(LegError::Overfolded {
            t_s: t_short,
            length_m: r_short,
            fold_m: leg.fold_m(),
        });
    }
    let (torque_t, torque) = max_over(stance, &nodes, |p| leg.knee(p).torque_nm);
    let (speed_t, speed) = max_over(stance, &nodes, |p| leg.knee(p).speed_radps.abs());
    // The knee's power is the leg's (`tau gamma' = F rd`): its peak is the stance's.
    let (_, power) = max_over(stance, &nodes, |p| leg.knee(p).power_w.abs());
    Ok(LegMetrics {
        max_knee_torque_nm: torque,
        max_knee_torque_time_s: torque_t,
        knee_angle_min_rad: leg.knee_angle(r_short),
        knee_angle_max_rad: leg.knee_angle(r_long),
        max_knee_speed_radps: speed,
        max_knee_speed_time_s: speed_t,
        peak_knee_power_w: power,
        max_motor_torque_nm: torque / leg.gear,
        max_motor_speed_radps: speed * leg.gear,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::{Gait, GaitOptions, Planner, pmb_gait, slip_gait};
    use crate::handwritten::{HandFreeSextic, HandTunedQuartic};
    use crate::stance::{Sampling, Workspace};
    use crate::test_support::{reference, rel};

    /// The knee of two segments placed in the plane, independently of the formulas above: the
    /// foot at the origin, the hip at distance `r`, the knee where the two circles meet; the
    /// torque that balances a force `F` along the foot-hip line is `F` times the knee's
    /// distance from that line.
    fn placed(l1: f64, l2: f64, r: f64) -> (f64, f64) {
        // Along the foot-hip line, the knee sits at a from the foot, h off the line.
        let a = (l2 * l2 - l1 * l1 + r * r) / (2.0 * r);
        let h = (l2 * l2 - a * a).sqrt();
        let (to_hip, to_foot) = ((r - a, -h), (-a, -h));
        let cos = (to_hip.0 * to_foot.0 + to_hip.1 * to_foot.1) / (l1 * l2);
        (cos.acos(), h)
    }

    #[test]
    fn knee_against_placed_segments() {
        for (l1, l2) in [(0.5, 0.5), (0.45, 0.55), (0.6, 0.4)] {
            let leg = Leg::new(l1, l2, 1.0).unwrap();
            for r in [0.25, 0.6, 0.9, 0.95, 0.999] {
                let (gamma, arm) = placed(l1, l2, r);
                assert!((leg.knee_angle(r) - gamma).abs() < 1e-12, "{l1} {l2} {r}");
                assert!((leg.torque_arm_m(r) - arm).abs() < 1e-12, "{l1} {l2} {r}");
            }
        }
        // Equal segments: tau = F sqrt(l^2 - r^2 / 4) (docs/model.md).
        let leg = Leg::DEFAULT;
        let r: f64 = 0.9;
        assert!((leg.torque_arm_m(r) - (0.25 - r * r / 4.0).sqrt()).abs() < 1e-15);
        // The arm is dr/dgamma: a central difference of r(gamma).
        let r_of = |g: f64| (0.5 - 0.5 * g.cos()).sqrt();
        let (g, h) = (leg.knee_angle(r), 1e-6);
        let fd = (r_of(g + h) - r_of(g - h)) / (2.0 * h);
        assert!((fd - leg.torque_arm_m(r)).abs() < 1e-9, "{fd}");
    }

    #[test]
    fn invalid_legs_are_refused() {
        for (t, s, g) in [(0.0, 0.5, 1.0), (0.5, -1.0, 1.0), (0.5, 0.5, f64::NAN)] {
            assert_eq!(Leg::new(t, s, g).unwrap_err().kind(), "invalid-input");
        }
    }

    fn with_leg(leg: Leg, planner: Planner) -> GaitOptions {
        GaitOptions {
            leg: Some(leg),
            planner,
            series: Some(Sampling::Spacing(2e-5)),
            ..GaitOptions::default()
        }
    }

    /// The knee torque, angle and speed of every series row, from the placed segments and a
    /// central difference of the placed angle in time.
    fn from_rows(leg: &Leg, rows: &[SeriesRow]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let r = |row: &SeriesRow| row.x.hypot(row.y);
        let placed_rows: Vec<(f64, f64)> = rows
            .iter()
            .map(|row| placed(leg.thigh_m, leg.shank_m, r(row)))
            .collect();
        let torque = rows
            .iter()
            .zip(&placed_rows)
            .map(|(row, (_, arm))| row.force * arm)
            .collect();
        let angle = placed_rows.iter().map(|(g, _)| *g).collect();
        let speed = (1..rows.len() - 1)
            .map(|j| {
                let (a, b) = (placed_rows[j - 1].0, placed_rows[j + 1].0);
                (b - a) / (rows[j + 1].t - rows[j - 1].t)
            })
            .collect();
        (torque, angle, speed)
    }

    fn max(v: &[f64]) -> f64 {
        v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }

    fn min(v: &[f64]) -> f64 {
        v.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// The located maxima against the series read with the placed segments: never below any
    /// row (to rounding), above the best row by no more than the sampling's curvature error.
    fn check_against_rows(g: &Gait) {
        let report = g.leg.clone().unwrap();
        let (leg, k) = (report.leg, report.knee.unwrap());
        let rows = g.series.as_ref().unwrap();
        let (torque, angle, speed) = from_rows(&leg, rows);
        let t_max = max(&torque);
        assert!(
            k.max_knee_torque_nm >= t_max * (1.0 - 1e-12),
            "{k:?} vs {t_max}"
        );
        assert!(rel(k.max_knee_torque_nm, t_max) < 1e-7, "{k:?} vs {t_max}");
        assert!(rel(k.knee_angle_min_rad, min(&angle)) < 1e-8);
        assert!(rel(k.knee_angle_max_rad, max(&angle)) < 1e-8);
        let s_max = speed.iter().map(|s| s.abs()).fold(0.0, f64::max);
        // A difference over 4e-5 s, and the fastest knee is often at an end (no row beyond).
        assert!(
            rel(k.max_knee_speed_radps, s_max) < 1e-3,
            "{k:?} vs {s_max}"
        );
        assert!(k.max_knee_speed_radps >= s_max * (1.0 - 1e-6));
        // The knee passes on the leg's power: tau gamma' against F rd, two routes.
        assert!(rel(k.peak_knee_power_w, g.peak_power_w) < 1e-9, "{k:?}");
        assert_eq!(k.max_motor_torque_nm, k.max_knee_torque_nm / leg.gear);
        assert_eq!(k.max_motor_speed_radps, k.max_knee_speed_radps * leg.gear);
        // Peak torque is not peak force: the arm grows as the leg shortens (docs/model.md).
        let at_max_force = g.max_force_n * leg.torque_arm_m(r_at(rows, g.max_force_time_s));
        assert!(k.max_knee_torque_nm >= at_max_force * (1.0 - 1e-9));
    }

    fn r_at(rows: &[SeriesRow], t: f64) -> f64 {
        let row = rows
            .iter()
            .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
            .unwrap();
        row.x.hypot(row.y)
    }

    #[test]
    fn knee_over_every_planner_against_the_placed_segments() {
        let (td, model) = reference();
        let mut ws = Workspace::new();
        for leg in [Leg::DEFAULT, Leg::new(0.45, 0.6, 12.0).unwrap()] {
            let spectral = pmb_gait::<HandTunedQuartic>(
                &td,
                &model,
                &[],
                &with_leg(leg, Planner::Spectral),
                &mut ws,
            )
            .unwrap();
            let time = pmb_gait::<HandTunedQuartic>(
                &td,
                &model,
                &[],
                &with_leg(leg, Planner::Time),
                &mut ws,
            )
            .unwrap();
            assert_eq!(
                (spectral.planner, time.planner),
                (Planner::Spectral, Planner::Time)
            );
            check_against_rows(&spectral);
            check_against_rows(&time);
            let knee = |g: &Gait| g.leg.clone().unwrap().knee.unwrap();
            let (a, b) = (knee(&spectral), knee(&time));
            for (x, y) in [
                (a.max_knee_torque_nm, b.max_knee_torque_nm),
                (a.knee_angle_min_rad, b.knee_angle_min_rad),
                (a.knee_angle_max_rad, b.knee_angle_max_rad),
                (a.max_knee_speed_radps, b.max_knee_speed_radps),
                (a.peak_knee_power_w, b.peak_knee_power_w),
            ] {
                assert!(rel(x, y) < 1e-8, "{a:?}\n{b:?}");
            }
            let slip = slip_gait(&td, &model, &with_leg(leg, Planner::Time)).unwrap();
            check_against_rows(&slip);
            // A two-hump force (the free sextic at a = -20): the torque's maximum among several.
            let humps = pmb_gait::<HandFreeSextic>(
                &td,
                &model,
                &[-20.0],
                &with_leg(leg, Planner::Spectral),
                &mut ws,
            )
            .unwrap();
            check_against_rows(&humps);
        }
    }

    #[test]
    fn a_leg_that_cannot_reach_or_fold_is_infeasible() {
        let (td, model) = reference();
        let mut ws = Workspace::new();
        let run = |leg: Leg, ws: &mut Workspace| {
            pmb_gait::<HandTunedQuartic>(&td, &model, &[], &with_leg(leg, Planner::Spectral), ws)
        };
        // Thigh + shank 0.9 m < the 0.95 m leg at touch-down.
        let e = run(Leg::new(0.45, 0.45, 1.0).unwrap(), &mut ws).unwrap_err();
        assert_eq!((e.kind(), e.t_s()), ("knee-overextended", Some(0.0)), "{e}");
        // Exactly straight at touch-down: no torque arm, refused too.
        let e = run(Leg::new(0.475, 0.475, 1.0).unwrap(), &mut ws).unwrap_err();
        assert_eq!(e.kind(), "knee-overextended", "{e}");
        // A fold between the shortest leg of the stance and the free length.
        let free = pmb_gait::<HandTunedQuartic>(
            &td,
            &model,
            &[],
            &with_leg(Leg::DEFAULT, Planner::Spectral),
            &mut ws,
        )
        .unwrap();
        let shortest = free
            .series
            .unwrap()
            .iter()
            .map(|row| row.x.hypot(row.y))
            .fold(f64::INFINITY, f64::min);
        let fold = 0.5 * (shortest + model.leg_length);
        let e = run(Leg::new(fold + 0.2, 0.2, 1.0).unwrap(), &mut ws).unwrap_err();
        assert_eq!(e.kind(), "knee-overfolded", "{e}");
        let fine = Leg::new(shortest - 0.01 + 0.2, 0.2, 1.0).unwrap();
        assert!(run(fine, &mut ws).is_ok());
    }
}
