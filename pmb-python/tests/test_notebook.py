"""What a notebook reaches for: every column of sweep.csv as arrays, `to_dict` / `to_pandas`,
grids and value lists in one form everywhere, errors in Python's terms, progress callbacks,
and the notebook-style example (`pmb-python/examples/notebook.py`)."""

from __future__ import annotations

import csv
import importlib.util
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pmb

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "notebook.py"

# 5 x 4 cells with infeasible ones, as test_studies.py's sweep; verified, with a step
# frequency limit and a leg, so that no column of sweep.csv is left empty everywhere.
THETA, BETA = "14:34:5", "4:34:10"
FLAGS = ["--verify", "--max-step-frequency", "2.6", "--shank", "0.55"]


@pytest.fixture(scope="module")
def full_sweep():
    return pmb.sweep(
        "tuned-quartic", theta0_deg=(14, 34, 5), beta0_deg=(4, 34, 10), verify=True,
        max_step_frequency=2.6, leg={"shank_m": 0.55},
    )


def _csv(cli, tmp_path, *args):
    cli.ok("sweep", *args, "--out", str(tmp_path), "--no-figures")
    with open(tmp_path / "sweep.csv", newline="") as f:
        reader = csv.DictReader(f)
        return reader.fieldnames, list(reader)


def _cell(text: str, like):
    """A CSV cell as the array's value: numbers as float (empty: NaN), bools (empty: False)."""
    if like.dtype == bool:
        return text == "true"
    if like.dtype.kind == "U":
        return text
    return float(text) if text else math.nan


def _same(a, b) -> bool:
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return a == b


def test_every_csv_column_is_an_array_equal_to_the_cli_s(cli, full_sweep, tmp_path):
    header, rows = _csv(
        cli, tmp_path, "--family", "tuned-quartic", "--theta0-deg", THETA, "--beta0-deg", BETA, *FLAGS
    )
    r = full_sweep
    assert list(r.columns) == header
    assert len(rows) == 20
    # Each column that is not an axis is an attribute of that name (the axes' are per cell).
    for name in header[2:]:
        assert r.columns[name] is getattr(r, name), name
    for name in header:
        a = r.columns[name]
        assert a.shape == (5, 4), name
        # The CSV's numbers are shortest round-trip: its printed precision is every bit.
        expected = [_cell(row[name], a) for row in rows]
        got = a.ravel().tolist()
        bad = [(k, x, y) for k, (x, y) in enumerate(zip(got, expected)) if not _same(x, y)]
        assert not bad, f"{name}: (cell, ours, CSV) {bad[:3]}"
    # Something in each column is not the empty-cell value: the comparison saw real data.
    for name in ("cot", "stance_time_s", "step_length_m", "humps", "work_j", "ni",
                 "verification_error_m", "step_frequency_hz", "max_knee_torque_nm",
                 "failure_t_s"):
        assert np.isfinite(r.columns[name]).any(), name
    assert r.periodic.any() and r.within_step_frequency_limit.any()
    assert (r.feasible & ~r.within_step_frequency_limit).any()
    assert set(r.profile[r.feasible]) <= {"single-hump", "double-hump", "flat-top", "multi-hump"}
    np.testing.assert_array_equal(r.columns["theta0_deg"][:, 0], r.theta0_deg)
    np.testing.assert_array_equal(r.columns["beta0_deg"][0, :], r.beta0_deg)


def test_a_general_sweep_s_columns_and_no_knee_column_without_a_leg(cli, tmp_path):
    ours = pmb.sweep("free-sextic", over={"speed": (2, 4, 1), "param:a": [-20, -12]}, theta0_deg=20)
    header, rows = _csv(
        cli, tmp_path, "--family", "free-sextic", "--over", "speed=2:4:1", "--over",
        "param:a=-20,-12", "--theta0-deg", "20",
    )
    assert list(ours.columns) == header
    assert "max_knee_torque_nm" not in header
    for name in header:
        a = ours.columns[name]
        expected = [_cell(row[name], a) for row in rows]
        assert all(_same(x, y) for x, y in zip(a.ravel().tolist(), expected)), name
        assert len(expected) == a.size == 6


def test_to_dict_has_one_row_per_cell_equal_to_the_arrays(full_sweep):
    d = full_sweep.to_dict()
    assert list(d) == list(full_sweep.columns)
    for name, values in d.items():
        assert isinstance(values, list) and len(values) == 20
        a = full_sweep.columns[name]
        for k, v in enumerate(values):
            assert _same(v, a.flat[k]), (name, k)
        assert all(type(v) is type(values[0]) for v in values), name


def test_to_pandas_is_to_dict_as_a_frame(full_sweep):
    pd = pytest.importorskip("pandas")
    df = full_sweep.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == list(full_sweep.columns) and len(df) == 20
    for name, values in full_sweep.to_dict().items():
        np.testing.assert_array_equal(df[name].to_numpy(), np.array(values))


def test_to_pandas_without_pandas_names_it(monkeypatch, full_sweep):
    monkeypatch.setitem(sys.modules, "pandas", None)  # `import pandas` raises ImportError
    with pytest.raises(ImportError, match=r"needs pandas.*pip install pandas"):
        full_sweep.to_pandas()
    assert len(full_sweep.to_dict()["cot"]) == 20  # no pandas needed for it


def test_pandas_is_imported_only_when_asked():
    code = (
        "import sys, pmb; r = pmb.sweep('tuned-quartic', theta0_deg=(14, 24, 5), "
        "beta0_deg=(4, 14, 10)); r.to_dict(); print('pandas' in sys.modules, 'tqdm' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


# --- Grids and values ---------------------------------------------------------------------


def test_a_tuple_or_a_string_is_a_grid_a_list_or_an_array_the_values():
    grid = pmb.sweep("tuned-quartic", theta0_deg=(14, 24, 5), beta0_deg="4:14:10")
    np.testing.assert_array_equal(grid.theta0_deg, [14, 19, 24])
    np.testing.assert_array_equal(grid.beta0_deg, [4, 14])
    # The same cells from the values themselves: then it is the general sweep of both angles.
    listed = pmb.sweep("tuned-quartic", theta0_deg=[14, 19, 24], beta0_deg=np.array([4.0, 14.0]))
    assert list(listed.axes) == ["theta0-deg", "beta0-deg"]
    for name in ("cot", "max_force_n", "stance_time_s", "feasible", "reason"):
        np.testing.assert_array_equal(getattr(listed, name), getattr(grid, name), err_msg=name)
    # A list is values, not a grid: [14, 24, 5] is three attack angles.
    three = pmb.sweep("tuned-quartic", theta0_deg=[5, 14, 24], beta0_deg=(4, 4, 1))
    np.testing.assert_array_equal(three.axes["theta0-deg"], [5, 14, 24])


def test_over_takes_every_form_alike():
    forms = [(2, 4, 1), "2:4:1", [2, 3, 4], np.array([2.0, 3.0, 4.0]), "2,3,4"]
    results = [pmb.sweep("free-sextic", over={"speed": f}, theta0_deg=20) for f in forms]
    for r in results:
        np.testing.assert_array_equal(r.axes["speed"], [2, 3, 4])
        np.testing.assert_array_equal(r.cot, results[0].cot)
    one = pmb.sweep("free-sextic", over={"speed": 3.0}, theta0_deg=20)
    np.testing.assert_array_equal(one.axes["speed"], [3.0])
    assert one.cot[0] == results[0].cot[1]


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: pmb.sweep("quartic", theta0_deg=(1, 2)),
         "theta0_deg: a tuple is a grid (start, stop, step), got 2 item(s)"),
        (lambda: pmb.sweep("quartic", over={"speed": (1, 2, 3, 4)}),
         "over['speed']: a tuple is a grid (start, stop, step), got 4 item(s)"),
        (lambda: pmb.sweep("quartic", over={"speed": []}), "over['speed']: no values"),
        (lambda: pmb.sweep("quartic", over={"speed": (2, 4, 1)}, theta0_deg=(1, 5, 1)),
         "theta0_deg: with over, one value (sweep it with over={'theta0-deg': ...})"),
        (lambda: pmb.viability("slip", height=[0.9, 1.0], speed="3:3.2:0.1", actions={"theta0-deg": "10:20:5"}),
         'height: takes a grid, (start, stop, step) or "A:B:STEP", not a list of values'),
        (lambda: pmb.scan("free-sextic", "a", [0, 1]),
         'range: takes a grid, (start, stop, step) or "A:B:STEP", not a list of values'),
    ],
)
def test_grid_form_errors(call, message):
    with pytest.raises(ValueError) as info:
        call()
    assert str(info.value) == message


# --- Errors in Python's terms -------------------------------------------------------------


@pytest.mark.parametrize(
    "call, flags, flag, keyword",
    [
        (lambda: pmb.gait("tuned-quartic", rtol=1.0),
         ["gait", "--family", "tuned-quartic", "--rtol", "1"], "--rtol", "rtol"),
        (lambda: pmb.gait("tuned-quartic", theta0_deg=95.0),
         ["gait", "--family", "tuned-quartic", "--theta0-deg", "95"], "--theta0-deg", "theta0_deg"),
        (lambda: pmb.gait("tuned-quartic", model={"mass_kg": -1.0}),
         ["gait", "--family", "tuned-quartic", "--mass", "-1"], "--mass", 'model["mass_kg"]'),
        (lambda: pmb.gait("tuned-quartic", params={"a": 1.0}),
         ["gait", "--family", "tuned-quartic", "--param", "a=1.0"], "--param", "params"),
        (lambda: pmb.sweep("quartic", theta0_deg=(0, 10, 1)),
         ["sweep", "--family", "quartic", "--theta0-deg", "0:10:1", "--beta0-deg", "1:34:1", "--out", "."],
         "--theta0-deg", "theta0_deg"),
        (lambda: pmb.gait("tuned-quartic", series_dt=5.0),
         ["gait", "--family", "tuned-quartic", "--series-dt", "5", "--series", "/dev/null"],
         "--series-dt", "series_dt"),
    ],
)
def test_errors_name_keywords_not_flags(cli, call, flags, flag, keyword):
    """The CLI's message, with its flag written as the keyword that sets it."""
    expected = cli.error(*flags)["message"]
    assert flag in expected  # the CLI names its flag ...
    with pytest.raises(ValueError) as info:
        call()
    message = str(info.value)
    assert "--" not in message  # ... Python its keyword
    assert message == expected.replace(flag, keyword)


def test_the_rtol_message_reads_in_python_s_terms():
    with pytest.raises(ValueError) as info:
        pmb.gait("tuned-quartic", rtol=1.0)
    assert str(info.value).startswith("rtol must lie")


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: pmb.gait("tuned-quartic", vx="3"), "vx: expected a number, got str '3'"),
        (lambda: pmb.gait("tuned-quartic", rtol="1e-9"), "rtol: expected a number, got str '1e-9'"),
        (lambda: pmb.sweep("quartic", speed="3"), "speed: expected a number, got str '3'"),
        (lambda: pmb.sweep("quartic", max_step_frequency=[3]),
         "max_step_frequency: expected a number, got list [3]"),
        (lambda: pmb.viability("slip", height=0.9, speed="3:3.2:0.1", actions={"theta0-deg": "10:20:5"}),
         'height: expected a grid (start, stop, step) or "A:B:STEP", got float'),
        (lambda: pmb.sweep("quartic", over={"speed": ["fast"]}),
         "over['speed'][0]: expected a number, got str 'fast'"),
        (lambda: pmb.sweep("quartic", progress=3), "progress: expected a callable (done, total), True or None, got int"),
    ],
)
def test_wrong_types_name_the_keyword_and_no_rust_type(call, message):
    with pytest.raises(TypeError) as info:
        call()
    assert str(info.value) == message


def test_an_extraction_error_left_to_pyo3_loses_rust_s_names():
    # The native layer's own refusal (the Python layer checks before it): the field as the
    # keyword, no `TouchDownArg`, no `PyFloat`.
    with pytest.raises(TypeError) as info:
        pmb._native.gait("tuned-quartic", touchdown={"theta0_deg": None, "vx": "3", "vy": None,
                                                      "speed": None, "beta0_deg": None})
    assert str(info.value) == "vx: must be real number, not str"
    with pytest.raises(TypeError) as info:
        pmb._native.gait("tuned-quartic", model={"mass_kg": "x", "leg_length_m": None,
                                                  "stiffness_n_per_m": None, "gravity_mps2": None})
    assert str(info.value) == 'model["mass_kg"]: must be real number, not str'
    # Unwrapped, the native module says "failed to extract field TouchDownArg.vx".
    with pytest.raises(TypeError, match=r"TouchDownArg\.vx"):
        pmb._pmb.gait("tuned-quartic", touchdown={"theta0_deg": None, "vx": "3", "vy": None,
                                                  "speed": None, "beta0_deg": None})


# --- Progress -----------------------------------------------------------------------------


def _check_calls(calls, total):
    assert calls, "no call"
    assert calls[-1] == (total, total)
    assert all(t == total for _, t in calls)
    done = [d for d, _ in calls]
    assert done == sorted(done) and done[0] >= 1
    assert len(set(calls)) == len(calls)  # each call says something new


def test_a_sweep_reports_progress_to_a_callable():
    calls = []
    import time

    start = time.perf_counter()
    r = pmb.sweep("tuned-quartic", theta0_deg=(2, 33, 0.25), beta0_deg=(1, 33, 1),
                  progress=lambda d, t: calls.append((d, t)))
    elapsed = time.perf_counter() - start
    _check_calls(calls, r.cot.size)
    # At most ~10 calls a second (one per 100 ms, and the last).
    assert len(calls) <= 10 * elapsed + 2, (len(calls), elapsed)


def test_a_viability_map_reports_progress_and_the_result_is_the_same():
    calls = []
    args = dict(height=(0.92, 1.07, 0.05), speed="1.5:4.5:1", actions={"theta0-deg": (8, 40, 8)})
    r = pmb.viability("slip", progress=lambda d, t: calls.append((d, t)), **args)
    _check_calls(calls, r.success.size)
    plain = pmb.viability("slip", **args)
    np.testing.assert_array_equal(r.success, plain.success)
    np.testing.assert_array_equal(r.landing_height_m, plain.landing_height_m)


def test_an_exception_in_the_callback_is_raised_after_the_call():
    calls = []

    def stop(d, t):
        calls.append((d, t))
        raise KeyError("stop here")

    with pytest.raises(KeyError, match="stop here"):
        pmb.sweep("tuned-quartic", theta0_deg=(14, 24, 5), beta0_deg=(4, 14, 10), progress=stop)
    assert len(calls) == 1  # no call after the first raised


def test_progress_true_without_tqdm_prints_a_line_to_stderr(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "tqdm", None)
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    pmb.sweep("tuned-quartic", theta0_deg=(14, 24, 5), beta0_deg=(4, 14, 10), progress=True)
    err = capsys.readouterr().err
    assert err.endswith("pmb.sweep: 6/6 cells (100%)\n"), repr(err)


def test_progress_true_with_tqdm_draws_its_bar(capsys):
    pytest.importorskip("tqdm")
    pmb.sweep("tuned-quartic", theta0_deg=(14, 24, 5), beta0_deg=(4, 14, 10), progress=True)
    err = capsys.readouterr().err
    assert "pmb.sweep" in err and "6/6" in err and "cells (100%)" not in err


# --- The notebook-style example -----------------------------------------------------------


def test_the_notebook_example_runs(tmp_path):
    missing = [m for m in ("pandas", "matplotlib") if importlib.util.find_spec(m) is None]
    if missing:
        pytest.skip(f"the example needs {' and '.join(missing)} (pip install pandas matplotlib)")
    out = subprocess.run(
        [sys.executable, str(EXAMPLE), str(tmp_path)], capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr
    figure = tmp_path / "speed_sweep.png"
    assert figure.is_file() and figure.stat().st_size > 1000
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = tmp_path / "speed_sweep.csv"
    with open(table, newline="") as f:
        rows = list(csv.DictReader(f))
    # The DataFrame holds the sweep: one row per speed, the speeds as asked.
    assert [float(r["speed_mps"]) for r in rows] == pytest.approx([2.5, 3.0, 3.5, 4.0])
    assert "stability:" in out.stdout and "steps:" in out.stdout


def _readme_python_blocks():
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    section = readme.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    return [b.split("\n```", 1)[0] for b in section.split("```python\n")[1:]]


def test_the_readme_s_python_blocks_run(capsys):
    blocks = _readme_python_blocks()
    assert len(blocks) == 2
    # The first: its last line prints what its comment says.
    exec(compile(blocks[0], "README.md", "exec"), {})
    printed = capsys.readouterr().out.strip().splitlines()
    said = blocks[0].strip().splitlines()[-1].split("#", 1)[1].strip()
    assert printed[-1] == said
    # The second, the speed sweep into pandas: one row per speed.
    pytest.importorskip("pandas")
    scope: dict = {}
    exec(compile(blocks[1], "README.md", "exec"), scope)
    df = scope["df"]
    assert df["speed_mps"].tolist() == [2.5, 3.0, 3.5, 4.0]
    np.testing.assert_array_equal(df["cot"].to_numpy(), scope["r"].cot)
    assert "step_frequency_hz" in capsys.readouterr().out
