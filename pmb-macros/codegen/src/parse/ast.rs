//! The declaration as written (docs/design.md "The data's way through": `parse`): the types
//! the parser produces and `check` reads, each piece with its span in the user's source.

use crate::functions::{DERIVATIVES, Func};
use proc_macro2::{Ident, Span, TokenStream, TokenTree};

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

/// What a call's name refers to (`crate::functions`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Callee {
    /// An elementary function.
    Func(Func),
    /// The path's `k`-th derivative at a point: `y(..)` (k = 0), `dy(..)` ... `d4y(..)`.
    Deriv(usize),
    /// Any other name (an error wherever it stands).
    Other,
}

impl Callee {
    pub fn of(name: &str) -> Callee {
        if let Some(f) = Func::from_name(name) {
            Callee::Func(f)
        } else if let Some(k) = DERIVATIVES.iter().position(|d| *d == name) {
            Callee::Deriv(k)
        } else {
            Callee::Other
        }
    }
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
    /// `name(args)`, the name looked up in the table of `crate::functions`; which calls
    /// are allowed where is decided by `check`.
    Call {
        func: Ident,
        callee: Callee,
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
            ExprKind::Call { func, args, .. } => {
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
            ExprKind::Call { func, args, .. } => {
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
    /// `x = <expression>` over the touch-down and the parameters (not a number literal): the
    /// fit evaluates it.
    AtExpr(Expr),
}

/// A section's parsed items (`None`/missing entries: an item that failed to parse; its
/// error is in the accumulator).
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

/// What stands before the body: the attributes, the visibility, the type name and the path
/// of the core crate the expansion names. Known even when the body has errors, so the
/// fallback expansion can still declare the type.
#[derive(Clone, Debug)]
pub struct Header {
    /// The outer attributes as written (doc comments among them).
    pub attrs: Vec<TokenStream>,
    /// The doc comments among them.
    pub docs: Vec<TokenStream>,
    pub vis: TokenStream,
    pub name: Ident,
    /// The path of the core crate: `crate = <path>;` as declared, else `::pmb_core`.
    pub krate: TokenStream,
}

impl Header {
    /// Whether a doc comment is among the attributes.
    pub fn has_doc(&self) -> bool {
        !self.docs.is_empty()
    }
}

/// One `family!` declaration as written. Items that did not parse are left out (or `None`);
/// their errors went to the accumulator, and the rest is still checked.
#[derive(Debug)]
pub struct Declaration {
    pub header: Header,
    /// Span of the braces around the body.
    pub body_sp: Sp,
    pub sections: Vec<Section>,
}
