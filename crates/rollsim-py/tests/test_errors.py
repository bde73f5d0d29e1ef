"""Every scenario error reaches Python as `ScenarioError` with the CLI's message."""

from __future__ import annotations

import pytest

import rollsim
from conftest import SCENARIOS, cli_error

VEHICLE = '[vehicle]\npreset = "truck"\n'

# Each a whole scenario file that the core rejects, one per kind of check.
BAD = {
    "syntax": VEHICLE + "[road\nlength = 5\n",
    "unknown_key": VEHICLE + "mass = 1000.0\n",
    "wrong_type": VEHICLE + '[initial]\nspeed_kmh = "fast"\n',
    "negative_mass": VEHICLE.replace("truck", "truck") + "m2 = -5.0\n",
    "roll_unstable": '[vehicle]\npreset = "truck-high-cg"\nc_phi = 2.0e5\n',
    "missing_profile_file": VEHICLE + '[driver]\nkind = "profile"\nfile = "nowhere.csv"\n',
    "nan": VEHICLE + "h = nan\n",
    "infinite": VEHICLE + "[road]\nlength = inf\n",
    "unknown_preset": '[vehicle]\npreset = "bus"\n',
    "unknown_driver": VEHICLE + '[driver]\nkind = "robot"\n',
    "unknown_controller": VEHICLE + '[controller]\nkind = "magic"\n',
    "dt_range": VEHICLE + "[sim]\ndt = 0.5\n",
    "lane": VEHICLE + "[initial]\nlane = 5\n",
    "epsilon_range": VEHICLE + '[controller]\nkind = "rac-discrete"\nepsilon = 1.5\n',
    "theorem2": '[vehicle]\npreset = "truck-high-cg"\n[controller]\nkind = "rac-discrete"\nepsilon = "theorem2"\n',
    "robust_box": VEHICLE + '[controller]\nkind = "rac-predictive"\nrobust_box = 0.7\n',
    "speed": VEHICLE + "[initial]\nspeed_kmh = 300.0\n",
    "profile_points": VEHICLE + '[driver]\nkind = "profile"\npoints = [[1.0, 0.0], [0.5, 10.0]]\n',
}


def _load_error(path) -> rollsim.ScenarioError:
    with pytest.raises(rollsim.ScenarioError) as info:
        rollsim.Scenario.load(path)
    return info.value


def _run_error(path) -> rollsim.ScenarioError:
    """The error of loading and building (some checks, e.g. Theorem 2's ε, need the model)."""
    with pytest.raises(rollsim.ScenarioError) as info:
        rollsim.run(path)
    return info.value


@pytest.mark.parametrize("case", sorted(BAD))
def test_scenario_error_has_the_cli_message(case, cli, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BAD[case])
    expected = cli_error(cli, path)
    err = _run_error(path)
    assert str(err) == expected
    assert isinstance(err, ValueError)
    assert err.file == str(path)
    # The parts add up to the message.
    where = err.file + (f":{err.line}" if err.line is not None else "")
    where += f":{err.column}" if err.column is not None else ""
    field = f"`{err.field}`: " if err.field is not None else ""
    assert str(err) == f"{where}: {field}{err.message}"
    # Loading alone fails the same way, except where only building can tell.
    if case != "theorem2":
        assert str(_load_error(path)) == expected
    else:
        rollsim.Scenario.load(path)
        with pytest.raises(rollsim.ScenarioError):
            rollsim.Simulation(path)


def test_missing_file(cli, tmp_path):
    path = tmp_path / "nowhere.toml"
    expected = cli_error(cli, path)
    err = _load_error(path)
    assert str(err) == expected and err.line is None and err.field is None


def test_error_fields_located():
    import tempfile, pathlib

    with tempfile.TemporaryDirectory() as d:
        p = pathlib.Path(d) / "bad.toml"
        p.write_text(VEHICLE + "m2 = -5.0\n")
        err = _load_error(p)
    assert (err.line, err.column, err.field) == (3, 6, "vehicle.m2")
    assert err.message == "-5 is not allowed: must be > 0"


@pytest.mark.parametrize(
    "key,value,text",
    [
        ("vehicle.m2", -5.0, "m2 = -5.0"),
        ("vehicle.mass", 1000.0, "mass = 1000.0"),
        ("initial.speed_kmh", "fast", 'speed_kmh = "fast"'),
        ("vehicle.h", float("nan"), "h = nan"),
        ("controller.epsilon", 1.5, "epsilon = 1.5"),
        ("sim.dt", 0.5, "dt = 0.5"),
    ],
)
def test_set_is_validated_like_the_file(key, value, text, tmp_path):
    """An override fails with the field and message of the same value written in the file."""
    import re

    section, name = key.split(".")
    base = (SCENARIOS / "pylon_course_rac_discrete.toml").read_text()
    line = re.compile(rf"^{name} = .*$", re.M)
    start = base.find(f"[{section}]\n")
    if start < 0:
        edited = base + f"\n[{section}]\n{text}\n"
    else:
        end = base.find("\n[", start + 1)
        end = len(base) if end < 0 else end
        body = base[start:end]
        body = line.sub(text, body) if line.search(body) else body.replace(f"[{section}]\n", f"[{section}]\n{text}\n")
        edited = base[:start] + body + base[end:]
    path = tmp_path / "pylon_course_rac_discrete.toml"
    path.write_text(edited)
    ref = _load_error(path)
    sc = rollsim.Scenario.load(SCENARIOS / "pylon_course_rac_discrete.toml")
    before = sc.text
    with pytest.raises(rollsim.ScenarioError) as info:
        sc.set(key, value)
    err = info.value
    assert (err.field, err.message) == (ref.field, ref.message)
    assert err.file == str(SCENARIOS / "pylon_course_rac_discrete.toml")
    assert sc.text == before  # unchanged after a failed override
    with pytest.raises(rollsim.ScenarioError):
        rollsim.run(SCENARIOS / "pylon_course_rac_discrete.toml", **{key.replace(".", "__"): value})


@pytest.mark.parametrize(
    "text,field,kind",
    [
        (VEHICLE + '[controller]\nkind = "none"\nepsilon = 0.1\n', "controller.epsilon", "not-applicable"),
        (VEHICLE + "[controller]\nepsilon = 0.1\n", "controller.kind", "parse"),
        (VEHICLE + '[controller]\nkind = "rac-discrete"\nepsilon = "x"\n', "controller.epsilon", "parse"),
        (VEHICLE + "[road]\nlane_width = 1e-9\n", "road.lane_width", "value"),
        (VEHICLE + '[road]\nlanes = 1\n[pylons]\nlayout = "alternating"\n', "road.lanes", "conflict"),
        (VEHICLE + '[pylons]\nlayout = "points"\npoints = [[-50.0, 0.0]]\n', "pylons.points", "value"),
        ('name = "../../x"\n' + VEHICLE, "name", "value"),
        ("[road]\nlength = 5.0\n", "vehicle", "missing"),
    ],
)
def test_every_class_is_refused_with_its_kind(text, field, kind, cli, tmp_path):
    """The classes of issue 20 reach Python as the CLI reports them, with the error's kind."""
    path = tmp_path / "bad.toml"
    path.write_text(text)
    err = _load_error(path)
    assert str(err) == cli_error(cli, path)
    assert (err.field, err.kind) == (field, kind), str(err)


def test_the_start_is_a_lane_or_a_y(tmp_path):
    """Setting `initial.y` replaces the file's `lane` (as the CLI's --set); both in a file are a conflict."""
    by_y = rollsim.Scenario.load(SCENARIOS / "pylon_course.toml")
    by_y.set("initial.y", 1.875)
    by_y.set("end.t_max", 1.0)
    by_lane = rollsim.Scenario.load(SCENARIOS / "pylon_course.toml")
    by_lane.set("initial.lane", 1)
    by_lane.set("end.t_max", 1.0)
    assert rollsim.run(by_y).telemetry_csv() == rollsim.run(by_lane).telemetry_csv()
    path = tmp_path / "both.toml"
    path.write_text(VEHICLE + "[initial]\nlane = 0\ny = 1.0\n")
    with pytest.raises(rollsim.ScenarioError) as info:
        rollsim.Scenario.load(path)
    assert (info.value.field, info.value.kind) == ("initial.y", "conflict")


def test_the_load_is_a_preset_or_a_payload(tmp_path):
    """`set("load.preset", …)` replaces the file's payload keys and vice versa (the core's rule, as the CLI's --set)."""
    path = tmp_path / "laden.toml"
    path.write_text(
        (SCENARIOS / "pylon_course.toml").read_text() + "\n[load]\npayload_kg = 3000.0\npayload_h = 2.5\n"
    )
    sc = rollsim.Scenario.load(path)
    sc.set("load.preset", "top-heavy")
    sc.set("end.t_max", 1.0)
    ref = rollsim.Scenario.load(SCENARIOS / "pylon_course.toml")
    ref.set("load.preset", "top-heavy")
    ref.set("end.t_max", 1.0)
    assert rollsim.run(sc).telemetry_csv() == rollsim.run(ref).telemetry_csv()
    with pytest.raises(rollsim.ScenarioError) as info:
        sc.set("load.payload_kg", 0.0)  # drops the preset: payload_h is missing
    assert info.value.field == "load.payload_h", str(info.value)
    assert rollsim.run(sc).telemetry_csv() == rollsim.run(ref).telemetry_csv()  # unchanged


def test_a_new_controller_kind_starts_from_its_defaults():
    """`set("controller.kind", …)` is the CLI's --controller: no key of the old kind stays."""
    sc = rollsim.Scenario.load(SCENARIOS / "pylon_course_rac_discrete.toml")
    sc.set("controller.kind", "rac-backup")
    assert sc.controller_kind == "rac-backup"
    with pytest.raises(rollsim.ScenarioError) as info:
        sc.set("controller.kind", "bogus")
    assert info.value.field == "controller.kind" and info.value.kind == "value"
    plain = rollsim.Scenario.load(SCENARIOS / "pylon_course.toml")
    with pytest.raises(rollsim.ScenarioError) as info:
        plain.set("controller.epsilon", 0.3)
    assert info.value.kind == "not-applicable"
