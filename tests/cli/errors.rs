//! Reliability of the `pmb` binary (README "Errors"): every bad argument exits 2 with one
//! line naming the argument; an infeasible gait exits 1 with its cause and time (and a JSON
//! error object with `--json`); nothing panics (exit 101) and no output holds NaN or inf.

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

fn pmb(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pmb"))
        .args(args)
        .output()
        .expect("the pmb binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn scratch(name: &str) -> std::path::PathBuf {
    crate::scratch_dir("errors", name)
}

/// No NaN or infinity spelled out anywhere (JSON has no such literals; tables must not).
fn assert_no_nan(what: &str, s: &str) {
    let lower = s.to_lowercase();
    for bad in ["nan", "inf,", "inf ", "inf\n", "inf}", "infinity"] {
        assert!(!lower.contains(bad), "{what}: `{bad}` in output:\n{s}");
    }
}

/// Exit 2, one stderr line `error: ...` that contains `names`, nothing on stdout.
fn assert_usage(args: &[&str], names: &str) {
    let out = pmb(args);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line:\n{err}"
    );
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    assert!(
        err.contains(names),
        "{args:?}: `{names}` not named in: {err}"
    );
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    if args.contains(&"--json") {
        // With --json the same message as an error object of kind `usage` on stdout.
        let v: Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
            panic!("{args:?}: stdout is not JSON ({e}): {}", text(&out.stdout))
        });
        assert_eq!(v["error"]["kind"], "usage", "{args:?}: {v}");
        assert_eq!(
            v["error"]["message"].as_str(),
            err.trim_end().strip_prefix("error: "),
            "{args:?}"
        );
    } else {
        assert!(
            out.stdout.is_empty(),
            "{args:?}: stdout {}",
            text(&out.stdout)
        );
    }
}

#[test]
fn every_bad_argument_exits_2_with_one_line_naming_it() {
    let g = |rest: &[&'static str]| -> Vec<&'static str> {
        let mut v = vec!["gait", "--family", "quartic"];
        v.extend_from_slice(rest);
        v
    };
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["gait", "--family", "ellipse"], "--family"),
        (vec!["gait", "--family", "ellipse"], "tuned-quartic"),
        (g(&["--theta0-deg", "0"]), "--theta0-deg"),
        (g(&["--theta0-deg", "-5"]), "between 0 and 90"),
        (g(&["--theta0-deg", "90"]), "--theta0-deg"),
        (g(&["--theta0-deg", "NaN"]), "--theta0-deg"),
        (g(&["--theta0-deg", "inf"]), "not a finite number"),
        (g(&["--theta0-deg", "abc"]), "not a number"),
        (g(&["--theta0-deg"]), "--theta0-deg"),
        (g(&["--speed", "0"]), "--speed"),
        (g(&["--speed", "-3"]), "--speed"),
        (g(&["--speed", "inf"]), "--speed"),
        (g(&["--speed", "1e999"]), "--speed"),
        (g(&["--beta0-deg", "-1"]), "--beta0-deg"),
        (g(&["--beta0-deg", "90"]), "[0, 90)"),
        (g(&["--beta0-deg", "nan"]), "--beta0-deg"),
        (g(&["--vx", "0"]), "--vx"),
        (g(&["--vx", "-3"]), "--vx"),
        (g(&["--vy", "0.5"]), "--vy"),
        (g(&["--vx", "3", "--speed", "3"]), "--speed/--beta0-deg"),
        (g(&["--vy", "-0.5", "--beta0-deg", "9"]), "--vx/--vy"),
        (g(&["--param", "a=1"]), "no free parameters"),
        (
            vec!["gait", "--family", "free-sextic", "--param", "q=1"],
            "(it has: a)",
        ),
        (
            vec!["gait", "--family", "free-sextic", "--param", "a=abc"],
            "--param a",
        ),
        (
            vec!["gait", "--family", "free-sextic", "--param", "a=inf"],
            "--param a",
        ),
        (
            vec!["gait", "--family", "free-sextic", "--param", "a"],
            "NAME=VALUE",
        ),
        (
            vec![
                "gait",
                "--family",
                "free-sextic",
                "--param",
                "a=1",
                "--param",
                "a=2",
            ],
            "given twice",
        ),
        (g(&["--mass", "0"]), "--mass"),
        (g(&["--mass", "-61.9"]), "kg"),
        (g(&["--leg-length", "-1"]), "--leg-length"),
        (g(&["--stiffness", "0"]), "--stiffness"),
        (g(&["--gravity", "0"]), "--gravity"),
        (g(&["--gravity", "nan"]), "--gravity"),
        (g(&["--rtol", "0"]), "--rtol"),
        (g(&["--rtol", "nan"]), "--rtol"),
        (g(&["--rtol", "1"]), "[1e-14, 1e-2]"),
        (g(&["--frobnicate"]), "--frobnicate"),
        (g(&["--series-dt", "0.001"]), "--series"),
        (
            g(&["--series", "/nonexistent-pmb-dir/x.csv"]),
            "--series /nonexistent-pmb-dir/x.csv",
        ),
        (vec!["gait"], "--family"),
        (vec!["gait", "--family"], "--family"),
        (vec!["frobnicate"], "frobnicate"),
        (vec![], "a command is required"),
        (vec!["table1", "--rtol", "0"], "--rtol"),
        (vec!["table1", "--rtol", "nan"], "--rtol"),
        (vec!["table1", "--bogus"], "--bogus"),
        (vec!["report"], "--out"),
        (
            vec!["optimize", "--family", "free-sextic", "--param", "a=-30:10"],
            "--minimize",
        ),
        (
            vec![
                "optimize",
                "--family",
                "free-sextic",
                "--param",
                "a=-30:10",
                "--minimize",
                "cot",
                "--grid",
                "-1",
            ],
            "--grid",
        ),
        (
            vec![
                "optimize",
                "--family",
                "free-sextic",
                "--param",
                "a=nan:10",
                "--minimize",
                "cot",
            ],
            "--param a",
        ),
        (
            vec![
                "optimize",
                "--family",
                "free-sextic",
                "--param",
                "a=-30:10",
                "--param",
                "a=1",
                "--minimize",
                "cot",
            ],
            "given twice",
        ),
        (
            vec![
                "optimize",
                "--family",
                "free-sextic",
                "--param",
                "a=-30:10",
                "--minimize",
                "cot",
                "--rtol",
                "nan",
            ],
            "--rtol",
        ),
        (
            vec![
                "scan",
                "--family",
                "free-sextic",
                "--param",
                "a",
                "--range",
                "-30:10:nan",
            ],
            "--range",
        ),
        (
            vec![
                "scan",
                "--family",
                "free-sextic",
                "--param",
                "a",
                "--range",
                "-30:10:1e-300",
            ],
            "more than 1000000 points",
        ),
        (
            vec![
                "scan",
                "--family",
                "free-sextic",
                "--param",
                "a",
                "--range",
                "-30:10:5",
                "--speed",
                "0",
            ],
            "--speed",
        ),
    ];
    for (args, names) in &cases {
        assert_usage(args, names);
    }
}

#[test]
fn series_dt_and_series_paths_are_refused_before_any_work() {
    let dir = scratch("series");
    std::fs::create_dir_all(&dir).unwrap();
    let d = dir.to_str().unwrap();
    let csv = dir.join("s.csv");
    let c = csv.to_str().unwrap();
    for (args, names) in [
        (
            vec![
                "gait",
                "--family",
                "quartic",
                "--series",
                c,
                "--series-dt",
                "0",
            ],
            "--series-dt",
        ),
        (
            vec![
                "gait",
                "--family",
                "quartic",
                "--series",
                c,
                "--series-dt",
                "1e-12",
            ],
            "[1e-6, 1] s",
        ),
        (
            vec![
                "gait",
                "--family",
                "quartic",
                "--series",
                c,
                "--series-dt",
                "-1",
            ],
            "--series-dt",
        ),
        // A folder where the file should be: refused before the gait is computed.
        (
            vec!["gait", "--family", "quartic", "--series", d],
            "is a folder",
        ),
    ] {
        assert_usage(&args, names);
    }
    assert!(!csv.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn report_and_sweep_out_that_cannot_be_written_exit_2() {
    let file = std::env::temp_dir().join(format!("pmb-errors-file-{}", std::process::id()));
    std::fs::write(&file, b"x").unwrap();
    let f = file.to_str().unwrap();
    let below = file.join("sub");
    let b = below.to_str().unwrap();
    assert_usage(&["report", "--out", f], "--out");
    assert_usage(&["report", "--out", b], "--out");
    assert_usage(
        &[
            "sweep",
            "--family",
            "quartic",
            "--theta0-deg",
            "10:20:5",
            "--beta0-deg",
            "5:10:5",
            "--out",
            f,
        ],
        "not a folder",
    );
    assert_eq!(std::fs::read(&file).unwrap(), b"x");
    let _ = std::fs::remove_file(&file);
}

/// Exit 1; one stderr line starting `infeasible:` (or the given prefix) with the given kind;
/// with `--json` the error object on stdout, its message equal to the stderr line.
fn assert_failure(args: &[&str], kind: &str, prefix: &str, timed: bool) -> Value {
    let out = pmb(args);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with(prefix), "{args:?}: {err}");
    assert_no_nan(&format!("{args:?}"), &err);
    if timed {
        assert!(
            err.contains(" at t = ") && err.contains(" s"),
            "{args:?}: no time in {err}"
        );
    }
    let mut with_json: Vec<&str> = args.to_vec();
    with_json.push("--json");
    let out = pmb(&with_json);
    assert_eq!(out.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{args:?}: stdout is not JSON ({e}): {}", text(&out.stdout)));
    let e = &v["error"];
    assert_eq!(e["kind"], kind, "{args:?}: {v}");
    assert_eq!(e["message"].as_str(), Some(err.trim_end()), "{args:?}");
    if timed {
        let t = e["t_s"]
            .as_f64()
            .unwrap_or_else(|| panic!("{args:?}: t_s in {v}"));
        assert!(t.is_finite() && t >= 0.0, "{v}");
    } else {
        assert!(e["t_s"].is_null() || e["t_s"].is_f64(), "{v}");
    }
    v
}

#[test]
fn infeasible_gaits_exit_1_with_cause_and_time() {
    // The tuned quartic at a steep touch-down: the body stops before mid-stance.
    let v = assert_failure(
        &[
            "gait",
            "--family",
            "tuned-quartic",
            "--theta0-deg",
            "34",
            "--beta0-deg",
            "34",
            "--speed",
            "3",
        ],
        "stops-before-mid-stance",
        "infeasible: horizontal velocity reaches 0 at t = ",
        true,
    );
    let t = v["error"]["t_s"].as_f64().unwrap();
    assert!(t > 0.0 && t < 1.0, "{v}");
    assert!(
        v["error"]["message"]
            .as_str()
            .unwrap()
            .ends_with("before mid-stance")
    );
    // A large negative a: the leg force dips below zero inside the stance.
    let v = assert_failure(
        &[
            "gait",
            "--family",
            "free-sextic",
            "--param",
            "a=-100",
            "--theta0-deg",
            "20",
        ],
        "leg-force-negative",
        "infeasible: the leg force falls below zero",
        true,
    );
    assert!(v["error"]["t_s"].as_f64().unwrap() > 0.01, "{v}");
    // More negative still: the leg would have to stretch beyond its free length.
    assert_failure(
        &[
            "gait",
            "--family",
            "free-sextic",
            "--param",
            "a=-300",
            "--theta0-deg",
            "20",
        ],
        "leg-over-length",
        "infeasible: the leg is longer than its free length",
        true,
    );
    // Touch-down almost flat on the ground: the path is singular at once.
    let v = assert_failure(
        &["gait", "--family", "quartic", "--theta0-deg", "89.9"],
        "singular-path",
        "infeasible: the path is singular",
        true,
    );
    assert_eq!(v["error"]["t_s"], 0.0);
    assert!(
        v["error"]["message"]
            .as_str()
            .unwrap()
            .contains("at t = 0 s")
    );
    // SLIP at a steep attack angle bounces back before mid-stance.
    assert_failure(
        &["gait", "--family", "slip", "--theta0-deg", "60"],
        "stops-before-mid-stance",
        "infeasible: the SLIP takes off",
        true,
    );
    // SLIP at a shallow angle takes off downward and never lands again: the stance is
    // reported, the landing's fields null and `landing` saying why (the failure is of what
    // follows the stance, not of what was asked).
    let out = pmb(&["gait", "--family", "slip", "--theta0-deg", "5", "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["landing"]["kind"], "no-touch-down", "{v}");
    assert!(v["cot"].is_null() && v["step_length_m"].is_null(), "{v}");
    assert!(v["max_force_n"].as_f64().unwrap() > 0.0, "{v}");
}

#[test]
fn the_circle_at_a_level_touchdown_does_not_exist_and_says_so() {
    let v = assert_failure(
        &["gait", "--family", "circle", "--vy", "0"],
        "fit-failed",
        "fit failed: Circle: no circle exists",
        false,
    );
    assert!(v["error"]["t_s"].is_null());
    let v = assert_failure(
        &[
            "gait",
            "--family",
            "circle",
            "--speed",
            "3",
            "--beta0-deg",
            "0",
            "--theta0-deg",
            "20",
        ],
        "fit-failed",
        "fit failed: Circle: no circle exists",
        false,
    );
    assert!(v["error"]["message"].as_str().unwrap().contains("vy0 = 0"));
}

#[test]
fn extreme_inputs_fail_cleanly_or_succeed_without_nan() {
    // Each either succeeds (exit 0, no NaN, no null) or fails with exit 1 and one clean line.
    let cases: &[&[&str]] = &[
        &["gait", "--family", "quartic", "--speed", "1e308"],
        &[
            "gait",
            "--family",
            "quartic",
            "--speed",
            "1e308",
            "--theta0-deg",
            "20",
        ],
        &[
            "gait",
            "--family",
            "circle",
            "--speed",
            "1e20",
            "--theta0-deg",
            "20",
        ],
        &[
            "gait",
            "--family",
            "slip",
            "--speed",
            "1e20",
            "--theta0-deg",
            "20",
        ],
        &[
            "gait",
            "--family",
            "quartic",
            "--vx",
            "1e-300",
            "--theta0-deg",
            "20",
        ],
        &[
            "gait",
            "--family",
            "circle",
            "--vy",
            "-1e-12",
            "--theta0-deg",
            "20",
        ],
        &[
            "gait",
            "--family",
            "quartic",
            "--mass",
            "1e308",
            "--theta0-deg",
            "20",
        ],
        &[
            "gait",
            "--family",
            "quartic",
            "--mass",
            "1e-300",
            "--theta0-deg",
            "20",
        ],
        &[
            "gait",
            "--family",
            "slip",
            "--stiffness",
            "1e308",
            "--theta0-deg",
            "20",
        ],
        &[
            "gait",
            "--family",
            "tuned-quartic",
            "--gravity",
            "1e-300",
            "--theta0-deg",
            "20",
        ],
        &[
            "gait",
            "--family",
            "quartic",
            "--leg-length",
            "1e300",
            "--theta0-deg",
            "20",
        ],
        &[
            "gait",
            "--family",
            "free-sextic",
            "--param",
            "a=1e308",
            "--theta0-deg",
            "20",
        ],
        &[
            "gait",
            "--family",
            "free-sextic",
            "--param",
            "a=1e6",
            "--theta0-deg",
            "20",
        ],
        &["gait", "--family", "quartic", "--theta0-deg", "1e-10"],
        &["gait", "--family", "tuned-quartic", "--theta0-deg", "1e-6"],
        &["gait", "--family", "slip", "--theta0-deg", "89.99999"],
        &["gait", "--family", "quartic", "--rtol", "1e-2"],
        &["gait", "--family", "slip", "--rtol", "1e-14"],
        &["table1", "--rtol", "1e-3"],
    ];
    for args in cases {
        for json in [false, true] {
            let mut a = args.to_vec();
            if json {
                a.push("--json");
            }
            let out = pmb(&a);
            let (so, se) = (text(&out.stdout), text(&out.stderr));
            match out.status.code() {
                Some(0) => {
                    assert_no_nan(&format!("ok: {a:?}"), &so);
                    if json {
                        let v: Value = serde_json::from_str(&so).unwrap();
                        // `null` would hide a value that could not be computed.
                        for g in v.as_array().cloned().unwrap_or_else(|| vec![v.clone()]) {
                            for k in [
                                "max_force_n",
                                "mid_force_n",
                                "cot",
                                "stance_time_s",
                                "work_j",
                                "step_length_m",
                            ] {
                                assert!(g[k].is_f64(), "{a:?}: {k} in {g}");
                            }
                        }
                    }
                }
                Some(1) => {
                    assert_eq!(se.trim_end().lines().count(), 1, "{a:?}: {se}");
                    assert_no_nan(&format!("{a:?}"), &se);
                    assert!(se.len() < 400, "{a:?}: message too long: {se}");
                    if json {
                        let v: Value = serde_json::from_str(&so).unwrap();
                        assert!(v["error"]["kind"].is_string(), "{v}");
                    }
                }
                other => panic!("{a:?}: exit {other:?}\n{se}"),
            }
        }
    }
}

#[test]
fn help_and_version_exit_0() {
    for args in [
        &["--help"][..],
        &["--version"],
        &["gait", "--help"],
        &["sweep", "-h"],
    ] {
        let out = pmb(args);
        assert_eq!(out.status.code(), Some(0), "{args:?}");
        assert!(!out.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn an_all_infeasible_sweep_completes_and_an_infeasible_gait_keeps_the_old_series() {
    let dir = scratch("sweep");
    let d = dir.to_str().unwrap();
    // Every cell overflows: the sweep still writes its table and summary and exits 0.
    let out = pmb(&[
        "sweep",
        "--family",
        "tuned-quartic",
        "--theta0-deg",
        "10:20:5",
        "--beta0-deg",
        "5:10:5",
        "--speed",
        "1e308",
        "--out",
        d,
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6);
    assert!(csv.lines().skip(1).all(|l| l.contains(",false,")), "{csv}");
    assert_no_nan("sweep.csv", &csv);
    assert!(text(&out.stdout).contains("figures: none drawn"));
    // Attack and velocity angles across their whole range: infeasible cells do not abort.
    let out = pmb(&[
        "sweep",
        "--family",
        "quartic",
        "--theta0-deg",
        "1:89:8",
        "--beta0-deg",
        "0:89:11",
        "--out",
        d,
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let s: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(s["cells"], 12 * 10); // 0:89:11 is 0, 11, ..., 88, 89 (B kept)
    assert!(s["infeasible"].as_u64().unwrap() > 0 && s["feasible"].as_u64().unwrap() > 0);
    assert_no_nan(
        "sweep.csv",
        &std::fs::read_to_string(dir.join("sweep.csv")).unwrap(),
    );
    // An infeasible gait writes no series: the file from an earlier run stays whole.
    let series = dir.join("series.csv");
    std::fs::write(&series, b"old\n").unwrap();
    let out = pmb(&[
        "gait",
        "--family",
        "tuned-quartic",
        "--theta0-deg",
        "34",
        "--beta0-deg",
        "34",
        "--speed",
        "3",
        "--series",
        series.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(std::fs::read(&series).unwrap(), b"old\n");
    // A feasible one replaces it whole, and leaves no temporary file behind.
    let out = pmb(&[
        "gait",
        "--family",
        "quartic",
        "--series",
        series.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let new = std::fs::read_to_string(&series).unwrap();
    assert!(new.starts_with("t_s,x_m,y_m"), "{new}");
    assert_no_nan("series", &new);
    assert_no_leftovers(&dir);
    let _ = std::fs::remove_dir_all(&dir);
}

/// No temporary file (`.NAME.pmb-tmp-*`, or the older `.NAME.tmp-*`) left in `dir`.
pub fn assert_no_leftovers(dir: &Path) {
    let left: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| {
            n.contains(".tmp-") || n.contains(".pmb-tmp-") || n.starts_with(".pmb-write-probe")
        })
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn write_atomic_replaces_a_file_whole_and_leaves_no_temporary() {
    let dir = scratch("atomic");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("out.csv");
    std::fs::write(&path, vec![b'x'; 100_000]).unwrap();
    pmb::output::write_atomic(&path, b"short\n").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"short\n");
    // The report's name for it is the same function.
    pmb::report::write_atomic(&path, b"again\n").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"again\n");
    assert_no_leftovers(&dir);
    // A target that cannot be replaced (a folder): an error, the folder and no temp file.
    let sub = dir.join("sub");
    std::fs::create_dir_all(&sub).unwrap();
    assert!(pmb::output::write_atomic(&sub, b"x").is_err());
    assert!(sub.is_dir());
    assert_no_leftovers(&dir);
    // A folder that does not exist: an error, nothing created.
    assert!(pmb::output::write_atomic(&dir.join("missing/out.csv"), b"x").is_err());
    assert!(!dir.join("missing").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `sh -c 'exec pmb ARGS REDIRECT'`: stdout closed (`>&-`) or redirected before pmb starts.
fn pmb_with_stdout(redirect: &str, args: &[&str]) -> Output {
    let mut script = String::from("exec \"$0\"");
    for k in 1..=args.len() {
        script.push_str(&format!(" \"${{{k}}}\""));
    }
    script.push(' ');
    script.push_str(redirect);
    Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_pmb"))
        .args(args)
        .output()
        .expect("sh runs")
}

#[test]
fn a_closed_stdout_is_a_failure_not_a_silent_success() {
    for args in [
        &["gait", "--family", "quartic"][..],
        &["gait", "--family", "quartic", "--json"],
        &["families", "--json"],
    ] {
        let out = pmb_with_stdout(">&-", args);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?} >&-: {err}");
        assert!(
            err.starts_with("error: cannot write to standard output: "),
            "{args:?}: {err}"
        );
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        // /dev/null is an open stdout: the output is delivered (and discarded), exit 0.
        let out = pmb_with_stdout(">/dev/null", args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{args:?} >/dev/null: {}",
            text(&out.stderr)
        );
    }
}

/// `pmb steps ARGS --json`, which must exit 0 (a failing step is a result).
fn steps_result(args: &[&str]) -> Value {
    let mut all = vec!["steps"];
    all.extend_from_slice(args);
    all.push("--json");
    let out = pmb(&all);
    assert_eq!(out.status.code(), Some(0), "{all:?}: {}", text(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn a_failing_step_is_a_result_at_any_step_with_its_physical_kind() {
    // A step up too high for the flight: after step 1 (at step 2's ground) and before it
    // (step 1's own ground) alike, for every policy.
    for policy in [
        &["--family", "quartic"][..],
        &["--policy", "slip"],
        &["--policy", "deadbeat"],
    ] {
        for (terrain, step) in [("2:0.5", 1), ("1:0.5", 1)] {
            let mut args = vec!["--steps", "3", "--terrain", terrain];
            args.extend_from_slice(policy);
            let v = steps_result(&args);
            assert_eq!(v["completed"], false, "{args:?}: {v}");
            assert_eq!(v["failure"]["step"], step, "{args:?}: {v}");
            assert_eq!(v["failure"]["kind"], "no-touch-down", "{args:?}: {v}");
        }
        // A push that stops the body at touch-down (3 - 3 = 0 m/s): valid input whose
        // physical cause is that the body never passes over the foot.
        for push in ["2:-3", "1:-3", "2:-5"] {
            let mut args = vec!["--steps", "3", "--push", push];
            args.extend_from_slice(policy);
            let v = steps_result(&args);
            let kind = v["failure"]["kind"].as_str().unwrap().to_string();
            assert_ne!(kind, "invalid-input", "{args:?}: {v}");
            assert_eq!(v["completed"], false, "{args:?}: {v}");
            if kind == "stops-before-mid-stance" {
                let m = v["failure"]["message"].as_str().unwrap();
                assert!(m.contains("never passes over the foot"), "{m}");
            }
        }
    }
    let v = steps_result(&["--steps", "3", "--push", "2:-3", "--family", "quartic"]);
    assert_eq!(v["failure"]["kind"], "stops-before-mid-stance", "{v}");
    assert_eq!(v["failure"]["step"], 2, "{v}");
}

#[test]
fn a_nearly_horizontal_transition_names_the_physical_cause() {
    let v = assert_failure(
        &[
            "transition",
            "--from-speed",
            "3",
            "--to-speed",
            "3.5",
            "--vy",
            "-1e-9",
        ],
        "apex-below-takeoff",
        "the periodic gait at 3 m/s: infeasible: the take-off point",
        false,
    );
    assert!(
        v["error"]["message"]
            .as_str()
            .unwrap()
            .contains("above the target apex")
    );
}

#[test]
fn a_series_file_name_over_255_bytes_is_refused_before_any_work() {
    let dir = scratch("long-series-name");
    std::fs::create_dir_all(&dir).unwrap();
    let name = format!("{}.csv", "s".repeat(252));
    assert_eq!(name.len(), 256);
    let path = dir.join(&name);
    assert_usage(
        &[
            "gait",
            "--family",
            "quartic",
            "--series",
            path.to_str().unwrap(),
        ],
        "the file name is 256 bytes, more than the 255-byte limit",
    );
    // 255 bytes is allowed.
    let ok = dir.join(format!("{}.csv", "s".repeat(251)));
    let out = pmb(&[
        "gait",
        "--family",
        "quartic",
        "--series",
        ok.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(ok.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn help_states_each_default_once_and_tolerances_in_exponent_form() {
    for cmd in [
        "gait",
        "sweep",
        "optimize",
        "transition",
        "steps",
        "stability",
        "scan",
        "table1",
    ] {
        let out = pmb(&[cmd, "--help"]);
        assert!(out.status.success(), "{cmd}");
        let help = String::from_utf8_lossy(&out.stdout).to_string();
        assert!(!help.contains("0.0000000001"), "pmb {cmd} --help: {help}");
        // A default said in the text is not said again by clap.
        for (i, line) in help.lines().enumerate() {
            let next = help.lines().nth(i + 1).unwrap_or("");
            let doubled = (line.contains("(default ") && line.contains("[default:"))
                || (line.contains("(default ") && next.trim_start().starts_with("[default:"));
            assert!(
                !doubled,
                "pmb {cmd} --help, doubled default: {line} / {next}"
            );
        }
    }
}

#[test]
fn steps_and_stability_without_a_family_say_so() {
    for args in [&["stability"][..], &["steps", "--steps", "3"][..]] {
        let out = pmb(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert!(
            err.contains("no family given: --family NAME")
                && !err.contains("--policy symmetric needs"),
            "{args:?}: {err}"
        );
    }
    // A policy given without its family still names the policy.
    let out = pmb(&["stability", "--policy", "symmetric"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("--policy symmetric needs --family"));
}
