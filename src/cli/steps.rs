//! `pmb steps`: many steps from a periodic gait over ground height changes (by step, or by the
//! foot's position: stairs, a terrain file) and touch-down pushes, each stance planned by a
//! policy (docs/model.md "Running many steps", "Terrain by the foot's position"). A step that
//! fails ends the run with its cause: that is a result (exit 0, `completed: false`).

use super::output::Fix;
use clap::Args;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

use super::args::{ModelArgs, TolArgs, TouchDownArgs, finite};
use super::error::{CliError, Failure, UsageError};
use super::gait::{Setup, parse_family, setup};
use super::output::{Format, io_failure, num, prepare_figures_folder, write_atomic};
use crate::catalog::Catalog;
use crate::studies::family::FamilyRef;
use crate::studies::steps as study;
use pmb_core::TouchDown;
use pmb_core::numfmt::Num;
use pmb_core::space::HeadingPolicy;
use pmb_core::steps::{Apex, Disturbance, Policy, StepsError, StepsPlan, StepsRun};
use pmb_core::terrain::Ground;

/// The most steps one run takes.
pub const MAX_STEPS: usize = 10_000;
/// The policies `--compare` runs (the deadbeat policy that sees the ground is asked by name).
pub const COMPARED: [Policy; 3] = [Policy::Symmetric, Policy::Deadbeat, Policy::Slip];

#[derive(Args, Debug)]
pub struct StepsArgs {
    #[command(flatten)]
    pub family: super::family_file::PolicyFamilyArgs,
    /// How each stance is planned: symmetric, deadbeat (blind to the ground), deadbeat-seen
    /// (each take-off planned for the next stance's ground) or slip; with --3d the foot
    /// placement: world (the default), heading or lateral-deadbeat.
    #[arg(long, value_name = "POLICY", value_parser = parse_any_policy)]
    pub policy: Option<AnyPolicy>,
    /// Straight running on alternating feet in 3D (docs/model.md "The stance in 3D"): from the
    /// periodic alternating gait with lateral velocity --vz, each foot placed by --policy;
    /// pushes --push K:DVX:DVZ (the family defaults to tuned-quartic).
    #[arg(long = "3d")]
    pub three_d: bool,
    /// With --3d: the periodic gait's lateral touch-down velocity, m/s (not 0).
    #[arg(long, value_name = "V", requires = "three_d", value_parser = finite, allow_hyphen_values = true)]
    pub vz: Option<f64>,
    /// Run the symmetric re-plan of --family, the deadbeat policy and the passive SLIP on the
    /// same disturbances; `apex.svg` draws all three.
    #[arg(long, conflicts_with = "policy")]
    pub compare: bool,
    /// --policy deadbeat or deadbeat-seen only: plan toward the periodic gait at touch-down vx = V m/s (same
    /// vy; attack angle the SLIP periodic one, or --theta0-deg) instead of the start gait.
    /// `--target-speed` is the same flag under its earlier name.
    #[arg(long = "target-vx", visible_alias = "target-speed", value_name = "VX", value_parser = finite, allow_hyphen_values = true)]
    pub target_speed: Option<f64>,
    /// Number of steps, 1..10000.
    #[arg(long, value_name = "N", value_parser = parse_steps)]
    pub steps: usize,
    /// At step K (from 1) the ground under the foot is DH metres higher than under the
    /// previous step's (negative: a step down); repeatable.
    #[arg(long, value_name = "K:DH", value_parser = parse_terrain, allow_hyphen_values = true)]
    pub terrain: Vec<(usize, f64)>,
    /// Stairs by the foot's position: a riser RISE m high (negative: down) every RUN m, the
    /// first RUN m ahead of step 1's foot, COUNT risers (default: without end).
    #[arg(
        long,
        value_name = "RISE:RUN[:COUNT]",
        value_parser = super::terrain::parse_stairs,
        allow_hyphen_values = true,
        conflicts_with_all = ["terrain", "terrain_file"]
    )]
    pub stairs: Option<Ground>,
    /// The ground by the foot's position from a CSV file: the header `x_m,height_m`, then rows
    /// sorted by x, each the height from that x on (0 before the first row; x from step 1's
    /// foot, where the ground must be at 0).
    #[arg(long, value_name = "FILE", conflicts_with = "terrain")]
    pub terrain_file: Option<PathBuf>,
    /// At step K the touch-down horizontal velocity changes by DVX m/s (with --3d K:DVX:DVZ,
    /// DVZ the lateral change); repeatable.
    #[arg(long, value_name = "K:DVX[:DVZ]", value_parser = parse_push, allow_hyphen_values = true)]
    pub push: Vec<(usize, f64, Option<f64>)>,
    #[command(flatten)]
    pub touchdown: TouchDownArgs,
    /// A free design parameter of the family, NAME=VALUE (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub params: Vec<String>,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub tol: TolArgs,
    /// Write steps.csv and apex.svg (apex height and speed against step) into DIR; with --3d
    /// steps.csv and top_view.svg.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub figures: super::args::FormatArgs,
    /// Print one JSON object instead of the readable table.
    #[arg(long)]
    pub json: bool,
}

/// A planar policy (the apex map) or, with `--3d`, a foot placement policy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnyPolicy {
    /// `symmetric`, `deadbeat`, `slip`.
    Planar(Policy),
    /// `world`, `heading`, `lateral-deadbeat`.
    Heading(HeadingPolicy),
}

pub fn parse_any_policy(s: &str) -> Result<AnyPolicy, String> {
    match HeadingPolicy::parse(s) {
        Some(p) => Ok(AnyPolicy::Heading(p)),
        None => parse_policy(s).map(AnyPolicy::Planar).map_err(|_| {
            format!("unknown policy `{s}` (known: symmetric, deadbeat, slip; with --3d: world, heading, lateral-deadbeat)")
        }),
    }
}

/// Parses a policy name.
pub fn parse_policy(s: &str) -> Result<Policy, String> {
    Policy::parse(s).ok_or_else(|| {
        format!("unknown policy `{s}` (known: symmetric, deadbeat, deadbeat-seen, slip)")
    })
}

fn parse_steps(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if (1..=MAX_STEPS).contains(&n) => Ok(n),
        _ => Err(format!(
            "`{s}`: the number of steps must be a whole number in 1..{MAX_STEPS}"
        )),
    }
}

fn parse_pair(s: &str, what: &str, unit: &str) -> Result<(usize, f64), String> {
    let (k, v) = s
        .split_once(':')
        .ok_or_else(|| format!("`{s}`: give K:{what} (step K from 1, {what} in {unit})"))?;
    let k = k
        .trim()
        .parse::<usize>()
        .ok()
        .filter(|k| *k >= 1)
        .ok_or_else(|| format!("`{s}`: the step K must be a whole number from 1"))?;
    Ok((k, finite(v).map_err(|e| format!("`{s}`: {e}"))?))
}

fn parse_terrain(s: &str) -> Result<(usize, f64), String> {
    parse_pair(s, "DH", "m")
}

fn parse_push(s: &str) -> Result<(usize, f64, Option<f64>), String> {
    // K:DVX, or K:DVX:DVZ (3D): the lateral change after the last colon.
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() == 3 {
        let (k, dvx) = parse_pair(&format!("{}:{}", parts[0], parts[1]), "DVX", "m/s")?;
        let dvz = finite(parts[2]).map_err(|e| format!("`{s}`: DVZ: {e}"))?;
        return Ok((k, dvx, Some(dvz)));
    }
    parse_pair(s, "DVX", "m/s").map(|(k, dvx)| (k, dvx, None))
}

/// The family a policy runs: slip for `--policy slip`, else the given path family.
pub fn family_for(
    policy: Policy,
    policy_given: bool,
    family: Option<FamilyRef>,
    catalog: &Catalog,
) -> Result<FamilyRef, UsageError> {
    if policy.is_deadbeat() {
        // Every deadbeat stance is a take-off quintic (docs/model.md "Asymmetric stance").
        let f = crate::catalog::takeoff_quintic();
        if let Some(given) = &family {
            study::check_policy(given, policy).map_err(UsageError)?;
        }
        return Ok(f);
    }
    let f = match (policy, family) {
        (Policy::Slip, None) => parse_family("slip", catalog)?,
        (_, Some(f)) => f,
        (_, None) if policy_given => {
            return Err(UsageError(format!(
                "--policy {} needs --family NAME or --family-file FILE (the path family it re-plans; known: {})",
                policy.as_str(),
                catalog.names()
            )));
        }
        (_, None) => {
            return Err(UsageError(format!(
                "no family given: --family NAME or --family-file FILE (the path family the symmetric policy re-plans; known: {}), or --policy slip or --policy deadbeat",
                catalog.names()
            )));
        }
    };
    super::gait::refuse_gait_only(&f, "steps/stability")?;
    study::check_policy(&f, policy).map_err(UsageError)?;
    Ok(f)
}

/// A failure before or outside the steps (a fit at the start, a gait that is not periodic)
/// as exit 1.
pub fn steps_failure(e: StepsError) -> CliError {
    match e {
        StepsError::Gait(g) => g.into(),
        StepsError::InvalidPlan(m) => CliError::Usage(UsageError(m)),
        other => CliError::Failure(Failure {
            kind: other.kind().to_string(),
            message: other.to_string(),
            t_s: None,
        }),
    }
}

fn apex_value(a: &Apex) -> Value {
    json!({"height_m": num(a.height_m), "vx_mps": num(a.vx_mps)})
}

/// One run as the JSON of the CLI contract.
pub fn run_value(
    family: &FamilyRef,
    s: &Setup,
    run: &StepsRun,
    plan: &StepsPlan,
    target: Option<&TouchDown>,
) -> Value {
    let steps: Vec<Value> = run
        .steps
        .iter()
        .map(|r| {
            let td = r.touchdown.as_ref();
            let st = r.stance.as_ref();
            json!({
                "step": r.step,
                "ground_m": num(r.ground_m),
                "foot_x_m": num(r.foot_x_m),
                "foot_on_edge": r.foot_on_edge,
                "push_mps": num(r.push_mps),
                "apex_before": apex_value(&r.apex_before),
                "flight_time_s": r.flight_before.map(|f| num(f.time_s)),
                "touchdown": td.map(|t| json!({
                    "theta0_deg": num(t.theta0.to_degrees()),
                    "vx0_mps": num(t.vx0),
                    "vy0_mps": num(t.vy0),
                    "ground_m": num(r.ground_m),
                })),
                "takeoff": st.map(|s| json!({
                    "x1_m": num(s.takeoff.x),
                    "y1_m": num(s.takeoff.y),
                    "vx1_mps": num(s.takeoff.vx),
                    "vy1_mps": num(s.takeoff.vy),
                    "theta1_deg": num(s.takeoff.x.atan2(s.takeoff.y).to_degrees()),
                })),
                "max_force_n": st.map(|s| num(s.max_force_n)),
                "stance_time_s": st.map(|s| num(s.stance_time_s)),
                "work_j": st.map(|s| num(s.work_j)),
                "signed_work_j": st.map(|s| num(s.signed_work_j)),
                "step_length_m": r.step_length_m.map(num),
                "cot": r.cot.map(num),
                "apex_after": r.flight_after.map(|f| apex_value(&f.apex)),
                "feasible": r.feasible(),
                "failure": r.failure.as_ref().map(|f| json!({"kind": f.kind, "message": f.message})),
            })
        })
        .collect();
    let failure = run
        .steps
        .iter()
        .find_map(|r| r.failure.as_ref().map(|f| (r.step, f)));
    let mut v = json!({
        "policy": run.policy.as_str(),
        "family": family.as_str(),
        "theta0_deg": num(run.theta0.to_degrees()),
        "theta0_source": s.theta0_source.as_str(),
        "start": {
            "vx0_mps": num(run.start.vx0),
            "vy0_mps": num(run.start.vy0),
            "apex": apex_value(&run.start_apex),
        },
        "ground": ground_value(plan),
        "steps_asked": plan.steps,
        "completed": run.completed(plan),
        "failure": failure.map(|(k, f)| json!({"step": k, "kind": f.kind, "message": f.message})),
        "steps": steps,
        "rtol": num(s.options.stance.rtol),
        "method": family.kind().stance_planner(s.options.planner).as_str(),
        "model": super::output::model_value(&s.model),
    });
    if let (Some(t), Value::Object(o)) = (target, &mut v) {
        o.insert("target".into(), target_value(t, &s.model));
    }
    v
}

/// The ground of a plan: by step (the `--terrain` rises), stairs, or a table.
fn ground_value(plan: &StepsPlan) -> Value {
    match &plan.ground {
        None => json!({"kind": "by-step"}),
        Some(Ground::Stairs {
            rise_m,
            run_m,
            count,
        }) => {
            json!({"kind": "stairs", "rise_m": num(*rise_m), "run_m": num(*run_m), "count": count})
        }
        Some(Ground::Table(rows)) => json!({"kind": "table", "rows": rows.len()}),
    }
}

/// The deadbeat target: the periodic gait's touch-down and its apex.
fn target_value(t: &TouchDown, model: &pmb_core::Model) -> Value {
    json!({
        "vx0_mps": num(t.vx0),
        "vy0_mps": num(t.vy0),
        "theta0_deg": num(t.theta0.to_degrees()),
        "apex": apex_value(&Apex::of_touchdown(t, model)),
    })
}

fn opt(v: Option<f64>, width: usize, prec: usize) -> String {
    v.map_or(format!("{:>width$}", "-"), |v| {
        format!("{:>width$}", Fix(v, prec))
    })
}

/// The readable form of one run, one line per step, with units.
pub fn run_table(
    family: &FamilyRef,
    s: &Setup,
    run: &StepsRun,
    plan: &StepsPlan,
    target: Option<&TouchDown>,
) -> String {
    let mut t = format!(
        "policy {} ({}), attack angle theta0 = {} deg ({}), start: touch-down vx0 = {} m/s, vy0 = {} m/s, apex {} m\n",
        run.policy.as_str(),
        family.as_str(),
        Fix(run.theta0.to_degrees(), 4),
        s.theta0_source.as_str(),
        Num(run.start.vx0),
        Num(run.start.vy0),
        Fix(run.start_apex.height_m, 4),
    );
    if let Some(g) = target {
        t.push_str(&format!(
            "  deadbeat target: the periodic gait at vx0 = {} m/s, vy0 = {} m/s, theta0 = {} deg, apex {} m (each stance a take-off quintic aimed at that apex)\n",
Num(g.vx0),
Num(g.vy0),
Fix(g.theta0.to_degrees(), 4),
Fix(Apex::of_touchdown(g, &s.model).height_m, 4),));
    }
    // The foot's position only on a ground by the foot's position (the by-step table is kept).
    let by_foot = plan.ground.is_some();
    let (foot_head, foot_unit) = if by_foot {
        ("  foot x ", "  m      ")
    } else {
        ("", "")
    };
    t.push_str(&format!("  step  ground{foot_head}  push    apex h  apex vx  vy0      vx1     vy1     max F    COT     status\n"));
    t.push_str(&format!(
        "        m     {foot_unit}  m/s     m       m/s      m/s      m/s     m/s     N\n"
    ));
    for r in &run.steps {
        let td = r.touchdown.as_ref();
        let st = r.stance.as_ref();
        let status = r.failure.as_ref().map_or("ok", |f| f.kind);
        let foot = if by_foot {
            format!(
                "  {:>6}{}",
                Fix(r.foot_x_m, 3),
                if r.foot_on_edge { "*" } else { " " }
            )
        } else {
            String::new()
        };
        t.push_str(&format!(
            "  {:>4}  {:>6}{foot}  {:>6}  {:>6}  {:>7}  {}  {}  {}  {}  {}  {}\n",
            r.step,
            Fix(r.ground_m, 3),
            Fix(r.push_mps, 3),
            Fix(r.apex_before.height_m, 4),
            Fix(r.apex_before.vx_mps, 4),
            opt(td.map(|t| t.vy0), 7, 4),
            opt(st.map(|s| s.takeoff.vx), 6, 4),
            opt(st.map(|s| s.takeoff.vy), 6, 4),
            opt(st.map(|s| s.max_force_n), 7, 1),
            opt(r.cot, 6, 4),
            status,
        ));
    }
    if run.steps.iter().any(|r| r.foot_on_edge) {
        t.push_str(
            "  * the foot lands on a riser's edge (no tread is consistent: the upper one wins)\n",
        );
    }
    let done = run.completed(plan);
    t.push_str(&format!(
        "  {} of {} steps completed{}\n",
        run.steps.iter().filter(|r| r.feasible()).count(),
        plan.steps,
        match run
            .steps
            .last()
            .and_then(|r| r.failure.as_ref().map(|f| (r.step, f)))
        {
            Some((k, f)) if !done => format!("; stopped at step {k}: {}", f.message),
            _ => String::new(),
        }
    ));
    t
}

/// The files `--out` writes (`apex.png` for `apex.svg` with `--format png`).
pub const FILES: [&str; 2] = ["steps.csv", "apex.svg"];

fn prepare_out(dir: &Path, format: Format) -> Result<(), UsageError> {
    prepare_figures_folder(dir, &FILES, "steps.csv", format)
}

fn plan_of(a: &StepsArgs) -> Result<StepsPlan, UsageError> {
    let mut disturbances = Vec::new();
    for &(step, rise_m) in &a.terrain {
        disturbances.push(Disturbance {
            step,
            rise_m,
            push_mps: 0.0,
        });
    }
    for &(step, push_mps, lateral) in &a.push {
        if lateral.is_some() {
            return Err(UsageError(format!(
                "--push {step}:{}:...: a lateral push needs --3d (a planar step has no z)",
                Num(push_mps)
            )));
        }
        disturbances.push(Disturbance {
            step,
            rise_m: 0.0,
            push_mps,
        });
    }
    let ground = match (&a.stairs, &a.terrain_file) {
        (Some(g), _) => Some(g.clone()),
        (None, Some(path)) => Some(super::terrain::read_table(path)?),
        (None, None) => None,
    };
    let plan = StepsPlan {
        steps: a.steps,
        ground,
        disturbances,
    };
    if let Some(d) = plan.disturbances.iter().find(|d| d.step > plan.steps) {
        return Err(UsageError(format!(
            "a --terrain or --push at step {} lies beyond --steps {}",
            d.step, plan.steps
        )));
    }
    Ok(plan)
}

/// The deadbeat policy's target: the periodic gait at touch-down vx = `--target-vx` (the
/// start's vy; attack angle `--theta0-deg` or the SLIP periodic one), else the start gait.
fn deadbeat_target(a: &StepsArgs, s: &Setup) -> Result<TouchDown, CliError> {
    let Some(v) = a.target_speed else {
        return Ok(s.touchdown);
    };
    let vy = s.touchdown.vy0;
    let theta0 = match s.theta0_source {
        super::gait::Theta0Source::Given | super::gait::Theta0Source::Optimized => {
            s.touchdown.theta0
        }
        super::gait::Theta0Source::SlipPeriodic => {
            pmb_core::slip::periodic_attack_angle(v, vy, &s.model, &s.options.stance).map_err(
                |e| {
                    let mut f = Failure::from(pmb_core::gait::GaitError::from(e));
                    f.message.push_str(&format!(
                        " (the SLIP periodic attack angle of the --target-vx {} m/s gait; give --theta0-deg)",
                        Num(v)
                    ));
                    f
                },
            )?
        }
    };
    Ok(super::args::touchdown(theta0, v, vy, &s.model)?)
}

pub fn run(a: StepsArgs, catalog: &Catalog) -> Result<(), CliError> {
    let (value, table) = outputs(&a, catalog)?;
    if a.json {
        super::io::out_line(&value.to_string())
    } else {
        super::io::out(&table)
    }
}

/// The command's JSON value and its readable table (and, with `--out`, its files), shared with
/// the embedded API.
pub fn outputs(a: &StepsArgs, catalog: &Catalog) -> Result<(Value, String), CliError> {
    // `--3d` runs `src/cli/space_steps.rs` (dispatched in `src/cli/mod.rs`).
    let given = match a.policy {
        Some(AnyPolicy::Heading(p)) => {
            return Err(UsageError(format!(
                "--policy {}: a 3D foot placement policy, for `pmb steps --3d --vz V`",
                p.as_str()
            ))
            .into());
        }
        Some(AnyPolicy::Planar(p)) => Some(p),
        None => None,
    };
    let plan = plan_of(a)?;
    let policies: Vec<Policy> = if a.compare {
        COMPARED.to_vec()
    } else {
        vec![given.unwrap_or(Policy::Symmetric)]
    };
    if let Some(v) = a.target_speed {
        if !(policies.len() == 1 && policies[0].is_deadbeat()) {
            return Err(UsageError(
                "--target-vx: only for --policy deadbeat or deadbeat-seen (the other policies hold the start gait's attack angle and plan no target)".into(),
            )
            .into());
        }
        if v <= 0.0 {
            return Err(UsageError(format!(
                "--target-vx must be a positive number of m/s, got {}",
                Num(v)
            ))
            .into());
        }
    }
    let named = a.family.resolve(catalog)?;
    let mut families = Vec::new();
    for &p in &policies {
        let family = match (a.compare, p) {
            (true, Policy::Slip) => parse_family("slip", catalog)?,
            (true, Policy::Deadbeat) => crate::catalog::takeoff_quintic(),
            _ => family_for(p, given.is_some(), named.clone(), catalog)?,
        };
        if p.is_deadbeat() && !a.params.is_empty() {
            return Err(UsageError(
                "--param: the deadbeat policy's take-off quintic has its take-off velocity set by the target and its angle solved".into(),
            )
            .into());
        }
        families.push(family);
    }
    let format = match a.out {
        Some(_) => a.figures.checked()?,
        None => a.figures.format,
    };
    if let Some(dir) = &a.out {
        prepare_out(dir, format)?;
    }
    let mut runs = Vec::new();
    for (&p, family) in policies.iter().zip(&families) {
        p.check().map_err(steps_failure)?;
        // SLIP beside a path family under --compare: --method applies to the path family.
        let tol = if !family.kind().has_path() {
            TolArgs {
                method: None,
                ..a.tol.clone()
            }
        } else {
            a.tol.clone()
        };
        let params: &[String] = if p.is_deadbeat() { &[] } else { &a.params };
        let s = setup(family.clone(), &a.touchdown, &a.model, &tol, params)?;
        let (run, target) = if p.is_deadbeat() {
            let target = deadbeat_target(a, &s)?;
            let run = study::run_deadbeat(p, &s.touchdown, &target, &plan, &s.model, &s.options)
                .map_err(steps_failure)?;
            (run, Some(target))
        } else {
            let run = study::run(
                family,
                p,
                &s.touchdown,
                &plan,
                &s.model,
                &s.params,
                &s.options,
            )
            .map_err(steps_failure)?;
            (run, None)
        };
        runs.push((family.clone(), s, run, target));
    }
    let pairs: Vec<(FamilyRef, StepsRun)> = runs
        .iter()
        .map(|(f, _, r, _)| (f.clone(), r.clone()))
        .collect();
    if let Some(dir) = &a.out {
        let csv = dir.join("steps.csv");
        write_atomic(&csv, study::steps_csv(&pairs).as_bytes())
            .map_err(|e| io_failure(&csv, &e))?;
        let svg = study::apex_svg(&pairs, "").map_err(|e| Failure {
            kind: "plot-failed".into(),
            message: format!("apex.svg: {e:?}"),
            t_s: None,
        })?;
        // An earlier run's apex figure in the other format would pass for this run's.
        super::output::remove_other_formats(dir, &FILES, format)?;
        super::output::write_figure_file(dir, FILES[1], &svg, format)?;
    }
    let values: Vec<Value> = runs
        .iter()
        .map(|(f, s, r, t)| run_value(f, s, r, &plan, t.as_ref()))
        .collect();
    let v = if a.compare {
        json!({ "runs": values })
    } else {
        values.into_iter().next().unwrap_or(Value::Null)
    };
    let mut text = String::new();
    for (f, s, r, t) in &runs {
        text.push_str(&run_table(f, s, r, &plan, t.as_ref()));
    }
    Ok((v, text))
}
