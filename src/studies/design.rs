//! Constrained design (docs/model.md "A robot's leg and its limits"): a family's free
//! parameters and the touch-down chosen to minimise one metric subject to limits on others,
//! by Kraft's SLSQP (the `slsqp` crate) from the best points of a coarse grid.
//!
//! Gradients are exact where the gait has them (`FamilyRef::gait_gradient`: a stance planned
//! in x, ending at the mirror point, of a compiled family; docs/model.md "Exact gradients of a
//! design"), from the same gait as the values; elsewhere central differences of the metrics
//! in the box-scaled variables. The multipliers and the KKT residual are computed afterwards
//! at the returned point from the same gradients, and the returned point is checked against
//! every limit at `LIMIT_RTOL`.

use std::cell::RefCell;
use std::time::Instant;

use crate::studies::family::FamilyRef;
use pmb_core::gait::{Direction, Gait, GaitDerivative, GaitError, GaitOptions, NoGradient};
use pmb_core::nalgebra::{DMatrix, DVector};
use pmb_core::numfmt::Num;
use pmb_core::stance::Workspace;
use pmb_core::{Model, TouchDown};

/// A gait's number that can be minimised or limited, by the name used on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    /// Cost of transport `W / (m g L)`, 1.
    Cot,
    /// The largest leg force, N.
    MaxForce,
    /// The largest knee torque of the leg, N m.
    KneeTorque,
    /// The largest motor torque (knee torque over the gear), N m.
    MotorTorque,
    /// The fastest knee speed, rad/s.
    KneeSpeed,
    /// Positive leg work over the stance, J.
    Work,
    /// The peak leg power, W.
    PeakPower,
    /// Steps per second `1 / (T + tf)`, Hz.
    StepFrequency,
    /// The largest `|Fx / Fy|` over the stance, 1.
    Friction,
}

impl Metric {
    /// Every metric, in the order `--help` lists them.
    pub const ALL: [Metric; 9] = [
        Metric::Cot,
        Metric::MaxForce,
        Metric::KneeTorque,
        Metric::MotorTorque,
        Metric::KneeSpeed,
        Metric::Work,
        Metric::PeakPower,
        Metric::StepFrequency,
        Metric::Friction,
    ];

    /// The command-line name.
    pub fn as_str(self) -> &'static str {
        match self {
            Metric::Cot => "cot",
            Metric::MaxForce => "max-force",
            Metric::KneeTorque => "knee-torque",
            Metric::MotorTorque => "motor-torque",
            Metric::KneeSpeed => "knee-speed",
            Metric::Work => "work",
            Metric::PeakPower => "peak-power",
            Metric::StepFrequency => "step-frequency",
            Metric::Friction => "friction",
        }
    }

    /// The unit it is given in.
    pub fn unit(self) -> &'static str {
        match self {
            Metric::Cot | Metric::Friction => "1",
            Metric::MaxForce => "N",
            Metric::KneeTorque | Metric::MotorTorque => "N m",
            Metric::KneeSpeed => "rad/s",
            Metric::Work => "J",
            Metric::PeakPower => "W",
            Metric::StepFrequency => "Hz",
        }
    }

    /// The metric of a command-line name.
    pub fn parse(name: &str) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.as_str() == name.trim())
    }

    /// Whether it needs the leg's knee.
    pub fn needs_leg(self) -> bool {
        matches!(
            self,
            Metric::KneeTorque | Metric::MotorTorque | Metric::KneeSpeed
        )
    }

    /// Its derivative along one direction of a gait ([`GaitDerivative`]).
    pub fn of_derivative(self, d: &GaitDerivative) -> f64 {
        match self {
            Metric::Cot => d.cot,
            Metric::MaxForce => d.max_force_n,
            Metric::KneeTorque => d.max_knee_torque_nm,
            Metric::MotorTorque => d.max_motor_torque_nm,
            Metric::KneeSpeed => d.max_knee_speed_radps,
            Metric::Work => d.work_j,
            Metric::PeakPower => d.peak_power_w,
            Metric::StepFrequency => d.step_frequency_hz,
            Metric::Friction => d.max_friction_ratio,
        }
    }

    /// Its value on a gait (NaN where the gait has no knee for a knee metric).
    pub fn of(self, g: &Gait) -> f64 {
        let knee = g.leg.as_ref().and_then(|l| l.knee.as_ref().ok());
        match self {
            Metric::Cot => g.cot,
            Metric::MaxForce => g.max_force_n,
            Metric::KneeTorque => knee.map_or(f64::NAN, |k| k.max_knee_torque_nm),
            Metric::MotorTorque => knee.map_or(f64::NAN, |k| k.max_motor_torque_nm),
            Metric::KneeSpeed => knee.map_or(f64::NAN, |k| k.max_knee_speed_radps),
            Metric::Work => g.work_j,
            Metric::PeakPower => g.peak_power_w,
            Metric::StepFrequency => 1.0 / (g.stance_time_s + g.flight_time_s),
            Metric::Friction => g.max_friction_ratio,
        }
    }
}

/// What a decision variable sets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Variable {
    /// The family's free parameter of this index.
    Param(usize),
    /// The attack angle, deg.
    Theta0Deg,
    /// The velocity angle below the horizontal, deg (at the fixed touch-down speed).
    Beta0Deg,
    /// The vertical touch-down velocity, m/s (at the fixed horizontal one).
    Vy,
}

/// One decision variable and its box.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    /// The name as given (`a`, `theta0-deg`, `beta0-deg`, `vy`): the JSON's key.
    pub name: String,
    /// What it sets.
    pub variable: Variable,
    /// The box's lower end (the variable's unit: deg, m/s, or the parameter's).
    pub lo: f64,
    /// The box's upper end.
    pub hi: f64,
}

/// `metric <= value` or `metric >= value`.
#[derive(Clone, Debug, PartialEq)]
pub struct Limit {
    /// As written (`knee-torque<=300`).
    pub text: String,
    /// The metric limited.
    pub metric: Metric,
    /// `true` for `<=`.
    pub at_most: bool,
    /// The limit, in the metric's unit.
    pub value: f64,
}

impl Limit {
    /// Parses `NAME<=V` or `NAME>=V`.
    pub fn parse(text: &str) -> Result<Limit, String> {
        let (name, at_most, value) = if let Some((n, v)) = text.split_once("<=") {
            (n, true, v)
        } else if let Some((n, v)) = text.split_once(">=") {
            (n, false, v)
        } else {
            return Err(format!(
                "`{text}`: a limit is NAME<=VALUE or NAME>=VALUE (e.g. 'knee-torque<=300')"
            ));
        };
        let metric = Metric::parse(name).ok_or_else(|| {
            format!(
                "`{text}`: unknown metric `{}` (known: {})",
                name.trim(),
                metric_names()
            )
        })?;
        let value: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| format!("`{text}`: `{}` is not a finite number", value.trim()))?;
        if value == 0.0 {
            return Err(format!(
                "`{text}`: a limit of 0 cannot be held relative to its size; every metric here is positive"
            ));
        }
        Ok(Limit {
            text: text.trim().to_string(),
            metric,
            at_most,
            value,
        })
    }

    /// The scaled constraint `c <= 0`: the excess over the limit relative to it.
    fn scaled(&self, v: f64) -> f64 {
        let excess = if self.at_most {
            v - self.value
        } else {
            self.value - v
        };
        excess / self.value.abs()
    }
}

/// The metric names, comma-separated.
pub fn metric_names() -> String {
    Metric::ALL.map(|m| m.as_str()).join(", ")
}

/// A design problem: the family, the fixed inputs, the decision variables, the objective and
/// the limits.
#[derive(Clone, Debug)]
pub struct DesignProblem {
    /// The family designed.
    pub family: FamilyRef,
    /// Body, leg length, stiffness, gravity.
    pub model: Model,
    /// The family's parameters where not decided (its defaults or `--param NAME=VALUE`).
    pub params: Vec<f64>,
    /// The touch-down where not decided: attack angle, rad, and velocity.
    pub touchdown: TouchDown,
    /// The decision variables, each in its box.
    pub decisions: Vec<Decision>,
    /// What to minimise.
    pub objective: Metric,
    /// The limits to meet.
    pub limits: Vec<Limit>,
    /// The gait options (the leg among them; verification is run at the optimum only).
    pub options: GaitOptions,
    /// Grid points per decision variable of the global phase.
    pub grid: usize,
}

impl Variable {
    /// A touch-down variable's name as the command line writes it (`None` for a parameter).
    pub fn touchdown_name(self) -> Option<&'static str> {
        match self {
            Variable::Theta0Deg => Some("theta0-deg"),
            Variable::Beta0Deg => Some("beta0-deg"),
            Variable::Vy => Some("vy"),
            Variable::Param(_) => None,
        }
    }

    /// The touch-down variable of a name as the command line writes it.
    pub fn touchdown(name: &str) -> Option<Variable> {
        [Variable::Theta0Deg, Variable::Beta0Deg, Variable::Vy]
            .into_iter()
            .find(|v| v.touchdown_name() == Some(name.trim()))
    }
}

/// The index of the parameter `name` among `names`, or a message naming the ones there are.
pub fn param_index(names: &[&str], name: &str) -> Result<usize, String> {
    names.iter().position(|n| *n == name).ok_or_else(|| {
        format!(
            "{name}: no such parameter (the family has: {})",
            if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            }
        )
    })
}

/// A set of decisions that is not one problem: the message, and the decision it names (its
/// index), if one.
#[derive(Clone, Debug, PartialEq)]
pub struct DecisionError {
    /// The decision the message is about.
    pub decision: Option<usize>,
    /// What is wrong, naming the decision.
    pub message: String,
}

/// Checks a set of decisions as one problem: no name twice, `beta0-deg` and `vy` not both
/// (they set the same velocity), each box finite and ordered, the touch-down variables' boxes
/// inside the touch-down's range. The message names the decision (the command line prefixes
/// its flag).
pub fn check_decisions(decisions: &[Decision]) -> Result<(), DecisionError> {
    let about = |k: usize, message: String| DecisionError {
        decision: Some(k),
        message,
    };
    for (k, d) in decisions.iter().enumerate() {
        if decisions[..k].iter().any(|e| e.name == d.name) {
            return Err(about(k, format!("{}: given twice", d.name)));
        }
        if !(d.lo.is_finite() && d.hi.is_finite() && d.lo < d.hi) {
            return Err(about(
                k,
                format!(
                    "{}: the box [{}, {}] must be finite with LO < HI",
                    d.name,
                    Num(d.lo),
                    Num(d.hi)
                ),
            ));
        }
    }
    let has = |v: Variable| decisions.iter().any(|d| d.variable == v);
    if has(Variable::Beta0Deg) && has(Variable::Vy) {
        return Err(DecisionError {
            decision: None,
            message:
                "beta0-deg (at a fixed speed) and vy (at a fixed vx) set the same velocity: give one"
                    .into(),
        });
    }
    let inside = |lo: f64, hi: f64, ok: &dyn Fn(f64) -> bool| ok(lo) && ok(hi);
    for (k, d) in decisions.iter().enumerate() {
        let fits = match d.variable {
            Variable::Theta0Deg => inside(d.lo, d.hi, &|x| x > 0.0 && x < 90.0),
            Variable::Beta0Deg => inside(d.lo, d.hi, &|x| (0.0..90.0).contains(&x)),
            Variable::Vy => inside(d.lo, d.hi, &|x| x <= 0.0),
            Variable::Param(_) => true,
        };
        if !fits {
            return Err(about(
                k,
                format!(
                    "{}: [{}, {}] leaves the touch-down's range (theta0-deg in (0, 90), beta0-deg in [0, 90), vy <= 0)",
                    d.name,
                    Num(d.lo),
                    Num(d.hi)
                ),
            ));
        }
    }
    Ok(())
}

impl DesignProblem {
    /// A problem over `family` at `touchdown` (the touch-down variables not decided keep its
    /// values), minimising `objective`: the family's default parameters, unverified gaits at
    /// rtol 1e-10 (the answer's gait verified), 9 grid points per variable. Decisions come
    /// from [`Self::param`] and [`Self::vary`], limits from [`Self::subject_to`]; then
    /// [`Self::solve`].
    ///
    /// ```
    /// use pmb::catalog::FamilyName;
    /// use pmb::studies::design::{DesignProblem, Metric, Variable};
    /// use pmb::{Model, TouchDown};
    ///
    /// let model = Model::PAPER;
    /// let td = TouchDown::new(17.83f64.to_radians(), 3.0, -0.5, &model)?;
    /// let r = DesignProblem::new(FamilyName::FreeSextic.into(), model, td, Metric::Cot)
    ///     .param("a", -20.0, 5.0)?
    ///     .vary(Variable::Theta0Deg, 10.0, 30.0)?
    ///     .subject_to("step-frequency<=3.2")?
    ///     .subject_to("knee-torque<=250")?
    ///     .solve()?;
    /// assert!(r.converged && r.limits.iter().all(|l| l.active));
    /// assert_eq!(r.exact_gradients, r.gradient_evaluations);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(family: FamilyRef, model: Model, touchdown: TouchDown, objective: Metric) -> Self {
        let params = family.params().1.to_vec();
        DesignProblem {
            family,
            model,
            params,
            touchdown,
            decisions: Vec::new(),
            objective,
            limits: Vec::new(),
            options: GaitOptions::new(1e-10),
            grid: 9,
        }
    }

    fn decide(
        mut self,
        name: &str,
        variable: Variable,
        lo: f64,
        hi: f64,
    ) -> Result<Self, DesignError> {
        self.decisions.push(Decision {
            name: name.to_string(),
            variable,
            lo,
            hi,
        });
        check_decisions(&self.decisions).map_err(|e| DesignError::Setup(e.message))?;
        Ok(self)
    }

    /// Decides the family's parameter `name` in `[lo, hi]`.
    pub fn param(self, name: &str, lo: f64, hi: f64) -> Result<Self, DesignError> {
        let i = param_index(self.family.params().0, name).map_err(DesignError::Setup)?;
        self.decide(name, Variable::Param(i), lo, hi)
    }

    /// Decides a touch-down variable in `[lo, hi]` (deg for the angles, m/s for `vy`).
    pub fn vary(self, variable: Variable, lo: f64, hi: f64) -> Result<Self, DesignError> {
        let name = variable.touchdown_name().ok_or_else(|| {
            DesignError::Setup("a family parameter is decided by name with `param`".into())
        })?;
        self.decide(name, variable, lo, hi)
    }

    /// Adds a limit as the command line writes it (`knee-torque<=300`).
    pub fn subject_to(mut self, limit: &str) -> Result<Self, DesignError> {
        self.limits
            .push(Limit::parse(limit).map_err(DesignError::Setup)?);
        Ok(self)
    }

    /// Holds a parameter not decided at `value` (its default otherwise).
    pub fn hold(mut self, name: &str, value: f64) -> Result<Self, DesignError> {
        let i = param_index(self.family.params().0, name).map_err(DesignError::Setup)?;
        self.params[i] = value;
        Ok(self)
    }

    /// The gait options (tolerance, planner, leg).
    pub fn with_options(self, options: GaitOptions) -> Self {
        DesignProblem { options, ..self }
    }

    /// Grid points per decision variable of the global phase.
    pub fn with_grid(self, grid: usize) -> Self {
        DesignProblem { grid, ..self }
    }

    /// [`solve`] without progress.
    pub fn solve(&self) -> Result<DesignResult, DesignError> {
        solve(self, &|_| {})
    }
}

/// How well every limit must hold at the returned point, relative to the limit.
pub const LIMIT_RTOL: f64 = 1e-9;
/// The central-difference step in the box-scaled variables (each in [0, 1]).
pub const DIFF_STEP: f64 = 1e-5;
/// Local solves that must end at a KKT point before the search stops.
pub const STARTS: usize = 3;
/// The most local solves tried.
pub const MAX_STARTS: usize = 8;
/// The local solver's budget of objective evaluations per start.
pub const MAX_EVALS: usize = 200;
/// SLSQP runs per start at most (each from where the last stopped).
pub const POLISH_PASSES: usize = 3;
/// The relative KKT residual below which the answer is reported as a verified local optimum.
pub const KKT_TOL: f64 = 1e-4;
/// Scaled constraint values within this of 0 count as active.
pub const ACTIVE_TOL: f64 = 1e-6;

/// A limit at the optimum.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitAt {
    /// The limit as written.
    pub text: String,
    /// The metric's value there.
    pub value: f64,
    /// Whether it holds with equality at the optimum (scaled within `ACTIVE_TOL`).
    pub active: bool,
    /// The objective's decrease per unit the limit is relaxed (objective unit per limit
    /// unit; 0 for an inactive limit).
    pub multiplier: f64,
}

/// The answer.
#[derive(Clone, Debug)]
pub struct DesignResult {
    /// Each decision's value, by name, in the order given.
    pub optimum: Vec<(String, f64)>,
    /// The objective's value at the optimum, in its unit.
    pub objective: f64,
    /// Each limit at the optimum.
    pub limits: Vec<LimitAt>,
    /// Which decisions end on a bound of their box.
    pub at_bound: Vec<(String, bool)>,
    /// `|grad L|` over the free coordinates relative to `|grad f|` (box-scaled variables).
    pub kkt_residual: f64,
    /// Gradient evaluations in all: exact ones (one gait each) and central differences
    /// (`2 n + 1` gaits each).
    pub gradient_evaluations: usize,
    /// How many of them were exact.
    pub exact_gradients: usize,
    /// Why a gradient was differenced instead, when one was (the first reason met).
    pub differenced_because: Option<&'static str>,
    /// Gaits run in all.
    pub gaits: usize,
    /// Local solves started.
    pub starts: usize,
    /// Whether the KKT conditions hold at the answer to [`KKT_TOL`]: a verified local optimum
    /// of the stated problem. `false`: the point meets every limit and is the best found, but
    /// the solver stopped short of the optimality conditions (a metric may be non-smooth
    /// there, e.g. where two force humps trade places).
    pub converged: bool,
    /// SLSQP's termination statuses, one per run.
    pub statuses: Vec<String>,
    /// Wall time of the whole solve, s.
    pub wall_time_s: f64,
    /// The verified gait at the optimum.
    pub gait: Gait,
}

/// Why there is no answer.
#[derive(Clone, Debug, thiserror::Error)]
pub enum DesignError {
    /// The problem as stated cannot be set up.
    #[error("{0}")]
    Setup(String),
    /// No point met every limit: the least-violated one and the limit it misses most.
    #[error(
        "no design meets every limit: the least-violated point found ({}) misses `{limit}` ({metric} = {} {unit}); {} gaits tried",
        point.iter().map(|(n, v)| format!("{n} = {}", Num(*v))).collect::<Vec<_>>().join(", "),
        Num(*value),
        gaits
    )]
    Infeasible {
        /// The decision at the least-violated point.
        point: Vec<(String, f64)>,
        /// The limit it misses most, as written.
        limit: String,
        /// That limit's metric.
        metric: &'static str,
        /// Its unit.
        unit: &'static str,
        /// The metric's value there.
        value: f64,
        /// Gaits run in all.
        gaits: usize,
    },
    /// No gait could be planned anywhere on the grid.
    #[error(
        "no gait could be planned at any of the {points} grid points (the last failure: {last})"
    )]
    NoGait {
        /// How many grid points were tried.
        points: usize,
        /// The last point's failure.
        last: GaitError,
    },
    /// The optimum's verified gait failed (its kind).
    #[error(transparent)]
    Gait(#[from] GaitError),
}

impl DesignError {
    /// The failure in the gait's vocabulary (`limits-infeasible` when no point meets the limits).
    pub fn kind(&self) -> &'static str {
        match self {
            DesignError::Setup(_) => "usage",
            DesignError::Infeasible { .. } => "limits-infeasible",
            DesignError::NoGait { last, .. } => last.kind(),
            DesignError::Gait(e) => e.kind(),
        }
    }
}

/// The metrics of one gait: objective first, then each limit's metric.
type Values = Vec<f64>;

struct Evaluator<'a> {
    problem: &'a DesignProblem,
    ws: Workspace,
    gaits: usize,
    gradients: usize,
    exact: usize,
    why_differenced: Option<NoGradient>,
    /// The last point evaluated with its gradients: `(u, values, d values / d u_i)`.
    cache: Option<(Vec<f64>, Option<Values>, Vec<Values>)>,
}

impl<'a> Evaluator<'a> {
    fn new(problem: &'a DesignProblem) -> Self {
        Evaluator {
            problem,
            ws: Workspace::new(),
            gaits: 0,
            gradients: 0,
            exact: 0,
            why_differenced: None,
            cache: None,
        }
    }

    fn decode(&self, u: &[f64]) -> (TouchDown, Vec<f64>) {
        let p = self.problem;
        let mut params = p.params.clone();
        let td = p.touchdown;
        let (mut theta0, mut vx, mut vy) = (td.theta0, td.vx0, td.vy0);
        let speed = td.speed();
        let mut beta0 = None;
        for (d, &ui) in p.decisions.iter().zip(u) {
            let x = d.lo + ui.clamp(0.0, 1.0) * (d.hi - d.lo);
            match d.variable {
                Variable::Param(i) => params[i] = x,
                Variable::Theta0Deg => theta0 = x.to_radians(),
                Variable::Beta0Deg => beta0 = Some(x.to_radians()),
                Variable::Vy => vy = x,
            }
        }
        if let Some(b) = beta0 {
            (vx, vy) = (speed * b.cos(), -speed * b.sin());
        }
        let td = TouchDown::new(theta0, vx, vy, &p.model).unwrap_or(TouchDown {
            theta0: f64::NAN,
            ..td
        });
        (td, params)
    }

    /// The objective and limits' metrics at `u`, or `None` where no gait is planned.
    fn values(&mut self, u: &[f64]) -> Result<Values, GaitError> {
        let (td, params) = self.decode(u);
        self.gaits += 1;
        let p = self.problem;
        let g = p
            .family
            .gait(&td, &p.model, &params, &p.options, &mut self.ws)?;
        Ok(self.metric_values(&g))
    }

    /// The direction of each decision per unit of its box-scaled variable at `td`, in the
    /// family's parameters and the touch-down `(x0, y0, vx0, vy0)`: `x0 = -r0 sin theta0`,
    /// `y0 = r0 cos theta0`, `(vx0, vy0) = s (cos beta0, -sin beta0)`.
    fn directions(&self, td: &TouchDown) -> Vec<Direction> {
        let p = self.problem;
        let r0 = p.model.leg_length;
        let (speed, beta0) = (td.speed(), (-td.vy0).atan2(td.vx0));
        p.decisions
            .iter()
            .map(|d| {
                let w = d.hi - d.lo;
                let mut params = vec![0.0; p.params.len()];
                let touchdown = match d.variable {
                    Variable::Param(i) => {
                        params[i] = w;
                        [0.0; 4]
                    }
                    Variable::Theta0Deg => {
                        let k = w.to_radians();
                        let t = td.theta0;
                        [-r0 * t.cos() * k, -r0 * t.sin() * k, 0.0, 0.0]
                    }
                    Variable::Beta0Deg => {
                        let k = w.to_radians();
                        [0.0, 0.0, -speed * beta0.sin() * k, -speed * beta0.cos() * k]
                    }
                    Variable::Vy => [0.0, 0.0, 0.0, w],
                };
                Direction { params, touchdown }
            })
            .collect()
    }

    /// The metrics of a gait: objective first, then each limit's.
    fn metric_values(&self, g: &Gait) -> Values {
        self.problem.metrics().map(|m| m.of(g)).collect()
    }

    /// Values and their gradients at `u`, cached: exact from the one gait where it has them,
    /// else central differences (one-sided at a bound).
    fn with_gradient(&mut self, u: &[f64]) -> (Option<Values>, Vec<Values>) {
        if let Some((cu, v, d)) = &self.cache
            && cu == u
        {
            return (v.clone(), d.clone());
        }
        self.gradients += 1;
        let (td, params) = self.decode(u);
        let dirs = self.directions(&td);
        self.gaits += 1;
        let p = self.problem;
        let v =
            match p
                .family
                .gait_gradient(&td, &p.model, &params, &p.options, &mut self.ws, &dirs)
            {
                Ok((g, Ok(ds))) => {
                    self.exact += 1;
                    let v = self.metric_values(&g);
                    let grads: Vec<Values> = ds
                        .iter()
                        .map(|d| p.metrics().map(|m| m.of_derivative(d)).collect())
                        .collect();
                    self.cache = Some((u.to_vec(), Some(v.clone()), grads.clone()));
                    return (Some(v), grads);
                }
                Ok((g, Err(why))) => {
                    self.why_differenced.get_or_insert(why);
                    Some(self.metric_values(&g))
                }
                Err(_) => None,
            };
        let mut grads = Vec::with_capacity(u.len());
        for i in 0..u.len() {
            let (mut up, mut down) = (u.to_vec(), u.to_vec());
            up[i] = (u[i] + DIFF_STEP).min(1.0);
            down[i] = (u[i] - DIFF_STEP).max(0.0);
            let h = up[i] - down[i];
            let d = match (self.values(&up), self.values(&down)) {
                (Ok(a), Ok(b)) if h > 0.0 => a.iter().zip(&b).map(|(a, b)| (a - b) / h).collect(),
                _ => vec![f64::NAN; 1 + self.problem.limits.len()],
            };
            grads.push(d);
        }
        self.cache = Some((u.to_vec(), v.clone(), grads.clone()));
        (v, grads)
    }
}

/// The scaled objective and constraints of a point's values: `f / f_scale`, `c_j <= 0`.
fn scaled(p: &DesignProblem, v: &[f64], f_scale: f64) -> (f64, Vec<f64>) {
    let f = v[0] / f_scale;
    let c = p
        .limits
        .iter()
        .zip(&v[1..])
        .map(|(l, &x)| l.scaled(x))
        .collect();
    (f, c)
}

/// The largest scaled violation (0 when every limit holds), NaN-safe (NaN counts as +inf).
fn violation(c: &[f64]) -> f64 {
    c.iter()
        .map(|&x| {
            if x.is_nan() {
                f64::INFINITY
            } else {
                x.max(0.0)
            }
        })
        .fold(0.0, f64::max)
}

/// What an infeasible trial point returns to the solver: far worse than any feasible one.
const PENALTY: f64 = 1e3;

impl DesignProblem {
    /// The problem as every trial point is evaluated: unverified gaits without a series, with
    /// the default leg where a metric needs a knee, and the leg a limit (a point it cannot
    /// carry is infeasible).
    /// The metrics a trial point is measured by: the objective, then each limit's.
    fn metrics(&self) -> impl Iterator<Item = Metric> + '_ {
        std::iter::once(self.objective).chain(self.limits.iter().map(|l| l.metric))
    }

    fn as_evaluated(&self) -> DesignProblem {
        let needs_leg = self.metrics().any(Metric::needs_leg);
        let mut options = self.options;
        options.verify = false;
        options.series = None;
        if needs_leg && options.leg.is_none() {
            options.leg = Some(pmb_core::leg::Leg::DEFAULT);
        }
        options.leg_required = true;
        DesignProblem {
            options,
            ..self.clone()
        }
    }

    /// What the solver sees at a point `u` of the box-scaled variables (each in `[0, 1]`):
    /// the objective's and the limits' values (`None` where no gait is planned), their
    /// derivatives in each `u_i` (`[i][k]`: variable `i`, value `k`), and whether those are
    /// exact (else central differences).
    pub fn gradient_at(&self, u: &[f64]) -> (Option<Vec<f64>>, Vec<Vec<f64>>, bool) {
        let local = self.as_evaluated();
        let mut ev = Evaluator::new(&local);
        let (v, d) = ev.with_gradient(u);
        (v, d, ev.exact == 1)
    }
}

/// Solves the design problem: a grid of `grid^n` points (capped at 4096), the best
/// [`STARTS`] of them (feasible by objective, then by least violation) refined by SLSQP, the
/// best feasible answer verified and explained (multipliers, KKT residual).
pub fn solve(
    problem: &DesignProblem,
    on_progress: &dyn Fn(usize),
) -> Result<DesignResult, DesignError> {
    let started = Instant::now();
    let n = problem.decisions.len();
    if n == 0 {
        return Err(DesignError::Setup(
            "nothing to decide: give at least one --param NAME=LO:HI or --vary NAME=LO:HI".into(),
        ));
    }
    let local = problem.as_evaluated();
    let options = local.options;
    let ev = RefCell::new(Evaluator::new(&local));

    // The global phase: a full grid in the box-scaled variables.
    let per_axis = problem.grid.max(2);
    let total = per_axis.saturating_pow(n as u32).min(4096);
    let per_axis = (total as f64).powf(1.0 / n as f64).floor().max(2.0) as usize;
    let mut points: Vec<(Vec<f64>, Values)> = Vec::new();
    let mut last_error = None;
    let mut index = vec![0usize; n];
    let count = per_axis.pow(n as u32);
    for k in 0..count {
        let mut rest = k;
        for slot in index.iter_mut() {
            *slot = rest % per_axis;
            rest /= per_axis;
        }
        let u: Vec<f64> = index
            .iter()
            .map(|&i| i as f64 / (per_axis - 1) as f64)
            .collect();
        match ev.borrow_mut().values(&u) {
            Ok(v) if v.iter().all(|x| x.is_finite()) => points.push((u, v)),
            Ok(_) => {}
            Err(e) => last_error = Some(e),
        }
        on_progress(k + 1);
    }
    if points.is_empty() {
        return Err(match last_error {
            Some(last) => DesignError::NoGait {
                points: count,
                last,
            },
            None => DesignError::Setup("no grid point gave finite metrics".into()),
        });
    }
    let f_scale = points
        .iter()
        .map(|(_, v)| v[0].abs())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let rank = |v: &Values| {
        let (f, c) = scaled(&local, v, f_scale);
        (violation(&c), f)
    };
    points.sort_by(|a, b| {
        let (ra, rb) = (rank(&a.1), rank(&b.1));
        ra.0.total_cmp(&rb.0).then(ra.1.total_cmp(&rb.1))
    });

    // The local phase from the best starts.
    let bounds = vec![(0.0, 1.0); n];
    let mut best: Option<(Vec<f64>, Values)> = None;
    let mut statuses: Vec<String> = Vec::new();
    // Starts in rank order, each away from the earlier starts and answers (a grid spacing in
    // every coordinate), until STARTS of them end at a KKT point or MAX_STARTS were tried.
    let spacing = 1.0 / (per_axis - 1) as f64;
    let far = |a: &[f64], b: &[f64]| a.iter().zip(b).any(|(x, y)| (x - y).abs() > 0.99 * spacing);
    let mut visited: Vec<Vec<f64>> = Vec::new();
    let mut best_kkt: Option<Kkt> = None;
    let (mut starts, mut converged_runs) = (0, 0);
    for (u0, _) in points.iter() {
        if starts == MAX_STARTS || converged_runs == STARTS {
            break;
        }
        if !visited.iter().all(|v| far(v, u0)) {
            continue;
        }
        starts += 1;
        visited.push(u0.clone());
        let objective = |u: &[f64], grad: Option<&mut [f64]>, _: &mut ()| -> f64 {
            let mut e = ev.borrow_mut();
            match grad {
                Some(g) => {
                    let (v, d) = e.with_gradient(u);
                    for (gi, di) in g.iter_mut().zip(&d) {
                        *gi = di[0] / f_scale;
                        if !gi.is_finite() {
                            *gi = 0.0;
                        }
                    }
                    v.map_or(PENALTY, |v| v[0] / f_scale)
                }
                None => e.values(u).map_or(PENALTY, |v| v[0] / f_scale),
            }
        };
        let constraints: Vec<_> = (0..local.limits.len())
            .map(|j| {
                let ev = &ev;
                let limit = local.limits[j].clone();
                move |u: &[f64], grad: Option<&mut [f64]>, _: &mut ()| -> f64 {
                    let mut e = ev.borrow_mut();
                    let sign = if limit.at_most { 1.0 } else { -1.0 };
                    match grad {
                        Some(g) => {
                            let (v, d) = e.with_gradient(u);
                            for (gi, di) in g.iter_mut().zip(&d) {
                                *gi = sign * di[1 + j] / limit.value.abs();
                                if !gi.is_finite() {
                                    *gi = 0.0;
                                }
                            }
                            v.map_or(PENALTY, |v| limit.scaled(v[1 + j]))
                        }
                        None => e.values(u).map_or(PENALTY, |v| limit.scaled(v[1 + j])),
                    }
                }
            })
            .collect();
        let tols = slsqp::StopTols {
            ftol_rel: 1e-12,
            xtol_rel: 1e-10,
            ..slsqp::StopTols::default()
        };
        // SLSQP from the start, then again from where it stopped while that still improves
        // (a restart rebuilds its quasi-Newton Hessian, which a stall near a kink spoils).
        let mut u = u0.clone();
        let mut last = f64::INFINITY;
        for _ in 0..POLISH_PASSES {
            let (status, next, f) = match slsqp::minimize(
                objective,
                &u,
                &bounds,
                &constraints,
                (),
                MAX_EVALS,
                Some(tols.clone()),
            ) {
                Ok((s, u, f)) => (format!("{s:?}"), u, f),
                Err((s, u, f)) => (format!("{s:?}"), u, f),
            };
            statuses.push(status);
            u = next;
            if f.is_nan() || f >= last - 1e-12 * f.abs() {
                break;
            }
            last = f;
        }
        visited.push(u.clone());
        // Keep the better of the start and the refined point (feasible first, then the
        // objective; a KKT point wins a tie to 1e-12).
        for candidate in [u, u0.clone()] {
            let Ok(v) = ev.borrow_mut().values(&candidate) else {
                continue;
            };
            let (_, c) = scaled(&local, &v, f_scale);
            let k = kkt(&mut ev.borrow_mut(), &local, f_scale, &candidate, &c);
            if k.residual <= KKT_TOL && violation(&c) <= LIMIT_RTOL {
                converged_runs += 1;
            }
            let better = match (&best, &best_kkt) {
                (Some((_, bv)), Some(bk)) => {
                    let (rc, rb) = (rank(&v), rank(bv));
                    let tie = (rc.1 - rb.1).abs() <= 1e-12 * rb.1.abs();
                    rc.0 < rb.0
                        || (rc.0 == rb.0 && !tie && rc.1 < rb.1)
                        || (rc.0 == rb.0 && tie && k.residual < bk.residual)
                }
                _ => true,
            };
            if better {
                best = Some((candidate, v));
                best_kkt = Some(k);
            }
        }
    }
    let (u, v) = best.expect("the grid's best point is a candidate");
    let (td, params) = ev.borrow().decode(&u);
    let (_, c) = scaled(&local, &v, f_scale);
    let gaits = ev.borrow().gaits;
    let optimum: Vec<(String, f64)> = local
        .decisions
        .iter()
        .zip(&u)
        .map(|(d, &ui)| (d.name.clone(), d.lo + ui * (d.hi - d.lo)))
        .collect();
    if violation(&c) > LIMIT_RTOL {
        let (j, _) = c
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .expect("a violated limit exists");
        let l = &local.limits[j];
        return Err(DesignError::Infeasible {
            point: optimum,
            limit: l.text.clone(),
            metric: l.metric.as_str(),
            unit: l.metric.unit(),
            value: v[1 + j],
            gaits,
        });
    }

    let Kkt {
        active,
        lambda,
        residual: kkt_residual,
        at_lower,
        at_upper,
    } = best_kkt.expect("a best point has its KKT check");

    // The verified gait at the optimum, with its knee: the leg asked for or needed (a limit),
    // else the default leg where it can carry the stance.
    let mut ws = Workspace::new();
    let final_options = GaitOptions {
        verify: problem.options.verify,
        leg: Some(options.leg.unwrap_or_default()),
        leg_required: options.leg.is_some(),
        ..problem.options
    };
    let gait = problem
        .family
        .gait(&td, &problem.model, &params, &final_options, &mut ws)?;
    let limits = local
        .limits
        .iter()
        .enumerate()
        .map(|(j, l)| {
            let k = active.iter().position(|&a| a == j);
            LimitAt {
                text: l.text.clone(),
                value: l.metric.of(&gait),
                active: k.is_some(),
                // d f / d b = -lambda_scaled f_scale / |b| (L = f / s + lambda (g - b) / |b|).
                multiplier: k.map_or(0.0, |_| lambda[j] * f_scale / l.value.abs()),
            }
        })
        .collect();
    let e = ev.borrow();
    Ok(DesignResult {
        at_bound: local
            .decisions
            .iter()
            .zip(at_lower.iter().zip(&at_upper))
            .map(|(d, (lo, hi))| (d.name.clone(), *lo || *hi))
            .collect(),
        optimum,
        objective: problem.objective.of(&gait),
        limits,
        kkt_residual,
        gradient_evaluations: e.gradients,
        exact_gradients: e.exact,
        differenced_because: e.why_differenced.map(NoGradient::as_str),
        gaits: e.gaits + 1,
        starts,
        converged: kkt_residual <= KKT_TOL,
        statuses,
        wall_time_s: started.elapsed().as_secs_f64(),
        gait,
    })
}

/// The first-order optimality check at a point (box-scaled variables).
struct Kkt {
    /// The limits holding with equality (within [`ACTIVE_TOL`]).
    active: Vec<usize>,
    /// Their multipliers (scaled problem), one per limit (0 where inactive).
    lambda: Vec<f64>,
    /// `|grad L|` over the free coordinates relative to `|grad f|`.
    residual: f64,
    at_lower: Vec<bool>,
    at_upper: Vec<bool>,
}

fn kkt(ev: &mut Evaluator<'_>, p: &DesignProblem, f_scale: f64, u: &[f64], c: &[f64]) -> Kkt {
    let (_, d) = ev.with_gradient(u);
    let grad_f: Vec<f64> = d.iter().map(|di| di[0] / f_scale).collect();
    let active: Vec<usize> = (0..p.limits.len())
        .filter(|&j| c[j] > -ACTIVE_TOL)
        .collect();
    let grad_c: Vec<Vec<f64>> = active
        .iter()
        .map(|&j| {
            let l = &p.limits[j];
            let sign = if l.at_most { 1.0 } else { -1.0 };
            d.iter()
                .map(|di| sign * di[1 + j] / l.value.abs())
                .collect()
        })
        .collect();
    // A coordinate on its bound is free only in the direction into the box.
    let at_lower: Vec<bool> = u.iter().map(|&x| x <= 1e-9).collect();
    let at_upper: Vec<bool> = u.iter().map(|&x| x >= 1.0 - 1e-9).collect();
    let (lambda_active, residual) = multipliers(&grad_f, &grad_c, &at_lower, &at_upper);
    let mut lambda = vec![0.0; p.limits.len()];
    for (k, &j) in active.iter().enumerate() {
        lambda[j] = lambda_active[k];
    }
    let norm_f = grad_f.iter().map(|g| g * g).sum::<f64>().sqrt();
    let residual = if norm_f > 0.0 && residual.is_finite() {
        residual / norm_f
    } else if residual.is_finite() {
        residual
    } else {
        f64::INFINITY
    };
    Kkt {
        active,
        lambda,
        residual,
        at_lower,
        at_upper,
    }
}

/// Non-negative multipliers `lambda` minimising `|grad f + sum lambda_j grad c_j|` over the
/// free coordinates (a coordinate on its lower bound may keep a positive component, one on its
/// upper bound a negative one), by least squares on the active set, dropping any negative
/// multiplier and solving again. Returns the multipliers and the residual's norm.
fn multipliers(
    grad_f: &[f64],
    grad_c: &[Vec<f64>],
    at_lower: &[bool],
    at_upper: &[bool],
) -> (Vec<f64>, f64) {
    let n = grad_f.len();
    let mut keep: Vec<bool> = vec![true; grad_c.len()];
    loop {
        let cols: Vec<usize> = (0..grad_c.len()).filter(|&j| keep[j]).collect();
        let rows: Vec<usize> = (0..n).filter(|&i| !(at_lower[i] || at_upper[i])).collect();
        let mut lambda = vec![0.0; grad_c.len()];
        if !cols.is_empty() && !rows.is_empty() {
            let a = DMatrix::from_fn(rows.len(), cols.len(), |r, k| grad_c[cols[k]][rows[r]]);
            let b = DVector::from_iterator(rows.len(), rows.iter().map(|&i| -grad_f[i]));
            if let Ok(x) = a.clone().svd(true, true).solve(&b, 1e-12) {
                for (k, &j) in cols.iter().enumerate() {
                    lambda[j] = x[k];
                }
            }
        }
        if let Some(j) = (0..grad_c.len()).find(|&j| keep[j] && lambda[j] < 0.0) {
            keep[j] = false;
            continue;
        }
        let residual = (0..n)
            .map(|i| {
                let r = grad_f[i]
                    + (0..grad_c.len())
                        .map(|j| lambda[j] * grad_c[j][i])
                        .sum::<f64>();
                // On a bound, the component pointing out of the box is the bound's multiplier.
                if (at_lower[i] && r > 0.0) || (at_upper[i] && r < 0.0) {
                    0.0
                } else {
                    r
                }
            })
            .map(|r| r * r)
            .sum::<f64>()
            .sqrt();
        return (lambda, residual);
    }
}
