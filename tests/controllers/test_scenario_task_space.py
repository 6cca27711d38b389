"""The Fig. 5 scenario in quick mode: outputs and each method's observed outcome.

Observed (quick and full runs alike): with the torque held over each step, the naive bounds
with 2x dt let the elbow hit its lower limit at about 1.0 rad/s, with 20x dt at about
0.4 rad/s; Algorithm 3 with 2x dt arrives at about 0.06 rad/s and overshoots by about
5e-5 rad, because a constant torque does not give the constant acceleration Algorithm 3
assumes (Section IV). With the acceleration held instead (that assumption made exact) it
arrives at rest without any violation, as in the paper.
"""

import json

import numpy as np
import pytest

from controllers.scenarios import task_space


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    out = tmp_path_factory.mktemp("task_space")
    summary = task_space.run(out, quick=True, cache_dir=out / "cache")
    return out, summary


def test_outputs(outcome):
    out, summary = outcome
    assert summary["ok"] and summary["quick"]
    on_disk = json.loads((out / "task_space.json").read_text())
    assert on_disk["methods"].keys() == set(task_space.METHODS)
    for metrics in on_disk["methods"].values():
        for key in ("elbow_impact_velocity", "max_position_violation", "final_ee_error"):
            assert key in metrics
        assert metrics["solver_failures"] == 0
    arrays = np.load(out / "task_space_trajectories.npz")
    for method in task_space.METHODS:
        n = round(task_space.QUICK_DURATION / task_space.DT)
        assert arrays[f"{method}/q"].shape == (n + 1, 7)
        for field in ("t", "dq", "ddq", "tau", "ee_error"):
            assert f"{method}/{field}" in arrays
    assert "viability_x2@acceleration/q_sub" in arrays
    assert on_disk["parameters"]["kp"] == 10.0 and on_disk["parameters"]["w"] == 1e-3


def test_algorithm4_reported(outcome):
    _, summary = outcome
    used, urdf = summary["algorithm4"]["used"], summary["algorithm4"]["urdf_effort_limits"]
    assert used["empty_joints"] == [] and used["tau_max"]["right_s1"] == 100.0
    assert urdf["empty_joints"] == ["right_s1"]  # DESIGN §7: gravity beats 50 N m there
    assert urdf["lb"]["right_s1"] > urdf["ub"]["right_s1"]
    assert used["samples"] == task_space.QUICK_N_SAMPLES and not used["from_cache"]
    limits = summary["parameters"]["limits"]
    assert limits["ddq_max"] == list(used["ub"].values())


def test_naive_bounds_hit_the_elbow_limit(outcome):
    methods = outcome[1]["methods"]
    fast, slow = methods["naive_x2"], methods["naive_x20"]
    assert fast["elbow_impact_velocity"] > 0.5 and fast["max_position_violation"] > 0.0
    assert 0.0 < slow["elbow_impact_velocity"] < fast["elbow_impact_velocity"]
    assert slow["max_position_violation"] > 0.0
    assert methods["braking"]["elbow_impact_velocity"] > 0.5


def test_viability_with_torque_hold_nearly_at_rest(outcome):
    """The constant-acceleration assumption leaves a small overshoot under a torque hold."""
    methods = outcome[1]["methods"]
    viability = methods["viability_x2"]
    assert 0.0 < viability["max_position_violation"] < 1e-4
    assert viability["elbow_impact_velocity"] < 0.1 * methods["naive_x2"]["elbow_impact_velocity"]
    assert methods["viability"]["max_position_violation"] < 2e-3


def test_viability_with_acceleration_hold_arrives_at_rest(outcome):
    held = outcome[1]["acceleration_hold"]
    viability = held["methods"]["viability_x2"]
    assert viability["max_position_violation"] == 0.0
    assert (viability["elbow_impact_velocity"] or 0.0) <= task_space.AT_REST_SPEED
    assert all(claim["reproduced"] for claim in held["paper_claims"].values())


def test_paper_claims_and_summary(outcome):
    _, summary = outcome
    claims = summary["paper_claims"]
    assert claims["naive_x2_impacts"]["reproduced"]
    assert claims["naive_x20_lower_impact"]["reproduced"]
    assert claims["viability_x2_at_rest"]["reproduced"] is False  # torque hold, see above
    text = task_space.format_summary(summary)
    for method in task_space.METHODS:
        assert method in text
    assert "right_s1" in text and "claim viability_x2_at_rest" in text
