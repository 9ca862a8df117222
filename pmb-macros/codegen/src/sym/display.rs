//! Infix text for compile-error messages and tests: `4*a*x^3 + 2*b*x`, `c - sqrt(R^2 - x^2)`,
//! `-x/(y*z^2)`. Built bottom-up in id order (no recursion); parentheses by precedence.

use super::graph::{Graph, Node, NodeId, Real};

const D_SUM: u8 = 1;
const D_PROD: u8 = 2;
const D_NEG: u8 = 3;
const D_POW: u8 = 4;
const D_ATOM: u8 = 5;

fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-4..1e15).contains(&a) || !a.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn wrap(s: &(String, u8), min: u8) -> String {
    if s.1 >= min {
        s.0.clone()
    } else {
        format!("({})", s.0)
    }
}

impl Graph {
    pub(crate) fn display_impl(&self, e: NodeId) -> String {
        let mut s: Vec<Option<(String, u8)>> = vec![None; e.0 as usize + 1];
        for n in self.reachable(&[e]) {
            let get = |m: NodeId| s[m.0 as usize].clone().expect("children first");
            let r = match self.node(n) {
                Node::Num(v) => {
                    let v = v.get();
                    if v < 0.0 {
                        (fmt_num(v), D_NEG)
                    } else {
                        (fmt_num(v), D_ATOM)
                    }
                }
                Node::Sym(name) => (name.clone(), D_ATOM),
                Node::Func(f, a) => (format!("{}({})", f.name(), get(*a).0), D_ATOM),
                Node::Mul(k, fs) => mono(self, k.get(), fs, &get),
                Node::Add(c, t) => sum(self, c.get(), t, &get),
            };
            s[n.0 as usize] = Some(r);
        }
        s[e.0 as usize].take().expect("root").0
    }
}

/// `k * prod b^e` as `k*a*b^2/(c*d^3)`.
fn mono(
    g: &Graph,
    k: f64,
    fs: &[(NodeId, i32)],
    get: &dyn Fn(NodeId) -> (String, u8),
) -> (String, u8) {
    // Symbols first, by name (`4*a*x^3`), then the rest in id order.
    let mut fs = fs.to_vec();
    fs.sort_by(|p, q| {
        let key = |n: NodeId| match g.node(n) {
            Node::Sym(s) => (0, s.as_str(), n),
            _ => (1, "", n),
        };
        key(p.0).cmp(&key(q.0))
    });
    let factor = |b: NodeId, e: i32| {
        let bs = get(b);
        if e == 1 {
            wrap(&bs, D_POW)
        } else {
            format!("{}^{e}", wrap(&bs, D_ATOM))
        }
    };
    let m = k.abs();
    let mut num: Vec<String> = Vec::new();
    if m != 1.0 {
        num.push(fmt_num(m));
    }
    let mut den: Vec<String> = Vec::new();
    for &(b, e) in &fs {
        if e > 0 {
            num.push(factor(b, e));
        } else {
            den.push(factor(b, -e));
        }
    }
    let single = num.len() == 1 && den.is_empty();
    let single_pow = single && fs.len() == 1 && fs[0].1 != 1;
    if num.is_empty() {
        num.push("1".into());
    }
    let mut out = num.join("*");
    match den.len() {
        0 => {}
        1 => out = format!("{out}/{}", den[0]),
        _ => out = format!("{out}/({})", den.join("*")),
    }
    let prec = if k < 0.0 {
        D_NEG
    } else if single_pow {
        D_POW
    } else if single {
        D_ATOM
    } else {
        D_PROD
    };
    if k < 0.0 {
        out = format!("-{out}");
    }
    (out, prec)
}

/// `c + sum k t` as `t1 - 2*t2 + c`, signs folded into the separators.
fn sum(
    g: &Graph,
    c: f64,
    terms: &[(NodeId, Real)],
    get: &dyn Fn(NodeId) -> (String, u8),
) -> (String, u8) {
    // Positive terms first (`R^2 - x^2`), each group in id order.
    let mut order: Vec<(NodeId, f64)> = terms.iter().map(|&(t, k)| (t, k.get())).collect();
    order.sort_by_key(|&(_, k)| k < 0.0);
    let mut out = String::new();
    for (i, &(t, k)) in order.iter().enumerate() {
        let body = match g.node(t) {
            Node::Mul(m, fs) if m.get() == 1.0 => mono(g, k.abs(), fs, get).0,
            _ => mono(g, k.abs(), &[(t, 1)], get).0,
        };
        let sep = match (i, k < 0.0) {
            (0, false) => "",
            (0, true) => "-",
            (_, false) => " + ",
            (_, true) => " - ",
        };
        out.push_str(sep);
        out.push_str(&body);
    }
    if c != 0.0 {
        out.push_str(if c < 0.0 { " - " } else { " + " });
        out.push_str(&fmt_num(c.abs()));
    }
    (out, D_SUM)
}
