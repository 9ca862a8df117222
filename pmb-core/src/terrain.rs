//! Ground by the foot's position (docs/model.md "Terrain by the foot's position"): a
//! piecewise-constant profile in the world frame (stairs, or a table of `x_m,height_m` rows),
//! and the touch-down of a flight over it, where the swing leg at the next attack angle meets
//! the tread under its foot.
//!
//! The world frame: `x` is measured from step 1's foot, heights from the ground under it (0
//! there). Only treads count: the massless leg and the point foot pass through risers, and a
//! touch-down is the first tread along the falling branch on which the foot lies when the COM
//! comes down through that tread's touch-down height. Where no tread is consistent (the foot
//! passes a riser going up before the COM comes down to the lower tread's height, but is short
//! of it when the COM passes the upper tread's), the upper tread wins: the foot lands on the
//! riser's edge ([`Landing::on_edge`]).

use crate::flight::{self, Flight, FlightError, TakeOff};
use crate::model::Model;

/// The shortest stair run accepted, m (a tread narrower than this is no stair).
pub const MIN_RUN_M: f64 = 1e-3;

/// A piecewise-constant ground profile in the world frame (module docs).
#[derive(Clone, Debug, PartialEq)]
pub enum Ground {
    /// Stairs from step 1's foot: the first riser `run_m` ahead of it, each riser `rise_m` high
    /// (negative: down), `count` risers (`None`: without end), level after the last.
    Stairs {
        /// Height of each riser, m (negative for stairs down).
        rise_m: f64,
        /// Tread depth, m.
        run_m: f64,
        /// Number of risers (`None`: unlimited).
        count: Option<usize>,
    },
    /// Rows `(x_m, height_m)`, sorted by `x`: from `x_m` on, up to the next row's, the ground
    /// is at `height_m`; before the first row it is at 0.
    Table(Vec<(f64, f64)>),
}

/// One tread: the ground at `height_m` for `start_m <= x < end_m`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tread {
    /// Its index from the start (0: the tread under step 1's foot for stairs, the ground
    /// before the first row for a table).
    pub index: usize,
    /// Where it begins, m (`-inf` for the first).
    pub start_m: f64,
    /// Where the next begins, m (`+inf` for the last).
    pub end_m: f64,
    /// Its height above the ground under step 1's foot, m.
    pub height_m: f64,
}

/// A ground profile that cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TerrainError {
    /// Stairs with a run or rise that is not a finite number in range, or a zero count.
    #[error("{0}")]
    Stairs(String),
    /// Row `row` (from 0) of a table is refused.
    #[error("row {row}: {message}")]
    Row {
        /// The row, from 0.
        row: usize,
        /// Why.
        message: String,
    },
    /// A table with no rows.
    #[error("the terrain table has no rows")]
    Empty,
}

impl Ground {
    /// Stairs (see [`Ground::Stairs`]): `run_m` at least [`MIN_RUN_M`], `rise_m` finite,
    /// `count` at least 1 when given.
    pub fn stairs(rise_m: f64, run_m: f64, count: Option<usize>) -> Result<Ground, TerrainError> {
        if !rise_m.is_finite() {
            return Err(TerrainError::Stairs(format!(
                "the stair rise must be a finite number of m, got {rise_m}"
            )));
        }
        if !(run_m.is_finite() && run_m >= MIN_RUN_M) {
            return Err(TerrainError::Stairs(format!(
                "the stair run must be a finite number of m, at least {MIN_RUN_M} m, got {run_m}"
            )));
        }
        if count == Some(0) {
            return Err(TerrainError::Stairs(
                "the stair count must be at least 1 (leave it out for stairs without end)".into(),
            ));
        }
        Ok(Ground::Stairs {
            rise_m,
            run_m,
            count,
        })
    }

    /// A table (see [`Ground::Table`]): every value finite, `x` strictly increasing, and the
    /// ground under step 1's foot (`x = 0`) at 0, the heights' reference.
    pub fn table(rows: Vec<(f64, f64)>) -> Result<Ground, TerrainError> {
        if rows.is_empty() {
            return Err(TerrainError::Empty);
        }
        for (i, &(x, h)) in rows.iter().enumerate() {
            if !(x.is_finite() && h.is_finite()) {
                return Err(TerrainError::Row {
                    row: i,
                    message: "x_m and height_m must be finite numbers".into(),
                });
            }
            if i > 0 && x <= rows[i - 1].0 {
                return Err(TerrainError::Row {
                    row: i,
                    message: format!(
                        "x_m = {x} m is not after the previous row's {} m (rows sorted by x, each x once)",
                        rows[i - 1].0
                    ),
                });
            }
        }
        // The row in force at x = 0, if any, must put the ground there at 0.
        if let Some(i) = rows.iter().rposition(|&(x, _)| x <= 0.0)
            && rows[i].1 != 0.0
        {
            return Err(TerrainError::Row {
                row: i,
                message: format!(
                    "the ground under step 1's foot (x = 0) is at {} m; heights are measured from it, so it must be 0",
                    rows[i].1
                ),
            });
        }
        Ok(Ground::Table(rows))
    }

    /// The tread under `x` (a riser's own `x` belongs to the tread above or below it that
    /// begins there).
    pub fn tread_at(&self, x: f64) -> Tread {
        match self {
            Ground::Stairs {
                rise_m,
                run_m,
                count,
            } => {
                let last = count.map_or(f64::INFINITY, |c| c as f64);
                let mut i = (x / run_m).floor().clamp(0.0, last.min(1e15)) as usize;
                // floor(x / run) can be one off at a riser; the riser `i run` decides.
                while i > 0 && x < i as f64 * run_m {
                    i -= 1;
                }
                while count.is_none_or(|c| i < c) && x >= (i + 1) as f64 * run_m {
                    i += 1;
                }
                self.stair_tread(i, *rise_m, *run_m, *count)
            }
            Ground::Table(rows) => {
                let n = rows.partition_point(|&(rx, _)| rx <= x);
                self.table_tread(n, rows)
            }
        }
    }

    /// The tread after `t` (`None` after the last).
    pub fn next_tread(&self, t: &Tread) -> Option<Tread> {
        match self {
            Ground::Stairs {
                rise_m,
                run_m,
                count,
            } => {
                let i = t.index + 1;
                count
                    .is_none_or(|c| i <= c)
                    .then(|| self.stair_tread(i, *rise_m, *run_m, *count))
            }
            Ground::Table(rows) => {
                (t.index < rows.len()).then(|| self.table_tread(t.index + 1, rows))
            }
        }
    }

    /// The ground height at `x`, m.
    pub fn height_at(&self, x: f64) -> f64 {
        self.tread_at(x).height_m
    }

    fn stair_tread(&self, i: usize, rise_m: f64, run_m: f64, count: Option<usize>) -> Tread {
        Tread {
            index: i,
            start_m: if i == 0 {
                f64::NEG_INFINITY
            } else {
                i as f64 * run_m
            },
            end_m: if count.is_some_and(|c| i >= c) {
                f64::INFINITY
            } else {
                (i + 1) as f64 * run_m
            },
            height_m: i as f64 * rise_m,
        }
    }

    /// Tread `n`: the ground before row 0 for `n = 0`, else row `n - 1`'s.
    fn table_tread(&self, n: usize, rows: &[(f64, f64)]) -> Tread {
        Tread {
            index: n,
            start_m: if n == 0 {
                f64::NEG_INFINITY
            } else {
                rows[n - 1].0
            },
            end_m: rows.get(n).map_or(f64::INFINITY, |r| r.0),
            height_m: if n == 0 { 0.0 } else { rows[n - 1].1 },
        }
    }
}

/// A touch-down found on a ground profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landing {
    /// The flight to it (its rise the tread's height above the take-off's ground).
    pub flight: Flight,
    /// The tread it lands on.
    pub tread: Tread,
    /// The foot's world `x`, m: the take-off foot's plus the step length.
    pub foot_x_m: f64,
    /// No tread was consistent, and the upper one won: the foot lies short of the riser that
    /// begins this tread (it lands on the riser's edge, module docs).
    pub on_edge: bool,
}

/// Why no touch-down was found: the flight's error at the tread it could not reach.
#[derive(Clone, Debug, PartialEq)]
pub struct NoLanding {
    /// The flight's error (`no-touch-down`: the COM never comes down to that tread's height).
    pub error: FlightError,
    /// That tread's height above the take-off's ground, m.
    pub rise_m: f64,
}

/// The touch-down after the take-off `to` of a stance whose foot stands at world `foot_x_m`
/// on ground `ground_m`, the next attack angle `theta0` (docs/model.md "Terrain by the foot's
/// position"): the treads from the one under the foot at the start of the falling branch are
/// tried in order along `x`; tread `j` at height `H_j` gives the flight
/// [`flight::from_takeoff`] over the rise `H_j - ground_m`, whose foot lies at
/// `foot_x_m + L`; the first tread on which that foot lies is the touch-down. A foot short of
/// its tread's start (possible only going up, after the lower tread's foot passed the riser)
/// lands on the edge. A tread whose height the COM never comes down to is a [`NoLanding`].
pub fn land(
    ground: &Ground,
    to: &TakeOff,
    foot_x_m: f64,
    ground_m: f64,
    theta0: f64,
    model: &Model,
) -> Result<Landing, NoLanding> {
    // The falling branch begins at the apex (or at take-off when already falling).
    let t_fall = (to.vy / model.gravity).max(0.0);
    let reach = model.leg_length * theta0.sin();
    let mut tread = ground.tread_at(foot_x_m + to.x + to.vx * t_fall + reach);
    let mut first = true;
    loop {
        let rise = tread.height_m - ground_m;
        let flight = flight::from_takeoff(to, theta0, rise, model).map_err(|error| NoLanding {
            error,
            rise_m: rise,
        })?;
        let foot = foot_x_m + flight.step_length_m;
        // Short of its start (an edge) or within the tread; on the first tread the foot cannot
        // be short of it but by rounding (it is past it at the start of the falling branch).
        if foot < tread.end_m {
            return Ok(Landing {
                flight,
                tread,
                foot_x_m: foot,
                on_edge: !first && foot < tread.start_m,
            });
        }
        match ground.next_tread(&tread) {
            Some(t) => tread = t,
            // The last tread ends at +inf, so `foot < end` held there.
            None => {
                return Err(NoLanding {
                    error: FlightError::NonFinite,
                    rise_m: rise,
                });
            }
        }
        first = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stair_treads_and_their_risers() {
        let g = Ground::stairs(0.1, 0.3, Some(3)).unwrap();
        // Behind the first foot and up to the first riser: 0.
        assert_eq!(g.height_at(-5.0), 0.0);
        assert_eq!(g.height_at(0.0), 0.0);
        assert_eq!(g.height_at(0.2999), 0.0);
        // A riser's x belongs to the tread that begins there.
        assert_eq!(g.height_at(0.3), 0.1);
        assert_eq!(g.height_at(3.0 * 0.3), 3.0 * 0.1);
        assert_eq!(g.height_at(0.6 - 1e-12), 0.1);
        // Level after the last riser.
        assert_eq!(g.height_at(100.0), 3.0 * 0.1);
        let t = g.tread_at(0.45);
        assert_eq!((t.index, t.start_m, t.end_m), (1, 0.3, 0.6));
        let last = g.tread_at(5.0);
        assert_eq!((last.index, last.end_m), (3, f64::INFINITY));
        assert_eq!(g.next_tread(&last), None);
        let down = Ground::stairs(-0.05, 0.25, None).unwrap();
        assert_eq!(down.height_at(10.0 * 0.25 + 1e-9), 10.0 * -0.05);
        assert!(Ground::stairs(0.1, 0.0, None).is_err());
        assert!(Ground::stairs(f64::NAN, 0.3, None).is_err());
        assert!(Ground::stairs(0.1, 0.3, Some(0)).is_err());
    }

    #[test]
    fn table_treads_and_refusals() {
        let g = Ground::table(vec![(-1.0, 0.0), (0.5, 0.2), (1.0, -0.1)]).unwrap();
        assert_eq!(g.height_at(-3.0), 0.0);
        assert_eq!(g.height_at(0.49), 0.0);
        assert_eq!(g.height_at(0.5), 0.2);
        assert_eq!(g.height_at(7.0), -0.1);
        assert_eq!(
            Ground::table(vec![(0.5, 0.2), (0.5, 0.3)]),
            Err(TerrainError::Row {
                row: 1,
                message: "x_m = 0.5 m is not after the previous row's 0.5 m (rows sorted by x, each x once)".into()
            })
        );
        assert!(matches!(
            Ground::table(vec![(-0.5, 0.2)]),
            Err(TerrainError::Row { row: 0, .. })
        ));
        assert!(matches!(
            Ground::table(vec![(0.1, 0.0), (0.2, f64::INFINITY)]),
            Err(TerrainError::Row { row: 1, .. })
        ));
        assert_eq!(Ground::table(vec![]), Err(TerrainError::Empty));
    }

    /// The first tread hit, by marching the foot along the falling branch in small time steps:
    /// the first `t` at which the leg's tip, `r0 cos(theta0)` below the COM, is at or below the
    /// tread's height while the foot is over that tread.
    fn marched(g: &Ground, to: &TakeOff, theta0: f64, model: &Model) -> (usize, f64) {
        let (r0, gr) = (model.leg_length, model.gravity);
        let mut t = (to.vy / gr).max(0.0);
        loop {
            let (x, y) = to.position_at(t, model);
            let foot = x + r0 * theta0.sin();
            let tip = y - r0 * theta0.cos();
            let tread = g.tread_at(foot);
            if tip <= tread.height_m {
                return (tread.index, foot);
            }
            t += 1e-6;
        }
    }

    #[test]
    fn landing_on_the_first_consistent_tread() {
        let model = Model::PAPER;
        let theta0 = 0.31f64;
        let to = TakeOff {
            t: 0.0,
            x: 0.28,
            y: 0.905,
            vx: 3.0,
            vy: 0.5,
        };
        // Stairs down: always a consistent tread, the upper one first; the march agrees.
        for run in [0.07, 0.2, 0.33, 0.5] {
            let g = Ground::stairs(-0.04, run, None).unwrap();
            let l = land(&g, &to, 0.0, 0.0, theta0, &model).unwrap();
            assert!(!l.on_edge);
            assert!(l.tread.start_m <= l.foot_x_m && l.foot_x_m < l.tread.end_m);
            let (index, foot) = marched(&g, &to, theta0, &model);
            assert_eq!(index, l.tread.index, "run {run}");
            assert!((foot - l.foot_x_m).abs() < 1e-5, "run {run}");
            // The tread's height is the flight's touch-down height.
            let (_, y) = to.position_at(l.flight.time_s, &model);
            assert!((y - model.leg_length * theta0.cos() - l.tread.height_m).abs() < 1e-12);
        }
        // Stairs up: a consistent tread where the march finds the tip reaching the tread
        // inside it; otherwise the foot is short of the riser on the upper tread (an edge).
        let mut edges = 0;
        for k in 0..40 {
            let run = 0.3 + 0.01 * k as f64;
            let g = Ground::stairs(0.004, run, None).unwrap();
            let l = land(&g, &to, 0.0, 0.0, theta0, &model).unwrap();
            if l.on_edge {
                edges += 1;
                // The lower tread's own touch-down lies beyond the riser.
                let lower =
                    flight::from_takeoff(&to, theta0, l.tread.height_m - 0.004, &model).unwrap();
                assert!(lower.step_length_m >= l.tread.start_m, "run {run}");
                assert!(l.foot_x_m < l.tread.start_m);
            } else {
                assert!(l.tread.start_m <= l.foot_x_m && l.foot_x_m < l.tread.end_m);
                let (index, foot) = marched(&g, &to, theta0, &model);
                assert_eq!(index, l.tread.index, "run {run}");
                assert!((foot - l.foot_x_m).abs() < 1e-5, "run {run}");
            }
        }
        assert!(edges > 0 && edges < 40, "{edges}");
        // A riser higher than the apex: no touch-down at that tread.
        let wall = Ground::table(vec![(0.5, 0.3)]).unwrap();
        let e = land(&wall, &to, 0.0, 0.0, theta0, &model).unwrap_err();
        assert_eq!(e.rise_m, 0.3);
        assert!(matches!(e.error, FlightError::NoTouchDown { .. }));
    }

    #[test]
    fn level_stairs_land_as_level_ground() {
        let model = Model::PAPER;
        let to = TakeOff {
            t: 0.0,
            x: 0.29,
            y: 0.904,
            vx: 3.0,
            vy: 0.5,
        };
        let level = flight::from_takeoff(&to, 0.31, 0.0, &model).unwrap();
        let g = Ground::stairs(0.0, 0.1, None).unwrap();
        let l = land(&g, &to, 1.5, 0.0, 0.31, &model).unwrap();
        assert_eq!(l.flight, level);
        assert_eq!(l.foot_x_m, 1.5 + level.step_length_m);
    }
}
