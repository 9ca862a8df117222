"""`pmb.sweep`, `pmb.optimize` and `pmb.scan` on small cases against the Rust CLI."""

from __future__ import annotations

import csv
import os
import pathlib
import threading
import time
import typing

import numpy as np
import pytest

import pmb
from conftest import assert_close

# The repository's examples (the paper's declarations as `--family-file` files).
EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"

# 5 x 4 cells, with infeasible ones (steep attack and velocity angles stop before mid-stance).
THETA, BETA = "14:34:5", "4:34:10"


@pytest.fixture(scope="module")
def swept():
    return pmb.sweep("tuned-quartic", theta0_deg=(14, 34, 5), beta0_deg=BETA)


def test_sweep_arrays(swept):
    r = swept
    np.testing.assert_array_equal(r.theta0_deg, [14, 19, 24, 29, 34])
    np.testing.assert_array_equal(r.beta0_deg, [4, 14, 24, 34])
    for a in (r.cot, r.max_force_n, r.feasible, r.reason, r.failure_t_s):
        assert a.shape == (5, 4)
    assert r.feasible.dtype == bool
    assert np.array_equal(np.isfinite(r.cot), r.feasible)
    assert np.array_equal(np.isfinite(r.max_force_n), r.feasible)
    assert np.all(r.reason[r.feasible] == "") and np.all(r.reason[~r.feasible] != "")
    assert 0 < r.feasible.sum() < r.feasible.size
    s = r.summary
    assert s["feasible"] == r.feasible.sum() and s["cells"] == 20
    reasons, counts = np.unique(r.reason[~r.feasible], return_counts=True)
    assert dict(zip(reasons.tolist(), counts.tolist())) == s["infeasible_by_reason"]
    assert "shape=(5, 4)" in repr(r)


def test_sweep_matches_the_cli(cli, swept, tmp_path):
    theirs = cli.ok(
        "sweep", "--family", "tuned-quartic", "--theta0-deg", THETA, "--beta0-deg", BETA,
        "--out", str(tmp_path), "--no-figures",
    )
    ours = dict(swept.summary)
    # The wall time is the only field that differs from run to run.
    assert ours.pop("wall_time_s") > 0
    theirs.pop("wall_time_s")
    assert_close(ours, theirs)
    with open(tmp_path / "sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 20
    for k, row in enumerate(rows):
        i, j = divmod(k, 4)
        assert float(row["theta0_deg"]) == swept.theta0_deg[i]
        assert float(row["beta0_deg"]) == swept.beta0_deg[j]
        assert (row["feasible"] == "true") == swept.feasible[i, j]
        assert row["reason"] == swept.reason[i, j]
        if swept.feasible[i, j]:
            assert float(row["cot"]) == pytest.approx(swept.cot[i, j], rel=1e-12)
            assert float(row["max_force_n"]) == pytest.approx(swept.max_force_n[i, j], rel=1e-12)
        elif row["failure_t_s"]:
            assert float(row["failure_t_s"]) == pytest.approx(swept.failure_t_s[i, j], rel=1e-12)


def test_sweep_takes_the_grid_as_text_or_a_tuple(swept):
    again = pmb.sweep("tuned-quartic", theta0_deg=THETA, beta0_deg=(4.0, 34.0, 10.0))
    np.testing.assert_array_equal(again.cot, swept.cot)


def test_sweep_releases_the_gil():
    """Another Python thread runs while a sweep computes: with the GIL held, this loop would
    not get a single turn until the sweep returned."""
    done = threading.Event()
    result = []

    def work():
        # About 20 000 cells: a few tenths of a second.
        result.append(pmb.sweep("tuned-quartic", theta0_deg=(2, 33, 0.1), beta0_deg=(1, 33, 0.5)))
        done.set()

    t = threading.Thread(target=work)
    t.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    assert result[0].cot.shape == (311, 65)
    assert ticks >= 10, ticks


def test_optimize_matches_the_cli(cli):
    ours = pmb.optimize("free-sextic", {"a": (-20.0, 5.0)}, theta0_deg=18.0)
    theirs = cli.ok(
        "optimize", "--family", "free-sextic", "--param", "a=-20:5", "--minimize", "max-force",
        "--theta0-deg", "18",
    )
    assert_close(ours.to_dict(), theirs)
    assert isinstance(ours.gait, pmb.Gait) and ours.gait.params["a"] == ours.value
    assert ours.param == "a" and ours.objective == "max-force"
    declared = {k for k in typing.get_type_hints(pmb.OptimizeResult) if not k.startswith("_")}
    # One free parameter adds `param` and `value` (several: `params`).
    assert declared | {"param", "value"} == set(theirs)


def test_optimize_cot_with_a_grid_matches_the_cli(cli):
    ours = pmb.optimize("free-sextic", {"a": (-10, 0)}, minimize="cot", grid=11)
    theirs = cli.ok(
        "optimize", "--family", "free-sextic", "--param", "a=-10:0", "--minimize", "cot",
        "--grid", "11",
    )
    assert_close(ours.to_dict(), theirs)


def test_a_sweep_with_a_leg_carries_the_knee_torque(cli, swept, tmp_path):
    assert np.all(np.isnan(swept.max_knee_torque_nm)), "no leg, no knee"
    ours = pmb.sweep("tuned-quartic", theta0_deg=THETA, beta0_deg=BETA, leg={"shank_m": 0.55})
    cli.ok(
        "sweep", "--family", "tuned-quartic", "--theta0-deg", THETA, "--beta0-deg", BETA,
        "--shank", "0.55", "--out", str(tmp_path), "--no-figures",
    )
    with open(tmp_path / "sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    for k, row in enumerate(rows):
        i, j = divmod(k, 4)
        if ours.feasible[i, j]:
            assert float(row["max_knee_torque_nm"]) == pytest.approx(
                ours.max_knee_torque_nm[i, j], rel=1e-12
            )
        else:
            assert np.isnan(ours.max_knee_torque_nm[i, j])
    assert ours.summary["leg"]["shank_m"] == 0.55
    assert np.nanmin(ours.max_knee_torque_nm) == pytest.approx(
        ours.summary["min_max_knee_torque"]["max_knee_torque_nm"], rel=1e-15
    )


def test_a_constrained_design_matches_the_cli(cli):
    limits = ["step-frequency<=3.2", "knee-torque<=250"]
    ours = pmb.optimize(
        "free-sextic", {"a": (-20.0, 5.0)}, minimize="cot", vary={"theta0-deg": (10, 30)},
        subject_to=limits,
    )
    theirs = cli.ok(
        "optimize", "--family", "free-sextic", "--param", "a=-20:5", "--vary",
        "theta0-deg=10:30", "--minimize", "cot", "--subject-to", limits[0], "--subject-to",
        limits[1],
    )
    assert isinstance(ours, pmb.DesignResult) and isinstance(ours.gait, pmb.Gait)
    mine, other = ours.to_dict(), dict(theirs)
    # The wall time is the one number two runs do not share.
    assert mine.pop("wall_time_s") > 0 and other.pop("wall_time_s") > 0
    assert_close(mine, other)
    assert ours.converged and ours.active == limits
    assert ours.gait.max_knee_torque_nm <= 250 * (1 + 1e-9)
    # A compiled family planned in x: every gradient exact, none differenced.
    assert ours.gradients == "exact" and ours.differenced_because is None
    assert ours.exact_gradients == ours.gradient_evaluations > 0
    declared = {k for k in typing.get_type_hints(pmb.DesignResult) if not k.startswith("_")}
    assert declared == set(theirs)


def test_limits_no_design_meets_raise_infeasible_error():
    with pytest.raises(pmb.InfeasibleError) as e:
        pmb.optimize(
            "free-sextic", {"a": (-20.0, 5.0)}, minimize="cot", subject_to=["knee-torque<=100"]
        )
    assert e.value.kind == "limits-infeasible" and "knee-torque<=100" in str(e.value)
    with pytest.raises(ValueError, match="unknown metric"):
        pmb.optimize("free-sextic", {"a": (-20.0, 5.0)}, minimize="cot", subject_to=["knee<=1"])
    with pytest.raises(TypeError, match="subject_to"):
        pmb.optimize("free-sextic", {"a": (-20.0, 5.0)}, minimize="cot", subject_to="cot<=1")


def test_scan_matches_the_cli(cli):
    ours = pmb.scan("free-sextic", "a", (-12.0, 2.0, 2.0))
    theirs = cli.ok("scan", "--family", "free-sextic", "--param", "a", "--range", "-12:2:2")
    assert_close(ours.to_dict(), theirs)
    assert len(ours.rows) == 8
    assert ours.threshold is None or "value" in ours.threshold
    declared = {k for k in typing.get_type_hints(pmb.ScanResult) if not k.startswith("_")}
    assert declared == set(theirs)


def _without_commit(text: str) -> str:
    """The report's text without its commit line (the wheel and the binary may be built
    from different checkouts of the same tree)."""
    return "\n".join(line for line in text.splitlines() if "commit" not in line)


def test_report_writes_the_clis_files(cli, tmp_path):
    ours = pmb.report(tmp_path / "py")
    out = cli.run("report", "--out", str(tmp_path / "cli"))
    assert out.returncode == 0, out.stderr
    assert set(ours) == {"markdown", "html", "figures"}
    names = sorted(p.name for p in (tmp_path / "cli").iterdir())
    written = [ours["markdown"], ours["html"], *ours["figures"]]
    assert sorted(os.path.basename(p) for p in written) == names
    assert len(ours["figures"]) >= 10
    for name in names:
        theirs = (tmp_path / "cli" / name).read_text()
        mine = (tmp_path / "py" / name).read_text()
        if name.endswith(".svg"):
            assert mine == theirs, name
        else:
            assert _without_commit(mine) == _without_commit(theirs), name


def test_report_refuses_what_the_cli_refuses(cli, tmp_path):
    # `pmb report` has no --json: its usage line is on stderr, exit 2.
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    # The CLI's message, its flags written as the keywords (README "Python": errors).
    for out, kwargs, flags, as_keyword in [
        (tmp_path / "r", {"method": "euler"}, ["--method", "euler"],
         ("'--method <METHOD>'", "'method'")),
        (blocked, {}, [], ("--out", "out")),
    ]:
        run = cli.run("report", "--out", str(out), *flags)
        assert run.returncode == 2, run.stderr
        with pytest.raises(ValueError) as info:
            pmb.report(out, **kwargs)
        message = run.stderr.strip().removeprefix("error: ")
        assert as_keyword[0] in message or not flags, message
        assert str(info.value) == message.replace(*as_keyword)


def test_transition_matches_the_cli(cli):
    r = pmb.transition(3.0, 3.5)
    theirs = cli.ok("transition", "--from-speed", "3", "--to-speed", "3.5")
    assert_close(r.to_dict(), theirs)
    assert r.steps_needed == len(r.steps) >= 2
    assert r.one_fewer is not None and r.one_fewer["kind"] == "max-force-exceeded"
    for s in r.steps:
        assert s["max_force_n"] <= r.max_force_n
        assert s["verification_error_m"] <= 1e-6
    # The last step takes off toward the end gait's apex speed.
    assert r.steps[-1]["takeoff_vx_mps"] == pytest.approx(3.5, rel=1e-12)
    given = pmb.transition(3.0, 3.5, max_force=1600.0, vy=-0.5)
    assert given.max_force_n == 1600.0 and given.steps_needed <= r.steps_needed


def test_transition_errors_are_the_clis(cli):
    expected = cli.error("transition", "--from-speed", "3", "--to-speed", "4",
                         "--max-force", "1450", "--max-steps", "3")
    with pytest.raises(pmb.InfeasibleError) as info:
        pmb.transition(3.0, 4.0, max_force=1450.0, max_steps=3)
    assert info.value.kind == expected["kind"] == "no-transition"
    assert str(info.value) == expected["message"]
    expected = cli.error("transition", "--from-speed", "3", "--to-speed", "3.5",
                         "--max-steps", "0")
    assert expected["kind"] == "usage"
    with pytest.raises(ValueError) as info:
        pmb.transition(3.0, 3.5, max_steps=0)
    assert expected["message"].startswith("--max-steps must lie in 1..1000")
    assert str(info.value) == expected["message"].replace("--max-steps", "max_steps", 1)


def test_a_general_sweep_matches_the_cli(cli, tmp_path):
    """`over` is `pmb sweep --over`: one array dimension per axis, in order, cell for cell
    the CLI's sweep.csv and its summary.json (but the wall time)."""
    ours = pmb.sweep(
        "free-sextic", over={"speed": "2:4:1", "param:a": [-20, -12]}, theta0_deg=20
    )
    theirs = cli.ok(
        "sweep", "--family", "free-sextic", "--over", "speed=2:4:1", "--over",
        "param:a=-20,-12", "--theta0-deg", "20", "--out", str(tmp_path), "--no-figures",
    )
    assert list(ours.axes) == ["speed", "param:a"]
    np.testing.assert_array_equal(ours.axes["speed"], [2, 3, 4])
    np.testing.assert_array_equal(ours.axes["param:a"], [-20, -12])
    assert ours.cot.shape == (3, 2) and ours.feasible.shape == (3, 2)
    assert ours.theta0_deg.size == 0 and ours.beta0_deg.size == 0
    mine = dict(ours.summary)
    assert mine.pop("wall_time_s") > 0
    theirs.pop("wall_time_s")
    assert_close(mine, theirs)
    with open(tmp_path / "sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6
    for k, row in enumerate(rows):
        i, j = divmod(k, 2)
        assert float(row["speed_mps"]) == ours.axes["speed"][i]
        assert float(row["param_a"]) == ours.axes["param:a"][j]
        assert (row["feasible"] == "true") == ours.feasible[i, j]
        if ours.feasible[i, j]:
            # The CSV's numbers are shortest round-trip: the same bits.
            assert float(row["cot"]) == ours.cot[i, j]
            assert float(row["max_force_n"]) == ours.max_force_n[i, j]
    # The two-angle sweep keeps its shape and axes.
    r = pmb.sweep("tuned-quartic", theta0_deg=THETA, beta0_deg=BETA)
    assert list(r.axes) == ["theta0-deg", "beta0-deg"] and r.cot.shape == (5, 4)


def test_a_general_sweep_refuses_a_mixed_velocity():
    with pytest.raises(ValueError, match="cannot both be swept"):
        pmb.sweep("free-sextic", over={"speed": "2:4:1", "vx": [2, 3]})


def test_viability_matches_the_cli(cli, tmp_path):
    # The README's map: 4 x 4 apex states x 5 attack angles of the passive SLIP.
    r = pmb.viability(
        "slip", height=(0.92, 1.07, 0.05), speed="1.5:4.5:1", actions={"theta0-deg": "8:40:8"}
    )
    np.testing.assert_array_equal(r.speed_mps, [1.5, 2.5, 3.5, 4.5])
    np.testing.assert_array_equal(r.actions["theta0-deg"], [8, 16, 24, 32, 40])
    assert r.success.shape == (4, 4, 5) and r.measure.shape == (4, 4) and r.viable.dtype == bool
    assert np.array_equal(np.isfinite(r.landing_height_m), r.success)
    assert np.all(r.failure[r.success] == "") and np.all(r.failure[~r.success] != "")
    # The measure is the share of a state's actions that stay viable; 0 off the viable set.
    np.testing.assert_array_equal(r.measure, r.stays.mean(axis=2))
    assert np.array_equal(r.viable, r.measure > 0)
    theirs = cli.ok(
        "viability", "--family", "slip", "--height", "0.92:1.07:0.05", "--speed", "1.5:4.5:1",
        "--action", "theta0-deg=8:40:8", "--out", str(tmp_path),
    )
    ours = dict(r.summary)
    assert ours.pop("wall_time_s") >= 0
    theirs.pop("wall_time_s")
    assert ours.pop("files") == []
    theirs.pop("files")
    assert_close(ours, theirs)
    with open(tmp_path / "qmap.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 80
    for k, row in enumerate(rows):
        i, j, a = k // 20, (k // 5) % 4, k % 5
        assert (row["success"] == "true") == r.success[i, j, a]
        assert row["failure"] == r.failure[i, j, a]
        assert (row["viable"] == "true") == r.stays[i, j, a]
        if r.success[i, j, a]:
            assert float(row["landing_height_m"]) == r.landing_height_m[i, j, a]
            assert float(row["landing_speed_mps"]) == r.landing_speed_mps[i, j, a]


def test_viability_refuses_what_the_cli_refuses(cli):
    base = ("viability", "--family", "slip", "--height", "0.9:1:0.05", "--speed", "3:3.2:0.1")
    for actions, flags in (({}, ()), ({"theta1": "8:40:8"}, ("--action", "theta1=8:40:8"))):
        with pytest.raises(ValueError) as e:
            pmb.viability("slip", height="0.9:1:0.05", speed="3:3.2:0.1", actions=actions)
        err = cli.error(*base, *flags)
        assert err["kind"] == "usage"
        assert str(e.value) == (
            err["message"].replace("--action <NAME=A:B:STEP>", "actions").replace("--action", "actions")
        )
    with pytest.raises(TypeError, match="actions"):
        pmb.viability("slip", height="0.9:1:0.05", speed="3:3.2:0.1", actions=[("theta0-deg", "10:20:5")])


@pytest.mark.parametrize(
    "kwargs, flags",
    [
        ({"family": "tuned-quartic"}, ["--family", "tuned-quartic"]),
        ({"family": "slip"}, ["--family", "slip"]),
        ({"three_d": True, "vz": 0.1}, ["--3d", "--vz", "0.1"]),
        (
            {"three_d": True, "vz": 0.1, "policy": "heading", "family": "free-sextic"},
            ["--3d", "--vz", "0.1", "--policy", "heading", "--family", "free-sextic"],
        ),
    ],
)
def test_stability_matches_the_cli(cli, kwargs, flags):
    r = pmb.stability(**kwargs)
    assert_close(r.to_dict(), cli.ok("stability", *flags))
    assert len(r.multipliers) == len(r.moduli)


def test_stability_refusals_are_value_errors():
    with pytest.raises(ValueError, match="--vz|vz"):
        pmb.stability(three_d=True)
    with pytest.raises(ValueError, match="planar policy"):
        pmb.stability(three_d=True, vz=0.1, policy="symmetric")


@pytest.mark.parametrize(
    "kwargs, flags",
    [
        (
            {"family": "tuned-quartic", "steps": 4, "terrain": [(2, -0.01)], "push": [(3, 0.1)]},
            ["--family", "tuned-quartic", "--steps", "4", "--terrain", "2:-0.01", "--push", "3:0.1"],
        ),
        ({"policy": "deadbeat", "steps": 3}, ["--policy", "deadbeat", "--steps", "3"]),
        ({"compare": True, "steps": 2, "family": "circle"}, ["--compare", "--steps", "2", "--family", "circle"]),
        (
            {"three_d": True, "vz": 0.1, "steps": 4, "policy": "heading", "push": [(2, 0.0, 0.02)]},
            ["--3d", "--vz", "0.1", "--steps", "4", "--policy", "heading", "--push", "2:0:0.02"],
        ),
    ],
)
def test_steps_match_the_cli(cli, kwargs, flags):
    r = pmb.steps(**kwargs)
    assert_close(r.to_dict(), cli.ok("steps", *flags))


def test_steps_refusals_are_value_errors():
    with pytest.raises(ValueError, match="a lateral push needs three_d"):
        pmb.steps("tuned-quartic", steps=3, push=[(2, 0.0, 0.1)])
    with pytest.raises(ValueError, match="push"):
        pmb.steps("tuned-quartic", steps=3, push=[(2,)])


def test_families_match_the_cli(cli):
    ours = pmb.families()
    theirs = cli.ok("families")
    # The built-ins as the CLI lists them; families other tests declared (pmb.Family) in this
    # process come on top.
    for f in theirs:
        assert f in ours
    pmb.Family("pub Listed { path: y = a*x^2 + b, unknowns: a, b, fit: position, velocity, }")
    assert "listed" in [f["family"] for f in pmb.families()]
    names = [f["family"] for f in ours]
    assert "tuned-quartic" in names and "slip" in names
    assert next(f for f in ours if f["family"] == "free-sextic")["params"] == {"a": 0.0}


def test_robustness_matches_the_cli(cli):
    """`pmb.robustness` is `pmb robustness --json`: every policy's margins from the periodic
    gait, and with `speeds` the table over touch-down vx (README "Python")."""
    ours = pmb.robustness(steps=4)
    theirs = cli.ok("robustness", "--steps", "4")
    assert_close(ours.to_dict(), theirs)
    assert [p["policy"] for p in ours.policies] == ["symmetric", "deadbeat", "deadbeat-seen", "slip"]
    for p in ours.policies:
        assert 0.0 <= p["max_step_up_m"] <= ours.search_m
    over = pmb.robustness(policy="deadbeat-seen", steps=4, speeds=(2.5, 3.5, 0.5))
    assert_close(
        over.to_dict(),
        cli.ok("robustness", "--policy", "deadbeat-seen", "--steps", "4", "--speeds", "2.5:3.5:0.5"),
    )
    assert [row["vx_mps"] for row in over.speeds] == [2.5, 3.0, 3.5]
    with pytest.warns(UserWarning, match="runs as `free-sextic-declared`"):
        declared = pmb.Family.from_file(EXAMPLES / "families" / "free-sextic.family")
    mine = pmb.robustness(declared, policy="symmetric", steps=4)
    assert mine.policies[0]["family"] == "free-sextic-declared"
    built_in = pmb.robustness("free-sextic", policy="symmetric", steps=4)
    assert mine.policies[0]["max_step_up_m"] == built_in.policies[0]["max_step_up_m"]


def test_robustness_refuses_what_the_cli_refuses(cli):
    err = cli.error("robustness", "--steps", "1")
    assert err["kind"] == "usage" and err["message"].startswith("--steps must be")
    with pytest.raises(ValueError) as e:
        pmb.robustness(steps=1)
    assert str(e.value) == err["message"].replace("--steps", "steps", 1)
    with pytest.raises(TypeError, match="steps"):
        pmb.robustness(steps=4.5)
    with pytest.raises(ValueError, match="speeds"):
        pmb.robustness(speeds=[2.5, 3.0])
