//! The spectral planner's buffers (grown once, reused): the points, the path at them, the
//! solve's columns and what the analysis scans.

use crate::metrics::Extremum;
use crate::model::PathDerivs;

/// Buffers of the spectral planner (grown once, reused).
#[derive(Clone, Debug, Default)]
pub(crate) struct SpectralBuffers {
    /// The points' `x`, m (the last is the interval's end exactly).
    pub(super) x: Vec<f64>,
    /// The path and its derivatives at the points, by columns (the point loops vectorise).
    pub(super) path: PathColumns,
    /// `b`, then `a e^{-B}` at the points.
    pub(super) work: Vec<f64>,
    /// `B`, then `∫ a e^{-B}`.
    pub(super) integral: Vec<f64>,
    pub(super) u: Vec<f64>,
    /// `1 / (p - x p')` and `xd = sqrt(2 u)` at the points (the analysis reads them again).
    pub(super) inv_denom: Vec<f64>,
    pub(super) xd: Vec<f64>,
    /// `1 / xd` (the time integrand; the analysis reads it again).
    pub(super) inv_xd: Vec<f64>,
    pub(super) t: Vec<f64>,
    pub(super) scan: Scan,
    pub(super) extrema: Vec<Extremum>,
}

/// What the analysis reads at the solve's points, filled in one pass (one local state per
/// point): the functions whose roots or maxima it locates.
#[derive(Clone, Debug, Default)]
pub(super) struct Scan {
    /// `dF/dx`, N/m.
    pub(super) dforce: Vec<f64>,
    /// `dP/dx`, W/m.
    pub(super) dpower: Vec<f64>,
    /// `x + p p'` (the sign of the leg's power), m.
    pub(super) lever: Vec<f64>,
    /// The leg length `r`, m.
    pub(super) leg: Vec<f64>,
    /// `|x| / p`.
    pub(super) friction: Vec<f64>,
    /// The quadratures' integrands in x ([`SpectralStance::analyse_with`]).
    pub(super) integrands: [Vec<f64>; 4],
    /// Where the analysis found what it reports (the design derivatives read them there).
    pub(super) located: Located,
}

/// The `x` of the located maxima and the power's sign changes, m.
#[derive(Clone, Debug, Default)]
pub(super) struct Located {
    pub(super) force_x: f64,
    pub(super) power_x: f64,
    pub(super) friction_x: f64,
    /// The roots of `x + p p'` inside the stance, ascending (the work's partition).
    pub(super) lever_roots: Vec<f64>,
}

/// [`PathDerivs`] at many points, one vector per derivative.
#[derive(Clone, Debug, Default)]
pub(super) struct PathColumns {
    pub(super) y: Vec<f64>,
    pub(super) dy: Vec<f64>,
    pub(super) d2y: Vec<f64>,
    pub(super) d3y: Vec<f64>,
    pub(super) d4y: Vec<f64>,
}

impl PathColumns {
    #[inline(always)]
    pub(super) fn get(&self, j: usize) -> PathDerivs {
        PathDerivs {
            y: self.y[j],
            dy: self.dy[j],
            d2y: self.d2y[j],
            d3y: self.d3y[j],
            d4y: self.d4y[j],
        }
    }
}

impl SpectralBuffers {
    pub(super) fn resize(&mut self, n: usize) {
        for v in [
            &mut self.work,
            &mut self.integral,
            &mut self.u,
            &mut self.inv_denom,
            &mut self.xd,
            &mut self.inv_xd,
            &mut self.t,
            &mut self.x,
            &mut self.scan.dforce,
            &mut self.scan.dpower,
            &mut self.scan.lever,
            &mut self.scan.leg,
            &mut self.scan.friction,
        ] {
            v.resize(n, 0.0);
        }
        for v in &mut self.scan.integrands {
            v.resize(n, 0.0);
        }
        let PathColumns {
            y,
            dy,
            d2y,
            d3y,
            d4y,
        } = &mut self.path;
        for v in [y, dy, d2y, d3y, d4y] {
            v.resize(n, 0.0);
        }
    }

    pub(crate) fn capacity(&self) -> usize {
        self.u.capacity() + self.x.capacity() + self.extrema.capacity()
    }
}
