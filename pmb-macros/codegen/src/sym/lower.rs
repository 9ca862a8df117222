//! DAG -> straight-line instructions, the one lowering behind both `emit` and [`Tape`]:
//! integer powers by square and multiply, negative exponents as one division, `-1`
//! coefficients as negation, negative terms as subtraction. A base shared by several
//! denominators is inverted once (`1/d`) and multiplied in where that saves divisions
//! ([`shared_denominators`]): a division costs several multiplications' latency, and rustc
//! does not make this rewrite itself (it changes rounding by an ulp). Instructions are
//! hash-consed too, so `x*x` is computed once for `x^2` and `x^4`; dead ones are dropped at the
//! end.
//!
//! [`Tape`]: super::Tape

use super::graph::{Graph, Node, NodeId, Real};
use crate::functions::Func;
use std::collections::{HashMap, HashSet};

/// One instruction; operands are indices of earlier instructions.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Ins {
    Const(Real),
    Sym(String),
    Add(usize, usize),
    Sub(usize, usize),
    Mul(usize, usize),
    Div(usize, usize),
    Neg(usize),
    Func(Func, usize),
}

impl Ins {
    pub(crate) fn operands(&self) -> impl Iterator<Item = usize> {
        let (a, b) = match *self {
            Ins::Const(_) | Ins::Sym(_) => (None, None),
            Ins::Add(a, b) | Ins::Sub(a, b) | Ins::Mul(a, b) | Ins::Div(a, b) => (Some(a), Some(b)),
            Ins::Neg(a) | Ins::Func(_, a) => (Some(a), None),
        };
        a.into_iter().chain(b)
    }

    fn remap(&self, f: impl Fn(usize) -> usize) -> Ins {
        match self {
            Ins::Const(_) | Ins::Sym(_) => self.clone(),
            Ins::Add(a, b) => Ins::Add(f(*a), f(*b)),
            Ins::Sub(a, b) => Ins::Sub(f(*a), f(*b)),
            Ins::Mul(a, b) => Ins::Mul(f(*a), f(*b)),
            Ins::Div(a, b) => Ins::Div(f(*a), f(*b)),
            Ins::Neg(a) => Ins::Neg(f(*a)),
            Ins::Func(g, a) => Ins::Func(*g, f(*a)),
        }
    }
}

/// The factors of one monomial, `prod b^e`.
type Factors = Vec<(NodeId, i32)>;
/// One term `k * prod b^e` of a sum.
type Item = (f64, Factors);

/// The lowered program: instructions in dependency order and the index of each root.
pub(crate) struct Lowered {
    pub(crate) ins: Vec<Ins>,
    pub(crate) roots: Vec<usize>,
}

struct Builder<'g> {
    g: &'g Graph,
    ins: Vec<Ins>,
    cse: HashMap<Ins, usize>,
    reg: HashMap<NodeId, usize>,
    /// The sums lowered so far (candidates for sharing, [`Builder::contained_sum`]).
    sums: Vec<NodeId>,
    /// The products with a denominator lowered so far ([`Builder::contained_quotient`]).
    quotients: Vec<NodeId>,
    /// Denominator bases multiplied in as `1/b` ([`shared_denominators`]).
    shared_denominators: HashSet<NodeId>,
}

impl Builder<'_> {
    fn push(&mut self, i: Ins) -> usize {
        if let Some(&r) = self.cse.get(&i) {
            return r;
        }
        self.ins.push(i.clone());
        self.cse.insert(i, self.ins.len() - 1);
        self.ins.len() - 1
    }

    fn konst(&mut self, v: f64) -> usize {
        self.push(Ins::Const(Real::new(v)))
    }

    /// `r^e`, `e >= 1`, by square and multiply (depth log2 e).
    fn pow(&mut self, r: usize, e: u32) -> usize {
        if e == 1 {
            r
        } else if e.is_multiple_of(2) {
            let h = self.pow(r, e / 2);
            self.push(Ins::Mul(h, h))
        } else {
            let h = self.pow(r, e - 1);
            self.push(Ins::Mul(h, r))
        }
    }

    /// `k * prod b^e`: `k*num/den`, the coefficient first, `-1` as a negated first factor.
    /// A quotient already lowered with the same denominator and part of the numerator is
    /// reused (`x^2/s` as `x * (x/s)`): one division less.
    fn mono(&mut self, k: f64, fs: &[(NodeId, i32)]) -> usize {
        if let Some((p, kp, pfs)) = self.contained_quotient(fs) {
            let kr = k / kp;
            if kr.is_finite() && kr * kp == k {
                let mut extra: Vec<(NodeId, i32)> = Vec::new();
                for &(b, e) in fs.iter().filter(|f| f.1 > 0) {
                    let used = pfs.iter().find(|f| f.0 == b).map_or(0, |f| f.1);
                    if e > used {
                        extra.push((b, e - used));
                    }
                }
                let rp = self.reg[&p];
                return if extra.is_empty() && kr == 1.0 {
                    rp
                } else if extra.is_empty() && kr == -1.0 {
                    self.push(Ins::Neg(rp))
                } else if extra.is_empty() {
                    let c = self.konst(kr);
                    self.push(Ins::Mul(c, rp))
                } else {
                    let r = self.mono_plain(kr, &extra);
                    self.push(Ins::Mul(r, rp))
                };
            }
        }
        self.mono_plain(k, fs)
    }

    /// The largest lowered product `kp * prod` with exactly the denominator of `fs` and a
    /// numerator dividing that of `fs`: `(node, kp, its factors)`.
    fn contained_quotient(&self, fs: &[(NodeId, i32)]) -> Option<(NodeId, f64, Factors)> {
        if !fs.iter().any(|f| f.1 < 0) {
            return None;
        }
        let g = self.g;
        let mut best: Option<(NodeId, f64, Factors, i64)> = None;
        for &p in &self.quotients {
            let Node::Mul(kp, pfs) = g.node(p) else {
                continue;
            };
            let same_den = pfs.iter().filter(|f| f.1 < 0).count()
                == fs.iter().filter(|f| f.1 < 0).count()
                && pfs.iter().filter(|f| f.1 < 0).all(|f| fs.contains(f));
            let divides = pfs
                .iter()
                .filter(|f| f.1 > 0)
                .all(|f| fs.iter().any(|o| o.0 == f.0 && o.1 >= f.1));
            let size: i64 = pfs.iter().filter(|f| f.1 > 0).map(|f| i64::from(f.1)).sum();
            if same_den && divides && best.as_ref().is_none_or(|b| b.3 < size) {
                best = Some((p, kp.get(), pfs.clone(), size));
            }
        }
        best.map(|(p, kp, pfs, _)| (p, kp, pfs))
    }

    fn mono_plain(&mut self, k: f64, fs: &[(NodeId, i32)]) -> usize {
        let mut num = (k != 1.0 && k != -1.0).then(|| self.konst(k));
        let mut den: Option<usize> = None;
        let mut first = true;
        for &(b, e) in fs {
            let shared = e < 0 && self.shared_denominators.contains(&b);
            let base = if shared {
                let one = self.konst(1.0);
                self.push(Ins::Div(one, self.reg[&b]))
            } else {
                self.reg[&b]
            };
            let p = self.pow(base, e.unsigned_abs());
            if e > 0 || shared {
                let p = if first && k == -1.0 {
                    self.push(Ins::Neg(p))
                } else {
                    p
                };
                first = false;
                num = Some(match num {
                    None => p,
                    Some(a) => self.push(Ins::Mul(a, p)),
                });
            } else {
                den = Some(match den {
                    None => p,
                    Some(a) => self.push(Ins::Mul(a, p)),
                });
            }
        }
        let num = num.unwrap_or_else(|| self.konst(k));
        match den {
            Some(d) => self.push(Ins::Div(num, d)),
            None => num,
        }
    }

    /// `c + sum k t`: first the largest already-lowered sums it contains, each possibly
    /// scaled by one constant (`p - x p'` reuses `p`; `2a + 2b` reuses `a + b`), then the
    /// rest as a polynomial ([`Builder::poly`]).
    fn sum(&mut self, c: f64, terms: &[(NodeId, Real)]) -> usize {
        let mut rest: Vec<(NodeId, f64)> = terms.iter().map(|&(t, k)| (t, k.get())).collect();
        let mut c = c;
        let mut parts: Vec<(usize, f64)> = Vec::new();
        while let Some((a, scale, ca)) = self.contained_sum(c, &rest) {
            let Node::Add(_, at) = self.g.node(a) else {
                unreachable!("contained_sum returns sums")
            };
            rest.retain(|r| !at.iter().any(|&(t, _)| t == r.0));
            c -= scale * ca;
            parts.push((self.reg[&a], scale));
        }
        // One positive part (the constant or a term) and two or more negative terms:
        // `d - (a + b ...)`, so the inner Horner chain only adds, as one writes
        // `d - ((5a x^2 + 3b) x^2 + c) x^2` by hand (alternating signs made LLVM pack two
        // such chains into vectors with add/sub blends).
        let negative = rest.iter().filter(|r| r.1 < 0.0).count();
        let positive = rest.len() - negative + usize::from(c > 0.0);
        if parts.is_empty() && c >= 0.0 && negative >= 2 && positive == 1 {
            let pos = match rest.iter().find(|r| r.1 > 0.0) {
                Some(&(t, k)) => {
                    let fs = self.factors(t);
                    self.mono(k, &fs)
                }
                None => self.konst(c),
            };
            let items = rest
                .iter()
                .filter(|r| r.1 < 0.0)
                .map(|&(t, k)| (-k, self.factors(t)))
                .collect();
            let r = self.poly(0.0, items);
            return self.push(Ins::Sub(pos, r));
        }
        if !rest.is_empty() || c != 0.0 || parts.is_empty() {
            // After shared sums, an all-negative rest is subtracted: `p - x p'`.
            let sign = if !parts.is_empty() && c <= 0.0 && rest.iter().all(|r| r.1 < 0.0) {
                -1.0
            } else {
                1.0
            };
            let items = rest
                .iter()
                .map(|&(t, k)| (sign * k, self.factors(t)))
                .collect();
            let r = self.poly(sign * c, items);
            parts.push((r, sign));
        }
        self.signed_sum(&parts)
    }

    /// The largest lowered sum `A` (two or more parts) with `k A` a part of `c + rest` for one
    /// exact constant `k`: `(A, k, A's constant)`.
    fn contained_sum(&self, c: f64, rest: &[(NodeId, f64)]) -> Option<(NodeId, f64, f64)> {
        let mut best: Option<(NodeId, f64, f64, usize)> = None;
        for &a in &self.sums {
            let Node::Add(ca, at) = self.g.node(a) else {
                continue;
            };
            let ca = ca.get();
            let size = at.len() + usize::from(ca != 0.0);
            if size < 2 || at.len() > rest.len() || best.is_some_and(|b| b.3 >= size) {
                continue;
            }
            let Some(scale) = rest
                .iter()
                .find(|r| r.0 == at[0].0)
                .map(|r| r.1 / at[0].1.get())
            else {
                continue;
            };
            let exact = |ka: f64, ks: f64| scale * ka == ks;
            let all = at
                .iter()
                .all(|&(t, ka)| rest.iter().any(|r| r.0 == t && exact(ka.get(), r.1)));
            if all && (ca == 0.0 || exact(ca, c)) && scale.is_finite() && scale != 0.0 {
                best = Some((a, scale, ca, size));
            }
        }
        best.map(|(a, k, ca, _)| (a, k, ca))
    }

    /// A term's factors (a coefficient-1 product's, else the term itself to the first power).
    fn factors(&self, t: NodeId) -> Factors {
        match self.g.node(t) {
            Node::Mul(m, fs) if m.get() == 1.0 => fs.clone(),
            _ => vec![(t, 1)],
        }
    }

    /// `sum s_i v_i` for registers `v_i`: positive parts added, negative ones subtracted.
    fn signed_sum(&mut self, parts: &[(usize, f64)]) -> usize {
        let mut acc: Option<usize> = None;
        let scaled = |b: &mut Self, r: usize, s: f64| {
            if s == 1.0 {
                r
            } else {
                let k = b.konst(s);
                b.push(Ins::Mul(k, r))
            }
        };
        for &(r, s) in parts.iter().filter(|p| p.1 > 0.0) {
            let v = scaled(self, r, s);
            acc = Some(match acc {
                None => v,
                Some(a) => self.push(Ins::Add(a, v)),
            });
        }
        for &(r, s) in parts.iter().filter(|p| p.1 < 0.0) {
            acc = Some(match acc {
                None if s == -1.0 => self.push(Ins::Neg(r)),
                None => scaled(self, r, s),
                Some(a) => {
                    let v = scaled(self, r, -s);
                    self.push(Ins::Sub(a, v))
                }
            });
        }
        acc.expect("a sum has a part")
    }

    /// `c + sum k_i prod f_i` in Horner form in the symbol that is a factor of the most terms
    /// (two or more): the terms grouped by its power `e`, `C_e` each (recursively in the
    /// remaining symbols), then `((C_e1 v^(e1-e2) + C_e2) v^(e2-e3) + ...) v^em`: an even
    /// polynomial is nested in `v^2`, and `a v^3 + b v` is `(a v^2 + b) v`. Without such a
    /// symbol, the plain sum.
    fn poly(&mut self, c: f64, items: Vec<Item>) -> usize {
        let g = self.g;
        let mut counts: Vec<(NodeId, usize)> = Vec::new();
        for (_, fs) in &items {
            for &(b, e) in fs {
                if e > 0 && matches!(g.node(b), Node::Sym(_)) {
                    match counts.iter_mut().find(|x| x.0 == b) {
                        Some(x) => x.1 += 1,
                        None => counts.push((b, 1)),
                    }
                }
            }
        }
        // Most terms first, then the smallest id (deterministic).
        let var = counts
            .iter()
            .filter(|x| x.1 >= 2)
            .max_by_key(|x| (x.1, std::cmp::Reverse(x.0)))
            .map(|x| x.0);
        let Some(v) = var else {
            return self.linear_sum(c, &items);
        };
        // Groups by the power of `v`, highest first; power 0 holds the constant.
        let mut groups: Vec<(i32, f64, Vec<Item>)> = Vec::new();
        let mut group = |e: i32, item: Option<Item>, c: f64| {
            let at = match groups.iter().position(|gr| gr.0 == e) {
                Some(i) => i,
                None => {
                    groups.push((e, 0.0, Vec::new()));
                    groups.len() - 1
                }
            };
            groups[at].1 += c;
            groups[at].2.extend(item);
        };
        if c != 0.0 {
            group(0, None, c);
        }
        for (k, fs) in items {
            match fs.iter().position(|&(b, e)| b == v && e > 0) {
                Some(i) => {
                    let e = fs[i].1;
                    let mut rest = fs;
                    rest.remove(i);
                    group(e, Some((k, rest)), 0.0);
                }
                None => group(0, Some((k, fs)), 0.0),
            }
        }
        groups.sort_by_key(|gr| std::cmp::Reverse(gr.0));
        let rv = self.reg[&v];
        let mut groups = groups.into_iter();
        let (mut e_prev, c0, items0) = groups.next().expect("a group");
        let mut acc = self.poly(c0, items0);
        for (e, ce, items) in groups {
            let p = self.pow(rv, (e_prev - e).unsigned_abs());
            let scaled = self.push(Ins::Mul(acc, p));
            // A group whose terms are all negative is subtracted.
            let negative = ce <= 0.0 && items.iter().all(|(k, _)| *k < 0.0);
            acc = if negative {
                let items = items.into_iter().map(|(k, fs)| (-k, fs)).collect();
                let v = self.poly(-ce, items);
                self.push(Ins::Sub(scaled, v))
            } else {
                let v = self.poly(ce, items);
                self.push(Ins::Add(scaled, v))
            };
            e_prev = e;
        }
        if e_prev > 0 {
            let p = self.pow(rv, e_prev.unsigned_abs());
            acc = self.push(Ins::Mul(acc, p));
        }
        acc
    }

    /// `c + sum k_i prod f_i` term by term: positive terms, then `+ c`, then negative terms
    /// subtracted (a lone constant or product as it is).
    fn linear_sum(&mut self, c: f64, items: &[Item]) -> usize {
        let mut acc: Option<usize> = None;
        for (k, fs) in items.iter().filter(|(k, _)| *k > 0.0) {
            let v = self.mono(*k, fs);
            acc = Some(match acc {
                None => v,
                Some(a) => self.push(Ins::Add(a, v)),
            });
        }
        if c > 0.0 {
            let v = self.konst(c);
            acc = Some(match acc {
                None => v,
                Some(a) => self.push(Ins::Add(a, v)),
            });
        }
        for (k, fs) in items.iter().filter(|(k, _)| *k < 0.0) {
            acc = Some(match acc {
                None => self.mono(*k, fs),
                Some(a) => {
                    let v = self.mono(-k, fs);
                    self.push(Ins::Sub(a, v))
                }
            });
        }
        let Some(acc) = acc else {
            // A lone non-positive constant.
            return self.konst(c);
        };
        if c < 0.0 {
            let v = self.konst(-c);
            self.push(Ins::Sub(acc, v))
        } else {
            acc
        }
    }
}

/// The denominator bases worth inverting once, among the products in `nodes`: a denominator
/// whose bases are all inverted needs no division, so inverting the set `S` costs `|S|`
/// divisions plus one per distinct denominator with a base outside `S` (products with the
/// same denominator share one quotient, [`Builder::contained_quotient`]). Start from the bases
/// of two or more distinct denominators and drop any whose inversion removes at most one
/// division (`x/s` and `y/(u s)` keep dividing: inverting `s` alone would not save one).
fn shared_denominators(g: &Graph, nodes: &[NodeId]) -> HashSet<NodeId> {
    let mut dens: Vec<Vec<(NodeId, i32)>> = nodes
        .iter()
        .filter_map(|&n| match g.node(n) {
            Node::Mul(_, fs) => Some(fs.iter().filter(|f| f.1 < 0).copied().collect()),
            _ => None,
        })
        .filter(|d: &Vec<(NodeId, i32)>| !d.is_empty())
        .collect();
    dens.sort();
    dens.dedup();
    let dens: Vec<Vec<NodeId>> = dens
        .into_iter()
        .map(|d| d.into_iter().map(|f| f.0).collect())
        .collect();
    let mut set: Vec<NodeId> = Vec::new();
    for d in &dens {
        for &b in d {
            if !set.contains(&b) && dens.iter().filter(|o| o.contains(&b)).count() >= 2 {
                set.push(b);
            }
        }
    }
    set.sort();
    loop {
        let saved = |b: NodeId, set: &[NodeId]| {
            dens.iter()
                .filter(|d| d.contains(&b) && d.iter().all(|x| set.contains(x)))
                .count()
        };
        let Some(i) = (0..set.len()).find(|&i| saved(set[i], &set) <= 1) else {
            break;
        };
        set.remove(i);
    }
    set.into_iter().collect()
}

pub(crate) fn lower(g: &Graph, roots: &[NodeId]) -> Lowered {
    let nodes = g.reachable(roots);
    let mut b = Builder {
        g,
        ins: Vec::new(),
        cse: HashMap::new(),
        reg: HashMap::new(),
        sums: Vec::new(),
        quotients: Vec::new(),
        shared_denominators: shared_denominators(g, &nodes),
    };
    for &n in &nodes {
        let r = match g.node(n) {
            Node::Num(v) => b.push(Ins::Const(*v)),
            Node::Sym(s) => b.push(Ins::Sym(s.clone())),
            Node::Func(f, a) => {
                let a = b.reg[a];
                b.push(Ins::Func(*f, a))
            }
            Node::Mul(k, fs) => {
                let r = b.mono(k.get(), fs);
                if fs.iter().any(|f| f.1 < 0) {
                    b.quotients.push(n);
                }
                r
            }
            Node::Add(c, terms) => {
                let r = b.sum(c.get(), terms);
                b.sums.push(n);
                r
            }
        };
        b.reg.insert(n, r);
    }
    let roots: Vec<usize> = roots.iter().map(|r| b.reg[r]).collect();
    // Dead code: nodes lowered only as parts of a sum's `k * t` term are never read.
    let mut live = vec![false; b.ins.len()];
    for &r in &roots {
        live[r] = true;
    }
    for i in (0..b.ins.len()).rev() {
        if live[i] {
            for o in b.ins[i].operands() {
                live[o] = true;
            }
        }
    }
    let mut new_index = vec![usize::MAX; b.ins.len()];
    let mut ins = Vec::new();
    for (i, x) in b.ins.iter().enumerate() {
        if live[i] {
            new_index[i] = ins.len();
            ins.push(x.remap(|o| new_index[o]));
        }
    }
    Lowered {
        ins,
        roots: roots.iter().map(|&r| new_index[r]).collect(),
    }
}
