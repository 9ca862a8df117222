//! Tests against independent references: a tree evaluator written here (not the graph),
//! central finite differences, hand-written expected forms, and an evaluator of the
//! emitted Rust parsed back with syn.

use super::*;
use proc_macro2::TokenStream;
use proptest::prelude::*;
use quote::quote;
use std::collections::HashMap;

fn env(pairs: &[(&str, f64)]) -> HashMap<String, f64> {
    pairs.iter().map(|&(k, v)| (k.to_string(), v)).collect()
}

// ---------------------------------------------------------------- known answers

#[test]
fn interpreter_known_answers() {
    let mut g = Graph::new();
    let nine = g.num(9.0);
    let s = g.sqrt(nine);
    let two = g.num(2.0);
    let p = g.powi(two, 3);
    let e = g.add(s, p);
    assert_eq!(g.as_const(e), Some(11.0));
    assert_eq!(g.eval(e, &HashMap::new()), 11.0);

    // a*x^2 + b at a=3, x=2, b=1 is 13; a missing symbol gives NaN.
    let (a, x, b) = (g.var("a"), g.var("x"), g.var("b"));
    let x2 = g.powi(x, 2);
    let ax2 = g.mul(a, x2);
    let q = g.add(ax2, b);
    assert_eq!(g.eval(q, &env(&[("a", 3.0), ("x", 2.0), ("b", 1.0)])), 13.0);
    assert!(g.eval(q, &env(&[("a", 3.0), ("x", 2.0)])).is_nan());
    assert_eq!(g.symbols(q), vec!["a", "b", "x"]);
    assert!(g.depends_on(q, "x") && !g.depends_on(q, "y"));
    // sin, cos, exp, ln known values.
    let y = g.var("y");
    let sy = g.sin(y);
    let cy = g.cos(y);
    let s2 = g.powi(sy, 2);
    let c2 = g.powi(cy, 2);
    let one = g.add(s2, c2);
    let ey = g.exp(y);
    let ly = g.ln(ey);
    assert_eq!(ly, y);
    let v = g.eval(one, &env(&[("y", 0.7)]));
    assert!((v - 1.0).abs() < 1e-15);
}

// ---------------------------------------------------------------- canonical forms

#[test]
fn simplification_identities() {
    let mut g = Graph::new();
    let (a, b, c) = (g.var("a"), g.var("b"), g.var("c"));
    let n = |g: &mut Graph, v: f64| g.num(v);
    // 2a + 3a = 5a, a - a = 0
    let (two, three, five) = (n(&mut g, 2.0), n(&mut g, 3.0), n(&mut g, 5.0));
    let l = g.mul(two, a);
    let r = g.mul(three, a);
    let s = g.add(l, r);
    let five_a = g.mul(a, five);
    assert_eq!(s, five_a);
    let z = g.sub(a, a);
    assert!(g.is_zero(z));
    // a^2 * a^3 = a^5, a * a^-1 = 1, (a^2)^3 = a^6
    let a2 = g.powi(a, 2);
    let a3 = g.powi(a, 3);
    let p = g.mul(a2, a3);
    assert_eq!(p, g.powi(a, 5));
    let inv = g.powi(a, -1);
    let one_a = g.mul(a, inv);
    assert_eq!(g.as_const(one_a), Some(1.0));
    let one_b = g.div(a, a);
    assert_eq!(g.as_const(one_b), Some(1.0));
    assert_eq!(g.powi(a2, 3), g.powi(a, 6));
    // (a*b)^3 = a^3 b^3
    let ab = g.mul(a, b);
    let ab3 = g.powi(ab, 3);
    let b3 = g.powi(b, 3);
    assert_eq!(ab3, g_mul(&mut g, a3, b3));
    // (-a)^even = a^even, (-a)^odd = -(a^odd)
    let na = g.neg(a);
    assert_eq!(g.powi(na, 2), a2);
    let na3 = g.powi(na, 3);
    assert_eq!(na3, g.neg(a3));
    // -(-a) = a
    assert_eq!(g.neg(na), a);
    // identities with 0 and 1
    let zero = n(&mut g, 0.0);
    let one = n(&mut g, 1.0);
    assert_eq!(g.mul(zero, a), zero);
    assert_eq!(g.mul(one, a), a);
    assert_eq!(g.add(zero, a), a);
    assert_eq!(g.powi(a, 1), a);
    assert_eq!(g.powi(a, 0), one);
    // -0.0 is 0.0
    assert_eq!(n(&mut g, -0.0), zero);
    // commutativity, associativity
    let ab_ = g.add(a, b);
    let ba_ = g.add(b, a);
    assert_eq!(ab_, ba_);
    assert_eq!(g.mul(b, a), ab);
    let l = g.add(ab_, c);
    let bc = g.add(b, c);
    assert_eq!(l, g.add(a, bc));
    let l = g.mul(ab, c);
    let bc = g.mul(b, c);
    assert_eq!(l, g.mul(a, bc));
    // 2(a+b) = 2a + 2b
    let l = g.mul(two, ab_);
    let ta = g.mul(two, a);
    let tb = g.mul(two, b);
    assert_eq!(l, g.add(ta, tb));
    // (a-b)^2 = (b-a)^2, (a-b)(b-a) = -(a-b)^2
    let amb = g.sub(a, b);
    let bma = g.sub(b, a);
    assert_eq!(g.powi(amb, 2), g.powi(bma, 2));
    let pr = g.mul(amb, bma);
    let sq = g.powi(amb, 2);
    assert_eq!(pr, g.neg(sq));
    // sqrt(a^2) is left alone; sqrt(c) folds for constants only
    let sa2 = g.sqrt(a2);
    assert_ne!(sa2, a);
    assert!(matches!(g.node(sa2), Node::Func(Func::Sqrt, _)));
    // sin(-u) = -sin(u), cos(-2a) = cos(2a)
    let s = g.sin(na);
    let sa = g.sin(a);
    assert_eq!(s, g.neg(sa));
    let m2 = n(&mut g, -2.0);
    let m2a = g.mul(m2, a);
    assert_eq!(g.cos(m2a), g.cos(ta));
}

fn g_mul(g: &mut Graph, a: NodeId, b: NodeId) -> NodeId {
    g.mul(a, b)
}
fn g_div(g: &mut Graph, a: NodeId, b: NodeId) -> NodeId {
    g.div(a, b)
}

#[test]
fn no_nan_or_inf_constants_from_folding() {
    let mut g = Graph::new();
    let (zero, one, m1) = (g.num(0.0), g.num(1.0), g.num(-1.0));
    let big = g.num(1e300);
    let cases = [
        g.div(one, zero),
        g.ln(zero),
        g.ln(m1),
        g.sqrt(m1),
        g.powi(zero, -1),
        g.mul(big, big),
        g.exp(big),
    ];
    for e in cases {
        assert_eq!(g.as_const(e), None, "{} folded", g.display(e));
        let v = g.eval(e, &HashMap::new());
        assert!(!v.is_finite(), "{} evaluates to {v}", g.display(e));
    }
    // Finite results do fold.
    let four = g.num(4.0);
    let h = g.num(0.5);
    let folded = [
        (g.sqrt(four), 2.0),
        (g.ln(one), 0.0),
        (g.div(one, four), 0.25),
        (g.powi(h, -2), 4.0),
    ];
    for (e, v) in folded {
        assert_eq!(g.as_const(e), Some(v));
    }
}

// ---------------------------------------------------------------- evenness, linearity

/// Builds `sum coef_i * x^pow_i` with symbolic coefficients.
fn poly(g: &mut Graph, x: NodeId, terms: &[(&str, i32)]) -> NodeId {
    let mut acc = g.num(0.0);
    for &(c, p) in terms {
        let cv = g.var(c);
        let xp = g.powi(x, p);
        let t = g.mul(cv, xp);
        acc = g.add(acc, t);
    }
    acc
}

fn circle(g: &mut Graph, x: NodeId) -> NodeId {
    let (c, r) = (g.var("c"), g.var("R"));
    let r2 = g.powi(r, 2);
    let x2 = g.powi(x, 2);
    let d = g.sub(r2, x2);
    let s = g.sqrt(d);
    g.sub(c, s)
}

#[test]
fn evenness_is_structural() {
    let mut g = Graph::new();
    let x = g.var("x");
    let quartic = poly(&mut g, x, &[("a", 4), ("b", 2), ("c", 0)]);
    let circ = circle(&mut g, x);
    let two = g.num(2.0);
    let tx = g.mul(two, x);
    let cos2x = g.cos(tx);
    let k = g.var("k");
    let kx = g.mul(k, x);
    let coskx = g.cos(kx);
    let cx = g.cos(x);
    let x2 = g.powi(x, 2);
    let x2cos = g.mul(x2, cx);
    let free = poly(&mut g, x, &[("a", 6), ("b", 4), ("c", 2), ("d", 0)]);
    for e in [quartic, circ, cos2x, coskx, x2cos, free] {
        assert!(g.is_even_in(e, "x"), "{} should be even", g.display(e));
        // The second derivative of an even function is even, the first odd.
        let d1 = g.diff(e, "x");
        let d2 = g.diff(d1, "x");
        assert!(g.is_even_in(d2, "x"), "{} should be even", g.display(d2));
        assert!(
            !g.is_even_in(d1, "x"),
            "{} should not be even",
            g.display(d1)
        );
    }
    let odd = poly(&mut g, x, &[("a", 3), ("b", 0)]);
    let mixed = g.add(x, x2);
    let sx = g.sin(x);
    for e in [odd, mixed, sx] {
        assert!(!g.is_even_in(e, "x"), "{} should not be even", g.display(e));
    }
}

#[test]
fn linearity_of_fit_residuals() {
    let mut g = Graph::new();
    let x = g.var("x");
    let x0 = g.var("x0");
    let (y0, vy0, vx0, gr) = (g.var("y0"), g.var("vy0"), g.var("vx0"), g.var("g"));
    type Family<'a> = (Vec<(&'a str, i32)>, Vec<&'a str>);
    let families: Vec<Family> = vec![
        (vec![("a", 2), ("b", 0)], vec!["a", "b"]),
        (vec![("a", 4), ("b", 0)], vec!["a", "b"]),
        (vec![("a", 6), ("b", 0)], vec!["a", "b"]),
        (vec![("a", 4), ("b", 2), ("c", 0)], vec!["a", "b", "c"]),
        (
            vec![("a", 6), ("b", 4), ("c", 2), ("d", 0)],
            vec!["b", "c", "d"],
        ),
    ];
    for (terms, unknowns) in families {
        let p = poly(&mut g, x, &terms);
        let p1 = g.diff(p, "x");
        let p2 = g.diff(p1, "x");
        // position, velocity, acceleration residuals at x0
        let pos = g.subst(p, "x", x0);
        let pos = g.sub(pos, y0);
        let vel = g.subst(p1, "x", x0);
        let slope = g.div(vy0, vx0);
        let vel = g.sub(vel, slope);
        let acc = g.subst(p2, "x", x0);
        let vx2 = g.powi(vx0, 2);
        let gv = g.div(gr, vx2);
        let acc = g.add(acc, gv);
        for r in [pos, vel, acc] {
            for u in &unknowns {
                let d2 = g.diff_n(r, u, 2);
                assert!(
                    g.is_zero(d2),
                    "d2/d{u}2 of {} is {}",
                    g.display(r),
                    g.display(d2)
                );
                // and the first derivative does not involve any unknown
                let d1 = g.diff(r, u);
                assert!(unknowns.iter().all(|v| !g.depends_on(d1, v)));
            }
        }
    }
    // The circle residual is nonlinear in R, linear in c.
    let circ = circle(&mut g, x0);
    let r = g.sub(circ, y0);
    let d2r = g.diff_n(r, "R", 2);
    assert!(!g.is_zero(d2r));
    let d2c = g.diff_n(r, "c", 2);
    assert!(g.is_zero(d2c));
}

#[test]
fn derivative_forms() {
    let mut g = Graph::new();
    let x = g.var("x");
    let p = poly(&mut g, x, &[("a", 4), ("b", 2), ("c", 0)]);
    let d = g.diff(p, "x");
    // expected 4*a*x^3 + 2*b*x, built by hand
    let (a, b) = (g.var("a"), g.var("b"));
    let four = g.num(4.0);
    let two = g.num(2.0);
    let x3 = g.powi(x, 3);
    let t1 = g.mul(four, a);
    let t1 = g.mul(t1, x3);
    let t2 = g.mul(two, b);
    let t2 = g.mul(t2, x);
    assert_eq!(d, g.add(t1, t2));
    let shown = g.display(d);
    assert!(
        shown.contains("4*a*x^3") && shown.contains("2*b*x"),
        "{shown}"
    );
    // d/dx sqrt(R^2 - x^2) = -x / sqrt(R^2 - x^2)
    let circ = circle(&mut g, x);
    let dc = g.diff(circ, "x");
    let s = match g.node(circ) {
        Node::Add(_, t) => t
            .iter()
            .map(|&(n, _)| n)
            .find(|&n| matches!(g.node(n), Node::Func(..)))
            .unwrap(),
        _ => unreachable!(),
    };
    assert_eq!(dc, g_div(&mut g, x, s));
    assert_eq!(g.display(dc), "x/sqrt(R^2 - x^2)");
}

#[test]
fn deep_shared_dag_is_linear() {
    // e_{k+1} = sin(e_k) * e_k + e_k^2: heavy sharing, depth 300. A tree walk would take
    // 3^300 steps; the DAG passes must stay linear.
    let mut g = Graph::new();
    let x = g.var("x");
    let mut e = x;
    for _ in 0..300 {
        let s = g.sin(e);
        let p = g.mul(s, e);
        let q = g.powi(e, 2);
        e = g.add(p, q);
        let h = g.num(0.001);
        e = g.mul(h, e);
    }
    let d = g.diff(e, "x");
    let v = g.eval(d, &env(&[("x", 0.3)]));
    assert!(v.is_finite());
    let t = g.compile(&[e, d], &["x"]);
    let mut out = [0.0; 2];
    t.eval(&[0.3], &mut out);
    assert!(close(out[1], v, 1e-9), "{} vs {v}", out[1]);
    let syms: HashMap<String, TokenStream> = [("x".to_string(), quote!(x))].into();
    let (lets, roots) = g.emit(&[e, d], &syms, "t");
    assert!(lets.len() < 20_000 && roots.len() == 2);
}

#[test]
fn display_precedence() {
    let mut g = Graph::new();
    let (a, b, x, y, z) = (g.var("a"), g.var("b"), g.var("x"), g.var("y"), g.var("z"));
    let ab = g.add(a, b);
    let ab2 = g.powi(ab, 2);
    assert_eq!(g.display(ab2), "(a + b)^2");
    let nab = g.neg(ab);
    assert_eq!(g.display(nab), "-a - b");
    let z2 = g.powi(z, 2);
    let yz2 = g.mul(y, z2);
    let q = g.div(x, yz2);
    let nq = g.neg(q);
    assert_eq!(g.display(nq), "-x/(y*z^2)");
    let s = g.sqrt(ab);
    let e = g.mul(s, x);
    assert_eq!(g.display(e), "x*sqrt(a + b)");
    let xm = g.powi(x, -1);
    assert_eq!(g.display(xm), "1/x");
    let h = g.num(0.5);
    let e = g.add(xm, h);
    assert_eq!(g.display(e), "1/x + 0.5");
    let m = g.num(-3.0);
    let e = g.sub(m, x);
    assert_eq!(g.display(e), "-x - 3");
}

#[test]
fn tape_known_answers() {
    let mut g = Graph::new();
    let (x, y) = (g.var("x"), g.var("y"));
    let x3 = g.powi(x, 3);
    let ym2 = g.powi(y, -2);
    let e = g.mul(x3, ym2); // x^3 / y^2
    let w = g.var("w");
    let ew = g.add(e, w);
    let t = g.compile(&[e, ew], &["y", "x"]);
    assert_eq!((t.n_inputs(), t.n_outputs()), (2, 2));
    let mut out = [0.0; 2];
    let mut regs = Vec::new();
    t.eval_with(&[2.0, 3.0], &mut out, &mut regs);
    assert_eq!(out[0], 27.0 / 4.0);
    assert!(out[1].is_nan(), "w is not an input");
}

/// The flat form fuses a product into its one reader (`a*b + c`, `c - a*b`, `a*b*c`) with the
/// same two roundings: the values are `eval`'s to the bit, in fewer registers.
#[test]
fn tape_fuses_products_into_their_reader() {
    use std::mem::MaybeUninit;
    let mut g = Graph::new();
    let (a, b, c) = (g.var("a"), g.var("b"), g.var("c"));
    let ab = g.mul(a, b);
    let sum = g.add(ab, c);
    let t = g.compile(&[sum], &["a", "b", "c"]);
    assert!(t.registers() < t.len(), "{} vs {}", t.registers(), t.len());
    // (1 + 2^-30)(1 - 2^-30) = 1 - 2^-60 rounds to 1: `a*b + c` is 0, a fused one -2^-60.
    let e = 2f64.powi(-30);
    let inputs = [1.0 + e, 1.0 - e, -1.0];
    let (mut want, mut got) = ([0.0], [0.0]);
    t.eval(&inputs, &mut want);
    t.eval_uninit(&inputs, &mut [MaybeUninit::uninit(); 8], &mut got);
    assert_eq!(want[0].to_bits(), got[0].to_bits());
    assert_eq!(got[0], 0.0, "two roundings, not a fused multiply-add");
    assert_eq!((1.0 + e).mul_add(1.0 - e, -1.0), -2f64.powi(-60));
}

// ---------------------------------------------------------------- emission

fn syms(names: &[&str]) -> HashMap<String, TokenStream> {
    names
        .iter()
        .map(|n| {
            let id = proc_macro2::Ident::new(n, proc_macro2::Span::call_site());
            (n.to_string(), quote!(#id))
        })
        .collect()
}

fn emitted(g: &Graph, roots: &[NodeId], names: &[&str]) -> String {
    let (lets, rs) = g.emit(roots, &syms(names), "t");
    let block = quote! {{ #(#lets)* (#(#rs),*) }};
    let _: syn::Block = syn::parse2(block.clone()).expect("emitted code parses");
    let s = block.to_string();
    assert!(!s.contains("powi") && !s.contains("powf"), "{s}");
    s
}

#[test]
fn emission_shapes() {
    let mut g = Graph::new();
    let (a, b, x) = (g.var("a"), g.var("b"), g.var("x"));
    let x4 = g.powi(x, 4);
    assert_eq!(
        emitted(&g, &[x4], &["x"]),
        "{ let t0 : f64 = x * x ; (t0 * t0) }"
    );
    let bm2 = g.powi(b, -2);
    let e = g.mul(a, bm2);
    assert_eq!(emitted(&g, &[e], &["a", "b"]), "{ (a / (b * b)) }");
    let na = g.neg(a);
    assert_eq!(emitted(&g, &[na], &["a"]), "{ (- a) }");
    let d = g.sub(a, b);
    assert_eq!(emitted(&g, &[d], &["a", "b"]), "{ (a - b) }");
    let two = g.num(2.0);
    let tb = g.mul(two, b);
    let d = g.sub(a, tb);
    assert_eq!(emitted(&g, &[d], &["a", "b"]), "{ (a - 2.0 * b) }");
    let ab = g.add(a, b);
    let s = g.sqrt(ab);
    let ns = g.neg(s);
    assert_eq!(emitted(&g, &[ns], &["a", "b"]), "{ (- (a + b) . sqrt ()) }");
    // CSE across roots: sqrt(a+b) computed once.
    let s2 = g.mul(s, x);
    let out = emitted(&g, &[s, s2], &["a", "b", "x"]);
    assert_eq!(out.matches("sqrt").count(), 1, "{out}");
    // constants: std consts by name, approximations through their bits, sqrt(-1) typed
    let pi = g.num(std::f64::consts::PI);
    let e1 = g.mul(pi, x);
    assert!(emitted(&g, &[e1], &["x"]).contains(":: core :: f64 :: consts :: PI"));
    // (parsed: as a literal here it would trip the very lint this guards against)
    let ap = g.num("3.14159".parse().unwrap());
    let e2 = g.mul(ap, x);
    assert!(emitted(&g, &[e2], &["x"]).contains("from_bits"));
    let m1 = g.num(-1.0);
    let sm1 = g.sqrt(m1);
    assert_eq!(emitted(&g, &[sm1], &[]), "{ ((- 1.0_f64) . sqrt ()) }");
    // symbols given as field/index expressions are atoms, others get parenthesised
    let mut map = syms(&["x"]);
    map.insert("a".into(), quote!(self.coef[0]));
    map.insert("b".into(), quote!(p + q));
    let sb = g.sqrt(b);
    let e3 = g.mul(a, sb);
    let (_, r) = g.emit(&[e3], &map, "t");
    assert_eq!(r[0].to_string(), "self . coef [0] * (p + q) . sqrt ()");
}

#[test]
fn one_positive_part_minus_a_sum_of_the_rest() {
    // d - a x^2 - b x^4: `d - (b x^2 + a) x^2`, the inner chain all additions.
    let mut g = Graph::new();
    let (a, b, d, x) = (g.var("a"), g.var("b"), g.var("d"), g.var("x"));
    let x2 = g.powi(x, 2);
    let x4 = g.powi(x, 4);
    let ax2 = g.mul(a, x2);
    let bx4 = g.mul(b, x4);
    let e = g.sub(d, ax2);
    let e = g.sub(e, bx4);
    let out = emitted(&g, &[e], &["a", "b", "d", "x"]);
    assert_eq!(out.matches(" - ").count(), 1, "{out}");
    assert!(out.contains("(d - "), "{out}");
}

#[test]
fn shared_denominators_are_inverted_once() {
    let mut g = Graph::new();
    let (a, b, d, u, s) = (g.var("a"), g.var("b"), g.var("d"), g.var("u"), g.var("s"));
    // a/d, b/d^2, a b/d^3: three distinct denominators over one base -> one division.
    let dm1 = g.powi(d, -1);
    let dm2 = g.powi(d, -2);
    let dm3 = g.powi(d, -3);
    let e1 = g.mul(a, dm1);
    let e2 = g.mul(b, dm2);
    let ab = g.mul(a, b);
    let e3 = g.mul(ab, dm3);
    let out = emitted(&g, &[e1, e2, e3], &["a", "b", "d"]);
    assert_eq!(out.matches(" / ").count(), 1, "{out}");
    assert!(out.contains("1.0 / d"), "{out}");
    // a/s and b/(u s): inverting s alone would not save a division, so both divide.
    let sm1 = g.powi(s, -1);
    let um1 = g.powi(u, -1);
    let f1 = g.mul(a, sm1);
    let bs = g.mul(b, sm1);
    let f2 = g.mul(bs, um1);
    let out = emitted(&g, &[f1, f2], &["a", "b", "u", "s"]);
    assert_eq!(out.matches(" / ").count(), 2, "{out}");
    assert!(!out.contains("1.0 /"), "{out}");
    // The values agree with the interpreter (the reciprocal form rounds differently).
    let vars = env(&[("a", 1.3), ("b", -0.7), ("d", 0.37), ("u", 2.1), ("s", 0.9)]);
    let (lets, rs) = g.emit(&[e1, e2, e3], &syms(&["a", "b", "d"]), "t");
    let block: syn::Block = syn::parse2(quote! {{ #(#lets)* (#(#rs),*) }}).unwrap();
    let got = eval_block(&block, &vars);
    for (v, e) in got.iter().zip([e1, e2, e3]) {
        let want = g.eval(e, &vars);
        assert!(close(*v, want, 1e-15), "{v} vs {want}");
    }
}

#[test]
#[should_panic(expected = "no tokens for the symbol")]
fn emit_panics_on_unmapped_symbol() {
    let mut g = Graph::new();
    let x = g.var("x");
    let y = g.var("y");
    let e = g.add(x, y);
    let _ = g.emit(&[e], &syms(&["x"]), "t");
}

/// Evaluates emitted code parsed back by syn: an evaluator independent of the lowering.
fn eval_block(block: &syn::Block, vars: &HashMap<String, f64>) -> Vec<f64> {
    let mut env = vars.clone();
    let mut out = Vec::new();
    for st in &block.stmts {
        match st {
            syn::Stmt::Local(l) => {
                let name = match &l.pat {
                    syn::Pat::Type(t) => match &*t.pat {
                        syn::Pat::Ident(i) => i.ident.to_string(),
                        _ => panic!("pattern"),
                    },
                    _ => panic!("let without type"),
                };
                let v = eval_syn(&l.init.as_ref().unwrap().expr, &env);
                env.insert(name, v);
            }
            syn::Stmt::Expr(syn::Expr::Tuple(t), None) => {
                out = t.elems.iter().map(|e| eval_syn(e, &env)).collect();
            }
            syn::Stmt::Expr(syn::Expr::Paren(p), None) => out = vec![eval_syn(&p.expr, &env)],
            _ => panic!("unexpected statement"),
        }
    }
    out
}

fn eval_syn(e: &syn::Expr, env: &HashMap<String, f64>) -> f64 {
    use syn::{BinOp, Expr, UnOp};
    match e {
        Expr::Binary(b) => {
            let (l, r) = (eval_syn(&b.left, env), eval_syn(&b.right, env));
            match b.op {
                BinOp::Add(_) => l + r,
                BinOp::Sub(_) => l - r,
                BinOp::Mul(_) => l * r,
                BinOp::Div(_) => l / r,
                _ => panic!("operator"),
            }
        }
        Expr::Unary(u) => match u.op {
            UnOp::Neg(_) => -eval_syn(&u.expr, env),
            _ => panic!("unary"),
        },
        Expr::Paren(p) => eval_syn(&p.expr, env),
        Expr::Lit(l) => match &l.lit {
            syn::Lit::Float(f) => f.base10_parse().unwrap(),
            _ => panic!("literal"),
        },
        Expr::Path(p) => {
            let last = p.path.segments.last().unwrap().ident.to_string();
            match last.as_str() {
                "NAN" => f64::NAN,
                "INFINITY" => f64::INFINITY,
                "NEG_INFINITY" => f64::NEG_INFINITY,
                name => match super::emit::KNOWN.iter().find(|k| k.1 == name) {
                    Some(k) => k.0,
                    None => *env.get(name).unwrap_or_else(|| panic!("unbound {name}")),
                },
            }
        }
        Expr::Call(c) => match &c.args[0] {
            Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Int(i),
                ..
            }) => f64::from_bits(i.base10_parse().unwrap()),
            _ => panic!("call"),
        },
        Expr::MethodCall(m) => {
            let r = eval_syn(&m.receiver, env);
            match m.method.to_string().as_str() {
                "sqrt" => r.sqrt(),
                "sin" => r.sin(),
                "cos" => r.cos(),
                "exp" => r.exp(),
                "ln" => r.ln(),
                other => panic!("method {other}"),
            }
        }
        other => panic!("unexpected expression {}", quote!(#other)),
    }
}

// ---------------------------------------------------------------- random expressions

/// A random expression as a plain tree, evaluated by [`reval`] independently of `Graph`.
#[derive(Clone, Debug)]
enum R {
    X,
    Y,
    C(f64),
    Add(Box<R>, Box<R>),
    Sub(Box<R>, Box<R>),
    Mul(Box<R>, Box<R>),
    Div(Box<R>, Box<R>),
    Pow(Box<R>, i32),
    Neg(Box<R>),
    F(Func, Box<R>),
}

fn arb_r() -> impl Strategy<Value = R> {
    let leaf = prop_oneof![
        Just(R::X),
        Just(R::Y),
        (-4i32..=4).prop_map(|c| R::C(f64::from(c) * 0.5)),
    ];
    leaf.prop_recursive(5, 40, 2, |inner| {
        let f = prop_oneof![
            Just(Func::Sqrt),
            Just(Func::Sin),
            Just(Func::Cos),
            Just(Func::Exp),
            Just(Func::Ln)
        ];
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| R::Add(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| R::Sub(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| R::Mul(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| R::Div(a.into(), b.into())),
            (inner.clone(), -3i32..=4).prop_map(|(a, n)| R::Pow(a.into(), n)),
            inner.clone().prop_map(|a| R::Neg(a.into())),
            (f, inner).prop_map(|(f, a)| R::F(f, a.into())),
        ]
    })
}

/// Reference value; `None` near a singularity or out of the safe domain (so that finite
/// differences around the point are meaningful).
fn reval(r: &R, x: f64, y: f64) -> Option<f64> {
    let v = match r {
        R::X => x,
        R::Y => y,
        R::C(c) => *c,
        R::Add(a, b) => reval(a, x, y)? + reval(b, x, y)?,
        R::Sub(a, b) => reval(a, x, y)? - reval(b, x, y)?,
        R::Mul(a, b) => reval(a, x, y)? * reval(b, x, y)?,
        R::Div(a, b) => {
            let d = reval(b, x, y)?;
            if d.abs() < 0.2 {
                return None;
            }
            reval(a, x, y)? / d
        }
        R::Pow(a, n) => {
            let b = reval(a, x, y)?;
            if *n < 0 && b.abs() < 0.2 {
                return None;
            }
            b.powi(*n)
        }
        R::Neg(a) => -reval(a, x, y)?,
        R::F(f, a) => {
            let u = reval(a, x, y)?;
            match f {
                Func::Sqrt | Func::Ln if u < 0.1 => return None,
                Func::Exp if u.abs() > 10.0 => return None,
                _ => f.apply(u),
            }
        }
    };
    (v.is_finite() && v.abs() < 1e6).then_some(v)
}

fn build(g: &mut Graph, r: &R) -> NodeId {
    match r {
        R::X => g.var("x"),
        R::Y => g.var("y"),
        R::C(c) => g.num(*c),
        R::Add(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.add(a, b)
        }
        R::Sub(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.sub(a, b)
        }
        R::Mul(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.mul(a, b)
        }
        R::Div(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.div(a, b)
        }
        R::Pow(a, n) => {
            let a = build(g, a);
            g.powi(a, *n)
        }
        R::Neg(a) => {
            let a = build(g, a);
            g.neg(a)
        }
        R::F(f, a) => {
            let a = build(g, a);
            g.func(*f, a)
        }
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 400,
        // No regression files: the sources are the test's only artefacts.
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Simplified graph, interpreter, tape and emitted code all agree with the tree
    /// evaluator; the derivative agrees with central finite differences.
    #[test]
    fn random_expressions(r in arb_r(), x in -2.0f64..2.0, y in -2.0f64..2.0) {
        // Central differences with one Richardson step (error O(h^4)).
        let h = 2e-4;
        let at = |dx: f64| reval(&r, x + dx, y);
        let (Some(f), Some(p1), Some(m1), Some(p2), Some(m2)) =
            (at(0.0), at(h), at(-h), at(h / 2.0), at(-h / 2.0))
        else {
            return Ok(());
        };
        let (d1, d2) = ((p1 - m1) / (2.0 * h), (p2 - m2) / h);
        let fd = (4.0 * d2 - d1) / 3.0;
        let mut g = Graph::new();
        let e = build(&mut g, &r);
        let vars = env(&[("x", x), ("y", y)]);
        let v = g.eval(e, &vars);
        prop_assert!(close(v, f, 1e-8), "{} = {v}, reference {f}", g.display(e));

        let d = g.diff(e, "x");
        let dv = g.eval(d, &vars);
        prop_assert!(
            (dv - fd).abs() <= 1e-4 * (1.0 + dv.abs() + f.abs()),
            "d/dx {} = {} = {dv}, finite difference {fd}", g.display(e), g.display(d)
        );

        // Tape and emitted code against the interpreter.
        let dy = g.diff(e, "y");
        let roots = [e, d, dy];
        let want: Vec<f64> = roots.iter().map(|&n| g.eval(n, &vars)).collect();
        let tape = g.compile(&roots, &["x", "y"]);
        let mut out = [0.0; 3];
        tape.eval(&[x, y], &mut out);
        // The allocation-free forms compute the same bits.
        let (mut o2, mut o3) = ([0.0; 3], [0.0; 3]);
        tape.eval_in(&[x, y], &mut vec![0.0; tape.len()], &mut o2);
        tape.eval_uninit(&[x, y], &mut vec![std::mem::MaybeUninit::uninit(); tape.len()], &mut o3);
        for k in 0..3 {
            prop_assert!(out[k].to_bits() == o2[k].to_bits() && out[k].to_bits() == o3[k].to_bits());
        }
        let (lets, rs) = g.emit(&roots, &syms(&["x", "y"]), "t");
        let block = quote! {{ #(#lets)* (#(#rs),*) }};
        prop_assert!(!block.to_string().contains("pow"));
        let parsed: syn::Block = syn::parse2(block).expect("parses");
        let got = eval_block(&parsed, &vars);
        for k in 0..3 {
            if want[k].is_finite() {
                prop_assert!(close(out[k], want[k], 1e-9), "tape {} vs {}", out[k], want[k]);
                prop_assert!(close(got[k], want[k], 1e-9), "emitted {} vs {}", got[k], want[k]);
            }
        }

        // Substitution x -> 2y - 1 against the tree evaluated there.
        let (yv, two, one) = (g.var("y"), g.num(2.0), g.num(1.0));
        let ty = g.mul(two, yv);
        let w = g.sub(ty, one);
        let s = g.subst(e, "x", w);
        prop_assert!(!g.depends_on(s, "x"));
        if let Some(fs) = reval(&r, 2.0 * y - 1.0, y) {
            let sv = g.eval(s, &vars);
            prop_assert!(close(sv, fs, 1e-8), "subst {sv} vs {fs}");
        }
    }

    /// Building the same tree twice, and building it with operands swapped where the
    /// operation commutes, gives the same node.
    #[test]
    fn hash_consing_is_canonical(r in arb_r()) {
        let mut g = Graph::new();
        let a = build(&mut g, &r);
        let b = build(&mut g, &r);
        prop_assert_eq!(a, b);
        let swapped = swap(&r);
        let c = build(&mut g, &swapped);
        prop_assert_eq!(a, c, "{} vs {}", g.display(a), g.display(c));
    }
}

fn swap(r: &R) -> R {
    let s = |a: &R| Box::new(swap(a));
    match r {
        R::Add(a, b) => R::Add(s(b), s(a)),
        R::Mul(a, b) => R::Mul(s(b), s(a)),
        R::Sub(a, b) => R::Sub(s(a), s(b)),
        R::Div(a, b) => R::Div(s(a), s(b)),
        R::Pow(a, n) => R::Pow(s(a), *n),
        R::Neg(a) => R::Neg(s(a)),
        R::F(f, a) => R::F(*f, s(a)),
        leaf => leaf.clone(),
    }
}

/// Writes emitted functions for a set of expressions to `$PMB_SYM_DUMP`, to run clippy on
/// them in a scratch crate (`cargo test -p pmb-codegen dump_emitted -- --ignored`).
#[test]
#[ignore]
fn dump_emitted() {
    let Ok(path) = std::env::var("PMB_SYM_DUMP") else {
        return;
    };
    let mut src = String::from("#![deny(warnings)]\n");
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strat = arb_r();
    for k in 0..300 {
        let r = proptest::strategy::ValueTree::current(&strat.new_tree(&mut runner).unwrap());
        let mut g = Graph::new();
        let e = build(&mut g, &r);
        let d = g.diff(e, "x");
        let d2 = g.diff(d, "x");
        let (lets, rs) = g.emit(&[e, d, d2], &syms(&["x", "y"]), "t");
        let name = proc_macro2::Ident::new(&format!("f{k}"), proc_macro2::Span::call_site());
        let f = quote! {
            pub fn #name(x: f64, y: f64) -> (f64, f64, f64) { #(#lets)* (#(#rs),*) }
        };
        src.push_str(&f.to_string());
        src.push('\n');
        let (lets, rs) = g.emit(&[d2], &syms(&["x", "y"]), "t");
        let name = proc_macro2::Ident::new(&format!("g{k}"), proc_macro2::Span::call_site());
        let f = quote! { pub fn #name(x: f64, y: f64) -> f64 { #(#lets)* #(#rs)* } };
        src.push_str(&f.to_string());
        src.push('\n');
    }
    // The paper's pipeline on two families: xdd and F along the path (docs/model.md).
    for (k, p) in [0, 1].into_iter().map(|k| {
        let mut g = Graph::new();
        let x = g.var("x");
        let p = if k == 0 {
            poly(&mut g, x, &[("a", 4), ("b", 2), ("c", 0)])
        } else {
            circle(&mut g, x)
        };
        (k, (g, p))
    }) {
        let (mut g, p) = p;
        let (x, xd, gr, m) = (g.var("x"), g.var("xd"), g.var("g"), g.var("m"));
        let p1 = g.diff(p, "x");
        let p2 = g.diff(p1, "x");
        let xd2 = g.powi(xd, 2);
        let acc = g.mul(p2, xd2);
        let num = g.add(gr, acc);
        let xp1 = g.mul(x, p1);
        let den = g.sub(p, xp1);
        let q = g.div(num, den);
        let xdd = g.mul(x, q);
        let x2 = g.powi(x, 2);
        let pp = g.powi(p, 2);
        let r2 = g.add(x2, pp);
        let r = g.sqrt(r2);
        let mr = g.mul(m, r);
        let f = g.mul(mr, q);
        let mut map = syms(&["x", "xd", "g", "m"]);
        for (i, c) in ["a", "b", "c", "R"].iter().enumerate() {
            let i = proc_macro2::Literal::usize_unsuffixed(i);
            map.insert(c.to_string(), quote!(self.coef[#i]));
        }
        let (lets, rs) = g.emit(&[p, p1, p2, xdd, f], &map, "t");
        let name = proc_macro2::Ident::new(&format!("Fam{k}"), proc_macro2::Span::call_site());
        let f = quote! {
            pub struct #name { pub coef: [f64; 4] }
            impl #name {
                pub fn eval(&self, x: f64, xd: f64, g: f64, m: f64) -> [f64; 5] {
                    #(#lets)*
                    [#(#rs),*]
                }
            }
        };
        src.push_str(&f.to_string());
        src.push('\n');
    }
    std::fs::write(path, src).unwrap();
}
