"""Gymnasium environment: keep the truck's wheels on the ground, and the driver in charge.

:class:`RolloverAvoidance` (registered as ``rollsim/RolloverAvoidance-v0``)
puts the agent where the rollover avoidance controller sits, between the
driver and the steer-by-wire actuator. Every step is one controller sample
(10 ms): the agent sees the vehicle state and the driver's road-wheel command
and decides the command sent to the actuator.

* Driver: a drive of the seeded adversarial suite (open-loop steering built to
  lift the wheels, with plant parameter errors), picked at every reset from
  the environment's RNG, or the scripted driver of a scenario file
  (``scenario="scenarios/pylon_course.toml"``).
* Observation (float64, 10): ``v`` [m/s], ``beta`` [rad], ``r`` [rad/s],
  ``phi`` [rad], ``phi_dot`` [rad/s], ``delta_wheel`` (ξ1) [rad], ``xi2``
  [rad/s], ``xi3`` [rad/s²], ``R`` (rollover coefficient, eq. 3),
  ``delta_drv`` (driver's road-wheel command of the last physics step) [rad].
* Action (float32): ``action_type="angle"``: one value in [−1, 1], the
  road-wheel command as a fraction of the actuator's angle limit ξ1,max;
  ``action_type="override"``: ``[flag, angle]``, flag > 0 overrides the driver
  with ``angle`` · ξ1,max, otherwise the driver's command passes;
  ``action_type="steer+brake"``: ``[angle, brake]`` (low ``[−1, 0]``, high
  ``[1, 1]``), ``angle`` as with ``"angle"`` and ``brake`` the controller's
  brake demand as a share of a full application (clipped to [0, 1]; combined
  with the driver's pedal by select-high and applied through the scenario's
  ``[brakes]``, ideal brakes for the adversarial drives). While ``brake`` > 0
  the drive is derated fully (no drive force, as ``rsc-brake`` by default),
  and a braking agent cancels the cruise speed the drive would return to.
  The adversarial drives run ``[vehicle] longitudinal = "cruise"`` (as the
  core builds them), so braking slows the truck (its speed ``v`` is in the
  observation); a scenario file with ``longitudinal = "held"`` holds the
  speed and the brakes do nothing.
* Reward per step: ``1 − min(1, |δ_cmd − δ_drv| / authority_scale)`` (driver
  authority kept) minus ``lift_penalty`` at a wheel lift, minus
  ``brake_penalty`` · ``brake`` with ``"steer+brake"`` (default 0: braking is
  free). An episode ends (terminated) at a wheel lift (``terminate_on_lift``)
  or a rollover, and is truncated at the end of the drive.
* Info: ``drive``, ``scenario``, ``t``; after a step also ``delta_cmd``,
  ``delta_drv`` [rad], ``lifted`` and, with ``"steer+brake"``, ``brake`` (the
  brake demand share applied this step, after clipping).
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

import gymnasium
import numpy as np
from gymnasium import spaces

import rollsim

OBSERVATION_NAMES = (
    "v",
    "beta",
    "r",
    "phi",
    "phi_dot",
    "delta_wheel",
    "xi2",
    "xi3",
    "R",
    "delta_drv",
)
"""The observation vector's entries, in order (``observation="state"``)."""

SENSOR_OBSERVATION_NAMES = (
    "yaw_rate",
    "roll_rate",
    "a_y",
    "a_x",
    "steering_wheel",
    "delta_wheel",
    "wheel_speed_fl",
    "wheel_speed_fr",
    "wheel_speed_rl",
    "wheel_speed_rr",
)
"""The entries of ``observation="sensors"``: the latest measurement that reached the
ECU (``sensors.csv``'s channels, SI units and radians; zeros before the first)."""


ACTION_TYPES = ("angle", "override", "steer+brake")
"""The allowed ``action_type`` values (see the module docstring)."""


def _check_arguments(action_type: str, observation: str, brake_penalty: float) -> float:
    """Refuses unknown action types and observations and a bad ``brake_penalty``;
    returns ``brake_penalty`` as a float."""
    if action_type not in ACTION_TYPES:
        raise ValueError(
            f"action_type={action_type!r}: allowed are 'angle', 'override' and 'steer+brake'"
        )
    if observation not in ("state", "sensors"):
        raise ValueError(f"observation={observation!r}: allowed are 'state' and 'sensors'")
    try:
        penalty = float(brake_penalty)
    except (TypeError, ValueError):
        raise ValueError(f"brake_penalty={brake_penalty!r}: must be a finite number ≥ 0") from None
    if not (np.isfinite(penalty) and penalty >= 0.0):
        raise ValueError(f"brake_penalty={brake_penalty!r}: must be a finite number ≥ 0")
    if penalty > 0.0 and action_type != "steer+brake":
        raise ValueError(
            f"brake_penalty={brake_penalty!r} with action_type={action_type!r}: only "
            "action_type='steer+brake' brakes (leave brake_penalty at 0)"
        )
    return penalty


def _brake_share(brake: float) -> float:
    """The brake demand share of an action's ``brake`` clipped to [0, 1] (≤ 0, −0
    included: 0), as the core's Python controller and the vector environment clip it."""
    return min(brake, 1.0) if brake > 0.0 else 0.0


def _with_sensors(drives: Sequence[rollsim.Scenario]) -> list[rollsim.Scenario]:
    """The drives with ``[sensors] kind = "imu"`` (their own sensor keys kept; a drive
    without a ``[sensors]`` section gets seed i, its index)."""
    out = []
    for i, d in enumerate(drives):
        if "[sensors]" in d.text:
            out.append(d.replace(sensors__kind="imu"))
        else:
            out.append(d.replace(sensors__kind="imu", sensors__seed=i))
    return out


def _drives(
    scenario: Union[None, str, rollsim.Scenario],
    suite_size: int,
    suite_seed: int,
    error_box: float,
    duration: float,
) -> Sequence[rollsim.Scenario]:
    """The drives an episode picks from: the adversarial suite, or the one scenario."""
    if scenario is None:
        return rollsim.adversarial_suite(
            suite_size, suite_seed, error_box=error_box, duration=duration
        )
    if isinstance(scenario, rollsim.Scenario):
        return [scenario]
    return [rollsim.Scenario.load(scenario)]


def _spaces(action_type: str) -> tuple[spaces.Box, spaces.Box]:
    """One environment's observation and action spaces."""
    observation = spaces.Box(-np.inf, np.inf, shape=(len(OBSERVATION_NAMES),), dtype=np.float64)
    if action_type == "steer+brake":
        low, high = np.array([-1.0, 0.0], np.float32), np.array([1.0, 1.0], np.float32)
        return observation, spaces.Box(low, high, dtype=np.float32)
    n_act = 1 if action_type == "angle" else 2
    return observation, spaces.Box(-1.0, 1.0, shape=(n_act,), dtype=np.float32)


class _AgentController:
    """The agent in the controller slot: returns the command the agent chose (an
    angle, None, or ``(angle, brake)`` with ``"steer+brake"``)."""

    name = "agent"
    epsilon = None

    def __init__(self, sample_period: float) -> None:
        self.sample_period = sample_period
        self.command: Union[None, float, tuple[float, float]] = None

    def __call__(
        self, state: rollsim.State, delta_drv: float
    ) -> Union[None, float, tuple[float, float]]:
        return self.command


class RolloverAvoidance(gymnasium.Env):
    """Rollover avoidance as a Gymnasium environment (see the module docstring).

    Args:
        render_mode: ``None`` or ``"rgb_array"`` (the default package renders
            off screen: a Vulkan/GL adapter or Mesa lavapipe; ``rollsim.HAS_RENDER``).
        scenario: a scenario (path or :class:`rollsim.Scenario`) whose scripted
            driver steers; ``None`` uses the adversarial suite.
        suite_size: number of adversarial drives to pick from.
        suite_seed: seed of the adversarial suite (the episode's drive is
            picked with the environment's own RNG, seeded by ``reset(seed=)``).
        error_box: plant parameter errors of the suite (relative).
        duration: length of an adversarial drive [s].
        action_type: ``"angle"``, ``"override"`` or ``"steer+brake"`` (:data:`ACTION_TYPES`).
        sample_period: controller sample period [s] (one environment step).
        authority_scale: |δ_cmd − δ_drv| [rad] at which a step's authority reward reaches 0.
        lift_penalty: penalty of a wheel lift.
        brake_penalty: subtracted from a step's reward times its brake demand share
            (``"steer+brake"``; ≥ 0, default 0; no effect with the other action types).
        terminate_on_lift: end the episode at the first wheel lift.
        observation: ``"state"`` (:data:`OBSERVATION_NAMES`: the true state, R and
            the driver's command) or ``"sensors"`` (:data:`SENSOR_OBSERVATION_NAMES`:
            only what the truck's ECU measures, the latest sample of the
            ``[sensors] kind = "imu"`` model, which the drives get if they have none;
            no φ, β, R or wheel loads). The reward is computed from the truth either way.
            With ``"steer+brake"`` the observation is the same (the speed ``v`` is its
            first entry with ``"state"``; ``"sensors"`` has the wheel speeds and ``a_x``).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        render_mode: Optional[str] = None,
        scenario: Union[None, str, rollsim.Scenario] = None,
        suite_size: int = 64,
        suite_seed: int = 1,
        error_box: float = 0.1,
        duration: float = 5.0,
        action_type: str = "angle",
        sample_period: float = 0.01,
        authority_scale: float = 0.05,
        lift_penalty: float = 100.0,
        terminate_on_lift: bool = True,
        observation: str = "state",
        brake_penalty: float = 0.0,
    ) -> None:
        super().__init__()
        if render_mode is not None:
            if render_mode not in self.metadata["render_modes"]:
                raise ValueError(
                    f"render_mode={render_mode!r}: allowed are None and 'rgb_array'"
                )
            if not rollsim.HAS_RENDER:
                raise NotImplementedError(
                    "render_mode='rgb_array' needs rollsim's off-screen renderer (wgpu), "
                    "and this build of rollsim has none (rollsim.HAS_RENDER is False): it "
                    "was built with --no-default-features. The default build renders: "
                    "`maturin develop --release` in crates/rollsim-py "
                    "(needs a Vulkan/GL adapter or Mesa lavapipe)."
                )
        self.brake_penalty = _check_arguments(action_type, observation, brake_penalty)
        self.observation = observation
        self.render_mode = render_mode
        self.render_width, self.render_height = 640, 360
        self.action_type = action_type
        self.authority_scale = float(authority_scale)
        self.lift_penalty = float(lift_penalty)
        self.terminate_on_lift = bool(terminate_on_lift)
        self.sample_period = float(sample_period)
        self._drives = _drives(scenario, suite_size, suite_seed, error_box, duration)
        if observation == "sensors":
            self._drives = _with_sensors(self._drives)
        model = self._drives[0].nominal_model()
        self.angle_max = model.angle_max
        self.observation_space, self.action_space = _spaces(action_type)
        self._controller = _AgentController(self.sample_period)
        self._sim: Optional[rollsim.Simulation] = None
        self._steps_per_sample = 1
        self._drive_index = 0

    # -- helpers -------------------------------------------------------
    def _observation(self) -> np.ndarray:
        assert self._sim is not None
        if self.observation == "sensors":
            m = self._sim.measurement
            if m is None:
                return np.zeros(len(SENSOR_OBSERVATION_NAMES), dtype=np.float64)
            return np.array([m[k] for k in SENSOR_OBSERVATION_NAMES], dtype=np.float64)
        s = self._sim.snapshot()
        st = self._sim.state
        return np.array(
            [
                st.v,
                st.beta,
                st.r,
                st.phi,
                st.phi_dot,
                st.delta_wheel,
                st.xi2,
                st.xi3,
                s["rollover_coefficient"],
                s["delta_drv"],
            ],
            dtype=np.float64,
        )

    def _command(self, action: np.ndarray) -> Union[None, float, tuple[float, float]]:
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if self.action_type == "angle":
            return float(np.clip(a[0], -1.0, 1.0)) * self.angle_max
        if self.action_type == "steer+brake":
            # The brake as given: the controller clips it (and refuses NaN).
            return float(np.clip(a[0], -1.0, 1.0)) * self.angle_max, float(a[1])
        if a[0] > 0.0:
            return float(np.clip(a[1], -1.0, 1.0)) * self.angle_max
        return None

    # -- Gymnasium API -------------------------------------------------
    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts an episode on a drive picked by the RNG (``options={"drive": i}`` picks one)."""
        super().reset(seed=seed)
        if options and "drive" in options:
            self._drive_index = int(options["drive"]) % len(self._drives)
        else:
            self._drive_index = int(self.np_random.integers(len(self._drives)))
        self._controller.command = None
        self._sim = rollsim.Simulation(
            self._drives[self._drive_index], controller=self._controller, record=False
        )
        self._steps_per_sample = self._sim.steps_per_sample
        return self._observation(), self._info()

    def _info(self) -> dict[str, Any]:
        assert self._sim is not None
        return {
            "drive": self._drive_index,
            "scenario": self._drives[self._drive_index].name,
            "t": self._sim.time,
        }

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._sim is None:
            raise RuntimeError("call reset() before step()")
        was_on_wheels = self._sim.state.phase == "four-wheel"
        command = self._command(action)
        self._controller.command = command
        finished = self._sim.step(steps=self._steps_per_sample)
        snap = self._sim.snapshot()
        phase = self._sim.state.phase
        lifted = was_on_wheels and phase != "four-wheel"
        deviation = abs(snap["delta_cmd"] - snap["delta_drv"])
        reward = 1.0 - min(1.0, deviation / self.authority_scale)
        if lifted:
            reward -= self.lift_penalty
        if isinstance(command, tuple):
            brake = _brake_share(command[1])
            reward -= self.brake_penalty * brake
        terminated = bool(snap["rolled_over"] or (lifted and self.terminate_on_lift))
        truncated = bool(finished and not terminated)
        info = self._info()
        info.update(
            {"delta_cmd": snap["delta_cmd"], "delta_drv": snap["delta_drv"], "lifted": lifted}
        )
        if isinstance(command, tuple):
            info["brake"] = brake
        return self._observation(), float(reward), terminated, truncated, info

    def render(self) -> Optional[np.ndarray]:
        """The current frame (chase camera, 640 × 360) as an (H, W, 3) uint8 array."""
        if self.render_mode is None or self._sim is None:
            return None
        return self._sim.render(self.render_width, self.render_height, "chase")

    def close(self) -> None:
        self._sim = None


ENVS_PER_THREAD = 32
"""The vector environment's default: one Rust thread per this many environments."""


class RolloverAvoidanceVector(gymnasium.vector.VectorEnv):
    """``num_envs`` :class:`RolloverAvoidance` environments stepped natively.

    The environments are simulated in Rust threads with the GIL released, and
    observations, rewards and flags come back as batched numpy arrays. Each
    sub-environment's episodes are those of a :class:`RolloverAvoidance` with
    the same arguments, seed and actions, bit for bit (the same drives, the
    same per-environment RNG picking them, the same build, observation and
    reward), and the batch follows Gymnasium's ``SyncVectorEnv``: ``reset(seed=s)``
    seeds environment ``i`` with ``s + i`` (or takes a list), autoreset is
    next-step (``metadata["autoreset_mode"]``: the step after an episode ends
    resets that environment, ignoring its action, with reward 0), and
    ``infos`` hold ``drive``, ``scenario``, ``t`` and, for environments that
    stepped, ``delta_cmd``, ``delta_drv``, ``lifted`` (and ``brake`` with
    ``action_type="steer+brake"``), each with its ``_key`` mask. ``reset(options={"reset_mask": m})`` resets only the
    environments of the boolean mask ``m``.

    ``gymnasium.make_vec("rollsim/RolloverAvoidance-v0", num_envs=N)`` (or
    ``vectorization_mode="vector_entry_point"``) returns one;
    ``vectorization_mode="sync"`` gives Gymnasium's own vector of the single
    environment instead.

    Args:
        num_envs: number of environments.
        threads: Rust threads stepping them (default: one per
            :data:`ENVS_PER_THREAD` environments, at most the machine's cores; 1
            steps them on the calling thread).
        render_mode: only ``None`` (render a sub-environment with
            :class:`RolloverAvoidance`).
        The other arguments are :class:`RolloverAvoidance`'s.
    """

    metadata = {"render_modes": [], "autoreset_mode": gymnasium.vector.AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        render_mode: Optional[str] = None,
        scenario: Union[None, str, rollsim.Scenario] = None,
        suite_size: int = 64,
        suite_seed: int = 1,
        error_box: float = 0.1,
        duration: float = 5.0,
        action_type: str = "angle",
        sample_period: float = 0.01,
        authority_scale: float = 0.05,
        lift_penalty: float = 100.0,
        terminate_on_lift: bool = True,
        observation: str = "state",
        threads: Optional[int] = None,
        brake_penalty: float = 0.0,
    ) -> None:
        if render_mode is not None:
            raise ValueError(
                f"render_mode={render_mode!r}: the native vector environment does not render "
                "(allowed: None); render a RolloverAvoidance, or use "
                "gymnasium.make_vec(..., vectorization_mode='sync')"
            )
        brake_penalty = _check_arguments(action_type, observation, brake_penalty)
        if int(num_envs) < 1:
            raise ValueError(f"num_envs={num_envs!r}: must be at least 1")
        import os

        self.num_envs = int(num_envs)
        self.render_mode = None
        self.action_type = action_type
        self._drives = _drives(scenario, suite_size, suite_seed, error_box, duration)
        if observation == "sensors":
            self._drives = _with_sensors(self._drives)
        self.observation = observation
        self.angle_max = self._drives[0].nominal_model().angle_max
        self.single_observation_space, self.single_action_space = _spaces(action_type)
        self.observation_space = gymnasium.vector.utils.batch_space(
            self.single_observation_space, self.num_envs
        )
        self.action_space = gymnasium.vector.utils.batch_space(
            self.single_action_space, self.num_envs
        )
        if threads is None:
            # A thread hand-off costs more than 32 environment steps (about 3 µs
            # each): measured on 2 cores, 8 environments step 2.3× faster on one
            # thread than on two, 128 environments 1.5× faster on two.
            threads = min(os.cpu_count() or 1, max(1, self.num_envs // ENVS_PER_THREAD))
        if int(threads) < 1:
            raise ValueError(f"threads={threads!r}: must be at least 1")
        self._core = rollsim._rollsim._VectorCore(
            list(self._drives),
            self.num_envs,
            sample_period=float(sample_period),
            angle_max=self.angle_max,
            action_type=action_type,
            authority_scale=float(authority_scale),
            lift_penalty=float(lift_penalty),
            terminate_on_lift=bool(terminate_on_lift),
            threads=int(threads),
            sensors=observation == "sensors",
            brake_penalty=brake_penalty,
        )
        self._rngs: list[Optional[np.random.Generator]] = [None] * self.num_envs
        self._drive = np.zeros(self.num_envs, dtype=np.int64)
        self._autoreset = np.zeros(self.num_envs, dtype=np.bool_)
        self._every = np.ones(self.num_envs, dtype=np.bool_)
        self._names = np.array([d.name for d in self._drives], dtype=object)
        self._started = False

    def _pick(self, i: int, seed: Optional[int], options: Optional[dict[str, Any]]) -> int:
        """The drive environment ``i`` resets to, as :meth:`RolloverAvoidance.reset` picks it."""
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = gymnasium.utils.seeding.np_random(seed)
        if options and "drive" in options:
            d = int(options["drive"]) % len(self._drives)
        else:
            d = int(self._rngs[i].integers(len(self._drives)))
        self._drive[i] = d
        return d

    def _infos(self, t: np.ndarray, stepped: Optional[np.ndarray], out: tuple) -> dict[str, Any]:
        every = self._every
        infos: dict[str, Any] = {
            "drive": self._drive.copy(),
            "_drive": every.copy(),
            "scenario": self._names[self._drive],
            "_scenario": every.copy(),
            "t": t,
            "_t": every.copy(),
        }
        if stepped is not None and stepped.any():
            _, _, _, _, _, delta_cmd, delta_drv, lifted, brake = out
            idle = ~stepped
            stepped_info = [("delta_cmd", delta_cmd), ("delta_drv", delta_drv), ("lifted", lifted)]
            if self.action_type == "steer+brake":
                stepped_info.append(("brake", brake))
            for key, value in stepped_info:
                value[idle] = 0
                infos[key] = value
                infos["_" + key] = stepped.copy()
        return infos

    def reset(
        self,
        *,
        seed: Union[None, int, list[Optional[int]]] = None,
        options: Optional[dict[str, Any]] = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        n = self.num_envs
        if seed is None:
            seeds: list[Optional[int]] = [None] * n
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(
                    f"If seeds are passed as a list the length must match num_envs={n} "
                    f"but got length={len(seeds)}."
                )
        options = dict(options) if options else None
        mask = np.ones(n, dtype=np.bool_)
        if options is not None and "reset_mask" in options:
            mask = options.pop("reset_mask")
            if not isinstance(mask, np.ndarray) or mask.shape != (n,) or mask.dtype != np.bool_:
                raise TypeError(f"options['reset_mask'] must be a bool numpy array of shape ({n},)")
            if not mask.any():
                raise ValueError("options['reset_mask'] must contain at least one True value")
            if not self._started and not mask.all():
                raise RuntimeError("the first reset() must reset every environment")
        envs = [i for i in range(n) if mask[i]]
        drives = [self._pick(i, seeds[i], options) for i in envs]
        out = self._core.reset(envs, drives)
        self._started = True
        self._autoreset[mask] = False
        obs, t = out[0], out[4]
        return obs, self._infos(t, None, out)

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        n = self.num_envs
        a = np.asarray(actions, dtype=np.float64)
        shape = self.action_space.shape
        if a.shape != shape:
            if a.size != int(np.prod(shape)):
                raise ValueError(f"actions of shape {a.shape}: expected {shape}")
            a = a.reshape(shape)
        reset = [-1] * n
        if self._autoreset.any():
            for i in np.flatnonzero(self._autoreset):
                reset[i] = self._pick(int(i), None, None)
        out = self._core.step(a, reset)
        obs, reward, terminated, truncated, t = out[:5]
        stepped = np.array(reset) < 0
        self._autoreset = np.logical_or(terminated, truncated)
        return obs, reward, terminated, truncated, self._infos(t, stepped, out)

    def close_extras(self, **kwargs: Any) -> None:
        self._core = None


__all__ = [
    "ACTION_TYPES",
    "OBSERVATION_NAMES",
    "SENSOR_OBSERVATION_NAMES",
    "RolloverAvoidance",
    "RolloverAvoidanceVector",
]

# Registered here too, for `gymnasium.make("rollsim.gym:rollsim/RolloverAvoidance-v0")`.
if rollsim.ENV_ID not in gymnasium.registry:  # pragma: no cover
    gymnasium.register(
        id=rollsim.ENV_ID,
        entry_point="rollsim.gym:RolloverAvoidance",
        vector_entry_point="rollsim.gym:RolloverAvoidanceVector",
    )

