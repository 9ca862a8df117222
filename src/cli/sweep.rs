//! `pmb sweep`: a family over a grid of attack and velocity angles at one speed
//! (docs/model.md "Other studies the paper makes").

use super::output::Fix;
use clap::Args;
use std::path::{Path, PathBuf};

use super::args::{ModelArgs, TolArgs, family_params, finite, step_frequency};
use super::error::{CliError, UsageError};
use super::output::{Format, io_failure, prepare_folder, remove_old_set, write_atomic};
use crate::catalog::Catalog;
use crate::studies::range::{Grid, parse_grid};
use crate::studies::sweep::shard::{self, Shard};
use crate::studies::sweep::{
    self, Axis, AxisValues, Over, PAPER_SPEED_MPS, SweepOptimum, SweepResult, SweepSpec, Variable,
    Velocity, run_sweep,
};
use pmb_core::gait::GaitOptions;
use pmb_core::numfmt::Num;

#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    pub family: super::family_file::FamilyArgs,
    /// Attack angles from the vertical, deg, as A:B:STEP (both ends included); with --over,
    /// one attack angle D (default: each cell's SLIP periodic angle, as `pmb gait`).
    #[arg(long, value_name = "A:B:STEP", allow_hyphen_values = true)]
    pub theta0_deg: Option<String>,
    /// Velocity angles below the horizontal, deg, as A:B:STEP (both ends included); with
    /// --over, one velocity angle B (default 9.4623, as `pmb gait`).
    #[arg(long, value_name = "A:B:STEP", allow_hyphen_values = true)]
    pub beta0_deg: Option<String>,
    /// Touch-down speed, m/s (the two-angle sweep's default is the paper's 3; with --over,
    /// `pmb gait`'s 3.0414).
    #[arg(long, value_name = "V", value_parser = finite, allow_hyphen_values = true)]
    pub speed: Option<f64>,
    /// With --over: the horizontal touch-down velocity, m/s (with --vy; default 3).
    #[arg(long, value_name = "VX", value_parser = finite, allow_hyphen_values = true)]
    pub vx: Option<f64>,
    /// With --over: the vertical touch-down velocity, m/s, negative = downward (with --vx;
    /// default -0.5).
    #[arg(long, value_name = "VY", value_parser = finite, allow_hyphen_values = true)]
    pub vy: Option<f64>,
    /// Sweep NAME over SPEC, A:B:STEP (both ends included) or a list v1,v2,... (repeatable:
    /// one axis each, the first outermost). NAME: theta0-deg, beta0-deg, speed (|v| at the
    /// fixed beta0), vx, vy, mass, leg-length, stiffness, gravity or param:NAME. Variables
    /// not swept take `pmb gait`'s flags and defaults.
    #[arg(long = "over", value_name = "NAME=SPEC", allow_hyphen_values = true)]
    pub over: Vec<String>,
    /// A free design parameter of the family, NAME=VALUE (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub params: Vec<String>,
    #[command(flatten)]
    pub model: ModelArgs,
    /// With any of --thigh/--shank/--gear: each cell's largest knee torque (sweep.csv's last
    /// column, knee_torque.svg, summary.json's min_max_knee_torque).
    #[command(flatten)]
    pub leg: super::args::LegArgs,
    #[command(flatten)]
    pub tol: TolArgs,
    /// Output folder (created if missing): sweep.csv, summary.json and the figures; with
    /// --shard only the part file part-K-of-N.json.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    #[command(flatten)]
    pub figures: super::args::FormatArgs,
    /// Compute only shard K of N (K from 0 to N-1: every N-th cell of the grid) and write
    /// its part file; `pmb merge` joins the N parts into the unsharded sweep's outputs.
    #[arg(long, value_name = "K/N", value_parser = Shard::parse, allow_hyphen_values = true)]
    pub shard: Option<Shard>,
    /// Do not draw the COT and max-force maps.
    #[arg(long)]
    pub no_figures: bool,
    /// Draw the figures over these swept variables (one: line charts, two: maps, the first
    /// along x), every other axis held at the NI optimum's value; a sweep of more than two
    /// varying axes draws figures only with it.
    #[arg(long, value_name = "A[,B]", conflicts_with_all = ["no_figures", "shard"])]
    pub map: Option<String>,
    /// Replay every cell through the forward dynamics (doubles the cost; off by default).
    #[arg(long)]
    pub verify: bool,
    /// Leave cells whose step frequency 1 / (stance time + flight time) exceeds HZ out of the
    /// optima (they stay in sweep.csv, marked in within_step_frequency_limit).
    #[arg(long, value_name = "HZ", value_parser = step_frequency, allow_hyphen_values = true)]
    pub max_step_frequency: Option<f64>,
    /// Print summary.json on stdout instead of the readable summary.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub progress: super::progress::ProgressArgs,
}

/// Creates `dir` if needed and proves it writable, before any work: no file the sweep will
/// write may exist as a folder (its figures in either format: [`sweep::ALL_FIGURES`]).
pub(super) fn prepare_out(dir: &Path, figures: bool) -> Result<(), UsageError> {
    let mut names = sweep::TABLES.to_vec();
    if figures {
        names.extend(sweep::ALL_FIGURES);
    }
    // The earlier run's maps, of either format, are removed even with --no-figures
    // ([`write_sweep`]).
    super::output::check_none_read_only(dir, &sweep::ALL_FIGURES)?;
    prepare_folder(dir, &names, "sweep.csv")
}

fn optimum_line(label: &str, o: &Option<SweepOptimum>, result: &SweepResult) -> String {
    match o {
        None => format!("  {label:<14} none (no feasible cell)\n"),
        Some(o) => format!(
            "  {label:<14} {}: COT {}, max force {} N, NI {}{}{}{}\n",
            match result.spec.over {
                None => format!(
                    "theta0 {:>7} deg, beta0 {:>7} deg",
                    Fix(o.theta0_deg, 3),
                    Fix(o.beta0_deg, 3)
                ),
                Some(_) => result
                    .axes
                    .iter()
                    .zip(result.point(o.index))
                    .map(|((v, _), x)| format!("{} {}{}", v.name(), Num(x), v.unit()))
                    .collect::<Vec<_>>()
                    .join(", "),
            },
            Fix(o.cot, 5),
            Fix(o.max_force_n, 2),
            Fix(o.ni, 4),
            if o.on_boundary {
                " [on the grid's edge]"
            } else {
                ""
            },
            if o.next_to_infeasible {
                " [next to an infeasible cell]"
            } else {
                ""
            },
            if o.next_to_step_frequency_limit {
                format!(
                    " [on the step frequency limit: {:.3} Hz]",
                    o.step_frequency_hz
                )
            } else {
                String::new()
            },
        ),
    }
}

/// The sweep the arguments ask for, validated (every usage error of the command but those of
/// `--out`, which [`run`] checks next); [`super::embed::sweep`] runs it without writing files.
pub fn spec(a: &SweepArgs, catalog: &Catalog) -> Result<SweepSpec, CliError> {
    let family = a.family.resolve(catalog)?;
    if !family.kind().has_path() {
        return Err(UsageError(
            "--family slip: SLIP has no free attack angle (its gait is periodic at one angle only); sweep a PMB family".into(),
        )
        .into());
    }
    super::gait::refuse_gait_only(&family, "sweep")?;
    let (speed_mps, theta, beta, over) = if a.over.is_empty() {
        let (speed, theta, beta) = two_angles(a)?;
        (speed, theta, beta, None)
    } else {
        let o = over(a, &family)?;
        match (&o.axes[..], o.velocity) {
            // The two angles over grids at a speed: the two-angle sweep itself.
            (
                [
                    Axis {
                        variable: Variable::Theta0Deg,
                        values: AxisValues::Grid(theta),
                    },
                    Axis {
                        variable: Variable::Beta0Deg,
                        values: AxisValues::Grid(beta),
                    },
                ],
                Velocity::Polar { speed_mps, .. },
            ) => {
                check_angles(theta, beta, speed_mps)?;
                (speed_mps, *theta, *beta, None)
            }
            _ => {
                // Not read with `over` (`SweepSpec::over`): a placeholder grid and speed.
                let g = Grid::new(1.0, 1.0, 1.0).map_err(|e| UsageError(e.to_string()))?;
                (PAPER_SPEED_MPS, g, g, Some(o))
            }
        }
    };
    let model = a.model.model()?;
    let rtol = a.tol.rtol()?;
    let planner = a.tol.planner_for(&family)?;
    let (names, defaults) = family.params();
    let params = family_params(family.as_str(), names, defaults, &a.params)?;
    let spec = SweepSpec {
        family,
        params,
        speed_mps,
        theta0_deg: theta,
        beta0_deg: beta,
        over,
        model,
        options: GaitOptions {
            verify: a.verify,
            planner,
            // A leg flag asks for the knee torque in every cell (and its map); a cell the leg
            // cannot carry is infeasible with its kind.
            leg: if a.leg.any() {
                Some(a.leg.leg()?)
            } else {
                None
            },
            ..GaitOptions::new(rtol)
        },
        max_step_frequency_hz: a.max_step_frequency,
    };
    if spec.over.is_some() {
        sweep::check_spec(&spec).map_err(|e| UsageError(format!("--over: {e}")))?;
    }
    Ok(spec)
}

/// The two-angle sweep's grids and speed (`--theta0-deg A:B:STEP --beta0-deg A:B:STEP
/// [--speed V]`), validated.
fn two_angles(a: &SweepArgs) -> Result<(f64, Grid, Grid), CliError> {
    let (Some(theta), Some(beta)) = (&a.theta0_deg, &a.beta0_deg) else {
        return Err(UsageError(
            "give --theta0-deg A:B:STEP and --beta0-deg A:B:STEP (the two-angle sweep), or sweep any variable with --over NAME=SPEC".into(),
        )
        .into());
    };
    if let Some(flag) = [(a.vx, "--vx"), (a.vy, "--vy")]
        .iter()
        .find_map(|(v, f)| v.map(|_| *f))
    {
        return Err(UsageError(format!(
            "{flag}: the two-angle sweep runs at --speed; for a Cartesian velocity sweep with --over (e.g. --over vx=2:4:0.5)"
        ))
        .into());
    }
    let theta = parse_grid(theta).map_err(|e| UsageError(format!("--theta0-deg {e}")))?;
    let beta = parse_grid(beta).map_err(|e| UsageError(format!("--beta0-deg {e}")))?;
    let speed = a.speed.unwrap_or(PAPER_SPEED_MPS);
    check_angles(&theta, &beta, speed)?;
    Ok((speed, theta, beta))
}

/// The two-angle sweep's ranges and speed, as every form of it checks them.
fn check_angles(theta: &Grid, beta: &Grid, speed: f64) -> Result<(), CliError> {
    if !(theta.start > 0.0 && theta.value(theta.len() - 1) < 90.0) {
        return Err(UsageError(format!(
            "--theta0-deg {theta}: attack angles must lie strictly between 0 and 90 deg"
        ))
        .into());
    }
    if !(beta.start >= 0.0 && beta.value(beta.len() - 1) < 90.0) {
        return Err(UsageError(format!(
            "--beta0-deg {beta}: velocity angles must lie in [0, 90) deg below the horizontal"
        ))
        .into());
    }
    sweep::check_cells(theta, beta)
        .map_err(|e| UsageError(format!("--theta0-deg {theta} --beta0-deg {beta}: {e}")))?;
    if speed <= 0.0 {
        return Err(UsageError(format!(
            "--speed must be a positive number of m/s, got {}",
            Num(speed)
        ))
        .into());
    }
    Ok(())
}

/// The flag that gives a variable one value (`None` for a parameter: `--param NAME=VALUE`).
fn flag_of(a: &SweepArgs, v: &Variable) -> Option<(&'static str, bool)> {
    let m = &a.model;
    Some(match v {
        Variable::Theta0Deg => ("--theta0-deg", a.theta0_deg.is_some()),
        Variable::Beta0Deg => ("--beta0-deg", a.beta0_deg.is_some()),
        Variable::Speed => ("--speed", a.speed.is_some()),
        Variable::Vx => ("--vx", a.vx.is_some()),
        Variable::Vy => ("--vy", a.vy.is_some()),
        Variable::Mass => ("--mass", m.mass.is_some()),
        Variable::LegLength => ("--leg-length", m.leg_length.is_some()),
        Variable::Stiffness => ("--stiffness", m.stiffness.is_some()),
        Variable::Gravity => ("--gravity", m.gravity.is_some()),
        Variable::Param(_) => return None,
    })
}

/// One angle flag of the general sweep: a single value, deg.
fn one_value(flag: &str, text: &Option<String>) -> Result<Option<f64>, UsageError> {
    let Some(t) = text else { return Ok(None) };
    super::args::finite(t).map(Some).map_err(|e| {
        UsageError(format!(
            "{flag} {e}: with --over, {flag} is one value (sweep it with --over {}=A:B:STEP)",
            flag.trim_start_matches("--")
        ))
    })
}

/// The general sweep's axes (`--over NAME=SPEC`) and its fixed touch-down, from `pmb gait`'s
/// flags and defaults ([`super::args::TouchDownArgs`]).
fn over(a: &SweepArgs, family: &crate::studies::family::FamilyRef) -> Result<Over, UsageError> {
    let names = family.params().0;
    let mut axes: Vec<Axis> = Vec::new();
    for item in &a.over {
        let (name, text) = item.split_once('=').ok_or_else(|| {
            UsageError(format!(
                "--over takes NAME=SPEC (SPEC: A:B:STEP or v1,v2,...), got `{item}`"
            ))
        })?;
        let name = name.trim();
        let variable = Variable::parse(name).ok_or_else(|| {
            UsageError(format!(
                "--over {name}: unknown variable `{name}` (known: {})",
                sweep::VARIABLE_NAMES
            ))
        })?;
        if axes.iter().any(|x| x.variable == variable) {
            return Err(UsageError(format!("--over {name}: given twice")));
        }
        match (&variable, flag_of(a, &variable)) {
            (Variable::Param(p), _) => {
                if !names.contains(&p.as_str()) {
                    return Err(UsageError(if names.is_empty() {
                        format!(
                            "--over {name}: family {} has no free parameters",
                            family.as_str()
                        )
                    } else {
                        format!(
                            "--over {name}: family {} has no parameter `{p}` (it has: {})",
                            family.as_str(),
                            names.join(", ")
                        )
                    }));
                }
                if a.params
                    .iter()
                    .any(|g| g.split_once('=').is_some_and(|(n, _)| n.trim() == p))
                {
                    return Err(UsageError(format!(
                        "--over {name}: also given as --param {p}=VALUE (a swept variable takes its values from --over only)"
                    )));
                }
            }
            (_, Some((flag, true))) => {
                return Err(UsageError(format!(
                    "--over {name}: also given as {flag} (a swept variable takes its values from --over only)"
                )));
            }
            _ => {}
        }
        let values = if text.contains(':') {
            AxisValues::Grid(
                parse_grid(text).map_err(|e| UsageError(format!("--over {name}={e}")))?,
            )
        } else {
            let mut list = Vec::new();
            for v in text.split(',') {
                list.push(super::args::finite(v).map_err(|e| {
                    UsageError(format!("--over {name}: {e} (SPEC: A:B:STEP or v1,v2,...)"))
                })?);
            }
            AxisValues::List(list)
        };
        axes.push(Axis { variable, values });
    }
    let swept = |vs: &[Variable]| axes.iter().any(|x| vs.contains(&x.variable));
    let polar_swept = swept(&[Variable::Speed, Variable::Beta0Deg]);
    let cartesian_swept = swept(&[Variable::Vx, Variable::Vy]);
    if polar_swept && cartesian_swept {
        return Err(UsageError(
            "--over: speed/beta0-deg and vx/vy cannot both be swept (the touch-down velocity is either its speed and angle or its two components)".into(),
        ));
    }
    let td = super::args::TouchDownArgs {
        theta0_deg: one_value("--theta0-deg", &a.theta0_deg)?,
        speed: a.speed,
        beta0_deg: one_value("--beta0-deg", &a.beta0_deg)?,
        vx: a.vx,
        vy: a.vy,
    };
    let polar = polar_swept || td.speed.is_some() || td.beta0_deg.is_some();
    let cartesian = cartesian_swept || td.vx.is_some() || td.vy.is_some();
    if polar && cartesian {
        return Err(UsageError(
            "give the touch-down velocity either as vx/vy or as speed/beta0-deg (flags or --over), not both".into(),
        ));
    }
    let velocity = if polar {
        let (speed_mps, beta0_deg) = td.polar()?;
        Velocity::Polar {
            speed_mps,
            beta0_deg,
        }
    } else {
        let (vx_mps, vy_mps) = td.cartesian()?;
        Velocity::Cartesian { vx_mps, vy_mps }
    };
    td.theta0()?;
    Ok(Over {
        axes,
        theta0_deg: td.theta0_deg,
        velocity,
    })
}

pub fn run(a: SweepArgs, catalog: &Catalog) -> Result<(), CliError> {
    let spec = spec(&a, catalog)?;
    let map = a.map.as_deref().map(|m| map_axes(m, &spec)).transpose()?;
    let family = spec.family.clone();
    // A shard or --no-figures draws nothing: no font is needed.
    let format = match a.shard.is_none() && !a.no_figures {
        true => a.figures.checked()?,
        false => a.figures.format,
    };
    match a.shard {
        Some(shard) => {
            let name = shard.file_name();
            prepare_folder(&a.out, &[&name], &name)?;
        }
        None => prepare_out(&a.out, !a.no_figures)?,
    }
    let total: usize = spec.axes().iter().map(Axis::len).product();
    let n = a.shard.map_or(total, |s| s.count(total)) as u64;
    let bar = super::progress::Progress::counter(
        a.progress.progress,
        match a.shard {
            Some(s) => format!("sweep {} shard {s}", family.as_str()),
            None => format!("sweep {}", family.as_str()),
        },
        n,
        "cells",
    );
    if let Some(shard) = a.shard {
        let part =
            shard::run_shard(&spec, shard, &|| bar.inc()).map_err(|e| UsageError(e.to_string()))?;
        bar.finish();
        return write_part(&part, &a.out, a.json);
    }
    let result = run_sweep(&spec, &|| bar.inc()).map_err(|e| UsageError(e.to_string()))?;
    bar.finish();
    write_sweep(
        &result,
        &a.out,
        !a.no_figures,
        map.as_deref(),
        format,
        a.json,
        None,
    )
}

/// `--map A[,B]`: the indices of the named axes of `spec`, one or two, each swept and none
/// twice (their order kept: the first is a map's x axis).
pub(super) fn map_axes(text: &str, spec: &SweepSpec) -> Result<Vec<usize>, UsageError> {
    let axes = spec.axes();
    let swept: Vec<String> = axes.iter().map(|a| a.variable.name()).collect();
    let names: Vec<&str> = text.split(',').map(str::trim).collect();
    if names.is_empty() || names.len() > 2 || names.iter().any(|n| n.is_empty()) {
        return Err(UsageError(format!(
            "--map {text}: give one or two swept variables, A or A,B (this sweep's: {})",
            swept.join(", ")
        )));
    }
    let mut keep = Vec::new();
    for name in names {
        let Some(d) = swept.iter().position(|s| s == name) else {
            return Err(UsageError(format!(
                "--map {text}: {name} is not an axis of this sweep (its axes: {})",
                swept.join(", ")
            )));
        };
        if keep.contains(&d) {
            return Err(UsageError(format!("--map {text}: {name} is named twice")));
        }
        if axes[d].len() < 2 {
            return Err(UsageError(format!(
                "--map {text}: {name} has one point, nothing to draw along"
            )));
        }
        keep.push(d);
    }
    Ok(keep)
}

/// The axes' point counts, `a x b x ...`.
fn counts(spec: &SweepSpec) -> String {
    spec.axes()
        .iter()
        .map(|x| x.len().to_string())
        .collect::<Vec<_>>()
        .join(" x ")
}

/// The first line of the readable summary: the family, the grid and the settings.
fn heading(spec: &SweepSpec, what: &str) -> String {
    let grid = match &spec.over {
        None => format!(
            "(theta0 {} deg, beta0 {} deg), V = {} m/s",
            spec.theta0_deg,
            spec.beta0_deg,
            Num(spec.speed_mps)
        ),
        Some(o) => {
            let swept = |v: &Variable| o.axes.iter().any(|x| x.variable == *v);
            let mut fixed = Vec::new();
            if !swept(&Variable::Theta0Deg) {
                fixed.push(match o.theta0_deg {
                    Some(t) => format!("theta0 {} deg", Num(t)),
                    None => "theta0 each cell's SLIP periodic angle".to_string(),
                });
            }
            let components = match o.velocity {
                Velocity::Polar {
                    speed_mps,
                    beta0_deg,
                } => [
                    (Variable::Speed, "V =", speed_mps),
                    (Variable::Beta0Deg, "beta0", beta0_deg),
                ],
                Velocity::Cartesian { vx_mps, vy_mps } => {
                    [(Variable::Vx, "vx0", vx_mps), (Variable::Vy, "vy0", vy_mps)]
                }
            };
            for (v, label, x) in components {
                if !swept(&v) {
                    // Four decimals, as `pmb gait`'s table (summary.json has the exact value).
                    fixed.push(format!(
                        "{label} {}{}",
                        Num((x * 1e4).round() / 1e4),
                        v.unit()
                    ));
                }
            }
            let axes: Vec<String> = o
                .axes
                .iter()
                .map(|x| {
                    format!(
                        "{} {}{}",
                        x.variable.name(),
                        x.spec_text(),
                        x.variable.unit()
                    )
                })
                .collect();
            let mut g = format!("(over {})", axes.join(", "));
            if !fixed.is_empty() {
                g.push_str(&format!(", {}", fixed.join(", ")));
            }
            g
        }
    };
    format!(
        "sweep {}{what} {grid}, rtol {:e}, {}\n",
        spec.family.as_str(),
        spec.options.stance.rtol,
        if spec.options.verify {
            "verified against forward dynamics"
        } else {
            "not verified (pass --verify)"
        }
    )
}

/// A shard's output: its part file only (the tables and maps need every cell: `pmb merge`).
fn write_part(part: &shard::Part, out: &Path, json: bool) -> Result<(), CliError> {
    let path = part
        .write(out)
        .map_err(|e| CliError::Failure(io_failure(&out.join(part.file_name()), &e)))?;
    let feasible = part.cells().iter().filter(|(_, c)| c.is_ok()).count();
    let (s, total) = (part.shard(), part.cells_total());
    let note = "a shard writes only its part file (no sweep.csv, summary.json or figures): once every shard is done, pmb merge --out DIR PART... writes them";
    if json {
        let v = serde_json::json!({
            "shard": {"k": s.k, "n": s.n},
            "part": path.display().to_string(),
            "cells": part.cells().len(),
            "cells_total": total,
            "feasible": feasible,
            "infeasible": part.cells().len() - feasible,
            "note": note,
            "wall_time_s": crate::studies::num(part.wall_time_s()),
        });
        super::io::out_line(&v.to_string())?;
        return Ok(());
    }
    let spec = part.spec();
    let mut text = heading(
        spec,
        &format!(
            " shard {s}: {} of the {} = {total} cells",
            part.cells().len(),
            counts(spec)
        ),
    );
    text.push_str(&format!(
        "  feasible {feasible}, infeasible {}\n",
        part.cells().len() - feasible
    ));
    text.push_str(&format!("  wrote {}\n", path.display()));
    text.push_str(&format!("  {note}\n"));
    text.push_str(&format!("  wall time {:.2} s\n", part.wall_time_s()));
    super::io::out(&text)?;
    Ok(())
}

/// Writes a finished sweep into `out` and prints its summary: `pmb sweep` and `pmb merge`
/// (which passes `wall_time_note`, saying what its `wall_time_s` adds up) alike.
pub(super) fn write_sweep(
    result: &SweepResult,
    out: &Path,
    figures: bool,
    map: Option<&[usize]>,
    format: Format,
    json: bool,
    wall_time_note: Option<&str>,
) -> Result<(), CliError> {
    // The earlier run's set first, figures too (with --no-figures, stale maps would pass for
    // this run's): an interruption leaves part of the new set, never a mix.
    let mut old = sweep::TABLES.to_vec();
    old.extend(sweep::ALL_FIGURES);
    remove_old_set(out, &old)?;
    let write = |name: &str, bytes: &[u8]| -> Result<PathBuf, CliError> {
        let path = out.join(name);
        write_atomic(&path, bytes).map_err(|e| CliError::Failure(io_failure(&path, &e)))?;
        Ok(path)
    };
    let mut written = vec![write("sweep.csv", result.csv().as_bytes())?];
    let mut summary = result.summary_value();
    if let (Some(note), Some(obj)) = (wall_time_note, summary.as_object_mut()) {
        obj.insert("wall_time_note".into(), note.into());
    }
    written.push(write(
        "summary.json",
        format!(
            "{}\n",
            serde_json::to_string_pretty(&summary).unwrap_or_default()
        )
        .as_bytes(),
    )?);
    let mut no_figures_note = None;
    let varying = result.varying_axes().len();
    if figures && varying > 2 && map.is_none() {
        super::io::err_line(&format!(
            "note: no figures drawn: {varying} axes vary (maps are drawn over two, line charts along one; --map A,B draws two of them through the NI optimum)"
        ));
    }
    let s = result.summary();
    // `--map`: the figures of the slice through the NI optimum (without one, through the
    // first feasible cell; with none there is nothing to draw).
    let through = match s.min_ni.as_ref() {
        Some(o) => Some((o.index, "the NI optimum's")),
        None => result
            .cells
            .iter()
            .position(Result::is_ok)
            .map(|k| (k, "the first feasible cell's")),
    };
    let slice = map
        .zip(through)
        .map(|(keep, (k, at))| (keep, k, at, result.slice(keep, k)));
    let map_line = slice.as_ref().map(|(keep, through, at, _)| {
        let point = result.point(*through);
        let held: Vec<String> = (0..result.axes.len())
            .filter(|d| !keep.contains(d) && result.axes[*d].1.len() > 1)
            .map(|d| {
                let v = &result.axes[d].0;
                format!("{} {}{}", v.name(), Num(point[d]), v.unit())
            })
            .collect();
        let names: Vec<String> = keep.iter().map(|&d| result.axes[d].0.name()).collect();
        format!(
            "  figures over {}{}\n",
            names.join(" x "),
            if held.is_empty() {
                String::new()
            } else {
                format!(" through {at} {}", held.join(", "))
            }
        )
    });
    if figures {
        let drawn = slice.as_ref().map_or(result, |(_, _, _, s)| s);
        let figs = sweep::write_figures(drawn, out, format).map_err(|e| {
            CliError::Failure(super::error::Failure {
                kind: "io-error".into(),
                message: format!("cannot write the figures in {}: {e}", out.display()),
                t_s: None,
            })
        })?;
        if figs.is_empty() && (varying <= 2 || map.is_some()) {
            no_figures_note = Some("  figures: none drawn (no feasible cell to map)\n");
        }
        written.extend(figs);
    }

    if json {
        super::io::out_line(&summary.to_string())?;
        return Ok(());
    }
    let mut out = heading(&result.spec, &format!(": {} cells", counts(&result.spec)));
    let reasons: Vec<String> = s
        .infeasible
        .iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect();
    out.push_str(&format!(
        "  feasible {}, infeasible {}{}\n",
        s.feasible,
        result.cells.len() - s.feasible,
        if reasons.is_empty() {
            String::new()
        } else {
            format!(" ({})", reasons.join(", "))
        }
    ));
    if let Some(hz) = result.spec.max_step_frequency_hz {
        out.push_str(&format!(
            "  step frequency limit {} Hz: {} feasible cells above it, left out of the optima\n",
            Num(hz),
            s.above_step_frequency_limit
        ));
    }
    out.push_str(&optimum_line("min COT", &s.min_cot, result));
    out.push_str(&optimum_line("min max force", &s.min_max_force, result));
    out.push_str(&optimum_line("min NI", &s.min_ni, result));
    if result.spec.options.leg.is_some() {
        out.push_str(&optimum_line(
            "min knee torq",
            &s.min_max_knee_torque,
            result,
        ));
        if let Some(o) = &s.min_max_knee_torque
            && let Ok(m) = &result.cells[o.index]
            && let Some(t) = m.max_knee_torque_nm
        {
            out.push_str(&format!("  {:<14} {} N m there\n", "", Fix(t, 2)));
        }
    }
    out.push_str(&format!("  NI = {}\n", sweep::NI_DEFINITION));
    if figures && let Some(line) = &map_line {
        out.push_str(line);
    }
    for p in &written {
        out.push_str(&format!("  wrote {}\n", p.display()));
    }
    if let Some(note) = no_figures_note {
        out.push_str(note);
    }
    out.push_str(&format!(
        "  wall time {:.2} s{}\n",
        result.wall_time_s,
        if wall_time_note.is_some() {
            " (the shards' wall times added up)"
        } else {
            ""
        }
    ));
    super::io::out(&out)?;
    Ok(())
}
