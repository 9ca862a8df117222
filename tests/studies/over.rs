//! The general sweep (`pmb sweep --over NAME=SPEC`, issue 26 item 2): every cell is the gait
//! `pmb gait` plans at that point (its own library call, `pmb::cli::gait::setup`, to the last
//! bit), the two-angle sweep written with `--over` gives the old form's files byte for byte,
//! a 3-axis run has a row per cell and a column per axis, shards merge to the unsharded
//! sweep, and every usage error exits 2 naming what is wrong.

use crate::cli::{pmb, stderr};
use pmb::catalog::FamilyName;
use pmb::cli::embed::{GaitRequest, ModelRequest, TouchDownRequest};
use pmb::gait::Gait;
use pmb::studies::StepMetrics;
use pmb::studies::range::Grid;
use pmb::studies::sweep::{
    Axis, AxisValues, Over, SweepResult, SweepSpec, Variable, Velocity, run_sweep,
};
use serde_json::Value;
use std::path::Path;

fn scratch(name: &str) -> std::path::PathBuf {
    crate::scratch_dir("over", name)
}

fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 scratch path")
}

/// `pmb gait` at one point, through its library call (`pmb::cli::embed::gait`, the
/// command's own argument handling and defaults for every flag not given): the gait, or its
/// failure's kind.
fn gait(
    family: &str,
    touchdown: TouchDownRequest,
    model: ModelRequest,
    params: &[(&str, f64)],
) -> Result<Gait, String> {
    let req = GaitRequest {
        family: family.into(),
        touchdown,
        model,
        params: params.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
        ..Default::default()
    };
    pmb::cli::embed::gait(&req)
        .map(|(g, _)| g)
        .map_err(|e| match e {
            pmb::cli::CliError::Failure(f) => f.kind,
            _ => "not a failure".into(),
        })
}

/// The sweep's view of a gait: its metrics, without the verification a sweep skips.
fn metrics(g: &Gait) -> StepMetrics {
    StepMetrics {
        verification_error_m: None,
        // `pmb gait` reports the default leg's knee; a sweep without a leg flag has none.
        max_knee_torque_nm: None,
        ..StepMetrics::of_gait(g)
    }
}

#[test]
fn a_speed_sweep_row_is_pmb_gait_at_that_speed_to_the_last_bit() {
    // No attack angle given: each cell's is the SLIP periodic angle of its velocity, as
    // `pmb gait --speed V` takes it; beta0 is gait's default.
    // `pmb gait`'s defaults: |(3, -0.5)| m/s at atan(0.5 / 3) below the horizontal.
    let (speed_mps, beta0_deg) = (3.0f64.hypot(0.5), 0.5f64.atan2(3.0).to_degrees());
    let spec = SweepSpec {
        over: Some(Over {
            axes: vec![Axis {
                variable: Variable::Speed,
                values: AxisValues::Grid(Grid::new(2.0, 4.0, 0.5).unwrap()),
            }],
            theta0_deg: None,
            velocity: Velocity::Polar {
                speed_mps,
                beta0_deg,
            },
        }),
        ..SweepSpec::paper(FamilyName::TunedQuartic, 1e-10)
    };
    let r = run_sweep(&spec, &|| {}).unwrap();
    assert_eq!(r.axes.len(), 1);
    assert_eq!(r.axes[0].1, [2.0, 2.5, 3.0, 3.5, 4.0]);
    assert_eq!(r.cells.len(), 5);
    let mut feasible = 0;
    for (k, &v) in r.axes[0].1.iter().enumerate() {
        let td = TouchDownRequest {
            speed: Some(v),
            ..Default::default()
        };
        match (
            &r.cells[k],
            gait("tuned-quartic", td, ModelRequest::default(), &[]),
        ) {
            (Ok(cell), Ok(g)) => {
                feasible += 1;
                assert_eq!(*cell, metrics(&g), "speed {v} m/s");
            }
            (Err(f), Err(kind)) => assert_eq!(f.kind, kind, "speed {v} m/s"),
            (c, g) => panic!("speed {v} m/s: sweep {c:?}, gait {:?}", g.map(|_| ())),
        }
    }
    assert!(feasible >= 3, "{feasible} feasible cells");
    // The optimum names its own attack angle: the SLIP periodic one at its speed.
    let o = r.summary().min_cot.unwrap();
    let td = TouchDownRequest {
        speed: Some(r.axes[0].1[o.index]),
        ..Default::default()
    };
    let g = gait("tuned-quartic", td, ModelRequest::default(), &[]).unwrap();
    assert_eq!(o.theta0_deg, g.touchdown.theta0.to_degrees());
    let csv = r.csv();
    assert!(csv.starts_with("speed_mps,feasible,reason,cot,"), "{csv}");
    assert_eq!(csv.lines().count(), 6);
}

/// sweep.csv's rows as maps from column to text.
fn rows(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

#[test]
fn a_parameter_list_sweep_equals_gaits_with_that_parameter() {
    let dir = scratch("param");
    let out = pmb(&[
        "sweep",
        "--family",
        "free-sextic",
        "--over",
        "param:a=-20,-12,0",
        "--theta0-deg",
        "20",
        "--out",
        s(&dir),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let (header, rows) = rows(&dir);
    assert_eq!(header[0], "param_a");
    assert_eq!(header[1], "feasible");
    assert_eq!(rows.len(), 3);
    let (cot, force, work) = (
        column(&header, "cot"),
        column(&header, "max_force_n"),
        column(&header, "work_j"),
    );
    for (row, a) in rows.iter().zip(["-20", "-12", "0"]) {
        let td = TouchDownRequest {
            theta0_deg: Some(20.0),
            ..Default::default()
        };
        let g = gait(
            "free-sextic",
            td,
            ModelRequest::default(),
            &[("a", a.parse().unwrap())],
        )
        .unwrap_or_else(|k| panic!("a = {a}: {k}"));
        let m = metrics(&g);
        assert_eq!(row[0].parse::<f64>().unwrap(), a.parse::<f64>().unwrap());
        assert_eq!(row[1], "true", "a = {a}");
        // sweep.csv's numbers are shortest round-trip: they read back to the same bits.
        assert_eq!(row[cot].parse::<f64>().unwrap(), m.cot, "a = {a}");
        assert_eq!(row[force].parse::<f64>().unwrap(), m.max_force_n, "a = {a}");
        assert_eq!(row[work].parse::<f64>().unwrap(), m.work_j, "a = {a}");
    }
    // One axis: line charts against it.
    let svg = std::fs::read_to_string(dir.join("cot.svg")).unwrap();
    assert!(
        svg.contains("family parameter a"),
        "cot.svg has no axis label"
    );
    let v: Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["axes"][0]["name"], "param:a");
    assert_eq!(
        v["axes"][0]["values"],
        serde_json::json!([-20.0, -12.0, 0.0])
    );
    assert_eq!(v["theta0_source"], "given");
    // The optimum's `at` is the row of least COT.
    let least = rows
        .iter()
        .min_by(|x, y| {
            let c = |r: &Vec<String>| r[cot].parse::<f64>().unwrap();
            c(x).total_cmp(&c(y))
        })
        .unwrap();
    assert_eq!(
        v["min_cot"]["at"]["param_a"].as_f64(),
        Some(least[0].parse::<f64>().unwrap())
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_three_axis_sweep_has_a_row_per_cell_a_column_per_axis_and_no_figures() {
    let dir = scratch("three");
    let out = pmb(&[
        "sweep",
        "--family",
        "free-sextic",
        "--over",
        "speed=2:3:1",
        "--over",
        "param:a=-20,-12",
        "--over",
        "mass=60,70",
        "--theta0-deg",
        "20",
        "--out",
        s(&dir),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let err = stderr(&out);
    assert_eq!(err.matches("no figures drawn").count(), 1, "{err}");
    let (header, rows) = rows(&dir);
    assert_eq!(header[..4], ["speed_mps", "param_a", "mass_kg", "feasible"]);
    assert_eq!(rows.len(), 2 * 2 * 2);
    // Row-major, the first axis outermost and the last fastest.
    let points: Vec<[f64; 3]> = rows
        .iter()
        .map(|r| [0, 1, 2].map(|c| r[c].parse().unwrap()))
        .collect();
    let mut want = Vec::new();
    for v in [2.0, 3.0] {
        for a in [-20.0, -12.0] {
            for m in [60.0, 70.0] {
                want.push([v, a, m]);
            }
        }
    }
    assert_eq!(points, want);
    for f in ["cot.svg", "max_force.svg"] {
        assert!(!dir.join(f).exists(), "{f} drawn for three axes");
    }
    // The last cell is `pmb gait --speed 3 --param a=-12 --mass 70 --theta0-deg 20`.
    let td = TouchDownRequest {
        theta0_deg: Some(20.0),
        speed: Some(3.0),
        ..Default::default()
    };
    let model = ModelRequest {
        mass: Some(70.0),
        ..Default::default()
    };
    let g = gait("free-sextic", td, model, &[("a", -12.0)]).unwrap();
    let last = rows.last().unwrap();
    assert_eq!(
        last[column(&header, "cot")].parse::<f64>().unwrap(),
        metrics(&g).cot
    );
    let v: Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    let names: Vec<&str> = v["axes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["speed", "param:a", "mass"]);
    assert_eq!(v["cells"], 8);
    let _ = std::fs::remove_dir_all(&dir);
}

/// summary.json without its wall time.
fn summary(dir: &Path) -> Value {
    let mut v: Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    v.as_object_mut()
        .unwrap()
        .retain(|k, _| !k.starts_with("wall_time"));
    v
}

fn same_files(a: &Path, b: &Path, what: &str) {
    for f in ["sweep.csv", "cot.svg", "max_force.svg"] {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{what}: {f} differs"
        );
    }
    assert_eq!(summary(a), summary(b), "{what}: summary.json");
}

/// A part file's text without its wall time line.
fn part_text(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.contains("\"wall_time_s\""))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_two_angle_sweep_written_with_over_gives_the_old_forms_files() {
    let dir = scratch("old-form");
    let grid = ["--family", "tuned-quartic"];
    let old_axes = ["--theta0-deg", "5:85:20", "--beta0-deg", "0:60:20"];
    let new_axes = [
        "--over",
        "theta0-deg=5:85:20",
        "--over",
        "beta0-deg=0:60:20",
    ];
    let run = |axes: &[&str], extra: &[&str], out: &Path| {
        let mut args = vec!["sweep"];
        args.extend_from_slice(&grid);
        args.extend_from_slice(axes);
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--out", s(out)]);
        let o = pmb(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        o
    };
    // The old form at its default 3 m/s; with --over unswept variables take `pmb gait`'s
    // defaults, so the paper's speed is given.
    let old = run(&old_axes, &[], &dir.join("old"));
    let new = run(&new_axes, &["--speed", "3"], &dir.join("new"));
    same_files(&dir.join("old"), &dir.join("new"), "default speed");
    let readable = |o: &std::process::Output| -> Vec<String> {
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .filter(|l| !l.starts_with("  wrote ") && !l.starts_with("  wall time "))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(readable(&old), readable(&new));
    run(
        &old_axes,
        &["--speed", "2.5", "--mass", "70"],
        &dir.join("old2"),
    );
    run(
        &new_axes,
        &["--speed", "2.5", "--mass", "70"],
        &dir.join("new2"),
    );
    same_files(&dir.join("old2"), &dir.join("new2"), "2.5 m/s, 70 kg");
    // The shards' part files too (version 2, as before).
    run(&old_axes, &["--shard", "1/2"], &dir.join("old-part"));
    run(
        &new_axes,
        &["--speed", "3", "--shard", "1/2"],
        &dir.join("new-part"),
    );
    let (a, b) = (
        part_text(&dir.join("old-part/part-1-of-2.json")),
        part_text(&dir.join("new-part/part-1-of-2.json")),
    );
    assert_eq!(a, b);
    assert!(a.contains("\"version\": 2,"), "{a}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `pmb sweep --map A,B` on a sweep of three varying axes draws the figures of the slice
/// through the NI optimum: byte for byte the figures of a separate sweep over A and B with
/// the third axis a single point at the optimum's value (its own cells, computed again), and
/// `--map A` the line charts of one over A alone; shards merged with `--map` draw the same.
#[test]
fn map_draws_the_slice_through_the_ni_optimum_as_a_sweep_of_that_slice_does() {
    let dir = scratch("map");
    let sweep = |axes: &[&str], extra: &[&str], out: &Path| {
        let mut a = vec!["sweep", "--family", "free-sextic", "--theta0-deg", "20"];
        for x in axes {
            a.extend_from_slice(&["--over", x]);
        }
        a.extend_from_slice(extra);
        a.extend_from_slice(&["--out", s(out)]);
        let o = pmb(&a);
        assert_eq!(o.status.code(), Some(0), "{a:?}: {}", stderr(&o));
        String::from_utf8(o.stdout).unwrap()
    };
    let three = ["param:a=-20,-16,-12", "speed=2:3:0.5", "mass=60,70"];
    let full = dir.join("three");
    let text = sweep(&three, &["--map", "param:a,speed"], &full);
    let at = &summary(&full)["min_ni"]["at"];
    let (a, m) = (
        at["param_a"].as_f64().unwrap(),
        at["mass_kg"].as_f64().unwrap(),
    );
    assert!(
        text.contains(&format!(
            "figures over param:a x speed through the NI optimum's mass {m} kg"
        )),
        "{text}"
    );
    let held = format!("mass={m}");
    let slice = dir.join("slice");
    sweep(&[three[0], three[1], &held], &[], &slice);
    for f in ["cot.svg", "max_force.svg"] {
        assert!(
            std::fs::read(full.join(f)).unwrap() == std::fs::read(slice.join(f)).unwrap(),
            "--map param:a,speed: {f} is not the slice's own map"
        );
    }
    // One axis: line charts along speed, the others at the optimum's values.
    let line = dir.join("line");
    sweep(&three, &["--map", "speed"], &line);
    let (pa, pm) = (format!("param:a={a}"), format!("mass={m}"));
    let alone = dir.join("alone");
    sweep(&[three[1], &pa, &pm], &[], &alone);
    for f in ["cot.svg", "max_force.svg"] {
        assert!(
            std::fs::read(line.join(f)).unwrap() == std::fs::read(alone.join(f)).unwrap(),
            "--map speed: {f} differs"
        );
    }
    // Shards, then merge --map: the same figures.
    let parts: Vec<_> = (0..2).map(|k| dir.join(format!("parts/{k}"))).collect();
    for (k, p) in parts.iter().enumerate() {
        sweep(&three, &["--shard", &format!("{k}/2")], p);
    }
    let merged = dir.join("merged");
    let mut args = vec!["merge", "--map", "param:a,speed", "--out", s(&merged)];
    args.extend(parts.iter().map(|p| s(p)));
    let o = pmb(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for f in ["cot.svg", "max_force.svg"] {
        assert!(
            std::fs::read(full.join(f)).unwrap() == std::fs::read(merged.join(f)).unwrap(),
            "merge --map: {f} differs"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A `--map` that names no axis, one twice, three, a one-point axis, or comes with a shard
/// or `--no-figures` is exit 2 before any cell runs, naming what is wrong.
#[test]
fn map_usage_errors_exit_2_naming_what_is_wrong() {
    let dir = scratch("map-errors");
    let cases: [(&[&str], &str); 6] = [
        (
            &["--map", "vx"],
            "vx is not an axis of this sweep (its axes: speed, param:a, mass)",
        ),
        (&["--map", "speed,speed"], "speed is named twice"),
        (
            &["--map", "speed,mass,param:a"],
            "give one or two swept variables",
        ),
        (&["--map", "mass"], "mass has one point"),
        (&["--map", "speed", "--shard", "0/2"], "--shard"),
        (&["--map", "speed", "--no-figures"], "--no-figures"),
    ];
    for (extra, want) in cases {
        let mut a = vec![
            "sweep",
            "--family",
            "free-sextic",
            "--over",
            "speed=2:3:0.5",
            "--over",
            "param:a=-20,-12",
            "--over",
            "mass=60",
            "--out",
            s(&dir),
        ];
        a.extend_from_slice(extra);
        let o = pmb(&a);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{extra:?}: {}", stderr(&o));
        assert!(!dir.join("sweep.csv").exists(), "{extra:?} ran the sweep");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn shards_of_a_general_sweep_merge_to_the_unsharded_one() {
    let dir = scratch("shards");
    let args = [
        "sweep",
        "--family",
        "free-sextic",
        "--over",
        "speed=2:4:0.5",
        "--over",
        "param:a=-20,-12",
        "--theta0-deg",
        "20",
    ];
    let run = |extra: &[&str]| {
        let mut a = args.to_vec();
        a.extend_from_slice(extra);
        let o = pmb(&a);
        assert_eq!(o.status.code(), Some(0), "{a:?}: {}", stderr(&o));
    };
    let full = dir.join("full");
    run(&["--out", s(&full)]);
    let parts: Vec<_> = (0..3).map(|k| dir.join(format!("parts/{k}"))).collect();
    for (k, p) in parts.iter().enumerate() {
        run(&["--shard", &format!("{k}/3"), "--out", s(p)]);
    }
    let part0 = std::fs::read_to_string(parts[0].join("part-0-of-3.json")).unwrap();
    assert!(
        part0.contains("\"version\": 3,") && part0.contains("\"over\""),
        "{part0}"
    );
    let merged = dir.join("merged");
    let mut m = vec!["merge", "--out", s(&merged)];
    m.extend(parts.iter().map(|p| s(p)));
    let o = pmb(&m);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    same_files(&full, &merged, "3 shards");
    // A part of another general sweep is refused, naming the field.
    let other = dir.join("other");
    let mut a = args.to_vec();
    a[6] = "param:a=-20,-10";
    a.extend_from_slice(&["--shard", "2/3", "--out", s(&other)]);
    assert!(pmb(&a).status.success());
    let o = pmb(&[
        "merge",
        "--out",
        s(&dir.join("bad")),
        s(&parts[0]),
        s(&parts[1]),
        s(&other),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("spec.over"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn over_usage_errors_exit_2_naming_what_is_wrong() {
    let dir = scratch("errors");
    let d = s(&dir);
    let cases: &[(&[&str], &str)] = &[
        (&["--over", "sped=2:4:1"], "unknown variable `sped`"),
        (&["--over", "param:q=1,2"], "no parameter `q`"),
        (
            &["--over", "speed=2,3", "--over", "speed=4"],
            "--over speed: given twice",
        ),
        (
            &["--over", "speed=2:4:1", "--over", "vx=2,3"],
            "cannot both be swept",
        ),
        (&["--over", "speed=2:4:1", "--vy", "-0.4"], "not both"),
        (
            &["--over", "speed=2:4:1", "--speed", "3"],
            "also given as --speed",
        ),
        (
            &["--over", "param:a=1", "--param", "a=2"],
            "also given as --param a",
        ),
        (&["--over", "speed=2,x"], "`x` is not a number"),
        (&["--over", "speed=3,2"], "increase strictly"),
        (&["--over", "speed=-1,2"], "positive"),
        (&["--over", "theta0-deg=0:30:10"], "between 0 and 90"),
        (&["--over", "mass=0,60"], "mass"),
        (&["--over", "speed"], "NAME=SPEC"),
        (&["--over", "speed=4:2:1"], "A must not exceed B"),
        (
            &["--over", "speed=2:4:1", "--theta0-deg", "10:20:1"],
            "--theta0-deg",
        ),
        (
            &["--over", "speed=2:4:1", "--theta0-deg", "95"],
            "--theta0-deg",
        ),
        (
            &["--over", "speed=1:1000:1", "--over", "mass=1:1001:1"],
            "1000 x 1001 points on its axes = 1001000 cells, more than 1000000",
        ),
        (&["--theta0-deg", "5:10:1"], "--beta0-deg"),
        (
            &[
                "--theta0-deg",
                "5:10:1",
                "--beta0-deg",
                "1:5:1",
                "--vx",
                "3",
            ],
            "--vx",
        ),
    ];
    for (extra, want) in cases {
        let mut args = vec!["sweep", "--family", "free-sextic", "--out", d];
        args.extend_from_slice(extra);
        let out = pmb(&args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(
            err.starts_with("error:") && err.trim_end().lines().count() == 1,
            "{extra:?}: {err}"
        );
        assert!(err.contains(want), "{extra:?}: `{want}` not in {err}");
    }
    assert!(!dir.exists(), "a refused sweep wrote its folder");
}

/// A synthetic result: `values` on a `theta x beta` grid, every cell feasible with that COT.
fn synthetic(theta: &[f64], beta: &[f64], cot: &[f64]) -> SweepResult {
    let grid = |v: &[f64]| {
        let step = if v.len() > 1 { v[1] - v[0] } else { 1.0 };
        Grid::new(v[0], v[v.len() - 1], step).unwrap()
    };
    let spec = SweepSpec {
        theta0_deg: grid(theta),
        beta0_deg: grid(beta),
        ..SweepSpec::paper(FamilyName::TunedQuartic, 1e-10)
    };
    let m = |c: f64| StepMetrics {
        start_force_n: 0.0,
        mid_force_n: 1000.0,
        max_force_n: 1000.0,
        stance_time_s: 0.2,
        cot: c,
        work_j: 0.0,
        step_length_m: 0.8,
        flight_time_s: 0.1,
        humps: 1,
        profile: pmb::metrics::Profile::SingleHump,
        periodic: true,
        verification_error_m: None,
        max_knee_torque_nm: None,
    };
    SweepResult::new(spec, cot.iter().map(|c| Ok(m(*c))).collect(), 0.0)
}

#[test]
fn a_one_point_axis_is_not_a_grid_edge() {
    // 1 x 3, least COT in the middle of the velocity angles: inside the swept range.
    let r = synthetic(&[10.0], &[1.0, 2.0, 3.0], &[0.3, 0.2, 0.3]);
    let o = r.summary().min_cot.unwrap();
    assert_eq!((o.i, o.j, o.beta0_deg), (0, 1, 2.0));
    assert!(
        !o.on_boundary,
        "a single attack angle made the optimum an edge"
    );
    // At the end of the varying axis it is an edge.
    let r = synthetic(&[10.0], &[1.0, 2.0, 3.0], &[0.3, 0.4, 0.2]);
    assert!(r.summary().min_cot.unwrap().on_boundary);
    // 3 x 3: the centre is inside, a side is an edge (the old rule, kept).
    let r = synthetic(
        &[1.0, 2.0, 3.0],
        &[1.0, 2.0, 3.0],
        &[0.3, 0.3, 0.3, 0.3, 0.2, 0.3, 0.3, 0.3, 0.3],
    );
    assert!(!r.summary().min_cot.unwrap().on_boundary);
    let r = synthetic(
        &[1.0, 2.0, 3.0],
        &[1.0, 2.0, 3.0],
        &[0.3, 0.3, 0.3, 0.2, 0.3, 0.3, 0.3, 0.3, 0.3],
    );
    assert!(r.summary().min_cot.unwrap().on_boundary);
}

#[test]
fn a_three_axis_knee_optimum_reports_its_own_cells_torque() {
    // The least knee torque lies inside the last axis (theta0 20 deg): the summary's torque
    // must be that cell's, the least of sweep.csv's column, not another cell's.
    let dir = scratch("knee");
    let out = pmb(&[
        "sweep",
        "--family",
        "free-sextic",
        "--over",
        "speed=2:3:1",
        "--over",
        "param:a=-20,-12",
        "--over",
        "theta0-deg=16,20,24",
        "--thigh",
        "0.5",
        "--shank",
        "0.5",
        "--json",
        "--out",
        s(&dir),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let (header, rows) = rows(&dir);
    let knee = column(&header, "max_knee_torque_nm");
    let least = rows
        .iter()
        .filter(|r| !r[knee].is_empty())
        .min_by(|x, y| {
            let t = |r: &Vec<String>| r[knee].parse::<f64>().unwrap();
            t(x).total_cmp(&t(y))
        })
        .unwrap();
    let o = &v["min_max_knee_torque"];
    assert_eq!(
        o["max_knee_torque_nm"].as_f64(),
        Some(least[knee].parse::<f64>().unwrap()),
        "{o}"
    );
    for (c, name) in ["speed_mps", "param_a", "theta0_deg"].iter().enumerate() {
        assert_eq!(
            o["at"][name].as_f64(),
            Some(least[c].parse::<f64>().unwrap())
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
