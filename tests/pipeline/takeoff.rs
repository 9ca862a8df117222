//! The take-off quintic (docs/model.md "Asymmetric stance"): the shooting for the take-off
//! angle, the identities every asymmetric stance satisfies, and the mirrored take-off, which
//! must give the tuned quartic.

use super::{reference, rel};
use pmb_core::gait::{Gait, GaitOptions, Planner, pmb_gait};
use pmb_core::stance::Workspace;
use pmb_core::takeoff::{TakeoffTarget, solve_theta1, takeoff_gait};
use pmb_core::{Family, Model};
use pmb_generated::{TakeoffQuintic, TunedQuartic};

/// Asymmetric targets at the reference touch-down (3 / -0.5 m/s): speed up, slow down, a
/// steeper and a flatter take-off.
const TARGETS: [(&str, f64, f64); 4] = [
    ("speed-up", 3.05, 0.55),
    ("slow-down", 2.9, 0.45),
    ("steeper", 3.0, 0.6),
    ("flatter", 2.95, 0.4),
];

/// The identities of docs/model.md "Asymmetric stance" on one gait, as relative residuals:
/// signed work against energy change, the angular momentum change against `-m g ∫x dt`.
fn identities(g: &Gait, model: &Model) -> (f64, f64) {
    let work = (g.signed_work_j - g.energy_change_j).abs() / g.energy_change_j.abs();
    let torque = -model.weight() * g.x_time_integral_m_s;
    let h = (g.angular_momentum_change - torque).abs() / g.angular_momentum_change.abs();
    (work, h)
}

fn target(vx: f64, vy: f64) -> TakeoffTarget {
    TakeoffTarget {
        vx_mps: vx,
        vy_mps: vy,
    }
}

#[test]
fn asymmetric_stances_satisfy_the_identities_on_both_planners() {
    let (td, model, opts) = reference();
    let mut ws = Workspace::new();
    for (name, vx, vy) in TARGETS {
        for planner in Planner::ALL {
            let opts = GaitOptions { planner, ..opts };
            let g = takeoff_gait::<TakeoffQuintic>(&td, &model, target(vx, vy), &opts, &mut ws)
                .unwrap_or_else(|e| panic!("{name} ({planner}): {e}"));
            let theta1 = g.params[0].1;
            // The typed angle is the solved one, and the leg's angle at the planned take-off
            // point (the leg at its length there: x1 = r0 sin theta1, y1 = r0 cos theta1).
            assert_eq!(g.takeoff_angle_rad, Some(theta1), "{name}");
            let leg_angle = g.takeoff.x.atan2(g.takeoff.y);
            assert!(
                (leg_angle - theta1).abs() < 1e-9,
                "{name}: leg at take-off {leg_angle} rad, theta1 {theta1} rad"
            );
            let (work, h) = identities(&g, &model);
            eprintln!(
                "{name} {planner}: theta1 = {:.6} deg, vx1 = {:.3e}, vy1 = {:.3e}, work {work:.2e}, H {h:.2e}, dE = {:.4} J, dH = {:.5}, verify {:?}, fallback {:?}",
                theta1.to_degrees(),
                g.takeoff.vx - vx,
                g.takeoff.vy - vy,
                g.energy_change_j,
                g.angular_momentum_change,
                g.verification_error_m,
                g.fallback,
            );
            assert!(!g.periodic, "{name}");
            // The take-off it was planned for: vx by the shooting, vy by the slope condition.
            assert!(
                (g.takeoff.vx - vx).abs() < 1e-8,
                "{name}: vx1 {}",
                g.takeoff.vx
            );
            assert!(
                (g.takeoff.vy - vy).abs() < 1e-8,
                "{name}: vy1 {}",
                g.takeoff.vy
            );
            assert!(
                work < 1e-8,
                "{name} ({planner}): signed work vs energy change {work:e}"
            );
            assert!(h < 1e-8, "{name} ({planner}): dH vs -m g int x dt {h:e}");
            assert!(g.verification_error_m.unwrap() <= 1e-6, "{name}");
        }
    }
}

#[test]
fn the_mirrored_takeoff_is_the_tuned_quartic() {
    let (td, model, opts) = reference();
    let mut ws = Workspace::new();
    let s =
        solve_theta1::<TakeoffQuintic>(&td, &model, TakeoffTarget::mirrored(&td), &opts, &mut ws)
            .unwrap();
    let c = s.family.coefficients();
    let odd = [c[0], c[2], c[4]]
        .map(f64::abs)
        .into_iter()
        .fold(0.0, f64::max);
    eprintln!(
        "theta1 - theta0 = {:e} rad, max |c_odd| = {odd:e}, evaluations {}",
        s.theta1_rad - td.theta0,
        s.evaluations
    );
    assert!((s.theta1_rad - td.theta0).abs() < 1e-10);
    assert!(odd < 1e-9, "{c:?}");
    let q = pmb_gait::<TunedQuartic>(&td, &model, &[], &opts, &mut ws).unwrap();
    let g =
        takeoff_gait::<TakeoffQuintic>(&td, &model, TakeoffTarget::mirrored(&td), &opts, &mut ws)
            .unwrap();
    // The tuned quartic's a, b, c are the quintic's c4, c2, c0.
    for (k, (name, v)) in q.coefficients.iter().enumerate() {
        let w = c[1 + 2 * k];
        assert!(rel(w, *v) < 1e-8, "{name}: {w} vs {v}");
    }
    for (what, a, b) in [
        ("stance time", g.stance_time_s, q.stance_time_s),
        ("max force", g.max_force_n, q.max_force_n),
        ("mid force", g.mid_force_n, q.mid_force_n),
        ("work", g.work_j, q.work_j),
        ("cot", g.cot, q.cot),
        ("step length", g.step_length_m, q.step_length_m),
        ("peak power", g.peak_power_w, q.peak_power_w),
    ] {
        assert!(rel(a, b) < 1e-8, "{what}: {a} vs {b}");
    }
    assert!(g.periodic && g.humps == q.humps);
}

#[test]
fn unreachable_takeoff_speeds_are_refused_with_a_kind() {
    let (td, model, opts) = reference();
    let mut ws = Workspace::new();
    // Slower than any take-off angle in range can give: no angle.
    let e =
        takeoff_gait::<TakeoffQuintic>(&td, &model, target(1.0, 0.5), &opts, &mut ws).unwrap_err();
    assert_eq!(e.kind(), "no-takeoff-angle", "{e}");
    assert!(e.to_string().contains("vx1 = 1 m/s"), "{e}");
    // Far faster: the angle that reaches it makes the leg pull just after touch-down.
    let e =
        takeoff_gait::<TakeoffQuintic>(&td, &model, target(6.0, 0.5), &opts, &mut ws).unwrap_err();
    assert_eq!(e.kind(), "leg-force-negative", "{e}");
    assert!(e.to_string().contains("that reaches it"), "{e}");
    // A target that is not a forward take-off.
    let e =
        takeoff_gait::<TakeoffQuintic>(&td, &model, target(-3.0, 0.5), &opts, &mut ws).unwrap_err();
    assert_eq!(e.kind(), "invalid-input", "{e}");
}
