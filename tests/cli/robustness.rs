//! `pmb robustness` against independent references: the symmetric re-plan's largest step up
//! is the closed form `vy0^2 / (2 g)` (the apex must clear the raised touch-down height), and
//! every reported height is reproduced by `pmb steps --terrain 2:DH` (survives at it, fails at
//! the height named beyond it, with the same cause), every stair rise by
//! `pmb steps --stairs RISE:0.3`.

use super::{json, pmb, stderr};

fn steps_at(policy: &str, family: Option<&str>, steps: &str, rise: f64) -> serde_json::Value {
    steps_on(policy, family, steps, "--terrain", &format!("2:{rise}"))
}

fn steps_on(
    policy: &str,
    family: Option<&str>,
    steps: &str,
    flag: &str,
    ground: &str,
) -> serde_json::Value {
    let mut args = vec![
        "steps", "--policy", policy, "--steps", steps, flag, ground, "--json",
    ];
    if let Some(f) = family {
        args.extend(["--family", f]);
    }
    let out = pmb(&args);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    json(&out)
}

#[test]
fn robustness_heights_are_reproduced_by_steps_and_match_the_closed_form() {
    let out = pmb(&["robustness", "--steps", "6", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(
        (v["steps"].as_u64(), v["max_force_n"].is_null()),
        (Some(6), true)
    );
    let policies = v["policies"].as_array().unwrap();
    assert_eq!(policies.len(), 4);
    assert_eq!(v["stair_run_m"], 0.3);
    for p in policies {
        let policy = p["policy"].as_str().unwrap();
        let family = (policy == "symmetric").then_some("tuned-quartic");
        for (dir, sign) in [("step_up", 1.0), ("step_down", -1.0)] {
            let m = &p[dir];
            let h = m["max_m"].as_f64().unwrap();
            let ok = steps_at(policy, family, "6", sign * h);
            assert_eq!(ok["completed"], true, "{policy} {dir} at {h}: {ok}");
            if let Some(b) = m["fails_beyond"].as_object() {
                let beyond = b["height_m"].as_f64().unwrap();
                assert!(
                    beyond - h <= 1e-3 + 1e-12 && beyond > h,
                    "{policy} {dir}: {m}"
                );
                let bad = steps_at(policy, family, "6", sign * beyond);
                assert_eq!(bad["completed"], false, "{policy} {dir} at {beyond}");
                assert_eq!(bad["failure"]["kind"], b["kind"], "{policy} {dir}");
            } else {
                assert_eq!(m["at_search_end"], true);
            }
        }
        // The stairs up at the default run of 0.3 m.
        let m = &p["stairs"];
        let h = p["max_stair_rise_m"].as_f64().unwrap();
        assert_eq!(m["max_m"].as_f64(), Some(h));
        assert_eq!(p["fails_beyond"]["stairs"], m["fails_beyond"]);
        let ok = steps_on(policy, family, "6", "--stairs", &format!("{h}:0.3"));
        assert_eq!(ok["completed"], true, "{policy} stairs at {h}: {ok}");
        let b = m["fails_beyond"]
            .as_object()
            .expect("stairs fail within 0.5 m");
        let beyond = b["height_m"].as_f64().unwrap();
        assert!(beyond - h <= 1e-3 + 1e-12 && beyond > h, "{policy}: {m}");
        let bad = steps_on(policy, family, "6", "--stairs", &format!("{beyond}:0.3"));
        assert_eq!(bad["completed"], false, "{policy} stairs at {beyond}");
        assert_eq!(bad["failure"]["kind"], b["kind"], "{policy} stairs");
        assert_eq!(bad["failure"]["step"], b["step"], "{policy} stairs");
    }
    // Seeing the ground, the deadbeat policy climbs stairs the blind one cannot.
    let rise = |name: &str| {
        policies.iter().find(|p| p["policy"] == name).unwrap()["max_stair_rise_m"]
            .as_f64()
            .unwrap()
    };
    assert!(rise("deadbeat-seen") > 5.0 * rise("deadbeat"), "{v}");
    // The symmetric re-plan lands at its touch-down height only while the apex clears it:
    // the largest step up is vy0^2 / (2 g) (docs/model.md "Flight, step and cost of transport").
    let symmetric = policies
        .iter()
        .find(|p| p["policy"] == "symmetric")
        .unwrap();
    let closed = 0.5f64.powi(2) / (2.0 * 9.807);
    let up = symmetric["max_step_up_m"].as_f64().unwrap();
    assert!(up <= closed && up > closed - 1e-3, "{up} vs {closed}");
    // A force limit can only lower a margin; usage errors are exit 2.
    let limited = json(&pmb(&[
        "robustness",
        "--policy",
        "deadbeat",
        "--steps",
        "6",
        "--max-force",
        "1500",
        "--json",
    ]));
    let free = policies.iter().find(|p| p["policy"] == "deadbeat").unwrap();
    let l = &limited["policies"][0];
    assert!(l["max_step_down_m"].as_f64().unwrap() <= free["max_step_down_m"].as_f64().unwrap());
    assert_eq!(limited["max_force_n"], 1500.0);
    for bad in [
        &["robustness", "--steps", "1"][..],
        &["robustness", "--max-force", "-3"][..],
        &["robustness", "--stair-run", "0"][..],
    ] {
        assert_eq!(pmb(bad).status.code(), Some(2), "{bad:?}");
    }
}

#[test]
fn robustness_over_speeds_is_reproduced_by_steps_at_each_speed() {
    let dir = crate::scratch_dir("robustness", "speeds");
    let out = pmb(&[
        "robustness",
        "--steps",
        "4",
        "--speeds",
        "3:3.5:0.5",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    let speeds = v["speeds"].as_array().unwrap();
    assert_eq!(speeds.len(), 2);
    assert_eq!(v["vy_mps"], -0.5);
    for (row, vx) in speeds.iter().zip(["3", "3.5"]) {
        assert_eq!(row["vx_mps"].as_f64(), Some(vx.parse().unwrap()));
        let policies = row["policies"].as_array().unwrap();
        assert_eq!(policies.len(), 4, "{row}");
        for p in policies {
            let policy = p["policy"].as_str().unwrap();
            assert!(p.get("error").is_none(), "{vx} {policy}: {p}");
            let family = (policy == "symmetric").then_some("tuned-quartic");
            // Each height at this speed: `pmb steps --vx V` survives at it, fails beyond it.
            for (key, flag, ground) in [("step_up", "--terrain", "2:"), ("stairs", "--stairs", "")]
            {
                let m = &p[key];
                let h = m["max_m"].as_f64().unwrap();
                let tail = if key == "stairs" { ":0.3" } else { "" };
                let run = |height: f64| {
                    let g = format!("{ground}{height}{tail}");
                    let mut args = vec![
                        "steps", "--policy", policy, "--steps", "4", "--vx", vx, flag, &g, "--json",
                    ];
                    if let Some(f) = family {
                        args.extend(["--family", f]);
                    }
                    let out = pmb(&args);
                    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
                    json(&out)
                };
                assert_eq!(run(h)["completed"], true, "{vx} {policy} {key} at {h}");
                if let Some(b) = m["fails_beyond"].as_object() {
                    let beyond = b["height_m"].as_f64().unwrap();
                    assert!(beyond > h && beyond - h <= 1e-3 + 1e-12);
                    let bad = run(beyond);
                    assert_eq!(bad["completed"], false, "{vx} {policy} {key} at {beyond}");
                    assert_eq!(bad["failure"]["kind"], b["kind"]);
                }
            }
        }
    }
    // The figure: three panels, a line per policy in each.
    let svg = std::fs::read_to_string(dir.join("robustness.svg")).unwrap();
    assert_eq!(svg.matches("<svg").count(), 4, "one outer and three panels");
    for title in ["step up", "step down", "stairs up"] {
        assert!(svg.contains(title), "{title}");
    }
    for policy in ["symmetric", "deadbeat-seen", "slip"] {
        assert_eq!(svg.matches(&format!("\n{policy}\n")).count(), 3, "{policy}");
    }
    for bad in [
        &["robustness", "--speeds", "3:2:0.5"][..],
        &["robustness", "--speeds", "0:1:0.5"][..],
        &["robustness", "--speeds", "3:4:0.5", "--vx", "3"][..],
        &["robustness", "--out", "x"][..],
    ] {
        let out = pmb(bad);
        assert_eq!(out.status.code(), Some(2), "{bad:?}: {}", stderr(&out));
    }
}

/// The report's section "Stairs and viability" runs the same studies as the commands: its
/// margins are `pmb robustness --json`'s, its staircase run `pmb steps --stairs`'s and its
/// maps' counts and measures `pmb viability --json`'s at the same grid, for every policy.
#[test]
fn the_reports_stairs_and_viability_study_is_what_the_commands_give() {
    use pmb::studies::rough_ground::{HEIGHTS_M, SPEEDS_MPS, THETA0_DEG, rough_ground};
    let model = pmb::Model::PAPER;
    let opts = pmb::gait::GaitOptions::new(1e-10);
    let td = pmb::studies::paper::reference_touchdown(&model, &opts.stance).unwrap();
    let s = rough_ground(&td, &model, &opts).unwrap();
    let cli = json(&pmb(&["robustness", "--json"]));
    let rows = cli["policies"].as_array().unwrap();
    assert_eq!(rows.len(), s.margins.len());
    for ((policy, ours), theirs) in s.margins.iter().zip(rows) {
        let ours = ours.as_ref().unwrap();
        assert_eq!(theirs["policy"], policy.as_str());
        assert_eq!(theirs["family"], ours.family.as_str());
        for (key, m) in [
            ("max_step_up_m", &ours.step_up),
            ("max_step_down_m", &ours.step_down),
            ("max_stair_rise_m", &ours.stairs),
        ] {
            assert_eq!(theirs[key].as_f64(), Some(m.max_m), "{policy:?} {key}");
        }
    }
    // The staircase run is `pmb steps --policy deadbeat-seen --stairs RISE:RUN`: the same
    // feet on the same treads.
    let st = s.staircase.as_ref().unwrap();
    let cli = json(&pmb(&[
        "steps",
        "--policy",
        "deadbeat-seen",
        "--stairs",
        &format!("{}:{}", st.rise_m, st.run_m),
        "--steps",
        &st.run.steps.len().to_string(),
        "--json",
    ]));
    let theirs = cli["steps"].as_array().unwrap();
    assert_eq!(theirs.len(), st.run.steps.len());
    for (ours, theirs) in st.run.steps.iter().zip(theirs) {
        assert_eq!(theirs["foot_x_m"].as_f64(), Some(ours.foot_x_m));
        assert_eq!(theirs["ground_m"].as_f64(), Some(ours.ground_m));
        assert_eq!(theirs["feasible"].as_bool(), Some(ours.feasible()));
    }
    assert!(st.run.steps.iter().all(|r| r.feasible()));
    let grid = |(a, b, s): (f64, f64, f64)| format!("{a}:{b}:{s}");
    for (q, v) in &s.maps {
        let out = pmb(&[
            "viability",
            "--policy",
            q.spec.policy.as_str(),
            "--family",
            q.spec.family.as_str(),
            "--height",
            &grid(HEIGHTS_M),
            "--speed",
            &grid(SPEEDS_MPS),
            "--action",
            &format!("theta0-deg={}", grid(THETA0_DEG)),
            "--json",
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        let theirs = json(&out);
        let viable = v.viable.iter().filter(|&&x| x).count();
        let mean = v.measure.iter().sum::<f64>() / v.measure.len() as f64;
        assert_eq!(theirs["states"].as_u64(), Some(q.states() as u64));
        assert_eq!(theirs["viable_states"].as_u64(), Some(viable as u64));
        assert_eq!(
            theirs["successful_cells"].as_u64(),
            Some(q.counts().0 as u64)
        );
        let m = theirs["mean_measure"].as_f64().unwrap();
        assert!(
            (m - mean).abs() <= 1e-15,
            "{}: {m} vs {mean}",
            q.spec.policy.as_str()
        );
    }
}
