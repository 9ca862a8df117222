//! No wrong number with exit 0 (docs/model.md "Checks that hold on every gait"): paths undefined
//! where every stance passes are refused, and a stance that breaks the identities every stance
//! obeys, or whose work double precision cannot resolve, is `unresolved` instead of reported.

use super::{json, pmb, stderr};
use serde_json::Value;

/// `pmb gait ARGS --json` that must fail with exit 1 and `kind`; returns the error object.
fn fails_with(args: &[&str], kind: &str) -> Value {
    let mut all = args.to_vec();
    all.push("--json");
    let out = pmb(&all);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["error"]["kind"], kind, "{args:?}: {v}");
    v["error"].clone()
}

fn family_file(name: &str, path: &str) -> String {
    let dir = crate::scratch_dir("cli", &format!("identities-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{name}.family"));
    let text = format!(
        "pub Singular {{\n    path: y = {path},\n    unknowns: a, b,\n    fit: position, velocity,\n}}\n"
    );
    std::fs::write(&file, text).unwrap();
    file.to_string_lossy().into_owned()
}

#[test]
fn paths_undefined_at_mid_stance_are_refused_not_evaluated_nearby() {
    // Removable singularities (0/0 at x = 0: the limit would give a mid-stance force near
    // 876 N; the integrator's neighbourhood gave m g) and a true one (ln 0: -5e14 N reported).
    for (name, path) in [
        ("sinc", "a*x^2 + b + 0.01*sin(x)/x"),
        ("versine", "a*x^2 + b + 0.01*(1 - cos(x))/x^2"),
        ("log", "a*x^2 + b + 1e-12*ln(x^2)"),
        ("kink", "a*x^2 + b + 1e-3*sqrt(x^2)"),
    ] {
        let file = family_file(name, path);
        for method in ["spectral", "time"] {
            let e = fails_with(
                &["gait", "--family-file", &file, "--method", method],
                "path-undefined",
            );
            let message = e["message"].as_str().unwrap();
            assert!(message.contains("x = 0 m"), "{name}: {message}");
        }
    }
    // The same family without the singular term runs.
    let out = pmb(&["gait", "--family-file", &family_file("plain", "a*x^2 + b")]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

#[test]
fn work_that_double_precision_cannot_resolve_is_not_reported() {
    // At vx0 = 3e13 m/s (vy0 = -0.5 m/s) the work is 1e-14 of the mechanical energy: the COT
    // came out 0.118 (3e13), 0.121 (3e14) and 0 (3e15) against about 0.1146.
    for vx in ["3e13", "3e15"] {
        let args = [
            "gait",
            "--family",
            "tuned-quartic",
            "--vx",
            vx,
            "--theta0-deg",
            "17",
        ];
        let e = fails_with(&args, "unresolved");
        assert!(e["message"].as_str().unwrap().contains("rtol 1e-10"), "{e}");
        // The time planner fails there in its own way (its events at absolute tolerances find
        // no end of stance at 3e13): a failure with a kind, never a number.
        let mut time = args.to_vec();
        time.extend(["--method", "time", "--json"]);
        let out = pmb(&time);
        assert_eq!(out.status.code(), Some(1), "{vx}: {}", stderr(&out));
        assert!(json(&out)["error"]["kind"].is_string());
    }
    // Where the arithmetic does resolve it, the cost of transport approaches its limit as
    // `c + k / vx0` (vy0 fixed, so the touch-down angle of the velocity shrinks like 1/vx0):
    // its differences over decades of speed fall tenfold, which rounding of the work at
    // 1e-9 of its value would already upset at 3e6 m/s.
    let cot = |vx: &str| {
        let out = pmb(&[
            "gait",
            "--family",
            "tuned-quartic",
            "--vx",
            vx,
            "--theta0-deg",
            "17",
            "--json",
        ]);
        assert_eq!(out.status.code(), Some(0), "{vx}: {}", stderr(&out));
        json(&out)["cot"].as_f64().unwrap()
    };
    let [a, b, c] = ["3e4", "3e5", "3e6"].map(cot);
    let ratio = (a - b) / (b - c);
    assert!((ratio - 10.0).abs() < 0.1, "{a} {b} {c}: {ratio}");
}

#[test]
fn a_planner_that_lost_the_stance_says_so() {
    // The circle at an attack angle of 1e-9 deg: a stance of 1e-11 s that the replay cannot
    // check (it moves the body by nanometres). Its work is 2 (E0 - Emid) = m vy0^2 (the circle
    // is tangent to the touch-down velocity, so mid-stance keeps vx0 and loses vy0); the time
    // planner, at absolute event tolerances of 1e-12 s, reported 17.10 J and a take-off that
    // does not mirror.
    let model_mass = 61.9;
    let closed_form = model_mass * 0.5 * 0.5;
    let out = pmb(&[
        "gait",
        "--family",
        "circle",
        "--theta0-deg",
        "1e-9",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let work = json(&out)["work_j"].as_f64().unwrap();
    assert!((work - closed_form).abs() <= 1e-6 * closed_form, "{work}");
    let out = pmb(&[
        "gait",
        "--family",
        "circle",
        "--theta0-deg",
        "1e-9",
        "--method",
        "time",
        "--json",
    ]);
    match out.status.code() {
        Some(0) => {
            let work = json(&out)["work_j"].as_f64().unwrap();
            assert!((work - closed_form).abs() <= 1e-6 * closed_form, "{work}");
        }
        _ => assert_eq!(
            json(&out)["error"]["kind"],
            "unresolved",
            "{}",
            stderr(&out)
        ),
    }

    // At vx0 = 3e5 m/s the time planner's peak power (6.5e6 W) was 1e-6 of the spectral
    // planner's (1.77e12 W): the two agree, or the time planner's result is refused.
    let run = |method: &str| {
        pmb(&[
            "gait",
            "--family",
            "tuned-quartic",
            "--vx",
            "3e5",
            "--theta0-deg",
            "17",
            "--method",
            method,
            "--json",
        ])
    };
    let spectral = run("spectral");
    assert_eq!(spectral.status.code(), Some(0), "{}", stderr(&spectral));
    let p = json(&spectral)["peak_power_w"].as_f64().unwrap();
    let time = run("time");
    match time.status.code() {
        Some(0) => {
            let q = json(&time)["peak_power_w"].as_f64().unwrap();
            assert!((p - q).abs() <= 1e-6 * p, "{p} vs {q}");
        }
        _ => assert_eq!(json(&time)["error"]["kind"], "unresolved"),
    }
}
