"""Controllers written in Python: the discrete RAC equals the built-in one, exceptions surface."""

from __future__ import annotations

import sys

import pytest

import rollsim
from conftest import REPO, SCENARIOS, without_wall_time

sys.path.insert(0, str(REPO / "examples" / "python"))
from python_rac import DiscreteRac  # noqa: E402


def test_python_rac_equals_builtin_rac_discrete_on_the_pylon_course(cli_run):
    path = SCENARIOS / "pylon_course_rac_discrete.toml"
    ref = cli_run(path)
    sc = rollsim.Scenario.load(path)
    rac = DiscreteRac(sc.nominal_model(), epsilon=0.1)
    rac.epsilon = 0.1
    run = rollsim.run(sc, controller=rac)
    # The Python controller takes the scenario's controller slot.
    assert without_wall_time(run.summary) == without_wall_time(ref.summary)
    assert run.telemetry_csv() == ref.csv
    s = run.summary
    assert s["controller"] == "rac-discrete" and s["override_episodes"] == 3 and not s["wheel_lift"]
    assert s["controller_stats"]["samples"] == ref.summary["controller_stats"]["samples"] > 0


def test_python_rac_on_a_scenario_without_controller():
    """pylon_course.toml has no controller: the Python one is added; without it the truck lifts."""
    sc = rollsim.Scenario.load(SCENARIOS / "pylon_course.toml")
    calls = []

    class Rac(DiscreteRac):
        epsilon = 0.1

        def __call__(self, state, delta_drv):
            calls.append(state.t)
            return super().__call__(state, delta_drv)

    run = rollsim.run(sc, controller=Rac(sc.nominal_model()))
    assert not run.summary["wheel_lift"] and rollsim.run(sc).summary["wheel_lift"]
    assert len(calls) == run.summary["controller_stats"]["samples"]
    assert calls[:3] == pytest.approx([0.0, 0.01, 0.02])
    ref = rollsim.run(sc, controller__kind="rac-discrete").summary
    assert without_wall_time(run.summary) == without_wall_time(ref)


def test_python_rac_equals_builtin_on_adversarial_drives():
    for drive in rollsim.adversarial_suite(8, seed=3):
        rac = DiscreteRac(drive.nominal_model(), epsilon=0.2)
        rac.epsilon = 0.2
        py = rollsim.run(drive, controller=rac)
        builtin = rollsim.run(drive, controller={"kind": "rac-discrete", "epsilon": 0.2})
        assert without_wall_time(py.summary) == without_wall_time(builtin.summary)
        assert py.telemetry_csv() == builtin.telemetry_csv()


class Boom(Exception):
    pass


def test_exception_in_controller_becomes_a_python_exception():
    def controller(state, delta_drv):
        if state.t >= 0.5:
            raise Boom(f"at {state.t:.2f}")
        return None

    with pytest.raises(Boom, match="at 0.50"):
        rollsim.run(SCENARIOS / "pylon_course.toml", controller=controller)
    sim = rollsim.Simulation(SCENARIOS / "pylon_course.toml", controller=controller)
    sim.step(steps=400)
    with pytest.raises(Boom):
        sim.step(steps=1000)
    # The stepping stopped right after the failing sample.
    assert sim.steps == 501
    with pytest.raises(Boom):  # still raising at the next sample
        sim.step(steps=20)


def test_bad_controller_returns_and_arguments():
    with pytest.raises(TypeError, match="expected a float"):
        rollsim.run(SCENARIOS / "pylon_course.toml", controller=lambda s, d: "left")
    with pytest.raises(ValueError, match="must be finite"):
        rollsim.run(SCENARIOS / "pylon_course.toml", controller=lambda s, d: float("nan"))
    with pytest.raises(TypeError, match="callable"):
        rollsim.Simulation(SCENARIOS / "pylon_course.toml", controller=42)
    with pytest.raises(ValueError, match="sample_period"):
        rollsim.Simulation(SCENARIOS / "pylon_course.toml", controller=lambda s, d: None, sample_period=0.0)


def test_controller_overrides_and_sample_period():
    seen = []

    def hold_straight(state, delta_drv):
        seen.append(delta_drv)
        return 0.0

    sim = rollsim.Simulation(SCENARIOS / "pylon_course.toml", controller=hold_straight, sample_period=0.005)
    assert sim.steps_per_sample == 5
    sim.step(steps=20_000)
    s = sim.summary()
    assert s["controller"] == "python" and s["epsilon"] is None
    assert s["override_fraction"] == 1.0
    assert max(abs(x) for x in seen) > 0.01  # the driver did steer
    tel = sim.telemetry()
    assert (tel["delta_cmd"] == 0.0).all() and (tel["mode"] == 1).all()


def test_controller_cannot_reenter_its_simulation():
    holder = {}

    def peek(state, delta_drv):
        holder["sim"].state  # noqa: B018
        return None

    sim = rollsim.Simulation(SCENARIOS / "pylon_course.toml", controller=peek)
    holder["sim"] = sim
    with pytest.raises(RuntimeError, match="stepping"):
        sim.step()
