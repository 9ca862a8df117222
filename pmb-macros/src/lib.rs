//! Proc-macro shim: one line per macro; the work is in `pmb-codegen` (docs/design.md "Layout").

/// Declares a family of stance paths `y = p(x)` and compiles it, at build time, to a struct
/// implementing `pmb_core::Family`: the path and its x-derivatives, the fit of the unknown
/// coefficients at touch-down, the horizontal dynamics `xdd(x, xd)` and the leg force
/// `F(x, xd)` with their partial derivatives, simplified and with shared subexpressions.
///
/// The expansion names the core crate by absolute paths, `::pmb_core` by default, so a crate
/// using this macro directly depends on `pmb-core`; `pmb::family!` (the facade's
/// `macro_rules!` wrapper) passes `crate = $crate::core;`, so a crate that depends on `pmb`
/// alone needs nothing else.
///
/// ```
/// pmb_macros::family! {
///     /// Doc comments and attributes go on the struct.
///     pub OcticQuartic {
///         path: y = k*x^8 + a*x^4 + b*x^2 + c,
///         unknowns: a, b, c,
///         params: k = 0.0,
///         fit: position, velocity, acceleration,
///     }
/// }
/// use pmb_core::{Family, Model, TouchDown};
/// let model = Model::PAPER;
/// let td = TouchDown::new(17.83f64.to_radians(), 3.0, -0.5, &model).unwrap();
/// let fam = OcticQuartic::fit(&td, &model, &[10.0]).unwrap();
/// assert_eq!(fam.k(), 10.0); // one accessor per unknown and per parameter
/// assert_eq!(OcticQuartic::UNKNOWNS, ["a", "b", "c"]);
/// ```
///
/// # Grammar
///
/// `VISIBILITY NAME { SECTION: ITEMS, ... }`, the sections in any order, each at most once,
/// items separated by commas (a trailing comma is allowed). `path`, `unknowns` and `fit` are
/// required.
///
/// - `crate = PATH;` (optional, first) — the path to the core crate in the expansion
///   (default `::pmb_core`).
/// - `path: y = EXPR` — the stance path. `EXPR` has `+ - * /`, unary minus, number
///   literals, `^` with an integer exponent (tightest, right-associative: `-x^2` is
///   `-(x^2)`; write `sqrt(...)` for a half power), the functions `sqrt
///   sin cos exp ln`, parentheses (at most 64 levels of nesting), and the symbols `x`
///   (horizontal position of the COM from the foot, m), the unknowns and the params.
/// - `unknowns: a, b, ...` — the coefficients fitted at each touch-down; one accessor
///   `fam.a()` each.
/// - `params: k = 0.0, ...` — free design parameters with their default values (a number
///   literal, optionally negative), given to `Family::fit` in this order; one accessor each.
/// - `fit: COND, ...` — exactly one condition per unknown. `position` (the path passes
///   through the touch-down COM `(x0, y0)`), `velocity` (its slope is `vy0 / vx0`),
///   `acceleration` (zero leg force at touch-down), or an equation `EXPR = EXPR` in `x0, y0,
///   vx0, vy0, g`, the params and `y(PT)`, `dy(PT)`, `d2y(PT)`, `d3y(PT)`, `d4y(PT)` (the
///   path and its x-derivatives at a point `PT`, itself an expression), e.g. `dy(0) = 0`.
///   Conditions linear in the unknowns are solved by an elimination sized at compile time;
///   nonlinear ones by damped Newton with the generated Jacobian.
/// - `guess: c = EXPR, R = EXPR` — the Newton start for every unknown, in `x0, y0, vx0,
///   vy0, g` and the params; required when the conditions are nonlinear in the unknowns.
/// - `require: EXPR > EXPR, ...` (or `<`, `>=`, `<=`) — constraints checked on the fitted
///   root; a fit that breaks one is a `FitError`.
/// - `end: mirror` (stance ends at `x = -x0`, the default for a path even in `x`),
///   `end: force_zero` (where the leg force returns to zero) or `end: x = 0.3` (at that `x`,
///   m). A path that is not even in `x` (decided symbolically) must say.
///
/// Every error of a bad declaration is reported at once, as `compile_error!`s spanned at the
/// offending tokens (the cases are in `generated/tests/ui/`).
/// A declaration with errors still expands to its struct and an `impl Family` whose methods
/// are `unreachable!()`, so uses of the type add no errors of their own.
#[proc_macro]
pub fn family(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    pmb_codegen::expand(input.into()).into()
}
