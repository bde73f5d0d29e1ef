"""The adversarial suite from Python equals the core's own runs of it."""

from __future__ import annotations

import rollsim
from rollsim import _rollsim


def _same(a: dict, b: dict) -> None:
    a, b = dict(a), dict(b)
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b


def test_suite_equals_the_core_run_case_without_and_with_rac():
    drives = rollsim.adversarial_suite(12, seed=1)
    assert [d.drive["index"] for d in drives] == list(range(12))
    assert {d.drive["kind"] for d in drives} == {"random", "bang-bang", "fishhook", "sine-sweep"}
    for eps in (None, 0.1):
        ref = _rollsim._reference_adversarial(12, seed=1, epsilon=eps)
        for drive, r in zip(drives, ref):
            sc = drive if eps is None else drive.replace(controller__kind="rac-discrete", controller__epsilon=eps)
            _same(rollsim.run(sc).summary, r)
    # The drives are made to lift the wheels.
    assert sum(r["wheel_lift"] for r in _rollsim._reference_adversarial(12, seed=1)) >= 4


def test_drive_plant_has_the_errors():
    d = rollsim.adversarial_suite(1, seed=5)[0]
    nominal = d.nominal_model().params
    plant = d.plant_params()
    for name, e in d.drive["errors"].items():
        assert plant[name] == nominal[name] * (1.0 + e)
    assert any(e != 0.0 for e in d.drive["errors"].values())
    exact = rollsim.adversarial_suite(1, seed=5, error_box=0.0)[0]
    assert exact.plant_params() == exact.nominal_model().params


def test_run_many_runs_the_suite_in_parallel():
    drives = [d.replace(controller__kind="rac-predictive") for d in rollsim.adversarial_suite(4, seed=2)]
    many = rollsim.run_many(drives, workers=2)
    for d, r in zip(drives, many):
        _same(r.summary, rollsim.run(d).summary)
        assert not r.summary["wheel_lift"]
