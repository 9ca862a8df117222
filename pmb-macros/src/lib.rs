//! Proc-macro shim: one line per macro; the work is in `pmb-codegen` (docs/design.md "Layout").

/// Declares a family of stance paths; see the README and `pmb_codegen::expand`.
#[proc_macro]
pub fn family(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    pmb_codegen::expand(input.into()).into()
}
