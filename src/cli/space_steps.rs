//! `pmb steps --3d`: straight running on alternating feet, each foot placed by a policy, with
//! forward and lateral pushes (docs/model.md "The stance in 3D"); a table or JSON, and with
//! `--out` the per-step CSV and a top view of the COM and the footprints.

use serde_json::{Value, json};

use super::error::{CliError, UsageError};
use super::gait::{parse_family, setup};
use super::output::{Fix, io_failure, num, prepare_figures_folder, write_atomic};
use super::steps::{AnyPolicy, StepsArgs};
use crate::catalog::Catalog;
use crate::plot::{LineChart, Series, Shape, line_chart_svg};
use crate::studies::space_steps::{Push, SpaceRun, run_space_steps};
use pmb_core::space::HeadingPolicy;

/// The files `--out` writes (`top_view.png` for `top_view.svg` with `--format png`).
pub const FILES: [&str; 2] = ["steps.csv", "top_view.svg"];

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
    let usage = |m: &str| CliError::from(UsageError(m.to_string()));
    let policy = match a.policy {
        None => HeadingPolicy::World,
        Some(AnyPolicy::Heading(p)) => p,
        Some(AnyPolicy::Planar(p)) => {
            return Err(UsageError(format!(
                "--policy {} is a planar policy; with --3d: world, heading, lateral-deadbeat",
                p.as_str()
            ))
            .into());
        }
    };
    let vz = match a.vz {
        Some(v) if v != 0.0 => v,
        _ => {
            return Err(usage(
                "--3d needs the periodic gait's lateral velocity --vz V, not 0 (at 0 the gait is planar: run `pmb steps` without --3d)",
            ));
        }
    };
    for (given, flag) in [
        (a.compare, "--compare"),
        (a.target_speed.is_some(), "--target-vx"),
        (!a.terrain.is_empty(), "--terrain"),
        (a.stairs.is_some(), "--stairs"),
        (a.terrain_file.is_some(), "--terrain-file"),
    ] {
        if given {
            return Err(UsageError(format!(
                "{flag}: not with --3d (the 3D run is on level ground with the three foot placement policies)"
            ))
            .into());
        }
    }
    let family = match a.family.resolve(catalog)? {
        Some(f) => f,
        None => parse_family("tuned-quartic", catalog)?,
    };
    let name = family.as_str();
    if !family.plans_in_3d() {
        return Err(UsageError(format!(
            "--3d: family {name} does not plan in 3D (only path families whose stance ends at the mirror point do; there is no 3D SLIP)"
        ))
        .into());
    }
    let format = match a.out {
        Some(_) => a.figures.checked()?,
        None => a.figures.format,
    };
    if let Some(dir) = &a.out {
        prepare_figures_folder(dir, &FILES, "steps.csv", format)?;
    }
    let pushes: Vec<Push> = a
        .push
        .iter()
        .map(|&(step, dvx, dvz)| Push {
            step,
            dvx,
            dvz: dvz.unwrap_or(0.0),
        })
        .collect();
    let s = setup(family.clone(), &a.touchdown, &a.model, &a.tol, &a.params)?;
    let opts = pmb_core::GaitOptions {
        verify: false,
        ..s.options
    };
    let run = run_space_steps(
        &family,
        &s.touchdown,
        &s.model,
        &s.params,
        &opts,
        policy,
        vz,
        a.steps,
        &pushes,
    )
    .map_err(super::error::Failure::from)?;
    if let Some(dir) = &a.out {
        let csv = dir.join("steps.csv");
        write_atomic(&csv, steps_csv(&run).as_bytes()).map_err(|e| io_failure(&csv, &e))?;
        let text = top_view(&run, name).map_err(|e| {
            CliError::from(super::error::Failure {
                kind: "plot-failed".into(),
                message: e.to_string(),
                t_s: None,
            })
        })?;
        // An earlier run's top view in the other format would pass for this run's.
        super::output::remove_other_formats(dir, &FILES, format)?;
        super::output::write_figure_file(dir, FILES[1], &text, format)?;
    }
    Ok((run_value(&run, name, &s), run_table(&run, name)))
}

fn run_value(run: &SpaceRun, family: &str, s: &super::gait::Setup) -> Value {
    let steps: Vec<Value> = run
        .steps
        .iter()
        .map(|k| {
            json!({
                "step": k.step,
                "side": if k.side > 0.0 { "first" } else { "second" },
                "vx_mps": num(k.vx),
                "vy_mps": num(k.vy),
                "vz_mps": num(k.vz),
                "heading_deg": num(k.heading.to_degrees()),
                "foot_azimuth_deg": num(k.foot_azimuth.to_degrees()),
                "com_m": [num(k.com.0), num(k.com.1)],
                "foot_m": [num(k.foot.0), num(k.foot.1)],
                "takeoff_vx_mps": num(k.takeoff_vx),
                "takeoff_vz_mps": num(k.takeoff_vz),
                "max_force_n": num(k.max_force_n),
                "stance_time_s": num(k.stance_time_s),
                "work_j": num(k.work_j),
                "cot": num(k.cot),
            })
        })
        .collect();
    json!({
        "policy": run.policy.as_str(),
        "family": family,
        "theta0_deg": num(s.touchdown.theta0.to_degrees()),
        "theta0_source": s.theta0_source.as_str(),
        "vx0_mps": num(s.touchdown.vx0),
        "vy0_mps": num(s.touchdown.vy0),
        "vz0_mps": num(run.vz),
        "periodic_foot_azimuth_deg": num(run.foot_azimuth.to_degrees()),
        "steps": steps,
        "completed": run.failure.is_none(),
        "failure": run.failure.as_ref().map_or(Value::Null, |(k, e)| json!({
            "step": k,
            "kind": e.kind(),
            "message": e.to_string(),
        })),
        "rtol": num(s.options.stance.rtol),
    })
}

fn run_table(run: &SpaceRun, family: &str) -> String {
    let mut t = format!(
        "  3D steps: policy {} ({family}), periodic gait vz0 {} m/s, foot azimuth {} deg\n",
        run.policy.as_str(),
        Fix(run.vz, 4),
        Fix(run.foot_azimuth.to_degrees(), 4)
    );
    t.push_str("  step  side    vx m/s   vz m/s  heading deg  foot deg  max force N  stance s\n");
    for k in &run.steps {
        t.push_str(&format!(
            "  {:>4}  {:<6} {:>8} {:>8} {:>12} {:>9} {:>12} {:>9}\n",
            k.step,
            if k.side > 0.0 { "first" } else { "second" },
            Fix(k.vx, 4),
            Fix(k.vz, 4),
            Fix(k.heading.to_degrees(), 3),
            Fix(k.foot_azimuth.to_degrees(), 3),
            Fix(k.max_force_n, 1),
            Fix(k.stance_time_s, 4),
        ));
    }
    match &run.failure {
        None => t.push_str(&format!("  completed {} steps\n", run.steps.len())),
        Some((k, e)) => t.push_str(&format!("  failed at step {k}: {} ({e})\n", e.kind())),
    }
    t
}

fn steps_csv(run: &SpaceRun) -> String {
    let c = super::output::csv_num;
    let mut s = String::from(
        "step,side,vx_mps,vy_mps,vz_mps,heading_deg,foot_azimuth_deg,com_x_m,com_z_m,foot_x_m,foot_z_m,takeoff_vx_mps,takeoff_vz_mps,max_force_n,stance_time_s,work_j,cot\n",
    );
    for k in &run.steps {
        let row = [
            k.vx,
            k.vy,
            k.vz,
            k.heading.to_degrees(),
            k.foot_azimuth.to_degrees(),
            k.com.0,
            k.com.1,
            k.foot.0,
            k.foot.1,
            k.takeoff_vx,
            k.takeoff_vz,
            k.max_force_n,
            k.stance_time_s,
            k.work_j,
            k.cot,
        ];
        s.push_str(&format!("{},{}", k.step, k.side));
        for v in row {
            s.push(',');
            s.push_str(&c(v));
        }
        s.push('\n');
    }
    s
}

/// The top view: the COM at each touch-down and the footprints, `z` against `x`.
fn top_view(run: &SpaceRun, family: &str) -> Result<String, crate::plot::PlotError> {
    let com: Vec<(f64, f64)> = run.steps.iter().map(|k| k.com).collect();
    let feet: Vec<(f64, f64)> = run.steps.iter().map(|k| k.foot).collect();
    let chart = LineChart::new(
        format!(
            "Top view, {} policy ({family}, vz* {} m/s)",
            run.policy.as_str(),
            Fix(run.vz, 2)
        ),
        "forward x, m",
        "lateral z, m",
    )
    .with_series(Series::new("COM at touch-down", com).with_marker(Shape::Circle))
    .with_series(Series::new("footprints (alternating)", feet).with_marker(Shape::Square))
    .distinguish();
    line_chart_svg(&chart, 900, 420)
}
