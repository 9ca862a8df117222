//! The `pmb` binary's contract (README "Command line"): outputs, exit codes, error shapes.

mod errors;
mod extremes;
mod family_file;
mod figure_format;
pub(crate) mod figures;
mod flag_names;
mod identities;
mod leg;
mod progress;
mod readme;
mod reliability;
mod robustness;
mod series;
mod shard;
mod space;
mod takeoff;
mod user_families;
mod viability;

use serde_json::Value;
use std::process::{Command, Output};

/// Runs the built `pmb` binary (shared with `studies::cli`).
pub(crate) fn pmb(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pmb"))
        .args(args)
        .output()
        .expect("the pmb binary runs")
}

pub(crate) fn json(out: &Output) -> Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout is not JSON ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

pub(crate) fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

const GAIT_KEYS: [&str; 24] = [
    "family",
    "theta0_deg",
    "theta0_source",
    "vx0_mps",
    "vy0_mps",
    "speed_mps",
    "beta0_deg",
    "start_force_n",
    "mid_force_n",
    "max_force_n",
    "stance_time_s",
    "cot",
    "step_length_m",
    "flight_time_s",
    "humps",
    "profile",
    "peak_power_w",
    "verification_error_m",
    "periodic",
    "rtol",
    "coefficients",
    "params",
    "work_j",
    "average_speed_mps",
];

#[test]
fn gait_json_has_the_contract_keys_and_default_touchdown() {
    let out = pmb(&["gait", "--family", "tuned-quartic", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    for k in GAIT_KEYS {
        assert!(v.get(k).is_some(), "missing key {k} in {v}");
    }
    assert_eq!(v["family"], "tuned-quartic");
    assert_eq!(v["theta0_source"], "slip-periodic");
    assert_eq!(v["vx0_mps"], 3.0);
    assert_eq!(v["vy0_mps"], -0.5);
    assert!((v["speed_mps"].as_f64().unwrap() - 3.0414).abs() < 1e-4);
    assert!((v["beta0_deg"].as_f64().unwrap() - 9.4623).abs() < 1e-4);
    assert!((v["theta0_deg"].as_f64().unwrap() - 17.83).abs() < 0.01);
    assert_eq!(v["rtol"], 1e-10);
    assert!(v["humps"].is_u64());
    assert!(v["verification_error_m"].as_f64().unwrap() <= 1e-6);
    assert!(v["coefficients"]["a"].is_f64() && v["coefficients"]["c"].is_f64());
}

#[test]
fn speed_form_and_negative_values_are_accepted() {
    let a = json(&pmb(&[
        "gait",
        "--family",
        "quartic",
        "--vx",
        "3",
        "--vy",
        "-0.5",
        "--theta0-deg",
        "18",
        "--json",
    ]));
    let b = json(&pmb(&[
        "gait",
        "--family",
        "quartic",
        "--speed",
        "3.0413812651491097",
        "--beta0-deg",
        "9.462322208025617",
        "--theta0-deg",
        "18",
        "--json",
    ]));
    assert_eq!(a["theta0_source"], "given");
    let (fa, fb) = (
        a["max_force_n"].as_f64().unwrap(),
        b["max_force_n"].as_f64().unwrap(),
    );
    assert!((fa - fb).abs() < 1e-6 * fa, "{fa} vs {fb}");
}

#[test]
fn slip_has_no_verification_and_free_sextic_takes_a() {
    let s = json(&pmb(&["gait", "--family", "slip", "--json"]));
    assert!(s["verification_error_m"].is_null());
    assert_eq!(s["periodic"], true);
    let f = json(&pmb(&[
        "gait",
        "--family",
        "free-sextic",
        "--param",
        "a=-5",
        "--json",
    ]));
    assert_eq!(f["params"]["a"], -5.0);
}

#[test]
fn bad_arguments_exit_2_with_one_line() {
    let cases: &[&[&str]] = &[
        &["gait", "--family", "ellipse"],
        &["gait", "--family", "quartic", "--theta0-deg", "0"],
        &["gait", "--family", "quartic", "--theta0-deg", "90"],
        &["gait", "--family", "quartic", "--theta0-deg", "NaN"],
        &["gait", "--family", "quartic", "--speed", "0"],
        &["gait", "--family", "quartic", "--speed", "inf"],
        &["gait", "--family", "quartic", "--beta0-deg", "-1"],
        &["gait", "--family", "quartic", "--beta0-deg", "90"],
        &["gait", "--family", "quartic", "--vx", "3", "--speed", "3"],
        &["gait", "--family", "quartic", "--param", "a=1"],
        &["gait", "--family", "free-sextic", "--param", "q=1"],
        &["gait", "--family", "free-sextic", "--param", "a=abc"],
        &["gait", "--family", "quartic", "--mass", "0"],
        &["gait", "--family", "quartic", "--leg-length", "-1"],
        &["gait", "--family", "quartic", "--stiffness", "0"],
        &["gait", "--family", "quartic", "--gravity", "0"],
        &["gait", "--family", "quartic", "--frobnicate"],
        &[
            "gait",
            "--family",
            "quartic",
            "--series",
            "/nonexistent-dir/x.csv",
        ],
    ];
    for args in cases {
        let out = pmb(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        let err = stderr(&out);
        assert!(err.starts_with("error:"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn report_writes_markdown_html_and_figures_naming_every_family() {
    let dir = std::env::temp_dir().join(format!("pmb-report-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = pmb(&["report", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let md = std::fs::read_to_string(dir.join("report.md")).expect("report.md");
    let html = std::fs::read_to_string(dir.join("report.html")).expect("report.html");
    // The study it reproduces, cited in full.
    for doc in [&md, &html] {
        assert!(doc.contains("Dadashzadeh B, Esmaeili M, Macnab C (2017)"));
        assert!(doc.contains("https://doi.org/10.1371/journal.pone.0170122"));
    }
    for fam in pmb::catalog::FamilyName::ALL {
        let label = fam.paper_label();
        assert!(md.contains(label), "report.md does not name {label}");
        assert!(
            html.contains(&label.replace('>', "&gt;")),
            "report.html does not name {label}"
        );
    }
    let figures: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".svg"))
        .collect();
    assert!(figures.len() >= 6, "figures: {figures:?}");
    // Every figure is in the list `report` checks before its work (and nothing else is).
    let mut listed: Vec<&str> = pmb::report::FILES
        .iter()
        .copied()
        .filter(|f| f.ends_with(".svg"))
        .collect();
    let mut drawn: Vec<&str> = figures.iter().map(String::as_str).collect();
    listed.sort_unstable();
    drawn.sort_unstable();
    assert_eq!(drawn, listed);
    for f in &figures {
        assert!(
            md.contains(&format!("]({f})")),
            "report.md does not show {f}"
        );
        assert!(
            html.contains(&format!("src=\"{f}\"")),
            "report.html does not show {f}"
        );
        let svg = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(
            svg.contains("<svg") && !svg.contains("NaN"),
            "{f} is not a clean SVG"
        );
    }
    for needle in ["Table 1", "verification error", "NI", "commit", "rtol"] {
        assert!(md.contains(needle), "report.md lacks {needle}");
    }
    assert!(
        !md.contains("NaN") && !md.contains("inf "),
        "non-finite numbers in report.md"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
