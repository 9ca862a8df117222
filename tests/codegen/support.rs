//! Shared pieces of the codegen tests: the reference touch-down, the interpreter of a
//! family's declaration, and an agreement meter that keeps the worst difference it saw.

use pmb_codegen::runtime::{RuntimeFamily, RuntimeTouchDown};
use pmb_core::{Model, TouchDown};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// The paper's reference touch-down: theta0 = 17.83 deg, vx0 = 3, vy0 = -0.5 m/s.
pub fn reference() -> (TouchDown, Model) {
    let model = Model::PAPER;
    let td = TouchDown::new(17.83f64.to_radians(), 3.0, -0.5, &model).expect("valid touch-down");
    (td, model)
}

/// A few other touch-downs (attack angle deg, vx0, vy0).
pub fn others() -> Vec<TouchDown> {
    let model = Model::PAPER;
    [
        (10.0, 2.0, -0.3),
        (25.0, 4.0, -1.0),
        (30.0, 1.5, -0.2),
        (15.0, 5.0, -1.4),
    ]
    .into_iter()
    .map(|(deg, vx0, vy0)| {
        TouchDown::new(f64::to_radians(deg), vx0, vy0, &model).expect("valid touch-down")
    })
    .collect()
}

pub fn rt_td(td: &TouchDown) -> RuntimeTouchDown {
    RuntimeTouchDown {
        x0: td.x0,
        y0: td.y0,
        vx0: td.vx0,
        vy0: td.vy0,
    }
}

/// The interpreter of the declaration in `generated/src/<module>.rs`.
pub fn runtime(module: &str) -> RuntimeFamily {
    RuntimeFamily::from_tokens(super::snapshots::declaration_tokens(module))
        .unwrap_or_else(|e| panic!("{module}: {e}"))
}

/// A deterministic proptest runner with `cases` cases and no persistence files.
pub fn runner(cases: u32) -> TestRunner {
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
}

/// Keeps the worst relative difference `|a - b| / max(|a|, |b|, floor)` seen.
#[derive(Debug)]
pub struct Agreement {
    pub what: &'static str,
    pub tol: f64,
    pub worst: f64,
    pub worst_at: String,
}

impl Agreement {
    pub fn new(what: &'static str, tol: f64) -> Self {
        Agreement {
            what,
            tol,
            worst: 0.0,
            worst_at: String::new(),
        }
    }

    /// Records one comparison; `Err` when it is over the tolerance (or not finite).
    pub fn check(&mut self, quantity: &str, a: f64, b: f64, floor: f64) -> Result<(), String> {
        let rel = (a - b).abs() / a.abs().max(b.abs()).max(floor);
        let rel = if rel.is_nan() { f64::INFINITY } else { rel };
        if rel > self.worst {
            self.worst = rel;
            self.worst_at = quantity.to_string();
        }
        if rel <= self.tol {
            Ok(())
        } else {
            Err(format!(
                "{}: {quantity}: {a:e} vs {b:e} (relative difference {rel:e} > {:e})",
                self.what, self.tol
            ))
        }
    }

    pub fn report(&self) -> String {
        format!(
            "{}: worst relative difference {:.2e} ({}), tolerance {:e}",
            self.what, self.worst, self.worst_at, self.tol
        )
    }
}
