//! The deadbeat policy and transitions (docs/model.md "Running many steps", "Asymmetric
//! stance") against references computed another way: apexes against the closed-form ballistic
//! apex of the target touch-down, the asymmetric-stance identities from the touch-down and
//! take-off states alone (work = energy change, angular momentum change = -m g integral of x),
//! the verification replay, the periodic gait against the tuned quartic, and a transition with
//! one step fewer than reported planned again and seen to fail.

use crate::cli::{json as stdout_json, pmb, stderr};
use pmb::families::{TakeoffQuintic, TunedQuartic};
use pmb::gait::{Gait, GaitOptions, Planner, pmb_gait};
use pmb::stance::Workspace;
use pmb::steps::{Disturbance, Policy, StepsPlan};
use pmb::studies::steps::{run_deadbeat, stability};
use pmb::studies::transition::{TransitionSpec, periodic_touchdown, transition};
use pmb::transition::transition_steps;
use pmb::{Model, TouchDown};

fn periodic(v: f64, opts: &GaitOptions) -> TouchDown {
    periodic_touchdown(v, -0.5, &Model::PAPER, opts).unwrap()
}

/// The apex above the touch-down's ground of the flight that ends in `td`, by energy.
fn apex_of(td: &TouchDown, g: f64) -> (f64, f64) {
    (td.y0 + td.vy0 * td.vy0 / (2.0 * g), td.vx0)
}

/// The identities of an asymmetric stance from its end states (docs/model.md "Asymmetric
/// stance"): signed work = E1 - E0 to 1e-8 of the stance's energy scale `m g r0`, the angular
/// momentum change = -m g integral of x dt to 1e-8 of `m r0 vx0`, verification <= 1e-6 m.
fn check_identities(g: &Gait, model: &Model) {
    let (m, gr) = (model.mass, model.gravity);
    let td = &g.touchdown;
    let to = &g.takeoff;
    let e = |y: f64, vx: f64, vy: f64| m * (vx * vx + vy * vy) / 2.0 + m * gr * y;
    let de = e(to.y, to.vx, to.vy) - e(td.y0, td.vx0, td.vy0);
    let scale_e = m * gr * model.leg_length;
    assert!(
        (g.signed_work_j - de).abs() <= 1e-8 * scale_e,
        "work {} J vs energy change {de} J",
        g.signed_work_j
    );
    let h = |x: f64, y: f64, vx: f64, vy: f64| m * (x * vy - y * vx);
    let dh = h(to.x, to.y, to.vx, to.vy) - h(td.x0, td.y0, td.vx0, td.vy0);
    let scale_h = m * model.leg_length * td.vx0;
    assert!(
        (dh + m * gr * g.x_time_integral_m_s).abs() <= 1e-8 * scale_h,
        "dH {dh} vs -m g int x dt {}",
        -m * gr * g.x_time_integral_m_s
    );
    let v = g.verification_error_m.expect("verified");
    assert!(v <= 1e-6, "verification {v} m");
}

#[test]
fn deadbeat_restores_the_target_after_one_step_from_a_push_and_a_step_down() {
    // Both planners: in time the work and the integral of x are quadratures, so the identities
    // check the planner; in x they check the solve's energy bookkeeping.
    for planner in [Planner::Spectral, Planner::Time] {
        let opts = GaitOptions {
            planner,
            ..GaitOptions::new(1e-10)
        };
        let model = Model::PAPER;
        let td = periodic(3.0, &opts);
        let (h, vx) = apex_of(&td, model.gravity);
        let plan = StepsPlan {
            steps: 6,
            ground: None,
            disturbances: vec![
                Disturbance {
                    step: 2,
                    rise_m: 0.0,
                    push_mps: 0.1,
                },
                Disturbance {
                    step: 4,
                    rise_m: -0.05,
                    push_mps: 0.0,
                },
                Disturbance {
                    step: 5,
                    rise_m: 0.0,
                    push_mps: -0.15,
                },
            ],
        };
        let run = run_deadbeat(Policy::Deadbeat, &td, &td, &plan, &model, &opts).unwrap();
        assert!(run.completed(&plan), "{:?}", run.steps.last());
        for s in &run.steps {
            // Every apex after a stance is the target's, whatever the touch-down was.
            let a = s.flight_after.unwrap().apex;
            assert!(
                (a.height_m - h).abs() <= 1e-8 * h && (a.vx_mps - vx).abs() <= 1e-8 * vx,
                "{planner}: step {}: apex {a:?} vs ({h}, {vx})",
                s.step
            );
        }
        // The disturbed steps really were disturbed: their touch-downs differ from td.
        let vy = |k: usize| run.steps[k - 1].touchdown.unwrap().vy0;
        let vx0 = |k: usize| run.steps[k - 1].touchdown.unwrap().vx0;
        assert!((vx0(2) - 3.1).abs() < 1e-12 && (vx0(5) - 2.85).abs() < 1e-12);
        assert!(vy(4) < -1.0, "{}", vy(4));
        // ... and the steps after them touch down at the periodic gait's state again.
        for k in [3, 6] {
            assert!((vy(k) - td.vy0).abs() <= 1e-8, "step {k}: vy0 {}", vy(k));
        }
        // Each stance again, as a gait, for the identities.
        let mut ws = Workspace::new();
        for s in &run.steps {
            let t = s.touchdown.unwrap();
            let aim = pmb::steps::Apex {
                height_m: h,
                vx_mps: vx,
            };
            let d =
                pmb::transition::deadbeat_gait::<TakeoffQuintic>(&t, aim, &model, &opts, &mut ws)
                    .unwrap();
            assert_eq!(d.gait.takeoff, s.stance.unwrap().takeoff);
            check_identities(&d.gait, &model);
        }
    }
}

#[test]
fn deadbeat_multipliers_vanish() {
    // The deadbeat map is constant near the fixed point: its Jacobian is the solve's noise
    // over the difference step, about 1e-12 / 5e-4; the bound 1e-8 leaves room for it.
    let opts = GaitOptions::new(1e-10);
    let model = Model::PAPER;
    let family = pmb::catalog::takeoff_quintic();
    for v in [3.0, 4.0] {
        let td = periodic(v, &opts);
        let s = stability(&family, Policy::Deadbeat, &td, &model, &[], &opts).unwrap();
        for z in s.multipliers {
            assert!(z[0].hypot(z[1]) < 1e-8, "{v} m/s: {s:?}");
        }
        assert!(s.jacobian.iter().flatten().all(|j| j.abs() < 1e-8), "{s:?}");
        assert!(s.stable && s.neutral.is_empty());
    }
}

#[test]
fn transition_needs_the_steps_it_reports_and_not_one_fewer() {
    // The case the README reports: 3 to 3.5 m/s under the default force limit.
    let opts = GaitOptions::new(1e-10);
    let model = Model::PAPER;
    let spec = TransitionSpec {
        from_speed_mps: 3.0,
        to_speed_mps: 3.5,
        ..TransitionSpec::default()
    };
    let study = transition(&spec, &model, &opts).unwrap();
    let k = study.transition.steps_needed;
    assert!(k >= 2, "{k}");
    let plan = &study.transition.plan;
    assert!(plan.feasible() && plan.steps.len() == k);
    for s in &plan.steps {
        let gait = &s.stance.gait;
        assert!(gait.max_force_n <= study.max_force_n && gait.start_force_n >= -1e-6);
        let (h, vx) = (s.target.apex.height_m, s.target.apex.vx_mps);
        let a = s.flight.apex;
        assert!((a.height_m - h).abs() <= 1e-8 * h && (a.vx_mps - vx).abs() <= 1e-8 * vx);
        check_identities(gait, &model);
    }
    // The last flight lands on the end gait's touch-down (closed-form flight, vy0 = -0.5).
    let last = plan.steps.last().unwrap();
    assert!((last.flight.vy_mps - study.to.vy0).abs() <= 1e-8);
    assert!((last.flight.vx_mps - study.to.vx0).abs() <= 1e-8);
    // One step fewer, planned again by the library: infeasible, for the reason it reports.
    let mut ws = Workspace::new();
    let fewer = transition_steps::<TakeoffQuintic>(
        &study.from,
        &study.to,
        k - 1,
        study.max_force_n,
        &model,
        &opts,
        &mut ws,
    );
    assert!(!fewer.feasible());
    let f = fewer.failure.as_ref().unwrap();
    assert_eq!(f.kind, "max-force-exceeded");
    assert!(f.max_force_n.unwrap() > study.max_force_n);
    assert_eq!(Some(&fewer), study.transition.one_fewer.as_ref());
}

#[test]
fn transition_between_equal_speeds_is_the_periodic_gait() {
    let opts = GaitOptions::new(1e-10);
    let model = Model::PAPER;
    let spec = TransitionSpec {
        from_speed_mps: 3.0,
        to_speed_mps: 3.0,
        ..TransitionSpec::default()
    };
    let study = transition(&spec, &model, &opts).unwrap();
    assert_eq!(study.transition.steps_needed, 1);
    assert!(study.transition.one_fewer.is_none());
    let s = &study.transition.plan.steps[0];
    let td = study.from;
    assert!((s.stance.theta1_rad - td.theta0).abs() < 1e-9);
    assert!(s.stance.gait.takeoff.mirrors(&td, 1e-9));
    // The mirrored take-off quintic is the tuned quartic (docs/model.md "Asymmetric stance").
    let tq = pmb_gait::<TunedQuartic>(&td, &model, &[], &opts, &mut Workspace::new()).unwrap();
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(rel(s.stance.gait.max_force_n, tq.max_force_n) < 1e-8);
    assert!(rel(s.stance.gait.stance_time_s, tq.stance_time_s) < 1e-8);
    assert!(rel(s.step_length_m, tq.step_length_m) < 1e-8);
}

#[test]
fn transition_and_deadbeat_commands_keep_their_contract() {
    let out = pmb(&[
        "transition",
        "--from-speed",
        "3",
        "--to-speed",
        "3.5",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = stdout_json(&out);
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len() as u64, v["steps_needed"].as_u64().unwrap());
    for s in steps {
        for k in [
            "theta0_deg",
            "vx0_mps",
            "vy0_mps",
            "max_force_n",
            "stance_time_s",
            "cot",
            "verification_error_m",
            "takeoff_vx_mps",
            "takeoff_vy_mps",
            "theta1_deg",
            "signed_work_j",
            "angular_momentum_change",
            "target",
            "apex_after",
        ] {
            assert!(s.get(k).is_some(), "missing {k}: {s}");
        }
        assert!(s["verification_error_m"].as_f64().unwrap() <= 1e-6);
    }
    let last = steps.last().unwrap();
    assert!((last["takeoff_vx_mps"].as_f64().unwrap() - 3.5).abs() < 1e-9);
    assert_eq!(v["one_fewer"]["kind"], "max-force-exceeded");
    assert!(
        v["max_force_source"]
            .as_str()
            .unwrap()
            .starts_with("default")
    );
    // No transition within the cap: exit 1, kind no-transition.
    let out = pmb(&[
        "transition",
        "--from-speed",
        "3",
        "--to-speed",
        "4",
        "--max-force",
        "1450",
        "--max-steps",
        "3",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert_eq!(stdout_json(&out)["error"]["kind"], "no-transition");
    // As every failure (README "Failures (exit 1)"): the message alone, on stderr as in the
    // JSON; the `error: ` prefix is the usage errors' (exit 2).
    let message = stdout_json(&out)["error"]["message"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        message.starts_with("no transition within 3 steps: "),
        "{message}"
    );
    assert_eq!(stderr(&out).trim_end(), message);
    // Deadbeat toward another speed: every apex after step 1 is the target's.
    let out = pmb(&[
        "steps",
        "--policy",
        "deadbeat",
        "--steps",
        "3",
        "--target-speed",
        "3.5",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = stdout_json(&out);
    assert_eq!(v["policy"], "deadbeat");
    assert_eq!(v["completed"], true);
    let h = v["target"]["apex"]["height_m"].as_f64().unwrap();
    for s in v["steps"].as_array().unwrap() {
        let a = &s["apex_after"];
        assert!((a["vx_mps"].as_f64().unwrap() - 3.5).abs() < 1e-8, "{s}");
        assert!((a["height_m"].as_f64().unwrap() - h).abs() < 1e-8, "{s}");
    }
    let out = pmb(&["stability", "--policy", "deadbeat", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = stdout_json(&out);
    assert_eq!(v["verdict"], "stable");
    assert!(v["moduli"][0].as_f64().unwrap() < 1e-8);
    for bad in [
        vec![
            "transition",
            "--from-speed",
            "0",
            "--to-speed",
            "3",
            "--json",
        ],
        vec![
            "transition",
            "--from-speed",
            "3",
            "--to-speed",
            "3",
            "--vy",
            "0.2",
            "--json",
        ],
        vec![
            "transition",
            "--from-speed",
            "3",
            "--to-speed",
            "3",
            "--max-force",
            "-1",
            "--json",
        ],
        vec![
            "transition",
            "--from-speed",
            "3",
            "--to-speed",
            "3",
            "--max-steps",
            "0",
            "--json",
        ],
        vec!["transition", "--to-speed", "3", "--json"],
        vec![
            "steps",
            "--family",
            "quartic",
            "--steps",
            "3",
            "--target-speed",
            "3.5",
            "--json",
        ],
        vec![
            "steps", "--policy", "deadbeat", "--family", "quartic", "--steps", "3", "--json",
        ],
        vec![
            "steps",
            "--policy",
            "deadbeat",
            "--steps",
            "3",
            "--target-speed",
            "-1",
            "--json",
        ],
    ] {
        let out = pmb(&bad);
        assert_eq!(out.status.code(), Some(2), "{bad:?}: {}", stderr(&out));
        assert_eq!(stderr(&out).lines().count(), 1, "{bad:?}: {}", stderr(&out));
        assert_eq!(stdout_json(&out)["error"]["kind"], "usage", "{bad:?}");
    }
}

#[test]
fn transition_out_writes_figures_that_render() {
    let dir = crate::scratch_dir("studies", "transition-out");
    let out = pmb(&[
        "transition",
        "--from-speed",
        "3",
        "--to-speed",
        "3.5",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    for (name, series) in [("forces.svg", "step 3"), ("apex.svg", "target")] {
        let svg = std::fs::read_to_string(dir.join(name)).unwrap();
        assert!(svg.contains(series), "{name}");
        let pixmap = crate::cli::figures::check_svg(&dir.join(name));
        let drawn = pixmap
            .pixels()
            .iter()
            .filter(|p| p.alpha() > 0 && p.red() < 250)
            .count();
        assert!(drawn > 1000, "{name}: {drawn} drawn pixels");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_doubling_search_finds_what_trying_every_count_finds() {
    // The README's transitions (3 -> 3.5 m/s, 3 -> 4 m/s at 1600 N and 1450 N, 3.5 -> 3 m/s):
    // the planner's doubling and bisection against trying k = 1, 2, 3, ... in turn, and
    // against a cap below the answer (no transition, the capped attempt's reason).
    let opts = GaitOptions {
        verify: false,
        ..GaitOptions::new(1e-10)
    };
    let model = Model::PAPER;
    let cases = [
        (3.0, 3.5, None),
        (3.0, 4.0, Some(1600.0)),
        (3.0, 4.0, Some(1450.0)),
        (3.5, 3.0, None),
    ];
    for (from, to, limit) in cases {
        let spec = TransitionSpec {
            from_speed_mps: from,
            to_speed_mps: to,
            max_force_n: limit,
            ..TransitionSpec::default()
        };
        let study = transition(&spec, &model, &opts).unwrap();
        let k = study.transition.steps_needed;
        let mut ws = Workspace::new();
        let in_turn = pmb::transition::fewest_steps_in_turn::<TakeoffQuintic>(
            &study.from,
            &study.to,
            study.max_force_n,
            k + 2,
            &model,
            &opts,
            &mut ws,
        );
        assert_eq!(in_turn, Some(k), "{from} -> {to} at {limit:?}");
        // The attempts the progress callback sees: doubling to the first feasible count,
        // then bisection; k - 1 infeasible and k feasible among them, about 2 log2 k in all.
        let mut seen = Vec::new();
        let again =
            pmb::studies::transition::transition_with(&spec, &model, &opts, &mut |n, ok| {
                seen.push((n, ok))
            })
            .unwrap();
        assert_eq!(again.transition.steps_needed, k);
        assert!(seen.contains(&(k, true)), "{seen:?}");
        assert!(k == 1 || seen.contains(&(k - 1, false)), "{seen:?}");
        let log = (k as f64).log2().ceil() as usize;
        assert!(seen.len() <= 2 * log + 2, "{k}: {seen:?}");
        if k > 1 {
            let capped = TransitionSpec {
                max_steps: k - 1,
                ..spec
            };
            let e = transition(&capped, &model, &opts).unwrap_err();
            assert!(
                e.to_string().contains(&format!("within {} steps", k - 1)),
                "{e}"
            );
        }
    }
}
