//! docs/model.md "What the paper reports (Table 1)" within its stated tolerances, from the
//! macro-generated families, plus the closed forms that need no integrator.

use super::{PMB_FAMILIES, reference, rel};
use pmb::catalog::FamilyName;
use pmb::paper::TABLE1;
use pmb_core::Family;
use pmb_core::metrics::symmetric_work_closed_form;
use pmb_core::stance::{StanceOptions, Workspace, plan_stance};
use pmb_core::{Model, TouchDown};
use pmb_generated::{Circle, FreeSextic, Quadratic, Quartic, Sextic, TunedQuartic};

#[test]
fn table1_forces_times_and_cot_match_the_paper() {
    let (td, model, opts) = reference();
    assert!(
        (td.theta0.to_degrees() - 17.83).abs() < 0.005,
        "SLIP periodic attack angle {} deg",
        td.theta0.to_degrees()
    );
    let mut ws = Workspace::new();
    let rows = pmb::studies::paper::table1(&td, &model, &opts, &mut ws).unwrap();
    assert_eq!(rows.len(), TABLE1.len());
    for (g, p) in rows.iter().zip(TABLE1.iter()) {
        let name = p.family.as_str();
        assert_eq!(g.family, name);
        // Forces and stance times within 0.5% (docs/model.md "Notes on matching it").
        if p.start_force_n == 0.0 {
            assert!(
                g.start_force_n.abs() < 1e-6 * model.weight(),
                "{name}: start force {} N",
                g.start_force_n
            );
        } else {
            assert!(
                rel(g.start_force_n, p.start_force_n) < 5e-3,
                "{name}: start force {} vs {}",
                g.start_force_n,
                p.start_force_n
            );
        }
        let second = if p.force_is_max() {
            g.max_force_n
        } else {
            g.mid_force_n
        };
        assert!(
            rel(second, p.mid_force_n) < 5e-3,
            "{name}: force {second} vs {}",
            p.mid_force_n
        );
        assert!(
            rel(g.stance_time_s, p.stance_time_s) < 5e-3,
            "{name}: stance time {} vs {}",
            g.stance_time_s,
            p.stance_time_s
        );
        // COT to 0.1% for the four rows whose force starts above zero.
        if p.start_force_n > 0.0 {
            assert!(
                rel(g.cot, p.cot) < 1e-3,
                "{name}: COT {} vs {}",
                g.cot,
                p.cot
            );
        }
        // Every PMB row is verified against forward dynamics.
        if p.family != FamilyName::Slip {
            let e = g.verification_error_m.expect("PMB gaits are verified");
            assert!(e <= 1e-6, "{name}: verification error {e} m");
        }
        // Impulses over a periodic step: vertical m g (T + tf), horizontal 0.
        let vertical = model.weight() * (g.stance_time_s + g.flight_time_s);
        assert!(
            rel(g.vertical_impulse_ns, vertical) < 1e-8,
            "{name}: vertical impulse {} vs {vertical}",
            g.vertical_impulse_ns
        );
        assert!(
            g.horizontal_impulse_ns.abs() < 1e-8 * vertical,
            "{name}: horizontal impulse {}",
            g.horizontal_impulse_ns
        );
        assert!(g.periodic, "{name} is symmetric");
    }
    // The free sextic's optimum is a double hump near the paper's 1092.4 N.
    let fs = &rows[5];
    assert_eq!(fs.family, "free-sextic");
    assert!(fs.params[0].1 < 0.0, "a = {}", fs.params[0].1);
}

/// `W = 2 (E0 - Emid)` for a symmetric path with F >= 0 (docs/model.md "Flight, step and cost of transport").
fn work_matches_energy_closed_form<F: Family>(td: &TouchDown, model: &Model, params: &[f64]) {
    let fam = F::fit(td, model, params).unwrap();
    let mut ws = Workspace::new();
    let mut stance = plan_stance(&fam, td, model, &StanceOptions::default(), &mut ws).unwrap();
    let m = stance.metrics();
    let closed = symmetric_work_closed_form(m.energy_start_j, m.energy_mid_j);
    assert!(
        rel(m.work_j, closed) < 1e-8,
        "{}: W {} J vs 2 (E0 - Emid) {} J",
        F::NAME,
        m.work_j,
        closed
    );
}

#[test]
fn work_equals_the_closed_forms_for_every_row() {
    let (td, model, opts) = reference();
    work_matches_energy_closed_form::<Circle>(&td, &model, &[]);
    work_matches_energy_closed_form::<Quadratic>(&td, &model, &[]);
    work_matches_energy_closed_form::<Quartic>(&td, &model, &[]);
    work_matches_energy_closed_form::<Sextic>(&td, &model, &[]);
    work_matches_energy_closed_form::<TunedQuartic>(&td, &model, &[]);
    for a in [-20.0, -12.24, 0.0, 5.0] {
        work_matches_energy_closed_form::<FreeSextic>(&td, &model, &[a]);
    }
    // Force-actuated SLIP: the spring's energy in and out, W = Fmax^2 / K.
    let slip = pmb_core::gait::slip_gait(&td, &model, &opts).unwrap();
    let closed = slip.max_force_n.powi(2) / model.stiffness;
    assert!(
        rel(slip.work_j, closed) < 1e-8,
        "SLIP W {} J vs Fmax^2/K {closed} J",
        slip.work_j
    );
    // The COT definition then sits 2.4% above the paper's printed SLIP value (docs/model.md).
    assert!((slip.cot - 0.2480).abs() < 5e-4, "SLIP COT {}", slip.cot);
}

#[test]
fn every_family_is_verified_off_the_reference_touchdown() {
    let model = Model::PAPER;
    let opts = pmb_core::gait::GaitOptions::new(1e-10);
    let mut ws = Workspace::new();
    let mut verified = 0;
    for (theta_deg, vx, vy) in [(12.0, 2.5, -0.3), (20.0, 3.5, -0.8), (25.0, 4.0, -1.0)] {
        let td = TouchDown::new(f64::to_radians(theta_deg), vx, vy, &model).unwrap();
        for fam in PMB_FAMILIES {
            let (_, defaults) = fam.params();
            match fam.gait(&td, &model, defaults, &opts, &mut ws) {
                Ok(g) => {
                    let e = g.verification_error_m.unwrap();
                    assert!(e <= 1e-6, "{} at {theta_deg} deg: {e} m", fam.as_str());
                    verified += 1;
                }
                // Infeasible is an honest answer for some families here; it must say why.
                Err(e) => assert!(!e.kind().is_empty() && !e.to_string().contains("NaN")),
            }
        }
    }
    assert!(verified >= 12, "only {verified} of 18 gaits were feasible");
}
