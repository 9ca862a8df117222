//! `pmb viability` through the binary (README "Viability"): its files against each other and
//! against single steps of `pmb gait`, and its usage errors (exit 2, kind `usage`, nothing
//! written).

use super::{json, pmb, stderr};

const SLIP_MAP: [&str; 9] = [
    "viability",
    "--family",
    "slip",
    "--height",
    "0.92:1.07:0.05",
    "--speed",
    "1.5:4.5:1",
    "--action",
    "theta0-deg=8:40:8",
];

#[test]
fn the_files_agree_with_each_other_and_with_single_gaits() {
    let dir = crate::scratch_dir("cli", "viability-files");
    let d = dir.to_str().unwrap();
    let mut args = SLIP_MAP.to_vec();
    args.extend(["--out", d, "--json"]);
    let out = pmb(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(
        (
            v["states"].as_u64(),
            v["actions_per_state"].as_u64(),
            v["cells"].as_u64()
        ),
        (Some(16), Some(5), Some(80))
    );
    assert_eq!(v["verified"], false);
    assert_eq!(v["rtol"], 1e-10);
    assert!(v["wall_time_s"].as_f64().unwrap() >= 0.0);
    let qmap = std::fs::read_to_string(dir.join("qmap.csv")).unwrap();
    let mut lines = qmap.lines();
    assert_eq!(
        lines.next(),
        Some(
            "height_m,speed_mps,theta0_deg,success,landing_height_m,landing_speed_mps,failure,viable"
        )
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 80);
    // measure.csv: per state the share of its rows marked viable.
    let measure = std::fs::read_to_string(dir.join("measure.csv")).unwrap();
    let mrows: Vec<Vec<&str>> = measure
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(mrows.len(), 16);
    let mut viable_states = 0;
    for (s, m) in mrows.iter().enumerate() {
        let mine = &rows[s * 5..(s + 1) * 5];
        assert!(mine.iter().all(|r| r[0] == m[0] && r[1] == m[1]));
        let kept = mine.iter().filter(|r| r[7] == "true").count() as f64 / 5.0;
        assert_eq!(m[2].parse::<f64>().unwrap(), kept);
        viable_states += usize::from(kept > 0.0);
    }
    assert_eq!(v["viable_states"].as_u64(), Some(viable_states as u64));
    assert!(
        std::fs::read_to_string(dir.join("viability.svg"))
            .unwrap()
            .starts_with("<svg")
    );
    // A successful row's landing keeps the passive SLIP's energy, `g h + vx^2 / 2`
    // (docs/model.md "Viability"); a stance that fails in the map fails in `pmb gait` at its
    // touch-down (the apex's fall gives vy0 = -sqrt(2 g (h - r0 cos theta0))) with the same
    // kind, and one that succeeds or falls at take-off is a gait there.
    let (g, r0) = (9.807f64, 0.95f64);
    let mut checked = 0;
    for r in &rows {
        let (h, vx, th): (f64, f64, f64) = (
            r[0].parse().unwrap(),
            r[1].parse().unwrap(),
            r[2].parse().unwrap(),
        );
        let y0 = r0 * th.to_radians().cos();
        if h <= y0 {
            assert_eq!((r[3], r[6]), ("false", "no-touch-down"));
            continue;
        }
        let vy = format!("{}", -(2.0 * g * (h - y0)).sqrt());
        let (vxs, ths) = (format!("{vx}"), format!("{th}"));
        let out = pmb(&[
            "gait",
            "--family",
            "slip",
            "--vx",
            &vxs,
            "--vy",
            &vy,
            "--theta0-deg",
            &ths,
            "--json",
        ]);
        let gait = json(&out);
        if r[3] == "true" || r[6] == "falling-takeoff" {
            assert!(out.status.success(), "{r:?}: {gait}");
        } else {
            assert!(!out.status.success(), "{r:?}");
            assert_eq!(gait["error"]["kind"], r[6], "{r:?}");
        }
        if r[3] == "true" {
            let lh: f64 = r[4].parse().unwrap();
            let lv: f64 = r[5].parse().unwrap();
            let (e0, e1) = (g * h + vx * vx / 2.0, g * lh + lv * lv / 2.0);
            assert!((e1 - e0).abs() < 1e-8 * e0, "{r:?}: {e0} J/kg, {e1} J/kg");
            checked += 1;
        }
    }
    assert!(checked > 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn usage_errors_exit_2_before_any_cell_runs() {
    let base = ["--height", "0.9:1:0.05", "--speed", "3:3.2:0.1"];
    let with = |extra: &[&'static str]| {
        let mut v = vec!["viability"];
        v.extend(base);
        v.extend(extra);
        v
    };
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (with(&["--action", "theta0-deg=10:20:5"]), "--family"),
        (
            with(&["--family", "slip", "--action", "theta1=10:20:5"]),
            "--action theta1",
        ),
        (
            with(&["--family", "slip", "--action", "target-height=0.9:1:0.1"]),
            "deadbeat",
        ),
        (
            with(&[
                "--family",
                "tuned-quartic",
                "--action",
                "target-speed=3:4:1",
            ]),
            "deadbeat",
        ),
        (
            with(&["--family", "free-sextic", "--action", "a=-10:0:5"]),
            "theta0-deg=A:B:STEP is required",
        ),
        (
            with(&["--family", "slip", "--action", "theta0-deg=10:20"]),
            "--action theta0-deg",
        ),
        (
            with(&["--family", "slip", "--action", "theta0-deg=0:20:5"]),
            "strictly between 0 and 90",
        ),
        (
            with(&["--family", "slip", "--action", "theta0-deg"]),
            "NAME=A:B:STEP",
        ),
        (
            with(&[
                "--family",
                "slip",
                "--action",
                "theta0-deg=10:20:5",
                "--action",
                "theta0-deg=5:6:1",
            ]),
            "given twice",
        ),
        (
            with(&[
                "--family",
                "slip",
                "--action",
                "theta0-deg=10:20:5",
                "--method",
                "spectral",
            ]),
            "--method spectral",
        ),
        (
            with(&[
                "--family",
                "slip",
                "--action",
                "theta0-deg=10:20:5",
                "--policy",
                "symmetric",
            ]),
            "SLIP",
        ),
        (
            with(&[
                "--policy",
                "deadbeat",
                "--action",
                "theta0-deg=10:20:5",
                "--param",
                "vx1=3",
            ]),
            "--param",
        ),
        (
            with(&[
                "--family",
                "slip",
                "--action",
                "theta0-deg=10:20:5",
                "--max-force",
                "0",
            ]),
            "--max-force",
        ),
        (
            with(&["--family", "slip", "--action", "theta0-deg=1:89:0.0001"]),
            "cells",
        ),
        (
            with(&[
                "--family",
                "takeoff-quintic",
                "--action",
                "theta0-deg=10:20:5",
                "--action",
                "target-height=0:1:0.5",
            ]),
            "target-height",
        ),
        (
            vec![
                "viability",
                "--family",
                "slip",
                "--height",
                "0:1:0.5",
                "--speed",
                "3:3.2:0.1",
                "--action",
                "theta0-deg=10:20:5",
            ],
            "--height",
        ),
        (
            vec![
                "viability",
                "--family",
                "slip",
                "--height",
                "0.9:1:0.05",
                "--speed",
                "-1:3:1",
                "--action",
                "theta0-deg=10:20:5",
            ],
            "--speed",
        ),
    ];
    for (args, needle) in cases {
        let dir = crate::scratch_dir("cli", "viability-usage");
        let mut args = args;
        let d = dir.to_str().unwrap().to_string();
        args.extend(["--out", &d, "--json"]);
        let out = pmb(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(needle), "{args:?}: {}", stderr(&out));
        assert_eq!(json(&out)["error"]["kind"], "usage", "{args:?}");
        assert!(!dir.join("qmap.csv").exists(), "{args:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn the_embedded_command_gives_the_command_line_summary() {
    use pmb::cli::embed::{ViabilityRequest, viability};
    let req = ViabilityRequest {
        family: Some("slip".into()),
        height: "0.92:1.07:0.05".into(),
        speed: "1.5:4.5:1".into(),
        actions: vec![("theta0-deg".into(), "8:40:8".into())],
        ..ViabilityRequest::default()
    };
    let (q, v, mut value) = viability(&req).ok().expect("the README's map");
    let mut args = SLIP_MAP.to_vec();
    args.push("--json");
    let out = pmb(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let mut cli = json(&out);
    for x in [&mut value, &mut cli] {
        x.as_object_mut().unwrap().remove("wall_time_s");
    }
    assert_eq!(value, cli);
    assert_eq!((q.cells.len(), v.measure.len()), (80, 16));
    // A bad argument is the command line's refusal, word for word.
    let bad = ViabilityRequest {
        actions: vec![("theta1".into(), "8:40:8".into())],
        ..req
    };
    let Err(pmb::cli::CliError::Usage(e)) = viability(&bad) else {
        panic!("a usage error")
    };
    let mut args = SLIP_MAP[..7].to_vec();
    args.extend(["--action", "theta1=8:40:8"]);
    let out = pmb(&args);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(stderr(&out).trim(), format!("error: {}", e.0));
}

#[test]
fn an_out_that_is_a_file_is_refused_before_any_cell_runs() {
    let dir = crate::scratch_dir("cli", "viability-out-file");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("not-a-folder");
    std::fs::write(&file, "keep").unwrap();
    let mut args = SLIP_MAP.to_vec();
    args.extend(["--out", file.to_str().unwrap()]);
    let out = pmb(&args);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("exists and is not a folder"),
        "{}",
        stderr(&out)
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A deadbeat map with both take-off targets as actions (3 x 2 states x 3 x 2 x 2 actions,
/// 72 cells), and a symmetric one with a design parameter as an action and a force limit.
const DEADBEAT_MAP: [&str; 14] = [
    "viability",
    "--policy",
    "deadbeat",
    "--height",
    "0.95:1.05:0.05",
    "--speed",
    "2.5:3.5:1",
    "--action",
    "theta0-deg=12:24:6",
    "--action",
    "target-height=0.95:1.05:0.1",
    "--action",
    "target-speed=2.5:3.5:1",
    "--json",
];
const SYMMETRIC_MAP: [&str; 14] = [
    "viability",
    "--family",
    "free-sextic",
    "--height",
    "0.95:1.05:0.05",
    "--speed",
    "2.5:3.5:0.5",
    "--action",
    "theta0-deg=10:22:4",
    "--action",
    "a=-10:0:5",
    "--max-force",
    "3000",
    "--json",
];

/// `pmb ARGS --out DIR` and its summary without the wall time.
fn map_into(args: &[&str], dir: &std::path::Path, extra: &[&str]) -> serde_json::Value {
    let mut a = args.to_vec();
    a.extend(["--out", dir.to_str().unwrap()]);
    a.extend_from_slice(extra);
    let out = pmb(&a);
    assert!(out.status.success(), "{a:?}: {}", stderr(&out));
    let mut v = json(&out);
    v.as_object_mut()
        .unwrap()
        .retain(|k, _| !k.starts_with("wall_time") && k != "files");
    v
}

#[test]
fn merged_shards_give_the_unsharded_map_byte_for_byte() {
    let dir = crate::scratch_dir("cli", "viability-shards");
    for (name, map) in [("deadbeat", &DEADBEAT_MAP), ("symmetric", &SYMMETRIC_MAP)] {
        let full = dir.join(name).join("full");
        let whole = map_into(map, &full, &[]);
        assert!(whole["cells"].as_u64().unwrap() >= 72, "{whole}");
        // Splits into one shard, a few, and more shards than a state has actions; the parts
        // of one split share a folder, and are given as the folder or file by file.
        for n in [1usize, 3, 7] {
            let parts = dir.join(name).join(format!("parts-{n}"));
            let mut files = Vec::new();
            for k in 0..n {
                let part = map_into(map, &parts, &["--shard", &format!("{k}/{n}")]);
                assert_eq!(part["shard"]["k"].as_u64(), Some(k as u64), "{part}");
                assert_eq!(part["cells_total"], whole["cells"]);
                let file = parts.join(format!("viability-part-{k}-of-{n}.json"));
                assert!(file.is_file());
                files.push(file.to_str().unwrap().to_string());
            }
            assert!(
                !parts.join("qmap.csv").exists(),
                "a shard writes its part only"
            );
            let merged = dir.join(name).join(format!("merged-{n}"));
            let mut args = vec!["merge", "--json", "--out", merged.to_str().unwrap()];
            if n == 3 {
                // File by file, in reverse order.
                args.extend(files.iter().rev().map(String::as_str));
            } else {
                args.push(parts.to_str().unwrap());
            }
            let out = pmb(&args);
            assert!(out.status.success(), "{args:?}: {}", stderr(&out));
            let mut v = json(&out);
            assert!(
                v["wall_time_note"]
                    .as_str()
                    .is_some_and(|n| n.contains("sum of the shards' wall times")),
                "{v}"
            );
            v.as_object_mut()
                .unwrap()
                .retain(|k, _| !k.starts_with("wall_time") && k != "files");
            assert_eq!(v, whole, "{name} {n} shards: the summary");
            for f in ["qmap.csv", "measure.csv", "viability.svg"] {
                let (a, b) = (
                    std::fs::read(full.join(f)).unwrap(),
                    std::fs::read(merged.join(f)).unwrap(),
                );
                assert!(
                    a == b,
                    "{name}, {n} shards: {f} differs from the unsharded map's"
                );
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_merge_refuses_parts_that_are_not_one_maps_shards() {
    let dir = crate::scratch_dir("cli", "viability-merge-refusals");
    let parts = dir.join("parts");
    for k in 0..3 {
        map_into(&SLIP_MAP, &parts, &["--json", "--shard", &format!("{k}/3")]);
    }
    let p = |k: usize| {
        parts
            .join(format!("viability-part-{k}-of-3.json"))
            .to_str()
            .unwrap()
            .to_string()
    };
    // Another map (other speeds), a sweep's part, another split.
    let mut other = SLIP_MAP.to_vec();
    other[6] = "1.5:4.5:1.5";
    let other_dir = dir.join("other");
    map_into(&other, &other_dir, &["--json", "--shard", "1/3"]);
    let sweep_dir = dir.join("sweep");
    let out = pmb(&[
        "sweep",
        "--family",
        "circle",
        "--theta0-deg",
        "10:30:20",
        "--beta0-deg",
        "0:20:20",
        "--shard",
        "1/3",
        "--out",
        sweep_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    map_into(&SLIP_MAP, &dir.join("split"), &["--json", "--shard", "1/4"]);
    let file = |d: &str, name: &str| dir.join(d).join(name).to_str().unwrap().to_string();
    let merged = dir.join("merged");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec![p(0), p(2)], "1 of the 3 shards missing: K = 1"),
        (vec![p(0), p(1), p(1), p(2)], "shard 1/3 is given twice"),
        (
            vec![p(0), file("other", "viability-part-1-of-3.json"), p(2)],
            "from different viability maps: spec.speed_mps",
        ),
        (
            vec![p(0), file("sweep", "part-1-of-3.json"), p(2)],
            "is a viability map part but",
        ),
        (
            vec![p(0), file("split", "viability-part-1-of-4.json"), p(2)],
            "different numbers of shards",
        ),
        (
            vec![p(0), p(1), p(2), "--no-figures".into()],
            "--no-figures",
        ),
    ];
    for (given, needle) in cases {
        let mut args = vec!["merge", "--out", merged.to_str().unwrap()];
        args.extend(given.iter().map(String::as_str));
        let out = pmb(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(needle), "{args:?}: {}", stderr(&out));
        assert!(!merged.exists(), "{args:?}: a refused merge writes nothing");
    }
    // A renamed part, and a cell the shard does not own.
    let good = std::fs::read_to_string(p(1)).unwrap();
    let bad = dir.join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    let renamed = bad.join("viability-part-2-of-3.json");
    std::fs::write(&renamed, &good).unwrap();
    let moved = bad.join("moved.json");
    std::fs::write(&moved, good.replacen("{\"index\":1,", "{\"index\":2,", 1)).unwrap();
    for (f, needle) in [
        (&renamed, "its name says 2/3"),
        (&moved, "cell 2 is not the next cell of shard 1/3"),
    ] {
        let out = pmb(&[
            "merge",
            "--out",
            merged.to_str().unwrap(),
            &p(0),
            f.to_str().unwrap(),
            &p(2),
        ]);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        assert!(stderr(&out).contains(needle), "{}", stderr(&out));
    }
    // --shard writes into a folder it is given.
    let mut args = SLIP_MAP.to_vec();
    args.extend(["--shard", "0/2"]);
    let out = pmb(&args);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("--shard K/N needs --out DIR"),
        "{}",
        stderr(&out)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
