//! Evaluation: the DAG interpreter (`Graph::eval`, one pass in id order, each shared node
//! once) and [`Tape`], the same lowering `emit` uses run as a flat instruction list; the
//! run-time baseline the benchmarks compare generated code against.

use super::lower::{Ins, lower};
use super::{Func, Graph, Node, NodeId};
use std::collections::HashMap;

impl Graph {
    pub(crate) fn eval_impl(&self, e: NodeId, env: &HashMap<String, f64>) -> f64 {
        let mut val = vec![f64::NAN; e.0 as usize + 1];
        for n in self.reachable(&[e]) {
            val[n.0 as usize] = match self.node(n) {
                Node::Num(v) => v.get(),
                Node::Sym(s) => env.get(s).copied().unwrap_or(f64::NAN),
                Node::Add(c, t) => t
                    .iter()
                    .fold(c.get(), |s, &(t, k)| s + k.get() * val[t.0 as usize]),
                Node::Mul(k, f) => f
                    .iter()
                    .fold(k.get(), |p, &(b, e)| p * val[b.0 as usize].powi(e)),
                Node::Func(f, a) => f.apply(val[a.0 as usize]),
            };
        }
        val[e.0 as usize]
    }
}

#[derive(Clone, Copy, Debug)]
enum Op {
    Const(f64),
    Input(u32),
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Neg(u32),
    Sqrt(u32),
    Sin(u32),
    Cos(u32),
    Exp(u32),
    Ln(u32),
}

/// A compiled evaluator for several roots: one register per instruction, no allocation
/// per call with [`Tape::eval_with`]. Built by [`Graph::compile`].
#[derive(Clone, Debug)]
pub struct Tape {
    ops: Vec<Op>,
    outputs: Vec<u32>,
    n_inputs: usize,
}

impl Tape {
    pub(crate) fn new(g: &Graph, roots: &[NodeId], symbol_order: &[&str]) -> Tape {
        let low = lower(g, roots);
        let r = |i: usize| i as u32;
        let ops = low
            .ins
            .iter()
            .map(|i| match *i {
                Ins::Const(v) => Op::Const(v.get()),
                Ins::Sym(ref s) => match symbol_order.iter().position(|n| n == s) {
                    Some(k) => Op::Input(k as u32),
                    None => Op::Const(f64::NAN),
                },
                Ins::Add(a, b) => Op::Add(r(a), r(b)),
                Ins::Sub(a, b) => Op::Sub(r(a), r(b)),
                Ins::Mul(a, b) => Op::Mul(r(a), r(b)),
                Ins::Div(a, b) => Op::Div(r(a), r(b)),
                Ins::Neg(a) => Op::Neg(r(a)),
                Ins::Func(f, a) => match f {
                    Func::Sqrt => Op::Sqrt(r(a)),
                    Func::Sin => Op::Sin(r(a)),
                    Func::Cos => Op::Cos(r(a)),
                    Func::Exp => Op::Exp(r(a)),
                    Func::Ln => Op::Ln(r(a)),
                },
            })
            .collect();
        let tape = Tape {
            ops,
            outputs: low.roots.iter().map(|&i| r(i)).collect(),
            n_inputs: symbol_order.len(),
        };
        debug_assert!(tape.is_well_formed());
        tape
    }

    /// Every operand reads an earlier register, every input is within `n_inputs`, every
    /// output is a register: what [`Tape::eval_in`] relies on (true by construction).
    fn is_well_formed(&self) -> bool {
        let ops_ok = self.ops.iter().enumerate().all(|(i, op)| {
            let earlier = |a: u32| (a as usize) < i;
            match *op {
                Op::Const(_) => true,
                Op::Input(k) => (k as usize) < self.n_inputs,
                Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) => {
                    earlier(a) && earlier(b)
                }
                Op::Neg(a) | Op::Sqrt(a) | Op::Sin(a) | Op::Cos(a) | Op::Exp(a) | Op::Ln(a) => {
                    earlier(a)
                }
            }
        });
        ops_ok && self.outputs.iter().all(|&o| (o as usize) < self.ops.len())
    }

    /// Number of instructions.
    pub fn len(&self) -> usize {
        self.ops.len()
    }
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }
    pub fn n_outputs(&self) -> usize {
        self.outputs.len()
    }

    /// Evaluates every root: `inputs` in the compiled symbol order, one value per root into
    /// `out`. Allocates its registers; see [`Tape::eval_with`] for the allocation-free form.
    pub fn eval(&self, inputs: &[f64], out: &mut [f64]) {
        let mut regs = Vec::new();
        self.eval_with(inputs, out, &mut regs);
    }

    /// [`Tape::eval`] into caller-owned registers, `regs.len() >= self.len()`: no allocation
    /// and no growth, so a run-time family can evaluate on a fixed scratch buffer. The
    /// arithmetic is the lowering's, operation for operation, so the values are the ones the
    /// emitted code computes (the same roots through `Graph::emit`), to the last bit.
    #[inline]
    pub fn eval_in(&self, inputs: &[f64], regs: &mut [f64], out: &mut [f64]) {
        assert!(
            inputs.len() >= self.n_inputs,
            "Tape::eval_in: too few inputs"
        );
        assert!(
            regs.len() >= self.ops.len(),
            "Tape::eval_in: too few registers"
        );
        assert!(
            out.len() >= self.outputs.len(),
            "Tape::eval_in: output too short"
        );
        let regs = &mut regs[..self.ops.len()];
        for i in 0..regs.len() {
            let x = match self.ops[i] {
                Op::Const(c) => c,
                Op::Input(k) => inputs[k as usize],
                Op::Add(a, b) => regs[a as usize] + regs[b as usize],
                Op::Sub(a, b) => regs[a as usize] - regs[b as usize],
                Op::Mul(a, b) => regs[a as usize] * regs[b as usize],
                Op::Div(a, b) => regs[a as usize] / regs[b as usize],
                Op::Neg(a) => -regs[a as usize],
                Op::Sqrt(a) => regs[a as usize].sqrt(),
                Op::Sin(a) => regs[a as usize].sin(),
                Op::Cos(a) => regs[a as usize].cos(),
                Op::Exp(a) => regs[a as usize].exp(),
                Op::Ln(a) => regs[a as usize].ln(),
            };
            regs[i] = x;
        }
        for (o, &r) in out.iter_mut().zip(&self.outputs) {
            *o = regs[r as usize];
        }
    }

    /// [`Tape::eval`] with caller-owned registers (reused across calls).
    pub fn eval_with(&self, inputs: &[f64], out: &mut [f64], regs: &mut Vec<f64>) {
        assert!(inputs.len() >= self.n_inputs, "Tape::eval: too few inputs");
        assert!(
            out.len() >= self.outputs.len(),
            "Tape::eval: output too short"
        );
        regs.clear();
        regs.reserve(self.ops.len());
        for op in &self.ops {
            let v = |i: u32| regs[i as usize];
            let x = match *op {
                Op::Const(c) => c,
                Op::Input(k) => inputs[k as usize],
                Op::Add(a, b) => v(a) + v(b),
                Op::Sub(a, b) => v(a) - v(b),
                Op::Mul(a, b) => v(a) * v(b),
                Op::Div(a, b) => v(a) / v(b),
                Op::Neg(a) => -v(a),
                Op::Sqrt(a) => v(a).sqrt(),
                Op::Sin(a) => v(a).sin(),
                Op::Cos(a) => v(a).cos(),
                Op::Exp(a) => v(a).exp(),
                Op::Ln(a) => v(a).ln(),
            };
            regs.push(x);
        }
        for (o, &r) in out.iter_mut().zip(&self.outputs) {
            *o = regs[r as usize];
        }
    }
}
