//! The symbolic engine: an expression DAG with hash-consed nodes (docs/design.md "sym/").
//!
//! API CONTRACT (parse/check/plan/emit are written against it; keep these signatures):
//! - Every constructor simplifies as it builds (constant folding, identities `0+a`, `1*a`,
//!   `a^1`, `a^0`, flattening and sorting of sums and products, collecting like terms
//!   `2a + 3a = 5a`, collecting integer powers `a^2 * a^3 = a^5`, `(a^2)^3 = a^6`,
//!   `(-a)^even = a^even`), so structurally equal expressions get the same `NodeId`.
//! - `sub`, `div`, `neg` are sugar over `add`, `mul`, `powi(_, -1)`, `mul(num(-1), _)`.
//! - Symbols are identified by name (`x`, `xd`, `g`, `m`, coefficient and parameter names...).
//!
//! Layout, one concern a file:
//! - `graph.rs`: the DAG, its node forms and the constructors' entry points.
//! - `simplify.rs`: the canonical forms every constructor goes through (sums, products,
//!   functions), the only place that creates nodes.
//! - `diff.rs`: derivative and substitution, both one pass over the DAG in id order.
//! - `eval.rs`: the interpreter and the compiled [`Tape`].
//! - `isolate.rs`: solving `e = 0` for a symbol occurring once (the closed-form fit).
//! - `lower.rs`: DAG -> straight-line instructions (shared by `emit` and [`Tape`]).
//! - `emit.rs`: instructions -> Rust tokens; `display.rs`: infix text for messages.
//!
//! Canonical form (what makes equal expressions share an id):
//! - `Num` holds a finite constant (or a non-finite literal the user wrote); folding only
//!   ever produces finite values, anything else stays symbolic (`1/0`, `ln(0)`, `sqrt(-1)`).
//! - `Add(c, terms)`: `c + sum k_i t_i`, terms sorted by id, each `t_i` neither a constant
//!   nor a sum nor a product with a coefficient other than 1; `k_i != 0`.
//! - `Mul(k, factors)`: `k * prod b_i^e_i`, bases sorted by id, never a product, never a
//!   foldable constant; `e_i != 0`. A sum used as a base has a positive leading term (the
//!   sign goes into `k`), so `(x-y)^2 = (y-x)^2`. A constant times a single sum is
//!   distributed (`2(a+b) = 2a+2b`).
//! - `sin`/`cos` of a negated argument pull the sign out, so evenness is structural.
//!
//! Children always have smaller ids than their parents (a node can only refer to nodes that
//! already exist), so ascending id order is a topological order: every pass over the DAG is
//! a loop, never a recursion.

mod diff;
mod display;
mod emit;
mod eval;
mod graph;
mod isolate;
mod lower;
mod simplify;
#[cfg(test)]
mod tests;

pub use crate::functions::Func;
pub use eval::Tape;
pub use graph::{EXPONENT_CAP, Graph, Node, NodeId, Real};
pub use isolate::{Branch, MAX_BRANCHES};
