//! `pmb optimize`: the design parameters of a family that minimise its maximum leg force or
//! its cost of transport at one touch-down.

use super::output::Fix;
use clap::Args;
use serde_json::{Value, json};

use super::args::{ModelArgs, TolArgs, TouchDownArgs, step_frequency};
use super::gait::setup;
use super::io::Output;
use super::output::{gait_table, gait_value};
use super::{CliError, Failure, UsageError};
use crate::catalog::Catalog;
use crate::studies::optimize::{FreeParam, Objective, OptimizeSettings, OptimizeStudyError};
use crate::studies::range::parse_bracket;
use pmb_core::stance::Workspace;

#[derive(Args, Debug)]
pub struct OptimizeArgs {
    /// Family with free design parameters (free-sextic among the built-in ones).
    #[arg(long, value_name = "NAME", required_unless_present = "family_file")]
    pub family: Option<String>,
    /// A family declared in FILE (the text of a `family!` declaration) instead of --family.
    #[arg(long, value_name = "FILE", conflicts_with = "family")]
    pub family_file: Option<std::path::PathBuf>,
    #[command(flatten)]
    pub touchdown: TouchDownArgs,
    /// A parameter to optimise over a bracket, NAME=LO:HI, or one held fixed, NAME=VALUE
    /// (repeatable; at least one bracket).
    #[arg(long = "param", value_name = "NAME=LO:HI", allow_hyphen_values = true)]
    pub params: Vec<String>,
    /// What to minimise: max-force or cot.
    #[arg(long, value_name = "max-force|cot")]
    pub minimize: String,
    /// Grid points per parameter scanned before the local refinement (default 41 for one
    /// parameter, 9 per axis for several).
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = grid_points)]
    pub grid: Option<usize>,
    /// Treat a gait whose step frequency 1 / (stance time + flight time) exceeds HZ as
    /// infeasible for the objective.
    #[arg(long, value_name = "HZ", value_parser = step_frequency, allow_hyphen_values = true)]
    pub max_step_frequency: Option<f64>,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub tol: TolArgs,
    /// Print one JSON object instead of the readable summary.
    #[arg(long)]
    pub json: bool,
}

/// The most `--grid` points per parameter (a one-parameter scan costs one gait per point).
pub const MAX_GRID: usize = 10_000;

/// A whole number of grid points, from 2 to [`MAX_GRID`].
fn grid_points(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if (2..=MAX_GRID).contains(&n) => Ok(n),
        _ => Err(format!(
            "`{s}`: expected a whole number of grid points from 2 to {MAX_GRID}"
        )),
    }
}

impl From<OptimizeStudyError> for CliError {
    fn from(e: OptimizeStudyError) -> Self {
        match e {
            OptimizeStudyError::Setup(m) => CliError::Usage(UsageError(m)),
            OptimizeStudyError::Gait(g) => g.into(),
            other => CliError::Failure(Failure {
                kind: other.kind().to_string(),
                message: other.to_string(),
                t_s: None,
            }),
        }
    }
}

pub fn run(a: OptimizeArgs, catalog: &Catalog) -> Result<(), CliError> {
    output(&a, catalog)?.print()
}

/// The command's output, printed by [`run`] and returned by [`super::embed::optimize`].
pub fn output(a: &OptimizeArgs, catalog: &Catalog) -> Result<Output, CliError> {
    let family =
        super::family_file::resolve(a.family.as_deref(), a.family_file.as_deref(), catalog)?;
    let objective = Objective::parse(&a.minimize).ok_or_else(|| {
        UsageError(format!(
            "--minimize: `{}` is not an objective (use max-force or cot)",
            a.minimize
        ))
    })?;
    super::gait::refuse_gait_only(&family, "optimize")?;
    let (names, _) = family.params();
    let mut fixed = Vec::new();
    let mut free = Vec::new();
    let mut seen: Vec<&str> = Vec::new();
    for item in &a.params {
        let Some((name, value)) = item.split_once('=') else {
            return Err(UsageError(format!(
                "--param takes NAME=LO:HI (or NAME=VALUE to hold it fixed), got `{item}`"
            ))
            .into());
        };
        let name = name.trim();
        if seen.contains(&name) {
            return Err(UsageError(format!("--param {name}: given twice")).into());
        }
        seen.push(name);
        if !value.contains(':') {
            fixed.push(item.clone());
            continue;
        }
        let Some(index) = names.iter().position(|n| *n == name) else {
            return Err(UsageError(if names.is_empty() {
                format!(
                    "--param {name}: family {} has no free parameters to optimise",
                    family.as_str()
                )
            } else {
                format!(
                    "--param {name}: family {} has no parameter `{name}` (it has: {})",
                    family.as_str(),
                    names.join(", ")
                )
            })
            .into());
        };
        let bracket =
            parse_bracket(value).map_err(|e| UsageError(format!("--param {name} {e}")))?;
        free.push(FreeParam { index, bracket });
    }
    if free.is_empty() {
        return Err(UsageError(if names.is_empty() {
            format!(
                "--param: family {} has no free parameters to optimise",
                family.as_str()
            )
        } else {
            format!(
                "--param: give at least one NAME=LO:HI to optimise (family {} has: {})",
                family.as_str(),
                names.join(", ")
            )
        })
        .into());
    }
    let s = setup(family.clone(), &a.touchdown, &a.model, &a.tol, &fixed)?;
    let mut settings = OptimizeSettings::for_params(free.len());
    if let Some(g) = a.grid {
        if !(2..=MAX_GRID).contains(&g) {
            return Err(UsageError(format!(
                "--grid must lie in [2, {MAX_GRID}] points per parameter, got {g}"
            ))
            .into());
        }
        settings.grid = g;
    }
    settings.max_step_frequency_hz = a.max_step_frequency;
    let mut ws = Workspace::new();
    let opt = family.optimize(
        &s.touchdown,
        &s.model,
        &s.options,
        &s.params,
        &free,
        objective,
        &settings,
        &mut ws,
    )?;
    let g = &opt.gait;
    let brackets: serde_json::Map<String, Value> = free
        .iter()
        .map(|p| {
            (
                names[p.index].to_string(),
                json!([p.bracket.lo, p.bracket.hi]),
            )
        })
        .collect();
    let at_bound: serde_json::Map<String, Value> = free
        .iter()
        .zip(&opt.at_bound)
        .map(|(p, b)| (names[p.index].to_string(), json!(b)))
        .collect();
    let step_frequency_hz = 1.0 / (g.stance_time_s + g.flight_time_s);
    // The constraint is active when the optimum's frequency is within 0.5% of the limit.
    let at_limit = a
        .max_step_frequency
        .map(|hz| step_frequency_hz >= 0.995 * hz);
    if a.json {
        let mut v = json!({
            "family": family.as_str(),
            "objective": objective.as_str(),
            "max_force_n": super::output::num(g.max_force_n),
            "cot": super::output::num(g.cot),
            "bracket": brackets,
            "at_bound": at_bound,
            "method": opt.method,
            "xtol": settings.xtol,
            "grid": settings.grid,
            "evaluations": opt.evaluations,
            "infeasible_grid_points": opt.infeasible_grid_points,
            "step_frequency_hz": super::output::num(step_frequency_hz),
            "max_step_frequency_hz": a.max_step_frequency.map_or(Value::Null, super::output::num),
            "at_step_frequency_limit": at_limit,
            "gait": gait_value(g, s.theta0_source, &s.model),
        });
        if let [p] = free.as_slice() {
            v["param"] = json!(names[p.index]);
            v["value"] = super::output::num(opt.params[p.index]);
        } else {
            let params: serde_json::Map<String, Value> = free
                .iter()
                .map(|p| {
                    (
                        names[p.index].to_string(),
                        super::output::num(opt.params[p.index]),
                    )
                })
                .collect();
            v["params"] = Value::Object(params);
        }
        return Ok(Output::Json(v));
    }
    let mut out = format!(
        "optimize {}: minimise {} ({}, xtol {:e}, {} grid points per parameter, {} gaits)\n",
        family.as_str(),
        objective.as_str(),
        opt.method,
        settings.xtol,
        settings.grid,
        opt.evaluations
    );
    for (p, b) in free.iter().zip(&opt.at_bound) {
        out.push_str(&format!(
            "  {} = {} in [{}, {}]{}\n",
            names[p.index],
            Fix(opt.params[p.index], 6),
            pmb_core::numfmt::Num(p.bracket.lo),
            pmb_core::numfmt::Num(p.bracket.hi),
            if *b {
                " (at a bound of the bracket)"
            } else {
                ""
            },
        ));
    }
    out.push_str(&format!(
        "  max force {} N, COT {}, step frequency {} Hz{}\n\n",
        Fix(g.max_force_n, 3),
        Fix(g.cot, 5),
        Fix(step_frequency_hz, 3),
        match (a.max_step_frequency, at_limit) {
            (Some(hz), Some(true)) =>
                format!(" (on the limit of {} Hz)", pmb_core::numfmt::Num(hz)),
            (Some(hz), _) => format!(" (within the limit of {} Hz)", pmb_core::numfmt::Num(hz)),
            _ => String::new(),
        },
    ));
    out.push_str(&gait_table(g, s.theta0_source, &s.model));
    Ok(Output::Text(out))
}
