//! `pmb robustness`: the largest unseen step up and step down, and the largest stair rise,
//! each policy survives (`crate::studies::robustness`; docs/model.md "Terrain: how large an
//! unseen step a policy survives").

use clap::Args;
use serde_json::{Value, json};

use super::args::{ModelArgs, TolArgs, TouchDownArgs, finite};
use super::gait::setup;
use super::output::{Fix, num};
use super::steps::{family_for, parse_policy, steps_failure};
use super::{CliError, UsageError};
use crate::catalog::Catalog;
use crate::studies::robustness::{
    DISTURBANCE_STEP, HEIGHT_TOL_M, Margin, PolicyRobustness, RobustnessSpec, SEARCH_M,
    STAIR_RUN_M, robustness,
};
use pmb_core::numfmt::Num;
use pmb_core::steps::Policy;

#[derive(Args, Debug)]
pub struct RobustnessArgs {
    /// The policy (default: all four, symmetric with --family, deadbeat, deadbeat-seen and the
    /// passive SLIP).
    #[arg(long, value_name = "POLICY", value_parser = parse_policy)]
    pub policy: Option<Policy>,
    /// The path family the symmetric policy re-plans (default tuned-quartic).
    #[arg(long, value_name = "NAME")]
    pub family: Option<String>,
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
    let mut results: Vec<PolicyRobustness> = Vec::new();
    let mut speed = f64::NAN;
    for p in policies {
        let name = match (p, a.family.as_deref()) {
            (Policy::Symmetric, None) => Some("tuned-quartic"),
            (_, given) => given,
        };
        let family = family_for(p, true, name, catalog)?;
        let tol = if family.is_slip() {
            TolArgs {
                method: None,
                ..a.tol.clone()
            }
        } else {
            a.tol.clone()
        };
        let s = setup(family.clone(), &a.touchdown, &a.model, &tol, &[])?;
        speed = s.touchdown.speed();
        let mut opts = s.options;
        opts.verify = false;
        let r = robustness(&family, p, &s.touchdown, &s.model, &s.params, &opts, &spec)
            .map_err(steps_failure)?;
        results.push(r);
    }
    if a.json {
        let v = json!({
            "policies": results.iter().map(|r| json!({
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
            })).collect::<Vec<_>>(),
            "steps": a.steps,
            "disturbance_step": DISTURBANCE_STEP,
            "speed_mps": num(speed),
            "max_force_n": a.max_force.map_or(Value::Null, num),
            "height_tol_m": HEIGHT_TOL_M,
            "search_m": SEARCH_M,
            "stair_run_m": num(stair_run_m),
        });
        return super::io::out_line(&v.to_string());
    }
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
    super::io::out(&out)
}
