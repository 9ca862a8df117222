//! `--max-step-frequency` on `sweep` and `optimize`: the paper's caveat on small attack angles
//! (docs/model.md "Table 2") as a constraint, checked against brute force.

use crate::cli::{json as stdout_json, pmb, stderr};
use serde_json::Value;

fn scratch(name: &str) -> std::path::PathBuf {
    crate::scratch_dir("stepfreq", name)
}

fn sweep(dir: &std::path::Path, limit: Option<&str>) -> Value {
    let mut args = vec![
        "sweep",
        "--family",
        "tuned-quartic",
        "--theta0-deg",
        "4:34:3",
        "--beta0-deg",
        "1:31:3",
        "--no-figures",
        "--out",
        dir.to_str().unwrap(),
    ];
    if let Some(hz) = limit {
        args.extend(["--max-step-frequency", hz]);
    }
    let out = pmb(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn sweep_optimum_under_a_step_frequency_limit_is_the_best_allowed_cell() {
    let dir = scratch("sweep");
    let free = sweep(&dir, None);
    assert!(free["max_step_frequency_hz"].is_null(), "{free}");
    let s = sweep(&dir, Some("3"));
    assert_eq!(s["max_step_frequency_hz"], 3.0);
    assert_eq!(
        s["step_frequency_definition"],
        "1/(stance_time_s + flight_time_s)"
    );
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (ct, cb, cf, cn, cs, cw, ctime) = (
        col("theta0_deg"),
        col("beta0_deg"),
        col("feasible"),
        col("ni"),
        col("step_frequency_hz"),
        col("within_step_frequency_limit"),
        col("stance_time_s"),
    );
    let mut best: Option<(f64, f64, f64)> = None;
    let (mut above, mut feasible) = (0, 0);
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), header.len(), "{line}");
        if f[cf] != "true" {
            assert_eq!((f[cs], f[cw]), ("", ""), "{line}");
            continue;
        }
        feasible += 1;
        let hz: f64 = f[cs].parse().unwrap();
        // One step takes its stance and then a flight.
        let stance: f64 = f[ctime].parse().unwrap();
        assert!(hz > 0.0 && hz <= 1.0 / stance, "{line}");
        let within = hz <= 3.0;
        assert_eq!(f[cw], if within { "true" } else { "false" }, "{line}");
        if !within {
            above += 1;
            continue;
        }
        let ni: f64 = f[cn].parse().unwrap();
        if best.is_none_or(|b| ni < b.2) {
            best = Some((f[ct].parse().unwrap(), f[cb].parse().unwrap(), ni));
        }
    }
    assert!(
        above > 0 && above < feasible,
        "the limit bites: {above} of {feasible}"
    );
    assert_eq!(s["above_step_frequency_limit"], above);
    let (t, b, ni) = best.expect("an allowed cell");
    let o = &s["min_ni"];
    assert_eq!(
        (o["theta0_deg"].as_f64(), o["beta0_deg"].as_f64()),
        (Some(t), Some(b)),
        "{o}"
    );
    assert_eq!(o["ni"].as_f64(), Some(ni));
    assert!(o["step_frequency_hz"].as_f64().unwrap() <= 3.0, "{o}");
    // The limit moves the NI optimum away from the unconstrained one.
    assert!(o["ni"].as_f64().unwrap() > free["min_ni"]["ni"].as_f64().unwrap());
    for k in ["min_cot", "min_max_force"] {
        assert!(
            s[k]["step_frequency_hz"].as_f64().unwrap() <= 3.0,
            "{k}: {s}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn optimize(limit: Option<&str>) -> std::process::Output {
    let mut args = vec![
        "optimize",
        "--family",
        "free-sextic",
        "--param",
        "a=-30:10",
        "--minimize",
        "max-force",
        "--grid",
        "21",
        "--json",
    ];
    if let Some(hz) = limit {
        args.extend(["--max-step-frequency", hz]);
    }
    pmb(&args)
}

#[test]
fn optimize_treats_gaits_above_the_limit_as_infeasible() {
    let free = stdout_json(&optimize(None));
    let f0 = free["step_frequency_hz"].as_f64().unwrap();
    assert!(free["max_step_frequency_hz"].is_null());
    // A limit far above: the same answer, recorded.
    let loose = stdout_json(&optimize(Some("100")));
    assert_eq!(loose["max_step_frequency_hz"], 100.0);
    assert_eq!(loose["value"], free["value"]);
    assert_eq!(loose["at_step_frequency_limit"], false);
    // A limit just below the free optimum's frequency: the answer respects it, or there is
    // no allowed gait (exit 1, no-feasible-point).
    let limit = format!("{}", f0 * (1.0 - 1e-4));
    let out = optimize(Some(&limit));
    if out.status.success() {
        let v = stdout_json(&out);
        assert!(
            v["step_frequency_hz"].as_f64().unwrap() <= f0 * (1.0 - 1e-4),
            "{v}"
        );
    } else {
        assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
        assert!(
            stderr(&out).contains("no-feasible-point"),
            "{}",
            stderr(&out)
        );
    }
    // No gait of the bracket steps at 0.5 Hz.
    let out = optimize(Some("0.5"));
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("step frequency"), "{}", stderr(&out));
}

#[test]
fn bad_step_frequency_limits_exit_2() {
    let dir = scratch("bad");
    for hz in ["0", "-3", "NaN", "inf", "abc"] {
        for cmd in ["sweep", "optimize"] {
            let args: Vec<&str> = if cmd == "sweep" {
                vec![
                    "sweep",
                    "--family",
                    "tuned-quartic",
                    "--theta0-deg",
                    "10:12:1",
                    "--beta0-deg",
                    "5:6:1",
                    "--out",
                    dir.to_str().unwrap(),
                    "--max-step-frequency",
                    hz,
                ]
            } else {
                vec![
                    "optimize",
                    "--family",
                    "free-sextic",
                    "--param",
                    "a=-30:10",
                    "--minimize",
                    "cot",
                    "--max-step-frequency",
                    hz,
                ]
            };
            let out = pmb(&args);
            assert_eq!(out.status.code(), Some(2), "{cmd} {hz}: {}", stderr(&out));
            assert!(stderr(&out).starts_with("error:"), "{cmd} {hz}");
        }
    }
    assert!(!dir.join("sweep.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
