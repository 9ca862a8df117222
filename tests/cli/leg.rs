//! `pmb gait --thigh --shank --gear`: the knee of a two-segment leg (docs/model.md "A robot's
//! leg and its limits"), its JSON fields and series columns against the knee computed here from
//! the series' own COM and force columns, and the leg as a limit.

use super::{json, pmb, stderr};

/// Equal segments `l`: `tau = F sqrt(l^2 - r^2 / 4)`, and the knee angle from the law of
/// cosines (docs/model.md).
fn equal_segments(l: f64, r: f64, force: f64) -> (f64, f64) {
    let gamma = ((2.0 * l * l - r * r) / (2.0 * l * l)).acos();
    (gamma.to_degrees(), force * (l * l - r * r / 4.0).sqrt())
}

#[test]
fn gait_reports_the_knee_and_the_series_carries_it() {
    let dir = crate::scratch_dir("cli-leg", "series");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("s.csv");
    let out = pmb(&[
        "gait",
        "--family",
        "tuned-quartic",
        "--thigh",
        "0.52",
        "--shank",
        "0.52",
        "--gear",
        "8",
        "--series",
        path.to_str().unwrap(),
        "--series-dt",
        "1e-5",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    let csv = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[9..],
        [
            "knee_angle_deg",
            "knee_torque_nm",
            "knee_speed_radps",
            "knee_power_w",
            "motor_torque_nm",
            "motor_speed_radps"
        ]
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    let (mut torque_max, mut angle_lo, mut angle_hi) = (0.0f64, f64::INFINITY, 0.0f64);
    for row in &rows {
        let r = row[1].hypot(row[2]);
        let (angle, torque) = equal_segments(0.52, r, row[5]);
        assert!((row[9] - angle).abs() < 1e-9, "{row:?}");
        assert!((row[10] - torque).abs() < 1e-9 * torque.max(1.0), "{row:?}");
        // The knee passes the leg's power on; the motor is geared 8:1.
        assert!(
            (row[12] - row[8]).abs() < 1e-9 * row[8].abs().max(1.0),
            "{row:?}"
        );
        assert!((row[13] - row[10] / 8.0).abs() < 1e-12 * row[10].max(1.0));
        assert!((row[14] - row[11] * 8.0).abs() < 1e-12 * row[11].abs().max(1.0));
        torque_max = torque_max.max(torque);
        angle_lo = angle_lo.min(angle);
        angle_hi = angle_hi.max(angle);
    }
    let max = v["max_knee_torque_nm"].as_f64().unwrap();
    assert!(max >= torque_max * (1.0 - 1e-12) && max <= torque_max * (1.0 + 1e-7));
    let range = v["knee_angle_range_deg"].as_array().unwrap();
    assert!((range[0].as_f64().unwrap() - angle_lo).abs() < 1e-7);
    assert!((range[1].as_f64().unwrap() - angle_hi).abs() < 1e-7);
    assert!((v["max_motor_torque_nm"].as_f64().unwrap() - max / 8.0).abs() < 1e-12 * max);
    assert!(
        (v["peak_knee_power_w"].as_f64().unwrap() - v["peak_power_w"].as_f64().unwrap()).abs()
            < 1e-6
    );
    assert_eq!(v["leg"]["thigh_m"], 0.52);
    assert_eq!(v["leg"]["gear"], 8.0);
    assert!(v["leg"]["infeasible"].is_null());
}

#[test]
fn a_given_leg_is_a_limit_and_the_default_leg_is_reported() {
    // Thigh + shank 0.9 m cannot reach the 0.95 m leg at touch-down: exit 1 with its kind.
    let out = pmb(&[
        "gait", "--family", "quartic", "--thigh", "0.45", "--shank", "0.45", "--json",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["error"]["kind"], "knee-overextended", "{v}");
    assert_eq!(v["error"]["t_s"], 0.0, "{v}");
    // A 1.2 m leg with the default 0.5 + 0.5 m segments: the gait, and why the leg cannot
    // carry it.
    let out = pmb(&[
        "gait",
        "--family",
        "quartic",
        "--leg-length",
        "1.2",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["leg"]["infeasible"]["kind"], "knee-overextended", "{v}");
    assert!(v["max_knee_torque_nm"].is_null() && v["max_force_n"].is_f64());
    let text = pmb(&["gait", "--family", "quartic", "--leg-length", "1.2"]);
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(
        text.contains("knee                         none: infeasible for this leg"),
        "{text}"
    );
    // Usage: exit 2 with the flag named.
    for (flag, value) in [("--gear", "0"), ("--thigh", "-1"), ("--shank", "nan")] {
        let out = pmb(&["gait", "--family", "quartic", flag, value]);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{flag} {value}: {}",
            stderr(&out)
        );
        assert!(stderr(&out).contains(flag), "{}", stderr(&out));
    }
}

#[test]
fn a_sweep_with_a_leg_maps_the_knee_torque_and_shards_carry_it() {
    let dir = crate::scratch_dir("cli-leg", "sweep");
    let grid = [
        "sweep",
        "--family",
        "tuned-quartic",
        "--theta0-deg",
        "14:22:4",
        "--beta0-deg",
        "5:15:5",
        "--thigh",
        "0.5",
        "--shank",
        "0.55",
    ];
    let full = dir.join("full");
    let out = pmb(&[&grid[..], &["--out", full.to_str().unwrap()]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let csv = std::fs::read_to_string(full.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(lines.next().unwrap().ends_with(",max_knee_torque_nm"));
    let mut checked = 0;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        if f[2] != "true" {
            continue;
        }
        // The cell's knee torque is the single gait's at the same touch-down.
        let g = pmb(&[
            "gait",
            "--family",
            "tuned-quartic",
            "--theta0-deg",
            f[0],
            "--speed",
            "3",
            "--beta0-deg",
            f[1],
            "--thigh",
            "0.5",
            "--shank",
            "0.55",
            "--json",
        ]);
        let want = json(&g)["max_knee_torque_nm"].as_f64().unwrap();
        let got: f64 = f[f.len() - 1].parse().unwrap();
        assert!(
            (got - want).abs() <= 1e-12 * want,
            "{line}: {got} vs {want}"
        );
        checked += 1;
    }
    assert!(checked >= 4, "{csv}");
    assert!(full.join("knee_torque.svg").exists());
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(full.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["leg"]["shank_m"], 0.55);
    assert!(
        summary["min_max_knee_torque"]["max_knee_torque_nm"].is_f64(),
        "{summary}"
    );
    // Three shards merged: the same table and knee map.
    let mut parts = Vec::new();
    for k in 0..3 {
        let part = dir.join(format!("part{k}"));
        let shard = format!("{k}/3");
        let out = pmb(&[
            &grid[..],
            &["--shard", &shard, "--out", part.to_str().unwrap()],
        ]
        .concat());
        assert!(out.status.success(), "{}", stderr(&out));
        parts.push(part);
    }
    let merged = dir.join("merged");
    let mut args = vec!["merge", "--out", merged.to_str().unwrap()];
    args.extend(parts.iter().map(|p| p.to_str().unwrap()));
    let out = pmb(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    for f in ["sweep.csv", "knee_torque.svg"] {
        assert_eq!(
            std::fs::read(full.join(f)).unwrap(),
            std::fs::read(merged.join(f)).unwrap(),
            "{f}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
