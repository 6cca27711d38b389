"""``study drift``: a small adversarial search of drift / E against the Fig. 5 bound."""

import json

import numpy as np
import pytest

from controllers.drift_search import SearchBudget
from controllers.scenarios.task_space import fig5_scenario
from verify.artifacts.drift_study import DriftStudy
from verify.commands import main
from verify.studies import drift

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
