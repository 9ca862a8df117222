"""Type stubs of the native module `pmb._pmb` (pmb-python/src/lib.rs). Use `pmb` itself: its
functions wrap these and are documented there."""

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

__version__: str

_Grid = Union[str, Sequence[float]]

class InfeasibleError(RuntimeError):
    """No gait (or no optimum) for valid arguments: the CLI's exit 1."""

    kind: str
    """The CLI's error kind, e.g. "stops-before-mid-stance", "leg-force-negative"."""
    t_s: Optional[float]
    """Stance time of the failure, s; None where there is none."""

def gait(
    family: str,
    *,
    theta0_deg: Optional[float] = None,
    vx: Optional[float] = None,
    vy: Optional[float] = None,
    speed: Optional[float] = None,
    beta0_deg: Optional[float] = None,
    params: Sequence[Tuple[str, float]] = ...,
    mass: Optional[float] = None,
    leg_length: Optional[float] = None,
    stiffness: Optional[float] = None,
    gravity: Optional[float] = None,
    rtol: Optional[float] = None,
    method: Optional[str] = None,
    series: bool = False,
) -> Tuple[Dict[str, Any], Optional[bytes]]: ...
def table1(*, rtol: Optional[float] = None, method: Optional[str] = None) -> List[Dict[str, Any]]: ...
def sweep(
    family: str,
    *,
    theta0_deg: _Grid,
    beta0_deg: _Grid,
    speed: Optional[float] = None,
    params: Sequence[Tuple[str, float]] = ...,
    mass: Optional[float] = None,
    leg_length: Optional[float] = None,
    stiffness: Optional[float] = None,
    gravity: Optional[float] = None,
    rtol: Optional[float] = None,
    method: Optional[str] = None,
    verify: bool = False,
    max_step_frequency: Optional[float] = None,
) -> Dict[str, Any]: ...
def optimize(
    family: str,
    *,
    params: Sequence[Tuple[str, Union[float, Tuple[float, float]]]],
    minimize: str,
    theta0_deg: Optional[float] = None,
    vx: Optional[float] = None,
    vy: Optional[float] = None,
    speed: Optional[float] = None,
    beta0_deg: Optional[float] = None,
    grid: Optional[int] = None,
    max_step_frequency: Optional[float] = None,
    mass: Optional[float] = None,
    leg_length: Optional[float] = None,
    stiffness: Optional[float] = None,
    gravity: Optional[float] = None,
    rtol: Optional[float] = None,
    method: Optional[str] = None,
) -> Dict[str, Any]: ...
def scan(
    family: str,
    *,
    param: str,
    range: _Grid,
    theta0_deg: Optional[float] = None,
    vx: Optional[float] = None,
    vy: Optional[float] = None,
    speed: Optional[float] = None,
    beta0_deg: Optional[float] = None,
    mass: Optional[float] = None,
    leg_length: Optional[float] = None,
    stiffness: Optional[float] = None,
    gravity: Optional[float] = None,
    rtol: Optional[float] = None,
    method: Optional[str] = None,
    verify: bool = False,
) -> Dict[str, Any]: ...
def _rust_gait_us(number: int, *, theta0_deg: Optional[float] = None, library: bool = False) -> float: ...
def _panic_for_tests() -> None: ...
