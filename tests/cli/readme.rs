//! The README's shown outputs are what the commands print (the readable `pmb gait --family
//! tuned-quartic`, the take-off quintic's and `pmb table1`, line for line), and its library quick start is the crate
//! doctest of `src/lib.rs`. `UPDATE=1 cargo test --test system cli::readme` rewrites those
//! README blocks (read the diff before committing).

use super::{pmb, stderr};
use std::path::PathBuf;
use std::sync::Mutex;

/// The two tests run on parallel threads; UPDATE=1 rewrites one file.
static README: Mutex<()> = Mutex::new(());

fn readme_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("README.md")
}

/// The byte range of the body of the first fenced block after the line containing `marker`.
fn block_after(readme: &str, marker: &str) -> std::ops::Range<usize> {
    let at = readme
        .find(marker)
        .unwrap_or_else(|| panic!("README has no line with `{marker}`"));
    let open = at + readme[at..].find("\n```").expect("a fenced block follows") + 1;
    let start = open + readme[open..].find('\n').expect("the fence line ends") + 1;
    let end = start + readme[start..].find("```\n").expect("the block closes");
    start..end
}

/// Compares (or with UPDATE=1 rewrites) the README block after `marker` with `pmb args`.
fn check(marker: &str, args: &[&str]) {
    check_lines(marker, args, |line| line.to_string());
}

/// [`check`], both sides read through `same` (which blanks what two runs do not share, such
/// as a wall time).
fn check_lines(marker: &str, args: &[&str], same: fn(&str) -> String) {
    let out = pmb(args);
    assert!(out.status.success(), "pmb {args:?}: {}", stderr(&out));
    let printed = String::from_utf8(out.stdout).expect("UTF-8 output");
    let path = readme_path();
    let _guard = README.lock().unwrap_or_else(|e| e.into_inner());
    let readme = std::fs::read_to_string(&path).expect("README.md reads");
    let range = block_after(&readme, marker);
    if std::env::var_os("UPDATE").is_some() {
        let mut new = readme.clone();
        new.replace_range(range, &printed);
        if new != readme {
            std::fs::write(&path, new).expect("README.md writes");
        }
        return;
    }
    let shown: Vec<String> = readme[range].lines().map(same).collect();
    let got: Vec<String> = printed.lines().map(same).collect();
    let mut diffs = Vec::new();
    for i in 0..shown.len().max(got.len()) {
        let (s, g) = (shown.get(i), got.get(i));
        if s != g {
            diffs.push(format!(
                "line {}:\n  README: {}\n  prints: {}",
                i + 1,
                s.map_or("(none)", |v| v.as_str()),
                g.map_or("(none)", |v| v.as_str())
            ));
        }
    }
    assert!(
        diffs.is_empty(),
        "README block after `{marker}` differs from `pmb {}` (UPDATE=1 cargo test --test system cli::readme rewrites it):\n{}",
        args.join(" "),
        diffs.join("\n")
    );
}

#[test]
fn readme_gait_block_is_what_gait_prints() {
    check(
        "One gait, readable form (`cargo run --release -- gait --family tuned-quartic`)",
        &["gait", "--family", "tuned-quartic"],
    );
}

#[test]
fn readme_takeoff_block_is_what_gait_prints() {
    check(
        "`cargo run --release -- gait --family takeoff-quintic --takeoff-vx 3.05 --takeoff-vy 0.55`",
        &[
            "gait",
            "--family",
            "takeoff-quintic",
            "--takeoff-vx",
            "3.05",
            "--takeoff-vy",
            "0.55",
        ],
    );
}

#[test]
fn readme_table1_block_is_what_table1_prints() {
    check("`cargo run --release -- table1` reproduces", &["table1"]);
}

#[test]
fn readme_steps_block_is_what_steps_prints() {
    check(
        "`cargo run --release -- steps --compare --family tuned-quartic --steps 6 --terrain 3:-0.05`",
        &[
            "steps",
            "--compare",
            "--family",
            "tuned-quartic",
            "--steps",
            "6",
            "--terrain",
            "3:-0.05",
        ],
    );
}

#[test]
fn readme_stairs_block_is_what_steps_prints() {
    check(
        "`cargo run --release -- steps --policy deadbeat-seen --steps 6 --stairs 0.02:0.3`",
        &[
            "steps",
            "--policy",
            "deadbeat-seen",
            "--steps",
            "6",
            "--stairs",
            "0.02:0.3",
        ],
    );
}

#[test]
fn readme_deadbeat_blocks_are_what_steps_and_stability_print() {
    check(
        "`cargo run --release -- steps --policy deadbeat --steps 5 --push 2:0.1 --terrain 4:-0.05`",
        &[
            "steps",
            "--policy",
            "deadbeat",
            "--steps",
            "5",
            "--push",
            "2:0.1",
            "--terrain",
            "4:-0.05",
        ],
    );
    check(
        "`cargo run --release -- stability --policy deadbeat`",
        &["stability", "--policy", "deadbeat"],
    );
}

#[test]
fn readme_transition_block_is_what_transition_prints() {
    check(
        "`cargo run --release -- transition --from-speed 3 --to-speed 3.5`",
        &["transition", "--from-speed", "3", "--to-speed", "3.5"],
    );
}

#[test]
fn readme_stability_block_is_what_stability_prints() {
    check(
        "`cargo run --release -- stability --policy slip`",
        &["stability", "--policy", "slip"],
    );
}

#[test]
fn readme_viability_block_is_what_viability_prints() {
    check_lines(
        "`cargo run --release -- viability --family slip --height 0.92:1.07:0.05",
        &[
            "viability",
            "--family",
            "slip",
            "--height",
            "0.92:1.07:0.05",
            "--speed",
            "1.5:4.5:1",
            "--action",
            "theta0-deg=8:40:8",
        ],
        |line| {
            if line.trim_start().starts_with("wall time") {
                "  wall time (varies)".to_string()
            } else {
                line.to_string()
            }
        },
    );
}

/// The code of the first doctest in `src/lib.rs`'s crate documentation.
fn lib_quick_start() -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs");
    let src = std::fs::read_to_string(path).expect("src/lib.rs reads");
    let mut code = String::new();
    let mut inside = false;
    for line in src
        .lines()
        .skip_while(|l| !l.starts_with("//!"))
        .take_while(|l| l.starts_with("//!"))
    {
        let text = line.strip_prefix("//! ").unwrap_or(&line[3..]);
        if text.starts_with("```") {
            if inside {
                return code;
            }
            inside = true;
        } else if inside {
            code.push_str(text);
            code.push('\n');
        }
    }
    panic!("src/lib.rs's crate docs have no closed code block")
}

#[test]
fn readme_quick_start_is_the_crate_doctest() {
    let path = readme_path();
    let _guard = README.lock().unwrap_or_else(|e| e.into_inner());
    let readme = std::fs::read_to_string(&path).expect("README.md reads");
    let range = block_after(&readme, "## Library quick start");
    let code = lib_quick_start();
    if std::env::var_os("UPDATE").is_some() {
        let mut new = readme.clone();
        new.replace_range(range, &code);
        if new != readme {
            std::fs::write(&path, new).expect("README.md writes");
        }
        return;
    }
    assert_eq!(
        readme[range].lines().collect::<Vec<_>>(),
        code.lines().collect::<Vec<_>>(),
        "README's quick start differs from src/lib.rs's doctest (UPDATE=1 cargo test --test system cli::readme copies it)"
    );
}

#[test]
fn readme_design_block_is_what_optimize_prints() {
    check_lines(
        "A design under a knee-torque and a step-frequency limit",
        &[
            "optimize",
            "--family",
            "free-sextic",
            "--param",
            "a=-20:5",
            "--vary",
            "theta0-deg=10:30",
            "--minimize",
            "cot",
            "--subject-to",
            "step-frequency<=3.2",
            "--subject-to",
            "knee-torque<=250",
        ],
        // The wall time at the end of the work line differs from run to run.
        |line| match line.rfind(" gaits, ") {
            Some(at) if line.contains("gradient evaluations") => line[..at].to_string(),
            _ => line.to_string(),
        },
    );
}

#[test]
fn readme_robustness_block_is_what_robustness_prints() {
    check("`cargo run --release -- robustness`:", &["robustness"]);
}

#[test]
fn readme_3d_block_is_what_gait_prints() {
    check(
        "`pmb gait --family tuned-quartic --vz 0.1 --periodic-3d`:",
        &[
            "gait",
            "--family",
            "tuned-quartic",
            "--vz",
            "0.1",
            "--periodic-3d",
        ],
    );
}

#[test]
fn readme_3d_stability_block_is_what_stability_prints() {
    check(
        "`cargo run --release -- stability --3d --vz 0.1`:",
        &["stability", "--3d", "--vz", "0.1"],
    );
    for policy in ["heading", "lateral-deadbeat"] {
        check(
            &format!("stability --3d --vz 0.1 --policy {policy}`:"),
            &["stability", "--3d", "--vz", "0.1", "--policy", policy],
        );
    }
}

#[test]
fn readme_general_sweep_block_is_what_sweep_over_prints() {
    let dir = crate::scratch_dir("readme", "over");
    let out = dir.join("over");
    check_lines(
        "--over speed=2:4:1 --over param:a=-20,-12 --out over`):",
        &[
            "sweep",
            "--family",
            "free-sextic",
            "--over",
            "speed=2:4:1",
            "--over",
            "param:a=-20,-12",
            "--out",
            out.to_str().expect("a UTF-8 scratch path"),
        ],
        // The folder and the wall time differ from run to run.
        |line| match line.strip_prefix("  wrote ") {
            Some(path) => format!("  wrote {}", path.rsplit('/').next().unwrap_or(path)),
            None if line.starts_with("  wall time ") => String::new(),
            None => line.to_string(),
        },
    );
    let _ = std::fs::remove_dir_all(&dir);
}
