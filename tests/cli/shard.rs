//! Sweeps split across machines (README "Sweeps on a cluster"): the shards of any split
//! (`pmb sweep --shard K/N`), merged (`pmb merge`), give the unsharded sweep's `sweep.csv`
//! and maps byte for byte and its `summary.json` but for the wall time; a merge refuses
//! parts that are not exactly one sweep's N shards.

use super::{json, pmb, stderr};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Output;

/// 5 x 4 = 20 cells, 12 of them infeasible (singular-path, stops-before-mid-stance, with
/// their failure times).
const TUNED: &[&str] = &[
    "--family",
    "tuned-quartic",
    "--theta0-deg",
    "5:85:20",
    "--beta0-deg",
    "0:60:20",
];

/// Every spec field away from its default: parameters, speed, model, tolerance, the
/// verification errors and the step frequency limit (4 x 4 cells, 2 infeasible).
const FREE_SEXTIC: &[&str] = &[
    "--family",
    "free-sextic",
    "--param",
    "a=-5",
    "--verify",
    "--max-step-frequency",
    "3.2",
    "--speed",
    "3.5",
    "--mass",
    "70",
    "--rtol",
    "1e-9",
    "--theta0-deg",
    "10:40:10",
    "--beta0-deg",
    "2:32:10",
];

/// The time planner and fit failures (no failure time): 3 x 3 cells, 6 infeasible.
const CIRCLE: &[&str] = &[
    "--family",
    "circle",
    "--method",
    "time",
    "--theta0-deg",
    "10:50:20",
    "--beta0-deg",
    "0:40:20",
];

fn scratch(name: &str) -> PathBuf {
    crate::scratch_dir("shard", name)
}

fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 scratch path")
}

/// `pmb ARGS`, which must succeed.
fn ok(args: &[&str]) -> Output {
    let out = pmb(args);
    assert!(out.status.success(), "pmb {args:?}: {}", stderr(&out));
    out
}

/// `pmb sweep GRID EXTRA... --out OUT`.
fn sweep(grid: &[&str], extra: &[&str], out: &Path) -> Output {
    let mut args = vec!["sweep"];
    args.extend_from_slice(grid);
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--out", s(out)]);
    ok(&args)
}

/// Runs the N shards of `grid` into `dir/parts/K` and returns their folders.
fn shards(grid: &[&str], n: usize, dir: &Path) -> Vec<PathBuf> {
    (0..n)
        .map(|k| {
            let part = dir.join("parts").join(k.to_string());
            sweep(grid, &["--shard", &format!("{k}/{n}")], &part);
            part
        })
        .collect()
}

/// `pmb merge --out OUT PARTS...`.
fn merge(out: &Path, parts: &[PathBuf], extra: &[&str]) -> Output {
    let mut args = vec!["merge", "--out", s(out)];
    args.extend(parts.iter().map(|p| s(p)));
    args.extend_from_slice(extra);
    ok(&args)
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// summary.json parsed, without its wall-time fields (`wall_time_s`, and the merge's
/// `wall_time_note`).
fn summary(dir: &Path) -> Value {
    let mut v: Value = serde_json::from_slice(&read(&dir.join("summary.json"))).unwrap();
    v.as_object_mut()
        .unwrap()
        .retain(|k, _| !k.starts_with("wall_time"));
    v
}

/// The merged folder holds what the unsharded one does, byte for byte but the summary's
/// wall time (summed over the shards, and said so).
fn assert_same_outputs(full: &Path, merged: &Path, what: &str) {
    for f in ["sweep.csv", "cot.svg", "max_force.svg"] {
        assert!(
            read(&full.join(f)) == read(&merged.join(f)),
            "{what}: {f} differs from the unsharded sweep's"
        );
    }
    assert_eq!(summary(full), summary(merged), "{what}: summary.json");
    let m: Value = serde_json::from_slice(&read(&merged.join("summary.json"))).unwrap();
    assert!(m["wall_time_s"].as_f64().unwrap() >= 0.0, "{what}");
    assert!(
        m["wall_time_note"]
            .as_str()
            .is_some_and(|n| n.contains("sum of the shards' wall times")),
        "{what}: {m}"
    );
    let mut names: Vec<String> = std::fs::read_dir(merged)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["cot.svg", "max_force.svg", "summary.json", "sweep.csv"],
        "{what}"
    );
}

/// The readable summary without the lines that name folders or times.
fn readable(out: &Output) -> Vec<String> {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| !l.starts_with("  wrote ") && !l.starts_with("  wall time "))
        .map(str::to_string)
        .collect()
}

#[test]
fn merged_shards_equal_the_unsharded_sweep_for_any_split() {
    let dir = scratch("splits");
    let full = dir.join("full");
    let full_out = sweep(TUNED, &[], &full);
    // The unsharded sweep is deterministic (so byte equality below means something), and
    // the grid has infeasible cells with failure times to carry.
    let again = dir.join("again");
    sweep(TUNED, &[], &again);
    for f in ["sweep.csv", "summary.json", "cot.svg", "max_force.svg"] {
        if f != "summary.json" {
            assert!(read(&full.join(f)) == read(&again.join(f)), "{f}");
        }
    }
    let csv = String::from_utf8(read(&full.join("sweep.csv"))).unwrap();
    assert_eq!(csv.lines().count(), 21);
    assert!(csv.contains(",false,stops-before-mid-stance,") && csv.contains(",true,,"));
    // One shard, fewer shards than cells (uneven shares), and more shards than cells (5 of
    // the 25 hold no cell and still write a valid part).
    for n in [1, 3, 7, 25] {
        let at = dir.join(format!("n{n}"));
        let parts = shards(TUNED, n, &at);
        let cells: Vec<usize> = parts
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let file = p.join(format!("part-{k}-of-{n}.json"));
                let v: Value = serde_json::from_slice(&read(&file)).unwrap();
                assert_eq!(v["format"], "pmb-sweep-part");
                assert_eq!(v["version"], 2);
                assert_eq!(v["spec"]["declaration"], Value::Null, "a compiled family");
                assert_eq!(v["cells_total"], 20);
                let only: Vec<_> = std::fs::read_dir(p).unwrap().collect();
                assert_eq!(only.len(), 1, "a shard writes its part file only");
                v["cells"].as_array().unwrap().len()
            })
            .collect();
        assert_eq!(cells.iter().sum::<usize>(), 20, "N = {n}: {cells:?}");
        assert!(cells.iter().max().unwrap() - cells.iter().min().unwrap() <= 1);
        let merged = at.join("merged");
        let out = merge(&merged, &parts, &[]);
        assert_same_outputs(&full, &merged, &format!("N = {n}"));
        assert_eq!(readable(&out), readable(&full_out), "N = {n}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_spec_field_round_trips_through_the_parts() {
    let dir = scratch("spec");
    // Parts in one shared folder (given once), and part files given one by one.
    let full = dir.join("full");
    sweep(FREE_SEXTIC, &["--json"], &full);
    let shared = dir.join("shared");
    for k in 0..3 {
        let out = sweep(
            FREE_SEXTIC,
            &["--shard", &format!("{k}/3"), "--json"],
            &shared,
        );
        let v = json(&out);
        assert_eq!(v["shard"]["k"], k);
        assert_eq!(v["cells_total"], 16);
        assert!(v["note"].as_str().unwrap().contains("pmb merge"), "{v}");
    }
    let merged = dir.join("merged");
    let out = merge(&merged, std::slice::from_ref(&shared), &["--json"]);
    assert_same_outputs(&full, &merged, "free-sextic, one shared folder");
    // --json prints the summary.json it wrote.
    let printed = json(&out);
    let written: Value = serde_json::from_slice(&read(&merged.join("summary.json"))).unwrap();
    assert_eq!(printed, written);
    assert_eq!(written["params"]["a"], -5.0);
    assert_eq!(written["verified"], true);
    assert_eq!(written["max_step_frequency_hz"], 3.2);
    assert!(written["above_step_frequency_limit"].as_u64().unwrap() > 0);

    let full = dir.join("circle-full");
    sweep(CIRCLE, &[], &full);
    let files: Vec<PathBuf> = shards(CIRCLE, 4, &dir.join("circle"))
        .iter()
        .enumerate()
        .map(|(k, p)| p.join(format!("part-{k}-of-4.json")))
        .rev()
        .collect();
    let merged = dir.join("circle-merged");
    merge(&merged, &files, &[]);
    assert_same_outputs(&full, &merged, "circle, part files in reverse order");
    let csv = String::from_utf8(read(&merged.join("sweep.csv"))).unwrap();
    assert!(csv.contains(",false,fit-failed,,,,,,,,,,,,,,,\n"), "{csv}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Exit 2, one line `error: ...` naming `names`, nothing on stdout and no folder `out`.
fn assert_refused(args: &[&str], names: &str, out: &Path) {
    let o = pmb(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    assert!(err.contains(names), "{args:?}: `{names}` not in: {err}");
    assert!(o.stdout.is_empty(), "{args:?}");
    assert!(!out.exists(), "{args:?}: wrote {}", out.display());
}

#[test]
fn bad_shard_values_exit_2_with_one_line() {
    let dir = scratch("bad-shard");
    let out = dir.join("out");
    let cases = [
        ("3/3", "K must be less than N"),
        ("7/3", "0/3 to 2/3"),
        ("0/0", "N must be at least 1"),
        (
            "1/1",
            "K must be less than N: shards are numbered 0 to N-1, so the only shard is 0/1",
        ),
        ("-1/3", "give K/N"),
        ("1", "give K/N"),
        ("a/3", "give K/N"),
        ("1.5/3", "give K/N"),
        ("1/", "give K/N"),
        ("/3", "give K/N"),
        ("1/3/4", "give K/N"),
        (" 1/3", "give K/N"),
        ("99999999999999999999999/3", "too large"),
    ];
    for (value, names) in cases {
        let mut args = vec!["sweep"];
        args.extend_from_slice(TUNED);
        args.extend_from_slice(&["--shard", value, "--out", s(&out)]);
        assert_refused(&args, names, &out);
        assert_refused(&args, "--shard", &out);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn merge_refuses_parts_that_are_not_one_whole_sweep() {
    let dir = scratch("refused");
    let parts = shards(TUNED, 4, &dir);
    let out = dir.join("out");
    let refused = |given: &[PathBuf], names: &str| {
        let mut args = vec!["merge", "--out", s(&out)];
        args.extend(given.iter().map(|p| s(p)));
        assert_refused(&args, names, &out);
    };
    // Missing shards are listed.
    refused(&parts[..1], "3 of the 4 shards missing: K = 1, 2, 3");
    refused(&[parts[0].clone(), parts[2].clone()], "K = 1, 3");
    // One shard twice (its folder and its file).
    let mut twice = parts.clone();
    twice.push(parts[2].join("part-2-of-4.json"));
    refused(&twice, "shard 2/4 is given twice");
    // A shard of another sweep (another speed) or of another split.
    let other = dir.join("other");
    sweep(TUNED, &["--speed", "3.5", "--shard", "1/4"], &other);
    refused(
        &[
            parts[0].clone(),
            other.clone(),
            parts[2].clone(),
            parts[3].clone(),
        ],
        "different sweeps: spec.speed_mps is 3.0 in the first, 3.5 in the second",
    );
    let other_grid = dir.join("other-grid");
    let mut grid = TUNED.to_vec();
    grid[5] = "0:40:20";
    sweep(&grid, &["--shard", "1/4"], &other_grid);
    refused(
        &[
            parts[0].clone(),
            other_grid,
            parts[2].clone(),
            parts[3].clone(),
        ],
        "spec.beta0_deg",
    );
    let split = dir.join("split");
    sweep(TUNED, &["--shard", "1/5"], &split);
    refused(
        &[parts[0].clone(), split, parts[2].clone(), parts[3].clone()],
        "different numbers of shards",
    );
    // Corrupt, truncated, renamed and wrong-version files; folders without parts.
    let bad = dir.join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    let good = String::from_utf8(read(&parts[1].join("part-1-of-4.json"))).unwrap();
    let write = |name: &str, text: &str| {
        let p = bad.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let with = |file: PathBuf, names: &str| {
        refused(
            &[parts[0].clone(), file, parts[2].clone(), parts[3].clone()],
            names,
        );
    };
    with(write("truncated.json", &good[..good.len() / 2]), "not JSON");
    with(
        write(
            "version.json",
            &good.replace("\"version\": 2", "\"version\": 1"),
        ),
        "part format version 1, this pmb reads version 2",
    );
    with(
        write("format.json", &good.replace("pmb-sweep-part", "something")),
        "not a pmb sweep part",
    );
    let cut = {
        // The last cell dropped: a shard's share must be whole.
        let last = good.rfind(",\n    {").unwrap();
        format!("{}\n  ]\n}}\n", &good[..last])
    };
    with(
        write("short.json", &cut),
        "the first missing one is cell 17",
    );
    with(
        write("family.json", &good.replace("tuned-quartic", "ellipse")),
        "unknown family `ellipse`",
    );
    with(
        write(
            "kind.json",
            &good.replace("singular-path", "Singular path,"),
        ),
        "is not a failure kind",
    );
    with(write("part-2-of-4.json", &good), "its name says 2/4");
    with(bad.join("absent.json"), "cannot read it");
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    with(empty, "no part file (part-K-of-N.json) in this folder");
    // With --json the refusal is also the error object on stdout.
    let o = pmb(&["merge", "--json", "--out", s(&out), s(&parts[3])]);
    assert_eq!(o.status.code(), Some(2));
    let v = json(&o);
    assert_eq!(v["error"]["kind"], "usage", "{v}");
    assert_eq!(
        v["error"]["message"].as_str(),
        stderr(&o).trim_end().strip_prefix("error: ")
    );
    assert!(!out.exists());
    // The good parts still merge.
    assert!(merge(&dir.join("whole"), &parts, &[]).status.success());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn part_files_read_numbers_back_bit_for_bit() {
    use pmb::studies::sweep::SweepSpec;
    use pmb::studies::sweep::shard::{Part, Shard, run_shard};
    // serde_json without `float_roundtrip` reads about one such number in ten off by an ulp.
    let spec = SweepSpec::paper(pmb::catalog::FamilyName::TunedQuartic, 1e-10);
    let part = run_shard(&spec, Shard::new(0, 1).unwrap(), &|| {}).unwrap();
    // (Not assert_eq: a failure would print the whole part.)
    assert!(
        Part::from_json(&part.to_json(), &pmb::catalog::Catalog::builtin()).as_ref() == Ok(&part),
        "the part does not read back as written"
    );
    let mut v: Value = serde_json::from_str(&part.to_json()).unwrap();
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut wanted = Vec::new();
    for cell in v["cells"].as_array_mut().unwrap() {
        if cell["feasible"] != true {
            continue;
        }
        for key in [
            "cot",
            "max_force_n",
            "work_j",
            "stance_time_s",
            "step_length_m",
        ] {
            // xorshift: mantissas of every kind, magnitudes from 1e-3 to 1e4.
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let value = (x >> 11) as f64 / (1u64 << 53) as f64 * 10f64.powi((x % 8) as i32 - 3);
            cell[key] = serde_json::json!(value);
            wanted.push(value.to_bits());
        }
    }
    let read = Part::from_json(&v.to_string(), &pmb::catalog::Catalog::builtin()).unwrap();
    let got: Vec<u64> = read
        .cells()
        .iter()
        .filter_map(|(_, c)| c.as_ref().ok())
        .flat_map(|m| {
            [
                m.cot,
                m.max_force_n,
                m.work_j,
                m.stance_time_s,
                m.step_length_m,
            ]
        })
        .map(f64::to_bits)
        .collect();
    assert!(wanted.len() > 1000, "{}", wanted.len());
    let differ = got.iter().zip(&wanted).filter(|(g, w)| g != w).count();
    assert!(
        got.len() == wanted.len() && differ == 0,
        "{differ} of {} numbers read back differently",
        wanted.len()
    );
}

/// `text` with field `key` of its first feasible cell set to `value` (JSON text).
fn edit_feasible_cell(text: &str, key: &str, value: &str) -> String {
    let line = text
        .lines()
        .find(|l| l.contains("\"feasible\":true"))
        .expect("a feasible cell");
    let at = line.find(&format!("\"{key}\":")).expect("the field") + key.len() + 3;
    let end = at + line[at..].find([',', '}']).unwrap();
    let edited = format!("{}{value}{}", &line[..at], &line[end..]);
    text.replacen(line, &edited, 1)
}

#[test]
fn huge_splits_are_refused_and_a_merge_names_the_first_missing_shards() {
    let dir = scratch("huge-split");
    let out = dir.join("out");
    // N is bounded by the most cells a sweep may have (more shards only add empty parts).
    let mut args = vec!["sweep"];
    args.extend_from_slice(TUNED);
    args.extend_from_slice(&["--shard", "0/1000001", "--out", s(&out)]);
    assert_refused(&args, "N must be at most 1000000", &out);
    let at = args.len() - 3;
    args[at] = "0/1000000000000";
    assert_refused(&args, "N must be at most 1000000", &out);
    // The largest split is allowed; merging one of its parts names the first missing ones.
    let part = dir.join("part");
    sweep(TUNED, &["--shard", "3/1000000"], &part);
    let o = pmb(&["merge", "--out", s(&out), s(&part)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "999999 of the 1000000 shards missing: K = 0, 1, 2, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, and 999979 more"
        ),
        "{}",
        stderr(&o)
    );
    // A part edited to claim a split of 10^12 shards is refused as it is read (the merge
    // used to build a list of every missing shard until memory ran out).
    let text = String::from_utf8(read(&part.join("part-3-of-1000000.json"))).unwrap();
    let edited = dir.join("edited.json");
    std::fs::write(
        &edited,
        text.replace("\"n\":1000000}", "\"n\":1000000000000}"),
    )
    .unwrap();
    assert_refused(
        &["merge", "--out", s(&out), s(&edited)],
        "N must be at most 1000000",
        &out,
    );
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_part_must_be_a_regular_file_of_bounded_size() {
    let dir = scratch("part-file");
    let out = dir.join("out");
    std::fs::create_dir_all(&dir).unwrap();
    assert_refused(
        &["merge", "--out", s(&out), "/dev/zero"],
        "part /dev/zero: not a regular file",
        &out,
    );
    // A folder's part-K-of-N.json that links to a device.
    let linked = dir.join("linked");
    std::fs::create_dir_all(&linked).unwrap();
    std::os::unix::fs::symlink("/dev/zero", linked.join("part-0-of-1.json")).unwrap();
    assert_refused(
        &["merge", "--out", s(&out), s(&linked)],
        "not a regular file",
        &out,
    );
    // A (sparse) file one byte above the largest part a sweep can write is not read.
    let cap = pmb::studies::sweep::shard::MAX_PART_BYTES;
    assert_eq!(cap, 1_000_000 * 512 + (64 << 20));
    let big = dir.join("big.json");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(cap + 1)
        .unwrap();
    assert_refused(
        &["merge", "--out", s(&out), s(&big)],
        &format!("larger than {cap} bytes"),
        &out,
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn merge_refuses_cell_values_no_sweep_writes_naming_part_and_cell() {
    let dir = scratch("cell-values");
    let parts = shards(TUNED, 2, &dir);
    let out = dir.join("out");
    let file = parts[1].join("part-1-of-2.json");
    let good = String::from_utf8(read(&file)).unwrap();
    let index = {
        let line = good
            .lines()
            .find(|l| l.contains("\"feasible\":true"))
            .unwrap();
        let rest = line.split("\"index\":").nth(1).unwrap();
        rest[..rest.find(',').unwrap()].to_string()
    };
    let bad = dir.join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    for (n, (key, value, names)) in [
        ("max_force_n", "\"NaN\"", "max_force_n = NaN"),
        ("mid_force_n", "-1e308", "mid_force_n = -1e308"),
        ("start_force_n", "-5.0", "start_force_n = -5"),
        ("cot", "\"inf\"", "cot = inf"),
        ("stance_time_s", "0", "stance_time_s = 0"),
        ("work_j", "-1", "work_j = -1"),
        (
            "humps",
            "18446744073709551615",
            "humps = 18446744073709551615",
        ),
        ("humps", "2", "with profile single-hump"),
    ]
    .into_iter()
    .enumerate()
    {
        let edited = bad.join(format!("edited-{n}.json"));
        std::fs::write(&edited, edit_feasible_cell(&good, key, value)).unwrap();
        let given = format!("part {}: cell {index}: ", edited.display());
        let o = pmb(&["merge", "--out", s(&out), s(&parts[0]), s(&edited)]);
        assert_eq!(o.status.code(), Some(2), "{key}={value}: {}", stderr(&o));
        assert!(stderr(&o).contains(&given), "{given}: {}", stderr(&o));
        assert!(stderr(&o).contains(names), "{names}: {}", stderr(&o));
        assert!(!out.exists());
    }
    // The unedited parts merge.
    assert!(merge(&out, &parts, &[]).status.success());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_merge_removes_the_earlier_set_first_so_no_mix_of_runs_is_left() {
    let dir = scratch("old-set");
    let parts = shards(TUNED, 2, &dir);
    let out = dir.join("out");
    let merged = |extra: &[&str]| merge(&out, &parts, extra);
    merged(&[]);
    assert!(out.join("cot.svg").exists() && out.join("max_force.svg").exists());
    // --no-figures: the earlier run's maps do not stay to pass for this run's.
    merged(&["--no-figures"]);
    for f in ["cot.svg", "max_force.svg"] {
        assert!(!out.join(f).exists(), "{f} of the earlier merge left");
    }
    assert!(out.join("sweep.csv").exists() && out.join("summary.json").exists());
    // A merge that fails part-way through its writes (summary.json on a full device)
    // leaves the new sweep.csv and none of the earlier run's files.
    merged(&[]);
    std::fs::remove_file(out.join("summary.json")).unwrap();
    std::os::unix::fs::symlink("/dev/full", out.join("summary.json")).unwrap();
    std::fs::write(out.join("sweep.csv"), "an earlier run\n").unwrap();
    let mut args = vec!["merge", "--out", s(&out)];
    args.extend(parts.iter().map(|p| s(p)));
    let o = pmb(&args);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("summary.json"), "{}", stderr(&o));
    assert!(
        String::from_utf8(read(&out.join("sweep.csv")))
            .unwrap()
            .starts_with("theta0_deg,")
    );
    for f in ["cot.svg", "max_force.svg"] {
        assert!(
            !out.join(f).exists(),
            "{f} of the earlier merge left beside the new sweep.csv"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_longest_cell_line_fits_the_bound() {
    let dir = scratch("longest-line");
    let mut grid = TUNED.to_vec();
    // Verified and with a leg: every field a cell can carry.
    grid.extend_from_slice(&["--verify", "--thigh", "0.5"]);
    sweep(&grid, &["--shard", "0/1"], &dir);
    let text = String::from_utf8(read(&dir.join("part-0-of-1.json"))).unwrap();
    let line = text
        .lines()
        .find(|l| l.contains("\"feasible\":true"))
        .unwrap()
        .trim_start();
    let mut longest = String::new();
    for field in line
        .trim_end_matches(',')
        .trim_matches(['{', '}'])
        .split(',')
    {
        let (key, value) = field.split_once(':').unwrap();
        let value = match key {
            "\"index\"" => "999999".to_string(), // MAX_CELLS - 1
            "\"humps\"" => "100000".to_string(), // STANCE_MAX_STEPS
            "\"profile\"" => "\"single-hump\"".to_string(),
            "\"periodic\"" => "false".to_string(),
            _ if value.parse::<f64>().is_ok() => "-2.2250738585072014e-308".to_string(),
            _ => value.to_string(),
        };
        longest.push_str(&format!(",{key}:{value}"));
    }
    // Every number at its longest, the separator ",\n    " of the next line included.
    let bytes = format!("{{{}}},\n    ", &longest[1..]).len();
    assert!(longest.contains("max_knee_torque_nm"), "{longest}");
    assert_eq!(bytes, 495, "{longest}");
    assert!(bytes as u64 <= pmb::studies::sweep::shard::MAX_CELL_BYTES);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Writes a declaration `pub NAME { path: y = PATH, ... }` (fitted like the quadratic) to
/// `dir/FILE` and returns its path.
fn declaration(dir: &Path, file: &str, name: &str, path: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join(file);
    std::fs::write(
        &p,
        format!("pub {name} {{\n    path: y = {path},\n    unknowns: a, b,\n    fit: position, velocity,\n}}\n"),
    )
    .unwrap();
    p
}

#[test]
fn a_declaration_named_like_a_built_in_is_labelled_apart_and_merge_checks_its_text() {
    let dir = scratch("impostor");
    let impostor = declaration(&dir, "impostor.family", "TunedQuartic", "a*x^2 + b");
    let grid = ["--theta0-deg", "10:20:5", "--beta0-deg", "2:8:3"];
    // gait: the declared quadratic does not print itself as the built-in tuned quartic.
    let o = pmb(&["gait", "--family-file", s(&impostor), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["family"], "tuned-quartic-declared", "{v}");
    assert!(
        stderr(&o).starts_with("warning: --family-file ")
            && stderr(&o).contains("like the built-in family; it runs as `tuned-quartic-declared`"),
        "{}",
        stderr(&o)
    );
    let builtin = json(&pmb(&["gait", "--family", "tuned-quartic", "--json"]));
    assert_eq!(builtin["family"], "tuned-quartic");
    assert_ne!(builtin["max_force_n"], v["max_force_n"], "another path");
    // Its shards name it apart and record its declaration's fingerprint.
    let part = dir.join("part");
    let mut args = vec!["sweep", "--family-file", s(&impostor)];
    args.extend_from_slice(&grid);
    args.extend_from_slice(&["--shard", "0/1", "--out", s(&part)]);
    ok(&args);
    let text: Value = serde_json::from_slice(&read(&part.join("part-0-of-1.json"))).unwrap();
    assert_eq!(text["spec"]["family"], "tuned-quartic-declared");
    let fingerprint = text["spec"]["declaration"].as_str().unwrap().to_string();
    assert!(
        fingerprint.starts_with("fnv1a64:") && fingerprint.len() == 24,
        "{fingerprint}"
    );
    // A merge without the declaration does not take the parts for the built-in, and says
    // which file it needs.
    let out = dir.join("out");
    assert_refused(
        &["merge", "--out", s(&out), s(&part)],
        &format!(
            "family `tuned-quartic-declared` was swept from a declaration (fingerprint {fingerprint}): give the same file to merge with --family-file FILE"
        ),
        &out,
    );
    // With another text under the same name: refused, naming both fingerprints.
    let other = declaration(&dir, "other.family", "TunedQuartic", "a*x^2 + b + 0*x^4");
    let o = pmb(&[
        "merge",
        "--family-file",
        s(&other),
        "--out",
        s(&out),
        s(&part),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(&format!(
            "swept from a declaration with fingerprint {fingerprint}"
        )),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    // With its own declaration the merge runs and says what it merged.
    let o = pmb(&[
        "merge",
        "--family-file",
        s(&impostor),
        "--out",
        s(&out),
        s(&part),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = String::from_utf8(read(&out.join("sweep.csv"))).unwrap();
    assert!(csv.starts_with("theta0_deg,"));
    let summary: Value = serde_json::from_slice(&read(&out.join("summary.json"))).unwrap();
    assert_eq!(summary["family"], "tuned-quartic-declared", "{summary}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn one_family_name_rule_in_every_command() {
    let dir = scratch("name-rule");
    let accented = declaration(&dir, "accented.family", "Quadé", "a*x^2 + b");
    let out = dir.join("out");
    // The sweep refuses before any work the name merge would refuse after it.
    for cmd in [
        &["gait"][..],
        &[
            "sweep",
            "--theta0-deg",
            "10:20:5",
            "--beta0-deg",
            "2:8:3",
            "--out",
            s(&out),
        ],
        &["merge", "--out", s(&out), s(&dir)],
    ] {
        let mut args = cmd.to_vec();
        args.extend_from_slice(&["--family-file", s(&accented)]);
        let o = pmb(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("name `quadé` is not lower-case letters, digits and `-`"),
            "{args:?}: {}",
            stderr(&o)
        );
        assert!(!out.exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
