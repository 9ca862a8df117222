//! Issue 15's reliability promises for the binary (README "How errors look"): closed pipes
//! and full disks, bounded work, safe writes, output paths checked before the work, ranges
//! that keep both ends.

use super::{json, pmb, stderr};
use std::path::PathBuf;

/// A fresh folder under the system's temporary folder.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pmb-rel-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn ranges_keep_both_ends_in_scan_and_sweep() {
    let out = pmb(&[
        "scan",
        "--family",
        "free-sextic",
        "--param",
        "a",
        "--range",
        "-30:10:25",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    let values: Vec<f64> = v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["value"].as_f64().unwrap())
        .collect();
    assert_eq!(values, [-30.0, -5.0, 10.0]);
    assert_eq!(v["range"]["n"], 3);
    assert!(v["range"]["rule"].as_str().unwrap().contains("then B"));

    let dir = scratch("range");
    let out = pmb(&[
        "sweep",
        "--family",
        "quartic",
        "--theta0-deg",
        "10:20:6",
        "--beta0-deg",
        "5:10:100",
        "--no-figures",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s = json(&out);
    assert_eq!(
        (s["theta0_deg"]["n"].clone(), s["beta0_deg"]["n"].clone()),
        (3.into(), 2.into())
    );
    assert_eq!(s["theta0_deg"]["stop"], 20.0);
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, b) = (col("theta0_deg"), col("beta0_deg"));
    let mut thetas = Vec::new();
    let mut betas = Vec::new();
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        thetas.push(f[t].parse::<f64>().unwrap());
        betas.push(f[b].parse::<f64>().unwrap());
    }
    thetas.dedup();
    betas.sort_by(f64::total_cmp);
    betas.dedup();
    assert_eq!(thetas, [10.0, 16.0, 20.0]);
    assert_eq!(betas, [5.0, 10.0]);
    let _ = std::fs::remove_dir_all(&dir);
}
