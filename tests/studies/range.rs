//! `A:B:STEP` grids and `LO:HI` brackets: what is accepted, what is refused.

use pmb::studies::range::{parse_bracket, parse_grid};

#[test]
fn grids_keep_both_ends_whatever_the_step() {
    let g = parse_grid("1:34:1").unwrap();
    assert_eq!(g.len(), 34);
    assert_eq!((g.value(0), g.value(33)), (1.0, 34.0));
    assert_eq!(parse_grid("0.5:1:0.25").unwrap().values(), [0.5, 0.75, 1.0]);
    // A last step that falls short of B is followed by B itself (the old rule replaced the
    // last point by B within half a step, and dropped a B further away).
    let g = parse_grid("1:2:0.3").unwrap();
    assert_eq!(g.values(), [1.0, 1.3, 1.6, 1.9, 2.0]);
    let g = parse_grid("1:2.1:0.4").unwrap();
    assert_eq!(g.values(), [1.0, 1.4, 1.8, 2.1]);
    assert_eq!(parse_grid("1:2:0.6").unwrap().values(), [1.0, 1.6, 2.0]);
    assert_eq!(
        parse_grid("-30:10:25").unwrap().values(),
        [-30.0, -5.0, 10.0]
    );
    assert_eq!(parse_grid("-30:10:100").unwrap().values(), [-30.0, 10.0]);
    // A point within 1e-9 STEP of B is B, not a second point beside it.
    assert_eq!(parse_grid("0:1:0.1").unwrap().len(), 11);
    assert_eq!(parse_grid("0:1:0.333").unwrap().len(), 5);
    assert_eq!(
        parse_grid("0:1:0.33333333333333").unwrap().values(),
        [0.0, 0.33333333333333, 0.66666666666666, 1.0]
    );
    // Decimal steps that do not add up exactly still end at B.
    let g = parse_grid("0.1:0.7:0.1").unwrap();
    assert_eq!((g.len(), g.value(6)), (7, 0.7));
    assert_eq!(
        parse_grid("-30:10:10").unwrap().values(),
        [-30.0, -20.0, -10.0, 0.0, 10.0]
    );
    assert_eq!(parse_grid("3:3:1").unwrap().values(), [3.0]);
    assert_eq!(parse_grid(" 1 : 2 : 1 ").unwrap().len(), 2);
    assert_eq!(parse_grid("1e-1:3e-1:1e-1").unwrap().len(), 3);
}

#[test]
fn bad_grids_are_refused_with_a_message() {
    for bad in [
        "34:1:1", // reversed
        "",
        "1",
        "1:2",
        "1:2:3:4",
        "1::1",
        ":2:1",
        "1:2:", // missing parts
        "1:2:0",
        "1:2:-1", // zero or negative step
        "NaN:2:1",
        "1:nan:1",
        "1:2:NaN",
        "inf:2:1",
        "1:2:inf", // not finite
        "a:2:1",
        "1:2:x",     // not numbers
        "0:1:1e-12", // too many points
    ] {
        let e = parse_grid(bad).expect_err(bad);
        assert!(!e.0.is_empty() && !e.0.contains('\n'), "{bad}: {e}");
    }
}

#[test]
fn brackets() {
    let b = parse_bracket("-30:10").unwrap();
    assert_eq!((b.lo, b.hi), (-30.0, 10.0));
    for bad in [
        "10:-30", "1:1", "1", "1:2:3", ":1", "1:", "NaN:1", "0:inf", "x:1",
    ] {
        assert!(parse_bracket(bad).is_err(), "{bad}");
    }
}
