//! The report's section "Beyond the paper" against the library called directly: the
//! multipliers against `stability`, the step-down apexes against `run_steps` with the
//! policies' stances written out here, the asymmetric step against `takeoff_gait`, and
//! closed forms (ballistics of the step down, the energy change of the take-off state).

use pmb::families::{TakeoffQuintic, TunedQuartic};
use pmb::gait::{GaitOptions, Planner, pmb_gait, slip_gait_in};
use pmb::report::beyond::{STEP_DOWN_FIGURE, multiplier_text};
use pmb::stance::Workspace;
use pmb::steps::{Policy, StepsPlan, run_steps};
use pmb::studies::beyond::{RECOVERY_TOL_M, STEP_DOWN, STEP_DOWN_STEPS};
use pmb::takeoff::{TakeoffTarget, takeoff_gait};
use pmb::{Model, TouchDown};

/// The cells of the Markdown table row of `section` whose first cells are `head`.
fn row(section: &str, head: &[&str]) -> Vec<String> {
    let prefix = format!("| {} |", head.join(" | "));
    let line = section
        .lines()
        .find(|l| l.starts_with(&prefix))
        .unwrap_or_else(|| panic!("no row {prefix} in\n{section}"));
    line.trim_matches('|')
        .split(" | ")
        .map(|c| c.trim().replace("\\|", "|"))
        .collect()
}

#[test]
fn beyond_the_paper_agrees_with_the_library() {
    let dir = std::env::temp_dir().join(format!("pmb-report-beyond-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let files = pmb::report::write_report(&dir, Planner::Spectral, &mut |_| {}).unwrap();
    let md = std::fs::read_to_string(&files.markdown).unwrap();
    let start = md.find("## Beyond the paper").expect("the section");
    let end = md[start..].find("## Settings").expect("the next section") + start;
    let section = &md[start..end];
    assert!(section.contains(&format!("]({STEP_DOWN_FIGURE})")));
    assert!(dir.join(STEP_DOWN_FIGURE).exists());

    let model = Model::PAPER;
    let opts = GaitOptions::new(pmb::report::RTOL);
    let theta0 = pmb::slip::periodic_attack_angle(3.0, -0.5, &model, &opts.stance).unwrap();
    let td = TouchDown::new(theta0, 3.0, -0.5, &model).unwrap();
    let catalog = pmb::catalog::Catalog::builtin();

    // Multipliers: SLIP's and the tuned quartic's re-plan, as `stability` gives them.
    for (name, label, policy) in [
        ("slip", "force-actuated SLIP", Policy::Slip),
        ("tuned-quartic", "a x^4 + b x^2 + c", Policy::Symmetric),
    ] {
        let s = pmb::studies::steps::stability(
            &catalog.get(name).unwrap(),
            policy,
            &td,
            &model,
            &[],
            &opts,
        )
        .unwrap();
        let cells = row(section, &[label, policy.as_str()]);
        assert_eq!(
            cells[2],
            format!(
                "{}, {}",
                multiplier_text(&s.multipliers[0]),
                multiplier_text(&s.multipliers[1])
            )
        );
        assert!(cells[4].contains(&format!("error {:.1e}", s.multiplier_error)));
    }
    // SLIP at this gait is unstable, the re-plan neutral (docs/model.md "Running many steps").
    assert_eq!(row(section, &["force-actuated SLIP", "slip"])[3], "no");
    assert!(row(section, &["a x^4 + b x^2 + c", "symmetric"])[3].starts_with("neutral"));
    // Deadbeat: every stance aimed back at the periodic apex, so the map is constant near it.
    let deadbeat = pmb::studies::steps::stability(
        &pmb::catalog::takeoff_quintic(),
        Policy::Deadbeat,
        &td,
        &model,
        &[],
        &opts,
    )
    .unwrap();
    let cells = row(
        section,
        &[
            "take-off quintic (theta1 solved for the take-off speed)",
            "deadbeat",
        ],
    );
    assert_eq!(
        cells[2],
        format!(
            "{}, {}",
            multiplier_text(&deadbeat.multipliers[0]),
            multiplier_text(&deadbeat.multipliers[1])
        )
    );
    assert!(deadbeat.multipliers.iter().all(|z| z[0].hypot(z[1]) < 1e-8));
    assert_eq!(cells[3], "yes");

    // The step down, run here with the stances written out.
    let plan = StepsPlan {
        steps: STEP_DOWN_STEPS,
        ground: None,
        disturbances: vec![STEP_DOWN],
    };
    let mut ws = Workspace::new();
    let sym = run_steps(Policy::Symmetric, &td, &plan, &model, |t| {
        pmb_gait::<TunedQuartic>(t, &model, &[], &opts, &mut ws)
    })
    .unwrap();
    let slip = run_steps(Policy::Slip, &td, &plan, &model, |t| {
        slip_gait_in(t, &model, &opts, &mut ws)
    })
    .unwrap();
    for (label, run) in [
        ("symmetric re-plan (tuned-quartic)", &sym),
        ("passive SLIP", &slip),
    ] {
        let last = run
            .steps
            .iter()
            .rev()
            .find_map(|s| s.flight_after.map(|f| (s, f.apex)))
            .unwrap();
        let cells = row(section, &[label]);
        assert_eq!(
            cells[3],
            format!(
                "{:.4} m, {:.4} m/s (step {})",
                last.1.height_m, last.1.vx_mps, last.0.step
            )
        );
        assert_eq!(
            cells[5],
            format!(
                "{} of {}",
                run.steps.iter().filter(|s| s.feasible()).count(),
                plan.steps
            )
        );
        match run.steps.iter().find(|s| !s.feasible()) {
            Some(f) => assert_eq!(
                cells[6],
                format!(
                    "no: fails at step {} ({})",
                    f.step,
                    f.failure.as_ref().unwrap().kind
                )
            ),
            None => assert!(cells[6].starts_with("no") || cells[6].starts_with("yes")),
        }
    }
    // Ballistics: the re-plan keeps the apex's height in the world, 5 cm higher above the
    // lower ground, and its speed; so it does not recover, and says so.
    let apex0 = td.y0 + td.vy0 * td.vy0 / (2.0 * model.gravity);
    let last = sym.steps.last().unwrap().flight_after.unwrap().apex;
    assert!(
        (last.height_m - (apex0 - STEP_DOWN.rise_m)).abs() < 1e-9,
        "{last:?}"
    );
    assert!((last.vx_mps - td.vx0).abs() < 1e-9);
    const { assert!(-STEP_DOWN.rise_m > RECOVERY_TOL_M) };
    assert_eq!(
        row(section, &["symmetric re-plan (tuned-quartic)"])[6],
        "no: settles on another periodic gait"
    );
    assert!(section.contains("both its multipliers are neutral"));

    // The asymmetric step at 3.2 / 0.7 m/s on both planners, and the one at 3.2 / 0.5.
    for planner in [Planner::Spectral, Planner::Time] {
        let o = GaitOptions { planner, ..opts };
        let target = TakeoffTarget {
            vx_mps: 3.2,
            vy_mps: 0.7,
        };
        let g = takeoff_gait::<TakeoffQuintic>(&td, &model, target, &o, &mut ws).unwrap();
        let theta1 = g.params.iter().find(|p| p.0 == "theta1").unwrap().1;
        let cells = row(section, &["3.2 m/s, 0.7 m/s", planner.as_str()]);
        assert_eq!(cells[2], format!("{:.6}", theta1.to_degrees()));
        assert_eq!(cells[4], format!("{:.2}", g.max_force_n));
        assert_eq!(cells[5], format!("{:.4}", g.signed_work_j));
        // Closed form: the change of mechanical energy from touch-down to take-off.
        let to = g.takeoff;
        let de =
            0.5 * model.mass * (to.vx.powi(2) + to.vy.powi(2) - td.vx0.powi(2) - td.vy0.powi(2))
                + model.weight() * (to.y - td.y0);
        assert!(
            (g.signed_work_j - de).abs() < 1e-8 * de.abs(),
            "{} vs {de}",
            g.signed_work_j
        );
        assert!(de > 0.0, "a faster take-off gains energy");
        let e = takeoff_gait::<TakeoffQuintic>(
            &td,
            &model,
            TakeoffTarget {
                vx_mps: 3.2,
                vy_mps: 0.5,
            },
            &o,
            &mut ws,
        )
        .unwrap_err();
        assert_eq!(
            row(section, &["3.2 m/s, 0.5 m/s", planner.as_str()])[2],
            format!("none: {}", e.kind())
        );
    }
    // Deadbeat undoes the step down in the step that meets it: the apex after step 3 is the
    // start apex above the lower ground (closed form: the periodic gait's).
    let cells = row(section, &["deadbeat re-plan (takeoff-quintic)"]);
    assert_eq!(cells[6], "yes, from step 3");
    assert_eq!(
        cells[3],
        format!("{:.4} m, {:.4} m/s (step 10)", apex0, td.vx0)
    );

    // The speed transition, found here by trying k = 1, 2, ... with the library's steps and
    // the limit from the periodic gaits computed independently: each periodic gait's own
    // deadbeat stance is the mirrored take-off quintic, i.e. the tuned quartic
    // (docs/model.md "Asymmetric stance").
    let ends: Vec<TouchDown> = [3.0, 3.5]
        .iter()
        .map(|&vx| {
            let th = pmb::slip::periodic_attack_angle(vx, -0.5, &model, &opts.stance).unwrap();
            TouchDown::new(th, vx, -0.5, &model).unwrap()
        })
        .collect();
    let forces: Vec<f64> = ends
        .iter()
        .map(|e| {
            pmb_gait::<TunedQuartic>(e, &model, &[], &opts, &mut ws)
                .unwrap()
                .max_force_n
        })
        .collect();
    let limit = 1.1 * forces[0].max(forces[1]);
    assert!(section.contains(&format!("Force limit {limit:.1} N")));
    let attempt = |k| {
        pmb::transition::transition_steps::<TakeoffQuintic>(
            &ends[0],
            &ends[1],
            k,
            limit,
            &model,
            &opts,
            &mut Workspace::new(),
        )
    };
    let k = (1..=20)
        .find(|&k| attempt(k).feasible())
        .expect("a transition");
    assert!(section.contains(&format!("Steps needed: {k}.")));
    assert!(
        k > 1,
        "3 to 3.5 m/s needs more than one step within {limit} N"
    );
    let fewer = attempt(k - 1);
    let why = fewer.failure.as_ref().expect("one step fewer fails");
    assert!(section.contains(&format!(
        "With one step fewer: {} ({}).",
        why.message, why.kind
    )));
    let plan = attempt(k);
    for s in &plan.steps {
        let g = &s.stance.gait;
        let cells = row(section, &[&s.step.to_string()]);
        assert_eq!(cells[2], format!("{:.4}", g.takeoff.vx));
        assert_eq!(cells[5], format!("{:.1}", g.max_force_n));
        assert!(g.max_force_n <= limit);
        assert!(g.verification_error_m.unwrap() <= 1e-6);
        // The stance's own step lands where the next touch-down occurs (its target's angle).
        assert!((g.step_length_m - s.step_length_m).abs() <= 1e-12 * s.step_length_m);
        assert!((g.flight_time_s - s.flight.time_s).abs() <= 1e-12);
    }
    // The last apex is the 3.5 m/s gait's, in closed form.
    let last = plan.steps.last().unwrap().flight.apex;
    assert!((last.vx_mps - 3.5).abs() < 1e-8);
    let h = ends[1].y0 + ends[1].vy0.powi(2) / (2.0 * model.gravity);
    assert!((last.height_m - h).abs() < 1e-8);
    for f in pmb::report::beyond::TRANSITION_FIGURES {
        assert!(section.contains(&format!("]({f})")));
        assert!(dir.join(f).exists());
    }
    let words = section.split(|c: char| !c.is_alphanumeric());
    assert!(
        !words.into_iter().any(|w| w == "NaN" || w == "inf"),
        "non-finite numbers in the section"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
