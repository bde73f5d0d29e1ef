"""The Gymnasium environment."""

from __future__ import annotations

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import rollsim  # noqa: E402
from rollsim.gym import OBSERVATION_NAMES, RolloverAvoidance  # noqa: E402
from conftest import SCENARIOS  # noqa: E402


def test_check_env_passes_with_rendering():
    from gymnasium.utils.env_checker import check_env

    check_env(RolloverAvoidance(suite_size=8, render_mode="rgb_array"))
    check_env(RolloverAvoidance(suite_size=8, action_type="override", render_mode="rgb_array"))
    env = gymnasium.make(rollsim.ENV_ID, suite_size=4, render_mode="rgb_array")
    assert isinstance(env.unwrapped, RolloverAvoidance)
    check_env(env.unwrapped)


def test_record_video_writes_an_episode(tmp_path):
    """`gymnasium.wrappers.RecordVideo` over the default install (moviepy writes the MP4)."""
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(
        RolloverAvoidance(render_mode="rgb_array", suite_size=2, duration=1.0),
        str(tmp_path),
        episode_trigger=lambda e: True,
        disable_logger=True,
    )
    env.reset(seed=0)
    steps, done = 0, False
    while not done:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample() * 0.0)
        steps += 1
        done = terminated or truncated
    env.close()
    videos = list(tmp_path.glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000, videos
    assert steps > 10


def test_driver_passthrough_keeps_authority_and_lifts():
    """Passing the driver's command through is full authority, until the adversarial drive lifts a wheel."""
    env = RolloverAvoidance(suite_size=16, action_type="override")
    total, lifted = 0.0, 0
    for drive in range(16):
        obs, info = env.reset(seed=0, options={"drive": drive})
        assert obs.shape == (len(OBSERVATION_NAMES),)
        done = False
        while not done:
            obs, reward, terminated, truncated, info = env.step(np.array([-1.0, 0.0], dtype=np.float32))
            done = terminated or truncated
            if info["lifted"]:
                lifted += 1
                assert reward == 1.0 - env.lift_penalty and terminated
            else:
                assert reward == 1.0
    assert lifted >= 4  # the suite is adversarial


def test_holding_straight_costs_authority():
    env = RolloverAvoidance(scenario=SCENARIOS / "pylon_course.toml")
    obs, _ = env.reset(seed=1)
    rewards = []
    for _ in range(2000):
        obs, r, term, trunc, info = env.step(np.array([0.0], dtype=np.float32))
        rewards.append(r)
        if term or trunc:
            break
    assert min(rewards) < 1.0 and info["delta_cmd"] == 0.0


def test_the_default_install_renders_and_refuses_human():
    assert rollsim.HAS_RENDER, "the default package is built with the renderer"
    with pytest.raises(ValueError):
        RolloverAvoidance(render_mode="human")


def test_simulation_render():
    sim = rollsim.Simulation(SCENARIOS / "pylon_course.toml")
    sim.step(steps=100)
    if not rollsim.HAS_RENDER:
        with pytest.raises(NotImplementedError, match="no off-screen renderer"):
            sim.render()
        return
    frame = sim.render(320, 180, "chase")
    assert frame.shape == (180, 320, 3) and frame.dtype == np.uint8
    assert frame.std() > 10  # not blank
    env = RolloverAvoidance(render_mode="rgb_array", suite_size=2)
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (env.render_height, env.render_width, 3)


def test_sensor_observation_is_what_the_ecu_measures():
    """`observation="sensors"`: the latest IMU sample (the yaw gyro reads r plus its errors),
    zeros before the first arrives, nothing of φ, β or R; check_env passes."""
    from gymnasium.utils.env_checker import check_env
    from rollsim.gym import SENSOR_OBSERVATION_NAMES

    env = RolloverAvoidance(suite_size=4, observation="sensors")
    check_env(env)
    obs, _ = env.reset(seed=2, options={"drive": 1})
    assert obs.shape == (len(SENSOR_OBSERVATION_NAMES),) and not obs.any()
    errors = []
    for _ in range(150):
        obs, *_ = env.step(np.array([0.1], dtype=np.float32))
        m = env._sim.measurement
        if m is None:  # the first sample is still on the CAN bus
            assert not obs.any()
            continue
        assert list(obs) == [m[k] for k in SENSOR_OBSERVATION_NAMES]
        errors.append(obs[0] - env._sim.state.r)
    assert len(errors) >= 148
    # 0.2 °/s noise, an offset within ±3.5 °/s and 10 ms of delay: close to r, never equal.
    errors = np.degrees(errors)
    assert 0 < np.abs(errors).min() and np.abs(errors).max() < 6.0
    with pytest.raises(ValueError, match="observation"):
        RolloverAvoidance(observation="truth")


def _follow_the_driver(env, brake: float, steps: int, drive: int = 0):
    """`steps` steps on `drive` of an agent that commands the driver's angle and `brake`:
    the rewards, the infos, and the observations at the start and at the end."""
    obs, _ = env.reset(seed=0, options={"drive": drive})
    first = obs
    rewards, infos = [], []
    for _ in range(steps):
        action = np.array([obs[-1] / env.angle_max, brake], dtype=np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        infos.append(info)
        assert not (terminated or truncated)
    return np.array(rewards), infos, first, obs


def test_steer_and_brake_spaces_and_check_env():
    from gymnasium.utils.env_checker import check_env

    env = RolloverAvoidance(suite_size=4, action_type="steer+brake")
    space = env.action_space
    assert space.shape == (2,) and space.dtype == np.float32
    assert list(space.low) == [-1.0, 0.0] and list(space.high) == [1.0, 1.0]
    assert env.observation_space.shape == (len(OBSERVATION_NAMES),) and OBSERVATION_NAMES[0] == "v"
    check_env(env)
    _, info = env.reset(seed=0)
    assert "brake" not in info  # a step's info
    *_, info = env.step(np.array([0.0, 0.25], np.float32))
    assert info["brake"] == 0.25
    for action_type in ("angle", "override"):
        env = RolloverAvoidance(suite_size=2, action_type=action_type)
        env.reset(seed=0)
        assert "brake" not in env.step(env.action_space.sample() * 0)[-1]


def test_an_agent_that_brakes_fully_loses_speed():
    """The adversarial drives keep `[vehicle] longitudinal = "cruise"`: following the
    driver with the brake at 1 for 1.5 s (the ideal brakes: up to 6 m/s², the drive
    derated) loses 7.9 m/s (14.5 → 6.6 m/s); with the brake at 0 (or below, clipped) the cruise
    control holds the speed, and a brake above 1 is a full application."""
    env = RolloverAvoidance(suite_size=8, action_type="steer+brake", terminate_on_lift=False)
    steps = 150
    r0, i0, start, o0 = _follow_the_driver(env, 0.0, steps)
    r1, i1, _, o1 = _follow_the_driver(env, 1.0, steps)
    snap = env._sim.snapshot()
    assert snap["brake"] == 1.0 and snap["throttle"] == 0.0
    assert [i["brake"] for i in i1] == [1.0] * steps and [i["brake"] for i in i0] == [0.0] * steps
    assert abs(o0[0] - start[0]) < 0.5, (start[0], o0[0])
    lost = o0[0] - o1[0]
    assert 7.5 < lost < 10.0, (o0[0], o1[0])
    # Clipping: -0.5 is no braking, 1.7 a full application (bit for bit).
    rn, _, _, on = _follow_the_driver(env, -0.5, steps)
    assert (on == o0).all() and (rn == r0).all()
    r2, i2, _, o2 = _follow_the_driver(env, 1.7, steps)
    assert (o2 == o1).all() and (r2 == r1).all() and i2[-1]["brake"] == 1.0


def test_brake_penalty_is_subtracted_per_step_and_validated():
    kw = dict(suite_size=8, action_type="steer+brake", terminate_on_lift=False)
    free, _, _, o_free = _follow_the_driver(RolloverAvoidance(**kw), 0.25, 100)
    paid, _, _, o_paid = _follow_the_driver(RolloverAvoidance(brake_penalty=2.0, **kw), 0.25, 100)
    assert (o_free == o_paid).all()
    np.testing.assert_allclose(free - paid, 0.5, rtol=0, atol=1e-12)
    assert RolloverAvoidance(suite_size=2).brake_penalty == 0.0
    for bad in (-1.0, float("nan"), float("inf"), "high"):
        with pytest.raises(ValueError, match="brake_penalty=.*must be a finite number ≥ 0"):
            RolloverAvoidance(suite_size=2, action_type="steer+brake", brake_penalty=bad)
    with pytest.raises(ValueError, match="'angle', 'override' and 'steer\\+brake'"):
        RolloverAvoidance(suite_size=2, action_type="brake")
    with pytest.raises(ValueError, match="only action_type='steer\\+brake' brakes"):
        RolloverAvoidance(suite_size=2, action_type="angle", brake_penalty=1.0)


def test_a_nan_brake_is_refused():
    env = RolloverAvoidance(suite_size=2, action_type="steer+brake")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="its brake nan must be finite"):
        env.step(np.array([0.0, np.nan], np.float32))
