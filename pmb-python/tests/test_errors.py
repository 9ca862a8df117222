"""Errors as Python exceptions: the CLI's messages, InfeasibleError with kind and t_s, and no
panic (PanicException) on any input."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import pmb
from pmb import _pmb


@pytest.mark.parametrize(
    "call, flags",
    [
        (lambda: pmb.gait("bogus"), ["gait", "--family", "bogus"]),
        (lambda: pmb.gait("tuned-quartic", rtol=1.0), ["gait", "--family", "tuned-quartic", "--rtol", "1"]),
        (lambda: pmb.gait("tuned-quartic", rtol=0.0), ["gait", "--family", "tuned-quartic", "--rtol", "0"]),
        (lambda: pmb.gait("tuned-quartic", theta0_deg=95.0), ["gait", "--family", "tuned-quartic", "--theta0-deg", "95"]),
        (lambda: pmb.gait("tuned-quartic", vx=-1.0), ["gait", "--family", "tuned-quartic", "--vx", "-1"]),
        (lambda: pmb.gait("tuned-quartic", vx=float("nan")), ["gait", "--family", "tuned-quartic", "--vx=NaN"]),
        (lambda: pmb.gait("tuned-quartic", vy=float("inf")), ["gait", "--family", "tuned-quartic", "--vy=inf"]),
        (lambda: pmb.gait("tuned-quartic", method="euler"), ["gait", "--family", "tuned-quartic", "--method", "euler"]),
        (lambda: pmb.gait("slip", method="spectral"), ["gait", "--family", "slip", "--method", "spectral"]),
        (lambda: pmb.gait("tuned-quartic", params={"a": 1.0}), ["gait", "--family", "tuned-quartic", "--param", "a=1.0"]),
        (lambda: pmb.gait("free-sextic", params={"k": 1.0}), ["gait", "--family", "free-sextic", "--param", "k=1.0"]),
        (lambda: pmb.gait("tuned-quartic", model={"mass_kg": -1.0}), ["gait", "--family", "tuned-quartic", "--mass", "-1"]),
        (lambda: pmb.table1(rtol=0.5), ["table1", "--rtol", "0.5"]),
        (lambda: pmb.sweep("slip"), ["sweep", "--family", "slip", "--theta0-deg", "1:34:1", "--beta0-deg", "1:34:1", "--out", "."]),
        (lambda: pmb.sweep("quartic", theta0_deg=(0, 10, 1)), ["sweep", "--family", "quartic", "--theta0-deg", "0:10:1", "--beta0-deg", "1:34:1", "--out", "."]),
        (lambda: pmb.sweep("quartic", theta0_deg="5:1:1"), ["sweep", "--family", "quartic", "--theta0-deg", "5:1:1", "--beta0-deg", "1:34:1", "--out", "."]),
        (lambda: pmb.optimize("free-sextic", {"a": (5, -5)}), ["optimize", "--family", "free-sextic", "--param", "a=5:-5", "--minimize", "max-force"]),
        (lambda: pmb.optimize("free-sextic", {"a": (-5, 5)}, minimize="speed"), ["optimize", "--family", "free-sextic", "--param", "a=-5:5", "--minimize", "speed"]),
        (lambda: pmb.optimize("free-sextic", {"a": (-5, 5)}, grid=1), ["optimize", "--family", "free-sextic", "--param", "a=-5:5", "--minimize", "max-force", "--grid", "1"]),
        (lambda: pmb.optimize("quartic", {"a": (-5, 5)}), ["optimize", "--family", "quartic", "--param", "a=-5:5", "--minimize", "max-force"]),
        (lambda: pmb.scan("free-sextic", "b", (0, 1, 0.5)), ["scan", "--family", "free-sextic", "--param", "b", "--range", "0:1:0.5"]),
        (lambda: pmb.scan("free-sextic", "a", "1:2"), ["scan", "--family", "free-sextic", "--param", "a", "--range", "1:2"]),
    ],
)
def test_bad_arguments_raise_value_error_with_the_cli_message(cli, call, flags):
    """The CLI's message, in Python's terms: each flag (with clap's `<VALUE>`) is the keyword
    that sets it."""
    expected = cli.error(*flags)
    assert expected["kind"] == "usage"
    with pytest.raises(ValueError) as info:
        call()
    keywords = dict(KEYWORDS, **({"--param": "param"} if flags[0] == "scan" else {}))
    message = re.sub(r"--[a-z0-9-]+(?: <[A-Z0-9_]+>)?",
                     lambda m: keywords[m.group(0).split(" ")[0]], expected["message"])
    assert str(info.value) == message
    assert "--" not in str(info.value)
    assert not isinstance(info.value, pmb.InfeasibleError)


# The flags those messages name, as the keywords a Python caller gave.
KEYWORDS = {
    "--family": "family", "--rtol": "rtol", "--theta0-deg": "theta0_deg", "--beta0-deg": "beta0_deg",
    "--vx": "vx", "--vy": "vy", "--method": "method", "--param": "params",
    "--mass": 'model["mass_kg"]', "--minimize": "minimize", "--grid": "grid", "--range": "range",
    "--speed": "speed", "--policy": "policy",
}


@pytest.mark.parametrize(
    "kwargs, flags, kind",
    [
        ({"family": "tuned-quartic", "theta0_deg": 34.0, "beta0_deg": 34.0, "speed": 3.0},
         ["--family", "tuned-quartic", "--theta0-deg", "34", "--beta0-deg", "34", "--speed", "3"],
         "stops-before-mid-stance"),
        ({"family": "free-sextic", "params": {"a": -100.0}, "theta0_deg": 20.0},
         ["--family", "free-sextic", "--param", "a=-100", "--theta0-deg", "20"],
         "leg-force-negative"),
        ({"family": "quartic", "theta0_deg": 89.9},
         ["--family", "quartic", "--theta0-deg", "89.9"], "singular-path"),
        ({"family": "circle", "vy": 0.0}, ["--family", "circle", "--vy", "0"], "fit-failed"),
    ],
)
def test_infeasible_gaits_raise_infeasible_error_with_kind_and_time(cli, kwargs, flags, kind):
    expected = cli.error("gait", *flags)
    assert expected["kind"] == kind
    with pytest.raises(pmb.InfeasibleError) as info:
        pmb.gait(**kwargs)
    e = info.value
    assert isinstance(e, RuntimeError) and not isinstance(e, ValueError)
    assert e.kind == kind
    assert str(e) == expected["message"]
    if expected["t_s"] is None:
        assert e.t_s is None
    else:
        assert e.t_s == pytest.approx(expected["t_s"], rel=1e-12)
        assert e.t_s >= 0.0


def test_a_stance_whose_landing_fails_is_a_result_with_the_reason(cli):
    # The SLIP at 5 deg takes off downward: the stance is what was asked, the landing what
    # follows it (as `pmb gait`: exit 0, `landing` says why, the step's fields are None).
    g = pmb.gait("slip", theta0_deg=5.0)
    expected = cli.ok("gait", "--family", "slip", "--theta0-deg", "5")
    assert g.landing == expected["landing"]
    assert g.landing["kind"] == "no-touch-down"
    assert g.cot is None and g.step_length_m is None and g.flight_time_s is None
    assert g.max_force_n == pytest.approx(expected["max_force_n"], rel=1e-12)


def test_the_exception_is_the_package_s():
    assert pmb.InfeasibleError is _pmb.InfeasibleError
    assert pmb.InfeasibleError.__module__ == "pmb"
    assert issubclass(pmb.InfeasibleError, RuntimeError)


NUMBERS = [float("nan"), float("inf"), -float("inf"), 1e308, -1e308, 0.0, -0.0, 5e-324, 1e-300]
NUMERIC = ["theta0_deg", "vx", "vy", "speed", "beta0_deg", "rtol"]


def _no_panic(call):
    """Runs `call`; only a result, ValueError or InfeasibleError are allowed."""
    try:
        call()
    except (ValueError, pmb.InfeasibleError):
        pass
    except BaseException as e:  # PanicException is a BaseException
        pytest.fail(f"{type(e).__module__}.{type(e).__name__}: {e}")


@pytest.mark.parametrize("name", NUMERIC)
@pytest.mark.parametrize("value", NUMBERS)
def test_extreme_numbers_never_panic(name, value):
    _no_panic(lambda: pmb.gait("tuned-quartic", **{name: value}))
    _no_panic(lambda: pmb.gait("slip", **{name: value}))


@pytest.mark.parametrize("value", NUMBERS)
def test_extreme_numbers_elsewhere_never_panic(value):
    for key in ("mass_kg", "leg_length_m", "stiffness_n_per_m", "gravity_mps2"):
        _no_panic(lambda: pmb.gait("tuned-quartic", model={key: value}))
    _no_panic(lambda: pmb.gait("free-sextic", params={"a": value}))
    _no_panic(lambda: pmb.sweep("quartic", theta0_deg=(10, 20, 5), beta0_deg=(5, 10, 5), speed=value))
    _no_panic(lambda: pmb.sweep("quartic", theta0_deg=(10, value, 5), beta0_deg=(5, 10, 5)))
    _no_panic(lambda: pmb.sweep("quartic", theta0_deg=(10, 20, value), beta0_deg=(5, 10, 5)))
    _no_panic(lambda: pmb.sweep("quartic", theta0_deg=(10, 20, 5), beta0_deg=(5, 10, 5), max_step_frequency=value))
    _no_panic(lambda: pmb.optimize("free-sextic", {"a": (value, 1.0)}, grid=3))
    _no_panic(lambda: pmb.optimize("free-sextic", {"a": (-1.0, 1.0)}, grid=3, max_step_frequency=value))
    _no_panic(lambda: pmb.scan("free-sextic", "a", (value, 1.0, 1.0)))
    _no_panic(lambda: pmb.table1(rtol=value))


def test_huge_grids_are_refused_not_run():
    with pytest.raises(ValueError):
        pmb.sweep("quartic", theta0_deg=(1e-300, 89, 1e-300), beta0_deg=(1, 2, 1))
    with pytest.raises((ValueError, OverflowError)):
        pmb.optimize("free-sextic", {"a": (-1.0, 1.0)}, grid=10**30)
    with pytest.raises(ValueError):
        pmb.optimize("free-sextic", {"a": (-1.0, 1.0)}, grid=-(2**62))


@pytest.mark.parametrize(
    "call",
    [
        lambda: pmb.gait(3),
        lambda: pmb.gait(None),
        lambda: pmb.gait("tuned-quartic", vx="3"),
        lambda: pmb.gait("tuned-quartic", theta0_deg=[18.0]),
        lambda: pmb.gait("tuned-quartic", rtol="1e-10"),
        lambda: pmb.gait("tuned-quartic", method=1),
        lambda: pmb.gait("tuned-quartic", params=[("a", 1.0)]),
        lambda: pmb.gait("free-sextic", params={"a": "x"}),
        lambda: pmb.gait("free-sextic", params={1: 1.0}),
        lambda: pmb.gait("tuned-quartic", model="paper"),
        lambda: pmb.gait("tuned-quartic", model={"mass_kg": "heavy"}),
        lambda: pmb.table1(rtol="1e-10"),
        lambda: pmb.sweep("quartic", theta0_deg=5),
        lambda: pmb.sweep("quartic", theta0_deg=("a", "b", "c")),
        lambda: pmb.sweep("quartic", verify="yes"),
        lambda: pmb.optimize("free-sextic", [("a", (-1, 1))]),
        lambda: pmb.optimize("free-sextic", {"a": "wide"}),
        lambda: pmb.optimize("free-sextic", {"a": (-1, 1)}, grid=4.5),
        lambda: pmb.scan("free-sextic", 1, (0, 1, 1)),
        lambda: pmb.scan("free-sextic", "a", None),
        # A bool is no speed (True ran as 1.0 m/s), and None is no vx (it ran at the default).
        lambda: pmb.gait("tuned-quartic", vx=True),
        lambda: pmb.gait("tuned-quartic", vy=None),
        lambda: pmb.gait("tuned-quartic", theta0_deg=False),
        lambda: pmb.optimize("free-sextic", {"a": (-1, 1)}, vx=None),
    ],
)
def test_wrong_types_raise_type_error(call):
    with pytest.raises(TypeError):
        call()


def test_a_grid_of_the_wrong_length_is_a_value_error():
    with pytest.raises(ValueError, match=r"theta0_deg: a tuple is a grid \(start, stop, step\), got 2 item"):
        pmb.sweep("quartic", theta0_deg=(1, 2))


def test_unknown_model_keys_are_a_value_error():
    with pytest.raises(ValueError, match="model: unknown key 'mass'"):
        pmb.gait("tuned-quartic", model={"mass": 70.0})


def test_a_panic_becomes_runtime_error_not_panic_exception():
    with pytest.raises(RuntimeError, match="internal error: a deliberate test panic") as info:
        _pmb._panic_for_tests()
    assert not isinstance(info.value, pmb.InfeasibleError)
    # The package still works after it.
    assert math.isfinite(pmb.gait("tuned-quartic").cot)


def test_a_wrong_type_is_named_by_its_keyword():
    with pytest.raises(TypeError, match=r"^vx: expected a number, got bool True$"):
        pmb.gait("tuned-quartic", vx=True)
    # numpy numbers are numbers.
    g = pmb.gait("tuned-quartic", vx=np.float64(3.0), theta0_deg=np.int64(17))
    assert g.vx0_mps == 3.0
