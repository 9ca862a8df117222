//! Derivative and substitution: one pass over the nodes reachable from the root in
//! ascending id order (children first), memoised per node, so shared subtrees are
//! handled once and nothing recurses.

use super::graph::{Graph, Node, NodeId};
use crate::functions::Func;
use std::collections::HashMap;

impl Graph {
    pub(crate) fn diff_impl(&mut self, e: NodeId, var: &str) -> NodeId {
        let order = self.reachable(&[e]);
        let zero = self.num(0.0);
        let mut d: HashMap<NodeId, NodeId> = HashMap::with_capacity(order.len());
        for n in order {
            let dn = match self.node(n).clone() {
                Node::Num(_) => zero,
                Node::Sym(s) => {
                    if s == var {
                        self.num(1.0)
                    } else {
                        zero
                    }
                }
                Node::Add(_, terms) => {
                    let parts: Vec<(NodeId, f64)> =
                        terms.iter().map(|&(t, k)| (d[&t], k.get())).collect();
                    self.build_sum(0.0, parts)
                }
                Node::Mul(k, fs) => {
                    // Product rule over the factors: sum_i k e_i b_i^(e_i-1) b_i' prod_j b_j^e_j.
                    let mut parts: Vec<(NodeId, f64)> = Vec::new();
                    for (i, &(b, ei)) in fs.iter().enumerate() {
                        let db = d[&b];
                        if self.is_zero(db) {
                            continue;
                        }
                        let mut rest = fs.clone();
                        rest[i].1 = ei - 1;
                        rest.push((db, 1));
                        // `k e_i` folded when finite; else `e_i` stays a factor of its own.
                        let mut c = k.get() * f64::from(ei);
                        if !c.is_finite() {
                            let n = self.num(f64::from(ei));
                            rest.push((n, 1));
                            c = k.get();
                        }
                        let term = self.build_prod(c, rest);
                        parts.push((term, 1.0));
                    }
                    self.build_sum(0.0, parts)
                }
                Node::Func(f, a) => {
                    let da = d[&a];
                    if self.is_zero(da) {
                        zero
                    } else {
                        match f {
                            // (sqrt u)' = u' / (2 sqrt u)
                            Func::Sqrt => self.build_prod(0.5, [(da, 1), (n, -1)]),
                            Func::Sin => {
                                let c = self.build_func(Func::Cos, a);
                                self.mul(c, da)
                            }
                            Func::Cos => {
                                let s = self.build_func(Func::Sin, a);
                                self.build_prod(-1.0, [(s, 1), (da, 1)])
                            }
                            Func::Exp => self.mul(n, da),
                            Func::Ln => self.div(da, a),
                        }
                    }
                }
            };
            d.insert(n, dn);
        }
        d[&e]
    }

    pub(crate) fn subst_impl(&mut self, e: NodeId, with: &[(&str, NodeId)]) -> NodeId {
        let order = self.reachable(&[e]);
        let mut m: HashMap<NodeId, NodeId> = HashMap::with_capacity(order.len());
        for n in order {
            let node = self.node(n).clone();
            let unchanged = node.children().iter().all(|c| m[c] == *c);
            let r = match node {
                Node::Sym(s) => with.iter().find(|(v, _)| *v == s).map_or(n, |&(_, w)| w),
                _ if unchanged => n,
                Node::Num(_) => n,
                Node::Add(c, terms) => {
                    let parts: Vec<(NodeId, f64)> =
                        terms.iter().map(|&(t, k)| (m[&t], k.get())).collect();
                    self.build_sum(c.get(), parts)
                }
                Node::Mul(k, fs) => {
                    let parts: Vec<(NodeId, i32)> = fs.iter().map(|&(b, e)| (m[&b], e)).collect();
                    self.build_prod(k.get(), parts)
                }
                Node::Func(f, a) => self.build_func(f, m[&a]),
            };
            m.insert(n, r);
        }
        m[&e]
    }
}
