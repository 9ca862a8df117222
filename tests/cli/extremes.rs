//! Extreme inputs (issue 15): nothing non-finite reaches the user, every search has a step
//! budget, the verification refuses a replay that leaves the plan, the force threshold
//! follows the force's own scale, and readable numbers keep a bounded width.

use super::{json, pmb, stderr};
use std::time::{Duration, Instant};

/// Runs `pmb` and expects exit 1 with `kind` in the JSON error object.
fn fails_with(args: &[&str], kind: &str) -> serde_json::Value {
    let out = pmb(args);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["error"]["kind"], kind, "{args:?}: {v}");
    assert_eq!(stderr(&out).lines().count(), 1, "{args:?}");
    v
}

#[test]
fn a_non_finite_derived_number_is_a_failure_not_output() {
    // g = 1e-310: the flight time 2 |vy0| / g overflows.
    let v = fails_with(
        &[
            "gait",
            "--family",
            "tuned-quartic",
            "--gravity",
            "1e-310",
            "--theta0-deg",
            "17.83",
            "--json",
        ],
        "non-finite-result",
    );
    assert!(
        v["error"]["message"]
            .as_str()
            .unwrap()
            .contains("flight time"),
        "{v}"
    );
    // The readable form says the same and prints no inf or NaN.
    let out = pmb(&[
        "gait",
        "--family",
        "tuned-quartic",
        "--gravity",
        "1e-310",
        "--theta0-deg",
        "17.83",
    ]);
    let all = format!("{}{}", String::from_utf8_lossy(&out.stdout), stderr(&out));
    assert!(!all.contains("inf") && !all.contains("NaN"), "{all}");
}

#[test]
fn a_replay_that_leaves_its_path_fails_verification() {
    // A subnormal mass: the planned forces are subnormal too and the replay misses by 3 cm.
    for method in ["spectral", "time"] {
        let v = fails_with(
            &[
                "gait",
                "--family",
                "circle",
                "--mass",
                "5e-324",
                "--theta0-deg",
                "17.83",
                "--method",
                method,
                "--json",
            ],
            "verification-failed",
        );
        assert!(v["error"]["t_s"].as_f64().unwrap() > 0.0, "{v}");
    }
    // The paper's gaits pass it (replay ~4e-11 m against 9.5e-8 m allowed at rtol 1e-10).
    let out = pmb(&["gait", "--family", "circle", "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(json(&out)["verification_error_m"].as_f64().unwrap() < 1e-9);
}

#[test]
fn searches_stop_on_their_step_budget() {
    // Each took 37-198 s before the budget; a spent budget ends the SLIP angle search at once.
    for extra in [
        &["--mass", "1e-38"][..],
        &["--leg-length", "1e11"],
        &["--stiffness", "1e40", "--leg-length", "1e7"],
    ] {
        let mut args = vec!["gait", "--family", "tuned-quartic", "--json"];
        args.extend_from_slice(extra);
        let start = Instant::now();
        let v = fails_with(&args, "step-budget-exhausted");
        // A hang guard, not a speed measurement: without the budget these ran for minutes.
        assert!(start.elapsed() < Duration::from_secs(60), "{args:?}");
        let msg = v["error"]["message"].as_str().unwrap();
        assert!(msg.contains("give --theta0-deg"), "{msg}");
    }
}

#[test]
fn the_force_threshold_follows_the_force_scale() {
    // At 1e5 m/s the touch-down force of the acceleration-fitted sextic is 0 to rounding of
    // m V^2 / r0 (~4e-5 N), far above 1e-9 m g: feasible under both planners, and they agree.
    let mut forces = Vec::new();
    for method in ["spectral", "time"] {
        let out = pmb(&[
            "gait",
            "--family",
            "free-sextic",
            "--speed",
            "1e5",
            "--rtol",
            "1e-14",
            "--theta0-deg",
            "17.83",
            "--method",
            method,
            "--json",
        ]);
        assert_eq!(out.status.code(), Some(0), "{method}: {}", stderr(&out));
        forces.push(json(&out)["max_force_n"].as_f64().unwrap());
    }
    assert!(
        (forces[0] - forces[1]).abs() <= 1e-9 * forces[1],
        "{forces:?}"
    );
}

#[test]
fn readable_numbers_keep_a_bounded_width() {
    let out = pmb(&[
        "gait",
        "--family",
        "tuned-quartic",
        "--mass",
        "1e80",
        "--theta0-deg",
        "17.83",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    for line in text.lines() {
        // The label column is 30 wide; the widest value line is the touch-down velocity.
        assert!(line.len() <= 120, "{line}");
        assert!(!line.contains("000000000000"), "{line}");
    }
}

#[test]
fn usage_errors_with_json_print_the_error_object() {
    for args in [
        &["gait", "--family", "nope", "--json"][..],
        &[
            "gait",
            "--family",
            "circle",
            "--theta0-deg",
            "abc",
            "--json",
        ],
        &["sweep", "--json"],
    ] {
        let out = pmb(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let v = json(&out);
        assert_eq!(v["error"]["kind"], "usage", "{args:?}: {v}");
        let line = stderr(&out);
        assert_eq!(
            v["error"]["message"].as_str(),
            line.trim_end().strip_prefix("error: "),
            "{args:?}"
        );
    }
}

/// The longest run of digits in `text`.
fn longest_digit_run(text: &str) -> usize {
    text.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

#[test]
fn huge_and_tiny_magnitudes_are_readable_not_150_digits_or_zero() {
    // --vx 1e150: the readable table's velocities in exponent form (the gait itself is
    // another matter; only the width of what is printed is checked here).
    let out = pmb(&[
        "gait",
        "--family",
        "quartic",
        "--vx",
        "1e150",
        "--theta0-deg",
        "17",
    ]);
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), stderr(&out));
    assert!(longest_digit_run(&text) <= 20, "{text}");
    if out.status.success() {
        assert!(text.contains("vx0 1.000e150 m/s"), "{text}");
    }
    // --max-force 1e-300 is not "0.0 N".
    let out = pmb(&[
        "transition",
        "--from-speed",
        "3",
        "--to-speed",
        "3.5",
        "--max-force",
        "1e-300",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("above the limit 1.000e-300 N"),
        "{}",
        stderr(&out)
    );
    assert!(!stderr(&out).contains(" 0.0 N"), "{}", stderr(&out));
}
