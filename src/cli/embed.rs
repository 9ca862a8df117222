//! The commands as functions that return their JSON value instead of printing it, for
//! programs that embed pmb (the Python package in `pmb-python/`).
//!
//! A request holds a command's arguments as values, `None` (or `false`) leaving the flag out
//! so that the command's default applies. It is written out as the command's own argument
//! list and parsed and validated by the CLI's own code (clap's value parsers, `setup`, the
//! argument structs' methods), so a bad argument is refused with the very message `pmb`
//! prints ([`CliError::Usage`]) and a failed computation gives the same kind, message and
//! time ([`CliError::Failure`]). The values are those of `--json` (README "Command line").
//! Nothing is printed and no file is written.
//!
//! ```
//! use pmb::cli::embed::{GaitRequest, gait};
//!
//! let req = GaitRequest {
//!     family: "tuned-quartic".into(),
//!     ..GaitRequest::default()
//! };
//! let (g, value) = gait(&req).ok().expect("the paper's reference gait");
//! assert_eq!(value["max_force_n"], g.max_force_n);
//! assert_eq!(value["theta0_source"], "slip-periodic");
//! ```

use std::cell::RefCell;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{LazyLock, Mutex, PoisonError};

use serde_json::Value;

use super::error::{CliError, UsageError};
use super::io::Output;
/// The knee's series columns (`pmb gait --series`), for bindings that hand the rows on.
pub use super::output::{KNEE_COLUMNS, knee_row};
use super::{Cli, Command};
use crate::studies::sweep::{SweepResult, run_sweep};
use clap::{CommandFactory, FromArgMatches};
use pmb_core::gait::Gait;
use pmb_core::stance::Workspace;

/// The touch-down flags: either `vx`/`vy` or `speed`/`beta0_deg` (`pmb gait --help`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TouchDownRequest {
    /// `--theta0-deg`: attack angle from the vertical, deg (`None`: the SLIP periodic one).
    pub theta0_deg: Option<f64>,
    /// `--vx`: horizontal touch-down velocity, m/s.
    pub vx: Option<f64>,
    /// `--vy`: vertical touch-down velocity, m/s (negative: downward).
    pub vy: Option<f64>,
    /// `--speed`: touch-down speed, m/s.
    pub speed: Option<f64>,
    /// `--beta0-deg`: velocity angle below the horizontal, deg.
    pub beta0_deg: Option<f64>,
}

/// The model flags (docs/model.md's ATRIAS-equivalent SLIP where `None`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelRequest {
    /// `--mass`, kg.
    pub mass: Option<f64>,
    /// `--leg-length`: free leg length r0, m.
    pub leg_length: Option<f64>,
    /// `--stiffness`: SLIP leg stiffness, N/m.
    pub stiffness: Option<f64>,
    /// `--gravity`, m/s^2.
    pub gravity: Option<f64>,
}

/// The leg flags (docs/model.md "A robot's leg and its limits"; the defaults where `None`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LegRequest {
    /// `--thigh`, m.
    pub thigh: Option<f64>,
    /// `--shank`, m.
    pub shank: Option<f64>,
    /// `--gear`: motor turns per knee turn.
    pub gear: Option<f64>,
}

/// The tolerance flags.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TolRequest {
    /// `--rtol`: relative (and absolute) integration tolerance (`None`: 1e-10).
    pub rtol: Option<f64>,
    /// `--method`: `spectral` or `time` (`None`: spectral for path families).
    pub method: Option<String>,
}

/// `pmb gait`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GaitRequest {
    /// `--family`.
    pub family: String,
    /// The touch-down.
    pub touchdown: TouchDownRequest,
    /// `--param NAME=VALUE`, in order.
    pub params: Vec<(String, f64)>,
    /// The model.
    pub model: ModelRequest,
    /// The leg whose knee is reported.
    pub leg: LegRequest,
    /// The tolerance and planner.
    pub tol: TolRequest,
    /// Record the stance series into [`Gait::series`]: at the integrator's steps, or every
    /// [`Self::series_dt`] seconds.
    pub series: bool,
    /// `--series-dt`: sample the series every this many seconds (`None`: the integrator's
    /// steps); ignored without [`Self::series`].
    pub series_dt: Option<f64>,
    /// `--takeoff-vx`, m/s (the take-off quintic only).
    pub takeoff_vx: Option<f64>,
    /// `--takeoff-vy`, m/s, positive upward (the take-off quintic only).
    pub takeoff_vy: Option<f64>,
    /// `--next-theta0-deg`: the next touch-down's attack angle, deg.
    pub next_theta0_deg: Option<f64>,
    /// `--vz`: the lateral touch-down velocity of a 3D stance, m/s.
    pub vz: Option<f64>,
    /// `--foot-azimuth-deg`: where the foot of a 3D stance is placed, deg.
    pub foot_azimuth_deg: Option<f64>,
    /// `--periodic-3d`: solve the foot azimuth of straight running on alternating feet.
    pub periodic_3d: bool,
}

/// `pmb table1`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table1Request {
    /// The tolerance and the path families' planner.
    pub tol: TolRequest,
}

/// `pmb sweep`, without its output folder.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SweepRequest {
    /// `--family`.
    pub family: String,
    /// `--theta0-deg A:B:STEP`: attack angles, deg (with `over`: one attack angle, or
    /// `None` for each cell's SLIP periodic one).
    pub theta0_deg: Option<String>,
    /// `--beta0-deg A:B:STEP`: velocity angles below the horizontal, deg (with `over`: one
    /// angle, or `None` for `pmb gait`'s default).
    pub beta0_deg: Option<String>,
    /// `--speed`: touch-down speed, m/s (`None`: 3; with `over`, `pmb gait`'s default).
    pub speed: Option<f64>,
    /// `--vx`, `--vy` (with `over` only), m/s.
    pub vx: Option<f64>,
    /// See `vx`.
    pub vy: Option<f64>,
    /// `--over NAME=SPEC`, in order: the general sweep's axes (SPEC `A:B:STEP` or
    /// `v1,v2,...`); empty: the two-angle sweep.
    pub over: Vec<(String, String)>,
    /// `--param NAME=VALUE`, in order.
    pub params: Vec<(String, f64)>,
    /// The model.
    pub model: ModelRequest,
    /// The tolerance and planner.
    pub tol: TolRequest,
    /// `--verify`: replay every cell through the forward dynamics.
    pub verify: bool,
    /// `--max-step-frequency`, Hz.
    pub max_step_frequency: Option<f64>,
    /// `--thigh`, `--shank`, `--gear`: with any given, each cell's knee torque.
    pub leg: LegRequest,
}

/// One `--param` of `pmb optimize`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OptimizeParam {
    /// `NAME=VALUE`: held at this value.
    Fixed(f64),
    /// `NAME=LO:HI`: optimised over this bracket.
    Bracket(f64, f64),
}

/// `pmb transition`, without its output folder.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TransitionRequest {
    /// `--from-speed`: the start gait's horizontal touch-down speed, m/s.
    pub from_speed: f64,
    /// `--to-speed`: the end gait's, m/s.
    pub to_speed: f64,
    /// `--vy`: both gaits' vertical touch-down velocity, m/s (`None`: -0.5).
    pub vy: Option<f64>,
    /// `--max-force`, N (`None`: 1.1 x the larger periodic gait's largest force).
    pub max_force: Option<f64>,
    /// `--max-steps` (`None`: 50).
    pub max_steps: Option<usize>,
    /// The model.
    pub model: ModelRequest,
    /// The tolerance and planner.
    pub tol: TolRequest,
}

/// `pmb steps`, without its output folder.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepsRequest {
    /// `--family` (`None`: the policy's default).
    pub family: Option<String>,
    /// `--policy` (`None`: symmetric; with `three_d`, world).
    pub policy: Option<String>,
    /// `--compare`: the symmetric re-plan, the deadbeat policy and the SLIP side by side.
    pub compare: bool,
    /// `--3d`: straight running on alternating feet.
    pub three_d: bool,
    /// `--vz`: the periodic gait's lateral velocity, m/s (with `three_d`).
    pub vz: Option<f64>,
    /// `--steps`.
    pub steps: usize,
    /// `--terrain K:DH`, in order.
    pub terrain: Vec<(usize, f64)>,
    /// `--stairs RISE:RUN[:COUNT]` as text.
    pub stairs: Option<String>,
    /// `--push K:DVX[:DVZ]`, in order.
    pub push: Vec<(usize, f64, Option<f64>)>,
    /// `--target-speed`, m/s.
    pub target_speed: Option<f64>,
    /// The touch-down.
    pub touchdown: TouchDownRequest,
    /// `--param NAME=VALUE`, in order.
    pub params: Vec<(String, f64)>,
    /// The model.
    pub model: ModelRequest,
    /// The tolerance and planner.
    pub tol: TolRequest,
}

/// `pmb stability`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StabilityRequest {
    /// `--family` (`None`: the policy's default).
    pub family: Option<String>,
    /// `--policy` (`None`: the family's default; with `three_d`, world).
    pub policy: Option<String>,
    /// `--3d`: the heading stability of straight running on alternating feet.
    pub three_d: bool,
    /// `--vz`: the periodic gait's lateral velocity, m/s (with `three_d`).
    pub vz: Option<f64>,
    /// The touch-down.
    pub touchdown: TouchDownRequest,
    /// `--param NAME=VALUE`, in order.
    pub params: Vec<(String, f64)>,
    /// The model.
    pub model: ModelRequest,
    /// The tolerance and planner.
    pub tol: TolRequest,
}

/// `pmb robustness`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RobustnessRequest {
    /// `--policy` (`None`: all four).
    pub policy: Option<String>,
    /// `--family` (`None`: tuned-quartic for the symmetric policy).
    pub family: Option<String>,
    /// `--steps` (`None`: 10).
    pub steps: Option<usize>,
    /// `--max-force`, N.
    pub max_force: Option<f64>,
    /// `--stair-run`, m.
    pub stair_run: Option<f64>,
    /// `--speeds A:B:STEP`: a table over touch-down vx.
    pub speeds: Option<String>,
    /// The touch-down.
    pub touchdown: TouchDownRequest,
    /// The model.
    pub model: ModelRequest,
    /// The tolerance and planner.
    pub tol: TolRequest,
}

/// `pmb report`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReportRequest {
    /// `--out`: the folder for report.md, report.html and the figures.
    pub out: String,
    /// `--method`: the path families' planner (`None`: spectral).
    pub method: Option<String>,
}

/// `pmb optimize`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OptimizeRequest {
    /// `--family`.
    pub family: String,
    /// The touch-down.
    pub touchdown: TouchDownRequest,
    /// `--param`, in order.
    pub params: Vec<(String, OptimizeParam)>,
    /// `--minimize`: `max-force` or `cot`.
    pub minimize: String,
    /// `--grid`: grid points per parameter before the local refinement.
    pub grid: Option<i64>,
    /// `--max-step-frequency`, Hz.
    pub max_step_frequency: Option<f64>,
    /// `--vary NAME=LO:HI`: touch-down variables decided too (`theta0-deg`, `beta0-deg`, `vy`).
    pub vary: Vec<(String, f64, f64)>,
    /// `--subject-to`: limits as written (`knee-torque<=300`).
    pub subject_to: Vec<String>,
    /// The leg (`--thigh`, `--shank`, `--gear`).
    pub leg: LegRequest,
    /// The model.
    pub model: ModelRequest,
    /// The tolerance and planner.
    pub tol: TolRequest,
}

/// `pmb scan`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ScanRequest {
    /// `--family`.
    pub family: String,
    /// The touch-down.
    pub touchdown: TouchDownRequest,
    /// `--param`: the parameter to scan.
    pub param: String,
    /// `--range LO:HI:STEP`.
    pub range: String,
    /// The model.
    pub model: ModelRequest,
    /// The tolerance and planner.
    pub tol: TolRequest,
    /// `--verify`.
    pub verify: bool,
}

/// `pmb viability`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ViabilityRequest {
    /// `--family` (`None`: implied by the policy).
    pub family: Option<String>,
    /// `--policy` (`None`: implied by the family).
    pub policy: Option<String>,
    /// `--height A:B:STEP`, m.
    pub height: String,
    /// `--speed A:B:STEP`, m/s.
    pub speed: String,
    /// `--action NAME=A:B:STEP`, as `(NAME, "A:B:STEP")` (theta0-deg required).
    pub actions: Vec<(String, String)>,
    /// `--param NAME=VALUE`: parameters held fixed.
    pub params: Vec<(String, f64)>,
    /// `--max-force`, N.
    pub max_force: Option<f64>,
    /// The model.
    pub model: ModelRequest,
    /// The tolerance and planner.
    pub tol: TolRequest,
}

/// A command line being written: every value as `--flag=VALUE`, one argument, so that no
/// value (a family name starting with `-`, say) can be read as another flag.
struct Argv(Vec<String>);

impl Argv {
    fn new(command: &str) -> Argv {
        Argv(vec!["pmb".into(), command.into()])
    }

    fn text(&mut self, flag: &str, value: &str) {
        self.0.push(format!("--{flag}={value}"));
    }

    /// `{:?}` is the shortest text that reads back to the same `f64` (and `NaN`, `inf` for
    /// the values the CLI refuses), so the command sees the caller's number exactly.
    fn num(&mut self, flag: &str, value: Option<f64>) {
        if let Some(v) = value {
            self.text(flag, &format!("{v:?}"));
        }
    }

    fn switch(&mut self, flag: &str, on: bool) {
        if on {
            self.0.push(format!("--{flag}"));
        }
    }

    fn params(&mut self, params: &[(String, f64)]) {
        for (name, v) in params {
            self.text("param", &format!("{name}={v:?}"));
        }
    }

    fn touchdown(&mut self, td: &TouchDownRequest) {
        self.num("theta0-deg", td.theta0_deg);
        self.num("vx", td.vx);
        self.num("vy", td.vy);
        self.num("speed", td.speed);
        self.num("beta0-deg", td.beta0_deg);
    }

    fn model(&mut self, m: &ModelRequest) {
        self.num("mass", m.mass);
        self.num("leg-length", m.leg_length);
        self.num("stiffness", m.stiffness);
        self.num("gravity", m.gravity);
    }

    fn leg(&mut self, l: &LegRequest) {
        self.num("thigh", l.thigh);
        self.num("shank", l.shank);
        self.num("gear", l.gear);
    }

    fn tol(&mut self, t: &TolRequest) {
        self.num("rtol", t.rtol);
        if let Some(m) = &t.method {
            self.text("method", m);
        }
    }

    /// The command, parsed as `pmb` parses its arguments; a refusal is the line `pmb` prints.
    fn parse(self) -> Result<Command, UsageError> {
        // Building clap's command tree costs more than parsing with it (tens of microseconds,
        // a tenth of a gait): build it once, parse with it under a lock.
        static CLI: LazyLock<Mutex<clap::Command>> = LazyLock::new(|| Mutex::new(Cli::command()));
        let matches = CLI
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .try_get_matches_from_mut(self.0);
        matches
            .and_then(|m| Cli::from_arg_matches(&m))
            .map(|c| c.command)
            .map_err(|e| UsageError(super::one_line(&e)))
    }
}

thread_local! {
    /// One workspace per thread, reused: later gaits allocate nothing in the stance solve.
    static WORKSPACE: RefCell<Workspace> = RefCell::new(Workspace::new());
}

/// The families declared at run time in this process ([`declare`]), newest first.
static DECLARED: Mutex<Vec<crate::studies::family::FamilyRef>> = Mutex::new(Vec::new());

/// Declares a run-time family from the text of a `family!` declaration (README "Declare a
/// family at run time") and returns the name the requests take for it (its declared name in
/// the CLI's style, `Octic` -> `octic`). A later declaration of the same name replaces the
/// earlier one, and shadows a built-in family of that name. A bad text is a
/// [`CliError::Diagnostics`] with the rustc-style messages.
pub fn declare(text: &str) -> Result<(String, Option<String>), CliError> {
    let family = crate::runtime::Family::parse(text).map_err(CliError::Diagnostics)?;
    // As `--family-file`: the one family-name rule, and a built-in's name labelled apart
    // (`NAME-declared`, with the warning) instead of silently taken.
    let (handle, warning) = super::family_file::declared(
        &family,
        text.as_bytes(),
        &crate::catalog::Catalog::builtin(),
        "pmb.Family",
    )?;
    let name = handle.as_str().to_string();
    let mut declared = DECLARED.lock().unwrap_or_else(PoisonError::into_inner);
    declared.retain(|f| f.as_str() != name);
    declared.insert(0, handle);
    Ok((name, warning))
}

/// The declared families, then the built-in ones not shadowed by a declaration.
fn families() -> crate::catalog::Catalog {
    let declared = DECLARED.lock().unwrap_or_else(PoisonError::into_inner);
    let c = declared
        .iter()
        .fold(crate::catalog::Catalog::empty(), |c, f| {
            c.with_entry(f.clone())
        });
    crate::catalog::Catalog::builtin().shadowed_by(c)
}

/// `pmb gait --json`: the gait and its JSON value (the take-off quintic's fields included).
pub fn gait(req: &GaitRequest) -> Result<(Gait, Value), CliError> {
    let mut argv = Argv::new("gait");
    argv.text("family", &req.family);
    argv.touchdown(&req.touchdown);
    argv.params(&req.params);
    argv.model(&req.model);
    argv.leg(&req.leg);
    argv.tol(&req.tol);
    argv.num("takeoff-vx", req.takeoff_vx);
    argv.num("takeoff-vy", req.takeoff_vy);
    argv.num("next-theta0-deg", req.next_theta0_deg);
    argv.num("vz", req.vz);
    argv.num("foot-azimuth-deg", req.foot_azimuth_deg);
    argv.switch("periodic-3d", req.periodic_3d);
    let Command::Gait(a) = argv.parse()? else {
        unreachable!("the argument list names the gait command")
    };
    // As `pmb gait` (the stance is reported when only its landing, or the default leg,
    // fails), without its files.
    let (mut s, takeoff) = super::gait::asked(&a, &families())?;
    if req.series {
        s.options.series = Some(super::gait::series_sampling(req.series_dt)?);
    }
    let g = WORKSPACE.with_borrow_mut(|ws| s.gait(ws))?;
    let value = super::gait::value_as_asked(&g, &s, takeoff);
    Ok((g, value))
}

/// The JSON value of a command run with `--json`.
fn json(out: Output) -> Value {
    match out {
        Output::Json(v) => v,
        Output::Text(_) => unreachable!("the command was given --json"),
    }
}

/// `pmb transition --json`: the fewest-step transition's value.
pub fn transition(req: &TransitionRequest) -> Result<Value, CliError> {
    let mut argv = Argv::new("transition");
    argv.num("from-speed", Some(req.from_speed));
    argv.num("to-speed", Some(req.to_speed));
    argv.num("vy", req.vy);
    argv.num("max-force", req.max_force);
    if let Some(k) = req.max_steps {
        argv.text("max-steps", &k.to_string());
    }
    argv.model(&req.model);
    argv.tol(&req.tol);
    argv.switch("json", true);
    let Command::Transition(a) = argv.parse()? else {
        unreachable!("the argument list names the transition command")
    };
    let (study, opts, model) = super::transition::plan(&a)?;
    Ok(super::transition::transition_value(&study, &opts, &model))
}

/// `pmb families --json`: the known families (the built-ins and those declared in this
/// process), each with its label and its parameters' defaults.
pub fn family_list() -> Value {
    super::families::value(&families())
}

/// `pmb steps --json`: the run's value (with `compare`, `{"runs": [...]}`; with `three_d`,
/// the 3D run's).
pub fn steps(req: &StepsRequest) -> Result<Value, CliError> {
    let mut argv = Argv::new("steps");
    if let Some(f) = &req.family {
        argv.text("family", f);
    }
    if let Some(p) = &req.policy {
        argv.text("policy", p);
    }
    argv.switch("compare", req.compare);
    argv.switch("3d", req.three_d);
    argv.num("vz", req.vz);
    argv.text("steps", &req.steps.to_string());
    for (k, dh) in &req.terrain {
        argv.text("terrain", &format!("{k}:{dh:e}"));
    }
    if let Some(stairs) = &req.stairs {
        argv.text("stairs", stairs);
    }
    for (k, dvx, dvz) in &req.push {
        match dvz {
            Some(dvz) => argv.text("push", &format!("{k}:{dvx:e}:{dvz:e}")),
            None => argv.text("push", &format!("{k}:{dvx:e}")),
        }
    }
    argv.num("target-speed", req.target_speed);
    argv.touchdown(&req.touchdown);
    argv.params(&req.params);
    argv.model(&req.model);
    argv.tol(&req.tol);
    argv.switch("json", true);
    let Command::Steps(a) = argv.parse()? else {
        unreachable!("the argument list names the steps command")
    };
    let catalog = families();
    let (value, _) = if a.three_d {
        super::space_steps::outputs(&a, &catalog)?
    } else {
        super::steps::outputs(&a, &catalog)?
    };
    Ok(value)
}

/// `pmb stability --json`: the multipliers of a policy's apex map, or with `three_d` the
/// heading multiplier of a foot placement policy.
pub fn stability(req: &StabilityRequest) -> Result<Value, CliError> {
    let mut argv = Argv::new("stability");
    if let Some(f) = &req.family {
        argv.text("family", f);
    }
    if let Some(p) = &req.policy {
        argv.text("policy", p);
    }
    argv.switch("3d", req.three_d);
    argv.num("vz", req.vz);
    argv.touchdown(&req.touchdown);
    argv.params(&req.params);
    argv.model(&req.model);
    argv.tol(&req.tol);
    argv.switch("json", true);
    let Command::Stability(a) = argv.parse()? else {
        unreachable!("the argument list names the stability command")
    };
    Ok(super::stability::outputs(&a, &families())?.0)
}

/// `pmb robustness --json` (with `speeds`, `pmb robustness --speeds A:B:STEP --json`).
pub fn robustness(req: &RobustnessRequest) -> Result<Value, CliError> {
    let mut argv = Argv::new("robustness");
    if let Some(p) = &req.policy {
        argv.text("policy", p);
    }
    if let Some(f) = &req.family {
        argv.text("family", f);
    }
    if let Some(n) = req.steps {
        argv.text("steps", &n.to_string());
    }
    argv.num("max-force", req.max_force);
    argv.num("stair-run", req.stair_run);
    if let Some(g) = &req.speeds {
        argv.text("speeds", g);
    }
    argv.touchdown(&req.touchdown);
    argv.model(&req.model);
    argv.tol(&req.tol);
    argv.switch("json", true);
    let Command::Robustness(a) = argv.parse()? else {
        unreachable!("the argument list names the robustness command")
    };
    Ok(super::robustness::outputs(&a, &families())?.0)
}

/// `pmb report --out DIR`, without its progress lines: the paths it wrote, as
/// `{"markdown": ..., "html": ..., "figures": [...]}`.
pub fn report(req: &ReportRequest) -> Result<Value, CliError> {
    let mut argv = Argv::new("report");
    argv.text("out", &req.out);
    if let Some(m) = &req.method {
        argv.text("method", m);
    }
    let Command::Report(a) = argv.parse()? else {
        unreachable!("the argument list names the report command")
    };
    let files = super::report::write(&a, &mut |_| {})?;
    let path = |p: &std::path::Path| Value::from(p.display().to_string());
    Ok(serde_json::json!({
        "markdown": path(&files.markdown),
        "html": path(&files.html),
        "figures": files.figures.iter().map(|f| path(f)).collect::<Vec<_>>(),
    }))
}

/// `pmb table1 --json`: the array of the seven gait objects.
pub fn table1(req: &Table1Request) -> Result<Value, CliError> {
    let mut argv = Argv::new("table1");
    argv.tol(&req.tol);
    argv.switch("json", true);
    let Command::Table1(a) = argv.parse()? else {
        unreachable!("the argument list names the table1 command")
    };
    Ok(json(super::table1::output(&a)?))
}

/// Called as cells finish with `(done, total)`: the cells finished so far and the call's
/// count, from any worker thread (a binding's progress bar).
pub type OnCell<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// An [`OnCell`] that counts the finished cells of `total`.
fn counted(total: usize, on_cell: OnCell<'_>) -> impl Fn() + Sync + '_ {
    let done = AtomicUsize::new(0);
    move || on_cell(done.fetch_add(1, Ordering::Relaxed) + 1, total)
}

/// `pmb sweep`: every cell, and `summary.json`'s value (what `--json` prints).
pub fn sweep(req: &SweepRequest) -> Result<(SweepResult, Value), CliError> {
    sweep_with_progress(req, &|_, _| {})
}

/// [`sweep`], telling `on_cell` of every finished cell.
pub fn sweep_with_progress(
    req: &SweepRequest,
    on_cell: OnCell<'_>,
) -> Result<(SweepResult, Value), CliError> {
    let mut argv = Argv::new("sweep");
    argv.text("family", &req.family);
    if let Some(t) = &req.theta0_deg {
        argv.text("theta0-deg", t);
    }
    if let Some(b) = &req.beta0_deg {
        argv.text("beta0-deg", b);
    }
    argv.num("speed", req.speed);
    argv.num("vx", req.vx);
    argv.num("vy", req.vy);
    for (name, spec) in &req.over {
        argv.text("over", &format!("{name}={spec}"));
    }
    argv.params(&req.params);
    argv.model(&req.model);
    argv.tol(&req.tol);
    argv.switch("verify", req.verify);
    argv.num("max-step-frequency", req.max_step_frequency);
    argv.leg(&req.leg);
    // Required by the command line; `spec` does not read it and nothing is written.
    argv.text("out", ".");
    argv.switch("no-figures", true);
    let Command::Sweep(a) = argv.parse()? else {
        unreachable!("the argument list names the sweep command")
    };
    let spec = super::sweep::spec(&a, &families())?;
    let total = spec.axes().iter().map(|a| a.len()).product();
    let result =
        run_sweep(&spec, &counted(total, on_cell)).map_err(|e| UsageError(e.to_string()))?;
    let summary = result.summary_value();
    Ok((result, summary))
}

/// `pmb viability --json`: the Q-map, its viable set and measure, and the summary's value
/// (no files written).
pub fn viability(req: &ViabilityRequest) -> Result<ViabilityOutcome, CliError> {
    viability_with_progress(req, &|_, _| {})
}

/// What [`viability`] returns: the Q-map, its viable set and the summary's value.
pub type ViabilityOutcome = (
    crate::studies::viability::QMap,
    crate::studies::viability::Viability,
    Value,
);

/// [`viability`], telling `on_cell` of every finished cell.
pub fn viability_with_progress(
    req: &ViabilityRequest,
    on_cell: OnCell<'_>,
) -> Result<ViabilityOutcome, CliError> {
    let mut argv = Argv::new("viability");
    if let Some(f) = &req.family {
        argv.text("family", f);
    }
    if let Some(p) = &req.policy {
        argv.text("policy", p);
    }
    argv.text("height", &req.height);
    argv.text("speed", &req.speed);
    for (name, range) in &req.actions {
        argv.text("action", &format!("{name}={range}"));
    }
    argv.params(&req.params);
    argv.num("max-force", req.max_force);
    argv.model(&req.model);
    argv.tol(&req.tol);
    let Command::Viability(a) = argv.parse()? else {
        unreachable!("the argument list names the viability command")
    };
    let spec = super::viability::spec(&a, &families())?;
    let actions: usize = spec.actions.iter().map(|a| a.grid.len()).product();
    let total = spec.height_m.len() * spec.speed_mps.len() * actions;
    let q = crate::studies::viability::run_qmap(&spec, &counted(total, on_cell))
        .map_err(|e| UsageError(e.0))?;
    let v = q.viability();
    let value = super::viability::summary_value(&q, &v, &[]);
    Ok((q, v, value))
}

/// `pmb optimize --json`.
pub fn optimize(req: &OptimizeRequest) -> Result<Value, CliError> {
    let mut argv = Argv::new("optimize");
    argv.text("family", &req.family);
    argv.touchdown(&req.touchdown);
    for (name, p) in &req.params {
        match p {
            OptimizeParam::Fixed(v) => argv.text("param", &format!("{name}={v:?}")),
            OptimizeParam::Bracket(lo, hi) => argv.text("param", &format!("{name}={lo:?}:{hi:?}")),
        }
    }
    argv.text("minimize", &req.minimize);
    if let Some(n) = req.grid {
        argv.text("grid", &n.to_string());
    }
    argv.num("max-step-frequency", req.max_step_frequency);
    for (name, lo, hi) in &req.vary {
        argv.text("vary", &format!("{name}={lo:?}:{hi:?}"));
    }
    for limit in &req.subject_to {
        argv.text("subject-to", limit);
    }
    argv.leg(&req.leg);
    argv.model(&req.model);
    argv.tol(&req.tol);
    argv.switch("json", true);
    let Command::Optimize(a) = argv.parse()? else {
        unreachable!("the argument list names the optimize command")
    };
    Ok(json(super::optimize::output(&a, &families())?))
}

/// `pmb scan --json`.
pub fn scan(req: &ScanRequest) -> Result<Value, CliError> {
    let mut argv = Argv::new("scan");
    argv.text("family", &req.family);
    argv.touchdown(&req.touchdown);
    argv.text("param", &req.param);
    argv.text("range", &req.range);
    argv.model(&req.model);
    argv.tol(&req.tol);
    argv.switch("verify", req.verify);
    argv.switch("json", true);
    let Command::Scan(a) = argv.parse()? else {
        unreachable!("the argument list names the scan command")
    };
    Ok(json(super::scan::output(&a, &families())?))
}
