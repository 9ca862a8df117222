//! The ground by the foot's position and the deadbeat policy that sees it (docs/model.md
//! "Terrain by the foot's position", "The deadbeat policy that sees the ground") against
//! references computed another way: level stairs against level ground, every foot recomputed
//! from the take-off by its own quadratic and its tread by `floor(x / run)`, a terrain file
//! against the stairs it writes out, and the seeing policy's touch-downs against the target's.

use crate::cli::{json as stdout_json, pmb, stderr};
use pmb::catalog::Catalog;
use pmb::gait::GaitOptions;
use pmb::steps::{Disturbance, Policy, StepsPlan};
use pmb::studies::steps::run;
use pmb::terrain::Ground;
use pmb::{Model, TouchDown};
use serde_json::Value;

/// docs/model.md "Bodies and frames": the paper's leg length and gravity.
const R0: f64 = 0.95;
const G: f64 = 9.807;

fn paper(rtol: f64) -> (TouchDown, Model, GaitOptions) {
    let model = Model::PAPER;
    let opts = GaitOptions::new(rtol);
    let theta0 = pmb::slip::periodic_attack_angle(3.0, -0.5, &model, &opts.stance).unwrap();
    (
        TouchDown::new(theta0, 3.0, -0.5, &model).unwrap(),
        model,
        opts,
    )
}

fn steps_json(args: &[&str]) -> Value {
    let mut all = vec!["steps"];
    all.extend_from_slice(args);
    all.push("--json");
    let out = pmb(&all);
    assert!(out.status.success(), "{all:?}: {}", stderr(&out));
    stdout_json(&out)
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn stairs_of_rise_zero_are_level_ground_bit_for_bit() {
    let (td, model, opts) = paper(1e-10);
    let opts = GaitOptions {
        verify: false,
        ..opts
    };
    let catalog = Catalog::builtin();
    for (name, policy) in [
        ("tuned-quartic", Policy::Symmetric),
        ("takeoff-quintic", Policy::Deadbeat),
        ("takeoff-quintic", Policy::DeadbeatSeen),
        ("slip", Policy::Slip),
    ] {
        let family = catalog.get(name).unwrap();
        let level = StepsPlan {
            steps: 5,
            ground: None,
            disturbances: vec![Disturbance {
                step: 3,
                rise_m: 0.0,
                push_mps: 0.05,
            }],
        };
        let a = run(&family, policy, &td, &level, &model, &[], &opts).unwrap();
        assert!(a.completed(&level), "{name}");
        for run_m in [0.05, 0.3, 0.888] {
            let stairs = StepsPlan {
                ground: Some(Ground::stairs(0.0, run_m, None).unwrap()),
                ..level.clone()
            };
            let b = run(&family, policy, &td, &stairs, &model, &[], &opts).unwrap();
            // Equal as values and in every bit (Debug prints -0.0 apart from 0.0).
            assert_eq!(a, b, "{name} at run {run_m}");
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "{name} at run {run_m}");
        }
    }
}

/// Every touch-down after step 1 recomputed from the step before it: the flight from its
/// take-off down to `r0 cos(theta0') + dh` by the quadratic's descending root, the foot
/// `r0 sin(theta0')` ahead of the COM there; its tread by `floor(x / run)` must be the ground
/// the step reports, or, on an edge, the foot short of the riser above it while the lower
/// tread's own touch-down lies beyond that riser. Returns the number of edges.
fn check_feet_on_treads(v: &Value, rise: f64, run: f64, count: Option<usize>) -> usize {
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(f(&steps[0]["foot_x_m"]), 0.0);
    assert_eq!(f(&steps[0]["ground_m"]), 0.0);
    let last = count.map_or(f64::INFINITY, |c| c as f64);
    let tread = |x: f64| (x / run).floor().clamp(0.0, last);
    let mut edges = 0;
    for w in steps.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let to = &a["takeoff"];
        let (x1, y1, vx1, vy1) = (
            f(&to["x1_m"]),
            f(&to["y1_m"]),
            f(&to["vx1_mps"]),
            f(&to["vy1_mps"]),
        );
        let theta = f(&b["touchdown"]["theta0_deg"]).to_radians();
        let (g0, g1) = (f(&a["ground_m"]), f(&b["ground_m"]));
        let landing = |dh: f64| {
            let h = R0 * theta.cos() + dh;
            let t = (vy1 + (vy1 * vy1 + 2.0 * G * (y1 - h)).sqrt()) / G;
            (t, f(&a["foot_x_m"]) + x1 + vx1 * t + R0 * theta.sin())
        };
        let (t, foot) = landing(g1 - g0);
        let step = b["step"].as_u64().unwrap();
        assert!(
            (foot - f(&b["foot_x_m"])).abs() <= 1e-9,
            "step {step}: {foot} vs {b}"
        );
        assert!(
            (f(&b["touchdown"]["vy0_mps"]) - (vy1 - G * t)).abs() <= 1e-9,
            "step {step}"
        );
        let i = tread(foot);
        if b["foot_on_edge"] == true {
            edges += 1;
            // Short of riser i + 1, standing on the tread above it.
            let riser = (i + 1.0) * run;
            assert!(foot < riser, "step {step}");
            assert!((g1 - (i + 1.0) * rise).abs() <= 1e-12, "step {step}");
            let (_, lower) = landing(g1 - rise - g0);
            assert!(
                lower >= riser,
                "step {step}: the lower tread was consistent"
            );
        } else {
            assert!(
                (g1 - i * rise).abs() <= 1e-12,
                "step {step}: foot {foot} on tread {i}, ground {g1}"
            );
        }
    }
    edges
}

#[test]
fn every_foot_lies_on_the_tread_its_stance_stood_on() {
    // Up, seen: the foot lands about three treads further each step.
    let up = steps_json(&[
        "--policy",
        "deadbeat-seen",
        "--steps",
        "12",
        "--stairs",
        "0.02:0.3",
    ]);
    assert_eq!(up["completed"], true, "{up}");
    assert_eq!(up["ground"]["kind"], "stairs");
    let edges = check_feet_on_treads(&up, 0.02, 0.3, None);
    let last = up["steps"].as_array().unwrap().last().unwrap();
    assert!(f(&last["ground_m"]) > 0.3, "{last}");
    // Down, blind and passive, at a run that puts treads under the flight.
    // (The passive SLIP drifts: it bounces back at step 7 of these stairs.)
    for (policy, steps) in [("deadbeat", "8"), ("slip", "5")] {
        let down = steps_json(&[
            "--policy",
            policy,
            "--steps",
            steps,
            "--stairs",
            "-0.01:0.2:20",
        ]);
        assert_eq!(down["completed"], true, "{policy}: {down}");
        // Going down there is always a consistent tread: no edge.
        assert_eq!(
            check_feet_on_treads(&down, -0.01, 0.2, Some(20)),
            0,
            "{policy}"
        );
    }
    // The seen climb above crosses risers at many phases; some land on an edge (the rule is
    // exercised), not all.
    assert!(edges > 0, "no edge landing to check");
}

#[test]
fn a_terrain_file_of_the_stairs_gives_the_same_steps() {
    let dir = crate::scratch_dir("terrain", "file");
    std::fs::create_dir_all(&dir).unwrap();
    for (policy, rise, run, count, steps) in [
        ("deadbeat-seen", 0.02, 0.3, 6usize, "8"),
        ("slip", -0.015, 0.25, 5, "5"),
    ] {
        let path = dir.join(format!("{policy}.csv"));
        let mut text = String::from("x_m,height_m\n");
        for i in 1..=count {
            text.push_str(&format!("{},{}\n", i as f64 * run, i as f64 * rise));
        }
        std::fs::write(&path, text).unwrap();
        let preset = format!("{rise}:{run}:{count}");
        let a = steps_json(&["--policy", policy, "--steps", steps, "--stairs", &preset]);
        let b = steps_json(&[
            "--policy",
            policy,
            "--steps",
            steps,
            "--terrain-file",
            path.to_str().unwrap(),
        ]);
        assert_eq!(a["completed"], true, "{policy}: {a}");
        assert_eq!(a["steps"], b["steps"], "{policy}");
        assert_eq!(b["ground"]["kind"], "table");
        // The ground reaches the last tread.
        let top = count as f64 * rise;
        assert!(
            a["steps"]
                .as_array()
                .unwrap()
                .iter()
                .any(|s| f(&s["ground_m"]) == top),
            "{policy}: never reached {top}"
        );
    }
}

#[test]
fn bad_terrain_files_are_refused_naming_the_line() {
    let dir = crate::scratch_dir("terrain", "bad");
    std::fs::create_dir_all(&dir).unwrap();
    for (name, text, line) in [
        ("header", "x,h\n0.5,0.1\n", "line 1"),
        ("letters", "x_m,height_m\n0.5,0.1\n0.9,abc\n", "line 3"),
        ("three", "x_m,height_m\n0.5,0.1,7\n", "line 2"),
        ("one", "x_m,height_m\n\n0.5\n", "line 3"),
        ("infinite", "x_m,height_m\n0.5,inf\n", "line 2"),
        ("nan", "x_m,height_m\nNaN,0.1\n", "line 2"),
        (
            "unsorted",
            "x_m,height_m\n0.5,0.1\n1.0,0.2\n0.8,0.3\n",
            "line 4",
        ),
        ("repeated", "x_m,height_m\n0.5,0.1\n0.5,0.2\n", "line 3"),
        ("origin", "x_m,height_m\n-1,0.1\n0.5,0.2\n", "line 2"),
        ("empty", "", "empty"),
        ("no-rows", "x_m,height_m\n", "no rows"),
    ] {
        let path = dir.join(format!("{name}.csv"));
        std::fs::write(&path, text).unwrap();
        let p = path.to_str().unwrap();
        for json in [false, true] {
            let mut args = vec![
                "steps",
                "--policy",
                "slip",
                "--steps",
                "3",
                "--terrain-file",
                p,
            ];
            if json {
                args.push("--json");
            }
            let out = pmb(&args);
            let err = stderr(&out);
            assert_eq!(out.status.code(), Some(2), "{name}: {err}");
            assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
            assert!(err.starts_with("error: --terrain-file "), "{name}: {err}");
            assert!(err.contains(line), "{name}: `{line}` not in {err}");
            assert!(!err.contains("panicked"), "{name}: {err}");
        }
    }
    let missing = dir.join("missing.csv");
    let out = pmb(&[
        "steps",
        "--policy",
        "slip",
        "--steps",
        "3",
        "--terrain-file",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("cannot read it"));
    // Bad presets and mixing the grounds are usage errors too.
    for bad in [
        &["--stairs", "0.1"][..],
        &["--stairs", "0.1:0"],
        &["--stairs", "0.1:0.3:0"],
        &["--stairs", "x:0.3"],
        &["--stairs", "0.1:0.3", "--terrain", "2:0.1"],
        &["--stairs", "0.1:0.3", "--terrain-file", "a.csv"],
    ] {
        let mut args = vec!["steps", "--policy", "slip", "--steps", "3"];
        args.extend_from_slice(bad);
        let out = pmb(&args);
        assert_eq!(out.status.code(), Some(2), "{bad:?}: {}", stderr(&out));
        assert!(!stderr(&out).contains("panicked"), "{bad:?}");
    }
    let out = pmb(&["stability", "--policy", "deadbeat-seen"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
}

#[test]
fn the_seeing_policy_lands_as_on_level_ground_where_the_blind_one_does_not() {
    // The target: the start gait, apex h* = y0 + vy0^2 / (2 g) above its ground, vx 3 m/s.
    let (td, _, _) = paper(1e-10);
    let h_star = td.y0 + 0.25 / (2.0 * G);
    let dh = 0.008;
    let terrain = format!("2:{dh}");
    let seen = steps_json(&[
        "--policy",
        "deadbeat-seen",
        "--steps",
        "4",
        "--terrain",
        &terrain,
    ]);
    let blind = steps_json(&[
        "--policy",
        "deadbeat",
        "--steps",
        "4",
        "--terrain",
        &terrain,
    ]);
    assert_eq!(
        (&seen["completed"], &blind["completed"]),
        (&true.into(), &true.into())
    );
    // The step after the step up: apex above its own ground and speed are the target's.
    let above = |v: &Value, k: usize| {
        let s = &v["steps"][k];
        let prev = if k == 0 {
            0.0
        } else {
            f(&v["steps"][k - 1]["ground_m"])
        };
        (
            f(&s["apex_before"]["height_m"]) - (f(&s["ground_m"]) - prev),
            f(&s["touchdown"]["vx0_mps"]),
            f(&s["touchdown"]["vy0_mps"]),
        )
    };
    let (h, vx, vy) = above(&seen, 1);
    assert!((h - h_star).abs() <= 1e-9, "{h} vs {h_star}");
    assert!(
        (vx - 3.0).abs() <= 1e-9 && (vy + 0.5).abs() <= 1e-9,
        "{vx} {vy}"
    );
    // Seen, the step up is planned at step 1: its apex is dh higher above step 1's ground.
    let a1 = f(&seen["steps"][0]["apex_after"]["height_m"]);
    assert!((a1 - (h_star + dh)).abs() <= 1e-9, "{a1}");
    let (h, _, vy) = above(&blind, 1);
    assert!((h - h_star).abs() > 1e-3, "blind: {h}");
    // Blind, it lands slower than the target: vy0 from the apex h* - dh above the new ground.
    let slow = -(2.0 * G * (h_star - dh - td.y0)).sqrt();
    assert!((vy - slow).abs() <= 1e-9, "blind: {vy} vs {slow}");
    assert!((vy + 0.5).abs() > 1e-2, "blind: {vy}");
    // Over stairs, every touch-down the seeing policy makes is the target's.
    let stairs = steps_json(&[
        "--policy",
        "deadbeat-seen",
        "--steps",
        "10",
        "--stairs",
        "0.02:0.3",
    ]);
    for k in 1..10 {
        let (h, vx, vy) = above(&stairs, k);
        assert!(
            (h - h_star).abs() <= 1e-9 && (vx - 3.0).abs() <= 1e-9 && (vy + 0.5).abs() <= 1e-9,
            "step {}: {h} {vx} {vy}",
            k + 1
        );
    }
}

#[test]
fn a_seeing_plan_with_no_consistent_tread_flies_the_last_plan() {
    // A 5 mm step down placed between where the level plan's foot lands and where the plan
    // for the lower ground would put its foot at the upper ground's height: planned for the
    // upper tread the foot passes the edge, planned for the lower one it stops short of it.
    let (td, _, _) = paper(1e-10);
    let h_star = td.y0 + 0.25 / (2.0 * G);
    let d = 0.005;
    let level = steps_json(&["--policy", "deadbeat-seen", "--steps", "1"]);
    let x_level = f(&level["steps"][0]["step_length_m"]);
    let low = steps_json(&[
        "--policy",
        "deadbeat-seen",
        "--steps",
        "2",
        "--terrain",
        &format!("2:-{d}"),
    ]);
    let to = &low["steps"][0]["takeoff"];
    let (x1, y1, vx1, vy1) = (
        f(&to["x1_m"]),
        f(&to["y1_m"]),
        f(&to["vx1_mps"]),
        f(&to["vy1_mps"]),
    );
    let theta = td.theta0;
    let t_up = (vy1 + (vy1 * vy1 + 2.0 * G * (y1 - R0 * theta.cos())).sqrt()) / G;
    let x_short = x1 + vx1 * t_up + R0 * theta.sin();
    assert!(x_short < x_level, "{x_short} {x_level}");
    let riser = 0.5 * (x_short + x_level);
    let dir = crate::scratch_dir("terrain", "cycle");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("down.csv");
    std::fs::write(&path, format!("x_m,height_m\n{riser},-{d}\n")).unwrap();
    let v = steps_json(&[
        "--policy",
        "deadbeat-seen",
        "--steps",
        "2",
        "--terrain-file",
        path.to_str().unwrap(),
    ]);
    assert_eq!(v["completed"], true, "{v}");
    let s2 = &v["steps"][1];
    // The last plan (for the lower ground) is flown and lands on the upper tread, short of
    // the riser: its apex h* - d above that ground, so it lands slower than the target.
    assert_eq!(f(&s2["ground_m"]), 0.0, "{s2}");
    assert!((f(&s2["foot_x_m"]) - x_short).abs() <= 1e-9, "{s2}");
    assert!(f(&s2["foot_x_m"]) < riser);
    let vy = -(2.0 * G * (h_star - d - td.y0)).sqrt();
    assert!((f(&s2["touchdown"]["vy0_mps"]) - vy).abs() <= 1e-9, "{s2}");
    assert!((f(&s2["apex_before"]["height_m"]) - (h_star - d)).abs() <= 1e-9);
}
