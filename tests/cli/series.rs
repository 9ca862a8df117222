//! `--series` numbers: the shortest form that reads back to the same `f64` (`{}` or `{:e}`),
//! so a value near zero is `2.44e-13`-style, not `0.000000000000244...`.

use super::{json, pmb, stderr};

#[test]
fn series_numbers_are_compact_and_exact() {
    let dir = std::env::temp_dir().join(format!("pmb-series-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("s.csv");
    let out = pmb(&[
        "gait",
        "--family",
        "tuned-quartic",
        "--series",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let csv = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let mut small = 0;
    for line in csv.lines().skip(1) {
        for field in line.split(',') {
            let v: f64 = field.parse().unwrap_or_else(|e| panic!("`{field}`: {e}"));
            // Shortest round-trip: neither form of the same value is shorter.
            let shortest = [format!("{v}"), format!("{v:e}")]
                .into_iter()
                .map(|s| s.len())
                .min()
                .unwrap();
            assert_eq!(
                field.len(),
                shortest,
                "`{field}` is not in its shortest form"
            );
            let digits = field.trim_start_matches('-');
            assert!(!digits.starts_with("0.0000"), "`{field}`: leading zeros");
            small += usize::from(v != 0.0 && v.abs() < 1e-6);
        }
    }
    assert!(
        small > 0,
        "the touch-down row has forces near 0 (tuned quartic)"
    );
}

#[test]
fn a_series_of_more_than_a_million_rows_is_refused_before_a_row_is_written() {
    // A 10 m leg stands 4.77 s in stance: every 1e-6 s that is 4.8 million rows (818 MB for
    // a 5 s stance before the bound). Refused with its kind, nothing written; every 1e-5 s
    // (477 000 rows) is written.
    let dir = crate::scratch_dir("cli", "series-bound");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("s.csv");
    let f = file.to_str().unwrap();
    let args = |dt: &'static str| {
        vec![
            "gait",
            "--family",
            "tuned-quartic",
            "--leg-length",
            "10",
            "--theta0-deg",
            "17.83",
            "--series",
            f,
            "--series-dt",
            dt,
            "--json",
        ]
    };
    let out = pmb(&args("1e-6"));
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["error"]["kind"], "series-too-long", "{v}");
    assert!(!file.exists());
    let out = pmb(&args("1e-5"));
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let rows = std::fs::read_to_string(&file).unwrap().lines().count();
    let t = json(&out)["stance_time_s"].as_f64().unwrap();
    assert!(
        (rows as f64 - (t / 1e-5 + 2.0)).abs() <= 2.0,
        "{rows} rows for {t} s"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn series_dash_is_standard_output_s_only_content() {
    let out = pmb(&[
        "gait",
        "--family",
        "tuned-quartic",
        "--series",
        "-",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let csv = String::from_utf8(out.stdout.clone()).unwrap();
    let mut lines = csv.lines();
    assert!(lines.next().unwrap().starts_with("t_s,x_m,y_m,"));
    // Every other line is a row of numbers: nothing else reached standard output.
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() > 10 && rows.iter().all(|r| r.len() == 15));
    // The gait's JSON went to standard error, and its stance time is the series' last time.
    let v: serde_json::Value = serde_json::from_str(stderr(&out).trim()).unwrap();
    let t = v["stance_time_s"].as_f64().unwrap();
    assert!((rows[rows.len() - 1][0] - t).abs() < 1e-12 * t);
    assert!(!std::path::Path::new("-").exists(), "no file named `-`");
    // Without --json the table goes to standard error.
    let out = pmb(&["gait", "--family", "quartic", "--series", "-"]);
    assert!(out.status.success());
    assert!(
        stderr(&out).contains("max force")
            && !String::from_utf8_lossy(&out.stdout).contains("max force")
    );
}
