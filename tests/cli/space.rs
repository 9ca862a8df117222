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
    assert_eq!(&header[9..], ["z_m", "zd_mps", "fz_n"]);
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        // The leg force is along the leg: (fx, fy, fz) parallel to (x, y, z), F its length.
        let (x, y, z, fx, fy, fz) = (v[1], v[2], v[9], v[6], v[7], v[11]);
        let r = (x * x + y * y + z * z).sqrt();
        assert!((fx.hypot(fy).hypot(fz) - v[5].abs()).abs() < 1e-9 * v[5].abs().max(1.0));
        assert!((fz * r - v[5] * z).abs() < 1e-9 * v[5].abs().max(1.0));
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
            &["--family", "tuned-quartic", "--vz", "0.1", "--thigh", "0.5"][..],
            2,
            "knee",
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
