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


def _brake_from(t_on: float, share: float, angle=None):
    """A controller that returns `(angle, share)` from `t_on` [s] on, `None` before."""

    def controller(state, delta_drv):
        return (angle, share) if state.t >= t_on - 1e-9 else None

    return controller


def test_a_tuple_returning_controller_brakes():
    """`(None, share)`: the driver steers, the brakes get the share (telemetry `brake_rac`,
    applied at once by the ideal brakes), the drive is derated and the truck slows;
    a plain `None` before brakes nothing."""
    path = SCENARIOS / "pylon_course.toml"  # [vehicle] longitudinal: the default "cruise"
    sim = rollsim.Simulation(path, controller=_brake_from(1.0, 0.4))
    ref = rollsim.Simulation(path)
    sim.step(steps=3000)
    ref.step(steps=3000)
    tel, base = sim.telemetry(), ref.telemetry()
    before, after = tel["t"] < 1.0, tel["t"] > 1.0
    assert (tel["brake_rac"][before] == 0.0).all() and (tel["derate"][before] == 0.0).all()
    assert (tel["brake_rac"][after] == 0.4).all() and (tel["derate"][after] == 1.0).all()
    assert (tel["brake"][after] == 0.4).all() and (tel["throttle"][after] == 0.0).all()
    assert (tel["brake_force_front"][after] > 0.0).all()
    assert (tel["mode"] == 0).all() and (tel["delta_cmd"] == tel["delta_drv"]).all()
    # The same drive as without the controller until it brakes.
    k = int(before.sum())
    assert (tel["v"][:k] == base["v"][:k]).all()
    # 2 s at 0.4 of a full application (0.4 · 6 m/s²) with the running resistance
    # and no drive: 5.2 m/s lost; the cruise control alone holds the speed.
    v0, v_end, v_ref = tel["v"][k], tel["v"][-1], base["v"][-1]
    assert abs(v_ref - v0) < 0.01 and 4.8 < v0 - v_end < 5.8, (v0, v_end, v_ref)
    snap = sim.snapshot()
    assert snap["brake"] == 0.4 and snap["brake_rac"] == 0.4 and snap["derate"] == 1.0
    assert snap["brake_force_front"] == tel["brake_force_front"][-1] > 0.0
    assert snap["brake_force_rear"] == tel["brake_force_rear"][-1] > 0.0


def test_a_tuple_brake_is_clipped_and_steers_like_a_float():
    path = SCENARIOS / "pylon_course.toml"
    # (angle, 0) is the float angle: no braking, the same telemetry byte for byte.
    as_float = rollsim.run(path, controller=lambda s, d: 0.0).telemetry_csv()
    assert rollsim.run(path, controller=lambda s, d: (0.0, 0.0)).telemetry_csv() == as_float
    assert rollsim.run(path, controller=lambda s, d: (0.0, -0.3)).telemetry_csv() == as_float
    sim = rollsim.Simulation(path, controller=_brake_from(0.0, 1.7, angle=0.0))
    sim.step(steps=100)
    tel = sim.telemetry()
    assert (tel["brake_rac"][1:] == 1.0).all() and (tel["delta_cmd"] == 0.0).all()
    assert (tel["mode"] == 1).all()


def test_brake_requests_go_through_the_scenarios_brakes():
    """Air brakes (fmvss136_j_turn.toml) apply the demanded share late; with
    `longitudinal = "held"` the speed is held whatever the brakes ask."""
    sim = rollsim.Simulation(SCENARIOS / "fmvss136_j_turn.toml", controller=_brake_from(1.0, 1.0))
    sim.step(steps=1500)
    tel = sim.telemetry()
    on = tel["brake_rac"] > 0.0
    assert (tel["brake_rac"][on] == 1.0).all() and on.sum() > 400
    first = int(on.argmax())
    assert tel["brake"][first] < 0.05 and 0.0 < tel["brake"][-1] <= 1.0
    assert tel["brake"][-1] > tel["brake"][first]
    held = rollsim.Scenario.load(SCENARIOS / "pylon_course.toml").replace(
        vehicle__longitudinal="held"
    )
    sim = rollsim.Simulation(held, controller=_brake_from(0.5, 1.0))
    sim.step(steps=2000)
    tel = sim.telemetry()
    assert tel["brake_rac"][-1] == 1.0 and (tel["v"] == tel["v"][0]).all()


@pytest.mark.parametrize(
    "ret, error, message",
    [
        ((0.1,), TypeError, r"returned a tuple of 1 items, \(0.1,\): expected a float"),
        ((0.1, 0.2, 0.3), TypeError, "a tuple of 3 items"),
        ((0.1, "hard"), TypeError, r"its brake 'hard' is not a float; expected a float"),
        (("left", 0.1), TypeError, r"returned \('left', 0.1\): expected a float"),
        ([0.1, 0.2], TypeError, r"returned \[0.1, 0.2\]: expected a float .* or a tuple"),
        (
            (0.1, float("nan")),
            ValueError,
            r"returned \(0.1, nan\) at t = 0 s: its brake nan must be finite",
        ),
        ((None, float("inf")), ValueError, r"\(None, inf\) .* its brake inf must be finite"),
        ((float("nan"), 0.5), ValueError, "the command must be finite"),
    ],
)
def test_bad_tuple_returns_are_refused(ret, error, message):
    with pytest.raises(error, match=message):
        rollsim.run(SCENARIOS / "pylon_course.toml", controller=lambda s, d: ret)
