//! Many steps and the apex return map (docs/model.md "Running many steps"): ballistic flights
//! over ground height changes, touch-down pushes, a stance per step planned by a policy, and
//! the Floquet multipliers of a policy's apex map at a periodic gait.
//!
//! A run starts from the take-off of the periodic gait at a touch-down (its mirror image:
//! `x1 = -x0`, `y1 = y0`, `vx1 = vx0`, `vy1 = -vy0`), so that with no disturbance its first
//! touch-down is that touch-down. Step `k` (counted from 1) then
//!
//! 1. flies from the previous take-off to the touch-down at the fixed attack angle over the
//!    ground rise `h_k` under its foot ([`flight::from_takeoff`], closed form), or onto the
//!    tread of a ground profile under its foot ([`crate::terrain::land`], docs/model.md
//!    "Terrain by the foot's position");
//! 2. adds the push `dvx_k` to the touch-down's horizontal velocity;
//! 3. plans its stance with the policy (the caller's stance function: a family's gait, or
//!    the SLIP stance) and takes off;
//! 4. flies to the next touch-down (over `h_(k+1)`, level after the last disturbance), which
//!    gives the step length, so the step's COT `W / (m g L)`, and the apex of that flight.
//!
//! The first step that fails (a stance that is infeasible, a flight that never lands) ends the
//! run with its cause in [`GaitError::kind`]'s vocabulary: that is a result, not an error.
//!
//! Apex heights are measured from the ground the preceding take-off stood on; `ground_m` of a
//! step is the height of the ground under its foot above the ground of the first step.

pub use crate::flight::Apex;
use crate::flight::{self, Flight, TakeOff};
use crate::gait::{Gait, GaitError};
use crate::model::{Model, TouchDown};
use crate::terrain::{Ground, NoLanding};

/// The touch-down after an apex (its vertex and vertical velocity are [`crate::flight`]'s).
impl Apex {
    /// The touch-down at attack angle `theta0` on the ground `rise_m` above the ground this
    /// apex is measured from, falling from the apex: `vy0` of [`Apex::touchdown_vy`].
    /// An apex not above the touch-down height is `no-touch-down`.
    pub fn touchdown(
        &self,
        theta0: f64,
        rise_m: f64,
        model: &Model,
    ) -> Result<TouchDown, GaitError> {
        let vy0 = self.touchdown_vy(theta0, rise_m, model)?;
        Ok(TouchDown::new(theta0, self.vx_mps, vy0, model)?)
    }
}

/// How each stance of a run is planned (docs/model.md "Running many steps").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Policy {
    /// Fixed attack angle; the family fitted to the actual touch-down, take-off its mirror.
    Symmetric,
    /// Each stance planned to take off toward the target gait's apex (an asymmetric stance,
    /// `crate::transition`), so the target is back after one feasible step. Blind to the
    /// ground: it plans for level ground and learns the height at touch-down.
    Deadbeat,
    /// The deadbeat policy that sees the ground: each take-off planned for the target's apex
    /// above the next stance's ground (docs/model.md "The deadbeat policy that sees the
    /// ground").
    DeadbeatSeen,
    /// The passive SLIP at a fixed attack angle.
    Slip,
}

impl Policy {
    /// Every policy, in the order the command line lists them.
    pub const ALL: [Policy; 4] = [
        Policy::Symmetric,
        Policy::Deadbeat,
        Policy::DeadbeatSeen,
        Policy::Slip,
    ];

    /// The name as typed after `--policy`.
    pub fn as_str(self) -> &'static str {
        match self {
            Policy::Symmetric => "symmetric",
            Policy::Deadbeat => "deadbeat",
            Policy::DeadbeatSeen => "deadbeat-seen",
            Policy::Slip => "slip",
        }
    }

    /// Whether the policy plans each stance for the next stance's ground (only
    /// [`Policy::DeadbeatSeen`]); the others take the ground as level until touch-down.
    pub fn sees_ground(self) -> bool {
        self == Policy::DeadbeatSeen
    }

    /// Whether every stance is a deadbeat take-off quintic (blind or seeing).
    pub fn is_deadbeat(self) -> bool {
        matches!(self, Policy::Deadbeat | Policy::DeadbeatSeen)
    }

    /// The policy called `name`.
    pub fn parse(name: &str) -> Option<Policy> {
        Policy::ALL.into_iter().find(|p| p.as_str() == name)
    }

    /// Refuses the policies that cannot be run yet (none since the deadbeat policy landed;
    /// kept so that callers keep one place to ask).
    pub fn check(self) -> Result<(), StepsError> {
        Ok(())
    }
}

/// Why a run or a stability analysis could not start.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StepsError {
    /// A disturbance refers to a step outside the run, or is not finite.
    #[error("{0}")]
    InvalidPlan(String),
    /// The gait at the fixed point failed, or the map could not be evaluated near it.
    #[error(transparent)]
    Gait(#[from] GaitError),
    /// The touch-down is not a periodic gait of the policy (its take-off does not mirror it).
    #[error(
        "the gait at this touch-down is not periodic for policy {}: its apex map moves the apex by {} m, {} m/s (for SLIP, leave the attack angle at its periodic value)",
        policy.as_str(), crate::numfmt::Num(*dh_m), crate::numfmt::Num(*dvx_mps)
    )]
    NotPeriodic {
        /// The policy.
        policy: Policy,
        /// Change of apex height over one step, m.
        dh_m: f64,
        /// Change of apex speed over one step, m/s.
        dvx_mps: f64,
    },
}

impl StepsError {
    /// The cause in [`GaitError::kind`]'s vocabulary (plus `invalid-input` and
    /// `no-periodic-gait`).
    pub fn kind(&self) -> &'static str {
        match self {
            StepsError::InvalidPlan(_) => "invalid-input",
            StepsError::Gait(e) => e.kind(),
            StepsError::NotPeriodic { .. } => "no-periodic-gait",
        }
    }
}

/// A disturbance at one step: the ground under its foot rises by `rise_m` (negative: a step
/// down) relative to the previous step's, and its touch-down `vx` changes by `push_mps`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Disturbance {
    /// The step it acts at, counted from 1.
    pub step: usize,
    /// Ground height change under this step's foot, m.
    pub rise_m: f64,
    /// Touch-down horizontal velocity change, m/s.
    pub push_mps: f64,
}

/// What a run is asked to do.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct StepsPlan {
    /// The number of steps.
    pub steps: usize,
    /// Disturbances (several at one step add up).
    pub disturbances: Vec<Disturbance>,
    /// The ground by the foot's position (`None`: level, changed only by the disturbances'
    /// rises at their steps); with it no disturbance may carry a rise.
    pub ground: Option<Ground>,
}

impl StepsPlan {
    /// Refuses a disturbance outside steps `1..=steps` or one that is not finite.
    pub fn check(&self) -> Result<(), StepsError> {
        if self.steps == 0 {
            return Err(StepsError::InvalidPlan(
                "a run needs at least one step".into(),
            ));
        }
        for d in &self.disturbances {
            if d.step == 0 || d.step > self.steps {
                return Err(StepsError::InvalidPlan(format!(
                    "a disturbance at step {} lies outside the run's steps 1..{}",
                    d.step, self.steps
                )));
            }
            if !(d.rise_m.is_finite() && d.push_mps.is_finite()) {
                return Err(StepsError::InvalidPlan(format!(
                    "the disturbance at step {} is not finite",
                    d.step
                )));
            }
            if self.ground.is_some() && d.rise_m != 0.0 {
                return Err(StepsError::InvalidPlan(format!(
                    "a ground rise at step {} and a ground profile by the foot's position: give one of them",
                    d.step
                )));
            }
        }
        Ok(())
    }

    /// The ground rise and the push at `step` (zero where none is given).
    pub fn at(&self, step: usize) -> (f64, f64) {
        self.disturbances
            .iter()
            .filter(|d| d.step == step)
            .fold((0.0, 0.0), |(h, p), d| (h + d.rise_m, p + d.push_mps))
    }
}

/// Why a step failed: [`GaitError::kind`]'s cause and its message.
#[derive(Clone, Debug, PartialEq)]
pub struct StepFailure {
    /// The cause, e.g. `force-negative`, `no-touch-down`.
    pub kind: &'static str,
    /// A readable sentence.
    pub message: String,
}

impl From<&GaitError> for StepFailure {
    fn from(e: &GaitError) -> Self {
        StepFailure {
            kind: e.kind(),
            message: e.to_string(),
        }
    }
}

/// The stance of one step. SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepStance {
    /// The take-off state, in the frame of this step's foot.
    pub takeoff: TakeOff,
    /// Largest leg force, N.
    pub max_force_n: f64,
    /// Stance duration, s.
    pub stance_time_s: f64,
    /// Positive leg work `W`, J.
    pub work_j: f64,
    /// Signed leg work, J (the change of mechanical energy over the stance).
    pub signed_work_j: f64,
}

/// One step of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct StepRecord {
    /// Counted from 1.
    pub step: usize,
    /// Height of the ground under this step's foot above the first step's ground, m.
    pub ground_m: f64,
    /// The foot's horizontal position in the world frame, m: step 1's foot at 0, each next
    /// foot a step length further.
    pub foot_x_m: f64,
    /// The foot landed on a riser's edge (docs/model.md "Terrain by the foot's position": no
    /// tread was consistent and the upper one won); always false on the ground by step.
    pub foot_on_edge: bool,
    /// The push applied at this touch-down, m/s.
    pub push_mps: f64,
    /// The apex of the flight before this step (above the previous step's ground).
    pub apex_before: Apex,
    /// The flight that brought the body to this touch-down (`None` when step 1's flight
    /// from the start gait never reaches its ground: the run's one step is that failure).
    pub flight_before: Option<Flight>,
    /// The touch-down after the push (`None` when the push leaves no valid touch-down).
    pub touchdown: Option<TouchDown>,
    /// The stance, when it was feasible.
    pub stance: Option<StepStance>,
    /// The flight to the next touch-down, when it lands.
    pub flight_after: Option<Flight>,
    /// Foot to next foot, m: `x1 + vx1 tf + r0 sin(theta0')`, `theta0'` the next attack angle.
    pub step_length_m: Option<f64>,
    /// `W / (m g L)` over this step.
    pub cot: Option<f64>,
    /// Why this step failed (the run ends here).
    pub failure: Option<StepFailure>,
}

impl StepRecord {
    /// Whether the step completed: stance feasible and the next touch-down reached.
    pub fn feasible(&self) -> bool {
        self.failure.is_none()
    }
}

/// A run of many steps.
#[derive(Clone, Debug, PartialEq)]
pub struct StepsRun {
    /// The policy that planned the stances.
    pub policy: Policy,
    /// The attack angle of step 1 (the start gait's), rad; fixed throughout for the
    /// symmetric and SLIP policies (each step's own is in its touch-down).
    pub theta0: f64,
    /// The touch-down of the periodic gait the run started from.
    pub start: TouchDown,
    /// The apex of the periodic gait (before step 1, on level ground).
    pub start_apex: Apex,
    /// The steps taken; the last one carries the failure when the run stopped early.
    pub steps: Vec<StepRecord>,
}

impl StepsRun {
    /// Whether every step asked for completed.
    pub fn completed(&self, plan: &StepsPlan) -> bool {
        self.steps.len() == plan.steps && self.steps.iter().all(StepRecord::feasible)
    }
}

/// The most stances a policy that sees the ground plans for one step on a ground profile
/// before flying the last (docs/model.md "The deadbeat policy that sees the ground").
pub const MAX_SEEN_PLANS: usize = 8;

/// Runs `plan.steps` steps from the periodic gait at `start` (fixed attack angle
/// `start.theta0`), each stance planned by `stance` (the policy's planner: e.g.
/// `|td| pmb_gait::<F>(td, model, params, opts, ws)` for [`Policy::Symmetric`],
/// `|td| slip_gait_in(td, model, opts, ws)` for [`Policy::Slip`]).
pub fn run_steps(
    policy: Policy,
    start: &TouchDown,
    plan: &StepsPlan,
    model: &Model,
    mut stance: impl FnMut(&TouchDown) -> Result<Gait, GaitError>,
) -> Result<StepsRun, StepsError> {
    let theta0 = start.theta0;
    run_steps_with(
        policy,
        start,
        plan,
        model,
        |_| theta0,
        |_, td, _| stance(td).map_err(|e| (&e).into()),
    )
}

/// The flight from `takeoff` (its foot at world `foot_x`, on ground `ground`) to step
/// `next`'s touch-down at `theta`: over the plan's rise at `next`, or onto the plan's ground
/// profile. Gives the flight, the next ground's height and whether the foot is on an edge;
/// a failure carries the rise of the ground it could not reach.
fn land_next(
    plan: &StepsPlan,
    takeoff: &TakeOff,
    foot_x: f64,
    ground: f64,
    next: usize,
    theta: f64,
    model: &Model,
) -> Result<(Flight, f64, bool), NoLanding> {
    match &plan.ground {
        None => {
            let rise = plan.at(next).0;
            flight::from_takeoff(takeoff, theta, rise, model)
                .map(|f| (f, ground + rise, false))
                .map_err(|error| NoLanding {
                    error,
                    rise_m: rise,
                })
        }
        Some(g) => crate::terrain::land(g, takeoff, foot_x, ground, theta, model)
            .map(|l| (l.flight, l.tread.height_m, l.on_edge)),
    }
}

/// [`run_steps`] with the attack angle chosen per step: `attack(k)` is the angle of step
/// `k`'s touch-down (`k` from 1; `attack(1)` should be `start.theta0`, where the start gait
/// lands, and `attack(plan.steps + 1)` closes the last flight), and `stance(k, td, rise)` plans
/// step `k` (the deadbeat policy and the transitions of `crate::transition` steer both).
///
/// `rise` is the height of the next stance's ground above this one's as the policy sees it:
/// 0 unless [`Policy::sees_ground`]; for a policy that sees, the plan's rise at `k + 1`, or on
/// a ground profile the rise of the tread the planned flight lands on, found by planning
/// again (first for the previous step's rise, then for the tread each plan lands on) until a
/// stance lands on the tread it was planned for; when a plan lands on a tread already planned
/// for, or after [`MAX_SEEN_PLANS`] plans, the last plan is flown (docs/model.md "The deadbeat
/// policy that sees the ground").
pub fn run_steps_with(
    policy: Policy,
    start: &TouchDown,
    plan: &StepsPlan,
    model: &Model,
    mut attack: impl FnMut(usize) -> f64,
    mut stance: impl FnMut(usize, &TouchDown, f64) -> Result<Gait, StepFailure>,
) -> Result<StepsRun, StepsError> {
    policy.check()?;
    plan.check()?;
    // The periodic gait's take-off: the mirror of its touch-down.
    let mut takeoff = TakeOff {
        t: 0.0,
        x: -start.x0,
        y: start.y0,
        vx: start.vx0,
        vy: -start.vy0,
    };
    let mut steps = Vec::with_capacity(plan.steps);
    // The flight before step 1, on level ground (a disturbance at step 1 is in `at(1)`; on a
    // ground profile step 1's foot is at x = 0 on its reference height 0).
    let (rise1, _) = plan.at(1);
    let mut ground = rise1;
    let mut foot_x = 0.0;
    let mut on_edge = false;
    let mut theta = attack(1);
    let mut flight = match flight::from_takeoff(&takeoff, theta, rise1, model) {
        Ok(f) => f,
        Err(e) => {
            // The start gait is planned; the flight from it to step 1's ground is step 1's,
            // and its failure is a result as at any other step.
            steps.push(StepRecord {
                step: 1,
                ground_m: rise1,
                foot_x_m: foot_x,
                foot_on_edge: false,
                push_mps: plan.at(1).1,
                apex_before: Apex::of_takeoff(&takeoff, model),
                flight_before: None,
                touchdown: None,
                stance: None,
                flight_after: None,
                step_length_m: None,
                cot: None,
                failure: Some((&GaitError::from(e)).into()),
            });
            return Ok(StepsRun {
                policy,
                theta0: start.theta0,
                start: *start,
                start_apex: Apex::of_touchdown(start, model),
                steps,
            });
        }
    };
    // A seeing policy's first guess of the next rise on a profile: the last one landed.
    let mut guess = 0.0;
    'steps: for k in 1..=plan.steps {
        let (_, push) = plan.at(k);
        let mut rec = StepRecord {
            step: k,
            ground_m: ground,
            foot_x_m: foot_x,
            foot_on_edge: on_edge,
            push_mps: push,
            apex_before: flight.apex,
            flight_before: Some(flight),
            touchdown: None,
            stance: None,
            flight_after: None,
            step_length_m: None,
            cot: None,
            failure: None,
        };
        let vx0 = flight.vx_mps + push;
        let td = match TouchDown::new(theta, vx0, flight.vy_mps, model) {
            Ok(td) => td,
            Err(_) if vx0 <= 0.0 => {
                // A push that stops the body or sends it backward: valid input, and the
                // physical cause is that the body cannot pass over the foot.
                rec.failure = Some(StepFailure {
                    kind: "stops-before-mid-stance",
                    message: format!(
                        "infeasible: the push of {} m/s leaves a horizontal touch-down velocity of {} m/s, so the body never passes over the foot",
                        crate::numfmt::Num(push),
                        crate::numfmt::Num(vx0)
                    ),
                });
                steps.push(rec);
                break;
            }
            Err(e) => {
                rec.failure = Some((&GaitError::from(e)).into());
                steps.push(rec);
                break;
            }
        };
        rec.touchdown = Some(td);
        let next_theta = attack(k + 1);
        let seen_profile = policy.sees_ground() && plan.ground.is_some();
        let mut tried: Vec<f64> = Vec::new();
        let (gait, landing) = loop {
            let aim = match (policy.sees_ground(), &plan.ground) {
                (false, _) => 0.0,
                (true, None) => plan.at(k + 1).0,
                (true, Some(_)) => guess,
            };
            let gait = match stance(k, &td, aim) {
                Ok(g) => g,
                Err(e) => {
                    rec.failure = Some(e);
                    steps.push(rec);
                    break 'steps;
                }
            };
            let landing = land_next(
                plan,
                &gait.takeoff,
                foot_x,
                ground,
                k + 1,
                next_theta,
                model,
            );
            let landed = match &landing {
                Ok((_, next_ground, _)) => next_ground - ground,
                Err(n) => n.rise_m,
            };
            tried.push(aim);
            let settled = landed == aim || tried.contains(&landed);
            if seen_profile {
                guess = landed;
            }
            if !seen_profile || settled || tried.len() >= MAX_SEEN_PLANS {
                break (gait, landing);
            }
        };
        takeoff = gait.takeoff;
        rec.stance = Some(StepStance {
            takeoff,
            max_force_n: gait.max_force_n,
            stance_time_s: gait.stance_time_s,
            work_j: gait.work_j,
            signed_work_j: gait.signed_work_j,
        });
        theta = next_theta;
        match landing {
            Ok((f, next_ground, edge)) => {
                let length = f.step_length_m;
                rec.flight_after = Some(f);
                rec.step_length_m = Some(length);
                rec.cot = Some(gait.work_j / (model.weight() * length));
                flight = f;
                foot_x += length;
                ground = next_ground;
                on_edge = edge;
                steps.push(rec);
            }
            Err(n) => {
                rec.failure = Some((&GaitError::from(n.error)).into());
                steps.push(rec);
                break;
            }
        }
    }
    Ok(StepsRun {
        policy,
        theta0: start.theta0,
        start: *start,
        start_apex: Apex::of_touchdown(start, model),
        steps,
    })
}

/// The apex return map on level ground at attack angle `theta0`: from the apex `(h, vx)`
/// fall to the touch-down, plan the stance with `stance`, take off, and return the next
/// flight's apex (docs/model.md "Running many steps").
pub fn apex_map(
    apex: Apex,
    theta0: f64,
    model: &Model,
    stance: &mut impl FnMut(&TouchDown) -> Result<Gait, GaitError>,
) -> Result<Apex, GaitError> {
    let td = apex.touchdown(theta0, 0.0, model)?;
    let gait = stance(&td)?;
    Ok(Apex::of_takeoff(&gait.takeoff, model))
}

/// A complex number `[re, im]`.
pub type Complex = [f64; 2];

/// The eigenvalues of a 2x2 matrix `[[a, b], [c, d]]` in closed form (a complex pair when
/// the discriminant is negative), sorted by modulus, largest first.
pub fn eigenvalues_2x2(m: [[f64; 2]; 2]) -> [Complex; 2] {
    let half_tr = 0.5 * (m[0][0] + m[1][1]);
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    // disc = (a - d)^2 / 4 + b c, without the cancellation of tr^2 / 4 - det.
    let disc = 0.25 * (m[0][0] - m[1][1]).powi(2) + m[0][1] * m[1][0];
    let mut out = if disc >= 0.0 {
        let s = disc.sqrt();
        // The larger root without cancellation, the other from the determinant.
        let big = half_tr + s.copysign(half_tr);
        let small = if big != 0.0 { det / big } else { half_tr - s };
        [[big, 0.0], [small, 0.0]]
    } else {
        let s = (-disc).sqrt();
        [[half_tr, s], [half_tr, -s]]
    };
    let modulus = |z: &Complex| z[0].hypot(z[1]);
    if modulus(&out[1]) > modulus(&out[0]) {
        out.swap(0, 1);
    }
    out
}

/// The relative step of the central differences at solve tolerance `rtol`: `cbrt(rtol)`
/// balances the truncation error (`~ delta^2`) against the solve's error (`~ rtol / delta`).
pub fn difference_step(rtol: f64) -> f64 {
    rtol.cbrt()
}

/// The apex map's Jacobian and Floquet multipliers at a periodic gait.
#[derive(Clone, Debug, PartialEq)]
pub struct Stability {
    /// The policy.
    pub policy: Policy,
    /// The fixed point: the periodic gait's apex.
    pub apex: Apex,
    /// `|P(z*) - z*|` in height (m) and speed (m/s): how periodic the gait is.
    pub fixed_point_residual: [f64; 2],
    /// `d(h', vx') / d(h, vx)` by central differences at steps `delta_h_m`, `delta_vx_mps`
    /// halved (row `i` is output `i`; columns `h`, `vx`).
    pub jacobian: [[f64; 2]; 2],
    /// The steps of the coarser difference, m and m/s.
    pub delta: [f64; 2],
    /// The largest entry change of the Jacobian between steps `delta` and `delta / 2`: the
    /// estimated error of [`Stability::jacobian`] (a bound for its truncation error, which
    /// falls 4 times with the step halved, and of the order of the solve's noise / step).
    pub jacobian_error: f64,
    /// The eigenvalues `[re, im]`, sorted by modulus, largest first.
    pub multipliers: [Complex; 2],
    /// The largest change of a multiplier between the two steps: their estimated error.
    pub multiplier_error: f64,
    /// Indices of the multipliers within [`Stability::neutral_tolerance`] of 1: held there
    /// by a conserved quantity (SLIP's energy; the symmetric re-plan's energy and `vx`).
    pub neutral: Vec<usize>,
    /// `max(10 multiplier_error, 1e-6)`: the distance from 1 within which a multiplier is
    /// counted as neutral.
    pub neutral_tolerance: f64,
    /// Every multiplier that is not neutral lies inside the unit circle.
    pub stable: bool,
}

/// Linearises `map` at the fixed point `apex` by central differences with relative step
/// `rel_step` (of `h` and of `vx`), and again with the steps halved; the finer Jacobian is
/// kept and the change between the two is its estimated error.
pub fn stability(
    policy: Policy,
    apex: Apex,
    rel_step: f64,
    mut map: impl FnMut(Apex) -> Result<Apex, GaitError>,
) -> Result<Stability, StepsError> {
    policy.check()?;
    let image = map(apex)?;
    let residual = [
        (image.height_m - apex.height_m).abs(),
        (image.vx_mps - apex.vx_mps).abs(),
    ];
    let delta = [
        rel_step * apex.height_m.abs().max(1.0),
        rel_step * apex.vx_mps.abs().max(1.0),
    ];
    let mut jacobian_at = |scale: f64| -> Result<[[f64; 2]; 2], GaitError> {
        let mut j = [[0.0; 2]; 2];
        for (col, d) in delta.iter().enumerate() {
            let d = d * scale;
            let shift = |s: f64| {
                let mut a = apex;
                if col == 0 {
                    a.height_m += s;
                } else {
                    a.vx_mps += s;
                }
                a
            };
            let plus = map(shift(d))?;
            let minus = map(shift(-d))?;
            j[0][col] = (plus.height_m - minus.height_m) / (2.0 * d);
            j[1][col] = (plus.vx_mps - minus.vx_mps) / (2.0 * d);
        }
        Ok(j)
    };
    let coarse = jacobian_at(1.0)?;
    let fine = jacobian_at(0.5)?;
    let jacobian_error = (0..4)
        .map(|i| (coarse[i / 2][i % 2] - fine[i / 2][i % 2]).abs())
        .fold(0.0, f64::max);
    let multipliers = eigenvalues_2x2(fine);
    let other = eigenvalues_2x2(coarse);
    let multiplier_error = (0..2)
        .map(|i| (multipliers[i][0] - other[i][0]).hypot(multipliers[i][1] - other[i][1]))
        .fold(0.0, f64::max);
    let neutral_tolerance = (10.0 * multiplier_error).max(1e-6);
    let neutral: Vec<usize> = (0..2)
        .filter(|&i| (multipliers[i][0] - 1.0).hypot(multipliers[i][1]) <= neutral_tolerance)
        .collect();
    let stable = (0..2)
        .filter(|i| !neutral.contains(i))
        .all(|i| multipliers[i][0].hypot(multipliers[i][1]) < 1.0);
    Ok(Stability {
        policy,
        apex,
        fixed_point_residual: residual,
        jacobian: fine,
        delta,
        jacobian_error,
        multipliers,
        multiplier_error,
        neutral,
        neutral_tolerance,
        stable,
    })
}

/// [`stability`] of `policy`'s apex map at the periodic gait at `td`, at the step
/// [`difference_step`]`(rtol)`; refuses (`no-periodic-gait`) a gait whose apex map moves its
/// apex by more than `max(1e3 rtol, 1e-6)` (relative to `1 + |value|`).
pub fn stability_at(
    policy: Policy,
    td: &TouchDown,
    model: &Model,
    rtol: f64,
    mut stance: impl FnMut(&TouchDown) -> Result<Gait, GaitError>,
) -> Result<Stability, StepsError> {
    policy.check()?;
    let apex = Apex::of_touchdown(td, model);
    let theta0 = td.theta0;
    let s = stability(policy, apex, difference_step(rtol), |a| {
        apex_map(a, theta0, model, &mut stance)
    })?;
    let tol = (1e3 * rtol).max(1e-6);
    let [dh, dv] = s.fixed_point_residual;
    if dh > tol * (1.0 + apex.height_m.abs()) || dv > tol * (1.0 + apex.vx_mps.abs()) {
        return Err(StepsError::NotPeriodic {
            policy,
            dh_m: dh,
            dvx_mps: dv,
        });
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::{GaitOptions, pmb_gait};
    use crate::handwritten::HandTunedQuartic;
    use crate::stance::Workspace;
    use crate::test_support::reference;

    #[test]
    fn eigenvalues_of_known_matrices() {
        let e = eigenvalues_2x2([[2.0, 0.0], [0.0, 0.5]]);
        assert_eq!(e, [[2.0, 0.0], [0.5, 0.0]]);
        // A rotation by 30 deg scaled by 0.9: 0.9 e^(+-i pi/6).
        let (c, s) = (
            0.9 * (30f64).to_radians().cos(),
            0.9 * (30f64).to_radians().sin(),
        );
        let e = eigenvalues_2x2([[c, -s], [s, c]]);
        assert!((e[0][0] - c).abs() < 1e-15 && (e[0][1].abs() - s).abs() < 1e-15);
        assert_eq!(e[0][1], -e[1][1]);
        // Negative and positive real: sorted by modulus.
        let e = eigenvalues_2x2([[0.3, 0.0], [0.0, -1.5]]);
        assert_eq!(e, [[-1.5, 0.0], [0.3, 0.0]]);
    }

    #[test]
    fn apex_touchdown_and_flight_are_ballistic() {
        let (td, model) = reference();
        let apex = Apex::of_touchdown(&td, &model);
        let back = apex.touchdown(td.theta0, 0.0, &model).unwrap();
        assert!((back.vy0 - td.vy0).abs() < 1e-14 && back.vx0 == td.vx0);
        let low = Apex {
            height_m: 0.5,
            ..apex
        };
        assert_eq!(
            low.touchdown(td.theta0, 0.0, &model).unwrap_err().kind(),
            "no-touch-down"
        );
        let to = TakeOff {
            t: 0.2,
            x: -td.x0,
            y: td.y0,
            vx: td.vx0,
            vy: -td.vy0,
        };
        let f = flight::from_takeoff(&to, td.theta0, 0.0, &model).unwrap();
        assert!((f.time_s - 2.0 * 0.5 / model.gravity).abs() < 1e-15);
        assert!((f.vy_mps - td.vy0).abs() < 1e-15);
    }

    #[test]
    fn symmetric_run_repeats_on_level_ground() {
        let (td, model) = reference();
        let mut ws = Workspace::new();
        let opts = GaitOptions::default();
        let plan = StepsPlan {
            steps: 3,
            ground: None,
            disturbances: vec![],
        };
        let run = run_steps(Policy::Symmetric, &td, &plan, &model, |t| {
            pmb_gait::<HandTunedQuartic>(t, &model, &[], &opts, &mut ws)
        })
        .unwrap();
        assert!(run.completed(&plan));
        for s in &run.steps {
            let a = s.flight_after.unwrap().apex;
            assert!((a.height_m - run.start_apex.height_m).abs() < 1e-9, "{s:?}");
            assert!((a.vx_mps - run.start_apex.vx_mps).abs() < 1e-9, "{s:?}");
        }
    }
}
