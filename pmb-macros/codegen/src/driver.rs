//! The front end's driver: parse -> check -> plan -> validate into one accumulator, shared by
//! both back ends (`emit`, called by `expand` in `lib.rs`, and `runtime`).

use crate::errors::Accumulator;
use crate::plan::Plan;
use crate::{check, parse, plan, validate};
use proc_macro2::TokenStream;

/// A declaration the front end refused: its header when that much parsed (the fallback
/// expansion still declares the type), and every error, combined in the order found.
#[derive(Debug)]
pub struct Rejected {
    pub header: Option<Box<parse::Header>>,
    pub errors: syn::Error,
}

/// The front end, driven from here and nowhere else: parse -> check -> plan -> validate,
/// each stage reading only the output of the one before, parse and check (and validate)
/// reporting into one [`Accumulator`]. A stage runs only on a clean result of the one
/// before, so every error the user sees is about their own tokens.
pub fn front_end(input: TokenStream) -> Result<Plan, Rejected> {
    let mut acc = Accumulator::new();
    let Some(decl) = parse::parse(input, &mut acc) else {
        return Err(rejected(None, acc));
    };
    let checked = check::check(&decl, &mut acc);
    let checked = match checked {
        Some(c) if acc.is_empty() => c,
        _ => return Err(rejected(Some(decl.header), acc)),
    };
    let header = checked.header.clone();
    let Some(plan) = plan::plan(checked, &mut acc) else {
        return Err(rejected(Some(header), acc));
    };
    validate::validate(&plan, &mut acc);
    if !acc.is_empty() {
        return Err(rejected(Some(plan.decl.header.clone()), acc));
    }
    Ok(plan)
}

fn rejected(header: Option<parse::Header>, acc: Accumulator) -> Rejected {
    let errors = match acc.finish() {
        Err(e) => e,
        // A stage stopped without saying why: a bug here, reported rather than panicking.
        Ok(()) => syn::Error::new(
            proc_macro2::Span::call_site(),
            "internal error in family!: a declaration was refused without an error",
        ),
    };
    Rejected {
        header: header.map(Box::new),
        errors,
    }
}

impl Plan {
    /// Parse, check, plan and validate one declaration: the IR of `family! { <tokens> }`
    /// ([`front_end`] without the header of a refused declaration).
    pub fn from_tokens(tokens: TokenStream) -> syn::Result<Plan> {
        front_end(tokens).map_err(|r| r.errors)
    }
}
