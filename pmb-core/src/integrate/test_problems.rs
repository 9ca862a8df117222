//! The reference problems with analytic solutions that both methods' tests share.

use std::f64::consts::PI;

use nalgebra::{SVector, Vector1, Vector2};

use super::*;

pub(super) const G: f64 = 9.807;
pub(super) const W: f64 = 2.0 * PI;

pub(super) fn no_events<const N: usize>(_: f64, _: &SVector<f64, N>) -> [f64; 0] {
    []
}

/// y' = -y, y(0) = 1.
pub(super) fn decay(_: f64, y: &Vector1<f64>) -> Vector1<f64> {
    -y
}

/// x'' = -w^2 x with w = 2 pi (period 1 s); state (x, v), x(0) = 1, v(0) = 0.
pub(super) fn oscillator(_: f64, y: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(y[1], -W * W * y[0])
}

pub(super) fn oscillator_exact(t: f64) -> Vector2<f64> {
    Vector2::new((W * t).cos(), -W * (W * t).sin())
}

/// y'' = -g; state (height, vertical velocity).
pub(super) fn projectile(_: f64, y: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(y[1], -G)
}

pub(super) fn spec(direction: Direction, terminal: bool) -> EventSpec {
    EventSpec {
        direction,
        terminal,
    }
}

pub(super) fn solve_decay(s: &mut RungeKutta<1>, rtol: f64, t_end: f64) -> Outcome<1> {
    s.solve(
        Tolerance::new(rtol),
        decay,
        0.0,
        Vector1::new(1.0),
        t_end,
        no_events,
        &[],
    )
    .unwrap()
}

pub(super) fn solve_oscillator(s: &mut RungeKutta<2>, rtol: f64, t_end: f64) -> Outcome<2> {
    s.solve(
        Tolerance::new(rtol),
        oscillator,
        0.0,
        Vector2::new(1.0, 0.0),
        t_end,
        no_events,
        &[],
    )
    .unwrap()
}
