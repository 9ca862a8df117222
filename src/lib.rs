//! pmb: trajectory families compiled from declarations, and the verified gait pipeline.
//! This facade re-exports the core numerics, the `family!` macro and the paper's families,
//! and holds what the `pmb` command and the studies share.

pub mod catalog;
pub mod output;
pub mod paper;
pub mod plot;
pub mod report;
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
