//! `pmb gait` in 3D (README "Running in 3D", docs/model.md "The stance in 3D"): the fields, the
//! series' z columns, the periodic alternating gait read back from its own JSON, the run-time
//! declaration against its compiled twin, and the refusals.

use super::{json, pmb, stderr};

fn gait(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["gait", "--json"];
    all.extend_from_slice(args);
    let out = pmb(&all);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    json(&out)
}

fn f(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

#[test]
fn the_periodic_alternating_gait_takes_off_mirrored() {
    for vz in ["0.1", "-0.15"] {
        let v = gait(&["--family", "tuned-quartic", "--vz", vz, "--periodic-3d"]);
        let vz0: f64 = vz.parse().unwrap();
        assert_eq!(f(&v, "vz0_mps"), vz0);
        // (vx, vy, vz) at touch-down -> (vx, -vy, -vz) at take-off.
        assert!((f(&v, "takeoff_vz_mps") + vz0).abs() < 1e-9, "{v}");
        assert!((f(&v, "takeoff_vx_mps") - f(&v, "vx0_mps")).abs() < 1e-9);
        assert!((f(&v, "takeoff_vy_mps") + f(&v, "vy0_mps")).abs() < 1e-9);
        assert_eq!(v["periodic"], true);
        assert_eq!(f(&v, "foot_azimuth_deg").signum(), vz0.signum());
        // Replaying the solved azimuth as given reproduces the gait.
        let az = format!("{}", f(&v, "foot_azimuth_deg"));
        let again = gait(&[
            "--family",
            "tuned-quartic",
            "--vz",
            vz,
            "--foot-azimuth-deg",
            &az,
        ]);
        assert!((f(&again, "max_force_n") - f(&v, "max_force_n")).abs() < 1e-6);
        // h = x zd - z xd at touch-down, from the touch-down fields alone.
        let (th, phi) = (
            f(&v, "theta0_deg").to_radians(),
            f(&v, "foot_azimuth_deg").to_radians(),
        );
        let rho0 = 0.95 * th.sin();
        let (x, z) = (-rho0 * phi.cos(), -rho0 * phi.sin());
        let h = x * vz0 - z * f(&v, "vx0_mps");
        assert!((f(&v, "h_m2ps") - h).abs() < 1e-12, "{v}");
        assert!(f(&v, "rho_min_m") < rho0);
        assert!(f(&v, "verification_error_m") <= 1e-6);
    }
}

#[test]
fn the_plane_through_the_3d_flags_is_the_planar_gait() {
    let plane = gait(&[
        "--family",
        "free-sextic",
        "--param",
        "a=-12",
        "--method",
        "time",
    ]);
    let space = gait(&[
        "--family",
        "free-sextic",
        "--param",
        "a=-12",
        "--vz",
        "0",
        "--foot-azimuth-deg",
        "0",
    ]);
    for key in [
        "stance_time_s",
        "max_force_n",
        "work_j",
        "cot",
        "step_length_m",
    ] {
        let (a, b) = (f(&space, key), f(&plane, key));
        assert!((a - b).abs() <= 1e-9 * b.abs(), "{key}: {a} vs {b}");
    }
    assert_eq!(space["dpsi_deg"], serde_json::Value::Null);
}

#[test]
fn a_declared_family_plans_in_3d_like_its_compiled_twin() {
    let compiled = gait(&[
        "--family",
        "tuned-quartic",
        "--vz",
        "0.2",
        "--foot-azimuth-deg",
        "15",
    ]);
    let declared = gait(&[
        "--family-file",
        "examples/families/tuned-quartic.family",
        "--vz",
        "0.2",
        "--foot-azimuth-deg",
        "15",
    ]);
    for key in ["stance_time_s", "max_force_n", "takeoff_vz_mps", "dpsi_deg"] {
        let (a, b) = (f(&declared, key), f(&compiled, key));
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "{key}: {a} vs {b}"
        );
    }
}

#[test]
fn the_series_gains_the_lateral_columns() {
    let out = pmb(&[
        "gait",
        "--family",
        "circle",
        "--vz",
        "0.2",
        "--foot-azimuth-deg",
        "10",
        "--series",
        "-",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<_> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[9..12], ["z_m", "zd_mps", "fz_n"]);
    // The knee's columns follow (the default leg, thigh and shank 0.5 m).
    assert_eq!(header[12..14], ["knee_angle_deg", "knee_torque_nm"]);
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        // The leg force is along the leg: (fx, fy, fz) parallel to (x, y, z), F its length.
        let (x, y, z, fx, fy, fz) = (v[1], v[2], v[9], v[6], v[7], v[11]);
        let r = (x * x + y * y + z * z).sqrt();
        assert!((fx.hypot(fy).hypot(fz) - v[5].abs()).abs() < 1e-9 * v[5].abs().max(1.0));
        assert!((fz * r - v[5] * z).abs() < 1e-9 * v[5].abs().max(1.0));
        // The knee of the 3D leg length, by the law of cosines: F l1 l2 sin(gamma) / r.
        let gamma = ((0.5f64 * 0.5 + 0.5 * 0.5 - r * r) / (2.0 * 0.5 * 0.5)).acos();
        let torque = v[5] * 0.5 * 0.5 * gamma.sin() / r;
        assert!((v[12] - gamma.to_degrees()).abs() < 1e-9, "{line}");
        assert!(
            (v[13] - torque).abs() < 1e-9 * torque.abs().max(1.0),
            "{line}"
        );
    }
}

#[test]
fn what_cannot_plan_in_3d_is_refused() {
    for (args, code, what) in [
        (
            &["--family", "slip", "--vz", "0.1"][..],
            2,
            "does not plan in 3D",
        ),
        (
            &["--family", "takeoff-quintic", "--vz", "0.1"][..],
            2,
            "does not plan in 3D",
        ),
        (
            &["--family", "tuned-quartic", "--periodic-3d"][..],
            2,
            "other than 0",
        ),
        (
            &["--family", "tuned-quartic", "--foot-azimuth-deg", "95"][..],
            2,
            "(-90, 90)",
        ),
        (
            &["--family", "tuned-quartic", "--vz", "0.5", "--periodic-3d"][..],
            1,
            "no-periodic-azimuth",
        ),
        (
            &[
                "--family",
                "tuned-quartic",
                "--vz",
                "-3",
                "--foot-azimuth-deg",
                "60",
            ][..],
            1,
            "foot-behind",
        ),
    ] {
        let mut all = vec!["gait", "--json"];
        all.extend_from_slice(args);
        let out = pmb(&all);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {}", stderr(&out));
        let said = format!("{}{}", String::from_utf8_lossy(&out.stdout), stderr(&out));
        assert!(said.contains(what), "{args:?}: {said}");
    }
}

#[test]
fn the_three_foot_placement_policies_multipliers() {
    let stab = |policy: &str| {
        let out = pmb(&[
            "stability",
            "--3d",
            "--vz",
            "0.1",
            "--policy",
            policy,
            "--json",
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        json(&out)
    };
    let heading_multiplier = |v: &serde_json::Value| {
        let ms = v["multipliers"].as_array().unwrap();
        assert_eq!(ms.len(), 3);
        let moduli: Vec<f64> = v["moduli"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m.as_f64().unwrap())
            .collect();
        assert!(moduli.windows(2).all(|w| w[0] >= w[1]), "{v}");
        let neutral: Vec<usize> = v["neutral"]
            .as_array()
            .unwrap()
            .iter()
            .map(|i| i.as_u64().unwrap() as usize)
            .collect();
        assert_eq!(neutral.len(), 2);
        for &i in &neutral {
            assert_eq!(ms[i], serde_json::json!([1.0, 0.0]));
        }
        let k = (0..3).find(|i| !neutral.contains(i)).unwrap();
        ms[k][0].as_f64().unwrap()
    };
    let world = stab("world");
    assert!(heading_multiplier(&world) < -1.0, "{world}");
    assert_eq!(world["stable"], false);
    assert_eq!(world["verdict"], "unstable");
    let heading = stab("heading");
    assert!(
        (heading_multiplier(&heading) + 1.0).abs() < 1e-6,
        "{heading}"
    );
    assert_eq!(heading["verdict"], "neutral");
    assert_eq!(heading["stable"], false);
    let deadbeat = stab("lateral-deadbeat");
    assert!(heading_multiplier(&deadbeat).abs() < 1e-6, "{deadbeat}");
    assert_eq!(deadbeat["stable"], true);
    // The periodic gait is the one `pmb gait --periodic-3d` solves.
    let g = gait(&["--family", "tuned-quartic", "--vz", "0.1", "--periodic-3d"]);
    assert!((f(&world, "foot_azimuth_deg") - f(&g, "foot_azimuth_deg")).abs() < 1e-9);
    for (args, what) in [
        (&["stability", "--3d"][..], "--vz"),
        (
            &["stability", "--3d", "--vz", "0.1", "--policy", "symmetric"][..],
            "planar policy",
        ),
        (&["stability", "--policy", "heading"][..], "--3d"),
        (
            &["stability", "--3d", "--vz", "0.1", "--family", "slip"][..],
            "does not plan in 3D",
        ),
    ] {
        let out = pmb(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(stderr(&out).contains(what), "{args:?}: {}", stderr(&out));
    }
}

fn steps3d(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["steps", "--3d", "--json"];
    all.extend_from_slice(args);
    let out = pmb(&all);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    json(&out)
}

/// The heading of each step's touch-down in the frame folded by the mirror z -> -z (the
/// second foot's steps mirrored), minus the periodic gait's.
fn folded_heading_errors(run: &serde_json::Value) -> Vec<f64> {
    let steps = run["steps"].as_array().unwrap();
    let alpha_star = f(&steps[0], "heading_deg");
    steps
        .iter()
        .map(|s| {
            let side = if s["side"] == "first" { 1.0 } else { -1.0 };
            side * f(s, "heading_deg") - alpha_star
        })
        .collect()
}

#[test]
fn steps_in_3d_follow_each_policys_multiplier() {
    // Undisturbed, every policy runs the periodic alternating gait.
    let calm = steps3d(&["--vz", "0.1", "--steps", "4"]);
    for s in calm["steps"].as_array().unwrap() {
        assert!((f(s, "vz_mps").abs() - 0.1).abs() < 1e-9, "{s}");
        assert!((f(s, "vx_mps") - 3.0).abs() < 1e-9, "{s}");
    }
    // A small lateral push at step 2: the heading error then scales by the policy's
    // multiplier each step (`pmb stability --3d`, an independent route: differences of the
    // folded map at the periodic gait).
    for policy in ["world", "heading"] {
        let m = {
            let out = pmb(&[
                "stability",
                "--3d",
                "--vz",
                "0.1",
                "--policy",
                policy,
                "--json",
            ]);
            let v = json(&out);
            let ms = v["multipliers"].as_array().unwrap();
            let k = (0..3)
                .find(|i| {
                    !v["neutral"]
                        .as_array()
                        .unwrap()
                        .contains(&serde_json::json!(i))
                })
                .unwrap();
            ms[k][0].as_f64().unwrap()
        };
        let run = steps3d(&[
            "--vz",
            "0.1",
            "--steps",
            "6",
            "--policy",
            policy,
            "--push",
            "2:0:0.002",
        ]);
        let e = folded_heading_errors(&run);
        for k in 2..5 {
            let ratio = e[k + 1] / e[k];
            assert!(
                (ratio - m).abs() < 0.02 * m.abs(),
                "{policy} step {k}: {ratio} vs {m}"
            );
        }
    }
    // Lateral-deadbeat: back on the periodic lateral speed one step after the push.
    let run = steps3d(&[
        "--vz",
        "0.1",
        "--steps",
        "5",
        "--policy",
        "lateral-deadbeat",
        "--push",
        "2:0.05:0.05",
    ]);
    for s in &run["steps"].as_array().unwrap()[2..] {
        assert!((f(s, "vz_mps").abs() - 0.1).abs() < 1e-9, "{s}");
    }
    // The footprints: each foot rho0 from its touch-down COM, at the step's azimuth.
    let theta0 = f(&run, "theta0_deg").to_radians();
    for s in run["steps"].as_array().unwrap() {
        let (com, foot) = (&s["com_m"], &s["foot_m"]);
        let (dx, dz) = (
            foot[0].as_f64().unwrap() - com[0].as_f64().unwrap(),
            foot[1].as_f64().unwrap() - com[1].as_f64().unwrap(),
        );
        assert!((dx.hypot(dz) - 0.95 * theta0.sin()).abs() < 1e-12);
        assert!((dz.atan2(dx).to_degrees() - f(s, "foot_azimuth_deg")).abs() < 1e-9);
    }
}

#[test]
fn steps_in_3d_write_their_files_and_refuse_what_does_not_apply() {
    let dir = crate::scratch_dir("space", "steps3d");
    let out = pmb(&[
        "steps",
        "--3d",
        "--vz",
        "0.1",
        "--steps",
        "4",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let csv = std::fs::read_to_string(dir.join("steps.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5);
    assert!(
        std::fs::read_to_string(dir.join("top_view.svg"))
            .unwrap()
            .contains("<svg")
    );
    let _ = std::fs::remove_dir_all(&dir);
    for (args, what) in [
        (&["steps", "--3d", "--steps", "3"][..], "--vz"),
        (
            &["steps", "--3d", "--vz", "0.1", "--steps", "3", "--compare"][..],
            "--compare",
        ),
        (
            &[
                "steps", "--3d", "--vz", "0.1", "--steps", "3", "--stairs", "0.02:0.3",
            ][..],
            "--stairs",
        ),
        (
            &[
                "steps",
                "--steps",
                "3",
                "--push",
                "2:0:0.1",
                "--family",
                "tuned-quartic",
            ][..],
            "--3d",
        ),
        (&["steps", "--steps", "3", "--policy", "world"][..], "--3d"),
        (
            &[
                "steps", "--3d", "--vz", "0.1", "--steps", "3", "--family", "slip",
            ][..],
            "does not plan in 3D",
        ),
    ] {
        let out = pmb(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(what), "{args:?}: {}", stderr(&out));
    }
}

/// The two 3D planners from the command line (docs/model.md "Solving the 3D stance in rho"): the
/// default solves the stance in rho and says so (`method`, `spectral_degree`), `--method time`
/// plans it in time; their gaits agree to 1e-9 at rtol 1e-12, and both replays stay within
/// 1e-6 m. The plane itself is handed to the time planner with the reason.
#[test]
fn the_3d_gait_is_solved_in_rho_unless_time_is_asked() {
    let base = [
        "--family",
        "free-sextic",
        "--vz",
        "0.2",
        "--foot-azimuth-deg",
        "15",
        "--rtol",
        "1e-12",
    ];
    let spectral = gait(&base);
    let time = gait(&[&base[..], &["--method", "time"]].concat());
    assert_eq!(spectral["method"], "spectral", "{spectral}");
    assert!(f(&spectral, "spectral_degree") >= 24.0, "{spectral}");
    assert_eq!(time["method"], "time");
    assert!(time["spectral_degree"].is_null(), "{time}");
    for key in [
        "stance_time_s",
        "max_force_n",
        "mid_force_n",
        "work_j",
        "cot",
        "step_length_m",
        "peak_power_w",
        "rho_min_m",
        "dpsi_deg",
        "takeoff_vx_mps",
        "takeoff_vz_mps",
        "max_knee_torque_nm",
    ] {
        let (a, b) = (f(&spectral, key), f(&time, key));
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "{key}: in rho {a}, in time {b}"
        );
    }
    for v in [&spectral, &time] {
        assert!(f(v, "verification_error_m") < 1e-6, "{v}");
    }
    let plane = gait(&[
        "--family",
        "free-sextic",
        "--vz",
        "0",
        "--foot-azimuth-deg",
        "0",
    ]);
    assert_eq!(plane["method"], "time");
    assert_eq!(plane["spectral_fallback"], "near-foot", "{plane}");
}

#[test]
fn table_1s_path_families_in_3d_at_the_plane_are_their_planar_gaits() {
    // docs/model.md "The stance in 3D": vz0 = 0, phi0 = 0 is the plane; every path family of
    // Table 1 (all even, all ending at the mirror point) through the 3D planner against its
    // planar gait on both planners, to 1e-9.
    for family in [
        "circle",
        "quadratic",
        "quartic",
        "sextic",
        "tuned-quartic",
        "free-sextic",
    ] {
        let space = gait(&["--family", family, "--vz", "0", "--foot-azimuth-deg", "0"]);
        for method in ["time", "spectral"] {
            let plane = gait(&["--family", family, "--method", method]);
            for key in [
                "stance_time_s",
                "max_force_n",
                "mid_force_n",
                "work_j",
                "cot",
                "step_length_m",
                "peak_power_w",
            ] {
                let (a, b) = (f(&space, key), f(&plane, key));
                assert!(
                    (a - b).abs() <= 1e-9 * b.abs(),
                    "{family} {method} {key}: {a} vs {b}"
                );
            }
            assert_eq!(space["humps"], plane["humps"], "{family}");
        }
    }
}
