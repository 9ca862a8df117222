//! Straight running on alternating feet in 3D, step after step (docs/model.md "The stance in
//! 3D"): each stance planned by a foot placement policy in the frame folded by the mirror
//! `z -> -z` (so that left and right stances read alike), lateral and forward pushes at given
//! touch-downs, the COM and the footprints tracked in the world for the top view.

use super::family::FamilyRef;
use pmb_core::gait::{Gait, GaitError, GaitOptions};
use pmb_core::space::{HeadingPolicy, Lateral, lateral_takeoff_azimuth, periodic_azimuth_by};
use pmb_core::stance::Workspace;
use pmb_core::{Model, TouchDown};

/// A push at the touch-down of step `step` (from 1): the horizontal velocity changes by
/// `(dvx, dvz)`, m/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Push {
    /// The step whose touch-down is pushed, from 1.
    pub step: usize,
    /// Forward change, m/s.
    pub dvx: f64,
    /// Lateral change, m/s.
    pub dvz: f64,
}

/// One 3D stance of a run, in the world frame (foot of step 1's COM at the origin). SI units,
/// angles in rad.
#[allow(missing_docs)] // the fields' names carry their units
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpaceStep {
    /// Step number, from 1.
    pub step: usize,
    /// `+1`: the periodic gait's first foot side (the foot toward `+z` when `vz* > 0`); `-1`
    /// the other.
    pub side: f64,
    /// Touch-down velocity (after any push), m/s.
    pub vx: f64,
    pub vy: f64,
    pub vz: f64,
    /// `atan2(vz, vx)` at touch-down.
    pub heading: f64,
    /// The foot's azimuth in the world, from `+x` toward `+z`, seen from the COM.
    pub foot_azimuth: f64,
    /// The COM at touch-down and the foot, `(x, z)` in the world, m.
    pub com: (f64, f64),
    pub foot: (f64, f64),
    /// Take-off horizontal velocity, m/s.
    pub takeoff_vx: f64,
    pub takeoff_vz: f64,
    pub max_force_n: f64,
    pub stance_time_s: f64,
    pub work_j: f64,
    pub cot: f64,
}

/// A run: the periodic gait it starts from, its steps, and the failure that ended it early.
#[allow(missing_docs)]
#[derive(Clone, Debug, PartialEq)]
pub struct SpaceRun {
    pub policy: HeadingPolicy,
    /// The periodic alternating gait's lateral touch-down velocity, m/s, and foot azimuth, rad.
    pub vz: f64,
    pub foot_azimuth: f64,
    pub steps: Vec<SpaceStep>,
    /// The step that could not be planned and why.
    pub failure: Option<(usize, GaitError)>,
}

/// One 3D stance of `family` at attack angle `theta0`, touch-down velocity `(vx, vy, vz)` and
/// the foot at azimuth `phi` (rad), with `opts` otherwise (its `lateral` replaced): the stance
/// every 3D study and command steps with.
#[allow(clippy::too_many_arguments)]
pub fn lateral_gait(
    family: &FamilyRef,
    model: &Model,
    params: &[f64],
    opts: &GaitOptions,
    theta0: f64,
    (vx, vy, vz): (f64, f64, f64),
    phi: f64,
    ws: &mut Workspace,
) -> Result<Gait, GaitError> {
    let td = TouchDown::new(theta0, vx, vy, model)?;
    let opts = GaitOptions {
        lateral: Some(Lateral {
            vz0: vz,
            foot_azimuth: phi,
        }),
        ..*opts
    };
    family.gait(&td, model, params, &opts, ws)
}

/// The take-off horizontal velocity `(vx1, vz1)` of a 3D gait, m/s (NaN for a planar one).
pub fn takeoff_horizontal(g: &Gait) -> (f64, f64) {
    g.space
        .map_or((f64::NAN, f64::NAN), |s| (s.takeoff.vx, s.takeoff.vz))
}

/// Runs `n` steps of `family` from the periodic alternating gait at `td` with lateral
/// velocity `vz` (not 0), each stance placed by `policy`, with `pushes` (docs/model.md "The
/// stance in 3D"). The stances are unverified unless `opts.verify`.
#[allow(clippy::too_many_arguments)]
pub fn run_space_steps(
    family: &FamilyRef,
    td: &TouchDown,
    model: &Model,
    params: &[f64],
    opts: &GaitOptions,
    policy: HeadingPolicy,
    vz: f64,
    n: usize,
    pushes: &[Push],
) -> Result<SpaceRun, GaitError> {
    let mut ws = Workspace::new();
    let base = GaitOptions {
        landing_required: true,
        series: None,
        leg: None,
        ..*opts
    };
    // One stance in the folded frame: touch-down velocity (vx, vy, vzf), foot at phif.
    let stance = |vx: f64, vy: f64, vzf: f64, phif: f64, ws: &mut Workspace| {
        lateral_gait(
            family,
            model,
            params,
            &base,
            td.theta0,
            (vx, vy, vzf),
            phif,
            ws,
        )
    };
    let phi_star = periodic_azimuth_by(vz, |phi| {
        stance(td.vx0, td.vy0, vz, phi, &mut ws).map(|g| g.space.map_or(f64::NAN, |s| s.takeoff.vz))
    })?
    .foot_azimuth;
    let alpha_star = vz.atan2(td.vx0);
    let rho0 = model.leg_length * td.theta0.sin();
    let (mut vx, mut vy, mut vzw) = (td.vx0, td.vy0, vz);
    let mut com = (0.0f64, 0.0f64);
    let mut side = 1.0f64;
    let mut steps = Vec::with_capacity(n);
    let mut failure = None;
    for k in 1..=n {
        for p in pushes.iter().filter(|p| p.step == k) {
            vx += p.dvx;
            vzw += p.dvz;
        }
        let vzf = side * vzw;
        let alpha_f = vzf.atan2(vx);
        let phif = match policy {
            HeadingPolicy::World => Ok(phi_star),
            HeadingPolicy::Heading => Ok(phi_star + (alpha_f - alpha_star)),
            HeadingPolicy::LateralDeadbeat => lateral_takeoff_azimuth(vzf, -vz, |phi| {
                stance(vx, vy, vzf, phi, &mut ws)
                    .map(|g| g.space.map_or(f64::NAN, |s| s.takeoff.vz))
            })
            .map_err(GaitError::from),
        };
        let g = match phif.and_then(|phif| stance(vx, vy, vzf, phif, &mut ws).map(|g| (phif, g))) {
            Ok(found) => found,
            Err(e) => {
                failure = Some((k, e));
                break;
            }
        };
        let (phif, g) = g;
        let Some(sp) = g.space else {
            break;
        };
        let phi = side * phif;
        let foot = (com.0 + rho0 * phi.cos(), com.1 + rho0 * phi.sin());
        let to = sp.takeoff;
        let (vx1, vz1) = (to.vx, side * to.vz);
        steps.push(SpaceStep {
            step: k,
            side,
            vx,
            vy,
            vz: vzw,
            heading: vzw.atan2(vx),
            foot_azimuth: phi,
            com,
            foot,
            takeoff_vx: vx1,
            takeoff_vz: vz1,
            max_force_n: g.max_force_n,
            stance_time_s: g.stance_time_s,
            work_j: g.work_j,
            cot: g.cot,
        });
        let tf = g.flight_time_s;
        com = (foot.0 + to.x + vx1 * tf, foot.1 + side * to.z + vz1 * tf);
        vx = vx1;
        vzw = vz1;
        vy = to.vy - model.gravity * tf;
        side = -side;
    }
    Ok(SpaceRun {
        policy,
        vz,
        foot_azimuth: phi_star,
        steps,
        failure,
    })
}
