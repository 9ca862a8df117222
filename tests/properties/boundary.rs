//! NaN and infinities at the library's boundary: refused with an error of the right domain.

use pmb::catalog::FamilyName;
use pmb::flight::{FlightError, from_takeoff};
use pmb::gait::{GaitError, GaitOptions, pmb_gait, slip_gait};
use pmb::optimize::{brent_root, minimize_bounded};
use pmb::slip::{SlipError, periodic_attack_angle, slip_stance};
use pmb::stance::{StanceError, StanceOptions, Workspace, plan_stance};
use pmb::studies::range::{Bracket, Grid};
use pmb::{Family, FitError, Model, TouchDown, TouchDownError};
use pmb_generated::{Circle, FreeSextic, Quartic, TunedQuartic};

const BAD: [f64; 3] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

fn reference() -> (TouchDown, Model) {
    let model = Model::PAPER;
    (
        TouchDown::new(17.83f64.to_radians(), 3.0, -0.5, &model).unwrap(),
        model,
    )
}

/// The touch-down with one field replaced (its fields are public, so a caller can do this).
fn with_field(td: &TouchDown, i: usize, v: f64) -> TouchDown {
    let mut t = *td;
    match i {
        0 => t.theta0 = v,
        1 => t.x0 = v,
        2 => t.y0 = v,
        3 => t.vx0 = v,
        _ => t.vy0 = v,
    }
    t
}

fn with_model(m: &Model, i: usize, v: f64) -> Model {
    let mut m = *m;
    match i {
        0 => m.mass = v,
        1 => m.leg_length = v,
        2 => m.stiffness = v,
        _ => m.gravity = v,
    }
    m
}

#[test]
fn touchdown_and_model_refuse_non_finite_numbers() {
    let model = Model::PAPER;
    for v in BAD {
        assert!(matches!(
            TouchDown::new(v, 3.0, -0.5, &model),
            Err(TouchDownError::AttackAngle { .. })
        ));
        assert!(matches!(
            TouchDown::new(0.3, v, -0.5, &model),
            Err(TouchDownError::HorizontalVelocity { .. })
        ));
        assert!(matches!(
            TouchDown::new(0.3, 3.0, v, &model),
            Err(TouchDownError::VerticalVelocity { .. })
        ));
        assert!(matches!(
            TouchDown::from_speed(0.3, v, 0.1, &model),
            Err(TouchDownError::Speed { .. })
        ));
        assert!(matches!(
            TouchDown::from_speed(0.3, 3.0, v, &model),
            Err(TouchDownError::VelocityAngle { .. })
        ));
        for i in 0..4 {
            let m = with_model(&model, i, v);
            assert!(m.validate().is_err(), "{m:?}");
            assert!(matches!(
                TouchDown::new(0.3, 3.0, -0.5, &m),
                Err(TouchDownError::Model(_))
            ));
        }
    }
    for i in 0..4 {
        assert!(with_model(&model, i, 0.0).validate().is_err());
        assert!(with_model(&model, i, -1.0).validate().is_err());
    }
}

#[test]
fn fits_refuse_non_finite_parameters() {
    let (td, model) = reference();
    for v in BAD {
        let e = FreeSextic::fit(&td, &model, &[v]).unwrap_err();
        assert!(
            matches!(e, FitError::NonFiniteParam { name: "a", .. }),
            "{e:?}"
        );
        assert!(!e.to_string().is_empty());
    }
    assert!(matches!(
        FreeSextic::fit(&td, &model, &[]),
        Err(FitError::ParamCount { .. })
    ));
    assert!(matches!(
        Quartic::fit(&td, &model, &[1.0]),
        Err(FitError::ParamCount { .. })
    ));
    // A touch-down with a NaN in its state: no family fits it (an error, not NaN
    // coefficients). (`theta0` itself is redundant with `x0, y0` for the fit; the gait
    // refuses it, see `gaits_refuse_non_finite_inputs`.)
    for i in 1..5 {
        let bad = with_field(&td, i, f64::NAN);
        assert!(Quartic::fit(&bad, &model, &[]).is_err(), "field {i}");
        assert!(TunedQuartic::fit(&bad, &model, &[]).is_err(), "field {i}");
        assert!(Circle::fit(&bad, &model, &[]).is_err(), "field {i}");
    }
}

#[test]
fn stances_refuse_non_finite_inputs() {
    let (td, model) = reference();
    let fam = Quartic::fit(&td, &model, &[]).unwrap();
    let opts = StanceOptions::default();
    let mut ws = Workspace::new();
    for v in BAD {
        for i in 0..5 {
            let bad = with_field(&td, i, v);
            let e = plan_stance(&fam, &bad, &model, &opts, &mut ws).unwrap_err();
            assert!(matches!(e, StanceError::InvalidInput { .. }), "{e:?}");
            assert_eq!(e.kind(), "invalid-input");
            let e = slip_stance(&bad, &model, &opts, &mut ws).unwrap_err();
            assert!(matches!(e, SlipError::InvalidInput { .. }), "{e:?}");
        }
        for i in 0..4 {
            let m = with_model(&model, i, v);
            let e = plan_stance(&fam, &td, &m, &opts, &mut ws).unwrap_err();
            assert_eq!(e.kind(), "invalid-input", "{e:?}");
            let e = slip_stance(&td, &m, &opts, &mut ws).unwrap_err();
            assert_eq!(e.kind(), "invalid-input", "{e:?}");
        }
        for o in [
            StanceOptions { rtol: v, ..opts },
            StanceOptions {
                max_time_s: v,
                ..opts
            },
        ] {
            let e = plan_stance(&fam, &td, &model, &o, &mut ws).unwrap_err();
            assert_eq!(e.kind(), "invalid-input", "{e:?}");
            let e = slip_stance(&td, &model, &o, &mut ws).unwrap_err();
            assert_eq!(e.kind(), "invalid-input", "{e:?}");
        }
    }
    for rtol in [0.0, -1e-10, 1.0] {
        let o = StanceOptions { rtol, ..opts };
        assert!(plan_stance(&fam, &td, &model, &o, &mut ws).is_err());
    }
}

#[test]
fn the_periodic_angle_refuses_bad_input_instead_of_finding_no_gait() {
    let model = Model::PAPER;
    let opts = StanceOptions::default();
    for v in BAD {
        for (vx, vy) in [(v, -0.5), (3.0, v)] {
            let e = periodic_attack_angle(vx, vy, &model, &opts).unwrap_err();
            assert!(matches!(e, SlipError::InvalidInput { .. }), "{e:?}");
        }
        for i in 0..4 {
            let e = periodic_attack_angle(3.0, -0.5, &with_model(&model, i, v), &opts).unwrap_err();
            assert!(matches!(e, SlipError::InvalidInput { .. }), "{e:?}");
        }
        let o = StanceOptions { rtol: v, ..opts };
        let e = periodic_attack_angle(3.0, -0.5, &model, &o).unwrap_err();
        assert!(matches!(e, SlipError::InvalidInput { .. }), "{e:?}");
    }
    for (vx, vy) in [(0.0, -0.5), (-3.0, -0.5), (3.0, 0.5)] {
        let e = periodic_attack_angle(vx, vy, &model, &opts).unwrap_err();
        assert!(matches!(e, SlipError::InvalidInput { .. }), "{e:?}");
    }
}

#[test]
fn gaits_refuse_non_finite_inputs() {
    let (td, model) = reference();
    let opts = GaitOptions::new(1e-10);
    let mut ws = Workspace::new();
    for v in BAD {
        for i in 0..5 {
            let bad = with_field(&td, i, v);
            let e = pmb_gait::<TunedQuartic>(&bad, &model, &[], &opts, &mut ws).unwrap_err();
            assert_eq!(e.kind(), "invalid-input", "{e:?}");
            let e = slip_gait(&bad, &model, &opts).unwrap_err();
            assert_eq!(e.kind(), "invalid-input", "{e:?}");
        }
        let e = pmb_gait::<FreeSextic>(&td, &model, &[v], &opts, &mut ws).unwrap_err();
        assert!(
            matches!(e, GaitError::Fit(FitError::NonFiniteParam { .. })),
            "{e:?}"
        );
        for fam in FamilyName::ALL {
            let (_, defaults) = fam.params();
            let bad = with_field(&td, 3, v);
            let e = fam
                .gait(&bad, &model, defaults, &opts, &mut ws)
                .unwrap_err();
            assert!(e.t_s().is_none_or(f64::is_finite), "{fam:?}: {e:?}");
        }
        let o = GaitOptions::new(v);
        let e = pmb_gait::<Quartic>(&td, &model, &[], &o, &mut ws).unwrap_err();
        assert_eq!(e.kind(), "invalid-input", "{e:?}");
    }
}

#[test]
fn flight_optimisers_and_ranges_refuse_non_finite_inputs() {
    let (td, model) = reference();
    let mut ws = Workspace::new();
    let fam = Quartic::fit(&td, &model, &[]).unwrap();
    let to = plan_stance(&fam, &td, &model, &StanceOptions::default(), &mut ws)
        .unwrap()
        .takeoff();
    for v in BAD {
        let mut bad = to;
        bad.vy = v;
        assert!(matches!(
            from_takeoff(&bad, td.theta0, 0.0, &model),
            Err(FlightError::NonFinite)
        ));
        assert!(brent_root(|x| x - 0.5, v, 1.0, 1e-12).is_err());
        assert!(brent_root(|x| x - 0.5, 0.0, 1.0, v).is_err());
        assert!(minimize_bounded(|x| (x - 0.5).powi(2), 0.0, v, 1e-9).is_err());
        assert!(minimize_bounded(|x| (x - 0.5).powi(2), 0.0, 1.0, v).is_err());
        // An objective that is NaN everywhere: an error, not a NaN minimum or root.
        assert!(brent_root(|_| f64::NAN, 0.0, 1.0, 1e-12).is_err());
        assert!(
            minimize_bounded(|_| f64::NAN, 0.0, 1.0, 1e-9)
                .map(|m| m.x.is_finite() && m.f.is_finite())
                .unwrap_or(true)
        );
        assert!(Grid::new(v, 1.0, 0.1).is_err());
        assert!(Grid::new(0.0, v, 0.1).is_err());
        assert!(Grid::new(0.0, 1.0, v).is_err());
        assert!(Bracket::new(v, 1.0).is_err());
        assert!(Bracket::new(0.0, v).is_err());
    }
    assert!(brent_root(|x| x - 0.5, 0.0, 1.0, 0.0).is_err());
    assert!(minimize_bounded(|x| x * x, 1.0, 1.0, 1e-9).is_err());
}
