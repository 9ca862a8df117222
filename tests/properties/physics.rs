//! Physics on random feasible touch-downs (attack angle 8..28 deg, vx0 2..4.5 m/s, vy0
//! -1.2..-0.1 m/s): verification, SLIP energy conservation, the PMB's work-energy identity.
//! Infeasible draws are skipped but counted: a property that holds on no gait proves nothing.

use std::cell::RefCell;

use pmb::slip::slip_stance;
use pmb::stance::{Sampling, StanceOptions, Workspace, plan_stance};
use pmb::{Family, Model, TouchDown};
use pmb_generated::{Circle, FreeSextic, Quadratic, Quartic, Sextic, TunedQuartic};
use proptest::prelude::*;

use super::runner;

const CASES: u32 = 48;
const RTOL: f64 = 1e-10;
/// docs/model.md "Verification": the simulated COM follows the planned path to 1e-6 m.
const VERIFY_TOL_M: f64 = 1e-6;
/// Total SLIP energy conserved to this fraction of its touch-down value.
const SLIP_ENERGY_TOL: f64 = 1e-9;
/// `Ws(t) = E(t) - E(0)` to this fraction of the touch-down kinetic energy.
const WORK_ENERGY_TOL: f64 = 1e-8;
/// Times sampled per stance for the energy identities.
const SAMPLES: usize = 64;

fn touchdowns() -> impl Strategy<Value = (f64, f64, f64)> {
    (8.0f64..28.0, 2.0f64..4.5, -1.2f64..-0.1)
}

fn opts() -> StanceOptions {
    StanceOptions {
        rtol: RTOL,
        ..StanceOptions::default()
    }
}

/// Worst values and feasible counts, reported when the test runs with `--nocapture`.
#[derive(Debug, Default)]
struct Tally {
    feasible: usize,
    worst: f64,
    worst_at: String,
}

impl Tally {
    fn record(&mut self, value: f64, at: String) {
        self.feasible += 1;
        if value > self.worst {
            self.worst = value;
            self.worst_at = at;
        }
    }
}

/// Verification error of family `F` at this touch-down, `None` when the gait is infeasible.
fn verify_error<F: Family>(
    td: &TouchDown,
    model: &Model,
    params: &[f64],
    ws: &mut Workspace,
) -> Option<f64> {
    let fam = F::fit(td, model, params).ok()?;
    let mut stance = plan_stance(&fam, td, model, &opts(), ws).ok()?;
    let v = stance
        .verify()
        .unwrap_or_else(|e| panic!("{}: a planned stance fails to verify: {e}", F::NAME));
    Some(v.max_error_m)
}

/// Largest `|Ws(t) - (E(t) - E(0))| / KE(0)` over the stance, `None` when infeasible.
fn work_energy_gap<F: Family>(
    td: &TouchDown,
    model: &Model,
    params: &[f64],
    ws: &mut Workspace,
) -> Option<f64> {
    let fam = F::fit(td, model, params).ok()?;
    let stance = plan_stance(&fam, td, model, &opts(), ws).ok()?;
    let (m, g) = (model.mass, model.gravity);
    let energy = |y: f64, xd: f64, yd: f64| m * (xd * xd + yd * yd) / 2.0 + m * g * y;
    let p0 = stance.point(0.0);
    let e0 = energy(p0.y, p0.xd, p0.yd);
    let ke0 = m * (td.vx0 * td.vx0 + td.vy0 * td.vy0) / 2.0;
    let t_end = stance.stance_time_s();
    let dense = stance.dense();
    let mut worst: f64 = 0.0;
    for k in 0..=SAMPLES {
        // Irregular times (not only step ends), both ends included.
        let s = k as f64 / SAMPLES as f64;
        let t = t_end * (s + 0.37 * (s * (1.0 - s)) * (7.0 * s).sin()).clamp(0.0, 1.0);
        let p = stance.point(t);
        let ws_t = dense.eval(p.t)[3];
        let gap = (ws_t - (energy(p.y, p.xd, p.yd) - e0)).abs() / ke0;
        assert!(gap.is_finite(), "{}: gap at t = {t}", F::NAME);
        worst = worst.max(gap);
    }
    Some(worst)
}

fn touchdown(theta_deg: f64, vx0: f64, vy0: f64) -> TouchDown {
    TouchDown::new(theta_deg.to_radians(), vx0, vy0, &Model::PAPER).expect("valid by construction")
}

type Probe = fn(&TouchDown, &Model, &[f64], &mut Workspace) -> Option<f64>;

/// Runs `probe` for each paper family on random touch-downs; the free sextic's `a` is drawn
/// from [-30, 10]. Returns the tallies in the order of `FAMILIES`.
fn over_families(cases: u32, probes: &[(&'static str, Probe)], tol: f64) -> Vec<Tally> {
    let tallies = RefCell::new(
        (0..probes.len())
            .map(|_| Tally::default())
            .collect::<Vec<_>>(),
    );
    let ws = RefCell::new(Workspace::new());
    runner(cases)
        .run(&(touchdowns(), -30.0f64..10.0), |((th, vx, vy), a)| {
            let td = touchdown(th, vx, vy);
            let model = Model::PAPER;
            for (i, (name, probe)) in probes.iter().enumerate() {
                let params: &[f64] = if *name == "FreeSextic" { &[a] } else { &[] };
                if let Some(v) = probe(&td, &model, params, &mut ws.borrow_mut()) {
                    let at = format!("theta0 {th:.3} deg, vx0 {vx:.3}, vy0 {vy:.3}, a {a:.3}");
                    prop_assert!(v <= tol, "{name}: {v:e} > {tol:e} at {at}");
                    tallies.borrow_mut()[i].record(v, at);
                }
            }
            Ok(())
        })
        .unwrap();
    tallies.into_inner()
}

fn report(what: &str, probes: &[(&'static str, Probe)], tallies: &[Tally], cases: u32) {
    for ((name, _), t) in probes.iter().zip(tallies) {
        eprintln!(
            "{what} {name}: feasible {}/{cases}, worst {:.3e} at {}",
            t.feasible, t.worst, t.worst_at
        );
        // Enough feasible draws that the property was tested (the circle and the
        // two-coefficient paths are infeasible over part of this box).
        assert!(
            t.feasible * 4 >= cases as usize,
            "{what} {name}: only {} of {cases} draws feasible",
            t.feasible
        );
    }
}

fn families(w: bool) -> Vec<(&'static str, Probe)> {
    if w {
        vec![
            ("Circle", work_energy_gap::<Circle>),
            ("Quadratic", work_energy_gap::<Quadratic>),
            ("Quartic", work_energy_gap::<Quartic>),
            ("Sextic", work_energy_gap::<Sextic>),
            ("TunedQuartic", work_energy_gap::<TunedQuartic>),
            ("FreeSextic", work_energy_gap::<FreeSextic>),
        ]
    } else {
        vec![
            ("Circle", verify_error::<Circle>),
            ("Quadratic", verify_error::<Quadratic>),
            ("Quartic", verify_error::<Quartic>),
            ("Sextic", verify_error::<Sextic>),
            ("TunedQuartic", verify_error::<TunedQuartic>),
            ("FreeSextic", verify_error::<FreeSextic>),
        ]
    }
}

#[test]
fn every_family_verifies_to_a_micrometre_on_random_feasible_touchdowns() {
    let probes = families(false);
    let tallies = over_families(CASES, &probes, VERIFY_TOL_M);
    report("verification error (m)", &probes, &tallies, CASES);
}

#[test]
fn pmb_leg_work_equals_the_energy_change_at_every_time_in_stance() {
    let probes = families(true);
    let tallies = over_families(CASES, &probes, WORK_ENERGY_TOL);
    report("|Ws - dE| / KE0", &probes, &tallies, CASES);
}

#[test]
fn slip_conserves_total_energy_along_the_stance() {
    let tally = RefCell::new(Tally::default());
    let ws = RefCell::new(Workspace::new());
    let model = Model::PAPER;
    let (m, g, k, r0) = (model.mass, model.gravity, model.stiffness, model.leg_length);
    let total = |y: f64, xd: f64, yd: f64, r: f64| {
        m * (xd * xd + yd * yd) / 2.0 + m * g * y + k * (r0 - r).powi(2) / 2.0
    };
    runner(CASES)
        .run(&touchdowns(), |(th, vx, vy)| {
            let td = touchdown(th, vx, vy);
            let mut ws = ws.borrow_mut();
            let Ok(st) = slip_stance(&td, &model, &opts(), &mut ws) else {
                return Ok(());
            };
            let p0 = st.point(0.0);
            let e0 = total(p0.y, p0.xd, p0.yd, p0.r);
            let t_end = st.stance_time_s();
            let mut worst: f64 = 0.0;
            // The dense output between steps...
            for i in 0..=SAMPLES {
                let p = st.point(t_end * i as f64 / SAMPLES as f64);
                worst = worst.max((total(p.y, p.xd, p.yd, p.r) - e0).abs() / e0);
            }
            // ... and the series at the integrator's steps.
            for row in st.series(Sampling::Steps) {
                let r = row.x.hypot(row.y);
                worst = worst.max((total(row.y, row.xd, row.yd, r) - e0).abs() / e0);
            }
            let at = format!("theta0 {th:.3} deg, vx0 {vx:.3}, vy0 {vy:.3}");
            prop_assert!(
                worst <= SLIP_ENERGY_TOL,
                "SLIP energy drift {worst:e} at {at}"
            );
            tally.borrow_mut().record(worst, at);
            Ok(())
        })
        .unwrap();
    let t = tally.into_inner();
    eprintln!(
        "SLIP energy drift (relative): feasible {}/{CASES}, worst {:.3e} at {}",
        t.feasible, t.worst, t.worst_at
    );
    assert!(
        t.feasible * 2 >= CASES as usize,
        "only {} feasible",
        t.feasible
    );
}
