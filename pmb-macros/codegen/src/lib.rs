//! pmb-codegen: the `family!` macro's work on proc_macro2 tokens (docs/design.md "Layout").
//!
//! One driver, [`front_end`]: tokens -> [`parse`] (a declaration with spans) -> [`check`]
//! (the declaration's rules) -> [`plan`] (the IR on a [`sym`] graph: path derivatives,
//! dynamics, force, residuals, Jacobians) -> [`validate`] (the rules that need the plan);
//! parse, check, plan and validate report into one [`errors::Accumulator`], so every error
//! comes at once. Then a back end: [`emit`] (a struct implementing `Family`, called by
//! [`expand`]) or [`runtime`], which interprets the same plan without compiling it.
//!
//! Bounded expansions: the plan's graph is limited to [`plan::GRAPH_LIMIT`] (checked while
//! it is built, so a blow-up stops early) and the emitted code to [`emit::EMIT_LIMIT`]
//! tokens; either limit is an error at the path naming the limit and the measured size.
//! [`functions`] is the one table of what an expression may call.
//!
//! # Declaration syntax
//! ```text
//! family! {
//!     crate = ::pmb::core;                        // optional: the core crate's path (default ::pmb_core)
//!     /// Doc comment (kept on the struct).
//!     pub Circle {
//!         path: y = c - sqrt(R^2 - x^2),          // required: `y = <expr in x, unknowns, params>`
//!         unknowns: c, R,                         // required
//!         params: k = 0.0,                        // optional: NAME = <number> (defaults)
//!         fit: position, velocity,                // required: one condition per unknown
//!         guess: c = y0 + 2*sqrt(x0^2 + y0^2),    // required iff the conditions are nonlinear
//!                R = 2*sqrt(x0^2 + y0^2),
//!         require: R > 0,                         // optional: checked on the fitted root
//!         end: mirror,                            // optional: mirror | force_zero | x = <expr>
//!     }
//! }
//! ```
//! Conditions are `position` (`y(x0) = y0`), `velocity` (`dy(x0) = vy0/vx0`),
//! `acceleration` (`d2y(x0) = -g/vx0^2`) or equations `<expr> = <expr>` over `x0, y0, vx0,
//! vy0, g`, the parameters, the unknowns, numbers and `y(..)`, `dy(..)` ... `d4y(..)` at a
//! point. Expressions: `+ -` < `* /` < unary minus < `^` (integer exponents, right-assoc),
//! parentheses, numbers, names and `sqrt, sin, cos, exp, ln`.

pub mod check;
mod driver;
pub mod emit;
pub mod errors;
pub mod functions;
pub mod parse;
pub mod plan;
pub mod runtime;
pub mod sym;
pub mod validate;

use proc_macro2::TokenStream;

pub use driver::{Rejected, front_end};
pub use plan::Plan;
/// Re-exported so tests and tools can build declarations without their own dependency.
pub use proc_macro2;
pub use runtime::RuntimeFamily;

/// Expands one `family!` declaration: the front end, then the back end `emit` (the
/// family's struct and its `Family` impl); on errors, [`emit::fallback`] (the struct and
/// an `impl Family` of `unreachable!()` bodies, so uses of the type add no errors) and one
/// `compile_error!` per error.
pub fn expand(input: TokenStream) -> TokenStream {
    let Rejected { header, errors } = match front_end(input) {
        Ok(plan) => match emit::emit(&plan) {
            Ok(out) => return out,
            // More code than `emit::EMIT_LIMIT`: refused like a front-end error.
            Err(errors) => Rejected {
                header: Some(Box::new(plan.decl.header.clone())),
                errors,
            },
        },
        Err(r) => r,
    };
    // No fallback struct under a name that cannot be one (it would shadow `f64`).
    let mut out = header
        .as_deref()
        .filter(|h| check::type_name_error(&h.name).is_none())
        .map(emit::fallback)
        .unwrap_or_default();
    out.extend(errors.into_compile_error());
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::quote;

    fn circle() -> TokenStream {
        quote! {
            /// Circle.
            pub Circle {
                path: y = c - sqrt(R^2 - x^2),
                unknowns: c, R,
                fit: position, velocity,
                guess: c = y0 + 2*sqrt(x0^2 + y0^2), R = 2*sqrt(x0^2 + y0^2),
                require: R > 0,
            }
        }
    }

    #[test]
    fn plans_decide_linearity_and_evenness() {
        let p = Plan::from_tokens(circle()).unwrap();
        assert!(!p.linear && p.even);
        assert_eq!(p.unknowns, ["c", "R"]);
        assert_eq!(p.path_text, "c - sqrt(R^2 - x^2)");
        let p = Plan::from_tokens(quote! { pub Q { path: y = a*x^4 + b*x^2 + c,
        unknowns: a, b, c, fit: position, velocity, acceleration } })
        .unwrap();
        assert!(p.linear && p.even);
        let p = Plan::from_tokens(quote! { pub C { path: y = a*x^3 + b*x^2 + c,
        unknowns: a, b, c, fit: position, velocity, acceleration, end: force_zero } })
        .unwrap();
        assert!(p.linear && !p.even);
        let p = Plan::from_tokens(quote! { pub K { path: y = c - h*cos(k*x),
        unknowns: c, h, params: k = 2.0, fit: position, velocity } })
        .unwrap();
        assert!(p.linear && p.even, "cos(-kx) = cos(kx)");
    }

    #[test]
    fn plan_rules() {
        let err = |ts: TokenStream| Plan::from_tokens(ts).err().expect("an error").to_string();
        let e =
            err(quote! { pub Q { path: y = a*x^2 + b, unknowns: a, b, fit: position, position } });
        assert!(e.contains("do not determine the unknowns (a, b)"), "{e}");
        assert!(e.contains("rank 1 of 2"), "{e}");
        assert!(e.contains("conditions 1 and 2 are the same"), "{e}");
        let e = err(quote! { pub Q { path: y = a*x^2 + b, unknowns: a, b,
        fit: y(x0) = y0, 2*y(x0) = 2*y0 + 1 } });
        assert!(e.contains("depend on the others"), "{e}");
        let e = err(quote! { pub Q { path: y = a*x^2 + b, unknowns: a, b,
        fit: position, d3y(x0) = 0 } });
        assert!(
            e.contains("condition 2 does not involve the unknowns"),
            "{e}"
        );
        let e = err(
            quote! { pub C { path: y = c - sqrt(R^2 - x^2), unknowns: c, R,
            fit: position, velocity } },
        );
        assert!(e.contains("not linear in the unknowns (c, R)"), "{e}");
        assert!(e.contains("guess: c = ..., R = ..."), "{e}");
        let e = err(
            quote! { pub C { path: y = c - sqrt(R^2 - x^2), unknowns: c, R,
            fit: position, velocity, guess: c = 1 } },
        );
        assert!(e.contains("missing initial guess for `R`"), "{e}");
        let e =
            err(quote! { pub C { path: y = a*x^3 + b, unknowns: a, b, fit: position, velocity } });
        assert!(e.contains("is not even in x"), "{e}");
        assert!(e.contains("end: force_zero"), "{e}");
        let e = err(quote! { pub C { path: y = a*x^3 + b, unknowns: a, b,
        fit: position, velocity, end: mirror } });
        assert!(e.contains("`end: mirror` needs a path even in x"), "{e}");
        assert!(
            Plan::from_tokens(quote! { pub C { path: y = a*x^3 + b, unknowns: a, b,
            fit: position, velocity, end: x = 0.3 } })
            .is_ok()
        );
    }

    #[test]
    fn an_end_expression_is_planned_and_emitted_as_a_fitted_end() {
        let p = Plan::from_tokens(quote! { pub T { path: y = a*x^3 + b*x^2 + c,
        unknowns: a, b, c, params: t1 = 0.3, fit: position, velocity, y(0) = 1,
        end: x = sqrt(x0^2 + y0^2)*sin(t1) } })
        .expect("plans");
        let plan::End::AtExpr(e) = p.end else {
            panic!("{:?}", p.end)
        };
        let env: std::collections::HashMap<String, f64> = [("x0", -0.3), ("y0", 0.4), ("t1", 0.25)]
            .map(|(k, v)| (k.to_string(), v))
            .into();
        assert!((p.graph.eval(e, &env) - 0.5 * 0.25f64.sin()).abs() < 1e-15);
        let out = expand(quote! { pub T { path: y = a*x^3 + b*x^2 + c,
        unknowns: a, b, c, params: t1 = 0.3, fit: position, velocity, y(0) = 1,
        end: x = sqrt(x0^2 + y0^2)*sin(t1) } })
        .to_string();
        for piece in [
            "end_x : f64",
            "StanceEnd :: AtFittedX",
            "fn stance_end (& self)",
            "StanceEnd :: AtX (self . end_x)",
        ] {
            assert!(out.contains(piece), "{piece}: {out}");
        }
        // A number stays a constant end, with no field.
        let out = expand(quote! { pub T { path: y = a*x^3 + b, unknowns: a, b,
        fit: position, velocity, end: x = 0.3 } })
        .to_string();
        assert!(
            out.contains("StanceEnd :: AtX (0.3)") && !out.contains("end_x"),
            "{out}"
        );
    }

    #[test]
    fn expand_emits_the_family_or_a_fallback_with_errors() {
        let ok = expand(circle()).to_string();
        assert!(ok.contains("impl :: pmb_core :: Family for Circle"), "{ok}");
        assert!(!ok.contains("compile_error"));
        let bad = expand(quote! { /// Doc.
        pub Broken { path: y = a*x^2 + q, unknowns: a, b, fit: position } })
        .to_string();
        assert!(bad.starts_with("# [doc = r\" Doc.\"]"), "{bad}");
        assert!(bad.contains("pub struct Broken ;"), "{bad}");
        assert!(
            bad.contains("impl :: pmb_core :: Family for Broken"),
            "{bad}"
        );
        assert!(
            bad.contains("const NAME : & 'static str = \"Broken\""),
            "{bad}"
        );
        // The nine required methods, each `unreachable!()`.
        assert_eq!(bad.matches(":: core :: unreachable !").count(), 9, "{bad}");
        assert_eq!(bad.matches("compile_error").count(), 3, "{bad}");
        // A rule of `validate` (the plan's) gets the same fallback.
        let odd = expand(quote! { pub Odd { path: y = a*x^3 + b, unknowns: a, b,
        fit: position, velocity } })
        .to_string();
        assert!(odd.contains("impl :: pmb_core :: Family for Odd"), "{odd}");
        assert_eq!(odd.matches("compile_error").count(), 1, "{odd}");
        // The crate option reaches the fallback too.
        let via = expand(quote! { crate = ::pmb::core; pub B { path: y = q } }).to_string();
        assert!(via.contains("impl :: pmb :: core :: Family for B"), "{via}");
        // A family named after a primitive type: the error alone, no struct shadowing it.
        let f64_named = expand(quote! { pub f64 { path: y = a*x^2 + b, unknowns: a, b,
        fit: position, velocity } })
        .to_string();
        assert_eq!(f64_named.matches("compile_error").count(), 1, "{f64_named}");
        assert!(
            f64_named.contains("`f64` is a primitive type"),
            "{f64_named}"
        );
        assert!(!f64_named.contains("pub struct"), "{f64_named}");
        let self_named = expand(quote! { pub Self { path: y = a*x^2 + b, unknowns: a, b,
        fit: position, velocity } })
        .to_string();
        assert_eq!(
            self_named.matches("compile_error").count(),
            1,
            "{self_named}"
        );
        assert!(
            self_named.contains("`Self` is a Rust keyword and cannot name a family"),
            "{self_named}"
        );
        assert!(!self_named.contains("pub struct"), "{self_named}");
        let hopeless = expand(quote! { 42 }).to_string();
        assert!(hopeless.contains("compile_error"), "{hopeless}");
        assert!(!hopeless.contains("struct"), "{hopeless}");
    }

    #[test]
    fn crate_option_names_every_core_path() {
        let decl = |krate: TokenStream| {
            quote! {
                #krate
                pub Circle {
                    path: y = c - sqrt(R^2 - x^2),
                    unknowns: c, R,
                    params: k = 1.0,
                    fit: position, velocity,
                    guess: c = y0, R = -1.01*x0,
                    require: R > k,
                }
            }
        };
        let default = expand(decl(TokenStream::new())).to_string();
        let via = expand(decl(quote!(crate = ::pmb::core;))).to_string();
        assert!(!via.contains("compile_error"), "{via}");
        assert!(!via.contains("pmb_core"), "{via}");
        assert!(
            via.contains("impl :: pmb :: core :: Family for Circle"),
            "{via}"
        );
        assert!(
            via.contains(":: pmb :: core :: nalgebra :: SVector"),
            "{via}"
        );
        // The same expansion with one path swapped for the other, nothing else.
        assert_eq!(via.replace(":: pmb :: core ::", ":: pmb_core ::"), default);
        assert_eq!(
            via.matches(":: pmb :: core ::").count(),
            default.matches(":: pmb_core ::").count()
        );
    }

    /// The shapes that blew the expansion up (issue 15: 45.8 MB in 51 s for 40 factors) are
    /// refused at the path, naming the limit, long before they are built.
    #[test]
    fn blow_ups_are_refused_quickly_with_the_limit() {
        let nest =
            |n: usize, f: &dyn Fn(String) -> String| (0..n).fold("x^2".to_string(), |e, _| f(e));
        let factors: Vec<String> = (0..40).map(|i| format!("(x^2 + p{i})")).collect();
        let params: Vec<String> = (0..40).map(|i| format!("p{i} = 1.0")).collect();
        let shapes = [
            format!(
                "pub F {{ path: y = a*{} + b, unknowns: a, b, params: {}, fit: position, velocity }}",
                factors.join("*"),
                params.join(", ")
            ),
            format!(
                "pub F {{ path: y = a*{} + b, unknowns: a, b, fit: position, velocity }}",
                nest(30, &|e| format!("sin({e})"))
            ),
            format!(
                "pub F {{ path: y = a*{} + b, unknowns: a, b, fit: position, velocity }}",
                nest(60, &|e| format!("exp({e})"))
            ),
            format!(
                "pub F {{ path: y = a*{} + b, unknowns: a, b, fit: position, velocity }}",
                nest(30, &|e| format!("sqrt(1 + {e})"))
            ),
        ];
        let limit = format!("the limit of {} nodes and operands", plan::GRAPH_LIMIT);
        for src in shapes {
            let ts: TokenStream = src.parse().unwrap();
            let t = std::time::Instant::now();
            let out = expand(ts).to_string();
            let took = t.elapsed();
            assert!(took.as_secs_f64() < 2.0, "{took:?} for {src}");
            assert_eq!(out.matches("compile_error").count(), 1, "{out}");
            assert!(out.contains("this path is too large to compile"), "{out}");
            assert!(out.contains(&limit), "{out}");
            assert!(out.contains("measured size"), "{out}");
            assert!(
                out.contains("impl :: pmb_core :: Family for F"),
                "fallback: {out}"
            );
        }
        // Just below the limit: nine factors are accepted.
        let src = format!(
            "pub F {{ path: y = a*{} + b, unknowns: a, b, params: {}, fit: position, velocity }}",
            factors[..9].join("*"),
            params[..9].join(", ")
        );
        let p = Plan::from_tokens(src.parse().unwrap()).expect("within the limit");
        assert!(p.graph.size() <= plan::GRAPH_LIMIT);
        // Its design partials would pass the budget: it compiles without them.
        assert!(p.design.is_none());
        let src = format!(
            "pub F {{ path: y = a*{} + b, unknowns: a, b, params: {}, fit: position, velocity }}",
            factors[..4].join("*"),
            params[..4].join(", ")
        );
        let p = Plan::from_tokens(src.parse().unwrap()).expect("within the limit");
        assert!(p.design.is_some() && p.graph.size() <= plan::GRAPH_LIMIT);
    }

    /// `0/0` and `0*ln(-1)` used to fold to 0 silently: a constant that is not finite, or a
    /// division by a constant zero, is an error at its own tokens.
    #[test]
    fn non_finite_constants_are_errors_at_their_span() {
        let err = |path: &str| {
            let src = format!(
                "pub F {{ path: y = a*x^2 + b + {path}, unknowns: a, b, fit: position, velocity }}"
            );
            let e = Plan::from_tokens(src.parse().unwrap())
                .err()
                .expect("refused");
            e.into_iter().map(|e| e.to_string()).collect::<Vec<_>>()
        };
        for (path, want) in [
            ("0/0", "division by zero: the divisor `0` is the constant 0"),
            (
                "x/(x - x)",
                "division by zero: the divisor `0` is the constant 0",
            ),
            (
                "(x - x)^-2",
                "division by zero: `0` is the constant 0, raised to the negative power -2",
            ),
            (
                "0*ln(-1)",
                "`ln(-1)` is a constant that is not a finite number (NaN)",
            ),
            (
                "0*sqrt(-2)*x",
                "`sqrt(-2)` is a constant that is not a finite number (NaN)",
            ),
            (
                "ln(0)",
                "`ln(0)` is a constant that is not a finite number (-inf)",
            ),
            (
                "0*1e300^2",
                "is a constant that is not a finite number (inf)",
            ),
        ] {
            let e = err(path);
            assert_eq!(e.len(), 1, "{path}: {e:#?}");
            assert!(e[0].contains(want), "{path}: {}", e[0]);
        }
        // In conditions, guesses and constraints too; every one at once.
        let e = Plan::from_tokens(
            quote! { pub C { path: y = c - sqrt(R^2 - x^2), unknowns: c, R,
            fit: y(x0) = y0/0, velocity, guess: c = ln(-1), R = 1, require: R > sqrt(-1) } },
        )
        .err()
        .expect("refused");
        assert_eq!(e.into_iter().count(), 3);
        // Zero at some x only is the run time's business: `1/x` stays.
        assert!(
            Plan::from_tokens(
                quote! { pub F { path: y = a*x^2 + b + 0*ln(x), unknowns: a, b,
                fit: position, velocity } }
            )
            .is_ok()
        );
    }

    /// Powers that combine past `parse::MAX_EXPONENT` (issue 25: `(((x^1024)^1024)^1024)^1024`
    /// panicked with "exponent overflow" in `sym`): one spanned error wherever they are
    /// written (path, conditions, guesses, constraints, end), never a panic.
    #[test]
    fn combined_exponents_past_the_limit_are_errors_not_panics() {
        let hostile = "(((x0^1024)^1024)^1024)^1024";
        let path_of = |p: &str| {
            format!("pub H {{ path: y = a*{p} + b, unknowns: a, b, fit: position, velocity }}")
        };
        let circle = |fit: &str, guess: &str, require: &str, end: &str| {
            format!(
                "pub C {{ path: y = c - sqrt(R^2 - x^2), unknowns: c, R, fit: {fit}, guess: c = {guess}, R = 1, require: R > {require}, end: x = {end} }}"
            )
        };
        let cases = [
            path_of("(((x^1024)^1024)^1024)^1024"),
            path_of("x^1000*x^1000"),
            path_of("x^1000*x^1000*x^1000*x^1000*x^1000*x^1000*x^1000*x^1000*x^1000"),
            path_of("(x^2 + 1)^1000*(x^2 + 1)^1000"),
            path_of("(x^32)^33"),
            path_of("x^-(-2)^63"),
            circle(
                &format!("y(x0) = y0 + {hostile}, velocity"),
                "y0",
                "0",
                "0.3",
            ),
            circle("position, velocity", hostile, "0", "0.3"),
            circle("position, velocity", "y0", hostile, "0.3"),
            circle("position, velocity", "y0", "0", hostile),
        ];
        for src in cases {
            let ts: TokenStream = src.parse().unwrap();
            let out = std::panic::catch_unwind(|| Plan::from_tokens(ts).err());
            let e = out.unwrap_or_else(|_| panic!("panicked on {src}"));
            let e: Vec<String> = e
                .expect("refused")
                .into_iter()
                .map(|e| e.to_string())
                .collect();
            assert_eq!(e.len(), 1, "{src}: {e:#?}");
            assert!(
                e[0].starts_with("exponent too large") || e[0] == "exponent out of range",
                "{src}: {e:#?}"
            );
        }
        // A path refused for its exponent is not refused again where a condition reads it.
        let e: Vec<String> = Plan::from_tokens(
            "pub H { path: y = a*(((x^1024)^1024)^1024)^1024 + b, unknowns: a, b, fit: position, y(0) = x0^1000*x0^1000 }"
                .parse()
                .unwrap(),
        )
        .err()
        .expect("refused")
        .into_iter()
        .map(|e| e.to_string())
        .collect();
        assert_eq!(e.len(), 2, "{e:#?}");
        assert!(e[0].contains("raises `x` to the power 1048576"), "{e:#?}");
        assert!(e[1].contains("raises `x0` to the power 2000"), "{e:#?}");
        // (x^32)^33 = x^1056 by hand: the power is named with its exponent.
        let e = Plan::from_tokens(path_of("(x^32)^33").parse().unwrap())
            .err()
            .expect("refused")
            .to_string();
        assert!(
            e.contains("raises `x` to the power 1056, which exceeds the limit of 1024"),
            "{e}"
        );
        let e = Plan::from_tokens(path_of("x^1000*x^1000").parse().unwrap())
            .err()
            .expect("refused")
            .to_string();
        assert!(e.contains("`x` to the power 2000"), "{e}");
        // At the limit: accepted (32*32 = 1024 and 512 + 512 = 1024).
        for p in ["(x^32)^32", "x^512*x^512", "x^1024"] {
            let ts: TokenStream = path_of(p).parse().unwrap();
            let plan = Plan::from_tokens(ts).unwrap_or_else(|e| panic!("{p}: {e}"));
            let env: std::collections::HashMap<String, f64> =
                [("x", 0.999), ("a", 1.0), ("b", 0.0)]
                    .map(|(k, v)| (k.to_string(), v))
                    .into();
            let want = 0.999f64.powi(1024);
            assert!(
                (plan.graph.eval(plan.p[0], &env) - want).abs() < 1e-12 * want,
                "{p}"
            );
        }
    }

    /// A literal of 200 000 digits took 50 s to read (quadratic in `syn`): it is refused on
    /// its length, as a number and as an exponent.
    #[test]
    fn overlong_literals_are_refused_on_their_length() {
        let digits = "1".repeat(200_000);
        for (path, n) in [
            (format!("a*x^2 + b + {digits}*x^4"), 200_000),
            (format!("a*x^2 + b + x^{digits}"), 200_000),
            (format!("a*x^2 + b + {digits}.5e-3*x^4"), 200_005),
        ] {
            let src =
                format!("pub F {{ path: y = {path}, unknowns: a, b, fit: position, velocity }}");
            let e: Vec<String> = Plan::from_tokens(src.parse().unwrap())
                .err()
                .expect("refused")
                .into_iter()
                .map(|e| e.to_string())
                .collect();
            assert_eq!(
                e,
                [format!(
                    "number literal too long: {n} characters, more than the limit of {} (write it in scientific notation, as in `1.5e300`)",
                    parse::MAX_LITERAL_CHARS
                )]
            );
        }
        // At the limit a literal is read (1000 characters: 999 zeros and a 1).
        let lit = format!("{}1", "0".repeat(parse::MAX_LITERAL_CHARS - 1));
        let src = format!(
            "pub F {{ path: y = a*x^2 + b + {lit}*x^4, unknowns: a, b, fit: position, velocity }}"
        );
        assert!(Plan::from_tokens(src.parse().unwrap()).is_ok());
        let src = format!(
            "pub F {{ path: y = a*x^2 + b, unknowns: a, b, params: k = {digits}, fit: position, velocity }}"
        );
        let e = Plan::from_tokens(src.parse().unwrap())
            .err()
            .expect("refused")
            .to_string();
        assert!(
            e.starts_with("number literal too long: 200000 characters"),
            "{e}"
        );
    }

    /// `1e308*1e308*x^4` folds to infinity: a non-finite constant at the tokens that make
    /// it, not "not even in x" (its canonical form kept the two factors apart).
    #[test]
    fn constants_that_overflow_when_folded_are_non_finite_errors() {
        for part in [
            "1e308*1e308*x^4",
            "x^4*1e308*1e308",
            "x^4/1e-308/1e-308",
            "(1e200*x)^2",
            "1e308 + 1e308 + x^4",
            "x^4 + 1e308 + 1e308",
        ] {
            let src = format!(
                "pub F {{ path: y = a*x^2 + b + {part}, unknowns: a, b, fit: position, velocity }}"
            );
            let e: Vec<syn::Error> = Plan::from_tokens(src.parse().unwrap())
                .err()
                .unwrap_or_else(|| panic!("{part} accepted"))
                .into_iter()
                .collect();
            assert_eq!(e.len(), 1, "{part}: {e:#?}");
            let msg = e[0].to_string();
            assert!(
                msg.contains("finite") && msg.contains("(inf)"),
                "{part}: {msg}"
            );
            assert!(!msg.contains("even"), "{part}: {msg}");
        }
    }

    /// `end: x = x0` (issue 25) was planned and then failed at run time as a leg over-length:
    /// an end that is the touch-down, or behind it whatever the touch-down, is refused at
    /// the end's tokens, saying so.
    #[test]
    fn an_end_at_or_behind_the_touch_down_is_refused_as_such() {
        let decl = |end: &str| {
            format!(
                "pub T {{ path: y = a*x^3 + b*x^2 + c, unknowns: a, b, c, params: t1 = 0.3, fit: position, velocity, y(0) = 1, end: x = {end} }}"
            )
        };
        for (end, want) in [
            (
                "x0",
                "the stance would end where it starts: `x = x0` is the touch-down position x0 itself",
            ),
            ("2*x0 - x0", "the stance would end where it starts"),
            ("(x0 + y0) - y0", "the stance would end where it starts"),
            ("x0 - 0.1", "the stance would end behind its touch-down"),
            (
                "x0 - 0.1",
                " is 0.1 m behind x0; the end must lie ahead of the touch-down (x > x0)",
            ),
        ] {
            let e: Vec<String> = Plan::from_tokens(decl(end).parse().unwrap())
                .err()
                .unwrap_or_else(|| panic!("{end} accepted"))
                .into_iter()
                .map(|e| e.to_string())
                .collect();
            assert_eq!(e.len(), 1, "{end}: {e:#?}");
            assert!(e[0].contains(want), "{end}: {}", e[0]);
            assert!(!e[0].contains("over"), "{end}: {}", e[0]);
        }
        // Ahead of x0, or depending on more than x0 (checked by the fit): planned.
        for end in ["x0 + 0.1", "-x0", "sqrt(x0^2 + y0^2)*sin(t1)", "x0 + t1"] {
            assert!(
                Plan::from_tokens(decl(end).parse().unwrap()).is_ok(),
                "{end}"
            );
        }
    }

    /// `1e306*x^1024` is finite, its derivative's coefficient 1.024e309 is not: refused at
    /// the path (an infinite coefficient times a tiny `x^1023` was an infinite derivative).
    #[test]
    fn derivative_coefficients_that_overflow_are_refused() {
        let decl = |c: &str| {
            format!(
                "pub F {{ path: y = a*x^2 + b + {c}*x^1024, unknowns: a, b, fit: position, velocity }}"
            )
        };
        // Against f64::MAX = 1.798e308: 1e306 * 1024 = 1.024e309 (first derivative);
        // 1e305 * 1024 = 1.024e308, * 1023 = 1.05e311 (second); 1e300 * 1024 * 1023 = 1.05e306,
        // * 1022 = 1.07e309 (third).
        for (c, order) in [("1e306", 1), ("1e305", 2), ("1e300", 3)] {
            let e = Plan::from_tokens(decl(c).parse().unwrap())
                .err()
                .unwrap_or_else(|| panic!("{c} accepted"))
                .to_string();
            assert!(
                e.contains(&format!("derivative of order {order} has a coefficient that is not a finite number (inf)")),
                "{c}: {e}"
            );
        }
        // 1e290 * 1024*1023*1022*1021 = 1.09e302: every derivative finite.
        assert!(Plan::from_tokens(decl("1e290").parse().unwrap()).is_ok());
    }

    /// A bad default is the one error: the parameter is still declared, so its uses in
    /// the path are not "unknown symbol"s as well.
    #[test]
    fn a_bad_param_default_is_the_only_error() {
        for params in [
            quote!(k = foo),
            quote!(k = ),
            quote!(k = 1 + 2),
            quote!(k = x0),
        ] {
            let e: Vec<String> = Plan::from_tokens(quote! { pub F { path: y = a*x^2 + k*x^4 + b,
            unknowns: a, b, params: #params, fit: position, velocity } })
            .err()
            .expect("refused")
            .into_iter()
            .map(|e| e.to_string())
            .collect();
            assert_eq!(e.len(), 1, "{params}: {e:#?}");
            assert!(e[0].contains("as the default of parameter `k`"), "{e:#?}");
        }
    }

    /// Twelve distinct `y(pt)` conditions on a degree-11 polynomial are ill-conditioned
    /// but independent: planned; one point twice is still refused as singular.
    #[test]
    fn ill_conditioned_independent_conditions_are_accepted() {
        let decl = |pts: &[f64]| {
            let unknowns: Vec<String> = (0..12).map(|k| format!("a{k}")).collect();
            let conds: Vec<String> = pts.iter().map(|p| format!("y({p:?}) = 1")).collect();
            format!(
                "pub V {{ path: y = a0*x^0 + a1*x^1 + a2*x^2 + a3*x^3 + a4*x^4 + a5*x^5 + a6*x^6 + a7*x^7 + a8*x^8 + a9*x^9 + a10*x^10 + a11*x^11, unknowns: {}, fit: {}, end: force_zero }}",
                unknowns.join(", "),
                conds.join(", ")
            )
            .parse::<TokenStream>()
            .unwrap()
        };
        let mut pts: Vec<f64> = (0..12).map(|k| -0.55 + 0.05 * f64::from(k)).collect();
        let p = Plan::from_tokens(decl(&pts)).expect("independent conditions");
        assert!(p.linear);
        pts[11] = pts[3];
        let e = Plan::from_tokens(decl(&pts))
            .err()
            .expect("refused")
            .to_string();
        assert!(e.contains("singular (rank 11 of 12)"), "{e}");
    }

    /// The emitted code has its own limit (a backstop behind the graph's); just over it, the
    /// family is emitted without its design partials (a design then differences its
    /// gradients), and below that it is refused.
    #[test]
    fn emitted_code_over_its_limit_is_refused_at_the_path() {
        let p = Plan::from_tokens(circle()).unwrap();
        let full = emit::emit(&p).unwrap();
        let m = emit::token_count(&full);
        assert!(m < emit::EMIT_LIMIT / 10, "{m}");
        assert!(full.to_string().contains("path_partials"));
        let lean = emit::emit_within(&p, m - 1).unwrap();
        let n = emit::token_count(&lean);
        assert!(
            n < m && !lean.to_string().contains("path_partials"),
            "{n} of {m}"
        );
        assert!(!lean.to_string().contains("touchdown_sensitivity"));
        let e = emit::emit_within(&p, n - 1).unwrap_err().to_string();
        assert_eq!(
            e,
            format!(
                "this path is too large to compile: the generated code would have {n} tokens, more than the limit of {}; write the path with fewer factors or less nesting",
                n - 1
            )
        );
        assert!(emit::emit_within(&p, n).is_ok());
    }

    #[test]
    fn runtime_reproduces_the_tuned_quartic_closed_form() {
        let rt = RuntimeFamily::from_tokens(quote! { pub Q { path: y = a*x^4 + b*x^2 + c,
        unknowns: a, b, c, fit: position, velocity, acceleration } })
        .unwrap();
        let (x0, y0, vx0, vy0, g): (f64, f64, f64, f64, f64) = (-0.29, 0.9, 3.0, -0.5, 9.807);
        let (s, k) = (vy0 / vx0, -g / (vx0 * vx0));
        let a = (k * x0 - s) / (8.0 * x0 * x0 * x0);
        let b = (k - 12.0 * a * x0 * x0) / 2.0;
        let c = y0 - a * x0.powi(4) - b * x0 * x0;
        let td = runtime::RuntimeTouchDown { x0, y0, vx0, vy0 };
        let r = rt.residuals(&[a, b, c], &[], &td, g);
        assert!(r.iter().all(|v| v.abs() < 1e-14), "{r:?}");
        let (xdd, f) = rt.dynamics(&[a, b, c], &[], x0, vx0, 61.9, g);
        assert!(xdd.abs() < 1e-12 && f.abs() < 1e-9, "{xdd} {f}");
        let j = rt.jacobian(&[a, b, c], &[], &td, g);
        assert_eq!(j[2], [12.0 * x0 * x0, 2.0, 0.0]);
    }

    /// Mutated declarations (tokens deleted, inserted, replaced) never panic the macro:
    /// every outcome is an expansion or compile errors.
    #[test]
    fn mutated_declarations_never_panic() {
        use proptest::prelude::*;
        use proptest::test_runner::{Config, TestRunner};
        const BASE: &[&str] = &[
            "pub Circle { path: y = c - sqrt(R^2 - x^2), unknowns: c, R, fit: position, velocity, guess: c = y0 + 2*sqrt(x0^2 + y0^2), R = 2*sqrt(x0^2 + y0^2), require: R > 0, }",
            "pub FreeSextic { path: y = a*x^6 + b*x^4 + c*x^2 + d, unknowns: b, c, d, params: a = 0.0, fit: position, velocity, acceleration, }",
            "pub Odd { path: y = a*x^3 + b*sin(x) + c*exp(x), unknowns: a, b, c, fit: y(x0) = y0, dy(x0) = vy0/vx0, d2y(0) = -g, end: x = 0.3, }",
        ];
        const VOCAB: &[&str] = &[
            "path",
            "unknowns",
            "params",
            "fit",
            "guess",
            "require",
            "end",
            ":",
            ",",
            "=",
            "y",
            "x",
            "a",
            "b",
            "c",
            "R",
            "x0",
            "y0",
            "vx0",
            "g",
            "+",
            "-",
            "*",
            "/",
            "^",
            "2",
            "0",
            "0.5",
            "1e300",
            "sqrt",
            "ln",
            "cos",
            "position",
            "velocity",
            "dy",
            "d4y",
            ">",
            "<=",
            "mirror",
            "force_zero",
            "%",
            "==",
            "(x)",
            "(0)",
            "[1]",
            "tan(x)",
            "(-x)",
            "1/0",
        ];
        let strategy = (
            0..BASE.len(),
            proptest::collection::vec((0..3u8, any::<prop::sample::Index>(), 0..VOCAB.len()), 1..4),
        );
        let config = Config {
            cases: 256,
            failure_persistence: None,
            ..Config::default()
        };
        TestRunner::new(config)
            .run(&strategy, |(base, edits)| {
                let mut toks: Vec<String> = Vec::new();
                for t in BASE[base]
                    .replace('{', " { ")
                    .replace('}', " } ")
                    .split_whitespace()
                {
                    toks.push(t.to_string());
                }
                for (kind, at, word) in edits {
                    let i = at.index(toks.len());
                    match kind {
                        0 => {
                            toks.remove(i);
                        }
                        1 => toks.insert(i, VOCAB[word].to_string()),
                        _ => toks[i] = VOCAB[word].to_string(),
                    }
                }
                let src = toks.join(" ");
                if let Ok(ts) = src.parse::<TokenStream>() {
                    let out = std::panic::catch_unwind(|| expand(ts).to_string());
                    prop_assert!(out.is_ok(), "expand panicked on: {src}");
                }
                Ok(())
            })
            .unwrap();
    }
}
