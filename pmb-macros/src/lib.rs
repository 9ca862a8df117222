//! Proc-macro shim: one line per macro; the work is in `pmb-codegen` (docs/design.md "Layout").

/// Declares a family of stance paths; see the README's "Declare a family" and
/// `pmb_codegen::expand`.
///
/// The expansion names the core crate by absolute paths, `::pmb_core` by default, so the
/// crate using this macro directly depends on `pmb-core`. A leading `crate = <path>;` item
/// names another path to it:
///
/// ```text
/// pmb_macros::family! {
///     crate = ::pmb::core;        // optional; the default is `::pmb_core`
///     /// Doc comment.
///     pub TunedQuartic {
///         path: y = a*x^4 + b*x^2 + c,
///         unknowns: a, b, c,
///         fit: position, velocity, acceleration,
///     }
/// }
/// ```
///
/// `pmb::family!` (the facade's `macro_rules!` wrapper) passes `crate = $crate::core;`, so
/// a crate that depends on `pmb` alone needs nothing else. A declaration with errors
/// expands to its struct, an `impl Family` whose methods are `unreachable!()`, and one
/// `compile_error!` per error, so uses of the type add no errors of their own.
#[proc_macro]
pub fn family(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    pmb_codegen::expand(input.into()).into()
}
