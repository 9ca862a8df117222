//! Generated code against hand-written, runtime-evaluated and dual-number evaluators, and the
//! pipeline's speed (benches/RESULTS.md has the figures and the commands).
//!
//! The one benchmark target of the workspace member `pmb-bench` (benches/Cargo.toml, whose
//! dev-dependencies are the peers measured here: `cargo test --workspace` builds none of them).
//! `cargo bench -p pmb-bench` (a few minutes); `cargo bench -p pmb-bench -- leg_force` etc. for
//! one group;
//! `python3 scripts/bench_ratios.py` reads the estimates of the last run and prints the ratios
//! against the targets.
//!
//! Groups (ids `KIND/family`, so criterion files them under `GROUP/KIND/family/`):
//! - `leg_force`: `F` and `xdd` over a fixed batch of 1024 `(x, xd)` points, for KIND in
//!   `generated` (the macro's code), `hand_written` (`pmb_core::handwritten`), `runtime` (the
//!   IR interpreter `Graph::eval`, via `RuntimeFamily`), `runtime_tape` (the IR compiled to a
//!   flat `Tape`), `runtime_exmex` (the path parsed and differentiated at run time by exmex)
//!   and `dual` (the path's derivatives by num-dual's second-order dual numbers), for the
//!   tuned quartic, the free sextic (`a = -10`) and the circle;
//! - `stance`: one whole gait without verification (fit, stance, metrics, flight:
//!   `gait::measure`) at rtol 1e-10 from the reference touch-down (3 / -0.5 m/s at the
//!   SLIP-periodic attack angle) on a reused workspace, ids `KIND/FAMILY` with KIND in
//!   `spectral`, `spectral_hand_written`, `time`, `time_hand_written` (the planner in x or in
//!   time; the generated family or its hand-written twin in `pmb_core::handwritten` through
//!   the same planner) and FAMILY in `tuned-quartic`, `free-sextic` (a = -12.24... default of
//!   the declaration), `circle`; and `runtime/FAMILY`, `runtime_time/FAMILY` for the first two:
//!   the same declaration read at run time from `examples/families/FAMILY.family`
//!   (`pmb::runtime`, evaluated by its tapes) through the same spectral (time) planner;
//! - `sweep`: `spectral/tuned-quartic-34x34`, the paper's grid in process (rayon, no files);
//! - `viability`: `tuned-quartic-91x101x91`, the symmetric re-plan's Q-map over 91 apex heights
//!   (0.95..1.4 m) x 101 speeds (2..7 m/s) x 91 attack angles (5..50 deg), 836 381 steps, no
//!   verification, with the pruning and the measure (in process, no files);
//! - `integrator`: the tuned-quartic stance ODE (6 states, no events) over the stance time at
//!   rtol = atol = 1e-10, our DOPRI5 (`ours`) against ode_solvers' DOPRI5 (`ode_solvers`);
//! - `expand`: `pmb_codegen::expand` on the six declarations of `generated/src`;
//! - `periodic_angle`: the SLIP periodic attack angle at rtol 1e-10, cold (no cache, a reused
//!   workspace): `fast` (`periodic_attack_angle_in`) against `reference`
//!   (`periodic_attack_angle_scan_reference`, the upward scan and Brent), at the paper's
//!   touch-down (`paper`: 3 / -0.5 m/s, `pmb gait`'s default) and over speeds 1.5..6 m/s in
//!   0.5 m/s steps at its velocity angle, 9.46 deg (`speeds`: ten solves).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use exmex::prelude::*;
use num_dual::{Dual2_64, DualNum, second_derivative};
use pmb::catalog::FamilyName;
use pmb::core::handwritten::{HandCircle, HandFreeSextic, HandTunedQuartic};
use pmb::core::integrate::{EventSpec, RungeKutta, Tolerance};
use pmb::core::slip::{
    periodic_attack_angle, periodic_attack_angle_in, periodic_attack_angle_scan_reference,
};
use pmb::core::stance::{StanceOptions, Workspace, plan_stance};
use pmb::families::{Circle, FreeSextic, TunedQuartic};
use pmb::gait::{GaitOptions, Planner, measure};
use pmb::studies::sweep::{SweepSpec, run_sweep};
use pmb::{Family, Model, TouchDown};
use pmb_codegen::proc_macro2::TokenStream;
use pmb_codegen::{Plan, RuntimeFamily};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

/// The free sextic's design parameter in the benchmarks (inside the paper's sweep [-30, 10]).
const SEXTIC_A: f64 = -10.0;
const BATCH: usize = 1024;

fn reference() -> (TouchDown, Model) {
    let model = Model::PAPER;
    let theta0 = periodic_attack_angle(3.0, -0.5, &model, &StanceOptions::default()).unwrap();
    (TouchDown::new(theta0, 3.0, -0.5, &model).unwrap(), model)
}

/// 1024 `(x, xd)` points across the reference stance (x from x0 to -x0).
fn batch(td: &TouchDown) -> Vec<(f64, f64)> {
    (0..BATCH)
        .map(|k| {
            let u = k as f64 / (BATCH - 1) as f64;
            let w = 2.0 * u - 1.0;
            (td.x0 * -w, td.vx0 * (0.85 + 0.15 * w * w))
        })
        .collect()
}

/// `(xdd, F)` from the path's value and first two derivatives (docs/model.md "Planning a PMB
/// stance"), for the evaluators that produce only those.
#[inline]
fn from_path(x: f64, xd: f64, p: f64, dp: f64, d2p: f64, m: &Model) -> (f64, f64) {
    let q = (m.gravity + d2p * xd * xd) / (p - x * dp);
    (x * q, m.mass * (x * x + p * p).sqrt() * q)
}

fn sum_family<F: Family>(fam: &F, pts: &[(f64, f64)], m: &Model) -> f64 {
    let mut acc = 0.0;
    for &(x, xd) in pts {
        let d = fam.dynamics(x, xd, m);
        acc += d.xdd + d.force;
    }
    acc
}

/// The workspace root (the nearest ancestor holding `generated/src`).
fn root() -> PathBuf {
    let mut dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    while !dir.join("generated/src/lib.rs").exists() {
        assert!(dir.pop(), "no workspace root");
    }
    dir
}

/// The tokens inside the one `family!` invocation of `generated/src/<module>.rs`.
fn declaration(module: &str) -> TokenStream {
    let path = root().join("generated/src").join(format!("{module}.rs"));
    let src = std::fs::read_to_string(&path).unwrap();
    let file = syn::parse_file(&src).unwrap();
    file.items
        .iter()
        .find_map(|item| match item {
            syn::Item::Macro(m)
                if m.mac
                    .path
                    .segments
                    .last()
                    .is_some_and(|s| s.ident == "family") =>
            {
                Some(m.mac.tokens.clone())
            }
            _ => None,
        })
        .unwrap_or_else(|| panic!("no family! in {}", path.display()))
}

/// One family's contenders, all at the same coefficients (the generated fit's).
struct Contenders {
    label: &'static str,
    coef: Vec<f64>,
    params: Vec<f64>,
    runtime: RuntimeFamily,
    tape: pmb_codegen::sym::Tape,
    /// The tape's inputs: `x, xd, m, g`, then the coefficients and parameters.
    tape_inputs: Vec<f64>,
    /// exmex: `p, p', p''` and, per expression, where each of its variables comes from in
    /// `[x, coef.., params..]`.
    exmex: Vec<(FlatEx<f64>, Vec<usize>)>,
}

impl Contenders {
    fn new<F: Family>(label: &'static str, module: &str, fam: &F, m: &Model) -> Self {
        let plan = Plan::from_tokens(declaration(module)).unwrap();
        let names: Vec<String> = plan
            .unknowns
            .iter()
            .chain(plan.params.iter())
            .cloned()
            .collect();
        let mut order: Vec<&str> = vec!["x", "xd", "m", "g"];
        order.extend(names.iter().map(String::as_str));
        let tape = plan.graph.compile(&[plan.xdd, plan.force], &order);
        let coef = fam.coefficients().to_vec();
        let params = fam.params().to_vec();
        let mut tape_inputs = vec![0.0, 0.0, m.mass, m.gravity];
        tape_inputs.extend(coef.iter().chain(params.iter()));

        // exmex on the declared path text, differentiated at run time.
        let p = exmex::parse::<f64>(F::PATH).unwrap();
        let x_idx = p.var_names().iter().position(|v| v == "x").unwrap();
        let dp = p.clone().partial(x_idx).unwrap();
        let d2p = dp.clone().partial(x_idx).unwrap();
        let slot = |e: &FlatEx<f64>| -> Vec<usize> {
            e.var_names()
                .iter()
                .map(|v| {
                    if v == "x" {
                        0
                    } else {
                        1 + names.iter().position(|n| n == v).unwrap()
                    }
                })
                .collect()
        };
        let exmex = [p, dp, d2p]
            .into_iter()
            .map(|e| {
                let s = slot(&e);
                (e, s)
            })
            .collect();
        Contenders {
            label,
            coef,
            params,
            runtime: RuntimeFamily::from_plan(plan),
            tape,
            tape_inputs,
            exmex,
        }
    }

    fn sum_runtime(&self, pts: &[(f64, f64)], m: &Model) -> f64 {
        let mut acc = 0.0;
        for &(x, xd) in pts {
            let (xdd, f) =
                self.runtime
                    .dynamics(&self.coef, &self.params, x, xd, m.mass, m.gravity);
            acc += xdd + f;
        }
        acc
    }

    fn sum_tape(&self, pts: &[(f64, f64)], inputs: &mut [f64], regs: &mut Vec<f64>) -> f64 {
        let mut acc = 0.0;
        let mut out = [0.0; 2];
        for &(x, xd) in pts {
            inputs[0] = x;
            inputs[1] = xd;
            self.tape.eval_with(inputs, &mut out, regs);
            acc += out[0] + out[1];
        }
        acc
    }

    fn sum_exmex(&self, pts: &[(f64, f64)], m: &Model) -> f64 {
        let mut vals = [0.0f64; 8];
        vals[1..1 + self.coef.len()].copy_from_slice(&self.coef);
        let np = self.coef.len() + 1;
        vals[np..np + self.params.len()].copy_from_slice(&self.params);
        let mut args = [0.0f64; 8];
        let mut acc = 0.0;
        for &(x, xd) in pts {
            vals[0] = x;
            let mut d = [0.0; 3];
            for (k, (e, slots)) in self.exmex.iter().enumerate() {
                for (a, &s) in args.iter_mut().zip(slots) {
                    *a = vals[s];
                }
                d[k] = e.eval(&args[..slots.len()]).unwrap();
            }
            let (xdd, f) = from_path(x, xd, d[0], d[1], d[2], m);
            acc += xdd + f;
        }
        acc
    }
}

/// The paths as generic functions of a dual number (num-dual).
fn dual_path(label: &str, coef: &[f64], params: &[f64], x: Dual2_64) -> Dual2_64 {
    match label {
        "tuned-quartic" => x.powi(4) * coef[0] + x.powi(2) * coef[1] + coef[2],
        "free-sextic" => {
            x.powi(6) * params[0] + x.powi(4) * coef[0] + x.powi(2) * coef[1] + coef[2]
        }
        "circle" => -(-(x * x) + coef[1] * coef[1]).sqrt() + coef[0],
        _ => unreachable!(),
    }
}

fn sum_dual(label: &str, coef: &[f64], params: &[f64], pts: &[(f64, f64)], m: &Model) -> f64 {
    let mut acc = 0.0;
    for &(x, xd) in pts {
        let (p, dp, d2p) = second_derivative(|z| dual_path(label, coef, params, z), x);
        let (xdd, f) = from_path(x, xd, p, dp, d2p, m);
        acc += xdd + f;
    }
    acc
}

fn leg_force(c: &mut Criterion) {
    let (td, m) = reference();
    let pts = batch(&td);
    let mut group = c.benchmark_group("leg_force");
    group.throughput(Throughput::Elements(BATCH as u64));

    let q = TunedQuartic::fit(&td, &m, &[]).unwrap();
    let s = FreeSextic::fit(&td, &m, &[SEXTIC_A]).unwrap();
    let ci = Circle::fit(&td, &m, &[]).unwrap();
    let hq = HandTunedQuartic::fit(&td, &m, &[]).unwrap();
    let hs = HandFreeSextic::fit(&td, &m, &[SEXTIC_A]).unwrap();
    let hc = HandCircle::fit(&td, &m, &[]).unwrap();

    // Same numbers from every contender (so the same work is timed).
    let contenders = [
        Contenders::new("tuned-quartic", "tuned_quartic", &q, &m),
        Contenders::new("free-sextic", "free_sextic", &s, &m),
        Contenders::new("circle", "circle", &ci, &m),
    ];
    let generated = [
        sum_family(&q, &pts, &m),
        sum_family(&s, &pts, &m),
        sum_family(&ci, &pts, &m),
    ];
    let hand = [
        sum_family(&hq, &pts, &m),
        sum_family(&hs, &pts, &m),
        sum_family(&hc, &pts, &m),
    ];
    for (k, ct) in contenders.iter().enumerate() {
        let mut inputs = ct.tape_inputs.clone();
        let mut regs = Vec::new();
        let others = [
            hand[k],
            ct.sum_runtime(&pts, &m),
            ct.sum_tape(&pts, &mut inputs, &mut regs),
            ct.sum_exmex(&pts, &m),
            sum_dual(ct.label, &ct.coef, &ct.params, &pts, &m),
        ];
        for v in others {
            let rel = (v - generated[k]).abs() / generated[k].abs();
            assert!(
                rel < 1e-9,
                "{}: {v} vs generated {}",
                ct.label,
                generated[k]
            );
        }
    }

    macro_rules! family_bench {
        ($label:expr, $fam:expr) => {
            group.bench_function(BenchmarkId::new("generated", $label), |b| {
                b.iter(|| sum_family(black_box(&$fam), black_box(&pts), &m))
            });
        };
    }
    macro_rules! hand_bench {
        ($label:expr, $fam:expr) => {
            group.bench_function(BenchmarkId::new("hand_written", $label), |b| {
                b.iter(|| sum_family(black_box(&$fam), black_box(&pts), &m))
            });
        };
    }
    family_bench!("tuned-quartic", q);
    hand_bench!("tuned-quartic", hq);
    family_bench!("free-sextic", s);
    hand_bench!("free-sextic", hs);
    family_bench!("circle", ci);
    hand_bench!("circle", hc);

    for ct in &contenders {
        group.bench_function(BenchmarkId::new("runtime", ct.label), |b| {
            b.iter(|| ct.sum_runtime(black_box(&pts), &m))
        });
        let mut inputs = ct.tape_inputs.clone();
        let mut regs = Vec::new();
        group.bench_function(BenchmarkId::new("runtime_tape", ct.label), |b| {
            b.iter(|| ct.sum_tape(black_box(&pts), &mut inputs, &mut regs))
        });
        group.bench_function(BenchmarkId::new("runtime_exmex", ct.label), |b| {
            b.iter(|| ct.sum_exmex(black_box(&pts), &m))
        });
        group.bench_function(BenchmarkId::new("dual", ct.label), |b| {
            b.iter(|| sum_dual(ct.label, &ct.coef, &ct.params, black_box(&pts), &m))
        });
    }
    group.finish();
}

/// One gait without the report or verification: fit, stance, metrics, flight (on a reused
/// workspace), with the given planner. Panics if the spectral planner handed over, so a
/// `spectral` figure is never a time-domain one.
fn gait<F: Family>(td: &TouchDown, m: &Model, planner: Planner, ws: &mut Workspace) -> f64 {
    let opts = GaitOptions {
        verify: false,
        planner,
        ..GaitOptions::default()
    };
    let fam = F::fit(td, m, F::default_params()).unwrap();
    let s = measure(&fam, td, m, &opts, ws).unwrap();
    assert_eq!(s.planner, planner, "{:?}", s.fallback);
    s.work_j + s.max_force_n
}

/// The declaration of `examples/families/LABEL.family`, read at run time.
fn runtime_family(label: &str) -> pmb::runtime::Family {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(format!("examples/families/{label}.family"));
    pmb::runtime::Family::from_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// [`gait`] for a run-time family: its fit, then the same `measure`.
fn runtime_gait(
    fam: pmb::runtime::Family,
    td: &TouchDown,
    m: &Model,
    planner: Planner,
    ws: &mut Workspace,
) -> f64 {
    let opts = GaitOptions {
        verify: false,
        planner,
        ..GaitOptions::default()
    };
    let fitted = fam.fit(td, m, fam.param_defaults()).unwrap();
    let s = measure(&fitted, td, m, &opts, ws).unwrap();
    assert_eq!(s.planner, planner, "{:?}", s.fallback);
    s.work_j + s.max_force_n
}

fn stance(c: &mut Criterion) {
    let (td, m) = reference();
    let mut group = c.benchmark_group("stance");
    let mut ws = Workspace::new();
    macro_rules! pair {
        ($label:expr, $gen:ty, $hand:ty) => {
            for planner in [Planner::Spectral, Planner::Time] {
                let (g, h) = (
                    gait::<$gen>(&td, &m, planner, &mut ws),
                    gait::<$hand>(&td, &m, planner, &mut ws),
                );
                assert!((g - h).abs() < 1e-9 * g, "{g} vs {h}");
                let kind = planner.as_str();
                group.bench_function(BenchmarkId::new(kind, $label), |b| {
                    b.iter(|| gait::<$gen>(black_box(&td), &m, planner, &mut ws))
                });
                let hand = format!("{kind}_hand_written");
                group.bench_function(BenchmarkId::new(hand, $label), |b| {
                    b.iter(|| gait::<$hand>(black_box(&td), &m, planner, &mut ws))
                });
            }
        };
    }
    pair!("tuned-quartic", TunedQuartic, HandTunedQuartic);
    pair!("free-sextic", FreeSextic, HandFreeSextic);
    pair!("circle", Circle, HandCircle);
    // The run-time twins of the first two, through the same planners.
    for (label, compiled) in [
        (
            "tuned-quartic",
            gait::<TunedQuartic> as fn(&TouchDown, &Model, Planner, &mut Workspace) -> f64,
        ),
        ("free-sextic", gait::<FreeSextic>),
    ] {
        let fam = runtime_family(label);
        for (kind, planner) in [
            ("runtime", Planner::Spectral),
            ("runtime_time", Planner::Time),
        ] {
            let (r, g) = (
                runtime_gait(fam, &td, &m, planner, &mut ws),
                compiled(&td, &m, planner, &mut ws),
            );
            assert_eq!(
                r, g,
                "{label}: the run-time family computes the compiled numbers"
            );
            group.bench_function(BenchmarkId::new(kind, label), |b| {
                b.iter(|| runtime_gait(fam, black_box(&td), &m, planner, &mut ws))
            });
        }
    }
    group.finish();
}

/// The 3D stance of the tuned quartic at the periodic alternating gait with `vz = 0.1` m/s
/// (docs/model.md "The stance in 3D"): the fit in the planar frame and the stance planned in
/// time, unverified, as `stance/time/tuned-quartic` plans the planar one beside it.
fn stance3d(c: &mut Criterion) {
    use pmb::core::space::{Lateral, SpaceTouchDown, measure as measure3d, periodic_azimuth};
    let (td, m) = reference();
    let mut ws = Workspace::new();
    let opts = StanceOptions::default();
    let fit = |td: &TouchDown, m: &Model| TunedQuartic::fit(td, m, &[]);
    let phi = periodic_azimuth(&td, 0.1, &m, &opts, fit, &mut ws)
        .unwrap()
        .foot_azimuth;
    let lateral = Lateral {
        vz0: 0.1,
        foot_azimuth: phi,
    };
    let run = |td: &TouchDown, ws: &mut Workspace| {
        let std = SpaceTouchDown::new(td, &lateral, &m).unwrap();
        let (ftd, fm) = std.fit_frame(&m);
        let fam = TunedQuartic::fit(&ftd, &fm, &[]).unwrap();
        let s = measure3d(&fam, &std, &m, &opts, ws).unwrap();
        s.work_j + s.max_force_n
    };
    // The same stance solved in rho (`space::radial`, the metrics alone as the time planner's
    // `measure` gives them).
    let radial = |td: &TouchDown, ws: &mut Workspace| {
        let std = SpaceTouchDown::new(td, &lateral, &m).unwrap();
        let (ftd, fm) = std.fit_frame(&m);
        let fam = TunedQuartic::fit(&ftd, &fm, &[]).unwrap();
        let s = pmb::core::space::radial::measure(&fam, &std, &m, opts.rtol, ws).unwrap();
        s.work_j + s.max_force_n
    };
    let mut group = c.benchmark_group("stance3d");
    group.bench_function(BenchmarkId::new("time", "tuned-quartic"), |b| {
        b.iter(|| run(black_box(&td), &mut ws))
    });
    group.bench_function(BenchmarkId::new("spectral", "tuned-quartic"), |b| {
        b.iter(|| radial(black_box(&td), &mut ws))
    });
    group.finish();
}

/// The paper's 34 x 34 tuned-quartic sweep in process (no files), spectral planner.
fn sweep(c: &mut Criterion) {
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    let spec = SweepSpec::paper(FamilyName::TunedQuartic, 1e-10);
    assert_eq!(spec.options.planner, Planner::Spectral);
    group.bench_function(BenchmarkId::new("spectral", "tuned-quartic-34x34"), |b| {
        b.iter(|| run_sweep(black_box(&spec), &|| {}).unwrap().cells.len())
    });
    group.finish();
}

/// The viability map in process: 836 381 steps of the tuned quartic's symmetric
/// re-plan (every apex of the grid lies above every touch-down height, so every cell plans a
/// stance), then the viable set and the measure.
fn viability(c: &mut Criterion) {
    use pmb::steps::Policy;
    use pmb::studies::range::Grid;
    use pmb::studies::viability::{ActionAxis, ActionVar, ViabilitySpec, run_qmap};
    let mut group = c.benchmark_group("viability");
    group.sample_size(10);
    let family: pmb::studies::family::FamilyRef = FamilyName::TunedQuartic.into();
    let spec = ViabilitySpec {
        family,
        policy: Policy::Symmetric,
        params: Vec::new(),
        height_m: Grid::new(0.95, 1.4, 0.005).unwrap(),
        speed_mps: Grid::new(2.0, 7.0, 0.05).unwrap(),
        actions: vec![ActionAxis {
            var: ActionVar::Theta0Deg,
            name: "theta0-deg".into(),
            grid: Grid::new(5.0, 50.0, 0.5).unwrap(),
        }],
        model: Model::PAPER,
        options: GaitOptions::new(1e-10),
        max_force_n: None,
    };
    group.bench_function("tuned-quartic-91x101x91", |b| {
        b.iter(|| {
            let q = run_qmap(black_box(&spec), &|| {}).unwrap();
            assert_eq!(q.cells.len(), 91 * 101 * 91);
            q.viability().passes
        })
    });
    group.finish();
}

/// The constrained design of the README (two variables, two limits) beside its baseline, one
/// unverified gait of the same family with the leg's knee: the ratio is the design's cost in
/// gaits (issue target: under 50 ms); and that gait with its exact gradient in two variables.
fn optimize(c: &mut Criterion) {
    use pmb::studies::design::solve;
    use pmb::studies::limits::{DESIGN_LIMITS, free_sextic_design};
    let mut group = c.benchmark_group("optimize");
    group.sample_size(10);
    let model = Model::PAPER;
    let td = TouchDown::new(17.83f64.to_radians(), 3.0, -0.5, &model).unwrap();
    let family: pmb::studies::family::FamilyRef = FamilyName::FreeSextic.into();
    let problem =
        free_sextic_design(&td, &model, &GaitOptions::new(1e-10), &DESIGN_LIMITS).unwrap();
    group.bench_function(BenchmarkId::new("constrained", "free-sextic"), |b| {
        b.iter(|| solve(black_box(&problem), &|_| {}).unwrap().objective)
    });
    let opts = GaitOptions {
        verify: false,
        leg: Some(pmb::leg::Leg::DEFAULT),
        ..GaitOptions::new(1e-10)
    };
    let mut ws = Workspace::new();
    group.bench_function(BenchmarkId::new("gait-with-leg", "free-sextic"), |b| {
        b.iter(|| {
            family
                .gait(black_box(&td), &model, &[-16.0], &opts, &mut ws)
                .unwrap()
                .cot
        })
    });
    // The same gait with the exact derivatives of its metrics in `a` and the attack angle
    // (issue target: a gradient within 3x a gait per variable).
    let r0 = model.leg_length;
    let dirs = [
        pmb::gait::Direction {
            params: vec![1.0],
            touchdown: [0.0; 4],
        },
        pmb::gait::Direction {
            params: vec![0.0],
            touchdown: [-r0 * td.theta0.cos(), -r0 * td.theta0.sin(), 0.0, 0.0],
        },
    ];
    group.bench_function(
        BenchmarkId::new("gait-with-gradient-2", "free-sextic"),
        |b| {
            b.iter(|| {
                let (g, d) = family
                    .gait_gradient(black_box(&td), &model, &[-16.0], &opts, &mut ws, &dirs)
                    .unwrap();
                g.cot + d.unwrap()[1].cot
            })
        },
    );
    group.finish();
}

/// The stance right-hand side `[x, xd, W, Ws, Jy, Jx]'` (as in `plan_stance`).
/// The six-component stance state `[x, xd, W, Ws, Jy, Jx]` both integrators solve here
/// (the planner's own state also carries `∫x dt`).
type State = pmb::nalgebra::SVector<f64, 6>;

#[inline]
fn stance_rhs<F: Family>(fam: &F, m: &Model, s: &[f64; 6]) -> [f64; 6] {
    let (x, xd) = (s[0], s[1]);
    let d = fam.dynamics(x, xd, m);
    let yd = d.dy * xd;
    let r = (x * x + d.y * d.y).sqrt();
    let fr = d.force / r;
    let power = fr * (x * xd + d.y * yd);
    [xd, d.xdd, power.abs(), power, fr * d.y, fr * x]
}

struct OdeSystem {
    fam: TunedQuartic,
    model: Model,
}

impl ode_solvers::System<f64, ode_solvers::Vector6<f64>> for OdeSystem {
    fn system(&self, _t: f64, y: &ode_solvers::Vector6<f64>, dy: &mut ode_solvers::Vector6<f64>) {
        let s = [y[0], y[1], y[2], y[3], y[4], y[5]];
        let f = stance_rhs(&self.fam, &self.model, &s);
        for (d, v) in dy.iter_mut().zip(f) {
            *d = v;
        }
    }
}

fn integrator(c: &mut Criterion) {
    let (td, m) = reference();
    let fam = TunedQuartic::fit(&td, &m, &[]).unwrap();
    let mut ws = Workspace::new();
    let t_end = plan_stance(&fam, &td, &m, &StanceOptions::default(), &mut ws)
        .unwrap()
        .stance_time_s();
    let y0 = [td.x0, td.vx0, 0.0, 0.0, 0.0, 0.0];
    let rtol = 1e-10;
    let specs: [EventSpec; 0] = [];
    let mut ours = RungeKutta::<6>::new();
    let run_ours = |ours: &mut RungeKutta<6>| {
        let out = ours
            .solve(
                Tolerance::new(rtol),
                |_t, s: &State| State::from(stance_rhs(&fam, &m, &(*s).into())),
                0.0,
                State::from(y0),
                t_end,
                |_, _| [],
                &specs,
            )
            .unwrap();
        out.y[0]
    };
    let run_theirs = || {
        let sys = OdeSystem { fam, model: m };
        let mut solver = ode_solvers::Dopri5::new(
            sys,
            0.0,
            t_end,
            0.0,
            ode_solvers::Vector6::from_row_slice(&y0),
            rtol,
            rtol,
        );
        solver.set_output(ode_solvers::OutputType::Sparse);
        solver.integrate().unwrap();
        solver.y_out().last().unwrap()[0]
    };
    // The same problem: both land on the mirror point.
    let (a, b) = (run_ours(&mut ours), run_theirs());
    assert!(
        (a + td.x0).abs() < 1e-8 && (b + td.x0).abs() < 1e-8,
        "{a} {b}"
    );
    let mut group = c.benchmark_group("integrator");
    group.bench_function(BenchmarkId::new("ours", "tuned-quartic"), |bch| {
        bch.iter(|| run_ours(black_box(&mut ours)))
    });
    group.bench_function(BenchmarkId::new("ode_solvers", "tuned-quartic"), |bch| {
        bch.iter(run_theirs)
    });
    group.finish();
}

fn expand(c: &mut Criterion) {
    let modules = [
        "circle",
        "quadratic",
        "quartic",
        "sextic",
        "tuned_quartic",
        "free_sextic",
    ];
    let decls: Vec<TokenStream> = modules.iter().map(|m| declaration(m)).collect();
    let mut group = c.benchmark_group("expand");
    group.sample_size(10);
    group.bench_function(BenchmarkId::new("expand", "all-six"), |b| {
        b.iter(|| {
            decls
                .iter()
                .map(|d| {
                    pmb_codegen::expand(black_box(d.clone()))
                        .into_iter()
                        .count()
                })
                .sum::<usize>()
        })
    });
    group.finish();
}

/// The SLIP periodic attack angle, cold: the fast solve against the reference scan.
fn periodic_angle(c: &mut Criterion) {
    type Solve = fn(
        f64,
        f64,
        &Model,
        &StanceOptions,
        &mut Workspace,
    ) -> Result<f64, pmb::core::slip::SlipError>;
    let mut group = c.benchmark_group("periodic_angle");
    group.sample_size(15);
    group.warm_up_time(Duration::from_millis(300));
    group.measurement_time(Duration::from_secs(1));
    let model = Model::PAPER;
    let opts = StanceOptions::default();
    let beta = 0.5f64.atan2(3.0);
    let speeds: Vec<(f64, f64)> = (0..10)
        .map(|i| {
            let v = 1.5 + 0.5 * i as f64;
            (v * beta.cos(), -v * beta.sin())
        })
        .collect();
    let solves: [(&str, Solve); 2] = [
        ("fast", periodic_attack_angle_in),
        ("reference", periodic_attack_angle_scan_reference),
    ];
    for (kind, solve) in solves {
        let mut ws = Workspace::new();
        group.bench_function(BenchmarkId::new(kind, "paper"), |b| {
            b.iter(|| solve(black_box(3.0), black_box(-0.5), &model, &opts, &mut ws).unwrap())
        });
        group.bench_function(BenchmarkId::new(kind, "speeds"), |b| {
            b.iter(|| {
                speeds
                    .iter()
                    .map(|&(vx, vy)| solve(black_box(vx), vy, &model, &opts, &mut ws).unwrap())
                    .sum::<f64>()
            })
        });
    }
    group.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = benches;
    config = config();
    targets = leg_force, stance, stance3d, sweep, integrator, expand, optimize, viability,
        periodic_angle
}
criterion_main!(benches);
