//! The stance planners and what they share (docs/design.md "stance/"): the time planner
//! (`time.rs`, the horizontal dynamics integrated in t with the stance events, docs/model.md
//! "Planning a PMB stance along a path"), the spectral planner in x (`spectral.rs`), the SLIP
//! planner (`slip.rs`, with its periodic attack angle), what a gait reads off any planner
//! (`planned.rs`), and the leaves they read: the time planner's state (`state.rs`), the error
//! vocabulary (`error.rs`), the options, thresholds and input checks (`options.rs`), the
//! series (`series.rs`) and the buffers (`workspace.rs`).

mod analysis;
mod error;
mod options;
mod planned;
mod series;
pub mod slip;
pub mod spectral;
mod state;
mod time;
mod workspace;

pub use crate::metrics::{StancePoint, energy};
pub use error::StanceError;
pub(crate) use error::{integrate_error_time, integrate_kind, integration_failed};
pub use options::{
    DOP853_MAX_RTOL, FORCE_NEGATIVE_PER_RTOL, FORCE_NEGATIVE_THRESHOLD, OVER_LENGTH_TOLERANCE,
    STANCE_MAX_STEPS, StanceOptions, force_negative_threshold, force_threshold_at, stance_method,
};
pub(crate) use options::{check_inputs, solve_to_end};
pub use planned::{Fallback, PlannedStance};
pub use series::{Sampling, SeriesRow};
pub(crate) use series::{series_times, spaced_times};
pub(crate) use spectral::buffers::SpectralBuffers;
pub use state::{STATE, State};
pub use time::{Stance, plan_stance};
pub use workspace::{Capacities, Workspace};
pub(crate) use workspace::{SLIP_STATE, SPACE_STATE};
