"""The native vector environment: Gymnasium's registry, episodes identical to single environments, autoreset."""

from __future__ import annotations

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import rollsim  # noqa: E402
from rollsim.gym import RolloverAvoidance, RolloverAvoidanceVector  # noqa: E402


def _drive(env, steps: int, n: int, n_act: int, seed: int, act_seed: int = 0, angle_first=None):
    """Resets with `seed`, then `steps` steps of seeded random actions; all outputs.
    `angle_first` (default: one entry per action): the first entry is an angle, scaled
    by 0.3 (as with "angle" and "steer+brake"; with "steer+brake" the second entry, the
    brake, is uniform in [−1, 1]: half the steps brake, the others are clipped to 0)."""
    if angle_first is None:
        angle_first = n_act == 1
    rng = np.random.default_rng(act_seed)
    obs, info = env.reset(seed=seed)
    out = [(obs.copy(), info)]
    for _ in range(steps):
        a = rng.uniform(-1.0, 1.0, size=(n, n_act)).astype(np.float32)
        if angle_first:
            a[:, 0] *= 0.3  # some episodes end at a lift, most at the end of the drive
        o, r, te, tr, inf = env.step(a)
        out.append((o.copy(), r.copy(), te.copy(), tr.copy(), inf))
    return out


def _assert_same(native, reference):
    ends = 0
    for k, (a, b) in enumerate(zip(native, reference, strict=True)):
        for x, y in zip(a[:-1], b[:-1], strict=True):
            np.testing.assert_array_equal(x, y, err_msg=f"step {k}")
        ia, ib = a[-1], b[-1]
        assert sorted(ia) == sorted(ib), (k, sorted(ia), sorted(ib))
        for key in ia:
            np.testing.assert_array_equal(ia[key], ib[key], err_msg=f"step {k} info {key}")
        if len(a) > 2:
            ends += int(np.sum(a[2] | a[3]))
    return ends


def test_make_vec_returns_the_native_vector():
    env = gymnasium.make_vec(rollsim.ENV_ID, num_envs=3, suite_size=4)
    assert isinstance(env, RolloverAvoidanceVector) and env.num_envs == 3
    env = gymnasium.make_vec(
        rollsim.ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", suite_size=4
    )
    assert isinstance(env, RolloverAvoidanceVector)
    assert env.observation_space.shape == (3, 10) and env.action_space.shape == (3, 1)
    assert env.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    env = gymnasium.make_vec(rollsim.ENV_ID, num_envs=3, suite_size=4, action_type="steer+brake")
    assert env.action_space.shape == (3, 2) and env.action_space.dtype == np.float32
    assert (env.action_space.low == [[-1.0, 0.0]] * 3).all()
    assert (env.action_space.high == 1.0).all()
    assert env.single_action_space == RolloverAvoidance(suite_size=4, action_type="steer+brake").action_space
    sync = gymnasium.make_vec(rollsim.ENV_ID, num_envs=3, vectorization_mode="sync", suite_size=4)
    assert isinstance(sync, gymnasium.vector.SyncVectorEnv)


@pytest.mark.parametrize(
    "action_type, threads, observation",
    [
        ("angle", 2, "state"),
        ("override", 3, "state"),
        ("angle", 1, "state"),
        ("angle", 2, "sensors"),
        ("steer+brake", 2, "state"),
        ("steer+brake", 1, "sensors"),
    ],
)
def test_episodes_equal_single_environments_bit_for_bit(action_type, threads, observation):
    """The same seeds and actions give the same observations, rewards, flags and infos as
    Gymnasium's SyncVectorEnv over RolloverAvoidance, across autoresets (with
    "steer+brake": braking, its penalty and the `brake` info too)."""
    n = 5
    kw = dict(suite_size=12, duration=2.0, action_type=action_type, observation=observation)
    if action_type == "steer+brake":
        kw["brake_penalty"] = 0.5
    native = RolloverAvoidanceVector(num_envs=n, threads=threads, **kw)
    sync = gymnasium.vector.SyncVectorEnv([lambda: RolloverAvoidance(**kw) for _ in range(n)])
    n_act = 1 if action_type == "angle" else 2
    angle_first = action_type != "override"
    a = _drive(native, 700, n, n_act, seed=11, angle_first=angle_first)
    b = _drive(sync, 700, n, n_act, seed=11, angle_first=angle_first)
    ends = _assert_same(a, b)
    assert ends >= 2 * n  # every environment went through at least two episodes
    if action_type == "steer+brake":
        infos = [step[-1] for step in a[1:] if "brake" in step[-1]]  # not when all reset
        brakes = np.concatenate([info["brake"][info["_brake"]] for info in infos])
        assert 0.4 < np.mean(brakes > 0.0) < 0.6 and brakes.max() <= 1.0 and brakes.min() == 0.0
        # Braking slowed the trucks: some observed speeds far below any drive's start.
        v = np.concatenate([step[0][:, 0] for step in a]) if observation == "state" else None
        if v is not None:
            assert v.min() < 0.8 * min(step[0][:, 0].min() for step in a[:1])
    else:
        assert all("brake" not in step[-1] for step in a)


def test_a_scenario_driver_and_seed_lists():
    n = 2
    kw = dict(scenario=rollsim.Scenario.load(
        str(__import__("conftest").SCENARIOS / "pylon_course.toml")))
    native = RolloverAvoidanceVector(num_envs=n, **kw)
    sync = gymnasium.vector.SyncVectorEnv([lambda: RolloverAvoidance(**kw) for _ in range(n)])
    _assert_same(_drive(native, 150, n, 1, seed=4), _drive(sync, 150, n, 1, seed=4))
    o1, _ = native.reset(seed=[7, None])
    assert o1.shape == (2, 10)


def test_reset_mask_resets_only_the_masked_environments():
    env = RolloverAvoidanceVector(num_envs=3, suite_size=8)
    env.reset(seed=0)
    for _ in range(20):
        obs, *_ = env.step(np.zeros((3, 1), np.float32))
    t_before = obs.copy()
    obs, info = env.reset(options={"reset_mask": np.array([False, True, False])})
    np.testing.assert_array_equal(obs[[0, 2]], t_before[[0, 2]])
    assert info["t"][1] == 0.0 and info["t"][0] > 0.19


def test_refusals():
    with pytest.raises(ValueError, match="does not render"):
        RolloverAvoidanceVector(num_envs=2, render_mode="rgb_array")
    with pytest.raises(ValueError, match="num_envs"):
        RolloverAvoidanceVector(num_envs=0)
    with pytest.raises(ValueError, match="action_type"):
        RolloverAvoidanceVector(num_envs=1, action_type="brake")
    with pytest.raises(ValueError, match="brake_penalty=-0.5: must be a finite number ≥ 0"):
        RolloverAvoidanceVector(num_envs=1, action_type="steer+brake", brake_penalty=-0.5)
    drives = rollsim.adversarial_suite(1)
    core_kw = dict(
        sample_period=0.01, angle_max=0.5, authority_scale=0.05, lift_penalty=1.0,
        terminate_on_lift=True, threads=1,
    )
    with pytest.raises(ValueError, match="allowed are 'angle', 'override' and 'steer\\+brake'"):
        rollsim._rollsim._VectorCore(drives, 1, action_type="brake", **core_kw)
    with pytest.raises(ValueError, match="brake_penalty=NaN"):
        rollsim._rollsim._VectorCore(
            drives, 1, action_type="steer+brake", brake_penalty=float("nan"), **core_kw
        )
    env = RolloverAvoidanceVector(num_envs=2, suite_size=2)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros((2, 1), np.float32))
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros((3, 1), np.float32))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.full((2, 1), np.nan, np.float32))
    with pytest.raises(ValueError, match="num_envs=2"):
        env.reset(seed=[1, 2, 3])
