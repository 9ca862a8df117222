//! `pmb scan`: one design parameter over a grid, and where the leg-force profile turns from
//! single- to double-hump (located by root finding, not read off the grid).

use super::output::Fix;
use clap::Args;
use serde_json::{Value, json};

use super::args::{ModelArgs, TolArgs, TouchDownArgs};
use super::error::{CliError, UsageError};
use super::gait::setup;
use super::io::Output;
use super::output::num;
use crate::catalog::Catalog;
use crate::studies::range::{Grid, parse_grid};
use crate::studies::scan::{HumpThreshold, ScanError, ScanResult, THRESHOLD_METHOD, scan_param};
use pmb_core::stance::Workspace;

#[derive(Args, Debug)]
pub struct ScanArgs {
    #[command(flatten)]
    pub family: super::family_file::FamilyArgs,
    #[command(flatten)]
    pub touchdown: TouchDownArgs,
    /// The parameter to scan and its values, NAME=LO:HI:STEP (both ends included), as the
    /// other commands' `--param NAME=...`; or its name alone with --range.
    #[arg(long, value_name = "NAME=LO:HI:STEP", allow_hyphen_values = true)]
    pub param: String,
    /// The values of a --param given by name alone, LO:HI:STEP (both ends included).
    #[arg(long, value_name = "LO:HI:STEP", allow_hyphen_values = true)]
    pub range: Option<String>,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub tol: TolArgs,
    /// Replay every gait through the forward dynamics (off by default).
    #[arg(long)]
    pub verify: bool,
    /// Print one JSON object instead of the readable table.
    #[arg(long)]
    pub json: bool,
}

fn threshold_value(name: &str, t: &HumpThreshold) -> Value {
    let mut v = json!({
        "value": num(t.value),
        "bracket": [num(t.bracket.0), num(t.bracket.1)],
        "method": THRESHOLD_METHOD,
        "double_hump_side": if t.double_below { "below" } else { "above" },
        "evaluations": t.evaluations,
    });
    v[name] = num(t.value);
    v
}

fn scan_json(r: &ScanResult, theta0_deg: f64, source: &str) -> Value {
    let name = r.param_name;
    let rows: Vec<Value> = r
        .rows
        .iter()
        .map(|row| match &row.outcome {
            Ok(m) => json!({
                "value": num(row.value),
                "feasible": true,
                "max_force_n": num(m.max_force_n),
                "mid_force_n": num(m.mid_force_n),
                "humps": m.humps,
                "profile": m.profile.as_str(),
                "cot": num(m.cot),
                "stance_time_s": num(m.stance_time_s),
                "mid_force_accel_n_per_s2": row.mid_force_accel.map_or(Value::Null, num),
            }),
            Err(f) => json!({
                "value": num(row.value),
                "feasible": false,
                "reason": f.kind,
                "t_s": f.t_s.map_or(Value::Null, num),
            }),
        })
        .collect();
    json!({
        "family": r.family.as_str(),
        "param": name,
        "range": {"start": num(r.grid.start), "stop": num(r.grid.stop), "step": num(r.grid.step), "n": r.rows.len(), "rule": crate::studies::range::GRID_RULE},
        "theta0_deg": num(theta0_deg),
        "theta0_source": source,
        "rows": rows,
        "threshold": r.threshold().map_or(Value::Null, |t| threshold_value(name, t)),
        "threshold_reason": r.no_transition_reason.as_deref().map_or(Value::Null, |s| json!(s)),
        "transitions": r.transitions.iter().map(|t| threshold_value(name, t)).collect::<Vec<_>>(),
    })
}

fn scan_table(r: &ScanResult, header: &str) -> String {
    let name = r.param_name;
    let mut s = format!("{header}\n\n");
    s.push_str(&format!(
        "{name:>12} {:>12} {:>12} {:>6}  {:<12} {:>9}\n",
        "max force N", "mid force N", "humps", "profile", "COT"
    ));
    for row in &r.rows {
        match &row.outcome {
            Ok(m) => s.push_str(&format!(
                "{:>12} {:>12} {:>12} {:>6}  {:<12} {:>9}\n",
                Fix(row.value, 4),
                Fix(m.max_force_n, 3),
                Fix(m.mid_force_n, 3),
                m.humps,
                m.profile.as_str(),
                Fix(m.cot, 5),
            )),
            Err(f) => s.push_str(&format!(
                "{:>12}   infeasible: {}\n",
                Fix(row.value, 4),
                f.kind,
            )),
        }
    }
    s.push('\n');
    match r.threshold() {
        Some(t) => s.push_str(&format!(
            "threshold: {name} = {:.9} (double-hump {} it, single-hump {}), between grid points {} and {}; {}\n",
            t.value,
            if t.double_below { "below" } else { "above" },
            if t.double_below { "above" } else { "below" },
            t.bracket.0,
            t.bracket.1,
            THRESHOLD_METHOD
        )),
        None => s.push_str(&format!(
            "threshold: none in this range ({})\n",
            r.no_transition_reason.as_deref().unwrap_or("no transition")
        )),
    }
    for t in r.transitions.iter().skip(1) {
        s.push_str(&format!("  another transition: {name} = {:.9}\n", t.value));
    }
    s
}

pub fn run(a: ScanArgs, catalog: &Catalog) -> Result<(), CliError> {
    output(&a, catalog)?.print()
}

/// The scanned parameter's name and grid: `--param NAME=LO:HI:STEP`, or `--param NAME` with
/// `--range LO:HI:STEP` (the earlier form), never both ranges.
fn scanned(a: &ScanArgs) -> Result<(&str, Grid), UsageError> {
    let (name, range, flag) = match (a.param.split_once('='), &a.range) {
        (Some(_), Some(_)) => {
            return Err(UsageError(format!(
                "--param {}: give the values once, in --param NAME=LO:HI:STEP or in --range",
                a.param
            )));
        }
        (Some((name, range)), None) => (name.trim(), range, "--param"),
        (None, Some(range)) => (a.param.trim(), range.as_str(), "--range"),
        (None, None) => {
            return Err(UsageError(format!(
                "--param {}: give its values, --param {}=LO:HI:STEP",
                a.param, a.param
            )));
        }
    };
    let grid = parse_grid(range).map_err(|e| UsageError(format!("{flag} {e}")))?;
    Ok((name, grid))
}

/// The command's output, printed by [`run`] and returned by [`super::embed::scan`].
pub fn output(a: &ScanArgs, catalog: &Catalog) -> Result<Output, CliError> {
    let family = a.family.resolve(catalog)?;
    let (param, grid) = scanned(a)?;
    super::gait::refuse_gait_only(&family, "scan")?;
    let (names, _) = family.params();
    if !names.contains(&param) {
        return Err(UsageError(if names.is_empty() {
            format!(
                "--param {}: family {} has no free parameters",
                param,
                family.as_str()
            )
        } else {
            format!(
                "--param {}: family {} has no parameter `{}` (it has: {})",
                param,
                family.as_str(),
                param,
                names.join(", ")
            )
        })
        .into());
    }
    let mut s = setup(family.clone(), &a.touchdown, &a.model, &a.tol, &[])?;
    s.options.verify = a.verify;
    let mut ws = Workspace::new();
    let r = scan_param(
        &family,
        &s.touchdown,
        &s.model,
        &s.options,
        &s.params,
        param,
        &grid,
        &mut ws,
    )
    .map_err(|e| match e {
        ScanError::Root(m) => CliError::Failure(super::error::Failure {
            kind: "optimize-failed".into(),
            message: m,
            t_s: None,
        }),
        other => CliError::Usage(UsageError(other.to_string())),
    })?;
    let theta0_deg = s.touchdown.theta0.to_degrees();
    if a.json {
        Ok(Output::Json(scan_json(
            &r,
            theta0_deg,
            s.theta0_source.as_str(),
        )))
    } else {
        let td = &s.touchdown;
        let header = format!(
            "scan {} over {} = {} ({} points): theta0 {:.4} deg ({}), vx0 {} m/s, vy0 {} m/s, rtol {:e}",
            family.as_str(),
            a.param,
            grid,
            r.rows.len(),
            theta0_deg,
            s.theta0_source.as_str(),
            td.vx0,
            td.vy0,
            s.options.stance.rtol
        );
        Ok(Output::Text(scan_table(&r, &header)))
    }
}
