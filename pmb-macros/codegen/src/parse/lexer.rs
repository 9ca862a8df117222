//! Token-level helpers (docs/design.md "The data's way through": `parse`): proc_macro2 trees
//! -> [`Tok`]s with multi-character operators joined and nesting bounded, and number
//! literals.

use super::ast::Sp;
use proc_macro2::{Delimiter, Ident, Literal, TokenStream, TokenTree};

/// Deepest nesting of parentheses, calls, unary minus and power chains in one expression.
pub const MAX_DEPTH: usize = 64;

/// The largest integer exponent (in size) of a power: as written (`x^1024`), and as powers
/// combine (`(x^a)^b` is `x^(a b)`, `x^a*x^b` is `x^(a+b)`, `y(x0^2)` of a path in `x^k` is
/// `x0^(2k)`). 1024 is where `2^e` leaves f64's range: a larger power of a number that is not
/// within about 0.1 % of 1 is zero or infinite in f64.
pub const MAX_EXPONENT: i32 = 1024;

/// The most characters a number literal may have (digits, point, exponent and suffix). Any
/// f64 is written exactly in under 30 significant digits plus an exponent; the bound keeps a
/// literal of 200 000 digits from being read at all (`syn` converts an integer literal's
/// digits in quadratic time).
pub const MAX_LITERAL_CHARS: usize = 1000;

/// The error of a literal longer than [`MAX_LITERAL_CHARS`], decided on its length alone
/// (before anything parses its digits).
pub(crate) fn literal_too_long(lit: &Literal) -> Option<syn::Error> {
    let n = lit.to_string().chars().count();
    (n > MAX_LITERAL_CHARS).then(|| {
        syn::Error::new(
            lit.span(),
            format!(
                "number literal too long: {n} characters, more than the limit of {MAX_LITERAL_CHARS} (write it in scientific notation, as in `1.5e300`)"
            ),
        )
    })
}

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
    pub(crate) fn sp(&self) -> Sp {
        match self {
            Tok::Ident(id) => Sp::one(id.span()),
            Tok::Lit(l) => Sp::one(l.span()),
            Tok::Op(_, sp) | Tok::Paren(_, sp) | Tok::Other(_, sp) | Tok::Deep(sp) => *sp,
        }
    }

    /// How the token reads in a message.
    pub(crate) fn describe(&self) -> String {
        match self {
            Tok::Ident(id) => format!("`{id}`"),
            Tok::Lit(l) => format!("`{l}`"),
            Tok::Op(o, _) => format!("`{o}`"),
            Tok::Paren(..) | Tok::Deep(_) => "`(`".to_string(),
            Tok::Other(c, _) => format!("`{c}`"),
        }
    }

    pub(crate) fn is_op(&self, op: &str) -> bool {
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

/// A number literal's value and text; suffixes other than `f64` are refused.
pub(crate) fn number(lit: &Literal) -> syn::Result<(f64, String)> {
    if let Some(e) = literal_too_long(lit) {
        return Err(e);
    }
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
