//! pmb-codegen: the `family!` macro's work on proc_macro2 tokens (design.md "Layout").

pub mod sym;

use proc_macro2::TokenStream;

/// Expands one `family!` declaration (stub until the parser and emitter land).
pub fn expand(input: TokenStream) -> TokenStream {
    let _ = input;
    quote::quote! { compile_error!("family! is not implemented yet"); }
}
