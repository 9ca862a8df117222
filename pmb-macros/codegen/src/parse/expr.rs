//! The expression parser (docs/design.md "The data's way through": `parse`): precedence
//! climbing of its own, not `syn::Expr`, which gives `^` the precedence of XOR:
//! `+ -` < `* /` < unary minus < `^` (tightest, right-associative, integer exponents).
//! Nesting is bounded by [`MAX_DEPTH`].

use super::ast::{AddOp, Callee, Expr, ExprKind, MulOp, Sp};
use super::lexer::{MAX_DEPTH, MAX_EXPONENT, Tok, lex, literal_too_long, number};
use proc_macro2::{Ident, Span, TokenStream};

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
            .filter(|e| e.unsigned_abs() <= MAX_EXPONENT.unsigned_abs())
            .ok_or_else(|| {
                exp_sp.error(format!(
                    "exponent {exp} is too large: integer exponents up to {MAX_EXPONENT} in size are supported"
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
        if let Some(Tok::Lit(lit)) = self.peek()
            && let Some(e) = literal_too_long(lit)
        {
            return Err(e);
        }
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
            // `-(-2)^63` is 2^63, one past i64: out of range like any other.
            value = value
                .checked_neg()
                .ok_or_else(|| start.to(end).error("exponent out of range"))?;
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
                    let callee = Callee::of(&id.to_string());
                    return Ok(Expr {
                        kind: ExprKind::Call {
                            func: id,
                            callee,
                            args,
                        },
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
