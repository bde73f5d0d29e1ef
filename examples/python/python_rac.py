"""The paper's discrete-time RAC written in Python, run on the adversarial suite.

Eq. (16), the decision unit: inside the inner region |R(q_x, ξ1)| < 1 − ε the
driver steers; in the boundary layer the calculation unit, eq. (13), commands
the invariance angle δ^inv with R(q_x, δ^inv) = sgn(R)(1 − ε), held for one
sample Δt. The nominal model evaluates R and solves eq. (13) (the same
root finder as the built-in `rac-discrete`, so the two give the same runs).

    python examples/python/python_rac.py [N]
"""

import math
import sys

import rollsim


class DiscreteRac:
    """rollsim's `rac-discrete` (state hand-back) in Python."""

    name = "rac-discrete"  # appears in the summary
    sample_period = 0.01  # Δt [s]

    def __init__(self, model: rollsim.VehicleModel, epsilon: float = 0.1):
        self.model, self.epsilon = model, epsilon

    def __call__(self, state: rollsim.State, delta_drv: float):
        bound = 1.0 - self.epsilon
        if state.phase == "rolled-over":
            return None  # nothing left to save
        if state.phase == "tipping":  # beyond |R| = 1: back to the boundary, tipping side
            return self.model.invariance_angle(state, state.tip_side * bound, delta_drv)
        r = self.model.rollover_coefficient(state, state.delta_wheel)  # R(q_x, ξ1)
        if abs(r) < bound:
            return None  # eq. (16): the driver has full authority
        return self.model.invariance_angle(state, math.copysign(bound, r), delta_drv)  # eq. (13)


def main(n: int = 40) -> None:
    drives = rollsim.adversarial_suite(n, seed=1)
    lifts = {"none": 0, "python rac-discrete": 0, "built-in rac-discrete": 0}
    for drive in drives:
        rac = DiscreteRac(drive.nominal_model(), epsilon=0.1)
        runs = {
            "none": rollsim.run(drive),
            "python rac-discrete": rollsim.run(drive, controller=rac),
            "built-in rac-discrete": rollsim.run(drive, controller__kind="rac-discrete"),
        }
        for k, r in runs.items():
            lifts[k] += r.summary["wheel_lift"]
    for k, v in lifts.items():
        print(f"{k:>22}: {v} of {n} drives lifted a wheel")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 40)
