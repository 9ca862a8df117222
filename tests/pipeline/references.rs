//! Generated families against the hand-written references of `pmb_core::handwritten`.

use super::{reference, rel};
use pmb_core::Family;
use pmb_core::handwritten::{HandTunedQuartic, circle_stance};
use pmb_core::stance::{StanceOptions, Workspace, plan_stance};
use pmb_generated::{Circle, TunedQuartic};

/// docs/model.md: the paper's circle solver in the angle about the centre is the natural reference
/// for the generic, generated one (issue: agreement to 1e-9).
#[test]
fn generated_circle_agrees_with_the_hand_written_angle_solver() {
    let (td, model, _) = reference();
    let hand = circle_stance(&td, &model, 1e-12).unwrap();
    let fam = Circle::fit(&td, &model, &[]).unwrap();
    assert!(rel(fam.coefficients()[0], hand.c) < 1e-12, "c");
    assert!(rel(fam.coefficients()[1], hand.radius) < 1e-12, "R");
    let mut ws = Workspace::new();
    let opts = StanceOptions {
        rtol: 1e-12,
        ..StanceOptions::default()
    };
    let mut stance = plan_stance(&fam, &td, &model, &opts, &mut ws).unwrap();
    let m = stance.metrics();
    for (what, ours, theirs) in [
        ("stance time", m.stance_time_s, hand.stance_time_s),
        ("start force", m.start_force_n, hand.start_force_n),
        ("mid force", m.mid_force_n, hand.mid_force_n),
        ("max force", m.max_force_n, hand.max_force_n),
    ] {
        assert!(
            rel(ours, theirs) < 1e-9,
            "{what}: generated {ours} vs hand-written {theirs}"
        );
    }
}

#[test]
fn generated_tuned_quartic_gait_equals_the_hand_written_one() {
    let (td, model, _) = reference();
    let gen_fam = TunedQuartic::fit(&td, &model, &[]).unwrap();
    let hand_fam = HandTunedQuartic::fit(&td, &model, &[]).unwrap();
    for (g, h) in gen_fam.coefficients().iter().zip(hand_fam.coefficients()) {
        assert!(rel(*g, *h) < 1e-12, "coefficient {g} vs {h}");
    }
    let opts = StanceOptions::default();
    let mut ws = Workspace::new();
    let a = plan_stance(&gen_fam, &td, &model, &opts, &mut ws)
        .unwrap()
        .metrics();
    let b = plan_stance(&hand_fam, &td, &model, &opts, &mut ws)
        .unwrap()
        .metrics();
    for (what, x, y) in [
        ("stance time", a.stance_time_s, b.stance_time_s),
        ("mid force", a.mid_force_n, b.mid_force_n),
        ("max force", a.max_force_n, b.max_force_n),
        ("work", a.work_j, b.work_j),
        ("peak power", a.peak_power_w, b.peak_power_w),
    ] {
        assert!(
            rel(x, y) < 1e-9,
            "{what}: generated {x} vs hand-written {y}"
        );
    }
}
