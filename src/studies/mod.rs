//! The paper's studies as library calls shared by the CLI, the report and the tests
//! (docs/model.md "Other studies the paper makes"):
//!
//! - [`sweep`]: a family over a grid of attack and velocity angles (COT and max-force maps,
//!   the trade-off index NI);
//! - [`optimize`]: design parameters minimising the max leg force or the COT (grid + Brent
//!   for one parameter, bounded Nelder–Mead for several);
//! - [`design`]: a family's parameters and touch-down minimising one metric under limits on
//!   others (knee torque, step frequency, friction, ...), by SLSQP from a grid;
//! - [`limits`]: the report's robot-limits study (the knee of the paper's gaits, a design
//!   under knee and step-frequency limits, the knee-torque map);
//! - [`scan`]: one design parameter over a grid, with the single/double-hump threshold
//!   located by root finding;
//! - [`family`]: the family handle every study takes (compiled types, SLIP);
//! - [`fit_path`]: design parameters fitted by least squares to a reference COM path (the
//!   SLIP stance);
//! - [`steps`]: many steps and the apex map's multipliers per policy (beyond the paper);
//! - [`robustness`]: the largest unseen step up and down a policy survives, by bisection;
//! - [`viability`]: the Q-map of apex states x actions, its viable set and measure;
//! - [`viability_shard`]: a viability map split across machines, its part file and merge;
//! - [`range`]: the `A:B:STEP` grids and `LO:HI` brackets they take;
//! - `measure.rs` (re-exported here): the allocation-free [`StepMetrics`] every grid point
//!   keeps, the mid-stance `d2F/dt2` the scan and the family handle share, the JSON and CSV
//!   number forms; a leaf of the studies, so that the family handle and the studies it runs
//!   are no import circle (docs/design.md "Layers");
//! - [`paper`]: the paper's studies as the report runs them: the reference touch-down, Table
//!   1, the free sextic over `a` (its min-max-force `a`), the tuned quartic's sweep, the paths
//!   beside SLIP (it names the built-in families; kept out of this file so that the catalog,
//!   which builds family handles from [`family`], and the studies are no import circle);
//! - [`beyond`]: the studies of the report's "Beyond the paper": multipliers, a step down per
//!   policy, an asymmetric stance, a speed transition, with the report's settings.

pub mod beyond;
pub mod design;
pub mod family;
pub mod fit_path;
pub mod limits;
mod measure;
pub mod optimize;
pub mod paper;
pub mod range;
pub mod robustness;
pub mod rough_ground;
pub mod running3d;
pub mod scan;
pub mod space_steps;
pub mod steps;
pub mod sweep;
pub mod transition;
pub mod viability;
pub mod viability_shard;

pub(crate) use measure::num;
pub use measure::{StepMetrics, step_metrics, step_metrics_of};
pub(crate) use pmb_core::numfmt::csv_num;
