//! Many steps and stability (docs/model.md "Running many steps") against references computed
//! another way: flights and touch-downs against energy-balance ballistics, the symmetric
//! re-plan's repetition and unit multipliers, SLIP's multipliers against a Jacobian at a
//! tighter tolerance and another step, and its verdict against iterating the apex map.

use crate::cli::{json as stdout_json, pmb, stderr};
use pmb::catalog::Catalog;
use pmb::gait::GaitOptions;
use pmb::stance::Workspace;
use pmb::steps::{Apex, Disturbance, Policy, StepsPlan, apex_map, eigenvalues_2x2};
use pmb::studies::family::FamilyRef;
use pmb::studies::steps::{run, stability};
use pmb::{Model, TouchDown};

fn family(name: &str) -> FamilyRef {
    Catalog::builtin().get(name).unwrap()
}

fn paper(rtol: f64) -> (TouchDown, Model, GaitOptions) {
    let model = Model::PAPER;
    let opts = GaitOptions::new(rtol);
    let theta0 = pmb::slip::periodic_attack_angle(3.0, -0.5, &model, &opts.stance).unwrap();
    (
        TouchDown::new(theta0, 3.0, -0.5, &model).unwrap(),
        model,
        opts,
    )
}

#[test]
fn flights_and_touchdowns_after_a_step_down_are_ballistic() {
    let (td, model, opts) = paper(1e-10);
    let g = model.gravity;
    let plan = StepsPlan {
        steps: 3,
        ground: None,
        disturbances: vec![Disturbance {
            step: 2,
            rise_m: -0.05,
            push_mps: 0.0,
        }],
    };
    let r = run(
        &family("tuned-quartic"),
        Policy::Symmetric,
        &td,
        &plan,
        &model,
        &[],
        &opts,
    )
    .unwrap();
    assert!(r.completed(&plan));
    // By energy: the apex of the periodic gait, the fall through it to the lower ground.
    let apex = td.y0 + 0.25 / (2.0 * g);
    let s1 = &r.steps[0];
    let to = s1.stance.unwrap().takeoff;
    let s2 = &r.steps[1];
    let land = td.y0 - 0.05; // touch-down COM height above the first step's ground
    let vy_td = -(2.0 * g * (apex - land)).sqrt();
    let t_up = to.vy / g;
    let t_down = (2.0 * (apex - land) / g).sqrt();
    assert!((s2.apex_before.height_m - apex).abs() < 1e-9, "{s2:?}");
    assert!((s2.flight_before.unwrap().time_s - (t_up + t_down)).abs() < 1e-9);
    let td2 = s2.touchdown.unwrap();
    assert!((td2.vy0 - vy_td).abs() < 1e-9 && (td2.vx0 - 3.0).abs() < 1e-9);
    assert!((s2.ground_m + 0.05).abs() < 1e-15 && (td2.y0 - td.y0).abs() < 1e-15);
    // Its step length, foot to foot: take-off x, flight, the next foot ahead of the COM.
    let l1 = to.x + to.vx * (2.0 * to.vy / g) + model.leg_length * td.theta0.sin();
    assert!(
        (s1.step_length_m.unwrap()
            - (to.x
                + to.vx * s2.flight_before.unwrap().time_s
                + model.leg_length * td.theta0.sin()))
        .abs()
            < 1e-12
    );
    assert!(s1.step_length_m.unwrap() > l1);
    // The symmetric re-plan keeps the speed it lands with: the apex above the new ground is
    // 5 cm higher, the same height in the world.
    let after = r.steps[2].apex_before;
    assert!((after.height_m - (apex + 0.05)).abs() < 1e-9, "{after:?}");
    assert!((r.steps[2].touchdown.unwrap().vy0 - vy_td).abs() < 1e-9);
}

#[test]
fn symmetric_run_on_level_ground_repeats_its_step() {
    let (td, model, opts) = paper(1e-10);
    let plan = StepsPlan {
        steps: 8,
        ground: None,
        disturbances: vec![],
    };
    for name in ["tuned-quartic", "quartic", "circle"] {
        let r = run(
            &family(name),
            Policy::Symmetric,
            &td,
            &plan,
            &model,
            &[],
            &opts,
        )
        .unwrap();
        assert!(r.completed(&plan), "{name}");
        let first = r.steps[0].clone();
        let s0 = first.stance.unwrap();
        for s in &r.steps {
            let st = s.stance.unwrap();
            let t = s.touchdown.unwrap();
            for (a, b) in [
                (t.vx0, td.vx0),
                (t.vy0, td.vy0),
                (st.takeoff.x, s0.takeoff.x),
                (st.takeoff.vx, s0.takeoff.vx),
                (st.takeoff.vy, s0.takeoff.vy),
                (s.apex_before.height_m, r.start_apex.height_m),
                (st.max_force_n / 1e3, s0.max_force_n / 1e3),
                (s.cot.unwrap(), first.cot.unwrap()),
            ] {
                assert!((a - b).abs() < 1e-9, "{name} step {}: {a} vs {b}", s.step);
            }
        }
    }
}

#[test]
fn symmetric_multipliers_are_one() {
    let (td, model, opts) = paper(1e-10);
    for name in ["tuned-quartic", "sextic"] {
        let s = stability(&family(name), Policy::Symmetric, &td, &model, &[], &opts).unwrap();
        for z in s.multipliers {
            assert!(
                (z[0] - 1.0).abs() < 1e-6 && z[1].abs() < 1e-6,
                "{name}: {s:?}"
            );
        }
        assert_eq!(s.neutral, [0, 1]);
        assert!(s.stable);
    }
}

/// The apex map's Jacobian by central differences at one step, written out here.
fn jacobian(
    apex: Apex,
    theta0: f64,
    model: &Model,
    opts: &GaitOptions,
    step: [f64; 2],
) -> [[f64; 2]; 2] {
    let slip = family("slip");
    let mut ws = Workspace::new();
    let mut map = |a: Apex| {
        apex_map(a, theta0, model, &mut |t: &TouchDown| {
            slip.gait(t, model, &[], opts, &mut ws)
        })
        .unwrap()
    };
    let mut j = [[0.0; 2]; 2];
    for col in 0..2 {
        let at = |s: f64| {
            let mut a = apex;
            if col == 0 {
                a.height_m += s;
            } else {
                a.vx_mps += s;
            }
            a
        };
        let (p, m) = (map(at(step[col])), map(at(-step[col])));
        j[0][col] = (p.height_m - m.height_m) / (2.0 * step[col]);
        j[1][col] = (p.vx_mps - m.vx_mps) / (2.0 * step[col]);
    }
    j
}

#[test]
fn slip_multipliers_agree_with_a_tighter_jacobian() {
    let (td, model, opts) = paper(1e-10);
    let s = stability(&family("slip"), Policy::Slip, &td, &model, &[], &opts).unwrap();
    // Tighter: rtol 1e-12, steps 2e-5 m and 6e-5 m/s (truncation ~ 400 times smaller).
    let tight = GaitOptions {
        verify: false,
        ..GaitOptions::new(1e-12)
    };
    let j = jacobian(s.apex, td.theta0, &model, &tight, [2e-5, 6e-5]);
    let reference = eigenvalues_2x2(j);
    for (z, r) in s.multipliers.iter().zip(&reference) {
        let d = (z[0] - r[0]).hypot(z[1] - r[1]);
        assert!(
            d <= s.multiplier_error,
            "{z:?} vs {r:?}: {d} > {}",
            s.multiplier_error
        );
    }
    for (row, ref_row) in s.jacobian.iter().zip(&j) {
        for (a, b) in row.iter().zip(ref_row) {
            assert!((a - b).abs() <= s.jacobian_error, "{a} vs {b}");
        }
    }
    // Energy conservation holds one multiplier at 1: the neutral one is found.
    assert_eq!(s.neutral.len(), 1);
    let n = s.multipliers[s.neutral[0]];
    assert!((n[0] - 1.0).abs() < 1e-6 && n[1] == 0.0, "{s:?}");
}

#[test]
fn slip_verdict_matches_iterating_the_apex_map() {
    let (td, model, opts) = paper(1e-10);
    let s = stability(&family("slip"), Policy::Slip, &td, &model, &[], &opts).unwrap();
    let slip = family("slip");
    let mut ws = Workspace::new();
    let mut map = |a: Apex| {
        apex_map(a, td.theta0, &model, &mut |t: &TouchDown| {
            slip.gait(t, &model, &[], &opts, &mut ws)
        })
        .unwrap()
    };
    let lambda = s.multipliers[0][0].hypot(s.multipliers[0][1]);
    assert!(!s.stable && lambda > 1.2, "{s:?}");
    // Perturb the apex height by `eps` and take 20 steps, against the linear prediction
    // J^20 dz: 2% at 1e-6 m (linear), 20% at 1e-4 m (it grows to centimetres).
    for (eps, tol) in [(1e-6, 0.02), (1e-4, 0.2)] {
        let mut a = s.apex;
        a.height_m += eps;
        let mut dz = [eps, 0.0];
        for _ in 0..20 {
            a = map(a);
            let j = s.jacobian;
            dz = [
                j[0][0] * dz[0] + j[0][1] * dz[1],
                j[1][0] * dz[0] + j[1][1] * dz[1],
            ];
        }
        let got = [a.height_m - s.apex.height_m, a.vx_mps - s.apex.vx_mps];
        let grow = got[0].hypot(got[1]) / eps;
        let predicted = dz[0].hypot(dz[1]) / eps;
        assert!(
            (grow / predicted - 1.0).abs() < tol,
            "{eps} m: grew {grow}, predicted {predicted}"
        );
        // The unstable multiplier dominates: growth of the order of |lambda|^20.
        let l20 = lambda.powi(20);
        assert!(grow > 0.1 * l20 && grow < 10.0 * l20, "{grow} vs {l20}");
    }
}

#[test]
fn steps_and_stability_commands_keep_their_contract() {
    let out = pmb(&[
        "steps",
        "--family",
        "tuned-quartic",
        "--steps",
        "4",
        "--terrain",
        "2:-0.05",
        "--push",
        "3:0.2",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = stdout_json(&out);
    for k in [
        "policy",
        "family",
        "theta0_deg",
        "steps",
        "completed",
        "failure",
        "start",
        "rtol",
    ] {
        assert!(v.get(k).is_some(), "missing {k}: {v}");
    }
    assert_eq!(v["policy"], "symmetric");
    assert_eq!(v["completed"], true);
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 4);
    for k in [
        "apex_before",
        "touchdown",
        "takeoff",
        "max_force_n",
        "cot",
        "feasible",
        "failure",
    ] {
        assert!(steps[0].get(k).is_some(), "missing {k}: {}", steps[0]);
    }
    assert_eq!(steps[2]["push_mps"], 0.2);
    assert!((steps[2]["touchdown"]["vx0_mps"].as_f64().unwrap() - 3.2).abs() < 1e-9);
    // A step up the apex cannot clear: the run stops there, as a result (exit 0).
    let out = pmb(&[
        "steps",
        "--family",
        "quartic",
        "--steps",
        "5",
        "--terrain",
        "3:0.2",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = stdout_json(&out);
    assert_eq!(v["completed"], false);
    assert_eq!(v["failure"]["kind"], "no-touch-down");
    assert_eq!(v["failure"]["step"], 2);
    // Bad flags are usage errors (exit 2, one line).
    for bad in [
        vec![
            "steps",
            "--family",
            "quartic",
            "--steps",
            "3",
            "--terrain",
            "x:1",
            "--json",
        ],
        vec![
            "steps", "--family", "quartic", "--steps", "3", "--push", "4:0.1", "--json",
        ],
        vec!["steps", "--family", "quartic", "--steps", "0", "--json"],
        vec![
            "steps", "--policy", "slip", "--family", "quartic", "--steps", "3", "--json",
        ],
        vec![
            "stability",
            "--family",
            "slip",
            "--policy",
            "symmetric",
            "--json",
        ],
    ] {
        let out = pmb(&bad);
        assert_eq!(out.status.code(), Some(2), "{bad:?}: {}", stderr(&out));
        assert_eq!(stderr(&out).lines().count(), 1, "{bad:?}: {}", stderr(&out));
        assert_eq!(stdout_json(&out)["error"]["kind"], "usage", "{bad:?}");
    }
    let out = pmb(&["stability", "--policy", "slip", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = stdout_json(&out);
    let m = v["multipliers"].as_array().unwrap();
    assert_eq!(m.len(), 2);
    let modulus = |z: &serde_json::Value| z[0].as_f64().unwrap().hypot(z[1].as_f64().unwrap());
    assert!(modulus(&m[0]) >= modulus(&m[1]));
    assert_eq!(v["stable"], false);
    assert_eq!(v["neutral"], serde_json::json!([1]));
    assert!(v["multiplier_error"].as_f64().unwrap() < 1e-4);
}

#[test]
fn steps_out_writes_a_csv_and_a_figure_that_renders() {
    let dir = crate::scratch_dir("studies", "steps-out");
    let out = pmb(&[
        "steps",
        "--compare",
        "--family",
        "tuned-quartic",
        "--steps",
        "6",
        "--terrain",
        "2:-0.05",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("policy slip") && text.contains("policy deadbeat"),
        "{text}"
    );
    let csv = std::fs::read_to_string(dir.join("steps.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], pmb::studies::steps::CSV_HEADER);
    let cols = lines[0].split(',').count();
    assert!(lines[1..].iter().all(|l| l.split(',').count() == cols));
    assert!(
        lines.iter().any(|l| l.starts_with("slip,"))
            && lines.iter().any(|l| l.starts_with("symmetric,"))
            && lines.iter().any(|l| l.starts_with("deadbeat,"))
    );
    let pixmap = crate::cli::figures::check_svg(&dir.join("apex.svg"));
    assert!(pixmap.width() >= 800 && pixmap.height() >= 1000);
    let drawn = pixmap
        .pixels()
        .iter()
        .filter(|p| p.alpha() > 0 && p.red() < 250)
        .count();
    assert!(drawn > 1000, "{drawn} drawn pixels");
    let svg = std::fs::read_to_string(dir.join("apex.svg")).unwrap();
    assert!(
        svg.contains("passive SLIP")
            && svg.contains("symmetric re-plan")
            && svg.contains("deadbeat")
    );
    // The step axes count: whole-number ticks only (both panels), and the ticks reach the
    // last step.
    let x_ticks: Vec<&str> = svg
        .split("<text")
        .skip(1)
        .filter(|c| {
            let tag = &c[..c.find('>').unwrap()];
            tag.contains("text-anchor=\"middle\"") && tag.contains("font-size=\"13.7")
        })
        .map(|c| c[c.find('>').unwrap() + 1..c.find("</text>").unwrap()].trim())
        .collect();
    assert!(x_ticks.len() >= 8, "{x_ticks:?}");
    assert!(
        x_ticks.iter().all(|t| t.parse::<u32>().is_ok()),
        "{x_ticks:?}"
    );
    assert!(x_ticks.contains(&"6"), "{x_ticks:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
