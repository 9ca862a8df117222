//! A stance's time series: its rows and where they are taken, for every planner.

use crate::integrate::DenseOutput;
use crate::metrics::StancePoint;

/// One row of a stance time series.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SeriesRow {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub xd: f64,
    pub yd: f64,
    pub force: f64,
    /// `F x / r`, `F y / r`, N.
    pub fx: f64,
    pub fy: f64,
    pub power: f64,
    /// Lateral COM position and velocity and `F z / r` (a 3D stance; 0 in the plane), m, m/s,
    /// N.
    pub z: f64,
    pub zd: f64,
    pub fz: f64,
}

impl From<StancePoint> for SeriesRow {
    fn from(p: StancePoint) -> Self {
        SeriesRow {
            t: p.t,
            x: p.x,
            y: p.y,
            xd: p.xd,
            yd: p.yd,
            force: p.force,
            fx: p.force_x,
            fy: p.force_y,
            power: p.power,
            ..SeriesRow::default()
        }
    }
}

/// Where the time-series rows are taken.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sampling {
    /// At the start and every accepted integrator step end.
    Steps,
    /// Every `dt` seconds from 0, plus the end of stance.
    Spacing(f64),
}

/// Sample times for a series over a dense output.
pub(crate) fn series_times<const N: usize>(
    dense: &DenseOutput<'_, N>,
    sampling: Sampling,
    mut visit: impl FnMut(f64),
) {
    let (t0, t1) = (dense.t_start(), dense.t_end());
    match sampling {
        Sampling::Steps => {
            visit(t0);
            for s in dense.steps {
                if s.t1() > t0 {
                    visit(s.t1());
                }
            }
        }
        Sampling::Spacing(dt) => spaced_times(t0, t1, dt, visit),
    }
}

/// Every `dt` seconds from `t0` strictly before `t1` (by more than `1e-12 (1 + |t1|)`), then
/// `t1`: the [`Sampling::Spacing`] rows of every planner (a `dt` that is not a positive
/// number gives the two ends).
pub(crate) fn spaced_times(t0: f64, t1: f64, dt: f64, mut visit: impl FnMut(f64)) {
    let dt = if dt.is_finite() && dt > 0.0 {
        dt
    } else {
        t1 - t0
    };
    let n = ((t1 - t0) / dt).floor() as usize;
    for k in 0..=n {
        let t = t0 + k as f64 * dt;
        if t < t1 - 1e-12 * (1.0 + t1.abs()) {
            visit(t);
        }
    }
    visit(t1);
}
