//! Reference problems with analytic solutions and explicit tolerances; step and evaluation
//! counts pinned as a snapshot (computed once from this implementation and checked for
//! plausibility against known DOPRI5 behaviour: ~70 steps per period of a harmonic
//! oscillator at rtol = atol = 1e-8, about 2.2x more steps per 100x tighter tolerance, i.e.
//! the 1/5 power law of a 5th-order method).

use nalgebra::{Vector1, Vector2};

use super::dopri5::{Attempt, attempt};
use super::*;
use crate::test_support::allocations;

use super::test_problems::*;

// ---------------------------------------------------------------------------------------------
// The stepper itself

/// One step of y' = -y from y = 1: local error O(h^6), error estimate O(h^5).
#[test]
fn single_step_orders() {
    let tol = Tolerance::new(1e-6);
    let step = |h: f64| -> Attempt<1> {
        let y = Vector1::new(1.0);
        attempt(&mut decay, tol, &[true], 0.0, &y, &decay(0.0, &y), h, h)
    };
    let local = |h: f64| (step(h).y_new[0] - (-h).exp()).abs();
    let (h1, h2) = (0.2, 0.1);
    let order_local = (local(h1) / local(h2)).log2();
    // err is scaled by atol + rtol |y| ~ 2e-6 on both; the ratio is the estimate's order.
    let order_est = (step(h1).err / step(h2).err).log2();
    assert!((order_local - 6.0).abs() < 0.2, "local order {order_local}");
    assert!((order_est - 5.0).abs() < 0.2, "estimate order {order_est}");
    // FSAL: k7 is f at the new state.
    let a = step(h1);
    assert_eq!(a.k7, decay(h1, &a.y_new));
}

// ---------------------------------------------------------------------------------------------
// Accuracy against analytic solutions

/// Global error of y' = -y over [0, 5] in units of the tolerance scale at the end,
/// `atol + rtol |y(5)|` (about rtol): within a small factor, and falling with rtol.
#[test]
fn decay_global_error_tracks_tolerance() {
    let mut s = RungeKutta::new();
    let mut previous = f64::INFINITY;
    for (rtol, max_ratio) in [(1e-6, 0.5), (1e-8, 0.5), (1e-10, 0.5)] {
        let out = solve_decay(&mut s, rtol, 5.0);
        let exact = (-5.0f64).exp();
        let err = (out.y[0] - exact).abs();
        let ratio = err / (rtol + rtol * exact);
        assert_eq!(out.t, 5.0);
        assert!(
            ratio < max_ratio,
            "rtol {rtol:e}: error {err:e} = {ratio} tol"
        );
        assert!(
            err < previous / 30.0,
            "rtol {rtol:e}: error {err:e} not falling"
        );
        previous = err;
        // Every step end is as good: max error over the step ends.
        let worst = s
            .dense()
            .steps
            .iter()
            .map(|st| (st.y1[0] - (-st.t1()).exp()).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 2.0 * rtol,
            "rtol {rtol:e}: worst step-end error {worst:e}"
        );
    }
}

/// Ten periods of x'' = -(2 pi)^2 x at rtol = atol = 1e-8: position, energy and phase. The
/// velocity amplitude is 2 pi, so the tolerance scale of the state is ~7e-8; measured: state
/// error 1.83e-7, relative energy error 2.54e-7 (DOPRI5 is slightly dissipative), phase error
/// 2.1e-8 rad, step ends within 7.3e-8 (1 + t).
#[test]
fn oscillator_energy_and_phase() {
    let mut s = RungeKutta::new();
    let out = solve_oscillator(&mut s, 1e-8, 10.0);
    let exact = oscillator_exact(10.0);
    let err = (out.y - exact).norm();
    let energy = |y: &Vector2<f64>| 0.5 * y[1] * y[1] + 0.5 * W * W * y[0] * y[0];
    let e0 = energy(&Vector2::new(1.0, 0.0));
    let energy_err = (energy(&out.y) - e0).abs() / e0;
    // Phase: angle of (x, -v / w) against w t = 20 pi.
    let phase_err = (-out.y[1] / W).atan2(out.y[0]);
    assert!(err < 3e-7, "state error {err:e}");
    assert!(energy_err < 4e-7, "relative energy error {energy_err:e}");
    assert!(phase_err.abs() < 5e-8, "phase error {phase_err:e} rad");
    // Over every step end: the global error grows at most linearly in t.
    for st in s.dense().steps {
        let e = (st.y1 - oscillator_exact(st.t1())).norm();
        assert!(e < 1.2e-7 * (1.0 + st.t1()), "t = {}: {e:e}", st.t1());
    }
    // Tolerance proportionality: 100x tighter -> ~200x smaller error (measured 3.69e-5,
    // 1.83e-7, 1.36e-9).
    let mut previous = f64::INFINITY;
    for (rtol, bound) in [(1e-6, 6e-5), (1e-8, 3e-7), (1e-10, 3e-9)] {
        let err = (solve_oscillator(&mut s, rtol, 10.0).y - exact).norm();
        assert!(
            err < bound && err < previous / 50.0,
            "rtol {rtol:e}: {err:e}"
        );
        previous = err;
    }
}

/// Between steps the continuous extension (4th order) is as accurate as the step ends: over 3
/// periods at rtol 1e-8, at 2001 points and every step's midpoint, the error against the
/// analytic solution stays within the global error of the enclosing step ends (measured
/// 2.23e-7 at the ends) plus 2e-8; against the exact solution through the step's start, the
/// interpolation error alone is 1.1e-8 (about the tolerance). Exact at the step ends.
#[test]
fn dense_output_between_steps() {
    let mut s = RungeKutta::new();
    solve_oscillator(&mut s, 1e-8, 3.0);
    let dense = s.dense();
    assert_eq!(dense.t_start(), 0.0);
    assert_eq!(dense.t_end(), 3.0);
    let end_error = |st: &DenseStep<2>| {
        let e0 = (st.y0 - oscillator_exact(st.t0)).norm();
        let e1 = (st.y1 - oscillator_exact(st.t1())).norm();
        e0.max(e1)
    };
    let mut worst = 0.0f64;
    let mut worst_deriv = 0.0f64;
    for i in 0..=2000 {
        let t = 3.0 * i as f64 / 2000.0;
        let st = &dense.steps[dense.steps.partition_point(|st| st.t0 <= t).max(1) - 1];
        let e = (dense.eval(t) - oscillator_exact(t)).norm();
        assert!(e < end_error(st) + 2e-8, "t = {t}: {e:e}");
        worst = worst.max(e);
        let d_exact = oscillator(t, &oscillator_exact(t));
        worst_deriv = worst_deriv.max((dense.eval_derivative(t) - d_exact).norm());
    }
    assert!(worst < 3e-7, "dense error {worst:e}");
    // The derivative of the interpolant (3rd order; acceleration amplitude 39.5): 2.6e-6.
    assert!(worst_deriv < 5e-6, "dense derivative error {worst_deriv:e}");
    let mut worst_local = 0.0f64;
    for st in dense.steps {
        let tm = st.t0 + 0.5 * st.h;
        // The exact solution through (t0, y0).
        let (c, sn) = ((W * (tm - st.t0)).cos(), (W * (tm - st.t0)).sin());
        let local = Vector2::new(
            st.y0[0] * c + st.y0[1] / W * sn,
            -st.y0[0] * W * sn + st.y0[1] * c,
        );
        worst_local = worst_local.max((st.eval(tm) - local).norm());
        let e = (st.eval(tm) - oscillator_exact(tm)).norm();
        assert!(e < end_error(st) + 2e-8, "mid-step t = {tm}: {e:e}");
        // Exact at both ends, bit for bit; the derivative matches f there.
        assert_eq!(st.eval(st.t0), st.y0);
        assert_eq!(st.eval(st.t1()), st.y1);
        let k1 = oscillator(st.t0, &st.y0);
        let k7 = oscillator(st.t1(), &st.y1);
        assert!((st.eval_derivative(st.t0) - k1).norm() < 1e-12 * (1.0 + k1.norm()));
        assert!((st.eval_derivative(st.t1()) - k7).norm() < 1e-12 * (1.0 + k7.norm()));
    }
    assert!(
        worst_local < 2e-8,
        "local interpolation error {worst_local:e}"
    );
    for w in dense.steps.windows(2) {
        assert_eq!(w[0].t1(), w[1].t0);
        assert_eq!(w[0].eval(w[0].t1()), w[1].eval(w[1].t0));
    }
    // Clamped outside the solved interval.
    assert_eq!(dense.eval(-1.0), dense.eval(0.0));
    assert_eq!(dense.eval(4.0), dense.eval(3.0));
}

// ---------------------------------------------------------------------------------------------
// Events

/// Dropped from 1 m at 2 m/s upward: lands at `(v + sqrt(v^2 + 2 g h)) / g`.
fn projectile_lands_at_known_time(method: Method) {
    let mut s = RungeKutta::new().with_method(method);
    let (h0, v0) = (1.0, 2.0);
    let out = s
        .solve(
            Tolerance::new(1e-8),
            projectile,
            0.0,
            Vector2::new(h0, v0),
            10.0,
            |_, y| [y[0]],
            &[spec(Direction::Falling, true)],
        )
        .unwrap();
    let t_land = (v0 + (v0 * v0 + 2.0 * G * h0).sqrt()) / G;
    let hit = out.terminal.expect("lands");
    assert_eq!(hit.index, 0);
    assert!((hit.t - t_land).abs() < 1e-10, "dt = {:e}", hit.t - t_land);
    assert_eq!(out.t, hit.t);
    assert_eq!(out.y, hit.y);
    assert!(
        out.y[0] <= 0.0 && out.y[0] > -1e-10,
        "height {:e}",
        out.y[0]
    );
    assert!((out.y[1] - (v0 - G * t_land)).abs() < 1e-9);
    assert_eq!(s.events(), &[hit]);
    // The dense output ends at the event.
    assert_eq!(s.dense().t_end(), hit.t);
    assert_eq!(s.dense().eval(hit.t), out.y);
}

/// On the ground moving up: the root at t = 0 is ignored, the landing at 2 v / g is found.
/// Also when the event is a hair below zero at the start (a root 1e-16 s after t0).
fn root_at_start_is_ignored(method: Method) {
    let mut s = RungeKutta::new().with_method(method);
    let v0 = 3.0;
    let t_land = 2.0 * v0 / G;
    for offset in [0.0, 3e-16] {
        let out = s
            .solve(
                Tolerance::new(1e-8),
                projectile,
                0.0,
                Vector2::new(0.0, v0),
                10.0,
                |_, y| [y[0] - offset],
                &[spec(Direction::Either, true)],
            )
            .unwrap();
        let hit = out.terminal.expect("lands");
        // With the offset the root is at t = offset / v0 ~ 1e-16, and landing is earlier by
        // the same amount.
        assert!(
            (hit.t - t_land).abs() < 1e-10,
            "offset {offset:e}: t = {}",
            hit.t
        );
        assert_eq!(s.events().len(), 1);
    }
}

/// A zero touched but not crossed is not an event: `(t - 1)^2`, and the squared vertical
/// velocity of a projectile at its apex.
fn touching_zero_is_not_an_event(method: Method) {
    let mut s = RungeKutta::new().with_method(method);
    let specs = [spec(Direction::Either, true), spec(Direction::Either, true)];
    let out = s
        .solve(
            Tolerance::new(1e-8),
            projectile,
            0.0,
            Vector2::new(0.0, G), // apex at t = 1
            1.9,
            |t, y| [(t - 1.0) * (t - 1.0), y[1] * y[1]],
            &specs,
        )
        .unwrap();
    assert_eq!(out.terminal, None);
    assert_eq!(out.t, 1.9);
    assert!(s.events().is_empty());
}

/// Two thresholds crossed inside one step are both found, in time order (not index order).
fn two_events_in_one_step(method: Method) {
    let mut s = RungeKutta::new().with_method(method);
    let (a, b) = (0.5, 0.4999);
    let specs = [
        spec(Direction::Falling, false),
        spec(Direction::Falling, false),
    ];
    // Index 0 is the later crossing (the lower threshold).
    let out = s
        .solve(
            Tolerance::new(1e-10),
            decay,
            0.0,
            Vector1::new(1.0),
            2.0,
            |_, y| [y[0] - b, y[0] - a],
            &specs,
        )
        .unwrap();
    assert_eq!(out.terminal, None);
    let hits = s.events();
    assert_eq!(hits.len(), 2);
    assert_eq!((hits[0].index, hits[1].index), (1, 0));
    let (ta, tb) = (-f64::ln(a), -f64::ln(b));
    assert!((hits[0].t - ta).abs() < 1e-10, "{:e}", hits[0].t - ta);
    assert!((hits[1].t - tb).abs() < 1e-10, "{:e}", hits[1].t - tb);
    assert!((hits[0].y[0] - a).abs() < 1e-10 && (hits[1].y[0] - b).abs() < 1e-10);
    // They really are in one step.
    let d = s.dense();
    let step = d.steps.iter().position(|st| st.t0 <= ta && ta <= st.t1());
    assert_eq!(
        step,
        d.steps.iter().position(|st| st.t0 <= tb && tb <= st.t1())
    );
}

/// Terminal events at the same time (within `TIE_WINDOW`): the lowest index wins, even when
/// it is located a little later; outside the window the earliest wins.
fn terminal_tie_goes_to_lowest_index(method: Method) {
    let mut s = RungeKutta::new().with_method(method);
    let specs = [
        spec(Direction::Falling, true),
        spec(Direction::Falling, true),
    ];
    let t_half = std::f64::consts::LN_2;
    let run = |s: &mut RungeKutta<1>, shift0: f64, shift1: f64| {
        s.solve(
            Tolerance::new(1e-10),
            decay,
            0.0,
            Vector1::new(1.0),
            2.0,
            // y = 0.5 e^{-dt}: a threshold 0.5 (1 - d) is crossed d later.
            |_, y| {
                [
                    y[0] - 0.5 * (1.0 - shift0),
                    2.0 * (y[0] - 0.5 * (1.0 - shift1)),
                ]
            },
            &specs,
        )
        .unwrap()
        .terminal
        .expect("terminal")
    };
    // The same root.
    let hit = run(&mut s, 0.0, 0.0);
    assert_eq!(hit.index, 0);
    assert!((hit.t - t_half).abs() < 1e-10);
    // Index 0 later by 3e-10 s (inside the window): still index 0, at its own time.
    let hit = run(&mut s, 3e-10, 0.0);
    assert_eq!(hit.index, 0);
    assert!(
        (hit.t - (t_half + 3e-10)).abs() < 5e-11,
        "{:e}",
        hit.t - t_half
    );
    assert_eq!(s.events().len(), 1);
    // Index 0 later by 1e-6 s (outside): index 1 stops the solve first.
    let hit = run(&mut s, 1e-6, 0.0);
    assert_eq!(hit.index, 1);
    assert!((hit.t - t_half).abs() < 1e-10);
    assert_eq!(s.events().len(), 1);
}

/// A tie split by a step end: y = t with steps of 0.1 s, so a step ends at t = 0.5 between
/// the roots of index 1 (0.5 - d) and index 0 (0.5 + d). Within the window (d = 1e-10) index
/// 0 still wins, at its own time; outside (d = 1e-9, 2d > 1.5e-9) index 1 does.
fn terminal_tie_across_a_step_end(method: Method) {
    let mut s = RungeKutta::<1>::new()
        .with_method(method)
        .with_max_step_size(0.1);
    s.set_initial_step(Some(0.1));
    let specs = [spec(Direction::Rising, true), spec(Direction::Rising, true)];
    for (d, index) in [(1e-10, 0), (1e-9, 1)] {
        let out = s
            .solve(
                Tolerance::new(1e-8),
                |_, _| Vector1::new(1.0),
                0.0,
                Vector1::new(0.0),
                2.0,
                |_, y| [y[0] - (0.5 + d), y[0] - (0.5 - d)],
                &specs,
            )
            .unwrap();
        let hit = out.terminal.expect("terminal");
        let t_expected = if index == 0 { 0.5 + d } else { 0.5 - d };
        assert_eq!(hit.index, index, "d = {d:e}");
        assert!(
            (hit.t - t_expected).abs() < 1e-12,
            "d = {d:e}: {:e}",
            hit.t - 0.5
        );
        assert!((out.y[0] - t_expected).abs() < 1e-12);
        assert_eq!(s.dense().t_end(), hit.t);
        assert_eq!(s.events().len(), 1);
        // A step really ends between the two roots.
        let ends: Vec<f64> = s.dense().steps.iter().map(|st| st.t0 + st.h).collect();
        assert!(ends.iter().any(|&e| (e - 0.5).abs() < 1e-15), "{ends:?}");
    }
}

/// x = cos(2 pi t) over [0, 3]: Falling roots at 0.25 + k, Rising at 0.75 + k, Either all six
/// in order; non-terminal events before a terminal one are kept, later ones are not.
fn direction_filtering(method: Method) {
    let mut s = RungeKutta::new().with_method(method);
    let tol = Tolerance::new(1e-12);
    let x0 = Vector2::new(1.0, 0.0);
    let specs = [
        spec(Direction::Rising, false),
        spec(Direction::Falling, false),
        spec(Direction::Either, false),
    ];
    let out = s
        .solve(tol, oscillator, 0.0, x0, 3.0, |_, y| [y[0]; 3], &specs)
        .unwrap();
    assert_eq!(out.terminal, None);
    let times = |i: usize| -> Vec<f64> {
        s.events()
            .iter()
            .filter(|h| h.index == i)
            .map(|h| h.t)
            .collect()
    };
    let close = |got: Vec<f64>, want: &[f64]| {
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-10, "{g} vs {w}");
        }
    };
    close(times(0), &[0.75, 1.75, 2.75]);
    close(times(1), &[0.25, 1.25, 2.25]);
    close(times(2), &[0.25, 0.75, 1.25, 1.75, 2.25, 2.75]);
    assert!(s.events().windows(2).all(|w| w[0].t <= w[1].t));

    // A terminal Rising event on x - 0.5 (at 5/6 s) stops after the Falling root at 0.25.
    let specs = [
        spec(Direction::Falling, false),
        spec(Direction::Rising, true),
    ];
    let out = s
        .solve(
            tol,
            oscillator,
            0.0,
            x0,
            3.0,
            |_, y| [y[0], y[0] - 0.5],
            &specs,
        )
        .unwrap();
    let hit = out.terminal.expect("terminal");
    assert_eq!(hit.index, 1);
    assert!((hit.t - 5.0 / 6.0).abs() < 1e-10);
    assert_eq!(s.events().len(), 2);
    assert_eq!(s.events()[0].index, 0);
    assert!((s.events()[0].t - 0.25).abs() < 1e-10);
}

/// The event rules above hold for both methods: each runs once on DOPRI5 and once on DOP853.
macro_rules! for_both_methods {
    ($($rule:ident),* $(,)?) => {
        mod dopri5_events {
            $(#[test]
            fn $rule() {
                super::$rule(super::Method::Dopri5)
            })*
        }
        mod dop853_events {
            $(#[test]
            fn $rule() {
                super::$rule(super::Method::Dop853)
            })*
        }
    };
}

for_both_methods!(
    projectile_lands_at_known_time,
    root_at_start_is_ignored,
    touching_zero_is_not_an_event,
    two_events_in_one_step,
    terminal_tie_goes_to_lowest_index,
    terminal_tie_across_a_step_end,
    direction_filtering,
);

// ---------------------------------------------------------------------------------------------
// Errors and edge cases

#[test]
fn bad_tolerances_are_refused() {
    let mut s = RungeKutta::<1>::new();
    for (rtol, atol) in [
        (1e-15, 1e-8),
        (0.0, 1e-8),
        (-1e-6, 1e-8),
        (f64::NAN, 1e-8),
        (f64::INFINITY, 1e-8),
        (1e-6, 0.0),
        (1e-6, f64::NAN),
    ] {
        let r = s.solve(
            Tolerance { rtol, atol },
            decay,
            0.0,
            Vector1::new(1.0),
            1.0,
            no_events,
            &[],
        );
        assert!(
            matches!(r, Err(IntegrateError::BadTolerance { .. })),
            "{rtol} {atol}: {r:?}"
        );
    }
    assert!(
        s.solve(
            Tolerance::new(1e-14),
            decay,
            0.0,
            Vector1::new(1.0),
            1.0,
            no_events,
            &[]
        )
        .is_ok()
    );
}

#[test]
fn empty_interval_returns_the_initial_point() {
    let mut s = RungeKutta::<1>::new();
    for t_end in [0.0, -1.0, f64::NAN] {
        let out = s
            .solve(
                Tolerance::new(1e-8),
                |_, _| panic!("f must not be called"),
                0.0,
                Vector1::new(2.0),
                t_end,
                |_, _| -> [f64; 0] { panic!("events must not be called") },
                &[],
            )
            .unwrap();
        assert_eq!((out.t, out.y[0], out.terminal), (0.0, 2.0, None));
        assert_eq!(s.stats(), Stats::default());
        assert_eq!((s.dense().t_start(), s.dense().t_end()), (0.0, 0.0));
        assert_eq!(s.dense().eval(0.3)[0], 2.0);
    }
}

#[test]
fn too_many_steps_and_non_finite() {
    let mut s = RungeKutta::<2>::new().with_max_steps(50);
    let r = s.solve(
        Tolerance::new(1e-8),
        oscillator,
        0.0,
        Vector2::new(1.0, 0.0),
        10.0,
        no_events,
        &[],
    );
    assert!(
        matches!(r, Err(IntegrateError::TooManySteps { max: 50, .. })),
        "{r:?}"
    );
    assert_eq!(s.stats().accepted + s.stats().rejected, 50);

    // f is NaN from t = 0.5 on: retried with smaller steps, then NonFinite near 0.5.
    let mut s = RungeKutta::<1>::new();
    let r = s.solve(
        Tolerance::new(1e-8),
        |t, y: &Vector1<f64>| if t < 0.5 { -y } else { Vector1::new(f64::NAN) },
        0.0,
        Vector1::new(1.0),
        1.0,
        no_events,
        &[],
    );
    match r {
        Err(IntegrateError::NonFinite { t }) => assert!((t - 0.5).abs() < 1e-6, "t = {t}"),
        other => panic!("{other:?}"),
    }
    assert!(s.stats().rejected > 0);
    // What was accepted before the failure stays readable.
    assert!((s.dense().eval(0.4)[0] - (-0.4f64).exp()).abs() < 1e-8);

    // Non-finite at the start.
    let r = s.solve(
        Tolerance::new(1e-8),
        |_, _| Vector1::new(f64::INFINITY),
        0.0,
        Vector1::new(1.0),
        1.0,
        no_events,
        &[],
    );
    assert_eq!(r, Err(IntegrateError::NonFinite { t: 0.0 }));
}

/// A step-size cap and a fixed first step are honoured.
#[test]
fn step_size_options() {
    let mut s = RungeKutta::<1>::new().with_max_step_size(0.01);
    s.set_initial_step(Some(1e-3));
    solve_decay(&mut s, 1e-6, 1.0);
    let steps = s.dense().steps;
    assert_eq!(steps[0].h, 1e-3);
    assert!(steps.iter().all(|st| st.h <= 0.01 * (1.0 + 1e-12)));
    // 1 evaluation for f(t0): no initial-step estimate.
    assert_eq!(
        s.stats().evaluations,
        1 + 6 * (s.stats().accepted + s.stats().rejected)
    );
}

// ---------------------------------------------------------------------------------------------
// Snapshot of the work counts

/// Pinned step and evaluation counts (accepted, rejected, evaluations). Evaluations are
/// `2 + 6 (accepted + rejected)`: f(t0), the initial-step estimate, 6 per attempt (FSAL).
#[test]
fn work_counts_snapshot() {
    let count = |st: Stats| (st.accepted, st.rejected, st.evaluations);
    let mut s = RungeKutta::new();
    let mut got = Vec::new();
    for rtol in [1e-6, 1e-8, 1e-10] {
        solve_decay(&mut s, rtol, 5.0);
        got.push(count(s.stats()));
    }
    assert_eq!(got, [(18, 0, 110), (39, 0, 236), (91, 0, 548)]);
    let mut s = RungeKutta::new();
    let mut got = Vec::new();
    for rtol in [1e-6, 1e-8, 1e-10] {
        solve_oscillator(&mut s, rtol, 10.0);
        got.push(count(s.stats()));
        let st = s.stats();
        assert_eq!(st.evaluations, 2 + 6 * (st.accepted + st.rejected));
    }
    // ~69 steps per period at 1e-8; x2.5 per 100x tolerance (100^(1/5) = 2.51).
    assert_eq!(got, [(270, 2, 1634), (687, 0, 4124), (1738, 0, 10430)]);
}

// ---------------------------------------------------------------------------------------------
// Workspace reuse: no allocation on a second solve

#[test]
fn second_solve_reuses_the_workspace() {
    let mut s = RungeKutta::new();
    let specs = [
        spec(Direction::Either, false),
        spec(Direction::Rising, true),
    ];
    let run = |s: &mut RungeKutta<2>, t_end: f64| {
        s.solve(
            Tolerance::new(1e-8),
            oscillator,
            0.0,
            Vector2::new(1.0, 0.0),
            t_end,
            |t, y| [y[0], t - 2.9],
            &specs,
        )
        .unwrap()
    };
    run(&mut s, 3.0);
    let capacity = s.capacity();
    let (n_steps, n_events) = (s.dense().steps.len(), s.events().len());
    assert!(capacity.0 >= n_steps && capacity.1 >= n_events && n_events == 7);
    let before = allocations();
    let out = run(&mut s, 3.0);
    run(&mut s, 2.0); // shorter
    let out2 = run(&mut s, 3.0);
    assert_eq!(allocations(), before, "a repeated solve allocated");
    assert_eq!(s.capacity(), capacity);
    assert_eq!(out, out2);
    assert_eq!(
        (s.dense().steps.len(), s.events().len()),
        (n_steps, n_events)
    );
}

/// Manual timing (`cargo test -p pmb-core --release integrate::tests::timing -- --ignored
/// --nocapture`): stance-sized solves of the oscillator at rtol 1e-8, best of 20 batches.
#[test]
#[ignore = "timing, run by hand in release"]
fn timing() {
    let mut s = RungeKutta::new();
    let specs = [
        spec(Direction::Falling, false),
        spec(Direction::Rising, true),
    ];
    let n = 2_000;
    let best = |s: &mut RungeKutta<2>, run: &dyn Fn(&mut RungeKutta<2>, f64) -> f64| {
        let mut best = f64::INFINITY;
        for _ in 0..20 {
            let start = std::time::Instant::now();
            let mut acc = 0.0;
            for i in 0..n {
                acc += run(s, 1.0 + 1e-9 * i as f64);
            }
            assert!(acc.is_finite());
            best = best.min(start.elapsed().as_secs_f64() / n as f64);
        }
        best * 1e6
    };
    let with_events = best(&mut s, &|s, x0| {
        s.solve(
            Tolerance::new(1e-8),
            oscillator,
            0.0,
            Vector2::new(x0, 0.0),
            2.0,
            |_, y| [y[0], y[1] - 6.0],
            &specs,
        )
        .unwrap()
        .t
    });
    println!(
        "{with_events:.2} us per solve ({:?}, {} events)",
        s.stats(),
        s.events().len()
    );
    let without = best(&mut s, &|s, x0| {
        let y0 = Vector2::new(x0, 0.0);
        s.solve(
            Tolerance::new(1e-8),
            oscillator,
            0.0,
            y0,
            0.74,
            no_events,
            &[],
        )
        .unwrap()
        .t
    });
    println!("{without:.2} us per solve without events ({:?})", s.stats());
}

// ---------------------------------------------------------------------------------------------
// Error mask

/// The oscillator with a quadrature `q' = |v|`, whose integrand has a kink at every turning
/// point. Left out of the error norm, the quadrature does not change the steps (they are the
/// oscillator's alone, rejections included) and is still integrated by them; in the norm its
/// kinks cost rejected steps.
#[test]
fn error_mask_leaves_a_quadrature_out_of_the_step_control() {
    use nalgebra::Vector3;
    let rtol = 1e-10;
    let t_end = 1.3;
    let with_q = |_: f64, y: &Vector3<f64>| Vector3::new(y[1], -W * W * y[0], y[1].abs());
    let y0 = Vector3::new(1.0, 0.0, 0.0);
    let mut alone = RungeKutta::<2>::new();
    let ref_out = solve_oscillator(&mut alone, rtol, t_end);

    let mut masked = RungeKutta::<3>::new();
    masked.set_error_mask([true, true, false]);
    let out = masked
        .solve(Tolerance::new(rtol), with_q, 0.0, y0, t_end, no_events, &[])
        .unwrap();
    let (s, r) = (masked.stats(), alone.stats());
    assert_eq!((s.accepted, s.rejected), (r.accepted, r.rejected));
    for (a, b) in masked.dense().steps.iter().zip(alone.dense().steps) {
        assert_eq!((a.t0, a.h), (b.t0, b.h));
    }
    assert_eq!((out.y[0], out.y[1]), (ref_out.y[0], ref_out.y[1]));
    // q(1.3) = ∫|v| dt, the total variation of x = cos(2 pi t): 2 per half period over the
    // first second, then 1 - cos(0.6 pi) from x = 1 at t = 1 down to x(1.3).
    let q_exact = 5.0 - (W * 0.3).cos();
    let q_err = (out.y[2] - q_exact).abs();
    assert!(
        q_err < 1e-5,
        "uncontrolled quadrature {} vs {q_exact}",
        out.y[2]
    );

    let mut full = RungeKutta::<3>::new();
    let out_full = full
        .solve(Tolerance::new(rtol), with_q, 0.0, y0, t_end, no_events, &[])
        .unwrap();
    let f = full.stats();
    assert!(f.rejected > s.rejected, "{f:?} vs {s:?}");
    assert!((out_full.y[2] - q_exact).abs() < q_err);
    // Everything left out: every finite step is accepted.
    let mut none = RungeKutta::<3>::new();
    none.set_error_mask([false; 3]);
    none.solve(Tolerance::new(rtol), with_q, 0.0, y0, t_end, no_events, &[])
        .unwrap();
    assert_eq!(none.stats().rejected, 0);
}
