"""Type stubs of the native module `pmb._pmb` (pmb-python/src/lib.rs). Use `pmb` itself: its
functions wrap these and are documented there."""

from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, TypedDict, Union

__version__: str

_Grid = Union[str, Sequence[float]]

class InfeasibleError(RuntimeError):
    """No gait (or no optimum) for valid arguments: the CLI's exit 1."""

    kind: str
    """The CLI's error kind, e.g. "stops-before-mid-stance", "leg-force-negative"."""
    t_s: Optional[float]
    """Stance time of the failure, s; None where there is none."""

class _TouchDown(TypedDict):
    """None: the CLI's default."""

    theta0_deg: Optional[float]
    vx: Optional[float]
    vy: Optional[float]
    speed: Optional[float]
    beta0_deg: Optional[float]

class _Model(TypedDict):
    """The keys of the JSON's `model` object; None: the default."""

    mass_kg: Optional[float]
    leg_length_m: Optional[float]
    stiffness_n_per_m: Optional[float]
    gravity_mps2: Optional[float]

class _Leg(TypedDict):
    thigh_m: Optional[float]
    shank_m: Optional[float]
    gear: Optional[float]

class _Tol(TypedDict):
    rtol: Optional[float]
    method: Optional[str]

def gait(
    family: str,
    *,
    touchdown: _TouchDown = ...,
    params: Sequence[Tuple[str, float]] = ...,
    model: _Model = ...,
    leg: _Leg = ...,
    tol: _Tol = ...,
    series: bool = False,
    series_dt: Optional[float] = None,
    takeoff_vx: Optional[float] = None,
    takeoff_vy: Optional[float] = None,
    next_theta0_deg: Optional[float] = None,
    vz: Optional[float] = None,
    foot_azimuth_deg: Optional[float] = None,
    periodic_3d: bool = False,
) -> Tuple[Dict[str, Any], Optional[bytes]]: ...
def families() -> List[Dict[str, Any]]: ...
def steps(
    family: Optional[str] = None,
    *,
    steps: int,
    policy: Optional[str] = None,
    compare: bool = False,
    three_d: bool = False,
    vz: Optional[float] = None,
    terrain: Sequence[Tuple[int, float]] = ...,
    stairs: Optional[str] = None,
    push: Sequence[Tuple[int, float, Optional[float]]] = ...,
    target_speed: Optional[float] = None,
    touchdown: _TouchDown = ...,
    params: Sequence[Tuple[str, float]] = ...,
    model: _Model = ...,
    tol: _Tol = ...,
) -> Dict[str, Any]: ...
def stability(
    family: Optional[str] = None,
    *,
    policy: Optional[str] = None,
    three_d: bool = False,
    vz: Optional[float] = None,
    touchdown: _TouchDown = ...,
    params: Sequence[Tuple[str, float]] = ...,
    model: _Model = ...,
    tol: _Tol = ...,
) -> Dict[str, Any]: ...
def robustness(
    family: Optional[str] = None,
    *,
    policy: Optional[str] = None,
    steps: Optional[int] = None,
    max_force: Optional[float] = None,
    stair_run: Optional[float] = None,
    speeds: Optional[str] = None,
    touchdown: _TouchDown = ...,
    model: _Model = ...,
    tol: _Tol = ...,
) -> Dict[str, Any]: ...
def declare(text: str) -> Tuple[str, Optional[str]]: ...
def table1(*, tol: _Tol = ...) -> List[Dict[str, Any]]: ...
def report(out: str, *, method: Optional[str] = None) -> Dict[str, Any]: ...
def transition(
    from_speed: float,
    to_speed: float,
    *,
    vy: Optional[float] = None,
    max_force: Optional[float] = None,
    max_steps: Optional[int] = None,
    model: _Model = ...,
    tol: _Tol = ...,
) -> Dict[str, Any]: ...
def sweep(
    family: str,
    *,
    theta0_deg: Optional[_Grid] = None,
    beta0_deg: Optional[_Grid] = None,
    speed: Optional[float] = None,
    params: Sequence[Tuple[str, float]] = ...,
    model: _Model = ...,
    tol: _Tol = ...,
    verify: bool = False,
    max_step_frequency: Optional[float] = None,
    leg: Optional[_Leg] = None,
    over: Sequence[Tuple[str, str]] = ...,
    vx: Optional[float] = None,
    vy: Optional[float] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Dict[str, Any]: ...
def viability(
    family: Optional[str] = None,
    *,
    policy: Optional[str] = None,
    height: _Grid,
    speed: _Grid,
    actions: Sequence[Tuple[str, _Grid]],
    params: Sequence[Tuple[str, float]] = ...,
    max_force: Optional[float] = None,
    model: _Model = ...,
    tol: _Tol = ...,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Dict[str, Any]: ...
def optimize(
    family: str,
    *,
    params: Sequence[Tuple[str, Union[float, Tuple[float, float]]]],
    minimize: str,
    touchdown: _TouchDown = ...,
    grid: Optional[int] = None,
    max_step_frequency: Optional[float] = None,
    vary: Sequence[Tuple[str, Tuple[float, float]]] = ...,
    subject_to: Sequence[str] = ...,
    leg: _Leg = ...,
    model: _Model = ...,
    tol: _Tol = ...,
) -> Dict[str, Any]: ...
def scan(
    family: str,
    *,
    param: str,
    range: _Grid,
    touchdown: _TouchDown = ...,
    model: _Model = ...,
    tol: _Tol = ...,
    verify: bool = False,
) -> Dict[str, Any]: ...
def _rust_gait_us(number: int, *, theta0_deg: Optional[float] = None, library: bool = False) -> float: ...
def _panic_for_tests() -> None: ...
