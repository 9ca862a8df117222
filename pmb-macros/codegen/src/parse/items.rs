//! Sections and their items (docs/design.md "The data's way through": `parse`): the body
//! split at `name:` headers and top-level commas, each item parsed on its own so one
//! malformed item is reported without hiding the others.

use super::ast::{
    Cmp, Condition, Constraint, EndDecl, GuessDecl, ParamDecl, PathDecl, SECTIONS, Section,
    SectionBody, Sp,
};
use super::expr::parse_expr;
use super::lexer::{Tok, number};
use crate::errors::Accumulator;
use proc_macro2::Ident;

fn is_section_header(toks: &[Tok], i: usize) -> bool {
    matches!(toks.get(i), Some(Tok::Ident(_))) && matches!(toks.get(i + 1), Some(t) if t.is_op(":"))
}

/// The sections of a body, each item parsed on its own; item errors go to `acc`.
pub(crate) fn sections(toks: &[Tok], acc: &mut Accumulator) -> Vec<Section> {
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
        acc.push(found.sp().error(format!(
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
                    acc.push(syn::Error::new(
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
        let items = split_items(items_toks, acc);
        let body = parse_section(keyword, &items, acc);
        sections.push(Section {
            keyword: keyword.clone(),
            body,
        });
    }
    sections
}

/// Splits at top-level commas; empty items are reported.
fn split_items<'a>(toks: &'a [Tok], acc: &mut Accumulator) -> Vec<&'a [Tok]> {
    if toks.is_empty() {
        return Vec::new();
    }
    let mut items = Vec::new();
    let mut start = 0;
    for (i, t) in toks.iter().enumerate() {
        if t.is_op(",") {
            if i == start {
                acc.push(t.sp().error("expected an item before this `,`"));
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

fn parse_section(keyword: &Ident, items: &[&[Tok]], acc: &mut Accumulator) -> SectionBody {
    let kw = keyword.to_string();
    match kw.as_str() {
        "path" => {
            if items.is_empty() {
                acc.push(syn::Error::new(
                    keyword.span(),
                    "expected the path equation after `path:`, as in `path: y = a*x^2 + b,`",
                ));
                return SectionBody::Path(None);
            }
            if items.len() > 1 {
                acc.push(items_sp(items[1]).error(
                    "expected one path equation `y = <expr>`; found a second item after `,`",
                ));
            }
            SectionBody::Path(acc.handle(parse_path(items[0])))
        }
        "unknowns" => {
            let mut names = Vec::new();
            for item in items {
                match item {
                    [Tok::Ident(id)] => names.push(id.clone()),
                    _ => acc.push(items_sp(item).error(format!(
                        "expected the name of an unknown coefficient, found {}",
                        describe_item(item)
                    ))),
                }
            }
            SectionBody::Unknowns(names)
        }
        "params" => {
            let mut params = Vec::new();
            for item in items {
                match parse_param(item) {
                    Ok(p) => params.push(p),
                    Err(e) => {
                        acc.push(e);
                        // `NAME = <bad default>` still declares NAME (with a NaN default
                        // that is never used: the declaration is refused), so its uses
                        // add no spurious "unknown symbol" errors.
                        if let [Tok::Ident(name), eq, ..] = item
                            && eq.is_op("=")
                        {
                            params.push(ParamDecl {
                                name: name.clone(),
                                value: f64::NAN,
                                sp: items_sp(item),
                            });
                        }
                    }
                }
            }
            SectionBody::Params(params)
        }
        "fit" => {
            let mut conds = Vec::new();
            for item in items {
                conds.push(acc.handle(parse_condition(item)));
            }
            SectionBody::Fit(conds)
        }
        "guess" => {
            let mut guesses = Vec::new();
            for item in items {
                guesses.extend(acc.handle(parse_guess(item)));
            }
            SectionBody::Guess(guesses)
        }
        "require" => {
            let mut cons = Vec::new();
            for item in items {
                cons.extend(acc.handle(parse_constraint(item)));
            }
            SectionBody::Require(cons)
        }
        "end" => {
            if items.is_empty() {
                acc.push(syn::Error::new(
                    keyword.span(),
                    "expected `mirror`, `force_zero` or `x = <expression>` after `end:`",
                ));
                return SectionBody::End(None);
            }
            if items.len() > 1 {
                acc.push(items_sp(items[1]).error(
                    "expected one stance end (`mirror`, `force_zero` or `x = <expression>`); found a second item",
                ));
            }
            SectionBody::End(acc.handle(parse_end(items[0])))
        }
        _ => {
            let suggestion = SECTIONS
                .iter()
                .find(|s| similar(s, &kw))
                .map(|s| format!(" (did you mean `{s}`?)"))
                .unwrap_or_default();
            acc.push(syn::Error::new(
                keyword.span(),
                format!(
                    "unknown section `{kw}`{suggestion}: expected one of {}",
                    SECTIONS
                        .iter()
                        .map(|s| format!("`{s}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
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
                [] => {
                    return Err(sp.error(
                        "expected a number or an expression after `x =` (the horizontal position where stance ends, m), found nothing",
                    ));
                }
                // An expression over the touch-down and the parameters, evaluated by the fit.
                _ => return Ok(EndDecl::AtExpr(parse_expr(rest, eq.sp())?)),
            };
            let (v, _) = number(lit)?;
            Ok(EndDecl::AtX(if neg { -v } else { v }, sp))
        }
        _ => Err(items_sp(item).error(format!(
            "expected the stance end `mirror`, `force_zero` or `x = <expression>`, found {}",
            describe_item(item)
        ))),
    }
}
