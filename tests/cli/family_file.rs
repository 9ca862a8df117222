//! `--family-file FILE` (README "Declare a family at run time"): a family declared in a file
//! on every command that takes `--family` (gait, sweep, optimize, scan, steps, stability,
//! viability, robustness), named in the output by its declared name in the
//! CLI's style; a bad file gets rustc-style diagnostics and exit code 2, never a panic.

use super::{json, pmb, stderr};
use crate::scratch_dir;
use std::path::PathBuf;

fn example(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(format!("examples/families/{name}.family"))
        .display()
        .to_string()
}

#[test]
fn gait_from_the_octic_file_is_verified_and_named() {
    let octic = example("octic");
    let out = pmb(&[
        "gait",
        "--family-file",
        &octic,
        "--param",
        "k=-40",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["family"], "octic");
    assert_eq!(v["params"]["k"], -40.0);
    assert!(v["verification_error_m"].as_f64().unwrap() < 1e-6, "{v}");
    assert!(v["start_force_n"].as_f64().unwrap().abs() < 1e-6, "{v}");
    // The readable table too.
    let out = pmb(&["gait", "--family-file", &octic]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("octic"));
}

#[test]
fn a_paper_file_prints_its_compiled_twins_gait() {
    // A declaration named like a built-in runs under `NAME-declared`, with a warning, and
    // gives the built-in's numbers (the same path).
    for name in ["circle", "free-sextic"] {
        let file = pmb(&["gait", "--family-file", &example(name), "--json"]);
        let compiled = pmb(&["gait", "--family", name, "--json"]);
        assert!(file.status.success(), "{}", stderr(&file));
        assert!(
            stderr(&file).contains(&format!(
                "is named `{name}`, like the built-in family; it runs as `{name}-declared`"
            )),
            "{}",
            stderr(&file)
        );
        let (mut f, mut c) = (json(&file), json(&compiled));
        assert_eq!(f["family"], format!("{name}-declared"));
        assert_eq!(c["family"], name);
        f.as_object_mut().unwrap().remove("family");
        c.as_object_mut().unwrap().remove("family");
        assert_eq!(f, c, "{name}");
    }
}

#[test]
fn sweep_optimize_and_scan_take_a_family_file() {
    let octic = example("octic");
    let dir = scratch_dir("cli", "family-file-sweep");
    let d = dir.display().to_string();
    let out = pmb(&[
        "sweep",
        "--family-file",
        &octic,
        "--theta0-deg",
        "16:18:1",
        "--beta0-deg",
        "9:10:1",
        "--rtol",
        "1e-8",
        "--out",
        &d,
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6, "{csv}");
    let _ = std::fs::remove_dir_all(&dir);

    let out = pmb(&[
        "optimize",
        "--family-file",
        &octic,
        "--param",
        "k=-60:20",
        "--minimize",
        "max-force",
        "--rtol",
        "1e-8",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["family"], "octic", "{v}");

    let out = pmb(&[
        "scan",
        "--family-file",
        &octic,
        "--param",
        "k",
        "--range",
        "-40:0:20",
        "--rtol",
        "1e-8",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["family"], "octic", "{v}");
}

#[test]
fn family_and_family_file_are_exclusive_and_one_is_required() {
    let out = pmb(&[
        "gait",
        "--family",
        "quartic",
        "--family-file",
        &example("octic"),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let e = stderr(&out);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains("cannot be used with"), "{e}");
    let out = pmb(&["gait"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--family"), "{}", stderr(&out));
}

/// Writes `bytes` to a scratch file and runs `gait --family-file` on it.
fn gait_on(name: &str, bytes: &[u8], json: bool) -> std::process::Output {
    let dir = scratch_dir("cli", &format!("family-file-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.family"));
    std::fs::write(&path, bytes).unwrap();
    let p = path.display().to_string();
    let mut args = vec!["gait", "--family-file", p.as_str()];
    if json {
        args.push("--json");
    }
    let out = pmb(&args);
    let _ = std::fs::remove_dir_all(&dir);
    out
}

#[test]
fn a_bad_file_gets_rustc_style_diagnostics_line_by_line() {
    let text = "/// Two mistakes.\npub Bad {\n    path: y = a*x^2 + q,\n    unknowns: a, b,\n    fit: position, velocity,\n}\n";
    let out = gait_on("unknown-symbol", text.as_bytes(), false);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let e = stderr(&out);
    let file = scratch_dir("cli", "family-file-unknown-symbol")
        .join("unknown-symbol.family")
        .display()
        .to_string();
    let want = format!(
        "error: unknown symbol `q` in the path: it may use `x`, the unknowns (a, b) and the parameters (none)
 --> {file}:3:23
  |
3 |     path: y = a*x^2 + q,
  |                       ^

error: unknown `b` does not occur in the path `y = a*x^2 + q`: no condition could determine it
 --> {file}:4:18
  |
4 |     unknowns: a, b,
  |                  ^
"
    );
    assert_eq!(e, want);
    // --json: the usage object, one `FILE:LINE:COL: message` per error.
    let out = gait_on("unknown-symbol", text.as_bytes(), true);
    assert_eq!(out.status.code(), Some(2));
    let v = json(&out);
    assert_eq!(v["error"]["kind"], "usage");
    let m = v["error"]["message"].as_str().unwrap();
    assert!(m.contains(":3:23: unknown symbol `q`"), "{m}");
    assert!(m.contains(":4:18: unknown `b`"), "{m}");
}

#[test]
fn every_bad_file_is_exit_2_with_a_diagnostic_never_a_panic() {
    let deep = format!(
        "pub Deep {{ path: y = a*{}x{} + b, unknowns: a, b, fit: position, velocity }}",
        "(".repeat(100_000),
        ")".repeat(100_000)
    );
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "syntax",
            b"pub A { path: y = a*x^^2 + b, unknowns: a, b, fit: position, velocity }".to_vec(),
            "error: ",
        ),
        (
            "unclosed",
            b"pub A { path: y = (a*x^2 + b, unknowns: a, b }".to_vec(),
            "mismatched closing delimiter: `}`",
        ),
        (
            "unopened",
            b"pub A { path: y = a*x^2 + b) }".to_vec(),
            "mismatched closing delimiter: `)`",
        ),
        (
            "open-at-end",
            b"pub A { path: y = a*x^2 + b".to_vec(),
            "unclosed delimiter: `{`",
        ),
        (
            "bad-literal",
            b"pub A { path: y = a*x^2 + 'b, unknowns: a }".to_vec(),
            "error: ",
        ),
        (
            "unknown-section",
            b"pub A { path: y = a*x^2 + b, unknown: a, b, fit: position, velocity }".to_vec(),
            "error: ",
        ),
        (
            "not-utf8",
            b"pub A { path: y = a*x^2 + b, \xff\xfe unknowns: a, b }".to_vec(),
            "not valid UTF-8",
        ),
        ("empty", b"".to_vec(), "is empty"),
        ("blank", b"  \n\n  ".to_vec(), "is empty"),
        ("only-a-name", b"pub A".to_vec(), "error: "),
        (
            "two-declarations",
            b"pub A { path: y = a*x^2 + b, unknowns: a, b, fit: position, velocity } pub B {}"
                .to_vec(),
            "error: ",
        ),
        ("huge-nesting", deep.into_bytes(), "nested too deeply"),
        ("too-large", vec![b' '; 2 << 20], "larger than"),
    ];
    for (name, bytes, want) in cases {
        let out = gait_on(name, &bytes, false);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{name}: {e}");
        assert!(e.starts_with("error: "), "{name}: {e}");
        assert!(e.contains(want), "{name}: {e}");
        assert!(!e.contains("panicked"), "{name}: {e}");
        // A located error names the file, line and column.
        if !matches!(name, "empty" | "blank" | "too-large") {
            assert!(e.contains(".family:1:"), "{name}: {e}");
        }
    }
    // A missing file and a directory.
    for (path, want) in [
        ("/nonexistent/x.family", "No such file"),
        ("/", "it is a directory"),
    ] {
        let out = pmb(&["gait", "--family-file", path]);
        assert_eq!(out.status.code(), Some(2));
        let e = stderr(&out);
        assert!(
            e.starts_with("error: cannot read the family file") && e.contains(want),
            "{e}"
        );
    }
}

/// The README's rendered diagnostic is what `pmb` prints for `examples/families/broken.family`.
#[test]
fn readme_diagnostic_is_what_pmb_prints() {
    let readme =
        std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("README.md"))
            .unwrap();
    let at = readme
        .find("A bad file gets every error at once")
        .expect("the README section");
    let block = &readme[at..];
    let start = block.find("```\n").unwrap() + 4;
    let end = start + block[start..].find("```\n").unwrap();
    let (command, shown) = block[start..end].split_once('\n').unwrap();
    let args: Vec<&str> = command.strip_prefix("$ pmb ").unwrap().split(' ').collect();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_pmb"))
        .args(&args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(stderr(&out), shown);
}

/// A run-time family's sweep split into shards merges to the unsharded sweep when `merge`
/// is given the declaration too; without it the parts name a family `merge` cannot know.
#[test]
fn sharded_sweeps_of_a_family_file_merge_with_its_declaration() {
    let dir = scratch_dir("cli", "family-file-shards");
    let file = example("octic");
    let sweep = |extra: &[&str]| {
        let mut args = vec![
            "sweep",
            "--family-file",
            &file,
            "--param",
            "k=-20",
            "--theta0-deg",
            "12:24:4",
            "--beta0-deg",
            "4:12:4",
            "--no-figures",
        ];
        args.extend_from_slice(extra);
        pmb(&args)
    };
    let whole = dir.join("whole");
    let out = sweep(&["--out", whole.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let parts: Vec<String> = (0..2)
        .map(|k| {
            let p = dir.join(format!("part{k}"));
            let out = sweep(&["--shard", &format!("{k}/2"), "--out", p.to_str().unwrap()]);
            assert!(out.status.success(), "{}", stderr(&out));
            p.to_str().unwrap().to_string()
        })
        .collect();
    let merged = dir.join("merged");
    let mut args = vec![
        "merge",
        "--no-figures",
        "--family-file",
        &file,
        "--out",
        merged.to_str().unwrap(),
    ];
    args.extend(parts.iter().map(String::as_str));
    let out = pmb(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        std::fs::read(whole.join("sweep.csv")).unwrap(),
        std::fs::read(merged.join("sweep.csv")).unwrap()
    );
    let out = pmb(&[
        "merge",
        "--out",
        dir.join("refused").to_str().unwrap(),
        &parts[0],
        &parts[1],
    ]);
    assert_eq!(out.status.code(), Some(2));
    // Without its file the merge names the family's fingerprint and the flag it needs.
    assert!(
        stderr(&out).contains("family `octic` was swept from a declaration (fingerprint fnv1a64:")
            && stderr(&out).contains("give the same file to merge with --family-file FILE"),
        "{}",
        stderr(&out)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The take-off quintic's file (`end: x = <expr>`) runs as a declared family with its three
/// parameters given (not as the built-in handle that solves theta1: named like it, it runs as
/// `takeoff-quintic-declared`):
/// at the built-in's solved theta1 it gives the built-in's gait.
#[test]
fn the_takeoff_quintic_file_takes_theta1_as_a_parameter() {
    let builtin = pmb(&[
        "gait",
        "--family",
        "takeoff-quintic",
        "--takeoff-vx",
        "3.05",
        "--takeoff-vy",
        "0.55",
        "--json",
    ]);
    assert!(builtin.status.success(), "{}", stderr(&builtin));
    let b = json(&builtin);
    // JSON numbers round-trip exactly, and so does `{:?}`.
    let theta1 = b["params"]["theta1"].as_f64().unwrap();
    let file = pmb(&[
        "gait",
        "--family-file",
        &example("takeoff-quintic"),
        "--param",
        &format!("theta1={theta1:?}"),
        "--param",
        "vx1=3.05",
        "--param",
        "vy1=0.55",
        "--json",
    ]);
    assert!(file.status.success(), "{}", stderr(&file));
    let v = json(&file);
    assert_eq!(v["family"], "takeoff-quintic-declared");
    let close = |a: &serde_json::Value, b: &serde_json::Value| {
        let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
        (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1e-300)
    };
    for k in ["c0", "c1", "c2", "c3", "c4", "c5"] {
        assert!(
            close(&v["coefficients"][k], &b["coefficients"][k]),
            "{k}: {v} vs {b}"
        );
    }
    for k in [
        "max_force_n",
        "stance_time_s",
        "work_j",
        "cot",
        "step_length_m",
    ] {
        assert!(close(&v[k], &b[k]), "{k}: {v} vs {b}");
    }
    let out = pmb(&[
        "gait",
        "--family-file",
        &example("takeoff-quintic"),
        "--takeoff-vx",
        "3.05",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("--takeoff-vx: only for --family takeoff-quintic"),
        "{}",
        stderr(&out)
    );
}

/// Issue 25: powers that combine past 1024 panicked (exit 101) in `sym`, `-(-2)^63` as an
/// exponent overflowed, a 200 000-digit literal took 50 s, and `1e308*1e308*x^4` was "not
/// even in x". Each is now exit 2 with its diagnostic at the tokens that cause it (the
/// column is where those tokens start in the text).
#[test]
fn hostile_declarations_are_exit_2_at_their_tokens_never_a_panic() {
    let huge = "(((x^1024)^1024)^1024)^1024";
    let q = |path: &str| {
        format!("pub H {{ path: y = a*x^2 + b + {path}, unknowns: a, b, fit: position, velocity }}")
    };
    let c = |fit: &str, guess: &str, require: &str, end: &str| {
        format!(
            "pub C {{ path: y = c - sqrt(R^2 - x^2), unknowns: c, R, fit: {fit}, guess: c = {guess}, R = 1, require: R > {require}, end: x = {end} }}"
        )
    };
    let x0huge = huge.replace("x^", "x0^");
    let digits = "7".repeat(200_000);
    let cases: Vec<(&str, String, &str, String)> = vec![
        (
            "path",
            q(huge),
            "exponent too large: this raises `x` to the power 1048576, which exceeds the limit of 1024",
            "(x^1024)^1024".into(),
        ),
        (
            "product",
            q("x^1000*x^1000*x^1000"),
            "raises `x` to the power 2000",
            "x^1000*x^1000".into(),
        ),
        (
            "fit",
            c(
                &format!("y(x0) = y0 + {x0huge}, velocity"),
                "y0",
                "0",
                "0.3",
            ),
            "raises `x0` to the power 1048576",
            "(x0^1024)^1024".into(),
        ),
        (
            "guess",
            c("position, velocity", &x0huge, "0", "0.3"),
            "exponent too large",
            "(x0^1024)^1024".into(),
        ),
        (
            "require",
            c("position, velocity", "y0", &x0huge, "0.3"),
            "exponent too large",
            "(x0^1024)^1024".into(),
        ),
        (
            "end",
            c("position, velocity", "y0", "0", &x0huge),
            "exponent too large",
            "(x0^1024)^1024".into(),
        ),
        (
            "negated-exponent",
            q("x^-(-2)^63"),
            "exponent out of range",
            "-(-2)^63".into(),
        ),
        (
            "long-literal",
            q(&format!("{digits}*x^4")),
            "number literal too long: 200000 characters, more than the limit of 1000",
            "777".into(),
        ),
        (
            "overflowing-constant",
            q("1e308*1e308*x^4"),
            "is a constant that is not a finite number (inf)",
            "1e308*1e308".into(),
        ),
    ];
    for (name, text, want, at) in cases {
        let out = gait_on(&format!("hostile-{name}"), text.as_bytes(), false);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{name}: {e}");
        assert!(e.starts_with("error: "), "{name}: {e}");
        assert!(e.contains(want), "{name}: {e}");
        assert!(
            !e.contains("panicked") && !e.contains("even in x"),
            "{name}: {e}"
        );
        let col = text.find(&at).expect("the tokens are in the text") + 1;
        assert!(
            e.contains(&format!(".family:1:{col}\n")),
            "{name}: col {col}: {e}"
        );
        // One error per declaration: what contains the refused part adds none of its own.
        assert_eq!(e.matches("error: ").count(), 1, "{name}: {e}");
    }
}

/// Issue 25: `end: x = x0` was planned and then reported as a leg over-length. An end that
/// is the touch-down (or behind it) whatever the touch-down is refused in the declaration;
/// one that depends on a parameter is checked by the fit: exit 1, kind
/// `end-behind-touch-down`, at the default touch-down x0 = -r0 sin(theta0) (about -0.29 m).
#[test]
fn an_end_at_or_behind_the_touch_down_is_said_to_be_so() {
    let decl = |end: &str| {
        format!(
            "pub E {{ path: y = a*x^4 + b*x^2 + c, unknowns: a, b, c, params: k = 0.0, fit: position, velocity, acceleration, end: x = {end} }}"
        )
    };
    for (name, end, want) in [
        ("at", "x0", "the stance would end where it starts"),
        ("behind", "x0 - 0.1", "is 0.1 m behind x0"),
    ] {
        let text = decl(end);
        let out = gait_on(&format!("end-{name}"), text.as_bytes(), false);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{name}: {e}");
        assert!(e.contains(want) && !e.contains("longer"), "{name}: {e}");
        let col = text.rfind(end).unwrap() + 1;
        assert!(e.contains(&format!(".family:1:{col}\n")), "{name}: {e}");
    }
    // Behind the touch-down only at some parameters / touch-downs: the fit says so.
    let dir = scratch_dir("cli", "family-file-end-runtime");
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        ("x0 + k", "k=0", "which is the touch-down"),
        ("x0 + k", "k=-0.05", "behind the touch-down"),
        ("-0.5 + k", "k=0", "behind the touch-down"),
    ];
    for (k, (end, param, want)) in cases.into_iter().enumerate() {
        let path = dir.join(format!("e{k}.family"));
        std::fs::write(&path, decl(end)).unwrap();
        let p = path.display().to_string();
        let out = pmb(&["gait", "--family-file", &p, "--param", param, "--json"]);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{end} {param}: {}",
            stderr(&out)
        );
        let v = json(&out);
        assert_eq!(v["error"]["kind"], "end-behind-touch-down", "{v}");
        let m = v["error"]["message"].as_str().unwrap();
        assert!(m.contains(want), "{m}");
        assert!(m.contains(" m") && m.contains("x0 = -0.29"), "{m}");
    }
    // Ahead of it: a gait.
    let path = dir.join("ahead.family");
    std::fs::write(&path, decl("-x0 + k")).unwrap();
    let out = pmb(&[
        "gait",
        "--family-file",
        &path.display().to_string(),
        "--json",
    ]);
    let _ = std::fs::remove_dir_all(&dir);
    assert!(out.status.success(), "{}", stderr(&out));
}

/// 100 000 unknowns on one line (an error each: none is in the path) took longer than any
/// timeout to place in the text, each error a pass over its 800 kB line: the first 50 are
/// shown and the rest counted.
#[test]
fn a_declaration_with_thousands_of_errors_shows_the_first_fifty() {
    let names: Vec<String> = (0..100_000).map(|i| format!("u{i}")).collect();
    let text = format!(
        "pub H {{ path: y = a*x^2 + b, unknowns: a, b, {}, fit: position, velocity }}",
        names.join(", ")
    );
    let out = gait_on("many-errors", text.as_bytes(), true);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let v = json(&out);
    let m = v["error"]["message"].as_str().unwrap();
    assert_eq!(m.matches("does not occur in the path").count(), 50, "{m}");
    assert!(
        m.contains("unknown `u49` does not occur") && !m.contains("`u50`"),
        "{m}"
    );
    // At least the 100 000 unknowns missing from the path, less the 50 shown, are counted.
    let more: usize = m
        .rsplit("; ")
        .next()
        .and_then(|last| last.split(' ').nth(1))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no count in the last error: {m}"));
    assert!(more >= 100_000 - 50, "{m}");
    assert!(
        m.ends_with("more error(s) not shown: a declaration's first 50 errors are"),
        "{m}"
    );
}

/// `value` with the declared twin's name as the built-in's and without wall times, which no
/// two runs share.
fn as_builtin(value: &serde_json::Value, name: &str) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(o) => {
                o.retain(|k, _| !k.starts_with("wall_time"));
                o.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let text = value.to_string().replace(&format!("{name}-declared"), name);
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    strip(&mut v);
    v
}

#[test]
fn the_policy_commands_take_a_family_file_and_give_the_built_ins_numbers() {
    // steps, stability, viability and robustness, whose policy implies a family where none
    // is given, take `--family-file` as the others do: the paper's declaration of free-sextic
    // runs as `free-sextic-declared` with the compiled family's numbers.
    let file = example("free-sextic");
    let runs: [&[&str]; 5] = [
        &["steps", "--steps", "3", "--json"],
        &["steps", "--3d", "--vz", "0.1", "--steps", "3", "--json"],
        &["stability", "--json"],
        &[
            "viability",
            "--height",
            "0.95:1.05:0.05",
            "--speed",
            "2.5:3.5:1",
            "--action",
            "theta0-deg=12:24:6",
            "--json",
        ],
        &[
            "robustness",
            "--policy",
            "symmetric",
            "--steps",
            "4",
            "--json",
        ],
    ];
    for args in runs {
        let run = |family: &[&str]| {
            let mut all = args.to_vec();
            all.extend_from_slice(family);
            let out = pmb(&all);
            assert!(out.status.success(), "{all:?}: {}", stderr(&out));
            (json(&out), stderr(&out))
        };
        let (declared, warning) = run(&["--family-file", &file]);
        let (compiled, _) = run(&["--family", "free-sextic"]);
        assert!(
            warning.contains("runs as `free-sextic-declared`"),
            "{args:?}: {warning}"
        );
        assert!(
            declared.to_string().contains("free-sextic-declared"),
            "{args:?}: {declared}"
        );
        assert_eq!(
            as_builtin(&declared, "free-sextic"),
            as_builtin(&compiled, "free-sextic"),
            "{args:?}"
        );
    }
    // Not both, as everywhere.
    let out = pmb(&["steps", "--family", "free-sextic", "--family-file", &file]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("cannot be used with"),
        "{}",
        stderr(&out)
    );
}
