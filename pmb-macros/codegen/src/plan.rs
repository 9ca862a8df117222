//! What to emit, on the symbolic graph (docs/design.md "The data's way through": `plan`).
//! Reads only the [`Checked`] declaration; builds the IR with `sym`.
//!
//! From the path `p(x; coef, param)` (docs/model.md "Planning a PMB stance along a path"):
//! `p1..p4` = d/dx, `denom = p - x p1`, `N = g + p2 xd^2`, `xdd = x N / denom`,
//! `r = sqrt(x^2 + p^2)`, `F = m r N / denom`, their partials in `x`, `xd` and the
//! coefficients; the conditions' residuals `R_k = lhs - rhs` (docs/model.md "Boundary conditions"
//! for the shorthands), their Jacobian in the unknowns and derivative in the parameters.
//! Symbols: `x`, `xd`, `m`, `g`, the touch-down `x0, y0, vx0, vy0`, the coefficient and
//! parameter names.

use crate::check::Checked;
use crate::errors::Accumulator;
use crate::parse::{
    AddOp, Callee, Cmp, Condition, EndDecl, Expr, ExprKind, MAX_EXPONENT, MulOp, Sp,
};
use crate::sym::{Func, Graph, Node, NodeId};
use proc_macro2::Ident;
use std::collections::HashMap;

/// How the stance ends, after defaults.
#[derive(Clone, Debug)]
pub enum End {
    /// At the mirror point; `Some` when declared explicitly.
    Mirror(Option<Ident>),
    ForceZero,
    AtX(f64),
    /// `x = <expression>`: the expression on the graph, over the touch-down and the
    /// parameters (the fit evaluates it).
    AtExpr(NodeId),
}

impl End {
    /// The declared end, or the mirror point by default; an expression end lowered by
    /// `at_expr`.
    pub fn of(decl: Option<&EndDecl>, at_expr: impl FnOnce(&Expr) -> NodeId) -> End {
        match decl {
            None => End::Mirror(None),
            Some(EndDecl::Mirror(id)) => End::Mirror(Some(id.clone())),
            Some(EndDecl::ForceZero(_)) => End::ForceZero,
            Some(EndDecl::AtX(v, _)) => End::AtX(*v),
            Some(EndDecl::AtExpr(e)) => End::AtExpr(at_expr(e)),
        }
    }
}

/// A `require` constraint on the symbolic graph.
#[derive(Clone, Debug)]
pub struct PlannedConstraint {
    pub lhs: NodeId,
    pub cmp: Cmp,
    pub rhs: NodeId,
    /// Source text, e.g. `R > 0`.
    pub text: String,
}

/// The IR of one family: every expression the emitter writes out, on one graph.
pub struct Plan {
    pub graph: Graph,
    /// The checked declaration (names with their spans, attributes, visibility).
    pub decl: Checked,
    pub name: String,
    pub path_text: String,
    /// Unknown (fitted coefficient) names, in declaration order.
    pub unknowns: Vec<String>,
    pub params: Vec<String>,
    pub param_defaults: Vec<f64>,
    /// `p, p', p'', p''', p''''` in `x`.
    pub p: [NodeId; 5],
    /// `p - x p'`.
    pub denom: NodeId,
    /// `g + p'' xd^2`.
    pub n: NodeId,
    pub xdd: NodeId,
    pub r: NodeId,
    pub force: NodeId,
    pub xdd_x: NodeId,
    pub xdd_xd: NodeId,
    pub force_x: NodeId,
    pub force_xd: NodeId,
    pub force_xx: NodeId,
    pub force_xxd: NodeId,
    pub force_xdxd: NodeId,
    /// `d xdd / d coef_i`.
    pub d_xdd_dcoef: Vec<NodeId>,
    /// `d F / d coef_i`.
    pub d_force_dcoef: Vec<NodeId>,
    /// `R_k = lhs - rhs` of each condition.
    pub residuals: Vec<NodeId>,
    /// `(lhs, rhs)` of each condition (their sizes scale the acceptance of a Newton root).
    pub sides: Vec<(NodeId, NodeId)>,
    /// `dR_k / dcoef_i`, indexed `[k][i]`.
    pub jacobian: Vec<Vec<NodeId>>,
    /// `dR_k / dparam_j`, indexed `[k][j]`.
    pub d_res_dparam: Vec<Vec<NodeId>>,
    /// The design partials, unless building them would pass the graph's budget (then the
    /// family compiles without them and a design differences its gradients).
    pub design: Option<DesignPartials>,
    /// Every `dR/dcoef` is free of the unknowns: one linear solve `J z = lin_b`.
    pub linear: bool,
    /// `-R` at unknowns = 0 (the right-hand side of the linear fit).
    pub lin_b: Vec<NodeId>,
    /// `p(-x) == p(x)` symbolically.
    pub even: bool,
    /// The declared initial guess per unknown (declaration order), when declared completely.
    pub guess: Option<Vec<NodeId>>,
    pub require: Vec<PlannedConstraint>,
    pub end: End,
    /// The nonlinear conditions solved in closed form, one unknown at a time, when they are
    /// triangular (see [`ClosedForm`]); `None` for a linear family and for conditions
    /// that are not (those are fitted by damped Newton only).
    pub closed_form: Option<ClosedForm>,
}

/// The derivatives a design's exact gradients read (docs/model.md "Exact gradients of a
/// design").
#[derive(Clone, Debug)]
pub struct DesignPartials {
    /// `d/dz` of the path and its x-derivatives, `z` the unknowns then the parameters.
    pub d_path: Vec<[NodeId; 5]>,
    /// `dR_k / d(x0, y0, vx0, vy0)`, indexed `[k][0..4]` (the fit's touch-down sensitivity).
    pub d_res_dtouchdown: Vec<[NodeId; 4]>,
}

/// The most candidate roots a closed-form fit may have (the product of its `±` choices): the
/// one bound of the fit's candidates (the generated code's arrays and the run-time family's
/// are this long at most; `pmb_core::model::fit::closed_form_root` takes any number).
pub const MAX_CANDIDATES: usize = 4;

/// A closed-form fit (docs/model.md "Boundary conditions that fit a path's coefficients at
/// touch-down"): the conditions taken in an order where each holds exactly one unknown not
/// yet solved, occurring once, which `Graph::isolate` solves for; the unknowns solved before
/// are substituted, so each candidate is an expression over the touch-down and the
/// parameters only. The fit tries the candidates nearest the guess first and accepts one
/// as it accepts a Newton root; damped Newton from the guess remains the fallback.
#[derive(Clone, Debug)]
pub struct ClosedForm {
    /// The candidate roots, at most [`MAX_CANDIDATES`].
    pub candidates: Vec<Candidate>,
    /// `(condition, unknown)` indices in the order they were solved.
    pub order: Vec<(usize, usize)>,
}

/// One candidate root of a [`ClosedForm`].
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// Each unknown's value, in declaration order, over the touch-down and the parameters.
    pub values: Vec<NodeId>,
    /// Nodes that must be `>= 0` for this to be a root (square roots undone on the way).
    pub nonneg: Vec<NodeId>,
}

/// The closed form of the conditions `residuals = 0` in `unknowns`, when there is one (see
/// [`ClosedForm`]): conditions are taken in declaration order among those that qualify.
pub fn closed_form(g: &mut Graph, residuals: &[NodeId], unknowns: &[String]) -> Option<ClosedForm> {
    let n = unknowns.len();
    if residuals.len() != n || n == 0 {
        return None;
    }
    let (mut used, mut solved) = (vec![false; n], vec![false; n]);
    let mut cands = vec![Candidate {
        values: Vec::new(),
        nonneg: Vec::new(),
    }];
    // The solved unknowns' values per candidate (declaration order), `None` until solved.
    let mut vals: Vec<Vec<Option<NodeId>>> = vec![vec![None; n]];
    let mut order = Vec::with_capacity(n);
    for _ in 0..n {
        let (k, i) = (0..n).filter(|&k| !used[k]).find_map(|k| {
            let mut occ = (0..n)
                .filter(|&i| !solved[i])
                .map(|i| (i, g.occurrences(residuals[k], &unknowns[i])))
                .filter(|&(_, c)| c > 0);
            match (occ.next(), occ.next()) {
                (Some((i, 1)), None) => Some((k, i)),
                _ => None,
            }
        })?;
        let branches = g.isolate(residuals[k], &unknowns[i])?;
        let (mut next_c, mut next_v) = (Vec::new(), Vec::new());
        for (c, v) in cands.iter().zip(&vals) {
            let subs: Vec<(&str, NodeId)> = (0..n)
                .filter_map(|j| v[j].map(|e| (unknowns[j].as_str(), e)))
                .collect();
            for b in &branches {
                let value = g.subst_all(b.value, &subs);
                let mut nonneg = c.nonneg.clone();
                for &q in &b.nonneg {
                    let q = g.subst_all(q, &subs);
                    // A constant guard that holds is dropped; one that fails (or is NaN) stays.
                    let holds = g.as_const(q).is_some_and(|v| v >= 0.0);
                    if !nonneg.contains(&q) && !holds {
                        nonneg.push(q);
                    }
                }
                let mut v = v.clone();
                v[i] = Some(value);
                if !next_v.contains(&v) {
                    next_v.push(v);
                    next_c.push(Candidate {
                        values: Vec::new(),
                        nonneg,
                    });
                }
            }
        }
        if next_c.len() > MAX_CANDIDATES {
            return None;
        }
        (cands, vals) = (next_c, next_v);
        used[k] = true;
        solved[i] = true;
        order.push((k, i));
    }
    for (c, v) in cands.iter_mut().zip(vals) {
        c.values = v
            .into_iter()
            .map(|e| e.expect("every unknown solved"))
            .collect();
    }
    Some(ClosedForm {
        candidates: cands,
        order,
    })
}

/// The most [`Graph::size`] a plan may reach (nodes plus their operands: the path, its four
/// derivatives, the dynamics and force, their partials, the residuals, the Jacobian, the
/// sensitivities, the guesses and constraints). The largest declarations in the workspace
/// (the degree-8 polynomials of `examples/` and the tests, size 851; the circle 789, the
/// free sextic 764) use under a twentieth of it. The budget is checked as the graph is
/// built, so a blow-up (40 factors `(x^2 + p_i)`, 30 nested `sin`) stops within
/// milliseconds; within it a plan and its expansion take a fraction of a second and emit at
/// most some 25 000 tokens (the backstop is [`crate::emit::EMIT_LIMIT`]).
pub const GRAPH_LIMIT: usize = 20_000;

/// Plans a checked declaration: every expression the emitter and the interpreter need, on
/// one graph. What the plan decides (linearity, evenness, rank) is judged by `validate`;
/// the plan itself refuses (errors in `acc`, `None`) a constant that is not finite or a
/// division by a constant zero (at its span), and a graph that would pass
/// [`GRAPH_LIMIT`] (at the path: the building stops at the stage that passed it).
pub fn plan(decl: Checked, acc: &mut Accumulator) -> Option<Plan> {
    match Plan::build(decl, GRAPH_LIMIT) {
        Ok(p) => Some(p),
        Err(errs) => {
            for e in errs {
                acc.push(e);
            }
            None
        }
    }
}

/// The error of a graph that passed `limit` while building `stage` (at the path).
fn over_limit(decl: &Checked, g: &Graph, limit: usize, stage: &str) -> syn::Error {
    decl.path.sp.error(format!(
        "this path is too large to compile: its symbolic graph (the path, its derivatives, the dynamics, their partials, the residuals, the Jacobian and the sensitivities) would pass the limit of {limit} nodes and operands while building {stage} (measured size {} in {} nodes when building stopped); write the path with fewer factors or less nesting",
        g.size(),
        g.len(),
    ))
}

impl Plan {
    /// The plan on a graph bounded by `limit` ([`Graph::size`]); every error of the
    /// declaration's constants, or the one error of the limit.
    pub fn build(decl: Checked, limit: usize) -> Result<Plan, Vec<syn::Error>> {
        let mut g = Graph::with_budget(limit);
        let mut errs: Vec<syn::Error> = Vec::new();
        macro_rules! within_limit {
            ($stage:expr) => {
                if g.exhausted() {
                    errs.push(over_limit(&decl, &g, limit, $stage));
                    return Err(errs);
                }
            };
        }
        let unknowns: Vec<String> = decl.unknowns.iter().map(ToString::to_string).collect();
        let params: Vec<String> = decl.params.iter().map(|p| p.name.to_string()).collect();
        let param_defaults: Vec<f64> = decl.params.iter().map(|p| p.value).collect();

        let x = g.var("x");
        let xd = g.var("xd");
        let m = g.var("m");
        let grav = g.var("g");

        // Path and its x-derivatives.
        let p0 = lower(&mut g, &decl.path, None, &mut errs);
        within_limit!("the path");
        // Each over its common denominator where that cancels terms (fewer divisions).
        let p1 = g.diff(p0, "x");
        let p1 = g.combine_fractions(p1);
        within_limit!("its first derivative");
        let p2 = g.diff(p1, "x");
        let p2 = g.combine_fractions(p2);
        within_limit!("its second derivative");
        let p3 = g.diff(p2, "x");
        let p3 = g.combine_fractions(p3);
        within_limit!("its third derivative");
        let p4 = g.diff(p3, "x");
        let p4 = g.combine_fractions(p4);
        within_limit!("its fourth derivative");
        let p = [p0, p1, p2, p3, p4];
        // A derivative's coefficients are the path's times its exponents (`1e306*x^1024`
        // has `1.024e309*x^1023`): one that overflows would make the derivative infinite
        // where it is tiny. The path itself was checked where it is written.
        if errs.is_empty()
            && let Some((k, v)) =
                (1..5).find_map(|k| non_finite_coefficient(&g, p[k]).map(|v| (k, v)))
        {
            errs.push(decl.path.sp.error(format!(
                "the path's derivative of order {k} has a coefficient that is not a finite number ({v}): the path's constants times its exponents pass f64's range; write the path with smaller constants"
            )));
            return Err(errs);
        }

        // Dynamics and force (docs/model.md). `p - x p'` with `x` multiplied into the terms of `p'`,
        // so like terms cancel (`c - b x^2 - 3 a x^4` for the quartic): the denominator is then
        // lowered on its own rather than from `p` and `p'`, which keeps the chain to the one
        // division of the stance's right-hand side short.
        let x_p1 = distribute(&mut g, x, p1);
        let denom = g.sub(p0, x_p1);
        let xd2 = g.powi(xd, 2);
        let p2_xd2 = g.mul(p2, xd2);
        let n = g.add(grav, p2_xd2);
        let x_n = g.mul(x, n);
        let xdd = g.div(x_n, denom);
        let x2 = g.powi(x, 2);
        let pp = g.powi(p0, 2);
        let r2 = g.add(x2, pp);
        let r = g.func(Func::Sqrt, r2);
        let m_r = g.mul(m, r);
        let m_r_n = g.mul(m_r, n);
        let force = g.div(m_r_n, denom);
        within_limit!("the dynamics and the leg force");

        let xdd_x = g.diff(xdd, "x");
        let xdd_xd = g.diff(xdd, "xd");
        let force_x = g.diff(force, "x");
        let force_xd = g.diff(force, "xd");
        let force_xx = g.diff(force_x, "x");
        let force_xxd = g.diff(force_x, "xd");
        let force_xdxd = g.diff(force_xd, "xd");
        within_limit!("the partials of the dynamics and the force");

        let d_xdd_dcoef: Vec<NodeId> = unknowns.iter().map(|u| g.diff(xdd, u)).collect();
        let d_force_dcoef: Vec<NodeId> = unknowns.iter().map(|u| g.diff(force, u)).collect();
        within_limit!("the partials in the unknowns");

        // Residuals of the conditions.
        let x0 = g.var("x0");
        let y0 = g.var("y0");
        let vx0 = g.var("vx0");
        let vy0 = g.var("vy0");
        let sides: Vec<(NodeId, NodeId)> = decl
            .conditions
            .iter()
            .map(|c| match c {
                Condition::Position(_) => (g.subst(p0, "x", x0), y0),
                Condition::Velocity(_) => {
                    let at = g.subst(p1, "x", x0);
                    (at, g.div(vy0, vx0))
                }
                Condition::Acceleration(_) => {
                    let at = g.subst(p2, "x", x0);
                    let v2 = g.powi(vx0, 2);
                    let k = g.div(grav, v2);
                    (at, g.neg(k))
                }
                Condition::Equation { lhs, rhs } => {
                    let l = lower(&mut g, lhs, Some(&p), &mut errs);
                    let r = lower(&mut g, rhs, Some(&p), &mut errs);
                    (l, r)
                }
            })
            .collect();
        let residuals: Vec<NodeId> = sides.iter().map(|&(l, r)| g.sub(l, r)).collect();
        let jacobian: Vec<Vec<NodeId>> = residuals
            .iter()
            .map(|&rk| unknowns.iter().map(|u| g.diff(rk, u)).collect())
            .collect();
        let d_res_dparam: Vec<Vec<NodeId>> = residuals
            .iter()
            .map(|&rk| params.iter().map(|q| g.diff(rk, q)).collect())
            .collect();
        within_limit!("the residuals, their Jacobian and sensitivities");
        let linear = jacobian
            .iter()
            .flatten()
            .all(|&e| unknowns.iter().all(|u| !g.depends_on(e, u)));
        let zero = g.num(0.0);
        let lin_b: Vec<NodeId> = residuals
            .iter()
            .map(|&rk| {
                let mut e = rk;
                for u in &unknowns {
                    e = g.subst(e, u, zero);
                }
                g.neg(e)
            })
            .collect();

        // Evenness: p(-x) is p(x) as a node.
        let minus_x = g.neg(x);
        let mirrored = g.subst(p0, "x", minus_x);
        let even = mirrored == p0;

        let guess = if unknowns
            .iter()
            .all(|u| decl.guess.iter().any(|gd| gd.name == u))
        {
            Some(
                unknowns
                    .iter()
                    .map(|u| {
                        let gd = decl
                            .guess
                            .iter()
                            .find(|gd| gd.name == u)
                            .expect("checked above");
                        lower(&mut g, &gd.expr, None, &mut errs)
                    })
                    .collect(),
            )
        } else {
            None
        };
        let require = decl
            .require
            .iter()
            .map(|c| PlannedConstraint {
                lhs: lower(&mut g, &c.lhs, None, &mut errs),
                cmp: c.cmp,
                rhs: lower(&mut g, &c.rhs, None, &mut errs),
                text: c.text.clone(),
            })
            .collect();
        let end = End::of(decl.end.as_ref(), |e| lower(&mut g, e, None, &mut errs));
        within_limit!("the guesses and constraints");
        if let (Some(EndDecl::AtExpr(e)), End::AtExpr(at)) = (decl.end.as_ref(), &end)
            && let Some(err) = end_not_ahead(&g, *at, e.sp)
        {
            errs.push(err);
        }
        // A backstop: every exponent of the user's tokens is refused past MAX_EXPONENT where
        // it is written, so nothing after could come near the clamp.
        if g.exponent_clamped() && errs.is_empty() {
            errs.push(decl.path.sp.error(format!(
                "exponent too large: the path's derivatives and the dynamics would hold a power whose exponent exceeds {}",
                crate::sym::EXPONENT_CAP
            )));
        }
        if !errs.is_empty() {
            return Err(errs);
        }
        // On a copy of the graph: a family without a closed form keeps its graph (and its
        // expansion) exactly as before, and one whose closed form would pass the budget
        // stays a Newton family rather than an error.
        let closed_form = if linear {
            None
        } else {
            let mut trial = g.clone();
            match closed_form(&mut trial, &residuals, &unknowns) {
                Some(cf) if !trial.exhausted() => {
                    g = trial;
                    Some(cf)
                }
                _ => None,
            }
        };

        // The design partials last, on a copy of the graph: a family whose partials would
        // pass the budget keeps its expansion without them rather than becoming an error.
        let design = {
            let mut trial = g.clone();
            let d_path: Vec<[NodeId; 5]> = unknowns
                .iter()
                .chain(&params)
                .map(|z| p.map(|pk| trial.diff(pk, z)))
                .collect();
            let d_res_dtouchdown: Vec<[NodeId; 4]> = residuals
                .iter()
                .map(|&rk| ["x0", "y0", "vx0", "vy0"].map(|v| trial.diff(rk, v)))
                .collect();
            if trial.exhausted() {
                None
            } else {
                g = trial;
                Some(DesignPartials {
                    d_path,
                    d_res_dtouchdown,
                })
            }
        };

        Ok(Plan {
            graph: g,
            name: decl.header.name.to_string(),
            path_text: decl.path_text.clone(),
            end,
            decl,
            unknowns,
            params,
            param_defaults,
            p,
            denom,
            n,
            xdd,
            r,
            force,
            xdd_x,
            xdd_xd,
            force_x,
            force_xd,
            force_xx,
            force_xxd,
            force_xdxd,
            d_xdd_dcoef,
            d_force_dcoef,
            residuals,
            sides,
            jacobian,
            d_res_dparam,
            design,
            linear,
            lin_b,
            even,
            guess,
            require,
            closed_form,
        })
    }

    /// An evaluation environment with the parameters at their defaults.
    pub fn base_env(&self) -> HashMap<String, f64> {
        self.params
            .iter()
            .cloned()
            .zip(self.param_defaults.iter().copied())
            .collect()
    }
}

/// `f e` with the factor `f` multiplied into each term when `e` is a sum.
fn distribute(g: &mut Graph, f: NodeId, e: NodeId) -> NodeId {
    let Node::Add(c, terms) = g.node(e).clone() else {
        return g.mul(f, e);
    };
    let c = g.num(c.get());
    let mut acc = g.mul(c, f);
    for (t, k) in terms {
        let k = g.num(k.get());
        let ft = g.mul(f, t);
        let kft = g.mul(k, ft);
        acc = g.add(acc, kft);
    }
    acc
}

/// Lowers an expression to the graph; `derivs` = `[p, p', ...]` for `y(..)`, `dy(..)`...
///
/// A subexpression that is a constant (no symbols) but not a finite number (`ln(-1)`,
/// `sqrt(-2)`, `1e300^2`), and a division by a constant zero (`0/0`, `x/(x - x)`), is an
/// error in `errs` at its span: the innermost one only, since what contains it is then
/// meaningless too. Without this rule `0/0` and `0*ln(-1)` would fold to 0 silently.
fn lower(
    g: &mut Graph,
    e: &Expr,
    derivs: Option<&[NodeId; 5]>,
    errs: &mut Vec<syn::Error>,
) -> NodeId {
    let before = errs.len();
    let r = lower_kind(g, e, derivs, errs);
    if errs.len() > before {
        // Refused inside: what contains it is refused with it, and adds no errors of its
        // own (`y(0)` of a path refused for its exponent is not refused again).
        return g.var(REFUSED);
    }
    if let Some(err) = non_finite_error(g, r, e.sp) {
        errs.push(err);
    }
    r
}

/// The error of `e` at `sp` when it is a constant that is not finite, or a sum or product
/// whose constant part is not: folding `1e308*1e308` overflows, so the canonical form keeps
/// the factors apart (`1e308*1e308*x^4` has the factor `1e308` twice), and the value of the
/// expression is infinite or NaN wherever it is evaluated.
fn non_finite_error(g: &Graph, e: NodeId, sp: Sp) -> Option<syn::Error> {
    const WHY: &str = "a declaration may not contain a division by zero, `ln` of a number <= 0, `sqrt` of a negative number or a number beyond f64";
    if let Some(v) = constant_value(g, e) {
        return (!v.is_finite()).then(|| {
            sp.error(format!(
                "`{}` is a constant that is not a finite number ({v}): {WHY}",
                g.display(e)
            ))
        });
    }
    let (v, what) = match g.node(e) {
        Node::Mul(k, fs) => {
            let mut consts = fs
                .iter()
                .filter_map(|&(b, n)| g.as_const(b).map(|v| v.powi(n)))
                .peekable();
            consts.peek()?;
            (consts.fold(k.get(), |p, v| p * v), "factors multiply")
        }
        Node::Add(c, ts) => {
            // A constant term, or a sum kept whole because adding its constant overflowed.
            let mut consts = ts
                .iter()
                .filter_map(|&(t, k)| match g.node(t) {
                    Node::Num(v) => Some(k.get() * v.get()),
                    Node::Add(c2, _) => Some(k.get() * c2.get()),
                    _ => None,
                })
                .peekable();
            consts.peek()?;
            (consts.fold(c.get(), |s, v| s + v), "terms add up")
        }
        _ => return None,
    };
    (!v.is_finite()).then(|| {
        sp.error(format!(
            "the constant {what} to a number that is not finite ({v}) in `{}`: {WHY}",
            g.display(e)
        ))
    })
}

/// The error of an `end: x = <expr>` that is the touch-down itself or lies behind it
/// whatever the touch-down and the parameters (`x0`, `x0 - 0.1`): a stance runs from `x0`
/// forward (docs/model.md "Asymmetric stance"), so it would never reach that end and would
/// be reported as whatever stopped it later (the leg's over-length, say). An end that
/// depends on more than `x0` is checked by the fit, at each touch-down.
fn end_not_ahead(g: &Graph, at: NodeId, sp: Sp) -> Option<syn::Error> {
    // On a copy: the plan's graph (and so the expansion) stays as it was.
    let mut t = g.clone();
    let x0 = t.var("x0");
    let ahead = t.sub(at, x0);
    let d = t.as_const(ahead)?;
    let text = g.display(at);
    (d <= 0.0).then(|| {
        if d == 0.0 {
            sp.error(format!(
                "the stance would end where it starts: `x = {text}` is the touch-down position x0 itself; the end must lie ahead of the touch-down (x > x0), as `end: mirror` (x = -x0) does"
            ))
        } else {
            sp.error(format!(
                "the stance would end behind its touch-down: `x = {text}` is {} m behind x0; the end must lie ahead of the touch-down (x > x0), as `end: mirror` (x = -x0) does",
                -d
            ))
        }
    })
}

/// The symbol a refused subexpression lowers to: opaque, so what contains it adds no
/// errors of its own (a division by it is not by zero, it is not a constant), and the
/// declaration is refused anyway.
const REFUSED: &str = "__pmb_refused";

/// The error of a power in `e` (the product itself, or every product reachable from it when
/// `deep`) whose exponent exceeds [`MAX_EXPONENT`] in size, at `sp`; also when the graph
/// clamped an exponent while `e` was built (`clamped_before` is the flag before).
fn exponent_error(
    g: &Graph,
    e: NodeId,
    deep: bool,
    clamped_before: bool,
    sp: Sp,
) -> Option<syn::Error> {
    let over = g
        .largest_exponent(e, deep)
        .filter(|&(_, n)| n.unsigned_abs() > MAX_EXPONENT.unsigned_abs());
    if over.is_none() && (clamped_before || !g.exponent_clamped()) {
        return None;
    }
    let power = match over {
        Some((b, n)) => {
            let base = g.display(b);
            let base = if matches!(g.node(b), Node::Add(..) | Node::Mul(..)) {
                format!("({base})")
            } else {
                base
            };
            if n.unsigned_abs() >= crate::sym::EXPONENT_CAP.unsigned_abs() {
                format!("`{base}` to a power beyond {}", crate::sym::EXPONENT_CAP)
            } else {
                format!("`{base}` to the power {n}")
            }
        }
        None => format!("a power beyond {}", crate::sym::EXPONENT_CAP),
    };
    Some(sp.error(format!(
        "exponent too large: this raises {power}, which exceeds the limit of {MAX_EXPONENT} in size (powers combine: `(u^a)^b` is `u^(a*b)` and `u^a*u^b` is `u^(a+b)`)"
    )))
}

/// The first coefficient of `e` (or of anything it holds) that is not finite: a constant, a
/// product's coefficient times its constant factors, a sum's constant, or a term's
/// coefficient times that of its product.
fn non_finite_coefficient(g: &Graph, e: NodeId) -> Option<f64> {
    let scale = |n: NodeId| match g.node(n) {
        Node::Num(v) => v.get(),
        Node::Mul(k, fs) => fs
            .iter()
            .filter_map(|&(b, x)| g.as_const(b).map(|v| v.powi(x)))
            .fold(k.get(), |p, v| p * v),
        _ => 1.0,
    };
    g.reachable(&[e]).into_iter().find_map(|n| {
        let v = match g.node(n) {
            Node::Add(c, ts) => ts
                .iter()
                .map(|&(t, k)| k.get() * scale(t))
                .find(|v| !v.is_finite())
                .unwrap_or(c.get()),
            Node::Sym(_) | Node::Func(..) => 0.0,
            _ => scale(n),
        };
        (!v.is_finite()).then_some(v)
    })
}

/// The value of `e` when it is a constant expression (no symbols), folded or not.
fn constant_value(g: &Graph, e: NodeId) -> Option<f64> {
    if let Some(v) = g.as_const(e) {
        return Some(v);
    }
    g.symbols(e).is_empty().then(|| g.eval(e, &HashMap::new()))
}

fn lower_kind(
    g: &mut Graph,
    e: &Expr,
    derivs: Option<&[NodeId; 5]>,
    errs: &mut Vec<syn::Error>,
) -> NodeId {
    match &e.kind {
        ExprKind::Num { value, .. } => g.num(*value),
        ExprKind::Var(id) => g.var(&id.to_string()),
        ExprKind::Neg(a) => {
            let a = lower(g, a, derivs, errs);
            g.neg(a)
        }
        ExprKind::Paren(a) => lower(g, a, derivs, errs),
        ExprKind::Sum(first, rest) => {
            let mut acc = lower(g, first, derivs, errs);
            for (op, t) in rest {
                let before = errs.len();
                let tn = lower(g, t, derivs, errs);
                acc = match op {
                    AddOp::Add => g.add(acc, tn),
                    AddOp::Sub => g.sub(acc, tn),
                };
                // Each partial sum, as it is written left to right (`1e308 + 1e308 + x`).
                if errs.len() == before
                    && let Some(err) = non_finite_error(g, acc, first.sp.to(t.sp))
                {
                    errs.push(err);
                    return g.var(REFUSED);
                }
            }
            acc
        }
        ExprKind::Product(first, rest) => {
            let mut acc = lower(g, first, derivs, errs);
            for (op, t) in rest {
                let before = errs.len();
                let clamped = g.exponent_clamped();
                let tn = lower(g, t, derivs, errs);
                acc = match op {
                    MulOp::Mul => g.mul(acc, tn),
                    MulOp::Div => {
                        if errs.len() == before && g.is_zero(tn) {
                            errs.push(t.sp.error(format!(
                                "division by zero: the divisor `{}` is the constant 0",
                                g.display(tn)
                            )));
                        }
                        g.div(acc, tn)
                    }
                };
                // Each partial product, as it is written left to right: `x^1000*x^1000` and
                // `1e308*1e308` are refused at their two factors.
                if errs.len() == before
                    && let Some(err) = exponent_error(g, acc, false, clamped, first.sp.to(t.sp))
                        .or_else(|| non_finite_error(g, acc, first.sp.to(t.sp)))
                {
                    errs.push(err);
                    return g.var(REFUSED);
                }
            }
            acc
        }
        ExprKind::Pow { base, exp, .. } => {
            let before = errs.len();
            let b = lower(g, base, derivs, errs);
            if *exp < 0 && errs.len() == before && g.is_zero(b) {
                errs.push(base.sp.error(format!(
                    "division by zero: `{}` is the constant 0, raised to the negative power {exp}",
                    g.display(b)
                )));
            }
            let clamped = g.exponent_clamped();
            let r = g.powi(b, *exp);
            if errs.len() == before
                && let Some(err) = exponent_error(g, r, false, clamped, e.sp)
            {
                errs.push(err);
                return g.var(REFUSED);
            }
            r
        }
        ExprKind::Call { callee, args, .. } => {
            let before = errs.len();
            let a = lower(g, &args[0], derivs, errs);
            match (callee, derivs) {
                (Callee::Deriv(k), Some(d)) => {
                    // `y(x0^4)` of a path in `x^1000` is `x0^4000`, anywhere in the result.
                    let clamped = g.exponent_clamped();
                    let r = g.subst(d[*k], "x", a);
                    if errs.len() == before
                        && let Some(err) = exponent_error(g, r, true, clamped, e.sp)
                    {
                        errs.push(err);
                        return g.var(REFUSED);
                    }
                    r
                }
                (Callee::Func(f), _) => g.func(*f, a),
                (other, _) => unreachable!("call of {other:?} passed the checks"),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::quote;

    fn plan_of(tokens: proc_macro2::TokenStream) -> Plan {
        crate::front_end(tokens).unwrap_or_else(|r| panic!("{}", r.errors))
    }

    /// `(x0, y0, vx0, vy0, g)` of a touch-down 17.83 deg from the vertical at 3, -0.5 m/s.
    fn touchdown(plan: &Plan) -> HashMap<String, f64> {
        let th = 17.83f64.to_radians();
        let mut env = plan.base_env();
        for (k, v) in [
            ("x0", -th.sin()),
            ("y0", th.cos()),
            ("vx0", 3.0),
            ("vy0", -0.5),
            ("g", 9.81),
        ] {
            env.insert(k.to_string(), v);
        }
        env
    }

    #[test]
    fn the_circle_is_solved_in_closed_form_velocity_first() {
        let plan = plan_of(quote! {
            Circle {
                path: y = c - sqrt(R^2 - x^2),
                unknowns: c, R,
                fit: position, velocity,
                guess: c = y0, R = -1.01*x0,
                require: R > 0,
            }
        });
        let cf = plan.closed_form.as_ref().expect("triangular");
        // Velocity (condition 1) gives R, then position (condition 0) gives c.
        assert_eq!(cf.order, [(1, 1), (0, 0)]);
        assert_eq!(cf.candidates.len(), 2);
        let env = touchdown(&plan);
        let (x0, y0, vx0, vy0) = (env["x0"], env["y0"], env["vx0"], env["vy0"]);
        // docs/model.md "The paper's families": c = y0 + x0 vx0 / vy0, R = (x0 / vy0) V.
        let c = y0 + x0 * vx0 / vy0;
        let r = (x0 / vy0) * vx0.hypot(vy0);
        for (cand, sign) in cf.candidates.iter().zip([1.0, -1.0]) {
            let v: Vec<f64> = cand
                .values
                .iter()
                .map(|&e| plan.graph.eval(e, &env))
                .collect();
            assert!(
                (v[0] - c).abs() < 1e-15 * c && (v[1] - sign * r).abs() < 1e-15 * r,
                "{v:?}"
            );
            assert!(cand.nonneg.iter().all(|&q| plan.graph.eval(q, &env) >= 0.0));
            // The residuals vanish at the candidate.
            let mut at = env.clone();
            at.insert("c".into(), v[0]);
            at.insert("R".into(), v[1]);
            for &res in &plan.residuals {
                assert!(plan.graph.eval(res, &at).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn conditions_without_a_triangular_order_have_no_closed_form() {
        // Each condition holds both unknowns.
        let coupled = plan_of(quote! {
            Coupled {
                path: y = c - sqrt(R^2 - x^2),
                unknowns: c, R,
                fit: y(x0) = y0, y(x0) + dy(x0) = y0 + vy0/vx0,
                guess: c = y0, R = -1.01*x0,
            }
        });
        assert!(!coupled.linear && coupled.closed_form.is_none());
        // One unknown twice (a sum of two of its functions).
        let twice = plan_of(quote! {
            Twice {
                path: y = c + exp(k*x) + k*x^2,
                unknowns: c, k,
                fit: position, velocity,
                guess: c = y0, k = 1,
                end: force_zero,
            }
        });
        assert!(twice.closed_form.is_none());
        // Inside a cosine.
        let trig = plan_of(quote! {
            Trig {
                path: y = c - h*cos(w*x),
                unknowns: c, w,
                params: h = 0.1,
                fit: position, velocity,
                guess: c = y0, w = 1,
            }
        });
        assert!(trig.closed_form.is_none());
        // A linear family is the linear solve, never a closed form.
        let linear = plan_of(quote! {
            Quad { path: y = a*x^2 + c, unknowns: a, c, fit: position, velocity }
        });
        assert!(linear.linear && linear.closed_form.is_none());
    }

    #[test]
    fn a_logarithm_is_inverted_and_a_repeated_unknown_is_not() {
        let plan = plan_of(quote! {
            ExpoK {
                path: y = c + exp(k*x),
                unknowns: c, k,
                fit: position, d2y(x0) = -g/vx0^2,
                guess: c = y0, k = 1,
                end: force_zero,
            }
        });
        // d2y = k^2 exp(k x0): k twice. No closed form.
        assert!(plan.closed_form.is_none());
        let plan = plan_of(quote! {
            LnPath {
                path: y = c + ln(a - x),
                unknowns: c, a,
                fit: position, velocity,
                guess: c = y0, a = 1,
                end: force_zero,
            }
        });
        // velocity: -1/(a - x0) = vy0/vx0 holds a once; position then c once.
        let cf = plan.closed_form.as_ref().expect("triangular");
        assert_eq!(cf.candidates.len(), 1);
        let env = touchdown(&plan);
        let (x0, y0, vx0, vy0) = (env["x0"], env["y0"], env["vx0"], env["vy0"]);
        let a = x0 - vx0 / vy0;
        let c = y0 - (a - x0).ln();
        let v: Vec<f64> = cf.candidates[0]
            .values
            .iter()
            .map(|&e| plan.graph.eval(e, &env))
            .collect();
        assert!(
            (v[0] - c).abs() < 1e-15 * (1.0 + c.abs()) && (v[1] - a).abs() < 1e-15 * a.abs(),
            "{v:?} vs {c}, {a}"
        );
    }
}
