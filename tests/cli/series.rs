//! `--series` numbers: the shortest form that reads back to the same `f64` (`{}` or `{:e}`),
//! so a value near zero is `2.44e-13`-style, not `0.000000000000244...`.

use super::{pmb, stderr};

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
