"""`pmb.gait` and `pmb.table1` against the Rust CLI's JSON, field by field, to 1e-12."""

from __future__ import annotations

import csv
import typing

import numpy as np
import pytest

import pmb
from conftest import assert_close

# (Python keyword arguments, the same gait on the command line)
CASES = [
    ({}, []),
    ({"theta0_deg": 18.5}, ["--theta0-deg", "18.5"]),
    ({"speed": 3.2, "beta0_deg": 7.0}, ["--speed", "3.2", "--beta0-deg", "7"]),
    ({"vx": 2.5, "vy": -0.3, "method": "time"}, ["--vx", "2.5", "--vy", "-0.3", "--method", "time"]),
    ({"model": {"mass_kg": 70.0, "stiffness_n_per_m": 15000.0}}, ["--mass", "70", "--stiffness", "15000"]),
    ({"rtol": 1e-8}, ["--rtol", "1e-8"]),
    ({"leg": {"thigh_m": 0.55, "gear": 9.0}}, ["--thigh", "0.55", "--gear", "9"]),
]


def test_the_issue_example_runs():
    assert 1290 < pmb.gait("tuned-quartic").max_force_n < 1300


@pytest.mark.parametrize("kwargs, flags", CASES)
def test_tuned_quartic_matches_the_cli(cli, kwargs, flags):
    g = pmb.gait("tuned-quartic", **kwargs)
    assert_close(g.to_dict(), cli.ok("gait", "--family", "tuned-quartic", *flags))


@pytest.mark.parametrize(
    "family, kwargs, flags",
    [
        ("slip", {}, []),
        ("circle", {"theta0_deg": 17.0}, ["--theta0-deg", "17"]),
        ("quadratic", {}, []),
        ("sextic", {"vy": -0.2}, ["--vy", "-0.2"]),
        ("free-sextic", {"params": {"a": -5.0}}, ["--param", "a=-5"]),
    ],
)
def test_other_families_match_the_cli(cli, family, kwargs, flags):
    assert_close(pmb.gait(family, **kwargs).to_dict(), cli.ok("gait", "--family", family, *flags))


def test_attributes_are_the_json_fields_and_the_declared_ones():
    g = pmb.gait("tuned-quartic")
    fields = g.to_dict()
    declared = [k for k in typing.get_type_hints(pmb.Gait) if not k.startswith("_")]
    takeoff_only = {
        "theta1_deg", "takeoff_vx_mps", "takeoff_vy_mps", "signed_work_j", "energy_change_j",
        "angular_momentum_change",
    }
    space_only = {
        "vz0_mps", "foot_azimuth_deg", "takeoff_vz_mps", "dpsi_deg", "rho_min_m", "h_m2ps",
        "step_displacement_m",
    }
    leg_fields = {
        "leg", "max_knee_torque_nm", "knee_angle_range_deg", "max_knee_speed_radps",
        "peak_knee_power_w", "max_motor_torque_nm", "max_motor_speed_radps",
    }
    planar = set(declared) - takeoff_only - space_only
    assert sorted(planar) == sorted(fields), "Gait's annotations drifted"
    quintic = pmb.gait("takeoff-quintic", takeoff_vx=3.05, takeoff_vy=0.55).to_dict()
    assert sorted(planar | takeoff_only) == sorted(quintic), "the take-off quintic's fields drifted"
    # A 3D gait: the lateral fields and the take-off velocity, and the knee as in the plane.
    space = pmb.gait("tuned-quartic", vz=0.1, periodic_3d=True).to_dict()
    assert leg_fields <= set(space)
    expected = planar | space_only | {"takeoff_vx_mps", "takeoff_vy_mps"}
    assert sorted(expected) == sorted(space), "a 3D gait's fields drifted"
    for name, value in fields.items():
        assert getattr(g, name) == value
    assert g.theta0_source == "slip-periodic" and g.model["mass_kg"] == 61.9
    assert "max_force_n=" in repr(g)


def test_a_3d_series_is_the_same_from_both_planners():
    # The stance in rho (the default, docs/model.md "Solving the 3D stance in rho") and in
    # time, sampled at the same times: the z columns as NumPy arrays, equal to 1e-8.
    kw = dict(vz=0.2, foot_azimuth_deg=15.0, rtol=1e-12, series_dt=0.01)
    rho = pmb.gait("free-sextic", **kw)
    time = pmb.gait("free-sextic", method="time", **kw)
    assert (rho.method, time.method) == ("spectral", "time")
    assert rho.spectral_degree >= 24 and time.spectral_degree is None
    a, b = rho.series(), time.series()
    assert isinstance(a["z_m"], np.ndarray) and a["z_m"].shape == b["z_m"].shape
    np.testing.assert_allclose(a["t_s"], b["t_s"], rtol=0, atol=1e-9)  # the take-off row
    for column in ("x_m", "y_m", "z_m", "xd_mps", "zd_mps"):
        np.testing.assert_allclose(a[column], b[column], rtol=0, atol=1e-8, err_msg=column)
    np.testing.assert_allclose(a["fz_n"], b["fz_n"], rtol=0, atol=1e-5)


def test_the_model_of_a_gait_can_be_passed_back():
    g = pmb.gait("tuned-quartic", model={"gravity_mps2": 9.81})
    again = pmb.gait("tuned-quartic", model=g.model)
    assert again.to_dict() == g.to_dict()


def test_default_velocity_does_not_clash_with_speed_and_angle():
    g = pmb.gait("tuned-quartic", speed=3.0, beta0_deg=10.0)
    assert g.speed_mps == pytest.approx(3.0, rel=1e-15)
    # Given explicitly, vx with speed is the CLI's "not both" error.
    with pytest.raises(ValueError, match="either as vx/vy or as speed/beta0_deg"):
        pmb.gait("tuned-quartic", vx=3.0, speed=3.0)


def test_series_arrays_match_the_cli_csv(cli, tmp_path):
    g = pmb.gait("tuned-quartic")
    s = g.series()
    columns = pmb.SERIES_COLUMNS + pmb.KNEE_SERIES_COLUMNS
    assert tuple(s) == columns
    n = len(s["t_s"])
    assert n > 10
    for name, column in s.items():
        assert column.shape == (n,) and column.dtype == np.float64, name
        assert np.all(np.isfinite(column)), name
    t = s["t_s"]
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    assert t[-1] == pytest.approx(g.stance_time_s, rel=1e-12)
    path = tmp_path / "series.csv"
    out = cli.run("gait", "--family", "tuned-quartic", "--series", str(path))
    assert out.returncode == 0, out.stderr
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == columns
    theirs = np.array(rows[1:], dtype=float)
    ours = np.column_stack([s[c] for c in columns])
    assert ours.shape == theirs.shape
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=0.0)


def test_the_leg_is_a_limit_when_given_and_reported_by_default():
    # docs/model.md: equal segments l carry tau = F sqrt(l^2 - r^2 / 4).
    g = pmb.gait("tuned-quartic", leg={"thigh_m": 0.5, "shank_m": 0.5})
    s = g.series()
    r = np.hypot(s["x_m"], s["y_m"])
    np.testing.assert_allclose(
        s["knee_torque_nm"], s["force_n"] * np.sqrt(0.25 - r**2 / 4), rtol=1e-12, atol=1e-9
    )
    assert s["knee_torque_nm"].max() <= g.max_knee_torque_nm * (1 + 1e-12)
    again = pmb.gait("tuned-quartic", leg=g.leg)
    assert again.to_dict() == g.to_dict()
    with pytest.raises(pmb.InfeasibleError) as e:
        pmb.gait("tuned-quartic", leg={"thigh_m": 0.45, "shank_m": 0.45})
    assert e.value.kind == "knee-overextended"
    long = pmb.gait("tuned-quartic", model={"leg_length_m": 1.2})
    assert long.leg["infeasible"]["kind"] == "knee-overextended"
    assert long.max_knee_torque_nm is None and tuple(long.series()) == pmb.SERIES_COLUMNS
    with pytest.raises(ValueError, match="unknown key 'knee'"):
        pmb.gait("tuned-quartic", leg={"knee": 1.0})
    with pytest.raises(ValueError, match=r'leg\["gear"\] must be a positive number'):
        pmb.gait("tuned-quartic", leg={"gear": 0.0})


def test_the_takeoff_quintic_matches_the_cli(cli):
    ours = pmb.gait("takeoff-quintic", takeoff_vx=3.05, takeoff_vy=0.55)
    theirs = cli.ok(
        "gait", "--family", "takeoff-quintic", "--takeoff-vx", "3.05", "--takeoff-vy", "0.55"
    )
    assert_close(ours.to_dict(), theirs)
    # docs/model.md "Asymmetric stance": the signed work is the energy change.
    assert ours.signed_work_j == pytest.approx(ours.energy_change_j, rel=1e-9)
    assert ours.takeoff_vx_mps == pytest.approx(3.05, rel=1e-9)
    landed = pmb.gait("tuned-quartic", next_theta0_deg=20.0)
    assert_close(
        landed.to_dict(), cli.ok("gait", "--family", "tuned-quartic", "--next-theta0-deg", "20")
    )
    with pytest.raises(ValueError, match="takeoff_vx: only for family takeoff-quintic"):
        pmb.gait("tuned-quartic", takeoff_vx=3.0)


def test_series_dt_matches_the_cli_csv(cli, tmp_path):
    dt = 0.01
    g = pmb.gait("tuned-quartic", series_dt=dt)
    s = g.series()
    t = s["t_s"]
    # Every dt from 0, then the take-off (docs/model.md "Events and metrics").
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    np.testing.assert_allclose(np.diff(t[:-1]), dt, rtol=1e-9)
    assert t[-1] == pytest.approx(g.stance_time_s, rel=1e-12)
    assert g.stance_time_s - t[-2] <= dt * (1 + 1e-9)
    path = tmp_path / "series.csv"
    out = cli.run(
        "gait", "--family", "tuned-quartic", "--series", str(path), "--series-dt", str(dt)
    )
    assert out.returncode == 0, out.stderr
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    theirs = np.array(rows[1:], dtype=float)
    ours = np.column_stack([s[c] for c in pmb.SERIES_COLUMNS + pmb.KNEE_SERIES_COLUMNS])
    assert ours.shape == theirs.shape
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("dt", [0.0, -0.01, 1e-9, 2.0])
def test_series_dt_out_of_range_is_the_clis_usage_error(cli, tmp_path, dt):
    expected = cli.error(
        "gait", "--family", "tuned-quartic", "--series", str(tmp_path / "s.csv"),
        "--series-dt", str(dt),
    )
    assert expected["kind"] == "usage"
    with pytest.raises(ValueError) as info:
        pmb.gait("tuned-quartic", series_dt=dt)
    # The CLI's message, its flag written as the keyword (README "Python": errors).
    assert expected["message"].startswith("--series-dt must lie in [1e-6, 1] s, got ")
    assert str(info.value) == expected["message"].replace("--series-dt", "series_dt", 1)


def test_table1_matches_the_cli(cli):
    rows = pmb.table1()
    theirs = cli.ok("table1")
    assert [g.family for g in rows] == [
        "circle", "quadratic", "quartic", "sextic", "tuned-quartic", "free-sextic", "slip"
    ]
    assert_close([g.to_dict() for g in rows], theirs)


def test_table1_with_the_time_planner_matches_the_cli(cli):
    assert_close(
        [g.to_dict() for g in pmb.table1(method="time", rtol=1e-9)],
        cli.ok("table1", "--method", "time", "--rtol", "1e-9"),
    )


def test_gaits_inside_results_say_they_have_no_series():
    with pytest.raises(ValueError, match="no series"):
        pmb.table1()[0].series()


OCTIC = """
/// `y = k x^8 + a x^4 + b x^2 + c`: `k` free, zero leg force at touch-down.
pub Octic {
    path: y = k*x^8 + a*x^4 + b*x^2 + c,
    unknowns: a, b, c,
    params: k = 0.0,
    fit: position, velocity, acceleration,
}
"""


def test_a_family_declared_at_run_time_is_usable_wherever_a_name_is(cli):
    fam = pmb.Family(OCTIC)
    assert fam.name == "octic"
    g = pmb.gait(fam, theta0_deg=17.83, params={"k": 0.0})
    tq = pmb.gait("tuned-quartic", theta0_deg=17.83)
    assert g.family == "octic"
    # k = 0 is the tuned quartic: the same gait to round-off.
    for key in ("max_force_n", "stance_time_s", "cot", "step_length_m", "work_j"):
        assert_close(getattr(g, key), getattr(tq, key), 1e-12)
    # The same family through the CLI's --family-file gives the same numbers.
    path = cli.path.parent / "octic-from-pytest.family"
    path.write_text(OCTIC)
    try:
        value = cli.ok("gait", "--family-file", str(path), "--theta0-deg", "17.83", "--param", "k=-20")
    finally:
        path.unlink()
    g20 = pmb.gait(fam, theta0_deg=17.83, params={"k": -20.0})
    assert_close(g20.max_force_n, value["max_force_n"], 1e-12)
    s = pmb.sweep(fam, theta0_deg=(12, 20, 4), beta0_deg=(4, 8, 4), params={"k": -20.0})
    assert s.cot.shape == (3, 2)


def test_a_bad_declaration_is_a_value_error_with_diagnostics():
    with pytest.raises(ValueError) as e:
        pmb.Family("pub Broken { path: y = a*x^2 + q, unknowns: a, fit: position, }")
    assert "error:" in str(e.value) and "-->" in str(e.value)
    with pytest.raises(TypeError):
        pmb.Family(42)


def test_a_declaration_text_over_the_cli_cap_is_a_value_error():
    # The family file's cap (1 MiB), the same for a text: not parsed, not kept.
    text = "pub Big { path: y = a*x^2 + b, unknowns: a, b, fit: position, velocity }"
    with pytest.raises(ValueError, match="larger than 1048576 bytes"):
        pmb.Family(text + " " * (1 << 20))
    assert pmb.Family(text).name == "big"


def test_a_hostile_declaration_is_a_value_error_not_a_runtime_error():
    with pytest.raises(ValueError, match="exponent too large"):
        pmb.Family("pub H { path: y = a*(((x^1024)^1024)^1024)^1024 + b, unknowns: a, b, fit: position, velocity }")


def test_a_family_named_like_a_built_in_is_labelled_apart_with_a_warning():
    # As `pmb --family-file`: never the built-in's name silently.
    text = "pub TunedQuartic { path: y = a*x^2 + b, unknowns: a, b, fit: position, velocity, }"
    with pytest.warns(UserWarning, match="like the built-in family"):
        fam = pmb.Family(text)
    assert fam.name == "tuned-quartic-declared"
    mine = pmb.gait(fam, theta0_deg=17.83)
    builtin = pmb.gait("tuned-quartic", theta0_deg=17.83)
    assert mine.family == "tuned-quartic-declared" and builtin.family == "tuned-quartic"
    # The built-in is the acceleration-fitted quartic (no force at touch-down); the
    # declaration is a quadratic (about 1028 N there).
    assert abs(builtin.start_force_n) < 1e-6 and mine.start_force_n > 1000.0


@pytest.mark.parametrize(
    "kwargs, flags",
    [
        ({"vz": 0.2, "foot_azimuth_deg": 10.0}, ["--vz", "0.2", "--foot-azimuth-deg", "10"]),
        ({"vz": -0.1, "periodic_3d": True}, ["--vz", "-0.1", "--periodic-3d"]),
    ],
)
def test_a_3d_gait_matches_the_cli(cli, kwargs, flags):
    g = pmb.gait("tuned-quartic", **kwargs)
    assert_close(g.to_dict(), cli.ok("gait", "--family", "tuned-quartic", *flags))
    s = g.series()
    assert set(pmb.SPACE_SERIES_COLUMNS) <= set(s)
    # The leg force is along the leg: F z / r is the lateral component.
    r = np.sqrt(s["x_m"] ** 2 + s["y_m"] ** 2 + s["z_m"] ** 2)
    np.testing.assert_allclose(s["fz_n"] * r, s["force_n"] * s["z_m"], atol=1e-7)
    if kwargs.get("periodic_3d"):
        assert abs(g.takeoff_vz_mps + kwargs["vz"]) < 1e-9


def test_3d_refusals_are_value_errors():
    with pytest.raises(ValueError, match="does not plan in 3D"):
        pmb.gait("slip", vz=0.1)
    with pytest.raises(ValueError, match="--vz|vz"):
        pmb.gait("tuned-quartic", periodic_3d=True)
