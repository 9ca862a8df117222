//! Rules across the declaration (docs/design.md "The data's way through": `check`, every
//! error at once, each pointing at the user's tokens).
//!
//! [`check`] reads only the parsed [`Declaration`] and applies one function per rule, in a
//! fixed order (the order of the messages): sections once each, required sections present,
//! at least one unknown, names valid and unique, the path's symbols and functions, every
//! unknown in the path, one condition per unknown, the conditions' symbols, the guesses,
//! the constraints, a parsable end. The rules that need the symbolic plan are `validate`'s.

use crate::errors::Accumulator;
use crate::functions::{DERIVATIVES, Func};
use crate::parse::{
    Callee, Condition, Constraint, Declaration, EndDecl, Expr, ExprKind, GuessDecl, Header,
    ParamDecl, PathDecl, SectionBody,
};
use proc_macro2::{Ident, TokenStream, TokenTree};
use std::collections::HashMap;

/// The touch-down quantities and gravity, usable in conditions, guesses and constraints.
pub const TOUCHDOWN: &[&str] = &["x0", "y0", "vx0", "vy0", "g"];

/// Names a parameter or unknown may not take, and why (besides the functions and path
/// derivatives of `crate::functions`).
pub const RESERVED: &[(&str, &str)] = &[
    ("x", "the horizontal position along the path"),
    ("y", "the path's height"),
    ("x0", "the touch-down position"),
    ("y0", "the touch-down height"),
    ("vx0", "the touch-down horizontal velocity"),
    ("vy0", "the touch-down vertical velocity"),
    ("g", "gravity"),
    ("m", "the body mass"),
    ("xd", "the horizontal velocity"),
    ("r0", "the free leg length"),
    ("fit", "a method of the generated family"),
    ("coefficients", "a method of the generated family"),
    ("params", "a method of the generated family"),
    ("path", "a method of the generated family"),
    ("dynamics", "a method of the generated family"),
    ("dynamics_partials", "a method of the generated family"),
    ("coef_partials", "a method of the generated family"),
    ("residuals", "a method of the generated family"),
    ("coef_sensitivity", "a method of the generated family"),
    ("path_partials", "a method of the generated family"),
    ("touchdown_sensitivity", "a method of the generated family"),
    ("default_params", "a method of the generated family"),
    ("from_parts", "a method of the generated family"),
];

/// Rust's primitive types: a family named after one would shadow it in the declaring
/// module, so the generated code (its `f64` fields, `&'static str` and `bool` constants)
/// and everything else there would stop compiling, with errors at no span of the user's.
pub const PRIMITIVE_TYPES: &[&str] = &[
    "bool", "char", "str", "f32", "f64", "i8", "i16", "i32", "i64", "i128", "isize", "u8", "u16",
    "u32", "u64", "u128", "usize",
];

/// Why `name` cannot name a family, if it cannot (a primitive type). Keywords (`Self`,
/// `fn`) are refused by the parser already.
pub fn type_name_error(name: &Ident) -> Option<syn::Error> {
    let s = name.to_string();
    PRIMITIVE_TYPES.contains(&s.as_str()).then(|| {
        syn::Error::new(
            name.span(),
            format!(
                "`{s}` is a primitive type and cannot name a family: the struct would shadow `{s}` where it is declared; choose another name"
            ),
        )
    })
}

/// A declaration that passed the declaration-level rules: every part present and parsed.
#[derive(Clone, Debug)]
pub struct Checked {
    pub header: Header,
    pub path: Expr,
    pub path_text: String,
    pub unknowns: Vec<Ident>,
    pub params: Vec<ParamDecl>,
    pub fit_kw: Ident,
    pub conditions: Vec<Condition>,
    pub guess_kw: Option<Ident>,
    pub guess: Vec<GuessDecl>,
    pub require: Vec<Constraint>,
    /// The declared stance end (`None`: not declared; the plan defaults it).
    pub end: Option<EndDecl>,
}

/// Where an expression stands, which decides the symbols and functions it may use.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Ctx {
    Path,
    Condition,
    /// The point inside `y(..)`, `dy(..)`...
    Point,
    Guess,
    Require,
    /// The position of `end: x = <expression>`.
    End,
}

/// The sections of a declaration, each taken once (the first of duplicates).
#[derive(Default)]
struct Sections<'a> {
    seen: HashMap<String, &'a Ident>,
    path_seen: bool,
    path: Option<&'a PathDecl>,
    unknowns: Option<&'a [Ident]>,
    params: &'a [ParamDecl],
    fit: Option<(&'a Ident, &'a [Option<Condition>])>,
    guess: Option<(&'a Ident, &'a [GuessDecl])>,
    require: &'a [Constraint],
    end_seen: bool,
    end: Option<&'a EndDecl>,
    /// Section names that are not known ones (reported by the parser).
    misspelt: Vec<String>,
    repeated: Vec<String>,
}

impl Sections<'_> {
    fn unknowns(&self) -> &[Ident] {
        self.unknowns.unwrap_or(&[])
    }
}

struct Names<'a> {
    unknowns: &'a [Ident],
    params: &'a [ParamDecl],
}

impl Names<'_> {
    fn is_unknown(&self, s: &str) -> bool {
        self.unknowns.iter().any(|u| u == s)
    }
    fn is_param(&self, s: &str) -> bool {
        self.params.iter().any(|p| p.name == s)
    }
    fn list_unknowns(&self) -> String {
        list(self.unknowns.iter().map(ToString::to_string))
    }
    fn list_params(&self) -> String {
        list(self.params.iter().map(|p| p.name.to_string()))
    }
}

fn list(it: impl Iterator<Item = String>) -> String {
    let v: Vec<String> = it.collect();
    if v.is_empty() {
        "none".to_string()
    } else {
        v.join(", ")
    }
}

/// The declaration-level rules, one function each; `None` when a required part is missing
/// or did not parse (its error is in `acc`).
pub fn check(decl: &Declaration, acc: &mut Accumulator) -> Option<Checked> {
    family_name_valid(decl, acc);
    let s = sections_once(decl, acc);
    required_sections(decl, &s, acc);
    unknowns_not_empty(&s, acc);
    let bad_names = names_valid_and_unique(&s, acc);
    let names = Names {
        unknowns: s.unknowns(),
        params: s.params,
    };
    path_symbols(&s, &names, acc);
    unknowns_in_path(&s, &bad_names, acc);
    one_condition_per_unknown(&s, &names, acc);
    condition_symbols(&s, &names, acc);
    guesses_for_unknowns(&s, &names, acc);
    constraint_symbols(&s, &names, acc);
    end_symbols(&s, &names, acc);
    checked(decl, &s)
}

/// The family's type name is not a primitive type.
fn family_name_valid(decl: &Declaration, acc: &mut Accumulator) {
    if let Some(e) = type_name_error(&decl.header.name) {
        acc.push(e);
    }
}

/// Each section at most once; the sections by name.
fn sections_once<'a>(decl: &'a Declaration, acc: &mut Accumulator) -> Sections<'a> {
    let mut s = Sections::default();
    for sec in &decl.sections {
        if matches!(sec.body, SectionBody::Unknown) {
            s.misspelt.push(sec.keyword.to_string());
            continue; // reported by the parser
        }
        let kw = sec.keyword.to_string();
        if s.seen.contains_key(&kw) {
            s.repeated.push(kw.clone());
            acc.push(syn::Error::new(
                sec.keyword.span(),
                format!("duplicate section `{kw}`: each section may appear once"),
            ));
            continue;
        }
        s.seen.insert(kw, &sec.keyword);
        match &sec.body {
            SectionBody::Path(p) => {
                s.path_seen = true;
                s.path = p.as_ref();
            }
            SectionBody::Unknowns(u) => s.unknowns = Some(u),
            SectionBody::Params(p) => s.params = p,
            SectionBody::Fit(c) => s.fit = Some((&sec.keyword, c)),
            SectionBody::Guess(g) => s.guess = Some((&sec.keyword, g)),
            SectionBody::Require(r) => s.require = r,
            SectionBody::End(e) => {
                s.end_seen = true;
                s.end = e.as_ref();
            }
            SectionBody::Unknown => {}
        }
    }
    s
}

/// `path`, `unknowns` and `fit` are present; one that was only misspelt is reported once,
/// as the misspelling.
fn required_sections(decl: &Declaration, s: &Sections, acc: &mut Accumulator) {
    let name = &decl.header.name;
    for (section, present, example) in [
        ("path", s.path_seen, "the path, e.g. `path: y = a*x^2 + b,`"),
        (
            "unknowns",
            s.unknowns.is_some(),
            "the coefficients fitted at touch-down, e.g. `unknowns: a, b,`",
        ),
        (
            "fit",
            s.fit.is_some(),
            "one boundary condition per unknown, e.g. `fit: position, velocity,`",
        ),
    ] {
        if !present && !s.misspelt.iter().any(|m| crate::parse::similar(section, m)) {
            acc.push(syn::Error::new(
                name.span(),
                format!("missing section `{section}:` in family `{name}` ({example})"),
            ));
        }
    }
}

/// `unknowns:` names at least one coefficient.
fn unknowns_not_empty(s: &Sections, acc: &mut Accumulator) {
    if let Some(u) = s.unknowns
        && u.is_empty()
    {
        let kw = s.seen.get("unknowns").expect("section seen");
        acc.push(syn::Error::new(
            kw.span(),
            "expected at least one unknown coefficient after `unknowns:`",
        ));
    }
}

/// Unknown and parameter names are valid, not reserved and unique across both; the names
/// refused as invalid or reserved.
fn names_valid_and_unique(s: &Sections, acc: &mut Accumulator) -> Vec<String> {
    let mut declared: HashMap<String, &'static str> = HashMap::new();
    let mut bad_names: Vec<String> = Vec::new();
    let named = s
        .unknowns()
        .iter()
        .map(|u| (u, "an unknown"))
        .chain(s.params.iter().map(|p| (&p.name, "a parameter")));
    for (id, role) in named {
        let name = id.to_string();
        if let Some(e) = name_error(id, role) {
            acc.push(e);
            bad_names.push(name.clone());
        } else if let Some(prev) = declared.get(&name) {
            acc.push(syn::Error::new(
                id.span(),
                format!("duplicate name `{name}`: already declared as {prev}"),
            ));
        }
        declared.entry(name).or_insert(role);
    }
    bad_names
}

/// The path uses `x`, the unknowns, the parameters and the functions only.
fn path_symbols(s: &Sections, names: &Names, acc: &mut Accumulator) {
    // Without an `unknowns:` section every coefficient would be reported: skip.
    if let Some(p) = s.path
        && s.unknowns.is_some()
    {
        check_expr(&p.expr, Ctx::Path, names, acc);
    }
}

/// Every unknown occurs in the path (else no condition could determine it).
fn unknowns_in_path(s: &Sections, bad_names: &[String], acc: &mut Accumulator) {
    let Some(p) = s.path else { return };
    let mut used = Vec::new();
    p.expr.visit(&mut |e| {
        if let ExprKind::Var(id) = &e.kind {
            used.push(id.to_string());
        }
    });
    for u in s.unknowns() {
        if !used.iter().any(|v| u == v) && !bad_names.iter().any(|b| u == b) {
            acc.push(syn::Error::new(
                u.span(),
                format!(
                    "unknown `{u}` does not occur in the path `y = {}`: no condition could determine it",
                    p.text
                ),
            ));
        }
    }
}

/// `fit:` has one condition per unknown (not judged when either section is repeated).
fn one_condition_per_unknown(s: &Sections, names: &Names, acc: &mut Accumulator) {
    let Some((kw, conds)) = s.fit else { return };
    let unknowns = s.unknowns();
    let split = s.repeated.iter().any(|r| r == "fit" || r == "unknowns");
    if !split && !unknowns.is_empty() && conds.len() != unknowns.len() {
        acc.push(syn::Error::new(
            kw.span(),
            format!(
                "expected {} boundary condition{} in `fit:`, one per unknown ({}); found {}",
                unknowns.len(),
                if unknowns.len() == 1 { "" } else { "s" },
                names.list_unknowns(),
                conds.len()
            ),
        ));
    }
}

/// The equations of `fit:` use the touch-down, the unknowns, the parameters, the functions
/// and the path at a point.
fn condition_symbols(s: &Sections, names: &Names, acc: &mut Accumulator) {
    let Some((_, conds)) = s.fit else { return };
    for c in conds.iter().flatten() {
        if let Condition::Equation { lhs, rhs } = c {
            check_expr(lhs, Ctx::Condition, names, acc);
            check_expr(rhs, Ctx::Condition, names, acc);
        }
    }
}

/// Guesses are for unknowns only, once each, in the touch-down and the parameters.
fn guesses_for_unknowns(s: &Sections, names: &Names, acc: &mut Accumulator) {
    let Some((_, gs)) = s.guess else { return };
    let mut seen: Vec<String> = Vec::new();
    for g in gs {
        let name = g.name.to_string();
        if !names.is_unknown(&name) {
            acc.push(syn::Error::new(
                g.name.span(),
                format!(
                    "`{name}` is not an unknown: `guess:` gives initial values for the unknowns ({})",
                    names.list_unknowns()
                ),
            ));
        } else if seen.contains(&name) {
            acc.push(syn::Error::new(
                g.name.span(),
                format!("duplicate guess for `{name}`"),
            ));
        } else {
            seen.push(name);
        }
        check_expr(&g.expr, Ctx::Guess, names, acc);
    }
}

/// Constraints use the touch-down, the unknowns, the parameters and the functions.
fn constraint_symbols(s: &Sections, names: &Names, acc: &mut Accumulator) {
    for c in s.require {
        check_expr(&c.lhs, Ctx::Require, names, acc);
        check_expr(&c.rhs, Ctx::Require, names, acc);
    }
}

/// An end `x = <expression>` uses the touch-down, the parameters and the functions (the
/// fit evaluates it, before the stance exists: no unknowns, no `x`, no path evaluations).
fn end_symbols(s: &Sections, names: &Names, acc: &mut Accumulator) {
    if let Some(EndDecl::AtExpr(e)) = s.end {
        check_expr(e, Ctx::End, names, acc);
    }
}

/// The checked declaration, when every required part is present and parsed.
fn checked(decl: &Declaration, s: &Sections) -> Option<Checked> {
    if s.end_seen && s.end.is_none() {
        return None; // unparsable, reported
    }
    let path = s.path?;
    let (fit_kw, conds) = s.fit?;
    let unknowns = s.unknowns?;
    let conditions = conds.iter().cloned().collect::<Option<Vec<Condition>>>()?;
    Some(Checked {
        header: decl.header.clone(),
        path: path.expr.clone(),
        path_text: path.text.clone(),
        unknowns: unknowns.to_vec(),
        params: s.params.to_vec(),
        fit_kw: fit_kw.clone(),
        conditions,
        guess_kw: s.guess.map(|(kw, _)| kw.clone()),
        guess: s.guess.map(|(_, g)| g.to_vec()).unwrap_or_default(),
        require: s.require.to_vec(),
        end: s.end.cloned(),
    })
}

/// Why `id` cannot name an unknown or parameter (`role`), if it cannot.
fn name_error(id: &Ident, role: &str) -> Option<syn::Error> {
    let s = id.to_string();
    if let Some(raw) = s.strip_prefix("r#") {
        return Some(syn::Error::new(
            id.span(),
            format!(
                "raw identifier `{s}` cannot name {role}: choose a name that is not a keyword, not `{raw}`"
            ),
        ));
    }
    let ts: TokenStream = TokenTree::Ident(id.clone()).into();
    if syn::parse2::<syn::Ident>(ts).is_err() {
        return Some(syn::Error::new(
            id.span(),
            format!("`{s}` is a Rust keyword and cannot name {role}"),
        ));
    }
    let why = RESERVED
        .iter()
        .find(|(r, _)| *r == s)
        .map(|(_, why)| *why)
        .or_else(|| Func::from_name(&s).map(|_| "a function"))
        .or_else(|| {
            DERIVATIVES
                .contains(&s.as_str())
                .then_some("a path derivative")
        });
    if let Some(why) = why {
        return Some(syn::Error::new(
            id.span(),
            format!("`{s}` is reserved ({why}) and cannot name {role}; choose another name"),
        ));
    }
    if s.starts_with("__pmb") {
        return Some(syn::Error::new(
            id.span(),
            format!(
                "names starting with `__pmb` are reserved for generated code and cannot name {role}"
            ),
        ));
    }
    None
}

fn check_expr(e: &Expr, ctx: Ctx, names: &Names, acc: &mut Accumulator) {
    match &e.kind {
        ExprKind::Num { .. } => {}
        ExprKind::Var(id) => {
            if let Some(msg) = symbol_error(&id.to_string(), ctx, names) {
                acc.push(syn::Error::new(id.span(), msg));
            }
        }
        ExprKind::Neg(a) | ExprKind::Paren(a) => check_expr(a, ctx, names, acc),
        ExprKind::Pow { base, .. } => check_expr(base, ctx, names, acc),
        ExprKind::Sum(first, rest) => {
            check_expr(first, ctx, names, acc);
            for (_, t) in rest {
                check_expr(t, ctx, names, acc);
            }
        }
        ExprKind::Product(first, rest) => {
            check_expr(first, ctx, names, acc);
            for (_, t) in rest {
                check_expr(t, ctx, names, acc);
            }
        }
        ExprKind::Call { func, callee, args } => {
            let f = func.to_string();
            let allowed = match callee {
                Callee::Func(_) => Some(ctx),
                Callee::Deriv(_) if ctx == Ctx::Condition => Some(Ctx::Point),
                Callee::Deriv(_) | Callee::Other => None,
            };
            if let Some(inner) = allowed {
                if args.len() != 1 {
                    acc.push(e.sp.error(format!("`{f}` takes one argument, found {}", args.len())));
                }
                for a in args {
                    check_expr(a, inner, names, acc);
                }
            } else {
                acc.push(syn::Error::new(
                    func.span(),
                    function_error(&f, *callee, ctx),
                ));
            }
        }
    }
}

fn function_error(f: &str, callee: Callee, ctx: Ctx) -> String {
    let supported = Func::list();
    let hint = match f {
        "tan" => " (write sin(u)/cos(u))",
        "abs" => " (a path must be smooth; abs is not differentiable at 0)",
        "pow" | "powi" | "powf" => " (write powers as `u^n` with an integer n)",
        "log" | "log10" | "log2" => " (the natural logarithm is `ln`)",
        "atan2" | "atan" | "asin" | "acos" => " (no inverse trigonometric functions)",
        _ => "",
    };
    if let Callee::Deriv(_) = callee {
        let place = match ctx {
            Ctx::Point => "inside the point of another path evaluation",
            Ctx::Path => "in the path itself",
            Ctx::Guess => "in a guess",
            Ctx::Require => "in a constraint",
            Ctx::End => "in the stance end",
            Ctx::Condition => unreachable!("allowed in conditions"),
        };
        return format!(
            "`{f}(..)` cannot be used {place}: the path and its derivatives y, dy, d2y, d3y, d4y at a point are available in `fit:` conditions only"
        );
    }
    match ctx {
        Ctx::Condition => format!(
            "unsupported function `{f}`{hint}: supported functions are {supported}, and the path derivatives y, dy, d2y, d3y, d4y at a point"
        ),
        _ => format!("unsupported function `{f}`{hint}: supported functions are {supported}"),
    }
}

fn symbol_error(s: &str, ctx: Ctx, names: &Names) -> Option<String> {
    let is_td = TOUCHDOWN.contains(&s);
    let ok = match ctx {
        Ctx::Path => s == "x" || names.is_unknown(s) || names.is_param(s),
        Ctx::Condition | Ctx::Require => is_td || names.is_param(s) || names.is_unknown(s),
        Ctx::Point | Ctx::Guess | Ctx::End => is_td || names.is_param(s),
    };
    if ok {
        return None;
    }
    let (where_, allowed) = match ctx {
        Ctx::Path => (
            "the path",
            format!(
                "`x`, the unknowns ({}) and the parameters ({})",
                names.list_unknowns(),
                names.list_params()
            ),
        ),
        Ctx::Condition => (
            "a condition",
            format!(
                "x0, y0, vx0, vy0, g, the unknowns ({}), the parameters ({}), numbers and y(..), dy(..), d2y(..), d3y(..), d4y(..) at a point",
                names.list_unknowns(),
                names.list_params()
            ),
        ),
        Ctx::Point => (
            "the point of a path evaluation",
            format!(
                "x0, y0, vx0, vy0, g, the parameters ({}) and numbers",
                names.list_params()
            ),
        ),
        Ctx::Guess => (
            "a guess",
            format!(
                "x0, y0, vx0, vy0, g, the parameters ({}) and numbers",
                names.list_params()
            ),
        ),
        Ctx::End => (
            "the stance end `x = ..`",
            format!(
                "x0, y0, vx0, vy0, g, the parameters ({}) and numbers",
                names.list_params()
            ),
        ),
        Ctx::Require => (
            "a constraint",
            format!(
                "x0, y0, vx0, vy0, g, the unknowns ({}), the parameters ({}) and numbers",
                names.list_unknowns(),
                names.list_params()
            ),
        ),
    };
    let hint = match (ctx, s) {
        (Ctx::Path, _) if is_td => {
            format!("; `{s}` is a touch-down quantity, available in `fit:` conditions and guesses")
        }
        (Ctx::Path, "y") => "; the path is `y = <expression in x>`".to_string(),
        (Ctx::Condition, "x") => {
            "; evaluate the path at a point instead, e.g. `y(x0)` or `dy(0)`".to_string()
        }
        (Ctx::Condition, "y") => "; `y` is the path: evaluate it at a point, `y(x0)`".to_string(),
        (Ctx::End, _) if names.is_unknown(s) => {
            format!("; `{s}` is an unknown: the end is computed before the coefficients are fitted")
        }
        (Ctx::Guess | Ctx::Point, _) if names.is_unknown(s) => {
            format!("; `{s}` is an unknown and has no value here")
        }
        _ => String::new(),
    };
    Some(format!(
        "unknown symbol `{s}` in {where_}: it may use {allowed}{hint}"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::quote;

    /// The declaration-level errors of a declaration (no symbolic engine needed).
    fn errors(ts: TokenStream) -> Vec<String> {
        let mut acc = Accumulator::new();
        let d = crate::parse::parse(ts, &mut acc).expect("declaration parses");
        let _ = check(&d, &mut acc);
        match acc.finish() {
            Ok(()) => Vec::new(),
            Err(e) => e.into_iter().map(|e| e.to_string()).collect(),
        }
    }

    fn one(ts: TokenStream) -> String {
        let e = errors(ts);
        assert_eq!(e.len(), 1, "{e:#?}");
        e.into_iter().next().unwrap()
    }

    #[test]
    fn paper_declarations_pass() {
        for ts in [
            quote! { pub TunedQuartic { path: y = a*x^4 + b*x^2 + c, unknowns: a, b, c,
            fit: position, velocity, acceleration, } },
            quote! { pub Circle { path: y = c - sqrt(R^2 - x^2), unknowns: c, R,
            fit: position, velocity,
            guess: c = y0 + 2*sqrt(x0^2 + y0^2), R = 2*sqrt(x0^2 + y0^2),
            require: R > 0, } },
            quote! { pub FreeSextic { path: y = a*x^6 + b*x^4 + c*x^2 + d, unknowns: b, c, d,
            params: a = 0.0, fit: position, velocity, acceleration } },
            quote! { pub Odd { path: y = a*x^3 + b*x + c, unknowns: a, b, c,
            fit: position, velocity, d2y(0) = -g, end: force_zero } },
        ] {
            assert_eq!(errors(ts), Vec::<String>::new());
        }
    }

    #[test]
    fn symbols_in_the_path() {
        let e = one(quote! { pub F { path: y = a*x^2 + q, unknowns: a, fit: position } });
        assert!(e.contains("unknown symbol `q` in the path"), "{e}");
        assert!(e.contains("`x`, the unknowns (a)"), "{e}");
        let e = one(quote! { pub F { path: y = a*x^2 + x0, unknowns: a, fit: position } });
        assert!(e.contains("touch-down quantity"), "{e}");
    }

    #[test]
    fn unknown_not_in_path() {
        let e = one(quote! { pub F { path: y = a*x^2, unknowns: a, b, fit: position, velocity } });
        assert!(
            e.contains("unknown `b` does not occur in the path `y = a*x^2`"),
            "{e}"
        );
    }

    #[test]
    fn counts() {
        let e = one(quote! { pub F { path: y = a*x^2 + b, unknowns: a, b, fit: position } });
        assert!(
            e.contains("expected 2 boundary conditions in `fit:`, one per unknown (a, b); found 1"),
            "{e}"
        );
        let e = one(quote! { pub F { path: y = a*x^2 + b, unknowns: a, b,
        fit: position, velocity, acceleration } });
        assert!(e.contains("found 3"), "{e}");
    }

    #[test]
    fn functions() {
        let e = one(
            quote! { pub F { path: y = a*tan(x) + b, unknowns: a, b, fit: position, velocity } },
        );
        assert!(e.contains("unsupported function `tan`"), "{e}");
        assert!(e.contains("sqrt, sin, cos, exp, ln"), "{e}");
        let e = one(
            quote! { pub F { path: y = a*atan2(x, 1) + b, unknowns: a, b, fit: position, velocity } },
        );
        assert!(e.contains("unsupported function `atan2`"), "{e}");
        let e = one(
            quote! { pub F { path: y = a*sqrt(x, 2) + b, unknowns: a, b, fit: position, velocity } },
        );
        assert!(e.contains("`sqrt` takes one argument, found 2"), "{e}");
        let e = one(
            quote! { pub F { path: y = a*dy(x) + b, unknowns: a, b, fit: position, velocity } },
        );
        assert!(
            e.contains("`dy(..)` cannot be used in the path itself"),
            "{e}"
        );
        let e = one(quote! { pub F { path: y = a*x^2 + b, unknowns: a, b,
        fit: position, dy(y(x0)) = 0 } });
        assert!(e.contains("inside the point"), "{e}");
        let e = one(quote! { pub F { path: y = a*x^2 + b, unknowns: a, b,
        fit: position, abs(x0) = 0 } });
        assert!(e.contains("unsupported function `abs`"), "{e}");
        assert!(e.contains("path derivatives"), "{e}");
    }

    #[test]
    fn conditions_guesses_and_constraints() {
        let e = one(quote! { pub F { path: y = a*x^2 + b, unknowns: a, b,
        fit: position, dy(x) = 0 } });
        assert!(e.contains("unknown symbol `x` in the point"), "{e}");
        let e = one(quote! { pub F { path: y = a*x^2 + b, unknowns: a, b,
        fit: position, x = 0 } });
        assert!(e.contains("`y(x0)` or `dy(0)`"), "{e}");
        let e = errors(quote! { pub F { path: y = a*x^2 + b, unknowns: a, b,
        fit: position, velocity, guess: a = b, k = 1, a = 2, require: q > 0 } });
        assert_eq!(e.len(), 4, "{e:#?}");
        assert!(
            e[0].contains("`b` is an unknown and has no value here"),
            "{}",
            e[0]
        );
        assert!(e[1].contains("`k` is not an unknown"), "{}", e[1]);
        assert!(e[2].contains("duplicate guess for `a`"), "{}", e[2]);
        assert!(
            e[3].contains("unknown symbol `q` in a constraint"),
            "{}",
            e[3]
        );
    }

    #[test]
    fn end_expression_symbols() {
        let base = |end: TokenStream| {
            quote! { pub T { path: y = a*x^3 + b*x^2 + c, unknowns: a, b, c, params: t1 = 0.3,
            fit: position, velocity, y(0) = 1, end: x = #end } }
        };
        assert!(
            errors(base(quote!(
                sqrt(x0 ^ 2 + y0 ^ 2) * sin(t1) + vx0 * g - vy0
            )))
            .is_empty()
        );
        let e = one(base(quote!(a * x0)));
        assert!(e.contains("unknown symbol `a` in the stance end"), "{e}");
        assert!(e.contains("before the coefficients are fitted"), "{e}");
        let e = one(base(quote!(x + 1)));
        assert!(e.contains("unknown symbol `x` in the stance end"), "{e}");
        let e = one(base(quote!(dy(0))));
        assert!(e.contains("cannot be used in the stance end"), "{e}");
        let e = one(base(quote!(tan(t1))));
        assert!(e.contains("unsupported function `tan`"), "{e}");
    }

    #[test]
    fn names() {
        let e =
            one(quote! { pub F { path: y = g*x^2 + b, unknowns: g, b, fit: position, velocity } });
        assert!(
            e.contains("`g` is reserved (gravity) and cannot name an unknown"),
            "{e}"
        );
        let e = one(
            quote! { pub F { path: y = a*x^2 + b, unknowns: a, b, params: x0 = 1,
            fit: position, velocity } },
        );
        assert!(e.contains("`x0` is reserved"), "{e}");
        assert!(e.contains("cannot name a parameter"), "{e}");
        let e = one(quote! { pub F { path: y = a*x^2 + b, unknowns: a, b, a,
        fit: position, velocity, acceleration } });
        assert!(
            e.contains("duplicate name `a`: already declared as an unknown"),
            "{e}"
        );
        let e = one(
            quote! { pub F { path: y = a*x^2 + b, unknowns: a, b, params: a = 1,
            fit: position, velocity } },
        );
        assert!(e.contains("duplicate name `a`"), "{e}");
        let e = one(
            quote! { pub F { path: y = a*x^2 + params, unknowns: a, params,
            fit: position, velocity } },
        );
        assert!(e.contains("a method of the generated family"), "{e}");
        let e = errors(quote! { pub F { path: y = a*x^2 + dy, unknowns: a, dy,
        fit: position, velocity } });
        assert!(e[0].contains("`dy` is reserved"), "{e:#?}");
        let e = one(
            quote! { pub F { path: y = a*x^2 + __pmb_t, unknowns: a, __pmb_t,
            fit: position, velocity } },
        );
        assert!(e.contains("reserved for generated code"), "{e}");
    }

    #[test]
    fn primitive_type_names_are_refused_for_the_family() {
        for name in PRIMITIVE_TYPES {
            let id = proc_macro2::Ident::new(name, proc_macro2::Span::call_site());
            let e = one(quote! { pub #id { path: y = a*x^2 + b, unknowns: a, b,
            fit: position, velocity } });
            assert_eq!(
                e,
                format!(
                    "`{name}` is a primitive type and cannot name a family: the struct would shadow `{name}` where it is declared; choose another name"
                )
            );
        }
        assert!(
            errors(quote! { pub F64 { path: y = a*x^2, unknowns: a, fit: position } }).is_empty()
        );
    }

    #[test]
    fn sections() {
        let e = errors(quote! { pub F { unknowns: a } });
        assert_eq!(e.len(), 2, "{e:#?}");
        assert!(
            e[0].contains("missing section `path:` in family `F`"),
            "{}",
            e[0]
        );
        assert!(e[1].contains("missing section `fit:`"), "{}", e[1]);
        let e =
            one(quote! { pub F { path: y = a*x^2, unknowns: a, fit: position, fit: velocity } });
        assert!(e.contains("duplicate section `fit`"), "{e}");
        let e =
            one(quote! { pub F { path: y = a*x^2, unknowns: a, fit: position, fitt: velocity } });
        assert!(
            e.contains("unknown section `fitt` (did you mean `fit`?)"),
            "{e}"
        );
        let e = errors(quote! { pub F { path: y = a*x^2, unknowns: , fit: position } });
        assert_eq!(e.len(), 2, "{e:#?}");
        assert!(e[0].contains("at least one unknown"), "{e:#?}");
    }

    #[test]
    fn all_errors_at_once() {
        let e = errors(quote! { pub F {
            path: y = a*x^2 + q + tan(x),
            unknowns: a, b, g,
            params: a = 1,
            fit: position,
            colour: red,
        } });
        assert_eq!(e.len(), 7, "{e:#?}");
    }
}
