//! Issue 15's reliability promises for the binary (README "How errors look"): closed pipes
//! and full disks, bounded work, safe writes, output paths checked before the work, ranges
//! that keep both ends.

use super::{json, pmb, stderr};
use std::io::Read;
use std::path::PathBuf;
use std::process::{Command, Stdio};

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

/// The commands of item 1, each quick and printing on stdout.
const PRINTING: [&[&str]; 6] = [
    &["table1"],
    &["table1", "--json"],
    &["gait", "--family", "quartic"],
    &["gait", "--family", "quartic", "--json"],
    &[
        "scan",
        "--family",
        "free-sextic",
        "--param",
        "a",
        "--range",
        "-30:10:10",
    ],
    &[
        "optimize",
        "--family",
        "free-sextic",
        "--param",
        "a=-30:10",
        "--minimize",
        "max-force",
    ],
];

fn spawn(args: &[&str], stdout: Stdio, stderr: Stdio) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_pmb"))
        .args(args)
        .stdout(stdout)
        .stderr(stderr)
        .spawn()
        .expect("the pmb binary runs")
}

fn dev_full() -> Stdio {
    Stdio::from(
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .expect("/dev/full opens"),
    )
}

#[test]
fn a_full_stdout_is_exit_1_with_one_line() {
    for args in PRINTING {
        let out = spawn(args, dev_full(), Stdio::piped())
            .wait_with_output()
            .unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("error: cannot write to standard output: ")
                && err.contains("No space left"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn a_closed_pipe_ends_quietly_without_a_panic() {
    // The read end closed before the command prints: it stops quietly (exit 1, or 0 when it
    // happened to print first), nothing on stderr.
    for args in PRINTING {
        let mut child = spawn(args, Stdio::piped(), Stdio::piped());
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = stderr(&out);
        assert!(
            matches!(out.status.code(), Some(0 | 1)),
            "{args:?}: {:?} {err}",
            out.status
        );
        assert!(err.is_empty(), "{args:?}: {err}");
    }
    // `| head -c 1` on an output larger than the pipe holds: the write meets the closed
    // pipe for sure (exit 1, silent).
    let mut child = spawn(
        &[
            "scan",
            "--family",
            "free-sextic",
            "--param",
            "a",
            "--range",
            "-30:10:0.1",
            "--json",
        ],
        Stdio::piped(),
        Stdio::piped(),
    );
    let mut first = [0u8; 1];
    child
        .stdout
        .as_mut()
        .unwrap()
        .read_exact(&mut first)
        .unwrap();
    assert_eq!(&first, b"{");
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.is_empty(), "{err}");
}

#[test]
fn a_full_stderr_does_not_panic_the_report() {
    let dir = scratch("report-stderr");
    let out = spawn(
        &["report", "--out", dir.to_str().unwrap()],
        Stdio::piped(),
        dev_full(),
    )
    .wait_with_output()
    .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(dir.join("report.html").is_file());
    // A bad argument with stderr full: still exit 2, not a panic.
    let out = spawn(&["gait", "--family", "ellipse"], Stdio::piped(), dev_full())
        .wait_with_output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Exit 2 with one stderr line `error: ...` containing every one of `names`; nothing on
/// stdout.
fn assert_usage(args: &[&str], names: &[&str]) {
    let out = pmb(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    for n in names {
        assert!(err.contains(n), "{args:?}: `{n}` not named in: {err}");
    }
    assert!(out.stdout.is_empty(), "{args:?}");
}

#[test]
fn the_grid_limit_is_on_the_product_of_the_axes_and_grid_is_bounded() {
    let dir = scratch("cells");
    let d = dir.to_str().unwrap();
    // 8801 x 8801 = 77 457 601 cells: each axis is under the per-axis limit, the product not.
    assert_usage(
        &[
            "sweep",
            "--family",
            "quartic",
            "--theta0-deg",
            "1:89:0.01",
            "--beta0-deg",
            "1:89:0.01",
            "--out",
            d,
        ],
        &["8801", "77457601", "--theta0-deg", "--beta0-deg"],
    );
    // 881 x 1761 = 1 551 441, just over a million.
    assert_usage(
        &[
            "sweep",
            "--family",
            "quartic",
            "--theta0-deg",
            "1:89:0.1",
            "--beta0-deg",
            "1:89:0.05",
            "--out",
            d,
        ],
        &["881", "1761", "1551441"],
    );
    assert!(!dir.exists(), "nothing is written for a refused grid");
    for g in ["18446744073709551615", "10001", "1", "0", "-3", "1e3"] {
        assert_usage(
            &[
                "optimize",
                "--family",
                "free-sextic",
                "--param",
                "a=-30:10",
                "--minimize",
                "cot",
                "--grid",
                g,
            ],
            &["--grid", "10000"],
        );
    }
}
