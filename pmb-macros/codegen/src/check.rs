//! Rules across the declaration (docs/design.md "The data's way through": `check`, every error at
//! once, each pointing at the user's tokens).
//!
//! [`check`] applies the rules that need only the declaration (sections, names, symbols,
//! functions, counts); [`check_plan`] the ones that need the symbolic plan (linearity and the
//! guess, evenness and the stance end, whether the conditions determine the unknowns).

use crate::parse::{
    Condition, Constraint, Declaration, EndDecl, Expr, ExprKind, GuessDecl, ParamDecl, SectionBody,
};
use crate::plan::Plan;
use proc_macro2::{Ident, TokenStream, TokenTree};
use quote::ToTokens;
use std::collections::HashMap;

/// Collects every error of a declaration (serde_derive's `Ctxt`).
#[derive(Default)]
pub struct Errors {
    errors: Vec<syn::Error>,
}

impl Errors {
    pub fn new() -> Self {
        Errors::default()
    }

    pub fn push(&mut self, e: syn::Error) {
        self.errors.push(e);
    }

    pub fn is_empty(&self) -> bool {
        self.errors.is_empty()
    }

    pub fn len(&self) -> usize {
        self.errors.len()
    }

    /// All errors combined into one, or `Ok` when there are none.
    pub fn finish(self) -> syn::Result<()> {
        let mut it = self.errors.into_iter();
        match it.next() {
            None => Ok(()),
            Some(mut first) => {
                for e in it {
                    first.combine(e);
                }
                Err(first)
            }
        }
    }
}

/// The functions an expression may call.
pub const FUNCTIONS: &[&str] = &["sqrt", "sin", "cos", "exp", "ln"];
/// The path and its derivatives at a point, usable in `fit:` conditions.
pub const DERIVATIVES: &[&str] = &["y", "dy", "d2y", "d3y", "d4y"];
/// The touch-down quantities and gravity, usable in conditions, guesses and constraints.
pub const TOUCHDOWN: &[&str] = &["x0", "y0", "vx0", "vy0", "g"];

/// Names a parameter or unknown may not take, and why.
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
    ("sqrt", "a function"),
    ("sin", "a function"),
    ("cos", "a function"),
    ("exp", "a function"),
    ("ln", "a function"),
    ("dy", "a path derivative"),
    ("d2y", "a path derivative"),
    ("d3y", "a path derivative"),
    ("d4y", "a path derivative"),
    ("fit", "a method of the generated family"),
    ("coefficients", "a method of the generated family"),
    ("params", "a method of the generated family"),
    ("path", "a method of the generated family"),
    ("dynamics", "a method of the generated family"),
    ("dynamics_partials", "a method of the generated family"),
    ("coef_partials", "a method of the generated family"),
    ("residuals", "a method of the generated family"),
    ("coef_sensitivity", "a method of the generated family"),
    ("default_params", "a method of the generated family"),
    ("from_parts", "a method of the generated family"),
];

/// How the stance ends, after defaults.
#[derive(Clone, Debug)]
pub enum End {
    /// At the mirror point; `Some` when declared explicitly.
    Mirror(Option<Ident>),
    ForceZero,
    AtX(f64),
}

/// A declaration that passed the declaration-level rules.
#[derive(Clone, Debug)]
pub struct Checked {
    /// The outer attributes as written (doc comments among them).
    pub attrs: Vec<TokenStream>,
    /// Whether a doc comment is among them.
    pub has_doc: bool,
    pub vis: TokenStream,
    pub name: Ident,
    pub path: Expr,
    pub path_text: String,
    pub unknowns: Vec<Ident>,
    pub params: Vec<ParamDecl>,
    pub fit_kw: Ident,
    pub conditions: Vec<Condition>,
    pub guess_kw: Option<Ident>,
    pub guess: Vec<GuessDecl>,
    pub require: Vec<Constraint>,
    pub end: End,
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

/// The declaration-level rules; `None` when a required part is missing or unparsable.
pub fn check(decl: &Declaration, errs: &mut Errors) -> Option<Checked> {
    for e in &decl.errors {
        errs.push(e.clone());
    }
    // Sections: each at most once.
    let mut seen: HashMap<String, &Ident> = HashMap::new();
    let mut path = None;
    let mut path_seen = false;
    let mut unknowns: Option<&Vec<Ident>> = None;
    let mut params: &[ParamDecl] = &[];
    let mut fit: Option<(&Ident, &Vec<Option<Condition>>)> = None;
    let mut guess: Option<(&Ident, &Vec<GuessDecl>)> = None;
    let mut require: &[Constraint] = &[];
    let mut end_decl: Option<&EndDecl> = None;
    let mut end_seen = false;
    let mut misspelt: Vec<String> = Vec::new();
    let mut repeated: Vec<String> = Vec::new();
    for s in &decl.sections {
        if matches!(s.body, SectionBody::Unknown) {
            misspelt.push(s.keyword.to_string());
            continue; // reported by the parser
        }
        let kw = s.keyword.to_string();
        if seen.contains_key(&kw) {
            repeated.push(kw.clone());
            errs.push(syn::Error::new(
                s.keyword.span(),
                format!("duplicate section `{kw}`: each section may appear once"),
            ));
            continue;
        }
        seen.insert(kw, &s.keyword);
        match &s.body {
            SectionBody::Path(p) => {
                path_seen = true;
                path = p.as_ref();
            }
            SectionBody::Unknowns(u) => unknowns = Some(u),
            SectionBody::Params(p) => params = p,
            SectionBody::Fit(c) => fit = Some((&s.keyword, c)),
            SectionBody::Guess(g) => guess = Some((&s.keyword, g)),
            SectionBody::Require(r) => require = r,
            SectionBody::End(e) => {
                end_seen = true;
                end_decl = e.as_ref();
            }
            SectionBody::Unknown => {}
        }
    }
    // A missing section that was only misspelt is reported once, as the misspelling.
    for (name, present, example) in [
        ("path", path_seen, "the path, e.g. `path: y = a*x^2 + b,`"),
        (
            "unknowns",
            unknowns.is_some(),
            "the coefficients fitted at touch-down, e.g. `unknowns: a, b,`",
        ),
        (
            "fit",
            fit.is_some(),
            "one boundary condition per unknown, e.g. `fit: position, velocity,`",
        ),
    ] {
        if !present && !misspelt.iter().any(|m| crate::parse::similar(name, m)) {
            errs.push(syn::Error::new(
                decl.name.span(),
                format!(
                    "missing section `{name}:` in family `{}` ({example})",
                    decl.name
                ),
            ));
        }
    }
    let empty = Vec::new();
    let unknowns_list = unknowns.unwrap_or(&empty);
    if let Some(u) = unknowns
        && u.is_empty()
    {
        let kw = seen.get("unknowns").expect("section seen");
        errs.push(syn::Error::new(
            kw.span(),
            "expected at least one unknown coefficient after `unknowns:`",
        ));
    }

    // Names: valid, not reserved, unique across unknowns and parameters.
    let mut declared: HashMap<String, &'static str> = HashMap::new();
    let mut bad_names: Vec<String> = Vec::new();
    let named = unknowns_list
        .iter()
        .map(|u| (u, "an unknown"))
        .chain(params.iter().map(|p| (&p.name, "a parameter")));
    for (id, role) in named {
        let s = id.to_string();
        if let Some(e) = name_error(id, role) {
            errs.push(e);
            bad_names.push(s.clone());
        } else if let Some(prev) = declared.get(&s) {
            errs.push(syn::Error::new(
                id.span(),
                format!("duplicate name `{s}`: already declared as {prev}"),
            ));
        }
        declared.entry(s).or_insert(role);
    }

    let names = Names {
        unknowns: unknowns_list,
        params,
    };

    // The path: symbols and functions; every unknown must occur in it.
    if let Some(p) = path {
        // Without an `unknowns:` section every coefficient would be reported: skip.
        if unknowns.is_some() {
            check_expr(&p.expr, Ctx::Path, &names, errs);
        }
        let mut used = Vec::new();
        p.expr.visit(&mut |e| {
            if let ExprKind::Var(id) = &e.kind {
                used.push(id.to_string());
            }
        });
        for u in unknowns_list {
            if !used.iter().any(|s| u == s) && !bad_names.iter().any(|s| u == s) {
                errs.push(syn::Error::new(
                    u.span(),
                    format!(
                        "unknown `{u}` does not occur in the path `y = {}`: no condition could determine it",
                        p.text
                    ),
                ));
            }
        }
    }

    // Conditions: one per unknown, symbols and functions.
    let mut conditions = Vec::new();
    if let Some((kw, conds)) = fit {
        let split = repeated.iter().any(|r| r == "fit" || r == "unknowns");
        if !split && !unknowns_list.is_empty() && conds.len() != unknowns_list.len() {
            errs.push(syn::Error::new(
                kw.span(),
                format!(
                    "expected {} boundary condition{} in `fit:`, one per unknown ({}); found {}",
                    unknowns_list.len(),
                    if unknowns_list.len() == 1 { "" } else { "s" },
                    names.list_unknowns(),
                    conds.len()
                ),
            ));
        }
        for c in conds.iter().flatten() {
            if let Condition::Equation { lhs, rhs } = c {
                check_expr(lhs, Ctx::Condition, &names, errs);
                check_expr(rhs, Ctx::Condition, &names, errs);
            }
            conditions.push(c.clone());
        }
    }

    // Guesses: for unknowns only, once each.
    let mut guesses = Vec::new();
    if let Some((_, gs)) = guess {
        let mut seen_guess: Vec<String> = Vec::new();
        for g in gs {
            let s = g.name.to_string();
            if !names.is_unknown(&s) {
                errs.push(syn::Error::new(
                    g.name.span(),
                    format!(
                        "`{s}` is not an unknown: `guess:` gives initial values for the unknowns ({})",
                        names.list_unknowns()
                    ),
                ));
            } else if seen_guess.contains(&s) {
                errs.push(syn::Error::new(
                    g.name.span(),
                    format!("duplicate guess for `{s}`"),
                ));
            } else {
                seen_guess.push(s);
            }
            check_expr(&g.expr, Ctx::Guess, &names, errs);
            guesses.push(g.clone());
        }
    }

    for c in require {
        check_expr(&c.lhs, Ctx::Require, &names, errs);
        check_expr(&c.rhs, Ctx::Require, &names, errs);
    }

    let end = match end_decl {
        None => {
            if end_seen {
                return None; // unparsable, reported
            }
            End::Mirror(None)
        }
        Some(EndDecl::Mirror(id)) => End::Mirror(Some(id.clone())),
        Some(EndDecl::ForceZero(_)) => End::ForceZero,
        Some(EndDecl::AtX(v, _)) => End::AtX(*v),
    };

    let path = path?;
    let (fit_kw, conds) = fit?;
    unknowns?;
    if conds.iter().any(Option::is_none) {
        return None;
    }
    Some(Checked {
        attrs: decl.attrs.iter().map(ToTokens::to_token_stream).collect(),
        has_doc: decl.attrs.iter().any(|a| a.path().is_ident("doc")),
        vis: decl.vis.to_token_stream(),
        name: decl.name.clone(),
        path: path.expr.clone(),
        path_text: path.text.clone(),
        unknowns: unknowns_list.clone(),
        params: params.to_vec(),
        fit_kw: fit_kw.clone(),
        conditions,
        guess_kw: guess.map(|(kw, _)| kw.clone()),
        guess: guesses,
        require: require.to_vec(),
        end,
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
    if let Some((_, why)) = RESERVED.iter().find(|(r, _)| *r == s) {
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

fn check_expr(e: &Expr, ctx: Ctx, names: &Names, errs: &mut Errors) {
    match &e.kind {
        ExprKind::Num { .. } => {}
        ExprKind::Var(id) => {
            if let Some(msg) = symbol_error(&id.to_string(), ctx, names) {
                errs.push(syn::Error::new(id.span(), msg));
            }
        }
        ExprKind::Neg(a) | ExprKind::Paren(a) => check_expr(a, ctx, names, errs),
        ExprKind::Pow { base, .. } => check_expr(base, ctx, names, errs),
        ExprKind::Sum(first, rest) => {
            check_expr(first, ctx, names, errs);
            for (_, t) in rest {
                check_expr(t, ctx, names, errs);
            }
        }
        ExprKind::Product(first, rest) => {
            check_expr(first, ctx, names, errs);
            for (_, t) in rest {
                check_expr(t, ctx, names, errs);
            }
        }
        ExprKind::Call { func, args } => {
            let f = func.to_string();
            let is_fn = FUNCTIONS.contains(&f.as_str());
            let is_deriv = DERIVATIVES.contains(&f.as_str());
            if is_fn || (is_deriv && ctx == Ctx::Condition) {
                if args.len() != 1 {
                    errs.push(
                        e.sp.error(format!("`{f}` takes one argument, found {}", args.len())),
                    );
                }
                let inner = if is_deriv { Ctx::Point } else { ctx };
                for a in args {
                    check_expr(a, inner, names, errs);
                }
            } else {
                errs.push(syn::Error::new(func.span(), function_error(&f, ctx)));
            }
        }
    }
}

fn function_error(f: &str, ctx: Ctx) -> String {
    let supported = FUNCTIONS.join(", ");
    let hint = match f {
        "tan" => " (write sin(u)/cos(u))",
        "abs" => " (a path must be smooth; abs is not differentiable at 0)",
        "pow" | "powi" | "powf" => " (write powers as `u^n` with an integer n)",
        "log" | "log10" | "log2" => " (the natural logarithm is `ln`)",
        "atan2" | "atan" | "asin" | "acos" => " (no inverse trigonometric functions)",
        _ => "",
    };
    if DERIVATIVES.contains(&f) {
        let place = match ctx {
            Ctx::Point => "inside the point of another path evaluation",
            Ctx::Path => "in the path itself",
            Ctx::Guess => "in a guess",
            Ctx::Require => "in a constraint",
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
        Ctx::Point | Ctx::Guess => is_td || names.is_param(s),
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
        (Ctx::Guess | Ctx::Point, _) if names.is_unknown(s) => {
            format!("; `{s}` is an unknown and has no value here")
        }
        _ => String::new(),
    };
    Some(format!(
        "unknown symbol `{s}` in {where_}: it may use {allowed}{hint}"
    ))
}

/// Deterministic pseudo-random numbers in [0, 1) (SplitMix64).
pub(crate) struct Samples(u64);

impl Samples {
    pub(crate) fn new(seed: u64) -> Self {
        Samples(seed)
    }
    pub(crate) fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Numerical rank of a square matrix after row equilibration (relative pivot tolerance).
pub(crate) fn rank(mut a: Vec<Vec<f64>>) -> usize {
    let n = a.len();
    for row in &mut a {
        let s = row.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if s > 0.0 {
            for v in row.iter_mut() {
                *v /= s;
            }
        }
    }
    let cols = a.first().map_or(0, Vec::len);
    let mut r = 0;
    for c in 0..cols {
        if r == n {
            break;
        }
        let piv = (r..n)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .expect("rows left");
        if a[piv][c].abs() <= 1e-9 {
            continue;
        }
        a.swap(r, piv);
        let (top, below) = a.split_at_mut(r + 1);
        let pivot_row = &top[r];
        for row in below {
            let f = row[c] / pivot_row[c];
            for (v, p) in row[c..].iter_mut().zip(&pivot_row[c..]) {
                *v -= f * p;
            }
        }
        r += 1;
    }
    r
}

/// Number of sample touch-downs the rank test evaluates.
pub const RANK_SAMPLES: usize = 8;

/// The rules that need the symbolic plan.
pub fn check_plan(c: &Checked, plan: &Plan, errs: &mut Errors) {
    // Evenness against the declared end.
    if !plan.even {
        match &c.end {
            End::Mirror(None) => errs.push(c.path.sp.error(format!(
                "the path `y = {}` is not even in x (p(-x) != p(x)), so stance cannot end at the mirror point x = -x0: declare `end: force_zero` or `end: x = <number>`",
                c.path_text
            ))),
            End::Mirror(Some(id)) => errs.push(syn::Error::new(
                id.span(),
                format!(
                    "`end: mirror` needs a path even in x, but `y = {}` is not (p(-x) != p(x)): declare `end: force_zero` or `end: x = <number>`",
                    c.path_text
                ),
            )),
            End::ForceZero | End::AtX(_) => {}
        }
    }
    // Newton needs a guess for every unknown.
    let names: Vec<String> = c.unknowns.iter().map(ToString::to_string).collect();
    let mut guess_ok = true;
    if !plan.linear {
        match &c.guess_kw {
            None => {
                guess_ok = false;
                let example: Vec<String> = names.iter().map(|n| format!("{n} = ...")).collect();
                errs.push(syn::Error::new(
                    c.fit_kw.span(),
                    format!(
                        "the conditions are not linear in the unknowns ({}), so they are solved by Newton's method from an initial guess: declare `guess: {}` (expressions in x0, y0, vx0, vy0, g and the parameters)",
                        names.join(", "),
                        example.join(", ")
                    ),
                ));
            }
            Some(kw) => {
                let missing: Vec<&String> = names
                    .iter()
                    .filter(|n| !c.guess.iter().any(|g| g.name == n.as_str()))
                    .collect();
                if !missing.is_empty() {
                    guess_ok = false;
                    errs.push(syn::Error::new(
                        kw.span(),
                        format!(
                            "missing initial guess for {}: the conditions are not linear, so Newton's method needs a guess for every unknown ({})",
                            missing
                                .iter()
                                .map(|s| format!("`{s}`"))
                                .collect::<Vec<_>>()
                                .join(", "),
                            names.join(", ")
                        ),
                    ));
                }
            }
        }
    }
    if !guess_ok || plan.residuals.len() != plan.unknowns.len() {
        return;
    }
    // Do the conditions determine the unknowns? Rank of dR/dcoef at sample touch-downs.
    let n = plan.unknowns.len();
    let mut rng = Samples::new(0x5EED_0F7E_57AB_CDEF);
    let mut finite = 0;
    let mut best = 0;
    for _ in 0..RANK_SAMPLES {
        let mut env = plan.base_env();
        env.insert("x0".into(), -0.6 + 0.5 * rng.next_f64());
        env.insert("y0".into(), 0.7 + 0.25 * rng.next_f64());
        env.insert("vx0".into(), 1.0 + 4.0 * rng.next_f64());
        env.insert("vy0".into(), -1.5 + 1.4 * rng.next_f64());
        env.insert("g".into(), 9.81);
        for (i, u) in plan.unknowns.iter().enumerate() {
            let v = match &plan.guess {
                Some(g) if !plan.linear => plan.graph.eval(g[i], &env),
                _ => 0.3 + 0.1 * i as f64,
            };
            env.insert(u.clone(), v);
        }
        let j: Vec<Vec<f64>> = plan
            .jacobian
            .iter()
            .map(|row| row.iter().map(|&e| plan.graph.eval(e, &env)).collect())
            .collect();
        if !j.iter().flatten().all(|v| v.is_finite()) {
            continue;
        }
        finite += 1;
        best = best.max(rank(j));
        if best == n {
            return;
        }
    }
    if finite == 0 {
        return; // cannot be decided here; the run-time fit reports it
    }
    let mut why = String::new();
    'dup: for k in 0..plan.residuals.len() {
        for l in k + 1..plan.residuals.len() {
            if plan.residuals[k] == plan.residuals[l] {
                why = format!(": conditions {} and {} are the same", k + 1, l + 1);
                break 'dup;
            }
        }
    }
    if why.is_empty()
        && let Some(k) = plan
            .jacobian
            .iter()
            .position(|row| row.iter().all(|&e| plan.graph.as_const(e) == Some(0.0)))
    {
        why = format!(": condition {} does not involve the unknowns", k + 1);
    }
    if why.is_empty() {
        why = ": some conditions depend on the others".to_string();
    }
    errs.push(syn::Error::new(
        c.fit_kw.span(),
        format!(
            "the boundary conditions do not determine the unknowns ({}): their Jacobian in the unknowns is singular (rank {best} of {n}) at every sample touch-down{why}",
            names.join(", ")
        ),
    ));
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::quote;

    /// The declaration-level errors of a declaration (no symbolic engine needed).
    fn errors(ts: TokenStream) -> Vec<String> {
        let d: Declaration = syn::parse2(ts).expect("declaration parses");
        let mut errs = Errors::new();
        let _ = check(&d, &mut errs);
        match errs.finish() {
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

    #[test]
    fn rank_of_small_matrices() {
        assert_eq!(rank(vec![vec![1.0, 2.0], vec![2.0, 4.0]]), 1);
        assert_eq!(rank(vec![vec![1.0, 2.0], vec![2.0, 4.1]]), 2);
        assert_eq!(rank(vec![vec![0.0, 0.0], vec![0.0, 1e-30]]), 1);
        assert_eq!(
            rank(vec![
                vec![1e-8, 1.0, 0.0],
                vec![1.0, 0.0, 0.0],
                vec![0.0, 0.0, 5.0]
            ]),
            3
        );
    }
}
