"""pmb: running gaits of a point-mass biped (PMB) and SLIP, planned from declared stance
paths and verified against forward dynamics -- the `pmb` command of this repository as
Python functions.

    >>> import pmb
    >>> g = pmb.gait("tuned-quartic")   # the paper's touch-down: vx0 3 m/s, vy0 -0.5 m/s
    >>> round(g.max_force_n, 1), g.profile
    (1294.9, 'single-hump')
    >>> s = g.series()                  # NumPy arrays: s["t_s"], s["force_n"], ...

Every result's attributes are the fields of the command's JSON (`pmb gait --json` and so
on): the same names, the same SI units, None where the JSON has null. The science (model,
families, metrics, the paper's studies) is in the repository's docs/model.md.

Errors: a bad argument raises ValueError with the message the CLI prints; valid arguments
for which no gait exists raise InfeasibleError (`.kind`, `.t_s`); an argument of the wrong
type raises TypeError. Sweeps, optimisation, scans and gaits release the GIL.
"""

from __future__ import annotations

import numbers
import os
import re
import sys
import warnings
from collections.abc import Mapping
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _pmb
from ._pmb import InfeasibleError

__version__: str = _pmb.__version__

__all__ = [
    "Family",
    "Gait",
    "InfeasibleError",
    "OptimizeResult",
    "RobustnessResult",
    "KNEE_SERIES_COLUMNS",
    "SPACE_SERIES_COLUMNS",
    "SERIES_COLUMNS",
    "DesignResult",
    "ScanResult",
    "StabilityResult",
    "StepsResult",
    "SweepResult",
    "TransitionResult",
    "ViabilityResult",
    "families",
    "gait",
    "optimize",
    "report",
    "robustness",
    "scan",
    "stability",
    "steps",
    "sweep",
    "table1",
    "transition",
    "viability",
]

#: The columns of `Gait.series()`: the header of the CLI's `--series` CSV (SI units).
SERIES_COLUMNS: Tuple[str, ...] = (
    "t_s",
    "x_m",
    "y_m",
    "xd_mps",
    "yd_mps",
    "force_n",
    "fx_n",
    "fy_n",
    "power_w",
)

SPACE_SERIES_COLUMNS: Tuple[str, ...] = ("z_m", "zd_mps", "fz_n")
"""The series' lateral columns of a 3D gait (`pmb.gait(..., vz=...)`), after `SERIES_COLUMNS`."""

KNEE_SERIES_COLUMNS: Tuple[str, ...] = (
    "knee_angle_deg",
    "knee_torque_nm",
    "knee_speed_radps",
    "knee_power_w",
    "motor_torque_nm",
    "motor_speed_radps",
)

Grid = Union[str, Tuple[float, float, float]]
"""An `A:B:STEP` grid (both ends included): that text, or the tuple `(start, stop, step)`.
Where values are taken too (`sweep`'s angles and `over`), a list or a NumPy array is the
values themselves."""


class _Default(float):
    """A default that reads as its number (in `help()` and signatures) and is still told
    apart from the same number given: `vx=3.0` by default must not clash with `speed=`."""

    __slots__ = ()

    def __repr__(self) -> str:
        return float.__repr__(self)


_VX = _Default(3.0)
_VY = _Default(-0.5)

# `model=` keys: the names of the JSON's `model` object, so `g.model` can be passed back.
_MODEL_KEYS = ("mass_kg", "leg_length_m", "stiffness_n_per_m", "gravity_mps2")


def _real(name: str, value, optional: bool = False):
    """A number given by keyword `name`: a bool is no number (True would run as 1.0), and None
    only where the keyword's default is None (vx=None would silently run at the default)."""
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a number, got {type(value).__name__} {value!r}")
    return value


def _touchdown(theta0_deg, vx, vy, speed, beta0_deg) -> Dict[str, Any]:
    return {
        "theta0_deg": _real("theta0_deg", theta0_deg, optional=True),
        "vx": None if vx is _VX else _real("vx", vx),
        "vy": None if vy is _VY else _real("vy", vy),
        "speed": _real("speed", speed, optional=True),
        "beta0_deg": _real("beta0_deg", beta0_deg, optional=True),
    }


def _model(model: Optional[Mapping]) -> Dict[str, Any]:
    if model is None:
        model = {}
    if not isinstance(model, Mapping):
        raise TypeError(f"model: expected a dict such as Gait.model, got {type(model).__name__}")
    for key in model:
        if key not in _MODEL_KEYS:
            raise ValueError(f"model: unknown key {key!r} (known: {', '.join(_MODEL_KEYS)})")
    return {key: model.get(key) for key in _MODEL_KEYS}


# `leg=` keys: those of the JSON's `leg` object (its `infeasible` is an answer, not asked).
_LEG_KEYS = ("thigh_m", "shank_m", "gear")


def _leg(leg: Optional[Mapping]) -> Dict[str, Any]:
    if leg is None:
        leg = {}
    if not isinstance(leg, Mapping):
        raise TypeError(f"leg: expected a dict such as Gait.leg, got {type(leg).__name__}")
    for key in leg:
        if key not in _LEG_KEYS and key != "infeasible":
            raise ValueError(f"leg: unknown key {key!r} (known: {', '.join(_LEG_KEYS)})")
    return {key: _real(f"leg[{key!r}]", leg.get(key), optional=True) for key in _LEG_KEYS}


def _leg_given(leg: Mapping) -> Dict[str, Any]:
    """A leg asked for (the default one for `{}`): its segments filled in, so the sweep sees a
    leg flag."""
    checked = _leg(leg)
    if all(v is None for v in checked.values()):
        checked["thigh_m"] = 0.5
    return checked


def _tol(rtol, method) -> Dict[str, Any]:
    if method is not None and not isinstance(method, str):
        raise TypeError(f"method: expected a str such as 'spectral', got {type(method).__name__}")
    return {"rtol": _real("rtol", rtol), "method": method}


def _params(params: Optional[Mapping]) -> List[Tuple[Any, Any]]:
    if params is None:
        return []
    if not isinstance(params, Mapping):
        raise TypeError(f"params: expected a dict NAME -> value, got {type(params).__name__}")
    return list(params.items())


def _floats(data: bytes) -> np.ndarray:
    # The native side sends native-endian f64; copy so the array is writable.
    return np.frombuffer(data, dtype=np.float64).copy()


# --- Errors in Python's terms -------------------------------------------------------------
# The native side raises the CLI's messages, which name its flags; a Python caller gave
# keywords. Each flag is rewritten as the keyword that sets it (the model's and the leg's as
# their dict keys), and PyO3's extraction errors lose Rust's type names.

_FLAG_KEYWORDS: Dict[str, str] = {
    "param": "params",
    "mass": 'model["mass_kg"]',
    "leg-length": 'model["leg_length_m"]',
    "stiffness": 'model["stiffness_n_per_m"]',
    "gravity": 'model["gravity_mps2"]',
    "thigh": 'leg["thigh_m"]',
    "shank": 'leg["shank_m"]',
    "gear": 'leg["gear"]',
    "action": "actions",
    "3d": "three_d",
}

# Where a function's keyword differs from the table above (`scan(param=...)` is one name).
_FUNCTION_KEYWORDS: Dict[str, Dict[str, str]] = {"scan": {"param": "param"}}

# `--flag`, with clap's `<VALUE>` after it (`'--rtol <RTOL>'`), as clap or pmb writes it.
_FLAG = re.compile(r"--(3d|[a-z][a-z0-9]*(?:-[a-z0-9]+)*)(?: <[^>]*>)?")


def _python_terms(message: str, function: str) -> str:
    """`message` with the CLI's flags as `function`'s keywords."""
    table = {**_FLAG_KEYWORDS, **_FUNCTION_KEYWORDS.get(function, {})}
    return _FLAG.sub(lambda m: table.get(m.group(1), m.group(1).replace("-", "_")), message)


# A wrong type PyO3 refused in a dict argument: `failed to extract field TouchDownArg.vx`,
# the reason (`must be real number, not str`) its cause. The Python layer checks the types
# before, so this is the fallback.
_EXTRACT = re.compile(r"failed to extract field (\w+)\.(\w+)")
# The dict argument each native struct is, when its fields are keys of a keyword's dict.
_STRUCT_KEYWORDS = {"ModelArg": "model", "LegArg": "leg"}


def _type_terms(error: TypeError) -> str:
    """PyO3's extraction message as `keyword: why`, without Rust's type names."""
    message = str(error)
    m = _EXTRACT.search(message)
    if m is None:
        return message
    struct, field = m.groups()
    name = f'{_STRUCT_KEYWORDS[struct]}["{field}"]' if struct in _STRUCT_KEYWORDS else field
    why = str(error.__cause__) if error.__cause__ is not None else "a value of the wrong type"
    return f"{name}: {why}"


class _Native:
    """`_pmb` with its errors in Python's terms (see `_python_terms`)."""

    def __getattr__(self, function: str):
        native = getattr(_pmb, function)

        def call(*args, **kwargs):
            try:
                return native(*args, **kwargs)
            except InfeasibleError as e:
                again = InfeasibleError(_python_terms(str(e), function))
                again.kind, again.t_s = e.kind, e.t_s
                raise again from None
            except ValueError as e:
                raise ValueError(_python_terms(str(e), function)) from None
            except TypeError as e:
                raise TypeError(_type_terms(e)) from None

        return call


_native = _Native()


# --- Grids and values ---------------------------------------------------------------------

def _grid(name: str, value) -> str:
    """A grid where only a grid is taken: the text "A:B:STEP" or the tuple (start, stop, step),
    both ends included."""
    if isinstance(value, str):
        return value
    if isinstance(value, tuple):
        if len(value) != 3:
            raise ValueError(
                f"{name}: a tuple is a grid (start, stop, step), got {len(value)} item(s)"
            )
        a, b, step = (float(_real(f"{name}[{k}]", v)) for k, v in enumerate(value))
        return f"{a!r}:{b!r}:{step!r}"
    if isinstance(value, (list, np.ndarray)):
        raise ValueError(
            f"{name}: takes a grid, (start, stop, step) or \"A:B:STEP\", not a list of values"
        )
    raise TypeError(
        f"{name}: expected a grid (start, stop, step) or \"A:B:STEP\", got {type(value).__name__}"
    )


def _is_values(value) -> bool:
    """Whether `value` is a list of values (a list, a NumPy array, another sequence), not a
    grid (a str or a tuple) nor one number."""
    if isinstance(value, (str, tuple, bytes)) or np.ndim(value) == 0:
        return False
    return isinstance(value, (list, np.ndarray, Sequence))


def _grid_or_values(name: str, value) -> str:
    """A grid (a str "A:B:STEP" or a tuple (start, stop, step)), the values themselves (a list
    or a NumPy array, in increasing order) or one number, as `pmb sweep --over` reads it."""
    if not _is_values(value):
        if isinstance(value, (str, tuple)):
            return _grid(name, value)
        return repr(float(_real(name, value.item() if isinstance(value, np.ndarray) else value)))
    values = list(np.asarray(value, dtype=object).ravel())
    if not values:
        raise ValueError(f"{name}: no values")
    return ",".join(repr(float(_real(f"{name}[{k}]", v))) for k, v in enumerate(values))


# --- Progress ------------------------------------------------------------------------------

class _Bar:
    """`progress=True`: a tqdm bar when tqdm is installed (imported only then), else a line on
    standard error rewritten in place."""

    def __init__(self, what: str):
        self.what = what
        self.bar = None
        self.plain = False
        self.closed = False

    def __call__(self, done: int, total: int) -> None:
        if self.bar is None and not self.plain:
            try:
                from tqdm.auto import tqdm
            except ImportError:
                self.plain = True
            else:
                self.bar = tqdm(total=total, desc=self.what, unit="cell")
        if self.bar is not None:
            self.bar.update(done - self.bar.n)
        else:
            sys.stderr.write(f"\r{self.what}: {done}/{total} cells ({100.0 * done / max(total, 1):.0f}%)")
            sys.stderr.flush()
        if done == total:
            self.close()

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        if self.bar is not None:
            self.bar.close()
        elif self.plain:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _progress(progress, what: str):
    """`progress=`: None/False (none), True (a bar, `_Bar`) or a callable `(done, total)`."""
    if progress is None or progress is False:
        return None
    if progress is True:
        return _Bar(what)
    if callable(progress):
        return progress
    raise TypeError(
        f"progress: expected a callable (done, total), True or None, got {type(progress).__name__}"
    )


def _with_progress(call, progress):
    """Runs `call(progress)`, closing a bar that an error left open."""
    try:
        return call(progress)
    finally:
        if isinstance(progress, _Bar):
            progress.close()


class _Record:
    """A JSON object of the CLI as attributes; `to_dict()` gives the object back."""

    def __init__(self, fields: Dict[str, Any]):
        self._fields = fields
        self.__dict__.update(fields)

    def to_dict(self) -> Dict[str, Any]:
        """The command's JSON object (a copy), as `json.loads` of `--json` gives it."""
        return dict(self._fields)

    def __repr__(self) -> str:
        shown = ", ".join(f"{k}={self._fields[k]!r}" for k in self._shown if k in self._fields)
        return f"pmb.{type(self).__name__}({shown})"

    _shown: Tuple[str, ...] = ()


class Gait(_Record):
    """One planned, verified, measured step: the fields of `pmb gait --json`.

    Forces in N, times in s, lengths in m, speeds in m/s, angles in deg, work in J, power
    in W; `cot` is W / (m g L) (docs/model.md). `coefficients` and `params` map names to
    values; `model` has mass_kg, leg_length_m, stiffness_n_per_m, gravity_mps2 (and can be
    passed back as `model=`).
    """

    family: str
    theta0_deg: float
    theta0_source: str
    vx0_mps: float
    vy0_mps: float
    speed_mps: float
    beta0_deg: float
    start_force_n: float
    mid_force_n: float
    max_force_n: float
    stance_time_s: float
    cot: Optional[float]
    work_j: float
    step_length_m: Optional[float]
    flight_time_s: Optional[float]
    average_speed_mps: Optional[float]
    humps: int
    profile: str
    peak_power_w: float
    max_friction_ratio: float
    verification_error_m: Optional[float]
    periodic: bool
    rtol: float
    method: str
    spectral_degree: Optional[int]
    spectral_fallback: Optional[str]
    # None, or why the flight after the stance does not come down ({"kind", "message"}); then
    # step_length_m, flight_time_s, average_speed_mps and cot are None.
    landing: Optional[Dict[str, str]]
    coefficients: Dict[str, float]
    params: Dict[str, float]
    model: Dict[str, float]
    # `pmb.gait` only (docs/model.md "A robot's leg and its limits"): the leg
    # ({"thigh_m", "shank_m", "gear", "infeasible"}: None, or why the leg cannot carry the
    # stance, {"kind", "message"}; then the knee fields are None), the knee's maxima in N m,
    # rad/s and W, its angle range [min, max] in deg (180 = straight), the motor's maxima.
    leg: Dict[str, Any]
    max_knee_torque_nm: Optional[float]
    knee_angle_range_deg: Optional[List[float]]
    max_knee_speed_radps: Optional[float]
    peak_knee_power_w: Optional[float]
    max_motor_torque_nm: Optional[float]
    max_motor_speed_radps: Optional[float]
    # The take-off quintic only (`pmb gait --family takeoff-quintic --json`): the solved
    # take-off leg angle, the take-off velocity reached, and an asymmetric stance's identities
    # (docs/model.md "Asymmetric stance"); absent for every other family.
    theta1_deg: float
    takeoff_vx_mps: float
    takeoff_vy_mps: float
    signed_work_j: float
    energy_change_j: float
    angular_momentum_change: float
    # A 3D gait only (`pmb.gait(..., vz=...)`, docs/model.md "The stance in 3D"): the lateral
    # touch-down velocity (m/s), the foot azimuth (deg), the take-off velocity's lateral
    # component (takeoff_vx_mps and takeoff_vy_mps as above), the azimuth swept about the foot
    # (deg; None when the COM passes over it), the closest approach (m), h (m^2/s) and the COM's
    # horizontal travel to the next touch-down [dx, dz] (m).
    vz0_mps: float
    foot_azimuth_deg: float
    takeoff_vz_mps: float
    dpsi_deg: Optional[float]
    rho_min_m: float
    h_m2ps: float
    step_displacement_m: List[float]

    _shown = ("family", "theta0_deg", "max_force_n", "stance_time_s", "cot", "profile")

    def __init__(self, fields: Dict[str, Any], series: Optional[bytes] = None):
        super().__init__(fields)
        self._series = series

    def series(self) -> Dict[str, np.ndarray]:
        """The stance time series, as `pmb gait --series` writes it (at the integrator's
        steps, or every `series_dt` seconds if `pmb.gait` was given one): one float64 array
        per column of `SERIES_COLUMNS` (t_s, x_m, y_m, xd_mps,
        yd_mps, force_n, fx_n, fy_n, power_w) and, when the gait's leg carries the stance, of
        `KNEE_SERIES_COLUMNS` (knee angle in deg, torque in N m, speed in rad/s, power in W,
        the motor's torque and speed), time increasing from 0 to `stance_time_s`.

        Recorded by `pmb.gait` only: the gaits inside `table1()` and `optimize()` results
        have none (ValueError); run `pmb.gait` with their arguments for it.
        """
        if self._series is None:
            raise ValueError(
                "this gait has no series: pmb.gait records one "
                f"(e.g. pmb.gait({self.family!r}, ...) with this gait's arguments)"
            )
        columns = SERIES_COLUMNS
        if self._fields.get("vz0_mps") is not None:
            columns = columns + SPACE_SERIES_COLUMNS
        leg = self._fields.get("leg")
        if leg is not None and leg.get("infeasible") is None:
            columns = columns + KNEE_SERIES_COLUMNS
        rows = _floats(self._series).reshape(-1, len(columns))
        return {name: rows[:, k].copy() for k, name in enumerate(columns)}


class OptimizeResult(_Record):
    """The fields of `pmb optimize --json`; `gait` is the optimum's `Gait`.

    One free parameter: `param` and `value`; several: `params` (name -> value).
    """

    family: str
    objective: str
    max_force_n: float
    cot: float
    bracket: Dict[str, List[float]]
    at_bound: Dict[str, bool]
    method: str
    xtol: float
    grid: int
    evaluations: int
    infeasible_grid_points: int
    step_frequency_hz: float
    max_step_frequency_hz: Optional[float]
    at_step_frequency_limit: Optional[bool]
    gait: Gait

    _shown = ("family", "objective", "param", "value", "params", "max_force_n", "cot")

    def __init__(self, fields: Dict[str, Any]):
        super().__init__(fields)
        self.gait = Gait(fields["gait"])


class DesignResult(_Record):
    """The fields of `pmb optimize --json` for a constrained design (`vary=`, `subject_to=`,
    `leg=`, or a metric the paper's optimisation does not take): `optimum` (name -> value,
    keyed as given: "a", "theta0-deg", ...), `minimize`, `objective` (its value, in
    `objective_unit`), `active` (the limits holding with equality, as written), `multipliers`
    (limit -> the objective gained per unit the limit is relaxed), `limits` (each limit's value
    at the optimum), `kkt_residual` and `converged` (whether the optimality conditions hold to
    1e-4: a verified local optimum), the work done, and `gait`, the verified gait there.
    """

    family: str
    optimum: Dict[str, float]
    minimize: str
    objective: float
    objective_unit: str
    active: List[str]
    multipliers: Dict[str, float]
    limits: List[Dict[str, Any]]
    at_bound: Dict[str, bool]
    kkt_residual: float
    converged: bool
    slsqp_statuses: List[str]
    method: str
    gradients: str
    gradient_evaluations: int
    exact_gradients: int
    differenced_because: Optional[str]
    gaits: int
    starts: int
    grid: int
    wall_time_s: float
    gait: Gait

    _shown = ("family", "minimize", "objective", "optimum", "active", "converged")

    def __init__(self, fields: Dict[str, Any]):
        super().__init__(fields)
        self.gait = Gait(fields["gait"])


class ScanResult(_Record):
    """The fields of `pmb scan --json`: `rows` (one dict per grid value, `feasible` or the
    `reason`), `threshold` (the single/double-hump transition located by root finding, or
    None with `threshold_reason`) and every `transitions`.
    """

    family: str
    param: str
    range: Dict[str, Any]
    theta0_deg: float
    theta0_source: str
    rows: List[Dict[str, Any]]
    threshold: Optional[Dict[str, Any]]
    threshold_reason: Optional[str]
    transitions: List[Dict[str, Any]]

    _shown = ("family", "param", "threshold")


class StabilityResult(_Record):
    """The fields of `pmb stability --json`: `policy`, `family`, `multipliers` (`[re, im]`
    pairs, modulus-descending), `moduli`, `multiplier_error`, `neutral` (the indices held at 1
    by a kept quantity), `stable`, `verdict`, `state` (what the map maps). The apex map's
    `jacobian` and `apex` in the plane; with `three_d` the periodic alternating gait's
    `vz0_mps`, `foot_azimuth_deg` and `heading_deg` (docs/model.md "The stance in 3D")."""

    policy: str
    family: str
    multipliers: List[List[float]]
    moduli: List[float]
    multiplier_error: float
    neutral: List[int]
    stable: bool
    verdict: str
    state: List[str]

    _shown = ("policy", "family", "moduli", "verdict")


class StepsResult(_Record):
    """The fields of `pmb steps --json`: `steps` (one dict per stance), `completed`, and
    `failure` (None, or the step and why it could not be planned); planar runs add the apex
    per step and the policy's `target`, 3D runs (`three_d=True`) the periodic gait's
    `vz0_mps` and `periodic_foot_azimuth_deg`, and per step the side, heading, foot azimuth,
    COM and footprint. With `compare=True` the fields are `runs`, one such object per policy."""

    _shown = ("policy", "family", "completed")


class RobustnessResult(_Record):
    """The fields of `pmb robustness --json` (docs/model.md "Terrain: how large an unseen
    step a policy survives"): `policies`, one dict per policy with its `family`,
    `max_step_up_m`, `max_step_down_m`, `max_stair_rise_m` (m) and, for each of `step_up`,
    `step_down`, `stairs`, the run just beyond the margin (`fails_beyond`); the settings
    `steps`, `disturbance_step`, `height_tol_m` (the bisection's tolerance), `search_m`,
    `stair_run_m`, `max_force_n` and the touch-down `speed_mps`. With `speeds`, `speeds` holds
    one such list per touch-down vx (`vx_mps`, `speed_mps`, `policies`; a policy that could
    not be measured there has `error` with its `kind` and `message`)."""

    _shown = ("steps", "height_tol_m")


class TransitionResult(_Record):
    """The fields of `pmb transition --json`: `steps` (one dict per step with the gait's
    fields, `takeoff_vx_mps`, `takeoff_vy_mps`, `theta1_deg`, its `target` and the apex after
    it), `steps_needed`, the force limit `max_force_n` and `max_force_source`, `scheme` (how
    the intermediate targets are chosen), `one_fewer` (why one step fewer fails, or None),
    the two periodic gaits `from` and `to` (read it as `getattr(r, "from")` or
    `r.to_dict()["from"]`).
    """

    steps: List[Dict[str, Any]]
    steps_needed: int
    max_force_n: float
    max_force_source: str
    scheme: str
    one_fewer: Optional[Dict[str, Any]]
    to: Dict[str, Any]

    _shown = ("steps_needed", "max_force_n")


class SweepResult:
    """A sweep over attack angles `theta0_deg` (rows) and velocity angles `beta0_deg`
    (columns), as NumPy arrays of shape (len(theta0_deg), len(beta0_deg)); a general sweep
    (`over`) has one array dimension per axis, in the order given.

    `axes`: name -> the axis' values, for every axis in order (the two-angle sweep's are
    "theta0-deg" and "beta0-deg"; a general sweep's `theta0_deg`/`beta0_deg` are empty
    unless swept).

    Every column of the CLI's sweep.csv, by its name there, one value per cell: `cot`,
    `max_force_n` (N), `stance_time_s` (s), `step_length_m` (m), `humps` (a count, as
    float64), `start_force_n`, `mid_force_n` (N), `work_j` (J), `ni` (the combined index),
    `verification_error_m` (m; NaN unless `verify`), `step_frequency_hz` (Hz) and
    `max_knee_torque_nm` (N m; NaN everywhere unless the sweep was given a `leg`): NaN where
    the cell is infeasible (the CSV's empty cell); `feasible`, `periodic` and
    `within_step_frequency_limit` (bool; False where infeasible); `reason` (str: the failure's
    kind, "" where feasible), `profile` (str, "" where infeasible); `failure_t_s` (s, NaN where
    none). `columns` maps each CSV column, in the CSV's order, to its array, the axes'
    columns (`theta0_deg`, `speed_mps`, `param_a`, ...) included as per-cell values;
    `to_dict()` and `to_pandas()` give one row per cell, as the CSV.
    `summary` is the dict of the CLI's summary.json (the optima, counts by reason, NI).
    For Matplotlib's contourf(x, y, z) over (theta0, beta0), pass `z = cot.T`.
    """

    theta0_deg: np.ndarray
    beta0_deg: np.ndarray
    axes: Dict[str, np.ndarray]
    cot: np.ndarray
    max_force_n: np.ndarray
    max_knee_torque_nm: np.ndarray
    feasible: np.ndarray
    reason: np.ndarray
    failure_t_s: np.ndarray
    stance_time_s: np.ndarray
    step_length_m: np.ndarray
    humps: np.ndarray
    profile: np.ndarray
    start_force_n: np.ndarray
    mid_force_n: np.ndarray
    work_j: np.ndarray
    ni: np.ndarray
    periodic: np.ndarray
    verification_error_m: np.ndarray
    step_frequency_hz: np.ndarray
    within_step_frequency_limit: np.ndarray
    columns: Dict[str, np.ndarray]
    summary: Dict[str, Any]

    _FLOATS = (
        "cot", "max_force_n", "max_knee_torque_nm", "failure_t_s", "stance_time_s",
        "step_length_m", "humps", "start_force_n", "mid_force_n", "work_j", "ni",
        "verification_error_m", "step_frequency_hz",
    )
    _BOOLS = ("feasible", "periodic", "within_step_frequency_limit")
    _STRINGS = ("reason", "profile")

    def __init__(self, raw: Dict[str, Any]):
        self.theta0_deg = _floats(raw["theta0_deg"])
        self.beta0_deg = _floats(raw["beta0_deg"])
        self.axes = {name: _floats(values) for name, values in raw["axes"]}
        shape = tuple(len(v) for v in self.axes.values())
        for name in self._FLOATS:
            setattr(self, name, _floats(raw[name]).reshape(shape))
        for name in self._BOOLS:
            setattr(self, name, np.array(raw[name], dtype=bool).reshape(shape))
        for name in self._STRINGS:
            setattr(self, name, np.array(raw[name], dtype=str).reshape(shape))
        self.summary = raw["summary"]
        names = raw["columns"]
        axes = len(self.axes)
        points = _floats(raw["points"]).reshape(-1, axes) if axes else np.empty((0, 0))
        self.columns = {
            name: points[:, k].reshape(shape) for k, name in enumerate(names[:axes])
        }
        self.columns.update((name, getattr(self, name)) for name in names[axes:])

    def to_dict(self) -> Dict[str, List[Any]]:
        """sweep.csv as a dict: column name -> list, one entry per cell in the CSV's order (the
        first axis outermost); NaN, "" and False where the CSV leaves an infeasible cell empty
        (see the class)."""
        return {name: a.ravel().tolist() for name, a in self.columns.items()}

    def to_pandas(self):
        """sweep.csv as a pandas DataFrame, one row per cell (`to_dict()`'s columns). Needs
        pandas, imported only here."""
        try:
            import pandas
        except ImportError as e:
            raise ImportError(
                "SweepResult.to_pandas() needs pandas, which is not installed "
                "(pip install pandas); to_dict() gives the same columns without it"
            ) from e
        return pandas.DataFrame(self.to_dict())

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"pmb.SweepResult(family={s['family']!r}, shape={self.cot.shape}, "
            f"feasible={s['feasible']}, infeasible={s['infeasible']})"
        )


class ViabilityResult:
    """A viability map (`pmb viability`; docs/model.md "Viability: the Q-map and its viable
    set") as NumPy arrays. The states are `height_m` (m, axis 0) x `speed_mps` (m/s, axis 1);
    `actions` maps each action axis' name (`theta0-deg` first as given, ...) to its values.

    Per cell, shape (heights, speeds, *action axes' lengths): `success` (bool),
    `landing_height_m` (m) and `landing_speed_mps` (m/s), NaN where the step fails,
    `failure` (str: the kind, "" where it succeeds), `stays` (bool: it succeeds into the
    viable set). Per state, shape (heights, speeds): `viable` (bool) and `measure` (the share
    of its actions that stay viable, 0 to 1). `summary` is the CLI's `--json` summary.
    """

    height_m: np.ndarray
    speed_mps: np.ndarray
    actions: Dict[str, np.ndarray]
    success: np.ndarray
    landing_height_m: np.ndarray
    landing_speed_mps: np.ndarray
    failure: np.ndarray
    stays: np.ndarray
    viable: np.ndarray
    measure: np.ndarray
    summary: Dict[str, Any]

    def __init__(self, raw: Dict[str, Any]):
        self.height_m = _floats(raw["height_m"])
        self.speed_mps = _floats(raw["speed_mps"])
        self.actions = {name: _floats(values) for name, values in raw["actions"]}
        states = (len(self.height_m), len(self.speed_mps))
        cells = states + tuple(len(v) for v in self.actions.values())
        self.success = np.array(raw["success"], dtype=bool).reshape(cells)
        self.landing_height_m = _floats(raw["landing_height_m"]).reshape(cells)
        self.landing_speed_mps = _floats(raw["landing_speed_mps"]).reshape(cells)
        self.failure = np.array(raw["failure"], dtype=str).reshape(cells)
        self.stays = np.array(raw["stays"], dtype=bool).reshape(cells)
        self.viable = np.array(raw["viable"], dtype=bool).reshape(states)
        self.measure = _floats(raw["measure"]).reshape(states)
        self.summary = raw["summary"]

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"pmb.ViabilityResult(policy={s['policy']!r}, family={s['family']!r}, "
            f"states={s['states']}, actions_per_state={s['actions_per_state']}, "
            f"viable_states={s['viable_states']})"
        )


class Family:
    """A family declared at run time: the text of a `family!` declaration (README "Declare a
    family at run time"), checked, differentiated and fitted as the macro does. Usable
    wherever a family name is (`pmb.gait(Family(text))`). A bad text raises ValueError with
    the rustc-style diagnostics `pmb --family-file` prints. Declaring a family of a name
    already declared replaces it for the rest of the process; one named like a built-in runs
    as `NAME-declared` (a warning says so), as with `pmb --family-file`, and the built-in is
    unchanged. A text is at most
    1 MiB (the family file's cap), and a process keeps at most 1024 distinct declarations
    (each stays in memory until it ends): vary a `params:` value rather than the text."""

    def __init__(self, text: str):
        if not isinstance(text, str):
            raise TypeError(f"pmb.Family takes the declaration's text (str), not {type(text).__name__}")
        self.text = text
        #: The name the functions take for it (the declared name in the CLI's style;
        #: `NAME-declared` when a built-in has that name, with a warning).
        self.name, warning = _native.declare(text)
        if warning:
            warnings.warn(warning, stacklevel=2)

    @classmethod
    def from_file(cls, path: Union[str, "os.PathLike[str]"]) -> "Family":
        """The family declared in a file (what `pmb --family-file FILE` reads)."""
        with open(path, encoding="utf-8") as f:
            return cls(f.read())

    def __str__(self) -> str:
        return self.name

    def __repr__(self) -> str:
        return f"pmb.Family({self.name!r})"


FamilyArg = Union[str, Family]


def _family(family: FamilyArg) -> str:
    return family.name if isinstance(family, Family) else family


def gait(
    family: FamilyArg,
    *,
    theta0_deg: Optional[float] = None,
    vx: float = _VX,
    vy: float = _VY,
    speed: Optional[float] = None,
    beta0_deg: Optional[float] = None,
    params: Optional[Mapping[str, float]] = None,
    model: Optional[Mapping[str, float]] = None,
    leg: Optional[Mapping[str, float]] = None,
    rtol: float = 1e-10,
    method: Optional[str] = None,
    series_dt: Optional[float] = None,
    takeoff_vx: Optional[float] = None,
    takeoff_vy: Optional[float] = None,
    next_theta0_deg: Optional[float] = None,
    vz: Optional[float] = None,
    foot_azimuth_deg: Optional[float] = None,
    periodic_3d: bool = False,
) -> Gait:
    """Plans, verifies and measures one step: `pmb gait --json`.

    family: circle, quadratic, quartic, sextic, tuned-quartic, free-sextic or slip.
    theta0_deg: attack angle from the vertical, deg; None: the SLIP periodic angle for the
        touch-down velocity (docs/model.md "Touch-down").
    vx, vy: touch-down velocity, m/s (vy <= 0: downward) -- or instead
    speed, beta0_deg: its speed, m/s, and angle below the horizontal, deg.
    params: the family's free design parameters, e.g. {"a": -5.0} for free-sextic.
    model: any of mass_kg, leg_length_m, stiffness_n_per_m, gravity_mps2 (the paper's
        ATRIAS-equivalent SLIP for the rest).
    leg: any of thigh_m, shank_m (m) and gear (motor turns per knee turn) of the two-segment
        leg whose knee is reported (`--thigh`, `--shank`, `--gear`; defaults 0.5 m, 0.5 m, 1).
        A leg given by a segment is a limit (InfeasibleError, kind knee-overextended or
        knee-overfolded, if it cannot carry the stance); the default leg is reported where it
        can (`Gait.leg["infeasible"]` says why not).
    rtol: relative (and absolute) integration tolerance, in [1e-14, 1e-2].
    method: stance planner, "spectral" (the default for path families) or "time".
    series_dt: sample `Gait.series()` every this many seconds, in [1e-6, 1] s
        (`--series-dt`); None: at the integrator's steps.
    takeoff_vx, takeoff_vy: the take-off quintic's target take-off velocity, m/s
        (`--takeoff-vx`, `--takeoff-vy`; default the mirror image of the touch-down's); the
        result then has the CLI's theta1_deg, takeoff_vx_mps, takeoff_vy_mps, signed_work_j,
        energy_change_j and angular_momentum_change.
    next_theta0_deg: the attack angle the step's flight lands at, deg (`--next-theta0-deg`).
    vz, foot_azimuth_deg: a 3D stance (README "Running in 3D"): the lateral touch-down
        velocity, m/s, and the foot's azimuth from straight ahead toward the left, deg
        (`--vz`, `--foot-azimuth-deg`); periodic_3d=True solves the azimuth of straight
        running on alternating feet (`--periodic-3d`). The result then has vz0_mps,
        foot_azimuth_deg, takeoff_vx_mps, takeoff_vy_mps, takeoff_vz_mps, dpsi_deg, rho_min_m
        and h_m2ps, and its series the columns of SPACE_SERIES_COLUMNS.

    The result's series (`Gait.series()`) is recorded in the same run.
    Raises ValueError (bad argument), InfeasibleError (no gait), TypeError.
    """
    fields, series = _native.gait(
        _family(family),
        touchdown=_touchdown(theta0_deg, vx, vy, speed, beta0_deg),
        params=_params(params),
        model=_model(model),
        leg=_leg(leg),
        tol=_tol(rtol, method),
        series=True,
        series_dt=series_dt,
        takeoff_vx=_real("takeoff_vx", takeoff_vx, optional=True),
        takeoff_vy=_real("takeoff_vy", takeoff_vy, optional=True),
        next_theta0_deg=_real("next_theta0_deg", next_theta0_deg, optional=True),
        vz=_real("vz", vz, optional=True),
        foot_azimuth_deg=_real("foot_azimuth_deg", foot_azimuth_deg, optional=True),
        periodic_3d=bool(periodic_3d),
    )
    return Gait(fields, series)


def table1(*, rtol: float = 1e-10, method: Optional[str] = None) -> List[Gait]:
    """docs/model.md's Table 1: the seven families' gaits at vx0 3 m/s, vy0 -0.5 m/s and the
    SLIP periodic attack angle, in the paper's order (`pmb table1 --json`). `method` is the
    path families' planner (SLIP is planned in time)."""
    return [Gait(row) for row in _native.table1(tol=_tol(rtol, method))]


def report(out: Union[str, "os.PathLike[str]"], *, method: Optional[str] = None) -> Dict[str, Any]:
    """Writes the paper's study (`pmb report --out OUT`, README's main job) into the folder
    `out`: report.md, report.html and the SVG figures. Returns the paths written, as
    `{"markdown": str, "html": str, "figures": [str, ...]}`. `method` is the path families'
    planner ("spectral", the default, or "time"). Takes seconds; releases the GIL.
    Raises ValueError (a bad folder or method) or InfeasibleError (a study failed)."""
    return _native.report(os.fspath(out), method=method)


def transition(
    from_speed: float,
    to_speed: float,
    *,
    vy: float = -0.5,
    max_force: Optional[float] = None,
    max_steps: int = 50,
    model: Optional[Mapping[str, float]] = None,
    rtol: float = 1e-10,
    method: Optional[str] = None,
) -> TransitionResult:
    """The fewest asymmetric steps from the periodic gait at touch-down speed `from_speed`
    to the one at `to_speed` (m/s, both touching down with `vy`, at their SLIP periodic
    attack angles) with every step's leg force within [0, max_force] N (None: 1.1 x the
    larger periodic gait's largest force): `pmb transition --json`. Every step is verified.
    Raises ValueError (bad argument) or InfeasibleError (kind `no-transition` when no number
    of steps up to `max_steps` works).
    """
    fields = _native.transition(
        from_speed,
        to_speed,
        vy=vy,
        max_force=max_force,
        max_steps=max_steps,
        model=_model(model),
        tol=_tol(rtol, method),
    )
    return TransitionResult(fields)


def families() -> List[Dict[str, Any]]:
    """The families `pmb` knows (`pmb families --json`): the built-ins and those declared in
    this process with `pmb.Family`, each `{"family", "label", "params"}` with the parameters'
    defaults."""
    return _native.families()


def steps(
    family: Optional[FamilyArg] = None,
    *,
    steps: int = 10,
    policy: Optional[str] = None,
    compare: bool = False,
    three_d: bool = False,
    vz: Optional[float] = None,
    terrain: Sequence[Tuple[int, float]] = (),
    stairs: Optional[str] = None,
    push: Sequence[Sequence[float]] = (),
    target_speed: Optional[float] = None,
    theta0_deg: Optional[float] = None,
    vx: float = _VX,
    vy: float = _VY,
    speed: Optional[float] = None,
    beta0_deg: Optional[float] = None,
    params: Optional[Mapping[str, float]] = None,
    model: Optional[Mapping[str, float]] = None,
    rtol: float = 1e-10,
    method: Optional[str] = None,
) -> StepsResult:
    """Many steps from the periodic gait: `pmb steps --json` (README "Many steps and
    stability"). `policy`: symmetric (default), deadbeat, deadbeat-seen, slip; with
    three_d=True and a lateral speed `vz` (m/s): world (default), heading, lateral-deadbeat
    (`pmb steps --3d`). `terrain`: (K, DH) pairs (the ground under step K DH m higher);
    `stairs`: "RISE:RUN[:COUNT]"; `push`: (K, DVX) or, in 3D, (K, DVX, DVZ) at step K's
    touch-down, m/s. The touch-down keywords are `pmb.gait`'s. A step that cannot be planned
    ends the run (`completed` False, `failure` says why). Raises ValueError (bad argument) or
    InfeasibleError (the start gait itself cannot be planned)."""
    pushes = []
    for p in push:
        p = tuple(p)
        if len(p) not in (2, 3):
            raise ValueError(f"push: give (K, DVX) or (K, DVX, DVZ), got {p!r}")
        pushes.append((int(p[0]), float(p[1]), float(p[2]) if len(p) == 3 else None))
    fields = _native.steps(
        None if family is None else _family(family),
        steps=int(steps),
        policy=policy,
        compare=bool(compare),
        three_d=bool(three_d),
        vz=_real("vz", vz, optional=True),
        terrain=[(int(k), float(dh)) for k, dh in terrain],
        stairs=stairs,
        push=pushes,
        target_speed=_real("target_speed", target_speed, optional=True),
        touchdown=_touchdown(theta0_deg, vx, vy, speed, beta0_deg),
        params=_params(params),
        model=_model(model),
        tol=_tol(rtol, method),
    )
    return StepsResult(fields)


def stability(
    family: Optional[FamilyArg] = None,
    *,
    policy: Optional[str] = None,
    three_d: bool = False,
    vz: Optional[float] = None,
    theta0_deg: Optional[float] = None,
    vx: float = _VX,
    vy: float = _VY,
    speed: Optional[float] = None,
    beta0_deg: Optional[float] = None,
    params: Optional[Mapping[str, float]] = None,
    model: Optional[Mapping[str, float]] = None,
    rtol: float = 1e-10,
    method: Optional[str] = None,
) -> StabilityResult:
    """Floquet multipliers at the periodic gait: `pmb stability --json`.

    In the plane, of the apex return map of `policy` (symmetric, deadbeat, slip; the family's
    default when None). With three_d=True, the heading multiplier of straight running on
    alternating feet with lateral speed `vz` (m/s, not 0) under the foot placement `policy`
    (world, the default; heading; lateral-deadbeat), the family defaulting to tuned-quartic
    (`pmb stability --3d`). The touch-down keywords are `pmb.gait`'s.
    Raises ValueError (bad argument) or InfeasibleError.
    """
    fields = _native.stability(
        None if family is None else _family(family),
        policy=policy,
        three_d=bool(three_d),
        vz=_real("vz", vz, optional=True),
        touchdown=_touchdown(theta0_deg, vx, vy, speed, beta0_deg),
        params=_params(params),
        model=_model(model),
        tol=_tol(rtol, method),
    )
    return StabilityResult(fields)


def robustness(
    family: Optional[FamilyArg] = None,
    *,
    policy: Optional[str] = None,
    steps: int = 10,
    max_force: Optional[float] = None,
    stair_run: Optional[float] = None,
    speeds: Optional[Grid] = None,
    theta0_deg: Optional[float] = None,
    vx: float = _VX,
    vy: float = _VY,
    speed: Optional[float] = None,
    beta0_deg: Optional[float] = None,
    model: Optional[Mapping[str, float]] = None,
    rtol: float = 1e-10,
    method: Optional[str] = None,
) -> RobustnessResult:
    """The largest unseen step up and down at step 2, and the largest rise of stairs up, that
    `steps` stances survive from the periodic gait (`pmb robustness --json`).

    policy: symmetric, deadbeat, deadbeat-seen or slip (None: all four); family: the path
    family the symmetric policy re-plans (default tuned-quartic). max_force: a leg-force limit
    every stance must keep (N); stair_run: the stairs' tread depth (m, default 0.3). speeds:
    a grid of touch-down vx, (start, stop, step) or "A:B:STEP" (m/s), for a table over speeds
    (at `vy`). The touch-down keywords are `pmb.gait`'s. Heights are found by bisection to
    1 mm over 0 to 0.5 m. Raises ValueError (bad argument) or InfeasibleError.
    """
    if isinstance(steps, bool) or not isinstance(steps, numbers.Integral):
        raise TypeError(f"steps: expected a whole number, got {type(steps).__name__} {steps!r}")
    if steps < 0:
        raise ValueError(f"steps must be a whole number in 2..1000, got {steps}")
    fields = _native.robustness(
        None if family is None else _family(family),
        policy=policy,
        steps=int(steps),
        max_force=_real("max_force", max_force, optional=True),
        stair_run=_real("stair_run", stair_run, optional=True),
        speeds=None if speeds is None else _grid("speeds", speeds),
        touchdown=_touchdown(theta0_deg, vx, vy, speed, beta0_deg),
        model=_model(model),
        tol=_tol(rtol, method),
    )
    return RobustnessResult(fields)


def sweep(
    family: FamilyArg,
    *,
    theta0_deg: Union[Grid, float, None] = None,
    beta0_deg: Union[Grid, float, None] = None,
    speed: Optional[float] = None,
    over: Optional[Mapping[str, Union[str, Sequence[float]]]] = None,
    vx: Optional[float] = None,
    vy: Optional[float] = None,
    params: Optional[Mapping[str, float]] = None,
    model: Optional[Mapping[str, float]] = None,
    rtol: float = 1e-10,
    method: Optional[str] = None,
    verify: bool = False,
    max_step_frequency: Optional[float] = None,
    leg: Optional[Mapping[str, float]] = None,
    progress: Union[bool, Callable[[int, int], Any], None] = None,
) -> SweepResult:
    """Sweeps a path family over attack angles x velocity angles at one touch-down speed, in
    parallel (`pmb sweep`; docs/model.md "Other studies the paper makes"). The defaults are
    the paper's grid: both angles 1..34 deg in 1 deg steps at 3 m/s.

    theta0_deg, beta0_deg: the grid (start, stop, step) in deg or its text "A:B:STEP" (both
        ends included), or the values themselves as a list or a NumPy array (then the sweep is
        the general one over both angles, `over`, at `speed` or 3 m/s).
    verify: replay every cell through the forward dynamics (doubles the cost).
    max_step_frequency: leave cells above this step frequency, Hz, out of the optima.
    leg: a two-segment leg as for `gait` ({} for the default one): each cell's largest knee
        torque (`max_knee_torque_nm`; a cell the leg cannot carry is infeasible).
    over: the general sweep (`pmb sweep --over`): variable name -> its values, in order (the
        first outermost): a grid (start, stop, step) or its text "A:B:STEP" (both ends
        included), the values themselves as a list or a NumPy array (increasing), the text
        "v1,v2,...", or one number; e.g. {"speed": (2, 4, 1), "param:a": [-20, -12]}; names: theta0-deg,
        beta0-deg, speed, vx, vy, mass, leg-length, stiffness, gravity, param:NAME. Variables
        not swept take `gait`'s defaults, or `theta0_deg`, `beta0_deg`, `speed`, `vx`, `vy`
        (one value each), `params` and `model`.
    progress: a callable `progress(done, total)` (cells), called at most 10 times a second
        and last with (total, total); or True for a bar (tqdm's when installed, else a line on
        standard error). An exception it raises is raised when the sweep has ended.
    Other arguments as for `gait`. An infeasible cell is a result, not an error.
    """
    if over is not None and not isinstance(over, Mapping):
        raise TypeError(f"over: expected a dict NAME -> grid or values, got {type(over).__name__}")
    over = dict(over or {})
    if over:
        for name, value in (("theta0_deg", theta0_deg), ("beta0_deg", beta0_deg)):
            if value is not None and (_is_values(value) or isinstance(value, (str, tuple))):
                raise ValueError(
                    f"{name}: with over, one value (sweep it with over={{{name.replace('_', '-')!r}: ...}})"
                )
        # One value each (`repr` reads back to the same float).
        theta0_deg = None if theta0_deg is None else repr(float(_real("theta0_deg", theta0_deg)))
        beta0_deg = None if beta0_deg is None else repr(float(_real("beta0_deg", beta0_deg)))
    else:
        # The paper's grid: both angles 1..34 deg in 1 deg steps (at the CLI's 3 m/s).
        theta0_deg = (1.0, 34.0, 1.0) if theta0_deg is None else theta0_deg
        beta0_deg = (1.0, 34.0, 1.0) if beta0_deg is None else beta0_deg
        if _is_values(theta0_deg) or _is_values(beta0_deg):
            # Values given as such: the general sweep over both angles, at the two-angle
            # sweep's speed (the same cells; its summary names the axes as `over`).
            over = {"theta0-deg": theta0_deg, "beta0-deg": beta0_deg}
            theta0_deg = beta0_deg = None
            speed = 3.0 if speed is None else speed
        else:
            theta0_deg = _grid("theta0_deg", theta0_deg)
            beta0_deg = _grid("beta0_deg", beta0_deg)
    axes = [(name, _grid_or_values(f"over[{name!r}]", v)) for name, v in over.items()]
    raw = _with_progress(
        lambda bar: _native.sweep(
            _family(family),
            theta0_deg=theta0_deg,
            beta0_deg=beta0_deg,
            speed=_real("speed", speed, optional=True),
            over=axes,
            vx=_real("vx", vx, optional=True),
            vy=_real("vy", vy, optional=True),
            params=_params(params),
            model=_model(model),
            tol=_tol(rtol, method),
            verify=verify,
            max_step_frequency=_real("max_step_frequency", max_step_frequency, optional=True),
            leg=None if leg is None else _leg_given(leg),
            progress=bar,
        ),
        _progress(progress, "pmb.sweep"),
    )
    return SweepResult(raw)


def optimize(
    family: FamilyArg,
    params: Mapping[str, Union[float, Tuple[float, float]]],
    *,
    minimize: str = "max-force",
    theta0_deg: Optional[float] = None,
    vx: float = _VX,
    vy: float = _VY,
    speed: Optional[float] = None,
    beta0_deg: Optional[float] = None,
    grid: Optional[int] = None,
    max_step_frequency: Optional[float] = None,
    vary: Optional[Mapping[str, Tuple[float, float]]] = None,
    subject_to: Optional[Sequence[str]] = None,
    leg: Optional[Mapping[str, float]] = None,
    model: Optional[Mapping[str, float]] = None,
    rtol: float = 1e-10,
    method: Optional[str] = None,
) -> Union[OptimizeResult, "DesignResult"]:
    """The design parameters that minimise the max leg force or the COT at one touch-down
    (`pmb optimize --json`).

    params: name -> (lo, hi) to optimise over that bracket, or name -> value to hold it,
        e.g. {"a": (-20.0, 5.0)} for free-sextic.
    minimize: "max-force" or "cot".
    grid: points per parameter scanned before the local refinement (default 41 for one
        parameter, 9 per axis for several).
    max_step_frequency: a gait above this step frequency, Hz, counts as infeasible.
    vary: touch-down variables to decide too, name -> (lo, hi): "theta0-deg" (deg),
        "beta0-deg" (deg, at the fixed speed) or "vy" (m/s, at the fixed vx).
    subject_to: limits as `pmb optimize --subject-to` writes them, e.g.
        ["knee-torque<=300", "step-frequency<=3.2", "friction<=0.35"].
    leg: the two-segment leg as for `gait` (knee metrics use the default leg otherwise).
    With vary, subject_to or leg, or a minimize other than "max-force" and "cot" (any of
    cot, max-force, knee-torque, motor-torque, knee-speed, work, peak-power, step-frequency,
    friction), this is the constrained design and returns a `DesignResult`; a problem no
    design meets raises InfeasibleError (kind limits-infeasible) naming the least-violated
    point. Other arguments as for `gait`.
    """
    if not isinstance(params, Mapping):
        raise TypeError(f"params: expected a dict NAME -> (lo, hi) or value, got {type(params).__name__}")
    if vary is not None and not isinstance(vary, Mapping):
        raise TypeError(f"vary: expected a dict NAME -> (lo, hi), got {type(vary).__name__}")
    if isinstance(subject_to, str):
        raise TypeError("subject_to: expected a list of limits such as ['knee-torque<=300']")
    fields = _native.optimize(
        _family(family),
        params=list(params.items()),
        minimize=minimize,
        touchdown=_touchdown(theta0_deg, vx, vy, speed, beta0_deg),
        grid=grid,
        max_step_frequency=max_step_frequency,
        vary=[(k, (float(lo), float(hi))) for k, (lo, hi) in (vary or {}).items()],
        subject_to=list(subject_to or []),
        leg=_leg(leg),
        model=_model(model),
        tol=_tol(rtol, method),
    )
    if "optimum" in fields:
        return DesignResult(fields)
    return OptimizeResult(fields)


def scan(
    family: FamilyArg,
    param: str,
    range: Grid,
    *,
    theta0_deg: Optional[float] = None,
    vx: float = _VX,
    vy: float = _VY,
    speed: Optional[float] = None,
    beta0_deg: Optional[float] = None,
    model: Optional[Mapping[str, float]] = None,
    rtol: float = 1e-10,
    method: Optional[str] = None,
    verify: bool = False,
) -> ScanResult:
    """Scans one design parameter over `range` ((lo, hi, step) or "LO:HI:STEP", both ends
    included) and locates where the leg-force profile turns from single- to double-hump
    (`pmb scan --json`). Other arguments as for `gait`; `verify` replays every gait.
    """
    fields = _native.scan(
        _family(family),
        param=param,
        range=_grid("range", range),
        touchdown=_touchdown(theta0_deg, vx, vy, speed, beta0_deg),
        model=_model(model),
        tol=_tol(rtol, method),
        verify=verify,
    )
    return ScanResult(fields)


def viability(
    family: Optional[FamilyArg] = None,
    *,
    height: Grid,
    speed: Grid,
    actions: Mapping[str, Grid],
    policy: Optional[str] = None,
    params: Optional[Mapping[str, float]] = None,
    max_force: Optional[float] = None,
    model: Optional[Mapping[str, float]] = None,
    rtol: float = 1e-10,
    method: Optional[str] = None,
    progress: Union[bool, Callable[[int, int], Any], None] = None,
) -> ViabilityResult:
    """The Q-map of a policy over apex states x actions, its viable set and the viability
    measure (`pmb viability`; docs/model.md "Viability: the Q-map and its viable set"), in
    parallel, without verification.

    family: "slip" (the passive SLIP), a path family (the symmetric re-plan) or
        "takeoff-quintic" (the deadbeat policy); policy: "slip", "symmetric" or "deadbeat"
        (default: implied by the family, and the family by "slip" or "deadbeat").
    height, speed: the apex heights (m) and speeds (m/s), (start, stop, step) or "A:B:STEP".
    actions: NAME -> grid; "theta0-deg" (deg) is required; for deadbeat "target-height" (m)
        and "target-speed" (m/s); for symmetric a family parameter by its name.
    params: parameters held fixed; max_force: the largest leg force a successful step may
        need, N. progress: as for `sweep` (cells of the Q-map). Other arguments as for `gait`.
    The grids are grids only (the map finds a landing's nearest state by the step): a list of
    values is refused.
    """
    if not isinstance(actions, Mapping):
        raise TypeError(f"actions: expected a dict NAME -> grid, got {type(actions).__name__}")
    raw = _with_progress(
        lambda bar: _native.viability(
            None if family is None else _family(family),
            policy=policy,
            height=_grid("height", height),
            speed=_grid("speed", speed),
            actions=[(name, _grid(f"actions[{name!r}]", g)) for name, g in actions.items()],
            params=_params(params),
            max_force=_real("max_force", max_force, optional=True),
            model=_model(model),
            tol=_tol(rtol, method),
            progress=bar,
        ),
        _progress(progress, "pmb.viability"),
    )
    return ViabilityResult(raw)
