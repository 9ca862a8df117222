//! The 3D stance against independent computations (docs/model.md "The stance in 3D"): the
//! planar pipeline at `vz0 = 0`, `phi0 = 0`; the radial equation in `(rho, psi)` integrated
//! separately; the conservation of `h`, the stance's reflection symmetry and the periodic
//! azimuth's take-off.

use super::*;
use crate::gait::{GaitOptions, Planner, pmb_gait};
use crate::handwritten::{HandCircle, HandFreeSextic, HandTunedQuartic};
use crate::integrate::{EventSpec, RungeKutta, Tolerance};
use crate::model::Family;
use crate::space::SpaceReport;
use crate::stance::{StanceOptions, Workspace};
use crate::test_support::{reference, rel};
use nalgebra::SVector;

fn lateral(vz0: f64, phi_deg: f64) -> GaitOptions {
    GaitOptions {
        lateral: Some(Lateral {
            vz0,
            foot_azimuth: phi_deg.to_radians(),
        }),
        ..GaitOptions::default()
    }
}

fn gait3d<F: Family>(vz0: f64, phi_deg: f64, planner: Planner) -> crate::gait::Gait {
    let (td, model) = reference();
    let opts = GaitOptions {
        planner,
        ..lateral(vz0, phi_deg)
    };
    pmb_gait::<F>(&td, &model, &[], &opts, &mut Workspace::new()).unwrap()
}

#[test]
fn the_plane_is_the_special_case() {
    // vz0 = 0, phi0 = 0 against the planar pipeline, both planners, to 1e-9.
    let (td, model) = reference();
    fn check<F: Family>(td: &crate::TouchDown, model: &crate::Model, params: &[f64]) {
        let mut ws = Workspace::new();
        let space = pmb_gait::<F>(td, model, params, &lateral(0.0, 0.0), &mut ws).unwrap();
        for planner in [Planner::Time, Planner::Spectral] {
            let opts = GaitOptions {
                planner,
                ..GaitOptions::default()
            };
            let plane = pmb_gait::<F>(td, model, params, &opts, &mut ws).unwrap();
            for (what, a, b) in [
                ("stance time", space.stance_time_s, plane.stance_time_s),
                ("max force", space.max_force_n, plane.max_force_n),
                ("mid force", space.mid_force_n, plane.mid_force_n),
                ("work", space.work_j, plane.work_j),
                ("cot", space.cot, plane.cot),
                ("step length", space.step_length_m, plane.step_length_m),
                ("take-off vx", space.takeoff.vx, plane.takeoff.vx),
                ("take-off vy", space.takeoff.vy, plane.takeoff.vy),
                ("peak power", space.peak_power_w, plane.peak_power_w),
                (
                    "friction",
                    space.max_friction_ratio,
                    plane.max_friction_ratio,
                ),
            ] {
                assert!(
                    rel(a, b) < 1e-9,
                    "{} {planner:?} {what}: 3D {a} plane {b}",
                    F::NAME
                );
            }
            assert_eq!(space.humps, plane.humps, "{}", F::NAME);
            assert!(space.periodic && plane.periodic);
        }
        let s = space.space.unwrap();
        assert_eq!(s.h_m2ps, 0.0);
        assert_eq!(s.dpsi_rad, None);
        assert!(s.takeoff.z == 0.0 && s.takeoff.vz == 0.0);
    }
    check::<HandTunedQuartic>(&td, &model, &[]);
    check::<HandCircle>(&td, &model, &[]);
    check::<HandFreeSextic>(&td, &model, &[-12.0]);
}

/// The radial equation of docs/model.md in `(rho, psi)`, integrated on its own:
/// `rho'' = [p h^2 / rho^3 + rho (p'' rho'^2 + g)] / (p - rho p')`, `psi' = h / rho^2`, until
/// `rho` is back at `rho0`. Returns (stance time, psi swept, rho_min, take-off rhod).
fn radial_reference<F: Family>(fam: &F, td: &SpaceTouchDown, model: &crate::Model) -> [f64; 4] {
    let h = td.h;
    let g = model.gravity;
    let rhs = |_t: f64, s: &SVector<f64, 3>| {
        let (rho, rhod) = (s[0], s[1]);
        let p = fam.path(rho);
        let rhodd =
            (p.y * h * h / rho.powi(3) + rho * (p.d2y * rhod * rhod + g)) / (p.y - rho * p.dy);
        SVector::<f64, 3>::new(rhod, rhodd, h / (rho * rho))
    };
    let events = |_t: f64, s: &SVector<f64, 3>| [s[0] - td.rho0, s[1]];
    let specs = [
        EventSpec {
            direction: crate::integrate::Direction::Rising,
            terminal: true,
        },
        EventSpec {
            direction: crate::integrate::Direction::Rising,
            terminal: false,
        },
    ];
    let mut rk = RungeKutta::<3>::dop853();
    let out = rk
        .solve(
            Tolerance::new(1e-13),
            rhs,
            0.0,
            SVector::<f64, 3>::new(td.rho0, td.rhod0, 0.0),
            5.0,
            events,
            &specs,
        )
        .unwrap();
    let end = out.terminal.unwrap();
    let closest = rk.events().iter().find(|e| e.index == 1).unwrap();
    [end.t, end.y[2], closest.y[0], end.y[1]]
}

#[test]
fn the_stance_agrees_with_the_radial_equation_integrated_separately() {
    let (td, model) = reference();
    for (vz0, phi) in [(0.3, 20.0), (-0.5, -10.0), (0.8, 5.0)] {
        let lat = Lateral {
            vz0,
            foot_azimuth: f64::to_radians(phi),
        };
        let std = SpaceTouchDown::new(&td, &lat, &model).unwrap();
        let (ftd, fm) = std.fit_frame(&model);
        let fam = HandTunedQuartic::fit(&ftd, &fm, &[]).unwrap();
        let m = measure(
            &fam,
            &std,
            &model,
            &StanceOptions::default(),
            &mut Workspace::new(),
        )
        .unwrap();
        let [t, psi, rho_min, rhod1] = radial_reference(&fam, &std, &model);
        assert!(
            rel(m.stance_time_s, t) < 1e-9,
            "{vz0} {phi}: {} vs {t}",
            m.stance_time_s
        );
        assert!(
            rel(m.rho_min_m, rho_min) < 1e-9,
            "{} vs {rho_min}",
            m.rho_min_m
        );
        assert!(
            rel(m.dpsi_rad.unwrap(), psi) < 1e-9,
            "{:?} vs {psi}",
            m.dpsi_rad
        );
        // Take-off radial speed: the touch-down's, reversed (the reflection).
        assert!(rel(rhod1, -std.rhod0) < 1e-9);
        let to = m.takeoff;
        let rhod_to = (to.x * to.vx + to.z * to.vz) / to.x.hypot(to.z);
        assert!(rel(rhod_to, rhod1) < 1e-9, "{rhod_to} vs {rhod1}");
    }
}

/// The touch-down COM position relative to the foot, `-rho0 (cos phi0, sin phi0)`.
fn s_td_x(s: &SpaceReport) -> f64 {
    let (td, model) = reference();
    -model.leg_length * td.theta0.sin() * s.foot_azimuth_rad.cos()
}

fn s_td_z(s: &SpaceReport) -> f64 {
    let (td, model) = reference();
    -model.leg_length * td.theta0.sin() * s.foot_azimuth_rad.sin()
}

/// On both planners: for the time planner an independent check of the physics (it integrates
/// `(x, z)` with no symmetry built in); the planner in `rho` builds the take-off as the
/// mirror image, and its replay is the check.
#[test]
fn h_is_conserved_and_the_stance_is_a_reflection() {
    let cases = [(0.3, 20.0), (-0.5, -10.0), (0.4, -5.0)];
    for ((vz0, phi), planner) in cases
        .into_iter()
        .flat_map(|c| [(c, Planner::Time), (c, Planner::Spectral)])
    {
        let g = gait3d::<HandTunedQuartic>(vz0, phi, planner);
        assert_eq!(g.planner, planner, "{:?}", g.fallback);
        let s = g.space.unwrap();
        assert!(s.h_change_m2ps.abs() <= 1e-10 * s.h_m2ps.abs(), "{s:?}");
        let (td, _) = reference();
        let to = s.takeoff;
        // Horizontal speed kept, vy1 = -vy0.
        assert!(rel(to.vx.hypot(to.vz), td.vx0.hypot(vz0)) < 1e-9);
        assert!(rel(to.vy, -td.vy0) < 1e-9);
        // The take-off is the touch-down reflected in the vertical plane through the foot and
        // the closest approach (docs/model.md): that plane is perpendicular to the chord from
        // the touch-down position to the take-off one (both at rho0), so with n the chord's
        // perpendicular, v1 = v0 - 2 (v0 . n) n.
        let (cx, cz) = (s_td_x(&s) - to.x, s_td_z(&s) - to.z);
        let len = cx.hypot(cz);
        let (nx, nz) = (-cz / len, cx / len);
        let dot = td.vx0 * nx + vz0 * nz;
        let (rx, rz) = (td.vx0 - 2.0 * dot * nx, vz0 - 2.0 * dot * nz);
        assert!(
            (to.vx - rx).abs() < 1e-9 && (to.vz - rz).abs() < 1e-9,
            "{to:?} vs {rx} {rz}"
        );
        // The closest approach lies in that plane, half the azimuth swept from touch-down.
        let psi_mid = s.foot_azimuth_rad + core::f64::consts::PI + s.dpsi_rad.unwrap() / 2.0;
        assert!((psi_mid.cos() * cx + psi_mid.sin() * cz).abs() < 1e-8 * len);
        // The energy is kept: the signed work is zero to the tolerance, so is E1 - E0.
        assert!(g.energy_change_j.abs() < 1e-6, "{}", g.energy_change_j);
        // The replay of the planned force in (x, y, z).
        assert!(g.verification_error_m.unwrap() <= 1e-6);
    }
}

#[test]
fn the_periodic_azimuth_takes_off_mirrored() {
    let (td, model) = reference();
    // At vx0 = 3 m/s the tuned quartic reverses a lateral speed up to about 0.25 m/s.
    for vz0 in [0.1, -0.2] {
        let mut ws = Workspace::new();
        let found = periodic_azimuth(
            &td,
            vz0,
            &model,
            &StanceOptions::default(),
            |td, m| HandTunedQuartic::fit(td, m, &[]),
            &mut ws,
        )
        .unwrap();
        assert_eq!(found.foot_azimuth.signum(), vz0.signum());
        let g = pmb_gait::<HandTunedQuartic>(
            &td,
            &model,
            &[],
            &lateral(vz0, found.foot_azimuth.to_degrees()),
            &mut ws,
        )
        .unwrap();
        let to = g.space.unwrap().takeoff;
        assert!((to.vz + vz0).abs() < 1e-9, "{to:?}");
        assert!((to.vx - td.vx0).abs() < 1e-9, "{to:?}");
        assert!(g.periodic);
        // The closest approach lies exactly lateral of the foot.
        let s = g.space.unwrap();
        let psi_mid = s.foot_azimuth_rad + core::f64::consts::PI + s.dpsi_rad.unwrap() / 2.0;
        assert!(psi_mid.cos().abs() < 1e-8, "{}", psi_mid.to_degrees());
    }
}

#[test]
fn families_that_are_not_even_and_slip_are_refused() {
    let (td, model) = reference();
    let e = crate::gait::slip_gait(&td, &model, &lateral(0.1, 5.0)).unwrap_err();
    assert_eq!(e.kind(), "not-in-3d");
    let behind = pmb_gait::<HandTunedQuartic>(
        &td,
        &model,
        &[],
        &lateral(-5.0, 80.0),
        &mut Workspace::new(),
    )
    .unwrap_err();
    assert_eq!(behind.kind(), "foot-behind");
}

#[test]
fn the_plane_is_fitted_at_the_planar_touchdown() {
    let (td, model) = reference();
    let s = SpaceTouchDown::new(
        &td,
        &Lateral {
            vz0: 0.0,
            foot_azimuth: 0.0,
        },
        &model,
    )
    .unwrap();
    assert_eq!(s.h, 0.0);
    let (ftd, fm) = s.fit_frame(&model);
    assert_eq!(fm, model);
    assert!((ftd.x0 - td.x0).abs() < 1e-16 && ftd.vx0 == td.vx0 && ftd.y0 == td.y0);
}

#[test]
fn angular_momentum_and_approach_speed_by_hand() {
    let (td, model) = reference();
    let phi = 0.3f64;
    let s = SpaceTouchDown::new(
        &td,
        &Lateral {
            vz0: 0.4,
            foot_azimuth: phi,
        },
        &model,
    )
    .unwrap();
    // COM at -rho0 (cos phi, sin phi), velocity (vx0, vz0).
    let (x, z) = (-s.rho0 * phi.cos(), -s.rho0 * phi.sin());
    assert!((s.h - (x * 0.4 - z * td.vx0)).abs() < 1e-15);
    assert!((s.rhod0 - (x * td.vx0 + z * 0.4) / s.rho0).abs() < 1e-15);
    // A foot behind the velocity is refused.
    let behind = SpaceTouchDown::new(
        &td,
        &Lateral {
            vz0: -4.0,
            foot_azimuth: 1.5,
        },
        &model,
    );
    assert_eq!(behind.unwrap_err().kind(), "foot-behind");
}

/// One stance of the tuned quartic by hand with the foot at `phi` (rad), at tolerance `rtol`:
/// the take-off horizontal velocity.
fn takeoff_h(vx: f64, vz: f64, phi: f64, rtol: f64) -> Result<(f64, f64), crate::GaitError> {
    let (td, model) = reference();
    let td = crate::TouchDown::new(td.theta0, vx, td.vy0, &model)?;
    let opts = GaitOptions {
        verify: false,
        ..GaitOptions::new(rtol)
    };
    let opts = GaitOptions {
        lateral: Some(Lateral {
            vz0: vz,
            foot_azimuth: phi,
        }),
        ..opts
    };
    let g = pmb_gait::<HandTunedQuartic>(&td, &model, &[], &opts, &mut Workspace::new())?;
    let to = g.space.unwrap().takeoff;
    Ok((to.vx, to.vz))
}

#[test]
fn the_heading_policies_multipliers() {
    let (vx, vz) = (3.0, 0.1);
    let stab = |policy| {
        heading_stability(policy, vx, vz, |vx, vz, phi| takeoff_h(vx, vz, phi, 1e-10)).unwrap()
    };
    // A rotation of the whole motion is a motion: the heading policy's multiplier is -1.
    let heading = stab(HeadingPolicy::Heading);
    assert!((heading.multiplier + 1.0).abs() < 1e-6, "{heading:?}");
    assert!(heading.fixed_point_residual.abs() < 1e-9, "{heading:?}");
    // Each step aims back at the periodic lateral take-off: 0.
    let deadbeat = stab(HeadingPolicy::LateralDeadbeat);
    assert!(deadbeat.multiplier.abs() < 1e-6, "{deadbeat:?}");
    // The world-fixed foot: beyond -1 (unstable, as for the 3D SLIP with fixed leg
    // placement), held to a plain central difference of the folded map at rtol 1e-12.
    let world = stab(HeadingPolicy::World);
    assert!(world.multiplier < -1.0, "{world:?}");
    let phi = world.foot_azimuth;
    let speed = vx.hypot(vz);
    let alpha0 = vz.atan2(vx);
    let fold = |alpha: f64| {
        let (vx1, vz1) = takeoff_h(speed * alpha.cos(), speed * alpha.sin(), phi, 1e-12).unwrap();
        -vz1.atan2(vx1)
    };
    let d = 1e-4;
    let fd = (fold(alpha0 + d) - fold(alpha0 - d)) / (2.0 * d);
    assert!(
        (world.multiplier - fd).abs() < 1e-6,
        "{} vs {fd}",
        world.multiplier
    );
}

/// The knee in 3D (docs/model.md "A robot's leg and its limits"): at `vz0 = 0`, `phi0 = 0`
/// the planar knee of the time planner to 1e-9; off the plane, every row of the 3D series
/// read by an independent two-segment computation (`r = |(x, y, z)|`, the knee angle by the
/// law of cosines, the torque `F l1 l2 sin(gamma) / r`) stays below the located maximum and
/// comes within the rows' spacing of it.
#[test]
fn the_knee_reads_the_3d_stance_along_its_leg() {
    use crate::leg::Leg;
    let (td, model) = reference();
    let leg = Leg::DEFAULT;
    let with_leg = |o: GaitOptions| GaitOptions {
        leg: Some(leg),
        ..o
    };
    let mut ws = Workspace::new();
    let knee = |g: &crate::gait::Gait| *g.leg.as_ref().unwrap().knee.as_ref().unwrap();
    let space =
        pmb_gait::<HandTunedQuartic>(&td, &model, &[], &with_leg(lateral(0.0, 0.0)), &mut ws)
            .unwrap();
    let plane_opts = with_leg(GaitOptions {
        planner: Planner::Time,
        ..GaitOptions::default()
    });
    let plane = pmb_gait::<HandTunedQuartic>(&td, &model, &[], &plane_opts, &mut ws).unwrap();
    let (a, b) = (knee(&space), knee(&plane));
    for (what, x, y) in [
        (
            "max knee torque",
            a.max_knee_torque_nm,
            b.max_knee_torque_nm,
        ),
        (
            "max knee speed",
            a.max_knee_speed_radps,
            b.max_knee_speed_radps,
        ),
        ("knee angle min", a.knee_angle_min_rad, b.knee_angle_min_rad),
        ("knee angle max", a.knee_angle_max_rad, b.knee_angle_max_rad),
        ("peak knee power", a.peak_knee_power_w, b.peak_knee_power_w),
    ] {
        assert!(rel(x, y) < 1e-9, "{what}: 3D {x}, plane {y}");
    }
    // Off the plane, against the series.
    let opts = GaitOptions {
        series: Some(crate::stance::Sampling::Spacing(1e-4)),
        ..with_leg(lateral(0.3, 4.0))
    };
    let g = pmb_gait::<HandTunedQuartic>(&td, &model, &[], &opts, &mut ws).unwrap();
    let k = knee(&g);
    let (l1, l2) = (leg.thigh_m, leg.shank_m);
    let rows = g.series.as_ref().unwrap();
    let torques: Vec<f64> = rows
        .iter()
        .map(|row| {
            let r = (row.x * row.x + row.y * row.y + row.z * row.z).sqrt();
            let gamma = ((l1 * l1 + l2 * l2 - r * r) / (2.0 * l1 * l2)).acos();
            row.force * l1 * l2 * gamma.sin() / r
        })
        .collect();
    let best = torques.iter().cloned().fold(f64::MIN, f64::max);
    assert!(
        best <= k.max_knee_torque_nm * (1.0 + 1e-9),
        "{best} > {k:?}"
    );
    assert!(rel(best, k.max_knee_torque_nm) < 1e-4, "{best} vs {k:?}");
}

/// The 3D touch-down of the reference gait at `vz0` and `phi_deg`, the family fitted in its
/// planar frame, the model and stance options at rtol 1e-12.
fn fitted_3d<F: Family>(
    params: &[f64],
    vz0: f64,
    phi_deg: f64,
) -> (SpaceTouchDown, F, crate::Model, StanceOptions) {
    let (td, model) = reference();
    let lat = Lateral {
        vz0,
        foot_azimuth: phi_deg.to_radians(),
    };
    let std = SpaceTouchDown::new(&td, &lat, &model).unwrap();
    let (ftd, fm) = std.fit_frame(&model);
    let fam = F::fit(&ftd, &fm, params).unwrap();
    let opts = StanceOptions {
        rtol: 1e-12,
        ..StanceOptions::default()
    };
    (std, fam, model, opts)
}

/// The stance solved in `rho` (`radial::measure`) against the time planner at rtol 1e-12, on
/// both sides and at several foot placements: every number of [`SpaceMeasured`] to 1e-9
/// relative (the times of the force maxima are not compared: a symmetric pair's time is
/// defined only up to the mirror, and the maximum is flat), the take-off state to 1e-9 of the
/// touch-down speed, `h` conserved by construction.
#[test]
fn the_stance_solved_in_rho_agrees_with_the_time_planner() {
    fn check<F: Family>(params: &[f64], vz0: f64, phi_deg: f64) {
        let (std, fam, model, opts) = fitted_3d::<F>(params, vz0, phi_deg);
        let time = measure(&fam, &std, &model, &opts, &mut Workspace::new()).unwrap();
        let spectral = radial::measure(&fam, &std, &model, 1e-12, &mut Workspace::new())
            .unwrap_or_else(|why| panic!("{} vz {vz0} phi {phi_deg}: {why:?}", F::NAME));
        let name = format!("{} vz0 {vz0} phi0 {phi_deg} deg", F::NAME);
        let mut worst = 0.0f64;
        for (what, a, b, scale) in [
            (
                "stance time",
                spectral.stance_time_s,
                time.stance_time_s,
                time.stance_time_s,
            ),
            (
                "mid time",
                spectral.mid_time_s,
                time.mid_time_s,
                time.stance_time_s,
            ),
            (
                "max force",
                spectral.max_force_n,
                time.max_force_n,
                time.max_force_n,
            ),
            (
                "mid force",
                spectral.mid_force_n,
                time.mid_force_n,
                time.max_force_n,
            ),
            (
                "start force",
                spectral.start_force_n,
                time.start_force_n,
                time.max_force_n,
            ),
            (
                "end force",
                spectral.end_force_n,
                time.end_force_n,
                time.max_force_n,
            ),
            ("work", spectral.work_j, time.work_j, time.work_j),
            (
                "peak power",
                spectral.peak_power_w,
                time.peak_power_w,
                time.peak_power_w,
            ),
            (
                "friction",
                spectral.max_friction_ratio,
                time.max_friction_ratio,
                time.max_friction_ratio,
            ),
            ("rho min", spectral.rho_min_m, time.rho_min_m, std.rho0),
            (
                "sweep",
                spectral.dpsi_rad.unwrap(),
                time.dpsi_rad.unwrap(),
                1.0,
            ),
            (
                "vertical impulse",
                spectral.vertical_impulse_ns,
                time.vertical_impulse_ns,
                time.vertical_impulse_ns,
            ),
            (
                "horizontal impulse",
                spectral.horizontal_impulse_ns,
                time.horizontal_impulse_ns,
                time.vertical_impulse_ns,
            ),
            (
                "lateral impulse",
                spectral.lateral_impulse_ns,
                time.lateral_impulse_ns,
                time.vertical_impulse_ns,
            ),
            (
                "x time integral",
                spectral.x_time_integral_m_s,
                time.x_time_integral_m_s,
                std.rho0 * time.stance_time_s,
            ),
            ("take-off x", spectral.takeoff.x, time.takeoff.x, std.rho0),
            ("take-off z", spectral.takeoff.z, time.takeoff.z, std.rho0),
            ("take-off y", spectral.takeoff.y, time.takeoff.y, std.rho0),
            ("take-off vx", spectral.takeoff.vx, time.takeoff.vx, 3.0),
            ("take-off vy", spectral.takeoff.vy, time.takeoff.vy, 3.0),
            ("take-off vz", spectral.takeoff.vz, time.takeoff.vz, 3.0),
        ] {
            assert!(
                (a - b).abs() <= 1e-9 * scale.abs(),
                "{name}: {what} in rho {a:e}, in time {b:e} (off by {:.1e} of the scale)",
                (a - b).abs() / scale.abs()
            );
            worst = worst.max((a - b).abs() / scale.abs());
        }
        assert_eq!(spectral.humps, time.humps, "{name}: humps");
        eprintln!(
            "{name}: worst {worst:.1e} lo/rho0 {:.4} degree {}",
            std.h.abs() / std.horizontal_speed() / std.rho0,
            radial::plan(&fam, &std, &model, 1e-12, &mut Workspace::new())
                .map(|s| s.degree())
                .unwrap_or(0)
        );
    }
    for (vz0, phi) in [
        (0.1, 12.82),
        (0.2, 20.0),
        (-0.15, -10.0),
        (0.1, 5.0),
        (0.4, -5.0),
        (0.1, 3.0),
        (0.05, 1.5),
        (0.02, 0.6),
        (0.01, 0.3),
        (0.3, 5.6),
        (-0.5, -10.0),
        (0.3, 20.0),
    ] {
        check::<HandTunedQuartic>(&[], vz0, phi);
    }
    check::<HandFreeSextic>(&[-12.0], 0.1, 12.82);
    check::<HandFreeSextic>(&[-20.0], 0.2, 15.0);
    check::<HandCircle>(&[], 0.2, 10.0);
    check::<HandCircle>(&[], -0.3, 25.0);
}

/// The stance in `rho` read as the time planner's is read, at rtol 1e-12 (the periodic gait
/// of the tuned quartic at `vz0 = 0.1` m/s and a wider foot placement of the free sextic): its
/// series at 5 ms spacing against the time planner's dense output at the same times (the
/// position to 1e-9 m, the velocity to 1e-8 m/s, the force to 1e-8 of the weight), its own
/// points from the touch-down state to the take-off, its replay in `(x, y, z)` within 1e-6 m,
/// and the knee read off it against the knee read off the time planner's stance.
#[test]
fn the_stance_in_rho_reads_as_the_time_planner() {
    use crate::leg::{Leg, leg_metrics};
    use crate::stance::Sampling;
    fn check<F: Family>(params: &[f64], vz0: f64, phi_deg: f64) {
        let (std, fam, model, opts) = fitted_3d::<F>(params, vz0, phi_deg);
        let name = format!("{} vz0 {vz0} phi0 {phi_deg} deg", F::NAME);
        let (mut ws_t, mut ws_r) = (Workspace::new(), Workspace::new());
        let mut time = plan(&fam, &std, &model, &opts, &mut ws_t).unwrap();
        let mut rho = radial::plan(&fam, &std, &model, 1e-12, &mut ws_r).unwrap();
        let spacing = Sampling::Spacing(5e-3);
        let (a, b) = (rho.series(spacing), time.series(spacing));
        assert_eq!(a.len(), b.len(), "{name}: rows");
        let weight = model.weight();
        for (r, t) in a.iter().zip(&b).take(b.len() - 1) {
            assert_eq!(r.t, t.t, "{name}: row times");
            let pos = (r.x - t.x).hypot(r.y - t.y).hypot(r.z - t.z);
            let vel = (r.xd - t.xd).hypot(r.yd - t.yd).hypot(r.zd - t.zd);
            assert!(
                pos < 1e-9,
                "{name} at t = {}: position off by {pos:e} m",
                r.t
            );
            assert!(
                vel < 1e-8,
                "{name} at t = {}: velocity off by {vel:e} m/s",
                r.t
            );
            assert!(
                (r.force - t.force).abs() < 1e-8 * weight,
                "{name} at t = {}: force {} vs {}",
                r.t,
                r.force,
                t.force
            );
            let lateral = (r.fz - t.fz).abs();
            assert!(
                lateral < 1e-8 * weight,
                "{name}: F z / r off by {lateral:e} N"
            );
        }
        // The points: the first is the touch-down, the last the take-off the metrics report.
        let nodes = rho.series(Sampling::Steps);
        let (first, last) = (nodes[0], *nodes.last().unwrap());
        for (what, x, y) in [
            ("x0", first.x, std.x0),
            ("y0", first.y, std.y0),
            ("z0", first.z, std.z0),
            ("vx0", first.xd, std.vx0),
            ("vy0", first.yd, std.vy0),
            ("vz0", first.zd, std.vz0),
        ] {
            assert!(
                (x - y).abs() < 1e-12,
                "{name}: first point {what} {x} vs {y}"
            );
        }
        assert!(
            nodes.windows(2).all(|w| w[1].t > w[0].t),
            "{name}: time order"
        );
        let to = rho.metrics().unwrap().takeoff;
        for (what, x, y) in [
            ("t", last.t, to.t),
            ("x", last.x, to.x),
            ("z", last.z, to.z),
            ("vx", last.xd, to.vx),
            ("vz", last.zd, to.vz),
        ] {
            assert!(
                (x - y).abs() < 1e-12,
                "{name}: last point {what} {x} vs {y}"
            );
        }
        let v = rho.verify().unwrap();
        assert!(v.max_error_m < 1e-6, "{name}: replay {v:?}");
        assert!(v.checks > 10, "{name}: {v:?}");
        let leg = Leg::DEFAULT;
        let (kr, kt) = (
            leg_metrics(&rho, &leg).unwrap(),
            leg_metrics(&time, &leg).unwrap(),
        );
        for (what, x, y) in [
            (
                "max knee torque",
                kr.max_knee_torque_nm,
                kt.max_knee_torque_nm,
            ),
            (
                "max knee speed",
                kr.max_knee_speed_radps,
                kt.max_knee_speed_radps,
            ),
            (
                "knee angle min",
                kr.knee_angle_min_rad,
                kt.knee_angle_min_rad,
            ),
            (
                "peak knee power",
                kr.peak_knee_power_w,
                kt.peak_knee_power_w,
            ),
        ] {
            assert!(rel(x, y) < 1e-8, "{name}: {what} in rho {x}, in time {y}");
        }
        // The time planner's own replay, for scale.
        assert!(time.verify().unwrap().max_error_m < 1e-6);
    }
    check::<HandTunedQuartic>(&[], 0.1, 12.82);
    check::<HandFreeSextic>(&[-12.0], 0.2, 15.0);
}

/// Where the COM passes too near the foot the stance in `rho` steps aside for the time planner,
/// as it does for a family that does not end at the mirror point.
#[test]
fn the_stance_in_rho_refuses_a_pass_near_the_foot() {
    let (td, model) = reference();
    let lat = Lateral {
        vz0: 0.0,
        foot_azimuth: 0.0,
    };
    let std = SpaceTouchDown::new(&td, &lat, &model).unwrap();
    let fam = HandTunedQuartic::fit(&td, &model, &[]).unwrap();
    assert_eq!(
        radial::measure(&fam, &std, &model, 1e-10, &mut Workspace::new()).map(|_| ()),
        Err(crate::Fallback::NearFoot)
    );
}
