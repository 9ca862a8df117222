//! DOP853 (`Method::Dop853`) against the same reference problems as `tests.rs`: order
//! conditions of the step and its error estimate, global errors against analytic solutions,
//! the 7th-order dense output, workspace reuse and pinned work counts (the event rules run for
//! both methods in `tests.rs`).
//! Reference: Hairer, Norsett & Wanner, "Solving ODEs I", 2nd ed., Section II.10 (DOP853:
//! order 8, embedded 5th- and 3rd-order estimates, 7th-order continuous extension).

use nalgebra::{Vector1, Vector2};

use super::dop853::Scheme;
use super::stepper::Stepper;
use super::*;
use crate::test_support::allocations;

use super::test_problems::*;

fn solver<const N: usize>() -> RungeKutta<N> {
    RungeKutta::dop853()
}

/// One step of y' = -y from y = 1: local error O(h^9) (order 8). The error norm is
/// `|h| e5^2 / sqrt(e5^2 + 0.01 e3^2)` with the stage combinations `e5 = O(h^5)` and
/// `e3 = O(h^3)` (the 5th- and 3rd-order local errors divided by h), so for small h it
/// behaves like `h e5^2 / (0.1 e3)`: O(h^8).
#[test]
fn single_step_orders() {
    let tol = Tolerance::new(1e-6);
    let y = Vector1::new(1.0);
    let k1 = decay(0.0, &y);
    let step =
        |h: f64| <Scheme as Stepper<1>>::attempt(&mut decay, tol, &[true], 0.0, &y, &k1, h, h);
    let local = |h: f64| (step(h).y_new[0] - (-h).exp()).abs();
    let (h1, h2) = (0.4, 0.2);
    let order_local = (local(h1) / local(h2)).log2();
    assert!((order_local - 9.0).abs() < 0.3, "local order {order_local}");
    let order_est = (step(h1).err / step(h2).err).log2();
    assert!((order_est - 8.0).abs() < 0.3, "estimate order {order_est}");
    // FSAL: evaluated once the step is accepted, the next step's k1 is f at the new state.
    let a = step(h1);
    let (_, k_next) = <Scheme as Stepper<1>>::accept(&mut decay, 0.0, h1, &y, &k1, &a).unwrap();
    assert_eq!(k_next, decay(h1, &a.y_new));
    // The stage sums: the 5th-order estimate sum(er_i k_i) is O(h^5) in y' = -y (the
    // combination of stages, before the factor h: local error of the 5th-order solution
    // h * O(h^5)), and the 8th-order solution is exact to order 8 on every polynomial
    // right-hand side: y' = t^7 from 0 is integrated to rounding.
    let mut poly = |t: f64, _: &Vector1<f64>| Vector1::new(t.powi(7));
    let z = Vector1::new(0.0);
    let p = <Scheme as Stepper<1>>::attempt(&mut poly, tol, &[true], 0.0, &z, &z, 1.0, 1.0);
    assert!((p.y_new[0] - 1.0 / 8.0).abs() < 1e-15, "{}", p.y_new[0]);
    // and y' = t^8 is not (order exactly 8).
    let mut poly8 = |t: f64, _: &Vector1<f64>| Vector1::new(t.powi(8));
    let p = <Scheme as Stepper<1>>::attempt(&mut poly8, tol, &[true], 0.0, &z, &z, 1.0, 1.0);
    assert!((p.y_new[0] - 1.0 / 9.0).abs() > 1e-8, "{}", p.y_new[0]);
}

/// Global error of y' = -y over [0, 5] against `atol + rtol |y(5)|`.
#[test]
fn decay_global_error_tracks_tolerance() {
    let mut s = solver();
    let mut previous = f64::INFINITY;
    for rtol in [1e-6, 1e-8, 1e-10] {
        let out = solve_decay(&mut s, rtol, 5.0);
        let exact = (-5.0f64).exp();
        let err = (out.y[0] - exact).abs();
        let ratio = err / (rtol + rtol * exact);
        assert_eq!(out.t, 5.0);
        assert!(ratio < 0.5, "rtol {rtol:e}: error {err:e} = {ratio} tol");
        assert!(err < previous / 10.0, "rtol {rtol:e}: error {err:e}");
        previous = err;
        let worst = s
            .dense()
            .steps
            .iter()
            .map(|st| (st.y1[0] - (-st.t1()).exp()).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 2.0 * rtol,
            "rtol {rtol:e}: worst step end {worst:e}"
        );
    }
}

/// Ten periods of the oscillator: the state error within a small factor of the tolerance
/// scale (velocity amplitude 2 pi: ~7 rtol) at 1e-6, 1e-8, 1e-10.
#[test]
fn oscillator_global_error_tracks_tolerance() {
    let mut s = solver();
    let exact = oscillator_exact(10.0);
    let mut previous = f64::INFINITY;
    for rtol in [1e-6, 1e-8, 1e-10] {
        let out = solve_oscillator(&mut s, rtol, 10.0);
        let err = (out.y - exact).norm();
        assert!(err < 50.0 * rtol, "rtol {rtol:e}: {err:e}");
        assert!(err < previous / 10.0, "rtol {rtol:e}: {err:e}");
        previous = err;
        for st in s.dense().steps {
            let e = (st.y1 - oscillator_exact(st.t1())).norm();
            assert!(e < 5.0 * rtol * (1.0 + st.t1()), "t = {}: {e:e}", st.t1());
        }
    }
}

/// The 7th-order continuous extension over 3 periods at rtol 1e-8 (33 steps, ~11 per
/// period). Against the exact solution through each step's start (the interpolation error
/// alone) the interior error is 1.50e-7, its derivative 1.49e-5 (acceleration amplitude
/// 39.5): SciPy's DOP853 (the same coefficients) gives 1.57e-7 on the same problem in 32
/// steps. So at these long steps the interpolant is not more accurate than the steps'
/// tolerance, unlike DOPRI5's at its 3x shorter steps; its order is checked separately
/// (`dense_output_order`). Against the analytic solution the dense output stays within
/// `20 rtol (1 + t)` (measured 15.5). Exact at the ends, continuous across steps.
#[test]
fn dense_output_between_steps() {
    let rtol = 1e-8;
    let mut s = solver();
    solve_oscillator(&mut s, rtol, 3.0);
    let dense = s.dense();
    assert_eq!((dense.t_start(), dense.t_end()), (0.0, 3.0));
    let mut worst_ratio = 0.0f64;
    for i in 0..=2000 {
        let t = 3.0 * i as f64 / 2000.0;
        let e = (dense.eval(t) - oscillator_exact(t)).norm();
        worst_ratio = worst_ratio.max(e / (rtol * (1.0 + t)));
    }
    assert!(worst_ratio < 20.0, "dense error {worst_ratio} rtol (1 + t)");
    let (mut worst_local, mut worst_deriv) = (0.0f64, 0.0f64);
    for st in dense.steps {
        for frac in [0.1, 0.25, 0.5, 0.75, 0.9] {
            let tm = st.t0 + frac * st.h;
            let (c, sn) = ((W * (tm - st.t0)).cos(), (W * (tm - st.t0)).sin());
            let local = Vector2::new(
                st.y0[0] * c + st.y0[1] / W * sn,
                -st.y0[0] * W * sn + st.y0[1] * c,
            );
            worst_local = worst_local.max((st.eval(tm) - local).norm());
            let d = (st.eval_derivative(tm) - oscillator(tm, &local)).norm();
            worst_deriv = worst_deriv.max(d);
        }
        assert_eq!(st.eval(st.t0), st.y0);
        assert_eq!(st.eval(st.t1()), st.y1);
        let k1 = oscillator(st.t0, &st.y0);
        let k13 = oscillator(st.t1(), &st.y1);
        assert!((st.eval_derivative(st.t0) - k1).norm() < 1e-12 * (1.0 + k1.norm()));
        assert!((st.eval_derivative(st.t1()) - k13).norm() < 1e-12 * (1.0 + k13.norm()));
    }
    assert_eq!(dense.steps.len(), 33);
    assert!(
        worst_local < 2e-7,
        "local interpolation error {worst_local:e}"
    );
    assert!(worst_deriv < 2e-5, "local derivative error {worst_deriv:e}");
    for w in dense.steps.windows(2) {
        assert_eq!(w[0].eval(w[0].t1()), w[1].eval(w[1].t0));
    }
}

/// The interpolant's own order on one step of y' = -y: halving h shrinks the mid-step error
/// against `exp(-t)` by ~2^8 (local error of a 7th-order interpolant: O(h^8)).
#[test]
fn dense_output_order() {
    let mut s = solver::<1>().with_max_step_size(f64::INFINITY);
    let mid_error = |s: &mut RungeKutta<1>, h: f64| {
        s.set_initial_step(Some(h));
        // One step: a loose tolerance accepts it.
        s.solve(
            Tolerance::new(1e-2),
            decay,
            0.0,
            Vector1::new(1.0),
            h,
            no_events,
            &[],
        )
        .unwrap();
        assert_eq!(s.stats().accepted, 1);
        let st = s.dense().steps[0];
        let tm = 0.3 * h;
        (st.eval(tm)[0] - (-tm).exp()).abs()
    };
    let order = (mid_error(&mut s, 0.8) / mid_error(&mut s, 0.4)).log2();
    assert!((order - 8.0).abs() < 0.5, "dense order {order}");
}

/// Non-finite stages are retried and reported like DOPRI5's.
#[test]
fn non_finite_and_too_many_steps() {
    let mut s = solver::<1>();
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
    assert!((s.dense().eval(0.4)[0] - (-0.4f64).exp()).abs() < 1e-8);
    let mut s = solver::<2>().with_max_steps(5);
    let r = s.solve(
        Tolerance::new(1e-8),
        oscillator,
        0.0,
        Vector2::new(1.0, 0.0),
        10.0,
        no_events,
        &[],
    );
    assert!(matches!(
        r,
        Err(IntegrateError::TooManySteps { max: 5, .. })
    ));
}

/// Pinned work counts. Evaluations: f(t0), the initial-step estimate, 12 per attempt (FSAL)
/// and 3 per accepted step (dense output). Far fewer steps than DOPRI5 (decay: 18/39/91,
/// oscillator: 270/687/1738 in `tests.rs`), growing ~1.8x per 100x (100^(1/8) = 1.78).
#[test]
fn work_counts_snapshot() {
    let count = |st: Stats| (st.accepted, st.rejected, st.evaluations);
    let mut s = solver();
    let mut got = Vec::new();
    for rtol in [1e-6, 1e-8, 1e-10] {
        solve_decay(&mut s, rtol, 5.0);
        got.push(count(s.stats()));
    }
    assert_eq!(got, [(6, 0, 92), (9, 0, 137), (14, 0, 212)]);
    let mut s = solver();
    let mut got = Vec::new();
    for rtol in [1e-6, 1e-8, 1e-10] {
        solve_oscillator(&mut s, rtol, 10.0);
        let st = s.stats();
        assert_eq!(
            st.evaluations,
            2 + 12 * (st.accepted + st.rejected) + 3 * st.accepted
        );
        got.push(count(st));
    }
    assert_eq!(got, PINNED_OSCILLATOR);
}

const PINNED_OSCILLATOR: [(usize, usize, usize); 3] =
    [(61, 0, 917), (105, 0, 1577), (186, 0, 2792)];

#[test]
fn second_solve_reuses_the_workspace() {
    let mut s = solver();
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
    assert_eq!(s.events().len(), 7);
    let before = allocations();
    let out = run(&mut s, 3.0);
    run(&mut s, 2.0);
    let out2 = run(&mut s, 3.0);
    assert_eq!(allocations(), before, "a repeated solve allocated");
    assert_eq!(s.capacity(), capacity);
    assert_eq!(out, out2);
}

/// The error mask: a kinked quadrature left out of the norm does not change the steps. It is
/// still integrated, less accurately than by DOPRI5's shorter steps (each kink costs an
/// O(h^2) error in the step holding it; measured 6.8e-4 against DOPRI5's < 1e-5).
#[test]
fn error_mask_leaves_a_quadrature_out_of_the_step_control() {
    use nalgebra::Vector3;
    let rtol = 1e-10;
    let with_q = |_: f64, y: &Vector3<f64>| Vector3::new(y[1], -W * W * y[0], y[1].abs());
    let mut alone = solver::<2>();
    let ref_out = solve_oscillator(&mut alone, rtol, 1.3);
    let mut masked = solver::<3>();
    masked.set_error_mask([true, true, false]);
    let out = masked
        .solve(
            Tolerance::new(rtol),
            with_q,
            0.0,
            Vector3::new(1.0, 0.0, 0.0),
            1.3,
            no_events,
            &[],
        )
        .unwrap();
    let (s, r) = (masked.stats(), alone.stats());
    assert_eq!((s.accepted, s.rejected), (r.accepted, r.rejected));
    assert_eq!((out.y[0], out.y[1]), (ref_out.y[0], ref_out.y[1]));
    let q_exact = 5.0 - (W * 0.3).cos();
    assert!((out.y[2] - q_exact).abs() < 2e-3, "{}", out.y[2]);
}
