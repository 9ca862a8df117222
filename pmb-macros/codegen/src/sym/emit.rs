//! Lowered instructions -> Rust tokens. An instruction becomes a `let` when it is read more
//! than once (CSE) or when its inline expression would nest too deep; everything else is
//! inlined into its single reader. Parentheses only where precedence needs them, so the
//! output is clean under `unused_parens` and clippy's defaults in the expanding crate.

use super::graph::Graph;
use super::lower::{Ins, lower};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use std::collections::HashMap;

// Rust precedence, loosest first: `a + b` < `a * b` < `-a` < postfix (`a.sqrt()`, paths).
const P_NONE: u8 = 0;
const P_SUM: u8 = 1;
const P_PROD: u8 = 2;
const P_UNARY: u8 = 3;
const P_ATOM: u8 = 4;

/// Inline expressions deeper than this get their own `let` (readable expansions).
const MAX_DEPTH: usize = 6;

#[derive(Clone)]
struct Expr {
    ts: TokenStream,
    prec: u8,
    depth: usize,
}

impl Expr {
    /// The tokens as an operand needing at least precedence `min`.
    fn at(&self, min: u8) -> TokenStream {
        let ts = &self.ts;
        if self.prec >= min {
            ts.clone()
        } else {
            quote!((#ts))
        }
    }
}

/// The std constants clippy's `approx_constant` (deny by default) knows, with its minimum
/// digit counts: a literal close to one of them must not appear in generated code.
pub(super) const KNOWN: [(f64, &str, usize); 19] = [
    (std::f64::consts::E, "E", 4),
    (std::f64::consts::FRAC_1_PI, "FRAC_1_PI", 4),
    (std::f64::consts::FRAC_1_SQRT_2, "FRAC_1_SQRT_2", 5),
    (std::f64::consts::FRAC_2_PI, "FRAC_2_PI", 5),
    (std::f64::consts::FRAC_2_SQRT_PI, "FRAC_2_SQRT_PI", 5),
    (std::f64::consts::FRAC_PI_2, "FRAC_PI_2", 5),
    (std::f64::consts::FRAC_PI_3, "FRAC_PI_3", 5),
    (std::f64::consts::FRAC_PI_4, "FRAC_PI_4", 5),
    (std::f64::consts::FRAC_PI_6, "FRAC_PI_6", 5),
    (std::f64::consts::FRAC_PI_8, "FRAC_PI_8", 5),
    (std::f64::consts::LN_2, "LN_2", 5),
    (std::f64::consts::LN_10, "LN_10", 5),
    (std::f64::consts::LOG2_10, "LOG2_10", 5),
    (std::f64::consts::LOG2_E, "LOG2_E", 5),
    (std::f64::consts::LOG10_2, "LOG10_2", 5),
    (std::f64::consts::LOG10_E, "LOG10_E", 5),
    (std::f64::consts::PI, "PI", 3),
    (std::f64::consts::SQRT_2, "SQRT_2", 5),
    (std::f64::consts::TAU, "TAU", 3),
];

/// clippy's own test (`approx_const.rs`): truncation or rounding of the constant.
fn is_approx_const(constant: f64, value: &str, min_digits: usize) -> bool {
    if value.len() <= min_digits {
        false
    } else if constant.to_string().starts_with(value) {
        true
    } else {
        value == format!("{constant:.*}", value.len() - 2)
    }
}

/// A non-negative finite number as tokens; `typed` when it must carry its type (a method
/// receiver: `2.0.sqrt()` does not compile, `2.0_f64.sqrt()` does).
fn magnitude(a: f64, typed: bool) -> TokenStream {
    // `{:?}` is the shortest round-trip form, with `.0` or an exponent: a float literal.
    let repr = format!("{a:?}");
    if let Some(&(_, name, _)) = KNOWN.iter().find(|k| k.0 == a) {
        let name = Ident::new(name, Span::call_site());
        return quote!(::core::f64::consts::#name);
    }
    if KNOWN.iter().any(|&(c, _, d)| is_approx_const(c, &repr, d)) {
        let bits = Literal::u64_suffixed(a.to_bits());
        return quote!(f64::from_bits(#bits));
    }
    let lit: Literal = if typed { format!("{repr}_f64") } else { repr }
        .parse()
        .expect("a float literal");
    quote!(#lit)
}

/// A constant with its precedence.
fn number(v: f64, typed: bool) -> Expr {
    let (ts, prec) = if v.is_nan() {
        (quote!(f64::NAN), P_ATOM)
    } else if v == f64::INFINITY {
        (quote!(f64::INFINITY), P_ATOM)
    } else if v == f64::NEG_INFINITY {
        (quote!(f64::NEG_INFINITY), P_ATOM)
    } else if v < 0.0 {
        let m = magnitude(-v, typed);
        (quote!(-#m), P_UNARY)
    } else {
        (magnitude(v, typed), P_ATOM)
    };
    Expr { ts, prec, depth: 0 }
}

/// The precedence of caller-given symbol tokens (`x`, `self.coef[0]`, `model.g()`).
fn symbol_prec(ts: &TokenStream) -> u8 {
    match syn::parse2::<syn::Expr>(ts.clone()) {
        Ok(
            syn::Expr::Path(_)
            | syn::Expr::Field(_)
            | syn::Expr::Index(_)
            | syn::Expr::MethodCall(_)
            | syn::Expr::Call(_)
            | syn::Expr::Paren(_)
            | syn::Expr::Lit(_)
            | syn::Expr::Macro(_)
            | syn::Expr::Tuple(_)
            | syn::Expr::Block(_),
        ) => P_ATOM,
        Ok(syn::Expr::Unary(_)) => P_UNARY,
        _ => P_NONE,
    }
}

impl Graph {
    pub(crate) fn emit_impl(
        &self,
        roots: &[super::graph::NodeId],
        symbols: &HashMap<String, TokenStream>,
        prefix: &str,
    ) -> (Vec<TokenStream>, Vec<TokenStream>) {
        let low = lower(self, roots);
        let mut uses = vec![0usize; low.ins.len()];
        let mut is_root = vec![false; low.ins.len()];
        for i in &low.ins {
            for o in i.operands() {
                uses[o] += 1;
            }
        }
        for &r in &low.roots {
            uses[r] += 1;
            is_root[r] = true;
        }
        // A compound of literals only (`2.0 - 0.5 / 0.0`, left by non-finite folding) has
        // the ambiguous type `{float}`: as a method receiver it needs a typed `let`.
        let mut literal_only = vec![false; low.ins.len()];
        let mut typed_receiver = vec![false; low.ins.len()];
        for (i, ins) in low.ins.iter().enumerate() {
            literal_only[i] = match ins {
                Ins::Const(_) => true,
                Ins::Sym(_) | Ins::Func(..) => false,
                _ => ins.operands().all(|o| literal_only[o]),
            };
            if let Ins::Func(_, a) = ins
                && !matches!(low.ins[*a], Ins::Const(_))
                && literal_only[*a]
            {
                typed_receiver[*a] = true;
            }
        }
        let mut lets: Vec<TokenStream> = Vec::new();
        let mut ex: Vec<Expr> = Vec::with_capacity(low.ins.len());
        for (i, ins) in low.ins.iter().enumerate() {
            let bin = |a: usize, b: usize, p: u8, op: TokenStream| {
                let (l, r) = (ex[a].at(p), ex[b].at(p + 1));
                Expr {
                    ts: quote!(#l #op #r),
                    prec: p,
                    depth: 1 + ex[a].depth.max(ex[b].depth),
                }
            };
            let e = match ins {
                Ins::Const(v) => number(v.get(), false),
                Ins::Sym(s) => {
                    let ts = symbols
                        .get(s)
                        .unwrap_or_else(|| panic!("sym::emit: no tokens for the symbol `{s}`"))
                        .clone();
                    let prec = symbol_prec(&ts);
                    Expr { ts, prec, depth: 0 }
                }
                Ins::Add(a, b) => bin(*a, *b, P_SUM, quote!(+)),
                Ins::Sub(a, b) => bin(*a, *b, P_SUM, quote!(-)),
                Ins::Mul(a, b) => bin(*a, *b, P_PROD, quote!(*)),
                Ins::Div(a, b) => bin(*a, *b, P_PROD, quote!(/)),
                Ins::Neg(a) => {
                    // Operand must be postfix-level: no `- -a`, no `-2.0_f64.ln()`.
                    let o = ex[*a].at(P_ATOM);
                    Expr {
                        ts: quote!(-#o),
                        prec: P_UNARY,
                        depth: 1 + ex[*a].depth,
                    }
                }
                Ins::Func(f, a) => {
                    let m = Ident::new(f.name(), Span::call_site());
                    match low.ins[*a] {
                        Ins::Const(v) => {
                            let r = number(v.get(), true).at(P_ATOM);
                            // A method on a literal reads ambiguously after a unary minus.
                            Expr {
                                ts: quote!(#r.#m()),
                                prec: P_UNARY,
                                depth: 1,
                            }
                        }
                        _ => {
                            let r = ex[*a].at(P_ATOM);
                            Expr {
                                ts: quote!(#r.#m()),
                                prec: P_ATOM,
                                depth: 1 + ex[*a].depth,
                            }
                        }
                    }
                }
            };
            let trivial = matches!(ins, Ins::Const(_) | Ins::Sym(_));
            let bind = !trivial
                && (uses[i] >= 2 || typed_receiver[i] || (e.depth > MAX_DEPTH && !is_root[i]));
            if bind {
                let name = Ident::new(&format!("{prefix}{}", lets.len()), Span::call_site());
                let ts = &e.ts;
                lets.push(quote!(let #name: f64 = #ts;));
                ex.push(Expr {
                    ts: quote!(#name),
                    prec: P_ATOM,
                    depth: 0,
                });
            } else {
                ex.push(e);
            }
        }
        let roots = low.roots.iter().map(|&r| ex[r].ts.clone()).collect();
        (lets, roots)
    }
}
