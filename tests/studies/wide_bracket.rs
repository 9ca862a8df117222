//! A bracket mostly without gaits (issue: `optimize --param a=-1e6:1e6` answered a = 0 at
//! 1294.9 N because 40 of its 41 grid points were infeasible): the search is laid again where
//! the gaits exist and finds the paper's min-max optimum (docs/model.md "Other studies the
//! paper makes": a = -12.24, 1092.4 N), as the narrow bracket does.

use crate::cli::{json as stdout_json, pmb, stderr};

#[test]
fn a_wide_bracket_finds_the_optimum_of_the_narrow_one() {
    let run = |bracket: &str| {
        let out = pmb(&[
            "optimize",
            "--family",
            "free-sextic",
            "--param",
            bracket,
            "--minimize",
            "max-force",
            "--json",
        ]);
        assert!(out.status.success(), "{bracket}: {}", stderr(&out));
        stdout_json(&out)
    };
    let narrow = run("a=-20:5");
    let wide = run("a=-1e6:1e6");
    let value = |v: &serde_json::Value| v["max_force_n"].as_f64().unwrap();
    let a = |v: &serde_json::Value| v["value"].as_f64().unwrap();
    assert!((value(&narrow) - 1092.4).abs() < 0.5, "{narrow}");
    assert!(
        (value(&wide) - value(&narrow)).abs() <= 1e-6 * value(&narrow),
        "{wide}"
    );
    assert!((a(&wide) - a(&narrow)).abs() < 1e-3, "{wide}");
    assert!(
        wide["method"].as_str().unwrap().contains("laid again"),
        "{wide}"
    );
}
