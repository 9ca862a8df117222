//! `pmb gait`: one planned, verified, measured step.

use clap::Args;
use std::path::PathBuf;

use super::args::{
    LegArgs, ModelArgs, SpaceArgs, SpaceAsked, TolArgs, TouchDownArgs, family_params, touchdown,
};
use super::error::{CliError, UsageError};
use super::output::{
    add_takeoff_fields, gait_table, gait_value, series_csv, takeoff_table, write_atomic,
};
use crate::catalog::Catalog;
// Kept at their old paths (`gait::Theta0Source`, `gait::parse_family`): moved down to the
// files that need them, so output.rs and family_file.rs need nothing of this one.
pub use super::args::Theta0Source;
pub use super::family_file::parse_family;
use crate::studies::family::FamilyRef;
use pmb_core::gait::{Gait, GaitOptions};
use pmb_core::stance::{Sampling, Workspace};
use pmb_core::{Model, TouchDown};

#[derive(Args, Debug)]
pub struct GaitArgs {
    #[command(flatten)]
    pub family: super::family_file::FamilyArgs,
    #[command(flatten)]
    pub touchdown: TouchDownArgs,
    /// A free design parameter of the family, NAME=VALUE (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub params: Vec<String>,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub leg: LegArgs,
    #[command(flatten)]
    pub space: SpaceArgs,
    #[command(flatten)]
    pub tol: TolArgs,
    /// Write the stance time series (t, x, y, xd, yd, F, Fx, Fy, power, and the knee's
    /// angle, torque, speed, power and the motor's torque and speed) to this CSV file (`-`:
    /// to standard output, and the gait's table or JSON to standard error).
    #[arg(long, value_name = "FILE.csv")]
    pub series: Option<PathBuf>,
    /// Sample the series every DT seconds instead of at the integrator's steps.
    #[arg(long, value_name = "DT", requires = "series", value_parser = super::args::finite, allow_hyphen_values = true)]
    pub series_dt: Option<f64>,
    /// Print one JSON object instead of the readable table.
    #[arg(long)]
    pub json: bool,
    /// The attack angle of the next touch-down, where this step's flight lands, deg (default:
    /// this touch-down's). A stance whose flight cannot come down at it is still reported,
    /// with `landing` saying why and the step's length, flight time and COT null.
    #[arg(long, value_name = "DEG", value_parser = super::args::finite, allow_hyphen_values = true)]
    pub next_theta0_deg: Option<f64>,
    /// takeoff-quintic only: the horizontal take-off velocity to reach, m/s (default: vx0).
    #[arg(long, value_name = "V", value_parser = super::args::finite, allow_hyphen_values = true)]
    pub takeoff_vx: Option<f64>,
    /// takeoff-quintic only: the vertical take-off velocity, m/s, positive = upward (default:
    /// -vy0, the mirror image of the touch-down).
    #[arg(long, value_name = "V", value_parser = super::args::finite, allow_hyphen_values = true)]
    pub takeoff_vy: Option<f64>,
}

/// The finest `--series-dt`, s: a stance lasts well under a second, so at most about a
/// million rows (a typo such as `1e-12` would otherwise fill the memory).
pub const SERIES_DT_MIN: f64 = 1e-6;
/// The coarsest `--series-dt`, s.
pub const SERIES_DT_MAX: f64 = 1.0;

/// Everything a gait computation needs, resolved and validated from the arguments.
pub struct Setup {
    pub family: FamilyRef,
    pub touchdown: TouchDown,
    pub theta0_source: Theta0Source,
    pub model: Model,
    pub params: Vec<f64>,
    pub options: GaitOptions,
}

/// Validates the arguments, then finds the SLIP periodic attack angle when none is given.
pub fn setup(
    family: FamilyRef,
    td: &TouchDownArgs,
    model: &ModelArgs,
    tol: &TolArgs,
    params: &[String],
) -> Result<Setup, CliError> {
    let (vx, vy) = td.velocity()?;
    let model = model.model()?;
    let rtol = tol.rtol()?;
    let (names, defaults) = family.params();
    let params = family_params(family.as_str(), names, defaults, params)?;
    let theta0 = td.theta0()?;
    let options = GaitOptions {
        planner: tol.planner_for(&family)?,
        ..GaitOptions::new(rtol)
    };
    let (theta0, theta0_source) = match theta0 {
        Some(t) => (t, Theta0Source::Given),
        None => (
            pmb_core::slip::periodic_attack_angle(vx, vy, &model, &options.stance).map_err(
                |e| {
                    let mut f = super::error::Failure::from(pmb_core::gait::GaitError::from(e));
                    if f.kind == "step-budget-exhausted" {
                        f.message.push_str(
                            " while finding the SLIP's periodic attack angle (the default): give --theta0-deg",
                        );
                    }
                    if f.kind == "no-periodic-gait" {
                        f.message.push_str(
                            " (the default attack angle is the SLIP's periodic one: give --theta0-deg)",
                        );
                    }
                    f
                },
            )?,
            Theta0Source::SlipPeriodic,
        ),
    };
    Ok(Setup {
        family,
        touchdown: touchdown(theta0, vx, vy, &model)?,
        theta0_source,
        model,
        params,
        options,
    })
}

impl Setup {
    /// What `pmb gait` (and `pmb.gait`) reports beyond the stance: the landing and the leg are
    /// said, not failures, unless the leg was given (then it is a limit: exit 1 if it cannot
    /// carry the stance).
    pub fn as_asked(&mut self, leg: &LegArgs) -> Result<(), UsageError> {
        self.options.landing_required = false;
        self.options.leg = Some(leg.leg()?);
        self.options.leg_required = leg.given();
        Ok(())
    }

    pub fn gait(&self, ws: &mut Workspace) -> Result<Gait, CliError> {
        Ok(self.family.gait(
            &self.touchdown,
            &self.model,
            &self.params,
            &self.options,
            ws,
        )?)
    }
}

/// The series' sampling for `--series-dt`: the integrator's steps without it, else every `dt`
/// seconds with `dt` in [[`SERIES_DT_MIN`], [`SERIES_DT_MAX`]] (a usage error outside).
pub fn series_sampling(dt: Option<f64>) -> Result<Sampling, CliError> {
    match dt {
        None => Ok(Sampling::Steps),
        Some(dt) if (SERIES_DT_MIN..=SERIES_DT_MAX).contains(&dt) => Ok(Sampling::Spacing(dt)),
        Some(dt) => Err(UsageError(format!(
            "--series-dt must lie in [{SERIES_DT_MIN:e}, {SERIES_DT_MAX}] s, got {}",
            pmb_core::numfmt::Num(dt)
        ))
        .into()),
    }
}

/// The gait `pmb gait` plans for these arguments, set up as asked (the family, the take-off
/// quintic's targets, the landing, the leg; the series sampling), and whether it is the
/// take-off quintic (whose take-off fields the output adds). Shared with the embedded API.
pub fn asked(a: &GaitArgs, catalog: &Catalog) -> Result<(Setup, bool), CliError> {
    let family = a.family.resolve(catalog)?;
    // The built-in handle (theta1 solved), not a declared family of the same name: a
    // `--family-file` take-off quintic takes theta1, vx1, vy1 as `--param`s.
    let takeoff = family.kind() == crate::studies::family::FamilyKind::TakeoffSolved;
    takeoff_flags(a, &family, takeoff)?;
    let sampling = series_sampling(a.series_dt)?;
    let mut s = setup(family, &a.touchdown, &a.model, &a.tol, &a.params)?;
    if takeoff {
        // The target take-off velocity, by default the mirror image of the touch-down's.
        let td = &s.touchdown;
        s.params = vec![
            a.takeoff_vx.unwrap_or(td.vx0),
            a.takeoff_vy.unwrap_or(-td.vy0),
        ];
    }
    s.options.series = a.series.as_ref().map(|_| sampling);
    s.options.next_theta0 = next_theta0(a.next_theta0_deg)?;
    s.as_asked(&a.leg)?;
    if let Some(space) = a.space.asked(&s.family)? {
        s.in_3d(space)?;
    }
    Ok((s, takeoff))
}

impl Setup {
    /// Plans the stance in 3D as asked: with the foot azimuth given, or solved for straight
    /// running on alternating feet (each trial stance unverified; the reported one verified as
    /// asked).
    pub fn in_3d(&mut self, space: SpaceAsked) -> Result<(), CliError> {
        use pmb_core::space::{Lateral, periodic_azimuth_by};
        let foot_azimuth = match space.foot_azimuth {
            Some(phi) => phi,
            None => {
                let mut trial = GaitOptions {
                    verify: false,
                    series: None,
                    leg: None,
                    landing_required: false,
                    ..self.options
                };
                let mut ws = Workspace::new();
                let found = periodic_azimuth_by(space.vz0, |phi| {
                    trial.lateral = Some(Lateral {
                        vz0: space.vz0,
                        foot_azimuth: phi,
                    });
                    self.family
                        .gait(&self.touchdown, &self.model, &self.params, &trial, &mut ws)
                        .map(|g| g.space.map_or(f64::NAN, |s| s.takeoff.vz))
                })
                .map_err(pmb_core::gait::GaitError::from)
                .map_err(super::error::Failure::from)?;
                found.foot_azimuth
            }
        };
        self.options.lateral = Some(Lateral {
            vz0: space.vz0,
            foot_azimuth,
        });
        Ok(())
    }
}

/// The gait's JSON object: [`gait_value`], and the take-off quintic's fields for it.
pub fn value_as_asked(g: &Gait, s: &Setup, takeoff: bool) -> serde_json::Value {
    let mut v = gait_value(g, s.theta0_source, &s.model);
    if takeoff {
        add_takeoff_fields(&mut v, g);
    }
    v
}

pub fn run(a: GaitArgs, catalog: &Catalog) -> Result<(), CliError> {
    // `--series -`: the CSV is standard output's only content; the gait's table or JSON goes
    // to standard error.
    let to_stdout = a.series.as_deref() == Some(std::path::Path::new("-"));
    if let Some(path) = a.series.as_ref().filter(|_| !to_stdout) {
        super::output::check_writable(path, "--series")?;
    }
    let (s, takeoff) = asked(&a, catalog)?;
    let mut ws = Workspace::new();
    let gait = s.gait(&mut ws)?;
    if to_stdout {
        super::io::out(&series_csv(&gait))?;
    } else if let Some(path) = &a.series {
        // After the work: exit 1 with the io-error object (2 means nothing was computed).
        write_atomic(path, series_csv(&gait).as_bytes())
            .map_err(|e| super::output::io_failure(path, &e))?;
    }
    let text = if a.json {
        format!("{}\n", value_as_asked(&gait, &s, takeoff))
    } else {
        let mut text = gait_table(&gait, s.theta0_source, &s.model);
        if takeoff {
            text.push_str(&takeoff_table(&gait));
        }
        text
    };
    if to_stdout {
        super::io::err_line(text.trim_end_matches('\n'));
    } else {
        super::io::out(&text)?;
    }
    Ok(())
}

/// `--next-theta0-deg` in radians, in (0, 90) deg.
pub fn next_theta0(deg: Option<f64>) -> Result<Option<f64>, UsageError> {
    match deg {
        Some(d) if !(d > 0.0 && d < 90.0) => Err(UsageError(format!(
            "--next-theta0-deg must lie in (0, 90) deg, got {}",
            pmb_core::numfmt::Num(d)
        ))),
        d => Ok(d.map(f64::to_radians)),
    }
}

/// `--takeoff-vx`/`--takeoff-vy` belong to the take-off quintic, whose take-off velocity they
/// set (then `--param` does not: its `theta1` is solved); every other family takes off at the
/// mirror image of its touch-down.
fn takeoff_flags(a: &GaitArgs, family: &FamilyRef, takeoff: bool) -> Result<(), UsageError> {
    let given = match (a.takeoff_vx, a.takeoff_vy) {
        (Some(_), _) => Some("--takeoff-vx"),
        (None, Some(_)) => Some("--takeoff-vy"),
        (None, None) => None,
    };
    match (takeoff, given) {
        (false, Some(flag)) => Err(UsageError(format!(
            "{flag}: only for --family takeoff-quintic (family {} takes off at the mirror image of its touch-down)",
            family.as_str()
        ))),
        (true, _) if !a.params.is_empty() => Err(UsageError(
            "--param: family takeoff-quintic takes its take-off velocity from --takeoff-vx/--takeoff-vy, and its take-off angle theta1 is solved".into(),
        )),
        (true, _) => match a.takeoff_vx {
            Some(v) if v <= 0.0 => Err(UsageError(format!(
                "--takeoff-vx must be a positive number of m/s, got {}",
                pmb_core::numfmt::Num(v)
            ))),
            _ => Ok(()),
        },
        (false, None) => Ok(()),
    }
}

/// Refuses a family only `pmb gait` runs (the take-off quintic) for another command.
pub fn refuse_gait_only(family: &FamilyRef, command: &str) -> Result<(), UsageError> {
    if family.kind() == crate::studies::family::FamilyKind::TakeoffSolved {
        return Err(UsageError(format!(
            "--family {}: `pmb {command}` does not run it (its take-off angle is solved per step); use `pmb gait --family {}`",
            family.as_str(),
            family.as_str()
        )));
    }
    Ok(())
}
