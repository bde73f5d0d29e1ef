"""Type stubs of the compiled core (`rollsim._rollsim`). Units SI, angles rad."""

from __future__ import annotations

import os
from typing import Any, Callable, Iterable, Optional, Protocol, Union

import numpy as np
import numpy.typing as npt

__version__: str
HAS_RENDER: bool
"""Whether this build has the off-screen renderer (`render_mode="rgb_array"`)."""
TELEMETRY_COLUMNS: list[str]
"""The columns of `telemetry.csv` / `Run.telemetry`, in order."""

PathLike = Union[str, "os.PathLike[str]"]
ScenarioLike = Union["Scenario", PathLike]

class ScenarioError(ValueError):
    """A scenario that cannot be loaded or built; `str(err)` is the CLI's message."""

    file: str
    line: Optional[int]
    column: Optional[int]
    field: Optional[str]
    """Dotted field, e.g. `vehicle.m2`."""
    message: str
    """What is wrong and what is allowed."""

class State:
    """The plant state at one instant (immutable)."""

    @property
    def t(self) -> float: ...
    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def psi(self) -> float: ...
    @property
    def v(self) -> float: ...
    @property
    def beta(self) -> float: ...
    @property
    def r(self) -> float: ...
    @property
    def phi(self) -> float: ...
    @property
    def phi_dot(self) -> float: ...
    @property
    def delta_wheel(self) -> float:
        """Actual road-wheel angle ξ1 [rad]."""
    @property
    def xi2(self) -> float: ...
    @property
    def xi3(self) -> float: ...
    @property
    def theta(self) -> float: ...
    @property
    def theta_dot(self) -> float: ...
    @property
    def phase(self) -> str:
        """`"four-wheel"`, `"tipping"` or `"rolled-over"`."""
    @property
    def tip_side(self) -> float: ...
    @property
    def demand_front(self) -> float: ...
    @property
    def demand_rear(self) -> float: ...
    def as_array(self) -> npt.NDArray[np.float64]:
        """The 13 continuous states (x, y, psi, v, beta, r, phi, phi_dot, xi1, xi2, xi3, theta, theta_dot)."""

class VehicleModel:
    """A vehicle model: R(q_x, δ) (eq. 3) and δ^inv (eq. 13) as the built-in controllers compute them."""

    def __init__(self, preset: str = "truck", **params: float) -> None: ...
    @property
    def params(self) -> dict[str, float]: ...
    @property
    def angle_max(self) -> float: ...
    @property
    def steering_ratio(self) -> float: ...
    def rollover_coefficient(self, state: State, delta: float) -> float: ...
    def invariance_angle(self, state: State, target_r: float, delta_drv: float) -> float: ...
    def invariance_angle_info(self, state: State, target_r: float, delta_drv: float) -> dict[str, Any]: ...

class Scenario:
    """A validated scenario (a TOML file, or a drive of the adversarial suite)."""

    @staticmethod
    def load(path: PathLike) -> Scenario: ...
    @staticmethod
    def from_toml(text: str, path: Optional[PathLike] = None) -> Scenario: ...
    def set(self, key: str, value: Any) -> None:
        """Override by dotted key (`"vehicle.h"`), validated like the file; `None` removes the key."""
    def replace(self, **overrides: Any) -> Scenario:
        """A copy with overrides, `__` separating key parts (`vehicle__h=2.0`)."""
    def copy(self) -> Scenario: ...
    @property
    def name(self) -> str: ...
    @property
    def path(self) -> str: ...
    @property
    def text(self) -> str: ...
    @property
    def controller_kind(self) -> str: ...
    @property
    def drive(self) -> Optional[dict[str, Any]]: ...
    def nominal_model(self) -> VehicleModel: ...
    def plant_params(self) -> dict[str, float]: ...

ControllerReturn = Union[None, float, tuple[Optional[float], float]]
"""What a Python controller returns: an angle [rad], None, or `(angle or None, brake)`."""

class Controller(Protocol):
    """A steering controller: `controller(state, delta_drv) -> float | None | (float | None, brake)`.

    Optional attributes: `sample_period` [s] (default 0.01), `epsilon`, `name`.
    A float overrides the driver with that road-wheel angle [rad] until the next
    sample; `None` leaves the driver in charge; neither brakes. A tuple
    `(angle_or_None, brake)` steers the same way and asks for `brake`, a share
    of a full brake application (clipped to [0, 1]; must be finite), until the
    next sample: combined with the driver's pedal by select-high, applied through
    the scenario's `[brakes]`, and while it is > 0 the drive is fully derated
    (telemetry `brake_rac` = the share, `derate` = 1). With `[vehicle]
    longitudinal = "held"` the speed is held and braking does nothing. Any other
    return value (or a NaN/inf angle or brake) raises from `step`/`run`."""

    def __call__(self, state: State, delta_drv: float) -> ControllerReturn: ...

ControllerArg = Union[None, str, dict[str, Any], Controller, Callable[[State, float], ControllerReturn]]
SectionArg = Union[None, str, dict[str, Any]]
"""A `[sensors]` / `[estimator]` argument: a kind (`"imu"`, `"ekf"`) or the section as a dict."""
PlantArg = Union[None, dict[str, float], VehicleModel]

class Run:
    """Results of a run."""

    @property
    def telemetry(self) -> dict[str, npt.NDArray[Any]]: ...
    @property
    def summary(self) -> dict[str, Any]: ...
    @property
    def course(self) -> dict[str, Any]: ...
    @property
    def sensors(self) -> dict[str, npt.NDArray[np.float64]]: ...
    @property
    def estimator(self) -> dict[str, npt.NDArray[np.float64]]: ...
    def summary_json(self) -> str: ...
    def telemetry_csv(self) -> bytes: ...
    def write(self, out: PathLike) -> None: ...
    def to_pandas(self) -> Any: ...
    def __len__(self) -> int: ...

class Simulation:
    """A simulation stepped from Python."""

    def __init__(
        self,
        scenario: ScenarioLike,
        controller: ControllerArg = None,
        plant: PlantArg = None,
        *,
        sample_period: Optional[float] = None,
        record: bool = True,
        sensors: SectionArg = None,
        estimator: SectionArg = None,
    ) -> None: ...
    def step(self, command: Optional[float] = None, steps: int = 1) -> bool: ...
    def run_to_end(self) -> Run: ...
    def result(self) -> Run: ...
    @property
    def state(self) -> State: ...
    @property
    def rollover_coefficient(self) -> float: ...
    @property
    def time(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def finished(self) -> bool: ...
    @property
    def steps_per_sample(self) -> int: ...
    @property
    def plant_model(self) -> VehicleModel: ...
    @property
    def measurement(self) -> Optional[dict[str, float]]: ...
    def snapshot(self) -> dict[str, Any]: ...
    def summary(self) -> dict[str, Any]: ...
    def telemetry(self) -> dict[str, npt.NDArray[Any]]: ...
    def set_controller_enabled(self, on: bool) -> None: ...
    def render(self, width: int = 640, height: int = 360, camera: str = "chase") -> npt.NDArray[np.uint8]:
        """(height, width, 3) frame from the off-screen renderer (builds with `HAS_RENDER` only)."""

def run(
    scenario: ScenarioLike,
    *,
    controller: ControllerArg = None,
    plant: PlantArg = None,
    sample_period: Optional[float] = None,
    sensors: SectionArg = None,
    estimator: SectionArg = None,
    **overrides: Any,
) -> Run: ...
def run_many(
    scenarios: Iterable[ScenarioLike],
    *,
    workers: Optional[int] = None,
    plant: PlantArg = None,
    **overrides: Any,
) -> list[Run]: ...
def adversarial_suite(
    n: int,
    seed: int = 1,
    *,
    error_box: float = 0.1,
    duration: float = 5.0,
    dt: float = 0.002,
    delay_samples: int = 0,
) -> list[Scenario]: ...
def _reference_adversarial(n: int, seed: int = 1, epsilon: Optional[float] = None) -> list[dict[str, Any]]: ...


class _VectorCore:
    """The Rust half of ``rollsim.gym.RolloverAvoidanceVector`` (not for direct use)."""

    def __init__(
        self,
        drives: list[Scenario],
        num_envs: int,
        *,
        sample_period: float,
        angle_max: float,
        action_type: str,
        authority_scale: float,
        lift_penalty: float,
        terminate_on_lift: bool,
        threads: int,
        sensors: bool = False,
        brake_penalty: float = 0.0,
    ) -> None: ...
    @property
    def num_envs(self) -> int: ...
    def reset(self, envs: list[int], drives: list[int]) -> tuple[Any, ...]: ...
    def step(self, actions: Any, reset: list[int]) -> tuple[Any, ...]: ...
    def steps_per_sample(self, i: int) -> int: ...
