//! A fixed amount of work for profilers (`perf record`, `valgrind --tool=callgrind`; see
//! `scripts/callgrind.sh`): `cargo run --release --example profile_gait -- ARGS`.
//!
//! `eval KIND FAMILY N`: N passes of `F` and `xdd` over the benchmarks' 1024-point batch, KIND
//! `generated` or `hand`, FAMILY `tuned-quartic`, `free-sextic` (a = -10) or `circle`;
//! `gait KIND N`: N tuned-quartic gaits (fit, stance with events, metrics, at rtol 1e-10 from
//! the reference touch-down; KIND `generated`, `hand`, `spectral` (the planner in x), or
//! `verified` for `pmb_gait` with the verification replay); `twin PLANNER KIND FAMILY N`: N
//! gaits through `gait::measure` (no verification, as the `stance` bench group) with PLANNER
//! `spectral` or `time`, KIND `compiled`, `hand` (the hand-written twin: tuned quartic,
//! circle) or `runtime` (the same declaration read at run time from
//! `examples/families/FAMILY.family`), FAMILY `tuned-quartic`, `free-sextic` or `circle`; `none`:
//! the setup only (to subtract).

use pmb::core::handwritten::{HandCircle, HandFreeSextic, HandTunedQuartic};
use pmb::core::stance::spectral::plan_spectral;
use pmb::core::stance::{StanceOptions, plan_stance};
use pmb::families::{Circle, FreeSextic, TunedQuartic};
use pmb::prelude::*;
use std::hint::black_box;

/// The benchmarks' batch: 1024 `(x, xd)` points across the reference stance.
fn batch(td: &TouchDown) -> Vec<(f64, f64)> {
    (0..1024)
        .map(|k| {
            let u = k as f64 / 1023.0;
            (
                td.x0 * (1.0 - 2.0 * u),
                td.vx0 * (0.85 + 0.15 * (2.0 * u - 1.0).powi(2)),
            )
        })
        .collect()
}

fn eval_batch<F: Family>(fam: &F, pts: &[(f64, f64)], model: &Model) -> f64 {
    let mut acc = 0.0;
    for &(x, xd) in pts {
        let d = fam.dynamics(black_box(x), black_box(xd), model);
        acc += d.force + d.xdd;
    }
    acc
}

fn gait<F: Family>(td: &TouchDown, model: &Model, ws: &mut Workspace) -> f64 {
    let fam = F::fit(td, model, F::default_params()).unwrap();
    let mut st = plan_stance(&fam, td, model, &StanceOptions::default(), ws).unwrap();
    st.metrics().work_j
}

/// One gait of a fitted path through `measure` with this planner, no verification.
fn twin_gait<P: pmb::core::model::FittedPath>(
    fam: &P,
    td: &TouchDown,
    model: &Model,
    planner: Planner,
    ws: &mut Workspace,
) -> f64 {
    let opts = GaitOptions {
        verify: false,
        planner,
        ..GaitOptions::default()
    };
    let s = pmb::gait::measure(fam, td, model, &opts, ws).unwrap();
    s.work_j + s.max_force_n
}

fn twin(args: &[String], td: &TouchDown, model: &Model, ws: &mut Workspace) -> f64 {
    let planner = match args.first().map(String::as_str) {
        Some("time") => Planner::Time,
        _ => Planner::Spectral,
    };
    let kind = args.get(1).map_or("compiled", String::as_str);
    let family = args.get(2).map_or("tuned-quartic", String::as_str);
    let n: usize = args.get(3).map_or(Ok(100), |a| a.parse()).unwrap();
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(format!("examples/families/{family}.family"));
    let rt = pmb::runtime::Family::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut acc = 0.0;
    for _ in 0..n {
        let td = black_box(td);
        acc += match (kind, family) {
            ("compiled", "tuned-quartic") => twin_gait(
                &TunedQuartic::fit(td, model, &[]).unwrap(),
                td,
                model,
                planner,
                ws,
            ),
            ("compiled", "free-sextic") => {
                let p = FreeSextic::default_params();
                twin_gait(
                    &FreeSextic::fit(td, model, p).unwrap(),
                    td,
                    model,
                    planner,
                    ws,
                )
            }
            ("compiled", "circle") => twin_gait(
                &Circle::fit(td, model, &[]).unwrap(),
                td,
                model,
                planner,
                ws,
            ),
            ("hand", "circle") => twin_gait(
                &HandCircle::fit(td, model, &[]).unwrap(),
                td,
                model,
                planner,
                ws,
            ),
            ("hand", "free-sextic") => {
                let p = FreeSextic::default_params();
                twin_gait(
                    &HandFreeSextic::fit(td, model, p).unwrap(),
                    td,
                    model,
                    planner,
                    ws,
                )
            }
            ("hand", "tuned-quartic") => twin_gait(
                &HandTunedQuartic::fit(td, model, &[]).unwrap(),
                td,
                model,
                planner,
                ws,
            ),
            ("runtime", _) => {
                let fitted = rt.fit(td, model, rt.param_defaults()).unwrap();
                twin_gait(&fitted, td, model, planner, ws)
            }
            _ => {
                eprintln!("unknown kind/family {kind} {family}");
                std::process::exit(2);
            }
        };
    }
    acc
}

fn eval_kind(kind: &str, family: &str, td: &TouchDown, m: &Model, n: usize) -> f64 {
    let pts = batch(td);
    let mut acc = 0.0;
    macro_rules! run {
        ($fam:ty, $params:expr) => {{
            let fam = <$fam>::fit(td, m, $params).unwrap();
            for _ in 0..n {
                acc += eval_batch(black_box(&fam), &pts, m);
            }
        }};
    }
    match (kind, family) {
        ("generated", "tuned-quartic") => run!(TunedQuartic, &[]),
        ("generated", "free-sextic") => run!(FreeSextic, &[SEXTIC_A]),
        ("generated", "circle") => run!(Circle, &[]),
        ("hand", "tuned-quartic") => run!(HandTunedQuartic, &[]),
        ("hand", "free-sextic") => run!(HandFreeSextic, &[SEXTIC_A]),
        ("hand", "circle") => run!(HandCircle, &[]),
        _ => {
            eprintln!("unknown kind/family {kind} {family}");
            std::process::exit(2);
        }
    }
    acc
}

/// The free sextic's design parameter (as in the benchmarks).
const SEXTIC_A: f64 = -10.0;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, d: &str| args.get(i).cloned().unwrap_or_else(|| d.to_string());
    let model = Model::PAPER;
    let theta0 = periodic_attack_angle(3.0, -0.5, &model, &StanceOptions::default()).unwrap();
    let td = TouchDown::new(theta0, 3.0, -0.5, &model).unwrap();
    let mut ws = Workspace::new();
    let what = arg(0, "gait");
    let acc = match what.as_str() {
        // eval KIND FAMILY N
        "eval" => {
            let n = arg(3, "100").parse().unwrap();
            eval_kind(
                &arg(1, "generated"),
                &arg(2, "tuned-quartic"),
                &td,
                &model,
                n,
            )
        }
        // gait KIND N
        "gait" => {
            let n: usize = arg(2, "100").parse().unwrap();
            let mut acc = 0.0;
            for _ in 0..n {
                acc += match arg(1, "generated").as_str() {
                    "generated" => gait::<TunedQuartic>(black_box(&td), &model, &mut ws),
                    "hand" => gait::<HandTunedQuartic>(black_box(&td), &model, &mut ws),
                    "spectral" => {
                        let fam = TunedQuartic::fit(&td, &model, &[]).unwrap();
                        let st = plan_spectral(
                            &fam,
                            black_box(&td),
                            &model,
                            &StanceOptions::default(),
                            &mut ws,
                        )
                        .unwrap();
                        st.metrics().work_j
                    }
                    "verified" => {
                        let opts = GaitOptions::default();
                        pmb_gait::<TunedQuartic>(&td, &model, &[], &opts, &mut ws)
                            .unwrap()
                            .work_j
                    }
                    k => {
                        eprintln!("unknown kind {k}");
                        std::process::exit(2);
                    }
                };
            }
            acc
        }
        "twin" => twin(&args[1..], &td, &model, &mut ws),
        "none" => 0.0,
        other => {
            eprintln!("unknown mode {other}");
            std::process::exit(2);
        }
    };
    println!("{args:?}: {acc}");
}
