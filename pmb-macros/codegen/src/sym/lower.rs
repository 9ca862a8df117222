//! DAG -> straight-line instructions, the one lowering behind both `emit` and [`Tape`]:
//! integer powers by square and multiply, negative exponents as one division, `-1`
//! coefficients as negation, negative terms as subtraction. Instructions are hash-consed
//! too, so `x*x` is computed once for `x^2` and `x^4`; dead ones are dropped at the end.
//!
//! [`Tape`]: super::Tape

use super::{Func, Graph, Node, NodeId, Real};
use std::collections::HashMap;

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
    fn mono(&mut self, k: f64, fs: &[(NodeId, i32)]) -> usize {
        let mut num = (k != 1.0 && k != -1.0).then(|| self.konst(k));
        let mut den: Option<usize> = None;
        let mut first = true;
        for &(b, e) in fs {
            let p = self.pow(self.reg[&b], e.unsigned_abs());
            if e > 0 {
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

    /// `k * t` for a term of a sum.
    fn term(&mut self, k: f64, t: NodeId) -> usize {
        let g = self.g;
        if let Node::Mul(m, fs) = g.node(t)
            && m.get() == 1.0
        {
            return self.mono(k, fs);
        }
        let r = self.reg[&t];
        if k == 1.0 {
            r
        } else if k == -1.0 {
            self.push(Ins::Neg(r))
        } else {
            let c = self.konst(k);
            self.push(Ins::Mul(c, r))
        }
    }

    /// `c + sum k t`: positive terms, then `+ c`, then negative terms subtracted.
    fn sum(&mut self, c: f64, terms: &[(NodeId, Real)]) -> usize {
        let mut acc: Option<usize> = None;
        for &(t, k) in terms.iter().filter(|(_, k)| k.get() > 0.0) {
            let v = self.term(k.get(), t);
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
        for &(t, k) in terms.iter().filter(|(_, k)| k.get() < 0.0) {
            acc = Some(match acc {
                None => self.term(k.get(), t),
                Some(a) => {
                    let v = self.term(-k.get(), t);
                    self.push(Ins::Sub(a, v))
                }
            });
        }
        let acc = acc.expect("a canonical sum has a term");
        if c < 0.0 {
            let v = self.konst(-c);
            self.push(Ins::Sub(acc, v))
        } else {
            acc
        }
    }
}

pub(crate) fn lower(g: &Graph, roots: &[NodeId]) -> Lowered {
    let mut b = Builder {
        g,
        ins: Vec::new(),
        cse: HashMap::new(),
        reg: HashMap::new(),
    };
    for n in g.reachable(roots) {
        let r = match g.node(n) {
            Node::Num(v) => b.push(Ins::Const(*v)),
            Node::Sym(s) => b.push(Ins::Sym(s.clone())),
            Node::Func(f, a) => {
                let a = b.reg[a];
                b.push(Ins::Func(*f, a))
            }
            Node::Mul(k, fs) => b.mono(k.get(), fs),
            Node::Add(c, terms) => b.sum(c.get(), terms),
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
