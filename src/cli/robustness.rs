//! `pmb robustness`: the largest unseen step up and step down, and the largest stair rise,
//! each policy survives (`crate::studies::robustness`; docs/model.md "Terrain: how large an
//! unseen step a policy survives").

use clap::Args;
use serde_json::{Value, json};
use std::path::PathBuf;

use super::args::{ModelArgs, TolArgs, TouchDownArgs, finite};
use super::error::{CliError, Failure, UsageError};
use super::gait::{parse_family, setup};
use super::output::{Fix, num, prepare_figures_folder};
use super::steps::{family_for, parse_policy, steps_failure};
use crate::catalog::Catalog;
use crate::studies::family::FamilyRef;
use crate::studies::robustness::{
    DISTURBANCE_STEP, HEIGHT_TOL_M, Margin, PolicyRobustness, RobustnessSpec, SEARCH_M,
    STAIR_RUN_M, SpeedRow, robustness, robustness_svg,
};
use pmb_core::numfmt::Num;
use pmb_core::steps::Policy;

#[derive(Args, Debug)]
pub struct RobustnessArgs {
    /// The policy (default: all four, symmetric with --family, deadbeat, deadbeat-seen and the
    /// passive SLIP).
    #[arg(long, value_name = "POLICY", value_parser = parse_policy)]
    pub policy: Option<Policy>,
    #[command(flatten)]
    pub family: super::family_file::PolicyFamilyArgs,
    /// Stances every run must complete, counted from step 1 (the ground changes at step 2),
    /// 2..1000 (default 10).
    #[arg(
        long,
        value_name = "N",
        default_value_t = 10,
        hide_default_value = true
    )]
    pub steps: usize,
    /// The leg-force limit every stance must keep, N (default: none).
    #[arg(long, value_name = "N", value_parser = finite, allow_hyphen_values = true)]
    pub max_force: Option<f64>,
    /// The tread depth of the stairs whose largest rise is measured, m (default 0.3).
    #[arg(long, value_name = "M", value_parser = finite, allow_hyphen_values = true)]
    pub stair_run: Option<f64>,
    /// Measure at every touch-down vx of the grid A:B:STEP, m/s (at --vy, default -0.5 m/s,
    /// and the SLIP periodic attack angle of each, or --theta0-deg): a table over speeds.
    #[arg(
        long,
        value_name = "A:B:STEP",
        allow_hyphen_values = true,
        conflicts_with_all = ["speed", "beta0_deg", "vx"]
    )]
    pub speeds: Option<String>,
    /// With --speeds: write robustness.svg (the three heights against vx) into DIR.
    #[arg(long, value_name = "DIR", requires = "speeds")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub figures: super::args::FormatArgs,
    #[command(flatten)]
    pub touchdown: TouchDownArgs,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub tol: TolArgs,
    /// Print one JSON object instead of the readable table.
    #[arg(long)]
    pub json: bool,
}

/// The files `--out` writes (`robustness.png` with `--format png`).
pub const FILES: [&str; 1] = ["robustness.svg"];

/// One policy's margins at the touch-down `td`: the touch-down speed and the margins.
fn measure(
    a: &RobustnessArgs,
    td: &TouchDownArgs,
    policy: Policy,
    family: &FamilyRef,
    spec: &RobustnessSpec,
) -> Result<(f64, PolicyRobustness), CliError> {
    let tol = if !family.kind().has_path() {
        TolArgs {
            method: None,
            ..a.tol.clone()
        }
    } else {
        a.tol.clone()
    };
    let s = setup(family.clone(), td, &a.model, &tol, &[])?;
    let mut opts = s.options;
    opts.verify = false;
    let r = robustness(
        family,
        policy,
        &s.touchdown,
        &s.model,
        &s.params,
        &opts,
        spec,
    )
    .map_err(steps_failure)?;
    Ok((s.touchdown.speed(), r))
}

fn policy_value(r: &PolicyRobustness) -> Value {
    json!({
        "policy": r.policy.as_str(),
        "family": r.family,
        "max_step_up_m": num(r.step_up.max_m),
        "max_step_down_m": num(r.step_down.max_m),
        "max_stair_rise_m": num(r.stairs.max_m),
        "step_up": margin_value(&r.step_up),
        "step_down": margin_value(&r.step_down),
        "stairs": margin_value(&r.stairs),
        "fails_beyond": {
            "step_up": margin_value(&r.step_up)["fails_beyond"],
            "step_down": margin_value(&r.step_down)["fails_beyond"],
            "stairs": margin_value(&r.stairs)["fails_beyond"],
        },
    })
}

/// A height as the table over speeds writes it: `>=` where the search range's end survived.
fn cell(m: &Margin) -> String {
    let v = format!("{}", Fix(m.max_m, 3));
    if m.beyond.is_none() {
        format!(">={v}")
    } else {
        v
    }
}

fn margin_value(m: &Margin) -> Value {
    json!({
        "max_m": num(m.max_m),
        "at_search_end": m.beyond.is_none(),
        "fails_beyond": m.beyond.as_ref().map(|b| json!({
            "height_m": num(b.height_m),
            "step": b.step,
            "kind": b.kind,
            "message": b.message,
        })),
        "runs": m.runs,
    })
}

fn margin_text(m: &Margin) -> String {
    match &m.beyond {
        None => format!("at least {} m (the search range's end)", Fix(m.max_m, 3)),
        Some(b) => format!(
            "{} m (at {} m{}: {})",
            Fix(m.max_m, 3),
            Fix(b.height_m, 3),
            b.step.map_or(String::new(), |k| format!(" step {k}")),
            b.kind
        ),
    }
}

pub fn run(a: RobustnessArgs, catalog: &Catalog) -> Result<(), CliError> {
    let (value, table) = outputs(&a, catalog)?;
    if a.json {
        super::io::out_line(&value.to_string())
    } else {
        super::io::out(&table)
    }
}

/// The command's JSON value and its readable table (and, with `--speeds --out`, its figure),
/// shared with the embedded API.
pub fn outputs(a: &RobustnessArgs, catalog: &Catalog) -> Result<(Value, String), CliError> {
    if !(2..=1000).contains(&a.steps) {
        return Err(UsageError(format!(
            "--steps must be a whole number in 2..1000 (the ground changes at step {DISTURBANCE_STEP}), got {}",
            a.steps
        ))
        .into());
    }
    if let Some(f) = a.max_force
        && f <= 0.0
    {
        return Err(UsageError(format!(
            "--max-force must be a positive number of N, got {}",
            Num(f)
        ))
        .into());
    }
    let stair_run_m = a.stair_run.unwrap_or(STAIR_RUN_M);
    if stair_run_m < pmb_core::terrain::MIN_RUN_M {
        return Err(UsageError(format!(
            "--stair-run must be a number of m, at least {} m, got {}",
            pmb_core::terrain::MIN_RUN_M,
            Num(stair_run_m)
        ))
        .into());
    }
    let policies = match a.policy {
        Some(p) => vec![p],
        None => Policy::ALL.to_vec(),
    };
    let spec = RobustnessSpec {
        steps: a.steps,
        max_force_n: a.max_force,
        stair_run_m,
    };
    let named = a.family.resolve(catalog)?;
    let mut families = Vec::new();
    for p in policies {
        let family = match (p, &named) {
            (Policy::Symmetric, None) => Some(parse_family("tuned-quartic", catalog)?),
            (_, given) => given.clone(),
        };
        families.push((p, family_for(p, true, family, catalog)?));
    }
    if let Some(grid) = &a.speeds {
        return over_speeds(a, grid, &families, &spec);
    }
    let mut results: Vec<PolicyRobustness> = Vec::new();
    let mut speed = f64::NAN;
    for (p, family) in &families {
        let (v, r) = measure(a, &a.touchdown, *p, family, &spec)?;
        speed = v;
        results.push(r);
    }
    let value = json!({
            "policies": results.iter().map(policy_value).collect::<Vec<_>>(),
            "steps": a.steps,
            "disturbance_step": DISTURBANCE_STEP,
            "speed_mps": num(speed),
            "max_force_n": a.max_force.map_or(Value::Null, num),
            "height_tol_m": HEIGHT_TOL_M,
            "search_m": SEARCH_M,
            "stair_run_m": num(stair_run_m),
    });
    let mut out = format!(
        "robustness: the largest unseen step in the ground at step {DISTURBANCE_STEP} that {} stances survive{} (touch-down speed {} m/s; bisection to {} mm over 0 to {} m)\n",
        a.steps,
        a.max_force
            .map_or(String::new(), |f| format!(" within {} N", Num(f))),
        Fix(speed, 4),
        HEIGHT_TOL_M * 1e3,
        Num(SEARCH_M)
    );
    for r in &results {
        out.push_str(&format!(
            "  {:<10} ({})\n    step up    {}\n    step down  {}\n    stairs up  rise {}\n",
            r.policy.as_str(),
            r.family,
            margin_text(&r.step_up),
            margin_text(&r.step_down),
            margin_text(&r.stairs)
        ));
    }
    out.push_str(&format!(
        "  (stairs up: from step 1's foot, the first riser {} m ahead of it, a riser every {} m, without end)\n",
        Num(stair_run_m),
        Num(stair_run_m)
    ));
    Ok((value, out))
}

/// `--speeds`: every policy at every touch-down vx of the grid; a policy that cannot be
/// measured at a speed (no periodic gait there, level ground not survived) is a row saying
/// why, not a failure of the command.
fn over_speeds(
    a: &RobustnessArgs,
    grid: &str,
    families: &[(Policy, FamilyRef)],
    spec: &RobustnessSpec,
) -> Result<(Value, String), CliError> {
    let grid =
        crate::studies::range::parse_grid(grid).map_err(|e| UsageError(format!("--speeds {e}")))?;
    let vxs = grid.values();
    if let Some(v) = vxs.iter().find(|v| **v <= 0.0) {
        return Err(UsageError(format!(
            "--speeds: every touch-down vx must be a positive number of m/s, got {}",
            Num(*v)
        ))
        .into());
    }
    // Arguments that are wrong at every speed are usage errors before any is measured.
    a.model.model()?;
    a.tol.rtol()?;
    a.touchdown.theta0()?;
    let vy = TouchDownArgs {
        vx: Some(vxs[0]),
        ..a.touchdown.clone()
    }
    .velocity()?
    .1;
    let format = match a.out {
        Some(_) => a.figures.checked()?,
        None => a.figures.format,
    };
    if let Some(dir) = &a.out {
        prepare_figures_folder(dir, &FILES, FILES[0], format)?;
    }
    let mut rows = Vec::new();
    for &vx in &vxs {
        let td = TouchDownArgs {
            vx: Some(vx),
            ..a.touchdown.clone()
        };
        let mut results = Vec::new();
        for (p, family) in families {
            results.push(match measure(a, &td, *p, family, spec) {
                Ok((_, r)) => Ok(r),
                Err(CliError::Failure(f)) => {
                    Err((*p, family.as_str().to_string(), f.kind, f.message))
                }
                Err(CliError::Usage(u)) => Err((
                    *p,
                    family.as_str().to_string(),
                    "not-measured".to_string(),
                    u.0,
                )),
                Err(other) => return Err(other),
            });
        }
        rows.push(SpeedRow {
            vx_mps: vx,
            speed_mps: vx.hypot(vy),
            results,
        });
    }
    if let Some(dir) = &a.out {
        let svg = robustness_svg(&rows, spec).map_err(|e| Failure {
            kind: "plot-failed".into(),
            message: format!("robustness.svg: {e:?}"),
            t_s: None,
        })?;
        // An earlier run's figure in the other format would pass for this run's.
        super::output::remove_other_formats(dir, &FILES, format)?;
        super::output::write_figure_file(dir, FILES[0], &svg, format)?;
    }
    let value = json!({
            "speeds": rows.iter().map(|row| json!({
                "vx_mps": num(row.vx_mps),
                "speed_mps": num(row.speed_mps),
                "policies": row.results.iter().map(|r| match r {
                    Ok(r) => policy_value(r),
                    Err((p, family, kind, message)) => json!({
                        "policy": p.as_str(),
                        "family": family,
                        "error": {"kind": kind, "message": message},
                    }),
                }).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "vy_mps": num(vy),
            "steps": a.steps,
            "disturbance_step": DISTURBANCE_STEP,
            "max_force_n": a.max_force.map_or(Value::Null, num),
            "height_tol_m": HEIGHT_TOL_M,
            "search_m": SEARCH_M,
            "stair_run_m": num(spec.stair_run_m),
    });
    let mut out = format!(
        "robustness over touch-down vx (vy = {} m/s): the largest unseen step at step {DISTURBANCE_STEP} up and down, and the largest rise of stairs up every {} m, that {} stances survive{} (bisection to {} mm over 0 to {} m; >=: the range's end survived)\n",
        Num(vy),
        Num(spec.stair_run_m),
        a.steps,
        a.max_force
            .map_or(String::new(), |f| format!(" within {} N", Num(f))),
        HEIGHT_TOL_M * 1e3,
        Num(SEARCH_M)
    );
    out.push_str("  vx0     policy         step up  step down  stair rise\n");
    out.push_str("  m/s                    m        m          m\n");
    for row in &rows {
        for r in &row.results {
            match r {
                Ok(r) => out.push_str(&format!(
                    "  {:<6}  {:<13}  {:<7}  {:<9}  {}\n",
                    Num(row.vx_mps).to_string(),
                    r.policy.as_str(),
                    cell(&r.step_up),
                    cell(&r.step_down),
                    cell(&r.stairs)
                )),
                Err((p, _, kind, _)) => out.push_str(&format!(
                    "  {:<6}  {:<13}  not measured: {kind}\n",
                    Num(row.vx_mps).to_string(),
                    p.as_str()
                )),
            }
        }
    }
    Ok((value, out))
}
