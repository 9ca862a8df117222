//! Canonical forms (module docs of `sym`): every node is created here, already simplified.
//!
//! Folding rule: a constant result is kept only when it is finite and came from finite
//! inputs; otherwise the operation stays symbolic. So `1/0`, `ln(0)`, `sqrt(-1)` stay
//! visible in the expression (and evaluate to inf/NaN at run time like the Rust they
//! become), and no NaN/inf constant ever appears from folding. When a coefficient product
//! would overflow, the operand is kept unflattened (correct value, merely less canonical).
//!
//! `0 * u` is 0 whatever `u` (so are `u - u` and `u/u = 1`): the value wherever `u` is
//! finite, which is the domain of a path that uses it. A *constant* `u` that is not finite
//! (`ln(-1)`, `1/0`) would make that silently wrong, so a declaration containing one is
//! refused at its span before it reaches the graph (`plan::lower`); symbolic `u` such as
//! `0*ln(x)` folds, and what `ln(x)` does at `x <= 0` is no part of the family.

use super::graph::{EXPONENT_CAP, Graph, Node, NodeId, Real};
use crate::functions::Func;

/// `k * v` when both and the result are finite.
fn fold_mul(k: f64, v: f64) -> Option<f64> {
    let p = k * v;
    (k.is_finite() && v.is_finite() && p.is_finite()).then_some(p)
}

fn fold_add(a: f64, b: f64) -> Option<f64> {
    let s = a + b;
    (a.is_finite() && b.is_finite() && s.is_finite()).then_some(s)
}

/// `v` within `±EXPONENT_CAP`, and whether it had to be clamped.
fn clamp_exponent(v: i64) -> (i32, bool) {
    let cap = i64::from(EXPONENT_CAP);
    // In range after the clamp, so the conversion cannot fail.
    let c = i32::try_from(v.clamp(-cap, cap)).unwrap_or(EXPONENT_CAP);
    (c, v.abs() > cap)
}

/// `v^e` when finite.
fn fold_pow(v: f64, e: i32) -> Option<f64> {
    let p = v.powi(e);
    (v.is_finite() && p.is_finite()).then_some(p)
}

impl Graph {
    /// An exponent computed exactly, clamped to `±EXPONENT_CAP` (noted in the graph).
    fn exponent(&mut self, v: i64) -> i32 {
        let (e, clamped) = clamp_exponent(v);
        self.clamped |= clamped;
        e
    }

    /// `c0 + sum k_i n_i` in canonical form.
    pub(crate) fn build_sum(
        &mut self,
        c0: f64,
        items: impl IntoIterator<Item = (NodeId, f64)>,
    ) -> NodeId {
        let mut c = c0;
        let mut terms: Vec<(NodeId, f64)> = Vec::new();
        let mut work: Vec<(NodeId, f64)> = items.into_iter().collect();
        // Flatten nested sums and pull coefficients out of products.
        while let Some((n, k)) = work.pop() {
            if k == 0.0 {
                continue;
            }
            match self.node(n) {
                Node::Num(v) => match fold_mul(k, v.get()).and_then(|p| fold_add(c, p)) {
                    Some(s) => c = s,
                    None => terms.push((n, k)),
                },
                Node::Add(c2, t2) => {
                    let scaled: Option<Vec<(NodeId, f64)>> = t2
                        .iter()
                        .map(|&(t, k2)| fold_mul(k, k2.get()).map(|p| (t, p)))
                        .collect();
                    match (scaled, fold_mul(k, c2.get()).and_then(|p| fold_add(c, p))) {
                        (Some(s), Some(cc)) => {
                            c = cc;
                            // Terms of a canonical sum are never sums: no further work.
                            terms.extend(s);
                        }
                        _ => terms.push((n, k)),
                    }
                }
                Node::Mul(m, fs) => match fold_mul(k, m.get()) {
                    Some(km) if m.get() != 1.0 => {
                        let fs = fs.clone();
                        let core = self.core_of(fs);
                        if matches!(self.node(core), Node::Add(..)) {
                            work.push((core, km));
                        } else {
                            terms.push((core, km));
                        }
                    }
                    _ => terms.push((n, k)),
                },
                _ => terms.push((n, k)),
            }
        }
        // Collect like terms.
        terms.sort_by_key(|&(n, _)| n);
        let mut merged: Vec<(NodeId, f64)> = Vec::with_capacity(terms.len());
        for (n, k) in terms {
            if let Some(last) = merged.last_mut()
                && last.0 == n
                && let Some(s) = fold_add(last.1, k)
            {
                last.1 = s;
                continue;
            }
            merged.push((n, k));
        }
        merged.retain(|&(_, k)| k != 0.0);
        match merged.as_slice() {
            [] => self.num(c),
            &[(t, k)] if c == 0.0 => self.build_prod(k, [(t, 1)]),
            _ => self.intern(Node::Add(
                Real::new(c),
                merged.into_iter().map(|(n, k)| (n, Real::new(k))).collect(),
            )),
        }
    }

    /// The coefficient-1 product of canonical factors (a lone `b^1` is `b` itself).
    fn core_of(&mut self, fs: Vec<(NodeId, i32)>) -> NodeId {
        match fs.as_slice() {
            &[(b, 1)] => b,
            _ => self.intern(Node::Mul(Real::new(1.0), fs)),
        }
    }

    /// `k0 * prod n_i^e_i` in canonical form.
    pub(crate) fn build_prod(
        &mut self,
        k0: f64,
        items: impl IntoIterator<Item = (NodeId, i32)>,
    ) -> NodeId {
        let mut k = k0;
        let mut fs: Vec<(NodeId, i32)> = Vec::new();
        let items: Vec<(NodeId, i32)> = items.into_iter().collect();
        let mut work: Vec<(NodeId, i32)> = items
            .into_iter()
            .map(|(n, e)| (n, self.exponent(i64::from(e))))
            .collect();
        while let Some((n, e)) = work.pop() {
            if e == 0 {
                continue;
            }
            match self.node(n).clone() {
                // `sqrt(u)^(2q + r) = u^q sqrt(u)^r` (`r` in -1..=1), valid wherever the
                // square root is real (the domain of a path that uses it).
                Node::Func(Func::Sqrt, u) if e.abs() >= 2 && self.as_const(u).is_none() => {
                    let (q, r) = (e / 2, e % 2);
                    work.push((u, q));
                    if r != 0 {
                        fs.push((n, r));
                    }
                }
                Node::Num(v) => match fold_pow(v.get(), e).and_then(|p| fold_mul(k, p)) {
                    Some(p) => k = p,
                    None => fs.push((n, e)),
                },
                Node::Mul(m, f2) => {
                    match fold_pow(m.get(), e).and_then(|p| fold_mul(k, p)) {
                        Some(p) => k = p,
                        None => {
                            let mn = self.num(m.get());
                            fs.push((mn, e));
                        }
                    }
                    for (b, e2) in f2 {
                        let be = self.exponent(i64::from(e2) * i64::from(e));
                        work.push((b, be));
                    }
                }
                Node::Add(..) => match self.negated_sum(n) {
                    // Sign normalisation: `(-u)^e = (-1)^e u^e`.
                    Some(m) => {
                        if e % 2 != 0 {
                            k = -k;
                        }
                        fs.push((m, e));
                    }
                    None => fs.push((n, e)),
                },
                _ => fs.push((n, e)),
            }
        }
        if k == 0.0 {
            return self.num(0.0);
        }
        // Collect powers of the same base.
        fs.sort_by_key(|&(b, _)| b);
        let mut merged: Vec<(NodeId, i32)> = Vec::with_capacity(fs.len());
        for (b, e) in fs {
            match merged.last().copied() {
                Some((lb, le)) if lb == b => {
                    let sum = self.exponent(i64::from(le) + i64::from(e));
                    if let Some(last) = merged.last_mut() {
                        last.1 = sum;
                    }
                }
                _ => merged.push((b, e)),
            }
        }
        merged.retain(|&(_, e)| e != 0);
        // Powers combined into `sqrt(u)^2` or beyond: once more through the rule above.
        if merged.iter().any(|&(b, e)| {
            e.abs() >= 2
                && matches!(*self.node(b), Node::Func(Func::Sqrt, u) if self.as_const(u).is_none())
        }) {
            return self.build_prod(k, merged);
        }
        // Opaque constants may fold now that their exponents are combined.
        let mut i = 0;
        while i < merged.len() {
            let (b, e) = merged[i];
            if let Node::Num(v) = self.node(b)
                && let Some(p) = fold_pow(v.get(), e).and_then(|p| fold_mul(k, p))
            {
                k = p;
                merged.remove(i);
                continue;
            }
            i += 1;
        }
        if k == 0.0 {
            return self.num(0.0);
        }
        match merged.as_slice() {
            [] => self.num(k),
            &[(b, 1)] if k == 1.0 => b,
            &[(b, 1)] => {
                if let Node::Add(c, t) = self.node(b) {
                    // Distribute a constant over a single sum: `2(a+b) = 2a + 2b`.
                    let c = fold_mul(k, c.get());
                    let t: Option<Vec<(NodeId, f64)>> = t
                        .iter()
                        .map(|&(n, kt)| fold_mul(k, kt.get()).map(|p| (n, p)))
                        .collect();
                    if let (Some(c), Some(t)) = (c, t) {
                        return self.build_sum(c, t);
                    }
                }
                self.intern(Node::Mul(Real::new(k), merged))
            }
            _ => self.intern(Node::Mul(Real::new(k), merged)),
        }
    }

    /// A sum whose terms carry negative powers, over their common denominator `D` (each base
    /// at its most negative power) when the numerator `sum * D` simplifies to fewer terms:
    /// `1/s + x^2/s^3` with `s = sqrt(u)`, `u = R^2 - x^2` is `(u + x^2)/(u s) = R^2/(u s)`.
    /// Anything else (no negative powers, no cancellation) is returned unchanged.
    pub(crate) fn combine_fractions_impl(&mut self, e: NodeId) -> NodeId {
        let Node::Add(c, terms) = self.node(e).clone() else {
            return e;
        };
        let mut den: Vec<(NodeId, i32)> = Vec::new();
        for &(t, _) in &terms {
            if let Node::Mul(_, fs) = self.node(t) {
                for &(b, x) in fs.iter().filter(|f| f.1 < 0) {
                    match den.iter_mut().find(|d| d.0 == b) {
                        Some(d) => d.1 = d.1.max(-x),
                        None => den.push((b, -x)),
                    }
                }
            }
        }
        if den.is_empty() {
            return e;
        }
        let d = self.build_prod(1.0, den);
        let mut items: Vec<(NodeId, f64)> = Vec::with_capacity(terms.len() + 1);
        for &(t, k) in &terms {
            items.push((self.build_prod(1.0, [(t, 1), (d, 1)]), k.get()));
        }
        items.push((d, c.get()));
        let num = self.build_sum(0.0, items);
        let count = |g: &Graph, n: NodeId| match g.node(n) {
            Node::Add(c, t) => t.len() + usize::from(c.get() != 0.0),
            _ => 1,
        };
        if count(self, num) < count(self, e) {
            self.build_prod(1.0, [(num, 1), (d, -1)])
        } else {
            e
        }
    }

    /// For a sum whose leading term has a negative coefficient, the negated sum.
    fn negated_sum(&mut self, n: NodeId) -> Option<NodeId> {
        let Node::Add(c, t) = self.node(n) else {
            return None;
        };
        if t.first().is_none_or(|&(_, k)| k.get() >= 0.0) {
            return None;
        }
        let neg = Node::Add(
            Real::new(-c.get()),
            t.iter().map(|&(n, k)| (n, Real::new(-k.get()))).collect(),
        );
        Some(self.intern(neg))
    }

    /// `Some(u)` when `a = -u` structurally: a product with a negative coefficient or a sum
    /// with a negative leading term. Used to make `sin`/`cos` parity structural.
    pub(crate) fn negated(&mut self, a: NodeId) -> Option<NodeId> {
        match self.node(a).clone() {
            Node::Mul(k, fs) if k.get() < 0.0 => Some(self.build_prod(-k.get(), fs)),
            Node::Add(..) => self.negated_sum(a),
            _ => None,
        }
    }

    pub(crate) fn build_func(&mut self, f: Func, a: NodeId) -> NodeId {
        if let Some(v) = self.as_const(a) {
            let r = f.apply(v);
            if v.is_finite() && r.is_finite() {
                return self.num(r);
            }
            return self.intern(Node::Func(f, a));
        }
        match f {
            // ln(exp(u)) = u holds for every real u; exp(ln(u)) = u only for u > 0: not done.
            Func::Ln => {
                if let Node::Func(Func::Exp, u) = *self.node(a) {
                    return u;
                }
            }
            Func::Sin => {
                if let Some(u) = self.negated(a) {
                    let s = self.build_func(Func::Sin, u);
                    return self.neg(s);
                }
            }
            Func::Cos => {
                if let Some(u) = self.negated(a) {
                    return self.build_func(Func::Cos, u);
                }
            }
            Func::Sqrt | Func::Exp => {}
        }
        self.intern(Node::Func(f, a))
    }
}
