//! The buffers every planner reuses, composed in one [`Workspace`]: the time planner's
//! integrator and samples, the spectral planner's buffers, the SLIP, replay and 3D solvers.

use super::options::STANCE_MAX_STEPS;
// The spectral buffers through the folder's name for them: this file does not read the
// spectral planner, which reads this one.
use super::SpectralBuffers;
use super::state::{EndSample, STATE};
use crate::integrate::RungeKutta;
use crate::metrics::Extremum;

/// Reusable buffers for stance, SLIP, verification and metrics: after the first gait, a gait
/// of similar length allocates nothing.
#[derive(Clone, Debug)]
pub struct Workspace {
    pub(crate) stance: RungeKutta<STATE>,
    pub(crate) forward: RungeKutta<4>,
    pub(crate) slip: RungeKutta<SLIP_STATE>,
    pub(crate) extrema: Vec<Extremum>,
    /// One sample per stance step end for the metrics.
    pub(crate) samples: Vec<EndSample>,
    /// The spectral planner's buffers.
    pub(crate) spectral: SpectralBuffers,
    /// The 3D stance and its replay (`crate::space`).
    pub(crate) space: RungeKutta<SPACE_STATE>,
    pub(crate) space_forward: RungeKutta<6>,
}

/// Width of the 3D stance state (`crate::space`'s planner).
pub(crate) const SPACE_STATE: usize = 9;

/// Capacities of a workspace's buffers (a reuse check: unchanged by a gait that needs no more
/// room than an earlier one).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Capacities {
    pub stance: (usize, usize),
    pub forward: (usize, usize),
    pub slip: (usize, usize),
    pub extrema: usize,
    pub samples: usize,
    pub spectral: usize,
}

impl Default for Workspace {
    fn default() -> Self {
        Workspace {
            stance: RungeKutta::new().with_max_steps(STANCE_MAX_STEPS),
            forward: RungeKutta::new().with_max_steps(STANCE_MAX_STEPS),
            slip: RungeKutta::new().with_max_steps(STANCE_MAX_STEPS),
            extrema: Vec::new(),
            samples: Vec::new(),
            spectral: SpectralBuffers::default(),
            space: RungeKutta::new().with_max_steps(STANCE_MAX_STEPS),
            space_forward: RungeKutta::new().with_max_steps(STANCE_MAX_STEPS),
        }
    }
}

impl Workspace {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn capacities(&self) -> Capacities {
        Capacities {
            stance: self.stance.capacity(),
            forward: self.forward.capacity(),
            slip: self.slip.capacity(),
            extrema: self.extrema.capacity(),
            samples: self.samples.capacity(),
            spectral: self.spectral.capacity(),
        }
    }
}

/// Width of the SLIP state `[x, y, vx, vy, W, Ws, Jy, Jx, Ix]` (see `crate::stance::slip`).
pub(crate) const SLIP_STATE: usize = 9;
