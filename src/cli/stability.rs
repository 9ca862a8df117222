//! `pmb stability`: the Floquet multipliers of a policy's apex return map at the periodic
//! gait (docs/model.md "Running many steps"), by central differences.

use super::output::Fix;
use clap::Args;
use serde_json::{Value, json};

use super::args::{ModelArgs, TolArgs, TouchDownArgs};
use super::error::CliError;
use super::gait::{Setup, setup};
use super::output::num;
use super::steps::{AnyPolicy, family_for, parse_any_policy, steps_failure};
use crate::catalog::Catalog;
use crate::studies::family::FamilyRef;
use crate::studies::space_steps::{lateral_gait, takeoff_horizontal};
use crate::studies::steps as study;
use pmb_core::numfmt::Num;
use pmb_core::space::{HeadingPolicy, HeadingStability, heading_stability};
use pmb_core::steps::{Policy, Stability};

#[derive(Args, Debug)]
pub struct StabilityArgs {
    #[command(flatten)]
    pub family: super::family_file::PolicyFamilyArgs,
    /// symmetric (default for a path family), slip (default for --family slip), or deadbeat
    /// (default for --family takeoff-quintic; every stance a take-off quintic aimed back at
    /// the periodic gait's apex).
    /// With --3d: world (the periodic foot azimuth fixed in the world frame, the default),
    /// heading (relative to the current heading) or lateral-deadbeat (solved each step for the
    /// periodic lateral take-off).
    #[arg(long, value_name = "POLICY", value_parser = parse_any_policy)]
    pub policy: Option<AnyPolicy>,
    /// The heading stability of straight running on alternating feet in 3D (docs/model.md
    /// "The stance in 3D") at the periodic gait with lateral touch-down velocity --vz; the
    /// family defaults to tuned-quartic.
    #[arg(long = "3d")]
    pub three_d: bool,
    /// With --3d: the periodic gait's lateral touch-down velocity, m/s (not 0).
    #[arg(long, value_name = "V", requires = "three_d", value_parser = super::args::finite, allow_hyphen_values = true)]
    pub vz: Option<f64>,
    #[command(flatten)]
    pub touchdown: TouchDownArgs,
    /// A free design parameter of the family, NAME=VALUE (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub params: Vec<String>,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub tol: TolArgs,
    /// Print one JSON object instead of the readable summary.
    #[arg(long)]
    pub json: bool,
}

/// `"neutral"` when every multiplier is held at 1, else `"stable"` or `"unstable"`.
pub fn verdict(s: &Stability) -> &'static str {
    if s.neutral.len() == s.multipliers.len() {
        "neutral"
    } else if s.stable {
        "stable"
    } else {
        "unstable"
    }
}

/// The JSON of the CLI contract.
pub fn stability_value(family: &FamilyRef, setup: &Setup, s: &Stability) -> Value {
    let td = &setup.touchdown;
    let pair = |z: [f64; 2]| json!([num(z[0]), num(z[1])]);
    json!({
        "policy": s.policy.as_str(),
        "family": family.as_str(),
        "theta0_deg": num(td.theta0.to_degrees()),
        "theta0_source": setup.theta0_source.as_str(),
        "vx0_mps": num(td.vx0),
        "vy0_mps": num(td.vy0),
        "apex": {"height_m": num(s.apex.height_m), "vx_mps": num(s.apex.vx_mps)},
        "state": ["apex_height_m", "apex_vx_mps"],
        "fixed_point_residual": {"height_m": num(s.fixed_point_residual[0]), "vx_mps": num(s.fixed_point_residual[1])},
        "method": "central differences at steps delta and delta/2 (delta = cbrt(rtol) times max(1, |value|)); the delta/2 Jacobian is reported, the change between the two is the error estimate",
        "delta": {"height_m": num(s.delta[0]), "vx_mps": num(s.delta[1])},
        "jacobian": [pair(s.jacobian[0]), pair(s.jacobian[1])],
        "jacobian_error": num(s.jacobian_error),
        "multipliers": [pair(s.multipliers[0]), pair(s.multipliers[1])],
        "moduli": s.multipliers.iter().map(|z| num(z[0].hypot(z[1]))).collect::<Vec<_>>(),
        "multiplier_error": num(s.multiplier_error),
        "neutral": s.neutral,
        "neutral_tolerance": num(s.neutral_tolerance),
        "neutral_reason": match s.policy {
            Policy::Slip => "energy conservation holds one multiplier at 1",
            Policy::Symmetric => "the mirrored stance returns the touch-down speed and vx: apex height and vx are both conserved",
            Policy::Deadbeat | Policy::DeadbeatSeen => "none: every stance is planned back to the periodic gait's apex, so the map is constant near it and both multipliers are 0 to the error estimate",
        },
        "stable": s.stable,
        "verdict": verdict(s),
        "rtol": num(setup.options.stance.rtol),
        "model": super::output::model_value(&setup.model),
    })
}

/// Magnitudes below this are shown as a bound in the readable table (the JSON keeps them):
/// they are round-off of the solves at any rtol the CLI accepts (the deadbeat map's entries
/// come out near 1e-12), so their digits would change with the planner's arithmetic.
const SHOWN_FLOOR: f64 = 1e-9;

/// A number with 6 decimals, in exponent form below 1e-4, or `~0` below [`SHOWN_FLOOR`].
fn f6(v: f64) -> String {
    if v != 0.0 && v.abs() < SHOWN_FLOOR {
        "~0".into()
    } else if v != 0.0 && v.abs() < 1e-4 {
        format!("{v:.3e}")
    } else {
        format!("{v:.6}")
    }
}

/// An error estimate with one digit, or `< 1e-9` (see [`SHOWN_FLOOR`]).
fn error_bound(e: f64) -> String {
    if e < SHOWN_FLOOR {
        format!("< {SHOWN_FLOOR:e}")
    } else {
        format!("<= {e:.1e}")
    }
}

/// The readable summary, with units.
pub fn stability_table(family: &FamilyRef, setup: &Setup, s: &Stability) -> String {
    let td = &setup.touchdown;
    let mut t = String::new();
    let mut row = |label: &str, value: String| t.push_str(&format!("  {label:<28} {value}\n"));
    row(
        "policy",
        format!("{} ({})", s.policy.as_str(), family.as_str()),
    );
    row(
        "attack angle theta0",
        format!(
            "{} deg ({})",
            Fix(td.theta0.to_degrees(), 4),
            setup.theta0_source.as_str(),
        ),
    );
    row(
        "periodic gait",
        format!(
            "touch-down vx0 = {} m/s, vy0 = {} m/s; apex {} m, {} m/s",
            Num(td.vx0),
            Num(td.vy0),
            Fix(s.apex.height_m, 6),
            Fix(s.apex.vx_mps, 6),
        ),
    );
    let tiny = |v: f64| v != 0.0 && v.abs() < SHOWN_FLOOR;
    // An entry below the floor, exact zeros included (a difference of two equal gaits is 0
    // or round-off, by chance), is `~0`.
    let entry = |v: f64| {
        if v.abs() < SHOWN_FLOOR {
            "~0".to_string()
        } else {
            f6(v)
        }
    };
    row(
        "apex map J = d(h', vx')/d(h, vx)",
        format!(
            "[[{}, {} s], [{} 1/s, {}]]{}",
            entry(s.jacobian[0][0]),
            entry(s.jacobian[0][1]),
            entry(s.jacobian[1][0]),
            entry(s.jacobian[1][1]),
            if s.jacobian.iter().flatten().any(|&v| v.abs() < SHOWN_FLOOR) {
                format!(" (~0: |.| < {SHOWN_FLOOR:e})")
            } else {
                String::new()
            }
        ),
    );
    row(
        "central differences",
        format!(
            "steps {:.3e} m, {:.3e} m/s and their halves; J error {}",
            s.delta[0],
            s.delta[1],
            error_bound(s.jacobian_error)
        ),
    );
    for (i, z) in s.multipliers.iter().enumerate() {
        let tag = if s.neutral.contains(&i) {
            " (neutral: held at 1 by a conserved quantity)"
        } else {
            ""
        };
        let modulus = z[0].hypot(z[1]);
        let value = if tiny(modulus) {
            format!("|.| < {SHOWN_FLOOR:e} (0 to round-off){tag}")
        } else {
            format!(
                "{} {} {} i, |.| = {}{tag}",
                f6(z[0]),
                if z[1] < 0.0 { '-' } else { '+' },
                f6(z[1].abs()),
                f6(modulus)
            )
        };
        row(&format!("multiplier {}", i + 1), value);
    }
    row(
        "multiplier error",
        format!("{} (estimated)", error_bound(s.multiplier_error)),
    );
    row("verdict", verdict(s).to_string());
    row(
        "integration tolerance",
        format!("rtol = atol = {:e}", setup.options.stance.rtol),
    );
    t
}

pub fn run(a: StabilityArgs, catalog: &Catalog) -> Result<(), CliError> {
    let (value, table) = outputs(&a, catalog)?;
    if a.json {
        super::io::out_line(&value.to_string())
    } else {
        super::io::out(&table)
    }
}

/// The command's JSON value and its readable table (shared with the embedded API).
pub fn outputs(a: &StabilityArgs, catalog: &Catalog) -> Result<(Value, String), CliError> {
    if a.three_d {
        return outputs_3d(a, catalog);
    }
    let given = match a.policy {
        Some(AnyPolicy::Heading(p)) => {
            return Err(super::error::UsageError(format!(
                "--policy {}: a 3D foot placement policy, for `pmb stability --3d --vz V`",
                p.as_str()
            ))
            .into());
        }
        Some(AnyPolicy::Planar(p)) => Some(p),
        None => None,
    };
    let named = a.family.resolve(catalog)?;
    let policy = match (given, &named) {
        (Some(p), _) => p,
        (None, Some(f)) => f.kind().default_policy(),
        (None, None) => Policy::Symmetric,
    };
    if policy == Policy::DeadbeatSeen {
        return Err(super::error::UsageError(
            "--policy deadbeat-seen: the apex map is taken on level ground, where the policy that sees the ground is the deadbeat policy; give --policy deadbeat".into(),
        )
        .into());
    }
    let family = family_for(policy, given.is_some(), named, catalog)?;
    if policy == Policy::Deadbeat && !a.params.is_empty() {
        return Err(super::error::UsageError(
            "--param: the deadbeat policy's take-off quintic has its take-off velocity set by the periodic gait and its angle solved".into(),
        )
        .into());
    }
    policy.check().map_err(steps_failure)?;
    let s = setup(family.clone(), &a.touchdown, &a.model, &a.tol, &a.params)?;
    let result = study::stability(
        &family,
        policy,
        &s.touchdown,
        &s.model,
        &s.params,
        &s.options,
    )
    .map_err(steps_failure)?;
    Ok((
        stability_value(&family, &s, &result),
        stability_table(&family, &s, &result),
    ))
}

/// `pmb stability --3d`: the heading multiplier of a foot placement policy at the periodic
/// alternating gait (docs/model.md "The stance in 3D"), with the two multipliers held at 1 by
/// the kept apex height and horizontal speed.
fn outputs_3d(a: &StabilityArgs, catalog: &Catalog) -> Result<(Value, String), CliError> {
    let usage = |m: String| CliError::from(super::error::UsageError(m));
    let policy = match a.policy {
        None => HeadingPolicy::World,
        Some(AnyPolicy::Heading(p)) => p,
        Some(AnyPolicy::Planar(p)) => {
            return Err(usage(format!(
                "--policy {} is a planar policy; with --3d: world, heading, lateral-deadbeat",
                p.as_str()
            )));
        }
    };
    let vz = match a.vz {
        Some(v) if v != 0.0 => v,
        _ => {
            return Err(usage(
                "--3d needs the periodic gait's lateral velocity --vz V, not 0 (at 0 it is the planar gait, whose heading has no lateral motion to correct)".into(),
            ));
        }
    };
    let named = a.family.resolve(catalog)?;
    let family = match named {
        Some(f) => f,
        None => super::gait::parse_family("tuned-quartic", catalog)?,
    };
    let name = family.as_str();
    if !family.plans_in_3d() {
        return Err(usage(format!(
            "--3d: family {name} does not plan in 3D (only path families whose stance ends at the mirror point do; there is no 3D SLIP)"
        )));
    }
    let s = setup(family.clone(), &a.touchdown, &a.model, &a.tol, &a.params)?;
    let mut ws = pmb_core::Workspace::new();
    let step = pmb_core::GaitOptions {
        verify: false,
        landing_required: false,
        ..s.options
    };
    let result = heading_stability(policy, s.touchdown.vx0, vz, |vx, vz, phi| {
        let (theta0, vy) = (s.touchdown.theta0, s.touchdown.vy0);
        let g = lateral_gait(
            &family,
            &s.model,
            &s.params,
            &step,
            theta0,
            (vx, vy, vz),
            phi,
            &mut ws,
        )?;
        Ok::<_, pmb_core::GaitError>(takeoff_horizontal(&g))
    })
    .map_err(pmb_core::GaitError::from)
    .map_err(super::error::Failure::from)?;
    let view = Heading3d::of(&result);
    Ok((
        heading_value(&family, &s, vz, &result, &view),
        heading_table(&family, &s, vz, &result, &view),
    ))
}

/// The folded map's three multipliers, modulus-descending, and what the verdict reads off them.
struct Heading3d {
    /// `[re, im]` of the heading multiplier and the two 1s.
    multipliers: Vec<[f64; 2]>,
    /// The indices of the 1s.
    neutral: Vec<usize>,
    stable: bool,
    verdict: &'static str,
}

impl Heading3d {
    fn of(r: &HeadingStability) -> Heading3d {
        let m = r.multiplier;
        let first = m.abs() >= 1.0;
        let multipliers = if first {
            vec![[m, 0.0], [1.0, 0.0], [1.0, 0.0]]
        } else {
            vec![[1.0, 0.0], [1.0, 0.0], [m, 0.0]]
        };
        let neutral = if first { vec![1, 2] } else { vec![0, 1] };
        // On the unit circle to the error estimate (at least 1e-6): neutral, not stable.
        let tol = r.multiplier_error.max(1e-6);
        let on_circle = (m.abs() - 1.0).abs() <= tol;
        let stable = m.abs() < 1.0 - tol;
        Heading3d {
            multipliers,
            neutral,
            stable,
            verdict: if on_circle {
                "neutral"
            } else if stable {
                "stable"
            } else {
                "unstable"
            },
        }
    }
}

fn heading_value(
    family: &FamilyRef,
    setup: &Setup,
    vz: f64,
    r: &HeadingStability,
    v: &Heading3d,
) -> Value {
    let td = &setup.touchdown;
    json!({
        "policy": r.policy.as_str(),
        "family": family.as_str(),
        "theta0_deg": num(td.theta0.to_degrees()),
        "theta0_source": setup.theta0_source.as_str(),
        "vx0_mps": num(td.vx0),
        "vy0_mps": num(td.vy0),
        "vz0_mps": num(vz),
        "foot_azimuth_deg": num(r.foot_azimuth.to_degrees()),
        "heading_deg": num(r.heading.to_degrees()),
        "state": ["heading_rad", "apex_height_m", "horizontal_speed_mps"],
        "method": "the step folded by the mirror z -> -z, d alpha'/d alpha by central differences at delta and delta/2 and Richardson's extrapolation; the change from the delta/2 difference is the error estimate",
        "delta_rad": num(r.delta),
        "fixed_point_residual_rad": num(r.fixed_point_residual),
        "multipliers": v.multipliers.iter().map(|z| json!([num(z[0]), num(z[1])])).collect::<Vec<_>>(),
        "moduli": v.multipliers.iter().map(|z| num(z[0].hypot(z[1]))).collect::<Vec<_>>(),
        "multiplier_error": num(r.multiplier_error),
        "neutral": v.neutral,
        "neutral_reason": "symmetric stances keep the apex height and the horizontal speed: two multipliers are 1",
        "stable": v.stable,
        "verdict": v.verdict,
        "stances": r.stances,
        "rtol": num(setup.options.stance.rtol),
        "model": super::output::model_value(&setup.model),
    })
}

fn heading_table(
    family: &FamilyRef,
    setup: &Setup,
    vz: f64,
    r: &HeadingStability,
    v: &Heading3d,
) -> String {
    let td = &setup.touchdown;
    let mut t = String::new();
    let mut row = |label: &str, value: String| t.push_str(&format!("  {label:<28} {value}\n"));
    row(
        "policy (3D)",
        format!("{} ({})", r.policy.as_str(), family.as_str()),
    );
    row(
        "attack angle theta0",
        format!(
            "{} deg ({})",
            Fix(td.theta0.to_degrees(), 4),
            setup.theta0_source.as_str(),
        ),
    );
    row(
        "periodic alternating gait",
        format!(
            "touch-down vx0 = {} m/s, vy0 = {} m/s, vz0 = {} m/s; foot azimuth {} deg",
            Num(td.vx0),
            Num(td.vy0),
            Num(vz),
            Fix(r.foot_azimuth.to_degrees(), 4)
        ),
    );
    row(
        "heading multiplier",
        format!(
            "d alpha'/d alpha = {} (error {}; Richardson on steps {:.0e} rad and half)",
            f6(r.multiplier),
            error_bound(r.multiplier_error),
            r.delta
        ),
    );
    row(
        "neutral multipliers",
        "1, 1 (apex height and horizontal speed kept by symmetric stances)".into(),
    );
    row("verdict", v.verdict.to_string());
    row(
        "integration tolerance",
        format!("rtol = atol = {:e}", setup.options.stance.rtol),
    );
    t
}
