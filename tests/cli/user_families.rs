//! A user's own command (`examples/my_pmb.rs`, `pmb::cli::main_with`): its families run
//! through every command with `pmb`'s arguments, outputs and exit codes. The reference is
//! `pmb` itself: the octic at `k = 0` is the tuned quartic, so both commands must agree.

use super::{json, pmb, stderr};
use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

/// The newest modification time of the sources the example is built from (the facade, the
/// core, the macro, the paper's families and the example itself).
fn newest_source() -> Option<std::time::SystemTime> {
    fn walk(dir: &std::path::Path, newest: &mut Option<std::time::SystemTime>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, newest);
            } else if p.extension().is_some_and(|x| x == "rs")
                && let Ok(t) = e.metadata().and_then(|m| m.modified())
            {
                *newest = (*newest).max(Some(t));
            }
        }
    }
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut newest = None;
    for dir in ["src", "pmb-core/src", "pmb-macros", "generated/src"] {
        walk(&root.join(dir), &mut newest);
    }
    let example = root.join("examples").join("my_pmb.rs");
    let t = std::fs::metadata(example).and_then(|m| m.modified()).ok();
    newest.max(t)
}

/// The example binary, built next to `pmb` (`cargo test` builds the examples). A run of this
/// test binary alone after a source changed (the example older than the newest source), or
/// without the example, builds it with the same cargo. (Comparing with the `pmb` binary
/// instead rebuilt the whole facade in the dev profile on every fresh clone: cargo may link
/// the example before the binary.)
fn my_pmb_path() -> PathBuf {
    let pmb = PathBuf::from(env!("CARGO_BIN_EXE_pmb"));
    let exe = pmb
        .parent()
        .expect("pmb lives in a folder")
        .join("examples")
        .join(format!("my_pmb{}", std::env::consts::EXE_SUFFIX));
    let modified = |p: &std::path::Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    if modified(&exe).is_none() || modified(&exe) < newest_source() {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let status = Command::new(cargo)
            .args(["build", "--example", "my_pmb"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .status()
            .expect("cargo runs");
        assert!(status.success(), "building examples/my_pmb.rs failed");
    }
    exe
}

fn my_pmb(args: &[&str]) -> Output {
    Command::new(my_pmb_path())
        .args(args)
        .output()
        .expect("the my_pmb example runs")
}

/// Equal to `rel`, with an absolute floor of 1e-9 (SI units) for the numbers that vanish by
/// construction (the start force of a fit by acceleration is zero up to round-off, 1e-13 N).
fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + 1e-9
}

/// Every number of a gait object equal to `rel`, but the family's own names.
fn assert_same_gait(a: &Value, b: &Value, rel: f64) {
    let (a, b) = (a.as_object().unwrap(), b.as_object().unwrap());
    for (key, va) in a {
        if matches!(key.as_str(), "family" | "params" | "coefficients") {
            continue;
        }
        let vb = &b[key];
        match (va.as_f64(), vb.as_f64()) {
            (Some(x), Some(y)) => {
                // The verification residual is a difference of two integrations: absolute.
                if key == "verification_error_m" {
                    assert!(x < 1e-6 && y < 1e-6, "{key}: {x} vs {y}");
                } else {
                    assert!(close(x, y, rel), "{key}: {x} vs {y}");
                }
            }
            _ => assert_eq!(va, vb, "{key}"),
        }
    }
}

#[test]
fn octic_at_k_zero_is_the_tuned_quartic_in_gait() {
    let td = ["--theta0-deg", "17.83", "--json"];
    let user = my_pmb(&[&["gait", "--family", "octic", "--param", "k=0"], &td[..]].concat());
    let builtin = pmb(&[&["gait", "--family", "tuned-quartic"], &td[..]].concat());
    assert!(user.status.success(), "{}", stderr(&user));
    assert!(builtin.status.success(), "{}", stderr(&builtin));
    let (u, b) = (json(&user), json(&builtin));
    assert_eq!(u["family"], "octic");
    assert_eq!(u["params"]["k"], 0.0);
    assert_same_gait(&u, &b, 1e-12);
    // Same fitted coefficients, under the octic's names.
    for name in ["a", "b", "c"] {
        let (x, y) = (
            u["coefficients"][name].as_f64(),
            b["coefficients"][name].as_f64(),
        );
        assert!(
            close(x.unwrap(), y.unwrap(), 1e-12),
            "{name}: {x:?} vs {y:?}"
        );
    }
}

#[test]
fn octic_sweep_matches_the_tuned_quartic_cell_by_cell() {
    let dir = crate::scratch_dir("user-families", "sweep");
    let grid = [
        "--theta0-deg",
        "10:30:5",
        "--beta0-deg",
        "2:14:4",
        "--no-figures",
        "--json",
    ];
    let (du, db) = (dir.join("octic"), dir.join("tq"));
    let (du_s, db_s) = (du.to_str().unwrap(), db.to_str().unwrap());
    let user = my_pmb(
        &[
            &[
                "sweep", "--family", "octic", "--param", "k=0", "--out", du_s,
            ],
            &grid[..],
        ]
        .concat(),
    );
    let builtin = pmb(&[
        &["sweep", "--family", "tuned-quartic", "--out", db_s],
        &grid[..],
    ]
    .concat());
    assert!(user.status.success(), "{}", stderr(&user));
    assert!(builtin.status.success(), "{}", stderr(&builtin));
    let (cu, cb) = (
        std::fs::read_to_string(du.join("sweep.csv")).unwrap(),
        std::fs::read_to_string(db.join("sweep.csv")).unwrap(),
    );
    let (lu, lb): (Vec<&str>, Vec<&str>) = (cu.lines().collect(), cb.lines().collect());
    assert_eq!(lu.len(), 1 + 5 * 4);
    assert_eq!(lu.len(), lb.len());
    assert_eq!(lu[0], lb[0]);
    let mut feasible = 0;
    for (ru, rb) in lu[1..].iter().zip(&lb[1..]) {
        for (fu, fb) in ru.split(',').zip(rb.split(',')) {
            match (fu.parse::<f64>(), fb.parse::<f64>()) {
                (Ok(x), Ok(y)) => assert!(close(x, y, 1e-10), "{ru}\n{rb}"),
                _ => assert_eq!(fu, fb, "{ru}\n{rb}"),
            }
        }
        feasible += usize::from(ru.split(',').nth(2) == Some("true"));
    }
    assert!(feasible > 0, "no feasible cell to compare:\n{cu}");
    let (su, sb) = (json(&user), json(&builtin));
    assert_eq!(su["family"], "octic");
    assert_eq!(su["feasible"], sb["feasible"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn octic_optimum_is_no_worse_than_its_tuned_quartic_member() {
    let td = ["--theta0-deg", "17.83", "--json"];
    let opt = my_pmb(
        &[
            &[
                "optimize",
                "--family",
                "octic",
                "--param",
                "k=-100:100",
                "--minimize",
                "max-force",
            ],
            &td[..],
        ]
        .concat(),
    );
    assert!(opt.status.success(), "{}", stderr(&opt));
    let o = json(&opt);
    let tq = json(&pmb(
        &[&["gait", "--family", "tuned-quartic"], &td[..]].concat()
    ));
    let g = &o["gait"];
    assert_eq!(g["family"], "octic");
    let (best, k0) = (
        g["max_force_n"].as_f64().unwrap(),
        tq["max_force_n"].as_f64().unwrap(),
    );
    // k = 0 lies in the bracket, so the minimum cannot be above the tuned quartic's force.
    assert!(
        best <= k0 * (1.0 + 1e-9),
        "optimum {best} N above k = 0's {k0} N"
    );
    let k = g["params"]["k"].as_f64().unwrap();
    assert!((-100.0..=100.0).contains(&k), "k = {k}");
    assert!(g["verification_error_m"].as_f64().unwrap() < 1e-6);
}

#[test]
fn user_command_lists_its_families_and_refuses_unknown_ones() {
    let list = my_pmb(&["families", "--json"]);
    assert!(list.status.success(), "{}", stderr(&list));
    let names: Vec<String> = json(&list)
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["family"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(names.first().map(String::as_str), Some("circle"));
    assert!(names.iter().any(|n| n == "octic") && names.iter().any(|n| n == "cosine-bump"));
    let octic = json(&list)
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["family"] == "octic")
        .cloned();
    assert_eq!(octic.unwrap()["params"]["k"], 0.0);

    let bad = my_pmb(&["gait", "--family", "nonic", "--json"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        stderr(&bad).contains("unknown family `nonic`"),
        "{}",
        stderr(&bad)
    );
    assert!(stderr(&bad).contains("octic"), "{}", stderr(&bad));
    assert_eq!(json(&bad)["error"]["kind"], "usage");

    // The built-in command does not know the user's families.
    let plain = pmb(&["gait", "--family", "octic"]);
    assert_eq!(plain.status.code(), Some(2));

    // A user family's own parameter errors are `pmb`'s.
    let p = my_pmb(&["gait", "--family", "cosine-bump", "--param", "k=1"]);
    assert_eq!(p.status.code(), Some(2));
    assert!(stderr(&p).contains('w'), "{}", stderr(&p));
}

#[test]
fn cosine_bump_runs_a_verified_gait() {
    let out = my_pmb(&[
        "gait",
        "--family",
        "cosine-bump",
        "--theta0-deg",
        "17.83",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    assert!(v["verification_error_m"].as_f64().unwrap() < 1e-6);
    assert_eq!(v["params"]["w"], 2.0);
    // Fitted by position and velocity only: the force starts at its maximum, as the
    // quadratic's does (docs/model.md Table 1, the paths without the acceleration condition).
    assert_eq!(v["profile"], "end-peaked");
    assert!(v["start_force_n"].as_f64().unwrap() > 0.0);
}

#[test]
fn user_families_shard_and_merge_like_the_built_in_ones() {
    let dir = crate::scratch_dir("user-families", "shards");
    let grid = [
        "--family",
        "octic",
        "--param",
        "k=-10",
        "--theta0-deg",
        "10:30:5",
        "--beta0-deg",
        "2:14:4",
    ];
    let whole = dir.join("whole");
    let out = my_pmb(
        &[
            &["sweep", "--no-figures", "--out", whole.to_str().unwrap()],
            &grid[..],
        ]
        .concat(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let mut parts = Vec::new();
    for k in 0..3 {
        let p = dir.join(format!("part{k}"));
        let shard = format!("{k}/3");
        let out = my_pmb(
            &[
                &["sweep", "--shard", &shard, "--out", p.to_str().unwrap()],
                &grid[..],
            ]
            .concat(),
        );
        assert!(out.status.success(), "{}", stderr(&out));
        parts.push(p.to_str().unwrap().to_string());
    }
    let merged = dir.join("merged");
    let mut args = vec!["merge", "--no-figures", "--out", merged.to_str().unwrap()];
    args.extend(parts.iter().map(String::as_str));
    let out = my_pmb(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let read = |d: &std::path::Path| std::fs::read(d.join("sweep.csv")).unwrap();
    assert_eq!(read(&whole), read(&merged));
    // The built-in command cannot read the user's parts: it does not know the family.
    let out = pmb(&[
        "merge",
        "--out",
        dir.join("refused").to_str().unwrap(),
        &parts[0],
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("unknown family `octic`"),
        "{}",
        stderr(&out)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
