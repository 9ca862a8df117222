//! The exact design derivatives (`pmb::gait::measure_with_gradient`, docs/model.md "Exact
//! gradients of a design") against central differences of the gaits themselves, for every
//! metric and every kind of decision: a path parameter, the attack angle (moving `x0`, `y0`),
//! the horizontal and the vertical touch-down speed; on a zero-start-force family (maxima
//! inside the stance) and on a position-velocity family (the largest force at an end).

use pmb::families::{FreeSextic, Quartic, TunedQuartic};
use pmb::gait::{
    Direction, Gait, GaitDerivative, GaitOptions, NoGradient, measure, measure_with_gradient,
};
use pmb::leg::Leg;
use pmb::stance::Workspace;
use pmb::{Family, Model, TouchDown};

/// The decisions: `(name, value, d(params, x0, y0, vx0, vy0)/d value)`, each as a function
/// that moves a base state.
#[derive(Clone, Copy, Debug)]
enum Decision {
    Param,
    Theta0,
    Vx0,
    Vy0,
}

#[derive(Clone, Copy, Debug)]
struct State {
    a: f64,
    theta0: f64,
    vx0: f64,
    vy0: f64,
}

impl Decision {
    fn moved(self, s: State, h: f64) -> State {
        match self {
            Decision::Param => State { a: s.a + h, ..s },
            Decision::Theta0 => State {
                theta0: s.theta0 + h,
                ..s
            },
            Decision::Vx0 => State {
                vx0: s.vx0 + h,
                ..s
            },
            Decision::Vy0 => State {
                vy0: s.vy0 + h,
                ..s
            },
        }
    }

    /// The direction in `(params, x0, y0, vx0, vy0)`: `x0 = -r0 sin theta0`, `y0 = r0 cos theta0`.
    fn direction(self, s: State, model: &Model, params: usize) -> Direction {
        let r0 = model.leg_length;
        let mut p = vec![0.0; params];
        let touchdown = match self {
            Decision::Param => {
                p[0] = 1.0;
                [0.0; 4]
            }
            Decision::Theta0 => [-r0 * s.theta0.cos(), -r0 * s.theta0.sin(), 0.0, 0.0],
            Decision::Vx0 => [0.0, 0.0, 1.0, 0.0],
            Decision::Vy0 => [0.0, 0.0, 0.0, 1.0],
        };
        Direction {
            params: p,
            touchdown,
        }
    }

    /// A difference step in the decision's unit (rad or m/s or the parameter's).
    fn step(self) -> f64 {
        match self {
            Decision::Param => 1e-3,
            Decision::Theta0 => 1e-5,
            Decision::Vx0 | Decision::Vy0 => 1e-5,
        }
    }
}

fn opts() -> GaitOptions {
    GaitOptions {
        verify: false,
        leg: Some(Leg::DEFAULT),
        ..GaitOptions::new(1e-12)
    }
}

fn gait<F: Family>(s: State, uses_param: bool) -> Gait {
    let model = Model::PAPER;
    let td = TouchDown::new(s.theta0, s.vx0, s.vy0, &model).unwrap();
    let params: Vec<f64> = if uses_param { vec![s.a] } else { vec![] };
    let fam = F::fit(&td, &model, &params).unwrap();
    measure(&fam, &td, &model, &opts(), &mut Workspace::new()).unwrap()
}

/// Every metric the derivative holds, by name, from a gait.
fn metrics(g: &Gait) -> [(&'static str, f64); 12] {
    let k = g.leg.as_ref().unwrap().knee.as_ref().unwrap();
    [
        ("stance time", g.stance_time_s),
        ("max force", g.max_force_n),
        ("work", g.work_j),
        ("peak power", g.peak_power_w),
        ("friction", g.max_friction_ratio),
        ("knee torque", k.max_knee_torque_nm),
        ("motor torque", k.max_motor_torque_nm),
        ("knee speed", k.max_knee_speed_radps),
        ("flight time", g.flight_time_s),
        ("step length", g.step_length_m),
        ("cot", g.cot),
        ("step frequency", 1.0 / (g.stance_time_s + g.flight_time_s)),
    ]
}

fn exact(d: &GaitDerivative) -> [f64; 12] {
    [
        d.stance_time_s,
        d.max_force_n,
        d.work_j,
        d.peak_power_w,
        d.max_friction_ratio,
        d.max_knee_torque_nm,
        d.max_motor_torque_nm,
        d.max_knee_speed_radps,
        d.flight_time_s,
        d.step_length_m,
        d.cot,
        d.step_frequency_hz,
    ]
}

/// Each exact derivative against the central difference of the gaits, to `1e-6` relative
/// (a derivative below 1% of its metric per decision unit, such as one that is 0 by symmetry,
/// to `1e-6` of that 1%).
fn check<F: Family>(base: State, decisions: &[Decision], uses_param: bool) {
    let model = Model::PAPER;
    let td = TouchDown::new(base.theta0, base.vx0, base.vy0, &model).unwrap();
    let params: Vec<f64> = if uses_param { vec![base.a] } else { vec![] };
    let fam = F::fit(&td, &model, &params).unwrap();
    let dirs: Vec<Direction> = decisions
        .iter()
        .map(|d| d.direction(base, &model, params.len()))
        .collect();
    let (g, ds) =
        measure_with_gradient(&fam, &td, &model, &opts(), &mut Workspace::new(), &dirs).unwrap();
    let ds = ds.unwrap_or_else(|why| panic!("{}: no gradient: {}", F::NAME, why.as_str()));
    let values = metrics(&g);
    for (dec, d) in decisions.iter().zip(&ds) {
        let h = dec.step();
        let (up, down) = (
            metrics(&gait::<F>(dec.moved(base, h), uses_param)),
            metrics(&gait::<F>(dec.moved(base, -h), uses_param)),
        );
        for (k, e) in exact(d).into_iter().enumerate() {
            let diff = (up[k].1 - down[k].1) / (2.0 * h);
            let scale = diff.abs().max(1e-2 * values[k].1.abs());
            assert!(
                (e - diff).abs() <= 1e-6 * scale,
                "{} {dec:?} {}: exact {e:e}, difference {diff:e} (value {:e}, off by {:.1e} of the scale)",
                F::NAME,
                values[k].0,
                values[k].1,
                (e - diff).abs() / scale
            );
        }
    }
}

fn base(a: f64) -> State {
    State {
        a,
        theta0: 17.8f64.to_radians(),
        vx0: 3.0,
        vy0: -0.5,
    }
}

#[test]
fn free_sextic_derivatives_match_differences_for_every_metric_and_decision() {
    let all = [
        Decision::Param,
        Decision::Theta0,
        Decision::Vx0,
        Decision::Vy0,
    ];
    // Near the paper's optimum (a double hump) and at a = 0 (the tuned quartic's shape).
    check::<FreeSextic>(base(-12.0), &all, true);
    check::<FreeSextic>(base(0.0), &all, true);
}

#[test]
fn touch_down_derivatives_match_differences_on_families_without_parameters() {
    let td_only = [Decision::Theta0, Decision::Vx0, Decision::Vy0];
    check::<TunedQuartic>(base(0.0), &td_only, false);
    // Fitted by position and velocity: a non-zero force at touch-down and take-off.
    check::<Quartic>(base(0.0), &td_only, false);
}

#[test]
fn a_gait_planned_in_time_says_it_has_no_exact_gradient() {
    let model = Model::PAPER;
    let td = TouchDown::new(17.8f64.to_radians(), 3.0, -0.5, &model).unwrap();
    let fam = TunedQuartic::fit(&td, &model, &[]).unwrap();
    let timed = GaitOptions {
        planner: pmb::gait::Planner::Time,
        ..opts()
    };
    let dirs = [Decision::Vx0.direction(base(0.0), &model, 0)];
    let (g, ds) =
        measure_with_gradient(&fam, &td, &model, &timed, &mut Workspace::new(), &dirs).unwrap();
    assert_eq!(ds, Err(NoGradient::TimePlanner));
    // The gait itself is the time planner's.
    let plain = measure(&fam, &td, &model, &timed, &mut Workspace::new()).unwrap();
    assert_eq!(g.max_force_n, plain.max_force_n);
}
