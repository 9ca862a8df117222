#![warn(missing_docs)]
//! pmb: trajectory families compiled from declarations, and the verified gait pipeline.
//! This facade re-exports the core numerics, the `family!` macro and the paper's families,
//! and holds what the `pmb` command and the studies share.
//!
//! # Quick start
//!
//! Declare a family, fit it at a touch-down, run one gait and read its metrics, then sweep
//! the attack angle. A crate using [`family!`] needs only `pmb` as a dependency; the sections
//! of a declaration are documented on [`family!`]. To give your families the whole `pmb`
//! command, see [`cli::main_with`].
//!
//! ```
//! use pmb::prelude::*;
//!
//! pmb::family! {
//!     /// `y = k x^6 + a x^4 + b x^2 + c`: `k` free (1/m^5), `a, b, c` fitted at touch-down
//!     /// so that the leg force starts at zero.
//!     pub SexticQuartic {
//!         path: y = k*x^6 + a*x^4 + b*x^2 + c,
//!         unknowns: a, b, c,
//!         params: k = 0.0,
//!         fit: position, velocity, acceleration,
//!     }
//! }
//!
//! fn main() -> Result<(), Box<dyn std::error::Error>> {
//!     let model = Model::PAPER; // 61.9 kg, leg 0.95 m, 16000 N/m, g 9.807 m/s^2
//!     // Touch-down: attack angle 17.83 deg, vx0 = 3 m/s, vy0 = -0.5 m/s.
//!     let td = TouchDown::new(17.83f64.to_radians(), 3.0, -0.5, &model)?;
//!
//!     // Fit: a, b, c from the boundary conditions, for k = -5 1/m^5.
//!     let fam = SexticQuartic::fit(&td, &model, &[-5.0])?;
//!     println!("k = {}, fitted a = {:.4}, b = {:.4}, c = {:.4}", fam.k(), fam.a(), fam.b(), fam.c());
//!
//!     // One gait: stance (planned in x), metrics, forward-dynamics verification, flight.
//!     let opts = GaitOptions::default(); // rtol 1e-10, spectral planner, verified
//!     let mut ws = Workspace::new(); // reused buffers: no allocation on later gaits
//!     let g = run(&fam, &td, &model, &opts, &mut ws)?;
//!     println!(
//!         "max force {:.1} N, stance {:.4} s, step {:.4} m, COT {:.4}, {}",
//!         g.max_force_n, g.stance_time_s, g.step_length_m, g.cot, g.profile
//!     );
//!     assert!(g.start_force_n.abs() < 1e-6); // `acceleration`: zero force at touch-down
//!     assert!(g.verification_error_m.is_some_and(|e| e < 1e-6));
//!
//!     // Fit and run in one call.
//!     let same = pmb_gait::<SexticQuartic>(&td, &model, &[-5.0], &opts, &mut ws)?;
//!     assert_eq!(same.max_force_n, g.max_force_n);
//!
//!     // Your family through the parallel sweep (what `pmb sweep` runs): a 4 x 3 grid. A
//!     // `FamilyRef` is the handle every study takes; an infeasible cell keeps its `kind`.
//!     let mine = FamilyRef::compiled::<SexticQuartic>("sextic-quartic", "k x^6 + a x^4 + b x^2 + c");
//!     let spec = SweepSpec {
//!         params: vec![-5.0],
//!         theta0_deg: Grid::new(15.0, 18.0, 1.0)?,
//!         beta0_deg: Grid::new(8.0, 10.0, 1.0)?,
//!         ..SweepSpec::paper(mine, 1e-8)
//!     };
//!     let result = run_sweep(&spec, &|| {})?;
//!     for (k, cell) in result.cells.iter().enumerate() {
//!         if let Err(f) = cell {
//!             println!("cell {k}: {}", f.kind);
//!         }
//!     }
//!     assert!(result.cells.iter().any(|c| c.is_ok()));
//!
//!     // A built-in family by name.
//!     let spec = SweepSpec {
//!         theta0_deg: Grid::new(15.0, 18.0, 1.0)?,
//!         beta0_deg: Grid::new(8.0, 10.0, 1.0)?,
//!         ..SweepSpec::paper(FamilyName::TunedQuartic, 1e-8)
//!     };
//!     let result = run_sweep(&spec, &|| {})?;
//!     let summary = result.summary();
//!     if let Some(o) = summary.min_cot {
//!         println!("min COT {:.4} at theta0 {} deg, beta0 {} deg", o.cot, o.theta0_deg, o.beta0_deg);
//!     }
//!     assert_eq!(result.cells.len(), 12);
//!     Ok(())
//! }
//! ```
//!
//! The same declaration as a runnable program: `examples/custom_family.rs`; the science behind
//! every number: docs/model.md.

pub mod catalog;
#[cfg(feature = "cli")]
pub mod cli;
pub mod output;
pub mod paper;
// The figures are being reworked (issue 14 item 2): their docs come with that work.
#[allow(missing_docs)]
#[cfg(feature = "plot")]
pub mod plot;
pub mod prelude;
#[cfg(feature = "report")]
pub mod report;
pub mod runtime;
pub mod studies;

pub use pmb_core as core;
pub use pmb_core::*;
pub use pmb_generated as families;

/// What the exported macros expand to; not part of the API.
#[doc(hidden)]
pub mod __private {
    pub use pmb_macros::family;
}

/// Declares a family of stance paths (the README's "Declare a family", `pmb_macros::family!`)
/// whose expansion names this crate, `$crate::core`, rather than `::pmb_core`: a crate that
/// depends on `pmb` alone can use it.
///
/// ```
/// pmb::family! {
///     /// Leg force starts at zero.
///     pub TunedQuartic {
///         path: y = a*x^4 + b*x^2 + c,
///         unknowns: a, b, c,
///         fit: position, velocity, acceleration,
///     }
/// }
/// use pmb::Family;
/// assert_eq!(TunedQuartic::UNKNOWNS, ["a", "b", "c"]);
/// ```
///
/// A leading `crate = <path>;` is passed on as written and overrides the default.
#[macro_export]
macro_rules! family {
    (crate = $($declaration:tt)*) => {
        $crate::__private::family! { crate = $($declaration)* }
    };
    ($($declaration:tt)*) => {
        $crate::__private::family! { crate = $crate::core; $($declaration)* }
    };
}
