//! Evaluation: the DAG interpreter (`Graph::eval`, one pass in id order, each shared node
//! once) and [`Tape`], the same lowering `emit` uses run as a flat instruction list; the
//! run-time baseline the benchmarks compare generated code against.

use super::graph::{Graph, Node, NodeId};
use super::lower::{Ins, lower};
use crate::functions::Func;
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
    /// `a * b + c` (two roundings, as written: never a fused multiply-add). The fused
    /// forms below occur only in [`Flat`] code.
    MulAdd(u32, u32, u32),
    /// `a * b - c`.
    MulSub(u32, u32, u32),
    /// `c - a * b`.
    SubMul(u32, u32, u32),
    /// `a * b * c`, as `(a * b) * c`.
    MulMul(u32, u32, u32),
}

/// A compiled evaluator for several roots: one register per instruction, no allocation
/// per call with [`Tape::eval_with`]. Built by [`Graph::compile`].
#[derive(Clone, Debug)]
pub struct Tape {
    ops: Vec<Op>,
    outputs: Vec<u32>,
    n_inputs: usize,
    flat: Flat,
}

/// The form [`Tape::eval_uninit`] runs: the inputs a tape reads and its constants (each
/// once) preloaded into the first registers, so the loop dispatches on arithmetic only
/// (about a third of a dynamics tape's instructions are constants and inputs).
#[derive(Clone, Debug)]
struct Flat {
    /// The input index held by each of the first `inputs.len()` registers.
    inputs: Vec<u32>,
    /// The constants, in the registers after the inputs.
    consts: Vec<f64>,
    /// The arithmetic, in the registers after the constants (no `Const`, no `Input`).
    code: Vec<Op>,
    outputs: Vec<u32>,
}

/// Fuses a product read only by the next instruction, a sum, difference or product, into
/// one instruction (`MulAdd`, `MulSub`, `SubMul`, `MulMul`): the same two operations with the
/// same roundings, one dispatch instead of two. Registers are renumbered (`n_pre` of them
/// come before the code).
fn fuse(code: Vec<Op>, outputs: Vec<u32>, n_pre: u32) -> (Vec<Op>, Vec<u32>) {
    let operands = |op: &Op| -> [Option<u32>; 3] {
        match *op {
            Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) => {
                [Some(a), Some(b), None]
            }
            Op::Neg(a) | Op::Sqrt(a) | Op::Sin(a) | Op::Cos(a) | Op::Exp(a) | Op::Ln(a) => {
                [Some(a), None, None]
            }
            Op::MulAdd(a, b, c)
            | Op::MulSub(a, b, c)
            | Op::SubMul(a, b, c)
            | Op::MulMul(a, b, c) => [Some(a), Some(b), Some(c)],
            Op::Const(_) | Op::Input(_) => [None, None, None],
        }
    };
    let total = n_pre as usize + code.len();
    let mut uses = vec![0u32; total];
    for op in &code {
        for a in operands(op).into_iter().flatten() {
            uses[a as usize] += 1;
        }
    }
    for &o in &outputs {
        uses[o as usize] += 1;
    }
    // New register of each old one (a fused product has none).
    let mut new_reg: Vec<u32> = (0..n_pre).collect();
    new_reg.resize(total, u32::MAX);
    let mut out: Vec<Op> = Vec::with_capacity(code.len());
    let mut j = 0;
    while j < code.len() {
        let me = n_pre + j as u32;
        let r = |a: u32| new_reg[a as usize];
        let fused = match (code[j], code.get(j + 1)) {
            (Op::Mul(a, b), Some(&next)) if uses[me as usize] == 1 => match next {
                Op::Add(x, c) | Op::Add(c, x) if x == me && c != me => {
                    Some(Op::MulAdd(r(a), r(b), r(c)))
                }
                Op::Sub(x, c) if x == me && c != me => Some(Op::MulSub(r(a), r(b), r(c))),
                Op::Sub(c, x) if x == me && c != me => Some(Op::SubMul(r(a), r(b), r(c))),
                Op::Mul(x, c) | Op::Mul(c, x) if x == me && c != me => {
                    Some(Op::MulMul(r(a), r(b), r(c)))
                }
                _ => None,
            },
            _ => None,
        };
        let at = n_pre + out.len() as u32;
        if let Some(f) = fused {
            out.push(f);
            new_reg[me as usize + 1] = at;
            j += 2;
        } else {
            out.push(match code[j] {
                Op::Add(a, b) => Op::Add(r(a), r(b)),
                Op::Sub(a, b) => Op::Sub(r(a), r(b)),
                Op::Mul(a, b) => Op::Mul(r(a), r(b)),
                Op::Div(a, b) => Op::Div(r(a), r(b)),
                Op::Neg(a) => Op::Neg(r(a)),
                Op::Sqrt(a) => Op::Sqrt(r(a)),
                Op::Sin(a) => Op::Sin(r(a)),
                Op::Cos(a) => Op::Cos(r(a)),
                Op::Exp(a) => Op::Exp(r(a)),
                Op::Ln(a) => Op::Ln(r(a)),
                other => other,
            });
            new_reg[me as usize] = at;
            j += 1;
        }
    }
    let outputs = outputs.iter().map(|&o| new_reg[o as usize]).collect();
    (out, outputs)
}

impl Flat {
    fn new(ops: &[Op], outputs: &[u32]) -> Flat {
        let (mut inputs, mut consts): (Vec<u32>, Vec<f64>) = (Vec::new(), Vec::new());
        // Where each instruction's value lives: an input slot, a constant slot (offset by
        // the input count once known), or a code register (offset by both).
        enum Slot {
            Input(u32),
            Const(u32),
            Code(u32),
        }
        let mut slots = Vec::with_capacity(ops.len());
        let mut n_code = 0u32;
        for op in ops {
            slots.push(match *op {
                Op::Input(k) => Slot::Input(match inputs.iter().position(|&i| i == k) {
                    Some(p) => p as u32,
                    None => {
                        inputs.push(k);
                        inputs.len() as u32 - 1
                    }
                }),
                Op::Const(c) => Slot::Const(
                    match consts.iter().position(|v| v.to_bits() == c.to_bits()) {
                        Some(p) => p as u32,
                        None => {
                            consts.push(c);
                            consts.len() as u32 - 1
                        }
                    },
                ),
                _ => {
                    n_code += 1;
                    Slot::Code(n_code - 1)
                }
            });
        }
        let (n_in, n_pre) = (inputs.len() as u32, (inputs.len() + consts.len()) as u32);
        let reg = |i: u32| match slots[i as usize] {
            Slot::Input(p) => p,
            Slot::Const(p) => n_in + p,
            Slot::Code(p) => n_pre + p,
        };
        let code: Vec<Op> = ops
            .iter()
            .filter_map(|op| {
                Some(match *op {
                    Op::Const(_)
                    | Op::Input(_)
                    | Op::MulAdd(..)
                    | Op::MulSub(..)
                    | Op::SubMul(..)
                    | Op::MulMul(..) => return None,
                    Op::Add(a, b) => Op::Add(reg(a), reg(b)),
                    Op::Sub(a, b) => Op::Sub(reg(a), reg(b)),
                    Op::Mul(a, b) => Op::Mul(reg(a), reg(b)),
                    Op::Div(a, b) => Op::Div(reg(a), reg(b)),
                    Op::Neg(a) => Op::Neg(reg(a)),
                    Op::Sqrt(a) => Op::Sqrt(reg(a)),
                    Op::Sin(a) => Op::Sin(reg(a)),
                    Op::Cos(a) => Op::Cos(reg(a)),
                    Op::Exp(a) => Op::Exp(reg(a)),
                    Op::Ln(a) => Op::Ln(reg(a)),
                })
            })
            .collect();
        let outputs: Vec<u32> = outputs.iter().map(|&o| reg(o)).collect();
        let (code, outputs) = fuse(code, outputs, n_pre);
        Flat {
            inputs,
            consts,
            code,
            outputs,
        }
    }

    fn registers(&self) -> usize {
        self.inputs.len() + self.consts.len() + self.code.len()
    }

    /// Every operand of code register `j` is below `n_pre + j`, every input below
    /// `n_inputs`, every output a register: what `eval_uninit` relies on.
    fn is_well_formed(&self, n_inputs: usize) -> bool {
        let n_pre = self.inputs.len() + self.consts.len();
        let code_ok = self.code.iter().enumerate().all(|(j, op)| {
            let earlier = |a: u32| (a as usize) < n_pre + j;
            match *op {
                Op::Const(_) | Op::Input(_) => false,
                Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) => {
                    earlier(a) && earlier(b)
                }
                Op::Neg(a) | Op::Sqrt(a) | Op::Sin(a) | Op::Cos(a) | Op::Exp(a) | Op::Ln(a) => {
                    earlier(a)
                }
                Op::MulAdd(a, b, c)
                | Op::MulSub(a, b, c)
                | Op::SubMul(a, b, c)
                | Op::MulMul(a, b, c) => earlier(a) && earlier(b) && earlier(c),
            }
        });
        code_ok
            && self.inputs.iter().all(|&k| (k as usize) < n_inputs)
            && self
                .outputs
                .iter()
                .all(|&o| (o as usize) < self.registers())
    }
}

impl Tape {
    pub(crate) fn new(g: &Graph, roots: &[NodeId], symbol_order: &[&str]) -> Tape {
        let low = lower(g, roots);
        let r = |i: usize| i as u32;
        let ops: Vec<Op> = low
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
        let outputs: Vec<u32> = low.roots.iter().map(|&i| r(i)).collect();
        let flat = Flat::new(&ops, &outputs);
        let tape = Tape {
            ops,
            outputs,
            n_inputs: symbol_order.len(),
            flat,
        };
        // Checked on every tape, not only in debug builds: `eval_uninit` relies on it.
        assert!(
            tape.is_well_formed() && tape.flat.is_well_formed(tape.n_inputs),
            "a malformed tape: {tape:?}"
        );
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
                Op::MulAdd(..) | Op::MulSub(..) | Op::SubMul(..) | Op::MulMul(..) => false,
            }
        });
        ops_ok && self.outputs.iter().all(|&o| (o as usize) < self.ops.len())
    }

    /// Number of instructions.
    pub fn len(&self) -> usize {
        self.ops.len()
    }
    /// The registers [`Tape::eval_uninit`] needs (at most [`Tape::len`]).
    pub fn registers(&self) -> usize {
        self.flat.registers()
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
                Op::MulAdd(a, b, c) => regs[a as usize] * regs[b as usize] + regs[c as usize],
                Op::MulSub(a, b, c) => regs[a as usize] * regs[b as usize] - regs[c as usize],
                Op::SubMul(a, b, c) => regs[c as usize] - regs[a as usize] * regs[b as usize],
                Op::MulMul(a, b, c) => regs[a as usize] * regs[b as usize] * regs[c as usize],
            };
            regs[i] = x;
        }
        for (o, &r) in out.iter_mut().zip(&self.outputs) {
            *o = regs[r as usize];
        }
    }

    /// [`Tape::eval_in`] on registers that need no initialising (`regs.len() >= self.len()`),
    /// without bounds checks in the loop: the run-time families' hot path (`pmb::runtime`),
    /// where the tape's interpretation, not its arithmetic, is the cost.
    #[inline]
    pub fn eval_uninit(
        &self,
        inputs: &[f64],
        regs: &mut [std::mem::MaybeUninit<f64>],
        out: &mut [f64],
    ) {
        let f = &self.flat;
        assert!(
            inputs.len() >= self.n_inputs,
            "Tape::eval_uninit: too few inputs"
        );
        assert!(
            regs.len() >= f.registers(),
            "Tape::eval_uninit: too few registers"
        );
        assert!(
            out.len() >= f.outputs.len(),
            "Tape::eval_uninit: output too short"
        );
        let n_in = f.inputs.len();
        let n_pre = n_in + f.consts.len();
        for (r, &k) in regs.iter_mut().zip(&f.inputs) {
            r.write(inputs[k as usize]);
        }
        for (r, &c) in regs[n_in..n_pre].iter_mut().zip(&f.consts) {
            r.write(c);
        }
        let base = regs.as_mut_ptr();
        for (j, op) in f.code.iter().enumerate() {
            // SAFETY: the flat form is well formed (asserted in `Tape::new`; the fields are
            // private and never changed after): every operand of code register `j` is below
            // `n_pre + j`, so it is in bounds (`n_pre + j < registers() <= regs.len()`) and
            // was written before, as an input, a constant or an earlier code register.
            let x = unsafe {
                let v = |a: u32| (*base.add(a as usize)).assume_init();
                match *op {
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
                    Op::MulAdd(a, b, c) => v(a) * v(b) + v(c),
                    Op::MulSub(a, b, c) => v(a) * v(b) - v(c),
                    Op::SubMul(a, b, c) => v(c) - v(a) * v(b),
                    Op::MulMul(a, b, c) => v(a) * v(b) * v(c),
                    // Never in the flat code (`Flat::is_well_formed` refuses them).
                    Op::Const(c) => c,
                    Op::Input(_) => f64::NAN,
                }
            };
            // SAFETY: `n_pre + j < registers() <= regs.len()`.
            unsafe { (*base.add(n_pre + j)).write(x) };
        }
        for (o, &r) in out.iter_mut().zip(&f.outputs) {
            // SAFETY: every output is a register below `registers()`, all written above.
            *o = unsafe { regs[r as usize].assume_init() };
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
                Op::MulAdd(a, b, c) => v(a) * v(b) + v(c),
                Op::MulSub(a, b, c) => v(a) * v(b) - v(c),
                Op::SubMul(a, b, c) => v(c) - v(a) * v(b),
                Op::MulMul(a, b, c) => v(a) * v(b) * v(c),
            };
            regs.push(x);
        }
        for (o, &r) in out.iter_mut().zip(&self.outputs) {
            *o = regs[r as usize];
        }
    }
}

impl Graph {
    /// Compiles `roots` to a flat instruction list reading the symbols in `symbol_order`
    /// (the input slice of [`Tape::eval`]); a symbol not in the list reads as NaN.
    pub fn compile(&self, roots: &[NodeId], symbol_order: &[&str]) -> Tape {
        Tape::new(self, roots, symbol_order)
    }
}
