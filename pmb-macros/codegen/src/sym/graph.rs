//! The hash-consed DAG itself: node ids, the canonical node forms, the graph and the entry
//! points of its constructors (the canonical forms are in `simplify.rs`, the passes in the
//! other files of `sym/`).

use crate::functions::Func;
use proc_macro2::TokenStream;
use std::collections::HashMap;

/// Handle to a node of a [`Graph`]. Equal ids mean structurally equal expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

/// An f64 compared and hashed by its bits (`-0.0` is stored as `0.0`), so nodes holding
/// numbers can be hash-consed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Real(u64);

impl Real {
    pub fn new(v: f64) -> Self {
        // `v + 0.0` turns -0.0 into 0.0 and leaves everything else alone.
        Real((v + 0.0).to_bits())
    }
    pub fn get(self) -> f64 {
        f64::from_bits(self.0)
    }
}

/// One node of the DAG, in canonical form (see the module docs); a read-only view for
/// callers that want to walk the graph ([`Graph::node`]).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant.
    Num(Real),
    /// A named symbol.
    Sym(String),
    /// `c + sum k_i t_i`.
    Add(Real, Vec<(NodeId, Real)>),
    /// `k * prod b_i^e_i`.
    Mul(Real, Vec<(NodeId, i32)>),
    /// `f(a)`.
    Func(Func, NodeId),
}

impl Node {
    /// The number of children (what [`Graph::size`] counts besides the node itself).
    pub fn arity(&self) -> usize {
        match self {
            Node::Num(_) | Node::Sym(_) => 0,
            Node::Add(_, t) => t.len(),
            Node::Mul(_, f) => f.len(),
            Node::Func(..) => 1,
        }
    }

    /// The child ids (for a sum its terms, for a product its bases).
    pub fn children(&self) -> Vec<NodeId> {
        match self {
            Node::Num(_) | Node::Sym(_) => Vec::new(),
            Node::Add(_, t) => t.iter().map(|&(n, _)| n).collect(),
            Node::Mul(_, f) => f.iter().map(|&(n, _)| n).collect(),
            Node::Func(_, a) => vec![*a],
        }
    }
}

/// The hash-consed expression DAG.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    pub(super) nodes: Vec<Node>,
    pub(super) index: HashMap<Node, NodeId>,
    /// [`Graph::size`] so far.
    pub(super) size: usize,
    /// The most [`Graph::size`] may reach ([`Graph::with_budget`]); `None`: unbounded.
    pub(super) budget: Option<usize>,
    /// Set once a new node would have passed the budget: the one node every constructor
    /// returns from then on ([`Graph::exhausted`]).
    pub(super) poison: Option<NodeId>,
    /// Set once an exponent was clamped to [`EXPONENT_CAP`] ([`Graph::exponent_clamped`]).
    pub(super) clamped: bool,
}

/// The largest exponent (in size) a product in the graph holds. Combining powers
/// (`(u^a)^b = u^(ab)`, `u^a u^b = u^(a+b)`) is computed exactly and clamped here, with
/// [`Graph::exponent_clamped`] set, instead of overflowing `i32`. The planner refuses
/// every exponent past `parse::MAX_EXPONENT` (1024) at the user's tokens, so a plan that
/// is accepted never comes near this bound (its largest exponents are a few times 1024:
/// `p^2` in the leg length, the derivatives' `-1` per order); the clamp is the backstop
/// that keeps the arithmetic of a refused declaration from panicking.
pub const EXPONENT_CAP: i32 = 1 << 24;

/// The symbol standing for everything built after the budget ran out (never emitted: a
/// plan whose graph is [`Graph::exhausted`] is refused).
const POISON: &str = "__pmb_over_budget";

impl Graph {
    pub fn new() -> Self {
        Self::default()
    }
    /// A graph whose [`Graph::size`] stays within `budget`: once a new node would pass it,
    /// the graph is [`Graph::exhausted`] and every constructor returns one placeholder node
    /// instead of building, so a blow-up (a derivative of a long product, deep nesting)
    /// stops where it happens, in time proportional to the budget.
    pub fn with_budget(budget: usize) -> Self {
        Graph {
            budget: Some(budget),
            ..Self::default()
        }
    }
    pub fn num(&mut self, v: f64) -> NodeId {
        self.intern(Node::Num(Real::new(v)))
    }
    pub fn var(&mut self, name: &str) -> NodeId {
        self.intern(Node::Sym(name.to_string()))
    }
    pub fn add(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.build_sum(0.0, [(a, 1.0), (b, 1.0)])
    }
    pub fn sub(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.build_sum(0.0, [(a, 1.0), (b, -1.0)])
    }
    pub fn mul(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.build_prod(1.0, [(a, 1), (b, 1)])
    }
    pub fn div(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.build_prod(1.0, [(a, 1), (b, -1)])
    }
    pub fn neg(&mut self, a: NodeId) -> NodeId {
        self.build_prod(-1.0, [(a, 1)])
    }
    /// `a^n` for an integer `n` (negative allowed).
    pub fn powi(&mut self, a: NodeId, n: i32) -> NodeId {
        self.build_prod(1.0, [(a, n)])
    }
    pub fn func(&mut self, f: Func, a: NodeId) -> NodeId {
        self.build_func(f, a)
    }
    /// Exact derivative of `e` in the symbol `var`, simplified.
    pub fn diff(&mut self, e: NodeId, var: &str) -> NodeId {
        self.diff_impl(e, var)
    }
    /// `e` with every occurrence of the symbol `var` replaced by `with`, simplified.
    pub fn subst(&mut self, e: NodeId, var: &str, with: NodeId) -> NodeId {
        self.subst_all(e, &[(var, with)])
    }
    /// `Some(v)` when `e` is a constant.
    pub fn as_const(&self, e: NodeId) -> Option<f64> {
        match self.node(e) {
            Node::Num(v) => Some(v.get()),
            _ => None,
        }
    }
    /// Whether the symbol `var` occurs in `e`.
    pub fn depends_on(&self, e: NodeId, var: &str) -> bool {
        self.reachable(&[e])
            .into_iter()
            .any(|n| matches!(self.node(n), Node::Sym(s) if s == var))
    }
    /// The symbols occurring in `e`, sorted by name.
    pub fn symbols(&self, e: NodeId) -> Vec<String> {
        let mut out: Vec<String> = self
            .reachable(&[e])
            .into_iter()
            .filter_map(|n| match self.node(n) {
                Node::Sym(s) => Some(s.clone()),
                _ => None,
            })
            .collect();
        out.sort();
        out.dedup();
        out
    }
    /// The interpreter: evaluates `e` with symbol values from `env` (a missing symbol -> NaN).
    pub fn eval(&self, e: NodeId, env: &HashMap<String, f64>) -> f64 {
        self.eval_impl(e, env)
    }
    /// Human-readable infix form (for messages and tests), e.g. `4*a*x^3 + 2*b*x`.
    pub fn display(&self, e: NodeId) -> String {
        self.display_impl(e)
    }
    /// Straight-line Rust for several roots with shared subexpressions (CSE): returns the
    /// `let` statements (names `{prefix}{k}`) and one f64 expression per root, in order.
    /// `symbols` maps each symbol name to the tokens that read it (e.g. `x` -> `x`,
    /// `a` -> `self.coef[0]`, `g` -> `model.gravity`); a symbol missing from the map is a
    /// bug in the caller and panics. Integer powers are emitted as multiplications (square
    /// and multiply; negative powers as one division), never as `powi`/`powf`.
    ///
    /// Each root is a complete expression meant for a `let` initialiser, a tuple element or
    /// a function argument; wrap it in parentheses before using it as an operand.
    pub fn emit(
        &self,
        roots: &[NodeId],
        symbols: &HashMap<String, TokenStream>,
        prefix: &str,
    ) -> (Vec<TokenStream>, Vec<TokenStream>) {
        self.emit_impl(roots, symbols, prefix)
    }
}

/// Additions to the contract: views and conveniences for the planner and the benchmarks.
impl Graph {
    /// Number of nodes created so far.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }
    /// The graph's size: each node counts 1 plus its number of children (a product of 40
    /// factors costs 41), which is what building, differentiating and lowering it costs.
    pub fn size(&self) -> usize {
        self.size
    }
    /// Whether a constructor was refused a new node by the budget ([`Graph::with_budget`]):
    /// every result built since is meaningless.
    pub fn exhausted(&self) -> bool {
        self.poison.is_some()
    }
    /// Whether an exponent was ever clamped to [`EXPONENT_CAP`]: some product built since
    /// has the wrong exponent (the planner refuses the declaration).
    pub fn exponent_clamped(&self) -> bool {
        self.clamped
    }
    /// The factor with the largest exponent (in size) among the products reachable from
    /// `e` (`deep`), or of `e` itself when it is a product: `(base, exponent)`.
    pub fn largest_exponent(&self, e: NodeId, deep: bool) -> Option<(NodeId, i32)> {
        let nodes = if deep { self.reachable(&[e]) } else { vec![e] };
        nodes
            .into_iter()
            .filter_map(|n| match self.node(n) {
                Node::Mul(_, fs) => fs.iter().copied().max_by_key(|f| f.1.unsigned_abs()),
                _ => None,
            })
            .max_by_key(|f| f.1.unsigned_abs())
    }
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
    /// The canonical node behind an id.
    pub fn node(&self, e: NodeId) -> &Node {
        &self.nodes[e.0 as usize]
    }
    /// Whether `e` is the constant 0 (how "linear in a coefficient" is decided:
    /// the second derivative in it is 0).
    pub fn is_zero(&self, e: NodeId) -> bool {
        self.as_const(e) == Some(0.0)
    }
    /// `e` over the common denominator of its terms when that cancels terms of the
    /// numerator (`1/s + x^2/s^3 = R^2/s^3` for `s = sqrt(R^2 - x^2)`), else `e` itself.
    /// Not part of the canonical form (a rewrite the planner asks for, on the path's
    /// derivatives): fewer divisions in the emitted code.
    pub fn combine_fractions(&mut self, e: NodeId) -> NodeId {
        self.combine_fractions_impl(e)
    }
    /// `sqrt(a)`, `sin(a)`, ... spelled out.
    pub fn sqrt(&mut self, a: NodeId) -> NodeId {
        self.func(Func::Sqrt, a)
    }
    pub fn sin(&mut self, a: NodeId) -> NodeId {
        self.func(Func::Sin, a)
    }
    pub fn cos(&mut self, a: NodeId) -> NodeId {
        self.func(Func::Cos, a)
    }
    pub fn exp(&mut self, a: NodeId) -> NodeId {
        self.func(Func::Exp, a)
    }
    pub fn ln(&mut self, a: NodeId) -> NodeId {
        self.func(Func::Ln, a)
    }
    /// The `n`-th derivative of `e` in `var` (`n = 0` gives `e`).
    pub fn diff_n(&mut self, e: NodeId, var: &str, n: usize) -> NodeId {
        (0..n).fold(e, |d, _| self.diff(d, var))
    }
    /// Several substitutions at once (simultaneous: a replacement is not substituted again).
    pub fn subst_all(&mut self, e: NodeId, with: &[(&str, NodeId)]) -> NodeId {
        self.subst_impl(e, with)
    }
    /// Whether `e` is unchanged by `var -> -var` (structural, thanks to the canonical form).
    pub fn is_even_in(&mut self, e: NodeId, var: &str) -> bool {
        let v = self.var(var);
        let m = self.neg(v);
        self.subst(e, var, m) == e
    }
    /// Nodes reachable from `roots`, ascending (= topological) order; iterative.
    pub(crate) fn reachable(&self, roots: &[NodeId]) -> Vec<NodeId> {
        let Some(max) = roots.iter().map(|r| r.0 as usize).max() else {
            return Vec::new();
        };
        let mut seen = vec![false; max + 1];
        let mut stack: Vec<NodeId> = roots.to_vec();
        while let Some(n) = stack.pop() {
            let i = n.0 as usize;
            if seen[i] {
                continue;
            }
            seen[i] = true;
            stack.extend(self.node(n).children());
        }
        (0..=max)
            .filter(|&i| seen[i])
            .map(|i| NodeId(i as u32))
            .collect()
    }

    pub(super) fn intern(&mut self, n: Node) -> NodeId {
        if let Some(&id) = self.index.get(&n) {
            return id;
        }
        if let Some(p) = self.poison {
            return p;
        }
        let cost = 1 + n.arity();
        if self.budget.is_some_and(|b| self.size + cost > b) {
            let p = self.push(Node::Sym(POISON.to_string()));
            self.poison = Some(p);
            return p;
        }
        self.size += cost;
        self.push(n)
    }

    pub(super) fn push(&mut self, n: Node) -> NodeId {
        let id = NodeId(u32::try_from(self.nodes.len()).expect("expression graph too large"));
        self.nodes.push(n.clone());
        self.index.insert(n, id);
        id
    }
}
