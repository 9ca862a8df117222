//! Issue 15's reliability promises for the binary (README "How errors look"): closed pipes
//! and full disks, bounded work, safe writes, output paths checked before the work, ranges
//! that keep both ends.

use super::{json, pmb, stderr};
use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};

fn scratch(name: &str) -> std::path::PathBuf {
    crate::scratch_dir("rel", name)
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

#[test]
fn a_special_file_output_is_written_in_place_never_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let out = pmb(&["gait", "--family", "quartic", "--series", "/dev/null"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let t = std::fs::symlink_metadata("/dev/null").unwrap().file_type();
    assert!(t.is_char_device(), "/dev/null is no longer a device: {t:?}");
    pmb::output::write_atomic(std::path::Path::new("/dev/null"), b"x").unwrap();
    let t = std::fs::symlink_metadata("/dev/null").unwrap().file_type();
    assert!(t.is_char_device(), "/dev/null is no longer a device: {t:?}");
    // A folder is still refused.
    let dir = scratch("special");
    std::fs::create_dir_all(&dir).unwrap();
    assert!(pmb::output::write_atomic(&dir, b"x").is_err());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_symlink_output_keeps_the_link_and_replaces_its_target() {
    let dir = scratch("symlink");
    std::fs::create_dir_all(dir.join("data")).unwrap();
    let real = dir.join("data/real.csv");
    std::fs::write(&real, b"old\n").unwrap();
    let link = dir.join("link.csv");
    std::os::unix::fs::symlink("data/real.csv", &link).unwrap();
    let out = pmb(&[
        "gait",
        "--family",
        "quartic",
        "--series",
        link.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(
        std::fs::read_link(&link).unwrap(),
        Path::new("data/real.csv")
    );
    let new = std::fs::read_to_string(&real).unwrap();
    assert!(new.starts_with("t_s,x_m,y_m"), "{new}");
    // A link to a file not yet there: the file is created where the link points.
    let dangling = dir.join("later.csv");
    std::os::unix::fs::symlink("data/later-target.csv", &dangling).unwrap();
    pmb::output::write_atomic(&dangling, b"new\n").unwrap();
    assert!(
        std::fs::symlink_metadata(&dangling)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(
        std::fs::read(dir.join("data/later-target.csv")).unwrap(),
        b"new\n"
    );
    super::errors::assert_no_leftovers(&dir);
    super::errors::assert_no_leftovers(&dir.join("data"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_250_byte_output_name_works() {
    let dir = scratch("long-name");
    std::fs::create_dir_all(&dir).unwrap();
    let name = format!("{}.csv", "s".repeat(246));
    assert_eq!(name.len(), 250);
    let path = dir.join(&name);
    let out = pmb(&[
        "gait",
        "--family",
        "quartic",
        "--series",
        path.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(std::fs::read_to_string(&path).unwrap().starts_with("t_s,"));
    // A 255-byte name (the limit) too, through the library.
    let longest = dir.join("n".repeat(255));
    pmb::output::write_atomic(&longest, b"x").unwrap();
    assert_eq!(std::fs::read(&longest).unwrap(), b"x");
    super::errors::assert_no_leftovers(&dir);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn stale_temporaries_of_a_dead_run_are_removed_by_the_next_write() {
    let dir = scratch("stale");
    std::fs::create_dir_all(&dir).unwrap();
    // A process that has ended: its pid names a killed run's temporary.
    let mut child = Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    assert!(!Path::new(&format!("/proc/{dead}")).exists());
    let stale = dir.join(format!(".out.csv.pmb-tmp-{dead}-0"));
    std::fs::write(&stale, b"half").unwrap();
    // One of a process still running (this test) stays: that run may still rename it.
    let live = dir.join(format!(".out.csv.pmb-tmp-{}-3", std::process::id()));
    std::fs::write(&live, b"busy").unwrap();
    // Another output's temporary is not this write's business.
    let other = dir.join(format!(".other.csv.pmb-tmp-{dead}-0"));
    std::fs::write(&other, b"half").unwrap();
    let out = pmb(&[
        "gait",
        "--family",
        "quartic",
        "--series",
        dir.join("out.csv").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(!stale.exists(), "the dead run's temporary is still there");
    assert!(live.exists() && other.exists());
    assert!(dir.join("out.csv").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_output_that_exists_as_a_folder_is_refused_before_any_work() {
    for name in ["report.html", "cot_map.svg", "report.md"] {
        let dir = scratch("report-folder");
        std::fs::create_dir_all(dir.join(name)).unwrap();
        assert_usage(
            &["report", "--out", dir.to_str().unwrap()],
            &[name, "folder"],
        );
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(left.len(), 1, "written before the refusal: {left:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }
    let sweep = |d: &str, extra: &[&'static str]| -> Vec<String> {
        let mut v: Vec<String> = [
            "sweep",
            "--family",
            "quartic",
            "--theta0-deg",
            "10:20:5",
            "--beta0-deg",
            "5:10:5",
            "--out",
            d,
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    for name in ["max_force.svg", "cot.svg", "summary.json", "sweep.csv"] {
        let dir = scratch("sweep-folder");
        std::fs::create_dir_all(dir.join(name)).unwrap();
        let args = sweep(dir.to_str().unwrap(), &[]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_usage(&args, &[name, "folder"]);
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(left.len(), 1, "written before the refusal: {left:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }
    // Without figures, a folder named like a figure is not in the way.
    let dir = scratch("sweep-no-figures");
    std::fs::create_dir_all(dir.join("cot.svg")).unwrap();
    let args = sweep(dir.to_str().unwrap(), &["--no-figures"]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = pmb(&args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Exit 1 with one stderr line naming the file, and with `--json` the io-error object.
fn assert_io_failure(args: &[&str], json_too: bool, names: &str) {
    let out = pmb(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(
        err.contains("cannot write") && err.contains(names),
        "{args:?}: {err}"
    );
    if json_too {
        let v = json(&out);
        assert_eq!(v["error"]["kind"], "io-error", "{v}");
        assert_eq!(v["error"]["message"].as_str().unwrap(), err.trim_end());
    }
}

#[test]
fn a_write_failure_after_the_work_is_exit_1_with_the_io_error() {
    // /dev/full takes the write in place and fails it: after the gait was computed.
    assert_io_failure(
        &[
            "gait",
            "--family",
            "quartic",
            "--series",
            "/dev/full",
            "--json",
        ],
        true,
        "/dev/full",
    );
    assert_io_failure(
        &["gait", "--family", "quartic", "--series", "/dev/full"],
        false,
        "/dev/full",
    );
    let dir = scratch("full-sweep");
    std::fs::create_dir_all(&dir).unwrap();
    std::os::unix::fs::symlink("/dev/full", dir.join("summary.json")).unwrap();
    assert_io_failure(
        &[
            "sweep",
            "--family",
            "quartic",
            "--theta0-deg",
            "10:20:5",
            "--beta0-deg",
            "5:10:5",
            "--out",
            dir.to_str().unwrap(),
            "--json",
        ],
        true,
        "summary.json",
    );
    let _ = std::fs::remove_dir_all(&dir);
    let dir = scratch("full-report");
    std::fs::create_dir_all(&dir).unwrap();
    std::os::unix::fs::symlink("/dev/full", dir.join("report.md")).unwrap();
    // The report prints its progress first; its last line is the failure.
    let out = pmb(&["report", "--out", dir.to_str().unwrap()]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let last = err.trim_end().lines().last().unwrap();
    assert!(
        last.contains("cannot write") && last.contains("report.md"),
        "{err}"
    );
    assert!(
        std::fs::symlink_metadata(dir.join("report.md"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn one_by_n_and_n_by_one_sweeps_draw_line_charts() {
    for (theta, beta, axis) in [
        ("10:10:1", "1:34:1", "velocity angle beta0"),
        ("10:30:1", "5:5:1", "attack angle theta0"),
        ("17:17:1", "9:9:1", "velocity angle beta0"),
    ] {
        let dir = scratch("one-axis");
        let out = pmb(&[
            "sweep",
            "--family",
            "tuned-quartic",
            "--theta0-deg",
            theta,
            "--beta0-deg",
            beta,
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{theta} {beta}: {}",
            stderr(&out)
        );
        for f in ["cot.svg", "max_force.svg"] {
            let svg = std::fs::read_to_string(dir.join(f)).unwrap();
            assert!(
                svg.contains("<svg") && svg.contains(axis),
                "{theta} {beta}: {f}"
            );
            assert!(!svg.contains("NaN"), "{theta} {beta}: {f}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// `sh -c 'SETUP; exec pmb ARGS'`: the shell's `$$` is the pid `pmb` runs under, so SETUP
/// can plant files at the names a pid-derived scheme would choose.
fn exec_pmb_after(setup: &str, args: &[&str]) -> std::process::Output {
    let mut script = format!("{setup}; exec \"$0\"");
    for k in 1..=args.len() {
        script.push_str(&format!(" \"${{{k}}}\""));
    }
    Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_pmb"))
        .args(args)
        .output()
        .expect("sh runs")
}

#[test]
fn links_planted_at_the_probe_and_temporary_names_leave_their_targets_untouched() {
    let dir = scratch("planted");
    std::fs::create_dir_all(&dir).unwrap();
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, "precious\n").unwrap();
    let (d, v) = (dir.to_str().unwrap(), victim.to_str().unwrap());
    // Every name the old scheme could pick: the probe `.pmb-write-probe-PID` and the
    // temporaries `.NAME.pmb-tmp-PID-N` for the first 64 counters.
    let setup = format!(
        "ln -s '{v}' '{d}/.pmb-write-probe-'$$ && n=0 && while [ $n -lt 64 ]; do \
         ln -s '{v}' '{d}/.out.csv.pmb-tmp-'$$-$n; n=$((n+1)); done"
    );
    let series = dir.join("out.csv");
    let out = exec_pmb_after(
        &setup,
        &[
            "gait",
            "--family",
            "tuned-quartic",
            "--series",
            series.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious\n");
    let csv = std::fs::read_to_string(&series).unwrap();
    assert!(csv.starts_with("t_s,x_m,"), "{csv}");
    assert!(
        !std::fs::symlink_metadata(&series)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    // The planted links stay links (nothing was written through or over them).
    let links = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_type().unwrap().is_symlink())
        .count();
    assert_eq!(links, 65);
}

#[test]
fn a_read_only_output_is_refused_not_replaced() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("read-only");
    std::fs::create_dir_all(&dir).unwrap();
    let series = dir.join("kept.csv");
    std::fs::write(&series, "mine\n").unwrap();
    std::fs::set_permissions(&series, std::fs::Permissions::from_mode(0o444)).unwrap();
    let out = pmb(&[
        "gait",
        "--family",
        "quartic",
        "--series",
        series.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("read-only"), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
    assert_eq!(std::fs::read_to_string(&series).unwrap(), "mine\n");
    // In the library too: write_atomic refuses it and leaves it as it was.
    let e = pmb::output::write_atomic(&series, b"theirs\n").unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::PermissionDenied);
    assert_eq!(std::fs::read_to_string(&series).unwrap(), "mine\n");
}
