//! `pmb gait --family takeoff-quintic` (README "Command line"): the take-off fields, the
//! mirrored default, infeasible targets as exit 1 with a kind, the flags' misuse as exit 2.

use super::{GAIT_KEYS, json, pmb, stderr};

const TAKEOFF_KEYS: [&str; 6] = [
    "theta1_deg",
    "takeoff_vx_mps",
    "takeoff_vy_mps",
    "signed_work_j",
    "energy_change_j",
    "angular_momentum_change",
];

#[test]
fn takeoff_quintic_reports_the_solved_angle_and_the_identities() {
    let out = pmb(&[
        "gait",
        "--family",
        "takeoff-quintic",
        "--takeoff-vx",
        "3.05",
        "--takeoff-vy",
        "0.55",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    for k in GAIT_KEYS.iter().chain(&TAKEOFF_KEYS) {
        assert!(v.get(k).is_some(), "missing key {k} in {v}");
    }
    let f = |k: &str| v[k].as_f64().unwrap();
    assert!((f("takeoff_vx_mps") - 3.05).abs() < 1e-9 && (f("takeoff_vy_mps") - 0.55).abs() < 1e-9);
    assert!((f("theta1_deg") - v["params"]["theta1"].as_f64().unwrap().to_degrees()).abs() < 1e-12);
    assert!((f("theta1_deg") - 18.633).abs() < 1e-3, "{v}");
    assert_eq!(
        (v["params"]["vx1"].as_f64(), v["params"]["vy1"].as_f64()),
        (Some(3.05), Some(0.55))
    );
    assert!((f("signed_work_j") - f("energy_change_j")).abs() < 1e-8 * f("energy_change_j").abs());
    assert!(
        f("energy_change_j") > 8.0 && f("angular_momentum_change") < 0.0,
        "{v}"
    );
    assert_eq!(v["periodic"], false);
    // COT over the step's own length, W / (m g L).
    let weight =
        v["model"]["mass_kg"].as_f64().unwrap() * v["model"]["gravity_mps2"].as_f64().unwrap();
    assert!((f("cot") - f("work_j") / (weight * f("step_length_m"))).abs() < 1e-12);
    // The readable form has the take-off lines with units.
    let out = pmb(&[
        "gait",
        "--family",
        "takeoff-quintic",
        "--takeoff-vx",
        "3.05",
        "--takeoff-vy",
        "0.55",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    for line in [
        "take-off leg angle theta1",
        "deg (solved)",
        "vx1 3.0500 m/s, vy1 0.5500 m/s",
        "kg m^2/s",
    ] {
        assert!(text.contains(line), "{line}: {text}");
    }
}

#[test]
fn takeoff_quintic_defaults_to_the_mirrored_takeoff() {
    let q = json(&pmb(&["gait", "--family", "tuned-quartic", "--json"]));
    let v = json(&pmb(&["gait", "--family", "takeoff-quintic", "--json"]));
    assert_eq!(v["periodic"], true);
    assert!((v["theta1_deg"].as_f64().unwrap() - v["theta0_deg"].as_f64().unwrap()).abs() < 1e-9);
    for k in [
        "max_force_n",
        "stance_time_s",
        "cot",
        "work_j",
        "step_length_m",
    ] {
        let (a, b) = (v[k].as_f64().unwrap(), q[k].as_f64().unwrap());
        assert!((a - b).abs() <= 1e-8 * b.abs(), "{k}: {a} vs {b}");
    }
}

#[test]
fn infeasible_takeoff_targets_exit_1_with_a_kind() {
    for (vx, kind) in [("1", "no-takeoff-angle"), ("6", "leg-force-negative")] {
        let out = pmb(&[
            "gait",
            "--family",
            "takeoff-quintic",
            "--takeoff-vx",
            vx,
            "--json",
        ]);
        assert_eq!(out.status.code(), Some(1), "{vx}: {}", stderr(&out));
        let v = json(&out);
        assert_eq!(v["error"]["kind"], kind, "{v}");
        let line = stderr(&out);
        assert!(line.contains(&format!("vx1 = {vx} m/s")), "{line}");
    }
}

#[test]
fn takeoff_flags_are_for_the_takeoff_quintic_only() {
    for args in [
        &["gait", "--family", "quartic", "--takeoff-vx", "3"][..],
        &["gait", "--family", "slip", "--takeoff-vy", "0.4"],
        &[
            "gait",
            "--family",
            "takeoff-quintic",
            "--param",
            "theta1=0.3",
        ],
        &["gait", "--family", "takeoff-quintic", "--takeoff-vx", "-1"],
        &[
            "sweep",
            "--family",
            "takeoff-quintic",
            "--theta0-deg",
            "15:20:1",
            "--beta0-deg",
            "5:10:1",
            "--out",
            "/tmp/pmb-takeoff-sweep-refused",
        ],
        &[
            "scan",
            "--family",
            "takeoff-quintic",
            "--param",
            "vx1",
            "--range",
            "1:2:0.5",
        ],
        &[
            "optimize",
            "--family",
            "takeoff-quintic",
            "--param",
            "vx1=1:2",
            "--minimize",
            "cot",
        ],
        &[
            "steps",
            "--family",
            "takeoff-quintic",
            "--policy",
            "symmetric",
            "--steps",
            "2",
        ],
    ] {
        let out = pmb(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        let e = stderr(&out);
        assert!(
            e.contains("takeoff-quintic") || e.contains("--takeoff"),
            "{args:?}: {e}"
        );
    }
}

#[test]
fn a_stance_whose_landing_fails_is_reported_with_the_reason() {
    // vx1 3.5, vy1 0.5 m/s: theta1 is solved and the stance is valid, but its apex
    // (0.8409 + 0.5^2 / 2g = 0.8536 m) lies below the touch-down height at the same attack
    // angle (0.95 cos 17.83 deg = 0.9044 m): the landing fields are null, `landing` says why.
    let base = [
        "gait",
        "--family",
        "takeoff-quintic",
        "--takeoff-vx",
        "3.5",
        "--takeoff-vy",
        "0.5",
        "--json",
    ];
    let out = pmb(&base);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["landing"]["kind"], "no-touch-down", "{v}");
    assert!(
        v["landing"]["message"]
            .as_str()
            .unwrap()
            .contains("0.9044 m"),
        "{v}"
    );
    for k in ["step_length_m", "flight_time_s", "average_speed_mps", "cot"] {
        assert!(v[k].is_null(), "{k}: {v}");
    }
    let (vx1, vy1) = (
        v["takeoff_vx_mps"].as_f64().unwrap(),
        v["takeoff_vy_mps"].as_f64().unwrap(),
    );
    assert!((vx1 - 3.5).abs() < 1e-8 && (vy1 - 0.5).abs() < 1e-8, "{v}");
    // Landing at 30 deg (height 0.95 cos 30 = 0.8227 m, below that apex): the step closes, by
    // the closed-form ballistics from the take-off state.
    let mut at = base.to_vec();
    at.extend(["--next-theta0-deg", "30"]);
    let out = pmb(&at);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let w = json(&out);
    assert!(w["landing"].is_null(), "{w}");
    let g = 9.807;
    let y1 = 0.95 * w["theta1_deg"].as_f64().unwrap().to_radians().cos();
    let h = 0.95 * 30f64.to_radians().cos();
    let tf = (vy1 + (vy1 * vy1 + 2.0 * g * (y1 - h)).sqrt()) / g;
    assert!(
        (w["flight_time_s"].as_f64().unwrap() - tf).abs() < 1e-9,
        "{w} vs {tf}"
    );
    // The stance is the same either way.
    assert_eq!(w["max_force_n"], v["max_force_n"]);
    let bad = pmb(&[
        "gait",
        "--family",
        "tuned-quartic",
        "--next-theta0-deg",
        "90",
    ]);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
}
