//! The symbolic engine: an expression DAG with hash-consed nodes (design.md "sym/").
//!
//! API CONTRACT (parse/check/plan/emit are written against it; keep these signatures):
//! - Every constructor simplifies as it builds (constant folding, identities `0+a`, `1*a`,
//!   `a^1`, `a^0`, flattening and sorting of sums and products, collecting like terms
//!   `2a + 3a = 5a`, collecting integer powers `a^2 * a^3 = a^5`, `(a^2)^3 = a^6`,
//!   `(-a)^even = a^even`), so structurally equal expressions get the same `NodeId`.
//! - `sub`, `div`, `neg` are sugar over `add`, `mul`, `powi(_, -1)`, `mul(num(-1), _)`.
//! - Symbols are identified by name (`x`, `xd`, `g`, `m`, coefficient and parameter names...).

use proc_macro2::TokenStream;
use std::collections::HashMap;

/// Handle to a node of a [`Graph`]. Equal ids mean structurally equal expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

/// The elementary functions a path may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Func {
    Sqrt,
    Sin,
    Cos,
    Exp,
    Ln,
}

/// The hash-consed expression DAG.
#[derive(Default)]
pub struct Graph {
    // implementation private
}

impl Graph {
    pub fn new() -> Self {
        todo!()
    }
    pub fn num(&mut self, v: f64) -> NodeId {
        let _ = v;
        todo!()
    }
    pub fn var(&mut self, name: &str) -> NodeId {
        let _ = name;
        todo!()
    }
    pub fn add(&mut self, a: NodeId, b: NodeId) -> NodeId {
        let _ = (a, b);
        todo!()
    }
    pub fn sub(&mut self, a: NodeId, b: NodeId) -> NodeId {
        let _ = (a, b);
        todo!()
    }
    pub fn mul(&mut self, a: NodeId, b: NodeId) -> NodeId {
        let _ = (a, b);
        todo!()
    }
    pub fn div(&mut self, a: NodeId, b: NodeId) -> NodeId {
        let _ = (a, b);
        todo!()
    }
    pub fn neg(&mut self, a: NodeId) -> NodeId {
        let _ = a;
        todo!()
    }
    /// `a^n` for an integer `n` (negative allowed).
    pub fn powi(&mut self, a: NodeId, n: i32) -> NodeId {
        let _ = (a, n);
        todo!()
    }
    pub fn func(&mut self, f: Func, a: NodeId) -> NodeId {
        let _ = (f, a);
        todo!()
    }
    /// Exact derivative of `e` in the symbol `var`, simplified.
    pub fn diff(&mut self, e: NodeId, var: &str) -> NodeId {
        let _ = (e, var);
        todo!()
    }
    /// `e` with every occurrence of the symbol `var` replaced by `with`, simplified.
    pub fn subst(&mut self, e: NodeId, var: &str, with: NodeId) -> NodeId {
        let _ = (e, var, with);
        todo!()
    }
    /// `Some(v)` when `e` is a constant.
    pub fn as_const(&self, e: NodeId) -> Option<f64> {
        let _ = e;
        todo!()
    }
    /// Whether the symbol `var` occurs in `e`.
    pub fn depends_on(&self, e: NodeId, var: &str) -> bool {
        let _ = (e, var);
        todo!()
    }
    /// The symbols occurring in `e`, sorted by name.
    pub fn symbols(&self, e: NodeId) -> Vec<String> {
        let _ = e;
        todo!()
    }
    /// The interpreter: evaluates `e` with symbol values from `env` (a missing symbol -> NaN).
    pub fn eval(&self, e: NodeId, env: &HashMap<String, f64>) -> f64 {
        let _ = (e, env);
        todo!()
    }
    /// Human-readable infix form (for messages and tests), e.g. `4*a*x^3 + 2*b*x`.
    pub fn display(&self, e: NodeId) -> String {
        let _ = e;
        todo!()
    }
    /// Straight-line Rust for several roots with shared subexpressions (CSE): returns the
    /// `let` statements (names `{prefix}{k}`) and one f64 expression per root, in order.
    /// `symbols` maps each symbol name to the tokens that read it (e.g. `x` -> `x`,
    /// `a` -> `self.coef[0]`, `g` -> `model.gravity`); a symbol missing from the map is a
    /// bug in the caller and panics. Integer powers are emitted as multiplications (square
    /// and multiply; negative powers as one division), never as `powi`/`powf`.
    pub fn emit(
        &self,
        roots: &[NodeId],
        symbols: &HashMap<String, TokenStream>,
        prefix: &str,
    ) -> (Vec<TokenStream>, Vec<TokenStream>) {
        let _ = (roots, symbols, prefix);
        todo!()
    }
}
