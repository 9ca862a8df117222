//! `--progress auto|always|never` off a terminal (the tests' standard error is a pipe, as a
//! batch job's log is): `always` brackets the work with lines, `never` and a short `auto` run
//! print none, and standard output is untouched either way.

use super::{pmb, stderr};

#[test]
fn progress_lines_go_to_standard_error_as_asked() {
    let dir = crate::scratch_dir("cli-progress", "sweep");
    let out_dir = dir.to_str().unwrap();
    let sweep = |mode: &str| {
        pmb(&[
            "sweep",
            "--family",
            "tuned-quartic",
            "--theta0-deg",
            "14:18:2",
            "--beta0-deg",
            "5:10:5",
            "--out",
            out_dir,
            "--no-figures",
            "--json",
            "--progress",
            mode,
        ])
    };
    let always = sweep("always");
    assert!(always.status.success(), "{}", stderr(&always));
    let err = stderr(&always);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(
        lines[0].starts_with("sweep tuned-quartic: 0/6 cells, "),
        "{err}"
    );
    assert!(
        lines[1].starts_with("sweep tuned-quartic: 6/6 cells, ") && lines[1].ends_with("(done)"),
        "{err}"
    );
    // Standard output is summary.json alone.
    let v: serde_json::Value = serde_json::from_slice(&always.stdout).unwrap();
    assert_eq!(v["cells"], 6);
    for mode in ["never", "auto"] {
        let out = sweep(mode);
        assert!(
            out.status.success() && stderr(&out).is_empty(),
            "{mode}: {}",
            stderr(&out)
        );
    }
    let bad = sweep("sometimes");
    assert_eq!(bad.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
    // The transition's search reports each attempt.
    let t = pmb(&[
        "transition",
        "--from-speed",
        "3",
        "--to-speed",
        "3.5",
        "--json",
        "--progress",
        "always",
    ]);
    assert!(t.status.success(), "{}", stderr(&t));
    let err = stderr(&t);
    assert!(
        err.lines().last().unwrap().contains("step(s) feasible") && err.contains("(done)"),
        "{err}"
    );
}
