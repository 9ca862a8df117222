//! One meaning per flag name (README "Command line"): `--param NAME=...` names a family
//! parameter in every command, and a flag holding a horizontal velocity says `vx`. The earlier
//! spellings still work and give the same output.

use super::{json, pmb, stderr};

#[test]
fn scan_takes_its_grid_in_param_as_the_other_commands_do() {
    let run = |args: &[&str]| {
        let mut all = vec!["scan", "--family", "free-sextic"];
        all.extend_from_slice(args);
        all.push("--json");
        let out = pmb(&all);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        json(&out)
    };
    let inline = run(&["--param", "a=-30:10:5"]);
    let earlier = run(&["--param", "a", "--range", "-30:10:5"]);
    assert_eq!(inline, earlier);
    assert_eq!(inline["rows"].as_array().map(Vec::len), Some(9));
}

#[test]
fn scan_refuses_a_grid_given_twice_or_not_at_all() {
    for (args, says) in [
        (
            vec!["--param", "a=-30:10:5", "--range", "0:1:1"],
            "give the values once",
        ),
        (vec!["--param", "a"], "--param a=LO:HI:STEP"),
        (vec!["--param", "a=-30:10"], "--param "),
    ] {
        let mut all = vec!["scan", "--family", "free-sextic"];
        all.extend_from_slice(&args);
        let out = pmb(&all);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(stderr(&out).contains(says), "{args:?}: {}", stderr(&out));
    }
}

#[test]
fn velocity_flags_say_vx_and_keep_their_earlier_names() {
    let run = |args: &[&str]| {
        let out = pmb(args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        json(&out)
    };
    let steps = |flag: &str| {
        run(&[
            "steps", "--policy", "deadbeat", "--steps", "3", flag, "3.2", "--json",
        ])
    };
    assert_eq!(steps("--target-vx"), steps("--target-speed"));
    let transition = |from: &str, to: &str| {
        run(&[
            "transition",
            from,
            "3",
            to,
            "3.2",
            "--max-steps",
            "6",
            "--json",
        ])
    };
    assert_eq!(
        transition("--from-vx", "--to-vx"),
        transition("--from-speed", "--to-speed")
    );
    let out = pmb(&["transition", "--from-vx", "-1", "--to-vx", "3"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("--from-vx must be a positive"),
        "{}",
        stderr(&out)
    );
}
