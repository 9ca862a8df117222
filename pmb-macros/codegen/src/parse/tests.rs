//! The parser against hand-written expectations: precedence, source text, errors, depth.

use super::*;
use crate::errors::Accumulator;
use quote::quote;

fn sexpr(ts: TokenStream) -> String {
    parse_expr_tokens(ts).unwrap().sexpr()
}

fn err(ts: TokenStream) -> String {
    parse_expr_tokens(ts).unwrap_err().to_string()
}

#[test]
fn precedence() {
    assert_eq!(sexpr(quote!(a * x ^ 4 + b)), "((a*(x^4)) + b)");
    assert_eq!(sexpr(quote!(-x ^ 2)), "(-(x^2))");
    assert_eq!(sexpr(quote!(2 ^ 3 ^ 2)), "(2^9)");
    assert_eq!(sexpr(quote!(x ^ -2)), "(x^-2)");
    assert_eq!(sexpr(quote!(x ^ (-2))), "(x^-2)");
    assert_eq!(sexpr(quote!(a - b - c)), "((a - b) - c)");
    assert_eq!(sexpr(quote!(a / b * c)), "((a/b)*c)");
    assert_eq!(sexpr(quote!(-a * b)), "((-a)*b)");
    assert_eq!(sexpr(quote!((a + b) ^ 2)), "((a + b)^2)");
    assert_eq!(
        sexpr(quote!(c - sqrt(R ^ 2 - x ^ 2))),
        "(c - sqrt(((R^2) - (x^2))))"
    );
    assert_eq!(sexpr(quote!(2.5e-3 * x)), "(2.5e-3*x)");
    assert_eq!(sexpr(quote!(a + -b)), "(a + (-b))");
    assert_eq!(sexpr(quote!(-2 ^ 2)), "(-(2^2))");
    assert_eq!(sexpr(quote!(x ^ -2 ^ 2)), "(x^-4)");
}

#[test]
fn source_text_is_canonical() {
    let e = parse_expr_tokens(quote!(a * x ^ 4 + b * x ^ 2 + c)).unwrap();
    assert_eq!(e.text(), "a*x^4 + b*x^2 + c");
    let e = parse_expr_tokens(quote!(c - sqrt(R ^ 2 - x ^ 2))).unwrap();
    assert_eq!(e.text(), "c - sqrt(R^2 - x^2)");
    let e = parse_expr_tokens(quote!(x ^ (-2) / (1 + x))).unwrap();
    assert_eq!(e.text(), "x^(-2)/(1 + x)");
}

#[test]
fn errors_not_panics() {
    assert!(err(quote!(x % 2)).contains("unsupported operator `%`"));
    assert!(err(quote!(x & y)).contains("unsupported operator `&`"));
    assert!(err(quote!(x | y)).contains("unsupported operator `|`"));
    assert!(err(quote!(x == y)).contains("unsupported operator `==`"));
    assert!(err(quote!(x * *2)).contains("`**`"));
    assert!(err(quote!(x ^ 0.5)).contains("non-integer exponent `0.5`"));
    assert!(err(quote!(x ^ 0.5)).contains("sqrt"));
    assert!(err(quote!(x ^ 1.5)).contains("non-integer exponent"));
    assert!(err(quote!(x ^ n)).contains("integer literal exponent"));
    assert!(err(quote!(x^)).contains("expected an integer exponent"));
    assert!(err(quote!(x ^ (1 + 1))).contains("expected an integer exponent"));
    assert!(err(quote!(x ^ 2 ^ -1)).contains("non-integer exponent"));
    assert!(err(quote!(2 x)).contains("expected an operator"));
    assert!(err(quote!(a+)).contains("expected an expression"));
    assert!(err(quote!(*a)).contains("operand"));
    assert!(err(quote!(())).contains("inside `()`"));
    assert!(err(quote!(x[1])).contains("unexpected `[`"));
    assert!(err(quote!(sqrt())).contains("takes one argument"));
    assert!(err(quote!("s")).contains("expected a number"));
    assert!(err(quote!(2u8)).contains("suffix"));
    assert!(err(quote!(x ^ 100000)).contains("too large"));
    assert!(err(quote!(+x)).contains("unary `+`"));
}

#[test]
fn depth_limit() {
    let mut ok = quote!(x);
    for _ in 0..MAX_DEPTH - 1 {
        ok = quote!((#ok));
    }
    assert!(parse_expr_tokens(ok).is_ok());
    let mut deep = quote!(x);
    for _ in 0..1_000 {
        deep = quote!((#deep));
    }
    // `quote!` itself nests groups; build the deep chain without recursion in the test.
    assert!(err(deep.clone()).contains("nested too deeply"));
    // Inside a declaration the other sections survive: one error only.
    let d = decl(quote! { pub F { path: y = a*#deep, unknowns: a, fit: position } });
    assert_eq!(d.errors.len(), 1, "{:?}", d.errors);
    assert_eq!(d.sections.len(), 3);
    let mut minus = TokenStream::new();
    for _ in 0..5_000 {
        minus.extend(quote!(-));
    }
    minus.extend(quote!(x));
    assert!(err(minus).contains("nested too deeply"));
    let mut calls = quote!(x);
    for _ in 0..200 {
        calls = quote!(sin(#calls));
    }
    assert!(err(calls).contains("nested too deeply"));
    // Long flat sums are not nesting.
    let mut sum = quote!(x);
    for _ in 0..2_000 {
        sum.extend(quote!(+ x));
    }
    assert!(parse_expr_tokens(sum).is_ok());
}

/// A parsed declaration with the errors its items reported.
struct Parsed {
    decl: Declaration,
    errors: Vec<syn::Error>,
}

impl std::ops::Deref for Parsed {
    type Target = Declaration;
    fn deref(&self) -> &Declaration {
        &self.decl
    }
}

fn decl(ts: TokenStream) -> Parsed {
    let mut acc = Accumulator::new();
    let decl = parse(ts, &mut acc).expect("the header parses");
    let errors = match acc.finish() {
        Ok(()) => Vec::new(),
        Err(e) => e.into_iter().collect(),
    };
    Parsed { decl, errors }
}

/// Whether the header itself fails (no declaration at all).
fn fatal(ts: TokenStream) -> bool {
    let mut acc = Accumulator::new();
    let none = parse(ts, &mut acc).is_none();
    none && !acc.is_empty()
}

#[test]
fn sections_in_any_order_and_trailing_comma_optional() {
    let d = decl(quote! {
        /// Doc.
        pub Circle {
            unknowns: c, R,
            fit: position, velocity,
            path: y = c - sqrt(R^2 - x^2),
            guess: c = y0 + 2*sqrt(x0^2 + y0^2), R = 2*sqrt(x0^2 + y0^2),
            require: R > 0, R >= -x0
        }
    });
    assert!(d.errors.is_empty(), "{:?}", d.errors);
    assert_eq!(d.header.name, "Circle");
    assert_eq!(d.header.attrs.len(), 1);
    assert_eq!(d.header.krate.to_string(), ":: pmb_core");
    let kws: Vec<String> = d.sections.iter().map(|s| s.keyword.to_string()).collect();
    assert_eq!(kws, ["unknowns", "fit", "path", "guess", "require"]);
    let SectionBody::Require(r) = &d.sections[4].body else {
        panic!()
    };
    assert_eq!(r[0].text, "R > 0");
    assert_eq!(r[1].text, "R >= -x0");
    assert_eq!(r[1].cmp, Cmp::Ge);
}

#[test]
fn item_errors_are_collected() {
    let d = decl(quote! {
        pub F {
            path: y = a*x^2 + b % 2,
            unknowns: a, b + 1,
            params: k = x, h = -0.5,
            fit: position, speed, dy(x0) == 0,
            end: x = ,
        }
    });
    let msgs: Vec<String> = d.errors.iter().map(ToString::to_string).collect();
    assert_eq!(msgs.len(), 6, "{msgs:#?}");
    assert!(msgs[0].contains("unsupported operator `%`"));
    assert!(msgs[1].contains("expected the name of an unknown"));
    assert!(msgs[2].contains("number literal"));
    assert!(msgs[3].contains("unknown condition `speed`"));
    assert!(msgs[4].contains("`==`"));
    assert!(msgs[5].contains("after `x =`"));
    let SectionBody::Params(p) = &d.sections[2].body else {
        panic!()
    };
    // The parameter with a bad default is still declared (no spurious "unknown symbol").
    assert_eq!(p[0].name, "k");
    assert!(p[0].value.is_nan());
    assert_eq!(p[1].name, "h");
    assert_eq!(p[1].value, -0.5);
}

#[test]
fn end_is_a_number_or_an_expression() {
    let end = |ts| {
        let d = decl(ts);
        assert!(d.errors.is_empty(), "{:?}", d.errors);
        match &d.sections[0].body {
            SectionBody::End(Some(e)) => e.clone(),
            other => panic!("{other:?}"),
        }
    };
    assert!(matches!(end(quote! { pub F { end: x = -0.3 } }), EndDecl::AtX(v, _) if v == -0.3));
    match end(quote! { pub F { end: x = sqrt(x0^2 + y0^2)*sin(t1) } }) {
        EndDecl::AtExpr(e) => assert_eq!(e.text(), "sqrt(x0^2 + y0^2)*sin(t1)"),
        other => panic!("{other:?}"),
    }
    let d = decl(quote! { pub F { end: x = 2 * } });
    assert_eq!(d.errors.len(), 1, "{:?}", d.errors);
}

#[test]
fn structural_errors() {
    let d = decl(quote! { pub F { path: y = x fit: position } });
    assert!(
        d.errors[0]
            .to_string()
            .contains("expected `,` before the next section `fit:`")
    );
    let d = decl(quote! { pub F { y = x, } });
    assert!(d.errors[0].to_string().contains("expected a section"));
    let d = decl(quote! { pub F { pth: y = x } });
    assert!(d.errors[0].to_string().contains("did you mean `path`"));
    assert!(fatal(quote! { pub { path: y = x } }));
    assert!(fatal(quote! { pub F { } pub G { } }));
    let d = decl(quote! { pub F { path: x = y } });
    assert!(d.errors[0].to_string().contains("`y = <expression in x>`"));
    let d = decl(quote! { pub F { fit: a = b = c, require: a, end: sideways } });
    assert_eq!(d.errors.len(), 3);
    let d = decl(quote! { pub F { unknowns: a,, b } });
    assert!(d.errors[0].to_string().contains("before this `,`"));
}

#[test]
fn crate_option() {
    let d = decl(quote! { crate = ::pmb::core; /// Doc.
    pub F { path: y = a*x^2, unknowns: a, fit: position } });
    assert!(d.errors.is_empty(), "{:?}", d.errors);
    assert_eq!(d.header.krate.to_string(), ":: pmb :: core");
    assert!(d.header.has_doc());
    let d = decl(quote! { crate = my_core; pub F { } });
    assert_eq!(d.header.krate.to_string(), "my_core");
    assert!(fatal(quote! { crate = 42; pub F { } }));
    assert!(fatal(quote! { crate = ::pmb::core pub F { } }));
}
