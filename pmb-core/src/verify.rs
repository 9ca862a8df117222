//! The pipeline's proof (docs/model.md "Verification"): the planned leg force as a function of
//! time, `F(t)` (the family's force at the stance's dense-output state), drives the polar
//! forward dynamics (docs/model.md "Equations of motion in stance")
//!
//! ```text
//! rdd = r thetad^2 + F/m - g cos(theta),   thetadd = (g sin(theta) - 2 rd thetad) / r
//! ```
//!
//! from the touch-down state in polar form (docs/model.md "Touch-down") over the stance time. The
//! reported error is the largest distance between the simulated COM `(r sin θ, r cos θ)` and
//! the planned one `(x(t), p(x(t)))`, checked at every forward step end and
//! [`CHECKS_PER_STEP`]` - 1` interpolated points inside every step.

//!
//! A leaf of the planners (docs/design.md "Layers"): the time planner (`Stance::verify` in
//! `stance`) and the spectral one (`SpectralStance::verify`) hand it their plan as a function
//! of time and map its integrator failure into their own error.

use crate::integrate::{EventSpec, IntegrateError, RungeKutta, Stats, Tolerance};
use crate::model::{Model, TouchDown};
use nalgebra::SVector;

/// Check points per forward step (the step end and evenly spaced interior points).
pub const CHECKS_PER_STEP: usize = 4;

/// The outcome of a verification.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verification {
    /// Largest distance between simulated and planned COM over the stance, m.
    pub max_error_m: f64,
    /// When it occurs, s.
    pub at_t_s: f64,
    /// Number of points compared.
    pub checks: usize,
    /// The forward integration's work counters.
    pub stats: Stats,
}

/// The touch-down state in polar form `[r, theta, rd, thetad]` (docs/model.md "Touch-down").
pub fn polar_touchdown(td: &TouchDown) -> SVector<f64, 4> {
    let r0 = td.x0.hypot(td.y0);
    SVector::<f64, 4>::new(
        r0,
        td.x0.atan2(td.y0),
        (td.x0 * td.vx0 + td.y0 * td.vy0) / r0,
        (td.y0 * td.vx0 - td.x0 * td.vy0) / (r0 * r0),
    )
}

/// The planned COM and leg force at one stance time (whatever planner produced them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Planned {
    pub x: f64,
    pub y: f64,
    pub force: f64,
}

/// The replay shared by both planners: `planned(t)` gives the planned COM and force. Fails
/// only when the forward integration does.
pub(crate) fn replay(
    forward: &mut RungeKutta<4>,
    td: &TouchDown,
    m: &Model,
    rtol: f64,
    t_end: f64,
    planned: impl Fn(f64) -> Planned,
) -> Result<Verification, IntegrateError> {
    let (g, mass) = (m.gravity, m.mass);
    let rhs = |t: f64, s: &SVector<f64, 4>| {
        let (r, th, rd, thd) = (s[0], s[1], s[2], s[3]);
        SVector::<f64, 4>::new(
            rd,
            thd,
            r * thd * thd + planned(t).force / mass - g * th.cos(),
            (g * th.sin() - 2.0 * rd * thd) / r,
        )
    };
    let no_events = |_: f64, _: &SVector<f64, 4>| -> [f64; 0] { [] };
    let specs: [EventSpec; 0] = [];
    forward.solve(
        Tolerance::new(rtol),
        rhs,
        0.0,
        polar_touchdown(td),
        t_end,
        no_events,
        &specs,
    )?;
    let sim = forward.dense();
    let mut worst = (0.0f64, 0.0f64);
    let mut checks = 0usize;
    let mut check = |t: f64, s: &SVector<f64, 4>| {
        let p = planned(t);
        let (sx, sy) = (s[0] * s[1].sin(), s[0] * s[1].cos());
        let e = (sx - p.x).hypot(sy - p.y);
        checks += 1;
        // NaN counts as the worst possible error.
        if e.is_nan() || e > worst.0 {
            worst = (if e.is_nan() { f64::INFINITY } else { e }, t);
        }
    };
    for step in sim.steps {
        let span = step.t1() - step.t0;
        for k in 1..=CHECKS_PER_STEP {
            let t = if k == CHECKS_PER_STEP {
                step.t1()
            } else {
                step.t0 + span * (k as f64 / CHECKS_PER_STEP as f64)
            };
            check(t, &step.eval(t));
        }
    }
    Ok(Verification {
        max_error_m: worst.0,
        at_t_s: worst.1,
        checks,
        stats: forward.stats(),
    })
}

#[cfg(test)]
mod tests {
    use crate::handwritten::{HandCircle, HandTunedQuartic};
    use crate::model::Family;
    use crate::stance::{StanceOptions, Workspace, plan_stance};
    use crate::test_support::reference;

    fn verify<F: Family>(perturb_vx0: f64) -> super::Verification {
        let (td, model) = reference();
        let fam = F::fit(&td, &model, &[]).unwrap();
        let mut ws = Workspace::new();
        let mut st = plan_stance(&fam, &td, &model, &StanceOptions::default(), &mut ws).unwrap();
        st.td.vx0 += perturb_vx0;
        st.verify().unwrap()
    }

    #[test]
    fn forward_dynamics_follow_the_planned_path() {
        for v in [verify::<HandTunedQuartic>(0.0), verify::<HandCircle>(0.0)] {
            assert!(v.max_error_m <= 1e-6, "{v:?}");
            assert!(v.checks > 100, "{v:?}");
        }
    }

    #[test]
    fn a_wrong_initial_state_is_detected() {
        // 1 mm/s off at touch-down drifts ~0.1 mm over the stance.
        let v = verify::<HandTunedQuartic>(1e-3);
        assert!(v.max_error_m > 1e-5, "{v:?}");
    }
}
