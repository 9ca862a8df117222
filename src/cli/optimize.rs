//! `pmb optimize`: the design parameters of a family that minimise its maximum leg force or
//! its cost of transport at one touch-down.

use super::output::Fix;
use clap::Args;
use serde_json::{Value, json};

use super::args::{ModelArgs, TolArgs, TouchDownArgs, step_frequency};
use super::error::{CliError, Failure, UsageError};
use super::gait::setup;
use super::io::Output;
use super::output::{gait_table, gait_value};
use crate::catalog::Catalog;
use crate::studies::design::{
    Decision, DesignError, DesignProblem, DesignResult, Limit, Metric, Variable, check_decisions,
    metric_names, param_index,
};
use crate::studies::optimize::{FreeParam, Objective, OptimizeSettings, OptimizeStudyError};
use crate::studies::range::parse_bracket;
use pmb_core::stance::Workspace;

#[derive(Args, Debug)]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub family: super::family_file::FamilyArgs,
    #[command(flatten)]
    pub touchdown: TouchDownArgs,
    /// A parameter to optimise over a bracket, NAME=LO:HI, or one held fixed, NAME=VALUE
    /// (repeatable; at least one bracket).
    #[arg(long = "param", value_name = "NAME=LO:HI", allow_hyphen_values = true)]
    pub params: Vec<String>,
    /// What to minimise: max-force or cot (the paper's optimisation), or with --vary /
    /// --subject-to any of cot, max-force, knee-torque, motor-torque, knee-speed, work,
    /// peak-power, step-frequency, friction.
    #[arg(long, value_name = "METRIC")]
    pub minimize: String,
    /// A touch-down variable to decide as well, NAME=LO:HI: theta0-deg (deg), beta0-deg (deg,
    /// at the fixed --speed) or vy (m/s, at the fixed --vx) (repeatable).
    #[arg(long, value_name = "NAME=LO:HI", allow_hyphen_values = true)]
    pub vary: Vec<String>,
    /// A limit the design must meet, METRIC<=VALUE or METRIC>=VALUE in the metric's unit,
    /// e.g. 'knee-torque<=300' (N m), 'step-frequency<=3.2' (Hz), 'friction<=0.35'
    /// (repeatable).
    #[arg(long, value_name = "LIMIT", allow_hyphen_values = true)]
    pub subject_to: Vec<String>,
    #[command(flatten)]
    pub leg: super::args::LegArgs,
    #[command(flatten)]
    pub progress: super::progress::ProgressArgs,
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
    let family = a.family.resolve(catalog)?;
    let Some(metric) = Metric::parse(&a.minimize) else {
        return Err(UsageError(format!(
            "--minimize: `{}` is not a metric (known: {})",
            a.minimize,
            metric_names()
        ))
        .into());
    };
    super::gait::refuse_gait_only(&family, "optimize")?;
    let paper = Objective::parse(&a.minimize);
    let objective = match paper {
        Some(o) if a.vary.is_empty() && a.subject_to.is_empty() && !a.leg.any() => o,
        _ => return design(a, family, metric),
    };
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

impl From<DesignError> for CliError {
    fn from(e: DesignError) -> Self {
        match e {
            DesignError::Setup(m) => CliError::Usage(UsageError(m)),
            DesignError::Gait(g) => g.into(),
            other => CliError::Failure(Failure {
                kind: other.kind().to_string(),
                message: other.to_string(),
                t_s: None,
            }),
        }
    }
}

/// The decision variables of `--param NAME=LO:HI` and `--vary NAME=LO:HI`, and the fixed
/// `--param NAME=VALUE`s.
fn decisions(a: &OptimizeArgs, names: &[&str]) -> Result<(Vec<Decision>, Vec<String>), UsageError> {
    let mut out: Vec<Decision> = Vec::new();
    let mut fixed = Vec::new();
    let given = a.params.iter().map(|p| ("--param", p));
    for (flag, item) in given.chain(a.vary.iter().map(|v| ("--vary", v))) {
        let Some((name, value)) = item.split_once('=') else {
            return Err(UsageError(format!("{flag} takes NAME=LO:HI, got `{item}`")));
        };
        let name = name.trim();
        if flag == "--param" && !value.contains(':') {
            fixed.push(item.clone());
            continue;
        }
        let variable = match (flag, Variable::touchdown(name)) {
            ("--vary", Some(v)) => v,
            ("--vary", None) => {
                let other = name;
                return Err(UsageError(format!(
                    "--vary {other}: a touch-down variable is theta0-deg, beta0-deg or vy (a family parameter is --param)"
                )));
            }
            (_, _) => Variable::Param(
                param_index(names, name).map_err(|e| UsageError(format!("--param {e}")))?,
            ),
        };
        let b = parse_bracket(value).map_err(|e| UsageError(format!("{flag} {name} {e}")))?;
        out.push(Decision {
            name: name.to_string(),
            variable,
            lo: b.lo,
            hi: b.hi,
        });
    }
    check_decisions(&out).map_err(|e| {
        // The flag of the decision the message names, as the user wrote it.
        let flag = match e.decision.map(|k| out[k].variable) {
            Some(Variable::Param(_)) => "--param ",
            Some(_) => "--vary ",
            None => "--vary: ",
        };
        UsageError(format!("{flag}{}", e.message))
    })?;
    Ok((out, fixed))
}

/// `pmb optimize` with --vary / --subject-to (or a metric the paper's optimisation does not
/// take): the constrained design of `crate::studies::design`.
fn design(
    a: &OptimizeArgs,
    family: crate::studies::family::FamilyRef,
    objective: Metric,
) -> Result<Output, CliError> {
    let (names, _) = family.params();
    let (decisions, fixed) = decisions(a, names)?;
    let limits = a
        .subject_to
        .iter()
        .map(|t| Limit::parse(t).map_err(|e| UsageError(format!("--subject-to {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    let mut s = setup(family.clone(), &a.touchdown, &a.model, &a.tol, &fixed)?;
    // The leg's knee is computed where a metric needs it or a leg flag asks for it.
    s.options.leg = if a.leg.any() {
        Some(a.leg.leg()?)
    } else {
        None
    };
    let problem = DesignProblem {
        family: family.clone(),
        model: s.model,
        params: s.params.clone(),
        touchdown: s.touchdown,
        decisions,
        objective,
        limits,
        options: s.options,
        grid: a.grid.unwrap_or(match a.vary.len() + a.params.len() {
            1 => 41,
            2 => 9,
            _ => 5,
        }),
    };
    let n = problem.decisions.len() as u32;
    let points = (problem.grid as u64).saturating_pow(n).min(4096);
    let bar = super::progress::Progress::counter(
        a.progress.progress,
        format!("optimize {} (grid phase)", family.as_str()),
        points,
        "grid points",
    );
    let r = crate::studies::design::solve(&problem, &|_| bar.inc());
    bar.finish();
    let r = r?;
    let g = &r.gait;
    let unit = objective.unit();
    let shown_unit = if unit == "1" {
        String::new()
    } else {
        format!(" {unit}")
    };
    if problem
        .decisions
        .iter()
        .any(|d| d.variable == Variable::Theta0Deg)
    {
        s.theta0_source = super::args::Theta0Source::Optimized;
    }
    if a.json {
        let optimum: serde_json::Map<String, Value> = r
            .optimum
            .iter()
            .map(|(n, v)| (n.clone(), super::output::num(*v)))
            .collect();
        let multipliers: serde_json::Map<String, Value> = r
            .limits
            .iter()
            .filter(|l| l.active)
            .map(|l| (l.text.clone(), super::output::num(l.multiplier)))
            .collect();
        let v = json!({
            "family": family.as_str(),
            "optimum": optimum,
            "minimize": objective.as_str(),
            "objective": super::output::num(r.objective),
            "objective_unit": unit,
            "active": r.limits.iter().filter(|l| l.active).map(|l| l.text.clone()).collect::<Vec<_>>(),
            "multipliers": multipliers,
            "limits": r.limits.iter().map(|l| json!({
                "limit": l.text,
                "value": super::output::num(l.value),
                "active": l.active,
            })).collect::<Vec<_>>(),
            "at_bound": r.at_bound.iter().map(|(n, b)| (n.clone(), json!(b))).collect::<serde_json::Map<_, _>>(),
            "kkt_residual": super::output::num(r.kkt_residual),
            "converged": r.converged,
            "slsqp_statuses": r.statuses,
            "method": "slsqp",
            "gradients": gradient_method(&r),
            "gradient_evaluations": r.gradient_evaluations,
            "exact_gradients": r.exact_gradients,
            "differenced_because": r.differenced_because,
            "gaits": r.gaits,
            "starts": r.starts,
            "grid": problem.grid,
            "wall_time_s": super::output::num(r.wall_time_s),
            "gait": gait_value(g, s.theta0_source, &s.model),
        });
        return Ok(Output::Json(v));
    }
    let mut out = format!(
        "optimize {}: minimise {} ({}) subject to {} (SLSQP from {} starts on a {}-point grid per variable; {}; rtol {:e})\n",
        family.as_str(),
        objective.as_str(),
        unit,
        if a.subject_to.is_empty() {
            "the boxes only".to_string()
        } else {
            a.subject_to.join(", ")
        },
        r.starts,
        problem.grid,
        gradient_note(&r),
        s.options.stance.rtol,
    );
    for ((name, v), (_, b)) in r.optimum.iter().zip(&r.at_bound) {
        out.push_str(&format!(
            "  {name} = {}{}\n",
            Fix(*v, 6),
            if *b { " (at a bound of its box)" } else { "" }
        ));
    }
    out.push_str(&format!(
        "  {} = {}{shown_unit}\n",
        objective.as_str(),
        Fix(r.objective, 6)
    ));
    for l in &r.limits {
        out.push_str(&format!(
            "  limit {}: {}{}\n",
            l.text,
            Fix(l.value, 6),
            if l.active {
                format!(
                    " (active; multiplier {:.4e}: the {} gained per unit the limit is relaxed)",
                    l.multiplier,
                    objective.as_str()
                )
            } else {
                " (inactive)".to_string()
            }
        ));
    }
    out.push_str(&format!(
        "  KKT residual {:.2e} (relative){}, {} gradient evaluations, {} gaits, {:.3} s\n\n",
        r.kkt_residual,
        if r.converged {
            ": a local optimum"
        } else {
            ": NOT a verified local optimum (the point meets every limit and is the best found, but the optimality conditions do not hold there; a metric may be non-smooth, e.g. where two force humps trade places)"
        },
        r.gradient_evaluations,
        r.gaits,
        r.wall_time_s
    ));
    out.push_str(&gait_table(g, s.theta0_source, &s.model));
    Ok(Output::Text(out))
}

/// How the gradients were obtained: `exact`, `central-differences`, or both.
fn gradient_method(r: &DesignResult) -> &'static str {
    match (r.exact_gradients, r.gradient_evaluations) {
        (0, _) => "central-differences",
        (e, n) if e == n => "exact",
        _ => "exact+central-differences",
    }
}

/// The text's account of the gradients.
fn gradient_note(r: &DesignResult) -> String {
    match gradient_method(r) {
        "exact" => "exact gradients".to_string(),
        method => format!(
            "gradients {method} ({} of {} exact; differenced because {})",
            r.exact_gradients,
            r.gradient_evaluations,
            r.differenced_because.unwrap_or("no gradient was asked for")
        ),
    }
}
