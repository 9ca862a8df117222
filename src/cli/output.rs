//! What reaches the user: JSON objects, readable tables with units, CSV files written
//! atomically (temporary file, then rename) so an interrupted run leaves no half file.

use serde_json::{Value, json};
use std::path::Path;

use super::args::Theta0Source;
use super::error::{Failure, UsageError};
use pmb_core::Model;
use pmb_core::gait::Gait;
use pmb_core::numfmt::{Dec, Num};

pub use pmb_core::numfmt::Fix;

/// A JSON number, or `null` for a value that is not finite: the studies' one JSON number.
pub(crate) use crate::studies::num;

fn named(pairs: &[(String, f64)]) -> Value {
    Value::Object(pairs.iter().map(|(k, v)| (k.clone(), num(*v))).collect())
}

/// The gait object of the CLI contract (README "Command line").
pub fn gait_value(g: &Gait, source: Theta0Source, model: &Model) -> Value {
    let td = &g.touchdown;
    let mut v = json!({
        "family": g.family,
        "theta0_deg": num(td.theta0.to_degrees()),
        "theta0_source": source.as_str(),
        "vx0_mps": num(td.vx0),
        "vy0_mps": num(td.vy0),
        "speed_mps": num(td.speed()),
        "beta0_deg": num(td.beta0().to_degrees()),
        "start_force_n": num(g.start_force_n),
        "mid_force_n": num(g.mid_force_n),
        "max_force_n": num(g.max_force_n),
        "stance_time_s": num(g.stance_time_s),
        "cot": num(g.cot),
        "work_j": num(g.work_j),
        "step_length_m": num(g.step_length_m),
        "flight_time_s": num(g.flight_time_s),
        "average_speed_mps": num(g.average_speed_mps),
        "humps": g.humps,
        "profile": g.profile.as_str(),
        "peak_power_w": num(g.peak_power_w),
        "max_friction_ratio": num(g.max_friction_ratio),
        "verification_error_m": g.verification_error_m.map_or(Value::Null, num),
        "periodic": g.periodic,
        "rtol": num(g.rtol),
        "method": g.planner.as_str(),
        "spectral_degree": g.spectral_degree,
        "spectral_fallback": g.fallback.map(|f| f.as_str()),
        "landing": g.no_landing.as_ref().map_or(Value::Null, |why| json!({
            "kind": pmb_core::gait::GaitError::from(why.clone()).kind(),
            "message": why.to_string(),
        })),
        "coefficients": named(&g.coefficients),
        "params": named(&g.params),
        "model": model_value(model),
    });
    add_leg_fields(&mut v, g);
    add_space_fields(&mut v, g);
    v
}

/// The model's JSON object, as every command's output carries it.
pub fn model_value(model: &Model) -> Value {
    json!({
        "mass_kg": num(model.mass),
        "leg_length_m": num(model.leg_length),
        "stiffness_n_per_m": num(model.stiffness),
        "gravity_mps2": num(model.gravity),
    })
}

/// A 3D gait's fields (README "Running in 3D"; docs/model.md "The stance in 3D"): the lateral
/// touch-down, the take-off velocity in full, the azimuth swept about the foot (null where the
/// COM passes over it), the closest approach and `h`. `mid_force_n` is then the force at the
/// closest approach and `step_length_m` the COM's horizontal travel between touch-downs.
fn add_space_fields(v: &mut Value, g: &Gait) {
    let (Some(s), Value::Object(o)) = (&g.space, v) else {
        return;
    };
    for (k, x) in [
        ("vz0_mps", num(s.vz0_mps)),
        ("foot_azimuth_deg", num(s.foot_azimuth_rad.to_degrees())),
        ("takeoff_vx_mps", num(s.takeoff.vx)),
        ("takeoff_vy_mps", num(s.takeoff.vy)),
        ("takeoff_vz_mps", num(s.takeoff.vz)),
        (
            "dpsi_deg",
            s.dpsi_rad.map_or(Value::Null, |d| num(d.to_degrees())),
        ),
        ("rho_min_m", num(s.rho_min_m)),
        ("h_m2ps", num(s.h_m2ps)),
        (
            "step_displacement_m",
            json!([num(s.step_displacement_m.0), num(s.step_displacement_m.1)]),
        ),
    ] {
        o.insert(k.into(), x);
    }
}

/// The leg's fields (README "Command line"), on a gait that was asked for its knee: the leg,
/// whether it carries the stance (`leg.infeasible`: why not), and the knee's and motor's
/// maxima (null when it cannot carry it).
fn add_leg_fields(v: &mut Value, g: &Gait) {
    let Some(report) = &g.leg else { return };
    let (leg, k) = (report.leg, report.knee.as_ref().ok());
    let at = |f: fn(&pmb_core::leg::LegMetrics) -> f64| k.map_or(Value::Null, |k| num(f(k)));
    let Value::Object(o) = v else { return };
    o.insert(
        "leg".into(),
        json!({
            "thigh_m": num(leg.thigh_m),
            "shank_m": num(leg.shank_m),
            "gear": num(leg.gear),
            "infeasible": report.knee.as_ref().err().map_or(Value::Null, |why| json!({
                "kind": why.kind(),
                "message": why.to_string(),
            })),
        }),
    );
    o.insert("max_knee_torque_nm".into(), at(|k| k.max_knee_torque_nm));
    o.insert(
        "knee_angle_range_deg".into(),
        k.map_or(Value::Null, |k| {
            json!([
                num(k.knee_angle_min_rad.to_degrees()),
                num(k.knee_angle_max_rad.to_degrees())
            ])
        }),
    );
    o.insert(
        "max_knee_speed_radps".into(),
        at(|k| k.max_knee_speed_radps),
    );
    o.insert("peak_knee_power_w".into(), at(|k| k.peak_knee_power_w));
    o.insert("max_motor_torque_nm".into(), at(|k| k.max_motor_torque_nm));
    o.insert(
        "max_motor_speed_radps".into(),
        at(|k| k.max_motor_speed_radps),
    );
}

/// The take-off quintic's fields (README "Command line"): the solved take-off leg angle, the
/// take-off velocity reached, and the identities of an asymmetric stance.
pub fn add_takeoff_fields(v: &mut Value, g: &Gait) {
    let theta1 = g.takeoff_angle_rad.unwrap_or(f64::NAN);
    if let Value::Object(o) = v {
        for (k, x) in [
            ("theta1_deg", theta1.to_degrees()),
            ("takeoff_vx_mps", g.takeoff.vx),
            ("takeoff_vy_mps", g.takeoff.vy),
            ("signed_work_j", g.signed_work_j),
            ("energy_change_j", g.energy_change_j),
            ("angular_momentum_change", g.angular_momentum_change),
        ] {
            o.insert(k.to_string(), num(x));
        }
    }
}

/// The take-off quintic's readable lines, after [`gait_table`]'s.
pub fn takeoff_table(g: &Gait) -> String {
    let theta1 = g.takeoff_angle_rad.unwrap_or(f64::NAN);
    let mut s = String::new();
    let mut row = |label: &str, value: String| s.push_str(&format!("  {label:<28} {value}\n"));
    row(
        "take-off leg angle theta1",
        format!("{} deg (solved)", Fix(theta1.to_degrees(), 4)),
    );
    row(
        "take-off velocity",
        format!(
            "vx1 {} m/s, vy1 {} m/s",
            Fix(g.takeoff.vx, 4),
            Fix(g.takeoff.vy, 4)
        ),
    );
    row(
        "signed work, energy change",
        format!(
            "{} J, {} J",
            Dec(g.signed_work_j, 4),
            Dec(g.energy_change_j, 4)
        ),
    );
    row(
        "angular momentum change",
        format!(
            "{} kg m^2/s (about the foot)",
            Dec(g.angular_momentum_change, 5)
        ),
    );
    s
}

/// `{"error": {"kind", "message", "t_s"}}`, printed on stdout with `--json`.
pub fn failure_json(f: &Failure) -> String {
    json!({"error": {"kind": f.kind, "message": f.message, "t_s": f.t_s.map_or(Value::Null, num)}})
        .to_string()
}

/// The readable form of one gait, with units and the tolerance that produced it.
pub fn gait_table(g: &Gait, source: Theta0Source, model: &Model) -> String {
    let td = &g.touchdown;
    let mut s = String::new();
    let mut row = |label: &str, value: String| s.push_str(&format!("  {label:<28} {value}\n"));
    row("family", g.family.clone());
    row(
        "attack angle theta0",
        format!(
            "{} deg ({})",
            Fix(td.theta0.to_degrees(), 4),
            source.as_str()
        ),
    );
    row(
        "touch-down velocity",
        format!(
            "vx0 {} m/s, vy0 {} m/s (speed {} m/s, {} deg below horizontal)",
            Fix(td.vx0, 4),
            Fix(td.vy0, 4),
            Fix(td.speed(), 4),
            Fix(td.beta0().to_degrees(), 4)
        ),
    );
    if let Some(sp) = &g.space {
        row(
            "3D: lateral velocity, foot",
            format!(
                "vz0 {} m/s, foot azimuth {} deg",
                Fix(sp.vz0_mps, 4),
                Fix(sp.foot_azimuth_rad.to_degrees(), 4)
            ),
        );
        row(
            "3D: take-off velocity",
            format!(
                "vx {} m/s, vy {} m/s, vz {} m/s",
                Fix(sp.takeoff.vx, 4),
                Fix(sp.takeoff.vy, 4),
                Fix(sp.takeoff.vz, 4)
            ),
        );
        row(
            "3D: about the foot",
            format!(
                "closest {} m, swept {}, h {} m^2/s",
                Dec(sp.rho_min_m, 4),
                sp.dpsi_rad
                    .map_or("undefined (over the foot)".to_string(), |d| format!(
                        "{} deg",
                        Fix(d.to_degrees(), 3)
                    )),
                Fix(sp.h_m2ps, 5)
            ),
        );
    }
    for (k, v) in &g.coefficients {
        row(&format!("coefficient {k}"), format!("{v:.9e}"));
    }
    for (k, v) in &g.params {
        row(&format!("parameter {k}"), format!("{v:.9e}"));
    }
    row("start force", format!("{} N", Dec(g.start_force_n, 2)));
    row("mid-stance force", format!("{} N", Dec(g.mid_force_n, 2)));
    row("max force", format!("{} N", Dec(g.max_force_n, 2)));
    row(
        "force profile",
        format!("{} ({} hump(s))", g.profile.as_str(), g.humps),
    );
    row("stance time", format!("{} s", Dec(g.stance_time_s, 5)));
    match &g.no_landing {
        None => {
            row("flight time", format!("{} s", Dec(g.flight_time_s, 5)));
            row("step length", format!("{} m", Dec(g.step_length_m, 5)));
            row(
                "average speed",
                format!("{} m/s", Dec(g.average_speed_mps, 4)),
            );
        }
        Some(why) => row(
            "landing",
            format!(
                "none: {why} (flight time, step length, average speed and COT need one; --next-theta0-deg sets the landing's attack angle)"
            ),
        ),
    }
    row("work |F rd| over stance", format!("{} J", Dec(g.work_j, 4)));
    if g.no_landing.is_none() {
        row("cost of transport", format!("{}", Dec(g.cot, 5)));
    }
    row("peak leg power", format!("{} W", Dec(g.peak_power_w, 1)));
    row(
        "max friction ratio |Fx/Fy|",
        format!("{}", Dec(g.max_friction_ratio, 4)),
    );
    if let Some(report) = &g.leg {
        let leg = &report.leg;
        row(
            "leg",
            format!(
                "thigh {} m, shank {} m, gear {} (docs/model.md \"A robot's leg and its limits\")",
                Num(leg.thigh_m),
                Num(leg.shank_m),
                Num(leg.gear)
            ),
        );
        match &report.knee {
            Ok(k) => {
                row(
                    "max knee torque",
                    format!(
                        "{} N m at t = {} s",
                        Dec(k.max_knee_torque_nm, 2),
                        Dec(k.max_knee_torque_time_s, 5)
                    ),
                );
                row(
                    "knee angle range",
                    format!(
                        "{} to {} deg (180 = straight)",
                        Dec(k.knee_angle_min_rad.to_degrees(), 3),
                        Dec(k.knee_angle_max_rad.to_degrees(), 3)
                    ),
                );
                row(
                    "max knee speed",
                    format!("{} rad/s", Dec(k.max_knee_speed_radps, 3)),
                );
                row(
                    "peak knee power",
                    format!("{} W", Dec(k.peak_knee_power_w, 1)),
                );
                if leg.gear != 1.0 {
                    row(
                        "motor (after the gear)",
                        format!(
                            "max torque {} N m, max speed {} rad/s",
                            Dec(k.max_motor_torque_nm, 3),
                            Dec(k.max_motor_speed_radps, 2)
                        ),
                    );
                }
            }
            Err(why) => row(
                "knee",
                format!("none: {why} (give --thigh/--shank for a leg that carries it)"),
            ),
        }
    }
    row(
        "verification error",
        match g.verification_error_m {
            Some(e) => format!("{e:.3e} m (max COM distance, forward vs planned)"),
            None => "n/a (SLIP is forward dynamics already)".into(),
        },
    );
    row("periodic", g.periodic.to_string());
    row(
        "model",
        format!(
            "m {} kg, r0 {} m, K {} N/m, g {} m/s^2",
            Num(model.mass),
            Num(model.leg_length),
            Num(model.stiffness),
            Num(model.gravity)
        ),
    );
    row(
        "stance planner",
        match (g.spectral_degree, g.fallback) {
            // In 3D the stance is solved in rho (docs/model.md "Solving the 3D stance in rho").
            (Some(n), _) => format!(
                "spectral in {} (Chebyshev degree {n}), rtol {:e}",
                if g.space.is_some() { "rho" } else { "x" },
                g.rtol
            ),
            (None, Some(why)) => format!(
                "time (DOP853/DOPRI5 with events; the spectral planner handed over: {})",
                why.as_str()
            ),
            (None, None) => "time (DOP853/DOPRI5 with events)".into(),
        },
    );
    row(
        "integration tolerance",
        format!("rtol = atol = {:e}", g.rtol),
    );
    s
}

/// The series' knee columns, after the nine of the stance, when the gait has a leg that
/// carries it.
pub const KNEE_COLUMNS: [&str; 6] = [
    "knee_angle_deg",
    "knee_torque_nm",
    "knee_speed_radps",
    "knee_power_w",
    "motor_torque_nm",
    "motor_speed_radps",
];

/// The knee columns of one series row ([`KNEE_COLUMNS`]), or `None` without a leg that
/// carries the stance.
pub fn knee_row(g: &Gait, r: &pmb_core::stance::SeriesRow) -> Option<[f64; 6]> {
    let report = g.leg.as_ref().filter(|l| l.knee.is_ok())?;
    let (leg, k) = (&report.leg, report.leg.knee_at_row(r));
    Some([
        k.angle_rad.to_degrees(),
        k.torque_nm,
        k.speed_radps,
        k.power_w,
        k.torque_nm / leg.gear,
        k.speed_radps * leg.gear,
    ])
}

/// The stance time series as CSV (SI units in the header), with the knee's columns when the
/// gait has a leg that carries it.
pub fn series_csv(g: &Gait) -> String {
    let mut s = String::from("t_s,x_m,y_m,xd_mps,yd_mps,force_n,fx_n,fy_n,power_w");
    let with_knee = g.leg.as_ref().is_some_and(|l| l.knee.is_ok());
    if g.space.is_some() {
        s.push_str(",z_m,zd_mps,fz_n");
    }
    if with_knee {
        for c in KNEE_COLUMNS {
            s.push(',');
            s.push_str(c);
        }
    }
    s.push('\n');
    for r in g.series.iter().flatten() {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{}",
            csv_num(r.t),
            csv_num(r.x),
            csv_num(r.y),
            csv_num(r.xd),
            csv_num(r.yd),
            csv_num(r.force),
            csv_num(r.fx),
            csv_num(r.fy),
            csv_num(r.power)
        ));
        if g.space.is_some() {
            for v in [r.z, r.zd, r.fz] {
                s.push(',');
                s.push_str(&csv_num(v));
            }
        }
        for v in knee_row(g, r).iter().flatten() {
            s.push(',');
            s.push_str(&csv_num(*v));
        }
        s.push('\n');
    }
    s
}

/// The one CSV number form ([`pmb_core::numfmt::csv_num`]).
pub use pmb_core::numfmt::csv_num;

/// The most bytes of one file name (Linux's `NAME_MAX`, and most file systems').
const NAME_MAX: usize = 255;

/// Refuses, before any work, an output path that is a folder or a read-only file, or whose
/// folder does not exist or is not writable. A symlink is judged by its target; a device, FIFO or socket is written
/// in place (`write_atomic`), so only its folder is not probed.
pub fn check_writable(path: &Path, flag: &str) -> Result<(), UsageError> {
    if path.is_dir() {
        return Err(UsageError(format!(
            "{flag} {}: is a folder (give a file name)",
            path.display()
        )));
    }
    let target = crate::output::resolve(path)
        .map_err(|e| UsageError(format!("{flag} {}: {e}", path.display())))?;
    for p in [path, target.as_path()] {
        let len = p.file_name().map_or(0, |n| n.len());
        if len > NAME_MAX {
            return Err(UsageError(format!(
                "{flag} {}: the file name is {len} bytes, more than the {NAME_MAX}-byte limit of a file name",
                path.display()
            )));
        }
    }
    if crate::output::is_special(&target) {
        return Ok(());
    }
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if let Err(e) = crate::output::check_not_read_only(&target) {
        return Err(UsageError(format!("{flag} {}: {e}", path.display())));
    }
    crate::output::probe_folder(dir).map_err(|e| {
        UsageError(format!(
            "{flag} {}: cannot write there ({e})",
            path.display()
        ))
    })
}

/// Refuses, before any work, an output folder `dir` in which one of the files the command
/// will write (`names`) exists as a folder (nothing would be written over it, and the
/// failure would come after the work) or as a read-only file (not replaced).
pub fn check_outputs(dir: &Path, names: &[&str]) -> Result<(), UsageError> {
    if let Some(p) = names.iter().map(|n| dir.join(n)).find(|p| p.is_dir()) {
        return Err(UsageError(format!(
            "--out {}: {} is a folder where the command writes a file (move it away)",
            dir.display(),
            p.display()
        )));
    }
    check_none_read_only(dir, names)
}

/// Refuses, before any work, an output folder `dir` in which one of `names` is a read-only
/// file (after its symlinks): a command neither replaces nor removes it.
pub fn check_none_read_only(dir: &Path, names: &[&str]) -> Result<(), UsageError> {
    for name in names {
        if let Err(e) = crate::output::resolve(&dir.join(name))
            .and_then(|t| crate::output::check_not_read_only(&t))
        {
            return Err(UsageError(format!("--out {}: {e}", dir.display())));
        }
    }
    Ok(())
}

/// Creates the `--out` folder `dir` if needed and proves `probe` writable in it; none of
/// `names` (the files the command writes there) may exist as a folder.
pub fn prepare_folder(dir: &Path, names: &[&str], probe: &str) -> Result<(), UsageError> {
    check_outputs(dir, names)?;
    if dir.exists() && !dir.is_dir() {
        return Err(UsageError(format!(
            "--out {}: exists and is not a folder",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        UsageError(format!(
            "--out {}: cannot create the folder ({e})",
            dir.display()
        ))
    })?;
    check_writable(&dir.join(probe), "--out")
}

/// `names` (a command's `--out` files, its figures named `NAME.svg`) as written with its
/// figures in `format`: `NAME.png` for png, the other files as they are.
pub fn in_format(names: &[&str], format: Format) -> Vec<String> {
    names
        .iter()
        .map(|n| match n.ends_with(".svg") {
            true => format.file_name(n),
            false => n.to_string(),
        })
        .collect()
}

/// The figures among `names` in the formats other than `format`: what an earlier run in
/// another format left, which a new run removes before it writes, so that no figure of the
/// other format passes for this run's.
pub fn other_formats(names: &[&str], format: Format) -> Vec<String> {
    Format::ALL
        .into_iter()
        .filter(|f| *f != format)
        .flat_map(|f| {
            names
                .iter()
                .filter(|n| n.ends_with(".svg"))
                .map(move |n| f.file_name(n))
        })
        .collect()
}

/// `names` in every format ([`in_format`] of each, once each): a set an earlier run of
/// either format may have left.
pub fn every_format(names: &[&str]) -> Vec<String> {
    let mut all: Vec<String> = Vec::new();
    for f in Format::ALL {
        for n in in_format(names, f) {
            if !all.contains(&n) {
                all.push(n);
            }
        }
    }
    all
}

/// [`prepare_folder`] for a command writing `names` with its figures in `format` (checked:
/// [`FormatArgs::checked`](super::args::FormatArgs::checked)); a read-only figure of the
/// other format, which the run removes ([`remove_other_formats`]), is refused too.
pub fn prepare_figures_folder(
    dir: &Path,
    names: &[&str],
    probe: &str,
    format: Format,
) -> Result<(), UsageError> {
    let other = other_formats(names, format);
    check_none_read_only(dir, &other.iter().map(String::as_str).collect::<Vec<_>>())?;
    let own = in_format(names, format);
    prepare_folder(
        dir,
        &own.iter().map(String::as_str).collect::<Vec<_>>(),
        probe,
    )
}

/// [`write_figure`] as a command reports a failed write: an `io-error` naming the file it was
/// writing (`NAME.svg` or `NAME.png`).
pub fn write_figure_file(
    dir: &Path,
    name: &str,
    svg: &str,
    format: Format,
) -> Result<std::path::PathBuf, Failure> {
    write_figure(dir, name, svg, format)
        .map_err(|e| io_failure(&dir.join(format.file_name(name)), &e))
}

/// Removes the figures of `names` in the formats other than `format` from `dir`
/// ([`other_formats`]; [`remove_old_set`]'s rules), before a command writes its own.
pub fn remove_other_formats(dir: &Path, names: &[&str], format: Format) -> Result<(), Failure> {
    let other = other_formats(names, format);
    remove_old_set(dir, &other.iter().map(String::as_str).collect::<Vec<_>>())
}

/// Removes the regular files `names` of an earlier run from `dir`, before a command writes
/// its new set there: a run killed (or failing) part-way through the writes leaves some new
/// files and none of the old set, never a mix of two runs (README "Files"). A symlink or a
/// special file is left: it is written through, as always.
pub fn remove_old_set(dir: &Path, names: &[&str]) -> Result<(), Failure> {
    for name in names {
        let path = dir.join(name);
        let is_file = std::fs::symlink_metadata(&path).is_ok_and(|m| m.file_type().is_file());
        if is_file && let Err(e) = std::fs::remove_file(&path) {
            return Err(Failure {
                kind: "io-error".into(),
                message: format!("cannot remove the earlier run's {}: {e}", path.display()),
                t_s: None,
            });
        }
    }
    Ok(())
}

/// A file that could not be written after the work: exit 1, kind `io-error`.
pub fn io_failure(path: &Path, e: &std::io::Error) -> Failure {
    Failure {
        kind: "io-error".into(),
        message: format!("cannot write {}: {e}", path.display()),
        t_s: None,
    }
}

pub use crate::output::{Format, write_atomic, write_figure};
