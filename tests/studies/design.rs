//! Constrained design (`pmb::studies::design`, docs/model.md "A robot's leg and its limits")
//! against independent references: the paper's free-sextic optimum found by Brent's method, a
//! dense grid of the same problem (derivative-free), the KKT conditions checked here with
//! differences of our own in the physical variables, the multipliers against re-solves with a
//! relaxed limit, and infeasible limits reported as such.

use pmb::catalog::FamilyName;
use pmb::gait::{Gait, GaitOptions};
use pmb::leg::Leg;
use pmb::stance::Workspace;
use pmb::studies::design::{DesignError, DesignProblem, DesignResult, LIMIT_RTOL, Metric, solve};
use pmb::studies::family::FamilyRef;
use pmb::{Model, TouchDown};

use super::super::cli::{json, pmb, stderr};

fn touchdown() -> (TouchDown, Model) {
    let model = Model::PAPER;
    let opts = GaitOptions::new(1e-10);
    let theta0 = pmb::slip::periodic_attack_angle(3.0, -0.5, &model, &opts.stance).unwrap();
    (TouchDown::new(theta0, 3.0, -0.5, &model).unwrap(), model)
}

fn free_sextic() -> FamilyRef {
    FamilyName::FreeSextic.into()
}

/// The free sextic over `a` and the attack angle, minimising COT under the given limits (the
/// report's problem).
fn cot_problem(limits: &[&str]) -> DesignProblem {
    let (td, model) = touchdown();
    pmb::studies::limits::free_sextic_design(&td, &model, &GaitOptions::new(1e-10), limits).unwrap()
}

/// The gait at `(a, theta0_deg)`, with the default leg, unverified: the reference the tests
/// evaluate the problem with, independently of the solver's own evaluator.
fn gait_at(a: f64, theta0_deg: f64, ws: &mut Workspace) -> Option<Gait> {
    let (td, model) = touchdown();
    let td = TouchDown::new(theta0_deg.to_radians(), td.vx0, td.vy0, &model).ok()?;
    let opts = GaitOptions {
        verify: false,
        leg: Some(Leg::DEFAULT),
        ..GaitOptions::new(1e-10)
    };
    free_sextic().gait(&td, &model, &[a], &opts, ws).ok()
}

/// The largest knee torque of a gait whose leg carries it, N m.
fn knee_torque(g: &Gait) -> f64 {
    g.leg
        .as_ref()
        .unwrap()
        .knee
        .as_ref()
        .unwrap()
        .max_knee_torque_nm
}

fn value(r: &DesignResult, name: &str) -> f64 {
    r.optimum.iter().find(|(n, _)| n == name).unwrap().1
}

#[test]
fn the_paper_free_sextic_optimum_is_recovered() {
    let (td, model) = touchdown();
    let mut ws = Workspace::new();
    let (a_brent, g_brent) = pmb::studies::paper::free_sextic_min_max_force(
        &td,
        &model,
        &GaitOptions::new(1e-10),
        (-20.0, 0.0),
        41,
        1e-10,
        &mut ws,
    )
    .unwrap();
    let mut p = cot_problem(&[]);
    p.objective = Metric::MaxForce;
    p.decisions.truncate(1);
    p.decisions[0].hi = 0.0;
    let r = solve(&p, &|_| {}).unwrap();
    // docs/model.md: a = -12.24 1/m^4; the max force has a kink there (the humps trade
    // places), so the location is known to what the flat-bottomed minimum allows.
    assert!(
        (value(&r, "a") - a_brent).abs() < 1e-4,
        "{:?} vs {a_brent}",
        r.optimum
    );
    assert!((value(&r, "a") + 12.24).abs() < 5e-3);
    assert!(
        r.objective <= g_brent.max_force_n * (1.0 + 1e-9),
        "{} vs {}",
        r.objective,
        g_brent.max_force_n
    );
}

#[test]
fn a_constrained_design_meets_its_limits_the_kkt_conditions_and_beats_a_dense_grid() {
    let limits = ["step-frequency<=3.2", "knee-torque<=250"];
    let r = solve(&cot_problem(&limits), &|_| {}).unwrap();
    assert!(r.converged, "{:?}", r.kkt_residual);
    let (a, th) = (value(&r, "a"), value(&r, "theta0-deg"));
    let mut ws = Workspace::new();
    let g = gait_at(a, th, &mut ws).unwrap();
    // Every limit to 1e-9 relative, read off an independent gait at the optimum.
    let sf = 1.0 / (g.stance_time_s + g.flight_time_s);
    let torque = knee_torque(&g);
    assert!(sf <= 3.2 * (1.0 + LIMIT_RTOL), "{sf}");
    assert!(torque <= 250.0 * (1.0 + LIMIT_RTOL), "{torque}");
    assert!((g.cot - r.objective).abs() < 1e-12 * g.cot);
    // A dense grid of the same problem, derivative-free: no feasible point does better.
    let mut best = f64::INFINITY;
    for i in 0..=60 {
        for j in 0..=60 {
            let (a, th) = (
                -20.0 + 25.0 * i as f64 / 60.0,
                10.0 + 20.0 * j as f64 / 60.0,
            );
            let Some(g) = gait_at(a, th, &mut ws) else {
                continue;
            };
            let Some(k) = g.leg.as_ref().and_then(|l| l.knee.as_ref().ok()) else {
                continue;
            };
            let sf = 1.0 / (g.stance_time_s + g.flight_time_s);
            if sf <= 3.2 && k.max_knee_torque_nm <= 250.0 {
                best = best.min(g.cot);
            }
        }
    }
    assert!(best.is_finite());
    assert!(
        r.objective <= best * (1.0 + 1e-9),
        "{} vs the grid's {best}",
        r.objective
    );
    // KKT in the physical variables with differences of our own: grad f + sum mu grad g = 0
    // on the coordinates inside the box (both limits active here, both multipliers >= 0).
    let metric = |a: f64, th: f64, ws: &mut Workspace| {
        let g = gait_at(a, th, ws).unwrap();
        let k = knee_torque(&g);
        [g.cot, 1.0 / (g.stance_time_s + g.flight_time_s), k]
    };
    let h = [1e-4, 1e-5];
    let mut grads = [[0.0; 2]; 3];
    for (v, hv) in h.iter().enumerate() {
        let (up, down) = if v == 0 {
            (metric(a + hv, th, &mut ws), metric(a - hv, th, &mut ws))
        } else {
            (metric(a, th + hv, &mut ws), metric(a, th - hv, &mut ws))
        };
        for m in 0..3 {
            grads[m][v] = (up[m] - down[m]) / (2.0 * hv);
        }
    }
    let mu: Vec<f64> = r.limits.iter().map(|l| l.multiplier).collect();
    assert!(
        r.limits.iter().all(|l| l.active) && mu.iter().all(|&m| m > 0.0),
        "{:?}",
        r.limits
    );
    let [f, sf, torque] = grads;
    for v in 0..2 {
        let residual = f[v] + mu[0] * sf[v] + mu[1] * torque[v];
        let scale = f[v].abs().max(mu[0] * sf[v].abs());
        assert!(
            residual.abs() < 1e-3 * scale,
            "d/d{v}: {residual} (scale {scale})"
        );
    }
}

#[test]
fn a_multiplier_is_the_optimum_s_sensitivity_to_its_limit() {
    let solve_at = |sf: &str, torque: &str| {
        let limits = [
            format!("step-frequency<={sf}"),
            format!("knee-torque<={torque}"),
        ];
        let limits: Vec<&str> = limits.iter().map(String::as_str).collect();
        solve(&cot_problem(&limits), &|_| {}).unwrap()
    };
    let base = solve_at("3.2", "250");
    // Central differences of the optimal COT in each limit (the multipliers change by half
    // over 1 N m here: the steps are small).
    for (k, (lo, hi, step)) in [
        (solve_at("3.199", "250"), solve_at("3.201", "250"), 0.002),
        (solve_at("3.2", "249.99"), solve_at("3.2", "250.01"), 0.02),
    ]
    .into_iter()
    .enumerate()
    {
        assert!(lo.converged && hi.converged);
        let sensitivity = (lo.objective - hi.objective) / step;
        let mu = base.limits[k].multiplier;
        assert!(
            (sensitivity - mu).abs() < 0.01 * mu,
            "{}: {sensitivity} vs {mu}",
            base.limits[k].text
        );
    }
}

#[test]
fn limits_no_design_meets_are_reported_with_the_least_violated_point() {
    let e = solve(
        &cot_problem(&["step-frequency<=3.2", "knee-torque<=240"]),
        &|_| {},
    )
    .unwrap_err();
    let DesignError::Infeasible {
        point,
        limit,
        value,
        ..
    } = &e
    else {
        panic!("{e}")
    };
    assert_eq!(
        (e.kind(), limit.as_str()),
        ("limits-infeasible", "knee-torque<=240")
    );
    // The point named does miss the limit, by the amount named.
    let mut ws = Workspace::new();
    let g = gait_at(point[0].1, point[1].1, &mut ws).unwrap();
    let k = knee_torque(&g);
    assert!(k > 240.0 && (k - value).abs() < 1e-9 * k, "{k} vs {value}");
}

#[test]
fn the_command_reports_the_design_and_refuses_bad_problems() {
    let base = [
        "optimize",
        "--family",
        "free-sextic",
        "--param",
        "a=-20:5",
        "--vary",
        "theta0-deg=10:30",
        "--minimize",
        "cot",
    ];
    let args = [
        &base[..],
        &[
            "--subject-to",
            "step-frequency<=3.2",
            "--subject-to",
            "knee-torque<=250",
            "--json",
        ],
    ]
    .concat();
    let out = pmb(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    assert!(
        v["optimum"]["a"].is_f64() && v["optimum"]["theta0-deg"].is_f64(),
        "{v}"
    );
    assert_eq!(v["minimize"], "cot");
    assert!(v["objective"].is_f64() && v["kkt_residual"].is_f64());
    assert_eq!(
        v["active"],
        serde_json::json!(["step-frequency<=3.2", "knee-torque<=250"])
    );
    assert!(v["multipliers"]["knee-torque<=250"].as_f64().unwrap() > 0.0);
    assert_eq!(v["gait"]["theta0_source"], "optimized");
    assert!(v["gait"]["max_knee_torque_nm"].as_f64().unwrap() <= 250.0 * (1.0 + 1e-9));
    assert_eq!(v["gradients"], "exact");
    assert_eq!(v["exact_gradients"], v["gradient_evaluations"]);
    // The same family declared at run time: its tapes carry the same design partials, so
    // its gradients are exact too and it lands on the same design.
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/families/free-sextic.family"
    );
    let mut declared = args.clone();
    declared.splice(1..3, ["--family-file", file]);
    let out = pmb(&declared);
    assert!(out.status.success(), "{}", stderr(&out));
    let w = json(&out);
    assert_eq!(w["gradients"], "exact", "{w}");
    for name in ["a", "theta0-deg"] {
        let (x, y) = (
            w["optimum"][name].as_f64().unwrap(),
            v["optimum"][name].as_f64().unwrap(),
        );
        assert!(
            (x - y).abs() <= 1e-9 * y.abs(),
            "{name}: declared {x}, compiled {y}"
        );
    }
    // Planned in time, the stance has no sensitivities: the gradients are differenced, the
    // answer says why, and it lands on the same design.
    let out = pmb(&[&args[..], &["--method", "time"]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let w = json(&out);
    assert_eq!(w["gradients"], "central-differences", "{w}");
    assert_eq!(w["exact_gradients"], 0);
    assert!(
        w["differenced_because"]
            .as_str()
            .unwrap()
            .contains("planned in time")
    );
    for name in ["a", "theta0-deg"] {
        let (x, y) = (
            w["optimum"][name].as_f64().unwrap(),
            v["optimum"][name].as_f64().unwrap(),
        );
        assert!(
            (x - y).abs() <= 1e-4 * y.abs(),
            "{name}: differenced {x}, exact {y}"
        );
    }
    // Infeasible limits: exit 1 with their kind.
    let out = pmb(&[&base[..], &["--subject-to", "knee-torque<=100", "--json"]].concat());
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert_eq!(json(&out)["error"]["kind"], "limits-infeasible");
    // Bad problems: exit 2 naming what is wrong.
    for (extra, says) in [
        (&["--subject-to", "knee<=3"][..], "unknown metric `knee`"),
        (&["--subject-to", "cot<3"][..], "NAME<=VALUE"),
        (
            &["--vary", "beta0-deg=1:5", "--vary", "vy=-1:0"][..],
            "give one",
        ),
        (&["--vary", "speed=1:2"][..], "theta0-deg, beta0-deg or vy"),
        (&["--vary", "theta0-deg=0:20"][..], "given twice"),
    ] {
        let out = pmb(&[&base[..], extra].concat());
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{extra:?}: {}", stderr(&out));
    }
}

#[test]
fn the_report_s_robot_limits_study_matches_independent_numbers() {
    let (td, model) = touchdown();
    let mut ws = Workspace::new();
    let s =
        pmb::studies::limits::robot_limits(&td, &model, &GaitOptions::new(1e-10), &mut ws).unwrap();
    // Table 1's tuned quartic: its knee torque against a fine series read with equal
    // segments, tau = F sqrt(l^2 - r^2 / 4) (docs/model.md).
    let tq = s
        .gaits
        .iter()
        .find(|g| g.family == "tuned-quartic")
        .unwrap();
    let opts = GaitOptions {
        series: Some(pmb::stance::Sampling::Spacing(1e-5)),
        ..GaitOptions::new(1e-10)
    };
    let g = FamilyName::TunedQuartic
        .gait(&tq.touchdown, &model, &[], &opts, &mut ws)
        .unwrap();
    let series_max = g
        .series
        .unwrap()
        .iter()
        .map(|r| r.force * (0.25 - (r.x * r.x + r.y * r.y) / 4.0).sqrt())
        .fold(0.0, f64::max);
    let reported = knee_torque(tq);
    assert!(
        (reported - series_max).abs() < 1e-7 * series_max,
        "{reported} vs {series_max}"
    );
    // The design meets the report's limits at a verified optimum.
    assert!(s.design.converged);
    let dg = &s.design.gait;
    assert!(1.0 / (dg.stance_time_s + dg.flight_time_s) <= 3.2 * (1.0 + LIMIT_RTOL));
    // The map's least knee torque is the least of its cells.
    let least = s
        .sweep
        .cells
        .iter()
        .filter_map(|c| c.as_ref().ok().and_then(|m| m.max_knee_torque_nm))
        .fold(f64::INFINITY, f64::min);
    let best = s.sweep.summary().min_max_knee_torque.unwrap();
    let at = s.sweep.cell(best.i, best.j).as_ref().unwrap();
    assert_eq!(at.max_knee_torque_nm, Some(least));
}

#[test]
fn touch_down_decisions_set_the_gait_and_friction_binds_at_its_closed_form() {
    // beta0 at a fixed speed: the gait's touch-down is the decision.
    let out = pmb(&[
        "optimize",
        "--family",
        "free-sextic",
        "--param",
        "a=-20:5",
        "--vary",
        "beta0-deg=2:20",
        "--speed",
        "3.2",
        "--minimize",
        "cot",
        "--subject-to",
        "knee-torque<=300",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    let g = &v["gait"];
    let beta = v["optimum"]["beta0-deg"].as_f64().unwrap();
    assert!((g["beta0_deg"].as_f64().unwrap() - beta).abs() < 1e-12);
    assert!((g["speed_mps"].as_f64().unwrap() - 3.2).abs() < 1e-12);
    assert!(g["max_knee_torque_nm"].as_f64().unwrap() <= 300.0 * (1.0 + 1e-9));
    // vy at a fixed vx, and the attack angle, minimising the max force under a friction
    // limit: for a radial leg force |Fx/Fy| = |x|/y is largest at touch-down, tan(theta0)
    // (docs/model.md), so the limit binds at theta0 = atan(0.3).
    let out = pmb(&[
        "optimize",
        "--family",
        "tuned-quartic",
        "--vary",
        "vy=-1:-0.1",
        "--vary",
        "theta0-deg=12:24",
        "--vx",
        "3.5",
        "--minimize",
        "max-force",
        "--subject-to",
        "friction<=0.3",
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["active"], serde_json::json!(["friction<=0.3"]), "{v}");
    let theta = v["optimum"]["theta0-deg"].as_f64().unwrap();
    assert!((theta - 0.3f64.atan().to_degrees()).abs() < 1e-6, "{theta}");
    let g = &v["gait"];
    assert!((g["vy0_mps"].as_f64().unwrap() - v["optimum"]["vy"].as_f64().unwrap()).abs() < 1e-12);
    assert_eq!(g["vx0_mps"], 3.5);
    assert!(g["max_friction_ratio"].as_f64().unwrap() <= 0.3 * (1.0 + 1e-9));
}

/// The gradient the solver sees (`DesignProblem::gradient_at`, exact: one gait) against central
/// differences of gaits decoded here from the box-scaled point, for all nine metrics (the
/// objective and eight limits) and every kind of decision: a path parameter, the attack angle,
/// `beta0` at a fixed speed, `vy` at a fixed `vx`.
#[test]
fn the_solver_s_exact_gradient_matches_differences_of_decoded_gaits() {
    let (td, model) = touchdown();
    let limits = [
        "max-force<=2000",
        "knee-torque<=400",
        "motor-torque<=400",
        "knee-speed<=20",
        "work<=300",
        "peak-power<=3000",
        "step-frequency<=3.5",
        "friction<=0.5",
    ];
    let opts = GaitOptions::new(1e-12);
    let base = |third: pmb::studies::design::Variable, lo: f64, hi: f64| {
        let mut p = DesignProblem::new(free_sextic(), model, td, Metric::Cot)
            .param("a", -20.0, 5.0)
            .unwrap()
            .vary(pmb::studies::design::Variable::Theta0Deg, 15.0, 20.0)
            .unwrap()
            .vary(third, lo, hi)
            .unwrap()
            .with_options(opts);
        for l in limits {
            p = p.subject_to(l).unwrap();
        }
        p
    };
    use pmb::studies::design::Variable;
    let speed = td.speed();
    for (third, lo, hi) in [(Variable::Beta0Deg, 5.0, 15.0), (Variable::Vy, -0.8, -0.2)] {
        let problem = base(third, lo, hi);
        // The point decoded as the docs say: each variable over its box.
        let gait = |u: &[f64], ws: &mut Workspace| -> Vec<f64> {
            let a = -20.0 + u[0] * 25.0;
            let theta0 = (15.0 + u[1] * 5.0f64).to_radians();
            let x = lo + u[2] * (hi - lo);
            let (vx, vy) = match third {
                Variable::Beta0Deg => (speed * x.to_radians().cos(), -speed * x.to_radians().sin()),
                _ => (td.vx0, x),
            };
            let t = TouchDown::new(theta0, vx, vy, &model).unwrap();
            let o = GaitOptions {
                verify: false,
                leg: Some(Leg::DEFAULT),
                leg_required: true,
                ..opts
            };
            let g = free_sextic().gait(&t, &model, &[a], &o, ws).unwrap();
            std::iter::once(Metric::Cot)
                .chain(
                    limits
                        .iter()
                        .map(|l| pmb::studies::design::Limit::parse(l).unwrap().metric),
                )
                .map(|m| m.of(&g))
                .collect()
        };
        let u = [0.37, 0.55, 0.48];
        let (values, grads, exact) = problem.gradient_at(&u);
        assert!(
            exact,
            "{third:?}: the free sextic planned in x has exact gradients"
        );
        let values = values.unwrap();
        let mut ws = Workspace::new();
        assert_eq!(
            values,
            gait(&u, &mut ws),
            "{third:?}: the values are the decoded gait's"
        );
        let h = 1e-6;
        for i in 0..3 {
            let (mut up, mut dn) = (u, u);
            up[i] += h;
            dn[i] -= h;
            let (fu, fd) = (gait(&up, &mut ws), gait(&dn, &mut ws));
            for k in 0..values.len() {
                let diff = (fu[k] - fd[k]) / (2.0 * h);
                let scale = diff.abs().max(1e-2 * values[k].abs());
                assert!(
                    (grads[i][k] - diff).abs() <= 1e-6 * scale,
                    "{third:?}: d value {k} / d u{i}: exact {:e}, difference {diff:e}",
                    grads[i][k]
                );
            }
        }
    }
}
