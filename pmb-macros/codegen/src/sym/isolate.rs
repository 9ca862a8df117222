//! Isolation: solving `e = 0` for a symbol that occurs in `e` exactly once, by inverting the
//! operations on the one path from the root of `e` to it (docs/model.md "Boundary conditions
//! that fit a path's coefficients at touch-down", the closed-form fit).
//!
//! What is inverted, node by node on the path (the canonical forms of `sym`):
//! - a sum `c + sum k_i t_i`: subtract the other terms and `c`, divide by `k_j`;
//! - a product `k prod b_i^e_i`: divide by `k` and the other factors (a factor that is 0 at
//!   run time makes the candidate non-finite, which the fit rejects);
//! - the power `b^e` on the path: `e = ±1` directly; `e = ±2^m` by `m` square roots and the
//!   two signs (two branches); any other exponent has no closed form here (no real odd
//!   root among the functions);
//! - `sqrt(a) = w`: `a = w^2`, a root only where `w >= 0` (a guard of the branch);
//! - `exp(a) = w`: `a = ln(w)`; `ln(a) = w`: `a = exp(w)` (a non-finite `ln` rejects it);
//! - `sin`, `cos`: no closed form (their inverses are many-valued).

use super::graph::{Graph, Node, NodeId};
use crate::functions::Func;

/// One solution of an isolated equation: the symbol's value, valid where every `nonneg`
/// node is `>= 0` (the square roots that were undone).
#[derive(Clone, Debug, PartialEq)]
pub struct Branch {
    pub value: NodeId,
    pub nonneg: Vec<NodeId>,
}

/// The most branches one isolation may produce (each even power doubles them).
pub const MAX_BRANCHES: usize = 4;

impl Graph {
    /// How many times the symbol `var` occurs in `e`, counted along paths (a shared node
    /// counts once per path through it), saturated at 2.
    pub fn occurrences(&self, e: NodeId, var: &str) -> usize {
        self.path_counts(e, var)[e.0 as usize]
    }

    /// Per node id up to `e`: the number of paths to `var` (saturated at 2).
    fn path_counts(&self, e: NodeId, var: &str) -> Vec<usize> {
        let mut cnt = vec![0usize; e.0 as usize + 1];
        for n in self.reachable(&[e]) {
            cnt[n.0 as usize] = match self.node(n) {
                Node::Sym(s) => usize::from(s == var),
                node => node
                    .children()
                    .iter()
                    .map(|c| cnt[c.0 as usize])
                    .sum::<usize>()
                    .min(2),
            };
        }
        cnt
    }

    /// The solutions of `e = 0` for `var` when `var` occurs in `e` exactly once and every
    /// operation on its path can be inverted (the module docs), in a fixed order (`+` before
    /// `-` at each even power); `None` otherwise, or past [`MAX_BRANCHES`].
    pub fn isolate(&mut self, e: NodeId, var: &str) -> Option<Vec<Branch>> {
        let cnt = self.path_counts(e, var);
        if cnt[e.0 as usize] != 1 {
            return None;
        }
        let on_path = |n: NodeId| cnt.get(n.0 as usize).copied() == Some(1);
        let zero = self.num(0.0);
        let mut branches = vec![Branch {
            value: zero,
            nonneg: Vec::new(),
        }];
        let mut cur = e;
        loop {
            match self.node(cur).clone() {
                Node::Sym(_) => return Some(branches),
                Node::Num(_) => return None,
                Node::Add(c, terms) => {
                    let j = terms.iter().position(|&(t, _)| on_path(t))?;
                    let (t, k) = terms[j];
                    if !(1.0 / k.get()).is_finite() {
                        return None;
                    }
                    // t = (w - c - sum_{i != j} k_i t_i) / k_j
                    for b in &mut branches {
                        let rest = terms
                            .iter()
                            .enumerate()
                            .filter(|&(i, _)| i != j)
                            .map(|(_, &(ti, ki))| (ti, -ki.get()));
                        let items: Vec<(NodeId, f64)> =
                            std::iter::once((b.value, 1.0)).chain(rest).collect();
                        let num = self.build_sum(-c.get(), items);
                        b.value = self.build_prod(1.0 / k.get(), [(num, 1)]);
                    }
                    cur = t;
                }
                Node::Mul(k, factors) => {
                    let j = factors.iter().position(|&(f, _)| on_path(f))?;
                    let (base, ex) = factors[j];
                    // base^ex = w / (k prod_{i != j} b_i^e_i)
                    let (n, sign) = (ex.unsigned_abs(), ex.signum());
                    // |ex| = 2^m: m square roots, then the two signs.
                    let m = n.trailing_zeros();
                    let scale = k.get().powi(-sign);
                    if n >> m != 1 || !scale.is_finite() {
                        return None;
                    }
                    let mut next = Vec::with_capacity(branches.len() * 2);
                    for b in &branches {
                        let others = factors
                            .iter()
                            .enumerate()
                            .filter(|&(i, _)| i != j)
                            .map(|(_, &(fi, ei))| (fi, -ei * sign));
                        let items: Vec<(NodeId, i32)> =
                            std::iter::once((b.value, sign)).chain(others).collect();
                        // base^|ex| = (w / (k rest))^sign(ex)
                        let mut w = self.build_prod(scale, items);
                        if m == 0 {
                            next.push(Branch {
                                value: w,
                                nonneg: b.nonneg.clone(),
                            });
                            continue;
                        }
                        for _ in 0..m {
                            w = self.build_func(Func::Sqrt, w);
                        }
                        let minus = self.neg(w);
                        for v in [w, minus] {
                            next.push(Branch {
                                value: v,
                                nonneg: b.nonneg.clone(),
                            });
                        }
                    }
                    if next.len() > MAX_BRANCHES {
                        return None;
                    }
                    branches = next;
                    cur = base;
                }
                Node::Func(f, a) => {
                    for b in &mut branches {
                        b.value = match f {
                            Func::Sqrt => {
                                b.nonneg.push(b.value);
                                self.powi(b.value, 2)
                            }
                            Func::Exp => self.build_func(Func::Ln, b.value),
                            Func::Ln => self.build_func(Func::Exp, b.value),
                            Func::Sin | Func::Cos => return None,
                        };
                    }
                    cur = a;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env(pairs: &[(&str, f64)]) -> HashMap<String, f64> {
        pairs.iter().map(|&(k, v)| (k.to_string(), v)).collect()
    }

    /// Every branch of `e = 0` solved for `var`, evaluated at `at` (the branch's value put
    /// back into `e` must give 0), with its guards' values.
    fn roots(g: &mut Graph, e: NodeId, var: &str, at: &[(&str, f64)]) -> Vec<(f64, Vec<f64>)> {
        let bs = g.isolate(e, var).expect("isolable");
        let env0 = env(at);
        bs.iter()
            .map(|b| {
                let v = g.eval(b.value, &env0);
                let guards: Vec<f64> = b.nonneg.iter().map(|&q| g.eval(q, &env0)).collect();
                if guards.iter().all(|&q| q >= 0.0) {
                    let mut e1 = env0.clone();
                    e1.insert(var.to_string(), v);
                    let r = g.eval(e, &e1);
                    assert!(
                        r.abs() < 1e-12 * (1.0 + v.abs()),
                        "residual {r} at {var} = {v}"
                    );
                }
                (v, guards)
            })
            .collect()
    }

    #[test]
    fn a_linear_occurrence_inverts_sums_and_products() {
        // 3 a b - c/b + 2 = 0  =>  a = (c/b - 2) / (3 b)
        let mut g = Graph::new();
        let (a, b, c) = (g.var("a"), g.var("b"), g.var("c"));
        let ab = g.mul(a, b);
        let three = g.num(3.0);
        let t = g.mul(three, ab);
        let cb = g.div(c, b);
        let s = g.sub(t, cb);
        let two = g.num(2.0);
        let e = g.add(s, two);
        let at = [("b", 1.7), ("c", -0.4)];
        let r = roots(&mut g, e, "a", &at);
        assert_eq!(r.len(), 1);
        let hand = (-0.4 / 1.7 - 2.0) / (3.0 * 1.7);
        assert!(
            (r[0].0 - hand).abs() < 1e-15 * hand.abs(),
            "{} vs {hand}",
            r[0].0
        );
    }

    #[test]
    fn a_square_gives_both_signs_and_a_square_root_a_guard() {
        // sqrt(R^2 - u^2) - w = 0  =>  R = ±sqrt(w^2 + u^2), valid where w >= 0
        let mut g = Graph::new();
        let (rr, u, w) = (g.var("R"), g.var("u"), g.var("w"));
        let r2 = g.powi(rr, 2);
        let u2 = g.powi(u, 2);
        let d = g.sub(r2, u2);
        let s = g.sqrt(d);
        let e = g.sub(s, w);
        let r = roots(&mut g, e, "R", &[("u", -0.3), ("w", 0.4)]);
        assert_eq!(r.len(), 2);
        assert!(
            (r[0].0 - 0.5).abs() < 1e-15 && (r[1].0 + 0.5).abs() < 1e-15,
            "{r:?}"
        );
        assert!(r.iter().all(|(_, gs)| gs.len() == 1 && gs[0] == 0.4));
        // w < 0: no root, said by the guard.
        let r = roots(&mut g, e, "R", &[("u", -0.3), ("w", -0.4)]);
        assert!(r.iter().all(|(_, gs)| gs[0] < 0.0));
    }

    #[test]
    fn negative_and_fourth_powers_exp_and_ln() {
        // 2 / (x^4) - k = 0  =>  x = ±(2/k)^(1/4)
        let mut g = Graph::new();
        let (x, k) = (g.var("x"), g.var("k"));
        let x4 = g.powi(x, -4);
        let two = g.num(2.0);
        let t = g.mul(two, x4);
        let e = g.sub(t, k);
        let r = roots(&mut g, e, "x", &[("k", 0.5)]);
        let hand = (2.0f64 / 0.5).powf(0.25);
        assert_eq!(r.len(), 2);
        assert!((r[0].0 - hand).abs() < 1e-15 && (r[1].0 + hand).abs() < 1e-15);
        // exp(3 ln(y) + 1) - k = 0  =>  y = exp((ln k - 1) / 3)
        let y = g.var("y");
        let ly = g.ln(y);
        let three = g.num(3.0);
        let t = g.mul(three, ly);
        let one = g.num(1.0);
        let a = g.add(t, one);
        let ex = g.exp(a);
        let e = g.sub(ex, k);
        let r = roots(&mut g, e, "y", &[("k", 7.5)]);
        let hand = ((7.5f64.ln() - 1.0) / 3.0).exp();
        assert_eq!(r.len(), 1);
        assert!((r[0].0 - hand).abs() < 1e-14 * hand, "{} vs {hand}", r[0].0);
    }

    #[test]
    fn no_isolation_without_a_single_invertible_occurrence() {
        let mut g = Graph::new();
        let (x, k) = (g.var("x"), g.var("k"));
        // Twice: x^2 + x - k.
        let x2 = g.powi(x, 2);
        let s = g.add(x2, x);
        let e = g.sub(s, k);
        assert_eq!(g.occurrences(e, "x"), 2);
        assert!(g.isolate(e, "x").is_none());
        // Shared subexpression read twice: sqrt(x) + sqrt(x)*k.
        let sx = g.sqrt(x);
        let t = g.mul(sx, k);
        let e = g.add(sx, t);
        assert_eq!(g.occurrences(e, "x"), 2);
        // Odd power, trigonometric, absent.
        let x3 = g.powi(x, 3);
        let e = g.sub(x3, k);
        assert!(g.isolate(e, "x").is_none());
        let sn = g.sin(x);
        let e = g.sub(sn, k);
        assert!(g.isolate(e, "x").is_none());
        assert!(g.isolate(k, "x").is_none());
        // Three nested squares would be eight branches.
        let x2 = g.powi(x, 2);
        let a = g.sub(x2, k);
        let a2 = g.powi(a, 2);
        let b = g.sub(a2, k);
        let b2 = g.powi(b, 2);
        let e = g.sub(b2, k);
        assert_eq!(g.occurrences(e, "x"), 1);
        assert!(g.isolate(e, "x").is_none());
    }
}
