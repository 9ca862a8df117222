//! Tokens -> declaration (docs/design.md "The data's way through": `parse`, spans kept).
//!
//! The declaration body is split into sections (`name: items,`) and each section's items
//! are parsed on their own, so one malformed item is reported without hiding the others:
//! item errors are collected in [`Declaration::errors`] and `check` adds its own.
//! Expressions use a precedence-climbing parser of their own (not `syn::Expr`, which gives
//! `^` the precedence of XOR): `+ -` < `* /` < unary minus < `^` (tightest, right-assoc).

use proc_macro2::{Delimiter, Ident, Literal, Span, TokenStream, TokenTree};
use syn::parse::{Parse, ParseStream};
use syn::{Attribute, Visibility};

/// Deepest nesting of parentheses, calls, unary minus and power chains in one expression.
pub const MAX_DEPTH: usize = 64;

/// Where a piece of the declaration starts and ends in the user's source.
#[derive(Clone, Copy, Debug)]
pub struct Sp {
    pub start: Span,
    pub end: Span,
}

impl Sp {
    pub fn one(span: Span) -> Sp {
        Sp {
            start: span,
            end: span,
        }
    }

    /// From the start of `self` to the end of `other`.
    pub fn to(self, other: Sp) -> Sp {
        Sp {
            start: self.start,
            end: other.end,
        }
    }

    /// An error covering this range.
    pub fn error(self, message: impl std::fmt::Display) -> syn::Error {
        let mut ts = TokenStream::new();
        ts.extend([
            TokenTree::Ident(Ident::new("start", self.start)),
            TokenTree::Ident(Ident::new("end", self.end)),
        ]);
        syn::Error::new_spanned(ts, message)
    }
}

/// One operator of a sum.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AddOp {
    Add,
    Sub,
}

/// One operator of a product.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MulOp {
    Mul,
    Div,
}

/// An expression node with its source range.
#[derive(Clone, Debug)]
pub struct Expr {
    pub kind: ExprKind,
    pub sp: Sp,
}

#[derive(Clone, Debug)]
pub enum ExprKind {
    /// A number literal, with its text as written.
    Num {
        value: f64,
        text: String,
    },
    Var(Ident),
    Neg(Box<Expr>),
    /// `t0 op1 t1 op2 t2 ...` (left to right); the first term carries no operator.
    Sum(Box<Expr>, Vec<(AddOp, Expr)>),
    Product(Box<Expr>, Vec<(MulOp, Expr)>),
    /// `base ^ exp` with the exponent folded to an integer; `exp_text` as written.
    Pow {
        base: Box<Expr>,
        exp: i32,
        exp_text: String,
    },
    /// `name(args)`; which names are allowed is decided by `check`.
    Call {
        func: Ident,
        args: Vec<Expr>,
    },
    /// Parentheses as written (kept for the source text).
    Paren(Box<Expr>),
}

impl Expr {
    /// The expression in a canonical source form: `a*x^4 + b*x^2 + c`.
    pub fn text(&self) -> String {
        let mut s = String::new();
        self.write_text(&mut s);
        s
    }

    fn write_text(&self, s: &mut String) {
        match &self.kind {
            ExprKind::Num { text, .. } => s.push_str(text),
            ExprKind::Var(id) => s.push_str(&id.to_string()),
            ExprKind::Neg(e) => {
                s.push('-');
                e.write_text(s);
            }
            ExprKind::Sum(first, rest) => {
                first.write_text(s);
                for (op, e) in rest {
                    s.push_str(match op {
                        AddOp::Add => " + ",
                        AddOp::Sub => " - ",
                    });
                    e.write_text(s);
                }
            }
            ExprKind::Product(first, rest) => {
                first.write_text(s);
                for (op, e) in rest {
                    s.push(match op {
                        MulOp::Mul => '*',
                        MulOp::Div => '/',
                    });
                    e.write_text(s);
                }
            }
            ExprKind::Pow { base, exp_text, .. } => {
                base.write_text(s);
                s.push('^');
                s.push_str(exp_text);
            }
            ExprKind::Call { func, args } => {
                s.push_str(&func.to_string());
                s.push('(');
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        s.push_str(", ");
                    }
                    a.write_text(s);
                }
                s.push(')');
            }
            ExprKind::Paren(e) => {
                s.push('(');
                e.write_text(s);
                s.push(')');
            }
        }
    }

    /// Fully parenthesised structure, for tests: `((a*(x^4)) + b)`.
    pub fn sexpr(&self) -> String {
        match &self.kind {
            ExprKind::Num { text, .. } => text.clone(),
            ExprKind::Var(id) => id.to_string(),
            ExprKind::Neg(e) => format!("(-{})", e.sexpr()),
            ExprKind::Sum(first, rest) => {
                let mut acc = first.sexpr();
                for (op, e) in rest {
                    let o = if *op == AddOp::Add { "+" } else { "-" };
                    acc = format!("({acc} {o} {})", e.sexpr());
                }
                acc
            }
            ExprKind::Product(first, rest) => {
                let mut acc = first.sexpr();
                for (op, e) in rest {
                    let o = if *op == MulOp::Mul { "*" } else { "/" };
                    acc = format!("({acc}{o}{})", e.sexpr());
                }
                acc
            }
            ExprKind::Pow { base, exp, .. } => format!("({}^{exp})", base.sexpr()),
            ExprKind::Call { func, args } => {
                let a: Vec<String> = args.iter().map(Expr::sexpr).collect();
                format!("{func}({})", a.join(", "))
            }
            ExprKind::Paren(e) => e.sexpr(),
        }
    }

    /// Calls `f` on every node, parents before children.
    pub fn visit<'a>(&'a self, f: &mut dyn FnMut(&'a Expr)) {
        f(self);
        match &self.kind {
            ExprKind::Num { .. } | ExprKind::Var(_) => {}
            ExprKind::Neg(e) | ExprKind::Paren(e) => e.visit(f),
            ExprKind::Pow { base, .. } => base.visit(f),
            ExprKind::Sum(first, rest) => {
                first.visit(f);
                for (_, e) in rest {
                    e.visit(f);
                }
            }
            ExprKind::Product(first, rest) => {
                first.visit(f);
                for (_, e) in rest {
                    e.visit(f);
                }
            }
            ExprKind::Call { args, .. } => {
                for a in args {
                    a.visit(f);
                }
            }
        }
    }
}

/// `y = <expr>`.
#[derive(Clone, Debug)]
pub struct PathDecl {
    pub expr: Expr,
    pub text: String,
}

/// `NAME = <number>` in `params`.
#[derive(Clone, Debug)]
pub struct ParamDecl {
    pub name: Ident,
    pub value: f64,
    pub sp: Sp,
}

/// One boundary condition of `fit`.
#[derive(Clone, Debug)]
pub enum Condition {
    /// `y(x0) = y0`.
    Position(Ident),
    /// `dy(x0) = vy0/vx0`.
    Velocity(Ident),
    /// `d2y(x0) = -g/vx0^2`.
    Acceleration(Ident),
    Equation {
        lhs: Expr,
        rhs: Expr,
    },
}

impl Condition {
    pub fn sp(&self) -> Sp {
        match self {
            Condition::Position(id) | Condition::Velocity(id) | Condition::Acceleration(id) => {
                Sp::one(id.span())
            }
            Condition::Equation { lhs, rhs } => lhs.sp.to(rhs.sp),
        }
    }
}

/// `NAME = <expr>` in `guess`.
#[derive(Clone, Debug)]
pub struct GuessDecl {
    pub name: Ident,
    pub expr: Expr,
}

/// Comparison of a `require` constraint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cmp {
    Gt,
    Ge,
    Lt,
    Le,
}

impl Cmp {
    pub fn text(self) -> &'static str {
        match self {
            Cmp::Gt => ">",
            Cmp::Ge => ">=",
            Cmp::Lt => "<",
            Cmp::Le => "<=",
        }
    }
}

/// `<expr> > <expr>` (or `<`, `>=`, `<=`) in `require`.
#[derive(Clone, Debug)]
pub struct Constraint {
    pub lhs: Expr,
    pub cmp: Cmp,
    pub rhs: Expr,
    /// Source text, e.g. `R > 0`.
    pub text: String,
}

/// How the stance ends, as declared.
#[derive(Clone, Debug)]
pub enum EndDecl {
    Mirror(Ident),
    ForceZero(Ident),
    AtX(f64, Sp),
}

/// A section's parsed items (`None`/missing entries: an item that failed to parse; its
/// error is in [`Declaration::errors`]).
#[derive(Clone, Debug)]
pub enum SectionBody {
    Path(Option<PathDecl>),
    Unknowns(Vec<Ident>),
    Params(Vec<ParamDecl>),
    Fit(Vec<Option<Condition>>),
    Guess(Vec<GuessDecl>),
    Require(Vec<Constraint>),
    End(Option<EndDecl>),
    /// A section name that is not one of the known ones.
    Unknown,
}

#[derive(Clone, Debug)]
pub struct Section {
    pub keyword: Ident,
    pub body: SectionBody,
}

/// The known section names, in the documented order.
pub const SECTIONS: &[&str] = &[
    "path", "unknowns", "params", "fit", "guess", "require", "end",
];

/// One `family!` declaration as written.
#[derive(Debug)]
pub struct Declaration {
    pub attrs: Vec<Attribute>,
    pub vis: Visibility,
    pub name: Ident,
    /// Span of the braces around the body.
    pub body_sp: Sp,
    pub sections: Vec<Section>,
    /// Errors of items that did not parse (the declaration is still usable for checks).
    pub errors: Vec<syn::Error>,
}

impl Parse for Declaration {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let attrs = input.call(Attribute::parse_outer)?;
        let vis: Visibility = input.parse()?;
        let lookahead = input.lookahead1();
        if !lookahead.peek(syn::Ident) {
            return Err(input.error(
                "expected the family's type name, as in `pub TunedQuartic { path: ..., }`",
            ));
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
        let mut errors = Vec::new();
        let sections = parse_sections(&lex(body, 0), body_sp, &mut errors);
        Ok(Declaration {
            attrs,
            vis,
            name,
            body_sp,
            sections,
            errors,
        })
    }
}

// ---------------------------------------------------------------------------------------
// Lexing: proc_macro2 trees -> tokens with multi-character operators joined.

#[derive(Clone, Debug)]
pub(crate) enum Tok {
    Ident(Ident),
    Lit(Literal),
    /// An operator, multi-character ones (`>=`, `==`, `**`, `::`...) joined.
    Op(String, Sp),
    /// `( ... )` (or an invisible group from a `macro_rules!` substitution).
    Paren(Vec<Tok>, Sp),
    /// `[ ... ]` or `{ ... }`: never valid inside an expression.
    Other(char, Sp),
    /// A group nested deeper than [`MAX_DEPTH`] (not lexed; an error where it is used).
    Deep(Sp),
}

impl Tok {
    fn sp(&self) -> Sp {
        match self {
            Tok::Ident(id) => Sp::one(id.span()),
            Tok::Lit(l) => Sp::one(l.span()),
            Tok::Op(_, sp) | Tok::Paren(_, sp) | Tok::Other(_, sp) | Tok::Deep(sp) => *sp,
        }
    }

    /// How the token reads in a message.
    fn describe(&self) -> String {
        match self {
            Tok::Ident(id) => format!("`{id}`"),
            Tok::Lit(l) => format!("`{l}`"),
            Tok::Op(o, _) => format!("`{o}`"),
            Tok::Paren(..) | Tok::Deep(_) => "`(`".to_string(),
            Tok::Other(c, _) => format!("`{c}`"),
        }
    }

    fn is_op(&self, op: &str) -> bool {
        matches!(self, Tok::Op(o, _) if o == op)
    }
}

const JOINED: &[&str] = &[
    "==", "!=", ">=", "<=", "&&", "||", "**", "->", "=>", "<<", ">>", "..", "::", "+=", "-=", "*=",
    "/=", "^=", "%=", "&=", "|=",
];

/// Lexes without recursing deeper than [`MAX_DEPTH`] groups (deeper ones become
/// [`Tok::Deep`], reported by the expression parser where they stand).
pub(crate) fn lex(ts: TokenStream, depth: usize) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::new();
    // Whether the previous token was a punctuation character marked `Joint`.
    let mut joint_prev = false;
    for tt in ts {
        let was_joint = std::mem::replace(&mut joint_prev, false);
        match tt {
            TokenTree::Ident(id) => out.push(Tok::Ident(id)),
            TokenTree::Literal(l) => out.push(Tok::Lit(l)),
            TokenTree::Punct(p) => {
                let c = p.as_char();
                let sp = Sp::one(p.span());
                if was_joint
                    && let Some(Tok::Op(prev, prev_sp)) = out.last_mut()
                    && prev.chars().count() == 1
                {
                    let joined = format!("{prev}{c}");
                    if JOINED.contains(&joined.as_str()) {
                        *prev = joined;
                        prev_sp.end = sp.end;
                        joint_prev = p.spacing() == proc_macro2::Spacing::Joint;
                        continue;
                    }
                }
                out.push(Tok::Op(c.to_string(), sp));
                joint_prev = p.spacing() == proc_macro2::Spacing::Joint;
            }
            TokenTree::Group(g) => {
                let sp = Sp {
                    start: g.span_open(),
                    end: g.span_close(),
                };
                match g.delimiter() {
                    Delimiter::Parenthesis | Delimiter::None => {
                        if depth >= MAX_DEPTH {
                            out.push(Tok::Deep(sp));
                        } else {
                            out.push(Tok::Paren(lex(g.stream(), depth + 1), sp));
                        }
                    }
                    Delimiter::Bracket => out.push(Tok::Other('[', sp)),
                    Delimiter::Brace => out.push(Tok::Other('{', sp)),
                }
            }
        }
    }
    out
}

// ---------------------------------------------------------------------------------------
// Sections and items.

fn is_section_header(toks: &[Tok], i: usize) -> bool {
    matches!(toks.get(i), Some(Tok::Ident(_))) && matches!(toks.get(i + 1), Some(t) if t.is_op(":"))
}

fn parse_sections(toks: &[Tok], body_sp: Sp, errors: &mut Vec<syn::Error>) -> Vec<Section> {
    let mut sections = Vec::new();
    if toks.is_empty() {
        return sections;
    }
    // Section starts: `ident :` at the top level of the body.
    let starts: Vec<usize> = (0..toks.len())
        .filter(|&i| is_section_header(toks, i))
        .collect();
    if starts.first() != Some(&0) {
        let found = &toks[0];
        errors.push(found.sp().error(format!(
            "expected a section such as `path: y = ...,` (sections: {}), found {}",
            SECTIONS.join(", "),
            found.describe()
        )));
    }
    for (k, &s) in starts.iter().enumerate() {
        let end = starts.get(k + 1).copied().unwrap_or(toks.len());
        let Tok::Ident(keyword) = &toks[s] else {
            unreachable!("section header starts with an identifier")
        };
        let mut items_toks = &toks[s + 2..end];
        // All sections but the last must end with a comma before the next name.
        if k + 1 < starts.len() {
            match items_toks.last() {
                Some(t) if t.is_op(",") => {}
                _ => {
                    let Tok::Ident(next) = &toks[end] else {
                        unreachable!()
                    };
                    errors.push(syn::Error::new(
                        next.span(),
                        format!("expected `,` before the next section `{next}:`"),
                    ));
                }
            }
        }
        if let Some(t) = items_toks.last()
            && t.is_op(",")
        {
            items_toks = &items_toks[..items_toks.len() - 1];
        }
        let items = split_items(items_toks, errors);
        let body = parse_section(keyword, &items, body_sp, errors);
        sections.push(Section {
            keyword: keyword.clone(),
            body,
        });
    }
    sections
}

/// Splits at top-level commas; empty items are reported.
fn split_items<'a>(toks: &'a [Tok], errors: &mut Vec<syn::Error>) -> Vec<&'a [Tok]> {
    if toks.is_empty() {
        return Vec::new();
    }
    let mut items = Vec::new();
    let mut start = 0;
    for (i, t) in toks.iter().enumerate() {
        if t.is_op(",") {
            if i == start {
                errors.push(t.sp().error("expected an item before this `,`"));
            } else {
                items.push(&toks[start..i]);
            }
            start = i + 1;
        }
    }
    if start < toks.len() {
        items.push(&toks[start..]);
    }
    items
}

fn items_sp(items: &[Tok]) -> Sp {
    items
        .first()
        .expect("non-empty item")
        .sp()
        .to(items.last().expect("non-empty item").sp())
}

fn parse_section(
    keyword: &Ident,
    items: &[&[Tok]],
    body_sp: Sp,
    errors: &mut Vec<syn::Error>,
) -> SectionBody {
    let _ = body_sp;
    let kw = keyword.to_string();
    let mut collect = |r: syn::Result<()>| {
        if let Err(e) = r {
            errors.push(e);
        }
    };
    match kw.as_str() {
        "path" => {
            if items.is_empty() {
                collect(Err(syn::Error::new(
                    keyword.span(),
                    "expected the path equation after `path:`, as in `path: y = a*x^2 + b,`",
                )));
                return SectionBody::Path(None);
            }
            if items.len() > 1 {
                collect(Err(items_sp(items[1]).error(
                    "expected one path equation `y = <expr>`; found a second item after `,`",
                )));
            }
            match parse_path(items[0]) {
                Ok(p) => SectionBody::Path(Some(p)),
                Err(e) => {
                    collect(Err(e));
                    SectionBody::Path(None)
                }
            }
        }
        "unknowns" => {
            let mut names = Vec::new();
            for item in items {
                match item {
                    [Tok::Ident(id)] => names.push(id.clone()),
                    _ => collect(Err(items_sp(item).error(format!(
                        "expected the name of an unknown coefficient, found {}",
                        describe_item(item)
                    )))),
                }
            }
            SectionBody::Unknowns(names)
        }
        "params" => {
            let mut params = Vec::new();
            for item in items {
                match parse_param(item) {
                    Ok(p) => params.push(p),
                    Err(e) => collect(Err(e)),
                }
            }
            SectionBody::Params(params)
        }
        "fit" => {
            let mut conds = Vec::new();
            for item in items {
                match parse_condition(item) {
                    Ok(c) => conds.push(Some(c)),
                    Err(e) => {
                        collect(Err(e));
                        conds.push(None);
                    }
                }
            }
            SectionBody::Fit(conds)
        }
        "guess" => {
            let mut guesses = Vec::new();
            for item in items {
                match parse_guess(item) {
                    Ok(g) => guesses.push(g),
                    Err(e) => collect(Err(e)),
                }
            }
            SectionBody::Guess(guesses)
        }
        "require" => {
            let mut cons = Vec::new();
            for item in items {
                match parse_constraint(item) {
                    Ok(c) => cons.push(c),
                    Err(e) => collect(Err(e)),
                }
            }
            SectionBody::Require(cons)
        }
        "end" => {
            if items.is_empty() {
                collect(Err(syn::Error::new(
                    keyword.span(),
                    "expected `mirror`, `force_zero` or `x = <number>` after `end:`",
                )));
                return SectionBody::End(None);
            }
            if items.len() > 1 {
                collect(Err(items_sp(items[1]).error(
                    "expected one stance end (`mirror`, `force_zero` or `x = <number>`); found a second item",
                )));
            }
            match parse_end(items[0]) {
                Ok(e) => SectionBody::End(Some(e)),
                Err(e) => {
                    collect(Err(e));
                    SectionBody::End(None)
                }
            }
        }
        _ => {
            let suggestion = SECTIONS
                .iter()
                .find(|s| similar(s, &kw))
                .map(|s| format!(" (did you mean `{s}`?)"))
                .unwrap_or_default();
            collect(Err(syn::Error::new(
                keyword.span(),
                format!(
                    "unknown section `{kw}`{suggestion}: expected one of {}",
                    SECTIONS
                        .iter()
                        .map(|s| format!("`{s}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )));
            SectionBody::Unknown
        }
    }
}

/// Loose similarity for "did you mean" hints (shared prefix or one edit apart).
pub(crate) fn similar(a: &str, b: &str) -> bool {
    if a.chars().count() >= 3 && b.chars().count() >= 3 && a.chars().take(3).eq(b.chars().take(3)) {
        return true;
    }
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
        }
        prev = cur;
    }
    prev[b.len()] <= 1
}

fn describe_item(item: &[Tok]) -> String {
    match item {
        [] => "nothing".to_string(),
        [t] => t.describe(),
        [t, ..] => format!("{} ...", t.describe()),
    }
}

/// Index of the only top-level token satisfying `pred`, or an error naming the item.
fn find_ops(item: &[Tok], pred: impl Fn(&str) -> bool) -> Vec<usize> {
    item.iter()
        .enumerate()
        .filter(|(_, t)| matches!(t, Tok::Op(o, _) if pred(o)))
        .map(|(i, _)| i)
        .collect()
}

fn parse_path(item: &[Tok]) -> syn::Result<PathDecl> {
    match item {
        [Tok::Ident(y), eq, rest @ ..] if y == "y" && eq.is_op("=") => {
            if rest.is_empty() {
                return Err(eq
                    .sp()
                    .error("expected the path expression after `y =`, as in `y = a*x^2 + b`"));
            }
            let expr = parse_expr(rest, eq.sp())?;
            let text = expr.text();
            Ok(PathDecl { expr, text })
        }
        _ => Err(items_sp(item).error(format!(
            "expected the path as `y = <expression in x>`, found {}",
            describe_item(item)
        ))),
    }
}

fn parse_param(item: &[Tok]) -> syn::Result<ParamDecl> {
    match item {
        [Tok::Ident(name), eq, rest @ ..] if eq.is_op("=") => {
            let (neg, num) = match rest {
                [minus, num] if minus.is_op("-") => (true, num),
                [num] => (false, num),
                _ => {
                    let sp = if rest.is_empty() {
                        eq.sp()
                    } else {
                        items_sp(rest)
                    };
                    return Err(sp.error(format!(
                        "expected a number literal as the default of parameter `{name}` (e.g. `{name} = 0.0`), found {}",
                        describe_item(rest)
                    )));
                }
            };
            let Tok::Lit(lit) = num else {
                return Err(num.sp().error(format!(
                    "expected a number literal as the default of parameter `{name}`, found {}",
                    num.describe()
                )));
            };
            let (value, _) = number(lit)?;
            let value = if neg { -value } else { value };
            Ok(ParamDecl {
                name: name.clone(),
                value,
                sp: items_sp(item),
            })
        }
        _ => Err(items_sp(item).error(format!(
            "expected a parameter with its default value, `NAME = <number>`, found {}",
            describe_item(item)
        ))),
    }
}

fn parse_condition(item: &[Tok]) -> syn::Result<Condition> {
    if let [Tok::Ident(id)] = item {
        return match id.to_string().as_str() {
            "position" => Ok(Condition::Position(id.clone())),
            "velocity" => Ok(Condition::Velocity(id.clone())),
            "acceleration" => Ok(Condition::Acceleration(id.clone())),
            other => Err(syn::Error::new(
                id.span(),
                format!(
                    "unknown condition `{other}`: expected `position`, `velocity`, `acceleration` or an equation `<expr> = <expr>`"
                ),
            )),
        };
    }
    let eqs = find_ops(item, |o| o == "=");
    match eqs.as_slice() {
        [i] => {
            let (lhs, rhs) = (&item[..*i], &item[i + 1..]);
            let eq_sp = item[*i].sp();
            if lhs.is_empty() || rhs.is_empty() {
                return Err(eq_sp.error("expected an expression on both sides of `=`"));
            }
            Ok(Condition::Equation {
                lhs: parse_expr(lhs, eq_sp)?,
                rhs: parse_expr(rhs, eq_sp)?,
            })
        }
        [] => {
            if let Some(i) = find_ops(item, |o| o == "==").first() {
                return Err(item[*i].sp().error(
                    "unsupported operator `==`: write a condition with one `=`, as in `dy(0) = 0`",
                ));
            }
            Err(items_sp(item).error(format!(
                "expected `position`, `velocity`, `acceleration` or an equation `<expr> = <expr>`, found {}",
                describe_item(item)
            )))
        }
        [_, second, ..] => Err(item[*second]
            .sp()
            .error("expected one `=` in a condition, found a second one")),
    }
}

fn parse_guess(item: &[Tok]) -> syn::Result<GuessDecl> {
    match item {
        [Tok::Ident(name), eq, rest @ ..] if eq.is_op("=") => {
            if rest.is_empty() {
                return Err(eq
                    .sp()
                    .error(format!("expected the initial guess of `{name}` after `=`")));
            }
            Ok(GuessDecl {
                name: name.clone(),
                expr: parse_expr(rest, eq.sp())?,
            })
        }
        _ => Err(items_sp(item).error(format!(
            "expected an initial guess `UNKNOWN = <expr in x0, y0, vx0, vy0, g, params>`, found {}",
            describe_item(item)
        ))),
    }
}

fn parse_constraint(item: &[Tok]) -> syn::Result<Constraint> {
    let cmps = find_ops(item, |o| matches!(o, ">" | "<" | ">=" | "<="));
    match cmps.as_slice() {
        [i] => {
            let (lhs, rhs) = (&item[..*i], &item[i + 1..]);
            let Tok::Op(op, op_sp) = &item[*i] else {
                unreachable!()
            };
            if lhs.is_empty() || rhs.is_empty() {
                return Err(op_sp.error(format!("expected an expression on both sides of `{op}`")));
            }
            let cmp = match op.as_str() {
                ">" => Cmp::Gt,
                ">=" => Cmp::Ge,
                "<" => Cmp::Lt,
                _ => Cmp::Le,
            };
            let lhs = parse_expr(lhs, *op_sp)?;
            let rhs = parse_expr(rhs, *op_sp)?;
            let text = format!("{} {} {}", lhs.text(), cmp.text(), rhs.text());
            Ok(Constraint {
                lhs,
                cmp,
                rhs,
                text,
            })
        }
        [] => Err(items_sp(item).error(format!(
            "expected a constraint `<expr> > <expr>` (or `<`, `>=`, `<=`), found {}",
            describe_item(item)
        ))),
        [_, second, ..] => Err(item[*second]
            .sp()
            .error("expected one comparison in a constraint, found a second one")),
    }
}

fn parse_end(item: &[Tok]) -> syn::Result<EndDecl> {
    match item {
        [Tok::Ident(id)] if id == "mirror" => Ok(EndDecl::Mirror(id.clone())),
        [Tok::Ident(id)] if id == "force_zero" => Ok(EndDecl::ForceZero(id.clone())),
        [Tok::Ident(x), eq, rest @ ..] if x == "x" && eq.is_op("=") => {
            let sp = items_sp(item);
            let (neg, lit) = match rest {
                [m, Tok::Lit(l)] if m.is_op("-") => (true, l),
                [Tok::Lit(l)] => (false, l),
                _ => {
                    return Err(sp.error(format!(
                        "expected a number literal after `x =` (the horizontal position where stance ends, m), found {}",
                        describe_item(rest)
                    )));
                }
            };
            let (v, _) = number(lit)?;
            Ok(EndDecl::AtX(if neg { -v } else { v }, sp))
        }
        _ => Err(items_sp(item).error(format!(
            "expected the stance end `mirror`, `force_zero` or `x = <number>`, found {}",
            describe_item(item)
        ))),
    }
}

/// A number literal's value and text; suffixes other than `f64` are refused.
fn number(lit: &Literal) -> syn::Result<(f64, String)> {
    match syn::Lit::new(lit.clone()) {
        syn::Lit::Int(i) => {
            if !matches!(i.suffix(), "" | "f64") {
                return Err(syn::Error::new(
                    lit.span(),
                    format!(
                        "unsupported literal suffix `{}`: numbers are f64",
                        i.suffix()
                    ),
                ));
            }
            let digits = i.base10_digits();
            let v: f64 = digits
                .parse()
                .map_err(|_| syn::Error::new(lit.span(), "number literal out of range"))?;
            Ok((v, digits.to_string()))
        }
        syn::Lit::Float(f) => {
            if !matches!(f.suffix(), "" | "f64") {
                return Err(syn::Error::new(
                    lit.span(),
                    format!(
                        "unsupported literal suffix `{}`: numbers are f64",
                        f.suffix()
                    ),
                ));
            }
            let v: f64 = f.base10_parse()?;
            if !v.is_finite() {
                return Err(syn::Error::new(lit.span(), "number literal out of range"));
            }
            let text = f.base10_digits().to_string();
            Ok((v, text))
        }
        _ => Err(syn::Error::new(
            lit.span(),
            format!("expected a number, found the literal `{lit}`"),
        )),
    }
}

// ---------------------------------------------------------------------------------------
// Expressions: precedence climbing.

/// Parses a whole expression; `before` is the token before it (for "expected ..." errors
/// on an empty input).
pub(crate) fn parse_expr(toks: &[Tok], before: Sp) -> syn::Result<Expr> {
    let mut p = ExprParser {
        toks,
        pos: 0,
        last: before,
    };
    let e = p.sum(0)?;
    p.finish()?;
    Ok(e)
}

/// Parses an expression from raw tokens (for tests and tools).
pub fn parse_expr_tokens(ts: TokenStream) -> syn::Result<Expr> {
    let toks = lex(ts, 0);
    parse_expr(&toks, Sp::one(Span::call_site()))
}

struct ExprParser<'a> {
    toks: &'a [Tok],
    pos: usize,
    /// Range of the last consumed token.
    last: Sp,
}

fn too_deep(sp: Sp) -> syn::Error {
    sp.error(format!(
        "expression nested too deeply: at most {MAX_DEPTH} levels of parentheses, calls, unary minus and powers are supported"
    ))
}

fn unsupported_op(op: &str, sp: Sp) -> syn::Error {
    let hint = match op {
        "**" => " (write powers as `x^n`)",
        "==" => " (a condition is written with one `=`, and only in `fit:`)",
        "%" => " (there is no remainder in a path)",
        "&" | "|" | "&&" | "||" | "!" => " (no logical or bitwise operators)",
        _ => "",
    };
    sp.error(format!(
        "unsupported operator `{op}`{hint}: expressions use `+`, `-`, `*`, `/` and `^` with an integer exponent"
    ))
}

impl ExprParser<'_> {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos)
    }

    fn bump(&mut self) -> Option<&Tok> {
        let t = self.toks.get(self.pos)?;
        self.pos += 1;
        self.last = t.sp();
        Some(t)
    }

    fn peek_op(&self, op: &str) -> bool {
        self.peek().is_some_and(|t| t.is_op(op))
    }

    /// After a complete expression: anything left is an error.
    fn finish(&self) -> syn::Result<()> {
        match self.peek() {
            None => Ok(()),
            Some(Tok::Op(o, sp)) => Err(unsupported_op(o, *sp)),
            Some(Tok::Deep(sp)) => Err(too_deep(*sp)),
            Some(Tok::Other(c, sp)) => Err(sp.error(format!(
                "unexpected `{c}`: group expressions with parentheses `( ... )`"
            ))),
            Some(t) => Err(t.sp().error(format!(
                "expected an operator (`+`, `-`, `*`, `/`, `^`) between terms, found {}",
                t.describe()
            ))),
        }
    }

    fn sum(&mut self, depth: usize) -> syn::Result<Expr> {
        let first = self.product(depth)?;
        let mut rest = Vec::new();
        loop {
            let op = if self.peek_op("+") {
                AddOp::Add
            } else if self.peek_op("-") {
                AddOp::Sub
            } else {
                break;
            };
            self.bump();
            rest.push((op, self.product(depth)?));
        }
        if rest.is_empty() {
            return Ok(first);
        }
        let sp = first.sp.to(rest.last().expect("non-empty").1.sp);
        Ok(Expr {
            kind: ExprKind::Sum(Box::new(first), rest),
            sp,
        })
    }

    fn product(&mut self, depth: usize) -> syn::Result<Expr> {
        let first = self.unary(depth)?;
        let mut rest = Vec::new();
        loop {
            let op = if self.peek_op("*") {
                MulOp::Mul
            } else if self.peek_op("/") {
                MulOp::Div
            } else {
                break;
            };
            let op_sp = self.bump().expect("peeked").sp();
            if op == MulOp::Mul
                && let Some(t) = self.peek()
                && t.is_op("*")
            {
                return Err(op_sp
                    .to(t.sp())
                    .error("unsupported operator `**`: write powers as `x^n`"));
            }
            rest.push((op, self.unary(depth)?));
        }
        if rest.is_empty() {
            return Ok(first);
        }
        let sp = first.sp.to(rest.last().expect("non-empty").1.sp);
        Ok(Expr {
            kind: ExprKind::Product(Box::new(first), rest),
            sp,
        })
    }

    fn unary(&mut self, depth: usize) -> syn::Result<Expr> {
        if self.peek_op("-") {
            let minus = self.bump().expect("peeked").sp();
            if depth + 1 > MAX_DEPTH {
                return Err(too_deep(minus));
            }
            let e = self.unary(depth + 1)?;
            let sp = minus.to(e.sp);
            return Ok(Expr {
                kind: ExprKind::Neg(Box::new(e)),
                sp,
            });
        }
        if self.peek_op("+") {
            let plus = self.peek().expect("peeked").sp();
            return Err(plus.error("unexpected unary `+`: write the term without it"));
        }
        self.power(depth)
    }

    fn power(&mut self, depth: usize) -> syn::Result<Expr> {
        let base = self.atom(depth)?;
        if !self.peek_op("^") {
            return Ok(base);
        }
        let caret = self.bump().expect("peeked").sp();
        if depth + 1 > MAX_DEPTH {
            return Err(too_deep(caret));
        }
        let (exp, exp_text, exp_sp) = self.exponent(depth + 1, caret)?;
        let exp = i32::try_from(exp)
            .ok()
            .filter(|e| e.unsigned_abs() <= 1024)
            .ok_or_else(|| {
                exp_sp.error(format!(
                    "exponent {exp} is too large: integer exponents up to 1024 in size are supported"
                ))
            })?;
        let sp = base.sp.to(exp_sp);
        Ok(Expr {
            kind: ExprKind::Pow {
                base: Box::new(base),
                exp,
                exp_text,
            },
            sp,
        })
    }

    /// An integer exponent: `n`, `-n`, `(…)`, or a right-associated chain `n^m`.
    fn exponent(&mut self, depth: usize, caret: Sp) -> syn::Result<(i64, String, Sp)> {
        if depth > MAX_DEPTH {
            return Err(too_deep(caret));
        }
        let mut text = String::new();
        let neg = if self.peek_op("-") {
            self.bump();
            text.push('-');
            true
        } else {
            false
        };
        let start = self.peek().map_or(self.last, Tok::sp);
        let start = if neg { self.last.to(start) } else { start };
        let (mut value, atom_text) = match self.bump().cloned() {
            None => {
                return Err(caret.error(
                    "expected an integer exponent after `^`, found the end of the expression",
                ));
            }
            Some(Tok::Lit(lit)) => match syn::Lit::new(lit.clone()) {
                syn::Lit::Int(i) if i.suffix().is_empty() => {
                    let v: i64 = i
                        .base10_parse()
                        .map_err(|_| syn::Error::new(lit.span(), "exponent out of range"))?;
                    (v, i.base10_digits().to_string())
                }
                syn::Lit::Float(f) => {
                    let v: f64 = f.base10_parse().unwrap_or(f64::NAN);
                    let msg = if v.fract() == 0.0 {
                        format!(
                            "expected an integer literal exponent, found `{lit}`: write `^{}`",
                            v as i64
                        )
                    } else if v == 0.5 {
                        format!(
                            "non-integer exponent `{lit}`: `^` takes an integer exponent; write sqrt(...) for a square root"
                        )
                    } else {
                        format!(
                            "non-integer exponent `{lit}`: `^` takes an integer exponent (use sqrt(...), or exp(k*ln(...)) for other powers)"
                        )
                    };
                    return Err(syn::Error::new(lit.span(), msg));
                }
                _ => {
                    return Err(syn::Error::new(
                        lit.span(),
                        format!("expected an integer exponent after `^`, found `{lit}`"),
                    ));
                }
            },
            Some(Tok::Paren(inner, sp)) => {
                let mut sub = ExprParser {
                    toks: &inner,
                    pos: 0,
                    last: Sp::one(sp.start),
                };
                let (v, t, _) = sub.exponent(depth + 1, Sp::one(sp.start))?;
                if let Some(extra) = sub.peek() {
                    return Err(extra.sp().error(format!(
                        "expected an integer exponent, found {} inside the parentheses (exponents are integer literals; use sqrt(...) for a square root)",
                        extra.describe()
                    )));
                }
                (v, format!("({t})"))
            }
            Some(Tok::Ident(id)) => {
                return Err(syn::Error::new(
                    id.span(),
                    format!(
                        "expected an integer literal exponent after `^`, found `{id}`: exponents must be integer literals (use exp(...) and ln(...) for variable powers)"
                    ),
                ));
            }
            Some(t) => {
                return Err(t.sp().error(format!(
                    "expected an integer exponent after `^`, found {}",
                    t.describe()
                )));
            }
        };
        text.push_str(&atom_text);
        let mut end = self.last;
        if self.peek_op("^") {
            let caret2 = self.bump().expect("peeked").sp();
            let (rhs, rhs_text, rhs_sp) = self.exponent(depth + 1, caret2)?;
            if rhs < 0 {
                return Err(start.to(rhs_sp).error(
                    "non-integer exponent: a negative power inside an exponent is not an integer",
                ));
            }
            value = u32::try_from(rhs)
                .ok()
                .and_then(|r| value.checked_pow(r))
                .ok_or_else(|| start.to(rhs_sp).error("exponent out of range"))?;
            text.push('^');
            text.push_str(&rhs_text);
            end = rhs_sp;
        }
        if neg {
            value = -value;
        }
        Ok((value, text, start.to(end)))
    }

    fn atom(&mut self, depth: usize) -> syn::Result<Expr> {
        let Some(tok) = self.bump().cloned() else {
            return Err(self
                .last
                .error("expected an expression (a number, a name, `(` or a function call), found the end of the input"));
        };
        match tok {
            Tok::Lit(lit) => {
                let (value, text) = number(&lit)?;
                Ok(Expr {
                    kind: ExprKind::Num { value, text },
                    sp: Sp::one(lit.span()),
                })
            }
            Tok::Ident(id) => {
                if let Some(Tok::Paren(inner, psp)) = self.peek().cloned() {
                    self.bump();
                    if depth + 1 > MAX_DEPTH {
                        return Err(too_deep(psp));
                    }
                    let args = self.call_args(&inner, psp, depth + 1, &id)?;
                    let sp = Sp::one(id.span()).to(psp);
                    return Ok(Expr {
                        kind: ExprKind::Call { func: id, args },
                        sp,
                    });
                }
                let sp = Sp::one(id.span());
                Ok(Expr {
                    kind: ExprKind::Var(id),
                    sp,
                })
            }
            Tok::Paren(inner, sp) => {
                if depth + 1 > MAX_DEPTH {
                    return Err(too_deep(sp));
                }
                if inner.is_empty() {
                    return Err(sp.error("expected an expression inside `()`"));
                }
                let mut sub = ExprParser {
                    toks: &inner,
                    pos: 0,
                    last: Sp::one(sp.start),
                };
                let e = sub.sum(depth + 1)?;
                sub.finish()?;
                Ok(Expr {
                    kind: ExprKind::Paren(Box::new(e)),
                    sp,
                })
            }
            Tok::Op(o, sp) => {
                if matches!(o.as_str(), "*" | "/" | "^") {
                    Err(sp.error(format!("expected an operand before `{o}`")))
                } else {
                    Err(unsupported_op(&o, sp))
                }
            }
            Tok::Other(c, sp) => Err(sp.error(format!(
                "unexpected `{c}`: group expressions with parentheses `( ... )`"
            ))),
            Tok::Deep(sp) => Err(too_deep(sp)),
        }
    }

    fn call_args(
        &mut self,
        inner: &[Tok],
        psp: Sp,
        depth: usize,
        func: &Ident,
    ) -> syn::Result<Vec<Expr>> {
        if inner.is_empty() {
            return Err(psp.error(format!("`{func}` takes one argument, found none")));
        }
        let mut args = Vec::new();
        let mut start = 0;
        for i in 0..=inner.len() {
            if i == inner.len() || inner[i].is_op(",") {
                let part = &inner[start..i];
                if part.is_empty() {
                    if i == inner.len() {
                        break; // trailing comma
                    }
                    return Err(inner[i].sp().error("expected an argument before `,`"));
                }
                let mut sub = ExprParser {
                    toks: part,
                    pos: 0,
                    last: Sp::one(psp.start),
                };
                let e = sub.sum(depth)?;
                sub.finish()?;
                args.push(e);
                start = i + 1;
            }
        }
        Ok(args)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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

    fn decl(ts: TokenStream) -> Declaration {
        syn::parse2::<Declaration>(ts).unwrap()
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
        assert_eq!(d.name, "Circle");
        assert_eq!(d.attrs.len(), 1);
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
                end: x = q,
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
        assert_eq!(p[0].name, "h");
        assert_eq!(p[0].value, -0.5);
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
        assert!(syn::parse2::<Declaration>(quote! { pub { path: y = x } }).is_err());
        assert!(syn::parse2::<Declaration>(quote! { pub F { } pub G { } }).is_err());
        let d = decl(quote! { pub F { path: x = y } });
        assert!(d.errors[0].to_string().contains("`y = <expression in x>`"));
        let d = decl(quote! { pub F { fit: a = b = c, require: a, end: sideways } });
        assert_eq!(d.errors.len(), 3);
        let d = decl(quote! { pub F { unknowns: a,, b } });
        assert!(d.errors[0].to_string().contains("before this `,`"));
    }
}
