//! The Rust tokens of a planned family (docs/design.md "The data's way through": `emit`).
//!
//! A struct `Name { coef: [f64; N], params: [f64; P] }` with accessors, and an
//! `impl <crate>::Family` whose methods are straight-line code from `Graph::emit`, one
//! call per method so all outputs of a method share their subexpressions. Local names are
//! prefixed `__pmb_`; every path into the core starts with the declaration's crate path
//! (`::pmb_core` unless `crate = <path>;` says otherwise, `$crate::core` through `pmb::family!`).

use crate::parse::{Cmp, Header};
use crate::plan::{ClosedForm, DesignPartials, End, Plan};
use crate::sym::NodeId;
use proc_macro2::{Literal, Span, TokenStream};
use quote::{format_ident, quote, quote_spanned};
use std::collections::HashMap;

fn lit_usize(n: usize) -> Literal {
    Literal::usize_unsuffixed(n)
}

/// An `f64` literal expression (a leading `-` as its own token).
fn lit_f64(v: f64) -> TokenStream {
    let l = Literal::f64_unsuffixed(v.abs());
    if v.is_sign_negative() {
        quote!(-#l)
    } else {
        quote!(#l)
    }
}

/// Which tokens read each symbol inside one generated method.
struct Symbols {
    map: HashMap<String, TokenStream>,
}

impl Symbols {
    fn new(
        plan: &Plan,
        coef: impl Fn(Literal) -> TokenStream,
        param: impl Fn(Literal) -> TokenStream,
    ) -> Self {
        let mut map = HashMap::new();
        for (i, u) in plan.unknowns.iter().enumerate() {
            map.insert(u.clone(), coef(lit_usize(i)));
        }
        for (j, p) in plan.params.iter().enumerate() {
            map.insert(p.clone(), param(lit_usize(j)));
        }
        Symbols { map }
    }

    fn with(mut self, name: &str, tokens: TokenStream) -> Self {
        self.map.insert(name.to_string(), tokens);
        self
    }

    /// `x`, `xd`, `m`, `g` as the dynamics methods read them.
    fn dynamics(self) -> Self {
        self.with("x", quote!(x))
            .with("xd", quote!(xd))
            .with("m", quote!(model.mass))
            .with("g", quote!(model.gravity))
    }

    /// The touch-down quantities and gravity as `fit`, `residuals`... read them.
    fn touchdown(self) -> Self {
        self.with("x0", quote!(td.x0))
            .with("y0", quote!(td.y0))
            .with("vx0", quote!(td.vx0))
            .with("vy0", quote!(td.vy0))
            .with("g", quote!(model.gravity))
    }

    fn emit(
        &self,
        plan: &Plan,
        roots: &[NodeId],
        prefix: &str,
    ) -> (Vec<TokenStream>, Vec<TokenStream>) {
        plan.graph.emit(roots, &self.map, prefix)
    }
}

/// What a declaration with errors still expands to, next to its `compile_error!`s
/// (thiserror's fallback): the struct, and an `impl Family` whose constants are
/// placeholders and whose methods are `unreachable!()`, so every later use of the type
/// (passed to a generic `F: Family`, its `NAME` read, `fit` called) still type-checks and
/// the only errors the user sees are the declaration's own. Never run: the crate does not
/// compile.
pub fn fallback(header: &Header) -> TokenStream {
    let (docs, vis, name, krate) = (&header.docs, &header.vis, &header.name, &header.krate);
    let name_str = name.to_string();
    let why = format!("`{name}` has errors in its `family!` declaration");
    let body = quote!(::core::unreachable!(#why));
    quote! {
        #(#docs)*
        #[derive(Clone, Copy, Debug, PartialEq)]
        #vis struct #name;

        #[allow(unused_variables, clippy::all)]
        impl #krate::Family for #name {
            const NAME: &'static str = #name_str;
            const PATH: &'static str = "";
            const UNKNOWNS: &'static [&'static str] = &[];
            const PARAMS: &'static [&'static str] = &[];
            const PARAM_DEFAULTS: &'static [f64] = &[];
            const EVEN: bool = false;
            const END: #krate::StanceEnd = #krate::StanceEnd::ForceZero;
            const FIT_KIND: #krate::FitKind = #krate::FitKind::Linear;

            fn fit(
                td: &#krate::TouchDown,
                model: &#krate::Model,
                params: &[f64],
            ) -> ::core::result::Result<Self, #krate::FitError> {
                #body
            }
            fn coefficients(&self) -> &[f64] {
                #body
            }
            fn params(&self) -> &[f64] {
                #body
            }
            fn path(&self, x: f64) -> #krate::PathDerivs {
                #body
            }
            fn dynamics(&self, x: f64, xd: f64, model: &#krate::Model) -> #krate::Dynamics {
                #body
            }
            fn dynamics_partials(
                &self,
                x: f64,
                xd: f64,
                model: &#krate::Model,
            ) -> #krate::DynamicsPartials {
                #body
            }
            fn coef_partials(
                &self,
                x: f64,
                xd: f64,
                model: &#krate::Model,
                d_xdd: &mut [f64],
                d_force: &mut [f64],
            ) {
                #body
            }
            fn residuals(&self, td: &#krate::TouchDown, model: &#krate::Model, out: &mut [f64]) {
                #body
            }
            fn coef_sensitivity(
                &self,
                td: &#krate::TouchDown,
                model: &#krate::Model,
                out: &mut [f64],
            ) -> ::core::result::Result<(), #krate::FitError> {
                #body
            }
        }
    }
}

/// The most tokens an expansion may have (counting each group's delimiters as one): sixteen
/// times the largest family in the workspace (3185 tokens), and more than a plan within
/// [`crate::plan::GRAPH_LIMIT`] has been seen to emit (about 1.2 tokens per unit of graph
/// size): a backstop, so no accepted declaration hands rustc more than some 300 kB of code.
pub const EMIT_LIMIT: usize = 50_000;

/// The number of tokens in `ts`, a group counting one plus its contents.
pub fn token_count(ts: &TokenStream) -> usize {
    ts.clone()
        .into_iter()
        .map(|t| match t {
            proc_macro2::TokenTree::Group(g) => 1 + token_count(&g.stream()),
            _ => 1,
        })
        .sum()
}

/// The whole expansion of a checked and planned family, or an error at the path when it
/// has more than [`EMIT_LIMIT`] tokens.
pub fn emit(plan: &Plan) -> syn::Result<TokenStream> {
    emit_within(plan, EMIT_LIMIT)
}

/// [`emit`] with the limit as a parameter (tests).
pub fn emit_within(plan: &Plan, limit: usize) -> syn::Result<TokenStream> {
    // Without the design partials when they alone would pass the limit: the family
    // compiles, and a design differences its gradients.
    let mut out = emit_unbounded(plan, true);
    if token_count(&out) > limit && plan.design.is_some() {
        out = emit_unbounded(plan, false);
    }
    let n = token_count(&out);
    if n > limit {
        return Err(plan.decl.path.sp.error(format!(
            "this path is too large to compile: the generated code would have {n} tokens, more than the limit of {limit}; write the path with fewer factors or less nesting"
        )));
    }
    Ok(out)
}

fn emit_unbounded(plan: &Plan, with_design: bool) -> TokenStream {
    let krate = &plan.decl.header.krate;
    let d = &plan.decl;
    let name = &d.header.name;
    let vis = &d.header.vis;
    let n = lit_usize(plan.unknowns.len());
    let np = lit_usize(plan.params.len());
    let mut attrs: Vec<TokenStream> = d.header.attrs.clone();
    if !d.header.has_doc() {
        let doc = format!(
            " Stance-path family `y = {}` (declared with `family!`).",
            plan.path_text
        );
        attrs.push(quote!(#[doc = #doc]));
    }

    let accessors = d
        .unknowns
        .iter()
        .enumerate()
        .map(|(i, u)| {
            let i = lit_usize(i);
            let doc = format!(" The fitted coefficient `{u}` of `y = {}`.", plan.path_text);
            let allow = snake_allow(&u.to_string(), u.span());
            quote_spanned! {u.span()=>
                #[doc = #doc]
                #allow
                #[must_use]
                #vis fn #u(&self) -> f64 {
                    self.coef[#i]
                }
            }
        })
        .chain(d.params.iter().enumerate().map(|(j, p)| {
            let j = lit_usize(j);
            let id = &p.name;
            let doc = format!(" The design parameter `{id}` (default {}).", p.value);
            let allow = snake_allow(&id.to_string(), id.span());
            quote_spanned! {id.span()=>
                #[doc = #doc]
                #allow
                #[must_use]
                #vis fn #id(&self) -> f64 {
                    self.params[#j]
                }
            }
        }));

    let consts = consts(plan);
    let fit = fit(plan);
    let methods = methods(plan, with_design);

    // A fitted end (`end: x = <expression>`) is a third field, set by the fit.
    let fitted_end = matches!(plan.end, End::AtExpr(_));
    let (end_field, from_parts) = if fitted_end {
        (
            quote!(end_x: f64,),
            quote! {
                /// The family with these coefficient and parameter values and this end of
                /// stance (m), without fitting.
                #[must_use]
                #vis const fn from_parts(coef: [f64; #n], params: [f64; #np], end_x: f64) -> Self {
                    Self { coef, params, end_x }
                }

                /// Where the stance ends, m: the declared `end: x = ..` at the fit's touch-down.
                #[must_use]
                #vis fn end_x(&self) -> f64 {
                    self.end_x
                }
            },
        )
    } else {
        (
            TokenStream::new(),
            quote! {
                /// The family with these coefficient and parameter values, without fitting.
                #[must_use]
                #vis const fn from_parts(coef: [f64; #n], params: [f64; #np]) -> Self {
                    Self { coef, params }
                }
            },
        )
    };

    quote! {
        #(#attrs)*
        #[derive(Clone, Copy, Debug, PartialEq)]
        #vis struct #name {
            coef: [f64; #n],
            params: [f64; #np],
            #end_field
        }

        #[allow(dead_code)]
        impl #name {
            #from_parts

            #(#accessors)*
        }

        #[allow(
            unused_variables,
            clippy::too_many_lines,
            clippy::unreadable_literal,
            clippy::excessive_precision
        )]
        impl #krate::Family for #name {
            #consts
            #fit
            #methods
        }
    }
}

fn snake_allow(name: &str, span: Span) -> TokenStream {
    if name.chars().any(char::is_uppercase) {
        quote_spanned!(span=> #[allow(non_snake_case)])
    } else {
        TokenStream::new()
    }
}

fn consts(plan: &Plan) -> TokenStream {
    let krate = &plan.decl.header.krate;
    let name = plan.name.as_str();
    let path = plan.path_text.as_str();
    let unknowns = &plan.unknowns;
    let params = &plan.params;
    let defaults = plan.param_defaults.iter().map(|&v| lit_f64(v));
    let even = plan.even;
    let end = match plan.end {
        End::Mirror(_) => quote!(#krate::StanceEnd::MirrorPoint),
        End::ForceZero => quote!(#krate::StanceEnd::ForceZero),
        End::AtX(v) => {
            let v = lit_f64(v);
            quote!(#krate::StanceEnd::AtX(#v))
        }
        End::AtExpr(_) => quote!(#krate::StanceEnd::AtFittedX),
    };
    let kind = if plan.linear {
        quote!(#krate::FitKind::Linear)
    } else if plan.closed_form.is_some() {
        quote!(#krate::FitKind::ClosedForm)
    } else {
        quote!(#krate::FitKind::Newton)
    };
    quote! {
        const NAME: &'static str = #name;
        const PATH: &'static str = #path;
        const UNKNOWNS: &'static [&'static str] = &[#(#unknowns),*];
        const PARAMS: &'static [&'static str] = &[#(#params),*];
        const PARAM_DEFAULTS: &'static [f64] = &[#(#defaults),*];
        const EVEN: bool = #even;
        const END: #krate::StanceEnd = #end;
        const FIT_KIND: #krate::FitKind = #kind;
    }
}

/// Whether an emitted expression is a single operand already (a name, a literal, a field
/// or index, a method call): usable as is, no `let` copy needed.
fn is_atom(e: &TokenStream) -> bool {
    matches!(
        syn::parse2::<syn::Expr>(e.clone()),
        Ok(syn::Expr::Path(_)
            | syn::Expr::Lit(_)
            | syn::Expr::Field(_)
            | syn::Expr::Index(_)
            | syn::Expr::MethodCall(_))
    )
}

/// An expression as an operand: itself when atomic, else bound to a `let` named `name`.
fn operand(e: TokenStream, name: &str) -> (TokenStream, TokenStream) {
    if is_atom(&e) {
        (TokenStream::new(), e)
    } else {
        let id = format_ident!("{}", name);
        (quote!(let #id: f64 = #e;), quote!(#id))
    }
}

/// Binds each compound expression to a `let` (array literals then hold plain names: clippy's
/// `possible_missing_comma` misreads binary expressions whose spans are all the macro's);
/// atoms (names, literals) are used as they are, without a copy.
fn bind(exprs: &[TokenStream], prefix: &str) -> (TokenStream, Vec<TokenStream>) {
    let (lets, names): (Vec<TokenStream>, Vec<TokenStream>) = exprs
        .iter()
        .enumerate()
        .map(|(k, e)| operand(e.clone(), &format!("{prefix}{k}")))
        .unzip();
    (quote! { #(#lets)* }, names)
}

/// The nodes of a row-major matrix, flattened.
fn flat(rows: &[Vec<NodeId>]) -> Vec<NodeId> {
    rows.iter().flatten().copied().collect()
}

fn fit(plan: &Plan) -> TokenStream {
    let krate = &plan.decl.header.krate;
    let nu = plan.unknowns.len();
    let n = lit_usize(nu);
    let np = lit_usize(plan.params.len());
    let params_syms = |j: Literal| quote!(params[#j]);
    let solve = if plan.linear {
        let syms = Symbols::new(plan, |_| quote!(0.0), params_syms).touchdown();
        let mut roots = flat(&plan.jacobian);
        roots.extend(&plan.lin_b);
        let (lets, exprs) = syms.emit(plan, &roots, "__pmb_t");
        let (a, b) = exprs.split_at(nu * nu);
        let (alets, a) = bind(a, "__pmb_a");
        let (blets, b) = bind(b, "__pmb_b");
        quote! {
            #(#lets)*
            #alets
            #blets
            let __pmb_a = #krate::nalgebra::SMatrix::<f64, #n, #n>::from_row_slice(&[#(#a),*]);
            let __pmb_b = #krate::nalgebra::SVector::<f64, #n>::from_column_slice(&[#(#b),*]);
            let __pmb_z = #krate::model::fit::linear_solve::<#n>(Self::NAME, __pmb_a, __pmb_b)?;
        }
    } else {
        let guess = plan
            .guess
            .as_ref()
            .expect("a nonlinear family passed the checks with a guess");
        let gsyms = Symbols::new(plan, |_| quote!(0.0), params_syms).touchdown();
        let (glets, gexprs) = gsyms.emit(plan, guess, "__pmb_g");
        let (gbind, gexprs) = bind(&gexprs, "__pmb_guess");
        let syms = Symbols::new(plan, |i| quote!(__pmb_z[#i]), params_syms).touchdown();
        let mut roots = plan.residuals.clone();
        roots.extend(flat(&plan.jacobian));
        let (lets, exprs) = syms.emit(plan, &roots, "__pmb_t");
        let (r, j) = exprs.split_at(nu);
        let (rlets, r) = bind(r, "__pmb_r");
        let accept = accept_root(plan);
        let (jlets, j) = bind(j, "__pmb_j");
        let newton = quote! {
            let __pmb_z = #krate::model::fit::damped_newton::<#n>(
                Self::NAME,
                |__pmb_z: &#krate::nalgebra::SVector<f64, #n>| {
                    #(#lets)*
                    #rlets
                    #jlets
                    let __pmb_r = #krate::nalgebra::SVector::<f64, #n>::from_column_slice(&[#(#r),*]);
                    let __pmb_j = #krate::nalgebra::SMatrix::<f64, #n, #n>::from_row_slice(&[#(#j),*]);
                    if __pmb_r.iter().chain(__pmb_j.iter()).all(|__pmb_v| __pmb_v.is_finite()) {
                        ::core::option::Option::Some((__pmb_r, __pmb_j))
                    } else {
                        ::core::option::Option::None
                    }
                },
                __pmb_guess,
            )?;
            #accept
        };
        if let Some(cf) = &plan.closed_form {
            closed_form_solve(plan, cf, newton)
        } else {
            quote! {
                #(#glets)*
                #gbind
                let __pmb_guess = #krate::nalgebra::SVector::<f64, #n>::from_column_slice(&[#(#gexprs),*]);
                #newton
            }
        }
    };
    let coef_idx = (0..nu).map(lit_usize);
    let param_idx = (0..plan.params.len()).map(lit_usize);
    let constraints = if plan.require.is_empty() {
        TokenStream::new()
    } else {
        let syms = Symbols::new(
            plan,
            |i| quote!(__pmb_coef[#i]),
            |j| quote!(__pmb_params[#j]),
        )
        .touchdown();
        let roots: Vec<NodeId> = plan.require.iter().flat_map(|c| [c.lhs, c.rhs]).collect();
        let (lets, exprs) = syms.emit(plan, &roots, "__pmb_c");
        let checks = plan.require.iter().enumerate().map(|(k, c)| {
            let (l, r) = (&exprs[2 * k], &exprs[2 * k + 1]);
            let lname = format_ident!("__pmb_lhs{}", k);
            let rname = format_ident!("__pmb_rhs{}", k);
            let ord = match c.cmp {
                Cmp::Gt => quote!(::core::cmp::Ordering::Greater),
                Cmp::Ge => quote!(::core::cmp::Ordering::Greater | ::core::cmp::Ordering::Equal),
                Cmp::Lt => quote!(::core::cmp::Ordering::Less),
                Cmp::Le => quote!(::core::cmp::Ordering::Less | ::core::cmp::Ordering::Equal),
            };
            let text = c.text.as_str();
            quote! {
                let #lname: f64 = #l;
                let #rname: f64 = #r;
                if !matches!(#lname.partial_cmp(&#rname), ::core::option::Option::Some(#ord)) {
                    return ::core::result::Result::Err(#krate::FitError::Constraint {
                        family: Self::NAME,
                        constraint: #text,
                    });
                }
            }
        });
        quote! {
            #(#lets)*
            #(#checks)*
        }
    };
    // `end: x = <expression>`: evaluated at this touch-down with these parameters.
    let (end_let, end_chain, end_field) = match plan.end {
        End::AtExpr(e) => {
            let syms =
                Symbols::new(plan, |_| quote!(0.0), |j| quote!(__pmb_params[#j])).touchdown();
            let (lets, exprs) = syms.emit(plan, &[e], "__pmb_e");
            let x = &exprs[0];
            (
                quote! {
                    #(#lets)*
                    let __pmb_end_x: f64 = #x;
                },
                quote!(.chain(::core::iter::once(&__pmb_end_x))),
                quote!(end_x: __pmb_end_x,),
            )
        }
        _ => (TokenStream::new(), TokenStream::new(), TokenStream::new()),
    };
    // A stance runs forward from x0: an end at or behind it is never reached (docs/model.md
    // "Asymmetric stance"); the run-time fit checks the same.
    let end_check = match plan.end {
        End::AtExpr(_) => quote! {
            #krate::model::fit::check_end_ahead(Self::NAME, __pmb_end_x, td.x0)?;
        },
        End::AtX(x) => {
            let x = lit_f64(x);
            quote! {
                #krate::model::fit::check_end_ahead(Self::NAME, #x, td.x0)?;
            }
        }
        End::Mirror(_) | End::ForceZero => TokenStream::new(),
    };
    quote! {
        fn fit(
            td: &#krate::TouchDown,
            model: &#krate::Model,
            params: &[f64],
        ) -> ::core::result::Result<Self, #krate::FitError> {
            #krate::model::fit::check_params(Self::NAME, Self::PARAMS, params)?;
            #solve
            let __pmb_coef: [f64; #n] = [#(__pmb_z[#coef_idx]),*];
            let __pmb_params: [f64; #np] = [#(params[#param_idx]),*];
            #constraints
            #end_let
            if !__pmb_coef.iter()#end_chain.all(|__pmb_v| __pmb_v.is_finite()) {
                return ::core::result::Result::Err(#krate::FitError::NonFinite {
                    family: Self::NAME,
                });
            }
            #end_check
            ::core::result::Result::Ok(Self {
                coef: __pmb_coef,
                params: __pmb_params,
                #end_field
            })
        }
    }
}

/// The solve of a closed-form family (docs/model.md "Boundary conditions that fit a path's
/// coefficients at touch-down"): the guess and every candidate in one straight-line block
/// (a candidate whose square roots were undone where that is invalid is NaN), the first
/// candidate nearest the guess whose conditions hold as [`accept_root`] judges a Newton root
/// and whose `require:` constraints hold; `newton` (damped Newton from `__pmb_guess`, then
/// [`accept_root`]) when none does.
fn closed_form_solve(plan: &Plan, cf: &ClosedForm, newton: TokenStream) -> TokenStream {
    let krate = &plan.decl.header.krate;
    let nu = plan.unknowns.len();
    let n = lit_usize(nu);
    let guess = plan
        .guess
        .as_ref()
        .expect("a nonlinear family passed the checks with a guess");
    // Guess, then each candidate's values and guards.
    let mut roots = guess.clone();
    for c in &cf.candidates {
        roots.extend(&c.values);
        roots.extend(&c.nonneg);
    }
    let syms = Symbols::new(plan, |_| quote!(0.0), |j| quote!(params[#j])).touchdown();
    let (lets, exprs) = syms.emit(plan, &roots, "__pmb_g");
    let (blets, names) = bind(&exprs, "__pmb_cf");
    let (gnames, mut rest) = names.split_at(nu);
    let cands = cf.candidates.iter().map(|c| {
        let (vals, tail) = rest.split_at(nu);
        let (guards, tail) = tail.split_at(c.nonneg.len());
        rest = tail;
        if guards.is_empty() {
            quote!([#(#vals),*])
        } else {
            quote! {
                if #(#guards >= 0.0)&&* { [#(#vals),*] } else { [f64::NAN; #n] }
            }
        }
    });
    let k = lit_usize(cf.candidates.len());
    // The acceptance of a candidate `__pmb_z`: each condition's sides, then `require:`.
    let syms = Symbols::new(plan, |i| quote!(__pmb_z[#i]), |j| quote!(params[#j])).touchdown();
    let mut roots: Vec<NodeId> = plan.sides.iter().flat_map(|&(l, r)| [l, r]).collect();
    roots.extend(plan.require.iter().flat_map(|c| [c.lhs, c.rhs]));
    let (alets, aexprs) = syms.emit(plan, &roots, "__pmb_s");
    let (ablets, anames) = bind(&aexprs, "__pmb_side");
    let (sides, reqs) = anames.split_at(2 * plan.sides.len());
    let pairs = sides.chunks(2).map(|lr| {
        let (l, r) = (&lr[0], &lr[1]);
        quote!((#l, #r))
    });
    let ns = lit_usize(plan.sides.len());
    let reqs = plan.require.iter().zip(reqs.chunks(2)).map(|(c, lr)| {
        let (l, r) = (&lr[0], &lr[1]);
        match c.cmp {
            Cmp::Gt => quote!(#l > #r),
            Cmp::Ge => quote!(#l >= #r),
            Cmp::Lt => quote!(#l < #r),
            Cmp::Le => quote!(#l <= #r),
        }
    });
    quote! {
        #(#lets)*
        #blets
        let __pmb_start: [f64; #n] = [#(#gnames),*];
        let __pmb_candidates: [[f64; #n]; #k] = [#(#cands),*];
        let __pmb_closed = #krate::model::fit::closed_form_root::<#n>(
            &__pmb_candidates,
            &__pmb_start,
            |__pmb_z: &[f64; #n]| {
                #(#alets)*
                #ablets
                let __pmb_sides: [(f64, f64); #ns] = [#(#pairs),*];
                __pmb_sides
                    .iter()
                    .all(|&(__pmb_l, __pmb_r)| #krate::model::fit::sides_agree(__pmb_l, __pmb_r))
                    #(&& #reqs)*
            },
        );
        let __pmb_z = match __pmb_closed {
            ::core::option::Option::Some(__pmb_z) => {
                #krate::nalgebra::SVector::<f64, #n>::from_column_slice(&__pmb_z)
            }
            ::core::option::Option::None => {
                let __pmb_guess = #krate::nalgebra::SVector::<f64, #n>::from_column_slice(&__pmb_start);
                #newton
                __pmb_z
            }
        };
    }
}

/// The damped Newton stops on a residual small relative to the size of the root, which
/// accepts spurious roots at infinity (the circle with `vy0 = 0`): check each condition on
/// the returned root against the size of its own sides (pmb-core's `model::fit::accept_root`,
/// the one place of the rule).
fn accept_root(plan: &Plan) -> TokenStream {
    let krate = &plan.decl.header.krate;
    let syms = Symbols::new(plan, |i| quote!(__pmb_z[#i]), |j| quote!(params[#j])).touchdown();
    let roots: Vec<NodeId> = plan.sides.iter().flat_map(|&(l, r)| [l, r]).collect();
    let (lets, exprs) = syms.emit(plan, &roots, "__pmb_s");
    let (blets, names) = bind(&exprs, "__pmb_side");
    let pairs = names.chunks(2).map(|lr| {
        let (l, r) = (&lr[0], &lr[1]);
        quote!((#l, #r))
    });
    let n = lit_usize(plan.sides.len());
    quote! {
        #(#lets)*
        #blets
        let __pmb_sides: [(f64, f64); #n] = [#(#pairs),*];
        #krate::model::fit::accept_root(Self::NAME, __pmb_sides)?;
    }
}

/// `path_partials` (d/dz of the path and its x-derivatives, z the unknowns then the
/// parameters) and `touchdown_sensitivity` (d coef / d(x0, y0, vx0, vy0) = -J^-1 dR/dtd).
fn design_methods(plan: &Plan, dp: &DesignPartials) -> (TokenStream, TokenStream) {
    let krate = &plan.decl.header.krate;
    let nu = plan.unknowns.len();
    let n = lit_usize(nu);
    let own = || Symbols::new(plan, |i| quote!(self.coef[#i]), |j| quote!(self.params[#j]));
    // path_partials: d/dz of p .. p'''' (z = the unknowns, then the parameters).
    let roots: Vec<NodeId> = dp.d_path.iter().flatten().copied().collect();
    let (lets, e) = own().with("x", quote!(x)).emit(plan, &roots, "__pmb_t");
    let rows = e.chunks(5).enumerate().map(|(i, c)| {
        let i = lit_usize(i);
        let (y, dy, d2y, d3y, d4y) = (&c[0], &c[1], &c[2], &c[3], &c[4]);
        quote! {
            out[#i] = #krate::PathDerivs { y: #y, dy: #dy, d2y: #d2y, d3y: #d3y, d4y: #d4y };
        }
    });
    let path_partials = quote! {
        fn path_partials(&self, x: f64, out: &mut [#krate::PathDerivs]) -> bool {
            #(#lets)*
            #(#rows)*
            true
        }
    };

    // touchdown_sensitivity: d coef / d(x0, y0, vx0, vy0) = -J^-1 dR/dtd.
    let mut roots = flat(&plan.jacobian);
    roots.extend(dp.d_res_dtouchdown.iter().flatten());
    let (lets, e) = own().touchdown().emit(plan, &roots, "__pmb_t");
    let (j, dt) = e.split_at(nu * nu);
    let (jlets, j) = bind(j, "__pmb_j");
    let (dlets, dt) = bind(dt, "__pmb_dt");
    let touchdown_sensitivity = quote! {
        fn touchdown_sensitivity(
            &self,
            td: &#krate::TouchDown,
            model: &#krate::Model,
            out: &mut [f64],
        ) -> ::core::option::Option<::core::result::Result<(), #krate::FitError>> {
            #(#lets)*
            #jlets
            #dlets
            let __pmb_j = #krate::nalgebra::SMatrix::<f64, #n, #n>::from_row_slice(&[#(#j),*]);
            let __pmb_dt = #krate::nalgebra::SMatrix::<f64, #n, 4>::from_row_slice(&[#(#dt),*]);
            ::core::option::Option::Some(
                #krate::model::fit::sensitivity::<#n, 4>(Self::NAME, __pmb_j, __pmb_dt, out),
            )
        }
    };

    (path_partials, touchdown_sensitivity)
}

fn methods(plan: &Plan, with_design: bool) -> TokenStream {
    let krate = &plan.decl.header.krate;
    let nu = plan.unknowns.len();
    let n = lit_usize(nu);
    let npar = plan.params.len();
    let np = lit_usize(npar);
    let own = || Symbols::new(plan, |i| quote!(self.coef[#i]), |j| quote!(self.params[#j]));

    // path
    let (lets, e) = own().with("x", quote!(x)).emit(plan, &plan.p, "__pmb_t");
    let [y, dy, d2y, d3y, d4y] = <[TokenStream; 5]>::try_from(e).expect("five roots");
    let path = quote! {
        #[inline]
        fn path(&self, x: f64) -> #krate::PathDerivs {
            #(#lets)*
            #krate::PathDerivs {
                y: #y,
                dy: #dy,
                d2y: #d2y,
                d3y: #d3y,
                d4y: #d4y,
            }
        }
    };

    // dynamics: docs/model.md's structure, `q = N / denom` once, `xdd = x q`, `F = m r q`.
    let roots = [plan.p[0], plan.p[1], plan.denom, plan.n, plan.r];
    let (lets, e) = own().dynamics().emit(plan, &roots, "__pmb_t");
    let [y, dy, denom, num, r] = <[TokenStream; 5]>::try_from(e).expect("five roots");
    let (denom_let, denom) = operand(denom, "__pmb_denom");
    let (num_let, num) = operand(num, "__pmb_n");
    let (r_let, r) = operand(r, "__pmb_r");
    let dynamics = quote! {
        #[inline]
        fn dynamics(&self, x: f64, xd: f64, model: &#krate::Model) -> #krate::Dynamics {
            #(#lets)*
            #denom_let
            #num_let
            #r_let
            let __pmb_q: f64 = #num / #denom;
            #krate::Dynamics {
                y: #y,
                dy: #dy,
                denom: #denom,
                xdd: x * __pmb_q,
                force: model.mass * #r * __pmb_q,
                force_per_length: model.mass * __pmb_q,
            }
        }
    };

    // dynamics_partials
    let roots = [
        plan.p[0],
        plan.p[1],
        plan.denom,
        plan.xdd,
        plan.xdd_x,
        plan.xdd_xd,
        plan.force,
        plan.force_x,
        plan.force_xd,
        plan.force_xx,
        plan.force_xxd,
        plan.force_xdxd,
    ];
    let (lets, e) = own().dynamics().emit(plan, &roots, "__pmb_t");
    let [
        y,
        dy,
        denom,
        xdd,
        xdd_x,
        xdd_xd,
        force,
        force_x,
        force_xd,
        force_xx,
        force_xxd,
        force_xdxd,
    ] = <[TokenStream; 12]>::try_from(e).expect("twelve roots");
    let partials = quote! {
        #[inline]
        fn dynamics_partials(
            &self,
            x: f64,
            xd: f64,
            model: &#krate::Model,
        ) -> #krate::DynamicsPartials {
            #(#lets)*
            #krate::DynamicsPartials {
                y: #y,
                dy: #dy,
                denom: #denom,
                xdd: #xdd,
                xdd_x: #xdd_x,
                xdd_xd: #xdd_xd,
                force: #force,
                force_x: #force_x,
                force_xd: #force_xd,
                force_xx: #force_xx,
                force_xxd: #force_xxd,
                force_xdxd: #force_xdxd,
            }
        }
    };

    // coef_partials
    let mut roots = plan.d_xdd_dcoef.clone();
    roots.extend(&plan.d_force_dcoef);
    let (lets, e) = own().dynamics().emit(plan, &roots, "__pmb_t");
    let (dx, df) = e.split_at(nu);
    let idx: Vec<Literal> = (0..nu).map(lit_usize).collect();
    let coef_partials = quote! {
        #[inline]
        fn coef_partials(
            &self,
            x: f64,
            xd: f64,
            model: &#krate::Model,
            d_xdd: &mut [f64],
            d_force: &mut [f64],
        ) {
            #(#lets)*
            #(d_xdd[#idx] = #dx;)*
            #(d_force[#idx] = #df;)*
        }
    };

    // residuals
    let (lets, e) = own().touchdown().emit(plan, &plan.residuals, "__pmb_t");
    let ridx = (0..plan.residuals.len()).map(lit_usize);
    let residuals = quote! {
        fn residuals(&self, td: &#krate::TouchDown, model: &#krate::Model, out: &mut [f64]) {
            #(#lets)*
            #(out[#ridx] = #e;)*
        }
    };

    // coef_sensitivity
    let sensitivity = if npar == 0 {
        quote! {
            fn coef_sensitivity(
                &self,
                _td: &#krate::TouchDown,
                _model: &#krate::Model,
                _out: &mut [f64],
            ) -> ::core::result::Result<(), #krate::FitError> {
                ::core::result::Result::Ok(())
            }
        }
    } else {
        let mut roots = flat(&plan.jacobian);
        roots.extend(flat(&plan.d_res_dparam));
        let (lets, e) = own().touchdown().emit(plan, &roots, "__pmb_t");
        let (j, dp) = e.split_at(nu * nu);
        let (jlets, j) = bind(j, "__pmb_j");
        let (dlets, dp) = bind(dp, "__pmb_dp");
        quote! {
            fn coef_sensitivity(
                &self,
                td: &#krate::TouchDown,
                model: &#krate::Model,
                out: &mut [f64],
            ) -> ::core::result::Result<(), #krate::FitError> {
                #(#lets)*
                #jlets
                #dlets
                let __pmb_j = #krate::nalgebra::SMatrix::<f64, #n, #n>::from_row_slice(&[#(#j),*]);
                let __pmb_dp = #krate::nalgebra::SMatrix::<f64, #n, #np>::from_row_slice(&[#(#dp),*]);
                #krate::model::fit::sensitivity::<#n, #np>(Self::NAME, __pmb_j, __pmb_dp, out)
            }
        }
    };

    // The design partials, when the plan has them and `with_design` (else the trait's
    // defaults say they are not provided).
    let (path_partials, touchdown_sensitivity) = match (&plan.design, with_design) {
        (Some(dp), true) => design_methods(plan, dp),
        _ => (TokenStream::new(), TokenStream::new()),
    };

    let stance_end = if matches!(plan.end, End::AtExpr(_)) {
        quote! {
            #[inline]
            fn stance_end(&self) -> #krate::StanceEnd {
                #krate::StanceEnd::AtX(self.end_x)
            }
        }
    } else {
        TokenStream::new()
    };

    quote! {
        #stance_end

        #[inline]
        fn coefficients(&self) -> &[f64] {
            &self.coef
        }

        #[inline]
        fn params(&self) -> &[f64] {
            &self.params
        }

        #path
        #dynamics
        #partials
        #coef_partials
        #residuals
        #sensitivity
        #path_partials
        #touchdown_sensitivity
    }
}
