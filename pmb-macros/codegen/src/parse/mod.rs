//! Tokens -> declaration (docs/design.md "The data's way through": `parse`, spans kept).
//!
//! [`parse`] reads the header (an optional leading `crate = <path>;`, the attributes, the
//! visibility and the type name) and splits the body into sections (`name: items,`), each
//! item parsed on its own, so one malformed item is reported without hiding the others:
//! item errors go to the shared [`Accumulator`] and the declaration keeps what parsed.
//!
//! - [`ast`]: the declaration types;
//! - [`lexer`]: proc_macro2 trees -> tokens, number literals;
//! - [`items`]: sections and their items;
//! - [`expr`]: the precedence-climbing expression parser.

pub mod ast;
mod expr;
mod items;
mod lexer;
#[cfg(test)]
mod tests;

pub use ast::*;
pub use expr::parse_expr_tokens;
pub(crate) use items::similar;
pub use lexer::{MAX_DEPTH, MAX_EXPONENT, MAX_LITERAL_CHARS};

use crate::errors::Accumulator;
use proc_macro2::{Ident, TokenStream};
use quote::ToTokens;
use syn::ext::IdentExt;
use syn::parse::{ParseStream, Parser};
use syn::{Attribute, Token, Visibility};

/// The core crate the expansion names when the declaration does not say `crate = <path>;`.
pub fn default_krate() -> TokenStream {
    quote::quote!(::pmb_core)
}

/// Parses one declaration. Errors of items go to `acc` and the rest of the declaration is
/// kept; `None` (with the error in `acc`) when not even the header and the braces parse.
pub fn parse(tokens: TokenStream, acc: &mut Accumulator) -> Option<Declaration> {
    let (header, body, body_sp) = acc.handle(head.parse2(tokens))?;
    let sections = items::sections(&lexer::lex(body, 0), acc);
    Some(Declaration {
        header,
        body_sp,
        sections,
    })
}

/// `[crate = <path>;] #[attrs] vis Name { body }`: the header, the body's tokens and the
/// span of its braces.
fn head(input: ParseStream) -> syn::Result<(Header, TokenStream, Sp)> {
    let krate = if input.peek(Token![crate]) && input.peek2(Token![=]) {
        input.parse::<Token![crate]>()?;
        input.parse::<Token![=]>()?;
        let path = input.call(syn::Path::parse_mod_style).map_err(|e| {
            syn::Error::new(
                e.span(),
                "expected the path of the core crate after `crate =`, as in `crate = ::pmb::core;`",
            )
        })?;
        input.parse::<Token![;]>()?;
        path.to_token_stream()
    } else {
        default_krate()
    };
    let attrs = input.call(Attribute::parse_outer)?;
    let vis: Visibility = input.parse()?;
    let lookahead = input.lookahead1();
    if !lookahead.peek(syn::Ident) && input.peek(Ident::peek_any) {
        let kw = input.call(Ident::parse_any)?;
        return Err(syn::Error::new(
            kw.span(),
            format!("`{kw}` is a Rust keyword and cannot name a family; choose another name"),
        ));
    }
    if !lookahead.peek(syn::Ident) {
        return Err(
            input.error("expected the family's type name, as in `pub TunedQuartic { path: ..., }`")
        );
    }
    let name: Ident = input.parse()?;
    let content;
    let brace = syn::braced!(content in input);
    let body: TokenStream = content.parse()?;
    if !input.is_empty() {
        return Err(input.error(
            "expected one family per `family!` invocation; found more tokens after the `{ ... }` body",
        ));
    }
    let body_sp = Sp {
        start: brace.span.open(),
        end: brace.span.close(),
    };
    let header = Header {
        docs: attrs
            .iter()
            .filter(|a| a.path().is_ident("doc"))
            .map(ToTokens::to_token_stream)
            .collect(),
        attrs: attrs.iter().map(ToTokens::to_token_stream).collect(),
        vis: vis.to_token_stream(),
        name,
        krate,
    };
    Ok((header, body, body_sp))
}
