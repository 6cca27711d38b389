"""``study drift``: a small adversarial search of drift / E against the Fig. 5 bound."""

import json

import numpy as np
import pinocchio as pin
import pytest

from controllers.dynamics_simulation import TorqueSimulator
from controllers.robust.drift_search import SearchBudget, search
from controllers.robust.torque_drift import (
    N_SUBSTEPS,
    SPEED_BANDS,
    drift_box,
    estimate_drift,
    integrated_drift,
)
from controllers.scenarios.task_space import fig5_scenario
from verify.artifacts.drift_study import DriftStudy
from verify.commands import main
from verify.studies import drift

pytestmark = pytest.mark.slow

SMALL = SearchBudget(points=300, starts=1, evaluations=120)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("cache")


@pytest.fixture(scope="module")
def study(cache):
    return drift.run_drift_study(True, cache, SMALL)


def test_the_searched_ratio_is_below_one_on_every_joint(study):
    assert set(study.joints) == {
        "right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2"
    }  # fmt: skip
    for name, joint in study.joints.items():
        assert 0.0 < joint.ratio < 1.0, name
        # The adaptive solver's drift at the same point, read at 201 instants: the sub-step
        # instants are a subset, so it is only larger, and not by much.
        assert joint.ratio <= joint.dense_ratio * (1 + 1e-6) + 1e-9, name
        assert joint.dense_ratio < 1.0 and joint.dense_ratio < joint.ratio * 1.05 + 1e-3, name
        assert joint.remainder < joint.remainder_bound, name
        assert joint.drift == pytest.approx(joint.ratio * joint.bound, rel=1e-9)


def test_the_remainder_bound_covers_the_remainder_that_broke_the_sampled_bound(study, cache):
    """A hostile search found, on right_s1, a remainder of 1.088 rad/s^2 where twice the
    largest of 20 000 uniform samples gave R = 0.807 (and the bound failed by 9 %). Even the
    quick estimate's R of every speed band is above it (the state's speed is not known)."""
    estimate = fig5_scenario(quick=True, cache_dir=cache).held_torque_drift
    assert np.all(estimate.remainder_bounds[:, 1] > 1.088)
    assert estimate.remainder_bound[1] > 1.5 * 1.088


#: An estimate of ``R`` (controllers.torque_drift.estimate_drift, seed 0, over the whole box)
#: and an attack on it confined to the box it claims, with a sixth of its budget and another
#: seed (the full estimate has 1.6 times the budget of the study's attack).
ESTIMATE = SearchBudget(points=1_000, starts=1, evaluations=1_500)
TORQUE_LIMITED = SearchBudget(points=500, starts=1, evaluations=200)


def test_the_remainder_bound_holds_on_the_torque_limited_box_it_claims(cache):
    """``R_i >= max |r_i(t)|`` ((*) of controllers.torque_drift) is claimed on the states
    within the position limits and the velocity limits of the speed band, and the commands of
    the acceleration box whose torque ``rnea(q, dq, ddq)`` is within the QP's limits
    ``|tau| <= tau_max``: the steps the controller of Fig. 5 can take. A search of the
    remainder over that box (points beyond the torque limits score minus their excess) finds
    points within it and none above ``R``."""
    scenario = fig5_scenario(quick=True, cache_dir=cache)
    model, tau_max = scenario.model, scenario.tau_max
    lb, ub, dt = scenario.algorithm4.lb, scenario.algorithm4.ub, scenario.held_torque_drift.dt
    estimate = estimate_drift(model, lb, ub, dt, ESTIMATE, seed=0)
    data, n = model.createData(), model.nv
    simulator = TorqueSimulator(model, dt, N_SUBSTEPS)

    def remainder_within_torque_limits(x: np.ndarray) -> np.ndarray:
        q, dq, ddq = x[:n], x[n : 2 * n], x[2 * n :]
        excess = np.max(np.abs(pin.rnea(model, data, q, dq, ddq)) / tau_max) - 1.0
        if excess > 0.0:
            return np.full(n, -excess)
        return integrated_drift(simulator, q, dq, ddq).remainder

    for band, speed in enumerate(SPEED_BANDS):
        box = drift_box(model, lb, ub, speed)
        found = search(remainder_within_torque_limits, *box, TORQUE_LIMITED, seed=7)
        assert np.all(found.values > 0.0), speed  # points within the torque limits were found
        assert np.all(found.values <= estimate.remainder_bounds[band]), (speed, found.values)


def test_the_dense_drift_of_a_state_at_rest_is_second_order():
    """At rest the first-order drift vanishes: the dense drift over dt is O(dt^2)."""
    from controllers.robot import baxter_arm

    model = baxter_arm("right")
    q, dq, ddq = np.zeros(7), np.zeros(7), np.full(7, 5.0)
    short, long = (drift.dense_drift(model, q, dq, ddq, dt) for dt in (0.005, 0.01))
    ratio = long.max() / short.max()
    assert 3.5 < ratio < 4.5


def test_the_artifact_round_trips(study, tmp_path):
    path = study.write(tmp_path)
    again = DriftStudy.from_json(json.loads(path.read_text()))
    assert again == study
    assert again.worst_ratio == max(max(j.ratio, j.dense_ratio) for j in study.joints.values())


def test_the_command_writes_the_study(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(drift, "QUICK_BUDGET", SearchBudget(points=20, starts=0, evaluations=1))
    monkeypatch.setenv("VIABILITY_BOUNDS_CACHE", str(tmp_path / "cache"))
    assert main(["study", "drift", "--quick", "--out", str(tmp_path)]) == 0
    assert "right_e1" in capsys.readouterr().out
    assert DriftStudy.read(tmp_path).quick
