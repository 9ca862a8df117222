//! `pmb._pmb`: the native half of the Python package `pmb` (README "Python").
//!
//! Each function turns its Python arguments into a request of `pmb::cli::embed`, runs the
//! command with the GIL released, and hands back the command's JSON value as Python objects
//! (plus, for gaits and sweeps, `bytes` of native-endian `f64` that the Python layer reads as
//! NumPy arrays). The pure-Python layer `pmb/__init__.py` holds the documented API.
//!
//! Errors: a bad argument is a `ValueError` with the CLI's message, a failed computation a
//! `pmb.InfeasibleError` (kind, message and stance time of the CLI's error object), an
//! argument of the wrong type a `TypeError` (PyO3's extraction). No panic reaches Python: each
//! entry catches it and raises `RuntimeError("internal error: ...")` instead of PyO3's
//! `PanicException` (a `BaseException`, which `except Exception` would not catch).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use pmb::cli::embed::{
    self, GaitRequest, LegRequest, ModelRequest, OptimizeParam, OptimizeRequest, ReportRequest,
    RobustnessRequest, ScanRequest, StabilityRequest, StepsRequest, SweepRequest, Table1Request,
    TolRequest, TouchDownRequest, TransitionRequest, ViabilityRequest,
};
use pmb::cli::{CliError, Failure};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyList, PyString};
use serde_json::Value;

create_exception!(
    pmb,
    InfeasibleError,
    PyRuntimeError,
    "No gait (or no optimum) for valid arguments: the CLI's exit 1. `kind` is the CLI's error \
     kind (e.g. `stops-before-mid-stance`), `t_s` the stance time of the failure in s, or None."
);

/// The Python exception for a command's error.
fn py_err(py: Python<'_>, e: CliError) -> PyErr {
    match e {
        CliError::Usage(u) => PyValueError::new_err(u.0),
        CliError::Failure(Failure { kind, message, t_s }) => {
            let err = InfeasibleError::new_err(message);
            let v = err.value(py);
            // Setting an attribute on a fresh exception instance cannot fail; if it ever did,
            // that error is the one to see.
            if let Err(e) = v.setattr("kind", kind).and_then(|()| v.setattr("t_s", t_s)) {
                return e;
            }
            err
        }
        // A bad run-time declaration: the rustc-style diagnostics, as `pmb` prints them.
        CliError::Diagnostics(d) => PyValueError::new_err(d.to_string()),
        // embed prints nothing, so standard output cannot fail it.
        CliError::Stdout(e) => PyRuntimeError::new_err(format!("internal error: {e}")),
    }
}

/// Runs one entry point: a panic anywhere in it becomes `RuntimeError("internal error: ...")`.
fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|panic| {
        let what = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".into());
        Err(PyRuntimeError::new_err(format!(
            "internal error: {what} (a bug in pmb; please report it with the call)"
        )))
    })
}

/// Runs a command with the GIL released (other Python threads run meanwhile).
fn detached<T: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> Result<T, CliError> + Send,
) -> PyResult<T> {
    py.detach(f).map_err(|e| py_err(py, e))
}

/// How often, at most, a progress callback is called: 10 times a second.
const PROGRESS_INTERVAL: Duration = Duration::from_millis(100);

/// Runs `work` with the GIL released, as [`detached`], and, with a `progress` callable,
/// calls it as `progress(done, total)` from this thread with the GIL taken: at most every
/// [`PROGRESS_INTERVAL`] while cells finish, and `(total, total)` once at the end. The work
/// runs on a scoped thread meanwhile (its cells on rayon's workers). An exception the callable
/// raises stops the calls; it is raised once the work has ended (the cells run to the end).
fn with_progress<T: Send>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce(embed::OnCell<'_>) -> Result<T, CliError> + Send,
) -> PyResult<T> {
    let Some(callback) = progress else {
        return detached(py, || work(&|_, _| {}));
    };
    let done = AtomicUsize::new(0);
    let total = AtomicUsize::new(0);
    let finished = AtomicBool::new(false);
    let on_cell = |d: usize, t: usize| {
        total.store(t, Ordering::Relaxed);
        done.fetch_max(d, Ordering::Relaxed);
    };
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let r = catch_unwind(AssertUnwindSafe(|| work(&on_cell)));
            finished.store(true, Ordering::Release);
            r
        });
        let mut shown = (0, 0);
        let mut raised: Option<PyErr> = None;
        let mut report = |now: (usize, usize), raised: &mut Option<PyErr>| {
            if raised.is_none() && now != shown && now.1 > 0 {
                shown = now;
                if let Err(e) = callback.call1(now) {
                    *raised = Some(e);
                }
            }
        };
        while !finished.load(Ordering::Acquire) {
            py.detach(|| {
                let start = Instant::now();
                while start.elapsed() < PROGRESS_INTERVAL && !finished.load(Ordering::Acquire) {
                    std::thread::sleep(Duration::from_millis(5));
                }
            });
            let now = (done.load(Ordering::Relaxed), total.load(Ordering::Relaxed));
            if !finished.load(Ordering::Acquire) {
                report(now, &mut raised);
            }
        }
        let result = match worker.join() {
            Ok(Ok(r)) => r,
            // A panic in the work: the caller's guard turns it into RuntimeError.
            Ok(Err(panic)) | Err(panic) => std::panic::resume_unwind(panic),
        };
        let value = result.map_err(|e| py_err(py, e))?;
        let t = total.load(Ordering::Relaxed);
        report((t, t), &mut raised);
        match raised {
            Some(e) => Err(e),
            None => Ok(value),
        }
    })
}

/// A JSON value as the Python object `json.loads` would give for it (floats stay floats).
fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64(), n.as_f64()) {
            (Some(i), _, _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, None, f) => f.unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// `f64`s as native-endian bytes, for `numpy.frombuffer` (one copy, no parsing).
fn f64_bytes<'py>(py: Python<'py>, values: impl Iterator<Item = f64>) -> Bound<'py, PyBytes> {
    let bytes: Vec<u8> = values.flat_map(f64::to_ne_bytes).collect();
    PyBytes::new(py, &bytes)
}

/// An `A:B:STEP` grid given as that text or as three numbers.
#[derive(FromPyObject)]
enum GridArg {
    Text(String),
    Numbers(Vec<f64>),
}

impl GridArg {
    /// The grid as the CLI reads it (`{:?}` reads back to the same `f64`).
    fn text(self, name: &str) -> PyResult<String> {
        match self {
            GridArg::Text(s) => Ok(s),
            GridArg::Numbers(v) => match v.as_slice() {
                [a, b, step] => Ok(format!("{a:?}:{b:?}:{step:?}")),
                _ => Err(PyValueError::new_err(format!(
                    "{name}: give (start, stop, step) or the text A:B:STEP, got {} numbers",
                    v.len()
                ))),
            },
        }
    }
}

/// One parameter of `optimize`: a value held fixed, or a `(lo, hi)` bracket.
#[derive(FromPyObject)]
enum OptimizeParamArg {
    Fixed(f64),
    Bracket(f64, f64),
}

/// The touch-down arguments as a dict of all five keys (None: the CLI's default).
#[derive(FromPyObject, Default)]
#[pyo3(from_item_all)]
struct TouchDownArg {
    theta0_deg: Option<f64>,
    vx: Option<f64>,
    vy: Option<f64>,
    speed: Option<f64>,
    beta0_deg: Option<f64>,
}

impl From<TouchDownArg> for TouchDownRequest {
    fn from(a: TouchDownArg) -> Self {
        TouchDownRequest {
            theta0_deg: a.theta0_deg,
            vx: a.vx,
            vy: a.vy,
            speed: a.speed,
            beta0_deg: a.beta0_deg,
        }
    }
}

/// The model as a dict of the four keys of the JSON's `model` object (None: the default).
#[derive(FromPyObject, Default)]
#[pyo3(from_item_all)]
struct ModelArg {
    mass_kg: Option<f64>,
    leg_length_m: Option<f64>,
    stiffness_n_per_m: Option<f64>,
    gravity_mps2: Option<f64>,
}

impl From<ModelArg> for ModelRequest {
    fn from(a: ModelArg) -> Self {
        ModelRequest {
            mass: a.mass_kg,
            leg_length: a.leg_length_m,
            stiffness: a.stiffness_n_per_m,
            gravity: a.gravity_mps2,
        }
    }
}

/// The leg as a dict `{"thigh_m", "shank_m", "gear"}` (None: the default).
#[derive(FromPyObject, Default)]
#[pyo3(from_item_all)]
struct LegArg {
    thigh_m: Option<f64>,
    shank_m: Option<f64>,
    gear: Option<f64>,
}

impl From<LegArg> for LegRequest {
    fn from(a: LegArg) -> Self {
        LegRequest {
            thigh: a.thigh_m,
            shank: a.shank_m,
            gear: a.gear,
        }
    }
}

/// The tolerance and planner as a dict `{"rtol", "method"}` (None: the default).
#[derive(FromPyObject, Default)]
#[pyo3(from_item_all)]
struct TolArg {
    rtol: Option<f64>,
    method: Option<String>,
}

impl From<TolArg> for TolRequest {
    fn from(a: TolArg) -> Self {
        TolRequest {
            rtol: a.rtol,
            method: a.method,
        }
    }
}

/// `pmb gait`: `(fields, series)`, `series` the stance rows `t, x, y, xd, yd, F, Fx, Fy,
/// power` (then `z, zd, Fz` for a 3D stance, and the six knee columns of `pmb gait --series` when the leg carries the stance)
/// as bytes of `f64` (None unless asked for), at the integrator's steps or every `series_dt`
/// seconds (`--series-dt`).
#[pyfunction]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments, one each
#[pyo3(signature = (
    family, *, touchdown=TouchDownArg::default(), params=Vec::new(), model=ModelArg::default(),
    leg=LegArg::default(), tol=TolArg::default(), series=false, series_dt=None,
    takeoff_vx=None, takeoff_vy=None, next_theta0_deg=None, vz=None, foot_azimuth_deg=None,
    periodic_3d=false,
))]
fn gait<'py>(
    py: Python<'py>,
    family: String,
    touchdown: TouchDownArg,
    params: Vec<(String, f64)>,
    model: ModelArg,
    leg: LegArg,
    tol: TolArg,
    series: bool,
    series_dt: Option<f64>,
    takeoff_vx: Option<f64>,
    takeoff_vy: Option<f64>,
    next_theta0_deg: Option<f64>,
    vz: Option<f64>,
    foot_azimuth_deg: Option<f64>,
    periodic_3d: bool,
) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyBytes>>)> {
    guarded(|| {
        let req = GaitRequest {
            family,
            touchdown: touchdown.into(),
            params,
            model: model.into(),
            leg: leg.into(),
            tol: tol.into(),
            series,
            series_dt,
            takeoff_vx,
            takeoff_vy,
            next_theta0_deg,
            vz,
            foot_azimuth_deg,
            periodic_3d,
        };
        let (g, value) = detached(py, || pmb::cli::embed::gait(&req))?;
        let rows = g.series.as_ref().map(|rows| {
            f64_bytes(
                py,
                rows.iter().flat_map(|r| {
                    let stance = [r.t, r.x, r.y, r.xd, r.yd, r.force, r.fx, r.fy, r.power];
                    let lateral = g.space.map(|_| [r.z, r.zd, r.fz]);
                    let knee = pmb::cli::embed::knee_row(&g, r);
                    stance
                        .into_iter()
                        .chain(lateral.into_iter().flatten())
                        .chain(knee.into_iter().flatten())
                }),
            )
        });
        Ok((to_py(py, &value)?, rows))
    })
}

/// `pmb report --out OUT [--method M]`: writes the paper's report into `out`, returns
/// `{"markdown", "html", "figures"}` (the paths written).
#[pyfunction]
#[pyo3(signature = (out, *, method=None))]
fn report(py: Python<'_>, out: String, method: Option<String>) -> PyResult<Bound<'_, PyAny>> {
    guarded(|| {
        let req = ReportRequest { out, method };
        let value = detached(py, || pmb::cli::embed::report(&req))?;
        to_py(py, &value)
    })
}

/// `pmb table1 --json`: the list of the seven gait objects.
/// Declares a run-time family from a `family!` declaration's text; returns its name and, when
/// it is named like a built-in (then it runs as `NAME-declared`), the warning that says so.
#[pyfunction]
fn declare(py: Python<'_>, text: String) -> PyResult<(String, Option<String>)> {
    guarded(|| detached(py, || pmb::cli::embed::declare(&text)))
}

#[pyfunction]
#[pyo3(signature = (*, tol=TolArg::default()))]
fn table1(py: Python<'_>, tol: TolArg) -> PyResult<Bound<'_, PyAny>> {
    guarded(|| {
        let req = Table1Request { tol: tol.into() };
        let value = detached(py, || pmb::cli::embed::table1(&req))?;
        to_py(py, &value)
    })
}

/// `pmb sweep`: a dict of the axes, the per-cell fields (row-major, theta0 outer; floats as
/// bytes of `f64`, NaN where the cell is infeasible) and `summary` (summary.json). With
/// `over` (`pmb sweep --over NAME=SPEC`, in order), `axes` lists `(name, values)` of every
/// axis, the first outermost; `theta0_deg`/`beta0_deg` are then one value each (or None).
/// Every column of `sweep.csv` is there by its name (bools and strings as lists, `humps` as
/// `f64`), with `columns` (the CSV's header) and `points` (each cell's axis values, cell
/// after cell). `progress`: a callable `(done, total)`, see [`with_progress`].
#[pyfunction]
#[pyo3(signature = (
    family, *, theta0_deg=None, beta0_deg=None, speed=None, params=Vec::new(),
    model=ModelArg::default(), tol=TolArg::default(), verify=false, max_step_frequency=None,
    leg=None, over=Vec::new(), vx=None, vy=None, progress=None,
))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    family: String,
    theta0_deg: Option<GridArg>,
    beta0_deg: Option<GridArg>,
    speed: Option<f64>,
    params: Vec<(String, f64)>,
    model: ModelArg,
    tol: TolArg,
    verify: bool,
    max_step_frequency: Option<f64>,
    leg: Option<LegArg>,
    over: Vec<(String, String)>,
    vx: Option<f64>,
    vy: Option<f64>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let req = SweepRequest {
            family,
            theta0_deg: theta0_deg.map(|g| g.text("theta0_deg")).transpose()?,
            beta0_deg: beta0_deg.map(|g| g.text("beta0_deg")).transpose()?,
            speed,
            vx,
            vy,
            over,
            params,
            model: model.into(),
            tol: tol.into(),
            verify,
            max_step_frequency,
            leg: leg.map(LegRequest::from).unwrap_or_default(),
        };
        let (r, summary) = with_progress(py, progress.as_ref(), |on_cell| {
            embed::sweep_with_progress(&req, on_cell)
        })?;
        let field = |f: fn(&pmb::studies::StepMetrics) -> f64| {
            f64_bytes(
                py,
                r.cells.iter().map(move |c| c.as_ref().map_or(f64::NAN, f)),
            )
        };
        let flag = |f: &dyn Fn(&pmb::studies::StepMetrics) -> bool| {
            r.cells
                .iter()
                .map(|c| c.as_ref().is_ok_and(f))
                .collect::<Vec<bool>>()
        };
        let out = PyDict::new(py);
        out.set_item("theta0_deg", f64_bytes(py, r.theta0_deg.iter().copied()))?;
        let axes = PyList::empty(py);
        for (v, points) in &r.axes {
            axes.append((v.name(), f64_bytes(py, points.iter().copied())))?;
        }
        out.set_item("axes", axes)?;
        out.set_item("beta0_deg", f64_bytes(py, r.beta0_deg.iter().copied()))?;
        out.set_item("cot", field(|m| m.cot))?;
        out.set_item("max_force_n", field(|m| m.max_force_n))?;
        out.set_item(
            "max_knee_torque_nm",
            field(|m| m.max_knee_torque_nm.unwrap_or(f64::NAN)),
        )?;
        out.set_item(
            "feasible",
            r.cells.iter().map(|c| c.is_ok()).collect::<Vec<bool>>(),
        )?;
        out.set_item(
            "reason",
            r.cells
                .iter()
                .map(|c| c.as_ref().err().map_or("", |f| f.kind))
                .collect::<Vec<&str>>(),
        )?;
        out.set_item(
            "failure_t_s",
            f64_bytes(
                py,
                r.cells
                    .iter()
                    .map(|c| c.as_ref().err().and_then(|f| f.t_s).unwrap_or(f64::NAN)),
            ),
        )?;
        // The rest of sweep.csv's columns, and its header (the axes' columns first, whose
        // per-cell values `points` holds, cell-major).
        out.set_item("stance_time_s", field(|m| m.stance_time_s))?;
        out.set_item("step_length_m", field(|m| m.step_length_m))?;
        out.set_item("humps", field(|m| m.humps as f64))?;
        out.set_item(
            "profile",
            r.cells
                .iter()
                .map(|c| c.as_ref().map_or("", |m| m.profile.as_str()))
                .collect::<Vec<&str>>(),
        )?;
        out.set_item("start_force_n", field(|m| m.start_force_n))?;
        out.set_item("mid_force_n", field(|m| m.mid_force_n))?;
        out.set_item("work_j", field(|m| m.work_j))?;
        out.set_item(
            "ni",
            field(|m| pmb::studies::sweep::ni(m.cot, m.max_force_n)),
        )?;
        out.set_item("periodic", flag(&|m| m.periodic))?;
        out.set_item(
            "verification_error_m",
            field(|m| m.verification_error_m.unwrap_or(f64::NAN)),
        )?;
        out.set_item("step_frequency_hz", field(|m| m.step_frequency_hz()))?;
        out.set_item(
            "within_step_frequency_limit",
            flag(&|m| r.within_step_frequency_limit(m)),
        )?;
        out.set_item(
            "points",
            f64_bytes(py, (0..r.cells.len()).flat_map(|k| r.point(k))),
        )?;
        let mut columns: Vec<String> = r.axes.iter().map(|(v, _)| v.column()).collect();
        columns.extend(pmb::studies::sweep::METRIC_COLUMNS.map(String::from));
        if r.spec.options.leg.is_some() {
            columns.push("max_knee_torque_nm".into());
        }
        out.set_item("columns", columns)?;
        out.set_item("summary", to_py(py, &summary)?)?;
        Ok(out)
    })
}

/// `pmb viability`: a dict of the state axes (`bytes` of `f64`), the action axes (name and
/// values), the per-cell fields (state-major, the actions inner; landing NaN where the step
/// fails), the per-state `viable` and `measure`, and `summary` (the `--json` value).
/// `progress`: a callable `(done, total)`, see [`with_progress`].
#[pyfunction]
#[pyo3(signature = (
    family=None, *, policy=None, height, speed, actions, params=Vec::new(), max_force=None,
    model=ModelArg::default(), tol=TolArg::default(), progress=None,
))]
#[allow(clippy::too_many_arguments)]
fn viability<'py>(
    py: Python<'py>,
    family: Option<String>,
    policy: Option<String>,
    height: GridArg,
    speed: GridArg,
    actions: Vec<(String, GridArg)>,
    params: Vec<(String, f64)>,
    max_force: Option<f64>,
    model: ModelArg,
    tol: TolArg,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let actions = actions
            .into_iter()
            .map(|(name, g)| {
                let text = g.text(&name)?;
                Ok((name, text))
            })
            .collect::<PyResult<Vec<_>>>()?;
        let req = ViabilityRequest {
            family,
            policy,
            height: height.text("height")?,
            speed: speed.text("speed")?,
            actions,
            params,
            max_force,
            model: model.into(),
            tol: tol.into(),
        };
        let (q, v, summary) = with_progress(py, progress.as_ref(), |on_cell| {
            embed::viability_with_progress(&req, on_cell)
        })?;
        let landing = |f: fn(&pmb::steps::Apex) -> f64| {
            f64_bytes(
                py,
                q.cells.iter().map(move |c| c.as_ref().map_or(f64::NAN, f)),
            )
        };
        let out = PyDict::new(py);
        out.set_item("height_m", f64_bytes(py, q.heights.iter().copied()))?;
        out.set_item("speed_mps", f64_bytes(py, q.speeds.iter().copied()))?;
        let axes = PyList::empty(py);
        for (a, values) in q.spec.actions.iter().zip(&q.action_axes) {
            axes.append((a.name.clone(), f64_bytes(py, values.iter().copied())))?;
        }
        out.set_item("actions", axes)?;
        out.set_item(
            "success",
            q.cells.iter().map(|c| c.is_ok()).collect::<Vec<bool>>(),
        )?;
        out.set_item("landing_height_m", landing(|a| a.height_m))?;
        out.set_item("landing_speed_mps", landing(|a| a.vx_mps))?;
        out.set_item(
            "failure",
            q.cells
                .iter()
                .map(|c| c.as_ref().err().copied().unwrap_or(""))
                .collect::<Vec<&str>>(),
        )?;
        out.set_item("stays", v.stays.clone())?;
        out.set_item("viable", v.viable.clone())?;
        out.set_item("measure", f64_bytes(py, v.measure.iter().copied()))?;
        out.set_item("summary", to_py(py, &summary)?)?;
        Ok(out)
    })
}

/// `pmb optimize --json`.
#[pyfunction]
#[pyo3(signature = (
    family, *, params, minimize, touchdown=TouchDownArg::default(), grid=None,
    max_step_frequency=None, vary=Vec::new(), subject_to=Vec::new(), leg=LegArg::default(),
    model=ModelArg::default(), tol=TolArg::default(),
))]
#[allow(clippy::too_many_arguments)]
fn optimize<'py>(
    py: Python<'py>,
    family: String,
    params: Vec<(String, OptimizeParamArg)>,
    minimize: String,
    touchdown: TouchDownArg,
    grid: Option<i64>,
    max_step_frequency: Option<f64>,
    vary: Vec<(String, (f64, f64))>,
    subject_to: Vec<String>,
    leg: LegArg,
    model: ModelArg,
    tol: TolArg,
) -> PyResult<Bound<'py, PyAny>> {
    guarded(|| {
        let params = params.into_iter().map(|(name, p)| {
            let p = match p {
                OptimizeParamArg::Fixed(v) => OptimizeParam::Fixed(v),
                OptimizeParamArg::Bracket(lo, hi) => OptimizeParam::Bracket(lo, hi),
            };
            (name, p)
        });
        let req = OptimizeRequest {
            family,
            touchdown: touchdown.into(),
            params: params.collect(),
            minimize,
            grid,
            max_step_frequency,
            vary: vary
                .into_iter()
                .map(|(name, (lo, hi))| (name, lo, hi))
                .collect(),
            subject_to,
            leg: leg.into(),
            model: model.into(),
            tol: tol.into(),
        };
        let value = detached(py, || pmb::cli::embed::optimize(&req))?;
        to_py(py, &value)
    })
}

/// `pmb transition --json`.
#[pyfunction]
#[pyo3(signature = (
    from_speed, to_speed, *, vy=None, max_force=None, max_steps=None, model=ModelArg::default(),
    tol=TolArg::default(),
))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments, one each
fn transition<'py>(
    py: Python<'py>,
    from_speed: f64,
    to_speed: f64,
    vy: Option<f64>,
    max_force: Option<f64>,
    max_steps: Option<usize>,
    model: ModelArg,
    tol: TolArg,
) -> PyResult<Bound<'py, PyAny>> {
    guarded(|| {
        let req = TransitionRequest {
            from_speed,
            to_speed,
            vy,
            max_force,
            max_steps,
            model: model.into(),
            tol: tol.into(),
        };
        let value = detached(py, || pmb::cli::embed::transition(&req))?;
        to_py(py, &value)
    })
}

/// `pmb families --json`: the built-in families and those declared in this process.
#[pyfunction]
fn families<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
    guarded(|| to_py(py, &pmb::cli::embed::family_list()))
}

/// `pmb steps --json` (with `three_d`, `pmb steps --3d`), without its output folder.
#[pyfunction]
#[pyo3(signature = (
    family=None, *, steps, policy=None, compare=false, three_d=false, vz=None,
    terrain=Vec::new(), stairs=None, push=Vec::new(), target_speed=None,
    touchdown=TouchDownArg::default(), params=Vec::new(), model=ModelArg::default(),
    tol=TolArg::default(),
))]
#[allow(clippy::too_many_arguments)]
fn steps<'py>(
    py: Python<'py>,
    family: Option<String>,
    steps: usize,
    policy: Option<String>,
    compare: bool,
    three_d: bool,
    vz: Option<f64>,
    terrain: Vec<(usize, f64)>,
    stairs: Option<String>,
    push: Vec<(usize, f64, Option<f64>)>,
    target_speed: Option<f64>,
    touchdown: TouchDownArg,
    params: Vec<(String, f64)>,
    model: ModelArg,
    tol: TolArg,
) -> PyResult<Bound<'py, PyAny>> {
    guarded(|| {
        let req = StepsRequest {
            family,
            policy,
            compare,
            three_d,
            vz,
            steps,
            terrain,
            stairs,
            push,
            target_speed,
            touchdown: touchdown.into(),
            params,
            model: model.into(),
            tol: tol.into(),
        };
        let value = detached(py, || pmb::cli::embed::steps(&req))?;
        to_py(py, &value)
    })
}

/// `pmb stability --json` (with `three_d`, `pmb stability --3d`).
#[pyfunction]
#[pyo3(signature = (
    family=None, *, policy=None, three_d=false, vz=None, touchdown=TouchDownArg::default(),
    params=Vec::new(), model=ModelArg::default(), tol=TolArg::default(),
))]
#[allow(clippy::too_many_arguments)]
fn stability<'py>(
    py: Python<'py>,
    family: Option<String>,
    policy: Option<String>,
    three_d: bool,
    vz: Option<f64>,
    touchdown: TouchDownArg,
    params: Vec<(String, f64)>,
    model: ModelArg,
    tol: TolArg,
) -> PyResult<Bound<'py, PyAny>> {
    guarded(|| {
        let req = StabilityRequest {
            family,
            policy,
            three_d,
            vz,
            touchdown: touchdown.into(),
            params,
            model: model.into(),
            tol: tol.into(),
        };
        let value = detached(py, || pmb::cli::embed::stability(&req))?;
        to_py(py, &value)
    })
}

/// `pmb robustness --json` (with `speeds`, over touch-down vx).
#[pyfunction]
#[pyo3(signature = (
    family=None, *, policy=None, steps=None, max_force=None, stair_run=None, speeds=None,
    touchdown=TouchDownArg::default(), model=ModelArg::default(), tol=TolArg::default(),
))]
#[allow(clippy::too_many_arguments)]
fn robustness<'py>(
    py: Python<'py>,
    family: Option<String>,
    policy: Option<String>,
    steps: Option<usize>,
    max_force: Option<f64>,
    stair_run: Option<f64>,
    speeds: Option<String>,
    touchdown: TouchDownArg,
    model: ModelArg,
    tol: TolArg,
) -> PyResult<Bound<'py, PyAny>> {
    guarded(|| {
        let req = RobustnessRequest {
            policy,
            family,
            steps,
            max_force,
            stair_run,
            speeds,
            touchdown: touchdown.into(),
            model: model.into(),
            tol: tol.into(),
        };
        let value = detached(py, || pmb::cli::embed::robustness(&req))?;
        to_py(py, &value)
    })
}

/// `pmb scan --json`.
#[pyfunction]
#[pyo3(signature = (
    family, *, param, range, touchdown=TouchDownArg::default(), model=ModelArg::default(),
    tol=TolArg::default(), verify=false,
))]
#[allow(clippy::too_many_arguments)]
fn scan<'py>(
    py: Python<'py>,
    family: String,
    param: String,
    range: GridArg,
    touchdown: TouchDownArg,
    model: ModelArg,
    tol: TolArg,
    verify: bool,
) -> PyResult<Bound<'py, PyAny>> {
    guarded(|| {
        let req = ScanRequest {
            family,
            touchdown: touchdown.into(),
            param,
            range: range.text("range")?,
            model: model.into(),
            tol: tol.into(),
            verify,
        };
        let value = detached(py, || pmb::cli::embed::scan(&req))?;
        to_py(py, &value)
    })
}

/// Microseconds per call of `number` calls of the Rust side of `pmb.gait("tuned-quartic",
/// theta0_deg=...)`, timed in Rust (bench/gait_call.py sets them beside the Python call's):
/// `embed`, what `pmb.gait` runs (argument checks, the SLIP periodic angle when no theta0 is
/// given, the verified gait with its series, the JSON value), or the bare library call (the
/// SLIP angle when needed, then `pmb_gait::<TunedQuartic>` on a reused workspace).
#[pyfunction]
#[pyo3(signature = (number, *, theta0_deg=None, library=false))]
fn _rust_gait_us(
    py: Python<'_>,
    number: u32,
    theta0_deg: Option<f64>,
    library: bool,
) -> PyResult<f64> {
    use pmb::families::TunedQuartic;
    use pmb::gait::{GaitOptions, pmb_gait};
    use pmb::stance::{Sampling, Workspace};
    use pmb::{Model, TouchDown};
    use std::hint::black_box;

    guarded(|| {
        detached(py, || {
            let req = GaitRequest {
                family: "tuned-quartic".into(),
                touchdown: TouchDownRequest {
                    theta0_deg,
                    ..TouchDownRequest::default()
                },
                tol: TolRequest {
                    rtol: Some(1e-10),
                    method: None,
                },
                series: true,
                ..GaitRequest::default()
            };
            let (model, opts) = (
                Model::PAPER,
                GaitOptions {
                    series: Some(Sampling::Steps),
                    // As `pmb.gait`: the default leg's knee, reported where it can carry it.
                    leg: Some(pmb::leg::Leg::DEFAULT),
                    leg_required: false,
                    ..GaitOptions::new(1e-10)
                },
            );
            let mut ws = Workspace::new();
            let mut call = || -> Result<(), CliError> {
                if !library {
                    black_box(pmb::cli::embed::gait(black_box(&req))?);
                    return Ok(());
                }
                let theta0 = match theta0_deg {
                    Some(d) => d.to_radians(),
                    None => pmb::slip::periodic_attack_angle_in(
                        3.0,
                        -0.5,
                        &model,
                        &opts.stance,
                        &mut ws,
                    )
                    .map_err(pmb::gait::GaitError::from)?,
                };
                let td = TouchDown::new(theta0, 3.0, -0.5, &model)
                    .map_err(pmb::gait::GaitError::from)?;
                black_box(pmb_gait::<TunedQuartic>(
                    black_box(&td),
                    &model,
                    &[],
                    &opts,
                    &mut ws,
                )?);
                Ok(())
            };
            call()?;
            let start = std::time::Instant::now();
            for _ in 0..number {
                call()?;
            }
            Ok(start.elapsed().as_secs_f64() * 1e6 / f64::from(number.max(1)))
        })
    })
}

/// Panics on purpose, inside the guard: lets the tests see that a panic reaches Python as
/// `RuntimeError("internal error: ...")` and never as `PanicException`.
#[pyfunction]
fn _panic_for_tests(py: Python<'_>) -> PyResult<()> {
    guarded(|| {
        detached(py, || -> Result<(), CliError> {
            panic!("a deliberate test panic")
        })
    })
}

/// Native half of the `pmb` package: use `pmb` itself (its functions are documented there).
#[pymodule]
mod _pmb {
    #[pymodule_export]
    use super::{
        _panic_for_tests, _rust_gait_us, InfeasibleError, declare, families, gait, optimize,
        report, robustness, scan, stability, steps, sweep, table1, transition, viability,
    };

    #[pymodule_init]
    fn init(m: &pyo3::Bound<'_, pyo3::types::PyModule>) -> pyo3::PyResult<()> {
        use pyo3::types::PyModuleMethods;
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
