//! Run-time families: a `family!` declaration read from text (a file) at run time, through
//! the macro's own front end (`pmb_codegen::front_end`: the same parser, checks, symbolic
//! derivatives, plan and validation, so the same errors), fitted by the same solvers as the
//! generated `fit` (`pmb_core::model::fit`: the same acceptance rules), and evaluated by the
//! plan's flat interpreter (`pmb_codegen::sym::Tape`, the lowering the emitter writes out,
//! operation for operation, so a run-time family and its compiled twin compute the same
//! numbers to the last bit).
//!
//! ```
//! use pmb::gait::{GaitOptions, run};
//! use pmb::stance::Workspace;
//! use pmb::{Model, TouchDown};
//!
//! let octic = pmb::runtime::Family::parse(
//!     "pub Octic { path: y = k*x^8 + a*x^4 + b*x^2 + c, unknowns: a, b, c,
//!                  params: k = 0.0, fit: position, velocity, acceleration }",
//! )?;
//! let model = Model::PAPER;
//! let td = TouchDown::new(17.83f64.to_radians(), 3.0, -0.5, &model)?;
//! let fitted = octic.fit(&td, &model, &[-40.0])?; // a FittedPath: every planner takes it
//! let g = run(&fitted, &td, &model, &GaitOptions::default(), &mut Workspace::new())?;
//! assert!(g.start_force_n.abs() < 1e-6 && g.verification_error_m.is_some_and(|e| e < 1e-6));
//! // The handle every study and command takes (sweep, optimize, scan, the report).
//! let handle = octic.handle();
//! assert_eq!(handle.as_str(), "octic");
//!
//! // A bad declaration: every error at once, rendered like rustc's.
//! let e = pmb::runtime::Family::parse("pub Bad { path: y = a*x^2 + q, unknowns: a, fit: position }")
//!     .unwrap_err();
//! assert_eq!(e.items()[0].line, 1);
//! assert!(e.to_string().starts_with("error: unknown symbol `q` in the path"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Why not `impl pmb::Family`
//!
//! [`pmb_core::Family`] is a compile-time interface: its constants (`NAME`, `UNKNOWNS`, ...)
//! and its static `fit` belong to a type, and a family read at run time is a value, not a
//! type. Its instance half, [`pmb_core::FittedPath`] (name, unknowns, end, path, dynamics
//! and partials), is what the planners (`plan_stance`, `plan_spectral`), the metrics, the
//! verification and `gait::{measure, run}` take; only the fit needs `Family`. So a run-time
//! family is a [`Family`] value here (its [`Family::fit`] plays the static `fit`) whose fit
//! returns a [`RuntimeFitted`], a `Copy` type implementing `FittedPath`, and its
//! [`Family::handle`] is a [`FamilyRef`](crate::studies::family::FamilyRef) like the compiled families' (the studies' helpers
//! are written over `FittedPath`, so both run the same code).
//!
//! # Sizes and memory
//!
//! At most [`MAX_UNKNOWNS`] unknowns and [`MAX_PARAMS`] parameters (a declaration above
//! them is refused with a diagnostic at the first name past the limit): the fitted value
//! keeps fixed-size arrays, so it is `Copy` and allocation-free. The declaration (its
//! names and its tapes, some 15 kB) is leaked once per distinct declaration: parsing a text
//! again returns the same declaration from an intern table (keyed by the text) without
//! parsing or leaking anything, so a process that
//! reads a handful of files leaks a handful of declarations. A process keeps at most
//! [`MAX_DECLARATIONS`] distinct declarations (a program declaring a family per loop
//! iteration is refused with a diagnostic rather than growing without bound: vary a
//! `params:` value instead of the text), and a text is at most [`MAX_TEXT_BYTES`], the
//! command line's cap on a family file.

mod diagnostics;
mod ops;

pub use diagnostics::{Diagnostic, Diagnostics, MAX_PARAMS, MAX_UNKNOWNS};

use std::collections::HashMap;
use std::path::Path;
use std::sync::{Mutex, OnceLock};

use pmb_codegen::Plan;
use pmb_codegen::parse::Cmp;
use pmb_codegen::plan::{End, MAX_CANDIDATES};
use pmb_codegen::sym::Tape;
use pmb_core::model::FittedPath;
use pmb_core::model::fit::{
    accept_root, check_end_ahead, check_params, closed_form_root, damped_newton, linear_solve,
    sides_agree,
};
use pmb_core::nalgebra::{SMatrix, SVector};
use pmb_core::{
    Dynamics, DynamicsPartials, FitError, FitKind, Model, PathDerivs, StanceEnd, TouchDown,
};

/// The most distinct declarations one process keeps (each stays in memory until the process
/// ends: [`Family`] and its fitted values are `Copy` references to it).
pub const MAX_DECLARATIONS: usize = 1024;
/// The largest declaration text, bytes: the command line's cap on a family file.
pub const MAX_TEXT_BYTES: u64 = diagnostics::MAX_FILE_BYTES;

/// The inputs before the unknowns in the dynamics layout: `x, xd, m, g`.
const DYN_LEAD: usize = 4;
/// The inputs before the unknowns in the touch-down layout: `x0, y0, vx0, vy0, g`.
const TD_LEAD: usize = 5;
const DYN_INPUTS: usize = DYN_LEAD + MAX_UNKNOWNS + MAX_PARAMS;
const TD_INPUTS: usize = TD_LEAD + MAX_UNKNOWNS + MAX_PARAMS;

/// How the coefficients are solved for (docs/model.md "Boundary conditions that fit a
/// path's coefficients at touch-down"), as the generated `fit` does.
enum Solve {
    /// `J z = b`: the tape gives the row-major Jacobian, then `b = -R(0)`.
    Linear(Tape),
    /// Damped Newton: the guess (unknowns read as 0), the residuals then the Jacobian at
    /// `z`, and each condition's two sides at `z` (the acceptance test).
    Newton(Box<NewtonTapes>),
    /// The closed form (as the generated `fit`): the guess then each candidate's values
    /// and guards in one tape, each candidate judged by the sides tape and the
    /// constraints; Newton from the guess when none is taken.
    ClosedForm(Box<ClosedTapes>),
}

/// The tapes of a closed-form fit.
struct ClosedTapes {
    /// `-> guess, then per candidate its values and its guards` (unknowns read as 0).
    candidates: Tape,
    /// The number of guards of each candidate (`>= 0` for it to be a root).
    guards: Vec<usize>,
    /// The fallback.
    newton: NewtonTapes,
}

/// The tapes of a design's exact gradients (docs/model.md "Exact gradients of a design").
struct DesignTapes {
    /// `x, coef, params -> d/dz (p .. p'''')` per unknown, then per parameter (as the emitted
    /// `path_partials`).
    path: Tape,
    /// In the touch-down layout: `dR/dcoef` (row-major), `dR/dparam`, `dR/d(x0, y0, vx0, vy0)`
    /// (as the emitted `coef_sensitivity` and `touchdown_sensitivity`).
    fit: Tape,
}

/// The tapes of a Newton fit.
struct NewtonTapes {
    guess: Tape,
    system: Tape,
    sides: Tape,
}

/// A declaration read at run time, planned and compiled to tapes; leaked once per text.
struct RuntimeDecl {
    name: &'static str,
    cli_name: &'static str,
    path: &'static str,
    label: &'static str,
    unknowns: &'static [&'static str],
    params: &'static [&'static str],
    defaults: &'static [f64],
    even: bool,
    end: StanceEnd,
    kind: FitKind,
    /// `x, coef, params -> p .. p''''`, in the dynamics layout.
    path_tape: Tape,
    /// `-> p, p', p - x p', g + p'' xd^2, r` (the emitted `dynamics` finishes from these).
    dyn_tape: Tape,
    /// `-> y, dy, denom, xdd, xdd_x, xdd_xd, F, F_x, F_xd, F_xx, F_xxd, F_xdxd`.
    partials_tape: Tape,
    /// The design partials' tapes, when the plan has them.
    design: Option<DesignTapes>,
    solve: Solve,
    /// `lhs, rhs` of each `require:` constraint, in the touch-down layout.
    constraints: Option<(Tape, &'static [(Cmp, &'static str)])>,
    /// `end: x = <expr>`: the expression in the touch-down layout (the fit evaluates it, as
    /// the generated `fit` does), and the error's reason when it is not finite.
    end_expr: Option<(Tape, &'static str)>,
}

impl std::fmt::Debug for RuntimeDecl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {{ path: y = {} }}", self.name, self.path)
    }
}

/// A family declared at run time: the text of a `family!` declaration (what stands inside
/// `family! { ... }`), parsed, checked and planned by the macro's front end. Cheap to copy.
/// See the [module documentation](self) for an example and for why this is not an
/// `impl pmb::Family`.
#[derive(Clone, Copy, Debug)]
pub struct Family {
    decl: &'static RuntimeDecl,
}

impl PartialEq for Family {
    fn eq(&self, other: &Self) -> bool {
        std::ptr::eq(self.decl, other.decl)
    }
}

/// Declarations by the text of their tokens, at most `cap` of them (see "Sizes and memory"
/// in the module docs).
struct Interned {
    table: HashMap<String, &'static RuntimeDecl>,
    cap: usize,
}

impl Interned {
    fn new(cap: usize) -> Interned {
        Interned {
            table: HashMap::new(),
            cap,
        }
    }

    fn get(&self, key: &str) -> Option<&'static RuntimeDecl> {
        self.table.get(key).copied()
    }

    /// The declaration of `key`: the one kept, or `make`'s, leaked and kept while there is
    /// room; `None` when the table is full (nothing is leaked then).
    fn insert(
        &mut self,
        key: String,
        make: impl FnOnce() -> RuntimeDecl,
    ) -> Option<&'static RuntimeDecl> {
        if let Some(d) = self.get(&key) {
            return Some(d);
        }
        if self.table.len() >= self.cap {
            return None;
        }
        let decl: &'static RuntimeDecl = Box::leak(Box::new(make()));
        self.table.insert(key, decl);
        Some(decl)
    }

    fn len(&self) -> usize {
        self.table.len()
    }
}

/// The process's declarations, at most [`MAX_DECLARATIONS`].
fn interned() -> std::sync::MutexGuard<'static, Interned> {
    static TABLE: OnceLock<Mutex<Interned>> = OnceLock::new();
    TABLE
        .get_or_init(|| Mutex::new(Interned::new(MAX_DECLARATIONS)))
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

impl Family {
    /// Parses a declaration from text; diagnostics name the origin `<text>`.
    pub fn parse(text: &str) -> Result<Family, Diagnostics> {
        Family::parse_named(text, "<text>")
    }

    /// Parses a declaration from text whose diagnostics name `origin` (a file name).
    pub fn parse_named(text: &str, origin: &str) -> Result<Family, Diagnostics> {
        if text.len() as u64 > MAX_TEXT_BYTES {
            return Err(Diagnostics::whole(
                origin,
                format!(
                    "the declaration is larger than {MAX_TEXT_BYTES} bytes ({} bytes): a declaration is a few lines",
                    text.len()
                ),
            ));
        }
        let key = text.to_string();
        if let Some(decl) = interned().get(&key) {
            return Ok(Family { decl });
        }
        let plan = diagnostics::front_end_text(text, origin)?;
        // Another thread may have kept the same declaration meanwhile: `insert` returns it.
        let mut table = interned();
        match table.insert(key, || RuntimeDecl::from_plan(&plan)) {
            Some(decl) => Ok(Family { decl }),
            None => Err(Diagnostics::whole(
                origin,
                format!(
                    "this process has declared {} distinct families, the most it keeps (each stays in memory until the process ends): declare one family with `params:` and vary their values instead of the text, or start a new process",
                    table.len()
                ),
            )),
        }
    }

    /// Reads and parses a declaration file (UTF-8). A file that cannot be read, is not
    /// UTF-8 or is empty gets a diagnostic like any other error, naming the file.
    pub fn from_file(path: &Path) -> Result<Family, Diagnostics> {
        let text = diagnostics::read_file(path)?;
        Family::parse_named(&text, &path.display().to_string())
    }

    /// The declared type name, as written (`Octic`).
    pub fn name(&self) -> &'static str {
        self.decl.name
    }

    /// The name the command line and the outputs use: the declared name in the CLI's
    /// style, lower-case words joined by `-` (`TunedQuartic` -> `tuned-quartic`).
    pub fn cli_name(&self) -> &'static str {
        self.decl.cli_name
    }

    /// The path expression as declared.
    pub fn path_text(&self) -> &'static str {
        self.decl.path
    }

    /// The unknowns' names, in declaration order.
    pub fn unknown_names(&self) -> &'static [&'static str] {
        self.decl.unknowns
    }

    /// The design parameters' names, in declaration order.
    pub fn param_names(&self) -> &'static [&'static str] {
        self.decl.params
    }

    /// The parameters' declared defaults.
    pub fn param_defaults(&self) -> &'static [f64] {
        self.decl.defaults
    }

    /// Whether `p(-x) = p(x)` (decided symbolically).
    pub fn is_even(&self) -> bool {
        self.decl.even
    }

    /// How the stance ends: [`StanceEnd::AtFittedX`] for an `end: x = <expr>` (as the compiled
    /// `Family::END`), whose position each fit evaluates (`FittedPath::end` of the fitted
    /// value is [`StanceEnd::AtX`]).
    pub fn end(&self) -> StanceEnd {
        self.decl.end
    }

    /// A linear solve, Newton's method, or the closed form with Newton as its fallback.
    pub fn fit_kind(&self) -> FitKind {
        self.decl.kind
    }

    /// Fits the unknowns at this touch-down, as the generated `fit` would: the same
    /// parameter checks, the same solver (one row-equilibrated solve, the closed form's
    /// candidates, or damped Newton from the declared guess), the same acceptance of a root,
    /// the same `require:` checks, the same errors.
    pub fn fit(
        &self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
    ) -> Result<RuntimeFitted, FitError> {
        let d = self.decl;
        check_params(d.name, d.params, params)?;
        let mut td_in = [0.0; TD_INPUTS];
        td_in[..TD_LEAD].copy_from_slice(&[td.x0, td.y0, td.vx0, td.vy0, model.gravity]);
        let p0 = TD_LEAD + d.unknowns.len();
        td_in[p0..p0 + params.len()].copy_from_slice(params);
        let coef = match d.unknowns.len() {
            1 => solve_n::<1>(d, &mut td_in),
            2 => solve_n::<2>(d, &mut td_in),
            3 => solve_n::<3>(d, &mut td_in),
            4 => solve_n::<4>(d, &mut td_in),
            5 => solve_n::<5>(d, &mut td_in),
            6 => solve_n::<6>(d, &mut td_in),
            7 => solve_n::<7>(d, &mut td_in),
            8 => solve_n::<8>(d, &mut td_in),
            n => unreachable!("{n} unknowns passed the run-time limit of {MAX_UNKNOWNS}"),
        }?;
        let nu = d.unknowns.len();
        td_in[TD_LEAD..TD_LEAD + nu].copy_from_slice(&coef[..nu]);
        if let Some(constraint) = failed_constraint(d, &td_in) {
            return Err(FitError::Constraint {
                family: d.name,
                constraint,
            });
        }
        if !coef[..nu].iter().all(|v| v.is_finite()) {
            return Err(FitError::NonFinite { family: d.name });
        }
        // `end: x = <expr>` at this touch-down and these parameters, as the generated `fit`
        // evaluates it (docs/model.md "Asymmetric stance"); the planners read `AtX`.
        let end = match &d.end_expr {
            None => d.end,
            Some((tape, reason)) => {
                let mut x = [0.0];
                run_tape(tape, &td_in, &mut x);
                if !x[0].is_finite() {
                    return Err(FitError::NoSolution {
                        family: d.name,
                        reason,
                    });
                }
                StanceEnd::AtX(x[0])
            }
        };
        // A stance runs forward from x0: an end at or behind it is never reached
        // (docs/model.md "Asymmetric stance"), as the generated `fit` checks.
        if let StanceEnd::AtX(xe) = end {
            check_end_ahead(d.name, xe, td.x0)?;
        }
        let mut inputs = [0.0; DYN_INPUTS];
        inputs[DYN_LEAD..DYN_LEAD + nu].copy_from_slice(&coef[..nu]);
        inputs[DYN_LEAD + nu..DYN_LEAD + nu + params.len()].copy_from_slice(params);
        Ok(RuntimeFitted {
            decl: d,
            inputs,
            end,
        })
    }
}

/// The unknowns of a linear, Newton or closed-form fit with `N` unknowns (`td_in` in the touch-down
/// layout, the unknowns' slots used as scratch): the generated `fit`'s solve, step by step.
fn solve_n<const N: usize>(
    d: &'static RuntimeDecl,
    td_in: &mut [f64; TD_INPUTS],
) -> Result<[f64; MAX_UNKNOWNS], FitError> {
    let z = match &d.solve {
        Solve::Linear(tape) => {
            let mut out = [0.0; MAX_UNKNOWNS * (MAX_UNKNOWNS + 1)];
            td_in[TD_LEAD..TD_LEAD + N].fill(0.0);
            run_tape(tape, td_in, &mut out[..N * N + N]);
            let a = SMatrix::<f64, N, N>::from_row_slice(&out[..N * N]);
            let b = SVector::<f64, N>::from_column_slice(&out[N * N..N * N + N]);
            linear_solve::<N>(d.name, a, b)?
        }
        Solve::Newton(tapes) => {
            td_in[TD_LEAD..TD_LEAD + N].fill(0.0);
            let mut g = [0.0; MAX_UNKNOWNS];
            run_tape(&tapes.guess, td_in, &mut g[..N]);
            newton_n::<N>(d, tapes, td_in, &g[..N])?
        }
        Solve::ClosedForm(cf) => {
            td_in[TD_LEAD..TD_LEAD + N].fill(0.0);
            let total = N + cf.guards.iter().map(|g| N + g).sum::<usize>();
            let mut small = [0.0; 64];
            let mut big = Vec::new();
            let out: &mut [f64] = if total <= small.len() {
                &mut small[..total]
            } else {
                big.resize(total, 0.0);
                &mut big
            };
            run_tape(&cf.candidates, td_in, out);
            let start: [f64; N] = std::array::from_fn(|i| out[i]);
            let mut cands = [[f64::NAN; N]; MAX_CANDIDATES];
            let mut at = N;
            for (c, &ng) in cands.iter_mut().zip(&cf.guards) {
                let (vals, guards) = out[at..at + N + ng].split_at(N);
                if guards.iter().all(|&q| q >= 0.0) {
                    c.copy_from_slice(vals);
                }
                at += N + ng;
            }
            let chosen = closed_form_root::<N>(&cands[..cf.guards.len()], &start, |z| {
                td_in[TD_LEAD..TD_LEAD + N].copy_from_slice(z);
                sides_hold(&cf.newton.sides, td_in, N) && constraints_hold(d, td_in)
            });
            match chosen {
                Some(z) => SVector::<f64, N>::from_column_slice(&z),
                None => {
                    td_in[TD_LEAD..TD_LEAD + N].fill(0.0);
                    newton_n::<N>(d, &cf.newton, td_in, &start)?
                }
            }
        }
    };
    let mut coef = [0.0; MAX_UNKNOWNS];
    coef[..N].copy_from_slice(z.as_slice());
    Ok(coef)
}

/// Damped Newton from `start` and the acceptance of its root (the generated `fit`'s
/// Newton solve, step by step; `td_in` in the touch-down layout).
fn newton_n<const N: usize>(
    d: &'static RuntimeDecl,
    tapes: &NewtonTapes,
    td_in: &mut [f64; TD_INPUTS],
    start: &[f64],
) -> Result<SVector<f64, N>, FitError> {
    let NewtonTapes { system, sides, .. } = tapes;
    let start = SVector::<f64, N>::from_column_slice(start);
    let base = *td_in;
    let z = damped_newton::<N>(
        d.name,
        |z: &SVector<f64, N>| {
            let mut input = base;
            input[TD_LEAD..TD_LEAD + N].copy_from_slice(z.as_slice());
            let mut out = [0.0; MAX_UNKNOWNS * (MAX_UNKNOWNS + 1)];
            run_tape(system, &input, &mut out[..N + N * N]);
            let r = SVector::<f64, N>::from_column_slice(&out[..N]);
            let j = SMatrix::<f64, N, N>::from_row_slice(&out[N..N + N * N]);
            if r.iter().chain(j.iter()).all(|v| v.is_finite()) {
                Some((r, j))
            } else {
                None
            }
        },
        start,
    )?;
    // The damped Newton stops on a residual small relative to the root's size,
    // which accepts spurious roots at infinity: each condition against its sides.
    td_in[TD_LEAD..TD_LEAD + N].copy_from_slice(z.as_slice());
    let mut s = [0.0; 2 * MAX_UNKNOWNS];
    run_tape(sides, td_in, &mut s[..2 * N]);
    accept_root(d.name, s[..2 * N].chunks(2).map(|lr| (lr[0], lr[1])))?;
    Ok(z)
}

/// Whether each of the `n` conditions holds at the unknowns in `td_in`, as a Newton root is
/// accepted ([`sides_agree`]).
fn sides_hold(sides: &Tape, td_in: &[f64; TD_INPUTS], n: usize) -> bool {
    let mut s = [0.0; 2 * MAX_UNKNOWNS];
    run_tape(sides, td_in, &mut s[..2 * n]);
    s[..2 * n].chunks(2).all(|lr| sides_agree(lr[0], lr[1]))
}

/// The first `require:` constraint that fails at the unknowns in `td_in`, if any.
fn failed_constraint(d: &RuntimeDecl, td_in: &[f64; TD_INPUTS]) -> Option<&'static str> {
    let (tape, checks) = d.constraints.as_ref()?;
    let mut sides = [0.0; 2 * 16];
    let mut big = Vec::new();
    let out: &mut [f64] = if 2 * checks.len() <= sides.len() {
        &mut sides[..2 * checks.len()]
    } else {
        big.resize(2 * checks.len(), 0.0);
        &mut big
    };
    run_tape(tape, td_in, out);
    checks.iter().enumerate().find_map(|(k, &(cmp, text))| {
        let (l, r) = (out[2 * k], out[2 * k + 1]);
        let ok = match cmp {
            Cmp::Gt => l > r,
            Cmp::Ge => l >= r,
            Cmp::Lt => l < r,
            Cmp::Le => l <= r,
        };
        (!ok).then_some(text)
    })
}

/// Whether every `require:` constraint holds at the unknowns in `td_in`.
fn constraints_hold(d: &RuntimeDecl, td_in: &[f64; TD_INPUTS]) -> bool {
    failed_constraint(d, td_in).is_none()
}

/// Runs a tape on registers of the stack when it is short (every hot tape of the paper's
/// families is), or on this thread's scratch buffer (grown once, then reused: no
/// allocation per call).
#[inline]
fn run_tape(tape: &Tape, inputs: &[f64], out: &mut [f64]) {
    use std::mem::MaybeUninit;
    #[inline(always)]
    fn on_stack<const R: usize>(tape: &Tape, inputs: &[f64], out: &mut [f64]) {
        // Uninitialised: the tape writes each register before it reads it.
        let mut regs = [MaybeUninit::<f64>::uninit(); R];
        tape.eval_uninit(inputs, &mut regs, out);
    }
    thread_local! {
        static SCRATCH: std::cell::RefCell<Vec<MaybeUninit<f64>>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    match tape.registers() {
        0..=32 => on_stack::<32>(tape, inputs, out),
        33..=64 => on_stack::<64>(tape, inputs, out),
        65..=128 => on_stack::<128>(tape, inputs, out),
        129..=256 => on_stack::<256>(tape, inputs, out),
        n => SCRATCH.with(|s| {
            let mut regs = s.borrow_mut();
            if regs.len() < n {
                regs.resize(n, MaybeUninit::uninit());
            }
            tape.eval_uninit(inputs, &mut regs, out);
        }),
    }
}

/// A run-time family with fitted coefficients: what the planners, metrics and
/// verification take ([`FittedPath`]). `Copy`, no allocation: a reference to the leaked
/// declaration and the tapes' input vector with the coefficients and parameters in place.
#[derive(Clone, Copy, Debug)]
pub struct RuntimeFitted {
    decl: &'static RuntimeDecl,
    /// `[x, xd, m, g, coef.., params..]` with the leading four filled per call.
    inputs: [f64; DYN_INPUTS],
    /// Where the stance ends: the declaration's end, an `end: x = <expr>` evaluated by the fit.
    end: StanceEnd,
}

impl RuntimeFitted {
    /// The family this was fitted from.
    pub fn family(&self) -> Family {
        Family { decl: self.decl }
    }

    #[inline(always)]
    fn inputs(&self, x: f64, xd: f64, model: &Model) -> [f64; DYN_INPUTS] {
        let mut i = self.inputs;
        i[0] = x;
        i[1] = xd;
        i[2] = model.mass;
        i[3] = model.gravity;
        i
    }
}

impl FittedPath for RuntimeFitted {
    fn name(&self) -> &'static str {
        self.decl.name
    }
    fn unknown_names(&self) -> &'static [&'static str] {
        self.decl.unknowns
    }
    fn param_names(&self) -> &'static [&'static str] {
        self.decl.params
    }
    fn end(&self) -> StanceEnd {
        self.end
    }
    fn coefficients(&self) -> &[f64] {
        &self.inputs[DYN_LEAD..DYN_LEAD + self.decl.unknowns.len()]
    }
    fn params(&self) -> &[f64] {
        let p0 = DYN_LEAD + self.decl.unknowns.len();
        &self.inputs[p0..p0 + self.decl.params.len()]
    }
    #[inline]
    fn path(&self, x: f64) -> PathDerivs {
        let mut i = self.inputs;
        i[0] = x;
        let mut o = [0.0; 5];
        run_tape(&self.decl.path_tape, &i, &mut o);
        path_derivs(&o)
    }
    #[inline]
    fn dynamics(&self, x: f64, xd: f64, model: &Model) -> Dynamics {
        let mut o = [0.0; 5];
        run_tape(&self.decl.dyn_tape, &self.inputs(x, xd, model), &mut o);
        let [y, dy, denom, n, r] = o;
        // As the emitted `dynamics`: `q = N / denom` once, `xdd = x q`, `F = m r q`.
        let q = n / denom;
        Dynamics {
            y,
            dy,
            denom,
            xdd: x * q,
            force: model.mass * r * q,
            force_per_length: model.mass * q,
        }
    }
    #[inline]
    fn dynamics_partials(&self, x: f64, xd: f64, model: &Model) -> DynamicsPartials {
        let mut o = [0.0; 12];
        run_tape(&self.decl.partials_tape, &self.inputs(x, xd, model), &mut o);
        DynamicsPartials {
            y: o[0],
            dy: o[1],
            denom: o[2],
            xdd: o[3],
            xdd_x: o[4],
            xdd_xd: o[5],
            force: o[6],
            force_x: o[7],
            force_xd: o[8],
            force_xx: o[9],
            force_xxd: o[10],
            force_xdxd: o[11],
        }
    }
    fn path_partials(&self, x: f64, out: &mut [PathDerivs]) -> bool {
        let Some(tapes) = &self.decl.design else {
            return false;
        };
        let n = self.decl.unknowns.len() + self.decl.params.len();
        let mut i = self.inputs;
        i[0] = x;
        let mut o = [0.0; 5 * (MAX_UNKNOWNS + MAX_PARAMS)];
        run_tape(&tapes.path, &i, &mut o[..5 * n]);
        for (d, v) in out.iter_mut().zip(o[..5 * n].chunks(5)) {
            *d = path_derivs(v);
        }
        true
    }
    fn design_sensitivity(
        &self,
        td: &TouchDown,
        model: &Model,
        out: &mut [f64],
    ) -> Option<Result<(), FitError>> {
        let d = self.decl;
        let tapes = d.design.as_ref()?;
        let (nu, np) = (d.unknowns.len(), d.params.len());
        let mut td_in = [0.0; TD_INPUTS];
        td_in[..TD_LEAD].copy_from_slice(&[td.x0, td.y0, td.vx0, td.vy0, model.gravity]);
        td_in[TD_LEAD..TD_LEAD + nu + np]
            .copy_from_slice(&self.inputs[DYN_LEAD..DYN_LEAD + nu + np]);
        let cols = np + 4;
        let mut o = [0.0; MAX_UNKNOWNS * (MAX_UNKNOWNS + MAX_PARAMS + 4)];
        run_tape(&tapes.fit, &td_in, &mut o[..nu * (nu + cols)]);
        // Rows k of `[dR/dparam | dR/dtd]`, the right-hand sides of `J dc = -dR`.
        let (jac, rest) = o.split_at(nu * nu);
        let (by_param, by_td) = rest.split_at(nu * np);
        let rhs = |k: usize, c: usize| {
            if c < np {
                by_param[k * np + c]
            } else {
                by_td[k * 4 + c - np]
            }
        };
        let solved = match nu {
            1 => design_columns::<1>(d.name, jac, cols, rhs, out),
            2 => design_columns::<2>(d.name, jac, cols, rhs, out),
            3 => design_columns::<3>(d.name, jac, cols, rhs, out),
            4 => design_columns::<4>(d.name, jac, cols, rhs, out),
            5 => design_columns::<5>(d.name, jac, cols, rhs, out),
            6 => design_columns::<6>(d.name, jac, cols, rhs, out),
            7 => design_columns::<7>(d.name, jac, cols, rhs, out),
            8 => design_columns::<8>(d.name, jac, cols, rhs, out),
            n => unreachable!("{n} unknowns passed the run-time limit of {MAX_UNKNOWNS}"),
        };
        Some(solved)
    }
}

/// `p .. p''''` from a tape's five outputs.
fn path_derivs(o: &[f64]) -> PathDerivs {
    PathDerivs {
        y: o[0],
        dy: o[1],
        d2y: o[2],
        d3y: o[3],
        d4y: o[4],
    }
}

/// `dc/dz = -J^-1 dR/dz`, one column per design variable, by the fit's own solve.
fn design_columns<const N: usize>(
    family: &'static str,
    jac: &[f64],
    cols: usize,
    rhs: impl Fn(usize, usize) -> f64,
    out: &mut [f64],
) -> Result<(), FitError> {
    let a = SMatrix::<f64, N, N>::from_row_slice(&jac[..N * N]);
    pmb_core::model::fit::sensitivity_columns::<N>(family, a, cols, rhs, out)
}

/// `TunedQuartic` -> `tuned-quartic`: lower-case words joined by `-` (a capital after a
/// lower-case letter or a digit starts a word; `_` is a `-`).
pub(crate) fn kebab(name: &str) -> String {
    let mut out = String::new();
    let mut prev_lower = false;
    for c in name.chars() {
        if c == '_' {
            if !out.is_empty() && !out.ends_with('-') {
                out.push('-');
            }
            prev_lower = false;
            continue;
        }
        if c.is_uppercase() && prev_lower && !out.ends_with('-') {
            out.push('-');
        }
        prev_lower = c.is_lowercase() || c.is_ascii_digit();
        out.extend(c.to_lowercase());
    }
    out.trim_end_matches('-').to_string()
}

fn leak_str(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

fn leak_strs(v: &[String]) -> &'static [&'static str] {
    Box::leak(
        v.iter()
            .map(|s| leak_str(s.clone()))
            .collect::<Vec<_>>()
            .into_boxed_slice(),
    )
}

impl RuntimeDecl {
    /// The tapes of a plan within the run-time limits (checked by the front end here).
    fn from_plan(plan: &Plan) -> RuntimeDecl {
        let nu = plan.unknowns.len();
        let names = |lead: &[&'static str]| -> Vec<String> {
            lead.iter()
                .map(ToString::to_string)
                .chain(plan.unknowns.iter().cloned())
                .chain(plan.params.iter().cloned())
                .collect()
        };
        let dyn_names = names(&["x", "xd", "m", "g"]);
        let td_names = names(&["x0", "y0", "vx0", "vy0", "g"]);
        let dyn_order: Vec<&str> = dyn_names.iter().map(String::as_str).collect();
        let td_order: Vec<&str> = td_names.iter().map(String::as_str).collect();
        let g = &plan.graph;
        let flat = |rows: &[Vec<pmb_codegen::sym::NodeId>]| -> Vec<pmb_codegen::sym::NodeId> {
            rows.iter().flatten().copied().collect()
        };
        let path_tape = g.compile(&plan.p, &dyn_order);
        let dyn_tape = g.compile(
            &[plan.p[0], plan.p[1], plan.denom, plan.n, plan.r],
            &dyn_order,
        );
        let partials_tape = g.compile(
            &[
                plan.p[0],
                plan.p[1],
                plan.denom,
                plan.xdd,
                plan.xdd_x,
                plan.xdd_xd,
                plan.force,
                plan.force_x,
                plan.force_xd,
                plan.force_xx,
                plan.force_xxd,
                plan.force_xdxd,
            ],
            &dyn_order,
        );
        let design = plan.design.as_ref().map(|dp| {
            let path: Vec<_> = dp.d_path.iter().flatten().copied().collect();
            let mut fit = flat(&plan.jacobian);
            fit.extend(flat(&plan.d_res_dparam));
            fit.extend(dp.d_res_dtouchdown.iter().flatten());
            DesignTapes {
                path: g.compile(&path, &dyn_order),
                fit: g.compile(&fit, &td_order),
            }
        });
        let solve = if plan.linear {
            let mut roots = flat(&plan.jacobian);
            roots.extend(&plan.lin_b);
            Solve::Linear(g.compile(&roots, &td_order))
        } else {
            let guess = plan
                .guess
                .as_ref()
                .expect("a nonlinear family passed the checks with a guess");
            let mut system = plan.residuals.clone();
            system.extend(flat(&plan.jacobian));
            let sides: Vec<_> = plan.sides.iter().flat_map(|&(l, r)| [l, r]).collect();
            let newton = NewtonTapes {
                guess: g.compile(guess, &td_order),
                system: g.compile(&system, &td_order),
                sides: g.compile(&sides, &td_order),
            };
            match &plan.closed_form {
                None => Solve::Newton(Box::new(newton)),
                Some(cf) => {
                    let mut roots = guess.clone();
                    for c in &cf.candidates {
                        roots.extend(&c.values);
                        roots.extend(&c.nonneg);
                    }
                    Solve::ClosedForm(Box::new(ClosedTapes {
                        candidates: g.compile(&roots, &td_order),
                        guards: cf.candidates.iter().map(|c| c.nonneg.len()).collect(),
                        newton,
                    }))
                }
            }
        };
        let constraints = (!plan.require.is_empty()).then(|| {
            let roots: Vec<_> = plan.require.iter().flat_map(|c| [c.lhs, c.rhs]).collect();
            let checks: Vec<(Cmp, &'static str)> = plan
                .require
                .iter()
                .map(|c| (c.cmp, leak_str(c.text.clone())))
                .collect();
            (
                g.compile(&roots, &td_order),
                &*Box::leak(checks.into_boxed_slice()),
            )
        });
        let end_expr = match plan.end {
            End::AtExpr(e) => Some((
                g.compile(&[e], &td_order),
                leak_str(format!(
                    "the stance end `x = {}` is not finite at this touch-down with these parameters",
                    g.display(e)
                )),
            )),
            _ => None,
        };
        debug_assert!(nu <= MAX_UNKNOWNS && plan.params.len() <= MAX_PARAMS);
        RuntimeDecl {
            name: leak_str(plan.name.clone()),
            cli_name: leak_str(kebab(&plan.name)),
            path: leak_str(plan.path_text.clone()),
            label: leak_str(format!("y = {}", plan.path_text)),
            unknowns: leak_strs(&plan.unknowns),
            params: leak_strs(&plan.params),
            defaults: Box::leak(plan.param_defaults.clone().into_boxed_slice()),
            even: plan.even,
            end: match plan.end {
                End::Mirror(_) => StanceEnd::MirrorPoint,
                End::ForceZero => StanceEnd::ForceZero,
                End::AtX(x) => StanceEnd::AtX(x),
                // The family's constant, as `Family::END`; each fit evaluates `end_expr`.
                End::AtExpr(_) => StanceEnd::AtFittedX,
            },
            kind: if plan.linear {
                FitKind::Linear
            } else if plan.closed_form.is_some() {
                FitKind::ClosedForm
            } else {
                FitKind::Newton
            },
            path_tape,
            dyn_tape,
            partials_tape,
            design,
            solve,
            constraints,
            end_expr,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kebab_names() {
        assert_eq!(kebab("TunedQuartic"), "tuned-quartic");
        assert_eq!(kebab("Octic"), "octic");
        assert_eq!(kebab("FreeSextic"), "free-sextic");
        assert_eq!(kebab("Cos2Path"), "cos2-path");
        assert_eq!(kebab("my_path"), "my-path");
        assert_eq!(kebab("ABC"), "abc");
    }

    /// Issue 25: 20 000 distinct texts grew a process by 293 MB. The table keeps at most its
    /// cap, refuses the next one without leaking it, and still returns the ones it keeps.
    #[test]
    fn the_table_of_declarations_is_bounded() {
        let text = |k: usize| {
            format!(
                "pub B{k} {{ path: y = a*x^2 + b + {k}e-9*x^4, unknowns: a, b, fit: position, velocity }}"
            )
        };
        let decl = |k: usize| {
            let plan = diagnostics::front_end_text(&text(k), "<text>").unwrap();
            RuntimeDecl::from_plan(&plan)
        };
        let mut t = Interned::new(3);
        let kept: Vec<_> = (0..3)
            .map(|k| t.insert(text(k), || decl(k)).expect("room"))
            .collect();
        assert_eq!(t.len(), 3);
        let mut made = false;
        assert!(
            t.insert(text(3), || {
                made = true;
                decl(3)
            })
            .is_none()
        );
        assert!(!made, "a declaration past the cap is not even built");
        assert_eq!(t.len(), 3);
        // A kept text is still served, from the table.
        let again = t.insert(text(1), || panic!("not rebuilt")).expect("kept");
        assert!(std::ptr::eq(again, kept[1]));
        assert_eq!(t.len(), 3);
    }

    /// The command line's cap on a family file holds for a text too (Python's `Family`).
    #[test]
    fn a_text_larger_than_the_file_cap_is_refused() {
        let big = format!(
            "pub Big {{ path: y = a*x^2 + b, unknowns: a, b, fit: position, velocity }}{}",
            " ".repeat(MAX_TEXT_BYTES as usize)
        );
        let e = Family::parse(&big).unwrap_err();
        assert_eq!(
            e.messages(),
            [format!(
                "the declaration is larger than 1048576 bytes ({} bytes): a declaration is a few lines",
                big.len()
            )]
        );
        let at_cap = &big[..MAX_TEXT_BYTES as usize];
        assert!(Family::parse(at_cap).is_ok());
    }

    #[test]
    fn a_text_is_parsed_once() {
        let text = "pub Once { path: y = a*x^2 + b, unknowns: a, b, fit: position, velocity }";
        let a = Family::parse(text).unwrap();
        let b = Family::parse_named(text, "other.family").unwrap();
        assert_eq!(a, b);
        assert_eq!(a.cli_name(), "once");
    }
}
