//! One measured, verified running step as a plain report (docs/model.md "Flight, step and cost of
//! transport", "Verification", "What the paper reports").

use crate::flight::{self, Flight, FlightError, TakeOff};
use crate::integrate::IntegrateError;
use crate::leg::{Leg, LegReport, leg_metrics};
use crate::metrics::{Profile, StanceMetrics, cost_of_transport};
use crate::model::{Family, FitError, FittedPath, Model, StanceEnd, TouchDown};
use crate::optimize::OptimizeError;
use crate::space::{Lateral, PlannedSpaceStance, SpaceError, SpaceReport, SpaceTouchDown};
use crate::stance::slip::{SlipError, periodic_tolerance, slip_stance};
pub use crate::stance::spectral::gradient::{Direction, GaitDerivative, KneeAt, NoGradient};
use crate::stance::spectral::{Fallback, SpectralStance, plan_spectral};
use crate::stance::{
    PlannedStance, Sampling, SeriesRow, StanceError, StanceOptions, Workspace, check_inputs,
    plan_stance,
};

/// Which planner solves a path family's stance (docs/model.md "The stance in x").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Planner {
    /// In x, spectrally ([`crate::stance::spectral`]); the time planner takes over where it
    /// cannot vouch for the answer (see [`Fallback`]).
    Spectral,
    /// In time with DOP853/DOPRI5 and events ([`crate::stance::plan_stance`]): the general
    /// method and the reference. SLIP always uses it.
    Time,
}

impl Planner {
    pub const ALL: [Planner; 2] = [Planner::Spectral, Planner::Time];

    pub fn as_str(self) -> &'static str {
        match self {
            Planner::Spectral => "spectral",
            Planner::Time => "time",
        }
    }

    pub fn parse(name: &str) -> Option<Planner> {
        Planner::ALL.into_iter().find(|p| p.as_str() == name)
    }
}

impl core::fmt::Display for Planner {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Accuracy, limits, and what to compute beyond the metrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitOptions {
    /// Integrator tolerance (relative and absolute) and time limit of the stance; the
    /// verification runs at the same tolerance.
    pub stance: StanceOptions,
    /// Replay the planned force through the forward dynamics (doubles the cost).
    pub verify: bool,
    /// Keep the stance time series in [`Gait::series`], sampled as given.
    pub series: Option<Sampling>,
    /// The stance planner for path families (SLIP always plans in time).
    pub planner: Planner,
    /// The attack angle of the next touch-down, rad, where the flight that completes the
    /// step lands (`None`: this touch-down's, as on a periodic run). A policy that changes
    /// the angle from step to step (deadbeat toward another gait, a transition) sets it, so
    /// the step's flight, length and cost of transport are those of the landing that occurs.
    pub next_theta0: Option<f64>,
    /// Whether a step whose flight cannot come down to the next touch-down is a failure
    /// (`true`, the default: sweeps, optimisers and many steps need the step's length and COT)
    /// or the stance is reported with the landing's numbers NaN and [`Gait::no_landing`] saying
    /// why (`pmb gait`: the stance is what was asked, the landing what follows it).
    pub landing_required: bool,
    /// The leg whose knee is read off the stance ([`Gait::leg`]; `None`: none, the default,
    /// since sweeps of path families need not pay for it).
    pub leg: Option<Leg>,
    /// Whether a stance this leg cannot carry (longer than its reach, shorter than its fold) is
    /// a failure (`true`, the default: a leg given is a limit) or is reported with the
    /// knee of [`Gait::leg`] the error saying why (`pmb gait` with the default leg: the
    /// stance is what was asked).
    pub leg_required: bool,
    /// A 3D stance (docs/model.md "The stance in 3D"): the lateral touch-down velocity and
    /// the foot azimuth (`None`: the plane, the default). Only families whose stance ends at
    /// the mirror point plan in 3D: in `rho` ([`crate::space::radial`]) with
    /// [`Planner::Spectral`], in time otherwise or where that hands over.
    pub lateral: Option<Lateral>,
}

impl Default for GaitOptions {
    fn default() -> Self {
        GaitOptions {
            stance: StanceOptions::default(),
            verify: true,
            series: None,
            planner: Planner::Spectral,
            next_theta0: None,
            landing_required: true,
            leg: None,
            leg_required: true,
            lateral: None,
        }
    }
}

impl GaitOptions {
    /// The defaults at tolerance `rtol`.
    pub fn new(rtol: f64) -> Self {
        GaitOptions {
            stance: StanceOptions {
                rtol,
                ..StanceOptions::default()
            },
            ..GaitOptions::default()
        }
    }
}

/// A measured step. SI units; forces in N, times in s, lengths in m.
#[derive(Clone, Debug, PartialEq)]
pub struct Gait {
    /// The family's name (`Family::NAME`), or `"SLIP"`.
    pub family: String,
    pub touchdown: TouchDown,
    /// Fitted coefficients by name (for SLIP: the stiffness `K`).
    pub coefficients: Vec<(String, f64)>,
    /// Design parameters by name.
    pub params: Vec<(String, f64)>,
    pub start_force_n: f64,
    /// At mid-stance, `x = 0`.
    pub mid_force_n: f64,
    pub max_force_n: f64,
    pub max_force_time_s: f64,
    pub end_force_n: f64,
    pub stance_time_s: f64,
    /// `W / (m g L)` by its definition (docs/model.md: the paper prints the zero-start-force rows
    /// 0.6-2.4% lower).
    pub cot: f64,
    /// `W = ∫|F rd| dt`, J.
    pub work_j: f64,
    /// `∫F rd dt`, J.
    pub signed_work_j: f64,
    /// `E1 - E0`, the stance's change of mechanical energy `m (xd^2 + yd^2) / 2 + m g y`, J
    /// (equal to `signed_work_j`).
    pub energy_change_j: f64,
    /// `H1 - H0`, the stance's change of angular momentum about the foot
    /// `H = m (x yd - y xd)`, kg m^2/s (equal to `-m g ∫x dt`; 0 for a symmetric stance).
    pub angular_momentum_change: f64,
    /// `∫x dt` over the stance, m s.
    pub x_time_integral_m_s: f64,
    pub step_length_m: f64,
    pub flight_time_s: f64,
    /// `L / (T + tf)`, m/s.
    pub average_speed_mps: f64,
    pub humps: usize,
    pub profile: Profile,
    pub peak_power_w: f64,
    pub max_friction_ratio: f64,
    /// Largest distance between forward-simulated and planned COM, m (`None` for SLIP, or
    /// when verification was not asked for).
    pub verification_error_m: Option<f64>,
    /// Whether take-off mirrors touch-down (a symmetric, periodic step).
    pub periodic: bool,
    pub rtol: f64,
    pub takeoff: TakeOff,
    /// Leg impulse over the stance `∫F y/r dt`, `∫F x/r dt`, N s.
    pub vertical_impulse_ns: f64,
    pub horizontal_impulse_ns: f64,
    /// Rows `t, x, y, xd, yd, F, Fx, Fy, power` at the integrator's steps, when asked for.
    pub series: Option<Vec<SeriesRow>>,
    /// The planner that produced these numbers.
    pub planner: Planner,
    /// The spectral solve's degree (`None` when the time planner ran).
    pub spectral_degree: Option<usize>,
    /// Why the spectral planner handed over to the time planner, when it did.
    pub fallback: Option<Fallback>,
    /// Why the flight after this stance does not come down to the next touch-down, when
    /// [`GaitOptions::landing_required`] is off and it does not: then the step length, flight
    /// time, average speed and COT are NaN (`null` in JSON).
    pub no_landing: Option<FlightError>,
    /// [`GaitOptions::leg`] over this stance, when asked for: its knee's numbers, or (only
    /// with [`GaitOptions::leg_required`] off) why it cannot carry the stance.
    pub leg: Option<LegReport>,
    /// The take-off leg angle `theta1` this stance was solved for, rad: set when a take-off
    /// family's step was solved for its take-off velocity ([`crate::takeoff::takeoff_gait`],
    /// the deadbeat policy); `None` for a symmetric family or one run at given parameters.
    pub takeoff_angle_rad: Option<f64>,
    /// The 3D numbers (with [`GaitOptions::lateral`]): then the planar fields read the 3D
    /// stance (forces, work, `x`/`y` components), `step_length_m` is the COM's horizontal
    /// displacement between touch-downs, and the COT is over it.
    pub space: Option<SpaceReport>,
}

/// Why a gait could not be produced.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GaitError {
    #[error("fit failed: {0}")]
    Fit(#[from] FitError),
    #[error(transparent)]
    Stance(#[from] StanceError),
    #[error(transparent)]
    Slip(#[from] SlipError),
    #[error("integration failed: {0}")]
    Integrate(#[from] IntegrateError),
    #[error(transparent)]
    Flight(#[from] FlightError),
    #[error("optimisation failed: {0}")]
    Optimize(#[from] OptimizeError),
    #[error(transparent)]
    TouchDown(#[from] crate::TouchDownError),
    #[error(transparent)]
    Unresolved(#[from] crate::identities::Unresolved),
    #[error(transparent)]
    Leg(#[from] crate::leg::LegError),
    #[error(transparent)]
    Space(#[from] SpaceError),
    /// A series spacing that would give more rows than [`MAX_SERIES_ROWS`].
    #[error(
        "a series every {} s over this {} s stance is {} rows, more than the {} allowed (about 160 MB): sample every {} s or more",
        crate::numfmt::Num(*dt_s),
        crate::numfmt::Fixed4(*stance_time_s),
        crate::numfmt::Num((stance_time_s / dt_s).ceil()),
        MAX_SERIES_ROWS,
        crate::numfmt::Num(*finest_s)
    )]
    SeriesTooLong {
        dt_s: f64,
        stance_time_s: f64,
        finest_s: f64,
    },
    #[error(
        "the {what} overflows or is undefined (not a finite number): the inputs are outside what the model can represent"
    )]
    NonFinite { what: &'static str, value: f64 },
    #[error(
        "verification failed: the forward replay of the planned force leaves the planned path by {} m at t = {} s (allowed {} m at this rtol)",
        crate::numfmt::Num(*error_m),
        crate::numfmt::Fixed4(*t_s),
        crate::numfmt::Num(*tol_m)
    )]
    VerificationFailed { error_m: f64, tol_m: f64, t_s: f64 },
    /// No take-off leg angle in the searched range gives a stance that reaches the take-off
    /// point at the target horizontal speed (`crate::takeoff`).
    #[error(
        "no take-off angle in [{}, {}] deg reaches the take-off speed vx1 = {} m/s: {}",
        crate::numfmt::Num(*lo_deg),
        crate::numfmt::Num(*hi_deg),
        crate::numfmt::Num(*vx1_mps),
        match reached_mps {
            Some((a, b)) => format!(
                "its stances there reach the take-off point at {} to {} m/s",
                crate::numfmt::Fixed4(*a),
                crate::numfmt::Fixed4(*b)
            ),
            None => "no stance there could be solved".to_string(),
        }
    )]
    NoTakeoffAngle {
        vx1_mps: f64,
        lo_deg: f64,
        hi_deg: f64,
        /// The slowest and fastest take-off of the stances solved in the scan, m/s.
        reached_mps: Option<(f64, f64)>,
    },
    /// The take-off angle that reaches the target speed (`solved`), or the first one met
    /// toward it, gives an infeasible step, and why (its kind is the step's own).
    #[error(
        "cannot take off at vx1 = {} m/s: at the take-off angle theta1 = {} deg {}, {source}",
        crate::numfmt::Num(*vx1_mps),
        crate::numfmt::Fixed4(*theta1_deg),
        if *solved { "that reaches it" } else { "toward it" }
    )]
    TakeoffInfeasible {
        vx1_mps: f64,
        theta1_deg: f64,
        /// Whether `theta1_deg` is the solved angle (else a scan point toward the target).
        solved: bool,
        source: Box<GaitError>,
    },
}

/// The path planners' metrics cannot fail ([`PlannedStance::Error`]).
impl From<core::convert::Infallible> for GaitError {
    fn from(never: core::convert::Infallible) -> Self {
        match never {}
    }
}

impl GaitError {
    /// The failure in the fixed vocabulary of [`StanceError::kind`] (plus `no-touch-down`
    /// for a flight that never lands and SLIP's own kinds).
    pub fn kind(&self) -> &'static str {
        match self {
            GaitError::Fit(e) => e.kind(),
            GaitError::Stance(e) => e.kind(),
            GaitError::Slip(e) => e.kind(),
            GaitError::Integrate(e) => crate::stance::integrate_kind(e),
            GaitError::Flight(FlightError::AttackAngle { .. }) => "invalid-input",
            GaitError::Flight(_) => "no-touch-down",
            GaitError::Optimize(_) => "optimize-failed",
            GaitError::TouchDown(_) => "invalid-input",
            GaitError::NonFinite { .. } => "non-finite-result",
            GaitError::Unresolved(_) => "unresolved",
            GaitError::Leg(e) => e.kind(),
            GaitError::Space(e) => e.kind(),
            GaitError::SeriesTooLong { .. } => "series-too-long",
            GaitError::VerificationFailed { .. } => "verification-failed",
            GaitError::NoTakeoffAngle { .. } => "no-takeoff-angle",
            GaitError::TakeoffInfeasible { source, .. } => source.kind(),
        }
    }

    /// Stance time at which it happened, s.
    pub fn t_s(&self) -> Option<f64> {
        match self {
            GaitError::Stance(e) => e.t_s(),
            GaitError::Slip(e) => e.t_s(),
            GaitError::Integrate(e) => Some(crate::stance::integrate_error_time(e)),
            GaitError::VerificationFailed { t_s, .. } => Some(*t_s),
            GaitError::Leg(e) => e.t_s(),
            GaitError::Fit(_)
            | GaitError::Flight(_)
            | GaitError::Optimize(_)
            | GaitError::TouchDown(_)
            | GaitError::NonFinite { .. }
            | GaitError::Unresolved(_)
            | GaitError::SeriesTooLong { .. }
            | GaitError::Space(_)
            | GaitError::NoTakeoffAngle { .. }
            | GaitError::TakeoffInfeasible { .. } => None,
        }
    }
}

fn named(names: &[&str], values: &[f64]) -> Vec<(String, f64)> {
    names
        .iter()
        .zip(values)
        .map(|(n, &v)| (n.to_string(), v))
        .collect()
}

/// The flight that completes a step: symmetric when periodic and landing at the same angle,
/// else from the take-off to the next touch-down's angle (`next_theta0`, default `td`'s). A
/// flight that does not come down is the step's failure, or with `landing_required` off the
/// reason beside a flight and COT of NaN.
fn complete(
    metrics: StanceMetrics,
    td: &TouchDown,
    model: &Model,
    periodic: bool,
    opts: &GaitOptions,
) -> Result<(Flight, f64, Option<FlightError>), GaitError> {
    let theta0 = opts.next_theta0.unwrap_or(td.theta0);
    let fl = if periodic && theta0 == td.theta0 {
        flight::symmetric(td, model)
    } else {
        match flight::from_takeoff(&metrics.takeoff, theta0, 0.0, model) {
            Ok(fl) => fl,
            Err(e @ FlightError::NoTouchDown { .. }) if !opts.landing_required => {
                check_finite(&metrics, None, f64::NAN)?;
                let none = Flight {
                    time_s: f64::NAN,
                    step_length_m: f64::NAN,
                    distance_m: f64::NAN,
                    vx_mps: f64::NAN,
                    vy_mps: f64::NAN,
                    apex: flight::Apex::of_takeoff(&metrics.takeoff, model),
                };
                return Ok((none, f64::NAN, Some(e)));
            }
            Err(e) => return Err(e.into()),
        }
    };
    let cot = cost_of_transport(metrics.work_j, model, fl.step_length_m);
    check_finite(&metrics, Some(&fl), cot)?;
    Ok((fl, cot, None))
}

/// What every stance must satisfy before it is reported, whichever planner made it: no
/// reported force below the feasibility threshold (a planner that stepped over a dip would
/// otherwise report it as a value) and the identities of [`crate::identities`].
fn accept(
    m: &StanceMetrics,
    td: &TouchDown,
    model: &Model,
    rtol: f64,
    mirror: bool,
    periodic: bool,
) -> Result<(), GaitError> {
    // The identities first: a stance the planner did not resolve (its events located to an
    // absolute time far from a microsecond stance's scale) is unresolved, not infeasible.
    crate::identities::check(m, td, model, rtol, mirror, periodic)?;
    let f_min = -crate::stance::force_threshold_at(rtol, model, td);
    // The interior values: the planners test the ends themselves (touch-down from the exact
    // state, take-off at the located end, whose force carries the location's error).
    let forces = [
        (m.mid_time_s, m.mid_force_n),
        (m.max_force_time_s, m.max_force_n),
    ];
    if let Some(&(t_s, force_n)) = forces.iter().find(|(_, f)| *f < f_min) {
        return Err(StanceError::LegForceNegative { t_s, force_n }.into());
    }
    Ok(())
}

/// The most rows a series sampled every `dt` may have: a million rows of nine numbers are about
/// 160 MB of CSV, a stance of 1 s at the finest spacing `--series-dt` takes (1e-6 s); a stance
/// of 5 s at that spacing would be 5 million rows, 818 MB.
pub const MAX_SERIES_ROWS: f64 = 1e6;

/// Refuses a series spacing that would give more than [`MAX_SERIES_ROWS`] rows over a stance
/// of `stance_time_s`, before any row is made.
fn check_series(sampling: Option<Sampling>, stance_time_s: f64) -> Result<(), GaitError> {
    match sampling {
        Some(Sampling::Spacing(dt)) if stance_time_s / dt > MAX_SERIES_ROWS => {
            Err(GaitError::SeriesTooLong {
                dt_s: dt,
                stance_time_s,
                finest_s: stance_time_s / MAX_SERIES_ROWS,
            })
        }
        _ => Ok(()),
    }
}

/// Nothing non-finite reaches a user: the first derived number that is not finite, by name
/// (the landing's only when there is one).
fn check_finite(m: &StanceMetrics, fl: Option<&Flight>, cot: f64) -> Result<(), GaitError> {
    let t = &m.takeoff;
    let stance = [
        ("stance time", m.stance_time_s),
        ("start force", m.start_force_n),
        ("mid-stance force", m.mid_force_n),
        ("end force", m.end_force_n),
        ("max force", m.max_force_n),
        ("work", m.work_j),
        ("signed work", m.signed_work_j),
        ("peak power", m.peak_power_w),
        ("friction ratio", m.max_friction_ratio),
        ("vertical impulse", m.vertical_impulse_ns),
        ("horizontal impulse", m.horizontal_impulse_ns),
        ("take-off state", t.x + t.y + t.vx + t.vy),
    ];
    let landing = fl.map(|fl| {
        [
            ("flight time", fl.time_s),
            ("step length", fl.step_length_m),
            (
                "average speed",
                fl.step_length_m / (m.stance_time_s + fl.time_s),
            ),
            ("cost of transport", cot),
        ]
    });
    let mut named = stance.iter().chain(landing.iter().flatten());
    match named.find(|(_, v)| !v.is_finite()) {
        Some(&(what, value)) => Err(GaitError::NonFinite { what, value }),
        None => Ok(()),
    }
}

/// The verification's verdict: the replay's largest distance from the plan, refused beyond
/// [`verification_tolerance`].
fn verified(v: crate::verify::Verification, model: &Model, rtol: f64) -> Result<f64, GaitError> {
    let tol_m = verification_tolerance(rtol, model);
    if v.max_error_m.is_finite() && v.max_error_m <= tol_m {
        Ok(v.max_error_m)
    } else {
        Err(GaitError::VerificationFailed {
            error_m: v.max_error_m,
            tol_m,
            t_s: v.at_t_s,
        })
    }
}

/// How far the forward replay may leave the planned path, m: `1000 rtol r0`, at least
/// `1e-12 r0`. Measured on the paper's families at rtol 1e-4 to 1e-14, both planners: the
/// replay stays within `0.4 rtol r0`, so a gait beyond 2500 times that is not the plan the
/// forces produce (at the default 1e-10: 95 nm, inside docs/model.md's 1e-6 m).
pub fn verification_tolerance(rtol: f64, model: &Model) -> f64 {
    (1e3 * rtol).max(1e-12) * model.leg_length
}

/// Plans, measures, verifies (if asked) and flies one step of a fitted family: the pipeline,
/// composed once for the CLI, the studies and the report. The gait comes without its names
/// (`family` empty, no `coefficients` or `params`: [`run`] adds them), so that a study's grid
/// point allocates nothing once `ws` has grown, unless a series is asked for.
pub fn measure<F: FittedPath>(
    family: &F,
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<Gait, GaitError> {
    measure_then(family, td, model, opts, ws, |_, _| ()).map(|(gait, _)| gait)
}

/// [`measure`], then `then` on the spectral stance and its gait where the spectral planner
/// ran (`None` where the time planner did: asked for, or taking over).
fn measure_then<F: FittedPath, R>(
    family: &F,
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
    then: impl FnOnce(&SpectralStance<'_, F>, &Gait) -> R,
) -> Result<(Gait, Option<R>), GaitError> {
    check_inputs(td, model)?;
    let mut fallback = None;
    if opts.planner == Planner::Spectral {
        match plan_spectral(family, td, model, &opts.stance, ws) {
            Ok(mut stance) => {
                let gait = finish(&mut stance, td, model, opts, Planner::Spectral, None)?;
                let after = then(&stance, &gait);
                return Ok((gait, Some(after)));
            }
            Err(why) => fallback = Some(why),
        }
    }
    let mut stance = plan_stance(family, td, model, &opts.stance, ws)?;
    Ok((
        finish(&mut stance, td, model, opts, Planner::Time, fallback)?,
        None,
    ))
}

/// [`measure`] with the exact derivatives of the gait's metrics along each of `directions`
/// (docs/model.md "Exact gradients of a design"): available for a stance planned in x that
/// ends at the mirror point, on the symmetric periodic step, of a family that provides its
/// design partials; otherwise the gait with the reason there are none (the caller may
/// difference instead). One gait and a linear solve per direction on the stance's points.
pub fn measure_with_gradient<F: FittedPath>(
    family: &F,
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
    directions: &[Direction],
) -> Result<(Gait, Result<Vec<GaitDerivative>, NoGradient>), GaitError> {
    check_inputs(td, model)?;
    let symmetric = family.end() == StanceEnd::MirrorPoint
        && opts.next_theta0.is_none_or(|t| t == td.theta0)
        && opts.lateral.is_none();
    let why_not = if opts.planner != Planner::Spectral {
        Some(NoGradient::TimePlanner)
    } else if !symmetric {
        Some(NoGradient::NotSymmetric)
    } else {
        None
    };
    if let Some(why) = why_not {
        return Ok((measure(family, td, model, opts, ws)?, Err(why)));
    }
    let (gait, derivatives) = measure_then(family, td, model, opts, ws, |stance, gait| {
        derivatives_of(stance, gait, model, directions)
    })?;
    Ok((gait, derivatives.unwrap_or(Err(NoGradient::TimePlanner))))
}

/// The derivatives of a spectral stance's gait along `directions`, the flight's part included
/// ([`measure_with_gradient`]).
fn derivatives_of<F: FittedPath>(
    stance: &SpectralStance<'_, F>,
    gait: &Gait,
    model: &Model,
    directions: &[Direction],
) -> Result<Vec<GaitDerivative>, NoGradient> {
    if !gait.periodic {
        return Err(NoGradient::NotSymmetric);
    }
    let leg = gait.leg.as_ref().and_then(|l| {
        l.knee.as_ref().ok().map(|k| KneeAt {
            reach_m: l.leg.reach_m(),
            fold_m: l.leg.fold_m(),
            gear: l.leg.gear,
            torque_time_s: k.max_knee_torque_time_s,
            speed_time_s: k.max_knee_speed_time_s,
        })
    });
    stance.design_derivatives(leg, directions).map(|mut ds| {
        for (d, dir) in ds.iter_mut().zip(directions) {
            complete_derivative(d, dir, gait, model);
        }
        ds
    })
}

/// The flight's part of a derivative on the symmetric step (`flight::symmetric`):
/// `tf = -2 vy0 / g`, `L = -2 x0 + vx0 tf`, then `COT = W / (m g L)` and `1 / (T + tf)`.
fn complete_derivative(d: &mut GaitDerivative, dir: &Direction, g: &Gait, model: &Model) {
    let [dx0, _, dvx0, dvy0] = dir.touchdown;
    let tf = g.flight_time_s;
    d.flight_time_s = -2.0 * dvy0 / model.gravity;
    d.step_length_m = -2.0 * dx0 + dvx0 * tf + g.touchdown.vx0 * d.flight_time_s;
    let length = g.step_length_m;
    d.cot = d.work_j / (model.weight() * length) - g.cot * d.step_length_m / length;
    let period = g.stance_time_s + tf;
    d.step_frequency_hz = -(d.stance_time_s + d.flight_time_s) / (period * period);
}

/// What follows every planner, once: the metrics, the series' size check (before the replay
/// costs anything), the verification, the acceptance, the leg, the series and the flight.
fn finish<S: PlannedStance>(
    stance: &mut S,
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    planner: Planner,
    fallback: Option<Fallback>,
) -> Result<Gait, GaitError>
where
    GaitError: From<S::Error>,
{
    let rtol = opts.stance.rtol;
    let metrics = stance.metrics()?;
    check_series(opts.series, stance.stance_time_s())?;
    let verification_error_m = match opts.verify.then(|| stance.verify()).flatten() {
        Some(v) => Some(verified(v?, model, rtol)?),
        None => None,
    };
    let periodic = metrics.takeoff.mirrors(td, periodic_tolerance(rtol));
    accept(&metrics, td, model, rtol, stance.ends_at_mirror(), periodic)?;
    let leg = match opts.leg.map(|leg| (leg, leg_metrics(stance, &leg))) {
        Some((_, Err(why))) if opts.leg_required => return Err(why.into()),
        Some((leg, knee)) => Some(LegReport { leg, knee }),
        None => None,
    };
    let series = opts.series.map(|sampling| stance.series(sampling));
    let (fl, cot, no_landing) = complete(metrics, td, model, periodic, opts)?;
    let m = &metrics;
    Ok(Gait {
        family: String::new(),
        touchdown: *td,
        coefficients: Vec::new(),
        params: Vec::new(),
        start_force_n: m.start_force_n,
        mid_force_n: m.mid_force_n,
        max_force_n: m.max_force_n,
        max_force_time_s: m.max_force_time_s,
        end_force_n: m.end_force_n,
        stance_time_s: m.stance_time_s,
        cot,
        work_j: m.work_j,
        signed_work_j: m.signed_work_j,
        energy_change_j: m.energy_change_j(),
        angular_momentum_change: m.angular_momentum_change(td, model),
        x_time_integral_m_s: m.x_time_integral_m_s,
        step_length_m: fl.step_length_m,
        flight_time_s: fl.time_s,
        average_speed_mps: fl.step_length_m / (m.stance_time_s + fl.time_s),
        humps: m.humps,
        profile: m.profile,
        peak_power_w: m.peak_power_w,
        max_friction_ratio: m.max_friction_ratio,
        verification_error_m,
        periodic,
        rtol,
        takeoff: m.takeoff,
        vertical_impulse_ns: m.vertical_impulse_ns,
        horizontal_impulse_ns: m.horizontal_impulse_ns,
        series,
        planner,
        spectral_degree: stance.spectral_degree(),
        fallback,
        no_landing,
        leg,
        takeoff_angle_rad: None,
        space: None,
    })
}

/// One measured, verified step of a fitted family ([`measure`], with names).
pub fn run<F: FittedPath>(
    family: &F,
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<Gait, GaitError> {
    let g = measure(family, td, model, opts, ws)?;
    Ok(Gait {
        family: family.name().to_string(),
        coefficients: named(family.unknown_names(), family.coefficients()),
        params: named(family.param_names(), family.params()),
        ..g
    })
}

/// [`measure_with_gradient`] with names, like [`run`] (a planar step: a 3D one is
/// [`gait_with`]'s, with no exact gradient).
pub fn run_with_gradient<F: FittedPath>(
    family: &F,
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
    directions: &[Direction],
) -> Result<(Gait, Result<Vec<GaitDerivative>, NoGradient>), GaitError> {
    let (g, d) = measure_with_gradient(family, td, model, opts, ws, directions)?;
    let g = Gait {
        family: family.name().to_string(),
        coefficients: named(family.unknown_names(), family.coefficients()),
        params: named(family.param_names(), family.params()),
        ..g
    };
    Ok((g, d))
}

/// Fits `F` at the touch-down and [`run`]s it.
pub fn pmb_gait<F: Family>(
    td: &TouchDown,
    model: &Model,
    params: &[f64],
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<Gait, GaitError> {
    gait_with(td, model, |td, model| F::fit(td, model, params), opts, ws)
}

/// [`pmb_gait`] for a family fitted by `fit` (a family known only at run time, whose fit is
/// a method rather than `Family::fit`): the inputs checked, then the fit at the touch-down and
/// model it is handed, then [`run`]; with [`GaitOptions::lateral`] the fit at the 3D stance's
/// planar frame ([`SpaceTouchDown::fit_frame`]) and the 3D stance.
pub fn gait_with<P: FittedPath>(
    td: &TouchDown,
    model: &Model,
    fit: impl FnOnce(&TouchDown, &Model) -> Result<P, crate::FitError>,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<Gait, GaitError> {
    check_inputs(td, model)?;
    if let Some(lateral) = opts.lateral {
        let std = SpaceTouchDown::new(td, &lateral, model)?;
        let (fit_td, fit_model) = std.fit_frame(model);
        let family = fit(&fit_td, &fit_model)?;
        return space_gait(&family, td, &std, model, opts, ws);
    }
    let family = fit(td, model)?;
    run(&family, td, model, opts, ws)
}

/// One measured, verified 3D step (docs/model.md "The stance in 3D"): the stance planned in
/// `rho` ([`crate::space::radial`]) where [`Planner::Spectral`] is asked and it can vouch for
/// it, else in time (the reason kept as the gait's `fallback`, as in the plane); then
/// [`space_finish`].
fn space_gait<P: FittedPath>(
    family: &P,
    td: &TouchDown,
    std: &SpaceTouchDown,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<Gait, GaitError> {
    if family.end() != StanceEnd::MirrorPoint {
        return Err(SpaceError::NotIn3d {
            family: family.name().to_string(),
        }
        .into());
    }
    let mut fallback = None;
    if opts.planner == Planner::Spectral {
        match crate::space::radial::plan(family, std, model, opts.stance.rtol, ws) {
            Ok(mut stance) => {
                return space_finish(
                    &mut stance,
                    family,
                    td,
                    std,
                    model,
                    opts,
                    Planner::Spectral,
                    None,
                );
            }
            Err(why) => fallback = Some(why),
        }
    }
    let mut stance = crate::space::plan(family, std, model, &opts.stance, ws)?;
    space_finish(
        &mut stance,
        family,
        td,
        std,
        model,
        opts,
        Planner::Time,
        fallback,
    )
}

/// What follows either 3D planner, once: the metrics, the identities (`h` conserved, the
/// energy changed by the signed work), the replay, the leg, the series and the flight to the
/// next touch-down at the same (or `next_theta0`) angle.
#[allow(clippy::too_many_arguments)]
fn space_finish<S: PlannedSpaceStance, P: FittedPath>(
    stance: &mut S,
    family: &P,
    td: &TouchDown,
    std: &SpaceTouchDown,
    model: &Model,
    opts: &GaitOptions,
    planner: Planner,
    fallback: Option<Fallback>,
) -> Result<Gait, GaitError> {
    let rtol = opts.stance.rtol;
    let m = stance.metrics()?;
    check_series(opts.series, m.stance_time_s)?;
    let verification_error_m = match opts.verify {
        true => Some(verified(stance.verify()?, model, rtol)?),
        false => None,
    };
    space_identities(&m, std, model, rtol)?;
    let f_min = -crate::stance::force_threshold_at(rtol, model, &std.fit_frame(model).0);
    if m.max_force_n < f_min || m.mid_force_n < f_min {
        return Err(StanceError::LegForceNegative {
            t_s: m.mid_time_s,
            force_n: m.mid_force_n.min(m.max_force_n),
        }
        .into());
    }
    // The knee reads the 3D stance along its leg as it reads a planar one.
    let leg = match opts.leg.map(|leg| (leg, leg_metrics(&*stance, &leg))) {
        Some((_, Err(why))) if opts.leg_required => return Err(why.into()),
        Some((leg, knee)) => Some(LegReport { leg, knee }),
        None => None,
    };
    let series = opts.series.map(|sampling| stance.series(sampling));
    let to = m.takeoff;
    let theta_next = opts.next_theta0.unwrap_or(td.theta0);
    // The flight: ballistic; the vertical motion alone decides when the swing leg at
    // `theta_next` meets the ground.
    let vertical = TakeOff {
        t: to.t,
        x: 0.0,
        y: to.y,
        vx: to.vx.hypot(to.vz),
        vy: to.vy,
    };
    let (tf, no_landing) = match flight::from_takeoff(&vertical, theta_next, 0.0, model) {
        Ok(fl) => (fl.time_s, None),
        Err(e @ FlightError::NoTouchDown { .. }) if !opts.landing_required => (f64::NAN, Some(e)),
        Err(e) => return Err(e.into()),
    };
    let displacement = (to.x - std.x0 + to.vx * tf, to.z - std.z0 + to.vz * tf);
    let distance = displacement.0.hypot(displacement.1);
    let cot = cost_of_transport(m.work_j, model, distance);
    let tol = periodic_tolerance(rtol);
    let close = |a: f64, b: f64| (a - b).abs() <= tol * (1.0 + b.abs());
    let periodic = close(to.vx, std.vx0) && close(to.vy, -std.vy0) && close(to.vz, -std.vz0);
    for (what, value) in [
        ("stance time", m.stance_time_s),
        ("max force", m.max_force_n),
        ("work", m.work_j),
        ("take-off state", to.x + to.y + to.z + to.vx + to.vy + to.vz),
    ] {
        if !value.is_finite() {
            return Err(GaitError::NonFinite { what, value });
        }
    }
    Ok(Gait {
        family: family.name().to_string(),
        touchdown: *td,
        coefficients: named(family.unknown_names(), family.coefficients()),
        params: named(family.param_names(), family.params()),
        start_force_n: m.start_force_n,
        mid_force_n: m.mid_force_n,
        max_force_n: m.max_force_n,
        max_force_time_s: m.max_force_time_s,
        end_force_n: m.end_force_n,
        stance_time_s: m.stance_time_s,
        cot,
        work_j: m.work_j,
        signed_work_j: m.signed_work_j,
        energy_change_j: m.energy_change_j,
        angular_momentum_change: m.angular_momentum_change,
        x_time_integral_m_s: m.x_time_integral_m_s,
        step_length_m: distance,
        flight_time_s: tf,
        average_speed_mps: distance / (m.stance_time_s + tf),
        humps: m.humps,
        profile: m.profile,
        peak_power_w: m.peak_power_w,
        max_friction_ratio: m.max_friction_ratio,
        verification_error_m,
        periodic,
        rtol,
        takeoff: to.planar(),
        vertical_impulse_ns: m.vertical_impulse_ns,
        horizontal_impulse_ns: m.horizontal_impulse_ns,
        series,
        planner,
        spectral_degree: stance.spectral_degree(),
        fallback,
        no_landing,
        leg,
        takeoff_angle_rad: None,
        space: Some(SpaceReport {
            vz0_mps: std.vz0,
            foot_azimuth_rad: std.phi0,
            takeoff: to,
            dpsi_rad: m.dpsi_rad,
            rho_min_m: m.rho_min_m,
            h_m2ps: m.h_m2ps,
            h_change_m2ps: m.h_change_m2ps,
            lateral_impulse_ns: m.lateral_impulse_ns,
            mid_time_s: m.mid_time_s,
            step_displacement_m: displacement,
        }),
    })
}

/// The identities of a 3D stance (docs/model.md "The stance in 3D", "Checks that hold on
/// every gait"): `h` conserved and the energy changed by the signed work, each to
/// [`crate::identities::identity_tolerance`] of its scale.
fn space_identities(
    m: &crate::space::SpaceMeasured,
    std: &SpaceTouchDown,
    model: &Model,
    rtol: f64,
) -> Result<(), GaitError> {
    let tol = crate::identities::identity_tolerance(rtol);
    let v2 = std.vx0 * std.vx0 + std.vy0 * std.vy0 + std.vz0 * std.vz0;
    let energy_scale = model.mass * (0.5 * v2 + model.gravity * model.leg_length);
    let h_scale = std.rho0 * v2.sqrt();
    let checks = [
        (
            "the change of h = x zd - z xd",
            "its conservation about the foot",
            "m^2/s",
            m.h_change_m2ps,
            0.0,
            tol * h_scale,
        ),
        (
            "the energy change",
            "the signed work",
            "J",
            m.energy_change_j,
            m.signed_work_j,
            tol * energy_scale,
        ),
    ];
    for (what, identity, unit, value, expected, allowed) in checks {
        if (value - expected).abs().is_nan() || (value - expected).abs() > allowed {
            return Err(crate::identities::Unresolved::Identity {
                what,
                identity,
                unit,
                value,
                expected,
                tol: allowed,
                rtol,
            }
            .into());
        }
    }
    Ok(())
}

/// The force-actuated SLIP step at this touch-down (periodic only at its periodic angle).
pub fn slip_gait(td: &TouchDown, model: &Model, opts: &GaitOptions) -> Result<Gait, GaitError> {
    slip_gait_in(td, model, opts, &mut Workspace::new())
}

/// [`slip_gait`] in a given workspace.
pub fn slip_gait_in(
    td: &TouchDown,
    model: &Model,
    opts: &GaitOptions,
    ws: &mut Workspace,
) -> Result<Gait, GaitError> {
    if opts.lateral.is_some() {
        return Err(SpaceError::NotIn3d {
            family: "SLIP".to_string(),
        }
        .into());
    }
    let mut stance = slip_stance(td, model, &opts.stance, ws)?;
    let g = finish(&mut stance, td, model, opts, Planner::Time, None)?;
    Ok(Gait {
        family: "SLIP".to_string(),
        coefficients: vec![("K".to_string(), model.stiffness)],
        ..g
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::handwritten::{HandCircle, HandTunedQuartic};
    use crate::test_support::{reference, rel};

    #[test]
    fn tuned_quartic_gait_report() {
        let (td, model) = reference();
        let mut ws = Workspace::new();
        let g = pmb_gait::<HandTunedQuartic>(&td, &model, &[], &GaitOptions::default(), &mut ws)
            .unwrap();
        assert_eq!(g.family, "HandTunedQuartic");
        let names: Vec<_> = g.coefficients.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["a", "b", "c"]);
        assert!(g.params.is_empty());
        assert!(g.periodic);
        assert!(rel(g.mid_force_n, 1295.0) < 5e-3 && rel(g.stance_time_s, 0.2007) < 5e-3);
        assert!(g.verification_error_m.unwrap() <= 1e-6, "{g:?}");
        // COT by its definition: W / (m g L) with the symmetric flight.
        let fl = crate::flight::symmetric(&td, &model);
        assert_eq!(g.flight_time_s, fl.time_s);
        assert!(rel(g.cot, g.work_j / (model.weight() * fl.step_length_m)) < 1e-15);
        assert!(
            rel(
                g.average_speed_mps,
                fl.step_length_m / (g.stance_time_s + fl.time_s)
            ) < 1e-15
        );
        // docs/model.md: the definition gives ~1% more than the 0.2454 printed for this row.
        assert!(g.cot > 0.2454 && g.cot < 0.2454 * 1.024, "{}", g.cot);
        assert!(
            rel(
                g.vertical_impulse_ns,
                model.weight() * (g.stance_time_s + g.flight_time_s)
            ) < 1e-8
        );
        assert_eq!(g.profile.as_str(), "single-hump");
    }

    #[test]
    fn the_next_attack_angle_sets_the_landing() {
        let (td, model) = reference();
        let mut ws = Workspace::new();
        let mut run = |next| {
            let o = GaitOptions {
                next_theta0: next,
                ..GaitOptions::default()
            };
            pmb_gait::<HandTunedQuartic>(&td, &model, &[], &o, &mut ws)
        };
        let same = run(None).unwrap();
        assert_eq!(run(Some(td.theta0)).unwrap(), same);
        // Closed-form ballistics from the mirrored take-off down to r0 cos(theta0'), lower
        // for a larger angle: a longer flight, and the next foot r0 sin(theta0') ahead.
        let next = td.theta0 + 3f64.to_radians();
        let g = run(Some(next)).unwrap();
        let (gr, r0) = (model.gravity, model.leg_length);
        let (vy, drop) = (-td.vy0, td.y0 - r0 * next.cos());
        let tf = (vy + (vy * vy + 2.0 * gr * drop).sqrt()) / gr;
        assert!(rel(g.flight_time_s, tf) < 1e-12 && g.flight_time_s > same.flight_time_s);
        let length = -td.x0 + td.vx0 * tf + r0 * next.sin();
        assert!(
            rel(g.step_length_m, length) < 1e-9,
            "{} vs {length}",
            g.step_length_m
        );
        assert!(rel(g.cot, g.work_j / (model.weight() * length)) < 1e-15);
        assert_eq!(
            (g.max_force_n, g.stance_time_s),
            (same.max_force_n, same.stance_time_s)
        );
        for bad in [0.0, -0.1, 1.6, f64::NAN] {
            assert_eq!(run(Some(bad)).unwrap_err().kind(), "invalid-input");
        }
    }

    #[test]
    fn slip_gait_report() {
        let (td, model) = reference();
        let g = slip_gait(&td, &model, &GaitOptions::default()).unwrap();
        assert_eq!((g.family.as_str(), g.verification_error_m), ("SLIP", None));
        assert!(g.periodic);
        assert!(rel(g.max_force_n, 1463.0) < 5e-3 && rel(g.stance_time_s, 0.1999) < 5e-3);
        assert!(rel(g.work_j, g.max_force_n.powi(2) / model.stiffness) < 1e-8);
        // docs/model.md: by its definition the SLIP COT is about 0.2480 (printed 0.2422).
        assert!((g.cot - 0.2480).abs() < 5e-4, "{}", g.cot);
        // A non-periodic angle flies from its own take-off.
        let off = TouchDown::new(0.35, 3.0, -0.5, &model).unwrap();
        let opts = GaitOptions {
            series: Some(Sampling::Steps),
            ..GaitOptions::new(1e-8)
        };
        let g = slip_gait(&off, &model, &opts).unwrap();
        assert!(!g.periodic && g.flight_time_s > 0.0, "{g:?}");
        let rows = g.series.unwrap();
        assert_eq!((rows[0].t, rows[rows.len() - 1].t), (0.0, g.stance_time_s));
    }

    #[test]
    fn gait_errors_carry_kind_and_time() {
        let model = Model::PAPER;
        let mut ws = Workspace::new();
        let slow = TouchDown::new(30f64.to_radians(), 0.5, -0.5, &model).unwrap();
        let e = pmb_gait::<HandTunedQuartic>(&slow, &model, &[], &GaitOptions::default(), &mut ws)
            .unwrap_err();
        assert_eq!(e.kind(), "stops-before-mid-stance");
        assert!(e.t_s().unwrap() > 0.0);
        let flat = TouchDown::new(0.3, 3.0, 0.0, &model).unwrap();
        let e = pmb_gait::<HandCircle>(&flat, &model, &[], &GaitOptions::default(), &mut ws)
            .unwrap_err();
        assert_eq!((e.kind(), e.t_s()), ("fit-failed", None));
        let e =
            pmb_gait::<HandTunedQuartic>(&flat, &model, &[1.0], &GaitOptions::default(), &mut ws)
                .unwrap_err();
        assert_eq!(e.kind(), "fit-failed", "{e}");
        let bad = TouchDown {
            vx0: f64::INFINITY,
            ..flat
        };
        let e = pmb_gait::<HandTunedQuartic>(&bad, &model, &[], &GaitOptions::default(), &mut ws)
            .unwrap_err();
        assert_eq!(e.kind(), "invalid-input");
    }
}
