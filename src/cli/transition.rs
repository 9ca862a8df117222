//! `pmb transition`: the fewest asymmetric (take-off quintic) steps from the periodic gait at
//! one touch-down speed to the one at another within a leg-force limit (docs/model.md
//! "Running many steps"). No transition up to `--max-steps` is exit 1 with kind
//! `no-transition`.

use super::output::Fix;
use clap::Args;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

use super::args::{ModelArgs, TolArgs, finite};
use super::error::{CliError, Failure, UsageError};
use super::gait::Theta0Source;
use super::output::{Format, add_takeoff_fields, gait_value, num, prepare_figures_folder};
use crate::studies::transition::{
    self as study, DEFAULT_FORCE_MARGIN, TransitionSpec, TransitionStudy,
};
use pmb_core::Model;
use pmb_core::gait::GaitOptions;
use pmb_core::numfmt::Num;
use pmb_core::transition::{MAX_TRANSITION_STEPS, TransitionAttempt, TransitionStep};

#[derive(Args, Debug)]
pub struct TransitionArgs {
    /// The start gait's horizontal touch-down velocity vx, m/s (a periodic gait).
    /// `--from-speed` is the same flag under its earlier name.
    #[arg(long = "from-vx", visible_alias = "from-speed", value_name = "VX", value_parser = finite, allow_hyphen_values = true)]
    pub from_speed: f64,
    /// The end gait's horizontal touch-down velocity vx, m/s (`--to-speed`: the same flag).
    #[arg(long = "to-vx", visible_alias = "to-speed", value_name = "VX", value_parser = finite, allow_hyphen_values = true)]
    pub to_speed: f64,
    /// Both periodic gaits' vertical touch-down velocity, m/s, negative = downward (default
    /// -0.5); their attack angles are SLIP's periodic ones, as `pmb gait` chooses them.
    #[arg(long, value_name = "VY", default_value_t = -0.5, hide_default_value = true, value_parser = finite, allow_hyphen_values = true)]
    pub vy: f64,
    /// The leg-force limit every step must keep, N (default: 1.1 times the larger of the
    /// two periodic gaits' largest forces).
    #[arg(long, value_name = "N", value_parser = finite, allow_hyphen_values = true)]
    pub max_force: Option<f64>,
    /// The most steps tried, 1..1000 (default 50).
    #[arg(long, value_name = "K", default_value_t = MAX_TRANSITION_STEPS, hide_default_value = true)]
    pub max_steps: usize,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub tol: TolArgs,
    /// Write forces.svg (each step's leg force in stance) and apex.svg (apex speed against
    /// step) into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub figures: super::args::FormatArgs,
    /// Print one JSON object instead of the readable table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub progress: super::progress::ProgressArgs,
}

/// The files `--out` writes (`NAME.png` for `NAME.svg` with `--format png`).
pub const FILES: [&str; 2] = ["forces.svg", "apex.svg"];

/// The cap on `--max-steps`.
pub const MAX_STEPS_CAP: usize = 1000;

/// How the intermediate take-off states are chosen, as the JSON says it.
pub const SCHEME: &str = "k take-off quintic stances; stance j (1..k) takes off at vx1 = the j-th target apex speed with the vy1 that puts the apex at the j-th target height, the targets (apex height, apex speed, next attack angle) stepping linearly in j/k from the start gait's to the end gait's; k is the smallest that keeps every stance feasible and within the force limit";

fn spec_of(a: &TransitionArgs) -> Result<TransitionSpec, UsageError> {
    for (flag, v) in [("--from-vx", a.from_speed), ("--to-vx", a.to_speed)] {
        if v <= 0.0 {
            return Err(UsageError(format!(
                "{flag} must be a positive number of m/s (forward running), got {}",
                Num(v)
            )));
        }
    }
    if a.vy >= 0.0 {
        return Err(UsageError(format!(
            "--vy must be < 0 m/s (a periodic gait lands moving down), got {}",
            Num(a.vy)
        )));
    }
    if let Some(n) = a.max_force
        && n <= 0.0
    {
        return Err(UsageError(format!(
            "--max-force must be a positive number of N, got {}",
            Num(n)
        )));
    }
    if !(1..=MAX_STEPS_CAP).contains(&a.max_steps) {
        return Err(UsageError(format!(
            "--max-steps must lie in 1..{MAX_STEPS_CAP}, got {}",
            a.max_steps
        )));
    }
    Ok(TransitionSpec {
        from_speed_mps: a.from_speed,
        to_speed_mps: a.to_speed,
        vy_mps: a.vy,
        max_force_n: a.max_force,
        max_steps: a.max_steps,
    })
}

fn step_value(s: &TransitionStep, model: &pmb_core::Model) -> Value {
    let mut v = gait_value(&s.stance.gait, Theta0Source::Given, model);
    add_takeoff_fields(&mut v, &s.stance.gait);
    if let Value::Object(o) = &mut v {
        o.insert("step".into(), json!(s.step));
        o.insert(
            "target".into(),
            json!({
                "apex_height_m": num(s.target.apex.height_m),
                "apex_vx_mps": num(s.target.apex.vx_mps),
                "next_theta0_deg": num(s.target.theta0.to_degrees()),
            }),
        );
        o.insert(
            "apex_after".into(),
            json!({"height_m": num(s.flight.apex.height_m), "vx_mps": num(s.flight.apex.vx_mps)}),
        );
        o.insert(
            "apex_error_m".into(),
            num(s.flight.apex.height_m - s.target.apex.height_m),
        );
        // The gait's own flight lands at its touch-down angle; the transition's at the next.
        o.insert("step_length_m".into(), num(s.step_length_m));
        o.insert("flight_time_s".into(), num(s.flight.time_s));
        o.insert("cot".into(), num(s.cot));
        o.insert("outer_iterations".into(), json!(s.stance.iterations));
    }
    v
}

fn attempt_failure(a: &TransitionAttempt) -> Value {
    match &a.failure {
        None => Value::Null,
        Some(f) => json!({
            "steps": a.steps_asked,
            "step": f.step,
            "kind": f.kind,
            "message": f.message,
            "max_force_n": f.max_force_n.map(num),
        }),
    }
}

/// The JSON of the CLI contract: `{"steps": [...], ...}`.
pub fn transition_value(
    study: &TransitionStudy,
    opts: &GaitOptions,
    model: &pmb_core::Model,
) -> Value {
    let t = &study.transition;
    let end = |td: &pmb_core::TouchDown, f: f64| {
        json!({
            "vx0_mps": num(td.vx0),
            "vy0_mps": num(td.vy0),
            "theta0_deg": num(td.theta0.to_degrees()),
            "theta0_source": "slip-periodic",
            "apex_height_m": num(pmb_core::steps::Apex::of_touchdown(td, model).height_m),
            "max_force_n": num(f),
        })
    };
    json!({
        "from": end(&study.from, study.periodic_max_force_n[0]),
        "to": end(&study.to, study.periodic_max_force_n[1]),
        "steps_needed": t.steps_needed,
        "max_force_n": num(study.max_force_n),
        "max_force_source": if study.default_limit {
            format!("default: {DEFAULT_FORCE_MARGIN} x the larger periodic gait's max force")
        } else {
            "given".to_string()
        },
        "scheme": SCHEME,
        "one_fewer": t.one_fewer.as_ref().map(attempt_failure),
        "steps": t.plan.steps.iter().map(|s| step_value(s, model)).collect::<Vec<_>>(),
        "rtol": num(opts.stance.rtol),
        "vy1_tolerance_mps": num(pmb_core::transition::VY1_TOL),
        "model": super::output::model_value(model),
    })
}

/// The readable form, with units.
pub fn transition_table(study: &TransitionStudy, opts: &GaitOptions) -> String {
    let t = &study.transition;
    let mut s = format!(
        "transition from the periodic gait at vx0 = {} m/s (theta0 = {} deg, max F {} N) to vx0 = {} m/s (theta0 = {} deg, max F {} N), vy0 = {} m/s\n",
        Num(study.from.vx0),
        Fix(study.from.theta0.to_degrees(), 4),
        Fix(study.periodic_max_force_n[0], 1),
        Num(study.to.vx0),
        Fix(study.to.theta0.to_degrees(), 4),
        Fix(study.periodic_max_force_n[1], 1),
        Num(study.from.vy0),
    );
    s.push_str(&format!(
        "  force limit {} N ({}); steps needed: {}\n",
        Fix(study.max_force_n, 1),
        if study.default_limit {
            format!("default: {DEFAULT_FORCE_MARGIN} x the larger periodic max force")
        } else {
            "given".into()
        },
        t.steps_needed,
    ));
    s.push_str("  step  theta0   vx0     vy0      theta1   vx1     vy1     max F    COT     apex h  apex vx  verif\n");
    s.push_str("        deg      m/s     m/s      deg      m/s     m/s     N               m       m/s      m\n");
    for st in &t.plan.steps {
        let g = &st.stance.gait;
        s.push_str(&format!(
            "  {:>4}  {:>7}  {:>6}  {:>7}  {:>7}  {:>6}  {:>6}  {:>7}  {:>6}  {:>6}  {:>7}  {}\n",
            st.step,
            Fix(g.touchdown.theta0.to_degrees(), 4),
            Fix(g.touchdown.vx0, 4),
            Fix(g.touchdown.vy0, 4),
            Fix(st.stance.theta1_rad.to_degrees(), 4),
            Fix(g.takeoff.vx, 4),
            Fix(g.takeoff.vy, 4),
            Fix(g.max_force_n, 1),
            Fix(st.cot, 4),
            Fix(st.flight.apex.height_m, 4),
            Fix(st.flight.apex.vx_mps, 4),
            g.verification_error_m
                .map_or("-".to_string(), |e| format!("{e:.1e}")),
        ));
    }
    if let Some(f) = t
        .one_fewer
        .as_ref()
        .and_then(|a| a.failure.as_ref().map(|f| (a, f)))
    {
        s.push_str(&format!(
            "  with {} steps: step {} fails ({}): {}\n",
            f.0.steps_asked, f.1.step, f.1.kind, f.1.message
        ));
    }
    s.push_str(&format!(
        "  rtol = atol = {:e}; take-off vy1 solved to {:e} m/s\n",
        opts.stance.rtol,
        pmb_core::transition::VY1_TOL
    ));
    s
}

fn prepare_out(dir: &Path, format: Format) -> Result<(), UsageError> {
    prepare_figures_folder(dir, &FILES, FILES[0], format)
}

/// The arguments checked (and `--out` prepared), then the transition: the study, the options
/// it was planned with (with the figures' series when `--out` is given) and the model; what
/// `--json` prints is [`transition_value`] of them.
pub fn plan(a: &TransitionArgs) -> Result<(TransitionStudy, GaitOptions, Model), CliError> {
    let spec = spec_of(a)?;
    let model = a.model.model()?;
    let rtol = a.tol.rtol()?;
    let planner = a.tol.planner_for(&crate::catalog::takeoff_quintic())?;
    if let Some(dir) = &a.out {
        prepare_out(dir, a.figures.checked()?)?;
    }
    let mut opts = GaitOptions {
        planner,
        ..GaitOptions::new(rtol)
    };
    if a.out.is_some() {
        opts = study::figure_options(&opts);
    }
    // A line per number of steps tried (the search doubles, then bisects): a spinner on a
    // terminal, lines every few seconds off one.
    let bar = super::progress::Progress::spinner(
        a.progress.progress,
        format!(
            "transition {} -> {} m/s",
            Fix(spec.from_speed_mps, 3),
            Fix(spec.to_speed_mps, 3)
        ),
        "attempts",
    );
    let result = study::transition_with(&spec, &model, &opts, &mut |k, feasible| {
        bar.message(format!(
            "{k} step(s) {}",
            if feasible { "feasible" } else { "infeasible" }
        ));
    });
    bar.finish();
    let result = result.map_err(|e| Failure {
        kind: e.kind().to_string(),
        message: e.to_string(),
        t_s: None,
    })?;
    Ok((result, opts, model))
}

pub fn run(a: TransitionArgs) -> Result<(), CliError> {
    let (result, opts, model) = plan(&a)?;
    if let Some(dir) = &a.out {
        let format = a.figures.format;
        // An earlier run's figures in the other format would pass for this run's.
        super::output::remove_other_formats(dir, &FILES, format)?;
        for (name, svg) in [
            (FILES[0], study::forces_svg(&result)),
            (FILES[1], study::apex_svg(&result)),
        ] {
            let svg = svg.map_err(|e| Failure {
                kind: "plot-failed".into(),
                message: format!("{name}: {e:?}"),
                t_s: None,
            })?;
            super::output::write_figure_file(dir, name, &svg, format)?;
        }
    }
    if a.json {
        super::io::out_line(&transition_value(&result, &opts, &model).to_string())?;
    } else {
        super::io::out(&transition_table(&result, &opts))?;
    }
    Ok(())
}
