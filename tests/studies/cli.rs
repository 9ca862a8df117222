//! `pmb sweep`, `pmb optimize` and `pmb scan` through the binary: outputs and exit codes.

use crate::cli::{json as stdout_json, pmb, stderr};
use serde_json::Value;

fn scratch(name: &str) -> std::path::PathBuf {
    crate::scratch_dir("studies", name)
}

#[test]
fn small_sweep_writes_one_header_and_a_row_per_cell_without_nan() {
    let dir = scratch("sweep");
    let out = pmb(&[
        "sweep",
        "--family",
        "tuned-quartic",
        "--theta0-deg",
        "10:30:10",
        "--beta0-deg",
        "5:35:15",
        "--out",
        dir.to_str().unwrap(),
        "--no-figures",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("min NI") && text.contains("feasible"),
        "{text}"
    );
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 9, "{csv}");
    let header: Vec<&str> = lines[0].split(',').collect();
    for col in [
        "theta0_deg",
        "beta0_deg",
        "feasible",
        "reason",
        "cot",
        "max_force_n",
        "stance_time_s",
        "step_length_m",
        "humps",
    ] {
        assert!(header.contains(&col), "missing column {col}: {header:?}");
    }
    assert_eq!(
        lines.iter().filter(|l| l.starts_with("theta0_deg")).count(),
        1
    );
    assert!(
        !csv.to_lowercase().contains("nan") && !csv.contains('#'),
        "{csv}"
    );
    for l in &lines[1..] {
        assert_eq!(l.split(',').count(), header.len(), "{l}");
    }
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["family"], "tuned-quartic");
    assert_eq!(s["ni_definition"], "COT/0.2454 + max_force_n/1295");
    assert_eq!(s["verified"], false);
    assert_eq!(s["cells"], 9);
    assert_eq!(s["speed_mps"], 3.0);
    assert_eq!(s["rtol"], 1e-10);
    for k in ["min_cot", "min_max_force", "min_ni"] {
        let o = &s[k];
        for f in [
            "theta0_deg",
            "beta0_deg",
            "cot",
            "max_force_n",
            "ni",
            "on_boundary",
        ] {
            assert!(!o[f].is_null(), "{k}.{f} in {s}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sweep_bad_arguments_exit_2_before_any_work() {
    let dir = scratch("bad");
    let d = dir.to_str().unwrap();
    let base = |t: &'static str, b: &'static str| -> Vec<String> {
        [
            "sweep",
            "--family",
            "tuned-quartic",
            "--theta0-deg",
            t,
            "--beta0-deg",
            b,
            "--out",
            d,
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let mut cases: Vec<Vec<String>> = vec![
        base("34:1:1", "1:34:1"),   // reversed
        base("1:34:0", "1:34:1"),   // zero step
        base("1:34:1", "1:34"),     // missing part
        base("NaN:34:1", "1:34:1"), // NaN
        base("0:34:1", "1:34:1"),   // attack angle 0
        base("1:34:1", "1:90:1"),   // velocity angle 90
    ];
    let mut slip = base("1:34:1", "1:34:1");
    slip[2] = "slip".into();
    cases.push(slip);
    // A file where the folder should be: nothing can be created below it.
    let file = std::env::temp_dir().join(format!("pmb-studies-file-{}", std::process::id()));
    std::fs::write(&file, b"x").unwrap();
    let mut unwritable = base("1:34:1", "1:34:1");
    unwritable[8] = file.join("out").to_str().unwrap().into();
    cases.push(unwritable);
    for args in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let t = std::time::Instant::now();
        let out = pmb(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        let err = stderr(&out);
        assert!(
            err.starts_with("error:") && err.trim_end().lines().count() == 1,
            "{args:?}: {err}"
        );
        assert!(
            t.elapsed().as_secs_f64() < 5.0,
            "{args:?} did work before refusing"
        );
    }
    assert!(
        stderr(&pmb(&cases[6]
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>()))
        .contains("slip")
    );
    assert!(!dir.join("sweep.csv").exists());
    let _ = std::fs::remove_file(&file);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn optimize_json_and_errors() {
    let out = pmb(&[
        "optimize",
        "--family",
        "free-sextic",
        "--param",
        "a=-30:10",
        "--minimize",
        "max-force",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = stdout_json(&out);
    assert_eq!(
        (v["family"].as_str(), v["param"].as_str()),
        (Some("free-sextic"), Some("a"))
    );
    let a = v["value"].as_f64().unwrap();
    assert!((-30.0..=10.0).contains(&a));
    assert!(
        (v["max_force_n"].as_f64().unwrap() - 1092.4).abs() < 5.0,
        "{v}"
    );
    assert!(v["cot"].is_f64());
    assert_eq!(v["gait"]["params"]["a"].as_f64().unwrap(), a);
    assert_eq!(v["gait"]["max_force_n"], v["max_force_n"]);
    for args in [
        &[
            "optimize",
            "--family",
            "free-sextic",
            "--param",
            "a=10:-30",
            "--minimize",
            "cot",
        ][..],
        &[
            "optimize",
            "--family",
            "free-sextic",
            "--param",
            "a=-30:10",
            "--minimize",
            "speed",
        ],
        &[
            "optimize",
            "--family",
            "free-sextic",
            "--param",
            "q=-30:10",
            "--minimize",
            "cot",
        ],
        &[
            "optimize",
            "--family",
            "tuned-quartic",
            "--param",
            "a=-30:10",
            "--minimize",
            "cot",
        ],
        &["optimize", "--family", "free-sextic", "--minimize", "cot"],
        &[
            "optimize",
            "--family",
            "free-sextic",
            "--param",
            "a=-30:x",
            "--minimize",
            "cot",
        ],
    ] {
        let out = pmb(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).starts_with("error:"), "{args:?}");
    }
}

#[test]
fn scan_json_reports_rows_and_the_threshold() {
    let out = pmb(&[
        "scan",
        "--family",
        "free-sextic",
        "--param",
        "a",
        "--range",
        "-30:10:5",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = stdout_json(&out);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 9);
    for r in rows {
        for k in ["value", "max_force_n", "mid_force_n", "humps", "profile"] {
            assert!(!r[k].is_null(), "{k} in {r}");
        }
    }
    let t = &v["threshold"];
    let a = t["a"].as_f64().unwrap();
    let b = t["bracket"].as_array().unwrap();
    assert!(
        b[0].as_f64().unwrap() <= a && a <= b[1].as_f64().unwrap(),
        "{t}"
    );
    assert!(t["method"].as_str().unwrap().contains("Brent"));
    assert!(!String::from_utf8_lossy(&out.stdout).contains("NaN"));
    // No transition in the range: null with a reason.
    let v = stdout_json(&pmb(&[
        "scan",
        "--family",
        "free-sextic",
        "--param",
        "a",
        "--range",
        "0:10:5",
        "--json",
    ]));
    assert!(
        v["threshold"].is_null() && v["threshold_reason"].is_string(),
        "{v}"
    );
    // The readable form names the threshold.
    let out = pmb(&[
        "scan",
        "--family",
        "free-sextic",
        "--param",
        "a",
        "--range",
        "-30:10:10",
    ]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("threshold: a = "));
    for args in [
        &[
            "scan",
            "--family",
            "free-sextic",
            "--param",
            "a",
            "--range",
            "10:-30:1",
        ][..],
        &[
            "scan",
            "--family",
            "free-sextic",
            "--param",
            "a",
            "--range",
            "-30:10:0",
        ],
        &[
            "scan",
            "--family",
            "free-sextic",
            "--param",
            "q",
            "--range",
            "-30:10:1",
        ],
        &[
            "scan", "--family", "quartic", "--param", "a", "--range", "-30:10:1",
        ],
    ] {
        let out = pmb(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
    }
}
